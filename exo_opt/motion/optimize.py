"""Minimum-effort motion a patient could make (Drake MathematicalProgram + SNOPT/IPOPT).

Find the rest-to-rest joint trajectory from q_start to q_end in a fixed duration T that
minimises the drives' effort  E = ∫ Σ_j τ_j(t)² dt  (the sum of the squared RMS joint torques
times T; τ from the plant's inverse dynamics, gravity and reflected rotor inertia included,
trapezoid rule on `samples` collocation times), subject to
- the joint range, the speed cap (and drives' speed limits), the acceleration limit if given,
- a jerk limit: the one given, else DEFAULT_JERK_FACTOR·max|Δq|/T³, the peak jerk of the
  minimum-jerk law of the largest joint travel (Flash & Hogan 1985: 60 Δq/T³),
- a corridor around the straight joint path: the distance ‖(I - uuᵀ)(q(t) - q_start)‖₂ of q(t) from the
  straight segment within `corridor` (default DEFAULT_CORRIDOR_DEG; a Lorentz cone on every control
  point, so the whole spline stays in the cylinder: it is convex), the progress s(t) = uᵀ(q(t) - q_start)
  monotone (uᵀq̇ >= 0 on the velocity spline's control points), and every moving joint between its
  start and its goal (no joint moves back past its start or beyond its goal; issue 21),
- torque limits and drive envelopes at the collocation times (nonlinear constraints).
The trajectory is a clamped cubic B-spline in joint space: its first and last three control
points equal the end poses (position, velocity and acceleration exact at both ends); the interior
control points of the joints that move are the decision variables. Range, speed, acceleration,
jerk and corridor are linear constraints on the control points of the spline and of its
derivatives (a B-spline lies in the convex hull of its control points, so they hold at EVERY
time: exactly for acceleration (piecewise linear) and jerk (piecewise constant), conservatively
for position and velocity). Torques are verified afterwards on a dense grid (exo_opt.motion.limits);
an excess between collocation times tightens that joint's torque rows and re-solves.
The cost and constraint gradients come by the chain rule from the torques' derivatives along each free joint in
the toolkit's batched inverse dynamics (exo_opt.motion.kinopt.joint_torque_derivatives: v̇ exact, q and v by
4-point central differences); the solver is the one Drake picks (SNOPT in the pip wheels).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExoOptError
from .profiles import TimedPath, Trajectory, cosine_path

DEFAULT_CORRIDOR_DEG = 10.0
OBJECTIVES = ("effort", "jerk")
DEFAULT_VIA_JERK_FACTOR = 1.5  # with via-points the default jerk limit is this × the Flash & Hogan via motion's peak
DEFAULT_JERK_FACTOR = 60.0  # minimum-jerk peak jerk = 60 Δq / T³
DEGREE = 3
TIGHTEN_TRIES = 3


@dataclass(frozen=True)
class OptimizedMotion:
    """The optimum as an exact path and sampled densely, with the effort of the optimum and of its start."""

    trajectory: Trajectory
    effort: float  # ∫ Σ τ² dt at the collocation samples, N²·m²·s
    effort_initial: float  # same for the initial guess (B-spline fit of the cosine profile)
    solver: str
    iterations_note: str
    path: TimedPath | None = None
    corridor: float | None = None  # rad
    jerk_limit: float | None = None  # rad/s³
    resolves: int = 0  # re-solves after a torque excess between the collocation times


def default_jerk_limit(q_start, q_end, duration: float, via=None, via_times=None) -> float:
    """DEFAULT_JERK_FACTOR·max|Δq|/T³ (rad/s³): the minimum-jerk law's peak jerk of the largest travel; with
    via-points DEFAULT_VIA_JERK_FACTOR × the peak jerk of Flash & Hogan's via-point motion (exo_opt.motion.via)."""
    if via is not None and len(via):
        from .via import minjerk_via_path, minjerk_via_times

        points = np.vstack([np.asarray(q_start, float), np.atleast_2d(via), np.asarray(q_end, float)])
        times = (minjerk_via_times(points, duration) if via_times is None
                 else np.concatenate([[0.0], np.asarray(via_times, float), [duration]]))
        t = np.linspace(0.0, duration, 2001)
        return float(DEFAULT_VIA_JERK_FACTOR * np.max(np.abs(minjerk_via_path(points, times).jerk(t))))
    dq = np.abs(np.asarray(q_end, float) - np.asarray(q_start, float))
    return float(DEFAULT_JERK_FACTOR * max(np.max(dq), 1e-9) / float(duration) ** 3)


