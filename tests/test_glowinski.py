"""The 9-DOF arm exoskeleton (seed 001_ab6dbec3f0a6a0d3.txt): model, motions, torques, CLI."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from exo_opt.devices.glowinski9 import model as dev
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import energy, gravity_torques, inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.motion.profiles import cosine_profile
from exo_opt.paths import REPO_ROOT
from exo_opt.pipeline import motion_trajectory
from exo_opt.studies.compare import Verdict

DESIGN = g9.design()

G = 9.81
DEG = np.pi / 180
rng = np.random.default_rng(7)


def random_poses(n):
    lo = np.array([j.lower_deg for j in dev.MOVING]) * DEG
    hi = np.array([j.upper_deg for j in dev.MOVING]) * DEG
    return lo + (hi - lo) * rng.random((n, len(lo)))


@pytest.fixture(scope="module", params=["arm", "exo"])
def model(request):
    return g9.load(request.param == "exo")


def test_seven_moving_joints_in_sdf_order(model):
    root = ET.parse(model.sdf_path).getroot()
    revolute = [j.get("name") for j in root.iter("joint") if j.get("type") == "revolute"]
    assert list(model.joint_names) == revolute == list(dev.JOINT_NAMES)
    fixed = {j.get("name") for j in root.iter("joint") if j.get("type") == "fixed"}
    assert {"z0_base", "z1_spine"} <= fixed  # seated patient: base and spine locked (Sect. 2.7)


def test_drake_kinematics_equal_dh_product(model):
    # Table 2 / eq. (4) evaluated by hand in numpy vs the parsed SDF; the SDF stores 10 significant
    # digits, so poses agree to ~1e-9 m.
    plant, ctx = model.plant, model.new_context()
    for q in random_poses(20):
        plant.SetPositions(ctx, q)
        X = plant.EvalBodyPoseInWorld(ctx, plant.GetBodyByName("hand_link9")).GetAsMatrix4()
        np.testing.assert_allclose(X, dev.forward_kinematics(q)[-1], atol=1e-8)


def test_hand_jacobian_matches_finite_differences(model):
    from pydrake.multibody.tree import JacobianWrtVariable

    from exo_opt.numerics import finite_difference_jacobian

    plant, ctx = model.plant, model.new_context()
    frame = plant.GetBodyByName("hand_link9").body_frame()
    for q in random_poses(5):
        plant.SetPositions(ctx, q)
        J = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, frame, np.zeros(3),
                                                    plant.world_frame(), plant.world_frame())
        J_fd = finite_difference_jacobian(lambda x: dev.forward_kinematics(x)[-1][:3, 3], q, 1e-6)
        # central differences with h = 1e-6 rad on a 0.8 m arm: truncation ~1e-12, round-off ~1e-10
        np.testing.assert_allclose(J, J_fd, atol=1e-7)


def test_straight_forward_arm_equals_hand_computation():
    # Arm horizontal forward (z4 = -90 deg): shoulder torque = g * sum(m_i * horizontal CoM distance),
    # with Table 4 masses and mid-length CoMs; elbow likewise for forearm + hand.
    (lu, mu, _), (lf, mf, _), (lw, mh, _) = (dev.SEGMENTS[k] for k in ("upper_arm", "forearm", "hand"))
    shoulder = G * (mu * lu / 2 + mf * (lu + lf / 2) + mh * (lu + lf + lw / 2))
    elbow = G * (mf * lf / 2 + mh * (lf + lw / 2))
    arm = g9.load(False)
    q = np.zeros(7)
    q[2] = -90 * DEG
    tau = gravity_torques(arm.plant, arm.new_context(), q)[0]
    assert abs(tau[2]) == pytest.approx(shoulder, rel=1e-6)
    assert abs(tau[3]) == pytest.approx(elbow, rel=1e-6)
    # and the paper's statement that this is about 12.5 N·m (Sect. 3) holds for mid-length CoMs
    assert shoulder == pytest.approx(12.5, rel=0.01)


@pytest.mark.parametrize("motion", ["variant1", "variant2", "variant3"])
def test_work_energy_balance(model, motion):
    # Along the trajectory, the joint work ∫ tau·qdot dt equals Δ(KE + PE) at every instant.
    # Trapezoidal quadrature over 2001 samples: error O(h^2) ~ 1e-6 of the ~10 J scale.
    plant, ctx = model.plant, model.new_context()
    traj = motion_trajectory(DESIGN, DESIGN.motion(motion), samples=2001)
    tau = inverse_dynamics(plant, ctx, traj.q, traj.v, traj.a)
    p = np.sum(tau * traj.v, axis=1)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(traj.t))])
    ke, pe = energy(plant, ctx, traj.q, traj.v)
    np.testing.assert_allclose(work, (ke + pe) - (ke[0] + pe[0]), atol=1e-4)


def peaks(motion, exo):
    ts = dev.torques_for_motion(motion, exo=exo, samples=401)
    return ts.by_joint(ts.peak_abs_tau)


def test_variant1_shoulder_peaks_match_paper():
    # Sect. 3: shoulder z4 12.5 N·m without, 21.3 N·m with the exoskeleton. Tolerance 5 %: the paper's
    # figures are read off Fig. 9 to three digits, and the CoM positions and actuator placement are ours
    # (module docstring); we get 12.44 and 21.9 N·m.
    arm, exo = peaks("variant1", False), peaks("variant1", True)
    assert arm["z4_shoulder_flexion"] == pytest.approx(12.5, rel=0.05)
    assert exo["z4_shoulder_flexion"] == pytest.approx(21.3, rel=0.05)


def test_variant1_elbow_peaks_match_paper():
    # Sect. 3: elbow z5 'increased from 3 to 5.3 N·m'. With our mid-length CoMs (assumption 3) the static
    # torque of forearm + hand held horizontal is already 3.61 N·m (test above; Winter's CoM fractions give
    # 3.36, test_variant1_elbow_verdict_names_the_com_cause), and the paper's 3 has one significant digit.
    # The dynamic peak adds 0.3 N·m (we get 3.89 and 6.78 N·m). So the absolute values get a 35 % band
    # (documented in the report as a deviation), and the with/without ratio, which cancels the CoM and
    # dynamics choices, must agree to 5 % (paper 1.77, ours 1.74).
    arm, exo = peaks("variant1", False), peaks("variant1", True)
    assert arm["z5_elbow_flexion"] == pytest.approx(3.0, rel=0.35)
    assert exo["z5_elbow_flexion"] == pytest.approx(5.3, rel=0.35)
    assert exo["z5_elbow_flexion"] / arm["z5_elbow_flexion"] == pytest.approx(5.3 / 3.0, rel=0.05)


def test_variant1_reaches_paper_peak_speed():
    # Sect. 3: 'maximum angular velocity in shoulder and the elbow flexion was about 90 deg/s'
    traj = motion_trajectory(DESIGN, DESIGN.motion("variant1"), samples=401)
    peak = np.max(np.abs(traj.v), axis=0) / DEG
    assert peak[2] == pytest.approx(90.0, rel=1e-3) and peak[3] == pytest.approx(90.0, rel=1e-3)


def test_variant3_shoulder_at_B_matches_paper():
    # Sect. 3, Fig. 11: z4 needs 11.9 N·m at B with the exoskeleton, 5.0 N·m more than the arm alone.
    # Our B posture is chosen from the text (module docstring); tolerance 10 % on the with-exo torque and
    # 20 % on the difference, which depends on where the actuators sit.
    arm = dev.torques_for_motion("variant3", exo=False, samples=101)
    exo = dev.torques_for_motion("variant3", exo=True, samples=101)
    k = dev.JOINT_NAMES.index("z4_shoulder_flexion")
    assert abs(exo.tau[-1, k]) == pytest.approx(11.9, rel=0.10)
    assert abs(exo.tau[-1, k]) - abs(arm.tau[-1, k]) == pytest.approx(5.0, rel=0.20)
    F = dev.forward_kinematics(exo.q[-1])
    hand_centre = (F[7][:3, 3] + F[9][:3, 3]) / 2
    assert hand_centre[2] == pytest.approx(0.2, abs=0.01)  # 'about 0.2 m higher than shoulder'
    assert hand_centre[0] > 0 and hand_centre[1] < 0  # forward (x) and right (-y)


def test_variant2_paper_elbow_figure_is_unreachable():
    # Sect. 3 reports 8.5 N·m at elbow z5 in variant 2's static end pose B. With Table 4 masses, the largest
    # static elbow torque anywhere in the Table 1 range is the horizontal forearm + straight hand (3.6 N·m at
    # mid-length CoMs; 5.86 N·m even with every CoM at its segment's distal end), so that figure cannot come
    # from Table 4: the report says so instead of matching it.
    arm = g9.load(False)
    q = random_poses(400)
    elbow = np.abs(gravity_torques(arm.plant, arm.new_context(), q)[:, 3])
    (lf, mf, _), (lw, mh, _) = dev.SEGMENTS["forearm"], dev.SEGMENTS["hand"]
    bound = G * (mf * lf / 2 + mh * (lf + lw / 2))
    assert elbow.max() <= bound + 1e-9 and bound < 0.5 * 8.5
    assert G * (mf * lf + mh * (lf + lw)) < 8.5  # any CoM within the segments


def test_cosine_profile_is_consistent():
    tr = cosine_profile([0.0, 1.0], [1.2, -0.3], 2.0, 4001)
    np.testing.assert_allclose(tr.q[-1], [1.2, -0.3], atol=1e-12)
    np.testing.assert_allclose(np.max(np.abs(tr.v), axis=0), 2 * np.abs([1.2, -1.3]) / 2.0, rtol=1e-6)
    np.testing.assert_allclose(tr.v[[0, -1]], 0, atol=1e-12)
    np.testing.assert_allclose(tr.a[[0, -1]], 0, atol=1e-12)
    # v and a are the derivatives of q and v (central differences, h = 5e-4 s -> error ~1e-6)
    h = tr.t[1] - tr.t[0]
    np.testing.assert_allclose(np.gradient(tr.q, h, axis=0)[1:-1], tr.v[1:-1], atol=1e-5)
    np.testing.assert_allclose(np.gradient(tr.v, h, axis=0)[1:-1], tr.a[1:-1], atol=1e-5)


def test_velocity_cap_is_refused():
    with pytest.raises(ExoOptError, match="exceeds its 3 rad/s limit"):
        cosine_profile([0.0], [2.0], 1.0, velocity_cap=3.0)  # peak 4 rad/s
    # the design file's [limits] carries Sect. 2.6's 3 rad/s cap to every motion of glowinski9
    with pytest.raises(ExoOptError, match=r"z4 needs 3.142 rad/s .*velocity limit z4=3 rad/s is below it"):
        motion_trajectory(DESIGN, DESIGN.motion("variant1"), duration_s=1.0)  # 90 deg in 1 s: peak 3.14 rad/s


def test_checked_in_sdf_files_match_generator():
    for exo, name in ((True, "glowinski9_exo.sdf"), (False, "glowinski9_arm.sdf")):
        assert dev.SDF_FILES[exo].name == name and dev.SDF_FILES[exo].read_text() == dev.sdf_text(exo=exo)


# ------------------------------------------------------------------ CLI

def test_cli_json_object(cli):
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--json", "--samples", "51")
    assert code == 0, err
    obj = json.loads(out)
    for key in ("model", "motion", "exo", "joints", "t", "q", "v", "a", "tau", "peak_abs_tau", "rms_tau", "sdf"):
        assert key in obj
    assert obj["exo"] is True and obj["joints"] == list(dev.JOINT_NAMES)
    assert np.asarray(obj["tau"]).shape == (51, 7) and len(obj["t"]) == 51
    assert obj["sdf"] == "exo_opt/devices/glowinski9/glowinski9_exo.sdf" and (REPO_ROOT / obj["sdf"]).exists()
    tau = np.asarray(obj["tau"])
    assert obj["peak_abs_tau"]["z4_shoulder_flexion"] == pytest.approx(np.max(np.abs(tau[:, 2])))


def test_cli_no_exo_table(cli):
    code, out, _ = cli("torques", "glowinski9", "--motion", "variant1", "--no-exo")
    assert code == 0 and "z4_shoulder_flexion" in out and "arm alone" in out


def check_refused(result, *needles):
    code, out, err = result
    assert code != 0
    assert "Traceback" not in err and out == ""
    for n in needles:
        assert n in err


def test_cli_refuses_bad_input(cli, tmp_path):
    check_refused(cli("torques", "nosuch", "--motion", "variant1"), "unknown model 'nosuch'")
    check_refused(cli("torques", "glowinski9", "--motion", "variant9"), "unknown motion 'variant9'")
    check_refused(cli("torques", "glowinski9", "--motion", "variant1", "--duration", "0.5"), "velocity limit z4=3 rad/s is below it")
    out_of_range = tmp_path / "m.json"
    out_of_range.write_text(json.dumps({"end_deg": {"z5_elbow_flexion": 170}, "duration_s": 2}))
    # Table 1's elbow range [-10, 145] deg is the model's joint limit
    check_refused(cli("torques", "glowinski9", "--motion-file", out_of_range), "z5_elbow_flexion = 170",
                  "[-10, 145] deg")
    no_duration = tmp_path / "nd.json"
    no_duration.write_text(json.dumps({"end_deg": {"z5_elbow_flexion": 100}}))
    check_refused(cli("torques", "glowinski9", "--motion-file", no_duration), "duration_s", "required")
    malformed = tmp_path / "bad.json"
    malformed.write_text("{not json")
    check_refused(cli("torques", "glowinski9", "--motion-file", malformed), "not valid JSON")
    bad_inertia = tmp_path / "parts.json"
    bad_inertia.write_text(json.dumps({"hand": {"inertia_kg_m2": [0.13e-3, 0.82e-3, 0.20e-3]}}))
    check_refused(cli("torques", "glowinski9", "--motion", "variant1", "--parts-file", bad_inertia),
                  "triangle inequality", "hand")
    negative = tmp_path / "neg.json"
    negative.write_text(json.dumps({"forearm": {"mass_kg": -1}}))
    check_refused(cli("torques", "glowinski9", "--motion", "variant1", "--parts-file", negative), "mass_kg", "of kg in [1e-06, 500]")


def test_part_override_changes_torque_linearly(cli, tmp_path):
    # Doubling the hand mass (statics at B dominate the peak) raises the shoulder peak by g*m*r of the hand.
    parts = tmp_path / "p.json"
    parts.write_text(json.dumps({"hand": {"mass_kg": 0.98}}))
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--no-exo", "--json", "--parts-file", parts)
    assert code == 0, err
    new = json.loads(out)["peak_abs_tau"]["z4_shoulder_flexion"]
    old = peaks("variant1", False)["z4_shoulder_flexion"]
    lu, lf, lw = dev.UPPER_ARM_M, dev.FOREARM_M, dev.HAND_M
    assert new - old == pytest.approx(G * 0.49 * (lu + lf + lw / 2), rel=1e-3)


# ---------------------------------------------------------------- anatomical signs, without the DH table
# The expected positions below come from anatomy, not from DH_TABLE: the model docstring and Table 1 of
# 001_ab6dbec3f0a6a0d3.txt put zero at the arm hanging along the torso, shoulder flexion and abduction
# negative, elbow flexion positive; world x forward, y left, z up; the arm is a right arm (Sect. 3, Fig. 11,
# 'forward-right'), so lateral is -y. Lengths are Table 4's; CoMs at mid-length (assumption 3). Drake
# places the joints and segment bodies; an error in a DH sign, offset or alpha moves a point by ~0.3 m.

L_U, L_F, L_W = (dev.SEGMENTS[s][0] for s in ("upper_arm", "forearm", "hand"))
FORWARD, LEFT, UP = np.eye(3)
DOWN, LATERAL = -UP, -LEFT


def anatomical_points(pose_deg: dict) -> dict:
    """World positions (m), relative to the shoulder (the z4 joint), of the elbow and wrist joints and the
    forearm and hand CoMs, for anatomical angles (deg) of the arm-alone plant; other joints at 0."""
    arm = g9.load(False)
    plant, ctx = arm.plant, arm.new_context()
    q = np.zeros(len(arm.joint_names))
    for joint, deg in pose_deg.items():
        q[arm.joint_index(joint)] = deg * DEG
    plant.SetPositions(ctx, q)

    def joint_at(name):
        return plant.GetJointByName(name).frame_on_child().CalcPoseInWorld(ctx).translation()

    def com_of(body):
        b = plant.GetBodyByName(body)
        return plant.EvalBodyPoseInWorld(ctx, b) @ b.CalcCenterOfMassInBodyFrame(ctx)

    shoulder = joint_at("z4_shoulder_flexion")
    return {"elbow": joint_at("z5_elbow_flexion") - shoulder, "wrist": joint_at("z7_wrist_flexion") - shoulder,
            "forearm CoM": com_of("forearm") - shoulder, "hand CoM": com_of("hand") - shoulder}


def straight_arm(direction):
    return {"elbow": direction * L_U, "wrist": direction * (L_U + L_F), "forearm CoM": direction * (L_U + L_F / 2),
            "hand CoM": direction * (L_U + L_F + L_W / 2)}


@pytest.mark.parametrize("pose, expected", [
    ({}, straight_arm(DOWN)),  # anatomical zero: the arm hangs, hand below the shoulder
    ({"z4_shoulder_flexion": -90.0}, straight_arm(FORWARD)),  # flexion -90: straight forward at shoulder height
    ({"z3_shoulder_abduction": -90.0}, straight_arm(LATERAL)),  # abduction -90: sideways at shoulder height
    ({"z5_elbow_flexion": 90.0}, {"elbow": DOWN * L_U, "wrist": DOWN * L_U + FORWARD * L_F,  # forearm forward
                                   "forearm CoM": DOWN * L_U + FORWARD * L_F / 2,
                                   "hand CoM": DOWN * L_U + FORWARD * (L_F + L_W / 2)}),
], ids=["zero", "flexion-90", "abduction-90", "elbow+90"])
def test_anatomical_signs_in_world_coordinates(pose, expected):
    # exact kinematics: only round-off (~1e-15 m) separates Drake's poses from the anatomy; 1e-9 m
    got = anatomical_points(pose)
    for point, p in expected.items():
        np.testing.assert_allclose(got[point], p, atol=1e-9, err_msg=f"{point} at {pose or 'zero'}")


# ---------------------------------------------------------------- the study's verdicts on the paper's figures

@pytest.fixture(scope="module")
def verdicts():
    from exo_opt.devices.glowinski9 import study

    series = {(m.name, e): dev.torques_for_motion(m.name, exo=e, samples=study.SAMPLES)
              for m in DESIGN.motions for e in (False, True)}
    rows, facts = study.comparisons(series, DESIGN)
    return {(r.labels["motion"], r.labels["axis"], r.quantity, r.labels["case"]): r for r in rows}, facts


def drive_moment(label):
    """m g |offset| of one drive (N·m): its weight's moment when its offset is horizontal (assumption 7)."""
    return G * dev.ACTUATORS[label][1] * abs(dev.ACTUATOR_SITES[label][1])


