"""`exo-opt linkage cramer --theta F R S [--json]`: CRAMER servo angles, Jacobian and wrist torque.

theta = (theta_F flexion, theta_R radial deviation, theta_S supination) in degrees, the
rotation order of eq. (3.1), 003_8ea54077b29026e5.txt. Angles outside Table 3.1's range of
motion, or poses the mechanism cannot reach, are errors (exit 2).
"""

from __future__ import annotations

import math


def add_arguments(p) -> None:
    from ...commands.common import angle_deg

    p.add_argument("--theta", nargs=3, type=angle_deg(180.0), required=True, dest="theta_deg",
                   metavar=("THETA_F_DEG", "THETA_R_DEG", "THETA_S_DEG"),
                   help="wrist angles in deg: flexion(+)/extension(-), radial(+)/ulnar(-) deviation, "
                        "supination(+)/pronation(-)")
    p.add_argument("--ignore-rom", action="store_true",
                   help="accept angles outside Table 3.1's range of motion (reachability is still checked)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.cramer.cmd_linkage:linkage")
    from ...commands.common import add_plot_argument

    add_plot_argument(p, "a labelled 3-D sketch of the mechanism at the pose with its servo angles and torques")


def linkage(theta_deg=None, ignore_rom=False) -> dict:
    """The result dict at theta_deg = (theta_F, theta_R, theta_S): the engine entry of `exo-opt linkage cramer`
    and exo_opt.solve_linkage("cramer", ...) (Device.linkage_solvers)."""
    from ...errors import ExoOptError

    if theta_deg is None or len(theta_deg) != 3:
        raise ExoOptError("linkage cramer: give theta_deg = (theta_F, theta_R, theta_S) in degrees")
    return evaluate(theta_deg, ignore_rom)


def evaluate(theta_deg, ignore_rom: bool = False) -> dict:
    """Everything the command prints, as plain data (deg, N m, rad/rad)."""
    import numpy as np

    from .model import DEFAULT_GEOMETRY as geom
    from .model import SERVOS, WRIST_ANGLES
    from ...errors import ExoOptError
    from . import kinematics as k
    from . import statics as st

    theta_deg = [float(v) for v in theta_deg]
    if not all(math.isfinite(v) and abs(v) <= 180.0 for v in theta_deg):
        raise ExoOptError(f"--theta: give 3 finite angles within +-180 deg, got {theta_deg}")
    theta = np.radians(theta_deg)
    k.require_reachable(theta, geom)  # reachability first (it names the collision), then the ROM
    if not ignore_rom:
        bad = k.outside_rom(theta_deg)
        if bad:
            raise ExoOptError(f"--theta: {'; '.join(bad)} (Table 3.1 range of motion); "
                              "give angles inside it or pass --ignore-rom")
    q = k.servo_angles(theta, geom)
    J = k.jacobian(theta, geom)
    B, D = k.grip_points(theta, geom)
    limits = st.axis_torque_limits(J, geom.servo_torque)
    margins = k.clearances(theta, geom)
    return {
        "theta_deg": dict(zip(WRIST_ANGLES, theta_deg)),
        "theta_order": list(WRIST_ANGLES),
        "q_deg": np.degrees(q),
        "q_names": list(SERVOS),
        "jacobian": J,
        "jacobian_units": "rad/rad (rows q11, q12, q21, q22; columns theta_F, theta_R, theta_S)",
        "B_mm": 1e3 * B,
        "D_mm": 1e3 * D,
        "bushing_mm": [1e3 * float(np.linalg.norm(B - np.array(geom.A))),
                       1e3 * float(np.linalg.norm(D - np.array(geom.C)))],
        "servo_torque_Nm": geom.servo_torque,
        "max_torque_Nm": dict(zip(WRIST_ANGLES, limits)),  # pure torque about each axis, either sign
        "isotropic_torque_Nm": st.isotropic_torque(J, geom.servo_torque),
        "margins": {
            "servo_travel_deg": float(np.degrees(margins["servo_travel_rad"])),
            "bushing_near_mm": 1e3 * margins["bushing_near_m"],
            "bushing_far_mm": 1e3 * margins["bushing_far_m"],
            "rod_rod_mm": 1e3 * margins["rod_rod_m"],
            "rod_forearm_mm": 1e3 * margins["rod_forearm_m"],
        },
    }


def run(args) -> int:
    from ...commands.common import api_call, check_outputs, print_json
    from ...report_writer import text_table

    check_outputs(args)
    res = api_call(args)
    if args.plot is not None:
        from ...plots import save_figure
        from .model import DEFAULT_GEOMETRY
        from .sketch import sketch_figure

        res["files_written"] = [str(save_figure(sketch_figure(res, DEFAULT_GEOMETRY), args.plot))]
    if args.json:
        print_json(res)
        return 0
    th = ", ".join(f"{n} = {v:g}" for n, v in res["theta_deg"].items())
    print(f"CRAMER at {th} deg (seed 003, eqs. 3.1-3.7, A.1)")
    rows = [[n, qd, *row] for n, qd, row in zip(res["q_names"], res["q_deg"], res["jacobian"])]
    print(text_table(["servo", "q_deg", "dq/dtheta_F", "dq/dtheta_R", "dq/dtheta_S"], rows, digits=4))
    print()
    rows = [[n, v] for n, v in res["max_torque_Nm"].items()]
    print(text_table(["wrist axis", "max pure torque N·m (either sign)"], rows))
    print(f"torque available in every direction: {res['isotropic_torque_Nm']:.3f} N·m "
          f"(4 servos x {res['servo_torque_Nm']:.3f} N·m)")
    m = res["margins"]
    print(f"margins: servo travel {m['servo_travel_deg']:.1f} deg, rods {m['rod_rod_mm']:.1f} mm apart beyond "
          f"clearance, forearm {m['rod_forearm_mm']:.1f} mm, bushing {m['bushing_near_mm']:.1f} / "
          f"{m['bushing_far_mm']:.1f} mm")
    for f in res.get("files_written", ()):
        print(f"wrote {f}")
    return 0
