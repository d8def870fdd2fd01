"""The lan synthesis' results verified on their own output (exo_opt/devices/lan/synthesis_verify.py): a dense check of
every sample of the ROM (assembly, a monotone slider map, the map's range as the stroke used, every margin), not only
the solver's 16 x 10 grid; the reported ROM-min torques are the dense minima."""

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from exo_opt.devices.lan import mechanism as lan
from exo_opt.devices.lan import synthesis as syn
from exo_opt.devices.lan import synthesis_verify as sv

SET = syn.SynthSettings(starts=0)
BASE = lan.table2_design()
# A pitch design SLSQP ended at (lan2's experiment with a -10 non-assembly sentinel, start lhs4 of 12, seed 0;
# /tmp/lan3/findspur.py): every constraint of the 16-point grid holds and its grid ROM-min is 41.88 N·m, above the
# work bound F S / ROM = 33.8 N·m, because its slider map folds back between grid points (78.7 mm of travel for
# D_p(75) - D_p(-20) = 63 mm) and its torque dips to ~0 between them.
SPURIOUS_P = (83.053664, 100.0, 63.097575, 180.0, 66.94229, 64.331598)
ROM_P = np.radians(lan.ROM_THETA_P_DEG[1] - lan.ROM_THETA_P_DEG[0])
ROM_Y = np.radians(lan.ROM_THETA_Y_DEG[1] - lan.ROM_THETA_Y_DEG[0])


@pytest.fixture(scope="module")
def study_result():
    from exo_opt.devices.lan import study

    s = study._synthesis_settings()
    return s, syn.synthesize(s)


def test_spurious_grid_feasible_design_is_refused():
    """Accepted by the optimisation grid's check alone (what main reported as feasible), refused by the dense check
    naming the chain, the constraint and the value found."""
    d = syn.with_vector(BASE, syn.PITCH_VARS, SPURIOUS_P)
    grid_obj, grid_ok, _ = syn.chain_objective(d, "pitch", SET)
    assert grid_ok and grid_obj > SET.force_n * SET.stroke_m / ROM_P  # the grid check passed it, above the work bound
    obj, ok, info = syn.verified_objective(d, "pitch", SET)
    assert not ok
    assert info["violation"].startswith("pitch: ") and "stroke used" in info["violation"] and "78.72 mm" in info["violation"]
    assert info["D_range_mm"] > 78.0
    assert obj < 1.0  # the dense minimum finds the dip the grid stepped over
    s = syn.summary(d, SET)
    assert not s["pitch"]["feasible"] and s["pitch"]["violation"] == info["violation"]


def test_a_margin_failing_between_grid_points_names_the_constraint_the_value_and_the_angle(study_result):
    """The study's optimum with a joint margin it does not keep: the refusal names the chain, the constraint, the
    value found and where (degrees)."""
    s, res = study_result
    worse = syn.SynthSettings(starts=0, joint_margin_deg=30.0)
    v = sv.verify(res.design, "yaw", worse)
    assert not v.ok and v.violation.startswith("yaw: ") and "margin" in v.violation
    assert "theta_p = " in v.violation and "theta_y = " in v.violation and "needs >= 30 deg" in v.violation


def test_study_optimum_passes_and_its_minima_are_the_converged_dense_minima(study_result):
    """Verified feasible; the reported minima are no more than the grid's and within 1e-5 relative of a brute-force
    minimum on a far denser grid (6401 / 761 x 881 samples, 4x / 5x the check's density), never above it beyond
    round-off (the refinement finds points between the brute-force samples)."""
    from dataclasses import replace

    s, res = study_result
    assert res.pitch.feasible and res.yaw.feasible and not res.pitch.violation and not res.yaw.violation
    for chain, r in (("pitch", res.pitch), ("yaw", res.yaw)):
        v = sv.verify(res.design, chain, s)
        assert v.ok and v.min_torque_nm == r.objective_nm and r.objective_nm <= r.grid_objective_nm, chain
        with np.errstate(all="ignore"):
            if chain == "pitch":
                brute = np.min(syn.pitch_terms(res.design, s, tp=np.radians(np.linspace(*lan.ROM_THETA_P_DEG, 6401)))[0])
            else:
                brute = np.min(syn.yaw_terms(res.design, replace(s, n_p=761, n_y=881))[0])
        assert brute * (1 - 1e-5) <= v.min_torque_nm <= brute * (1 + 1e-12), (chain, v.min_torque_nm, brute)
        assert abs(v.stroke_used_mm - s.stroke_m / lan.MM) < 1e-3, chain  # both chains use the whole 63 mm


