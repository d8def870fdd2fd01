"""CLI of the lan shoulder: `exo-opt linkage lan`, `linkage lan-adaptive`, `synth lan` (seed 004)."""

import json

import pytest

KEYS = {"D_p_mm", "D_y_mm", "theta_1_deg", "theta_2_deg", "theta_7_deg", "tau_p_Nm", "tau_y_Nm", "singular", "nearest_singularity"}


def test_inverse_and_forward_forms_share_keys_and_round_trip(cli):
    code, out, err = cli("linkage", "lan", "--theta-p", 30, "--theta-y", 20, "--fp", 100, "--fy", 50, "--json")
    assert code == 0, err
    a = json.loads(out)
    assert KEYS <= set(a) and set(a["nearest_singularity"]) >= {"type", "distance_deg"}
    assert a["singular"] is False
    code, out, err = cli("linkage", "lan", "--dp", a["D_p_mm"], "--dy", a["D_y_mm"], "--fp", 100, "--fy", 50, "--json")
    assert code == 0, err
    b = json.loads(out)
    assert set(a) == set(b)
    # JSON floats carry ~16 digits: the round trip is round-off only
    assert abs(b["theta_p_deg"] - 30) < 1e-8 and abs(b["theta_y_deg"] - 20) < 1e-8
    assert abs(b["tau_p_Nm"] - a["tau_p_Nm"]) < 1e-8


def test_neutral_pose_text_output(cli):
    code, out, err = cli("linkage", "lan", "--theta-p", 0, "--theta-y", 0)
    assert code == 0 and "D_p_mm" in out and "Type 4" in out


@pytest.mark.parametrize(
    "args,msg",
    [
        (("--theta-p", -40, "--theta-y", 0), "Type 4"),
        (("--theta-p", 95, "--theta-y", 0), "Type 5"),
        (("--theta-p", 0, "--theta-y", -75), "Type 1"),
        (("--theta-p", -29, "--theta-y", 75), "Type 3"),
        (("--dp", 200, "--dy", 0), "--dp"),
        (("--dp", 0, "--dy", 120), "--dy"),
        (("--theta-p", 10), "both --theta-p and --theta-y"),
        (("--theta-p", 10, "--theta-y", 0, "--dp", 1, "--dy", 1), "not both"),
        ((), "either"),
        (("--theta-p", "nan", "--theta-y", 0), "finite"),
        (("--theta-p", 0, "--theta-y", 90), "--theta-y"),  # was: tau_p = 1.4e17 N·m, 'singular: no'
        (("--theta-p", 0, "--theta-y", 400), "--theta-y"),
        (("--dp", 0, "--dy", 0, "--xp", 1000), "--xp"),  # the spring deflection, not --dp, is what is out of reach
    ],
)
def test_bad_inputs(cli, args, msg):
    code, out, err = cli("linkage", "lan", *args)
    assert code != 0 and msg in err and "Traceback" not in err


def test_poses_outside_the_rom_are_refused_unless_ignore_rom(cli):
    """The convention of every linkage command: a reachable pose outside the ROM -> exit 2 naming --ignore-rom;
    with it, computed. (Unreachable poses are refused first, naming the singularity or limit.)"""
    for verb, extra in (("lan", ()), ("lan-adaptive", ("--dx", 0, "--dy", 0, "--dz", 0))):
        code, out, err = cli("linkage", verb, "--theta-p", 80, "--theta-y", 0, *extra)
        assert code == 2 and out == "" and "outside the ROM" in err and "--ignore-rom" in err, err
        code, out, err = cli("linkage", verb, "--theta-p", 80, "--theta-y", 0, *extra, "--ignore-rom", "--json")
        assert code == 0 and abs(json.loads(out)["theta_p_deg"] - 80) < 1e-9, err
    # the forward form: displacements whose pose lies outside the ROM
    code, out, err = cli("linkage", "lan", "--dp", 39.9, "--dy", 0)
    assert code == 2 and "outside the ROM" in err and "--dp" in err
    code, out, err = cli("linkage", "lan", "--dp", 39.9, "--dy", 0, "--ignore-rom", "--json")
    assert code == 0 and json.loads(out)["in_rom"] is False


