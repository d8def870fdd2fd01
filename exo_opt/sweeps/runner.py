"""Running a sweep's points: in this process, on a local pool of worker processes, or on Dask.

Local pool (default). Worker processes are forks of this process where that is safe (Linux, and a
single thread runs here: no other thread's lock can be caught mid-way). A fork starts in milliseconds
with the task's state (plant, Context, catalog) and the caches its first point filled, copy-on-write,
where a fresh interpreter spends 0.5-2.5 s of CPU importing Drake, building the state and warming it
(benchmarks/bench_sweeps.py prints both). Otherwise (another thread runs here, another system,
`START_METHOD = "spawn"`) the workers are fresh interpreters that build the state once. Either way
nothing of the caller's __main__ is re-imported, and the workers evaluate chunks of points sent over a
socket. Chunks are sized from the measured time per point (about `CHUNK_S` of work each, smaller towards
the end so the workers finish together), so inter-process traffic is a few messages per second whatever
the point cost; two chunks are queued per worker so that none waits for the next.

This process evaluates no points while it has a pool (a point that crashes its interpreter takes down a
worker, not the sweep), except the first point before it forks the workers (so that they inherit the
caches it fills instead of filling them once each) and, in automatic mode, the first two points that
measure the cost. A sweep too short to repay a pool by that measure (under `FORK_BREAK_EVEN_S` of work
for forked workers; under `POOL_BREAK_EVEN_S` plus twice the task's warm-up for fresh interpreters) runs
here alone, and says so (`Stats.reason`, printed by `exo-opt sweep`). A worker that dies (e.g. a Drake
abort) has its chunk split and re-run point by point on a fresh worker; a point that kills a worker on
its own gets an error row. Every process evaluating points keeps the memory its points free for the next ones
(exo_opt.memory.keep_freed_memory, in timed_chunk and every command; forks inherit the setting).

Faults. Workers ignore SIGINT (a terminal's Ctrl-C reaches the whole process group; this
process decides) and die with this process: Linux's PR_SET_PDEATHSIG, plus a thread polling
the parent's pid on other systems, so a kill -9 of the sweep leaves no worker behind.
SIGINT/SIGTERM raise `SweepInterrupted` here; the workers are terminated (SIGKILL after
`STOP_GRACE_S`), the rows already written stay.

Dask (`scheduler` given). The address is checked and probed with a plain TCP connection first
(unreachable: an error within `CONNECT_TIMEOUT_S`), then chunks are submitted as tasks, at most
two per worker in flight; each Dask worker builds its own state from the model name or design
file (exo_opt must be installed there, and design files reachable at the same paths).
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Callable

from ..errors import ExoOptError
from .task import Task, setup_seconds, timed_chunk

CHUNK_S = 1.0  # target work per chunk on a local pool, s: the traffic (~1 ms a chunk) is amortised ~1000 times
# and a chunk holds enough consecutive points for Task.run_batch to share work (one basis per subject height)
TAIL_CHUNK_S = 0.1  # the smallest chunk towards the end of a sweep, s of work
INLINE_CHUNK_S = 0.5  # in this process: rows reach the CSV (and the progress line) at least this often
DASK_CHUNK_S = 1.0  # per Dask task: amortises its scheduling overhead (ms) many times over
START_METHOD = "auto"  # "auto": fork where safe (see the module docstring), else "spawn"; "fork" / "spawn" force one
FORK_BREAK_EVEN_S = 1.0  # forked workers: below this much estimated work a pool is not worth its traffic and its
# tail (about TAIL_CHUNK_S); a fork has no start-up to repay (measured: ready 0.05-0.26 s into the run at load 7-12,
# with no CPU of its own; benchmarks/bench_sweeps.py)
POOL_BREAK_EVEN_S = 8.0  # below this much estimated work (plus twice the task's own warm-up: its state and the
# caches its first point fills, e.g. a catalog's drives) a pool does not pay: its workers take ~1-2.5 s to start
# (a fresh interpreter importing Drake; measured 0.5-2.5 s for two on the loaded 2-core machine) plus that
# warm-up, and 2 workers then win only after about twice that (benchmarks/bench_sweeps.py: break-even points)
STOP_GRACE_S = 0.5  # SIGTERM -> SIGKILL of workers that have not exited
CONNECT_TIMEOUT_S = 3.0
MEMORY_PER_WORKER_B = 400 * 2**20  # a worker with Drake and a plant: ~250-400 MB resident


class SweepInterrupted(BaseException):
    """SIGINT or SIGTERM arrived while points were running (the rows written so far are kept).

    A BaseException, as KeyboardInterrupt: raised inside a point's evaluation in this process, it must end the
    sweep, not become that point's error row (the tasks turn every Exception of a point into its row)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@dataclass
