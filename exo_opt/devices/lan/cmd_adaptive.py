"""`exo-opt linkage lan-adaptive`: passive joints and arm angles of the lan adaptive mechanism, eqs. (19)-(23)."""

from __future__ import annotations


# the quantity each flag gives (exo_opt.errors.InputError names the quantity, the CLI adds the flag)
FLAGS = {"d": "--dx/--dy/--dz", "r_a": "--ra", "r_i": "--ri", "theta_p": "--theta-p", "theta_y": "--theta-y"}


def add_arguments(p) -> None:
    from .cmd_linkage import add_pose_arguments

    from ...commands.common import Number
    from .adaptive import RADIUS_RANGE_MM

    add_pose_arguments(p, required=True)
    lo, hi = RADIUS_RANGE_MM
    radius = Number(lo, hi, "mm", why="links arcing around a shoulder; Sect. 4.4: 180")
    misalignment = Number(-hi, hi, "mm")
    p.add_argument("--dx", type=misalignment, required=True, dest="d_x_mm", help="shoulder misalignment d_x along x1 (mm; |d| < R_a)")
    p.add_argument("--dy", type=misalignment, required=True, dest="d_y_mm", help="misalignment d_y along y1 (mm)")
    p.add_argument("--dz", type=misalignment, required=True, dest="d_z_mm", help="misalignment d_z along z1 (mm)")
    p.add_argument("--ra", type=radius, default=180.0, dest="R_a_mm", help=f"R_a (mm, {lo:g}..{hi:g}; default 180)")
    p.add_argument("--ri", type=radius, default=180.0, dest="R_i_mm", help=f"R_i (mm, {lo:g}..{hi:g}; default 180)")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.lan.cmd_adaptive:linkage")


def linkage(theta_p_deg=None, theta_y_deg=None, d_mm=None, R_a_mm=180.0, R_i_mm=180.0, ignore_rom=False,
            d_x_mm=None, d_y_mm=None, d_z_mm=None) -> dict:
    """Passive joints and arm angles at a pose and shoulder misalignment d_mm = (d_x, d_y, d_z) (or d_x_mm, d_y_mm,
    d_z_mm, as --dx --dy --dz give it): the engine entry of `exo-opt linkage lan-adaptive` and
    exo_opt.solve_linkage("lan-adaptive", ...)."""
    import numpy as np

    from ...errors import ExoOptError, cli_flags
    from . import adaptive
    from . import mechanism as lan
    from .cmd_linkage import check_rom

    if d_mm is None and None not in (d_x_mm, d_y_mm, d_z_mm):
        d_mm = (d_x_mm, d_y_mm, d_z_mm)
    if theta_p_deg is None or theta_y_deg is None or d_mm is None or len(d_mm) != 3:
        raise ExoOptError("linkage lan-adaptive: give theta_p_deg, theta_y_deg and d_mm = (d_x, d_y, d_z)")
    tp, ty = float(theta_p_deg), float(theta_y_deg)
    dx, dy, dz = (float(v) for v in d_mm)
    with cli_flags(FLAGS):  # the exoskeleton must reach the pose (4R working range, 5R modes), --ignore-rom or not
        lan.solve_inverse(lan.table2_design(), np.radians(tp), np.radians(ty))
    check_rom(tp, ty, ignore_rom)
    with cli_flags(FLAGS):
        r = adaptive.forward(np.radians(tp), np.radians(ty), np.array([dx, dy, dz]) * 1e-3, R_a_mm * 1e-3, R_i_mm * 1e-3)
    return {
        "theta_p_deg": tp,
        "theta_y_deg": ty,
        "d_x_mm": dx,
        "d_y_mm": dy,
        "d_z_mm": dz,
        "R_a_mm": R_a_mm,
        "R_i_mm": R_i_mm,
        "x_a_mm": r.x_a * 1e3,
        "theta_a1_deg": np.degrees(r.theta_a1),
        "theta_a2_deg": np.degrees(r.theta_a2),
        "theta_ap_deg": np.degrees(r.theta_ap),
        "theta_ay_deg": np.degrees(r.theta_ay),
    }


def run(args) -> int:
    from ...commands.common import api_call, check_outputs, print_json
    from ...report_writer import text_table

    check_outputs(args)
    res = api_call(args)
    if args.plot is not None:
        from ...plots import save_figure
        from .sketch import adaptive_sketch_figure

        res["files_written"] = [str(save_figure(adaptive_sketch_figure(res), args.plot))]
    if args.json:
        print_json(res)
    else:
        print(text_table(["quantity", "value"], [(k, v) for k, v in res.items() if k != "files_written"]))
        for f in res.get("files_written", ()):
            print(f"wrote {f}")
    return 0
