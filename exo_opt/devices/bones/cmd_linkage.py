"""`exo-opt linkage bones --theta YAW PITCH ROLL ELBOW [--json]`: BONES cylinder lengths, Jacobians, force capability.

Angles in degrees, theta = [yaw, pitch, roll, elbow] of eq. (4.1)-(4.11), 003_8ea54077b29026e5.txt.
A pose outside Table 4.1's range of motion is refused (exit 2) unless `--ignore-rom`, as every
linkage command does; angles outside the joint range (Table 4.1 widened to the poses the seed
uses) or poses whose cylinders leave their strokes are refused always (the mechanism cannot get
there). `--strict-rom` is a deprecated no-op (the refusal is now the default). The geometry is the
frozen parameter set of exo_opt/devices/bones/model.py; `--upper-arm-mm` and
`--param1-in/--param2-in/--param3-in` let a user enter their own.
"""

from __future__ import annotations

import math

UPPER_ARM_RANGE_MM = (279.0, 444.0)  # Sect. 4.4.3: 27.9-44.4 cm adjustable
PARAM_RANGE_IN = (-12.0, 12.0)  # Parameters 1-3: a shift of a foot either way is beyond the design study's range


def upper_arm_type():
    """argparse type of --upper-arm-mm: BONES' adjustable range (Sect. 4.4.3)."""
    from ...commands.common import Number

    return Number(*UPPER_ARM_RANGE_MM, "mm", why="BONES adjusts to this, Sect. 4.4.3")


def add_arguments(p) -> None:
    from ...commands.common import Number, angle_deg

    p.add_argument("--theta", nargs=4, type=angle_deg(360.0), required=True, dest="theta_deg",
                   metavar=("YAW_DEG", "PITCH_DEG", "ROLL_DEG", "ELBOW_DEG"),
                   help="joint angles in deg: yaw (+ towards the body), pitch (+ up), roll (+ forearm up), elbow flexion")
    p.add_argument("--upper-arm-mm", type=upper_arm_type(), default=None, help="upper-arm length LH, 279-444 mm (default 288)")
    shift = Number(*PARAM_RANGE_IN, "inches")
    p.add_argument("--param1-in", type=shift, default=None, help="Parameter 1, shoulder shift along y, in, -12..12 (default 8)")
    p.add_argument("--param2-in", type=shift, default=None, help="Parameter 2, TEC raised, in, -12..12 (default 2.25)")
    p.add_argument("--param3-in", type=shift, default=None, help="Parameter 3, BEC moved laterally, in, -12..12 (default 3)")
    p.add_argument("--ignore-rom", action="store_true",
                   help="accept angles outside Table 4.1's range of motion (the joint range and the cylinder strokes "
                        "are still checked)")
    p.add_argument("--strict-rom", action="store_true",
                   help="deprecated, does nothing: poses outside Table 4.1 are refused unless --ignore-rom")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import add_plot_argument

    add_plot_argument(p, "a labelled 3-D sketch of the mechanism at the pose with its cylinder lengths and torques")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.bones.cmd_linkage:linkage", outputs=("strict_rom",))  # deprecated, does nothing


def geometry_from_args(upper_arm_mm=None, p1_in=None, p2_in=None, p3_in=None):
    """The default geometry with the user's overrides, each checked."""
    from .model import DEFAULT_GEOMETRY, make_geometry
    from ...errors import ExoOptError
    from .kinematics import INCH

    geom = DEFAULT_GEOMETRY
    if upper_arm_mm is not None:
        lo, hi = UPPER_ARM_RANGE_MM
        if not (math.isfinite(upper_arm_mm) and lo <= upper_arm_mm <= hi):
            raise ExoOptError(f"--upper-arm-mm {upper_arm_mm:g}: BONES adjusts to {lo:g}-{hi:g} mm (Sect. 4.4.3); give a length inside it")
        geom = make_geometry(upper_arm_mm / 1e3)
    for name, v in (("--param1-in", p1_in), ("--param2-in", p2_in), ("--param3-in", p3_in)):
        if v is not None and not (math.isfinite(v) and PARAM_RANGE_IN[0] <= v <= PARAM_RANGE_IN[1]):
            raise ExoOptError(f"{name} {v:g}: give a shift between {PARAM_RANGE_IN[0]:g} and {PARAM_RANGE_IN[1]:g} in")
    return geom.with_params(
        None if p1_in is None else p1_in * INCH,
        None if p2_in is None else p2_in * INCH,
        None if p3_in is None else p3_in * INCH,
    )


def linkage(theta_deg=None, upper_arm_mm=None, param1_in=None, param2_in=None, param3_in=None,
            ignore_rom=False) -> dict:
    """The result dict at theta_deg = (yaw, pitch, roll, elbow), geometry overrides checked: the engine entry
    of `exo-opt linkage bones` and exo_opt.solve_linkage("bones", ...) (Device.linkage_solvers)."""
    from ...errors import ExoOptError

    if theta_deg is None or len(theta_deg) != 4:
        raise ExoOptError("linkage bones: give theta_deg = (yaw, pitch, roll, elbow) in degrees")
    return evaluate(theta_deg, geometry_from_args(upper_arm_mm, param1_in, param2_in, param3_in), ignore_rom)


