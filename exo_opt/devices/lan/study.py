"""Study `lan`: the parallel shoulder exoskeleton of seed 004_0ab840ec528ecf37.txt.

Reproduces Table 2's D ranges, Fig. 8 (torque ratios), Fig. 9 (singularities, Types 1-5), the
torque capability claims (Sect. 2.2), redoes the dimensional synthesis, and reproduces Table 5
and the passive-joint ranges of the adaptive mechanism (Sect. 4.4). `compute()` returns a
`LanStudy` (numbers, arrays, comparison rows); `readme`, `results_json` and `figures` write it;
`run` writes reports/lan/.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import mechanism as lan
from . import adaptive as ad
from ...numerics import finite_difference_jacobian
from ...report_writer import markdown_table
from ...studies.runner import part
from ...studies.compare import (Comparison, Verdict, agreement_sentence, assumptions_markdown, check_value,
                                comparison_table, results_with_comparisons, verdict_legend)

STUDY_STARTS = 3  # Latin-hypercube starts per chain in the study (the CLI default is 12)

# Table 5 "calculated" column, d = (50, -50, 50) mm: (theta_p, theta_y) deg -> x_a mm, theta_a1, theta_a2 deg
TABLE5 = [((0.0, 2.5), (32.6, -17.5, 16.1)), ((9.5, -7.9), (32.4, -14.9, 18.7)), ((19.8, 17.9), (-8.4, -19.7, 20.8))]
TABLE5_D_MM = (50.0, -50.0, 50.0)
TABLE3_MM = {  # Table 3: ranges of d_x, d_y, d_z (mm) per subject
    "S1": ((-54, 25), (-33, 74), (-48, 22)),
    "S2": ((-60, 58), (-38, 54), (-42, 26)),
    "S3": ((-55, 38), (-32, 44), (-70, 21)),
}
PAPER_PASSIVE = {"x_a_mm": (-27.8, 80.5), "theta_a1_deg": (-19.2, 5.0), "theta_a2_deg": (-21.8, 8.6)}
PAPER_SINGULAR = {
    "type1_max_theta_y_deg_over_rom_pitch": -57.0,
    "type2_max_theta_p_deg": -35.0,
    "type3_max_theta_p_deg_over_rom_yaw": -24.0,
    "type4_theta_p_deg": -30.0,
    "type5_theta_p_deg": 89.0,
}
PAPER_CLOSEST_SINGULARITY = 3  # Sect. 3.3: Type 3 is the singularity nearest the ROM
# verdict tolerances
TOL_TABLE2_MM = 0.1  # Table 2 prints 0.01 mm; our D ranges come from a grid (96 x 111) and a re-derived r4
# Sect. 3.3 prints every singularity figure as a whole degree, with no "about" ("Type 1 occurs when
# theta_y is smaller than -57°", 004_0ab840ec528ecf37.txt): half a degree is the printing. Our
# figures move far less than that with a finer contour grid or Table 2's printed angles (measured by
# `singularity_precision`: <= 0.11 and <= 0.007 deg), so no wider tolerance is used.
PRINTED_SINGULAR_DEG = 0.5
SEED_SINGULAR_WORDS = {  # Sect. 3.3, verbatim (the seed's θ_v is its OCR of θ_y)
    "type1_max_theta_y_deg_over_rom_pitch": "Type 1 occurs when θ_y is smaller than -57°",
    "type2_max_theta_p_deg": "This case occurs when θ_p is less than -35°",
    "type3_max_theta_p_deg_over_rom_yaw": "Type 3 occurs when θ_p is less than -24°",
    "type4_theta_p_deg": "Type 4 occurs at θ_p = -30°",
    "type5_theta_p_deg": "Type 5 occurs at θ_p = 89°",
}


def chain_checks(design) -> dict:
    """Table 2 D ranges and r4 consistency."""
    tp = np.radians(np.array(lan.ROM_THETA_P_DEG))
    st_p = lan.inverse_unchecked(design, tp, 0.0)
    TP, TY = lan.rom_grid(96, 111)
    st = lan.inverse_unchecked(design, TP, TY)
    st0 = lan.inverse_unchecked(design, 0.0, np.radians(np.array(lan.ROM_THETA_Y_DEG)))
    pc, yc = design.slider_cranks()
    return {
        "D_p_mm_at_rom_ends": (st_p.D_p / lan.MM).tolist(),
        "D_y_mm_box_extremes": [float(np.min(st.D_y) / lan.MM), float(np.max(st.D_y) / lan.MM)],
        "D_y_mm_at_theta_p_0": (st0.D_y / lan.MM).tolist(),
        "r4p_mm_derived": pc.r4 / lan.MM,
        "r4y_mm_derived": yc.r4 / lan.MM,
    }


def jacobian_checks(design) -> dict:
    """Analytic Jacobian vs central differences and virtual work over a ROM grid."""
    TP, TY = lan.rom_grid(7, 7)
    worst_fd, worst_vw = 0.0, 0.0
    rng = np.random.default_rng(0)
    for tp, ty in zip(TP.ravel(), TY.ravel()):
        st = lan.inverse_unchecked(design, tp, ty)
        J = lan.jacobian(design, st)

        def fwd(D):
            s = lan.forward_unchecked(design, D[0], D[1])
            return np.array([s.theta_p, s.theta_y])

        Jfd = finite_difference_jacobian(fwd, np.array([st.D_p, st.D_y]), h=1e-7)
        worst_fd = max(worst_fd, float(np.max(np.abs(J - Jfd)) / np.max(np.abs(J))))
        F = rng.uniform(-890, 890, 2)
        s = lan.statics(design, st, F[0], F[1])
        dD = rng.normal(size=2) * 1e-4
        dth = J @ dD
        work_in, work_out = F @ dD, s.Q_p * dth[0] + s.Q_y * dth[1]
        worst_vw = max(worst_vw, abs(work_in - work_out) / abs(work_in))
    return {"max_rel_err_fd": worst_fd, "max_rel_err_virtual_work": worst_vw}


def capability(design, n_p=39, n_y=45) -> dict:
    TP, TY = lan.rom_grid(n_p, n_y)
    st = lan.inverse_unchecked(design, TP, TY)
    out = {"TP": TP, "TY": TY}
    for motor in (lan.HAYDON_14, lan.HAYDON_23):
        cap = lan.torque_capability(design, st, motor.force_n)
        out[motor.name] = cap
    # work conservation: integral mean of Q_p over theta_p at theta_y = 0 equals F dD / dtheta
    tp = np.radians(np.linspace(*lan.ROM_THETA_P_DEG, 401))
    s0 = lan.inverse_unchecked(design, tp, 0.0)
    q = lan.statics(design, s0, lan.HAYDON_23.force_n, 0.0).Q_p
    out["Qp_integral_mean_Nm"] = float(np.trapezoid(q, tp) / (tp[-1] - tp[0]))
    out["F_dD_over_dtheta_Nm"] = float(lan.HAYDON_23.force_n * (s0.D_p[-1] - s0.D_p[0]) / (tp[-1] - tp[0]))
    ty = np.radians(np.linspace(*lan.ROM_THETA_Y_DEG, 2001))
    out["mean_sec_theta_y"] = float(np.trapezoid(1 / np.cos(ty), ty) / (ty[-1] - ty[0]))
    out["st"] = st  # the grid's mechanism state, reused by compute()
    out["yaw_mean_theta_p0_Nm"] = float(np.mean(out[lan.HAYDON_23.name].yaw[np.argmin(np.abs(TP[:, 0])), :]))
    span = np.max(st.D_y, axis=1) - np.min(st.D_y, axis=1)
    out["yaw_work_mean_Nm"] = float(np.mean(lan.HAYDON_23.force_n * span / np.radians(np.ptp(lan.ROM_THETA_Y_DEG))))
    out["yaw_alternatives_Nm"] = yaw_average_alternatives(design, out[lan.HAYDON_23.name].yaw)
    return out


def yaw_average_alternatives(design, yaw_grid_39x45, n: int = 201) -> dict:
    """Readings of the seed's '24 N·m yaw on average with 890 N' (Sect. 2.2), all at F = 890 N, in N·m."""
    F = lan.HAYDON_23.force_n
    TP, TY = lan.rom_grid(n, n)
    st = lan.inverse_unchecked(design, TP, TY)
    sy = lan.statics(design, st, 0.0, F)
    both = lan.statics(design, st, F, F)
    ty = TY[0]
    per_tp = np.trapezoid(np.abs(sy.tau_y), ty, axis=1) / (ty[-1] - ty[0])
    dth = np.radians(np.ptp(lan.ROM_THETA_Y_DEG))
    return {
        "integral mean of abs(tau_y) over the ROM box": lan.rom_mean(np.abs(sy.tau_y), TP, TY),
        "plain mean on a 39 x 45 grid": float(np.mean(yaw_grid_39x45)),
        "signed tau_y (no sign change in the ROM)": lan.rom_mean(sy.tau_y, TP, TY),
        "both motors at 890 N (tau_y depends on F_y only)": lan.rom_mean(np.abs(both.tau_y), TP, TY),
        "norm of (tau_p, tau_y) with both motors at 890 N": lan.rom_mean(np.hypot(both.tau_p, both.tau_y), TP, TY),
        "area-weighted on the sphere (cos theta_y)": lan.rom_mean(np.abs(sy.tau_y) * np.cos(TY), TP, TY) / lan.rom_mean(np.cos(TY), TP, TY),
        "mean(tau_2) x mean(tau_y/tau_2)": lan.rom_mean(np.abs(sy.tau2), TP, TY) * lan.rom_mean(np.abs(sy.f4), TP, TY),
        "RMS of tau_y": float(np.sqrt(lan.rom_mean(sy.tau_y ** 2, TP, TY))),
        "abs(tau_y) / cos(theta_y) (the 1/C_y of tau_p)": lan.rom_mean(np.abs(sy.tau_y) / np.cos(TY), TP, TY),
        "theta_p = 0 only": float(per_tp[np.argmin(np.abs(TP[:, 0]))]),
        f"theta_p = {np.degrees(TP[np.argmax(per_tp), 0]):.0f} deg only (largest over theta_p)": float(per_tp.max()),
        "theta_p = 75 deg only": float(per_tp[-1]),
        "F x 63 mm / 110 deg (whole stroke used at every theta_p)": F * lan.HAYDON_23.stroke_m / dth,
        "F x 65.39 mm (Table 2 D_y range) / 110 deg": F * (lan.TABLE2_D_Y_MM[1] - lan.TABLE2_D_Y_MM[0]) * lan.MM / dth,
    }


