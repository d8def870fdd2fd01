"""Spring design conditions, stiffness ranges and catalog selection of the ntu4 exoskeleton (000_c8f17a81b6bcec40.txt)."""

import json

import numpy as np
import pytest

from exo_opt.anthropometry import DESIGN_POPULATION, SUBJECTS, make_subject
from exo_opt.devices.ntu4 import model as ntu4
from exo_opt.errors import ExoOptError
from exo_opt.devices.ntu4.spring_catalog import CatalogSpring, design_for, load_catalog, select_rates, select_spring
from exo_opt.devices.ntu4.springs import SpringRates, admissible_ranges, design
from exo_opt.devices.ntu4.study import THESIS_TABLES

THESIS = json.loads(THESIS_TABLES.read_text())
RATES = SpringRates(4704.0, 1107.0, 1392.0)  # Sect. 4.2
ROUND_OFF_NM = 1e-11  # closed forms in double precision, torques O(10 N m)


@pytest.mark.parametrize("who", list(SUBJECTS) + ["custom"])
@pytest.mark.parametrize("payload", [0.5, 1.0, 3.3, 7.0])
def test_design_conditions_make_exo_equal_free_weight(who, payload):
    """Eqs. (27)-(28), (34)-(37), (41)-(43): M_i = tau_i at every angle of every exercise."""
    s = make_subject("custom", 70, 270, 330, 150, 150) if who == "custom" else SUBJECTS[who]
    d = design(s, payload, RATES)
    for name, ex in ntu4.EXERCISES.items():
        q = ntu4.exercise_q(ex, np.radians(np.linspace(ex.start_deg, ex.end_deg, 31)))
        diff = ntu4.exo_torques(s, d.setup_for(name), q) - ntu4.free_weight_torques(s, payload, q)
        assert np.abs(diff).max() < ROUND_OFF_NM, name


def test_design_is_exact_only_in_its_own_exercise():
    """The curl setting does not emulate the frontal raise: the conditions are per exercise."""
    s = SUBJECTS["male"]
    d = design(s, 3.0, RATES)
    ex = ntu4.EXERCISES["frontal_raise"]
    q = ntu4.exercise_q(ex, np.radians([30.0, 60.0, 90.0]))
    diff = ntu4.exo_torques(s, d.setup_for("curl"), q) - ntu4.free_weight_torques(s, 3.0, q)
    assert np.abs(diff).max() > 1.0  # N m: clearly not the same resistance


def test_tables_5_7_theoretical_male_values():
    """Table 5-7 male column with the thesis's g = 9.8 m/s^2; 0.1 % (4-5 printed digits, CoM to 0.1 mm)."""
    s = SUBJECTS["male"]
    t57 = THESIS["table5_7_theoretical_Nmm"]
    q = ntu4.exercise_q(ntu4.EXERCISES["lateral_raise"], [np.pi])
    assert 1000 * ntu4.free_weight_torques(s, 1.0, q, g=ntu4.G_THESIS)[0, 1] == pytest.approx(19145, rel=1e-3)
    for ex_name in ("lateral_raise", "frontal_raise", "curl"):
        ex = ntu4.EXERCISES[ex_name]
        angles = t57[ex_name]["angles_deg"]
        ours = 1000 * ntu4.free_weight_torques(s, 1.0, ntu4.exercise_q(ex, np.radians(angles)), g=ntu4.G_THESIS)[:, ex.joint]
        for a, t, o in zip(angles, t57[ex_name]["male"], ours):
            if t == 18028:  # the 162 / 72 deg cell: Table A3.1 prints 18208 (digits transposed)
                t = 18208
            assert o == pytest.approx(t, rel=1e-3, abs=1.0), (ex_name, a)


def test_table_4_frontal_and_curl_columns_reproduce():
    """Eqs. (37) and (43) give Table 4's l_SA2 and l_SA3 to within 1 mm (printed whole mm)."""
    t4 = THESIS["table4_mm"]
    for who in ("male", "female"):
        for i, p in enumerate((1.0, 2.0)):
            adj = design(SUBJECTS[who], p, RATES, g=ntu4.G_THESIS).adjustments_mm()
            assert adj["frontal_raise"]["l_SA2"] == pytest.approx(t4["frontal_raise_l_SA2"][who][i], abs=1.0)
            assert adj["curl"]["l_SA3"] == pytest.approx(t4["curl_l_SA3"][who][i], abs=1.0)


