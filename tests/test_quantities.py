"""Issue 23 items 1 and 4 for `size`: each user quantity declared once (exo_opt.quantities), the CLI options, the API
keywords, the sweep parameters and the design-file checks generated from the declarations, one checker; `exo-opt size
--json` equals `exo_opt.size`; `size` prints 100 columns unless --wide (issue 25 item 4)."""

import argparse
import inspect
import json
import math
import re
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

import exo_opt
from exo_opt.actuators import drive, requirements, sizing_run
from exo_opt.commands import size as size_cmd
from exo_opt.errors import ExoOptError, InputError
from exo_opt.quantities import Quantity

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "examples" / "planar_arm" / "planar_arm.toml"


def size_parser():
    p = argparse.ArgumentParser()
    size_cmd.add_arguments(p)
    return p


def without_times(x):
    """A JSON object without the wall-clock fields (seconds) and the version stamp."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k not in ("seconds", "tool_version")}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def test_api_keywords_are_the_cli_options():
    parser = size_parser()
    options = {a.option_strings[0]: a.dest for a in parser._actions if a.option_strings and a.dest != "help"}
    for flag in size_cmd.OUTPUT_FLAGS:  # pure output: printed or written, not computed
        options.pop(flag)
    api = set(inspect.signature(exo_opt.size).parameters) - {"design"}
    assert {q.cli: q.name for q in sizing_run.OPTIONS} == options  # each flag -> its quantity's name as dest
    assert set(options.values()) == api
    assert set(requirements.KEYS) <= api and {q.name for q in drive.ASSUMPTIONS + drive.CONSTRAINTS} <= api
    doc = exo_opt.size.__doc__
    assert all(f"    {name} : " in doc for name in api)  # the API's parameter list, generated too


@pytest.mark.parametrize("args, keywords", [
    (["--samples", "51"], dict(samples=51)),
    (["--samples", "51", "--max-ratio", "300,elbow=250", "--min-speed", "0.5", "--ambient", "30",
      "--peak-current-multiple", "2.5", "--max-winding-C", "shoulder=110"],
     dict(samples=51, max_ratio={"*": 300, "elbow": 250}, min_speed_rad_s=0.5, ambient_C=30.0,
          peak_current_multiple=2.5, max_winding_C={"shoulder": 110})),
    (["--samples", "51", "--fastest", "--max-acc", "20", "--mode", "global"],
     dict(samples=51, fastest=True, max_acc_rad_s2=20.0, mode="global")),
    (["--samples", "51", "--springs", "auto"], dict(samples=51, springs="auto")),
])
def test_size_json_is_the_api_result(cli, args, keywords):
    from exo_opt.actuators.sizing_run import size_json
    from exo_opt.report_writer import dumps_json, stamped

    code, out, err = cli("size", PLANAR, *args, "--json")
    assert code == 0, err
    got = json.loads(out)
    assert got.pop("files_written") == []
    run = exo_opt.size(exo_opt.load_design(PLANAR), **keywords)
    assert run.feasible
    api = json.loads(dumps_json(stamped(size_json(run)), indent=None))  # print_json's stamp: schema, version
    assert without_times(got) == without_times(api)


def test_api_refuses_what_the_cli_refuses_naming_the_quantity(cli):
    design = exo_opt.load_design(PLANAR)
    with pytest.raises(InputError, match=r"ambient_C: 100\.0 is out of range: give a finite number of °C in \[-40, 85\]"):
        exo_opt.size(design, ambient_C=100.0)
    code, _, err = cli("size", PLANAR, "--ambient", "100")
    assert code == 2 and "--ambient: '100' is out of range: give a finite number of °C in [-40, 85]" in err
    with pytest.raises(InputError, match="give either peak_current_A or peak_current_multiple"):
        exo_opt.size(design, peak_current_A=3.0, peak_current_multiple=3.0)
    with pytest.raises(InputError, match="'knee' is not an actuated joint"):
        exo_opt.size(design, max_ratio={"knee": 100})
    with pytest.raises(InputError, match="above the ambient temperature"):
        exo_opt.size(design, max_winding_C=20.0)
    with pytest.raises(TypeError, match="max_rati"):
        exo_opt.size(design, max_rati=100)


def test_the_drifted_ranges_are_one_range_each():
    """Ambient: one range, -40 to 85 °C (drive electronics' industrial rating), at the CLI, the API, sweeps and the
    thermal check itself; winding maximum: above the ambient's lower bound (it must exceed the ambient)."""
    from exo_opt.actuators.select import JointRequirement, evaluate  # noqa: F401 (the check's own entry)
    from exo_opt.sweeps.tasks import TIMING_PARAMS

    assert sizing_run.BY_NAME["ambient_C"] is drive.AMBIENT and drive.AMBIENT_RANGE_C == (-40.0, 85.0)
    winding = sizing_run.BY_NAME["max_winding_C"]
    assert winding.lo == drive.AMBIENT.lo and winding.lo_open
    with pytest.raises(ExoOptError, match="ambient_C: 120"):
        evaluate(None, None, 120.0)  # refused before the drives are looked at
    from exo_opt.motion.timing import OPTIONS

    assert TIMING_PARAMS == OPTIONS[:5]  # the sweep's timing parameters are the CLI's timing options


@given(st.floats(allow_nan=True, allow_infinity=True), st.booleans())
@settings(max_examples=200, deadline=None)
def test_one_checker_takes_exactly_the_declared_range(x, lo_open):
    q = Quantity("stroke_mm", lo=0.0, hi=10.0, lo_open=lo_open, unit="mm")
    inside = math.isfinite(x) and (x > 0 if lo_open else x >= 0) and x <= 10
    for value, how in ((x, q.check), (repr(x), q.parse)):
        try:
            assert how(value) == x and inside
        except InputError as exc:
            assert not inside and str(exc).startswith("stroke_mm: ") and exc.quantities == ("stroke_mm",)
    try:
        q(repr(x))  # the argparse type: the same verdict, the message without the name (argparse adds the flag)
        assert inside
    except argparse.ArgumentTypeError as exc:
        assert not inside and str(exc).startswith(f"'{x!r}' is ")


def test_adding_a_drive_option_is_one_declaration(monkeypatch, cli):
    """A throwaway per-joint option appended to the declarations is at once a CLI option with its help, an API keyword,
    a sweep parameter of the size task, and checked where it enters, named."""
    from exo_opt import api

    new = Quantity("max_length_mm", help="longest drive, mm", lo=0.0, lo_open=True, hi=1e4, unit="mm", per_joint=True)
    monkeypatch.setattr(sizing_run, "OPTIONS", sizing_run.OPTIONS + (new,))  # the one line
    try:
        action = next(a for a in size_parser()._actions if "--max-length-mm" in a.option_strings)
        assert action.dest == "max_length_mm" and action.help.startswith("longest drive, mm; globally")
        api._declare_size()
        assert "max_length_mm" in inspect.signature(api.size).parameters
        assert new in sizing_run.sweep_options()
        assert sizing_run.check_options({"max_length_mm": {"elbow": 50}})["max_length_mm"] == {"elbow": 50.0}
        with pytest.raises(InputError, match=r"max_length_mm: -1 is out of range: give a finite number of mm in \(0"):
            sizing_run.check_options({"max_length_mm": -1})
        code, _, err = cli("size", PLANAR, "--max-length-mm", "elbow=-1")
        assert code == 2 and "--max-length-mm elbow: '-1' is out of range" in err
    finally:
        monkeypatch.undo()
        api._declare_size()
    assert "max_length_mm" not in inspect.signature(api.size).parameters


def test_spring_failure_is_a_requirements_key(tmp_path, cli):
    text = PLANAR.read_text()
    copy = tmp_path / "planar_arm.toml"
    for f in PLANAR.parent.iterdir():
        if f.is_file() and f.suffix != ".toml":
            (tmp_path / f.name).write_bytes(f.read_bytes())

    def with_requirements(table: str) -> Path:
        copy.write_text(table + "\n" + text)
        return copy

    code, out, err = cli("size", with_requirements('[requirements]\nspring_failure = "hold"\n'), "--samples", "51",
                         "--springs", "auto", "--json")
    assert code == 0, err
    assert json.loads(out)["springs"]["spring_failure"] == "hold"
    code, out, err = cli("size", copy, "--samples", "51", "--springs", "auto", "--spring-failure", "flag", "--json")
    assert code == 0 and json.loads(out)["springs"]["spring_failure"] == "flag"  # the option overrides the design
    for table, words in (('[requirements]\nspring_failure = "maybe"\n', "spring_failure: 'maybe' is not one of"),
                         ('[requirements.elbow]\nspring_failure = "hold"\n', "unknown key 'spring_failure'")):
        code, _, err = cli("size", with_requirements(table), "--samples", "51")
        assert code == 2 and words in err, err


@pytest.mark.parametrize("model, args", [(PLANAR, ()), ("glowinski9", ()), (PLANAR, ("--fastest", "--max-acc", "20")),
                                         (PLANAR, ("--top", "3"))])
def test_size_output_fits_100_columns(cli, model, args):
    code, out, err = cli("size", model, "--samples", "51", *args)
    assert code == 0, err
    assert [line for line in out.splitlines() if len(line) > 100] == []
    if not args:
        code, wide, _ = cli("size", model, "--samples", "51", "--wide")
        assert code == 0 and max(len(line) for line in wide.splitlines()) > 100  # --wide: every value on its line


def test_a_size_sweep_point_is_the_api_sizing_with_the_same_requirement():
    """The size task's parameters are the declarations (requirements included): a point with min_speed_rad_s = 4
    sizes as exo_opt.size(..., min_speed_rad_s=4) does, and differently from the one without it."""
    from exo_opt.sweeps.task import point_values
    from exo_opt.sweeps.tasks import size_run, size_setup

    state = size_setup(str(PLANAR), None)
    design = exo_opt.load_design(PLANAR)
    masses = []
    for given in ({"min_speed_rad_s": 4.0}, {}):
        p = point_values(state, {"samples": 51, "max_ratio": 300.0, **given})
        row = size_run(state, p)
        api = exo_opt.size(design, samples=51, max_ratio=300.0, **given).result
        assert row["total_mass_kg"] == pytest.approx(api.total_mass_kg, rel=1e-12)
        masses.append(row["total_mass_kg"])
    assert masses[0] > masses[1]  # the requirement binds (0.811 against 0.761 kg)


def test_drive_table_of_a_design_is_the_drive_options(tmp_path, cli):
    """[drive] takes the drive options' keys (drive.ASSUMPTIONS, CONSTRAINTS), globally and per joint, checked by
    their declarations; size uses them as the options would; an option replaces the design's value."""
    for f in PLANAR.parent.iterdir():
        if f.is_file() and f.suffix != ".toml":
            (tmp_path / f.name).write_bytes(f.read_bytes())
    copy = tmp_path / "planar_arm.toml"

    def sized(table, *args):
        copy.write_text(table + "\n" + PLANAR.read_text())
        return cli("size", copy, "--samples", "51", *args, "--json")

    code, out, err = sized("[drive]\nmax_ratio = 200\npeak_current_A = 3\n[drive.elbow]\nmax_ratio = 250\n")
    assert code == 0, err
    code, ref, err = cli("size", PLANAR, "--samples", "51", "--max-ratio", "200,elbow=250", "--peak-current-A", "3",
                         "--json")
    assert code == 0, err
    a, b = json.loads(out), json.loads(ref)
    assert a["total_mass_kg"] == b["total_mass_kg"] and a["joints"]["elbow"]["constraints"] == {"max_ratio": 250.0}
    assert without_times({**a, "design": None}) == without_times({**b, "design": None})
    code, out, err = sized("[drive]\nmax_ratio = 200\n", "--max-ratio", "300")
    assert code == 0 and json.loads(out)["joints"]["shoulder"]["constraints"] == {"max_ratio": 300.0}
    for table, words in (("[drive]\nmax_ratio = 0.5\n", "[drive].max_ratio: 0.5 is out of range"),
                         ("[drive]\nmax_rato = 5\n", "unknown key 'max_rato'"),
                         ("[drive.knee]\nmax_ratio = 5\n", "'knee' is not an actuated joint"),
                         ("[drive]\nmax_winding_C = 20\n", "above the ambient temperature")):
        code, _, err = sized(table)
        assert code == 2 and words in err, (table, err)


@settings(max_examples=200, deadline=None)
@given(st.integers(-10**6, 10**6))
def test_a_whole_number_text_not_in_digits_is_refused_as_that_not_as_no_whole_number(n):
    """Whole-number options take integer literals only: '1000' is 1000 (inside the range) or out of range, while
    '1e3' and '1000.0' are refused saying they are not written as whole numbers, with the digits to write (stop
    30: `--starts 1e3` was called "not a whole number"); a text with a fraction is not a whole number."""
    q = Quantity("count", "int", lo=0, hi=500)
    if 0 <= n <= 500:
        assert q.parse(str(n)) == n and type(q.parse(str(n))) is int
    else:
        with pytest.raises(InputError, match="is out of range: give a whole number in"):
            q.parse(str(n))
    for text in (f"{n}.0", f"{n:e}"):
        with pytest.raises(InputError, match=rf"'{re.escape(text)}' is not written as a whole number \({n} in digits\): "
                                             r"give a whole number in \[0, 500\]"):
            q.parse(text)
    with pytest.raises(InputError, match=r"is not a whole number: give"):
        q.parse(f"{n}.5")
