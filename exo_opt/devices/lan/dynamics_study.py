"""The dynamics section of the lan study: arm dynamics, reflected masses, SEA + impedance control, balancer, selection.

Seed: 004_0ab840ec528ecf37.txt, Sect. 2.2-2.3, 4.4 (eqs. (26)-(28)), V (eqs. (29)-(34), Table 4, Fig. 15-19).
`compute_dynamics()` computes a DynamicsResult; `dynamics_section(result)` turns it into markdown, a
JSON-able results dict and matplotlib figures, for reports/lan (the lan study adds them). Nothing here writes.
The markdown's words are templates/dynamics.md.j2, filled from the results dict and `markdown_numbers`; one
function per figure (FIGURES).

Assumptions of the section (each is stated in the markdown too):
- Fig. 17's reference amplitudes are not printed: 15 mm (Fig. 19's amplitude) about the neutral pose is
  used for pitch (at theta_y = 0) and yaw (at theta_p = 0).
- The experiments of Sect. 5.4 use the dummy arm (Fig. 16(a)); the SEA runs use its reflected mass
  averaged over each path (the two-inertia model keeps M_a constant).
- The gravity balancer is ideal in the SEA runs unless said otherwise (Sect. 5.3: "the arm weight is
  nearly balanced").
- The Haydon steppers' no-load speed is unknown (no datasheet found): runs use the force limit only;
  the force-speed line is studied over assumed no-load speeds.
- The size 23 actuator's rotor mass is unknown; its runs assume the size 14's 18.19 kg.
- Fig. 19's manual motion is imposed by a hand impedance (5 N/mm, 100 N s/m) on the arm side.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import arm_dynamics as ad
from . import balancer as bl
from . import chain_adapter as chain
from . import mechanism as lan
from . import reflected_mass as rm
from ...report_writer import fmt as cell
from ...studies.compare import comparison_table
from ...templating import render
from . import sea
from . import selection as sel

AMPLITUDE_M = 0.015  # assumed Fig. 17 amplitude (Fig. 19's 15 mm)
TRACK_HZ = 0.2  # Sect. 5.4, Fig. 17-18
PITCH_MAX_HZ = 0.4  # Sect. 5.4: pitch tracks up to 0.4 Hz without saturation
MANUAL_HZ = 0.6  # Fig. 19
PAPER_ZERO_IMPEDANCE_RMS_N = 7.0  # Sect. 5.4: residual spring force RMS < 7 N
ASSUMED_NO_LOAD_SPEEDS_M_S = (0.025, 0.05, 0.1)
FRICTIONS_N = (0.0, 5.0, 10.0)
HAYDON_FORCES_N = {"size 14 (220 N)": 220.0, "size 23 (890 N)": 890.0}
TABLE5_POSES_DEG = ((0.0, 2.5), (9.5, -7.9), (19.8, 17.9))
TABLE5_D_M = (0.05, -0.05, 0.05)
BALANCER_MAX_ATTACHMENT_M = 0.06  # assumed room for a, b in the parallelogram of Fig. 4
ELBOW_DEG = (0.0, 30.0, 60.0, 90.0, 120.0)


@dataclass(frozen=True)
class DynamicsResult:
    """Everything the section reports (plain data; arrays kept for the figures)."""

    arms: dict
    gravity_check: dict
    reflected: dict
    ke_check: dict
    id_loads: dict
    misaligned: list
    runs: dict
    run_masses: dict
    saturation: dict
    v0_consistency: dict
    poles: dict
    unstable: dict
    interaction: dict
    balancer: dict
    selection: dict
    seconds: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------ pieces


def _arms() -> dict:
    return {a.name: {"mass_kg": a.mass_kg, "com_mm": a.com_m * 1e3, "gyration_mm": a.gyration_m * 1e3,
                     "inertia_about_shoulder_kg_m2": a.inertia_about_shoulder, "m_g_r_Nm": a.gravity_moment}
            for a in (ad.HUMAN_ARM, ad.DUMMY_ARM)}


def gravity_check(arm: ad.ArmParams) -> dict:
    """Drake's static torque at rest vs the closed form m g r cos(theta_y) (pitch: 0)."""
    from ...dynamics import gravity_torques

    ap = ad.arm_plant(arm, True)
    TP, TY = lan.rom_grid(7, 9)
    q = np.stack([TP.ravel(), TY.ravel()], 1)
    tau = gravity_torques(ap.plant, ap.context, q)
    expect = arm.gravity_moment * np.cos(q[:, 1])
    return {"max_abs_err_yaw_Nm": float(np.max(np.abs(tau[:, 1] - expect))), "max_abs_pitch_Nm": float(np.max(np.abs(tau[:, 0])))}


def ke_check(arm: ad.ArmParams) -> dict:
    """M_ap, M_ay from J^T M J vs 2 x kinetic energy (Drake) at a finite-difference slider velocity."""
    worst = 0.0
    for tp, ty in ((0.0, 0.0), (0.5, 0.6), (-0.3, -0.5), (1.2, 1.1)):
        M = rm.reflected_mass_at(arm, tp, ty)
        ke = rm.kinetic_energy_mass(arm, tp, ty)
        worst = max(worst, float(np.max(np.abs(np.diag(M) - ke) / np.diag(M))))
    return {"max_rel_err": worst}


def paths() -> dict[str, ad.ArmPath]:
    return {
        "pitch 0.2 Hz": ad.sinusoid_path("pitch", AMPLITUDE_M, TRACK_HZ),
        "yaw 0.2 Hz": ad.sinusoid_path("yaw", AMPLITUDE_M, TRACK_HZ),
        "pitch 0.4 Hz": ad.sinusoid_path("pitch", AMPLITUDE_M, PITCH_MAX_HZ),
    }


def path_mean_mass(arm, path: ad.ArmPath) -> np.ndarray:
    """Time mean of (M_ap, M_ay) along a path (kg)."""
    MD = rm.reflected_matrix(arm, path.theta[:, 0], path.theta[:, 1])
    return np.array([MD[:, 0, 0].mean(), MD[:, 1, 1].mean()])


