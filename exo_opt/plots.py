"""Figures the command line writes (`--plot FILE.png`): a timed motion's joint curves, drives against requirements.

Plain inputs (a TorqueSeries, joint kinds and limits; a SizingResult and its design), a matplotlib
Figure out; `save_figure` writes it atomically (temporary file + rename, like every output of the
toolkit). Units at this boundary: angles in degrees, prismatic positions in mm; torques N·m,
forces N, power W. Every panel has a y label with its unit; where a limit is given it is drawn
as a dashed red line (or, when it lies far outside the data, named in the panel so the curve keeps
its scale).
"""

from __future__ import annotations

import math
import os
import re
import weakref
from contextlib import contextmanager
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import Sequence

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
LIMIT_STYLE = {"color": "tab:red", "linestyle": "--", "linewidth": 1.0}
OFF_SCALE_FACTOR = 1.5  # a limit beyond the data by more than this x the data's span is named, not drawn
PNG_COMPRESS_LEVEL = 3  # zlib level of the report PNGs (report_writer.encode_png: unfiltered rows). Measured on the
# 41 study figures (CPU s of encoding them all, best of 3, shared machine): Pillow (adaptive row filters) level 2
# 0.67 s, 4.62 MB; unfiltered + zlib level 2 0.23 s, 4.62 MB; 3: 0.25 s, 4.50 MB; 4: 0.38 s, 4.02 MB; 6: 0.48 s,
# 3.76 MB. Level 3: 0.37x Pillow's CPU, files 3 % smaller, the same pixels.
REPORT_DPI = 110  # dots per inch of the report figures (report_writer.save_png) and of the drawing their checks measure
# Measured (`python benchmarks/bench_figures.py --dpi 80 --studies lan,glowinski9`): lan's 12 figures 5.49 s CPU at
# 80 dpi, 5.58 s at 110 - the cost is laying out text and ticks, not pixels - so the reports keep 110 dpi.


def check_figure_path(path, option: str = "--plot") -> Path:
    """The figure path checked before any computing: a folder a file can be written to, a .png / .svg / .pdf name."""
    from .files import check_output_path

    return check_output_path(Path(path), option, FIGURE_SUFFIXES)


def figure_bytes(fig, path, dpi: int = 110) -> bytes:
    """The figure as the bytes of `path`'s format (from its suffix); the figure is closed."""
    import matplotlib.pyplot as plt

    try:
        return rendered_figure(fig, path, dpi)
    finally:
        plt.close(fig)


def rendered_figure(fig, path, dpi: int = 110) -> bytes:
    """The figure as the bytes of `path`'s format, cropped to what it draws; the figure stays open."""
    buffer = BytesIO()
    with cached_text_layout():  # savefig's measuring drawing and its saved one lay out the texts once
        fig.savefig(buffer, format=Path(path).suffix.lower().lstrip("."), dpi=dpi, bbox_inches="tight")
    return buffer.getvalue()


def save_figure(fig, path, dpi: int = 110) -> Path:
    """Write the figure to `path` (format from its suffix) atomically and close it, laid out as the reports'
    figures are (tidy_figure: fewer ticks where tick labels overlap, legends off the data)."""
    from .files import write_bytes_atomic

    return write_bytes_atomic(Path(path), figure_bytes(tidy_figure(fig), path, dpi))


def draw_limit(ax, values: np.ndarray, limit: float, label: str, unit: str) -> None:
    """A horizontal limit line at `limit` on ax (dashed red), or its value named when it is far off the data."""
    if limit is None or not math.isfinite(limit):
        return
    lo, hi = float(np.min(values)), float(np.max(values))
    span = max(hi - lo, abs(hi), abs(lo), 1e-12)
    if lo - OFF_SCALE_FACTOR * span <= limit <= hi + OFF_SCALE_FACTOR * span:
        ax.axhline(limit, **LIMIT_STYLE, label=label)
    else:
        ax.text(0.02, 0.95 if limit > hi else 0.05, f"{label} {limit:.4g} {unit} (off scale)", transform=ax.transAxes,
                fontsize=7, color="tab:red", va="top" if limit > hi else "bottom")


MIN_SPAN_FRACTION = 0.01  # a panel's y range is at least this x the row's largest range, so round-off stays flat


def _floor_span(ax, y: np.ndarray, floor: float) -> None:
    """Widen ax's y range to `floor` about the data's middle when the data span less (e.g. 1e-11 N·m noise)."""
    lo, hi = float(np.min(y)), float(np.max(y))
    if floor > 0 and hi - lo < floor:
        mid = (lo + hi) / 2
        ax.set_ylim(mid - floor / 2, mid + floor / 2)


def torques_figure(ts, kinds: Sequence[str], lower, upper, velocity_limits, torque_limits=None, title: str = ""):
    """q, q̇, τ and power per joint (columns) against time, with the joint's limits where given.

    ts: exo_opt.dynamics.TorqueSeries (SI); kinds: "revolute" | "prismatic" per joint; lower, upper:
    position limits (rad or m, ±inf where none); velocity_limits: |q̇| caps (inf where none);
    torque_limits: |τ| caps of the timing (inf or None where none).
    """
    import matplotlib.pyplot as plt

    n = len(ts.joints)
    torque_limits = np.full(n, np.inf) if torque_limits is None else np.asarray(torque_limits, float)
    fig, axes = plt.subplots(4, n, figsize=(max(6.0, 2.9 * n), 9.0), sharex=True, squeeze=False)
    # per row, the largest range over the joints (SI): a panel spans at least MIN_SPAN_FRACTION of it
    floors = [MIN_SPAN_FRACTION * float(np.max(np.ptp(x, axis=0), initial=0.0)) for x in (ts.q, ts.v, ts.tau, ts.power)]
    for j, (joint, kind) in enumerate(zip(ts.joints, kinds)):
        scale, pos_unit, vel_unit = (180.0 / math.pi, "deg", "deg/s") if kind == "revolute" else (1e3, "mm", "mm/s")
        effort = "τ (N·m)" if kind == "revolute" else "force (N)"
        rows = [
            (ts.q[:, j] * scale, f"q ({pos_unit})", [(lower[j] * scale, "lower limit"), (upper[j] * scale, "upper limit")], pos_unit),
            (ts.v[:, j] * scale, f"q̇ ({vel_unit})", [(velocity_limits[j] * scale, "+speed cap"),
                                                     (-velocity_limits[j] * scale, "−speed cap")], vel_unit),
            (ts.tau[:, j], effort, [(torque_limits[j], "+torque limit"), (-torque_limits[j], "−torque limit")], effort.split()[-1][1:-1]),
            (ts.power[:, j], "power (W)", [], "W"),
        ]
        for i, (y, label, limits, unit) in enumerate(rows):
            ax = axes[i, j]
            ax.plot(ts.t, y, color="tab:blue", linewidth=1.4)
            _floor_span(ax, y, floors[i] * (scale if i < 2 else 1.0))
            for value, name in limits:
                draw_limit(ax, y, value, name, unit)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(joint, fontsize=9)
        axes[3, j].set_xlabel("t (s)")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------ drives against requirements


