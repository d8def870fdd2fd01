"""Benchmark: where `exo-opt study all` spends its time, task by task (each study's PARTS and its write, or the
whole study), each task in a fresh interpreter as the runner's workers run it.

    python benchmarks/bench_study_tasks.py [--studies glowinski,lan] [--repeats 1] [--jobs 2]
    python benchmarks/bench_study_tasks.py --runner [--studies ...] [--jobs 2]

Per task: the wall and CPU seconds of the task itself (exo_opt.studies.runner._task, after the imports its
process needs before it: `import exo_opt.studies.runner`), and the process's whole CPU time (imports of Drake,
numba, matplotlib included); medians over the repeats. A study's write task gets its parts' results from the
part tasks of the same repeat (pickled, as the runner passes them). Then per study the sums, and the wall time
the runner's schedule would take on `--jobs` idle cores with every task at its measured process CPU time
(bench_studies.idle_makespan: a model; on a shared machine the measured wall mostly tells the load).

--runner: the same tasks run once through exo_opt.studies.runner.run_studies in one fresh process, as `exo-opt
study` runs them: `--jobs` forkserver workers, each reused for several tasks, so a worker imports Drake, numba,
matplotlib once for all its tasks (and ends without interpreter teardown); per task its wall and CPU in its worker.

Writes nothing under reports/ (a temporary folder; --out DIR keeps the first repeat's reports there, to compare
with reports/: benchmarks/compare_results.py). No test guards these times.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _child(argv: list[str]) -> int:
    """In the fresh process: run one task, print {"wall", "cpu"} of the task (JSON on the last line)."""
    kind, name, out_dir, arg, parts_file, result_file = argv
    os.environ.setdefault("MPLBACKEND", "Agg")
    from exo_opt.threads import BLAS_THREAD_ENV

    for var in BLAS_THREAD_ENV:  # as exo_opt.cli.main sets them before numpy loads (the reports are made so)
        os.environ.setdefault(var, "1")
    from exo_opt.studies import runner

    if kind == "write":
        with open(parts_file, "rb") as f:
            arg = pickle.load(f)
    value, wall, cpu, error = runner._task(kind, name, out_dir, arg if arg != "-" else None)
    if error is not None:
        print(error, file=sys.stderr)
        return 1
    if kind == "part":
        with open(result_file, "wb") as f:
            pickle.dump(value, f)
    print(json.dumps({"wall": wall, "cpu": cpu}))
    return 0


def run_task(kind: str, name: str, out_dir: Path, arg: str, parts_file: Path, result_file: Path) -> dict:
    """{"wall", "cpu"} of the task and {"process_wall", "process_cpu"} of its whole process."""
    env = dict(os.environ, MPLBACKEND="Agg", EXO_OPT_NO_PROGRESS="1",
               PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--child", kind, name, str(out_dir), arg, str(parts_file),
                           str(result_file)], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"task {kind} {name} {arg} failed:\n{done.stderr[-3000:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    out["process_wall"] = wall
    out["process_cpu"] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return out


def _runner_child(argv: list[str]) -> int:
    """In a fresh process: the studies through exo_opt.studies.runner.run_studies, as `exo-opt study A,B` runs
    them (`jobs` forkserver workers, each reused for several tasks); prints every task's wall and CPU seconds in
    its worker (StudyRun.tasks)."""
    names, out_dir, jobs = argv[0].split(","), Path(argv[1]), int(argv[2])
    from exo_opt.threads import BLAS_THREAD_ENV

    for var in BLAS_THREAD_ENV:
        os.environ.setdefault(var, "1")
    from exo_opt.studies.runner import run_studies

    w0, total = time.perf_counter(), 0.0
    for run in run_studies(names, out_dir, jobs):
        for task, wall, cpu in run.tasks:
            print(f"  {task:34s} {wall:10.2f} {cpu:9.2f}", flush=True)
            total += cpu
    print(f"  {'all (sum of task CPU)':34s} {'':10s} {total:9.2f}   run wall {time.perf_counter() - w0:.1f} s")
    return 0


def runner_mode(names: list[str], jobs: int, out: Path | None) -> int:
    """--runner: the tasks in the runner's reused workers, beside the fresh-process figures of the default mode
    (whose process CPU includes each task's interpreter start, imports and teardown)."""
    env = dict(os.environ, MPLBACKEND="Agg", EXO_OPT_NO_PROGRESS="1",
               PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    print(f"bench_study_tasks --runner: {os.cpu_count()} CPUs, --jobs {jobs}, load average "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"  {'task (in a reused worker)':34s} {'task wall':>10s} {'task CPU':>9s}   (s)")
    with tempfile.TemporaryDirectory(prefix="bench-study-runner-") as tmp:
        done = subprocess.run([sys.executable, __file__, "--runner-child", ",".join(names), str(out or tmp), str(jobs)],
                              env=env, text=True)
    return done.returncode


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--child":
        return _child(argv[1:])
    if argv and argv[0] == "--runner-child":
        return _runner_child(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default=None, help="comma-separated study names (default: all)")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2, help="cores of the idle-schedule model (default 2)")
    ap.add_argument("--out", type=Path, default=None,
                    help="keep the reports of the first repeat in OUT/<study> (to compare with reports/; default: none)")
    ap.add_argument("--runner", action="store_true",
                    help="instead: run the studies once through the runner (--jobs workers, reused) and print each "
                         "task's CPU in its worker")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_studies import idle_makespan
    from exo_opt.studies import studies
    from exo_opt.studies.runner import study_parts

    names = args.studies.split(",") if args.studies else list(studies())
    if args.runner:
        return runner_mode(names, args.jobs, args.out)
    print(f"bench_study_tasks: {os.cpu_count()} CPUs, {args.repeats} repeat(s), load average "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"  {'task':34s} {'task wall':>10s} {'task CPU':>9s} {'process CPU':>12s}   (s; medians)")
    model_input, total = [], {"wall": 0.0, "cpu": 0.0, "process_cpu": 0.0}
    with tempfile.TemporaryDirectory(prefix="bench-study-tasks-") as tmp:
        tmp = Path(tmp)
        for name in names:
            parts = study_parts(name)
            tasks = [("part", p) for p in parts] + [("write", "-")] if parts else [("run", "-")]
            runs: dict[str, list[dict]] = {}
            for r in range(args.repeats):
                results = {}
                for kind, arg in tasks:
                    label = f"{name}:{arg}" if kind == "part" else (f"{name}:write" if kind == "write" else name)
                    res_file = tmp / f"{name}-{arg}-{r}.pkl"
                    parts_file = tmp / f"{name}-parts-{r}.pkl"
                    if kind == "write":
                        with open(parts_file, "wb") as f:
                            pickle.dump(results, f)
                    out_dir = args.out if (args.out is not None and r == 0) else tmp / f"out-{r}"
                    runs.setdefault(label, []).append(run_task(kind, name, out_dir, arg, parts_file, res_file))
                    if kind == "part":
                        with open(res_file, "rb") as f:
                            results[arg] = pickle.load(f)
            med = {label: {k: statistics.median(x[k] for x in v) for k in v[0]} for label, v in runs.items()}
            for label, m in med.items():
                print(f"  {label:34s} {m['wall']:10.2f} {m['cpu']:9.2f} {m['process_cpu']:12.2f}", flush=True)
            s = {k: sum(m[k] for m in med.values()) for k in ("wall", "cpu", "process_cpu")}
            print(f"  {name + ' (sum)':34s} {s['wall']:10.2f} {s['cpu']:9.2f} {s['process_cpu']:12.2f}")
            for k in total:
                total[k] += s[k]
            model_input.append({"study": name, "tasks": [{"task": label, "cpu_seconds": m["process_cpu"]}
                                                         for label, m in med.items()]})
    print(f"  {'all (sum)':34s} {total['wall']:10.2f} {total['cpu']:9.2f} {total['process_cpu']:12.2f}")
    print(f"  model: --jobs {args.jobs} on idle cores, every task at its process CPU time: "
          f"{idle_makespan(model_input, args.jobs):.1f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
