"""Adaptive mechanism of the lan shoulder (passive P_a, R_a1, R_a2, R_a3): eqs. (19)-(25).

Seed: 004_0ab840ec528ecf37.txt, Sect. 4.4. Inputs in SI (rad, m). Forward: exoskeleton angles
(theta_p, theta_y) and shoulder misalignment d = (d_x, d_y, d_z) -> passive displacements
x_a, theta_a1, theta_a2 (eqs. (21)-(23)) and upper-arm angles theta_ap, theta_ay ((19)-(20)).
Inverse: arm angles and d -> exoskeleton angles, solved numerically from (19)-(22) with
scipy.optimize.root (the paper: "Eqs. (19-22) can be used to numerically solve"). The
inverse tangent of eq. (19) is taken as atan2(numerator, denominator).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError, InputError
from ...numerics import wrap_angle

R_DEFAULT_M = 0.180  # R_a = R_i = 180 mm, Sect. 4.4
# Plausible R_a, R_i (mm): links that arc around a shoulder. Below 50 mm the arc passes inside the
# humeral head and deltoid (a head radius is ~25 mm); above 500 mm (almost three times Sect. 4.4's 180 mm) it
# is no shoulder mechanism but a unit slip (m given as mm, or a typo).
RADIUS_RANGE_MM = (50.0, 500.0)


@dataclass(frozen=True)
class AdaptiveResult:
    theta_p: float
    theta_y: float
    x_a: float
    theta_a1: float
    theta_a2: float
    theta_ap: float
    theta_ay: float


def passive_unchecked(theta_p, theta_y, d, r_a=R_DEFAULT_M, r_i=R_DEFAULT_M):
    """(x_a, theta_a1, theta_a2) from eqs. (21)-(23); NaN where an arcsine argument leaves [-1, 1]."""
    dx, dy, dz = (np.asarray(v, float) for v in d)
    sp_, cp = np.sin(theta_p), np.cos(theta_p)
    sy, cy = np.sin(theta_y), np.cos(theta_y)
    with np.errstate(invalid="ignore"):
        a2 = np.arcsin((dx * sp_ - dy * cp) / r_a)  # eq. (22), 004_0ab840ec528ecf37.txt
        a1 = -np.arcsin((dz * cy + dx * cp * sy + dy * sp_ * sy) / (r_a * np.cos(a2)))  # eq. (21)
    x_a = r_a * np.cos(a1) * np.cos(a2) - (r_i + dz * sy - dx * cp * cy - dy * cy * sp_)  # eq. (23)
    return x_a, a1, a2


def arm_angles(theta_p, theta_y, a1, a2):
    """(theta_ap, theta_ay) from eqs. (19)-(20)."""
    sp_, cp = np.sin(theta_p), np.cos(theta_p)
    num = sp_ * np.cos(a2) * np.cos(theta_y - a1) + np.sin(a2) * cp  # eq. (19)
    den = cp * np.cos(a2) * np.cos(theta_y - a1) - np.sin(a2) * sp_
    theta_ap = np.arctan2(num, den)
    theta_ay = np.arcsin(np.clip(np.sin(theta_y - a1) * np.cos(a2), -1.0, 1.0))  # eq. (20)
    return theta_ap, theta_ay


def _check(d, r_a, r_i):
    lo, hi = RADIUS_RANGE_MM
    for name, r in (("r_a", r_a), ("r_i", r_i)):
        if not (np.isfinite(r) and lo <= r * 1e3 <= hi):
            raise InputError(f"radius {name[0].upper() + name[1:]} = {r * 1e3:g} mm is outside the plausible {lo:g}..{hi:g} mm "
                             "of links arcing around a shoulder (Sect. 4.4: 180 mm); give a radius in that range", name)
    if not np.all(np.isfinite(d)):
        raise InputError(f"misalignment d = {np.asarray(d) * 1e3} mm is not finite; give three numbers (mm)", "d")
    if np.linalg.norm(d) >= r_a:
        raise InputError(
            f"misalignment |d| = {np.linalg.norm(d) * 1e3:.1f} mm is not smaller than R_a = {r_a * 1e3:g} mm; "
            "the adaptive mechanism cannot reach; give a smaller misalignment or a larger R_a", "d", "r_a")


def forward(theta_p: float, theta_y: float, d, r_a: float = R_DEFAULT_M, r_i: float = R_DEFAULT_M) -> AdaptiveResult:
    """Exoskeleton angles + misalignment -> passive joints and arm angles (checked)."""
    d = np.asarray(d, float)
    _check(d, r_a, r_i)
    x_a, a1, a2 = passive_unchecked(theta_p, theta_y, d, r_a, r_i)
    if not np.isfinite(a1):
        raise ExoOptError(
            f"misalignment d = {np.round(d * 1e3, 3).tolist()} mm cannot be taken up at theta_p = {np.degrees(theta_p):g}, "
            f"theta_y = {np.degrees(theta_y):g} deg (eq. (21) out of range); give a smaller misalignment"
        )
    ap, ay = arm_angles(theta_p, theta_y, a1, a2)
    return AdaptiveResult(float(theta_p), float(theta_y), float(x_a), float(a1), float(a2), float(ap), float(ay))


def inverse(theta_ap: float, theta_ay: float, d, r_a: float = R_DEFAULT_M, r_i: float = R_DEFAULT_M) -> AdaptiveResult:
    """Arm angles + misalignment -> exoskeleton angles and passive joints, eqs. (19)-(23) solved by scipy root."""
    from scipy.optimize import root

    d = np.asarray(d, float)
    _check(d, r_a, r_i)

    def residual(q):
        _, a1, a2 = passive_unchecked(q[0], q[1], d, r_a, r_i)
        ap, ay = arm_angles(q[0], q[1], a1, a2)
        return [wrap_angle(ap - theta_ap), ay - theta_ay]

    # start: the aligned solution corrected by the first-order passive angles
    _, a1, a2 = passive_unchecked(theta_ap, theta_ay, d, r_a, r_i)
    starts = [np.array([theta_ap, theta_ay])]
    if np.isfinite(a1):
        starts.insert(0, np.array([theta_ap - a2, theta_ay + a1]))
    for q0 in starts:
        sol = root(residual, q0, method="hybr", options={"xtol": 1e-13})
        if sol.success and np.all(np.isfinite(sol.x)) and np.max(np.abs(residual(sol.x))) < 1e-10:
            return forward(float(sol.x[0]), float(sol.x[1]), d, r_a, r_i)
    raise ExoOptError(
        f"no exoskeleton pose puts the arm at theta_ap = {np.degrees(theta_ap):g}, theta_ay = {np.degrees(theta_ay):g} deg "
        f"with misalignment {np.round(d * 1e3, 3).tolist()} mm; give a smaller misalignment or arm angles nearer the ROM"
    )


def theta_a3(theta_ar, theta_ap, theta_p, theta_ay):
    """Eq. (24): R_a3 rotation for arm roll theta_ar."""
    num = -np.sin(theta_ar) * np.cos(theta_ap - theta_p) + np.sin(theta_ay) * np.cos(theta_ar) * np.sin(theta_ap - theta_p)
    den = np.cos(theta_ar) * np.cos(theta_ap - theta_p) + np.sin(theta_ay) * np.sin(theta_ar) * np.sin(theta_ap - theta_p)
    return np.arctan2(num, den)  # eq. (24)


def theta_ar(theta_a3_, theta_a1, theta_a2, theta_y):
    """Eq. (25): arm roll from the R_a3 rotation."""
    num = -np.sin(theta_a3_) * np.cos(theta_a1 - theta_y) + np.sin(theta_a2) * np.cos(theta_a3_) * np.sin(theta_y - theta_a1)
    den = np.cos(theta_a3_) * np.cos(theta_a1 - theta_y) + np.sin(theta_a2) * np.sin(theta_a3_) * np.sin(theta_y - theta_a1)
    return np.arctan2(num, den)  # eq. (25)