def sizing_figure(points: Sequence, title: str = ""):
    """Per joint (points from exo_opt.actuators.operating_points.sizing_operating_points):
    the motions' (speed, torque) operating points against the drive's peak and continuous
    torque, its speed limit and its speed–torque line; the worst-motion RMS torque as a marker."""
    import matplotlib.pyplot as plt

    n = len(points)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax, p in zip(axes.ravel(), points):
        for k, name in enumerate(dict.fromkeys(p.motion)):
            mask = np.array([m == name for m in p.motion])
            ax.plot(p.speed[mask], p.torque[mask], ".x+1"[k % 4], markersize=3, color=f"C{k}", label=f"required, {name}")
        w_top = max(float(np.max(p.speed)), p.speed_available_rad_s if math.isfinite(p.speed_available_rad_s) else 0.0)
        t_top = max(float(np.max(p.torque)), p.peak_available_Nm if math.isfinite(p.peak_available_Nm) else 0.0)
        if p.line is not None:
            w0, ts = p.line
            ax.plot([0.0, w0], [ts, 0.0], color="black", linewidth=1.2, label="speed–torque line")
        if math.isfinite(p.peak_available_Nm):
            ax.axhline(p.peak_available_Nm, **LIMIT_STYLE, label="peak available")
        if math.isfinite(p.continuous_available_Nm):
            ax.axhline(p.continuous_available_Nm, color="tab:orange", linestyle=":", label="continuous available")
        if math.isfinite(p.speed_available_rad_s):
            ax.axvline(p.speed_available_rad_s, color="tab:purple", linestyle="-.", linewidth=1.0, label="speed limit")
        ax.plot([0.0], [p.rms_required_Nm], "kd", markersize=6, label="RMS required (worst motion)")
        ax.set_xlim(0.0, 1.15 * w_top if w_top > 0 else 1.0)
        ax.set_ylim(0.0, 1.15 * t_top if t_top > 0 else 1.0)
        ax.set_xlabel("joint speed |q̇| (rad/s)")
        ax.set_ylabel("joint torque |τ + J N² q̈| (N·m)")
        ax.set_title(f"{p.axis}: {p.drive}\nbinding {p.binding}, margin {p.margin:.2f}", fontsize=8)
        ax.grid(alpha=0.3)
    handles = {}
    for ax in axes.ravel()[:n]:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=min(len(handles), 5), fontsize=8)
    return fig


# ------------------------------------------------------------------------------ mechanism sketches

LINK_STYLES = {  # role -> matplotlib line style of a sketch
    "human": {"color": "#d9a27a", "linewidth": 6.0, "alpha": 0.7, "solid_capstyle": "round"},
    "exo": {"color": "#6b7380", "linewidth": 3.0},
    "actuator": {"color": "tab:green", "linewidth": 4.0},
    "rod": {"color": "tab:green", "linewidth": 1.5},
    "axis": {"color": "tab:gray", "linewidth": 1.0, "linestyle": "--"},
    "ground": {"color": "black", "linewidth": 1.0, "linestyle": ":"},
}


@dataclass(frozen=True)
class SketchLink:
    """A line of a sketch from point `a` to point `b` (names of the sketch's points), drawn by role."""

    a: str
    b: str
    role: str = "exo"
    label: str = ""


def sketch_3d(ax, points: dict, links: Sequence[SketchLink], label_points: Sequence[str] | None = None) -> None:
    """Draw a labelled 3-D sketch on a 3-D axes: points in m (drawn in mm), links by role, equal scale."""
    P = {k: 1e3 * np.asarray(v, dtype=float) for k, v in points.items()}
    for link in links:
        a, b = P[link.a], P[link.b]
        ax.plot(*zip(a, b), **LINK_STYLES[link.role])
        if link.label:
            ax.text(*((a + b) / 2), link.label, fontsize=7, color="tab:green" if link.role in ("actuator", "rod") else "black")
    names = list(points) if label_points is None else list(label_points)
    groups: list[list[str]] = []  # points at one place get one label, "CTL0 = CBL0"
    for name in names:
        for g in groups:
            if np.linalg.norm(P[g[0]] - P[name]) < 1e-6:
                g.append(name)
                break
        else:
            groups.append([name])
    for g in groups:
        ax.scatter(*P[g[0]], s=12, color="black", depthshade=False)
        ax.text(*P[g[0]], " " + " = ".join(g), fontsize=7)
    X = np.array(list(P.values()))
    lo, hi = X.min(axis=0), X.max(axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1.0)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (mm)"), ax.set_ylabel("y (mm)"), ax.set_zlabel("z (mm)")


