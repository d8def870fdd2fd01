"""Faults: kill -9 mid-sweep then --resume (every point once, same results), SIGTERM / SIGINT, no orphans."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from exo_opt.devices import plan_for
from exo_opt.sweeps import run_sweep

# ~10 ms per point (the Drake torque check on): long enough to kill mid-way, short enough for a test
CONFIG = ('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.grid]\npayload_kg = { start = 1, stop = 6, num = 12 }\n'
          'tbw_kg = { start = 50, stop = 110, num = 25 }\n')


def start(cfg: Path, out: Path, *extra) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "exo_opt", "sweep", str(cfg), "--out", str(out), "--no-progress",
                             *map(str, extra)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_rows(out: Path, n: int, proc, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        f = out / "results.csv"
        if f.exists() and f.read_text().count("\n") > n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    pytest.fail("the sweep wrote no rows in time")


def workers_of(proc) -> list:
    return psutil.Process(proc.pid).children(recursive=True)


def gone(procs, timeout: float) -> bool:
    _, alive = psutil.wait_procs(procs, timeout=timeout)
    return not alive


@pytest.fixture
def cfg(tmp_path):
    f = tmp_path / "springs.toml"
    f.write_text(CONFIG)
    return f


def test_kill_9_then_resume_gives_every_point_once_equal_to_an_uninterrupted_run(cfg, tmp_path):
    out = tmp_path / "killed"
    proc = start(cfg, out, "--workers", 2)
    wait_for_rows(out, 40, proc)
    kids = workers_of(proc)
    # the pool's two workers: the sweep's own child processes (forks of it, or `python -m exo_opt.sweeps.worker`)
    assert len([k for k in kids if k.ppid() == proc.pid]) == 2
    proc.kill()  # kill -9, possibly mid-row
    proc.wait()
    assert gone(kids, 3.0), "workers outlived a kill -9 of the sweep"
    partial = (out / "results.csv").read_text().count("\n") - 1
    assert 0 < partial < 300
    done = subprocess.run([sys.executable, "-m", "exo_opt", "sweep", str(cfg), "--out", str(out), "--resume",
                           "--no-progress", "--workers", "1"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "kept from the earlier run" in done.stdout
    reference = tmp_path / "reference"
    run_sweep(plan_for(cfg), reference, workers=1, progress=False)
    got = (out / "results.csv").read_text().splitlines()
    assert [int(r.split(",")[0]) for r in got[1:]] == list(range(300))  # every point exactly once, in order
    assert (out / "results.csv").read_bytes() == (reference / "results.csv").read_bytes()


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_end_the_workers_within_a_second_with_one_line(cfg, tmp_path, sig, code):
    out = tmp_path / "out"
    proc = start(cfg, out, "--workers", 2)
    wait_for_rows(out, 20, proc)
    kids = workers_of(proc)
    t0 = time.monotonic()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=10)
    assert time.monotonic() - t0 < 2.0
    assert proc.returncode == code
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "interrupted by" in lines[0] and "--resume" in lines[0], stderr
    assert gone(kids, 1.0)
    assert (out / "results.csv").read_text().count("\n") > 20  # what was done is kept


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_this_process_evaluates_a_point_stops_the_sweep_and_is_no_error_row(cfg, tmp_path, sig, code):
    """--workers 1: the signal lands inside a point's evaluation; it ends the sweep, it is not that point's error."""
    out = tmp_path / "out"
    proc = start(cfg, out, "--workers", 1)
    wait_for_rows(out, 20, proc)
    t0 = time.monotonic()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=10)
    assert time.monotonic() - t0 < 2.0
    assert proc.returncode == code, (stdout, stderr)
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "interrupted by" in lines[0], stderr
    text = (out / "results.csv").read_text()
    assert "Interrupted" not in text and ",error," not in text  # no point was marked failed by the signal
    # the >= 20 rows seen before the signal are kept, and the sweep stopped (no row need follow the poll: under load
    # the signal can come before the next chunk is written, which the strict "20 <" of before failed on)
    assert 20 <= text.count("\n") - 1 < 300


def test_unreachable_and_malformed_schedulers_fail_within_seconds(cli, cfg, tmp_path):
    import socket

    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    # an unroutable address times out, or (behind a transparent proxy) answers with bytes that are not
    # Dask's protocol (issue 12: an attempt to allocate 3 EiB): either way one line, within seconds
    for address, messages in ((f"tcp://127.0.0.1:{port}", ("cannot reach a scheduler",)),
                              ("tcp://10.255.255.1:8786", ("cannot reach a scheduler", "did not answer as a Dask scheduler")),
                              ("http://x", ("tcp://HOST:PORT",)), ("tcp://host:99999", ("tcp://HOST:PORT",))):
        t0 = time.monotonic()
        code, _, err = cli("sweep", cfg, "--out", tmp_path / "o", "--scheduler", address)
        assert code == 2 and any(m in err for m in messages) and "Traceback" not in err, (address, err)
        assert len(err.strip().splitlines()) == 1
        assert time.monotonic() - t0 < 12.0, address
        assert not (tmp_path / "o").exists()  # nothing written before the cluster answered