def _knots(T: float, n_ctrl: int) -> np.ndarray:
    inner = np.linspace(0.0, T, n_ctrl - DEGREE + 1)
    return np.concatenate([[0.0] * DEGREE, inner, [T] * DEGREE])


def _basis(T: float, n_ctrl: int, t: np.ndarray, degree: int = DEGREE):
    """Value, 1st and 2nd derivative matrices (len(t) x n_ctrl) of a clamped B-spline on [0, T]."""
    from scipy.interpolate import BSpline

    knots = _knots(T, n_ctrl)
    mats = [np.zeros((len(t), n_ctrl)) for _ in range(3)]
    for i in range(n_ctrl):
        c = np.zeros(n_ctrl)
        c[i] = 1.0
        spline = BSpline(knots, c, degree)
        for d in range(3):
            mats[d][:, i] = spline(t, nu=d)
    return mats


def derivative_control_maps(T: float, n_ctrl: int) -> list[np.ndarray]:
    """D_d (n_ctrl - d, n_ctrl): control points of the d-th derivative spline from the control points, d = 1..3."""
    from scipy.interpolate import BSpline

    knots = _knots(T, n_ctrl)
    maps = [np.zeros((n_ctrl - d, n_ctrl)) for d in (1, 2, 3)]
    for i in range(n_ctrl):
        c = np.zeros(n_ctrl)
        c[i] = 1.0
        spline = BSpline(knots, c, DEGREE)
        for d in (1, 2, 3):
            maps[d - 1][:, i] = spline.derivative(d).c[: n_ctrl - d]
    return maps


def spline_path(T: float, P: np.ndarray, law: str = "optimal") -> TimedPath:
    """The clamped cubic B-spline with control points P (n_ctrl, n) on [0, T] as a TimedPath."""
    from scipy.interpolate import BSpline

    knots = _knots(T, len(P))
    spline = BSpline(knots, P, DEGREE)
    d1, d2, d3 = spline.derivative(1), spline.derivative(2), spline.derivative(3)
    inner = np.unique(knots[DEGREE + 1:-DEGREE - 1])
    bounds = np.concatenate([[0.0], inner, [T]])

    def evaluate(t, piece=None):
        return spline(t), d1(t), d2(t)

    def jerk(t, piece=None):
        # piecewise constant: evaluate at the piece's midpoint so a shared knot takes the piece's side
        tt = t if piece is None else 0.5 * (bounds[np.asarray(piece)] + bounds[np.asarray(piece) + 1])
        return d3(tt)

    return TimedPath(law, float(T), np.asarray(P[0], float), np.asarray(P[-1], float), evaluate, jerk, inner)


def effort_problem(plant, context, q_start, q_end, duration: float, free, samples: int = 31,
                   control_points: int = 10, weights=None):
    """The effort E(x) of the interior control points x of the free joints, for float or AutoDiffXd x.

    Returns (effort, control_matrix, x_cosine): the cost, the map x -> all control points, and the
    least-squares B-spline fit of the cosine profile (the initial guess).
    """
    effort, control_matrix, x0, *_ = _problem(plant, context, q_start, q_end, duration, free, samples,
                                              control_points, weights)
    return effort, control_matrix, x0


