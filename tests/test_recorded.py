"""Recorded motions (issue 21): OpenSim .mot/.sto and CSV files as motions of a design, filtered (Winter's 6 Hz
Butterworth, forward-backward) and differentiated by a quintic spline; every bad-file class refused naming the file,
line and column."""

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import planar_with_motion

from exo_opt.design import load_design
from exo_opt.errors import ExoOptError
from exo_opt.motion.profiles import minimum_jerk_path
from exo_opt.motion.recorded import FILTER_ORDER, WINTER_CORRECTION, read_table, write_mot
from exo_opt.pipeline import timed_torques

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "planar_arm"
FS = 120.0  # Hz, a common motion-capture rate
NOISE_DEG = 0.05  # white noise on every angle (optical motion capture: a few hundredths to tenths of a degree);
# twice differentiated through the 6 Hz filter it is σ_a = 0.34 rad/s² (the test derives it), an eighth of the
# motion's 2.7 rad/s² peak: so the torques of a noisier recording carry a proportionally wider tolerance
REST_S = 0.25  # at rest before and after the motion, as a recording starts and ends
Q0, Q1, T = np.radians([-60.0, 10.0]), np.radians([0.0, 90.0]), 1.5

OPENSIM_HEADER = """Coordinates
version=1
nRows={rows}
nColumns=3
inDegrees=yes

Units are S.I. units (second, meters, Newtons, ...)
If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).

endheader
time\tr_shoulder_elev\tr_elbow_flex
"""


def design_with(tmp_path, motion: str):
    return planar_with_motion(tmp_path, motion)


RECORDED = '''[[motions]]
name = "rec"
file = "rec.mot"
columns = {{ shoulder = "r_shoulder_elev", elbow = "r_elbow_flex" }}
{extra}
'''


def minjerk_recording(noise_deg=NOISE_DEG, seed=0):
    """t (s) at FS and q (deg) of the minimum-jerk motion Q0 -> Q1 in T s with REST_S at rest on each side, plus
    white noise of noise_deg."""
    law = minimum_jerk_path(Q0, Q1, T)
    t = np.arange(0.0, T + 2 * REST_S + 1e-9, 1.0 / FS)
    q = np.degrees(law.state(np.clip(t - REST_S, 0.0, T))[0])
    q += np.random.default_rng(seed).normal(0.0, noise_deg, q.shape)
    return law, t, q


def filter_gain(f, filter_hz):
    """Amplitude response of the forward-backward Butterworth pair (|H|² of one pass) at frequencies f (Hz)."""
    from scipy.signal import butter, freqz

    b, a = butter(FILTER_ORDER, (filter_hz / WINTER_CORRECTION) / (0.5 * FS))
    _, h = freqz(b, a, worN=np.asarray(f, float), fs=FS)
    return np.abs(h) ** 2


