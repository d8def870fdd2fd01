"""The figure check (exo_opt.plots.figure_problems): labels from quantity names, legends off the data, tick
labels apart, no curve hidden under an identical one - on the figures the project writes.

The checks are first shown to catch each fault on a figure made to have it; then they are run on the figures
of the design report (planar arm: design, torques, sizing, front), a sweep summary with a grid, a categorical
and a random axis, glowinski's variant / timing / population figures and the timing study's pareto figure
(on fewer settings than the study: the layout, not the numbers, is checked). `EXO_OPT_CHECK_FIGURES=1
exo-opt study NAME` applies the same checks to every figure of a study when it is written.
"""

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from exo_opt import plots

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "examples" / "planar_arm" / "planar_arm.toml"


def test_quantity_labels_from_column_names():
    assert plots.quantity_label("peak_tau_joint2_Nm") == "peak τ joint2 (N·m)"
    assert plots.quantity_label("body_mass_kg") == "body mass (kg)"
    assert plots.quantity_label("peak_acc_z4_rad_s2") == "peak acc z4 (rad/s²)"
    assert plots.quantity_label("peak_abs_tau") == "peak |τ|"
    assert plots.quantity_label("height_m") == "height (m)"
    assert plots.quantity_label("subject") == "subject"


def test_each_check_catches_its_fault():
    fig, ax = plt.subplots()
    x = np.linspace(0, 1, 50)
    ax.plot(x, 1 - x, label="a line through the upper left corner")
    ax.set_xlabel("peak_tau_joint2_Nm"), ax.set_ylabel("y (m)")
    ax.legend(loc="upper left")  # the line runs through the upper left: covered
    assert plots.legend_overlaps(fig) and plots.raw_column_labels(fig) == ["peak_tau_joint2_Nm"]
    ax.get_legend().remove()
    plots.legend_outside(ax)
    fig.tight_layout()
    assert plots.legend_overlaps(fig) == []
    ax.plot(x, 1 - x, label="the same data, same style")
    assert plots.hidden_curves(fig)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.set_xticks(np.arange(30), [f"label {i}" for i in range(30)])
    ax.set_ylabel("y")
    assert plots.tick_overlaps(fig)
    plt.close(fig)
    fig = plt.figure(figsize=(6, 4))
    ax3 = fig.add_subplot(projection="3d")  # 3-D tick labels: boxes as drawn
    for lim in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        lim(-0.8, 0.8)
    ax3.set_xticks(np.linspace(-0.8, 0.8, 17))
    assert any("x tick labels overlap" in p for p in plots.tick_overlaps(fig))
    plt.close(fig)


def clean(figs: dict) -> dict:
    out = {name: plots.figure_problems(f) for name, f in figs.items()}
    for f in figs.values():
        plt.close(f)
    return {k: v for k, v in out.items() if v}


def test_design_report_figures():
    from exo_opt.api import load_design
    from exo_opt import design_report as dr
    from exo_opt.actuators.operating_points import sizing_operating_points
    from exo_opt.plots import sizing_figure, torques_figure

    design = load_design(PLANAR)
    figs = {"design": dr.design_figure(design)}
    kinds = design.plant().joint_kinds
    for m in design.motions:
        _, ts, tm = dr.motion_torques(design, m)
        figs[m.name] = torques_figure(ts, kinds, tm.limits.lower, tm.limits.upper, tm.limits.velocity, tm.limits.torque, "t")
    obj, result, drive_sets, bases = dr.sizing(design)
    figs["sizing"] = sizing_figure(sizing_operating_points(design, result, list(design.motions), drive_sets, 401, bases))
    front = dr.duration_front(design, drive_sets, scales=(0.6, 1.0, 1.5))
    figs["front"] = dr.front_figure(front, design.name, obj["total_mass_kg"])
    assert clean(figs) == {}


