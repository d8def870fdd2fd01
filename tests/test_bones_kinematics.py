"""BONES inverse kinematics and Jacobians (seed 003, eqs. 4.1-4.15, Appendix A.2): physics checks."""

import itertools

import numpy as np
import pytest

from exo_opt.devices.bones.model import DEFAULT_GEOMETRY as G, make_geometry
from exo_opt.errors import ExoOptError
from exo_opt.devices.bones import kinematics as kin
from exo_opt.numerics import finite_difference_jacobian

RNG = np.random.default_rng(3)
LO, HI = np.array(G.joint_lower_rad), np.array(G.joint_upper_rad)
POSES = [np.zeros(4), np.radians([-50, 0, 0, 0]), *(LO + (HI - LO) * RNG.random((6, 4)))]


@pytest.mark.parametrize("theta", POSES)
def test_cylinder_jacobian_matches_finite_differences_and_autodiff(theta):
    J = kin.cylinder_jacobian_unchecked(theta, G)
    # central differences, h = 1e-6 rad: truncation ~h^2 |q'''| ~ 1e-13 m, rounding ~1e-16 m / 1e-6 = 1e-10 m/rad
    J_fd = finite_difference_jacobian(lambda t: kin.cylinder_lengths_unchecked(t, G), theta)
    assert np.allclose(J, J_fd, atol=1e-8, rtol=0)
    # forward-mode AD is exact to rounding: 1e-12 m/rad on entries of ~0.05 m/rad
    assert np.allclose(J, kin.cylinder_jacobian_autodiff(theta, G), atol=1e-12, rtol=0)


@pytest.mark.parametrize("theta", POSES)
def test_virtual_work_through_the_linkage(theta):
    """F . dq = tau . dtheta with tau = J_c^T F (4.13), for random forces and a small motion."""
    F = RNG.uniform(-657, 718, 5)
    dth = 1e-6 * RNG.standard_normal(4)
    dq = kin.cylinder_lengths_unchecked(theta + dth, G) - kin.cylinder_lengths_unchecked(theta - dth, G)
    tau = kin.cylinder_jacobian_unchecked(theta, G).T @ F
    # second-order accurate: relative error ~|dth|^2 ~ 1e-12; 1e-6 leaves room for rounding of dq (~1e-16/1e-6)
    assert F @ dq == pytest.approx(tau @ (2 * dth), rel=1e-6)


def test_rods_are_straight_and_rigid():
    """TTV, YT, TEC collinear with |TTV - YT| = LS (4.3); TEC moves on a sphere about S (4.1)."""
    for theta in POSES:
        p = kin.points(theta, G)
        a, b = p["TTV"] - p["YT"], p["TEC"] - p["YT"]
        assert np.linalg.norm(a) == pytest.approx(G.ls_top_m, rel=1e-12)
        assert np.linalg.norm(np.cross(a, b)) == pytest.approx(0.0, abs=1e-12)
        assert a @ b < 0  # YT lies between TTV and TEC
        assert np.linalg.norm(p["TEC"]) == pytest.approx(np.linalg.norm(G.tec0), rel=1e-12)
        assert np.linalg.norm(p["BTV"] - p["YB"]) == pytest.approx(G.ls_bottom_m, rel=1e-12)


def test_home_points_are_the_documented_geometry():
    p = kin.points(np.zeros(4), G)
    assert np.allclose(p["TEC"], [0.263, -0.075, 0.075 + 2.25 * kin.INCH])
    assert np.allclose(p["BEC"], [0.263, -0.075 - 3 * kin.INCH, -0.075])
    assert np.allclose(p["E"], [0.288, 0, 0])


def test_elbow_cylinder_law_of_cosines():
    """q5 of (4.11) equals the distance between CEB and CER placed by the angles of (4.10)."""
    b, c = G.elbow_b_m, G.elbow_c_m
    for th4 in np.radians([0, 12, 48, 84]):
        ceb = c * np.array([np.cos(G.beta1_rad), np.sin(G.beta1_rad)])
        ang = G.beta1_rad + (th4 + np.pi - G.beta1_rad - G.beta2_rad)  # from E->S through alpha
        cer = b * np.array([np.cos(ang), np.sin(ang)])
        assert kin.elbow_length(th4, G) == pytest.approx(np.linalg.norm(cer - ceb), rel=1e-12)


