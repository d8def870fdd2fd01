"""`exo-opt linkage bones`, `exo-opt synth bones`, `exo-opt study bones`: outputs and bad input."""

import json

import numpy as np
import pytest


def test_linkage_json_fields(cli):
    code, out, err = cli("linkage", "bones", "--theta", 10, 20, 30, 40, "--json")
    assert code == 0, err
    res = json.loads(out)
    assert len(res["q_mm"]) == 5
    assert np.array(res["jacobian_mm_per_rad"]).shape == (5, 4)
    assert res["max_elevation_torque_Nm"] > 22.0
    assert res["in_table_4_1"] is True
    assert np.array(res["arm_jacobian"]).shape == (4, 4)


def test_linkage_text_table(cli):
    code, out, err = cli("linkage", "bones", "--theta", 0, 0, 0, 0, "--ignore-rom")  # home: outside Table 4.1
    assert code == 0, err
    assert "TTV-CTL0" in out and "max pure-elevation torque" in out and "N·m" in out and "N m" not in out


def test_linkage_refuses_poses_outside_table_4_1_unless_ignore_rom(cli):
    code, out, err = cli("linkage", "bones", "--theta", 0, 0, 0, 0)
    assert code == 2 and out == "" and "outside Table 4.1" in err and "--ignore-rom" in err
    code, out, err = cli("linkage", "bones", "--theta", 0, 0, 0, 0, "--ignore-rom", "--json")
    assert code == 0 and json.loads(out)["in_table_4_1"] is False
    # --strict-rom: deprecated, a no-op with a warning (the refusal is the default)
    code, out, err = cli("linkage", "bones", "--theta", 10, 20, 30, 40, "--strict-rom")
    assert code == 0 and "deprecated" in err


@pytest.mark.parametrize(
    "args, message",
    [
        (("--theta", 0, 60, 0, 0), "theta2 (pitch) = 60.0 deg is outside"),
        (("--theta", 0, 0, 0, 90), "theta4 (elbow) = 90.0 deg is outside"),
        (("--theta", 0, 0, 0, 0, "--strict-rom"), "outside Table 4.1"),
        (("--theta", 0, 0, 0, 0, "--ignore-rom", "--upper-arm-mm", 500), "--upper-arm-mm: '500' is out of range: give a "
                                                                          "finite number of mm in [279, 444]"),
        (("--theta", 50, -45, 81, 0, "--upper-arm-mm", 444), "unreachable"),
        (("--theta", 0, 0, 0, 0, "--upper-arm-mm", 500), "--upper-arm-mm: '500'"),
        (("--theta", 0, 0, 0, 0, "--param2-in", "nan"), "--param2-in: 'nan' is not finite"),
        (("--theta", 0, "nan", 0, 0), "finite"),
    ],
)
def test_linkage_bad_input(cli, args, message):
    code, out, err = cli("linkage", "bones", *args)
    assert code != 0
    assert message in err
    assert "Traceback" not in err


def test_linkage_wrong_angle_count(cli):
    code, out, err = cli("linkage", "bones", "--theta", 0, 0, 0)
    assert code != 0 and "Traceback" not in err


def test_synth_json(cli):
    code, out, err = cli("synth", "bones", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["param1"]["seed_choice_in"] == 8.0
    assert len(res["param23"]["optimum_in"]) == 2


def test_study_writes_report(cli, tmp_path):
    code, out, err = cli("study", "bones", "--out", tmp_path)
    assert code == 0, err
    d = tmp_path / "bones"
    readme = (d / "README.md").read_text()
    assert "## Assumptions and deviations" in readme and "76.8" in readme
    for fig in ("polytope_minus50", "lift_vs_param1", "axis_ratio_param23", "spring_linearisation"):
        assert (d / f"{fig}.png").exists()
    res = json.loads((d / "results.json").read_text())
    assert res["cylinders"]["joint_box_reachable"] is True
