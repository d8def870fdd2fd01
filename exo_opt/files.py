"""User files: reading them with one clear error per failure (a folder, missing, unreadable, malformed), and
writing outputs: paths really tried before computing, every file written atomically, all of a command or none."""

from __future__ import annotations

import contextvars
import errno
import json
from pathlib import Path
from typing import Any

from .errors import ExoOptError

# read_toml records here (str(path) -> blake2b of the bytes it parsed) while a caller has set a dict
READ_DIGESTS: contextvars.ContextVar[dict | None] = contextvars.ContextVar("READ_DIGESTS", default=None)


class _JsonRefusal(ValueError):
    """A JSON document that parses but is not plain data: a key given twice, or NaN/Infinity."""


def _no_duplicates(pairs):
    seen: set = set()
    dup = sorted({k for k, _ in pairs if k in seen or seen.add(k)})  # one pass (a count per key is quadratic)
    if dup:
        raise _JsonRefusal(f"key {dup[0]!r} is given twice; give each key once")
    return dict(pairs)


def _no_constants(name: str):
    raise _JsonRefusal(f"{name} is not a number JSON allows; give a finite number")


def resolve_path(path, what: str) -> Path:
    """`path` made absolute with its links followed (Path.resolve); a symlink loop is an ExoOptError naming
    `what` (Python 3.11's resolve raises RuntimeError for it, later ones OSError ELOOP)."""
    try:
        return Path(path).resolve()
    except (RuntimeError, OSError) as exc:
        if isinstance(exc, OSError) and exc.errno != errno.ELOOP:
            raise
        raise ExoOptError(f"{what} {path} is a symlink loop (a link that leads back to itself); give the path of "
                          "a real file or folder") from None


def _not_a_file(path: Path) -> str:
    """Why `path` (not a folder, not a regular file) is no input file: a symlink loop, a device, or missing."""
    import os
    import stat

    try:
        st = os.stat(path)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "is a symlink loop (a link that leads back to itself)"
        if os.path.lexists(path):
            return "is a broken link (its target does not exist)"
        return "does not exist"
    kind = "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else \
        "a pipe" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file"
    return f"is {kind}, not a file"


MAX_NUMBER_DIGITS = 309  # the float range ends at 1.8e308: a longer integer is no physical number here


def _finite_int(text: str) -> int:
    """A JSON integer that converts to a float (a 400-digit one would raise OverflowError downstream)."""
    if len(text.lstrip("-")) > MAX_NUMBER_DIGITS:
        raise _JsonRefusal(f"an integer of {len(text.lstrip('-'))} digits is out of any plausible range; give a "
                           "finite number")
    return int(text)


def _finite_float(text: str) -> float:
    """A JSON number that is finite as a float (1e400 would silently become infinity)."""
    x = float(text)
    if x != x or x in (float("inf"), float("-inf")):
        raise _JsonRefusal(f"{text} is out of the range of a number (above 1.8e308); give a finite number")
    return x


def check_input_file(path: Path, what: str, hint: str = "") -> Path:
    """`path` as a Path naming an existing file; ExoOptError saying it is a folder, a symlink loop, a device or
    missing otherwise."""
    path = Path(path)
    if path.is_dir():
        raise ExoOptError(f"{what} {path} is a folder; give a file{f' ({hint})' if hint else ''}")
    if not path.is_file():
        raise ExoOptError(f"{what} {path} {_not_a_file(path)}{'; ' + hint if hint else ''}")
    return path


def read_bytes(path: Path, what: str, hint: str = "") -> bytes:
    """The bytes of a user's input file; ExoOptError naming `what` and the path if it is a folder, missing or unreadable."""
    path = check_input_file(path, what, hint)
    try:
        return path.read_bytes()
    except PermissionError:
        raise ExoOptError(f"{what} {path} cannot be read (permission denied)") from None
    except OSError as exc:  # vanished since the check, a device that refuses reads, ...
        raise ExoOptError(f"{what} {path} cannot be read ({exc.strerror or exc}){'; ' + hint if hint else ''}") from None


