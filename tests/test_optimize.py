"""Minimum-effort motion in a corridor with bounded jerk (Drake MathematicalProgram) on glowinski9."""

import numpy as np
import pytest

from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.motion.limits import Limits
from exo_opt.motion.optimize import (DEFAULT_CORRIDOR_DEG, default_jerk_limit, derivative_control_maps,
                                     effort_problem, min_effort_trajectory, spline_path)
from exo_opt.motion.profiles import cosine_path, minimum_jerk_path
from exo_opt.motion.timing import Timing
from exo_opt.numerics import finite_difference_jacobian
from exo_opt.pipeline import endpoints, timed

DEG = np.pi / 180


@pytest.fixture(scope="module")
def setup():
    model = g9.load(True)
    q0, q1 = endpoints(model, g9.design().motion("variant1"))
    lo, hi = model.lower, model.upper
    ctx = model.new_context()
    res = min_effort_trajectory(model.plant, ctx, q0, q1, 2.0, np.abs(q1 - q0) > 0, lo, hi, 3.0, out_samples=401)
    return model, ctx, q0, q1, lo, hi, res


def effort(model, ctx, path, n=4001):
    t = np.linspace(0, path.duration, n)
    tau = inverse_dynamics(model.plant, ctx, *path.state(t))
    return float(np.trapezoid(np.sum(tau**2, axis=1), t))


def test_optimum_beats_the_cosine_and_minimum_jerk_laws(setup):
    model, ctx, q0, q1, lo, hi, res = setup
    assert res.effort <= res.effort_initial  # the solver starts from the fit of the cosine profile
    # measured densely (4001 samples), the optimum needs less effort than both fixed-shape laws of 2 s
    opt = effort(model, ctx, res.path)
    assert opt < effort(model, ctx, cosine_path(q0, q1, 2.0)) and opt < effort(model, ctx, minimum_jerk_path(q0, q1, 2.0))


def test_optimum_is_a_motion_a_patient_could_make(setup):
    # issue 11: the old optimum swung the shoulder back to +44 deg and jerked at 138 rad/s³
    model, ctx, q0, q1, lo, hi, res = setup
    path = res.path
    t = np.linspace(0, 2.0, 20001)
    q, v, a = path.state(t)
    corridor = DEFAULT_CORRIDOR_DEG * DEG
    dq = q1 - q0
    u = dq / np.linalg.norm(dq)
    rel = q - q0
    along = rel @ u
    perp = rel - np.outer(along, u)
    assert np.max(np.abs(perp)) <= corridor + 1e-6
    assert np.min(along) >= -1e-6 and np.max(along) <= np.linalg.norm(dq) + 1e-6
    k4 = model.joint_index("z4_shoulder_flexion")
    assert np.max(q[:, k4]) <= q0[k4] + corridor + 1e-6  # no swing back beyond the corridor
    # jerk bounded at every time by the minimum-jerk law's own peak (60 Δq/T³ = 11.78 rad/s³)
    jmax = default_jerk_limit(q0, q1, 2.0)
    assert jmax == pytest.approx(60 * (np.pi / 2) / 8)
    assert np.max(np.abs(path.jerk(t))) <= jmax * (1 + 1e-6)
    assert np.max(np.abs(v)) <= 3.0 + 1e-6
    assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)


def test_optimum_is_feasible_rest_to_rest(setup):
    model, ctx, q0, q1, lo, hi, res = setup
    tr = res.trajectory
    np.testing.assert_allclose(tr.q[[0, -1]], [q0, q1], atol=1e-9)
    np.testing.assert_allclose(tr.v[[0, -1]], 0.0, atol=1e-9)
    np.testing.assert_allclose(res.path.state([0.0, 2.0])[2], 0.0, atol=1e-9)  # the spline's own a at the ends
    still = np.abs(q1 - q0) == 0
    np.testing.assert_allclose(tr.q[:, still], np.tile(q0[still], (len(tr.t), 1)), atol=1e-12)
    # v and a are the spline's exact derivatives (central differences, h = 5 ms -> error ~1e-4)
    h = tr.t[1] - tr.t[0]
    np.testing.assert_allclose(np.gradient(tr.q, h, axis=0)[2:-2], tr.v[2:-2], atol=2e-3)


