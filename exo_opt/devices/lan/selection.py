"""Selection for the lan shoulder: the linear actuator of each SEA, the SEA spring rate, the balancer spring.

Linear actuator (per axis, pitch and yaw), shaped like rotary sizing (exo_opt.actuators.select / sizing):
for every motion given (arm_dynamics.AxisLoads: spring force f, motor speed, acceleration and travel at
every sample) a candidate's own rotor mass adds M_m D_m'' to the load, F_req = f + M_m D_m''. It is
feasible when, over every motion,

- peak_force:        max |F_req|                       <= max_force
- rms_force:         RMS F_req (worst motion)          <= continuous_force
- force_speed_line:  |D_m'|/v0 + |F_req|/max_force <= 1 at every sample (v0 = no_load_speed)
- peak_speed:        max |D_m'|                        <= max_speed (else v0)
- stroke:            motor travel needed (the motions' max - min, or a required travel such as the ROM's) <= stroke

Each margin is 1 - required/available; the candidate's margin is the smallest, its binding check the one that
attains it (the rotary drives' definitions, exo_opt.actuators.select: the same margin tolerance, the same
trapezoidal RMS and the same ranking rule, `lightest_first`). A check whose datasheet value is not in the catalog is evaluated on an optimistic bound
(moving mass 0, continuous force = max force, no speed limit, infinite stroke) and listed as unverified:
strict selection refuses such a candidate, non-strict selection ranks it after verified ones of equal mass.
Selection: lightest feasible (unknown mass last), then fewest unverified checks, then highest margin.

SEA spring rate: the force resolution k dx (dx: position-sensor resolution) against the SEA's bandwidth
(natural frequency sqrt(k (M_m + M_a) / (M_m M_a)) and the closed-loop tracking bandwidth with the
controller gains), and the deflection F_max / k that the potentiometer must cover (Bourns 3048, range code 5:
12.70 mm electrical travel, datasheet). Balancer spring: the softest catalog rate whose zero-free-length
attachments a = b = sqrt(m g r / k) fit the linkage.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ...actuators.select import MARGIN_TOL, lightest_first, trapezoid_weights
from ...errors import ExoOptError
from .linear_actuators import LinearActuator, LinearCatalog
from .mechanism import POT_TRAVEL_M  # noqa: F401 (Bourns 3048L-5-502 travel, used by the SEA spring-rate choice)

CHECKS = ("peak_force", "rms_force", "force_speed_line", "peak_speed", "stroke")
AXES = ("pitch", "yaw")
POT_LINEARITY = 0.05  # same datasheet: +-5 % independent linearity


@dataclass(frozen=True)
class AxisMotion:
    """One motion of one axis: samples t (s), spring force f (N), motor speed, acceleration, travel (SI)."""

    name: str
    t: np.ndarray
    spring_force: np.ndarray
    motor_velocity: np.ndarray
    motor_acceleration: np.ndarray
    motor_displacement: np.ndarray


def axis_motions(loads, name: str) -> dict[str, AxisMotion]:
    """Both axes' AxisMotion from an arm_dynamics.AxisLoads (every motion loads both SEAs)."""
    out = {}
    for j, axis in enumerate(AXES):
        out[axis] = AxisMotion(name, loads.path.t, loads.spring_force[:, j], loads.motor_velocity[:, j],
                               loads.motor_acceleration[:, j], loads.motor_displacement[:, j])
    return out


@dataclass(frozen=True)
class LinearCandidate:
    actuator: str
    mass_kg: float | None
    feasible: bool
    margin: float
    binding: str
    margins: dict
    unverified: dict  # check -> missing fields
    peak_required_N: float
    rms_required_N: float
    peak_available_N: float
    continuous_available_N: float | None
    speed_required_m_s: float
    speed_available_m_s: float | None
    line_usage: float
    stroke_required_m: float
    stroke_available_m: float | None


@dataclass(frozen=True)
class LinearSelection:
    axis: str
    best: LinearCandidate
    candidates: tuple[LinearCandidate, ...]
    n_feasible: int
    n_candidates: int
    strict: bool


@dataclass(frozen=True)
class LinearSizingResult:
    selections: dict  # axis -> LinearSelection
    motions: tuple[str, ...]
    catalog: str
    seconds: float
    strict: bool
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def total_mass_kg(self) -> float | None:
        m = [s.best.mass_kg for s in self.selections.values()]
        return None if any(x is None for x in m) else float(sum(m))


def _rms(t, x) -> float:
    """Time-weighted RMS, the rotary sizing's trapezoid rule."""
    return float(np.sqrt(trapezoid_weights(t) @ (x * x)))


