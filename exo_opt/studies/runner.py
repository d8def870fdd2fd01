"""Run studies in parallel worker processes: whole studies, and the independent parts of long ones.

`exo-opt study all` runs every registered study (exo_opt.studies.studies(): the device studies and
the cross-device ones). Studies are independent: each computes from the packaged data alone and writes
its own folder atomically (exo_opt.report_writer.write_report), so running them in separate processes changes
no number and no byte of any report (benchmarks/bench_studies.py checks it), only the wall time.

A study is its `run(report_dir)` function. A study module may also offer, for the runner:
- `compute(parts=None)` and `write(study, report_dir)` with run = write(compute()), and
- `PARTS`, names of zero-argument module functions (the long, independent computations) whose results
  compute(parts) takes instead of computing them (`part(parts, fn)` below). The runner runs each part as
  its own task, then one task that calls write(compute(parts), report_dir). A study without PARTS is one
  task (its `run`); a new study slots in either way with nothing else to change.

Scheduling: `jobs` worker processes; a task is handed out only when a worker is free, the study writes
first (their parts are done: they finish a report), then the others by their critical path (a part's
expected seconds plus its study's write; `EXPECTED_SECONDS`, measured hints; unknown tasks count as long,
so a new study starts early). Results come back in registry order, whatever finishes first, so the output
is deterministic. Workers fork from a server process that has imported what they all use (forkserver;
`PRELOAD`, `WORKER_ENV`); while it imports, a process of its own runs one small whole study (`ASIDE`).
An ExoOptError in one study stops the run with its message: tasks not yet started are dropped, running ones finish
(folders are complete or untouched, never half-written).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

from ..errors import ExoOptError

# CPU seconds of each task in the runner's reused workers on the 2-core development machine
# (`python benchmarks/bench_study_tasks.py --runner --timeline`, load 0.7, stop 31): only the order.
EXPECTED_SECONDS = {
    "glowinski9:sizing_global_part": 1.1, "glowinski9:sizing_caps_part": 2.3, "glowinski9:springs_part": 3.8,
    "glowinski9:springs_cap100_part": 5.1, "glowinski9:springs_cap50_part": 2.9, "glowinski9:write": 3.2,
    "lan:synthesis_part": 1.4, "lan:dynamics_part": 1.7, "lan:own_stroke_part": 0.5, "lan:write": 3.4, "ntu4": 2.3,
    "bones": 2.2, "cramer": 2.2, "timing": 4.4, "sweeps:sizing_part": 2.2, "sweeps:springs_part": 0.7,
    "sweeps:write": 0.6,
}
UNKNOWN_SECONDS = 30.0
# What the fork server imports before it forks the workers: the lifeline first (stdlib only: the server dies with the
# study), then exo_opt/studies/_preload.py: numpy, Drake, matplotlib, scipy, numba (its contexts, no kernel) and the
# study modules, which every worker otherwise imported again on its first task (~1.5-2 s CPU each). The server
# imports them while this process reads the studies' parts (`_parallel` asks for workers only after that), and a
# worker forked from it starts its first task with them loaded.
PRELOAD: tuple[str, ...] = ("exo_opt.studies._lifeline", "exo_opt.studies._preload")
# Whole studies (no PARTS) that run while the fork server preloads, before it can fork a worker (until then one of two
# cores idles): at most one, the first of these in the plan, in a process of its own (`_aside`: forked or spawned,
# with a worker's lifeline, environment and task, so a killed study leaves no staging folder of it either). cramer needs
# numpy, scipy.spatial and matplotlib only (no Drake, no numba): ~2 s CPU with its imports there, about the server's
# preload (2.0 s), so the pool's workers have a task less to run.
ASIDE: tuple[str, ...] = ("cramer",)
# The fork server's environment beyond the caller's while it starts (the workers inherit it): matplotlib's backend
# is read when the server imports it, so Agg (what _worker_env sets in a worker) must be there already.
SERVER_ENV = {"MPLBACKEND": "Agg"}

# The workers' environment beyond the caller's (set before a worker imports numpy). OpenBLAS keeps an idle
# thread spinning for ~2^28 cycles after each threaded call (OPENBLAS_THREAD_TIMEOUT 28); two workers on two
# cores then spend one core's time in each other's spin-waits (measured: 9 s of 42 s CPU for the five device
# studies one after another). A short timeout only lets idle threads sleep sooner: the thread count, the
# splitting of the work and every number stay as they are (the reports are byte-identical with and without).
# The thread count itself is left alone on purpose: the lan synthesis ends elsewhere with one BLAS thread.
WORKER_ENV = {"OPENBLAS_THREAD_TIMEOUT": "4"}


class StudyInterrupted(Exception):
    """SIGTERM arrived while studies ran (exo-opt study turns it into this, to stop its workers cleanly)."""

    def __init__(self, signum: int):
        super().__init__(f"signal {signum}")
        self.signum = signum


def part(parts: dict | None, fn: Callable):
    """Inside a study's compute(parts): the result of part function fn, from `parts` (computed by the runner in
    another process) or, when absent, computed here."""
    return parts[fn.__name__] if parts and fn.__name__ in parts else fn()


@dataclass(frozen=True)
class StudyRun:
    """One finished study: its name, report folder, wall time (s, first task start to report written) and the
    CPU seconds its tasks took in their processes."""

    name: str
    path: Path
    seconds: float
    cpu_seconds: float
    tasks: tuple = ()  # (task id, wall s, CPU s) of each task: "lan:synthesis_part", "lan:write", "cramer"


def available_cores() -> int:
    """Cores this process may run on (the affinity mask where the system has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def study_parts(name: str) -> tuple[str, ...]:
    """The PARTS a study offers the runner (empty: it runs as one task)."""
    from ..device import resolve
    from . import studies

    module_name, _, attr = studies()[name].partition(":")
    module = resolve(module_name)
    parts = tuple(getattr(module, "PARTS", ()))
    if attr == "run" and parts and callable(getattr(module, "compute", None)) and callable(getattr(module, "write", None)):
        return parts
    return ()


def _expected(task_id: str) -> float:
    return EXPECTED_SECONDS.get(task_id, UNKNOWN_SECONDS)


@dataclass
class _Study:
    name: str
    parts: tuple[str, ...]
    results: dict = field(default_factory=dict)
    started: float | None = None
    cpu: float = 0.0
    tasks: list = field(default_factory=list)


def _worker_env() -> None:
    """WORKER_ENV and the Agg backend in a worker (also when the fork server predates `_context`), before the
    worker's first numpy import; the caller's values win."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    for k, v in WORKER_ENV.items():
        os.environ.setdefault(k, v)


def _task(kind: str, name: str, out_dir: str, arg=None) -> tuple:
    """Worker: ("run", study) -> path; ("part", study, part name) -> its result; ("write", study, parts) -> path.
    Returns (value, seconds, CPU seconds, user-error message or None)."""
    _worker_env()
    from ..device import resolve
    from . import run_study, studies

    w, c = time.perf_counter(), time.process_time()
    try:
        if kind == "run":
            value = str(run_study(name, Path(out_dir)))
        else:
            module = resolve(studies()[name].partition(":")[0])
            if kind == "part":
                value = getattr(module, arg)()
            else:
                from ..plots import cached_text_layout

                with cached_text_layout():  # as run_study: the figures' texts laid out and rendered once
                    value = str(module.write(module.compute(arg), Path(out_dir) / name))
    except ExoOptError as exc:  # sent back as text: exception subclasses need not pickle
        return None, time.perf_counter() - w, time.process_time() - c, str(exc) or type(exc).__name__
    return value, time.perf_counter() - w, time.process_time() - c, None


def _context(preload: bool = True):
    """The workers' start method: forkserver (its server preloads PRELOAD, or only the lifeline), else spawn."""
    import multiprocessing as mp
    import sys

    if "forkserver" in mp.get_all_start_methods():
        from multiprocessing import forkserver

        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(list(PRELOAD if preload else PRELOAD[:1]))
        added = {k: v for k, v in {**SERVER_ENV, **WORKER_ENV}.items() if k not in os.environ}  # the caller's win
        from ._lifeline import PARENT_ENV, SERVER_PATH_ENV

        added[PARENT_ENV] = str(os.getpid())  # the server's lifeline (exo_opt/studies/_lifeline.py)
        # The server imports what this process imports: Python 3.11's forkserver ignores the sys.path it is given and
        # starts as `python -c` (the working folder first), so a working folder holding another exo_opt (a second
        # checkout) would be preloaded, and its code run by every worker. PYTHONSAFEPATH drops the working folder,
        # PYTHONPATH carries this process's path; the lifeline restores both for the workers (SERVER_PATH_ENV).
        saved = {k: os.environ.get(k) for k in ("PYTHONPATH", "PYTHONSAFEPATH")}
        added[SERVER_PATH_ENV] = repr(saved)
        os.environ.update(added)
        os.environ["PYTHONPATH"] = os.pathsep.join(p or os.getcwd() for p in sys.path)
        os.environ["PYTHONSAFEPATH"] = "1"
        try:
            forkserver.ensure_running()  # a server started now (and every worker it forks) has WORKER_ENV
        finally:
            for k in added:
                os.environ.pop(k, None)
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        return ctx
    return mp.get_context("spawn")


def run_studies(names: list[str], out_dir: Path, jobs: int | None = None) -> Iterator[StudyRun]:
    """Run the named studies into out_dir/<name>; yield each StudyRun in the order of `names`.

    jobs: worker processes (default: the available cores); 1 runs the studies one after another in this
    process (no parts: each study's own run).
    """
    out_dir = Path(out_dir)
    jobs = available_cores() if jobs is None else int(jobs)
    if jobs < 1:
        raise ExoOptError(f"--jobs {jobs}: give at least 1 worker process")
    if jobs == 1 or (len(names) == 1 and not study_parts(names[0])):
        from . import run_study

        for name in names:
            w, c = time.perf_counter(), time.process_time()
            path = run_study(name, out_dir)
            wall, cpu = time.perf_counter() - w, time.process_time() - c
            yield StudyRun(name, Path(path), wall, cpu, ((name, wall, cpu),))
        return
    yield from _parallel(names, out_dir, jobs)


def _parallel(names: list[str], out_dir: Path, jobs: int, task: Callable | None = None,
              plan: dict[str, _Study] | None = None) -> Iterator[StudyRun]:
    """The pool and the schedule; task(kind, name, out_dir, arg) runs in the workers (a picklable function;
    default `_task`, looked up when called: benchmarks/bench_study_tasks.py --timeline wraps it).
    plan: the studies and their parts (default: read from the study modules while the workers start)."""
    from concurrent.futures import ProcessPoolExecutor

    task = task or _task
    from ._lifeline import worker_lifeline

    # preloading pays where each worker runs several tasks (it then imports nearly everything anyway: `study all`);
    # for as many studies as workers it would only delay the first tasks by imports some of them never need
    preload = len(names) > jobs
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=_context(preload=preload),
                               initializer=worker_lifeline, initargs=(str(out_dir),))
    aside = None
    try:
        # the fork server (started by _context) preloads while this process reads the studies' parts and an ASIDE
        # study runs; asking for a worker before that would wait here for the server's preload (a fork request is
        # answered after it)
        plan = plan or {n: _Study(n, study_parts(n)) for n in names}
        aside = _aside(plan, out_dir, task) if preload else None
        for _ in range(jobs):  # all workers forked now, before the first task
            pool.submit(os.getpid)
        yield from _schedule(pool, jobs, plan, names, out_dir, task, aside[1:] if aside else None)
    except BaseException:  # an error, SIGINT or SIGTERM (StudyInterrupted): stop the workers now, not after their tasks
        for p in (pool, *(aside[:1] if aside else ())):
            _stop(p)
        raise
    pool.shutdown(wait=True)
    if aside:
        aside[0].shutdown(wait=True)


