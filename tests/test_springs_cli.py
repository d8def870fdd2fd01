"""`exo-opt springs ntu4 ...`: JSON keys and bad input."""

import json

import pytest

KEYS_SUBJECT = {"tbw_kg", "m_u_kg", "m_f_kg", "upper_arm_mm", "forearm_mm", "com_upper_mm", "com_forearm_mm"}
ELBOW = {"l_SA2", "l_EB2", "l_SA3", "l_EB3"}


def test_json_keys_and_values(cli):
    code, out, err = cli("springs", "ntu4", "--subject", "male", "--payload", 2, "--json")
    assert code == 0, err
    res = json.loads(out)
    assert KEYS_SUBJECT <= set(res["subject"])
    assert res["payload_kg"] == 2
    assert res["springs_N_per_mm"] == {"K1": 4.704, "K2": 1.107, "K3": 1.392}
    adj = res["adjustments_mm"]
    assert set(adj["lateral_raise"]) >= {"l_A1C", "l_CP", "l_PB1"}
    assert set(adj["frontal_raise"]) >= ELBOW and set(adj["curl"]) >= ELBOW
    assert set(res["torque_check"]) == {"lateral_raise", "frontal_raise", "curl", "triceps_extension"}
    for check in res["torque_check"].values():
        assert {"angles_deg", "free_weight_Nm", "exo_Nm", "max_abs_diff_Nm"} <= set(check)
        assert len(check["angles_deg"]) == len(check["free_weight_Nm"]) == len(check["exo_Nm"])
        assert check["max_abs_diff_Nm"] < 1e-11  # round-off, see tests/test_ntu_model.py


def test_custom_subject_and_text_output(cli):
    code, out, err = cli("springs", "ntu4", "--tbw", 70, "--upper-arm", 270, "--forearm", 330,
                         "--com-upper", 150, "--com-forearm", 150, "--payload", 3)
    assert code == 0, err
    assert "custom" in out and "l_A1C" in out and "max |exo - free|" in out


@pytest.mark.parametrize("args,message", [
    (("springs", "bones", "--subject", "male", "--payload", 1), "no spring design"),
    (("springs", "ntu4", "--subject", "bob", "--payload", 1), "unknown subject"),
    (("springs", "ntu4", "--subject", "male", "--payload", 0.2), "adjustment window"),
    (("springs", "ntu4", "--subject", "male", "--payload", -1), "--payload: '-1' is out of range: give a finite number of kg in (0, 100]"),
    (("springs", "ntu4", "--subject", "male", "--payload", 1e308), "--payload: '1e+308' is out of range"),
    (("springs", "ntu4", "--subject", "large", "--payload", 9), "no catalog spring"),
    (("springs", "ntu4", "--tbw", 80, "--upper-arm", 280, "--payload", 1), "missing --forearm"),
    (("springs", "ntu4", "--tbw", -80, "--upper-arm", 280, "--forearm", 350, "--com-upper", 150,
      "--com-forearm", 150, "--payload", 1), "--tbw: '-80' is out of range: give a finite number of kg in [10, 300]"),
    (("springs", "ntu4", "--subject", "male", "--tbw", 80, "--payload", 1), "not both"),
])
def test_bad_input(cli, args, message):
    code, out, err = cli(*args)
    assert code != 0
    assert message in err
    assert "Traceback" not in err


def test_duplicate_spring_names_in_a_catalog_are_refused_naming_the_row(cli, tmp_path):
    """Two rows named 'S1' (other rates): a chosen 'S1' would be ambiguous; refused at the second row."""
    f = tmp_path / "springs.csv"
    f.write_text("name,rate_N_per_mm\nS1,0.5\nS2,1.0\nS1,2.0\n", encoding="utf-8")
    code, out, err = cli("springs", "ntu4", "--subject", "male", "--payload", 1, "--catalog", f)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert "row 4" in err and "'S1'" in err and "row 2" in err