def test_variant3_differences_at_A_are_the_z8_drive_and_not_agreement(verdicts):
    # Arm hanging: the arm, the exo rods and every drive but z8 lie on the vertical through the flexion axes, so
    # exo - arm at z4 and z5 is the z8 drive's 0.24 kg at 0.065 m (dorsal, horizontal): 0.153 N·m, opposite
    # signs in Table 1's coordinates. The paper's -0.13 / -0.16 cannot be checked by a site the seed never gives.
    rows, facts = verdicts
    z4, z5 = rows[("variant3", "z4", "exo - arm at A", "difference")], rows[("variant3", "z5", "exo - arm at A", "difference")]
    assert z4.ours == pytest.approx(drive_moment("z8"), rel=1e-6)
    assert z5.ours == pytest.approx(-drive_moment("z8"), rel=1e-6)
    assert z5.verdict == Verdict.NOT_REPRODUCIBLE and z4.verdict == Verdict.DEVIATES_EXPLAINED
    for r in (z4, z5):
        assert not r.verdict.agrees and "100 % of ours" in r.reason and "z8" in r.reason and "0.065 m" in r.reason


def test_variant2_z3_at_A_is_the_lateral_drives(verdicts):
    # z3 (abduction, antero-posterior axis) at A: the lateral drives z4, z5, z7 alone (the arm hangs on the axis).
    rows, _ = verdicts
    r = rows[("variant2", "z3", "at A", "with exo")]
    assert r.ours == pytest.approx(sum(drive_moment(k) for k in ("z4", "z5", "z7")), rel=1e-6)
    assert r.verdict == Verdict.DEVIATES_EXPLAINED
    need = abs(dev.ACTUATOR_SITES["z4"][1]) + (r.seed - r.ours) / (G * dev.ACTUATORS["z4"][1])  # moment linear in offset
    assert f"z4 drive at {need:.3f} m" in r.reason and "assumed" in r.reason


