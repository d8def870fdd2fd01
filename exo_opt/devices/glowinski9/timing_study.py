"""Study `timing`: total drive mass against motion duration for the three motions of 001_ab6dbec3f0a6a0d3.txt.

The seed times every motion with the cosine law over 2 s (Sect. 2.6, 3) and sizes its drives for
those motions only (Sect. 2.7). Here each variant alone is sized (exo_opt.actuators.sizing:
sequential, the packaged catalog, every check made) for the motion as timed by each law:

- cosine (eq. 15, consistent peak 2·Δq/T) and minimum jerk (Flash & Hogan) over DURATIONS, refused
  where the law breaks the seed's 3 rad/s cap (Sect. 2.6) or the acceleration limit;
- toppra and ruckig under the kinematic limits alone, for ACCELERATIONS (their duration follows;
  ruckig's jerk limit is JERK_PER_ACC × the acceleration limit);
- kinopt (exo_opt.motion.kinopt) at KINOPT_ACCELERATIONS under the acceleration, jerk (JERK_PER_ACC ×) and torque
  limits (TORQUE_RESERVE × the 2 s cosine motion's peaks) together, beside toppra (the same limits minus jerk) and
  ruckig (minus torques) on the same path (time_optimal_row);
- minimum effort (`optimal`) at OPTIMAL_DURATIONS (one trajectory optimisation each: the costliest law);
- a GENERATED recorded-style drinking motion (exo_opt.devices.glowinski9.drink) read back through the recording
  loader and sized (`_recorded_point`);
- the timing–sizing loop (exo_opt.actuators.sizing_loop, toppra under the drives' envelopes, acceleration
  limit LOOP_ACC) at LOOP_DURATIONS: the lightest drives found whose envelopes admit the motion in <= T.

The Pareto front of a variant: at each duration the lightest drives of any point no longer than it.
`compute()` returns a `TimingStudy`; `readme` (words in templates/timing_*.md.j2), `results_json` and `figures` write it; `run` writes
reports/timing. Run time: about 80 sizings of 84,392 drives (lightest-first search) at SAMPLES samples,
9 loops (toppra under the drives' envelopes: most of the time), 4 minimum-effort trajectory optimisations
(FIGURE_MOTION's at the seed's duration also serves the comparison with minimum jerk) and 9 kinopt rows (about 20
solves of ~10 ms with the re-solves after a torque excess; each sized kinopt point reuses its row's solve); `exo-opt study timing` prints
the wall time.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import model as dev
from ...report_writer import write_report
from ...studies import study_name
from ...studies.compare import Comparison, Verdict, check_value, comparison_json, render_report

VARIANTS = ("variant1", "variant2", "variant3")
SAMPLES = 201  # per motion (the `exo-opt size` default is 401): sizing cost hardly depends on it
DURATIONS = (1.1, 1.25, 1.5, 2.0, 2.5, 3.0)  # s, cosine and minimum jerk (2 s: the seed's)
ACCELERATIONS = (2.0, 3.5, 6.0, 12.0, 25.0)  # rad/s², toppra and ruckig under the kinematic limits alone
JERK_PER_ACC = 10.0  # 1/s: ruckig's jerk limit per unit of acceleration limit (a 0.1 s jerk phase)
LOOP_ACC = 20.0  # rad/s², the loop's acceleration limit (a comfort bound; the drives' envelopes bind first)
LOOP_DURATIONS = (1.1, 1.5, 2.0)  # s
OPTIMAL_DURATIONS = (2.0,)  # s
KINOPT_ACCELERATIONS = (6.0, 12.0, 25.0)  # rad/s²: toppra, ruckig and kinopt side by side (jerk JERK_PER_ACC × this)
TORQUE_RESERVE = 1.25  # their torque limit: this × the peak |τ| of the variant's 2 s cosine motion, per moving joint
LAWS = ("cosine", "minjerk", "toppra", "ruckig", "kinopt", "optimal", "loop")
LAW_LABEL = {"cosine": "cosine (eq. 15) over T", "minjerk": "minimum jerk over T",
             "toppra": "toppra, kinematic limits", "ruckig": "ruckig, kinematic limits",
             "kinopt": "kinopt, kinematic + torque limits",
             "optimal": "minimum effort over T", "loop": "loop: toppra under the drives' envelopes, ≤ T"}
FIGURE_MOTION = "variant1"  # the law comparison figure: this variant at the seed's 2 s


def takes_duration(law: str) -> bool:
    """The study's setting is a duration (s) for laws of given duration and the loop, else an acceleration limit."""
    from ...motion.laws import takes_duration as given

    return law == "loop" or given(law)


