"""Importing a study module (what `exo-opt study`'s runner does before a task) costs numpy at most: Drake, scipy,
matplotlib, numba and toppra load where a task uses them (issue 24, item 4: per-process start-up)."""

import subprocess
import sys

import pytest

HEAVY = ("pydrake", "scipy", "matplotlib", "numba", "toppra", "dask")


def _study_modules():
    from exo_opt.studies import studies

    return sorted({ref.partition(":")[0] for ref in studies().values()})


@pytest.mark.parametrize("module", _study_modules())
def test_importing_a_study_module_loads_no_heavy_library(module):
    code = (f"import sys, exo_opt.studies.runner, {module}\n"
            f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", f"{module} imports {out.strip()} at import"


def test_the_study_pool_workers_fork_from_a_server_that_preloaded_the_heavy_libraries():
    """exo_opt/studies/_preload.py runs once, in the fork server (runner.PRELOAD, after the lifeline): a worker gets
    numpy, Drake, matplotlib, scipy and numba from it instead of importing them again."""
    from concurrent.futures import ProcessPoolExecutor

    from exo_opt.studies import _preload, runner

    assert runner.PRELOAD[0] == "exo_opt.studies._lifeline" and "exo_opt.studies._preload" in runner.PRELOAD
    with ProcessPoolExecutor(max_workers=1, mp_context=runner._context()) as pool:
        server, worker, loaded = pool.submit(_preload.where).result(timeout=300)
    assert server != worker  # the preload ran in the server, before this worker was forked
    for name in ("numpy", "matplotlib.pyplot", "pydrake.multibody.plant", "scipy.optimize", "numba", "numba contexts",
                 "exo_opt.devices.ntu4.study"):
        assert name in loaded, name


def test_a_preload_that_fails_is_skipped_not_raised():
    """A module the server cannot import is left to the worker (which then meets the error where it imports it)."""
    code = ("import exo_opt.studies._preload as p\n"
            "p._try('exo_opt.no_such_module'); p._try('exo_opt.errors')\n"
            "print(p.SKIPPED[-1][0], p.LOADED[-1])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["exo_opt.no_such_module", "exo_opt.errors"]


def test_the_workers_import_the_study_processs_exo_opt_not_one_in_the_working_folder(tmp_path):
    """Python 3.11's fork server starts as `python -c` with the working folder first on its path and ignores the
    path it is given: a folder holding another exo_opt (a second checkout) was preloaded there and run by every
    worker. runner._context starts the server on this process's path; the workers see the caller's environment."""
    from pathlib import Path

    import exo_opt

    decoy = tmp_path / "exo_opt" / "studies"
    decoy.mkdir(parents=True)
    for f in (decoy.parent / "__init__.py", decoy / "__init__.py", decoy / "_lifeline.py", decoy / "_preload.py"):
        f.write_text("DECOY = True\n")
    root = str(Path(exo_opt.__file__).resolve().parents[1])
    code = ("import os, sys\n"
            "sys.path.insert(0, sys.argv[1]) if sys.argv[1] not in sys.path else None\n"
            "def work():\n"
            "    import exo_opt\n"
            "    return exo_opt.__file__, os.environ.get('PYTHONSAFEPATH'), os.environ.get('PYTHONPATH')\n"
            "if __name__ == '__main__':\n"
            "    sys.path.remove(os.getcwd()) if os.getcwd() in sys.path else None\n"
            "    from exo_opt.studies import runner\n"
            "    from concurrent.futures import ProcessPoolExecutor\n"
            "    with ProcessPoolExecutor(1, mp_context=runner._context(preload=False)) as pool:\n"
            "        print(repr(pool.submit(work).result()))\n")
    script = tmp_path / "probe.py"
    script.write_text(code)
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("PYTHONPATH", "PYTHONSAFEPATH")}
    env["PYTHONPATH"] = root
    out = subprocess.run([sys.executable, str(script), root], cwd=tmp_path, env=env, capture_output=True, text=True,
                         check=True, timeout=300).stdout
    file, safepath, pythonpath = eval(out.strip().splitlines()[-1])
    assert Path(file).resolve() == Path(exo_opt.__file__).resolve()
    assert safepath is None and pythonpath == root  # the caller's environment, restored in the server


def _worker_memory_state():
    import gc

    from exo_opt.memory import _MALLOC

    return _MALLOC["tuned"], gc.get_freeze_count()


def test_the_study_workers_keep_freed_memory_and_leave_the_preloaded_objects_out_of_the_collector():
    """The fork server sets glibc's malloc (exo_opt.memory.keep_freed_memory) and freezes what it loaded (gc.freeze)
    before it forks: every worker inherits both (a worker that set nothing itself would report None / 0)."""
    from concurrent.futures import ProcessPoolExecutor

    from exo_opt.studies import runner

    with ProcessPoolExecutor(max_workers=1, mp_context=runner._context()) as pool:
        tuned, frozen = pool.submit(_worker_memory_state).result(timeout=300)
    if sys.platform.startswith("linux") and hasattr(__import__("os"), "confstr"):
        assert tuned is True
    assert frozen > 100_000, frozen  # numpy, Drake, scipy, matplotlib, numba: ~10^6 objects
