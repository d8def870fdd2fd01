"""`kinopt`: the fastest rest-to-rest motion along the straight joint path under velocity, acceleration, jerk AND
torque limits together (and the drives' peak torques), by Drake's KinematicTrajectoryOptimization.

No library the toolkit uses does all of them at once: toppra and Drake's Toppra take torques but no jerk (toppra
issue #133), ruckig takes jerk but no dynamics. Here the motion is a clamped B-spline r(s), s ∈ [0, 1], of
DEGREE + 1 = 4 (cubic: jerk piecewise constant) with NUM_CONTROL_POINTS control points and a free duration T
(q(t) = r(t / T)); Drake's KinematicTrajectoryOptimization states
- the cost: T (AddDurationCost),
- velocity, acceleration and jerk bounds (AddVelocityBounds, AddAccelerationBounds, AddJerkBounds: on the
  control points of the derivative splines, so by the convex-hull property at every time), the joint range,
- rest to rest: r(0) = q0, r(1) = q1, r'(0) = r'(1) = 0 and r''(0) = r''(1) = 0 (jerk bounded: it starts
  and stops with zero acceleration, as ruckig's profiles do),
- torque: |τ_j| <= min(torque limit, drive peak torque) at EFFORT_POINTS normalised times (the plant's inverse
  dynamics, gravity and reflected rotor inertia included, in the caller's Context: what Drake's
  AddEffortBoundsAtNormalizedTimes states),
and, written here, the straight path: the motion is q0 + u σ(s) with u the unit direction q0 -> q1 and σ a
one-dimensional spline (its control points non-decreasing from 0 to |q1 - q0|: by the convex hull the motion stays
on the segment). Each joint's bound on the line is a bound on σ's (derivative) control points, the tightest joint's;
the torque bounds are evaluated on the line by the toolkit's batched inverse dynamics, their gradient from three
directional derivatives (`_effort_constraint`). That is the feasible set of n-dimensional control points held on the
line by linear equalities, which this law solved before with Drake's own effort bounds (n × NUM_CONTROL_POINTS + 1 = 99
variables on a 7-joint arm, each time's bound differentiated in all of them, against 15 here): the optimum is the
same to the solver's tolerance (reports/timing: durations within 1e-9 relative, every printed digit the same), and
one solve takes ~10 ms instead of ~0.5 s. With via-points the path is free
instead, through each via-point at a fixed fraction of the duration (AddPathPositionConstraint; the fractions of
Flash & Hogan's minimum-jerk via times), so it is the fastest motion through them, not along toppra's spline; there
the torque bounds are evaluated the same way, with derivatives along each joint (`_free_effort_constraint`; Drake's
AddEffortBoundsAtNormalizedTimes differentiated each time's bound in every variable: tests/test_via_points.py's
kinopt case 11 s -> 1 s).
The solution is verified like every law's (exo_opt.motion.limits: output samples, dense grid, refined maxima);
a torque or drive-envelope excess between the normalised times (or the envelope's speed–torque line, which the
effort bounds do not state) tightens that joint's bound by the excess and re-solves (TIGHTEN_TRIES); what is
still broken is refused. SNOPT (Drake's pip wheels) solves it from the minimum-jerk law at the duration floor.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ExoOptError
from .profiles import TimedPath

NUM_CONTROL_POINTS = 14
ORDER = 4  # B-spline order (cubic)
EFFORT_POINTS = 41
TIGHTEN_TRIES = 4
MIN_DURATION_S = 1e-3


def bspline_path(traj, law: str = "kinopt") -> TimedPath:
    """A Drake BsplineTrajectory as a TimedPath (exact q, v, a and jerk; knots as breaks)."""
    d1, d2, d3 = traj.MakeDerivative(1), traj.MakeDerivative(2), traj.MakeDerivative(3)
    T = float(traj.end_time())
    knots = np.unique(np.asarray(traj.basis().knots(), float))
    breaks = knots[(knots > 0) & (knots < T)]
    bounds = np.concatenate([[0.0], breaks, [T]])

    def many(f, t):  # (len(t), n): Drake's vector_values, the same numbers as value(t) one time at a time
        return np.asarray(f.vector_values(np.clip(np.asarray(t, float).ravel(), 0.0, T))).T

    def evaluate(t, piece=None):
        return many(traj, t), many(d1, t), many(d2, t)

    def jerk(t, piece=None):  # piecewise constant: a piece's own value at its midpoint
        tt = t if piece is None else 0.5 * (bounds[np.asarray(piece)] + bounds[np.asarray(piece) + 1])
        return many(d3, tt)

    q0, q1 = traj.value(0.0).ravel(), traj.value(T).ravel()
    return TimedPath(law, T, q0, q1, evaluate, jerk, breaks, straight=True)


def _effort_limits(limits, scale):
    """Per joint min(torque limit, drive peak torque) × scale (inf: none)."""
    lim = np.asarray(limits.torque, float).copy()
    env = limits.envelope
    if env is not None:
        lim = np.where(env.driven, np.minimum(lim, env.peak_torque), lim)
    return lim * scale


def kinopt_path(plant, context, q0, q1, limits, inverse_dynamics, control_points: int = NUM_CONTROL_POINTS,
                via=None):
    """The fastest verified straight-path motion under every limit (module docstring); returns (TimedPath, info).

    via (k, n): instead of the straight path, through each via-point at a fixed fraction of the (free) duration,
    the fractions of Flash & Hogan's minimum-jerk via times (exo_opt.motion.via.minjerk_via_times); the path
    between them is free (joint range and every limit kept), so it is not toppra's spline path.
    """
    from pydrake.solvers import Solve
    from pydrake.trajectories import BsplineTrajectory

    from .limits import check_motion
    from .profiles import minimum_jerk_path
    from .timing import DURATION_FLOORS

    n = q0.size
    if plant is None:
        raise ExoOptError("timing kinopt needs a plant to optimise on")
    if plant.num_positions() != n or not plant.IsVelocityEqualToQDot():
        raise ExoOptError("timing kinopt needs a plant whose positions are its joints (q̇ = v)")
    via = None if via is None or len(via) == 0 else np.atleast_2d(np.asarray(via, float))
    points = np.vstack([q0, q1] if via is None else [q0, via, q1])
    dq = q1 - q0
    L = float(np.linalg.norm(dq))
    u = dq / L if L > 0 else dq
    vmax = np.asarray(limits.speed_limit(), float)
    amax, jmax = np.asarray(limits.acceleration, float), np.asarray(limits.jerk, float)
    # the duration floor of the kinematic limits alone (exo_opt.motion.timing.DURATION_FLOORS): a start the solver
    # lengthens as the torques need
    T0 = 0.0
    for d in np.abs(np.diff(points, axis=0)):  # per segment between the points, summed
        floors = [float(np.max(np.where((d > 0) & np.isfinite(lim), f(d, np.where(np.isfinite(lim), lim, 1.0)), 0.0)))
                  for (f, _), lim in zip(DURATION_FLOORS.values(), (vmax, amax, jmax))]
        T0 += max(floors) * 1.5
    T0 = max(T0, 0.1)
    fractions = None
    if via is not None:
        from .via import minjerk_via_path, minjerk_via_times

        fractions = minjerk_via_times(points, 1.0)
        control_points += 4 * len(via)
    _actuators(plant, n)  # refused: a joint without an actuator
    scale = np.ones(n)
    info = {"solver": None, "tightened": {}, "durations_s": [], "control_points": control_points,
            "effort_points": EFFORT_POINTS,
            "path": "straight joint path" if via is None else
            "through the via-points at fixed fractions of the duration (Flash & Hogan's), free between them"}
    if fractions is not None:
        info["via_fractions"] = fractions[1:-1].tolist()
    guess = None
    s_eff = np.linspace(0.0, 1.0, EFFORT_POINTS)
    lower, upper = np.maximum(limits.lower, -1e3), np.minimum(limits.upper, 1e3)
    for attempt in range(TIGHTEN_TRIES + 1):
        eff = _effort_limits(limits, scale)
        if via is None:  # the straight path: one path coordinate (module docstring, "_straight_program")
            trajopt, on_line = _straight_program(plant, context, q0, u, L, lower, upper, vmax, amax, jmax, eff,
                                                 control_points, s_eff)
        else:
            trajopt = _free_program(plant, context, q0, q1, lower, upper, vmax, amax, jmax, eff, control_points, s_eff,
                                    via, fractions)
        if guess is None:
            mj = (minimum_jerk_path(q0, q1, T0) if via is None
                  else minjerk_via_path(points, fractions * T0))
            tt = np.linspace(0.0, T0, 200)
            basis = trajopt.basis()
            knots = np.asarray(basis.knots(), float) * T0
            from pydrake.math import BsplineBasis

            b = BsplineBasis(ORDER, knots)
            A = np.array([[b.EvaluateBasisFunctionI(i, float(x)) for i in range(control_points)] for x in tt])
            C = np.linalg.lstsq(A, mj.state(tt)[0], rcond=None)[0]
            C[0], C[-1] = q0, q1
            if via is None:  # its progress along the line, clipped to the segment
                guess = BsplineTrajectory(b, [np.array([[x]]) for x in np.clip((C - q0) @ u, 0.0, L)])
            else:
                guess = BsplineTrajectory(b, [c.reshape(n, 1) for c in C])
        trajopt.SetInitialGuess(guess)
        result = Solve(trajopt.get_mutable_prog())
        info["solver"] = result.get_solver_id().name()
        if not result.is_success():
            raise ExoOptError(f"kinopt timing found no motion within the limits ({result.get_solution_result().name}); "
                              "relax the limits (velocity, acceleration, jerk, torque) or check that the drives can "
                              "hold the poses")
        solved = trajopt.ReconstructTrajectory(result)
        traj = solved if via is not None else on_line(solved)
        path = bspline_path(traj)
        if via is not None:
            path = replace(path, straight=False)
            miss = float(np.max(np.abs(path.state(fractions[1:-1] * path.duration)[0] - via)))
            if miss > 1e-6:
                raise ExoOptError(f"kinopt timing: the motion misses a via-point by {miss:.3g} rad")
        info["durations_s"].append(path.duration)
        peaks = check_motion(path, limits, inverse_dynamics, strict=False)
        bad = [v for v in peaks.violations if v.kind in ("torque", "envelope")]
        if peaks.violations and (not bad or attempt == TIGHTEN_TRIES):
            peaks.raise_first()
        if not bad:
            return path, info
        for v in bad:  # torque above a bound between the normalised times, or on the envelope's line: tighten,
            # by a margin that grows with each try (the solver's own feasibility tolerance is ~1e-6 relative)
            scale[v.joint] = min(scale[v.joint], scale[v.joint] / (v.ratio * (1 + 1e-4 * 4**attempt)))
            info["tightened"][limits.names[v.joint]] = float(scale[v.joint])
        guess = solved
    raise AssertionError("unreachable")


def _free_program(plant, context, q0, q1, lower, upper, vmax, amax, jmax, eff, control_points, s_eff, via, fractions):
    """The via-point problem: n-dimensional control points, through each via-point at its fraction of the duration,
    the torque bounds at s_eff (_free_effort_constraint)."""
    from pydrake.planning import KinematicTrajectoryOptimization

    n = q0.size
    trajopt = KinematicTrajectoryOptimization(n, control_points, ORDER)
    _kinematic_bounds(trajopt, lower, upper, vmax, amax, jmax)
    zero = np.zeros(n)
    for s, q in ((0.0, q0), (1.0, q1)):
        trajopt.AddPathPositionConstraint(q, q, s)
        trajopt.AddPathVelocityConstraint(zero, zero, s)
        trajopt.AddPathAccelerationConstraint(zero, zero, s)
    for point, s in zip(via, fractions[1:-1]):
        trajopt.AddPathPositionConstraint(point, point, float(s))
    rows = np.flatnonzero(np.isfinite(eff))
    if rows.size:  # what AddEffortBoundsAtNormalizedTimes states, evaluated in one batch (_free_effort_constraint)
        P = trajopt.control_points()
        f = _free_effort_constraint(plant, context, n, trajopt.basis(), s_eff, rows)
        bound = np.tile(eff[rows], len(s_eff))
        trajopt.get_mutable_prog().AddConstraint(f, -bound, bound, np.concatenate([P.T.ravel(), [trajopt.duration()]]),
                                                 description="effort bounds")
    return trajopt


def _kinematic_bounds(trajopt, lower, upper, vmax, amax, jmax) -> None:
    """The duration cost and constraint, the position, velocity, acceleration and jerk bounds (on the control points
    of the path and its derivatives: at every time, by the convex hull)."""
    from .timing import MAX_DURATION_S

    big = 1e9
    trajopt.AddDurationCost(1.0)
    trajopt.AddPositionBounds(lower, upper)
    trajopt.AddVelocityBounds(-np.minimum(vmax, big), np.minimum(vmax, big))
    trajopt.AddAccelerationBounds(-np.minimum(amax, big), np.minimum(amax, big))
    trajopt.AddJerkBounds(-np.minimum(jmax, big), np.minimum(jmax, big))
    trajopt.AddDurationConstraint(MIN_DURATION_S, MAX_DURATION_S)


def _straight_program(plant, context, q0, u, L, lower, upper, vmax, amax, jmax, eff, control_points, s_eff):
    """The straight-path problem in its one coordinate, the progress σ ∈ [0, L] along the unit direction u
    (q = q0 + u σ): control points σ_i with σ(0) = 0, σ(1) = L, σ' = σ'' = 0 at both ends, σ_i non-decreasing.

    The same feasible set as n-dimensional control points held on the line by linear equalities (what this law
    solved before): on the line a joint's bound |u_j x| <= b_j on a (derivative) control point x is |x| <= b_j / |u_j|,
    so each kind of bound is its tightest joint's, and the joint range is an interval of σ. The torque bounds at
    s_eff are `_effort_constraint`'s (Drake's effort bounds evaluated on the line: 1 + control_points variables, not
    n × control_points + 1). Returns (the program, σ trajectory -> the n-dimensional BsplineTrajectory)."""
    from pydrake.planning import KinematicTrajectoryOptimization
    from pydrake.trajectories import BsplineTrajectory

    moving = u != 0
    ends = np.sort(np.stack([(lower - q0)[moving] / u[moving], (upper - q0)[moving] / u[moving]]), axis=0)
    lo, hi = (float(np.max(ends[0])), float(np.min(ends[1]))) if moving.any() else (0.0, 0.0)

    def along(lim):  # the tightest joint's bound on the progress (Drake's 1e9 cap on each joint's first)
        return np.array([np.min(np.minimum(lim, 1e9)[moving] / np.abs(u[moving])) if moving.any() else 1e9])

    trajopt = KinematicTrajectoryOptimization(1, control_points, ORDER)
    _kinematic_bounds(trajopt, [lo], [hi], along(vmax), along(amax), along(jmax))
    for s, x in ((0.0, 0.0), (1.0, L)):
        trajopt.AddPathPositionConstraint([x], [x], s)
        trajopt.AddPathVelocityConstraint([0.0], [0.0], s)
        trajopt.AddPathAccelerationConstraint([0.0], [0.0], s)
    prog = trajopt.get_mutable_prog()
    P = trajopt.control_points()[0]
    for i in range(1, control_points):  # progress never decreases
        prog.AddLinearConstraint(np.array([[-1.0, 1.0]]), [0.0], [np.inf], [P[i - 1], P[i]])
    rows = np.flatnonzero(np.isfinite(eff))
    if rows.size:
        f = _effort_constraint(plant, context, q0, u, trajopt.basis(), s_eff, rows)
        bound = np.tile(eff[rows], len(s_eff))
        prog.AddConstraint(f, -bound, bound, np.concatenate([P, [trajopt.duration()]]),
                           description="effort bounds on the straight path")

    def on_line(traj):
        return BsplineTrajectory(traj.basis(), [(q0 + u * float(c[0, 0])).reshape(-1, 1)
                                                for c in traj.control_points()])

    return trajopt, on_line


FD_STEP = 1e-3  # rad and rad/s: the step of the 4-point central differences of `_effort_constraint`


def _effort_constraint(plant, context, q0, u, basis, s_eff, rows):
    """x = (σ_0 … σ_{N-1}, T) -> τ_rows at every s in s_eff (stacked), with its gradient.

    What Drake's AddEffortBoundsAtNormalizedTimes evaluates (M(q)v̇ + C(q, v)v − τ_g(q) − τ_app: the plant's inverse
    dynamics with its force elements, gravity and rotor inertias included, in the caller's Context's parameters) at
    q = q0 + u σ(s), v = u σ'(s)/T, v̇ = u σ''(s)/T², by the toolkit's batched inverse dynamics
    (exo_opt.dynamics.inverse_dynamics_parameters_kept: Drake's torques to ~1e-13 N·m), all times and the
    derivatives' states in one call. The gradient by the chain rule from three directional derivatives of τ along u:
    in v̇ exact (τ is affine in v̇: τ(v̇ + u) − τ(v̇)), in q and in v by 4-point central differences of step FD_STEP
    (error O(h⁴) + rounding/h: ~1e-11 relative; exact in v where τ is quadratic in v, as without velocity-dependent
    force elements). Written here: Drake's AutoDiffXd inverse dynamics costs ~0.5 ms a time, 35× its double's."""
    from ..dynamics import inverse_dynamics_parameters_kept

    inv = inverse_dynamics_parameters_kept(plant, context)
    N = basis.num_basis_functions()
    B0, B1, B2 = _basis_rows(basis, s_eff)
    h = FD_STEP
    # the states of one evaluation, per time: (offset in q, in v, in v̇) along u
    offsets = np.array([[0, 0, 0], [0, 0, 1], [h, 0, 0], [-h, 0, 0], [2 * h, 0, 0], [-2 * h, 0, 0],
                        [0, h, 0], [0, -h, 0], [0, 2 * h, 0], [0, -2 * h, 0]], float)
    m = len(s_eff)

    def central(t, i):  # the 4-point central difference from the states i .. i + 3 (+h, −h, +2h, −2h)
        return (8.0 * (t[i] - t[i + 1]) - (t[i + 2] - t[i + 3])) / (12.0 * h)

    def values(x):
        sig, T = x[:N], x[N]
        s0, s1, s2 = B0 @ sig, B1 @ sig, B2 @ sig
        base = np.stack([s0, s1 / T, s2 / T**2], axis=1)  # (m, 3): progress, its rate, its acceleration
        st = (base[None, :, :] + offsets[:, None, :]).reshape(-1, 3)  # (10 m, 3)
        q = q0 + np.outer(st[:, 0], u)
        tau = inv(q, np.outer(st[:, 1], u), np.outer(st[:, 2], u)).reshape(len(offsets), m, -1)[:, :, rows]
        ga, gq, gv = tau[1] - tau[0], central(tau, 2), central(tau, 6)  # (m, rows): along u in v̇, q and v
        jac = np.empty((m, rows.size, N + 1))
        jac[:, :, :N] = (gq[:, :, None] * B0[:, None, :] + gv[:, :, None] * (B1 / T)[:, None, :]
                         + ga[:, :, None] * (B2 / T**2)[:, None, :])
        jac[:, :, N] = -gv * (s1 / T**2)[:, None] - 2.0 * ga * (s2 / T**3)[:, None]
        return tau[0].ravel(), jac.reshape(-1, N + 1)

    return _with_gradient(values)

def _free_effort_constraint(plant, context, n, basis, s_eff, rows):
    """x = (control points P[:, 0], …, P[:, N-1], T) -> τ_rows at every s in s_eff (stacked), with its gradient: the
    free path's `_effort_constraint` (q = r(s), v = r'(s)/T, v̇ = r''(s)/T²), the directional derivatives along each
    joint (n of each kind per time; the same differences, `joint_torque_derivatives`), all states in one batched
    inverse-dynamics call."""
    from ..dynamics import inverse_dynamics_parameters_kept

    inv = inverse_dynamics_parameters_kept(plant, context)
    N = basis.num_basis_functions()
    B0, B1, B2 = _basis_rows(basis, s_eff)
    m = len(s_eff)
    joints = np.arange(n)

    def values(x):
        P, T = x[:N * n].reshape(N, n), x[N * n]  # P[i] = control point i
        q, v, a = B0 @ P, (B1 @ P) / T, (B2 @ P) / T**2  # (m, n)
        t0, ga, gq, gv = joint_torque_derivatives(inv, q, v, a, joints, rows)
        jac = np.empty((m, rows.size, N * n + 1))
        jac[:, :, :N * n] = (np.einsum("tjr,ti->trij", gq, B0) + np.einsum("tjr,ti->trij", gv, B1 / T)
                             + np.einsum("tjr,ti->trij", ga, B2 / T**2)).reshape(m, rows.size, N * n)
        jac[:, :, N * n] = -np.einsum("tjr,tj->tr", gv, v) / T - 2.0 * np.einsum("tjr,tj->tr", ga, a) / T
        return t0.ravel(), jac.reshape(-1, N * n + 1)

    return _with_gradient(values)


def joint_torque_derivatives(inv, q, v, a, joints, rows):
    """τ_rows at the states (q, v, a) (m, n) and its derivatives along each joint in `joints` (k indices): (τ (m, rows),
    ∂τ/∂v̇_j, ∂τ/∂q_j, ∂τ/∂v_j (m, k, rows)), all 1 + 9k states per time in one call of inv (batched inverse
    dynamics, exo_opt.dynamics.inverse_dynamics_parameters_kept). In v̇ exact (τ is affine in v̇: τ(v̇ + e_j) − τ(v̇)),
    in q and v by 4-point central differences of step FD_STEP (error O(h⁴) + rounding/h; exact in v where τ is
    quadratic in v). Shared by the free-path kinopt bounds and the minimum-effort law's gradient
    (exo_opt.motion.optimize)."""
    h, m, n = FD_STEP, q.shape[0], q.shape[1]
    k = len(joints)
    steps = (h, -h, 2 * h, -2 * h)
    qq, vv, aa = (np.repeat(z[:, None, :], k, axis=1) for z in (q, v, a))  # (m, k, n): [time, joint moved]
    E = np.eye(n)[np.asarray(joints)][None, :, :]
    blocks = ([(qq, vv, aa + E)] + [(qq + c * E, vv, aa) for c in steps] + [(qq, vv + c * E, aa) for c in steps])
    Q, V, A = (np.concatenate([base] + [b[i].reshape(-1, n) for b in blocks]) for i, base in enumerate((q, v, a)))
    tau = inv(Q, V, A)[:, rows]
    t0, rest = tau[:m], tau[m:].reshape(9, m, k, tau.shape[1])  # rest[kind, time, joint moved, row]
    ga = rest[0] - t0[:, None, :]
    gq = (8.0 * (rest[1] - rest[2]) - (rest[3] - rest[4])) / (12.0 * h)
    gv = (8.0 * (rest[5] - rest[6]) - (rest[7] - rest[8])) / (12.0 * h)
    return t0, ga, gq, gv


def _basis_rows(basis, s_eff):
    """Every basis function of `basis` and its first two derivatives at each s: three (len(s_eff), N) arrays."""
    from pydrake.trajectories import BsplineTrajectory

    N = basis.num_basis_functions()
    unit = BsplineTrajectory(basis, [np.eye(N)[:, [i]] for i in range(N)])  # value(s): every basis function at s
    return tuple(np.asarray((unit.MakeDerivative(k) if k else unit).vector_values(list(s_eff))).T for k in range(3))


def _with_gradient(values):
    """f(x) for Drake: float x -> values(x)[0]; AutoDiffXd x -> the values with gradient values(x)[1] · dx."""
    def f(x):
        if x.dtype != object:
            return values(np.asarray(x, float))[0]
        from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

        y, J = values(ExtractValue(x).ravel())
        return InitializeAutoDiff(y, J @ ExtractGradient(x))

    return f


def _actuators(plant, n: int) -> list[int]:
    """The actuator index (into the actuation vector) of every joint's velocity; refused if a joint has none."""
    out = [None] * n
    for k, a in enumerate(plant.GetJointActuatorIndices()):
        joint = plant.get_joint_actuator(a).joint()
        out[joint.velocity_start()] = k
    if any(x is None for x in out):
        j = out.index(None)
        raise ExoOptError(f"timing kinopt: joint {j} has no actuator (the torque bounds are the drives': every joint "
                          "needs one)")
    return out


def time_kinopt(q0, q1, duration, limits, env):
    """The registry's kinopt law (exo_opt.motion.laws)."""
    from .laws import LawResult

    path, info = kinopt_path(env.plant, env.context, q0, q1, limits, env.inverse_dynamics, via=env.via)
    return LawResult(path, None, info)