def misaligned_rows() -> list:
    rows = []
    for tp, ty in TABLE5_POSES_DEG:
        for Fp, Fy in ((220.0, 0.0), (0.0, 220.0), (220.0, 220.0)):
            m = ad.misaligned_torques(math.radians(tp), math.radians(ty), TABLE5_D_M, Fp, Fy)
            rows.append({"theta_p_deg": tp, "theta_y_deg": ty, "F_p_N": Fp, "F_y_N": Fy,
                         "J_arm": m.J_arm.tolist(), "tau_p_tau_y_Nm": m.tau_output.tolist(),
                         "tau_arm_printed_Nm": m.tau_arm_printed.tolist(), "tau_arm_virtual_work_Nm": m.tau_arm_virtual_work.tolist(),
                         "cuff_force_printed_N": m.cuff_force_printed.tolist(), "cuff_force_virtual_work_N": m.cuff_force_virtual_work.tolist()})
    return rows


def _axis(name, mass, force=220.0, v0=None, friction=0.0):
    return sea.SeaAxis(name, float(mass), force_max_N=force, no_load_speed_m_s=v0, motor_friction_N=friction)


def sea_runs(masses: dict) -> dict:
    """Fig. 18 (tracking) and Fig. 19 (zero impedance) in simulation, plus friction variants of Fig. 19."""
    runs = {}
    for axis, key, hz in (("pitch", "pitch 0.2 Hz", TRACK_HZ), ("yaw", "yaw 0.2 Hz", TRACK_HZ), ("pitch", "pitch 0.4 Hz", PITCH_MAX_HZ)):
        j = 0 if axis == "pitch" else 1
        runs[f"fig18 {key}"] = sea.simulate(_axis(axis, masses[key][j]), sea.TABLE4[axis], sea.Sinusoid(AMPLITUDE_M, hz), 2.0 / hz)
    for axis in ("pitch", "yaw"):
        j = 0 if axis == "pitch" else 1
        g = sea.TABLE4[axis]
        zero = sea.ImpedanceGains(0.0, 0.0, g.K_p, g.K_i, g.K_d)
        hand = sea.HandMotion(sea.Sinusoid(AMPLITUDE_M, MANUAL_HZ))
        for fr in FRICTIONS_N:
            runs[f"fig19 {axis} friction {fr:g} N"] = sea.simulate(_axis(axis, masses[f"{axis} 0.2 Hz"][j], friction=fr), zero, None,
                                                                   3.0 / MANUAL_HZ, arm_force=hand)
        runs[f"fig19 {axis} motor free (no control)"] = sea.simulate(
            _axis(axis, masses[f"{axis} 0.2 Hz"][j]), sea.ImpedanceGains(0, 0, 0, 0, 0), None, 3.0 / MANUAL_HZ, arm_force=hand)
    return runs


def saturation_map(masses: dict) -> dict:
    """Highest frequency tracked without saturation vs amplitude, per axis and actuator (force limit only).

    "tracked": steady error <= 10 % of the amplitude and the command inside the limit at every lower frequency
    of sea.saturation_frequency's log grid (then bisected; the grid's gaps are checked densely by the tests);
    "first saturation": the force limit alone (the error may already be large).
    """
    amps = np.array([2.0, 4.0, 6.0, 10.0, 15.0, 20.0, 25.0]) * 1e-3
    out = {"amplitude_mm": (amps * 1e3).tolist(), "tracked": {}, "first_saturation": {}, "tracking_limit_hz": {}}
    for axis, key in (("pitch", "pitch 0.2 Hz"), ("yaw", "yaw 0.2 Hz")):
        j = 0 if axis == "pitch" else 1
        for label, F in HAYDON_FORCES_N.items():
            ax = _axis(axis, masses[key][j], F)
            cl = sea.closed_loop(ax, sea.TABLE4[axis])
            name = f"{axis} {label}"
            out["tracked"][name] = sea.saturation_frequencies(ax, sea.TABLE4[axis], amps, cl=cl)
            out["first_saturation"][name] = sea.saturation_frequencies(ax, sea.TABLE4[axis], amps, cl=cl,
                                                                       max_error_fraction=None)
        out["tracking_limit_hz"][axis] = sea.saturation_frequency(_axis(axis, masses[key][j], 1e9), sea.TABLE4[axis], amps[0], cl=cl)
    return out


def _gravity_disturbance(path: ad.ArmPath, arm, balancer) -> np.ndarray:
    """Arm-side force F_a along the yaw slider from unbalanced gravity (N), per path sample."""
    tau = bl.residual_torque(arm, balancer, path.theta[:, 1], float(path.theta[0, 0]))
    f = np.einsum("nji,nj->ni", path.J, np.stack([np.zeros_like(tau), tau], 1))  # spring force that holds it
    return -f[:, 1]


def v0_consistency(masses: dict, p: dict) -> dict:
    """Do Sect. 5.4's statements (yaw saturates at 0.2 Hz, pitch tracks at 0.4 Hz, 220 N) hold for an assumed
    no-load speed v0 and a balancer state? Steady state of the sampled loop with unbalanced gravity as F_a."""
    yaw_path = p["yaw 0.2 Hz"]
    states = {"ideal balancer": None, "spring tuned for the 2.44 kg arm": bl.design_balancer(ad.HUMAN_ARM.gravity_moment),
              "no balancer": "none"}
    N = int(round(1.0 / (TRACK_HZ * sea.PERIOD_S)))
    t = np.arange(N) * sea.PERIOD_S
    ref = sea.Sinusoid(AMPLITUDE_M, TRACK_HZ)
    dist = {name: (np.zeros(N) if st is None else
                   np.interp(t, yaw_path.t, _gravity_disturbance(yaw_path, ad.DUMMY_ARM, None if st == "none" else st),
                             period=yaw_path.period_s)) for name, st in states.items()}
    inputs = {name: np.stack([ref.value(t), ref.rate(t), Fa], 1) for name, Fa in dist.items()}  # the same for every v0
    fine = np.arange(10.0, 150.01, 2.5) * 1e-3
    rows, verdicts = [], {name: [] for name in states}
    # the loops, the pitch phasors and the yaw responses do not depend on v0 (the force-speed line acts only in
    # the limit checks below): computed once, not once per v0 (the same numbers)
    pitch_R = sea.closed_loop(_axis("pitch", masses["pitch 0.4 Hz"][0], 220.0), sea.TABLE4["pitch"]).response(PITCH_MAX_HZ) * AMPLITUDE_M
    ycl = sea.closed_loop(_axis("yaw", masses["yaw 0.2 Hz"][1], 220.0), sea.TABLE4["yaw"])
    responses = {name: sea.periodic_response(ycl, u, max_harmonic=64) for name, u in inputs.items()}
    for v0 in (None,) + tuple(fine):
        pax = _axis("pitch", masses["pitch 0.4 Hz"][0], 220.0, v0)
        pitch_ok = bool(sea._within_limits(pax, pitch_R)[0])  # sea.within_limits on the kept phasors
        yax = _axis("yaw", masses["yaw 0.2 Hz"][1], 220.0, v0)
        for name, y in responses.items():
            sat = bool(np.any(np.abs(y[:, 5]) > sea.available_force(yax, y[:, 1])))
            if v0 is not None:
                verdicts[name].append((v0, pitch_ok and sat))
            if v0 is None or any(abs(v0 - x) < 1e-9 for x in ASSUMED_NO_LOAD_SPEEDS_M_S):
                rows.append({"no_load_speed_mm_s": None if v0 is None else v0 * 1e3, "balancer": name,
                             "pitch_0.4Hz_tracks": pitch_ok, "yaw_0.2Hz_peak_force_N": float(np.max(np.abs(y[:, 5]))),
                             "yaw_0.2Hz_peak_speed_mm_s": float(np.max(np.abs(y[:, 1])) * 1e3), "yaw_0.2Hz_saturates": sat})
    both = {name: [v * 1e3 for v, ok in vs if ok] for name, vs in verdicts.items()}
    return {"rows": rows, "v0_scanned_mm_s": [fine[0] * 1e3, fine[-1] * 1e3, 2.5],
            "v0_where_both_statements_hold_mm_s": {k: ([min(v), max(v)] if v else None) for k, v in both.items()},
            "paper": "yaw saturates at 0.2 Hz; pitch tracks up to 0.4 Hz (220 N)"}


