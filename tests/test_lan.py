"""The lan shoulder chain (seed 004): Table 2 ranges, both directions, Jacobian, statics, singularities, torque."""

import numpy as np
import pytest

from exo_opt.devices.lan import mechanism as lan
from exo_opt.errors import ExoOptError, InputError
from exo_opt.linkages import slider_crank as sc
from exo_opt.linkages import spherical as sp
from exo_opt.numerics import finite_difference_jacobian

D = lan.table2_design()
# Table 2 prints dimensions to 0.01 mm / 0.01 deg; their rounding moves D by a few 0.01 mm,
# so D ranges are compared to 0.05 mm.
TOL_D_MM = 0.05


def test_table2_pitch_range():
    st = lan.inverse_unchecked(D, np.radians([-20.0, 0.0, 75.0]), 0.0)
    dp = st.D_p / lan.MM
    assert abs(dp[0] - lan.TABLE2_D_P_MM[0]) < TOL_D_MM
    assert abs(dp[1]) < 1e-9
    assert abs(dp[2] - lan.TABLE2_D_P_MM[1]) < TOL_D_MM
    assert np.all(np.diff(dp) > 0)  # +D_p <-> +theta_p, the sign Table 2 pins


def test_table2_yaw_range_over_the_rom_box():
    TP, TY = lan.rom_grid(96, 111)
    dy = lan.inverse_unchecked(D, TP, TY).D_y / lan.MM
    assert abs(dy.min() - lan.TABLE2_D_Y_MM[0]) < TOL_D_MM
    assert abs(dy.max() - lan.TABLE2_D_Y_MM[1]) < TOL_D_MM
    assert abs(lan.inverse_unchecked(D, 0.0, 0.0).D_y) < 1e-12


def test_other_5r_working_mode_does_not_give_table2():
    """The decision INVERSE_BRANCH = -1 is what Table 2 pins (assumption 4)."""
    TP, TY = lan.rom_grid(40, 45)
    m5 = D.five_r
    for branch, expect in ((lan.INVERSE_BRANCH, True), (-lan.INVERSE_BRANCH, False)):
        t2 = sp.theta2_of_outputs(m5, TP, TY, branch)
        t20 = sp.theta2_of_outputs(m5, 0.0, 0.0, branch)
        r4 = sc.neutral_r4(D.r1y, D.r2y, D.r3y, float(t20 - D.beta + np.pi / 2))
        s, _ = sc.slider_of_crank(sc.SliderCrank(D.r1y, D.r2y, D.r3y, r4), t2 - D.beta + np.pi / 2)
        ok = np.all(np.isfinite(s)) and abs(np.nanmin(s) / lan.MM - lan.TABLE2_D_Y_MM[0]) < 0.5 and abs(np.nanmax(s) / lan.MM - lan.TABLE2_D_Y_MM[1]) < 0.5
        assert ok == expect


def test_derived_r4_equals_printed():
    pc, yc = D.slider_cranks()
    # printed to 0.01 mm -> agreement within the 0.005 mm rounding
    assert abs(pc.r4 / lan.MM - lan.TABLE2_R4P_MM) < 0.005
    assert abs(yc.r4 / lan.MM - lan.TABLE2_R4Y_MM) < 0.005


def test_forward_inverse_round_trip_on_rom():
    TP, TY = lan.rom_grid(12, 12)
    st = lan.inverse_unchecked(D, TP, TY)
    fw = lan.forward_unchecked(D, st.D_p, st.D_y)
    # both directions are closed forms: round-off only
    assert np.max(np.abs(fw.theta_p - TP)) < 1e-10
    assert np.max(np.abs(fw.theta_y - TY)) < 1e-10


def test_spring_deflection_enters_as_D_minus_x():
    a = lan.solve_inverse(D, 0.3, 0.2)
    b = lan.solve_inverse(D, 0.3, 0.2, x_p=0.002, x_y=-0.001)
    assert abs(b.D_p - a.D_p - 0.002) < 1e-12 and abs(b.D_y - a.D_y + 0.001) < 1e-12


@pytest.mark.parametrize("tp,ty", [(0, 0), (-18, -38), (70, 65), (30, -20), (-15, 60)])
def test_jacobian_fd_and_virtual_work(tp, ty):
    st = lan.solve_inverse(D, np.radians(tp), np.radians(ty))
    J = lan.jacobian(D, st)

    def fwd(q):
        s = lan.forward_unchecked(D, q[0], q[1])
        return np.array([s.theta_p, s.theta_y])

    Jfd = finite_difference_jacobian(fwd, np.array([st.D_p, st.D_y]), h=1e-7)
    # h = 1e-7 m on O(1e-2 m) arms: truncation ~1e-10, round-off ~1e-9 relative -> 1e-6 is safe
    assert np.allclose(J, Jfd, rtol=1e-6, atol=1e-6 * np.abs(J).max())
    F = np.array([180.0, -120.0])
    s = lan.statics(D, st, F[0], F[1])
    Q = np.array([s.Q_p, s.Q_y])
    dD = np.array([1e-4, -2e-4])
    # F . dD = Q . dtheta for the linearised map: exact up to round-off
    assert abs(F @ dD - Q @ (J @ dD)) < 1e-12 * (abs(F) @ abs(dD)) * 1e3
    # Q = J^-T F as well, and eq. (17)'s structure: tau_y depends on tau_2 only
    assert np.allclose(np.linalg.solve(J.T, F), Q, rtol=1e-10)
    s2 = lan.statics(D, st, 500.0, F[1])
    assert abs(s2.tau_y - s.tau_y) < 1e-12


