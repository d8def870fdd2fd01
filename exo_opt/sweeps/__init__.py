"""Parameter sweeps over any task: config files, a local pool or Dask, a resumable results.csv.

    plan = make_plan(read_config("payload.toml"), tasks)     # everything checked, nothing run
    outcome = run_sweep(plan, out_dir="sweeps/payload")      # DIR/results.csv, config.toml, summary

A task (exo_opt.sweeps.task.Task) is a plain function of one point's parameters returning scalar
results; the engine's own are torques, timing and size for any design (exo_opt.sweeps.tasks),
device packages add theirs through `Device.tasks` (ntu4: springs; lan: lan, synth) and the
command layer passes the merged table in. See config.py for the file format, results.py for
the CSV and resume, runner.py for the execution and its fault handling.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from ..errors import ExoOptError
from ..files import resolve_path
from .config import SweepConfig, parse_config, points, read_config
from .results import CsvSink, MemorySink, load_results
from .runner import Job, Progress, Stats, SweepInterrupted, check_workers, execute, max_workers
from .task import Param, Task, state_for

__all__ = ["Param", "Task", "SweepConfig", "SweepPlan", "SweepInterrupted", "Outcome", "make_plan", "run_sweep",
           "read_config", "parse_config", "load_results", "check_workers", "max_workers"]


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: the task, its model, every point (given parameters) and the CSV columns."""

    config: SweepConfig
    task: Task
    model: str  # a built-in name, a design file (absolute) or the device name
    loader: str | None  # "module:function" turning `model` into a design (design tasks), else None
    names: tuple[str, ...]  # parameter columns
    columns: tuple[str, ...]  # result columns
    points: tuple[dict, ...]
    headline: tuple[str, ...]  # result columns for the summary figure ("{j}" expands per joint)


@dataclass
class Outcome:
    plan: SweepPlan
    stats: Stats
    out_dir: Path | None
    skipped: int  # rows kept from an earlier run (--resume)
    ok: int  # finished rows with status ok
    finished: int  # finished rows (ok + error)
    _memory: list | None = None

    @property
    def rows(self) -> list[dict]:
        """Every finished row in point order (parameters, results, status, error), values parsed."""
        if self._memory is None:
            self._memory = load_results(self.out_dir / "results.csv")
        return self._memory

    @property
    def complete(self) -> bool:
        return self.finished == len(self.plan.points)


def make_plan(cfg: SweepConfig, tasks: Mapping[str, Task], loader: str | None = None,
              builtin_models: tuple[str, ...] = ()) -> SweepPlan:
    """Check a config against its task (names, types, ranges, combinations) and list its points."""
    if cfg.task not in tasks:
        raise ExoOptError(f"sweep config {cfg.path}: [sweep].task: unknown task {cfg.task!r}; tasks: "
                          f"{', '.join(sorted(tasks))}")
    task = tasks[cfg.task]
    if task.models:
        model = cfg.model or task.models[0]
        if model not in task.models:
            raise ExoOptError(f"sweep config {cfg.path}: [sweep].model: task {task.name} runs on "
                              f"{', '.join(task.models)}, not {model!r}")
        used_loader = None
    else:
        if cfg.model is None:
            raise ExoOptError(f"sweep config {cfg.path}: [sweep].model is required for task {task.name}: a built-in "
                              f"design ({', '.join(builtin_models) or 'see exo-opt models'}) or a design file")
        model = cfg.model
        if model not in builtin_models:
            base = cfg.path.parent if cfg.path else Path.cwd()
            f = resolve_path(base / model, f"sweep config {cfg.path}: [sweep].model")
            if not f.is_file():
                raise ExoOptError(f"sweep config {cfg.path}: [sweep].model: {model!r} is neither a built-in design "
                                  f"({', '.join(builtin_models)}) nor a design file (looked for {f})")
            model = str(f)
        used_loader = loader
    try:
        state = state_for(task, model, used_loader)
    except ExoOptError as exc:
        raise ExoOptError(f"sweep config {cfg.path}: [sweep].model: {exc}") from None
    pts = points(cfg, tuple(state.parameters))
    try:
        state.check(set(cfg.names))
    except ExoOptError as exc:
        raise ExoOptError(f"sweep config {cfg.path}: {exc}") from None
    check_files(cfg, state, pts)
    check_points = getattr(state, "check_points", None)  # values that cannot run, refused before the first point
    if check_points is not None:
        try:
            check_points(pts)
        except ExoOptError as exc:
            raise ExoOptError(f"sweep config {cfg.path}: {exc}") from None
    return SweepPlan(cfg, task, model, used_loader, cfg.names, tuple(state.columns), tuple(pts),
                     tuple(getattr(state, "headline", ())))


