"""Issue 23 item 4: the command line and the Python API are one surface.

- Every command with --json declares the API function its options are the keywords of (commands.common.declare_api),
  or is listed in NO_API with the reason; every option of a declared command is a keyword of that function after
  commands.common.KEYWORDS' renames, except the output flags (--json, --plot, --csv, and those a command declares:
  catalog list's --limit of the text table, linkage bones' deprecated no-op --strict-rom).
- For the same inputs, `exo-opt CMD ... --json` prints exactly what exo_opt.serialize.to_json makes of the API's
  result (compared as parsed JSON after the same dumps, so float digits must agree too).
"""

from __future__ import annotations

import argparse
import inspect
import json
from pathlib import Path

import pytest
from conftest import command_leaves as leaves

import exo_opt
from exo_opt.cli import build_parser
from exo_opt.commands.common import KEYWORDS, SELECTORS, api_keywords
from exo_opt.device import resolve
from exo_opt.serialize import dumps, stamped

ROOT = Path(__file__).resolve().parents[1]
PLANAR = str(ROOT / "examples" / "planar_arm" / "planar_arm.toml")

# commands with --json and no API function, and why (the list is checked: a command leaving it fails the test)
NO_API = {
    ("size",): "size parses its options into the quantity names of exo_opt.actuators.sizing_run.OPTIONS and calls "
               "sizing_run.size_design, which exo_opt.size is: checked below against exo_opt.size itself",
}


def option_dests(parser) -> list[str]:
    return [a.dest for a in parser._actions if a.dest not in ("help", "version") and not isinstance(a, argparse._SubParsersAction)]


LEAVES = dict(leaves())
JSON_COMMANDS = [p for p, parser in LEAVES.items() if "json" in option_dests(parser)]


def test_the_parser_walk_finds_every_command():
    names = {" ".join(p) for p in JSON_COMMANDS}
    assert {"torques", "design check", "size", "catalog list", "catalog show", "catalog drives", "catalog import-mgdb",
            "sweep", "linkage lan", "linkage lan-adaptive", "linkage bones", "linkage cramer", "synth lan", "synth bones",
            "springs", "lan-dynamics", "report"} <= names


@pytest.mark.parametrize("path", JSON_COMMANDS, ids=" ".join)
def test_every_option_is_an_api_keyword(path):
    parser = LEAVES[path]
    declared = parser.get_default("_api")
    if declared is None:
        assert path in NO_API, f"{' '.join(path)} has --json but declares no API function (declare_api) and no reason"
        if path == ("size",):
            from exo_opt.commands import size as size_cmd

            outputs = tuple(a.dest for a in parser._actions if set(a.option_strings) & set(size_cmd.OUTPUT_FLAGS))
            assert _missing_keywords(parser, exo_opt.api.size, outputs) == []
        return
    assert path not in NO_API, f"{' '.join(path)} declares {declared}: drop it from NO_API"
    missing = _missing_keywords(parser, resolve(declared), parser.get_default("_outputs"))
    assert missing == [], f"{' '.join(path)}: options that are no keyword of {declared}: {missing}"


def _missing_keywords(parser, function, outputs) -> list[str]:
    params = inspect.signature(function).parameters
    return [d for d in option_dests(parser) if not d.startswith("_") and d not in outputs and d not in SELECTORS
            and KEYWORDS.get(d, d) not in params]


def test_api_keywords_renames_and_drops_what_it_should():
    args = build_parser().parse_args(["torques", PLANAR, "--no-exo", "--duration", "2", "--max-vel", "1", "--json"])
    kw = api_keywords(args, args._outputs)
    assert kw["design"] == PLANAR and kw["exo"] is False and kw["duration_s"] == 2.0 and kw["max_vel_rad_s"] == 1.0
    assert "json" not in kw and "plot" not in kw and "command" not in kw and not any(k.startswith("_") for k in kw)


