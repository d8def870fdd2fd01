"""Catalog springs and their selection inside the admissible stiffness ranges (eqs. (44)-(46)).

The default catalog (data/spec_extension_springs.csv) holds only the three SPEC springs the
thesis 000_c8f17a81b6bcec40.txt names (Sect. 4.2); any CSV with `name,rate_N_per_mm` columns
can replace it. Selection rule (assumption 10 of exo_opt/devices/ntu4/model.py; the thesis states
none): inside each range take the spring nearest, on a log scale, to the range's geometric mean,
which centres the full-scale setting in the 40-120 mm window; with the default catalog this
returns the thesis's 4.704, 1.107 and 1.392 N/mm.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from ...errors import ExoOptError
from ...files import check_input_file
from .springs import SpringRates, StiffnessRange

DEFAULT_CATALOG = Path(__file__).resolve().parent / "data" / "spec_extension_springs.csv"


@dataclass(frozen=True)
class CatalogSpring:
    name: str
    rate: float  # N/m
    source: str = ""


MAX_RATE_N_PER_MM = 1000.0  # a coil spring stiffer than 1 kN/mm is no exoskeleton spring (SPEC's: 1-5 N/mm)


def load_catalog(path: Path | str = DEFAULT_CATALOG) -> tuple[CatalogSpring, ...]:
    """Read a spring catalog CSV ('#' lines are comments); malformed rows raise ExoOptError."""
    path = Path(path)
    check_input_file(path, "spring catalog", "give a CSV with columns name,rate_N_per_mm")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ExoOptError(f"spring catalog {path} cannot be read as text ({exc}); give a CSV with columns name,rate_N_per_mm") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.DictReader(lines))
    if not rows or "rate_N_per_mm" not in rows[0] or "name" not in rows[0]:
        raise ExoOptError(f"spring catalog {path}: needs a header with columns name,rate_N_per_mm")
    out = []
    seen: dict[str, int] = {}
    header = [k for k in rows[0] if k is not None]  # an extra cell of the first row sits under None
    for n, row in enumerate(rows, 2):
        if None in row:  # DictReader keeps the cells beyond the header under None: a shifted or extra column
            raise ExoOptError(f"spring catalog {path}, row {n}: {len(header) + len(row[None])} cells but the header "
                              f"has {len(header)} ({','.join(header)}); remove the extra cell (a comma in a name?)")
        try:
            rate = float(row["rate_N_per_mm"])
        except (TypeError, ValueError):
            raise ExoOptError(f"spring catalog {path}, row {n}: rate_N_per_mm {row['rate_N_per_mm']!r} is not a number") from None
        if not (math.isfinite(rate) and 0 < rate <= MAX_RATE_N_PER_MM):
            raise ExoOptError(f"spring catalog {path}, row {n}: rate_N_per_mm {rate} must be positive and at most "
                              f"{MAX_RATE_N_PER_MM:g} N/mm")
        name = (row["name"] or "").strip()
        if not name:
            raise ExoOptError(f"spring catalog {path}, row {n}: name is empty; give each spring a name")
        if name in seen:  # a chosen spring is reported by name: two rows of one name would be ambiguous
            raise ExoOptError(f"spring catalog {path}, row {n}: name {name!r} is already the name of row {seen[name]}; "
                              "give each spring its own name")
        seen[name] = n
        out.append(CatalogSpring(name, 1000 * rate, row.get("source", "") or ""))
    return tuple(out)


def select_spring(rng: StiffnessRange, catalog) -> CatalogSpring:
    """The catalog spring inside `rng` nearest (log scale) to its geometric mean."""
    if rng.empty:
        raise ExoOptError(
            f"no stiffness fits {rng.spring}: the full-scale setting needs >= {rng.lo / 1000:.3f} N/mm for "
            f"{rng.lo_subject} but <= {rng.hi / 1000:.3f} N/mm for {rng.hi_subject}; lower the payload or "
            "narrow the set of people")
    inside = [c for c in catalog if rng.lo <= c.rate <= rng.hi]
    if not inside:
        raise ExoOptError(
            f"no catalog spring for {rng.spring} in the admissible range {rng.lo / 1000:.3f}-{rng.hi / 1000:.3f} N/mm "
            f"(catalog rates: {', '.join(f'{c.rate / 1000:.3f}' for c in catalog)} N/mm); lower the payload or add a "
            "spring to the catalog")
    mid = math.sqrt(rng.lo * rng.hi)
    return min(inside, key=lambda c: abs(math.log(c.rate / mid)))


def select_rates(ranges: dict[str, StiffnessRange], catalog) -> SpringRates:
    """SpringRates of K1-K3 chosen from the catalog inside their ranges."""
    return SpringRates(*(select_spring(ranges[k], catalog).rate for k in ("K1", "K2", "K3")))


def design_for(subj, payload_kg: float, catalog=None, g: float | None = None):
    """Catalog springs for the Table 11 people plus `subj`, then the attachment lengths.

    The springs must serve payloads up to max(7 kg, payload) for everyone in that set
    (eqs. (44)-(46)); the lengths for `subj` and `payload_kg` must fit the adjustment window.
    """
    from ...anthropometry import DESIGN_POPULATION, SUBJECTS
    from .model import G
    from .springs import PAYLOAD_RANGE_KG, admissible_ranges, check_payload, design

    g = G if g is None else g
    check_payload(payload_kg)
    people = [SUBJECTS[n] for n in DESIGN_POPULATION if n != subj.name] + [subj]
    ranges = admissible_ranges(people, max(PAYLOAD_RANGE_KG[1], payload_kg), g=g)
    rates = select_rates(ranges, load_catalog() if catalog is None else catalog)
    return design(subj, payload_kg, rates, g=g), ranges
