"""Joint-space timing laws of fixed duration: the cosine velocity profile of eq. (15),
001_ab6dbec3f0a6a0d3.txt, and the minimum-jerk point-to-point law (Flash & Hogan 1985).

Eq. (15) gives qdot(t) = 1/2 qdot_max (1 - cos(2 pi t / T)). Its mean over [0, T] is
qdot_max / 2, so the profile reaches q_end only if qdot_max = 2 (q_end - q_start) / T.
Eq. (16) as printed (qdot_max = dq / T) would stop halfway; we implement the consistent
form peak = 2 dq / T and refuse a motion whose peak exceeds the cap (3 rad/s in Sect. 2.6).

Minimum jerk (T. Flash and N. Hogan, "The coordination of arm movements: an experimentally
confirmed mathematical model", J. Neurosci. 5(7), 1985): the rest-to-rest motion minimising
∫ jerk² dt is the quintic q = q0 + dq (10 τ³ - 15 τ⁴ + 6 τ⁵), τ = t/T, with zero velocity and
acceleration at both ends; its peaks are 15/8 dq/T (velocity, at T/2), 10/√3 dq/T² (acceleration,
at τ = 1/2 ∓ √3/6) and 60 dq/T³ (jerk, at both ends).

Each law is returned as a `TimedPath`: the exact q, v, a (and jerk) at any time, so a checker
can look between the output samples (exo_opt.motion.limits).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ExoOptError, InputError
from ..numerics import ceil_text, distinct_text

MIN_SAMPLES = 3  # a rest-to-rest motion needs both ends and one interior sample
MAX_SAMPLES = 200_000  # ~1.5 GB of float64 state at 7 joints is far beyond any report's need


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint trajectory, one array per quantity, SI units; rows are samples."""

    t: np.ndarray  # (N,) s
    q: np.ndarray  # (N, n) rad
    v: np.ndarray  # (N, n) rad/s
    a: np.ndarray  # (N, n) rad/s^2


@dataclass(frozen=True)
class TimedPath:
    """A rest-to-rest motion as exact functions of time on [0, duration] (rad, s).

    `state(t)` -> (q, v, a), each (len(t), n); `jerk(t)` -> (len(t), n) rad/s³ or None where the
    law does not bound jerk (toppra's acceleration jumps). `pieces` are the times where the
    acceleration or jerk may jump (the ends included): a checker evaluates each piece from inside
    (`state(t, piece)` takes the piece index to pick the side at a shared boundary).
    """

    law: str
    duration: float
    q_start: np.ndarray
    q_end: np.ndarray
    evaluate: Callable  # (t, piece=None) -> (q, v, a)
    jerk_of: Callable | None = None  # (t, piece=None) -> jerk
    breaks: np.ndarray = field(default_factory=lambda: np.zeros(0))
    straight: bool = False  # True: the path is the straight joint-space segment q_start -> q_end
    rest_ends: bool = True  # False: a recording, which need not start or end at rest

    def state(self, t, piece=None):
        return self.evaluate(np.atleast_1d(np.asarray(t, dtype=float)), piece)

    def jerk(self, t, piece=None):
        return None if self.jerk_of is None else self.jerk_of(np.atleast_1d(np.asarray(t, dtype=float)), piece)

    @property
    def piece_bounds(self) -> np.ndarray:
        """Start and end time of every smooth piece, (P, 2)."""
        b = np.unique(np.concatenate([[0.0], np.asarray(self.breaks, float), [self.duration]]))
        b = b[(b >= 0.0) & (b <= self.duration)]
        return np.column_stack([b[:-1], b[1:]])

    def sample(self, samples: int) -> Trajectory:
        """The motion at `samples` equally spaced times, ends exactly at rest at q_start and q_end."""
        n = check_samples(samples)
        t = np.linspace(0.0, self.duration, n)
        q, v, a = self.state(t)
        q[0], q[-1] = self.q_start, self.q_end
        if self.rest_ends:
            v[[0, -1]] = 0.0
        # a at t = 0 and t = T is the law's one-sided value from inside the motion (the right limit at 0, the left at
        # T): zero for the smooth laws, the first / last interval's s̈ for toppra (piecewise constant s̈), which is
        # what motion.limits checks there and what the torque at t = 0+ needs
        return Trajectory(t, q, v, a)


def check_samples(samples) -> int:
    """A sample count within [MIN_SAMPLES, MAX_SAMPLES] (booleans and non-integers refused)."""
    if isinstance(samples, bool) or not isinstance(samples, (int, float, np.integer, np.floating)) \
            or not np.isfinite(samples) or not float(samples).is_integer():
        raise InputError(f"samples {samples!r}: give a whole number of samples", "samples")
    n = int(samples)
    if not MIN_SAMPLES <= n <= MAX_SAMPLES:
        raise InputError(f"samples {n}: give between {MIN_SAMPLES} and {MAX_SAMPLES:,} samples", "samples")
    return n


