"""Study `glowinski`: joint torques of the 9-DOF arm exoskeleton (001_ab6dbec3f0a6a0d3.txt, Sect. 3).

Runs the three motion variants with and without the exoskeleton, compares the peaks with the
paper's figures (verdicts of exo_opt.studies.compare), draws Fig. 9-11 style figures, times
variant 1 four ways, sweeps a population, and appends the drive sizing of Sect. 2.7
(.sizing_study). Everything runs through the packaged design file glowinski9.toml and the
generic pipeline (exo_opt.pipeline). `compute()` returns a `GlowinskiStudy` (numbers); `readme`,
`results_json` and `figures` write it: the words are Jinja2 templates in templates/ (readme.md.j2; the
verdicts' reasons and summaries are the macros of reasons.md.j2), the tables it shares with the design
report come from exo_opt.report_blocks; `run` writes the study's report folder.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import model as dev
from . import sizing_study
from .sizing_study import DESIGN_NAME, SizingStudy, compute_caps, compute_global
from . import DEVICE
from ...studies.runner import part
from ...studies.compare import Comparison, Verdict, comparison_json

STUDY = next(n for n, target in DEVICE.studies.items() if target == f"{__name__}:run")  # this study's name

DEG = np.pi / 180
SAMPLES = 401
# The paper's figures are 2-3 significant digits read off its plots of its own model; ours puts the CoMs at
# mid-length (assumption 3) and the actuators where the paper says nothing (assumption 7): 5 % is what
# those assumptions allow (the arm-alone shoulder peak, 12.44 against 12.5 N·m, is within 0.5 %).
TOL_REL = 0.05

# Sect. 3 of the seed, as printed: (variant, joint axis, quantity, exo?, value N·m, where in the text)
PAPER_FIGURES = [
    ("variant1", "z4", "peak", False, 12.5, "'maximum torque in shoulder joint z4 (without exoskeleton) was 12.5 N m'"),
    ("variant1", "z4", "peak", True, 21.3, "'the torque increased to 21.3 N m'"),
    ("variant1", "z5", "peak", False, 3.0, "'z5 torque increased from 3 to 5.3 N m'"),
    ("variant1", "z5", "peak", True, 5.3, "same sentence"),
    ("variant2", "z4", "peak", False, 15.0, "'maximum torque 15 N m was in shoulder joint z4 during flexion'"),
    ("variant2", "z5", "at B", False, 8.5, "'in elbow z5, it was about 8.5 N m in position B'"),
    ("variant2", "z3", "at A", True, 5.3, "'for shoulder joint z3 the initial torque in A position was about 5.3 N m'"),
    ("variant2", "z4", "peak", True, 11.9, "'maximum torque in shoulder joint z4 was 11.9 N m'"),
    ("variant2", "z5", "at B", True, 2.2, "'elbow joint z5 2.2 N m in B position'"),
    ("variant3", "z4", "exo - arm at A", None, -0.13, "'difference in torque in A position for shoulder joint z4 is -0.13 N m'"),
    ("variant3", "z5", "exo - arm at A", None, -0.16, "'and for elbow joint z5 -0.16 N m'"),
    ("variant3", "z4", "at B", True, 11.9, "'z4 must produce torque 11.9 N m to achieve B position'"),
    ("variant3", "z4", "exo - arm at B", None, 5.0, "'which is higher 5.0 N m than the alone arm'"),
]


def our_value(series: dict, motion: str, axis: str, quantity: str, exo) -> float:
    """The quantity of PAPER_FIGURES computed from our torque series (signed where the paper is signed)."""
    k = dev.JOINT_NAMES.index(dev.JOINT_OF_AXIS[axis])
    if exo is None:
        arm, ex = series[(motion, False)].tau[:, k], series[(motion, True)].tau[:, k]
        idx = 0 if quantity.endswith("at A") else -1
        # "difference" = |exo| - |arm| with the sign of the exo torque's change, as the paper's reading
        return float(abs(ex[idx]) - abs(arm[idx])) if idx == -1 else float(ex[idx] - arm[idx])
    tau = series[(motion, exo)].tau[:, k]
    if quantity == "peak":
        return float(np.max(np.abs(tau)))
    return float(abs(tau[0] if quantity == "at A" else tau[-1]))


# The paper's seated arm has the drives somewhere it does not say (assumption 7). A figure of ours that these
# assumed offsets carry for the most part checks our assumption, not the paper: such a row is never counted as
# agreement, whatever its deviation.
SITE_SHARE = 0.5


@dataclass(frozen=True)
class SiteShare:
    """How much of one of our figures the drives' assumed offsets (assumption 7) carry, in N·m."""

    centred: float  # our figure with every drive centred on its joint (its CoM at the joint, offset 0)
    by_drive: dict  # actuator label -> N·m of our figure it carries at its offset (endpoint figures; {} for peaks)

    def share(self, ours: float) -> float:
        """Fraction of `ours` the offsets carry (0 for a zero figure)."""
        return 0.0 if ours == 0.0 else (ours - self.centred) / ours