def sketch_with_notes(points: dict, links: Sequence[SketchLink], notes: Sequence[str], heading: str, caption: str = "",
                      view: tuple[float, float] = (20.0, -60.0), label_points: Sequence[str] | None = None,
                      figsize: tuple[float, float] = (12.0, 6.0)):
    """A figure: the labelled 3-D sketch (left) and the command's numbers (right), a caption above."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    sketch_3d(ax, points, links, label_points)
    ax.view_init(elev=view[0], azim=view[1])
    notes_panel(fig.add_subplot(1, 2, 2), notes, heading)
    if caption:
        fig.suptitle(caption, fontsize=8)
    fig.tight_layout()
    return fig


def notes_panel(ax, notes: Sequence[str], heading: str = "") -> None:
    """A text panel listing what the command prints (angles, forces), beside a sketch."""
    ax.axis("off")
    text = ((heading + "\n\n") if heading else "") + "\n".join(notes)
    ax.text(0.0, 1.0, text, va="top", ha="left", family="monospace", fontsize=7.5, transform=ax.transAxes)


def slider_crank_points(r1: float, r2: float, r3: float, r4: float, theta2: float, theta3: float, s: float) -> dict:
    """Pivot O, crank pin P and slider pin S of an offset slider-crank (exo_opt.linkages.slider_crank), m.

    The crank turns about O by theta2 from the slider axis; the slider pin runs on the line y = r1 at
    x = r4 - s (eq. (1) of seed 004 rearranged), joined to P by the coupler of length r3 at theta3.
    """
    O = np.zeros(2)
    P = r2 * np.array([math.cos(theta2), math.sin(theta2)])
    S = np.array([r4 - s, r1])
    return {"O": O, "P": P, "S": S}


def draw_slider_crank(ax, r1, r2, r3, r4, theta2, theta3, s, force_N=None, name: str = "", crank_torque_Nm=None) -> None:
    """A labelled 2-D sketch of an offset slider-crank at crank angle theta2 with slider travel s (mm drawn)."""
    from matplotlib.patches import Rectangle

    pts = {k: 1e3 * v for k, v in slider_crank_points(r1, r2, r3, r4, theta2, theta3, s).items()}
    O, P, S = pts["O"], pts["P"], pts["S"]
    span = max(abs(S[0]), abs(P[0]), r2 * 1e3, 1.0)
    ax.plot([min(S[0], 0) - 0.4 * span, max(S[0], 0) + 0.4 * span], [S[1], S[1]], **LINK_STYLES["ground"])
    ax.plot(*zip(O, P), **LINK_STYLES["exo"])
    ax.plot(*zip(P, S), **LINK_STYLES["exo"])
    ax.plot(*O, "k^", markersize=8)
    ax.add_patch(Rectangle((S[0] - 0.06 * span, S[1] - 0.04 * span), 0.12 * span, 0.08 * span, color="tab:green",
                           alpha=0.6))
    for label, p in (("pivot", O), ("crank pin", P), ("slider pin", S)):
        ax.annotate(label, p, textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.annotate(f"θ2 = {math.degrees(theta2):.1f}°", O, textcoords="offset points", xytext=(8, -12), fontsize=7)
    ax.annotate(f"θ3 = {math.degrees(theta3):.1f}°", S, textcoords="offset points", xytext=(8, -12), fontsize=7)
    if force_N is not None and math.isfinite(force_N) and force_N != 0:
        direction = -1.0 if force_N > 0 else 1.0  # +s (and a positive force) moves the slider pin towards -x
        ax.annotate("", S + np.array([direction * 0.3 * span, 0.0]), S,
                    arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5})
        ax.annotate(f"F = {force_N:.0f} N", S + np.array([direction * 0.3 * span, 0.0]), fontsize=7, color="tab:red")
    text = f"{name}\ns = D − x = {1e3 * s:.2f} mm"
    if crank_torque_Nm is not None:
        text += f", crank torque {crank_torque_Nm:.2f} N·m"
    ax.set_title(text, fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("along the slider (mm)")
    ax.set_ylabel("across the slider (mm)")
    ax.grid(alpha=0.3)


# ------------------------------------------------------------------------------ legibility of report figures


def unlabelled_panels(fig) -> list[str]:
    """The visible panels of a figure that have no y-axis label (text panels, axis('off'), are exempt).

    A panel sharing its y axis with a labelled one (sharey) counts as labelled; a colorbar must carry a
    label too. A panel is named by its title, else its x label, else its position.
    """
    def labelled(ax) -> bool:
        label = ax.get_ylabel()
        if ax.name == "3d":  # 3-D axes: the z label is the vertical one
            label = label and ax.get_zlabel()
        return bool(label.strip())

    out = []
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible() or (not ax.axison and ax.name != "3d"):  # 3-D axes draw their own axis lines
            continue
        shared = [a for a in ax.get_shared_y_axes().get_siblings(ax) if a is not ax and a.get_visible()]
        if not labelled(ax) and not any(labelled(a) for a in shared):  # sharey: one label serves the row
            name = ax.get_title() or ax.get_xlabel() or f"panel {i + 1}"
            out.append(name.replace("\n", " "))
    return out


def check_figures(figures: dict, dpi: float = REPORT_DPI) -> dict:
    """The figures laid out by `tidy_figure` (legends off data, hidden curves dashed, fewer ticks where they
    overlap), or ValueError naming each figure's panels without a y label (studies call it before saving).

    Each figure is set to `dpi` (the reports' PNGs: report_writer.save_png) and drawn once there; the layout step,
    the checks and the PNG use that drawing while the figure stays as drawn (current_drawing).
    With the environment variable EXO_OPT_CHECK_FIGURES=1 every check of `figure_problems` is made too (legends
    over data, overlapping tick labels, raw column names, hidden curves): `EXO_OPT_CHECK_FIGURES=1 exo-opt study
    NAME` checks a whole study's figures.
    """
    with cached_text_layout():
        for fig in figures.values():
            fig.dpi = dpi
            tidy_figure(fig)
    if os.environ.get("EXO_OPT_CHECK_FIGURES") == "1":
        problems = {stem: figure_problems(fig) for stem, fig in figures.items()}
        problems = {k: v for k, v in problems.items() if v}
        if problems:
            raise ValueError("figure problems: " + "; ".join(f"{stem}: {', '.join(v)}" for stem, v in problems.items()))
    missing = {stem: unlabelled_panels(fig) for stem, fig in figures.items()}
    missing = {k: v for k, v in missing.items() if v}
    if missing:
        raise ValueError("figure panels without a y-axis label: "
                         + "; ".join(f"{stem}: {', '.join(v)}" for stem, v in missing.items()))
    return figures


# ------------------------------------------------------------------------------ one figure style, checked

STYLE = {  # the project's figure style (matplotlib rcParams), applied by `style()` / `apply_style`
    "axes.grid": True, "grid.alpha": 0.3, "axes.titlesize": 9, "axes.labelsize": 9, "xtick.labelsize": 8,
    "ytick.labelsize": 8, "legend.fontsize": 8, "legend.framealpha": 0.9, "axes.spines.top": False,
    "axes.spines.right": False, "figure.titlesize": 10,
}

UNIT_SUFFIXES = (  # column-name suffix -> unit (longest first), for labels from quantity names
    ("_kg_m2", "kg·m²"), ("_rad_s2", "rad/s²"), ("_rad_s3", "rad/s³"), ("_rad_s", "rad/s"), ("_N_per_mm", "N/mm"),
    ("_Nm", "N·m"), ("_kg", "kg"), ("_mm", "mm"), ("_deg", "deg"), ("_C", "°C"), ("_W", "W"), ("_s", "s"),
    ("_A", "A"), ("_V", "V"), ("_m", "m"), ("_N", "N"),
)
WORDS = {"tau": "τ", "abs": "|·|", "rms": "RMS", "qd": "q̇", "qdd": "q̈"}


def quantity_label(column: str, units: dict | None = None) -> str:
    """An axis label from a quantity's column name: 'peak_tau_joint2_Nm' -> 'peak τ joint2 (N·m)'.

    units: column -> unit where the name carries none (a sweep task's declared units win over the suffix).
    """
    name, unit = column, (units or {}).get(column, "")
    if not unit:
        for suffix, u in UNIT_SUFFIXES:
            if name.endswith(suffix) and len(name) > len(suffix):
                name, unit = name[: -len(suffix)], u
                break
    elif name.endswith("_" + unit.replace("·", "")):
        name = name[: -len(unit) - 1]
    words = [WORDS.get(w, w) for w in name.replace(".", "_").split("_") if w]
    if "|·|" in words:  # peak_abs_tau -> peak |τ|
        i = words.index("|·|")
        if i + 1 < len(words):
            words[i: i + 2] = [f"|{words[i + 1]}|"]
        else:
            words.pop(i)
    return " ".join(words) + (f" ({unit})" if unit else "")


def style():
    """A context manager applying STYLE to the figures made inside it."""
    import matplotlib as mpl

    return mpl.rc_context(STYLE)


def apply_style(fig) -> None:
    """STYLE's sizes and grid on an existing figure's axes, then a tight layout (legends outside included)."""
    for ax in fig.axes:
        if ax.name != "3d" and ax.axison:
            ax.title.set_fontsize(STYLE["axes.titlesize"])
            ax.xaxis.label.set_fontsize(STYLE["axes.labelsize"])
            ax.yaxis.label.set_fontsize(STYLE["axes.labelsize"])
            ax.tick_params(labelsize=STYLE["xtick.labelsize"])
    fig.tight_layout()


def legend_outside(ax, **kwargs):
    """The axes' legend to the right of its data, never over it."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=STYLE["legend.fontsize"], **kwargs)


def _data_extents(ax, renderer) -> np.ndarray:
    """(n, 4) display-space extents (x0, y0, x1, y1) of the data an axes draws: each point of its lines (not
    horizontal / vertical reference lines) and of its collections' offsets a 3-pixel box, and its bars' boxes.
    Arrays, not one Bbox per point: a figure's data runs to thousands of points (issue 24: the legend search
    made ~200,000 Bbox objects per lan figure)."""
    from matplotlib.collections import Collection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    parts = []

    def points(pts):
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        lo = pts - 1.5  # Bbox.from_bounds(x - 1.5, y - 1.5, 3, 3): the same floating-point operations
        parts.append(np.column_stack([lo, lo + 3.0]))

    for artist in ax.get_children():
        if not artist.get_visible():
            continue
        if isinstance(artist, Line2D):
            xy = artist.get_xydata()
            if len(xy) == 0 or artist.get_label() == "_nolegend_" and len(xy) == 2 and (
                    np.allclose(xy[:, 0], xy[0, 0]) or np.allclose(xy[:, 1], xy[0, 1])):
                continue  # axhline / axvline: a reference line, not data
            points(artist.get_transform().transform(np.asarray(xy, float)))
        elif isinstance(artist, Collection):
            offsets = artist.get_offsets()
            if len(offsets):
                points(artist.get_offset_transform().transform(np.asarray(offsets, float)))
        elif isinstance(artist, Rectangle) and artist is not ax.patch:
            parts.append(np.array([artist.get_window_extent(renderer).extents], float))
    return np.concatenate(parts) if parts else np.empty((0, 4))


def _overlapping(extents: np.ndarray, box) -> np.ndarray:
    """Bool (n,): which extents overlap `box` (a Bbox), by Bbox.overlaps's rule (edges touching count)."""
    ax1, ax2 = np.minimum(extents[:, 0], extents[:, 2]), np.maximum(extents[:, 0], extents[:, 2])
    ay1, ay2 = np.minimum(extents[:, 1], extents[:, 3]), np.maximum(extents[:, 1], extents[:, 3])
    bx1, by1, bx2, by2 = box.extents
    bx1, bx2 = min(bx1, bx2), max(bx1, bx2)
    by1, by2 = min(by1, by2), max(by1, by2)
    return ~((bx2 < ax1) | (bx1 > ax2) | (by2 < ay1) | (by1 > ay2))


def _data_boxes(ax, renderer) -> list:
    """Display-space bounding boxes of the data an axes draws (lines' points, collections' offsets, bars)."""
    from matplotlib.transforms import Bbox

    return [Bbox.from_extents(*e) for e in _data_extents(ax, renderer).tolist()]


def legend_overlaps(fig, drawn: bool = False) -> list[str]:
    """Legends (of axes or of the figure) whose box covers a data point of a 2-D axes in the figure.

    Data: the points of the lines (not horizontal / vertical reference lines), scatter points and bars, each
    a 3-pixel box; a legend of an axes is tested against its own axes' data, a figure legend against all.
    drawn: the figure was just drawn (saved) as it is now, so it is not drawn again; else its current drawing is
    used, or it is drawn once here.
    """
    if not drawn:
        figure_drawing(fig)
    renderer = fig.canvas.get_renderer()
    out = []
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.name != "3d"]
    legends = [(ax, ax.get_legend()) for ax in axes if ax.get_legend() is not None] + \
              [(None, leg) for leg in fig.legends]
    for owner, leg in legends:
        if not leg.get_visible():
            continue
        box = leg.get_window_extent(renderer)
        for ax in ([owner] if owner is not None else axes):
            hits = _legend_hits(ax, leg, renderer, box)
            if hits:
                out.append(f"legend of {(owner.get_title() if owner is not None else 'the figure') or 'a panel'} "
                           f"covers {hits} data point(s) of {ax.get_title() or 'a panel'}")
                break
    return out


@contextmanager
def recording_text_boxes():
    """Inside the block, every visible text drawn records its display box: yields the dict id(Text) -> box
    (3-D axes place tick labels only while drawing, so a box asked for afterwards is wrong). Wrap a save in it
    to check the figure on the save's own drawing (figure_problems(fig, boxes))."""
    from matplotlib.text import Text

    boxes = {}
    original = Text.draw

    def draw(self, renderer):
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            boxes[id(self)] = self.get_window_extent(renderer)

    Text.draw = draw
    try:
        yield boxes
    finally:
        Text.draw = original


# ------------------------------------------------------------------------------ text laid out once per drawing
# Issue 24: matplotlib lays out a text (Text._get_layout: its font's line metrics looked up, every line measured,
# the box rotated and aligned) each time anyone asks for its box, and one drawing asks for a tick label's box ten
# times or more (constrained layout twice, the title placement, the label alignment of every sibling axis, the draw
# itself): 23 % of lan's rendering. The layout is a pure function of the text's string, font, alignment, rotation,
# line spacing and the renderer's kind and dpi; inside `cached_text_layout` it is computed once for each combination
# and handed back after (matplotlib keeps its own text-metrics cache in the same way, keyed on the font properties,
# text._get_text_metrics_with_cache). The tables are emptied whenever the rcParams that pick and render fonts
# differ from the ones they were filled under (_font_settings). A wrapped text (its lines depend on where it
# stands) is laid out each time.

_LAYOUTS: dict = {}  # _layout_key -> Text._get_layout's result
_LAYOUTS_MAX = 50000  # bound: the table is emptied when it holds more
_LAYOUT_DEPTH = [0]  # nesting depth of cached_text_layout blocks
_FONT_SETTINGS = [None]  # the font rcParams the text tables were filled under
_FONT_KEYS: list = []  # their names


def _font_settings() -> tuple:
    """The rcParams that choose a text's fonts and how they are measured and rendered (font.*, mathtext.*, text.*)."""
    import matplotlib as mpl

    if not _FONT_KEYS:  # (not rcParams.items(): reading "backend" would resolve it, importing pyplot)
        _FONT_KEYS.extend(k for k in mpl.rcParams if k.startswith(("font.", "mathtext.", "text.")))
    return tuple(str(mpl.rcParams[k]) for k in _FONT_KEYS)


def _check_font_settings() -> None:
    """Empty the text tables when the font rcParams differ from the ones they were filled under."""
    now = _font_settings()
    if now != _FONT_SETTINGS[0]:
        _LAYOUTS.clear(), _GLYPH_LAYOUTS.clear(), _GLYPH_BITMAPS.clear(), _FONTS_HELD.clear()
        _FONT_SETTINGS[0] = now


def _layout_key(text, renderer):
    """Everything Text._get_layout's result depends on, or None where it depends on more (a wrapped text)."""
    if text.get_wrap():
        return None
    return (text.get_text(), hash(text._fontproperties), text._fontproperties.get_size_in_points(), text.get_usetex(),
            text.get_parse_math(), text._linespacing, text._get_multialignment(), text.get_rotation(),
            text.get_rotation_mode(), text._horizontalalignment, text._verticalalignment,
            text.figure.dpi, type(renderer), getattr(renderer, "dpi", None))  # .figure: a subfigure's dpi is its
    # root's, and get_figure(root=True) exists only from matplotlib 3.10 (pyproject admits 3.7)


# The glyphs: the Agg renderer of matplotlib >= 3.11 lays every drawn string out again (FT2Font._layout) and renders
# each glyph with FreeType one by one (RendererAgg._draw_text_glyphs_and_boxes), though a report draws the same tick
# labels in the same font many times: 30 % of a drawing. Inside the block, a string's glyph layout is kept per font,
# size, dpi and hinting, and a glyph's bitmap per font, size, dpi, glyph, rotation, hinting and the sub-pixel part of
# its position (FreeType renders a glyph moved by whole pixels into the same bitmap, moved: its outline is
# translated before rasterising), so each is made once. The pixels are those matplotlib draws (tests: PNGs
# byte-identical with and without). Used only where the renderer's methods are the ones this was written against.

_GLYPH_LAYOUTS: dict = {}  # (font id, size, dpi, string, flags, features, language) -> ((font, index, x, y), ...)
_GLYPH_BITMAPS: dict = {}  # (font id, size, dpi, glyph, matrix, x mod 64, y mod 64, flags, mode) -> (buffer, dx, dy)
_FONTS_HELD: dict = {}  # id -> FT2Font of every font a key names (held, so that an id is never reused)
_GLYPHS_MAX = 50000  # bound: the tables are emptied when either holds more


def _glyph_methods():
    """(RendererAgg, the two methods replaced, the replacements) where matplotlib's Agg renderer draws text as this
    was written for (3.11: FT2Font._layout, _set_transform, _render_glyph), else None."""
    from matplotlib.backends import backend_agg
    from matplotlib.ft2font import FT2Font

    R = backend_agg.RendererAgg
    if not all(hasattr(FT2Font, a) for a in ("_layout", "_set_transform", "_render_glyph")) or \
            not hasattr(R, "_draw_text_glyphs_and_boxes") or not hasattr(R, "_prepare_font"):
        return None
    RenderMode, get_hinting_flag = backend_agg.RenderMode, backend_agg.get_hinting_flag

    def draw_glyphs(self, gc, x, y, angle, glyphs, boxes):  # RendererAgg._draw_text_glyphs_and_boxes, glyphs kept
        cos = math.cos(math.radians(angle))
        sin = math.sin(math.radians(angle))
        load_flags = get_hinting_flag()
        antialiased = gc.get_antialiased()
        mode = RenderMode.NORMAL if antialiased else RenderMode.MONO
        height = self.height
        matrices = {}
        for font, size, glyph_index, slant, extend, dx, dy in glyphs:  # dy is upwards
            matrix = matrices.get((slant, extend))
            if matrix is None:
                m = (0x10000 * np.array([[cos, -sin], [sin, cos]]) @ [[extend, extend * slant], [0, 1]]).round().astype(int)
                matrix = matrices[(slant, extend)] = (m, tuple(m.ravel().tolist()))
            px = round(0x40 * (x + dx * cos - dy * sin))
            py = round(0x40 * (height - y + dx * sin + dy * cos))  # FreeType's y is upwards
            key = (id(font), size, self.dpi, glyph_index, matrix[1], px & 63, py & 63, load_flags, mode)
            found = _GLYPH_BITMAPS.get(key)
            if found is None:
                font.set_size(size, self.dpi)
                font._set_transform(matrix[0], [px, py])
                bitmap = font._render_glyph(glyph_index, load_flags, mode)
                buffer = np.array(bitmap.buffer)  # a copy
                if not antialiased:
                    buffer *= 0xff
                if len(_GLYPH_BITMAPS) >= _GLYPHS_MAX:
                    _GLYPH_BITMAPS.clear()
                _FONTS_HELD[id(font)] = font
                found = _GLYPH_BITMAPS[key] = (buffer, bitmap.left - (px >> 6), bitmap.top - (py >> 6))
            buffer, left, top = found
            # draw_text_image's y is downwards & the bitmap bottom side
            self._renderer.draw_text_image(buffer, left + (px >> 6), int(height) - (top + (py >> 6)) + buffer.shape[0],
                                           0, gc)
        if boxes:  # the boxes (mathtext's rules, TeX's), as matplotlib draws them
            original_draw_glyphs(self, gc, x, y, angle, (), boxes)

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):  # RendererAgg.draw_text, layout kept
        if ismath:
            return self.draw_mathtext(gc, x, y, s, prop, angle)
        font = self._prepare_font(prop)
        flags = get_hinting_flag()
        features = mtext.get_fontfeatures() if mtext is not None else None
        language = mtext.get_language() if mtext is not None else None
        size = prop.get_size_in_points()
        languages = language if language is None or isinstance(language, str) else tuple(map(tuple, language))
        key = (id(font), size, self.dpi, s, flags, None if features is None else tuple(features), languages)
        items = _GLYPH_LAYOUTS.get(key)
        if items is None:
            items = tuple((item.ft_object, item.glyph_index, item.x, item.y)
                          for item in font._layout(s, flags=flags, features=features, language=language))
            if len(_GLYPH_LAYOUTS) >= _GLYPHS_MAX:
                _GLYPH_LAYOUTS.clear()
            _FONTS_HELD[id(font)] = font
            for item in items:
                _FONTS_HELD[id(item[0])] = item[0]
            _GLYPH_LAYOUTS[key] = items
        self._draw_text_glyphs_and_boxes(gc, x, y, angle, ((ft, size, g, 0, 1, gx, gy) for ft, g, gx, gy in items), [])

    original_draw_glyphs = R._draw_text_glyphs_and_boxes
    return R, (("_draw_text_glyphs_and_boxes", draw_glyphs), ("draw_text", draw_text))


