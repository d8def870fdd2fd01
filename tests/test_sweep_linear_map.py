"""Population sweeps without a Context per anchor (exo_opt.sweeps.linear.ParameterMap, issue 24 item 2).

The oracle is Drake: the per-point path (a Context per point, set_subject / the payload set in it, the torques
read from it: tasks.series) and Drake's parameters of such a Context (regressor.tree_geometry). Tolerances:
torques 1e-9 relative to max(1 N·m, max |tau|) (the map's own check; round-off of the anchors and of the
Lagrange weights is ~1e-14, these are float64 sums of O(1-100) N·m terms), parameters 1e-12 relative to the
largest of their kind (composites summed in another order than Drake's: ~1e-15). Subjects, heights and
payloads are drawn over the whole ranges the sweep accepts (scaling.BODY_MASS_RANGE_KG, HEIGHT_RANGE_M, the
payload_kg parameter's 0-500 kg), not only inside the anchors' span.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt import rnea as R
from exo_opt.devices import LOADER, builtin_designs, sweep_tasks
from exo_opt.paths import REPO_ROOT
from exo_opt.regressor import tree_geometry
from exo_opt.scaling import BODY_MASS_RANGE_KG, HEIGHT_RANGE_M
from exo_opt.sweeps import linear, make_plan, parse_config
from exo_opt.sweeps import tasks as T
from exo_opt.sweeps.linear import BasisCache
from exo_opt.sweeps.task import point_values, state_for

TOL = 1e-9
PLANAR = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"
masses = st.floats(*BODY_MASS_RANGE_KG)
heights = st.floats(*HEIGHT_RANGE_M)
payloads = st.floats(0.0, 500.0)
SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _state(text, where=REPO_ROOT / "c.toml"):
    plan = make_plan(parse_config(text, where), sweep_tasks(), LOADER, tuple(builtin_designs()))
    state = state_for(plan.task, plan.model, plan.loader)
    state.bases = BasisCache()
    for k in ("_subject_torques", "_parameter_maps"):
        state.__dict__.pop(k, None)
    return state, [point_values(state, p) for p in plan.points]


def _close(got, want):
    scale = max(1.0, float(np.max(np.abs(want))))
    assert np.max(np.abs(got - want)) <= TOL * scale, (np.max(np.abs(got - want)), scale)


def _drake(state, p):
    """The per-point path's torques (N, nv): the point's own Context, springs taken out."""
    return T.series(state, p).tau


@lru_cache(maxsize=None)
def _glowinski_map(no_exo: bool):
    """A torques sweep of glowinski9 (with or without the exoskeleton), its first point and its SubjectTorques."""
    state, points = _state('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\n'
                           f'motion = "variant2"\nno_exo = {str(no_exo).lower()}\n[sweep.grid]\n'
                           'body_mass_kg = [60.0, 90.0]\nheight_m = [1.7]\n')
    p = points[0]
    motion = state.motion(p)
    smap = linear.subject_torques(state, p, motion, state.trajectory_key(p, motion))
    assert smap is not None  # glowinski9's scaling is the map's: no per-point fallback
    return state, p, smap


@pytest.mark.parametrize("no_exo", [False, True])
@SETTINGS
@given(mass=masses, height=heights)
def test_subject_torques_equal_drakes_per_point_torques(no_exo, mass, height):
    state, p, smap = _glowinski_map(no_exo)
    q = {**p, "body_mass_kg": mass, "height_m": height}
    _close(smap.torques(mass, height, None), _drake(state, q))


@lru_cache(maxsize=None)
def _payload_design(tmp: str):
    """glowinski9 with a [payload] in the hand (absolute model paths): subjects and payloads swept together."""
    src = REPO_ROOT / "exo_opt" / "devices" / "glowinski9" / "glowinski9.toml"
    text = src.read_text()
    for name in ("glowinski9_exo.sdf", "glowinski9_arm.sdf"):
        text = text.replace(f'"{name}"', f'"{src.parent / name}"')
    path = f"{tmp}/glowinski9_payload.toml"
    with open(path, "w") as f:
        f.write(text + '\n[payload]\nbody = "hand"\nmass_kg = 0.5\noffset_m = [0.02, 0.05, -0.01]\n')
    state, points = _state(f'[sweep]\ntask = "torques"\nmodel = "{path}"\n[sweep.fixed]\nsamples = 51\n'
                           'motion = "variant1"\n[sweep.grid]\nbody_mass_kg = [70.0]\nheight_m = [1.8]\n'
                           'payload_kg = [0.0, 2.0]\n')
    p = points[0]
    motion = state.motion(p)
    smap = linear.subject_torques(state, p, motion, state.trajectory_key(p, motion))
    assert smap is not None and smap.subject and smap.payload
    return state, p, smap


@SETTINGS
@given(mass=masses, height=heights, payload=payloads)
def test_subject_and_payload_torques_equal_drakes(tmp_path_factory, mass, height, payload):
    state, p, smap = _payload_design(str(tmp_path_factory.getbasetemp()))
    q = {**p, "body_mass_kg": mass, "height_m": height, "payload_kg": payload}
    _close(smap.torques(mass, height, payload), _drake(state, q))


@lru_cache(maxsize=None)
def _planar_map():
    state, points = _state(f'[sweep]\ntask = "torques"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "raise"\n'
                           'samples = 81\n[sweep.grid]\npayload_kg = [0.0, 1.0]\n')
    p = points[0]
    motion = state.motion(p)
    smap = linear.subject_torques(state, p, motion, state.trajectory_key(p, motion))
    assert smap is not None and smap.heights is None  # the model's own subject: a payload map only
    return state, p, smap


@SETTINGS
@given(payload=payloads)
def test_payload_torques_of_a_design_without_subject_table_equal_drakes(payload):
    state, p, smap = _planar_map()
    _close(smap.torques(None, None, payload), _drake(state, {**p, "payload_kg": payload}))


@pytest.mark.parametrize("exo", [True, False])
@SETTINGS
@given(mass=masses, height=heights)
def test_parameter_map_equals_drakes_parameters_of_a_subjects_context(exo, mass, height):
    """Every node parameter and joint-frame offset of the map is Drake's (CalcSpatialInertia, CalcRelativeTransform
    of a Context set by set_subject), numba kernel and numpy form alike."""
    from exo_opt.scaling import set_subject

    design = _glowinski_map(False)[0].design
    model = design.plant(exo)
    ctx = model.new_context()
    set_subject(design, model.plant, ctx, 77.7, 1.777)  # the map is read from some subject's Context
    maps = [linear.parameter_map(design, model.plant, ctx, True, False)]
    real = R.compiled_kernel
    try:
        R.compiled_kernel = lambda name: None
        maps.append(linear.parameter_map(design, model.plant, ctx, True, False))
    finally:
        R.compiled_kernel = real
    set_subject(design, model.plant, ctx, mass, height)
    drake, _ = tree_geometry(model.plant, ctx)
    s_m, s_L = mass / design.subject.reference_body_mass_kg, height / design.subject.reference_height_m
    for pmap in maps:
        m, h, I = (x[0] + s_m * x[1] for x in pmap.at([linear.REST, linear.SEGMENTS], [s_L]))
        r = pmap.offset[0] + s_L * pmap.offset[1]
        for got, want in ((m, drake.mass), (h, drake.first_moment), (I, drake.inertia), (r, drake.offset),
                          (pmap.rotation, drake.rotation)):
            assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


def test_another_scaling_law_falls_back_to_the_per_point_path(monkeypatch):
    """A model whose subjects do not scale as the map assumes (here set_subject scales the CoMs by s_L^2): the
    check against Drake refuses the map and every point reads its own Context, with the same results."""
    import exo_opt.scaling as scaling

    state, points = _state('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 41\n'
                           'motion = "variant1"\n[sweep.grid]\nheight_m = [1.6, 1.9]\nbody_mass_kg = [60.0, 90.0]\n')
    real = scaling.set_subject

    def other_law(design, plant, context, body_mass_kg, height_m):
        from pydrake.multibody.tree import SpatialInertia

        real(design, plant, context, body_mass_kg, height_m)
        s_L = height_m / design.subject.reference_height_m
        for name in design.subject.segments:  # the CoM once more x s_L: x s_L^2 in all
            body = plant.GetBodyByName(name)
            M = body.CalcSpatialInertiaInBodyFrame(context)
            central = M.Shift(M.get_com()).CalcRotationalInertia()
            body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
                M.get_mass(), M.get_com() * s_L, central))

    monkeypatch.setattr(scaling, "set_subject", other_law)
    batch = T.torques_batch(state, points)
    assert list(state._subject_torques.values()) == [None]  # the map was refused
    for p, b in zip(points, batch):
        assert not isinstance(b, BaseException), b
        want = T.torques_run(state, p)
        assert b.keys() == want.keys()
        for k in b:
            assert b[k] == pytest.approx(want[k], rel=1e-10, abs=1e-10), k


def test_batch_rows_are_chunk_independent_and_equal_the_series_path():
    """Each point's row is the same alone, in its chunk and reversed (bit for bit), and torques_batch's mapped
    summaries are the bits of the TorqueSeries the timing task builds from the same map."""
    state, points = _state('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 101\n'
                           'motion = "variant3"\n[sweep.grid]\nheight_m = [1.52, 1.77, 2.02]\n'
                           'body_mass_kg = [48.0, 71.5, 103.0, 160.0]\n')
    batch = T.torques_batch(state, points)
    assert T.torques_batch(state, points[::-1]) == batch[::-1]
    for p, b in zip(points, batch):
        assert T.torques_batch(state, [p]) == [b]
    for ts, b in zip(linear.torque_series(state, points), batch):
        assert T.torque_results(state, ts) == b


def test_a_passive_joint_over_its_tolerance_is_refused_on_every_point_with_the_per_point_message(monkeypatch):
    state, points = _state('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 41\n'
                           'motion = "variant1"\n[sweep.grid]\nheight_m = [1.6, 1.9]\nbody_mass_kg = [60.0, 90.0]\n')
    monkeypatch.setattr(state, "design", dataclasses.replace(state.design, actuators=state.design.actuators[1:]))
    batch = T.torques_batch(state, points)
    assert any(m is not None for m in state._subject_torques.values())  # the mapped path made the check
    for p, b in zip(points, batch):
        with pytest.raises(Exception) as want:
            T.torques_run(state, p)
        assert isinstance(b, Exception) and str(b) == str(want.value) and "passive joint z2" in str(b)


# ---------------------------------------------------------------- the kernels against their definitions

def _tree():
    design = _glowinski_map(False)[0].design
    model = design.plant(True)
    ctx = model.new_context()
    params, _ = tree_geometry(model.plant, ctx)
    return R.reduced_tree(model.plant), params, model.plant.num_velocities()


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), samples=st.integers(1, 700))
def test_rnea_sets_equals_rnea_set_by_set(seed, samples):
    """Each set of one call equals rnea() on that set's parameters (compiled and numpy), blocks of 512 crossed."""
    tree, params, nv = _tree()
    rng = np.random.default_rng(seed)
    q, v, a = (rng.normal(size=(samples, nv)) for _ in range(3))
    group = np.sort(rng.integers(0, 3, size=5))
    rot = np.stack([params.rotation] * 3)
    off = params.offset * rng.uniform(0.5, 1.5, size=(3, 1, 1))
    mass = params.mass * rng.uniform(0, 2, size=(5, 1))
    h = params.first_moment * rng.uniform(0, 2, size=(5, 1, 1))
    inertia = params.inertia * rng.uniform(0.5, 2, size=(5, 1, 1, 1))
    zero = np.zeros(nv)
    for kernel in ("auto", "numpy"):
        out = R.rnea_sets(tree, rot, off, group, mass, h, inertia, params.gravity, q, v, a, kernel=kernel)
        for s, g in enumerate(group):
            one = R.TreeParameters(rot[g], off[g], mass[s], h[s], inertia[s], params.gravity, zero, zero)
            want = R.rnea(tree, one, q, v, a, kernel=kernel)
            assert np.max(np.abs(out[s] - want)) <= 1e-12 * max(1.0, np.max(np.abs(want)))


