"""A process evaluating sweep points keeps the memory its points free (task.keep_freed_memory, glibc only).

Each case runs in a fresh interpreter: the malloc settings outlive the call in the process that makes it."""

import os
import subprocess
import sys

import pytest

from exo_opt.paths import REPO_ROOT

glibc = pytest.mark.skipif(not sys.platform.startswith("linux") or not hasattr(os, "confstr"), reason="glibc only")

# a point's pattern: several large temporaries at once (4 x 8 MB: above glibc's default 128 kB threshold, below the
# 32 MB set), written, then all freed, again and again; counts the minor page faults of the loop (getrusage). With
# glibc's dynamic thresholds (mmap up to the largest block freed, trim at twice that) the 32 MB freed at the heap's
# top are given back and faulted in again by the next round
CHURN = """
import resource, sys
import numpy as np
from exo_opt.sweeps import task
{call}
a = np.ones(1_000_000)
for _ in range(3):  # past glibc's dynamic threshold's first adjustments
    bs = [a * k for k in range(4)]; del bs
r0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(20):
    bs = [a * k for k in range(4)]
    del bs
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - r0, task._MALLOC["tuned"])
"""


def churn(call: str) -> tuple[int, str]:
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    for name in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES"):
        env.pop(name, None)  # glibc's defaults in the child, whatever this process runs with
    out = subprocess.run([sys.executable, "-c", CHURN.format(call=call)], capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    return int(out[0]), out[1]


@glibc
def test_freed_temporaries_are_reused_instead_of_faulted_in_again():
    faults_default, state = churn("")
    assert state == "None"  # nothing set unless asked
    faults_kept, state = churn("assert task.keep_freed_memory() and task.keep_freed_memory()")  # once is enough
    assert state == "True"
    # 20 rounds of 4 x 8 MB (8,000 pages): with glibc's defaults part of each round is given back and faulted in
    # again (measured 43,180 faults, ~one 8 MB block a round), kept: measured 0
    assert faults_default > 20 * 1000, faults_default
    assert faults_kept < 2000, faults_kept


@glibc
def test_every_process_evaluating_points_sets_it_up_first():
    faults, state = churn("from exo_opt.sweeps.task import timed_chunk, Task\n"
                          "try:\n    timed_chunk(Task('x', '', 'no.such:setup', 'no.such:run'), 'm', None, [])\n"
                          "except Exception:\n    pass")
    assert state == "True" and faults < 2000, (state, faults)


@glibc
def test_every_command_sets_it_up_first():
    faults, state = churn("import exo_opt.cli as c\n"
                          "try:\n    c.main(['no-such-command'])\nexcept SystemExit:\n    pass")
    assert state == "True" and faults < 2000, (state, faults)
