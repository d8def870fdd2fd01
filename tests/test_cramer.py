"""CRAMER wrist robot (Chapter 3 + Appendix A.1, 003_8ea54077b29026e5.txt): kinematics, Jacobian, statics, ROM."""

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog
from hypothesis import given, settings
from hypothesis import strategies as st_h

from exo_opt.devices.cramer.model import (
    DEFAULT_GEOMETRY as G,
    KGF_CM_TO_NM,
    ROM_DEG,
    SERVO_TORQUE_KGF_CM,
    TABLE_3_1_PRINTED_DEG,
    WRIST_ANGLES,
    CramerGeometry,
)
from exo_opt.errors import ExoOptError
from exo_opt.devices.cramer import kinematics as k
from exo_opt.devices.cramer import statics as st
from exo_opt.numerics import finite_difference_jacobian
from exo_opt.numerics import rot_y, rot_z

RNG = np.random.default_rng(3)
LO = np.radians([ROM_DEG[n][0] for n in WRIST_ANGLES])
HI = np.radians([ROM_DEG[n][1] for n in WRIST_ANGLES])
# random poses inside the Table 3.1 box plus its 8 corners
POSES = [*RNG.uniform(LO, HI, size=(25, 3)), *(np.array(c) for c in itertools.product(*zip(LO, HI)))]


def test_rotation_is_drake_zyx_and_printed_eq_3_3_is_not_a_rotation():
    from pydrake.math import RollPitchYaw

    for th in POSES:
        f, r, s = th
        drake = RollPitchYaw(s, -r, f).ToRotationMatrix().matrix()  # R_z(yaw) R_y(pitch) R_x(roll)
        # 1e-12: both are products of the same elementary rotations; only round-off differs
        assert np.allclose(k.rotation(th), drake, atol=1e-12)
    th = np.radians([20.0, 10.0, 30.0])
    printed = k.rotation(th).copy()
    printed[2, 0] = 0.0  # eq. (3.3) as printed
    assert np.linalg.norm(printed.T @ printed - np.eye(3)) > 0.1  # sin(10 deg) = 0.17 off: not a rotation


def test_rotation_partials_against_finite_differences():
    for th in POSES[:10]:
        dM = k.rotation_partials(th)
        fd = finite_difference_jacobian(lambda t: k.rotation(t).ravel(), th)
        # 1e-8: central differences with h = 1e-6 on entries of size 1 (error ~ h^2 + eps/h)
        assert np.allclose(np.stack([dM[i].ravel() for i in range(3)], axis=1), fd, atol=1e-8)


def test_home_servo_angles_closed_form():
    A, C, B0, D0 = G.points()
    q = k.servo_angles(np.zeros(3))
    q11 = -np.arctan2(B0[2] - A[2], B0[0] - A[0])  # eq. (3.4) at home; y0 = 0 plane gives q12 = 0
    assert np.allclose(q, [q11, 0.0, -q11, 0.0], atol=1e-15)
    assert np.degrees(q11) == pytest.approx(10.8855, abs=1e-4)  # atan(50/260) for the chosen geometry


def test_servo_angles_close_the_chain():
    """The rod set by q (gimbal frames of Sect. 3.4.1) passes through B and D (eqs. 3.4-3.7 inverted)."""
    A, C, _, _ = G.points()
    for th in POSES:
        B, D = k.grip_points(th)
        uB, uD = k.rod_axes(k.servo_angles(th))
        # 1e-12 m: a cross product of unit vectors and ~0.3 m lever arms, round-off only
        assert np.linalg.norm(np.cross(uB, B - A)) < 1e-12 and np.dot(uB, B - A) > 0
        assert np.linalg.norm(np.cross(uD, D - C)) < 1e-12 and np.dot(uD, D - C) > 0


def test_jacobian_A1_against_finite_differences():
    for th in POSES:
        J = k.jacobian(th)
        fd = finite_difference_jacobian(k.servo_angles, th)
        # 1e-8 rad/rad: entries are O(0.5); central-difference error ~ h^2 q''' + eps/h ~ 1e-10
        assert J.shape == (4, 3)
        assert np.allclose(J, fd, atol=1e-8)


def test_virtual_work_servo_vs_wrist():
    """tau_servo . dq = (J^T tau_servo) . dtheta for small wrist motions."""
    for th in POSES[:15]:
        tau = RNG.uniform(-1, 1, 4) * G.servo_torque
        dth = RNG.normal(size=3) * 1e-6
        dq = k.servo_angles(th + dth) - k.servo_angles(th - dth)
        lhs, rhs = tau @ dq, k.wrist_torque(th, tau) @ (2 * dth)
        # 1e-6 relative: the central difference is exact to O(|dth|^3) ~ 1e-18 plus round-off ~ 1e-10
        assert lhs == pytest.approx(rhs, rel=1e-6)


