"""The batched spring kinematics (exo_opt.springs.zfl on the reduced tree) and ntu4's torque check built on it.

Oracle: Drake's own per-sample calls (CalcPointsPositions, CalcJacobianTranslationalVelocity,
CalcGravityGeneralizedForces) and the thesis's closed forms (eqs. (11)-(13), (22)-(24)). Tolerance
1e-12 N·m / m: both sides are float64 round-off of O(1-100) quantities (~1e-14).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.anthropometry import SUBJECTS
from exo_opt.devices.ntu4 import model as ntu4
from exo_opt.devices.ntu4.spring_catalog import design_for
from exo_opt.dynamics import gravity_torques
from exo_opt.errors import ExoOptError
from exo_opt.springs import zfl

TOL = 1e-12


@pytest.fixture(scope="module")
def model():
    return ntu4.load()


def _random_springs(rng, n_samples=None):
    def point():
        return rng.uniform(-0.3, 0.3, 3 if n_samples is None else (n_samples, 3))

    def k():
        return rng.uniform(100, 5000) if n_samples is None else rng.uniform(100, 5000, n_samples)

    return [(k(), "link2", point(), "link1", point()), (k(), "link2", point(), "link4", point()),
            (k(), "link4", point(), "link3", point()), (k(), "forearm", point(), "link1", point())]


@pytest.mark.parametrize("who", ["male", "female", "large"])
def test_tree_kinematics_equal_drake_per_sample(model, who):
    rng = np.random.default_rng(len(who))
    ctx = ntu4.new_context(model, SUBJECTS[who], 2.5, exo=True)
    q = rng.uniform(-np.pi, np.pi, (40, 4))
    for springs in (_random_springs(rng), _random_springs(rng, 40)):
        for f in (zfl.spring_generalized_gradient, zfl.spring_potential):
            tree = f(model.plant, ctx, q, springs, method="tree")
            drake = f(model.plant, ctx, q, springs, method="drake")
            assert np.max(np.abs(tree - drake)) < TOL * max(1.0, np.max(np.abs(drake)))
    kin = zfl.chain_kinematics(model.plant, ctx, q)
    for body in ("link1", "link2", "link3", "link4", "upper_arm", "forearm", "dumbbell"):
        p_B = rng.uniform(-0.2, 0.2, 3)
        pos, J = kin.point(body, p_B)
        for k in range(0, 40, 7):
            model.plant.SetPositions(ctx, q[k])
            p_ref, J_ref = zfl._drake_point(model.plant, ctx, body, p_B)
            assert np.max(np.abs(pos[k] - p_ref)) < TOL and np.max(np.abs(J[k] - J_ref)) < TOL


def test_holding_torques_equal_drake_gravity(model):
    rng = np.random.default_rng(3)
    for who, payload, exo in (("male", 1.0, True), ("female", 7.0, False), ("small", 0.5, True)):
        ctx = ntu4.new_context(model, SUBJECTS[who], payload, exo)
        q = rng.uniform(-np.pi, np.pi, (30, 4))
        kin = zfl.chain_kinematics(model.plant, ctx, q, bodies=())
        ref = gravity_torques(model.plant, ctx, q)
        assert np.max(np.abs(kin.holding_torques() - ref)) < TOL * max(1.0, np.max(np.abs(ref)))


def test_jacobian_is_the_derivative_of_the_position(model):
    """Finite differences of the batched positions (central, h = 1e-6: error ~h^2 + 1e-16/h ~ 1e-10)."""
    ctx = ntu4.new_context(model, SUBJECTS["mid"], 1.0, exo=True)
    q = np.random.default_rng(5).uniform(-2, 2, (5, 4))
    p_B = np.array([0.05, -0.1, 0.02])
    _, J = zfl.chain_kinematics(model.plant, ctx, q).point("forearm", p_B)
    h = 1e-6
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = h
        plus = zfl.chain_kinematics(model.plant, ctx, q + dq).point("forearm", p_B)[0]
        minus = zfl.chain_kinematics(model.plant, ctx, q - dq).point("forearm", p_B)[0]
        assert np.max(np.abs((plus - minus) / (2 * h) - J[:, :, j])) < 1e-8


def _chain_with_prismatic():
    """A 3-joint chain (revolute, prismatic, revolute) with a welded body and gravity, built in Drake."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import (FixedOffsetFrame, PrismaticJoint, RevoluteJoint, RotationalInertia,
                                        SpatialInertia, WeldJoint)

    plant = MultibodyPlant(0.0)

    def body(name, m, com):
        return plant.AddRigidBody(name, SpatialInertia.MakeFromCentralInertia(m, com, RotationalInertia(0.01, 0.02, 0.03)))

    a, b, c, d = body("a", 1.0, [0.1, 0, 0]), body("b", 2.0, [0, 0.2, 0.1]), body("c", 0.5, [0, 0, 0.3]), \
        body("d", 0.7, [0.05, 0.05, 0])
    plant.AddJoint(RevoluteJoint("r1", plant.world_frame(), a.body_frame(), [0.3, 0.4, np.sqrt(0.75)]))
    F = plant.AddFrame(FixedOffsetFrame("F", a.body_frame(), RigidTransform(RollPitchYaw(0.3, -0.2, 0.5), [0.2, 0, 0.1])))
    plant.AddJoint(PrismaticJoint("p2", F, b.body_frame(), [1.0, 0.0, 0.0]))
    plant.AddJoint(RevoluteJoint("r3", b.body_frame(), c.body_frame(), [0.0, 1.0, 0.0]))
    plant.AddJoint(WeldJoint("w", c.body_frame(), d.body_frame(), RigidTransform(RollPitchYaw(1.0, 0.0, 0.2), [0, 0.1, 0.2])))
    plant.Finalize()
    return plant


