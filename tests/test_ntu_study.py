"""Study `ntu4`: report files, verdict sections, the abrupt-stop profile and the inertia ratios."""

import dataclasses
import json

import numpy as np
import pytest

from exo_opt.devices.ntu4 import study as ntu


def test_abrupt_stop_profile_is_consistent():
    tr = ntu.abrupt_stop_profile([0.0], [np.pi / 2], 0.5, 0.1, samples=401)
    assert tr.v[0, 0] == 0 and tr.v[-1, 0] == pytest.approx(0.0, abs=1e-12)
    # v, a are the exact derivatives of q: compare with the trapezoid integrals (401 samples, ~1e-5 rad)
    q_from_v = tr.q[0, 0] + np.concatenate([[0], np.cumsum(0.5 * (tr.v[1:, 0] + tr.v[:-1, 0]) * np.diff(tr.t))])
    assert q_from_v == pytest.approx(tr.q[:, 0], abs=1e-4)
    peak = 2 * (np.pi / 2) / 0.5
    assert np.max(tr.v) == pytest.approx(peak, rel=1e-9)
    assert np.min(tr.a) == pytest.approx(-peak * np.pi / (2 * 0.1), rel=1e-3)  # raised-cosine stop


@pytest.fixture(scope="module")
def computed():
    return ntu.compute()


@pytest.fixture(scope="module")
def report(computed, tmp_path_factory):
    return ntu.write(computed, tmp_path_factory.mktemp("reports") / "ntu4")  # as run()


def test_report_files_and_sections(report):
    for name in ("README.md", "results.json", "verification.png", "adjustments.png", "biodex_fig12.png", "inertia.png"):
        assert (report / name).exists(), name
    text = (report / "README.md").read_text()
    for heading in ("## Table 4 regenerated", "## Table 12 regenerated", "## Biodex comparison",
                    "## Beyond the thesis: the inertia claim", "## Assumptions and deviations"):
        assert heading in text
    assert "| deviates (explained) |" in text and "| reproduced |" in text


def test_results_verdicts_and_inertia(report):
    res = json.loads((report / "results.json").read_text())
    assert max(max(v.values()) for v in res["verification_max_abs_diff_Nm"].values()) < 1e-11
    t4 = {(c["subject"], c["quantity"], c["payload"]): c for c in res["comparisons"]["table4"]}
    assert t4[("male", "l_SA2 (37)", "1 kg")]["verdict"] == "reproduced"
    # the lateral cells and the K1 bounds share one factor the thesis does not explain: a fit of
    # K1 l_PB1 to its outputs matches them, but a fit is no cause, so they deviate unexplained
    factor = 1 / res["implied_thesis"]["K1_range_factor"]
    for w in ("male", "female"):
        for p in (1, 2):
            cell = t4[(w, "l_A1C (27)", f"{p} kg")]
            assert cell["verdict"] == "deviates (unexplained)" and f"{factor:.3f}" in cell["reason"]
            assert "matches, but the thesis gives no cause" in cell["reason"]
    stiff = {c["quantity"]: c for c in res["comparisons"]["stiffness"]}
    for b in ("min", "max"):
        assert stiff[f"K1 {b}"]["verdict"] == "deviates (unexplained)"
        assert stiff[f"K1 {b}"]["ours"] == pytest.approx(factor * stiff[f"K1 {b}"]["seed"], rel=1e-3)  # one factor, both bounds
    # the catalog holds only the thesis's springs: the picks are choices, not reproductions
    for k in ("K1", "K2", "K3"):
        assert stiff[f"{k} catalog pick"]["verdict"] == "matches by construction (not a check)"
    # l_CP: eq. (28) gives 1.2 mm against 11 (9 x), not the K1 factor; the kgw guess is not a cause
    lcp = t4[("both", "l_CP (28)", "all")]
    assert lcp["verdict"] == "deviates (unexplained)" and abs(lcp["seed"] / abs(lcp["ours"]) - factor) > 5
    # inputs are not counted as reproductions
    t12 = {c["quantity"]: c["verdict"] for c in res["comparisons"]["table12"]}
    assert t12["lateral l_PB1"] == t12["curl l_EB3"] == "matches by construction (not a check)"
    # the dumbbell's inertia grows with the payload, the exoskeleton's does not: the ratio falls
    r = [res["inertia"][f"lateral_raise {p} kg abrupt stop 0.1 s"]["peak_ratio_exo_over_fw"] for p in range(1, 8)]
    assert all(b < a for a, b in zip(r, r[1:])) and r[-1] < 0.5


def test_readme_words_come_from_the_template_and_numbers_from_the_study(computed, report, monkeypatch):
    text = (report / "README.md").read_text()
    above = [k for k, v in computed.inertia.items() if v["peak_ratio_exo_over_fw"] > 1.0 + 1e-6]
    assert f"The exoskeleton needs more peak torque than the dumbbell in {len(above)} of {len(computed.inertia)} cases" in text
    assert text.startswith("# ntu4 — ") and "    exo-opt study ntu4\n" in text  # the registry's name
    # the study's name is the registry's, not the template's: a renamed study renames its report
    monkeypatch.setattr(ntu, "study_name", lambda module: "ntu5")
    renamed = ntu.readme(computed)
    assert renamed.startswith("# ntu5 — ") and "    exo-opt study ntu5\n" in renamed
    # the branches the packaged data does not take render too (StrictUndefined: a missing name would raise)
    capped = {k: {**v, "peak_ratio_exo_over_fw": min(v["peak_ratio_exo_over_fw"], 1.0)} for k, v in computed.inertia.items()}
    other = ntu.readme(dataclasses.replace(computed, inertia=capped, table12_reading=None))
    assert "In no case does the exoskeleton need more peak torque than the dumbbell." in other
    assert "Unreproduced cells (each with its reason in the tables above): l_CP = " in other