def rom_poles(n: int = 16) -> dict:
    """Spectral radius and least damping ratio of the sampled loop per ROM pose, each axis with its pose's
    reflected mass, for both arms and both readings of Fig. 15 (with / without the force feedforward)."""
    from dataclasses import replace

    TP, TY = lan.rom_grid(n, n)
    out = {"theta_p_deg": np.degrees(TP[:, 0]).tolist(), "theta_y_deg": np.degrees(TY[0]).tolist(), "cases": {}}
    for arm_name, arm in (("dummy", ad.DUMMY_ARM), ("2.44 kg arm", ad.HUMAN_ARM)):
        M = rm.reflected_matrix(arm, TP, TY)
        for j, axis in enumerate(("pitch", "yaw")):
            for ff in (True, False):
                g = replace(sea.TABLE4[axis], force_feedforward=ff)
                # every pose's loop at once: ClosedLoop.spectral_radius and .s_poles per row (the same
                # elementwise operations; the minimum and maximum over the kept poles are exact in any order)
                z = sea.loop_poles(_axis(axis, 1.0), g, M[..., j, j]).astype(complex)
                rad = np.max(np.abs(z), axis=1).reshape(TP.shape)
                s = sea.s_of_z(z, sea.PERIOD_S)
                keep = np.isfinite(s) & (np.abs(s) > 1e-9)
                zeta = np.min(np.where(keep, -s.real / np.where(keep, np.abs(s), 1.0), np.inf), axis=1).reshape(TP.shape)
                real = np.max(np.where(keep, s.real, -np.inf), axis=1).reshape(TP.shape)
                unstable = rad >= 1.0
                out["cases"][f"{arm_name}, {axis}, {'with' if ff else 'without'} feedforward"] = {
                    "spectral_radius": rad, "min_damping": zeta, "max_real_per_s": real, "unstable_fraction": float(unstable.mean()),
                    "mass_range_kg": [float(M[..., j, j].min()), float(M[..., j, j].max())],
                    "unstable_mass_range_kg": ([float(M[..., j, j][unstable].min()), float(M[..., j, j][unstable].max())]
                                               if unstable.any() else None),
                    "min_damping_stable": float(zeta[~unstable].min()) if (~unstable).any() else None}
    return out


def unstable_gains(masses: dict) -> dict:
    """K_d = 0 (no damping of the SEA resonance) is unstable; the smallest K_d that is stable across the ROM."""
    out = {}
    TP, TY = lan.rom_grid(12, 12)
    MD = rm.reflected_matrix(ad.DUMMY_ARM, TP, TY)
    for j, axis in enumerate(("pitch", "yaw")):
        g = sea.TABLE4[axis]
        bad = sea.ImpedanceGains(g.K_v, g.B_v, g.K_p, g.K_i, 0.0)
        cl = sea.closed_loop(_axis(axis, masses[f"{axis} 0.2 Hz"][j]), bad)
        s = cl.s_poles
        masses_rom = (float(MD[..., j, j].min()), float(MD[..., j, j].max()))

        def stable_everywhere(kd):
            return all(sea.closed_loop(_axis(axis, m), sea.ImpedanceGains(g.K_v, g.B_v, g.K_p, g.K_i, kd)).stable for m in masses_rom)

        lo, hi = 0.0, g.K_d
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if stable_everywhere(mid) else (mid, hi)
        out[axis] = {"gains": bad.as_table4(), "stable": cl.stable, "spectral_radius": cl.spectral_radius,
                     "max_real_pole_per_s": float(np.max(s.real[np.isfinite(s.real)])),
                     "min_stable_K_d_s_over_rom_masses": hi, "rom_mass_range_kg": masses_rom, "table4_K_d_s": g.K_d}
    return out


def interaction(masses: dict) -> dict:
    """Interaction force for a position error: f = K_v e at rest (checked in simulation), cuff force per degree."""
    out = {}
    TP, TY = lan.rom_grid(20, 23)
    pose = chain.pose_unchecked(lan.table2_design(), TP, TY)
    Jinv = np.linalg.inv(pose.J)  # dD/dtheta
    for j, axis in enumerate(("pitch", "yaw")):
        g = sea.TABLE4[axis]
        push = 20.0
        run = sea.simulate(_axis(axis, masses[f"{axis} 0.2 Hz"][j]), g, None, 3.0, arm_force=push)
        e = float(run.D_a[-1])  # the arm pushes + and the loop yields e = F_a / K_v
        dDdth = Jinv[..., j, j]
        K_theta = g.K_v * dDdth**2  # N·m / rad about the arm axis, aligned: tau = f dD/dtheta
        cuff = K_theta * math.radians(1.0) / ad.R_A_M
        out[axis] = {"K_v_N_per_mm": g.K_v / 1e3, "force_per_mm_N": g.K_v * 1e-3,
                     "sim_push_N": push, "sim_error_mm": e * 1e3, "sim_stiffness_N_per_mm": push / e / 1e3,
                     "cuff_force_per_deg_N_min_mean_max": [float(cuff.min()), float(lan.rom_mean(cuff, TP, TY)), float(cuff.max())],
                     "joint_stiffness_Nm_per_deg_min_max": [float(K_theta.min() * math.radians(1)), float(K_theta.max() * math.radians(1))]}
    return out


