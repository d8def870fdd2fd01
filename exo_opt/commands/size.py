"""`exo-opt size MODEL|DESIGN.toml`: motor + gearhead for every actuated joint, with the drives' mass fed back.

Drive options apply to every joint (`--max-ratio 150`), to named joints (`--max-ratio z4=100,z8=300`,
actuator labels or joint names, each once), or both (`--max-ratio 150,z8=300`: 150 except at z8).

The motions are sized as timed by the options `torques` takes (--timing, --duration, --max-vel,
--max-acc, --max-jerk, --corridor-deg; default each motion's own timing, else the cosine law).
`--fastest` adds the fastest motion the chosen drives can perform (toppra under their envelopes and
the kinematic limits; needs --max-acc); `--duration-max S` runs the timing-sizing loop of
exo_opt.actuators.sizing_loop for the lightest drives whose envelopes admit every motion in S s.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import ExoOptError

# option -> (JointOptions part, field, unit, lower bound, lower bound included, upper bound)
NUMERIC_OPTIONS = {
    "--max-winding-C": ("assumptions", "max_winding_C", "°C", -273.15, False, 300.0),  # size: above the ambient
    "--peak-current-A": ("assumptions", "peak_current_A", "A", 0.0, False, 1e4),
    "--peak-current-multiple": ("assumptions", "peak_current_multiple", "× continuous current", 1.0, True, 20.0),
    "--supply-V": ("assumptions", "supply_V", "V", 0.0, False, 1e4),
    "--max-ratio": ("constraints", "max_ratio", "", 1.0, True, 1e6),
    "--max-reflected-inertia-kg-m2": ("constraints", "max_reflected_inertia_kg_m2", "kg·m²", 0.0, False, 1e3),
    "--max-diameter-mm": ("constraints", "max_diameter_mm", "mm", 0.0, False, 1e5),
    # capability and transparency requirements (exo_opt.actuators.requirements; also [requirements] in a design)
    "--min-speed": ("requirements", "min_speed_rad_s", "rad/s", 0.0, True, 100.0),
    "--min-peak-torque-Nm": ("requirements", "min_peak_torque_Nm", "N·m", 0.0, False, 1e5),
    "--max-backdrive-torque-Nm": ("requirements", "max_backdrive_torque_Nm", "N·m", 0.0, False, 1e5),
    "--max-reflected-inertia-ratio": ("requirements", "max_reflected_inertia_ratio", "", 0.0, False, 1e6),
}
PER_JOINT = "globally (150), per joint (z4=100,z8=300) or both (150,z8=300)"


def option_type(option: str):
    """The argparse type of one drive option given as a single global value (e.g. in `exo-opt catalog`)."""
    from .common import Number

    _, _, unit, lo, lo_incl, hi = NUMERIC_OPTIONS[option]
    return Number(lo, hi, unit, lo_open=not lo_incl)


def add_arguments(p) -> None:
    from .common import Number, sample_count

    p.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--motions", default=None,
                   help="comma-separated motions of the design every drive must satisfy (default: all of them)")
    g.add_argument("--motion-file", type=Path, action="append",
                   help="a motion file (JSON or TOML, keys of a [[motions]] table); repeat for several")
    g.add_argument("--session", default=None,
                   help="size for the design's [[sessions]] NAME[,NAME] instead of single motions: peak over every "
                        "sample, RMS over one period of each (exo_opt/actuators/session.py)")
    p.add_argument("--catalog", type=Path, default=None,
                   help="a catalog TOML file, or FILE,FILE merged ('packaged' = the packaged catalog, e.g. "
                        "packaged,my_drives.toml); default: the design's [catalog] files, else the packaged one")
    p.add_argument("--mode", choices=("sequential", "global"), default="sequential",
                   help="sequential: the paper's distal-to-proximal procedure; global: least total mass")
    p.add_argument("--top", type=Number(1, 1000, "candidates", whole=True), default=1,
                   help="list the N best candidates per joint (1 to 1000)")
    from ..actuators.drive import AMBIENT_RANGE_C

    p.add_argument("--ambient", type=Number(*AMBIENT_RANGE_C, "°C"), default=25.0,
                   help=f"ambient temperature for the thermal check, °C ({AMBIENT_RANGE_C[0]:g} to {AMBIENT_RANGE_C[1]:g})")
    p.add_argument("--samples", type=sample_count, default=401, help="samples per motion, 3 to 200,000")
    p.add_argument("--allow-unverified", action="store_true",
                   help="also select drives whose missing datasheet fields leave a check unverified, and list those "
                        "checks (default: every check of a selected drive is made). With the packaged catalog drives "
                        "of unknown mass or torque rating stay excluded; with --catalog FILE they are kept")
    p.add_argument("--strict", action="store_true", help="the default (every check made); kept for old scripts")
    p.add_argument("--paper-kits", action="store_true",
                   help="select among the paper's three combined kits (Sect. 2.7) instead of datasheet drives "
                        "(peak check only: the paper gives each kit's mass and maximum torque)")
    p.add_argument("--manufacturer", default=None,
                   help="motor makers allowed: M[,M] for every joint, z4=M+M per joint (e.g. Maxon,Faulhaber)")
    helps = {
        "--max-winding-C": "max winding temperature, °C (default: the catalog's, else BLDC 125, DC 100)",
        "--peak-current-A": "drive electronics' peak current, A (default: 2 × the motor's continuous current)",
        "--peak-current-multiple": "peak current as a multiple of the continuous current (default 2)",
        "--supply-V": "supply voltage, V (default: each motor's nominal voltage)",
        "--max-ratio": "largest gear ratio allowed",
        "--max-reflected-inertia-kg-m2": "largest reflected inertia J·N² at the output, kg·m² (backdrivability)",
        "--max-diameter-mm": "largest drive diameter, mm (only drives whose catalog rows give it can pass)",
        "--min-speed": "output speed, rad/s, the drive must reach while giving the joint's worst holding torque over "
                       "its range (on its speed–torque line; default the design's [requirements], glowinski9: 3; 0: none)",
        "--min-peak-torque-Nm": "least peak output torque, N·m",
        "--max-backdrive-torque-Nm": "largest output torque that back-drives the drive (motor friction through "
                                     "the gearhead's 2 − 1/η), N·m",
        "--max-reflected-inertia-ratio": "largest J·N² over the limb's own least inertia at the joint",
    }
    for opt, text in helps.items():
        p.add_argument(opt, default=None, dest=NUMERIC_OPTIONS[opt][1], help=f"{text}; {PER_JOINT}")
    p.add_argument("--hold-range", action="store_true",
                   help="every drive holds its joint's worst gravity torque over its range continuously")
    p.add_argument("--backdrivable", action="store_true",
                   help="only back-drivable gearheads (reverse efficiency 2 − 1/η > 0)")
    p.add_argument("--no-requirements", action="store_true",
                   help="ignore the design's [requirements] (size for the listed motions alone)")
    from .common import add_timing_arguments

    add_timing_arguments(p)
    p.add_argument("--fastest", action="store_true",
                   help="also the fastest motion the chosen drives can perform: toppra along the straight joint path "
                        "under their torque–speed envelopes, --max-vel and --max-acc (needed), with every sizing check "
                        "re-made along it (JSON key 'fastest')")
    from .common import timing_types

    p.add_argument("--duration-max", type=timing_types()[0], default=None,
                   help="required duration, s: the lightest drives found whose envelopes admit every motion in this "
                        "time (the timing-sizing loop: start from --timing cosine|minjerk|optimal at S s, then toppra "
                        "under the drives' envelopes to a fixed point; needs --max-acc; JSON key 'loop')")
    p.add_argument("--springs", choices=("auto",), default=None,
                   help="auto: choose parallel springs together with the drives, least total drive + spring mass "
                        "(the design's [[springs]] within their bounds, else a zero-free-length spring at every "
                        "actuated joint; exo_opt.actuators.cosize; JSON key 'springs')")
    p.add_argument("--spring-catalog", type=Path, default=None,
                   help="a spring catalog TOML file whose rows join the packaged ones (exo_opt/springs/catalog.py)")
    p.add_argument("--spring-failure", choices=("hold", "flag"), default="flag",
                   help="with --springs: hold refuses a design whose drive cannot hold the arm if a spring breaks; "
                        "flag (default) reports it")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--wide", action="store_true",
                   help="the full table (motor and gearhead ids, every required and available value in its own column)")
    from .common import add_plot_argument

    add_plot_argument(p, "required against available torque-speed per joint (the drive's line, the operating points)")


def _joint_keys(design) -> dict[str, str]:
    """Accepted key -> actuator label (labels and joint names)."""
    keys = {a.joint: a.label for a in design.actuators}
    keys.update({a.label: a.label for a in design.actuators})
    return keys


def per_joint_values(text: str, design, option: str, parse) -> dict[str, object]:
    """'150' -> {'*': 150}; 'z4=100,z8=300' -> {'z4': 100, 'z8': 300}; '150,z8=300' -> both (labels as keys).

    parse(value_text, where) converts one value (raises ExoOptError); each joint and the default once.
    """
    keys = _joint_keys(design)
    out: dict[str, object] = {}
    items = [s.strip() for s in str(text).split(",")]
    if not any(items):
        raise ExoOptError(f"{option} {text!r}: give a value, {PER_JOINT}")
    defaults = []
    for item in items:
        if not item:
            raise ExoOptError(f"{option} {text!r}: empty item; {PER_JOINT}")
        key, sep, value = item.partition("=")
        if not sep:
            defaults.append(item)
            continue
        key = key.strip()
        if key not in keys:
            raise ExoOptError(f"{option}: {key!r} is not an actuated joint of {design.name}; give a label "
                              f"({', '.join(a.label for a in design.actuators)}) or a joint name "
                              f"({', '.join(a.joint for a in design.actuators)})")
        label = keys[key]
        if label in out:
            raise ExoOptError(f"{option}: joint {label} is given twice; give each joint once")
        out[label] = parse(value.strip(), f"{option} {key}")
    if defaults:
        if parse is _names:  # a list of manufacturers is one value
            out["*"] = parse(",".join(defaults), option)
        elif len(defaults) > 1:
            raise ExoOptError(f"{option} {text!r}: {len(defaults)} values without a joint; give one value for every "
                              f"joint and JOINT=value for the others ({PER_JOINT})")
        else:
            out["*"] = parse(defaults[0], option)
    return out


def _number(option: str, ambient_C: float):
    _, _, unit, lo, lo_incl, hi = NUMERIC_OPTIONS[option]
    if option == "--max-winding-C":
        lo, lo_incl = ambient_C, False

    def parse(value: str, where: str) -> float:
        try:
            x = float(value)
        except ValueError:
            raise ExoOptError(f"{where} {value!r} is not a number{' of ' + unit if unit else ''}") from None
        ok = math.isfinite(x) and (x >= lo if lo_incl else x > lo) and x <= hi
        if not ok:
            what = "the ambient temperature (--ambient)" if option == "--max-winding-C" else f"{lo:g}"
            raise ExoOptError(f"{where} = {value}{' ' + unit if unit else ''}: give a finite number "
                              f"{'at least' if lo_incl else 'above'} {what} and at most {hi:g}")
        return x

    return parse


def _names(value: str, where: str) -> tuple[str, ...]:
    names = tuple(s.strip() for s in value.replace("+", ",").split(","))
    if not all(names):
        raise ExoOptError(f"{where} {value!r}: give manufacturer names (M, or M+M per joint)")
    return names


def joint_options(args, design) -> dict:
    """actuator label -> JointOptions from the command-line drive options (each validated once, here)."""
    from ..actuators.drive import DEFAULT_PEAK_CURRENT_MULTIPLE, DriveAssumptions, DriveConstraints
    from ..actuators.sizing import JointOptions

    given = {}
    for option, (_, name, *_rest) in NUMERIC_OPTIONS.items():
        text = getattr(args, name)
        if text is not None:
            given[option] = per_joint_values(text, design, option, _number(option, args.ambient))
    makers = per_joint_values(args.manufacturer, design, "--manufacturer", _names) if args.manufacturer is not None else {}
    amps, mult = given.get("--peak-current-A", {}), given.get("--peak-current-multiple", {})
    both = sorted(k for k in amps if k in mult)
    if both:
        who = "every joint" if both == ["*"] else ", ".join(k for k in both if k != "*")
        raise ExoOptError(f"give either --peak-current-A or --peak-current-multiple for {who}, not both")
    out = {}
    for a in design.actuators:
        label = a.label

        def pick(option):
            d = given.get(option, {})
            return d.get(label, d.get("*"))

        if label in amps or (label not in mult and "*" in amps):
            peak_a, multiple = amps.get(label, amps.get("*")), DEFAULT_PEAK_CURRENT_MULTIPLE
        else:
            peak_a, multiple = None, mult.get(label, mult.get("*", DEFAULT_PEAK_CURRENT_MULTIPLE))
        assumptions = DriveAssumptions(pick("--max-winding-C"), peak_a, multiple, pick("--supply-V"))
        constraints = DriveConstraints(pick("--max-ratio"), pick("--max-reflected-inertia-kg-m2"),
                                       pick("--max-diameter-mm"))
        out[label] = JointOptions(assumptions, constraints, makers.get(label, makers.get("*", ())),
                                  joint_requirements(args, design, label, pick))
    return out


def joint_requirements(args, design, label: str, pick):
    """The Requirements of one joint: the design's [requirements] ("*", then the joint's own), then the options."""
    from ..actuators.requirements import Requirements, design_requirements

    base = {} if getattr(args, "no_requirements", False) or getattr(args, "paper_kits", False) else \
        design_requirements(design, label)
    for option, (part, name, *_rest) in NUMERIC_OPTIONS.items():
        if part == "requirements":
            v = pick(option)
            if v is not None:
                base[name] = v
    if base.get("min_speed_rad_s") == 0.0:
        base.pop("min_speed_rad_s")
    if getattr(args, "hold_range", False):
        base["hold_range"] = True
    if getattr(args, "backdrivable", False):
        base["backdrivable"] = True
    return Requirements(**base)


from ..actuators.session import session_json  # noqa: E402  (size --session JSON; the engine's)


def _partial(args, result, note: str) -> int:
    """Print (or --json) the drives of the joints that fit and, per joint no drive fits, the binding check, the value
    required and the closest drive's shortfall; exit status 1 ("no feasible design")."""
    from ..actuators.sizing import sizing_json
    from ..report_writer import text_table
    from .common import print_json

    obj = sizing_json(result)
    obj["message"] = "no feasible design: " + "; ".join(
        f"{j}: {v['binding']}" for j, v in obj["infeasible"].items()) + note
    if args.json:
        print_json(obj)
        return 1
    print(f"NO FEASIBLE DESIGN: no drive of the catalog fits {', '.join(obj['infeasible'])}; the other joints' "
          f"drives below carry the design's drive mass at the failing joints{note}")
    rows = [(joint, j["drive"], j["ratio"], j["mass_kg"], j["binding"], j["margin"]) for joint, j in obj["joints"].items()]
    if rows:
        print(text_table(["joint", "drive", "ratio", "kg", "binding", "margin"], rows, digits=3))
        print(f"drive mass of the joints that fit {obj['total_mass_kg']:.3f} kg")
    print(text_table(["failing joint", "binding", "required", "available", "shortfall", "unit", "closest drive"],
                     [(joint, v["binding"], v.get("required"), v.get("available"), v.get("shortfall"), v.get("unit"),
                       v.get("closest")) for joint, v in obj["infeasible"].items()], digits=4))
    for joint, v in obj["infeasible"].items():
        print(f"{joint}: {v['message']}")
    return 1


