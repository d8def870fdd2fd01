"""`exo-opt springs ntu4`: zero-free-length spring design of the ntu4 exoskeleton for one person.

Picks catalog springs K1-K3 inside the admissible ranges (eqs. (44)-(46), 000_c8f17a81b6bcec40.txt),
solves the design conditions (27)-(28), (34)-(37), (41)-(43) for the attachment lengths, and
checks on the Drake model that the exoskeleton's joint torques equal the free-weight torques.
"""

from __future__ import annotations

from ...errors import ExoOptError, cli_flags

MODELS = ("ntu4",)
_CUSTOM = (("tbw_kg", "--tbw"), ("upper_arm_mm", "--upper-arm"), ("forearm_mm", "--forearm"),
           ("com_upper_mm", "--com-upper"), ("com_forearm_mm", "--com-forearm"))


def add_arguments(p) -> None:
    from ...anthropometry import measure_range
    from ...commands.common import Number
    from .springs import MAX_PAYLOAD_KG

    def measure(key):
        lo, hi, unit = measure_range(key)
        return Number(lo, hi, unit, lo_open=lo == 0.0)

    p.add_argument("model", help="device model (only ntu4 has springs)")
    p.add_argument("--subject", help="named subject: male, female (Table 2), small, mid, large (Table 11)")
    p.add_argument("--tbw", type=measure("tbw_kg"), dest="tbw_kg", help="custom subject: total body weight, kg")
    p.add_argument("--upper-arm", type=measure("upper_arm_mm"), dest="upper_arm_mm", help="custom subject: shoulder-elbow length r_SE, mm")
    p.add_argument("--forearm", type=measure("forearm_mm"), dest="forearm_mm", help="custom subject: elbow-palm length r_EH, mm")
    p.add_argument("--com-upper", type=measure("com_upper_mm"), dest="com_upper_mm", help="custom subject: shoulder -> upper-arm CoM, mm")
    p.add_argument("--com-forearm", type=measure("com_forearm_mm"), dest="com_forearm_mm", help="custom subject: elbow -> forearm CoM, mm")
    p.add_argument("--payload", type=Number(0.0, MAX_PAYLOAD_KG, "kg", lo_open=True), required=True, dest="payload_kg",
                   help=f"dumbbell mass to emulate, kg (up to {MAX_PAYLOAD_KG:g})")
    p.add_argument("--catalog", help="spring catalog CSV (name,rate_N_per_mm); default: the thesis's SPEC springs")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.ntu4.cmd_springs:springs")


def resolve_subject(name: str | None, measures: dict):
    """The subject named `name`, or built from the five custom measures (kg, mm; keys of _CUSTOM)."""
    from ...anthropometry import make_subject, subject

    given = [flag for attr, flag in _CUSTOM if measures.get(attr) is not None]
    if name is not None:
        if given:
            raise ExoOptError(f"give either --subject or the custom measures, not both (got --subject and {', '.join(given)})")
        return subject(name)
    if len(given) != len(_CUSTOM):
        missing = [flag for attr, flag in _CUSTOM if measures.get(attr) is None]
        raise ExoOptError(f"give --subject NAME or all of --tbw --upper-arm --forearm --com-upper --com-forearm "
                          f"(missing {', '.join(missing)})")
    return make_subject("custom", *(measures[attr] for attr, _ in _CUSTOM))


def springs(design: str = "ntu4", subject: str | None = None, payload_kg: float | None = None, catalog=None,
            tbw_kg=None, upper_arm_mm=None, forearm_mm=None, com_upper_mm=None, com_forearm_mm=None) -> dict:
    """The spring design (`result`) of a named subject, or (subject None) of the five custom measures, for a
    payload (kg): the engine entry of `exo-opt springs ntu4` and exo_opt.design_springs (Device.api). design: the
    device model (the command's MODEL)."""
    if design not in MODELS:
        raise ExoOptError(f"model {design!r} has no spring design; spring models: {', '.join(MODELS)}")
    subj = resolve_subject(subject, dict(tbw_kg=tbw_kg, upper_arm_mm=upper_arm_mm, forearm_mm=forearm_mm,
                                         com_upper_mm=com_upper_mm, com_forearm_mm=com_forearm_mm))
    with cli_flags({"payload_kg": "--payload"}):
        return result(subj, payload_kg, catalog)


def result(subj, payload_kg: float, catalog_path=None) -> dict:
    """The JSON-able design report of one subject and payload."""
    from . import model as ntu4
    from .spring_catalog import design_for, load_catalog

    catalog = load_catalog(catalog_path) if catalog_path else None
    d, ranges = design_for(subj, payload_kg, catalog)
    return {
        "model": "ntu4",
        "seed": "000_c8f17a81b6bcec40.txt",
        "subject": subj.as_mm_dict(),
        "payload_kg": payload_kg,
        "springs_N_per_mm": d.rates.as_N_per_mm(),
        "admissible_N_per_mm": {k: {"min": r.lo / 1000, "max": r.hi / 1000} for k, r in ranges.items()},
        "adjustments_mm": d.adjustments_mm(),
        "torque_check": ntu4.torque_check(ntu4.load(), d),
    }


def run(args) -> int:
    from ...commands.common import api_call, print_json
    from ...report_writer import text_table

    res = api_call(args)
    if args.json:
        print_json(res)
        return 0
    s = res["subject"]
    print(f"ntu4 springs for {s['name']} (TBW {s['tbw_kg']:g} kg, m_u {s['m_u_kg']:.3f} kg, m_f {s['m_f_kg']:.3f} kg, "
          f"r_SE {s['upper_arm_mm']:g} mm, r_EH {s['forearm_mm']:g} mm), payload {res['payload_kg']:g} kg")
    k = res["springs_N_per_mm"]
    rows = [(name, k[name], res["admissible_N_per_mm"][name]["min"], res["admissible_N_per_mm"][name]["max"]) for name in k]
    print(text_table(["spring", "K N/mm", "min N/mm", "max N/mm"], rows))
    print()
    rows = [(ex, key, v) for ex, lengths in res["adjustments_mm"].items() for key, v in lengths.items()]
    print(text_table(["exercise", "length", "mm"], rows, digits=2))
    print()
    rows = [(ex, c["joint"], f"{c['angles_deg'][0]:g}-{c['angles_deg'][-1]:g}", max(abs(x) for x in c["free_weight_Nm"]),
             f"{c['max_abs_diff_Nm']:.1e}") for ex, c in res["torque_check"].items()]
    print(text_table(["exercise", "joint", "angles deg", "peak free-weight N·m", "max |exo - free| N·m"], rows))
    return 0