def test_joint_box_reachable_within_strokes():
    """The design claim: every cylinder stays in its stroke over the whole joint box (7^4 grid)."""
    grid = itertools.product(*[np.linspace(a, b, 7) for a, b in zip(LO, HI)])
    for theta in grid:
        kin.check_strokes(kin.cylinder_lengths_unchecked(np.array(theta), G), G)


def test_diamond_cylinder_margins_are_plausible():
    """Dead length (retracted - stroke) >= 88 mm for every cylinder (assumption 6)."""
    for c in G.cylinders:
        assert c.retracted_m - c.stroke_m >= 0.088 - 1e-9


@pytest.mark.parametrize("theta", POSES[1:])
def test_arm_jacobian_matches_finite_differences(theta):
    theta = theta.copy()
    theta[3] = max(theta[3], np.radians(10))
    J = kin.arm_jacobian(theta, G)
    # same central-difference error budget as above
    J_fd = finite_difference_jacobian(lambda t: kin.wrist_and_swivel_unchecked(t, G), theta)
    assert np.allclose(J, J_fd, atol=1e-8, rtol=0)


def test_wrist_position_is_arm_lengths_away():
    theta = np.radians([10, 20, 30, 40])
    w = kin.wrist_and_swivel_unchecked(theta, G)[:3]
    e = kin.points(theta, G)["E"]
    assert np.linalg.norm(e) == pytest.approx(G.upper_arm_m)
    assert np.linalg.norm(w - e) == pytest.approx(G.forearm_m)
    # elbow flexion angle between upper arm and forearm
    assert np.degrees(np.arccos((w - e) @ e / np.linalg.norm(e) / G.forearm_m)) == pytest.approx(40.0)


def test_bad_angles_raise_clear_errors():
    with pytest.raises(ExoOptError, match="theta2 .* outside"):
        kin.cylinder_lengths(np.radians([0, 60, 0, 0]), G)
    with pytest.raises(ExoOptError, match="4 joint angles"):
        kin.cylinder_lengths([0, 0, 0], G)
    with pytest.raises(ExoOptError, match="finite"):
        kin.cylinder_lengths([0, np.nan, 0, 0], G)
    with pytest.raises(ExoOptError, match="swivel angle is undefined"):
        kin.arm_jacobian(np.zeros(4), G)


def test_long_arm_corner_is_unreachable():
    g = make_geometry(0.444)
    with pytest.raises(ExoOptError, match="unreachable.*cylinder 3"):
        kin.cylinder_lengths(np.radians([50, -45, 81, 0]), g)


@pytest.mark.parametrize("upper_arm_m", [0.279, 0.288, 0.444])
def test_the_studys_joint_box_scan_is_the_per_pose_evaluation_of_every_grid_pose(upper_arm_m):
    """The study evaluates q1-q4 on the n^3 shoulder poses and q5 on the n elbow angles (q1-q4 do not depend on the
    elbow, q5 only on it): the assembled n^4 table is the per-pose cylinder_lengths_unchecked of every grid row,
    bit for bit, so the reach figures are those of the full scan."""
    from exo_opt.devices.bones.study import _joint_box_reach

    geom, n = make_geometry(upper_arm_m), 5
    grid = np.array(list(itertools.product(*[np.linspace(a, b, n) for a, b in zip(geom.joint_lower_rad,
                                                                                  geom.joint_upper_rad)])))
    Q = np.array([kin.cylinder_lengths_unchecked(t, geom) for t in grid])
    lo_q = np.array([c.retracted_m for c in geom.cylinders]) - 1e-9
    hi_q = np.array([c.extended_m for c in geom.cylinders]) + 1e-9
    qmin, qmax, count, fraction = _joint_box_reach(geom, n)
    assert count == n ** 4
    assert qmin.tobytes() == Q.min(axis=0).tobytes() and qmax.tobytes() == Q.max(axis=0).tobytes()
    assert fraction == float(np.mean(np.all((Q >= lo_q) & (Q <= hi_q), axis=1)))