def test_sweep_summary_plots_every_axis_with_quantity_labels(tmp_path):
    from exo_opt.devices import plan_for
    from exo_opt.sweeps import run_sweep
    from exo_opt.sweeps.summary import summary_figure

    cfg = tmp_path / "mc.toml"
    cfg.write_text(f'[sweep]\ntask = "torques"\nmodel = "{PLANAR}"\n'
                   '[sweep.grid]\nmotion = ["raise", "reach"]\nsamples = [21, 41]\n'
                   '[sweep.random]\nn = 6\nseed = 3\npayload_kg = { uniform = [0.5, 2.0] }\n')
    plan = plan_for(cfg)
    outcome = run_sweep(plan, tmp_path / "o", 1, None, False, progress=False)
    assert outcome.ok == len(plan.points) == 24
    fig = summary_figure(plan, outcome.rows)
    xlabels = [ax.get_xlabel() for ax in fig.axes if ax.get_visible()]
    for axis in ("motion", "samples", "payload (kg)"):  # every swept axis, grid and random
        assert any(label.startswith(axis) for label in xlabels), (axis, xlabels)
    assert not any("_Nm" in ax.get_ylabel() or "_" in ax.get_xlabel() for ax in fig.axes)
    cat = [ax for ax in fig.axes if "(categories)" in ax.get_xlabel()]  # motion: categories, no joining line
    assert cat and all(line.get_linestyle() in ("None", "none", "") for ax in cat for line in ax.get_lines())
    assert clean({"summary": fig}) == {}


def test_glowinski_figures_pass_the_check():
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.devices.glowinski9 import study

    design = dev.design()
    figs = {}
    for m in design.motions:
        arm, exo = (dev.torques_for_motion(m.name, exo=e, samples=study.SAMPLES) for e in (False, True))
        figs[f"{m.name}_fig"] = study.variant_figure(m, arm, exo, study._paths(exo.q))
    figs["timing"] = study.timing_figure(study.timing_cases())
    figs["population"] = study.population_figure(study.population())
    assert clean(figs) == {}


def test_timing_pareto_legend_is_off_the_data(monkeypatch):
    from exo_opt.devices.glowinski9 import timing_study as ts

    for name, value in (("DURATIONS", (1.5, 2.0)), ("ACCELERATIONS", (6.0,)), ("LOOP_DURATIONS", (2.0,)),
                        ("OPTIMAL_DURATIONS", ())):
        monkeypatch.setattr(ts, name, value)
    assert clean({"pareto": ts.pareto_figure(ts.compute())}) == {}


def test_tidy_figure_moves_a_legend_off_data_dashes_a_hidden_curve_and_thins_ticks():
    # the layout step every study's figures get (plots.check_figures -> tidy_figure): a figure that fails the
    # check on each count passes it after tidy_figure, and its data is untouched
    fig, (a, b) = plt.subplots(1, 2, figsize=(6, 3))
    x = np.linspace(0, 1, 200)
    for k in range(6):  # lines filling the panel: no corner is free, the legend goes below
        a.plot(x, np.full_like(x, k) + 0.3 * np.sin(8 * x + k), label=f"curve {k}")
    a.plot(x, np.full_like(x, 5) + 0.3 * np.sin(8 * x + 5), label="same as curve 5")
    a.legend(loc="center")
    a.set_ylabel("y (m)")
    b.plot(x * 1e6, x, label="b")
    b.xaxis.set_major_locator(plt.MaxNLocator(40))  # crowded tick labels
    b.set_ylabel("y (m)")
    before = plots.figure_problems(fig)
    assert any("legend" in p for p in before) and any("hides" in p for p in before)
    assert any("tick labels overlap" in p for p in before)
    data = [ln.get_xydata().copy() for ax in fig.axes for ln in ax.get_lines()]
    plots.tidy_figure(fig)
    assert plots.figure_problems(fig) == []
    assert all(np.array_equal(d, ln.get_xydata()) for d, ln in zip(data, [ln for ax in fig.axes for ln in ax.get_lines()]))
    plt.close(fig)


def test_every_figure_the_tests_build_passes_after_check_figures(monkeypatch):
    # the study path: check_figures in EXO_OPT_CHECK_FIGURES=1 mode on the design report's figures (sessions,
    # springs and the transparency front included) raises nothing
    from exo_opt.api import load_design
    from exo_opt import design_report as dr

    monkeypatch.setenv("EXO_OPT_CHECK_FIGURES", "1")
    design = load_design(PLANAR)
    obj, result, drive_sets, bases = dr.sizing(design)
    front = dr.transparency_front(drive_sets, bases)
    figs = {"front_transparency": dr.transparency_figure(front, design.name),
            "front": dr.front_figure(dr.duration_front(design, drive_sets, scales=(0.6, 1.0)), design.name,
                                     obj["total_mass_kg"])}
    assert plots.check_figures(figs) is figs
    for f in figs.values():
        plt.close(f)


