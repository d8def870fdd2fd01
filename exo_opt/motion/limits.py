"""Verification of a timed motion against every limit it was given, at every instant that matters.

A timing law's output is accepted only if, per joint,
- positions stay within [lower, upper],
- |v| <= velocity limit, |a| <= acceleration limit, |jerk| <= jerk limit,
- |τ| <= torque limit and |τ| <= the drive envelope E(|v|) (exo_opt.motion.envelope),
at rest at both end poses (v = a = 0: the static holding torque) and along the motion at
- every output sample,
- a dense internal grid that does not depend on the output sample count: every smooth piece of
  the law (between the times where its acceleration or jerk jumps, e.g. toppra's gridpoints) is
  evaluated from inside at both of its ends and at `points_per_piece` - 2 interior points
  (default: DENSE_POINTS spread over the motion, at least 3 per piece), and
- for every quantity within REFINE_WITHIN of its limit there, the interior maxima between those
  states: the vertex of the parabola through three consecutive checked states of one piece
  (exact to O(h⁴); evaluated in one batched call).
Reported peaks of quantities far from their limits are the largest checked value (the grid misses a
smooth maximum by O(h²), ~1e-5 relative at DENSE_POINTS).
A value counts as within its limit when value <= limit·(1 + REL_TOL) + ABS_TOL (solver round-off).
A violation raises ExoOptError naming the joint, the limit, the value needed and where (start /
end pose, or s = progress along the straight joint path and t).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from ..errors import ExoOptError
from ..numerics import ceil_text, distinct_digits, distinct_text
from .profiles import SHAPE_PEAKS, TimedPath

REL_TOL = 1e-6
ABS_TOL = 1e-9
DENSE_POINTS = 401  # internal grid points over the motion, independent of the output samples
REFINE_WITHIN = 0.02  # look between the checked states of quantities above (1 - this) of their limit

KINDS = ("position", "velocity", "acceleration", "jerk", "torque", "envelope")
UNITS = {"velocity": "rad/s", "acceleration": "rad/s²", "jerk": "rad/s³", "torque": "N·m", "envelope": "N·m"}
LINEAR_UNITS = {"velocity": "m/s", "acceleration": "m/s²", "jerk": "m/s³", "torque": "N", "envelope": "N"}  # prismatic
LABELS = {"velocity": "velocity limit", "acceleration": "acceleration limit", "jerk": "jerk limit",
          "torque": "torque limit", "position": "joint range", "envelope": "drive"}


@dataclass(frozen=True)
class Limits:
    """Per-joint limits a timed motion must keep (SI; inf = no limit).

    `labels` name where each kind of limit came from, for messages (e.g. {"torque": "--max-tau"}).
    `envelope` is an exo_opt.motion.envelope.DriveEnvelope (or None).
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    torque: np.ndarray
    envelope: object | None = None
    labels: Mapping[str, str] = field(default_factory=dict)
    linear: tuple[bool, ...] = ()  # per joint: prismatic (m, m/s, N) rather than revolute (rad, rad/s, N·m)

    def unit(self, kind: str, j: int) -> str:
        """The unit of limit `kind` for joint j in messages (by the joint's type)."""
        linear = j < len(self.linear) and self.linear[j]
        return (LINEAR_UNITS if linear else UNITS).get(kind, "")

    @staticmethod
    def make(n: int, names=None, lower=None, upper=None, velocity=None, acceleration=None, jerk=None, torque=None,
             envelope=None, labels=None, linear=None) -> "Limits":
        """Limits with every missing entry unlimited; numbers broadcast to all n joints; checked."""
        def arr(x, what, lo_ok=False, default=np.inf):
            if x is None:
                return np.full(n, default)
            if type(x) is float:  # one number for every joint (the common case): np.full is the broadcast copy
                a = np.full(n, x)
            else:
                a = np.asarray(x, dtype=float)
                a = a.copy() if a.shape == (n,) else np.broadcast_to(a, (n,)).copy()
            # (a > 0).all() is False for NaN too: one pass where a limit must be positive
            if not ((a > 0).all() if not lo_ok else not np.isnan(a).any()):
                raise ExoOptError(f"{what} limits must be positive numbers (inf: none), got {a.tolist()}")
            return a

        names = tuple(names) if names is not None else tuple(f"joint {j}" for j in range(n))
        lo = arr(lower, "lower position", True, -np.inf)
        hi = arr(upper, "upper position", True, np.inf)
        if (lo > hi).any():
            raise ExoOptError(f"lower position limits {lo.tolist()} exceed the upper ones {hi.tolist()}")
        return Limits(names, lo, hi, arr(velocity, "velocity"), arr(acceleration, "acceleration"), arr(jerk, "jerk"),
                      arr(torque, "torque"), envelope, dict(labels or {}), tuple(bool(x) for x in (linear or ())))

    @property
    def needs_dynamics(self) -> bool:
        return bool(np.isfinite(self.torque).any()) or self.envelope is not None

    def speed_limit(self) -> np.ndarray:
        """min(velocity limit, drive speed limit) per joint."""
        return self.velocity if self.envelope is None else np.minimum(self.velocity, self.envelope.speed_limit)

    def limit_text(self, kind: str, j: int, value: float, digits: int = 4) -> str:
        label = self.labels.get(kind, LABELS[kind])
        return f"{label} {self.names[j]}={value:.{digits}g} {self.unit(kind, j)}".rstrip()


