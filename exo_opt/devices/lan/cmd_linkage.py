"""`exo-opt linkage lan`: the lan shoulder's chain in either direction, with statics and singularity.

Inverse form: --theta-p DEG --theta-y DEG (-> motor displacements); forward form: --dp MM --dy MM
(-> output angles). Both print the same keys. Seed 004_0ab840ec528ecf37.txt, Table 2 design.
"""

from __future__ import annotations

from ...errors import ExoOptError, cli_flags

# the quantity each flag gives (exo_opt.errors.InputError names the quantity, the CLI adds the flag)
FLAGS = {"theta_p": "--theta-p", "theta_y": "--theta-y", "D_p": "--dp", "D_y": "--dy", "x_p": "--xp", "x_y": "--xy"}


def add_pose_arguments(p, required: bool) -> None:
    """--theta-p, --theta-y (deg) of the output pose, --ignore-rom, --json and --plot (shared with `lan-adaptive`)."""
    from ...commands.common import add_plot_argument, angle_deg

    p.add_argument("--theta-p", type=angle_deg(180.0), required=required, default=None, dest="theta_p_deg",
                   help="exoskeleton pitch theta_p (deg, -180..180); ROM -20..75")
    p.add_argument("--theta-y", type=angle_deg(180.0), required=required, default=None, dest="theta_y_deg",
                   help="exoskeleton yaw theta_y (deg, -180..180); ROM -40..70")
    p.add_argument("--ignore-rom", action="store_true",
                   help="accept a pose outside the ROM of Sect. 2.1 (theta_p -20..75, theta_y -40..70 deg) and motor "
                        "displacements outside Table 2's travel; reachability and singularities are still checked")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_plot_argument(p, "a labelled sketch of the mechanism at the pose with its angles and torques")


def check_rom(theta_p_deg: float, theta_y_deg: float, ignore_rom: bool) -> None:
    """Refuse a pose outside the ROM of Sect. 2.1 unless --ignore-rom (every linkage command does the same)."""
    import math

    from . import mechanism as lan

    if not (math.isfinite(theta_p_deg) and math.isfinite(theta_y_deg)):
        return  # the solver names the non-finite input
    if not ignore_rom and not bool(lan.in_rom(math.radians(theta_p_deg), math.radians(theta_y_deg))):
        raise ExoOptError(f"pose theta_p = {theta_p_deg:g} deg, theta_y = {theta_y_deg:g} deg is outside the ROM of "
                          f"Sect. 2.1 (theta_p {lan.ROM_THETA_P_DEG[0]:g}..{lan.ROM_THETA_P_DEG[1]:g}, theta_y "
                          f"{lan.ROM_THETA_Y_DEG[0]:g}..{lan.ROM_THETA_Y_DEG[1]:g} deg); give a pose inside it or pass "
                          "--ignore-rom")


def check_stroke(st, ignore_rom: bool) -> None:
    """Refuse motor displacements outside Table 2's travel unless --ignore-rom (as a pose outside the ROM)."""
    from . import mechanism as lan

    if ignore_rom or lan.in_stroke(st):
        return
    given = ", ".join(f"D_{k} = {float(getattr(st, f'D_{k}')) / lan.MM:.4g} mm" for k in lan.STROKE_WINDOW_MM)
    window = ", ".join(f"D_{k} {lo:g}..{hi:g}" for k, (lo, hi) in lan.STROKE_WINDOW_MM.items())
    raise ExoOptError(f"motor displacements {given} leave the travel Table 2 gives the motors ({window} mm; "
                      f"D = slider travel + SEA deflection); give a pose or deflection inside it or pass --ignore-rom")


def add_arguments(p) -> None:
    from ...commands.common import Number, declare_api
    from . import mechanism as lan

    add_pose_arguments(p, required=False)
    displacement = Number(-lan.MAX_DISPLACEMENT_MM, lan.MAX_DISPLACEMENT_MM, "mm")
    p.add_argument("--dp", type=displacement, default=None, dest="D_p_mm",
                   help="pitch motor displacement D_p (mm, from the theta_p = theta_y = 0 pose); Table 2 travel "
                        f"{lan.TABLE2_D_P_MM[0]:g}..{lan.TABLE2_D_P_MM[1]:g}")
    p.add_argument("--dy", type=displacement, default=None, dest="D_y_mm",
                   help=f"yaw motor displacement D_y (mm, from the neutral pose); Table 2 travel "
                        f"{lan.TABLE2_D_Y_MM[0]:g}..{lan.TABLE2_D_Y_MM[1]:g}")
    travel = lan.SEA_TRAVEL_M / lan.MM
    deflection = Number(-travel, travel, "mm", why="what the SEA's potentiometer reads: half its 12.70 mm travel")
    p.add_argument("--xp", type=deflection, default=0.0, dest="x_p_mm",
                   help=f"pitch SEA spring deflection x_p (mm, + = tension, |x_p| <= {travel:g}; default 0)")
    p.add_argument("--xy", type=deflection, default=0.0, dest="x_y_mm", help=f"yaw SEA spring deflection x_y (mm, |x_y| <= {travel:g}; default 0)")
    force = Number(-lan.MAX_MOTOR_FORCE_N, lan.MAX_MOTOR_FORCE_N, "N")
    p.add_argument("--fp", type=force, default=220.0, dest="F_p_N",
                   help="pitch motor force F_p (N, along +D_p; default 220 = Haydon size 14)")
    p.add_argument("--fy", type=force, default=220.0, dest="F_y_N", help="yaw motor force F_y (N; default 220)")
    declare_api(p, "exo_opt.devices.lan.cmd_linkage:linkage")  # = solve(...)[0]; run calls solve for the sketch