def test_table_4_lateral_column_and_l_cp_do_not_reproduce():
    """The stated K1 = 4.704 N/mm and l_PB1 = 100 mm cannot give Table 4's l_A1C or l_CP = 11 mm."""
    t4 = THESIS["table4_mm"]
    adj = design(SUBJECTS["male"], 2.0, RATES, g=ntu4.G_THESIS).adjustments_mm()
    assert abs(adj["lateral_raise"]["l_A1C"] - t4["lateral_raise_l_A1C"]["male"][1]) > 3.0
    # eq. (28) with Table 3 by hand: sum m r_z = 1.233(-0.018) + 0.202(-0.0754) + 0.418(-0.0506) kg m
    by_hand = 9.8 * (1.233 * -0.018 + 0.202 * -0.0754 + 0.418 * -0.0506) / (4704 * 0.1)
    assert adj["lateral_raise"]["l_CP"] == pytest.approx(1000 * by_hand, abs=1e-9)
    assert abs(adj["lateral_raise"]["l_CP"]) < 2.0 < t4["all_l_CP"]


def test_table_12_lengths():
    mid = design(SUBJECTS["mid"], 1.0, RATES).adjustments_mm()
    assert mid["curl"]["l_EB2"] == pytest.approx(1392 * 150 / 1107, abs=1e-9)  # eq. (41): 188.6 mm vs printed 188
    assert mid["frontal_raise"]["l_EB2"] == pytest.approx(317.0, abs=1e-9)  # eq. (35)
    assert (mid["frontal_raise"]["l_EB3"], mid["curl"]["l_SA2"]) == (0.0, 0.0)  # eqs. (34), (42)


@pytest.mark.parametrize("who", list(SUBJECTS))
def test_payload_adjustment_relation_is_linear(who):
    """Eqs. (27), (37), (43): the adjustable lengths are affine in m_w with slopes from the geometry."""
    s = SUBJECTS[who]
    p = np.linspace(0.5, 7.0, 9)
    adj = [design(s, x, RATES, check=False) for x in p]
    slopes = {("lateral_raise", "l_A1C"): ntu4.G * (s.upper_arm_m + s.forearm_m) / (RATES.K1 * 0.1),
              ("frontal_raise", "l_SA2"): ntu4.G / RATES.K2,
              ("curl", "l_SA3"): ntu4.G * s.forearm_m / (RATES.K3 * 0.15)}
    for (ex, key), slope in slopes.items():
        y = np.array([getattr(d.setups[ex], key) for d in adj])
        coef = np.polyfit(p, y, 1)
        assert coef[0] == pytest.approx(slope, rel=1e-12)
        assert np.abs(np.polyval(coef, p) - y).max() < 1e-14  # m: straight line to round-off


def test_stiffness_ranges_k2_k3_reproduce_k1_does_not():
    """Eqs. (44)-(46) with the 40-120 mm window at 7 kg for Table 11's people (g = 9.8)."""
    ranges = admissible_ranges([SUBJECTS[n] for n in DESIGN_POPULATION], 7.0, g=ntu4.G_THESIS)
    thesis = THESIS["stiffness_ranges_N_per_mm"]
    for k in ("K2", "K3"):  # an unexplained 1-2 % residual remains: 2.5 %
        assert ranges[k].lo / 1000 == pytest.approx(thesis[k][0], rel=0.025)
        assert ranges[k].hi / 1000 == pytest.approx(thesis[k][1], rel=0.025)
    ratio = [thesis["K1"][i] / (x / 1000) for i, x in enumerate((ranges["K1"].lo, ranges["K1"].hi))]
    assert ratio[0] == pytest.approx(ratio[1], rel=0.01)  # one common factor ...
    assert ratio[0] < 0.8  # ... well away from 1


def test_catalog_selection_returns_the_thesis_springs():
    ranges = admissible_ranges([SUBJECTS[n] for n in DESIGN_POPULATION])
    rates = select_rates(ranges, load_catalog())
    assert rates.as_N_per_mm() == pytest.approx(THESIS["chosen_springs_N_per_mm"], abs=1e-12)


def test_selection_errors():
    ranges = admissible_ranges([SUBJECTS["male"]])
    with pytest.raises(ExoOptError, match="no catalog spring for K1"):
        select_spring(ranges["K1"], [CatalogSpring("soft", 100.0)])
    wide = admissible_ranges([SUBJECTS["small"], SUBJECTS["large"]], window_m=(0.119, 0.12))
    assert wide["K3"].empty
    with pytest.raises(ExoOptError, match="no stiffness fits K3"):
        select_spring(wide["K3"], load_catalog())