def _wrist_torque_from_rod_forces(th, tau):
    """Independent statics: servo torques -> force of each rod on the grip -> torque about O -> E^T."""
    A, C, _, _ = G.points()
    B, D = k.grip_points(th)
    q = k.servo_angles(th)
    y0, z0 = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    T = np.zeros(3)
    for P, X, u, (q1, _), (t1, t2) in zip((A, C), (B, D), k.rod_axes(q), (q[:2], q[2:]), (tau[:2], tau[2:])):
        r = X - P
        a1, a2 = y0, rot_y(q1) @ z0  # servo axes y_{.,0} and z_{.,1} (Sect. 3.4.1)
        # rod equilibrium: t1 + a1.(r x F) = 0, t2 + a2.(r x F) = 0, F perpendicular to the rod
        F_on_rod = np.linalg.solve(np.vstack([np.cross(a1, r), np.cross(a2, r), u]), [-t1, -t2, 0.0])
        T += np.cross(X, -F_on_rod)  # the grip feels -F at X
    f, rr, _ = th
    E = np.column_stack([z0, -rot_z(f) @ y0, rot_z(f) @ rot_y(-rr) @ np.array([1.0, 0.0, 0.0])])  # omega = E thdot
    return E.T @ T


def test_jt_statics_equals_rod_force_statics():
    for th in POSES:
        tau = RNG.uniform(-1, 1, 4) * G.servo_torque
        # 1e-9 N m: two exact formulations of the same statics, linear solves of size 3
        assert np.allclose(k.wrist_torque(th, tau), _wrist_torque_from_rod_forces(th, tau), atol=1e-9)


def test_table_3_1_box_reachable():
    """Assumption 1: every combination on an 11^3 grid of the Table 3.1 box meets every limit."""
    grid = [np.radians(np.linspace(*ROM_DEG[n], 11)) for n in WRIST_ANGLES]
    bad = [t for t in itertools.product(*grid) if k.violations(np.array(t))]
    assert bad == []


@pytest.mark.parametrize("axis, deg, limit", [(0, 120.0, "rod_rod_m"), (1, 50.0, "rod_forearm_m"),
                                              (2, -140.0, "rod_forearm_m")])
def test_beyond_rom_unreachable_with_reason(axis, deg, limit):
    th = np.zeros(3)
    th[axis] = np.radians(deg)
    assert limit in k.violations(th)
    with pytest.raises(ExoOptError, match="unreachable"):
        k.require_reachable(th)


def test_rod_pointing_back_is_an_error():
    """B_x <= A_x (the text: outside the workspace) is reported, never wrapped by arctan2."""
    g = CramerGeometry(A=(-0.05, 0.0, 0.12), C=(-0.05, 0.0, -0.12), bushing_min=0.05)
    th = np.radians([0.0, 100.0, 0.0])  # radial deviation swings B behind A
    with pytest.raises(ExoOptError, match="point back"):
        k.servo_angles(th, g)
    assert k.violations(th, g) == ["rod_points_back"]


def test_axis_torque_limits_against_linprog_and_home_closed_form():
    tau = G.servo_torque
    for th in POSES[:6]:
        J = k.jacobian(th)
        lim = st.axis_torque_limits(J, tau)
        for i in range(3):
            # maximise t s.t. J^T x = t e_i, |x_j| <= tau  (variables x (4), t)
            A_eq = np.hstack([J.T, -np.eye(3)[:, [i]]])
            res = linprog(c=[0, 0, 0, 0, -1], A_eq=A_eq, b_eq=np.zeros(3),
                          bounds=[(-tau, tau)] * 4 + [(0, None)], method="highs")
            # 1e-7 relative: HiGHS optimality tolerance vs Qhull facet round-off
            assert lim[i] == pytest.approx(res.x[-1], rel=1e-7)
        assert st.isotropic_torque(J, tau) <= lim.min() + 1e-12
    # home: each axis is driven by one servo pair with the other pair cancelling (J has 2 zeros per column)
    J0 = k.jacobian(np.zeros(3))
    assert st.axis_torque_limits(J0, tau) == pytest.approx(2 * tau * np.abs(J0[[1, 0, 3], [0, 1, 2]]), rel=1e-12)


def test_seed_numbers():
    # Sect. 3.3: 30 kg cm per servo; 1 kgf cm = 9.80665e-2 N m exactly
    assert G.servo_torque == pytest.approx(SERVO_TORQUE_KGF_CM * KGF_CM_TO_NM) == pytest.approx(2.941995)
    # Table 3.1 reading (assumption 7): max - min gives the printed range column, shifted by one row
    spans = {n: v[1] - v[0] for n, v in TABLE_3_1_PRINTED_DEG.items()}
    assert spans == {"theta_R": 25.0, "theta_F": 160.0, "theta_S": 175.0}
    printed = [TABLE_3_1_PRINTED_DEG[n][2] for n in ("theta_R", "theta_F", "theta_S")]
    assert printed == [spans["theta_S"], spans["theta_R"], spans["theta_F"]]


