"""A finished sweep's summary: DIR/summary.md (worst cases) and DIR/summary.png (trade-off curves).

summary.md lists, per numeric result, the largest and smallest value over the ok points and the
parameters of the point that attains it, plus the error rows' messages (grouped). summary.png
plots the task's headline results against the first swept parameter, one line per value of the
second grid axis (up to 8) and the worst case (maximum) over every other axis.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

from ..report import markdown_table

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
    for c in plan.columns:
        vals = [(r[c], r) for r in ok if isinstance(r.get(c), (int, float)) and not isinstance(r.get(c), bool)
                and math.isfinite(r[c])]
        if not vals:
            continue
        hi = max(vals, key=lambda t: t[0])
        lo = min(vals, key=lambda t: t[0])
        where = (lambda r: ", ".join(f"{a}={r[a]:g}" if isinstance(r[a], float) else f"{a}={r[a]}" for a in axes)
                 or f"point {r['point']}")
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


def summary_figure(plan, rows: list[dict]):
    """The headline results against the swept parameters (None when nothing is swept or numeric)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes_names = swept(plan)
    cols = headline_columns(plan)
    ok = [r for r in rows if r["status"] == "ok"]
    if not axes_names or not cols or not ok:
        return None
    x = axes_names[0]
    grid_rest = [a for a in plan.config.grid if a != x]
    group = grid_rest[0] if grid_rest and len({r[grid_rest[0]] for r in rows}) <= MAX_LINES else None
    xs_all = [r[x] for r in rows]
    categorical = not numeric(xs_all)
    order = list(dict.fromkeys(xs_all))
    n = len(cols)
    ncol = min(n, 3)
    nrow = math.ceil(n / ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.4 * nrow), squeeze=False)
    for ax, c in zip(axs.flat, cols):
        groups = sorted({r[group] for r in ok}, key=str) if group else [None]
        for g in groups:
            pts: dict = {}
            for r in ok:
                if group and r[group] != g:
                    continue
                v = r.get(c)
                if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                    pts[r[x]] = max(pts.get(r[x], -math.inf), v)  # worst case over the other axes
            if not pts:
                continue
            keys = [k for k in order if k in pts]
            xv = [order.index(k) for k in keys] if categorical else keys
            style = "o" if plan.config.random and x in plan.config.random else "o-"
            ax.plot(xv, [pts[k] for k in keys], style, ms=3, label=None if g is None else f"{group} = {g:g}"
                    if isinstance(g, float) else f"{group} = {g}")
        if categorical:
            ax.set_xticks(range(len(order)), [str(o) for o in order], rotation=30, fontsize=7)
        ax.set_xlabel(x)
        ax.set_ylabel(c)
        ax.grid(alpha=0.3)
        if group:
            ax.legend(fontsize=6)
    for ax in list(axs.flat)[n:]:
        ax.set_visible(False)
    errors = len(rows) - len(ok)
    fig.suptitle(f"{plan.task.name}: worst case over the other axes"
                 + (f"; {errors} error point(s) not drawn" if errors else ""), fontsize=9)
    fig.tight_layout()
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
