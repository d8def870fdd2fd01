"""Drive model (motor + gearhead) re-derived by hand from catalog rows; assumptions; missing data reported."""

import math

import numpy as np
import pytest

from exo_opt.actuators.catalog import PAPER_CATALOG, load_catalog
from exo_opt.actuators.drive import (CHECKS, COPPER_ALPHA, DEFAULT_MAX_WINDING_C, Drive, DriveAssumptions,
                                     DriveConstraints, constraint_mask, drive_arrays, drives_from_catalog,
                                     motor_ratings, unusable_parts)
from exo_opt.errors import ExoOptError

from test_catalog import COMPACT, MINIMAL, write

RPM = 2 * math.pi / 60
REL = 1e-12  # the model is closed-form: only float round-off separates it from the hand values


@pytest.fixture(scope="module")
def cat():
    return load_catalog()


@pytest.fixture(scope="module")
def paper():
    return load_catalog(PAPER_CATALOG)


def test_mgdb_ec32flat_gp32a_166164_by_hand(cat):
    # the paper's z6-z8 kit, from its MGDB rows (Maxon/maxon_motors.csv MM_267121, maxon_gearboxes.csv MM_166164):
    # k_t 0.049 N·m/A, R 13.8 Ω, I_nl 0.0369 A, I_nom 0.5 A, ω_nl 474.380490692059 rad/s, 10000 rpm max,
    # J 3.5e-6 kg·m², 0.057 kg; gearhead N 51.2419825072886, η 0.70, 6.5 / 4.5 N·m, 7e-8 kg·m², 0.19 kg
    d = Drive(cat.motor("MM_267121"), cat.gearhead("MM_166164"))
    n, eta = 51.2419825072886, 0.70
    assert d.mass == pytest.approx(0.057 + 0.19, rel=REL)  # 0.247 kg (paper: "roughly 0.24 kg")
    # continuous: k_t·(I_nom − I_0)·N·η = 0.049·0.4631·51.242·0.7 = 0.81395 N·m (< 4.5 N·m gearhead)
    assert d.continuous_torque == pytest.approx(0.049 * (0.5 - 0.0369) * n * eta, rel=REL)
    assert d.continuous_torque == pytest.approx(0.81395, rel=1e-5)
    # peak: 2 × I_nom = 1 A -> 0.049·(1 − 0.0369) = 47.19 mN·m, below the line intercept
    # ω0·k_t²/R = 474.38·0.049²/13.8 = 82.5 mN·m -> 1.69276 N·m at the output (< 6.5 N·m)
    assert d.peak_torque == pytest.approx(0.049 * (1.0 - 0.0369) * n * eta, rel=REL)
    assert d.peak_torque == pytest.approx(1.69276, rel=1e-5)
    assert d.speed_torque_line == pytest.approx((474.380490692059 / n, 474.380490692059 * 0.049**2 / 13.8 * n * eta),
                                                rel=REL)
    # speed: min(ω_nl, 10000 rpm)/N = 9.2577 rad/s; reflected inertia (J + J_g)·N² = 0.0093739 kg·m²
    assert d.speed_limit == pytest.approx(474.380490692059 / n, rel=REL)
    assert d.reflected_inertia == pytest.approx((3.5e-6 + 7e-8) * n**2, rel=REL)
    assert d.reflected_inertia == pytest.approx(0.0093739, rel=1e-4)
    assert d.missing() == {}
    assert any("gearhead max input speed unknown" in x for x in d.notes())
    assert any(f"{DEFAULT_MAX_WINDING_C['BLDC']:g} °C assumed" in x for x in d.notes())


