"""The shared study pieces: one verdict vocabulary, comparison rows and tables, assumptions written once."""

import importlib
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.report_writer import dumps_json
from exo_opt.studies.compare import (VERDICT_MEANING, Comparison, Verdict, agreement_sentence, assumptions,
                                     assumptions_markdown, check_value, comparison_json, comparison_table, tally,
                                     verdict_legend)

# each device's one list of assumptions (the module its study renders)
ASSUMPTION_SOURCES = {
    "glowinski9": "exo_opt.devices.glowinski9.model",
    "ntu4": "exo_opt.devices.ntu4.model",
    "lan": "exo_opt.devices.lan.mechanism",
    "bones": "exo_opt.devices.bones.model",
    "cramer": "exo_opt.devices.cramer.model",
}


def test_every_verdict_is_defined_once_and_only_two_count_as_agreement():
    assert set(VERDICT_MEANING) == set(Verdict)
    assert {v for v in Verdict if v.agrees} == {Verdict.REPRODUCED, Verdict.WITHIN_TOLERANCE}
    assert json.loads(dumps_json({"v": Verdict.NOT_IN_SEED})) == {"v": "not in the seed"}


@settings(max_examples=60, deadline=None)
@given(seed=st.floats(-1e3, 1e3), diff=st.floats(-10.0, 10.0), printed=st.floats(0.0, 1.0), extra=st.floats(0.0, 5.0))
def test_check_value_orders_printed_precision_then_tolerance(seed, diff, printed, extra):
    tolerance = printed + extra
    v = check_value(seed + diff, seed, printed=printed, tolerance=tolerance)
    slack = 1e-9 * max(1.0, abs(seed)) + 1e-12 * abs(seed + diff)  # the helper's slack plus float round-off of seed + diff
    if abs(diff) < printed - slack:
        assert v == Verdict.REPRODUCED
    elif abs(diff) > tolerance + slack:
        assert v == Verdict.DEVIATES
    elif printed + slack < abs(diff) < tolerance - slack:
        assert v == Verdict.WITHIN_TOLERANCE


def test_check_value_compares_pairs_element_by_element():
    assert check_value([1.0, 2.0], [1.0, 2.004], printed=0.005) == Verdict.REPRODUCED
    assert check_value([1.0, 2.0], [1.0, 2.1], printed=0.005, tolerance=0.05) == Verdict.DEVIATES
    assert check_value(3.0, 2.0, tolerance=0.5, otherwise=Verdict.NOT_REPRODUCIBLE) == Verdict.NOT_REPRODUCIBLE


def test_comparison_rows_render_and_serialise_the_same_facts():
    rows = (
        Comparison("l_SA2 (37)", 6, 6.14, Verdict.REPRODUCED, labels={"subject": "male"}),
        Comparison("K1 min", 2.666, 3.511, Verdict.DEVIATES_EXPLAINED, "both bounds 0.76 x ours", labels={"subject": "-"}),
        Comparison("range", (5, 80), (6.1, 89.6), Verdict.DEVIATES, labels={"subject": "all"}),
        Comparison("at two poses", [-23.67, 39.33], [-23.67, 39.30], Verdict.WITHIN_TOLERANCE, labels={"subject": "all"}),
        Comparison("torque", None, 2.2, Verdict.NOT_IN_SEED, seed_words="not given", labels={"subject": "all"}),
        Comparison("zero", 0.0, -0.0, Verdict.REPRODUCED, labels={"subject": "all"}),
    )
    assert rows[1].deviation_pct == pytest.approx(100 * (3.511 - 2.666) / 2.666)
    assert rows[2].deviation_pct is None and rows[4].deviation_pct is None and rows[5].deviation_pct is None
    text = comparison_table(rows, digits=2, unit="mm", words=True)
    lines = text.splitlines()
    assert lines[0] == "| subject | quantity | seed (mm) | ours (mm) | deviation | seed's words | verdict | reason |"
    assert "| male | l_SA2 (37) | 6 | 6.14 | +2.3 % |  | reproduced |  |" in lines
    assert "| all | range | 5~80 | 6.10~89.60 | — |  | deviates (unexplained) |  |" in lines
    assert "| all | at two poses | -23.67 / 39.33 | -23.67 / 39.30 | — |  | reproduced within tolerance |  |" in lines
    js = json.loads(dumps_json(comparison_json(rows)))
    assert js[1] == {"subject": "-", "quantity": "K1 min", "seed": 2.666, "ours": 3.511,
                     "deviation_pct": pytest.approx(rows[1].deviation_pct), "verdict": "deviates (explained)",
                     "reason": "both bounds 0.76 x ours", "seed_words": ""}
    assert tally(rows) == {"reproduced": 2, "reproduced within tolerance": 1, "deviates (explained)": 1,
                           "deviates (unexplained)": 1, "not in the seed": 1}
    assert agreement_sentence(rows) == "3 of 6 cells reproduce"
    assert verdict_legend(rows).count("\n") == 4  # the five verdicts used, one line each