def test_singularity_statements_of_the_seed():
    """Sect. 3.3 prints whole degrees (no "about"): Types 2-5 within the printing, 0.5 deg."""
    s = lan.singularity_statements(D)
    assert abs(s.type2_max_theta_p_deg + 35) <= 0.5
    assert abs(s.type3_max_theta_p_deg_over_rom_yaw + 24) <= 0.5
    assert abs(s.type4_theta_p_deg + 30) <= 0.5
    assert abs(s.type5_theta_p_deg - 89) <= 0.5


def test_type1_curve_from_the_contour_is_the_root_and_misses_the_seeds_57():
    """The contour's Type 1 extreme over the ROM pitch is the root of sin(theta5) at the box edge
    theta_p = -20 deg (brentq, independent of the grid): -56.25 deg, where cos(theta5) = -1. The
    seed prints -57 (whole degrees), so ours lies 0.75 deg off, beyond its half-degree printing:
    the study calls it 'deviates (unexplained)'."""
    s = lan.singularity_statements(D)
    root = lan.type1_theta_y_deg(D, lan.ROM_THETA_P_DEG[0])
    # linear interpolation of the contour on a 0.67 x 0.92 deg grid: within 0.01 deg of the root
    assert s.type1_max_theta_y_deg_over_rom_pitch == pytest.approx(root, abs=0.01)
    tp, ty = np.radians(lan.ROM_THETA_P_DEG[0]), np.radians(root)
    t5 = sp.joint_angles(D.five_r, tp, ty, sp.theta2_of_outputs(D.five_r, tp, ty, lan.INVERSE_BRANCH))[1]
    assert np.cos(t5) == pytest.approx(-1.0, abs=1e-9)  # Links 3 and 4 coplanar, theta5 = 180 deg
    assert abs(root + 57) > 0.5  # outside the seed's printing
    # the curve falls with theta_p, so the ROM's highest point is the box edge
    assert lan.type1_theta_y_deg(D, -10.0) < root < lan.type1_theta_y_deg(D, -30.0)


def test_no_singularity_inside_rom():
    TP, TY = lan.rom_grid(30, 30)
    g = lan.joint_margins(D, lan.inverse_unchecked(D, TP, TY))
    for k, v in g.items():
        assert np.all(np.isfinite(v)) and np.all(v > 0), k


def test_nearest_singularity_types_and_never_nan():
    cases = [
        ((-29.5, 0.0), 4, False, True),  # 0.5 deg from Type 4
        ((0.0, 0.0), None, False, False),
        ((-45.0, 23.0), 2, True, True),  # inside the Type 2 circle: no assembly
        ((0.0, -75.0), 1, True, True),  # across Type 1: other assembly mode
        ((-30.0, 75.0), 3, True, True),  # across Type 3
    ]
    for (tp, ty), kind, crossed, singular in cases:
        ns = lan.nearest_singularity(D, np.radians(tp), np.radians(ty))
        if kind is not None:
            assert ns.nearest.type == kind, (tp, ty, ns)
        assert ns.nearest.crossed == crossed and ns.singular == singular
        for row in ns.all:
            assert np.isfinite(row.joint_margin_deg)
            assert row.distance_deg is None or np.isfinite(row.distance_deg)
    ns = lan.nearest_singularity(D, np.radians(-29.5), 0.0)
    assert abs(ns.nearest.distance_deg - 0.5) < 1e-6  # Types 4/5 distances are exact


def test_checked_entry_points_raise_clear_errors():
    with pytest.raises(ExoOptError, match="Type 4"):
        lan.solve_inverse(D, np.radians(-35), 0.0)
    with pytest.raises(ExoOptError, match="Type 1"):
        lan.solve_inverse(D, 0.0, np.radians(-75))
    with pytest.raises(ExoOptError, match="reach"):
        lan.solve_forward(D, 0.5, 0.0)
    with pytest.raises(ExoOptError, match="finite"):
        lan.solve_inverse(D, float("nan"), 0.0)


