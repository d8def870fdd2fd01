"""`exo-opt catalog list|show|drives|import-mgdb`: browse the drive catalog, or import MGDB into it.

- list [--kind motor|gearhead] [--manufacturer M] [--type BLDC|DC|planetary|...] [--max-mass-kg X]
  [--min-cont-torque-Nm Y] [--json]: parts with their main ratings (motor: continuous / peak torque at
  the shaft under the drive assumptions; gearhead: its rated torques).
- show PART_ID [--json]: every value of a part (by id or part number) with its SI unit and source.
- drives --motor ID [--json]: the compatible gearheads with the drive's mass, ratio, peak and
  continuous output torque, speed limit and reflected inertia.
- import-mgdb DIR --out FILE: convert MGDB's CSV files into a compact catalog (exo_opt.actuators.mgdb).
"""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import ExoOptError

# list filters: beyond these no catalog part exists (the catalog's own plausibility bounds are in catalog.py)
MAX_FILTER_MASS_KG = 1000.0
MAX_FILTER_TORQUE_NM = 1e5


def _common(p, assumptions: bool = False) -> None:
    from .size import option_type

    p.add_argument("--catalog", type=Path, default=None, help="a catalog file (default: the packaged one)")
    if assumptions:
        p.add_argument("--max-winding-C", type=option_type("--max-winding-C"), default=None, dest="max_winding_C",
                       help="max winding temperature, °C, for every motor (default: the catalog's, else BLDC 125, DC 100)")
        p.add_argument("--peak-current-A", type=option_type("--peak-current-A"), default=None, dest="peak_current_A",
                       help="drive electronics' peak current, A (default: 2 x the motor's continuous current)")
        p.add_argument("--peak-current-multiple", type=option_type("--peak-current-multiple"), default=None,
                       help="peak current as a multiple of the continuous current (default 2)")
        p.add_argument("--supply-V", type=option_type("--supply-V"), default=None, dest="supply_V",
                       help="supply voltage, V (default: each motor's nominal voltage)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def add_arguments(p) -> None:
    from .common import Number

    sub = p.add_subparsers(dest="catalog_command", metavar="ACTION")
    sub.required = True
    q = sub.add_parser("list", help="list motors or gearheads, filtered", description="list motors or gearheads, filtered")
    q.add_argument("--kind", choices=("motor", "gearhead"), default="motor", help="which parts (default motor)")
    q.add_argument("--manufacturer", default=None, help="e.g. Maxon, Faulhaber, T-motor (case-insensitive)")
    q.add_argument("--type", default=None, help="motor: BLDC or DC; gearhead: planetary, spur, ...")
    q.add_argument("--max-mass-kg", type=Number(0.0, MAX_FILTER_MASS_KG, "kg"), default=None,
                   help=f"only parts at most this heavy, kg (0 to {MAX_FILTER_MASS_KG:g})")
    q.add_argument("--min-cont-torque-Nm", type=Number(0.0, MAX_FILTER_TORQUE_NM, "N·m"), default=None,
                   help="only parts with at least this continuous torque, N·m (motor: at the shaft; gearhead: rated output)")
    q.add_argument("--limit", type=Number(1, None, "rows", whole=True), default=None,
                   help="print at most N rows (text output)")
    _common(q, assumptions=True)
    q.set_defaults(_catalog_run=_list)
    s = sub.add_parser("show", help="every value of one part with unit and source",
                       description="every value of one part (id or part number) with unit and source")
    s.add_argument("part", metavar="PART_ID", help="a part id (MM_267121) or part number (267121)")
    _common(s, assumptions=True)
    s.set_defaults(_catalog_run=_show)
    d = sub.add_parser("drives", help="the gearheads a motor mounts on, as drives",
                       description="the gearheads a motor mounts on, with the drive's mass, ratio and output torques")
    d.add_argument("--motor", required=True, help="motor id or part number")
    _common(d, assumptions=True)
    d.set_defaults(_catalog_run=_drives)
    m = sub.add_parser("import-mgdb", help="convert MGDB's CSV files into a catalog file",
                       description="convert the MGDB motor-gearbox database (CSV files) into a compact catalog file")
    m.add_argument("directory", type=Path, metavar="DIR", help="the MGDB folder (holding Maxon/, Faulhaber/, ...)")
    m.add_argument("--out", type=Path, required=True, metavar="FILE", help="the catalog file to write (.toml)")
    m.add_argument("--json", action="store_true", help="one JSON object on stdout")
    m.set_defaults(_catalog_run=_import)


def run(args) -> int:
    return args._catalog_run(args)


def _assumptions(args):
    from ..actuators.drive import DEFAULT_PEAK_CURRENT_MULTIPLE, DriveAssumptions

    multiple = args.peak_current_multiple
    if multiple is not None and args.peak_current_A is not None:
        raise ExoOptError("give either --peak-current-A or --peak-current-multiple, not both")
    try:
        return DriveAssumptions(args.max_winding_C, args.peak_current_A,
                                DEFAULT_PEAK_CURRENT_MULTIPLE if multiple is None else multiple, args.supply_V)
    except ExoOptError as exc:
        raise ExoOptError(f"{exc} (--max-winding-C, --peak-current-A, --peak-current-multiple, --supply-V)") from None


# the drive assumptions: options of motors only (`catalog list --kind gearhead` refuses them)
_MOTOR_ONLY = (("--max-winding-C", "max_winding_C"), ("--peak-current-A", "peak_current_A"),
               ("--peak-current-multiple", "peak_current_multiple"), ("--supply-V", "supply_V"))


def _part_id(option: str, text: str) -> str:
    """A part id or part number as given, refused when empty (it would match nothing or anything)."""
    if not text.strip():
        raise ExoOptError(f"{option} is empty; give a part id (MM_267121) or part number (267121), "
                          "see `exo-opt catalog list`")
    return text


def _norm(text: str) -> str:
    from ..actuators.sizing import normalized_name

    return normalized_name(text)


def _g(x) -> str:
    """A value for the terminal: 6 significant digits, '—' for unknown."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def _table(headers, rows) -> str:
    cells = [list(headers)] + [[_g(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = []
    for n, row in enumerate(cells):
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fnum(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _list(args) -> int:
    import numpy as np

    from ..actuators.catalog import load_catalog
    from ..actuators.drive import motor_ratings
    from .common import print_json

    max_mass, min_cont = args.max_mass_kg, args.min_cont_torque_Nm  # ranges checked by their argparse types
    if args.kind == "gearhead":
        given = [opt for opt, dest in _MOTOR_ONLY if getattr(args, dest) is not None]
        if given:
            raise ExoOptError(f"{', '.join(given)}: drive assumptions for motors, which do not apply to "
                              "--kind gearhead; drop them, or list motors (--kind motor)")
    assumptions = _assumptions(args)
    cat = load_catalog(args.catalog)
    rows = cat.motors if args.kind == "motor" else cat.gearheads
    if args.type is not None:
        types = sorted({r.type for r in rows if r.type})
        if _norm(args.type) not in {_norm(t) for t in types}:
            raise ExoOptError(f"--type {args.type!r}: the catalog's {args.kind}s are of type {', '.join(types)}")
    mans = sorted({r.manufacturer for r in rows if r.manufacturer})
    if args.manufacturer is not None and _norm(args.manufacturer) not in {_norm(m) for m in mans}:
        raise ExoOptError(f"--manufacturer {args.manufacturer!r}: the catalog's manufacturers are {', '.join(mans)}")
    mi, gi = cat.pairs()
    if args.kind == "motor":
        rat = motor_ratings(rows, assumptions)
        n_gear = np.bincount(mi, minlength=len(rows))
        cont, peak, mass = rat["continuous_torque"], rat["peak_torque"], rat["mass"]
    else:
        n_gear = np.bincount(gi, minlength=len(rows))
        cont = np.array([np.nan if g.max_continuous_torque is None else g.max_continuous_torque for g in rows])
        peak = np.array([np.nan if g.max_intermittent_torque is None else g.max_intermittent_torque for g in rows])
        mass = np.array([np.nan if g.mass is None else g.mass for g in rows])
    keep = np.ones(len(rows), bool)
    if args.manufacturer is not None:
        keep &= np.array([_norm(r.manufacturer) == _norm(args.manufacturer) for r in rows])
    if args.type is not None:
        keep &= np.array([_norm(r.type) == _norm(args.type) for r in rows])
    with np.errstate(invalid="ignore"):
        if max_mass is not None:
            keep &= mass <= max_mass  # unknown mass (NaN) never passes a mass filter
        if min_cont is not None:
            keep &= cont >= min_cont
    idx = np.flatnonzero(keep)
    parts = []
    for i in idx:
        r = rows[i]
        item = {"id": r.id, "manufacturer": r.manufacturer, "part_number": r.part_number, "type": r.type,
                "mass_kg": _fnum(mass[i]), "continuous_torque_Nm": _fnum(cont[i]), "peak_torque_Nm": _fnum(peak[i])}
        if args.kind == "motor":
            item.update(nominal_voltage_V=r.nominal_voltage, compatible_gearheads=int(n_gear[i]),
                        max_winding_C=_fnum(rat["max_winding_C"][i]))
        else:
            item.update(ratio=r.ratio, efficiency=r.efficiency, motors_mounting=int(n_gear[i]))
        parts.append(item)
    if args.json:
        print_json({"catalog": str(cat.path), "kind": args.kind, "count": len(parts),
                    "assumptions": assumptions.as_dict() if args.kind == "motor" else None, "parts": parts})
        return 0
    if args.kind == "motor":
        head = ["id", "manufacturer", "type", "V", "kg", "cont N·m", "peak N·m", "gearheads"]
        table = [(p["id"], p["manufacturer"], p["type"], p["nominal_voltage_V"], p["mass_kg"],
                  p["continuous_torque_Nm"], p["peak_torque_Nm"], p["compatible_gearheads"]) for p in parts]
    else:
        head = ["id", "manufacturer", "type", "ratio", "kg", "cont N·m", "peak N·m", "efficiency", "motors"]
        table = [(p["id"], p["manufacturer"], p["type"], p["ratio"], p["mass_kg"], p["continuous_torque_Nm"],
                  p["peak_torque_Nm"], p["efficiency"], p["motors_mounting"]) for p in parts]
    shown = table[: args.limit] if args.limit else table
    print(f"{len(parts)} {args.kind}s of {len(rows)} in {cat.path}" +
          (f" (first {len(shown)} shown)" if len(shown) < len(table) else ""))
    if args.kind == "motor":
        print("torques at the motor shaft; " + "; ".join(assumptions.describe()[:3]))
    print(_table(head, shown))
    return 0


def _show(args) -> int:
    from ..actuators.catalog import Motor, part_fields, part_kind
    from ..actuators.drive import motor_ratings
    from .common import print_json

    _part_id("PART_ID", args.part)
    assumptions = _assumptions(args)
    from ..actuators.catalog import load_catalog

    cat = load_catalog(args.catalog)
    found = cat.find(args.part)
    if not found:
        raise ExoOptError(f"no part with id or part number {args.part!r} in {cat.path}; "
                          "see `exo-opt catalog list` (ids look like MM_267121, FH_2264W012BP4, EC32flat-267121)")
    mi, gi = cat.pairs()
    out = []
    for row in found:
        kind = part_kind(row)
        item = {"kind": kind, "id": row.id, "row": row.row, "name": row.name, "manufacturer": row.manufacturer,
                "part_number": row.part_number, "type": row.type, "family": row.family, "notes": row.notes,
                "fields": part_fields(row)}
        if isinstance(row, Motor):
            i = cat._motor_index[row.id]
            rat = motor_ratings([row], assumptions)
            item["compatible_gearheads"] = int((mi == i).sum())
            item["derived"] = {
                "continuous_torque": {"value": _fnum(rat["continuous_torque"][0]), "unit": "N·m"},
                "peak_torque": {"value": _fnum(rat["peak_torque"][0]), "unit": "N·m"},
                "no_load_speed_at_supply": {"value": _fnum(rat["no_load_speed"][0]), "unit": "rad/s"},
                "line_torque": {"value": _fnum(rat["line_torque"][0]), "unit": "N·m"},
                "max_winding_temperature": {"value": _fnum(rat["max_winding_C"][0]), "unit": "°C"},
            }
            item["assumptions"] = assumptions.as_dict()
        elif kind == "gearhead":
            item["motors_mounting"] = int((gi == cat._gear_index[row.id]).sum())
        out.append(item)
    if args.json:
        print_json({"catalog": str(cat.path), "query": args.part, "parts": out})
        return 0
    for k, item in enumerate(out):
        if k:
            print()
        print(f"{item['kind']} {item['id']} ({item['row']})")
        for key in ("name", "manufacturer", "part_number", "type", "family", "notes"):
            if item[key]:
                print(f"  {key}: {item[key]}")
        rows = [(n, e["value"], e["unit"], e.get("source") or "", e["status"] + (f"; {e['note']}" if "note" in e else ""))
                for n, e in item["fields"].items() if e["status"] != "unknown"]
        print(_table(["field", "value", "unit", "source", "status"], rows))
        unknown = [n for n, e in item["fields"].items() if e["status"] == "unknown"]
        if unknown:
            print(f"  unknown: {', '.join(unknown)}")
        if "derived" in item:
            print("  derived under the assumptions (" + "; ".join(assumptions.describe()[:3]) + "):")
            for n, e in item["derived"].items():
                print(f"    {n}: {_g(e['value'])} {e['unit']}")
            print(f"  compatible gearheads: {item['compatible_gearheads']}")
        if "motors_mounting" in item:
            print(f"  motors mounting it: {item['motors_mounting']}")
    return 0


def _drives(args) -> int:
    import numpy as np

    from ..actuators.catalog import Motor
    from ..actuators.drive import RATINGS_REQUIRED, Drive, drive_arrays
    from .common import print_json

    _part_id("--motor", args.motor)
    assumptions = _assumptions(args)
    from ..actuators.catalog import load_catalog

    cat = load_catalog(args.catalog)
    motors = [r for r in cat.find(args.motor) if isinstance(r, Motor)]
    if not motors:
        raise ExoOptError(f"--motor {args.motor!r}: no motor with that id or part number in {cat.path}; "
                          "see `exo-opt catalog list`")
    if len(motors) > 1:
        raise ExoOptError(f"--motor {args.motor!r} names {len(motors)} motors ({', '.join(m.id for m in motors)}); "
                          "give one id")
    motor = motors[0]
    mi, gi = cat.pairs()
    i = cat._motor_index[motor.id]
    gears = [cat.gearheads[j] for j in gi[mi == i]]
    rows = []
    if gears:
        arr = drive_arrays([Drive(motor, g, assumptions) for g in gears], assumptions=assumptions, exclude_unknown=False)
        order = np.argsort(arr.ratio, kind="stable")
        for k in order:
            missing = [c for c in RATINGS_REQUIRED if not arr.known[c][k]]
            rows.append({
                "gearhead": gears[k].id, "ratio": float(arr.ratio[k]),
                "mass_kg": _fnum(arr.mass[k]),
                "peak_torque_Nm": _fnum(arr.peak_torque[k]) if arr.known["peak_torque"][k] else None,
                "continuous_torque_Nm": _fnum(arr.continuous_torque[k]) if arr.known["rms_torque"][k] else None,
                "speed_limit_rad_s": _fnum(arr.speed_limit[k]) if arr.known["peak_speed"][k] else None,
                "reflected_inertia_kg_m2": _fnum(arr.reflected_inertia[k]) if arr.known["reflected_inertia"][k] else None,
                "efficiency": _fnum(arr.efficiency[k]),
                "usable": not missing,
                "unknown": [m.replace("rms_torque", "continuous_torque") for m in missing],
            })
    if args.json:
        print_json({"catalog": str(cat.path), "motor": motor.id, "count": len(rows),
                    "assumptions": assumptions.as_dict(), "drives": rows})
        return 0
    if not rows:
        print(f"motor {motor.id}: no compatible gearhead in {cat.path}")
        return 0
    print(f"motor {motor.id}: {len(rows)} compatible gearheads; output torques under: "
          + "; ".join(assumptions.describe()[:3]))
    print(_table(["gearhead", "ratio", "kg", "peak N·m", "cont N·m", "speed rad/s", "J·N² kg·m²", "usable"],
                 [(r["gearhead"], r["ratio"], r["mass_kg"], r["peak_torque_Nm"], r["continuous_torque_Nm"],
                   r["speed_limit_rad_s"], r["reflected_inertia_kg_m2"],
                   "yes" if r["usable"] else "no: " + ", ".join(r["unknown"]) + " unknown") for r in rows]))
    return 0


def _import(args) -> int:
    from ..actuators.mgdb import import_mgdb
    from .common import print_json

    summary = import_mgdb(args.directory, args.out)
    if args.json:
        print_json(summary.as_dict())
        return 0
    d = summary.as_dict()
    print(f"wrote {args.out}: {d['total_motors']} motors, {d['total_gearheads']} gearheads, "
          f"{d['total_pairs']} compatible pairs")
    for man in sorted(d["motors"]):
        print(f"  {man}: {d['motors'][man]} motors, {d['gearheads'].get(man, 0)} gearheads, {d['pairs'].get(man, 0)} pairs")
    for note in d["notes"]:
        print(f"  note: {note}")
    return 0