@dataclass(frozen=True)
class Violation:
    """One broken limit: kind, joint index, value / limit, and the message that names it all."""

    kind: str
    joint: int
    ratio: float
    message: str


@dataclass(frozen=True)
class Peaks:
    """Largest |value| per joint over everything checked (rest ends, output samples, dense grid, refined)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray | None
    torque: np.ndarray | None  # None when no dynamics were evaluated
    torque_margin: np.ndarray | None  # min over the motion of (limit - |τ|) / limit, drive envelope included
    points: int  # states evaluated
    violations: tuple[Violation, ...] = ()

    def merge(self, other: "Peaks") -> "Peaks":
        """Peaks over both sets of checked states."""
        def mx(a, b):
            return a if b is None else b if a is None else np.maximum(a, b)

        def mn(a, b):
            return a if b is None else b if a is None else np.minimum(a, b)

        return Peaks(np.maximum(self.velocity, other.velocity), np.maximum(self.acceleration, other.acceleration),
                     mx(self.jerk, other.jerk), mx(self.torque, other.torque),
                     mn(self.torque_margin, other.torque_margin), self.points + other.points,
                     self.violations + other.violations)

    def raise_first(self) -> None:
        """Raise the static-pose violation if any, else the largest relative one."""
        if not self.violations:
            return
        static = [v for v in self.violations if v.kind == "static"]
        worst = static[0] if static else max(self.violations, key=lambda v: v.ratio)
        raise ExoOptError(worst.message)


def progress(path: TimedPath, q: np.ndarray) -> np.ndarray:
    """s in [0, 1]: projection of q onto the straight joint path q_start -> q_end."""
    dq = path.q_end - path.q_start
    return (np.atleast_2d(q) - path.q_start) @ dq / float(dq @ dq)


def internal_times(path: TimedPath, points: int = DENSE_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """(t, piece) of the internal grid: every piece from inside at both ends and inside (module docstring)."""
    bounds = path.piece_bounds
    per = max(3, int(np.ceil(points / len(bounds))) + 1)
    frac = np.linspace(0.0, 1.0, per)
    t = (bounds[:, :1] + (bounds[:, 1:] - bounds[:, :1]) * frac).ravel()
    piece = np.repeat(np.arange(len(bounds)), per)
    return t, piece


def column_max(x: np.ndarray) -> np.ndarray:
    """x.max(axis=0) of an (m, n) array, taken along the contiguous rows of its transpose: numpy's axis-0 reduction
    of a tall, narrow array (201 × 7) costs several times the copy plus row reductions. A maximum is exact and NaN
    propagates either way, so the values are the same; for arrays of |values| (no -0.0) the bits too."""
    return np.ascontiguousarray(x.T).max(axis=1)


class _Checker:
    """Evaluate the margins of every limit at given states; remember the worst per (kind, joint)."""

    def __init__(self, path: TimedPath, limits: Limits, inverse_dynamics: Callable | None, law: str, hint: str):
        self.path, self.limits, self.inverse_dynamics, self.law, self.hint = path, limits, inverse_dynamics, law, hint
        n = len(limits.names)
        self.n = n
        self.peak = {k: np.zeros(n) for k in ("velocity", "acceleration", "jerk", "torque")}
        self.margin = np.full(n, np.inf)
        self.points = 0
        self.violations: list[Violation] = []
        self.has_jerk = path.jerk_of is not None
        self.dyn = inverse_dynamics is not None

    def quantities(self, t, q, v, a, jerk, tau):
        """kind -> (value (m, n), limit (n,) per joint or (m, n) per state) for the given states; value <= limit
        must hold (a per-joint limit applies to every state: numpy broadcasts it)."""
        L = self.limits
        out = {"velocity": (np.abs(v), L.velocity),
               "acceleration": (np.abs(a), L.acceleration),
               "position_hi": (q, L.upper),
               "position_lo": (-q, -L.lower)}
        if jerk is not None:
            out["jerk"] = (np.abs(jerk), L.jerk)
        if tau is not None:
            abs_tau = np.abs(tau)
            out["torque"] = (abs_tau, L.torque)
            if L.envelope is not None:
                out["envelope"] = (abs_tau, L.envelope.torque_limit(v))
                out["drive_speed"] = (np.abs(v), L.envelope.speed_limit)
        return out

    def evaluate(self, t, piece=None, tau=None, states=None):
        q, v, a = self.path.state(t, piece) if states is None else states
        jerk = self.path.jerk(t, piece) if self.has_jerk and states is None else None
        if tau is None and self.dyn:
            tau = np.asarray(self.inverse_dynamics(q, v, a), dtype=float)
        return q, v, a, jerk, tau

    def record(self, t, q, v, a, jerk, tau, where=None, ratios: bool = True):
        """Check the states, update the peaks; returns {kind: value / limit (m, n)} (ratios=False: {}, for states
        whose ratios nobody refines)."""
        self.points += len(t)
        quantities = self.quantities(t, q, v, a, jerk, tau)  # |v|, |a|, |jerk|, |τ| once, for peaks and checks
        for kind in ("velocity", "acceleration", "jerk", "torque"):  # |values|: column_max gives np.max's bits
            if kind in quantities:
                self.peak[kind] = np.maximum(self.peak[kind], column_max(quantities[kind][0]))
        worst = {}
        # (a tiny limit: ratio inf; inf - inf: NaN, never "bad")
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for kind, (value, limit) in quantities.items():
                abs_limit = np.abs(limit)
                excess = value - limit - REL_TOL * abs_limit - ABS_TOL
                bad = excess > 0
                if bad.any():
                    limit = np.broadcast_to(limit, value.shape)
                    rel = np.where(bad, excess / np.maximum(np.abs(limit), 1e-12), -np.inf)
                    for j in np.flatnonzero(np.any(bad, axis=0)):  # the worst sample of every joint
                        k = int(np.argmax(rel[:, j]))
                        self.fail(kind, int(j), float(value[k, j]), float(limit[k, j]), t[k], q[k], v[k], where)
                finite = np.isfinite(limit)
                if kind in ("torque", "envelope"):
                    rel = np.where(finite, (limit - value) / abs_limit, np.inf)
                    # (limit - |τ|) / limit is never -0.0 (limits are positive): the transposed rows give min's bits
                    self.margin = np.minimum(self.margin, rel.min(axis=0) if rel.ndim < 2
                                             else np.ascontiguousarray(rel.T).min(axis=1))
                if ratios and not kind.startswith("position"):  # the straight laws stay between their (checked) ends
                    worst[kind] = np.where(finite & (abs_limit > 0), value / abs_limit, -np.inf)
        return worst

    def fail(self, kind, j, value, limit, t, q, v, where=None):
        L, name = self.limits, self.limits.names[j]
        if where is None and not np.any(self.path.q_end != self.path.q_start):  # a closed path (a recording)
            where = f"at t = {t:.4g} s"
        elif where is None:
            s = float(progress(self.path, q)[0])
            where = f"at s = {s:.3f} of the path (t = {t:.4g} s)"
        hint = f"; {self.hint}" if self.hint else ""
        if kind in ("position_hi", "position_lo"):
            side, bound = ("upper", L.upper[j]) if kind == "position_hi" else ("lower", L.lower[j])
            msg = (f"{self.law} timing: {name} reaches {q[j]:.4g} {where}, beyond its {side} joint limit "
                   f"{bound:.4g}{hint}")
            ratio = 1.0 + abs(q[j] - bound)
        need = distinct_text(value, limit)  # a need just above the limit must not print as the limit
        digits = distinct_digits(value, limit)  # ... and the limit beside it to as many digits
        if kind == "envelope":
            msg = (f"{self.law} timing: {name} needs {need} N·m {where}; "
                   f"{L.envelope.describe(j, abs(v[j]))} is below it{hint}")
        elif kind == "drive_speed":
            msg = (f"{self.law} timing: {name} needs {need} rad/s {where}; "
                   f"{L.envelope.describe_speed(j)} is below it{hint}")
        else:
            msg = (f"{self.law} timing: {name} needs {need} {L.unit(kind, j)} {where}; "
                   f"{L.limit_text(kind, j, limit, digits)} is below it{self.scale_hint(kind) or hint}")
        if not kind.startswith("position"):
            ratio = value / limit if limit > 0 else np.inf
        self.violations.append(Violation(kind, j, float(ratio), msg))

    def scale_hint(self, kind) -> str:
        """For fixed-shape laws (cosine, minjerk) the shortest duration that meets every kinematic limit, rounded up."""
        if kind not in ("velocity", "acceleration", "jerk") or self.law not in SHAPE_PEAKS:
            return ""
        from .timing import MAX_DURATION_S  # advice beyond the laws' longest duration cannot be followed

        need = shape_min_duration(self.path, self.limits, self.law)
        if not (np.isfinite(need) and need <= MAX_DURATION_S):
            return "; no duration of this law meets it (the limit is too small for the motion): raise the limit"
        return f"; lengthen the duration to at least {ceil_text(need)} s"


def shape_min_duration(path: TimedPath, limits: Limits, law: str) -> float:
    """Shortest T (s) of a fixed-shape law (SHAPE_PEAKS) that keeps every joint's velocity, acceleration and jerk limit.

    A shape's k-th derivative peaks at SHAPE_PEAKS[law][k-1]·|dq| / T^k (exact), so T >= (peak·|dq| / limit)^(1/k)
    over every joint and k; the largest of them is the answer (the torque limits do not scale so simply).
    """
    dq = np.abs(np.asarray(path.q_end, float) - np.asarray(path.q_start, float))
    need = 0.0
    for k, lim in enumerate((limits.velocity, limits.acceleration, limits.jerk), start=1):
        lim = np.broadcast_to(np.asarray(lim, float), dq.shape)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # a tiny limit: inf, said as such
            t = np.where(np.isfinite(lim) & (dq > 0), (SHAPE_PEAKS[law][k - 1] * dq / lim) ** (1.0 / k), 0.0)
        need = max(need, float(np.max(t, initial=0.0)))
    return need


def static_violations(limits: Limits, tau: np.ndarray, hint: str = "") -> list[Violation]:
    """Joints that cannot hold the start or end pose at rest, given the two static torques (2, n)."""
    out = []
    for k, pose in enumerate(("start", "end")):
        for j in range(len(limits.names)):
            need = abs(tau[k, j])
            for kind, lim in (("torque", limits.torque[j]),
                              ("envelope", None if limits.envelope is None else limits.envelope.peak_torque[j])):
                if lim is not None and need > lim * (1 + REL_TOL) + ABS_TOL:
                    digits = distinct_digits(need, lim)  # "needs 21.92 ... z4=21.92 is below it" said nothing
                    text = (limits.envelope.describe(j, 0.0) if kind == "envelope"
                            else limits.limit_text("torque", j, lim, digits))
                    out.append(Violation("static", j, need / lim, f"{limits.names[j]} needs {need:.{digits}g} {limits.unit('torque', j)} to hold the "
                                         f"{pose} pose; {text} is below it{'; ' + hint if hint else ''}"))
    return out


def check_static(q_start, q_end, limits: Limits, inverse_dynamics: Callable, hint: str = "") -> np.ndarray:
    """Refuse when a joint cannot hold the start or end pose at rest; returns the static torques (2, n)."""
    z = np.zeros((2, len(limits.names)))
    tau = np.asarray(inverse_dynamics(np.vstack([q_start, q_end]), z, z), dtype=float)
    bad = static_violations(limits, tau, hint)
    if bad:
        raise ExoOptError(bad[0].message)
    return tau


def check_motion(path: TimedPath, limits: Limits, inverse_dynamics: Callable | None = None, law: str | None = None,
                 samples=None, hint: str = "", points: int = DENSE_POINTS, grid: str = "dense", extra=(),
                 ends: bool = True, strict: bool = True, refine: bool = True, rest_tau=None) -> Peaks:
    """Check `path` against `limits` where the module docstring says; raise the first violation (strict).

    inverse_dynamics(q, v, a) -> τ, rows are states (required when limits.needs_dynamics; optional
    otherwise, then the peaks include torques). samples: an output Trajectory, or (Trajectory, τ)
    to reuse torques the caller computed. grid: "dense" (DENSE_POINTS over the motion, both ends of
    every piece from inside), "midpoints" (one interior point per piece: for laws that pass their
    piece ends as `extra`), or "none". extra: precomputed evaluations (t, piece, q, v, a, τ).
    ends: check both end poses at rest (static holding torques first); rest_tau: their torques (2, n)
    if the caller computed them. strict=False returns the violations in Peaks instead of raising.
    refine=False: no search between checked states (for laws whose `extra` states hold every extremum).
    """
    law = law or path.law
    if limits.needs_dynamics and inverse_dynamics is None:
        raise ExoOptError(f"{law} timing: torque or drive limits need the plant's inverse dynamics")
    chk = _Checker(path, limits, inverse_dynamics, law, hint)
    if ends:
        rest_q = np.vstack([path.q_start, path.q_end])
        zero = np.zeros_like(rest_q)
        if rest_tau is None and inverse_dynamics is not None:
            rest_tau = np.asarray(inverse_dynamics(rest_q, zero, zero), float)
        if rest_tau is not None and limits.needs_dynamics:
            chk.violations += static_violations(limits, rest_tau, hint)
        chk.record(np.array([0.0, path.duration]), rest_q, zero, zero, None, rest_tau, where="at rest", ratios=False)
    if samples is not None:
        traj, tau = samples if isinstance(samples, tuple) else (samples, None)
        if tau is None and inverse_dynamics is not None:
            tau = np.asarray(inverse_dynamics(traj.q, traj.v, traj.a), float)
        jerk = path.jerk(traj.t) if chk.has_jerk else None
        chk.record(traj.t, traj.q, traj.v, traj.a, jerk, tau, ratios=False)
    ts, pieces, ratios = [], [], []
    for t, piece, q, v, a, tau in extra:
        ratios.append(chk.record(t, q, v, a, path.jerk(t, piece) if chk.has_jerk else None, tau))
        ts.append(t), pieces.append(piece)
    if grid != "none":
        t, piece = internal_times(path, points) if grid == "dense" else midpoint_times(path)
        q, v, a, jerk, tau = chk.evaluate(t, piece)
        ratios.append(chk.record(t, q, v, a, jerk, tau))
        ts.append(t), pieces.append(piece)
    if ts and refine:
        t, piece = np.concatenate(ts), np.concatenate(pieces)
        order = np.lexsort((t, piece))
        # only the near-binding quantities are refined (_refine): the others are not merged
        near = [k for k in ratios[0] if any((r[k] >= 1 - REFINE_WITHIN).any() for r in ratios)]
        merged = {k: np.vstack([r[k] for r in ratios])[order] for k in near}
        if merged:
            _refine(chk, t[order], piece[order], merged)
    peaks = Peaks(chk.peak["velocity"], chk.peak["acceleration"], chk.peak["jerk"] if chk.has_jerk else None,
                  chk.peak["torque"] if inverse_dynamics is not None else None,
                  chk.margin if limits.needs_dynamics else None, chk.points, tuple(chk.violations))
    if strict:
        peaks.raise_first()
    return peaks


def accept_states(limits: Limits, q, v, a, jerk=None, tau=None, points: int | None = None) -> Peaks | None:
    """Peaks of the given states if every one keeps every limit, else None (check_motion then names the
    broken limit). The same test as check_motion's (value <= limit·(1 + REL_TOL) + ABS_TOL, positions
    within the joint range), in a few array operations and without messages: for laws whose states to
    check are all known up front (ruckig's kinematic extrema, exo_opt.motion.timing._ruckig_extrema).

    q (m, n); v, a (k, n) (states at rest may be left out of v and a: they add zeros); jerk (j, n) or
    None; tau (l, n) or None. q, v and a may each be a tuple of such blocks (the rows of all of them: no stacked
    copy; a maximum over blocks is the maximum over their rows, exactly). Drive envelopes are not handled here
    (None: use check_motion). points: the count of states checked, for Peaks.points (default len(q)).
    """
    dynamics = limits.needs_dynamics
    if limits.envelope is not None or (tau is None and dynamics):
        return None

    def over(blocks, f):  # f's per-joint maximum over every row of the blocks
        if not isinstance(blocks, tuple):
            return f(blocks)
        out = f(blocks[0])
        for b in blocks[1:]:
            out = np.maximum(out, f(b))
        return out

    def abs_max(x):
        return column_max(np.abs(x))

    def q_range(x):  # (max q, -min q) per joint, from one transposed copy
        xt = np.ascontiguousarray(x.T)
        return np.concatenate([xt.max(axis=1), -xt.min(axis=1)])

    n = len(limits.names)
    hi_lo = over(q, q_range)
    peak = [over(v, abs_max), over(a, abs_max), hi_lo[:n], hi_lo[n:]]
    bound = [limits.velocity, limits.acceleration, limits.upper, -limits.lower]
    jk = tq = None
    if jerk is not None:
        jk = abs_max(jerk)
        peak.append(jk), bound.append(limits.jerk)
    if tau is not None:
        tq = abs_max(tau)
        peak.append(tq), bound.append(limits.torque)
    peak, bound = np.concatenate(peak), np.concatenate(bound)
    if not (peak <= bound + REL_TOL * np.abs(bound) + ABS_TOL).all():
        return None
    margin = None
    if dynamics:
        with np.errstate(invalid="ignore", divide="ignore"):
            margin = np.where(np.isfinite(limits.torque), (limits.torque - tq) / limits.torque, np.inf)
    return Peaks(peak[:len(limits.names)], peak[len(limits.names):2 * len(limits.names)], jk, tq, margin,
                 (sum(map(len, q)) if isinstance(q, tuple) else len(q)) if points is None else points)


def midpoint_times(path: TimedPath) -> tuple[np.ndarray, np.ndarray]:
    """(t, piece) of the midpoint of every piece."""
    b = path.piece_bounds
    return b.mean(axis=1), np.arange(len(b))


def _refine(chk: _Checker, t, piece, ratios) -> None:
    """Evaluate the interior maxima between checked states of every near-binding quantity.

    For each three consecutive checked states inside one piece whose ratio value/limit is above
    1 - REFINE_WITHIN, the parabola through them, if concave, has its vertex inside: the states at
    all such vertices are evaluated exactly (one batched call) and checked. The parabola locates a
    smooth interior maximum to O(h³), so the value found there is the maximum up to O(h⁴).
    """
    keys = [k for k in ratios if (ratios[k] >= 1 - REFINE_WITHIN).any()]
    if not keys or len(t) < 3:
        return
    t0, t1, t2 = t[:-2], t[1:-1], t[2:]
    same = (piece[:-2] == piece[1:-1]) & (piece[1:-1] == piece[2:]) & (t0 < t1) & (t1 < t2)
    # every key's ratios side by side (m, K n): the same elementwise arithmetic once for all of them
    n = ratios[keys[0]].shape[1]
    r = ratios[keys[0]] if len(keys) == 1 else np.hstack([ratios[k] for k in keys])
    r0, r1, r2 = r[:-2], r[1:-1], r[2:]
    c0, c1 = t0[:, None], t1[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        # Newton form of the parabola through (t0, r0), (t1, r1), (t2, r2)
        d1 = (r1 - r0) / (t1 - t0)[:, None]
        d2 = (r2 - r1) / (t2 - t1)[:, None]
        curv = (d2 - d1) / (t2 - t0)[:, None]
        vertex = 0.5 * (t0 + t1)[:, None] - d1 / (2.0 * curv)
        peak = r0 + d1 * (vertex - c0) + curv * (vertex - c0) * (vertex - c1)
    ok = (same[:, None] & np.isfinite(vertex) & (curv < 0) & (vertex > c0) & (vertex < t2[:, None])
          & (np.maximum(np.maximum(r0, r1), np.maximum(r2, peak)) >= 1 - REFINE_WITHIN))
    found_t, found_p = [], []
    for b in range(len(keys)):  # key by key, in the keys' order
        cols = slice(b * n, (b + 1) * n)
        ok_b = ok[:, cols]
        rows, _ = np.nonzero(ok_b)
        found_t.append(vertex[:, cols][ok_b])
        found_p.append(piece[1:-1][rows])
    x = np.concatenate(found_t)
    if x.size == 0:
        return
    pcs = np.concatenate(found_p)
    chk.record(x, *chk.evaluate(x, pcs), ratios=False)