def mass_without_requirements(drive_sets, bases, args):
    """The sizing's total drive mass without the requirements (exo_opt.actuators.requirements), with args' mode
    and ambient."""
    from ..actuators.requirements import mass_without_requirements as plain_mass

    return plain_mass(drive_sets, bases, args.mode, args.ambient)


def _pair(required, available) -> str:
    """'17.6/29' : a required and an available value in one table cell (3 significant digits)."""
    def g(x):
        return "—" if x is None else f"{x:.3g}"

    return f"{g(required)}/{g(available)}"


def _limits(j: dict) -> str:
    c = j.get("constraints", {})
    parts = []
    if "max_ratio" in c:
        parts.append(f"N≤{c['max_ratio']:g}")
    if "max_reflected_inertia_kg_m2" in c:
        parts.append(f"JN²≤{c['max_reflected_inertia_kg_m2']:g}")
    if "max_diameter_mm" in c:
        parts.append(f"Ø≤{c['max_diameter_mm']:g}mm")
    if "max_backdrive_torque_Nm" in c:
        parts.append(f"τbd≤{c['max_backdrive_torque_Nm']:g}")
    if c.get("backdrivable"):
        parts.append("back-drivable")
    return " ".join(parts)


def _echo(per_joint: dict[str, list[str]], what: str) -> list[str]:
    """Lines stating `what`: the items every joint shares once, then each joint's own ones."""
    if not per_joint:
        return []
    common = set.intersection(*(set(v) for v in per_joint.values()))
    first = next(iter(per_joint.values()))
    lines = [f"{what}:", *(f"  - {x}" for x in first if x in common)] if common else []
    for joint, v in per_joint.items():  # a short list, one item a line (fits 100 columns; --json has them all)
        own = [x for x in v if x not in common]
        if own:
            lines += [f"{what} at {joint}:", *(f"  - {x}" for x in own)]
    return lines


