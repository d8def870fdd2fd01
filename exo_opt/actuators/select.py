"""Feasibility and selection of a drive for ONE joint, vectorised over all candidate drives.

Requirement (issue 3; seed 001_ab6dbec3f0a6a0d3.txt, Sect. 2.7 sizes by peak torque): for every
motion given (each with its own time vector) the joint torque τ(t), speed q̇(t) and acceleration
q̈(t); the drive's own reflected inertia adds a = J·N² to the load, τ_req = τ + a·q̈.
A candidate is feasible when, over every motion,

- peak_torque:       max|τ_req|                 ≤ peak output torque (drive.py)
- rms_torque:        RMS τ_req (worst motion)   ≤ continuous output torque
- speed_torque_line: every (|q̇|, |τ_req|) under the line at the supply voltage, i.e.
                     |q̇|/(ω0/N) + |τ_req|/(τ_L·N·η) ≤ 1
- peak_speed:        max|q̇|                    ≤ output speed limit (ω0, motor max intermittent speed,
                     gearhead max intermittent input speed; drive.py)
- continuous_speed:  RMS |q̇| (worst motion)     ≤ continuous output speed limit (motor max continuous
                     speed, gearhead max continuous input speed, /N). MGDB's max_cont_speed is
                     given for Faulhaber motors only (the datasheets' speed rating for continuous
                     operation); no datasheet says how a varying speed is to be compared with it.
                     Chosen: the RMS, which weighs the losses that grow with speed (friction ∝ ω,
                     iron and windage up to ∝ ω²) like a constant speed would, and is ≥ mean|q̇|,
                     so a drive accepted on the RMS is accepted on the mean too (conservative)
- thermal:           steady winding temperature from the RMS current
                     I = τ_rms/(k_t·N·η) + I_0, P = I²·R(T), R(T) = R25·(1 + α(T − 25 °C)),
                     T_w = T_a + P·(R_th1 + R_th2), α = 0.0039 /K (copper), solved in closed form
                     ΔT = P0(1 + α(T_a − 25))/(1 − α·P0), P0 = I²R25(R_th1 + R_th2)
                     (α·P0 ≥ 1: thermal runaway, infeasible)   ≤ T_max at ambient T_a (default 25 °C)

Capability requirements (exo_opt.actuators.requirements, when the JointRequirement carries them):
- min_speed:         ω_min/ω0_out + τ_hold/τ_L_out ≤ 1, ω_min ≤ output speed limit, τ_hold ≤ peak output
- hold:              τ_hold ≤ continuous output torque and ≤ the thermal torque limit at the ambient
- min_peak_torque:   τ_min_peak ≤ peak output torque
(margin 1 where not required).

Each margin is 1 − required/available (≥ 0 feasible; thermal: 1 − τ_rms/τ_thermal with τ_thermal
the RMS torque that heats the winding exactly to T_max); a candidate's margin is its smallest
one, its binding check the one that attains it. Selection: lightest feasible drive; equal
masses -> highest margin. Designer constraints (drive.DriveConstraints, globally or per joint)
remove drives before ranking; `Evaluation.allowed` marks the drives they keep.

Why it is fast at catalog scale (85,000 drives; benchmarks/bench_select_scale.py), all exact:
- RMS: the exact quadratic mean(τ²) + 2a·mean(τq̈) + a²·mean(q̈²) (trapezoidal weights), per joint.
- Peak: max_t |τ_t + a·q̈_t| is the upper envelope of the 2S lines ±(τ_t + a·q̈_t) in a, computed
  once per joint (convex-hull trick, O(S log S)); each drive is one binary search.
- Speed–torque line: u·|q̇| + v·|τ + a q̈| is linear in (u, v, v·a), so its maximum over samples is
  attained at a vertex of the convex hull of the points (|q̇|, ±τ, ±q̈) (scipy's Qhull, once per
  joint). It lies between the free bounds max(v·peak, u·max|q̇|) and u·max|q̇| + v·peak; only
  drives for which these bounds leave feasibility or the binding margin open (a minority) get the
  exact pass over the hull's vertices, in float64 chunks that bound the memory.
`Evaluation.exact` marks rows whose line usage is exact; elsewhere it is a lower bound, which
cannot change feasibility or the margin of a feasible drive (see `evaluate`).

Assumptions and deviations
- The seed (Sect. 2.7) reports only each kit's mass, maximum torque and (once) efficiency; it
  is silent on RMS, speed, speed–torque and thermal checks. Those follow issue 3.
- RMS is the time-weighted (trapezoidal) RMS over each motion's duration; the worst motion
  counts (each motion is a task the drive must do repeatedly on its own).
- Torque and speed enter by magnitude: the speed–torque check is the first-quadrant line for
  every sample (conservative in braking), and η divides the torque in both directions (drive.py).
- The thermal current adds the no-load current I_0 to the RMS load current (Minkowski:
  RMS(|τ|/k + I_0) ≤ RMS(τ)/k + I_0, an upper bound); iron losses are neglected; the steady state
  (not the thermal time constants) is used. The maximum winding temperature is the catalog's or
  the stated default per motor type (drive.DriveAssumptions), reported with every selection.
- Missing datasheet fields: checks are evaluated on optimistic bounds (drive.py). With
  strict=True (default) a drive with any unverified check or unknown mass is not selectable;
  with strict=False unverified checks are listed per candidate and unknown masses rank last.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping, Sequence

import numpy as np

from ..errors import ExoOptError
from ..dynamics import trapezoid_weights  # noqa: F401 (re-exported: sizing, sessions, sweeps use it from here)
from .drive import (COPPER_ALPHA, DEFAULT_ASSUMPTIONS, REFERENCE_TEMPERATURE_C, DriveArrays,
                    DriveAssumptions, DriveConstraints, constraint_mask, thermal_current)

__all__ = ["COPPER_ALPHA", "REFERENCE_TEMPERATURE_C", "DEFAULT_AMBIENT_C", "MARGIN_CHECKS", "MARGIN_TOL",
           "JointMotion", "JointRequirement", "joint_requirement", "Evaluation", "evaluate", "feasible",
           "Candidate", "Selection", "candidate", "rank", "shortfall_message", "select_drive", "trapezoid_weights"]

DEFAULT_AMBIENT_C = 25.0
MARGIN_CHECKS = ("peak_torque", "rms_torque", "speed_torque_line", "peak_speed", "continuous_speed", "thermal",
                 "min_speed", "hold", "min_peak_torque")
# a margin this close below 0 is round-off, not a shortfall: the closed forms and the hull are
# float64 (relative error ~1e-15), so 1e-6 is far above it and far below any real shortfall
MARGIN_TOL = 1e-6
MAX_SAMPLES = 200_000  # per joint, all motions together (200 s at 1 kHz): beyond it the requirement is refused
_CHUNK_BYTES = 4 << 20  # memory of one block of the exact line pass
# a zero no-load speed or line intercept (a motor that cannot turn at the supply) gets this finite
# coefficient: every demand then fails, 0·coefficient stays 0 and no product overflows (never NaN)
_HUGE = 1e150


@dataclass(frozen=True)
class JointMotion:
    """One motion of one joint: samples t [s], τ [N·m], q̇ [rad/s], q̈ [rad/s²] (same length)."""

    name: str
    t: np.ndarray
    tau: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass(frozen=True)
class JointRequirement:
    """A joint's requirement reduced to what selection needs (see module docstring)."""

    joint: str
    motions: tuple[str, ...]
    tau: np.ndarray  # (S,) all motions' samples concatenated [N·m]
    qdd: np.ndarray  # (S,) [rad/s²]
    speed: np.ndarray  # (S,) |q̇| [rad/s]
    rms_moments: np.ndarray  # (M, 3) per motion: mean τ², mean τ·q̈, mean q̈² (float64)
    peak_speed: float  # max |q̇| [rad/s]
    peak_torque: float  # max |τ| without the drive's inertia [N·m]
    rms_torque: float  # worst-motion RMS τ without the drive's inertia [N·m]
    peak_acceleration: float  # max |q̈| [rad/s²]
    probe: np.ndarray  # a few sample indices (extremes + a uniform subset) for cheap lower bounds
    envelope: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # (c, m, breaks) of max_t |τ + a q̈|
    line_points: np.ndarray | None = None  # (K, 3) hull vertices of (|q̇|, ±τ, ±q̈); None: computed on first use
    rms_speed: float = 0.0  # worst-motion time-weighted RMS |q̇| [rad/s] (the continuous-speed check)
    hold_torque: float = 0.0  # worst static holding torque over the joint's range [N·m] (requirements.py)
    min_speed: float = 0.0  # ω_min [rad/s] to reach while delivering hold_torque (0: not required)
    hold_continuous: bool = False  # hold_torque must be held continuously
    min_peak_torque: float = 0.0  # [N·m] (0: not required)

    def rms_required(self, a: np.ndarray) -> np.ndarray:
        """Worst-motion RMS of τ + a·q̈ for each reflected inertia a (C,)."""
        a = np.asarray(a, float)
        worst = None
        for m0, m1, m2 in self.rms_moments.tolist():  # a few motions: one pass each over the drives
            x = m0 + a * (2.0 * m1 + a * m2)
            worst = x if worst is None else np.maximum(worst, x)
        return np.sqrt(np.maximum(worst, 0.0))

    def peak_required(self, a: np.ndarray) -> np.ndarray:
        """max_t |τ_t + a·q̈_t| for each a ≥ 0 (C,), exact from the upper envelope of lines."""
        c, m, breaks = self.envelope if self.envelope is not None else _envelope(self.tau, self.qdd)
        a = np.asarray(a, float)
        k = np.searchsorted(breaks, a, side="right")
        best = c[k] + m[k] * a
        for off in (-1, 1):  # neighbours guard a breakpoint hit by round-off
            j = np.clip(k + off, 0, len(c) - 1)
            best = np.maximum(best, c[j] + m[j] * a)
        return best

    @cached_property
    def hull_points(self) -> np.ndarray:
        """(K, 3) the points the line check's maximum is attained at (`line_points`, computed on first use)."""
        return self.line_points if self.line_points is not None else _line_points(self.tau, self.qdd, self.speed)

    def line_usage(self, a: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """max_t (u·|q̇_t| + v·|τ_t + a·q̈_t|) per drive (C,), exact (max over the hull's vertices)."""
        pts = self.hull_points
        a, u, v = (np.asarray(x, float).ravel() for x in (a, u, v))
        d = np.stack([u, v, v * a], axis=1)
        out = np.empty(len(a))
        step = max(1, _CHUNK_BYTES // (8 * max(len(pts), 1)))
        for i in range(0, len(a), step):
            out[i:i + step] = (d[i:i + step] @ pts.T).max(axis=1)
        return out


def _envelope(tau: np.ndarray, qdd: np.ndarray, sort: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper envelope over a ≥ 0 of the lines ±(τ_t + a·q̈_t): (intercepts, slopes, breakpoints).

    Convex-hull trick: lines sorted by slope, a line is dropped when its neighbours meet above it.
    Line k is the maximum on [breaks[k-1], breaks[k]]. Each slope's highest line is found per run of equal slopes
    (`_highest_per_slope`, the slope runs kept per q̈: a joint's motions are the same for every torque sized along
    them), the lines lexsort((c, m)) and dropping all but each run's last give; sort=True: by that lexsort (the
    tests' oracle).
    """
    c = np.concatenate([tau, -tau]).astype(float)
    m = np.concatenate([qdd, -qdd]).astype(float)
    if sort:
        order = np.lexsort((c, m))
        m, c = m[order], c[order]
        last = np.r_[m[1:] != m[:-1], True]  # equal slopes: keep the highest line
        m, c = m[last], c[last]
    else:
        m, c = _highest_per_slope(c, m, *_kept_slope_runs(m))
    # a line below one of larger slope everywhere on a >= 0 (c' >= c, m' > m) is never the maximum there
    later_best = np.r_[np.maximum.accumulate(c[::-1])[::-1][1:], -np.inf]
    keep = c > later_best
    m, c = m[keep], c[keep]
    hc_a, hm_a = _hull(c, m)
    with np.errstate(over="ignore"):  # near-equal slopes: the neighbour takes over at ±inf (never, or always)
        breaks = (hc_a[:-1] - hc_a[1:]) / (hm_a[1:] - hm_a[:-1])
    first = int(np.searchsorted(breaks, 0.0, side="right"))  # lines maximal only for a < 0 are dropped
    return hc_a[first:], hm_a[first:], breaks[first:]


def slope_runs(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(np.argsort(m, kind="stable"), the start of each run of equal slopes in that order): what `_envelope` needs of
    the slopes m to keep each slope's highest line without sorting the intercepts (`_highest_per_slope`)."""
    order = np.argsort(m, kind="stable")
    ms = m[order]
    return order, np.flatnonzero(np.r_[True, ms[1:] != ms[:-1]])


_SLOPE_RUNS: dict = {}  # _kept_slope_runs' memo: the slopes' bytes -> slope_runs (read-only), the last 64
_SLOPE_RUNS_MAX = 64


def _kept_slope_runs(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """slope_runs(m), made once per slopes (by their bytes: ±0 apart, as slope_runs' own sort and == tie them)."""
    key = m.tobytes()
    hit = _SLOPE_RUNS.get(key)
    if hit is None:
        hit = slope_runs(m)
        for x in hit:
            x.setflags(write=False)
        if len(_SLOPE_RUNS) >= _SLOPE_RUNS_MAX:
            _SLOPE_RUNS.clear()
        _SLOPE_RUNS[key] = hit
    return hit


def _highest_per_slope(c: np.ndarray, m: np.ndarray, order: np.ndarray, starts: np.ndarray):
    """The (slopes, intercepts) lexsort((c, m)) and keeping each run's last line give: per slope in ascending order,
    the line of the largest intercept, of those the last by index (equal under ==, so ±0 as lexsort ties them);
    each value taken from its own line (its bits, its sign of zero). A motion's sizing samples repeat q̈ (1,623
    ties of 3,618 lines on glowinski9), so this is cheaper than sorting the intercepts within each run."""
    cs = c[order]
    top = np.maximum.reduceat(cs, starts)
    at_top = cs == np.repeat(top, np.diff(np.r_[starts, len(cs)]))
    last = np.maximum.reduceat(np.where(at_top, np.arange(len(cs)), -1), starts)  # the run's last top line
    return m[order[last]], cs[last]


def _hull(c: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(intercepts, slopes) of the upper envelope of the lines c + m·a sorted by slope (the hull trick's pass):
    compiled (exo_opt._rnea_numba.envelope_hull; ~19,000 requirements in the glowinski report) where numba is
    installed, else `_hull_python`; the same lines either way."""
    from ..rnea import compiled_kernels_available

    if not compiled_kernels_available():
        return _hull_python(c, m)
    from .. import _rnea_numba

    keep = np.empty(len(c), dtype=np.bool_)
    _rnea_numba.envelope_hull(np.ascontiguousarray(c, dtype=float), np.ascontiguousarray(m, dtype=float), keep)
    return c[keep], m[keep]


def _hull_python(c: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`_hull` in plain Python (the fallback and the tests' oracle)."""
    hc: list[float] = []
    hm: list[float] = []
    for ci, mi in zip(c.tolist(), m.tolist()):
        while len(hm) >= 2 and (hc[-2] - ci) * (hm[-1] - hm[-2]) <= (hc[-2] - hc[-1]) * (mi - hm[-2]):
            hc.pop()
            hm.pop()
        hc.append(ci)
        hm.append(mi)
    return np.array(hc), np.array(hm)


def _line_points(tau: np.ndarray, qdd: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Points (|q̇|, ±τ, ±q̈) that can attain max (u, v, v·a)·p for u, v, a ≥ 0.

    Exact reduction: a point dominated componentwise by another is never the unique maximum for a
    non-negative direction (`_pareto`). The convex hull of those (the maximum of a linear function
    is attained at a vertex) is not taken: on smooth motions nearly every skyline point is a
    vertex (605 of 672 on three 401-sample motions) and Qhull cost more than the product it saved
    (issue 24: 3.7 ms of 8.2 ms a call, ~480 calls in a global sizing).
    """
    # _pareto also drops repeated points (a copy is dominated by its first occurrence); a motion's samples tie in
    # speed and torque only at rest (_sweep_order)
    return _pareto(np.vstack([np.c_[speed, tau, qdd], np.c_[speed, -tau, -qdd]]).astype(float), few_ties=True)


def _sweep_order(pts: np.ndarray) -> np.ndarray:
    """np.lexsort((-z, -y, -x)): x descending, then y, then z, then index. The z key matters only within runs of
    points that tie in x and y, so the rows are sorted by (x, y) and those runs alone by z: the same order. Where
    such ties are few (a motion's samples: at rest only) that is about a third of lexsort's time (issue 24: its
    third key cost 0.7 ms of a 1.9 ms `_pareto` call); on rows with many ties (a catalog's drives) it is not."""
    x, y = pts[:, 0], pts[:, 1]
    if np.isnan(x).any() or np.isnan(y).any():  # NaN never ties with itself: lexsort itself
        return np.lexsort((-pts[:, 2], -y, -x))
    order = np.lexsort((-y, -x))
    xs, ys = x[order], y[order]
    same = (xs[1:] == xs[:-1]) & (ys[1:] == ys[:-1])  # sorted row i+1 ties with row i
    if same.any():
        in_run = np.r_[same, False] | np.r_[False, same]
        pos = np.flatnonzero(in_run)  # the sorted rows of the runs, in index order within each run (stable)
        run = np.cumsum(~np.r_[False, same])[pos]  # which run each belongs to
        rows = order[pos]
        order[pos] = rows[np.lexsort((-pts[rows, 2], run))]  # each run by z descending, still stable
    return order


def _pareto_index(pts: np.ndarray, few_ties: bool = False) -> np.ndarray:
    """The sorted row indices of `_pareto`'s points (few_ties: sorted by `_sweep_order`, the same order)."""
    from ..rnea import compiled_kernels_available

    order = _sweep_order(pts) if few_ties else np.lexsort((-pts[:, 2], -pts[:, 1], -pts[:, 0]))
    if not compiled_kernels_available():
        return _pareto_python(order, pts)
    from .. import _rnea_numba

    keep = np.empty(len(order), dtype=np.bool_)
    _rnea_numba.skyline(np.ascontiguousarray(pts[order, 1]), np.ascontiguousarray(pts[order, 2]), keep)
    return np.sort(order[keep])


def _pareto(pts: np.ndarray, few_ties: bool = False) -> np.ndarray:
    """The points no other (distinct) point dominates in all three coordinates (3-D skyline sweep).

    Sorted by x descending, a point is dominated iff an earlier one has y' ≥ y and z' ≥ z; the
    earlier non-dominated (y, z) form a staircase (y ascending, z descending) searched by bisection.
    The sweep runs compiled (exo_opt._rnea_numba.skyline, ~50x the Python loop: issue 24, 2.5 ms a
    call x ~630 calls in a global sizing) where numba is installed, else as `_pareto_python`. few_ties: the
    points seldom tie in x and y (`_sweep_order`; the same points either way).
    """
    return pts[_pareto_index(pts, few_ties)]


def _pareto_python(order: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """The sorted indices `_pareto` keeps, by the sweep in plain Python (the fallback and the tests' oracle)."""
    import bisect

    ys: list[float] = []
    zs: list[float] = []
    keep = []
    for i, y, z in zip(order.tolist(), pts[order, 1].tolist(), pts[order, 2].tolist()):
        k = bisect.bisect_left(ys, y)
        if k < len(ys) and zs[k] >= z:
            continue  # dominated
        keep.append(i)
        j = k  # drop staircase entries now dominated in (y, z): y' <= y and z' <= z, just left of k
        while j > 0 and zs[j - 1] <= z:
            j -= 1
        del ys[j:k], zs[j:k]
        if j < len(ys) and ys[j] == y:  # equal y, larger z wins
            zs[j] = max(zs[j], z)
        else:
            ys.insert(j, y)
            zs.insert(j, z)
    return np.sort(np.array(keep, dtype=np.int64))


def _as_motion(m) -> JointMotion:
    if isinstance(m, JointMotion):
        return m
    if isinstance(m, Mapping):
        return JointMotion(str(m.get("name", "motion")), m["t"], m["tau"], m["qd"], m["qdd"])
    raise ExoOptError(f"motion {m!r} must be a JointMotion or a mapping with t, tau, qd, qdd")


# joint_requirement's memo of what depends only on a motion's samples t, q̇, q̈ (by their bytes, so only values that
# passed its checks are kept): trapezoid weights, mean q̈², mean q̇², |q̇|. A joint's motions are the same at every
# node of a global sizing, every sizing under the caps and every sweep point of one motion set, while the torque
# changes with the drive masses (issue 24: ~470 requirements of the same three motions in the global sizing part).
_TRAJECTORY: dict = {}
_TRAJECTORY_MAX = 64
_TRAJECTORY_MAX_SAMPLES = 20_000  # a longer motion is not kept (its key alone would be ~0.5 MB)


def joint_requirement(joint: str, motions: Sequence[JointMotion | Mapping]) -> JointRequirement:
    """Reduce a joint's motions (each with its own t) to a JointRequirement; validates the input."""
    motions = [_as_motion(m) for m in motions]
    if not motions:
        raise ExoOptError(f"joint {joint!r}: no motion given; pass at least one motion")
    taus, qdds, speeds, moments, speed_ms = [], [], [], [], []
    total = 0
    for m in motions:
        arrs = [np.asarray(x, float).ravel() for x in (m.t, m.tau, m.qd, m.qdd)]
        n = len(arrs[0])
        if n < 2 or any(len(x) != n for x in arrs):
            raise ExoOptError(
                f"joint {joint!r}, motion {m.name!r}: t, tau, qd, qdd need the same length >= 2 "
                f"(got {[len(x) for x in arrs]})"
            )
        total += n
        if total > MAX_SAMPLES:
            raise ExoOptError(f"joint {joint!r}: more than {MAX_SAMPLES} samples over all motions; "
                              "sample the motions more coarsely")
        t, tau, qd, qdd = arrs
        key = (t.tobytes(), qd.tobytes(), qdd.tobytes()) if n <= _TRAJECTORY_MAX_SAMPLES else None
        part = _TRAJECTORY.get(key) if key is not None else None
        if part is None:
            if not all(np.isfinite(x).all() for x in arrs):
                raise ExoOptError(f"joint {joint!r}, motion {m.name!r}: non-finite sample (NaN/inf) in t, tau, qd or "
                                  "qdd")
            dt = np.diff(t)
            if (dt <= 0).any():
                raise ExoOptError(f"joint {joint!r}, motion {m.name!r}: t must be strictly increasing")
            w = trapezoid_weights(t)
            part = (w, w @ (qdd * qdd), w @ (qd * qd), np.abs(qd))
            if key is not None:
                w.setflags(write=False)  # shared by later requirements (read only: dot products, concatenation)
                part[3].setflags(write=False)
                if len(_TRAJECTORY) >= _TRAJECTORY_MAX:
                    _TRAJECTORY.clear()
                _TRAJECTORY[key] = part
        elif not np.isfinite(tau).all():  # t, q̇, q̈: these very values were checked when they were kept
            raise ExoOptError(f"joint {joint!r}, motion {m.name!r}: non-finite sample (NaN/inf) in t, tau, qd or qdd")
        w, qdd_ms, qd_ms, abs_qd = part
        moments.append([w @ (tau * tau), w @ (tau * qdd), qdd_ms])
        speed_ms.append(qd_ms)
        taus.append(tau)
        qdds.append(qdd)
        speeds.append(abs_qd)
    tau, qdd, speed = (np.concatenate(x) for x in (taus, qdds, speeds))
    moments = np.array(moments)
    return JointRequirement(
        joint=joint,
        motions=tuple(m.name for m in motions),
        tau=tau, qdd=qdd, speed=speed,
        rms_moments=moments,
        peak_speed=float(speed.max()),
        peak_torque=float(np.abs(tau).max()),
        rms_torque=float(np.sqrt(moments[:, 0].max())),
        peak_acceleration=float(np.abs(qdd).max()),
        rms_speed=float(np.sqrt(max(max(speed_ms), 0.0))),
        probe=np.unique(np.concatenate([
            [np.argmax(np.abs(tau)), np.argmax(np.abs(qdd)), np.argmax(speed)],
            np.linspace(0, len(tau) - 1, 48).astype(int),
        ])),
        envelope=_envelope(tau, qdd),
    )  # line_points: on first use (hull_points), as most selections decide the line check from its bounds


@dataclass(frozen=True)
class Evaluation:
    """Every candidate's requirement, availability and margins for one joint; arrays of shape (C,)."""

    joint: str
    peak_required: np.ndarray  # N·m, incl. J·N²·q̈
    rms_required: np.ndarray  # N·m, incl. J·N²·q̈
    peak_available: np.ndarray  # N·m
    continuous_available: np.ndarray  # N·m (rated; the thermal limit is thermal_torque)
    speed_required: float  # rad/s
    speed_available: np.ndarray  # rad/s
    line_usage: np.ndarray  # max over samples of |q̇|/ω0_out + |τ|/τ_L_out (≤ 1 feasible); exact where `exact`
    winding_temperature_C: np.ndarray  # steady winding temperature, °C (inf: runaway)
    max_winding_temperature_C: np.ndarray
    thermal_torque: np.ndarray  # RMS output torque that heats the winding to its max, N·m
    ambient_C: float
    margins: Mapping[str, np.ndarray]  # MARGIN_CHECKS -> (C,)
    margin: np.ndarray  # smallest margin
    binding: np.ndarray  # index into MARGIN_CHECKS of the smallest margin
    failed: np.ndarray  # bool: some check fails (definitely)
    verified: np.ndarray  # bool: every check and the mass are known
    n_unverified: np.ndarray  # int: how many checks (of drive.CHECKS) lack data
    mass: np.ndarray  # kg (NaN unknown)
    exact: np.ndarray  # bool: line usage exact (False only where it cannot change the verdict or a feasible margin)
    allowed: np.ndarray | None = None  # bool: kept by the designer's constraints (None: all)
    excluded_by_constraints: Mapping[str, int] = field(default_factory=dict)
    constraints: DriveConstraints | None = None
    assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS
    requirement: JointRequirement | None = None
    rms_speed_required: float = 0.0  # rad/s (worst motion)
    continuous_speed_available: np.ndarray | None = None  # rad/s (inf: no cap)
    min_speed_usage: np.ndarray | None = None  # ω_min/ω0_out + τ_hold/τ_L_out (0 where not required)

    def feasible(self, strict: bool = True) -> np.ndarray:
        ok = ~self.failed & (self.verified if strict else True)
        return ok & self.allowed if self.allowed is not None else ok


def _nan_to_num(x, nan: float = 1.0, neginf: float = -float(np.finfo(float).max)):
    """np.nan_to_num(x, nan=nan, neginf=neginf) (+inf -> the largest float), element for element: a clip to
    [neginf, largest float] (which keeps NaN and leaves finite values and zeros' signs as they are), then NaN -> nan.
    Three passes over a float64 array instead of nan_to_num's eight (issue 24: ~13,000 calls a study on up to
    85,000 drives); anything else goes to nan_to_num itself."""
    if not (isinstance(x, np.ndarray) and x.dtype == np.float64 and x.ndim):
        return np.nan_to_num(x, nan=nan, neginf=neginf)
    out = np.clip(x, neginf, _FMAX)
    np.copyto(out, nan, where=np.isnan(out))
    return out


def _thermal(drives: DriveArrays, rms: np.ndarray, ambient_C: float):
    """(ΔT [K], thermal torque limit [N·m], thermal margin) in closed form (module docstring).

    The limit is the RMS output torque whose current (plus I_0) heats the winding exactly to
    T_max (drive.thermal_current); the margin 1 − τ_rms/τ_thermal has the sign of T_max − T_w and
    stays finite at thermal runaway. Unknown thermal data (R·R_th = 0 in the optimistic arrays)
    means no heating is modelled: unlimited, and the check is flagged unverified.
    """
    alpha = COPPER_ALPHA
    k0 = 1.0 + alpha * (ambient_C - REFERENCE_TEMPERATURE_C)
    cpt = drives.current_per_torque
    i0_fed, rr, limit = _thermal_constants(drives, ambient_C)
    current = rms * cpt + i0_fed
    p0 = current**2 * rr
    with np.errstate(divide="ignore", invalid="ignore"):
        dT = np.where(alpha * p0 < 1.0, p0 * k0 / (1.0 - alpha * p0), np.inf)
        margin = _nan_to_num(1.0 - rms / limit, neginf=-np.inf)
    return dT, limit, margin


def _thermal_constants(drives: DriveArrays, ambient_C: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What `_thermal` needs that depends on the drives and the ambient only: the no-load current where the current
    per torque is known, R·R_th [K/A²], the thermal torque limit [N·m]. Kept (read-only) for the last few large drive
    sets (`_CONSTANTS`: a sweep's or a sizing's whole catalog is evaluated again and again, issue 24); the same
    expressions either way."""
    big = len(drives) >= _CONSTANTS_MIN
    key = (id(drives), float(ambient_C))
    hit = _CONSTANTS.get(key) if big else None
    if hit is not None and hit[0] is drives:
        return hit[1]
    cpt = drives.current_per_torque
    i0 = drives.no_load_current
    i0_fed = np.where(cpt > 0, i0, 0.0)
    rr = drives.resistance * drives.thermal_resistance  # K/A²
    with np.errstate(divide="ignore", invalid="ignore"):
        i_max = np.where(rr > 0, thermal_current(drives.resistance, drives.thermal_resistance,
                                                 drives.max_winding_temperature, ambient_C), np.inf)
        limit = np.where(cpt > 0, np.maximum(i_max - i0, 0.0) / cpt, np.inf)
    out = (i0_fed, rr, limit)
    if big:
        for x in out:
            x.setflags(write=False)  # shared by every Evaluation of these drives (its thermal_torque)
        while len(_CONSTANTS) >= 4:
            _CONSTANTS.pop(next(iter(_CONSTANTS)))
        _CONSTANTS[key] = (drives, out)  # the drives kept: their id stays theirs
    return out


_CONSTANTS: dict = {}  # _thermal_constants' memo: (id(drives), ambient °C) -> (drives, constants)
_CONSTANTS_MIN = 20_000  # drive sets smaller than this (a block, a level) are new objects each time: not kept


def _line_coefficients(drives: DriveArrays, index=slice(None)) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) = (1/ω0_out, 1/τ_L_out) of the speed–torque line check, capped at _HUGE."""
    with np.errstate(divide="ignore"):
        return (np.minimum(1.0 / drives.no_load_speed_out[index], _HUGE),
                np.minimum(1.0 / drives.stall_torque_out[index], _HUGE))


def _resolve(constraints, joint: str) -> DriveConstraints | None:
    if constraints is None or isinstance(constraints, DriveConstraints):
        return constraints
    if isinstance(constraints, Mapping):
        c = constraints.get(joint, constraints.get("*"))
        if c is not None and not isinstance(c, DriveConstraints):
            raise ExoOptError(f"constraints for joint {joint!r} must be a DriveConstraints, got {type(c).__name__}")
        return c
    raise ExoOptError(f"constraints must be a DriveConstraints or a dict joint -> DriveConstraints, "
                      f"got {type(constraints).__name__}")


def evaluate(
    drives: DriveArrays, req: JointRequirement, ambient_C: float = DEFAULT_AMBIENT_C, prune: bool = False,
    constraints: DriveConstraints | Mapping[str, DriveConstraints] | None = None,
) -> Evaluation:
    """Vectorised feasibility of all drives for one joint requirement (see module docstring).

    Peak, RMS, speed and thermal are exact for every drive. prune=True computes the exact
    speed–torque line usage only where its free bounds leave the verdict or a feasible drive's
    margin open; elsewhere `line_usage` keeps its lower bound. Feasibility is exact either way,
    and so is the margin of every feasible drive. `Evaluation.exact` marks the exact rows.
    constraints: one DriveConstraints for every joint, or a dict joint -> DriveConstraints
    (key "*" for the others); they only filter (`Evaluation.allowed`).
    """
    from .drive import AMBIENT

    ambient_C = AMBIENT.check(ambient_C)  # the one range of the thermal check's ambient (drive.AMBIENT)
    con = _resolve(constraints, req.joint)
    allowed, excluded = constraint_mask(drives, con)
    a = drives.reflected_inertia
    u, v = _line_coefficients(drives)
    rms = req.rms_required(a)
    dT, thermal_limit, thermal_margin = _thermal(drives, rms, ambient_C)
    peak = req.peak_required(a)
    with np.errstate(divide="ignore", invalid="ignore"):
        margins = {
            "peak_torque": 1.0 - peak / drives.peak_torque,
            "rms_torque": 1.0 - rms / drives.continuous_torque,
            "peak_speed": 1.0 - req.peak_speed / drives.speed_limit,
            "continuous_speed": 1.0 - req.rms_speed / drives.continuous_speed_limit,
            "thermal": thermal_margin,
        }
        hold = req.hold_torque
        ones = set()  # the checks not required: margin 1 for every drive
        if req.min_speed > 0:
            ms_usage = req.min_speed * u + hold * v
            margins["min_speed"] = np.minimum.reduce([1.0 - ms_usage, 1.0 - req.min_speed / drives.speed_limit,
                                                      1.0 - hold / drives.peak_torque])
        else:
            ms_usage = np.zeros(len(drives))
            margins["min_speed"] = np.ones(len(drives))
            ones.add("min_speed")
        if req.hold_continuous:
            margins["hold"] = 1.0 - hold / np.minimum(drives.continuous_torque, thermal_limit)
        else:
            margins["hold"] = np.ones(len(drives))
            ones.add("hold")
        if req.min_peak_torque > 0:
            margins["min_peak_torque"] = 1.0 - req.min_peak_torque / drives.peak_torque
        else:
            margins["min_peak_torque"] = np.ones(len(drives))
            ones.add("min_peak_torque")
    # NaN arises only as 0/0-type forms where nothing is required of an unbounded limit (the checks not required
    # are ones already: nothing to replace)
    margins = {k: m if k in ones else _nan_to_num(m) for k, m in margins.items()}
    other = None  # their least, pairwise in the checks' order (only compared below: a zero's sign cannot matter)
    for m in margins.values():
        other = m.copy() if other is None else np.minimum(other, m, out=other)
    lower = np.maximum(v * peak, u * req.peak_speed)
    upper = u * req.peak_speed + v * peak
    usage = lower.copy()
    if prune:
        # exact only where the bounds leave the line check able to fail a drive, or to bind a feasible one
        need = allowed & (other >= -MARGIN_TOL) & (1.0 - lower >= -MARGIN_TOL) & (other > 1.0 - upper)
        idx = np.flatnonzero(need)
        if len(idx):
            p = req.probe
            x = np.abs(req.tau[p][None, :] + a[idx, None] * req.qdd[p][None, :])
            probe = (u[idx, None] * req.speed[p][None, :] + v[idx, None] * x).max(axis=1)
            usage[idx] = np.maximum(usage[idx], probe)
            idx = idx[1.0 - usage[idx] >= -MARGIN_TOL]
        exact = upper <= lower  # bounds coincide (e.g. a joint at rest)
        if len(idx):
            usage[idx] = req.line_usage(a[idx], u[idx], v[idx])
            exact[idx] = True
    else:
        usage = req.line_usage(a, u, v)
        exact = np.ones(len(drives), bool)
    margins["speed_torque_line"] = 1.0 - usage
    margin = margins[MARGIN_CHECKS[0]].copy()
    binding = np.zeros(len(margin), np.int64)
    for k, c in enumerate(MARGIN_CHECKS[1:], 1):  # first minimum wins, as argmin would
        lower = margins[c] < margin
        binding[lower] = k
        np.minimum(margin, margins[c], out=margin)
    failed = margin < -MARGIN_TOL
    n_unverified = drives.n_unverified
    return Evaluation(
        joint=req.joint, peak_required=peak, rms_required=rms, peak_available=drives.peak_torque,
        continuous_available=drives.continuous_torque, speed_required=req.peak_speed,
        speed_available=drives.speed_limit, line_usage=usage,
        winding_temperature_C=ambient_C + dT, max_winding_temperature_C=drives.max_winding_temperature,
        thermal_torque=thermal_limit,
        ambient_C=float(ambient_C), margins=margins, margin=margin, binding=binding, failed=failed,
        verified=n_unverified == 0, n_unverified=n_unverified, mass=drives.mass, exact=exact,
        allowed=allowed, excluded_by_constraints=excluded, constraints=con, assumptions=drives.assumptions,
        requirement=req, rms_speed_required=req.rms_speed, continuous_speed_available=drives.continuous_speed_limit,
        min_speed_usage=ms_usage,
    )


def feasible(drives: DriveArrays, req: JointRequirement, ambient_C: float = DEFAULT_AMBIENT_C,
             strict: bool = True, constraints=None) -> np.ndarray:
    """Bool (C,): which drives fit the joint (fast path: evaluate with prune=True)."""
    return evaluate(drives, req, ambient_C, prune=True, constraints=constraints).feasible(strict)


@dataclass(frozen=True)
class Candidate:
    """One ranked drive for a joint, with its numbers (SI; names carry the unit for reports)."""

    index: int  # into the DriveArrays
    drive_id: str
    motor: str
    gearhead: str
    ratio: float
    mass_kg: float | None
    margin: float  # smallest margin (≥ 0 feasible)
    binding: str  # check attaining it
    margins: Mapping[str, float]
    unverified: Mapping[str, tuple[str, ...]]  # check -> missing fields (empty when verified)
    feasible: bool
    peak_required_Nm: float
    rms_required_Nm: float
    peak_available_Nm: float
    continuous_available_Nm: float
    speed_required_rad_s: float
    speed_available_rad_s: float
    line_usage: float
    winding_temperature_C: float
    reflected_inertia_kg_m2: float
    thermal_available_Nm: float = float("inf")  # RMS output torque that heats the winding to its max
    max_winding_temperature_C: float = float("nan")
    diameter_mm: float | None = None
    notes: tuple[str, ...] = ()  # simplifications and assumptions that apply to this drive
    rms_speed_required_rad_s: float = 0.0
    continuous_speed_available_rad_s: float = float("inf")
    unchecked: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # limits without data (Drive.unchecked)
    hold_torque_Nm: float = 0.0  # the requirement's worst static holding torque (0: not required)
    min_speed_rad_s: float = 0.0
    min_speed_usage: float = 0.0
    min_peak_torque_Nm: float = 0.0
    friction_torque_Nm: float = float("nan")  # motor Coulomb friction (catalog, else k_t·I_0)
    backdrive_torque_Nm: float = float("nan")  # at the output, through 2 − 1/η (inf: self-locking)
    reverse_efficiency: float = float("nan")


@dataclass(frozen=True)
class Selection:
    """The chosen drive for one joint and the top-N ranking."""

    joint: str
    best: Candidate
    candidates: tuple[Candidate, ...]  # best first
    n_feasible: int
    n_candidates: int
    strict: bool
    ambient_C: float
    assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS
    constraints: DriveConstraints | None = None
    excluded: Mapping[str, int] = field(default_factory=dict)  # reason -> drives (unknown ratings, constraints)


_FMAX = float(np.finfo(float).max)


def _nan_to_one(x) -> float:
    """float(np.nan_to_num(x, nan=1.0)) of one number (NaN -> 1, ±inf -> ±the largest float), without numpy's
    array machinery (issue 24: ~470,000 calls in the glowinski report)."""
    x = float(x)
    if x != x:
        return 1.0
    if x == math.inf:
        return _FMAX
    if x == -math.inf:
        return -_FMAX
    return x


def candidate(drives: DriveArrays, ev: Evaluation, i: int, strict: bool = True) -> Candidate:
    """The Candidate record of drive i in an Evaluation (its line usage made exact if it was a bound)."""
    d = drives.drives[i]
    margins = {c: _nan_to_one(ev.margins[c][i]) for c in MARGIN_CHECKS}
    usage = float(ev.line_usage[i])
    if not ev.exact[i] and ev.requirement is not None:
        u, v = _line_coefficients(drives, slice(i, i + 1))
        usage = float(ev.requirement.line_usage(drives.reflected_inertia[i:i + 1], u, v)[0])
        margins["speed_torque_line"] = 1.0 - usage
    binding = min(MARGIN_CHECKS, key=lambda c: margins[c])

    def f(x):
        return float(x[i])

    mass = f(ev.mass)
    dia = f(drives.diameter)
    return Candidate(
        index=int(i), drive_id=d.id, motor=d.motor.id, gearhead=d.gearhead.id, ratio=d.ratio,
        mass_kg=None if np.isnan(mass) else mass, margin=margins[binding], binding=binding,
        margins=margins, unverified=d.missing(), feasible=bool(ev.feasible(strict)[i]),
        peak_required_Nm=f(ev.peak_required), rms_required_Nm=f(ev.rms_required),
        peak_available_Nm=f(ev.peak_available), continuous_available_Nm=f(ev.continuous_available),
        speed_required_rad_s=ev.speed_required, speed_available_rad_s=f(ev.speed_available),
        line_usage=usage, winding_temperature_C=f(ev.winding_temperature_C),
        reflected_inertia_kg_m2=float(drives.reflected_inertia[i]),
        thermal_available_Nm=f(ev.thermal_torque), max_winding_temperature_C=f(ev.max_winding_temperature_C),
        diameter_mm=None if np.isnan(dia) else dia * 1e3, notes=d.notes(),
        rms_speed_required_rad_s=ev.rms_speed_required,
        continuous_speed_available_rad_s=(float("inf") if ev.continuous_speed_available is None
                                          else f(ev.continuous_speed_available)),
        unchecked=d.unchecked(),
        hold_torque_Nm=ev.requirement.hold_torque if ev.requirement is not None else 0.0,
        min_speed_rad_s=ev.requirement.min_speed if ev.requirement is not None else 0.0,
        min_speed_usage=0.0 if ev.min_speed_usage is None else f(ev.min_speed_usage),
        min_peak_torque_Nm=ev.requirement.min_peak_torque if ev.requirement is not None else 0.0,
        friction_torque_Nm=f(drives.friction_torque), backdrive_torque_Nm=f(drives.backdrive_torque),
        reverse_efficiency=float(drives.reverse_efficiency[i]),
    )


def lightest_first(mass, n_unverified, margin) -> np.ndarray:
    """The selection rule of every sizing in the toolkit (rotary drives here, the lan device's linear
    actuators): candidates ordered lightest first (unknown mass, NaN or None, last), then fewest
    unverified checks (an optimistic bound must not beat a checked value), then highest margin."""
    mass = np.atleast_1d(mass)
    if mass.dtype.kind != "f":  # a list or object array, with None where the mass is unknown
        mass = np.array([np.nan if m is None else m for m in mass], dtype=float)
    mass = np.where(np.isnan(mass), np.inf, mass)  # a float array (DriveArrays.mass) as it is: no per-item loop
    return np.lexsort((-np.asarray(margin, dtype=float), np.asarray(n_unverified), mass))


def rank(ev: Evaluation, strict: bool = True) -> np.ndarray:
    """Indices of feasible candidates in the order of `lightest_first`."""
    idx = np.flatnonzero(ev.feasible(strict))
    return idx[lightest_first(ev.mass[idx], ev.n_unverified[idx], ev.margin[idx])]


def ranked_top(ev: Evaluation, strict: bool = True, top: int = 1) -> tuple[np.ndarray, int]:
    """(rank(ev, strict)[:top], number of feasible candidates): for top 1 the lexicographic minimum found in linear
    time (lightest, then fewest unverified, then highest margin, then first index: lexsort's stable order; NaN
    margins last as np.sort puts them), instead of sorting every feasible drive (~20,000 of a catalog) per joint."""
    idx = np.flatnonzero(ev.feasible(strict))
    if top != 1 or len(idx) < 2:
        return idx[lightest_first(ev.mass[idx], ev.n_unverified[idx], ev.margin[idx])][:top], len(idx)
    mass = ev.mass[idx]
    if mass.dtype.kind != "f":
        return idx[lightest_first(mass, ev.n_unverified[idx], ev.margin[idx])][:1], len(idx)
    mass = np.where(np.isnan(mass), np.inf, mass)
    sel = idx[mass == mass.min()]
    nu = np.asarray(ev.n_unverified)[sel]
    sel = sel[nu == nu.min()]
    neg = -np.asarray(ev.margin, dtype=float)[sel]
    if not np.all(np.isnan(neg)):
        sel = sel[neg == np.nanmin(neg)]
    return sel[:1], len(idx)


def _closest(drives: DriveArrays, ev: Evaluation) -> int:
    """The allowed drive of highest margin among the best-documented ones, exact (best-first on bounds).

    ev.margin is exact or an upper bound (rows whose line usage is a lower bound); blocks of the
    highest bounds get their exact line usage until the best exact margin beats every bound left.
    """
    pool = np.flatnonzero(ev.allowed) if ev.allowed is not None else np.arange(len(drives))
    pool = pool[ev.n_unverified[pool] == ev.n_unverified[pool].min()]
    order = pool[np.argsort(-ev.margin[pool], kind="stable")]
    best_i, best_m = -1, -np.inf
    for start in range(0, len(order), 4096):
        block = order[start:start + 4096]
        if best_i >= 0 and ev.margin[block[0]] <= best_m:
            break
        exact = ev.margin[block].copy()
        loose = block[~ev.exact[block]]
        if len(loose) and ev.requirement is not None:
            u, v = _line_coefficients(drives, loose)
            line = 1.0 - ev.requirement.line_usage(drives.reflected_inertia[loose], u, v)
            others = np.minimum.reduce([ev.margins[c][loose] for c in MARGIN_CHECKS if c != "speed_torque_line"])
            exact[~ev.exact[block]] = np.minimum(others, line)
        k = int(np.argmax(exact))
        if exact[k] > best_m:
            best_i, best_m = int(block[k]), float(exact[k])
    return best_i


def _excluded_text(ev: Evaluation, drives: DriveArrays) -> str:
    parts = [f"{k}: {v}" for k, v in {**drives.excluded, **ev.excluded_by_constraints}.items()]
    return f" (drives left out: {', '.join(parts)})" if parts else ""


def shortfall_message(drives: DriveArrays, ev: Evaluation, strict: bool = True) -> str:
    """Why nothing fits: the closest candidate, its binding requirement and its shortfall."""
    if ev.allowed is not None and not ev.allowed.any():
        return (f"joint {ev.joint!r}: the constraints exclude every one of the {len(drives)} drives"
                f"{_excluded_text(ev, drives)}; relax the constraints")
    i = _closest(drives, ev)
    c = candidate(drives, ev, i, strict)
    if c.margin >= -MARGIN_TOL:  # closest passes every bound but cannot be verified
        miss = "; ".join(f"{k}: {', '.join(v)}" for k, v in c.unverified.items())
        return (f"joint {ev.joint!r}: no drive in the catalog is verified feasible; the closest, {c.drive_id}, "
                f"passes the checks that can be made but lacks data ({miss}); complete the catalog or allow unverified checks "
                "(strict=False; `exo-opt size --allow-unverified`)")
    b = c.binding
    detail = {
        "peak_torque": f"peak torque {c.peak_required_Nm:.4g} N·m required vs {c.peak_available_Nm:.4g} N·m available "
                       f"(short by {c.peak_required_Nm - c.peak_available_Nm:.4g} N·m)",
        "rms_torque": f"RMS torque {c.rms_required_Nm:.4g} N·m required vs {c.continuous_available_Nm:.4g} N·m continuous "
                      f"(short by {c.rms_required_Nm - c.continuous_available_Nm:.4g} N·m)",
        "speed_torque_line": f"operating points exceed the speed–torque line by {100 * (c.line_usage - 1):.3g} %",
        "peak_speed": f"peak speed {c.speed_required_rad_s:.4g} rad/s required vs {c.speed_available_rad_s:.4g} rad/s "
                      f"available (short by {c.speed_required_rad_s - c.speed_available_rad_s:.4g} rad/s)",
        "continuous_speed": f"RMS speed {c.rms_speed_required_rad_s:.4g} rad/s required vs {c.continuous_speed_available_rad_s:.4g} "
                            f"rad/s continuous (short by {c.rms_speed_required_rad_s - c.continuous_speed_available_rad_s:.4g} rad/s)",
        "min_speed": f"{c.min_speed_rad_s:.4g} rad/s with the holding torque {c.hold_torque_Nm:.4g} N·m required "
                     f"(min_speed_rad_s): {100 * c.min_speed_usage:.4g} % of the speed–torque line, speed limit "
                     f"{c.speed_available_rad_s:.4g} rad/s, peak {c.peak_available_Nm:.4g} N·m (short by "
                     f"{-100 * c.margins['min_speed']:.3g} % of its binding limit)",
        "hold": f"holding torque {c.hold_torque_Nm:.4g} N·m over the range of motion required continuously (hold_range) vs "
                f"{min(c.continuous_available_Nm, c.thermal_available_Nm):.4g} N·m continuous "
                f"(short by {c.hold_torque_Nm - min(c.continuous_available_Nm, c.thermal_available_Nm):.4g} N·m)",
        "min_peak_torque": f"peak torque {c.min_peak_torque_Nm:.4g} N·m required (min_peak_torque_Nm) vs "
                           f"{c.peak_available_Nm:.4g} N·m (short by {c.min_peak_torque_Nm - c.peak_available_Nm:.4g} N·m)",
        "thermal": (f"steady winding temperature {c.winding_temperature_C:.4g} °C" if np.isfinite(c.winding_temperature_C)
                    else "thermal runaway (no steady winding temperature)")
                   + f" vs max {c.max_winding_temperature_C:.4g} °C at {ev.ambient_C:g} °C ambient: RMS torque "
                   f"{c.rms_required_Nm:.4g} N·m vs {c.thermal_available_Nm:.4g} N·m thermally allowed",
    }[b]
    others = [k for k, m in c.margins.items() if m < -MARGIN_TOL and k != b]
    if others:
        detail += f"; it also fails {', '.join(others)}"
    n_allowed = int(ev.allowed.sum()) if ev.allowed is not None else len(drives)
    return (f"joint {ev.joint!r}: no drive in the catalog ({n_allowed} candidates{_excluded_text(ev, drives)}) fits; "
            f"binding requirement {b}: closest candidate {c.drive_id} (ratio {c.ratio:.4g}): {detail}; "
            "use a catalog with stronger drives, relax the constraints or reduce the motion's demands")


_SHORTFALL_FIELDS = {  # binding check -> (required, available, unit) of a Candidate
    "peak_torque": ("peak_required_Nm", "peak_available_Nm", "N·m"),
    "rms_torque": ("rms_required_Nm", "continuous_available_Nm", "N·m"),
    "speed_torque_line": ("line_usage", None, "share of the speed–torque line"),
    "peak_speed": ("speed_required_rad_s", "speed_available_rad_s", "rad/s"),
    "continuous_speed": ("rms_speed_required_rad_s", "continuous_speed_available_rad_s", "rad/s (RMS)"),
    "thermal": ("rms_required_Nm", "thermal_available_Nm", "N·m"),
    "min_speed": ("min_speed_usage", None, "share of the speed–torque line at min_speed_rad_s"),
    "hold": ("hold_torque_Nm", "continuous_available_Nm", "N·m"),
    "min_peak_torque": ("min_peak_torque_Nm", "peak_available_Nm", "N·m"),
}


def shortfall(drives: DriveArrays, ev: Evaluation, strict: bool = True) -> dict:
    """Why nothing fits one joint, as data: the binding check of the closest drive, the value required, the value
    that drive gives, its shortfall (required − available, in `unit`), its margin, and the message
    (`shortfall_message`). closest is None when the constraints exclude every drive."""
    message = shortfall_message(drives, ev, strict)
    if ev.allowed is not None and not ev.allowed.any():
        return {"joint": ev.joint, "binding": "constraints", "closest": None, "message": message}
    c = candidate(drives, ev, _closest(drives, ev), strict)
    req_f, avail_f, unit = _SHORTFALL_FIELDS[c.binding]
    req = float(getattr(c, req_f))
    avail = 1.0 if avail_f is None else float(getattr(c, avail_f))
    if c.binding == "hold":
        avail = min(c.continuous_available_Nm, c.thermal_available_Nm)
    return {"joint": ev.joint, "binding": c.binding, "closest": c.drive_id, "closest_mass_kg": c.mass_kg,
            "required": req, "available": avail, "shortfall": req - avail, "unit": unit, "margin": c.margin,
            "unverified": {k: list(v) for k, v in c.unverified.items()}, "message": message}


def select_drive(
    drives: DriveArrays,
    requirement: JointRequirement,
    top: int = 1,
    ambient_C: float = DEFAULT_AMBIENT_C,
    strict: bool = True,
    constraints: DriveConstraints | Mapping[str, DriveConstraints] | None = None,
) -> Selection:
    """The lightest feasible drive for one joint (ties: highest margin) and the `top` best.

    Raises ExoOptError naming the joint, the binding requirement, the closest candidate and its
    shortfall when nothing fits.
    """
    if isinstance(top, bool) or not isinstance(top, (int, np.integer)) or top < 1:
        raise ExoOptError(f"top must be a whole number >= 1, got {top!r}")
    ev = evaluate(drives, requirement, ambient_C, prune=True, constraints=constraints)
    order, n_feasible = ranked_top(ev, strict, top)
    if not n_feasible:
        raise ExoOptError(shortfall_message(drives, ev, strict))
    cands = tuple(candidate(drives, ev, int(i), strict) for i in order)
    return Selection(requirement.joint, cands[0], cands, int(n_feasible), len(drives), strict, float(ambient_C),
                     drives.assumptions, ev.constraints, {**drives.excluded, **ev.excluded_by_constraints})
