"""The sweeps study sizes on the packaged catalog (the MGDB import) and says so."""

import tomllib

from exo_opt.studies import sweeps_study as sweeps


def test_sizing_configs_use_the_packaged_catalog_and_the_study_names_it():
    for name in ("glowinski9_people", "glowinski9_mass_height"):
        cfg = tomllib.loads((sweeps.CONFIGS / f"{name}.toml").read_text())
        assert cfg["sweep"]["task"] == "size" and "catalog" not in cfg["sweep"].get("fixed", {})
    facts = sweeps.catalog_facts()
    assert "mgdb.toml" in facts["files"] and facts["path"].endswith("exo_opt/actuators/data/catalog.toml")
    assert facts["drives"] > 80_000 and {"Maxon", "Faulhaber"} <= set(facts["manufacturers"])


def test_the_study_runs_its_sweeps_in_its_own_process_as_two_runner_parts(monkeypatch):
    """issue 24: no pool nested inside `exo-opt study`'s workers (workers=1), and the runner gets the sizing and the
    spring sweeps as separate parts whose results compute() takes as they are."""
    from exo_opt import sweeps as sweeps_pkg
    from exo_opt.studies import runner

    assert runner.study_parts("sweeps") == ("sizing_part", "springs_part")
    assert all(f"sweeps:{t}" in runner.EXPECTED_SECONDS for t in ("sizing_part", "springs_part", "write"))
    seen = []

    class Out:
        rows = [{"status": "ok"}]

    monkeypatch.setattr(sweeps_pkg, "run_sweep", lambda plan, out, workers=None, **kw: seen.append(workers) or Out())
    assert sweeps.springs_part() == (Out.rows, Out.rows) and seen == [1, 1]
    s = sweeps.compute({"sizing_part": ("people", "grid", "cat"), "springs_part": ("tbw", "ntu_people")})
    assert (s.people, s.mass_height, s.catalog, s.payload_tbw, s.ntu_people) == ("people", "grid", "cat", "tbw",
                                                                                  "ntu_people")
