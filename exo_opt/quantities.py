"""One declaration per user quantity (name, unit, range, default, help) and one checker (issue 23 item 1).

A `Quantity` is declared once, next to the dataclass that holds it (drive.ASSUMPTIONS, requirements.QUANTITIES,
sizing_run.OPTIONS, ...). From the declaration come the argparse option (`add_argument`), the sweep task
parameter (sweeps.task.Param is this class), the design-file key check and the Python API keyword
(`signature`). `check` takes a Python value (API, design file, sweep config), `parse` a command-line text;
both raise `InputError` naming the quantity, never a flag: the CLI maps names to flags (`flags`,
errors.cli_flags). Messages: "<where>: <value> is out of range: give a finite number of kg in (0, 100]".
"""

from __future__ import annotations

import inspect
import math
import numbers
from dataclasses import dataclass
from typing import Any, Iterable

from .errors import InputError

from numpy import bool_ as np_bool
KINDS = ("float", "int", "bool", "str", "path", "list")


def _end(x: float, whole: bool) -> str:
    return f"{int(x):,}" if whole and float(x).is_integer() else f"{x:,g}"  # 2**32 - 1 in full


@dataclass(frozen=True)
class Quantity:
    """A user quantity: `name` carries its unit (payload_kg); numbers in [lo, hi] (an end open with lo_open /
    hi_open; None: unbounded); `choices` for strings; `flag` the CLI option where it is not --name-with-dashes;
    `per_joint`: `size` takes it globally, per actuated joint or both."""

    name: str
    kind: str = "float"  # one of KINDS; "path": a file; "list": names, comma-separated on the command line
    help: str = ""
    default: Any = None  # None: not set (the engine decides what that means)
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple = ()
    hi_open: bool = False
    unit: str = ""
    why: str = ""
    flag: str = ""
    per_joint: bool = False

    def __post_init__(self):
        if self.kind == "bool" and self.default is None:  # a switch is off unless given
            object.__setattr__(self, "default", False)

    @property
    def whole(self) -> bool:
        return self.kind == "int"

    @property
    def cli(self) -> str:
        """The command-line option of this quantity."""
        return self.flag or "--" + self.name.replace("_", "-")

    def describe(self) -> str:
        """'a finite number of mm in [-6.35, 6.35] (the SEA's travel)', for messages, help and --list-tasks."""
        if self.kind in ("float", "int"):
            whole = self.kind == "int"
            text = ("a whole number" if whole else "a finite number") + (f" of {self.unit}" if self.unit else "")
            if self.lo is not None and self.hi is not None:
                text += (f" in {'(' if self.lo_open else '['}{_end(self.lo, whole)}, {_end(self.hi, whole)}"
                         f"{')' if self.hi_open else ']'}")
            elif self.lo is not None:
                text += f" {'>' if self.lo_open else '>='} {_end(self.lo, whole)}"
            elif self.hi is not None:
                text += f" {'<' if self.hi_open else '<='} {_end(self.hi, whole)}"
        elif self.choices:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        else:
            text = {"bool": "true or false", "str": "a string", "path": "a file path (relative to the config file)",
                    "list": "a list of names"}[self.kind]
        return text + (f" ({self.why})" if self.why else "")

    def fault(self, value: Any) -> str | None:
        """What is wrong with a Python value ('is out of range: give ...'), or None if it is valid."""
        def give():  # formatted only for a value that is wrong
            return f": give {self.describe()}"

        if self.kind in ("float", "int"):
            if isinstance(value, (bool, np_bool)) or not isinstance(value, numbers.Real):  # numpy scalars too
                return ("is not a whole number" if self.kind == "int" and isinstance(value, str) else
                        "is not a number") + give()
            x = float(value)
            if not math.isfinite(x):
                return "is not finite" + give()
            if self.kind == "int" and not x.is_integer():
                return "is not a whole number" + give()
            if (self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo)) \
                    or (self.hi is not None and (x >= self.hi if self.hi_open else x > self.hi)):
                return "is out of range" + give()
            return None
        if self.kind == "bool":
            return None if isinstance(value, bool) else f"is not {self.describe()}"
        if self.kind == "list":
            ok = isinstance(value, (list, tuple)) and value and not any(isinstance(v, str) and not v.strip()
                                                                        for v in value)
            return None if ok else f"is not {self.describe()}"
        if self.kind == "path" and hasattr(value, "__fspath__"):
            return None
        if not isinstance(value, str) or not value.strip() or (self.choices and value not in self.choices):
            return f"is not {self.describe()}"
        return None

    def check(self, value: Any, where: str | None = None) -> Any:
        """The value (a float, int, bool, str or tuple) if valid; else InputError naming `where` (default: the
        quantity, so that a CLI verb can put its flag in front; a given `where` is named as it is)."""
        problem = self.fault(value)
        if problem is not None:
            raise InputError(f"{where or self.name}: {value!r} {problem}", *(() if where else (self.name,)))
        if self.kind in ("float", "int"):
            return int(value) if self.kind == "int" else float(value)
        return tuple(value) if self.kind == "list" else value

    def text_value(self, text: str) -> Any:
        """A command-line text as the Python value it stands for (unchecked; the text itself if it is not one)."""
        raw = str(text).strip()
        try:
            if self.kind == "float":
                return float(raw)
            if self.kind == "int":
                return int(raw)
        except ValueError:
            return text
        if self.kind == "list":
            return tuple(s.strip() for s in raw.replace("+", ",").split(","))
        return raw if self.kind != "bool" else {"true": True, "false": False}.get(raw.lower(), text)

    def parse(self, text: str, where: str | None = None) -> Any:
        """A command-line text, checked as `check` does; the message quotes the text ("'x' is not a number: ...")."""
        value = self.text_value(text)
        problem = self.fault(value)
        if problem is not None and self.kind == "int" and isinstance(value, str):
            try:  # '1e3', '20.0': a whole number, not written as one (integer literals only on the command line)
                x = float(str(text).strip())
            except ValueError:
                x = math.nan
            if math.isfinite(x) and x.is_integer() and abs(x) <= 2**53:  # beyond, float's digits are not the text's
                problem = f"is not written as a whole number ({int(x)} in digits): give {self.describe()}"
            elif math.isfinite(x) and x.is_integer():
                problem = f"is not written as a whole number (digits only): give {self.describe()}"
        if problem is not None:
            raise InputError(f"{where or self.name}: {str(text)!r} {problem}", *(() if where else (self.name,)))
        return self.check(value)

    def __call__(self, text: str):
        """argparse type: argparse puts the option in front ("argument --top: '0' is out of range: give ...")."""
        import argparse

        try:
            return self.parse(text, "-")
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix("-: ")) from None


