"""The timing–sizing loop (exo_opt.actuators.sizing_loop): the fixed point is reached and meets T, checked again
here on fresh Contexts with the datasheet formulas; unreachable durations are refused with the joint, the limit
and the duration that can be reached; the least-scale motion keeps its scaled region and is the least one."""

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import exo_opt.actuators.sizing_loop as loop
from exo_opt.actuators.drive import DriveConstraints
from exo_opt.actuators.sizing import JointOptions, prepare_drives, size_bases, build_bases
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.motion.timing import TOPPRA_MARGIN, Timing
from exo_opt.pipeline import fastest_motion, motion_trajectory, set_drive_masses

DESIGN = g9.design()
SAMPLES = 101
KIN = loop.kinematic_timing(20.0)
TOL = 1e-6  # the selection's margin tolerance (select.MARGIN_TOL)


@pytest.fixture(scope="module")
def drive_sets():
    return prepare_drives(DESIGN)


@pytest.fixture(scope="module")
def variant2_loop(drive_sets):
    return loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 1.3, drive_sets, KIN, samples=SAMPLES)


def fresh_torques(drives: dict, q, v, a):
    """τ on a NEW Context with the drives' masses and rotor inertias set here by hand (not by the pipeline)."""
    plant = DESIGN.plant()
    ctx = plant.new_context()
    set_drive_masses(DESIGN, plant.plant, ctx, {k: d.mass for k, d in drives.items()})
    for k, d in drives.items():
        plant.set_rotor_inertia(ctx, DESIGN.actuator(k).joint, d.motor.rotor_inertia + (d.gearhead.inertia or 0.0),
                                d.ratio)
    return inverse_dynamics(plant.plant, ctx, q, v, a)


def within_envelope(drives: dict, q, v, a, scale: float = 1.0) -> float:
    """The largest use of the drives' operating region scaled by `scale` (<= 1: inside), over every sample."""
    tau = fresh_torques(drives, q, v, a)
    worst = 0.0
    for k, d in drives.items():
        j = DESIGN.plant().joint_index(DESIGN.actuator(k).joint)
        w0, t_line = d.speed_torque_line
        w, t = np.abs(v[:, j]), np.abs(tau[:, j])
        worst = max(worst, float(np.max(t / (scale * d.peak_torque))), float(np.max(w / (scale * d.speed_limit))),
                    float(np.max(w / (scale * w0) + t / (scale * t_line))))
    return worst


def test_fixed_point_is_reached_and_meets_T(variant2_loop, drive_sets):
    r, T = variant2_loop, 1.3
    assert r.converged and r.steps[0].action == "start" and "fixed point" in r.reason
    kept = [s for s in r.steps if s.accepted]
    masses = [s.result.total_mass_kg for s in kept]
    assert all(b < a for a, b in zip(masses, masses[1:]))  # every kept step is strictly lighter
    assert r.result.total_mass_kg == masses[-1] < r.start_mass_kg  # here the loop saves mass over the cosine start
    for s in kept:
        assert all(d <= T for d in s.fastest_s.values()) and all(t.duration_s <= T for t in s.sized_for)
    drives = r.result.drives
    # re-timed with their envelopes on a new Context: the fastest motion meets T and keeps every envelope
    fm = fastest_motion(DESIGN, DESIGN.motion("variant2"), drives, 20.0, 401)
    assert fm.series.t[-1] <= T
    assert within_envelope(drives, fm.series.q, fm.series.v, fm.series.a) <= 1 + TOL
    # every sizing check of the final drives at every sample of the motion they were sized for
    b = r.final_step.bases[0]
    tau = fresh_torques(drives, b.traj.q, b.traj.v, b.traj.a)
    for k, d in drives.items():
        j = DESIGN.plant().joint_index(DESIGN.actuator(k).joint)
        rms = math.sqrt(np.trapezoid(tau[:, j] ** 2, b.traj.t) / b.traj.t[-1])
        assert np.max(np.abs(tau[:, j])) <= d.peak_torque * (1 + TOL) and rms <= d.continuous_torque * (1 + TOL), k
    assert within_envelope(drives, b.traj.q, b.traj.v, b.traj.a) <= 1 + TOL
    assert all(c.feasible for c in r.checks.values())
    # the fixed point, recomputed: sizing for the least-scale motion of the final drives is not lighter (or the
    # lighter drives it gives do not admit T)
    lam, res = loop.least_scale_motion(DESIGN, DESIGN.motion("variant2"), drives, T, KIN, SAMPLES)
    again = loop._size_trajectories(drive_sets, DESIGN, [(DESIGN.motion("variant2"), res, None)], KIN, "sequential",
                                    25.0, 6)[0]
    admits = fastest_motion(DESIGN, DESIGN.motion("variant2"), again.drives, 20.0, SAMPLES).series.t[-1] <= T
    assert not (again.total_mass_kg < r.result.total_mass_kg * (1 - 1e-9) and admits)


