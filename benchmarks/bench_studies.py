"""Benchmark: each study's compute and write, and `exo-opt study all` one after another vs in parallel.

    python benchmarks/bench_studies.py [--repeats 3] [--studies lan,cramer] [--before OLD_CHECKOUT] [--jobs 2]

1. Per study, in this process: `compute()` and `write(result, folder)` timed separately (wall and CPU
   seconds, medians over the repeats); a study module without that split is timed as a whole (`run`).
2. `exo-opt study all` (or --studies) as a fresh process, --jobs 1 (one after another) and --jobs N (worker
   processes), each repeated, medians of the wall time and of the CPU time; the two outputs are
   compared file by file (results.json, README.md and figures must be byte-identical) and the speed-up
   printed. With --before, the same command of an older checkout (e.g. `git archive main | tar -x -C DIR`)
   is timed in the same run, and its reports are compared with ours (benchmarks/compare_results.py).

The machine is shared: read medians and ratios. No test guards these times.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(fn, *args):
    """(result, wall s, CPU s of this process)."""
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - w, time.process_time() - c


def per_study(names: list[str], repeats: int, scratch: Path) -> list[tuple]:
    from exo_opt.device import resolve
    from exo_opt.studies import studies

    refs = studies()
    rows = []
    for name in names:
        module_name, _, attr = refs[name].partition(":")
        module = resolve(module_name)
        split = hasattr(module, "compute") and hasattr(module, "write") and attr == "run"
        cw, cc, ww, wc = [], [], [], []
        for i in range(repeats):
            folder = scratch / f"{name}-{i}"
            if split:
                result, w, c = timed(module.compute)
                cw.append(w), cc.append(c)
                _, w, c = timed(module.write, result, folder)
                ww.append(w), wc.append(c)
            else:
                _, w, c = timed(resolve(refs[name]), folder)
                cw.append(w), cc.append(c)
            shutil.rmtree(folder, ignore_errors=True)
        med = statistics.median
        rows.append((name, med(cw), med(cc), med(ww) if ww else None, med(wc) if wc else None))
        print(f"  {name:10s} compute {med(cw):6.2f} s wall {med(cc):6.2f} s CPU"
              + (f" | write {med(ww):6.2f} s wall {med(wc):6.2f} s CPU" if ww else " | (run as a whole)"), flush=True)
    return rows


def idle_makespan(studies: list[dict], jobs: int) -> float:
    """The wall time the runner's schedule would take on `jobs` idle cores if every task took its measured CPU
    seconds: parts and whole studies by critical path (a part's CPU plus its study's write), a write as soon as
    its parts are done. A model for a shared machine, where the measured wall mostly tells the load."""
    import heapq

    ready, writes, left = [], {}, {}
    for s in studies:
        cpu = {t["task"]: t["cpu_seconds"] for t in s["tasks"]}
        w = cpu.get(f"{s['study']}:write")
        if w is None:
            ready.append((-cpu[s["study"]], s["study"], cpu[s["study"]]))
            continue
        parts = [(t, c) for t, c in cpu.items() if not t.endswith(":write")]
        writes[s["study"]], left[s["study"]] = w, len(parts)
        ready += [(-(c + w), t, c) for t, c in parts]
    ready.sort()
    free, now, running = list(range(jobs)), 0.0, []  # running: (end time, task)
    while ready or running:
        while ready and free:
            _, task, c = ready.pop(0)
            free.pop()
            heapq.heappush(running, (now + c, task))
        now, task = heapq.heappop(running)
        free.append(0)
        study = task.split(":")[0]
        if ":" in task and not task.endswith(":write"):
            left[study] -= 1
            if left[study] == 0:
                ready.insert(0, (float("-inf"), f"{study}:write", writes[study]))
    return now


def study_all(python: str, pythonpath: str | None, out: Path, jobs: int | None, names: str) -> tuple[float, float, list]:
    """(wall s, CPU s) of one `exo-opt study NAMES` in a fresh interpreter. CPU: the process tree's where it is
    all waited for (one process); with worker processes, the sum of the CPU seconds the studies' tasks report
    (--json; the workers' imports not included)."""
    import json

    if pythonpath and "," in names:  # an older checkout may not take several names: one process per study
        runs = [study_all(python, pythonpath, out, jobs, n) for n in names.split(",")]
        return sum(r[0] for r in runs), sum(r[1] for r in runs), []
    env = dict(os.environ, MPLBACKEND="Agg", EXO_OPT_NO_PROGRESS="1")
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    old = pythonpath is not None  # an older checkout may lack study --json and --jobs
    cmd = [python, "-m", "exo_opt.cli", "study", names, "--out", str(out)] + ([] if old else ["--json"]) \
        + ([] if jobs is None or old else ["--jobs", str(jobs)])
    c0, w0 = _cpu_children(), time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=out.parent)
    wall, cpu = time.perf_counter() - w0, _cpu_children() - c0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    if old:
        return wall, cpu, []
    studies = json.loads(done.stdout)["studies"]
    tasks = [s.get("cpu_seconds") for s in studies]
    if jobs not in (None, 1) and all(t is not None for t in tasks):
        cpu = sum(tasks)
    return wall, cpu, studies if all("tasks" in s for s in studies) else []


