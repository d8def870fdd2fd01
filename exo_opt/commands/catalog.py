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

from ..runs import MAX_FILTER_MASS_KG, MAX_FILTER_TORQUE_NM  # the list filters' ranges


def _common(p, assumptions: bool = False) -> None:
    from ..sizing_quantities import ASSUMPTIONS  # the drive options, declared once (as `size` takes them)

    p.add_argument("--catalog", type=Path, default=None, help="a catalog file (default: the packaged one)")
    if assumptions:
        for q in ASSUMPTIONS:  # one value for every motor here
            p.add_argument(q.cli, type=q, default=None, dest=q.name, help=f"{q.help}, every motor; {q.describe()}")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def add_arguments(p) -> None:
    from .common import Number, declare_api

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
    declare_api(q, "exo_opt.api:catalog_list", outputs=("limit",))  # --limit: rows of the text table
    s = sub.add_parser("show", help="every value of one part with unit and source",
                       description="every value of one part (id or part number) with unit and source")
    s.add_argument("part", metavar="PART_ID", help="a part id (MM_267121) or part number (267121)")
    _common(s, assumptions=True)
    s.set_defaults(_catalog_run=_show)
    declare_api(s, "exo_opt.api:catalog_show")
    d = sub.add_parser("drives", help="the gearheads a motor mounts on, as drives",
                       description="the gearheads a motor mounts on, with the drive's mass, ratio and output torques")
    d.add_argument("--motor", required=True, help="motor id or part number")
    _common(d, assumptions=True)
    d.set_defaults(_catalog_run=_drives)
    declare_api(d, "exo_opt.api:catalog_drives")
    m = sub.add_parser("import-mgdb", help="convert MGDB's CSV files into a catalog file",
                       description="convert the MGDB motor-gearbox database (CSV files) into a compact catalog file")
    m.add_argument("directory", type=Path, metavar="DIR", help="the MGDB folder (holding Maxon/, Faulhaber/, ...)")
    m.add_argument("--out", type=Path, required=True, metavar="FILE", help="the catalog file to write (.toml)")
    m.add_argument("--json", action="store_true", help="one JSON object on stdout")
    m.set_defaults(_catalog_run=_import)
    declare_api(m, "exo_opt.api:catalog_import_mgdb")


def run(args) -> int:
    from .common import api_call, print_json

    view = api_call(args)
    if args.json:
        print_json(view)
        return 0
    return args._catalog_run(args, view)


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


def _list(args, view) -> int:
    parts, assumptions = view.json["parts"], view.assumptions
    if args.kind == "motor":
        head = ["id", "manufacturer", "type", "V", "kg", "cont N·m", "peak N·m", "gearheads"]
        table = [(p["id"], p["manufacturer"], p["type"], p["nominal_voltage_V"], p["mass_kg"],
                  p["continuous_torque_Nm"], p["peak_torque_Nm"], p["compatible_gearheads"]) for p in parts]
    else:
        head = ["id", "manufacturer", "type", "ratio", "kg", "cont N·m", "peak N·m", "efficiency", "motors"]
        table = [(p["id"], p["manufacturer"], p["type"], p["ratio"], p["mass_kg"], p["continuous_torque_Nm"],
                  p["peak_torque_Nm"], p["efficiency"], p["motors_mounting"]) for p in parts]
    shown = table[: args.limit] if args.limit else table
    print(f"{len(parts)} {args.kind}s of {view.total} in {view.json['catalog']}" +
          (f" (first {len(shown)} shown)" if len(shown) < len(table) else ""))
    if args.kind == "motor":
        print("torques at the motor shaft; " + "; ".join(assumptions.describe()[:3]))
    print(_table(head, shown))
    return 0


def _show(args, view) -> int:
    out, assumptions = view.json["parts"], view.assumptions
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


def _drives(args, view) -> int:
    rows, assumptions, motor, path = view.json["drives"], view.assumptions, view.json["motor"], view.json["catalog"]
    if not rows:
        print(f"motor {motor}: no compatible gearhead in {path}")
        return 0
    print(f"motor {motor}: {len(rows)} compatible gearheads; output torques under: "
          + "; ".join(assumptions.describe()[:3]))
    print(_table(["gearhead", "ratio", "kg", "peak N·m", "cont N·m", "speed rad/s", "J·N² kg·m²", "usable"],
                 [(r["gearhead"], r["ratio"], r["mass_kg"], r["peak_torque_Nm"], r["continuous_torque_Nm"],
                   r["speed_limit_rad_s"], r["reflected_inertia_kg_m2"],
                   "yes" if r["usable"] else "no: " + ", ".join(r["unknown"]) + " unknown") for r in rows]))
    return 0


def _import(args, summary) -> int:
    d = summary.as_dict()
    print(f"wrote {args.out}: {d['total_motors']} motors, {d['total_gearheads']} gearheads, "
          f"{d['total_pairs']} compatible pairs")
    for man in sorted(d["motors"]):
        print(f"  {man}: {d['motors'][man]} motors, {d['gearheads'].get(man, 0)} gearheads, {d['pairs'].get(man, 0)} pairs")
    for note in d["notes"]:
        print(f"  note: {note}")
    return 0
