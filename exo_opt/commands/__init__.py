"""The generic CLI commands, one module per verb (exo_opt.cli registers them), and the parser pieces every
command group shares: `exo-opt linkage` and `exo-opt synth` add one subcommand per device mechanism the same
way the top parser adds its verbs. No numpy here: `import exo_opt.cli` stays light."""

from __future__ import annotations

import argparse
import importlib


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows every option's default (units are in the option's help text)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "default" in text or action.nargs == 0:
            return text
        return text + " (default: %(default)s)"


def import_command(module: str):
    """Import a command module; None only when that module itself does not exist yet."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name == module:
            return None
        raise


def add_subcommands(parser, registry: dict, dest: str, run_key: str, metavar: str, only: str | None = None) -> None:
    """One subparser per registry entry {name: (module, help)}; the module adds its arguments. only: a registry
    name: that entry's module alone is imported and adds its arguments (the others' subparsers are there, named
    and described, empty): what `exo-opt NAME ...` parses needs no other command's module (exo_opt.cli.main)."""
    sub = parser.add_subparsers(dest=dest, metavar=metavar)
    sub.required = True
    for name, (module, help_text) in registry.items():
        if only is not None and name != only:
            sub.add_parser(name, help=help_text, description=help_text, formatter_class=HelpFormatter, epilog=EPILOG)
            continue
        mod = import_command(module)
        if mod is None:
            continue
        p = sub.add_parser(name, help=help_text, description=help_text, formatter_class=HelpFormatter, epilog=EPILOG)
        mod.add_arguments(p)
        p.set_defaults(**{run_key: mod.run, "_prog": p.prog})


EPILOG = ("Terms in the output (margin, binding, unverified, in_rom, singular, theta_k, tau_k, ...) are explained "
          "in the Glossary of README.md; --json prints one object, the unit in each key's name.")
