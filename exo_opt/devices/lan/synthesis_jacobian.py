"""Analytic derivatives of the lan synthesis' chain terms (`synthesis.pitch_terms`, `synthesis.yaw_terms`) with
respect to the chain's variables (mm, deg), for SLSQP's constraint Jacobian (issue 24 item 4).

Forward mode by hand: every quantity q of the chains is carried with its tangent dq (q.shape + (n,), one column
per variable), and each step of the chains is differentiated in closed form:
- the 4R's theta7 = arccos(c7) from its closure, the 4R rate of eq. (10) (with arc_c's own derivative, so the
  formula holds whichever root arc_c takes);
- the 5R's theta2 by implicit differentiation of the closure Phi = u4 . u5 - cos(alpha45) = 0
  (dtheta2 = -(dPhi/dparams) / (dPhi/dtheta2), `spherical.closure_gradient`'s dPhi/dtheta2), whichever root
  `theta2_of_outputs` picks; axis 5 and its theta_y-derivative with their tangents in alpha35 and psi;
- the slider-cranks' eqs. (1), (3), (8) and the derived r4 (the neutral pose's slider position, differentiated
  like the grid's);
- f2 of eq. (14), theta5 (the signed angle's atan2), the arc u2-u5, the singularity margins (|arcsin| of a sine:
  derivative sign(sin) sign(cos)), Types 4/5, |r4|.

The values here are computed with the same formulas but are not the ones SLSQP sees (synthesis.py computes those);
only the tangents are used. Where a value is not finite (the mechanism does not assemble) the tangent is NaN: the
caller zeroes those rows, as the finite difference of synthesis._clean's constant sentinel is zero.
tests/test_lan_synthesis_jacobian.py checks every row against central finite differences of the terms themselves.
"""

from __future__ import annotations

import numpy as np

from . import mechanism as lan


def _e(v):
    """A value broadcast against tangents (one trailing axis for the variables)."""
    return np.asarray(v, float)[..., None]


def tangents(names, field_of: dict, scale_of) -> dict[str, np.ndarray]:
    """Design field -> tangent (n,) of its SI value with respect to the chain variables `names` (mm / deg)."""
    eye = np.eye(len(names))
    return {field_of[k]: eye[j] * scale_of(k) for j, k in enumerate(names)}


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _ddot(a, da, b, db):
    """Tangent of a . b (3-tuples of values and of tangents)."""
    return sum(_e(a[i]) * db[i] + da[i] * _e(b[i]) for i in range(3))


def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _dcross(a, da, b, db):
    """Tangent of a x b."""
    return (da[1] * _e(b[2]) + _e(a[1]) * db[2] - da[2] * _e(b[1]) - _e(a[2]) * db[1],
            da[2] * _e(b[0]) + _e(a[2]) * db[0] - da[0] * _e(b[2]) - _e(a[0]) * db[2],
            da[0] * _e(b[1]) + _e(a[0]) * db[1] - da[1] * _e(b[0]) - _e(a[1]) * db[0])  # fmt: skip


def _slider(r1, r2, r3, dr1, dr2, dr3, th2, dth2):
    """(theta3, dtheta3, s0, ds0): eq. (3) on the cos(theta3) < 0 branch and eq. (1) without r4, with tangents."""
    arg = (r2 * np.sin(th2) - r1) / r3
    with np.errstate(invalid="ignore"):
        th3 = np.pi - np.arcsin(arg)
    c3 = np.cos(th3)
    darg = (dr2 * _e(np.sin(th2)) + _e(r2 * np.cos(th2)) * dth2 - dr1 - _e(arg) * dr3) / r3
    dth3 = darg / _e(c3)  # d(pi - arcsin(arg)) = -darg / sqrt(1 - arg^2), sqrt(1 - arg^2) = -cos(theta3)
    s0 = r3 * c3 - r2 * np.cos(th2)
    ds0 = dr3 * _e(c3) - _e(r3 * np.sin(th3)) * dth3 - dr2 * _e(np.cos(th2)) + _e(r2 * np.sin(th2)) * dth2
    return th3, dth3, s0, ds0


