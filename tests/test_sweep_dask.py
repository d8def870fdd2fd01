"""A Dask LocalCluster gives byte-identical results.csv to the local pool; SIGINT on a Dask sweep is one line."""

import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("dask.distributed")

from exo_opt.devices import plan_for  # noqa: E402
from exo_opt.sweeps import run_sweep  # noqa: E402

CONFIG = ('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\ncheck_torques = true\n'
          '[sweep.grid]\npayload_kg = [1, 2, 3, 5, 30]\nsubject = ["female_p05", "male_p50", "male_p95", "mid"]\n')


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c


def test_local_cluster_and_local_pool_give_identical_csvs(cluster, tmp_path, cli):
    cfg = tmp_path / "c.toml"
    cfg.write_text(CONFIG)
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "dask", "--scheduler", cluster.scheduler_address,
                         "--no-progress")
    assert code == 0, err
    assert "2 Dask workers" in out
    run_sweep(plan_for(cfg), tmp_path / "pool", workers=2, progress=False)
    dask_csv = (tmp_path / "dask" / "results.csv").read_bytes()
    assert dask_csv == (tmp_path / "pool" / "results.csv").read_bytes()
    assert dask_csv.count(b"\n") == 21 and b",error," in dask_csv  # 20 points; the 30 kg ones are error rows


def test_sigint_on_a_dask_sweep_is_one_line_and_exit_130(cluster, tmp_path):
    cfg = tmp_path / "c.toml"
    # 3,600 points with the Drake torque check on each (a few ms a point): still running when the signal comes, on
    # any machine (1,600 unchecked points could finish between the poll and the signal: exit 0, a flaky test)
    cfg.write_text('[sweep]\ntask = "springs"\n[sweep.fixed]\ncheck_torques = true\n[sweep.grid]\n'
                   'payload_kg = { start = 1, stop = 6, num = 60 }\ntbw_kg = { start = 50, stop = 110, num = 60 }\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "exo_opt", "sweep", str(cfg), "--out", str(out), "--no-progress",
                             "--scheduler", cluster.scheduler_address], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not ((out / "results.csv").exists() and (out / "results.csv").read_text().count("\n") > 5):
        assert proc.poll() is None and time.monotonic() - t0 < 60, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=15)
    assert proc.returncode == 130
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "interrupted by SIGINT" in lines[0], stderr


def test_quieting_dask_covers_the_loggers_with_levels_of_their_own():
    """After a SIGINT the sweep cancels its futures and closes the client with Dask's loggers quiet. Dask's logging
    configuration gives distributed.client a level of its own (WARNING), so quieting "distributed" alone let
    "Couldn't gather 1 keys, rescheduling" reach stderr as a second line (seen once in the SIGINT test above)."""
    import logging

    import distributed  # noqa: F401 - applies Dask's logging configuration

    from exo_opt.sweeps.runner import quiet_dask_logging

    client_log = logging.getLogger("distributed.client")
    assert client_log.level != logging.NOTSET  # the premise: a level of its own, not inherited
    levels = quiet_dask_logging()
    try:
        assert not client_log.isEnabledFor(logging.WARNING)
        assert not logging.getLogger("distributed").isEnabledFor(logging.ERROR)
        assert not logging.getLogger("distributed.worker").isEnabledFor(logging.WARNING)  # inherits the parent's
    finally:
        for logger, level in levels.items():
            logger.setLevel(level)
    assert client_log.isEnabledFor(logging.WARNING)  # restored
