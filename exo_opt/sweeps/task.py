"""What a sweep task is: named, typed parameters, a per-process setup and a function of one point.

A `Task` is plain data: its functions are "module:function" strings, so a task descriptor
pickles to any worker (a local process or a Dask worker) and reading it imports nothing. Device
packages declare theirs in `Device.tasks`; the engine never imports a device.

- `setup(model, loader)` builds the per-process state once (a plant, its Context, a catalog):
  `model` is a built-in name or a design file, `loader` a "module:function" the registry
  passes (exo_opt.devices.LOADER) to turn a model name into a design (or None). The state carries the task's
  `parameters` (a tuple of `Param`), its result `columns`, `check(names)` (combinations of
  parameters that cannot go together, refused before anything runs) and `headline` (the result
  columns the summary figure plots).
- `run(state, point)` evaluates one point: `point` maps every parameter name to its value (the
  config's, else the parameter's default, else None) and the result is a dict of scalars keyed
  by `columns`. A user error raises ExoOptError; the point then gets an error row.
- `run_batch(state, points)` (optional) evaluates many points at once: the one place to plug a
  batched evaluator (e.g. torques linear in the inertial parameters of one subject height);
  it returns, per point, a result dict or an Exception.

Per-point results never depend on the points evaluated before (each run starts from a fresh
copy of the state's Context), so any chunking, any worker and any order give the same numbers.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any

from ..device import resolve
from ..errors import ExoOptError
from ..quantities import Quantity

# A task parameter is a user quantity (exo_opt.quantities): name = the CLI option with its unit as suffix
# (`--payload` -> payload_kg), one checker and one message style with the command line and the design files.
Param = Quantity


@dataclass(frozen=True)
class Task:
    """A sweep task (see the module docstring); `models`: the model names it takes, () = any design."""

    name: str
    summary: str
    setup: str  # "module:function"(model, loader) -> state
    run: str  # "module:function"(state, point) -> {column: scalar}
    models: tuple[str, ...] = ()
    run_batch: str | None = None  # "module:function"(state, points) -> [dict | Exception]


_STATES: dict[tuple, Any] = {}
_SETUP_S: dict[tuple, float] = {}  # how long each state took to build here (s)


def state_for(task: Task, model: str, loader: str | None):
    """The task's per-process state for `model` (built once per process, then reused)."""
    key = (task.name, task.setup, model, loader)
    if key not in _STATES:
        t0 = time.perf_counter()
        _STATES[key] = resolve(task.setup)(model, loader)
        _SETUP_S[key] = time.perf_counter() - t0
    return _STATES[key]


def setup_seconds(task: Task, model: str, loader: str | None) -> float:
    """Seconds the task's state took to build in this process (0 if not built here)."""
    return _SETUP_S.get((task.name, task.setup, model, loader), 0.0)


def point_values(state, given: dict) -> dict:
    """Every parameter of the task: the given values, else the defaults (None where a parameter has none)."""
    return {p.name: given.get(p.name, p.default) for p in state.parameters}


def _clean(result: Any, columns: tuple[str, ...]) -> dict:
    """A task's result as plain scalars keyed by known columns (a NaN or an unknown key is a task bug)."""
    if not isinstance(result, dict):
        raise TypeError(f"the task returned {type(result).__name__}, not a dict of results")
    out = {}
    for k, v in result.items():
        if k not in columns:
            raise KeyError(f"the task returned an undeclared result {k!r}")
        if hasattr(v, "item") and not isinstance(v, (str, bytes)):  # numpy scalar
            v = v.item()
        if v is not None and not isinstance(v, (bool, int, float, str)):
            raise TypeError(f"result {k} is {type(v).__name__}, not a scalar")
        if isinstance(v, float) and math.isnan(v):
            raise ValueError(f"result {k} is NaN")
        out[k] = v
    return out


def error_message(exc: BaseException) -> str:
    """One line for an error row: the user error's own text, else the exception type and text."""
    text = " ".join(str(exc).split())
    return text if isinstance(exc, ExoOptError) else f"{type(exc).__name__}: {text}"


def run_chunk(task: Task, model: str, loader: str | None, chunk: list[tuple[int, dict]]) -> list[tuple]:
    """Evaluate points [(point id, given parameters)] -> [(point id, "ok", cells) | (point id, "error", message)].

    cells: the results as CSV cells in the order of the task's columns (formatted here, so a
    pool's workers do that work, not the process writing the file). Module-level and built on
    plain data, so it runs the same in this process, in a local worker and on a Dask worker.
    Exceptions of a point become its error row; the chunk goes on.
    """
    from .results import cell

    state = state_for(task, model, loader)
    columns = tuple(state.columns)
    points = [point_values(state, given) for _, given in chunk]
    if task.run_batch is not None:
        try:
            outcomes = resolve(task.run_batch)(state, points)
        except Exception as exc:  # the batch failed as a whole: every point gets its error row
            outcomes = [exc] * len(points)
    else:
        run = resolve(task.run)
        outcomes = []
        for p in points:
            try:
                outcomes.append(run(state, p))
            except Exception as exc:
                outcomes.append(exc)
    out = []
    for (pid, _), outcome in zip(chunk, outcomes):
        if isinstance(outcome, BaseException):
            out.append((pid, "error", error_message(outcome)))
            continue
        try:
            values = _clean(outcome, columns)
            out.append((pid, "ok", [cell(values.get(c)) for c in columns]))
        except Exception as exc:
            out.append((pid, "error", error_message(exc)))
    return out


from ..memory import _MALLOC, keep_freed_memory  # noqa: E402,F401 (a sweep's processes set it: timed_chunk)


def timed_chunk(task: Task, model: str, loader: str | None, chunk: list[tuple[int, dict]]) -> tuple[list, float, float,
                                                                                              tuple]:
    """run_chunk, its wall time (s, for chunk sizing), its CPU time (s) and where it ran for the statistics:
    (process id, start and end as time.time() s, the process's CPU time so far s). Every process evaluating points
    comes here (this one, a pool's worker, a Dask worker): its malloc is set up first (keep_freed_memory)."""
    keep_freed_memory()
    w0, t0, c0 = time.time(), time.perf_counter(), time.process_time()
    rows = run_chunk(task, model, loader, chunk)
    dt, c1 = time.perf_counter() - t0, time.process_time()
    return rows, dt, c1 - c0, (os.getpid(), w0, w0 + dt, c1)
