"""Population sweeps of glowinski9: subject scaling in the Context, percentile people, the population CLI form."""

import json

import numpy as np
import pytest

from exo_opt.devices.glowinski9 import model as dev
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import gravity_torques, inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.pipeline import motion_trajectory
from exo_opt.scaling import set_person, set_subject
from exo_opt.sweeps.population import parse_values, population_sweep

DESIGN = g9.design()


@pytest.mark.parametrize("exo", [True, False])
def test_generic_subject_scaling_equals_the_glowinski_mapping(exo):
    # the design file's [subject] table, applied by the generic exo_opt.scaling, must give exactly the
    # hand-written Table 4 scaling of the device (dev.set_subject, the oracle) for other subjects
    model = g9.load(exo)
    traj = motion_trajectory(DESIGN, DESIGN.motion("variant2"), samples=41)
    for mass, height in ((55.0, 1.62), (104.0, 1.93)):
        generic, oracle = model.new_context(), model.new_context()
        set_subject(DESIGN, model.plant, generic, mass, height)
        dev.set_subject(model.plant, oracle, mass, height, exo=exo)
        np.testing.assert_allclose(inverse_dynamics(model.plant, generic, traj.q, traj.v, traj.a),
                                   inverse_dynamics(model.plant, oracle, traj.q, traj.v, traj.a), atol=1e-9)


def test_reference_subject_is_table_4():
    # 79.2 kg / 1.79 m is Table 4's arm by Winter's fractions: same torques as the unscaled SDF
    # (to the SDF's 10-digit rounding of the DH lengths, ~1e-9 N·m)
    model = g9.load(True)
    traj = motion_trajectory(DESIGN, DESIGN.motion("variant3"), samples=51)
    ref, scaled = model.new_context(), model.new_context()
    set_subject(DESIGN, model.plant, scaled, dev.REFERENCE_BODY_MASS_KG, dev.REFERENCE_HEIGHT_M)
    np.testing.assert_allclose(inverse_dynamics(model.plant, scaled, traj.q, traj.v, traj.a),
                               inverse_dynamics(model.plant, ref, traj.q, traj.v, traj.a), atol=1e-8)


@pytest.mark.parametrize("mass_scale,length_scale", [(0.7, 0.9), (1.4, 1.1)])
def test_arm_statics_scale_with_mass_times_length(mass_scale, length_scale):
    # every static moment of the arm alone is sum(m_i g r_i): scaling masses by s_m and lengths by s_L
    # scales each gravity torque by s_m * s_L exactly
    arm = g9.load(False)
    ctx = arm.new_context()
    set_subject(DESIGN, arm.plant, ctx, mass_scale * dev.REFERENCE_BODY_MASS_KG,
                length_scale * dev.REFERENCE_HEIGHT_M)
    q = np.random.default_rng(3).uniform(-1.0, 0.5, (5, 7))
    np.testing.assert_allclose(gravity_torques(arm.plant, ctx, q),
                               mass_scale * length_scale * gravity_torques(arm.plant, arm.new_context(), q),
                               rtol=1e-9, atol=1e-9)


def test_scaled_lengths_move_the_hand():
    arm = g9.load(False)
    ctx = arm.new_context()
    set_subject(DESIGN, arm.plant, ctx, 70.0, 1.2 * dev.REFERENCE_HEIGHT_M)
    arm.plant.SetPositions(ctx, np.zeros(7))
    tip = arm.plant.EvalBodyPoseInWorld(ctx, arm.plant.GetBodyByName("hand_link9")).translation()
    assert tip[2] == pytest.approx(-1.2 * (dev.UPPER_ARM_M + dev.FOREARM_M + dev.HAND_M), rel=1e-9)


def test_population_form_is_the_same_on_the_local_pool_and_in_this_process():
    serial = population_sweep(DESIGN, [60.0, 95.0], [1.6, 1.85], "variant1", samples=41, backend="serial")
    pool = population_sweep(DESIGN, [60.0, 95.0], [1.6, 1.85], "variant1", samples=41, backend="process", workers=2)
    assert pool["cases"] == serial["cases"]


def test_a_percentile_person_maps_like_their_body_mass_and_stature():
    from exo_opt.anthropometry import PEOPLE

    model = g9.load(True)
    q = np.random.default_rng(5).uniform(-1.0, 0.5, (4, 7))
    for p in (PEOPLE["female_p05"], PEOPLE["male_p95"]):
        a, b = model.new_context(), model.new_context()
        set_person(DESIGN, model.plant, a, p)
        set_subject(DESIGN, model.plant, b, p.body_mass_kg, p.stature_m)
        np.testing.assert_array_equal(gravity_torques(model.plant, a, q), gravity_torques(model.plant, b, q))


def test_heavier_taller_subjects_need_more_torque():
    out = population_sweep(DESIGN, [60.0, 100.0], [1.6, 1.9], "variant1", samples=41, backend="serial")
    peak = {(c["body_mass_kg"], c["height_m"]): c["peak_abs_tau_Nm"]["z4_shoulder_flexion"] for c in out["cases"]}
    assert peak[(100.0, 1.9)] > peak[(100.0, 1.6)] > peak[(60.0, 1.6)]


