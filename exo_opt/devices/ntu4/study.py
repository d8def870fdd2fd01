"""Study `ntu`: the spring-loaded exoskeleton of 000_c8f17a81b6bcec40.txt, reproduced and extended.

Regenerates the thesis's stiffness ranges (44)-(46), Tables 4, 5-7 and 12 with a verdict per cell
(exo_opt.studies.compare), verifies on the Drake model that the designed springs give the
free-weight torques at every angle, compares with the Biodex data (Table A3, Tables 8-10,
Fig. 12), and quantifies the thesis's inertia claim (dumbbell vs springs on fast lifts).
`compute()` returns an `NtuStudy` (numbers, arrays, comparison rows); `readme` (words in
templates/readme.md.j2), `results_json` and `figures` write it; `run` writes reports/ntu4/.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ...anthropometry import DESIGN_POPULATION, MEASURED_SUBJECTS, SUBJECTS
from . import model as ntu4
from ...motion.profiles import Trajectory, cosine_profile
from ...studies import study_name
from ...studies.compare import Comparison, Verdict, comparison_json, render_report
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


def _table12_reading(people, rates, alt, g, span_mm, thesis_mm) -> Table12Reading:
    """Table 12's lateral l_A1C span (1 kg min, 7 kg max over `people`) with the K1 l_PB1 of rates `alt`."""
    a_lo = min(design(s, 1.0, alt, g=g, check=False).adjustments_mm()["lateral_raise"]["l_A1C"] for s in people)
    a_hi = max(design(s, 7.0, alt, g=g, check=False).adjustments_mm()["lateral_raise"]["l_A1C"] for s in people)
    a_ok = [abs(x - thesis_mm[i]) <= TOL_MM for i, x in enumerate((a_lo, a_hi))]
    need = span_mm[1] * rates.K1 * 0.1 / thesis_mm[1]  # l_A1C is proportional to 1 / (K1 l_PB1)
    return Table12Reading(alt.K1 * 0.1, (a_lo, a_hi), all(a_ok), need)


def _table12_cells(t12: dict, adj: dict, people) -> list[Comparison]:
    """Table 12's single cells (l_PB1, l_EB2, l_SA3, l_EB3, l_SA2, l_CP) beside ours, within TOL_MM."""
    rows = []

    def add(name, t, o, verdict, reason=""):
        rows.append(Comparison(name, tuple(t) if isinstance(t, (list, tuple)) else t, o, verdict, reason))

    def within(o, t):
        return max(abs(np.asarray(o, float) - np.asarray(t, float))) <= TOL_MM if np.ndim(o) else abs(o - t) <= TOL_MM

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
    return rows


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
                reading = _table12_reading(people, rates, alt, g, o, t)
                a_lo, a_hi = reading.span_mm
                reason += (f"; with K1 l_PB1 = {alt.K1 * 0.1:.0f} N (the fit to Table 4's lateral column and (44)) "
                           f"it is {a_lo:.1f}~{a_hi:.1f} mm: " + ("matches, but the thesis gives no cause" if reading.reproduces
                           else f"does not match either (the {t[1]} mm maximum needs K1 l_PB1 = {reading.max_needs_k1_lpb1_N:.0f} N)"))
        add(name, t, o, verdict, reason)
    rows.extend(_table12_cells(t12, adj, people))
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
    from contextlib import ExitStack

    from ...dynamics import inverse_dynamics_parameters_kept
    from ...springs.zfl import reuse_kinematics

    s = SUBJECTS[INERTIA_SUBJECT]
    res, examples = {}, {}
    ctx_exo = ntu4.new_context(model, s, 0.0, exo=True)
    # The exoskeleton's Context carries no payload: its inverse dynamics along a motion, and the chain kinematics
    # its springs are evaluated on (reuse_kinematics), are the same for every payload; only the springs' setting
    # changes. Computed once per motion (the sum below is dynamic_torques', term for term).
    rigid_exo = {}
    # The free weight's Context of a payload is the same for every exercise: made once per payload, its parameters
    # read once for the inverse dynamics (inverse_dynamics_parameters_kept) and for the holding torques
    # (reuse_kinematics), the same numbers as a Context and a read per exercise and motion
    fw_contexts: dict = {}
    with reuse_kinematics(ctx_exo), ExitStack() as blocks:
        for ex_name, ex in ntu4.EXERCISES.items():
            motions = _motions(ex)
            for p in PAYLOADS_KG:
                if p not in fw_contexts:
                    ctx_fw = ntu4.new_context(model, s, p, exo=False)
                    blocks.enter_context(reuse_kinematics(ctx_fw))
                    fw_contexts[p] = (ctx_fw, inverse_dynamics_parameters_kept(model.plant, ctx_fw))
                _inertia_rows(model, rates, s, p, ex_name, ex, motions, ctx_exo, rigid_exo, res, examples,
                              fw_contexts[p])
    return res, examples


