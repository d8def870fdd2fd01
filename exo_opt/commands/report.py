"""`exo-opt report DESIGN.toml --out DIR`: a folder about a design for a design review (exo_opt.design_report)."""

from __future__ import annotations

from pathlib import Path


def add_arguments(p) -> None:
    p.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="the report folder (README.md, report.html, results.json, figures, playback.html); "
                        "replaced atomically; an existing DIR must be empty or an earlier report")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (the folder and its files)")
    from .common import declare_api

    declare_api(p, "exo_opt.api:report")


def run(args) -> int:
    from .common import api_call, print_json

    rep = api_call(args)
    if args.json:
        print_json(rep)
        return 0
    print(f"wrote {rep.out}: {', '.join(rep.files)}; open {rep.out / 'report.html'} in a browser (offline)")
    return 0