def _crank_rate(r2, dr2, th2, dth2, th3, dth3):
    """(d theta2 / ds of eq. (8), its tangent)."""
    x = th2 - th3
    num, den = np.cos(th3), r2 * np.sin(x)
    dnum = -_e(np.sin(th3)) * dth3
    dden = dr2 * _e(np.sin(x)) + _e(r2 * np.cos(x)) * (dth2 - dth3)
    cr = num / den
    return cr, (dnum - _e(cr) * dden) / _e(den)


def _margins(th2, dth2, th3, dth3):
    """Tangents (deg) of slider_crank.margins_deg's dead-centre and coupler-normal margins."""
    x = th2 - th3
    dead = np.degrees(_e(np.sign(np.sin(x)) * np.sign(np.cos(x))) * (dth2 - dth3))
    perp = np.degrees(-_e(np.sign(np.cos(th3)) * np.sign(np.sin(th3))) * dth3)
    return dead, perp


def _flat(d, n):
    return np.reshape(d, (-1, n))


def pitch_jacobian(design: lan.LanDesign, settings, t: dict) -> tuple[np.ndarray, np.ndarray]:
    """(d torque, d constraints) of synthesis.pitch_terms for one design: (n_p, n) and (rows, n) arrays.

    t: field -> tangent (`tangents`); fields not in t are held fixed."""
    n = len(next(iter(t.values())))
    z = np.zeros(n)
    g = lambda f: t.get(f, z)  # noqa: E731
    a78, a89, al = design.alpha78, design.alpha89, design.alpha
    r1, r2, r3 = design.r1p, design.r2p, design.r3p
    da78, da89, dal, dr1, dr2, dr3 = g("alpha78"), g("alpha89"), g("alpha"), g("r1p"), g("r2p"), g("r3p")

    def theta7(theta1):  # spherical.theta7_of_theta1 with its tangent
        c = 1.5 * np.pi - theta1
        den = np.sin(a78) * np.sin(c)
        c7 = (np.cos(a89) - np.cos(a78) * np.cos(c)) / den
        with np.errstate(invalid="ignore"):
            th7 = np.arccos(c7)
        dc7 = (_e(np.sin(a78) * np.cos(c) - c7 * np.cos(a78) * np.sin(c)) * da78 - np.sin(a89) * da89) / _e(den)
        return th7, -dc7 / _e(np.sin(th7))

    tp = np.radians(np.linspace(*lan.ROM_THETA_P_DEG, settings.n_p))
    th7, dth7 = theta7(tp + np.pi)
    th7n, dth7n = theta7(np.asarray(np.pi))
    th2, dth2 = th7 - al + 1.5 * np.pi, dth7 - dal
    th2n, dth2n = th7n - al + 1.5 * np.pi, dth7n - dal
    _, _, s0n, ds0n = _slider(r1, r2, r3, dr1, dr2, dr3, th2n, dth2n)
    r4, dr4 = -s0n, -ds0n  # neutral_r4: s = 0 at theta_p = 0
    th3, dth3, _, ds0 = _slider(r1, r2, r3, dr1, dr2, dr3, th2, dth2)
    ds = dr4 + ds0
    cr, dcr = _crank_rate(r2, dr2, th2, dth2, th3, dth3)

    # rate_4r = sin(theta7) / (cot a78 - cos(theta7) / tan(c)), c = arc_c(theta7)
    a, b = np.cos(a78), np.sin(a78) * np.cos(th7)
    da = -np.sin(a78) * da78
    db = _e(np.cos(a78) * np.cos(th7)) * da78 - _e(np.sin(a78) * np.sin(th7)) * dth7
    h = np.hypot(a, b)
    w = np.cos(a89) / h
    with np.errstate(invalid="ignore"):
        c = np.arctan2(b, a) + np.arccos(w)
        dh = (_e(a) * da + _e(b) * db) / _e(h)
        dw = (-np.sin(a89) * da89 - _e(w) * dh) / _e(h)
        dc = (_e(a) * db - _e(b) * da) / _e(h * h) - dw / _e(np.sqrt(1.0 - w * w))
    den = 1.0 / np.tan(a78) - np.cos(th7) / np.tan(c)
    dden = -da78 / np.sin(a78) ** 2 + _e(np.sin(th7) / np.tan(c)) * dth7 + _e(np.cos(th7) / np.sin(c) ** 2) * dc
    R = np.sin(th7) / den
    dR = (_e(np.cos(th7)) * dth7 - _e(R) * dden) / _e(den)
    rate = cr * R
    dtorque = -_e(settings.force_n / rate**2) * (dcr * _e(R) + _e(cr) * dR)

    dead, perp = _margins(th2, dth2, th3, dth3)
    dt4 = -np.degrees(da78 + da89)  # type45_theta_p: theta_p = pi/2 - c
    dt5 = -np.degrees(np.sign(a89 - a78) * (da89 - da78))
    rows = [-(ds[-1] - ds[0])[None], (-dt4 / 10)[None], (dt5 / 10)[None], dead / 10, perp / 10,
            (-np.sign(r4) * dr4)[None]]  # fmt: skip
    return dtorque, np.concatenate([_flat(r, n) for r in rows])