@dataclass(frozen=True)
class Facts:
    """Computed numbers the verdicts' reasons quote (N·m and ratios)."""

    static_elbow_max_Nm: float  # arm alone, mid-length CoMs, forearm and hand horizontal (variant 1's B): no pose gives more
    static_elbow_winter_Nm: float  # the same with Winter's CoM fractions
    static_elbow_bound_Nm: float  # the same with every CoM at its segment's distal end: no CoM in the segments gives more
    peak_elbow_winter_Nm: float  # variant 1, arm alone, peak z5 with Winter's CoM fractions
    peak_shoulder_winter_Nm: float  # variant 1, arm alone, peak z4 with Winter's CoM fractions
    elbow_ratio_ours: float  # variant 1, peak z5 with / without the exoskeleton
    elbow_ratio_paper: float
    sites: dict  # (motion, axis, quantity, exo) of PAPER_FIGURES -> SiteShare (rows with the exoskeleton)


def _com_overrides(fraction_from_proximal: dict) -> dict:
    """Part overrides (exo_opt.pipeline.apply_part_overrides) putting each arm segment's CoM at the given
    fraction of its length from its proximal joint (0: at the proximal joint, 1: at the distal one)."""
    return {seg: {"com_m": [float(x) for x in axis * L * (1.0 - fraction_from_proximal[seg])]}
            for seg, (_, axis, L) in dev._segment_layout().items()}


def _static_at(design, q: np.ndarray, overrides: dict, exo: bool = False) -> np.ndarray:
    from ...pipeline import apply_part_overrides, static_torques

    plant = design.plant(exo)
    context = plant.new_context()
    apply_part_overrides(plant.plant, context, overrides)
    return static_torques(design, np.atleast_2d(q), exo, context)


def site_shares(series: dict, design) -> dict:
    """SiteShare of every PAPER_FIGURES row with the exoskeleton: the rows recomputed with the drives centred
    on their joints (all at once; and one drive at a time at the motion's end poses, which are at rest)."""
    from types import SimpleNamespace

    from ...pipeline import endpoints

    centred = {a.drive_body: {"com_m": [0.0, 0.0, 0.0]} for a in design.actuators}
    series_c = {**series, **{(m.name, True): dev.torques_for_motion(m.name, True, samples=SAMPLES, overrides=centred)
                             for m in design.motions}}
    one_off = {}  # (motion, label) -> end-pose torques (A, B) with that drive centred

    def ends(motion: str, a) -> SimpleNamespace:
        if (motion, a.label) not in one_off:
            q_a, q_b = endpoints(design.plant(True), design.motion(motion))
            tau = _static_at(design, np.array([q_a, q_b]), {a.drive_body: centred[a.drive_body]}, exo=True)
            one_off[(motion, a.label)] = SimpleNamespace(tau=tau)  # our_value reads .tau[0] and .tau[-1] only
        return one_off[(motion, a.label)]

    out = {}
    for motion, axis, quantity, exo, _, _ in PAPER_FIGURES:
        if exo is False:
            continue
        ours = our_value(series, motion, axis, quantity, exo)
        by_drive = {} if quantity == "peak" else {
            a.label: ours - our_value({**series, (motion, True): ends(motion, a)}, motion, axis, quantity, exo)
            for a in design.actuators}
        out[(motion, axis, quantity, exo)] = SiteShare(our_value(series_c, motion, axis, quantity, exo), by_drive)
    return out