def test_minjerk_recording_gives_the_laws_torques_within_the_filters_tolerance(tmp_path):
    from exo_opt.dynamics import inverse_dynamics

    law, t, q = minjerk_recording()
    write_mot(tmp_path / "rec.mot", t, {"r_shoulder_elev": q[:, 0], "r_elbow_flex": q[:, 1]})
    design = load_design(design_with(tmp_path, RECORDED.format(extra="")))
    tt = timed_torques(design, design.motion("rec"), samples=361)
    ts = tt.series
    assert tt.motion.info["recording"]["filter_hz"] == 6.0
    plant = design.plant()
    ctx = plant.new_context()
    # the law's own motion and torques at the same times
    q_l, v_l, a_l = law.state(np.clip(ts.t - REST_S, 0.0, T))
    tau_l = inverse_dynamics(plant.plant, ctx, q_l, v_l, a_l)
    # the tolerance, from the filter alone: (1) its bias on the exact motion, (1 - G(f)) applied to its spectrum
    # (zero-padded: at rest outside), per derivative; (2) 4 σ of the white noise after it, per derivative order k,
    # σ_k² = (2/fs)·∫ G(f)² (2πf)^{2k} df · σ²; then to torques through the linearised inverse dynamics
    # |δτ| <= |∂τ/∂q| e_q + |∂τ/∂v| e_v + |M| e_a per sample (∂ by central differences, h = 1e-6)
    n_fft, lead = 1 << 14, int(60 * FS)  # 136 s window, the recording 60 s in: the wrap-around jump far away
    tf = np.arange(n_fft) / FS
    x = law.state(np.clip(tf - lead / FS - REST_S, 0.0, T))[0]
    f = np.fft.rfftfreq(n_fft, 1 / FS)
    X = np.fft.rfft(x - Q0, axis=0)
    G = filter_gain(f, 6.0)
    sigma = np.radians(NOISE_DEG)
    e = []
    for k in range(3):
        bias = np.fft.irfft(((1 - G) * (2j * np.pi * f) ** k)[:, None] * X, n_fft, axis=0)[lead: lead + len(t)]
        noise = sigma * np.sqrt(2 / FS * np.trapezoid(G**2 * (2 * np.pi * f) ** (2 * k), f))
        e.append(np.max(np.abs(bias), axis=0) + 4 * noise)
    e_q, e_v, e_a = e
    bound = np.zeros_like(tau_l)
    h = 1e-6
    for j in range(2):
        for arg, err in ((0, e_q), (1, e_v), (2, e_a)):
            plus, minus = [q_l.copy(), v_l.copy(), a_l.copy()], [q_l.copy(), v_l.copy(), a_l.copy()]
            plus[arg][:, j] += h
            minus[arg][:, j] -= h
            d = (inverse_dynamics(plant.plant, ctx, *plus) - inverse_dynamics(plant.plant, ctx, *minus)) / (2 * h)
            bound += np.abs(d) * err[j]
    err = np.abs(ts.tau - tau_l)
    assert np.all(err <= bound), (np.max(err / bound, axis=0), np.max(bound, axis=0))
    print("torque error / bound", np.max(err, axis=0), np.max(bound, axis=0), np.max(np.abs(tau_l), axis=0))
    # and the tolerance says something: under 15 % of the peak torque at every joint
    assert np.all(np.max(bound, axis=0) < 0.15 * np.max(np.abs(tau_l), axis=0))


def test_opensim_file_with_header_round_trips(tmp_path):
    rows = ["0.00000000\t10.00000000\t80.00000000", "0.01000000\t10.50000000\t79.00000000"]
    rows += [f"{0.01 * k:.8f}\t{10 + 0.5 * k:.8f}\t{80 - k:.8f}" for k in range(2, 12)]
    path = tmp_path / "ik.mot"
    path.write_text(OPENSIM_HEADER.format(rows=len(rows)) + "\n".join(rows) + "\n")
    table = read_table(path)
    assert table.names == ("time", "r_shoulder_elev", "r_elbow_flex") and table.units == ("s", "deg", "deg")
    np.testing.assert_allclose(table.data[:, 1], 10 + 0.5 * np.arange(12))
    assert table.lines[0] == 12  # the first row of numbers is line 12 of the file
    out = write_mot(tmp_path / "again.mot", table.data[:, 0], {"r_shoulder_elev": table.data[:, 1],
                                                              "r_elbow_flex": table.data[:, 2]})
    again = read_table(out)
    assert again.names == table.names and again.units == table.units
    np.testing.assert_array_equal(again.data, table.data)
    # radians and .sto, CSV with ms and rad
    write_mot(tmp_path / "r.sto", table.data[:, 0], {"a": np.radians(table.data[:, 1])}, in_degrees=False)
    assert read_table(tmp_path / "r.sto").units == ("s", "rad")
    csv = tmp_path / "r.csv"
    csv.write_text("time (ms),a [rad]\n" + "\n".join(f"{10 * k},{0.1 * k}" for k in range(12)) + "\n")
    c = read_table(csv)
    assert c.units == ("s", "rad") and c.data[3, 0] == pytest.approx(0.03)


def good_rows(n=60):
    return [f"{k / 100:.8f}\t{-30 + 0.5 * k:.8f}\t{40 + 0.3 * k:.8f}" for k in range(n)]