def evaluate(theta_deg, geom, ignore_rom: bool = False) -> dict:
    """Everything the command prints, as plain data (mm, deg, N, N m)."""
    import numpy as np

    from .model import TABLE_4_1_ROM_DEG, in_table_4_1
    from ...errors import ExoOptError
    from . import kinematics as kin
    from . import force as bf

    theta_deg = [float(v) for v in theta_deg]
    if not all(math.isfinite(v) for v in theta_deg):
        raise ExoOptError(f"--theta: give 4 finite angles in deg, got {theta_deg}")
    theta = np.radians(theta_deg)
    # the mechanism first (joint range, cylinder strokes: unreachable, --ignore-rom or not), then the ROM
    q = kin.cylinder_lengths(theta, geom)
    if not ignore_rom and not in_table_4_1(theta):
        rom = ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in TABLE_4_1_ROM_DEG.items())
        raise ExoOptError(f"--theta {' '.join(f'{v:g}' for v in theta_deg)} deg is outside Table 4.1's range of motion "
                          f"({rom} deg); give a pose inside it or pass --ignore-rom")
    J = kin.cylinder_jacobian(theta, geom)
    poly = bf.torque_polytope(theta, geom)
    cap = bf.torque_capability(theta, geom)
    pts = kin.points(theta, geom)
    out = {
        "theta_deg": theta_deg,
        "in_table_4_1": in_table_4_1(theta),
        "q_mm": 1e3 * q,
        "q_order": ["TTV-CTL0", "TTV-CTR0", "BTV-CBL0", "BTV-CBR0", "CER-CEB (elbow)"],
        "stroke_window_mm": [[1e3 * c.retracted_m, 1e3 * c.extended_m] for c in geom.cylinders],
        "jacobian_mm_per_rad": 1e3 * J,
        "points_mm": {k: 1e3 * pts[k] for k in ("TEC", "BEC", "TTV", "BTV", "E")},
        "cylinder_push_N": geom.diamond_cylinders[0].push_n,
        "cylinder_pull_N": geom.diamond_cylinders[0].pull_n,
        "max_elevation_torque_Nm": poly.max_elevation_torque_nm,
        "lift_ratio": poly.max_elevation_torque_nm / bf.ADL_SPHERE_NM,
        "contains_22Nm_sphere": poly.contains_adl_sphere,
        "weakest_capability_Nm": poly.min_facet_distance_nm,
        "weakest_direction_yaw_pitch_roll": poly.weakest_direction,
        "axis_ratio": poly.axis_ratio,
        "torque_capability_Nm": cap,
    }
    if abs(math.sin(theta[3])) >= math.radians(1.0):
        qw = kin.wrist_and_swivel_unchecked(theta, geom)
        out["wrist_mm"] = 1e3 * qw[:3]
        out["swivel_deg"] = math.degrees(qw[3])
        out["arm_jacobian"] = kin.arm_jacobian(theta, geom)
        out["arm_jacobian_units"] = "rows wrist x, y, z (m/rad), swivel (rad/rad); columns theta1..theta4"
    return out


def run(args) -> int:
    import sys

    from ...commands.common import api_call, check_outputs, print_json
    from ...report_writer import text_table

    if args.strict_rom:
        print("exo-opt linkage bones: --strict-rom is deprecated and does nothing (poses outside Table 4.1 are "
              "refused unless --ignore-rom)", file=sys.stderr)
    check_outputs(args)
    res = api_call(args)
    if args.plot is not None:
        geom = geometry_from_args(args.upper_arm_mm, args.param1_in, args.param2_in, args.param3_in)
        from ...plots import save_figure
        from .sketch import sketch_figure

        res["files_written"] = [str(save_figure(sketch_figure(res, geom), args.plot))]
    if args.json:
        print_json(res)
        return 0
    print(f"BONES at theta = {', '.join(f'{v:g}' for v in res['theta_deg'])} deg (yaw, pitch, roll, elbow; "
          f"inside Table 4.1: {'yes' if res['in_table_4_1'] else 'no'})")
    rows = [
        [name, q, lo, hi, *jrow]
        for name, q, (lo, hi), jrow in zip(res["q_order"], res["q_mm"], res["stroke_window_mm"], res["jacobian_mm_per_rad"])
    ]
    print(text_table(["cylinder", "q_mm", "min_mm", "max_mm", "dq/dth1", "dq/dth2", "dq/dth3", "dq/dth4 (mm/rad)"], rows, 1))
    cap = res["torque_capability_Nm"]
    print()
    print(text_table(["joint", "+ torque (N·m)", "- torque (N·m)"], [[k, v["positive"], v["negative"]] for k, v in cap.items()], 1))
    print()
    print(f"max pure-elevation torque {res['max_elevation_torque_Nm']:.1f} N·m (lift ratio {res['lift_ratio']:.2f} over 22 N·m); "
          f"22 N·m sphere contained: {'yes' if res['contains_22Nm_sphere'] else 'no'} "
          f"(weakest direction {res['weakest_capability_Nm']:.1f} N·m); axis ratio {res['axis_ratio']:.3f}")
    for f in res.get("files_written", ()):
        print(f"wrote {f}")
    return 0
