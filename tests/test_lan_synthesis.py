"""Dimensional synthesis of the lan shoulder (seed 004): objective, constraints, Table 2 beside the optimum."""

import json

import numpy as np

from exo_opt.devices.lan import mechanism as lan
from exo_opt.devices.lan import synthesis as syn

SET = syn.SynthSettings(starts=0)


def test_table2_needs_more_than_63mm_in_yaw():
    s = syn.summary(lan.table2_design(), SET)
    assert s["pitch"]["feasible"]
    assert not s["yaw"]["feasible"] and abs(s["yaw"]["D_range_mm"] - 65.39) < 0.05  # Table 2: 40.82 + 24.57


def test_min_torque_is_bounded_by_work_conservation():
    """min <= mean and mean = F S / range: no design beats F S / range (pitch, at theta_y = 0)."""
    res = syn.synthesize(SET)
    bound = SET.force_n * SET.stroke_m / np.radians(95.0)
    assert res.pitch.feasible and res.yaw.feasible
    assert res.pitch.objective_nm <= bound * (1 + 1e-6)
    # the local run from Table 2 improves its ROM-min torque (Table 2 is not a local optimum of J)
    t2 = syn.summary(lan.table2_design(), SET)
    assert res.pitch.objective_nm > t2["pitch"]["min_torque_Nm"] + 1.0
    # the optimum satisfies its constraints on a finer grid too (grid 16 x 10 -> 40 x 30): margins > 0 up to 0.5 deg
    fine = syn.SynthSettings(n_p=40, n_y=30)
    for chain in ("pitch", "yaw"):
        _, ok, info = syn.chain_objective(res.design, chain, fine)
        assert info["worst_constraint"] > -0.05, chain


def test_synth_cli_json(cli):
    code, out, err = cli("synth", "lan", "--starts", 0, "--json")
    assert code == 0, err
    r = json.loads(out)
    assert set(r["optimum"]) == set(r["table2"]) and r["optimum_summary"]["objective_Nm"] >= r["table2_summary"]["objective_Nm"]


def test_optimum_is_force_invariant():
    """Issue 26 item 5: torques are F times a function of the dimensions and no constraint depends on
    F, so the optimal dimensions cannot depend on the motor force. The solvers see the problem at one
    reference force (synthesis.F_REF_N); here the dimensions must be identical for forces from 1e-9 N
    to the largest motor force, and the torque per newton equal to round-off (1e-12 relative)."""
    syn._POSED.clear()
    ref = syn.synthesize(SET)
    per_newton = (ref.pitch.objective_nm + ref.yaw.objective_nm) / SET.force_n
    for force in (1e-9, 1.0, 100.0, lan.MAX_MOTOR_FORCE_N):
        syn._POSED.clear()  # solved afresh, not the kept solve of another force
        res = syn.synthesize(syn.SynthSettings(starts=0, force_n=force))
        assert res.pitch.x == ref.pitch.x and res.yaw.x == ref.yaw.x, force
        assert res.pitch.feasible and res.yaw.feasible
        got = (res.pitch.objective_nm + res.yaw.objective_nm) / force
        assert abs(got - per_newton) <= 1e-12 * per_newton, force
        # the reported torques are the user's force's: the runs' objectives too
        assert all(abs(r.objective_nm / force - q.objective_nm / SET.force_n) <= 1e-12 * abs(q.objective_nm / SET.force_n)
                   for (_, r), (_, q) in zip(res.runs, ref.runs) if np.isfinite(q.objective_nm))
        s = syn.summary(res.design, syn.SynthSettings(starts=0, force_n=force))  # the design's own torques
        assert abs(s["objective_Nm"] - res.pitch.objective_nm - res.yaw.objective_nm) <= 1e-12 * s["objective_Nm"]


