"""Sweeps run: each task against its engine's public function, error rows, the local pool, the CSV."""

import math

import pytest

from exo_opt.devices import LOADER, sweep_tasks
from exo_opt.devices import builtin_designs
from exo_opt.paths import REPO_ROOT
from exo_opt.sweeps import make_plan, parse_config, run_sweep
from exo_opt.sweeps.task import Param, Task, run_chunk

PLANAR = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"


def plan(text, base=None):
    return make_plan(parse_config(text, (base or REPO_ROOT) / "c.toml"), sweep_tasks(), LOADER,
                     tuple(builtin_designs()))


def rows(text, **kw):
    return run_sweep(plan(text), None, progress=False, **{"workers": 1, **kw}).rows


def test_torques_task_equals_the_pipeline_with_the_payload_set_by_a_parts_override():
    from exo_opt.design import load_design
    from exo_opt.pipeline import torques

    out = rows(f'[sweep]\ntask = "torques"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "raise"\nsamples = 101\n'
               '[sweep.grid]\npayload_kg = [0.5, 2.0]\n')
    d = load_design(PLANAR)
    for r in out:
        assert r["status"] == "ok", r["error"]
        # oracle: the same mass through the pipeline's own part overrides (a different code path)
        ts = torques(d, d.motion("raise"), samples=101, overrides={"payload": {"mass_kg": r["payload_kg"]}})
        for k, j in enumerate(ts.joints):
            label = {a.joint: a.label for a in d.actuators}.get(j, j)
            assert r[f"peak_tau_{label}_Nm"] == pytest.approx(ts.peak_abs_tau[k], rel=1e-12)
            assert r[f"rms_tau_{label}_Nm"] == pytest.approx(ts.rms_tau[k], rel=1e-12)
        assert r["motion_time_s"] == pytest.approx(1.5)
    # statics: 1.5 kg more at the tip (0.25 m from the elbow) adds at least its weight moment at the elbow
    assert out[1]["peak_tau_elbow_Nm"] - out[0]["peak_tau_elbow_Nm"] >= 1.5 * 9.81 * 0.25 * math.cos(0) - 1e-9


def test_timing_task_toppra_is_faster_with_more_acceleration_and_keeps_its_limits():
    out = rows(f'[sweep]\ntask = "timing"\nmodel = "{PLANAR}"\n[sweep.fixed]\nmotion = "reach"\n'
               '[sweep.grid]\nmax_acc_rad_s2 = [2.0, 8.0]\n')
    slow, fast = out
    assert slow["status"] == fast["status"] == "ok"
    assert fast["motion_time_s"] < slow["motion_time_s"]
    for r in out:  # the limit the output reports is the limit it keeps (toppra's tolerance)
        for j in ("shoulder", "elbow"):
            assert r[f"peak_acc_{j}_rad_s2"] <= r["max_acc_rad_s2"] * (1 + 1e-3)
            assert r[f"peak_vel_{j}_rad_s"] <= 3.0 * (1 + 1e-6)


def test_size_task_columns_are_exo_opt_size_json_and_bigger_people_need_more_torque(cli):
    import json

    from exo_opt.devices.glowinski9 import model as g9
    from exo_opt.sweeps.tasks import SIZE_JOINT_KEYS, SIZE_JOINT_TEXTS, SIZE_TOTAL_KEYS, joint_column

    assert [joint_column(k, "z4") for k in ("peak_required_Nm", "mass_kg", "reflected_inertia_kg_m2", "margin")] == \
        ["peak_required_z4_Nm", "mass_z4_kg", "reflected_inertia_z4_kg_m2", "margin_z4"]  # the label before the unit

    out = rows('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 101\n'
               '[sweep.grid]\nsubject = ["female_p05", "male_p95"]\n')
    small, big = out
    assert small["status"] == big["status"] == "ok", (small["error"], big["error"])
    for j in ("z2", "z3", "z4", "z5"):
        assert big[f"peak_required_{j}_Nm"] > small[f"peak_required_{j}_Nm"]
    ref = rows('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 101\n'
               f'body_mass_kg = {g9.REFERENCE_BODY_MASS_KG!r}\nheight_m = {g9.REFERENCE_HEIGHT_M!r}\n')[0]
    code, text, err = cli("size", "glowinski9", "--samples", 101, "--json")
    assert code == 0, err
    obj = json.loads(text)
    joint_fields = {k for j in obj["joints"].values() for k in j}
    # every field of the JSON is a column (a new field fails here until the task carries it)
    # (constraints, assumptions, manufacturers: the point's own parameters; top: the ranking, its first the drive)
    assert joint_fields <= {*SIZE_JOINT_KEYS, *SIZE_JOINT_TEXTS, "axis", "margins", "top", "constraints",
                            "assumptions", "manufacturers", "requirements"}, joint_fields
    assert {k for k, v in obj.items() if isinstance(v, (int, float)) and not isinstance(v, bool)} <= \
        {*SIZE_TOTAL_KEYS, "seconds", "ambient_C", "schema_version", "nodes",
         "mass_without_requirements_kg"}  # wall time; parameters; size's comparison figure (a second sizing)
    for k in SIZE_TOTAL_KEYS:
        assert ref[k] == pytest.approx(obj[k], abs=1e-12)
    for j in obj["joints"].values():
        a = j["axis"]
        for key in SIZE_JOINT_KEYS:
            want = j[key]
            got = ref[joint_column(key, a)]
            assert got == (pytest.approx(want, rel=1e-9, abs=1e-12) if isinstance(want, float) else want), (key, a)
        for check, m in j["margins"].items():
            assert ref[f"margin_{check}_{a}"] == pytest.approx(m, rel=1e-9, abs=1e-12)
        assert (ref[f"unverified_{a}"] or "") == "; ".join(f"{c}: {', '.join(f)}" for c, f in j["unverified"].items())
        assert (ref[f"notes_{a}"] or "") == "; ".join(j["notes"])
        assert (ref[f"excluded_{a}"] or "") == "; ".join(f"{why}: {n}" for why, n in j.get("excluded", {}).items())


