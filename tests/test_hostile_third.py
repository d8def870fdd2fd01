"""Issue 26, third hostile pass: each reproduction as a named test (data loss, silent wrong answers,
surviving processes, tracebacks). Subprocess tests run `python -m exo_opt` for real file descriptors
(/dev/full, signals, concurrent writers)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from exo_opt.paths import REPO_ROOT

PLANAR = str(REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml")
ENV = {**os.environ, "PYTHONPATH": str(REPO_ROOT), "EXO_OPT_NO_PROGRESS": "1"}


from conftest import exo, one_line_refusal  # noqa: E402  (the one runner and refusal check)



# ---------------------------------------------------------------- item 2: stdout is an output like any other

PRINTING = [
    ("models",),
    ("design", "check", PLANAR),
    ("catalog", "list"),
    ("torques", "glowinski9", "--motion", "variant1", "--samples", "2000"),
    ("torques", "glowinski9", "--motion", "variant1", "--samples", "2000", "--json"),
    ("size", PLANAR, "--samples", "21", "--json"),
    ("sweep", "glowinski9", "--no-progress", "--backend", "serial", "--body-mass-kg", "60,70", "--height-m", "1.7"),
]


@pytest.mark.parametrize("argv", PRINTING, ids=lambda a: " ".join(a[:2]) + (" --json" if "--json" in a else ""))
def test_stdout_to_dev_full_is_one_line_and_nonzero(argv):
    """Issue 26 item 2: `exo-opt ... > /dev/full` (a full disk) ends in one line and exit 2, not exit 0 with a
    truncated output nor an OSError traceback."""
    with open("/dev/full", "w") as full:
        p = exo(*argv, stdout=full)
    one_line_refusal(p, "cannot write to standard output", "No space left on device")


def test_stdout_closed_pipe_is_not_an_error():
    """A reader that leaves (`| head -c 1`) is not an error: exit 0, no traceback (unchanged behaviour)."""
    p = subprocess.Popen([sys.executable, "-m", "exo_opt", "torques", "glowinski9", "--motion", "variant1",
                          "--samples", "2000", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV)
    p.stdout.read(1)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0, err
    assert "Traceback" not in err and "Exception ignored" not in err, err


# ---------------------------------------------------------------- item 1: one writer per output folder

def _springs_config(tmp_path, n=50):
    """The issue's sweep (task springs on ntu4, subject male, torque check) on an n x n payload x tbw grid:
    long enough (n=50: ~6 s in one process) for a second run to start while the first writes."""
    cfg = tmp_path / "springs.toml"
    cfg.write_text('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\nsubject = "male"\ncheck_torques = true\n'
                   f'[sweep.grid]\npayload_kg = {{start = 1, stop = 7, num = {n}}}\n'
                   f'tbw_kg = {{start = 45, stop = 120, num = {n}}}\n')
    return cfg


def _start(cfg, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "exo_opt", "sweep", str(cfg), "--out", str(out), "--workers", "1",
                             "--no-progress", *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=ENV)


def _wait_rows(csv_path, rows, timeout=120):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if csv_path.exists() and csv_path.read_text().count("\n") > rows:
            return
        time.sleep(0.05)
    raise AssertionError(f"{csv_path} did not reach {rows} rows")


def _rows(csv_path):
    import csv

    rows = list(csv.reader(csv_path.open()))
    return [int(r[0]) for r in rows[1:]]


@pytest.mark.parametrize("second", [("--resume",), ()], ids=["resume", "fresh"])
def test_second_writer_of_a_running_sweep_is_refused(tmp_path, second):
    """Issue 26 item 1: a fresh run plus a --resume (or a second fresh run) started while the first writes:
    the second is refused with one line naming the folder (exit 2) and the first keeps every row."""
    cfg, out = _springs_config(tmp_path), tmp_path / "out"
    first = _start(cfg, out)
    _wait_rows(out / "results.csv", 20)
    p = exo("sweep", cfg, "--out", out, "--workers", "1", "--no-progress", *second)
    first_out, first_err = first.communicate(timeout=300)
    one_line_refusal(p, str(out), "another exo-opt run")
    assert first.returncode == 0, first_err
    assert _rows(out / "results.csv") == list(range(50 * 50))


def test_two_resumes_after_kill_9_one_writer_every_row(tmp_path):
    """Issue 26 item 1: after a kill -9 of the first run, two `--resume` runs at once: one runs, the other is
    refused (the dead run left no lock held), and results.csv holds every point exactly once."""
    cfg, out = _springs_config(tmp_path), tmp_path / "out"
    first = _start(cfg, out)
    _wait_rows(out / "results.csv", 20)
    first.kill()
    first.wait()
    a = _start(cfg, out, "--resume")
    b = _start(cfg, out, "--resume")
    ra, rb = a.communicate(timeout=300), b.communicate(timeout=300)
    codes = sorted([a.returncode, b.returncode])
    assert codes == [0, 2], (a.returncode, ra[1][-1500:], b.returncode, rb[1][-1500:])
    refused = ra[1] if a.returncode == 2 else rb[1]
    assert "another exo-opt run" in refused and "Traceback" not in refused
    assert _rows(out / "results.csv") == list(range(50 * 50))
    ok = ra[0] if a.returncode == 0 else rb[0]
    assert "2500 points (2500 ok" in ok


def test_resume_after_kill_9_is_not_blocked_by_a_stale_lock(tmp_path):
    """A kill -9 leaves the lock file but not the lock: the next --resume runs at once and finishes."""
    cfg, out = _springs_config(tmp_path, 10), tmp_path / "out"
    first = _start(cfg, out)
    _wait_rows(out / "results.csv", 0)
    first.kill()
    first.wait()
    p = exo("sweep", cfg, "--out", out, "--workers", "1", "--no-progress", "--resume")
    assert p.returncode == 0, p.stderr
    assert _rows(out / "results.csv") == list(range(100))


def test_resume_where_results_csv_is_a_folder(tmp_path):
    """Issue 26 item 10: `--resume` where results.csv is a folder: one line, exit 2 (was IsADirectoryError)."""
    cfg, out = _springs_config(tmp_path, 2), tmp_path / "out"
    (out / "results.csv").mkdir(parents=True)
    p = exo("sweep", cfg, "--out", out, "--workers", "1", "--no-progress", "--resume")
    one_line_refusal(p, "results.csv", "is a folder")


# ---------------------------------------------------------------- item 9: a killed study leaves no process behind

def _session_members(sid: int) -> list[int]:
    """Pids of live (non-zombie) processes in session `sid` (from /proc/PID/stat)."""
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2:].split()
        if fields[0] != "Z" and int(fields[3]) == sid:
            pids.append(int(d.name))
    return pids


def _read_to_eof(p, deadline):
    """stderr of `p` once both its pipes reach EOF; AssertionError if some process still holds them at deadline."""
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(p.stdout, selectors.EVENT_READ)
    sel.register(p.stderr, selectors.EVENT_READ)
    err = b""
    while sel.get_map():
        left = deadline - time.monotonic()
        assert left > 0, "a process of the killed study still holds its stdout/stderr"
        for key, _ in sel.select(timeout=left):
            data = os.read(key.fileobj.fileno(), 65536)
            if not data:
                sel.unregister(key.fileobj)
            elif key.fileobj is p.stderr:
                err += data
    return err.decode()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_killed_parallel_study_leaves_no_process_and_no_staging(tmp_path, sig):
    """Issue 26 item 9: `exo-opt study ntu4,lan,cramer --jobs 2` killed (SIGTERM as `timeout` sends, or SIGKILL)
    to its pid: within 2 s no forkserver, worker or resource tracker is left holding stdout (a reader of the
    pipe gets EOF), no leaked-semaphore warning, and no `.tmp-*` staging folder survives SIGTERM (after SIGKILL a
    worker cleans its own staging folder before it exits)."""
    out = tmp_path / "reports"
    p = subprocess.Popen([sys.executable, "-m", "exo_opt", "study", "ntu4,lan,cramer", "--jobs", "2", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, start_new_session=True)
    try:
        time.sleep(6)  # workers started, studies computing
        assert p.poll() is None, p.stderr.read().decode()
        assert len(_session_members(p.pid)) >= 3  # the parent, the fork server and workers
        os.kill(p.pid, sig)
        t0 = time.monotonic()
        err = _read_to_eof(p, deadline=t0 + 10)  # EOF only when every holder of the pipes has exited
        waited = time.monotonic() - t0
        p.wait(timeout=5)
        assert waited < 2.5, waited
        time.sleep(0.3)
        assert _session_members(p.pid) == []
        assert "Traceback" not in err, err
        if sig == signal.SIGTERM:  # after SIGKILL the resource tracker rightly reports (and removes) the semaphores
            assert "leaked" not in err, err
            assert "interrupted by SIGTERM" in err and p.returncode == 128 + signal.SIGTERM, (p.returncode, err)
        assert not list(out.glob(".tmp-*")), list(out.glob(".tmp-*"))
    finally:
        for pid in _session_members(p.pid):
            os.kill(pid, signal.SIGKILL)


def test_second_writer_of_a_study_folder_is_refused(tmp_path):
    """Issue 26 item 1 for studies: while another run holds a study's report folder, `exo-opt study` is refused
    with one line before computing (the lock is the one a running study takes)."""
    from exo_opt.files import FolderLock

    out = tmp_path / "reports"
    out.mkdir()
    with FolderLock(out, "test", ".cramer.exo-opt.lock"):
        p = exo("study", "cramer", "--out", out)
    one_line_refusal(p, "another exo-opt run", "study cramer")
    assert not (out / "cramer").exists()


# ---------------------------------------------------------------- item 10: tracebacks become one line

@pytest.fixture
def loop(tmp_path):
    """a.toml -> b.toml -> a.toml, a symlink loop."""
    (tmp_path / "a.toml").symlink_to("b.toml")
    (tmp_path / "b.toml").symlink_to("a.toml")
    return tmp_path / "a.toml"


def _refused(cli, *argv, words=()):
    code, out, err = cli(*argv)
    assert code == 2, (code, err)
    assert len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)
    return err


def test_symlink_loop_as_design_sweep_config_animate_and_study_out(cli, loop, tmp_path):
    """Issue 26 item 10: a symlink loop given as a design file, a [model] file, a sweep config's model, to
    animate and as `study --out`: one line naming it a symlink loop (was RuntimeError: Symlink loop)."""
    words = ("symlink loop", "a.toml")
    _refused(cli, "design", "check", loop, words=words)
    _refused(cli, "size", loop, words=words)
    _refused(cli, "animate", loop, "--motion", "raise", "--out", tmp_path / "x.html", words=words)
    _refused(cli, "study", "cramer", "--out", loop, words=words)
    _refused(cli, "torques", "glowinski9", "--motion-file", loop, words=words)
    design = tmp_path / "d.toml"
    design.write_text(Path(PLANAR).read_text().replace('file = "planar_arm.urdf"', 'file = "a.toml"'))
    _refused(cli, "design", "check", design, words=("[model].file",) + words)
    cfg = tmp_path / "cfg.toml"
    cfg.write_text('[sweep]\ntask = "torques"\nmodel = "a.toml"\n[sweep.grid]\nbody_mass_kg = [60, 70]\n')
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", words=("[sweep].model",) + words)
    cfg.write_text('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nmotion_file = "a.toml"\n')
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", words=("motion_file",) + words)


def test_device_and_loop_are_not_reported_missing(cli, loop):
    """Smaller list: /dev/null and a symlink loop were reported as "does not exist"."""
    err = _refused(cli, "design", "check", "/dev/null", words=("/dev/null", "is a device"))
    assert "does not exist" not in err
    err = _refused(cli, "torques", "glowinski9", "--motion-file", "/dev/null")
    assert "is a device" in err and "does not exist" not in err


BIG = "9" * 400


def test_400_digit_integers_in_json_and_toml(cli, tmp_path):
    """Issue 26 item 10: a 400-digit integer in a parts or motion JSON (and in a design or sweep config TOML, and
    1e400 which JSON's parser turns into infinity): one line naming the file and key (was OverflowError)."""
    parts = tmp_path / "parts.json"
    parts.write_text('{"upper_link": {"mass_kg": %s}}' % BIG)
    _refused(cli, "torques", PLANAR, "--motion", "raise", "--parts-file", parts, words=("parts.json", "400 digits"))
    motion = tmp_path / "m.json"
    for dur in (BIG, "1e400"):
        motion.write_text('{"name": "m", "duration_s": %s, "start_deg": {"shoulder": 0, "elbow": 0}, '
                          '"end_deg": {"shoulder": 10, "elbow": 10}}' % dur)
        _refused(cli, "torques", PLANAR, "--motion-file", motion, words=("m.json",))
    design = tmp_path / "big.toml"
    design.write_text(Path(PLANAR).read_text().replace("mass_kg = 0.8 ", f"mass_kg = {BIG} ")
                      .replace('"planar_arm.urdf"', f'"{Path(PLANAR).parent / "planar_arm.urdf"}"'))
    _refused(cli, "design", "check", design, words=("actuators[0].mass_kg", "400 digits"))
    cfg = tmp_path / "c.toml"
    cfg.write_text(f'[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.grid]\npayload_kg = [1, {BIG}]\n')
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", words=("payload_kg[1]", "400 digits"))
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- item 11: the whole config checked before any point

@pytest.mark.parametrize("task", ["torques", "timing"])
@pytest.mark.parametrize("body,words", [
    ('timing = "toppra"\nduration_s = 2.0\nmax_acc_rad_s2 = 5.0', ("duration", "toppra")),
    ('timing = "toppra"\nmax_acc_rad_s2 = 5.0\nmax_jerk_rad_s3 = 50.0', ("jerk", "toppra")),
    ('timing = "toppra"', ("acceleration limit",)),
], ids=["toppra+duration", "toppra+jerk", "toppra-no-acc"])
def test_sweep_timing_combinations_refused_before_any_point(cli, tmp_path, task, body, words):
    """Issue 26 item 11: a config whose timing cannot run is refused as a whole (one line, exit 2, no folder),
    not run point by point into error rows (exit 1, folder written)."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(f'[sweep]\ntask = "{task}"\nmodel = "glowinski9"\n[sweep.fixed]\nmotion = "variant1"\n{body}\n'
                   '[sweep.grid]\nsamples = [21, 31]\n')
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", "--workers", "1", "--no-progress",
             words=("point 0",) + words)
    assert not (tmp_path / "o").exists()


def test_sweep_unknown_subject_refused_before_any_point(cli, tmp_path):
    """Issue 26 item 11: `subject = ["giant", "male_p50"]` exited 0 with an error row; now refused, naming the
    value and the names that exist."""
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.grid]\nsubject = ["giant", "male_p50"]\n')
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", "--workers", "1", "--no-progress",
             words=("subject[0]", "'giant'", "male_p50"))
    assert not (tmp_path / "o").exists()


def test_sweep_timing_check_passes_valid_configs(cli, tmp_path):
    """The up-front check refuses only what cannot run: toppra with an acceleration limit runs every point."""
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "timing"\nmodel = "glowinski9"\n[sweep.fixed]\nmotion = "variant1"\n'
                   'timing = "toppra"\nmax_acc_rad_s2 = 5.0\n[sweep.grid]\nsamples = [21, 31]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--workers", "1", "--no-progress")
    assert code == 0 and "2 points (2 ok" in out, (code, out, err)


# ---------------------------------------------------------------- item 8: every ROM corner inside Table 2's travel

@pytest.mark.parametrize("tp", [-20, 75])
@pytest.mark.parametrize("ty", [-40, 70])
def test_lan_linkage_every_rom_corner_is_answered(cli, tp, ty):
    """Issue 26 item 8: `exo-opt linkage lan --theta-p -20 --theta-y 0` (in_rom) was refused because D_p =
    -23.6706 mm lies outside Table 2's printed -23.67 mm; the travel is compared at the table's printed precision
    (0.01 mm), so every ROM corner (and edge midpoint) is answered, in_rom and in_stroke true."""
    for y in (ty, 0):
        code, out, err = cli("linkage", "lan", "--theta-p", tp, "--theta-y", y, "--json")
        assert code == 0, err
        res = json.loads(out)
        assert res["in_rom"] and res["in_stroke"], res


def test_lan_whole_rom_box_inside_table2_travel_and_beyond_refused():
    """Every pose of the ROM box (dense grid, edges included) is in the travel at Table 2's precision; the window
    is not widened beyond half a printed unit: 0.01 mm past an end is outside."""
    import numpy as np

    from exo_opt.devices.lan import mechanism as lan

    d = lan.table2_design()
    for tp in np.linspace(*lan.ROM_THETA_P_DEG, 39):
        for ty in np.linspace(*lan.ROM_THETA_Y_DEG, 45):
            st = lan.solve_inverse(d, np.radians(tp), np.radians(ty))
            assert lan.in_stroke(st), (tp, ty, st.D_p, st.D_y)
    st = lan.solve_inverse(d, np.radians(-20.0), 0.0)
    assert abs(st.D_p / lan.MM - (-23.6706)) < 1e-3  # the seed's corner, printed -23.67 in Table 2
    past = lan.solve_forward(d, (lan.TABLE2_D_P_MM[0] - 0.01) * lan.MM, st.D_y)
    assert not lan.in_stroke(past)


# ---------------------------------------------------------------- item 6: a <mimic> joint is refused, named

@pytest.fixture
def mimic_design(tmp_path):
    """The planar arm whose elbow mimics the shoulder (Drake registers a coupler constraint for it)."""
    urdf = Path(PLANAR).with_suffix(".urdf").read_text().replace(
        '<limit lower="0" upper="2.618" effort="100" velocity="4"/>',
        '<limit lower="0" upper="2.618" effort="100" velocity="4"/>\n    <mimic joint="shoulder" multiplier="1.0"/>')
    assert "<mimic" in urdf
    (tmp_path / "planar_arm.urdf").write_text(urdf)
    design = tmp_path / "arm.toml"
    design.write_text(Path(PLANAR).read_text())
    return design


@pytest.mark.parametrize("argv", [("design", "check"), ("torques", "{d}", "--motion", "raise"), ("size", "{d}"),
                                  ("animate", "{d}", "--motion", "raise", "--out", "{t}/x.html")],
                         ids=["design", "torques", "size", "animate"])
def test_mimic_joint_is_refused_naming_it(cli, mimic_design, tmp_path, argv):
    """Issue 26 item 6: `torques` on an arm whose elbow mimics the shoulder treated the elbow as independent
    (the motion broke the coupling, the torques were those of two free joints). Honouring the coupling would
    need a reduced joint space in every motion, timing law and sizing: refused instead, naming the joint and the
    joint it mimics, before anything is computed or written."""
    args = [a.format(d=mimic_design, t=tmp_path) for a in argv]
    if args == ["design", "check"]:
        args.append(str(mimic_design))
    err = _refused(cli, *args, words=("'elbow'", "mimics 'shoulder'", "<mimic>"))
    assert "planar_arm.urdf" in err
    assert not (tmp_path / "x.html").exists()


# ---------------------------------------------------------------- item 7: a prismatic joint in its own units

@pytest.fixture
def slider_design(tmp_path):
    """The planar arm with a prismatic elbow (a slider along the upper link, 0..200 mm) and motions in mm."""
    urdf = Path(PLANAR).with_suffix(".urdf").read_text().replace(
        '''<joint name="elbow" type="revolute">
    <parent link="upper_link"/>
    <child link="lower_link"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.618" effort="100" velocity="4"/>''', '''<joint name="elbow" type="prismatic">
    <parent link="upper_link"/>
    <child link="lower_link"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="100" velocity="4"/>''')
    assert 'type="prismatic"' in urdf
    (tmp_path / "arm.urdf").write_text(urdf)
    text = (Path(PLANAR).read_text().replace('"planar_arm.urdf"', '"arm.urdf"')
            .replace("start_deg = { shoulder = -90, elbow = 0 }", "start_deg = { shoulder = -90 }\nstart_mm = { elbow = 0 }")
            .replace("end_deg = { shoulder = 0, elbow = 90 }", "end_deg = { shoulder = 0 }\nend_mm = { elbow = 150 }")
            .replace("start_deg = { shoulder = -30, elbow = 90 }", "start_deg = { shoulder = -30 }\nstart_mm = { elbow = 150 }")
            .replace("end_deg = { shoulder = 20, elbow = 10 }", "end_deg = { shoulder = 20 }\nend_mm = { elbow = 10 }"))
    assert text.count("_mm = { elbow") == 4
    design = tmp_path / "arm.toml"
    design.write_text(text)
    return design


def test_prismatic_json_units_per_joint(cli, slider_design):
    """Issue 26 item 7: `torques --json` labelled the slider's q, v, tau rad, rad/s, N·m: each joint now has its
    units (joint_units), `units` says so, and the speed caps split into max_velocity_rad_s / max_velocity_m_s."""
    code, out, err = cli("torques", slider_design, "--motion", "raise", "--samples", "11", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["joint_units"]["elbow"] == {"q": "m", "v": "m/s", "a": "m/s^2", "tau": "N"}
    assert res["joint_units"]["shoulder"]["tau"] == "N*m"
    assert "per joint" in res["units"]["tau"]
    assert set(res["timing"]["max_velocity_rad_s"]) == {"shoulder"}
    assert set(res["timing"]["max_velocity_m_s"]) == {"elbow"}
    # the slider moves 150 mm: its q ends at 0.150 m (not radians(150))
    assert res["q"][-1][1] == pytest.approx(0.150, abs=1e-12)


def test_prismatic_speed_cap_is_its_own_key_and_messages_say_m_s(cli, slider_design):
    """Issue 26 item 7: [limits] max_velocity_rad_s (3.0 in the example) was applied to the slider as 3 m/s; it
    caps the revolute joints only, max_velocity_m_s the prismatic ones, and a refusal names m/s, not rad/s."""
    code, out, err = cli("torques", slider_design, "--motion", "raise", "--samples", "11", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["timing"]["max_velocity_rad_s"]["shoulder"] == 3.0
    assert res["timing"]["max_velocity_m_s"]["elbow"] == 4.0  # the URDF's own slider limit, not the 3 rad/s cap
    text = slider_design.read_text().replace("max_velocity_rad_s = 3.0", "max_velocity_rad_s = 3.0\nmax_velocity_m_s = 0.1")
    slider_design.write_text(text)
    # the raise moves the slider 0.15 m in 1.5 s; its cosine law (eq. 15 of the Glowinski seed) peaks at 2 dq / T = 0.2 m/s
    err = _refused(cli, "torques", slider_design, "--motion", "raise", words=("elbow needs 0.2 m/s", "elbow=0.1 m/s", "at least 3 s"))
    assert "rad/s" not in err


def test_prismatic_text_tables_name_newtons(cli, slider_design):
    """The text outputs say N for the slider's effort (torques' table, design check's static holding force)."""
    code, out, err = cli("torques", slider_design, "--motion", "raise", "--samples", "11")
    assert code == 0, err
    assert "elbow (N)" in out and "shoulder (N·m)" in out
    code, out, err = cli("design", "check", slider_design)
    assert code == 0, err
    assert "force (N, prismatic joints)" in out


# ---------------------------------------------------------------- smaller list: catalogs

def _catalog_error(tmp_path, old, new, count=1):
    from exo_opt.actuators.catalog import load_catalog
    from exo_opt.errors import ExoOptError
    from test_catalog import MINIMAL  # tests/ is on sys.path (rootdir conftest, no package)

    assert old in MINIMAL
    path = tmp_path / "bad_cat.toml"
    path.write_text(MINIMAL.replace(old, new, count))
    with pytest.raises(ExoOptError) as e:
        load_catalog(path)
    return str(e.value)


def test_catalog_motor_and_gearhead_sharing_an_id(tmp_path):
    """Smaller list: a motor and a gearhead sharing an id were accepted (the drive printed as "M1+M1")."""
    msg = _catalog_error(tmp_path, '[[gearhead]]\nid = "G1"', '[[gearhead]]\nid = "M1"')
    assert "'M1' names both a motor and a gearhead" in msg and "bad_cat.toml" in msg


def test_catalog_motor_of_mass_zero(tmp_path):
    """Smaller list: a motor with mass 0 was accepted and selected (it weighs nothing on the arm)."""
    msg = _catalog_error(tmp_path, 'mass = { value = 100, unit = "g" }', 'mass = { value = 0, unit = "g" }')
    assert "motor #1 'M1'" in msg and "'mass' must be positive" in msg


def test_catalog_fractional_stages_and_continuous_above_intermittent(tmp_path):
    """Smaller list: `stages = 2.5` and a continuous torque above the intermittent one were accepted."""
    msg = _catalog_error(tmp_path, 'stages = { value = 2, unit = "1" }', 'stages = { value = 2.5, unit = "1" }')
    assert "gearhead #1 'G1'" in msg and "'stages' (2.5) must be a whole number" in msg
    msg = _catalog_error(tmp_path, 'max_continuous_torque = { value = 2, unit = "Nm" }',
                         'max_continuous_torque = { value = 4, unit = "Nm" }')
    assert "'max_continuous_torque' (4 Nm) exceeds 'max_intermittent_torque' (3 Nm)" in msg


def test_packaged_mgdb_continuous_never_above_intermittent():
    """The 12 MGDB gearheads whose continuous torque exceeds the intermittent one keep the smaller as both."""
    from exo_opt.actuators.catalog import load_catalog

    cat = load_catalog()
    g = {x.id: x for x in cat.gearheads}
    assert g["MM_144410"].max_continuous_torque == g["MM_144410"].max_intermittent_torque == pytest.approx(0.1)
    assert all(x.max_continuous_torque <= x.max_intermittent_torque for x in cat.gearheads
               if x.max_continuous_torque is not None and x.max_intermittent_torque is not None)


# ---------------------------------------------------------------- smaller list: design files

def _design_variant(tmp_path, old, new, urdf_old=None, urdf_new=None):
    text = Path(PLANAR).read_text()
    assert old in text
    urdf = Path(PLANAR).with_suffix(".urdf").read_text()
    if urdf_old is not None:
        assert urdf_old in urdf
        urdf = urdf.replace(urdf_old, urdf_new)
    (tmp_path / "planar_arm.urdf").write_text(urdf)
    d = tmp_path / "d.toml"
    d.write_text(text.replace(old, new, 1))
    return d


def test_design_motion_without_end_pose(cli, tmp_path):
    """Smaller list: a motion without end_deg was accepted (every joint it names moved back to 0)."""
    d = _design_variant(tmp_path, "end_deg = { shoulder = 0, elbow = 90 }\n", "")
    _refused(cli, "design", "check", d, words=("[[motions]] #1 (raise)", "no end pose", "end_deg"))


def test_design_duration_with_toppra(cli, tmp_path):
    """Smaller list: duration_s with timing = "toppra" in a design was silently ignored (the CLI refuses it)."""
    d = _design_variant(tmp_path, 'timing = "toppra"\n', 'timing = "toppra"\nduration_s = 2.0\n')
    _refused(cli, "design", "check", d, words=("(reach).duration_s", "does not apply to timing 'toppra'"))


def test_design_weld_that_reroots_the_tree(cli, tmp_path):
    """Smaller list: weld = ["lower_link"] re-rooted the tree at the hand, so the payload there contributed nothing."""
    d = _design_variant(tmp_path, 'weld = ["base_link"]', 'weld = ["lower_link"]')
    _refused(cli, "design", "check", d, words=("weld 'lower_link'", "child of joint 'elbow'", "re-root"))


def test_urdf_revolute_joint_without_limit(cli, tmp_path):
    """Smaller list: a URDF revolute joint without <limit> was accepted as unlimited (URDF requires one)."""
    d = _design_variant(tmp_path, "[model]", "[model]", '<limit lower="0" upper="2.618" effort="100" velocity="4"/>', "")
    _refused(cli, "design", "check", d, words=("revolute joint 'elbow' has no <limit>", "continuous"))


# ---------------------------------------------------------------- smaller list: command-line values

def test_empty_option_values_are_not_defaults(cli):
    """Smaller list: `--manufacturer ''` and `--body-mass-kg ''` acted as the defaults; `--motions ,variant1`
    was accepted while `--manufacturer Maxon,,Faulhaber` was refused."""
    _refused(cli, "size", "glowinski9", "--manufacturer", "", words=("--manufacturer ''",))
    _refused(cli, "sweep", "glowinski9", "--body-mass-kg", "", words=("--body-mass-kg", "''"))
    _refused(cli, "sweep", "glowinski9", "--height-m", "", words=("--height-m", "''"))
    _refused(cli, "size", "glowinski9", "--motions", ",variant1", words=("--motions ',variant1'", "empty item"))
    _refused(cli, "size", "glowinski9", "--motions", "variant1,", words=("empty item",))


def test_spring_catalog_row_with_an_extra_cell(cli, tmp_path):
    """Smaller list: a spring CSV row with an extra column was accepted (the cells shift silently)."""
    f = tmp_path / "springs.csv"
    f.write_text("name,rate_N_per_mm\nA,1.5\nB,2.5,oops\n")
    _refused(cli, "springs", "ntu4", "--subject", "male", "--payload", "1", "--catalog", f,
             words=("row 3", "3 cells", "header has 2"))


def test_size_samples_over_the_selection_budget_refused_at_once(cli):
    """Smaller list: `size --samples 200000` passed the parser and was refused 6.6 s (here 37 s) later by the
    selection's budget of samples per joint over all motions; now at once, saying how many fit."""
    t0 = time.perf_counter()
    _refused(cli, "size", "glowinski9", "--samples", "200000", words=("--samples 200000", "or fewer"))
    assert time.perf_counter() - t0 < 5


def test_sweep_missing_config_is_reported_missing(cli, tmp_path):
    """Smaller list: `sweep missing.toml --out X` said "--out applies to a sweep config" (not: it does not exist)."""
    _refused(cli, "sweep", tmp_path / "missing.toml", "--out", tmp_path / "x", words=("missing.toml", "does not exist"))


def test_model_file_given_as_design(cli):
    """Smaller list: `torques x.urdf` said "not valid TOML"; it says a model file is not a design file."""
    _refused(cli, "torques", Path(PLANAR).with_suffix(".urdf"), "--motion", "raise",
             words=("is a model file (URDF/SDF), not a design file", "[model] file"))


def test_limit_and_need_printed_to_distinct_digits(cli):
    """Smaller list: `--max-tau z4=21.918` printed "z4 needs 21.92 N·m ... z4=21.92 N·m is below it"."""
    err = _refused(cli, "torques", "glowinski9", "--motion", "variant1", "--timing", "cosine", "--max-tau", "z4=21.918")
    import re

    need = re.search(r"needs ([0-9.]+) N·m", err).group(1)
    limit = re.search(r"z4=([0-9.]+) N·m is below it", err).group(1)
    assert need != limit and float(need) > float(limit) == 21.918, err


def test_parts_override_of_world(cli, tmp_path):
    """Smaller list: a parts override of `world` printed `np.float64(nan)`; it says the world has no mass."""
    f = tmp_path / "parts.json"
    f.write_text('{"world": {"mass_kg": 2}}')
    err = _refused(cli, "torques", PLANAR, "--motion", "raise", "--parts-file", f, words=("'world'", "fixed world"))
    assert "np.float64" not in err and "nan" not in err


def test_drive_beyond_no_load_speed_gives_no_torque_not_negative():
    """Smaller list: a drive "gives −0.4146 N·m" beyond its no-load speed; it gives no torque there."""
    from types import SimpleNamespace

    from exo_opt.motion.envelope import DriveEnvelope

    d = SimpleNamespace(drive_id="M+G", peak_torque=2.0, stall_torque=3.0, no_load_speed=1.0, speed_limit=5.0)
    env = DriveEnvelope.__new__(DriveEnvelope)
    object.__setattr__(env, "drives", (d,))
    object.__setattr__(env, "joints", ("j",))
    text = env.describe(0, 1.2)
    assert "gives no torque (beyond its no-load speed)" in text and "-0." not in text
    assert "gives 1.5 N·m at 0.5 rad/s" in env.describe(0, 0.5)


def test_optimal_default_jerk_limit_is_not_called_max_jerk(cli):
    """Smaller list: `optimal --duration 3600` was refused with "--max-jerk z4=..." the user never gave."""
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "optimal", "--duration", "3600",
                         "--samples", "21")
    if code == 0:  # the optimiser kept its default jerk limit: nothing to name
        return
    assert code == 2 and "--max-jerk z4" not in err and "default jerk limit" in err, err


