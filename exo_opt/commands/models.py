"""`exo-opt models`: the built-in designs and device models; `--check` / `--write` their generated files."""

from __future__ import annotations


def add_arguments(p) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--check", action="store_true",
                   help="fail if a checked-in generated file (SDF model, design file) differs from its generator")
    g.add_argument("--write", action="store_true", help="regenerate every device's SDF models and design files")
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    from .common import declare_api

    declare_api(p, "exo_opt.api:models")


def run(args) -> int:
    from ..paths import repo_relative
    from .common import api_call, print_json

    res = api_call(args)
    if args.write:
        for path in res.wrote:
            print(f"wrote {repo_relative(path)}")
    elif args.check:
        print("all generated files match their generators")
    elif args.json:
        print_json(res)
    else:
        for r in res.json["models"]:
            designs = ", ".join(f"built-in design `{n}`: {p}" for n, p in r["designs"].items()) or "no design file"
            print(f"{r['name']:<12} {r['description']}\n{'':<12} {r['seed']}\n{'':<12} {designs}")
    return 0
