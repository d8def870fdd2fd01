"""Joint torques along one trajectory as a linear function of bodies' inertial parameters.

For fixed (q, v, a), inverse dynamics is linear in each body's 10 inertial parameters

    pi_b = [m, m c_x, m c_y, m c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]

(mass kg, first moment kg m, rotational inertia kg m^2 about the body origin; body frame), the
regressor form of Atkeson, An & Hollerbach (1986): tau(t) = base(t) + sum_b Y_b(t) pi_b. The basis
(base and Y) costs about as much as a few inverse-dynamics passes; torques for any number of
parameter sets (subjects of one height, masses, payloads, drive masses) are then one matrix
product. `base` holds everything the listed bodies do not: the other bodies as set in the
Context, joint damping and reflected rotor inertia.

Built on the reduced tree of exo_opt.rnea (plants it does not cover are refused with the reason).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import validated_trajectory
from .errors import ExoOptError
from .rnea import (node_inertias, node_regressor, read_parameters, reduced_tree, skew, tree_parameters,
                   unsupported_reason)

MAX_BYTES = 4 * 2**30  # largest basis or torque array built (8 bytes a number); beyond it: refuse
PARAMETER_NAMES = ("m_kg", "hx_kg_m", "hy_kg_m", "hz_kg_m", "Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2",
                   "Ixy_kg_m2", "Ixz_kg_m2", "Iyz_kg_m2")


def inertial_parameters(spatial_inertia) -> np.ndarray:
    """The 10 parameters (see module doc) of a Drake SpatialInertia about a body's origin, in its frame."""
    M = spatial_inertia.CopyToFullMatrix6()
    return _parameters(M[3, 3], np.array([M[2, 4], M[0, 5], M[1, 3]]), M[:3, :3])


def _parameters(m, h, I) -> np.ndarray:
    return np.array([m, h[0], h[1], h[2], I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]], dtype=float)


def check_parameters(parameters: np.ndarray, bodies) -> None:
    """Refuse parameter sets (..., B, 10) that no rigid body has (Drake's IsPhysicallyValid conditions).

    Mass >= 0; the inertia about the centre of mass positive semi-definite and satisfying the
    triangle inequality; a massless body has no first moment and no inertia.
    """
    P = np.asarray(parameters, dtype=float)
    if not np.all(np.isfinite(P)):
        raise ExoOptError("inertial parameters contain NaN or inf")
    m, h = P[..., 0], P[..., 1:4]
    I = _inertia_matrix(P[..., 4:])
    for k, name in enumerate(bodies):
        if np.any(m[..., k] < 0):
            raise ExoOptError(f"body {name}: mass {np.min(m[..., k]):g} kg is negative")
    massless = m <= 0
    if np.any(massless & (np.any(h != 0, axis=-1) | np.any(I.reshape(I.shape[:-2] + (9,)) != 0, axis=-1))):
        k = int(np.argwhere(massless)[0][-1])
        raise ExoOptError(f"body {bodies[k]}: a massless body cannot have a first moment or inertia")
    safe = np.where(massless, 1.0, m)
    central = I + _skew_squared(h) / safe[..., None, None]  # I_cm = I_o + [h]x^2 / m
    eig = np.linalg.eigvalsh(central)
    tol = 1e-12 * np.maximum(1.0, np.abs(eig).max(axis=-1))
    bad = (eig[..., 0] < -tol) | (eig[..., 2] > eig[..., 0] + eig[..., 1] + tol)
    if np.any(bad):
        index = np.argwhere(bad)[0]
        raise ExoOptError(f"body {bodies[int(index[-1])]} (parameter set {tuple(int(i) for i in index[:-1])}): "
                          f"principal moments about the centre of mass {np.round(eig[tuple(index)], 12).tolist()} "
                          "kg m^2 are not those of a rigid body (negative, or largest > sum of the others)")


def _inertia_matrix(six):
    xx, yy, zz, xy, xz, yz = (six[..., k] for k in range(6))
    return np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1)], -2)


def _skew_squared(h):
    """[h]x [h]x = h h^T - |h|^2 1 for (..., 3) vectors."""
    return h[..., :, None] * h[..., None, :] - np.eye(3) * np.sum(h * h, axis=-1)[..., None, None]