@dataclass(frozen=True)
class Point:
    """One sizing: a variant timed by a law (setting: its duration or acceleration limit) and the drives found."""

    variant: str
    law: str
    setting: float  # s (cosine, minjerk, optimal, loop) or rad/s² (toppra, ruckig)
    duration_s: float | None  # the motion sized for (None: refused)
    mass_kg: float | None
    drives: dict  # axis -> drive id
    binding: dict  # axis -> binding check
    refused: str = ""
    fastest_s: float | None = None  # loop: the final drives' fastest motion
    start_mass_kg: float | None = None  # loop: the cosine start's drives
    peak_speed: float | None = None  # rad/s, the largest joint speed of the motion sized for


@dataclass(frozen=True)
class TimingStudy:
    points: tuple[Point, ...]
    series: dict  # law label -> TorqueSeries of FIGURE_MOTION at the seed's 2 s (design model, Table 4 masses)
    all_three_2s: object  # SizingResult: all three variants together, cosine 2 s
    paper_peak_velocity_deg_s: float  # ours: the largest joint speed of variant 1's 2 s cosine motion
    gravity_share: dict  # variant -> share of the z4 peak torque that holding the poses needs (cosine 2 s)
    catalog_drives: int
    effort_2s: dict  # (variant, law) -> ∫Στ² dt, N²·m²·s, at the seed's 2 s on the design's model (Table 4 masses)
    time_optimal: tuple = ()  # rows of time_optimal_row: toppra / ruckig / kinopt on the same path and limits
    recorded: Point | None = None  # the generated drinking recording, sized
    recording: dict | None = None  # what was done to it (exo_opt.motion.recorded.Recording.describe)
    human: dict | None = None  # objective -> optimal law's comparison with minimum jerk (FIGURE_MOTION, 2 s)


def _refusal(text: str) -> str:
    """A refusal without its remedy and drive counts: what broke, where."""
    import re

    text = re.sub(r" \(\d+ candidates \(drives left out: [^)]*\)\)", "", text)
    return text.split("; use a catalog")[0].split("; lengthen")[0].split(" [sequential")[0]


def _point(variant, law, setting, fn) -> tuple[Point, object]:
    """(Point, TorqueBasis or None) of fn() -> (SizingResult, TorqueBasis of the motion sized for), or a refusal."""
    from ...errors import ExoOptError

    try:
        res, basis = fn()
    except ExoOptError as exc:
        return Point(variant, law, setting, None, None, {}, {}, _refusal(str(exc))), None
    return Point(variant, law, setting, float(basis.traj.t[-1]), res.total_mass_kg,
                 {a: s.best.drive_id for a, s in res.selections.items()},
                 {a: s.best.binding for a, s in res.selections.items()},
                 peak_speed=float(np.max(np.abs(basis.traj.v)))), basis


def _kinopt_points(design, v: str, m, sized) -> tuple[list, list]:
    """Motion v's kinopt rows: the time-optimal rows (time_optimal_row) and their sized points, each reusing the
    row's solve (same motion, timing and samples: not solved twice)."""
    from ...motion.timing import Timing

    tau = torque_limits(design, v)
    rows, points = [], []
    for a in KINOPT_ACCELERATIONS:
        solved: dict = {}
        rows.append(time_optimal_row(design, v, a, tau, solved))
        points.append(_point(v, "kinopt", a, lambda: sized(m, Timing("kinopt", None, a, JERK_PER_ACC * a, tau),
                                                           solved.get("kinopt")))[0])
    return rows, points


def _optimal_points(design, v: str, m, sized, solved: dict) -> list[tuple]:
    """(T, Point, TorqueBasis or None) of the optimal law on motion v at each of OPTIMAL_DURATIONS; each solve is
    kept in solved[(v, T)] (for _versus_minjerk: the same problem, not solved again)."""
    from ...motion.timing import Timing
    from ...pipeline import timed

    def run(motion, T):
        tm = solved[(v, T)] = timed(design, motion, Timing("optimal"), SAMPLES)
        return sized(motion, Timing("optimal"), tm)

    return [(T, *_point(v, "optimal", T, lambda: run(replace(m, duration_s=T), T))) for T in OPTIMAL_DURATIONS]


