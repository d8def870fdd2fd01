"""Subjects and populations: segment masses, lengths and centres of mass of the human arm.

Three sources, each cited beside its numbers:

- Winter (2009), Biomechanics and Motor Control of Human Movement, 4th ed., Table 4.1 (reference
  [1] of 001_ab6dbec3f0a6a0d3.txt): segment mass / body mass, segment length / height and the
  centre of mass / segment length from the proximal joint. Used to scale a design's arm to a
  population (exo_opt.scaling) and to derive an arm from a stature and a body mass
  (`arm_subject`).
- Clauser, McConville & Young (1969), AMRL-TR-69-70, as printed in 000_c8f17a81b6bcec40.txt
  (Wang 2010, NTU thesis): segment masses from total body weight, eqs. (47)-(48), and the
  centre-of-mass regressions (A2.1)-(A2.2) on arm circumferences and breadths.
- Named percentile people (5th / 50th / 95th, female and male): stature and body mass of U.S.
  adults aged 20 and older from Fryar CD, Gu Q, Afful J, Carroll MD, Ogden CL, "Anthropometric
  reference data for children and adults: United States, August 2021-August 2023", Vital and
  Health Statistics, Series 3, No. 50, National Center for Health Statistics, June 2025
  (DOI 10.15620/cdc/174595): Table 3 (weight, kg) and Table 7 (standing height, cm), row "20 and
  older" (checked against the pound and inch Tables 4 and 8 of the same report).

The measured subjects of the thesis: Table 2 and Appendix A2 of 000_c8f17a81b6bcec40.txt; the
small / mid / large people of its embodiment design: Table 11.

Assumption 7 of exo_opt/devices/ntu4/model.py: Table A2.1 (the inputs of the Clauser CoM regressions
(A2.1)-(A2.2)) is garbled (it gives an upper-arm CoM of about a metre, `clauser_com_upper_arm_m`
shows it), so the distances the thesis states in A2 are used (male 206.6 / 172 mm, female 154 /
152 mm); Table 11 gives no CoMs, so its people get the mean length fraction of the two measured
subjects (upper arm 0.662, forearm 0.490).

A percentile person pairs the stature and the body mass of the same percentile: a bounding
convention of design anthropometry, not a real person (percentiles of different measures do
not add); sweep body mass and stature separately to cover the combinations in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ExoOptError


# Winter (2009), Biomechanics and Motor Control of Human Movement, Table 4.1 (reference [1] of
# 001_ab6dbec3f0a6a0d3.txt): segment mass / body mass and segment length / height.
WINTER_MASS_FRACTION = {"upper_arm": 0.028, "forearm": 0.016, "hand": 0.006}
WINTER_LENGTH_FRACTION = {"upper_arm": 0.186, "forearm": 0.146, "hand": 0.108}
# Winter (2009) Table 4.1: centre of mass / segment length, from the proximal joint (shoulder, elbow, wrist)
WINTER_COM_FRACTION = {"upper_arm": 0.436, "forearm": 0.430, "hand": 0.506}


def clauser_upper_arm_mass(tbw_kg: float) -> float:
    """Upper-arm mass (kg) from total body weight, eq. (47), 000_c8f17a81b6bcec40.txt."""
    return 0.0274 * tbw_kg - 0.01


def clauser_forearm_mass(tbw_kg: float) -> float:
    """Forearm mass (kg) from total body weight, eq. (48), 000_c8f17a81b6bcec40.txt."""
    return 0.0233 * tbw_kg - 0.01


@dataclass(frozen=True)
class Subject:
    """One person's right arm in SI units: r_SE, r_EH and the CoM distances from S and from E."""

    name: str
    tbw_kg: float
    upper_arm_m: float  # r_SE, shoulder S -> elbow E
    forearm_m: float  # r_EH, elbow E -> middle of palm H
    com_upper_m: float  # r_SE - r_u,x: S -> upper-arm CoM
    com_forearm_m: float  # r_EH - r_f,x: E -> forearm CoM

    @property
    def m_u(self) -> float:
        return clauser_upper_arm_mass(self.tbw_kg)

    @property
    def m_f(self) -> float:
        return clauser_forearm_mass(self.tbw_kg)

    def as_mm_dict(self) -> dict:
        """The boundary form used by the CLI and reports (mm, kg)."""
        return {
            "name": self.name,
            "tbw_kg": self.tbw_kg,
            "m_u_kg": self.m_u,
            "m_f_kg": self.m_f,
            "upper_arm_mm": 1000 * self.upper_arm_m,
            "forearm_mm": 1000 * self.forearm_m,
            "com_upper_mm": 1000 * self.com_upper_m,
            "com_forearm_mm": 1000 * self.com_forearm_m,
        }