FIGURE_GC_THRESHOLD = 10000  # the cyclic collector's first-generation threshold during figure work (Python's: 700)


@contextmanager
def _collector_for_figure_work():
    """Inside the block, the objects that existed before it are left out of the cyclic garbage collector's passes
    (gc.freeze; gc.unfreeze after), and its youngest generation is collected every FIGURE_GC_THRESHOLD allocations
    instead of Python's 700 (the thresholds are put back after). Nothing is changed when the collector is off; objects
    frozen by someone else already (e.g. by a fork server) are left as they are: theirs to undo, not ours.

    Why: building, laying out and saving a study's figures makes ~10^5 short-lived matplotlib objects, so the
    collector ran ~300 times per write, and each of its full passes scanned the whole heap: Drake, scipy,
    matplotlib's modules and the study's computed parts, ~2 x 10^5 objects that figure work never frees. Measured
    (lan's write task, its parts computed beforehand, in a process that imported what the study pool's fork server
    imports; gc.callbacks, CPU s of the collections in the task): 0.41 s before; 0.23 s with the older objects
    frozen; 0.13-0.16 s frozen and collected every 10,000 allocations (CPU of the whole task ~4.5 s; peak memory the
    same to 1 %). Nothing is kept alive past the block: frozen objects are only skipped, and return to the oldest
    generation after it; garbage cycles made inside are collected as before, in fewer, larger passes."""
    import gc

    if not gc.isenabled():
        yield
        return
    thresholds = gc.get_threshold()
    freeze = not gc.get_freeze_count()
    if freeze:
        gc.freeze()
    gc.set_threshold(max(thresholds[0], FIGURE_GC_THRESHOLD), *thresholds[1:])
    try:
        yield
    finally:
        gc.set_threshold(*thresholds)
        if freeze:
            gc.unfreeze()


