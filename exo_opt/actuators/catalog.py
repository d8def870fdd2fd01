"""Motor and gearhead catalogs: load the packaged catalog or a user file, validate it, convert to SI.

Three file forms, one model (format documented in exo_opt/actuators/data/README.md):

- a ROW catalog (TOML): `[[motor]]`, `[[gearhead]]` and optional `[[paper_drive]]` rows; every
  numeric field is a table `{ value = ..., unit = "...", source = "..." }`. A field nobody could
  find is listed in the row's `not_found`; a limit the datasheet states none for, in `not_specified`.
- a COMPACT catalog (TOML holding CSV text): `[motor_table]`, `[gearhead_table]` and
  `[compatibility]`, each with a `csv` string whose header names every column's unit
  (`mass[kg]`) and whose rows each carry their `source`. Empty cell = unknown, `unspecified` = the
  datasheet states no such limit. Thousands of parts load in a fraction of a second (measured in
  the README of the data folder); the MGDB import (`exo-opt catalog import-mgdb`) writes this form.
- a MANIFEST: `include = ["a.toml", ...]` merges catalogs (paths relative to the manifest).

The packaged default (`PACKAGED_CATALOG`, data/catalog.toml) includes the MGDB import
(data/mgdb.toml: Maxon, Faulhaber and T-motor parts with their compatibility table) and the
seed's own sourced maxon entries and kits (data/maxon_paper.toml).

Values are converted to SI once, here (a row through the shared sourced-row parser of rows.py, which
also holds the unit table and the bounds), and validated where they enter: type, finiteness, sign,
unit, a zero rating (speed, torque, voltage, resistance, constants, ratio, efficiency, stages,
thermal resistance), plausibility bounds (`PLAUSIBLE_MAX`), a maximum winding temperature
between absolute zero and 300 °C, nominal speed <= no-load speed, nominal torque <= stall
torque, nominal current <= stall current, k_t = k_e = 1/k_v within CONSTANT_TOLERANCE, every
`mounts` family present among the file's gearheads. Every error raises ExoOptError naming the file, the
row (`motor #2 'EC45flat-339286'` or `motor row 17 'MM_267121'`) and the field.

Assumptions and deviations
- Temperatures are kept in °C (`max_winding_temperature`); only differences enter the physics.
- Speeds are stored in rad/s, torques in N·m, inertias in kg·m², masses in kg, lengths in m,
  efficiencies as fractions (70 % -> 0.70).
- Pairing: a table motor pairs with exactly the gearheads its compatibility row names (none if
  it has no row); a row motor with the gearheads of its own file whose `family` is in its
  `mounts` (all gearheads of its file when `mounts` is empty).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import replace, dataclass, field, fields
from functools import cached_property
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import ExoOptError
from ..files import read_toml
from .rows import (ABSOLUTE_ZERO_C, PLAUSIBLE_MAX, PLAUSIBLE_MIN, POSITIVE_DIMS, SI_UNIT, UNITS, check_si,
                   parse_fraction, parse_sources, parse_sourced_row)


class FrozenMap(dict):
    """A read-only dict: a Catalog's (and its rows') mappings, so a memoised Catalog (load_catalog) cannot be
    changed by one caller under the next one. Still a dict (json, ==, .get); pickles as itself."""

    def _ro(self, *a, **k):
        raise TypeError("a catalog is read-only: copy it (dict(...), dataclasses.replace) to change it")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _ro

    def __reduce__(self):
        return (FrozenMap, (dict(self),))


def _freeze_maps(obj) -> None:
    """__post_init__ of the frozen catalog dataclasses: every dict field becomes a FrozenMap."""
    names = _MAP_FIELDS.get(type(obj))
    if names is None:
        names = _MAP_FIELDS[type(obj)] = tuple(f.name for f in fields(obj) if "Mapping" in str(f.type))
    for name in names:
        v = getattr(obj, name)
        if type(v) is not FrozenMap:
            object.__setattr__(obj, name, FrozenMap(v))


_MAP_FIELDS: dict[type, tuple[str, ...]] = {}

DATA_DIR = Path(__file__).resolve().parent / "data"
PACKAGED_CATALOG = DATA_DIR / "catalog.toml"  # MGDB import + the seed's maxon entries and kits
# how results name the packaged catalog (SizingResult.catalog, `size --json` "catalog"): a label, not a path
PACKAGED_CATALOG_LABEL = "packaged catalog (exo_opt/actuators/data)"
PAPER_CATALOG = DATA_DIR / "maxon_paper.toml"  # the seed's maxon parts and kits only
MGDB_CATALOG = DATA_DIR / "mgdb.toml"  # the MGDB import only
DEFAULT_CATALOG = PACKAGED_CATALOG
COMPACT_FORMAT = "exo_opt compact catalog 1"
UNSPECIFIED = "unspecified"  # compact-table cell: the datasheet states no such limit

# field -> (dimension, must be declared in a row catalog: given, not_found or not_specified)
MOTOR_FIELDS: dict[str, tuple[str, bool]] = {
    "nominal_voltage": ("voltage", True),
    "no_load_speed": ("speed", True),
    "no_load_current": ("current", False),
    "nominal_speed": ("speed", True),
    "nominal_torque": ("torque", True),
    "nominal_current": ("current", False),
    "stall_torque": ("torque", True),
    "stall_current": ("current", False),
    "max_efficiency": ("fraction", True),
    "terminal_resistance": ("resistance", True),
    "terminal_inductance": ("inductance", False),
    "torque_constant": ("torque_constant", True),
    "back_emf_constant": ("back_emf_constant", False),
    "speed_constant": ("speed_constant", False),
    "speed_torque_gradient": ("speed_torque_gradient", False),
    "mechanical_time_constant": ("time", False),
    "rotor_inertia": ("inertia", True),
    "thermal_resistance_housing_ambient": ("thermal_resistance", True),
    "thermal_resistance_winding_housing": ("thermal_resistance", True),
    "thermal_time_constant_winding": ("time", False),
    "thermal_time_constant_motor": ("time", False),
    "max_winding_temperature": ("temperature", True),
    "mass": ("mass", True),
    "max_intermittent_torque": ("torque", False),
    "max_intermittent_speed": ("speed", False),
    "max_continuous_speed": ("speed", False),
    "max_continuous_power": ("power", False),
    "friction_torque": ("torque", False),
    "viscous_friction": ("viscous_friction", False),
    "diameter": ("length", False),
    "length": ("length", False),
}
GEARHEAD_FIELDS: dict[str, tuple[str, bool]] = {
    "ratio": ("ratio", True),
    "stages": ("count", True),
    "max_continuous_torque": ("torque", True),
    "max_intermittent_torque": ("torque", True),
    "efficiency": ("fraction", True),
    "mass": ("mass", True),
    "max_input_speed": ("speed", True),
    "max_intermittent_input_speed": ("speed", False),
    "inertia": ("inertia", False),
    "backlash": ("angle", False),
    "direction": ("direction", False),
    "diameter": ("length", False),
    "length": ("length", False),
}
PAPER_DRIVE_FIELDS: dict[str, tuple[str, bool]] = {
    "mass": ("mass", True),
    "max_torque": ("torque", True),
    "max_efficiency": ("fraction", True),
}
# limits a datasheet may state none for: `not_specified` means no cap from THIS field (the drive
# model's other limits still apply); for any other field `not_specified` counts as unknown
NO_CAP_WHEN_UNSPECIFIED = {
    "motor": {"max_intermittent_torque", "max_intermittent_speed", "max_continuous_speed", "max_continuous_power"},
    "gearhead": {"max_continuous_torque", "max_intermittent_torque", "max_input_speed", "max_intermittent_input_speed",
                 "diameter", "length"},
}
MOTOR_TYPES = ("BLDC", "DC")
# string metadata allowed on a row besides id, source, not_found, not_specified and the numeric fields
_TEXT_META = ("name", "part_number", "family", "notes", "manufacturer", "type")
_TEXT_EXTRA = {"motor": (), "gearhead": (), "paper_drive": ("motor", "gearhead")}
_LIST_META = {"motor": ("mounts",), "gearhead": (), "paper_drive": ("joints",)}
_SCHEMAS = {"motor": MOTOR_FIELDS, "gearhead": GEARHEAD_FIELDS, "paper_drive": PAPER_DRIVE_FIELDS}
_TEXT_COLUMNS = ("id", "source", "manufacturer", "part_number", "type", "family", "name", "notes")


@dataclass(frozen=True)
class Motor:
    """One motor winding, SI units; a field is None when unknown or not specified."""

    id: str
    name: str = ""
    part_number: str = ""
    family: str = ""
    manufacturer: str = ""
    type: str = ""  # "BLDC" or "DC" ("" unknown)
    mounts: tuple[str, ...] = ()  # gearhead families it pairs with (row catalogs); () = any of its file
    nominal_voltage: float | None = None  # V
    no_load_speed: float | None = None  # rad/s
    no_load_current: float | None = None  # A
    nominal_speed: float | None = None  # rad/s
    nominal_torque: float | None = None  # N·m (max continuous)
    nominal_current: float | None = None  # A (max continuous)
    stall_torque: float | None = None  # N·m
    stall_current: float | None = None  # A
    max_efficiency: float | None = None  # fraction
    terminal_resistance: float | None = None  # Ω, phase-phase, 25 °C
    terminal_inductance: float | None = None  # H
    torque_constant: float | None = None  # N·m/A
    back_emf_constant: float | None = None  # V·s/rad
    speed_constant: float | None = None  # rad/s/V
    speed_torque_gradient: float | None = None  # rad/s per N·m
    mechanical_time_constant: float | None = None  # s
    rotor_inertia: float | None = None  # kg·m²
    thermal_resistance_housing_ambient: float | None = None  # K/W
    thermal_resistance_winding_housing: float | None = None  # K/W
    thermal_time_constant_winding: float | None = None  # s
    thermal_time_constant_motor: float | None = None  # s
    max_winding_temperature: float | None = None  # °C
    mass: float | None = None  # kg
    max_intermittent_torque: float | None = None  # N·m (motor shaft)
    max_intermittent_speed: float | None = None  # rad/s (max permissible speed)
    max_continuous_speed: float | None = None  # rad/s
    max_continuous_power: float | None = None  # W (mechanical)
    friction_torque: float | None = None  # N·m (Coulomb)
    viscous_friction: float | None = None  # N·m·s/rad
    diameter: float | None = None  # m
    length: float | None = None  # m
    not_found: tuple[str, ...] = ()
    not_specified: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)  # field -> source key(s) or text
    value_notes: Mapping[str, str] = field(default_factory=dict)  # field -> the row's note on it
    notes: str = ""
    row: str = ""  # "file: motor #n 'id'", for messages
    origin: str = ""  # the file the row comes from (pairing stays within a file)
    compatible: tuple[str, ...] | None = None  # table motors: the gearhead ids they mount on

    __post_init__ = _freeze_maps


@dataclass(frozen=True)
class Gearhead:
    """One gearhead at one reduction, SI units; None = unknown or not specified."""

    id: str
    name: str = ""
    part_number: str = ""
    family: str = ""
    manufacturer: str = ""
    type: str = ""  # planetary, spur, koaxdrive, ...
    ratio: float | None = None  # input speed / output speed
    stages: float | None = None
    max_continuous_torque: float | None = None  # N·m at the output
    max_intermittent_torque: float | None = None  # N·m at the output
    efficiency: float | None = None  # fraction (datasheet max efficiency)
    mass: float | None = None  # kg
    max_input_speed: float | None = None  # rad/s (continuous)
    max_intermittent_input_speed: float | None = None  # rad/s
    inertia: float | None = None  # kg·m², referred to the input (motor) side
    backlash: float | None = None  # rad
    direction: float | None = None  # +1 output turns with the input, -1 reversed
    diameter: float | None = None  # m
    length: float | None = None  # m
    not_found: tuple[str, ...] = ()
    not_specified: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    value_notes: Mapping[str, str] = field(default_factory=dict)
    notes: str = ""
    row: str = ""
    origin: str = ""

    __post_init__ = _freeze_maps


@dataclass(frozen=True)
class PaperDrive:
    """A seed's own combined figure for a motor + gearhead kit (not datasheet data)."""

    id: str
    joints: tuple[str, ...] = ()
    motor: str = ""
    gearhead: str = ""
    mass: float | None = None  # kg
    max_torque: float | None = None  # N·m
    max_efficiency: float | None = None  # fraction
    not_found: tuple[str, ...] = ()
    not_specified: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    value_notes: Mapping[str, str] = field(default_factory=dict)
    notes: str = ""
    name: str = ""
    part_number: str = ""
    family: str = ""
    manufacturer: str = ""
    type: str = ""
    row: str = ""
    origin: str = ""

    __post_init__ = _freeze_maps


