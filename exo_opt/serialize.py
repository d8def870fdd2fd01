"""The one JSON serialiser: result objects -> JSON-ready data, for every `--json` and every results.json.

`to_json(obj)` converts recursively: an object with a `__json__()` method (a result object whose JSON is a
view of its fields, e.g. exo_opt.pipeline.TorquesResult) is replaced by what that returns; other dataclasses
by their fields; mappings, lists and tuples element by element; numpy arrays and scalars to lists, floats, ints
and bools; Paths to str; enums to their value; a non-finite float (NaN, ±inf) to null. `dumps` is its JSON
text (allow_nan=False: a non-finite number can never reach the output). The command line prints
`stamped(to_json(result))` (exo_opt.commands.common.print_json), and the Python API returns the result objects,
so `to_json(exo_opt.<api function>(...))` is what the command prints (tests/test_cli_api_equal.py).
"""

from __future__ import annotations

import enum
import json
import math
from collections.abc import Mapping
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA_VERSION = 1  # of every JSON object the CLI prints and of every results.json; bump on a breaking change


def to_json(obj: Any) -> Any:
    """obj as JSON types (dict, list, str, float, int, bool, None); see the module docstring for the rules."""
    if hasattr(obj, "__json__") and not isinstance(obj, type):
        return to_json(obj.__json__())
    if is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_json(getattr(obj, f.name)) for f in fields(obj)}
    if isinstance(obj, Mapping):
        return {str(k): to_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_json(obj.tolist())
    if isinstance(obj, enum.Enum):
        return to_json(obj.value)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def stamped(obj: Any) -> Any:
    """obj (a result object: its JSON, to_json) with `schema_version` and the tool's version first (objects only)."""
    from . import __version__

    if not isinstance(obj, Mapping):
        obj = to_json(obj)
    if isinstance(obj, Mapping):
        return {"schema_version": SCHEMA_VERSION, "exo_opt_version": __version__, **obj}
    return obj


def dumps(obj: Any, indent: int | None = 2) -> str:
    """JSON text of to_json(obj); NaN/inf become null."""
    return json.dumps(to_json(obj), indent=indent, allow_nan=False)
