"""BONES weight compensation (seed 003, Chapter 5): gravity from the Drake plant, spring forces, rates."""

import numpy as np
import pytest

from exo_opt.devices.bones import model as dev
from exo_opt.errors import ExoOptError
from exo_opt.devices.bones import kinematics as kin
from exo_opt.devices import check_generated
from exo_opt.devices.bones import model as bones_model
from exo_opt.model import check_spatial_inertia
from exo_opt.numerics import finite_difference_jacobian
from exo_opt.devices.bones import compensation as comp
from exo_opt.numerics import rot_y, rot_z

G = dev.DEFAULT_GEOMETRY


def _hand_hold_torques(theta):
    """Eq. (5.2) by hand with our kinematics: hold torque_j = -axis_j . sum (p_i - o_j) x (-m_i g z)."""
    R = kin.shoulder_rotation(theta)
    Rf = kin.arm_rotation(theta)
    e = R @ np.array([G.upper_arm_m, 0, 0])
    R1 = rot_z(theta[0])
    axes = [np.array([0, 0, 1.0]), -R1[:, 1], (R1 @ rot_y(-theta[1]))[:, 0], R[:, 2]]
    origins = [np.zeros(3)] * 3 + [e]
    tau = np.zeros(4)
    for name, (m, com) in dev.TABLE_5_1.items():
        com = np.array(com)
        if name in dev.FOREARM_BODIES:
            p = e + Rf @ (com - np.array([G.upper_arm_m, 0, 0]))
        else:
            p = R @ com
        f = np.array([0, 0, -m * kin.G])
        for j in range(4):
            if j == 3 and name not in dev.FOREARM_BODIES:
                continue
            tau[j] -= axes[j] @ np.cross(p - origins[j], f)
    return tau


def test_gravity_torques_at_rest_match_hand_computation():
    # home, by hand (Table 5.1): pitch = g sum m x = 16.276 N m, roll = g sum m y = -4.324 N m
    tau = dev.gravity_hold_torques(np.zeros(4))[0]
    assert tau == pytest.approx([0.0, 16.2755, -4.3244, 0.0], abs=1e-3)  # 4-digit hand values
    for theta in (np.radians([20, 30, 40, 50]), np.radians([-45, -30, 70, 80])):
        # same physics, two codes (plant vs cross products): agreement to rounding, 1e-9 N m
        assert dev.gravity_hold_torques(theta)[0] == pytest.approx(_hand_hold_torques(theta), abs=1e-9)


def test_gravity_torque_is_the_potential_energy_gradient():
    m = bones_model.load()
    ctx = m.new_context()

    def pe(q):
        m.plant.SetPositions(ctx, q)
        return m.plant.CalcPotentialEnergy(ctx)

    theta = np.radians([10, 20, 30, 40])
    grad = finite_difference_jacobian(lambda q: np.array([pe(q)]), theta)[0]
    # central differences of a ~10 J potential, h = 1e-6: error ~1e-9 N m
    assert dev.gravity_hold_torques(theta)[0] == pytest.approx(grad, abs=1e-7)


def test_sdf_is_generated_and_physical():
    assert "bones.sdf" not in check_generated()
    with pytest.raises(ExoOptError, match="triangle inequality"):
        check_spatial_inertia("printed exo forearm", 0.95, np.zeros(3), np.array(dev.TABLE_4_3_PRINTED["exo_forearm"]) * dev.G_CM2_1E3)
    m = bones_model.load()
    assert m.joint_names == dev.JOINT_NAMES
    assert sum(m.plant.GetBodyByName(n).default_mass() for n in dev.TABLE_5_1) == pytest.approx(3.46 + 0.95 + 1.68 + 1.43)


@pytest.mark.parametrize("numbering", list(comp.SPRING_ROWS))
def test_spring_forces_reproduce_the_torque(numbering):
    theta = np.radians([10, 20, 30, 40])
    tau = dev.gravity_hold_torques(theta)[0]
    F = comp.spring_forces(theta, tau, G, numbering)
    # eq. (5.4) inverted back: J_s^T F = tau to solver rounding
    assert comp.spring_jacobian(theta, G, numbering).T @ F == pytest.approx(tau[:3], abs=1e-9)