def balancer_study() -> dict:
    ty = np.radians(np.linspace(*lan.ROM_THETA_Y_DEG, 111))
    out = {"theta_y_deg": np.degrees(ty).tolist()}
    for arm in (ad.HUMAN_ARM, ad.DUMMY_ARM):
        b = bl.design_balancer(arm.gravity_moment)
        res = bl.residual_torque(arm, b, ty)
        out[arm.name] = {"a_mm": b.a_m * 1e3, "b_mm": b.b_m * 1e3, "a_b_mm2": b.a_m * b.b_m * 1e6, "preload_N": b.preload_N,
                         "spring_length_mm_range": [float(b.length(ty).min() * 1e3), float(b.length(ty).max() * 1e3)],
                         "max_spring_force_N": float(b.force(ty).max()),
                         "residual_max_abs_Nm": float(np.max(np.abs(res))), "unbalanced_max_Nm": arm.gravity_moment}
    b = bl.design_balancer(ad.HUMAN_ARM.gravity_moment)
    for eps in (-0.002, 0.002):
        r = bl.residual_torque(ad.HUMAN_ARM, bl.Balancer(b.stiffness_N_per_m, b.a_m, b.b_m, eps), ty)
        out[f"preload error {eps * 1e3:+g} mm"] = {"residual_max_abs_Nm": float(np.max(np.abs(r))), "residual_Nm": r}
    r = bl.residual_torque(ad.DUMMY_ARM, b, ty)
    out["dummy arm on the 2.44 kg arm's spring"] = {"residual_max_abs_Nm": float(np.max(np.abs(r))), "residual_Nm": r}
    fa = bl.forearm_for(ad.HUMAN_ARM)
    out["forearm"] = {"mass_kg": fa.mass_kg, "com_mm": fa.com_m * 1e3, "upper_arm_mm": fa.upper_arm_m * 1e3}
    yaw_F = _yaw_force_per_torque(ty)
    for tune_deg in (0.0, 60.0):
        bt = bl.design_balancer(bl.gravity_moment(ad.HUMAN_ARM, fa, math.radians(tune_deg)))
        for plane in ("vertical", "horizontal"):
            f = bl.Forearm(fa.mass_kg, fa.com_m, fa.upper_arm_m, plane)
            rows = {}
            for e in ELBOW_DEG:
                res = bl.residual_torque(ad.HUMAN_ARM, bt, ty, 0.0, f, math.radians(e))
                rows[f"{e:g}"] = {"residual_max_abs_Nm": float(np.max(np.abs(res))), "yaw_force_max_N": float(np.max(np.abs(res * yaw_F))),
                                  "residual_Nm": res}
            out[f"elbow, tuned at {tune_deg:g} deg, {plane} plane"] = {
                "full_moment_Nm": bl.gravity_moment(ad.HUMAN_ARM, fa, 0.0), "by_elbow_deg": rows}
    return out


def _yaw_force_per_torque(theta_y) -> np.ndarray:
    """Yaw slider force per N·m of yaw torque along theta_p = 0: f_y = (J^T Q)_y with Q = (0, 1)."""
    pose = chain.pose_unchecked(lan.table2_design(), 0.0, theta_y)
    return pose.J[..., 1, 1]


def selection_study(p: dict, masses: dict) -> dict:
    from .linear_actuators import load_linear_catalog

    cat = load_linear_catalog()
    motions = {"pitch": [], "yaw": []}
    for name, path in p.items():
        loads = ad.axis_loads(ad.DUMMY_ARM, path, gravity=False)
        for axis, m in sel.axis_motions(loads, name).items():
            motions[axis].append(m)
    TP, TY = lan.rom_grid(96, 111)
    pose = chain.pose_unchecked(lan.table2_design(), TP, TY)
    travel = {"pitch": float(np.ptp(pose.D_p)), "yaw": float(np.ptp(pose.D_y))}
    def sizing_json(result) -> dict:  # without the run's wall time: a re-run reproduces results.json byte for byte
        return {k: v for k, v in sel.linear_sizing_json(result).items() if k != "seconds"}

    out = {"experiments": sizing_json(sel.size_linear(cat, motions, strict=False)), "rom_travel_mm": {k: v * 1e3 for k, v in travel.items()}}
    try:
        out["experiments + whole ROM"] = sizing_json(sel.size_linear(cat, motions, travel, strict=False))
    except Exception as exc:  # noqa: BLE001 - an ExoOptError here is a result (nothing fits), reported as such
        out["experiments + whole ROM"] = {"error": str(exc)}
    try:
        sel.size_linear(cat, motions, strict=True)
        out["strict"] = "feasible"
    except Exception as exc:  # noqa: BLE001
        out["strict"] = str(exc)
    rates = np.array([5, 10, 20, 33, 35, 50, 75, 100, 150, 200]) * 1e3
    out["spring_rates"] = {}
    for j, axis in enumerate(("pitch", "yaw")):
        opts = sel.spring_rate_options(rates, masses[f"{axis} 0.2 Hz"][j], sea.MOTOR_MASS_KG, 220.0, sea.TABLE4[axis])
        pick = sel.select_spring_rate(opts, min_bandwidth_hz=1.0, max_resolution_N=1.0)
        out["spring_rates"][axis] = {"options": [o.__dict__ for o in opts], "selected_N_per_mm": None if pick is None else pick.stiffness_N_per_m / 1e3}
    ty = np.radians(np.linspace(*lan.ROM_THETA_Y_DEG, 111))
    brates = np.array([0.5, 1.0, 1.88, 2.5, 3.5, 5.0]) * 1e3
    bopts = sel.balancer_spring_options(ad.HUMAN_ARM.gravity_moment, brates, BALANCER_MAX_ATTACHMENT_M, ty)
    out["balancer_springs"] = {"options": [o.__dict__ for o in bopts], "max_attachment_mm": BALANCER_MAX_ATTACHMENT_M * 1e3,
                               "selected_N_per_mm": sel.select_balancer_spring(bopts).stiffness_N_per_m / 1e3}
    return out


