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