# The cylinders that carry the springs, named by their end points as the seed writes them:
# eq. (4.5) orders q = (|TTV - CTL0|, |TTV - CTR0|, |BTV - CBL0|, |BTV - CBR0|), and Sect. 5.5's
# "remove the 2nd row" leaves q1, q3, q4; Appendix A.2's (A.14)-(A.17) name q1 = BTV-CBR0,
# q3 = TTV-CTL0, q4 = TTV-CTR0 (the sensitivity reading). 003_8ea54077b29026e5.txt.
SPRING_CYLINDERS = {
    "4.5": (("TTV", "ctl0"), ("BTV", "cbl0"), ("BTV", "cbr0")),
    "A.2": (("BTV", "cbr0"), ("TTV", "ctl0"), ("TTV", "ctr0")),
}


@pytest.mark.parametrize("numbering", list(comp.SPRING_ROWS))
def test_spring_jacobian_is_the_derivative_of_the_named_cylinder_lengths(numbering):
    """J_s rows = d|end - base|/dtheta of the three cylinders the seed names, by central differences
    of the point positions (4.1)-(4.4): fails if a row, the numbering or the chain rule is wrong."""

    for deg in ([10, 20, 30, 40], [-40, -30, 60, 40], [0, 0, 0, 0]):
        theta = np.radians(deg)

        def lengths(shoulder):
            p = kin.points(np.append(shoulder, theta[3]), G)
            return np.array([np.linalg.norm(p[end] - G.frame_point(base)) for end, base in SPRING_CYLINDERS[numbering]])

        fd = finite_difference_jacobian(lengths, theta[:3], h=1e-6)
        # central differences of lengths ~0.3 m with h = 1e-6 rad: truncation ~1e-12, round-off ~1e-10 m/rad
        assert comp.spring_jacobian(theta, G, numbering) == pytest.approx(fd, abs=1e-8)
    # the (4.5) springs are the Diamond Jacobian without its 2nd row (Sect. 5.5)
    Jd = kin.cylinder_jacobian_unchecked(np.radians([10, 20, 30, 40]), G)[:4, :3]
    assert np.array_equal(comp.spring_jacobian(np.radians([10, 20, 30, 40]), G, "4.5"), np.delete(Jd, 1, axis=0))


def test_spring_modes_beside_seed():
    """Sect. 5.6: '#1 compression, the others tension'. The text's (4.5) numbering gives #1 in
    compression, as the seed, but #3 and #4 also push in our invented diamond (documented in the
    report as 'differs'); the A.2 names give the seed's pattern (#1 pushes except near -45 deg)."""
    fits = {f.cylinder: f for f in comp.linearise_springs(G)}
    assert fits[1].mode == "compression"
    assert fits[3].mode == "compression" and fits[4].mode == "compression"
    alt = {f.cylinder: f for f in comp.linearise_springs(G, numbering="A.2")}
    assert alt[3].mode == "tension" and alt[4].mode == "tension"
    assert np.mean(alt[1].force_n > 0) >= 0.9  # 18 of 19 samples; it crosses zero near -45 deg
    with pytest.raises(ExoOptError, match="unknown cylinder numbering"):
        comp.spring_forces(np.zeros(4), np.zeros(3), G, "B.7")


def test_linear_fit_is_a_least_squares_line():
    f = comp.linearise_springs(G)[1]
    pred = f.rate_n_per_m * (f.free_length_m - f.q_m)
    resid = f.force_n - pred
    # least-squares normal equations: residuals orthogonal to [1, q] (to rounding of ~100 N forces)
    assert abs(resid.sum()) < 1e-8 and abs(resid @ f.q_m) < 1e-8


