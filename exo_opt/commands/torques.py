"""`exo-opt torques MODEL|DESIGN.toml --motion NAME`: joint torques by inverse dynamics along a timed motion.

Parse, call exo_opt.api.torques (exo_opt.runs.torques_run) with every option, print its result."""

from __future__ import annotations

from pathlib import Path

from ..errors import ExoOptError
from .common import Number, add_timing_arguments, declare_api, sample_count

def add_arguments(p) -> None:
    p.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    from .common import MOTION_HELP

    g = p.add_mutually_exclusive_group()
    g.add_argument("--motion", help=MOTION_HELP)
    g.add_argument("--motion-file", type=Path,
                   help='JSON or TOML with the keys of a [[motions]] table: {"start_deg": {joint: deg}, '
                        '"end_deg": {...}, "duration_s": 2}')
    g.add_argument("--trajectory", type=Path,
                   help="a recorded motion: OpenSim .mot/.sto or CSV (time column and units in the header), with "
                        "--columns; filtered and differentiated as a [[motions]] file = ... (exo_opt.motion.recorded)")
    p.add_argument("--columns", default=None,
                   help="with --trajectory: joint=column pairs, 'z4=r_shoulder_elev,z5=r_elbow_flex' (actuator labels "
                        "or joint names)")
    p.add_argument("--filter-hz", type=Number(0.1, 1000.0, "Hz"), default=None,
                   help="with --trajectory: the low-pass cut-off, Hz (default 6, Winter's convention for joint angles)")
    g.add_argument("--session", help="a [[sessions]] entry of the design: peak and RMS over one period "
                                     "(exo_opt/actuators/session.py)")
    p.add_argument("--no-exo", dest="exo", action="store_false",
                   help="the human arm alone (the design's [model] file_without_exo)")
    add_timing_arguments(p)
    p.add_argument("--drives", type=Path, default=None,
                   help="TOML file of drives per joint, each looked up in a catalog: 'z4 = { motor = \"ID\", "
                        "gearhead = \"ID\" }' and optionally 'catalog = \"FILE.toml\"' (default: the packaged "
                        "catalog). Their masses and rotor inertias go into the model and their torque–speed "
                        "envelopes become timing limits")
    p.add_argument("--samples", type=sample_count, default=201, help="samples along the motion, 3 to 200,000")
    p.add_argument("--parts-file", type=Path, help="JSON of part mass/CoM/inertia overrides set in the Context")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    from .outputs import add_torque_outputs

    add_torque_outputs(p)  # --plot FILE.png, --csv FILE
    declare_api(p, "exo_opt.api:torques")


def run(args) -> int:
    from ..report_writer import text_table
    from .common import api_call, check_outputs, print_json
    from .outputs import write_torque_outputs

    check_outputs(args)  # --plot / --csv paths before any computing
    if args.session is not None:
        for flag, value in (("--plot", args.plot), ("--csv", args.csv)):
            if value:
                raise ExoOptError(f"{flag} does not apply to --session (a session's torques are reported as peak "
                                  "and RMS per joint); drop one")
    result = api_call(args)
    if args.session is not None:
        return print_session(result, args.json)
    design, ts, peaks, exo = result.design, result.series, result.timed.peaks, result.exo
    written = write_torque_outputs(args, design, exo, ts, result.timing.kind, result.timed.limits)
    if args.json:
        from dataclasses import replace

        print_json(replace(result, files_written=tuple(written)))
        return 0
    motion = result.motion
    print(f"{design.name}{'' if exo else ' (arm alone)'}, motion {motion.name}"
          f"{': ' + motion.description if motion.description else ''}; {result.timing.kind} timing, {ts.t[-1]:.4g} s, "
          f"{len(ts.t)} samples (limits verified at {peaks.points} states)")
    kinds = design.plant(exo).joint_kinds
    rows = [(j, pk, rms, pw) for j, pk, rms, pw in zip(ts.joints, peaks.torque, ts.rms_tau, ts.peak_abs_power)]
    if "prismatic" in kinds:  # a slider's effort is a force: each row says its unit
        rows = [(f"{j} ({'N' if k == 'prismatic' else 'N·m'})", *rest) for (j, *rest), k in zip(rows, kinds)]
        heads = ["joint (unit)", "peak |tau|", "RMS tau", "peak |power| W"]
    else:
        heads = ["joint", "peak |tau| N·m", "RMS tau N·m", "peak |power| W"]
    print(text_table(heads, rows, digits=3))
    for f in written:
        print(f"wrote {f}")
    return 0


def print_session(obj: dict, as_json: bool) -> int:
    """`torques --session NAME`: per actuated joint the peak |τ| and the RMS τ over one period."""
    from ..report_writer import text_table
    from .common import print_json

    if as_json:
        print_json(obj)
        return 0
    print(f"session {obj['session']} of {obj['model']}: {obj['steps']} (period {obj['period_s']:.4g} s), drive "
          "masses as in the design")
    print(text_table(["joint", "peak |τ| N·m", "RMS τ N·m", "peak |q̇| rad/s"],
                     [(j, r["peak_Nm"], r["rms_Nm"], r["peak_speed_rad_s"]) for j, r in obj["joints"].items()], digits=4))
    return 0