def test_torque_capability_work_conservation_and_scaling():
    TP, TY = lan.rom_grid(39, 45)
    st = lan.inverse_unchecked(D, TP, TY)
    c23 = lan.torque_capability(D, st, 890.0)
    c14 = lan.torque_capability(D, st, 220.0)
    assert np.allclose(c14.pitch * 890 / 220, c23.pitch) and np.allclose(c14.yaw * 890 / 220, c23.yaw)
    # integral mean of Q_p over theta_p = F dD_p / dtheta_p (virtual work); trapezoid on 401 points: 1e-4 relative
    tp = np.radians(np.linspace(-20, 75, 401))
    s0 = lan.inverse_unchecked(D, tp, 0.0)
    q = lan.statics(D, s0, 890.0, 0.0).Q_p
    ideal = 890.0 * (s0.D_p[-1] - s0.D_p[0]) / (tp[-1] - tp[0])
    assert abs(np.trapezoid(q, tp) / (tp[-1] - tp[0]) - ideal) < 1e-4 * ideal


def test_rom_mean_pitch_capability_is_work_conservation_and_the_seed_44():
    """Integral ROM mean of |tau_p| = (F dD_p / dtheta_p) x mean of sec(theta_y), independently of the statics code.

    Q_p does not depend on theta_y at F_y = 0 and tau_p = Q_p / cos(theta_y) (assumption 5), so the box mean separates:
    the theta_p factor is work conservation (D_p from the kinematics only) and the sec factor is closed form.
    """
    TP, TY = lan.rom_grid(201, 201)
    st = lan.inverse_unchecked(D, TP, TY)
    mean = lan.rom_mean(lan.torque_capability(D, st, 890.0).pitch, TP, TY)
    tp0, tp1 = np.radians(lan.ROM_THETA_P_DEG)
    ty0, ty1 = np.radians(lan.ROM_THETA_Y_DEG)
    dD = lan.inverse_unchecked(D, np.array([tp0, tp1]), 0.0).D_p
    gd = lambda y: np.log(np.abs(1 / np.cos(y) + np.tan(y)))  # noqa: E731  integral of sec
    ideal = 890.0 * (dD[1] - dD[0]) / (tp1 - tp0) * (gd(ty1) - gd(ty0)) / (ty1 - ty0)
    # trapezoid rule, 201 x 201 points on smooth integrands (sec 70 deg = 2.9): O(h^2) ~ 2e-4 relative
    assert abs(mean / ideal - 1) < 5e-4
    # the seed's 44 N·m (Sect. 2.2), printed to 2 significant figures: +-0.5 N·m
    assert abs(mean - 44.0) < 0.5
    # a plain mean of grid values is a biased quadrature: on 39 x 45 points it overshoots by > 3 %
    TPc, TYc = lan.rom_grid(39, 45)
    plain = np.mean(lan.torque_capability(D, lan.inverse_unchecked(D, TPc, TYc), 890.0).pitch)
    assert plain > 1.03 * ideal and abs(lan.rom_mean(lan.torque_capability(D, lan.inverse_unchecked(D, TPc, TYc), 890.0).pitch, TPc, TYc) / ideal - 1) < 5e-3


@pytest.mark.parametrize("tp,ty", [(0, 0), (-18, -38), (70, 65), (30, -20)])
def test_virtual_work_against_the_forward_map_not_the_jacobian(tp, ty):
    """F . dD = Q . dtheta with dtheta from the forward solver (central difference), not from lan.jacobian."""
    st = lan.solve_inverse(D, np.radians(tp), np.radians(ty))
    F = np.array([180.0, -120.0])
    s = lan.statics(D, st, F[0], F[1])
    Q = np.array([s.Q_p, s.Q_y])
    for dD in (np.array([1e-6, 0.0]), np.array([0.0, 1e-6]), np.array([1e-6, -2e-6])):
        a = lan.forward_unchecked(D, st.D_p + dD[0], st.D_y + dD[1])
        b = lan.forward_unchecked(D, st.D_p - dD[0], st.D_y - dD[1])
        dth = np.array([a.theta_p - b.theta_p, a.theta_y - b.theta_y]) / 2
        # central difference with 1e-6 m steps on O(1e-2 m) lever arms: truncation ~1e-8, round-off ~1e-10 relative
        assert abs(F @ dD - Q @ dth) < 1e-6 * (abs(F) @ abs(dD))
    # tau_p is the torque about the arm-fixed axis a x u3: tau_p cos(theta_y) = Q_p (assumption 5)
    assert abs(s.tau_p * np.cos(st.theta_y) - s.Q_p) < 1e-12 * abs(s.Q_p)


def test_theta_y_at_90_deg_is_refused_not_a_huge_torque():
    # domain errors name the quantity and its unit, not a command-line flag (the CLI adds --theta-y)
    with pytest.raises(InputError, match="theta_y = 90 deg") as exc:
        lan.solve_inverse(D, 0.0, np.radians(90.0))
    assert exc.value.quantities == ("theta_y",) and "--" not in str(exc.value)
    with pytest.raises(ExoOptError, match="theta_y"):
        lan.solve_inverse(D, np.radians(40.0), np.radians(-400.0))
