"""The studies' 3-D playback pages: several motions in one page, tracks that follow the linkages' own equations.

Pages are decoded as in test_playback (msgpack Meshcat commands). Each bar's recorded length (its
z scale) is compared with the device's closed form at the frame's pose: BONES cylinder lengths
eq. (4.5) and elbow eq. (4.11), the lan 5R's rigid links (a chord between two axes at a fixed arc
is 2 R sin(arc / 2)), the ntu springs' end points from the plant. Tolerance 1e-9 m: the recorder
stores doubles and the two sides compute the same points in different orders.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt import playback as pb
from exo_opt.errors import ExoOptError
from exo_opt.report_writer import write_report
from exo_opt.studies.playback_section import PLAYBACK_FILE, with_playback
from test_playback import animation


@pytest.fixture(scope="module")
def glowinski_page():
    from exo_opt.devices.glowinski9 import scene

    return scene.page()


def bar_lengths(tracks: dict, name: str) -> np.ndarray:
    return np.array([v[2] for _, v in tracks[f"{pb.MARKER_ROOT}/{name}/bar"][".scale"]])


def test_glowinski_page_plays_the_three_variants_in_turn_with_holds(glowinski_page):
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.pipeline import motion_trajectory

    options, tracks = animation(glowinski_page)
    fps = options["fps"]
    assert fps == pytest.approx(pb.RESAMPLE_FPS)
    per_clip = int(np.ceil(2.0 * fps - 1e-9)) + 1  # 2 s motions, both ends included
    hold = round(pb.HOLD_S * fps)
    hand = tracks[f"{pb.MESHCAT_ROOT}/glowinski9_exo/hand"][".position"]
    assert len(hand) == 3 * per_clip + 2 * hold
    for n, name in enumerate(("variant1", "variant2", "variant3")):
        traj = motion_trajectory(dev.design(), dev.design().motion(name))
        start, end = n * (per_clip + hold), n * (per_clip + hold) + per_clip - 1
        for frame, q in ((start, traj.q[0]), (end, traj.q[-1])):  # each clip starts and ends on its motion's ends
            np.testing.assert_allclose(dict(hand)[frame], dev.forward_kinematics(q)[9][:3, 3], atol=1e-9)
        if n < 2:  # held: the hand does not move during the hold
            np.testing.assert_allclose(dict(hand)[end + hold], dict(hand)[end], atol=1e-12)
    assert "0.0 s variant1" in glowinski_page and "variant3" in glowinski_page.split("<title>")[1][:400]


def test_bones_page_cylinders_have_the_lengths_of_eq_4_5_and_4_11():
    from exo_opt.devices.bones import kinematics as kin
    from exo_opt.devices.bones import model, scene
    from exo_opt.pipeline import motion_trajectory

    page = scene.page()
    _, tracks = animation(page)
    d = model.design()
    traj = motion_trajectory(d, d.motion("drop"))
    order = [d.plant().joint_names.index(j) for j in model.JOINT_NAMES]
    theta = traj.q[:, order]
    q = np.array([kin.cylinder_lengths_unchecked(th, model.DEFAULT_GEOMETRY) for th in theta])
    for i in range(4):
        np.testing.assert_allclose(bar_lengths(tracks, f"cylinder_{i + 1}"), q[:, i], atol=1e-9)
    np.testing.assert_allclose(bar_lengths(tracks, "cylinder_5_elbow"), q[:, 4], atol=1e-9)
    # each rod passes through its grounded yoke: YT lies on the segment TEC-TTV
    p = [kin.points(th, model.DEFAULT_GEOMETRY) for th in theta[::50]]
    for pk in p:
        a, b, y = pk["TEC"], pk["TTV"], pk["YT"]
        assert np.linalg.norm(np.cross(b - a, y - a)) / np.linalg.norm(b - a) < 1e-12


def test_lan_page_links_stay_rigid_and_the_arm_plant_is_arm_dynamics():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from exo_opt.devices.lan import arm_dynamics as ad
    from exo_opt.devices.lan import mechanism as lan
    from exo_opt.devices.lan import scene

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModelsFromString(scene.arm_sdf_text(), "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base"))  # frame 1 = the world, as arm_plant
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    reference = ad.arm_plant(ad.HUMAN_ARM)
    for tp, ty in ((0.0, 0.0), (0.5, -0.3), (1.2, 1.1)):
        plant.SetPositions(ctx, [tp, ty])
        np.testing.assert_allclose(plant.CalcMassMatrix(ctx), ad.mass_matrix(reference, tp, ty), atol=1e-14)

    _, tracks = animation(scene.page())
    m, R = lan.table2_design().five_r, scene.LINKAGE_RADIUS_M
    for link, arc in (("link1", np.pi / 2), ("link2", m.alpha24), ("link4", m.alpha45), ("link3", m.alpha35)):
        np.testing.assert_allclose(bar_lengths(tracks, link), 2 * R * np.sin(arc / 2), atol=1e-9)
    t, q = scene.rom_loop()
    assert np.all(lan.in_rom(q[:, 0], q[:, 1]))  # the sweep stays inside the ROM it outlines
    P, Y = np.radians(lan.ROM_THETA_P_DEG), np.radians(lan.ROM_THETA_Y_DEG)
    assert np.isclose(q[:, 0].min(), P[0]) and np.isclose(q[:, 0].max(), P[1])
    assert np.isclose(q[:, 1].min(), Y[0]) and np.isclose(q[:, 1].max(), Y[1])


def test_ntu_page_draws_each_exercise_springs_at_its_attachments():
    from exo_opt.anthropometry import SUBJECTS
    from exo_opt.devices.ntu4 import model, scene
    from exo_opt.devices.ntu4.spring_catalog import design_for

    page = scene.page()
    options, tracks = animation(page)
    springs, _ = design_for(SUBJECTS["male"], 1.0)
    plant = model.load()
    ctx = model.new_context(plant, SUBJECTS["male"], 1.0, exo=True)
    per_clip = int(np.ceil(2.0 * options["fps"] - 1e-9)) + 1
    hold = round(pb.HOLD_S * options["fps"])
    for n, name in enumerate(model.EXERCISES):
        ex = model.EXERCISES[name]
        start = n * (per_clip + hold)
        q0 = np.radians(ex.fixed_deg)
        q0[ex.joint] = np.radians(ex.start_deg)
        plant.plant.SetPositions(ctx, q0)
        for k, (_, a, pa, b, pb_) in enumerate(model.spring_points(springs.setup_for(name))):
            ends = [plant.plant.EvalBodyPoseInWorld(ctx, plant.plant.GetBodyByName(x)).multiply(p)
                    for x, p in ((a, pa), (b, pb_))]
            assert bar_lengths(tracks, f"K{k + 1}")[start] == pytest.approx(np.linalg.norm(ends[1] - ends[0]), abs=1e-9)


def test_tracks_missing_from_a_clip_are_hidden_and_bad_tracks_refused(tmp_path):
    from exo_opt.devices.glowinski9 import model as dev

    t = np.linspace(0.0, 1.0, 11)
    q = np.zeros((11, 1))
    a, b = np.zeros((11, 3)), np.tile([0.1, 0.0, 0.0], (11, 1))
    clips = [pb.Clip("one", t, q, (pb.TrackMarker("bar", a, b, 0.01),)), pb.Clip("two", t, q)]
    page = pb.playback_clips_html(dev.SDF_FILES[True], (), ["z4_shoulder_flexion"], clips)
    _, tracks = animation(page)
    visible = dict(tracks[f"{pb.MARKER_ROOT}/bar"][".visible"])
    first, last = min(visible), max(visible)
    assert visible[first] is True and visible[last] is False
    with pytest.raises(ExoOptError, match="track bar needs finite"):
        pb.playback_clips_html(dev.SDF_FILES[True], (), ["z4_shoulder_flexion"],
                               [pb.Clip("one", t, q, (pb.TrackMarker("bar", a[:3], b, None),))])
    with pytest.raises(ExoOptError, match="at least one"):
        pb.playback_clips_html(dev.SDF_FILES[True], (), ["z4_shoulder_flexion"], [])


def test_report_links_the_page_and_writes_it_with_the_folder(tmp_path):
    readme = "# r\n\ntext\n\n## Assumptions and deviations\n\n1. x\n"
    md = with_playback(readme, "<html></html>", "a motion.")
    assert md.index("## 3-D playback") < md.index("## Assumptions") and f"]({PLAYBACK_FILE})" in md
    out = write_report(tmp_path / "r", md, {}, files={PLAYBACK_FILE: "<html></html>", "data.bin": b"\x00\x01"})
    assert (out / PLAYBACK_FILE).read_text() == "<html></html>" and (out / "data.bin").read_bytes() == b"\x00\x01"
    for bad in ("../x.html", "README.md"):
        with pytest.raises(ValueError, match="plain file name"):
            write_report(tmp_path / "r", md, {}, files={bad: "x"})
    assert sorted(p.name for p in out.iterdir()) == sorted([PLAYBACK_FILE, "README.md", "results.json", "data.bin"])
    assert [p.name for p in tmp_path.iterdir()] == ["r"]  # no staging folder left by the refused writes


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(1e-3, 0.5), min_size=1, max_size=25), st.integers(0, 2**31 - 1),
       st.floats(5.0, 120.0))
def test_clip_frames_of_a_several_motion_page_keep_both_ends_and_the_rate(steps, seed, fps):
    """Frames of one clip in a several-motion page: k / fps from the start, the last one the clip's last sample."""
    t = np.concatenate([[0.0], np.cumsum(steps)])
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(t.size, 2))
    a, b = rng.normal(size=(t.size, 3)), rng.normal(size=(t.size, 3))
    clip = pb.Clip("c", t, q, (pb.TrackMarker("bar", a, b),))
    rate, frames, tracks, loads = pb._clip_frames(clip, fps, single=False)
    assert loads == {}  # no drive coloured by load
    assert rate == fps and len(frames) == max(1, int(np.ceil(t[-1] * fps - 1e-9))) + 1
    np.testing.assert_allclose(frames[[0, -1]], q[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(tracks["bar"][0][[0, -1]], a[[0, -1]], atol=1e-12)
    assert np.all(frames >= q.min(axis=0) - 1e-12) and np.all(frames <= q.max(axis=0) + 1e-12)