def test_assumptions_parser_refuses_a_broken_list():
    doc = "Title.\n\nAssumptions and deviations\n--------------------------\n1. One\n   more.\n2. Two.\n"
    assert assumptions(doc) == ["One more.", "Two."]
    with pytest.raises(ValueError, match="renumber"):
        assumptions(doc.replace("2. Two", "3. Two"))
    with pytest.raises(ValueError, match="no 'Assumptions and deviations'"):
        assumptions("no list here")


@pytest.mark.parametrize("device", list(ASSUMPTION_SOURCES))
def test_each_device_writes_its_assumptions_once(device):
    """One numbered list per device, in one module; the report renders it (no second copy in the study)."""
    module = importlib.import_module(ASSUMPTION_SOURCES[device])
    items = assumptions(module.__doc__)
    assert len(items) >= 5 and all(len(x) >= 10 for x in items)
    md = assumptions_markdown(module.__doc__, "src")
    assert all(f"{i}. {text}" in md for i, text in enumerate(items, start=1))
    study = importlib.import_module(f"exo_opt.devices.{device}.study")
    source = importlib.util.find_spec(study.__name__).origin
    text = open(source, encoding="utf-8").read()
    # the study's README prose may live in its templates (exo_opt.templating): they count as the study's text
    text += "".join(p.read_text(encoding="utf-8") for p in sorted(Path(source).parent.glob("templates/*.j2")))
    assert "assumptions_markdown(" in text and "Assumptions and deviations\n1." not in text
    # no numbered assumption list of its own: the study's source quotes none of the device's items
    assert not any(x[:60] in text for x in items)


# a second, topical list a device may keep (it covers another part of the device; the report renders both,
# and no item may repeat one of the main list)
TOPICAL_LISTS = {"exo_opt.devices.lan.sea": "exo_opt.devices.lan.mechanism"}


def test_topical_lists_do_not_repeat_the_main_list():
    for topical, main in TOPICAL_LISTS.items():
        a = assumptions(importlib.import_module(topical).__doc__)
        b = assumptions(importlib.import_module(main).__doc__)
        assert a and not any(x[:60] in y or y[:60] in x for x in a for y in b)


def test_a_devices_other_modules_carry_no_second_list():
    for device, name in ASSUMPTION_SOURCES.items():
        pkg = importlib.import_module(f"exo_opt.devices.{device}")
        from pathlib import Path

        for path in Path(pkg.__file__).parent.glob("*.py"):
            mod = f"exo_opt.devices.{device}.{path.stem}"
            if mod == name or path.stem == "__init__" or mod in TOPICAL_LISTS:
                continue
            doc = importlib.import_module(mod).__doc__ or ""
            assert "Assumptions and deviations\n" not in doc, mod


def test_verdict_vocabulary_is_the_only_one_in_the_reports(tmp_path):
    """Every "verdict" in a study's results.json is one of the vocabulary's (a cheap study: bones)."""
    from exo_opt.devices.bones import study

    path = study.run(tmp_path / "bones")
    found = []

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                found.append(v) if k == "verdict" else walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(json.loads((path / "results.json").read_text()))
    assert found and set(found) <= {str(v) for v in Verdict}
    assert np.all([isinstance(v, str) for v in found])
