"""3-D playback engine (exo_opt.playback) and `exo-opt animate`, without a browser.

The HTML is decoded (its Meshcat commands are msgpack in data: URLs) and its animation is
checked against the motion: one frame per sample, and the recorded body poses equal the DH
forward kinematics of glowinski9 (eq. (4), 001_ab6dbec3f0a6a0d3.txt) and the closed form of a
two-link URDF. Tolerances: 1e-9 m, the recorder stores doubles; poses are computed by Drake and
by the oracle in different orders, so agreement to round-off (~1e-15 m) is expected.
"""

import base64
import re

import msgpack
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt import playback as pb
from exo_opt.devices.glowinski9 import model as dev
from exo_opt.errors import ExoOptError
from exo_opt.files import write_text_atomic
from exo_opt.paths import REPO_ROOT
from exo_opt.pipeline import motion_trajectory

EXO_SDF = dev.SDF_FILES[True]
ROOT = f"{pb.MESHCAT_ROOT}/glowinski9_exo"
PLANAR = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"


def meshcat_commands(page: str) -> list[dict]:
    """The Meshcat commands embedded in a StaticHtml page, decoded."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]*)"\)', page)
    return [msgpack.unpackb(base64.b64decode(b), raw=False, strict_map_key=False) for b in blobs]


def animation(page: str) -> tuple[dict, dict]:
    """(options, {path: {track name: [(frame, value)]}}) of the page's one animation."""
    (anim,) = [c for c in meshcat_commands(page) if c["type"] == "set_animation"]
    tracks = {a["path"]: {tr["name"]: [(k["time"], k["value"]) for k in tr["keys"]] for tr in a["clip"]["tracks"]}
              for a in anim["animations"]}
    (fps,) = {a["clip"]["fps"] for a in anim["animations"]}  # one frame rate for every path
    return {**anim["options"], "fps": fps}, tracks


@pytest.fixture(scope="module")
def variant1():
    return motion_trajectory(dev.design(), dev.design().motion("variant1"))


@pytest.fixture(scope="module")
def variant1_page(variant1):
    assert dev.design().plant().joint_names == dev.JOINT_NAMES  # q's columns
    return pb.playback_html(EXO_SDF, (), dev.JOINT_NAMES, variant1.t, variant1.q, pb.design_markers(dev.design()))


def test_animation_has_one_frame_per_sample_and_every_moving_body(variant1, variant1_page):
    options, tracks = animation(variant1_page)
    assert options["fps"] == pytest.approx(100.0)  # 201 samples over 2 s
    assert options["play"] and options["repetitions"] == 1 and options["clampWhenFinished"]  # once, then hold
    # the SDF's own visual geometry: the human segments, the exoskeleton rods and the drives on their bodies
    moving = ["upper_arm", "forearm", "hand", "upper_arm_exo", "forearm_exo", "hand_exo"] + \
        [f"actuator_z{k}" for k in range(2, 9)]
    assert {f"{ROOT}/{b}" for b in moving} <= set(tracks)
    for path, t in tracks.items():
        assert [f for f, _ in t[".position"]] == list(range(len(variant1.t))), path
        assert [f for f, _ in t[".quaternion"]] == list(range(len(variant1.t))), path


def test_recorded_poses_equal_dh_forward_kinematics(variant1, variant1_page):
    _, tracks = animation(variant1_page)
    for k in (0, 57, 100, 200):
        frames = dev.forward_kinematics(variant1.q[k])
        # elbow, wrist, hand tip: DH frames 5, 7, 9, where the segments welded to bodies LINKS[5], [7], [9] sit
        for i, body in ((5, "upper_arm"), (7, "forearm"), (9, "hand")):
            recorded = dict(tracks[f"{ROOT}/{body}"][".position"])[k]
            np.testing.assert_allclose(recorded, frames[i][:3, 3], atol=1e-9)


