"""Benchmark: what the study figures cost to render (issue 24), this checkout against another one, interleaved.

    python benchmarks/bench_figures.py [--base /path/to/other/checkout] [--studies lan,bones] [--repeats 3]
    python benchmarks/bench_figures.py --dpi 80 --studies lan   # this checkout at another dpi (is a lower one cheaper?)

Step 1, once (kept in --figures DIR, default /tmp/exo-opt-bench-figures): every study is run once here (a study
with PARTS: its parts, then its write; the others: the whole study) and each figure it hands to
`plots.check_figures` is pickled as it comes (laid out by the study's own code, before tidy_figure). The study
code builds the same figures in either checkout; only their rendering is compared.
Step 2: per repeat and study, a fresh process per checkout (this one, then --base, alternating which goes first)
unpickles the study's figures and renders them as a report does: `check_figures` (with
EXO_OPT_CHECK_FIGURES unset, as `exo-opt study` runs) then `report_writer.save_png` of each. Printed per study:
the CPU seconds of that rendering (medians and ranges over the repeats) and the number of `Figure.draw` calls.

Writes nothing under reports/. The PNGs of the first repeat are kept in DIR/png-this and DIR/png-base; with --base
the last line says how many are byte- and pixel-identical between the two (decoded: size, mode, dpi, every pixel).
No test guards these times.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _env(root: Path) -> dict:
    env = dict(os.environ, MPLBACKEND="Agg", EXO_OPT_NO_PROGRESS="1", PYTHONPATH=str(root))
    env.pop("EXO_OPT_CHECK_FIGURES", None)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # as exo_opt.cli sets them
        env.setdefault(var, "1")
    return env


def _capture(name: str, target: Path) -> None:
    """In a fresh process of this checkout: run study `name` once, pickle the figures check_figures gets."""
    from exo_opt import plots
    from exo_opt.studies import runner

    figures = {}
    check = plots.check_figures

    def capture(figs, *args, **kwargs):
        for stem, fig in figs.items():
            figures[stem] = pickle.dumps(fig)
        return check(figs, *args, **kwargs)

    plots.check_figures = capture
    out = target.parent / f"capture-{name}"
    parts = runner.study_parts(name)
    if parts:
        results = {}
        for p in parts:
            value, _, _, error = runner._task("part", name, str(out), p)
            if error:
                raise SystemExit(error)
            results[p] = value
        _, _, _, error = runner._task("write", name, str(out), results)
    else:
        _, _, _, error = runner._task("run", name, str(out))
    if error:
        raise SystemExit(error)
    target.write_bytes(pickle.dumps(figures))


def _render(pickled: Path, out: str, dpi: str = "-") -> None:
    """In a fresh process of the checkout on PYTHONPATH: render the pickled figures as write_report does; print
    {"cpu", "wall", "draws", "figures"} as JSON."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from exo_opt import plots, report_writer

    draws = [0]
    draw = Figure.draw

    def counted(self, renderer):
        draws[0] += 1
        return draw(self, renderer)

    Figure.draw = counted
    figures = {stem: pickle.loads(raw) for stem, raw in pickle.loads(pickled.read_bytes()).items()}
    if out != "-":
        Path(out).mkdir(parents=True, exist_ok=True)
    c, w = time.process_time(), time.perf_counter()
    at = {} if dpi == "-" else {"dpi": float(dpi)}  # --dpi: this checkout only (check_figures takes it)
    plots.check_figures(figures, **at)
    for stem, fig in figures.items():
        report_writer.save_png(fig, Path(out) / f"{stem}.png" if out != "-" else __import__("io").BytesIO(), **at)
        plt.close(fig)
    print(json.dumps({"cpu": time.process_time() - c, "wall": time.perf_counter() - w, "draws": draws[0],
                      "figures": len(figures)}))