def _inertia_rows(model, rates, s, p, ex_name, ex, motions, ctx_exo, rigid_exo, res, examples, fw_context):
    """inertia_section's rows of one exercise and payload (res, examples: filled); fw_context: (the free weight's
    Context with payload p, its inverse dynamics: ntu4.dynamic_torques without springs, parameters read once)."""
    setup = design(s, p, rates).setup_for(ex_name)
    ctx_fw, fw_dynamics = fw_context
    for mname, tr in motions.items():
        j = ex.joint
        fw = fw_dynamics(tr.q, tr.v, tr.a)
        if (ex_name, mname) not in rigid_exo:
            rigid_exo[ex_name, mname] = ntu4.dynamic_torques(model, ctx_exo, tr.q, tr.v, tr.a, None)
        exo = rigid_exo[ex_name, mname] + ntu4.spring_torques(model, ctx_exo, tr.q, setup)
        static = ntu4.static_torques(model, ctx_fw, tr.q, None)
        pk_fw, pk_exo = np.max(np.abs(fw[:, j])), np.max(np.abs(exo[:, j]))
        in_fw, in_exo = np.max(np.abs(fw[:, j] - static[:, j])), np.max(np.abs(exo[:, j] - static[:, j]))
        res[(ex_name, p, mname)] = {
            "peak_static_Nm": float(np.max(np.abs(static[:, j]))),
            "peak_free_weight_Nm": pk_fw, "peak_exo_Nm": pk_exo, "peak_ratio_exo_over_fw": pk_exo / pk_fw,
            "peak_inertial_free_weight_Nm": in_fw, "peak_inertial_exo_Nm": in_exo,
            "inertial_ratio_exo_over_fw": in_exo / in_fw,
            "peak_speed_rad_s": float(np.max(np.abs(tr.v[:, j]))),
            "peak_accel_rad_s2": float(np.max(np.abs(tr.a[:, j]))),
        }
        if p == PAYLOADS_KG[-1] and ex_name == "lateral_raise":
            examples[mname] = (tr.t, fw[:, j], exo[:, j], static[:, j])


# --------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class NtuStudy:
    """Everything reports/ntu4 shows: springs, comparison rows per table, checks, Biodex and inertia results."""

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


def _readme_rows(study: NtuStudy, fast: str, stop: str) -> dict:
    """The README's tables as rows of numbers (the headers are in templates/readme.md.j2)."""
    worst, inertia, biodex = study.worst, study.inertia, study.biodex
    angles = [(e, i, a) for e in BIODEX_EXERCISES for i, a in enumerate(biodex[(e, "male", 1)].angles_deg)]
    keys = [(w, p) for w in MEASURED_SUBJECTS for p in (1, 2)]
    return {
        "subjects": [(n, s.tbw_kg, s.m_u, s.m_f, 1000 * s.upper_arm_m, 1000 * s.forearm_m, 1000 * s.com_upper_m,
                      1000 * s.com_forearm_m, "Table 2 + A2" if n in MEASURED_SUBJECTS else "Table 11 (CoM: assumption)")
                     for n, s in SUBJECTS.items()],
        "verification": [(n, p, *(f"{worst[(n, p)][e]:.1e}" for e in ntu4.EXERCISES)) for n in SUBJECTS for p in (1.0, 4.0, 7.0)],
        "linearity": [(n, key, v["slope_mm_per_kg"], v["intercept_mm"], f"{v['max_residual_mm']:.1e}")
                      for (n, key), v in study.linearity.items()],
        "biodex": [(e, w, f"{p} kg", float(np.mean(b.ours_pct)), float(np.max(b.ours_pct)), float(np.mean(b.printed_pct)),
                    float(np.max(b.printed_pct))) for (e, w, p), b in biodex.items()],
        "angles": [(e, a, *(biodex[(e, w, p)].ours_pct[i] for w, p in keys), *(biodex[(e, w, p)].printed_pct[i] for w, p in keys))
                   for e, i, a in angles],
        "inertia": [(e, p, a["peak_static_Nm"], a["peak_free_weight_Nm"], a["peak_exo_Nm"], a["peak_ratio_exo_over_fw"],
                     b["peak_free_weight_Nm"], b["peak_exo_Nm"], b["peak_ratio_exo_over_fw"], b["inertial_ratio_exo_over_fw"])
                    for e in ntu4.EXERCISES for p in PAYLOADS_KG for a, b in [(inertia[(e, p, fast)], inertia[(e, p, stop)])]],
    }


