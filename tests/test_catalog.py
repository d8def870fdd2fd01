"""Actuator catalog: the packaged data (MGDB + the seed's maxon entries), SI conversion, validation."""

import math

import pytest

from exo_opt.actuators.catalog import (DEFAULT_CATALOG, MGDB_CATALOG, MOTOR_FIELDS, PACKAGED_CATALOG, PAPER_CATALOG,
                                       load_catalog)
from exo_opt.actuators.synthetic import synthetic_catalog, synthetic_catalog_toml
from exo_opt.errors import ExoOptError

RPM = 2 * math.pi / 60

MINIMAL = """
[sources]
DS = "a datasheet"

[[motor]]
id = "M1"
source = "DS"
nominal_voltage = { value = 24, unit = "V" }
no_load_speed = { value = 4000, unit = "rpm" }
nominal_speed = { value = 3000, unit = "rpm" }
nominal_torque = { value = 50, unit = "mNm" }
stall_torque = { value = 300, unit = "mNm" }
max_efficiency = { value = 80, unit = "%" }
terminal_resistance = { value = 2.0, unit = "Ohm" }
torque_constant = { value = 50, unit = "mNm/A" }
rotor_inertia = { value = 100, unit = "g*cm^2" }
thermal_resistance_winding_housing = { value = 4, unit = "K/W" }
thermal_resistance_housing_ambient = { value = 6, unit = "K/W" }
max_winding_temperature = { value = 125, unit = "degC" }
mass = { value = 100, unit = "g" }

[[gearhead]]
id = "G1"
source = "DS"
ratio = { value = 50, unit = "1" }
stages = { value = 2, unit = "1" }
max_continuous_torque = { value = 2, unit = "Nm" }
max_intermittent_torque = { value = 3, unit = "Nm" }
efficiency = { value = 75, unit = "%" }
mass = { value = 150, unit = "g" }
max_input_speed = { value = 8000, unit = "rpm" }
"""


