"""`exo-opt study NAME[,NAME...]|all [--out DIR] [--jobs N]`: run seed studies; reports go to DIR/<study>/."""

from __future__ import annotations

import time
from pathlib import Path

from ..errors import ExoOptError
from .common import Number, folder_path


def add_arguments(p) -> None:
    from ..studies import studies

    p.add_argument("name", help=f"a study ({', '.join(studies())}), several joined by commas, or 'all'")
    p.add_argument("--out", type=folder_path, default=None, help="reports folder (default: ./reports)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object on stdout: the studies run, the folders written, their verdict counts")
    p.add_argument("--jobs", type=Number(1, 256, "worker processes", whole=True), default=None,
                   help="worker processes (default: the available cores; 1: the studies one after another in this process)")


def run(args) -> int:
    """SIGTERM (what `timeout` sends) stops the workers and removes staging folders: exit 143, one line."""
    import signal
    import sys

    from ..studies.runner import StudyInterrupted

    def on_term(signum, frame):
        raise StudyInterrupted(signum)

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        return _run(args)
    except StudyInterrupted as exc:
        print(f"exo-opt study: interrupted by {signal.Signals(exc.signum).name}; the reports finished before it are "
              "written, the others untouched", file=sys.stderr)
        return 128 + exc.signum
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run(args) -> int:
    from ..files import FolderLock, resolve_path
    from ..paths import default_reports_dir
    from ..report import check_writable
    from ..studies import studies

    STUDIES = studies()

    out = resolve_path(args.out or default_reports_dir(), "--out")
    if args.name == "all":
        names = list(STUDIES)
    else:
        asked = [n.strip() for n in args.name.split(",")]
        unknown = [n for n in asked if n not in STUDIES]
        if unknown or not asked:
            raise ExoOptError(f"unknown study {', '.join(repr(n) for n in unknown) or repr(args.name)}; "
                              f"studies: {', '.join(STUDIES)} (several joined by commas) or 'all'")
        names = [n for n in STUDIES if n in asked]  # registry order, each once
    for name in names:  # before any computing: an unwritable --out fails now, not after minutes of work
        check_writable(out / name)
    # one writer per report folder (a lock beside it; the kernel drops it if this process dies)
    locks = []
    try:
        for name in names:
            locks.append(FolderLock(out, f"--out (study {name})", f".{name}.exo-opt.lock"))
        return _studies(args, names, out)
    finally:
        for lock in locks:
            lock.release()


def _studies(args, names, out) -> int:
    from ..studies.runner import run_studies

    from ..progress import describe

    summary = []
    t0 = time.perf_counter()
    describe(f"exo-opt study {', '.join(names)} (0/{len(names)} written)")
    for i, run in enumerate(run_studies(names, out, args.jobs), start=1):  # registry order, whichever ends first
        describe(f"exo-opt study {', '.join(names)} ({i}/{len(names)} written)")
        summary.append({"study": run.name, "path": str(run.path), "seconds": run.seconds, "cpu_seconds": run.cpu_seconds,
                        "tasks": [{"task": t, "seconds": w, "cpu_seconds": c} for t, w, c in run.tasks],
                        "verdicts": verdict_counts(run.path)})
        if not args.json:
            print(f"study {run.name}: wrote {run.path} ({run.seconds:.1f} s)", flush=True)
    if not args.json and len(names) > 1:
        print(f"{len(names)} studies in {time.perf_counter() - t0:.1f} s")
    if args.json:
        from .common import print_json

        print_json({"studies": summary})
    return 0


def verdict_counts(report_dir: Path) -> dict[str, int]:
    """How many times each verdict appears in a report's results.json (keys named "verdict")."""
    import json
    from collections import Counter

    counts: Counter = Counter()

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                if k == "verdict" and isinstance(v, str):
                    counts[v] += 1
                else:
                    walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(json.loads((Path(report_dir) / "results.json").read_text()))
    return dict(counts)