def check_files(cfg: SweepConfig, state, pts) -> None:
    """Load every file a config names (catalog, motion file, ...) once, before any point runs.

    A bad file would fail every point that uses it with the same message: the config is refused with
    that message instead. The task's state loads (and caches) a file with `load_file(name, path)`.
    """
    load = getattr(state, "load_file", None)
    for p in state.parameters:
        if p.kind != "path":
            continue
        for f in dict.fromkeys(pt[p.name] for pt in pts if pt.get(p.name) is not None):
            if load is None:
                raise TypeError(f"task {cfg.task}: its state takes a file parameter {p.name} but has no load_file")
            try:
                load(p.name, f)
            except ExoOptError as exc:
                named = f"{p.name}" if str(f) in str(exc) else f"{p.name} = {f}"  # the file's message names it
                raise ExoOptError(f"sweep config {cfg.path}: {named}: {exc}") from None


def run_sweep(plan: SweepPlan, out_dir: str | Path | None = None, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, progress: bool = True,
              figures: bool = True) -> Outcome:
    """Run the plan's unfinished points; rows to DIR/results.csv (or memory with out_dir=None).

    Raises SweepInterrupted on SIGINT/SIGTERM (rows written so far are kept).
    """
    workers = check_workers(workers)
    if scheduler and workers is not None:
        raise ExoOptError("--workers counts local worker processes; with --scheduler the cluster's workers run "
                          "the points: give one or the other")
    client = None
    if scheduler:  # reach the cluster before writing anything
        from .runner import connect, dask_workers

        client = connect(scheduler)
        dask_workers(client)
    try:
        sink = MemorySink() if out_dir is None else CsvSink(Path(out_dir), plan.names, plan.columns,
                                                            list(plan.points), plan.config.text, resume)
    except BaseException:
        if client is not None:
            client.close()
        raise
    try:
        return _run_sink(plan, sink, out_dir, workers, client, progress, figures)
    finally:
        sink.release()  # after the summary: the folder is this run's until everything is written


def _run_sink(plan: SweepPlan, sink, out_dir, workers, client, progress: bool, figures: bool) -> Outcome:
    already = set(sink.done)
    job = Job(plan.task, plan.model, plan.loader, private_fds=sink.private_fds())
    job.todo.extend((pid, p) for pid, p in enumerate(plan.points) if pid not in already)
    bar = Progress(len(plan.points), len(already), f"sweep {plan.task.name}", enabled=progress)
    idle = None
    if out_dir is not None and figures:  # the summary's imports while the workers run, not after the last point
        from .summary import prepare_figure as idle
    complete = False
    try:
        stats = execute(job, sink.write, workers, client, bar, idle)
        complete = len(sink.done) == len(plan.points)
    finally:
        sink.close(complete)
    if out_dir is None:
        rows = [memory_row(plan, pid, *sink.rows[pid]) for pid in sorted(sink.rows)]
        outcome = Outcome(plan, stats, None, len(already), sum(r["status"] == "ok" for r in rows), len(rows), rows)
    else:
        outcome = Outcome(plan, stats, Path(out_dir), len(already), len(sink.done) - sink.errors, len(sink.done),
                          sink.results() if complete and figures else None)  # the summary's rows, as the file has them
    if complete and out_dir is not None and figures:
        from .summary import write_summary

        write_summary(outcome)
    return outcome


def memory_row(plan: SweepPlan, pid: int, status: str, payload) -> dict:
    """A row as results.csv would hold it (point, parameters, results, status, error)."""
    from .results import parse_cell

    row = {"point": pid, **{k: plan.points[pid].get(k) for k in plan.names}}
    row.update({c: (parse_cell(v) if status == "ok" else None)
                for c, v in zip(plan.columns, payload if status == "ok" else [None] * len(plan.columns))})
    row["status"], row["error"] = status, ("" if status == "ok" else payload)
    return row
