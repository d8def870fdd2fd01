"""`exo-opt catalog list|show|drives`: filters, every value with unit and source, drives of a motor, bad input."""

import json

import pytest

from test_catalog import MINIMAL, write


def test_list_filters_and_json(cli):
    code, out, err = cli("catalog", "list", "--manufacturer", "maxon", "--type", "BLDC", "--max-mass-kg", "0.06",
                         "--min-cont-torque-Nm", "0.02", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["count"] == len(obj["parts"]) >= 1
    for p in obj["parts"]:
        assert p["manufacturer"] == "Maxon" and p["type"] == "BLDC"
        assert p["mass_kg"] <= 0.06 and p["continuous_torque_Nm"] >= 0.02
    assert "MM_267121" in {p["id"] for p in obj["parts"]}
    assert obj["assumptions"]["peak_current_multiple"] == 2.0
    # unknown masses never pass a mass filter: the seed file's EC 32 flat (mass not found) is not listed
    assert "EC32flat-267121" not in {p["id"] for p in obj["parts"]}
    code, out, err = cli("catalog", "list", "--kind", "gearhead", "--manufacturer", "Faulhaber", "--type", "planetary",
                         "--min-cont-torque-Nm", "1", "--json")
    parts = json.loads(out)["parts"]
    assert code == 0 and parts and all(p["continuous_torque_Nm"] >= 1 and p["type"] == "planetary" for p in parts)
    code, out, err = cli("catalog", "list", "--type", "DC", "--limit", "3")
    assert code == 0 and "DC motors" not in err and len(out.strip().splitlines()) == 3 + 4


def test_show_every_value_with_unit_and_source(cli):
    code, out, err = cli("catalog", "show", "267121", "--json")
    assert code == 0, err
    parts = {p["id"]: p for p in json.loads(out)["parts"]}
    assert set(parts) == {"MM_267121", "EC32flat-267121"}  # MGDB's row and the seed file's, both kept
    f = parts["MM_267121"]["fields"]
    assert f["mass"] == {"value": 0.057, "unit": "kg", "source": "MGDB, from the Maxon datasheet of part 267121",
                         "status": "given"}
    assert f["no_load_speed"]["unit"] == "rad/s" and f["rotor_inertia"]["unit"] == "kg*m^2"
    assert f["max_intermittent_torque"]["status"] == "not specified" and f["max_intermittent_torque"]["value"] is None
    assert f["friction_torque"]["status"] == "unknown"
    assert parts["EC32flat-267121"]["fields"]["nominal_torque"]["source"] == "MEKA-A"
    assert parts["MM_267121"]["derived"]["max_winding_temperature"]["value"] == 125.0
    code, out, err = cli("catalog", "show", "MM_166164")
    assert code == 0 and "ratio" in out and "51.242" in out and "MGDB, from the Maxon datasheet of part 166164" in out
    code, out, err = cli("catalog", "show", "no-such-part")
    assert code == 2 and "no part with id or part number 'no-such-part'" in err


def test_drives_of_a_motor(cli):
    code, out, err = cli("catalog", "drives", "--motor", "MM_267121", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["count"] == 109
    d = {r["gearhead"]: r for r in obj["drives"]}["MM_166164"]
    assert d["mass_kg"] == pytest.approx(0.247) and d["ratio"] == pytest.approx(51.2419825072886)
    assert d["continuous_torque_Nm"] == pytest.approx(0.049 * (0.5 - 0.0369) * 51.2419825072886 * 0.7, rel=1e-12)
    assert d["peak_torque_Nm"] == pytest.approx(0.049 * (1.0 - 0.0369) * 51.2419825072886 * 0.7, rel=1e-12)
    assert d["usable"] and [r["ratio"] for r in obj["drives"]] == sorted(r["ratio"] for r in obj["drives"])
    code, out, err = cli("catalog", "drives", "--motor", "MM_267121", "--peak-current-A", "0.6", "--json")
    d = {r["gearhead"]: r for r in json.loads(out)["drives"]}["MM_166164"]
    assert d["peak_torque_Nm"] == pytest.approx(0.049 * (0.6 - 0.0369) * 51.2419825072886 * 0.7, rel=1e-12)
    # Faulhaber 08/3 gearheads have no efficiency in MGDB: their drives are listed as not usable, with the reason
    code, out, err = cli("catalog", "drives", "--motor", "FH_0816K003SR", "--json")
    rows = {r["gearhead"]: r for r in json.loads(out)["drives"]}
    assert code == 0 and not rows["FH_08_3_R120:1"]["usable"]
    assert rows["FH_08_3_R120:1"]["unknown"] == ["peak_torque", "continuous_torque"]
    assert rows["FH_08_3_R120:1"]["peak_torque_Nm"] is None
    code, out, err = cli("catalog", "drives", "--motor", "AM_MF0076008_48V")
    assert code == 0 and "no compatible gearhead" in out
    code, out, err = cli("catalog", "drives", "--motor", "nope")
    assert code == 2 and "no motor" in err


@pytest.mark.parametrize("args,msg", [
    (("list", "--max-mass-kg", "nan"), "--max-mass-kg: 'nan' is not finite: give a finite number of kg in [0, 1,000]"),
    (("list", "--min-cont-torque-Nm", "-1"), "--min-cont-torque-Nm: '-1' is out of range"),
    (("list", "--type", "stepper"), "--type 'stepper'"),
    (("list", "--manufacturer", "Acme"), "--manufacturer 'Acme'"),
    (("drives", "--motor", "MM_267121", "--max-winding-C", "-400"), "--max-winding-C: '-400' is out of range: give a "
                                                                    "finite number of °C in (-40, 300]"),
    (("drives", "--motor", "MM_267121", "--supply-V", "inf"), "--supply-V: 'inf' is not finite"),
    (("drives", "--motor", "MM_267121", "--peak-current-A", "2", "--peak-current-multiple", "3"), "either"),
    # an empty id matched a paper kit (no part number) and showed it with exit 0
    (("show", ""), "PART_ID is empty"),
    (("show", " "), "PART_ID is empty"),
    (("drives", "--motor", ""), "--motor is empty"),
    # drive assumptions are motor options: a gearhead listing silently ignored them
    (("list", "--kind", "gearhead", "--max-winding-C", "50"), "--max-winding-C: drive assumptions for motors"),
    (("list", "--kind", "gearhead", "--supply-V", "24", "--peak-current-A", "3"), "--peak-current-A, --supply-V: "),
])
def test_bad_options_are_one_line(cli, args, msg):
    code, out, err = cli("catalog", *args)
    assert code == 2 and msg in err and "Traceback" not in err and out == ""


def test_malformed_user_catalog_names_file_row_field(cli, tmp_path):
    bad = write(tmp_path, MINIMAL.replace('value = 2.0, unit = "Ohm"', 'value = -2.0, unit = "Ohm"'), "mine.toml")
    for action in (("list",), ("show", "M1"), ("drives", "--motor", "M1")):
        code, out, err = cli("catalog", *action, "--catalog", bad)
        assert code == 2 and out == "" and "Traceback" not in err
        assert "mine.toml" in err and "motor #1 'M1'" in err and "'terminal_resistance'" in err
    ok = write(tmp_path, MINIMAL, "ok.toml")
    code, out, err = cli("catalog", "drives", "--motor", "M1", "--catalog", ok, "--json")
    assert code == 0 and json.loads(out)["drives"][0]["gearhead"] == "G1"
