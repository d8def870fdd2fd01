"""The timing laws as one registry: one record per law, read by every layer (Timing, design files, the
pipeline, the commands, the sizing loop, sweeps) instead of lists of names and if/elif dispatch.

Adding a law is one module with a function of the signature below and one row in LAWS.

    time(q0, q1, duration, limits, env) -> LawResult

q0, q1: end poses (rad); duration: s (laws that take one) or None; limits: exo_opt.motion.limits.Limits
(what the law must keep); env: LawEnv (inverse dynamics, the plant and its Context, gridpoints,
corridor). The function returns the exact TimedPath; timing.timed_motion verifies it at every output
sample, both ends at rest and on a dense grid (or, where the law returns them, at its exact extrema:
LawResult.kinematic) whatever the law says (exo_opt.motion.limits).

This module imports nothing heavy (design.py reads it); each law's function is imported when used.
"""

from __future__ import annotations

import functools
import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

KINEMATIC = ("velocity", "acceleration", "jerk")
# how the command line names each limit (messages; design files say max_<kind>_...)
FLAGS = {"velocity": "--max-vel RAD_PER_S", "acceleration": "--max-acc RAD_PER_S2", "jerk": "--max-jerk RAD_PER_S3",
         "torque": "--max-tau JOINT=NM"}


@dataclass(frozen=True)
class Law:
    """One timing law: what it takes, which limits it needs, keeps by construction or refuses, and its function.

    takes_duration: the duration is given (True) or the law finds the shortest (False).
    requires: limits it cannot run without. refuses: {limit: why}. keeps: limits the law keeps as constraints;
    every other limit given is checked on the output and refused if broken (exo_opt.motion.limits).
    uses_plant: the law times on the plant's dynamics whatever limits are given (its motion depends on the
    Context: sweeps time it per point). corridor: it takes a corridor around the path (rad).
    function: "module:function" relative to exo_opt.motion, imported on use.
    """

    name: str
    takes_duration: bool
    function: str
    summary: str
    requires: tuple[str, ...] = ()
    refuses: Mapping[str, str] = field(default_factory=dict)
    keeps: tuple[str, ...] = ()
    uses_plant: bool = False
    corridor: bool = False
    default_jerk: str | None = None  # "module:function" (q0, q1, duration) -> rad/s³ used when no jerk limit is given
    via: str | None = "it has no via-point form"  # None: the law passes through via-points; else why it cannot
    recorded: bool = False  # True: the law of recorded motions (and only of them)
    objectives: tuple[str, ...] = ()  # what the law may minimise (the first is its default)

    def time(self, q0, q1, duration, limits, env) -> "LawResult":
        return _resolve(self.function)(q0, q1, duration, limits, env)

    def jerk_default(self, q0, q1, duration, via=None, via_times=None) -> float | None:
        return None if self.default_jerk is None else _resolve(self.default_jerk)(q0, q1, duration, via, via_times)


@functools.lru_cache(maxsize=None)  # the registry's few "module:function" names: looked up once
def _resolve(ref: str) -> Callable:
    module, name = ref.split(":")
    return getattr(importlib.import_module(f"exo_opt.motion.{module}"), name)


@dataclass(frozen=True)
class LawEnv:
    """What a law may use beyond the poses and limits: batched inverse dynamics (q, v, a) -> τ, the Drake plant and
    its Context (laws that optimise on the plant), toppra's gridpoints, the corridor (rad), an optimizer override."""

    inverse_dynamics: Callable | None = None
    plant: Any = None
    context: Any = None
    gridpoints: int = 100
    corridor: float | None = None
    optimizer: Callable | None = None  # (q0, q1, duration, limits, corridor) -> (TimedPath, info): "optimal"
    via: Any = None  # (k, n) via-points (rad) the motion passes through, or None
    via_times: Any = None  # (k,) s, or None: the law's choice
    recording: Any = None  # (exo_opt.motion.recorded.Recording, q of the other joints (n,), plant index per column)
    objective: str | None = None  # optimal: "effort" (default) or "jerk"
    rest_tau: Any = None  # (2, n) static torques at q0 and q1 (N·m) where timed_motion computed them, for the checks


