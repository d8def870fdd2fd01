"""Spring kinematics kept within reuse_kinematics (issue 24): the same bits as computing them afresh.

Co-selection (exo_opt.actuators.cosize) asks for the torques of ~1,000 spring sets along the same three
motions; ChainKinematics.spans keeps each spring's span and Jacobian and computes only the missing ones, in
one batch. These tests hold that to the bit against the batched computation it replaces, on the glowinski9
chain (seven moving joints), with random points on random bodies, cache hits and evictions included.
"""

from __future__ import annotations

import numpy as np
import pytest

from exo_opt.springs import zfl
from exo_opt.springs.parallel import ParallelSpring, power_off_equilibrium, spring_potential, spring_torques


@pytest.fixture(scope="module")
def chain():
    from pydrake.multibody.tree import BodyIndex

    from exo_opt.devices.glowinski9 import model as dev

    model = dev.design().plant()
    bodies = [model.plant.get_body(BodyIndex(k)).name() for k in range(1, model.plant.num_bodies())]
    return model, bodies


def _springs(rng, bodies, n):
    return [ParallelSpring(f"s{k}", "zfl", "unused", "unused", float(rng.uniform(10, 5000)),
                           parent_body=str(rng.choice(bodies)), parent_point_m=tuple(rng.normal(size=3) * 0.1),
                           child_body=str(rng.choice(bodies)), child_point_m=tuple(rng.normal(size=3) * 0.2))
            for k in range(n)]


@pytest.mark.parametrize("samples", [1, 7, 201])
def test_kept_spans_have_the_bits_of_one_batch(chain, samples):
    model, bodies = chain
    rng = np.random.default_rng(samples)
    q = rng.uniform(-2, 2, size=(samples, model.plant.num_positions()))
    context = model.new_context()
    springs = _springs(rng, bodies, 9)
    ends = [(s.parent_body, s.parent_point_m, s.child_body, s.child_point_m) for s in springs]
    kin = zfl.chain_kinematics(model.plant, context, q)
    P = len(ends)
    per_sample = np.empty((samples, 2 * P, 3))
    for m, (_, a, _, b) in enumerate(ends):
        per_sample[:, m], per_sample[:, P + m] = a, b
    pos, J = kin.points([e[0] for e in ends] + [e[2] for e in ends], per_sample)
    for order in (range(P), reversed(range(P)), [0, 3, 0, 8, 3]):  # misses, hits, repeats within one call
        got = kin.spans([ends[m] for m in order])
        for (d, J_d), m in zip(got, order):
            assert np.array_equal(d, pos[:, m] - pos[:, P + m])
            assert np.array_equal(J_d, J[:, m] - J[:, P + m])
            assert not d.flags.writeable and not J_d.flags.writeable
    for body_a, a, body_b, b in ends:  # the once-passed form: `point`'s bits
        d, _ = kin.spring_ends(body_a, a, body_b, b, per_sample=False)
        assert np.array_equal(d, kin.point(body_a, a)[0] - kin.point(body_b, b)[0])


def test_torques_and_energy_in_a_reuse_block_equal_fresh_ones_bit_for_bit(chain, monkeypatch):
    model, bodies = chain
    monkeypatch.setattr(zfl, "ENDS_KEPT", 5)  # evictions within the test
    rng = np.random.default_rng(7)
    q = rng.uniform(-2, 2, size=(201, model.plant.num_positions()))
    pool = _springs(rng, bodies, 12)
    context = model.new_context()
    expected = []
    sets = [list(rng.choice(len(pool), size=rng.integers(1, 8), replace=False)) for _ in range(40)]
    for chosen in sets:
        springs = [pool[k] for k in chosen]
        expected.append((spring_torques(springs, model, model.new_context(), q),
                         spring_potential(springs, model, model.new_context(), q)))
    with zfl.reuse_kinematics(context):
        for chosen, (tau, energy) in zip(sets, expected):
            springs = [pool[k] for k in chosen]
            got = spring_torques(springs, model, context, q)
            assert got.tobytes() == tau.tobytes()  # the bits, signs of zeros included
            assert spring_potential(springs, model, context, q).tobytes() == energy.tobytes()
        kin = zfl.chain_kinematics(model.plant, context, q)
        assert kin.kept and len(kin._ends) <= 5