def _check_motion(axis: str, m: AxisMotion) -> None:
    arrs = [np.asarray(x, float) for x in (m.t, m.spring_force, m.motor_velocity, m.motor_acceleration, m.motor_displacement)]
    n = len(arrs[0])
    if n < 2 or any(len(a) != n for a in arrs):
        raise ExoOptError(f"axis {axis!r}, motion {m.name!r}: all samples need the same length >= 2")
    if not all(np.isfinite(a).all() for a in arrs):
        raise ExoOptError(f"axis {axis!r}, motion {m.name!r}: non-finite sample (NaN/inf)")
    if (np.diff(arrs[0]) <= 0).any():
        raise ExoOptError(f"axis {axis!r}, motion {m.name!r}: t must be strictly increasing")


def evaluate(act: LinearActuator, axis: str, motions: Sequence[AxisMotion], travel_required_m: float = 0.0,
             strict: bool = True) -> LinearCandidate:
    """One actuator against one axis's motions (module docstring)."""
    if not motions:
        raise ExoOptError(f"axis {axis!r}: no motion given; pass at least one motion")
    for m in motions:
        _check_motion(axis, m)
    if not (math.isfinite(travel_required_m) and travel_required_m >= 0):
        raise ExoOptError(f"axis {axis!r}: required travel {travel_required_m} m must be finite and >= 0")
    unverified: dict[str, list[str]] = {c: [] for c in CHECKS}
    M = act.moving_mass
    if M is None:
        M = 0.0
        unverified["peak_force"].append("moving_mass")
        unverified["rms_force"].append("moving_mass")
        unverified["force_speed_line"].append("moving_mass")
    F_max = act.max_force
    if F_max is None:  # a declared field: only a user row marked not_found gets here
        F_max = math.inf
        for c in ("peak_force", "force_speed_line"):
            unverified[c].append("max_force")
    F_cont = act.continuous_force
    if F_cont is None:
        F_cont = F_max
        unverified["rms_force"].append("continuous_force")
    v0 = act.no_load_speed if act.no_load_speed is not None else math.inf
    if act.no_load_speed is None:
        unverified["force_speed_line"].append("no_load_speed")
    v_max = act.max_speed if act.max_speed is not None else v0
    if act.max_speed is None and act.no_load_speed is None:
        unverified["peak_speed"].append("max_speed or no_load_speed")
    stroke = act.stroke if act.stroke is not None else math.inf
    if act.stroke is None:
        unverified["stroke"].append("stroke")
    peak = rms = speed = usage = 0.0
    lo, hi = math.inf, -math.inf
    for m in motions:
        F = np.asarray(m.spring_force, float) + M * np.asarray(m.motor_acceleration, float)
        v = np.abs(np.asarray(m.motor_velocity, float))
        peak = max(peak, float(np.max(np.abs(F))))
        rms = max(rms, _rms(np.asarray(m.t, float), F))
        speed = max(speed, float(v.max()))
        usage = max(usage, float(np.max(v / v0 + np.abs(F) / F_max)))
        lo, hi = min(lo, float(np.min(m.motor_displacement))), max(hi, float(np.max(m.motor_displacement)))
    travel = max(hi - lo, travel_required_m)
    margins = {"peak_force": 1.0 - peak / F_max, "rms_force": 1.0 - rms / F_cont, "force_speed_line": 1.0 - usage,
               "peak_speed": 1.0 - speed / v_max, "stroke": 1.0 - travel / stroke}
    binding = min(margins, key=margins.get)
    failed = any(v < -MARGIN_TOL for v in margins.values())
    verified = not any(unverified.values())
    return LinearCandidate(
        act.id, act.mass, (not failed) and (verified or not strict), margins[binding], binding, margins,
        {k: tuple(v) for k, v in unverified.items() if v}, peak, rms, F_max, act.continuous_force, speed,
        None if math.isinf(v_max) else v_max, usage, travel, act.stroke,
    )


def shortfall_message(axis: str, cands: Sequence[LinearCandidate], strict: bool) -> str:
    """Why nothing fits: the closest candidate, its binding check and its shortfall."""
    # closest: the best-documented candidates first (fewest unverified checks), then the highest margin
    fewest = min(len(x.unverified) for x in cands)
    c = max((x for x in cands if len(x.unverified) == fewest), key=lambda x: x.margin)
    if c.margin >= -MARGIN_TOL:
        miss = "; ".join(f"{k}: {', '.join(v)}" for k, v in c.unverified.items())
        return (f"axis {axis!r}: no linear actuator is verified feasible; the closest, {c.actuator}, passes the checks "
                f"that can be made but lacks data ({miss}); complete the catalog or use non-strict selection")
    detail = {
        "peak_force": f"peak force {c.peak_required_N:.4g} N required vs {c.peak_available_N:.4g} N available",
        "rms_force": f"RMS force {c.rms_required_N:.4g} N required vs {c.continuous_available_N or c.peak_available_N:.4g} N continuous",
        "force_speed_line": f"operating points exceed the force-speed line by {100 * (c.line_usage - 1):.3g} %",
        "peak_speed": f"peak speed {c.speed_required_m_s * 1e3:.4g} mm/s required vs {(c.speed_available_m_s or 0) * 1e3:.4g} mm/s",
        "stroke": f"travel {c.stroke_required_m * 1e3:.4g} mm required vs stroke {(c.stroke_available_m or 0) * 1e3:.4g} mm",
    }[c.binding]
    return (f"axis {axis!r}: no linear actuator in the catalog ({len(cands)} candidates) fits; binding requirement "
            f"{c.binding}: closest candidate {c.actuator}: {detail}; use a catalog with a stronger / longer actuator "
            "or reduce the motion's demands")