@dataclass(frozen=True)
class Catalog:
    """A validated catalog: its path, the motors, gearheads, paper drives and source texts."""

    path: Path
    motors: tuple[Motor, ...]
    gearheads: tuple[Gearhead, ...]
    paper_drives: tuple[PaperDrive, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    synthetic: bool = False
    files: tuple[str, ...] = ()  # every file read (a manifest's includes)

    __post_init__ = _freeze_maps

    def motor(self, id: str) -> Motor:
        return _by_id(self.motors, self._motor_index, id, "motor", self.path)

    def gearhead(self, id: str) -> Gearhead:
        return _by_id(self.gearheads, self._gear_index, id, "gearhead", self.path)

    @cached_property
    def _motor_index(self) -> dict[str, int]:
        return {m.id: i for i, m in enumerate(self.motors)}

    @cached_property
    def _gear_index(self) -> dict[str, int]:
        return {g.id: i for i, g in enumerate(self.gearheads)}

    def find(self, query: str) -> list[Motor | Gearhead | PaperDrive]:
        """Parts whose id or part number is `query` (case-insensitive; MGDB's `MM_` prefix optional)."""
        q = query.strip().lower()
        if not q:  # an empty query would match every row without a part number
            return []
        out = []
        for row in (*self.motors, *self.gearheads, *self.paper_drives):
            keys = {row.id.lower(), row.part_number.lower()}
            if q in keys or (len(q) > 2 and any(k.endswith("_" + q) for k in keys)):
                out.append(row)
        return out

    def compatible(self, motor_id: str, gearhead_id: str) -> bool:
        """Whether the catalog pairs this motor with this gearhead (the "mounts" pairing of `pairs`)."""
        return (self._motor_index[motor_id], self._gear_index[gearhead_id]) in self._pair_set

    @cached_property
    def _pair_set(self) -> frozenset:
        mi, gi = self._pairs_mounts
        return frozenset(zip(mi.tolist(), gi.tolist()))

    def pairs(self, pairing: str = "mounts") -> tuple[np.ndarray, np.ndarray]:
        """(motor index, gearhead index) arrays of every drive the catalog forms (see module docstring).

        pairing="all": every motor with every gearhead that has a ratio.
        """
        if pairing not in ("mounts", "all"):
            raise ExoOptError(f"pairing {pairing!r} unknown; use 'mounts' or 'all'")
        return self._pairs_all if pairing == "all" else self._pairs_mounts

    @cached_property
    def _pairs_all(self):
        gi = np.array([i for i, g in enumerate(self.gearheads) if g.ratio is not None], dtype=np.int64)
        mi = np.repeat(np.arange(len(self.motors), dtype=np.int64), len(gi))
        return mi, np.tile(gi, len(self.motors))

    @cached_property
    def _pairs_mounts(self):
        has_ratio = np.array([g.ratio is not None for g in self.gearheads], bool)
        by_origin: dict[str, list[int]] = {}
        by_family: dict[tuple[str, str], list[int]] = {}
        for j, g in enumerate(self.gearheads):
            if has_ratio[j]:
                if g.type != "integrated":  # an integrated unit's 1:1 output pairs with its own motor row only
                    by_origin.setdefault(g.origin, []).append(j)
                by_family.setdefault((g.origin, g.family), []).append(j)
        index = self._gear_index
        mis, gis = [], []
        for i, m in enumerate(self.motors):
            if m.compatible is not None:
                js = [index[k] for k in m.compatible if k in index and has_ratio[index[k]]]
            elif m.mounts:
                js = [j for fam in m.mounts for j in by_family.get((m.origin, fam), ())]
            else:
                js = by_origin.get(m.origin, [])
            mis.append(np.full(len(js), i, np.int64))
            gis.append(np.asarray(js, np.int64))
        return (np.concatenate(mis) if mis else np.zeros(0, np.int64),
                np.concatenate(gis) if gis else np.zeros(0, np.int64))


def _by_id(rows, index, id, kind, path):
    i = index.get(id)
    if i is None:
        known = ", ".join(r.id for r in rows[:12]) + (f", ... ({len(rows)} in all)" if len(rows) > 12 else "")
        raise ExoOptError(f"{path}: no {kind} with id {id!r}; known: {known} (see `exo-opt catalog list`)")
    return rows[i]


def load_catalog(path: str | Path | None = None) -> Catalog:
    """Load and validate a catalog file (default: the packaged catalog, MGDB + the seed's maxon entries).

    A comma-separated list ("packaged,my_drives.toml", or a list/tuple of names) merges the files into one catalog
    (`packaged` stands for the packaged catalog; ids must stay unique across the files; each file's motors pair
    with its own gearheads as in a single file)."""
    from ..design import PACKAGED_NAME  # the word a design's [catalog] list uses

    if isinstance(path, (list, tuple)) or (path is not None and ("," in str(path) or str(path) == PACKAGED_NAME)):
        names = list(path) if isinstance(path, (list, tuple)) else [x.strip() for x in str(path).split(",")]
        if not names or not all(str(x).strip() for x in names):
            raise ExoOptError(f"catalog list {path!s}: empty item; give FILE[,FILE] (or 'packaged')")
        if len({str(x) for x in names}) != len(names):
            raise ExoOptError(f"catalog list {path!s}: a file is given twice; give each once")
        parts = [load_catalog(None if str(x) == PACKAGED_NAME else Path(x)) for x in names]
        if len(parts) == 1:
            return parts[0]
        label = Path(",".join(str(p.path.name) if str(x) != PACKAGED_NAME else PACKAGED_NAME
                              for x, p in zip(names, parts)))
        return _merge(label, parts, {})
    path = Path(path) if path is not None else DEFAULT_CATALOG
    key = (str(path), str(Path.cwd()))  # as given: the Catalog keeps the path as given (messages name it so)
    hit = _LOADED.get(key)
    if hit is not None and hit[0] == _digests(hit[1].files, path):
        return hit[1]
    from ..files import READ_DIGESTS

    read: dict = {}
    token = READ_DIGESTS.set(read)
    try:
        cat = parse_catalog(_read_toml(path), path)
    finally:
        READ_DIGESTS.reset(token)
    # the digests of the bytes parsed, not of the files read again now (an edit in between would be memoised
    # with the old contents); None (not memoised) if a file was not read by read_toml
    names = tuple(dict.fromkeys((str(path), *cat.files)))
    digests = tuple((f, read[f]) for f in names) if all(f in read for f in names) else None
    if digests is not None:
        _LOADED.pop(key, None)
        _LOADED[key] = (digests, cat)
        while len(_LOADED) > _LOADED_MAX:
            _LOADED.pop(next(iter(_LOADED)))
    return cat


# load_catalog's memo: (path as given, working folder) -> (content digests of the file and of every file it
# included, Catalog). A Catalog is immutable (frozen, tuples), so one process's loads of an unchanged catalog share
# one object instead of parsing ~3,600 rows again (~0.3 s; a study loads the packaged catalog several times).
# Keyed on the bytes of every file read, so an edited file (or include) is parsed again; a few entries at most.
_LOADED: dict[tuple, tuple] = {}
_LOADED_MAX = 4


def _digests(files, path: Path) -> tuple | None:
    """blake2b of the catalog file and of each file it read (None if one cannot be read: not memoised)."""
    import hashlib

    out = []
    for f in dict.fromkeys((str(path), *files)):
        try:
            out.append((f, hashlib.blake2b(Path(f).read_bytes(), digest_size=16).digest()))
        except OSError:
            return None
    return tuple(out)


def _read_toml(path: Path) -> dict:
    return read_toml(path, "catalog", "pass an existing TOML file with --catalog")


def parse_catalog(data: Mapping[str, Any], path: str | Path = "<catalog>", _seen: tuple = ()) -> Catalog:
    """Validate an already-parsed TOML document (row, compact or manifest form; see load_catalog)."""
    path = Path(path)
    allowed = {"sources", "motor", "gearhead", "paper_drive", "include", "format", "provenance",
               "motor_table", "gearhead_table", "compatibility", "actuator"}
    unknown = set(data) - allowed
    if unknown:
        raise ExoOptError(
            f"catalog {path}: unknown top-level key(s) {sorted(unknown)}; allowed: [sources], [[motor]], "
            "[[gearhead]], [[paper_drive]], [[actuator]], include, and for compact files format, [motor_table], "
            "[gearhead_table], [compatibility]"
        )
    sources = parse_sources(data, f"catalog {path}")
    parts: list[Catalog] = []
    include = data.get("include", [])
    if not isinstance(include, list) or not all(isinstance(x, str) for x in include):
        raise ExoOptError(f"catalog {path}: 'include' must be a list of file names")
    for name in include:
        sub = (path.parent / name)
        key = str(sub.resolve())
        if key in _seen or key == str(path.resolve()):
            raise ExoOptError(f"catalog {path}: include of {name!r} is circular")
        data_sub = read_toml(sub, f"catalog {path}: included file",
                             f"fix include = [...] in {path} (names are relative to {path.parent})")
        parts.append(parse_catalog(data_sub, sub, _seen + (str(path.resolve()),)))
    compact = {"motor_table", "gearhead_table", "compatibility"} & set(data)
    if compact or "format" in data:
        if data.get("format") != COMPACT_FORMAT:
            raise ExoOptError(f"catalog {path}: compact tables need format = {COMPACT_FORMAT!r}, "
                              f"got {data.get('format')!r}")
        parts.append(_parse_compact(data, path, sources))
    rows = {}
    for kind in ("motor", "gearhead", "paper_drive"):
        raw = data.get(kind, [])
        if not isinstance(raw, list):
            raise ExoOptError(f"catalog {path}: '{kind}' must be an array of tables ([[{kind}]])")
        rows[kind] = tuple(_parse_row(kind, i + 1, r, path, sources) for i, r in enumerate(raw))
    raw = data.get("actuator", [])
    if not isinstance(raw, list):
        raise ExoOptError(f"catalog {path}: 'actuator' must be an array of tables ([[actuator]])")
    units = [_parse_actuator(i + 1, r, path, sources) for i, r in enumerate(raw)]
    rows["motor"] += tuple(m for m, _ in units)
    rows["gearhead"] += tuple(g for _, g in units)
    _check_mounts(path, rows["motor"], rows["gearhead"])
    if any(rows.values()):
        parts.append(Catalog(path, rows["motor"], rows["gearhead"], rows["paper_drive"], dict(sources), files=(str(path),)))
    return _merge(path, parts, sources)


def _merge(path: Path, parts: list[Catalog], sources: Mapping[str, str]) -> Catalog:
    motors = tuple(m for p in parts for m in p.motors)
    gears = tuple(g for p in parts for g in p.gearheads)
    kits = tuple(k for p in parts for k in p.paper_drives)
    merged_sources = dict(sources)
    for p in parts:
        for k, v in p.sources.items():
            if merged_sources.setdefault(k, v) != v:
                raise ExoOptError(f"catalog {path}: source key {k!r} has two different texts in the included files")
    for kind, rows in (("motor", motors), ("gearhead", gears), ("paper_drive", kits)):
        seen: dict[str, str] = {}
        for r in rows:
            if r.id in seen:
                raise ExoOptError(f"catalog {path}: duplicate {kind} id {r.id!r} ({seen[r.id]} and {r.row}); "
                                  "ids must be unique")
            seen[r.id] = r.row
    motor_ids, gear_ids = {m.id for m in motors}, {g.id for g in gears}
    shared = sorted(motor_ids & gear_ids)
    if shared:  # a drive is named MOTOR+GEARHEAD: "M1+M1" could not say which part is which
        raise ExoOptError(f"catalog {path}: id {shared[0]!r} names both a motor and a gearhead; ids must be unique "
                          "across motors and gearheads")
    for pd in kits:
        for kind, ref, ids in (("motor", pd.motor, motor_ids), ("gearhead", pd.gearhead, gear_ids)):
            if ref and ref not in ids:
                raise ExoOptError(f"catalog {path}: {pd.row}: field {kind!r} names unknown {kind} id {ref!r}")
    if not motors or not gears:
        raise ExoOptError(
            f"catalog {path}: empty catalog ({len(motors)} motors, {len(gears)} gearheads); "
            "it needs at least one [[motor]] and one [[gearhead]] row"
        )
    files = tuple(dict.fromkeys(f for p in parts for f in p.files))
    return Catalog(path, motors, gears, kits, merged_sources, files=files)


# ------------------------------------------------------------------------------------ row catalogs
def _check_mounts(path: Path, motors, gears) -> None:
    """Every `mounts` family of a row motor is the family of a gearhead of the same file (its pairing
    stays within its file): a misspelt family would silently pair the motor with nothing."""
    families = {g.family for g in gears if g.family}
    for m in motors:
        for fam in m.mounts:
            if fam not in families:
                have = ", ".join(repr(f) for f in sorted(families)) or "none (the file has no gearhead with a family)"
                raise ExoOptError(f"catalog {path}: {m.row[len(path.name) + 2:]}: mounts names family {fam!r}, which no "
                                  f"gearhead of this file has (families here: {have}); fix the family name, add the "
                                  "gearhead rows to this file, or drop mounts to pair with every gearhead of the file")


INTEGRATED_SOURCE = ("integrated unit: every value of its [[actuator]] row is at the unit's output, gear included; "
                     "this 1:1 stand-in only carries it (exo_opt/actuators/catalog.py)")


def _parse_actuator(n: int, raw: Any, path: Path, sources: Mapping[str, str]) -> tuple[Motor, Gearhead]:
    """An integrated actuator (motor + gear in one housing, e.g. a Harmonic Drive FHA or a T-motor AK unit) as ONE
    row: the motor fields with every value at the unit's OUTPUT (torque constant, torques, speeds, resistance,
    inertia, mass of the whole unit), as its datasheet gives them. It becomes that motor and a 1:1 stand-in
    gearhead of efficiency 1 (the gear's losses are in the output values), no limits of its own and no mass."""
    m = _parse_row("motor", n, raw, path, sources, label="actuator")
    fam = f"{m.id} (integrated)"
    m = replace(m, mounts=(fam,))
    g = Gearhead(id=fam, name=f"{m.name or m.id}: its output (integrated unit)", family=fam,
                 manufacturer=m.manufacturer, type="integrated", ratio=1.0, stages=1.0, efficiency=1.0, mass=0.0,
                 inertia=0.0,
                 not_specified=("max_continuous_torque", "max_intermittent_torque", "max_input_speed",
                                "max_intermittent_input_speed", "diameter", "length"),
                 sources={k: INTEGRATED_SOURCE for k in ("ratio", "stages", "efficiency", "mass", "inertia")},
                 notes=INTEGRATED_SOURCE, row=f"{path.name}: actuator #{n} {m.id!r} (its output)", origin=str(path))
    return m, g


def _parse_row(kind: str, n: int, raw: Any, path: Path, sources: Mapping[str, str], label: str | None = None):
    row = parse_sourced_row(raw, f"catalog {path}: {label or kind} #{n}", _SCHEMAS[kind], sources,
                            text_keys=_TEXT_META + _TEXT_EXTRA[kind], list_keys=_LIST_META[kind])
    if kind == "motor" and row.meta.get("type", "") not in ("",) + MOTOR_TYPES:
        raise ExoOptError(f"{row.where}: field 'type' is {row.meta['type']!r}; use one of {list(MOTOR_TYPES)}")
    _check_physics(kind, {k: np.array([v]) for k, v in row.values.items()}, lambda k: row.where)
    cls = {"motor": Motor, "gearhead": Gearhead, "paper_drive": PaperDrive}[kind]
    assert {f.name for f in fields(cls)} >= set(row.values) | set(row.meta)
    return cls(
        id=row.id, **row.meta, **row.values, not_found=row.not_found, not_specified=row.not_specified,
        sources=row.sources, value_notes=row.notes, row=f"{path.name}: {label or kind} #{n} {row.id!r}",
        origin=str(path),
    )


# a value that must not exceed another of the same row (datasheet consistency)
_ORDERED = (("nominal_speed", "no_load_speed"), ("nominal_torque", "stall_torque"),
            ("nominal_current", "stall_current"), ("max_continuous_torque", "max_intermittent_torque"))
# A motor's torque constant k_t [N·m/A], back-EMF constant k_e [V·s/rad] and speed constant k_v
# [rad/s/V] are one constant: k_t = k_e = 1/k_v in SI. Datasheets round each to 3 digits; the packaged
# catalog's rows agree within 1.5 % (k_t·k_v: 0.9967 to 1.0006 over its 5 maxon rows with both; k_t/k_e:
# 1.000 and 1.015 over the 2 T-motor AK rows). 10 % passes rounding and refuses the usual slips, each
# >= 41 %: rpm/V taken for rad/s/V (x 9.55), mN·m/A for N·m/A (x 1000), a √2 or √3 line/phase convention.
CONSTANT_TOLERANCE = 0.10
_CONSTANTS = (("torque_constant", "speed_constant", "k_t·k_v"), ("torque_constant", "back_emf_constant", "k_t/k_e"),
              ("back_emf_constant", "speed_constant", "k_e·k_v"))


def _check_physics(kind: str, cols: Mapping[str, np.ndarray], where) -> None:
    """Cross-field checks of a row (arrays of length 1) or a table (columns; NaN = unknown).

    where(k) names row k for the message. Refuses a nominal value above its no-load / stall value
    and motor constants that disagree (see CONSTANT_TOLERANCE).
    """
    for lo, hi in _ORDERED:
        if lo in cols and hi in cols:
            bad = np.flatnonzero(cols[lo] > cols[hi] * (1 + 1e-9))
            if len(bad):
                k = int(bad[0])
                raise ExoOptError(f"{where(k)}: field {lo!r} ({_shown(kind, lo, cols[lo][k])}) exceeds {hi!r} "
                                  f"({_shown(kind, hi, cols[hi][k])}); a datasheet's nominal (continuous) value is "
                                  "below its no-load / stall (intermittent) value: check the row")
    if "stages" in cols:
        bad = np.flatnonzero(np.isfinite(cols["stages"]) & (cols["stages"] != np.round(cols["stages"])))
        if len(bad):
            k = int(bad[0])
            raise ExoOptError(f"{where(k)}: field 'stages' ({cols['stages'][k]:g}) must be a whole number of gear "
                              "stages")
    if kind != "motor":
        return
    if "mass" in cols:  # (a gearhead of mass 0 is one built into its motor, e.g. T-motor AK: its mass is the motor's)
        bad = np.flatnonzero(cols["mass"] <= 0)
        if len(bad):
            k = int(bad[0])
            raise ExoOptError(f"{where(k)}: field 'mass' must be positive for a motor, got {cols['mass'][k]:g} kg (a "
                              "motor of no mass would be selected as free); give its datasheet mass or list it in "
                              "not_found")
    for a, b, label in _CONSTANTS:
        if a in cols and b in cols:
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
                x = cols[a] * cols[b] if label.endswith("k_v") else cols[a] / cols[b]
                bad = np.flatnonzero(np.abs(x - 1.0) > CONSTANT_TOLERANCE)  # NaN (unknown) never fails
            if len(bad):
                k = int(bad[0])
                raise ExoOptError(
                    f"{where(k)}: fields {a!r} ({_shown(kind, a, cols[a][k])}) and {b!r} "
                    f"({_shown(kind, b, cols[b][k])}) disagree: {label} = {x[k]:.4g}, but a motor's k_t [N·m/A] = "
                    f"k_e [V·s/rad] = 1/k_v [rad/s/V] (within {CONSTANT_TOLERANCE:.0%}); check both values "
                    "and their units (rpm/V vs rad/s/V, mNm/A vs Nm/A), or leave the doubtful one out")


def _shown(kind: str, name: str, si: float) -> str:
    """An SI value with its unit, for messages ("942.478 rad/s = 9000 rpm")."""
    unit = field_unit(kind, name)
    text = f"{si:.6g} {unit}"
    if unit == "rad/s":
        text += f" = {si * 60 / (2 * math.pi):.6g} rpm"
    return text


# --------------------------------------------------------------------------------- compact tables
def _parse_compact(data: Mapping[str, Any], path: Path, sources: Mapping[str, str]) -> Catalog:
    for key in ("motor_table", "gearhead_table", "compatibility"):
        t = data.get(key)
        if t is not None and (not isinstance(t, dict) or set(t) != {"csv"} or not isinstance(t["csv"], str)):
            raise ExoOptError(f"catalog {path}: [{key}] must hold exactly one key, csv = \'\'\'...\'\'\' (CSV text)")
    text = {k: data[k]["csv"] for k in ("motor_table", "gearhead_table", "compatibility") if k in data}
    gears = _parse_table("gearhead", text.get("gearhead_table", ""), path)
    compat = _parse_compatibility(text.get("compatibility", "motor,gearheads"), path, {g.id for g in gears})
    motors = _parse_table("motor", text.get("motor_table", ""), path, compat)
    unknown = set(compat) - {m.id for m in motors}
    if unknown:
        raise ExoOptError(f"catalog {path}: [compatibility] names unknown motor id(s) {sorted(unknown)[:5]}")
    return Catalog(path, motors, gears, (), dict(sources), files=(str(path),))


def _header(kind: str, cells: list[str], path: Path) -> list[tuple[str, str | None, str | None]]:
    """[(field, dimension or None for text, unit or None)] from `name[unit]` header cells."""
    schema = _SCHEMAS[kind]
    out, seen = [], set()
    for cell in cells:
        cell = cell.strip()
        name, unit = cell, None
        if cell.endswith("]") and "[" in cell:
            name, unit = cell[:-1].split("[", 1)
            name = name.strip()
        if name in seen:
            raise ExoOptError(f"catalog {path}: {kind} table header repeats column {name!r}")
        seen.add(name)
        if name in _TEXT_COLUMNS:
            if unit is not None:
                raise ExoOptError(f"catalog {path}: {kind} table column {cell!r} is text; it takes no unit")
            out.append((name, None, None))
            continue
        if name not in schema:
            raise ExoOptError(f"catalog {path}: {kind} table has unknown column {name!r}; "
                              f"allowed: {', '.join(_TEXT_COLUMNS)}, {', '.join(schema)}")
        dim = schema[name][0]
        if unit is None or unit not in UNITS[dim]:
            raise ExoOptError(f"catalog {path}: {kind} table column {name!r} needs a unit in its header, "
                              f"e.g. {name}[{SI_UNIT[dim]}]; accepted: {list(UNITS[dim])}")
        out.append((name, dim, unit))
    for need in ("id", "source"):
        if need not in seen:
            raise ExoOptError(f"catalog {path}: {kind} table needs a column {need!r} (every row names its source)")
    return out


def _parse_table(kind: str, text: str, path: Path, compat: Mapping[str, tuple[str, ...]] | None = None) -> tuple:
    reader = csv.reader(io.StringIO(text.strip("\n")))
    try:
        rows = list(reader)
    except csv.Error as exc:
        raise ExoOptError(f"catalog {path}: {kind} table is not valid CSV ({exc})") from None
    if not rows:
        return ()
    header = _header(kind, rows[0], path)
    width = len(header)
    body = rows[1:]
    for n, r in enumerate(body, 1):
        if len(r) != width:
            raise ExoOptError(f"catalog {path}: {kind} row {n}: {len(r)} cells, the header has {width}")
    ids = [r[0] if header[0][0] == "id" else r[[h[0] for h in header].index("id")] for r in body]
    cols = list(zip(*body)) if body else [() for _ in header]
    text_cols: dict[str, list[str]] = {}
    num_cols: dict[str, np.ndarray] = {}
    unspec_cols: dict[str, np.ndarray] = {}
    for (name, dim, unit), col in zip(header, cols):
        if dim is None:
            text_cols[name] = list(col)
            continue
        vals, unspec = _numeric_column(kind, name, dim, unit, col, ids, path)
        num_cols[name], unspec_cols[name] = vals, unspec
    for n, (ident, src) in enumerate(zip(text_cols["id"], text_cols["source"]), 1):
        if not ident.strip():
            raise ExoOptError(f"catalog {path}: {kind} row {n}: missing required field 'id'")
        if not src.strip():
            raise ExoOptError(f"catalog {path}: {kind} row {n} {ident!r}: field 'source' is empty; every row names its source")
    if kind == "motor" and "type" in text_cols:
        for n, (ident, t) in enumerate(zip(text_cols["id"], text_cols["type"]), 1):
            if t not in ("",) + MOTOR_TYPES:
                raise ExoOptError(f"catalog {path}: motor row {n} {ident!r}: field 'type' is {t!r}; "
                                  f"use one of {list(MOTOR_TYPES)} or leave it empty")
    if kind == "gearhead" and {"max_continuous_torque", "max_intermittent_torque"} <= set(num_cols):
        # 12 of the MGDB's 2,549 gearheads list a continuous torque above the intermittent one (e.g. MM_144410:
        # 0.15 vs 0.1 N·m, the GPX19 LN KL family 0.64 vs 0.35): no part can take more torque for long than
        # briefly, so the imported table keeps the smaller as both (conservative; a hand-written row with it is
        # refused by _check_physics). NaN (unknown) stays unknown.
        cont, inter = num_cols["max_continuous_torque"], num_cols["max_intermittent_torque"]
        num_cols["max_continuous_torque"] = np.where(cont > inter, inter, cont)
    _check_physics(kind, num_cols, lambda k: f"catalog {path}: {kind} row {k + 1} {ids[k]!r}")
    cls = Motor if kind == "motor" else Gearhead
    names = [h[0] for h in header if h[1] is not None]
    base = Path(path).name
    out = []
    listed = {name: num_cols[name].tolist() for name in names}
    unspecified = {name: unspec_cols[name].tolist() for name in names}  # plain lists: per-cell reads, ~54,000
    for k in range(len(body)):
        kw: dict[str, Any] = {t: text_cols[t][k] for t in text_cols if t != "source"}
        src = text_cols["source"][k]
        unknown, unspec, srcs = [], [], {}
        for name in names:
            v = listed[name][k]
            if unspecified[name][k]:
                unspec.append(name)
            elif v != v:  # NaN: unknown
                unknown.append(name)
            else:
                kw[name] = v
                srcs[name] = src
        if compat is not None:
            kw["compatible"] = compat.get(kw["id"], ())
        out.append(cls(**kw, not_found=tuple(unknown), not_specified=tuple(unspec), sources=srcs,
                       row=f"{base}: {kind} row {k + 1} {kw['id']!r}", origin=str(path)))
    return tuple(out)


def _numeric_column(kind, name, dim, unit, col, ids, path) -> tuple[np.ndarray, np.ndarray]:
    """Parse a column of cells: '' -> NaN (unknown), 'unspecified' -> flagged; validated like a row value."""
    n = len(col)
    vals = np.full(n, np.nan)
    unspec = np.zeros(n, bool)
    for k, cell in enumerate(col):
        s = cell.strip()
        if not s:
            continue
        if s == UNSPECIFIED:
            unspec[k] = True
            continue
        try:  # the row's name is made only for a message (issue 24: ~36,000 cells in the packaged catalog)
            v = (parse_fraction(f"catalog {path}: {kind} row {k + 1} {ids[k]!r}", name, s)
                 if dim == "ratio" and "/" in s else float(s))
        except ValueError:
            raise ExoOptError(f"catalog {path}: {kind} row {k + 1} {ids[k]!r}: field {name!r} value {s!r} is not a "
                              f"number; leave the cell empty if unknown or write {UNSPECIFIED!r} if the datasheet "
                              "states no limit") from None
        if not math.isfinite(v):
            raise ExoOptError(f"catalog {path}: {kind} row {k + 1} {ids[k]!r}: field {name!r} value {s!r} is not a "
                              f"finite number; leave the cell empty if unknown or write {UNSPECIFIED!r} if the "
                              "datasheet states no limit")
        vals[k] = v
    si = vals * UNITS[dim][unit]
    ok = ~np.isnan(si)
    if dim == "temperature":
        bad = ok & ~((si > ABSOLUTE_ZERO_C) & (si <= PLAUSIBLE_MAX[dim]))
    elif dim == "direction":
        bad = ok & ~np.isin(si, (1.0, -1.0))
    else:
        bad = ok & ((si < 0) | (si > PLAUSIBLE_MAX[dim]) | ((si <= 0) if dim in POSITIVE_DIMS else False)
                    | (si < PLAUSIBLE_MIN.get(dim, 0.0))
                    | ((si > 1.0) if dim == "fraction" else False) | ((si < 1.0) if dim == "ratio" else False))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        check_si(f"catalog {path}: {kind} row {k + 1} {ids[k]!r}", name, dim, float(si[k]), f"{vals[k]:g} {unit}")
    return si, unspec


def _parse_compatibility(text: str, path: Path, gear_ids: set) -> dict[str, tuple[str, ...]]:
    """motor id -> gearhead ids, from CSV rows `motor,gearheads` (gearhead ids space-separated)."""
    rows = list(csv.reader(io.StringIO(text.strip("\n"))))
    if not rows or [c.strip() for c in rows[0]] != ["motor", "gearheads"]:
        raise ExoOptError(f"catalog {path}: [compatibility] csv must start with the header 'motor,gearheads'")
    out: dict[str, tuple[str, ...]] = {}
    for n, r in enumerate(rows[1:], 1):
        if len(r) != 2:
            raise ExoOptError(f"catalog {path}: compatibility row {n}: give 'motor,gear1 gear2 ...' (2 cells)")
        m, gears = r[0].strip(), tuple(r[1].split())
        if m in out:
            raise ExoOptError(f"catalog {path}: compatibility row {n}: motor {m!r} has a second row; keep one")
        bad = [g for g in gears if g not in gear_ids]
        if bad:
            raise ExoOptError(f"catalog {path}: compatibility row {n} ({m!r}): unknown gearhead id(s) {bad[:5]}")
        out[m] = gears
    return out


def field_unit(kind: str, name: str) -> str:
    """The SI unit a stored field is in (for display), e.g. 'kg', 'rad/s', '°C'."""
    dim = _SCHEMAS[kind][name][0]
    return "°C" if dim == "temperature" else SI_UNIT[dim]


def part_kind(row) -> str:
    return {Motor: "motor", Gearhead: "gearhead", PaperDrive: "paper_drive"}[type(row)]


def part_fields(row) -> dict[str, dict[str, Any]]:
    """Every numeric field of a row: {name: {value (SI) | None, unit, source, status}} (for `catalog show`).

    status: "given", "unknown" (not found / empty cell) or "not specified" (the datasheet states no limit).
    """
    kind = part_kind(row)
    out = {}
    for name in _SCHEMAS[kind]:
        v = getattr(row, name)
        status = "given" if v is not None else ("not specified" if name in row.not_specified else "unknown")
        entry = {"value": v, "unit": field_unit(kind, name), "source": row.sources.get(name), "status": status}
        if name in row.value_notes:
            entry["note"] = row.value_notes[name]
        out[name] = entry
    return out