@pytest.mark.parametrize("study", ["cramer", "bones", "ntu4"])
def test_quick_studies_figures_pass_the_full_check(study, tmp_path, monkeypatch):
    # the check mode of check_figures (every check, not only y labels) on real study figures: the three studies
    # that run in seconds (lan, timing, glowinski9 and sweeps take 1-3 min each; run by hand, see i25's notes)
    from exo_opt.cli import main

    monkeypatch.setenv("EXO_OPT_CHECK_FIGURES", "1")
    assert main(["study", study, "--out", str(tmp_path), "--jobs", "1"]) == 0
    assert list((tmp_path / study).glob("*.png"))


@pytest.mark.own_figures
@pytest.mark.parametrize("kind", ["2d", "3d"])
def test_the_check_on_save_finds_what_the_full_check_finds_and_keeps_the_bytes(tmp_path, kind):
    # tests/conftest.py checks every figure a test saves on the save's own drawing (no drawing of its own): it
    # finds the same problems as figure_problems drawing the figure itself, and the file is byte for byte the
    # one the save writes unchecked (the dpi it sets while saving is the save's own)
    import matplotlib.pyplot as plt
    from conftest import checked_saver

    from exo_opt import plots, report_writer

    def figure():
        fig = plt.figure(figsize=(3.0, 2.2), dpi=72)
        ax = fig.add_subplot(projection="3d" if kind == "3d" else None)
        x = np.linspace(0.0, 1.0, 50)
        ax.plot(x, x * x, *([x] if kind == "3d" else []), label="a legend over the data")
        ax.legend(loc="upper left")
        ax.set_xticks(x[::3], [f"{v:.5f}" for v in x[::3]])  # crowded tick labels; no y label
        return fig

    reference = figure()
    reference.dpi = 110  # the full check at the save's dpi (data points are 3-pixel boxes)
    expected = plots.figure_problems(reference)
    assert any("tick labels overlap" in p for p in expected) and any("no y label" in p for p in expected)
    for save, name in ((report_writer.save_png, "a.png"), (plots.rendered_figure, "b.png")):
        problems, target, plain = [], tmp_path / f"checked-{name}", tmp_path / f"plain-{name}"

        def write(fn, fig, path):
            out = fn(fig, path, 110)
            if isinstance(out, bytes):
                path.write_bytes(out)

        write(checked_saver(save, problems), figure(), target)
        write(save, figure(), plain)
        assert problems == [f"{target.name}: {'; '.join(expected)}"]
        assert target.read_bytes() == plain.read_bytes()


# ------------------------------------------------------------------------------ one drawing per figure (issue 24)


def _counting(fig) -> list:
    """A list that grows by one at every drawing of fig's canvas (matplotlib's draw_event)."""
    draws = []
    fig.canvas.mpl_connect("draw_event", lambda event: draws.append(1))
    return draws


def _two_panels(legend_loc="upper right", layout=None):
    fig, (a, b) = plt.subplots(1, 2, figsize=(6, 3), layout=layout)
    x = np.linspace(0, 1, 100)
    a.plot(x, x ** 0.1, label="rises")  # the upper left: the lower right is free
    a.legend(loc=legend_loc)
    a.set_ylabel("y (m)"), b.set_ylabel("z (m)")
    b.plot(x, np.sin(6 * x))
    return fig


