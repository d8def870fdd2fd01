"""Spherical 4R (eqs. (6), (7), (10), (15)) and 5R (eqs. (12)-(14)) of seed 004, unit-vector form."""

import numpy as np

from exo_opt.devices.lan import mechanism as lan
from exo_opt.linkages import spherical as sp
from exo_opt.numerics import finite_difference_jacobian

D = lan.table2_design()


def _angle_at(at, p, q):
    tp = p - (p @ at) * at
    tq = q - (q @ at) * at
    return np.arccos(np.clip(tp @ tq / np.linalg.norm(tp) / np.linalg.norm(tq), -1, 1))


def test_4r_vector_triangle_satisfies_sine_rule_and_napier():
    m = D.four_r
    for th7 in np.radians([20.0, 55.0, 90.0, 140.0]):
        c = sp.arc_c(m, th7)
        z7 = np.array([1.0, 0, 0])
        z9 = np.array([np.cos(c), np.sin(c), 0])
        z8 = np.array([np.cos(m.alpha78), np.sin(m.alpha78) * np.cos(th7), np.sin(m.alpha78) * np.sin(th7)])
        assert abs(z8 @ z9 - np.cos(m.alpha89)) < 1e-12  # closure
        assert abs(_angle_at(z7, z8, z9) - th7) < 1e-9  # theta7 is the triangle's angle at z7
        th9 = _angle_at(z9, z7, z8)
        # eq. (6), sine rule
        assert abs(np.sin(th7) / np.sin(m.alpha89) - np.sin(th9) / np.sin(m.alpha78)) < 1e-12
        # eq. (7), Napier's analogy with c = 3pi/2 - theta1
        th1 = sp.theta1_of_theta7(m, th7)
        lhs = np.tan((m.alpha89 + m.alpha78) / 2)
        rhs = np.cos((th7 - th9) / 2) / np.cos((th7 + th9) / 2) * np.tan((1.5 * np.pi - th1) / 2)
        assert abs(lhs - rhs) < 1e-9 * abs(lhs)
        # our theta9 from the vectors is the sine-rule root printed as eq. (6) or its supplement
        assert min(abs(th9 - sp.theta9(m, th7)), abs(np.pi - th9 - sp.theta9(m, th7))) < 1e-9


def test_4r_rate_eq10_vs_finite_difference_and_inverse():
    m = D.four_r
    for th7 in np.radians([30.0, 70.0, 120.0]):
        fd = finite_difference_jacobian(lambda q: np.atleast_1d(sp.theta1_of_theta7(m, q[0])), np.array([th7]))[0, 0]
        assert abs(sp.rate_4r(m, th7) - fd) < 1e-7 * max(1.0, abs(fd))  # central differences, h = 1e-6
        assert abs(sp.theta7_of_theta1(m, sp.theta1_of_theta7(m, th7)) - th7) < 1e-10


def test_4r_types_4_and_5():
    t4, t5 = np.degrees(sp.type45_theta_p(D.four_r))
    assert abs(t4 + 30.0) < 0.01 and abs(t5 - 88.86) < 0.01  # seed: -30 and 89 deg
    assert abs(sp.theta8(D.four_r, 1e-9) - np.pi) < 1e-6  # theta8 = 180 at Type 4 (seed)
    assert abs(sp.theta8(D.four_r, np.pi - 1e-9)) < 1e-6  # theta8 = 0 at Type 5


def test_5r_forward_inverse_closure_and_eq13():
    m = D.five_r
    TP, TY = lan.rom_grid(9, 9)
    t2 = sp.theta2_of_outputs(m, TP, TY, lan.INVERSE_BRANCH)
    assert np.max(np.abs(sp.closure(m, TP, TY, t2))) < 1e-12
    ty = sp.theta_y_of_inputs(m, TP, t2, lan.FORWARD_MODE)
    assert np.max(np.abs(np.angle(np.exp(1j * (ty - TY))))) < 1e-10
    # eq. (13) with z = z1 . u5 (reflected arccos) equals eq. (12)'s theta3 everywhere in the ROM
    a = sp.theta3_eq13(m, TP, TY)
    b = sp.theta3_of_theta_y(m, TY)
    assert np.max(np.abs(a - b)) < 1e-9


def test_5r_f1_f2_vs_finite_difference():
    m = D.five_r
    for tp, ty in [(0.0, 0.0), (40.0, 50.0), (-15.0, -30.0), (70.0, 65.0)]:
        tp, ty = np.radians(tp), np.radians(ty)
        t2 = sp.theta2_of_outputs(m, tp, ty, lan.INVERSE_BRANCH)
        f1, f2 = sp.f12(m, tp, ty, t2)
        fd = finite_difference_jacobian(lambda q: np.atleast_1d(sp.theta_y_of_inputs(m, q[0], q[1], lan.FORWARD_MODE)), np.array([tp, t2]))
        assert np.allclose([f1, f2], fd[0], rtol=1e-6, atol=1e-8)  # central differences, h = 1e-6 rad