def test_adaptive_prints_no_python_list(cli):
    code, out, err = cli("linkage", "lan-adaptive", "--theta-p", 0, "--theta-y", 2.5, "--dx", 50, "--dy", -50, "--dz", 50)
    assert code == 0 and "[" not in out and "d_x_mm" in out and "d_z_mm" in out


def test_adaptive_cli_table5(cli):
    code, out, err = cli("linkage", "lan-adaptive", "--theta-p", 0, "--theta-y", 2.5, "--dx", 50, "--dy", -50, "--dz", 50, "--json")
    assert code == 0, err
    r = json.loads(out)
    assert {"x_a_mm", "theta_a1_deg", "theta_a2_deg", "theta_ap_deg", "theta_ay_deg"} <= set(r)
    # Table 5 (0.1 rounding + pose rounding, see tests/test_adaptive.py)
    assert abs(r["x_a_mm"] - 32.6) < 0.17 and abs(r["theta_a1_deg"] + 17.5) < 0.07 and abs(r["theta_a2_deg"] - 16.1) < 0.07


@pytest.mark.parametrize(
    "args,msg",
    [
        (("--dx", 300, "--dy", 0, "--dz", 0), "R_a"),
        (("--dx", 0, "--dy", 0, "--dz", 0, "--ra", -5), "--ra"),
        (("--dx", 0, "--dy", 0, "--dz", 0, "--theta-y", 95), "--theta-y"),
    ],
)
def test_adaptive_bad_inputs(cli, args, msg):
    base = ["--theta-p", 0, "--theta-y", 0]
    args = list(args)
    if "--theta-y" in args:
        base = ["--theta-p", 0]
    code, out, err = cli("linkage", "lan-adaptive", *base, *args)
    assert code != 0 and msg in err and "Traceback" not in err


def test_synth_cli_bad_inputs(cli):
    code, out, err = cli("synth", "lan", "--motor-force", -10)
    assert code != 0 and "--motor-force" in err and "Traceback" not in err
    code, out, err = cli("synth", "lan", "--stroke", 1)
    assert code != 0 and "--stroke" in err and "Traceback" not in err


def test_near_singular_pose_is_refused_with_type_and_distance(cli):
    """(75, 87) deg: 0.85 m per N, 3 deg from theta_y = 90 (Type 8); the old 1 m bound printed 'singular: no'."""
    from exo_opt.devices.lan import mechanism as lan

    assert lan.MAX_MOMENT_ARM_M == 2 * lan.ROM_MAX_MOMENT_ARM_M < 0.85
    code, out, err = cli("linkage", "lan", "--theta-p", 75, "--theta-y", 87, "--ignore-rom", "--fp", 220, "--fy", 220)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "output angles" in err and "3 deg from" in err and "0.62 m" in err


def test_forward_pair_inside_table2_travel_is_told_why_not_to_stay_inside_it(cli):
    """D_p, D_y each at Table 2's upper end: inside the travel, but the pair is no ROM pose (theta_y = 90.7 deg)."""
    code, out, err = cli("linkage", "lan", "--dp", 39.33, "--dy", 40.82)
    assert code == 2 and "each lies within Table 2's travel" in err and "give displacements within" not in err
    code, out, err = cli("linkage", "lan", "--dp", 39.33, "--dy", 60, "--ignore-rom")
    assert code == 2 and "give displacements within Table 2's ranges" in err


@pytest.mark.parametrize("value", ["1e-300", "10", "49.9", "500.1", "1e300"])
@pytest.mark.parametrize("flag", ["--ra", "--ri"])
def test_adaptive_radii_bounded_to_a_shoulder(cli, flag, value):
    code, out, err = cli("linkage", "lan-adaptive", "--theta-p", 10, "--theta-y", 0, "--dx", 0, "--dy", 0, "--dz", 0,
                         flag, value)
    assert code == 2 and flag in err and "[50, 500]" in err and out == ""


def test_adaptive_library_refuses_implausible_radius():
    from exo_opt.devices.lan import adaptive
    from exo_opt.errors import ExoOptError

    with pytest.raises(ExoOptError, match="R_a = 0.001 mm"):
        adaptive.forward(0.1, 0.0, [0, 0, 0], r_a=1e-6)
