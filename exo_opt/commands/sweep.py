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

from ..devices import plan_for  # the registry's; the CLI's run uses it
from ..errors import ExoOptError

ALL_FAILED = 1  # exit status of a config sweep whose every point failed (bad input files are refused before: 2)
_LEGACY = ("motion", "motion_file", "body_mass_kg", "height_m", "no_exo", "samples", "backend")


def add_arguments(p) -> None:
    p.add_argument("target", nargs="?", help="a sweep config (TOML with a [sweep] table), or a built-in design / "
                                             "design file for the population form")
    from .common import Number, folder_path, sample_count

    p.add_argument("--workers", type=Number(1, None, "workers", whole=True), default=None,
                   help="local worker processes (default: automatic, one per core when the sweep is long enough "
                        "to repay starting them; 1 = in this process)")
    p.add_argument("--scheduler", default=None, help="run on a Dask cluster: the scheduler's address tcp://HOST:PORT")
    p.add_argument("--out", type=folder_path, default=None, help="output folder (default: ./sweeps/<config name>)")
    p.add_argument("--resume", action="store_true", help="keep the finished rows of DIR/results.csv, run the rest")
    p.add_argument("--no-progress", action="store_true", help="no progress bar / progress lines on stderr")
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
    g.add_argument("--no-exo", action="store_true", default=None, help="the arm alone")
    g.add_argument("--samples", type=sample_count, default=None, help="samples along the motion, 3 to 200,000 (default 201)")
    g.add_argument("--backend", choices=("serial", "process", "dask"), default=None,
                   help="serial: this process; process: a local pool (default); dask: the cluster at --scheduler")


def _is_config(target: str) -> bool:
    import tomllib

    path = Path(target)
    if path.suffix.lower() == ".toml" and path.is_dir():
        return True  # the config reader says it is a folder
    if path.suffix.lower() != ".toml" or not path.is_file():
        return False
    try:
        return "sweep" in tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError, RecursionError):
        return True  # let the config reader name the problem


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
    from ..sweeps import SweepInterrupted

    if args.list_tasks:
        return list_tasks(args)
    if not args.target:
        raise ExoOptError("give a sweep config (CONFIG.toml with a [sweep] table), or --list-tasks")
    if Path(args.target).suffix.lower() == ".toml" and not Path(args.target).is_file():
        from ..files import check_input_file  # missing, a folder, a loop, a device: said as such, whatever the options

        check_input_file(Path(args.target), "sweep config or design file", "give a sweep config (CONFIG.toml with a "
                                                                          "[sweep] table) or a design file")
    legacy = any(getattr(args, k) is not None for k in _LEGACY) or not _is_config(args.target)
    try:
        return population(args) if legacy else config_sweep(args)
    except SweepInterrupted as exc:
        name = signal.Signals(exc.signum).name
        kept = getattr(exc, "kept", "")
        print(f"exo-opt sweep: interrupted by {name}; {kept}run again with --resume to finish", file=sys.stderr)
        return 128 + exc.signum


def config_sweep(args) -> int:
    from ..sweeps import SweepInterrupted, run_sweep
    from .common import print_json

    plan = plan_for(args.target)
    out = args.out if args.out is not None else Path.cwd() / "sweeps" / Path(args.target).stem
    try:
        outcome = run_sweep(plan, out, args.workers, args.scheduler, args.resume, progress=not args.no_progress)
    except SweepInterrupted as exc:
        exc.kept = f"the finished rows are in {out / 'results.csv'}; "
        raise
    st = outcome.stats
    ok = outcome.ok
    rate = st.done / st.seconds if st.seconds > 0 else None
    summary = {"task": plan.task.name, "model": plan.model, "points": len(plan.points), "ok": ok,
               "errors": outcome.finished - ok, "ran": st.done, "kept_from_earlier_run": outcome.skipped,
               "seconds": st.seconds, "points_per_s": rate, "mode": st.mode, "workers": st.workers,
               "results": str(out / "results.csv")}
    # every point failed: no result at all, so not a success (exit 1, README "Sweeps"); some failed: exit 0, counted
    all_failed = outcome.complete and len(plan.points) > 0 and ok == 0
    if all_failed:
        summary["first_error"] = next(r["error"] for r in outcome.rows if r["status"] == "error")
    if args.json:
        print_json(summary)
        return ALL_FAILED if all_failed else 0
    if all_failed:
        print(f"exo-opt sweep: all {len(plan.points)} points failed; first error: {summary['first_error']} "
              f"(every row's error is in {out / 'results.csv'})", file=sys.stderr)
        return ALL_FAILED
    where = {"inline": "in this process", "pool": f"{st.workers} local workers",
             "dask": f"{st.workers} Dask workers"}[st.mode]
    failed = (f"{summary['errors']} failed: see the error column of results.csv" if summary["errors"]
              else "0 failed")
    print(f"sweep {plan.task.name} on {Path(plan.model).name}: {len(plan.points)} points ({ok} ok, "
          f"{failed}); ran {st.done} in {st.seconds:.1f} s"
          + (f" ({rate:.1f} points/s, {where})" if rate else f" ({where})")
          + (f", {outcome.skipped} kept from the earlier run" if outcome.skipped else ""))
    print(f"results: {out / 'results.csv'}; summary: {out / 'summary.md'}")
    return 0