def test_parse_values():
    assert parse_values("50:110:3", "x") == [50.0, 80.0, 110.0]
    assert parse_values("60,75", "x") == [60.0, 75.0]
    with pytest.raises(ExoOptError, match="START:STOP:COUNT"):
        parse_values("50:abc", "--body-mass-kg")


def test_cli(cli):
    code, out, err = cli("sweep", "glowinski9", "--body-mass-kg", "70,90", "--height-m", "1.7", "--backend",
                         "serial", "--samples", 41, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert len(obj["cases"]) == 2 and "z4_shoulder_flexion" in obj["cases"][0]["peak_abs_tau_Nm"]
    code, out, err = cli("sweep", "glowinski9", "--body-mass-kg", "500", "--backend", "serial")
    assert code == 2 and "body mass 500.0 kg" in err and "Traceback" not in err
    code, out, err = cli("sweep", "glowinski9", "--scheduler", "tcp://x:1")
    assert code == 2 and "--backend dask" in err
    code, out, err = cli("sweep", "glowinski9", "--backend", "dask")
    assert code == 2 and "--scheduler" in err


# Fryar et al. 2025 (Vital Health Stat 3(50)), adults 20 and older: Table 4 (weight, lb) and Table 8 (height, in)
# give the same percentiles in other units; they check the kg / cm figures of PEOPLE (Tables 3 and 7)
# to their printed 0.1 lb / 0.1 in rounding
TABLE_4_LB = {"female": (111.8, 162.0, 262.7), "male": (134.2, 191.0, 290.6)}
TABLE_8_IN = {"female": (58.9, 63.5, 67.9), "male": (63.9, 69.0, 73.7)}


def test_percentile_people_agree_with_the_same_reports_pound_and_inch_tables():
    from exo_opt.anthropometry import PEOPLE, POPULATION_5_TO_95

    assert POPULATION_5_TO_95[0] == "female_p05" and POPULATION_5_TO_95[-1] == "male_p95"
    for sex in ("female", "male"):
        for k, pct in enumerate((5, 50, 95)):
            p = PEOPLE[f"{sex}_p{pct:02d}"]
            assert p.body_mass_kg == pytest.approx(TABLE_4_LB[sex][k] * 0.45359237, abs=0.05 + 0.05 * 0.4536)
            assert p.stature_m == pytest.approx(TABLE_8_IN[sex][k] * 0.0254, abs=0.0005 + 0.05 * 0.0254)
        assert PEOPLE[f"{sex}_p05"].stature_m < PEOPLE[f"{sex}_p50"].stature_m < PEOPLE[f"{sex}_p95"].stature_m


def test_arm_of_a_person_follows_winter_and_clauser():
    from exo_opt.anthropometry import PEOPLE, arm_subject

    p = PEOPLE["male_p50"]
    s = arm_subject(p)
    assert s.upper_arm_m == pytest.approx(0.186 * p.stature_m, rel=1e-12)
    assert s.forearm_m == pytest.approx((0.146 + 0.506 * 0.108) * p.stature_m, rel=1e-12)
    assert s.com_upper_m == pytest.approx(0.436 * 0.186 * p.stature_m, rel=1e-12)
    assert s.com_forearm_m == pytest.approx(0.430 * 0.146 * p.stature_m, rel=1e-12)
    assert s.m_u == pytest.approx(0.0274 * p.body_mass_kg - 0.01, rel=1e-12)  # eq. (47)
    assert s.m_f == pytest.approx(0.0233 * p.body_mass_kg - 0.01, rel=1e-12)  # eq. (48)


def test_clauser_com_regressions_on_table_a2_1_show_it_is_garbled():
    # assumption 7 of exo_opt/devices/ntu4/model.py: (A2.1) on Table A2.1's male values (cm) puts the upper-arm
    # CoM about a metre from the shoulder, while the thesis states 206.6 mm; (A2.2) 380 mm instead of 172 mm
    from exo_opt.anthropometry import clauser_com_forearm_m, clauser_com_upper_arm_m

    assert clauser_com_upper_arm_m(33.0, 27.0, 34.0) == pytest.approx(
        (0.329 * 33 - 0.25 * 27 + 2.827 * 34 - 6.168 + 3.8) / 100, abs=1e-12)
    assert clauser_com_upper_arm_m(33.0, 27.0, 34.0) > 0.9
    assert clauser_com_forearm_m(28.0, 10.0, 6.0) == pytest.approx(0.3795, abs=1e-12)


@pytest.mark.parametrize("args", [(-80, 280, 352, 200, 170), (80, 280, 352, 300, 170), (True, 280, 352, 200, 170)])
def test_subject_errors_name_the_quantity_and_unit_not_a_command_line_option(args):
    from exo_opt.anthropometry import make_subject

    with pytest.raises(ExoOptError) as err:
        make_subject("x", *args)
    assert "--" not in str(err.value) and (" kg" in str(err.value) or " mm" in str(err.value))