def _facts(series: dict, design) -> Facts:
    from ...anthropometry import WINTER_COM_FRACTION
    from ...pipeline import endpoints, static_torques

    k4, k5 = (dev.JOINT_NAMES.index(dev.JOINT_OF_AXIS[a]) for a in ("z4", "z5"))
    _, q_b = endpoints(design.plant(False), design.motion("variant1"))
    winter = _com_overrides(WINTER_COM_FRACTION)
    static = float(abs(static_torques(design, q_b[None, :], exo=False)[0, k5]))
    static_winter = float(abs(_static_at(design, q_b, winter)[0, k5]))
    bound = float(abs(_static_at(design, q_b, _com_overrides({s: 1.0 for s in dev.SEGMENTS}))[0, k5]))
    arm_winter = dev.torques_for_motion("variant1", exo=False, samples=SAMPLES, overrides=winter)
    arm, exo = series[("variant1", False)], series[("variant1", True)]
    paper = {(m, a, q, e): v for m, a, q, e, v, _ in PAPER_FIGURES}
    return Facts(static, static_winter, bound, float(arm_winter.peak_abs_tau[k5]), float(arm_winter.peak_abs_tau[k4]),
                 float(exo.peak_abs_tau[k5] / arm.peak_abs_tau[k5]),
                 paper[("variant1", "z5", "peak", True)] / paper[("variant1", "z5", "peak", False)],
                 site_shares(series, design))


# Variant 2's figures that its own text contradicts (see the reason): the arm-alone z4 and z5 and the same with
# the exoskeleton. Its z3 at A (with the exoskeleton only) is not among them and gets its own verdict.
VARIANT2_CONTRADICTED = {("z4", "peak"), ("z5", "at B")}


def _words(sentence: str, **values) -> str:
    """One sentence of the study's prose (a macro of templates/reasons.md.j2) filled from computed numbers."""
    return sizing_study.words("reasons.md.j2", sentence, **values)


def _site_verdict(paper: float, ours: float, site: SiteShare):
    """A row our assumed drive offsets carry: NOT_REPRODUCIBLE if it lies within tolerance (the agreement is our
    choice of site), else DEVIATES_EXPLAINED; the reason says which drives carry how much, and what would fit."""
    carried = sorted(((lab, v) for lab, v in site.by_drive.items() if abs(v) >= 5e-4), key=lambda x: -abs(x[1]))
    drives = [{"label": lab, "Nm": v, "kg": dev.ACTUATORS[lab][1], "m": abs(dev.ACTUATOR_SITES[lab][1]),
               "words": dev.ACTUATOR_SITE_WORDS[lab]} for lab, v in carried]
    common = {"share": site.share(ours), "drives": drives, "centred": site.centred}
    if abs(ours - paper) <= TOL_REL * abs(paper):
        return Verdict.NOT_REPRODUCIBLE, _words("site", case="agrees", **common)
    if np.sign(ours) != np.sign(paper):
        return Verdict.DEVIATES_EXPLAINED, _words("site", case="sign", opposite=2 * site.centred - ours, **common)
    if not carried:  # carried by several drives' small shares only: no single site to name
        return Verdict.DEVIATES_EXPLAINED, _words("site", case="", **common)
    lab, v = carried[0]
    offset = abs(dev.ACTUATOR_SITES[lab][1])
    need = offset * (1.0 + (abs(paper) - abs(ours)) / abs(v))  # a drive's moment is linear in its offset
    return Verdict.DEVIATES_EXPLAINED, _words("site", case="need", paper=paper, lab=lab, need=need, offset=offset,
                                              **common)