def test_generated_geometry_is_sized_from_the_model(variant1):
    page = pb.playback_html(EXO_SDF, (), dev.JOINT_NAMES, variant1.t, variant1.q, pb.design_markers(dev.design()),
                            visuals="generated")  # the SDF's own visuals dropped: links, joints, drive markers
    objects = {c["path"].rsplit("/", 1)[-1]: c["object"]["geometries"][0]
               for c in meshcat_commands(page) if c["type"] == "set_object" and c["path"].startswith(ROOT)}
    links = sorted(g["height"] for n, g in objects.items() if n.startswith("exo_opt_link_"))
    # Table 2 segment lengths: hand l_w, forearm l_f, upper arm l_u (DH a / d of the moving joints)
    np.testing.assert_allclose(links, sorted([dev.HAND_M, dev.FOREARM_M, dev.UPPER_ARM_M]), rtol=1e-12)
    r_link = pb.DRAW_LINK_RADIUS_FRACTION * dev.UPPER_ARM_M
    assert {n for n in objects if n.startswith("exo_opt_joint_")} == {f"exo_opt_joint_{j}" for j in dev.JOINT_NAMES}
    for name, (_, mass, (axial, _, _)) in dev.ACTUATORS.items():  # Table 4: a solid cylinder's radius, as long as wide
        g = objects[f"exo_opt_drive_{name}"]
        assert g["radiusTop"] == pytest.approx(np.sqrt(2 * axial / mass), rel=1e-9)
        assert g["height"] == pytest.approx(2 * g["radiusTop"], rel=1e-12)
    assert all(objects[f"exo_opt_link_{i}"]["radius"] == pytest.approx(r_link) for i in range(3))


def test_mass_spheres_are_sized_to_the_drawing_by_the_cube_root_of_the_mass():
    """COM_RADIUS_FACTOR x the link radius for the heaviest body, (m / m_max)^(1/3) of it for the others: sized to
    the links, so they never swallow the chain (the water spheres of exo-opt 0.1 were 16 cm across for 2 kg)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(EXO_SDF))
    assert pb.count_visual_geometries(plant) == 0  # no SceneGraph: the parser registers no geometry
    spheres = {v.body.name(): v.shape.radius() for v in pb.generated_visuals(plant, pb.design_markers(dev.design()))
               if v.name == "exo_opt_com"}
    masses = {n: m for n, (_, m, _) in {**dev.SEGMENTS, **dev.EXO_LINKS}.items()}  # Table 4
    assert set(spheres) == set(masses)  # actuators are drawn by their drive markers instead
    r_link = pb.model_link_radius_m(plant)
    heaviest = max(plant.get_body(pb._body_index(i)).default_mass() for i in range(1, plant.num_bodies()))
    for body, r in spheres.items():
        assert r == pytest.approx(pb.COM_RADIUS_FACTOR * r_link * (masses[body] / heaviest) ** (1 / 3), rel=1e-12)
        assert r <= pb.COM_RADIUS_FACTOR * r_link * (1 + 1e-12)


def test_page_needs_no_network():
    page = pb.playback_html(EXO_SDF, (), ["z4_shoulder_flexion"], [0.0, 1.0], [[0.0], [-1.0]])
    tags = html_tags(page)
    assert {tag for tag, _ in tags} <= {"html", "head", "meta", "title", "body", "div", "b", "br", "span", "script", "style",
                                        "details", "summary"}
    assert not [a for tag, attrs in tags for a, _ in attrs if a in ("src", "href")]  # every script inline
    literal_fetches = re.findall(r'fetch\("([^"]{0,12})', page)
    assert literal_fetches and all(f.startswith("data:") for f in literal_fetches)  # the scene is inline


def html_tags(page: str) -> list[tuple[str, list]]:
    """(tag, attributes) of every start tag; script and style bodies are text, not tags."""
    from html.parser import HTMLParser

    tags = []

    class Collect(HTMLParser):
        def handle_starttag(self, tag, attrs):
            tags.append((tag, attrs))

    Collect().feed(page)
    return tags


def two_link_urdf(tmp_path, l1=0.3, l2=0.25):
    text = f"""<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="link1"><inertial><origin xyz="0 0 {-l1 / 2}"/><mass value="1.0"/>
    <inertia ixx="0.008" iyy="0.008" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="link2"><inertial><origin xyz="0 0 {-l2 / 2}"/><mass value="0.5"/>
    <inertia ixx="0.003" iyy="0.003" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 {-l1}"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""
    path = tmp_path / "two_link.urdf"
    path.write_text(text)
    return path


