"""Shared fixtures: Agg backend, an in-process CLI runner, the figure check on every figure a test saves."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib

matplotlib.use("Agg")

import pytest

from exo_opt.cli import main


def pytest_configure(config):
    config.addinivalue_line("markers", "own_figures: the test saves figures it drew itself (fixtures of the test, not "
                                       "the project's figures): the figure check on save is off")


@pytest.fixture(autouse=True)
def figure_check_on_save(request, monkeypatch):
    """Issue 25: every figure a test saves through the project's savers (exo_opt.report_writer.save_png: the
    reports; exo_opt.plots.rendered_figure: --plot files, sweep summaries) passes the project's figure check
    (exo_opt.plots.figure_problems), measured on the drawing the save made or used, so a check costs no drawing of
    its own. The figure's dpi is the save's while it is saved and checked (the save sets it anyway: same bytes).
    Figures saved in other processes (sweep or study workers, subprocess runs) are not seen here."""
    if request.node.get_closest_marker("own_figures"):
        yield
        return
    from exo_opt import plots, report_writer

    problems = []
    monkeypatch.setattr(report_writer, "save_png", checked_saver(report_writer.save_png, problems))
    monkeypatch.setattr(plots, "rendered_figure", checked_saver(plots.rendered_figure, problems))
    yield
    assert not problems, "saved figures fail the figure check: " + " | ".join(problems)


def checked_saver(save, problems: list):
    """`save(fig, path, dpi)` that also runs the figure check on the drawing it made, appending what fails (the
    file name and the problems) to `problems`; the figure's dpi is the save's meanwhile."""
    from pathlib import Path

    from exo_opt import plots

    def save_and_check(fig, path, dpi=110, **kwargs):
        original = getattr(fig, "dpi", None)  # not a Figure (a test's stand-in): saved, not checked
        if original is not None:
            fig.dpi = dpi
        try:
            with plots.recording_text_boxes() as boxes:
                out = save(fig, path, dpi, **kwargs)
            # a save that drew nothing used the figure's last drawing (check_figures drew it at the save's dpi)
            found = plots.figure_problems(fig, boxes or plots.last_drawing(fig)) if original is not None else []
        finally:
            if original is not None:
                fig.dpi = original
        if found:
            problems.append(f"{Path(path).name}: {'; '.join(found)}")
        return out

    return save_and_check


@pytest.fixture
def cli(capsys):
    """Run `exo-opt ARGS...` in-process; returns (exit_code, stdout, stderr)."""

    def run(*args):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse usage errors
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run


def planar_with_motion(tmp_path, motion: str = ""):
    """A copy of examples/planar_arm (its files, not its report/ folder) in tmp_path with `motion` (TOML text,
    e.g. a [[motions]] table) appended to its design file; the design file's path."""
    import shutil
    from pathlib import Path

    example = Path(__file__).resolve().parents[1] / "examples" / "planar_arm"
    for f in example.iterdir():
        if f.is_file():
            shutil.copy(f, tmp_path / f.name)
    path = tmp_path / "planar_arm.toml"
    path.write_text(path.read_text() + "\n" + motion)
    return path


def command_leaves(parser=None, path=()):
    """(command words, parser) of every leaf command the CLI offers (`linkage lan`, `catalog show`, ...): the one
    parser walk of the tests that check every command."""
    import argparse

    from exo_opt.cli import build_parser

    parser = parser or build_parser()
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for name, sub in subs[0].choices.items():
        yield from command_leaves(sub, (*path, name))


def exo(*args, stdout=None, timeout=300, cwd=None, **kw):
    """Run `python -m exo_opt ARGS` in a fresh interpreter (this checkout first on the path, no progress bars);
    the CompletedProcess (text). The one subprocess runner of the hostile-input tests."""
    import subprocess
    import sys

    from exo_opt.paths import REPO_ROOT

    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT), "EXO_OPT_NO_PROGRESS": "1"}
    return subprocess.run([sys.executable, "-m", "exo_opt", *map(str, args)],
                          stdout=subprocess.PIPE if stdout is None else stdout, stderr=subprocess.PIPE, text=True,
                          env=env, timeout=timeout, cwd=cwd, **kw)


def one_line_refusal(p, *words):
    """Exit 2, one line on stderr, no traceback, naming each of `words`."""
    assert p.returncode == 2, (p.returncode, p.stderr[-2000:])
    assert "Traceback" not in p.stderr, p.stderr[-2000:]
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    for w in words:
        assert w in p.stderr, (w, p.stderr)
