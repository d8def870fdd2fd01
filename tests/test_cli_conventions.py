"""Terminal and JSON conventions, checked on every command by walking the argparse parser.

- `-V` is `--version`;
- a mistyped verb, option or choice gets "did you mean ..." naming the right one (difflib);
- every failing command given --json prints one JSON error object on stdout besides the line on stderr,
  for usage errors (argparse) and for refused inputs (ExoOptError);
- a missing design file says "not found"; `--motion` defaults to the design's first motion (said in --help);
- `sweep --list-tasks` names a design's columns after its joints, and `--json` prints JSON.
"""

import json

import pytest
from conftest import command_leaves as leaves


EXAMPLE = "examples/planar_arm/planar_arm.toml"


LEAVES = list(leaves())
IDS = [" ".join(p) for p, _ in LEAVES]


def options(parser):
    return [o for a in parser._actions for o in a.option_strings if o.startswith("--") and o not in ("--help",)]


def test_the_walk_finds_every_command():
    top = {p[0] for p, _ in LEAVES}
    assert {"models", "design", "torques", "size", "catalog", "sweep", "animate", "report", "study"} <= top
    assert len(LEAVES) >= 15


def test_dash_v_is_version(cli):
    code, out, err = cli("-V")
    code2, out2, err2 = cli("--version")
    assert code == code2 == 0 and out == out2 and out.startswith("exo-opt ")


def test_a_mistyped_verb_gets_a_suggestion(cli):
    for path, _ in LEAVES:
        word = path[-1]
        if len(word) < 5:
            continue
        typo = word[:-2] + word[-1]  # one letter dropped
        code, out, err = cli(*path[:-1], typo)
        assert code == 2 and f"did you mean {word}?" in err, (path, err)


@pytest.mark.parametrize("path,parser", LEAVES, ids=IDS)
def test_every_option_of_every_command_gets_a_suggestion_when_mistyped(cli, path, parser):
    for option in options(parser):
        if len(option) < 7:  # --out, --json: too short to tell from others by one letter
            continue
        typo = option[:4] + option[5:]  # a letter dropped inside
        code, out, err = cli(*path, typo)
        assert code == 2, (path, option, err)
        assert "did you mean" in err and option in err.split("did you mean", 1)[1], (path, option, err)


@pytest.mark.parametrize("path,parser", LEAVES, ids=IDS)
def test_every_failing_command_with_json_prints_a_json_error(cli, path, parser):
    if "--json" not in options(parser):
        pytest.skip(f"{' '.join(path)} has no --json")
    code, out, err = cli(*path, "--json", "--no-such-option")
    assert code == 2 and err.strip()
    obj = json.loads(out)
    assert obj["exit_status"] == 2 and obj["error"] and obj["error"] in err and obj["schema_version"] >= 1
    assert obj["command"] == err.split(": error:", 1)[0]


@pytest.mark.parametrize("verb,extra", [(("torques",), ()), (("size",), ()), (("design", "check"), ()), (("sweep",), ()),
                                        (("animate",), ("--out", "x.html")), (("report",), ("--out", "r"))])
def test_a_missing_design_file_is_named_and_a_json_error(cli, tmp_path, monkeypatch, verb, extra):
    monkeypatch.chdir(tmp_path)
    for name in ("exo3.tml", "exo3.toml"):
        code, out, err = cli(*verb, name, *extra, "--json")
        assert code == 2, err
        assert "not found" in err or "does not exist" in err, err
        assert "unknown model" not in err
        assert json.loads(out)["error"] in err
    assert not any(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("command", ["torques", "animate"])
def test_motion_defaults_to_the_first_and_help_says_so(cli, tmp_path, command):
    parser = dict(LEAVES)[(command,)]
    help_text = next(a.help for a in parser._actions if "--motion" in a.option_strings)
    assert "default: its first" in help_text
    extra = ("--out", tmp_path / "a.html") if command == "animate" else ()
    code, out, err = cli(command, EXAMPLE, *extra, "--json")
    assert code == 0, err
    if command == "torques":
        assert json.loads(out)["motion"] == "raise"  # the design's first [[motions]]
    else:
        assert "raise" in json.loads(out)["title"]


def test_list_tasks_per_design_in_json(cli):
    code, out, err = cli("sweep", EXAMPLE, "--list-tasks", "--json")
    assert code == 0, err
    tasks = json.loads(out)["tasks"]
    cols = tasks["torques"]["columns"]
    assert "peak_tau_shoulder_Nm" in cols and "peak_tau_elbow_Nm" in cols
    assert not any("yaw" in c or "z4" in c for c in cols)
    assert all(t["columns_for"] == EXAMPLE for t in tasks.values())
    code, out, err = cli("sweep", "--list-tasks", "--json")
    assert code == 0 and len(json.loads(out)["tasks"]) > len(tasks)  # the device tasks too
    code, out, err = cli("sweep", EXAMPLE, "--list-tasks")
    assert code == 0 and "results (examples/planar_arm/planar_arm.toml): peak_tau_shoulder_Nm" in out