def timings_from_args(args, design, motions) -> tuple[list, dict]:
    """(motions, motion name -> Timing or None) as the timing options ask; each refusal names the option."""
    from dataclasses import replace

    from ..motion import laws as tm_laws
    from ..motion.timing import Timing
    from .common import timing_from_args

    if args.max_tau is not None:
        raise ExoOptError("--max-tau does not apply to size: the torques follow from the drives it chooses; bound the "
                          "motion with --max-vel / --max-acc / --max-jerk, or require a duration with --duration-max")
    timings = {m.name: timing_from_args(args, design, m) for m in motions}
    if args.duration is not None:
        for m in motions:
            kind = (timings[m.name] or m.timing or Timing()).kind
            if not tm_laws.takes_duration(kind):
                raise ExoOptError(f"--duration applies to the {tm_laws.duration_text()} timings; {kind} finds the "
                                  f"shortest duration itself (motion {m.name})")
        motions = [replace(m, duration_s=args.duration) for m in motions]
    return motions, timings


def _timing_options_note(args) -> str:
    """'; the motions were timed with --timing toppra --max-acc 179 rad/s^2' for the options given, else ''."""
    given = [(f"--{k.replace('_', '-')}", getattr(args, k), unit) for k, unit in
             (("timing", ""), ("duration", "s"), ("max_vel", "rad/s"), ("max_acc", "rad/s^2"), ("max_jerk", "rad/s^3"),
              ("corridor_deg", "deg")) if getattr(args, k, None) is not None]
    if not given:
        return ""
    text = " ".join(f"{flag} {value:g} {unit}" if unit else f"{flag} {value}" for flag, value, unit in given)
    return f"; the motions were timed with {text}: a slower motion needs less"


