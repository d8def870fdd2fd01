"""Study `ntu`: the spring-loaded exoskeleton of 000_c8f17a81b6bcec40.txt, reproduced and extended.

Regenerates the thesis's stiffness ranges (44)-(46), Tables 4, 5-7 and 12 with a verdict per cell
(exo_opt.studies.compare), verifies on the Drake model that the designed springs give the
free-weight torques at every angle, compares with the Biodex data (Table A3, Tables 8-10,
Fig. 12), and quantifies the thesis's inertia claim (dumbbell vs springs on fast lifts).
`compute()` returns an `NtuStudy` (numbers, arrays, comparison rows); `readme`, `results_json`
and `figures` write it; `run` writes reports/ntu/.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ...anthropometry import DESIGN_POPULATION, MEASURED_SUBJECTS, SUBJECTS
from . import model as ntu4
from ...motion.profiles import Trajectory, cosine_profile
from ...report_writer import markdown_table
from ...studies.compare import (Comparison, Verdict, agreement_sentence, assumptions_markdown, comparison_json,
                                comparison_table, verdict_legend)
from .spring_catalog import load_catalog, select_rates
from .springs import (FULL_SCALE_WINDOW_M, PAYLOAD_RANGE_KG, TRAVEL_M, SpringRates, admissible_ranges, design)

SEED = "000_c8f17a81b6bcec40.txt"
THESIS_TABLES = Path(__file__).resolve().parent / "data" / "ntu_thesis_tables.json"
G_T = ntu4.G_THESIS

# verdict tolerances
TOL_MM = 1.0  # thesis prints whole millimetres, rounded or truncated (188.6 -> 188): +-1 mm
TOL_TORQUE_REL = 1e-3  # Tables 5-7: 4-5 significant digits and CoMs given to 0.1-1 mm: 0.1 %
TOL_RANGE_REL = 0.025  # (45)-(46): an unexplained 1-2 % residual remains (rounded masses?): 2.5 %
TOL_PCT = 0.006  # Tables 8-10 printed with 2 decimals: 0.005 rounding + float slack
PAYLOADS_KG = tuple(float(p) for p in range(1, 8))
LIFT_TIMES_S = (2.0, 1.0, 0.5)
STOP_TIME_S = 0.1  # abrupt stop: brought to rest from the 0.5 s lift's peak speed within 0.1 s
INERTIA_SUBJECT = "male"
BIODEX_EXERCISES = ("lateral_raise", "frontal_raise", "curl")
VERIFICATION_FIGURE_PAYLOADS_KG = (1.0, 4.0, 7.0)


def _rates_and_ranges(g):
    pop = [SUBJECTS[n] for n in DESIGN_POPULATION]
    ranges = admissible_ranges(pop, PAYLOAD_RANGE_KG[1], FULL_SCALE_WINDOW_M, g=g)
    return select_rates(ranges, load_catalog()), ranges


def stiffness_section(thesis, g):
    """Ranges (44)-(46) and the catalog pick beside the thesis: (rates, ranges, rows, K1 factor).

    K1 factor: thesis K1 bounds / ours (0.759: ours are 1.317 x the thesis's); the thesis gives no
    cause, so those rows deviate unexplained; K1 l_PB1 = 470 N / factor is only a fit to its outputs."""
    rates, ranges = _rates_and_ranges(g)
    rows = []
    ours_all = {k: (r.lo / 1000, r.hi / 1000) for k, r in ranges.items()}
    k1_factor = np.mean([thesis["stiffness_ranges_N_per_mm"]["K1"][i] / ours_all["K1"][i] for i in (0, 1)])
    for k, (lo, hi) in ours_all.items():
        t_lo, t_hi = thesis["stiffness_ranges_N_per_mm"][k]
        for which, t, o in (("min", t_lo, lo), ("max", t_hi, hi)):
            rel = abs(o - t) / t
            ok = rel <= TOL_RANGE_REL
            reason = (f"within {100 * rel:.1f} %" if ok else
                      f"{100 * rel:.0f} % off: ours = {1 / k1_factor:.3f} x the thesis's at both bounds, the factor "
                      f"Table 4's lateral column shows too (the thesis behaves as if K1 l_PB1 were "
                      f"{rates.K1 * 0.1 / k1_factor:.0f} N, not {rates.K1 / 1000:.3f} N/mm x 100 mm = {rates.K1 * 0.1:.0f} N); "
                      "the thesis gives no cause")
            rows.append(Comparison(f"{k} {which}", t, o, Verdict.WITHIN_TOLERANCE if ok else Verdict.DEVIATES, reason))
    # the default catalog holds only the three springs the thesis names (spring_catalog.py), and the
    # pick rule is ours (assumption 10): meeting the thesis's springs is a choice, not a check
    for k, v in rates.as_N_per_mm().items():
        t = thesis["chosen_springs_N_per_mm"][k]
        r = ranges[k]
        inside = abs(v - t) < 1e-9 and r.lo / 1000 <= t <= r.hi / 1000
        rows.append(Comparison(f"{k} catalog pick", t, v, Verdict.BY_CONSTRUCTION if inside else Verdict.DEVIATES,
                               "the catalog holds only the thesis's three springs and the pick rule (log-nearest to the "
                               "range's geometric mean) is ours; the check is only that it lies inside our range"
                               if inside else "the thesis's spring is not the one our rule picks inside our range"))
    return rates, ranges, tuple(rows), k1_factor


def k1_reading_rates(rates, k1_factor):
    """Rates whose K1 l_PB1 is the one eq. (44) implies: K1 / k1_factor (l_PB1 stays 100 mm).

    Eq. (27) depends on K1 and l_PB1 only through K1 l_PB1, so this is the reading "the thesis used
    K1 l_PB1 = 470 N / k1_factor" (e.g. l_PB1 = 100 mm / k1_factor), whichever of the two it changed.
    """
    return SpringRates(rates.K1 / k1_factor, rates.K2, rates.K3)


@dataclass(frozen=True)
class LcpReading:
    """Eq. (28)'s l_CP (mm) beside the thesis's 11 mm, and a guess at it ("K1 in kgw/mm": 12 mm, not established)."""

    ours_mm: float
    need_kg_m: float  # sum m_i r_i,z that 11 mm needs (kg m)
    have_kg_m: float  # Table 3's sum m_i r_i,z (kg m)
    kgw_reading_mm: float  # |l_CP| with K1 in kgw/mm (a factor g too many)


def table4_section(thesis, rates, g, k1_factor=None):
    """Table 4 regenerated: (rows, implied K1 l_PB1 per subject (N), the l_CP reading)."""
    t4 = thesis["table4_mm"]
    rows = []
    keys = (("lateral_raise_l_A1C", "lateral_raise", "l_A1C", "(27)"),
            ("frontal_raise_l_SA2", "frontal_raise", "l_SA2", "(37)"),
            ("curl_l_SA3", "curl", "l_SA3", "(43)"))
    implied = {}
    alt = None if k1_factor is None else k1_reading_rates(rates, k1_factor)
    for who in MEASURED_SUBJECTS:
        s = SUBJECTS[who]
        d = [design(s, p, rates, g=g).adjustments_mm() for p in (1.0, 2.0)]
        d_alt = None if alt is None else [design(s, p, alt, g=g, check=False).adjustments_mm() for p in (1.0, 2.0)]
        slope = t4["lateral_raise_l_A1C"][who][1] - t4["lateral_raise_l_A1C"][who][0]
        implied[who] = g * (s.upper_arm_m + s.forearm_m) / (slope / 1000)  # K1 l_PB1 (N) the thesis used
        for key, ex, length, eq in keys:
            for i, p in enumerate((1, 2)):
                t, o = t4[key][who][i], d[i][ex][length]
                ok = abs(o - t) <= TOL_MM
                verdict = Verdict.REPRODUCED if ok else Verdict.DEVIATES
                reason = "" if ok else (
                    f"eq. {eq} with K1 = 4.704 N/mm, l_PB1 = 100 mm gives {o:.1f} mm; the thesis's 1->2 kg step "
                    f"implies K1 l_PB1 = {implied[who]:.0f} N instead of 470 N")
                if not ok and d_alt is not None and ex == "lateral_raise":
                    # a fit to the thesis's outputs, not a reading of its data: the verdict stays unexplained
                    o_alt = d_alt[i][ex][length]
                    alt_ok = abs(o_alt - t) <= TOL_MM
                    reason += (f"; the K1 bounds (44) show the same factor ({1 / k1_factor:.3f}): with K1 l_PB1 = "
                               f"{alt.K1 * 0.1:.0f} N eq. {eq} gives {o_alt:.1f} mm, which "
                               + ("matches, but the thesis gives no cause" if alt_ok else "does not match either"))
                rows.append(Comparison(f"{length} {eq}", t, o, verdict, reason, labels={"subject": who, "payload": f"{p} kg"}))
    l_cp = design(SUBJECTS["male"], 1.0, rates, g=g).adjustments_mm()["lateral_raise"]["l_CP"]
    lcp = LcpReading(l_cp, t4["all_l_CP"] / 1000 * rates.K1 * 0.1 / g, abs(ntu4.link_z_moment(g)) / g, g * abs(l_cp))
    kgw_ok = abs(lcp.kgw_reading_mm - t4["all_l_CP"]) <= TOL_MM
    factor = t4["all_l_CP"] / abs(l_cp)
    reason = (f"eq. (28) with Table 3 gives l_CP = {l_cp:.2f} mm (magnitude {abs(l_cp):.2f}) (C on the -k2 side, assumption 2): "
              f"the thesis's 11 mm is {factor:.1f} x that (not the K1 factor); 11 mm needs sum m_i r_i,z = {lcp.need_kg_m:.3f} kg m, "
              f"Table 3 has {lcp.have_kg_m:.4f}. A guess, not established: K1 in kgw/mm (a factor g too many) gives "
              f"{lcp.kgw_reading_mm:.2f} mm, which prints as 11 only if truncated"
              + ("" if kgw_ok else f" and is more than {TOL_MM:g} mm from 11"))
    ok = abs(l_cp - t4["all_l_CP"]) <= TOL_MM
    rows.append(Comparison("l_CP (28)", t4["all_l_CP"], l_cp, Verdict.REPRODUCED if ok else Verdict.DEVIATES, reason,
                           labels={"subject": "both", "payload": "all"}))
    return tuple(rows), implied, lcp


@dataclass(frozen=True)
class Table12Reading:
    """Table 12's lateral l_A1C span under the K1 l_PB1 reading of Table 4 (mm), and what its maximum needs (N)."""

    k1_lpb1_N: float
    span_mm: tuple[float, float]
    reproduces: bool
    max_needs_k1_lpb1_N: float


def table12_section(thesis, rates, g, k1_factor=None):
    """Table 12 regenerated (small / mid / large, 1-7 kg): (rows, adjustments, the K1 l_PB1 reading)."""
    t12 = thesis["table12_mm"]
    people = [SUBJECTS[n] for n in DESIGN_POPULATION]
    adj = {(s.name, p): design(s, p, rates, g=g).adjustments_mm() for s in people for p in PAYLOADS_KG}
    alt = None if k1_factor is None else k1_reading_rates(rates, k1_factor)
    reading = None

    def span(ex, key):
        lo = min(adj[(s.name, 1.0)][ex][key] for s in people)
        hi = max(adj[(s.name, 7.0)][ex][key] for s in people)
        return lo, hi

    rows = []

    def add(name, t, o, verdict, reason=""):
        rows.append(Comparison(name, tuple(t) if isinstance(t, (list, tuple)) else t, o, verdict, reason))

    def within(o, t):
        return max(abs(np.asarray(o, float) - np.asarray(t, float))) <= TOL_MM if np.ndim(o) else abs(o - t) <= TOL_MM

    for name, ex, key, tkey in (("lateral l_A1C (27)", "lateral_raise", "l_A1C", "lateral_l_A1C_range"),
                                ("frontal l_SA2 (37)", "frontal_raise", "l_SA2", "frontal_l_SA2_range"),
                                ("curl l_SA3 (43)", "curl", "l_SA3", "curl_l_SA3_range")):
        o = span(ex, key)
        t = t12[tkey]
        oks = [abs(o[i] - t[i]) <= TOL_MM for i in (0, 1)]
        verdict = Verdict.REPRODUCED if all(oks) else Verdict.DEVIATES
        who_hi = max(people, key=lambda s: adj[(s.name, 7.0)][ex][key]).name
        reason = "" if all(oks) else "; ".join(
            f"{('1 kg min', '7 kg max')[i]}: {o[i]:.1f} vs {t[i]} mm" for i in (0, 1) if not oks[i])
        if not oks[1] and tkey == "curl_l_SA3_range":
            reason += f" ({who_hi} person; the thesis's 120 is its window limit)"
            verdict = Verdict.DEVIATES_EXPLAINED if oks[0] else Verdict.DEVIATES
        if not all(oks) and tkey == "lateral_l_A1C_range":
            reason += " (K1 l_PB1 discrepancy of Table 4)"
            if alt is not None:
                a_lo = min(design(s, 1.0, alt, g=g, check=False).adjustments_mm()[ex][key] for s in people)
                a_hi = max(design(s, 7.0, alt, g=g, check=False).adjustments_mm()[ex][key] for s in people)
                a_ok = [abs(x - t[i]) <= TOL_MM for i, x in enumerate((a_lo, a_hi))]
                need = o[1] * rates.K1 * 0.1 / t[1]  # l_A1C is proportional to 1 / (K1 l_PB1)
                reading = Table12Reading(alt.K1 * 0.1, (a_lo, a_hi), all(a_ok), need)
                reason += (f"; with K1 l_PB1 = {alt.K1 * 0.1:.0f} N (the fit to Table 4's lateral column and (44)) "
                           f"it is {a_lo:.1f}~{a_hi:.1f} mm: " + ("matches, but the thesis gives no cause" if all(a_ok) else
                           f"does not match either (the {t[1]} mm maximum needs K1 l_PB1 = {need:.0f} N)"))
        add(name, t, o, verdict, reason)
    add("lateral l_PB1", t12["lateral_l_PB1"], adj[("mid", 1.0)]["lateral_raise"]["l_PB1"], Verdict.BY_CONSTRUCTION,
        "input (Sect. 4.2)")
    for s in people:
        o = adj[(s.name, 1.0)]["frontal_raise"]["l_EB2"]
        add(f"frontal l_EB2 (35) {s.name}", t12["frontal_l_EB2"][s.name], o,
            Verdict.REPRODUCED if within(o, t12["frontal_l_EB2"][s.name]) else Verdict.DEVIATES)
    o = (min(adj[(s.name, 1.0)]["frontal_raise"]["l_SA3"] for s in people),
         max(adj[(s.name, 1.0)]["frontal_raise"]["l_SA3"] for s in people))
    add("frontal l_SA3 (36)", t12["frontal_l_SA3"], o,
        Verdict.REPRODUCED if max(abs(x - t12["frontal_l_SA3"]) for x in o) <= TOL_MM else Verdict.DEVIATES_EXPLAINED,
        "the thesis sets it to 0 as 'rather small'; eq. (36) gives this (we keep it: exact torques)")
    for name, ex, key, tkey in (("frontal l_EB3 (34)", "frontal_raise", "l_EB3", "frontal_l_EB3"),
                                ("curl l_SA2 (42)", "curl", "l_SA2", "curl_l_SA2")):
        o = adj[("mid", 1.0)][ex][key]
        add(name, t12[tkey], o, Verdict.REPRODUCED if within(o, t12[tkey]) else Verdict.DEVIATES)
    o = adj[("mid", 1.0)]["curl"]["l_EB2"]
    add("curl l_EB2 (41)", t12["curl_l_EB2"], o, Verdict.REPRODUCED if within(o, t12["curl_l_EB2"]) else Verdict.DEVIATES,
        "K3 l_EB3 / K2 = 188.6 mm, printed truncated")
    add("curl l_EB3", t12["curl_l_EB3"], adj[("mid", 1.0)]["curl"]["l_EB3"], Verdict.BY_CONSTRUCTION, "input (Sect. 4.2)")
    o = adj[("mid", 1.0)]["lateral_raise"]["l_CP"]
    add("l_CP (28)", t12["all_l_CP"], o,
        Verdict.REPRODUCED if within(o, t12["all_l_CP"]) else Verdict.DEVIATES, "see Table 4")
    return tuple(rows), adj, reading


def _amplitude(angles_deg, values, fn):
    """Least-squares amplitude A of values = A fn(angle)."""
    b = fn(np.radians(angles_deg))
    return float(b @ np.asarray(values, float) / (b @ b))


def table5_7_section(thesis):
    """Tables 5-7 (theoretical free-weight torques, 1 kg): (rows, the female CoMs the thesis's values imply (mm))."""
    t57 = thesis["table5_7_theoretical_Nmm"]
    rows = []
    for ex_name, data in t57.items():
        ex = ntu4.EXERCISES[ex_name]
        for who in MEASURED_SUBJECTS:
            s = SUBJECTS[who]
            q = ntu4.exercise_q(ex, np.radians(data["angles_deg"]))
            ours = 1000 * ntu4.free_weight_torques(s, 1.0, q, g=G_T)[:, ex.joint]
            # the reading "A2's two female CoM distances swapped" (upper arm 152, forearm 154 mm)
            swapped = replace(s, com_upper_m=s.com_forearm_m, com_forearm_m=s.com_upper_m)
            ours_swap = 1000 * ntu4.free_weight_torques(swapped, 1.0, q, g=G_T)[:, ex.joint]
            for a, t, o, o_sw in zip(data["angles_deg"], data[who], ours, ours_swap):
                ok = abs(o - t) <= TOL_TORQUE_REL * max(abs(t), 1.0) + 1.0
                verdict, reason = Verdict.REPRODUCED, ""
                if not ok:
                    a3 = thesis["tableA3_Nmm"]["lateral_raise"][f"{who}_1kg_M"][data["angles_deg"].index(a)]
                    if who == "female":
                        ok_sw = abs(o_sw - t) <= TOL_TORQUE_REL * max(abs(t), 1.0) + 1.0
                        reason = ("female CoMs stated in A2 do not give the thesis's values (see implied CoMs); with "
                                  f"the two stated distances swapped: {o_sw:.0f}, which "
                                  + ("reproduces" if ok_sw else "does not reproduce either"))
                        verdict = Verdict.DEVIATES_EXPLAINED if ok_sw else Verdict.NOT_REPRODUCIBLE
                    elif sorted(str(int(t))) == sorted(str(int(a3))) and abs(a3 - o) <= TOL_TORQUE_REL * a3 + 1.0:
                        reason = f"{t} has the digits of {a3} (Table A3.1's value at this angle, which we reproduce) transposed"
                        verdict = Verdict.DEVIATES_EXPLAINED
                    else:
                        reason, verdict = f"{100 * (o - t) / t:+.2f} %", Verdict.DEVIATES
                rows.append(Comparison("τ̄", t, o, verdict, reason,
                                       labels={"exercise": ex_name, "subject": who, "angle deg": a}))
    # implied CoMs of the female subject from the thesis's amplitudes (why her cells fail)
    s = SUBJECTS["female"]
    a7 = _amplitude(t57["curl"]["angles_deg"], t57["curl"]["female"], np.sin) / 1000
    c_f = (a7 / G_T - 1.0 * s.forearm_m) / s.m_f
    a5 = _amplitude(np.array(t57["lateral_raise"]["angles_deg"]), t57["lateral_raise"]["female"], lambda x: -np.cos(x)) / 1000
    c_u = (a5 / G_T - s.m_f * (s.upper_arm_m + c_f) - 1.0 * (s.upper_arm_m + s.forearm_m)) / s.m_u
    implied = {"female_com_forearm_mm": 1000 * c_f, "female_com_upper_mm": 1000 * c_u}
    return tuple(rows), implied


def verification_section(model, rates):
    """Torque checks (exo_opt.devices.ntu4.model.torque_check, every 5 deg) of every subject and payload."""
    return {(name, p): ntu4.torque_check(model, design(s, p, rates), step_deg=5.0)
            for name, s in SUBJECTS.items() for p in PAYLOADS_KG}


def linearity_section(rates):
    """Slope and straight-line residual of the adjustable lengths vs payload (eqs. (27), (37), (43))."""
    out = {}
    for name, s in SUBJECTS.items():
        adj = [design(s, p, rates, check=False).adjustments_mm() for p in PAYLOADS_KG]
        for ex, key in (("lateral_raise", "l_A1C"), ("frontal_raise", "l_SA2"), ("curl", "l_SA3")):
            y = np.array([a[ex][key] for a in adj])
            coef = np.polyfit(PAYLOADS_KG, y, 1)
            out[(name, key)] = {"slope_mm_per_kg": coef[0], "intercept_mm": coef[1],
                                "max_residual_mm": float(np.max(np.abs(np.polyval(coef, PAYLOADS_KG) - y))), "values_mm": y}
    return out


@dataclass(frozen=True)
class BiodexSeries:
    """One exercise, subject and payload of Table A3: angles (deg), our torques, E, M̄ (N·mm), Tables 8-10 (%)."""

    angles_deg: np.ndarray
    ours_Nmm: np.ndarray
    E_Nmm: np.ndarray
    M_Nmm: np.ndarray
    printed_pct: np.ndarray  # Tables 8-10 as printed
    thesis_pct: np.ndarray  # Tables 8-10 recomputed from Table A3's M̄ and E
    ours_pct: np.ndarray  # |ours - E| / E x 100 (0 where E = 0)


def biodex_section(thesis, model, rates):
    """Table A3 and Tables 8-10: (series by (exercise, subject, payload), recomputation checks, mismatching cells)."""
    a3, t810 = thesis["tableA3_Nmm"], thesis["table8_10_relative_error_pct"]
    series, recomputed_ok, mismatches = {}, [], []
    for ex_name in BIODEX_EXERCISES:
        ex = ntu4.EXERCISES[ex_name]
        angles = np.array(a3[ex_name]["angles_deg"], float)
        for who in MEASURED_SUBJECTS:
            s = SUBJECTS[who]
            for p in (1, 2):
                d = design(s, float(p), rates)
                ctx = ntu4.new_context(model, s, 0.0, exo=True)
                q = ntu4.exercise_q(ex, np.radians(angles))
                ours = 1000 * ntu4.static_torques(model, ctx, q, d.setup_for(ex_name))[:, ex.joint]
                E = np.array(a3[ex_name][f"{who}_{p}kg_E"], float)
                M = np.array(a3[ex_name][f"{who}_{p}kg_M"], float)
                err = np.where(E > 0, 100 * np.abs(ours - E) / np.where(E > 0, E, 1), 0.0)
                thesis_err = np.where(E > 0, 100 * np.abs(M - E) / np.where(E > 0, E, 1), 0.0)
                printed = np.array(t810[ex_name][f"{who}_{p}kg"], float)
                for i in np.flatnonzero(np.abs(thesis_err - printed) > TOL_PCT):
                    mismatches.append((ex_name, who, f"{p} kg", angles[i], "down" if i > len(angles) // 2 else "up",
                                       M[i], E[i], thesis_err[i], printed[i]))
                recomputed_ok.extend(np.abs(thesis_err - printed) <= TOL_PCT)
                series[(ex_name, who, p)] = BiodexSeries(angles, ours, E, M, printed, thesis_err, err)
    return series, recomputed_ok, mismatches


def abrupt_stop_profile(q_start, q_end, lift_time: float, stop_time: float, samples: int = 201) -> Trajectory:
    """First half of the cosine lift (to its peak speed), then a raised-cosine stop in `stop_time`."""
    lift = cosine_profile(q_start, q_end, lift_time, samples, velocity_cap=None)
    half = samples // 2
    v_pk = lift.v[half]
    tau = np.linspace(0.0, stop_time, samples - half)[1:]
    w = np.pi / stop_time
    q2 = lift.q[half] + np.outer(0.5 * (tau + np.sin(w * tau) / w), v_pk)
    v2 = np.outer(0.5 * (1 + np.cos(w * tau)), v_pk)
    a2 = np.outer(-0.5 * w * np.sin(w * tau), v_pk)
    t = np.concatenate([lift.t[: half + 1], lift.t[half] + tau])
    return Trajectory(t, np.vstack([lift.q[: half + 1], q2]), np.vstack([lift.v[: half + 1], v2]),
                      np.vstack([lift.a[: half + 1], a2]))


def _motions(ex):
    q0 = np.radians(ex.fixed_deg, dtype=float)
    q1 = q0.copy()
    q0[ex.joint], q1[ex.joint] = np.radians(ex.start_deg), np.radians(ex.end_deg)
    out = {f"cosine {T:g} s": cosine_profile(q0, q1, T, 201, velocity_cap=None) for T in LIFT_TIMES_S}
    out[f"abrupt stop {STOP_TIME_S:g} s"] = abrupt_stop_profile(q0, q1, LIFT_TIMES_S[-1], STOP_TIME_S)
    return out


def inertia_section(model, rates):
    """Peak joint torque with a real dumbbell vs the spring exoskeleton along the same fast lifts."""
    s = SUBJECTS[INERTIA_SUBJECT]
    res, examples = {}, {}
    ctx_exo = ntu4.new_context(model, s, 0.0, exo=True)
    for ex_name, ex in ntu4.EXERCISES.items():
        motions = _motions(ex)
        for p in PAYLOADS_KG:
            setup = design(s, p, rates).setup_for(ex_name)
            ctx_fw = ntu4.new_context(model, s, p, exo=False)
            for mname, tr in motions.items():
                j = ex.joint
                fw = ntu4.dynamic_torques(model, ctx_fw, tr.q, tr.v, tr.a, None)
                exo = ntu4.dynamic_torques(model, ctx_exo, tr.q, tr.v, tr.a, setup)
                static = ntu4.static_torques(model, ctx_fw, tr.q, None)
                pk_fw, pk_exo = np.max(np.abs(fw[:, j])), np.max(np.abs(exo[:, j]))
                in_fw, in_exo = np.max(np.abs(fw[:, j] - static[:, j])), np.max(np.abs(exo[:, j] - static[:, j]))
                res[(ex_name, p, mname)] = {
                    "peak_static_Nm": float(np.max(np.abs(static[:, j]))),
                    "peak_free_weight_Nm": pk_fw, "peak_exo_Nm": pk_exo, "peak_ratio_exo_over_fw": pk_exo / pk_fw,
                    "peak_inertial_free_weight_Nm": in_fw, "peak_inertial_exo_Nm": in_exo,
                    "inertial_ratio_exo_over_fw": in_exo / in_fw,
                    "peak_speed_rad_s": float(np.max(np.abs(tr.v[:, j]))), "peak_accel_rad_s2": float(np.max(np.abs(tr.a[:, j]))),
                }
                if p == PAYLOADS_KG[-1] and ex_name == "lateral_raise":
                    examples[mname] = (tr.t, fw[:, j], exo[:, j], static[:, j])
    return res, examples


# --------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class NtuStudy:
    """Everything reports/ntu shows: springs, comparison rows per table, checks, Biodex and inertia results."""

    rates: SpringRates  # catalog springs, g = 9.81 (Drake)
    ranges_thesis_g: dict  # admissible ranges (44)-(46) with the thesis's g
    k1_factor: float  # thesis K1 bounds / ours
    comparisons: dict[str, tuple[Comparison, ...]]  # stiffness, table4, table12, table5_7
    implied_k1_lpb1_N: dict  # K1 l_PB1 the thesis's Table 4 implies, per subject
    implied_com_mm: dict  # female CoMs the thesis's Tables 5-7 imply
    lcp: LcpReading
    table12_reading: Table12Reading | None
    frontal_l_SA3_male_mm: float
    checks: dict  # (subject, payload) -> torque_check (every 5 deg)
    linearity: dict
    biodex: dict  # (exercise, subject, payload) -> BiodexSeries
    biodex_recomputed_ok: list
    biodex_mismatches: list
    inertia: dict  # (exercise, payload, motion) -> peaks
    inertia_examples: dict  # motion -> (t, dumbbell, exo, static torques) of the 7 kg lateral raise
    table5_male_180_Nmm: float  # eq. (25), male lateral raise 1 kg at 180 deg, g = 9.8

    @property
    def worst(self) -> dict:
        """(subject, payload) -> exercise -> max |tau_exo - tau_free| (N m)."""
        return {k: {ex: c["max_abs_diff_Nm"] for ex, c in chk.items()} for k, chk in self.checks.items()}


def compute() -> NtuStudy:
    """Run every ntu computation on the Drake model and the thesis's tables."""
    thesis = json.loads(THESIS_TABLES.read_text())
    model = ntu4.load()
    rates_t, ranges_t, range_rows, k1_factor = stiffness_section(thesis, G_T)
    rates, _ = _rates_and_ranges(ntu4.G)
    t4_rows, implied_k1lpb1, lcp = table4_section(thesis, rates_t, G_T, k1_factor)
    t12_rows, _, t12_reading = table12_section(thesis, rates_t, G_T, k1_factor)
    t57_rows, implied_com = table5_7_section(thesis)
    biodex, recomputed_ok, mismatches = biodex_section(thesis, model, rates)
    inertia, examples = inertia_section(model, rates)
    q180 = ntu4.exercise_q(ntu4.EXERCISES["lateral_raise"], [np.pi])
    return NtuStudy(
        rates=rates, ranges_thesis_g=ranges_t, k1_factor=k1_factor,
        comparisons={"stiffness": range_rows, "table4": t4_rows, "table12": t12_rows, "table5_7": t57_rows},
        implied_k1_lpb1_N=implied_k1lpb1, implied_com_mm=implied_com, lcp=lcp, table12_reading=t12_reading,
        frontal_l_SA3_male_mm=design(SUBJECTS["male"], 1.0, rates).adjustments_mm()["frontal_raise"]["l_SA3"],
        checks=verification_section(model, rates), linearity=linearity_section(rates),
        biodex=biodex, biodex_recomputed_ok=recomputed_ok, biodex_mismatches=mismatches,
        inertia=inertia, inertia_examples=examples,
        table5_male_180_Nmm=float(1000 * ntu4.free_weight_torques(SUBJECTS["male"], 1.0, q180, g=G_T)[0, 1]),
    )


def results_json(study: NtuStudy) -> dict:
    """results.json: springs, ranges, every comparison with its verdict, checks, Biodex errors, inertia peaks."""
    n_re = int(np.sum(study.biodex_recomputed_ok))
    return {
        "seed": SEED,
        "springs_N_per_mm": study.rates.as_N_per_mm(),
        "stiffness_ranges_N_per_mm_g9.8": {k: [r.lo / 1000, r.hi / 1000] for k, r in study.ranges_thesis_g.items()},
        "comparisons": {k: comparison_json(v) for k, v in study.comparisons.items()},
        "implied_thesis": {"K1_l_PB1_N": study.implied_k1_lpb1_N, **study.implied_com_mm, "K1_range_factor": study.k1_factor},
        "verification_max_abs_diff_Nm": {f"{n} {p:g} kg": v for (n, p), v in study.worst.items()},
        "linearity": {f"{n} {k}": v for (n, k), v in study.linearity.items()},
        "biodex_relative_error_pct": {f"{e} {w} {p} kg": b.ours_pct for (e, w, p), b in study.biodex.items()},
        "tables8_10_recomputed_agree": f"{n_re}/{len(study.biodex_recomputed_ok)}",
        "inertia": {f"{e} {p:g} kg {m}": v for (e, p, m), v in study.inertia.items()},
    }


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study, report_dir: Path) -> Path:
    """The report folder from a computed study (exo_opt.studies: run = write(compute()))."""
    from ...studies.playback_section import write_with_playback
    from . import scene

    return write_with_playback(report_dir, readme(study), results_json(study), figures(study), scene)