def same_files(a: Path, b: Path) -> list[str]:
    """Files that differ between two report trees (results.json, README.md, figures)."""
    names = sorted({p.relative_to(a) for p in a.rglob("*") if p.is_file()} | {p.relative_to(b) for p in b.rglob("*") if p.is_file()})
    return [str(n) for n in names if not ((a / n).is_file() and (b / n).is_file()) or (a / n).read_bytes() != (b / n).read_bytes()]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--studies", default=None, help="comma-separated study names (default: all)")
    ap.add_argument("--jobs", type=int, default=None, help="workers of the parallel run (default: the available cores)")
    ap.add_argument("--before", type=Path, default=None, help="an older checkout to time `study all` against")
    ap.add_argument("--skip-per-study", action="store_true")
    args = ap.parse_args(argv)

    from exo_opt.studies import studies
    from exo_opt.studies.runner import available_cores

    names = args.studies.split(",") if args.studies else list(studies())
    jobs = args.jobs or available_cores()
    print(f"bench_studies: {os.cpu_count()} CPUs ({available_cores()} available), {args.repeats} repeats, "
          f"load average {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="bench-studies-") as tmp:
        tmp = Path(tmp)
        if not args.skip_per_study:
            print("1. per study (this process; medians):")
            rows = per_study(names, args.repeats, tmp)
            cw = sum(r[1] for r in rows) + sum(r[3] or 0 for r in rows)
            cc = sum(r[2] for r in rows) + sum(r[4] or 0 for r in rows)
            print(f"  {'total':10s} {cw:6.2f} s wall {cc:6.2f} s CPU (compute + write)")
        print(f"2. exo-opt study {args.studies or 'all'}, fresh process ({args.repeats} repeats; medians):")
        runs: dict[str, list[tuple[float, float]]] = {}
        variants = [("this checkout, --jobs 1", None, 1), (f"this checkout, --jobs {jobs}", None, jobs)]
        if args.before:
            variants.insert(0, ("before (--before), serial", str(args.before.resolve()), None))
        outs = {}
        for i in range(args.repeats):
            for label, path, j in variants:
                out = tmp / f"all-{len(outs)}"
                runs.setdefault(label, []).append(study_all(sys.executable, path, out, j, "all" if not args.studies else args.studies))
                outs.setdefault(label, out)
                print(f"  run {i + 1}: {label}: {runs[label][-1][0]:.1f} s wall, {runs[label][-1][1]:.1f} s CPU "
                      f"(load average {os.getloadavg()[0]:.1f})", flush=True)
        med = {k: (statistics.median(r[0] for r in v), statistics.median(r[1] for r in v)) for k, v in runs.items()}
        for k, (w, c) in med.items():
            print(f"  {k:32s} {w:6.1f} s wall {c:6.1f} s CPU")
        par_runs = [r[2] for r in runs[variants[-1][0]] if r[2]]
        if par_runs:
            model = statistics.median(idle_makespan(r, jobs) for r in par_runs)
            print(f"  model, --jobs {jobs} on idle cores: {model:.1f} s (tasks at their measured CPU seconds, "
                  f"imports inside them; the workers' start not counted)")
        serial, par = med[variants[-2][0]], med[variants[-1][0]]
        print(f"  parallel / serial wall: {par[0] / serial[0]:.2f} (speed-up {serial[0] / par[0]:.2f}x)")
        differ = same_files(outs[variants[-2][0]], outs[variants[-1][0]])
        print("  serial and parallel reports: " + ("byte-identical" if not differ else f"DIFFER in {differ}"))
        if args.before:
            before = med[variants[0][0]]
            print(f"  this checkout (--jobs {jobs}) / before: {par[0] / before[0]:.2f} wall (speed-up {before[0] / par[0]:.2f}x)")
            sys.path.insert(0, str(ROOT / "benchmarks"))
            from compare_results import main as compare

            print("  reports, before vs this checkout:")
            compare([str(outs[variants[0][0]]), str(outs[variants[-1][0]]), "--ignore", "seconds"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