def write_rows(tmp_path, rows, header=None):
    (tmp_path / "rec.mot").write_text((header or OPENSIM_HEADER.format(rows=len(rows))) + "\n".join(rows) + "\n")


def bad(rows, k, text):
    rows = list(rows)
    rows[k] = text
    return rows


BAD_FILES = [
    ("NaN", bad(good_rows(), 20, "0.20000000\tnan\t46.0"), "line 32, column r_shoulder_elev: nan is not a finite"),
    ("text", bad(good_rows(), 20, "0.20000000\tx\t46.0"), "line 32, column r_shoulder_elev: 'x' is not a number"),
    ("duplicated time", bad(good_rows(), 20, "0.19000000\t-20\t46.0"), "line 32, column time: the time 0.19 s repeats"),
    ("decreasing time", bad(good_rows(), 20, "0.10000000\t-20\t46.0"), "line 32, column time: the time 0.1 s goes back"),
    ("gap", good_rows()[:20] + [f"{0.5 + k / 100:.8f}\t-20\t46" for k in range(30)], "a gap of 0.31 s after 0.19 s"),
    ("short row", bad(good_rows(), 5, "0.05000000\t-27.5"), "line 17: has 2 values for 3 columns"),
    ("too few rows", good_rows(5), "5 rows of numbers; a recording needs at least 10"),
    ("outside the joint limits", bad(good_rows(), 30, "0.30000000\t-95\t49.0"),
     "line 42, column r_shoulder_elev: shoulder = -95 deg (after scale and offset) is outside the joint's limits"),
]


