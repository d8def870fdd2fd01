"""MGDB import: the packaged file is the converter's output; Inf / NaN / wildcards; bad input; the T_max evidence."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from exo_opt.actuators.catalog import MGDB_CATALOG, UNSPECIFIED, load_catalog
from exo_opt.actuators.drive import COPPER_ALPHA, DEFAULT_MAX_WINDING_C
from exo_opt.actuators.mgdb import convert_mgdb, import_mgdb
from exo_opt.errors import ExoOptError

REPO = Path(__file__).resolve().parents[1]


def mgdb_dir() -> Path | None:
    """The MGDB CSV folder: $EXO_OPT_MGDB, else ../shared/data/mgdb beside the repository (or its main checkout)."""
    env = os.environ.get("EXO_OPT_MGDB")
    candidates = [Path(env)] if env else [REPO.parent / "shared" / "data" / "mgdb",
                                          REPO.parent.parent / "shared" / "data" / "mgdb"]
    return next((p for p in candidates if (p / "Maxon" / "maxon_motors.csv").is_file()), None)


@pytest.mark.skipif(mgdb_dir() is None, reason="MGDB CSV files not present ($EXO_OPT_MGDB or ../shared/data/mgdb)")
def test_packaged_catalog_is_the_converters_output():
    text, summary = convert_mgdb(mgdb_dir())
    assert MGDB_CATALOG.read_text(encoding="utf-8") == text
    d = summary.as_dict()
    # PROVENANCE.md: Maxon 640 motors, 1,897 gearheads; Faulhaber 237 / 644; T-motor AK 2 + G 9; Allied 148
    assert d["motors"] == {"Maxon": 640, "Faulhaber": 237, "T-motor": 11, "Allied Motion": 148}
    assert d["gearheads"] == {"Maxon": 1897, "Faulhaber": 644, "T-motor": 2}
    assert d["pairs"]["Maxon"] == 60143 and d["pairs"]["Faulhaber"] == 24646 and d["total_pairs"] == 84791


MOTORS = """key,manufacturer,ID,type,V,k_t,R,L,mass,inertia,omega_nl,I_nl,I_nom,max_int_torque,max_int_speed,max_cont_speed,max_cont_power,coulomb_friction,viscous_friction,Rth1,Rth2
XX_M1,Acme,M1,BLDC,24,0.05,2,1e-3,0.1,1e-5,450,0.05,1.0,Inf,1000,inf,Inf,NaN,,4,6
XX_M2,Acme,M2,DC,12,0.02,1,0.85-3,0.05,5e-6,550,nan,0.8,0.3,Inf,Inf,Inf,0.001,,5,8
"""
GEARS = """key,manufacturer,ID,type,stages,ratio,mass,inertia,efficiency,direction,max_int_torque,max_cont_torque
XX_G_R10,Acme,G_R10,planetary,1,10,0.05,0,0.9,1,1,0.8
XX_G_R50,Acme,G_R50,planetary,2,50,0.07,1e-8,,-1,3,2
XX_H_R5,Acme,H_R5,spur,1,5,0.02,1e-9,0.8,1,inf,inf
"""
COMPAT = "XX_M1,XX_G_R*,XX_H_R5\nXX_M2,XX_H_R5\n"


def fake_mgdb(tmp_path, motors=MOTORS, gears=GEARS, compat=COMPAT) -> Path:
    root = tmp_path / "mgdb"
    (root / "Acme").mkdir(parents=True)
    (root / "Acme" / "acme_motors.csv").write_text(motors)
    (root / "Acme" / "acme_gearboxes.csv").write_text(gears)
    (root / "Acme" / "acme_compatibility.csv").write_text(compat)
    (root / "PROVENANCE.md").write_text("A copy of MGDB, commit abc1234.\n")
    return root


def test_conversion_rules_inf_nan_wildcards_sources(tmp_path):
    out = tmp_path / "acme.toml"
    summary = import_mgdb(fake_mgdb(tmp_path), out)
    cat = load_catalog(out)
    m1, m2 = cat.motor("XX_M1"), cat.motor("XX_M2")
    # Inf -> not specified (no value, never infinity); NaN / empty -> unknown (never zero)
    assert m1.max_intermittent_torque is None and "max_intermittent_torque" in m1.not_specified
    assert "max_continuous_speed" in m1.not_specified and m1.max_intermittent_speed == 1000
    assert m1.friction_torque is None and "friction_torque" in m1.not_found
    assert m1.viscous_friction is None and "viscous_friction" in m1.not_found
    assert m2.no_load_current is None and "no_load_current" in m2.not_found
    # an unreadable cell is unknown and noted, not guessed
    assert m2.terminal_inductance is None and "0.85-3" in m2.notes
    assert any("'0.85-3' is not a number" in n for n in summary.notes)
    # a zero gearhead inertia is not physical: unknown, noted
    g10, g50, h5 = cat.gearhead("XX_G_R10"), cat.gearhead("XX_G_R50"), cat.gearhead("XX_H_R5")
    assert g10.inertia is None and "inertia 0" in g10.notes and g50.inertia == 1e-8
    assert g50.efficiency is None and g50.direction == -1
    assert h5.max_intermittent_torque is None and "max_intermittent_torque" in h5.not_specified
    # one source per row, naming the manufacturer's datasheet of the part
    assert set(m1.sources.values()) == {"MGDB, from the Acme datasheet of part M1"}
    assert set(g50.sources.values()) == {"MGDB, from the Acme datasheet of part G_R50"}
    # wildcard expanded in the gearbox file's order, exact keys kept
    assert m1.compatible == ("XX_G_R10", "XX_G_R50", "XX_H_R5") and m2.compatible == ("XX_H_R5",)
    text = out.read_text()
    assert "commit abc1234" in text and f",{UNSPECIFIED}," in text and ",inf," not in text.lower()
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    m = os.umask(0)
    os.umask(m)
    return m


@pytest.mark.parametrize("change,expect", [
    (lambda d: (d / "Acme" / "acme_compatibility.csv").write_text("XX_M1,XX_Q_R*\n"), "partial key 'XX_Q_R*' matches no gearbox"),
    (lambda d: (d / "Acme" / "acme_compatibility.csv").write_text("XX_M9,XX_H_R5\n"), "motor key 'XX_M9'"),
    (lambda d: (d / "Acme" / "acme_compatibility.csv").write_text("XX_M1,XX_H_R6\n"), "gearbox key 'XX_H_R6'"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS + MOTORS.splitlines()[1] + "\n"), "duplicate motor key 'XX_M1'"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace("Rth2", "Rth3")), "unknown column(s) ['Rth3']"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",k_t,", ",kt,")), "missing column(s) ['k_t']"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",BLDC,", ",AC,")), "motor type 'AC'"),
    (lambda d: (d / "Acme" / "acme_gearboxes.csv").write_text(GEARS.replace(",50,0.07,", ",0.5,0.07,")), "step-up"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",24,0.05,", ",-24,0.05,")), "negative"),
    # only +Inf in a limit column means "not specified"; -inf, an overflowing number and Inf in k_t became
    # "unspecified" (no limit) and the import exited 0
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",24,0.05,", ",24,-inf,")),
     "acme_motors.csv line 2 (XX_M1): column k_t = '-inf' is not a finite number (negative infinity)"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",1e-5,450,", ",1e-5,1e400,")),
     "acme_motors.csv line 2 (XX_M1): column omega_nl = '1e400' is not a finite number (beyond the float range)"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",24,0.05,", ",24,Inf,")),
     "acme_motors.csv line 2 (XX_M1): column k_t = 'Inf'; Inf means \"not specified\" only in a limit column"),
    (lambda d: (d / "Acme" / "acme_motors.csv").write_text(MOTORS.replace(",1.0,Inf,1000,", ",1.0,-Inf,1000,")),
     "column max_int_torque = '-Inf' is not a finite number (negative infinity)"),
    (lambda d: (d / "Acme" / "acme_gearboxes.csv").write_text(GEARS.replace(",0.05,0,0.9,", ",inf,0,0.9,")),
     "acme_gearboxes.csv line 2 (XX_G_R10): column mass = 'inf'"),
])
def test_bad_mgdb_input_is_one_clear_error_and_writes_nothing(tmp_path, change, expect):
    root = fake_mgdb(tmp_path)
    change(root)
    out = tmp_path / "x.toml"
    with pytest.raises(ExoOptError) as e:
        import_mgdb(root, out)
    assert expect in str(e.value)
    assert not out.exists() and not list(tmp_path.glob(".x.toml*"))


def test_import_mgdb_cli(cli, tmp_path):
    root = fake_mgdb(tmp_path)
    code, out, err = cli("catalog", "import-mgdb", root, "--out", tmp_path / "a.toml", "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["total_motors"] == 2 and obj["total_gearheads"] == 3 and obj["total_pairs"] == 4
    code, out, err = cli("catalog", "list", "--catalog", tmp_path / "a.toml", "--json")
    assert code == 0 and json.loads(out)["count"] == 2
    for bad, msg in ((tmp_path / "nope", "does not exist"), (tmp_path, "no *_motors.csv")):
        code, out, err = cli("catalog", "import-mgdb", bad, "--out", tmp_path / "b.toml")
        assert code == 2 and msg in err and "Traceback" not in err and not (tmp_path / "b.toml").exists()
    code, out, err = cli("catalog", "import-mgdb", root, "--out", tmp_path / "nodir" / "c.toml")
    assert code == 2 and "does not exist" in err
    code, out, err = cli("catalog", "import-mgdb", root, "--out", tmp_path / "c.csv")
    assert code == 2 and ".toml" in err


def test_default_max_winding_temperatures_match_mgdb_rated_currents():
    # data/README.md's evidence for DEFAULT_MAX_WINDING_C: the steady winding temperature (25 °C ambient,
    # copper +0.39 %/K, R_th1 + R_th2) that each motor's rated current I_nom implies, median per group
    cat = load_catalog(MGDB_CATALOG)
    med = {}
    for man in ("Maxon", "Faulhaber"):
        for typ in ("BLDC", "DC"):
            temps = []
            for m in cat.motors:
                if m.manufacturer != man or m.type != typ or None in (
                        m.nominal_current, m.terminal_resistance, m.thermal_resistance_winding_housing,
                        m.thermal_resistance_housing_ambient):
                    continue
                p0 = m.nominal_current**2 * m.terminal_resistance * (
                    m.thermal_resistance_winding_housing + m.thermal_resistance_housing_ambient)
                temps.append(25 + p0 / (1 - COPPER_ALPHA * p0) if COPPER_ALPHA * p0 < 1 else np.inf)
            med[man, typ] = (len(temps), float(np.median(temps)), np.percentile(temps, [25, 75]))
    assert med["Maxon", "BLDC"][0] == 338 and med["Maxon", "DC"][0] == 302
    assert abs(med["Maxon", "BLDC"][1] - 125.2) < 0.5 and abs(med["Maxon", "DC"][1] - 98.8) < 0.5
    assert abs(med["Faulhaber", "BLDC"][1] - 138.9) < 0.5 and abs(med["Faulhaber", "DC"][1] - 100.8) < 0.5
    for typ in ("BLDC", "DC"):  # each default lies inside the Maxon group's interquartile range
        lo, hi = med["Maxon", typ][2]
        assert lo <= DEFAULT_MAX_WINDING_C[typ] <= hi