def test_springs_task_equals_exo_opt_springs_and_infeasible_points_are_error_rows(cli):
    import json

    out = rows('[sweep]\ntask = "springs"\n[sweep.fixed]\nsubject = "female"\n[sweep.grid]\npayload_kg = [2, 40]\n')
    ok, bad = out
    code, text, err = cli("springs", "ntu4", "--subject", "female", "--payload", 2, "--json")
    ref = json.loads(text)
    assert ok["status"] == "ok"
    for k, v in ref["springs_N_per_mm"].items():
        assert ok[f"{k}_N_per_mm"] == v
    for ex, lengths in ref["adjustments_mm"].items():
        for k, v in lengths.items():
            assert ok[f"{ex}_{k}_mm"] == pytest.approx(v, abs=1e-12)
    assert ok["max_torque_error_Nm"] < 1e-9  # springs reproduce the free weight on the Drake model
    assert bad["status"] == "error" and "no catalog spring" in bad["error"]
    assert all(bad[c] is None for c in ("K1_N_per_mm", "curl_l_SA3_mm"))


def test_lan_task_equals_exo_opt_linkage_lan(cli):
    import json

    r = rows('[sweep]\ntask = "lan"\n[sweep.fixed]\ntheta_p_deg = 30\ntheta_y_deg = 20\nfp_N = 150\n')[0]
    code, text, err = cli("linkage", "lan", "--theta-p", 30, "--theta-y", 20, "--fp", 150, "--json")
    ref = json.loads(text)
    for k in ("D_p_mm", "D_y_mm", "tau_p_Nm", "tau_y_Nm", "theta_7_deg"):
        assert r[k] == pytest.approx(ref[k], rel=1e-12, abs=1e-12)
    assert r["nearest_singularity"] == ref["nearest_singularity"]["name"]
    beyond = rows('[sweep]\ntask = "lan"\n[sweep.fixed]\ntheta_p_deg = -40\ntheta_y_deg = 0\n')[0]
    assert beyond["status"] == "error" and "singularity" in beyond["error"]


# a task whose run raises for some points: defined here, run in this process
def _flaky_setup(model, loader):
    class S:
        parameters = (Param("x", "float", "a number"),)
        columns = ("y",)
        headline = ("y",)

        def check(self, names):
            pass
    return S()


def _flaky_run(state, p):
    if p["x"] == 2.0:
        raise RuntimeError("boom at two")
    if p["x"] == 3.0:
        return {"y": float("nan")}
    return {"y": p["x"] ** 2}


FLAKY = Task("flaky", "test", f"{__name__}:_flaky_setup", f"{__name__}:_flaky_run", models=("test",))