def test_per_joint_winding_temperature_keeps_assumptions_in_size_json(cli):
    """Smaller list: a per-joint `--max-winding-C` dropped `assumptions` from `size --json`."""
    code, out, err = cli("size", "glowinski9", "--json", "--samples", "51", "--max-winding-C", "z4=100")
    assert code == 0, err
    res = json.loads(out)
    assert res["assumptions"]["statements"] and res["assumptions"]["joints_with_their_own"] == ["z4_shoulder_flexion"]
    assert res["joints"]["z4_shoulder_flexion"]["assumptions"]["max_winding_C"] == 100.0
    assert all("assumptions" not in v for k, v in res["joints"].items() if k != "z4_shoulder_flexion")


def test_lan_sea_instability_masses_stated_as_computed():
    """Smaller list: sea.py said yaw becomes unstable without the feedforward above "about 2,500 kg" while
    closed_loop gives spectral radius 1.0000032 at 1,100 kg. The thresholds (bisection of the sampled loop's
    spectral radius, Table 4 gains, PID alone) are 153.6 kg (pitch) and 1,087 kg (yaw); the docstring states
    them to the digits it prints."""
    from dataclasses import replace

    from scipy.optimize import brentq

    from exo_opt.devices.lan import sea

    def margin(axis, m):
        g = replace(sea.TABLE4[axis], force_feedforward=False)
        return sea.closed_loop(sea.SeaAxis(axis, m), g).spectral_radius - 1.0

    pitch = brentq(lambda m: margin("pitch", m), 100.0, 200.0, xtol=1e-2)
    yaw = brentq(lambda m: margin("yaw", m), 500.0, 2000.0, xtol=1e-1)
    assert margin("yaw", 1100.0) > 0 > margin("yaw", 1000.0)
    doc = " ".join(sea.__doc__.split())
    assert f"pitch above about {round(pitch):d} kg" in doc, pitch
    assert f"yaw above about {round(yaw, -1):,.0f} kg" in doc, yaw


