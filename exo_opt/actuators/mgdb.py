"""Import the public motor–gearbox database MGDB (CSV files) into the project's compact catalog form.

MGDB (github.com/ekrimsk/MGDB, the catalog behind the CORDS actuator-selection tool) transcribes
Maxon, Faulhaber, T-motor and Allied Motion datasheets into `*_motors.csv`, `*_gearboxes.csv`
and `*_compatibility.csv` files in SI units (its README defines every column). `convert_mgdb(DIR)`
returns the catalog text (`exo_opt.actuators.catalog` compact form: one TOML file with CSV
tables, a unit in every column header, a source in every row); `exo-opt catalog import-mgdb DIR
--out FILE` writes it. The packaged data/mgdb.toml is this converter's output for MGDB commit
215cacc (tests/test_mgdb.py checks that when the CSV files are at hand).

Conversion rules
- Source of every row: "MGDB, from the <manufacturer> datasheet of part <ID>".
- MGDB's `Inf`/`inf` means "not specified" (its README: the datasheet gives no such limit): written
  as `unspecified`, never as an infinite number. Only in a limit column (`MOTOR_LIMIT_COLUMNS`,
  `GEARBOX_LIMIT_COLUMNS`); `-inf`, Inf in another column (k_t, R, ...) and a number beyond the float
  range (`1e400`) are errors naming the file, line and column. `NaN`/`nan`/empty means unknown: an empty cell,
  never zero or infinity. A cell that is not a number (Allied Motion HT01002-A00 gives
  L = "0.85-3") is left unknown and the row says so in its notes.
- Faulhaber compatibility uses partial keys (`FH_32A_R*` = every gearbox whose key starts with
  `FH_32A_R`): expanded here to the gearhead ids, in the gearbox file's order.
- Columns map one to one (MGDB -> catalog field): V nominal_voltage, k_t torque_constant, k_e
  back_emf_constant, R terminal_resistance, L terminal_inductance, mass, inertia rotor_inertia
  (gearbox: inertia, at the input), diameter, length, omega_nl no_load_speed, I_nl no_load_current,
  I_nom nominal_current (MGDB: "maximum rms current"), max_int_torque max_intermittent_torque,
  max_int_speed max_intermittent_speed, max_cont_speed max_continuous_speed, max_cont_power
  max_continuous_power, coulomb_friction friction_torque, viscous_friction, Rth1
  thermal_resistance_winding_housing, Rth2 thermal_resistance_housing_ambient; gearboxes: stages,
  ratio, mass, inertia, efficiency, direction, max_int_torque max_intermittent_torque,
  max_cont_torque max_continuous_torque. Units are MGDB's SI units, stated in each column header.

Deviations (each noted in the row's `notes`)
- A gearbox inertia of exactly 0 (549 of Faulhaber's 644 rows: Faulhaber gives none) is not
  physical: imported as unknown (the reflected inertia then counts the rotor only, and says so).
- T-motor AK "gearboxes" are MGDB's stand-ins for the modules' built-in reduction
  (Tmotor_Notes.txt): their zero mass and inertia are kept (the module's are in the motor row),
  their unbounded torques stay "not specified", and their dimensions are "not specified" (the
  module's diameter and length are the motor row's).
- Manufacturer names are spelled as the companies do: Tmotor -> T-motor, Allied_Motion -> Allied Motion.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ExoOptError
from .catalog import COMPACT_FORMAT, UNSPECIFIED, parse_catalog

# MGDB column -> (catalog field, unit as written in our header)
MOTOR_COLUMNS: dict[str, tuple[str, str]] = {
    "V": ("nominal_voltage", "V"),
    "k_t": ("torque_constant", "Nm/A"),
    "k_e": ("back_emf_constant", "V*s/rad"),
    "R": ("terminal_resistance", "Ohm"),
    "L": ("terminal_inductance", "H"),
    "mass": ("mass", "kg"),
    "inertia": ("rotor_inertia", "kg*m^2"),
    "diameter": ("diameter", "m"),
    "length": ("length", "m"),
    "omega_nl": ("no_load_speed", "rad/s"),
    "I_nl": ("no_load_current", "A"),
    "I_nom": ("nominal_current", "A"),
    "max_int_torque": ("max_intermittent_torque", "Nm"),
    "max_int_speed": ("max_intermittent_speed", "rad/s"),
    "max_cont_speed": ("max_continuous_speed", "rad/s"),
    "max_cont_power": ("max_continuous_power", "W"),
    "coulomb_friction": ("friction_torque", "Nm"),
    "viscous_friction": ("viscous_friction", "N*m*s/rad"),
    "Rth1": ("thermal_resistance_winding_housing", "K/W"),
    "Rth2": ("thermal_resistance_housing_ambient", "K/W"),
}
GEARBOX_COLUMNS: dict[str, tuple[str, str]] = {
    "stages": ("stages", "1"),
    "ratio": ("ratio", "1"),
    "mass": ("mass", "kg"),
    "inertia": ("inertia", "kg*m^2"),
    "diameter": ("diameter", "m"),
    "length": ("length", "m"),
    "efficiency": ("efficiency", "1"),
    "direction": ("direction", "1"),
    "max_int_torque": ("max_intermittent_torque", "Nm"),
    "max_cont_torque": ("max_continuous_torque", "Nm"),
}
TEXT = ("key", "manufacturer", "ID", "type")
REQUIRED_MOTOR = ("key", "manufacturer", "ID", "type", "V", "k_t", "R", "mass", "inertia", "omega_nl")
REQUIRED_GEARBOX = ("key", "manufacturer", "ID", "type", "ratio")
MANUFACTURER_NAMES = {"Tmotor": "T-motor", "Allied_Motion": "Allied Motion"}
_UNSPECIFIED_TOKENS = {"inf", "+inf", "infinity", "+infinity"}
# the columns whose Inf means "not specified" (MGDB README: default "(inf)" when the datasheet gives
# none), plus I_nom, a maximum current (T-motor G rows give inf); in any other column Inf is an error
MOTOR_LIMIT_COLUMNS = frozenset({"max_int_torque", "max_int_speed", "max_cont_speed", "max_cont_power", "I_nom"})
GEARBOX_LIMIT_COLUMNS = frozenset({"max_int_torque", "max_cont_torque"})
_UNKNOWN_TOKENS = {"", "nan"}
# MGDB's own column order is kept for the fields it has; our header lists these fields
MOTOR_FIELD_ORDER = [f for f, _ in MOTOR_COLUMNS.values()]
GEARBOX_FIELD_ORDER = [f for f, _ in GEARBOX_COLUMNS.values()]


@dataclass(frozen=True)
class MgdbSummary:
    """What an import read and wrote (counts per manufacturer, the deviations noted)."""

    motors: dict[str, int]
    gearheads: dict[str, int]
    pairs: dict[str, int]
    notes: tuple[str, ...]
    out: Path | None = None

    def as_dict(self) -> dict:
        return {"motors": self.motors, "gearheads": self.gearheads, "pairs": self.pairs,
                "total_motors": sum(self.motors.values()), "total_gearheads": sum(self.gearheads.values()),
                "total_pairs": sum(self.pairs.values()), "notes": list(self.notes),
                "out": None if self.out is None else str(self.out)}

    __json__ = as_dict  # its JSON (exo_opt.serialize) is the `catalog import-mgdb --json` object


def _read_csv(path: Path) -> list[list[str]]:
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            return [row for row in csv.reader(f)]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ExoOptError(f"MGDB file {path}: cannot be read as CSV ({exc})") from None


def _cell(text: str, where: str, notes: list[str], row_notes: list[str], column: str, limits: frozenset) -> str:
    """One MGDB cell -> our cell text: a number, UNSPECIFIED or '' (unknown).

    +Inf means "not specified" only in a limit column (one of `limits`); -Inf, Inf elsewhere, and a number
    beyond the float range (1e400) are errors naming the file, line and column.
    """
    s = text.strip()
    low = s.lower()
    limit = column in limits
    if low in _UNKNOWN_TOKENS:
        return ""
    if low in _UNSPECIFIED_TOKENS:
        if limit:
            return UNSPECIFIED
        raise ExoOptError(f"MGDB {where}: column {column} = {s!r}; Inf means \"not specified\" only in a limit "
                          f"column ({', '.join(sorted(limits))}); give {column}'s value, or NaN if unknown")
    try:
        v = float(s)
    except ValueError:
        notes.append(f"{where}: {column} = {s!r} is not a number: left unknown")
        row_notes.append(f"MGDB {column} {s!r} unreadable: left unknown")
        return ""
    if v != v:
        return ""
    if math.isinf(v):
        what = "negative infinity" if low.startswith("-") and "inf" in low else "beyond the float range"
        raise ExoOptError(f"MGDB {where}: column {column} = {s!r} is not a finite number ({what}); give the "
                          f"datasheet value, NaN if unknown" + (", or inf if the datasheet states no limit" if limit else ""))
    return s


def _table(path: Path, kind: str, notes: list[str]) -> tuple[list[str], list[dict]]:
    rows = _read_csv(path)
    if not rows:
        raise ExoOptError(f"MGDB file {path}: empty; expected a header row")
    header = [h.strip() for h in rows[0]]
    columns = MOTOR_COLUMNS if kind == "motor" else GEARBOX_COLUMNS
    required = REQUIRED_MOTOR if kind == "motor" else REQUIRED_GEARBOX
    missing = [c for c in required if c not in header]
    if missing:
        raise ExoOptError(f"MGDB file {path}: missing column(s) {missing}; is this an MGDB *_{kind}s.csv file?")
    unknown = [c for c in header if c not in columns and c not in TEXT]
    if unknown:
        raise ExoOptError(f"MGDB file {path}: unknown column(s) {unknown}; the converter knows {list(TEXT) + list(columns)}")
    out = []
    for n, r in enumerate(rows[1:], 2):
        if not any(c.strip() for c in r):
            continue
        if len(r) != len(header):
            raise ExoOptError(f"MGDB file {path}, line {n}: {len(r)} cells, the header has {len(header)}")
        raw = dict(zip(header, r))
        key = raw["key"].strip()
        where = f"{path.parent.name}/{path.name} line {n} ({key})"
        if not key or any(ch.isspace() for ch in key):
            raise ExoOptError(f"MGDB file {path}, line {n}: key {key!r} is empty or contains whitespace")
        row_notes: list[str] = []
        limits = MOTOR_LIMIT_COLUMNS if kind == "motor" else GEARBOX_LIMIT_COLUMNS
        cells = {columns[c][0]: _cell(raw[c], where, notes, row_notes, c, limits) for c in header if c in columns}
        out.append({"key": key, "manufacturer": raw["manufacturer"].strip(), "ID": raw["ID"].strip(),
                    "type": raw["type"].strip(), "cells": cells, "notes": row_notes, "where": where})
    return header, out


def _source(manufacturer: str, part: str) -> str:
    return f"MGDB, from the {manufacturer} datasheet of part {part}"


def _csv_text(rows: list[list[str]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerows(rows)
    return buf.getvalue()


def convert_mgdb(directory: str | Path) -> tuple[str, MgdbSummary]:
    """(compact catalog TOML text, summary) of every MGDB CSV file under `directory`."""
    root = Path(directory)
    if not root.is_dir():
        state = "is a file, not a folder" if root.exists() else "does not exist"
        raise ExoOptError(f"MGDB directory {root} {state}; give the folder holding Maxon/, Faulhaber/, ...")
    motor_files = sorted(root.glob("*/*_motors.csv")) + sorted(root.glob("*_motors.csv"))
    gear_files = sorted(root.glob("*/*_gearboxes.csv")) + sorted(root.glob("*_gearboxes.csv"))
    compat_files = sorted(root.glob("*/*_compatibility.csv")) + sorted(root.glob("*_compatibility.csv"))
    if not motor_files:
        raise ExoOptError(f"MGDB directory {root}: no *_motors.csv file found; is this an MGDB checkout?")
    notes: list[str] = []
    motors, gears = [], []
    for f in motor_files:
        motors += _table(f, "motor", notes)[1]
    for f in gear_files:
        gears += _table(f, "gearbox", notes)[1]
    for kind, rows in (("motor", motors), ("gearbox", gears)):
        seen: dict[str, str] = {}
        for r in rows:
            if r["key"] in seen:
                raise ExoOptError(f"MGDB: duplicate {kind} key {r['key']!r} ({seen[r['key']]} and {r['where']})")
            seen[r["key"]] = r["where"]
    n_zero_inertia: dict[str, int] = {}
    for g in gears:
        g["manufacturer"] = MANUFACTURER_NAMES.get(g["manufacturer"], g["manufacturer"])
        c = g["cells"]
        if g["key"].startswith("TM_AK"):
            g["notes"].append("stand-in for the T-motor AK module's built-in reduction (MGDB Tmotor_Notes.txt): "
                              "mass, inertia and dimensions are the motor row's, torque limits not specified")
            c["diameter"] = c["length"] = UNSPECIFIED
        elif c.get("inertia") not in (None, "", UNSPECIFIED) and float(c["inertia"]) == 0.0:
            c["inertia"] = ""
            g["notes"].append("MGDB gives inertia 0 (not in the datasheet): left unknown")
            n_zero_inertia[g["manufacturer"]] = n_zero_inertia.get(g["manufacturer"], 0) + 1
    for man, n in sorted(n_zero_inertia.items()):
        notes.append(f"{n} {man} gearheads: MGDB inertia 0 (not given by the datasheet) imported as unknown")
    for m in motors:
        m["manufacturer"] = MANUFACTURER_NAMES.get(m["manufacturer"], m["manufacturer"])
        if m["key"].startswith("TM_AK"):
            m["notes"].append("T-motor AK integrated module (motor + 6:1 planetary): MGDB estimates its rotor inertia "
                              "and no-load speed (Tmotor_Notes.txt)")
        if m["type"] not in ("BLDC", "DC"):
            raise ExoOptError(f"MGDB {m['where']}: motor type {m['type']!r}; MGDB's README allows DC or BLDC")
    gear_keys = [g["key"] for g in gears]
    gear_set = set(gear_keys)
    motor_set = {m["key"] for m in motors}
    compat: dict[str, list[str]] = {}
    for f in compat_files:
        for n, r in enumerate(_read_csv(f), 1):
            cells = [c.strip() for c in r if c.strip()]
            if not cells:
                continue
            m, entries = cells[0], cells[1:]
            where = f"{f.parent.name}/{f.name} line {n}"
            if m not in motor_set:
                raise ExoOptError(f"MGDB {where}: motor key {m!r} is in no *_motors.csv file")
            if m in compat:
                raise ExoOptError(f"MGDB {where}: motor key {m!r} has a second compatibility row")
            keys: list[str] = []
            for e in entries:
                if e.endswith("*"):
                    found = [k for k in gear_keys if k.startswith(e[:-1])]
                    if not found:
                        raise ExoOptError(f"MGDB {where}: partial key {e!r} matches no gearbox")
                    keys += found
                elif e in gear_set:
                    keys.append(e)
                else:
                    raise ExoOptError(f"MGDB {where}: gearbox key {e!r} is in no *_gearboxes.csv file")
            compat[m] = list(dict.fromkeys(keys))
    motor_fields = [f for f in MOTOR_FIELD_ORDER if any(f in m["cells"] for m in motors)]
    gear_fields = [f for f in GEARBOX_FIELD_ORDER if any(f in g["cells"] for g in gears)]
    munit = {f: u for f, u in MOTOR_COLUMNS.values()}
    gunit = {f: u for f, u in GEARBOX_COLUMNS.values()}
    mrows = [["id", "source", "manufacturer", "part_number", "type", "notes"] + [f"{f}[{munit[f]}]" for f in motor_fields]]
    for m in motors:
        mrows.append([m["key"], _source(m["manufacturer"], m["ID"]), m["manufacturer"], m["ID"], m["type"],
                      "; ".join(m["notes"])] + [m["cells"].get(f, "") for f in motor_fields])
    grows = [["id", "source", "manufacturer", "part_number", "type", "notes"] + [f"{f}[{gunit[f]}]" for f in gear_fields]]
    for g in gears:
        grows.append([g["key"], _source(g["manufacturer"], g["ID"]), g["manufacturer"], g["ID"], g["type"],
                      "; ".join(g["notes"])] + [g["cells"].get(f, "") for f in gear_fields])
    crows = [["motor", "gearheads"]] + [[m["key"], " ".join(compat[m["key"]])] for m in motors if m["key"] in compat]
    tables = [_csv_text(rows) for rows in (mrows, grows, crows)]
    if any("'''" in t for t in tables):
        raise ExoOptError("MGDB: a cell contains ''' and cannot be written into a TOML literal string")
    commit = _commit(root)
    text = "\n".join([
        "# exo_opt compact catalog (format: exo_opt/actuators/data/README.md), written by",
        "# `exo-opt catalog import-mgdb`; do not edit by hand. Values: the manufacturers' datasheet figures as",
        "# transcribed by MGDB, SI units as in each column header; empty cell = unknown, 'unspecified' = the",
        "# datasheet states no such limit (MGDB's Inf).",
        f'format = "{COMPACT_FORMAT}"',
        f'provenance = "MGDB motor-gearbox database (github.com/ekrimsk/MGDB{", commit " + commit if commit else ""}), '
        'converted by exo_opt.actuators.mgdb"',
        "",
        "[motor_table]",
        "csv = '''",
        tables[0] + "'''",
        "",
        "[gearhead_table]",
        "csv = '''",
        tables[1] + "'''",
        "",
        "[compatibility]",
        "csv = '''",
        tables[2] + "'''",
        "",
    ])
    counts = {"motors": {}, "gearheads": {}, "pairs": {}}
    for m in motors:
        counts["motors"][m["manufacturer"]] = counts["motors"].get(m["manufacturer"], 0) + 1
        counts["pairs"][m["manufacturer"]] = counts["pairs"].get(m["manufacturer"], 0) + len(compat.get(m["key"], ()))
    for g in gears:
        counts["gearheads"][g["manufacturer"]] = counts["gearheads"].get(g["manufacturer"], 0) + 1
    return text, MgdbSummary(counts["motors"], counts["gearheads"], counts["pairs"], tuple(notes))


def _commit(root: Path) -> str:
    """The MGDB commit named in the folder's PROVENANCE.md, if any (so the output names its version)."""
    p = root / "PROVENANCE.md"
    if not p.is_file():
        return ""
    m = re.search(r"commit\s+([0-9a-f]{7,40})", p.read_text(encoding="utf-8", errors="replace"))
    return m.group(1) if m else ""


def import_mgdb(directory: str | Path, out: str | Path) -> MgdbSummary:
    """Convert MGDB and write the catalog to `out` atomically (validated before it is written)."""
    from ..files import check_output_path

    out = check_output_path(Path(out), "--out", (".toml",))  # the catalog is a TOML file; a folder really written to
    text, summary = convert_mgdb(directory)
    import tomllib

    try:  # the written file must load: validate first (the rows are MGDB's, in its order)
        parse_catalog(tomllib.loads(text), out)
    except ExoOptError as exc:
        raise ExoOptError(f"MGDB {directory}: a value fails the catalog's validation, nothing written: {exc}") from None
    from ..files import write_text_atomic

    write_text_atomic(out, text)  # a temporary file beside `out`, then one rename: never half a catalog
    return MgdbSummary(summary.motors, summary.gearheads, summary.pairs, summary.notes, out)
