"""`exo-opt study NAME[,NAME...]|all [--out DIR] [--jobs N]`: run seed studies; reports go to DIR/<study>/."""

from __future__ import annotations

import time
from .common import Number, declare_api, folder_path


def add_arguments(p) -> None:
    from ..studies import studies

    p.add_argument("name", help=f"a study ({', '.join(studies())}), several joined by commas, or 'all'")
    p.add_argument("--out", type=folder_path, default=None, help="reports folder (default: ./reports)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object on stdout: the studies run, the folders written, their verdict counts")
    p.add_argument("--jobs", type=Number(1, 256, "worker processes", whole=True), default=None,
                   help="worker processes (default: the available cores; 1: the studies one after another in this process)")
    declare_api(p, "exo_opt.api:run_studies")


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
    from .common import api_keywords, print_json

    def written(run):
        print(f"study {run.name}: wrote {run.path} ({run.seconds:.1f} s)", flush=True)

    from ..device import resolve

    t0 = time.perf_counter()
    res = resolve(args._api)(**api_keywords(args, args._outputs), on_written=None if args.json else written)
    if args.json:
        print_json(res)
    elif len(res["studies"]) > 1:
        print(f"{len(res['studies'])} studies in {time.perf_counter() - t0:.1f} s")
    return 0