def test_anchor_torques_compiled_equal_the_numpy_path(monkeypatch):
    state, p, smap = _glowinski_map(False)
    check, model, ctx, drake, pmap = linear._check_point(state, p, True, False)
    tree = R.reduced_tree(model.plant)
    scales = [0.7, 1.0, 1.2]
    got = linear._anchor_torques(tree, pmap, [linear.REST, linear.SEGMENTS], scales, drake, smap.traj)
    monkeypatch.setattr(R, "compiled_kernel", lambda name: None)
    want = linear._anchor_torques(tree, pmap, [linear.REST, linear.SEGMENTS], scales, drake, smap.traj)
    assert got.shape == want.shape == (7, *smap.shape)
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), N=st.integers(2, 300), n=st.integers(2, 9), K=st.integers(1, 12),
       P=st.integers(1, 40))
def test_weighted_summaries_have_the_bits_of_the_torque_series_summary(seed, N, n, K, P):
    """The fused kernel (points innermost) gives each point the bits of TorqueSeries.summary() (and of its three
    properties) of weighted_rows' torques, whatever the other points."""
    from exo_opt import _rnea_numba as K_
    from exo_opt.dynamics import TorqueSeries

    rng = np.random.default_rng(seed)
    c = rng.normal(size=(P, K))
    A = rng.normal(size=(K, N * n)) * 10 ** rng.uniform(-3, 3)
    v = rng.normal(size=(N, n))
    t = np.cumsum(rng.uniform(1e-3, 0.1, N))
    out = np.empty((P, 3, n))
    K_.weighted_summaries(c, A, v, t, out)
    tau = np.empty((P, N * n))
    K_.weighted_rows(c, A, tau)
    for k in range(P):
        x = tau[k].reshape(N, n)
        ts = TorqueSeries((), t, v, v, v, x, x * v)
        assert np.array_equal(out[k], np.array(ts.summary()))
        assert np.array_equal(out[k], np.array([ts.peak_abs_tau, ts.rms_tau, ts.peak_abs_power]))
        alone = np.empty((1, 3, n))
        K_.weighted_summaries(c[k:k + 1], A, v, t, alone)
        assert np.array_equal(alone[0], out[k])


