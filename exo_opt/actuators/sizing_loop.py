"""Timing and sizing as one loop: what chosen drives can do, and the lightest drives for a required duration.

(a) The fastest motion of chosen drives (`fastest_motions`): the time-optimal timing of the
straight joint path (toppra, exo_opt.pipeline.fastest_motion) under the drives' envelopes
(peak torque, speed–torque line, speed limit; exo_opt.motion.envelope) and the kinematic limits
(speed caps, an acceleration limit). The envelope is what a drive can give at an instant; its RMS
and thermal ratings bound a motion repeated continuously. Every sizing check is therefore re-made
along the fastest motion too, and reported: a drive may reach that motion once but not repeat it.

(b) The lightest drives for a required duration T (`size_for_duration`). The drives' operating
region {(|q̇|, |τ|): |q̇| <= ω_max, |τ| <= min(T_pk, T_st·(1 - |q̇|/ω0))} scaled by λ about the origin
(torques and speeds × λ; rotor inertia, ratio and mass unchanged) gives a nested family of timing
limits; the least-scale motion M(D, T) of drives D is the toppra motion under the smallest λ for
which its duration is <= (1 - DURATION_RTOL)·T (bracketed search, one toppra solve per trial), i.e.
the straight-path motion of duration <= T that uses the least share of D's operating region (the
room below T absorbs toppra's own margin below torque limits). With S(M) the sizing of
exo_opt.actuators.sizing for motions M:

1. start: D0 = S(the motions timed by a law of given duration at T: cosine, minjerk or optimal;
   where that law breaks a kinematic limit at T, the fastest motion under the kinematic limits);
2. tighten while some motion's fastest duration under D_k is above T: D_{k+1} = S(M(D_k, T)) (then
   λ > 1, the least enlargement of D_k's region that makes T);
3. lighten: D' = S(M(D_k, T)) (λ <= 1); accepted if every motion's fastest duration under D' is
   <= T and D' is strictly lighter than D_k; otherwise the loop stops with D* = D_k.

Why it converges. Lemma: drives that pass every sizing check at the samples of a straight-path
motion of duration t (peak output torque with J·N²·q̈, the speed–torque line and the speed limit are
the envelope itself) admit that motion, and toppra, time-optimal over all timings of the path
under the same limits, finds one of duration <= t (the loop checks this on toppra's verified
output, since sizing looks at samples and toppra between them). So one sizing for M(D_k, T)
normally ends the tightening (capped at MAX_TIGHTEN). In the lightening phase every accepted
drive set admits T and the total drive mass strictly falls; a catalog holds finitely many drive
assignments, so the loop ends, in practice after 1-3 steps (capped at MAX_STEPS, which the result
reports). At the end D* is a fixed point of the lightening step: sizing for its own least-scale
motion gives no lighter drives that admit T. It is not a global optimum over all motions (the
search runs over the least-scale motions only, and the sizing of each motion is the sequential
or global one of exo_opt.actuators.sizing), but D* is never heavier than D0 when D0 admits T (no
tightening; tightening may add mass, as it must).

When it cannot. (i) T below the fastest straight-path duration under the kinematic limits alone:
no drive helps; refused naming that duration and the limit that holds it. (ii) No drive of the
catalog fits the start motion: refused with the sizing's reason (joint, binding check, closest
drive) and a duration of the start law the catalog fits, searched upward from T (doubling, then
bisection to 2 %; with mass feedback feasibility need not be monotone in the duration, so the
duration named fits but a shorter one may too). (iii) The
tightening does not reach T within MAX_TIGHTEN sizings: refused naming the motion, the limit
that holds it back and the duration the last drives reach.

Verification (`verify_drives`): on a new Context the chosen drives' masses go on their drive
bodies and their rotor inertias and ratios on the Drake JointActuators (not through
exo_opt.pipeline.apply_drives); Drake's torques must equal the sizing model's τ + J·N²·q̈, and every
sizing check (select.evaluate, exact) is re-made for every drive at every sample of the motions it
was sized for (all must pass) and of its fastest motion (re-timed under its envelopes on a new
Context; the envelope checks must pass there, RMS and thermal are reported).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ExoOptError
from ..motion.laws import given_duration
from .select import MARGIN_TOL
from .sizing import DriveSets, MotionTiming, SizingResult, feedback_mass, motion_timing, size_bases

MAX_TIGHTEN = 3  # sizings for an enlarged region before (iii) refuses
MAX_STEPS = 12  # lightening steps before the loop stops (reported; the result is still verified)
SCALE_RTOL = 1e-3  # the least scale is bracketed to this fraction ...
DURATION_RTOL = 1e-3  # ... or found once its motion lasts between (1 - 2·this)·T and (1 - this)·T: aiming
# this far below T leaves room for toppra's own margin below the torque limits (timing.TOPPRA_MARGIN = 1e-4),
# so drives sized for the motion admit T
MAX_TRIALS = 24  # toppra solves per least-scale search
FIXED_START = given_duration()  # laws of given duration (exo_opt.motion.laws)
ENVELOPE_CHECKS = ("peak_torque", "speed_torque_line", "peak_speed")


# ---------------------------------------------------------------- the drives' envelopes and fastest motions

def scaled_drives(drives: Mapping, scale: float = 1.0) -> dict:
    """{axis: JointDrive} of `drives` (Drive or JointDrive) with the operating region scaled by `scale`:
    peak torque, speed–torque line (both intercepts) and speed limit × scale; J, N and mass kept."""
    from ..motion.envelope import JointDrive, joint_drive

    out = {}
    for axis, d in drives.items():
        jd = d if isinstance(d, JointDrive) else joint_drive(d)
        out[axis] = jd if scale == 1.0 else replace(
            jd, peak_torque=jd.peak_torque * scale, stall_torque=jd.stall_torque * scale,
            no_load_speed=jd.no_load_speed * scale, speed_limit=jd.speed_limit * scale)
    return out


def binding_limits(tm, within: float = 1e-3) -> tuple[str, ...]:
    """The limits a timed motion (exo_opt.motion.timing.TimedMotion) comes within `within` of, most used first."""
    L, p = tm.limits, tm.peaks
    found = []
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = p.velocity / L.speed_limit()
        acc = p.acceleration / L.acceleration
    env = L.envelope
    for j, name in enumerate(L.names):
        if np.isfinite(L.speed_limit()[j]) and speed[j] >= 1 - within:
            if env is not None and env.speed_limit[j] <= L.velocity[j]:
                found.append((speed[j], f"{name}: {env.describe_speed(j)}"))
            else:
                found.append((speed[j], f"{name}: velocity limit {L.velocity[j]:.4g} rad/s"))
        if np.isfinite(L.acceleration[j]) and acc[j] >= 1 - within:
            found.append((acc[j], f"{name}: acceleration limit {L.acceleration[j]:.4g} rad/s²"))
        if p.torque_margin is not None and np.isfinite(p.torque_margin[j]) and p.torque_margin[j] <= within:
            what = (f"the torque envelope of drive {env.drives[j].drive_id}" if env is not None and env.drives[j]
                    else f"torque limit {L.torque[j]:.4g} N·m")
            found.append((1 - p.torque_margin[j], f"{name}: {what}"))
    return tuple(text for _, text in sorted(found, key=lambda x: -x[0]))


def kinematic_timing(max_acceleration: float, max_velocity: float | None = None):
    """The toppra Timing of the loop and of the fastest motions (the drives' envelopes are added by the pipeline)."""
    from ..motion.timing import Timing

    if max_acceleration is None:
        raise ExoOptError("the fastest motion is timed by toppra, which needs an acceleration limit: give --max-acc "
                          "RAD_PER_S2 (a comfort or safety bound of the motion)")
    return Timing("toppra", max_velocity, max_acceleration, source="cli")


def fastest(design, motion, drives: Mapping, timing, samples: int, scale: float = 1.0):
    """exo_opt.pipeline.fastest_motion under `drives` with their region scaled (a TimedTorques); None if
    no timing meets the limits (toppra refuses, e.g. a drive cannot hold an end pose)."""
    from ..pipeline import fastest_motion

    region = scaled_drives(drives, scale)  # a drive without envelope data is refused here, not read as "too slow"
    try:
        return fastest_motion(design, motion, region, timing.max_acceleration, samples, timing.max_velocity)
    except ExoOptError:
        return None


@dataclass(frozen=True)
class FastestMotion:
    """The fastest straight-path motion chosen drives can perform, and every sizing check along it."""

    motion: str
    duration_s: float
    binding: tuple[str, ...]  # the limits it runs into (binding_limits)
    series: object  # exo_opt.dynamics.TorqueSeries (τ with the drives' masses and rotor inertias)
    checks: Mapping  # axis -> select.Candidate along this motion (fresh Context)

    @property
    def repeatable(self) -> bool:
        """Every sizing check passes along it, RMS and thermal included (the drives can repeat it continuously)."""
        return all(c.feasible for c in self.checks.values())


def fastest_motions(design, result: SizingResult, motions: Sequence, timing, samples: int = 401,
                    ambient_C: float = 25.0) -> tuple[FastestMotion, ...]:
    """(a): per motion the fastest motion `result`'s drives can perform, re-checked on a new Context.

    Refused when a drive lacks the data of an envelope (joint_drive) or cannot hold a pose of the motion.
    """
    from ..pipeline import fastest_motion

    try:
        drives = scaled_drives(result.drives)  # refuses drives without envelope data
    except ExoOptError as exc:
        raise ExoOptError(f"the fastest motion of the chosen drives needs their envelopes: {exc}") from None
    out = []
    for m in motions:
        try:
            res = fastest_motion(design, m, drives, timing.max_acceleration, samples, timing.max_velocity)
        except ExoOptError as exc:
            raise ExoOptError(f"the fastest motion of the chosen drives: {exc}") from None
        from .torque_basis import sizing_trajectory

        dense = sizing_trajectory(res.motion.path, _trajectory(res.series))  # the output samples and the law's grid
        checks = verify_drives(design, result, [(m.name, dense)], ambient_C, require=ENVELOPE_CHECKS,
                               what=f"its fastest motion {m.name}")
        out.append(FastestMotion(m.name, float(res.series.t[-1]), binding_limits(res.motion), res.series, checks))
    return tuple(out)


# ---------------------------------------------------------------- verification on a new Context

def verify_drives(design, result: SizingResult, series: Sequence[tuple[str, object]], ambient_C: float = 25.0,
                  require: Sequence[str] | None = None, what: str = "the motions sized for") -> dict:
    """Every sizing check of every chosen drive at every sample of `series` ((motion name, Trajectory or
    TorqueSeries) pairs), recomputed on a new Context: axis -> select.Candidate (exact line usage).

    The masses and rotor inertias are set here; Drake's torques with the rotors must equal the link
    torques + J·N²·q̈ that sizing uses. require: the checks that must pass (default: all, with the
    designer's constraints); a failure raises ExoOptError naming the joint, check and margin.
    """
    from ..pipeline import design_inverse_dynamics, set_drive_masses, spring_torque_term
    from .drive import constraint_mask, drive_arrays
    from .select import JointMotion, candidate, evaluate, joint_requirement

    model = design.plant()
    sites = {s.label: s for s in result.sites}
    ctx = model.new_context()
    set_drive_masses(design, model.plant, ctx, {a: feedback_mass(sites[a], result.selections[a].best)
                                                for a in result.drives})
    rotors = ctx.Clone()
    arrays = {a: drive_arrays([d], assumptions=d.assumptions) for a, d in result.drives.items()}
    for a in result.drives:
        jn2 = float(arrays[a].reflected_inertia[0])
        model.set_rotor_inertia(rotors, sites[a].joint, jn2 / result.drives[a].ratio ** 2, result.drives[a].ratio)
    per_axis: dict[str, list] = {a: [] for a in result.drives}
    for name, s in series:
        springs = spring_torque_term(design, model, ctx, s.q)  # rotor inertias move no frame: one for both
        tau = design_inverse_dynamics(design, model, ctx, s.q, s.v, s.a, spring_term=springs)  # springs' torques out
        tau_rotor = design_inverse_dynamics(design, model, rotors, s.q, s.v, s.a, spring_term=springs)
        for a in result.drives:
            j = sites[a].joint_index
            model_tau = tau[:, j] + float(arrays[a].reflected_inertia[0]) * s.a[:, j]
            scale = max(1.0, float(np.max(np.abs(tau_rotor[:, j]))))
            if not np.allclose(tau_rotor[:, j], model_tau, rtol=0.0, atol=1e-9 * scale):
                raise ExoOptError(f"{what}: at {a} Drake's torque with the rotor inertia differs from the sizing model's "
                                  f"τ + J·N²·q̈ by {np.max(np.abs(tau_rotor[:, j] - model_tau)):.3g} N·m")
            per_axis[a].append(JointMotion(name, s.t, tau[:, j], s.v[:, j], s.a[:, j]))
    out = {}
    for a, parts in per_axis.items():
        req = joint_requirement(sites[a].joint, parts)
        sel = result.selections[a]
        ev = evaluate(arrays[a], req, ambient_C, prune=False)
        c = candidate(arrays[a], ev, 0, sel.strict)
        out[a] = c
        checks = tuple(c.margins) if require is None else tuple(require)
        bad = [k for k in checks if c.margins[k] < -MARGIN_TOL]
        if require is None:
            allowed, _ = constraint_mask(arrays[a], sel.constraints)
            if not allowed[0]:
                bad.append("the designer's constraints")
        if bad:
            raise ExoOptError(f"verification of the drives along {what}: {a} ({c.drive_id}) fails "
                              f"{', '.join(bad)} (margin {min(c.margins[k] for k in bad if k in c.margins):.3g})")
    return out


# ---------------------------------------------------------------- (b): the loop

@dataclass(frozen=True)
class LoopStep:
    """One sizing of the loop: what it sized for, its drives, how fast they are, and whether it was kept."""

    step: int
    action: str  # start | tighten | lighten
    sized_for: tuple[MotionTiming, ...]
    scale: Mapping[str, float]  # motion -> λ of its least-scale motion (empty at the start)
    result: SizingResult | None  # None: no drive fits
    fastest_s: Mapping[str, float]  # motion -> fastest duration under these drives (inf: none)
    accepted: bool
    note: str = ""
    bases: tuple = ()  # the TorqueBasis of each motion sized for


@dataclass(frozen=True)
class LoopResult:
    """(b): the lightest drives found whose envelopes admit every motion in <= duration_max_s, and how."""

    duration_max_s: float
    result: SizingResult  # the final drives, sized for the motions in `result.timings`
    steps: tuple[LoopStep, ...]
    fastest: tuple[FastestMotion, ...]  # the final drives' fastest motions (re-timed on a new Context)
    checks: Mapping  # axis -> select.Candidate along the motions sized for (re-checked on a new Context)
    kinematic_s: Mapping[str, float]  # motion -> fastest duration under the kinematic limits alone
    start_mass_kg: float
    converged: bool  # False: stopped at MAX_STEPS (still verified)
    reason: str

    @property
    def final_step(self) -> LoopStep:
        return next(s for s in reversed(self.steps) if s.accepted)


def _trajectory(series):
    from ..motion.profiles import Trajectory

    return Trajectory(series.t, series.q, series.v, series.a)


def _static_scale(design, motion, drives: Mapping) -> float:
    """The least region scale at which every drive can hold both end poses of `motion` (λ below it: none)."""
    from ..pipeline import apply_drives, endpoints, static_torques

    model = design.plant()
    ctx = model.new_context()
    env = apply_drives(design, model, ctx, scaled_drives(drives))
    tau = np.abs(static_torques(design, np.vstack(endpoints(model, motion)), context=ctx))
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.where(env.driven, tau / np.minimum(env.peak_torque, env.stall_torque), 0.0)
    return float(np.max(need))


def least_scale_motion(design, motion, drives: Mapping, duration_max_s: float, timing, samples: int,
                       known: Mapping[float, object] | None = None):
    """(λ, TimedTorques): the toppra motion of duration <= (1 - DURATION_RTOL)·duration_max_s under the smallest
    scale λ of the drives' operating region (module docstring); None if no λ up to 2**10 reaches it.

    known: {λ: TimedTorques or None} already computed (e.g. the fastest motion at λ = 1).
    """
    cache: dict[float, object] = dict(known or {})

    def at(lam: float):
        if lam not in cache:
            cache[lam] = fastest(design, motion, drives, timing, samples, lam)
        return cache[lam]

    def dur(lam: float) -> float:
        r = at(lam)
        return math.inf if r is None else float(r.series.t[-1])

    T = duration_max_s * (1 - DURATION_RTOL)
    if dur(1.0) <= T:
        lo, hi, d_lo = _static_scale(design, motion, drives), 1.0, math.inf
    else:
        lo, hi, d_lo = 1.0, 2.0, dur(1.0)
        while dur(hi) > T:
            lo, d_lo, hi = hi, dur(hi), 2.0 * hi
            if hi > 2.0 ** 10:
                return None
    d_hi = dur(hi)
    for _ in range(MAX_TRIALS):
        if hi - lo <= SCALE_RTOL * hi or d_hi >= T * (1 - DURATION_RTOL):
            break
        w = hi - lo
        if math.isfinite(d_lo) and lo > 0 and d_lo > d_hi:  # duration ~ a power of λ: interpolate in log-log
            x = math.exp(math.log(lo) + (math.log(T) - math.log(d_lo)) * (math.log(hi) - math.log(lo))
                         / (math.log(d_hi) - math.log(d_lo)))
            x = min(max(x, lo + 0.1 * w), hi - 0.1 * w)
        else:
            x = lo + 0.5 * w
        d = dur(x)
        if d <= T:
            hi, d_hi = x, d
        else:
            lo, d_lo = x, d
    return hi, at(hi)


def _fastest_durations(design, motions, drives, timing, samples, memo: dict | None = None) -> dict:
    """motion name -> (duration under the drives' envelopes or inf, TimedTorques or None).

    memo: {(motion name, drive ids): [(design, motion, drives, timing, samples, result), ...]} of earlier answers
    (`size_for_duration`'s `memo`): fastest() is a function of exactly these (a new Context each time), so the same
    question, e.g. a lightening step that sizes the current drives again or another loop's start drives, is answered
    once; an entry is used only when every one of them is equal (the design the very same object)."""
    out = {}
    for m in motions:
        ids = ((a, getattr(d, "id", None) or getattr(d, "drive_id", None)) for a, d in drives.items())  # Drive, JointDrive
        key = (m.name, tuple(sorted(ids)))
        same = [e[5] for e in (memo or {}).get(key, ()) if e[0] is design and e[1] == m and e[2] == dict(drives)
                and e[3] == timing and e[4] == samples]
        if same:
            r = same[0]
        else:
            r = fastest(design, m, drives, timing, samples)
            if memo is not None:
                memo.setdefault(key, []).append((design, m, dict(drives), timing, samples, r))
        out[m.name] = (math.inf if r is None else float(r.series.t[-1]), r)
    return out


def _size_trajectories(drive_sets, design, items, timing, mode, ambient_C, levels):
    """Sizing for given motions [(MotionSpec, TimedTorques, MotionTiming)]: (SizingResult, bases)."""
    from .torque_basis import torque_basis

    bases = tuple(torque_basis(design, m, traj=_trajectory(res.series), timing=timing, path=res.motion.path)
                  for m, res, _ in items)
    res = size_bases(drive_sets, list(bases), mode, 1, ambient_C, levels, count=False)
    return replace(res, timings=tuple(mt for *_, mt in items)), bases


def shortest_start_duration(design, motions, drive_sets: DriveSets, start: Mapping, samples: int, mode: str,
                            ambient_C: float, levels: int, duration_s: float, limit_s: float = 60.0):
    """The shortest duration (to 2 %) of the start law(s) at which the catalog fits every motion, searched
    upward from `duration_s` (doubling, then bisection); None if none up to limit_s."""
    from .sizing import build_bases

    def ok(T) -> bool:
        try:
            size_bases(drive_sets, build_bases(design, [replace(m, duration_s=T) for m in motions], samples,
                                               dict(start)), mode, 1, ambient_C, levels, count=False)
            return True
        except ExoOptError:
            return False

    lo, hi = duration_s, duration_s * 2.0
    while not ok(hi):
        lo, hi = hi, hi * 2.0
        if hi > limit_s:
            return None
    while hi - lo > 0.02 * hi:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def size_for_duration(design, motions: Sequence, duration_max_s: float, drive_sets: DriveSets, timing,
                      start: Mapping | None = None, samples: int = 401, mode: str = "sequential",
                      ambient_C: float = 25.0, levels: int = 6,
                      progress: Callable[[str], None] | None = None, memo: dict | None = None,
                      count: bool = True) -> LoopResult:
    """(b): the lightest drives found whose envelopes admit every motion in <= duration_max_s (module docstring).

    timing: the kinematic limits of the loop's toppra motions (kinematic_timing: --max-acc, --max-vel);
    start: motion name -> Timing of the start law (cosine, minjerk or optimal; default cosine under the
    same limits). The final drives are verified on a new Context (verify_drives), and their fastest motions re-timed
    on a new Context (fastest_motions: never taken from `memo`). memo: a dict the caller keeps across loops on the
    same design (the fastest motion of drives met before is not timed again; `_fastest_durations`), default one per
    call. count=False: the result's selections do not count the catalog's feasible drives (n_feasible None, as
    sizing's count=False; the same drives, masses and checks): for a caller that reports none of the counts (a full
    count of every drive per joint is about a quarter of a loop).
    """
    from ..motion.timing import Timing
    from ..pipeline import timed
    from .sizing import build_bases
    from .torque_basis import torque_basis

    T = check_duration_max(duration_max_s)
    say = progress or (lambda text: None)
    motions = list(motions)
    if not motions:
        raise ExoOptError("no motions given; name the motions every drive must satisfy (--motions a,b)")
    start = {m.name: (start or {}).get(m.name) or Timing("cosine", timing.max_velocity, timing.max_acceleration,
                                                         source="cli") for m in motions}
    for name, st in start.items():
        if st.kind not in FIXED_START:
            raise ExoOptError(f"--duration-max starts from a law of given duration ({', '.join(FIXED_START)}) and "
                              f"continues with toppra under the drives' envelopes; motion {name} is timed by "
                              f"{st.kind}: give --timing cosine, minjerk or optimal")
        if st.max_jerk is not None:
            raise ExoOptError("--max-jerk does not apply to --duration-max: the loop's toppra motions have piecewise-"
                              "constant accelerations (unbounded jerk)")
    # (i) kinematics alone
    kinematic, kin_motion = {}, {}
    for m in motions:
        tm = timed(design, m, timing, samples, torques=False)
        kinematic[m.name], kin_motion[m.name] = tm.path.duration, tm
        if tm.path.duration > T:
            raise ExoOptError(f"--duration-max {T:g}: motion {m.name}: no straight-path motion of {T:g} s or less "
                              f"meets the kinematic limits; the fastest takes {tm.path.duration:.4g} s, held back by "
                              f"{', '.join(binding_limits(tm)) or 'the limits together'}; give --duration-max "
                              f"{tm.path.duration:.4g} or more, or raise --max-acc / --max-vel")
    # the start: each motion timed by its start law at T, or (where that law breaks a limit at T) the fastest
    # straight-path motion under the kinematic limits, whose duration is <= T
    say(f"start: sizing for {', '.join(sorted({s.kind for s in start.values()}))} at {T:g} s")
    bases, sized_for = [], []
    for m in motions:
        try:
            b = build_bases(design, [replace(m, duration_s=T)], samples, {m.name: start[m.name]})[0]
            sized_for.append(motion_timing(b))
        except ExoOptError as exc:
            tm = kin_motion[m.name]
            b = torque_basis(design, m, traj=tm.trajectory, timing=timing, path=tm.path)
            why = re.sub(r"^motion [^:]*: [a-z]+ timing: ", "", str(exc)).split("; lengthen")[0]
            sized_for.append(motion_timing(b, f"{start[m.name].kind} at {T:g} s breaks a limit ({why}); the loop "
                                              "starts from the fastest motion under the kinematic limits"))
        bases.append(b)
    try:
        current = size_bases(drive_sets, bases, mode, 1, ambient_C, levels, count=False)
    except ExoOptError as exc:
        shortest = shortest_start_duration(design, motions, drive_sets, start, samples, mode, ambient_C, levels, T)
        tail = (f"the catalog fits the start law at {shortest:.3g} s (found searching upward from the duration asked, to 2 %)"
                if shortest is not None else "the catalog fits the start law at no duration up to 60 s")
        err = ExoOptError(f"--duration-max {T:g}: {exc}; {tail}")
        err.no_feasible_design = getattr(exc, "no_feasible_design", False)  # exit 1: no drive fits (not bad input)
        raise err from None
    current = replace(current, timings=tuple(sized_for))
    start_mass = current.total_mass_kg
    memo = {} if memo is None else memo
    fast = _fastest_durations(design, motions, current.drives, timing, samples, memo)
    steps = [LoopStep(0, "start", current.timings, {}, current, {k: v[0] for k, v in fast.items()}, True,
                      f"the motions timed by the start law at {T:g} s", tuple(bases))]
    tightened, converged, reason = 0, True, ""
    vcap = timing.max_velocity if timing.max_velocity is not None else design.max_velocity_rad_s
    for k in range(1, MAX_STEPS + MAX_TIGHTEN + 1):
        slow = [m.name for m in motions if fast[m.name][0] > T]
        action = "tighten" if slow else "lighten"
        if slow and tightened >= MAX_TIGHTEN:
            r = fast[slow[0]][1]
            held = ("no timing at all (a drive cannot hold a pose)" if r is None else
                    f"{r.series.t[-1]:.4g} s, held back by {', '.join(binding_limits(r.motion)) or 'the envelopes'}")
            raise ExoOptError(f"--duration-max {T:g}: after {tightened} enlargements the drives make motion {slow[0]} "
                              f"in {held}; the kinematic limits alone allow {kinematic[slow[0]]:.4g} s")
        tightened += bool(slow)
        items, scales = [], {}
        last = steps[-1] if steps[-1].accepted else next(s for s in reversed(steps) if s.accepted)
        for m in motions:
            known = {1.0: fast[m.name][1]} if fast[m.name][1] is not None else None
            found = least_scale_motion(design, m, current.drives, T, timing, samples, known)
            if found is None:
                raise ExoOptError(f"--duration-max {T:g}: no enlargement of the drives' operating region up to 1024× "
                                  f"makes motion {m.name} in {T:g} s; the kinematic limits alone allow "
                                  f"{kinematic[m.name]:.4g} s")
            lam, res = found
            scales[m.name] = lam
            items.append((m, res, MotionTiming(m.name, "toppra", float(res.series.t[-1]), vcap, timing.max_acceleration,
                                               how=f"toppra under {lam:.4g} × the operating region of the drives of "
                                                   f"step {last.step}")))
        say(f"step {k} ({action}): sizing for the least-scale motions "
            f"({', '.join(f'{n} λ = {v:.3g}' for n, v in scales.items())})")
        try:
            cand, trajs = _size_trajectories(drive_sets, design, items, timing, mode, ambient_C, levels)
        except ExoOptError as exc:
            if slow:
                raise ExoOptError(f"--duration-max {T:g}: enlarging the drives for {', '.join(slow)}: {exc}") from None
            steps.append(LoopStep(k, action, tuple(mt for *_, mt in items), scales, None, {}, False,
                                  f"no drive fits: {exc}"))
            reason = (f"fixed point after step {last.step}: no drive fits the least-scale motions of its drives "
                      "(their RMS or thermal demand), so they are final")
            break
        cand_fast = _fastest_durations(design, motions, cand.drives, timing, samples, memo)
        admits = all(v[0] <= T for v in cand_fast.values())
        lighter = cand.total_mass_kg < current.total_mass_kg * (1 - 1e-9)
        keep = bool(slow) or (admits and lighter)
        note = ("enlarged for " + ", ".join(slow) if slow else "lighter; its envelopes admit T" if keep else
                "not lighter" if admits else "lighter, but its envelopes do not admit T (toppra between the samples)")
        steps.append(LoopStep(k, action, cand.timings, scales, cand, {n: v[0] for n, v in cand_fast.items()}, keep,
                              note, trajs))
        if keep:
            current, fast = cand, cand_fast
            continue
        reason = (f"fixed point after step {last.step}: sizing for the least-scale motions of its drives gives "
                  f"{cand.total_mass_kg:.4g} kg against {current.total_mass_kg:.4g} kg ({note}), so they are final")
        break
    else:
        converged = False
        reason = f"stopped after {MAX_STEPS} lightening steps with the mass still falling; the last drives are verified"
    final = next(s for s in reversed(steps) if s.accepted)
    if count:  # the reported result: the same sizing with the feasible drives counted (the same drives, by select_for)
        counted = size_bases(drive_sets, list(final.bases), mode, 1, ambient_C, levels, count=True)
        if any(counted.selections[a].best.drive_id != sel.best.drive_id for a, sel in current.selections.items()):
            raise ExoOptError("internal: the counted sizing of the final motions chose other drives")
        current = replace(counted, timings=current.timings)
    checks = verify_drives(design, current, [(b.motion, b.traj) for b in final.bases], ambient_C)
    fastest_final = fastest_motions(design, current, motions, timing, samples, ambient_C)
    for f in fastest_final:
        if f.duration_s > T:
            raise ExoOptError(f"verification: re-timed on a new Context, motion {f.motion} takes {f.duration_s:.4g} s "
                              f"under the final drives, more than {T:g} s")
    return LoopResult(T, current, tuple(steps), fastest_final, checks, kinematic, start_mass, converged, reason)


def check_duration_max(value) -> float:
    """A required duration in s within the timing laws' range (exo_opt.motion.timing; booleans refused)."""
    from ..motion.timing import MAX_DURATION_S, MIN_DURATION_S

    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not MIN_DURATION_S <= value <= MAX_DURATION_S:
        raise ExoOptError(f"--duration-max {value!r}: give a duration in seconds in [{MIN_DURATION_S:g}, "
                          f"{MAX_DURATION_S:g}] s")
    return float(value)


# ---------------------------------------------------------------- JSON

CONVERGENCE = ("accepted lightening steps strictly lower the total drive mass and each admits the required "
               "duration; a catalog has finitely many drive assignments, so the loop ends; the final drives are a "
               "fixed point: sizing for their own least-scale motion gives no lighter drives that admit it")


def _check_json(c) -> dict:
    return {"drive": c.drive_id, "feasible": c.feasible, "binding": c.binding, "margin": c.margin,
            "margins": dict(c.margins)}


def fastest_json(fastest_list: Sequence[FastestMotion], timing) -> dict:
    """motion -> the fastest motion of the drives: duration, the limits it runs into, every check along it."""
    return {f.motion: {"law": "toppra", "duration_s": f.duration_s,
                       "max_velocity_rad_s": timing.max_velocity, "max_acceleration_rad_s2": timing.max_acceleration,
                       "binding": list(f.binding), "repeatable": f.repeatable,
                       "checks": {a: _check_json(c) for a, c in f.checks.items()}}
            for f in fastest_list}


def loop_json(lr: LoopResult, timing) -> dict:
    """The `size --duration-max --json` "loop" object: every step, the fixed point and the verification."""
    return {
        "duration_max_s": lr.duration_max_s, "converged": lr.converged, "reason": lr.reason,
        "convergence": CONVERGENCE, "start_mass_kg": lr.start_mass_kg, "final_mass_kg": lr.result.total_mass_kg,
        "kinematic_fastest_s": dict(lr.kinematic_s),
        "steps": [{"step": s.step, "action": s.action, "sized_for": {t.motion: t.as_dict() for t in s.sized_for},
                   "scale": dict(s.scale), "total_mass_kg": None if s.result is None else s.result.total_mass_kg,
                   "drives": None if s.result is None else {a: sel.best.drive_id for a, sel in s.result.selections.items()},
                   "fastest_s": dict(s.fastest_s), "kept": s.accepted, "note": s.note} for s in lr.steps],
        "fastest": fastest_json(lr.fastest, timing),
        "verified": {a: _check_json(c) for a, c in lr.checks.items()},
    }