def compute() -> TimingStudy:
    from ...actuators.sizing import build_bases, prepare_drives, size_bases
    from ...actuators.sizing_loop import kinematic_timing, size_for_duration
    from ...actuators.torque_basis import torque_basis
    from ...motion.timing import Timing

    design = dev.design()
    drive_sets = prepare_drives(design)
    points, bases_2s, loops = [], {}, {}

    def sized(motion, timing, timed_motion=None):
        if timed_motion is None:
            b = build_bases(design, [motion], SAMPLES, timing)[0]
        else:  # the same law's solve on the same motion, done already (time_optimal_row): not solved again
            b = torque_basis(design, motion, SAMPLES, timing, timed_motion=timed_motion)
        return size_bases(drive_sets, [b], count=False), b

    def looped(v, T, memo={}):  # memo: the loops' fastest motions of drives met before (one compute(), one dict)
        lr = loops[(v, T)] = size_for_duration(design, [design.motion(v)], T, drive_sets, kinematic_timing(LOOP_ACC),
                                               samples=SAMPLES, memo=memo, count=False)  # counts: unreported
        return lr.result, lr.final_step.bases[0]

    time_optimal = []
    optimal_solved: dict = {}  # (variant, T) -> TimedMotion of the optimal law (default objective): solved once
    for v in VARIANTS:
        m = design.motion(v)
        for law in ("cosine", "minjerk"):
            for T in DURATIONS:
                p, b = _point(v, law, T, lambda: sized(replace(m, duration_s=T), Timing(law)))
                points.append(p)
                bases_2s[(v, law, T)] = b
        for a in ACCELERATIONS:
            points.append(_point(v, "toppra", a, lambda: sized(m, Timing("toppra", None, a)))[0])
            points.append(_point(v, "ruckig", a, lambda: sized(m, Timing("ruckig", None, a, JERK_PER_ACC * a)))[0])
        rows, kinopt = _kinopt_points(design, v, m, sized)
        time_optimal += rows
        points += kinopt
        for T, p, b in _optimal_points(design, v, m, sized, optimal_solved):
            points.append(p)
            bases_2s[(v, "optimal", T)] = b
        for T in LOOP_DURATIONS:
            p, b = _point(v, "loop", T, lambda: looped(v, T))
            lr = loops.get((v, T))
            points.append(p if lr is None else replace(p, fastest_s=lr.fastest[0].duration_s,
                                                       start_mass_kg=lr.start_mass_kg))
            bases_2s[(v, "loop", T)] = b
    recorded, recording = _recorded_point(design, sized)
    human = {obj: _versus_minjerk(design, obj, optimal_solved) for obj in ("effort", "jerk")}
    T2 = dev.DURATION_S
    figure = {LAW_LABEL[law]: bases_2s.get((FIGURE_MOTION, law, T2)) for law in ("cosine", "minjerk", "optimal", "loop")}
    cosine_2s = {v: bases_2s.get((v, "cosine", T2)) for v in VARIANTS}
    return TimingStudy(tuple(points), _figure_series(design, {k: b for k, b in figure.items() if b is not None}),
                       size_bases(drive_sets, [cosine_2s[v] for v in VARIANTS] if all(cosine_2s.values())  # timed above
                                  else build_bases(design, list(VARIANTS), SAMPLES), count=False),  # its mass only
                       float(np.degrees(np.max(np.abs(cosine_2s[FIGURE_MOTION].traj.v)))),
                       {v: _gravity_share(design, b) for v, b in cosine_2s.items() if b is not None},
                       len(next(iter(drive_sets.sets.values()))),
                       {(v, law): _effort(b) for (v, law, T), b in bases_2s.items()
                        if b is not None and T == T2 and law in ("cosine", "optimal")},
                       tuple(time_optimal), recorded, recording, human)


