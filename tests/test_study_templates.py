"""Studies compute, then render (issue 23 item 5): short writers, prose in templates, every template branch renders.

The byte-identity of the reports themselves is checked by running each study against the committed folder
(see the closing note); here: the function-length rule on the study modules, and the sentence templates of the
timing study on hand-made points, for branches the packaged data takes only in part.
"""

import ast
import importlib
import inspect

import pytest

from exo_opt.devices.glowinski9 import timing_study as ts
from exo_opt.templating import render

STUDIES = ("exo_opt.devices.ntu4.study", "exo_opt.devices.bones.study", "exo_opt.devices.cramer.study",
           "exo_opt.devices.glowinski9.timing_study", "exo_opt.studies.sweeps_study")


@pytest.mark.parametrize("module", STUDIES)
def test_no_study_function_over_60_lines(module):
    tree = ast.parse(inspect.getsource(importlib.import_module(module)))
    long = {n.name: n.end_lineno - n.lineno + 1 for n in ast.walk(tree)
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.end_lineno - n.lineno + 1 > 60}
    assert not long, f"{module}: {long}"


@pytest.mark.parametrize("module", STUDIES)
def test_readme_writers_render_templates(module):
    # the README prose is in a template: the writer names one and holds no long literal text
    m = importlib.import_module(module)
    writer = m.readme if hasattr(m, "readme") else m.write
    source = inspect.getsource(writer)
    assert "render_report(" in source and ".md.j2" in source
    longest = max((len(n.value) for n in ast.walk(ast.parse(source))
                   if isinstance(n, ast.Constant) and isinstance(n.value, str)), default=0)
    assert longest < 120, f"{module}: a {longest}-character string literal in the README writer"


def _point(law, setting, duration, mass, **kw):
    return ts.Point("variant1", law, setting, duration, mass, {}, kw.pop("binding", {}), **kw)


def test_timing_discussion_sentence_branches():
    cos2, cos3 = _point("cosine", 2.0, 2.0, 10.0), _point("cosine", 3.0, 3.0, 9.95)
    loop = _point("loop", 1.1, 1.05, 11.0, start_mass_kg=12.0, fastest_s=0.98)
    toppra = _point("toppra", 6.0, 1.2, 13.0, peak_speed=2.5, binding={"z4": "rms_torque"})
    minjerk = _point("minjerk", 1.25, 1.25, 12.0, peak_speed=2.0, binding={"z4": "thermal"})
    values = dict(LAW_LABEL=ts.LAW_LABEL, pct=ts._pct, v="variant1", T2=2.0, Tmin=1.1, Tmax=3.0, cos2=cos2, cos3=cos3,
                  best2=cos2, gravity_share=0.8, refused=[("cosine", [1.1, 1.25], "speed cap broken")], short=loop,
                  loop_pt=loop, pair=(toppra, minjerk), fr=[loop, cos3])
    text = render("exo_opt.devices.glowinski9", "timing_discussion.md.j2", **values)
    assert text.startswith("**variant1**: at the seed's 2 s the cosine law needs 10.000 kg; the lightest at 2 s is "
                           "cosine (eq. 15) over T (10.000 kg, +0.0 %).")
    assert " 80 % of the z4 peak torque" in text and "changes the mass by only -0.5 %." in text
    assert " cosine is refused at 1.1, 1.25 s (speed cap broken)." in text
    assert ("the loop takes its start's 12.000 kg to 11.000 kg (-8 %), and its drives' envelopes alone would allow "
            "0.98 s.") in text
    assert "needs 13.000 kg where minjerk over 1.25 s (peak 2 rad/s) needs 12.000 kg (+8 %; z4 binds on rms_torque "\
           "against thermal)." in text
    assert text.endswith("The front (2 points) runs from 1.05 s / 11.000 kg (loop) to 3 s / 9.950 kg (cosine).")
    # the other branches: nothing refused, no short point, no toppra pair
    bare = render("exo_opt.devices.glowinski9", "timing_discussion.md.j2",
                  **{**values, "refused": [], "short": None, "loop_pt": None, "pair": None})
    assert "refused" not in bare and "At 1.1 s or less" not in bare and "Time-optimal" not in bare
    assert bare.endswith("changes the mass by only -0.5 %. The front (2 points) runs from 1.05 s / 11.000 kg (loop) "
                         "to 3 s / 9.950 kg (cosine).")


def test_timing_effort_sentence():
    text = render("exo_opt.devices.glowinski9", "timing_effort.md.j2", T2=2.0, efforts=[("variant1", 1234.4, 2000.0)],
                  lighter=[], heavier=["variant1"])
    assert "(variant1 1234 against 2000 N²m²s)" in text  # .4g
    assert "lighter for no variant and heavier for variant1:" in text