# --------------------------------------------------------------------------- README


def _inertia_reading(inertia: dict, fast: str, stop: str) -> str:
    above = [(e, p, m) for (e, p, m), v in inertia.items() if v["peak_ratio_exo_over_fw"] > 1.0 + 1e-6]
    lo_fast = min(inertia[(e, 1.0, fast)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES)
    hi_fast = max(inertia[(e, 1.0, fast)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES)
    lo_stop = min(inertia[(e, 7.0, stop)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES)
    hi_stop = max(inertia[(e, 7.0, stop)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES)
    return (
        f"Reading: along the 0.5 s lift at 1 kg the exoskeleton needs {lo_fast:.2f}-{hi_fast:.2f} x the dumbbell's peak "
        f"torque; at 7 kg with the abrupt stop {lo_stop:.2f}-{hi_stop:.2f} x. The exoskeleton's moving links "
        "(Table 3) add inertia that does not grow with the emulated payload while the dumbbell's does, so the ratio "
        "falls with payload and with the severity of the stop; the inertial ratio hardly depends on the motion "
        "(both inertial torques scale with the acceleration). "
        + (f"The exoskeleton needs more peak torque than the dumbbell in {len(above)} of {len(inertia)} cases, all on "
           + "; ".join(f"{m} ({', '.join(sorted({e for e, _, mm in above if mm == m}))}; up to "
                       f"{max(inertia[k]['peak_ratio_exo_over_fw'] for k in above if k[2] == m):.3f} x)"
                       for m in sorted({m for _, _, m in above}))
           + ": slow lifts, where the peak is nearly static and the links' extra inertia adds to it."
           if above else "In no case does the exoskeleton need more peak torque than the dumbbell."))


def _unreproduced_summary(study: NtuStudy, thesis: dict) -> str:
    """The cells that do not reproduce and why, in one paragraph of computed numbers."""
    c = study.comparisons
    alt = study.table12_reading
    stated = thesis["chosen_springs_N_per_mm"]["K1"] * 100.0  # K1 (N/mm) x l_PB1 = 100 mm
    parts = []
    if alt is not None:
        parts.append(f"Table 4's lateral column and the K1 range (ours are {1 / study.k1_factor:.3f} x the thesis's, a factor "
                     f"the thesis does not explain; they fit K1·l_PB1 ≈ {alt.k1_lpb1_N:.0f} N instead of the stated {stated:.0f} N, "
                     f"e.g. l_PB1 ≈ {100 / study.k1_factor:.0f} mm — eq. (27) sees only the product" + ("" if alt.reproduces else
                     f"; Table 12's {thesis['table12_mm']['lateral_l_A1C_range'][1]} mm maximum then does not fit") + ")")
    parts.append(f"l_CP = {thesis['table4_mm']['all_l_CP']} mm (eq. (28) gives {abs(study.lcp.ours_mm):.2f} mm, "
                 f"{thesis['table4_mm']['all_l_CP'] / abs(study.lcp.ours_mm):.1f} x less; cause not found)")
    t57 = c["table5_7"]
    for r in t57:
        if r.labels["subject"] != "female" and not r.verdict.agrees:
            parts.append(f"the {r.labels['subject']} {r.labels['exercise']} cell at {r.labels['angle deg']}° ({r.verdict})")
    female = [r for r in t57 if r.labels["subject"] == "female" and not r.verdict.agrees]
    swapped = sum(r.verdict == Verdict.DEVIATES_EXPLAINED for r in female)
    parts.append(f"{len(female)} female cells of Tables 5-7 (CoMs: {swapped} reproduce with A2's two female distances "
                 f"swapped, {len(female) - swapped} with neither order)")
    rest = [r.quantity for r in c["table12"] if not r.verdict.agrees and r.verdict != Verdict.BY_CONSTRUCTION
            and not r.quantity.startswith(("lateral l_A1C", "l_CP"))]
    if rest:
        parts.append("in Table 12: " + ", ".join(rest))
    return "Unreproduced cells (each with its reason in the tables above): " + "; ".join(parts) + "."


def readme(study: NtuStudy) -> str:
    """README.md of reports/ntu from the computed study (no computation here)."""
    c = study.comparisons
    thesis = json.loads(THESIS_TABLES.read_text())
    t_ex = thesis["table5_7_theoretical_Nmm"]["lateral_raise"]
    worst = study.worst
    max_diff = max(max(v.values()) for v in worst.values())
    lin, inertia = study.linearity, study.inertia
    recomputed_ok = study.biodex_recomputed_ok
    n_re = int(np.sum(recomputed_ok))

    subj_rows = [(n, s.tbw_kg, s.m_u, s.m_f, 1000 * s.upper_arm_m, 1000 * s.forearm_m, 1000 * s.com_upper_m,
                  1000 * s.com_forearm_m, "Table 2 + A2" if n in MEASURED_SUBJECTS else "Table 11 (CoM: assumption)")
                 for n, s in SUBJECTS.items()]
    ver_rows = [(n, p, *(f"{worst[(n, p)][e]:.1e}" for e in ntu4.EXERCISES)) for n in SUBJECTS for p in (1.0, 4.0, 7.0)]
    lin_rows = [(n, key, v["slope_mm_per_kg"], v["intercept_mm"], f"{v['max_residual_mm']:.1e}") for (n, key), v in lin.items()]
    biodex_rows = [(e, w, f"{p} kg", float(np.mean(b.ours_pct)), float(np.max(b.ours_pct)), float(np.mean(b.printed_pct)),
                    float(np.max(b.printed_pct))) for (e, w, p), b in study.biodex.items()]
    angle_rows = []
    for ex_name in BIODEX_EXERCISES:
        angles = study.biodex[(ex_name, "male", 1)].angles_deg
        for i, a in enumerate(angles):
            angle_rows.append((ex_name, a, *(study.biodex[(ex_name, w, p)].ours_pct[i] for w in MEASURED_SUBJECTS for p in (1, 2)),
                               *(study.biodex[(ex_name, w, p)].printed_pct[i] for w in MEASURED_SUBJECTS for p in (1, 2))))
    fast = f"cosine {LIFT_TIMES_S[-1]:g} s"
    stop = f"abrupt stop {STOP_TIME_S:g} s"
    inertia_rows = []
    for ex_name in ntu4.EXERCISES:
        for p in PAYLOADS_KG:
            a, b = inertia[(ex_name, p, fast)], inertia[(ex_name, p, stop)]
            inertia_rows.append((ex_name, p, a["peak_static_Nm"], a["peak_free_weight_Nm"], a["peak_exo_Nm"],
                                 a["peak_ratio_exo_over_fw"], b["peak_free_weight_Nm"], b["peak_exo_Nm"],
                                 b["peak_ratio_exo_over_fw"], b["inertial_ratio_exo_over_fw"]))
    lr7 = inertia[("lateral_raise", 7.0, stop)]
    lr1 = inertia[("lateral_raise", 1.0, fast)]
    every = [row for rows in c.values() for row in rows]
    implied_com = study.implied_com_mm

    return f"""# ntu — spring-loaded exoskeleton emulating free-weight exercise

Seed: `{SEED}` (Wang 2010, NTU master thesis). Model: Drake plant `ntu4`
(`exo_opt/devices/ntu4/ntu4.sdf`, generated by `exo_opt.devices.ntu4.model:sdf_text()`; packaged design
`ntu4.toml` with the four exercises as motions): the D-H arm of Table 1,
exoskeleton links 1-4 of Table 3, a dumbbell body at the palm; the spring torques come from
V = ½K|l_AB|² with the attachment points located by the plant's kinematics (positions and
Jacobians), and the hand-derived eqs. (11)-(13), (22)-(24) are the test oracle.

Headlines
- With the designed springs the exoskeleton's static joint torques equal the free-weight torques
  at every angle of all four exercises, for all 5 subjects and 1-7 kg: the largest difference on
  the Drake model is **{max_diff:.1e} N·m** (round-off). The thesis's ADAMS check (Tables 5-6)
  was 1.4-3.6 % off for the shoulder.
- Table 5, male lateral raise 1 kg at 180°: thesis **{t_ex['male'][-1]} N·mm**, ours
  **{study.table5_male_180_Nmm:.0f} N·mm** (eq. (25) with the thesis's g = 9.8 m/s²).
- Stiffness ranges: K2 and K3 reproduce within 2 %; K1 does not: ours are {1 / study.k1_factor:.3f} × the thesis's
  bounds, the same factor as Table 4's lateral column, and the thesis gives no cause.
  The catalog holds only the thesis's 4.704 / 1.107 / 1.392 N/mm, so the pick matches by construction (each lies inside our range).
- Table 4: {agreement_sentence(c['table4'])}; Table 12: {agreement_sentence(c['table12'])}; Tables 5-7: {agreement_sentence(c['table5_7'])};
  stiffness: {agreement_sentence(c['stiffness'])}. Tables 8-10 recomputed from Table A3: {n_re} of {len(recomputed_ok)} cells agree.
- Inertia: along a 0.5 s cosine lateral raise the spring exoskeleton needs
  {lr1['peak_ratio_exo_over_fw']:.2f} × the dumbbell's peak torque at 1 kg; with the abrupt stop at 7 kg the
  dumbbell needs {lr7['peak_free_weight_Nm']:.0f} N·m against the exoskeleton's {lr7['peak_exo_Nm']:.0f} N·m
  (ratio {lr7['peak_ratio_exo_over_fw']:.2f}).

## Subjects (Clauser eqs. (47)-(48))

{markdown_table(["subject", "TBW kg", "m_u kg", "m_f kg", "r_SE mm", "r_EH mm", "S→CoM_u mm", "E→CoM_f mm", "source"], subj_rows)}

## Stiffness ranges (44)-(46) and catalog springs

Window: the full-scale (7 kg) setting of l_A1C, l_SA2 (frontal) and l_SA3 (curl) must lie in
{1000 * FULL_SCALE_WINDOW_M[0]:.0f}-{1000 * FULL_SCALE_WINDOW_M[1]:.0f} mm for each of the small / mid / large people of Table 11
(Sect. 4.2's "40mm to 120mm", read as the place of the 7 kg setting — the only reading that
reproduces (45)-(46) and agrees with Table 4's 5-28 mm for 1-2 kg); any setting must lie in the
0-120 mm lead-screw travel. Computed with g = 9.8 m/s² as the thesis. Tolerance: {100 * TOL_RANGE_REL:.1f} %.

{comparison_table(c["stiffness"], unit="N/mm")}

## Table 4 regenerated (male / female, 1 and 2 kg)

Springs 4.704 / 1.107 / 1.392 N/mm, l_PB1 = 100 mm, l_EB3 = 150 mm, g = 9.8 m/s². A cell
reproduces if it is within {TOL_MM:g} mm (the thesis prints whole millimetres).

{comparison_table(c["table4"], digits=2, unit="mm", quantity_header="length (eq.)")}

## Table 12 regenerated (small / mid / large, 1-7 kg)

Ranges are the 1 kg minimum and the 7 kg maximum over the three people; tolerance {TOL_MM:g} mm. The frontal
raise's l_SA3 of eq. (36) for the male subject: {study.frontal_l_SA3_male_mm:.2f} mm (assumption 9).

{comparison_table(c["table12"], digits=1, unit="mm", quantity_header="cell")}

## Tables 5-7: theoretical free-weight torques (1 kg)

Eqs. (25), (29), (38) with g = 9.8 m/s²; tolerance {100 * TOL_TORQUE_REL:.1f} % + 1 N·mm. The female cells do
not reproduce with the CoM distances the thesis states (154 / 152 mm): its own Table 7 implies a
forearm CoM of {implied_com['female_com_forearm_mm']:.1f} mm (close to the 154 mm A2 gives for the upper arm: with
the two stated distances swapped Table 7's female column reproduces, see the reasons) and then Table 5 an
upper-arm CoM of {implied_com['female_com_upper_mm']:.1f} mm, which neither stated value gives. The simulated columns M̄ of Tables 5-7 (ADAMS) have no counterpart
here: our exoskeleton equals the free weight to round-off (below).

{comparison_table(c["table5_7"], digits=0, unit="N·mm", quantity_header="torque")}

{_unreproduced_summary(study, thesis)}

Verdicts used in these tables:

{verdict_legend(every)}

## Verification: exoskeleton = free weight at every angle (Drake)

max |τ_exo − τ_free| (N·m) over all four joints and every 5° of the exercise range; springs chosen
from the catalog, g = 9.81 m/s² (Drake).

{markdown_table(["subject", "payload kg", *ntu4.EXERCISES], ver_rows)}

![verification](verification.png)

## The linear payload-adjustment relation (eqs. (27), (37), (43))

Straight-line fit of each adjustable length over 1-7 kg: residual at round-off, slopes
g(r_SE + r_EH)/(K1 l_PB1), g/K2 and g r_EH/(K3 l_EB3).

{markdown_table(["subject", "length", "slope mm/kg", "intercept mm", "max residual mm"], lin_rows)}

![adjustments](adjustments.png)

## Biodex comparison (Table A3 "E" columns, Tables 8-10, Fig. 12)

Relative error |τ_model − E| / E × 100 as in Tables 8-10 (0 where E = 0). "ours" uses our Drake
exoskeleton torques; "thesis" is the printed Tables 8-10 (from its ADAMS M̄). Recomputing
Tables 8-10 from Table A3's M̄ and E gives the printed value in {n_re} of {len(recomputed_ok)} cells (±{TOL_PCT} pp);
the cells that do not (thesis errors in Tables 8-10, or in Table A3):

{markdown_table(["exercise", "subject", "payload", "angle deg", "phase", "A3 M̄ N·mm", "A3 E N·mm", "rel. error %", "printed %"], study.biodex_mismatches, digits=2)}

{markdown_table(["exercise", "subject", "payload", "ours mean %", "ours max %", "thesis mean %", "thesis max %"], biodex_rows, digits=2)}

Per angle (up, then down):

{markdown_table(["exercise", "angle", "ours M 1kg", "ours M 2kg", "ours F 1kg", "ours F 2kg", "thesis M 1kg", "thesis M 2kg", "thesis F 1kg", "thesis F 2kg"], angle_rows, digits=2)}

![biodex](biodex_fig12.png)

## Beyond the thesis: the inertia claim

The thesis claims the springs prevent injury because they remove the dumbbell's inertia but never
quantifies it. Subject {INERTIA_SUBJECT}; the same joint path with (a) the arm and a real dumbbell and (b) the
arm, the exoskeleton links 1-4 and the springs set for that payload (same static torque by
design). Inverse dynamics on the Drake plant along cosine lifts over the exercise range in
{', '.join(f'{T:g}' for T in LIFT_TIMES_S)} s, and an abrupt stop (the 0.5 s lift's peak speed brought to rest in
{STOP_TIME_S:g} s with a raised-cosine deceleration). Peak |torque| of the moving joint; "inertial" is
that torque minus the static torque. Ratio < 1: the exoskeleton needs less. All four motions in results.json.
The abrupt-stop torques of the heavier dumbbells exceed what a shoulder can produce — which is the
thesis's point (the joint is overloaded); read the ratios, not the absolute values.

{markdown_table(["exercise", "payload kg", "static peak N·m", f"dumbbell {fast} N·m", f"exo {fast} N·m", "ratio", f"dumbbell {stop} N·m", f"exo {stop} N·m", "ratio", "inertial ratio"], inertia_rows, digits=2)}

{_inertia_reading(inertia, fast, stop)}

![inertia](inertia.png)

## Assumptions and deviations

{assumptions_markdown(ntu4.__doc__, "exo_opt/devices/ntu4/model.py")}

## Reproduce

    exo-opt study ntu
    exo-opt springs ntu4 --subject male --payload 1 --json
    exo-opt torques ntu4 --motion curl
"""

# --------------------------------------------------------------------------- figures


def _fig_biodex(series: dict):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(11, 10))
    for r, ex_name in enumerate(BIODEX_EXERCISES):
        for c, who in enumerate(MEASURED_SUBJECTS):
            ax = axes[r, c]
            for p, color in ((1, "tab:blue"), (2, "tab:red")):
                b = series[(ex_name, who, p)]
                angles, ours, E, M = b.angles_deg, b.ours_Nmm, b.E_Nmm, b.M_Nmm
                x = np.arange(len(angles))
                ax.plot(x, ours, "-", color=color, label=f"ours (Drake exo) {p} kg")
                ax.plot(x, M, ":", color=color, label=f"thesis ADAMS M̄ {p} kg")
                ax.plot(x, E, "o", color=color, ms=4, label=f"Biodex E {p} kg")
            ax.set_xticks(x, [f"{a:g}" for a in angles], fontsize=7)
            ax.set_title(f"{ex_name.replace('_', ' ')} ({who})", fontsize=10)
            ax.set_xlabel("angle (deg), up then down")
            ax.set_ylabel("joint torque (N·mm)")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Fig. 12 style: experimental (Table A3 E) vs model torques, {SEED}")
    fig.tight_layout()
    return fig


def _fig_inertia(res, examples):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3))
    styles = {"cosine 2 s": ":", "cosine 1 s": "-.", "cosine 0.5 s": "--", f"abrupt stop {STOP_TIME_S:g} s": "-"}
    colors = dict(zip(ntu4.EXERCISES, ("tab:blue", "tab:orange", "tab:green", "tab:red")))
    # a marker per exercise, larger first: curves that coincide (lateral / frontal raise, curl / triceps) stay visible
    markers = dict(zip(ntu4.EXERCISES, (("o", 8), ("s", 5), ("^", 8), ("x", 6))))
    for ex_name in ntu4.EXERCISES:
        marker, size = markers[ex_name]
        for mname, ls in styles.items():
            y = [res[(ex_name, p, mname)]["peak_ratio_exo_over_fw"] for p in PAYLOADS_KG]
            axes[0].plot(PAYLOADS_KG, y, ls, color=colors[ex_name], marker=marker, ms=size, mfc="none")
            y = [res[(ex_name, p, mname)]["inertial_ratio_exo_over_fw"] for p in PAYLOADS_KG]
            axes[1].plot(PAYLOADS_KG, y, ls, color=colors[ex_name], marker=marker, ms=size, mfc="none")
    from matplotlib.lines import Line2D

    axes[0].axhline(1, color="k", lw=0.8)
    axes[0].set_title("peak joint torque: exoskeleton / dumbbell", fontsize=10)
    axes[1].set_title("peak inertial torque: exoskeleton / dumbbell", fontsize=10)
    axes[0].set_ylabel("peak torque ratio, exo / dumbbell (–)")
    axes[1].set_ylabel("peak inertial-torque ratio, exo / dumbbell (–)")
    for ax in axes[:2]:
        ax.set_xlabel("emulated payload (kg)")
        ax.grid(alpha=0.3)
    # colour = exercise, line style = motion: one legend each, so overlapping curves can be told apart
    axes[0].legend([Line2D([], [], color=c, marker=markers[e][0], mfc="none") for e, c in colors.items()],
                   [e.replace("_", " ") for e in colors],
                   fontsize=7, title="exercise", title_fontsize=7)
    axes[1].legend([Line2D([], [], color="k", linestyle=ls) for ls in styles.values()], list(styles),
                   fontsize=7, title="motion", title_fontsize=7)
    for mname, (t, fw, exo, static) in examples.items():
        if mname.startswith("abrupt") or mname == "cosine 0.5 s":
            ls = "-" if mname.startswith("abrupt") else "--"
            axes[2].plot(t, fw, ls, color="tab:red", label=f"dumbbell, {mname}")
            axes[2].plot(t, exo, ls, color="tab:blue", label=f"exoskeleton, {mname}")
            axes[2].plot(t, static, ls, color="0.5", lw=0.8, label=f"static, {mname}")
    axes[2].set_title(f"lateral raise, {PAYLOADS_KG[-1]:g} kg, {INERTIA_SUBJECT}")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylabel("theta2 torque (N·m)")
    axes[2].legend(fontsize=6)
    axes[2].grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _fig_linearity(lin):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, key in zip(axes, ("l_A1C", "l_SA2", "l_SA3")):
        for name in SUBJECTS:
            ax.plot(PAYLOADS_KG, lin[(name, key)]["values_mm"], "o-", ms=3, label=name)
        lo, hi = 1000 * np.array(TRAVEL_M)
        ax.axhspan(lo, hi, color="0.9", zorder=0, label=f"lead-screw travel {lo:g}-{hi:g} mm")
        lo, hi = 1000 * np.array(FULL_SCALE_WINDOW_M)
        ax.axhspan(lo, hi, color="0.8", zorder=0, label=f"7 kg setting window {lo:g}-{hi:g} mm (assumption 8)")
        ax.set_title({"l_A1C": "lateral raise l_A1C, eq. (27)", "l_SA2": "frontal raise l_SA2, eq. (37)",
                      "l_SA3": "curl / triceps l_SA3, eq. (43)"}[key])
        ax.set_xlabel("payload (kg)")
        ax.set_ylabel("attachment length (mm)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _fig_verification(checks: dict):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(15, 3.5))
    for ax, (ex_name, ex) in zip(axes, ntu4.EXERCISES.items()):
        for p, color in zip(VERIFICATION_FIGURE_PAYLOADS_KG, ("tab:blue", "tab:green", "tab:red")):
            chk = checks[("male", p)][ex_name]
            ax.plot(chk["angles_deg"], chk["free_weight_Nm"], "-", color=color, lw=3, alpha=0.35, label=f"dumbbell {p:g} kg")
            ax.plot(chk["angles_deg"], chk["exo_Nm"], "--", color=color, label=f"springs ({p:g} kg setting)")
        ax.set_title(ex_name.replace("_", " "))
        ax.set_xlabel(f"{ntu4.JOINTS[ex.joint]} (deg)")
        ax.set_ylabel("static joint torque (N·m)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("male subject: free-weight torque (thick) vs spring exoskeleton (dashed), Drake model")
    fig.tight_layout()
    return fig


def figures(study: "NtuStudy") -> dict:
    return {
        "verification": _fig_verification(study.checks),
        "adjustments": _fig_linearity(study.linearity),
        "biodex_fig12": _fig_biodex(study.biodex),
        "inertia": _fig_inertia(study.inertia, study.inertia_examples),
    }
