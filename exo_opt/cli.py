"""`exo-opt`: the command line. Each subcommand lives in exo_opt/commands/<name>.py.

A command module defines `add_arguments(parser)` and `run(args) -> int`; heavy imports
(pydrake, scipy) happen inside `run`, so `exo-opt --help` stays fast. A user error
(ExoOptError) prints one line to stderr and exits 2, never a traceback; with --json it also prints
{"error": ..., "command": ..., "exit_status": 2} on stdout. `-V` is `--version`; a mistyped verb,
choice or option gets "did you mean ..." (difflib).
"""

from __future__ import annotations

import argparse
import sys

from .commands import add_subcommands, import_command  # noqa: F401 (import_command re-exported)
from .errors import ExoOptError

# subcommand -> (module, one-line help); device packages add theirs (exo_opt.device.Device.commands)
COMMANDS: dict[str, tuple[str, str]] = {
    "models": ("exo_opt.commands.models", "list the built-in designs and device models (check or rewrite their files)"),
    "design": ("exo_opt.commands.design", "validate a design file and summarise it (joints, actuators, masses, static torques)"),
    "torques": ("exo_opt.commands.torques", "joint torques along a motion by inverse dynamics"),
    "size": ("exo_opt.commands.size", "select motor + gearhead drives for every actuated joint"),
    "catalog": ("exo_opt.commands.catalog", "list, show and import the motor + gearhead catalog (MGDB)"),
    "sweep": ("exo_opt.commands.sweep", "parameter sweeps of any task from a config file (local pool or Dask, resumable CSV); population form of a design"),
    "linkage": ("exo_opt.commands.linkage", "kinematics and statics of a device's linkage"),
    "synth": ("exo_opt.commands.synth", "dimensional synthesis of a device's linkage"),
    "animate": ("exo_opt.commands.animate", "3-D playback of a motion as an HTML file that plays offline in a browser"),
    "report": ("exo_opt.commands.report", "a design-review folder for a design: README, HTML page, results.json, figures, playback"),
    "study": ("exo_opt.commands.study", "run a seed study and write its report under reports/"),
}


def all_commands() -> dict[str, tuple[str, str]]:
    """The toolkit's commands plus the verbs the device packages add."""
    from .devices import verbs

    return {**COMMANDS, **verbs("commands")}


class Parser(argparse.ArgumentParser):
    """argparse with the toolkit's conventions for user mistakes: one line on stderr, exit 2.

    A usage error prints `exo-opt CMD: error: argument --x: ... (see `exo-opt CMD --help`)`, not the
    usage block; negative numbers in any notation (-1e5, -.5, -inf) are values, not options, so
    `--theta-p -1e1` reaches the option's type check.
    """

    def __init__(self, *args, **kwargs):
        import re

        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)

    def error(self, message):
        message = message + did_you_mean(self, message)
        prog = _command_parser(self).prog if self.prog == "exo-opt" else self.prog
        if "--json" in _ARGV:  # a script asked for JSON: it gets the error as JSON too, on stdout
            print_json_error(prog, message)
        self.exit(2, f"{prog}: error: {message} (see `{prog} --help`)\n")

    def parse_known_args(self, args=None, namespace=None):
        if self.prog == "exo-opt":  # the top parser: keep the words for error messages
            _ARGV[:] = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)


_ARGV: list[str] = []  # the command line being parsed (Parser.error reads it)


def print_json_error(prog: str, message: str, status: int = 2) -> None:
    """The error object a failing command prints on stdout when --json was given (besides the line on stderr)."""
    from .commands.common import print_json

    print_json({"error": message, "command": prog, "exit_status": status})
    sys.stdout.flush()


def _command_parser(parser) -> argparse.ArgumentParser:
    """The (sub)parser the words of _ARGV select: `exo-opt design check ...` -> the `check` parser."""
    current = parser
    for word in _ARGV:
        subs = [a for a in current._actions if isinstance(a, argparse._SubParsersAction)]
        if subs and word in subs[0].choices:
            current = subs[0].choices[word]
    return current


def did_you_mean(parser, message: str) -> str:
    """'; did you mean torques?' for a mistyped verb, choice or option (difflib; argparse has it from 3.14)."""
    import difflib
    import re

    m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if m:
        choices = re.findall(r"'([^']*)'", m.group(2))
        close = difflib.get_close_matches(m.group(1), choices, n=1, cutoff=0.6)
        return f"; did you mean {close[0]}?" if close else ""
    # a mistyped option: in "unrecognized arguments", or before argparse got to it ("arguments are required")
    target = _command_parser(parser)
    options = [o for a in target._actions for o in a.option_strings if o.startswith("--")]
    unknown = [w.split("=")[0] for w in _ARGV if w.startswith("--") and w.split("=")[0] not in options
               and not any(o.startswith(w.split("=")[0]) for o in options)]  # argparse takes unique prefixes
    hints = []
    for word in unknown:
        close = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
        if close:
            hints.append(close[0] if len(unknown) == 1 else f"{close[0]} (for {word})")
    if hints:
        return f"; did you mean {', '.join(hints)}?"
    return ""