def test_loop_json_from_the_cli(cli):
    code, out, err = cli("size", "glowinski9", "--motions", "variant3", "--duration-max", 2, "--max-acc", 20,
                         "--samples", SAMPLES, "--json")
    assert code == 0, err
    obj = json.loads(out)
    lp = obj["loop"]
    assert lp["converged"] and lp["final_mass_kg"] == obj["total_mass_kg"] <= lp["start_mass_kg"]
    assert lp["steps"][0]["sized_for"]["variant3"]["law"] == "cosine"
    assert obj["fastest"]["variant3"]["duration_s"] <= 2.0 and obj["timings"]["variant3"]["duration_s"] <= 2.0
    assert all(v["feasible"] for v in lp["verified"].values())
    assert all(v["n_feasible"] >= 1 for v in obj["joints"].values())  # the reported sizing counts its drives


def test_three_samples_need_no_tightening_since_sizing_sees_the_dense_grid(drive_sets):
    # issue 26 item 3: sizing verifies on the timing law's dense grid, so 3 output samples size the same drives
    r = loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 1.5, drive_sets, loop.kinematic_timing(50.0),
                               samples=3)
    assert r.steps[0].fastest_s["variant2"] <= 1.5 and r.fastest[0].duration_s <= 1.5


def test_tightening_when_the_start_drives_cannot_make_T(drive_sets, monkeypatch):
    # sized on 3 samples ALONE (both ends and the middle; the dense grid switched off here, as sizing did before
    # issue 26) the cosine start misses its acceleration peaks: its drives then need 1.52 s for what must take
    # 1.5 s; one sizing for the least enlargement of their region fixes it
    from exo_opt.actuators import torque_basis as tb

    monkeypatch.setattr(tb, "sizing_trajectory", lambda path, traj, points=None: traj)
    r = loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 1.5, drive_sets, loop.kinematic_timing(50.0),
                               samples=3)
    assert r.steps[0].fastest_s["variant2"] > 1.5
    assert r.steps[1].action == "tighten" and r.steps[1].accepted and r.steps[1].scale["variant2"] > 1.0
    assert r.fastest[0].duration_s <= 1.5
    monkeypatch.setattr(loop, "MAX_TIGHTEN", 0)
    with pytest.raises(ExoOptError, match=r"after 0 enlargements the drives make motion variant2 in 1\.5\d* s, "
                                          r"held back by .*z\d: the torque envelope of drive .*; the kinematic limits "
                                          r"alone allow 0\.\d+ s"):
        loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 1.5, drive_sets, loop.kinematic_timing(50.0),
                               samples=3)


def test_start_law_breaking_a_limit_starts_from_the_fastest_motion(drive_sets):
    # cosine over 1.1 s needs 3.97 rad/s at z5 (> 3 rad/s): the loop starts from toppra under the kinematic limits
    r = loop.size_for_duration(DESIGN, [DESIGN.motion("variant3")], 1.1, drive_sets, KIN, samples=SAMPLES)
    start = r.steps[0].sized_for[0]
    assert start.law == "toppra" and "cosine at 1.1 s breaks a limit (z5 needs 3.967 rad/s" in start.how
    assert start.duration_s == pytest.approx(r.kinematic_s["variant3"])
    assert r.fastest[0].duration_s <= 1.1 and r.result.total_mass_kg < r.start_mass_kg


def test_unreachable_duration_is_refused_with_the_reachable_one(cli, drive_sets):
    kin = motion_trajectory(DESIGN, DESIGN.motion("variant1"), Timing("toppra", None, 20.0), SAMPLES).t[-1]
    with pytest.raises(ExoOptError, match=rf"no straight-path motion of 0.5 s or less meets the kinematic limits; the "
                                          rf"fastest takes {kin:.4g} s, held back by z4: acceleration limit 20 rad/s².*z4: velocity limit 3 rad/s.*"
                                          rf"give --duration-max {kin:.4g} or more"):
        loop.size_for_duration(DESIGN, [DESIGN.motion("variant1")], 0.5, drive_sets, KIN, samples=SAMPLES)
    code, out, err = cli("size", "glowinski9", "--duration-max", 0.5, "--max-acc", 20, "--samples", SAMPLES)
    assert code == 2 and out == "" and err.count("\n") == 1 and f"the fastest takes {kin:.4g} s" in err


def test_no_drive_at_any_duration_is_refused(cli):
    # a reflected-inertia cap of 0.005 kg·m² leaves z4 no drive for variant 2 at any duration
    sets = prepare_drives(DESIGN, options={"z4": JointOptions(constraints=DriveConstraints(
        max_reflected_inertia_kg_m2=0.005))})
    with pytest.raises(ExoOptError, match=r"--duration-max 2: joint 'z4_shoulder_flexion': no drive .* fits; binding "
                                          r"requirement .*; the catalog fits the start law at no duration up to 60 s"):
        loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 2.0, sets, KIN, samples=SAMPLES)


