"""Time the commands users type, as separate processes: wall and CPU time, medians and ranges.

Each command runs `--repeats` times as `python -m exo_opt ...` (interleaved, so machine noise hits
all alike); CPU time is the child's user + system time (load-independent, the figure to compare on
a shared machine). The kernels' cache is warm (`python -m exo_opt.rnea` is run first), so no run
pays numba's compile; every run pays the interpreter, Drake's import and numba's load.

    python benchmarks/bench_commands.py [--repeats 3] [--only NAME ...] [--against DIR ...]

--against DIR: the same commands also from the checkout DIR (its package first on PYTHONPATH, its own warm cache),
interleaved with this one's in every repeat, so that both meet the same machine load (e.g. a branch against main).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

COMMANDS = {
    "size global": ["size", "glowinski9", "--mode", "global"],
    "size sequential": ["size", "glowinski9"],
    "torques": ["torques", "glowinski9", "--motion", "variant3"],
    "torques --timing ruckig": ["torques", "glowinski9", "--motion", "variant3", "--timing", "ruckig", "--max-acc", "50", "--max-jerk", "1000"],
    "sweep population (35 subjects)": ["sweep", "glowinski9", "--workers", "1"],
}


def _env(tree: str | None) -> dict | None:
    """The environment of a child run from checkout `tree` (None: this process's own)."""
    if tree is None:
        return None
    return {**os.environ, "PYTHONPATH": os.path.abspath(tree)}


def run(args: list[str], tree: str | None = None) -> tuple[float, float]:
    """(wall s, CPU s) of one `python -m exo_opt ARGS` in a scratch folder (from checkout `tree`, if given)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "exo_opt", *args], cwd=d, capture_output=True, text=True,
                              env=_env(tree))
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"exo-opt {' '.join(args)} failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", nargs="*", default=None, help="names of COMMANDS to run")
    parser.add_argument("--against", action="append", default=[], metavar="DIR",
                        help="also run the commands from this checkout, interleaved (repeatable)")
    args = parser.parse_args(argv)
    names = args.only or list(COMMANDS)
    unknown = [k for k in names if k not in COMMANDS]
    if unknown:
        parser.error(f"unknown command name(s) {unknown}; known: {list(COMMANDS)}")
    for tree in args.against:
        if not os.path.isfile(os.path.join(tree, "exo_opt", "__main__.py")):
            parser.error(f"--against {tree}: not a checkout of exo_opt (no exo_opt/__main__.py in it)")
    trees = [None, *args.against]
    for tree in trees:  # warm caches
        subprocess.run([sys.executable, "-m", "exo_opt.rnea"], check=True, capture_output=True, env=_env(tree))
    load0 = os.getloadavg()
    times = {(k, t): [] for k in names for t in trees}
    for _ in range(args.repeats):
        for k in names:
            for t in trees:
                times[k, t].append(run(COMMANDS[k], t))
    print(f"commands as users run them, {args.repeats} repeats; load average "
          + " ".join(f"{x:.1f}" for x in load0) + " at the start, "
          + " ".join(f"{x:.1f}" for x in os.getloadavg()) + f" at the end, on {os.cpu_count()} cores")
    print(f"  {'command':<34} {'wall s':>7} {'range':>13} {'CPU s':>7} {'range':>13}")
    for k in names:
        for t in trees:
            wall = [w for w, _ in times[k, t]]
            cpu = [c for _, c in times[k, t]]
            name = k if t is None else f"{k} [{t}]"
            print(f"  {name:<34} {statistics.median(wall):7.2f} {min(wall):6.2f}-{max(wall):<6.2f} "
                  f"{statistics.median(cpu):7.2f} {min(cpu):6.2f}-{max(cpu):<6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