def passive_ranges() -> dict:
    """Passive-joint ranges over the ROM for every d in each Table 3 box (3 levels per axis)."""
    TP, TY = lan.rom_grid(20, 23)
    out = {}
    for subj, box in TABLE3_MM.items():
        xs, a1s, a2s = [], [], []
        for corner in itertools.product(*[np.linspace(lo, hi, 3) for lo, hi in box]):
            x, a1, a2 = ad.passive_unchecked(TP, TY, np.array(corner) * 1e-3)
            xs.append(x), a1s.append(a1), a2s.append(a2)
        out[subj] = {
            "x_a_mm": (float(np.min(xs) * 1e3), float(np.max(xs) * 1e3)),
            "theta_a1_deg": (float(np.degrees(np.min(a1s))), float(np.degrees(np.max(a1s)))),
            "theta_a2_deg": (float(np.degrees(np.min(a2s))), float(np.degrees(np.max(a2s)))),
        }
    return out


def _rom_distances(curves) -> dict[int, float]:
    """Signed Euclidean distance (deg) from the ROM box to each singular curve (negative: the curve enters it)."""
    p0, p1 = lan.ROM_THETA_P_DEG
    y0, y1 = lan.ROM_THETA_Y_DEG
    out = {}
    for k, lines in curves.items():
        pts = np.vstack(lines)
        dx = np.maximum.reduce([p0 - pts[:, 0], pts[:, 0] - p1, np.zeros(len(pts))])
        dy = np.maximum.reduce([y0 - pts[:, 1], pts[:, 1] - y1, np.zeros(len(pts))])
        d = np.hypot(dx, dy)
        inside = (dx == 0) & (dy == 0)
        out[k] = float(-1.0 if inside.any() else d.min())
    return out


