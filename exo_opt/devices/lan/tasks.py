"""Sweep tasks of the lan shoulder: `lan` (a pose or a design's ROM torques) and `synth` (the synthesis).

`lan` evaluates the chain of `exo-opt linkage lan` at one point, for Table 2's dimensions or any
other (the 14 synthesis variables r1p_mm ... psi_deg, in mm / deg, override Table 2's):
- a pose: theta_p_deg + theta_y_deg (inverse) or dp_mm + dy_mm (forward), with the SEA deflections
  xp_mm, xy_mm and the motor forces fp_N, fy_N -> motor displacements, joint angles, torques, the
  nearest singularity;
- rom_summary = true: the design's ROM-minimum pitch and yaw torques at motor force fp_N, its
  feasibility against the synthesis constraints (stroke stroke_mm, singularity margins) and the
  stroke used (exo_opt.devices.lan.synthesis.summary).
`synth` runs the multi-start synthesis of `exo-opt synth lan` (motor_force_N, stroke_mm, starts,
seed) and reports the optimum's dimensions and objective.

An unreachable pose, a pose beyond a singularity or a design that does not assemble is an error
row with the mechanism's own message.
"""

from __future__ import annotations

from ...sweeps.task import Param, Task

_POSE = ("pose_theta_p_deg", "pose_theta_y_deg", "D_p_mm", "D_y_mm",
         *(f"theta_{k}_deg" for k in (1, 2, 3, 4, 5, 7, 8)), "tau_7_Nm", "tau_1_Nm", "tau_2_Nm", "tau_p_Nm",
         "tau_y_Nm", "in_rom", "singular", "nearest_singularity", "singularity_distance_deg",
         "singularity_joint_margin_deg")
_SUMMARY = ("pitch_min_torque_Nm", "yaw_min_torque_Nm", "objective_Nm", "pitch_feasible", "yaw_feasible",
            "pitch_mean_torque_Nm", "yaw_mean_torque_Nm", "D_p_range_mm", "D_y_range_mm")


def _dimension_params():
    from .synthesis import BOUNDS, PITCH_VARS, YAW_VARS

    unit = {"mm": "mm", "deg": "deg"}
    return tuple(Param(n, "float", f"lan dimension {n[:-3] if n.endswith('_mm') else n[:-4]}, "
                                   f"{unit[n.rsplit('_', 1)[1]]} (default Table 2)", lo=0.5 * BOUNDS[n][0],
                       hi=1.5 * BOUNDS[n][1]) for n in (*PITCH_VARS, *YAW_VARS))


class LanState:
    columns = (*_POSE, *_SUMMARY)
    headline = ("tau_p_Nm", "tau_y_Nm", "objective_Nm")

    def __init__(self):
        from .mechanism import MAX_DISPLACEMENT_MM, MAX_MOTOR_FORCE_N, MM, SEA_TRAVEL_M
        from .synthesis import STROKE_RANGE_M

        sea, d_max = SEA_TRAVEL_M / MM, MAX_DISPLACEMENT_MM  # the ranges of exo-opt linkage lan
        self.dimensions = _dimension_params()
        self.parameters = (
            Param("theta_p_deg", "float", "output pitch angle, deg (inverse; ROM -20..75)", lo=-180.0, hi=180.0),
            Param("theta_y_deg", "float", "output yaw angle, deg (inverse; ROM -40..70)", lo=-180.0, hi=180.0),
            Param("dp_mm", "float", "pitch motor displacement D_p from the neutral pose, mm (forward)", lo=-d_max,
                  hi=d_max),
            Param("dy_mm", "float", "yaw motor displacement D_y, mm (forward)", lo=-d_max, hi=d_max),
            Param("xp_mm", "float", "pitch SEA spring deflection, mm (the potentiometer's reading)", default=0.0,
                  lo=-sea, hi=sea),
            Param("xy_mm", "float", "yaw SEA spring deflection, mm", default=0.0, lo=-sea, hi=sea),
            Param("fp_N", "float", "pitch motor force, N (rom_summary: the motor force)", default=220.0,
                  lo=-MAX_MOTOR_FORCE_N, hi=MAX_MOTOR_FORCE_N),
            Param("fy_N", "float", "yaw motor force, N", default=220.0, lo=-MAX_MOTOR_FORCE_N, hi=MAX_MOTOR_FORCE_N),
            Param("stroke_mm", "float", "motor stroke for rom_summary's feasibility, mm", default=63.0,
                  lo=STROKE_RANGE_M[0] / MM, hi=STROKE_RANGE_M[1] / MM),
            Param("rom_summary", "bool", "ROM-minimum torques and feasibility of the design", default=False),
            *self.dimensions)

    def check(self, names: set[str]) -> None:
        from ...errors import ExoOptError

        inverse, forward = names & {"theta_p_deg", "theta_y_deg"}, names & {"dp_mm", "dy_mm"}
        if inverse and forward:
            raise ExoOptError("give a pose either by theta_p_deg and theta_y_deg (inverse) or by dp_mm and dy_mm "
                              "(forward), not both")
        for pair in (inverse, forward):
            if len(pair) == 1:
                raise ExoOptError(f"{next(iter(pair))} needs its partner ({'theta_p_deg and theta_y_deg' if inverse else 'dp_mm and dy_mm'})")
        if not inverse and not forward and "rom_summary" not in names:
            raise ExoOptError("give a pose (theta_p_deg, theta_y_deg or dp_mm, dy_mm) or rom_summary = true")