def test_urdf_with_weld_and_a_spring_line(tmp_path):
    l1, l2, d = 0.3, 0.25, 0.1
    urdf = two_link_urdf(tmp_path, l1, l2)
    t = np.linspace(0.0, 1.0, 21)
    q = np.column_stack([0.8 * t, -1.2 * t**2])
    spring = pb.LineMarker("spring", "base", (d, 0.0, 0.0), "link2", (0.0, 0.0, -l2))
    out = pb.write_playback_html(urdf, [("world", "base")], ["shoulder", "elbow"], t, q, tmp_path / "p.html", [spring])
    options, tracks = animation(out.read_text())
    assert options["fps"] == pytest.approx(20.0)
    for k in (0, 10, 20):
        s1, c1 = np.sin(q[k, 0]), np.cos(q[k, 0])
        s12, c12 = np.sin(q[k].sum()), np.cos(q[k].sum())
        elbow = np.array([-l1 * s1, 0.0, -l1 * c1])  # R_y(q1) (0, 0, -l1)
        tip = elbow + np.array([-l2 * s12, 0.0, -l2 * c12])
        np.testing.assert_allclose(dict(tracks[f"{pb.MESHCAT_ROOT}/two_link/link2"][".position"])[k], elbow, atol=1e-9)
        anchor = np.array([d, 0.0, 0.0])
        np.testing.assert_allclose(dict(tracks[f"{pb.MARKER_ROOT}/spring"][".position"])[k], (anchor + tip) / 2, atol=1e-9)
        scale = dict(tracks[f"{pb.MARKER_ROOT}/spring/bar"][".scale"])[k]
        np.testing.assert_allclose(scale, [1.0, 1.0, np.linalg.norm(tip - anchor)], atol=1e-9)


def test_leaf_link_is_drawn_to_its_centre_of_mass(tmp_path):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(two_link_urdf(tmp_path, 0.3, 0.25)))
    links = {v.body.name(): v.shape.length() for v in pb.generated_visuals(plant) if v.name.startswith("exo_opt_link_")}
    assert links == {"link1": pytest.approx(0.3), "link2": pytest.approx(0.125)}  # joint->joint, joint->CoM
    assert pb.model_link_radius_m(plant) == pytest.approx(pb.DRAW_LINK_RADIUS_FRACTION * 0.3)


def test_uniform_samples_are_frames_and_others_are_resampled_with_both_ends():
    t = np.linspace(0.0, 2.0, 201)
    q = np.column_stack([t, t**2])
    fps, frames = pb.animation_frames(t, q)
    assert fps == pytest.approx(100.0) and np.array_equal(frames, q)
    t_fast = np.linspace(0.0, 1.0, 1001)  # 1000 samples/s > MAX_SAMPLE_FPS: resampled at 60 frames/s
    fps, frames = pb.animation_frames(t_fast, t_fast[:, None])
    assert fps == pytest.approx(60.0) and len(frames) == 61
    np.testing.assert_allclose(frames[:, 0], np.linspace(0.0, 1.0, 61), atol=1e-12)
    fps, frames = pb.animation_frames(np.array([0.5]), np.array([[1.0, 2.0]]))
    assert len(frames) == 1 and np.array_equal(frames, [[1.0, 2.0]])


def test_too_many_frames_are_refused_and_dense_samples_resampled():
    t = np.linspace(0.0, 1000.0, 100_001)  # uniform at 100 samples/s: 100 001 frames > MAX_FRAMES
    with pytest.raises(ExoOptError, match="frames"):
        pb.animation_frames(t, np.zeros((t.size, 1)))
    t = np.linspace(0.0, 2.0, 1_000_001)  # 500 000 samples/s: resampled at 60 frames/s
    fps, frames = pb.animation_frames(t, np.sin(t)[:, None])
    assert len(frames) == 121 and frames[-1, 0] == np.sin(2.0)


