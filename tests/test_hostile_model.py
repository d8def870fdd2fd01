"""Hostile model files and design-file model entries (review of the model/design path).

Each case ends in one clear line (exit 2, no traceback, no Drake C++ text) or, where the input is valid,
in a finite answer that a physics property checks. Cases: far and non-finite frame poses, swapped and
NaN joint limits, welds that close a loop, design check running the checks `torques` runs, unresolved
meshes, --duration for a motion file without duration_s, part masses (tiny; heavy and far from the frame),
empty and folder model names.
"""

from __future__ import annotations

import json
import logging
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from exo_opt.errors import ExoOptError

REPO = Path(__file__).resolve().parents[1]
PLANAR = REPO / "examples" / "planar_arm"
GLOWINSKI = REPO / "exo_opt" / "devices" / "glowinski9"
TRUNK_POSE = '<pose relative_to="torso">0 0 0 1.570796327 0 0</pose>'  # the trunk link of glowinski9_exo.sdf


def refused(code, out, err, *needles):
    """Exit 2, nothing on stdout, one line on stderr, no traceback or Drake text, every needle in it."""
    assert code == 2, (code, out, err)
    assert out == "" and "Traceback" not in err and "Failure at" not in err and "ERROR:drake" not in err, err
    assert len(err.strip().splitlines()) == 1, err
    for needle in needles:
        assert needle in err, (needle, err)


def planar_copy(tmp_path: Path, urdf_change=None, toml_change=None) -> Path:
    """examples/planar_arm in tmp_path with text replacements (old, new) — or a list of them — in the URDF and/or
    the design file."""
    texts = {"urdf": (PLANAR / "planar_arm.urdf").read_text(), "toml": (PLANAR / "planar_arm.toml").read_text()}
    for kind, change in (("urdf", urdf_change), ("toml", toml_change)):
        for old, new in ([change] if isinstance(change, tuple) else change or []):
            assert old in texts[kind], old
            texts[kind] = texts[kind].replace(old, new)
    for kind, text in texts.items():
        (tmp_path / f"planar_arm.{kind}").write_text(text)
    return tmp_path / "planar_arm.toml"


def glowinski_copy(tmp_path: Path, sdf_change=None, toml_change=None) -> Path:
    """glowinski9's design file and SDF files in tmp_path, with one text replacement in the exo SDF / design."""
    for name in ("glowinski9.toml", "glowinski9_exo.sdf", "glowinski9_arm.sdf"):
        shutil.copy(GLOWINSKI / name, tmp_path / name)
    for change, name in ((sdf_change, "glowinski9_exo.sdf"), (toml_change, "glowinski9.toml")):
        if change:
            f = tmp_path / name
            text = f.read_text()
            assert change[0] in text, change[0]
            f.write_text(text.replace(*change, 1))
    return tmp_path / "glowinski9.toml"


# ----------------------------------------------------------------------------- 1. frame poses are bounded


@pytest.mark.parametrize("x", ["1e300", "1e12", "1e3", "10.5", "-11"])
@pytest.mark.parametrize("command", ["torques", "design"])
def test_far_link_pose_is_refused(cli, tmp_path, x, command):
    # 1e300 exited 0 with null torques (design check: ~1e297 N·m); 1e12 gave silently wrong torques
    design = glowinski_copy(tmp_path, (TRUNK_POSE, TRUNK_POSE.replace(">0 0 0", f">{x} 0 0")))
    args = ("torques", design, "--motion", "variant1") if command == "torques" else ("design", "check", design)
    refused(*cli(*args), "joint 'z0_base'", "trunk", "within 10 m", "units")


def test_link_pose_within_the_bound_moves_the_arm_without_changing_its_torques(cli, tmp_path):
    # a uniform gravity field: translating the whole welded arm 9 m leaves every joint torque unchanged
    results = []
    for sub, x in (("near", "0"), ("far", "9")):
        (tmp_path / sub).mkdir()
        design = glowinski_copy(tmp_path / sub, (TRUNK_POSE, TRUNK_POSE.replace(">0 0 0", f">{x} 0 0")))
        code, out, err = cli("torques", design, "--motion", "variant1", "--json")
        assert code == 0, err
        results.append(np.array(json.loads(out)["tau"]))
    # rounding of a 9 m lever: 1e-12 relative of the largest torque (about 10 N·m) is far below 1e-9 N·m
    np.testing.assert_allclose(results[1], results[0], rtol=0, atol=1e-9)


