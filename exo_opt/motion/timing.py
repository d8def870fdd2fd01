"""Timing laws of a rest-to-rest joint-space motion, each verified against every limit it was given.

- "cosine": eq. (15) of 001_ab6dbec3f0a6a0d3.txt over a given duration (profiles.py).
- "minjerk": the minimum-jerk quintic of Flash & Hogan (1985) over a given duration (profiles.py).
- "toppra": the fastest motion along the straight joint path under velocity, acceleration, torque
  limits and drive envelopes (toppra, with exo_opt.motion.toppra_constraints).
- "ruckig": the fastest jerk-limited motion, all joints synchronised (ruckig); not a straight path.
- "optimal": the minimum-effort motion of a given duration in a corridor around the straight path
  (exo_opt.motion.optimize, on a plant).
- "kinopt": the fastest motion along the straight path under velocity, acceleration, jerk and torque
  limits at once (exo_opt.motion.kinopt, Drake's KinematicTrajectoryOptimization, on a plant).
- "recorded": a recorded trajectory's own timing (exo_opt.motion.recorded), optionally slowed uniformly.
The laws are rows of one registry (exo_opt.motion.laws.LAWS); this table is what the rows say.

Which limit does what (anything else is refused by `Timing`):

| law     | duration | velocity   | acceleration | jerk       | torque / drives |
|---------|----------|------------|--------------|------------|-----------------|
| cosine  | given    | checked    | checked      | checked    | checked         |
| minjerk | given    | checked    | checked      | checked    | checked         |
| toppra  | found    | constraint | required     | refused    | constraint      |
| ruckig  | found    | constraint | required     | required   | checked         |
| optimal | given    | constraint | constraint   | constraint | constraint      |
| kinopt  | found    | constraint | required     | required   | constraint      |
| recorded| the file | checked    | checked      | checked    | checked         |

Via-points: minjerk (Flash & Hogan's via-point solution), toppra (a spline through them), optimal (through
them at their times) and kinopt (at fixed fractions of its duration); cosine and ruckig refuse them (their
rows say why). "checked": the law's shape is fixed by its duration; a broken limit is refused with the value
needed and where (for cosine and minjerk with the duration that would meet it). Every law's
output is verified by exo_opt.motion.limits at both ends at rest, at every output sample and on
a dense internal grid (see there).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ExoOptError
from ..numerics import ceil_text
from ..quantities import Quantity
from .limits import UNITS, Limits, Peaks, accept_states, check_motion, check_static
from .profiles import TimedPath, Trajectory, check_samples, cosine_path, end_poses, minimum_jerk_path

from . import laws as _laws
from . import laws  # noqa: F401 (timing.laws: the registry, for callers that import this module as tm)

TIMINGS = _laws.names()  # the registry's (exo_opt.motion.laws)
FIXED_DURATION = _laws.given_duration()
GRIDPOINTS = 100  # toppra gridpoints along the path (see benchmarks/bench_toppra.py)
UNLIMITED = 1e9  # stands in for "no limit" (inf) where a solver needs finite bounds: never binding here
# What a user may ask of a timing law (CLI options, design and sweep files): above these it is a unit slip
MIN_DURATION_S = 1e-3  # a millisecond: no arm moves faster (below it Δq/T² overflows toward inf)
MAX_DURATION_S = 3600.0  # an hour: longer than any arm motion
MAX_VELOCITY_RAD_S = 1e3  # ~10,000 rpm at a joint
MAX_ACCELERATION_RAD_S2 = 1e6
MAX_JERK_RAD_S3 = 1e7
MAX_TORQUE_NM = 1e5  # a joint torque limit
MAX_CORRIDOR_DEG = 180.0  # optimal law: half-width of the corridor around the straight path


def _needing(kind: str) -> str:
    return ", ".join(n for n, w in _laws.LAWS.items() if kind in w.requires)


# The timing options a user gives (CLI --duration ... --corridor-deg, API keywords, sweep parameters), declared once
OPTIONS = (
    Quantity("duration_s", help=f"motion time, s, of the {_laws.duration_text()} timings (default: the motion's)",
             lo=MIN_DURATION_S, hi=MAX_DURATION_S, unit="s", flag="--duration"),
    Quantity("timing", "str", f"timing law, default cosine unless the motion names its own. {_laws.help_text()}",
             choices=TIMINGS),
    Quantity("max_vel_rad_s", help="joint speed limit, rad/s (default: the design's [limits] max_velocity_rad_s)",
             lo=0.0, lo_open=True, hi=MAX_VELOCITY_RAD_S, unit="rad/s", flag="--max-vel"),
    Quantity("max_acc_rad_s2", help=f"joint acceleration limit, rad/s^2 ({_needing('acceleration')})", lo=0.0,
             lo_open=True, hi=MAX_ACCELERATION_RAD_S2, unit="rad/s^2", flag="--max-acc"),
    Quantity("max_jerk_rad_s3", help=f"joint jerk limit, rad/s^3 ({_needing('jerk')})", lo=0.0, lo_open=True,
             hi=MAX_JERK_RAD_S3, unit="rad/s^3", flag="--max-jerk"),
    Quantity("objective", "str", "optimal only: minimise effort ∫Στ² dt (default) or jerk ∫Σq‴² dt (human-like, "
             "Flash & Hogan) under the same limits", choices=("effort", "jerk")),
    Quantity("corridor_deg", help="optimal only: half-width of the corridor around the straight joint path, deg "
             "(default 10)", lo=0.0, lo_open=True, hi=MAX_CORRIDOR_DEG, unit="deg"),
)


# Timing's limits, each a positive number in SI units (declared once: Timing checks them per instance)
_POSITIVE = {name: Quantity(name, lo=0.0, lo_open=True)
             for name in ("max_velocity", "max_acceleration", "max_jerk", "corridor")}


@dataclass(frozen=True)
class Timing:
    """How to time a motion, and its limits (SI; None: none given). See the module's table.

    source: where the limits come from, for messages: "cli" (--max-vel, --max-acc, --max-jerk,
    --max-tau), "design" (a [[motions]] table's keys) or "" (plain names).
    corridor: optimal only, half-width (rad) of the corridor around the straight joint path.
    """

    kind: str = "cosine"
    max_velocity: float | None = None  # rad/s, every joint (None: the design's cap)
    max_acceleration: float | None = None  # rad/s^2
    max_jerk: float | None = None  # rad/s^3
    torque_limits: tuple[float, ...] | None = None  # N·m per joint (inf: none)
    source: str = ""
    corridor: float | None = None  # rad (optimal)
    objective: str | None = None  # optimal: "effort" (default) or "jerk" (exo_opt.motion.optimize.OBJECTIVES)

    def __post_init__(self):
        law = _laws.law(self.kind)
        for name, quantity in _POSITIVE.items():  # SI, > 0 (the one checker)
            if getattr(self, name) is not None:
                quantity.check(getattr(self, name))
        if self.torque_limits is not None:
            tl = np.asarray(self.torque_limits, dtype=float)
            if tl.ndim != 1 or np.any(np.isnan(tl)) or np.any(tl <= 0):
                raise ExoOptError(f"torque limits {self.torque_limits!r} must be positive numbers of N·m (inf: none)")
        given = {"velocity": self.max_velocity, "acceleration": self.max_acceleration, "jerk": self.max_jerk,
                 "torque": self.torque_limits}
        for kind in law.requires:
            if given[kind] is None:
                raise ExoOptError(f"timing {self.kind} needs {'an' if kind == 'acceleration' else 'a'} {kind} limit "
                                  f"({_laws.FLAGS[kind]})")
        for kind, why in law.refuses.items():
            if given[kind] is not None:
                others = [n for n, w in _laws.LAWS.items() if kind not in w.refuses]
                raise ExoOptError(f"{_laws.FLAGS[kind].split()[0]} does not apply to --timing {self.kind}: {why}; use "
                                  f"{', '.join(others[:-1])} or {others[-1]}")
        if self.objective is not None and self.objective not in law.objectives:
            raise ExoOptError(f"objective {self.objective!r}: --timing {self.kind} minimises "
                              f"{' or '.join(law.objectives)}" if law.objectives else
                              f"objective {self.objective!r} does not apply to --timing {self.kind}")
        if self.corridor is not None and not law.corridor:
            with_corridor = [n for n, w in _laws.LAWS.items() if w.corridor]
            raise ExoOptError(f"a path corridor applies to --timing {' / '.join(with_corridor)} only, not {self.kind}")

    def labels(self) -> dict[str, str]:
        """How messages name each limit (see `source`)."""
        if self.source == "cli":
            return {"velocity": "--max-vel", "acceleration": "--max-acc", "jerk": "--max-jerk", "torque": "--max-tau"}
        if self.source == "design":
            return {"velocity": "max_velocity_rad_s", "acceleration": "max_acceleration_rad_s2",
                    "jerk": "max_jerk_rad_s3", "torque": "max_torque_Nm"}
        return {}


def overlay(base: "Timing | None", kind: str | None = None, max_velocity=None, max_acceleration=None, max_jerk=None,
            torque_limits=None, corridor=None, objective=None) -> "Timing":
    """The Timing a user's options ask for over a motion's own (`base`; None: the cosine law's): a limit given
    replaces the motion's; the motion's other limits stay while the law stays the motion's and are dropped when
    the options name another law. SI (corridor in rad); source "cli". `torques`, `animate` and `size` share it."""
    base = base or Timing()
    kind = kind or base.kind
    keep = kind == base.kind

    def pick(arg, own):
        return arg if arg is not None else (own if keep else None)

    return Timing(kind, pick(max_velocity, base.max_velocity), pick(max_acceleration, base.max_acceleration),
                  pick(max_jerk, base.max_jerk), pick(torque_limits, base.torque_limits), "cli",
                  pick(corridor, base.corridor), pick(objective, base.objective))


@dataclass(frozen=True)
class TimedMotion:
    """A verified timed motion: the exact law, its output samples, their torques and the checked peaks."""

    path: TimedPath
    trajectory: Trajectory
    tau: np.ndarray | None  # (samples, n) N·m at the output samples, if inverse dynamics was given
    peaks: Peaks  # over the ends at rest, the output samples and the internal grid
    limits: Limits
    info: dict  # law-specific facts (toppra gridpoints and refinements, optimiser result, ...)


def motion_limits(timing: Timing, n: int, names=None, velocity_cap=None, lower=None, upper=None,
                  envelope=None, default_jerk=None, linear=None) -> Limits:
    """The Limits a timing law must keep: the Timing's, the speed cap, the joint range, drives."""
    vcap = timing.max_velocity if velocity_cap is None else velocity_cap
    torque = timing.torque_limits
    if torque is not None and len(torque) != n:
        raise ExoOptError(f"{len(torque)} torque limits for {n} joints")
    jerk = timing.max_jerk if timing.max_jerk is not None else default_jerk
    labels = timing.labels()
    if timing.max_jerk is None and default_jerk is not None:  # not the user's --max-jerk: say whose it is
        labels = {**labels, "jerk": "the optimal law's default jerk limit (give --max-jerk to set one)"}
    return Limits.make(n, names, lower, upper, vcap, timing.max_acceleration, jerk, torque, envelope, labels, linear)


def timed_motion(q_start, q_end, timing: Timing, duration: float | None, samples: int,
                 inverse_dynamics: Callable | None = None, names=None, optimizer: Callable | None = None,
                 velocity_cap=None, lower=None, upper=None, envelope=None,
                 gridpoints: int = GRIDPOINTS, torques: bool = True, plant=None, context=None, via=None,
                 via_times=None, recording=None, linear=None) -> TimedMotion:
    """The rest-to-rest motion from q_start to q_end under `timing`, verified (module docstring).

    duration: s, for cosine, minjerk and optimal (toppra and ruckig find the shortest).
    inverse_dynamics(q, v, a) -> τ with rows = states (batched); needed for torque limits and drives.
    optimizer(q_start, q_end, duration, limits, corridor) -> (TimedPath, info) for "optimal"
    (exo_opt.motion.optimize on a plant). velocity_cap: per-joint speed limits (rad/s) resolved by the
    caller (default timing.max_velocity); lower/upper: joint range; envelope: a DriveEnvelope;
    gridpoints: toppra's; torques=False: no torques at the output samples and no torque peaks
    unless a torque limit or drive needs them (for callers that want the trajectory only); plant, context: the
    Drake plant and its Context, for laws that optimise on it (exo_opt.motion.laws.LawEnv).
    The law is the registry's row (exo_opt.motion.laws.LAWS). via (k, n): via-points the motion passes
    through (rad), via_times (k,) s: when (laws of given duration; default: the law's own choice); refused by
    the laws whose row says so. linear: per joint, prismatic (messages in m/s, N) or not.
    """
    q0, q1 = end_poses(q_start, q_end)
    samples = check_samples(samples)
    n = q0.size
    law = _laws.law(timing.kind)
    if not law.takes_duration and not law.recorded and (via is None or len(via) == 0) \
            and (np.abs(q0 - q1) <= 1e-8 + 1e-5 * np.abs(q1)).all():  # np.allclose(q0, q1), written out
        raise ExoOptError("start and end poses are equal: there is no motion to time")
    if law.takes_duration and duration is None:
        raise ExoOptError(f"timing {timing.kind} needs a duration (--duration S)")
    via_arr = None if via is None or len(via) == 0 else np.atleast_2d(np.asarray(via, float))
    default_jerk = law.jerk_default(q0, q1, duration, via_arr, via_times) if timing.max_jerk is None else None
    limits = motion_limits(timing, n, names, velocity_cap, lower, upper, envelope, default_jerk, linear)
    needs_dynamics = limits.needs_dynamics
    rest_tau = None  # the static torques at both end poses (2, n), once computed
    if needs_dynamics:
        if inverse_dynamics is None:
            raise ExoOptError(f"timing {timing.kind}: torque limits and drives need the plant's inverse dynamics")
        if not law.recorded:  # refuse early: no rest-to-rest law can hold an end pose it cannot hold
            rest_tau = check_static(q0, q1, limits, inverse_dynamics)
    lo, hi = limits.lower - 1e-12, limits.upper + 1e-12
    inside = (q0 >= lo) & (q0 <= hi) & (q1 >= lo) & (q1 <= hi)  # both poses within the range, per joint
    for j in np.flatnonzero(~inside) if not inside.all() else ():
        for pose, q in (("start", q0), ("end", q1)):
            if not lo[j] <= q[j] <= hi[j]:  # the same tolerance as `inside`
                raise ExoOptError(f"the {pose} pose puts {limits.names[j]} at {q[j]:.4g}, outside its range "
                                  f"[{limits.lower[j]:.4g}, {limits.upper[j]:.4g}]")
    if not law.takes_duration:  # a limit so small that no motion ends within MAX_DURATION_S: refused before solving
        check_duration_floor(timing.kind, q0, q1, limits, [k for k in _laws.KINEMATIC if k in law.keeps])
    if via is not None and len(via):
        via = np.atleast_2d(np.asarray(via, float))
        if via.shape[1] != n or not np.all(np.isfinite(via)):
            raise ExoOptError(f"via-points: {via.shape[1]} angles each for {n} joints, or not finite")
        if law.via is not None:
            raise ExoOptError(f"timing {timing.kind} cannot pass through via-points: {law.via}")
        if via_times is not None and not law.takes_duration:
            raise ExoOptError(f"via_time_s does not apply to --timing {timing.kind}: it finds the times itself")
        for k, point in enumerate(via):
            for j in range(n):
                if not limits.lower[j] - 1e-12 <= point[j] <= limits.upper[j] + 1e-12:
                    raise ExoOptError(f"via-point {k + 1} puts {limits.names[j]} at {point[j]:.4g}, outside its range "
                                      f"[{limits.lower[j]:.4g}, {limits.upper[j]:.4g}]")
    else:
        via, via_times = None, None
    if law.recorded != (recording is not None):
        raise ExoOptError(f"timing {timing.kind} is for recorded motions ([[motions]] file = ...) only" if law.recorded
                          else f"a recorded motion keeps its recorded timing (timing recorded), not {timing.kind}")
    env = _laws.LawEnv(inverse_dynamics, plant, context, gridpoints, timing.corridor, optimizer, via=via,
                       via_times=via_times, recording=recording, objective=timing.objective, rest_tau=rest_tau)
    res = law.time(q0, q1, duration, limits, env)
    path, grid_peaks, info, hint, kinematic = res.path, res.grid_peaks, res.info, res.hint, res.kinematic
    if not path.duration <= MAX_DURATION_S:  # e.g. toppra under --max-acc 1e-300: 10^150 s is no motion
        raise ExoOptError(f"{timing.kind} timing: the limits make the motion last {path.duration:.4g} s, longer than "
                          f"{MAX_DURATION_S:g} s; raise the acceleration / jerk / torque limits")
    traj = path.sample(samples)
    if not torques and not needs_dynamics:
        inverse_dynamics = None
    if kinematic is not None and not needs_dynamics:
        # no torque limit or drive: nothing needs a grid. The kinematic limits are checked exactly at the
        # profile's own extrema (_ruckig_extrema), the torques (reported, not limited) at the output samples
        # and both ends at rest, in one batched inverse-dynamics call
        rest_tau = None
        if inverse_dynamics is None:
            tau = None
        else:
            z = np.zeros((2, n))
            both = np.asarray(inverse_dynamics(np.vstack([traj.q, q0, q1]), np.vstack([traj.v, z]),
                                               np.vstack([traj.a, z])), float)
            tau, rest_tau = both[:-2], both[-2:]
        t_k, piece_k, q_k, v_k, a_k, _ = kinematic
        # the output samples hold both end poses exactly (TimedPath.sample), so q0 and q1 need no rows of their own;
        # `both` holds the torques at the samples and at both rest poses
        peaks = accept_states(limits, (traj.q, q_k), (traj.v, v_k), (traj.a, a_k), path.jerk(t_k, piece_k),
                              None if tau is None else both,
                              points=2 + len(traj.t) + len(t_k))
        if peaks is None:  # a limit is broken: the full check names it (joint, limit, value, where)
            peaks = check_motion(path, limits, inverse_dynamics, samples=(traj, tau), hint=hint, grid="none",
                                 extra=[kinematic], refine=False, rest_tau=rest_tau)
        return TimedMotion(path, traj, tau, peaks, limits, info)
    tau = None if inverse_dynamics is None else np.asarray(inverse_dynamics(traj.q, traj.v, traj.a), float)
    if grid_peaks is None:
        same_ends = rest_tau is not None and np.array_equal(path.q_start, q0) and np.array_equal(path.q_end, q1)
        peaks = check_motion(path, limits, inverse_dynamics, samples=(traj, tau), hint=hint, ends=path.rest_ends,
                             rest_tau=rest_tau if same_ends else None)  # the static torques at these very poses
    else:  # toppra verified its own grid (gridpoints from both sides, midpoints, refined maxima)
        peaks = grid_peaks.merge(check_motion(path, limits, inverse_dynamics, samples=(traj, tau), grid="none",
                                              ends=False))
    return TimedMotion(path, traj, tau, peaks, limits, info)


# Shortest rest-to-rest duration (s) of ANY motion of travel d keeping one limit alone: the bang-bang profiles of a
# single integrator (v: d/v), double (a: 2 sqrt(d/a)) and triple (j: (32 d/j)^(1/3), four jerk phases of T/4).
# Every law that keeps the limit lasts at least this; `needed` inverts it for a duration T.
DURATION_FLOORS = {
    "velocity": (lambda d, x: d / x, lambda d, T: d / T),
    "acceleration": (lambda d, x: 2.0 * np.sqrt(d / x), lambda d, T: 4.0 * d / T**2),
    "jerk": (lambda d, x: np.cbrt(32.0 * d / x), lambda d, T: 32.0 * d / T**3),
}


def check_duration_floor(law: str, q0, q1, limits: Limits, kinds=("velocity", "acceleration", "jerk")) -> None:
    """Refuse, naming the joint and the limit, when one kinematic limit alone makes every motion from q0 to q1 last
    longer than MAX_DURATION_S (e.g. --max-acc 1e-9: 8e4 s), before a solver is asked (ruckig then fails with an
    error code its Python enum does not know; toppra returns a motion of 10^150 s)."""
    d = np.abs(np.asarray(q1, float) - np.asarray(q0, float))
    kinds = list(kinds)
    if not kinds:
        return
    lims = np.array([limits.speed_limit() if kind == "velocity" else getattr(limits, kind) for kind in kinds])
    use = (d > 0) & np.isfinite(lims)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        floors = np.where(use, np.array([DURATION_FLOORS[kind][0](d, lim) for kind, lim in zip(kinds, lims)]), -np.inf)
    if not use.any() or floors.max() <= MAX_DURATION_S:  # the common case: nothing to refuse
        return
    worst = None
    for kind, lim in zip(kinds, lims):  # the first longest floor (kind, then joint order), as said below
        floor, needed = DURATION_FLOORS[kind]
        for j in np.flatnonzero(d > 0):
            if not np.isfinite(lim[j]):
                continue
            with np.errstate(divide="ignore", over="ignore"):
                T = float(floor(d[j], lim[j]))
            if worst is None or T > worst[0]:
                worst = (T, kind, int(j), float(lim[j]), float(needed(d[j], MAX_DURATION_S)))
    if worst is not None and not worst[0] <= MAX_DURATION_S:
        T, kind, j, lim, need = worst
        raise ExoOptError(f"{law} timing: {limits.limit_text(kind, j, lim)} alone makes the motion last at least "
                          f"{T:.4g} s, longer than {MAX_DURATION_S:g} s; raise it to at least {ceil_text(need)} "
                          f"{UNITS[kind]}")


def _limits(value, n: int, name: str, allow_inf: bool = False) -> np.ndarray:
    """Positive per-joint limits; with allow_inf, inf (no limit) becomes the non-binding UNLIMITED."""
    arr = np.asarray(value, dtype=float)
    arr = arr.copy() if arr.shape == (n,) else np.broadcast_to(arr, (n,)).copy()
    finite = np.isfinite(arr)
    if not (arr > 0).all() or (not allow_inf and not finite.all()):  # (NaN > 0) is False
        raise ExoOptError(f"{name} must be positive and finite for every joint, got {arr.tolist()}")
    return np.where(finite, arr, UNLIMITED)


# ---------------------------------------------------------------- the registry's functions (exo_opt.motion.laws)


def time_toppra(q0, q1, duration, limits: Limits, env) -> "_laws.LawResult":
    path, grid_peaks, info = toppra_path(q0, q1, limits, env.inverse_dynamics, env.gridpoints, env.via, env.rest_tau)
    if env.via is not None and len(env.via):
        info = {**info, "path": "natural cubic spline through the via-points, chord-length parameter"}
    return _laws.LawResult(path, grid_peaks, info)


def time_ruckig(q0, q1, duration, limits: Limits, env) -> "_laws.LawResult":
    path, info, kinematic = _ruckig_path(q0, q1, limits)
    return _laws.LawResult(path, None, info, "ruckig knows no torques: lower --max-acc / --max-jerk or use --timing toppra",
                           kinematic)


# ---------------------------------------------------------------- toppra

TOPPRA_MESSAGES = {
    "ErrShortPath": "the path is too short to time",
    "FailUncontrollable": "no timing of the straight path meets the limits",
    "ErrForwardPassFail": "toppra's forward pass failed numerically",
    "ErrUnknown": "toppra failed for an unknown reason",
}
# toppra is asked for this fraction below every torque limit, so the torque's bumps between gridpoints
# (~1e-5 relative at 100 gridpoints) stay within it; an excess the verification still finds tightens
TOPPRA_MARGIN = 1e-4
TIGHTEN_TRIES = 4  # re-solves with a joint's torque rows tightened after a between-gridpoint excess
ENVELOPE_PASSES = 6  # at most this many re-solves refining the envelope's tangent points
ENVELOPE_RTOL = 1e-4  # ... stopping when the duration changes less than this (relative)


def straight_toppra_path(q0, q1, grid: np.ndarray, x: np.ndarray) -> TimedPath:
    """The straight-path motion of toppra's solution: s̈ constant between gridpoints (x = ṡ² at gridpoints)."""
    dq = q1 - q0

    def line(s, order=0):  # p(s) = q0 + s dq and its derivatives
        return q0 + np.outer(s, dq) if order == 0 else np.broadcast_to(dq * (order == 1), (len(s), dq.size))

    return _toppra_timed_path(line, grid, x, q0, q1, straight=True)


def curved_toppra_path(geometry, grid: np.ndarray, x: np.ndarray) -> TimedPath:
    """toppra's solution along a curved path p(s) (a toppra SplineInterpolator on [0, 1]): s̈ constant between
    gridpoints, q = p(s), q̇ = p'(s) ṡ, q̈ = p'(s) s̈ + p''(s) ṡ² (x = ṡ² at gridpoints)."""
    q0, q1 = geometry(np.array([0.0, 1.0]))
    return _toppra_timed_path(geometry, grid, x, q0, q1)


def _toppra_timed_path(geometry, grid, x, q0, q1, straight: bool = False) -> TimedPath:
    """The TimedPath of toppra's gridpoint speeds x = ṡ² along p(s) = geometry(s) (geometry(s, k): k-th derivative)."""
    sd = np.sqrt(np.maximum(x, 0.0))
    ds = np.diff(grid)
    u = (x[1:] - x[:-1]) / (2.0 * ds)
    with np.errstate(divide="ignore"):
        dt = 2.0 * ds / (sd[:-1] + sd[1:])
    ts = np.concatenate([[0.0], np.cumsum(dt)])

    def evaluate(t, piece=None):
        i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(u) - 1) if piece is None \
            else np.asarray(piece, dtype=int)
        tau = np.clip(t - ts[i], 0.0, dt[i])
        s = np.clip(grid[i] + sd[i] * tau + 0.5 * u[i] * tau**2, grid[i], grid[i + 1])
        s_dot = np.maximum(sd[i] + u[i] * tau, 0.0)
        p1, p2 = geometry(s, 1), geometry(s, 2)
        return geometry(s), p1 * s_dot[:, None], p1 * u[i][:, None] + p2 * (s_dot**2)[:, None]

    return TimedPath("toppra", float(ts[-1]), q0, q1, evaluate, None, ts[1:-1].copy(), straight=straight)


@functools.lru_cache(maxsize=64)
def _straight_spline(q0: bytes, q1: bytes):
    """toppra's path of the straight joint segment q0 -> q1 (float64 bytes): the natural cubic spline through both
    ends on s in [0, 1], made once per pair of poses (a scipy CubicSpline costs ~10 % of a torque-limited solve; the
    sizing loop and sweeps re-time the same motion many times). toppra only evaluates it."""
    import toppra as ta

    return ta.SplineInterpolator([0.0, 1.0], np.vstack([np.frombuffer(q0), np.frombuffer(q1)]), bc_type="natural")


def clear_caches() -> None:
    """Forget the toppra objects kept per poses and per limits (benchmarks time a solve without them)."""
    _straight_spline.cache_clear()
    _kinematic_constraints.cache_clear()


@functools.lru_cache(maxsize=64)
def _kinematic_constraints(vmax: bytes, amax: bytes) -> tuple:
    """toppra's joint velocity and acceleration constraints for these limits (float64 bytes), made once:
    their constructors format every joint's limits into a description string (issue 24: ~8 % of a
    torque-limited toppra solve); toppra only reads them afterwards (compute_constraint_params)."""
    velocity, acceleration = _lean_kinematic_classes()
    v, a = np.frombuffer(vmax), np.frombuffer(amax)
    return velocity(np.column_stack([-v, v])), acceleration(np.column_stack([-a, a]))


@functools.lru_cache(maxsize=None)
def _lean_kinematic_classes() -> tuple:
    """toppra's JointVelocityConstraint and JointAccelerationConstraint (their rows and bounds: the methods are
    toppra's) without the per-joint description their constructors format with numpy's array printing (~0.2 ms
    each at 7 joints, more than the rest of a constraint's making); `repr` says the limits' count instead.
    tests/test_timing.py checks that their state equals toppra's own constraints' (all but that string)."""
    import toppra.constraint as constraint
    from toppra.constraint import DiscretizationType
    from toppra.constraint.linear_constraint import LinearConstraint

    class ParamsKept:
        """compute_constraint_params kept for the last path and gridpoints: these constraints' parameters depend only
        on their limits (fixed at construction), the path (held, compared by identity: toppra only evaluates it) and
        the gridpoints, and the straight path's spline and these constraints are both kept per poses / limits, so a
        re-timed motion reuses them (~0.2 ms per solve). The arrays are made read-only: nothing may change them."""

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            if kwargs or not all(isinstance(x, (int, float)) for x in args):
                return super().compute_constraint_params(path, gridpoints, *args, **kwargs)
            key = (np.asarray(gridpoints, dtype=float).tobytes(), args)
            kept = self.__dict__.get("_params_kept")
            if kept is not None and kept[0] is path and kept[1] == key:
                return kept[2]
            out = super().compute_constraint_params(path, gridpoints, *args)
            for x in out:
                if isinstance(x, np.ndarray):
                    x.flags.writeable = False
            self._params_kept = (path, key, out)
            return out

    class JointVelocity(ParamsKept, constraint.JointVelocityConstraint):
        def _assert_valid_limits(self):  # toppra's checks, the description string left out
            assert self.vlim.shape[1] == 2, "Wrong input shape."
            for i in np.flatnonzero(self.vlim[:, 0] >= self.vlim[:, 1])[:1]:
                raise ValueError("Bad velocity limits: {:} (lower limit) > {:} (higher limit)".format(
                    self.vlim[i, 0], self.vlim[i, 1]))
            self._format_string = f"    Velocity limit: {self.dof} joints\n"

    class JointAcceleration(ParamsKept, constraint.JointAccelerationConstraint):
        def __init__(self, alim):  # toppra's constructor (Interpolation), the description string left out
            LinearConstraint.__init__(self)
            self.alim = np.array(alim, dtype=float)
            if np.isnan(self.alim).any():
                raise ValueError("Bad acceleration given: %s" % self.alim)
            self.dof = self.alim.shape[0]
            self.set_discretization_type(DiscretizationType.Interpolation)
            assert self.alim.shape[1] == 2, "Wrong input shape."
            self._format_string = f"    Acceleration limit: {self.dof} joints\n"
            self.identical = True

    return JointVelocity, JointAcceleration


@functools.lru_cache(maxsize=None)
def _lean_toppra_class():
    """toppra's TOPPRA with its seidel LP solver made directly and its two passes written out on floats.

    Written by hand, for speed (issue 24: toppra's Python per stage, not the LPs, was most of a solve):
    - The solver is the one toppra's own constructor picks for linear constraints: seidel, which it always lists
      first as available. Made directly, it skips toppra's availability probe (two importlib find_spec calls per
      solve, ~0.25 ms), which only matters for conic constraints or other solvers.
    - `compute_controllable_sets` and `compute_parameterization` are toppra's backward and forward passes
      (reachability_algorithm.py, with time_optimal_algorithm.py's _one_step / _forward_step inlined): the very
      same solve_stagewise_optim calls with the same arguments in the same order (the solver warm-starts from
      its previous call), the same arithmetic, clamps, retries and warnings, on Python floats instead of numpy
      scalars and per-stage arrays (~1.3 ms of a 100-gridpoint solve). So the results are toppra's bit for bit:
      tests/test_timing.py compares this class with toppra's TOPPRA on torque-limited, drive-envelope and
      via-point problems and on infeasible ones.
    """
    import logging
    import math

    import toppra.algorithm as algo
    import toppra.exceptions as exceptions
    from toppra.algorithm.algorithm import ParameterizationAlgorithm, ParameterizationReturnCode
    from toppra.algorithm.reachabilitybased import reachability_algorithm
    from toppra.constants import MAX_TRIES, SMALL, TINY
    from toppra.solverwrapper.cy_seidel_solverwrapper import seidelWrapper

    toppra_log = logging.getLogger(reachability_algorithm.__name__)  # toppra's own logger of that pass
    up = np.array([1e-9, -1.0])  # toppra's g_upper of _one_step, and its negation
    down = -up

    class LeanTOPPRA(algo.TOPPRA):
        def __init__(self, constraint_list, path, gridpoints):
            ParameterizationAlgorithm.__init__(self, constraint_list, path, gridpoints=gridpoints,
                                               parametrizer="ParametrizeConstAccel")
            self.solver_wrapper = seidelWrapper(self.constraints, self.path, self.gridpoints, solve_lp1d=True)
            self._solve = self.solver_wrapper.solve_stagewise_optim
            deltas = self.solver_wrapper.get_deltas()
            g = np.empty((len(deltas), 2))  # toppra's _forward_step objective per stage: [-2 Δ_i, -1]
            g[:, 0], g[:, 1] = -2 * deltas, -1.0
            self._forward_g = list(g)

        def compute_controllable_sets(self, sdmin, sdmax):
            """toppra's backward pass (ReachabilityAlgorithm.compute_controllable_sets): the same solves in the same
            order, the same clamp of a negative lower end to 0 and the same early return at the first NaN stage,
            with the stage's ends kept as floats (no per-stage array views, NaN tests on arrays or debug logging)."""
            assert sdmin <= sdmax and 0 <= sdmin
            N = self._N
            K = np.zeros((N + 1, 2))
            K[N] = [sdmin ** 2, sdmax ** 2]
            lo, hi = float(K[N, 0]), float(K[N, 1])
            solve, nan = self._solve, math.nan
            self.solver_wrapper.setup_solver()
            for i in range(N - 1, -1, -1):
                x_upper = solve(i, None, up, nan, nan, lo, hi)[1]  # toppra's _one_step: the upper end first
                lo, hi = solve(i, None, down, nan, nan, lo, hi)[1], x_upper
                if lo < 0:
                    lo = 0.0
                K[i, 0], K[i, 1] = lo, hi
                if lo != lo or hi != hi:
                    toppra_log.warning("A numerical error occurs: The controllable set at step "
                                        "[{:d} / {:d}] can't be computed.".format(i, N + 1))
                    return K
            self.solver_wrapper.close_solver()
            return K

        def compute_parameterization(self, sd_start, sd_end, return_data=False):
            """toppra's ReachabilityAlgorithm.compute_parameterization: the backward pass, then the greedy forward
            pass (the largest controllable x at every stage, toppra's retries with x reduced on a numerically
            infeasible stage, its margins TINY and 0.9999, its clamp into K), the same arithmetic in the same order
            on floats instead of numpy scalars; the same return values, problem data and warnings."""
            if sd_end < 0 or sd_start < 0:
                raise exceptions.BadInputVelocities(
                    "Negative path velocities: path velocities must be positive: (%s, %s)" % (sd_start, sd_end))
            K = self.compute_controllable_sets(sd_end, sd_end)
            data = self._problem_data
            if np.isnan(K).any():
                toppra_log.warning("An error occurred when computing controllable velocities. "
                                   "The path is not controllable, or is badly conditioned.")
                data.return_code = ParameterizationReturnCode.FailUncontrollable
                return (None, None, None, K) if return_data else (None, None, None)
            data.K = K
            x_start = sd_start ** 2
            if x_start + SMALL < K[0, 0] or K[0, 1] + SMALL < x_start:
                toppra_log.warning("The initial velocity is not controllable. {:f} not in ({:f}, {:f})".format(
                    x_start, K[0, 0], K[0, 1]))
                data.return_code = ParameterizationReturnCode.FailUncontrollable
                return (None, None, None, K) if return_data else (None, None, None)
            N = self.solver_wrapper.get_no_stages()
            deltas = self.solver_wrapper.get_deltas().tolist()
            xs, us = np.zeros(N + 1), np.zeros(N)
            v_vec = np.zeros((N, self.solver_wrapper.get_no_vars() - 2))  # no auxiliary variables (seidel)
            k_lo, k_hi = K[:, 0].tolist(), K[:, 1].tolist()
            solve, g = self._solve, self._forward_g
            xs[0] = x_start
            x = float(xs[0])
            tries, i = 0, 0
            self.solver_wrapper.setup_solver()
            while i < self._N:
                u = solve(i, None, g[i], x, x, k_lo[i + 1], k_hi[i + 1])[0]  # toppra's _forward_step
                if u != u:  # NaN: numerically infeasible
                    if tries < MAX_TRIES:
                        x = max(x - TINY, 0.999 * x)
                        xs[i] = x
                        tries += 1
                        toppra_log.warning("A numerical error occurs: the instance is controllable but forward pass "
                                           "fails. Attempt to try again with x[i] slightly reduced.\n"
                                           "x[{:d}] reduced from {:.6f} to {:.6f}".format(i, x + SMALL, x))
                    else:
                        toppra_log.warning("Number of trials (to reduce xs[i]) reaches limits. "
                                           "Compute parametrization fails!")
                        xs[i + 1:] = np.nan
                        break
                else:
                    tries = 0
                    us[i] = u
                    x_next = x + 2 * deltas[i] * u
                    x_next = max(x_next - TINY, 0.9999 * x_next)
                    x = min(k_hi[i + 1], max(k_lo[i + 1], x_next))
                    xs[i + 1] = x
                    i += 1
            self.solver_wrapper.close_solver()
            sd_vec, sdd_vec = np.sqrt(xs), np.copy(us)
            data.sd_vec, data.sdd_vec = sd_vec, sdd_vec
            data.return_code = (ParameterizationReturnCode.ErrUnknown if np.isnan(sd_vec).any()
                                else ParameterizationReturnCode.Ok)
            return (sdd_vec, sd_vec, v_vec, K) if return_data else (sdd_vec, sd_vec, v_vec)

    return LeanTOPPRA


def toppra_path(q0, q1, limits: Limits, inverse_dynamics: Callable | None = None,
                gridpoints: int = GRIDPOINTS, via=None, rest_tau=None) -> tuple[TimedPath, Peaks | None, dict]:
    """Fastest motion along the straight path under `limits` (toppra); verified on its own grid.

    via (k, n): via-points; the path is then the natural cubic spline through q0, via, q1 in the chord-length
    parameter (exo_opt.motion.via.chord_parameters), C² in s.

    Returns (path, peaks over the gridpoints from both sides + midpoints + refined maxima, info).
    A torque excess between gridpoints tightens that joint's rows and re-solves (TIGHTEN_TRIES);
    with drives the envelope's tangent points are refined (ENVELOPE_PASSES; toppra_constraints).
    rest_tau (2, n): the static torques at q0 and q1 if the caller computed them (check_static), for the checks.
    """
    import toppra as ta

    from .toppra_constraints import TorqueEnvelopeConstraint

    n = q0.size
    if int(gridpoints) < 3:
        raise ExoOptError(f"toppra needs at least 3 gridpoints, got {gridpoints}")
    grid = np.linspace(0.0, 1.0, int(gridpoints))
    if via is None or len(via) == 0:
        via, geometry = None, None
        path = _straight_spline(q0.tobytes(), q1.tobytes())
    else:
        from .via import chord_parameters

        points = np.vstack([q0, via, q1])
        path = geometry = ta.SplineInterpolator(chord_parameters(points), points, bc_type="natural")
    vmax = _limits(limits.speed_limit(), n, "max velocity (rad/s)", allow_inf=True)
    amax = _limits(limits.acceleration, n, "max acceleration (rad/s^2)")
    cons = list(_kinematic_constraints(vmax.tobytes(), amax.tobytes()))
    info = {"gridpoints": int(gridpoints), "tightened": {}, "durations_s": []}
    tc = None
    if limits.needs_dynamics:
        # tangent points of the envelope: start at the x the speed caps allow (toppra_constraints)
        dq = np.abs(q1 - q0) if geometry is None else np.max(np.abs(geometry(grid, 1)), axis=0)
        with np.errstate(divide="ignore", over="ignore"):
            x_cap = float(np.min(np.where(dq > 0, (np.minimum(vmax, 1e6) / dq) ** 2, np.inf)))
        tc = TorqueEnvelopeConstraint(inverse_dynamics, limits.torque, limits.envelope,
                                      np.full(len(grid), x_cap) if limits.envelope is not None else None,
                                      np.full(n, 1.0 - TOPPRA_MARGIN))
        cons.append(tc)
    lean_toppra = _lean_toppra_class()
    best, tries = None, 0
    kin_tries, kin_scale = 0, {"velocity": np.ones(n), "acceleration": np.ones(n)}
    while True:
        instance = lean_toppra(cons, path, grid)  # toppra's TOPPRA, its results bit for bit
        sdd, sd, _, K = instance.compute_parameterization(0.0, 0.0, return_data=True)
        code = instance.problem_data.return_code
        if code.name != "Ok" or sd is None or not np.isfinite(sd).all():
            if best is not None:  # a refinement pass failed numerically: keep the verified best
                break
            if tc is not None and tc.envelope is not None and np.max(tc.tangent_x) > 1e-6 * x_cap:
                # the first tangents (at the speed cap) cost most torque at rest: try tangents at lower speeds
                tc.tangent_x = tc.tangent_x / 16.0
                continue
            raise ExoOptError(_toppra_failure(code, K, grid, tc, limits))
        x = np.asarray(sd, float) ** 2
        if ((x[:-1] <= 0) & (x[1:] <= 0)).any():
            i = int(np.flatnonzero((x[:-1] <= 0) & (x[1:] <= 0))[0])
            raise ExoOptError(f"toppra: the limits stop the motion at s = {grid[i]:.3f} (path speed 0 on an interval); "
                              "raise the torque limits or choose other drives")
        tp = straight_toppra_path(q0, q1, grid, x) if geometry is None else curved_toppra_path(geometry, grid, x)
        info["durations_s"].append(tp.duration)
        if geometry is not None and kin_tries < TIGHTEN_TRIES:
            # a curved path's q̈ = p' s̈ + p'' ṡ² and q̇ = p' ṡ bulge between gridpoints: tighten and re-solve
            from dataclasses import replace as _replace

            kin_only = _replace(limits, torque=np.full(n, np.inf), envelope=None)
            kin_bad = [v for v in check_motion(tp, kin_only, strict=False, ends=False).violations
                       if v.kind in ("velocity", "acceleration")]
            if kin_bad:
                kin_tries += 1
                for v in kin_bad:
                    kin_scale[v.kind][v.joint] /= v.ratio * (1 + 1e-4)
                    info["tightened"][f"{limits.names[v.joint]} {v.kind}"] = float(kin_scale[v.kind][v.joint])
                velocity, acceleration = _lean_kinematic_classes()
                cons[0] = velocity(np.column_stack([-vmax, vmax]) * kin_scale["velocity"][:, None])
                cons[1] = acceleration(np.column_stack([-amax, amax]) * kin_scale["acceleration"][:, None])
                continue
        if tc is None:
            return tp, None, info
        peaks = check_motion(tp, limits, inverse_dynamics, grid="midpoints", extra=[_gridpoint_states(tp, grid, x, tc, geometry)],
                             strict=False, rest_tau=rest_tau if geometry is None else None)  # (curved: p(0), p(1))
        dyn_bad = [v for v in peaks.violations if v.kind in ("torque", "envelope")]
        if peaks.violations and (not dyn_bad or tries >= TIGHTEN_TRIES):
            if best is not None:
                break
            peaks.raise_first()
        if dyn_bad:  # torque above a limit between gridpoints: tighten that joint's rows, solve again
            tries += 1
            for v in dyn_bad:
                tc.scale[v.joint] = min(tc.scale[v.joint], tc.scale[v.joint] / (v.ratio * (1 + 1e-4)))
                info["tightened"][limits.names[v.joint]] = float(tc.scale[v.joint])
            continue
        improved = best is None or tp.duration < best[0].duration * (1 - ENVELOPE_RTOL)
        if best is None or tp.duration < best[0].duration:
            best = (tp, peaks)
        if limits.envelope is None or not improved or len(info["durations_s"]) > ENVELOPE_PASSES:
            break
        tc.tangent_x = np.maximum(x, 1e-6 * float(np.max(x)))  # refine: tangents at this solution's speeds
    return best[0], best[1], info


def _gridpoint_states(tp: TimedPath, grid, x, tc, geometry=None):
    """Both one-sided states at every gridpoint and their torques from toppra's own coefficients (geometry: the curved
    path p(s) of via-points, else the straight segment)."""
    a_c, b_c, c_c = tc.coefficients
    dq = tp.q_end - tp.q_start
    u = (x[1:] - x[:-1]) / (2.0 * np.diff(grid))
    ts = np.concatenate([[0.0], tp.breaks, [tp.duration]])
    n_int = len(u)
    # piece i covers gridpoints i (start) and i + 1 (end)
    gi = np.concatenate([np.arange(n_int), np.arange(1, n_int + 1)])
    piece = np.concatenate([np.arange(n_int), np.arange(n_int)])
    ui = u[piece]
    if geometry is None:
        q = tp.q_start + np.outer(grid[gi], dq)
        v = np.outer(np.sqrt(x[gi]), dq)
        a = np.outer(ui, dq)
    else:
        p1 = geometry(grid[gi], 1)
        q, v = geometry(grid[gi]), p1 * np.sqrt(x[gi])[:, None]
        a = p1 * ui[:, None] + geometry(grid[gi], 2) * x[gi][:, None]
    tau = a_c[gi] * ui[:, None] + b_c[gi] * x[gi][:, None] + c_c[gi]
    return ts[gi], piece, q, v, a, tau


def _toppra_failure(code, K, grid, tc, limits: Limits) -> str:
    """toppra's return code in words, with where the controllable set became empty and the tightest joint there."""
    text = TOPPRA_MESSAGES.get(code.name, str(code))
    msg = f"toppra found no timing: {text} (toppra code {code.name})"
    if K is not None and np.any(np.isnan(K)):
        i = int(np.max(np.flatnonzero(np.any(np.isnan(K), axis=1))))
        msg += f"; the controllable set is empty at s = {grid[i]:.3f} (no state there can reach the end at rest)"
        if tc is not None and tc.coefficients is not None:
            c = tc.coefficients[2][i]
            lim = np.minimum(limits.torque, np.inf if limits.envelope is None else limits.envelope.peak_torque)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(np.isfinite(lim), np.abs(c) / lim, 0.0)
            j = int(np.argmax(ratio))
            if ratio[j] > 0:
                msg += (f"; there {limits.names[j]} needs {abs(c[j]):.4g} N·m at rest against a limit of {lim[j]:.4g} "
                        "N·m")
    return msg + "; raise the torque limits, choose stronger drives, or lower the load"


# ---------------------------------------------------------------- ruckig


def ruckig_path(q0, q1, limits: Limits) -> tuple[TimedPath, dict]:
    """Time-optimal jerk-limited rest-to-rest motion (ruckig), all joints finishing together."""
    path, info, _ = _ruckig_path(q0, q1, limits)
    return path, info


def _ruckig_path(q0, q1, limits: Limits) -> tuple[TimedPath, dict, tuple | None]:
    """ruckig_path, plus the states where every kinematic quantity takes its extrema (see
    `_ruckig_extrema`; None where ruckig's profiles are not the plain 7-phase form)."""
    from ruckig import InputParameter, Result, Ruckig
    from ruckig import Trajectory as RuckigTrajectory

    n = q0.size
    inp = InputParameter(n)
    inp.current_position, inp.target_position = q0.tolist(), q1.tolist()
    inp.current_velocity = inp.current_acceleration = [0.0] * n
    inp.target_velocity = inp.target_acceleration = [0.0] * n
    inp.max_velocity = np.minimum(_limits(limits.speed_limit(), n, "max velocity (rad/s)", allow_inf=True), 1e6).tolist()
    inp.max_acceleration = _limits(limits.acceleration, n, "max acceleration (rad/s^2)").tolist()
    inp.max_jerk = _limits(limits.jerk, n, "max jerk (rad/s^3)").tolist()
    traj = RuckigTrajectory(n)
    try:
        result = Ruckig(n).calculate(inp, traj)
        code = int(result.value)
    except ValueError as exc:  # a C++ code the Python enum lacks (-101, -104): "-101 is not a valid Result"
        import re

        found = re.match(r"\s*(-?\d+)", str(exc))
        if found is None:
            raise
        code = int(found.group(1))
    if code not in (int(Result.Working.value), int(Result.Finished.value)):
        raise ExoOptError(ruckig_failure(code, q0, q1, limits))
    duration = float(traj.duration)
    every = traj.profiles  # one pybind copy of all sections' profiles
    profiles = every[0]
    # every joint's profile: 7 phases of constant jerk, phase start times cum (n, 8), jerks J (n, 8) (the 8th
    # phase: at rest from the 7th's end on, jerk 0), phase-start p, v, a (n, 8): one conversion of ruckig's lists
    rows = np.array([p.t + p.j + p.p + p.v + p.a for p in profiles], dtype=float)  # (n, 7 + 7 + 3 * 8)
    cum = np.zeros((n, 8))
    np.cumsum(rows[:, :7], axis=1, out=cum[:, 1:])
    J = np.zeros((n, 8))
    J[:, :7] = rows[:, 7:14]
    cols = np.arange(n)
    breaks = np.sort(cum[:, 1:-1], axis=None)  # np.unique, written out
    breaks = breaks[np.concatenate([[True], breaks[1:] != breaks[:-1]]) & (breaks > 0) & (breaks < duration)]
    bounds = np.concatenate([[0.0], breaks, [duration]])

    def phase(t):
        """(m, n) index of the phase of every joint at times t (m,): the last that starts at or before t (each
        row of cum is sorted: the count of its entries <= t, minus one; searchsorted(side="right") per row)."""
        return np.count_nonzero(cum[None, :, :] <= np.asarray(t, dtype=float)[:, None, None], axis=2) - 1

    # rest to rest, one section: no brake or pre-acceleration phase (ruckig adds those only for a start state
    # beyond the limits); then the state at any time is ruckig's own integration of its phase-start state
    # (p, v, a, j per phase; Trajectory.at_time), vectorised here
    plain = len(every) == 1 and all(p.brake.duration == 0.0 and p.accel.duration == 0.0 for p in profiles)
    if plain:
        # (5, n, 8): phase start time, p, v, a, j, gathered with one index per evaluation
        table = np.stack([cum, rows[:, 14:22], rows[:, 22:30], rows[:, 30:38], J])
        flat, offset = table.reshape(5, 8 * n), 8 * cols

        kernel = _loaded_kernel("ruckig_states")

        def evaluate(t, piece=None):
            if kernel is not None:  # the same bits as below (tests/test_timing.py)
                t = np.ascontiguousarray(t, dtype=float)
                q, v, a = np.empty((3, len(t), n))
                kernel(cum, table, t, q, v, a)
                return q, v, a
            k = np.maximum(phase(t), 0)
            c0, pp, vv, aa, jj = flat.take(k + offset, axis=1)
            dt = t[:, None] - c0
            q = pp + dt * (vv + dt * (aa / 2 + dt * jj / 6))
            return q, vv + dt * (aa + dt * jj / 2), aa + dt * jj
    else:
        def evaluate(t, piece=None):
            out = np.array([traj.at_time(float(tk)) for tk in t])  # (m, 3, n)
            return out[:, 0, :], out[:, 1, :], out[:, 2, :]

    def jerk(t, piece=None):
        tt = t if piece is None else 0.5 * (bounds[np.asarray(piece)] + bounds[np.asarray(piece) + 1])
        return J[cols, np.minimum(np.maximum(phase(tt), 0), 6)]  # np.clip(phase, 0, 6)

    # ruckig's exact position extrema: the synchronised profiles may overshoot the end poses
    extrema = traj.position_extrema
    ext = np.array([(e.min, e.max, e.t_min, e.t_max) for e in extrema], dtype=float)  # (n, 4)
    if (ext[:, 0] < limits.lower - 1e-9).any() or (ext[:, 1] > limits.upper + 1e-9).any():
        for j in range(n):
            for value, t_at, bound, side in ((ext[j, 0], ext[j, 2], limits.lower[j], "lower"),
                                             (ext[j, 1], ext[j, 3], limits.upper[j], "upper")):
                if (value < bound - 1e-9) if side == "lower" else (value > bound + 1e-9):
                    raise ExoOptError(f"ruckig timing: {limits.names[j]} overshoots to {value:.4g} at t = {t_at:.4g} s, "
                                      f"beyond its {side} joint limit {bound:.4g}; raise --max-acc / --max-jerk or use "
                                      "--timing toppra (straight path)")
    info = {"position_extrema": list(zip(ext[:, 0].tolist(), ext[:, 1].tolist()))}
    path = TimedPath("ruckig", duration, q0, q1, evaluate, jerk, breaks)
    if not plain:
        return path, info, None
    return path, info, _ruckig_extrema(path, cum, table[3], J, ext[:, 2:].ravel(), bounds)


def _loaded_kernel(name: str):
    """exo_opt._rnea_numba's kernel `name` if this process has loaded the compiled kernels already (any torque
    computed loads them), else None: a motion without torques does not pay numba's import (~0.6 s) for it."""
    from .. import rnea

    module = rnea._COMPILED[0] if rnea._COMPILED else None
    if module is None:
        return None
    rnea._announce_compile(name)  # an empty cache: one stderr line before numba compiles it (once per process)
    return getattr(module, name)


def _ruckig_extrema(path: TimedPath, cum, A, J, t_pos, bounds=None) -> tuple:
    """(t, piece, q, v, a, None): the states at which each joint's q, v, a and jerk take their extrema.

    A ruckig profile is piecewise cubic in time with constant jerk between `path.breaks` (every
    joint's phase switches), so per piece: jerk is constant (any state of the piece shows it), the
    acceleration is linear (extrema at the piece's ends, evaluated from inside), the velocity is
    quadratic (extrema at the ends or where a = 0 inside a phase: dt = -a/j) and the position's
    extrema are ruckig's own (`position_extrema`, t_pos). Checking these states checks every limit
    at every instant (exact up to the polynomial's round-off), no grid needed.
    """
    b = np.concatenate([[0.0], path.breaks, [path.duration]]) if bounds is None else bounds
    # path.piece_bounds (the breaks are sorted, unique and inside): every piece's start and end, in turn
    P = len(b) - 1
    T = cum[:, 1:] - cum[:, :-1]  # (n, 7) phase durations
    Jp = J[:, :7]
    jerking = Jp != 0.0
    dt = np.where(jerking, -A[:, :7] / np.where(jerking, Jp, 1.0), np.nan)  # where a = 0 inside a phase
    inside = np.isfinite(dt) & (dt > 0.0) & (dt < T)
    extra = np.concatenate([(cum[:, :7] + dt)[inside], t_pos[(t_pos > 0.0) & (t_pos < path.duration)]])
    t = np.concatenate([np.repeat(b, 2)[1:-1], extra])
    piece = np.concatenate([np.repeat(np.arange(P), 2),
                            np.minimum(np.maximum(b[:-1].searchsorted(extra, side="right") - 1, 0), P - 1)])  # clip
    q, v, a = path.state(t, piece)
    return t, piece, q, v, a, None


# ruckig's Result codes (ruckig/result.hpp, 0.19): the Python enum lacks some, so they are mapped here by number
RUCKIG_RESULTS = {
    -1: ("Error", "an unclassified error"),
    -100: ("ErrorInvalidInput", "the input is invalid (a limit or pose ruckig cannot use)"),
    -101: ("ErrorTrajectoryDuration", "the motion would last longer than ruckig's numerical limit"),
    -102: ("ErrorPositionalLimits", "the motion would leave the position limits"),
    -104: ("ErrorZeroLimits", "a limit is zero"),
    -110: ("ErrorExecutionTimeCalculation", "no duration found for a joint (limits far apart in scale)"),
    -111: ("ErrorSynchronizationCalculation", "the joints could not be synchronised (limits far apart in scale)"),
}


def ruckig_failure(code: int, q0, q1, limits: Limits) -> str:
    """One line for a ruckig result code: what it means and the limit that binds most (the longest duration floor)."""
    name, text = RUCKIG_RESULTS.get(int(code), (f"code {int(code)}", "an error this version does not document"))
    d = np.abs(np.asarray(q1, float) - np.asarray(q0, float))
    worst = None
    for kind in ("velocity", "acceleration", "jerk"):
        lim = limits.speed_limit() if kind == "velocity" else getattr(limits, kind)
        for j in np.flatnonzero((d > 0) & np.isfinite(lim)):
            with np.errstate(divide="ignore", over="ignore"):
                T = float(DURATION_FLOORS[kind][0](d[j], lim[j]))
            if worst is None or T > worst[0]:
                worst = (T, kind, int(j), float(lim[j]))
    msg = f"ruckig could not time the motion: {text} (ruckig {name})"
    if worst is not None:
        T, kind, j, lim = worst
        msg += f"; the binding limit is {limits.limit_text(kind, j, lim)} (alone it needs at least {T:.4g} s)"
    return msg + "; change that limit or use --timing toppra"


# ---------------------------------------------------------------- sampled forms (kept for callers and tests)


def toppra_profile(q_start, q_end, max_velocity, max_acceleration, samples: int = 201, torque_limits=None,
                   inverse_dynamics: Callable | None = None, gridpoints: int = GRIDPOINTS) -> Trajectory:
    """Sampled, verified toppra motion under plain limits (timed_motion); inverse_dynamics batched."""
    timing = Timing("toppra", None, float(max_acceleration), None,
                    None if torque_limits is None else tuple(np.broadcast_to(np.asarray(torque_limits, float),
                                                                              np.shape(np.atleast_1d(q_start)))))
    return timed_motion(q_start, q_end, timing, None, samples, inverse_dynamics, velocity_cap=max_velocity,
                        gridpoints=gridpoints).trajectory


def ruckig_profile(q_start, q_end, max_velocity, max_acceleration, max_jerk, samples: int = 201) -> Trajectory:
    """Sampled, verified ruckig motion under plain limits (timed_motion)."""
    timing = Timing("ruckig", None, float(max_acceleration), float(max_jerk))
    return timed_motion(q_start, q_end, timing, None, samples, velocity_cap=max_velocity).trajectory
