"""`exo-opt linkage MECHANISM ...`: each device package adds its mechanisms (Device.linkage)."""

from __future__ import annotations

def add_arguments(p) -> None:
    from . import add_subcommands
    from ..devices import verbs

    add_subcommands(p, verbs("linkage"), "mechanism", "_linkage_run", "MECHANISM")


def run(args) -> int:
    return args._linkage_run(args)