def _api_json(result) -> dict:
    """What print_json prints of a result: stamped(to_json(result)), through the same dumps."""
    return json.loads(dumps(stamped(result), indent=None))


def _cli_json(cli, *argv) -> dict:
    code, out, err = cli(*argv)
    assert code == 0, err
    return json.loads(out)


# (argv of the command, the API call with the same inputs)
CASES = {
    "torques": (["torques", PLANAR, "--motion", "raise", "--samples", "51"],
                lambda: exo_opt.torques(PLANAR, "raise", samples=51)),
    "torques-limits": (["torques", PLANAR, "--timing", "toppra", "--max-vel", "2", "--max-acc", "8",
                        "--max-tau", "shoulder=30", "--samples", "41"],
                       lambda: exo_opt.torques(exo_opt.load_design(PLANAR), timing="toppra", max_vel_rad_s=2.0,
                                               max_acc_rad_s2=8.0, torque_limits={"shoulder": 30.0}, samples=41)),
    "torques-no-exo": (["torques", "glowinski9", "--no-exo", "--duration", "3", "--samples", "31"],
                       lambda: exo_opt.torques("glowinski9", exo=False, duration_s=3.0, samples=31)),
    "torques-session": (["torques", "glowinski9", "--session", "therapy", "--samples", "31"],
                        lambda: exo_opt.torques("glowinski9", session="therapy", samples=31)),
    "models": (["models"], lambda: exo_opt.models()),
    "design-check": (["design", "check", PLANAR], lambda: exo_opt.design_check(PLANAR)),
    "catalog-list": (["catalog", "list", "--manufacturer", "maxon", "--max-mass-kg", "0.05", "--peak-current-multiple", "3"],
                     lambda: exo_opt.catalog_list(manufacturer="maxon", max_mass_kg=0.05, peak_current_multiple=3.0)),
    "catalog-list-gearheads": (["catalog", "list", "--kind", "gearhead", "--min-cont-torque-Nm", "1"],
                               lambda: exo_opt.catalog_list("gearhead", min_cont_torque_Nm=1.0)),
    "catalog-show": (["catalog", "show", "MM_267121", "--supply-V", "12"],
                     lambda: exo_opt.catalog_show("MM_267121", supply_V=12.0)),
    "catalog-drives": (["catalog", "drives", "--motor", "MM_267121", "--peak-current-A", "3"],
                       lambda: exo_opt.catalog_drives("MM_267121", peak_current_A=3.0)),
    "sweep-list-tasks": (["sweep", "--list-tasks"], lambda: exo_opt.sweep_tasks()),
    "sweep-list-tasks-run": (["sweep", "--list-tasks"], lambda: exo_opt.run_sweep(list_tasks=True)),
    "sweep-list-tasks-design": (["sweep", PLANAR, "--list-tasks"], lambda: exo_opt.sweep_tasks(PLANAR)),
    "linkage-lan": (["linkage", "lan", "--dp", "10", "--dy", "5", "--xp", "1", "--fp", "100"],
                    lambda: exo_opt.solve_linkage("lan", D_p_mm=10, D_y_mm=5, x_p_mm=1, F_p_N=100)),
    "linkage-lan-adaptive": (["linkage", "lan-adaptive", "--theta-p", "30", "--theta-y", "20", "--dx", "5", "--dy", "0",
                              "--dz", "3", "--ra", "200"],
                             lambda: exo_opt.solve_linkage("lan-adaptive", theta_p_deg=30, theta_y_deg=20,
                                                           d_mm=(5, 0, 3), R_a_mm=200)),
    "linkage-bones": (["linkage", "bones", "--theta", "10", "20", "30", "40", "--upper-arm-mm", "300"],
                      lambda: exo_opt.solve_linkage("bones", theta_deg=(10, 20, 30, 40), upper_arm_mm=300)),
    "linkage-cramer": (["linkage", "cramer", "--theta", "10", "5", "5"],
                       lambda: exo_opt.solve_linkage("cramer", theta_deg=(10, 5, 5))),
    "linkage-cramer-outside-rom": (["linkage", "cramer", "--theta", "10", "20", "5", "--ignore-rom"],
                                   lambda: exo_opt.solve_linkage("cramer", theta_deg=(10, 20, 5), ignore_rom=True)),
    "synth-bones": (["synth", "bones", "--upper-arm-mm", "300"], lambda: exo_opt.synthesize("bones", upper_arm_mm=300)),
    "synth-lan": (["synth", "lan", "--starts", "0", "--stroke", "50"],
                  lambda: exo_opt.synthesize("lan", starts=0, stroke_mm=50)),
    "springs": (["springs", "ntu4", "--subject", "female", "--payload", "2"], lambda: exo_opt.design_springs("female", 2.0)),
    "springs-custom": (["springs", "ntu4", "--tbw", "70", "--upper-arm", "300", "--forearm", "350", "--com-upper", "130",
                        "--com-forearm", "150", "--payload", "2"],
                       lambda: exo_opt.design_springs(None, 2.0, tbw_kg=70, upper_arm_mm=300, forearm_mm=350,
                                                      com_upper_mm=130, com_forearm_mm=150)),
    "lan-dynamics": (["lan-dynamics", "--arm-mass", "2.44", "--arm-com", "135", "--grid-step", "5", "--theta-p", "10",
                      "--theta-y", "5"],
                     lambda: exo_opt.lan_dynamics(2.44, 135, grid_step_deg=5, theta_p_deg=10, theta_y_deg=5)),
}