@dataclass(frozen=True)
class LanStudy:
    """Everything the lan report shows: plain numbers (results), comparison rows and figure data."""

    results: dict  # the numbers of results.json (no comparison rows)
    comparisons: dict[str, tuple[Comparison, ...]]  # section -> rows
    ratio_grids: dict  # Fig. 8: TP, TY (rad) and tau_p/tau_7, tau_y/tau_2
    capability_grids: dict  # TP, TY (rad) and the size 23 pitch / yaw capability (N·m)
    curves: dict  # Fig. 9: singularity type -> polylines (deg)
    synthesis_curves: dict  # label -> (theta_p deg, Q_p N·m, theta_y deg, min |tau_y| N·m)
    synthesis_force_n: float
    synthesis_stroke_m: float
    dynamics: object = None  # the dynamics section's DynamicsResult (exo_opt/devices/lan/dynamics_study.py)


def _synthesis_curves(design, optimum, force_n: float) -> dict:
    """Q_p along theta_p (theta_y = 0) and the min over theta_p of |tau_y| along theta_y, for two designs."""
    out = {}
    for d, label in ((design, "Table 2"), (optimum, "synthesis optimum")):
        tp = np.radians(np.linspace(*lan.ROM_THETA_P_DEG, 60))
        s0 = lan.inverse_unchecked(d, tp, 0.0)
        q_p = lan.statics(d, s0, force_n, 0.0).Q_p
        TPs, TYs = lan.rom_grid(20, 60)
        sy = lan.inverse_unchecked(d, TPs, TYs)
        ty_min = np.min(np.abs(lan.statics(d, sy, 0.0, force_n).tau_y), axis=0)
        out[label] = (np.degrees(tp), q_p, np.degrees(TYs[0]), ty_min)
    return out


def _table2_rows(c: dict) -> tuple[Comparison, ...]:
    def row(quantity, seed, ours, printed=0.005, tolerance=TOL_TABLE2_MM, digits=None):
        v = check_value(ours, seed, printed=printed, tolerance=tolerance)
        reason = "" if v == Verdict.REPRODUCED else (f"within {tolerance:g} mm" if v.agrees else "")
        return Comparison(quantity, seed, ours, v, reason, digits=digits)

    return (
        row("D_p at theta_p = -20 / 75 deg (theta_y = 0)", [-23.67, 39.33], list(c["D_p_mm_at_rom_ends"])),
        row("D_y extremes over the ROM box", [-24.57, 40.82], list(c["D_y_mm_box_extremes"])),
        Comparison("D_y at theta_p = 0, theta_y = -40 / 70 deg", None, list(c["D_y_mm_at_theta_p_0"]),
                   Verdict.NOT_IN_SEED),
        row("r4p (D_p = 0 at neutral)", lan.TABLE2_R4P_MM, c["r4p_mm_derived"], tolerance=0.05, digits=3),
        row("r4y (D_y = 0 at neutral)", lan.TABLE2_R4Y_MM, c["r4y_mm_derived"], tolerance=0.05, digits=3),
    )


def singularity_precision(design, fine_n: int = 481) -> dict:
    """How much our Sect. 3.3 figures move (deg): with a fine_n^2 contour grid instead of 241^2, and
    with each 5R angle of Table 2 moved by its printing (+-0.005 deg); and theta_p (deg) where the
    Type 1 curve has the seed's theta_y (root finding, for the reason of that row)."""
    from scipy.optimize import brentq

    keys = list(PAPER_SINGULAR)
    base = lan.singularity_statements(design)
    fine = lan.singularity_statements(design, n=fine_n)
    grid = {k: abs(getattr(fine, k) - getattr(base, k)) for k in keys}
    printing = dict.fromkeys(keys, 0.0)
    for name, sign in itertools.product(("alpha24", "alpha35", "alpha45", "psi"), (1, -1)):
        moved = lan.singularity_statements(replace(design, **{name: getattr(design, name) + sign * np.radians(0.005)}))
        printing = {k: max(printing[k], abs(getattr(moved, k) - getattr(base, k))) for k in keys}
    seed1 = PAPER_SINGULAR["type1_max_theta_y_deg_over_rom_pitch"]
    at_seed = brentq(lambda tp: lan.type1_theta_y_deg(design, tp) - seed1, -30.0, -10.0, xtol=1e-8)
    return {"grid_deg": grid, "table2_printing_deg": printing, "fine_grid_n": fine_n,
            "type1_root_at_rom_edge_deg": lan.type1_theta_y_deg(design, lan.ROM_THETA_P_DEG[0]),
            "type1_theta_p_deg_at_seed_theta_y": float(at_seed)}