def test_single_spring_reduces_the_pitch_torque():
    spring, stats = comp.design_single_spring(G)
    assert spring.rate_n_per_m == pytest.approx(1.96 * 4.4482216 / 0.0254, rel=1e-6)  # 343.2 N/m
    assert stats["rms_unbalanced_Nm"][1] < 0.6 * stats["rms_gravity_Nm"][1]
    # generalized spring torques obey virtual work: tau . dtheta = -T dL. Also with Parameter 1
    # off the symmetric 8 in, where the frame anchor must move with the frame ({F0} = frame - P1 shift)
    theta = np.radians([[10, 20, 30, 40]])
    for geom in (G, G.with_params(p1=3 * kin.INCH)):
        tau_s = comp.single_spring_torques(spring, theta, geom)[0]

        def length(t, geom=geom):
            p = kin.points(t, geom)[spring.vertex]
            anchor = np.array(spring.anchor) - [0.0, geom.param1_m - geom.param1_sym_m, 0.0]
            return np.linalg.norm(p - anchor)

        dL = finite_difference_jacobian(lambda t: np.array([length(t)]), theta[0])[0][:3]
        T = spring.rate_n_per_m * max(length(theta[0]) - spring.free_length_m, 0.0)
        assert T > 0  # the spring is stretched here, so the check is not 0 == 0
        # central differences of a ~0.4 m length, h = 1e-6: error ~1e-10 m/rad times T ~ 100 N
        assert tau_s == pytest.approx(-T * dL, abs=1e-6)


def test_packaged_design_holds_the_drop_with_the_hand_statics():
    """`exo-opt design check bones` / `torques bones --motion drop` run through bones.toml: the motion is
    Sect. 5.6's drop, and the torques at its rest ends equal eq. (5.2) by hand (cross products above)."""
    from exo_opt.pipeline import static_torques, torques

    d = dev.design()
    assert [a.joint for a in d.actuators] == list(dev.JOINT_NAMES) and all(a.mass_kg == 0 for a in d.actuators)
    drop = comp.drop_poses()
    motion = d.motion("drop")
    assert [motion.start[j] for j in dev.JOINT_NAMES] == pytest.approx(drop[0], abs=1e-12)
    assert [motion.end[j] for j in dev.JOINT_NAMES] == pytest.approx(drop[-1], abs=1e-12)
    # static torques along the drop (massless drive bodies added): the same physics as the hand code, 1e-9 N m
    tau = static_torques(d, drop)
    for q, t in zip(drop, tau):
        assert t == pytest.approx(_hand_hold_torques(q), abs=1e-9)
    ts = torques(d, motion, samples=51)
    for i in (0, -1):  # the cosine timing starts and ends at rest
        assert ts.tau[i] == pytest.approx(_hand_hold_torques(ts.q[i]), abs=1e-9)


def _fit(rate_n_per_m, free_length_m, mode):
    q = np.array([0.30, 0.35])
    return comp.SpringFit(3, 2, rate_n_per_m, free_length_m, mode, 1.0, q, rate_n_per_m * (free_length_m - q))


def test_a_spring_needs_positive_rate_free_length_and_one_force_sign():
    assert _fit(400.0, 0.25, "tension").realisable
    assert not _fit(-400.0, 0.25, "tension").realisable  # force grows as it shortens
    assert not _fit(400.0, 0.25, "mixed").realisable  # push and pull along the drop
    # a line F = k (L0 - q) with L0 <= 0 is no real spring: its length cannot reach zero
    assert not _fit(400.0, 0.0, "tension").realisable
    assert not _fit(400.0, -0.078, "tension").realisable
    assert not _fit(400.0, float("nan"), "tension").realisable
    # our A.2 reading: #3 pulls with a positive rate but its line meets zero force at a negative
    # length (about -78 mm in our invented diamond), so it is not realisable
    f3 = {f.cylinder: f for f in comp.linearise_springs(G, numbering="A.2")}[3]
    assert f3.mode == "tension" and f3.rate_n_per_m > 0 and f3.free_length_m < 0
    assert not f3.realisable
