"""`exo-opt linkage cramer` and `exo-opt study cramer` (seed 003, Chapter 3)."""

import json

import numpy as np
import pytest

from exo_opt.devices.cramer import kinematics as k


def test_json_output(cli):
    code, out, err = cli("linkage", "cramer", "--theta", 30, -5, 40, "--json")
    assert code == 0, err
    res = json.loads(out)
    th = np.radians([30.0, -5.0, 40.0])
    # 1e-12: the command calls the same functions; only JSON float round-trip differs
    assert np.allclose(res["q_deg"], np.degrees(k.servo_angles(th)), atol=1e-12)
    assert np.array(res["jacobian"]).shape == (4, 3)
    assert np.allclose(res["jacobian"], k.jacobian(th), atol=1e-12)
    assert res["q_names"] == ["q11", "q12", "q21", "q22"]
    assert set(res["max_torque_Nm"]) == {"theta_F", "theta_R", "theta_S"}
    assert all(v > 0 for v in res["max_torque_Nm"].values())


def test_text_output(cli):
    code, out, err = cli("linkage", "cramer", "--theta", 0, 0, 0)
    assert code == 0, err
    assert "q11" in out and "max pure torque N·m" in out


@pytest.mark.parametrize("args, message", [
    (("--theta", 0, 20, 0), "outside [-15, 10]"),  # Table 3.1 radial limit
    (("--theta", 0, 60, 0, "--ignore-rom"), "unreachable: a rod hits the forearm"),
    (("--theta", 130, 0, 0, "--ignore-rom"), "unreachable: the two rods collide"),
    (("--theta", 0, 0, "nan"), "--theta: 'nan' is not finite: give a finite number of deg in [-180, 180]"),
    (("--theta", 400, 0, 0, "--ignore-rom"), "--theta: '400' is out of range"),
    (("--theta", 0, 0), "expected 3 arguments"),
    (("--theta", 0, "x", 0), "--theta: 'x' is not a number"),
])
def test_bad_input(cli, args, message):
    code, out, err = cli("linkage", "cramer", *args)
    assert code != 0
    assert message in err
    assert "Traceback" not in err
    assert err.strip().count("\n") <= 2  # one error line (argparse adds its usage lines)


def test_study_writes_report(cli, tmp_path):
    code, out, err = cli("study", "cramer", "--out", tmp_path)
    assert code == 0, err
    d = tmp_path / "cramer"
    readme = (d / "README.md").read_text()
    assert "## Assumptions and deviations" in readme and "Table 3.1" in readme
    res = json.loads((d / "results.json").read_text())
    assert res["box"]["unreachable"] == [] and res["box"]["random_unreachable"] == 0
    assert res["jacobian_fd_max_abs_error"] < 1e-8  # see test_cramer.py for the tolerance
    for stem in ("servo_angles", "torque_polytope_home", "torque_over_rom", "reachability_slices"):
        assert (d / f"{stem}.png").stat().st_size > 10_000