def _singularity_rows(s, rom_distance: dict, precision: dict) -> tuple[Comparison, ...]:
    """Sect. 3.3's five figures, judged at their printing (whole degrees: +-0.5 deg); `precision`:
    `singularity_precision`, quoted in the reason of a row that misses."""
    rows = []
    for key, quantity in (
            ("type1_max_theta_y_deg_over_rom_pitch", "Type 1 (theta5 = 180): highest theta_y on the curve for theta_p in the ROM"),
            ("type2_max_theta_p_deg", "Type 2 (theta4 = 180): largest theta_p on the curve"),
            ("type3_max_theta_p_deg_over_rom_yaw", "Type 3 (theta5 = 0): largest theta_p on the curve for theta_y in the ROM"),
            ("type4_theta_p_deg", "Type 4 (theta7 = 0)"),
            ("type5_theta_p_deg", "Type 5 (theta7 = 180)")):
        ours, seed = getattr(s, key), PAPER_SINGULAR[key]
        v = check_value(ours, seed, printed=PRINTED_SINGULAR_DEG)
        reason = "" if v == Verdict.REPRODUCED else (
            f"{abs(ours - seed):.2f} deg off, beyond the printing (whole degrees, ±{PRINTED_SINGULAR_DEG:g} deg); ours moves "
            f"{precision['grid_deg'][key]:.3f} deg with a {precision['fine_grid_n']}^2 grid and "
            f"{precision['table2_printing_deg'][key]:.3f} deg with Table 2's printed angles")
        if v != Verdict.REPRODUCED and key == "type1_max_theta_y_deg_over_rom_pitch":
            reason += (f"; the highest point in the ROM is the box edge theta_p = {lan.ROM_THETA_P_DEG[0]:g} deg "
                       f"(root finding: {precision['type1_root_at_rom_edge_deg']:.2f} deg); the curve is at {seed:g} deg for "
                       f"theta_p = {precision['type1_theta_p_deg_at_seed_theta_y']:.2f} deg (cause not found)")
        rows.append(Comparison(quantity, seed, ours, v, reason, SEED_SINGULAR_WORDS[key]))
    closest = min(rom_distance, key=rom_distance.get)
    rows.append(Comparison("singularity closest to the ROM box", f"Type {PAPER_CLOSEST_SINGULARITY}", f"Type {closest}",
                           Verdict.REPRODUCED if closest == PAPER_CLOSEST_SINGULARITY else Verdict.DEVIATES,
                           "distances below"))
    return tuple(rows)


def _capability_rows(avg23: dict) -> tuple[Comparison, ...]:
    paper = lan.PAPER_AVG_TORQUE_890N
    return (
        Comparison("pitch average, 890 N (N·m)", paper["pitch_Nm"], avg23["pitch_Nm"],
                   check_value(avg23["pitch_Nm"], paper["pitch_Nm"], printed=0.5)),
        Comparison("yaw average, 890 N (N·m)", paper["yaw_Nm"], avg23["yaw_Nm"],
                   check_value(avg23["yaw_Nm"], paper["yaw_Nm"], printed=0.5),
                   "the readings of the average tried below do not explain it"),
    )


def _table5_rows(table5: list) -> tuple[Comparison, ...]:
    rows = []
    for row in table5:
        for i, name in enumerate(("x_a (mm)", "theta_a1 (deg)", "theta_a2 (deg)")):
            ok = abs(row["paper"][i] - row["ours"][i]) <= row["tolerance"][i]
            rows.append(Comparison(name, row["paper"][i], row["ours"][i], Verdict.REPRODUCED if ok else Verdict.DEVIATES,
                                   f"tolerance {row['tolerance'][i]:.3f}",
                                   labels={"position": f"theta_p = {row['theta_p_deg']:g}, theta_y = {row['theta_y_deg']:g}"}))
    return tuple(rows)


def _synthesis_settings():
    from . import synthesis as syn

    return syn.SynthSettings(starts=STUDY_STARTS)


def _own_stroke_settings(chains: dict):
    """The synthesis settings with the stroke Table 2 itself needs (its D_y range over the ROM box)."""
    own_stroke = max(63.0, chains["D_y_mm_box_extremes"][1] - chains["D_y_mm_box_extremes"][0]) * lan.MM + 1e-6
    return replace(_synthesis_settings(), stroke_m=own_stroke)


# The independent long computations of `compute`: exo_opt.studies.runner runs them in parallel processes
# and passes their results to compute(parts); `compute()` alone computes them in turn.
PARTS = ("synthesis_part", "own_stroke_part", "dynamics_part")


def synthesis_part():
    """The dimensional synthesis with the study's settings (STUDY_STARTS starts per chain)."""
    from . import synthesis as syn

    return syn.synthesize(_synthesis_settings())


def own_stroke_part():
    """The local runs from Table 2 with the stroke Table 2 needs."""
    from . import synthesis as syn

    return syn.table2_local(_own_stroke_settings(chain_checks(lan.table2_design())))


def dynamics_part():
    from .dynamics_study import compute_dynamics

    return compute_dynamics()


