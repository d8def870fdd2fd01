"""Linear-actuator catalog for the lan SEAs: TOML rows in the rotary catalog's conventions.

Format (exo_opt/actuators/data/README.md conventions; packaged file data/linear_actuators.toml):

    [sources]
    KEY = "where the values come from"

    [[linear_actuator]]
    id = "haydon-size14"             # required, unique
    name = "..."                     # optional strings: name, family, part_number, notes
    source = "KEY"                   # default source of the row's values
    max_force = { value = 220, unit = "N" }
    stroke = { value = 63, unit = "mm", source = "KEY", note = "..." }
    not_found = ["no_load_speed"]    # fields nobody could find: absent, never invented

| field | declared | units | meaning |
|---|---|---|---|
| max_force | yes | N, kN, lbf | peak (stall / holding) thrust |
| stroke | yes | mm, m, in | travel |
| no_load_speed | yes | mm/s, m/s, in/s | speed where the force-speed line reaches zero force |
| moving_mass | yes | kg, g | rotor + screw mass reflected to the rod (M_m of eqs. (32)-(33)) |
| mass | yes | kg, g | actuator mass |
| continuous_force | no | N, kN, lbf | thrust that may be held continuously |
| max_speed | no | mm/s, m/s, in/s | highest rod speed |

A declared field must be given or listed in `not_found`. Rows are read by the engine's sourced-row
parser (exo_opt/actuators/rows.py: its unit table, plausibility bounds and source checks); every value
here must be positive. Errors (ExoOptError) name the file, the row (`linear_actuator #2 'id'`) and the
field: unknown field, missing declared field, wrong unit, negative, zero or implausible value, value
without a source or citing an unknown source key, duplicate ids, empty catalog.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ...actuators.rows import parse_sources, parse_sourced_row
from ...errors import ExoOptError
from ...files import read_toml

DEFAULT_CATALOG = Path(__file__).resolve().parent / "data" / "linear_actuators.toml"

FIELDS: dict[str, tuple[str, bool]] = {  # field -> (dimension in exo_opt.actuators.rows.UNITS, declared)
    "max_force": ("force", True),
    "stroke": ("length", True),
    "no_load_speed": ("linear_speed", True),
    "moving_mass": ("mass", True),
    "mass": ("mass", True),
    "continuous_force": ("force", False),
    "max_speed": ("linear_speed", False),
}
_TEXT_META = ("name", "family", "part_number", "notes")
# a zero thrust, speed, stroke or mass is no actuator: every field must be positive
_POSITIVE_DIMS = frozenset(dim for dim, _ in FIELDS.values())


@dataclass(frozen=True)
class LinearActuator:
    """One linear actuator, SI (N, m, m/s, kg); None = declared not found."""

    id: str
    name: str = ""
    family: str = ""
    part_number: str = ""
    max_force: float | None = None
    stroke: float | None = None
    no_load_speed: float | None = None
    moving_mass: float | None = None
    mass: float | None = None
    continuous_force: float | None = None
    max_speed: float | None = None
    not_found: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    value_notes: Mapping[str, str] = field(default_factory=dict)
    notes: str = ""
    row: str = ""


@dataclass(frozen=True)
class LinearCatalog:
    path: Path
    actuators: tuple[LinearActuator, ...]
    sources: Mapping[str, str] = field(default_factory=dict)

    def actuator(self, id: str) -> LinearActuator:
        for a in self.actuators:
            if a.id == id:
                return a
        raise ExoOptError(f"{self.path}: no linear actuator with id {id!r}; known: {', '.join(a.id for a in self.actuators)}")


def load_linear_catalog(path: str | Path | None = None) -> LinearCatalog:
    """Load and validate a linear-actuator catalog (default: the packaged Haydon rows of the seed)."""
    path = Path(path) if path is not None else DEFAULT_CATALOG
    return parse_linear_catalog(read_toml(path, "linear-actuator catalog", "pass an existing TOML file with --catalog"), path)


def parse_linear_catalog(data: Mapping[str, Any], path: str | Path = "<catalog>") -> LinearCatalog:
    path = Path(path)
    unknown = set(data) - {"sources", "linear_actuator"}
    if unknown:
        raise ExoOptError(f"linear-actuator catalog {path}: unknown top-level key(s) {sorted(unknown)}; "
                          "allowed: [sources], [[linear_actuator]]")
    sources = parse_sources(data, f"linear-actuator catalog {path}")
    raw = data.get("linear_actuator", [])
    if not isinstance(raw, list) or not raw:
        raise ExoOptError(f"linear-actuator catalog {path}: empty catalog; it needs at least one [[linear_actuator]] row")
    rows = tuple(_parse_row(i + 1, r, path, sources) for i, r in enumerate(raw))
    ids = [r.id for r in rows]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ExoOptError(f"linear-actuator catalog {path}: duplicate id(s) {dup}; ids must be unique")
    return LinearCatalog(path, rows, sources)


def _parse_row(n: int, raw: Any, path: Path, sources: Mapping[str, str]) -> LinearActuator:
    row = parse_sourced_row(raw, f"linear-actuator catalog {path}: linear_actuator #{n}", FIELDS, sources,
                            text_keys=_TEXT_META, declarations=("not_found",), positive=_POSITIVE_DIMS)
    return LinearActuator(id=row.id, **row.meta, **row.values, not_found=row.not_found, sources=row.sources,
                          value_notes=row.notes, row=f"{path.name}: linear_actuator #{n} {row.id!r}")