# ------------------------------------------------------------------------------ compute


def compute_dynamics() -> DynamicsResult:
    """Run every piece of the section (about a minute on one core)."""
    secs = {}

    def timed(name, fn, *a):
        t0 = time.perf_counter()
        v = fn(*a)
        secs[name] = time.perf_counter() - t0
        return v

    maps = timed("reflected masses", lambda: {a: rm.reflected_mass_map(arm) for a, arm in (("human", ad.HUMAN_ARM), ("dummy", ad.DUMMY_ARM))})
    reflected = {a: {"map": m, "grid_mean": [m.grid_mean("M_ap"), m.grid_mean("M_ay")],
                     "integral_mean": [m.integral_mean("M_ap"), m.integral_mean("M_ay")],
                     "M_ap_range": [float(m.M_ap.min()), float(m.M_ap.max())], "M_ay_range": [float(m.M_ay.min()), float(m.M_ay.max())],
                     "M_apy_abs_max": float(np.abs(m.M_apy).max())} for a, m in maps.items()}
    reflected["readings"] = rm.readings(maps["human"])
    reflected["averaging"] = timed("reflected-mass averaging", rm.averaging_spread, ad.HUMAN_ARM)
    p = timed("paths", paths)
    loads = timed("inverse dynamics", lambda: {f"{k}, {'unbalanced' if g else 'balanced'}": ad.axis_loads(ad.DUMMY_ARM, v, gravity=g)
                                               for k, v in p.items() for g in (False, True)})
    masses = {k: path_mean_mass(ad.DUMMY_ARM, v) for k, v in p.items()}
    return DynamicsResult(
        arms=_arms(),
        gravity_check=timed("gravity check", gravity_check, ad.DUMMY_ARM),
        reflected=reflected,
        ke_check=timed("kinetic energy check", ke_check, ad.HUMAN_ARM),
        id_loads=loads,
        misaligned=timed("misaligned arm", misaligned_rows),
        runs=timed("SEA simulations", sea_runs, masses),
        run_masses={k: v.tolist() for k, v in masses.items()},
        saturation=timed("saturation map", saturation_map, masses),
        v0_consistency=timed("force-speed consistency", v0_consistency, masses, p),
        poles=timed("poles over the ROM", rom_poles),
        unstable=timed("unstable gains", unstable_gains, masses),
        interaction=timed("interaction force", interaction, masses),
        balancer=timed("balancer", balancer_study),
        selection=timed("selection", selection_study, p, masses),
        seconds=secs,
    )


# ------------------------------------------------------------------------------ writer


def _run_summary(run: sea.SeaRun, t0: float) -> dict:
    w = run.window(t0)
    return {"arm_mass_kg": run.axis.arm_mass_kg, "duration_s": float(run.t[-1]), "steady_from_s": t0,
            "tracking_error_max_mm": float(np.max(np.abs(run.D_ref - run.D_a)[w]) * 1e3),
            "D_a_amplitude_mm": float(np.ptp(run.D_a[w]) / 2 * 1e3),
            "spring_force_rms_N": run.rms(run.spring_force, t0), "spring_force_max_N": float(np.max(np.abs(run.spring_force[w]))),
            "motor_force_max_N": float(np.max(np.abs(run.F_motor[w]))), "motor_speed_max_mm_s": float(np.max(np.abs(run.v_m[w])) * 1e3),
            "saturated": bool(run.saturated.any()), "friction_N": run.axis.motor_friction_N}


def _results(r: DynamicsResult) -> dict:
    """The JSON-able results of the section (maps and time series left out; see the figures)."""
    runs = {k: _run_summary(v, v.t[-1] / 2 if k.startswith("fig18") else v.t[-1] / 3) for k, v in r.runs.items()}
    loads = {k: {"peak_motor_force_N": v.peak_motor_force.tolist(),
                 "peak_spring_deflection_mm": (np.max(np.abs(v.deflection), 0) * 1e3).tolist(),
                 "motor_travel_mm": (np.ptp(v.motor_displacement, 0) * 1e3).tolist(),
                 "peak_spring_force_N": np.max(np.abs(v.spring_force), 0).tolist(),
                 "max_abs_diff_two_inertia_model_N": np.max(np.abs(v.spring_force - v.reflected_model_force), 0).tolist()}
             for k, v in r.id_loads.items()}
    poles = {k: {kk: vv for kk, vv in v.items() if not isinstance(vv, np.ndarray)} for k, v in r.poles["cases"].items()}
    bal = {k: ({kk: vv for kk, vv in v.items() if not isinstance(vv, np.ndarray)} if isinstance(v, dict) else v)
           for k, v in r.balancer.items() if k != "theta_y_deg"}
    for k, v in bal.items():
        if isinstance(v, dict) and "by_elbow_deg" in v:
            v["by_elbow_deg"] = {e: {kk: vv for kk, vv in x.items() if kk != "residual_Nm"} for e, x in v["by_elbow_deg"].items()}
    return {
        "seed": lan.SEED,
        "assumptions": {"amplitude_mm": AMPLITUDE_M * 1e3, "tracking_hz": TRACK_HZ, "manual_hz": MANUAL_HZ,
                        "gravity": "+z1 (theta_y > 0 raises the arm)", "controller": "f_ref + parallel PID (Table 4)",
                        "no_load_speeds_assumed_mm_s": [v * 1e3 for v in ASSUMED_NO_LOAD_SPEEDS_M_S]},
        "arms": r.arms, "gravity_check": r.gravity_check, "kinetic_energy_check": r.ke_check,
        "reflected_masses": {"paper_kg": [rm.PAPER_M_AP_KG, rm.PAPER_M_AY_KG], "readings": r.reflected["readings"],
                             "averaging": r.reflected["averaging"],
                             **{a: {k: v for k, v in d.items() if k != "map"} for a, d in r.reflected.items()
                                if a not in ("readings", "averaging")}},
        "inverse_dynamics": loads, "misaligned_arm_eq26_28": r.misaligned,
        "sea_run_masses_kg": r.run_masses, "sea_runs": runs, "saturation_hz": r.saturation,
        "force_speed_consistency": r.v0_consistency, "closed_loop_over_rom": poles, "unstable_gain_set": r.unstable,
        "interaction": r.interaction, "balancer": bal, "selection": r.selection,
    }