def test_derivative_control_points_bound_the_spline():
    # the convex-hull argument behind the linear constraints: |d-th derivative| <= max |its control points|,
    # with equality for d = 2 (piecewise linear) and d = 3 (piecewise constant)
    rng = np.random.default_rng(3)
    P = rng.normal(size=(12, 2))
    P[:3], P[-3:] = P[0], P[-1]
    T = 1.7
    path = spline_path(T, P)
    t = np.sort(np.concatenate([np.linspace(0, T, 20001), path.breaks]))  # the knots, where |a| peaks
    _, v, a = path.state(t)
    D1, D2, D3 = derivative_control_maps(T, len(P))
    assert np.all(np.max(np.abs(v), axis=0) <= np.max(np.abs(D1 @ P), axis=0) + 1e-12)
    np.testing.assert_allclose(np.max(np.abs(a), axis=0), np.max(np.abs(D2 @ P), axis=0), rtol=1e-9)
    np.testing.assert_allclose(np.max(np.abs(path.jerk(t)), axis=0), np.max(np.abs(D3 @ P), axis=0), rtol=1e-12)


def test_acceleration_and_torque_limits_are_kept():
    # issue 12: `--timing optimal --max-acc 4` reported the limit while |a| reached 20.3 rad/s²
    design = g9.design()
    k4 = design.plant().joint_index("z4_shoulder_flexion")
    torque = tuple(22.5 if j == k4 else np.inf for j in range(7))
    tm = timed(design, design.motion("variant1"), Timing("optimal", None, 2.5, None, torque))
    t = np.linspace(0, 2.0, 4001)
    q, v, a = tm.path.state(t)
    assert np.max(np.abs(a)) <= 2.5 * (1 + 1e-6)
    tau = inverse_dynamics(design.plant().plant, design.plant().new_context(), q, v, a)
    assert np.max(np.abs(tau[:, k4])) <= 22.5 * (1 + 1e-6)


def test_autodiff_gradient_matches_finite_differences(setup):
    # the cost gradient SNOPT uses (the chain rule through the batched inverse dynamics' joint derivatives) against
    # central differences of the float cost; h = 1e-6 on a cost of ~400: truncation ~1e-10, round-off ~1e-7 relative
    from pydrake.autodiffutils import InitializeAutoDiff

    model, ctx, q0, q1, *_ = setup
    f, _, x0 = effort_problem(model.plant, ctx, q0, q1, 2.0, np.abs(q1 - q0) > 0, samples=11, control_points=8)
    x = x0 + np.random.default_rng(0).uniform(-0.2, 0.2, x0.size)
    value = f(InitializeAutoDiff(x).ravel())
    assert value.value() == pytest.approx(f(x), rel=1e-12)
    fd = finite_difference_jacobian(lambda y: np.array([f(y)]), x, 1e-6).ravel()
    np.testing.assert_allclose(value.derivatives(), fd, rtol=1e-5, atol=1e-4)


def test_refusals(setup):
    model, ctx, q0, q1, lo, hi, _ = setup
    with pytest.raises(ExoOptError, match="at least one moving joint"):
        min_effort_trajectory(model.plant, ctx, q0, q1, 2.0, np.zeros(7, bool), lo, hi)
    with pytest.raises(ExoOptError, match="no motion within the limits"):  # 90 deg in 0.3 s breaks the 3 rad/s cap
        min_effort_trajectory(model.plant, ctx, q0, q1, 0.3, np.abs(q1 - q0) > 0, lo, hi, 3.0, samples=11,
                              control_points=8, out_samples=51)
    with pytest.raises(ExoOptError, match="corridor"):
        min_effort_trajectory(model.plant, ctx, q0, q1, 2.0, np.abs(q1 - q0) > 0, lo, hi, corridor=-1.0)
    limits = Limits.make(7, lower=lo, upper=hi, velocity=3.0, jerk=1.0)  # far below the 11.78 rad/s³ needed
    with pytest.raises(ExoOptError, match="no motion within the limits"):
        min_effort_trajectory(model.plant, ctx, q0, q1, 2.0, np.abs(q1 - q0) > 0, lo, hi, limits=limits)


