"""Spherical 4R and 5R mechanisms of the lan shoulder, written with unit-vector joint axes.

Seed: 004_0ab840ec528ecf37.txt, Sect. 3.1 and Fig. 6, eqs. (6)-(7), (10)-(15), (17).
Frame x1 y1 z1 at the sphere centre O1: z1 the pitch axis, x1 the yaw input axis (the arm
points along +x1 at theta_p = theta_y = 0, as eq. (23) implies). Angles in rad.

4R (Links 0, 1, 6, 7; centre O2, same z1 direction): the input axis z7 and Link 1's axis z9
both lie in the plane normal to z1 (both arcs to z1 are 90 deg), so the arc z7-z9 is
c = 3pi/2 - theta1; with z8 at arc alpha78 from z7 (angle theta7 out of that plane) and at
alpha89 from z9, the closure z8 . z9 = cos(alpha89) reads

    cos(a78) cos(c) + sin(a78) cos(theta7) sin(c) = cos(a89)

which is the triangle z7 z8 z9 of eqs. (6)-(7) (the tests check the sine rule (6) and Napier's
analogy (7) on it). Working mode: theta7 in (0, pi) (Types 4 and 5 at theta7 = 0, pi).

5R (Links 0-4), alpha12 = alpha13 = 90 deg: axis 2 is u2 = -x1, axis 3 (on Link 1) is
u3 = Rz(theta_p) y1, axis 5 (on Link 3, arc alpha35 from u3) is
u5 = Rz(theta_p) [sin a35 cos(theta_y - psi), cos a35, -sin a35 sin(theta_y - psi)] (so eq. (13)
holds with z = z1 . u5 and theta3 = theta_y - psi + 3pi/2, eq. (12)), and axis 4 (on Link 2,
arc alpha24 from u2, paper angle theta2 measured about u2 from -y1) is
u4 = [-cos a24, -sin a24 cos(theta2), sin a24 sin(theta2)]. The one closure equation is

    Phi = u4 . u5 - cos(a45) = 0.

Forward (theta_p, theta2 -> theta_y) and inverse (theta_p, theta_y -> theta2) are each
A cos(q) + B sin(q) = K with two roots: the forward roots are the two assembly modes (sign of the
joint-5 angle theta5; Types 1/3 at theta5 = 180/0 deg separate them), the inverse roots the two
working modes (sign of theta4; Type 2 at theta4 = 180 deg). The modes are chosen by sign.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Spherical4R:
    """4R spherical mechanism with two 90 deg arcs (ground, Link 1) and spans alpha78, alpha89 (rad)."""

    alpha78: float
    alpha89: float


@dataclass(frozen=True)
class Spherical5R:
    """5R spherical mechanism, alpha12 = alpha13 = 90 deg; spans and offset psi in rad."""

    alpha24: float
    alpha35: float
    alpha45: float
    psi: float


# ----------------------------------------------------------------------------------------- 4R


def arc_c(m: Spherical4R, theta7):
    """Arc z7-z9 (rad) for input angle theta7 on the working mode (closure above, eqs. (6)-(7))."""
    a = np.cos(m.alpha78)
    b = np.sin(m.alpha78) * np.cos(theta7)
    with np.errstate(invalid="ignore"):
        return np.arctan2(b, a) + np.arccos(np.cos(m.alpha89) / np.hypot(a, b))


def theta1_of_theta7(m: Spherical4R, theta7):
    """theta1 = 3pi/2 - c, eq. (7) (004_0ab840ec528ecf37.txt)."""
    return 1.5 * np.pi - arc_c(m, theta7)


def theta7_of_theta1(m: Spherical4R, theta1):
    """theta7 in (0, pi) for Link 1 angle theta1 (NaN beyond Types 4/5)."""
    c = 1.5 * np.pi - theta1
    c7 = (np.cos(m.alpha89) - np.cos(m.alpha78) * np.cos(c)) / (np.sin(m.alpha78) * np.sin(c))
    with np.errstate(invalid="ignore"):
        return np.arccos(c7)


def theta9(m: Spherical4R, theta7):
    """theta9, angle of Link 6 to the horizontal plane, sine rule eq. (6) (acute root)."""
    return np.arcsin(np.sin(theta7) * np.sin(m.alpha78) / np.sin(m.alpha89))  # eq. (6)


def theta8(m: Spherical4R, theta7):
    """Interior angle at z8 between Links 7 and 6 (180 deg at Type 4, 0 at Type 5), cosine rule."""
    c = arc_c(m, theta7)
    x = (np.cos(c) - np.cos(m.alpha78) * np.cos(m.alpha89)) / (np.sin(m.alpha78) * np.sin(m.alpha89))
    return np.arccos(np.clip(x, -1.0, 1.0))


def rate_4r(m: Spherical4R, theta7):
    """d(theta1)/d(theta7), eq. (10): S7 / [cot a78 - C7 cot(3pi/2 - theta1)]; tau1/tau7 is its inverse (15)."""
    c = arc_c(m, theta7)
    return np.sin(theta7) / (1.0 / np.tan(m.alpha78) - np.cos(theta7) / np.tan(c))  # eq. (10)


def type45_theta_p(m: Spherical4R) -> tuple[float, float]:
    """theta_p (rad) of Type 4 (theta7 = 0, extended) and Type 5 (theta7 = pi, folded)."""
    c4 = m.alpha78 + m.alpha89
    c5 = abs(m.alpha89 - m.alpha78)
    # theta_p = theta1 - pi = pi/2 - c, eq. (11)
    return 0.5 * np.pi - c4, 0.5 * np.pi - c5


# ----------------------------------------------------------------------------------------- 5R

U2 = np.array([-1.0, 0.0, 0.0])


def _arr(x):
    """Float array, or object array for pydrake AutoDiffXd entries (the AutoDiff test uses them)."""
    a = np.asarray(x)
    return a if a.dtype == object else a.astype(float)


def u3_axis(theta_p):
    theta_p = _arr(theta_p)
    return np.stack([-np.sin(theta_p), np.cos(theta_p), 0.0 * theta_p], axis=-1)


def u5_axis(m: Spherical5R, theta_p, theta_y):
    """Axis 5 (unit vector) for output angles (theta_p, theta_y)."""
    theta_p, theta_y = np.broadcast_arrays(_arr(theta_p), _arr(theta_y))
    phi = theta_y - m.psi
    lx = np.sin(m.alpha35) * np.cos(phi)
    ly = np.cos(m.alpha35) + 0.0 * phi
    lz = -np.sin(m.alpha35) * np.sin(phi)
    c, s = np.cos(theta_p), np.sin(theta_p)
    return np.stack([c * lx - s * ly, s * lx + c * ly, lz], axis=-1)


def u4_axis(m: Spherical5R, theta2):
    theta2 = _arr(theta2)
    return np.stack(
        [
            -np.cos(m.alpha24) + 0.0 * theta2,
            -np.sin(m.alpha24) * np.cos(theta2),
            np.sin(m.alpha24) * np.sin(theta2),
        ],
        axis=-1,
    )


def theta3_of_theta_y(m: Spherical5R, theta_y):
    """theta3 = theta_y - psi + 3pi/2, eq. (12)."""
    return theta_y - m.psi + 1.5 * np.pi  # eq. (12), 004_0ab840ec528ecf37.txt


def theta3_eq13(m: Spherical5R, theta_p, theta_y):
    """theta3 from eq. (13) with z = z1 . u5, reflected to (pi, 2pi) (the printed arccos branch is the mirror)."""
    z = u5_axis(m, theta_p, theta_y)[..., 2]
    # alpha13 = 90 deg: (-z + C13 C35)/(S13 S35) = -z / S35
    return 2.0 * np.pi - np.arccos(np.clip(-z / np.sin(m.alpha35), -1, 1))


# The hot paths below (the lan synthesis evaluates them thousands of times on small grids) work on vectors
# as (x, y, z) tuples of arrays: no stacking, no np.cross / np.sum calls. Each component is computed with
# the very operations, in the same order, that np.cross and np.sum(a * b, -1) (left to right) perform on
# the stacked axes above, so the results are bit-identical (tests/test_study_numbers.py checks it).


def _u3(theta_p):
    return -np.sin(theta_p), np.cos(theta_p), 0.0 * theta_p


def _u4(m: Spherical5R, theta2):
    return (-np.cos(m.alpha24) + 0.0 * theta2, -np.sin(m.alpha24) * np.cos(theta2), np.sin(m.alpha24) * np.sin(theta2))


def _u5(m: Spherical5R, theta_p, theta_y):
    phi = theta_y - m.psi
    lx = np.sin(m.alpha35) * np.cos(phi)
    ly = np.cos(m.alpha35) + 0.0 * phi
    lz = -np.sin(m.alpha35) * np.sin(phi)
    c, s = np.cos(theta_p), np.sin(theta_p)
    return c * lx - s * ly, s * lx + c * ly, lz  # inputs broadcast by the callers (_floats)


_U2 = (-1.0, 0.0, 0.0)


def _dot(a, b):
    return 0.0 + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]  # np.sum's order, from 0.0 (signed zeros alike)


def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _signed(at, p, q):
    """_signed_angle on (x, y, z) tuples."""
    dp, dq = _dot(p, at), _dot(q, at)
    tp = tuple(p[i] - dp * at[i] for i in range(3))
    tq = tuple(q[i] - dq * at[i] for i in range(3))
    return np.arctan2(_dot(at, _cross(tp, tq)), _dot(tp, tq))


def _signed_angle(at, p, q):
    """Signed interior angle at unit vector `at` from the arc towards p to the arc towards q."""
    tp = p - np.sum(p * at, -1, keepdims=True) * at
    tq = q - np.sum(q * at, -1, keepdims=True) * at
    return np.arctan2(np.sum(at * np.cross(tp, tq), -1), np.sum(tp * tq, -1))


def _floats(*values):
    """Float arrays broadcast to one shape (the shape the stacked versions produce)."""
    return np.broadcast_arrays(*(np.asarray(v, float) for v in values))


def joint_angles(m: Spherical5R, theta_p, theta_y, theta2):
    """(theta4, theta5): signed interior angles at joints 4 (Links 2-4) and 5 (Links 4-3), rad."""
    theta_p, theta_y, theta2 = _floats(theta_p, theta_y, theta2)
    u3, u5, u4 = _u3(theta_p), _u5(m, theta_p, theta_y), _u4(m, theta2)
    return _signed(u4, _U2, u5), _signed(u5, u4, u3)


def _solve_trig(a, b, k, sign):
    """Root of a cos q + b sin q = k: atan2(b, a) + sign * arccos(k / hypot(a, b)) (NaN if none)."""
    with np.errstate(invalid="ignore"):
        return np.arctan2(b, a) + sign * np.arccos(k / np.hypot(a, b))


def theta_y_of_inputs(m: Spherical5R, theta_p, theta2, mode: int):
    """Forward 5R: theta_y for (theta_p, theta2) on assembly mode `mode` = sign of theta5 (NaN: no assembly)."""
    theta_p, theta2 = _floats(theta_p, theta2)
    u4 = _u4(m, theta2)
    c, s = np.cos(theta_p), np.sin(theta_p)
    w1 = c * u4[0] + s * u4[1]  # u4 in the pitch-rotated frame
    w2 = -s * u4[0] + c * u4[1]
    w3 = u4[2]
    a = np.sin(m.alpha35) * w1
    b = -np.sin(m.alpha35) * w3
    k = np.cos(m.alpha45) - np.cos(m.alpha35) * w2
    u3 = _u3(theta_p)
    out = None
    for root in (1.0, -1.0):
        ty = np.asarray(_solve_trig(a, b, k, root) + m.psi)
        th5 = _signed(_u5(m, theta_p, ty), u4, u3)
        ok = np.sign(th5) == mode
        out = np.where(ok, ty, np.nan) if out is None else np.where(ok, ty, out)
    return np.asarray(out)


def theta2_of_outputs(m: Spherical5R, theta_p, theta_y, branch: int, u5=None):
    """Inverse 5R: theta2 for (theta_p, theta_y) on working mode `branch` = sign of theta4 (NaN: Type 2 region).
    u5: axis 5 at (theta_p, theta_y) if the caller has it (`_u5`'s tuple: the same numbers)."""
    theta_p, theta_y = _floats(theta_p, theta_y)
    u5 = _u5(m, theta_p, theta_y) if u5 is None else u5
    a = -np.sin(m.alpha24) * u5[1]
    b = np.sin(m.alpha24) * u5[2]
    k = np.cos(m.alpha45) + np.cos(m.alpha24) * u5[0]
    out = None
    for root in (1.0, -1.0):
        t2 = np.asarray(_solve_trig(a, b, k, root))
        th4 = _signed(_u4(m, t2), _U2, u5)
        ok = np.sign(th4) == branch
        out = np.where(ok, t2, np.nan) if out is None else np.where(ok, t2, out)
    return np.asarray(out)


def closure(m: Spherical5R, theta_p, theta_y, theta2):
    """Phi = u4 . u5 - cos(alpha45) (zero on an assembled configuration)."""
    return np.sum(u4_axis(m, theta2) * u5_axis(m, theta_p, theta_y), -1) - np.cos(m.alpha45)


def closure_gradient(m: Spherical5R, theta_p, theta_y, theta2, u5=None):
    """(dPhi/dtheta_p, dPhi/dtheta_y, dPhi/dtheta2), analytic. u5: as in theta2_of_outputs."""
    theta_p, theta_y, theta2 = _floats(theta_p, theta_y, theta2)
    u4 = _u4(m, theta2)
    u5 = _u5(m, theta_p, theta_y) if u5 is None else u5
    d_p = _dot(u4, _cross((0.0, 0.0, 1.0), u5))  # d(Rz(theta_p) v)/d theta_p = z1 x (.)
    return (d_p, *_closure_y_2(m, theta_p, theta_y, theta2, u4, u5))


def _closure_y_2(m: Spherical5R, theta_p, theta_y, theta2, u4, u5):
    """(dPhi/dtheta_y, dPhi/dtheta2) from axes 4 and 5 already computed (closure_gradient, yaw_rate_theta5_arc)."""
    phi = theta_y - m.psi
    c, s = np.cos(theta_p), np.sin(theta_p)
    lx = -np.sin(m.alpha35) * np.sin(phi)
    lz = -np.sin(m.alpha35) * np.cos(phi)
    d_y = _dot(u4, (c * lx, s * lx, lz))
    d_2 = _dot(u5, (np.zeros_like(theta2), np.sin(m.alpha24) * np.sin(theta2), np.sin(m.alpha24) * np.cos(theta2)))
    return d_y, d_2


def f12(m: Spherical5R, theta_p, theta_y, theta2, u5=None):
    """(f1, f2) of eq. (14): theta_y_dot = f1 theta1_dot + f2 theta2_dot, by implicit differentiation.
    u5: as in theta2_of_outputs."""
    d_p, d_y, d_2 = closure_gradient(m, theta_p, theta_y, theta2, u5=u5)
    return -d_p / d_y, -d_2 / d_y


def yaw_rate_theta5_arc(m: Spherical5R, theta_p, theta_y, theta2, u5=None):
    """(f2 of eq. (14), theta5 (rad), arc u2-u5 (rad)) at (theta_p, theta_y, theta2): `f12`'s second value,
    `joint_angles`' second value and `arc_u2_u5`, with axis 5 and axis 4 computed once for the three (the
    synthesis asks for them at every grid point of every step). The very operations of those functions, so
    the results are bit-identical (tests/test_lan_synthesis.py checks it). u5: as in theta2_of_outputs."""
    theta_p, theta_y, theta2 = _floats(theta_p, theta_y, theta2)
    u5 = _u5(m, theta_p, theta_y) if u5 is None else u5
    u4 = _u4(m, theta2)
    d_y, d_2 = _closure_y_2(m, theta_p, theta_y, theta2, u4, u5)
    theta5 = _signed(u5, u4, _u3(theta_p))
    arc = np.arccos(np.clip(_dot(u5, _U2), -1.0, 1.0))
    return -d_2 / d_y, theta5, arc


def theta5_of(m: Spherical5R, theta_p, theta_y, theta2, u5=None):
    """`joint_angles`' second value theta5 (rad) alone, the same numbers; u5: as in theta2_of_outputs."""
    theta_p, theta_y, theta2 = _floats(theta_p, theta_y, theta2)
    u5 = _u5(m, theta_p, theta_y) if u5 is None else u5
    return _signed(u5, _u4(m, theta2), _u3(theta_p))


def arc_u2_u5(m: Spherical5R, theta_p, theta_y, u5=None):
    """Arc (rad) between axes 2 and 5; Link 2 + Link 4 reach it only up to alpha24 + alpha45 (Type 2).
    u5: as in theta2_of_outputs."""
    u5 = _u5(m, *_floats(theta_p, theta_y)) if u5 is None else u5
    return np.arccos(np.clip(_dot(u5, _U2), -1.0, 1.0))
