"""A finished sweep's summary: DIR/summary.md (worst cases) and DIR/summary.png (trade-off curves).

summary.md lists, per numeric result, the largest and smallest value over the ok points and the
parameters of the point that attains it, plus the error rows' messages (grouped). summary.png
plots the task's headline results against every swept parameter, grid and random (`summary_figure`).
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

from ..report_writer import markdown_table

MAX_PANELS = 8
MAX_LINES = 8


def swept(plan) -> list[str]:
    cfg = plan.config
    return [*cfg.grid, *cfg.random]


def headline_columns(plan) -> list[str]:
    """The headline patterns expanded against the result columns ("{j}" matches any joint label)."""
    import re

    out = []
    for pattern in plan.headline:
        rx = re.compile("^" + re.escape(pattern).replace(r"\{j\}", r"(.+)") + "$")
        out += [c for c in plan.columns if rx.match(c) and c not in out]
    return out[:MAX_PANELS]


def numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values if v is not None)


def worst_cases(plan, rows: list[dict]) -> list[tuple]:
    """(result, max, point params at max, min, point params at min) per numeric result column."""
    ok = [r for r in rows if r["status"] == "ok"]
    axes = swept(plan)
    out = []
    where = (lambda r: ", ".join(f"{a}={r[a]:g}" if isinstance(r[a], float) else f"{a}={r[a]}" for a in axes)
             or f"point {r['point']}")
    for c in plan.columns:  # one pass per column; the first row attaining the maximum (minimum), as max() and min()
        hi = lo = None
        for r in ok:
            v = r.get(c)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                continue
            if hi is None:
                hi = lo = (v, r)
            elif v > hi[0]:
                hi = (v, r)
            elif v < lo[0]:
                lo = (v, r)
        if hi is not None:
            out.append((c, hi[0], where(hi[1]), lo[0], where(lo[1])))
    return out


def summary_markdown(plan, rows: list[dict], seconds: float | None = None) -> str:
    ok = sum(r["status"] == "ok" for r in rows)
    cfg = plan.config
    lines = [f"# Sweep `{plan.task.name}` on `{Path(plan.model).name}`", "",
             cfg.description or plan.task.summary, "",
             f"{len(rows)} points ({ok} ok, {len(rows) - ok} error)"
             + (f" in {seconds:.1f} s" if seconds is not None else "") + "; swept: "
             + (", ".join(swept(plan)) or "nothing") + ".", "", "## Worst cases (ok points)", ""]
    wc = worst_cases(plan, rows)
    varying = [(c, f"{hi:.6g}", at_hi, f"{lo:.6g}", at_lo) for c, hi, at_hi, lo, at_lo in wc if hi != lo]
    constant = [f"{c} = {hi:.6g}" for c, hi, _, lo, _ in wc if hi == lo]
    lines.append(markdown_table(["result", "max", "at", "min", "at"], varying) if varying else "no varying numeric result")
    if constant:
        lines += ["", "The same at every ok point: " + "; ".join(constant) + "."]
    errors = Counter(r["error"] for r in rows if r["status"] == "error")
    if errors:
        lines += ["", "## Error rows", "", markdown_table(["points", "message"], [(n, m) for m, n in
                                                                                 errors.most_common(10)])]
    return "\n".join(lines) + "\n"


MAX_RESULTS = 4  # headline results per swept axis (columns of the figure)


def prepare_figure() -> None:
    """Import what summary_figure draws with (matplotlib with Agg, pyplot, exo_opt.plots: ~0.5-1 s of CPU, most of
    a 100-point sweep's summary), so that a pool's parent, idle while its workers run, does it then rather than
    after the last point (runner.execute's idle)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    from .. import plots  # noqa: F401


def summary_figure(plan, rows: list[dict]):
    """The headline results against every swept parameter (None when nothing is swept or numeric).

    One row of panels per swept axis, grid and random alike, one column per headline result (up to
    MAX_RESULTS): a grid axis shows the worst case (maximum) and the least (minimum) of the result over
    every other axis at each of its values; a random axis shows every ok point; a categorical axis (strings)
    is drawn as categories, markers without joining lines. Axis labels come from the quantity names
    (exo_opt.plots.quantity_label: 'peak τ shoulder (N·m)', not the column name); one legend below the panels.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import STYLE, cached_text_layout, quantity_label

    axes_names = swept(plan)
    cols = headline_columns(plan)[:MAX_RESULTS]
    ok = [r for r in rows if r["status"] == "ok"]
    if not axes_names or not cols or not ok:
        return None
    random_axes = set(plan.config.random)
    nrow, ncol = len(axes_names), len(cols)
    with plt.rc_context(STYLE):
        fig, axs = plt.subplots(nrow, ncol, figsize=(3.9 * ncol, 3.0 * nrow + 0.6), squeeze=False)
        for i, x in enumerate(axes_names):
            xs_all = [r[x] for r in rows]
            categorical = not numeric(xs_all)
            order = sorted(dict.fromkeys(xs_all), key=lambda v: (str(type(v)), v)) if not categorical \
                else list(dict.fromkeys(xs_all))
            for j, c in enumerate(cols):
                ax = axs[i, j]
                pts = [(r[x], r.get(c)) for r in ok if isinstance(r.get(c), (int, float))
                       and not isinstance(r.get(c), bool) and math.isfinite(r.get(c))]
                if x in random_axes and not categorical:
                    ax.plot([p for p, _ in pts], [v for _, v in pts], "o", ms=3, alpha=0.6, color="C0",
                            label="every point (random draw)")
                else:
                    hi: dict = {}
                    lo: dict = {}
                    for k, v in pts:
                        hi[k] = max(hi.get(k, -math.inf), v)
                        lo[k] = min(lo.get(k, math.inf), v)
                    keys = [k for k in order if k in hi]
                    xv = [order.index(k) for k in keys] if categorical else keys
                    line = "o" if categorical else "o-"
                    ax.plot(xv, [hi[k] for k in keys], line, ms=4, color="C3", label="worst (max over the other axes)")
                    if any(lo[k] != hi[k] for k in keys):
                        ax.plot(xv, [lo[k] for k in keys], "s" if categorical else "s--", ms=3, color="C0",
                                label="least (min over the other axes)")
                    if categorical:
                        ax.set_xticks(range(len(order)), [str(o) for o in order], rotation=30, ha="right")
                        ax.set_xlim(-0.5, len(order) - 0.5)
                ax.set_xlabel(quantity_label(x) + (" (categories)" if categorical else ""))
                ax.set_ylabel(quantity_label(c))
        handles: dict = {}
        for ax in axs.flat:
            for h, label in zip(*ax.get_legend_handles_labels()):
                handles.setdefault(label, h)
        errors = len(rows) - len(ok)
        fig.suptitle(f"{plan.task.name} on {Path(plan.model).name}: every swept axis"
                     + (f"; {errors} error point(s) not drawn" if errors else ""))
        with cached_text_layout():  # the tight layout measures each axis's ticks once, each text laid out once (the
            fig.tight_layout(rect=(0, 0.6 / (3.0 * nrow + 0.6), 1, 1))  # same boxes: exo_opt.plots)
        fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=len(handles), frameon=False)
    return fig


def write_summary(outcome) -> None:
    """DIR/summary.md and DIR/summary.png of a complete sweep, written together or not at all (files.write_files_atomic)."""
    from ..files import write_files_atomic
    from ..plots import figure_bytes

    out = outcome.out_dir
    files = [(out / "summary.md", summary_markdown(outcome.plan, outcome.rows, outcome.stats.seconds).encode("utf-8"))]
    fig = summary_figure(outcome.plan, outcome.rows)
    if fig is not None:
        files.append((out / "summary.png", figure_bytes(fig, out / "summary.png", dpi=100)))
    write_files_atomic(files)