def compute(parts: dict | None = None) -> LanStudy:
    """Run every lan computation (the synthesis with STUDY_STARTS starts, the dynamics section) and gather the results.

    parts: results of the PARTS functions computed elsewhere (by name); the missing ones are computed here.
    """
    from .cmd_synth import result_dict
    from . import synthesis as syn

    design = lan.table2_design()
    chains = chain_checks(design)
    jac = jacobian_checks(design)
    sing = lan.singularity_statements(design)
    curves = lan.singularity_curves(design)
    cap = capability(design)
    settings = _synthesis_settings()
    syn_res = part(parts, synthesis_part)
    syn_out = result_dict(syn_res, settings)
    local63 = syn.table2_local(settings, syn_res)  # the synthesis ran these starts already
    settings_own = _own_stroke_settings(chains)
    own_stroke = settings_own.stroke_m
    t2_own = syn.summary(design, settings_own)
    local_own = part(parts, own_stroke_part)
    passive = passive_ranges()
    table5 = []
    for (tp, ty), paper in TABLE5:
        r = ad.forward(np.radians(tp), np.radians(ty), np.array(TABLE5_D_MM) * 1e-3)
        # the seed prints the poses to 0.1 deg: output spread over pose inputs +-0.05 deg
        spread = np.zeros(3)
        for ddp, ddy in itertools.product((-0.05, 0.05), repeat=2):
            q = ad.forward(np.radians(tp + ddp), np.radians(ty + ddy), np.array(TABLE5_D_MM) * 1e-3)
            spread = np.maximum(spread, np.abs([(q.x_a - r.x_a) * 1e3, np.degrees(q.theta_a1 - r.theta_a1), np.degrees(q.theta_a2 - r.theta_a2)]))
        inv = ad.inverse(r.theta_ap, r.theta_ay, np.array(TABLE5_D_MM) * 1e-3)
        ours = (r.x_a * 1e3, np.degrees(r.theta_a1), np.degrees(r.theta_a2))
        table5.append({"theta_p_deg": tp, "theta_y_deg": ty, "paper": paper, "ours": ours, "tolerance": (0.05 + spread).tolist(),
                       "theta_ap_deg": np.degrees(r.theta_ap), "theta_ay_deg": np.degrees(r.theta_ay),
                       "inverse_theta_p_deg": np.degrees(inv.theta_p), "inverse_theta_y_deg": np.degrees(inv.theta_y)})  # fmt: skip
    # eqs. (24)/(25) consistency at the Table 5 poses with theta_ar = 20 deg
    roll = []
    for row in table5:
        r = ad.forward(np.radians(row["theta_p_deg"]), np.radians(row["theta_y_deg"]), np.array(TABLE5_D_MM) * 1e-3)
        a3 = ad.theta_a3(np.radians(20.0), r.theta_ap, r.theta_p, r.theta_ay)
        back = ad.theta_ar(a3, r.theta_a1, r.theta_a2, r.theta_y)
        roll.append(float(np.degrees(back)))

    avg = {m.name: {"pitch_Nm": lan.rom_mean(cap[m.name].pitch, cap["TP"], cap["TY"]), "yaw_Nm": lan.rom_mean(cap[m.name].yaw, cap["TP"], cap["TY"]),
                    "pitch_plain_grid_mean_Nm": float(np.mean(cap[m.name].pitch)),
                    "pitch_min_Nm": float(np.min(cap[m.name].pitch)), "yaw_min_Nm": float(np.min(cap[m.name].yaw)),
                    "yaw_pitch_hold_force_max_N": float(np.max(cap[m.name].yaw_pitch_hold_force))}
           for m in (lan.HAYDON_14, lan.HAYDON_23)}  # fmt: skip
    st = cap.pop("st")
    rp, ry = lan.torque_ratios(design, st)
    s1 = lan.statics(design, st, 1.0, 0.0)
    ratio17 = s1.tau1 / s1.tau7
    rom_distance = _rom_distances(curves)
    sing_precision = singularity_precision(design)

    results = {
        "seed": lan.SEED,
        "design_table2": design.as_table(),
        "chain_checks": chains,
        "table2_ranges_mm": {"D_p": lan.TABLE2_D_P_MM, "D_y": lan.TABLE2_D_Y_MM, "r4p": lan.TABLE2_R4P_MM, "r4y": lan.TABLE2_R4Y_MM},
        "jacobian_checks": jac,
        "singularities": {"ours": sing, "paper": PAPER_SINGULAR, "precision": sing_precision},
        "torque_ratios": {"tau_p_over_tau_7": [float(rp.min()), float(rp.mean()), float(rp.max())],
                          "tau_1_over_tau_7": [float(ratio17.min()), float(ratio17.mean()), float(ratio17.max())],
                          "tau_y_over_tau_2": [float(ry.min()), float(ry.mean()), float(ry.max())]},
        "torque_capability": avg,
        "paper_avg_torque_890N": lan.PAPER_AVG_TORQUE_890N,
        "work_conservation": {k: cap[k] for k in ("Qp_integral_mean_Nm", "F_dD_over_dtheta_Nm", "mean_sec_theta_y", "yaw_mean_theta_p0_Nm", "yaw_work_mean_Nm")},
        "yaw_average_alternatives_890N_Nm": cap["yaw_alternatives_Nm"],
        "tau_y_over_tau_2_by_theta_y": [float(np.mean(ry[:, 0])), float(np.mean(ry[:, np.argmin(np.abs(cap["TY"][0]))])), float(np.mean(ry[:, -1]))],
        "rom_distance_deg": rom_distance,
        "synthesis": syn_out,
        "table2_local_run_63mm": {c: {"min_torque_Nm": r.objective_nm, "feasible": r.feasible, "x": dict(zip(r.names, r.x))} for c, r in local63.items()},
        "table2_own_stroke_mm": own_stroke / lan.MM,
        "table2_summary_own_stroke": t2_own,
        "table2_local_run_own_stroke": {c: {"min_torque_Nm": r.objective_nm, "feasible": r.feasible, "x": dict(zip(r.names, r.x))} for c, r in local_own.items()},
        "table5": table5,
        "roll_eq24_eq25_roundtrip_deg_for_20": roll,
        "passive_ranges_box_worst_case": passive,
        "passive_ranges_paper": PAPER_PASSIVE,
    }  # fmt: skip
    comparisons = {
        "table2": _table2_rows(chains),
        "singularities": _singularity_rows(sing, rom_distance, sing_precision),
        "capability": _capability_rows(avg[lan.HAYDON_23.name]),
        "table5": _table5_rows(table5),
    }
    c23 = cap[lan.HAYDON_23.name]
    return LanStudy(
        results=results, comparisons=comparisons,
        ratio_grids={"TP": cap["TP"], "TY": cap["TY"], "tau_p_over_tau_7": rp, "tau_y_over_tau_2": ry},
        capability_grids={"TP": cap["TP"], "TY": cap["TY"], "pitch": c23.pitch, "yaw": c23.yaw},
        curves=curves, synthesis_curves=_synthesis_curves(design, syn_res.design, settings.force_n),
        synthesis_force_n=settings.force_n, synthesis_stroke_m=settings.stroke_m, dynamics=part(parts, dynamics_part),
    )


def results_json(study: LanStudy) -> dict:
    return results_with_comparisons(study.results, study.comparisons)


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study: LanStudy, report_dir: Path) -> Path:
    """reports/lan from a computed study: README.md (with the dynamics section), results.json, figures."""
    from .dynamics_study import dynamics_section, seed_comparisons

    dyn_md, dyn_results, dyn_figures = dynamics_section(study.dynamics)
    # the dynamics section's seed comparisons count in the report's verdict summary and results.json
    study = replace(study, comparisons={**study.comparisons, "dynamics": tuple(seed_comparisons(dyn_results))})
    results = {**results_json(study), "dynamics": dyn_results}
    md = readme(study).replace("\n## Verdicts\n", "\n" + dyn_md.rstrip() + "\n\n## Verdicts\n", 1)
    from ...studies.playback_section import write_with_playback
    from . import scene

    return write_with_playback(report_dir, md, results, {**figures(study), **dyn_figures}, scene)


