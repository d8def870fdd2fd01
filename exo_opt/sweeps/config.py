"""Sweep configuration files: TOML data (never executed) -> the points of a sweep.

```toml
[sweep]
task = "springs"            # a task name (`exo-opt sweep --list-tasks`)
model = "ntu4"              # a built-in name or a design file (relative to this file)
description = "..."         # optional

[sweep.fixed]               # the same value at every point
upper_arm_mm = 280

[sweep.grid]                # full factorial over these axes: a list, or {start, stop, num} (inclusive)
payload_kg = [1, 2, 3]
tbw_kg = { start = 50, stop = 100, num = 11 }

[sweep.random]              # Monte-Carlo: n draws (the same draws at every grid point), a seed
n = 100
seed = 7
forearm_mm = { uniform = [300, 380] }              # lower, upper
com_upper_mm = { normal = [150, 10], within = [120, 180] }   # mean, sd; optional truncation
```

A parameter's name is its CLI option with the unit as suffix (`--payload` -> `payload_kg`). Points
are numbered in a fixed order: grid axes in file order (the last varies fastest), then the random
draws. Everything is checked here, before any point runs: unknown keys, wrong types, empty or
repeated axis values, values outside a parameter's range, a parameter given twice.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import ExoOptError
from ..files import resolve_path
from .task import Param

MAX_POINTS = 1_000_000  # a million rows is ~100 MB of CSV; split larger studies into several sweeps
_SWEEP_KEYS = {"task", "model", "description", "fixed", "grid", "random"}


@dataclass(frozen=True)
class SweepConfig:
    """A parsed config file (keys and types checked; names checked against the task by `points`)."""

    path: Path | None
    text: str
    task: str
    model: str | None
    description: str
    fixed: Mapping[str, Any]
    grid: Mapping[str, list]  # axis -> values (lists expanded)
    random_n: int
    random_seed: int
    random: Mapping[str, Mapping[str, Any]]  # axis -> {"uniform": [lo, hi]} | {"normal": [mu, sd], "within": [lo, hi]}

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter columns in file order: fixed, grid, random."""
        return (*self.fixed, *self.grid, *self.random)

    def where(self, key: str) -> str:
        return f"sweep config {self.path or '(text)'}: {key}"


def fail(cfg_path, key: str, message: str):
    raise ExoOptError(f"sweep config {cfg_path or '(text)'}: {key}: {message}")


def read_config(path: str | Path) -> SweepConfig:
    """Read and check a config file (existence, TOML syntax, keys, types)."""
    from ..files import read_bytes

    path = Path(path)
    try:
        text = read_bytes(path, "sweep config", "give the path of a TOML file").decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ExoOptError(f"sweep config {path} cannot be read ({type(exc).__name__})") from None
    return parse_config(text, resolve_path(path, "sweep config"))


