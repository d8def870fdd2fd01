"""`exo-opt synth lan`: multi-start dimensional synthesis of the lan shoulder (seed 004), beside Table 2."""

from __future__ import annotations


def add_arguments(p) -> None:
    from ...quantities import add_argument
    from .synthesis import QUANTITIES

    for q in QUANTITIES:  # declared once (synthesis.QUANTITIES): type, range, unit and help
        add_argument(p, q, f"; {q.describe()}")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.lan.cmd_synth:synth")


def result_dict(res, settings) -> dict:
    """Optimum beside Table 2: parameters (mm, deg), objective at both, local run from Table 2."""
    from . import mechanism as lan
    from . import synthesis as syn
    from . import synthesis_verify as sv

    t2 = lan.table2_design()
    return {
        "settings": {"motor_force_N": settings.force_n, "stroke_mm": settings.stroke_m / lan.MM,
                     "joint_margin_deg": settings.joint_margin_deg, "pitch_margin_deg": settings.pitch_margin_deg,
                     "starts_per_chain": settings.starts + 1, "grid": [settings.n_p, settings.n_y],
                     "verified_grid": [sv.PITCH_DENSE, *sv.YAW_DENSE]},
        "objective": "J = min over ROM of Q_p (theta_y = 0) + min over ROM of tau_y, N·m",
        "optimum": res.design.as_table(),
        "table2": t2.as_table(),
        "optimum_summary": syn.summary(res.design, settings),
        "table2_summary": syn.summary(t2, settings),
        "runs": [{"chain": c, "start": r.start, "min_torque_Nm": r.objective_nm, "grid_min_torque_Nm": r.grid_objective_nm,
                  "feasible": r.feasible, "violation": r.violation} for c, r in res.runs],
    }  # fmt: skip


def synth(**options) -> dict:
    """The optimum beside Table 2 (result_dict) for a motor force limit (N), stroke (mm), Latin-hypercube starts per
    chain and seed (synthesis.QUANTITIES; an option left out or None takes its default): the engine entry of
    `exo-opt synth lan` and exo_opt.synthesize("lan", ...) (Device.api). Refusals name the keyword; the command
    puts its flag in their place."""
    from ...errors import InputError
    from . import synthesis as syn

    unknown = sorted(set(options) - {q.name for q in syn.QUANTITIES})
    if unknown:
        raise InputError(f"{unknown[0]}: not an option of the lan synthesis; options: "
                         + ", ".join(q.name for q in syn.QUANTITIES))
    v = {q.name: q.default if options.get(q.name) is None else q.check(options[q.name]) for q in syn.QUANTITIES}
    settings = syn.SynthSettings(force_n=v["motor_force_N"], stroke_m=v["stroke_mm"] * 1e-3, starts=v["starts"],
                                 seed=v["seed"])
    return result_dict(syn.synthesize(settings), settings)  # the same ranges: synthesize's own checks pass


def run(args) -> int:
    from ...commands.common import api_call, print_json
    from ...report_writer import text_table

    out = api_call(args)
    if args.json:
        print_json(out)
        return 0
    rows = [(k, out["table2"][k], out["optimum"][k]) for k in out["optimum"]]
    notes = []
    o, t = out["optimum_summary"], out["table2_summary"]
    for chain in ("pitch", "yaw"):
        rows.append((f"{chain} ROM-min torque (N·m)", t[chain]["min_torque_Nm"], o[chain]["min_torque_Nm"]))
        rows.append((f"{chain} ROM-min torque on the solver's grid (N·m)", t[chain]["grid_min_torque_Nm"],
                     o[chain]["grid_min_torque_Nm"]))
        rows.append((f"{chain} ROM-mean torque (N·m)", t[chain]["mean_nm"], o[chain]["mean_nm"]))
        rows.append((f"{chain} stroke used (mm)", t[chain]["D_range_mm"], o[chain]["D_range_mm"]))
        rows.append((f"{chain} feasible", t[chain]["feasible"], o[chain]["feasible"]))
        for label, s in (("Table 2", t), ("optimum", o)):
            if s[chain]["violation"]:
                notes.append(f"{label} {s[chain]['violation']}")
    rows.append(("objective J (N·m)", t["objective_Nm"], o["objective_Nm"]))
    print(f"lan synthesis: F = {out['settings']['motor_force_N']:g} N, stroke = {out['settings']['stroke_mm']:g} mm "
          f"({out['settings']['starts_per_chain']} start{'' if out['settings']['starts_per_chain'] == 1 else 's'} per chain)")
    print(text_table(["parameter", "Table 2", "optimum"], rows))
    for n in notes:  # why a design is infeasible: chain, constraint, value found, where
        print(f"infeasible: {n}")
    return 0


def _declare() -> None:
    """synth's keyword-only signature (help, inspect, the CLI-equals-API tests) from synthesis.QUANTITIES."""
    from ...quantities import signature
    from .synthesis import QUANTITIES

    synth.__signature__ = signature(QUANTITIES)


_declare()