def render(root: Path, pickled: Path, out: str, dpi: str = "-") -> dict:
    here = Path(__file__).resolve()
    done = subprocess.run([sys.executable, str(here), "--render", str(pickled), out, dpi], env=_env(root),
                          capture_output=True, text=True, cwd=str(root))
    if done.returncode != 0:
        raise SystemExit(f"rendering {pickled.name} with {root} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--capture":
        _capture(argv[1], Path(argv[2]))
        return 0
    if argv and argv[0] == "--render":
        _render(Path(argv[1]), argv[2], argv[3] if len(argv) > 3 else "-")
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, default=None, help="another checkout to compare with (e.g. the main branch)")
    ap.add_argument("--studies", default=None, help="comma-separated study names (default: all)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dpi", type=float, default=None,
                    help="render this checkout's figures at this dpi (default: the reports' REPORT_DPI); not with --base")
    ap.add_argument("--figures", type=Path, default=Path("/tmp/exo-opt-bench-figures"),
                    help="where the pickled figures are kept (made on first use)")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from exo_opt.studies import studies

    names = args.studies.split(",") if args.studies else list(studies())
    args.figures.mkdir(parents=True, exist_ok=True)
    here = Path(__file__).resolve()
    for name in names:
        target = args.figures / f"{name}.pkl"
        if not target.exists():
            print(f"  capturing {name}'s figures (runs the study once)...", flush=True)
            done = subprocess.run([sys.executable, str(here), "--capture", name, str(target)], env=_env(ROOT),
                                  capture_output=True, text=True, cwd=str(ROOT))
            if done.returncode != 0:
                raise SystemExit(f"capturing {name} failed:\n{done.stderr[-3000:]}")
    if args.dpi is not None and args.base:
        raise SystemExit("--dpi: without --base (the other checkout's check_figures may not take a dpi)")
    dpi = "-" if args.dpi is None else str(args.dpi)
    trees = {"this": ROOT} | ({"base": args.base.resolve()} if args.base else {})
    print(f"bench_figures: {os.cpu_count()} CPUs, {args.repeats} repeat(s), load average "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}; this = {ROOT}"
          + (f", base = {trees['base']}" if args.base else "") + (f", at {args.dpi:g} dpi" if args.dpi else ""))
    head = f"  {'study':12s} {'figs':>4s}" + "".join(f" {t + ' CPU s (range)':>24s} {t + ' draws':>11s}" for t in trees)
    print(head + ("   this/base" if args.base else ""))
    totals = {t: 0.0 for t in trees}
    for name in names:
        runs = {t: [] for t in trees}
        for r in range(args.repeats):
            order = list(trees) if r % 2 == 0 else list(reversed(trees))
            for t in order:
                out = str(args.figures / f"png-{t}" / name) if r == 0 else "-"
                runs[t].append(render(trees[t], args.figures / f"{name}.pkl", out, dpi))
        line = f"  {name:12s} {runs['this'][0]['figures']:4d}"
        med = {}
        for t in trees:
            cpu = [x["cpu"] for x in runs[t]]
            med[t] = statistics.median(cpu)
            totals[t] += med[t]
            line += f" {med[t]:8.2f} ({min(cpu):5.2f}-{max(cpu):5.2f})      {runs[t][0]['draws']:11d}"
        if args.base:
            line += f"   {med['this'] / med['base']:9.2f}x"
        print(line, flush=True)
    line = f"  {'all (sum)':12s} {'':4s}" + "".join(f" {totals[t]:8.2f}{'':15s} {'':11s}" for t in trees)
    if args.base:
        line += f"   {totals['this'] / totals['base']:9.2f}x"
    print(line)
    if args.base:
        print("  " + _compare_pngs(args.figures / "png-this", args.figures / "png-base", names))
    return 0


def _compare_pngs(this: Path, base: Path, names: list) -> str:
    """How many of the first repeat's PNGs are byte-identical and pixel-identical (decoded: size, mode, dpi and every
    pixel) between the two checkouts, naming the ones whose pixels differ."""
    import numpy as np
    from PIL import Image

    total = same_bytes = same_pixels = 0
    differ = []
    for name in names:
        for a in sorted((this / name).glob("*.png")):
            b = base / name / a.name
            total += 1
            if b.exists() and a.read_bytes() == b.read_bytes():
                same_bytes += 1
                same_pixels += 1
                continue
            with Image.open(a) as A, Image.open(b) as B:
                if A.size == B.size and A.mode == B.mode and A.info.get("dpi") == B.info.get("dpi") and \
                        np.array_equal(np.asarray(A), np.asarray(B)):
                    same_pixels += 1
                else:
                    differ.append(f"{name}/{a.name}")
    return (f"PNGs this against base: {same_pixels} of {total} pixel-identical ({same_bytes} byte-identical)"
            + (f"; pixels differ: {', '.join(differ)}" if differ else ""))


if __name__ == "__main__":
    sys.exit(main())