# quantity, unit and range of each measure of a Subject (boundary units): errors name these, never a CLI flag
_MEASURES = {
    "tbw_kg": ("total body weight", "kg", (10.0, 300.0), "an adult body weight"),
    "upper_arm_mm": ("upper-arm length r_SE (shoulder to elbow)", "mm", (100.0, 600.0), "the segment length"),
    "forearm_mm": ("forearm length r_EH (elbow to palm centre)", "mm", (100.0, 600.0), "the segment length"),
    "com_upper_mm": ("shoulder to upper-arm centre of mass", "mm", (0.0, 600.0), "the distance"),
    "com_forearm_mm": ("elbow to forearm centre of mass", "mm", (0.0, 600.0), "the distance"),
}


def measure_range(key: str) -> tuple[float, float, str]:
    """(lowest, highest, unit) a subject's measure `key` (tbw_kg, upper_arm_mm, ...) may take."""
    _, unit, (lo, hi), _ = _MEASURES[key]
    return lo, hi, unit


def make_subject(name: str, tbw_kg: float, upper_arm_mm: float, forearm_mm: float,
                 com_upper_mm: float, com_forearm_mm: float) -> Subject:
    """A validated Subject from boundary units (kg, mm); a non-physical input raises ExoOptError.

    Messages name the quantity and its unit (e.g. "total body weight -80 kg"), not a command-line option.
    """
    values = {"tbw_kg": tbw_kg, "upper_arm_mm": upper_arm_mm, "forearm_mm": forearm_mm,
              "com_upper_mm": com_upper_mm, "com_forearm_mm": com_forearm_mm}
    for key, v in values.items():
        what, unit, (lo, hi), hint = _MEASURES[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)) or float(v) <= 0:
            raise ExoOptError(f"subject {name!r}: {what} {v!r} {unit} is not physical; give a positive number of {unit}")
        if not lo <= float(v) <= hi:
            raise ExoOptError(f"subject {name!r}: {what} {v:g} {unit} is outside {lo:g}-{hi:g} {unit}; give {hint} "
                              f"in {unit}")
    if com_upper_mm >= upper_arm_mm:
        raise ExoOptError(f"subject {name!r}: shoulder to upper-arm centre of mass {com_upper_mm:g} mm must be shorter "
                          f"than the upper-arm length {upper_arm_mm:g} mm")
    if com_forearm_mm >= forearm_mm:
        raise ExoOptError(f"subject {name!r}: elbow to forearm centre of mass {com_forearm_mm:g} mm must be shorter "
                          f"than the forearm length {forearm_mm:g} mm")
    return Subject(name, float(tbw_kg), upper_arm_mm / 1000, forearm_mm / 1000, com_upper_mm / 1000, com_forearm_mm / 1000)


# Table 2 and Appendix A2, 000_c8f17a81b6bcec40.txt
_MEASURED = {
    "male": (82.0, 280.0, 352.0, 206.6, 172.0),
    "female": (59.0, 263.0, 309.0, 154.0, 152.0),
}

# mean CoM fraction of the two measured subjects (assumption for Table 11, see module docstring)
COM_UPPER_FRACTION = 0.5 * sum(v[3] / v[1] for v in _MEASURED.values())
COM_FOREARM_FRACTION = 0.5 * sum(v[4] / v[2] for v in _MEASURED.values())

# Table 11, 000_c8f17a81b6bcec40.txt: (TBW kg, upper arm mm, forearm mm)
_TABLE_11 = {"small": (44.3, 224.0, 267.0), "mid": (62.1, 255.0, 317.0), "large": (79.9, 286.0, 368.0)}

SUBJECTS: dict[str, Subject] = {
    **{k: make_subject(k, *v) for k, v in _MEASURED.items()},
    **{k: make_subject(k, tbw, ua, fa, COM_UPPER_FRACTION * ua, COM_FOREARM_FRACTION * fa)
       for k, (tbw, ua, fa) in _TABLE_11.items()},
}

MEASURED_SUBJECTS = ("male", "female")  # Table 2
DESIGN_POPULATION = ("small", "mid", "large")  # Table 11


def subject(name: str) -> Subject:
    """A named subject, or an error listing the names."""
    try:
        return SUBJECTS[name]
    except KeyError:
        raise ExoOptError(f"unknown subject {name!r}; named subjects: {', '.join(SUBJECTS)}") from None


# ---------------------------------------------------------------- Clauser CoM regressions