@settings(max_examples=200, deadline=None)
@given(mass=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 300), st.booleans()),
       height=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(0.5, 2.5), st.booleans()))
def test_check_subject_fast_path_accepts_and_refuses_what_the_full_check_does(mass, height):
    """scaling.check_subject decides plain in-range floats at once (a population sweep checks every subject):
    the same verdict as its full check (booleans, non-numbers, NaN, inf, out of range refused, naming the input)."""
    import math

    from exo_opt.errors import ExoOptError
    from exo_opt.scaling import check_subject

    def ok(v, lo, hi):
        return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi

    want = ok(mass, *BODY_MASS_RANGE_KG) and ok(height, *HEIGHT_RANGE_M)
    try:
        check_subject(mass, height)
        got = True
    except ExoOptError as exc:
        got = False
        assert str(exc).startswith("body mass" if not ok(mass, *BODY_MASS_RANGE_KG) else "height")
    assert got == want


def test_without_numba_the_map_takes_numpy_and_gives_the_per_point_numbers(monkeypatch):
    """No compiled kernels (numba missing): the map, its anchors and the summaries run in numpy, same results."""
    monkeypatch.setattr(R, "compiled_kernels_available", lambda: False)
    state, points = _state('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\n'
                           'motion = "variant1"\n[sweep.grid]\nheight_m = [1.55, 1.85]\nbody_mass_kg = [52.0, 125.0]\n')
    batch = T.torques_batch(state, points)
    assert state._subject_torques and all(m is not None for m in state._subject_torques.values())
    for p, b in zip(points, batch):
        want = T.torques_run(state, p)
        assert b.keys() == want.keys()
        for k in b:
            assert b[k] == pytest.approx(want[k], rel=1e-10, abs=1e-10), k


def test_timing_batch_has_the_bits_of_the_per_series_rows_and_the_per_point_numbers():
    """timing_batch (peak speeds / accelerations once per timed motion, peak torques from the compiled summaries)
    gives the bits of timing_results on each point's TorqueSeries, and the per-point path's numbers."""
    state, points = _state('[sweep]\ntask = "timing"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 81\n'
                           'motion = "variant2"\n[sweep.grid]\nno_exo = [false, true]\n'
                           'subject = ["female_p05", "male_p95"]\n')
    batch = T.timing_batch(state, points)
    assert [T.timing_results(state, ts) for ts in linear.torque_series(state, points)] == batch
    for p, b in zip(points, batch):
        want = T.timing_run(state, p)
        assert b.keys() == want.keys()
        for k in b:
            assert b[k] == pytest.approx(want[k], rel=1e-10, abs=1e-10), k