@contextmanager
def cached_text_layout():
    """Inside the block, each text's layout (Text._get_layout) is computed once per key (_layout_key),
    and the Agg renderer lays out a string's glyphs and renders a glyph once (_glyph_methods); both reused: the same
    boxes and pixels, measured and rendered once. A tight layout (Figure.tight_layout) computes each axis's ticks
    once (_ticks_once). The outermost block also leaves the objects older than it out of the garbage collector's
    passes and collects its youngest generation less often (_collector_for_figure_work). Nestable; matplotlib (and
    the collector) as it was after."""
    from matplotlib.text import Text

    if _LAYOUT_DEPTH[0]:
        _LAYOUT_DEPTH[0] += 1
        try:
            yield
        finally:
            _LAYOUT_DEPTH[0] -= 1
        return
    original = Text._get_layout

    def layout(self, renderer):
        key = _layout_key(self, renderer)
        if key is None:
            return original(self, renderer)
        found = _LAYOUTS.get(key)
        if found is None:
            if len(_LAYOUTS) >= _LAYOUTS_MAX:
                _LAYOUTS.clear()
            found = _LAYOUTS[key] = original(self, renderer)
        return found

    _check_font_settings()
    from matplotlib.layout_engine import TightLayoutEngine

    tight_execute = TightLayoutEngine.execute

    def execute(self, fig):  # a tight layout (Figure.tight_layout) measures every axes: ticks once per axis
        with _ticks_once():
            return tight_execute(self, fig)

    glyphs = _glyph_methods()
    replaced = [] if glyphs is None else [(name, glyphs[0].__dict__[name]) for name, _ in glyphs[1]]
    Text._get_layout = layout
    TightLayoutEngine.execute = execute
    for name, fn in (() if glyphs is None else glyphs[1]):
        setattr(glyphs[0], name, fn)
    _LAYOUT_DEPTH[0] = 1
    try:
        with _collector_for_figure_work():
            yield
    finally:
        _LAYOUT_DEPTH[0] = 0
        Text._get_layout = original
        TightLayoutEngine.execute = tight_execute
        for name, fn in replaced:
            setattr(glyphs[0], name, fn)