def read_json(path: Path, what: str, hint: str = "give the path of a JSON file") -> Any:
    """Parse a JSON file; ExoOptError naming `what` and the path if it is a folder, missing or malformed.

    Strict JSON: a key given twice in one object and the non-standard NaN / Infinity literals that
    Python's parser would accept are refused (they would otherwise pass silently as data).
    """
    path = Path(path)
    data = read_bytes(path, what, hint)
    try:
        return json.loads(data.decode("utf-8-sig"), object_pairs_hook=_no_duplicates, parse_constant=_no_constants,
                          parse_int=_finite_int, parse_float=_finite_float)
    except _JsonRefusal as exc:
        raise ExoOptError(f"{what} {path}: {exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise ExoOptError(f"{what} {path} is not valid JSON ({exc})") from None


def read_toml(path: Path, what: str, hint: str = "give the path of a TOML file") -> dict:
    """Parse a TOML file; ExoOptError naming `what` and the path if it is a folder, missing or malformed."""
    import tomllib

    path = Path(path)
    data = read_bytes(path, what, hint)
    read = READ_DIGESTS.get()
    if read is not None:  # a caller memoising what it parses (load_catalog): the digest of the bytes parsed
        import hashlib

        read[str(path)] = hashlib.blake2b(data, digest_size=16).digest()
    try:
        doc = tomllib.loads(data.decode("utf-8-sig"))  # -sig: a byte-order mark (Windows editors) is not syntax
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ExoOptError(f"{what} {path}: not valid TOML ({exc}); fix the file syntax") from None
    except RecursionError:  # tomllib's parser recurses per nesting level: thousands of [[[... exhaust the stack
        raise ExoOptError(f"{what} {path}: nested too deeply to parse (arrays or tables inside each other "
                          "thousands of levels deep); fix the file") from None
    return check_toml_numbers(doc, f"{what} {path}")


def check_toml_numbers(doc: Any, where: str, key: str = "") -> Any:
    """`doc` (a parsed TOML document) unchanged, or ExoOptError naming the key of an integer too long for a
    float (TOML has no bound on integers; a 400-digit one would raise OverflowError wherever it is used)."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            check_toml_numbers(v, where, f"{key}.{k}" if key else str(k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            check_toml_numbers(v, where, f"{key}[{i}]")
    elif isinstance(doc, int) and not isinstance(doc, bool) and doc.bit_length() > 1024:  # beyond float's range
        raise ExoOptError(f"{where}: {key}: an integer of {len(str(abs(doc)))} digits is out of any plausible range; "
                          "give a finite number")
    return doc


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


def check_output_path(path: Path, what: str, suffixes: tuple[str, ...] = ()) -> Path:
    """`path` as a Path a file can really be written to; ExoOptError otherwise (call before computing).

    The folder must exist and take a new file: one is created and removed there (os.access says
    yes for root in /proc and /sys, where no file can be made). `suffixes` (e.g. (".csv",)): the
    name must end in one of them (case-insensitive), so a typo cannot overwrite README.md.
    """
    import os

    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ExoOptError(f"{what} {path} is a folder; give a file name")
    if suffixes and path.suffix.lower() not in suffixes:
        raise ExoOptError(f"{what} {path}: give a file name ending in {', '.join(suffixes)}")
    if not folder.is_dir():
        state = "is a file, not a folder" if folder.exists() else "does not exist; create it first"
        raise ExoOptError(f"{what} {path}: folder {folder} {state}")
    if path.exists() and not os.access(path, os.W_OK):
        raise ExoOptError(f"{what} {path} is not writable; choose another path")
    check_folder_writable(folder, f"{what} {path}")
    return path


def check_folder_writable(folder: Path, what: str) -> Path:
    """Create and remove a temporary file in `folder`; ExoOptError naming `what` if that fails."""
    import os
    import tempfile

    folder = Path(folder)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".exo-opt-check-", suffix=".tmp")
    except OSError as exc:
        raise ExoOptError(f"{what}: cannot create a file in folder {folder} ({exc.strerror or exc}); "
                          "choose another path") from None
    os.close(fd)
    Path(tmp).unlink(missing_ok=True)
    return folder


def write_text_atomic(path: Path, text: str) -> Path:
    """Write `text` to a temporary file beside `path`, then rename: readers never see half a file."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: Path, data: bytes) -> Path:
    """Write `data` to a temporary file beside `path`, then rename: readers never see half a file."""
    return write_files_atomic([(path, data)])[0]


def write_files_atomic(files) -> list[Path]:
    """Write every (path, bytes) of `files`, all or none: each goes to a temporary file beside its path
    first, and only when all are staged does each take its path's place (one rename each).

    A failure to write (disk full, a folder gone read-only since the check) removes every temporary
    file and raises ExoOptError naming the path, so one command's outputs are never half written.
    """
    import os

    staged: list[tuple[str, Path]] = []
    done: list[str] = []
    path = None
    try:
        for path, data in files:
            path = Path(path)
            staged.append((_stage(path, data), path))
        for tmp, path in staged:
            os.replace(tmp, path)
            done.append(str(path))
    except OSError as exc:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        kept = f"only {', '.join(done)} written" if done else "nothing written"
        raise ExoOptError(f"cannot write {path} ({exc.strerror or exc}); {kept}; choose another path") from None
    except BaseException:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        raise
    return [p for _, p in staged]


def _stage(path: Path, data: bytes) -> str:
    """A temporary file beside `path` holding `data` (the permissions a plain open() would give); its name."""
    import os
    import tempfile

    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp


LOCK_NAME = ".exo-opt.lock"


class FolderLock:
    """An exclusive lock on an output folder (fcntl.flock on FOLDER/`name`), held until release() or the
    process ends: the kernel drops a flock when its holder dies (kill -9 included), so no stale lock is ever
    left to clean. The lock file holds the holder's pid for the refusal message; it stays (empty of meaning
    once unlocked)."""

    def __init__(self, folder: Path, what: str, name: str = LOCK_NAME):
        import fcntl
        import os

        self.path = Path(folder) / name
        try:
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise ExoOptError(f"{what} {folder}: cannot create the lock file {self.path.name} there "
                              f"({exc.strerror or exc}); give a writable folder") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # BlockingIOError: another process holds it
            try:
                holder = os.pread(self.fd, 32, 0).decode("ascii", "replace").strip()
            except OSError:
                holder = ""
            os.close(self.fd)
            who = f" (pid {holder})" if holder.isdigit() else ""
            raise ExoOptError(f"{what} {folder} is being written by another exo-opt run{who}; wait for it to end "
                              "or give another folder") from None
        try:
            os.ftruncate(self.fd, 0)
            os.pwrite(self.fd, f"{os.getpid()}\n".encode(), 0)
        except OSError:  # a full disk: the lock holds all the same, only the pid in the message is missing
            pass

    def release(self) -> None:
        import os

        if self.fd is not None:
            os.close(self.fd)  # closing the descriptor drops the flock
            self.fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
        return False