def clauser_com_upper_arm_m(humerus_radiale_length_cm: float, upper_arm_circumference_cm: float,
                            elbow_breadth_cm: float, acromion_to_shoulder_pivot_cm: float = 3.8) -> float:
    """Shoulder pivot -> upper-arm centre of mass (m), eq. (A2.1) of 000_c8f17a81b6bcec40.txt (Clauser 1969).

    The regression's inputs and constant are in cm; Delta*_S = 3.8 cm is the acromion -> shoulder
    pivot distance the thesis takes from its reference [23]. Standard error 0.72 cm + 0.2 cm.
    """
    r_cm = (0.329 * humerus_radiale_length_cm - 0.25 * upper_arm_circumference_cm + 2.827 * elbow_breadth_cm
            - 6.168 + acromion_to_shoulder_pivot_cm)
    return r_cm / 100.0


def clauser_com_forearm_m(wrist_breadth_cm: float, radiale_stylion_length_cm: float,
                          forearm_circumference_cm: float) -> float:
    """Elbow -> forearm centre of mass (m), eq. (A2.2) of 000_c8f17a81b6bcec40.txt (Clauser 1969; SE 0.46 cm)."""
    return (1.617 * wrist_breadth_cm - 0.585 * radiale_stylion_length_cm - 0.331 * forearm_circumference_cm
            + 0.510) / 100.0


# ---------------------------------------------------------------- percentile people

@dataclass(frozen=True)
class Person:
    """A whole person for population studies: stature (m) and body mass (kg), with where they come from."""

    name: str
    sex: str  # "female" | "male"
    percentile: int  # 5, 50, 95
    stature_m: float
    body_mass_kg: float
    source: str

    def as_dict(self) -> dict:
        return {"name": self.name, "sex": self.sex, "percentile": self.percentile,
                "stature_m": self.stature_m, "body_mass_kg": self.body_mass_kg, "source": self.source}


PERCENTILE_SOURCE = ("Fryar CD, Gu Q, Afful J, Carroll MD, Ogden CL. Anthropometric reference data for children and "
                     "adults: United States, August 2021-August 2023. Vital Health Stat 3(50), NCHS, June 2025, "
                     "Table 3 (weight) and Table 7 (standing height), adults aged 20 and older")

# (sex, percentile) -> (standing height cm, weight kg): Tables 7 and 3 of PERCENTILE_SOURCE, row "20 and older"
_PERCENTILES = {
    ("female", 5): (149.6, 50.7), ("female", 50): (161.2, 73.5), ("female", 95): (172.5, 119.2),
    ("male", 5): (162.2, 60.9), ("male", 50): (175.2, 86.6), ("male", 95): (187.2, 131.8),
}

PEOPLE: dict[str, Person] = {
    f"{sex}_p{p:02d}": Person(f"{sex}_p{p:02d}", sex, p, round(h_cm / 100.0, 4), m_kg, PERCENTILE_SOURCE)
    for (sex, p), (h_cm, m_kg) in _PERCENTILES.items()
}
POPULATION_5_TO_95 = tuple(PEOPLE)  # female 5th ... male 95th


def person(name: str) -> Person:
    """A named percentile person (female_p05 ... male_p95), or an error listing the names."""
    try:
        return PEOPLE[name]
    except KeyError:
        raise ExoOptError(f"unknown person {name!r}; percentile people: {', '.join(PEOPLE)}") from None


def arm_subject(p: Person, name: str | None = None) -> Subject:
    """The right arm of a person for the spring model of 000_c8f17a81b6bcec40.txt (masses by Clauser).

    Lengths from the stature by Winter's fractions (Table 4.1): r_SE = 0.186 H (shoulder to elbow),
    r_EH = (0.146 + 0.506 x 0.108) H (elbow to the middle of the palm: the forearm plus the hand's
    centre of mass, which Winter places at 0.506 of the hand from the wrist); centres of mass at
    Winter's fractions from the proximal joint (upper arm 0.436 r_SE, forearm 0.430 of the
    elbow-wrist length). Segment masses from the body mass by the Clauser regressions (47)-(48).
    """
    H = p.stature_m
    upper = WINTER_LENGTH_FRACTION["upper_arm"] * H
    elbow_wrist = WINTER_LENGTH_FRACTION["forearm"] * H
    palm = elbow_wrist + WINTER_COM_FRACTION["hand"] * WINTER_LENGTH_FRACTION["hand"] * H
    return make_subject(name or p.name, p.body_mass_kg, 1000 * upper, 1000 * palm,
                        1000 * WINTER_COM_FRACTION["upper_arm"] * upper,
                        1000 * WINTER_COM_FRACTION["forearm"] * elbow_wrist)


def any_subject(name: str) -> Subject:
    """A thesis subject (male, female, small, mid, large) or a percentile person's arm (female_p05 ...)."""
    if name in SUBJECTS:
        return SUBJECTS[name]
    if name in PEOPLE:
        return arm_subject(PEOPLE[name])
    raise ExoOptError(f"unknown subject {name!r}; named subjects: {', '.join(SUBJECTS)}; percentile people: "
                      f"{', '.join(PEOPLE)}")
