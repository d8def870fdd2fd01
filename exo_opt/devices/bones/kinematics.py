"""BONES inverse kinematics and Jacobians: joint angles -> TEC, BEC, TTV, BTV -> five cylinder lengths.

Seed: 003_8ea54077b29026e5.txt, Chapter 4 (eqs. 4.1-4.15) and Appendix A.2. Frame {F0}: origin
at the shoulder centre S, x along the upper arm at home (S->E), y from the right shoulder
towards the body (shoulder to shoulder), z up. Angles theta = [yaw, pitch, roll, elbow] (rad):
R(theta) = Rz(theta1) Ry(-theta2) Rx(theta3), eqs. (4.1)-(4.2). The geometry is a plain frozen
dataclass (`BonesGeometry`, SI units); the default parameter set and every assumption behind it
live in exo_opt/devices/bones/model.py. All functions accept float or pydrake AutoDiffXd angles, so
the analytic Jacobian can be checked against automatic differentiation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...errors import ExoOptError
from ...numerics import rot_x, rot_y, rot_z

INCH = 0.0254  # m
LBF = 4.4482216152605  # N
PSI = 6894.757293168  # Pa
G = 9.81  # m/s^2, the value used throughout the study


@dataclass(frozen=True)
class Cylinder:
    """A double-acting pneumatic cylinder: bore, rod, supply gauge pressure, stroke, retracted pin-to-pin length."""

    bore_m: float
    rod_m: float
    pressure_pa: float
    stroke_m: float
    retracted_m: float

    @property
    def push_area_m2(self) -> float:
        return np.pi / 4 * self.bore_m**2

    @property
    def pull_area_m2(self) -> float:
        return np.pi / 4 * (self.bore_m**2 - self.rod_m**2)

    @property
    def push_n(self) -> float:
        """Largest extending force: full gauge pressure on the cap side, rod side vented."""
        return self.pressure_pa * self.push_area_m2

    @property
    def pull_n(self) -> float:
        """Largest retracting force (positive number): gauge pressure on the annulus."""
        return self.pressure_pa * self.pull_area_m2

    @property
    def extended_m(self) -> float:
        return self.retracted_m + self.stroke_m


@dataclass(frozen=True)
class BonesGeometry:
    """Every dimension of the BONES Diamond Structure and elbow (SI: m, rad).

    Frame-fixed points (yokes YT/YB, cylinder bases CTL0/CTR0/CBL0/CBR0) are given in *frame
    coordinates*: {F0} axes, origin at the point of the frame's sagittal symmetry plane that the
    shoulder occupies when Parameter 1 = `param1_sym_m` (8 in). Parameter 1 moves S along +y
    relative to the frame (Fig. 4.14), so in {F0} every frame point is shifted by
    -(param1 - param1_sym) along y. Parameter 2 raises TEC (+z), Parameter 3 moves BEC laterally
    (-y, away from the body), both in the upper-arm frame.
    """

    upper_arm_m: float  # LH, S to E
    le_x_m: float  # TEC/BEC set back from E along the arm: TEC0_x = LH - le_x
    le_y_m: float  # lateral offset of TEC/BEC (TEC0_y = -le_y)
    le_z_m: float  # vertical half-spacing of TEC/BEC before Parameter 2
    param1_m: float
    param2_m: float
    param3_m: float
    param1_sym_m: float
    yt: tuple[float, float, float]
    yb: tuple[float, float, float]
    ctl0: tuple[float, float, float]
    ctr0: tuple[float, float, float]
    cbl0: tuple[float, float, float]
    cbr0: tuple[float, float, float]
    ls_top_m: float  # |TTV - YT|
    ls_bottom_m: float  # |BTV - YB|
    elbow_b_m: float  # |E - CER|, eq. (4.7)
    elbow_c_m: float  # |E - CEB|, eq. (4.8)
    beta1_rad: float
    beta2_rad: float
    forearm_m: float  # E to wrist, for the arm Jacobian (4.14)
    diamond_cylinders: tuple[Cylinder, Cylinder, Cylinder, Cylinder]
    elbow_cylinder: Cylinder
    joint_lower_rad: tuple[float, float, float, float]
    joint_upper_rad: tuple[float, float, float, float]

    def with_params(self, p1: float | None = None, p2: float | None = None, p3: float | None = None) -> "BonesGeometry":
        """A copy with Parameters 1-3 (m) replaced; the design study varies only these."""
        return replace(
            self,
            param1_m=self.param1_m if p1 is None else float(p1),
            param2_m=self.param2_m if p2 is None else float(p2),
            param3_m=self.param3_m if p3 is None else float(p3),
        )

    def frame_point(self, name: str) -> np.ndarray:
        """A frame-fixed point in {F0} (origin S), eq. (4.3)-(4.5) inputs."""
        p = np.array(getattr(self, name), dtype=float)
        p[1] -= self.param1_m - self.param1_sym_m
        return p

    @property
    def tec0(self) -> np.ndarray:
        """TEC at home in {F0}, (4.1); includes Parameter 2."""
        return np.array([self.upper_arm_m - self.le_x_m, -self.le_y_m, self.le_z_m + self.param2_m])

    @property
    def bec0(self) -> np.ndarray:
        """BEC at home in {F0}, (4.2); includes Parameter 3."""
        return np.array([self.upper_arm_m - self.le_x_m, -self.le_y_m - self.param3_m, -self.le_z_m])

    @property
    def cylinders(self) -> tuple[Cylinder, ...]:
        return (*self.diamond_cylinders, self.elbow_cylinder)


# ---------------------------------------------------------------- scalar type (float or AutoDiffXd)


def _is_ad(a) -> bool:
    return not isinstance(a, (float, int, np.floating, np.integer))


def shoulder_rotation(theta):
    """R = Rz(theta1) Ry(-theta2) Rx(theta3), eqs. (4.1)-(4.2) and (5.1)."""
    return rot_z(theta[0]) @ rot_y(-theta[1]) @ rot_x(theta[2])


def arm_rotation(theta):
    """Forearm orientation: shoulder rotation then elbow flexion about z3 (5.1)."""
    return shoulder_rotation(theta) @ rot_z(theta[3])


def _norm(v):
    return np.sqrt(v @ v)


# ---------------------------------------------------------------- inverse kinematics


def check_angles(theta_rad, geom: BonesGeometry) -> np.ndarray:
    """The 4 joint angles as floats, or an ExoOptError naming the angle outside the joint range."""
    th = np.asarray(theta_rad, dtype=float).ravel()
    if th.size != 4:
        raise ExoOptError(f"BONES needs 4 joint angles (yaw, pitch, roll, elbow); got {th.size}")
    if not np.all(np.isfinite(th)):
        raise ExoOptError("BONES joint angles must be finite numbers")
    names = ("theta1 (yaw)", "theta2 (pitch)", "theta3 (roll)", "theta4 (elbow)")
    for i, name in enumerate(names):
        lo, hi = geom.joint_lower_rad[i], geom.joint_upper_rad[i]
        if not (lo - 1e-9 <= th[i] <= hi + 1e-9):
            raise ExoOptError(
                f"{name} = {np.degrees(th[i]):.1f} deg is outside the BONES joint range "
                f"[{np.degrees(lo):.0f}, {np.degrees(hi):.0f}] deg (Table 4.1 widened to the poses the seed uses); "
                "give an angle inside it"
            )
    return th


def points(theta, geom: BonesGeometry) -> dict[str, np.ndarray]:
    """TEC, BEC (4.1)-(4.2), TTV, BTV (4.3)-(4.4) and the elbow E, in {F0} (m)."""
    R = shoulder_rotation(theta)
    tec = R @ geom.tec0
    bec = R @ geom.bec0
    yt, yb = geom.frame_point("yt"), geom.frame_point("yb")
    dt, db = tec - yt, bec - yb
    ttv = -dt / _norm(dt) * geom.ls_top_m + yt  # eq. (4.3)
    btv = -db / _norm(db) * geom.ls_bottom_m + yb  # eq. (4.4)
    e = R @ np.array([geom.upper_arm_m, 0.0, 0.0])
    return {"TEC": tec, "BEC": bec, "TTV": ttv, "BTV": btv, "E": e, "YT": yt, "YB": yb}


def elbow_length(theta4, geom: BonesGeometry):
    """q5, eq. (4.11): law of cosines in the triangle CEB-E-CER."""
    b, c = geom.elbow_b_m, geom.elbow_c_m
    alpha = theta4 + np.pi - geom.beta1_rad - geom.beta2_rad  # eq. (4.10)
    return np.sqrt(b * b + c * c - 2 * b * c * np.cos(alpha))


def cylinder_lengths_unchecked(theta, geom: BonesGeometry) -> np.ndarray:
    """q (5,), eq. (4.5), with no range checks (float or AutoDiffXd angles)."""
    p = points(theta, geom)
    q = [
        _norm(p["TTV"] - geom.frame_point("ctl0")),
        _norm(p["TTV"] - geom.frame_point("ctr0")),
        _norm(p["BTV"] - geom.frame_point("cbl0")),
        _norm(p["BTV"] - geom.frame_point("cbr0")),
        elbow_length(theta[3], geom),
    ]
    return np.array(q, dtype=object if _is_ad(theta[0]) else float)


def check_strokes(q: np.ndarray, geom: BonesGeometry, theta=None) -> None:
    """Refuse a pose whose cylinder lengths fall outside the strokes (unreachable)."""
    for i, (qi, cyl) in enumerate(zip(q, geom.cylinders)):
        if not (cyl.retracted_m - 1e-9 <= qi <= cyl.extended_m + 1e-9):
            where = "" if theta is None else f" at theta = {np.round(np.degrees(theta), 1).tolist()} deg"
            raise ExoOptError(
                f"pose unreachable{where}: cylinder {i + 1} would need {qi * 1e3:.1f} mm, outside its stroke "
                f"[{cyl.retracted_m * 1e3:.1f}, {cyl.extended_m * 1e3:.1f}] mm; choose another pose or geometry"
            )


def cylinder_lengths(theta_rad, geom: BonesGeometry) -> np.ndarray:
    """q (m) of the five cylinders at a checked pose: joint range and strokes enforced."""
    th = check_angles(theta_rad, geom)
    q = cylinder_lengths_unchecked(th, geom)
    check_strokes(q, geom, th)
    return q


# ---------------------------------------------------------------- Jacobians


def _unit_jac(d, ls):
    """d(-ls * d/|d|)/dd = -ls (I/|d| - d d^T/|d|^3): eqs. (A.11)-(A.12) (with the outer product)."""
    n = np.linalg.norm(d)
    return -ls * (np.eye(3) / n - np.outer(d, d) / n**3)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two float 3-vectors: np.cross's products and differences, in its order (the same bits), without
    its axis handling (a third of this module's Jacobian time)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def vertex_jacobians(theta, geom: BonesGeometry) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """(points, dTTV/dtheta, dBTV/dtheta) with the 3x3 Jacobians over the shoulder angles.

    Step 3 of Fig. 4.13 / (A.10): dTEC/dtheta_j = omega_j x TEC with the joint axes z0, -y1
    (Ry(-theta2)) and x2 through S; step 2, (A.11)-(A.12): the rod's rear end.
    """
    th = np.asarray(theta, dtype=float)
    p = points(th, geom)
    R1 = rot_z(th[0])
    R2 = R1 @ rot_y(-th[1])
    axes = [np.array([0.0, 0.0, 1.0]), -R1[:, 1], R2[:, 0]]
    d_tec = np.column_stack([_cross(a, p["TEC"]) for a in axes])  # (A.10)
    d_bec = np.column_stack([_cross(a, p["BEC"]) for a in axes])
    d_ttv = _unit_jac(p["TEC"] - p["YT"], geom.ls_top_m) @ d_tec  # (A.11)
    d_btv = _unit_jac(p["BEC"] - p["YB"], geom.ls_bottom_m) @ d_bec  # (A.12)
    return p, d_ttv, d_btv


def cylinder_jacobian_unchecked(theta, geom: BonesGeometry) -> np.ndarray:
    """J_c = dq/dtheta (5x4, m/rad), eq. (4.12), by the chain rule of Appendix A.2 (A.10)-(A.20).

    Step 1 (A.14)-(A.18): unit cylinder axes times the vertex Jacobians. Float angles only;
    `cylinder_jacobian_autodiff` is the independent check.
    """
    th = np.asarray(theta, dtype=float)
    p, d_ttv, d_btv = vertex_jacobians(th, geom)
    J = np.zeros((5, 4))
    for i, (base, vertex, dv) in enumerate(
        (("ctl0", "TTV", d_ttv), ("ctr0", "TTV", d_ttv), ("cbl0", "BTV", d_btv), ("cbr0", "BTV", d_btv))
    ):
        u = p[vertex] - geom.frame_point(base)
        J[i, :3] = (u / np.linalg.norm(u)) @ dv  # (A.14)-(A.18)
    J[4, 3] = elbow_jacobian(th[3], geom)
    return J


def elbow_jacobian(theta4, geom: BonesGeometry) -> float:
    """dq5/dtheta4 (m/rad), J_c[4, 3], eq. (A.20) sign-corrected: the elbow angle's only entry (J_c's shoulder block
    and this one do not share an angle)."""
    b, c = geom.elbow_b_m, geom.elbow_c_m
    alpha = theta4 + np.pi - geom.beta1_rad - geom.beta2_rad
    return b * c * np.sin(alpha) / elbow_length(theta4, geom)  # (A.20), sign-corrected


def cylinder_jacobian(theta_rad, geom: BonesGeometry) -> np.ndarray:
    """J_c (5x4) at a checked pose (joint range and strokes enforced)."""
    cylinder_lengths(theta_rad, geom)
    return cylinder_jacobian_unchecked(theta_rad, geom)


def cylinder_jacobian_autodiff(theta_rad, geom: BonesGeometry) -> np.ndarray:
    """J_c by Drake forward-mode automatic differentiation of eq. (4.5): the independent check."""
    from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

    th = InitializeAutoDiff(np.asarray(theta_rad, dtype=float)).ravel()
    return ExtractGradient(cylinder_lengths_unchecked(th, geom))


def joint_torques(theta_rad, forces_n, geom: BonesGeometry) -> np.ndarray:
    """tau = J_c^T F (4.13): joint torques (N m) from the five cylinder forces (N, + = pushing)."""
    F = np.asarray(forces_n, dtype=float).ravel()
    if F.size != 5:
        raise ExoOptError(f"give 5 cylinder forces, got {F.size}")
    return cylinder_jacobian(theta_rad, geom).T @ F


# ---------------------------------------------------------------- arm Jacobian (4.14)-(4.15)


def wrist_and_swivel_unchecked(theta, geom: BonesGeometry):
    """q_w = g(theta) = [wrist x, y, z (m), swivel angle (rad)], eq. (4.14).

    Swivel (Kang et al. 2005): rotation of the elbow about the shoulder-wrist axis n, measured
    from the half-plane through n that points down (-z). Undefined with a straight elbow or a
    vertical shoulder-wrist line.
    """
    R = shoulder_rotation(theta)
    e = R @ np.array([geom.upper_arm_m, 0.0, 0.0])
    w = e + arm_rotation(theta) @ np.array([geom.forearm_m, 0.0, 0.0])
    n = w / _norm(w)
    down = np.array([0.0, 0.0, -1.0])
    u = down - (down @ n) * n
    u = u / _norm(u)
    e_perp = e - (e @ n) * n
    v = np.cross(n, u)
    phi = np.arctan2(e_perp @ v, e_perp @ u)
    return np.array([w[0], w[1], w[2], phi], dtype=object if _is_ad(theta[0]) else float)


def arm_jacobian(theta_rad, geom: BonesGeometry) -> np.ndarray:
    """J_a = dq_w/dtheta (4x4), eq. (4.15), by Drake AutoDiffXd; refuses a straight elbow."""
    from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

    th = check_angles(theta_rad, geom)
    if abs(np.sin(th[3])) < np.radians(1.0):
        raise ExoOptError(
            f"theta4 = {np.degrees(th[3]):.1f} deg: the swivel angle is undefined with the elbow straight; "
            "flex the elbow by at least 1 deg for the arm Jacobian"
        )
    x = InitializeAutoDiff(th).ravel()
    return ExtractGradient(wrist_and_swivel_unchecked(x, geom))


def cylinder_forces_limits(geom: BonesGeometry) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) force bounds (N) of the five cylinders: -pull ... +push."""
    lo = np.array([-c.pull_n for c in geom.cylinders])
    hi = np.array([c.push_n for c in geom.cylinders])
    return lo, hi