def test_resolve_after_a_between_sample_torque_excess_runs():
    # issue 21: `torques glowinski9 --motion variant1 --timing optimal --max-tau z5=6.8` ended in
    # "GetVariableValue: ctrl(0) is not captured" (the re-solve read the old program's solution with the new program's
    # variables). 6.8 N·m at z5 binds between the collocation times, so the tighten-and-re-solve path is taken.
    design = g9.design()
    plant = design.plant()
    k5 = plant.joint_index("z5_elbow_flexion")
    torque = tuple(6.8 if j == k5 else np.inf for j in range(7))
    tm = timed(design, design.motion("variant1"), Timing("optimal", None, None, None, torque))
    t = np.linspace(0, tm.path.duration, 8001)
    q, v, a = tm.path.state(t)
    tau = inverse_dynamics(plant.plant, plant.new_context(), q, v, a)
    assert np.max(np.abs(tau[:, k5])) <= 6.8 * (1 + 1e-6)
    assert tm.info["resolves"] >= 1  # the path under test was taken


def test_optimum_is_monotone_and_in_a_distance_corridor(setup):
    # issue 21: z4 moved 1.95 deg backwards past its start; the 10 deg corridor was per component (14.1 deg distance)
    model, ctx, q0, q1, lo, hi, res = setup
    t = np.linspace(0, 2.0, 20001)
    q = res.path.state(t)[0]
    dq = q1 - q0
    u = dq / np.linalg.norm(dq)
    along = (q - q0) @ u
    assert np.min(np.diff(along)) >= -1e-9  # progress never decreases
    perp = (q - q0) - np.outer(along, u)
    assert np.max(np.linalg.norm(perp, axis=1)) <= DEFAULT_CORRIDOR_DEG * DEG + 1e-6
    moving = np.abs(dq) > 0
    lo_j, hi_j = np.minimum(q0, q1), np.maximum(q0, q1)
    assert np.all(q[:, moving] >= lo_j[moving] - 1e-9) and np.all(q[:, moving] <= hi_j[moving] + 1e-9)


def test_minjerk_comparison_of_minjerk_itself():
    # ∫jerk² of the quintic is 720 Δq²/T⁵ per joint (∫₀¹ (60 - 360u + 360u²)² du = 720), peak 60 Δq/T³, half at T/2
    from exo_opt.motion.compare import minjerk_comparison

    q0, q1, T = np.array([0.0, 1.0]), np.array([1.2, 0.4]), 1.7
    c = minjerk_comparison(minimum_jerk_path(q0, q1, T), points=20001)
    dq2 = float(np.sum((q1 - q0) ** 2))
    assert c["law"]["jerk_squared_integral_rad2_s5"] == pytest.approx(720 * dq2 / T**5, rel=1e-6)
    assert c["law"]["peak_jerk_rad_s3"] == pytest.approx(60 * 1.2 / T**3, rel=1e-9)
    assert c["law"]["time_at_half_progress_s"] == pytest.approx(T / 2, abs=T / 20000)
    assert c["jerk_squared_ratio"] == pytest.approx(1.0, rel=1e-12)
    # the cosine law jerks more: ∫(4π² cos 2πu)² du = 8π⁴ against 720
    c = minjerk_comparison(cosine_path(q0, q1, T), points=20001)
    assert c["jerk_squared_ratio"] == pytest.approx(8 * np.pi**4 / 720, rel=1e-6)