@pytest.mark.parametrize("name,rows,match", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_file_refused_naming_file_line_and_column(cli, tmp_path, name, rows, match):
    write_rows(tmp_path, rows)
    design = design_with(tmp_path, RECORDED.format(extra=""))
    code, out, err = cli("torques", design, "--motion", "rec")
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "rec.mot" in err and match in err, err


@pytest.mark.parametrize("header,match", [
    (OPENSIM_HEADER.replace("endheader\n", ""), "no 'endheader' line"),
    (OPENSIM_HEADER.replace("inDegrees=yes\n", ""), "states no 'inDegrees=yes' or 'inDegrees=no'"),
    (OPENSIM_HEADER.replace("nRows={rows}", "nRows=99"), "nRows=99 but the file has 60 rows"),
    (OPENSIM_HEADER.replace("r_elbow_flex", "r_shoulder_elev"), "column 'r_shoulder_elev' appears twice"),
    (OPENSIM_HEADER.replace("time\t", "t\t"), "no 'time' column"),
])
def test_bad_header_refused(cli, tmp_path, header, match):
    write_rows(tmp_path, good_rows(), header.format(rows=60))
    code, out, err = cli("torques", design_with(tmp_path, RECORDED.format(extra="")), "--motion", "rec")
    assert code == 2 and match in err and "Traceback" not in err, err


@pytest.mark.parametrize("extra,match", [
    ('columns = { shoulder = "r_shoulder_elev", elbow = "nope" }', "column 'nope': not in the file (for joint elbow)"),
    ("time_range_s = [0.1, 9.0]", "time_range_s: [0.1, 9] s is not an interval inside the file's time"),
    ("filter_hz = 40", "40 Hz is too high for 100 Hz sampling"),
    ("filter_hz = 0", "filter_hz"),
    ("retime = 3", "retime: must be true or false"),
    ("start_deg = { shoulder = 0 }", "start_deg: does not apply to a recorded motion"),
    ('timing = "toppra"', "keeps its recorded timing"),
    ("scale = { wrist = 2 }", "'wrist' is not in columns"),
])
def test_bad_recorded_motion_keys_refused(cli, tmp_path, extra, match):
    write_rows(tmp_path, good_rows())
    text = RECORDED.format(extra=extra)
    if extra.startswith("columns"):
        text = text.replace('columns = { shoulder = "r_shoulder_elev", elbow = "r_elbow_flex" }\n', "")
    code, out, err = cli("torques", design_with(tmp_path, text), "--motion", "rec")
    assert code == 2 and match in err and "Traceback" not in err, err


def test_csv_without_units_refused(cli, tmp_path):
    (tmp_path / "rec.csv").write_text("time,r_shoulder_elev,r_elbow_flex\n" + "\n".join(
        f"{k / 100},{-30 + 0.5 * k},{40 + 0.3 * k}" for k in range(40)) + "\n")
    code, out, err = cli("torques", EXAMPLE / "planar_arm.toml", "--trajectory", tmp_path / "rec.csv", "--columns",
                         "shoulder=r_shoulder_elev,elbow=r_elbow_flex")
    assert code == 2 and "needs its unit in the header" in err, err
    (tmp_path / "rec.csv").write_text("time (s),r_shoulder_elev (furlong)\n0,1\n")
    code, out, err = cli("torques", EXAMPLE / "planar_arm.toml", "--trajectory", tmp_path / "rec.csv", "--columns",
                         "shoulder=r_shoulder_elev")
    assert code == 2 and "unit 'furlong'" in err, err


def fast_recording(tmp_path):
    """A 0.4 s minimum-jerk swing of 30 deg: 2.45 rad/s and 18.9 rad/s² peaks before the filter (10/√3 Δq/T²)."""
    law = minimum_jerk_path(np.radians([-60.0, 10.0]), np.radians([-30.0, 10.0]), 0.4)
    t = np.arange(0.0, 0.4 + 2 * REST_S + 1e-9, 1 / FS)
    q = np.degrees(law.state(np.clip(t - REST_S, 0, 0.4))[0])
    write_mot(tmp_path / "rec.mot", t, {"r_shoulder_elev": q[:, 0], "r_elbow_flex": q[:, 1]})


def test_limits_refused_per_line_or_retimed(cli, tmp_path):
    fast_recording(tmp_path)
    design = design_with(tmp_path, RECORDED.format(extra="max_acceleration_rad_s2 = 10"))
    code, out, err = cli("torques", design, "--motion", "rec")
    assert code == 2 and "rec.mot: line" in err and "column r_shoulder_elev" in err, err
    assert "reaches an acceleration of" in err and "max_acceleration_rad_s2 shoulder=10" in err and "retime = true" in err
    code, out, err = cli("torques", design, "--motion", "rec", "--max-acc", "20", "--max-vel", "1.5")
    assert code == 2 and "velocity of" in err and "--max-vel shoulder=1.5" in err, err
    design = design_with(tmp_path, RECORDED.format(extra="max_acceleration_rad_s2 = 10\nretime = true"))
    code, out, err = cli("torques", design, "--motion", "rec", "--json")
    assert code == 0, err
    d = json.loads(out)
    c = d["timing"]["law"]["recording"]["retime_factor"]
    assert c > 1 and d["timing"]["duration_s"] == pytest.approx((0.4 + 2 * REST_S) * c)
    # slowed by c, the peak acceleration is the limit: the least uniform scale that meets it
    assert max(d["peak_abs_acceleration"].values()) == pytest.approx(10.0, rel=1e-3)


def test_recorded_motion_runs_through_torques_json_size_and_animate(cli, tmp_path):
    _, t, q = minjerk_recording()
    write_mot(tmp_path / "rec.mot", t, {"r_shoulder_elev": q[:, 0], "r_elbow_flex": q[:, 1]})
    design = design_with(tmp_path, RECORDED.format(extra=""))
    code, out, err = cli("torques", design, "--motion", "rec", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["timing"]["kind"] == "recorded" and "Butterworth" in d["timing"]["law"]["recording"]["filter"]
    code, out, err = cli("animate", design, "--motion", "rec", "--out", tmp_path / "rec.html")
    assert code == 0 and (tmp_path / "rec.html").exists(), err
    code, out, err = cli("size", design, "--motions", "rec", "--json")
    assert code == 0, err
    code, out, err = cli("torques", EXAMPLE / "planar_arm.toml", "--trajectory", tmp_path / "rec.mot", "--columns",
                         "shoulder=r_shoulder_elev,elbow=r_elbow_flex", "--json")
    assert code == 0 and json.loads(out)["motion"] == "rec", err
    code, out, err = cli("torques", EXAMPLE / "planar_arm.toml", "--trajectory", tmp_path / "rec.mot")
    assert code == 2 and "--columns" in err


def test_glowinski9_example_is_the_generated_file_and_runs(cli, tmp_path):
    # examples/glowinski9_recorded: the shipped .mot is what the (seeded) generator writes, labelled GENERATED
    from exo_opt.devices.glowinski9.drink import write_drink

    root = Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded"
    shipped = (root / "drink_generated.mot").read_text()
    assert shipped == write_drink(tmp_path / "d.mot").read_text() and "GENERATED" in shipped
    code, out, err = cli("torques", root / "glowinski9_drink.toml", "--motion", "drink", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["timing"]["kind"] == "recorded" and d["timing"]["duration_s"] == pytest.approx(3.5)
    # scale z4 = -1: OpenSim's forward elevation of +20..+38 deg is glowinski9's z4 flexion of -20..-38 deg
    q4 = np.degrees(np.array(d["q"])[:, d["joints"].index("z4_shoulder_flexion")])
    assert -39 < q4.min() < -37 and -21 < q4.max() < -19


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(offset=st.floats(-30, 30), scale=st.sampled_from([-1.0, -0.5, 0.5, 1.0, 2.0]), level=st.floats(-20, 20),
       filter_hz=st.floats(0.5, 25))
def test_conversion_is_scale_times_file_plus_offset(tmp_path_factory, offset, scale, level, filter_hz):
    # a recording that holds one angle: after any filter the model angle is scale·angle + offset_deg exactly
    # (a constant passes a low-pass unchanged), or refused naming the joint limits when outside them
    from exo_opt.motion.recorded import load_recording

    folder = tmp_path_factory.mktemp("conv")
    t = np.arange(0, 1.0, 0.01)
    write_mot(folder / "c.mot", t, {"a": np.full(len(t), level)})
    want = scale * level + offset
    lo, hi = np.radians(-45.0), np.radians(45.0)
    if not np.radians(-45.0) <= np.radians(want) <= np.radians(45.0):
        with pytest.raises(ExoOptError, match="outside the joint's limits"):
            load_recording(folder / "c.mot", {"j": "a"}, {"j": lo}, {"j": hi}, {"j": offset}, {"j": scale},
                           filter_hz=filter_hz)
        return
    rec = load_recording(folder / "c.mot", {"j": "a"}, {"j": lo}, {"j": hi}, {"j": offset}, {"j": scale},
                         filter_hz=filter_hz)
    np.testing.assert_allclose(np.degrees(rec.q[:, 0]), want, atol=1e-6)
    assert rec.describe()["filter_hz"] == filter_hz


def test_sweep_takes_a_recorded_motion(cli, tmp_path):
    import csv

    design = Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded" / "glowinski9_drink.toml"
    cfg = tmp_path / "s.toml"
    cfg.write_text(f'[sweep]\ntask = "torques"\nmodel = "{design.as_posix()}"\n[sweep.fixed]\nmotion = "drink"\n'
                   '[sweep.grid]\nbody_mass_kg = [60, 90]\nheight_m = [1.6]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress", "--json")
    assert code == 0 and json.loads(out)["ok"] == 2, err
    rows = list(csv.DictReader((tmp_path / "o" / "results.csv").open()))
    light, heavy = (float(r["peak_tau_z4_Nm"]) for r in rows)
    assert heavy > light > 0  # a heavier subject needs more shoulder torque along the same recording


@pytest.mark.parametrize("law", ["toppra --max-acc 10", "minjerk", "kinopt --max-acc 10 --max-jerk 100"])
def test_other_laws_time_the_recorded_path_shape(cli, law):
    # a recording under another law: its path shape (points at equal arc length), timed by that law
    design = Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded" / "glowinski9_drink.toml"
    code, out, err = cli("torques", design, "--motion", "drink", "--timing", *law.split(), "--json")
    assert code == 0, err
    d = json.loads(out)
    rec = load_design(design).motion("drink").recording
    q = np.array(d["q"])
    k4 = d["joints"].index("z4_shoulder_flexion")
    # the shape: the same extreme of z4 (the cup at the mouth) within a degree, start and end the recording's
    assert np.degrees(q[:, k4].min()) == pytest.approx(np.degrees(rec.q[:, 0].min()), abs=1.0)
    np.testing.assert_allclose(q[0, k4], rec.q[0, 0], atol=1e-9)


def test_laws_without_via_points_refuse_a_recorded_path(cli):
    design = Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded" / "glowinski9_drink.toml"
    code, out, err = cli("torques", design, "--motion", "drink", "--timing", "cosine")
    assert code == 2 and "cannot time a recorded path shape" in err


def test_animate_takes_a_recording_as_trajectory(cli, tmp_path):
    rec = Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded" / "drink_generated.mot"
    code, out, err = cli("animate", "glowinski9", "--trajectory", rec, "--columns", "z4=shoulder_elv,z5=elbow_flexion",
                         "--out", tmp_path / "d.html", "--json")
    assert code == 0, err
    assert json.loads(out)["duration_s"] == pytest.approx(3.5) and (tmp_path / "d.html").exists()
    code, out, err = cli("animate", "glowinski9", "--trajectory", rec, "--out", tmp_path / "e.html")
    assert code == 2 and "--columns" in err and not (tmp_path / "e.html").exists()
    code, out, err = cli("animate", EXAMPLE / "planar_arm.urdf", "--trajectory", rec, "--columns", "shoulder=a",
                         "--out", tmp_path / "f.html")
    assert code == 2 and "give a design file" in err


def test_a_recording_cannot_be_a_reversed_session_step():
    """A recording played backwards is not the return movement: a session's reversed step of a recorded motion is
    refused, naming the motion and what to do."""
    from exo_opt.actuators.session import reversed_motion
    from exo_opt.design import load_design

    d = load_design(Path(__file__).resolve().parents[1] / "examples" / "glowinski9_recorded" / "glowinski9_drink.toml")
    m = next(x for x in d.motions if x.recording is not None)
    with pytest.raises(ExoOptError, match=f"motion {m.name} is a recording and cannot be reversed"):
        reversed_motion(m)


@settings(max_examples=60, deadline=None)
@given(order=st.integers(1, 4), wn=st.floats(1e-3, 0.999), rows=st.integers(16, 300), cols=st.integers(1, 7),
       seed=st.integers(0, 2**31))
def test_low_pass_is_scipy_signals_butter_filtfilt_bit_for_bit(order, wn, rows, cols, seed):
    """recorded.low_pass writes scipy.signal.butter + filtfilt out (to spare scipy.signal's import): the same bits."""
    from scipy.signal import butter, filtfilt

    from exo_opt.motion import recorded

    x = np.cumsum(np.random.default_rng(seed).normal(size=(rows, cols)), axis=0)
    b, a = butter(order, wn)
    b2, a2 = recorded._butter_lowpass(order, wn)
    assert np.array_equal(b, b2) and np.array_equal(a, a2)
    if rows > 3 * (order + 1):
        assert np.array_equal(recorded.low_pass(x, wn, order), filtfilt(b, a, x, axis=0))
    else:
        with pytest.raises(ValueError):
            recorded.low_pass(x, wn, order)


def test_low_pass_above_the_size_threshold_is_scipy_signals_too(monkeypatch):
    """A recording of more than HAND_FILTER_VALUES values is filtered by scipy.signal itself: the same result."""
    from exo_opt.motion import recorded

    x = np.cumsum(np.random.default_rng(3).normal(size=(400, 3)), axis=0)
    hand = recorded.low_pass(x, 0.15)
    monkeypatch.setattr(recorded, "HAND_FILTER_VALUES", 100)
    assert np.array_equal(recorded.low_pass(x, 0.15), hand)