def test_latin_hypercube_is_scipys_bit_for_bit():
    """synthesis.latin_hypercube is written out only to spare the scipy.stats import: the same points as
    scipy.stats.qmc.LatinHypercube(d, seed=seed).random(n), bit for bit, for the sizes the synthesis draws."""
    from scipy.stats import qmc

    for d, n, seed in ((6, 32, 0), (8, 32, 0), (8, 96, 7), (6, 4000, 2**32 - 1), (1, 1, 3)):
        ours = syn.latin_hypercube(d, n, seed)
        ref = qmc.LatinHypercube(d=d, seed=seed).random(n)
        assert ours.shape == ref.shape and ours.tobytes() == ref.tobytes(), (d, n, seed)


def test_local_run_ends_where_a_restart_no_longer_moves():
    """_local restarts SLSQP from its own end point until it stops moving: its result is a fixed point of
    one more polish (no improvement beyond SLSQP's ftol, 1e-8 on t/10 -> 1e-7 N·m) and satisfies every grid
    constraint; from Table 2 the restart improves on a single SLSQP run (yaw: the first run stops early)."""
    base = lan.table2_design()
    settings = syn._posed(syn.SynthSettings(starts=0))
    for chain, names in (("pitch", syn.PITCH_VARS), ("yaw", syn.YAW_VARS)):
        lo = np.array([syn.BOUNDS[k][0] for k in names], float)
        hi = np.array([syn.BOUNDS[k][1] for k in names], float)
        r = syn._local(base, chain, syn.vector_of(base, names), settings, "table2")
        assert r.feasible, chain
        with np.errstate(all="ignore"):
            again, _ = syn._polish(base, chain, names, np.array(r.x), settings, lo, hi)
            obj, ok, info = syn.chain_objective(syn.with_vector(base, names, again), chain, settings)
            once, _ = syn._polish(base, chain, names, syn.vector_of(base, names), settings, lo, hi)
            obj_once, _, _ = syn.chain_objective(syn.with_vector(base, names, once), chain, settings)
        assert obj <= r.grid_objective_nm + 1e-7, chain  # SLSQP's objective is the grid's
        assert r.grid_objective_nm >= obj_once - 1e-9, chain
        assert r.objective_nm <= r.grid_objective_nm, chain  # the reported one is the dense check's minimum
        _, _, info = syn.chain_objective(syn.with_vector(base, names, r.x), chain, settings)
        assert info["worst_constraint"] >= -1e-6, chain


def test_study_optimum_keeps_every_constraint_at_every_sample():
    """The study's synthesis (Table 2 + STUDY_STARTS Latin-hypercube starts per chain): the chosen runs are
    feasible, their grid ROM-min torque is the minimum of positive torques over the grid, every grid constraint
    holds (chain_objective's feasibility: >= -1e-6, SLSQP's constraint tolerance at the ends included), the
    reported ROM-min torque is the dense check's (synthesis_verify.py) and no more than the grid's, and no
    feasible run of a chain beats the chosen one."""
    from exo_opt.devices.lan import study

    settings = study._synthesis_settings()
    res = syn.synthesize(settings)
    for chain, best in (("pitch", res.pitch), ("yaw", res.yaw)):
        obj, ok, info = syn.chain_objective(res.design, chain, settings)
        assert ok and best.feasible and obj == best.grid_objective_nm and best.objective_nm <= obj, chain
        assert best.violation == "", chain
        assert info["worst_constraint"] >= -1e-6, chain
        terms = syn.pitch_terms(res.design, settings) if chain == "pitch" else syn.yaw_terms(res.design, settings)
        assert np.all(np.isfinite(terms[0])) and np.all(terms[0] > 0), chain
        assert np.min(terms[0]) == obj, chain
        assert all(r.objective_nm <= best.objective_nm for c, r in res.runs if c == chain and r.feasible), chain