def _versus_minjerk(design, objective: str, solved: dict | None = None) -> dict:
    """The optimal law on FIGURE_MOTION at the seed's duration, minimising `objective`, beside minimum jerk
    (exo_opt.motion.compare.minjerk_comparison) with its effort and the share of time z4 rides the jerk bound.
    solved: (variant, T) -> the optimal law's TimedMotion under its default objective at SAMPLES (compute's
    optimal points): the same problem, not solved again."""
    from ...motion.laws import law
    from ...motion.timing import Timing
    from ...pipeline import timed

    motion = design.motion(FIGURE_MOTION)
    tm = (solved or {}).get((FIGURE_MOTION, motion.duration_s)) if objective == law("optimal").objectives[0] else None
    if tm is None:
        tm = timed(design, motion, Timing("optimal", objective=objective), SAMPLES)
    t = np.linspace(0.0, tm.path.duration, 20001)
    k4 = design.plant().joint_index(dev.JOINT_OF_AXIS["z4"])
    on_bound = float(np.mean(np.abs(tm.path.jerk(t)[:, k4]) >= (1 - 1e-3) * tm.info["jerk_limit_rad_s3"]))
    return {**tm.info["versus_minjerk"], "effort_N2m2s": tm.info["effort_N2m2s"], "z4_share_on_jerk_bound": on_bound,
            "jerk_limit_rad_s3": tm.info["jerk_limit_rad_s3"]}


def torque_limits(design, variant: str) -> tuple[float, ...]:
    """TORQUE_RESERVE × the peak |τ| of the variant's 2 s cosine motion at each joint it loads (> 0.5 N·m), else inf."""
    ts = dev.torques_for_motion(variant)
    return tuple(TORQUE_RESERVE * float(p) if p > 0.5 else np.inf for p in ts.peak_abs_tau)


def time_optimal_row(design, variant: str, acc: float, tau, solved: dict | None = None) -> dict:
    """toppra (torque, no jerk), ruckig (jerk, no torque) and kinopt (both) on the variant's straight path: duration,
    peak jerk and peak torque / limit over the dense verification, or the refusal. solved: filled with law ->
    TimedMotion of the laws that were not refused (for a caller sizing the same motion)."""
    from ...errors import ExoOptError
    from ...motion.timing import Timing
    from ...pipeline import timed

    motion = design.motion(variant)
    lim = np.asarray(tau, float)
    row = {"variant": variant, "max_acceleration_rad_s2": acc, "max_jerk_rad_s3": JERK_PER_ACC * acc,
           "torque_limits_Nm": {j: float(x) for j, x in zip(design.plant().joint_names, lim) if np.isfinite(x)}}
    for law, timing in (("toppra", Timing("toppra", None, acc, None, tuple(tau))),
                        ("ruckig", Timing("ruckig", None, acc, JERK_PER_ACC * acc)),
                        ("kinopt", Timing("kinopt", None, acc, JERK_PER_ACC * acc, tuple(tau)))):
        try:
            tm = timed(design, motion, timing, SAMPLES)
        except ExoOptError as exc:
            row[law] = {"refused": _refusal(str(exc))}
            continue
        if solved is not None:
            solved[law] = tm
        p = tm.peaks
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(np.isfinite(lim), p.torque / lim, 0.0)
        row[law] = {"duration_s": float(tm.path.duration),
                    "peak_jerk_rad_s3": None if p.jerk is None else float(np.max(p.jerk)),
                    "peak_torque_over_limit": float(np.max(ratio))}
    return row


def _recorded_point(design, sized):
    """The generated drinking recording (exo_opt.devices.glowinski9.drink), written as a .mot, read back through the
    recording loader and sized like every point; (Point, what was done to the recording)."""
    import tempfile

    from ...motion.timing import Timing
    from .drink import drink_motion, write_drink

    with tempfile.TemporaryDirectory() as tmp:
        motion = drink_motion(design, write_drink(Path(tmp) / "drink_generated.mot"))
        p, b = _point("drink", "recorded", 0.0, lambda: sized(motion, Timing("recorded")))
        facts = motion.recording.describe()
    facts["file"] = "drink_generated.mot (generated: exo_opt.devices.glowinski9.drink)"
    return p, facts


def _figure_series(design, bases: dict) -> dict:
    """label -> TorqueSeries of each basis's motion, τ on the design's model (its Table 4 drive masses)."""
    from ...dynamics import TorqueSeries, inverse_dynamics

    model = design.plant()
    ctx = model.new_context()
    out = {}
    for label, b in bases.items():
        tr = b.traj
        tau = inverse_dynamics(model.plant, ctx, tr.q, tr.v, tr.a)
        out[label] = TorqueSeries(model.joint_names, tr.t, tr.q, tr.v, tr.a, tau, tau * tr.v)
    return out


def _effort(basis) -> float:
    """∫Στ² dt (N²·m²·s) along a basis's motion with the design's drive masses (what `optimal` minimises)."""
    tau = basis.torques({s.label: s.default_mass_kg for s in basis.sites})
    return float(np.trapezoid(np.sum(tau**2, axis=1), basis.traj.t))


