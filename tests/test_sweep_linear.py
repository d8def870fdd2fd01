"""Batched sweeps by linearity (exo_opt.sweeps.linear) against the per-point path, point by point.

The per-point path (Task.run: one inverse-dynamics pass per point and, for size, one per site) is
the oracle. Tolerance 1e-10 N·m on torques: both are float64 sums of O(1-100) N·m terms (~1e-13);
selections must be identical. The batched numbers must not depend on the chunk (bit for bit): the
CSV is the same whatever the workers or an interruption.
"""

from __future__ import annotations

import math

import pytest

import exo_opt.regressor as regressor
from exo_opt.devices import LOADER, sweep_tasks
from exo_opt.devices import builtin_designs
from exo_opt.paths import REPO_ROOT
from exo_opt.sweeps import make_plan, parse_config
from exo_opt.sweeps import tasks as T
from exo_opt.sweeps import linear
from exo_opt.sweeps.linear import BasisCache
from exo_opt.sweeps.task import point_values, state_for

PLANAR = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"
TOL = 1e-10


def _points(text):
    plan = make_plan(parse_config(text, REPO_ROOT / "c.toml"), sweep_tasks(), LOADER, tuple(builtin_designs()))
    state = state_for(plan.task, plan.model, plan.loader)
    if hasattr(state, "bases"):
        state.bases = BasisCache()  # no basis from an earlier test
        state.__dict__.pop("_subject_torques", None)  # nor anchor torques
        state.__dict__.pop("_parameter_maps", None)  # nor a parameter map and its check point
    return state, [point_values(state, p) for p in plan.points]


def _same(a: dict, b: dict, tol=TOL):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float) and isinstance(b[k], float):
            assert math.isclose(a[k], b[k], rel_tol=tol, abs_tol=tol), (k, a[k], b[k])
        else:
            assert a[k] == b[k], (k, a[k], b[k])


@pytest.fixture
def basis_calls(monkeypatch):
    calls = []
    real = regressor.node_basis

    def spy(plant, params, signature, q, v, a, kernel="auto"):
        calls.append(len(q))
        return real(plant, params, signature, q, v, a, kernel)

    monkeypatch.setattr(regressor, "node_basis", spy)
    return calls


def context_calls(monkeypatch, state):
    calls = []
    real = state.context

    def spy(p, reuse=None):
        calls.append(p)
        return real(p, reuse)

    monkeypatch.setattr(state, "context", spy)
    return calls


def test_torques_batch_equals_per_point_over_a_population(basis_calls, monkeypatch):
    """Subjects off the anchors (masses 52-125 kg, heights 1.55 / 1.85 m) from the anchor torques equal
    Drake's per-point path; the Contexts read do not grow with the subjects (issue 24)."""
    state, points = _points('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 121\n'
                            '[sweep.grid]\nmotion = ["variant1", "variant3"]\nheight_m = [1.55, 1.85]\n'
                            'body_mass_kg = [52.0, 80.0, 125.0]\n')
    calls = context_calls(monkeypatch, state)
    batch = T.torques_batch(state, points)
    anchors = len(calls)
    assert anchors == 1  # one Context, the check point's: the parameter map and Drake's check for every motion
    assert basis_calls == []  # no regressor either
    assert T.torques_batch(state, points + points) == batch + batch and len(calls) == anchors
    for p, b in zip(points, batch):
        assert not isinstance(b, BaseException), b
        _same(T.torques_run(state, p), b)
    # chunk-independent bit for bit: each point alone, and the chunk in reverse order
    for p, b in zip(points, batch):
        assert T.torques_batch(state, [p])[0] == b
    assert T.torques_batch(state, points[::-1]) == batch[::-1]


def test_timing_and_no_exo_and_people_batch_equal_per_point():
    state, points = _points('[sweep]\ntask = "timing"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 81\n'
                            'motion = "variant2"\n[sweep.grid]\nno_exo = [false, true]\n'
                            'subject = ["female_p05", "female_p50", "male_p50", "male_p95"]\n')
    for p, b in zip(points, T.timing_batch(state, points)):
        _same(T.timing_run(state, p), b)


