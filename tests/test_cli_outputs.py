"""--plot and --csv of the commands: files written atomically, paths checked first, contents equal to the results.

The CSV is compared with the same run's --json samples (17 significant digits: equal to the last bit);
the sizing figure's operating points with the sizing's own required peak torque and speed (the plot
shows what the checks saw, tolerance 1e-9 relative); the linkage sketches' geometry with the
mechanisms' closed forms (BONES eq. (4.5), the lan slider-crank eqs. (1), (3)).
"""

import json

import numpy as np
import pytest

from exo_opt.paths import REPO_ROOT

PLANAR = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"
PNG = b"\x89PNG\r\n\x1a\n"


def test_torques_plot_and_csv_hold_the_run(cli, tmp_path):
    png, csv = tmp_path / "t.png", tmp_path / "t.csv"
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--plot", png, "--csv", csv, "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["files_written"] == [str(csv), str(png)]
    assert png.read_bytes().startswith(PNG)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:5] == ["t_s", "q_z2_shoulder_rotation_rad", "v_z2_shoulder_rotation_rad_s",
                          "a_z2_shoulder_rotation_rad_s2", "tau_z2_shoulder_rotation_Nm"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    n = len(res["joints"])
    assert data.shape == (len(res["t"]), 1 + 4 * n)
    np.testing.assert_array_equal(data[:, 0], res["t"])
    for j in range(n):
        for k, key in enumerate(("q", "v", "a", "tau")):
            np.testing.assert_array_equal(data[:, 1 + 4 * j + k], np.array(res[key])[:, j])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.png"]  # no temporary file left


def test_prismatic_columns_are_in_metres_and_newtons(tmp_path):
    from exo_opt.export import csv_header

    assert csv_header(["slide"], ["prismatic"]) == ["t_s", "q_slide_m", "v_slide_m_s", "a_slide_m_s2", "tau_slide_N"]


def test_torques_figure_draws_limits_and_labels_every_panel():
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.plots import torques_figure

    d = dev.design()
    ts = dev.torques_for_motion("variant1")
    plant = d.plant()
    fig = torques_figure(ts, plant.joint_kinds, plant.lower, plant.upper, np.full(len(ts.joints), 3.0))
    axes = np.array(fig.axes).reshape(4, len(ts.joints))
    assert all(ax.get_ylabel() for ax in fig.axes)
    z4 = ts.joints.index("z4_shoulder_flexion")
    limit_lines = sorted(float(line.get_ydata()[0]) for line in axes[0, z4].get_lines()[1:])
    np.testing.assert_allclose(limit_lines, np.degrees([plant.lower[z4], plant.upper[z4]]), rtol=1e-12)
    # q̇ runs 0 .. -90 deg/s: the -3 rad/s cap is drawn, the +3 rad/s one (beyond 1.5 spans) is named
    speed = [float(line.get_ydata()[0]) for line in axes[1, z4].get_lines()[1:]]
    np.testing.assert_allclose(speed, [np.degrees(-3.0)], rtol=1e-12)
    assert "+speed cap 171.9 deg/s (off scale)" in [t.get_text() for t in axes[1, z4].texts]
    z2 = ts.joints.index("z2_shoulder_rotation")  # does not move: its limits are named, not drawn off scale
    assert len(axes[0, z2].get_lines()) == 1 and "off scale" in " ".join(t.get_text() for t in axes[0, z2].texts)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_size_plot_shows_the_points_the_sizing_checked(cli, tmp_path):
    from exo_opt.actuators.sizing import run_sizing
    from exo_opt.design import load_design
    from exo_opt.actuators.operating_points import sizing_operating_points
    from exo_opt.plots import sizing_figure

    design = load_design(PLANAR)
    result = run_sizing(design, list(design.motions))
    points = sizing_operating_points(design, result, list(design.motions))
    for p in points:
        c = result.selections[p.axis].best
        assert float(np.max(p.torque)) == pytest.approx(c.peak_required_Nm, rel=1e-9)
        assert float(np.max(p.speed)) == pytest.approx(c.speed_required_rad_s, rel=1e-9)
        if p.line is not None:  # every operating point lies under the drive's line (the line check passed)
            w0, t_l = p.line
            assert np.all(p.speed / w0 + p.torque / t_l <= 1.0 + 1e-6)
    fig = sizing_figure(points)
    assert all(ax.get_ylabel() for ax in fig.axes if ax.get_visible())
    import matplotlib.pyplot as plt

    plt.close(fig)
    png = tmp_path / "s.png"
    code, out, err = cli("size", PLANAR, "--plot", png)
    assert code == 0 and f"wrote {png}" in out and png.read_bytes().startswith(PNG), err


@pytest.mark.parametrize("args", [
    ("torques", "glowinski9", "--motion", "variant1"),
    ("size", "glowinski9"),
    ("linkage", "lan", "--theta-p", 10, "--theta-y", 0),
    ("linkage", "lan-adaptive", "--theta-p", 10, "--theta-y", 0, "--dx", 0, "--dy", 0, "--dz", 0),
    ("linkage", "bones", "--theta", 10, 20, 30, 40),
    ("linkage", "cramer", "--theta", 0, 0, 0),
])
def test_output_paths_are_checked_before_computing(cli, tmp_path, args, monkeypatch):
    import exo_opt.design

    def boom(*a, **k):
        raise AssertionError("computed before checking the output paths")

    monkeypatch.setattr(exo_opt.design, "load_design", boom)
    for flag, path, message in (("--plot", tmp_path / "no" / "x.png", "does not exist"),
                                ("--plot", tmp_path / "x.txt", ".png, .svg, .pdf"),
                                ("--plot", tmp_path, "is a folder")):
        code, out, err = cli(*args, flag, path)
        assert code == 2 and out == "" and message in err and "Traceback" not in err, err
    if args[0] == "torques":
        code, out, err = cli(*args, "--csv", tmp_path / "no" / "x.csv")
        assert code == 2 and "--csv" in err
        code, out, err = cli(*args, "--csv", tmp_path / "x.png", "--plot", tmp_path / "x.png")
        assert code == 2 and "ending in .csv" in err  # a .csv name: never the figure's file
    assert sorted(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [
    ("lan", "--theta-p", 30, "--theta-y", 20),
    ("lan", "--dp", 5, "--dy", 5),
    ("lan-adaptive", "--theta-p", 0, "--theta-y", 2.5, "--dx", 50, "--dy", -50, "--dz", 50),
    ("bones", "--theta", 10, 20, 30, 40),
    ("cramer", "--theta", 20, 5, 30),
])
def test_linkage_sketches_are_written(cli, tmp_path, args):
    png = tmp_path / "k.png"
    code, out, err = cli("linkage", *args, "--plot", png, "--json")
    assert code == 0, err
    assert json.loads(out)["files_written"] == [str(png)] and png.read_bytes().startswith(PNG)


def test_bones_sketch_cylinders_have_the_lengths_of_eq_4_5():
    from exo_opt.devices.bones import kinematics as kin
    from exo_opt.devices.bones.model import DEFAULT_GEOMETRY as geom
    from exo_opt.devices.bones.sketch import sketch_points

    for theta_deg in ([10, 20, 30, 40], [-30, -20, 60, 70]):
        th = np.radians(theta_deg)
        P = sketch_points(th, geom)
        q = kin.cylinder_lengths(th, geom)
        ends = (("TTV", "CTL0"), ("TTV", "CTR0"), ("BTV", "CBL0"), ("BTV", "CBR0"), ("CEB", "CER"))
        np.testing.assert_allclose([np.linalg.norm(P[a] - P[b]) for a, b in ends], q, atol=1e-12)
        assert np.linalg.norm(P["W"] - P["E"]) == pytest.approx(geom.forearm_m)


def test_lan_sketch_slider_cranks_close_and_its_axes_keep_their_arcs(cli):
    from exo_opt.devices.lan.cmd_linkage import solve
    from exo_opt.devices.lan.sketch import sphere_points
    from exo_opt.plots import slider_crank_points

    res, st, design, _ = solve(theta_p_deg=30.0, theta_y_deg=20.0)
    for sc, t2, t3, s in zip(design.slider_cranks(), (st.theta2p, st.theta2y), (st.theta3p, st.theta3y),
                             (st.D_p - st.x_p, st.D_y - st.x_y)):
        p = slider_crank_points(sc.r1, sc.r2, sc.r3, sc.r4, t2, t3, s)
        assert np.linalg.norm(p["P"] - p["S"]) == pytest.approx(sc.r3, abs=1e-12)  # the coupler closes
        assert np.linalg.norm(p["P"]) == pytest.approx(sc.r2, abs=1e-15)
    P, m = sphere_points(design, st), design.five_r
    arc = lambda a, b: np.arccos(np.clip(P[a] @ P[b] / (np.linalg.norm(P[a]) * np.linalg.norm(P[b])), -1, 1))  # noqa
    assert arc("u2", "u4") == pytest.approx(m.alpha24) and arc("u4", "u5") == pytest.approx(m.alpha45)
    assert arc("u5", "u3") == pytest.approx(m.alpha35)