def select_actuator(catalog: LinearCatalog, axis: str, motions: Sequence[AxisMotion], travel_required_m: float = 0.0,
                    strict: bool = True, top: int = 3) -> LinearSelection:
    """The lightest feasible linear actuator of the catalog for one axis (module docstring)."""
    if top < 1:
        raise ExoOptError(f"top must be >= 1, got {top}")
    cands = [evaluate(a, axis, motions, travel_required_m, strict) for a in catalog.actuators]
    feasible = [c for c in cands if c.feasible]
    ok = [feasible[i] for i in lightest_first([c.mass_kg for c in feasible], [len(c.unverified) for c in feasible],
                                              [c.margin for c in feasible])] if feasible else []
    if not ok:
        raise ExoOptError(shortfall_message(axis, cands, strict))
    return LinearSelection(axis, ok[0], tuple(ok[:top]), len(ok), len(cands), strict)


def size_linear(catalog: LinearCatalog, motions: dict[str, Sequence[AxisMotion]], travel_required_m: dict | None = None,
                strict: bool = False, top: int = 3) -> LinearSizingResult:
    """Select pitch and yaw actuators for the motions {axis: [AxisMotion]}; travel_required_m {axis: m} optional."""
    t0 = time.perf_counter()
    travel_required_m = travel_required_m or {}
    sel = {a: select_actuator(catalog, a, motions[a], travel_required_m.get(a, 0.0), strict, top) for a in AXES}
    names = tuple(dict.fromkeys(m.name for a in AXES for m in motions[a]))
    return LinearSizingResult(sel, names, str(catalog.path.name), time.perf_counter() - t0, strict)


def linear_sizing_json(result: LinearSizingResult) -> dict:
    """JSON of a linear sizing, keyed like exo_opt.actuators.sizing.sizing_json (N, mm/s, mm instead of N·m, rad/s)."""
    joints = {}
    for axis, sel in result.selections.items():
        c = sel.best
        joints[axis] = {
            "axis": axis, "actuator": c.actuator, "mass_kg": c.mass_kg,
            "mass_source": "catalog" if c.mass_kg is not None else "not in catalog",
            "peak_required_N": c.peak_required_N, "rms_required_N": c.rms_required_N,
            "peak_available_N": c.peak_available_N, "continuous_available_N": c.continuous_available_N,
            "speed_required_mm_s": c.speed_required_m_s * 1e3,
            "speed_available_mm_s": None if c.speed_available_m_s is None else c.speed_available_m_s * 1e3,
            "line_usage": c.line_usage,
            "stroke_required_mm": c.stroke_required_m * 1e3,
            "stroke_available_mm": None if c.stroke_available_m is None else c.stroke_available_m * 1e3,
            "margin": c.margin, "binding": c.binding, "margins": dict(c.margins),
            "unverified": {k: list(v) for k, v in c.unverified.items()},
            "force_verified": not any(c.unverified.get(k) for k in ("peak_force", "rms_force")),
            "n_feasible": sel.n_feasible, "n_candidates": sel.n_candidates,
            "top": [{"actuator": x.actuator, "mass_kg": x.mass_kg, "margin": x.margin, "binding": x.binding}
                    for x in sel.candidates],
        }
    return {"model": "lan", "mode": "per-axis", "motions": list(result.motions), "joints": joints,
            "total_mass_kg": result.total_mass_kg, "catalog": result.catalog, "seconds": result.seconds,
            "strict": result.strict}


# ------------------------------------------------------------------------------ SEA spring rate


@dataclass(frozen=True)
class SpringRateOption:
    """One SEA spring rate k (N/m) with what it gives (SI)."""

    stiffness_N_per_m: float
    force_resolution_N: float  # k x sensor resolution
    force_error_N: float  # k x linearity x travel (the potentiometer's +-5 %)
    deflection_at_max_force_m: float
    fits_sensor: bool  # F_max / k <= half the sensor travel (bidirectional)
    natural_frequency_hz: float  # sqrt(k (M_m + M_a) / (M_m M_a)) / 2 pi, mean M_a
    tracking_bandwidth_hz: float  # -3 dB of D_a / D_ref with the gains; 0 if unstable
    stable: bool