def test_synth_api_refuses_a_force_or_stroke_that_is_not_a_number(cli):
    """hos review: exo_opt.synthesize("lan", motor_force_N=True) ran at 1 N (settings said `true`) and a string
    stroke ended in a TypeError; both are one ExoOptError naming the keyword (the declared quantity), before any
    solve, and the command names its flag for the same value."""
    import pytest

    from exo_opt.devices.lan.cmd_synth import synth
    from exo_opt.errors import ExoOptError

    for kw, name in ((dict(motor_force_N=True), "motor_force_N"), (dict(stroke_mm="63"), "stroke_mm"),
                     (dict(starts=2.5), "starts"), (dict(motor_force_N=float("nan")), "motor_force_N")):
        with pytest.raises(ExoOptError, match=f"^{name}: .* is not (a number|finite|a whole number): give a "):
            synth(starts=0, **kw) if "starts" not in kw else synth(**kw)
    code, out, err = cli("synth", "lan", "--stroke", "abc")
    assert code == 2 and out == "" and "--stroke" in err and "give a finite number of mm in [5, 500]" in err


def test_synth_options_left_out_or_none_take_the_declared_defaults():
    """None is "not set" for every declared quantity (exo_opt.quantities): the defaults of synthesis.QUANTITIES,
    which are the seed's motor (Haydon size 23, 890 N, 63 mm stroke) and SynthSettings' own defaults."""
    from exo_opt.devices.lan import synthesis as syn

    by_name = {q.name: q.default for q in syn.QUANTITIES}
    d = syn.SynthSettings()
    assert by_name == {"motor_force_N": d.force_n, "stroke_mm": d.stroke_m * 1e3, "starts": d.starts, "seed": d.seed}


def test_yaw_terms_shared_axes_are_the_separate_functions_bit_for_bit():
    """yaw_terms computes axis 5 once and f2, theta5 and the u2-u5 arc together (spherical.yaw_rate_theta5_arc):
    the same numbers, NaNs included, as f12, joint_angles and arc_u2_u5 called separately (as yaw_terms did), for
    random designs inside the bounds (most do not assemble everywhere), one by one and as a batch."""
    from exo_opt.linkages import spherical as sp
    from exo_opt.linkages import slider_crank as sc

    def separate(design, settings):  # yaw_terms before the sharing
        TP, TY = syn._grid(settings)
        yc = design.yaw_slider_crank()
        ch = lan.yaw_chain(design, TP, TY, yc)
        batch = np.shape(ch.s_y)[:-2]
        m5 = design.five_r
        _, f2 = sp.f12(m5, TP, TY, ch.theta2)
        torque = settings.force_n / (f2 * sc.crank_rate(yc, ch.theta2y, ch.theta3y))
        _, th5 = sp.joint_angles(m5, TP, TY, ch.theta2)
        th5n = np.degrees(th5) * lan.FORWARD_MODE
        reach = np.degrees(design.alpha24 + design.alpha45 - sp.arc_u2_u5(m5, TP, TY))
        dead, perp = sc.margins_deg(ch.theta2y, ch.theta3y)
        m = settings.joint_margin_deg
        cons = syn._rows(batch, (th5n - m) / 10, (180 - m - th5n) / 10, (reach - m) / 10, (dead - m) / 10,
                         (perp - m) / 10, syn.R4_MAX_M - abs(yc.r4))
        return np.reshape(torque, batch + (-1,)), cons, np.reshape(ch.s_y, batch + (-1,))

    rng = np.random.default_rng(11)
    base, settings = lan.table2_design(), syn.SynthSettings(n_p=7, n_y=5)
    lo = np.array([syn.BOUNDS[k][0] for k in syn.YAW_VARS], float)
    hi = np.array([syn.BOUNDS[k][1] for k in syn.YAW_VARS], float)
    X = rng.uniform(lo, hi, (30, len(lo)))
    X[0] = syn.vector_of(base, syn.YAW_VARS)
    with np.errstate(all="ignore"):
        designs = [syn.with_vector(base, syn.YAW_VARS, x) for x in X[:6]] + [syn.with_vectors(base, syn.YAW_VARS, X, 2)]
        for d in designs:
            for got, ref in zip(syn.yaw_terms(d, settings), separate(d, settings)):
                assert got.shape == ref.shape and got.tobytes() == ref.tobytes()
    assert np.isfinite(designs[-1].alpha24).all() and np.isnan(separate(designs[-1], settings)[0]).any()
