"""`exo-opt synth MECHANISM ...`: each device package adds its syntheses (Device.synth)."""

from __future__ import annotations

def add_arguments(p) -> None:
    from . import add_subcommands
    from ..devices import verbs

    add_subcommands(p, verbs("synth"), "mechanism", "_synth_run", "MECHANISM")


def run(args) -> int:
    return args._synth_run(args)
