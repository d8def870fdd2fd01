"""The population sweep of a design (body mass x height), kept for `exo-opt sweep MODEL` and the studies.

A thin alias of a sweep config: task `torques` with a grid over body_mass_kg x height_m
(exo_opt.sweeps); the result keeps the documented JSON shape (`cases` in grid order, each with
`peak_abs_tau_Nm` and `rms_tau_Nm` keyed by joint).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ExoOptError

BACKENDS = ("serial", "process", "dask")


MAX_AXIS_VALUES = 10_000  # values on one axis of the population table (the product is bounded again by the sweep)


def parse_values(text: str, what: str) -> list[float]:
    """'50:110:7' (start:stop:count, inclusive) or '60,75,90' -> finite, distinct floats."""
    form = "START:STOP:COUNT (COUNT a whole number) or a comma-separated list of numbers"
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            n = int(count)
            if not 1 <= n <= MAX_AXIS_VALUES:
                raise ExoOptError(f"{what}: {text!r}: COUNT {n} is outside 1..{MAX_AXIS_VALUES:,}")
            a, b = float(start), float(stop)
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ExoOptError(f"{what}: {text!r}: START and STOP must be finite numbers")
            if n == 1 and a != b:
                raise ExoOptError(f"{what}: {text!r}: COUNT 1 gives START alone; give COUNT 2 or more for START to STOP, "
                                  "or one value")
            values = [float(v) for v in np.linspace(a, b, n)]
        else:
            values = [float(v) for v in text.split(",") if v.strip()]
            if not values:
                raise ValueError
    except ValueError:
        raise ExoOptError(f"{what}: {text!r} is not {form}") from None
    bad = [v for v in values if not math.isfinite(v)]
    if bad:
        raise ExoOptError(f"{what}: {text!r}: {bad[0]} is not a finite number")
    seen: set = set()
    repeated = sorted({v for v in values if v in seen or seen.add(v)}) if len(values) <= MAX_AXIS_VALUES else []
    if repeated:
        raise ExoOptError(f"{what}: {text!r}: lists {repeated[0]:g} more than once; give each value once")
    if len(values) > MAX_AXIS_VALUES:
        raise ExoOptError(f"{what}: {text!r}: {len(values):,} values; give at most {MAX_AXIS_VALUES:,}")
    return values


def population_config(design, body_masses_kg, heights_m, motion: str, exo: bool = True, samples: int = 201,
                      motion_file=None) -> str:
    """The sweep config (TOML text) of a population sweep."""
    from ..files import dumps_toml, resolve_path

    fixed = {"samples": int(samples), "no_exo": not exo}
    fixed.update({"motion_file": str(resolve_path(motion_file, "--motion-file"))} if motion_file else {"motion": motion})
    return dumps_toml({"sweep": {"task": "torques", "model": str(design.path),
                                 "description": f"{design.name}: peak torques over body mass x height, {motion}",
                                 "fixed": fixed, "grid": {"body_mass_kg": [float(m) for m in body_masses_kg],
                                                          "height_m": [float(h) for h in heights_m]}}})


def population_sweep(design, body_masses_kg, heights_m, motion: str, exo: bool = True, samples: int = 201,
                     backend: str = "process", workers: int | None = None, scheduler: str | None = None,
                     motion_file=None, progress: bool = False) -> dict:
    """Peak torques over the grid body mass x height; cases in grid order and the wall time (s)."""
    from ..scaling import check_subject
    from . import make_plan, parse_config, run_sweep
    from .tasks import ENGINE_TASKS

    if backend not in BACKENDS:
        raise ExoOptError(f"unknown backend {backend!r}; backends: {', '.join(BACKENDS)}")
    if motion_file is None:
        design.motion(motion)  # a clear error for an unknown motion
    if design.subject is None:
        raise ExoOptError(f"design {design.name} has no [subject] table; a population sweep needs it")
    if len(body_masses_kg) and len(heights_m):  # the documented messages, before the config's own checks;
        for m in body_masses_kg:                 # each value is checked alone, so once per axis (not per pair)
            check_subject(m, heights_m[0])
        for h in heights_m:
            check_subject(body_masses_kg[0], h)
    text = population_config(design, body_masses_kg, heights_m, motion, exo, samples, motion_file)
    plan = make_plan(parse_config(text, Path(design.path).parent / "population-sweep.toml"), ENGINE_TASKS)
    outcome = run_sweep(plan, None, 1 if backend == "serial" else workers,
                        scheduler if backend == "dask" else None, progress=progress)
    failed = [r for r in outcome.rows if r["status"] == "error"]
    if failed:
        raise ExoOptError(f"body mass {failed[0]['body_mass_kg']:g} kg, height {failed[0]['height_m']:g} m: "
                          f"{failed[0]['error']}")
    model = design.plant(exo)
    label = {a.joint: a.label for a in design.actuators}
    cols = {j: label.get(j, j) for j in model.joint_names}
    cases = [{"body_mass_kg": r["body_mass_kg"], "height_m": r["height_m"], "motion": motion, "exo": exo,
              "samples": samples,
              "peak_abs_tau_Nm": {j: r[f"peak_tau_{c}_Nm"] for j, c in cols.items()},
              "rms_tau_Nm": {j: r[f"rms_tau_{c}_Nm"] for j, c in cols.items()}} for r in outcome.rows]
    return {"model": design.name, "motion": motion, "exo": exo, "samples": samples, "backend": backend,
            "cases": cases, "body_mass_kg": list(map(float, body_masses_kg)), "height_m": list(map(float, heights_m)),
            "seconds": outcome.stats.seconds}
