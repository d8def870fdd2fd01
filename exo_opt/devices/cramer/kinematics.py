"""CRAMER kinematics: wrist angles -> grip points -> four servo angles, and the Jacobian.

theta = (theta_F, theta_R, theta_S) rad, q = (q11, q12, q21, q22) rad, points in m in {F0}.
Eqs. (3.1)-(3.7) and Appendix A.1 of 003_8ea54077b29026e5.txt; the geometry, the angle
order and the corrections of the printed equations are listed once in the docstring of
exo_opt/devices/cramer/model.py ("Assumptions and deviations").
"""

from __future__ import annotations

import numpy as np

from .model import DEFAULT_GEOMETRY, ROM_DEG, SERVOS, WRIST_ANGLES, CramerGeometry
from ...errors import ExoOptError
from ...numerics import rot_x, rot_y, rot_z


def _theta(theta) -> np.ndarray:
    t = np.asarray(theta, dtype=float)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise ExoOptError(f"CRAMER: theta must be 3 finite angles (theta_F, theta_R, theta_S), got {theta!r}")
    return t


def rotation(theta) -> np.ndarray:
    """Hand orientation M = R_z(theta_F) R_y(-theta_R) R_x(theta_S), eqs. (3.1)-(3.3).

    The product is used, not the printed (3.3), whose M[3,1] = 0 is a misprint for sin(theta_R).
    """
    f, r, s = _theta(theta)
    return rot_z(f) @ rot_y(-r) @ rot_x(s)  # eq. (3.1)-(3.2), 003_8ea54077b29026e5.txt


def rotation_partials(theta) -> np.ndarray:
    """dM/dtheta_k, k = F, R, S (shape 3x3x3, index k first)."""
    f, r, s = _theta(theta)
    # d/da R(a) is R(a + pi/2) with its axis entry (the 1) zeroed; differentiate each factor.
    h = np.pi / 2
    dz = rot_z(f + h)
    dz[2, 2] = 0.0
    dy = rot_y(-r + h)
    dy[1, 1] = 0.0
    dx = rot_x(s + h)
    dx[0, 0] = 0.0
    rz, ry, rx = rot_z(f), rot_y(-r), rot_x(s)
    return np.stack([dz @ ry @ rx, -(rz @ dy @ rx), rz @ ry @ dx])