# ------------------------------------------------------------------------------ ticks computed once per drawing
# Inside one drawing matplotlib recomputes an axis's ticks (Axis._update_ticks: the locator, the formatter, every
# tick moved and relabelled) each time anything asks for them: its own tight box and the constrained layout's (two
# passes), the title placement of every axes in its row, the label alignment of its siblings, its spines' boxes and
# its own draw - 15 times per axis and drawing in lan. Nothing a user sets changes inside a drawing; what the
# drawing itself changes (the layout engine moves the axes) is in the key. Inside `_ticks_once` an axis's ticks are
# computed once per key (its view and data intervals, its box on the canvas, the dpi, its locators, formatters,
# scale and tick lists) and the same ticks handed back after. 3-D axes (their draw moves the ticks itself) are
# computed each time. The memo lives for one drawing, or one measurement of a figure unchanged since its drawing.

_TICKS = [None]  # the memo of the drawing in progress: {axis: (key, ticks)}, or None outside _ticks_once


def _ticks_key(axis):
    """Everything an axis's ticks (Axis._update_ticks) depend on inside one drawing."""
    ax = axis.axes
    return (tuple(axis.get_view_interval()), tuple(axis.get_data_interval()), ax.bbox.bounds,
            ax.figure.dpi, id(axis.major.locator), id(axis.major.formatter), id(axis.minor.locator),
            id(axis.minor.formatter), id(axis._scale), id(axis.__dict__.get("majorTicks")),
            len(axis.__dict__.get("majorTicks", ())), id(axis.__dict__.get("minorTicks")),
            len(axis.__dict__.get("minorTicks", ())))


