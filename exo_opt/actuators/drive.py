"""A drive = motor + gearhead at its reduction N: output torque / speed limits, mass, inertia.

Model (seed 001_ab6dbec3f0a6a0d3.txt, Sect. 2.7 sizes maxon motor + planetary gearhead kits by
hand; the formulas below are the standard DC-motor / datasheet ones, not from the seed). Motor
side, at the supply voltage V (default: the motor's nominal voltage), torque constant k_t,
back-EMF constant k_e (= k_t when not given), terminal resistance R (25 °C), no-load current I_0:

- no-load speed            ω0(V) = ω0_nom + (V − V_nom)/k_e          (the line shifts with V)
- speed–torque line        ω ≤ ω0(V) − g·τ_m, gradient g = datasheet value, else ω0_nom/τ_stall
                           (the line through the datasheet's no-load speed and stall torque), else R/(k_t·k_e);
                           its torque intercept τ_L = ω0(V)/g ("stall torque" of the line)
- continuous torque        τ_c = datasheet nominal torque, else k_t·(I_nom − I_0) (MGDB's
                           "maximum rms current"), else k_t·(I_th − I_0) with I_th the current that
                           heats the winding to T_max at 25 °C ambient (`thermal_current`)
- peak torque              τ_p = min(k_t·(I_peak − I_0), motor max intermittent torque, τ_L),
                           I_peak = `peak_current_A`, else `peak_current_multiple` × the continuous
                           current (I_nom, or τ_n/k_t + I_0, or I_th)
At the output (gearhead efficiency η, in the motoring direction):
- continuous output torque = min(τ_c·N·η, gearhead max continuous torque)
- peak output torque       = min(τ_p·N·η, gearhead max intermittent torque)
- output speed limit       = min(ω0(V), motor max intermittent speed, gearhead max intermittent input
                           speed (else its max continuous input speed, the tighter))/N, against the peak |q̇|
- continuous speed limit   = min(motor max continuous speed, gearhead max continuous input speed)/N,
                           against the RMS of |q̇| over a motion (select.py states why RMS)
- reflected inertia        = (J_rotor + J_gearhead)·N²  (gearhead inertia at its input, if known)
- mass                     = motor mass + gearhead mass

Assumptions (`DriveAssumptions`, reported in every result; ratings MGDB does not hold)
- Maximum winding temperature: the catalog's value where given, else a default per motor type,
  `DEFAULT_MAX_WINDING_C`: BLDC 125 °C, DC 100 °C. Evidence: with this module's thermal model the
  rated currents MGDB lists imply a median winding temperature (25 °C ambient) of 125 °C for
  Maxon's 338 BLDC motors, 99 °C for its 302 DC motors, 139 / 101 °C for Faulhaber's BLDC / DC
  (data/README.md). `max_winding_C` overrides it for every motor.
- Peak current: the drive electronics' limit `peak_current_A`, else `peak_current_multiple` ×
  the motor's continuous current, default 2 (a servo amplifier typically allows 2–3× its
  continuous current for seconds; 2 is the cautious end).
- Efficiency: η divides the output torque in the motoring direction (τ·q̇ ≥ 0). When the load
  back-drives the motor (τ·q̇ < 0) the true motor torque is τ·η_b/N for the gearhead's unknown
  back-driving efficiency η_b ≤ 1; we keep τ/(N·η), an upper bound for any η_b, so a drive
  accepted here holds the load in both directions (cost: up to 1/η² oversizing of a braking peak).
- Friction: the no-load current I_0 is the motor's friction; where it is unknown it is neglected
  (noted per drive). Iron losses are not modelled.
- A gearhead's max input speed is applied where the catalog gives it; MGDB gives none, so the
  output speed limit is then the motor's alone, and the drive lists "gearhead input speed" among
  its unchecked limits (`Drive.unchecked()`, `DriveArrays.gear_speed_known`); likewise a motor
  row without a maximum intermittent or continuous speed (neither given nor "not specified").
  These gaps do not make a drive unselectable in strict mode: no MGDB gearhead has the column, so
  counting it would exclude the whole packaged catalog; they are reported with every drive.

Missing data: `CHECK_RULES` says which fields each check needs (with alternatives). A check
without them is "unknown" for that drive: `Drive.missing()` names the fields; `DriveArrays`
holds an OPTIMISTIC bound (a missing cap ignored, a missing efficiency taken as 1) plus a
`known` mask. `drive_arrays(catalog)` EXCLUDES drives whose mass, peak or continuous rating is
unknown (counted in `DriveArrays.excluded`), so catalog-scale sizing never passes an unknown
rating; an explicit list of drives (e.g. the paper's kits) is kept whole.

Designer constraints (`DriveConstraints`: max ratio, max reflected inertia J·N², max diameter) are
filters applied per joint by select.evaluate; a drive whose diameter, rotor inertia or gearhead
inertia is unknown does not pass a constraint on it (with an unknown gearhead inertia J·N² would
only be a lower bound, and a cap the output reports must hold).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Mapping

import numpy as np

from ..errors import ExoOptError, InputError
from ..quantities import Quantity
from .catalog import NO_CAP_WHEN_UNSPECIFIED, Catalog, Gearhead, Motor

COPPER_ALPHA = 0.0039  # 1/K, copper resistance temperature coefficient (0.39 %/K)
REFERENCE_TEMPERATURE_C = 25.0  # datasheet terminal resistance temperature and rated ambient
DEFAULT_MAX_WINDING_C: dict[str, float] = {"BLDC": 125.0, "DC": 100.0}
DEFAULT_MAX_WINDING_UNKNOWN_TYPE_C = 100.0  # the lower of the two when the type is unknown
DEFAULT_PEAK_CURRENT_MULTIPLE = 2.0
# the ambient range, the drive options and their ranges: declared once in exo_opt.sizing_quantities
from ..sizing_quantities import AMBIENT, AMBIENT_RANGE_C, ASSUMPTIONS, CONSTRAINTS, MAX_PLAUSIBLE_WINDING_C  # noqa: E402,F401
_BY_NAME = {q.name: q for q in ASSUMPTIONS + CONSTRAINTS}


def check_winding_above_ambient(max_winding_C: float | None, ambient_C: float) -> None:
    """Refuse a maximum winding temperature at or below the ambient: no winding could be cooled."""
    if max_winding_C is not None and max_winding_C <= ambient_C:
        raise InputError(f"max_winding_C = {max_winding_C:g} °C: give a maximum winding temperature above the ambient "
                         f"temperature (ambient_C = {ambient_C:g} °C): no winding could be cooled", "max_winding_C", "ambient_C")


@dataclass(frozen=True)
class DriveAssumptions:
    """Ratings the catalog may not hold, stated once and reported with every result (module docstring)."""

    max_winding_C: float | None = None  # °C; None: catalog value, else DEFAULT_MAX_WINDING_C by motor type
    peak_current_A: float | None = None  # A, the drive electronics' peak; None: multiple × continuous current
    peak_current_multiple: float = DEFAULT_PEAK_CURRENT_MULTIPLE
    supply_V: float | None = None  # V; None: each motor's nominal voltage

    def __post_init__(self):
        for q in ASSUMPTIONS:
            if getattr(self, q.name) is not None:
                object.__setattr__(self, q.name, q.check(getattr(self, q.name)))

    def describe(self) -> tuple[str, ...]:
        """One sentence per assumption, for reports and JSON."""
        tw = (f"maximum winding temperature {self.max_winding_C:g} °C for every motor" if self.max_winding_C is not None
              else "maximum winding temperature: the catalog's value, else "
              + ", ".join(f"{k} {v:g} °C" for k, v in DEFAULT_MAX_WINDING_C.items())
              + f" (unknown type {DEFAULT_MAX_WINDING_UNKNOWN_TYPE_C:g} °C)")
        ip = (f"peak current {self.peak_current_A:g} A (drive electronics)" if self.peak_current_A is not None
              else f"peak current {self.peak_current_multiple:g} × the motor's continuous current")
        v = f"supply {self.supply_V:g} V" if self.supply_V is not None else "supply: each motor's nominal voltage"
        return (tw, ip, v, "gearhead efficiency in the motoring direction, also applied when back-driven (conservative)",
                "no-load current as friction where known; iron losses neglected")

    def as_dict(self) -> dict:
        return {"max_winding_C": self.max_winding_C, "peak_current_A": self.peak_current_A,
                "peak_current_multiple": self.peak_current_multiple, "supply_V": self.supply_V,
                "default_max_winding_C": dict(DEFAULT_MAX_WINDING_C), "statements": list(self.describe())}


DEFAULT_ASSUMPTIONS = DriveAssumptions()


@dataclass(frozen=True)
class DriveConstraints:
    """A designer's filters on the drives of a joint (None = no limit); SI except the diameter in mm."""

    max_ratio: float | None = None
    max_reflected_inertia_kg_m2: float | None = None  # J·N² at the output (backdrivability, patient safety)
    max_diameter_mm: float | None = None  # largest of motor and gearhead diameter, where the catalog has it
    max_backdrive_torque_Nm: float | None = None  # output torque that starts back-driving (requirements.py)
    backdrivable: bool = False  # True: the gearhead's reverse efficiency 2 − 1/η must be > 0

    def __post_init__(self):
        from .requirements import BY_NAME as REQUIREMENT

        for q in (*CONSTRAINTS, REQUIREMENT["max_backdrive_torque_Nm"], REQUIREMENT["backdrivable"]):
            if getattr(self, q.name) is not None:
                object.__setattr__(self, q.name, q.check(getattr(self, q.name)))

    def is_empty(self) -> bool:
        return (self.max_ratio is None and self.max_reflected_inertia_kg_m2 is None and self.max_diameter_mm is None
                and self.max_backdrive_torque_Nm is None and not self.backdrivable)

    def as_dict(self) -> dict:
        return {"max_ratio": self.max_ratio, "max_reflected_inertia_kg_m2": self.max_reflected_inertia_kg_m2,
                "max_diameter_mm": self.max_diameter_mm, "max_backdrive_torque_Nm": self.max_backdrive_torque_Nm,
                "backdrivable": self.backdrivable or None}


