"""Sweep configs: every key, type and range checked before anything runs; points in a fixed order."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt.devices import LOADER, sweep_tasks
from exo_opt.devices import builtin_designs
from exo_opt.errors import ExoOptError
from exo_opt.sweeps import make_plan, parse_config

TASKS = sweep_tasks()
BUILTIN = tuple(builtin_designs())


def plan(text, tmp_path=None):
    path = (tmp_path / "c.toml") if tmp_path else None
    return make_plan(parse_config(text, path), TASKS, LOADER, BUILTIN)


SPRINGS = '[sweep]\ntask = "springs"\nmodel = "ntu4"\n'


def test_grid_is_full_factorial_in_file_order_last_axis_fastest():
    p = plan(SPRINGS + '[sweep.fixed]\nupper_arm_mm = 280\n[sweep.grid]\npayload_kg = [1, 2, 3]\n'
                       'tbw_kg = { start = 50, stop = 100, num = 11 }\n')
    assert p.names == ("upper_arm_mm", "payload_kg", "tbw_kg")
    assert len(p.points) == 33
    assert [(q["payload_kg"], q["tbw_kg"]) for q in p.points[:2]] == [(1.0, 50.0), (1.0, 55.0)]
    assert p.points[11]["payload_kg"] == 2.0 and p.points[-1]["tbw_kg"] == 100.0
    assert all(q["upper_arm_mm"] == 280.0 for q in p.points)


def test_random_axes_are_reproducible_truncated_and_shared_by_every_grid_point():
    text = SPRINGS + ('[sweep.grid]\npayload_kg = [1, 2]\n[sweep.random]\nn = 50\nseed = 3\n'
                      'tbw_kg = { normal = [75, 15], within = [50, 100] }\nforearm_mm = { uniform = [300, 380] }\n')
    a, b = plan(text), plan(text)
    assert a.points == b.points and len(a.points) == 100
    tbw = [q["tbw_kg"] for q in a.points[:50]]
    assert [q["tbw_kg"] for q in a.points[50:]] == tbw  # common random numbers across the grid
    assert min(tbw) >= 50 and max(tbw) <= 100 and len(set(tbw)) == 50
    assert all(300 <= q["forearm_mm"] <= 380 for q in a.points)
    other = plan(text.replace("seed = 3", "seed = 4"))
    assert [q["tbw_kg"] for q in other.points[:50]] != tbw


@pytest.mark.parametrize("body,message", [
    ('[sweep]\ntask = "springs"\nbogus = 1\n', "unknown key(s) ['bogus']"),
    ('[sweep]\nmodel = "ntu4"\n', "[sweep].task: is required"),
    ('[sweep]\ntask = "nope"\n', "unknown task 'nope'"),
    ('[other]\nx = 1\n', "unknown key(s) ['other']"),
    (SPRINGS + '[sweep.grid]\npayload_kg = []\n', "payload_kg: is empty"),
    (SPRINGS + '[sweep.grid]\npayload_kg = [1, 1]\n', "lists 1 twice"),
    (SPRINGS + '[sweep.grid]\npayload_kg = [1, "a"]\n', "mixes number and str"),
    (SPRINGS + '[sweep.grid]\npayload_kg = { start = 1, stop = 2 }\n', "a range is"),
    (SPRINGS + '[sweep.grid]\npayload_kg = { start = 1, stop = 2, num = 0 }\n', "num: must be a whole number"),
    (SPRINGS + '[sweep.grid]\npayload_kg = "heavy"\n', "must be a list of values"),
    (SPRINGS + '[sweep.grid]\npayload_kg = [1, nan]\n', "is not a finite number"),
    (SPRINGS + '[sweep.grid]\npayload_kg = [1, -2]\n', "kg): -2 is out of range: give a finite number in (0, 100]"),
    (SPRINGS + '[sweep.grid]\npayload_kg = [true]\n', "True is not a number"),
    (SPRINGS + '[sweep.fixed]\npayload_kg = 2\n[sweep.grid]\npayload_kg = [1]\n', "is also in [sweep.fixed]"),
    (SPRINGS + '[sweep.fixed]\nwing_span_mm = 2\n', "has no parameter 'wing_span_mm'"),
    (SPRINGS + '[sweep.fixed]\nsubject = "giant"\n', "is not one of"),
    (SPRINGS + '[sweep.fixed]\ncatalog = "missing.csv"\n', "is not a file"),
    (SPRINGS + '[sweep.fixed]\ncheck_torques = 1\n', "is not true or false"),
    (SPRINGS + '[sweep.random]\nn = 5\n', "names no axis"),
    (SPRINGS + '[sweep.random]\nn = 0\ntbw_kg = { uniform = [50, 60] }\n', "n: must be a whole number"),
    (SPRINGS + '[sweep.random]\nn = 5\ntbw_kg = { uniform = [60, 50] }\n', "needs lower < upper"),
    (SPRINGS + '[sweep.random]\nn = 5\ntbw_kg = { normal = [60, 0] }\n', "standard deviation > 0"),
    (SPRINGS + '[sweep.random]\nn = 500\ntbw_kg = { normal = [60, 200] }\n', "draws"),
    (SPRINGS + '[sweep.random]\nn = 5\ntbw_kg = { gamma = [1, 2] }\n', "give exactly one of uniform"),
    ('[sweep]\ntask = "springs"\nmodel = "lan"\n', "runs on ntu4, not 'lan'"),
    ('[sweep]\ntask = "torques"\n', "[sweep].model is required"),
    ('[sweep]\ntask = "torques"\nmodel = "nowhere.toml"\n', "neither a built-in design"),
    ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsubject = "male_p50"\nheight_m = 1.7\n',
     "either subject"),
    ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.grid]\nheight_m = [1.7]\n', "go together"),
    ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\npayload_kg = 1\n', "has no [payload]"),
    ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nmotion = "jump"\n', "is not one of"),
    ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nsamples = 2.5\n', "not a whole number"),
    ('[sweep]\ntask = "lan"\n[sweep.fixed]\ntheta_p_deg = 10\n', "needs its partner"),
    ('[sweep]\ntask = "lan"\n', "give a pose"),
    ('[sweep]\ntask = "springs"\n[sweep.grid]\npayload_kg = { start = 1, stop = 2, num = 2000000 }\n',
     "num: must be a whole number"),
    ('[sweep]\ntask = "springs"\n[sweep.grid]\npayload_kg = { start = 1, stop = 2, num = 1000 }\n'
     'tbw_kg = { start = 50, stop = 90, num = 1001 }\n', "more than 1,000,000"),
    ("[sweep\n", "is not valid TOML"),
])
def test_bad_configs_are_refused_naming_the_key(body, message):
    with pytest.raises(ExoOptError) as err:
        plan(body)
    assert message in str(err.value)


def test_cli_refuses_a_bad_config_before_running(cli, tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(SPRINGS + '[sweep.grid]\npayload_kg = []\n')
    code, out, err = cli("sweep", cfg, "--out", tmp_path / "out")
    assert code == 2 and "payload_kg: is empty" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # nothing written
    code, out, err = cli("sweep", tmp_path / "missing.toml", "--out", tmp_path / "out")
    assert code == 2 and "Traceback" not in err


scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                    st.text(max_size=5))
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(
    st.sampled_from(["start", "stop", "num", "uniform", "normal", "within", "x"]), inner, max_size=3), max_leaves=6)


def _toml(v):
    if v is None:
        return '""'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.encode("unicode_escape").decode().replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(table=st.sampled_from(["fixed", "grid", "random"]),
       key=st.sampled_from(["payload_kg", "tbw_kg", "subject", "check_torques", "n", "seed", "x"]),
       value=values)
def test_garbage_values_give_one_clear_error_or_a_valid_plan(table, key, value):
    text = SPRINGS + f"[sweep.{table}]\n{key} = {_toml(value)}\n"
    try:
        p = plan(text)
    except ExoOptError as exc:
        assert str(exc).startswith(("sweep config", "subject")), exc
        return
    for q in p.points:  # a plan that passed holds only checked values
        for k, v in q.items():
            assert not (isinstance(v, float) and not math.isfinite(v))
