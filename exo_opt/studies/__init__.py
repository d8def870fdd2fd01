"""Studies: each device package names its studies (exo_opt.device.Device.studies), plus cross-device ones.

A study that spans several devices (`sweeps`: the glowinski9 population sizing and the ntu4
payload sweep) cannot belong to one device package (devices never depend on each other); it is
listed in CROSS_DEVICE below and runs after the device studies.

A study is a function `run(report_dir: Path) -> Path` that computes its results and writes
README.md, results.json and figures into report_dir (e.g. reports/glowinski9) through
`exo_opt.report_writer.write_report`. `exo-opt study all` runs them in worker processes and reports them in
registry order; a study module may split its run into compute/write and name independent PARTS for
the runner (exo_opt/studies/runner.py).
"""

from __future__ import annotations

from pathlib import Path


CROSS_DEVICE: dict[str, str] = {"sweeps": "exo_opt.studies.sweeps_study:run"}


def studies() -> dict[str, str]:
    """Study name -> "module:function", in registry order (the device registry's, then CROSS_DEVICE)."""
    from ..devices import studies as device_studies

    return {**device_studies(), **CROSS_DEVICE}


def current_name(name: str) -> str:
    """The study's name now: a former name (exo_opt.device.Device.study_aliases, e.g. "glowinski") gives its new
    one ("glowinski9") with a note on stderr; any other name is returned as given (the caller checks it)."""
    from ..devices import study_aliases

    new = study_aliases().get(name)
    if new is None or name in studies():
        return name
    import sys

    print(f"exo-opt study: {name!r} is now called {new!r} (its report folder too); running {new}", file=sys.stderr)
    return new


def study_name(module: str) -> str:
    """The registry name of the study whose run is in `module` ("ntu4" for exo_opt.devices.ntu4.study): a report
    names its study and folder from the registry, never literally."""
    return next(n for n, ref in studies().items() if ref.partition(":")[0] == module)


def run_study(name: str, out_dir: Path) -> Path:
    from ..device import resolve
    from ..plots import cached_text_layout

    with cached_text_layout():  # its figures' texts laid out and rendered once (issue 24), from building to PNG
        return resolve(studies()[name])(Path(out_dir) / name)


def main(name: str, argv: list[str] | None = None) -> None:
    """Entry point of the scripts in studies/: `python studies/NAME.py [OUT_DIR]` (default ./reports)."""
    import sys

    args = sys.argv[1:] if argv is None else argv
    print(run_study(current_name(name), Path(args[0]) if args else Path("reports")))