def test_a_point_that_raises_or_returns_nan_is_an_error_row_and_the_sweep_goes_on(tmp_path):
    p = make_plan(parse_config('[sweep]\ntask = "flaky"\n[sweep.grid]\nx = [1, 2, 3, 4]\n', tmp_path / "c.toml"),
                  {"flaky": FLAKY})
    out = run_sweep(p, tmp_path / "out", workers=1, progress=False)
    got = [(r["x"], r["status"], r["y"], r["error"]) for r in out.rows]
    assert got == [(1.0, "ok", 1.0, ""), (2.0, "error", None, "RuntimeError: boom at two"),
                   (3.0, "error", None, "ValueError: result y is NaN"), (4.0, "ok", 16.0, "")]
    assert (tmp_path / "out" / "summary.md").exists() and (tmp_path / "out" / "config.toml").exists()
    assert run_chunk(FLAKY, "test", None, [(0, {"x": 2.0})]) == [(0, "error", "RuntimeError: boom at two")]


SPRING_GRID = ('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\ncheck_torques = false\n'
               '[sweep.grid]\npayload_kg = { start = 1, stop = 7, num = 25 }\ntbw_kg = { start = 45, stop = 120, num = 8 }\n'
               'upper_arm_mm = [260, 300, 340]\n')


@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_local_pool_gives_the_same_csv_as_this_process(tmp_path, monkeypatch, start):
    from exo_opt.sweeps import runner

    monkeypatch.setattr(runner, "START_METHOD", start)
    cfg = tmp_path / "c.toml"
    cfg.write_text(SPRING_GRID)
    from exo_opt.devices import plan_for

    p = plan_for(cfg)
    one = run_sweep(p, tmp_path / "one", workers=1, progress=False)
    two = run_sweep(p, tmp_path / "two", workers=2, progress=False)
    st = two.stats
    assert st.mode == "pool" and st.workers == 2 and st.start == start
    assert (tmp_path / "one" / "results.csv").read_bytes() == (tmp_path / "two" / "results.csv").read_bytes()
    assert len(one.rows) == 600 and [r["point"] for r in one.rows] == list(range(600))
    # the accounting bench_sweeps.py prints: every point in exactly one chunk's span, inside the run; each worker's
    # CPU (a fork's from its fork, a fresh interpreter's with its imports and state)
    assert sum(n for *_, n in st.spans) == 600 and all(0 <= a <= b <= st.seconds + 0.05 for _, a, b, _ in st.spans)
    import os

    workers = {pid for pid, *_ in st.spans} - {os.getpid()}
    # usually both share the points; on a loaded machine one may finish these ~0.3 s of work before the other is ready
    assert 1 <= len(workers) <= 2 and set(st.worker_cpu_s) == workers and workers <= set(st.ready_s)
    assert all(st.worker_cpu_s[w] >= st.ready_s[w][1] for w in workers)  # the total includes the start-up
    assert sum(st.worker_cpu_s.values()) >= 0.5 * st.cpu_per_point_s * (600 - 1)  # the points' CPU is in it
    if start == "spawn":  # a fresh interpreter's start-up (Drake's import, the plant) costs CPU before it is ready
        assert all(cpu > 0.05 for _, cpu in st.ready_s.values())
    else:  # a fork is ready at once: its state was built here
        assert all(cpu < 0.05 for _, cpu in st.ready_s.values())


def test_automatic_mode_runs_a_short_sweep_here_and_says_why(cli, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.grid]\npayload_kg = [1, 2, 3, 4]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress")
    assert code == 0, err
    assert "in this process; no pool, too short to repay one" in out
    from exo_opt.devices import plan_for

    o = run_sweep(plan_for(cfg), None, progress=False)
    assert o.stats.mode == "inline" and o.stats.reason.startswith("automatic: no pool")