def list_tasks(args) -> int:
    """Every task, its parameters and result columns (exo_opt.api.sweep_tasks); --json: one object."""
    from .. import api
    from .common import print_json

    target = args.target
    if target is not None and _is_config(target):
        raise ExoOptError(f"--list-tasks takes a design (built-in name or design file), not the sweep config {target}")
    obj = api.sweep_tasks(target)
    if args.json:
        print_json(obj)
        return 0
    for name, t in obj["tasks"].items():
        print(f"{name}: {t['summary']}")
        print(f"  model: {', '.join(t['models']) if isinstance(t['models'], list) else t['models']}")
        for p in t["parameters"]:
            default = "" if p["default"] is None else f" (default {p['default']!r})"
            print(f"  {p['name']}: {p['help']}; {p['range']}{default}")
        print(f"  results ({t['columns_for']}): {', '.join(t['columns'])}")
    return 0


def population(args) -> int:
    """The documented population form: peak torques over body mass x height, as a table or JSON."""
    from ..report import text_table
    from ..sweep import parse_values, population_sweep
    from .common import design_argument, motion_argument, print_json

    unused = [f for f, v in (("--out", args.out), ("--resume", args.resume)) if v]
    if unused:
        raise ExoOptError(f"{' and '.join(unused)} {'apply' if len(unused) > 1 else 'applies'} to a sweep config (CONFIG.toml with a [sweep] table); the "
                          "population form prints its table (use --json to keep it)")
    design = design_argument(args.target)
    backend = args.backend or "process"
    if args.scheduler and backend != "dask":
        raise ExoOptError("--scheduler is a Dask address; add --backend dask")
    if args.workers is not None and backend != "process":
        raise ExoOptError(f"--workers {args.workers} sizes a local process pool; --backend {backend} "
                          f"{'runs in this process' if backend == 'serial' else 'uses the cluster workers'}: drop "
                          "--workers or use --backend process")
    if backend == "dask" and not args.scheduler:
        raise ExoOptError("--backend dask runs on a Dask cluster: give its address, --scheduler tcp://HOST:PORT")
    if args.motion_file:
        motion = motion_argument(design, None, args.motion_file)
    elif args.motion is None:
        if not design.motions:
            raise ExoOptError(f"design {design.name} has no [[motions]]; give --motion-file FILE")
        motion = design.motions[0]
    else:
        motion = design.motion(args.motion)
    masses = parse_values("50:110:7" if args.body_mass_kg is None else args.body_mass_kg, "--body-mass-kg")
    heights = parse_values("1.55:1.95:5" if args.height_m is None else args.height_m, "--height-m")
    exo = not args.no_exo
    out = population_sweep(design, masses, heights, motion.name, exo, args.samples or 201, backend, args.workers,
                           args.scheduler, motion_file=args.motion_file, progress=not args.no_progress)
    if args.json:
        print_json(out)
        return 0
    joints = list(out["cases"][0]["peak_abs_tau_Nm"])
    label = {a.joint: a.label for a in design.actuators}
    rows = [(c["body_mass_kg"], c["height_m"], *(c["peak_abs_tau_Nm"][j] for j in joints)) for c in out["cases"]]
    print(f"{design.name} {'with' if exo else 'without'} exoskeleton, {motion.name}: "
          f"{len(rows)} subjects in {out['seconds']:.2f} s ({backend})")
    print(text_table(["body mass kg", "height m", *(f"peak {label.get(j, j)} N·m" for j in joints)], rows, 2))
    return 0