@contextmanager
def _ticks_once():
    """Inside the block (one drawing, or a measurement right after it), an axis's ticks are computed once per
    _ticks_key and reused: the same ticks, positions and labels as matplotlib's each time. Nestable."""
    from matplotlib.axis import Axis

    if _TICKS[0] is not None:
        yield
        return
    original = Axis._update_ticks
    memo = {}

    def update_ticks(self):
        if getattr(self.axes, "name", "3d") == "3d":
            return original(self)
        key = _ticks_key(self)
        found = memo.get(self)
        if found is None or found[0] != key:
            ticks = original(self)
            memo[self] = (_ticks_key(self), ticks)  # after: computing the ticks can make the tick lists
            return list(ticks)
        return list(found[1])

    Axis._update_ticks = update_ticks
    _TICKS[0] = memo
    try:
        yield
    finally:
        _TICKS[0] = None
        Axis._update_ticks = original


# ------------------------------------------------------------------------------ one drawing per figure
# Issue 24: a report figure used to be drawn three times or more (the layout step, the check, the save; each draw
# runs the layout engine and lays out every tick label again). A figure is now drawn once at the report's dpi by
# draw_figure; the layout step (tidy_figure), the checks (figure_problems) and the PNG (report_writer.save_png)
# all use that drawing while matplotlib's own change flags (Artist.stale) say the figure is as it was drawn and
# nothing else drew on its canvas since. Anything that changes the figure (a locator, a legend moved) marks it
# stale, and the next user draws it again.

_DRAWINGS = weakref.WeakKeyDictionary()  # Figure -> _Drawing: its last drawing by draw_figure, until the next draw
_LISTENING = weakref.WeakSet()  # canvases whose draw_event forgets their figure's drawing


@dataclass(frozen=True)
class _Drawing:
    canvas: "weakref.ref"  # the canvas drawn on (not the canvas itself: the figure must stay collectable)
    dpi: float
    boxes: dict  # id(Text) -> display Bbox of every visible text drawn


def _forget_drawing(event) -> None:
    """draw_event: the canvas was drawn again (by anyone): its figure's recorded drawing is no longer on it."""
    _DRAWINGS.pop(event.canvas.figure, None)


def draw_figure(fig) -> dict:
    """Draw fig once on its canvas at its dpi, recording every visible text's display box (recording_text_boxes);
    the drawing stays the figure's last one (last_drawing, current_drawing) until the canvas is drawn again.
    Returns the boxes: id(Text) -> Bbox."""
    canvas = fig.canvas
    if canvas not in _LISTENING:
        canvas.mpl_connect("draw_event", _forget_drawing)
        _LISTENING.add(canvas)
    _check_font_settings()  # (a study run is one cached_text_layout block: its figures may set fonts of their own)
    with recording_text_boxes() as boxes, cached_text_layout(), _ticks_once():
        canvas.draw()  # its draw_event forgets the previous drawing
    _DRAWINGS[fig] = _Drawing(weakref.ref(canvas), fig.dpi, boxes)
    return boxes


def last_drawing(fig) -> dict | None:
    """The text boxes of fig's last drawing by draw_figure while it is still what the canvas holds (nothing drew
    on the canvas since, same canvas and dpi), else None; the figure may have changed since (see current_drawing)."""
    drawing = _DRAWINGS.get(fig) if hasattr(fig, "canvas") else None
    if drawing is None or drawing.canvas() is not fig.canvas or drawing.dpi != fig.dpi:
        return None
    return drawing.boxes


def current_drawing(fig) -> dict | None:
    """last_drawing(fig) when the figure is unchanged since that drawing, else None.

    Unchanged: matplotlib's change flag (Figure.stale, which every artist of the figure raises when it changes)
    is down, and so are the legends' (a figure legend does not raise the figure's flag, nor does any artist of an
    unpickled figure: matplotlib does not restore the links; tidy_figure raises the figure's flag itself when it
    changes anything). Reading a figure's tick labels (Axis.get_ticklabels, Figure.get_tightbbox) recomputes its
    ticks and raises the flag: the checks here read the tick labels off the drawing instead (_drawn_tick_labels)."""
    boxes = last_drawing(fig)
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    if boxes is None or fig.stale or any(leg.stale for leg in legends):
        return None
    return boxes


def figure_drawing(fig) -> dict:
    """The text boxes of a drawing of fig as it is now: its current drawing, else one draw (draw_figure)."""
    boxes = current_drawing(fig)
    return draw_figure(fig) if boxes is None else boxes


def drawn_text_boxes(fig) -> dict:
    """id(Text) -> its display box as drawn: one draw inside recording_text_boxes (draw_figure)."""
    return draw_figure(fig)


def _drawn_tick_labels(axis, drawn: dict) -> list:
    """The display boxes of an axis's major tick labels (both sides) in the drawing `drawn` (id(Text) -> box):
    the labels Axis.get_ticklabels() returns that were drawn, found among the axis's major ticks without asking it
    to recompute them (that would mark the figure changed and cost the drawing)."""
    ticks = axis.__dict__.get("majorTicks", ())  # a class attribute until first used: no tick ever drawn
    return [drawn[id(t)] for tick in ticks for t in (tick.label1, tick.label2) if id(t) in drawn]


def tick_overlaps(fig, drawn: dict | None = None) -> list[str]:
    """Panels whose drawn tick labels on one axis overlap one another (2-D and 3-D axes); drawn: the text boxes
    of a drawing just made (recording_text_boxes), else the figure's current drawing or one draw here."""
    drawn = figure_drawing(fig) if drawn is None else drawn
    out = []
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible() or (not ax.axison and ax.name != "3d"):
            continue
        axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if ax.name == "3d" else [])
        for axis in axes:
            boxes = [box.shrunk(0.9, 0.9) for box in _drawn_tick_labels(axis, drawn)]
            # shrunk: a touch of anti-aliasing is not an overlap
            if any(a.overlaps(b) for k, a in enumerate(boxes) for b in boxes[k + 1:]):
                out.append(f"{ax.get_title() or f'panel {i + 1}'}: {axis.axis_name} tick labels overlap")
    return out


def raw_column_labels(fig) -> list[str]:
    """Axis labels that are raw column names (snake_case with a unit suffix and no unit in parentheses)."""
    out = []
    for ax in fig.axes:
        labels = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if ax.name == "3d" else [])
        for label in labels:
            if re.fullmatch(r"[A-Za-z0-9]+(_[A-Za-z0-9]+)+", label.strip()):
                out.append(label)
    return out