def _gravity_share(design, basis) -> float:
    """max |τ_static(q(t))| / max |τ(t)| of z4 along a sized motion (Table 4 drive masses): how much of the
    peak holding the poses alone needs."""
    from ...pipeline import static_torques

    k = design.plant().joint_index(dev.JOINT_OF_AXIS["z4"])
    masses = {s.label: s.default_mass_kg for s in basis.sites}
    tau = basis.torques(masses)[:, k]
    static = static_torques(design, basis.traj.q)[:, k]
    return float(np.max(np.abs(static)) / np.max(np.abs(tau)))


# ---------------------------------------------------------------- derived numbers

def feasible(study: TimingStudy, variant: str, law: str | None = None) -> list[Point]:
    """The sized points of a variant (of one law), shortest first."""
    return sorted((p for p in study.points if p.variant == variant and p.mass_kg is not None
                   and (law is None or p.law == law)), key=lambda p: (p.duration_s, p.mass_kg))


def front(study: TimingStudy, variant: str) -> list[Point]:
    """The Pareto front: the points no other point beats in both duration and mass, shortest first."""
    out: list[Point] = []
    for p in feasible(study, variant):
        if not out or p.mass_kg < out[-1].mass_kg - 1e-12:
            out.append(p)
    return out


def at_duration(study: TimingStudy, variant: str, law: str, T: float) -> Point | None:
    return next((p for p in feasible(study, variant, law) if p.setting == T), None)


def refused_at(study: TimingStudy, variant: str, law: str) -> list[float]:
    """The settings at which a law was refused."""
    return [p.setting for p in study.points if p.variant == variant and p.law == law and p.mass_kg is None]


def _pct(a: float, b: float) -> str:
    """The change from b to a in per cent, signed ("+8 %", "-0.4 %")."""
    x = 100 * (a / b - 1)
    return f"{x:+.0f} %" if abs(x) >= 1 else f"{x:+.1f} %"


def comparisons(study: TimingStudy) -> tuple[Comparison, ...]:
    """Our numbers beside the seed's statements on timing and drive mass (verdicts of exo_opt.studies.compare)."""
    from .sizing_study import PAPER_CHOICE

    paper_total = sum(v[1] for v in PAPER_CHOICE.values())
    kept = all(at_duration(study, v, "cosine", dev.DURATION_S) is not None for v in VARIANTS)
    return (
        Comparison("peak joint speed of variant 1, cosine over 2 s (deg/s)", 90.0, study.paper_peak_velocity_deg_s,
                   check_value(study.paper_peak_velocity_deg_s, 90.0, printed=5.0),
                   "eq. (15) with the consistent peak 2·Δq/T (eq. (16) as printed would give 45 deg/s)",
                   "'Maximum angular velocity in shoulder and the elbow flexion was about 90°/s'",
                   labels={"section": "Sect. 3, Fig. 9"}, digits=1),
        Comparison("the 2 s cosine motions keep every joint below 3 rad/s", "yes", "yes" if kept else "no",
                   Verdict.REPRODUCED if kept else Verdict.DEVIATES,
                   "each variant's 2 s cosine motion passed the 3 rad/s check at every checked state",
                   "'the peak value of angular velocity for all joints was assumed as lower than 3 rad/s'",
                   labels={"section": "Sect. 2.6"}),
        Comparison("total drive mass, the three motions at the seed's 2 s cosine timing (kg)", round(paper_total, 2),
                   study.all_three_2s.total_mass_kg, Verdict.DEVIATES_EXPLAINED,
                   "the paper's three kit types carry torque reserves; ours is the lightest drive per joint of "
                   f"{study.catalog_drives:,} with every check made (reports/{study_name('exo_opt.devices.glowinski9.study')}, drive sizing)",
                   "EC32 flat + GP32A 0.24 kg (z6–z8), EC45 flat + GP42C 0.57 kg (z5), EC90 flat + GP62A 2.14 kg (z2–z4)",
                   labels={"section": "Sect. 2.7"}, digits=3),
        Comparison("drive mass against motion duration, by timing law", None, "pareto.png", Verdict.NOT_IN_SEED,
                   "the seed sizes for the 2 s cosine motions only", labels={"section": "Sect. 2.7"}),
    )