def test_a_model_with_its_own_visuals_gets_generated_ones_only_when_asked():
    bones = REPO_ROOT / "exo_opt" / "devices" / "bones" / "bones.sdf"
    t, q = [0.0, 1.0], [[0.0], [0.5]]

    def generated(page):
        return [c["path"] for c in meshcat_commands(page) if c["type"] == "set_object" and "/exo_opt_" in c["path"]]

    def own(page):
        return [c["path"] for c in meshcat_commands(page) if c["type"] == "set_object" and c["path"].endswith("_visual")]

    assert generated(pb.playback_html(bones, (), ["elbow"], t, q)) == []
    for mode in ("both", "always"):  # "always": the 0.1 name of "both"
        page = pb.playback_html(bones, (), ["elbow"], t, q, visuals=mode)
        assert any("exo_opt_link_" in p for p in generated(page)) and own(page)
    for mode in ("model", "never"):
        page = pb.playback_html(EXO_SDF, (), ["z5_elbow_flexion"], t, q, visuals=mode)
        assert generated(page) == [] and own(page)
    page = pb.playback_html(EXO_SDF, (), ["z5_elbow_flexion"], t, q, visuals="generated")
    assert generated(page) and not own(page)
    assert own(pb.playback_html(EXO_SDF, (), ["z5_elbow_flexion"], t, q, visuals="none")) == []


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(1e-3, 1.0), min_size=1, max_size=30), st.integers(0, 2**31 - 1))
def test_resampling_keeps_the_ends_and_stays_within_the_samples(steps, seed):
    t = np.concatenate([[0.0], np.cumsum(steps)])
    q = np.random.default_rng(seed).normal(size=(t.size, 2))
    fps, frames = pb.animation_frames(t, q, frames_per_second=30.0)
    duration = t[-1] - t[0]
    assert len(frames) == max(1, int(np.ceil(duration * 30.0 - 1e-9))) + 1
    assert fps >= 30.0 - 1e-9 and (len(frames) - 1) / fps == pytest.approx(duration)
    np.testing.assert_allclose(frames[[0, -1]], q[[0, -1]], atol=1e-12)
    assert np.all(frames >= q.min(axis=0) - 1e-12) and np.all(frames <= q.max(axis=0) + 1e-12)


@pytest.mark.parametrize("joints, t, q, message", [
    (["z4_shoulder_flexion"], [0.0, 1.0], [[0.0], [np.nan]], "finite"),
    (["z4_shoulder_flexion"], [0.0, np.inf], [[0.0], [1.0]], "finite"),
    (["z4_shoulder_flexion"], [0.0, 0.0], [[0.0], [1.0]], "increase"),
    (["z4_shoulder_flexion"], [1.0, 0.0], [[0.0], [1.0]], "increase"),
    (["z4_shoulder_flexion"], [0.0, 1.0], [[0.0, 1.0], [1.0, 1.0]], "shape"),
    (["z4_shoulder_flexion", "z4_shoulder_flexion"], [0.0], [[0.0, 0.0]], "repeat"),
    (["nope"], [0.0, 1.0], [[0.0], [1.0]], "1-DOF joints"),
    (["z1_spine"], [0.0, 1.0], [[0.0], [1.0]], "1-DOF joints"),
    (["z4_shoulder_flexion"], [], [], "at least one"),
])
def test_bad_trajectories_are_refused_and_nothing_is_written(tmp_path, joints, t, q, message):
    out = tmp_path / "x.html"
    with pytest.raises(ExoOptError, match=message):
        pb.write_playback_html(EXO_SDF, (), joints, t, q, out)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kwargs, message", [
    ({"markers": [pb.DriveMarker("d", "no_body", (0, 0, 0), (0, 0, 1), 0.02, 0.05)]}, "no body 'no_body'"),
    ({"markers": [pb.DriveMarker("d", "hand", (0, 0, 0), (0, 0, 0), 0.02, 0.05)]}, "axis"),
    ({"markers": [pb.DriveMarker("d", "hand", (0, 0, 0), (0, 0, 1), -0.02, 0.05)]}, "radius"),
    ({"markers": [pb.SphereMarker("s", "hand", (0, np.nan, 0), 0.02)]}, "finite"),
    ({"markers": [pb.SphereMarker("s", "hand", (0, 0, 0), 0.02)] * 2}, "unique"),
    ({"markers": [pb.LineMarker("l", "hand", (0, 0, 0), "torso", (0, 0), None)]}, "3 finite"),
    ({"visuals": "sometimes"}, "auto, model, generated, both, none"),
    ({"weld": [("world", "no_frame")]}, "no frame 'no_frame'"),
    ({"weld": [("world", "torso", np.eye(3))]}, "4x4"),
    ({"frames_per_second": 0.0}, "frames per second: 0.0 is out of range: give a finite number > 0"),
    ({"view_direction": (0, 0, 0)}, "view direction"),
])
def test_bad_options_are_refused(tmp_path, kwargs, message):
    args = {"weld": (), "markers": (), **kwargs}
    weld, markers = args.pop("weld"), args.pop("markers")
    t = np.array([0.0, 0.3, 1.0])  # non-uniform: frames_per_second is used
    with pytest.raises(ExoOptError, match=message):
        pb.write_playback_html(EXO_SDF, weld, ["z4_shoulder_flexion"], t, np.zeros((3, 1)), tmp_path / "x.html",
                               markers, **args)
    assert list(tmp_path.iterdir()) == []