def test_payload_sweep_on_a_design_file_shares_one_basis(basis_calls):
    state, points = _points(f'[sweep]\ntask = "torques"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "raise"\n'
                            'samples = 101\n[sweep.grid]\npayload_kg = [0.0, 0.5, 2.0, 7.5]\n')
    for p, b in zip(points, T.torques_batch(state, points)):
        _same(T.torques_run(state, p), b)
    assert len(basis_calls) == 0  # the payload's anchor torques (0 and 1 kg), no basis


def test_a_model_whose_torques_are_not_the_assumed_polynomial_takes_the_per_point_path(monkeypatch):
    """The map is checked against Drake off its anchors when built; failing, every point reads its Context."""
    state, points = _points('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 41\n'
                            'motion = "variant1"\n[sweep.grid]\nheight_m = [1.6, 1.9]\nbody_mass_kg = [60.0, 90.0]\n')
    monkeypatch.setattr(linear, "HEIGHT_DEGREE", 1)  # too low a degree: the check must catch it
    monkeypatch.setattr(linear, "ANCHOR_HEIGHTS_M", linear._anchor_heights())
    calls = context_calls(monkeypatch, state)
    batch = T.torques_batch(state, points)
    assert state._subject_torques and all(m is None for m in state._subject_torques.values())
    assert len(calls) == 1 + len(points)  # the map's check, then one Context per point
    for p, b in zip(points, batch):
        _same(T.torques_run(state, p), b)


def test_laws_that_depend_on_the_context_take_the_per_point_path(basis_calls):
    # optimal timing is found on each point's own dynamics: no shared trajectory, no basis
    state, points = _points(f'[sweep]\ntask = "timing"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "raise"\n'
                            'samples = 41\ntiming = "optimal"\nduration_s = 1.5\n[sweep.grid]\npayload_kg = [0.5, 3.0]\n')
    batch = T.timing_batch(state, points)
    assert basis_calls == []
    for p, b in zip(points, batch):
        _same(T.timing_run(state, p), b)


def test_a_failing_point_gets_its_error_and_the_others_their_results(tmp_path):
    state, points = _points(f'[sweep]\ntask = "torques"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "raise"\n'
                            'samples = 51\n[sweep.grid]\npayload_kg = [0.5, 1.0, 2.0]\n')
    points[1] = {**points[1], "motion": None, "motion_file": str(tmp_path / "missing.json")}
    out = T.torques_batch(state, points)
    assert isinstance(out[1], Exception) and "missing.json" in str(out[1])
    for i in (0, 2):
        _same(T.torques_run(state, points[i]), out[i])


def test_size_batch_equals_per_point_and_builds_one_basis_per_motion_and_height(basis_calls):
    state, points = _points('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 81\n'
                            'height_m = 1.75\n[sweep.grid]\nbody_mass_kg = [55.0, 75.0, 95.0, 120.0]\n')
    batch = T.size_batch(state, points)
    assert len(basis_calls) == 3  # three motions, one height
    for p, b in zip(points, batch):
        assert not isinstance(b, BaseException), b
        _same(T.size_run(state, p), b)
    assert T.size_batch(state, points[2:3]) == batch[2:3]
    # heavier people need at least as much torque at the shoulder
    peaks = [b["peak_required_z4_Nm"] for b in batch]
    assert peaks == sorted(peaks)


def test_size_batch_unit_torques_equal_torque_basis():
    """The unit-mass torques by linearity equal torque_basis's extra inverse-dynamics pass per site."""
    import numpy as np

    from exo_opt.actuators.torque_basis import torque_basis
    from exo_opt.sweeps.linear import size_bases

    state, points = _points('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\n'
                            'height_m = 1.62\nmotions = "variant1"\n[sweep.grid]\nbody_mass_kg = [60.0, 90.0]\n')
    for p, bases in zip(points, size_bases(state, points)):
        _, ctx = state.context(p)
        ref = torque_basis(state.design, state.design.motion("variant1"), 61, context=ctx)
        (b,) = bases
        assert np.max(np.abs(b.base - ref.base)) < TOL
        for label in ref.unit:
            assert np.max(np.abs(b.unit[label] - ref.unit[label])) < TOL
        assert np.array_equal(b.traj.q, ref.traj.q)
