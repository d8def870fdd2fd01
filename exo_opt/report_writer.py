"""Write study reports atomically: README.md, results.json and figures under one folder.

A study builds everything in memory (markdown text, a JSON-able dict, matplotlib
figures), then `write_report` writes it to a temporary sibling folder and swaps it in,
so a failure never leaves a half-written report behind.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

# the one serialiser (exo_opt.serialize), under the names the report writers and tests use
from .serialize import SCHEMA_VERSION, stamped  # noqa: E402,F401
from .serialize import dumps as dumps_json  # noqa: E402
from .serialize import to_json as to_jsonable  # noqa: E402,F401


from .plots import PNG_COMPRESS_LEVEL, REPORT_DPI  # noqa: E402  (report figures: the dpi of their drawing and PNG)
from .report_blocks import fmt  # noqa: E402  (a table cell: the one cell format of every report, in report_blocks)


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence[Any]], digits: int = 3) -> str:
    """A GitHub markdown table; floats formatted with `fmt`."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(c, digits) for c in row) + " |")
    return "\n".join(lines)


def text_table(headers: Sequence[str], rows: Iterable[Sequence[Any]], digits: int = 3) -> str:
    """A plain aligned table for terminal output."""
    cells = [list(headers)] + [[fmt(c, digits) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    out = []
    for n, row in enumerate(cells):
        out.append("  ".join(c.ljust(w) if (i == 0 or n == 0) else c.rjust(w)
                             for i, (c, w) in enumerate(zip(row, widths))))
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


STAGING_PREFIX = ".tmp-"


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2 RENAME_EXCHANGE); False where the system lacks it."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):  # EINVAL / ENOSYS / EOPNOTSUPP: the file system cannot exchange
        return False
    raise OSError(err, os.strerror(err), str(b))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, owned by someone else
        return True
    return True


def clean_stale_staging(parent: Path, name: str) -> list[Path]:
    """Remove staging folders `.tmp-<name>-<pid>-*` left by killed runs (their process no longer exists)."""
    removed = []
    for path in Path(parent).glob(f"{STAGING_PREFIX}{name}-*"):
        parts = path.name[len(STAGING_PREFIX) + len(name) + 1:].split("-")
        if parts and parts[0].isdigit() and not _pid_alive(int(parts[0])):
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


def check_writable(out_dir: Path) -> Path:
    """Refuse, before any computing, a report folder whose parent cannot be created or written."""
    from .errors import ExoOptError

    from .files import resolve_path

    out_dir = resolve_path(out_dir, "--out")
    parent = out_dir.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ExoOptError(f"cannot create the reports folder {parent} ({exc.strerror}); give a writable --out") from None
    from .files import check_folder_writable

    check_folder_writable(parent, "--out")  # a file made and removed: os.access lies in /proc
    if out_dir.exists() and not out_dir.is_dir():
        raise ExoOptError(f"{out_dir} exists and is not a folder; give another --out")
    return out_dir


def write_report(
    out_dir: Path,
    readme: str,
    results: Mapping[str, Any],
    figures: Mapping[str, Any] | None = None,
    files: Mapping[str, str | bytes] | None = None,
) -> Path:
    """Write README.md, results.json, `<name>.png` figures and other `files` to out_dir, atomically.

    `figures` maps a file stem to a matplotlib Figure; each is closed after saving. `files` maps a
    plain file name (no folder) to its text or bytes, e.g. a playback page. Everything is
    written to a staging folder `.tmp-<name>-<pid>-<random>` beside out_dir, which then takes
    out_dir's place in one atomic exchange (renameat2 RENAME_EXCHANGE; two renames where the
    system lacks it), so a reader, a concurrent run or kill -9 at any point sees a complete old or
    new report, never a mix. Staging folders of killed runs are removed by the next run. Folders
    and files get the umask's modes. Stale files from an earlier run do not survive.
    """
    import matplotlib.pyplot as plt

    out_dir = check_writable(out_dir)
    clean_stale_staging(out_dir.parent, out_dir.name)
    tmp = out_dir.parent / f"{STAGING_PREFIX}{out_dir.name}-{os.getpid()}-{os.urandom(4).hex()}"
    try:
        tmp.mkdir()  # mode 0o777 & ~umask, unlike tempfile.mkdtemp's 0o700
        (tmp / "README.md").write_text(readme if readme.endswith("\n") else readme + "\n")
        (tmp / "results.json").write_text(dumps_json(stamped(results)) + "\n")
        for stem, fig in (figures or {}).items():
            save_png(fig, tmp / f"{stem}.png")
            plt.close(fig)
        for name, content in (files or {}).items():
            target = tmp / name
            if Path(name).name != name or target.exists():
                raise ValueError(f"report file {name!r}: give a new plain file name")
            target.write_bytes(content) if isinstance(content, bytes) else target.write_text(content)
        _swap_in(tmp, out_dir)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        for fig in (figures or {}).values():
            try:
                plt.close(fig)
            except Exception:  # not a Figure: nothing to close
                pass
        if isinstance(exc, OSError):  # disk full, folder gone read-only since check_writable: one line, old report kept
            from .errors import ExoOptError

            raise ExoOptError(f"cannot write the report {out_dir} ({exc.strerror or exc}); "
                              "the previous report (if any) is kept; give a writable --out") from None
        raise
    shutil.rmtree(tmp, ignore_errors=True)  # now holds the old report (or nothing)
    return out_dir


def save_png(fig, path: Path, dpi: float = REPORT_DPI) -> None:
    """fig as a PNG cropped to its tight bounding box (savefig's bbox_inches="tight"), drawn once - or not at all
    when the figure is unchanged since its last drawing at `dpi` (exo_opt.plots.current_drawing: check_figures
    draws the study figures at the report's dpi, REPORT_DPI).

    savefig with bbox_inches="tight" draws the figure twice (once to measure, once to save): about half of
    a report's writing time. Here the figure is drawn once at `dpi` (or its drawing reused), the pixels inside
    its tight bounding box are kept and the pad (savefig.pad_inches) is filled with the figure's face colour
    where it reaches past the figure, as savefig fills it: the same picture, up to sub-pixel placement. A figure
    with an artist past its edge (not in the drawing) is drawn by savefig with the box measured here, in one more
    drawing (its layout engine is then removed, the layout done), and its RGBA buffer taken from there; either
    image is encoded by encode_png. A see-through face, another canvas or anything else with a savefig method is
    saved by savefig as before.
    """
    import matplotlib as mpl
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure

    agg = isinstance(fig, Figure) and isinstance(fig.canvas, FigureCanvasAgg)
    face = agg and to_rgba(fig.get_facecolor() if mpl.rcParams["savefig.facecolor"] == "auto"
                           else mpl.rcParams["savefig.facecolor"])
    if not agg or face[3] != 1.0:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        return
    from .plots import cached_text_layout

    with cached_text_layout():  # the crop's tight box and savefig measure the texts the drawing laid out
        _save_agg_png(fig, path, dpi, face)


def _save_agg_png(fig, path: Path, dpi: float, face) -> None:
    """save_png of a Figure on an Agg canvas with an opaque face (its RGBA `face`)."""
    import matplotlib as mpl

    from .plots import _ticks_once, current_drawing, draw_figure

    original_dpi = fig.dpi
    fig.dpi = dpi
    try:
        if current_drawing(fig) is None:  # else the canvas holds the figure as it is, at dpi (check_figures drew it)
            draw_figure(fig)
        with _ticks_once():  # each axis's ticks computed once for the box (the figure is as drawn)
            tight = fig.get_tightbbox(fig.canvas.get_renderer())
        pixels = np.asarray(fig.canvas.buffer_rgba())
        height, width = pixels.shape[:2]
        inside = 0 <= tight.x0 * dpi and tight.x1 * dpi <= width and 0 <= tight.y0 * dpi and tight.y1 * dpi <= height
        if inside:
            box = tight.padded(mpl.rcParams["savefig.pad_inches"])
            x0, y1 = round(box.x0 * dpi), round(box.y1 * dpi)  # savefig's canvas: whole pixels of the box
            x1, y0 = x0 + int(box.width * dpi), y1 - int(box.height * dpi)
            out = np.empty((y1 - y0, x1 - x0, 4), np.uint8)
            out[...] = np.round(np.array(face) * 255).astype(np.uint8)
            cx0, cx1, cy0, cy1 = max(x0, 0), min(x1, width), max(y0, 0), min(y1, height)
            # rows: the buffer's first row is the figure's top
            out[y1 - cy1:y1 - cy0, cx0 - x0:cx1 - x0] = pixels[height - cy1:height - cy0, cx0:cx1]
            _write_png(path, out, dpi)
    finally:
        fig.dpi = original_dpi
    if not inside:  # savefig draws it again, once: the layout is done and the box is known
        with mpl.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)  # no engine at all: "none" leaves a placeholder, and savefig then runs a
            # measuring draw of its own before the drawing it saves (its layout_engine is not None); same bytes
        canvas = _RGBACapture()
        with _ticks_once():  # its one drawing, ticks computed once per axis; the canvas's RGBA buffer as savefig's
            # PNG would hold it (print_png and print_raw both draw the canvas, then hand on renderer.buffer_rgba())
            fig.savefig(canvas, format="rgba", dpi=dpi, bbox_inches=tight.padded(mpl.rcParams["savefig.pad_inches"]))
        _write_png(path, canvas.pixels, dpi)