def test_supply_voltage_and_peak_current_assumptions(cat):
    m, g = cat.motor("MM_267121"), cat.gearhead("MM_166164")
    n, eta = g.ratio, g.efficiency
    # 12 V on the 24 V winding: the line shifts by ΔV/k_e = −244.9 rad/s (k_e = k_t), its gradient R/k_t² stays;
    # the intercept (0.0399 N·m) now caps the 2 × I_nom peak (0.0472 N·m)
    d12 = Drive(m, g, DriveAssumptions(supply_V=12.0))
    w0 = 474.380490692059 + (12 - 24) / 0.049
    assert d12.speed_torque_line[0] == pytest.approx(w0 / n, rel=REL)
    assert d12.peak_torque == pytest.approx(w0 * 0.049**2 / 13.8 * n * eta, rel=REL)
    assert d12.continuous_torque == pytest.approx(Drive(m, g).continuous_torque, rel=REL)  # rating unchanged
    # a 0.6 A drive electronics limit
    d06 = Drive(m, g, DriveAssumptions(peak_current_A=0.6))
    assert d06.peak_torque == pytest.approx(0.049 * (0.6 - 0.0369) * n * eta, rel=REL)
    # a 20 A limit: the line intercept (the motor's stall at 24 V) binds, then the gearhead would at higher N
    d20 = Drive(m, g, DriveAssumptions(peak_current_A=20.0))
    assert d20.peak_torque == pytest.approx(474.380490692059 * 0.049**2 / 13.8 * n * eta, rel=REL)
    with pytest.raises(ExoOptError, match="peak_current_A: nan is not finite"):
        DriveAssumptions(peak_current_A=float("nan"))
    with pytest.raises(ExoOptError, match=r"max_winding_C: -400 is out of range: give a finite number of °C in \(-40, 300\]"):
        DriveAssumptions(max_winding_C=-400)
    with pytest.raises(ExoOptError, match="supply_V"):
        DriveAssumptions(supply_V=0)


def test_tmotor_module_motor_peak_and_unspecified_gear_limits(cat):
    # AK60-6 (MGDB Tmotor_AK_motors.csv): k_t 0.068, k_e 0.067, R 0.262 Ω, I_nl 0.1 A, I_nom 7.4 A,
    # max_int_torque 1.66 N·m, ω_nl 351.8 rad/s, 0.315 kg, Ø 76 mm; stand-in gearbox 6:1, η 0.98, torques Inf
    m, g = cat.motor("TM_AK_60_6"), cat.gearhead("TM_AK_60_6_GB")
    assert "max_intermittent_torque" in g.not_specified and g.max_intermittent_torque is None
    d = Drive(m, g)
    assert d.mass == pytest.approx(0.315, rel=REL)
    assert d.continuous_torque == pytest.approx(0.068 * (7.4 - 0.1) * 6 * 0.98, rel=REL)  # no gearhead cap
    assert d.peak_torque == pytest.approx(0.068 * (14.8 - 0.1) * 6 * 0.98, rel=REL)  # 2 × I_nom, under 1.66 N·m
    d40 = Drive(m, g, DriveAssumptions(peak_current_A=40.0))
    assert d40.peak_torque == pytest.approx(1.66 * 6 * 0.98, rel=REL)  # the module's rated peak binds
    assert d.speed_torque_line[1] == pytest.approx(351.8 / (0.262 / (0.068 * 0.067)) * 6 * 0.98, rel=REL)
    assert d.diameter == pytest.approx(0.076, rel=REL)  # the module's; the stand-in has none
    assert set(d.missing()) == {"thermal"}  # no thermal resistances in MGDB for the AK modules


def test_thermal_only_continuous_rating_and_winding_override(tmp_path):
    # a motor without a rated current: continuous torque from the thermal limit at 25 °C, T_max default by type
    text = COMPACT.replace("M1,my datasheet of M1,BLDC,24,0.05,2,450,1.0,", "M1,my datasheet of M1,BLDC,24,0.05,2,450,,")
    c = load_catalog(write(tmp_path, text))
    m, g = c.motor("M1"), c.gearhead("G1")

    def by_hand(t_max):  # motor shaft: k_t·I, I² R25 (1 + α (T − 25)) R_th = T − 25, R25 = 2 Ω, R_th = 10 K/W
        return 0.05 * math.sqrt((t_max - 25) / (2.0 * 10.0 * (1 + COPPER_ALPHA * (t_max - 25))))

    assert motor_ratings([m])["continuous_torque"][0] == pytest.approx(by_hand(125.0), rel=REL)  # 0.0993 N·m
    assert Drive(m, g).continuous_torque == pytest.approx(2.0, rel=REL)  # 3.72 N·m at the output: gearhead caps
    cold = DriveAssumptions(max_winding_C=40.0)
    assert Drive(m, g, cold).continuous_torque == pytest.approx(by_hand(40.0) * 50 * 0.75, rel=REL)  # 1.578 N·m
    assert motor_ratings([m])["max_winding_C"][0] == 125.0
    assert motor_ratings([c.motor("M2")])["max_winding_C"][0] == DEFAULT_MAX_WINDING_C["DC"]


