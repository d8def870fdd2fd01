"""kinopt (issue 21): the fastest straight-path motion under velocity, acceleration, jerk AND torque limits at once
(Drake KinematicTrajectoryOptimization), verified at every sample; beside toppra (no jerk) and ruckig (no torque)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.motion.timing import Timing
from exo_opt.pipeline import timed

ACC, JERK = 20.0, 200.0


@pytest.fixture(scope="module")
def setup():
    design = g9.design()
    plant = design.plant()
    k4, k5 = plant.joint_index("z4_shoulder_flexion"), plant.joint_index("z5_elbow_flexion")
    torque = tuple(24.0 if j == k4 else 7.0 if j == k5 else np.inf for j in range(7))
    kin = timed(design, design.motion("variant1"), Timing("kinopt", None, ACC, JERK, torque))
    return design, plant, torque, kin


def test_kinopt_keeps_every_limit_at_every_time(setup):
    design, plant, torque, kin = setup
    path = kin.path
    t = np.sort(np.concatenate([np.linspace(0, path.duration, 20001), path.breaks]))
    q, v, a = path.state(t)
    tau = inverse_dynamics(plant.plant, plant.new_context(), q, v, a)
    tol = 1 + 1e-6
    assert np.all(np.abs(v) <= 3.0 * tol) and np.all(np.abs(a) <= ACC * tol)
    pieces = np.searchsorted(path.breaks, t, side="right")  # jerk piecewise constant: each piece from inside
    pieces = np.minimum(pieces, len(path.breaks))
    assert np.all(np.abs(path.jerk(t, pieces)) <= JERK * tol)
    assert np.all(np.abs(tau) <= np.asarray(torque) * tol)
    # the straight path: every state on the segment, progress non-decreasing, at rest at both ends
    q0, q1 = path.q_start, path.q_end
    u = (q1 - q0) / np.linalg.norm(q1 - q0)
    along = (q - q0) @ u
    np.testing.assert_allclose(q - q0 - np.outer(along, u), 0.0, atol=1e-7)
    assert np.min(np.diff(along)) >= -1e-9
    np.testing.assert_allclose(path.state([0.0, path.duration])[1], 0.0, atol=1e-8)
    # and the torque limit binds (the law is not simply ruckig's motion)
    assert np.max(np.abs(tau[:, plant.joint_index("z5_elbow_flexion")])) > 0.99 * 7.0


def test_kinopt_is_no_faster_than_toppra_and_fills_ruckigs_gap(setup):
    design, plant, torque, kin = setup
    motion = design.motion("variant1")
    top = timed(design, motion, Timing("toppra", None, ACC, None, torque))
    assert kin.path.duration >= top.path.duration * (1 - 1e-3)  # toppra: the same limits without jerk
    with pytest.raises(ExoOptError, match="ruckig timing: z5 needs .* --max-tau|ruckig timing: z5 needs"):
        timed(design, motion, Timing("ruckig", None, ACC, JERK, torque))  # ruckig keeps jerk but no torque
    rk = timed(design, motion, Timing("ruckig", None, ACC, JERK))
    assert kin.path.duration >= rk.path.duration * (1 - 1e-3)  # ruckig: the jerk-limited optimum without torques


def test_kinopt_needs_jerk_and_a_plant():
    with pytest.raises(ExoOptError, match="timing kinopt needs a jerk limit"):
        Timing("kinopt", None, ACC, None)
    from exo_opt.motion.timing import timed_motion

    with pytest.raises(ExoOptError, match="kinopt needs a plant"):
        timed_motion([0.0, 0.0], [1.0, 1.0], Timing("kinopt", None, ACC, JERK), None, 21)


def test_kinopt_under_drive_envelopes(tmp_path):
    # the effort bounds state the drives' peak torques; the speed–torque line is verified and tightened by re-solving
    from exo_opt.actuators.synthetic import synthetic_catalog_toml
    from exo_opt.actuators.drives_file import load_drives_file

    (tmp_path / "syn.toml").write_text(synthetic_catalog_toml(12, 10))
    (tmp_path / "drives.toml").write_text('catalog = "syn.toml"\nz4 = { motor = "SYN-M10", gearhead = "SYN-GH10-04" }\n'
                                          'z5 = { motor = "SYN-M05", gearhead = "SYN-GH05-06" }\n')
    design = g9.design()
    drives = load_drives_file(tmp_path / "drives.toml", design)
    motion = design.motion("variant1")
    kin = timed(design, motion, Timing("kinopt", None, 50.0, 500.0), drives=drives)
    top = timed(design, motion, Timing("toppra", None, 50.0), drives=drives)
    assert np.all(kin.peaks.torque_margin[[3, 4]] >= -1e-6)  # z4, z5 within their envelopes at every checked state
    assert kin.path.duration >= top.path.duration * (1 - 1e-3)
    assert np.max(kin.peaks.jerk) <= 500.0 * (1 + 1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_path_torque_bounds_are_drakes_effort_bounds_on_the_line(seed):
    # the straight path's torque bounds (kinopt._effort_constraint, in the progress σ along u) evaluate what Drake's
    # AddEffortBoundsAtNormalizedTimes evaluates on n-dimensional control points q0 + u σ_i (to 1e-13 of the largest
    # torque: the reduced-tree inverse dynamics agrees with Drake's to ~1e-13 N·m), and their gradient is Drake's
    # AutoDiffXd gradient chained through dP_i/dσ_i = u (to 1e-11 of the largest entry: the 4-point differences'
    # O(h⁴) error and rounding / h at h = 1e-3)
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
    from pydrake.planning import KinematicTrajectoryOptimization

    from exo_opt.motion import kinopt

    design = g9.design()
    plant = design.plant()
    ctx = plant.new_context()
    rng = np.random.default_rng(seed)
    n, N = 7, kinopt.NUM_CONTROL_POINTS
    q0 = rng.uniform(-0.5, 0.5, n)
    dq = rng.uniform(-1.0, 1.0, n)
    u = dq / np.linalg.norm(dq)
    sigma = np.sort(rng.uniform(0.0, np.linalg.norm(dq), N))
    T = rng.uniform(0.5, 2.0)
    s_eff = np.linspace(0.0, 1.0, 9)
    ref = KinematicTrajectoryOptimization(n, N, kinopt.ORDER)
    bindings = ref.AddEffortBoundsAtNormalizedTimes(plant.plant, s_eff, -np.full(n, 1e3), np.full(n, 1e3), ctx)
    f = kinopt._effort_constraint(plant.plant, ctx, q0, u, ref.basis(), s_eff, np.arange(n))
    x = np.concatenate([sigma, [T]])
    y = f(InitializeAutoDiff(x))
    value, jac = ExtractValue(y).ravel(), ExtractGradient(y)
    np.testing.assert_array_equal(f(x), value)
    for k, b in enumerate(bindings):
        names = [v.get_name() for v in b.variables()]
        assert names[0] == "duration(0)" and len(names) == 1 + n * N  # [T, control points column by column]
        xd = np.concatenate([[T], (q0[:, None] + np.outer(u, sigma)).T.ravel()])
        yd = b.evaluator().Eval(InitializeAutoDiff(xd))
        vd, gd = ExtractValue(yd).ravel(), ExtractGradient(yd)
        scale = np.max(np.abs(vd))
        np.testing.assert_allclose(value[k * n:(k + 1) * n], vd, rtol=0, atol=1e-13 * scale)
        chained = np.column_stack([gd[:, 1 + i * n:1 + (i + 1) * n] @ u for i in range(N)] + [gd[:, 0]])
        np.testing.assert_allclose(jac[k * n:(k + 1) * n], chained, rtol=0, atol=1e-11 * np.max(np.abs(chained)))


@pytest.mark.parametrize("seed", [0, 1])
def test_free_path_torque_bounds_are_drakes_effort_bounds(seed):
    # the via-point problem's torque bounds (kinopt._free_effort_constraint, n-dimensional control points) against
    # Drake's AddEffortBoundsAtNormalizedTimes at random control points: values to 1e-13 of the largest torque,
    # gradient to 1e-10 of its largest entry (4-point differences along each joint, h = 1e-3)
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
    from pydrake.planning import KinematicTrajectoryOptimization

    from exo_opt.motion import kinopt

    design = g9.design()
    plant = design.plant()
    ctx = plant.new_context()
    rng = np.random.default_rng(seed)
    n, N = 7, kinopt.NUM_CONTROL_POINTS + 4
    P = rng.uniform(-0.8, 0.8, (n, N))
    T = rng.uniform(0.5, 2.0)
    s_eff = np.linspace(0.0, 1.0, 7)
    ref = KinematicTrajectoryOptimization(n, N, kinopt.ORDER)
    bindings = ref.AddEffortBoundsAtNormalizedTimes(plant.plant, s_eff, -np.full(n, 1e3), np.full(n, 1e3), ctx)
    f = kinopt._free_effort_constraint(plant.plant, ctx, n, ref.basis(), s_eff, np.arange(n))
    y = f(InitializeAutoDiff(np.concatenate([P.T.ravel(), [T]])))
    value, jac = ExtractValue(y).ravel(), ExtractGradient(y)
    for k, b in enumerate(bindings):
        yd = b.evaluator().Eval(InitializeAutoDiff(np.concatenate([[T], P.T.ravel()])))
        vd, gd = ExtractValue(yd).ravel(), ExtractGradient(yd)
        np.testing.assert_allclose(value[k * n:(k + 1) * n], vd, rtol=0, atol=1e-13 * np.max(np.abs(vd)))
        chained = np.column_stack([gd[:, 1:], gd[:, :1]])  # Drake's [T, P] as ours [P, T]
        np.testing.assert_allclose(jac[k * n:(k + 1) * n], chained, rtol=0, atol=1e-10 * np.max(np.abs(chained)))


def _n_dimensional_optimum(plant, ctx, q0, q1, lower, upper, vmax, amax, jmax, eff, N, s_eff, guess_sigma, T0):
    """The straight-path problem as this law posed it before (reference): n-dimensional control points held on the
    line by linear equalities, progress non-decreasing, Drake's AddEffortBoundsAtNormalizedTimes."""
    from pydrake.math import BsplineBasis
    from pydrake.planning import KinematicTrajectoryOptimization
    from pydrake.solvers import Solve
    from pydrake.trajectories import BsplineTrajectory

    from exo_opt.motion import kinopt

    n = q0.size
    u = (q1 - q0) / np.linalg.norm(q1 - q0)
    trajopt = KinematicTrajectoryOptimization(n, N, kinopt.ORDER)
    prog = trajopt.get_mutable_prog()
    kinopt._kinematic_bounds(trajopt, lower, upper, vmax, amax, jmax)
    for s, q in ((0.0, q0), (1.0, q1)):
        trajopt.AddPathPositionConstraint(q, q, s)
        trajopt.AddPathVelocityConstraint(np.zeros(n), np.zeros(n), s)
        trajopt.AddPathAccelerationConstraint(np.zeros(n), np.zeros(n), s)
    P = trajopt.control_points()
    perp = np.eye(n) - np.outer(u, u)
    for i in range(N):
        prog.AddLinearEqualityConstraint(perp, perp @ q0, P[:, i])
        if i:
            prog.AddLinearConstraint(np.concatenate([-u, u])[None, :], [0.0], [np.inf],
                                     np.concatenate([P[:, i - 1], P[:, i]]))
    ub = np.where(np.isfinite(eff), eff, 1e12)
    trajopt.AddEffortBoundsAtNormalizedTimes(plant, s_eff, -ub, ub, ctx)
    b = BsplineBasis(kinopt.ORDER, np.asarray(trajopt.basis().knots(), float) * T0)
    trajopt.SetInitialGuess(BsplineTrajectory(b, [(q0 + u * x).reshape(n, 1) for x in guess_sigma]))
    result = Solve(prog)
    assert result.is_success()
    return trajopt.ReconstructTrajectory(result)