def test_5r_other_mode_is_a_different_configuration():
    m = D.five_r
    t2 = sp.theta2_of_outputs(m, 0.0, 0.0, lan.INVERSE_BRANCH)
    other = sp.theta_y_of_inputs(m, 0.0, t2, -lan.FORWARD_MODE)
    assert np.isfinite(other) and abs(other) > np.radians(10)  # the mirror assembly is far from theta_y = 0


def test_5r_closure_gradient_vs_drake_autodiff():
    """The analytic closure gradient (basis of f1, f2, eq. (14)) against Drake's AutoDiffXd."""
    from pydrake.autodiffutils import InitializeAutoDiff

    m = D.five_r
    for q in ([0.3, 0.2, 1.4], [-0.3, -0.6, 0.7], [1.2, 1.1, 2.0]):
        x = InitializeAutoDiff(np.array(q)).ravel()
        ad = np.asarray(sp.closure(m, x[0], x[1], x[2])).item().derivatives()
        # forward-mode AD and the hand derivation are both exact: round-off only
        assert np.allclose(ad, sp.closure_gradient(m, *q), rtol=0, atol=1e-13)


def test_5r_axes_from_rotation_matrices():
    """u4, u5 of the module against an independent build from link rotations (scipy Rotation), docstring convention:
    Link 2 turns by theta2 about u2 = -x1 carrying axis 4 (arc alpha24 from u2, towards -y1 at theta2 = 0); Link 3 is
    Rz(theta_p) Ry(theta_y - psi) carrying axis 5 at arc alpha35 from u3 = y1 in its x-y plane. Of the 16 sign choices
    of (u2, start of axis 4, side of axis 5, sign of psi), only this one gives both r4y = 44.27 mm and Table 2's D_y
    range (checked by hand in the review; the Table 2 tests in test_lan.py pin it)."""
    from scipy.spatial.transform import Rotation as R

    m = D.five_r
    for tp, ty, t2 in [(0.3, 0.2, 1.4), (-0.3, -0.6, 0.7), (1.2, 1.1, 2.0)]:
        u4 = R.from_rotvec(-t2 * np.array([1.0, 0, 0])).apply([-np.cos(m.alpha24), -np.sin(m.alpha24), 0.0])
        u5 = R.from_euler("ZY", [tp, ty - m.psi]).apply([np.sin(m.alpha35), np.cos(m.alpha35), 0.0])
        assert np.allclose(sp.u4_axis(m, t2), u4, atol=1e-14) and np.allclose(sp.u5_axis(m, tp, ty), u5, atol=1e-14)


def test_shared_axis5_helpers_equal_the_separate_functions_bit_for_bit():
    """theta5_of, yaw_rate_theta5_arc and the u5= arguments of theta2_of_outputs and arc_u2_u5 (axis 5 computed
    once by the caller) give the numbers of joint_angles, f12 and arc_u2_u5 exactly, NaNs included, on a grid
    wider than the ROM (the Type 2 region does not assemble) for Table 2 and a perturbed 5R."""
    tp, ty = np.meshgrid(np.radians(np.linspace(-60, 100, 23)), np.radians(np.linspace(-100, 120, 19)), indexing="ij")
    for m in (D.five_r, sp.Spherical5R(D.alpha24 + 0.1, D.alpha35 - 0.2, D.alpha45, D.psi + 0.15)):
        u5 = sp._u5(m, *sp._floats(tp, ty))
        with np.errstate(invalid="ignore"):
            t2 = sp.theta2_of_outputs(m, tp, ty, lan.INVERSE_BRANCH)
            same = [(sp.theta2_of_outputs(m, tp, ty, lan.INVERSE_BRANCH, u5=u5), t2),
                    (sp.theta5_of(m, tp, ty, t2, u5=u5), sp.joint_angles(m, tp, ty, t2)[1]),
                    (sp.arc_u2_u5(m, tp, ty, u5=u5), sp.arc_u2_u5(m, tp, ty))]
            f2, th5, arc = sp.yaw_rate_theta5_arc(m, tp, ty, t2, u5=u5)
            same += [(f2, sp.f12(m, tp, ty, t2)[1]), (th5, same[1][1]), (arc, same[2][1])]
        for got, ref in same:
            assert got.shape == ref.shape and got.tobytes() == ref.tobytes()
        assert np.isnan(t2).any() and np.isfinite(t2).any()
