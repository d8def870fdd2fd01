"""The lan report's prose lives in Jinja2 templates (issue 23 item 5); these tests need no study run.

The committed reports/lan/results.json holds every number the README quotes, so the templates must turn it back
into the committed README.md byte for byte: a changed template with an unregenerated report, or a template that
reads a number the results do not carry, fails here. The full study (`exo-opt study lan`) takes minutes; its
byte-identity with the committed report is checked by running it (closing note of branch d2).
"""

import ast
import inspect
import json
import re
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pytest

from exo_opt.devices.lan import DEVICE, dynamics_study, scene, study
from exo_opt.studies.compare import comparison_json
from exo_opt.studies.playback_section import PLAYBACK_FILE, with_playback
from exo_opt.templating import render

REPORT = Path(__file__).resolve().parents[1] / "reports" / "lan"
TEMPLATES = Path(study.__file__).parent / "templates"


def committed():
    return json.loads((REPORT / "results.json").read_text(encoding="utf-8")), (REPORT / "README.md").read_text(encoding="utf-8")


def study_from_results(results: dict) -> study.LanStudy:
    """A LanStudy carrying the committed numbers; its comparison rows rebuilt by the study's own row builders."""
    r = {k: v for k, v in results.items() if k not in ("schema_version", "exo_opt_version", "comparisons", "dynamics")}
    rom = {int(k): v for k, v in r["rom_distance_deg"].items()}  # JSON keys are strings
    r["rom_distance_deg"] = rom
    comparisons = {
        "table2": study._table2_rows(r["chain_checks"]),
        "singularities": study._singularity_rows(SimpleNamespace(**r["singularities"]["ours"]), rom, r["singularities"]["precision"]),
        "capability": study._capability_rows(r["torque_capability"][study.lan.HAYDON_23.name]),
        "table5": study._table5_rows(r["table5"]),
        "dynamics": tuple(dynamics_study.seed_comparisons(results["dynamics"])),
    }
    return study.LanStudy(results=r, comparisons=comparisons, ratio_grids={}, capability_grids={}, curves={},
                          synthesis_curves={}, synthesis_force_n=0.0, synthesis_stroke_m=0.0)


@pytest.mark.skipif(not (REPORT / "results.json").exists(), reason="no committed lan report")
def test_templates_rebuild_the_committed_readme_from_its_results():
    results, readme = committed()
    s = study_from_results(results)
    # the rebuilt rows are the committed ones (so the README below is rendered from the committed verdicts)
    assert {k: comparison_json(v) for k, v in s.comparisons.items()} == results["comparisons"]
    md = study.readme(s, dynamics_study._markdown(results["dynamics"]))
    page = (REPORT / PLAYBACK_FILE).read_text(encoding="utf-8")
    assert with_playback(md, page, scene.ABOUT) == readme


@pytest.mark.skipif(not (REPORT / "results.json").exists(), reason="no committed lan report")
def test_a_changed_number_changes_the_readme_and_a_missing_one_is_an_error():
    results, readme = committed()
    s = study_from_results(results)
    moved = dict(s.results, jacobian_checks={**s.results["jacobian_checks"], "max_rel_err_fd": 0.5})
    assert "max relative error 5.0e-01" in study.readme(replace(s, results=moved))
    del moved["jacobian_checks"]
    with pytest.raises(jinja2.UndefinedError, match="jacobian_checks"):
        study.readme(replace(s, results=moved))  # StrictUndefined: never an empty cell


def test_writers_are_short_and_one_figure_each():
    """No function that renders Markdown or a figure is over 60 lines (ast); each figure function draws one figure."""
    for module in (study, dynamics_study):
        tree = ast.parse(inspect.getsource(module))
        for node in ast.walk(tree):
            if not isinstance(node, ast.FunctionDef):
                continue
            src = ast.get_source_segment(inspect.getsource(module), node)
            writes = "render(" in src or "plt.subplots" in src or "markdown" in node.name or "readme" in node.name
            if writes:
                assert node.end_lineno - node.lineno + 1 <= 60, (module.__name__, node.name)
            if "plt.subplots" in src:
                assert src.count("plt.subplots(") == 1, (module.__name__, node.name)
    assert set(study.FIGURES) == {"fig8_torque_ratios", "fig9_singularities", "torque_capability", "synthesis"}
    assert len(dynamics_study.FIGURES) == 8


def test_templates_take_names_from_the_device_record():
    """Study, command and module names reach the prose as values (a rename of the study or a module follows);
    the templates' comments, which are not output, may name them."""
    text = re.sub(r"\{#.*?#\}", "", "\n".join(p.read_text(encoding="utf-8") for p in TEMPLATES.glob("*.j2")), flags=re.S)
    for literal in ("study lan", "linkage lan", "synth lan", "lan-dynamics", "exo_opt/", "exo_opt.", "data/",
                    "004_0ab840ec528ecf37"):
        assert literal not in text, literal
    names = study.names()
    assert names["study"] in DEVICE.studies and names["linkages"] == list(DEVICE.linkage)
    assert names["dynamics"] in DEVICE.commands and names["seed_file"] == DEVICE.seed_file
    heading = render(study.__package__, "selection_heading.md.j2", scen="experiments",
                     s={"rom_travel_mm": {"pitch": 1.0, "yaw": 2.0}})
    assert heading.startswith("experiments, non-strict selection") and "travel" not in heading


def test_the_studys_figures_label_every_panel():
    """The four figures of the lan study, one function each, drawn from the cheap parts of compute (the Table 2
    design alone; the synthesis optimum replaced by Table 2 itself): every panel carries a labelled y axis."""
    import matplotlib.pyplot as plt

    from exo_opt.devices.lan import mechanism as lan
    from exo_opt.plots import unlabelled_panels

    design = lan.table2_design()
    cap = study.capability(design, n_p=13, n_y=15)
    rp, ry = lan.torque_ratios(design, cap["st"])
    c23 = cap[lan.HAYDON_23.name]
    s = study.LanStudy(results={}, comparisons={},
                       ratio_grids={"TP": cap["TP"], "TY": cap["TY"], "tau_p_over_tau_7": rp, "tau_y_over_tau_2": ry},
                       capability_grids={"TP": cap["TP"], "TY": cap["TY"], "pitch": c23.pitch, "yaw": c23.yaw},
                       curves=lan.singularity_curves(design), synthesis_curves=study._synthesis_curves(design, design, 890.0),
                       synthesis_force_n=890.0, synthesis_stroke_m=0.063)
    figs = study.figures(s)
    try:
        assert list(figs) == list(study.FIGURES)
        assert {k: unlabelled_panels(f) for k, f in figs.items() if unlabelled_panels(f)} == {}
    finally:
        for f in figs.values():
            plt.close(f)