# ------------------------------------------------------------------------------ figures


def figures(study: LanStudy) -> dict:
    import matplotlib.pyplot as plt

    figs = {}
    g = study.ratio_grids
    TP, TY = g["TP"], g["TY"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, z, title in ((axes[0], g["tau_p_over_tau_7"], r"(a) $\tau_p/\tau_7$ ($\tau_2 = 0$)"), (axes[1], g["tau_y_over_tau_2"], r"(b) $\tau_y/\tau_2$")):
        cs = ax.contourf(np.degrees(TP), np.degrees(TY), z, levels=14, cmap="viridis")
        ax.contour(np.degrees(TP), np.degrees(TY), z, levels=14, colors="k", linewidths=0.3)
        fig.colorbar(cs, ax=ax, label="torque ratio (N·m per N·m)")
        ax.set_xlabel(r"$\theta_p$ (deg)")
        ax.set_ylabel(r"$\theta_y$ (deg)")
        ax.set_title(title)
    fig.suptitle("Torque ratios over the ROM, Table 2 design (cf. seed Fig. 8)")
    figs["fig8_torque_ratios"] = fig

    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    colors = {1: "tab:red", 2: "tab:purple", 3: "tab:orange", 4: "tab:blue", 5: "tab:green"}
    for k, lines in study.curves.items():
        for i, line in enumerate(lines):
            ax.plot(line[:, 0], line[:, 1], color=colors[k], lw=1.8, label=f"Type {k}" if i == 0 else None)
    p0, p1 = lan.ROM_THETA_P_DEG
    y0, y1 = lan.ROM_THETA_Y_DEG
    ax.plot([p0, p1, p1, p0, p0], [y0, y0, y1, y1, y0], "k--", lw=1.2, label="ROM")
    ax.set_xlim(-60, 100)
    ax.set_ylim(-100, 120)
    ax.set_xlabel(r"$\theta_p$ (deg)")
    ax.set_ylabel(r"$\theta_y$ (deg)")
    ax.set_title("Singularity curves, Table 2 design (cf. seed Fig. 9)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    figs["fig9_singularities"] = fig

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    c = study.capability_grids
    for ax, z, title in ((axes[0], c["pitch"], r"pitch $|\tau_p|$, $F_p$ = 890 N"), (axes[1], c["yaw"], r"yaw $|\tau_y|$, $F_y$ = 890 N")):
        cs = ax.contourf(np.degrees(c["TP"]), np.degrees(c["TY"]), z, levels=14, cmap="magma")
        fig.colorbar(cs, ax=ax, label="N·m")
        ax.set_xlabel(r"$\theta_p$ (deg)")
        ax.set_ylabel(r"$\theta_y$ (deg)")
        ax.set_title(title)
    fig.suptitle("Output torque capability, Haydon size 23 (torque is linear in force: x 220/890 for size 14)")
    figs["torque_capability"] = fig

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0))
    for label, (tp_deg, q_p, ty_deg, ty_min) in study.synthesis_curves.items():
        axes[0].plot(tp_deg, q_p, label=label)
        axes[1].plot(ty_deg, ty_min, label=label)
    axes[0].set_xlabel(r"$\theta_p$ (deg)")
    axes[0].set_ylabel(r"$Q_p$ at $\theta_y = 0$ (N·m)")
    axes[1].set_xlabel(r"$\theta_y$ (deg)")
    axes[1].set_ylabel(r"min over $\theta_p$ of $|\tau_y|$ (N·m)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"Synthesis: torque over the ROM, F = {study.synthesis_force_n:g} N, stroke {study.synthesis_stroke_m * 1e3:g} mm")
    figs["synthesis"] = fig
    return figs


# ------------------------------------------------------------------------------ README

def readme(study: LanStudy) -> str:
    """README.md of reports/lan from the computed study (no computation here)."""
    from . import synthesis as syn

    r = study.results
    cmp = study.comparisons
    L = []
    L.append("# lan — parallel shoulder exoskeleton (seed 004_0ab840ec528ecf37.txt)\n")
    L.append("Slider-crank + 4R spherical pitch chain, slider-crank + 5R spherical yaw chain, statics, singularities, "
             "torque capability, dimensional synthesis and the adaptive mechanism, Table 2 dimensions. "
             "Produced by `exo-opt study lan`; single queries: `exo-opt linkage lan`, `exo-opt linkage lan-adaptive`, "
             "`exo-opt synth lan`.\n")  # fmt: skip
    L.append("## Table 2 motor ranges (branches pinned by them)\n")
    L.append(comparison_table(cmp["table2"], digits=2, unit="mm"))
    L.append("\nThe D_y range of Table 2 spans 65.39 mm, more than the 63 mm stroke of the Haydon size 14 motor the paper names.\n")
    j = r["jacobian_checks"]
    L.append("## Jacobians and statics\n")
    L.append(f"Analytic chain Jacobian d(theta_p, theta_y)/d(D_p, D_y) (eqs. (8)-(10), (14), implicit differentiation of the 5R closure) "
             f"vs central differences of the forward solver on a 7x7 ROM grid: max relative error {j['max_rel_err_fd']:.1e}. "
             f"Virtual work F.dD = Q.dtheta with the statics of eqs. (15)-(17): max relative error {j['max_rel_err_virtual_work']:.1e}.\n")  # fmt: skip
    L.append("## Singularities (Fig. 9)\n")
    L.append(comparison_table(cmp["singularities"], digits=2, unit="deg", words=True))
    rd = r["rom_distance_deg"]
    sp_ = r["singularities"]["precision"]
    L.append(f"\nThe seed prints all five figures as whole degrees (no 'about'): they are judged at that printing, ±{PRINTED_SINGULAR_DEG:g} deg. "
             f"Our curves are contour lines of a 241 x 241 grid; a {sp_['fine_grid_n']} x {sp_['fine_grid_n']} grid moves the figures by at most "
             f"{max(sp_['grid_deg'].values()):.2f} deg and Table 2's printed angles (±0.005 deg) by at most {max(sp_['table2_printing_deg'].values()):.3f} deg, "
             "so the printing alone sets the tolerance. Distance of each curve from the ROM box (deg, "
             "negative = inside): " + ", ".join(f"Type {k}: {v:.1f}" for k, v in rd.items()) + ".\n")  # fmt: skip
    L.append("![singularities](fig9_singularities.png)\n")
    tr = r["torque_ratios"]
    L.append("## Torque ratios (Fig. 8)\n")
    L.append(markdown_table(["ratio over the ROM", "min", "mean", "max"],
                            [("tau_p/tau_7 (tau_2 = 0; includes 1/cos theta_y)", *tr["tau_p_over_tau_7"]),
                             ("tau_1/tau_7 (4R alone, eq. (15))", *tr["tau_1_over_tau_7"]),
                             ("tau_y/tau_2 = f4", *tr["tau_y_over_tau_2"])]))  # fmt: skip
    span = {k: v[2] / v[0] for k, v in tr.items()}
    ye = r["tau_y_over_tau_2_by_theta_y"]
    L.append(f"\nSeed, Sect. 3.2: the averages are comparable, tau_p/tau_7 varies much less than tau_y/tau_2, and tau_y/tau_2 is much smaller near both "
             f"theta_y extremes. Ours: the means are {tr['tau_p_over_tau_7'][1]:.2f} and {tr['tau_y_over_tau_2'][1]:.2f}. The max/min spans are "
             f"{span['tau_p_over_tau_7']:.1f} for tau_p/tau_7, {span['tau_1_over_tau_7']:.1f} for tau_1/tau_7 and {span['tau_y_over_tau_2']:.1f} for tau_y/tau_2. "
             "So the 'much smaller variation' holds for the spherical 4R ratio tau_1/tau_7. The 1/cos(theta_y) of eq. (17) adds to tau_p/tau_7's spread. "
             f"Mean of tau_y/tau_2 over theta_p at theta_y = -40 / 0 / 70 deg: {ye[0]:.2f} / {ye[1]:.2f} / {ye[2]:.2f}.\n")  # fmt: skip
    L.append("![torque ratios](fig8_torque_ratios.png)\n")
    L.append("## Output torque capability (Sect. 2.2, Table 1)\n")
    tc = r["torque_capability"]
    rows = [(name, t["pitch_Nm"], t["pitch_min_Nm"], t["yaw_Nm"], t["yaw_min_Nm"], t["yaw_pitch_hold_force_max_N"])
            for name, t in tc.items()]
    L.append(markdown_table(["motor", "pitch avg (N·m)", "pitch min (N·m)", "yaw avg (N·m)", "yaw min (N·m)", "max pitch force to hold pitch (N)"], rows, 1))
    L.append("\nBeside the seed (Sect. 2.2, Table 1: 44 and 24 N·m on average with the 890 N motor):\n")
    L.append(comparison_table(cmp["capability"], digits=1))
    w = r["work_conservation"]
    L.append(f"\nAverages are integral means over the ROM box (trapezoid rule on a 39 x 45 theta_p x theta_y grid). A plain mean of the grid values "
             f"over-weights the box edges and gives {tc[lan.HAYDON_23.name]['pitch_plain_grid_mean_Nm']:.1f} N·m in pitch. Pitch = |tau_p| with F_p = F_max, F_y = 0 (then tau_y = 0). "
             f"Yaw = |tau_y| with F_y = F_max, while the pitch motor holds pitch; the last column is the pitch force that takes. "
             f"Ours differs from the seed by {100 * (tc[lan.HAYDON_23.name]['pitch_Nm'] / 44 - 1):+.0f}% in pitch and {100 * (tc[lan.HAYDON_23.name]['yaw_Nm'] / 24 - 1):+.0f}% in yaw. "
             "The seed does not say how it averages. By work conservation the integral mean of "
             f"Q_p = tau_p cos(theta_y) over theta_p at theta_y = 0 is F dD_p/dtheta = {w['F_dD_over_dtheta_Nm']:.2f} N·m (computed {w['Qp_integral_mean_Nm']:.2f}). "
             f"The mean of 1/cos(theta_y) over the yaw ROM is {w['mean_sec_theta_y']:.3f}. That raises the pitch figure to {w['F_dD_over_dtheta_Nm'] * w['mean_sec_theta_y']:.1f} N·m, close to the seed's 44. "
             f"For yaw, F x the per-theta_p D_y range / 110 deg gives {w['yaw_work_mean_Nm']:.1f} N·m (work conservation). "
             "The table below tries other readings of the seed's yaw average; we cannot explain the gap from the printed data.\n")  # fmt: skip
    alts = r["yaw_average_alternatives_890N_Nm"]
    L.append("Readings of the seed's yaw average (F = 890 N; seed: 24 N·m):\n")
    L.append(markdown_table(["reading", "yaw average (N·m)", "vs 24 N·m"], [(k, v, f"{100 * (v / 24 - 1):+.0f}%") for k, v in alts.items()], 2))
    near = [k for k, v in alts.items() if abs(v / 24 - 1) < 0.03]
    L.append("\n" + ("Within 3% of 24 N·m: " + "; ".join(near) + ". None of these is a reading the paper states."
                     if near else "None of these readings lands within 3% of 24 N·m.") + "\n")
    L.append("![capability](torque_capability.png)\n")
    sy = r["synthesis"]
    L.append("## Dimensional synthesis\n")
    L.append("Objective J = (min over the ROM of Q_p) + (min over the ROM of tau_y) at F = 890 N, stroke 63 mm. The ROM mean cannot be used: "
             "by virtual work it is F x stroke / range for any design that uses the whole stroke. "
             "Constraints: stroke, working modes, a 5 deg joint-angle margin to Types 1-3 and the slider-crank limits, "
             "Types 4/5 at least 5 deg outside the pitch ROM, bounds as in exo_opt/devices/lan/synthesis.py. "
             f"Method: COBYLA from Table 2 plus {sy['settings']['starts_per_chain'] - 1} Latin-hypercube starts per chain, then an SLSQP epigraph polish. "
             "The study uses few starts to stay fast; `exo-opt synth lan` uses 12.\n")  # fmt: skip
    o, t = sy["optimum"], sy["table2"]
    L.append(markdown_table(["parameter", "Table 2", "optimum"], [(k, t[k], o[k]) for k in o], 2))
    at_bound = [k for k, (lo, hi) in syn.BOUNDS.items() if min(abs(o[k] - lo), abs(o[k] - hi)) < 1e-3 * (hi - lo)]
    L.append("\nParameters of the optimum at a bound: " + (", ".join(at_bound) if at_bound else "none")
             + ". Where the optimum sits on a bound, the optimum is set by the bound, so those bounds are design decisions in their own right.\n")
    os_, ts = sy["optimum_summary"], sy["table2_summary"]
    rows = []
    for chain in ("pitch", "yaw"):
        rows.append((f"{chain}: ROM-min torque (N·m)", ts[chain]["min_torque_Nm"], os_[chain]["min_torque_Nm"]))
        rows.append((f"{chain}: stroke used (mm)", ts[chain]["D_range_mm"], os_[chain]["D_range_mm"]))
        rows.append((f"{chain}: feasible at 63 mm", ts[chain]["feasible"], os_[chain]["feasible"]))
    rows.append(("objective J (N·m)", ts["objective_Nm"], os_["objective_Nm"]))
    L.append("\n" + markdown_table(["", "Table 2", "optimum"], rows, 2))
    l63, lown = r["table2_local_run_63mm"], r["table2_local_run_own_stroke"]
    own = r["table2_summary_own_stroke"]
    L.append(f"\n**Is Table 2 a local optimum of J?** No. A local run started at Table 2 reaches a ROM-min pitch torque of {l63['pitch']['min_torque_Nm']:.2f} N·m "
             f"(Table 2: {ts['pitch']['min_torque_Nm']:.2f}) and a yaw value of {l63['yaw']['min_torque_Nm']:.2f} N·m at 63 mm. Table 2's yaw is infeasible at 63 mm. "
             f"With the stroke relaxed to what Table 2 itself needs ({r['table2_own_stroke_mm']:.2f} mm), Table 2's yaw is {own['yaw']['min_torque_Nm']:.2f} N·m "
             f"and the local run reaches {lown['yaw']['min_torque_Nm']:.2f} N·m. "
             "So Table 2 was not optimised for J. The paper's own objective is in [23], which we do not have.\n")  # fmt: skip
    L.append("![synthesis](synthesis.png)\n")
    L.append("## Adaptive mechanism (Sect. 4.4, Table 5)\n")
    L.append(comparison_table(cmp["table5"], digits=3, quantity_header="quantity (seed: calculated column)"))
    L.append(f"\nd = (50, -50, 50) mm, R_a = R_i = 180 mm. Tolerance = 0.05 (the seed rounds its outputs to 0.1) plus the output change when "
             f"theta_p, theta_y move by +-0.05 deg (the seed rounds its poses to 0.1 deg). The numeric inverse "
             f"(eqs. (19)-(22) solved with scipy root) returns the exoskeleton angles from (theta_ap, theta_ay) to "
             f"{max(abs(x['inverse_theta_p_deg'] - x['theta_p_deg']) + abs(x['inverse_theta_y_deg'] - x['theta_y_deg']) for x in r['table5']):.1e} deg.\n")  # fmt: skip
    pr = r["passive_ranges_box_worst_case"]
    rows = [("seed (Fig. 11 curves, S2)", *[f"{a:.1f} .. {b:.1f}" for a, b in r["passive_ranges_paper"].values()])]
    for subj, v in pr.items():
        rows.append((f"ours, worst case over Table 3 box {subj}", *[f"{a:.1f} .. {b:.1f}" for a, b in v.values()]))
    L.append(markdown_table(["passive-joint range over the ROM", "x_a (mm)", "theta_a1 (deg)", "theta_a2 (deg)"], rows))
    L.append("\nFig. 11's humeral-head curves are not printed as numbers, so we cannot redo the seed's ranges. For every ROM pose we take every "
             "misalignment in the Table 3 box (3 levels per axis, corners included) and give the resulting envelope. "
             "With corners included this approximates an upper bound on the seed's quantity. " + ("It contains the seed's ranges for S2."
             if all(pr["S2"][k][0] <= r["passive_ranges_paper"][k][0] and pr["S2"][k][1] >= r["passive_ranges_paper"][k][1] for k in pr["S2"])
             else "It does NOT contain the seed's ranges for S2.") + "\n")  # fmt: skip
    rt = r["roll_eq24_eq25_roundtrip_deg_for_20"]
    L.append(f"Eqs. (24)-(25): theta_a3 from theta_ar = 20 deg by (24), then theta_ar back from (25), gives {', '.join(f'{v:.2f}' for v in rt)} deg at the three Table 5 poses. "
             + ("So at these poses (25) inverts (24).\n" if max(abs(v - 20.0) for v in rt) < 1e-6 else "So with misalignment the two printed formulas are not exact inverses. Both are implemented as printed.\n"))  # fmt: skip
    every = [row for rows in cmp.values() for row in rows]
    L.append("## Verdicts\n")
    L.append(f"Over the comparison tables above: {agreement_sentence(every, 'comparisons')}. The verdicts used:\n")
    L.append(verdict_legend(every) + "\n")
    L.append("## Assumptions and deviations\n")
    L.append(assumptions_markdown(lan.__doc__, "exo_opt/devices/lan/mechanism.py") + "\n")
    return "\n".join(L)