def _variant_numbers(study: TimingStudy, v: str) -> dict:
    """The points one variant's discussion sentence names (templates/timing_discussion.md.j2)."""
    T2 = dev.DURATION_S
    two = [p for p in feasible(study, v) if p.law in ("cosine", "minjerk", "optimal", "loop") and p.setting == T2]
    short = [p for p in feasible(study, v) if p.duration_s <= min(DURATIONS) * (1 + 1e-9)]
    refused = [(law, rs, next(p.refused for p in study.points if p.variant == v and p.law == law and p.refused)
                .split(": ", 2)[-1]) for law in ("cosine", "minjerk") if (rs := refused_at(study, v, law))]
    pairs = []  # (toppra point, the lightest cosine / minimum-jerk point within 10 % of its duration)
    for p in feasible(study, v, "toppra"):
        smooth = [q for q in feasible(study, v) if q.law in ("cosine", "minjerk")
                  and abs(q.duration_s - p.duration_s) <= 0.1 * p.duration_s]
        if smooth:
            pairs.append((p, min(smooth, key=lambda q: q.mass_kg)))
    return {"v": v, "T2": T2, "Tmin": min(DURATIONS), "Tmax": max(DURATIONS), "cos2": at_duration(study, v, "cosine", T2),
            "cos3": at_duration(study, v, "cosine", max(DURATIONS)), "best2": min(two, key=lambda p: p.mass_kg),
            "gravity_share": study.gravity_share[v], "refused": refused,
            "short": min(short, key=lambda p: p.mass_kg) if short else None,
            "loop_pt": next((p for p in short if p.law == "loop"), None),
            "pair": max(pairs, key=lambda x: x[0].mass_kg / x[1].mass_kg) if pairs else None, "fr": front(study, v)}


def discussion(study: TimingStudy) -> list[str]:
    """Sentences computed from the points (each number is one of the study's; words in templates/timing_*.md.j2)."""
    out = [render_report(__package__, "timing_discussion.md.j2", LAW_LABEL=LAW_LABEL, pct=_pct, **_variant_numbers(study, v))
           for v in VARIANTS]
    opt = {v: (at_duration(study, v, "optimal", dev.DURATION_S), at_duration(study, v, "cosine", dev.DURATION_S))
           for v in VARIANTS}
    lighter = [v for v, (o, c) in opt.items() if o is not None and o.mass_kg < c.mass_kg]
    heavier = [v for v, (o, c) in opt.items() if o is not None and o.mass_kg > c.mass_kg]
    efforts = [(v, study.effort_2s[(v, "optimal")], study.effort_2s[(v, "cosine")]) for v in VARIANTS
               if (v, "optimal") in study.effort_2s and (v, "cosine") in study.effort_2s]
    if lighter or heavier:
        out.append(render_report(__package__, "timing_effort.md.j2", T2=dev.DURATION_S, efforts=efforts, lighter=lighter,
                                 heavier=heavier))
    return out


# ---------------------------------------------------------------- writer

MARKERS = {"cosine": "o-", "minjerk": "s-", "toppra": "^-", "ruckig": "v--", "kinopt": "P-", "optimal": "D",
           "loop": "*-"}