def test_missing_model_file_and_bad_output_paths(tmp_path):
    one = (["z4_shoulder_flexion"], [0.0], [[0.0]])
    with pytest.raises(ExoOptError, match="does not exist"):
        pb.write_playback_html(tmp_path / "none.sdf", (), *one, tmp_path / "x.html")
    with pytest.raises(ExoOptError, match="folder .* does not exist"):
        pb.write_playback_html(EXO_SDF, (), *one, tmp_path / "no" / "x.html")
    with pytest.raises(ExoOptError, match="is a folder"):
        pb.write_playback_html(EXO_SDF, (), *one, tmp_path)
    bad = tmp_path / "bad.sdf"
    bad.write_text("<sdf version='1.9'><model name='m'><link name='a'><bogus/>")
    with pytest.raises(ExoOptError, match="could not be parsed"):
        pb.write_playback_html(bad, (), *one, tmp_path / "x.html")


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "p.html"
    with pytest.raises(UnicodeEncodeError):
        write_text_atomic(target, "ok \ud800")  # a lone surrogate cannot be encoded: fails mid-write
    assert list(tmp_path.iterdir()) == []
    write_text_atomic(target, "first")
    write_text_atomic(target, "second")
    assert target.read_text() == "second" and list(tmp_path.iterdir()) == [target]


# ---------------------------------------------------------------- designs and the command

def test_design_drives_and_payload_are_drawn_where_the_design_puts_them(tmp_path):
    from exo_opt.design import load_design

    design = load_design(PLANAR)
    drives = {m.name: m for m in pb.design_markers(design) if isinstance(m, pb.DriveMarker)}
    (payload,) = [m for m in pb.design_markers(design) if isinstance(m, pb.SphereMarker)]
    # added point masses: at the site + offset (default: the joint origin), cylinders of water of the mass
    assert drives["shoulder"].body == "base_link" and drives["shoulder"].offset_m == (0.0, 0.0, 0.0)
    assert drives["elbow"].body == "upper_link" and drives["elbow"].offset_m == pytest.approx((0.3, 0.0, 0.0))
    for name, mass in (("shoulder", 0.8), ("elbow", 0.4)):
        m = drives[name]
        assert np.pi * m.radius_m**2 * m.length_m * pb.DRAW_DENSITY_KG_M3 == pytest.approx(mass, rel=1e-12)
        assert np.allclose(np.abs(m.axis), (0.0, 1.0, 0.0))  # the URDF's joint axes, 0 -1 0
    assert payload.body == "lower_link" and payload.offset_m == (0.25, 0.0, 0.0)
    # the payload is sized as the centres of mass: 1 kg against the heaviest link's 2 kg, to the link radius
    file_plant = pb._file_plant(design, True)
    assert payload.radius_m == pytest.approx(pb.COM_RADIUS_FACTOR * pb.model_link_radius_m(file_plant) * 0.5 ** (1 / 3),
                                             rel=1e-12)
    assert pb.design_markers(dev.design(), exo=False) == ()  # the arm alone has no drives


def test_cli_writes_the_page(cli, tmp_path):
    out = tmp_path / "a.html"
    code, stdout, err = cli("animate", "glowinski9", "--motion", "variant1", "--out", out)
    assert code == 0 and err == "" and "201 frames" in stdout
    options, tracks = animation(out.read_text())
    assert options["fps"] == pytest.approx(100.0) and f"{ROOT}/hand" in tracks