def _verdict_and_reason(motion: str, axis: str, quantity: str, exo, paper: float, ours: float, f: Facts):
    """The verdict of one PAPER_FIGURES row: within TOL_REL, else the cause we found (or none)."""
    if motion == "variant2" and (axis, quantity) in VARIANT2_CONTRADICTED:
        return Verdict.NOT_REPRODUCIBLE, _words("contradicted", f=f)
    site = f.sites.get((motion, axis, quantity, exo))
    if site is not None and site.share(ours) >= SITE_SHARE:
        return _site_verdict(paper, ours, site)
    if abs(ours - paper) <= TOL_REL * abs(paper):
        return Verdict.WITHIN_TOLERANCE, _words("within", tol=TOL_REL)
    if motion == "variant1" and axis == "z5":
        if exo is False:
            z4_paper = next(v for m, a, q, e, v, _ in PAPER_FIGURES if (m, a, q, e) == ("variant1", "z4", "peak", False))
            return Verdict.DEVIATES_EXPLAINED, _words(
                "elbow_com", f=f, ours=ours, paper=paper, printed=0.5,  # half a unit of the paper's one printed digit
                z4_paper=z4_paper, z4_off=abs(f.peak_shoulder_winter_Nm - z4_paper) / z4_paper, tol=TOL_REL)
        return Verdict.DEVIATES_EXPLAINED, _words("elbow_ratio", f=f)
    if motion == "variant3" and np.sign(ours) != np.sign(paper):
        return Verdict.DEVIATES, _words("opposite_sign")
    if motion == "variant3":
        return Verdict.DEVIATES, _words("circular")
    return Verdict.DEVIATES, ""


def paper_comparisons(series: dict, facts: Facts) -> tuple[Comparison, ...]:
    rows = []
    for motion, axis, quantity, exo, paper, quote in PAPER_FIGURES:
        ours = our_value(series, motion, axis, quantity, exo)
        verdict, reason = _verdict_and_reason(motion, axis, quantity, exo, paper, ours, facts)
        case = "difference" if exo is None else ("with exo" if exo else "arm alone")
        rows.append(Comparison(quantity, paper, ours, verdict, reason, quote,
                               labels={"motion": motion, "axis": axis, "case": case}))
    return tuple(rows)


def summaries(rows: tuple[Comparison, ...], facts: Facts) -> dict[str, str]:
    """One sentence per motion, from the comparison rows."""
    def dev_of(motion, axis, quantity, case):
        r = next(r for r in rows if (r.labels["motion"], r.labels["axis"], r.quantity, r.labels["case"]) == (motion, axis, quantity, case))
        return r.deviation_pct

    at_a = [r for r in rows if r.labels["motion"] == "variant3" and r.quantity == "exo - arm at A"]
    carried = [facts.sites[("variant3", r.labels["axis"], r.quantity, None)].share(r.ours) for r in at_a]
    arm_at_b = {r.quantity: r for r in rows if r.labels["motion"] == "variant3" and r.labels["axis"] == "z4"}
    implied = arm_at_b["at B"].seed - arm_at_b["exo - arm at B"].seed  # the arm alone at B the text implies
    ours_arm = arm_at_b["at B"].ours - arm_at_b["exo - arm at B"].ours
    return {
        "variant1": _words("variant1", f=facts, z4=[abs(dev_of("variant1", "z4", "peak", c)) for c in ("arm alone", "with exo")],
                           z5=[dev_of("variant1", "z5", "peak", c) for c in ("arm alone", "with exo")]),
        "variant2": _words("variant2", f=facts),
        "variant3": _words("variant3", b_exo=dev_of("variant3", "z4", "at B", "with exo"),
                           arm_off=100 * (ours_arm - implied) / implied, implied=implied,
                           ours_at_a=[r.ours for r in at_a], paper_at_a=[r.seed for r in at_a],
                           lo=round(100 * min(carried)), hi=round(100 * max(carried)),
                           opposite=bool(np.sign(at_a[0].ours) != np.sign(at_a[1].ours)
                                         and np.sign(at_a[0].seed) == np.sign(at_a[1].seed))),
    }


def comparisons(series: dict, design) -> tuple[tuple[Comparison, ...], Facts]:
    """The PAPER_FIGURES rows with their verdicts, and the facts their reasons quote."""
    facts = _facts(series, design)
    return paper_comparisons(series, facts), facts


@dataclass(frozen=True)
class GlowinskiStudy:
    """Everything reports/glowinski shows."""

    design: object  # exo_opt.design.Design
    series: dict  # (motion, exo) -> TorqueSeries
    paths: dict  # motion -> {"elbow" | "wrist" | "hand tip": (N, 3) m, "A" | "B": (4, 3) m} for the figures
    comparisons: tuple[Comparison, ...]
    summaries: dict[str, str]
    timing: dict  # case label -> TorqueSeries (variant 1, with the exoskeleton) and the limits used
    population: dict  # exo_opt.sweeps.population.population_sweep output + the grid
    sizing: SizingStudy
    springs: dict | None = None  # the "Parallel springs" section (springs_study.compute)


