"""glibc's malloc set to keep the memory a process frees (keep_freed_memory), for every process exo_opt runs.

Sizing and co-design allocate and free drives x samples arrays of 0.1-30 MB thousands of times; with glibc's
defaults each is handed back to the system when freed and faulted in again, zeroed, by the next allocation (a third
of a size sweep point's CPU, ~17 % of a glowinski9 spring co-design part, issue 24). Called by `exo_opt.cli.main`
(every command), the study pool's fork server (`exo_opt.studies._preload`: its workers fork with it) and every
process evaluating sweep points (`exo_opt.sweeps.task.timed_chunk`: pool and Dask workers). Values never change:
only where the memory comes from.
"""

from __future__ import annotations

import os

# glibc's malloc for a process of exo_opt (see keep_freed_memory): large blocks (numpy's temporaries of a
# size point: drives x samples arrays of 0.1-30 MB) come from the heap up to this size, instead of a fresh mmap each
MALLOC_MMAP_THRESHOLD_B = 32 * 2**20  # glibc's own ceiling for its dynamic threshold (DEFAULT_MMAP_THRESHOLD_MAX)
MALLOC_TRIM_THRESHOLD_B = 512 * 2**20  # free memory kept at the heap's top before it is given back to the system
_MALLOC = {"tuned": None}  # None: not tried in this process yet; then True / False (done / not glibc)


def user_malloc_settings() -> bool:
    """True when the environment sets glibc's malloc itself (MALLOC_*_ variables or glibc.malloc tunables)."""
    return (any(k.startswith("MALLOC_") and k.endswith("_") for k in os.environ)
            or "glibc.malloc." in os.environ.get("GLIBC_TUNABLES", ""))


def keep_freed_memory() -> bool:
    """Once per process (glibc only, else nothing): let malloc keep and reuse the memory a point (or a task) frees.

    With glibc's defaults a sizing point's large numpy temporaries are returned to the system when freed and
    faulted in again, zeroed, by the next allocation: measured on the 100-point glowinski9 size sweep, ~19,000
    minor page faults and 45 ms of system CPU per point (a third of its CPU), ~550 and 2 ms with these settings,
    the same user CPU and peak memory (370-400 MB); a pool of 2 faulted more still (2.0 M faults and 6.7 s of system
    CPU in the sweep against serial's 1.46 M and 3.9 s: its extra CPU per point). mallopt is glibc's documented call for it (setting one threshold switches off glibc's
    dynamic adjustment of both, so both are set). The settings outlive the sweep in this process: they change
    where memory comes from, never a value. True when set here (now or before)."""
    if _MALLOC["tuned"] is None:
        _MALLOC["tuned"] = False
        if user_malloc_settings():  # the user's own glibc malloc settings win (as BLAS threads: cli)
            return False
        try:
            if not os.confstr("CS_GNU_LIBC_VERSION"):  # not glibc (musl, macOS, Windows: nothing to set)
                return False
            import ctypes

            libc = ctypes.CDLL(None)
            m_trim_threshold, m_mmap_threshold = -1, -3  # <malloc.h>
            _MALLOC["tuned"] = bool(libc.mallopt(m_mmap_threshold, MALLOC_MMAP_THRESHOLD_B)
                                    and libc.mallopt(m_trim_threshold, MALLOC_TRIM_THRESHOLD_B))
        except (ValueError, OSError, AttributeError):
            pass
    return _MALLOC["tuned"]