def test_cli_animates_a_design_file_with_its_drives_and_payload(cli, tmp_path):
    code, stdout, err = cli("animate", PLANAR, "--motion", "raise", "--out", tmp_path / "r.html", "--json")
    assert code == 0, err
    import json

    summary = json.loads(stdout)
    # 201 samples over 1.5 s (134 samples/s > MAX_SAMPLE_FPS): resampled at 60 frames/s, both ends kept
    assert summary["frames"] == 91 and summary["frames_per_second"] == pytest.approx(60.0)
    page = (tmp_path / "r.html").read_text()
    _, tracks = animation(page)
    assert f"{pb.MESHCAT_ROOT}/planar_arm/lower_link" in tracks
    objects = {c["path"] for c in meshcat_commands(page) if c["type"] == "set_object"}
    root = f"{pb.MESHCAT_ROOT}/planar_arm"
    assert {f"{root}/base_link/planar_arm/exo_opt_drive_shoulder", f"{root}/upper_link/planar_arm/exo_opt_drive_elbow",
            f"{pb.MARKER_ROOT}/payload/payload"} <= objects
    # the payload and the centres of mass are groups of their own (one checkbox each), moving with their bodies
    assert {f"{pb.MARKER_ROOT}/payload/payload", f"{pb.MARKER_ROOT}/centres_of_mass/upper_link"} <= set(tracks)
    from exo_opt.design import load_design
    from exo_opt.pipeline import motion_trajectory as timed

    design = load_design(PLANAR)
    traj = timed(design, design.motion("raise"))
    plant = design.plant()
    ctx = plant.new_context()
    q_end = plant.plant.GetPositions(ctx)
    for k, name in enumerate(plant.joint_names):
        q_end[plant.plant.GetJointByName(name).position_start()] = traj.q[-1, k]
    plant.plant.SetPositions(ctx, q_end)
    hand = plant.plant.EvalBodyPoseInWorld(ctx, plant.plant.GetBodyByName("lower_link")).multiply([0.25, 0.0, 0.0])
    last = tracks[f"{pb.MARKER_ROOT}/payload/payload"][".position"][-1][1]
    assert np.allclose(last, hand, atol=1e-9)  # at the design's payload offset, at the last frame


def test_cli_replays_a_torques_json_trajectory_on_a_model_file(cli, tmp_path):
    code, stdout, _ = cli("torques", "glowinski9", "--motion", "variant3", "--no-exo", "--samples", "11", "--json")
    assert code == 0
    traj = tmp_path / "t.json"
    traj.write_text(stdout)
    code, stdout, err = cli("animate", dev.SDF_FILES[False], "--trajectory", traj, "--out", tmp_path / "b.html", "--json")
    assert code == 0, err
    import json

    summary = json.loads(stdout)
    assert summary["frames"] == 11 and summary["bytes"] == (tmp_path / "b.html").stat().st_size


@pytest.mark.parametrize("args, message", [
    (["glowinski9", "--motion", "variant9"], "unknown motion 'variant9'"),
    (["nope", "--motion", "variant1"], "unknown model 'nope'"),
    (["glowinski9", "--motion", "variant1", "--weld", "torso"], "--weld applies to an SDF / URDF file"),
    (["glowinski9", "--motion", "variant1", "--samples", "1"], "samples"),
    (["glowinski9", "--motion", "variant1", "--duration", "0.5"], "velocity limit z4=3 rad/s is below it"),  # the 3 rad/s cap of Sect. 2.6
    (["models/none.urdf", "--trajectory", "t.json"], "does not exist"),
    ([str(EXO_SDF), "--motion", "variant1"], "--trajectory"),
])
def test_cli_refuses_bad_input_with_one_line(cli, tmp_path, args, message):
    out = tmp_path / "x.html"
    code, stdout, err = cli("animate", *args, "--out", out)
    assert code == 2 and stdout == "" and message in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_cli_checks_the_output_before_computing(cli, tmp_path, monkeypatch):
    import exo_opt.pipeline

    def boom(*a, **k):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr(exo_opt.pipeline, "motion_trajectory", boom)
    for out, message in ((tmp_path / "no" / "a.html", "does not exist"), (tmp_path / "a.txt", "ending in .html")):
        code, _, err = cli("animate", "glowinski9", "--motion", "variant1", "--out", out)
        assert code == 2 and message in err


def test_cli_refuses_timing_options_with_a_timed_trajectory(cli, tmp_path):
    traj = tmp_path / "t.json"
    traj.write_text('{"joints": ["z4_shoulder_flexion"], "t": [0, 1], "q": [[0], [null]]}')
    code, _, err = cli("animate", "glowinski9", "--trajectory", traj, "--timing", "toppra", "--out", tmp_path / "a.html")
    assert code == 2 and "--timing" in err
    code, _, err = cli("animate", "glowinski9", "--trajectory", traj, "--out", tmp_path / "a.html")
    assert code == 2 and "finite" in err and str(traj) in err