def _aside(plan: dict[str, "_Study"], out_dir: Path, task: Callable):
    """While the fork server preloads: the first ASIDE study of the plan started in a one-process pool of its own
    ((that pool, the task's future, the study's name), or None when the plan has none). Its process is a worker like
    the pool's (worker_lifeline: it ends, removing its staging folder, when this process dies) that imports what its
    study needs itself. Forked from this process when it has no other thread (it then starts with numpy and the
    study modules loaded: ~0.5 s CPU less than a fresh interpreter), else spawned: a fork taken while another thread
    (a terminal's progress line, a caller's) holds a lock, stderr's say, would leave the copy waiting on it for ever."""
    import multiprocessing as mp
    import threading
    from concurrent.futures import ProcessPoolExecutor

    from ._lifeline import worker_lifeline

    name = next((n for n in ASIDE if n in plan and not plan[n].parts), None)
    if name is None:
        return None
    fork = "fork" in mp.get_all_start_methods() and threading.active_count() == 1
    pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("fork" if fork else "spawn"),
                               initializer=worker_lifeline, initargs=(str(out_dir),))
    plan[name].started = time.perf_counter()
    return pool, pool.submit(task, "run", name, str(out_dir), None), name


def _stop(pool) -> None:
    """End a pool's workers at once (SIGTERM: each removes its staging folder and exits), then shut it down."""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # no public way before Python 3.14
    for proc in procs:
        try:
            proc.terminate()
        except (OSError, ValueError):
            pass
    for proc in procs:
        proc.join(timeout=1.0)
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=1.0)
    pool.shutdown(wait=True, cancel_futures=True)