def pareto_figure(study: TimingStudy):
    """Per variant: total drive mass against the duration of the motion sized for, one line per law, the front."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(VARIANTS), figsize=(5.2 * len(VARIANTS), 5.4), squeeze=False)
    for ax, v in zip(axes[0], VARIANTS):
        for law in LAWS:
            pts = feasible(study, v, law)
            if pts:
                ax.plot([p.duration_s for p in pts], [p.mass_kg for p in pts], MARKERS[law], ms=5 if law != "loop" else 9,
                        lw=1, label=LAW_LABEL[law])
        fr = front(study, v)
        xs = [p.duration_s for p in fr] + [max(p.duration_s for p in feasible(study, v))]
        ax.step(xs, [p.mass_kg for p in fr] + [fr[-1].mass_kg], "k-", where="post", lw=2, alpha=0.35,
                label="front: lightest for ≤ this duration")
        seed = at_duration(study, v, "cosine", dev.DURATION_S)
        ax.plot([seed.duration_s], [seed.mass_kg], "r*", ms=16, mec="k", zorder=5,
                label=f"seed's timing: cosine, {dev.DURATION_S:g} s")
        ax.set_xlabel("duration of the motion sized for (s)"), ax.set_ylabel("total drive mass, 7 drives (kg)")
        ax.set_title(f"{v} alone"), ax.grid(alpha=0.3)
    handles = {}
    for ax in axes[0]:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.suptitle("drive mass against motion duration, by timing law (packaged catalog, every check made)", fontsize=10)
    fig.tight_layout(rect=(0, 0.13, 1, 1))  # one legend below the panels, never over their data
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=8, frameon=False)
    return fig


def laws_figure(study: TimingStudy):
    from ...motion.compare import law_comparison_figure

    return law_comparison_figure(study.series, [dev.JOINT_OF_AXIS["z4"], dev.JOINT_OF_AXIS["z5"]],
                                 f"{FIGURE_MOTION} at the seed's {dev.DURATION_S:g} s: q, q̇, q̈ and τ (Table 4 drive "
                                 "masses) per timing law")


def figures(study: TimingStudy) -> dict:
    return {"pareto": pareto_figure(study), "laws": laws_figure(study)}


def _point_json(p: Point) -> dict:
    return {"variant": p.variant, "law": p.law, "setting": p.setting,
            "setting_unit": "s" if takes_duration(p.law) else "rad/s^2", "duration_s": p.duration_s,
            "total_mass_kg": p.mass_kg, "peak_speed_rad_s": p.peak_speed, "drives": p.drives, "binding": p.binding,
            "refused": p.refused or None,
            **({"fastest_s": p.fastest_s, "start_mass_kg": p.start_mass_kg} if p.law == "loop" else {})}


def _series_rows(study: TimingStudy) -> list[tuple]:
    k4, k5 = (dev.JOINT_NAMES.index(dev.JOINT_OF_AXIS[a]) for a in ("z4", "z5"))
    rows = []
    for label, ts in study.series.items():
        rows.append((label, ts.t[-1], np.max(np.abs(ts.v)), np.max(np.abs(ts.a)), ts.peak_abs_tau[k4],
                     ts.rms_tau[k4], ts.peak_abs_tau[k5], ts.rms_tau[k5]))
    return rows


SERIES_HEADERS = ["law", "duration s", "peak q̇ rad/s", "peak q̈ rad/s²", "peak τ z4 N·m", "RMS τ z4 N·m",
                  "peak τ z5 N·m", "RMS τ z5 N·m"]


def results_json(study: TimingStudy) -> dict:
    from ...actuators.sizing_loop import CONVERGENCE

    return {
        "seed": dev.SEED, "samples": SAMPLES, "variants": list(VARIANTS),
        "settings": {"durations_s": list(DURATIONS), "accelerations_rad_s2": list(ACCELERATIONS),
                     "ruckig_jerk_per_acceleration_1_s": JERK_PER_ACC, "loop_max_acceleration_rad_s2": LOOP_ACC,
                     "loop_durations_s": list(LOOP_DURATIONS), "optimal_durations_s": list(OPTIMAL_DURATIONS),
                     "velocity_cap_rad_s": dev.design().max_velocity_rad_s, "catalog_drives": study.catalog_drives},
        "points": [_point_json(p) for p in study.points],
        "front": {v: [{"law": p.law, "setting": p.setting, "duration_s": p.duration_s, "total_mass_kg": p.mass_kg}
                      for p in front(study, v)] for v in VARIANTS},
        "all_three_cosine_2s_total_mass_kg": study.all_three_2s.total_mass_kg,
        "gravity_share_of_z4_peak": study.gravity_share,
        "effort_at_2s_N2m2s": {f"{v} {law}": e for (v, law), e in study.effort_2s.items()},
        "laws_at_2s": [dict(zip(["law", "duration_s", "peak_velocity_rad_s", "peak_acceleration_rad_s2",
                                 "peak_tau_z4_Nm", "rms_tau_z4_Nm", "peak_tau_z5_Nm", "rms_tau_z5_Nm"], r))
                       for r in _series_rows(study)],
        "discussion": discussion(study), "loop_convergence": CONVERGENCE,
        "comparisons": comparison_json(comparisons(study)),
        "time_optimal_laws": list(study.time_optimal),
        "optimal_versus_minjerk": study.human,
        "recorded_motion": None if study.recorded is None else {**_point_json(study.recorded),
                                                                "recording": study.recording},
    }


def _binding_text(p: Point) -> str:
    """The joints whose checks bind hardest, e.g. 'z4 rms_torque, z5 thermal' (shoulder and elbow only)."""
    return ", ".join(f"{a} {p.binding[a]}" for a in ("z4", "z5") if a in p.binding)


def readme(study: TimingStudy) -> str:
    """README.md of reports/timing: the computed study's numbers in templates/timing_readme.md.j2."""
    from ...actuators.sizing_loop import CONVERGENCE

    tables = []  # (variant, its front, rows of its points)
    for v in VARIANTS:
        body = [(LAW_LABEL[p.law], f"{p.setting:g} {'s' if takes_duration(p.law) else 'rad/s²'}", p.duration_s, p.mass_kg,
                 _binding_text(p), p.refused or ("" if p.law != "loop" else
                                                 f"start {p.start_mass_kg:.3f} kg; fastest under its drives {p.fastest_s:.3g} s"))
                for law in LAWS for p in study.points if p.variant == v and p.law == law]
        tables.append((v, front(study, v), body))
    return render_report(
        __package__, "timing_readme.md.j2", name=study_name(__name__),
        glowinski=study_name("exo_opt.devices.glowinski9.study"), study=study, rows=comparisons(study), tables=tables,
        discussion=discussion(study), n_sized=sum(p.law != "loop" for p in study.points),
        n_loops=sum(p.law == "loop" for p in study.points), series_rows=_series_rows(study), SERIES_HEADERS=SERIES_HEADERS,
        time_optimal=time_optimal_section(study), human=human_section(study), recorded=recorded_section(study),
        CONVERGENCE=CONVERGENCE, SEED=dev.SEED, DURATION_S=dev.DURATION_S, DURATIONS=DURATIONS, ACCELERATIONS=ACCELERATIONS,
        OPTIMAL_DURATIONS=OPTIMAL_DURATIONS, LOOP_DURATIONS=LOOP_DURATIONS, LOOP_ACC=LOOP_ACC, JERK_PER_ACC=JERK_PER_ACC,
        SAMPLES=SAMPLES, FIGURE_MOTION=FIGURE_MOTION)