def _paths(q: np.ndarray) -> dict:
    """Elbow, wrist and hand-tip paths and the arm at A and B, from the DH forward kinematics."""
    out = {label: np.array([dev.forward_kinematics(x)[idx][:3, 3] for x in q[::8]])
           for idx, label in ((5, "elbow"), (7, "wrist"), (9, "hand tip"))}
    for key, x in (("A", q[0]), ("B", q[-1])):
        out[key] = np.array([dev.forward_kinematics(x)[i][:3, 3] for i in (4, 5, 7, 9)])
    return out


# exo_opt.studies.runner runs these zero-argument functions in parallel processes and passes their results
# to compute(parts); `compute()` alone computes them in turn.
PARTS = ("sizing_global_part", "sizing_caps_part", "springs_part", "springs_cap100_part", "springs_cap50_part")


def sizing_global_part() -> dict:
    return compute_global()


def sizing_caps_part() -> dict:
    return compute_caps()


# the spring co-design's gear-ratio caps are independent cases: one part each, so two workers share them
def springs_part() -> dict:
    from . import springs_study

    return springs_study.compute(caps=(None,))


def springs_cap100_part() -> dict:
    from . import springs_study

    return springs_study.compute(caps=(100,))


def springs_cap50_part() -> dict:
    from . import springs_study

    return springs_study.compute(caps=(50,))


def _springs(parts: dict | None) -> dict:
    """The "Parallel springs" section's computation (springs_study.compute) from its three parts."""
    from . import springs_study

    return springs_study.merge(part(parts, f) for f in (springs_part, springs_cap100_part, springs_cap50_part))


def compute(parts: dict | None = None) -> GlowinskiStudy:
    """Every glowinski9 computation; parts: results of the PARTS functions computed elsewhere (by name)."""
    design = dev.design()
    series = {(m.name, exo): dev.torques_for_motion(m.name, exo=exo, samples=SAMPLES)
              for m in design.motions for exo in (False, True)}
    rows, facts = comparisons(series, design)
    return GlowinskiStudy(design, series, {m.name: _paths(series[(m.name, True)].q) for m in design.motions}, rows,
                          summaries(rows, facts), timing_cases(), population(),
                          sizing_study.compute(global_part=part(parts, sizing_global_part),
                                               caps_part=part(parts, sizing_caps_part)),
                          springs=_springs(parts))


def results_json(study: GlowinskiStudy, sizing_results: dict) -> dict:
    """results.json; sizing_results: the sizing section's (sizing_study.write)."""
    results = {"seed": dev.SEED, "samples": SAMPLES, "duration_s": dev.DURATION_S, "joints": list(dev.JOINT_NAMES),
               "motions": {}}
    for m in study.design.motions:
        arm, exo = study.series[(m.name, False)], study.series[(m.name, True)]
        results["motions"][m.name] = {
            "description": m.description, "source": m.source, "start_deg": m.start_deg, "end_deg": m.end_deg,
            "peak_velocity_deg_s": arm.by_joint(np.max(np.abs(arm.v), axis=0) / DEG),
            "arm": {"peak_abs_tau_Nm": arm.by_joint(arm.peak_abs_tau), "rms_tau_Nm": arm.by_joint(arm.rms_tau),
                    "peak_abs_power_W": arm.by_joint(arm.peak_abs_power)},
            "exo": {"peak_abs_tau_Nm": exo.by_joint(exo.peak_abs_tau), "rms_tau_Nm": exo.by_joint(exo.rms_tau),
                    "peak_abs_power_W": exo.by_joint(exo.peak_abs_power)},
            "summary": study.summaries[m.name],
        }
    results["paper_comparison"] = comparison_json(study.comparisons)
    results["timing_comparison"] = timing_json(study.timing)
    results["population"] = study.population["sweep"]
    results["sizing"] = sizing_results
    return _without_wall_times(results)


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study, report_dir: Path) -> Path:
    """The report folder from a computed study (exo_opt.studies: run = write(compute()))."""
    from ...studies.playback_section import write_with_playback
    from . import scene

    from . import springs_study

    sizing_md, sizing_results, sizing_figs = sizing_study.write(study.sizing)  # the section's three parts, once
    springs_md, springs_results, springs_figs = springs_study.write(study.springs or springs_study.compute())
    results = {**results_json(study, sizing_results), "parallel_springs": springs_results}
    return write_with_playback(report_dir, readme(study, sizing_md + "\n\n" + springs_md), results,
                               {**figures(study), **sizing_figs, **springs_figs}, scene)


