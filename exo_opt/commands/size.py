"""`exo-opt size MODEL|DESIGN.toml`: motor + gearhead for every actuated joint, with the drives' mass fed back.

Parse -> exo_opt.actuators.sizing_run.size_design (the engine; `exo_opt.size` is the same call) -> print. Every
option is generated from the engine's declarations (sizing_run.OPTIONS); refusals name the quantities, which
errors.cli_flags turns into these flags. Drive options apply to every joint (`--max-ratio 150`), to named joints
(`--max-ratio z4=100,z8=300`, actuator labels or joint names, each once), or both (`--max-ratio 150,z8=300`).
"""

from __future__ import annotations

from pathlib import Path

from ..actuators import sizing_run as engine
from ..actuators.sizing_run import PER_JOINT
from ..errors import ExoOptError
from ..quantities import add_argument, flags

OUTPUT_FLAGS = ("--json", "--wide", "--plot")  # what is printed or written, not what is computed
_ARGUMENT = {  # argparse details beyond a quantity's kind
    "motion_file": dict(type=Path, action="append"),
    "catalog": dict(type=Path),
    "spring_catalog": dict(type=Path),
}


def add_arguments(p) -> None:
    p.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    group = p.add_mutually_exclusive_group()
    for q in engine.OPTIONS:
        kw = dict(_ARGUMENT.get(q.name, {}))
        suffix = f"; {PER_JOINT}" if q.per_joint else ""
        if q.kind in ("float", "int"):
            suffix += f"; {'each ' if q.per_joint else ''}{q.describe()}"
        if "type" in kw or "action" in kw:
            (group if q.name == "motion_file" else p).add_argument(q.cli, dest=q.name, default=None, help=q.help,
                                                                   **kw)
            continue
        add_argument(group if q.name in ("motions", "session") else p, q, suffix)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--wide", action="store_true",
                   help="the full table (motor and gearhead ids, every required and available value in its own column)")
    from .common import add_plot_argument

    add_plot_argument(p, "required against available torque-speed per joint (the drive's line, the operating points)")


def per_joint_text(text: str, q, option: str):
    """'150' -> 150; 'z4=100,z8=300' -> {'z4': 100, 'z8': 300}; '150,z8=300' -> {'*': 150, 'z8': 300}: each value
    parsed by its quantity (a list of manufacturers, M or M+M per joint, is one value)."""
    items = [s.strip() for s in str(text).split(",")]
    if not any(items):
        raise ExoOptError(f"{option} {text!r}: give a value, {PER_JOINT}")
    out: dict[str, object] = {}
    defaults = []
    for item in items:
        if not item:
            raise ExoOptError(f"{option} {text!r}: empty item; {PER_JOINT}")
        key, sep, value = item.partition("=")
        if not sep:
            defaults.append(item)
        elif key.strip() in out:
            raise ExoOptError(f"{option}: joint {key.strip()} is given twice; give each joint once")
        else:
            out[key.strip()] = _value(q, value.strip(), f"{option} {key.strip()}")
    if defaults:
        if q.kind != "list" and len(defaults) > 1:
            raise ExoOptError(f"{option} {text!r}: {len(defaults)} values without a joint; give one value for every "
                              f"joint and JOINT=value for the others ({PER_JOINT})")
        out["*"] = _value(q, ",".join(defaults), option)
    return out


def _value(q, text: str, where: str):
    if q.kind == "list" and not all(s.strip() for s in text.replace("+", ",").split(",")):
        raise ExoOptError(f"{where} {text!r}: give manufacturer names (M, or M+M per joint)")
    return q.parse(text, where)


def options_of(args) -> dict:
    """The engine's keywords from the parsed command line (per-joint texts split, lists split)."""
    from .common import parse_csv_list

    out = {}
    for q in engine.OPTIONS:
        v = getattr(args, q.name)
        if v is None or v is False:
            continue
        if q.per_joint:
            v = per_joint_text(v, q, q.cli)
            v = v["*"] if set(v) == {"*"} else v
        elif q.kind == "list" and isinstance(v, str):
            v = parse_csv_list(v, q.cli)
        out[q.name] = v
    return out


def run(args) -> int:
    from ..errors import cli_flags
    from .common import check_outputs, design_argument, print_json
    from .outputs import write_size_plot

    check_outputs(args)  # --plot path before any computing
    with cli_flags(flags(engine.OPTIONS), substitute=True):
        options = options_of(args)
        design = design_argument(args.model)
        progress = None if args.json else (lambda text: print(text, flush=True))
        sized = engine.size_design(design, progress=progress, **options)
    obj = engine.size_json(sized)
    if not sized.feasible:  # the joints that fit, and per failing joint why not: exit 1 (README)
        return _partial(args, obj)
    written = write_size_plot(args, sized.design, sized.result, list(sized.motions), sized.drive_sets,
                              list(sized.bases))
    if args.json:
        print_json({**obj, "files_written": [str(f) for f in written]})
    else:
        print_text(args, sized, obj, written)
    return 0


