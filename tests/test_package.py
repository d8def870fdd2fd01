"""Package-level checks: the CLI registry, the README commands, the CI script, SDF files, reports."""

import json
import re
import subprocess
import sys

import pytest

from exo_opt.cli import all_commands, import_command
from exo_opt.device import resolve
from exo_opt.devices import check_generated, generated_files, verbs
from exo_opt.paths import REPO_ROOT
from exo_opt.report_writer import write_report
from exo_opt.studies import studies


def test_every_registered_command_and_study_exists():
    for registry in (all_commands(), verbs("linkage"), verbs("synth")):
        for module, _ in registry.values():
            assert import_command(module) is not None, module
    for ref in studies().values():
        assert callable(resolve(ref)), ref


def test_checked_in_generated_files_equal_generators():
    assert generated_files()
    assert check_generated() == []
    # the models live in their device packages (README, Layout): every model and design file shipped there is
    # a generated file, so `exo-opt models --check` guards each one
    devices_dir = REPO_ROOT / "exo_opt" / "devices"
    shipped = {p.resolve() for ext in ("sdf", "urdf", "toml") for p in devices_dir.glob(f"*/*.{ext}")}
    assert shipped and shipped <= {f.path.resolve() for f in generated_files()}


def test_readme_has_both_commands_and_ci_runs_the_test_one():
    readme = (REPO_ROOT / "README.md").read_text()
    assert "exo-opt study all" in readme
    test_cmd = re.search(r"<!-- test-command -->\s*```\s*(.+?)\s*```", readme, re.S).group(1)
    assert "pytest" in test_cmd and "venv" in test_cmd
    assert "test-command" in (REPO_ROOT / ".ci" / "run").read_text()


def test_cli_error_exits_nonzero_without_traceback():
    proc = subprocess.run([sys.executable, "-m", "exo_opt", "torques", "nosuch", "--motion", "variant1"],
                          capture_output=True, text=True, cwd=REPO_ROOT)
    assert proc.returncode == 2
    assert "unknown model 'nosuch'" in proc.stderr and "Traceback" not in proc.stderr


def test_study_unknown_name(cli):
    code, out, err = cli("study", "nosuch")
    assert code == 2 and "unknown study" in err


def test_models_listing(cli):
    code, out, err = cli("models", "--json")
    assert code == 0
    names = [m["name"] for m in json.loads(out)["models"]]
    assert "glowinski9" in names


def test_report_write_is_atomic(tmp_path):
    import matplotlib.pyplot as plt

    target = tmp_path / "study"
    write_report(target, "# first", {"a": 1})
    assert (target / "README.md").read_text().startswith("# first")

    class Boom:
        def savefig(self, *a, **k):
            raise RuntimeError("disk full")

    fig = plt.figure()
    with pytest.raises(RuntimeError):
        write_report(target, "# second", {"a": 2}, {"ok": fig, "bad": Boom()})
    # the earlier report is intact and no temporary folder is left behind
    assert json.loads((target / "results.json").read_text())["a"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["study"]


def test_commands_set_single_threaded_blas_before_numpy_and_keep_a_users_setting(monkeypatch):
    """Issue 24: the commands run with one BLAS/OpenMP thread (set in cli.main before numpy loads;
    the console script imports no numpy before it), and a user's own setting is kept."""
    import subprocess
    import sys

    from exo_opt import cli

    for name in cli.BLAS_THREAD_ENV:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    cli.single_threaded_blas()
    import os

    assert os.environ["OMP_NUM_THREADS"] == "1" and os.environ["MKL_NUM_THREADS"] == "1"
    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"
    code = "import sys, exo_opt.cli; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"  # so main() sets the variables before numpy reads them