def test_gearhead_limits_cap_the_motor(tmp_path):
    # motor: 50 mNm nominal (I_c = 1 A), 300 mNm stall, 9000 rpm; gearhead 50:1, 75 %, 2 / 3 N·m, 6000 rpm
    text = MINIMAL.replace('value = 4000, unit = "rpm"', 'value = 9000, unit = "rpm"').replace(
        'max_input_speed = { value = 8000, unit = "rpm" }', 'max_input_speed = { value = 6000, unit = "rpm" }')
    c = load_catalog(write(tmp_path, text))
    d = Drive(c.motor("M1"), c.gearhead("G1"))
    assert d.continuous_torque == pytest.approx(min(0.05 * 50 * 0.75, 2.0), rel=REL) == pytest.approx(1.875)
    assert d.peak_torque == pytest.approx(3.0, rel=REL)  # 2 A·0.05·50·0.75 = 3.75 N·m capped at 3 N·m
    assert d.speed_limit == pytest.approx(6000 * RPM / 50, rel=REL)  # gearhead input speed binds
    assert d.mass == pytest.approx(0.25, rel=REL)
    assert d.reflected_inertia == pytest.approx(100e-7 * 2500, rel=REL)  # gearhead inertia unknown
    assert d.notes() and "gearhead inertia" in d.notes()[0]


def test_paper_ec32flat_gp32a_166167_by_hand(paper):
    d = Drive(paper.motor("EC32flat-267121"), paper.gearhead("GP32A-166167"))
    n = 14976 / 175  # 85.577:1 absolute reduction
    # the datasheet nominal torque: 23.2 mNm * 85.577 * 0.70 = 1.38977 N·m (< 4.5 N·m gearhead limit)
    assert d.continuous_torque == pytest.approx(0.0232 * n * 0.70, rel=REL)
    # peak: 2 × 0.49 A -> 0.049·(0.98 − 0.0734) = 44.42 mNm (< line intercept 4390 rpm / 54.5 rpm/mNm = 80.55 mNm)
    assert d.peak_torque == pytest.approx(0.049 * (0.98 - 0.0734) * n * 0.70, rel=REL)
    assert d.speed_limit == pytest.approx(4390 * RPM / n, rel=REL)
    assert d.speed_torque_line == pytest.approx((4390 * RPM / n, 4390 / 54.5e3 * n * 0.7), rel=REL)
    assert d.speed_at(0.5 * 4390 / 54.5e3 * n * 0.7) == pytest.approx(0.5 * 4390 * RPM / n, rel=REL)
    assert d.reflected_inertia == pytest.approx(35.7e-7 * n**2, rel=REL)
    assert d.nominal_output_speed == pytest.approx(2800 * RPM / n, rel=REL)
    # EC 32 flat mass not found in that source: the mass is unknown and reported, not zero
    assert d.mass is None
    assert d.missing() == {"mass": ("motor.mass",)}


def test_missing_fields_named_per_check(paper):
    d = Drive(paper.motor("EC45flat-339285"), paper.gearhead("GP42C-203116"))
    miss = d.missing()
    assert set(miss) == set(CHECKS) - {"reflected_inertia"}
    assert "gearhead.max_intermittent_torque" in miss["peak_torque"] and "gearhead.efficiency" in miss["peak_torque"]
    assert miss["thermal"] == ("motor.thermal_resistance_winding_housing", "motor.thermal_resistance_housing_ambient",
                               "gearhead.efficiency")
    assert d.continuous_torque is None and d.peak_torque is None and d.speed_torque_line is None
    assert d.speed_limit is None  # no-load speed missing: the check cannot be made


def test_drive_arrays_match_scalar_drives_and_bounds(paper):
    drives = drives_from_catalog(paper)
    a = drive_arrays(list(drives))
    for i, d in enumerate(drives):
        if d.continuous_torque is not None:
            assert a.continuous_torque[i] == pytest.approx(d.continuous_torque, rel=REL)
            assert a.known["rms_torque"][i]
        else:
            assert not a.known["rms_torque"][i]
        if d.peak_torque is not None:
            assert a.peak_torque[i] == pytest.approx(d.peak_torque, rel=REL)
        assert a.reflected_inertia[i] == pytest.approx(d.reflected_inertia, rel=REL)
    # optimistic bound where data is missing: 203116 has only a 8000 rpm input speed
    i = a.ids.index("EC45flat-339285+GP42C-203116")
    assert a.speed_limit[i] == pytest.approx(8000 * RPM / (91 / 6), rel=REL) and not a.known["peak_speed"][i]
    assert np.isinf(a.peak_torque[i]) and np.isnan(a.mass[i])


