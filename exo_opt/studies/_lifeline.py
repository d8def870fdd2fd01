"""The study pool's processes die with the study (imported by the fork server: keep it light, stdlib only).

`exo-opt study` runs its workers from a multiprocessing fork server. Killed (SIGTERM, SIGKILL) without this,
the server, its workers and the resource tracker outlived it, holding its stdout and stderr open (a caller
reading the pipe hung) and leaving `.tmp-<study>-<pid>-*` staging folders behind. Linux's PR_SET_PDEATHSIG ties
each to its parent: the fork server (child of the study process) gets SIGKILL when the study dies; each worker
(child of the fork server) gets SIGTERM when the server dies, removes its own staging folders and exits. The
resource tracker then sees every holder of its pipe gone and exits as well.
"""

from __future__ import annotations

import os
import signal

PARENT_ENV = "EXO_OPT_STUDY_PARENT"  # set (to the study process's pid) only while the fork server starts
# the caller's PYTHONPATH and PYTHONSAFEPATH (a dict's repr) while the fork server starts with the study's import path
SERVER_PATH_ENV = "EXO_OPT_STUDY_SERVER_ENV"
PR_SET_PDEATHSIG = 1


def _pdeathsig(sig: int) -> bool:
    """Ask the kernel to send `sig` to this process when its parent dies (Linux); False elsewhere."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _restore_path_env() -> None:
    """In the fork server: PYTHONPATH and PYTHONSAFEPATH back to the caller's (runner._context set them only so that
    the server imports exo_opt from where the study process does), before any worker forks and inherits them."""
    import ast

    text = os.environ.pop(SERVER_PATH_ENV, None)
    if text is None:
        return
    for key, value in ast.literal_eval(text).items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


def _forkserver_lifeline() -> None:
    """In the fork server (its preload): die with the study process."""
    _restore_path_env()
    parent = os.environ.get(PARENT_ENV)
    if parent is None or not parent.isdigit():
        return
    _pdeathsig(signal.SIGKILL)
    if os.getppid() != int(parent):  # the study died before prctl took effect
        os._exit(1)


def remove_own_staging(out_dir: str) -> None:
    """Remove the report staging folders this process made under out_dir (`.tmp-<study>-<pid>-*`)."""
    import shutil
    from pathlib import Path

    for path in Path(out_dir).glob(f".tmp-*-{os.getpid()}-*"):
        shutil.rmtree(path, ignore_errors=True)


def worker_lifeline(out_dir: str) -> None:
    """In a pool worker (its initializer): on SIGTERM (from the study stopping its pool, or the kernel when the
    fork server died) remove this worker's staging folders and exit at once."""
    parent = os.getppid()

    def on_term(signum, frame):
        remove_own_staging(out_dir)
        os._exit(128 + signum)

    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C reaches the group: the study decides
    _pdeathsig(signal.SIGTERM)
    if os.getppid() != parent:  # the server died before prctl took effect
        on_term(signal.SIGTERM, None)


_forkserver_lifeline()