def check_sample_budget(samples: int, n_motions: int) -> None:
    """Refuse at once a sample count the selection would refuse after timing every motion: it takes at most
    exo_opt.actuators.select.MAX_SAMPLES samples per joint over all motions."""
    from ..actuators.select import MAX_SAMPLES

    if samples is not None and n_motions and samples * n_motions > MAX_SAMPLES:
        raise ExoOptError(f"--samples {samples}: {n_motions} motion(s) x {samples:,} samples exceed the {MAX_SAMPLES:,} "
                          f"samples per joint sizing takes over all motions; give --samples {MAX_SAMPLES // n_motions:,} "
                          "or fewer")


def run(args) -> int:
    from ..actuators.sizing import prepare_drives, size_bases, build_bases, sizing_json
    from ..actuators.sizing_loop import (check_duration_max, fastest_json, fastest_motions, kinematic_timing,
                                         loop_json, size_for_duration)
    from ..design import motion_from_file
    from ..report_writer import text_table
    from .common import design_argument, parse_csv_list, print_json

    from .common import check_outputs
    from .outputs import write_size_plot

    if args.strict and args.allow_unverified:
        raise ExoOptError("--strict and --allow-unverified contradict each other; give one")
    needing = [f for f, v in (("--fastest", args.fastest), ("--duration-max", args.duration_max is not None)) if v]
    if needing and args.max_acc is None:  # both time motions with toppra (exo_opt.actuators.sizing_loop)
        raise ExoOptError(f"{' and '.join(needing)} time the motions with toppra, which needs an acceleration limit: "
                          "give --max-acc RAD_PER_S2 (a comfort or safety bound of the motion)")
    check_outputs(args)  # --plot path before any computing
    design = design_argument(args.model)
    if args.catalog is None and design.catalog:  # the design's [catalog] files, merged
        args.catalog = Path(",".join(design.catalog))
    options = joint_options(args, design)
    sessions = None
    if args.session is not None:
        from ..actuators.session import design_session

        sessions = [design_session(design, n) for n in parse_csv_list(args.session, "--session")]
        names = list(dict.fromkeys(st.motion for ses in sessions for st in ses.steps if st.kind == "motion"))
        motions = [design.motion(n) for n in names]
        if args.fastest or args.duration_max is not None:
            raise ExoOptError("--session applies to a single sizing; --fastest and --duration-max time single motions: "
                              "drop one")
    elif args.motion_file:
        motions = [motion_from_file(f, design, args.duration) for f in args.motion_file]
    elif args.motions is not None:
        motions = [design.motion(n) for n in parse_csv_list(args.motions, "--motions")]
    else:
        motions = list(design.motions)
    loop = args.duration_max is not None
    if loop:
        check_duration_max(args.duration_max)
        if args.duration is not None:
            raise ExoOptError("give either --duration (the motions' time) or --duration-max (the loop's required "
                              "time), not both")
        if args.top > 1:
            raise ExoOptError("--top applies to a single sizing, not to the --duration-max loop; drop one")
    if (loop or args.fastest) and args.paper_kits:
        raise ExoOptError("the paper's kits have no speed–torque data: --fastest and --duration-max need the drives' "
                          "envelopes; drop --paper-kits")
    if args.springs and (loop or args.fastest or args.paper_kits):
        raise ExoOptError("--springs auto sizes for the motions as timed; it does not combine with --duration-max, "
                          "--fastest or --paper-kits yet")
    if args.springs and args.top > 1:
        raise ExoOptError("--top lists the candidates of one sizing; --springs auto sizes many times: drop --top")
    if args.spring_catalog is not None and not args.springs:
        raise ExoOptError("--spring-catalog applies with --springs auto")
    if args.spring_failure != "flag" and not args.springs:
        raise ExoOptError("--spring-failure applies with --springs auto")
    check_sample_budget(args.samples, len(motions))
    motions, timings = timings_from_args(args, design, motions)
    kinematic = kinematic_timing(args.max_acc, args.max_vel) if (loop or args.fastest) else None
    fastest = None
    if loop:
        drive_sets = prepare_drives(design, args.catalog, args.allow_unverified, args.paper_kits, options, motions)
        progress = None if args.json else (lambda text: print(text, flush=True))
        lr = size_for_duration(design, motions, args.duration_max, drive_sets, kinematic, timings, args.samples,
                               args.mode, args.ambient, progress=progress)
        result, fastest = lr.result, lr.fastest
    else:
        if sessions is not None:
            from ..actuators.session import session_basis

            by_name = {m.name: m for m in motions}
            cache: dict = {}
            bases = [session_basis(design, ses, args.samples, timings, cache=cache, motions=by_name)
                     for ses in sessions]
        else:
            bases = build_bases(design, motions, args.samples, timings)  # a timing refused before the catalog loads
        drive_sets = prepare_drives(design, args.catalog, args.allow_unverified, args.paper_kits, options, motions)
        result = size_bases(drive_sets, bases, args.mode, args.top, args.ambient, partial=True)
        if sessions is not None:  # each session's timing: its steps (the motion steps keep their own laws)
            from dataclasses import replace as _replace

            result = _replace(result, timings=tuple(_replace(t, how=f"session: {ses.describe()}")
                                                    for t, ses in zip(result.timings, sessions)))
        if result.infeasible:  # the joints that fit, and per failing joint why not: exit 1 (README)
            return _partial(args, result, _timing_options_note(args))
        if args.fastest:
            fastest = fastest_motions(design, result, motions, kinematic, args.samples, args.ambient)
    cosized = None
    if args.springs:
        from ..springs.catalog import load_spring_catalog
        from ..actuators.cosize import co_size

        rows = load_spring_catalog(args.spring_catalog or design.spring_catalog)
        cosized = co_size(design, motions, drive_sets, bases, rows, args.mode, args.ambient, args.spring_failure)
        result, design, bases = cosized.sizing, cosized.design, list(cosized.bases)
    obj = sizing_json(result)
    if sessions is not None:
        obj["sessions"] = session_json(sessions, bases, result, args.ambient)
    unconstrained = None if loop else mass_without_requirements(drive_sets, bases, args)
    if unconstrained is not None:
        obj["mass_without_requirements_kg"] = unconstrained
    if cosized is not None:
        from ..actuators.cosize import cosize_json

        obj["springs"] = cosize_json(cosized)
    if fastest is not None:
        obj["fastest"] = fastest_json(fastest, kinematic)
    if loop:
        obj["loop"] = loop_json(lr, kinematic)
    written = write_size_plot(args, design, result, motions, drive_sets, lr.final_step.bases if loop else bases)
    if args.json:
        print_json({**obj, "files_written": [str(f) for f in written]})
        return 0
    print(f"{result.mode} sizing of {design.name} over {', '.join(result.motions)}; catalog {obj['catalog']}; "
          f"{result.iterations} iteration(s){f', {result.nodes} nodes' if result.mode == 'global' else ''}, "
          f"{result.seconds:.2f} s")
    print("timed: " + "; ".join(f"{t.motion} {t.law} {t.duration_s:.4g} s" + (f" ({t.how})" if t.how else "")
                                for t in result.timings))
    rows = []
    for joint, j in obj["joints"].items():
        if args.wide:
            rows.append((joint, j["motor"], j["gearhead"], j["ratio"], j["mass_kg"], j["peak_required_Nm"],
                         j["peak_available_Nm"], j["rms_required_Nm"], j["continuous_available_Nm"],
                         j["speed_required_rad_s"], j["speed_available_rad_s"], j["reflected_inertia_kg_m2"],
                         j["binding"], j["margin"], _limits(j)))
        else:  # fits 100 columns: required/available in one cell, the drives' names listed below the table
            rows.append((j["axis"], j["ratio"], j["mass_kg"], _pair(j["peak_required_Nm"], j["peak_available_Nm"]),
                         _pair(j["rms_required_Nm"], j["continuous_available_Nm"]),
                         _pair(j["speed_required_rad_s"], j["speed_available_rad_s"]), j["binding"], j["margin"],
                         _limits(j)))
    if args.wide:
        print(text_table(["joint", "motor", "gearhead", "ratio", "kg", "peak req", "peak avail", "RMS req", "cont avail",
                          "speed req", "speed avail", "J·N²", "binding", "margin", "limits"], rows, digits=3))
    else:
        print(text_table(["axis", "ratio", "kg", "peak req/avail", "RMS req/cont", "speed req/avail", "binding",
                          "margin", "limits"], rows, digits=3))
        for joint, j in obj["joints"].items():
            line = f"  {j['axis']} {joint}: {j['motor_name']} ({j['motor']}) + {j['gearhead_name']} ({j['gearhead']})"
            print(line if len(line) <= 100 else f"  {j['axis']} {joint}: {j['motor_name']} ({j['motor']})\n"
                  f"    + {j['gearhead_name']} ({j['gearhead']})")
    print(f"total drive mass {obj['total_mass_kg']:.3f} kg (N·m, rad/s, kg·m²; limits: the constraints applied)"
          + (f"; {unconstrained:.3f} kg without the requirements" if isinstance(unconstrained, float) else
             f"; without the requirements: {unconstrained}" if unconstrained is not None else ""))
    reqs = {j: [f"{k} = {str(v).lower() if isinstance(v, bool) else f'{v:g}'}" for k, v in v["requirements"].items()]
            for j, v in obj["joints"].items() if v.get("requirements")}
    for line in _echo(reqs, "requirements"):
        print(line)
    for name, ses in obj.get("sessions", {}).items():
        print(f"session {name}: {ses['steps']} (period {ses['period_s']:.4g} s); {ses['assumption']}")
        for joint, tr in ses["winding_transient"].items():
            if tr is not None:
                print(f"  {joint}: winding transient peak {tr['peak_winding_C']:.4g} °C (max {tr['max_winding_C']:.4g} "
                      f"°C) after {tr['periods']} period(s){'' if tr['steady'] else ', not yet periodic'}")
    statements = {j: (v.get("assumptions") or obj["assumptions"])["statements"] for j, v in obj["joints"].items()}
    for line in _echo(statements, "assumptions"):
        print(line)
    makers = {j: v.get("manufacturers", obj.get("manufacturers", [])) for j, v in obj["joints"].items()}
    for line in _echo(makers, "manufacturers"):
        print(line)
    left_out = {j: [f"{k} {n}" for k, n in v.get("excluded", {}).items()] for j, v in obj["joints"].items()}
    for line in _echo(left_out, "drives left out"):
        print(line)
    for note in obj["notes"]:
        print(f"note: {note}")
    unchecked = {j: [f"{k.replace('_', ' ')} ({', '.join(f)} not in the catalog)" for k, f in v["unchecked_limits"].items()]
                 for j, v in obj["joints"].items() if v["unchecked_limits"]}
    for line in _echo(unchecked, "limits not checked (no data)"):
        print(line)
    for joint, v in obj["joints"].items():
        if v["unverified"]:
            print(f"unverified at {joint}: {', '.join(v['unverified'])} (missing datasheet fields; see --json)")
    placeholders = [j for j, v in obj["joints"].items() if not v["torque_verified"] or v["mass_kg"] is None]
    if placeholders and not args.paper_kits:
        print(f"WARNING: the drives at {', '.join(placeholders)} are placeholders: their mass or peak/RMS torque "
              "capability is not in the catalog, so they were not sized; complete the catalog or drop "
              "--allow-unverified")
    if fastest is not None:
        print(f"\nfastest motions of these drives (toppra under their envelopes, --max-acc {kinematic.max_acceleration:g}"
              f" rad/s², speed caps):")
        print(text_table(["motion", "sized for s", "fastest s", "held back by", "repeatable (RMS, thermal)"],
                         [(f.motion, next(t.duration_s for t in result.timings if t.motion == f.motion), f.duration_s,
                           "; ".join(f.binding[:2]) + ("; …" if len(f.binding) > 2 else "") or "—",
                           "yes" if f.repeatable else "no: " + ", ".join(
                               f"{a} {c.binding}" for a, c in f.checks.items() if not c.feasible))
                          for f in fastest], digits=3))
    if loop:
        print(f"\nloop for --duration-max {lr.duration_max_s:g} s (steps; fastest s under each step's drives):")
        print(text_table(["step", "action", "sized for", "total kg", "fastest s", "kept", "note"],
                         [(s.step, s.action, "; ".join(f"{t.motion} {t.law} {t.duration_s:.3g} s" for t in s.sized_for),
                           None if s.result is None else s.result.total_mass_kg,
                           ", ".join(f"{n} {v:.3g}" for n, v in s.fastest_s.items()) or "—", s.accepted, s.note)
                          for s in lr.steps], digits=3))
        print(f"{lr.reason}; {lr.start_mass_kg:.4g} kg at the start, {lr.result.total_mass_kg:.4g} kg final; verified on a "
              "new Context (every sizing check at every sample of the motions sized for; fastest motions re-timed)")
    if cosized is not None:
        from ..actuators.cosize import print_springs

        print_springs(obj["springs"])
    for f in written:
        print(f"wrote {f}")
    if args.top > 1:
        for joint, j in obj["joints"].items():
            print(f"\n{joint}: top {len(j['top'])} of {j['n_feasible']} feasible")
            print(text_table(["drive", "ratio", "kg", "J·N²", "margin", "binding"],
                             [(c["drive"], c["ratio"], c["mass_kg"], c["reflected_inertia_kg_m2"], c["margin"],
                               c["binding"]) for c in j["top"]]))
    return 0