def test_catalog_drives_have_known_ratings_and_the_rest_is_counted(cat):
    # unknown ratings never pass silently: every drive kept has a known mass, peak and continuous rating
    a = drive_arrays(cat)
    assert a.known["mass"].all() and a.known["peak_torque"].all() and a.known["rms_torque"].all()
    assert np.isfinite(a.mass).all() and np.isfinite(a.peak_torque).all() and np.isfinite(a.continuous_torque).all()
    assert (a.peak_torque > 0).all() and (a.continuous_torque > 0).all()
    # the excluded drives, counted independently from the rows: the seed file's drives lack motor masses
    # (5), and Faulhaber gearheads without an efficiency leave their drives' ratings unknown
    mi, gi = cat.pairs()
    no_mass = sum(cat.motors[i].mass is None or cat.gearheads[j].mass is None for i, j in zip(mi, gi))
    no_eff = sum(cat.motors[i].mass is not None and cat.gearheads[j].efficiency is None for i, j in zip(mi, gi))
    assert a.excluded == {"mass unknown": no_mass, "peak torque unknown": no_eff}
    assert (no_mass, len(a) + no_mass + no_eff) == (5, len(mi))
    assert len(a) >= 80_000
    # an explicit list of drives is kept whole (the caller chose them), unknowns flagged
    b = drive_arrays([Drive(cat.motor("EC32flat-267121"), cat.gearhead("GP32A-166167"))])
    assert len(b) == 1 and not b.known["mass"][0] and b.excluded == {}


def test_constraints_filter_and_unknown_dimensions_do_not_pass(cat):
    a = drive_arrays(cat)
    ok, why = constraint_mask(a, DriveConstraints(max_ratio=100))
    assert (a.ratio[ok] <= 100).all() and why == {"ratio > 100": int((a.ratio > 100).sum())}
    ok, why = constraint_mask(a, DriveConstraints(max_reflected_inertia_kg_m2=0.01))
    # a drive whose gearhead inertia is unknown (549 Faulhaber gearheads) has only a lower bound on J·N²: it cannot pass
    assert (a.reflected_inertia[ok] <= 0.01).all()
    assert ok.sum() == ((a.reflected_inertia <= 0.01) & a.gear_inertia_known & a.known["reflected_inertia"]).sum()
    assert why["gearhead inertia unknown"] > 10_000
    ok, why = constraint_mask(a, DriveConstraints(max_diameter_mm=80))
    # MGDB has dimensions only for the T-motor AK modules (76 and 98 mm): only the AK60-6 passes
    assert [a.ids[i] for i in np.flatnonzero(ok)] == ["TM_AK_60_6+TM_AK_60_6_GB"]
    assert why["diameter unknown"] == len(a) - 2
    with pytest.raises(ExoOptError, match="max_ratio: 0.5 is out of range"):
        DriveConstraints(max_ratio=0.5)


def test_pairing_and_unusable_parts(paper, cat):
    ids = [d.id for d in drives_from_catalog(paper)]
    assert "EC32flat-267121+GP32A-166167" in ids and not any(i.startswith("EC32flat-267121+GP42C") for i in ids)
    assert len(drives_from_catalog(paper, pairing="all")) == len(paper.motors) * 3  # 3 gearheads have a ratio
    bad = unusable_parts(paper)
    assert bad["GP62A-110505"] == "gearhead ratio not found"
    assert "EC90flat-323772" in bad  # no GP 62 A data: no EC 90 flat drive
    with pytest.raises(ExoOptError, match="no ratio"):
        Drive(paper.motor("EC32flat-267121"), paper.gearhead("GP32A-166164"))
    with pytest.raises(ExoOptError, match="pairing"):
        drives_from_catalog(paper, pairing="some")
    # MGDB's compatibility is kept exactly: the frameless motors mount nothing, MM_267121 its 109 gearheads
    mgdb_bad = unusable_parts(cat)
    assert sum(1 for k, v in mgdb_bad.items() if k.startswith("AM_") and v == "no compatible gearhead in the catalog") == 148
    mi, gi = cat.pairs()
    assert (mi == cat._motor_index["MM_267121"]).sum() == 109