@pytest.mark.parametrize("name", CASES)
def test_cli_json_equals_the_api_result(cli, name):
    argv, call = CASES[name]
    assert _cli_json(cli, *argv, "--json") == _api_json(call())


def test_cli_json_equals_the_api_result_animate(cli, tmp_path):
    """The same page, byte for byte, and the same JSON (the file name aside)."""
    cmd = _cli_json(cli, "animate", "glowinski9", "--colour", "torque", "--samples", "21", "--out", tmp_path / "a.html",
                    "--json")
    api = _api_json(exo_opt.animate("glowinski9", tmp_path / "b.html", colour="torque", samples=21))
    assert cmd.pop("out") == str(tmp_path / "a.html") and api.pop("out") == str(tmp_path / "b.html")
    assert cmd == api and (tmp_path / "a.html").read_bytes() == (tmp_path / "b.html").read_bytes()


def test_cli_json_equals_the_api_result_report(cli, tmp_path):
    cmd = _cli_json(cli, "report", PLANAR, "--out", tmp_path / "a", "--json")
    api = _api_json(exo_opt.report(PLANAR, tmp_path / "b"))
    assert cmd.pop("out") == str(tmp_path / "a") and api.pop("out") == str(tmp_path / "b")
    assert cmd == api
    assert json.loads((tmp_path / "a" / "results.json").read_text())["sizing"]["total_mass_kg"] == cmd["total_mass_kg"]


def test_cli_json_equals_the_api_result_sweep(cli, tmp_path):
    """The population form and a config sweep (the wall-clock fields and the folder aside)."""
    argv = ["glowinski9", "--body-mass-kg", "60,80", "--height-m", "1.7", "--samples", "11", "--backend", "serial"]
    api = _api_json(exo_opt.run_sweep("glowinski9", body_mass_kg="60,80", height_m="1.7", samples=11, backend="serial",
                                      progress=False))
    cmd = _cli_json(cli, "sweep", *argv, "--no-progress", "--json")
    assert cmd.pop("seconds") > 0 and api.pop("seconds") > 0 and cmd == api and len(cmd["cases"]) == 2
    config = tmp_path / "springs.toml"
    config.write_text('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.grid]\npayload_kg = [1, 2]\n')
    cmd = _cli_json(cli, "sweep", config, "--workers", "1", "--out", tmp_path / "a", "--no-progress", "--json")
    api = _api_json(exo_opt.run_sweep(config, workers=1, out=tmp_path / "b", progress=False))
    for obj, folder in ((cmd, "a"), (api, "b")):
        assert obj.pop("results") == str(tmp_path / folder / "results.csv")
        obj.pop("seconds"), obj.pop("points_per_s")
    assert cmd == api and cmd["ok"] == 2
    assert (tmp_path / "a" / "results.csv").read_text().count("\n") == (tmp_path / "b" / "results.csv").read_text().count("\n")