def linkage(theta_p_deg=None, theta_y_deg=None, D_p_mm=None, D_y_mm=None, F_p_N=220.0, F_y_N=220.0,
            x_p_mm=0.0, x_y_mm=0.0, ignore_rom=False) -> dict:
    """The result dict of one query, inverse (theta_p_deg, theta_y_deg) or forward (D_p_mm, D_y_mm): the
    engine entry of `exo-opt linkage lan` and exo_opt.solve_linkage("lan", ...) (Device.linkage_solvers)."""
    return solve(theta_p_deg, theta_y_deg, D_p_mm, D_y_mm, F_p_N, F_y_N, x_p_mm, x_y_mm, ignore_rom)[0]


def solve(theta_p_deg=None, theta_y_deg=None, D_p_mm=None, D_y_mm=None, F_p_N=220.0, F_y_N=220.0,
          x_p_mm=0.0, x_y_mm=0.0, ignore_rom=False):
    """(result dict, LanState, LanDesign, Statics) of one query; a pose outside the ROM refused unless ignore_rom."""
    import numpy as np

    from . import mechanism as lan

    inv = theta_p_deg is not None or theta_y_deg is not None
    fwd = D_p_mm is not None or D_y_mm is not None
    if inv == fwd:
        raise ExoOptError("give either --theta-p and --theta-y (inverse) or --dp and --dy (forward), not both or neither")
    if inv and (theta_p_deg is None or theta_y_deg is None):
        raise ExoOptError("the inverse form needs both --theta-p and --theta-y (deg)")
    if fwd and (D_p_mm is None or D_y_mm is None):
        raise ExoOptError("the forward form needs both --dp and --dy (mm)")
    design = lan.table2_design()
    xp, xy = x_p_mm * lan.MM, x_y_mm * lan.MM
    with cli_flags(FLAGS):
        if inv:  # reachability first (it names the singularity), then the ROM
            st = lan.solve_inverse(design, np.radians(theta_p_deg), np.radians(theta_y_deg), xp, xy)
            check_rom(theta_p_deg, theta_y_deg, ignore_rom)
        else:
            st = lan.solve_forward(design, D_p_mm * lan.MM, D_y_mm * lan.MM, xp, xy)
            try:
                check_rom(float(np.degrees(st.theta_p)), float(np.degrees(st.theta_y)), ignore_rom)
            except ExoOptError as exc:
                raise ExoOptError(f"--dp {D_p_mm:g} --dy {D_y_mm:g} mm reach a {exc}") from None
        ns = lan.check_transmission(design, st)  # the statics diverge next to a singularity: refused always
    check_stroke(st, ignore_rom)
    s = lan.statics(design, st, F_p_N, F_y_N)
    deg = np.degrees
    near = ns.nearest
    return {
        "direction": "inverse" if inv else "forward",
        "theta_p_deg": deg(st.theta_p),
        "theta_y_deg": deg(st.theta_y),
        "D_p_mm": st.D_p / lan.MM,
        "D_y_mm": st.D_y / lan.MM,
        "x_p_mm": x_p_mm,
        "x_y_mm": x_y_mm,
        **{f"theta_{k}_deg": deg(getattr(st, f"theta{k}")) for k in (1, 2, 3, 4, 5, 7, 8)},
        "F_p_N": F_p_N,
        "F_y_N": F_y_N,
        **{f"tau_{k}_Nm": float(getattr(s, f"tau{k}")) for k in (7, 1, 2)},
        **{f"tau_{k}_Nm": float(getattr(s, f"tau_{k}")) for k in ("p", "y")},
        "in_rom": bool(lan.in_rom(st.theta_p, st.theta_y)),
        "in_stroke": lan.in_stroke(st),
        "torque_per_force_m": float(lan.moment_arm(design, st)),
        "singular": ns.singular,
        "nearest_singularity": {"type": near.type, "name": near.name, "distance_deg": near.distance_deg,
                                "joint_margin_deg": near.joint_margin_deg, "crossed": near.crossed},
    }, st, design, s


def run(args) -> int:
    from ...commands.common import api_keywords, check_outputs, print_json
    from ...report_writer import text_table

    check_outputs(args)
    res, st, design, s = solve(**api_keywords(args, args._outputs))  # `linkage` (the API's) is solve(...)[0]
    if args.plot is not None:
        from ...plots import save_figure
        from .sketch import sketch_figure

        res["files_written"] = [str(save_figure(sketch_figure(res, st, design, s), args.plot))]
    if args.json:
        print_json(res)
        return 0
    rows = [(k, v) for k, v in res.items() if k not in ("nearest_singularity", "files_written")]
    ns = res["nearest_singularity"]
    away = "distance not defined" if ns["distance_deg"] is None else f"{ns['distance_deg']:.2f} deg away"
    rows.append(("nearest_singularity", f"{ns['name']}: {away} (joint margin {ns['joint_margin_deg']:.2f} deg)"))
    print(text_table(["quantity", "value"], rows))
    for f in res.get("files_written", ()):
        print(f"wrote {f}")
    return 0
