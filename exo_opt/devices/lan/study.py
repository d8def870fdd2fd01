"""Study `lan`: the parallel shoulder exoskeleton of seed 004_0ab840ec528ecf37.txt.

Reproduces Table 2's D ranges, Fig. 8 (torque ratios), Fig. 9 (singularities, Types 1-5), the
torque capability claims (Sect. 2.2), redoes the dimensional synthesis, and reproduces Table 5
and the passive-joint ranges of the adaptive mechanism (Sect. 4.4). `compute()` returns a
`LanStudy` (numbers, arrays, comparison rows); `readme`, `results_json` and `figures` write it;
`run` writes reports/lan/. The README's words are templates/readme.md.j2 (Jinja2 through exo_opt.templating),
filled from the results and the few derived numbers of `readme_numbers`; one function per figure (FIGURES).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import mechanism as lan
from . import adaptive as ad
from ...numerics import finite_difference_jacobian
from ...report_writer import fmt as cell
from ...templating import render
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


def singularity_precision(design, fine_n: int = 481, base=None) -> dict:
    """How much our Sect. 3.3 figures move (deg): with a fine_n^2 contour grid instead of 241^2, and
    with each 5R angle of Table 2 moved by its printing (+-0.005 deg); and theta_p (deg) where the
    Type 1 curve has the seed's theta_y (root finding, for the reason of that row). base: the design's own
    statements on the 241^2 grid when the caller has them (lan.singularity_statements(design))."""
    from scipy.optimize import brentq

    keys = list(PAPER_SINGULAR)
    base = lan.singularity_statements(design) if base is None else base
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


def own_stroke_part() -> dict:
    """The local runs from Table 2 with the stroke Table 2 needs, and Table 2's checks that use scipy.optimize's
    root finders (Table 5's numeric inverse, `singularity_precision`'s brentq) with the singularity curves they
    start from: this part's process imports scipy.optimize for SLSQP anyway, so the write's process need not
    (about 0.4 s CPU). Keys: table2_local, curves, singularities, singularity_precision, table5."""
    from . import synthesis as syn

    design = lan.table2_design()
    curves = lan.singularity_curves(design)
    sing = lan.singularity_statements(design, curves=curves)  # the same curves, contoured once
    return {"table2_local": syn.table2_local(_own_stroke_settings(chain_checks(design))), "curves": curves,
            "singularities": sing, "singularity_precision": singularity_precision(design, base=sing),
            "table5": table5_reproduction()}


def dynamics_part():
    from .dynamics_study import compute_dynamics

    return compute_dynamics()


def table5_reproduction() -> list:
    """Table 5 at d = TABLE5_D_MM: ours beside the seed's calculated column, the tolerance (0.05 for the seed's
    rounding plus the output spread when the printed poses move by +-0.05 deg) and the numeric inverse."""
    d = np.array(TABLE5_D_MM) * 1e-3
    rows = []
    for (tp, ty), paper in TABLE5:
        r = ad.forward(np.radians(tp), np.radians(ty), d)
        spread = np.zeros(3)
        for ddp, ddy in itertools.product((-0.05, 0.05), repeat=2):
            q = ad.forward(np.radians(tp + ddp), np.radians(ty + ddy), d)
            spread = np.maximum(spread, np.abs([(q.x_a - r.x_a) * 1e3, np.degrees(q.theta_a1 - r.theta_a1), np.degrees(q.theta_a2 - r.theta_a2)]))
        inv = ad.inverse(r.theta_ap, r.theta_ay, d)
        ours = (r.x_a * 1e3, np.degrees(r.theta_a1), np.degrees(r.theta_a2))
        rows.append({"theta_p_deg": tp, "theta_y_deg": ty, "paper": paper, "ours": ours, "tolerance": (0.05 + spread).tolist(),
                     "theta_ap_deg": np.degrees(r.theta_ap), "theta_ay_deg": np.degrees(r.theta_ay),
                     "inverse_theta_p_deg": np.degrees(inv.theta_p), "inverse_theta_y_deg": np.degrees(inv.theta_y)})  # fmt: skip
    return rows


def roll_roundtrip(table5: list) -> list:
    """Eqs. (24)/(25) at the Table 5 poses: theta_a3 from theta_ar = 20 deg by (24), theta_ar back by (25) (deg)."""
    out = []
    for row in table5:
        r = ad.forward(np.radians(row["theta_p_deg"]), np.radians(row["theta_y_deg"]), np.array(TABLE5_D_MM) * 1e-3)
        a3 = ad.theta_a3(np.radians(20.0), r.theta_ap, r.theta_p, r.theta_ay)
        out.append(float(np.degrees(ad.theta_ar(a3, r.theta_a1, r.theta_a2, r.theta_y))))
    return out


def capability_averages(cap: dict) -> dict:
    """Per Haydon motor: ROM integral means, the plain grid mean, minima (N·m) and the pitch holding force (N)."""
    TP, TY = cap["TP"], cap["TY"]
    return {m.name: {"pitch_Nm": lan.rom_mean(cap[m.name].pitch, TP, TY), "yaw_Nm": lan.rom_mean(cap[m.name].yaw, TP, TY),
                     "pitch_plain_grid_mean_Nm": float(np.mean(cap[m.name].pitch)),
                     "pitch_min_Nm": float(np.min(cap[m.name].pitch)), "yaw_min_Nm": float(np.min(cap[m.name].yaw)),
                     "yaw_pitch_hold_force_max_N": float(np.max(cap[m.name].yaw_pitch_hold_force))}
            for m in (lan.HAYDON_14, lan.HAYDON_23)}  # fmt: skip


def _min_mean_max(x) -> list:
    return [float(x.min()), float(x.mean()), float(x.max())]


def _local_runs(runs: dict) -> dict:
    """Chain -> the local synthesis run's ROM-min torque (N·m), feasibility and parameters."""
    return {c: {"min_torque_Nm": r.objective_nm, "grid_min_torque_Nm": r.grid_objective_nm, "feasible": r.feasible,
                "violation": r.violation, "x": dict(zip(r.names, r.x))} for c, r in runs.items()}


