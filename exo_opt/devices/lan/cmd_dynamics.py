"""`exo-opt lan-dynamics`: reflected masses of an arm on the lan shoulder over the ROM, eqs. (29)-(30).

Seed 004_0ab840ec528ecf37.txt, Sect. 5.1. `--arm-mass 2.44 --arm-com 135` is the paper's arm (37.5 / 95.5 kg).
M_ap_avg_kg / M_ay_avg_kg are plain means over the ROM grid (the paper's average, see reflected_mass.py);
the integral means over the ROM box are given beside them. With --theta-p/--theta-y: the 2 x 2 reflected
mass matrix at that pose as well.
"""

from __future__ import annotations

from ...errors import ExoOptError


GRID_STEP_DEG = (0.1, 10.0)  # finer than 0.1 deg is ~10^6 poses; coarser than 10 deg misses the ROM's shape


def add_arguments(p) -> None:
    from ...commands.common import Number, angle_deg
    from .arm_dynamics import MAX_ARM_COM_M, MAX_ARM_MASS_KG, MIN_ARM_COM_M, MIN_ARM_MASS_KG

    com_mm = MAX_ARM_COM_M * 1e3
    p.add_argument("--arm-mass", dest="arm_mass_kg", type=Number(MIN_ARM_MASS_KG, MAX_ARM_MASS_KG, "kg"), required=True,
                   help=f"upper-arm mass m (kg, {MIN_ARM_MASS_KG:g}..{MAX_ARM_MASS_KG:g}); Sect. 5.1: 2.44")
    p.add_argument("--arm-com", dest="arm_com_mm", type=Number(MIN_ARM_COM_M * 1e3, com_mm, "mm"), required=True,
                   help=f"shoulder centre -> arm CoM r (mm, {MIN_ARM_COM_M * 1e3:g}..{com_mm:g}); Sect. 5.1: 135")
    p.add_argument("--arm-gyration", dest="arm_gyration_mm", type=Number(0.0, com_mm, "mm"), default=0.0,
                   help=f"transverse radius of gyration about the CoM (mm, 0..{com_mm:g}; default 0 = point mass)")
    p.add_argument("--grid-step", dest="grid_step_deg", type=Number(*GRID_STEP_DEG, "deg"), default=1.0,
                   help=f"ROM grid step (deg, {GRID_STEP_DEG[0]:g}..{GRID_STEP_DEG[1]:g}; default 1, the paper's reading)")
    p.add_argument("--theta-p", dest="theta_p_deg", type=angle_deg(180.0), default=None,
                   help="also report the 2 x 2 mass matrix at this pitch (deg)")
    p.add_argument("--theta-y", dest="theta_y_deg", type=angle_deg(180.0), default=None, help="... and this yaw (deg)")
    p.add_argument("--no-maps", action="store_true", help="leave the ROM maps out of the JSON")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.lan.cmd_dynamics:evaluate")


def evaluate(arm_mass_kg: float, arm_com_mm: float, arm_gyration_mm: float = 0.0, grid_step_deg: float = 1.0,
             theta_p_deg: float | None = None, theta_y_deg: float | None = None, no_maps: bool = False) -> dict:
    """The reflected-mass facts of an arm (mass kg, CoM and gyration radius mm) over the ROM grid (step deg), at one
    pose (deg) if given, with the maps unless no_maps: the engine entry of `exo-opt lan-dynamics` and
    exo_opt.lan_dynamics (Device.api)."""
    import math

    import numpy as np

    from . import mechanism as lan
    from . import reflected_mass as rm
    from .arm_dynamics import arm_params

    arm = arm_params(arm_mass_kg, arm_com_mm * 1e-3, arm_gyration_mm * 1e-3, "arm")
    step = grid_step_deg
    if not (math.isfinite(step) and GRID_STEP_DEG[0] <= step <= GRID_STEP_DEG[1]):
        raise ExoOptError(f"--grid-step {step:g} deg: give a step between {GRID_STEP_DEG[0]:g} and {GRID_STEP_DEG[1]:g} deg")
    n_p = int(round(np.ptp(lan.ROM_THETA_P_DEG) / step)) + 1
    n_y = int(round(np.ptp(lan.ROM_THETA_Y_DEG) / step)) + 1
    if (theta_p_deg is None) != (theta_y_deg is None):
        raise ExoOptError("give both --theta-p and --theta-y (deg) for a single pose, or neither")
    m = rm.reflected_mass_map(arm, n_p, n_y)
    out = {
        "seed": lan.SEED,
        "arm": {"mass_kg": arm.mass_kg, "com_mm": arm.com_m * 1e3, "gyration_mm": arm.gyration_m * 1e3},
        "grid": {"theta_p_deg": list(lan.ROM_THETA_P_DEG), "theta_y_deg": list(lan.ROM_THETA_Y_DEG), "n_p": n_p, "n_y": n_y},
        "M_ap_avg_kg": m.grid_mean("M_ap"),
        "M_ay_avg_kg": m.grid_mean("M_ay"),
        "M_ap_integral_mean_kg": m.integral_mean("M_ap"),
        "M_ay_integral_mean_kg": m.integral_mean("M_ay"),
        "M_ap_range_kg": [float(m.M_ap.min()), float(m.M_ap.max())],
        "M_ay_range_kg": [float(m.M_ay.min()), float(m.M_ay.max())],
        "M_apy_abs_max_kg": float(np.abs(m.M_apy).max()),
        "M_m_kg": rm.PAPER_M_M_KG,
        "paper": {"M_ap_avg_kg": rm.PAPER_M_AP_KG, "M_ay_avg_kg": rm.PAPER_M_AY_KG, "arm_mass_kg": 2.44, "arm_com_mm": 135.0},
        "average": "plain mean over the grid (the paper's reading); integral means over the ROM box beside it",
    }
    if theta_p_deg is not None:
        M = rm.reflected_mass_at(arm, math.radians(theta_p_deg), math.radians(theta_y_deg))
        out["pose"] = {"theta_p_deg": theta_p_deg, "theta_y_deg": theta_y_deg, "M_kg": M.tolist()}
    if not no_maps:
        out["maps"] = {"theta_p_deg": np.degrees(m.theta_p).tolist(), "theta_y_deg": np.degrees(m.theta_y).tolist(),
                       "M_ap_kg": m.M_ap.tolist(), "M_ay_kg": m.M_ay.tolist(), "M_apy_kg": m.M_apy.tolist()}
    return out


def run(args) -> int:
    from ...commands.common import api_call, print_json
    from ...report_writer import text_table

    res = api_call(args)
    if args.json:
        print_json(res)
        return 0
    rows = [(k, res[k]) for k in ("M_ap_avg_kg", "M_ay_avg_kg", "M_ap_integral_mean_kg", "M_ay_integral_mean_kg")]
    rows += [(f"{k} (min .. max)", f"{res[k][0]:.3f} .. {res[k][1]:.3f}") for k in ("M_ap_range_kg", "M_ay_range_kg")]
    rows += [(k, res[k]) for k in ("M_apy_abs_max_kg", "M_m_kg")]
    if "pose" in res:
        M = res["pose"]["M_kg"]
        pose = f"theta_p {res['pose']['theta_p_deg']:g}, theta_y {res['pose']['theta_y_deg']:g} deg"
        rows += [(f"pose mass matrix ({pose}): {k}", v) for k, v in (("M_ap_kg", M[0][0]), ("M_ay_kg", M[1][1]),
                                                                        ("M_apy_kg", M[0][1]))]
    print(text_table(["quantity", "value"], rows))
    return 0