def _problem(plant, context, q_start, q_end, duration, free, samples, control_points, weights):
    from ..dynamics import inverse_dynamics, inverse_dynamics_parameters_kept
    from .kinopt import joint_torque_derivatives

    q0, q1 = (np.asarray(x, dtype=float) for x in (q_start, q_end))
    n = q0.size
    free = np.asarray(free, dtype=bool)
    if not free.any():
        raise ExoOptError("trajectory optimisation needs at least one moving joint")
    if control_points < 7:
        raise ExoOptError(f"control points {control_points}: need at least 7 (3 fixed at each end + 1 free)")
    if not duration > 0:
        raise ExoOptError(f"duration {duration} s must be positive")
    W = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    t = np.linspace(0.0, duration, samples)
    B0, B1, B2 = _basis(duration, control_points, t)
    Bi = [B[:, 3:-3] for B in (B0, B1, B2)]  # the interior control points' columns: ∂(q, v, a)/∂x per free joint
    quad = np.full(samples, duration / (samples - 1))
    quad[[0, -1]] /= 2  # trapezoid weights
    interior = control_points - 6
    idx = np.flatnonzero(free)
    straight = q0 + np.outer(np.linspace(0, 1, interior + 2)[1:-1], q1 - q0)
    kept = inverse_dynamics_parameters_kept(plant, context)  # the Context's parameters stay as they are
    all_rows = np.arange(n)

    def control_matrix(x):
        x = np.asarray(x)
        P = np.empty((control_points, n), dtype=x.dtype)
        P[:3], P[-3:] = q0, q1
        P[3:-3] = straight.astype(x.dtype)
        P[3:-3, idx] = x.reshape(interior, idx.size)
        return P

    def torques(x):
        """τ at the collocation times (samples, n) and the joint speeds there, for float x."""
        P = control_matrix(np.asarray(x, float))
        q, v, a = B0 @ P, B1 @ P, B2 @ P
        return inverse_dynamics(plant, context, q, v, a), v

    def derivatives(x):
        """(τ, ∂τ/∂q_j, ∂τ/∂v_j, ∂τ/∂v̇_j) at the collocation times for the free joints j (kinopt's
        joint_torque_derivatives: one batched inverse-dynamics call)."""
        P = control_matrix(np.asarray(x, float))
        tau, ga, gq, gv = joint_torque_derivatives(kept, B0 @ P, B1 @ P, B2 @ P, idx, all_rows)
        return tau, gq, gv, ga

    def jacobians(x):
        """τ (samples, n), v (samples, n) and their Jacobians in x (samples, n, nx), x[r·m + c] = P[3 + r, idx[c]]."""
        tau, gq, gv, ga = derivatives(x)
        P = control_matrix(np.asarray(x, float))
        dtau = sum(np.einsum("kcj,kr->kjrc", g, B) for g, B in zip((gq, gv, ga), Bi)).reshape(samples, n, -1)
        dv = np.zeros((samples, n, interior, idx.size))
        dv[:, idx, :, np.arange(idx.size)] = Bi[1][None, :, :]  # v = B1 P: joint idx[c] moves with its own column
        return tau, B1 @ P, dtau, dv.reshape(samples, n, -1)

    def effort_value(tau):
        return float(quad @ np.sum(W * tau**2, axis=1))

    def effort(x):
        """E(x) (float x), or E with its gradient (AutoDiffXd x): ∂E/∂x = Σ_k 2 quad_k (W τ_k)ᵀ ∂τ_k/∂x by the chain
        rule through q = B0 P, v = B1 P, v̇ = B2 P (written here: Drake's AutoDiffXd inverse dynamics costs ~0.5 ms
        a sample, the batched derivatives ~1 µs)."""
        if np.asarray(x).dtype != object:
            return effort_value(torques(x)[0])
        from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue

        xv = ExtractValue(x).ravel()
        tau, gq, gv, ga = derivatives(xv)
        w = 2.0 * quad[:, None] * W * tau
        grad = sum(B.T @ np.einsum("kcj,kj->kc", g, w) for g, B in zip((gq, gv, ga), Bi)).ravel()
        return AutoDiffXd(effort_value(tau), grad @ ExtractGradient(x))

    cos = cosine_path(q0, q1, duration).state(t)[0]
    ends = B0[:, :3] @ np.tile(q0, (3, 1)) + B0[:, -3:] @ np.tile(q1, (3, 1))
    fit = np.linalg.lstsq(B0[:, 3:-3], cos - ends, rcond=None)[0]
    return effort, control_matrix, fit[:, idx].ravel(), torques, jacobians