def test_window_errors():
    with pytest.raises(ExoOptError, match="outside the 0-120 mm adjustment window"):
        design(SUBJECTS["male"], 0.2, RATES)  # l_A1C < 0: the links alone outweigh 0.2 kg
    with pytest.raises(ExoOptError, match="not physical"):
        design(SUBJECTS["male"], 0.0, RATES)
    with pytest.raises(ExoOptError, match="does not lie on the forearm link"):
        design(SUBJECTS["small"], 1.0, SpringRates(4704.0, 500.0, 1392.0))  # l_EB2 = 418 mm > r_EH
    with pytest.raises(ExoOptError, match="no catalog spring"):
        design_for(SUBJECTS["large"], 9.0)


def test_malformed_catalog(tmp_path):
    bad = tmp_path / "c.csv"
    bad.write_text("name,rate_N_per_mm\nA,abc\n")
    with pytest.raises(ExoOptError, match="not a number"):
        load_catalog(bad)
    bad.write_text("part,k\nA,1\n")
    with pytest.raises(ExoOptError, match="header"):
        load_catalog(bad)
    with pytest.raises(ExoOptError, match="does not exist"):
        load_catalog(tmp_path / "none.csv")
    with pytest.raises(ExoOptError, match="is a folder; give a file"):
        load_catalog(tmp_path)  # a directory: was an IsADirectoryError traceback
    bad.write_bytes(b"\xff\xfe\xb5 binary")
    with pytest.raises(ExoOptError, match="cannot be read as text"):
        load_catalog(bad)


def test_k1_reading_of_eq_44_reproduces_table_4_lateral_column():
    """A reading that reproduces the 'does not reproduce' cells: eq. (27) depends on K1 l_PB1 only, and
    both K1 bounds of eq. (44) are one common factor times ours; with K1 l_PB1 scaled by that factor
    (about 620 N instead of 470 N) all four lateral cells of Table 4 round to the printed whole mm."""
    ranges = admissible_ranges([SUBJECTS[n] for n in DESIGN_POPULATION], 7.0, g=ntu4.G_THESIS)
    thesis = THESIS["stiffness_ranges_N_per_mm"]["K1"]
    factors = [thesis[0] / (ranges["K1"].lo / 1000), thesis[1] / (ranges["K1"].hi / 1000)]
    assert factors[0] == pytest.approx(factors[1], rel=1e-3)  # a common factor, to the 4 printed digits
    alt = SpringRates(RATES.K1 / np.mean(factors), RATES.K2, RATES.K3)
    assert 600 < alt.K1 * 0.1 < 640  # N
    t4 = THESIS["table4_mm"]["lateral_raise_l_A1C"]
    for who in ("male", "female"):
        for i, p in enumerate((1.0, 2.0)):
            l_a1c = design(SUBJECTS[who], p, alt, g=ntu4.G_THESIS).adjustments_mm()["lateral_raise"]["l_A1C"]
            assert abs(l_a1c - t4[who][i]) < 0.5, (who, p)  # rounds to the printed value
            stated = design(SUBJECTS[who], p, RATES, g=ntu4.G_THESIS).adjustments_mm()["lateral_raise"]["l_A1C"]
            assert abs(stated - t4[who][i]) > 1.0  # ... while the stated K1 l_PB1 = 470 N does not


def test_swapped_female_coms_reproduce_table_7_only():
    """Table 7's female column needs a forearm CoM of ~154 mm: A2's two female distances swapped.
    Tables 5-6 (which also need the upper-arm CoM) reproduce with neither order."""
    from dataclasses import replace

    s = SUBJECTS["female"]
    swapped = replace(s, com_upper_m=s.com_forearm_m, com_forearm_m=s.com_upper_m)
    t57 = THESIS["table5_7_theoretical_Nmm"]
    for ex_name, expect in (("curl", True), ("lateral_raise", False)):
        ex = ntu4.EXERCISES[ex_name]
        q = ntu4.exercise_q(ex, np.radians(t57[ex_name]["angles_deg"]))
        for subj, ok in ((s, False), (swapped, expect)):
            ours = 1000 * ntu4.free_weight_torques(subj, 1.0, q, g=ntu4.G_THESIS)[:, ex.joint]
            t = np.array(t57[ex_name]["female"], float)
            # the study's tolerance: 0.1 % + 1 N mm (4-5 printed digits)
            assert bool(np.all(np.abs(ours - t) <= 1e-3 * np.maximum(t, 1.0) + 1.0)) == ok, (ex_name, subj.com_forearm_m)