def test_tree_kinematics_on_a_chain_with_a_prismatic_joint():
    plant = _chain_with_prismatic()
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(11)
    q = rng.uniform(-1.5, 1.5, (25, 3))
    springs = [(800.0, "d", rng.uniform(-0.2, 0.2, 3), "a", rng.uniform(-0.2, 0.2, 3)),
               (rng.uniform(100, 900, 25), "b", rng.uniform(-0.2, 0.2, (25, 3)), "c", rng.uniform(-0.2, 0.2, 3))]
    tree = zfl.spring_generalized_gradient(plant, ctx, q, springs, method="tree")
    drake = zfl.spring_generalized_gradient(plant, ctx, q, springs, method="drake")
    assert np.max(np.abs(tree - drake)) < TOL * max(1.0, np.max(np.abs(drake)))
    kin = zfl.chain_kinematics(plant, ctx, q, bodies=())
    assert np.max(np.abs(kin.holding_torques() - gravity_torques(plant, ctx, q))) < TOL


def test_lan_balancer_springs_on_the_tree_equal_drake():
    """The other user of the springs engine: the lan arm (pitch, yaw, elbow) with its balancer spring."""
    from exo_opt.devices.lan import arm_dynamics as ad
    from exo_opt.devices.lan import balancer as bl

    arm = ad.HUMAN_ARM
    fa = bl.forearm_for(arm)
    ap = ad.arm_plant(arm, True, fa)
    b = bl.design_balancer(bl.gravity_moment(arm, fa))
    q = np.random.default_rng(2).uniform(-1.2, 1.2, (30, ap.plant.num_positions()))
    for f in (zfl.spring_generalized_gradient, zfl.spring_potential):
        tree = f(ap.plant, ap.context, q, b.springs(), method="tree")
        drake = f(ap.plant, ap.context, q, b.springs(), method="drake")
        assert np.max(np.abs(tree - drake)) < TOL * max(1.0, np.max(np.abs(drake)))


def _residual_reference(model, design, step_deg):
    """The torque check the old way: fresh Contexts and Drake per sample for gravity and the springs."""
    out = {}
    ctx_fw = ntu4.new_context(model, design.subject, design.payload_kg, exo=False)
    ctx_exo = ntu4.new_context(model, design.subject, 0.0, exo=True)
    for name, ex in ntu4.EXERCISES.items():
        q = ntu4.exercise_q(ex, np.radians(ntu4.exercise_angles_deg(ex, step_deg)))
        fw = gravity_torques(model.plant, ctx_fw, q)
        exo = gravity_torques(model.plant, ctx_exo, q) + zfl.spring_generalized_gradient(
            model.plant, ctx_exo, q, ntu4.spring_points(design.setup_for(name)), method="drake")
        out[name] = (fw, exo)
    return out