@pytest.mark.parametrize("origin", ['xyz="1e12 0 0"', 'xyz="300 0 0"', 'xyz="0 0 -1e300"'])
def test_far_joint_origin_in_a_urdf_is_refused(cli, tmp_path, origin):
    design = planar_copy(tmp_path, ('<origin xyz="0.3 0 0"/>', f"<origin {origin}/>"))
    refused(*cli("torques", design, "--motion", "raise"), "joint 'elbow'", "upper_link", "within 10 m")


def test_non_finite_torques_are_refused(tmp_path):
    # the last guard of the pipeline: a NaN mass set in the Context reaches no output
    from exo_opt.design import load_design
    from exo_opt.pipeline import check_finite_torques, static_torques

    design = load_design(PLANAR / "planar_arm.toml")
    plant = design.plant()
    context = plant.new_context()
    plant.body("lower_link").SetMass(context, float("nan"))
    with pytest.raises(ExoOptError, match="torque at joint shoulder is not a finite number"):
        static_torques(design, plant.default_q[None, :], context=context)
    with pytest.raises(ExoOptError, match="joint elbow"):
        check_finite_torques(("shoulder", "elbow"), np.array([[1.0, np.inf]]), "motion m")


# ----------------------------------------------------------------------------- 2. joint limits


@pytest.mark.parametrize("limit,needles", [
    ('lower="2.0944" upper="-1.5708"', ["joint 'shoulder'", "lower limit 2.094 rad above upper -1.571 rad"]),
    ('lower="nan" upper="2.0944"', ["joint 'shoulder'", "lower limit nan is not finite"]),
    ('lower="-1.5708" upper="NaN"', ["joint 'shoulder'", "upper limit nan is not finite"]),
    ('lower="inf" upper="inf"', ["joint 'shoulder'", "leave no position"]),
])
def test_bad_urdf_joint_limits_are_refused(cli, tmp_path, limit, needles):
    # Drake ends the process from C++ on these ("Failure at ... joint.h:159", exit 1)
    design = planar_copy(tmp_path, ('lower="-1.5708" upper="2.0944"', limit))
    refused(*cli("torques", design, "--motion", "raise"), *needles)


@pytest.mark.parametrize("limit,needle", [
    ("<lower>nan</lower><upper>2.530727415</upper>", "lower limit nan is not finite"),
    ("<lower>2.530727415</lower><upper>-0.1745329252</upper>", "lower limit 2.531 rad above upper -0.1745 rad"),
])
def test_bad_sdf_joint_limits_are_refused(cli, tmp_path, limit, needle):
    design = glowinski_copy(tmp_path, ("<lower>-0.1745329252</lower><upper>2.530727415</upper>", limit))
    refused(*cli("design", "check", design), "joint 'z5_elbow_flexion'", needle)


def test_non_finite_sdf_pose_is_one_line_without_drake_log_text(cli, tmp_path, caplog):
    # SDFormat's C++ errors came as extra "ERROR:drake:SDFormat Error [Param.cc:1289] ..." lines on stderr
    design = glowinski_copy(tmp_path, (TRUNK_POSE, TRUNK_POSE.replace(">0 0 0", ">nan 0 0")))
    refused(*cli("torques", design, "--motion", "variant1"), "could not be parsed", "<pose>")
    assert not [r for r in caplog.records if r.name == "drake" and r.levelno >= logging.ERROR]


# ----------------------------------------------------------------------------- 3. welds that close a loop


@pytest.mark.parametrize("weld,needles", [
    ('["base_link", "lower_link"]', ["weld 'lower_link'", "'base_link', an earlier weld entry", "loop"]),
    ('["base_link", "upper_link"]', ["weld 'upper_link'", "'base_link', an earlier weld entry", "loop"]),
    # issue 26: welding lower_link first re-roots the tree at it (the elbow's child), refused before the loop
    ('["lower_link", "base_link"]', ["weld 'lower_link'", "child of joint 'elbow'", "re-root"]),
])
def test_weld_of_a_connected_body_is_refused(cli, tmp_path, weld, needles):
    # was a RuntimeError traceback ("bodies and joints form one or more loops")
    design = planar_copy(tmp_path, toml_change=('weld = ["base_link"]', f"weld = {weld}"))
    refused(*cli("torques", design, "--motion", "raise"), "[model]", *needles)


