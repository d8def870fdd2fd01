"""What the study pool's fork server imports once, before it forks the workers (exo_opt.studies.runner.PRELOAD).

Every worker of `exo-opt study all` ends up importing numpy, Drake, matplotlib, scipy and numba (each runs several
studies' tasks, and every study draws figures). Imported here, in the fork server, they are imported once: the
workers fork with them loaded (copy-on-write) instead of each importing them again on its first task. numba's
typing and target contexts are set up here too (`refresh`, the ~0.4 s that numba's first kernel call in a process
otherwise pays), but no kernel is loaded or compiled: a worker loads a kernel's cached machine code (~0.01-0.05 s)
when it first calls it, exactly as before, and an empty cache is still announced and compiled there.

Nothing here changes a number: the same modules, the same code, only imported earlier, in the parent of the
process that uses them. The server's environment already holds the workers' (runner.WORKER_ENV, one BLAS thread
under the CLI, MPLBACKEND=Agg) when this runs, so numpy and matplotlib start as they would in a worker.

A module that cannot be imported is skipped (the worker then meets the error where it imports it, as before): a
failing preload must never stop the server (multiprocessing's forkserver only tolerates ImportError itself).
"""

from __future__ import annotations

import importlib
import os

# third-party modules the studies import inside their functions (exo_opt's study modules load numpy at most)
LIBRARIES: tuple[str, ...] = (
    "numpy",
    "matplotlib",
    "matplotlib.pyplot",
    "pydrake.math",
    "pydrake.geometry",
    "pydrake.multibody.tree",
    "pydrake.multibody.plant",
    "pydrake.multibody.parsing",
    "pydrake.systems.framework",
    "pydrake.systems.primitives",
    "scipy.linalg",
    "scipy.optimize",
    "scipy.interpolate",
    "scipy.spatial",
    "numba",
)
# exo_opt's shared engines that every study's tasks reach (the study modules themselves come from the registry)
ENGINES: tuple[str, ...] = (
    "exo_opt.rnea",
    "exo_opt._rnea_numba",
    "exo_opt.dynamics",
    "exo_opt.model",
    "exo_opt.design",
    "exo_opt.plots",
    "exo_opt.report_writer",
    "exo_opt.templating",
    "exo_opt.playback",
    "exo_opt.studies.playback_section",
    "exo_opt.studies.compare",
)

LOADED: list[str] = []  # what was imported here (tests read it)
PRELOADED_IN = os.getpid()  # the process that ran the preload (in a worker: its fork server's)
SKIPPED: list[tuple[str, str]] = []  # (module, why) of what could not be


def _try(name: str) -> None:
    try:
        importlib.import_module(name)
    except Exception as exc:  # noqa: BLE001 (any failure: leave it to the worker, never stop the server)
        SKIPPED.append((name, f"{type(exc).__name__}: {exc}"))
    else:
        LOADED.append(name)


def _study_modules() -> list[str]:
    try:
        from . import studies

        return sorted({ref.partition(":")[0] for ref in studies().values()})
    except Exception as exc:  # noqa: BLE001
        SKIPPED.append(("exo_opt.studies registry", f"{type(exc).__name__}: {exc}"))
        return []


def _numba_contexts() -> None:
    """numba's CPU typing and target contexts set up (what its first kernel call does before it loads any code)."""
    try:
        from numba.core.registry import cpu_target

        cpu_target.typing_context.refresh()
        cpu_target.target_context.refresh()
    except Exception as exc:  # noqa: BLE001
        SKIPPED.append(("numba contexts", f"{type(exc).__name__}: {exc}"))
    else:
        LOADED.append("numba contexts")


def where() -> tuple[int, int, tuple[str, ...]]:
    """(the pid that ran the preload, this process's pid, what it loaded): a worker forked from a preloaded server
    answers with two different pids."""
    return PRELOADED_IN, os.getpid(), tuple(LOADED)


def preload() -> None:
    from ..memory import keep_freed_memory

    keep_freed_memory()  # glibc's malloc keeps what the tasks free (exo_opt.memory): the workers fork with it
    for name in LIBRARIES + ENGINES:
        _try(name)
    for name in _study_modules():
        _try(name)
    if "numba" in LOADED:
        _numba_contexts()
    # what was loaded here lives as long as every worker: out of the cyclic collector's passes (gc.freeze, Python's
    # advice before forking), so a worker's full collections do not scan (nor copy, page by page) the ~10^6 objects
    # of Drake, numba, scipy and matplotlib
    import gc

    gc.freeze()


preload()