@dataclass(frozen=True)
class LawResult:
    """A law's exact path, the peaks it verified itself on its own grid (or None), facts for reports, and a hint for
    messages about limits it does not know (e.g. ruckig and torques)."""

    path: Any
    grid_peaks: Any = None
    info: dict = field(default_factory=dict)
    hint: str = ""
    # the states where every kinematic quantity takes its extrema (ruckig's profiles): with no torque limit or
    # drive the limits are checked exactly there instead of on a dense grid (exo_opt.motion.timing.timed_motion)
    kinematic: Any = None


_TOPPRA_JERK = ("its piecewise-constant acceleration jumps at every gridpoint (unbounded jerk)")

LAWS: dict[str, Law] = {law.name: law for law in (
    Law("cosine", True, "profiles:time_cosine",
        "eq. (15) of Glowinski et al. over the duration",
        via="eq. (15) is a rest-to-rest law between two poses (a cosine per segment would stop at every via-point); "
            "use minjerk, toppra or optimal"),
    Law("minjerk", True, "via:time_minjerk",
        "Flash & Hogan's minimum-jerk law over the duration (through the via-points, if any)", via=None),
    Law("toppra", False, "timing:time_toppra",
        "time-optimal along the path under velocity, acceleration and torque limits and drive envelopes",
        requires=("acceleration",), refuses={"jerk": _TOPPRA_JERK}, keeps=("velocity", "acceleration", "torque"),
        via=None),
    Law("ruckig", False, "timing:time_ruckig",
        "time-optimal jerk-limited, joints synchronised (no torques: checked)",
        requires=("acceleration", "jerk"), keeps=("velocity", "acceleration", "jerk"),
        via="ruckig's community version times intermediate waypoints only through Ruckig's cloud API (ruckig "
            "0.19: 'calculate trajectory via cloud API'), and this toolkit works offline; use toppra or minjerk"),
    Law("optimal", True, "optimize:time_optimal",
        "minimum effort ∫Στ² dt (or --objective jerk: ∫jerk²) over the duration in a corridor around the straight "
        "joint path (or through the via-points), jerk bounded",
        keeps=("velocity", "acceleration", "jerk", "torque"), uses_plant=True, corridor=True,
        default_jerk="optimize:default_jerk_limit", via=None, objectives=("effort", "jerk")),
    Law("kinopt", False, "kinopt:time_kinopt",
        "time-optimal along the straight joint path under velocity, acceleration, jerk AND torque limits (and drive "
        "peak torques) at once (Drake KinematicTrajectoryOptimization)",
        requires=("acceleration", "jerk"), keeps=("velocity", "acceleration", "jerk", "torque"), uses_plant=True,
        via=None),
    Law("recorded", False, "recorded:time_recorded",
        "a recorded trajectory ([[motions]] file = ...) with its own timing, filtered; retime = true slows it "
        "uniformly to meet the limits", via="a recording passes where it was recorded", recorded=True),
)}


def law(name: str) -> Law:
    """The registry row of `name`, or a refusal listing the laws."""
    from ..errors import ExoOptError

    if name not in LAWS:
        raise ExoOptError(f"unknown timing {name!r}; timings: {', '.join(LAWS)}")
    return LAWS[name]


def names() -> tuple[str, ...]:
    return tuple(LAWS)


def given_duration() -> tuple[str, ...]:
    """Laws timed over a given duration."""
    return tuple(n for n, w in LAWS.items() if w.takes_duration)


def found_duration() -> tuple[str, ...]:
    """Laws that find the shortest duration themselves."""
    return tuple(n for n, w in LAWS.items() if not w.takes_duration)


def takes_duration(name: str) -> bool:
    return law(name).takes_duration


def duration_text() -> str:
    """'cosine, minjerk and optimal' (for messages)."""
    fixed = given_duration()
    return ", ".join(fixed[:-1]) + f" and {fixed[-1]}" if len(fixed) > 1 else fixed[0]


def help_text() -> str:
    """One clause per law for --timing's help."""
    return "; ".join(f"{n}: {w.summary}" for n, w in LAWS.items())