def _without_wall_times(obj):
    """The results minus run-time measurements ("seconds"), so a re-run reproduces results.json."""
    if isinstance(obj, dict):
        return {k: _without_wall_times(v) for k, v in obj.items() if k != "seconds"}
    if isinstance(obj, list):
        return [_without_wall_times(v) for v in obj]
    return obj


# ---------------------------------------------------------------- timing laws (variant 1)

TIMING_MOTION = "variant1"


def timing_cases() -> dict:
    """Variant 1 timed five ways: the paper's cosine, toppra and ruckig at the cosine's own peaks, toppra
    under the paper's drive torques (the fastest motion its kits allow), and minimum effort."""
    from ...motion.timing import Timing
    from .sizing_study import PAPER_CHOICE

    dq = np.pi / 2  # both moving joints travel 90 deg
    T = dev.DURATION_S
    v_pk, a_pk = 2 * dq / T, 2 * np.pi * dq / T**2  # the cosine profile's peaks
    j_pk = a_pk * 2 * np.pi / T
    kit_limits = tuple(PAPER_CHOICE[dev.AXIS_OF_JOINT[j]][2] for j in dev.JOINT_NAMES)
    cases = [
        ("cosine, 2 s (paper)", Timing("cosine")),
        ("toppra, cosine's peak v and a", Timing("toppra", v_pk, a_pk)),
        ("ruckig, cosine's peak v, a and jerk", Timing("ruckig", v_pk, a_pk, j_pk)),
        ("toppra, 3 rad/s cap + paper kit torques", Timing("toppra", 3.0, 500.0, torque_limits=kit_limits)),
        ("minimum effort ∫τ² dt, 2 s (Drake + SNOPT)", Timing("optimal")),
    ]
    return {"peaks": (v_pk, a_pk, j_pk),
            "series": {label: dev.torques_for_motion(TIMING_MOTION, True, timing=timing, samples=SAMPLES)
                       for label, timing in cases}}


def _timing_rows(timing: dict) -> list[dict]:
    k4, k5 = dev.JOINT_NAMES.index("z4_shoulder_flexion"), dev.JOINT_NAMES.index("z5_elbow_flexion")
    rows = []
    for label, ts in timing["series"].items():
        rows.append({"case": label, "duration_s": ts.t[-1], "peak_velocity_rad_s": np.max(np.abs(ts.v)),
                     "peak_acceleration_rad_s2": np.max(np.abs(ts.a)), "peak_tau_z4_Nm": ts.peak_abs_tau[k4],
                     "peak_tau_z5_Nm": ts.peak_abs_tau[k5], "peak_power_z4_W": ts.peak_abs_power[k4],
                     "effort_N2m2s": float(np.trapezoid(np.sum(ts.tau**2, axis=1), ts.t))})
    return rows


def timing_json(timing: dict) -> list[dict]:
    return _timing_rows(timing)


# ---------------------------------------------------------------- population (variant 1)

POPULATION_MASSES_KG = np.linspace(50, 110, 7)
POPULATION_HEIGHTS_M = np.linspace(1.55, 1.95, 5)
POPULATION_JOINTS = ("z4_shoulder_flexion", "z5_elbow_flexion")


def population() -> dict:
    """Variant-1 peaks over a population: Table 4 scaled by body mass and height (Winter's fractions)."""
    from ...sweeps.population import population_sweep

    masses, heights = POPULATION_MASSES_KG, POPULATION_HEIGHTS_M
    out = population_sweep(dev.design(), masses, heights, "variant1", True, 201, backend="serial")
    grid = {j: np.array([c["peak_abs_tau_Nm"][j] for c in out["cases"]]).reshape(len(masses), len(heights))
            for j in POPULATION_JOINTS}
    return {"sweep": out, "masses_kg": masses, "heights_m": heights, "grid": grid}


# ---------------------------------------------------------------- figures