def parse_config(text: str, path: Path | None = None) -> SweepConfig:
    """Check the keys and types of a config document (names and ranges are checked by `points`)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ExoOptError(f"sweep config {path or '(text)'} is not valid TOML ({exc}); fix the file syntax") from None
    except RecursionError:  # thousands of nested arrays exhaust tomllib's recursion
        raise ExoOptError(f"sweep config {path or '(text)'}: nested too deeply to parse; fix the file") from None
    from ..files import check_toml_numbers

    check_toml_numbers(doc, f"sweep config {path or '(text)'}")
    if set(doc) != {"sweep"}:
        extra = sorted(set(doc) - {"sweep"})
        if extra:
            fail(path, "top level", f"unknown key(s) {extra}; a sweep config has one [sweep] table")
        fail(path, "[sweep]", "is required: [sweep] task = \"...\", model = \"...\"")
    sweep = doc["sweep"]
    if not isinstance(sweep, dict):
        fail(path, "sweep", "must be a table ([sweep])")
    unknown = sorted(set(sweep) - _SWEEP_KEYS)
    if unknown:
        fail(path, "[sweep]", f"unknown key(s) {unknown}; allowed: {', '.join(sorted(_SWEEP_KEYS))}")
    task = sweep.get("task")
    if not isinstance(task, str) or not task.strip():
        fail(path, "[sweep].task", f"is required (a task name), got {task!r}")
    model = sweep.get("model")
    if model is not None and (not isinstance(model, str) or not model.strip()):
        fail(path, "[sweep].model", f"must be a built-in name or a design file, got {model!r}")
    description = sweep.get("description", "")
    if not isinstance(description, str):
        fail(path, "[sweep].description", "must be a string")
    fixed = _table(path, sweep, "fixed")
    for k, v in fixed.items():
        if not isinstance(v, (bool, int, float, str)):
            fail(path, f"[sweep.fixed].{k}", f"must be a number, string or boolean, got {v!r}")
    grid = {k: _axis(path, k, v) for k, v in _table(path, sweep, "grid").items()}
    raw_random = _table(path, sweep, "random")
    n, seed, random = 0, 0, {}
    if "random" in sweep:  # an empty table is a missing n, not no table
        n = raw_random.get("n")
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_POINTS:
            fail(path, "[sweep.random].n", f"must be a whole number of draws in [1, {MAX_POINTS:,}], got {n!r}")
        seed = raw_random.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
            fail(path, "[sweep.random].seed", f"must be a whole number >= 0, got {seed!r}")
        random = {k: _distribution(path, k, v) for k, v in raw_random.items() if k not in ("n", "seed")}
        if not random:
            fail(path, "[sweep.random]", "names no axis: add e.g. payload_kg = { uniform = [1, 7] }")
    seen: dict[str, str] = {}
    for table, keys in (("fixed", fixed), ("grid", grid), ("random", random)):
        for k in keys:
            if k in seen:
                fail(path, f"[sweep.{table}].{k}", f"is also in [sweep.{seen[k]}]; give each parameter once")
            seen[k] = table
    count = math.prod(len(v) for v in grid.values()) * (n or 1)
    if count > MAX_POINTS:
        fail(path, "[sweep.grid]", f"makes {count:,} points, more than {MAX_POINTS:,}; split the sweep")
    return SweepConfig(path, text, task.strip(), model, description, fixed, grid, n, seed, random)


def _table(path, sweep: dict, key: str) -> dict:
    value = sweep.get(key, {})
    if not isinstance(value, dict):
        fail(path, f"[sweep].{key}", f"must be a table ([sweep.{key}]), got {value!r}")
    return value


def _axis(path, key: str, value: Any) -> list:
    """A grid axis: a non-empty list of distinct scalars of one type, or {start, stop, num}."""
    where = f"[sweep.grid].{key}"
    if isinstance(value, dict):
        unknown = sorted(set(value) - {"start", "stop", "num"})
        if unknown or set(value) != {"start", "stop", "num"}:
            fail(path, where, f"a range is {{ start = A, stop = B, num = N }}, got keys {sorted(value)}")
        start, stop, num = value["start"], value["stop"], value["num"]
        for name, v in (("start", start), ("stop", stop)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                fail(path, f"{where}.{name}", f"must be a finite number, got {v!r}")
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_POINTS:
            fail(path, f"{where}.num", f"must be a whole number of values in [1, {MAX_POINTS:,}], got {num!r}")
        if num > 1 and start == stop:
            fail(path, where, f"start = stop = {start!r} with num = {num}: every value would be the same")
        values = [float(x) for x in np.linspace(float(start), float(stop), num)]
        if len(set(values)) != len(values):
            fail(path, where, f"the range {start!r}..{stop!r} in {num} steps repeats a value (steps below the float "
                              "resolution); give fewer values or a wider range")
        if isinstance(start, int) and isinstance(stop, int) and all(v.is_integer() for v in values):
            values = [int(v) for v in values]  # an integer range stays integer (e.g. seeds, starts)
        return values
    if not isinstance(value, list):
        fail(path, where, f"must be a list of values or {{ start, stop, num }}, got {value!r}")
    if not value:
        fail(path, where, "is empty; give at least one value")
    if len(value) > MAX_POINTS:
        fail(path, where, f"has more than {MAX_POINTS:,} values")
    for i, v in enumerate(value):
        if not isinstance(v, (bool, int, float, str)):
            fail(path, f"{where}[{i}]", f"must be a number, string or boolean, got {v!r}")
        if isinstance(v, float) and not math.isfinite(v):
            fail(path, f"{where}[{i}]", f"{v!r} is not a finite number")
    kinds = {"bool" if isinstance(v, bool) else "number" if isinstance(v, (int, float)) else "str" for v in value}
    if len(kinds) > 1:
        fail(path, where, f"mixes {' and '.join(sorted(kinds))} values; give one kind")
    seen = set()
    for v in value:
        if v in seen:
            fail(path, where, f"lists {v!r} twice; give each value once")
        seen.add(v)
    return list(value)


def _distribution(path, key: str, value: Any) -> dict:
    where = f"[sweep.random].{key}"
    if not isinstance(value, dict):
        fail(path, where, f"must be {{ uniform = [lo, hi] }} or {{ normal = [mean, sd] }}, got {value!r}")
    kinds = [k for k in ("uniform", "normal") if k in value]
    unknown = sorted(set(value) - {"uniform", "normal", "within"})
    if unknown or len(kinds) != 1:
        fail(path, where, f"give exactly one of uniform = [lo, hi] or normal = [mean, sd] (and optionally "
                          f"within = [lo, hi]); got keys {sorted(value)}")
    kind = kinds[0]
    out = {kind: _pair(path, f"{where}.{kind}", value[kind])}
    a, b = out[kind]
    if kind == "uniform" and not a < b:
        fail(path, f"{where}.uniform", f"needs lower < upper, got [{a:g}, {b:g}]")
    if kind == "normal" and not b > 0:
        fail(path, f"{where}.normal", f"needs a standard deviation > 0, got {b:g}")
    if "within" in value:
        lo, hi = out["within"] = _pair(path, f"{where}.within", value["within"])
        if not lo < hi:
            fail(path, f"{where}.within", f"needs lower < upper, got [{lo:g}, {hi:g}]")
        if kind == "uniform":
            fail(path, f"{where}.within", "applies to normal draws; for uniform give the bounds themselves")
    return out


def _pair(path, where: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2 or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value):
        fail(path, where, f"must be a list of two finite numbers, got {value!r}")
    return float(value[0]), float(value[1])


def draw(cfg: SweepConfig) -> dict[str, np.ndarray]:
    """The random axes' draws (n each), from one generator seeded by the config, axes in file order."""
    rng = np.random.default_rng(cfg.random_seed)
    out = {}
    for key, dist in cfg.random.items():
        if "uniform" in dist:
            lo, hi = dist["uniform"]
            out[key] = rng.uniform(lo, hi, cfg.random_n)
            continue
        mu, sd = dist["normal"]
        lo, hi = dist.get("within", (-math.inf, math.inf))
        values = np.empty(0)
        for _ in range(1000):  # truncated normal by rejection
            batch = rng.normal(mu, sd, 2 * cfg.random_n)
            values = np.concatenate([values, batch[(batch >= lo) & (batch <= hi)]])
            if len(values) >= cfg.random_n:
                break
        else:
            fail(cfg.path, f"[sweep.random].{key}", f"normal({mu:g}, {sd:g}) almost never falls within "
                                                   f"[{lo:g}, {hi:g}]; widen within")
        out[key] = values[:cfg.random_n]
    return out