def _to_node(P, R, p):
    """Parameters P (..., 10) of a body whose frame has rotation R and origin p in the node frame,
    as parameters of the node (about its origin, node coordinates)."""
    m, h, I = P[..., 0], P[..., 1:4], _inertia_matrix(P[..., 4:])
    Rh = h @ R.T
    h_node = Rh + m[..., None] * p
    # I_o' = R I R^T - [p][Rh] - [Rh][p] - m [p]^2   (parallel axes through the first moment)
    sp, skRh = skew(p), skew(Rh)
    I_node = R @ I @ R.T - sp @ skRh - skRh @ sp - m[..., None, None] * (sp @ sp)
    return np.concatenate([m[..., None], h_node, I_node[..., 0, 0, None], I_node[..., 1, 1, None],
                           I_node[..., 2, 2, None], I_node[..., 0, 1, None], I_node[..., 0, 2, None],
                           I_node[..., 1, 2, None]], axis=-1)


@dataclass(frozen=True)
class InertialBasis:
    """tau = base + sum_b Y_b pi_b along one trajectory (N samples, nv joints in plant order)."""

    bodies: tuple[str, ...]  # the bodies whose parameters vary, in parameter order
    base: np.ndarray  # (N, nv) N·m: every other contribution, as set in the Context
    regressor: np.ndarray  # (B * 10, N * nv): row 10 b + c is d tau / d pi_b[c]

    @property
    def shape(self) -> tuple[int, int]:
        return self.base.shape

    def unit_torques(self, body: str) -> np.ndarray:
        """(10, N, nv): the torques per unit of each of `body`'s parameters."""
        b = self.bodies.index(body)
        return self.regressor[10 * b:10 * b + 10].reshape((10,) + self.base.shape)

    def torques(self, parameters, check: bool = True) -> np.ndarray:
        """Joint torques for parameter sets (B, 10) -> (N, nv) or (S, B, 10) -> (S, N, nv).

        check: refuse sets that no rigid body has (see check_parameters).
        """
        P = np.asarray(parameters, dtype=float)
        single = P.ndim == 2
        P = P[None] if single else P
        B = len(self.bodies)
        if P.ndim != 3 or P.shape[1:] != (B, 10):
            raise ExoOptError(f"inertial parameters have shape {np.shape(parameters)}; expected ({B}, 10) or "
                              f"(sets, {B}, 10) for the bodies {', '.join(self.bodies)}")
        _check_size(P.shape[0] * self.base.size, "torques of these parameter sets", "fewer sets at a time")
        if check:
            check_parameters(P, self.bodies)
        tau = P.reshape(P.shape[0], 10 * B) @ self.regressor
        tau = tau.reshape((P.shape[0],) + self.base.shape)
        tau += self.base
        return tau[0] if single else tau


def inertial_basis(plant, context, q, v, a, bodies, kernel: str = "auto") -> InertialBasis:
    """The basis of the joint torques along (q, v, a) (each (N, nv)) in the listed bodies' parameters.

    bodies: names (or Drake bodies) of the bodies whose parameters vary; every other body keeps the
    spatial inertia set in `context`, which is only read.
    """
    q, v, a = validated_trajectory(plant, q, v, a)
    tree = reduced_tree(plant)
    nodes = 0 if tree is None else len(tree.joints)
    _check_size(q.size * 10 * (nodes + len(bodies)), "the inertial basis", "fewer samples or bodies")
    params = None if tree is None else tree_parameters(plant, context, tree)
    if params is None:
        raise ExoOptError("the inertial basis needs the reduced tree, which does not cover this plant: "
                          f"{unsupported_reason(plant) or 'gravity is disabled on some bodies only'}")
    body_list = _bodies(plant, bodies)
    node_of = {b: i for i, group in enumerate(tree.groups) for b in group}
    listed = {b.index() for b in body_list}

    def read(scratch):
        rest = np.empty((len(tree.joints), 6, 6))
        for i, joint in enumerate(tree.joints):
            others = [b for b in tree.groups[i] if b not in listed]
            rest[i] = plant.CalcSpatialInertia(scratch, joint.frame_on_child(), others).CopyToFullMatrix6() \
                if others else 0.0
        poses = [None if b.index() not in node_of else plant.CalcRelativeTransform(
            scratch, tree.joints[node_of[b.index()]].frame_on_child(), b.body_frame()).GetAsMatrix34()
            for b in body_list]
        return rest, poses

    rest, poses = read_parameters(plant, context, read)
    m, h, I = node_inertias(rest, tree.adapt)
    pi_rest = np.array([_parameters(m[i], h[i], I[i]) for i in range(len(tree.joints))])
    Y = node_regressor(tree, params, q, v, a, kernel)  # (N, nv, n, 10)
    base = np.einsum("knic,ic->kn", Y, pi_rest) + params.damping * v + params.reflected_inertia * a
    rows = np.zeros((len(body_list), 10) + base.shape)
    for b, (body, X) in enumerate(zip(body_list, poses)):
        if X is None:  # welded to the world: its inertia loads no joint
            continue
        i = node_of[body.index()]
        Ra = tree.adapt[i]
        L = _to_node(np.eye(10), Ra.T @ X[:, :3], Ra.T @ X[:, 3])  # row c: node parameters of unit pi_b[c]
        rows[b] = np.einsum("knd,cd->ckn", Y[:, :, i, :], L)
    return InertialBasis(tuple(b.name() for b in body_list), base, rows.reshape(10 * len(body_list), -1))