def _rom_axes(ax, title: str) -> None:
    ax.set_xlabel(r"$\theta_p$ (deg)")
    ax.set_ylabel(r"$\theta_y$ (deg)")
    ax.set_title(title)


def _grid_legend(axes, fontsize=7) -> None:
    for ax in np.ravel(axes):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=fontsize)


def reflected_mass_figure(r: DynamicsResult):
    """M_ap and M_ay of the 2.44 kg arm over the ROM (eqs. (29)-(30)), log colour scale."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    m = r.reflected["human"]["map"]
    TP, TY = (np.degrees(x) for x in m.grids)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for ax, z, title in ((axes[0], m.M_ap, r"$M_{ap}$ (kg)"), (axes[1], m.M_ay, r"$M_{ay}$ (kg)")):
        levels = np.geomspace(z.min(), z.max(), 15)
        cs = ax.contourf(TP, TY, z, levels=levels, norm=LogNorm(), cmap="viridis")
        ax.contour(TP, TY, z, levels=levels, colors="k", linewidths=0.3)
        fig.colorbar(cs, ax=ax, format="%.0f", label="reflected mass (kg)")
        _rom_axes(ax, title)
    fig.suptitle("Reflected arm masses over the ROM, m = 2.44 kg, r = 135 mm (point mass), eqs. (29)-(30)")
    return fig


def inverse_dynamics_figure(r: DynamicsResult):
    """Motor forces and SEA deflections of the 0.2 Hz paths, balanced and unbalanced (Drake inverse dynamics)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), layout="constrained", sharex="col")
    for c, key in enumerate(("pitch 0.2 Hz", "yaw 0.2 Hz")):
        for g, ls in (("balanced", "-"), ("unbalanced", "--")):
            L = r.id_loads[f"{key}, {g}"]
            for j, name in enumerate(("pitch", "yaw")):
                axes[0, c].plot(L.path.t, L.motor_force[:, j], ls, label=f"F_{name[0]} ({g})")
                axes[1, c].plot(L.path.t, L.deflection[:, j] * 1e3, ls, label=f"x_{name[0]} ({g})")
        axes[0, c].set_title(f"dummy arm, {key}, D amplitude {AMPLITUDE_M * 1e3:g} mm")
        axes[0, c].set_ylabel("motor force (N)")
        axes[1, c].set_ylabel("SEA deflection (mm)")
        axes[1, c].set_xlabel("t (s)")
        _grid_legend(axes[:, c])
    fig.suptitle("Inverse dynamics (Drake) through the linkage: motor forces and spring deflections (balanced: ideal balancer)")
    return fig


def tracking_figure(r: DynamicsResult):
    """Fig. 18 in simulation: reference and D_a, motor and spring forces, pitch and yaw at 0.2 Hz."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), layout="constrained", sharex="col")
    for c, key in enumerate(("fig18 pitch 0.2 Hz", "fig18 yaw 0.2 Hz")):
        run = r.runs[key]
        axes[0, c].plot(run.t, run.D_ref * 1e3, "k--", label="reference")
        axes[0, c].plot(run.t, run.D_a * 1e3, label=r"$D_a$ (simulated)")
        axes[0, c].set_ylabel("D (mm)")
        axes[0, c].set_title(f"{key[6:]}, M_a = {run.axis.arm_mass_kg:.1f} kg (cf. seed Fig. 17-18)")
        axes[1, c].plot(run.t, run.F_motor, label="motor force")
        axes[1, c].plot(run.t, run.spring_force, label="spring force f")
        axes[1, c].set_ylabel("N")
        axes[1, c].set_xlabel("t (s)")
        _grid_legend(axes[:, c], 8)
    fig.suptitle("Impedance control, Table 4 gains, 1 kHz, 220 N: 0.2 Hz tracking in simulation")
    return fig


def zero_impedance_figure(r: DynamicsResult):
    """Fig. 19 in simulation: spring force under zero impedance per friction case, beside the seed's 7 N RMS."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    for c, axis in enumerate(("pitch", "yaw")):
        for k, run in r.runs.items():
            if k.startswith(f"fig19 {axis}"):
                axes[c].plot(run.t, run.spring_force, label=k[len(f"fig19 {axis} "):] + f" (RMS {run.rms(run.spring_force, run.t[-1] / 3):.2f} N)")
        axes[c].axhline(PAPER_ZERO_IMPEDANCE_RMS_N, color="k", ls=":", lw=1)
        axes[c].axhline(-PAPER_ZERO_IMPEDANCE_RMS_N, color="k", ls=":", lw=1, label="seed: RMS < 7 N")
        axes[c].set_title(f"{axis}: zero impedance, hand motion 15 mm, 0.6 Hz (cf. seed Fig. 19)", fontsize=9)
        axes[c].set_xlabel("t (s)")
        axes[c].set_ylabel("spring force f (N)")
        axes[c].grid(alpha=0.3)
        axes[c].legend(fontsize=7)
    return fig


def saturation_figure(r: DynamicsResult):
    """Highest tracked / first saturating frequency vs amplitude per axis and actuator."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0), layout="constrained")
    amps = r.saturation["amplitude_mm"]
    for c, axis in enumerate(("pitch", "yaw")):
        for label in HAYDON_FORCES_N:
            name = f"{axis} {label}"
            axes[c].plot(amps, r.saturation["tracked"][name], "o-", label=f"{label}: tracked to 10 % and unsaturated")
            axes[c].plot(amps, r.saturation["first_saturation"][name], "x:", label=f"{label}: first saturation")
        paper_f = PITCH_MAX_HZ if axis == "pitch" else TRACK_HZ
        axes[c].plot([AMPLITUDE_M * 1e3], [paper_f], "k*", ms=12,
                     label="seed: " + ("tracks at 0.4 Hz" if axis == "pitch" else "saturates at 0.2 Hz") + " (amplitude assumed)")
        axes[c].set_yscale("log")
        axes[c].set_xlabel("slider amplitude (mm)")
        axes[c].set_ylabel("frequency (Hz)")
        axes[c].set_title(f"{axis} (force limit only; no force-speed line)")
        axes[c].grid(alpha=0.3, which="both")
        axes[c].legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)  # below: off the data
    return fig


def poles_figure(r: DynamicsResult):
    """Slowest closed-loop pole over the ROM, with and without the force feedforward."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), layout="constrained")
    tp, ty = r.poles["theta_p_deg"], r.poles["theta_y_deg"]
    for i, axis in enumerate(("pitch", "yaw")):
        for c, ff in enumerate(("with", "without")):
            case = r.poles["cases"][f"dummy, {axis}, {ff} feedforward"]
            z = case["max_real_per_s"]
            lim = float(np.max(np.abs(z)))
            cs = axes[i, c].contourf(tp, ty, z.T, levels=np.linspace(-lim, lim, 21), cmap="RdBu_r")
            if z.max() > 0 > z.min():
                axes[i, c].contour(tp, ty, z.T, levels=[0.0], colors="k", linewidths=1.5)
            fig.colorbar(cs, ax=axes[i, c], label="max Re(s) (1/s)")
            _rom_axes(axes[i, c], f"{axis}, Table 4, {ff} force feedforward: unstable {100 * case['unstable_fraction']:.1f}% of the grid")
    fig.suptitle("Slowest closed-loop pole across the ROM (dummy arm; reflected mass of each pose; 1 kHz)")
    return fig