def figure_problems(fig, drawn: dict | None = None) -> list[str]:
    """What the figure check (tests/test_figure_checks.py) refuses in one figure: panels without a y label, raw
    column names as labels, legends over data, overlapping tick labels, a curve hidden under an identical one.

    drawn: the text boxes recorded (recording_text_boxes) while the figure was just drawn or saved at its
    current dpi; the check then measures that drawing and draws nothing (tests/conftest.py checks every saved
    figure so). Without it the figure's current drawing (current_drawing) is measured, or it is drawn once here."""
    drawn = figure_drawing(fig) if drawn is None else drawn
    return ([f"no y label: {p}" for p in unlabelled_panels(fig)] + [f"raw column label {x!r}" for x in raw_column_labels(fig)]
            + legend_overlaps(fig, True) + tick_overlaps(fig, drawn) + hidden_curves(fig))


def _hidden_pairs(fig):
    """(panel index, axes, lower line, upper line) for each line drawn over an identical line of the same axes
    with the same style and marker; lazily, so a caller that restyles the upper line is seen by later pairs."""
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        lines = [ln for ln in ax.get_lines() if ln.get_visible() and len(ln.get_xydata()) > 2]
        for a in range(len(lines)):
            for b in range(a + 1, len(lines)):
                la, lb = lines[a], lines[b]
                xa, xb = (la.get_data_3d(), lb.get_data_3d()) if ax.name == "3d" else \
                    (la.get_data(orig=False), lb.get_data(orig=False))
                same = all(np.shape(p) == np.shape(q) and np.allclose(np.asarray(p, float), np.asarray(q, float),
                                                                      rtol=1e-9, atol=1e-12) for p, q in zip(xa, xb))
                if same and la.get_linestyle() == lb.get_linestyle() and la.get_marker() == lb.get_marker():
                    yield i, ax, la, lb


def hidden_curves(fig) -> list[str]:
    """Lines drawn over an identical line of the same axes with the same style and width (the lower one hidden)."""
    return [f"{ax.get_title() or f'panel {i + 1}'}: {lb.get_label()!r} hides {la.get_label()!r}"
            for i, ax, la, lb in _hidden_pairs(fig)]


# ------------------------------------------------------------------------------ the layout every report gets

LEGEND_PLACES = ("upper right", "upper left", "lower left", "lower right", "center right", "center left",
                 "upper center", "lower center")


def _legend_hits(ax, leg, renderer, box=None) -> int:
    """How many of the axes' data boxes inside the axes the legend's box (default: as drawn) covers."""
    box = leg.get_window_extent(renderer) if box is None else box
    ext = _data_extents(ax, renderer)
    return int(np.count_nonzero(_overlapping(ext, box) & _overlapping(ext, ax.get_window_extent(renderer))))


def tidy_figure(fig):
    """The figure laid out so the figure check passes where layout alone can do it (every study's figures go
    through check_figures, which calls this before saving):
    - an axes legend over its data moves to the first corner or side of the axes where it covers none, else
      below the axes in two columns (the layout makes room; the saved PNG is cropped to everything drawn);
    - a figure legend over data moves below the panels;
    - a curve drawn over an identical one with the same style is drawn dashed (its legend entry too), so both
      show;
    - an axis whose tick labels overlap gets fewer ticks (matplotlib's MaxNLocator, 5 down to 2 bins).
    Returns fig."""
    from matplotlib.ticker import FixedLocator, MaxNLocator

    for _, ax, la, lb in _hidden_pairs(fig):  # hidden identical curves: the upper one dashed (before the drawing:
        lb.set_linestyle((0, (4, 3)) if la.get_linestyle() != "--" else ":")  # a dash moves no text nor data)
        leg = ax.get_legend()
        for h, t in zip(getattr(leg, "legend_handles", []) if leg else [], leg.get_texts() if leg else []):
            if t.get_text() == lb.get_label() and hasattr(h, "set_linestyle"):
                h.set_linestyle(lb.get_linestyle())
    drawn = figure_drawing(fig)  # the one drawing, at the figure's dpi (check_figures: the report's)
    renderer = fig.canvas.get_renderer()
    moved_out = False
    pending = {}  # overlapping tick labels: fewer ticks. axis -> the bin counts left to try
    for ax in fig.axes:
        if not ax.get_visible() or (not ax.axison and ax.name != "3d"):
            continue
        for axis in [ax.xaxis, ax.yaxis] + ([ax.zaxis] if ax.name == "3d" else []):
            if axis.get_scale() != "linear" or not hasattr(axis.get_major_locator(), "tick_values"):
                continue
            if isinstance(axis.get_major_locator(), FixedLocator):  # categories: their ticks are the data
                continue
            pending[axis] = [5, 4, 3, 2]
    while pending:  # every axis checked on one drawing, the crowded ones thinned together, drawn again, checked
        for axis, left in list(pending.items()):  # (issue 24: one drawing per axis and step before)
            boxes = [box.shrunk(0.9, 0.9) for box in _drawn_tick_labels(axis, drawn)]
            if not left or not any(p.overlaps(q) for k, p in enumerate(boxes) for q in boxes[k + 1:]):
                del pending[axis]
            else:
                axis.set_major_locator(MaxNLocator(left.pop(0)))
        if pending:  # the axes just thinned: drawn again, then checked again (the last drawing is the current one)
            drawn = draw_figure(fig)
    for _pass in range(3):  # a legend moved out re-lays the panels, which can put another legend over data
        moved = False
        for ax in fig.axes:
            leg = ax.get_legend() if ax.get_visible() and ax.name != "3d" else None
            if leg is None or not leg.get_visible() or not _legend_hits(ax, leg, renderer):
                continue
            moved = fig.stale = True  # stale: said here too (a legend of an unpickled figure does not tell it)
            for place in LEGEND_PLACES:
                leg.set_loc(place)
                leg.set_bbox_to_anchor(None)
                if not _legend_hits(ax, leg, renderer):
                    break
            else:  # below the panel, under its x label (the layout then makes room; panels keep their width)
                leg.set_loc("upper center")
                leg.set_bbox_to_anchor((0.5, -0.2), transform=ax.transAxes)
                leg.set_ncols(max(leg._ncols, 2))  # (set_ncols does not mark the legend changed: fig.stale above)
                moved_out = True
        if not moved:
            break
        if moved_out and fig.get_layout_engine() is None:
            fig.tight_layout()
            draw_figure(fig)
    axes2d = [ax for ax in fig.axes if ax.get_visible() and ax.name != "3d"]
    for leg in fig.legends:
        box = leg.get_window_extent(renderer)
        if any(_overlapping(_data_extents(ax, renderer), box).any() for ax in axes2d):
            leg.set_loc("upper center")
            leg.set_bbox_to_anchor((0.5, 0.0), transform=fig.transFigure)
            moved_out = fig.stale = True
    if moved_out and fig.get_layout_engine() is None:
        fig.tight_layout()
    return fig