class Stats:
    done: int = 0  # points finished in this run
    errors: int = 0
    seconds: float = 0.0
    workers: int = 1
    mode: str = "inline"
    per_point_s: float | None = None  # wall time per point in the evaluating processes (from whole chunks)
    cpu_per_point_s: float | None = None  # CPU time per point there (load-independent; a Dask worker's process)
    parent_cpu_s: float = 0.0  # CPU time of this process during the run (rows, CSV, pool or Dask traffic)
    startup_s: float | None = None  # pool: from starting the workers until all of them are ready
    done_before_ready: int = 0  # pool: points finished before every worker was ready
    start: str = ""  # pool: how its workers started, "fork" or "spawn" (fresh interpreters)
    reason: str = ""  # why this mode (automatic mode: why no pool, or the estimate that started one)
    # where the time went (benchmarks/bench_sweeps.py prints it): every chunk as (process id, start s, end s, points),
    # times from the start of the run; the evaluating processes' CPU over the run (s): a pool worker's from its
    # interpreter's start (imports and state included), a Dask worker's from its first chunk's start to its last's end
    spans: list = field(default_factory=list)
    worker_cpu_s: dict = field(default_factory=dict)  # process id -> CPU s
    ready_s: dict = field(default_factory=dict)  # pool: process id -> (s from the start of the run, its CPU s) when ready


def max_workers() -> tuple[int, str]:
    """The most local workers worth starting, and why: CPU-bound processes, one per core, memory permitting."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    try:
        avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        by_memory = max(1, int(avail // MEMORY_PER_WORKER_B))
    except (ValueError, OSError, AttributeError):
        by_memory = cores
    if by_memory < cores:
        return by_memory, (f"each worker holds its own Drake plant (~{MEMORY_PER_WORKER_B // 2**20} MB) and "
                           f"{avail / 2**30:.1f} GB of memory is free")
    return cores, (f"this machine has {cores} CPU core(s) available and each worker is a CPU-bound process: more "
                   "workers than cores only queue; use --scheduler ADDRESS for a cluster")


def check_workers(workers: int | None) -> int | None:
    """The --workers value: None (automatic) or a whole number in [1, max_workers()]."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ExoOptError(f"--workers {workers!r}: give a whole number >= 1")
    cap, why = max_workers()
    if workers > cap:
        raise ExoOptError(f"--workers {workers}: at most {cap} here, because {why}")
    return workers


