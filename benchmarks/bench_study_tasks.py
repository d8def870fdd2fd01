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

--runner --timeline: the same run through the command itself (exo_opt.cli.main: `exo-opt study NAMES --jobs N`, its
parser, registry and folder locks included), every task timed in its worker by wall clock; prints each task's
worker, start and end (s after the command's process was launched) and CPU, then the phases the tasks' CPU does not
show: the command's own start (launch -> first task starts, and -> first task in a worker starts), each worker's idle
time before its first task and between tasks, the tail (the last task alone: one core idle), and the end (last task
done -> the command returns: the summary, the pool's shutdown). A task run while the fork server preloads, in a process
of its own started by the command's (exo_opt.studies.runner.ASIDE), is listed as "aside"; the sums say how much of the task
CPU ran in the pool's workers and aside.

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


_runner_task = None  # in the command's process: runner._task before timed_task replaced it
TIMELINE_ENV = "EXO_OPT_BENCH_TIMELINE"  # the file timed_task appends its JSON lines to


def timed_task(kind: str, name: str, out_dir: str, arg=None) -> tuple:
    """In a worker: exo_opt.studies.runner._task, with its wall-clock start and end and the worker's pid appended to
    the file TIMELINE_ENV names (one JSON line per task; O_APPEND writes of one short line do not interleave)."""
    start, cpu_before = time.time(), time.process_time()
    from exo_opt.studies import runner

    out = (runner._task if runner._task is not timed_task else _runner_task)(kind, name, out_dir, arg)
    label = f"{name}:{arg}" if kind == "part" else (f"{name}:write" if kind == "write" else name)
    line = json.dumps({"pid": os.getpid(), "ppid": os.getppid(), "task": label, "start": start, "end": time.time(), "wall": out[1],
                       "cpu": out[2], "worker_cpu_before": cpu_before}) + "\n"
    fd = os.open(os.environ[TIMELINE_ENV], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())
    finally:
        os.close(fd)
    return out


def _timeline_child(argv: list[str]) -> int:
    """In a fresh process: `exo-opt study NAMES --out OUT --jobs N` through exo_opt.cli.main with every task timed
    (timed_task); prints the timeline and its phases (times in s after `launched`, the bench's wall clock at launch)."""
    names, out_dir, jobs, launched, log = argv[0], argv[1], argv[2], float(argv[3]), argv[4]
    t_main = time.time()
    os.environ[TIMELINE_ENV] = log
    from exo_opt.studies import runner

    global _runner_task
    _runner_task = runner._task  # (a process forked from this one would find timed_task there)
    runner._task = timed_task  # what _parallel hands the workers (picklable: this module is on the workers' path)
    from exo_opt.cli import main as cli_main

    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        code = cli_main(["study", names, "--out", out_dir, "--jobs", jobs])
    t_done = time.time()
    own = resource.getrusage(resource.RUSAGE_SELF)
    server = _forkserver_cpu()
    rows = sorted((json.loads(x) for x in Path(log).read_text().splitlines()) if Path(log).exists() else [],
                  key=lambda r: r["start"])
    if not rows:  # one study without parts runs in the command's own process (runner.run_studies): no pool
        print(f"  no task ran in a worker (exit status {code}): give several studies, or a study with parts")
        return int(code) or 1
    # a process the command's starts itself runs a task while the fork server preloads (runner.ASIDE): "aside"
    aside = {r["pid"] for r in rows if r.get("ppid") == os.getpid()}
    pids = [pid for pid in dict.fromkeys(r["pid"] for r in rows) if pid not in aside]  # the pool's workers
    workers = {**{pid: f"w{i + 1}" for i, pid in enumerate(pids)}, **{pid: "aside" for pid in aside}}
    print(f"  {'task':34s} {'worker':>6s} {'start':>7s} {'end':>7s} {'CPU':>7s}   (s after launch; CPU in its worker)")
    for r in rows:
        print(f"  {r['task']:34s} {workers[r['pid']]:>6s} {r['start'] - launched:7.2f} {r['end'] - launched:7.2f} "
              f"{r['cpu']:7.2f}")
    first, last = min(r["start"] for r in rows), max(r["end"] for r in rows)
    idle = {}
    for pid, w in workers.items():
        mine = [r for r in rows if r["pid"] == pid]
        gaps = sum(b["start"] - a["end"] for a, b in zip(mine, mine[1:]))
        idle[w] = (mine[0]["start"] - launched, gaps, last - mine[-1]["end"], mine[0]["worker_cpu_before"])
    ends = sorted(max(r["end"] for r in rows if r["pid"] == pid) for pid in pids)  # the pool's workers
    first_worker = min(r["start"] for r in rows if r["pid"] in pids)
    print(f"  command start: process launched -> its first line {t_main - launched:.2f} s, -> first task starts "
          f"{first - launched:.2f} s, -> first task in a worker starts {first_worker - launched:.2f} s")
    for w, (before, gaps, after, cpu0) in idle.items():
        if w == "aside":
            mine = [r for r in rows if r["pid"] in aside]
            print(f"  aside (the command process's child): ran {', '.join(r['task'] for r in mine)} from "
                  f"{before:.2f} s to {mine[-1]['end'] - launched:.2f} s")
            continue
        print(f"  worker {w}: first task at {before:.2f} s (worker CPU before it {cpu0:.2f} s), idle between tasks "
              f"{gaps:.2f} s, idle at the end {after:.2f} s")
    print(f"  tail: the last task alone {ends[-1] - ends[0]:.2f} s (one core idle)")
    print(f"  end: last task done -> command returns {t_done - last:.2f} s")
    here = sum(r["cpu"] for r in rows if r["pid"] in aside)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)  # the aside process (the fork server is not waited for)
    print(f"  sum of task CPU {sum(r['cpu'] for r in rows):.2f} s (in the pool's workers "
          f"{sum(r['cpu'] for r in rows) - here:.2f} s, aside {here:.2f} s); the command's own process "
          f"{own.ru_utime + own.ru_stime:.2f} s CPU, its waited-for children {kids.ru_utime + kids.ru_stime:.2f} s"
          f" (the aside process whole); tasks' span {last - first:.2f} s; command returns at "
          f"{t_done - launched:.2f} s (exit status {code})",
          flush=True)
    if server is not None:
        print(f"  fork server: {server[0]:.2f} s CPU of its own (its preload), its ended workers {server[1]:.2f} s "
              f"CPU; the whole run {own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime + server[0] + server[1]:.2f}"
              f" s CPU")
    return int(code)


def _forkserver_cpu() -> tuple[float, float] | None:
    """(own CPU s, CPU s of its waited-for children: the ended workers) of multiprocessing's fork server, from /proc
    (Linux); None elsewhere or when no server ran."""
    try:
        from multiprocessing import forkserver

        pid = forkserver._forkserver._forkserver_pid  # no public accessor
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (AttributeError, OSError, TypeError):
        return None
    tick = os.sysconf("SC_CLK_TCK")
    utime, stime, cutime, cstime = (int(x) / tick for x in fields[11:15])
    return utime + stime, cutime + cstime


def timeline_mode(names: list[str], jobs: int, out: Path | None) -> int:
    """--runner --timeline: the command through exo_opt.cli.main in a fresh process, every task timed."""
    env = dict(os.environ, MPLBACKEND="Agg", EXO_OPT_NO_PROGRESS="1",
               PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "benchmarks")]
                                          + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    print(f"bench_study_tasks --runner --timeline: {os.cpu_count()} CPUs, --jobs {jobs}, load average "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="bench-study-timeline-") as tmp:
        launched = time.time()
        done = subprocess.run([sys.executable, __file__, "--timeline-child", ",".join(names),
                               str(out or Path(tmp) / "out"), str(jobs), repr(launched),
                               str(Path(tmp) / "timeline.jsonl")],
                              env=env, text=True)
    print(f"  whole command: {time.time() - launched:.2f} s wall (launch -> exit)")
    return done.returncode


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
    if argv and argv[0] == "--timeline-child":
        return _timeline_child(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default=None, help="comma-separated study names (default: all)")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2, help="cores of the idle-schedule model (default 2)")
    ap.add_argument("--out", type=Path, default=None,
                    help="keep the reports of the first repeat in OUT/<study> (to compare with reports/; default: none)")
    ap.add_argument("--runner", action="store_true",
                    help="instead: run the studies once through the runner (--jobs workers, reused) and print each "
                         "task's CPU in its worker")
    ap.add_argument("--timeline", action="store_true",
                    help="with --runner: through the command itself (exo_opt.cli.main), each task's start and end, "
                         "and the command's start-up, idle, tail and end phases")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_studies import idle_makespan
    from exo_opt.studies import studies
    from exo_opt.studies.runner import study_parts

    names = args.studies.split(",") if args.studies else list(studies())
    if args.runner:
        return (timeline_mode if args.timeline else runner_mode)(names, args.jobs, args.out)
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