def test_existing_results_need_resume_and_a_different_config_is_refused(cli, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "springs"\n[sweep.grid]\npayload_kg = [1, 2]\n')
    out = tmp_path / "out"
    assert cli("sweep", cfg, "--out", out, "--workers", 1)[0] == 0
    code, _, err = cli("sweep", cfg, "--out", out)
    assert code == 2 and "give --resume" in err
    code, text, err = cli("sweep", cfg, "--out", out, "--resume", "--json")
    assert code == 0 and '"ran": 0' in text  # everything was finished
    cfg.write_text('[sweep]\ntask = "springs"\n[sweep.grid]\npayload_kg = [1, 3]\n')
    code, _, err = cli("sweep", cfg, "--out", out, "--resume")
    assert code == 2 and "different sweep's config" in err


def test_workers_are_capped_with_the_reason(cli, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[sweep]\ntask = "springs"\n[sweep.grid]\npayload_kg = [1, 2]\n')
    code, _, err = cli("sweep", cfg, "--out", tmp_path / "o", "--workers", 1000)
    assert code == 2 and "--workers 1000: at most" in err and "CPU" in err
    code, _, err = cli("sweep", cfg, "--out", tmp_path / "o", "--workers", 0)
    assert code == 2 and ">= 1" in err


def test_list_tasks(cli):
    code, out, err = cli("sweep", "--list-tasks")
    assert code == 0
    for name in ("torques", "timing", "size", "springs", "lan", "synth"):
        assert f"{name}:" in out
    assert "payload_kg" in out and "theta_p_deg" in out and "motor_force_N" in out


def _crash_run(state, p):
    import os

    if p["x"] == 2.0:
        os._exit(3)  # a hard crash (as a Drake abort would be): the worker process dies
    return {"y": p["x"] ** 2}




@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_a_point_that_kills_its_worker_gets_an_error_row_and_the_rest_finish(tmp_path, monkeypatch, start):
    import os

    from exo_opt.sweeps import runner

    monkeypatch.setattr(runner, "START_METHOD", start)

    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(REPO_ROOT / "tests"), os.environ.get("PYTHONPATH", "")]))
    import test_sweep_run  # noqa: F401 - the workers import this module by name

    crash = Task("crash", "test", "test_sweep_run:_flaky_setup", "test_sweep_run:_crash_run", models=("test",))
    p = make_plan(parse_config('[sweep]\ntask = "crash"\n[sweep.grid]\nx = [1, 2, 3, 4, 5, 6]\n', tmp_path / "c.toml"),
                  {"crash": crash})
    out = run_sweep(p, tmp_path / "out", workers=2, progress=False)
    got = {r["x"]: (r["status"], r["y"]) for r in out.rows}
    assert got.pop(2.0) == ("error", None)
    assert got == {x: ("ok", x * x) for x in (1.0, 3.0, 4.0, 5.0, 6.0)}
    assert "died (exit code 3)" in next(r["error"] for r in out.rows if r["x"] == 2.0)
    assert out.stats.start == start


def test_size_task_drive_options_are_exo_opt_size_options(cli):
    import json

    from exo_opt.sweeps.tasks import SIZE_JOINT_KEYS, joint_column

    r = rows('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\nmotions = "variant1"\n'
             'max_ratio = 200\nmanufacturer = "Maxon"\nsupply_V = 24\nmax_winding_C = 90\n')[0]
    assert r["status"] == "ok", r["error"]
    code, text, err = cli("size", "glowinski9", "--json", "--samples", 61, "--motions", "variant1", "--max-ratio", 200,
                          "--manufacturer", "Maxon", "--supply-V", 24, "--max-winding-C", 90)
    assert code == 0, err
    for j in json.loads(text)["joints"].values():
        assert j["ratio"] <= 200 and j["drive"].startswith("MM_")  # the filters acted
        for key in SIZE_JOINT_KEYS:
            want = j[key]
            assert r[joint_column(key, j["axis"])] == (pytest.approx(want, rel=1e-9, abs=1e-12)
                                                       if isinstance(want, float) else want), key
    bad = rows('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\nmax_winding_C = 20\n')[0]
    assert bad["status"] == "error" and "ambient" in bad["error"]


def test_size_task_without_counting_chooses_the_same_drives():
    text = ('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 61\n'
            '[sweep.grid]\nsubject = ["female_p05", "male_p95"]\ncount_feasible = [true, false]\n')
    counted_small, fast_small, counted_big, fast_big = rows(text)
    for counted, fast in ((counted_small, fast_small), (counted_big, fast_big)):
        assert counted["status"] == fast["status"] == "ok"
        for j in ("z2", "z3", "z4", "z5", "z6", "z7", "z8"):
            assert fast[f"drive_{j}"] == counted[f"drive_{j}"]
            assert fast[f"margin_{j}"] == pytest.approx(counted[f"margin_{j}"], rel=1e-9, abs=1e-12)
            assert fast[f"n_feasible_{j}"] is None and counted[f"n_feasible_{j}"] >= 1


def test_progress_off_a_terminal_is_one_line_per_5_percent(monkeypatch):
    import io

    from exo_opt.sweeps.runner import Progress

    monkeypatch.delenv("EXO_OPT_NO_PROGRESS", raising=False)
    out = io.StringIO()  # not a terminal: lines, not a bar
    bar = Progress(200, 0, "sweep t", stream=out)
    for _ in range(200):
        bar.update(1, 0)
    bar.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 20 and lines[0].startswith("sweep t: 10/200 points (5%)") and "200/200" in lines[-1]
    monkeypatch.setenv("EXO_OPT_NO_PROGRESS", "1")
    out = io.StringIO()
    bar = Progress(200, 0, "sweep t", stream=out)
    bar.update(200, 0)
    assert out.getvalue() == ""