def test_variant1_elbow_verdict_names_the_com_cause(verdicts):
    # Forearm + hand horizontal (variant 1's B), Winter's CoM fractions from the proximal joint (forearm 0.430,
    # hand 0.506): g (m_f 0.430 l_f + m_h (l_f + 0.506 l_w)) = 3.36 N·m, inside the paper's one-digit 3.
    from exo_opt.anthropometry import WINTER_COM_FRACTION as W

    rows, facts = verdicts
    (lf, mf, _), (lw, mh, _) = dev.SEGMENTS["forearm"], dev.SEGMENTS["hand"]
    winter = G * (mf * W["forearm"] * lf + mh * (lf + W["hand"] * lw))
    assert facts.static_elbow_winter_Nm == pytest.approx(winter, rel=1e-6) and abs(winter - 3.0) <= 0.5
    assert facts.static_elbow_bound_Nm == pytest.approx(G * (mf * lf + mh * (lf + lw)), rel=1e-6)
    r = rows[("variant1", "z5", "peak", "arm alone")]
    assert r.verdict == Verdict.DEVIATES_EXPLAINED
    assert f"{winter:.2f} N·m at B" in r.reason and "admits" in r.reason and "Winter" in r.reason


def test_no_figure_our_drive_sites_carry_counts_as_agreement(verdicts):
    from exo_opt.devices.glowinski9.study import SITE_SHARE

    rows, facts = verdicts
    carried = [r for (m, a, q, case), r in rows.items() if case != "arm alone"
               and facts.sites[(m, a, q, None if case == "difference" else True)].share(r.ours) >= SITE_SHARE]
    assert len(carried) >= 3 and not any(r.verdict.agrees for r in carried)