def test_jerk_objective_is_human_like_and_effort_objective_is_cheaper():
    # the two criteria conflict (issue 21): effort's optimum jerks 3.3x more than minimum jerk; the jerk objective
    # under the same limits comes within 10 % of minimum jerk's ∫jerk² (a cubic B-spline cannot be the quintic),
    # and each beats the other on its own criterion
    design = g9.design()
    motion = design.motion("variant1")
    eff = timed(design, motion, Timing("optimal"))
    jerk = timed(design, motion, Timing("optimal", objective="jerk"))
    ce, cj = eff.info["versus_minjerk"], jerk.info["versus_minjerk"]
    assert 1.0 <= cj["jerk_squared_ratio"] < 1.1 and cj["jerk_squared_ratio"] < ce["jerk_squared_ratio"]
    assert eff.info["effort_N2m2s"] < jerk.info["effort_N2m2s"]
    assert jerk.info["objective"].startswith("minimum jerk")
    with pytest.raises(ExoOptError, match="objective 'jerk' does not apply to --timing minjerk"):
        Timing("minjerk", objective="jerk")


def test_design_motion_may_ask_the_jerk_objective(cli, tmp_path):
    import json

    from conftest import planar_with_motion

    design = planar_with_motion(tmp_path)
    motion = ('\n[[motions]]\nname = "smooth"\nduration_s = 1.5\ntiming = "optimal"\nobjective = "{}"\n'
              'start_deg = {{ shoulder = -80, elbow = 10 }}\nend_deg = {{ shoulder = 0, elbow = 90 }}\n')
    base = design.read_text()
    design.write_text(base + motion.format("jerk"))
    code, out, err = cli("torques", design, "--motion", "smooth", "--json")
    assert code == 0, err
    assert json.loads(out)["timing"]["law"]["objective"].startswith("minimum jerk")
    design.write_text(base + motion.format("comfort"))
    code, out, err = cli("torques", design, "--motion", "smooth")
    assert code == 2 and "objective 'comfort': --timing optimal minimises effort or jerk" in err


def _drake_autodiff_torques(plant, ctx, q, v, a):
    """τ at each state by Drake's AutoDiffXd inverse dynamics (force elements included): the gradient oracle the
    optimal law used before its batched derivatives."""
    from pydrake.autodiffutils import AutoDiffXd
    from pydrake.multibody.tree import MultibodyForces_

    plant_ad = plant.ToAutoDiffXd()
    ctx_ad = plant_ad.CreateDefaultContext()
    ctx_ad.SetTimeStateAndParametersFrom(ctx)
    forces = MultibodyForces_[AutoDiffXd](plant_ad)
    out = np.empty(q.shape, dtype=object)
    for k in range(q.shape[0]):
        plant_ad.SetPositions(ctx_ad, q[k])
        plant_ad.SetVelocities(ctx_ad, v[k])
        plant_ad.CalcForceElementsContribution(ctx_ad, forces)
        out[k] = plant_ad.CalcInverseDynamics(ctx_ad, a[k], forces)
    return out


@pytest.mark.parametrize("variant", ["variant1", "variant3"])
def test_effort_gradient_is_drakes_autodiff_gradient(variant):
    # the cost's gradient (chain rule through kinopt.joint_torque_derivatives: v̇ exact, q and v by 4-point central
    # differences) against Drake's AutoDiffXd through the same control matrix, at random control points off the
    # fit: to 1e-9 of the largest entry (measured 2e-13..7e-13; the differences' error is ~1e-11 relative)
    from pydrake.autodiffutils import InitializeAutoDiff

    from exo_opt.motion.optimize import _basis

    design = g9.design()
    model = design.plant()
    ctx = model.new_context()
    q0, q1 = endpoints(model, design.motion(variant))
    free = np.abs(q1 - q0) > 0
    samples, ncp, T = 21, 10, 2.0
    f, control_matrix, x0 = effort_problem(model.plant, ctx, q0, q1, T, free, samples=samples, control_points=ncp)
    B0, B1, B2 = _basis(T, ncp, np.linspace(0, T, samples))
    quad = np.full(samples, T / (samples - 1))
    quad[[0, -1]] /= 2
    for seed in range(2):
        x = x0 + np.random.default_rng(seed).uniform(-0.15, 0.15, x0.size)
        xa = InitializeAutoDiff(x).ravel()
        P = control_matrix(xa)
        tau = _drake_autodiff_torques(model.plant, ctx, B0 @ P, B1 @ P, B2 @ P)
        oracle = quad @ np.sum(tau * tau, axis=1)
        ours = f(xa)
        assert ours.value() == pytest.approx(oracle.value(), rel=1e-12)
        g_oracle = np.asarray(oracle.derivatives())
        np.testing.assert_allclose(ours.derivatives(), g_oracle, rtol=0, atol=1e-9 * np.max(np.abs(g_oracle)))