def constraint_mask(drives: "DriveArrays", c: DriveConstraints | None) -> tuple[np.ndarray, dict[str, int]]:
    """(allowed (C,) bool, {reason: drives excluded}) for one joint's constraints."""
    ok = np.ones(len(drives), bool)
    why: dict[str, int] = {}
    if c is None or c.is_empty():
        return ok, why

    def apply(name, mask):
        nonlocal ok
        n = int((ok & ~mask).sum())
        if n:
            why[name] = n
        ok &= mask

    if c.max_ratio is not None:
        apply(f"ratio > {c.max_ratio:g}", drives.ratio <= c.max_ratio * (1 + 1e-12))
    if c.max_reflected_inertia_kg_m2 is not None:
        known = drives.known["reflected_inertia"]
        apply("rotor inertia unknown", known)
        apply("gearhead inertia unknown", drives.gear_inertia_known)
        apply(f"reflected inertia > {c.max_reflected_inertia_kg_m2:g} kg·m²",
              drives.reflected_inertia <= c.max_reflected_inertia_kg_m2 * (1 + 1e-12))
    if c.backdrivable or c.max_backdrive_torque_Nm is not None:
        apply("gearhead efficiency unknown", ~np.isnan(drives.efficiency))
        apply("not back-drivable (2 − 1/η ≤ 0)", drives.reverse_efficiency > 0)
    if c.max_backdrive_torque_Nm is not None:
        apply("motor friction unknown", ~np.isnan(drives.backdrive_torque))
        with np.errstate(invalid="ignore"):
            apply(f"back-drive torque > {c.max_backdrive_torque_Nm:g} N·m",
                  drives.backdrive_torque <= c.max_backdrive_torque_Nm * (1 + 1e-12))
    if c.max_diameter_mm is not None:
        apply("diameter unknown", ~np.isnan(drives.diameter))
        with np.errstate(invalid="ignore"):
            apply(f"diameter > {c.max_diameter_mm:g} mm", drives.diameter <= c.max_diameter_mm * 1e-3 * (1 + 1e-12))
    return ok, why