def test_cli_json_equals_the_api_result_import_mgdb(cli, tmp_path):
    from test_mgdb import mgdb_dir

    folder = mgdb_dir()
    if folder is None:
        pytest.skip("no MGDB CSV folder ($EXO_OPT_MGDB or ../shared/data/mgdb)")
    cmd = _cli_json(cli, "catalog", "import-mgdb", folder, "--out", tmp_path / "a.toml", "--json")
    api = _api_json(exo_opt.catalog_import_mgdb(folder, tmp_path / "b.toml"))
    assert cmd.pop("out") == str(tmp_path / "a.toml") and api.pop("out") == str(tmp_path / "b.toml")
    assert cmd == api and (tmp_path / "a.toml").read_bytes() == (tmp_path / "b.toml").read_bytes()


def test_cli_json_equals_the_api_result_size(cli):
    """size --json is exo_opt.to_json of exo_opt.size's result, but for the files the command wrote (none here)."""
    cmd = _cli_json(cli, "size", PLANAR, "--samples", "101", "--max-ratio", "300", "--json")
    assert cmd.pop("files_written") == []
    api = _api_json(exo_opt.size(exo_opt.load_design(PLANAR), samples=101, max_ratio=300))
    assert cmd.pop("seconds") > 0 and api.pop("seconds") > 0  # the selection's wall time: the one field that differs
    assert cmd == api


def test_study_refusals_are_the_apis(cli, tmp_path):
    """A study run takes minutes: its refusals (an unknown name, an unwritable folder) are compared instead."""
    for argv, call in ((["study", "nosuch,glowinski"], lambda: exo_opt.run_studies("nosuch,glowinski")),
                       (["study", "ntu", "--out", "/proc/x"], lambda: exo_opt.run_studies("ntu", "/proc/x"))):
        _same_answer(cli, argv, call)
        with pytest.raises(exo_opt.ExoOptError):
            call()


def as_command_says(exc, argv) -> str:
    """The API's refusal as the command words it: each keyword it names replaced by the command's flag
    (errors.cli_flags with commands.common.option_flags, what the command's api_call does)."""
    from exo_opt.commands.common import option_flags
    from exo_opt.errors import cli_flags

    path = next(p for p in sorted(LEAVES, key=len, reverse=True) if tuple(argv[:len(p)]) == p)
    try:
        with cli_flags(option_flags(LEAVES[path]), substitute=True):
            raise exc
    except exo_opt.ExoOptError as worded:
        return str(worded)


def test_a_failing_api_call_is_the_commands_refusal(cli):
    """The same refusal whichever surface is used: the API's names the keywords, the command's the flags."""
    code, _, err = cli("torques", PLANAR, "--columns", "x")
    with pytest.raises(exo_opt.ExoOptError) as exc:
        exo_opt.torques(PLANAR, columns="x")
    assert str(exc.value) == "columns and filter_hz apply to trajectory FILE only"  # keywords, not flags
    assert code == 2 and err.endswith(f"error: {as_command_says(exc.value, ['torques'])}\n")
    assert as_command_says(exc.value, ["torques"]) == "--columns and --filter-hz apply to --trajectory FILE only"


def _same_answer(cli, argv, call):
    """The command and the API agree: the same JSON, or the same refusal (the API's message in the command's line)."""
    code, out, err = cli(*argv, "--json")
    try:
        result = call()
    except exo_opt.ExoOptError as exc:
        assert code == 2 and as_command_says(exc, argv) in err, (argv, str(exc), err)
        return
    assert code == 0, (argv, err)
    assert json.loads(out) == _api_json(result)


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