offsets = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=8, max_size=8)
ANCHORS = {"pitch": [(42.89, 100.0, 42.17, 300.0, 69.63, 69.42), tuple(syn.vector_of(BASE, syn.PITCH_VARS)), SPURIOUS_P],
           "yaw": [(32.88, 61.30, 30.37, 50.78, 88.97, 42.32, 90.0, 12.49), tuple(syn.vector_of(BASE, syn.YAW_VARS))]}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(offsets, st.sampled_from(["pitch", "yaw"]), st.integers(0, 2), st.floats(0.05, 5.0))
def test_dense_minimum_never_above_the_grid_and_verified_results_keep_the_work_bound(off, chain, anchor, size):
    """Random designs near the study's optimum, Table 2 and the spurious pitch design, that keep every constraint of
    the optimisation grid (stroke relaxed to 100 mm so that more of them do): the dense minimum is never above the
    grid's, and every verified one keeps the work bound min torque <= F x (stroke used) / ROM span (virtual work:
    the mean of F dD/dtheta along theta over the span is F times D's change, at most its range)."""
    names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
    x = np.array(ANCHORS[chain][anchor % len(ANCHORS[chain])]) + size * np.array(off[: len(names)])
    lo = np.array([syn.BOUNDS[k][0] for k in names])
    hi = np.array([syn.BOUNDS[k][1] for k in names])
    assume(np.all(x >= lo) and np.all(x <= hi))
    s = syn.SynthSettings(starts=0, stroke_m=0.1)
    d = syn.with_vector(BASE, names, x)
    with np.errstate(all="ignore"):
        grid_obj, grid_ok, _ = syn.chain_objective(d, chain, s)
        assume(grid_ok)
        obj, ok, info = syn.verified_objective(d, chain, s)
        if chain == "pitch":  # the check's own samples, without its refinement or its inclusion of the grid's values
            raw = np.min(syn.pitch_terms(d, s, tp=np.radians(np.linspace(*lan.ROM_THETA_P_DEG, sv.PITCH_DENSE)))[0])
        else:
            raw = np.min(syn.yaw_terms(d, syn.SynthSettings(starts=0, stroke_m=0.1, n_p=sv.YAW_DENSE[0], n_y=sv.YAW_DENSE[1]))[0])
    assert raw <= grid_obj * (1 + 1e-12)  # the dense samples hold the grid's (up to round-off)
    assert obj <= raw and obj <= grid_obj and info["grid_min_torque_Nm"] == grid_obj
    if ok:
        span = ROM_P if chain == "pitch" else ROM_Y
        assert obj <= s.force_n * info["D_range_mm"] * lan.MM / span * (1 + 1e-9)
        assert info["D_range_mm"] <= s.stroke_m / lan.MM + 1e-3
    else:
        assert info["violation"].startswith(chain + ": ")


def test_every_synthesis_run_is_verified(study_result):
    """No run is reported feasible that the dense check refuses, and every infeasible run says why."""
    s, res = study_result
    for chain, r in res.runs:
        v = sv.verify(syn.with_vector(BASE, r.names, r.x), chain, s)
        assert r.feasible == (v.ok and syn.chain_objective(syn.with_vector(BASE, r.names, r.x), chain, s)[1]), (chain, r.start)
        assert r.feasible == (r.violation == ""), (chain, r.start)
        if r.feasible:
            span = ROM_P if chain == "pitch" else ROM_Y
            assert r.objective_nm <= s.force_n * s.stroke_m / span * (1 + 1e-9), (chain, r.start)