class Progress:
    """A progress bar on a terminal (tqdm); otherwise (a log, a pipe, a cluster job) one line per 5 % on
    stderr, since a sweep can run for hours unattended. EXO_OPT_NO_PROGRESS=1 silences both (as for every
    long command, exo_opt.progress)."""

    def __init__(self, total: int, already: int, label: str, stream=None, enabled: bool = True):
        import os

        self.total, self.count, self.errors, self.label = total, already, 0, label
        self.stream = stream or sys.stderr
        self.enabled = enabled and total > 0 and not os.environ.get("EXO_OPT_NO_PROGRESS")
        self.t0 = time.perf_counter()
        self.bar = None
        self.next_pct = 5 * (100 * already // (5 * max(total, 1)) + 1)
        if self.enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from tqdm import tqdm

                class _Bar(tqdm):
                    monitor_interval = 0  # no monitor thread: this process stays single-threaded (can_fork)

                self.bar = _Bar(total=total, initial=already, desc=label, unit="pt", file=self.stream,
                                dynamic_ncols=True, leave=False)
            except ImportError:  # no tqdm: lines
                self.bar = None

    def update(self, n: int, errors: int) -> None:
        self.count += n
        self.errors += errors
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(n)
            if errors:
                self.bar.set_postfix(errors=self.errors)
            return
        pct = 100 * self.count // self.total
        if pct >= self.next_pct:
            dt = time.perf_counter() - self.t0
            print(f"{self.label}: {self.count}/{self.total} points ({pct}%), {self.errors} error(s), {dt:.1f} s",
                  file=self.stream, flush=True)
            self.next_pct = 5 * (pct // 5 + 1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _signals:
    """Within the block, SIGINT and SIGTERM raise SweepInterrupted (main thread only)."""

    def __enter__(self):
        self.saved = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.saved[sig] = signal.signal(sig, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise SweepInterrupted(signum)

    def __exit__(self, *exc):
        for sig, handler in self.saved.items():
            signal.signal(sig, handler)
        return False


@dataclass
class _Estimate:
    """Running estimate of seconds per point (from whole chunks)."""

    seconds: float = 0.0
    points: int = 0
    cpu: float = 0.0
    t0: float = field(default_factory=time.time)  # the run's start (time.time(), as the chunks' spans)
    spans: list = field(default_factory=list)
    first_cpu: dict = field(default_factory=dict)  # process id -> its CPU s when its first chunk started
    last_cpu: dict = field(default_factory=dict)  # process id -> its CPU s when its last chunk ended

    def add(self, n: int, dt: float, cpu: float = 0.0, where: tuple | None = None) -> None:
        self.seconds += dt
        self.points += n
        self.cpu += cpu
        if where is not None:  # (process id, start, end, its CPU so far) from timed_chunk
            pid, w0, w1, cum = where
            self.spans.append((pid, w0 - self.t0, w1 - self.t0, n))
            self.first_cpu.setdefault(pid, cum - cpu)
            self.last_cpu[pid] = cum

    @property
    def per_point(self) -> float | None:
        return self.seconds / self.points if self.points else None

    def record(self, stats: "Stats", since_start: bool = False) -> None:
        """Into stats; since_start: the workers' CPU counted from their start (pool), else from their first chunk."""
        stats.per_point_s = self.per_point
        stats.cpu_per_point_s = self.cpu / self.points if self.points else None
        stats.spans = sorted(self.spans, key=lambda s: (s[0], s[1]))
        own = os.getpid()
        stats.worker_cpu_s = {pid: c - (0.0 if since_start else self.first_cpu[pid])
                              for pid, c in self.last_cpu.items() if pid != own}

    def chunk(self, remaining: int, workers: int, target: float) -> int:
        """Points for the next chunk: about `target` s of work, smaller towards the end so the workers finish
        together, but never under TAIL_CHUNK_S of work (tiny chunks would cost traffic and lose Task.run_batch's
        sharing; the finish is then uneven by at most that)."""
        per = self.per_point
        if per is None:
            return 1
        per = max(per, 1e-7)
        balanced = math.ceil(remaining / (2 * max(workers, 1)))  # the tail finishes together
        size = max(min(int(target / per), balanced), int(min(target, TAIL_CHUNK_S) / per))
        return max(1, min(size, 5000, remaining))


@dataclass
class Job:
    """Everything a worker needs: the task descriptor, the model, the model loader (all plain strings)."""

    task: Task
    model: str
    loader: str | None
    todo: deque = field(default_factory=deque)  # (point id, given parameters)
    solo: deque = field(default_factory=deque)  # points of a chunk whose worker died: re-run one at a time
    private_fds: tuple = ()  # descriptors a forked worker closes: the output's file and lock stay this process's

    @property
    def remaining(self) -> int:
        return len(self.todo) + len(self.solo)

    def take(self, n: int) -> list[tuple[int, dict]]:
        if self.solo:
            return [self.solo.popleft()]
        return [self.todo.popleft() for _ in range(min(n, len(self.todo)))]


def execute(job: Job, write: Callable[[list], None], workers: int | None = None, client=None,
            progress: Progress | None = None, idle: Callable[[], None] | None = None) -> Stats:
    """Run every point of `job.todo`; `write(rows)` gets each finished chunk's rows as they finish.

    client: a dask.distributed Client (from `connect`) to run on a cluster (closed at the end).
    idle: work this process does once while a pool's or a cluster's workers have their chunks queued (e.g. the
    summary's imports), instead of after the last point; its exceptions are ignored here (the same work, done
    again where it belongs, raises them there). Not called when the points run in this process.
    """
    stats = Stats()
    t0, c0 = time.perf_counter(), time.process_time()
    progress = progress or Progress(job.remaining, 0, "sweep", enabled=False)

    def emit(rows):
        write(rows)
        errs = sum(1 for r in rows if r[1] == "error")
        stats.done += len(rows)
        stats.errors += errs
        progress.update(len(rows), errs)

    try:
        with _signals():
            if client is not None:
                _run_dask(job, emit, client, stats, idle)
            else:
                _run_local(job, emit, workers, stats, idle)
    finally:
        progress.close()
        stats.seconds = time.perf_counter() - t0
        stats.parent_cpu_s = time.process_time() - c0
    return stats


# ---------------------------------------------------------------- in this process / local pool

def _run_inline(job: Job, emit, est: _Estimate):
    """Evaluate every remaining point here, chunk by chunk (a chunk's rows are written as it finishes)."""
    while job.remaining:
        chunk = job.take(est.chunk(job.remaining, 1, INLINE_CHUNK_S))
        rows, dt, cpu, where = timed_chunk(job.task, job.model, job.loader, chunk)
        est.add(len(chunk), dt, cpu, where)
        emit(rows)


def _call_idle(idle) -> None:
    try:
        idle()
    except Exception:  # noqa: BLE001 - see execute: the work is done again later, where its error is reported
        pass


def _run_local(job: Job, emit, workers: int | None, stats: Stats, idle=None) -> None:
    est = _Estimate()
    if workers == 1 or job.remaining <= 1:
        stats.reason = "--workers 1" if workers == 1 else "a single point"
        _run_inline(job, emit, est)
        est.record(stats)
        return
    if workers is None:  # automatic: a pool only where it repays its start-up
        first = []
        for _ in range(min(2, job.remaining)):  # measure two points here: the first also fills lazy caches
            chunk = job.take(1)
            rows, dt, cpu, where = timed_chunk(job.task, job.model, job.loader, chunk)
            est.add(1, dt, cpu, where)
            first.append(dt)
            emit(rows)
        per_point = first[-1] if first else 0.0
        if can_fork():  # a forked worker starts with this process's state and the caches its first points filled
            needed = FORK_BREAK_EVEN_S
        else:  # each fresh worker builds the state and fills the same caches before its first result
            warm_up = setup_seconds(job.task, job.model, job.loader) + (max(first[0] - first[-1], 0.0) if first else 0.0)
            needed = POOL_BREAK_EVEN_S + 2 * warm_up
        work = job.remaining * per_point
        if not job.remaining or work < needed:
            stats.reason = (f"automatic: no pool, too short to repay one (about {work:.2g} s of work left by its first "
                            f"points' cost; a pool pays above {needed:.2g} s)")
            _run_inline(job, emit, est)
            est.record(stats)
            return
        workers, why = max_workers()
        workers = min(workers, job.remaining)
        if workers < 2:
            stats.reason = f"automatic: no pool, one worker at most ({why})"
            _run_inline(job, emit, est)
            est.record(stats)
            return
        stats.reason = f"automatic: a pool of {workers} (about {work:.2g} s of work left; a pool pays above {needed:.2g} s)"
    elif can_fork() and job.remaining > workers:
        # forked workers inherit this process's state and caches: its first point evaluated here fills the lazy
        # caches (a catalog's drive sets, the compiled kernels, a motion's timing) once, not once per worker
        # (the automatic mode's first points do the same)
        rows, dt, cpu, where = timed_chunk(job.task, job.model, job.loader, job.take(1))
        est.add(1, dt, cpu, where)
        emit(rows)
    pool = _Pool(job, workers)
    stats.mode, stats.workers, stats.start = "pool", workers, ("fork" if pool.fork else "spawn")
    try:
        pool.run(emit, est, stats, idle)
    finally:
        pool.stop()
    est.record(stats, since_start=True)


def worker_main(fd: int, parent_pid: int) -> None:
    """A pool worker (`python -m exo_opt.sweeps.worker FD PID`): die with the parent, ignore SIGINT,
    build the state, then evaluate chunks from the socket until told to stop."""
    from multiprocessing.connection import Connection

    from .task import error_message, state_for

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a forked worker: not this process's SweepInterrupted handler
    _die_with_parent(parent_pid)
    conn = Connection(fd)
    try:
        task, model, loader = conn.recv()
        state_for(task, model, loader)
        conn.send(("ready", (time.time(), time.process_time())))
    except (EOFError, OSError):
        return
    except BaseException as exc:  # noqa: BLE001 - reported to the parent as the reason
        conn.send(("setup-error", error_message(exc)))
        return
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        cid, chunk = msg
        conn.send(("rows", (cid, *timed_chunk(task, model, loader, chunk))))


def _die_with_parent(parent_pid: int) -> None:
    """Exit when the parent dies: PR_SET_PDEATHSIG (Linux) and a polling thread (everywhere)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)

    def watch():
        while True:
            time.sleep(0.25)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="exo-opt-parent-watch").start()


# One CPU-bound worker per core: threaded BLAS inside each (OpenBLAS starts one thread per core) would put
# workers x cores threads on the cores and, measured, made the batched evaluation 2.5x slower on the loaded
# 2-core machine. Dask's nanny sets the same for its workers (distributed.nanny.pre-spawn-environ).
from ..threads import BLAS_THREAD_ENV as WORKER_THREAD_ENV  # noqa: E402 - the one list of these names


def worker_environment() -> dict:
    """This process's environment with single-threaded BLAS/OpenMP for a pool worker (a user's setting kept)."""
    env = dict(os.environ)
    for name in WORKER_THREAD_ENV:
        env.setdefault(name, "1")
    return env


def can_fork() -> bool:
    """Whether pool workers may be forks of this process: START_METHOD allows it, Linux, and a single thread runs
    here (Python's and native ones, e.g. a BLAS pool: a fork copies only the calling thread, so a lock another
    thread holds would stay held in the child)."""
    if START_METHOD == "spawn" or not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    if START_METHOD == "fork":
        return True
    try:
        return threading.active_count() == 1 and len(os.listdir("/proc/self/task")) == 1
    except OSError:
        return False


class _Forked:
    """A forked worker, with the part of subprocess.Popen's interface the pool uses (pid, wait, terminate, kill)."""

    def __init__(self, pid: int):
        self.pid, self.returncode = pid, None

    def poll(self) -> int | None:
        if self.returncode is None:
            try:
                pid, status = os.waitpid(self.pid, os.WNOHANG)
            except ChildProcessError:  # reaped elsewhere
                self.returncode = -1
                return self.returncode
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)  # as Popen: the exit code, or -signal
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        import subprocess

        deadline = None if timeout is None else time.monotonic() + timeout
        delay = 0.0005
        while self.poll() is None:
            if deadline is not None and time.monotonic() >= deadline:
                raise subprocess.TimeoutExpired(f"sweep worker {self.pid}", timeout)
            time.sleep(delay)
            delay = min(2 * delay, 0.02)
        return self.returncode

    def _signal(self, sig) -> None:
        if self.poll() is None:
            try:
                os.kill(self.pid, sig)
            except ProcessLookupError:
                pass

    def terminate(self) -> None:
        self._signal(signal.SIGTERM)

    def kill(self) -> None:
        self._signal(signal.SIGKILL)


@dataclass
class _Worker:
    proc: object  # subprocess.Popen
    conn: object  # multiprocessing.connection.Connection over a socketpair
    ready: bool = False
    chunks: deque = field(default_factory=deque)  # chunks in flight, oldest first (at most IN_FLIGHT)


class _Pool:
    """N worker processes fed chunks over sockets: forks of this process where can_fork(), else fresh interpreters
    (`python -m exo_opt.sweeps.worker`).

    Not multiprocessing's start methods: its spawn and forkserver re-import the caller's __main__ in every
    worker (a script without a __main__ guard, or code piped to python, would not work), and its fork gives no
    control over what the child keeps.
    """

    MAX_RESTARTS = 8
    IN_FLIGHT = 2  # chunks queued per worker: the next one is there when it finishes the current one

    def __init__(self, job: Job, n: int):
        self.job, self.n = job, n
        self.workers: list[_Worker] = []
        self.restarts = 0
        self.started = time.perf_counter()
        self.fork = can_fork()
        for _ in range(n):
            self.workers.append(self._spawn())

    def _spawn(self) -> _Worker:
        import socket
        import subprocess
        from multiprocessing.connection import Connection

        mine, theirs = socket.socketpair()
        if self.fork and not can_fork():  # a restart after a thread started here: fresh interpreters from now on
            self.fork = False
        if self.fork:
            proc = self._fork(mine, theirs)
            conn = Connection(mine.detach())
            conn.send((self.job.task, self.job.model, self.job.loader))  # its state is built already: a cache hit
            return _Worker(proc, conn)
        try:
            proc = subprocess.Popen([sys.executable, "-m", "exo_opt.sweeps.worker", str(theirs.fileno()),
                                     str(os.getpid())], pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
                                    env=worker_environment())
        finally:
            theirs.close()
        conn = Connection(mine.detach())
        conn.send((self.job.task, self.job.model, self.job.loader))
        return _Worker(proc, conn)

    def _fork(self, mine, theirs) -> _Forked:
        """Fork a worker: the child keeps its end of the socket, drops this process's (the other workers' sockets,
        the output's file and lock), reads nothing from stdin, runs worker_main and exits without cleaning up
        what is this process's (os._exit: no atexit, no buffers flushed twice)."""
        parent = os.getpid()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the worker
            code = 0
            try:
                mine.close()
                for w in self.workers:
                    w.conn.close()
                for fd in self.job.private_fds:
                    try:
                        os.close(fd)
                    except OSError:
                        pass
                null = os.open(os.devnull, os.O_RDONLY)
                os.dup2(null, 0)
                os.close(null)
                worker_main(theirs.detach(), parent)
            except BaseException:  # noqa: BLE001 - the parent sees the exit code
                code = 1
            finally:
                os._exit(code)
        theirs.close()
        return _Forked(pid)

    def run(self, emit, est: _Estimate, stats: Stats | None = None, idle=None) -> None:
        from multiprocessing.connection import wait

        job = self.job
        done = 0
        while job.remaining or any(w.chunks for w in self.workers):
            ready_workers = [w for w in self.workers if w.ready]
            for w in ready_workers:
                while len(w.chunks) < (1 if job.solo else self.IN_FLIGHT) and job.remaining:
                    chunk = job.take(est.chunk(job.remaining, len(ready_workers) * self.IN_FLIGHT, CHUNK_S))
                    w.chunks.append(chunk)
                    try:
                        w.conn.send((0, chunk))
                    except OSError:
                        self._died(w, emit)
                        break
            if idle is not None and len(ready_workers) == len(self.workers) and (
                    not job.remaining or all(len(w.chunks) >= self.IN_FLIGHT for w in ready_workers)):
                _call_idle(idle)  # every worker has its next chunk queued: this process has time
                idle = None
            handles = {w.conn: w for w in self.workers}
            for h in wait(list(handles), timeout=0.2):
                w = handles[h]
                try:
                    kind, payload = w.conn.recv()
                except (EOFError, OSError):
                    self._died(w, emit)
                    continue
                if kind == "ready":
                    w.ready = True
                    if stats is not None:
                        stats.ready_s[w.proc.pid] = (payload[0] - est.t0, payload[1])
                    if stats is not None and stats.startup_s is None and all(x.ready for x in self.workers):
                        stats.startup_s, stats.done_before_ready = time.perf_counter() - self.started, done
                elif kind == "setup-error":
                    raise ExoOptError(f"a sweep worker could not set up task {job.task.name}: {payload}")
                else:
                    _, rows, dt, cpu, where = payload
                    est.add(len(w.chunks.popleft()), dt, cpu, where)
                    done += len(rows)
                    emit(rows)

    def _died(self, w: _Worker, emit) -> None:
        """Replace a dead worker; re-run its chunk point by point (a point that kills a worker alone: error row)."""
        try:
            code = w.proc.wait(timeout=2)
        except Exception:  # noqa: BLE001 - still alive but its socket broke: end it
            w.proc.kill()
            code = w.proc.wait()
        w.conn.close()
        if w not in self.workers:
            return
        self.workers.remove(w)
        pending = [p for chunk in w.chunks for p in chunk]
        if len(pending) > 1 or (pending and len(w.chunks[0]) > 1):
            self.job.solo.extend(pending)  # run alone to find the point that kills its worker
        elif pending:
            emit([(pending[0][0], "error", f"the worker process died (exit code {code}) while evaluating "
                                           "this point")])
        if self.restarts >= self.MAX_RESTARTS:
            raise ExoOptError(f"sweep workers died {self.restarts + 1} times (last exit code {code}); "
                              "the rows finished so far are kept")
        self.restarts += 1
        self.workers.append(self._spawn())

    def stop(self) -> None:
        """End every worker: ask politely, then SIGTERM, then SIGKILL after STOP_GRACE_S."""
        import subprocess

        for w in self.workers:
            try:
                if not w.chunks and w.ready:
                    w.conn.send(None)
            except (OSError, ValueError):
                pass
        deadline = time.monotonic() + 0.2
        for w in self.workers:
            try:
                w.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                w.proc.terminate()
        deadline = time.monotonic() + STOP_GRACE_S
        for w in self.workers:
            try:
                w.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                w.proc.kill()
                w.proc.wait()
            w.conn.close()


# ---------------------------------------------------------------- Dask

def check_scheduler_address(address: str) -> tuple[str, int]:
    """(host, port) of a Dask scheduler address tcp://HOST:PORT (or tls://), else ExoOptError."""
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme not in ("tcp", "tls") or not parts.hostname or port is None or not 0 < port < 65536 \
            or parts.path not in ("", "/"):
        raise ExoOptError(f"--scheduler {address!r}: give a Dask scheduler address tcp://HOST:PORT "
                          "(e.g. tcp://10.0.0.5:8786)")
    return parts.hostname, port


def connect(address: str):
    """A dask.distributed Client for a reachable scheduler, or one clear ExoOptError within seconds."""
    import socket

    host, port = check_scheduler_address(address)
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or type(exc).__name__)
        raise ExoOptError(f"--scheduler {address}: cannot reach a scheduler there ({reason} within "
                          f"{CONNECT_TIMEOUT_S:g} s); start one (`dask scheduler`) or check the address") from None
    try:
        from dask.distributed import Client
    except ImportError:
        raise ExoOptError("--scheduler needs dask.distributed: pip install 'exo_opt[cluster]'") from None
    levels = quiet_dask_logging()
    try:
        client = Client(address if "://" in address else f"tcp://{address}", timeout=f"{2 * CONNECT_TIMEOUT_S:g}s")
    except (Exception, MemoryError) as exc:  # noqa: BLE001 - a non-Dask service there, a handshake timeout, ...
        # the TCP connection opened above, so something listens there; a MemoryError or a decoding error is its
        # non-Dask reply read as a Dask frame length (e.g. a proxy's HTTP answer)
        why = (f"no Dask handshake within {2 * CONNECT_TIMEOUT_S:g} s" if isinstance(exc, OSError)
               else "its reply is not Dask's protocol: another service or a proxy on that port?")
        raise ExoOptError(f"--scheduler {address}: the address did not answer as a Dask scheduler ({why}); check the "
                          "address and port of the scheduler (`dask scheduler` prints it)") from None
    finally:
        for logger, level in levels.items():
            logger.setLevel(level)
    return client