def _inertia_reading(inertia: dict, fast: str, stop: str) -> dict:
    """The ratio ranges of the fastest lift (1 kg) and the abrupt stop (7 kg), and the motions where the exoskeleton
    needs more peak torque than the dumbbell: (motion, exercises, largest ratio)."""
    above = [k for k, v in inertia.items() if v["peak_ratio_exo_over_fw"] > 1.0 + 1e-6]
    fast_1 = [inertia[(e, 1.0, fast)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES]
    stop_7 = [inertia[(e, 7.0, stop)]["peak_ratio_exo_over_fw"] for e in ntu4.EXERCISES]
    groups = [(m, sorted({e for e, _, mm in above if mm == m}),
               max(inertia[k]["peak_ratio_exo_over_fw"] for k in above if k[2] == m)) for m in sorted({k[2] for k in above})]
    return {"fast": (min(fast_1), max(fast_1)), "stop": (min(stop_7), max(stop_7)), "above": len(above),
            "cases": len(inertia), "groups": groups}


def _unreproduced(study: NtuStudy) -> dict:
    """The cells of Tables 5-7 and 12 that do not reproduce, beyond the K1 and l_CP readings."""
    t57 = study.comparisons["table5_7"]
    female = [r for r in t57 if r.labels["subject"] == "female" and not r.verdict.agrees]
    return {"other_cells": [r for r in t57 if r.labels["subject"] != "female" and not r.verdict.agrees],
            "female": len(female), "swapped": sum(r.verdict == Verdict.DEVIATES_EXPLAINED for r in female),
            "table12": [r.quantity for r in study.comparisons["table12"] if not r.verdict.agrees
                        and r.verdict != Verdict.BY_CONSTRUCTION and not r.quantity.startswith(("lateral l_A1C", "l_CP"))]}


def readme(study: NtuStudy) -> str:
    """README.md of reports/ntu4: the computed study's numbers in templates/readme.md.j2 (no computation here)."""
    fast, stop = f"cosine {LIFT_TIMES_S[-1]:g} s", f"abrupt stop {STOP_TIME_S:g} s"
    c = study.comparisons
    return render_report(
        __package__, "readme.md.j2", name=study_name(__name__), study=study, c=c, every=[r for v in c.values() for r in v],
        thesis=json.loads(THESIS_TABLES.read_text()), max_diff=max(max(v.values()) for v in study.worst.values()),
        n_re=int(np.sum(study.biodex_recomputed_ok)), rows=_readme_rows(study, fast, stop), fast=fast, stop=stop,
        lr1=study.inertia[("lateral_raise", 1.0, fast)], lr7=study.inertia[("lateral_raise", 7.0, stop)],
        reading=_inertia_reading(study.inertia, fast, stop), unreproduced=_unreproduced(study), model_doc=ntu4.__doc__,
        EXERCISES=list(ntu4.EXERCISES), SEED=SEED, FULL_SCALE_WINDOW_M=FULL_SCALE_WINDOW_M, TOL_RANGE_REL=TOL_RANGE_REL,
        TOL_MM=TOL_MM, TOL_TORQUE_REL=TOL_TORQUE_REL, TOL_PCT=TOL_PCT, INERTIA_SUBJECT=INERTIA_SUBJECT,
        LIFT_TIMES_S=LIFT_TIMES_S, STOP_TIME_S=STOP_TIME_S)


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