def build_parser(verb: str | None = None) -> argparse.ArgumentParser:
    """The whole command line; verb (a command's name): only that command's module imported and its options declared
    (main passes the command it was given: `exo-opt study` imports no sizing, catalog or design module to start)."""
    from . import __version__

    parser = Parser(
        prog="exo-opt",
        description="Design upper-limb exoskeletons: torques, linkages, drives and springs from the seed papers.",
    )
    parser.add_argument("-V", "--version", action="version", version=f"exo-opt {__version__}")
    commands = all_commands()
    add_subcommands(parser, commands, "command", "_run", "COMMAND", only=verb if verb in commands else None)
    return parser


# Single-threaded BLAS/OpenMP for the commands, set before numpy loads (a user's own setting kept): the
# project's matrices are small, so OpenBLAS's threads (one per core) only add contention; measured on a
# 20-point glowinski9 size sweep with --workers 1, 7.4 s CPU instead of 9.8-11.1 s (issue 24). The pool's
# workers get the same (exo_opt.sweeps.runner.worker_environment).
from .threads import BLAS_THREAD_ENV  # noqa: E402


def _freeze_at_exit() -> None:
    """At exit (after the other exit handlers: registered first, run last) move every object out of the cyclic
    garbage collector's reach (gc.freeze), so the interpreter's shutdown does not scan the ~10^6 objects Drake, numba
    and the catalog leave (0.3-0.45 s CPU of a 2 s `size --mode global`, issue 24). Exit handlers, weakref
    finalizers and objects freed by reference counting run as before; only garbage cycles left at exit are not
    collected, and the process ends. Only for the program's own command line (argv None), never in-process."""
    import atexit
    import gc

    atexit.register(gc.freeze)


def single_threaded_blas() -> None:
    """Set BLAS_THREAD_ENV to 1 where the user has not set them; effective only before numpy is imported."""
    import os

    for name in BLAS_THREAD_ENV:
        os.environ.setdefault(name, "1")


def main(argv: list[str] | None = None) -> int:
    single_threaded_blas()
    from .memory import keep_freed_memory

    keep_freed_memory()  # glibc's malloc keeps what a command frees (exo_opt.memory: sizing's large temporaries)
    if argv is None:  # the process's own command line: this command is the program, its exit follows
        _freeze_at_exit()
    from .progress import command_activity

    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(words[0] if words else None)  # a mistyped or missing verb: every command's parser
    args = parser.parse_args(words)
    stdout = sys.stdout
    sys.stdout = _CheckedStdout(stdout)
    try:
        with command_activity(args):  # long commands: elapsed time on a terminal's stderr, nothing when piped
            code = args._run(args)
            sys.stdout.flush()  # stdout is an output like any other: a full disk is an error, not exit 0
    except StdoutError as exc:
        _drop_stdout(stdout)
        print(f"{getattr(args, '_prog', 'exo-opt')}: error: cannot write to standard output ({exc}); "
              "what was printed is incomplete: write it somewhere with room", file=sys.stderr)
        return 2
    except ExoOptError as exc:
        if getattr(args, "json", False):
            print_json_error(getattr(args, "_prog", "exo-opt"), str(exc))
        print(f"{getattr(args, '_prog', 'exo-opt')}: error: {exc}", file=sys.stderr)
        return 1 if getattr(exc, "no_feasible_design", False) else 2  # 1: valid input, no answer (sizing)
    except BrokenPipeError:  # `exo-opt ... | head`: the reader left; not an error of ours
        _drop_stdout(stdout)
        return 0
    except OSError as exc:
        import errno

        if exc.errno != errno.ENAMETOOLONG:  # only a path the user typed can be too long for the system
            raise
        name = str(exc.filename or "")
        print(f"{getattr(args, '_prog', 'exo-opt')}: error: a path given is too long for the file system "
              f"({len(name)} characters: {name[:60]}...); give a shorter path", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("exo-opt: interrupted", file=sys.stderr)
        return 130
    finally:
        sys.stdout = stdout
    return int(code or 0)


class StdoutError(Exception):
    """Writing standard output failed (disk full, /dev/full, an I/O error): raised by _CheckedStdout so that
    main() tells it from an OSError of the command's own files (a plain class: no `except OSError` takes it)."""


class _CheckedStdout:
    """sys.stdout during a command: a failed write or flush raises StdoutError (a closed pipe stays
    BrokenPipeError: the reader left, not an error)."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(exc.strerror or str(exc)) from None

    def flush(self):
        try:
            return self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(exc.strerror or str(exc)) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _drop_stdout(stream) -> None:
    """Point stdout's descriptor at /dev/null: nothing more reaches a reader that left or a full disk, and the
    interpreter's final flush of what is still buffered cannot fail again."""
    import os

    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
    except (OSError, ValueError, AttributeError):  # no descriptor (a test's captured stdout): nothing to point
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