@pytest.mark.parametrize("who,payload", [("male", 1.0), ("female", 3.5), ("large", 7.0)])
def test_torque_check_equals_drake_per_sample(model, who, payload):
    design, _ = design_for(SUBJECTS[who], payload)
    check = ntu4.torque_check(model, design, step_deg=7.5)
    ref = _residual_reference(model, design, 7.5)
    for name, ex in ntu4.EXERCISES.items():
        fw, exo = ref[name]
        c = check[name]
        assert len(c["angles_deg"]) == len(fw) and c["angles_deg"][0] == ex.start_deg and c["angles_deg"][-1] == ex.end_deg
        assert np.max(np.abs(c["free_weight_Nm"] - fw[:, ex.joint])) < TOL * 100
        assert np.max(np.abs(c["exo_Nm"] - exo[:, ex.joint])) < TOL * 100
        assert abs(c["max_abs_diff_Nm"] - np.max(np.abs(exo - fw))) < TOL * 100
        assert c["max_abs_diff_Nm"] < 1e-10  # the design emulates the dumbbell


def test_torque_check_reports_the_difference_of_wrong_springs(model):
    """Springs 10 % too stiff: the check reports exactly the closed-form difference (22)-(24) minus (11)-(13)."""
    design, _ = design_for(SUBJECTS["male"], 2.0)
    stiff = dataclasses.replace(design, setups={k: dataclasses.replace(s, K1=1.1 * s.K1, K2=1.1 * s.K2, K3=1.1 * s.K3)
                                                for k, s in design.setups.items()})
    check = ntu4.torque_check(model, stiff)
    for name, ex in ntu4.EXERCISES.items():
        q = ntu4.exercise_q(ex, np.radians(check[name]["angles_deg"]))
        diff = ntu4.exo_torques(design.subject, stiff.setup_for(name), q) - \
            ntu4.free_weight_torques(design.subject, stiff.payload_kg, q)
        assert check[name]["max_abs_diff_Nm"] == pytest.approx(np.max(np.abs(diff)), abs=1e-10)
        assert check[name]["max_abs_diff_Nm"] > 0.01
    assert max(c["max_abs_diff_Nm"] for c in check.values()) > 0.1


def test_check_contexts_carry_no_state_between_points(model):
    """The check reuses its Contexts; a point's result must not depend on the point before."""
    a, _ = design_for(SUBJECTS["female"], 1.0)
    b, _ = design_for(SUBJECTS["large"], 6.0)
    first = ntu4.torque_check(model, a)
    ntu4.torque_check(model, b)
    again = ntu4.torque_check(model, a)
    for name in ntu4.EXERCISES:
        assert np.array_equal(first[name]["exo_Nm"], again[name]["exo_Nm"])
        assert np.array_equal(first[name]["free_weight_Nm"], again[name]["free_weight_Nm"])


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4), st.floats(1.0, 1e4))
def test_gradient_is_tree_equals_drake_at_any_pose(q, k):
    plant = ntu4.load().plant
    ctx = ntu4.new_context(ntu4.load(), SUBJECTS["male"], 1.0, exo=True)
    springs = [(k, "link2", np.array([0.1, 0.0, 0.02]), "link4", np.array([-0.05, 0.01, 0.0]))]
    q = np.array([q])
    tree = zfl.spring_generalized_gradient(plant, ctx, q, springs, method="tree")
    drake = zfl.spring_generalized_gradient(plant, ctx, q, springs, method="drake")
    assert np.max(np.abs(tree - drake)) <= 1e-12 * max(1.0, np.max(np.abs(drake)))


@pytest.mark.parametrize("q,springs,message", [
    (np.full((2, 4), np.nan), [(1.0, "link2", np.zeros(3), "link1", np.zeros(3))], "NaN"),
    (np.zeros((2, 3)), [(1.0, "link2", np.zeros(3), "link1", np.zeros(3))], "shape"),
    (np.zeros((2, 4)), [(np.ones(3), "link2", np.zeros(3), "link1", np.zeros(3))], "K has shape"),
    (np.zeros((2, 4)), [(1.0, "link2", np.array([np.inf, 0, 0]), "link1", np.zeros(3))], "NaN or inf"),
    (np.zeros((2, 4)), [(1.0, "nowhere", np.zeros(3), "link1", np.zeros(3))], "nowhere"),
])
def test_bad_spring_input_is_refused(model, q, springs, message):
    ctx = ntu4.new_context(model, SUBJECTS["male"], 1.0, exo=True)
    with pytest.raises(ExoOptError, match=message):
        zfl.spring_generalized_gradient(model.plant, ctx, q, springs)