def min_effort_trajectory(plant, context, q_start, q_end, duration: float, free, lower, upper,
                          velocity_cap=np.inf, samples: int = 41, control_points: int = 12,
                          out_samples: int = 201, weights=None, limits=None, corridor: float | None = None,
                          inverse_dynamics=None, via=None, via_times=None, objective: str = "effort") -> OptimizedMotion:
    """The minimum-effort trajectory (module docstring); `free` marks the joints allowed to move.

    limits: an exo_opt.motion.limits.Limits (acceleration, jerk, torque, drive envelope); without
    it only the range, the velocity cap and the default jerk limit apply. corridor: rad (default
    DEFAULT_CORRIDOR_DEG). inverse_dynamics(q, v, a): batched, for the dense verification.
    via (k, n), via_times (k,) s: the spline passes through each via-point at its time (equalities on the control
    points); the corridor and progress rows (defined on the straight path) are then replaced by: every moving
    joint within the range of its values over start, via-points and goal (no overshoot). objective: "effort"
    (∫Στ² dt, the default) or "jerk" (∫Σ q‴² dt, the human-like criterion of Flash & Hogan, under the same
    limits: the two conflict, so both are offered).
    """
    from pydrake.solvers import MathematicalProgram, Solve

    from ..dynamics import inverse_dynamics as plant_id
    from .limits import Limits, check_motion

    q0, q1 = (np.asarray(x, dtype=float) for x in (q_start, q_end))
    n = q0.size
    if limits is None:
        limits = Limits.make(n, lower=lower, upper=upper, velocity=velocity_cap,
                             jerk=default_jerk_limit(q0, q1, duration))
    if inverse_dynamics is None:
        def inverse_dynamics(q, v, a):
            return plant_id(plant, context, q, v, a)
    corridor = np.deg2rad(DEFAULT_CORRIDOR_DEG) if corridor is None else float(corridor)
    if not (np.isfinite(corridor) and corridor > 0):
        raise ExoOptError(f"corridor {corridor!r} rad must be a positive finite angle")
    if objective not in OBJECTIVES:
        raise ExoOptError(f"objective {objective!r}: give one of {', '.join(OBJECTIVES)}")
    via = None if via is None or len(via) == 0 else np.atleast_2d(np.asarray(via, float))
    effort, control_matrix, x0, torques, jacobians = _problem(plant, context, q0, q1, duration, free, samples,
                                                              control_points, weights)
    idx = np.flatnonzero(np.asarray(free, dtype=bool))
    interior = control_points - 6
    nx = interior * idx.size
    maps = derivative_control_maps(duration, control_points)
    scale = np.ones(n)
    vcap = limits.speed_limit()

    def linear_rows(M, j):
        """A (rows, nx) and the constant part of M @ P[:, j] for joint j (M acts on all control points)."""
        col = int(np.flatnonzero(idx == j)[0])
        A = np.zeros((M.shape[0], nx))
        A[:, col::idx.size] = M[:, 3:-3]
        fixed = M[:, :3].sum(axis=1) * q0[j] + M[:, -3:].sum(axis=1) * q1[j]
        return A, fixed

    points = np.vstack([q0, q1] if via is None else [q0, via, q1])
    if via is not None:
        from .via import minjerk_via_path, minjerk_via_times

        times = (minjerk_via_times(points, duration) if via_times is None
                 else np.concatenate([[0.0], np.asarray(via_times, float), [duration]]))
        # the initial guess: the least-squares fit of the minimum-jerk via-point motion (Flash & Hogan)
        tt = np.linspace(0.0, duration, 4 * control_points)
        B = _basis(duration, control_points, tt)[0]
        ref = minjerk_via_path(points, times).state(tt)[0]
        ends = B[:, :3] @ np.tile(q0, (3, 1)) + B[:, -3:] @ np.tile(q1, (3, 1))
        x0 = np.linalg.lstsq(B[:, 3:-3], ref - ends, rcond=None)[0][:, idx].ravel()
        Bv = _basis(duration, control_points, times[1:-1])[0]
    result, xs, resolves = None, x0, 0
    for attempt in range(TIGHTEN_TRIES + 1):
        prog = MathematicalProgram()
        x = prog.NewContinuousVariables(nx, "ctrl")
        if objective == "effort":
            prog.AddCost(effort, x)
        else:  # ∫ Σ q‴² dt: the jerk is constant on each of the control_points - 3 equal knot spans
            h = duration / (control_points - 3)
            Q, b = np.zeros((nx, nx)), np.zeros(nx)
            for j in idx:
                A, fixed = linear_rows(maps[2], j)
                Q += 2 * h * A.T @ A
                b += 2 * h * A.T @ fixed
            prog.AddQuadraticCost(Q, b, x, is_convex=True)
        eye = np.eye(control_points)
        for j in idx:
            for M, bound in ((eye, None), (maps[0], vcap[j]), (maps[1], limits.acceleration[j]),
                             (maps[2], limits.jerk[j])):
                A, fixed = linear_rows(M, j)
                if bound is None:  # positions: the joint range, and (without via-points) between start and goal
                    # (with via-points the joint range only: a via-point at a joint's extreme would pin the
                    # convex-hull bound's control points flat around it)
                    lo = limits.lower[j] if via is not None else max(limits.lower[j], min(q0[j], q1[j]))
                    hi = limits.upper[j] if via is not None else min(limits.upper[j], max(q0[j], q1[j]))
                else:
                    if not np.isfinite(bound):
                        continue
                    lo, hi = -bound, bound
                prog.AddLinearConstraint(A, np.full(len(A), lo) - fixed, np.full(len(A), hi) - fixed, x)
        if via is None:
            _add_corridor(prog, x, q0, q1, idx, interior, corridor)
            _add_monotone_progress(prog, x, q0, q1, idx, linear_rows, maps[0])
        else:
            for j in idx:  # through every via-point at its time
                A, fixed = linear_rows(Bv, j)
                prog.AddLinearEqualityConstraint(A, via[:, j] - fixed, x)
        _add_torque_rows(prog, x, torques, jacobians, limits, scale)
        prog.SetInitialGuess(x, xs)  # the previous program's solution as values (its variables are not this one's)
        result = Solve(prog)
        if not result.is_success():
            raise ExoOptError(f"trajectory optimisation found no motion within the limits "
                              f"({result.get_solution_result().name}); lengthen the duration, widen the corridor "
                              "or relax the limits")
        xs = np.asarray(result.GetSolution(x), float)
        P = control_matrix(xs)
        path = spline_path(duration, P)
        peaks = check_motion(path, limits, inverse_dynamics, strict=False)
        bad = [v for v in peaks.violations if v.kind in ("torque", "envelope")]
        if peaks.violations and (not bad or attempt == TIGHTEN_TRIES):
            peaks.raise_first()
        if not bad:
            break
        resolves += 1
        for v in bad:
            scale[v.joint] = min(scale[v.joint], scale[v.joint] / (v.ratio * (1 + 1e-4)))
    if via is None:
        check_corridor(path, corridor)
    else:
        err = float(np.max(np.abs(path.state(times[1:-1])[0] - via)))
        if err > 1e-6:
            raise ExoOptError(f"optimal timing: the motion misses a via-point by {err:.3g} rad")
    return OptimizedMotion(path.sample(out_samples), effort(xs), effort(x0), result.get_solver_id().name(),
                           str(result.get_solution_result()), path, corridor, float(np.max(limits.jerk[idx])),
                           resolves)