def time_optimal_section(study: TimingStudy) -> str:
    """The three time-optimal laws on the same straight path and limits: which limits each keeps, its duration."""
    def cell(r, law):
        x = r[law]
        if "refused" in x:
            return "refused: " + x["refused"].split("timing: ", 1)[-1][:90]
        jerk = "∞ (steps)" if x["peak_jerk_rad_s3"] is None else f"{x['peak_jerk_rad_s3']:.4g}"
        return f"{x['duration_s']:.4g} s (jerk {jerk}, τ/limit {x['peak_torque_over_limit']:.3f})"

    body = [(r["variant"], f"{r['max_acceleration_rad_s2']:g} / {r['max_jerk_rad_s3']:g}", cell(r, "toppra"),
             cell(r, "ruckig"), cell(r, "kinopt")) for r in study.time_optimal]
    return render_report(__package__, "timing_time_optimal.md.j2", body=body, JERK_PER_ACC=JERK_PER_ACC,
                         TORQUE_RESERVE=TORQUE_RESERVE, DURATION_S=dev.DURATION_S)


def human_section(study: TimingStudy) -> str:
    """The optimal law beside minimum jerk: ∫jerk², peak jerk, time at half progress, effort, for both objectives."""
    if not study.human:
        return ""
    first = next(iter(study.human.values()))
    mj = first["minjerk"]
    rows = [("minimum jerk (Flash & Hogan)", mj["jerk_squared_integral_rad2_s5"], 1.0, mj["peak_jerk_rad_s3"],
             mj["time_at_half_progress_s"], "", "")]
    for obj, c in study.human.items():
        law = c["law"]
        rows.append((f"optimal, --objective {obj}", law["jerk_squared_integral_rad2_s5"], c["jerk_squared_ratio"],
                     law["peak_jerk_rad_s3"], law["time_at_half_progress_s"], c["effort_N2m2s"],
                     f"{100 * c['z4_share_on_jerk_bound']:.0f} %"))
    return render_report(__package__, "timing_human.md.j2", rows=rows, jerk_limit=first["jerk_limit_rad_s3"],
                         FIGURE_MOTION=FIGURE_MOTION, DURATION_S=dev.DURATION_S)


def recorded_section(study: TimingStudy) -> str:
    """The sizing of the generated recorded-style drinking motion."""
    if study.recorded is None:
        return ""
    return render_report(__package__, "timing_recorded.md.j2", p=study.recorded, rec=study.recording,
                         binding=_binding_text(study.recorded))


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study: TimingStudy, report_dir: Path) -> Path:
    """The report folder from a computed study (exo_opt.studies: run = write(compute()))."""
    from ...plots import check_figures

    return write_report(report_dir, readme(study), results_json(study), check_figures(figures(study)))