@pytest.mark.parametrize("layout", [None, "constrained"])
def test_a_report_figure_is_drawn_once_and_saved_from_that_drawing(tmp_path, layout):
    # check_figures draws the figure at the report's dpi; the PNG comes from that drawing (no second draw), and it
    # is byte for byte the PNG of the same figure drawn afresh by the save
    from exo_opt import report_writer

    fig = _two_panels("lower right", layout)  # the legend is off the data: tidy_figure changes nothing
    draws = _counting(fig)
    plots.check_figures({"f": fig})
    assert fig.dpi == plots.REPORT_DPI and len(draws) == 1
    report_writer.save_png(fig, tmp_path / "once.png")
    assert len(draws) == 1
    fresh = _two_panels("lower right", layout)
    fresh.dpi = plots.REPORT_DPI
    fresh.canvas.draw()  # as tidy_figure's drawing: at the report's dpi
    fresh.stale = True  # drawn again by the save
    fresh_draws = _counting(fresh)
    report_writer.save_png(fresh, tmp_path / "fresh.png")
    assert len(fresh_draws) == 1
    if layout is None:  # constrained layout moves a panel by a pixel from one drawing to the next: not compared
        assert (tmp_path / "once.png").read_bytes() == (tmp_path / "fresh.png").read_bytes()
    plt.close(fig), plt.close(fresh)


def test_a_figure_changed_after_its_drawing_is_drawn_again(tmp_path):
    # the drawing is reused only while the figure is as drawn: a legend moved by tidy_figure, a legend or line added
    # afterwards, a figure legend moved, another dpi - each is seen by the checks and drawn again by the save
    from exo_opt import report_writer

    fig = _two_panels("upper left")  # over the data: tidy_figure moves it after its drawing
    draws = _counting(fig)
    plots.tidy_figure(fig)
    assert len(draws) == 1 and plots.current_drawing(fig) is None
    assert plots.figure_problems(fig) == [] and len(draws) == 2  # drawn again, as it is now
    assert plots.current_drawing(fig) is not None and plots.figure_problems(fig) == [] and len(draws) == 2
    ax = fig.axes[1]
    ax.legend(["a legend over the sine"], loc="center")
    assert any("covers" in p for p in plots.figure_problems(fig)) and len(draws) == 3
    fig.axes[1].get_legend().remove()
    x = np.linspace(0, 1, 100)
    fig.legend([fig.axes[0].lines[0]], ["figure legend"], loc="lower right")
    assert plots.figure_problems(fig) == [] and len(draws) == 4
    fig.legends[0].set_loc("upper left")  # a figure legend does not mark the figure changed: its own flag is seen
    assert plots.current_drawing(fig) is None
    plots.figure_problems(fig)
    assert len(draws) == 5
    fig.axes[0].plot(x, x ** 0.1, label="the same curve again")  # a hidden curve, no text moved
    assert any("hides" in p for p in plots.figure_problems(fig)) and len(draws) == 6
    fig.axes[0].lines[-1].remove()
    plots.figure_problems(fig)
    report_writer.save_png(fig, tmp_path / "a.png", dpi=90)  # another dpi: drawn at it
    assert len(draws) == 8 and plots.last_drawing(fig) is None  # (the dpi is put back)
    plt.close(fig)


def test_tick_labels_read_off_the_drawing_are_the_ones_the_axis_names():
    # tick_overlaps and tidy_figure read an axis's drawn tick labels from its major ticks, not from
    # Axis.get_ticklabels() (which recomputes the ticks and marks the figure changed): the same boxes, 2-D and 3-D
    figs = [_two_panels(), plt.figure(figsize=(4, 3))]
    ax3 = figs[1].add_subplot(projection="3d")
    ax3.plot([0, 1], [0, 2], [0, 3])
    ax3.set_xticks(np.linspace(0, 1, 11))
    for fig in figs:
        drawn = plots.draw_figure(fig)
        for ax in fig.axes:
            for axis in [ax.xaxis, ax.yaxis] + ([ax.zaxis] if ax.name == "3d" else []):
                read = plots._drawn_tick_labels(axis, drawn)
                named = [drawn[id(t)] for t in axis.get_ticklabels() if id(t) in drawn]
                assert read and sorted(map(tuple, (b.extents for b in read))) == \
                    sorted(map(tuple, (b.extents for b in named)))
        plt.close(fig)


