"""`exo-opt design check MODEL|DESIGN.toml`: validate a design file and summarise what it describes."""

from __future__ import annotations


def add_arguments(p) -> None:
    sub = p.add_subparsers(dest="design_command", metavar="ACTION")
    sub.required = True
    c = sub.add_parser("check", help="validate a design file: joints, bodies, actuators, total mass, static torques",
                       description="Validate a design file against its model and print its joints (with limits), "
                                   "bodies (with masses), actuators, total mass and the static torque that holds "
                                   "each motion's end pose.")
    c.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    c.add_argument("--json", action="store_true", help="one JSON object on stdout")
    from .common import declare_api

    declare_api(c, "exo_opt.api:design_check")


def run(args) -> int:
    import sys

    from ..report_writer import text_table
    from .common import api_call, print_json

    s = api_call(args)
    for w in s["warnings"]:
        print(f"exo-opt design check: warning: {w}", file=sys.stderr)
    if args.json:
        print_json(s)
        return 0
    gravity = "(" + ", ".join(f"{g:g}" for g in s["gravity_m_s2"]) + ")"
    print(f"design {s['model']} ({s['design']}): model {s['model_file']}, gravity {gravity} m/s²")
    print(text_table(["joint", "type", "lower", "upper", "unit", "actuator"],
                     [(j["joint"], j["type"], j["lower"], j["upper"], j["unit"], j["actuator"] or "passive")
                      for j in s["joints"]], 1))
    print()
    print(text_table(["body", "mass kg"], list(s["bodies_kg"].items()), 3))
    print(f"total mass {s['total_mass_kg']:.3f} kg")
    if s["actuators"]:
        print()
        print(text_table(["actuator", "joint", "drive body", "site", "drive kg"],
                         [(a["label"], a["joint"], a["drive_body"], a["site"], a["drive_mass_kg"])
                          for a in s["actuators"]], 3))
    if s["springs"]:
        print()
        print(text_table(["spring", "kind", "joint", "part", "stiffness", "unit", "kg", "max defl", "max load",
                          "auto bounds"],
                         [(x["name"], x["kind"], x["axis"], x["part"] or "—", x["stiffness"], x["stiffness_unit"],
                           x["mass_kg"], x["max_deflection"], x["max_load"], "yes" if x["co_selected"] else "no")
                          for x in s["springs"]], 4))
        print("(spring torques are taken out of the static and motion torques below; deflection in rad or m, load "
              "in N·m or N)")
    if s["motions_checked"]:
        print("\nmotions timed and checked as `exo-opt torques` runs them: " + ", ".join(
            f"{name} ({c['timing']}, {c['duration_s']:.3g} s)" for name, c in s["motions_checked"].items()))
    unit = {j["joint"]: ("N" if j["type"] == "prismatic" else "N·m") for j in s["joints"]}
    for name, tau in s["static_torque_at_end_Nm"].items():
        if set(unit.values()) == {"N·m"}:
            print(f"\nstatic torque holding the end pose of {name} (N·m):")
            print(text_table(["joint", "N·m"], list(tau.items()), 3))
        else:  # a prismatic joint holds with a force (N); the JSON key keeps its name, each joint its unit
            print(f"\nstatic torque (N·m) or force (N, prismatic joints) holding the end pose of {name}:")
            print(text_table(["joint", "value", "unit"], [(j, t, unit[j]) for j, t in tau.items()], 3))
    return 0