def flags(quantities: Iterable[Quantity]) -> dict[str, str]:
    """Quantity name -> CLI flag, for errors.cli_flags."""
    return {q.name: q.cli for q in quantities}


def add_argument(parser, q: Quantity, help_suffix: str = "", **kw) -> None:
    """The argparse option of a quantity: a flag for a bool, choices for a choice, else typed by the quantity
    (`per_joint` quantities keep their text, which the verb splits per joint), dest = the quantity's name."""
    help_text = q.help + help_suffix
    if q.kind == "bool":
        parser.add_argument(q.cli, action="store_true", dest=q.name, help=help_text, **kw)
    elif q.choices:
        parser.add_argument(q.cli, choices=q.choices, default=None, dest=q.name, help=help_text, **kw)
    else:
        parser.add_argument(q.cli, type=None if q.per_joint or q.kind in ("str", "list") else
                            (_path if q.kind == "path" else q), default=None, dest=q.name, help=help_text, **kw)


def _path(text: str):
    from pathlib import Path

    return Path(text)


def signature(quantities: Iterable[Quantity], *first: inspect.Parameter) -> inspect.Signature:
    """The keyword-only API signature of the quantities (each default as declared), after `first`."""
    return inspect.Signature([*first, *(inspect.Parameter(q.name, inspect.Parameter.KEYWORD_ONLY,
                                                          default=False if q.kind == "bool" else q.default)
                                        for q in quantities)])


def docstring(quantities: Iterable[Quantity]) -> str:
    """numpydoc 'Parameters' lines of the quantities."""
    return "\n".join(f"    {q.name} : {q.describe()}, optional\n        {q.help}" for q in quantities)