def test_the_check_mode_refuses_the_same_bad_figures_on_the_reused_drawing(monkeypatch):
    # EXO_OPT_CHECK_FIGURES=1: check_figures measures tidy_figure's drawing (no drawing of its own) and still
    # refuses what layout cannot fix: category tick labels that overlap, a raw column name as a label
    monkeypatch.setenv("EXO_OPT_CHECK_FIGURES", "1")
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.set_xticks(np.arange(30), [f"label {i}" for i in range(30)])  # categories: tidy_figure leaves them
    ax.set_ylabel("peak_tau_joint2_Nm")
    draws = _counting(fig)
    with pytest.raises(ValueError, match=r"tick labels overlap.*|raw column label"):
        plots.check_figures({"f": fig})
    assert len(draws) == 1
    problems = plots.figure_problems(fig)  # the same problems as a fresh drawing's
    fig.stale = True
    assert plots.figure_problems(fig) == problems and len(draws) == 2
    assert any("tick labels overlap" in p for p in problems) and any("raw column label" in p for p in problems)
    plt.close(fig)


def test_crowded_axes_are_thinned_together_on_one_drawing():
    # tidy_figure checks every axis on one drawing and thins the crowded ones together: one drawing more per step
    # of MaxNLocator's bins (5, 4, 3, 2) however many axes are crowded, and none is left overlapping
    fig, axes = plt.subplots(1, 3, figsize=(7, 2.5))
    x = np.linspace(0, 1, 50)
    for ax in axes:
        ax.plot(x * 1e6, x)
        ax.xaxis.set_major_locator(plt.MaxNLocator(40))
        ax.set_ylabel("y (m)")
    fig.dpi = plots.REPORT_DPI
    assert sum("x tick labels overlap" in p for p in plots.figure_problems(fig)) == 3
    draws = _counting(fig)
    plots.tidy_figure(fig)  # figure_problems' drawing is the first; one more per step (three axes one at a time: 3x)
    steps = len(draws)
    assert 1 <= steps <= 4
    assert plots.tick_overlaps(fig) == [] and len(draws) == steps  # measured on tidy_figure's last drawing
    plt.close(fig)


def _text_figure():
    """Texts of every kind the caches see: tick labels, mathtext with rules (a fraction), rotated, multi-line,
    right-aligned, not anti-aliased, monospace, a legend, a 3-D axes."""
    fig = plt.figure(figsize=(7, 3.5), dpi=plots.REPORT_DPI)
    ax = fig.add_subplot(1, 2, 1)
    x = np.linspace(0, 1, 30)
    ax.plot(x, x ** 2, label=r"$\frac{a}{b}\,\tau_p$ line")
    ax.set_ylabel(r"$\sqrt{x^2}$ (N·m)"), ax.set_xlabel("t (s)")
    ax.text(0.1, 0.8, "rotated\ntwo lines", rotation=33, ha="right", fontsize=7)
    ax.text(0.5, 0.2, "not anti-aliased", antialiased=False, family="monospace")
    ax.legend(loc="lower right")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.plot([0, 1], [0, 2], [0, 3])
    ax3.set_zlabel("z (mm)")
    fig.tight_layout()  # inside the block: with the ticks computed once per axis
    return fig


def test_cached_text_layout_draws_the_same_pixels_and_puts_matplotlib_back():
    # the text caches (issue 24) hand back what matplotlib computes: a drawing made inside the block, first (filling
    # the caches) and again (from them), has the same pixels as matplotlib's own; after the block matplotlib's own
    # methods are in place again
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.text import Text

    from matplotlib.layout_engine import TightLayoutEngine

    methods = (Text._get_layout, RendererAgg.draw_text, RendererAgg._draw_text_glyphs_and_boxes,
               TightLayoutEngine.execute)
    plots._GLYPH_BITMAPS.clear(), plots._GLYPH_LAYOUTS.clear()
    plain = _text_figure()
    plain.canvas.draw()  # no cache: matplotlib alone
    expected = np.array(plain.canvas.buffer_rgba())
    with plots.cached_text_layout():
        assert Text._get_layout is not methods[0]
        for _ in ("first", "again"):
            fig = _text_figure()
            with plots.cached_text_layout():  # nested: still cached, nothing put back early
                plots.draw_figure(fig)
            assert RendererAgg.draw_text is not methods[1]
            assert np.array_equal(np.asarray(fig.canvas.buffer_rgba()), expected)
            plt.close(fig)
    assert (Text._get_layout, RendererAgg.draw_text, RendererAgg._draw_text_glyphs_and_boxes,
            TightLayoutEngine.execute) == methods
    assert len(plots._GLYPH_BITMAPS) > 50  # the glyphs were rendered through the cache
    plt.close(plain)