@settings(max_examples=3, deadline=None)
@given(acc=st.floats(4.0, 30.0), jerk_per_acc=st.floats(5.0, 20.0), reserve=st.floats(1.02, 1.6))
def test_straight_path_optimum_is_the_n_dimensional_problems(acc, jerk_per_acc, reserve):
    # the one-coordinate problem (kinopt._straight_program) and the n-dimensional one it replaced, from the same
    # start, under user-style limits (--max-acc, --max-jerk, --max-tau as a reserve over the 2 s cosine motion's
    # peaks): the same optimal duration and motion, to 1e-6 (SNOPT's default optimality and feasibility tolerance;
    # the timing study's nine rows agree to 1.3e-9)
    from pydrake.math import BsplineBasis
    from pydrake.solvers import Solve
    from pydrake.trajectories import BsplineTrajectory

    from exo_opt.devices.glowinski9.model import torques_for_motion
    from exo_opt.motion import kinopt
    from exo_opt.pipeline import endpoints

    design = g9.design()
    plant = design.plant()
    ctx = plant.new_context()
    q0, q1 = endpoints(plant, design.motion("variant1"))
    peaks = torques_for_motion("variant1").peak_abs_tau
    eff = np.where(peaks > 0.5, reserve * peaks, np.inf)
    vmax, amax, jmax = np.full(7, 3.0), np.full(7, acc), np.full(7, jerk_per_acc * acc)
    lower, upper = np.maximum(plant.lower, -1e3), np.minimum(plant.upper, 1e3)
    N, s_eff, T0 = kinopt.NUM_CONTROL_POINTS, np.linspace(0.0, 1.0, kinopt.EFFORT_POINTS), 2.0
    L = float(np.linalg.norm(q1 - q0))
    guess_sigma = L * (1 - np.cos(np.linspace(0.0, np.pi, N))) / 2  # non-decreasing, 0 to L
    guess_sigma[0], guess_sigma[-1] = 0.0, L
    ref = _n_dimensional_optimum(plant.plant, ctx, q0, q1, lower, upper, vmax, amax, jmax, eff, N, s_eff,
                                 guess_sigma, T0)
    trajopt, on_line = kinopt._straight_program(plant.plant, ctx, q0, (q1 - q0) / L, L, lower, upper, vmax, amax,
                                                jmax, eff, N, s_eff)
    b = BsplineBasis(kinopt.ORDER, np.asarray(trajopt.basis().knots(), float) * T0)
    trajopt.SetInitialGuess(BsplineTrajectory(b, [np.array([[x]]) for x in guess_sigma]))
    result = Solve(trajopt.get_mutable_prog())
    assert result.is_success()
    ours = on_line(trajopt.ReconstructTrajectory(result))
    T = ref.end_time()
    assert ours.end_time() == pytest.approx(T, rel=1e-6)
    t = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(np.asarray(ours.vector_values(t * ours.end_time())),
                               np.asarray(ref.vector_values(t * T)), rtol=0, atol=1e-6 * L)