def quiet_dask_logging() -> dict:
    """Silence Dask's loggers (below CRITICAL) and return their previous levels. Not only "distributed": Dask's own
    logging configuration gives "distributed.client" and "distributed.gc" levels of their own, so quieting the
    parent alone let "Couldn't gather 1 keys, rescheduling" through after a SIGINT (a second stderr line)."""
    import logging

    names = ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    loggers = [logging.getLogger(n) for n in names]
    levels = {lg: lg.level for lg in loggers if lg.name == "distributed" or lg.level != logging.NOTSET}
    for lg in levels:
        lg.setLevel(logging.CRITICAL)
    return levels


def dask_workers(client) -> int:
    """The number of workers of a connected cluster (an ExoOptError if it has none)."""
    n = len(client.scheduler_info().get("workers", {}))
    if n < 1:
        address = client.scheduler.address
        client.close()
        raise ExoOptError(f"--scheduler {address}: the scheduler has no workers; start some (`dask worker {address}`)")
    return n


def _run_dask(job: Job, emit, client, stats: Stats, idle=None) -> None:
    from dask.distributed import as_completed

    futures = []
    try:
        n_workers = dask_workers(client)
        stats.mode, stats.workers = "dask", n_workers
        est = _Estimate()
        chunks: dict = {}

        def submit():
            chunk = job.take(est.chunk(job.remaining, n_workers, DASK_CHUNK_S))
            fut = client.submit(timed_chunk, job.task, job.model, job.loader, chunk, pure=False)
            chunks[fut.key] = chunk
            futures.append(fut)
            return fut

        first = [submit() for _ in range(min(n_workers, job.remaining))]  # one point each: measures the cost
        ac = as_completed(first)
        for fut in ac:
            chunk = chunks.pop(fut.key)
            try:
                rows, dt, cpu, where = fut.result()
                est.add(len(chunk), dt, cpu, where)
            except Exception as exc:  # noqa: BLE001 - the cluster lost the task (e.g. a killed worker)
                rows = [(pid, "error", f"the Dask task failed: {type(exc).__name__}: {exc}") for pid, _ in chunk]
            emit(rows)
            futures.remove(fut)
            while job.remaining and len(futures) < 2 * n_workers:
                ac.add(submit())
            if idle is not None and (len(futures) >= 2 * n_workers or not job.remaining):
                _call_idle(idle)  # every worker has its next task queued: this process has time
                idle = None
        est.record(stats)
    finally:
        import sys

        interrupted = sys.exc_info()[0] is not None  # SIGINT/SIGTERM or an error on its way out
        levels = quiet_dask_logging()  # cancelling and closing: no warnings of Dask's on stderr
        try:
            if futures:
                client.cancel(futures)
            client.close(timeout=2)
        except Exception:  # noqa: BLE001 - closing a lost connection: nothing more to do
            pass
        if not interrupted:  # a finished sweep leaves the caller's logging as it was (an interrupted one exits)
            for logger, level in levels.items():
                logger.setLevel(level)