@given(st.floats(-720, 720), st.floats(-89.9, 89.9))
@settings(max_examples=50, deadline=None)
def test_camera_azimuth_and_elevation_are_degrees(az, el):
    d = np.array(pb.camera_direction(f"{az!r},{el!r}"))
    assert np.linalg.norm(d) == pytest.approx(1.0)
    c = np.cos(np.radians(el))
    assert d[2] == pytest.approx(np.sin(np.radians(el)), abs=1e-12)
    assert d[0] == pytest.approx(c * np.cos(np.radians(az)), abs=1e-9)
    assert d[1] == pytest.approx(c * np.sin(np.radians(az)), abs=1e-9)


@pytest.mark.parametrize("text", ["x", "45", "nan,10", "0,90", "0,-95", "1,2,3", "inf,0"])
def test_bad_camera_values_are_refused(text):
    with pytest.raises(ExoOptError, match="--camera"):
        pb.camera_direction(text)


def test_cameras_by_name_and_the_isometric_default():
    assert pb.VIEW_DIRECTION == pb.CAMERAS["iso"] == pb.camera_direction("ISO")
    d = np.array(pb.CAMERAS["iso"]) / np.linalg.norm(pb.CAMERAS["iso"])
    assert np.degrees(np.arcsin(d[2])) == pytest.approx(35.264, abs=1e-3)  # the isometric elevation


def test_a_human_worn_design_gets_its_seated_subject_drawn():
    from exo_opt.design import load_design

    assert pb.subject_context(load_design(PLANAR)) == ()  # no [subject]: no torso
    design = dev.design()
    parts = {name: (shape, X) for name, shape, X, _ in pb.subject_context(design)}
    assert set(parts) == {"torso", "head", "seat"}
    H = design.subject.reference_height_m
    torso, X = parts["torso"]
    assert torso.height() == pytest.approx(pb.TORSO["trunk"] * H)
    assert torso.depth() == pytest.approx(pb.TORSO["shoulder_width"] * H)
    top = X.translation()[2] + torso.height() / 2
    assert top == pytest.approx(0.0, abs=1e-9)  # the shoulder (the highest joint origin) is at the world origin
    assert X.translation()[1] > pb.TORSO["shoulder_width"] * H / 2  # medial of the right shoulder: +y (y left)


def test_cli_camera_option(cli, tmp_path):
    code, out, err = cli("animate", PLANAR, "--camera", "45,100", "--out", tmp_path / "a.html")
    assert code == 2 and "--camera" in err and not (tmp_path / "a.html").exists()
    code, out, err = cli("animate", PLANAR, "--camera", "side", "--samples", 11, "--out", tmp_path / "a.html", "--json")
    assert code == 0, err


def test_drives_coloured_by_joint_torque(cli, tmp_path):
    """--colour torque: each drive shows one of LOAD_LEVELS colours by |τ| / peak |τ| of its joint. raise ends
    with the upper arm horizontal and the forearm vertical: the shoulder at its peak (red, the top level), the
    elbow at no torque (green, level 0)."""
    code, out, err = cli("animate", PLANAR, "--motion", "raise", "--colour", "torque", "--out", tmp_path / "c.html")
    assert code == 0, err
    _, tracks = animation((tmp_path / "c.html").read_text())
    top = pb.LOAD_LEVELS - 1

    def visible_at_end(drive, level):
        keys = tracks.get(f"{pb.MARKER_ROOT}/drive_load/{drive}/{level}", {}).get(".visible", [])
        return bool(keys) and bool(keys[-1][1])

    assert visible_at_end("shoulder", top) and not visible_at_end("shoulder", 0)
    assert visible_at_end("elbow", 0) and not visible_at_end("elbow", top)
    assert f"{pb.MARKER_ROOT}/drive_load/shoulder" in tracks  # the coloured copy moves with its body
    assert pb.load_rgba(0)[1] > pb.load_rgba(0)[0] and pb.load_rgba(top)[0] > pb.load_rgba(top)[1]  # green .. red
    traj = tmp_path / "t.json"
    code, out, err = cli("torques", PLANAR, "--motion", "raise", "--samples", 11, "--json")
    traj.write_text(out)
    code, out, err = cli("animate", PLANAR, "--trajectory", traj, "--colour", "torque", "--out", tmp_path / "d.html")
    assert code == 2 and "--colour torque needs a design's motion" in err
