"""The one exception type for mistakes a user can make (bad file, pose, limit, catalog).

The CLI prints its message without a traceback and exits non-zero, so every message
must name the offending input and say what to do about it.

Domain code names the quantity at fault and its unit ("theta_y = 95 deg ..."), never a
command-line flag: it raises `InputError` with the names of the quantities, and a CLI verb
wraps its call in `cli_flags({"theta_y": "--theta-y", ...})` to lead the message with its flags.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator, Mapping


class ExoOptError(Exception):
    """A user-correctable error: the message names the input and the fix."""


def require(condition: bool, message: str) -> None:
    """Raise ExoOptError(message) unless condition holds."""
    if not condition:
        raise ExoOptError(message)


class InputError(ExoOptError):
    """A user error caused by named input quantities (e.g. "theta_y", "payload_kg")."""

    def __init__(self, message: str, *quantities: str):
        super().__init__(message)
        self.quantities = quantities


@contextmanager
def cli_flags(flags: Mapping[str, str], substitute: bool = False) -> Iterator[None]:
    """Re-raise an InputError from the block with the command-line flags of its quantities in front; with
    substitute, each quantity the message names is replaced by its flag and only the others lead."""
    try:
        yield
    except InputError as exc:
        named = [q for q in exc.quantities if q in flags]
        if not named:
            raise
        text = str(exc)
        if substitute:
            import re

            for q in named:
                text = re.sub(rf"(?<![\w-]){re.escape(q)}(?!\w)", flags[q], text)
        lead = [flags[q] for q in named if not substitute or flags[q] not in text]
        raise ExoOptError(f"{' '.join(lead)}: {text}" if lead else text) from None


def parse_csv_list(text: str, what: str) -> list[str]:
    """'a,b' -> ['a', 'b']; an empty list or an empty item (',a', 'a,,b') is refused, as for every list option."""
    items = [s.strip() for s in text.split(",")]
    if not any(items):
        raise ExoOptError(f"{what}: give a comma-separated list, got {text!r}")
    if not all(items):
        raise ExoOptError(f"{what} {text!r}: empty item; give a comma-separated list of names (a,b)")
    return items