def spring_rate_options(rates_N_per_m, arm_mass_kg: float, motor_mass_kg: float, force_max_N: float, gains,
                        sensor_travel_m: float = POT_TRAVEL_M, adc_bits: int = 12) -> list[SpringRateOption]:
    """The force-resolution vs bandwidth trade-off of the SEA spring over candidate rates (one axis)."""
    from . import sea

    if not (isinstance(adc_bits, int) and 6 <= adc_bits <= 24):
        raise ExoOptError(f"ADC bits {adc_bits!r}: give an integer between 6 and 24")
    dx = sensor_travel_m / 2**adc_bits
    out = []
    for k in rates_N_per_m:
        k = float(k)
        if not (math.isfinite(k) and k > 0):
            raise ExoOptError(f"SEA spring rate {k} N/m: give positive finite rates")
        ax = sea.SeaAxis("axis", arm_mass_kg, motor_mass_kg, k, force_max_N)
        cl = sea.closed_loop(ax, gains)
        bw = tracking_bandwidth(cl) if cl.stable else 0.0
        wn = math.sqrt(k * (motor_mass_kg + arm_mass_kg) / (motor_mass_kg * arm_mass_kg))
        out.append(SpringRateOption(k, k * dx, k * POT_LINEARITY * sensor_travel_m, force_max_N / k,
                                    force_max_N / k <= sensor_travel_m / 2, wn / (2 * math.pi), bw, cl.stable))
    return out


def tracking_bandwidth(cl, f_lo: float = 0.01, f_hi: float = 200.0) -> float:
    """Lowest frequency (Hz) where |D_a / D_ref| drops below 1/sqrt(2) (log scan + bisection); f_hi if never.

    The scan is one batched frequency response (each frequency's numbers those of its own response, as
    ClosedLoop.response says; tests/test_lan_dynamics_selection.py compares with one call per frequency)."""
    def gain(f):
        return abs(cl.response(f)[0, 2])

    grid = np.geomspace(f_lo, f_hi, 200)
    g = np.abs(cl.response(grid)[:, 2])
    below = np.flatnonzero(g < 1 / math.sqrt(2))
    if not len(below):
        return float(f_hi)
    i = int(below[0])
    if i == 0:
        return float(f_lo)
    lo, hi = grid[i - 1], grid[i]
    for _ in range(40):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if gain(mid) >= 1 / math.sqrt(2) else (lo, mid)
    return float(lo)


def select_spring_rate(options: Sequence[SpringRateOption], min_bandwidth_hz: float, max_resolution_N: float):
    """The softest rate that fits the sensor, is stable, reaches the bandwidth and the resolution; None if none."""
    ok = [o for o in options if o.fits_sensor and o.stable and o.tracking_bandwidth_hz >= min_bandwidth_hz
          and o.force_resolution_N <= max_resolution_N]
    return min(ok, key=lambda o: o.stiffness_N_per_m) if ok else None


# ------------------------------------------------------------------------------ balancer spring


@dataclass(frozen=True)
class BalancerSpringOption:
    stiffness_N_per_m: float
    attachment_m: float  # a = b
    preload_N: float
    max_force_N: float  # over the yaw ROM
    extension_range_m: tuple[float, float]
    fits: bool


def balancer_spring_options(moment_N_m: float, rates_N_per_m, max_attachment_m: float, theta_y_rom) -> list[BalancerSpringOption]:
    """Zero-free-length designs a = b = sqrt(m g r / k) per rate; `fits` when a <= max_attachment_m."""
    from .balancer import design_balancer

    if not (math.isfinite(max_attachment_m) and max_attachment_m > 0):
        raise ExoOptError(f"max attachment {max_attachment_m} m: give a positive finite length")
    ty = np.asarray(theta_y_rom, float)
    out = []
    for k in rates_N_per_m:
        b = design_balancer(moment_N_m, float(k))
        s = b.length(ty)
        out.append(BalancerSpringOption(b.stiffness_N_per_m, b.a_m, b.preload_N, float(np.max(b.force(ty))),
                                        (float(s.min()), float(s.max())), b.a_m <= max_attachment_m))
    return out


def select_balancer_spring(options: Sequence[BalancerSpringOption]) -> BalancerSpringOption:
    """The softest rate whose attachments fit (lowest spring and bearing forces, which grow as sqrt(k))."""
    ok = [o for o in options if o.fits]
    if not ok:
        worst = min(options, key=lambda o: o.attachment_m)
        raise ExoOptError(f"no balancer spring rate fits: even {worst.stiffness_N_per_m / 1e3:g} N/mm needs attachments of "
                          f"{worst.attachment_m * 1e3:.1f} mm; give stiffer rates or more room")
    return min(ok, key=lambda o: o.stiffness_N_per_m)