def test_weld_of_a_body_the_model_file_grounds_is_refused(cli, tmp_path):
    design = glowinski_copy(tmp_path, toml_change=('file_without_exo = "glowinski9_arm.sdf"\n',
                                                   'file_without_exo = "glowinski9_arm.sdf"\nweld = ["trunk"]\n'))
    refused(*cli("design", "check", design), "weld 'trunk'", "model file's own joints already join it to the world")


# ----------------------------------------------------------------------------- 4. design check = torques' checks


@pytest.mark.parametrize("command", [("design", "check", "{d}"), ("torques", "{d}", "--motion", "raise")])
def test_default_position_outside_the_limits_is_refused_in_design_units(cli, tmp_path, command):
    # design check passed this design; torques refused it with rad limits and no unit
    design = planar_copy(tmp_path, ('<limit lower="0" upper="2.618"', '<limit lower="0.5" upper="2.618"'),
                         [("start_deg = { shoulder = -90, elbow = 0 }", "start_deg = { shoulder = -90 }"),
                          ("end_deg = { shoulder = 20, elbow = 10 }", "end_deg = { shoulder = 20, elbow = 40 }")])
    args = [a.format(d=design) for a in command]
    refused(*cli(*args), "motion raise", "elbow at 0 deg", "its default position",
            "outside its limits [28.65, 150] deg", "start_deg")


def test_design_check_refuses_a_motion_torques_refuses(cli, tmp_path):
    # without the elbow's actuator the motion needs torque at a passive joint: torques refused it, design check
    # passed it
    design = planar_copy(tmp_path, toml_change=(
        '[[actuators]]\njoint = "elbow"                # site defaults to the joint\'s parent (upper_link), offset '
        'to the joint origin\nmass_kg = 0.4\n', ""))
    for args in (("torques", design, "--motion", "raise"), ("design", "check", design)):
        refused(*cli(*args), "motion raise", "passive joint elbow")