def variant_figure(motion, arm, exo, paths):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 8.5))
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    for label in ("elbow", "wrist", "hand tip"):
        path = paths[label]
        ax3.plot(path[:, 0], path[:, 1], path[:, 2], label=label)
    for key, style in (("A", "k--"), ("B", "k-")):
        pts = paths[key]
        ax3.plot(pts[:, 0], pts[:, 1], pts[:, 2], style, lw=2)
    for lim in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        lim(-0.8, 0.8)
    ax3.set_box_aspect((1, 1, 1))
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):  # three ticks a side: 3-D tick labels never collide
        axis.set_ticks([-0.5, 0.0, 0.5])
    ax3.tick_params(labelsize=7)
    ax3.set_xlabel("x fwd (m)"), ax3.set_ylabel("y left (m)"), ax3.set_zlabel("z up (m)")
    ax3.set_title("(a) arm at A (dashed), B (solid); paths")
    ax3.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    moving = [k for k in range(len(dev.JOINT_NAMES)) if np.ptp(exo.q[:, k]) > 0]
    ax = fig.add_subplot(2, 2, 2)
    every = max(1, len(exo.t) // 10)
    for n, k in enumerate(moving):  # a marker per joint, offset: curves that coincide (equal moves) stay visible
        mark = dict(marker="os^Dv"[n % 5], markevery=(n * every // max(len(moving), 1), every), ms=4)
        ax.plot(exo.t, exo.q[:, k] / DEG, "-", color=f"C{n}", label=f"{dev.MOVING[k].axis} angle (deg)", **mark)
        ax.plot(exo.t, exo.v[:, k] / DEG, "--", color=f"C{n}", mfc="none", label=f"{dev.MOVING[k].axis} velocity (deg/s)",
                **mark)
    ax.set_xlabel("t (s)"), ax.set_ylabel("angle (deg, solid), velocity (deg/s, dashed)")
    ax.set_title("(b) joint angles and velocities"), ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for pos, series, title in ((3, arm, "(c) torques without exoskeleton"), (4, exo, "(d) torques with exoskeleton")):
        ax = fig.add_subplot(2, 2, pos)
        for k, name in enumerate(dev.JOINT_NAMES):  # line styles cycle: curves that overlap (near 0) stay visible
            ax.plot(series.t, series.tau[:, k], ("-", "--", "-.", ":")[k % 4], label=dev.MOVING[k].axis)
        ax.set_xlabel("t (s)"), ax.set_ylabel("torque (N·m)"), ax.set_title(title), ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"{motion.name}: {motion.description}", fontsize=10)
    fig.tight_layout()
    return fig


def timing_figure(timing: dict):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    k4 = dev.JOINT_NAMES.index("z4_shoulder_flexion")
    for label, ts in timing["series"].items():
        ax[0].plot(ts.t, ts.tau[:, k4], label=label)
        ax[1].plot(ts.t, ts.v[:, k4], label=label)
    ax[0].set_xlabel("t (s)"), ax[0].set_ylabel("z4 torque with exo (N·m)"), ax[0].grid(alpha=0.3)
    ax[1].set_xlabel("t (s)"), ax[1].set_ylabel("z4 velocity (rad/s)"), ax[1].grid(alpha=0.3)
    ax[0].legend(fontsize=7), fig.suptitle("variant 1 under four timing laws", fontsize=10), fig.tight_layout()
    return fig


def population_figure(pop: dict):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, (joint, g) in zip(axes, pop["grid"].items()):
        cs = ax.contourf(pop["heights_m"], pop["masses_kg"], g, levels=12)
        fig.colorbar(cs, ax=ax, label="peak |τ| with exo (N·m)")
        ax.plot(dev.REFERENCE_HEIGHT_M, dev.REFERENCE_BODY_MASS_KG, "r*", ms=12, label="Table 4 subject")
        ax.set_xlabel("height (m)"), ax.set_ylabel("body mass (kg)"), ax.set_title(f"{dev.AXIS_OF_JOINT[joint]}, variant 1")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figures(study: GlowinskiStudy) -> dict:
    figs = {f"{m.name}_fig": variant_figure(m, study.series[(m.name, False)], study.series[(m.name, True)],
                                            study.paths[m.name]) for m in study.design.motions}
    figs["timing"] = timing_figure(study.timing)
    figs["population"] = population_figure(study.population)
    return figs


# ---------------------------------------------------------------- README


def _angles(d: dict) -> str:
    return ", ".join(f"{dev.AXIS_OF_JOINT[k]} {v:g}" for k, v in d.items()) or "all 0"


def _optimum_text(timing: dict) -> str:
    """How the minimum-effort motion departs from the straight path, computed from its samples."""
    from ...motion.compare import describe_motion

    ts = next(ts for label, ts in timing["series"].items() if label.startswith("minimum effort"))
    return describe_motion(ts.t, ts.q, ts.joints, [dev.AXIS_OF_JOINT[j] for j in ts.joints])


def _timing_values(timing: dict) -> dict:
    """The timing section's numbers: the cosine's peaks, one row per timing law, the optimum's description."""
    v_pk, a_pk, j_pk = timing["peaks"]
    rows = [(r["case"], r["duration_s"], r["peak_velocity_rad_s"], r["peak_acceleration_rad_s2"], r["peak_tau_z4_Nm"],
             r["peak_tau_z5_Nm"], r["peak_power_z4_W"], r["effort_N2m2s"]) for r in _timing_rows(timing)]
    return {"v_pk": v_pk, "a_pk": a_pk, "j_pk": j_pk, "rows": rows, "optimum": _optimum_text(timing)}


def _population_values(pop: dict) -> dict:
    """The population section's numbers (the z4 peaks over the grid against the paper's shoulder kit)."""
    from .sizing_study import PAPER_CHOICE

    z4, kit = pop["grid"]["z4_shoulder_flexion"], PAPER_CHOICE["z4"][2]
    return {"body_mass_kg": dev.REFERENCE_BODY_MASS_KG, "height_m": dev.REFERENCE_HEIGHT_M,
            "cases": len(pop["sweep"]["cases"]), "masses": pop["masses_kg"], "heights": pop["heights_m"],
            "z4_min": z4.min(), "z4_max": z4.max(), "kit_Nm": kit, "covered": int(np.sum(z4 <= kit)), "subjects": z4.size}


def peak_table(study: GlowinskiStudy) -> str:
    """Peak and RMS torques per motion and joint, arm alone and with the exoskeleton (exo_opt.report_blocks)."""
    from ...report_blocks import md_table, torque_label, torque_table

    cols = {}
    for m in study.design.motions:
        arm, exo = study.series[(m.name, False)], study.series[(m.name, True)]
        cols[m.name] = {torque_label("peak_abs_tau", "arm"): arm.by_joint(arm.peak_abs_tau),
                        torque_label("peak_abs_tau", "exo"): exo.by_joint(exo.peak_abs_tau),
                        torque_label("rms_tau", "arm"): arm.by_joint(arm.rms_tau),
                        torque_label("rms_tau", "exo"): exo.by_joint(exo.rms_tau),
                        torque_label("peak_abs_power", "exo"): exo.by_joint(exo.peak_abs_power)}
    return md_table(*torque_table(cols, 2))


def readme(study: GlowinskiStudy, sizing_md: str) -> str:
    """README.md; sizing_md: the sizing and springs sections' markdown (sizing_study.write, springs_study.write)."""
    from ...report_blocks import md_table
    from ...studies import compare
    from ...templating import render

    motions = {m.name: m for m in study.design.motions}
    return render(__package__, "readme.md.j2", study_name=STUDY, design_name=DESIGN_NAME, seed=dev.SEED,
                  duration_s=dev.DURATION_S, samples=SAMPLES, tol_rel=TOL_REL, site_share=SITE_SHARE,
                  motion_rows=[(n, _angles(m.start_deg), _angles(m.end_deg), m.source) for n, m in motions.items()],
                  compare=compare, comparisons=study.comparisons, summaries=study.summaries,
                  peak_table=peak_table(study), figure_names=", ".join(f"`{n}_fig.png`" for n in motions),
                  t=_timing_values(study.timing), p=_population_values(study.population), sizing_md=sizing_md,
                  md_table=md_table, assumptions=_assumptions())


def _assumptions() -> str:
    """The model's numbered assumptions, as every study lists them (compare.assumptions_markdown, whose list is
    exo_opt.report_blocks.bullets like the design report's)."""
    from ...studies.compare import assumptions_markdown

    return assumptions_markdown(dev.__doc__, f"exo_opt/devices/{DESIGN_NAME}/model.py")