def test_drive_site_words_match_the_model():
    # The reports quote ACTUATOR_SITE_WORDS; in the anatomical position (palm forward, so dorsal = backward) each
    # drive's CoM must sit in the direction its words say, |offset| from its joint (exact kinematics: 1e-9 m).
    said = {"z2": UP, "z3": FORWARD, "z4": LATERAL, "z5": LATERAL, "z6": DOWN, "z7": LATERAL, "z8": -FORWARD}
    words = {"z2": "above", "z3": "in front", "z4": "lateral", "z5": "lateral", "z6": "distal", "z7": "lateral",
             "z8": "dorsal"}
    exo = g9.load(True)
    plant, ctx = exo.plant, exo.new_context()
    plant.SetPositions(ctx, np.zeros(len(exo.joint_names)))
    for label, direction in said.items():
        assert words[label] in dev.ACTUATOR_SITE_WORDS[label]
        joint = plant.GetJointByName(dev.JOINT_OF_AXIS[label]).frame_on_child().CalcPoseInWorld(ctx).translation()
        b = plant.GetBodyByName(f"actuator_{label}")
        com = plant.EvalBodyPoseInWorld(ctx, b) @ b.CalcCenterOfMassInBodyFrame(ctx)
        np.testing.assert_allclose(com - joint, direction * abs(dev.ACTUATOR_SITES[label][1]), atol=1e-9, err_msg=label)