# ---------------------------------------------------------------- which fields each check needs
# check -> groups; a group is satisfied by ANY of its alternatives; an alternative needs ALL its fields
_THERMAL = ("motor.terminal_resistance", "motor.thermal_resistance_winding_housing",
            "motor.thermal_resistance_housing_ambient")
_CONT_CURRENT = (("motor.nominal_current",), ("motor.nominal_torque", "motor.torque_constant"), _THERMAL)
_LINE_TORQUE = (("motor.speed_torque_gradient",), ("motor.stall_torque",),
                ("motor.terminal_resistance", "motor.torque_constant"))
CHECK_RULES: dict[str, tuple[tuple[tuple[str, ...], ...], ...]] = {
    "peak_torque": ((("motor.torque_constant",),), _CONT_CURRENT, (("gearhead.efficiency",),),
                    (("gearhead.max_intermittent_torque",),)),
    "rms_torque": ((("motor.nominal_torque",), ("motor.nominal_current", "motor.torque_constant"),
                    ("motor.torque_constant",) + _THERMAL), (("gearhead.efficiency",),),
                   (("gearhead.max_continuous_torque",),)),
    "speed_torque_line": ((("motor.no_load_speed",),), _LINE_TORQUE, (("gearhead.efficiency",),)),
    "peak_speed": ((("motor.no_load_speed",),),),
    "thermal": ((("motor.torque_constant",),), (_THERMAL,), (("gearhead.efficiency",),)),
    "reflected_inertia": ((("motor.rotor_inertia",),),),
    "mass": ((("motor.mass",),), (("gearhead.mass",),)),
}
# with a supply voltage other than nominal, the line and speed also need V_nom and a back-EMF constant
_SUPPLY_GROUPS = ((("motor.nominal_voltage",),),
                  (("motor.back_emf_constant",), ("motor.speed_constant",), ("motor.torque_constant",)))
CHECKS: tuple[str, ...] = tuple(CHECK_RULES)
RATINGS_REQUIRED = ("mass", "peak_torque", "rms_torque")  # a catalog drive without them is excluded


def _rules(check: str, assumptions: DriveAssumptions):
    groups = CHECK_RULES[check]
    if check == "peak_torque" and assumptions.peak_current_A is not None:
        groups = tuple(g for g in groups if g is not _CONT_CURRENT)
    if check in ("speed_torque_line", "peak_speed") and assumptions.supply_V is not None:
        groups = groups + _SUPPLY_GROUPS
    return groups


def _present(part, name: str, kind: str) -> bool:
    return getattr(part, name) is not None or (name in part.not_specified and name in NO_CAP_WHEN_UNSPECIFIED[kind])


