"""`exo-opt sweep CONFIG.toml`: a parameter sweep of any task; also the population form of a design.

    exo-opt sweep CONFIG.toml [--workers N | --scheduler ADDRESS] [--out DIR] [--resume]
    exo-opt sweep [DESIGN] --list-tasks [--json]
    exo-opt sweep MODEL|DESIGN.toml [--motion M] [--body-mass-kg 50:110:7] [--height-m 1.55:1.95:5] ...

The second form (a design instead of a config) is the documented population sweep: a thin alias
of a config with task = "torques" and a grid over body_mass_kg x height_m, printed as a table.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

ALL_FAILED = 1  # exit status of a config sweep whose every point failed (bad input files are refused before: 2)


def add_arguments(p) -> None:
    p.add_argument("target", nargs="?", help="a sweep config (TOML with a [sweep] table), or a built-in design / "
                                             "design file for the population form")
    from .common import Number, declare_api, folder_path, sample_count

    p.add_argument("--workers", type=Number(1, None, "workers", whole=True), default=None,
                   help="local worker processes (default: automatic, one per core when the sweep is long enough "
                        "to repay starting them; 1 = in this process)")
    p.add_argument("--scheduler", default=None, help="run on a Dask cluster: the scheduler's address tcp://HOST:PORT")
    p.add_argument("--out", type=folder_path, default=None, help="output folder (default: ./sweeps/<config name>)")
    p.add_argument("--resume", action="store_true", help="keep the finished rows of DIR/results.csv, run the rest")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar / progress lines on stderr")
    p.add_argument("--list-tasks", action="store_true",
                   help="list the sweep tasks, their parameters and result columns (with a design as TARGET: the "
                        "columns named after that design's joints)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    g = p.add_argument_group("population form (a design instead of a config)")
    m = g.add_mutually_exclusive_group()
    m.add_argument("--motion", default=None, help="a motion of the design (default: its first)")
    m.add_argument("--motion-file", type=Path, help="a motion file (JSON or TOML, keys of a [[motions]] table)")
    g.add_argument("--body-mass-kg", default=None, help="START:STOP:COUNT or a list, kg (default 50:110:7)")
    g.add_argument("--height-m", default=None, help="START:STOP:COUNT or a list, m (default 1.55:1.95:5)")
    g.add_argument("--no-exo", dest="exo", action="store_false", default=None, help="the arm alone")
    g.add_argument("--samples", type=sample_count, default=None, help="samples along the motion, 3 to 200,000 (default 201)")
    g.add_argument("--backend", choices=("serial", "process", "dask"), default=None,
                   help="serial: this process; process: a local pool (default); dask: the cluster at --scheduler")
    declare_api(p, "exo_opt.api:run_sweep")


def run(args) -> int:
    previous = signal.getsignal(signal.SIGTERM)
    if previous is signal.SIG_DFL:
        from ..sweeps import SweepInterrupted

        def on_term(signum, frame):
            raise SweepInterrupted(signum)

        signal.signal(signal.SIGTERM, on_term)
    try:
        return _run(args)
    finally:
        if previous is signal.SIG_DFL:
            signal.signal(signal.SIGTERM, previous)


def _run(args) -> int:
    from ..report_writer import text_table
    from ..sweeps import SweepInterrupted
    from .common import api_call, print_json

    try:
        res = api_call(args)
    except SweepInterrupted as exc:
        name = signal.Signals(exc.signum).name
        kept = getattr(exc, "kept", "")
        print(f"exo-opt sweep: interrupted by {name}; {kept}run again with --resume to finish", file=sys.stderr)
        return 128 + exc.signum
    if args.json:
        print_json(res)
        return ALL_FAILED if res.all_failed else 0
    s = res.json
    if res.form == "tasks":
        for name, t in s["tasks"].items():
            print(f"{name}: {t['summary']}")
            print(f"  model: {', '.join(t['models']) if isinstance(t['models'], list) else t['models']}")
            for p in t["parameters"]:
                default = "" if p["default"] is None else f" (default {p['default']!r})"
                print(f"  {p['name']}: {p['help']}; {p['range']}{default}")
            print(f"  results ({t['columns_for']}): {', '.join(t['columns'])}")
    elif res.form == "population":
        joints = list(s["cases"][0]["peak_abs_tau_Nm"])
        label = {a.joint: a.label for a in res.design.actuators}
        rows = [(c["body_mass_kg"], c["height_m"], *(c["peak_abs_tau_Nm"][j] for j in joints)) for c in s["cases"]]
        print(f"{res.design.name} {'without' if args.exo is False else 'with'} exoskeleton, {res.motion}: "
              f"{len(rows)} subject{'' if len(rows) == 1 else 's'} in {s['seconds']:.2f} s ({res.backend})")
        print(text_table(["body mass kg", "height m", *(f"peak {label.get(j, j)} N·m" for j in joints)], rows, 2))
    elif res.all_failed:
        print(f"exo-opt sweep: all {s['points']} points failed; first error: {s['first_error']} "
              f"(every row's error is in {s['results']})", file=sys.stderr)
        return ALL_FAILED
    else:
        where = {"inline": "in this process", "pool": f"{s['workers']} local workers",
                 "dask": f"{s['workers']} Dask workers"}[s["mode"]]
        if s["mode"] == "inline" and s["reason"].startswith("automatic"):  # why no pool (issue 24: it says so)
            where += f"; {s['reason'].removeprefix('automatic: ')}"
        failed = f"{s['errors']} failed: see the error column of results.csv" if s["errors"] else "0 failed"
        rate = s["points_per_s"]
        print(f"sweep {s['task']} on {Path(s['model']).name}: {s['points']} points ({s['ok']} ok, {failed}); ran "
              f"{s['ran']} in {s['seconds']:.1f} s" + (f" ({rate:.1f} points/s, {where})" if rate else f" ({where})")
              + (f", {s['kept_from_earlier_run']} kept from the earlier run" if s["kept_from_earlier_run"] else ""))
        print(f"results: {s['results']}; summary: {Path(s['results']).parent / 'summary.md'}")
    return 0