def end_poses(q_start, q_end) -> tuple[np.ndarray, np.ndarray]:
    """Start and end joint vectors as float arrays of equal shape, finite and distinct."""
    q0 = np.atleast_1d(np.asarray(q_start, dtype=float))
    q1 = np.atleast_1d(np.asarray(q_end, dtype=float))
    if q0.shape != q1.shape or q0.ndim != 1:
        raise ExoOptError(f"start angles ({q0.size}) and end angles ({q1.size}) differ in number")
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(q1))):
        raise ExoOptError("start and end angles must be finite numbers")
    return q0, q1


def _check_duration(duration) -> float:
    if isinstance(duration, bool) or not isinstance(duration, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(duration) and duration > 0):
        raise ExoOptError(f"duration {duration!r} s must be a positive number of seconds")
    return float(duration)


def _shape_law(law: str, q_start, q_end, duration, shape) -> TimedPath:
    """q = q0 + dq·σ(t/T) for a normalised rest-to-rest shape σ (its first three derivatives given)."""
    q0, q1 = end_poses(q_start, q_end)
    T = _check_duration(duration)
    dq = q1 - q0

    def evaluate(t, piece=None):
        u = np.clip(t / T, 0.0, 1.0)
        s, s1, s2, _ = shape(u)
        return q0 + np.outer(s, dq), np.outer(s1 / T, dq), np.outer(s2 / T**2, dq)

    def jerk(t, piece=None):
        return np.outer(shape(np.clip(t / T, 0.0, 1.0))[3] / T**3, dq)

    return TimedPath(law, T, q0, q1, evaluate, jerk, np.zeros(0), straight=True)


def _cosine_shape(u):
    w = 2.0 * np.pi
    return (u - np.sin(w * u) / w, 1.0 - np.cos(w * u), w * np.sin(w * u), w**2 * np.cos(w * u))


def _minjerk_shape(u):
    return (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3, 60 - 360 * u + 360 * u**2)


def cosine_path(q_start, q_end, duration: float) -> TimedPath:
    """The cosine law, eq. (15): v = dq/T (1 - cos(2πt/T)), peak 2 dq/T at T/2 (module docstring)."""
    return _shape_law("cosine", q_start, q_end, duration, _cosine_shape)


def minimum_jerk_path(q_start, q_end, duration: float) -> TimedPath:
    """Flash & Hogan's minimum-jerk quintic from q_start to q_end in `duration` s (module docstring)."""
    return _shape_law("minjerk", q_start, q_end, duration, _minjerk_shape)


def time_cosine(q0, q1, duration, limits, env):
    """The registry's cosine law (exo_opt.motion.laws)."""
    from .laws import LawResult

    return LawResult(cosine_path(q0, q1, duration))


# peaks of the normalised shapes: max |σ^(k)| for k = 1, 2, 3 (velocity, acceleration, jerk · T^k / dq)
SHAPE_PEAKS = {"cosine": (2.0, 2.0 * np.pi, 4.0 * np.pi**2), "minjerk": (15.0 / 8.0, 10.0 / np.sqrt(3.0), 60.0)}


def cosine_peak_velocity(q_start, q_end, duration: float) -> np.ndarray:
    """Peak velocity 2 (q_end - q_start) / T of the cosine profile (consistent form of eq. (16))."""
    return 2.0 * (np.asarray(q_end, float) - np.asarray(q_start, float)) / duration


def cosine_profile(
    q_start,
    q_end,
    duration: float,
    samples: int = 201,
    velocity_cap=None,
    names: tuple[str, ...] | None = None,
) -> Trajectory:
    """Rest-to-rest motion of every joint from q_start to q_end in `duration` s, eq. (15), sampled.

    q(t) = q0 + (dq / T) (t - T/(2 pi) sin(2 pi t / T)); v, a its exact derivatives.
    Raises ExoOptError if the peak |v| of any joint exceeds `velocity_cap` (rad/s; a number or one
    per joint; None or inf: no cap); `names` label the joints in that message.
    """
    path = cosine_path(q_start, q_end, duration)
    q0, q1 = path.q_start, path.q_end
    peak = cosine_peak_velocity(q0, q1, path.duration)
    cap = np.broadcast_to(np.inf if velocity_cap is None else np.asarray(velocity_cap, float), q0.shape)
    over = np.abs(peak) > cap * (1 + 1e-12)
    if np.any(over):
        j = int(np.argmax(np.where(over, np.abs(peak) / cap, 0.0)))
        label = names[j] if names else f"joint {j}"
        raise ExoOptError(
            f"peak velocity {distinct_text(abs(peak[j]), cap[j])} rad/s of {label} exceeds its {cap[j]:g} rad/s limit; "
            f"lengthen the duration to at least {ceil_text(float(np.max(np.where(cap > 0, 2 * np.abs(q1 - q0) / cap, 0.0))))} s"
        )
    return path.sample(samples)