def _add_corridor(prog, x, q0, q1, idx, interior, corridor) -> None:
    """Corridor rows on every interior control point (module docstring): distance from the straight line within
    `corridor` (Lorentz cone: corridor >= ‖perp (P_k - q0)‖₂) and progress along it within [0, |Δq|]."""
    dq = (q1 - q0)[idx]
    length = float(np.linalg.norm(dq))
    u = dq / length
    perp = np.eye(idx.size) - np.outer(u, u)
    m = idx.size
    for k in range(interior):
        sel = np.zeros((m, interior * m))
        sel[:, k * m:(k + 1) * m] = np.eye(m)  # x row k -> control point 3 + k of the free joints
        A = np.vstack([np.zeros((1, interior * m)), perp @ sel])
        b = np.concatenate([[corridor], -perp @ q0[idx]])
        prog.AddLorentzConeConstraint(A, b, x)
        prog.AddLinearConstraint((u @ sel)[None, :], [u @ q0[idx]], [u @ q0[idx] + length], x)


def _add_monotone_progress(prog, x, q0, q1, idx, linear_rows, D1) -> None:
    """Progress along the straight path never decreases: uᵀ q̇ >= 0 on every control point of the velocity spline."""
    dq = (q1 - q0)[idx]
    u = dq / float(np.linalg.norm(dq))
    A, fixed = 0.0, 0.0
    for c, j in zip(u, idx):
        Aj, fj = linear_rows(D1, j)
        A, fixed = A + c * Aj, fixed + c * fj
    prog.AddLinearConstraint(A, -fixed, np.full(len(A), np.inf), x)