def test_shortest_start_duration_search(drive_sets, monkeypatch):
    # with a sizing that fits exactly from 2.37 s on, the search from 1 s returns a duration in [2.37, 2.37·1.02]
    def fake(ds, bases, *a, **k):
        if bases[0].traj.t[-1] < 2.37:
            raise ExoOptError("too fast")
        return None

    monkeypatch.setattr(loop, "size_bases", fake)
    found = loop.shortest_start_duration(DESIGN, [DESIGN.motion("variant1")], drive_sets,
                                         {"variant1": Timing("cosine")}, 11, "sequential", 25.0, 6, 1.0)
    assert 2.37 <= found <= 2.37 / 0.98


@pytest.fixture(scope="module")
def cosine_drives(drive_sets):
    bases = build_bases(DESIGN, ["variant1"], SAMPLES)
    return size_bases(drive_sets, bases).drives


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(T=st.floats(0.7, 2.5))  # variant 1 takes at least 0.674 s at 20 rad/s² and 3 rad/s
def test_least_scale_motion_keeps_its_region_and_is_the_least(cosine_drives, T):
    motion = DESIGN.motion("variant1")
    lam, res = loop.least_scale_motion(DESIGN, motion, cosine_drives, T, KIN, SAMPLES)
    target = T * (1 - loop.DURATION_RTOL)
    s = res.series
    assert s.t[-1] <= target
    assert within_envelope(cosine_drives, s.q, s.v, s.a, lam) <= 1 + 2 * TOPPRA_MARGIN
    # the least: a region smaller by twice the search's tolerance is slower, unless the motion already lasts
    # within 2·DURATION_RTOL of T (the search's other stop)
    if s.t[-1] < T * (1 - 2 * loop.DURATION_RTOL):
        smaller = loop.fastest(DESIGN, motion, cosine_drives, KIN, SAMPLES, lam * (1 - 2 * loop.SCALE_RTOL))
        assert smaller is None or smaller.series.t[-1] > target


def test_a_memo_across_loops_answers_only_questions_asked_before(drive_sets, monkeypatch):
    # size_for_duration(memo=...): the fastest motion of drives met before (same design, motion, drives, timing,
    # samples) is taken from the memo, everything else is timed; the loops' results are the same bits as without it
    calls = []
    real = loop.fastest

    def counted(design, motion, drives, timing, samples, scale=1.0):
        calls.append((motion.name, tuple(sorted((a, d.id) for a, d in drives.items())), scale))
        return real(design, motion, drives, timing, samples, scale)

    monkeypatch.setattr(loop, "fastest", counted)

    def summary(lr):
        return (lr.result.total_mass_kg, lr.reason, [(s.step, s.action, dict(s.scale), dict(s.fastest_s), s.note)
                                                      for s in lr.steps],
                [(f.duration_s, f.series.tau.tobytes()) for f in lr.fastest],
                [b.base.tobytes() for b in lr.final_step.bases])

    runs = {}
    for memo in (None, {}):
        calls.clear()
        runs[memo is None] = [summary(loop.size_for_duration(DESIGN, [DESIGN.motion("variant1")], T, drive_sets, KIN,
                                                             samples=SAMPLES, memo=memo)) for T in (1.1, 1.5)]
        runs[(memo is None, "calls")] = list(calls)
    assert runs[True] == runs[False]
    fresh, kept = runs[(True, "calls")], runs[(False, "calls")]
    assert set(kept) == set(fresh)  # the same questions
    # the 1.5 s loop starts from drives the 1.1 s loop timed already: asked once with the memo, twice without
    assert len(kept) < len(fresh), (len(kept), len(fresh))


def test_count_false_is_the_same_loop_without_the_catalog_counts(drive_sets, variant2_loop):
    # size_for_duration(count=False) (the timing study's loops): the same steps, drives, masses, bindings, fastest
    # motions and verification; only the final selections' feasible-drive counts are not made
    lr = loop.size_for_duration(DESIGN, [DESIGN.motion("variant2")], 1.3, drive_sets, KIN, samples=SAMPLES, count=False)
    ref = variant2_loop
    assert lr.result.total_mass_kg == ref.result.total_mass_kg
    for a, sel in ref.result.selections.items():
        got = lr.result.selections[a]
        assert (got.best.drive_id, got.best.binding, got.best.margins) == (sel.best.drive_id, sel.best.binding,
                                                                           sel.best.margins)
        assert sel.n_feasible is not None and sel.n_feasible >= 1 and got.n_feasible is None
    assert [(s.step, s.action, s.accepted, s.note, dict(s.fastest_s)) for s in lr.steps] == \
        [(s.step, s.action, s.accepted, s.note, dict(s.fastest_s)) for s in ref.steps]
    assert [(f.duration_s, f.binding, f.series.tau.tobytes()) for f in lr.fastest] == \
        [(f.duration_s, f.binding, f.series.tau.tobytes()) for f in ref.fastest]
    assert {a: c.margins for a, c in lr.checks.items()} == {a: c.margins for a, c in ref.checks.items()}
    assert lr.result.timings == ref.result.timings and lr.reason == ref.reason