def _schedule(pool, jobs: int, plan: dict[str, _Study], names: list[str], out_dir: Path,
              task: Callable, aside: tuple | None = None) -> Iterator[StudyRun]:
    """Hand tasks to the pool's `jobs` workers (one each at a time), writes first; yield in registry order.
    aside: (future, study name) of a whole study already running outside the pool (`_aside`)."""
    from concurrent.futures import FIRST_COMPLETED, wait

    running: dict = {aside[0]: ("run", aside[1], None)} if aside else {}
    outside = 1 if aside else 0  # of `running`, not in the pool
    ready = []  # (priority, order, kind, study, arg): lowest first
    for i, s in enumerate(plan.values()):
        if aside and s.name == aside[1]:
            continue
        if s.parts:
            for p in s.parts:
                ready.append((-(_expected(f"{s.name}:{p}") + _expected(f"{s.name}:write")), i, "part", s.name, p))
        else:
            ready.append((-_expected(s.name), i, "run", s.name, None))
    ready.sort()
    finished: dict[str, StudyRun] = {}
    next_out = 0
    try:
        while ready or running:
            while ready and len(running) - outside < jobs:
                _, _, kind, name, arg = ready.pop(0)
                study = plan[name]
                study.started = study.started or time.perf_counter()
                running[pool.submit(task, kind, name, str(out_dir), arg)] = (kind, name, arg)
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                kind, name, arg = running.pop(fut)
                if aside and fut is aside[0]:
                    outside = 0
                value, wall, cpu, error = fut.result()
                if error is not None:
                    raise ExoOptError(f"study {name}: {error}")
                study = plan[name]
                study.cpu += cpu
                study.tasks.append((name if kind == "run" else f"{name}:{arg if kind == 'part' else 'write'}", wall, cpu))
                if kind == "part":
                    study.results[arg] = value
                    if len(study.results) == len(study.parts):  # all parts in: write it next
                        ready.insert(0, (float("-inf"), 0, "write", name, study.results))
                else:
                    finished[name] = StudyRun(name, Path(value), time.perf_counter() - study.started, study.cpu,
                                              tuple(study.tasks))
            while next_out < len(names) and names[next_out] in finished:
                yield finished[names[next_out]]
                next_out += 1
    except BaseException:
        for fut in running:
            fut.cancel()
        raise