def test_cached_text_layout_sees_a_changed_text():
    # the layout is keyed on what it depends on: another string, size or rotation of the same Text is laid out anew
    fig, ax = plt.subplots()
    t = ax.text(0.5, 0.5, "short")
    with plots.cached_text_layout():
        renderer = fig.canvas.get_renderer()
        boxes = [t.get_window_extent(renderer).bounds]
        for change in (lambda: t.set_text("a much longer text"), lambda: t.set_fontsize(20),
                       lambda: t.set_rotation(90), lambda: t.set_ha("right")):
            change()
            boxes.append(t.get_window_extent(renderer).bounds)
    assert len(set(boxes)) == len(boxes)
    plain = t.get_window_extent(renderer).bounds  # the last one, measured by matplotlib itself
    assert plain == boxes[-1]
    plt.close(fig)


def test_ticks_computed_once_per_drawing_are_matplotlibs_ticks():
    # plots._ticks_once (issue 24) reuses an axis's ticks inside one drawing while their key holds: a figure with
    # constrained layout drawn with it has matplotlib's pixels, and new limits or a moved axes inside the block get
    # new ticks (the key), the ones matplotlib computes
    from matplotlib.axis import Axis

    def figure():
        fig, axes = plt.subplots(1, 2, figsize=(6, 3), layout="constrained", sharey=True)
        for ax in axes:
            ax.plot(np.linspace(0, 7, 20), np.linspace(-3, 40, 20))
            ax.set_xlabel("t (s)"), ax.set_title("panel")
        axes[0].set_ylabel("y (m)")
        return fig

    plain = figure()
    plain.canvas.draw()
    fig = figure()
    original = Axis._update_ticks
    plots.draw_figure(fig)
    assert Axis._update_ticks is original
    assert np.array_equal(np.asarray(fig.canvas.buffer_rgba()), np.asarray(plain.canvas.buffer_rgba()))
    ax = fig.axes[0]
    labels = lambda: [t.label1.get_text() for t in ax.xaxis._update_ticks()]  # noqa: E731
    with plots._ticks_once():
        before = labels()
        assert labels() == before
        ax.set_xlim(0, 500)
        after = labels()
        ax.set_position([0.1, 0.1, 0.1, 0.8])  # narrower: fewer ticks fit
        narrow = labels()
    assert after != before and narrow != after
    assert narrow == labels()  # matplotlib's own, outside the block
    ax.set_position(plain.axes[0].get_position())
    ax.set_xlim(plain.axes[0].get_xlim())
    with plots._ticks_once():
        assert labels() == before
    plt.close(fig), plt.close(plain)


def test_cached_text_layout_follows_the_font_settings():
    # the same Text under another font list (rcParams, as a figure's own rc_context sets it) is measured in that
    # font: the tables are emptied when the font settings change between drawings
    import matplotlib as mpl

    def width(family):
        with mpl.rc_context({"font.family": "sans-serif", "font.sans-serif": [family]}):
            fig, ax = plt.subplots()
            t = ax.text(0.1, 0.5, "a text measured in two fonts")
            plots.draw_figure(fig)
            w = t.get_window_extent(fig.canvas.get_renderer()).width
            plt.close(fig)
            return w

    plain = width("DejaVu Sans Mono"), width("DejaVu Sans")
    with plots.cached_text_layout():
        cached = width("DejaVu Sans Mono"), width("DejaVu Sans")
    assert cached == plain and plain[0] != plain[1]


# ------------------------------------------------------------------------------ PNG encoding and the collector (issue 24)