def write(tmp_path, text, name="cat.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_packaged_catalog_is_mgdb_plus_the_seed_entries():
    cat = load_catalog()
    assert cat.path == DEFAULT_CATALOG == PACKAGED_CATALOG
    assert {m.part_number for m in cat.motors} >= {"267121", "339285", "429271", "339286", "323772", "244879"}
    assert {g.part_number for g in cat.gearheads} >= {"166164", "203129", "110505", "166167", "203115", "203116"}
    paper = load_catalog(PAPER_CATALOG)
    mgdb = load_catalog(MGDB_CATALOG)
    # the manifest is exactly the union of its two files, nothing dropped or duplicated
    assert len(cat.motors) == len(paper.motors) + len(mgdb.motors)
    assert len(cat.gearheads) == len(paper.gearheads) + len(mgdb.gearheads)
    assert len(cat.pairs()[0]) == len(paper.pairs()[0]) + len(mgdb.pairs()[0])
    assert {p.id for p in cat.paper_drives} == {"paper-z6-z8", "paper-z5", "paper-z2-z4"}
    # every value of the seed file cites a defined source key; every MGDB row names its datasheet
    for row in (*paper.motors, *paper.gearheads, *paper.paper_drives):
        for name, src in row.sources.items():
            assert getattr(row, name) is not None
            assert all(s.strip() in paper.sources for s in src.split(","))
    for row in (*mgdb.motors, *mgdb.gearheads):
        assert set(row.sources.values()) == {f"MGDB, from the {row.manufacturer} datasheet of part {row.part_number}"}
        assert all(getattr(row, name) is not None for name in row.sources)


def test_packaged_values_converted_to_si_and_missing_left_absent():
    cat = load_catalog()
    ec32 = cat.motor("EC32flat-267121")
    # exact conversions of the datasheet numbers (float round-off only)
    assert ec32.no_load_speed == pytest.approx(4390 * RPM, rel=1e-12)
    assert ec32.nominal_torque == pytest.approx(0.0232, rel=1e-12)
    assert ec32.rotor_inertia == pytest.approx(35e-7, rel=1e-12)
    assert ec32.max_efficiency == pytest.approx(0.64, rel=1e-12)
    assert ec32.mass is None and "mass" in ec32.not_found
    gp32 = cat.gearhead("GP32A-166167")
    assert gp32.ratio == pytest.approx(14976 / 175, rel=1e-12)
    ec90 = cat.motor("EC90flat-429271")
    assert all(getattr(ec90, f) is None for f in MOTOR_FIELDS)  # nothing found, nothing invented
    assert cat.gearhead("GP62A-110505").ratio is None
    # the same EC 32 flat as MGDB transcribes it (another datasheet edition): SI as MGDB gives it
    mm = cat.motor("MM_267121")
    assert (mm.mass, mm.terminal_resistance, mm.nominal_current, mm.torque_constant) == (0.057, 13.8, 0.5, 0.049)
    assert mm.type == "BLDC" and mm.manufacturer == "Maxon"
    # MGDB "Inf" = not specified (no value, never infinity); NaN = unknown
    assert mm.max_intermittent_torque is None and "max_intermittent_torque" in mm.not_specified
    assert mm.friction_torque is None and "friction_torque" in mm.not_found
    assert cat.find("267121") == [mm, ec32] and cat.find("mm_267121") == [mm]


def test_paper_drives_are_the_seed_figures():
    # seed 001_ab6dbec3f0a6a0d3.txt, Sect. 2.7
    cat = load_catalog(PAPER_CATALOG)
    pd = {p.id: p for p in cat.paper_drives}
    assert pd["paper-z6-z8"].mass == pytest.approx(0.24) and pd["paper-z6-z8"].max_torque == pytest.approx(1.19)
    assert pd["paper-z6-z8"].max_efficiency == pytest.approx(0.70)
    assert pd["paper-z5"].mass == pytest.approx(0.57) and pd["paper-z5"].max_torque == pytest.approx(10.88)
    assert pd["paper-z2-z4"].mass == pytest.approx(2.14) and pd["paper-z2-z4"].max_torque == pytest.approx(39.2)
    assert all(p.sources["mass"] == "SEED-001" for p in cat.paper_drives)


def test_minimal_user_catalog_loads(tmp_path):
    cat = load_catalog(write(tmp_path, MINIMAL))
    assert cat.motor("M1").mass == pytest.approx(0.1)
    assert cat.gearhead("G1").max_input_speed == pytest.approx(8000 * RPM)


def test_row_lengths_accept_inches(tmp_path):
    # the shared unit table's length: 1 in = 25.4 mm exactly (international inch)
    text = MINIMAL.replace('mass = { value = 100, unit = "g" }', 'mass = { value = 100, unit = "g" }\ndiameter = { value = 1.5, unit = "in" }', 1)
    assert load_catalog(write(tmp_path, text)).motor("M1").diameter == pytest.approx(1.5 * 0.0254, rel=1e-15)


@pytest.mark.parametrize(
    "old,new,expect",
    [
        ('mass = { value = 100, unit = "g" }', 'mass = { value = 100, unit = "g" }\ncolour = "red"', ["colour", "unknown field"]),
        ('mass = { value = 100, unit = "g" }', "", ["'mass'", "missing required field"]),
        ('value = 50, unit = "mNm" }', 'value = -50, unit = "mNm" }', ["'nominal_torque'", "negative"]),
        ('rotor_inertia = { value = 100, unit = "g*cm^2" }', 'rotor_inertia = { value = 100, unit = "kg" }', ["'rotor_inertia'", "wrong unit 'kg'"]),
        ('stall_torque = { value = 300, unit = "mNm" }', 'stall_torque = { value = 300, unit = "mNm", source = "XX" }', ["'stall_torque'", "XX"]),
        ('max_efficiency = { value = 80, unit = "%" }', 'max_efficiency = { value = 180, unit = "%" }', ["'max_efficiency'", "100 %"]),
        ('max_winding_temperature = { value = 125, unit = "degC" }', 'max_winding_temperature = 125', ["'max_winding_temperature'", "table"]),
        # zero ratings would make a check 0/0 (a silent pass at a joint that does not move) or report a
        # misleading "thermal runaway": rejected like a negative value
        ('value = 4000, unit = "rpm" }', 'value = 0, unit = "rpm" }', ["'no_load_speed'", "must be positive"]),
        ('torque_constant = { value = 50,', 'torque_constant = { value = 0,', ["'torque_constant'", "must be positive"]),
        ('stall_torque = { value = 300,', 'stall_torque = { value = 0.0,', ["'stall_torque'", "must be positive"]),
        # physics (issue 12): winding temperatures, thermal resistances, nominal <= no-load / stall, plausibility
        ('max_winding_temperature = { value = 125, unit = "degC" }',
         'max_winding_temperature = { value = -400, unit = "degC" }', ["'max_winding_temperature'", "absolute zero"]),
        ('max_winding_temperature = { value = 125, unit = "degC" }',
         'max_winding_temperature = { value = 900, unit = "degC" }', ["'max_winding_temperature'", "300"]),
        ('thermal_resistance_winding_housing = { value = 4, unit = "K/W" }',
         'thermal_resistance_winding_housing = { value = 0, unit = "K/W" }',
         ["'thermal_resistance_winding_housing'", "must be positive"]),
        ('nominal_speed = { value = 3000, unit = "rpm" }', 'nominal_speed = { value = 5000, unit = "rpm" }',
         ["'nominal_speed' (523.599 rad/s = 5000 rpm) exceeds 'no_load_speed' (418.879 rad/s = 4000 rpm)"]),
        ('nominal_torque = { value = 50, unit = "mNm" }', 'nominal_torque = { value = 500, unit = "mNm" }',
         ["'nominal_torque'", "exceeds 'stall_torque'"]),
        ('mass = { value = 100, unit = "g" }', 'mass = { value = 1e9, unit = "kg" }', ["'mass'", "plausible maximum"]),
        # plausibility for a wearable exoskeleton's parts: 50 kg, 1 kg·m² (packaged maxima 20.49 kg, 0.038 kg·m²)
        ('mass = { value = 100, unit = "g" }', 'mass = { value = 5000, unit = "kg" }',
         ["'mass'", "plausible maximum 50 kg"]),
        ('rotor_inertia = { value = 100, unit = "g*cm^2" }', 'rotor_inertia = { value = 3.5e9, unit = "g*cm^2" }',
         ["'rotor_inertia'", "plausible maximum 1 kg*m^2"]),
        # k_t = k_e = 1/k_v (SI): 50 mN·m/A goes with 191 rpm/V; 1910 rpm/V (a x10 slip) and a back-EMF
        # constant read in the wrong unit are refused
        ('torque_constant = { value = 50, unit = "mNm/A" }',
         'torque_constant = { value = 50, unit = "mNm/A" }\nspeed_constant = { value = 1910, unit = "rpm/V" }',
         ["'torque_constant' (0.05 Nm/A)", "'speed_constant' (200.015 rad/s/V)", "k_t·k_v = 10", "within 10%"]),
        ('torque_constant = { value = 50, unit = "mNm/A" }',
         'torque_constant = { value = 50, unit = "mNm/A" }\nback_emf_constant = { value = 0.5, unit = "V*s/rad" }',
         ["'back_emf_constant'", "k_t/k_e = 0.1"]),
        # a misspelt mounts family would pair the motor with nothing
        ('[[motor]]\nid = "M1"', '[[motor]]\nid = "M1"\nmounts = ["NO SUCH FAMILY"]',
         ["mounts names family 'NO SUCH FAMILY'", "no gearhead of this file"]),
        ('mass = { value = 100, unit = "g" }', 'mass = { value = nan, unit = "g" }', ["'mass'", "not a finite number"]),
        ('mass = { value = 100, unit = "g" }', 'mass = { value = true, unit = "g" }', ["'mass'", "not a number"]),
        ('mass = { value = 100, unit = "g" }', 'mass = { value = "heavy", unit = "g" }', ["'mass'", "not a number"]),
        ('terminal_resistance = { value = 2.0, unit = "Ohm" }', 'terminal_resistance = { value = 0.0, unit = "Ohm" }',
         ["'terminal_resistance'", "must be positive"]),
        ('[[motor]]\nid = "M1"', '[[motor]]\nid = "M1"\ntype = "stepper"', ["'type'", "BLDC"]),
        # rotary speed is angular: a rod speed unit of the shared unit table is refused
        ('value = 4000, unit = "rpm" }', 'value = 4000, unit = "mm/s" }', ["'no_load_speed'", "wrong unit 'mm/s'", "rad/s"]),
        ('mass = { value = 100, unit = "g" }', 'mass = { value = 100, unit = "g" }\nnot_specified = ["colour"]',
         ["not_specified lists unknown field 'colour'"]),
    ],
)
def test_bad_motor_row_names_file_row_field(tmp_path, old, new, expect):
    assert old in MINIMAL
    path = write(tmp_path, MINIMAL.replace(old, new, 1), "bad_cat.toml")
    with pytest.raises(ExoOptError) as e:
        load_catalog(path)
    msg = str(e.value)
    assert "bad_cat.toml" in msg and "motor #1 'M1'" in msg
    for s in expect:
        assert s in msg


def test_consistent_constants_and_matching_mounts_load(tmp_path):
    """The refusals above are not blanket ones: k_v = 1/k_t to datasheet rounding, and a real family, load."""
    text = MINIMAL.replace('torque_constant = { value = 50, unit = "mNm/A" }',
                           'torque_constant = { value = 50, unit = "mNm/A" }\n'
                           'speed_constant = { value = 191, unit = "rpm/V" }\n'
                           'back_emf_constant = { value = 0.0505, unit = "V*s/rad" }')
    text = text.replace('[[motor]]\nid = "M1"', '[[motor]]\nid = "M1"\nmounts = ["GP 1"]')
    text = text.replace('[[gearhead]]\nid = "G1"', '[[gearhead]]\nid = "G1"\nfamily = "GP 1"')
    cat = load_catalog(write(tmp_path, text))
    assert cat.motor("M1").speed_constant == pytest.approx(191 * RPM, rel=1e-15)
    assert cat.compatible("M1", "G1")


def test_packaged_motor_constants_agree_well_inside_the_tolerance():
    """The measured spread that sets CONSTANT_TOLERANCE (10 %): every packaged row with two of k_t, k_e, k_v
    agrees within 2 % (k_t·k_v 0.9967-1.0006 over 5 maxon rows; k_t/k_e 1.000, 1.015 over 2 T-motor rows)."""
    from exo_opt.actuators.catalog import CONSTANT_TOLERANCE

    cat = load_catalog()
    dev = [abs(m.torque_constant * m.speed_constant - 1) for m in cat.motors if m.torque_constant and m.speed_constant]
    dev += [abs(m.torque_constant / m.back_emf_constant - 1) for m in cat.motors
            if m.torque_constant and m.back_emf_constant]
    assert len(dev) >= 7 and max(dev) < 0.02 < CONSTANT_TOLERANCE


def test_compact_table_motor_constants_checked(tmp_path):
    text = COMPACT.replace("max_intermittent_torque[Nm]\nM1", "back_emf_constant[V*s/rad]\nM1")
    text = text.replace(",4,6,unspecified\n", ",4,6,0.5\n")
    with pytest.raises(ExoOptError) as e:
        load_catalog(write(tmp_path, text, "mine.toml"))
    assert "mine.toml: motor row 1 'M1': fields 'torque_constant' (0.05 Nm/A) and 'back_emf_constant'" in str(e.value)
    cat = load_catalog(write(tmp_path, text.replace(",4,6,0.5\n", ",4,6,0.051\n"), "ok.toml"))
    assert cat.motor("M1").back_emf_constant == 0.051


def test_bad_gearhead_row_and_not_found_conflict(tmp_path):
    text = MINIMAL.replace('ratio = { value = 50, unit = "1" }', 'ratio = { value = 0.5, unit = "1" }')
    with pytest.raises(ExoOptError, match=r"gearhead #1 'G1'.*'ratio'.*step-up"):
        load_catalog(write(tmp_path, text))
    text = MINIMAL.replace('[[gearhead]]\nid = "G1"', '[[gearhead]]\nid = "G1"\nnot_found = ["mass"]')
    with pytest.raises(ExoOptError, match=r"gearhead #1 'G1'.*'mass'.*both given and listed"):
        load_catalog(write(tmp_path, text))
    # declaring a field not found is the legal way to leave it out
    text = MINIMAL.replace('mass = { value = 150, unit = "g" }', "").replace(
        '[[gearhead]]\nid = "G1"', '[[gearhead]]\nid = "G1"\nnot_found = ["mass"]')
    assert load_catalog(write(tmp_path, text)).gearhead("G1").mass is None


def test_empty_and_unreadable_catalogs(tmp_path):
    with pytest.raises(ExoOptError, match=r"empty catalog \(0 motors, 0 gearheads\)"):
        load_catalog(write(tmp_path, '[sources]\nA = "x"\n'))
    only_motor = MINIMAL.split("[[gearhead]]")[0]
    with pytest.raises(ExoOptError, match="empty catalog"):
        load_catalog(write(tmp_path, only_motor))
    with pytest.raises(ExoOptError, match="not valid TOML"):
        load_catalog(write(tmp_path, "[[motor]\nid="))
    with pytest.raises(ExoOptError, match="does not exist"):
        load_catalog(tmp_path / "nope.toml")
    dup = MINIMAL + MINIMAL.split("[[gearhead]]", 1)[1].join(["[[gearhead]]", ""])
    with pytest.raises(ExoOptError, match="duplicate gearhead id"):
        load_catalog(write(tmp_path, dup))


def test_synthetic_catalog_is_deterministic_labelled_and_complete():
    assert synthetic_catalog_toml(seed=3) == synthetic_catalog_toml(seed=3)
    assert synthetic_catalog_toml(seed=3) != synthetic_catalog_toml(seed=4)
    cat = synthetic_catalog()
    assert cat.synthetic and len(cat.motors) >= 50 and len(cat.gearheads) >= 50 * 30
    assert all(m.name.startswith("SYNTHETIC") and not m.not_found for m in cat.motors)
    assert set(cat.sources) == {"SYNTHETIC"}


@pytest.mark.parametrize("value,expect", [('"1e400"', "not a finite number"), ("1e400", "not a finite number"),
                                          ('"1/0"', "not a number or fraction"), ("0", "must be positive"),
                                          ('"2e6"', "plausible maximum"), ("-3", "negative")])
def test_bad_ratio_is_a_clear_error(tmp_path, value, expect):
    # "1e400" used to be an OverflowError from float(Fraction(...)); a TOML 1e400 parses to inf
    text = MINIMAL.replace('ratio = { value = 50, unit = "1" }', f'ratio = {{ value = {value}, unit = "1" }}')
    with pytest.raises(ExoOptError) as e:
        load_catalog(write(tmp_path, text))
    assert "gearhead #1 'G1'" in str(e.value) and "'ratio'" in str(e.value) and expect in str(e.value)


COMPACT = '''format = "exo_opt compact catalog 1"
[motor_table]
csv = \'\'\'
id,source,type,nominal_voltage[V],torque_constant[Nm/A],terminal_resistance[Ohm],no_load_speed[rad/s],nominal_current[A],mass[kg],rotor_inertia[kg*m^2],thermal_resistance_winding_housing[K/W],thermal_resistance_housing_ambient[K/W],max_intermittent_torque[Nm]
M1,my datasheet of M1,BLDC,24,0.05,2,450,1.0,0.1,1e-5,4,6,unspecified
M2,my datasheet of M2,DC,12,0.02,1,550,,0.05,5e-6,5,8,
\'\'\'
[gearhead_table]
csv = \'\'\'
id,source,type,ratio[1],efficiency[1],mass[kg],max_intermittent_torque[Nm],max_continuous_torque[Nm]
G1,my datasheet of G1,planetary,50,0.75,0.15,3,2
G2,my datasheet of G2,planetary,14976/175,0.7,0.19,6.5,4.5
\'\'\'
[compatibility]
csv = \'\'\'
motor,gearheads
M1,G1 G2
\'\'\'
'''


def test_compact_catalog_loads_units_sources_and_states(tmp_path):
    cat = load_catalog(write(tmp_path, COMPACT))
    m1, m2 = cat.motor("M1"), cat.motor("M2")
    assert m1.nominal_current == 1.0 and m1.sources["mass"] == "my datasheet of M1"
    assert m1.max_intermittent_torque is None and m1.not_specified == ("max_intermittent_torque",)
    assert m2.nominal_current is None and "nominal_current" in m2.not_found
    assert cat.gearhead("G2").ratio == pytest.approx(14976 / 175, rel=1e-15)
    mi, gi = cat.pairs()
    assert [(cat.motors[i].id, cat.gearheads[j].id) for i, j in zip(mi, gi)] == [("M1", "G1"), ("M1", "G2")]
    assert m2.compatible == ()  # no compatibility row: no drive (never "all gearheads")


@pytest.mark.parametrize(
    "old,new,expect",
    [
        ("M1,my datasheet of M1,BLDC,24,", "M1,my datasheet of M1,BLDC,-24,", ["motor row 1 'M1'", "'nominal_voltage'", "negative"]),
        ("G2,my datasheet of G2,planetary,14976/175,", "G2,my datasheet of G2,planetary,1e400,",
         ["gearhead row 2 'G2'", "'ratio'", "not a finite number"]),
        ("G2,my datasheet of G2,planetary,14976/175,", "G2,my datasheet of G2,planetary,inf,",
         ["gearhead row 2 'G2'", "'ratio'", "not a finite number"]),
        ("M2,my datasheet of M2,DC,12,0.02,1,", "M2,my datasheet of M2,DC,12,0.02,0,", ["motor row 2 'M2'", "'terminal_resistance'", "positive"]),
        ("M2,my datasheet of M2,DC,12,0.02,1,550,,0.05", "M2,my datasheet of M2,DC,12,0.02,1,550,,heavy",
         ["motor row 2 'M2'", "'mass'", "not a number"]),
        ("M2,my datasheet of M2,DC,", "M2,,DC,", ["motor row 2 'M2'", "'source' is empty"]),
        ("mass[kg],rotor", "mass,rotor", ["'mass' needs a unit"]),
        ("mass[kg],rotor", "mass[lb],rotor", ["'mass' needs a unit", "['g', 'kg']"]),
        ("M1,G1 G2", "M1,G1 G9", ["compatibility row 1", "'G9'"]),
        ("M1,G1 G2", "M7,G1 G2", ["unknown motor id", "M7"]),
        (",max_continuous_torque[Nm]", ",max_continuous_torque[Nm],colour", ["unknown column 'colour'"]),
    ],
)
def test_malformed_compact_catalog_names_file_row_field(tmp_path, old, new, expect):
    assert old in COMPACT
    with pytest.raises(ExoOptError) as e:
        load_catalog(write(tmp_path, COMPACT.replace(old, new, 1), "mine.toml"))
    msg = str(e.value)
    assert "mine.toml" in msg, msg
    for s in expect:
        assert s in msg, msg


def test_manifest_merges_and_refuses_duplicates_and_cycles(tmp_path):
    write(tmp_path, COMPACT, "a.toml")
    write(tmp_path, MINIMAL, "b.toml")
    # MINIMAL and COMPACT both define motor M1: a merged catalog refuses duplicate ids with both rows named
    with pytest.raises(ExoOptError, match=r"duplicate motor id 'M1' \(a.toml: motor row 1 'M1' and b.toml: motor #1 'M1'\)"):
        load_catalog(write(tmp_path, 'include = ["a.toml", "b.toml"]\n', "all.toml"))
    write(tmp_path, MINIMAL.replace('id = "M1"', 'id = "M9"').replace('id = "G1"', 'id = "G9"'), "b.toml")
    cat = load_catalog(tmp_path / "all.toml")
    assert [m.id for m in cat.motors] == ["M1", "M2", "M9"]
    mi, gi = cat.pairs()  # pairing never crosses files: M9 (no mounts) pairs with its own file's G9 only
    pairs = {(cat.motors[i].id, cat.gearheads[j].id) for i, j in zip(mi, gi)}
    assert pairs == {("M1", "G1"), ("M1", "G2"), ("M9", "G9")}
    # a missing include names the manifest that includes it, and the fix
    with pytest.raises(ExoOptError) as e:
        load_catalog(write(tmp_path, 'include = ["a.toml", "gone.toml"]\n', "man.toml"))
    msg = str(e.value)
    assert f"catalog {tmp_path / 'man.toml'}: included file {tmp_path / 'gone.toml'} does not exist" in msg
    assert "--catalog" not in msg and "include = [...]" in msg
    write(tmp_path, 'include = ["loop.toml"]\n', "loop.toml")
    with pytest.raises(ExoOptError, match="circular"):
        load_catalog(tmp_path / "loop.toml")


def test_loading_an_unchanged_catalog_again_shares_the_parsed_one(tmp_path, monkeypatch):
    """load_catalog's memo (issue 24): the same file, unchanged, gives the same (immutable) Catalog; an edit of the
    file or of a file it includes is parsed again, and a path given another way keeps its own spelling."""
    part = write(tmp_path, MINIMAL, "part.toml")
    manifest = write(tmp_path, 'include = ["part.toml"]\n', "manifest.toml")
    first = load_catalog(manifest)
    assert load_catalog(manifest) is first and load_catalog(str(manifest)) is first
    part.write_text(MINIMAL.replace("value = 100, unit = \"g\"", "value = 120, unit = \"g\"", 1))  # the include
    second = load_catalog(manifest)
    assert second is not first and second.motor("M1").mass == pytest.approx(0.12)
    assert first.motor("M1").mass == pytest.approx(0.1)  # the first object is left as it was
    part.write_text(MINIMAL.replace("id = \"M1\"", "id = \"M2\"", 1))
    assert [m.id for m in load_catalog(manifest).motors] == ["M2"]
    monkeypatch.chdir(tmp_path)
    assert str(load_catalog("manifest.toml").path) == "manifest.toml"  # as given, not the memo's absolute path
    part.unlink()
    with pytest.raises(ExoOptError):
        load_catalog(manifest)  # a missing include is refused as before, never served from the memo


def test_a_memoised_catalog_cannot_be_changed_under_the_next_caller(tmp_path):
    """hos review: load_catalog shares one Catalog per unchanged file, so its mappings (the catalog's and each row's
    sources / value_notes) are read-only: a caller writing into them used to change what every later load returned."""
    import pickle

    path = write(tmp_path, MINIMAL, "one.toml")
    first = load_catalog(path)
    row = first.motor("M1")
    for mapping in (first.sources, row.sources, row.value_notes):
        with pytest.raises(TypeError, match="read-only"):
            mapping["hacked"] = "x"
        with pytest.raises(TypeError, match="read-only"):
            mapping.update(hacked="x")
    again = load_catalog(path)
    assert again is first and "hacked" not in again.sources and "hacked" not in again.motor("M1").sources
    copy = pickle.loads(pickle.dumps(first))  # a sweep worker's copy
    assert copy.sources == first.sources and copy.motor("M1").sources == row.sources


def test_an_edit_while_the_catalog_is_parsed_is_not_memoised_with_the_old_contents(tmp_path, monkeypatch):
    """hos review: the memo took the digests by reading the files again after parsing; a file edited in between
    (another process saving it) was memoised as the new bytes with the old rows, served stale from then on."""
    from exo_opt.actuators import catalog as cat_mod

    path = write(tmp_path, MINIMAL, "race.toml")
    real = cat_mod.parse_catalog

    def parse_then_someone_saves(data, p, *a):
        out = real(data, p, *a)
        path.write_text(MINIMAL.replace("id = \"M1\"", "id = \"M2\"", 1))  # saved after our read, before the memo
        return out

    monkeypatch.setattr(cat_mod, "parse_catalog", parse_then_someone_saves)
    assert [m.id for m in load_catalog(path).motors] == ["M1"]  # what was on disk when it was read
    monkeypatch.setattr(cat_mod, "parse_catalog", real)
    assert [m.id for m in load_catalog(path).motors] == ["M2"]  # the file as it is now, not the memo
