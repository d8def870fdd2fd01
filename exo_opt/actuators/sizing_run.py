"""`size` as one engine function: every option declared once (`OPTIONS`), `size_design` runs it, `size_json` is its
JSON. `exo-opt size` parses its options into these names and calls `size_design`; `exo_opt.size` is the same
function with the same keywords (issue 23 items 1 and 4).

Drive options (drive.ASSUMPTIONS, drive.CONSTRAINTS) and the joints' requirements (requirements.QUANTITIES)
apply to every joint (`max_ratio=150`), to named joints (`{"z4": 100, "z8": 300}`, actuator labels or joint
names, each once) or both (`{"*": 150, "z8": 300}`: 150 except at z8). Refusals name the quantities
(errors.InputError), which the CLI turns into its flags (errors.cli_flags).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Mapping

from ..errors import InputError
from ..motion.profiles import MAX_SAMPLES, MIN_SAMPLES
from ..motion.timing import OPTIONS as TIMING
from ..quantities import Quantity
from .drive import AMBIENT, ASSUMPTIONS, CONSTRAINTS, DEFAULT_PEAK_CURRENT_MULTIPLE, check_winding_above_ambient
from .requirements import BY_NAME as REQUIREMENT, QUANTITIES as REQUIREMENTS

_Q = Quantity
OPTIONS: tuple[Quantity, ...] = (
    _Q("motions", "list", "comma-separated motions of the design every drive must satisfy (default: all of them)"),
    _Q("motion_file", "list", "a motion file (JSON or TOML, keys of a [[motions]] table); repeat for several"),
    _Q("session", "list", "size for the design's [[sessions]] NAME[,NAME] instead of single motions: peak over every "
       "sample, RMS over one period of each (exo_opt/actuators/session.py)"),
    _Q("catalog", "path", "a catalog TOML file, or FILE,FILE merged ('packaged' = the packaged catalog, e.g. "
       "packaged,my_drives.toml); default: the design's [catalog] files, else the packaged one"),
    _Q("mode", "str", "sequential: the paper's distal-to-proximal procedure; global: least total mass",
       default="sequential", choices=("sequential", "global")),
    _Q("top", "int", "list the N best candidates per joint", default=1, lo=1, hi=1000, unit="candidates"),
    AMBIENT,
    _Q("samples", "int", "samples per motion", default=401, lo=MIN_SAMPLES, hi=MAX_SAMPLES, unit="samples"),
    _Q("allow_unverified", "bool", "also select drives whose missing datasheet fields leave a check unverified, and "
       "list those checks (default: every check of a selected drive is made). With the packaged catalog drives of "
       "unknown mass or torque rating stay excluded; with --catalog FILE they are kept"),
    _Q("strict", "bool", "the default (every check made); kept for old scripts"),
    _Q("paper_kits", "bool", "select among the paper's three combined kits (Sect. 2.7) instead of datasheet drives "
       "(peak check only: the paper gives each kit's mass and maximum torque)"),
    _Q("manufacturer", "list", "motor makers allowed: M[,M] for every joint, z4=M+M per joint (e.g. Maxon,Faulhaber)",
       per_joint=True),
    *ASSUMPTIONS, *CONSTRAINTS, *REQUIREMENTS,
    _Q("no_requirements", "bool", "ignore the design's [requirements] (size for the listed motions alone)"),
    *TIMING,
    _Q("fastest", "bool", "also the fastest motion the chosen drives can perform: toppra along the straight joint path "
       "under their torque–speed envelopes, max_vel_rad_s and max_acc_rad_s2 (needed), with every sizing check re-made "
       "along it (JSON key 'fastest')"),
    _Q("duration_max_s", help="required duration, s: the lightest drives found whose envelopes admit every motion in "
       "this time (the timing-sizing loop: start from timing cosine|minjerk|optimal at S s, then toppra under the "
       "drives' envelopes to a fixed point; needs max_acc_rad_s2; JSON key 'loop')", lo=TIMING[0].lo, hi=TIMING[0].hi,
       unit="s", flag="--duration-max"),
    _Q("springs", "str", "auto: choose parallel springs together with the drives, least total drive + spring mass "
       "(the design's [[springs]] within their bounds, else a zero-free-length spring at every actuated joint; "
       "exo_opt.actuators.cosize; JSON key 'springs')", choices=("auto",)),
    _Q("spring_catalog", "path", "a spring catalog TOML file whose rows join the packaged ones "
       "(exo_opt/springs/catalog.py)"),
    REQUIREMENT["spring_failure"],  # also a [requirements] key of the design
)
BY_NAME = {q.name: q for q in OPTIONS}


def sweep_options() -> tuple[Quantity, ...]:
    """The options a `size` sweep takes as parameters, one value for every joint: the per-joint numbers (drive
    options, requirements) and the requirement switches."""
    return tuple(q for q in OPTIONS if (q.per_joint and q.kind in ("float", "int"))
                 or q.name in ("hold_range", "backdrivable", "no_requirements"))
PER_JOINT = "globally (150), per joint (z4=100,z8=300) or both (150,z8=300)"


@dataclass(frozen=True)
class SizeRun:
    """One `size` run: the sizing and what the options added (None where not asked)."""

    design: Any
    motions: tuple
    result: Any  # exo_opt.actuators.sizing.SizingResult (partial: result.infeasible lists the failing joints)
    drive_sets: Any
    bases: tuple  # the torque bases the drives were sized for (the loop's final step's)
    options: Mapping[str, Any]  # every option, checked, defaults filled
    sessions: tuple | None = None
    unconstrained: Any = None  # total mass without the requirements (kg), a sentence, or None
    cosized: Any = None
    fastest: Any = None
    loop: Any = None
    kinematic: Any = None

    @property
    def feasible(self) -> bool:
        return not self.result.infeasible

    def __json__(self) -> dict:
        """The `exo-opt size --json` object (exo_opt.serialize.to_json: the one serialiser)."""
        return size_json(self)


def check_options(given: Mapping[str, Any]) -> dict[str, Any]:
    """Every option of `size`: the given values checked by their declarations, the others their defaults."""
    names = [q.name for q in OPTIONS]
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise TypeError(f"size() got unexpected keyword(s) {', '.join(unknown)}; it takes {', '.join(names)}")
    out = {}
    for q in OPTIONS:
        v = given.get(q.name)
        if v is None or (q.kind == "bool" and v is False):
            out[q.name] = False if q.kind == "bool" else q.default
        elif q.per_joint and isinstance(v, Mapping):
            out[q.name] = {str(k): q.check(x, f"{q.name} {k}") for k, x in v.items()}
        elif q.kind == "path" and not isinstance(v, (str, Path)):
            raise InputError(f"{q.name}: {v!r} is not a file path", q.name)
        elif q.kind == "list" and isinstance(v, (str, Path)):
            out[q.name] = (v,)
        else:
            out[q.name] = q.check(v)
    return out


def _per_joint(design, name: str, value) -> dict[str, Any]:
    """value or {key: value} -> {actuator label or '*': value}; keys labels or joint names, each joint once."""
    if not isinstance(value, Mapping):
        return {"*": value}
    keys = {a.joint: a.label for a in design.actuators} | {a.label: a.label for a in design.actuators}
    out: dict[str, Any] = {}
    for key, v in value.items():
        if key == "*":
            out["*"] = v
            continue
        if key not in keys:
            raise InputError(f"{name}: {key!r} is not an actuated joint of {design.name}; give a label "
                             f"({', '.join(a.label for a in design.actuators)}) or a joint name "
                             f"({', '.join(a.joint for a in design.actuators)})", name)
        if keys[key] in out:
            raise InputError(f"{name}: joint {keys[key]} is given twice; give each joint once", name)
        out[keys[key]] = v
    return out


def joint_options(design, o: Mapping[str, Any]) -> dict:
    """actuator label -> JointOptions from the checked options `o` (each joint's value, else the global one)."""
    from .drive import DriveAssumptions, DriveConstraints
    from .requirements import Requirements, design_requirements
    from .sizing import JointOptions

    given = {q.name: _per_joint(design, q.name, o[q.name]) for q in OPTIONS
             if q.per_joint and o[q.name] is not None}
    amps, mult = given.get("peak_current_A", {}), given.get("peak_current_multiple", {})
    both = sorted(k for k in amps if k in mult)
    if both:
        who = "every joint" if both == ["*"] else ", ".join(k for k in both if k != "*")
        raise InputError(f"give either peak_current_A or peak_current_multiple for {who}, not both",
                         "peak_current_A", "peak_current_multiple")
    for v in given.get("max_winding_C", {}).values():
        check_winding_above_ambient(v, o["ambient_C"])
    out = {}
    own = getattr(design, "drive", {}) or {}  # the design's [drive]: "*", then the joint's own; the options replace it
    for a in design.actuators:
        mine = {**own.get("*", {}), **own.get(a.label, {})}

        def pick(name, default=None):
            d = given.get(name, {})
            return d.get(a.label, d.get("*", mine.get(name, default)))

        winding = mine.get("max_winding_C")
        replaced = {a.label, "*"} & set(given.get("max_winding_C", {}))
        if not replaced and winding is not None and winding <= o["ambient_C"]:  # the file's, kept
            table = f"[drive.{a.label}]" if "max_winding_C" in own.get(a.label, {}) else "[drive]"
            raise InputError(f"design {design.name}: {table} max_winding_C = {winding:g} °C (joint {a.label}) is not "
                             f"above the ambient temperature (ambient_C = {o['ambient_C']:g} °C): no winding could "
                             "be cooled; raise it in the design file or lower ambient_C", "ambient_C")

        if a.label in amps or (a.label not in mult and "*" in amps):
            peak_a, multiple = amps.get(a.label, amps.get("*")), DEFAULT_PEAK_CURRENT_MULTIPLE
        elif mult:
            peak_a, multiple = None, mult.get(a.label, mult.get("*", DEFAULT_PEAK_CURRENT_MULTIPLE))
        elif {"peak_current_A", "peak_current_multiple"} <= set(mine):
            raise InputError(f"design {design.name}: its [drive] tables give both peak_current_A and "
                             f"peak_current_multiple for joint {a.label}; keep one of them in the design file")
        else:
            peak_a, multiple = mine.get("peak_current_A"), mine.get("peak_current_multiple",
                                                                     DEFAULT_PEAK_CURRENT_MULTIPLE)
        assumptions = DriveAssumptions(pick("max_winding_C"), peak_a, multiple, pick("supply_V"))
        constraints = DriveConstraints(*(pick(q.name) for q in CONSTRAINTS))
        req = {} if o["no_requirements"] or o["paper_kits"] else design_requirements(design, a.label)
        for q in REQUIREMENTS:
            if q.kind == "bool":
                req[q.name] = req.get(q.name, False) or o[q.name]
            elif pick(q.name) is not None:
                req[q.name] = pick(q.name)
        if req.get("min_speed_rad_s") == 0.0:
            req.pop("min_speed_rad_s")
        out[a.label] = JointOptions(assumptions, constraints, tuple(pick("manufacturer", ())), Requirements(**req))
    return out


def _timing(o: Mapping[str, Any], motion):
    """The Timing the options ask for (None: the motion's own timing, else the cosine law)."""
    from ..motion.timing import overlay

    limits = (o["max_vel_rad_s"], o["max_acc_rad_s2"], o["max_jerk_rad_s3"], o["corridor_deg"], o["objective"])
    if o["timing"] is None and all(x is None for x in limits):
        return None
    corridor = None if o["corridor_deg"] is None else math.radians(o["corridor_deg"])
    return overlay(motion.timing, o["timing"], o["max_vel_rad_s"], o["max_acc_rad_s2"], o["max_jerk_rad_s3"], None,
                   corridor, o["objective"])


def _motions(design, o):
    """(motions, sessions or None) the options name."""
    chosen = [k for k in ("motions", "motion_file", "session") if o[k] is not None]
    if len(chosen) > 1:
        raise InputError(f"give one of {', '.join(chosen)}, not several", *chosen)
    if o["session"] is not None:
        from .session import design_session

        sessions = tuple(design_session(design, n) for n in o["session"])
        names = dict.fromkeys(st.motion for ses in sessions for st in ses.steps if st.kind == "motion")
        return [design.motion(n) for n in names], sessions
    if o["motion_file"] is not None:
        for f in o["motion_file"]:
            if not isinstance(f, (str, Path)):
                raise InputError(f"motion_file: {f!r} is not a file path", "motion_file")
        return [design.motion_file(Path(f), o["duration_s"]) for f in o["motion_file"]], None
    if o["motions"] is not None:
        from ..design import MotionSpec

        for n in o["motions"]:
            if not isinstance(n, (str, MotionSpec)):
                raise InputError(f"motions: {n!r} is not a motion name (nor a MotionSpec)", "motions")
        return [design.motion(n) if isinstance(n, str) else n for n in o["motions"]], None  # names or MotionSpecs
    return list(design.motions), None


def _refuse_combinations(o, motions, sessions) -> None:
    from ..motion import laws
    from ..motion.timing import Timing
    from .select import MAX_SAMPLES

    def no(message, *names):
        raise InputError(message, *names)

    loop = o["duration_max_s"] is not None
    if o["strict"] and o["allow_unverified"]:
        no("strict and allow_unverified contradict each other; give one", "strict", "allow_unverified")
    needing = [n for n in ("fastest", "duration_max_s") if o[n] not in (None, False)]
    if needing and o["max_acc_rad_s2"] is None:  # both time motions with toppra (exo_opt.actuators.sizing_loop)
        no(f"{' and '.join(needing)} time the motions with toppra, which needs an acceleration limit: give "
           "max_acc_rad_s2 (a comfort or safety bound of the motion)", *needing, "max_acc_rad_s2")
    if sessions is not None and (o["fastest"] or loop):
        no("session applies to a single sizing; fastest and duration_max_s time single motions: drop one",
           "session", *needing)
    if loop and o["duration_s"] is not None:
        no("give either duration_s (the motions' time) or duration_max_s (the loop's required time), not both",
           "duration_s", "duration_max_s")
    if loop and o["top"] > 1:
        no("top applies to a single sizing, not to the duration_max_s loop; drop one", "top", "duration_max_s")
    if (loop or o["fastest"]) and o["paper_kits"]:
        no("the paper's kits have no speed–torque data: fastest and duration_max_s need the drives' envelopes; drop "
           "paper_kits", "paper_kits", "fastest", "duration_max_s")
    if o["springs"] and (loop or o["fastest"] or o["paper_kits"]):
        no("springs auto sizes for the motions as timed; it does not combine with duration_max_s, fastest or "
           "paper_kits yet", "springs", "duration_max_s", "fastest", "paper_kits")
    if o["springs"] and o["top"] > 1:
        no("top lists the candidates of one sizing; springs auto sizes many times: drop top", "top", "springs")
    for name in ("spring_catalog", "spring_failure"):
        if o[name] is not None and not o["springs"]:
            no(f"{name} applies with springs auto", name, "springs")
    n = len(motions)
    if n and o["samples"] * n > MAX_SAMPLES:
        no(f"samples {o['samples']}: {n} motion(s) × {o['samples']:,} exceed the {MAX_SAMPLES:,} a joint's sizing "
           f"takes over all motions; give samples {MAX_SAMPLES // n:,} or fewer", "samples")
    if o["duration_s"] is not None:
        for m in motions:
            kind = (_timing(o, m) or m.timing or Timing()).kind
            if not laws.takes_duration(kind):
                no(f"duration_s applies to the {laws.duration_text()} timings; {kind} finds the shortest duration "
                   f"itself (motion {m.name})", "duration_s")


def size_design(design, progress: Callable[[str], None] | None = None, **options) -> SizeRun:
    """Size the drives of `design` as `exo-opt size` does, with its options as keywords (`OPTIONS`); a valid input
    without a feasible drive at some joint returns a partial SizeRun (`feasible` False). progress(text): the
    duration_max_s loop's steps as they run."""
    from .sizing import build_bases, prepare_drives, size_bases
    from .sizing_loop import check_duration_max, fastest_motions, kinematic_timing, size_for_duration

    o = check_options(options)
    motions, sessions = _motions(design, o)
    _refuse_combinations(o, motions, sessions)
    catalog = o["catalog"]
    if catalog is None and design.catalog:  # the design's [catalog] files, merged
        catalog = ",".join(design.catalog)
    catalog = None if catalog is None else Path(catalog)
    opts = joint_options(design, o)
    timings = {m.name: _timing(o, m) for m in motions}
    if o["duration_s"] is not None:
        motions = [replace(m, duration_s=o["duration_s"]) for m in motions]
    loop = o["duration_max_s"] is not None
    kinematic = kinematic_timing(o["max_acc_rad_s2"], o["max_vel_rad_s"]) if (loop or o["fastest"]) else None
    args = (design, catalog, o["allow_unverified"], o["paper_kits"], opts, motions)
    run = dict(design=design, options=o, sessions=sessions, kinematic=kinematic)
    if loop:
        check_duration_max(o["duration_max_s"])
        drive_sets = prepare_drives(*args)
        lr = size_for_duration(design, motions, o["duration_max_s"], drive_sets, kinematic, timings, o["samples"],
                               o["mode"], o["ambient_C"], progress=progress)
        return SizeRun(motions=tuple(motions), result=lr.result, drive_sets=drive_sets,
                       bases=tuple(lr.final_step.bases), fastest=lr.fastest, loop=lr, **run)
    if sessions is not None:
        from .session import session_basis

        by_name, cache = {m.name: m for m in motions}, {}
        bases = [session_basis(design, ses, o["samples"], timings, cache=cache, motions=by_name) for ses in sessions]
    else:
        bases = build_bases(design, motions, o["samples"], timings)  # a timing refused before the catalog loads
    drive_sets = prepare_drives(*args)
    result = size_bases(drive_sets, bases, o["mode"], o["top"], o["ambient_C"], partial=True)
    if sessions is not None:  # each session's timing: its steps (the motion steps keep their own laws)
        result = replace(result, timings=tuple(replace(t, how=f"session: {ses.describe()}")
                                               for t, ses in zip(result.timings, sessions)))
    if result.infeasible:
        return SizeRun(motions=tuple(motions), result=result, drive_sets=drive_sets, bases=tuple(bases), **run)
    fastest = fastest_motions(design, result, motions, kinematic, o["samples"], o["ambient_C"]) if o["fastest"] \
        else None
    cosized = None
    if o["springs"]:
        from ..springs.catalog import load_spring_catalog
        from .cosize import co_size

        rows = load_spring_catalog(o["spring_catalog"] or design.spring_catalog)
        failure = o["spring_failure"] or (None if o["no_requirements"] else
                                          (design.requirements or {}).get("*", {}).get("spring_failure")) or "flag"
        cosized = co_size(design, motions, drive_sets, bases, rows, o["mode"], o["ambient_C"], failure)
        result, design, bases = cosized.sizing, cosized.design, list(cosized.bases)
        run["design"] = design
    from .requirements import mass_without_requirements

    return SizeRun(motions=tuple(motions), result=result, drive_sets=drive_sets, bases=tuple(bases),
                   unconstrained=mass_without_requirements(drive_sets, bases, o["mode"], o["ambient_C"]),
                   cosized=cosized, fastest=fastest, **run)


def timing_note(o: Mapping[str, Any]) -> str:
    """'; the motions were timed with timing toppra, max_acc_rad_s2 179 rad/s^2: ...' for the options given."""
    given = [(q.name, o[q.name], q.unit) for q in TIMING if o.get(q.name) is not None]
    if not given:
        return ""
    text = ", ".join(f"{n} {v:g} {u}" if u else f"{n} {v}" for n, v, u in given)
    return f"; the motions were timed with {text}: a slower motion needs less"


def size_json(run: SizeRun) -> dict:
    """The `exo-opt size --json` object of a run (a partial run: the joints that fit, `infeasible`, `message`)."""
    from .sizing import sizing_json

    obj = sizing_json(run.result)
    if not run.feasible:
        obj["message"] = "no feasible design: " + "; ".join(
            f"{j}: {v['binding']}" for j, v in obj["infeasible"].items()) + timing_note(run.options)
        return obj
    if run.sessions is not None:
        from .session import session_json

        obj["sessions"] = session_json(run.sessions, list(run.bases), run.result, run.options["ambient_C"])
    if run.unconstrained is not None and run.loop is None:
        obj["mass_without_requirements_kg"] = run.unconstrained
    if run.cosized is not None:
        from .cosize import cosize_json

        obj["springs"] = cosize_json(run.cosized)
    if run.fastest is not None:
        from .sizing_loop import fastest_json

        obj["fastest"] = fastest_json(run.fastest, run.kinematic)
    if run.loop is not None:
        from .sizing_loop import loop_json

        obj["loop"] = loop_json(run.loop, run.kinematic)
    return obj