def test_design_check_times_every_motion(cli):
    code, out, err = cli("design", "check", PLANAR / "planar_arm.toml", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert set(s["motions_checked"]) == {"raise", "reach"} and s["warnings"] == []
    assert s["motions_checked"]["raise"]["duration_s"] == pytest.approx(1.5, abs=1e-12)
    code, out_t, _ = cli("torques", PLANAR / "planar_arm.toml", "--motion", "reach", "--json")
    assert code == 0
    # the same timing law on the same design: the same toppra duration and peaks as `torques`
    assert s["motions_checked"]["reach"]["peak_abs_tau_Nm"] == json.loads(out_t)["peak_abs_tau"]


@pytest.mark.parametrize("mesh,needle", [
    ('<mesh filename="package://nope/x.obj"/>', "unknown package 'nope'"),
    ('<mesh filename="meshes/missing.obj"/>', "no file"),
    ('<mesh filename="file:///nonexistent/x.obj"/>', "does not exist"),
])
def test_design_check_warns_of_unresolved_meshes(cli, tmp_path, mesh, needle):
    design = planar_copy(tmp_path, ('<link name="base_link"/>',
                                    f'<link name="base_link"><visual><geometry>{mesh}</geometry></visual></link>'))
    code, out, err = cli("design", "check", design)
    assert code == 0 and "warning" in err and "cannot be resolved" in err and needle in err, err
    assert "animate" in err and "[model] packages" in err
    code, out, err = cli("design", "check", design, "--json")
    assert code == 0 and needle in json.loads(out)["warnings"][0]


def test_resolvable_mesh_gives_no_warning(cli, tmp_path):
    design = planar_copy(tmp_path, ('<link name="base_link"/>',
                                    '<link name="base_link"><visual><geometry><mesh filename="m/box.obj"/>'
                                    '</geometry></visual></link>'))
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "box.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    code, out, err = cli("design", "check", design)
    assert code == 0 and "warning" not in err, err


# ----------------------------------------------------------------------------- 5. --duration for a motion file


def test_duration_fills_a_motion_file_without_duration_s(cli, tmp_path):
    f = tmp_path / "m.json"
    f.write_text('{"end_deg": {"z4_shoulder_flexion": 30}}')
    code, out, err = cli("torques", "glowinski9", "--motion-file", f, "--duration", "2", "--json")
    assert code == 0, err
    assert json.loads(out)["timing"]["duration_s"] == pytest.approx(2.0, abs=1e-12)
    refused(*cli("torques", "glowinski9", "--motion-file", f), "duration_s", "is required", "--duration",
            "add duration_s")


# ----------------------------------------------------------------------------- 6. parts files


def test_heavy_part_far_from_its_frame_is_accepted_and_linear_in_mass(cli, tmp_path):
    # 500 kg at 0.9 m (both at their bounds) was refused as "not a physically valid rigid body": Drake's check
    # shifts the inertia to the CoM and rounds a thin plate's Ixx + Iyy = Izz just past the triangle inequality
    tau = {}
    for m in (1.0, 250.0, 500.0):
        f = tmp_path / f"parts{m:g}.json"
        f.write_text(json.dumps({"forearm": {"mass_kg": m, "com_m": [0.9, 0, 0]}}))
        code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--parts-file", f, "--json")
        assert code == 0, err
        tau[m] = np.array(json.loads(out)["tau"])
    # inverse dynamics is linear in a body's mass at fixed CoM and central inertia: equal steps, equal changes
    # (rounding: 1e-12 relative of ~3e3 N·m)
    np.testing.assert_allclose(tau[500.0] - tau[250.0], (tau[250.0] - tau[1.0]) * 250 / 249, rtol=0, atol=1e-7)
    assert np.max(np.abs(tau[500.0])) > 100 * np.max(np.abs(tau[1.0]))  # the heavy part is carried


@pytest.mark.parametrize("mass", [1e-300, 1e-7, 0.0, -1.0])
def test_part_mass_below_a_milligram_is_refused(cli, tmp_path, mass):
    f = tmp_path / "parts.json"
    f.write_text(json.dumps({"forearm": {"mass_kg": mass}}))
    refused(*cli("torques", "glowinski9", "--motion", "variant1", "--parts-file", f), "part 'forearm' mass_kg",
            "out of range: give a finite number of kg in [1e-06, 500]")


def test_rigid_body_problem_accepts_rounding_and_names_a_real_violation():
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia, UnitInertia

    from exo_opt.model import rigid_body_problem

    plate = RotationalInertia(0.0015, 0.00163, 0.00313)  # Ixx + Iyy = Izz: on the boundary, valid
    far = SpatialInertia.MakeFromCentralInertia(500.0, [0.9, 0.0, 0.0], plate)
    assert not far.IsPhysicallyValid()  # Drake's rounding (if Drake fixes it, this test says so)
    assert rigid_body_problem(far) is None
    m = 500.0  # central moments 0.0015, 0.00163, 0.0034 kg·m² break the triangle inequality by 0.27 g·m²
    bad = SpatialInertia(m, [0.9, 0.0, 0.0], UnitInertia(0.0015 / m, (0.00163 + 405) / m, (0.0034 + 405) / m),
                         skip_validity_check=True)
    assert re.search("triangle inequality", rigid_body_problem(bad) or "")


# ----------------------------------------------------------------------------- 7. empty and folder names


@pytest.mark.parametrize("name", ["", "   "])
def test_empty_model_name_is_refused(cli, name):
    refused(*cli("torques", name, "--motion", "raise"), "the name is empty", "glowinski9")


def test_folder_as_model_or_model_file_says_folder(cli, tmp_path):
    refused(*cli("torques", tmp_path, "--motion", "raise"), "is a folder")
    (tmp_path / "sub").mkdir()
    design = planar_copy(tmp_path, toml_change=('file = "planar_arm.urdf"', 'file = "sub"'))
    refused(*cli("torques", design, "--motion", "raise"), "[model].file", "'sub' is a folder")
    folder_toml = tmp_path / "d.toml"
    folder_toml.mkdir()
    refused(*cli("torques", folder_toml, "--motion", "raise"), "is a folder")