def points(cfg: SweepConfig, parameters: tuple[Param, ...]) -> list[dict]:
    """Every point of the sweep, numbered by position, each value checked against its parameter."""
    known = {p.name: p for p in parameters}
    for table, keys in (("fixed", cfg.fixed), ("grid", cfg.grid), ("random", cfg.random)):
        for k in keys:
            if k not in known:
                fail(cfg.path, f"[sweep.{table}].{k}", f"task {cfg.task} has no parameter {k!r}; its parameters: "
                                                       f"{', '.join(known)}")
    base_dir = cfg.path.parent if cfg.path else Path.cwd()
    fixed = {k: _value(cfg, known[k], v, f"[sweep.fixed].{k}", base_dir) for k, v in cfg.fixed.items()}
    grid = {k: [_value(cfg, known[k], v, f"[sweep.grid].{k}[{i}]", base_dir) for i, v in enumerate(vs)]
            for k, vs in cfg.grid.items()}
    random = {}
    for k, values in draw(cfg).items():
        p = known[k]
        if p.kind != "float":
            fail(cfg.path, f"[sweep.random].{k}", f"random draws need a real-valued parameter; {k} is {p.describe()}")
        bad = [v for v in values if not _in_range(p, float(v))]
        if bad:
            fail(cfg.path, f"[sweep.random].{k}", f"{len(bad)} of {len(values)} draws (e.g. {bad[0]:g}) are not "
                                                 f"{p.describe()}; narrow the distribution or add within = [lo, hi]")
        random[k] = [float(v) for v in values]
    combos = itertools.product(*grid.values()) if grid else [()]
    out = []
    for combo in combos:
        base = {**fixed, **dict(zip(grid, combo))}
        if random:
            for i in range(cfg.random_n):
                out.append({**base, **{k: v[i] for k, v in random.items()}})
        else:
            out.append(base)
    return out


def _in_range(p: Param, x: float) -> bool:
    try:
        p.check(x, "")
        return True
    except ExoOptError:
        return False


def _value(cfg: SweepConfig, p: Param, value: Any, key: str, base_dir: Path) -> Any:
    v = p.check(value, cfg.where(key) + f" ({p.help})")
    if p.kind == "path":
        f = resolve_path(base_dir / v, cfg.where(key))
        if not f.is_file():
            fail(cfg.path, key, f"{v!r} is not a file (looked for {f}); paths are relative to the config file")
        return str(f)
    return v