def test_lan_actuator_selection_says_it_is_non_strict():
    """Smaller list: the lan actuator selection runs strict: false (RMS, force-speed and speed unverified) without
    saying so beside its tables; each table's heading now says so (the strict result follows the tables)."""
    from exo_opt.devices.lan.dynamics_study import selection_heading

    s = {"rom_travel_mm": {"pitch": 63.0, "yaw": 65.4}}
    for scen in ("experiments", "experiments + whole ROM"):
        text = selection_heading(scen, s)
        assert text.startswith(scen) and "non-strict selection (strict: false" in text and "unverified" in text
    assert "yaw 65.40 mm" in selection_heading("experiments + whole ROM", s)


# ---------------------------------------------------------------- properties (hypothesis)

from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=-10**400, max_value=10**400))
def test_json_integers_read_or_refused_by_their_size(tmp_path_factory, n):
    """Any integer in a JSON input: read exactly when it has at most 309 digits (then it converts to a float or
    overflows to inf, which the value checks refuse), else one ExoOptError naming the file; never OverflowError."""
    from exo_opt.errors import ExoOptError
    from exo_opt.files import MAX_NUMBER_DIGITS, read_json

    p = tmp_path_factory.mktemp("j") / "n.json"
    p.write_text('{"x": %d}' % n)
    if len(str(abs(n))) <= MAX_NUMBER_DIGITS:
        assert read_json(p, "parts file") == {"x": n}
    else:
        with pytest.raises(ExoOptError, match="n.json"):
            read_json(p, "parts file")