def _check_size(numbers: int, what: str, remedy: str) -> None:
    if 8 * numbers > MAX_BYTES:
        raise ExoOptError(f"{what} would take {8 * numbers / 2**30:.1f} GiB (limit {MAX_BYTES / 2**30:.0f} GiB); "
                          f"use {remedy}")


def _bodies(plant, bodies):
    from pydrake.multibody.tree import BodyIndex

    out = []
    for b in bodies:
        if isinstance(b, str):
            if not plant.HasBodyNamed(b):
                raise ExoOptError(f"unknown body {b!r}; bodies of this plant: "
                                  + ", ".join(sorted(plant.get_body(BodyIndex(i)).name()
                                                     for i in range(1, plant.num_bodies()))))
            b = plant.GetBodyByName(b)
        out.append(b)
    if len({b.index() for b in out}) != len(out):
        raise ExoOptError("a body is listed twice in the inertial basis")
    if any(b.index() == plant.world_body().index() for b in out):
        raise ExoOptError("the world body has no inertial parameters")
    return out


# ---------------------------------------------------------------- one basis per geometry, every body at once

@dataclass(frozen=True)
class NodeBasis:
    """tau = sum over nodes i, parameters c of Y[:, :, i, c] pi_i[c] + damping v + reflected inertia a along one
    trajectory, for every Context of the plant with the same `tree_geometry` signature.

    pi_i are the reduced tree's node parameters (the composite inertia of each welded group, as Drake's
    CalcSpatialInertia gives it in the Context: every body, subject, payload and drive mass included), so
    a Context's torques cost one reading of its parameters and one contraction, and the numbers do not
    depend on which Contexts share the basis (the contraction is the same for each).
    """

    Y: np.ndarray  # (N, nv, n, 10) exo_opt.rnea.node_regressor
    v: np.ndarray  # (N, nv)
    a: np.ndarray  # (N, nv)
    signature: bytes

    def torques(self, params, signature: bytes | None = None) -> np.ndarray:
        """Joint torques (N, nv) for a Context's TreeParameters (`tree_geometry`); its signature must match."""
        if signature is not None and signature != self.signature:
            raise ExoOptError("these parameters belong to another geometry (frames, joints or gravity) than the basis")
        return self.contract(node_parameters(params)) + params.damping * self.v + params.reflected_inertia * self.a

    def contract(self, pi: np.ndarray) -> np.ndarray:
        """sum_i,c Y[:, :, i, c] pi[i, c] (N, nv): the torques of node parameters pi (n, 10) alone."""
        return np.einsum("knic,ic->kn", self.Y, pi)


def tree_geometry(plant, context):
    """(TreeParameters of the Context, its signature: the exact bytes of what a NodeBasis depends on
    besides the trajectory: joint frame poses, gravity, joint damping and reflected rotor inertia)."""
    tree = reduced_tree(plant)
    params = None if tree is None else tree_parameters(plant, context, tree)
    if params is None:
        raise ExoOptError("a node basis needs the reduced tree, which does not cover this plant: "
                          f"{unsupported_reason(plant) or 'gravity is disabled on some bodies only'}")
    return params, b"".join(np.ascontiguousarray(x, dtype=float).tobytes() for x in (
        params.rotation, params.offset, params.gravity, params.damping, params.reflected_inertia))


def node_basis(plant, params, signature: bytes, q, v, a, kernel: str = "auto") -> NodeBasis:
    """The NodeBasis along (q, v, a) (each (N, nv)) for the geometry of `params` (tree_geometry)."""
    q, v, a = validated_trajectory(plant, q, v, a)
    tree = reduced_tree(plant)
    _check_size(q.size * 10 * len(tree.joints), "the node basis", "fewer samples")
    return NodeBasis(node_regressor(tree, params, q, v, a, kernel), v, a, signature)


def node_parameters(params) -> np.ndarray:
    """(n, 10) the node parameters [m, h, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] of TreeParameters (node frames)."""
    I = params.inertia
    return np.column_stack([params.mass, params.first_moment, I[:, 0, 0], I[:, 1, 1], I[:, 2, 2], I[:, 0, 1],
                            I[:, 0, 2], I[:, 1, 2]])