def print_text(args, sized, obj: dict, written) -> None:
    """The text report of a feasible run: the table fits 100 columns (names below it) unless --wide."""
    from ..report_writer import text_table

    result, design, unconstrained = sized.result, sized.design, sized.unconstrained
    fastest, lr, kinematic, cosized = sized.fastest, sized.loop, sized.kinematic, sized.cosized
    loop = lr is not None
    emit = print if args.wide else _fit  # 100 columns unless --wide (issue 25 item 4)
    emit(f"{result.mode} sizing of {design.name} over {', '.join(result.motions)}; catalog {obj['catalog']}; "
          f"{result.iterations} iteration(s){f', {result.nodes} nodes' if result.mode == 'global' else ''}, "
          f"{result.seconds:.2f} s")
    emit("timed: " + "; ".join(f"{t.motion} {t.law} {t.duration_s:.4g} s" + (f" ({t.how})" if t.how else "")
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
        emit(text_table(["joint", "motor", "gearhead", "ratio", "kg", "peak req", "peak avail", "RMS req", "cont avail",
                          "speed req", "speed avail", "J·N²", "binding", "margin", "limits"], rows, digits=3))
    else:
        emit(text_table(["axis", "ratio", "kg", "peak req/avail", "RMS req/cont", "speed req/avail", "binding",
                          "margin", "limits"], rows, digits=3))
        for joint, j in obj["joints"].items():
            line = f"  {j['axis']} {joint}: {j['motor_name']} ({j['motor']}) + {j['gearhead_name']} ({j['gearhead']})"
            emit(line if len(line) <= 100 else f"  {j['axis']} {joint}: {j['motor_name']} ({j['motor']})\n"
                  f"    + {j['gearhead_name']} ({j['gearhead']})")
    emit(f"total drive mass {obj['total_mass_kg']:.3f} kg (N·m, rad/s, kg·m²; limits: the constraints applied)"
          + (f"; {unconstrained:.3f} kg without the requirements" if isinstance(unconstrained, float) else
             f"; without the requirements: {unconstrained}" if unconstrained is not None else ""))
    reqs = {j: [f"{k} = {str(v).lower() if isinstance(v, bool) else f'{v:g}'}" for k, v in v["requirements"].items()]
            for j, v in obj["joints"].items() if v.get("requirements")}
    for line in _echo(reqs, "requirements"):
        emit(line)
    for name, ses in obj.get("sessions", {}).items():
        emit(f"session {name}: {ses['steps']} (period {ses['period_s']:.4g} s); {ses['assumption']}")
        for joint, tr in ses["winding_transient"].items():
            if tr is not None:
                emit(f"  {joint}: winding transient peak {tr['peak_winding_C']:.4g} °C (max {tr['max_winding_C']:.4g} "
                      f"°C) after {tr['periods']} period(s){'' if tr['steady'] else ', not yet periodic'}")
    statements = {j: (v.get("assumptions") or obj["assumptions"])["statements"] for j, v in obj["joints"].items()}
    for line in _echo(statements, "assumptions"):
        emit(line)
    makers = {j: v.get("manufacturers", obj.get("manufacturers", [])) for j, v in obj["joints"].items()}
    for line in _echo(makers, "manufacturers"):
        emit(line)
    left_out = {j: [f"{k} {n}" for k, n in v.get("excluded", {}).items()] for j, v in obj["joints"].items()}
    for line in _echo(left_out, "drives left out"):
        emit(line)
    for note in obj["notes"]:
        emit(f"note: {note}")
    unchecked = {j: [f"{k.replace('_', ' ')} ({', '.join(f)} not in the catalog)" for k, f in v["unchecked_limits"].items()]
                 for j, v in obj["joints"].items() if v["unchecked_limits"]}
    for line in _echo(unchecked, "limits not checked (no data)"):
        emit(line)
    for joint, v in obj["joints"].items():
        if v["unverified"]:
            emit(f"unverified at {joint}: {', '.join(v['unverified'])} (missing datasheet fields; see --json)")
    placeholders = [j for j, v in obj["joints"].items() if not v["torque_verified"] or v["mass_kg"] is None]
    if placeholders and not sized.options["paper_kits"]:
        emit(f"WARNING: the drives at {', '.join(placeholders)} are placeholders: their mass or peak/RMS torque "
              "capability is not in the catalog, so they were not sized; complete the catalog or drop "
              "--allow-unverified")
    if fastest is not None:
        emit(f"\nfastest motions of these drives (toppra under their envelopes, --max-acc {kinematic.max_acceleration:g}"
              f" rad/s², speed caps):")
        emit(text_table(["motion", "sized for s", "fastest s", "held back by", "repeatable (RMS, thermal)"],
                         [(f.motion, next(t.duration_s for t in result.timings if t.motion == f.motion), f.duration_s,
                           "; ".join(f.binding[:2]) + ("; …" if len(f.binding) > 2 else "") or "—",
                           "yes" if f.repeatable else "no: " + ", ".join(
                               f"{a} {c.binding}" for a, c in f.checks.items() if not c.feasible))
                          for f in fastest], digits=3))
    if loop:
        emit(f"\nloop for --duration-max {lr.duration_max_s:g} s (steps; fastest s under each step's drives):")
        emit(text_table(["step", "action", "sized for", "total kg", "fastest s", "kept", "note"],
                         [(s.step, s.action, "; ".join(f"{t.motion} {t.law} {t.duration_s:.3g} s" for t in s.sized_for),
                           None if s.result is None else s.result.total_mass_kg,
                           ", ".join(f"{n} {v:.3g}" for n, v in s.fastest_s.items()) or "—", s.accepted, s.note)
                          for s in lr.steps], digits=3))
        emit(f"{lr.reason}; {lr.start_mass_kg:.4g} kg at the start, {lr.result.total_mass_kg:.4g} kg final; verified on a "
              "new Context (every sizing check at every sample of the motions sized for; fastest motions re-timed)")
    if cosized is not None:
        from ..actuators.cosize import print_springs

        print_springs(obj["springs"])
    for f in written:
        emit(f"wrote {f}")
    if sized.options["top"] > 1:
        for joint, j in obj["joints"].items():
            emit(f"\n{joint}: top {len(j['top'])} of {j['n_feasible']} feasible")
            emit(text_table(["drive", "ratio", "kg", "J·N²", "margin", "binding"],
                             [(c["drive"], c["ratio"], c["mass_kg"], c["reflected_inertia_kg_m2"], c["margin"],
                               c["binding"]) for c in j["top"]]))


def _partial(args, obj: dict) -> int:
    """Print (or --json) the drives of the joints that fit and, per joint no drive fits, the binding check, the value
    required and the closest drive's shortfall; exit status 1 ("no feasible design")."""
    from ..report_writer import text_table
    from .common import print_json

    if args.json:
        print_json(obj)
        return 1
    emit = print if args.wide else _fit
    emit(f"NO FEASIBLE DESIGN: no drive of the catalog fits {', '.join(obj['infeasible'])}; the other joints' "
          f"drives below carry the design's drive mass at the failing joints"
          + "".join(obj["message"].partition("; the motions")[1:]))
    rows = [(joint, j["drive"], j["ratio"], j["mass_kg"], j["binding"], j["margin"]) for joint, j in obj["joints"].items()]
    if rows:
        emit(text_table(["joint", "drive", "ratio", "kg", "binding", "margin"], rows, digits=3))
        emit(f"drive mass of the joints that fit {obj['total_mass_kg']:.3f} kg")
    emit(text_table(["failing joint", "binding", "required", "available", "shortfall", "unit", "closest drive"],
                     [(joint, v["binding"], v.get("required"), v.get("available"), v.get("shortfall"), v.get("unit"),
                       v.get("closest")) for joint, v in obj["infeasible"].items()], digits=4))
    for joint, v in obj["infeasible"].items():
        emit(f"{joint}: {v['message']}")
    return 1


def _fit(text: str = "", width: int = 100) -> None:
    """Print text with every line wrapped to `width` columns: at '; ' where it can, else at spaces; continuations
    indented; lines that fit (tables) untouched."""
    import re
    import textwrap

    for line in str(text).split("\n"):
        indent = " " * (len(line) - len(line.lstrip())) + "  "
        parts, out = line.split("; "), []
        for part in parts:
            if out and len(out[-1]) + 2 + len(part) <= width:
                out[-1] += "; " + part
            else:
                out.append(part if not out else indent + part)
        for piece in out:  # a number keeps its unit ("100 °C" never split)
            glued = re.sub(r"(\d) (?=°C|N·m|kg|rad/s|s\b|V\b|A\b)", "\\1\0", piece)
            print(piece if len(piece) <= width else textwrap.fill(glued, width, subsequent_indent=indent + "  ",
                                                                  break_long_words=False, break_on_hyphens=False
                                                                  ).replace("\0", " "))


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