@settings(max_examples=80, deadline=None)
@given(st.floats(min_value=-30.0, max_value=45.0, allow_nan=False))
def test_lan_stroke_window_at_printed_precision(d_mm):
    """in_stroke is exactly Table 2's window widened by half its printed unit (0.005 mm), for any D_p."""
    from types import SimpleNamespace

    from exo_opt.devices.lan import mechanism as lan

    from hypothesis import assume

    lo, hi = lan.TABLE2_D_P_MM
    assume(min(abs(d_mm - (lo - 0.005)), abs(d_mm - (hi + 0.005))) > 1e-9)  # mm -> m -> mm rounds at the very edge
    st_ = SimpleNamespace(D_p=d_mm * lan.MM, D_y=0.0)
    assert lan.in_stroke(st_) == (lo - 0.005 <= d_mm <= hi + 0.005)


# ---------------------------------------------------------------- found by the fresh hostile pass

def test_deeply_nested_toml_is_one_line(cli, tmp_path):
    """Hostile pass: 2,000 nested arrays in a TOML file made tomllib raise RecursionError (a traceback) in every
    TOML reader: design files, catalogs, sweep configs."""
    f = tmp_path / "nested.toml"
    f.write_text("a = " + "[" * 2000 + "]" * 2000 + "\n")
    _refused(cli, "design", "check", f, words=("nested too deeply",))
    _refused(cli, "catalog", "list", "--catalog", f, words=("nested too deeply",))
    _refused(cli, "sweep", f, "--out", tmp_path / "o", words=("nested too deeply",))
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\npayload_kg = ' + "[" * 2000 + "]" * 2000 + "\n")
    _refused(cli, "sweep", cfg, "--out", tmp_path / "o", words=("nested too deeply",))