def grip_points(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> tuple[np.ndarray, np.ndarray]:
    """Bushing points B = M B0 (3.1) and D = M D0 (3.2), m."""
    M = rotation(theta)
    _, _, B0, D0 = geom.points()
    return M @ B0, M @ D0


def _rod_angles(d: np.ndarray) -> tuple[float, float]:
    """(q_.1, q_.2) of a rod along d = B - A: eqs. (3.4)/(3.6), with ||B - A|| in (3.6)."""
    # eqs. (3.4)-(3.7), 003_8ea54077b29026e5.txt (arctan2 for B_x > A_x; ||B - A|| per (A.3))
    return -np.arctan2(d[2], d[0]), np.arcsin(d[1] / np.linalg.norm(d))


def rod_vectors(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> tuple[np.ndarray, np.ndarray]:
    """B - A and D - C (m) at theta, checked as `servo_angles` checks them: to reuse for the servo angles
    (`servo_angles_of`), the Jacobian (`jacobian(..., rods=)`) and the grip points of one pose."""
    return _rod_vectors(theta, geom)


def _rod_vectors(theta, geom: CramerGeometry) -> tuple[np.ndarray, np.ndarray]:
    """B - A and D - C, after checking both rods point distally (B_x > A_x, D_x > C_x)."""
    B, D = grip_points(theta, geom)
    A, C, _, _ = geom.points()
    dB, dD = B - A, D - C
    for d, name in ((dB, "B_x - A_x"), (dD, "D_x - C_x")):
        if d[0] <= 1e-9:
            deg = np.round(np.degrees(theta), 3).tolist()
            raise ExoOptError(
                f"CRAMER: theta = {deg} deg is unreachable: {name} = {1e3 * d[0]:.1f} mm <= 0, a rod would have "
                "to point back past its servos (eqs. 3.4-3.5 are singular there); choose angles nearer home"
            )
    return dB, dD


def servo_angles(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """q = (q11, q12, q21, q22) rad from theta rad, eqs. (3.4)-(3.7)."""
    return servo_angles_of(*_rod_vectors(theta, geom))


def servo_angles_of(dB: np.ndarray, dD: np.ndarray) -> np.ndarray:
    """servo_angles from the pose's rod vectors (`rod_vectors`)."""
    return np.array([*_rod_angles(dB), *_rod_angles(dD)])


def _dg_dpoint(d: np.ndarray) -> np.ndarray:
    """The 2x3 block of (A.3) for one rod: d(q_.1, q_.2)/d(B), with d = B - A."""
    dx, dy, dz = d
    rho2 = dx * dx + dz * dz
    rho = np.sqrt(rho2)
    n2 = rho2 + dy * dy
    return np.array([  # (A.3), Appendix A.1, 003_8ea54077b29026e5.txt
        [dz / rho2, 0.0, -dx / rho2],  # [dg/dB]_11.._13
        [-dx * dy / (n2 * rho), rho / n2, -dy * dz / (n2 * rho)],  # [dg/dB]_21.._23
    ])


def jacobian(theta, geom: CramerGeometry = DEFAULT_GEOMETRY, rods=None) -> np.ndarray:
    """J = dq/dtheta (4x3, rad/rad), eq. (A.2): dg/dB dB/dtheta + dg/dD dD/dtheta. rods: `rod_vectors(theta, geom)`
    where the caller has them (the same numbers)."""
    dB, dD = _rod_vectors(theta, geom) if rods is None else rods
    _, _, B0, D0 = geom.points()
    dM = rotation_partials(theta)
    dB_dtheta = np.stack([dM[k] @ B0 for k in range(3)], axis=1)  # 3x3, columns = theta_k
    dD_dtheta = np.stack([dM[k] @ D0 for k in range(3)], axis=1)
    # eq. (A.2), 003_8ea54077b29026e5.txt: rows 1-2 depend on B only, rows 3-4 on D only
    return np.vstack([_dg_dpoint(dB) @ dB_dtheta, _dg_dpoint(dD) @ dD_dtheta])


def wrist_torque(theta, tau_servo, geom: CramerGeometry = DEFAULT_GEOMETRY) -> np.ndarray:
    """Generalized wrist torques (N m, conjugate to theta) from the four servo torques: J^T tau."""
    return jacobian(theta, geom).T @ np.asarray(tau_servo, dtype=float)  # Sect. 3.4.2, 003_8ea54077b29026e5.txt


def rod_axes(q) -> tuple[np.ndarray, np.ndarray]:
    """Unit rod directions u = R_y(q_.1) R_z(q_.2) x0 of the two rods (Sect. 3.4.1 gimbal frames)."""
    q = np.asarray(q, dtype=float)
    x0 = np.array([1.0, 0.0, 0.0])
    return rot_y(q[0]) @ rot_z(q[1]) @ x0, rot_y(q[2]) @ rot_z(q[3]) @ x0


def segment_distance(p0, d1, q0, d2) -> np.ndarray:
    """Shortest distance between segments p0 + s d1 and q0 + t d2, s, t in [0, 1] (m), closed form.

    Arrays broadcast over leading axes (last axis: x, y, z). The convex quadratic |r + s d1 - t d2|^2
    is minimised on the unit square: the unconstrained s clamped, t from it, and s re-solved when t
    clamps (Ericson, Real-Time Collision Detection, Sect. 5.1.9; parallel segments: s = 0 first).
    Replaces a bounded least-squares solve per pair (tests/test_study_numbers.py checks it against
    scipy's lsq_linear on random pairs).
    """
    p0, d1, q0, d2 = np.broadcast_arrays(*(np.asarray(v, float) for v in (p0, d1, q0, d2)))
    r = p0 - q0
    a = np.einsum("...i,...i", d1, d1)
    e = np.einsum("...i,...i", d2, d2)
    b = np.einsum("...i,...i", d1, d2)
    c = np.einsum("...i,...i", d1, r)
    f = np.einsum("...i,...i", d2, r)
    if np.any(a <= 0) or np.any(e <= 0):
        raise ExoOptError("segment distance: a segment has zero length")
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-15 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    s = np.where(t < 0.0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(r + s[..., None] * d1 - t[..., None] * d2, axis=-1)


FOREARM_SAMPLES = np.linspace(0.0, 1.0, 361)  # along each rod: 1 mm spacing along a 360 mm rod
MARGIN_KEYS = ("servo_travel_rad", "bushing_near_m", "bushing_far_m", "rod_rod_m", "rod_forearm_m")


def clearance_arrays(thetas, geom: CramerGeometry = DEFAULT_GEOMETRY, chunk: int = 256) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Margins of assumption 8 at many poses at once: ({key: (N,) array}, points_back (N,) bool).

    thetas: (N, 3) rad. points_back marks poses where a rod would point proximally (B_x - A_x or
    D_x - C_x <= 1e-9 m, see `servo_angles`); their margins are meaningless. The same arithmetic as
    `clearances` (which calls this with N = 1), evaluated chunk poses at a time.
    """
    th = np.asarray(thetas, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(th)):
        raise ExoOptError("CRAMER: every pose must be 3 finite angles (theta_F, theta_R, theta_S)")
    parts = [_clearance_chunk(th[i:i + chunk], geom) for i in range(0, len(th), chunk)] or [_clearance_chunk(th, geom)]
    margins = {k: np.concatenate([p[0][k] for p in parts]) for k in MARGIN_KEYS}
    return margins, np.concatenate([p[1] for p in parts])


def _rotations(th: np.ndarray) -> np.ndarray:
    """M = R_z(theta_F) R_y(-theta_R) R_x(theta_S) per row of th, shape (N, 3, 3), as `rotation`."""
    f, r, s = th[:, 0], th[:, 1], th[:, 2]
    z, o = np.zeros(len(th)), np.ones(len(th))
    Rz = np.stack([np.stack([np.cos(f), -np.sin(f), z], -1), np.stack([np.sin(f), np.cos(f), z], -1), np.stack([z, z, o], -1)], 1)
    Ry = np.stack([np.stack([np.cos(-r), z, np.sin(-r)], -1), np.stack([z, o, z], -1), np.stack([-np.sin(-r), z, np.cos(-r)], -1)], 1)
    Rx = np.stack([np.stack([o, z, z], -1), np.stack([z, np.cos(s), -np.sin(s)], -1), np.stack([z, np.sin(s), np.cos(s)], -1)], 1)
    return Rz @ Ry @ Rx


def _clearance_chunk(th: np.ndarray, geom: CramerGeometry):
    M = _rotations(th)
    A, C, B0, D0 = geom.points()
    dB, dD = M @ B0 - A, M @ D0 - C
    points_back = (dB[:, 0] <= 1e-9) | (dD[:, 0] <= 1e-9)
    lB, lD = np.linalg.norm(dB, axis=1), np.linalg.norm(dD, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.stack([-np.arctan2(dB[:, 2], dB[:, 0]), np.arcsin(dB[:, 1] / lB),
                      -np.arctan2(dD[:, 2], dD[:, 0]), np.arcsin(dD[:, 1] / lD)], 1)
    uB, uD = dB / lB[:, None], dD / lD[:, None]
    L = geom.rod_length
    rod_rod = segment_distance(A, L * uB, C, L * uD) - (geom.rod_diameter + geom.clearance)
    forearm = np.full(len(th), np.inf)
    along = (FOREARM_SAMPLES * L)[None, :]
    for P, u in ((A, uB), (C, uD)):
        # the sample points P + (s L) u, one (N, samples) array per coordinate: the same products and sums as one
        # (N, samples, 3) array (tested bit for bit); with chunks of 256 poses each temporary is 0.7 MB, in cache
        # (chunks of 1,024 took twice as long)
        x, y, z = (P[i] + along * u[:, i, None] for i in range(3))
        gap = np.hypot(y, z) - geom.forearm_radius(x)
        gap_min = np.min(gap, axis=1, where=x <= 0.0, initial=np.inf)  # over the samples inside the forearm's span
        forearm = np.minimum(forearm, gap_min - (geom.rod_diameter / 2 + geom.clearance))
    margins = {
        "servo_travel_rad": geom.servo_travel - np.max(np.abs(q), axis=1),
        "bushing_near_m": np.minimum(lB, lD) - geom.bushing_min,
        "bushing_far_m": geom.bushing_max - np.maximum(lB, lD),
        "rod_rod_m": rod_rod,
        "rod_forearm_m": forearm,
    }
    return margins, points_back


def clearances(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> dict[str, float]:
    """Margins (m or rad, >= 0 means satisfied) of every limit of assumption 8 at theta.

    Keys: servo travel, bushing travel on each rod (low/high), rod-rod distance, rod-forearm
    distance. Raises ExoOptError when a rod would point proximally (see `servo_angles`).
    """
    _rod_vectors(theta, geom)  # the check and its message
    margins, _ = clearance_arrays(_theta(theta)[None], geom)
    return {k: float(v[0]) for k, v in margins.items()}


def violations_many(thetas, geom: CramerGeometry = DEFAULT_GEOMETRY) -> list[list[str]]:
    """`violations` at each row of thetas (N x 3, rad), from one vectorised evaluation."""
    return violations_of(*clearance_arrays(thetas, geom))


def violations_of(margins: dict[str, np.ndarray], points_back: np.ndarray) -> list[list[str]]:
    """The violated limits per pose from `clearance_arrays` output (its margins and points_back)."""
    broken = np.stack([margins[k] < 0.0 for k in MARGIN_KEYS], 1)
    return [["rod_points_back"] if b else [k for k, x in zip(MARGIN_KEYS, row) if x] for b, row in zip(points_back, broken)]


FIRST_VIOLATION_KEYS = (*MARGIN_KEYS, "rod_points_back")


def first_violations(margins: dict[str, np.ndarray], points_back: np.ndarray) -> np.ndarray:
    """Per pose, the index in FIRST_VIOLATION_KEYS of `violations_of`'s first entry, -1 where it is empty (the pose
    is reachable): the same answer as `violations_of(...)[i][0]`, as one array (no Python list per pose)."""
    broken = np.stack([margins[k] < 0.0 for k in MARGIN_KEYS], 1)
    first = np.where(broken.any(axis=1), np.argmax(broken, axis=1), -1)
    return np.where(points_back, len(MARGIN_KEYS), first)


_LIMIT_TEXT = {
    "servo_travel_rad": "a servo angle exceeds its travel",
    "bushing_near_m": "a grip bushing comes too close to its gimbal",
    "bushing_far_m": "a grip bushing runs off the end of its rod",
    "rod_rod_m": "the two rods collide",
    "rod_forearm_m": "a rod hits the forearm",
}


def violations(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> list[str]:
    """Names of the limits violated at theta (empty when the pose is reachable)."""
    return violations_many(_theta(theta)[None], geom)[0]


def require_reachable(theta, geom: CramerGeometry = DEFAULT_GEOMETRY) -> None:
    """Raise one ExoOptError naming the pose and the limits it breaks, if any."""
    margins = clearances(theta, geom)  # raises itself when a rod points back
    bad = [k for k, v in margins.items() if v < 0.0]
    if bad:
        deg = np.round(np.degrees(theta), 3).tolist()
        why = "; ".join(
            f"{_LIMIT_TEXT[k]} (by {np.degrees(-margins[k]):.1f} deg)" if k.endswith("_rad")
            else f"{_LIMIT_TEXT[k]} (by {-1e3 * margins[k]:.1f} mm)"
            for k in bad
        )
        raise ExoOptError(f"CRAMER: theta = {deg} deg is unreachable: {why}; choose angles nearer home")


def outside_rom(theta_deg) -> list[str]:
    """Descriptions of the angles outside the range of motion of Table 3.1 (deg in, as read)."""
    out = []
    for name, value in zip(WRIST_ANGLES, np.asarray(theta_deg, dtype=float)):
        lo, hi = ROM_DEG[name]
        if not lo <= value <= hi:
            out.append(f"{name} = {value:g} deg is outside [{lo:g}, {hi:g}]")
    return out


__all__ = [
    "SERVOS", "WRIST_ANGLES", "rotation", "rotation_partials", "grip_points", "servo_angles", "jacobian",
    "wrist_torque", "rod_axes", "clearances", "clearance_arrays", "segment_distance", "violations", "violations_many", "violations_of",
    "first_violations", "FIRST_VIOLATION_KEYS",
    "require_reachable", "outside_rom",
]
