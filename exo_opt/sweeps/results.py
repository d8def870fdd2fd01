"""Where a sweep's rows go: DIR/results.csv (appended as points finish, resumable) or memory.

results.csv columns: `point` (the point's number in the config's order), the parameters the
config sets, the task's result columns, `status` (ok | error) and `error` (the message). Rows
are appended and flushed as chunks finish, so a killed sweep keeps everything already written;
`--resume` keeps the finished rows (a half-written last line from a kill -9 is dropped) and
runs the rest. When every point is done the file is rewritten in point order (one atomic
rename), so the same config gives the same file whatever the workers, order or interruptions.
"""

from __future__ import annotations

import csv
import io
import math
import tomllib
from pathlib import Path
from typing import Any, Iterable

from ..errors import ExoOptError

STATUS = ("ok", "error")


def cell(value: Any) -> str:
    """One CSV cell: floats round-trip exactly (repr), booleans true/false, None empty."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    return str(value)


def parse_cell(text: str) -> Any:
    """The value of a cell as read back (numbers, booleans, strings; empty -> None)."""
    if text == "":
        return None
    if "." in text:  # int() refuses any text with a point: float or text, as below, without int's exception
        try:  # (most result cells: a 10,000-point sweep's read-back parses ~230,000 of them)
            return float(text)
        except ValueError:
            return text
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class MemorySink:
    """Rows kept in memory: {point: (status, results or message)}."""

    def __init__(self):
        self.rows: dict[int, tuple[str, Any]] = {}

    @property
    def done(self) -> set[int]:
        return set(self.rows)

    def write(self, rows: Iterable[tuple]) -> None:
        for pid, status, payload in rows:
            self.rows[pid] = (status, payload)

    def close(self, complete: bool) -> None:
        pass

    def release(self) -> None:
        pass

    def private_fds(self) -> tuple:
        return ()


class CsvSink:
    """DIR/results.csv and DIR/config.toml for one sweep plan (see the module docstring)."""

    def __init__(self, out_dir: Path, names: tuple[str, ...], columns: tuple[str, ...], points: list[dict],
                 config_text: str, resume: bool):
        self.dir = Path(out_dir)
        self.path = self.dir / "results.csv"
        self.names, self.columns, self.points = names, columns, points
        self.header = ["point", *names, *columns, "status", "error"]
        self.rows: dict[int, list[str]] = {}  # every row in the file (kept and written), for the final rewrite
        self.done: set[int] = set()
        self.errors = 0
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ExoOptError(f"--out {self.dir}: cannot create the folder ({exc.strerror}); give a writable folder") from None
        from ..files import FolderLock, check_folder_writable

        check_folder_writable(self.dir, "--out")  # a file made and removed there: os.access lies in /proc
        # one writer per folder, whatever the combination of fresh runs and --resume (released by release(),
        # or by the kernel when this process dies)
        self.lock = FolderLock(self.dir, "--out")
        try:
            self._open(config_text, resume)
        except BaseException:
            self.release()
            raise

    def _open(self, config_text: str, resume: bool) -> None:
        config_copy = self.dir / "config.toml"
        for f in (self.path, config_copy):
            if f.is_dir():
                raise ExoOptError(f"--out {self.dir}: {f.name} there is a folder, not a sweep's file; remove it or "
                                  "give another --out folder")
        if self.path.exists() and not resume:
            raise ExoOptError(f"{self.path} exists: give --resume to finish that sweep, or another --out folder")
        try:
            if resume and config_copy.exists() and _parsed(config_copy.read_text()) != _parsed(config_text):
                raise ExoOptError(f"--resume: {config_copy} is a different sweep's config; resume with that config or "
                                  "give another --out folder")
            kept = self._read_existing() if resume and self.path.exists() else {}
        except OSError as exc:
            raise ExoOptError(f"--resume: cannot read {exc.filename or self.path} ({exc.strerror or exc}); give "
                              "another --out folder") from None
        _atomic_write(config_copy, config_text)
        self._rewrite(kept)  # a clean file (no partial line, point order) before appending
        self.rows = kept
        self.file = open(self.path, "a", newline="", encoding="utf-8")
        self.writer = csv.writer(self.file, lineterminator="\n")

    def release(self) -> None:
        """Let another run write the folder (after close() and the summary)."""
        self.lock.release()

    def private_fds(self) -> tuple:
        """This writer's descriptors (the lock, results.csv): a forked pool worker closes its copies."""
        f = getattr(self, "file", None)
        return tuple(fd for fd in (self.lock.fd, None if f is None or f.closed else f.fileno()) if fd is not None)

    # ------------------------------------------------------------ resume
    def _read_existing(self) -> dict[int, list[str]]:
        text = self.path.read_text(encoding="utf-8", errors="replace")
        if text and "\n" not in text:  # this writer's header goes in whole (atomic rename): not a sweep's file
            raise ExoOptError(f"--resume: {self.path} is not a sweep's results.csv (no header line); give another "
                              "--out folder or remove the file")
        if text and not text.endswith("\n"):  # a kill -9 mid-row: drop the partial line
            text = text[: text.rfind("\n") + 1]
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            return {}
        if rows[0] != self.header:
            raise ExoOptError(f"--resume: {self.path} has columns {rows[0][:6]}... but this sweep writes "
                              f"{self.header[:6]}...; it is another sweep's results: give another --out folder")
        kept: dict[int, list[str]] = {}
        n = len(self.names)
        for row in rows[1:]:
            if len(row) != len(self.header) or not row[0].isdigit() or row[-2] not in STATUS:
                continue  # damaged row: the point runs again
            pid = int(row[0])
            if pid >= len(self.points):
                continue
            expected = [cell(self.points[pid].get(k)) for k in self.names]
            if row[1:1 + n] != expected:
                raise ExoOptError(f"--resume: {self.path} row of point {pid} has parameters {row[1:1 + n]} but the "
                                  f"config gives {expected}: it is another sweep's results; give another --out folder")
            kept[pid] = row
        self.done = set(kept)
        self.errors = sum(1 for r in kept.values() if r[-2] == "error")
        return kept

    def _rewrite(self, rows: dict[int, list[str]]) -> None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.header)
        for pid in sorted(rows):
            w.writerow(rows[pid])
        _atomic_write(self.path, buf.getvalue())

    # ------------------------------------------------------------ writing
    def row(self, pid: int, status: str, payload: Any) -> list[str]:
        """A CSV row; payload: the result cells (run_chunk formats them) or the error message."""
        params = [cell(self.points[pid].get(k)) for k in self.names]
        if status == "ok":
            return [str(pid), *params, *payload, "ok", ""]
        return [str(pid), *params, *([""] * len(self.columns)), "error", str(payload)]

    def write(self, rows: Iterable[tuple]) -> None:
        for pid, status, payload in rows:
            if pid in self.done:
                continue
            row = self.rows[pid] = self.row(pid, status, payload)
            self.writer.writerow(row)
            self.done.add(pid)
            self.errors += status == "error"
        self.file.flush()

    def close(self, complete: bool) -> None:
        """Close; when every point is done, rewrite the file in point order (atomic) from the rows it holds (kept
        in memory as written: the same cells as reading the file back, without parsing it again)."""
        self.file.close()
        if complete:
            self._rewrite(self.rows)

    def results(self) -> list[dict]:
        """The rows as dicts (values parsed), in point order: load_results of the file, from the rows in memory."""
        return [{k: (v if k == "error" else parse_cell(v)) for k, v in zip(self.header, self.rows[pid])}
                for pid in sorted(self.rows)]


def load_results(path: str | Path) -> list[dict]:
    """A results.csv as a list of dicts in point order (numbers parsed, error messages kept as text)."""
    rows = list(csv.DictReader(io.StringIO(Path(path).read_text(encoding="utf-8"))))
    out = [{k: (v if k == "error" else parse_cell(v)) for k, v in r.items()} for r in rows]
    return sorted(out, key=lambda r: r["point"])


def _parsed(text: str):
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError):
        return None


def _atomic_write(path: Path, text: str) -> None:
    from ..files import write_text_atomic

    write_text_atomic(path, text)
