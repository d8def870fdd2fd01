"""Sweeps against hostile inputs (review of branch h-misc): bad files refused before any point, every point
failed = exit 1, plain messages, every timing law of `torques`."""

import json

import pytest

def write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def test_bad_catalog_refuses_the_config_before_any_point(cli, tmp_path):
    """A catalog with a winding limit of -400 degC: exit 2 with the catalog's message, not '0 ok, 1 error' exit 0."""
    from exo_opt.paths import REPO_ROOT

    text = (REPO_ROOT / "exo_opt" / "actuators" / "data" / "maxon_paper.toml").read_text(encoding="utf-8")
    old = 'max_winding_temperature = { value = 125, unit = "degC" }'
    assert old in text
    write(tmp_path / "c1.toml", text.replace(old, old.replace("125", "-400"), 1))
    cfg = write(tmp_path / "s.toml", '[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.fixed]\n'
                                     'catalog = "c1.toml"\nsamples = 51\n[sweep.grid]\nsubject = ["male_p50"]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress")
    assert code == 2 and "c1.toml" in err and "-400 degC" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_bad_spring_catalog_and_motion_file_refused_before_any_point(cli, tmp_path):
    write(tmp_path / "springs.csv", "name,rate_N_per_mm\nA,1.0\nA,2.0\n")
    cfg = write(tmp_path / "s.toml", '[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\ncatalog = "springs.csv"\n'
                                     '[sweep.grid]\npayload_kg = [1, 2]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress")
    assert code == 2 and "'A'" in err and "row 2" in err and not (tmp_path / "o").exists(), err
    write(tmp_path / "m.json", '{"name": "x", "start_deg": {"nonexistent_joint": 1}}')
    cfg = write(tmp_path / "t.toml", '[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\n'
                                     'motion_file = "m.json"\n[sweep.grid]\nsamples = [51, 101]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress")
    assert code == 2 and "m.json" in err and not (tmp_path / "o").exists(), err


def test_every_point_failed_exits_1_with_one_line_some_failed_exits_0(cli, tmp_path):
    cfg = write(tmp_path / "a.toml", '[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\n'
                                     'max_vel_rad_s = 0.1\n[sweep.grid]\nduration_s = [1, 2]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress")
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert "all 2 points failed; first error:" in err and "z4 needs" in err
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o2", "--no-progress", "--json")
    assert code == 1 and json.loads(out)["ok"] == 0 and "z4" in json.loads(out)["first_error"]
    # 2 s fails (3.14 rad/s needed... at 0.1 cap), 40 s passes: some failed -> exit 0, the count said
    cfg = write(tmp_path / "b.toml", '[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\n'
                                     'max_vel_rad_s = 0.1\n[sweep.grid]\nduration_s = [2, 40]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o3", "--no-progress")
    assert code == 0 and "(1 ok, 1 failed" in out, (out, err)


def test_sweep_timing_takes_every_law_torques_takes(cli, tmp_path):
    from exo_opt.motion.timing import TIMINGS

    assert "minjerk" in TIMINGS
    cfg = write(tmp_path / "m.toml", '[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.grid]\n'
                                     'timing = ["minjerk", "cosine"]\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "o", "--no-progress", "--json")
    assert code == 0 and json.loads(out)["ok"] == 2, err


@pytest.mark.parametrize("argv,words,banned", [
    (["--body-mass-kg", "60,60"], "lists 60 more than once", "distinct values"),
    (["--workers", "2", "--backend", "serial"], "--workers", None),
    (["--out", "x"], "--out applies to", "apply to"),
])
def test_population_form_messages(cli, argv, words, banned):
    code, out, err = cli("sweep", "glowinski9", *argv)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err
    assert banned is None or banned not in err


def test_whole_number_ranges_print_in_full():
    from exo_opt.commands.common import Number
    from exo_opt.sweeps.task import Param

    assert "4,294,967,295" in Number(0, 2**32 - 1, whole=True).describe()
    assert "[0, 2,147,483,647]" in Param("seed", "int", "s", lo=0, hi=2**31 - 1).describe()


def test_non_dask_reply_is_said_plainly(monkeypatch):
    """A proxy on the port answers bytes Dask reads as a huge frame (MemoryError): say it is not a Dask scheduler."""
    import socket

    import dask.distributed

    from exo_opt.errors import ExoOptError
    from exo_opt.sweeps import runner

    class Conn:
        def __enter__(self):
            return self

        def __exit__(self, *a):
            return False

    def boom(*a, **k):
        raise MemoryError

    monkeypatch.setattr(socket, "create_connection", lambda *a, **k: Conn())
    monkeypatch.setattr(dask.distributed, "Client", boom)
    with pytest.raises(ExoOptError, match="did not answer as a Dask scheduler") as e:
        runner.connect("tcp://10.255.255.1:8786")
    assert "MemoryError" not in str(e.value)
