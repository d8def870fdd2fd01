"""`exo-opt synth lan`: multi-start dimensional synthesis of the lan shoulder (seed 004), beside Table 2."""

from __future__ import annotations


def add_arguments(p) -> None:
    from ...commands.common import Number
    from . import mechanism as lan
    from .synthesis import MAX_SEED, MAX_STARTS, STROKE_RANGE_M

    p.add_argument("--motor-force", type=Number(0.0, lan.MAX_MOTOR_FORCE_N, "N", lo_open=True), default=890.0, dest="motor_force_N",
                   help=f"motor force limit (N, up to {lan.MAX_MOTOR_FORCE_N:g}; default 890 = Haydon size 23)")
    lo, hi = (v / lan.MM for v in STROKE_RANGE_M)
    p.add_argument("--stroke", type=Number(lo, hi, "mm"), default=63.0, dest="stroke_mm", help=f"motor stroke (mm, {lo:g}..{hi:g}; default 63)")
    p.add_argument("--starts", type=Number(0, MAX_STARTS, "starts", whole=True), default=12,
                   help=f"Latin-hypercube starts per chain besides Table 2 (0..{MAX_STARTS}; default 12)")
    p.add_argument("--seed", type=Number(0, MAX_SEED, whole=True), default=0, help="random seed of the starts (0..2^32-1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.lan.cmd_synth:synth")


def result_dict(res, settings) -> dict:
    """Optimum beside Table 2: parameters (mm, deg), objective at both, local run from Table 2."""
    from . import mechanism as lan
    from . import synthesis as syn

    t2 = lan.table2_design()
    return {
        "settings": {"motor_force_N": settings.force_n, "stroke_mm": settings.stroke_m / lan.MM,
                     "joint_margin_deg": settings.joint_margin_deg, "pitch_margin_deg": settings.pitch_margin_deg,
                     "starts_per_chain": settings.starts + 1},
        "objective": "J = min over ROM of Q_p (theta_y = 0) + min over ROM of tau_y, N·m",
        "optimum": res.design.as_table(),
        "table2": t2.as_table(),
        "optimum_summary": syn.summary(res.design, settings),
        "table2_summary": syn.summary(t2, settings),
        "runs": [{"chain": c, "start": r.start, "min_torque_Nm": r.objective_nm, "feasible": r.feasible} for c, r in res.runs],
    }  # fmt: skip


def synth(motor_force_N: float = 890.0, stroke_mm: float = 63.0, starts: int = 12, seed: int = 0) -> dict:
    """The optimum beside Table 2 (result_dict) for a motor force limit (N), stroke (mm), Latin-hypercube starts per
    chain and seed: the engine entry of `exo-opt synth lan` and exo_opt.synthesize("lan", ...) (Device.api)."""
    import numpy as np

    from ...errors import ExoOptError, cli_flags
    from . import synthesis as syn

    for flag, value, hi in (("--starts", starts, syn.MAX_STARTS), ("--seed", seed, syn.MAX_SEED)):
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= hi:
            raise ExoOptError(f"{flag} {value!r}: give a whole number in [0, {hi:,}]")
    for flag, value, unit in (("--motor-force", motor_force_N, "N"), ("--stroke", stroke_mm, "mm")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ExoOptError(f"{flag} {value!r}: give a number of {unit}")  # True was taken as 1 N, "63" a TypeError
    settings = syn.SynthSettings(force_n=float(motor_force_N), stroke_m=float(stroke_mm) * 1e-3, starts=starts,
                                 seed=seed)
    with cli_flags({"force_n": "--motor-force", "stroke_m": "--stroke"}):
        return result_dict(syn.synthesize(settings), settings)


def run(args) -> int:
    from ...commands.common import api_call, print_json
    from ...report_writer import text_table

    out = api_call(args)
    if args.json:
        print_json(out)
        return 0
    rows = [(k, out["table2"][k], out["optimum"][k]) for k in out["optimum"]]
    o, t = out["optimum_summary"], out["table2_summary"]
    for chain in ("pitch", "yaw"):
        rows.append((f"{chain} ROM-min torque (N·m)", t[chain]["min_torque_Nm"], o[chain]["min_torque_Nm"]))
        rows.append((f"{chain} ROM-mean torque (N·m)", t[chain]["mean_nm"], o[chain]["mean_nm"]))
        rows.append((f"{chain} stroke used (mm)", t[chain]["D_range_mm"], o[chain]["D_range_mm"]))
        rows.append((f"{chain} feasible", t[chain]["feasible"], o[chain]["feasible"]))
    rows.append(("objective J (N·m)", t["objective_Nm"], o["objective_Nm"]))
    print(f"lan synthesis: F = {args.motor_force_N:g} N, stroke = {args.stroke_mm:g} mm "
          f"({out['settings']['starts_per_chain']} starts per chain)")
    print(text_table(["parameter", "Table 2", "optimum"], rows))
    return 0