def setup(model: str, loader) -> LanState:
    return LanState()


def design_of(state: LanState, p: dict):
    """Table 2 with the point's dimensions replaced (mm, deg)."""
    from . import mechanism as lan
    from .synthesis import with_vector

    names = [d.name for d in state.dimensions if p.get(d.name) is not None]
    return with_vector(lan.table2_design(), names, [p[n] for n in names])


def run(state: LanState, p: dict) -> dict:
    """Pose kinematics / statics and (rom_summary) the design's ROM torques at one point."""
    import numpy as np

    from . import mechanism as lan
    from . import synthesis as syn

    design = design_of(state, p)
    out: dict = {}
    xp, xy = p["xp_mm"] * lan.MM, p["xy_mm"] * lan.MM
    if p.get("theta_p_deg") is not None:
        st = lan.solve_inverse(design, np.radians(p["theta_p_deg"]), np.radians(p["theta_y_deg"]), xp, xy)
    elif p.get("dp_mm") is not None:
        st = lan.solve_forward(design, p["dp_mm"] * lan.MM, p["dy_mm"] * lan.MM, xp, xy)
    else:
        st = None
    if st is not None:
        ns = lan.check_transmission(design, st)  # statics diverging next to a singularity: an error row
        s = lan.statics(design, st, p["fp_N"], p["fy_N"])
        near = ns.nearest
        out.update({"pose_theta_p_deg": float(np.degrees(st.theta_p)),
                    "pose_theta_y_deg": float(np.degrees(st.theta_y)),
                    "D_p_mm": float(st.D_p) / lan.MM, "D_y_mm": float(st.D_y) / lan.MM,
                    **{f"theta_{k}_deg": float(np.degrees(getattr(st, f"theta{k}"))) for k in (1, 2, 3, 4, 5, 7, 8)},
                    **{f"tau_{k}_Nm": float(getattr(s, f"tau{k}")) for k in (7, 1, 2)},
                    "tau_p_Nm": float(s.tau_p), "tau_y_Nm": float(s.tau_y),
                    "in_rom": bool(lan.in_rom(st.theta_p, st.theta_y)), "singular": bool(ns.singular),
                    "nearest_singularity": near.name, "singularity_distance_deg": near.distance_deg,
                    "singularity_joint_margin_deg": near.joint_margin_deg})
    if p["rom_summary"]:
        settings = syn.SynthSettings(force_n=p["fp_N"], stroke_m=p["stroke_mm"] * lan.MM)
        summ = syn.summary(design, settings)
        out.update({"pitch_min_torque_Nm": summ["pitch"]["min_torque_Nm"],
                    "yaw_min_torque_Nm": summ["yaw"]["min_torque_Nm"], "objective_Nm": summ["objective_Nm"],
                    "pitch_feasible": summ["pitch"]["feasible"], "yaw_feasible": summ["yaw"]["feasible"],
                    "pitch_mean_torque_Nm": summ["pitch"]["mean_nm"], "yaw_mean_torque_Nm": summ["yaw"]["mean_nm"],
                    "D_p_range_mm": summ["pitch"]["D_range_mm"], "D_y_range_mm": summ["yaw"]["D_range_mm"]})
    return out


LAN = Task("lan", "lan shoulder chain at a pose (displacements, joint angles, torques, nearest singularity) and a "
                  "design's ROM torques, for Table 2's or swept dimensions",
           "exo_opt.devices.lan.tasks:setup", "exo_opt.devices.lan.tasks:run", models=("lan",))


# ---------------------------------------------------------------- synthesis

class SynthState:
    headline = ("objective_Nm",)

    def __init__(self):
        from .synthesis import PITCH_VARS, QUANTITIES, YAW_VARS

        self.parameters = QUANTITIES  # exo-opt synth lan's options (Param is Quantity), declared once
        self.columns = ("objective_Nm", "pitch_min_torque_Nm", "yaw_min_torque_Nm", "pitch_feasible",
                        "yaw_feasible", *PITCH_VARS, *YAW_VARS, "r4p_mm", "r4y_mm")

    def check(self, names: set[str]) -> None:
        pass


def synth_setup(model: str, loader) -> SynthState:
    return SynthState()


def synth_run(state: SynthState, p: dict) -> dict:
    """The synthesis optimum (dimensions mm / deg, ROM-min torques N·m) for one motor and stroke."""
    from . import mechanism as lan
    from . import synthesis as syn

    settings = syn.SynthSettings(force_n=p["motor_force_N"], stroke_m=p["stroke_mm"] * lan.MM, starts=p["starts"],
                                 seed=p["seed"])
    res = syn.synthesize(settings)  # each chain's optimum already verified at these settings (summary()'s numbers)
    table = res.design.as_table()
    return {"objective_Nm": res.pitch.objective_nm + res.yaw.objective_nm,
            "pitch_min_torque_Nm": res.pitch.objective_nm, "yaw_min_torque_Nm": res.yaw.objective_nm, "pitch_feasible": res.pitch.feasible,
            "yaw_feasible": res.yaw.feasible, **{k: table[k] for k in state.columns if k in table}}


SYNTH = Task("synth", "lan dimensional synthesis (multi-start) for a motor force and stroke",
             "exo_opt.devices.lan.tasks:synth_setup", "exo_opt.devices.lan.tasks:synth_run", models=("lan",))