# ---------------------------------------------------------------- the formulas, once (floats or arrays)
def thermal_current(resistance, thermal_resistance, max_winding_C, ambient_C):
    """RMS current [A] that heats the winding exactly to T_max in steady state (copper R rising with T).

    T_w − T_a = I²·R25·(1 + α(T_w − 25 °C))·R_th  =>  I² = ΔT/((1 + α(T_a − 25) + α·ΔT)·R25·R_th),
    ΔT = T_max − T_a (0 current when ΔT ≤ 0).
    """
    alpha = COPPER_ALPHA
    k0 = 1.0 + alpha * (np.asarray(ambient_C, float) - REFERENCE_TEMPERATURE_C)
    head = np.maximum(np.asarray(max_winding_C, float) - ambient_C, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(head / ((k0 + alpha * head) * np.asarray(resistance, float) * thermal_resistance))


def output_torque_limit(motor_torque, ratio, efficiency, gear_limit):
    """min(motor torque·N·η, gearhead limit), ignoring a missing term (NaN); NaN if both missing."""
    return np.fmin(np.asarray(motor_torque, float) * ratio * _opt(np.asarray(efficiency, float), 1.0), gear_limit)


def output_speed_limit(no_load_speed, max_input_speed, ratio):
    """min(ω0, gearhead max input speed)/N, ignoring a missing term; NaN if both missing."""
    return np.fmin(no_load_speed, max_input_speed) / ratio


def reverse_efficiency(efficiency):
    """The gearhead's back-driving efficiency 2 − 1/η (requirements.py); NaN where η is unknown."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.0 - 1.0 / np.asarray(efficiency, float)


def backdrive_torque(friction_torque, ratio, efficiency):
    """Output torque that starts back-driving: τ_f·N/(2 − 1/η); inf where 2 − 1/η ≤ 0; NaN where unknown."""
    eb = reverse_efficiency(efficiency)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.asarray(friction_torque, float) * np.asarray(ratio, float) / eb
    return np.where(eb > 0, out, np.where(np.isnan(eb), np.nan, np.inf))


def reflected_inertia(rotor_inertia, gear_inertia, ratio):
    """(J_rotor + J_gear)·N² at the output; a missing gearhead inertia counts as 0."""
    return (np.asarray(rotor_inertia, float) + _opt(np.asarray(gear_inertia, float), 0.0)) * np.asarray(ratio, float) ** 2


def _opt(x, fill):
    """Optimistic stand-in for a missing (NaN) value."""
    return np.where(np.isnan(x), fill, x)


_MOTOR_COLS = ("torque_constant", "back_emf_constant", "speed_constant", "terminal_resistance", "no_load_current",
               "nominal_voltage", "no_load_speed", "speed_torque_gradient", "stall_torque", "nominal_torque",
               "nominal_current", "thermal_resistance_winding_housing", "thermal_resistance_housing_ambient",
               "max_winding_temperature", "max_intermittent_torque", "max_intermittent_speed", "rotor_inertia",
               "mass", "diameter", "nominal_speed", "max_continuous_speed", "friction_torque", "viscous_friction")
_GEAR_COLS = ("ratio", "efficiency", "max_intermittent_torque", "max_continuous_torque", "max_input_speed",
              "max_intermittent_input_speed", "inertia", "mass", "diameter")


def _columns(rows, names, kind) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """{field: float array (NaN unknown, inf for a no-cap 'not specified')}, {field: present mask}."""
    no_cap = NO_CAP_WHEN_UNSPECIFIED[kind]
    vals, present = {}, {}
    for name in names:
        v = np.array([np.nan if (x := getattr(r, name)) is None else x for r in rows], float)
        if name in no_cap:
            unspec = np.array([name in r.not_specified for r in rows], bool)
            v[unspec] = np.inf
        vals[name] = v
        present[name] = ~np.isnan(v)
    return vals, present


def _motor_model(m: dict[str, np.ndarray], mtype: np.ndarray, a: DriveAssumptions) -> dict[str, np.ndarray]:
    """Per-motor derived ratings (module docstring), optimistic where data is missing (NaN -> bound)."""
    kt = m["torque_constant"]
    ke = np.where(~np.isnan(m["back_emf_constant"]), m["back_emf_constant"],
                  np.where(~np.isnan(m["speed_constant"]), 1.0 / m["speed_constant"], kt))
    i0 = _opt(m["no_load_current"], 0.0)
    v_nom = m["nominal_voltage"]
    with np.errstate(invalid="ignore", divide="ignore"):
        if a.supply_V is None:
            w0 = m["no_load_speed"].copy()
        else:
            w0 = m["no_load_speed"] + (a.supply_V - v_nom) / ke
            # where the shift cannot be computed, the nominal line is the (flagged unknown) bound
            w0 = np.where(np.isnan(w0), m["no_load_speed"], w0)
        w0 = np.maximum(w0, 0.0)  # below the voltage that turns the motor: no line at all (every demand fails)
        # the line's gradient dω/dτ: datasheet value, else through (0, ω0) and the stall torque, else R/(k_t·k_e);
        # a supply voltage shifts the line parallel to itself
        grad = np.where(~np.isnan(m["speed_torque_gradient"]), m["speed_torque_gradient"],
                        np.where(~np.isnan(m["stall_torque"]), m["no_load_speed"] / m["stall_torque"],
                                 m["terminal_resistance"] / (kt * ke)))
        line_torque = w0 / grad
        t_max = np.array([DEFAULT_MAX_WINDING_C.get(t, DEFAULT_MAX_WINDING_UNKNOWN_TYPE_C) for t in mtype], float)
        t_max = np.where(np.isnan(m["max_winding_temperature"]), t_max, m["max_winding_temperature"])
        if a.max_winding_C is not None:
            t_max = np.full(len(kt), float(a.max_winding_C))
        rth = m["thermal_resistance_winding_housing"] + m["thermal_resistance_housing_ambient"]
        i_th25 = thermal_current(m["terminal_resistance"], rth, t_max, REFERENCE_TEMPERATURE_C)
        cont_current = np.where(~np.isnan(m["nominal_current"]), m["nominal_current"],
                                np.where(~np.isnan(m["nominal_torque"]), m["nominal_torque"] / kt + i0, i_th25))
        cont_torque = np.where(~np.isnan(m["nominal_torque"]), m["nominal_torque"],
                               np.where(~np.isnan(m["nominal_current"]), kt * (m["nominal_current"] - i0),
                                        kt * (i_th25 - i0)))
        cont_torque = np.maximum(cont_torque, 0.0)  # NaN stays NaN
        i_peak = (np.full(len(kt), float(a.peak_current_A)) if a.peak_current_A is not None
                  else a.peak_current_multiple * cont_current)
        peak = np.fmin(np.fmin(np.maximum(kt * (i_peak - i0), 0.0), m["max_intermittent_torque"]), line_torque)
    return {"w0": w0, "line_torque": line_torque, "t_max": t_max, "rth": rth, "cont_torque": cont_torque,
            "peak_torque": peak, "i0": i0, "kt": kt}


@dataclass(frozen=True)
class Drive:
    """A motor paired with a gearhead; all quantities at the gearhead output, SI units."""

    motor: Motor
    gearhead: Gearhead
    assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS

    def __post_init__(self):
        if self.gearhead.ratio is None:
            raise ExoOptError(f"{self.gearhead.row}: gearhead has no ratio; it cannot form a drive")

    @property
    def id(self) -> str:
        return f"{self.motor.id}+{self.gearhead.id}"

    @property
    def ratio(self) -> float:
        return float(self.gearhead.ratio)

    @property
    def efficiency(self) -> float | None:
        return self.gearhead.efficiency

    def missing(self) -> dict[str, tuple[str, ...]]:
        """check -> the fields it needs that the catalog does not give ('motor.mass', ...)."""
        return dict(self._missing)

    @cached_property
    def _missing(self) -> dict[str, tuple[str, ...]]:
        out = {}
        for check in CHECKS:
            miss: list[str] = []
            for group in _rules(check, self.assumptions):
                gaps = [tuple(f for f in alt if not self._has(f)) for alt in group]
                if all(gaps):
                    miss += [f for f in min(gaps, key=len) if f not in miss]
            if miss:
                out[check] = tuple(miss)
        return out

    def _has(self, qualified: str) -> bool:
        kind, name = qualified.split(".")
        return _present(self.motor if kind == "motor" else self.gearhead, name, kind)

    def unchecked(self) -> dict[str, tuple[str, ...]]:
        """Datasheet limits this drive cannot be checked against for lack of data, that do not block strict
        selection (module docstring: MGDB has no gearhead input-speed column): limit -> missing fields."""
        g, m = self.gearhead, self.motor
        out = {}
        for name, part, fld in (("motor_intermittent_speed", m, "max_intermittent_speed"),
                                ("motor_continuous_speed", m, "max_continuous_speed")):
            if getattr(part, fld) is None and fld not in part.not_specified:
                out[name] = (f"motor.{fld}",)
        if g.max_input_speed is None and "max_input_speed" not in g.not_specified and g.max_intermittent_input_speed is None:
            out["gearhead_input_speed"] = ("gearhead.max_input_speed",)
        return out

    def notes(self) -> tuple[str, ...]:
        """Simplifications that are not failed checks (unknown gearhead inertia, speed cap, friction, T_max)."""
        out = []
        if self.gearhead.inertia is None:
            out.append("gearhead inertia unknown: not included in the reflected inertia")
        if self.gearhead.max_input_speed is None and "max_input_speed" not in self.gearhead.not_specified:
            out.append("gearhead max input speed unknown: output speed limited by the motor only")
        if self.motor.no_load_current is None:
            out.append("no-load current unknown: motor friction neglected")
        if self.assumptions.max_winding_C is not None:
            out.append(f"max winding temperature {self.assumptions.max_winding_C:g} °C (given)")
        elif self.motor.max_winding_temperature is None:
            t = DEFAULT_MAX_WINDING_C.get(self.motor.type, DEFAULT_MAX_WINDING_UNKNOWN_TYPE_C)
            out.append(f"max winding temperature {t:g} °C assumed (default for {self.motor.type or 'unknown type'})")
        return tuple(out)

    @cached_property
    def _arrays(self) -> "DriveArrays":
        return drive_arrays([self], assumptions=self.assumptions, exclude_unknown=False)

    def _value(self, name: str, check: str) -> float | None:
        if check in self.missing():
            return None
        return float(getattr(self._arrays, name)[0])

    @property
    def continuous_torque(self) -> float | None:
        """Max continuous output torque [N·m] (rated; the thermal limit at an ambient is select's); None if unknown."""
        return self._value("continuous_torque", "rms_torque")

    @property
    def peak_torque(self) -> float | None:
        """Max intermittent output torque [N·m]; None if a needed field is missing."""
        return self._value("peak_torque", "peak_torque")

    @property
    def speed_limit(self) -> float | None:
        """Max output speed [rad/s]; None if a needed field is missing."""
        return self._value("speed_limit", "peak_speed")

    @property
    def nominal_output_speed(self) -> float | None:
        """Motor nominal speed / N [rad/s] (reported, not a limit)."""
        return None if self.motor.nominal_speed is None else self.motor.nominal_speed / self.ratio

    @property
    def speed_torque_line(self) -> tuple[float, float] | None:
        """(no-load output speed ω0(V)/N [rad/s], the line's output torque intercept τ_L·N·η [N·m])."""
        if "speed_torque_line" in self.missing():
            return None
        return float(self._arrays.no_load_speed_out[0]), float(self._arrays.stall_torque_out[0])

    def speed_at(self, torque: float | np.ndarray) -> float | np.ndarray | None:
        """Output speed on the speed–torque line at output torque |τ| (≤ 0 beyond the intercept)."""
        line = self.speed_torque_line
        if line is None:
            return None
        w0, ts = line
        return w0 * (1.0 - np.abs(torque) / ts)

    @property
    def mass(self) -> float | None:
        """Motor + gearhead mass [kg]; None if either is missing."""
        return self._value("mass", "mass")

    @property
    def reflected_inertia(self) -> float | None:
        """(J_rotor + J_gear)·N² [kg·m²] at the output; None if the rotor inertia is missing."""
        return self._value("reflected_inertia", "reflected_inertia")

    @property
    def diameter(self) -> float | None:
        """Largest of motor and gearhead diameter [m]; None unless the catalog gives both."""
        d = float(self._arrays.diameter[0])
        return None if math.isnan(d) else d


class DriveList(Sequence):
    """The drives of a DriveArrays, built on demand from (motor, gearhead) indices (85k objects cost seconds)."""

    def __init__(self, motors, gearheads, motor_index, gear_index, assumptions: DriveAssumptions, _built=None):
        self.motors, self.gearheads = motors, gearheads
        self.motor_index, self.gear_index = np.asarray(motor_index), np.asarray(gear_index)
        self.assumptions = assumptions
        # (motor, gearhead) -> its Drive, shared with every slice and take of this list: a Drive is immutable and
        # its missing-data facts are cached on it, so a drive met again (sizing's ~20,000 selections) is not rebuilt
        self._built = {} if _built is None else _built

    def __getstate__(self):  # the built drives are a cache: not sent to worker processes
        return {**self.__dict__, "_built": {}}

    def __len__(self) -> int:
        return len(self.motor_index)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return DriveList(self.motors, self.gearheads, self.motor_index[i], self.gear_index[i], self.assumptions,
                             self._built)
        key = (int(self.motor_index[i]), int(self.gear_index[i]))
        d = self._built.get(key)
        if d is None:
            if len(self._built) >= 100_000:
                self._built.clear()
            d = self._built[key] = Drive(self.motors[key[0]], self.gearheads[key[1]], self.assumptions)
        return d

    def take(self, index) -> "DriveList":
        idx = np.asarray(index).ravel()
        return DriveList(self.motors, self.gearheads, self.motor_index[idx], self.gear_index[idx], self.assumptions,
                         self._built)

    @cached_property
    def ids(self) -> tuple[str, ...]:
        m = [x.id for x in self.motors]
        g = [x.id for x in self.gearheads]
        return tuple(f"{m[i]}+{g[j]}" for i, j in zip(self.motor_index.tolist(), self.gear_index.tolist()))


def drives_from_catalog(catalog: Catalog, pairing: str = "mounts",
                        assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS) -> DriveList:
    """All motor × gearhead drives of a catalog (see Catalog.pairs for the pairing rule)."""
    mi, gi = catalog.pairs(pairing)
    if not len(mi):
        raise ExoOptError(
            f"catalog {catalog.path}: no motor/gearhead pair can be formed "
            f"({len(catalog.motors)} motors, {sum(g.ratio is not None for g in catalog.gearheads)} gearheads "
            f"with a ratio, pairing={pairing!r})"
        )
    return DriveList(catalog.motors, catalog.gearheads, mi, gi, assumptions)


def unusable_parts(catalog: Catalog, pairing: str = "mounts") -> dict[str, str]:
    """Parts that form no drive, with the reason (gearheads without a ratio, motors without a gearhead)."""
    out = {g.id: "gearhead ratio not found" for g in catalog.gearheads if g.ratio is None}
    mi, gi = catalog.pairs(pairing)
    used_m, used_g = set(mi.tolist()), set(gi.tolist())
    for i, m in enumerate(catalog.motors):
        if i not in used_m:
            out[m.id] = (f"no gearhead with a ratio in its mounts {list(m.mounts)}" if m.mounts
                         else "no compatible gearhead in the catalog")
    for j, g in enumerate(catalog.gearheads):
        if g.ratio is not None and j not in used_g:
            out[g.id] = "no motor in the catalog mounts it"
    return out


@dataclass(frozen=True)
class DriveArrays:
    """The drives' parameters as arrays of shape (C,), for vectorised selection; build once per catalog.

    Limits are optimistic bounds where data is missing (see module docstring) and `known[check]`
    says where the bound is the real value. Units: N·m, rad/s, kg, kg·m², Ω, K/W, °C, A, m.
    """

    drives: Sequence  # DriveList (or tuple) of Drive, built on access
    ratio: np.ndarray
    efficiency: np.ndarray  # NaN where missing
    mass: np.ndarray  # kg; NaN where motor or gearhead mass is missing
    continuous_torque: np.ndarray  # N·m output (rated); inf if nothing known
    peak_torque: np.ndarray  # N·m output; inf if nothing known
    speed_limit: np.ndarray  # rad/s output; inf if nothing known
    no_load_speed_out: np.ndarray  # ω0(V)/N, rad/s; inf if unknown
    stall_torque_out: np.ndarray  # speed–torque line intercept τ_L·N·η, N·m; inf if unknown
    reflected_inertia: np.ndarray  # kg·m²; 0 where rotor inertia is unknown
    current_per_torque: np.ndarray  # 1/(k_t·N·η), A per output N·m; 0 if unknown
    resistance: np.ndarray  # Ω at 25 °C; 0 if unknown
    thermal_resistance: np.ndarray  # R_th1 + R_th2, K/W; 0 if unknown
    max_winding_temperature: np.ndarray  # °C (catalog, default per type, or the assumption)
    known: Mapping[str, np.ndarray] = field(default_factory=dict)  # check -> bool (C,)
    no_load_current: np.ndarray | None = None  # A (0 where unknown: friction neglected)
    diameter: np.ndarray | None = None  # m, largest of motor and gearhead; NaN unknown
    gear_inertia_known: np.ndarray | None = None  # bool: the gearhead's inertia is in the catalog (else J·N² counts the rotor only)
    continuous_speed_limit: np.ndarray | None = None  # rad/s output, against the RMS |q̇|; inf: no cap known
    friction_torque: np.ndarray | None = None  # motor Coulomb friction, N·m (catalog, else k_t·I_0); NaN unknown
    backdrive_torque: np.ndarray | None = None  # N·m at the output to start back-driving; inf self-locking; NaN unknown
    gear_speed_known: np.ndarray | None = None  # bool: the gearhead's input speed limit is in the catalog
    assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS
    excluded: Mapping[str, int] = field(default_factory=dict)  # reason -> drives left out (unknown ratings)

    def __post_init__(self):
        n = len(self.ratio)
        if self.no_load_current is None:
            object.__setattr__(self, "no_load_current", np.zeros(n))
        if self.diameter is None:
            object.__setattr__(self, "diameter", np.full(n, np.nan))
        if self.gear_inertia_known is None:
            object.__setattr__(self, "gear_inertia_known", np.ones(n, bool))
        if self.continuous_speed_limit is None:
            object.__setattr__(self, "continuous_speed_limit", np.full(n, np.inf))
        if self.gear_speed_known is None:
            object.__setattr__(self, "gear_speed_known", np.ones(n, bool))
        for name in ("friction_torque", "backdrive_torque"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(n, np.nan))

    @property
    def reverse_efficiency(self) -> np.ndarray:
        return reverse_efficiency(self.efficiency)

    def __len__(self) -> int:
        return len(self.ratio)

    @cached_property
    def ids(self) -> tuple[str, ...]:
        if isinstance(self.drives, DriveList):
            return self.drives.ids
        return tuple(d.id for d in self.drives)

    @cached_property
    def n_unverified(self) -> np.ndarray:
        """How many checks (of CHECKS) lack data, per drive (C,) int."""
        return np.sum([~self.known[c] for c in CHECKS], axis=0) if self.known else np.zeros(len(self), np.int64)

    def subset(self, index: np.ndarray | Sequence[int]) -> "DriveArrays":
        idx = np.asarray(index).ravel()
        kw = {f: getattr(self, f)[idx] for f in _ARRAY_FIELDS}
        drives = self.drives.take(idx) if isinstance(self.drives, DriveList) else tuple(self.drives[i] for i in idx)
        return DriveArrays(drives=drives, known={k: v[idx] for k, v in self.known.items()},
                           assumptions=self.assumptions, excluded=dict(self.excluded), **kw)


_ARRAY_FIELDS = (
    "ratio", "efficiency", "mass", "continuous_torque", "peak_torque", "speed_limit",
    "no_load_speed_out", "stall_torque_out", "reflected_inertia", "current_per_torque",
    "resistance", "thermal_resistance", "max_winding_temperature", "no_load_current", "diameter",
    "gear_inertia_known", "continuous_speed_limit", "gear_speed_known", "friction_torque", "backdrive_torque",
)


def drive_arrays(drives: Iterable[Drive] | Catalog, pairing: str = "mounts",
                 assumptions: DriveAssumptions | None = None, exclude_unknown: bool | None = None) -> DriveArrays:
    """Stack drives (or every drive of a catalog) into DriveArrays under the given assumptions.

    exclude_unknown (default: True for a Catalog, False for an explicit list of drives) leaves out
    drives whose mass, peak or continuous rating is unknown; `DriveArrays.excluded` counts them.
    """
    assumptions = assumptions or DEFAULT_ASSUMPTIONS
    if isinstance(drives, Catalog):
        mi, gi = drives.pairs(pairing)
        motors, gears = drives.motors, drives.gearheads
        if exclude_unknown is None:
            exclude_unknown = True
        if not len(mi):
            drives_from_catalog(drives, pairing)  # raises the clear error
    else:
        drives = tuple(drives)
        if not drives:
            raise ExoOptError("no drives given: the catalog yields no motor/gearhead pair")
        mpos: dict[int, int] = {}
        gpos: dict[int, int] = {}
        motors_l, gears_l, mi_l, gi_l = [], [], [], []
        for d in drives:
            if id(d.motor) not in mpos:
                mpos[id(d.motor)] = len(motors_l)
                motors_l.append(d.motor)
            if id(d.gearhead) not in gpos:
                gpos[id(d.gearhead)] = len(gears_l)
                gears_l.append(d.gearhead)
            mi_l.append(mpos[id(d.motor)])
            gi_l.append(gpos[id(d.gearhead)])
        motors, gears = tuple(motors_l), tuple(gears_l)
        mi, gi = np.array(mi_l, np.int64), np.array(gi_l, np.int64)
        exclude_unknown = bool(exclude_unknown)
    mcol, mhas = _part_columns(motors, "motor")
    gcol, ghas = _part_columns(gears, "gearhead")
    mtype = np.array([m.type for m in motors], dtype=object)
    mm = _motor_model(mcol, mtype, assumptions)
    known = _known(mhas, ghas, mi, gi, assumptions)

    n = gcol["ratio"][gi]
    eta = gcol["efficiency"][gi]
    eta_opt = _opt(eta, 1.0)
    inf = np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        kt = mcol["torque_constant"][mi]
        arrays = dict(
            ratio=n,
            efficiency=eta,
            mass=mcol["mass"][mi] + gcol["mass"][gi],
            continuous_torque=_opt(output_torque_limit(mm["cont_torque"][mi], n, eta, gcol["max_continuous_torque"][gi]), inf),
            peak_torque=_opt(output_torque_limit(mm["peak_torque"][mi], n, eta, gcol["max_intermittent_torque"][gi]), inf),
            # the gearhead's intermittent input limit where given, else its continuous one (the tighter bound)
            speed_limit=_opt(np.fmin(np.fmin(mm["w0"][mi], mcol["max_intermittent_speed"][mi]),
                                     np.where(np.isnan(gcol["max_intermittent_input_speed"][gi]), gcol["max_input_speed"][gi],
                                              gcol["max_intermittent_input_speed"][gi])) / n, inf),
            continuous_speed_limit=_opt(np.fmin(mcol["max_continuous_speed"][mi], gcol["max_input_speed"][gi]) / n, inf),
            friction_torque=(tf := np.where(np.isnan(mcol["friction_torque"][mi]), kt * mcol["no_load_current"][mi],
                                            mcol["friction_torque"][mi])),
            backdrive_torque=backdrive_torque(tf, n, eta),
            gear_speed_known=~(np.isnan(gcol["max_input_speed"][gi]) & np.isnan(gcol["max_intermittent_input_speed"][gi])),
            no_load_speed_out=_opt(mm["w0"][mi] / n, inf),
            stall_torque_out=_opt(mm["line_torque"][mi] * n * eta_opt, inf),
            reflected_inertia=_opt(reflected_inertia(mcol["rotor_inertia"][mi], gcol["inertia"][gi], n), 0.0),
            current_per_torque=_opt(1.0 / (kt * n * eta_opt), 0.0),
            resistance=_opt(mcol["terminal_resistance"][mi], 0.0),
            thermal_resistance=_opt(mm["rth"][mi], 0.0),
            max_winding_temperature=mm["t_max"][mi],
            no_load_current=mm["i0"][mi],
            gear_inertia_known=~np.isnan(gcol["inertia"][gi]),
            diameter=np.maximum(np.where(np.isinf(mcol["diameter"]), 0.0, mcol["diameter"])[mi],
                                np.where(np.isinf(gcol["diameter"]), 0.0, gcol["diameter"])[gi]),
        )
    excluded: dict[str, int] = {}
    if exclude_unknown:
        keep = np.ones(len(mi), bool)
        for check in RATINGS_REQUIRED:
            bad = keep & ~known[check]
            if bad.any():
                excluded[f"{check.replace('_', ' ').replace('rms torque', 'continuous torque')} unknown"] = int(bad.sum())
            keep &= known[check]
        if not keep.all():
            idx = np.flatnonzero(keep)
            arrays = {k: v[idx] for k, v in arrays.items()}
            known = {k: v[idx] for k, v in known.items()}
            mi, gi = mi[idx], gi[idx]
        if not len(mi):
            raise ExoOptError(f"no drive of the catalog has a known mass, peak and continuous rating "
                              f"(excluded: {excluded}); complete the catalog or pass the drives explicitly")
    return DriveArrays(drives=DriveList(motors, gears, mi, gi, assumptions), known=known, assumptions=assumptions,
                       excluded=excluded, **arrays)


def _part_columns(rows, kind):
    cols = _MOTOR_COLS if kind == "motor" else _GEAR_COLS
    return _columns(rows, cols, kind)


def _known(mhas, ghas, mi, gi, assumptions) -> dict[str, np.ndarray]:
    """check -> bool (C,) from CHECK_RULES (the same rules Drive.missing() reads)."""
    cache: dict[str, np.ndarray] = {}

    def has(q: str) -> np.ndarray:
        if q not in cache:
            kind, name = q.split(".")
            cache[q] = (mhas[name][mi] if kind == "motor" else ghas[name][gi])
        return cache[q]

    out = {}
    for check in CHECKS:
        ok = np.ones(len(mi), bool)
        for group in _rules(check, assumptions):
            ok &= np.logical_or.reduce([np.logical_and.reduce([has(f) for f in alt]) for alt in group])
        out[check] = ok
    return out


def motor_ratings(motors: Sequence[Motor], assumptions: DriveAssumptions | None = None) -> dict[str, np.ndarray]:
    """Motor-shaft ratings under the assumptions (for listings): arrays (M,), NaN where unknown.

    continuous_torque, peak_torque [N·m], no_load_speed [rad/s] at the supply, line_torque [N·m]
    (the speed–torque line's intercept), max_winding_C [°C] used, mass [kg].
    """
    assumptions = assumptions or DEFAULT_ASSUMPTIONS
    motors = tuple(motors)
    mcol, mhas = _part_columns(motors, "motor")
    mm = _motor_model(mcol, np.array([m.type for m in motors], dtype=object), assumptions)
    idx = np.arange(len(motors))

    def motor_known(check):
        ok = np.ones(len(motors), bool)
        for group in _rules(check, assumptions):
            alts = [alt for alt in group if all(f.startswith("motor.") for f in alt)]
            if len(alts) < len(group) and not alts:
                continue  # a gearhead-only group
            ok &= np.logical_or.reduce([np.logical_and.reduce([mhas[f.split(".")[1]][idx] for f in alt])
                                        for alt in alts])
        return ok

    out = {
        "continuous_torque": np.where(motor_known("rms_torque"), mm["cont_torque"], np.nan),
        "peak_torque": np.where(motor_known("peak_torque"), mm["peak_torque"], np.nan),
        "no_load_speed": np.where(motor_known("peak_speed"), mm["w0"], np.nan),
        "line_torque": np.where(motor_known("speed_torque_line"), mm["line_torque"], np.nan),
        "max_winding_C": mm["t_max"],
        "mass": mcol["mass"],
    }
    return out