def test_empty_motion_name_is_an_unknown_motion(cli):
    """Hostile pass: `--motion ''` fell through to the motion-file branch (TypeError traceback)."""
    _refused(cli, "torques", PLANAR, "--motion", "", words=("unknown motion ''", "raise, reach"))


@pytest.mark.parametrize("argv", [("torques", "{p}", "--motion", "raise"), ("design", "check", "{p}.toml"),
                                  ("sweep", "{p}.toml")], ids=["torques", "design", "sweep"])
def test_path_too_long_for_the_file_system(cli, argv):
    """Hostile pass: a 5,000-character path made Path.is_dir raise OSError ENAMETOOLONG (a traceback)."""
    long = "a" * 5000
    _refused(cli, *[a.format(p=long) for a in argv], words=("too long for the file system", "characters"))


def test_byte_order_mark_in_design_and_json(cli, tmp_path):
    """Hostile pass: a UTF-8 byte-order mark (what Windows editors write) made a valid design "not valid TOML
    (Invalid statement at line 1, column 1)"; the mark is not syntax: the file reads as without it."""
    d = tmp_path / "d.toml"
    d.write_text("\ufeff" + Path(PLANAR).read_text().replace('"planar_arm.urdf"', f'"{Path(PLANAR).with_suffix(".urdf")}"'))
    code, out, err = cli("design", "check", d)
    assert code == 0, err
    m = tmp_path / "m.json"
    m.write_text("\ufeff" + json.dumps({"name": "m", "duration_s": 1.0, "start_deg": {"shoulder": 0, "elbow": 0},
                                        "end_deg": {"shoulder": 30, "elbow": 30}}))
    code, out, err = cli("torques", PLANAR, "--motion-file", m, "--samples", "11")
    assert code == 0, err