ANGLE = st.floats(-180, 180, allow_nan=False)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tp=ANGLE, ty=ANGLE, fp=st.floats(-5000, 5000), ignore=st.booleans())
def test_linkage_lan_cli_equals_api_at_any_pose(cli, tp, ty, fp, ignore):
    """Any pose and force the options accept: the same numbers or the same refusal (ROM, singularity)."""
    argv = ["linkage", "lan", "--theta-p", repr(tp), "--theta-y", repr(ty), "--fp", repr(fp)] + ["--ignore-rom"] * ignore
    _same_answer(cli, argv, lambda: exo_opt.solve_linkage("lan", theta_p_deg=tp, theta_y_deg=ty, F_p_N=fp,
                                                          ignore_rom=ignore))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mass=st.floats(0, 1000), torque=st.floats(0, 1e5), kind=st.sampled_from(["motor", "gearhead"]))
def test_catalog_list_cli_equals_api_for_any_filter(cli, mass, torque, kind):
    argv = ["catalog", "list", "--kind", kind, "--max-mass-kg", repr(mass), "--min-cont-torque-Nm", repr(torque)]
    _same_answer(cli, argv, lambda: exo_opt.catalog_list(kind, max_mass_kg=mass, min_cont_torque_Nm=torque))


@pytest.mark.parametrize("argv, call", [
    (["synth", "lan", "--starts", "-1"], lambda: exo_opt.synthesize("lan", starts=-1)),
    (["synth", "lan", "--seed", "4294967296"], lambda: exo_opt.synthesize("lan", seed=2**32)),
    (["synth", "lan", "--starts", "1.5"], lambda: exo_opt.synthesize("lan", starts=1.5)),
    (["synth", "nosuch"], lambda: exo_opt.synthesize("nosuch")),
])
def test_the_api_refuses_what_the_command_refuses(cli, argv, call):
    """Refused by the option's type (exit 2) and by the API (one ExoOptError naming the input), not run."""
    code, _, err = cli(*argv)
    assert code == 2
    with pytest.raises(exo_opt.ExoOptError) as exc:
        call()
    assert argv[-2].lstrip("-") in str(exc.value) or argv[-1] in str(exc.value)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), 1001.0])
def test_the_api_refuses_what_the_option_refuses(cli, bad):
    """An out-of-range filter: the option refuses it (exit 2) and so does the API (no silent empty list)."""
    code, _, err = cli("catalog", "list", "--max-mass-kg", repr(bad))
    assert code == 2 and "--max-mass-kg" in err
    with pytest.raises(exo_opt.ExoOptError, match="--max-mass-kg"):
        exo_opt.catalog_list(max_mass_kg=bad)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(vel=st.one_of(st.none(), st.floats(0.05, 20)), duration=st.one_of(st.none(), st.floats(0.2, 10)),
       timing=st.sampled_from([None, "cosine", "minjerk", "toppra"]))
def test_torques_cli_equals_api_for_any_limits(cli, vel, duration, timing):
    """Timing limits a user types: the same timed torques (every sample) or the same refusal from both surfaces."""
    argv = ["torques", PLANAR, "--motion", "raise", "--samples", "21"]
    argv += [] if vel is None else ["--max-vel", repr(vel)]
    argv += [] if duration is None else ["--duration", repr(duration)]
    argv += [] if timing is None else ["--timing", timing]
    acc = 20.0 if timing == "toppra" else None  # toppra needs an acceleration limit
    argv += [] if acc is None else ["--max-acc", "20"]
    _same_answer(cli, argv, lambda: exo_opt.torques(PLANAR, "raise", timing=timing, samples=21, duration_s=duration,
                                                    max_vel_rad_s=vel, max_acc_rad_s2=acc))