def test_bad_geometry_and_theta():
    with pytest.raises(ExoOptError, match="distally"):
        CramerGeometry(B0=(-0.3, 0.0, 0.07))
    with pytest.raises(ExoOptError, match="positive"):
        CramerGeometry(servo_torque=-1.0)
    with pytest.raises(ExoOptError, match="3 finite"):
        k.servo_angles([0.0, np.nan, 0.0])
    with pytest.raises(ExoOptError, match="singular"):
        st.torque_hull(np.zeros((4, 3)), 1.0)


@settings(max_examples=200, deadline=None)
@given(st_h.integers(0, 2**32 - 1), st_h.integers(4, 40), st_h.integers(1, 60), st_h.floats(1e-3, 1e3))
def test_ray_exit_distances_is_ray_exit_distance_per_direction_bit_for_bit(seed, facets, rays, scale):
    """exo_opt.numerics.ray_exit_distances (the box scan's axis limits, BONES' capped fraction) gives every
    direction's ray_exit_distance exactly: the same normalisation, projection and quotients, only batched."""
    from exo_opt.numerics import ray_exit_distance, ray_exit_distances

    rng = np.random.default_rng(seed)
    N = rng.normal(size=(facets, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    b = rng.uniform(0.0, 2.0, facets) * scale
    if seed % 7 == 0:
        b[0] = -b[0] - 1.0  # the origin outside: 0 along every ray
    D = rng.normal(size=(rays, 3)) * rng.uniform(0.1, 10.0, (rays, 1))
    old = []
    for d in D:
        try:
            old.append(ray_exit_distance(N, b, d))
        except ValueError:  # no facet ahead (an unbounded set): inf in the batched form
            old.append(np.inf)
    assert np.array(old).tobytes() == ray_exit_distances(N, b, D).tobytes()


def test_torque_limits_from_the_scans_singular_values_are_the_same_and_still_refuse_a_singular_jacobian():
    """The box scan passes J's singular values (which it reports anyway): the rank check counts them as
    np.linalg.matrix_rank does, so the hull, the limits and the refusal of a flat polytope are unchanged."""
    for p in ([0.0, 0.0, 0.0], [20.0, -15.0, 30.0], [-40.0, 10.0, -35.0]):
        J = k.jacobian(np.radians(p))
        s = np.linalg.svd(J, compute_uv=False)
        a, b = st.torque_limits(J, 2.9), st.torque_limits(J, 2.9, s)
        assert a[0].tobytes() == b[0].tobytes() and a[1] == b[1]
    J = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 0.0]])  # rank 2
    with pytest.raises(ExoOptError, match="singular"):
        st.torque_limits(J, 2.9, np.linalg.svd(J, compute_uv=False))


def _forearm_margin_one_array(th, geom):
    """The rod-forearm margin as written before (one (N, samples, 3) array of sample points): the oracle."""
    M = k._rotations(th)
    A, C, B0, D0 = geom.points()
    dB, dD = M @ B0 - A, M @ D0 - C
    uB, uD = dB / np.linalg.norm(dB, axis=1)[:, None], dD / np.linalg.norm(dD, axis=1)[:, None]
    forearm = np.full(len(th), np.inf)
    for P, u in ((A, uB), (C, uD)):
        pts = P + (k.FOREARM_SAMPLES * geom.rod_length)[None, :, None] * u[:, None, :]
        gap = np.hypot(pts[..., 1], pts[..., 2]) - geom.forearm_radius(pts[..., 0])
        gap_min = np.where(pts[..., 0] <= 0.0, gap, np.inf).min(axis=1)
        forearm = np.minimum(forearm, gap_min - (geom.rod_diameter / 2 + geom.clearance))
    return forearm


@pytest.mark.parametrize("chunk", [1, 7, 256, 5000])
def test_clearance_margins_bit_for_bit_as_one_array_and_first_violations_as_the_lists(chunk):
    """The forearm margin from per-coordinate sample arrays equals the one-(N, samples, 3)-array form bit for bit,
    whatever the chunk; first_violations names violations_of's first entry (-1: none), rods pointing back
    included (gimbals near the hand), on poses inside and far outside the Table 3.1 box."""
    rng = np.random.default_rng(11)
    th = np.radians(rng.uniform([-180, -90, -180], [180, 90, 180], size=(700, 3)))
    near = CramerGeometry(A=(-0.02, 0.0, 0.12), C=(-0.02, 0.0, -0.12))
    for geom in (G, near):
        margins, back = k.clearance_arrays(th, geom, chunk=chunk)
        assert np.array_equal(margins["rod_forearm_m"], _forearm_margin_one_array(th, geom))
        first = k.first_violations(margins, back)
        lists = k.violations_of(margins, back)
        assert [k.FIRST_VIOLATION_KEYS[i] if i >= 0 else None for i in first] == [v[0] if v else None for v in lists]
        assert (first == -1).any() and (first == len(k.MARGIN_KEYS)).any() == bool(back.any())
    assert back.any()
