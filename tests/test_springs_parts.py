"""The glowinski9 spring co-design as runner parts (issue 24): one part per gear-ratio cap, every cap once, merged
in CAPS order whatever order the parts come in (the order of the section's tables and results.json)."""

import itertools

from exo_opt.devices.glowinski9 import springs_study as ss
from exo_opt.devices.glowinski9 import study
from exo_opt.studies import runner

SPRING_PARTS = ("springs_part", "springs_cap100_part", "springs_cap50_part")


def test_each_cap_is_one_part(monkeypatch):
    assert set(SPRING_PARTS) <= set(runner.study_parts("glowinski9"))
    asked = []
    monkeypatch.setattr(ss, "compute", lambda samples=ss.SAMPLES, caps=ss.CAPS: asked.append(caps) or caps)
    for name in SPRING_PARTS:
        getattr(study, name)()
    every = [c for caps in asked for c in caps]
    assert len(every) == len(ss.CAPS) and set(every) == set(ss.CAPS)
    assert all(len(caps) == 1 for caps in asked)


def test_merge_orders_the_cases_as_compute_does():
    def piece(cap):
        return {"cases": {(label, cap): {"alone": f"{label} {cap}"} for label in ss_sets()}, "samples": 201,
                "sets": ss_sets()}

    whole = [(label, cap) for cap in ss.CAPS for label in ss_sets()]
    for order in itertools.permutations(ss.CAPS):
        merged = ss.merge(piece(c) for c in order)
        assert list(merged["cases"]) == whole
        assert merged["samples"] == 201 and merged["sets"] == ss_sets()


def ss_sets():
    return [ss.ALL, "a", "b", "c"]


def test_the_study_merges_the_parts_it_is_given():
    got = study._springs({name: {"cases": {("x", cap): cap}, "samples": 5, "sets": ["x"]}
                          for name, cap in zip(SPRING_PARTS, ss.CAPS)})
    assert list(got["cases"]) == [("x", c) for c in ss.CAPS]
