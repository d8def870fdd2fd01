"""`exo-opt size`: drive options globally or per joint, echoed where applied; hostile values refused with exit 2."""

import json

import pytest

from exo_opt.actuators.catalog import PAPER_CATALOG

OPTIONS = ["--max-winding-C", "--peak-current-A", "--peak-current-multiple", "--supply-V", "--max-ratio",
           "--max-reflected-inertia-kg-m2", "--max-diameter-mm"]
HOSTILE = ["nan", "NaN", "inf", "-inf", "0", "-1", "1e400", "abc", "", "z4=nan", "z4=0", "z4=-2", "z4=inf",
           "z4=5,z4=6", "z4=5,z4_shoulder_flexion=6", "z9=5", "shoulder=5", "z4", "5,6", "z4=", "=5", ",", "5,,z4=6"]


def refused(cli, *args):
    code, out, err = cli("size", "glowinski9", "--samples", 51, *args)
    assert code == 2, (args, out, err)
    assert out == "" and "Traceback" not in err and err.strip().count("\n") == 0, (args, err)
    return err


@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("value", HOSTILE)
def test_hostile_values_are_refused(cli, option, value):
    assert option in refused(cli, f"{option}={value}")  # the = form passes "-inf" as a value, not an option


@pytest.mark.parametrize("args, message", [
    (("--max-ratio", "0.5"), "out of range: give a finite number in [1, 1e+06]"),
    (("--peak-current-multiple", "0.9"), "out of range: give a finite number in [1, 20]"),
    (("--peak-current-multiple", "25"), "in [1, 20]"),
    (("--max-winding-C", "20"), "above the ambient temperature"),
    (("--max-winding-C", "70", "--ambient", "80"), "above the ambient temperature"),
    (("--max-winding-C", "400"), "of °C in (-40, 300]"),
    (("--max-ratio", "z4=5,z4=6"), "joint z4 is given twice"),
    (("--max-ratio", "z4=5,z4_shoulder_flexion=6"), "joint z4 is given twice"),
    (("--max-ratio", "z9=5"), "'z9' is not an actuated joint of glowinski9"),
    (("--max-ratio", "5,6"), "2 values without a joint"),
    (("--peak-current-A", "5", "--peak-current-multiple", "3"), "either --peak-current-A or --peak-current-multiple"),
    (("--peak-current-A", "z4=5", "--peak-current-multiple", "z4=3,z5=3"), "for z4, not both"),
    (("--manufacturer", "Acme"), "manufacturer 'Acme' is not in the catalog"),
    (("--manufacturer", "Maxon,maxon"), "given twice"),
    (("--manufacturer", "z4="), "give manufacturer names"),
    (("--manufacturer", "z4=Maxon,z4=Faulhaber"), "joint z4 is given twice"),
    (("--ambient", "nan"), "--ambient"),
    (("--ambient", "-300"), "--ambient"),
    (("--top", "0"), "--top"),
    (("--top", "-3"), "--top"),
    (("--samples", "1"), "--samples"),
    (("--strict", "--allow-unverified"), "contradict"),
    (("--paper-kits", "--max-ratio", "100"), "--paper-kits takes no drive options"),
    (("--catalog", PAPER_CATALOG), "--allow-unverified"),
])
def test_refusals_name_the_input(cli, args, message):
    assert message in refused(cli, *args)


@pytest.mark.parametrize("args", [("--max-reflected-inertia-kg-m2", "z6=1e-12"), ("--max-diameter-mm", "1")])
def test_constraints_that_exclude_every_drive_are_no_feasible_design(cli, args):
    # valid input without an answer: exit 1 (issue 20), the message on stdout with the joints that fit
    code, out, err = cli("size", "glowinski9", "--samples", 51, *args)
    assert code == 1 and "Traceback" not in err and "the constraints exclude every one" in out, (code, out, err)


def test_argparse_rejects_non_integers(cli):
    for args in (("--top", "nan"), ("--samples", "1.5"), ("--top", "1e3")):
        code, out, err = cli("size", "glowinski9", *args)
        assert code == 2 and out == "" and "Traceback" not in err


def test_options_echoed_only_where_applied(cli):
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--json", "--max-ratio", "150,z8=300",
                         "--supply-V", "z4=48", "--manufacturer", "Maxon", "--max-winding-C", "110")
    assert code == 0, err
    obj = json.loads(out)
    joints = obj["joints"]
    z4, z8, z2 = joints["z4_shoulder_flexion"], joints["z8_wrist_deviation"], joints["z2_shoulder_rotation"]
    assert z8["constraints"] == {"max_ratio": 300.0} and z2["constraints"] == {"max_ratio": 150.0}
    assert z8["ratio"] <= 300.0 and all(j["ratio"] <= 150.0 for n, j in joints.items() if n != "z8_wrist_deviation")
    # issue 26: the top level always states the assumptions (those most joints share); a joint that differs states its own
    assert z4["assumptions"]["supply_V"] == 48.0 and "assumptions" not in z2
    assert obj["assumptions"]["supply_V"] is None and obj["assumptions"]["joints_with_their_own"] == ["z4_shoulder_flexion"]
    assert all((j.get("assumptions") or obj["assumptions"])["max_winding_C"] == 110.0 for j in joints.values())
    assert obj["manufacturers"] == ["Maxon"] and all(j["motor"].startswith("MM_") for j in joints.values())
    assert all(j["max_winding_temperature_C"] == 110.0 and j["winding_temperature_C"] <= 110.0 for j in joints.values())
    assert all(j["unverified"] == {} and j["mass_source"] == "catalog" for j in joints.values())
    # without options: shared assumptions at the top, no constraints anywhere
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--json", "--motions", "variant1")
    obj = json.loads(out)
    assert obj["assumptions"]["supply_V"] is None and obj["allow_unverified"] is False
    assert not any("constraints" in j or "assumptions" in j for j in obj["joints"].values())
    # the text table names the limits and the assumptions
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--motions", "variant1", "--max-ratio", "z4=100",
                         "--supply-V", "z4=48")
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.startswith("z4 "))
    assert line.rstrip().endswith("N≤100")
    assert max(len(x) for x in out.splitlines() if x.startswith(("axis", "z", "---"))) <= 100  # the default table
    code, wide, err = cli("size", "glowinski9", "--samples", 51, "--motions", "variant1", "--max-ratio", "z4=100",
                          "--wide")
    line = next(x for x in wide.splitlines() if x.startswith("z4_shoulder_flexion"))
    assert line.rstrip().endswith("N≤100") and "J·N²" in wide
    assert "assumptions at z4_shoulder_flexion:\n  - supply 48 V" in out
    assert "drives left out at z4_shoulder_flexion:\n  - ratio > 100" in out


def test_global_mode_and_top(cli):
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--motions", "variant3", "--mode", "global",
                         "--top", 3, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["mode"] == "global" and obj["nodes"] >= 1
    for j in obj["joints"].values():
        assert j["top"][0]["drive"] == j["drive"] and 1 <= len(j["top"]) <= 3


def test_user_catalog_with_unknowns_needs_the_opt_in(cli):
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--motions", "variant1", "--catalog", PAPER_CATALOG,
                         "--allow-unverified")
    assert code == 0, err
    assert "WARNING: the drives at" in out and "placeholders" in out and "feeds back the design's drive mass" in out
