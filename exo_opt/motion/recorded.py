"""Recorded joint trajectories (motion capture, OpenSim inverse kinematics) as motions of a design.

Formats
- OpenSim .mot / .sto: header lines up to `endheader` (`inDegrees=yes|no` required for angles; `nRows`,
  `nColumns` checked when given), then one line of column labels (tab- or space-separated, the first
  `time`) and one row of numbers per sample. Written by `write_mot` in the same layout OpenSim's
  inverse kinematics writes.
- CSV: a header row whose columns carry their unit, `time (s)` (or `[s]`, or ms) and `angle (deg)` /
  `(rad)`; one row per sample.

What is done to the recording (the JSON of every command states it, `Recording.describe`)
1. Check: every number finite (NaN refused naming file, line and column), time strictly increasing (a
   repeated or decreasing time refused naming the line), no step longer than MAX_GAP_S (lost markers),
   the columns the design names present, every angle within the model's joint limits.
2. Convert: q_model = scale · q_file + offset_deg (per joint; model conventions differ from OpenSim's),
   to rad; crop to time_range_s; the time origin moved to the first sample kept.
3. Resample to uniform steps at the file's median rate (cubic interpolation) when the steps are not
   uniform (to 1e-6 relative), since the filter needs uniform samples.
4. Low-pass filter: a 2nd-order Butterworth run forward and backward (scipy.signal.butter + filtfilt,
   their operations written out in `low_pass` to spare the import, bit for bit; zero lag, 4th order in
   effect), its cut-off corrected by 1/0.802 so the two passes together are -3 dB at `filter_hz` — the
   procedure of D. A. Winter, Biomechanics and Motor Control of Human Movement, 4th ed. (Wiley 2009),
   ch. 3 (§3.4.4), whose convention for joint kinematics is a cut-off of about 6 Hz (DEFAULT_FILTER_HZ).
5. Derivatives: a quintic interpolating spline through the filtered samples (scipy
   make_interp_spline, k = 5: q, q̇, q̈ and jerk continuous), which the timing law samples at the
   requested output samples and the verification evaluates between them.
6. Limits: velocity, acceleration and jerk at every filtered sample against the design's limits,
   refused naming the file, line and column, or — when the motion asks `retime = true` — the whole
   recording slowed by the least uniform time scale c >= 1 that meets them (v/c, a/c², jerk/c³).
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import ExoOptError

DEFAULT_FILTER_HZ = 6.0  # Winter (2009) ch. 3: joint-angle kinematics low-passed at ~6 Hz
WINTER_CORRECTION = 0.802  # cut-off of one pass / cut-off of the forward-backward pair, 2nd-order Butterworth
FILTER_ORDER = 2  # per pass (two passes: 4th order, zero lag)
MAX_GAP_S = 0.1  # a time step longer than this is lost markers, not a sampling interval (12 frames at 120 Hz)
MIN_RATE_PER_CUTOFF = 4.0  # the sampling rate must be at least this many times the cut-off (Nyquist with margin)
MIN_ROWS = 10  # rows needed for filtfilt's padding (3·(order + 1)) and a spline
MAX_ROWS = 2_000_000
UNIFORM_RTOL = 1e-4  # steps this close are one rate (times printed to 8 decimals jitter ~1e-6)
MIN_FILTER_HZ, MAX_FILTER_HZ = 0.1, 1000.0

_UNIT = re.compile(r"^(.*?)\s*[\(\[]\s*([A-Za-z/]+)\s*[\)\]]\s*$")


@dataclass(frozen=True)
class Table:
    """The numbers of a recording file: column names, per-column unit ('s', 'deg', 'rad' or '' for unknown), data
    (rows, columns) and the file line number of each row (for messages)."""

    path: Path
    names: tuple[str, ...]
    units: tuple[str, ...]
    data: np.ndarray
    lines: np.ndarray
    format: str


@dataclass(frozen=True)
class Recording:
    """A checked, converted, filtered recording of some joints: uniform times t (M,) from 0 s, q (M, k) rad of
    `joints`, the file line nearest each sample, and the facts the reports state."""

    path: Path
    joints: tuple[str, ...]
    columns: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    lines: np.ndarray
    filter_hz: float
    rate_hz: float
    rows_used: int
    time_range_s: tuple[float, float]
    retime: bool = False
    resampled: bool = False
    offsets_deg: Mapping[str, float] = field(default_factory=dict)
    scales: Mapping[str, float] = field(default_factory=dict)

    def describe(self) -> dict:
        """What was done to the file, for the JSON and reports."""
        from ..paths import repo_relative

        return {"file": repo_relative(self.path), "columns": dict(zip(self.joints, self.columns)),
                "rows_used": self.rows_used, "rate_hz": self.rate_hz, "time_range_s": list(self.time_range_s),
                "resampled_uniform": self.resampled,
                "filter": (f"Butterworth low-pass, order {FILTER_ORDER} run forward and backward (scipy.signal.butter + "
                           f"filtfilt, zero lag), -3 dB at {self.filter_hz:g} Hz (one pass's cut-off "
                           f"{self.filter_hz / WINTER_CORRECTION:.4g} Hz, Winter 2009 §3.4.4)"),
                "filter_hz": self.filter_hz,
                "derivatives": "quintic interpolating spline through the filtered samples (scipy make_interp_spline k=5)",
                "conversion": "q_model = scale * q_file + offset_deg",
                "offset_deg": dict(self.offsets_deg), "scale": dict(self.scales), "retime": self.retime}


# ---------------------------------------------------------------- reading


def _fail(path, where: str, message: str):
    raise ExoOptError(f"recording {path}: {where}: {message}")


def read_table(path: str | Path) -> Table:
    """The file's columns and rows (OpenSim .mot/.sto, or CSV by suffix .csv), every cell a finite number."""
    from ..files import read_bytes

    path = Path(path)
    raw = read_bytes(path, "recording", "give an OpenSim .mot/.sto or a .csv file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        _fail(path, "encoding", "is not UTF-8 text")
    suffix = path.suffix.lower()
    if suffix in (".mot", ".sto"):
        return _read_opensim(path, text)
    if suffix == ".csv":
        return _read_csv(path, text)
    _fail(path, "format", f"unknown suffix {path.suffix!r}: give an OpenSim .mot / .sto file or a .csv file")


def _numbers(path, rows, first_line: int, names, fmt: str) -> Table:
    data, lines = [], []
    for k, (line_no, cells) in enumerate(rows):
        if len(cells) != len(names):
            _fail(path, f"line {line_no}", f"has {len(cells)} values for {len(names)} columns")
        vals = []
        for c, cell in enumerate(cells):
            try:
                x = float(cell)
            except ValueError:
                _fail(path, f"line {line_no}, column {names[c]}", f"{cell.strip()!r} is not a number")
            if not math.isfinite(x):
                _fail(path, f"line {line_no}, column {names[c]}", f"{cell.strip()} is not a finite number (a gap in "
                                                                  "the recording: fill it or crop with time_range_s)")
            vals.append(x)
        data.append(vals)
        lines.append(line_no)
        if len(data) > MAX_ROWS:
            _fail(path, "rows", f"more than {MAX_ROWS:,} rows")
    if len(data) < MIN_ROWS:
        _fail(path, "rows", f"{len(data)} rows of numbers; a recording needs at least {MIN_ROWS}")
    return Table(path, tuple(names), (), np.array(data, float), np.array(lines), fmt)


def _read_opensim(path: Path, text: str) -> Table:
    lines = text.splitlines()
    header = {}
    end = None
    for i, line in enumerate(lines):
        if line.strip().lower() == "endheader":
            end = i
            break
        if "=" in line:
            key, _, value = line.partition("=")
            header[key.strip().lower()] = value.strip()
    if end is None:
        _fail(path, "header", "no 'endheader' line: an OpenSim .mot/.sto file starts with a header ending in "
                              "'endheader'")
    deg = header.get("indegrees", "").lower()
    if deg not in ("yes", "no"):
        _fail(path, "header", "states no 'inDegrees=yes' or 'inDegrees=no': the angles' unit is unknown")
    body = [(k + 1, ln) for k, ln in enumerate(lines) if k > end and ln.strip()]
    if not body:
        _fail(path, "columns", "no column labels after 'endheader'")
    label_line, label_text = body[0]
    names = label_text.split("\t") if "\t" in label_text else label_text.split()
    names = [n.strip() for n in names]
    _unique(path, names, f"line {label_line}")
    rows = [(no, (ln.split("\t") if "\t" in ln else ln.split())) for no, ln in body[1:]]
    table = _numbers(path, rows, label_line + 1, names, "OpenSim")
    for key, count in (("nrows", len(table.data)), ("ncolumns", len(names))):
        if key in header:
            try:
                given = int(header[key])
            except ValueError:
                _fail(path, "header", f"{key} = {header[key]!r} is not a whole number")
            if given != count:
                _fail(path, "header", f"{'nRows' if key == 'nrows' else 'nColumns'}={given} but the file has {count} "
                                      f"{'rows' if key == 'nrows' else 'columns'} (truncated or edited?)")
    unit = "deg" if deg == "yes" else "rad"
    units = tuple("s" if n.lower() == "time" else unit for n in names)
    return Table(path, table.names, units, table.data, table.lines, "OpenSim")


def _read_csv(path: Path, text: str) -> Table:
    reader = list(csv.reader(io.StringIO(text)))
    rows = [(k + 1, r) for k, r in enumerate(reader) if any(c.strip() for c in r)]
    if not rows:
        _fail(path, "header", "is empty")
    head_line, head = rows[0]
    names, units = [], []
    for cell in head:
        m = _UNIT.match(cell.strip())
        if m is None:
            names.append(cell.strip())
            units.append("")
            continue
        name, unit = m.group(1).strip(), m.group(2).lower()
        if unit not in ("s", "ms", "deg", "rad"):
            _fail(path, f"line {head_line}, column {name}", f"unit {m.group(2)!r}: give s or ms for time, deg or rad "
                                                           "for angles")
        names.append(name)
        units.append(unit)
    _unique(path, names, f"line {head_line}")
    table = _numbers(path, rows[1:], head_line + 1, names, "CSV")
    data = table.data
    units = list(units)
    for c, u in enumerate(units):
        if u == "ms":
            data[:, c] /= 1e3
            units[c] = "s"
    return Table(path, table.names, tuple(units), data, table.lines, "CSV")


def _unique(path, names, where):
    seen = set()
    for n in names:
        if not n:
            _fail(path, where, "a column has no label")
        if n in seen:
            _fail(path, where, f"column {n!r} appears twice")
        seen.add(n)


# ---------------------------------------------------------------- checking and processing


def load_recording(path, columns: Mapping[str, str], lower: Mapping[str, float], upper: Mapping[str, float],
                   offsets_deg: Mapping[str, float] | None = None, scales: Mapping[str, float] | None = None,
                   time_range_s=None, filter_hz: float = DEFAULT_FILTER_HZ, retime: bool = False) -> Recording:
    """Read, check, convert, crop and filter a recording (module docstring, steps 1-4).

    columns: {joint: file column}; lower/upper: {joint: rad}, the model's limits; offsets_deg, scales: per joint;
    time_range_s: (t0, t1) s in the file's time, or None (all of it); filter_hz: the -3 dB cut-off.
    """
    from scipy.interpolate import make_interp_spline

    table = read_table(path)
    path = table.path
    names = list(table.names)
    low = [n.lower() for n in names]
    if "time" not in low:
        _fail(path, "columns", f"no 'time' column; columns: {', '.join(names)}")
    tc = low.index("time")
    if table.units and table.units[tc] not in ("s",):
        _fail(path, "column time", "needs its unit in the header: 'time (s)' or 'time (ms)'")
    t = table.data[:, tc].copy()
    lines = table.lines
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        what = "repeats" if steps[k] == 0 else "goes back from"
        _fail(path, f"line {lines[k + 1]}, column time", f"the time {t[k + 1]:g} s {what} {t[k]:g} s (line "
                                                         f"{lines[k]}); times must increase strictly")
    if np.any(steps > MAX_GAP_S):
        k = int(np.flatnonzero(steps > MAX_GAP_S)[0])
        _fail(path, f"line {lines[k + 1]}, column time", f"a gap of {steps[k]:.4g} s after {t[k]:g} s is longer than "
                                                         f"{MAX_GAP_S:g} s (lost frames): fill it or crop with "
                                                         "time_range_s")
    if not (isinstance(filter_hz, (int, float)) and not isinstance(filter_hz, bool) and math.isfinite(filter_hz)
            and MIN_FILTER_HZ <= filter_hz <= MAX_FILTER_HZ):
        _fail(path, "filter_hz", f"{filter_hz!r}: give a cut-off in [{MIN_FILTER_HZ:g}, {MAX_FILTER_HZ:g}] Hz")
    if time_range_s is not None:
        t0, t1 = (float(x) for x in time_range_s)
        if not (t[0] - 1e-9 <= t0 < t1 <= t[-1] + 1e-9):
            _fail(path, "time_range_s", f"[{t0:g}, {t1:g}] s is not an interval inside the file's time "
                                        f"[{t[0]:g}, {t[-1]:g}] s")
        keep = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        if keep.sum() < MIN_ROWS:
            _fail(path, "time_range_s", f"keeps {int(keep.sum())} rows; a recording needs at least {MIN_ROWS}")
    else:
        keep = np.ones(len(t), bool)
    offsets_deg, scales = dict(offsets_deg or {}), dict(scales or {})
    q_cols, used_cols, joints = [], [], []
    for joint, col in columns.items():
        if col not in names:
            _fail(path, f"column {col!r}", f"not in the file (for joint {joint}); its columns: {', '.join(names)}")
        c = names.index(col)
        unit = table.units[c] if table.units else ""
        if unit not in ("deg", "rad"):
            _fail(path, f"column {col}", f"needs its unit in the header: '{col} (deg)' or '{col} (rad)'")
        x = table.data[:, c] * (1.0 if unit == "deg" else 180.0 / np.pi)
        x = scales.get(joint, 1.0) * x + offsets_deg.get(joint, 0.0)
        rad = np.radians(x)
        lo, hi = lower[joint], upper[joint]
        bad = keep & ((rad < lo - 1e-9) | (rad > hi + 1e-9))
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            _fail(path, f"line {lines[k]}, column {col}", f"{joint} = {x[k]:.4g} deg (after scale and offset) is outside "
                                                          f"the joint's limits [{np.degrees(lo):.4g}, {np.degrees(hi):.4g}]"
                                                          " deg in the model; check offset_deg / scale or the column")
        q_cols.append(rad[keep])
        used_cols.append(col)
        joints.append(joint)
    if not joints:
        _fail(path, "columns", "names no joint: give columns = { joint = \"column\" }")
    t_raw, q_raw, lines_raw = t[keep], np.column_stack(q_cols), lines[keep]
    dt = float(np.median(np.diff(t_raw)))
    rate = 1.0 / dt
    if rate < MIN_RATE_PER_CUTOFF * filter_hz * (1 - 1e-9):  # 1/median(dt) of 100 Hz rows is 99.999... Hz
        _fail(path, "filter_hz", f"{filter_hz:g} Hz is too high for {rate:.4g} Hz sampling (at most "
                                 f"{rate / MIN_RATE_PER_CUTOFF:.4g} Hz)")
    resampled = not np.allclose(np.diff(t_raw), dt, rtol=UNIFORM_RTOL, atol=0.0)
    if resampled:
        m = int(round((t_raw[-1] - t_raw[0]) / dt)) + 1
        tu = np.linspace(t_raw[0], t_raw[-1], m)
        qu = make_interp_spline(t_raw, q_raw, k=3)(tu)
        lu = lines_raw[np.clip(np.searchsorted(t_raw, tu), 0, len(t_raw) - 1)]
    else:
        tu, qu, lu = t_raw, q_raw, lines_raw
    wn = (filter_hz / WINTER_CORRECTION) / (0.5 * rate)
    if not wn < 1.0:
        _fail(path, "filter_hz", f"{filter_hz:g} Hz is above the Nyquist frequency of {rate:.4g} Hz sampling")
    qf = low_pass(qu, wn)
    return Recording(path, tuple(joints), tuple(used_cols), tu - tu[0], qf, lu, float(filter_hz), float(rate),
                     int(keep.sum()), (float(t_raw[0]), float(t_raw[-1])), bool(retime), bool(resampled),
                     {j: offsets_deg.get(j, 0.0) for j in joints}, {j: scales.get(j, 1.0) for j in joints})


# ---------------------------------------------------------------- the filter

# up to this many values (rows x columns) the filter runs written out (~0.6 µs a value: 0.3 s here, below the import
# of scipy.signal it spares); a larger recording uses scipy.signal's own
HAND_FILTER_VALUES = 500_000


def low_pass(q: np.ndarray, wn: float, order: int = FILTER_ORDER) -> np.ndarray:
    """scipy.signal.filtfilt(*scipy.signal.butter(order, wn), q, axis=0): the Butterworth low-pass (wn: cut-off /
    Nyquist, in (0, 1)) run forward and backward along the rows of q (samples, columns), odd padding of
    3·(order + 1) rows.

    Written out (_butter_lowpass, _filtfilt) for recordings of up to HAND_FILTER_VALUES values: importing
    scipy.signal costs ~0.4 s CPU per process (it imports scipy.stats), the generated drinking recording of the timing
    study (421 rows x 3) filters in ~1 ms; the same operations in the same order, so the same bits
    (tests/test_recorded.py holds both to scipy.signal's, bit for bit). A larger recording (the loop runs in Python)
    uses scipy.signal itself."""
    q = np.asarray(q, dtype=float)
    if q.size > HAND_FILTER_VALUES:
        from scipy.signal import butter, filtfilt

        b, a = butter(order, wn)
        return filtfilt(b, a, q, axis=0)
    b, a = _butter_lowpass(order, wn)
    return _filtfilt(b, a, q)


def _butter_lowpass(order: int, wn: float) -> tuple[np.ndarray, np.ndarray]:
    """scipy.signal.butter(order, wn) (digital low-pass, (b, a)), step by step as scipy 1.17 does it: the analog
    prototype's poles (buttap), moved to the pre-warped cut-off (lp2lp_zpk), the bilinear transform at fs = 2
    (bilinear_zpk: zeros at -1) and the polynomials (zpk2tf; numpy's poly makes a conjugate pair's product real)."""
    m = np.arange(-order + 1, order, 2, dtype=np.float64)
    p = -np.exp(1j * np.pi * m / (2 * order))  # buttap (no zeros, gain 1)
    fs = 2.0
    warped = 2 * fs * np.tan(np.pi * np.float64(wn) / fs)
    p, k = warped * p, 1.0 * warped ** order  # lp2lp_zpk: relative degree = order
    fs2 = 2.0 * fs
    p_z = (fs2 + p) / (fs2 - p)
    k_z = k * np.real(np.prod(fs2 - np.zeros(0)) / np.prod(fs2 - p))
    return k_z * np.poly(-np.ones(order)), np.poly(p_z)


def _filtfilt(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """scipy.signal.filtfilt(b, a, x, axis=0) (method "pad", odd padding of 3·max(len(a), len(b)) rows), a[0] = 1:
    the forward pass from the step response's steady state (lfilter_zi) times the first row, the backward pass
    likewise from the last row of the forward pass; each pass scipy's lfilter (direct form II transposed)."""
    edge = 3 * max(len(a), len(b))
    if x.shape[0] <= edge:
        raise ValueError(f"The length of the input vector x must be greater than padlen, which is {edge}.")
    ext = np.concatenate([2 * x[:1] - x[edge:0:-1], x, 2 * x[-1:] - x[-2:-(edge + 2):-1]], axis=0)
    n = len(a)
    companion = np.zeros((n - 1, n - 1))  # scipy.linalg.companion(a): first row -a[1:] / a[0], ones below
    companion[0] = -a[1:] / a[0]
    companion[np.arange(1, n - 1), np.arange(n - 2)] = 1.0
    zi = np.linalg.solve(np.eye(n - 1) - companion.T, b[1:] - a[1:] * b[0])  # lfilter_zi
    y = _lfilter(b, a, ext, [z * ext[0] for z in zi])
    y = _lfilter(b, a, y[::-1], [z * y[-1] for z in zi])
    return y[::-1][edge:-edge]


def _lfilter(b: np.ndarray, a: np.ndarray, x: np.ndarray, z: list) -> np.ndarray:
    """scipy.signal.lfilter(b, a, x, axis=0, zi) for a[0] = 1, column by column on Python floats (IEEE doubles, as
    numpy's): its C loop, y = z0 + b0·x, z_i = z_(i+1) + x·b_(i+1) - y·a_(i+1), the last z = x·b_last - y·a_last;
    z: the initial state, one (columns,) array per delay. The filtered rows."""
    bl, al, nb = b.tolist(), a.tolist(), len(b)
    out = np.empty_like(x)
    for col in range(x.shape[1]):
        zc = [float(zk[col]) for zk in z]
        ys = []
        for xn in x[:, col].tolist():
            yn = zc[0] + bl[0] * xn
            for i in range(nb - 2):
                zc[i] = zc[i + 1] + xn * bl[i + 1] - yn * al[i + 1]
            zc[nb - 2] = xn * bl[nb - 1] - yn * al[nb - 1]
            ys.append(yn)
        out[:, col] = ys
    return out


def recorded_path(rec: Recording, q_full: np.ndarray, index: list[int], scale: float = 1.0):
    """The recording as a TimedPath on the plant's joints: q_full (n,) the other joints' positions, index the plant
    index of each recorded joint; scale >= 1 slows it uniformly (t -> t·scale)."""
    from scipy.interpolate import make_interp_spline

    from .profiles import TimedPath

    Q = np.tile(np.asarray(q_full, float), (len(rec.t), 1))
    Q[:, index] = rec.q
    spline = make_interp_spline(rec.t * scale, Q, k=5)
    d1, d2, d3 = spline.derivative(1), spline.derivative(2), spline.derivative(3)
    T = float(rec.t[-1] * scale)

    def evaluate(t, piece=None):
        tt = np.clip(t, 0.0, T)
        return spline(tt), d1(tt), d2(tt)

    def jerk(t, piece=None):
        return d3(np.clip(t, 0.0, T))

    return TimedPath("recorded", T, Q[0].copy(), Q[-1].copy(), evaluate, jerk, np.zeros(0), rest_ends=False)


RETIME_MARGIN = 1e-4  # the scale found on 4001 points is raised by this, for the peaks between them (~1e-6)


def retime_factor(path, limits, index) -> float:
    """The least uniform time scale c >= 1 (to RETIME_MARGIN) with |q̇|/c, |q̈|/c², |jerk|/c³ within the limits."""
    t = np.linspace(0.0, path.duration, 4001)
    _, v, a = path.state(t)
    j = path.jerk(t)
    c = 1.0
    for k, (x, lim) in enumerate(((v, limits.speed_limit()), (a, limits.acceleration), (j, limits.jerk)), start=1):
        peak = np.max(np.abs(x), axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(np.isfinite(lim) & (lim > 0), peak / lim, 0.0)
        c = max(c, float(np.max(ratio)) ** (1.0 / k))
    return c * (1 + RETIME_MARGIN) if c > 1 else 1.0


def check_recorded_limits(rec: Recording, path, limits, index) -> None:
    """Refuse, naming the file, line and column, a filtered sample whose velocity, acceleration or jerk is beyond the
    design's limits (module docstring, step 6)."""
    t = rec.t * (path.duration / rec.t[-1])
    _, v, a = path.state(t)
    j = path.jerk(t)
    for kind, x, lim, unit in (("velocity", v, limits.speed_limit(), "rad/s"), ("acceleration", a, limits.acceleration,
                                                                             "rad/s²"), ("jerk", j, limits.jerk, "rad/s³")):
        for c, jj in enumerate(index):
            if not np.isfinite(lim[jj]):
                continue
            over = np.abs(x[:, jj]) > lim[jj] * (1 + 1e-6)
            if np.any(over):
                k = int(np.argmax(np.abs(x[:, jj])))
                _fail(rec.path, f"line {rec.lines[k]} (t = {t[k]:.4g} s), column {rec.columns[c]}",
                      f"{rec.joints[c]} reaches {'an' if kind == 'acceleration' else 'a'} {kind} of {abs(x[k, jj]):.4g} {unit} after the {rec.filter_hz:g} Hz "
                      f"filter, beyond {limits.limit_text(kind, jj, lim[jj])}; give retime = true in the motion to slow "
                      "the recording uniformly, lower filter_hz, or raise the limit")


def time_recorded(q0, q1, duration, limits, env):
    """The registry's recorded law: the recording's own timing (env.recording = (Recording, q_full, index)), slowed
    uniformly when it asks retime and a limit needs it; velocity, acceleration and jerk refused per file line."""
    from .laws import LawResult

    if env.recording is None:
        raise ExoOptError("timing recorded needs a recorded motion ([[motions]] file = ...)")
    rec, q_full, index = env.recording
    path = recorded_path(rec, q_full, index)
    factor = 1.0
    if rec.retime:
        factor = retime_factor(path, limits, index)
        if factor > 1.0:
            path = recorded_path(rec, q_full, index, factor)
    check_recorded_limits(rec, path, limits, index)
    return LawResult(path, None, {"recording": {**rec.describe(), "retime_factor": factor}})


def write_mot(path: str | Path, t, columns: Mapping[str, np.ndarray], in_degrees: bool = True,
              name: str = "Coordinates", comment: str = "") -> Path:
    """Write an OpenSim .mot (the layout of OpenSim's inverse kinematics output): header, inDegrees, endheader,
    tab-separated labels and rows. columns: {label: values (deg if in_degrees else rad)}."""
    from ..files import write_text_atomic

    t = np.asarray(t, float)
    labels = list(columns)
    rows = np.column_stack([t] + [np.asarray(columns[c], float) for c in labels])
    head = [name, "version=1", f"nRows={len(t)}", f"nColumns={len(labels) + 1}",
            f"inDegrees={'yes' if in_degrees else 'no'}", ""]
    if comment:
        head += [comment, ""]
    head += ["Units are S.I. units (second, meters, Newtons, ...)",
             "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in "
             "degrees (yes) or radians (no).", "", "endheader", "\t".join(["time"] + labels)]
    body = ["\t".join(f"{x:.8f}" for x in row) for row in rows]
    return write_text_atomic(Path(path), "\n".join(head + body) + "\n")


PATH_POINTS = 24  # the recorded path shape for other laws: this many segments of equal arc length


def path_points(rec: Recording, q_full, index, segments: int = PATH_POINTS):
    """The recording's path shape for a law that times it itself (toppra, kinopt, minjerk, optimal): points at equal
    arc length along the filtered samples (hold phases add no length, so they drop out), (points (k, n), times (k,) s
    at which the recording passed them). The ends are the recording's first and last samples."""
    Q = np.tile(np.asarray(q_full, float), (len(rec.t), 1))
    Q[:, index] = rec.q
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Q, axis=0), axis=1))])
    if arc[-1] <= 1e-9:
        raise ExoOptError(f"recording {rec.path}: the joints do not move; there is no path to time")
    targets = np.linspace(0.0, arc[-1], segments + 1)
    k = np.unique(np.clip(np.searchsorted(arc, targets), 0, len(arc) - 1))
    k[0], k[-1] = 0, len(arc) - 1
    k = np.unique(k)
    return Q[k], rec.t[k]