def balancer_figure(r: DynamicsResult):
    """Residual yaw torque of the balancer: preload errors, the dummy arm, the elbow angle."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0), layout="constrained")
    tyd = r.balancer["theta_y_deg"]
    for k in ("preload error -2 mm", "preload error +2 mm", "dummy arm on the 2.44 kg arm's spring"):
        axes[0].plot(tyd, r.balancer[k]["residual_Nm"], label=k)
    axes[0].axhline(0, color="k", lw=0.8)
    axes[0].set_title("residual yaw torque: zero-free-length balance, 1.88 N/mm")
    for e, x in r.balancer["elbow, tuned at 0 deg, vertical plane"]["by_elbow_deg"].items():
        axes[1].plot(tyd, x["residual_Nm"], label=f"elbow {e} deg (vertical plane)")
    for e, x in r.balancer["elbow, tuned at 0 deg, horizontal plane"]["by_elbow_deg"].items():
        if e in ("90", "120"):
            axes[1].plot(tyd, x["residual_Nm"], ":", label=f"elbow {e} deg (horizontal plane)")
    axes[1].set_title("elbow angle effect, spring tuned for the straight arm + forearm")
    for ax in axes:
        ax.set_xlabel(r"$\theta_y$ (deg)")
        ax.set_ylabel("N·m (yaw motor must supply)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return fig


def sea_stiffness_figure(r: DynamicsResult):
    """SEA spring rate: force resolution, tracking bandwidth and natural frequency."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0), layout="constrained")
    for axis in ("pitch", "yaw"):
        opts = r.selection["spring_rates"][axis]["options"]
        k = [o["stiffness_N_per_m"] / 1e3 for o in opts]
        axes[0].plot(k, [o["force_resolution_N"] for o in opts], "o-", label=f"{axis}: resolution (12-bit)")
        axes[1].plot(k, [o["tracking_bandwidth_hz"] for o in opts], "o-", label=f"{axis}: tracking bandwidth")
        axes[1].plot(k, [o["natural_frequency_hz"] for o in opts], "x:", label=f"{axis}: SEA natural frequency")
    kfit = 2 * 220.0 / sel.POT_TRAVEL_M / 1e3
    for ax in axes:
        ax.axvline(33.0, color="k", ls="--", lw=1, label="seed: 33 N/mm")
        ax.axvline(kfit, color="tab:red", ls=":", lw=1, label=f"220 N within the pot's +-6.35 mm: k >= {kfit:.1f}")
        ax.set_xscale("log")
        ax.set_xlabel("SEA spring rate (N/mm)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("force resolution (N)")
    axes[1].set_ylabel("Hz")
    fig.suptitle("SEA spring: force resolution vs bandwidth (Table 4 gains, mean reflected masses)")
    return fig


FIGURES = {  # file stem -> figure function
    "dyn_reflected_masses": reflected_mass_figure,
    "dyn_inverse_dynamics": inverse_dynamics_figure,
    "fig18_tracking_sim": tracking_figure,
    "fig19_zero_impedance_sim": zero_impedance_figure,
    "dyn_saturation_frequency": saturation_figure,
    "dyn_closed_loop_poles": poles_figure,
    "dyn_balancer": balancer_figure,
    "dyn_sea_stiffness": sea_stiffness_figure,
}


def _figures(r: DynamicsResult) -> dict:
    """The section's figures by file stem (one function per figure, FIGURES)."""
    return {name: figure(r) for name, figure in FIGURES.items()}


def selection_heading(scen: str, s: dict) -> str:
    """The line above a selection table: the scenario, the ROM travel where it applies, and that the selection is
    non-strict (an unverified check is listed, not refused; the strict result is stated below the tables)."""
    return render(__package__, "selection_heading.md.j2", scen=scen, s=s)


def markdown_numbers(res: dict) -> dict:
    """The section's derived numbers (maxima, shares, which rows qualify): what dynamics.md.j2 quotes beyond `res`."""
    idl, runs, b, s = res["inverse_dynamics"], res["sea_runs"], res["balancer"], res["selection"]
    fig18 = [v for k, v in runs.items() if k.startswith("fig18")]
    elbow = [k for k, v in b.items() if isinstance(v, dict) and "by_elbow_deg" in v]

    def worst(tune, plane, key="residual_max_abs_Nm"):
        return max(x[key] for x in b[f"elbow, tuned at {tune:g} deg, {plane} plane"]["by_elbow_deg"].values())

    vertical = b["elbow, tuned at 0 deg, vertical plane"]
    options = {ax: s["spring_rates"][ax]["options"] for ax in ("pitch", "yaw")}
    return {
        "grid_sizes": {k: rm.grid_size(float(k)) for k in res["reflected_masses"]["averaging"]["plain_mean_by_step_deg"]},
        "integral_minus_seed_kg": [m - seed for m, seed in zip(res["reflected_masses"]["averaging"]["integral_mean"],
                                                               (rm.PAPER_M_AP_KG, rm.PAPER_M_AY_KG))],
        "inverse_dynamics_rows": {k: [*np.round(v["peak_motor_force_N"], 2), *np.round(v["peak_spring_deflection_mm"], 3),
                                      *np.round(v["motor_travel_mm"], 2), *np.round(v["max_abs_diff_two_inertia_model_N"], 2)]
                                  for k, v in idl.items()},
        "balanced_max_N": max(max(v["peak_motor_force_N"]) for k, v in idl.items() if k.endswith("balanced") and "unbalanced" not in k),
        "unbalanced_yaw_N": [v["peak_motor_force_N"][1] for k, v in idl.items() if k.endswith("unbalanced")],
        "fig18_error_max_mm": max(v["tracking_error_max_mm"] for v in fig18),
        "fig18_motor_force_max_N": max(v["motor_force_max_N"] for v in fig18),
        "ideal_v0_row": next(x for x in res["force_speed_consistency"]["rows"]
                             if x["no_load_speed_mm_s"] is None and x["balancer"] == "ideal balancer"),
        "balancer_arms": [k for k, v in b.items() if isinstance(v, dict) and "a_mm" in v], "elbow_cases": elbow,
        "elbow_90_vertical_pct": 100 * vertical["by_elbow_deg"]["90"]["residual_max_abs_Nm"] / vertical["full_moment_Nm"],
        "elbow_yaw_force_max_N": worst(0, "vertical", "yaw_force_max_N"),
        "elbow_worst_Nm": {pl: (worst(0, pl), worst(60, pl)) for pl in ("vertical", "horizontal")},
        "pot_half_travel_mm": sel.POT_TRAVEL_M / 2 * 1e3, "min_spring_rate_N_per_mm": 2 * 220.0 / sel.POT_TRAVEL_M / 1e3,
        "seed_spring_pot_force_N": 33e3 * sel.POT_TRAVEL_M / 2,
        "unstable_rates_N_per_mm": sorted({o["stiffness_N_per_m"] / 1e3 for opts in options.values() for o in opts if not o["stable"]}),
        "peak_bandwidth_rate_N_per_mm": {ax: max(opts, key=lambda o: o["tracking_bandwidth_hz"])["stiffness_N_per_m"] / 1e3
                                         for ax, opts in options.items()},
        "seed_balancer_attachment_mm": next(o for o in s["balancer_springs"]["options"]
                                            if abs(o["stiffness_N_per_m"] - 1880) < 1e-6)["attachment_m"] * 1e3,
    }


def _markdown(res: dict) -> str:
    """The section's Markdown: templates/dynamics.md.j2 filled from the results dict."""
    from pathlib import Path

    from ...springs import zfl
    from .linear_actuators import DEFAULT_CATALOG
    from .study import names

    return render(__package__, "dynamics.md.j2", res=res, d=markdown_numbers(res), names=names(), module=__name__,
                  zfl_module=zfl.__name__, catalog=DEFAULT_CATALOG.relative_to(Path(__file__).parent).as_posix(),
                  cell=cell, comparison_table=comparison_table, seed_rows=seed_comparisons(res), frictions_n=FRICTIONS_N,
                  paper_zero_impedance_rms_n=PAPER_ZERO_IMPEDANCE_RMS_N, elbow_deg=ELBOW_DEG)


def seed_comparisons(res: dict) -> list:
    """The seed's figures and statements beside ours (verdicts of exo_opt.studies.compare)."""
    from ...studies.compare import Comparison, Verdict, check_value

    av = res["reflected_masses"]["averaging"]
    grid1 = av["plain_mean_by_step_deg"]["1"]
    runs = res["sea_runs"]
    fig18 = [runs[k] for k in runs if k.startswith("fig18")]
    fig19 = {k: v for k, v in runs.items() if k.startswith("fig19")}
    fig19_max = max(v["spring_force_rms_N"] for v in fig19.values())
    yaw_sat = any(v["saturated"] for k, v in runs.items() if k.startswith("fig18 yaw"))
    rows = []
    # Sect. 5.1 prints 37.5 / 95.5 kg as "the average value ... in the range of motion", without the
    # averaging: ours is the plain mean over the 1 deg grid; its distance from the integral mean is
    # the tolerance (the average is not defined better than that), wider than the printing (0.05 kg)
    for j, (name, seed) in enumerate((("M_ap, aligned 2.44 kg arm at 135 mm (kg)", rm.PAPER_M_AP_KG),
                                      ("M_ay, same arm (kg)", rm.PAPER_M_AY_KG))):
        ours, integral = grid1[j], av["integral_mean"][j]
        tol = abs(ours - integral)
        rows.append(Comparison(name, seed, ours, check_value(ours, seed, printed=None, tolerance=tol),
                               f"I = m r^2 (the printed 1/2 of eq. (30) gives half); plain mean over the 1 deg ROM grid (96x111 poses); "
                               f"0.5 deg grid {av['plain_mean_by_step_deg']['0.5'][j]:.2f}, integral mean {integral:.2f} kg "
                               f"({100 * (integral - seed) / seed:+.1f} %); tolerance {tol:.2f} kg = 1 deg grid - integral, "
                               "the seed not saying how it averaged"))
    rows += [
        Comparison("Fig. 18: 0.2 Hz pitch and yaw tracked (max steady error, mm)", "tracked",
                   max(v["tracking_error_max_mm"] for v in fig18),
                   Verdict.REPRODUCED if max(v["tracking_error_max_mm"] for v in fig18) < 1.0 else Verdict.DEVIATES,
                   "Table 4 gains with a force feedforward, dummy arm, 15 mm amplitude (assumed)"),
        Comparison("Fig. 17-18: yaw saturates at 0.2 Hz with 220 N", "saturates", "saturates" if yaw_sat else "no saturation",
                   Verdict.REPRODUCED if yaw_sat else Verdict.NOT_REPRODUCIBLE,
                   "inertia alone needs a few N at 0.2 Hz; no stepper speed in the scanned range makes both "
                   "statements of the seed true (see saturation above)"),
        Comparison("Fig. 19: zero-impedance spring force RMS (N)", "< 7", fig19_max,
                   Verdict.REPRODUCED if fig19_max < 7.0 else Verdict.DEVIATES,
                   "largest over the frictionless, motor-free and 5-10 N friction runs"),
        Comparison("Fig. 20-21: spring force with locked passive joints", "measured on subjects", None,
                   Verdict.NOT_REPRODUCIBLE,
                   "needs the subjects' humeral-head motion and tissue compliance, which the seed does not give"),
    ]
    return rows


def dynamics_section(result: DynamicsResult | None = None):
    """(markdown, results dict, figures) of the dynamics section; computes the result when none is given."""
    r = result or compute_dynamics()
    res = _results(r)
    return _markdown(res), res, _figures(r)
