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