def yaw_jacobian(design: lan.LanDesign, settings, t: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d torque, d constraints, d D_y) of synthesis.yaw_terms for one design: (grid, n), (rows, n), (grid, n)."""
    from ...linkages import spherical as sp

    n = len(next(iter(t.values())))
    z = np.zeros(n)
    g = lambda f: t.get(f, z)  # noqa: E731
    a24, a35, a45, psi, beta = design.alpha24, design.alpha35, design.alpha45, design.psi, design.beta
    r1, r2, r3 = design.r1y, design.r2y, design.r3y
    da24, da35, da45, dpsi, dbeta = g("alpha24"), g("alpha35"), g("alpha45"), g("psi"), g("beta")
    dr1, dr2, dr3 = g("r1y"), g("r2y"), g("r3y")
    s24, c24, s35, c35 = np.sin(a24), np.cos(a24), np.sin(a35), np.cos(a35)

    def axis5(tp, ty):
        """u5, its tangent, w = du5/dtheta_y and its tangent (spherical._u5, _closure_y_2)."""
        tp, ty = np.broadcast_arrays(np.asarray(tp, float), np.asarray(ty, float))
        phi = ty - psi
        sp_, cp = np.sin(phi), np.cos(phi)
        c, s = np.cos(tp), np.sin(tp)
        lx, ly, lz = s35 * cp, c35 + 0.0 * phi, -s35 * sp_
        dlx = _e(c35 * cp) * da35 + _e(s35 * sp_) * dpsi
        dly = _e(0.0 * phi) - s35 * da35
        dlz = _e(-c35 * sp_) * da35 + _e(s35 * cp) * dpsi
        u = (c * lx - s * ly, s * lx + c * ly, lz)
        du = (_e(c) * dlx - _e(s) * dly, _e(s) * dlx + _e(c) * dly, dlz)
        wx, wz = -s35 * sp_, -s35 * cp
        dwx = _e(-c35 * sp_) * da35 + _e(s35 * cp) * dpsi
        dwz = _e(-c35 * cp) * da35 + _e(-s35 * sp_) * dpsi
        return u, du, (c * wx, s * wx, wz), (_e(c) * dwx, _e(s) * dwx, dwz)

    def theta2(th2, u, du):
        """Axis 4, its tangent, du4/dtheta2 and the tangent of theta2, by implicit differentiation of the closure."""
        st, ct = np.sin(th2), np.cos(th2)
        u4 = (-c24 + 0.0 * th2, -s24 * ct, s24 * st)
        u4_a = (s24 + 0.0 * th2, -c24 * ct, c24 * st)  # du4/dalpha24 at fixed theta2
        v = (0.0 * th2, s24 * st, s24 * ct)  # du4/dtheta2
        d_2 = _dot(u, v)
        dphi = sum(_e(u4_a[i] * u[i]) * da24 + _e(u4[i]) * du[i] for i in range(3)) + np.sin(a45) * da45
        dth2 = -dphi / _e(d_2)
        du4 = tuple(_e(u4_a[i]) * da24 + _e(v[i]) * dth2 for i in range(3))
        return u4, du4, v, dth2

    TP, TY = lan.rom_grid(settings.n_p, settings.n_y)
    m5 = design.five_r
    # neutral pose: the yaw slider-crank's r4
    un, dun, _, _ = axis5(0.0, 0.0)
    th2n = sp.theta2_of_outputs(m5, 0.0, 0.0, lan.INVERSE_BRANCH)
    _, _, _, dth2n = theta2(th2n, un, dun)
    _, _, s0n, ds0n = _slider(r1, r2, r3, dr1, dr2, dr3, th2n - beta + 0.5 * np.pi, dth2n - dbeta)
    r4, dr4 = -s0n, -ds0n
    # the grid
    u, du, w, dw = axis5(TP, TY)
    with np.errstate(invalid="ignore"):
        th2 = sp.theta2_of_outputs(m5, TP, TY, lan.INVERSE_BRANCH, u5=u)
    u4, du4, v, dth2 = theta2(th2, u, du)
    th2y, dth2y = th2 - beta + 0.5 * np.pi, dth2 - dbeta  # wrap_angle: a constant shift
    th3, dth3, _, ds0 = _slider(r1, r2, r3, dr1, dr2, dr3, th2y, dth2y)
    dD = dr4 + ds0
    cr, dcr = _crank_rate(r2, dr2, th2y, dth2y, th3, dth3)
    # f2 = -d_2 / d_y of eq. (14)
    d_y, d_2 = _dot(u4, w), _dot(u, v)
    dd_y = _ddot(u4, du4, w, dw)
    st, ct = np.sin(th2), np.cos(th2)
    dv = (_e(0.0 * th2) + 0.0 * da24, _e(c24 * st) * da24 + _e(s24 * ct) * dth2, _e(c24 * ct) * da24 - _e(s24 * st) * dth2)
    dd_2 = _ddot(u, du, v, dv)
    f2 = -d_2 / d_y
    df2 = (-dd_2 - _e(f2) * dd_y) / _e(d_y)
    rate = f2 * cr
    dtorque = -_e(settings.force_n / rate**2) * (df2 * _e(cr) + _e(f2) * dcr)
    # theta5: signed angle at u5 from u4 to u3 (spherical._signed), u3 fixed by theta_p
    u3 = (-np.sin(TP), np.cos(TP), 0.0 * TP)
    p = _dot(u4, u)
    dp = _ddot(u4, du4, u, du)
    q = _dot(u3, u)
    dq = sum(_e(u3[i]) * du[i] for i in range(3))
    tp_ = tuple(u4[i] - p * u[i] for i in range(3))
    dtp = tuple(du4[i] - dp * _e(u[i]) - _e(p) * du[i] for i in range(3))
    tq = tuple(u3[i] - q * u[i] for i in range(3))
    dtq = tuple(-dq * _e(u[i]) - _e(q) * du[i] for i in range(3))
    cr_ = _cross(tp_, tq)
    Y, X = _dot(u, cr_), _dot(tp_, tq)
    dY = _ddot(u, du, cr_, _dcross(tp_, dtp, tq, dtq))
    dX = _ddot(tp_, dtp, tq, dtq)
    dth5 = (_e(X) * dY - _e(Y) * dX) / _e(X * X + Y * Y)
    dth5n = np.degrees(dth5) * lan.FORWARD_MODE
    # arc u2-u5 = arccos(-u5x)
    with np.errstate(invalid="ignore", divide="ignore"):
        darc = du[0] / _e(np.sqrt(1.0 - u[0] * u[0]))
    dreach = np.degrees(da24 + da45 - darc)
    dead, perp = _margins(th2y, dth2y, th3, dth3)
    rows = [dth5n / 10, -dth5n / 10, dreach / 10, dead / 10, perp / 10, (-np.sign(r4) * dr4)[None]]
    return _flat(dtorque, n), np.concatenate([_flat(r, n) for r in rows]), _flat(dD, n)