def _add_torque_rows(prog, x, torques, jacobians, limits, scale) -> None:
    """|τ_j| <= T_j and |τ_j| <= E_j(|v_j|) at the collocation times (nonlinear constraints)."""
    env = limits.envelope
    limited = np.isfinite(limits.torque) | (env.driven if env is not None else False)
    if not np.any(limited):
        return
    cols = np.flatnonzero(limited)

    def rows_of(tau, v, const=True):
        """The rows' values (const) or, given the Jacobians of τ and v, the rows' Jacobian (not const)."""
        out = []
        for j in cols:
            if np.isfinite(limits.torque[j]):
                T = limits.torque[j] * scale[j] if const else 0.0
                out += [tau[:, j] - T, -tau[:, j] - T]
            if env is not None and env.driven[j]:
                T_pk, T_st, w0 = env.peak_torque[j] * scale[j], env.stall_torque[j] * scale[j], env.no_load_speed[j]
                out += [tau[:, j] - (T_pk if const else 0.0), -tau[:, j] - (T_pk if const else 0.0)]
                for s1 in (1.0, -1.0):
                    for s2 in (1.0, -1.0):
                        out.append(s1 * tau[:, j] + s2 * (T_st / w0) * v[:, j] - (T_st if const else 0.0))
        return np.concatenate(out)

    def values(xv):  # the rows and their Jacobian in x (the same linear combinations of τ's and v's Jacobians)
        tau, v, dtau, dv = jacobians(xv)
        return rows_of(tau, v), rows_of(dtau, dv, const=False)

    from .kinopt import _with_gradient

    with_gradient = _with_gradient(values)

    def rows(xv):
        return rows_of(*torques(xv)) if np.asarray(xv).dtype != object else with_gradient(xv).ravel()

    m = len(rows(np.zeros(x.size)))
    prog.AddConstraint(rows, np.full(m, -np.inf), np.zeros(m), x)


def check_corridor(path: TimedPath, corridor: float, points: int = 2001) -> float:
    """Largest distance off the straight path, progress outside [0, 1] or decreasing, refused beyond the corridor
    (plus 1e-6 rad for the solver's feasibility tolerance); returns the distance (rad)."""
    t = np.linspace(0.0, path.duration, points)
    q = path.state(t)[0]
    dq = path.q_end - path.q_start
    L = float(np.linalg.norm(dq))
    u = dq / L
    rel = q - path.q_start
    along = rel @ u
    perp = rel - np.outer(along, u)
    dev = float(np.max(np.linalg.norm(perp, axis=1)))
    if dev > corridor + 1e-6 or np.min(along) < -1e-6 or np.max(along) > L + 1e-6 or np.min(np.diff(along)) < -1e-6:
        raise ExoOptError(f"optimal timing: the motion leaves its corridor (distance {np.degrees(dev):.3g} deg from the "
                          f"straight path, corridor {np.degrees(corridor):.3g} deg)")
    return dev


def time_optimal(q0, q1, duration, limits, env):
    """The registry's optimal law (exo_opt.motion.laws): min_effort_trajectory on env.plant in env.context (or
    env.optimizer, a caller's own), the joints that move free; info: effort, solver, re-solves, and the comparison
    with minimum jerk (exo_opt.motion.compare.minjerk_comparison)."""
    from .compare import minjerk_comparison
    from .laws import LawResult

    if env.optimizer is not None:
        path, info = env.optimizer(q0, q1, duration, limits, env.corridor)
        return LawResult(path, None, info)
    if env.plant is None:
        raise ExoOptError("timing optimal needs a plant to optimise on")
    via = env.via
    points = np.vstack([q0, q1] if via is None else [q0, via, q1])
    free = np.any(np.abs(points - q0) > 0, axis=0)
    n_cp = 12 if via is None else 12 + 3 * len(via)
    objective = env.objective or "effort"
    res = min_effort_trajectory(env.plant, env.context, q0, q1, duration, free, limits.lower,
                                limits.upper, limits=limits, corridor=env.corridor,
                                inverse_dynamics=env.inverse_dynamics, via=via, via_times=env.via_times,
                                objective=objective, control_points=n_cp)
    return LawResult(res.path, None, {
        "effort_N2m2s": res.effort, "effort_initial_N2m2s": res.effort_initial, "corridor_rad": res.corridor,
        "jerk_limit_rad_s3": res.jerk_limit, "solver": res.solver, "resolves": res.resolves,
        "objective": ("minimum effort ∫Στ² dt" if objective == "effort" else "minimum jerk ∫Σ q‴² dt") +
                     (" (human-likeness: jerk bounded, progress monotone, corridor)" if via is None else
                      " through the via-points at their times (no corridor: it is defined on the straight path)"),
        "versus_minjerk": minjerk_comparison(res.path)})