def test_power_off_reads_the_parameters_once_and_keeps_its_answer(chain, monkeypatch):
    """The L-BFGS-B run reads the Context's parameters once (one kinematics per pose, no parameter read per pose)
    and settles where the energy's gradient (the static torque) vanishes or a joint limit holds it."""
    model, bodies = chain
    rng = np.random.default_rng(3)
    springs = _springs(rng, bodies, 4)
    q0 = 0.5 * (model.lower + model.upper)
    q0 = np.where(np.isfinite(q0), q0, 0.0)
    reads = []
    real = zfl._parameters
    monkeypatch.setattr(zfl, "_parameters", lambda *a, **k: reads.append(1) or real(*a, **k))
    eq = power_off_equilibrium(springs, model, model.new_context(), q0)
    assert len(reads) == 1
    context = model.new_context()
    model.plant.SetPositions(context, eq["q"])
    grad = -model.plant.CalcGravityGeneralizedForces(context) - spring_torques(springs, model, context, eq["q"][None])[0]
    at_limit = (np.isclose(eq["q"], model.lower, atol=1e-6) & (grad > 0)) | \
               (np.isclose(eq["q"], model.upper, atol=1e-6) & (grad < 0))
    scale = max(1.0, float(np.max(np.abs(grad))))
    assert np.all(at_limit | (np.abs(grad) < 1e-3 * scale)), grad
    assert eq["potential_drop_J"] >= 0


def test_spring_torques_do_not_depend_on_drive_masses_or_rotors(chain):
    """torque_basis and verify_drives compute the spring term once for passes that differ in drive masses and
    rotor inertias only: the term is the same bits whatever those are."""
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.pipeline import set_drive_masses

    model, bodies = chain
    design = dev.design()
    rng = np.random.default_rng(11)
    springs = _springs(rng, bodies, 5)
    q = rng.uniform(-2, 2, size=(50, model.plant.num_positions()))
    reference = spring_torques(springs, model, model.new_context(), q)
    labels = [a.label for a in design.actuators]
    for trial in range(3):
        context = model.new_context()
        set_drive_masses(design, model.plant, context, {a: float(rng.uniform(0, 2)) for a in labels})
        a = design.actuators[trial]
        model.set_rotor_inertia(context, a.joint, float(rng.uniform(1e-6, 1e-4)), float(rng.uniform(10, 100)))
        assert np.array_equal(spring_torques(springs, model, context, q), reference)


@pytest.mark.parametrize("samples", [1, 201, 4000])
def test_kept_gradient_terms_sum_to_the_einsum_bits(chain, samples):
    """gradient_terms summed spring by spring, term by term, are np.einsum's result to the bit (signs of zeros
    included: the Jacobians' columns of joints that move neither end are exact zeros)."""
    model, bodies = chain
    rng = np.random.default_rng(samples + 1)
    q = rng.uniform(-2, 2, size=(samples, model.plant.num_positions()))
    context = model.new_context()
    with zfl.reuse_kinematics(context):
        kin = zfl.chain_kinematics(model.plant, context, q)
        for n in (1, 3, 7):
            springs = [(np.asarray(s.stiffness), s.parent_body, np.asarray(s.parent_point_m), s.child_body,
                        np.asarray(s.child_point_m)) for s in _springs(rng, bodies, n)]
            K = np.empty((samples, n))
            d = np.empty((samples, n, 3))
            J_d = np.empty((samples, n, 3, model.plant.num_velocities()))
            for s, (sp, (d_s, J_s)) in enumerate(zip(springs, kin.spans([sp[1:] for sp in springs]))):
                K[:, s], d[:, s], J_d[:, s] = sp[0], d_s, J_s
            expected = np.einsum("ns,nsi,nsij->nj", K, d, J_d)
            summed = np.zeros_like(expected)
            for terms in kin.gradient_terms(springs):
                for t in terms:
                    summed += t
            assert summed.tobytes() == expected.tobytes()
            via = zfl.spring_generalized_gradient(model.plant, context, q, springs)
            assert via.tobytes() == expected.tobytes()


