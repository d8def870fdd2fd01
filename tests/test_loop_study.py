"""reports/timing on a reduced grid: the Pareto front, the seed's point, labelled figures, computed text."""

import json

import numpy as np
import pytest

import exo_opt.devices.glowinski9.timing_study as ts
from exo_opt.studies import studies


def test_timing_study_is_registered_after_glowinski9():
    names = list(studies())
    assert names.index("timing") == names.index("glowinski9") + 1


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setattr(ts, "VARIANTS", ("variant1",))
    mp.setattr(ts, "DURATIONS", (1.1, 2.0))
    mp.setattr(ts, "ACCELERATIONS", (6.0,))
    mp.setattr(ts, "LOOP_DURATIONS", (1.1,))
    mp.setattr(ts, "OPTIMAL_DURATIONS", ())
    mp.setattr(ts, "KINOPT_ACCELERATIONS", (12.0,))
    out = tmp_path_factory.mktemp("reports") / "timing"
    study = ts.compute()
    from exo_opt.plots import check_figures

    ts.write_report(out, ts.readme(study), ts.results_json(study), check_figures(ts.figures(study)))  # as run()
    yield study, out
    mp.undo()


def test_front_and_points(small):
    study, out = small
    fr = ts.front(study, "variant1")
    # the front falls strictly with duration and no point beats it in both duration and mass
    assert all(b.duration_s >= a.duration_s and b.mass_kg < a.mass_kg for a, b in zip(fr, fr[1:]))
    for p in ts.feasible(study, "variant1"):
        best = min(q.mass_kg for q in fr if q.duration_s <= p.duration_s + 1e-12)
        assert best <= p.mass_kg
    loop = next(p for p in study.points if p.law == "loop")
    cosine = ts.at_duration(study, "variant1", "cosine", 1.1)
    assert loop.duration_s <= 1.1 and loop.mass_kg <= loop.start_mass_kg == cosine.mass_kg
    assert loop.fastest_s <= 1.1
    res = json.loads((out / "results.json").read_text())
    assert {c["verdict"] for c in res["comparisons"]} >= {"reproduced", "not in the seed"}
    assert res["points"][0]["law"] == "cosine" and res["front"]["variant1"][0]["duration_s"] == fr[0].duration_s
    assert np.isclose(res["comparisons"][0]["ours"], 90.0)  # 2·90°/2 s: the consistent eq. (16)


def test_report_text_is_computed(small):
    study, out = small
    text = (out / "README.md").read_text()
    assert (out / "pareto.png").stat().st_size > 0 and (out / "laws.png").stat().st_size > 0
    cos2 = ts.at_duration(study, "variant1", "cosine", 2.0)
    assert f"at the seed's 2 s the cosine law needs {cos2.mass_kg:.3f} kg" in text
    assert "Why the loop converges" in text and "strictly lower the total drive mass" in text


def test_kinopt_beside_toppra_and_ruckig_and_the_recorded_motion(small):
    # issue 21: the law with torque AND jerk limits is no faster than toppra with the same limits minus jerk, keeps
    # the jerk limit ruckig keeps, and keeps the torque limits (τ/limit <= 1 over the dense verification)
    study, out = small
    (row,) = study.time_optimal
    k, t, r = row["kinopt"], row["toppra"], row["ruckig"]
    assert k["duration_s"] >= t["duration_s"] * (1 - 1e-3)
    assert k["peak_jerk_rad_s3"] <= row["max_jerk_rad_s3"] * (1 + 1e-6) and t["peak_jerk_rad_s3"] is None
    assert k["peak_torque_over_limit"] <= 1 + 1e-6 and r["peak_jerk_rad_s3"] <= row["max_jerk_rad_s3"] * (1 + 1e-6)
    assert any(p.law == "kinopt" and p.mass_kg is not None for p in study.points)
    rec = study.recorded
    assert rec.mass_kg is not None and rec.duration_s == pytest.approx(3.5)
    text = (out / "README.md").read_text()
    assert "Time-optimal under torque and jerk limits together" in text and "GENERATED recorded-style" in text
    res = json.loads((out / "results.json").read_text())
    assert res["recorded_motion"]["recording"]["filter_hz"] == 6.0


def test_optimal_beside_minimum_jerk_in_the_report(small):
    study, out = small
    eff, jerk = study.human["effort"], study.human["jerk"]
    assert jerk["jerk_squared_ratio"] < eff["jerk_squared_ratio"] and eff["effort_N2m2s"] < jerk["effort_N2m2s"]
    assert "The optimal law beside minimum jerk" in (out / "README.md").read_text()