def test_torque_rows_gradient_is_drakes_autodiff_gradient():
    # the torque-limit and envelope rows (|τ_j| <= T_j, |τ_j| <= T_pk, the speed–torque line's four rows) with their
    # Jacobian in the control points, against the same rows built from Drake's AutoDiffXd torques; values to 1e-9
    # N·m, the Jacobian to 1e-9 of its largest entry
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
    from pydrake.solvers import MathematicalProgram

    from exo_opt.actuators.catalog import load_catalog
    from exo_opt.actuators.drive import drives_from_catalog
    from exo_opt.motion.envelope import drive_envelope, joint_drive
    from exo_opt.motion.optimize import _add_torque_rows, _basis, _problem

    design = g9.design()
    model = design.plant()
    ctx = model.new_context()
    q0, q1 = endpoints(model, design.motion("variant1"))
    free = np.abs(q1 - q0) > 0
    samples, ncp, T = 15, 9, 2.0
    _, control_matrix, x0, torques, jacobians = _problem(model.plant, ctx, q0, q1, T, free, samples, ncp, None)
    d = next(x for x in drives_from_catalog(load_catalog()) if not x.missing().keys() & {
        "peak_torque", "speed_torque_line", "peak_speed", "reflected_inertia"})
    names = model.joint_names
    k4 = model.joint_index("z4_shoulder_flexion")
    env = drive_envelope(names, {names[k4]: joint_drive(d)})
    torque = np.full(7, np.inf)
    torque[k4 - 1] = 5.0
    limits = Limits.make(7, lower=model.lower, upper=model.upper, torque=torque, envelope=env)
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(x0.size, "ctrl")
    scale = np.full(7, 0.9)
    _add_torque_rows(prog, x, torques, jacobians, limits, scale)
    (binding,) = prog.generic_constraints()
    xs = x0 + np.random.default_rng(3).uniform(-0.1, 0.1, x0.size)
    ours = binding.evaluator().Eval(InitializeAutoDiff(xs))
    # the oracle: the same rows from AutoDiffXd torques and speeds
    xa = InitializeAutoDiff(xs).ravel()
    P = control_matrix(xa)
    B0, B1, B2 = _basis(T, ncp, np.linspace(0, T, samples))
    q, v, a = B0 @ P, B1 @ P, B2 @ P
    tau = _drake_autodiff_torques(model.plant, ctx, q, v, a)
    rows = []
    for j in sorted({k4 - 1, k4}):
        if np.isfinite(torque[j]):
            rows += [tau[:, j] - torque[j] * scale[j], -tau[:, j] - torque[j] * scale[j]]
        if env.driven[j]:
            T_pk, T_st, w0 = env.peak_torque[j] * scale[j], env.stall_torque[j] * scale[j], env.no_load_speed[j]
            rows += [tau[:, j] - T_pk, -tau[:, j] - T_pk]
            rows += [s1 * tau[:, j] + s2 * (T_st / w0) * v[:, j] - T_st for s1 in (1.0, -1.0) for s2 in (1.0, -1.0)]
    oracle = np.concatenate(rows)
    np.testing.assert_allclose(ExtractValue(ours).ravel(), ExtractValue(oracle).ravel(), rtol=0, atol=1e-9)
    G = ExtractGradient(oracle)
    np.testing.assert_allclose(ExtractGradient(ours), G, rtol=0, atol=1e-9 * np.max(np.abs(G)))
    # the float rows (Drake's per-sample inverse dynamics below 16 samples) are the AD rows' values
    np.testing.assert_allclose(binding.evaluator().Eval(xs), ExtractValue(ours).ravel(), rtol=0, atol=1e-9)