def compute(parts: dict | None = None) -> LanStudy:
    """Run every lan computation (the synthesis with STUDY_STARTS starts, the dynamics section) and gather the results.

    parts: results of the PARTS functions computed elsewhere (by name); the missing ones are computed here.
    """
    from .cmd_synth import result_dict
    from . import synthesis as syn

    design = lan.table2_design()
    chains = chain_checks(design)
    jac = jacobian_checks(design)
    own = part(parts, own_stroke_part)
    curves, sing = own["curves"], own["singularities"]
    cap = capability(design)
    settings = _synthesis_settings()
    syn_res = part(parts, synthesis_part)
    syn_out = result_dict(syn_res, settings)
    local63 = syn.table2_local(settings, syn_res)  # the synthesis ran these starts already
    settings_own = _own_stroke_settings(chains)
    local_own = own["table2_local"]
    table5 = own["table5"]
    avg = capability_averages(cap)
    st = cap.pop("st")
    rp, ry = lan.torque_ratios(design, st)
    s1 = lan.statics(design, st, 1.0, 0.0)
    ratio17 = s1.tau1 / s1.tau7
    rom_distance = _rom_distances(curves)
    sing_precision = own["singularity_precision"]

    results = {
        "seed": lan.SEED,
        "design_table2": design.as_table(),
        "chain_checks": chains,
        "table2_ranges_mm": {"D_p": lan.TABLE2_D_P_MM, "D_y": lan.TABLE2_D_Y_MM, "r4p": lan.TABLE2_R4P_MM, "r4y": lan.TABLE2_R4Y_MM},
        "jacobian_checks": jac,
        "singularities": {"ours": sing, "paper": PAPER_SINGULAR, "precision": sing_precision},
        "torque_ratios": {"tau_p_over_tau_7": _min_mean_max(rp), "tau_1_over_tau_7": _min_mean_max(ratio17),
                          "tau_y_over_tau_2": _min_mean_max(ry)},
        "torque_capability": avg,
        "paper_avg_torque_890N": lan.PAPER_AVG_TORQUE_890N,
        "work_conservation": {k: cap[k] for k in ("Qp_integral_mean_Nm", "F_dD_over_dtheta_Nm", "mean_sec_theta_y", "yaw_mean_theta_p0_Nm", "yaw_work_mean_Nm")},
        "yaw_average_alternatives_890N_Nm": cap["yaw_alternatives_Nm"],
        "tau_y_over_tau_2_by_theta_y": [float(np.mean(ry[:, 0])), float(np.mean(ry[:, np.argmin(np.abs(cap["TY"][0]))])), float(np.mean(ry[:, -1]))],
        "rom_distance_deg": rom_distance,
        "synthesis": syn_out,
        "table2_local_run_63mm": _local_runs(local63),
        "table2_own_stroke_mm": settings_own.stroke_m / lan.MM,
        "table2_summary_own_stroke": syn.summary(design, settings_own),
        "table2_local_run_own_stroke": _local_runs(local_own),
        "table5": table5,
        "roll_eq24_eq25_roundtrip_deg_for_20": roll_roundtrip(table5),
        "passive_ranges_box_worst_case": passive_ranges(),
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
    from ...studies.playback_section import write_with_playback
    from . import scene

    return write_with_playback(report_dir, readme(study, dyn_md), results, {**figures(study), **dyn_figures}, scene)


# ------------------------------------------------------------------------------ figures


def torque_ratio_figure(study: LanStudy):
    """Fig. 8: tau_p/tau_7 and tau_y/tau_2 over the ROM."""
    import matplotlib.pyplot as plt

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
    return fig


def singularity_figure(study: LanStudy):
    """Fig. 9: the five singularity types' curves and the ROM box."""
    import matplotlib.pyplot as plt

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
    return fig


def capability_figure(study: LanStudy):
    """Output torque capability of the size 23 motor over the ROM, pitch and yaw."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    c = study.capability_grids
    for ax, z, title in ((axes[0], c["pitch"], r"pitch $|\tau_p|$, $F_p$ = 890 N"), (axes[1], c["yaw"], r"yaw $|\tau_y|$, $F_y$ = 890 N")):
        cs = ax.contourf(np.degrees(c["TP"]), np.degrees(c["TY"]), z, levels=14, cmap="magma")
        fig.colorbar(cs, ax=ax, label="N·m")
        ax.set_xlabel(r"$\theta_p$ (deg)")
        ax.set_ylabel(r"$\theta_y$ (deg)")
        ax.set_title(title)
    fig.suptitle("Output torque capability, Haydon size 23 (torque is linear in force: x 220/890 for size 14)")
    return fig


def synthesis_figure(study: LanStudy):
    """Q_p along theta_p and the least |tau_y| along theta_y, Table 2 beside the synthesis optimum."""
    import matplotlib.pyplot as plt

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
    return fig


FIGURES = {"fig8_torque_ratios": torque_ratio_figure, "fig9_singularities": singularity_figure,
           "torque_capability": capability_figure, "synthesis": synthesis_figure}


def figures(study: LanStudy) -> dict:
    """The report's figures by file stem (one function per figure, FIGURES)."""
    return {name: figure(study) for name, figure in FIGURES.items()}


# ------------------------------------------------------------------------------ README

def names() -> dict:
    """The study, linkage and synth names the report quotes (from the device record, so a rename reaches the prose)."""
    from . import DEVICE

    return {"study": next(iter(DEVICE.studies)), "linkages": list(DEVICE.linkage), "synth": next(iter(DEVICE.synth)),
            "dynamics": next(iter(DEVICE.commands)), "seed_file": DEVICE.seed_file}


def source_path(module) -> str:
    """A module's file as the report names it (exo_opt/devices/lan/synthesis.py)."""
    return module.__name__.replace(".", "/") + ".py"


def readme_numbers(study: LanStudy) -> dict:
    """The README's derived numbers (ratios, percentages, which rows qualify): what readme.md.j2 quotes beyond results."""
    from . import synthesis as syn

    r = study.results
    tr, tc, w, alts = r["torque_ratios"], r["torque_capability"], r["work_conservation"], r["yaw_average_alternatives_890N_Nm"]
    c23 = tc[lan.HAYDON_23.name]
    opt, pr, paper = r["synthesis"]["optimum"], r["passive_ranges_box_worst_case"], r["passive_ranges_paper"]
    return {
        "span": {k: v[2] / v[0] for k, v in tr.items()}, "c23": c23,
        "pitch_vs_seed_pct": 100 * (c23["pitch_Nm"] / 44 - 1), "yaw_vs_seed_pct": 100 * (c23["yaw_Nm"] / 24 - 1),
        "pitch_with_mean_sec_Nm": w["F_dD_over_dtheta_Nm"] * w["mean_sec_theta_y"],
        "alternatives_vs_seed_pct": {k: 100 * (v / 24 - 1) for k, v in alts.items()},
        "near_seed_yaw": [k for k, v in alts.items() if abs(v / 24 - 1) < 0.03],
        "at_bound": [k for k, (lo, hi) in syn.BOUNDS.items() if min(abs(opt[k] - lo), abs(opt[k] - hi)) < 1e-3 * (hi - lo)],
        "table5_inverse_err_deg": max(abs(x["inverse_theta_p_deg"] - x["theta_p_deg"]) + abs(x["inverse_theta_y_deg"] - x["theta_y_deg"])
                                      for x in r["table5"]),
        "contains_seed_s2": all(pr["S2"][k][0] <= paper[k][0] and pr["S2"][k][1] >= paper[k][1] for k in pr["S2"]),
        "roll_inverts": max(abs(v - 20.0) for v in r["roll_eq24_eq25_roundtrip_deg_for_20"]) < 1e-6,
    }


def readme(study: LanStudy, dynamics: str = "") -> str:
    """README.md of reports/lan from the computed study: templates/readme.md.j2 (no computation here), with the
    dynamics section's Markdown (dynamics_study.dynamics_section) before the verdicts."""
    from . import synthesis as syn
    from . import synthesis_verify as sv

    every = [row for rows in study.comparisons.values() for row in rows]
    return render(__package__, "readme.md.j2", dynamics=dynamics, r=study.results, cmp=study.comparisons, d=readme_numbers(study),
                  names=names(), cell=cell, comparison_table=comparison_table,
                  printed_singular_deg=PRINTED_SINGULAR_DEG, synthesis_source=source_path(syn),
                  synthesis_verify_source=source_path(sv),
                  agreement=agreement_sentence(every, "comparisons"), legend=verdict_legend(every),
                  assumptions=assumptions_markdown(lan.__doc__, source_path(lan)))