def _points_joint_by_joint(kin, bodies, p_B):
    """ChainKinematics.points with the Jacobian made one joint at a time (its form before issue 24): the oracle."""
    P, N = len(bodies), kin.samples
    p_B = np.asarray(p_B, dtype=float)
    nodes = np.empty(P, dtype=np.int64)
    R, o = np.empty((P, 3, 3)), np.empty((P, 3))
    for k, name in enumerate(bodies):
        nodes[k], R[k], o[k] = kin._poses[name]
    local = np.broadcast_to(o + np.einsum("pij,...pj->...pi", R, p_B), (N, P, 3))
    pos = np.empty((N, P, 3))
    J = np.zeros((N, P, 3, kin.plant.num_velocities()))
    fixed = nodes < 0
    pos[:, fixed] = local[:, fixed]
    for i in np.unique(nodes[~fixed]):
        on = nodes == i
        pos[:, on] = kin.origin[i][:, None, :] + np.einsum("nij,npj->npi", kin.rotation[i], local[:, on])
    moved = np.zeros((len(kin.revolute), P), dtype=bool)
    moved[:, ~fixed] = kin.descendants[:, nodes[~fixed]]
    for k in range(len(kin.revolute)):
        on = moved[k]
        if on.any():
            z = kin.rotation[k, :, None, :, 2]
            column = J[:, :, :, kin.tree.velocity_index[k]]
            column[:, on] = zfl._cross(z, pos[:, on] - kin.origin[k][:, None, :]) if kin.revolute[k] else z
    return pos, J


@pytest.mark.parametrize("compiled", [True, False])
def test_points_jacobian_of_all_joints_at_once_has_the_bits_of_one_joint_at_a_time(chain, compiled, monkeypatch):
    """On glowinski9 (revolute joints) and on a chain with a prismatic joint (tests/test_sweep_springs.py); the
    compiled Jacobian kernel (_rnea_numba.point_jacobians) and numpy's path alike."""
    from test_sweep_springs import _chain_with_prismatic

    from exo_opt.rnea import compiled_kernels_available

    if compiled and not compiled_kernels_available():
        pytest.skip("numba is not installed")
    if compiled:
        assert zfl._point_jacobians() is not None
    else:
        monkeypatch.setattr(zfl, "_point_jacobians", lambda: None)
    model, bodies = chain
    prismatic = _chain_with_prismatic()
    rng = np.random.default_rng(21)
    for plant, names in ((model.plant, bodies), (prismatic, ["a", "b", "c", "d"])):
        context = plant.CreateDefaultContext()
        for samples in (1, 25):
            q = rng.uniform(-1.5, 1.5, (samples, plant.num_positions()))
            kin = zfl.chain_kinematics(plant, context, q)
            for P in (1, 2, 6):
                chosen = list(rng.choice(names, P))
                for p in (rng.normal(size=(P, 3)) * 0.2, rng.normal(size=(samples, P, 3)) * 0.2):
                    got, expected = kin.points(chosen, p), _points_joint_by_joint(kin, chosen, p)
                    assert got[0].tobytes() == expected[0].tobytes() and got[1].tobytes() == expected[1].tobytes()
                every_other = kin.take(slice(0, samples, 2))  # views of the kinematics (copied for the kernel)
                p = rng.normal(size=(P, 3)) * 0.2
                got, expected = every_other.points(chosen, p), _points_joint_by_joint(every_other, chosen, p)
                assert got[1].tobytes() == expected[1].tobytes()