class _RGBACapture:
    """A write-only file for savefig(format="rgba"): keeps the (height, width, 4) buffer it is handed."""

    pixels = None

    def write(self, data) -> None:
        self.pixels = np.array(data, np.uint8)  # the renderer's memoryview has the buffer's shape
        if self.pixels.ndim != 3 or self.pixels.shape[2] != 4:
            raise ValueError(f"savefig handed a buffer of shape {self.pixels.shape}, not (height, width, 4)")

    def seek(self, *args):  # (matplotlib takes an object with seek for a file)
        raise OSError("not seekable")


def encode_png(rgba: np.ndarray, dpi: float) -> bytes:
    """The PNG of an (height, width, 4) uint8 RGBA image as the reports store it: 8-bit RGBA, its dpi (pHYs) and
    matplotlib's Software text as matplotlib's savefig writes them (through Pillow), every row unfiltered and the
    whole deflated at zlib level PNG_COMPRESS_LEVEL (the PNG format itself: ISO/IEC 15948, written here by hand).

    Why not Pillow: its PNG encoder picks a filter per row by trying all five (no option to choose one), and that
    search is ~3/4 of its encoding time on the report figures (flat colours, where an unfiltered row deflates as
    well). Measured on the 41 study figures (104 MB of pixels, /tmp harness, CPU s, best of 3): Pillow level 2
    0.67 s, 4.62 MB; Pillow level 0 (no deflate at all) 0.50 s; unfiltered rows + zlib level 2 0.23 s, 4.62 MB;
    level 3 0.25 s, 4.50 MB; level 6 0.48 s, 3.76 MB. Decoded, the pixels, mode and dpi are Pillow's. Those sizes are
    the report figures'; a large, mostly empty image can come out larger than Pillow's (a 3926 x 3893 one: 4.46 MB
    against 3.21 MB, and one more copy of the image in memory while it is encoded)."""
    import struct
    import zlib

    import matplotlib as mpl

    rgba = np.asarray(rgba)
    if rgba.dtype != np.uint8 or rgba.ndim != 3 or rgba.shape[2] != 4 or 0 in rgba.shape:
        raise ValueError(f"an RGBA image is a non-empty (height, width, 4) uint8 array; got {rgba.dtype} {rgba.shape}")
    rgba = np.ascontiguousarray(rgba)
    height, width = rgba.shape[:2]
    rows = np.zeros((height, 4 * width + 1), np.uint8)  # each row: filter type 0 (None), then its bytes
    rows[:, 1:] = rgba.reshape(height, 4 * width)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    per_metre = int(dpi / 0.0254 + 0.5)  # Pillow's pHYs from dpi=(dpi, dpi)
    software = f"Matplotlib version{mpl.__version__}, https://matplotlib.org/".encode("latin-1")
    return b"".join((b"\x89PNG\r\n\x1a\n",
                     chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)),
                     chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
                     chunk(b"tEXt", b"Software\0" + software),
                     chunk(b"IDAT", zlib.compress(rows, PNG_COMPRESS_LEVEL)),
                     chunk(b"IEND", b"")))


def _write_png(path, rgba: np.ndarray, dpi: float) -> None:
    """encode_png of the image to `path` (a path or a binary file object)."""
    data = encode_png(rgba, dpi)
    if hasattr(path, "write"):
        path.write(data)
    else:
        Path(path).write_bytes(data)


def _swap_in(tmp: Path, out_dir: Path) -> None:
    """Put the complete folder `tmp` at `out_dir`; afterwards `tmp` holds the old report, if any."""
    for _ in range(100):
        if not out_dir.exists():
            try:
                tmp.rename(out_dir)
                tmp.mkdir()  # an empty stand-in, removed by the caller
                return
            except OSError:  # another run put a report there first: exchange with it
                pass
        if _exchange(tmp, out_dir):
            return
        if not out_dir.exists():
            continue
        # no atomic exchange on this system: two renames (a reader may briefly see no folder)
        old = out_dir.with_name(f"{STAGING_PREFIX}{out_dir.name}-{os.getpid()}-old-{os.urandom(4).hex()}")
        try:
            out_dir.rename(old)
        except FileNotFoundError:
            continue
        tmp.rename(out_dir)
        old.rename(tmp)
        return
    raise OSError(f"could not put the report in place at {out_dir}")