def test_out_empty_is_not_the_current_folder(cli, tmp_path):
    """Hostile pass: `sweep CONFIG --out ''` wrote results.csv into the current folder (Path('') is '.')."""
    cfg = _springs_config(tmp_path, 2)
    _refused(cli, "sweep", cfg, "--out", "", words=("--out", "empty"))
    _refused(cli, "study", "cramer", "--out", "", words=("--out", "empty"))


def test_resume_over_a_file_that_is_no_sweeps_results(cli, tmp_path):
    """Hostile pass: `--resume` over a results.csv without a single newline (binary junk) took it for a partial
    line of a killed run and replaced it silently; this writer's header goes in whole, so it is refused."""
    cfg, out = _springs_config(tmp_path, 2), tmp_path / "o"
    out.mkdir()
    (out / "results.csv").write_bytes(b"\xff\x00garbage")
    _refused(cli, "sweep", cfg, "--out", out, "--workers", "1", "--no-progress", "--resume",
             words=("not a sweep's results.csv",))
    assert (out / "results.csv").read_bytes() == b"\xff\x00garbage"


def test_sweep_size_motions_checked_before_any_point(cli, tmp_path):
    """Hostile pass: the size task's `motions = ",variant1"` ran (empty item dropped) and an unknown motion gave
    error rows; both are refused with the config, as `size --motions` refuses them."""
    cfg = tmp_path / "c.toml"
    for value, word in ((",variant1", "empty item"), ("nope", "unknown motion 'nope'")):
        cfg.write_text(f'[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nmotions = "{value}"\n')
        _refused(cli, "sweep", cfg, "--out", tmp_path / "o", "--workers", "1", "--no-progress", words=(word,))
        assert not (tmp_path / "o").exists()
