"""Reading user files with one clear error per failure (missing, unreadable, malformed)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .errors import ExoOptError


class _JsonRefusal(ValueError):
    """A JSON document that parses but is not plain data: a key given twice, or NaN/Infinity."""


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise _JsonRefusal(f"key {dup[0]!r} is given twice; give each key once")
    return dict(pairs)


def _no_constants(name: str):
    raise _JsonRefusal(f"{name} is not a number JSON allows; give a finite number")


def read_json(path: Path, what: str) -> Any:
    """Parse a JSON file; ExoOptError naming `what` and the path if it is missing or malformed.

    Strict JSON: a key given twice in one object and the non-standard NaN / Infinity literals that
    Python's parser would accept are refused (they would otherwise pass silently as data).
    """
    path = Path(path)
    try:
        return json.loads(path.read_text(), object_pairs_hook=_no_duplicates, parse_constant=_no_constants)
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        raise ExoOptError(f"{what} {path} does not exist (or is a folder); give the path of a JSON file") from None
    except PermissionError:
        raise ExoOptError(f"{what} {path} cannot be read (permission denied)") from None
    except _JsonRefusal as exc:
        raise ExoOptError(f"{what} {path}: {exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise ExoOptError(f"{what} {path} is not valid JSON ({exc})") from None


def read_toml(path: Path, what: str, hint: str = "") -> dict:
    """Parse a TOML file; ExoOptError naming `what` and the path if it is missing or malformed."""
    import tomllib

    path = Path(path)
    if not path.is_file():
        raise ExoOptError(f"{what} {path} does not exist{'; ' + hint if hint else ''}")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ExoOptError(f"{what} {path}: not valid TOML ({exc}); fix the file syntax") from None


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v or v in (float("inf"), float("-inf")):
            raise ValueError(f"TOML value {v!r}: not finite")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }" if v else "{}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    import re

    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k, ensure_ascii=False)


def dumps_toml(doc: dict, header: str = "") -> str:
    """TOML text of a document of tables and arrays of tables (values: numbers, strings, lists, inline tables)."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    for name, value in doc.items():
        rows = value if isinstance(value, list) else [value]
        for row in rows:
            lines += ["", f"[[{name}]]" if isinstance(value, list) else f"[{name}]"]
            lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in row.items()]
    return "\n".join(lines).lstrip("\n") + "\n"


def check_output_path(path: Path, what: str) -> Path:
    """`path` as a Path whose folder exists and is writable; ExoOptError otherwise (call before computing)."""
    import os

    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ExoOptError(f"{what} {path} is a folder; give a file name")
    if not folder.is_dir():
        state = "is a file, not a folder" if folder.exists() else "does not exist; create it first"
        raise ExoOptError(f"{what} {path}: folder {folder} {state}")
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise ExoOptError(f"{what} {path} is not writable; choose another path")
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    """Write `text` to a temporary file beside `path`, then rename: readers never see half a file."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: Path, data: bytes) -> Path:
    """Write `data` to a temporary file beside `path`, then rename: readers never see half a file."""
    import os
    import tempfile

    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the permissions a plain open() would give
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
