"""Report folders under faults: kill -9 at any point, concurrent writers, stale staging, modes."""

import json
import os
import signal
import subprocess
import sys
import time


from exo_opt.report_writer import STAGING_PREFIX, clean_stale_staging, write_report

WRITER = r"""
import sys, time
from pathlib import Path
from exo_opt.report_writer import write_report
out, tag, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
for i in range(n):
    body = f"{tag}-{i}"
    # a large README so the kill often lands mid-write
    write_report(out, body + "\n" + "x" * 2_000_000, {"version": body, "pad": list(range(20000))})
    print(body, flush=True)
"""


def complete(folder):
    """The report folder holds one version, whole: README and results.json from the same write."""
    readme = (folder / "README.md").read_text()
    results = json.loads((folder / "results.json").read_text())
    assert readme.splitlines()[0] == results["version"]
    assert len(readme) > 2_000_000
    return results["version"]


def test_kill_9_at_random_points_leaves_a_complete_report(tmp_path):
    out = tmp_path / "reports" / "study"
    write_report(out, "first\n" + "x" * 2_000_001, {"version": "first", "pad": []})
    rng = __import__("random").Random(7)
    for trial in range(6):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(out), f"t{trial}", "50"],
                                stdout=subprocess.DEVNULL)
        time.sleep(0.3 + rng.random() * 0.9)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        complete(out)  # old or new, never a mix, never missing
    # the next run removes the killed runs' staging folders
    write_report(out, "last\n" + "x" * 2_000_001, {"version": "last", "pad": []})
    assert complete(out) == "last"
    assert not list(out.parent.glob(f"{STAGING_PREFIX}*"))


def test_concurrent_writers_to_the_same_folder(tmp_path):
    out = tmp_path / "r" / "glowinski9"
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(out), tag, "4"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for tag in ("a", "b")]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    assert complete(out) in {"a-3", "b-3"}
    assert not list(out.parent.glob(f"{STAGING_PREFIX}*"))


def test_report_folder_gets_the_umask_modes(tmp_path):
    old = os.umask(0o022)
    try:
        out = write_report(tmp_path / "s", "hello", {})
    finally:
        os.umask(old)
    assert (out.stat().st_mode & 0o777) == 0o755
    assert ((out / "README.md").stat().st_mode & 0o777) == 0o644


def test_stale_staging_of_a_live_process_is_kept(tmp_path):
    live = tmp_path / f"{STAGING_PREFIX}s-{os.getpid()}-abcd"
    dead = tmp_path / f"{STAGING_PREFIX}s-999999999-abcd"
    live.mkdir()
    dead.mkdir()
    assert clean_stale_staging(tmp_path, "s") == [dead]
    assert live.exists() and not dead.exists()


def test_unwritable_out_is_refused_before_computing(cli, tmp_path):
    if os.geteuid() == 0:
        blocker = tmp_path / "file"
        blocker.write_text("not a folder")
        code, out, err = cli("study", "cramer", "--out", blocker / "sub")
    else:
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        code, out, err = cli("study", "cramer", "--out", ro)
    assert code == 2 and "Traceback" not in err and ("--out" in err)


# ------------------------------------------------------------------ the same faults on a real study run

STUDY = [sys.executable, "-m", "exo_opt", "study", "bones", "--out"]  # the fastest study (~6 s)
STUDY_ENV = {**os.environ, "EXO_OPT_NO_PROGRESS": "1", "MPLBACKEND": "Agg"}


def real_report(folder):
    """A complete study report: results.json parses, README.md links only files that are there."""
    import re

    names = sorted(p.name for p in folder.iterdir())
    json.loads((folder / "results.json").read_text())
    readme = (folder / "README.md").read_text()
    linked = set(re.findall(r"\]\(([^)/\s]+\.(?:png|html|json))\)", readme))
    assert linked and linked <= set(names), (linked - set(names))
    return names


def test_kill_9_and_a_concurrent_pair_of_real_study_runs(tmp_path):
    """`exo-opt study bones`: kill -9 at random points, then two runs at once (one writes, an overlapping one is
    refused): a whole report, no staging."""
    import random

    out = tmp_path / "reports"
    t0 = time.perf_counter()
    subprocess.run([*STUDY, str(out)], check=True, env=STUDY_ENV, stdout=subprocess.DEVNULL, timeout=300)
    seconds = time.perf_counter() - t0
    reference = real_report(out / "bones")
    rng = random.Random(12)
    for _ in range(2):  # late in the run on purpose: the figures and the swap happen in its last second
        proc = subprocess.Popen([*STUDY, str(out)], env=STUDY_ENV, stdout=subprocess.DEVNULL)
        time.sleep(seconds * rng.uniform(0.55, 1.0))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert real_report(out / "bones") == reference  # the old report or the new one, whole
    pair = [subprocess.Popen([*STUDY, str(out)], env=STUDY_ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True) for _ in range(2)]
    for p in pair:  # one writer per report folder (issue 26): a run that overlaps the other is refused, one line
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0 or (p.returncode == 2 and "another exo-opt run" in err
                                     and len(err.strip().splitlines()) == 1), err
    assert 0 in [p.returncode for p in pair]
    assert real_report(out / "bones") == reference
    assert not list(out.glob(f"{STAGING_PREFIX}*")), "a staging folder outlived the next runs"