@pytest.mark.parametrize("shape", [(1, 1), (3, 7), (37, 113)])
def test_report_pngs_decode_to_the_pixels_dpi_and_text_pillow_writes(tmp_path, shape):
    # report_writer.encode_png (unfiltered rows, zlib) against Pillow's encoder of the same RGBA image: Pillow decodes
    # both to the same mode, size, pixels, dpi and Software text; a wrong shape is refused
    from PIL import Image, PngImagePlugin

    from exo_opt import report_writer

    rng = np.random.default_rng(sum(shape))
    rgba = rng.integers(0, 256, (*shape, 4), dtype=np.uint8)
    rgba[: shape[0] // 2, :, 3] = 255  # opaque and see-through rows alike
    ours = tmp_path / "ours.png"
    ours.write_bytes(report_writer.encode_png(rgba, 110))
    info = PngImagePlugin.PngInfo()
    import matplotlib as mpl

    info.add_text("Software", f"Matplotlib version{mpl.__version__}, https://matplotlib.org/")
    Image.fromarray(rgba).save(tmp_path / "pillow.png", format="png", dpi=(110, 110), pnginfo=info)
    with Image.open(ours) as a, Image.open(tmp_path / "pillow.png") as b:
        a.load(), b.load()
        assert (a.mode, a.size, a.info) == (b.mode, b.size, b.info) == ("RGBA", shape[::-1], b.info)
        assert np.array_equal(np.asarray(a), rgba) and np.array_equal(np.asarray(b), rgba)
    with pytest.raises(ValueError, match="RGBA"):
        report_writer.encode_png(rgba[..., :3], 110)


def test_a_figure_past_its_edge_is_saved_with_savefigs_pixels(tmp_path):
    # an artist past the figure's edge (a legend below it): save_png draws it once more through savefig, which hands
    # back its RGBA buffer for encode_png; the pixels are those of matplotlib's own savefig PNG with the same box
    import matplotlib as mpl
    from PIL import Image

    from exo_opt import report_writer

    def figure():
        fig, ax = plt.subplots(figsize=(4, 3), dpi=plots.REPORT_DPI)
        ax.plot([0, 1], [0, 1], label="a line")
        ax.set_ylabel("y (m)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.25))  # below the figure's bottom edge
        return fig

    fig = figure()
    plots.check_figures({"f": fig})
    draws = _counting(fig)
    report_writer.save_png(fig, tmp_path / "ours.png")
    assert len(draws) == 1  # savefig's one drawing
    ref = figure()
    plots.check_figures({"f": ref})
    tight = ref.get_tightbbox(ref.canvas.get_renderer())
    assert tight.y0 < 0  # past the edge indeed
    ref.set_layout_engine(None)
    ref.savefig(tmp_path / "savefig.png", dpi=plots.REPORT_DPI, bbox_inches=tight.padded(mpl.rcParams["savefig.pad_inches"]))
    with Image.open(tmp_path / "ours.png") as a, Image.open(tmp_path / "savefig.png") as b:
        assert (a.mode, a.size, a.info["dpi"]) == (b.mode, b.size, b.info["dpi"])
        assert np.array_equal(np.asarray(a), np.asarray(b))
    plt.close(fig), plt.close(ref)


def test_figure_work_freezes_the_older_objects_and_puts_the_collector_back():
    # inside the outermost cached_text_layout block the objects older than it are frozen (gc.freeze) and the
    # youngest generation is collected less often; after it, the collector is as it was. A collector that is off is
    # left alone, and so are objects frozen by someone else; garbage cycles made inside are still collected
    import gc
    import weakref

    before = gc.get_threshold()
    assert gc.get_freeze_count() == 0
    with plots.cached_text_layout():
        assert gc.get_freeze_count() > 0 and gc.get_threshold()[0] == max(before[0], plots.FIGURE_GC_THRESHOLD)
        with plots.cached_text_layout():  # nested: unchanged
            assert gc.get_threshold()[0] == max(before[0], plots.FIGURE_GC_THRESHOLD)

        class Node:
            pass

        a, b = Node(), Node()
        a.other, b.other = b, a  # a cycle made inside the block
        gone = weakref.ref(a)
        del a, b
        gc.collect()
        assert gone() is None
    assert gc.get_freeze_count() == 0 and gc.get_threshold() == before
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with plots.cached_text_layout():  # frozen by someone else: left so, the threshold raised all the same
            assert gc.get_freeze_count() == frozen and gc.get_threshold()[0] == max(before[0], plots.FIGURE_GC_THRESHOLD)
        assert gc.get_freeze_count() == frozen and gc.get_threshold() == before
    finally:
        gc.unfreeze()
    gc.disable()
    try:
        with plots.cached_text_layout():
            assert gc.get_freeze_count() == 0 and gc.get_threshold() == before and not gc.isenabled()
    finally:
        gc.enable()
