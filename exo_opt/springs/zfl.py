"""Zero-free-length springs on a Drake plant: potential and generalized force from kinematics.

V = 1/2 K |p_A - p_B|^2 (eqs. (18)-(20), 000_c8f17a81b6bcec40.txt), so
dV/dq = K (p_A - p_B)^T (J_A - J_B) with p and J the world position and translational
Jacobian (with respect to qdot) of each attachment point. Drake's LinearSpringDamper needs a
positive free length, hence this small helper. A spring is (K N/m, body A, p_A in A, body B, p_B in B).

Two ways to the kinematics, the same numbers (tests/test_ntu_model.py compares them to 1e-12):
- "tree" (default where it applies): all samples at once on the plant's reduced tree
  (exo_opt.rnea: one node per moving joint), every constant read from the plant and its Context
  (joint frame poses and axes by `tree_parameters`, each body's pose on its node by
  `CalcRelativeTransform`), so subject sizes and frame poses set in the Context flow through. The
  Jacobian column of a revolute joint is z_W x (p - o_W) (axis and origin of its node frame), of a
  prismatic joint z_W; for these joints qdot = v.
- "drake": Drake's CalcPointsPositions and CalcJacobianTranslationalVelocity sample by sample
  (plants the reduced tree does not cover).
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from contextlib import contextmanager

import numpy as np

from ..errors import ExoOptError

METHODS = ("auto", "tree", "drake")
# spring spans a ChainKinematics keeps (ChainKinematics.spans; as many gradient_terms): a co-selection step holds
# a chain's springs (one per joint) and tries a few at one joint; 64 pairs of 201 samples x 9 joints are ~3 MB
ENDS_KEPT = 64


class ChainKinematics:
    """World poses of every node of a plant's reduced tree along samples q (N, nq): point positions and
    Jacobians, and the static gravity torques, for all samples at once.

    Built once per (plant, Context parameters, samples) by `chain_kinematics`; `point` then costs a
    few array operations. The Context is only read (its parameters; its state is not used).
    """

    def __init__(self, plant, q: np.ndarray, structure: "_Structure", params, body_poses: dict):
        tree = structure.tree
        self.plant, self.tree, self.params = plant, tree, params
        self.revolute, self.descendants = structure.revolute, structure.descendants
        n, N = len(tree.joints), q.shape[0]
        self.samples = N
        self.rotation = np.empty((n, N, 3, 3))  # R_W,node
        self.origin = np.empty((n, N, 3))  # node origin in the world (on the joint axis)
        for i in range(n):
            p = tree.parent[i]
            qi = q[:, tree.velocity_index[i]]
            if p < 0:
                R_WF = np.broadcast_to(params.rotation[i].T, (N, 3, 3))
                self.origin[i] = params.offset[i]
            else:
                R_WF = self.rotation[p] @ params.rotation[i].T
                self.origin[i] = self.origin[p] + self.rotation[p] @ params.offset[i]
            if self.revolute[i]:  # R_WB = R_WF' Rz(q)
                c, s = np.cos(qi)[:, None], np.sin(qi)[:, None]
                self.rotation[i, :, :, 0] = c * R_WF[:, :, 0] + s * R_WF[:, :, 1]
                self.rotation[i, :, :, 1] = c * R_WF[:, :, 1] - s * R_WF[:, :, 0]
                self.rotation[i, :, :, 2] = R_WF[:, :, 2]
            else:  # B = F' + q e_z
                self.rotation[i] = R_WF
                self.origin[i] += R_WF[:, :, 2] * qi[:, None]
        self._poses = body_poses  # body name -> (node or -1, R, p): the body frame on its node (or the world)
        self._ends = OrderedDict()  # spring_ends: (bodies, points' bytes) -> (d, J_d), the last ENDS_KEPT
        self.kept = False  # True: kept by an open reuse_kinematics block (its spring spans are worth keeping)
        self._terms = OrderedDict()  # gradient_terms: (span id, K bytes) -> (span, terms), the last ENDS_KEPT

    def take(self, rows: slice) -> "ChainKinematics":
        """The same kinematics at the samples `rows` only (a slice: views, no copies)."""
        import copy

        out = copy.copy(self)
        out.rotation, out.origin = self.rotation[:, rows], self.origin[:, rows]
        out.samples = out.origin.shape[1]
        out._ends, out._terms = OrderedDict(), OrderedDict()
        return out

    def spring_ends(self, body_a: str, p_a, body_b: str, p_b, per_sample: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """(p_a - p_b (N, 3), J_a - J_b (N, 3, nq)) of two fixed points (3,) of two bodies (m): a spring's span and
        its Jacobian (`spans` of one spring)."""
        return self.spans([(body_a, p_a, body_b, p_b)], per_sample)[0]

    def gradient_terms(self, springs) -> list:
        """Per spring (K, body_a, p_a, body_b, p_b), K a number and the points fixed (3,): its three terms
        (K d_i) J_d,i (N, nv) of dV/dq, d = p_a - p_b and J_d = J_a - J_b (`spans`). Summed spring by spring and
        term by term onto zeros they are np.einsum("ns,nsi,nsij->nj", K, d, J_d) bit for bit: the products and the
        order of the sum einsum takes (tests/test_springs_reuse.py). Kept with the spans (issue 24)."""
        out = []
        for sp, (d, J_d) in zip(springs, self.spans([sp[1:] for sp in springs])):
            k = np.asarray(sp[0], dtype=float)
            key = ("terms", id(d), k.tobytes())
            hit = self._terms.get(key)
            if hit is None or hit[0] is not d:
                hit = (d, tuple((k * d[:, i])[:, None] * J_d[:, i, :] for i in range(3)))
                for t in hit[1]:
                    t.flags.writeable = False
                self._terms[key] = hit
                while len(self._terms) > ENDS_KEPT:
                    self._terms.popitem(last=False)
            else:
                self._terms.move_to_end(key)
            out.append(hit[1])
        return out

    def spans(self, springs, per_sample: bool = True) -> list:
        """[(p_a - p_b (N, 3), J_a - J_b (N, 3, nq))] of springs (body_a, p_a, body_b, p_b), fixed points (3,) (m),
        as `points` gives them for the points passed per sample ((N, P, 3), as a batch of springs passes them)
        or, per_sample False, once ((P, 3), as `point` passes them): the two forms can differ in the last bit,
        and each caller keeps the form it had. The last ENDS_KEPT pairs asked for are kept (read-only arrays):
        co-selection asks for the same springs along the same motions again and again (issue 24); the missing
        ones are computed in one batch. Each point's numbers are computed on their own, so these are the bits
        of any batch holding the points (tests/test_springs_reuse.py)."""
        keys, out, missing = [], [], []
        for body_a, p_a, body_b, p_b in springs:
            p_a, p_b = np.asarray(p_a, dtype=float), np.asarray(p_b, dtype=float)
            key = (body_a, p_a.tobytes(), body_b, p_b.tobytes(), per_sample)  # the bytes: -0.0 and 0.0 stay apart
            hit = self._ends.get(key)
            if hit is not None:
                self._ends.move_to_end(key)
            elif key not in {k for k, _, _ in missing}:
                missing.append((key, p_a, p_b))
            keys.append(key)
            out.append(hit)
        if missing:
            P = len(missing)
            p = np.empty((self.samples, 2 * P, 3) if per_sample else (2 * P, 3))
            for m, (_, p_a, p_b) in enumerate(missing):
                p[..., m, :], p[..., P + m, :] = p_a, p_b
            pos, J = self.points([k[0] for k, _, _ in missing] + [k[2] for k, _, _ in missing], p)
            d, J_d = pos[:, :P] - pos[:, P:], J[:, :P] - J[:, P:]
            new = {}
            for m, (key, _, _) in enumerate(missing):
                pair = new[key] = (np.ascontiguousarray(d[:, m]), np.ascontiguousarray(J_d[:, m]))
                pair[0].flags.writeable = pair[1].flags.writeable = False
                self._ends[key] = pair
            while len(self._ends) > ENDS_KEPT:
                self._ends.popitem(last=False)
            out = [new[k] if o is None else o for k, o in zip(keys, out)]
        return out

    def point(self, body_name: str, p_B) -> tuple[np.ndarray, np.ndarray]:
        """World position (N, 3) and translational Jacobian wrt qdot (N, 3, nq) of point p_B (m) of a body."""
        pos, J = self.points((body_name,), np.reshape(np.asarray(p_B, dtype=float), (1, 3)))
        return pos[:, 0], J[:, 0]

    def points(self, bodies, p_B) -> tuple[np.ndarray, np.ndarray]:
        """World positions (N, P, 3) and Jacobians wrt qdot (N, P, 3, nq) of points of `bodies` (P names).

        p_B: the points in their body frames (m), (P, 3), or (N, P, 3) for points that differ per sample.
        """
        P, N = len(bodies), self.samples
        p_B = np.asarray(p_B, dtype=float)
        if p_B.shape not in ((P, 3), (N, P, 3)):
            raise ExoOptError(f"points have shape {p_B.shape}; expected ({P}, 3) or ({N}, {P}, 3)")
        nodes = np.empty(P, dtype=np.int64)
        R = np.empty((P, 3, 3))
        o = np.empty((P, 3))
        for k, name in enumerate(bodies):
            if name not in self._poses:
                raise ExoOptError(f"body {name!r} is not among the bodies of this kinematics "
                                  f"({', '.join(sorted(self._poses)) or 'none'}); name it in chain_kinematics(bodies=...)")
            nodes[k], R[k], o[k] = self._poses[name]
        local = np.broadcast_to(o + np.einsum("pij,...pj->...pi", R, p_B), (N, P, 3))  # on the node (or world)
        pos = np.empty((N, P, 3))
        J = np.zeros((N, P, 3, self.plant.num_velocities()))
        fixed = nodes < 0
        pos[:, fixed] = local[:, fixed]
        for i in np.unique(nodes[~fixed]):
            on = nodes == i
            pos[:, on] = self.origin[i][:, None, :] + np.einsum("nij,npj->npi", self.rotation[i], local[:, on])
        moved = np.zeros((len(self.revolute), P), dtype=bool)  # node k moves point p (k is p's node or above)
        moved[:, ~fixed] = self.descendants[:, nodes[~fixed]]
        kernel = _point_jacobians()
        if kernel is not None:  # compiled: the same elementwise products (_cross's), one pass over J
            kernel(pos, *_c_contiguous(self.origin, self.rotation), self.revolute, moved,
                   np.ascontiguousarray(self.tree.velocity_index, dtype=np.int64), J)
            return pos, J
        ks = np.flatnonzero(moved.any(axis=1))
        if len(ks):  # every joint's column at once: the same elementwise products as one joint at a time
            z = self.rotation[ks, :, None, :, 2]  # (K, N, 1, 3) the joint axes in the world
            value = np.where(self.revolute[ks][:, None, None, None],
                             _cross(z, pos[None] - self.origin[ks][:, :, None, :]), z)  # (K, N, P, 3)
            J[..., np.asarray(self.tree.velocity_index)[ks]] = np.where(moved[ks].T[None, :, None, :],
                                                                         value.transpose(1, 2, 3, 0), 0.0)
        return pos, J

    def holding_torques(self) -> np.ndarray:
        """Joint torques (N, nv) that hold the plant still against gravity, -tau_g(q), at every sample.

        tau_j = -z_j . ((h_j - m_j o_j) x g) for a revolute joint and -z_j . (m_j g) for a prismatic one, with
        m_j and h_j the mass and world first moment of everything outboard of joint j (the composite
        inertias of the reduced tree) and o_j, z_j its node's origin and axis.
        """
        p = self.params
        n = len(self.tree.joints)
        mass = p.mass.copy()
        moment = self.origin * p.mass[:, None, None] + (self.rotation @ p.first_moment[:, None, :, None])[..., 0]
        for i in range(n - 1, -1, -1):  # children after parents: accumulate outboard
            parent = self.tree.parent[i]
            if parent >= 0:
                mass[parent] += mass[i]
                moment[parent] += moment[i]
        tau = np.zeros((self.samples, self.tree.num_velocities))
        g = p.gravity
        for i in range(n):
            z = self.rotation[i, :, :, 2]
            if self.revolute[i]:
                arm = moment[i] - mass[i] * self.origin[i]
                tau[:, self.tree.velocity_index[i]] = -np.einsum("ni,ni->n", z, _cross(arm, np.broadcast_to(g, arm.shape)))
            else:
                tau[:, self.tree.velocity_index[i]] = -mass[i] * (z @ g)
        return tau


class _Structure:
    """What ChainKinematics needs of a plant that no Context changes (cached per plant)."""

    def __init__(self, plant, tree):
        from pydrake.multibody.tree import BodyIndex

        from ..rnea import REVOLUTE

        self.tree = tree
        self.revolute = tree.kind == REVOLUTE
        n = len(tree.joints)
        self.descendants = np.zeros((n, n), dtype=bool)  # [k, i]: node i is node k or outboard of it
        for i in range(n):
            k = i
            while k >= 0:
                self.descendants[k, i] = True
                k = tree.parent[k]
        node_of = {b: i for i, group in enumerate(tree.groups) for b in group}
        self.bodies = []  # (name, body frame, node or -1, the node's joint child frame or the world, R_MB of the node)
        for k in range(1, plant.num_bodies()):
            body = plant.get_body(BodyIndex(k))
            i = node_of.get(body.index(), -1)
            self.bodies.append((body.name(), body.body_frame(), i,
                                plant.world_frame() if i < 0 else tree.joints[i].frame_on_child(),
                                np.eye(3) if i < 0 else tree.adapt[i].T.copy()))


_STRUCTURES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()  # plant -> _Structure or None
_REUSE: dict = {}  # id(Context) -> {key: (q, value)} while reuse_kinematics is open (`reused`)


@contextmanager
def reuse_kinematics(context):
    """Within the block, `chain_kinematics` of this Context along the same q array (the same object) is built
    once and reused: for a caller that only reads the Context's parameters meanwhile (exo_opt.actuators.cosize
    evaluates ~1,000 spring sets along the same motions; issue 24). The same numbers: the same object."""
    key = id(context)
    if key in _REUSE:  # already open (nested): the outer block owns it
        yield
        return
    _REUSE[key] = {}
    try:
        yield
    finally:
        _REUSE.pop(key, None)


def reused(context) -> dict | None:
    """The memo of an open `reuse_kinematics(context)` block (key -> (q, value), q the array the value is along,
    kept so its id is not reused), or None outside one."""
    return _REUSE.get(id(context))


def chain_kinematics(plant, context, q: np.ndarray, bodies=None) -> ChainKinematics | None:
    """ChainKinematics along q (N, nq), or None where the reduced tree does not cover the plant or its Context.

    bodies: names of the bodies whose points will be asked for (default: every body; () for none,
    e.g. for holding_torques alone).
    """
    memo = _REUSE.get(id(context))
    if memo is not None:
        key = (id(q), None if bodies is None else tuple(sorted(set(bodies))))
        hit = memo.get(key)
        if hit is not None and hit[0] is q:
            return hit[1]
        kin = _chain_kinematics(plant, context, q, bodies, memo)
        if kin is not None:
            kin.kept = True
        memo[key] = (q, kin)
        return kin
    return _chain_kinematics(plant, context, q, bodies)


def _chain_kinematics(plant, context, q: np.ndarray, bodies=None, memo=None) -> ChainKinematics | None:
    """memo: an open reuse_kinematics block's, where the Context's parameter reads are kept too (its parameters
    are only read meanwhile), for callers that ask along many q (exo_opt.springs.parallel.power_off_equilibrium)."""
    key = ("parameters", None if bodies is None else tuple(sorted(set(bodies))))
    hit = None if memo is None else memo.get(key)
    if hit is None:
        hit = (None, _parameters(plant, context, bodies))
        if memo is not None:
            memo[key] = hit
    if hit[1] is None:
        return None
    structure, params, poses = hit[1]
    return ChainKinematics(plant, np.atleast_2d(np.asarray(q, dtype=float)), structure, params, poses)


def _parameters(plant, context, bodies=None):
    """(structure, tree parameters, body poses on their nodes) of the plant as its Context sets them, or None
    where the reduced tree does not cover them."""
    from ..rnea import read_parameters, reduced_tree, tree_parameters

    structure = _STRUCTURES.get(plant, False)
    if structure is False:
        tree = reduced_tree(plant)
        structure = _STRUCTURES[plant] = None if tree is None else _Structure(plant, tree)
    if structure is None:
        return None
    params = tree_parameters(plant, context, structure.tree)
    if params is None:
        return None

    wanted = None if bodies is None else set(bodies)

    def read(scratch):
        poses = {}
        for name, frame, i, on, RaT in structure.bodies:
            if wanted is not None and name not in wanted:
                continue
            X = plant.CalcRelativeTransform(scratch, on, frame).GetAsMatrix34()
            poses[name] = (i, RaT @ X[:, :3], RaT @ X[:, 3])
        return poses

    poses = read_parameters(plant, context, read) if wanted is None or wanted else {}
    return structure, params, poses


def _point_jacobians():
    """The compiled Jacobian-column kernel (exo_opt._rnea_numba.point_jacobians), or None without numba (numpy's
    path below it in `points`, the same bits: tests/test_springs_reuse.py)."""
    from ..rnea import _kernel_module

    mod = _kernel_module("auto", "point_jacobians")
    return None if mod is None else mod.point_jacobians


def _c_contiguous(*arrays):
    """float64 C-ordered arrays (the kernel's one compiled signature; `take`'s views are copied)."""
    return tuple(np.ascontiguousarray(a, dtype=float) for a in arrays)


def _cross(a, b):
    """a x b of (..., 3) arrays (np.cross's axis handling costs more than the product at these sizes)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _drake_point(plant, context, body_name: str, p_B: np.ndarray):
    from pydrake.multibody.tree import JacobianWrtVariable

    frame = plant.GetBodyByName(body_name).body_frame()
    world = plant.world_frame()
    p = plant.CalcPointsPositions(context, frame, np.asarray(p_B, float).reshape(3, 1), world)[:, 0]
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kQDot, frame,
                                                np.asarray(p_B, float), world, world)
    return p, J


def _check(plant, q, method):
    if method not in METHODS:
        raise ExoOptError(f"spring kinematics method {method!r}: use one of {', '.join(METHODS)}")
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.ndim != 2 or q.shape[1] != plant.num_positions():
        raise ExoOptError(f"spring positions q have shape {q.shape}; expected (samples, {plant.num_positions()})")
    if not np.all(np.isfinite(q)):
        raise ExoOptError("spring positions q contain NaN or inf")
    return q


def _kinematics(plant, context, q, method):
    """ChainKinematics for "tree" / "auto" where it applies, else None (Drake per sample)."""
    if method == "drake":
        return None
    kin = chain_kinematics(plant, context, q)
    if kin is None and method == "tree":
        from ..rnea import unsupported_reason

        raise ExoOptError("the reduced-tree kinematics does not cover this plant: "
                          f"{unsupported_reason(plant) or 'its Context'}; use method='drake'")
    return kin


def _spring_spans(kin: ChainKinematics, springs):
    """(K (N, S), spans p_a - p_b (N, S, 3), their Jacobians J_a - J_b (N, S, 3, nq)) of every spring: on a
    kinematics a reuse_kinematics block keeps, springs with fixed points through `kin.spring_ends` (kept), else in
    one `points` batch (the same bits: each point is computed on its own)."""
    springs = list(springs)
    N, S = kin.samples, len(springs)
    K = np.empty((N, S))
    for s, sp in enumerate(springs):
        K[:, s] = sp[0]
    if kin.kept and all(sp[2].ndim == 1 and sp[4].ndim == 1 for sp in springs):
        d = np.empty((N, S, 3))
        J_d = np.empty((N, S, 3, kin.plant.num_velocities()))
        for s, (d_s, J_s) in enumerate(kin.spans([sp[1:] for sp in springs])):
            d[:, s], J_d[:, s] = d_s, J_s
        return K, d, J_d
    p = np.empty((N, 2 * S, 3))
    for s, (_, _, p_a, _, p_b) in enumerate(springs):
        p[:, s], p[:, S + s] = p_a, p_b
    pos, J = kin.points([sp[1] for sp in springs] + [sp[3] for sp in springs], p)
    pos, J = pos.reshape(N, 2, S, 3), J.reshape(N, 2, S, 3, J.shape[-1])
    return K, pos[:, 0] - pos[:, 1], J[:, 0] - J[:, 1]


def _check_springs(springs, N: int) -> list:
    """The springs with K a number or an (N,) array and points (3,) or (N, 3), all finite."""
    out = []
    for n, sp in enumerate(springs):
        K, body_a, p_a, body_b, p_b = sp
        K, p_a, p_b = (np.asarray(x, dtype=float) for x in (K, p_a, p_b))
        if K.shape not in ((), (N,)) or p_a.shape not in ((3,), (N, 3)) or p_b.shape not in ((3,), (N, 3)):
            raise ExoOptError(f"spring {n}: K has shape {K.shape} and the points {p_a.shape}, {p_b.shape}; give K "
                              f"as a number or ({N},) and each point as (3,) or ({N}, 3) (one per sample)")
        if not all(np.all(np.isfinite(x)) for x in (K, p_a, p_b)):
            raise ExoOptError(f"spring {n}: stiffness or attachment point is NaN or inf")
        out.append((K, body_a, p_a, body_b, p_b))
    return out


def _at(spring, k: int):
    """The spring at sample k (per-sample stiffness and points taken at k)."""
    K, body_a, p_a, body_b, p_b = spring
    return (K if K.ndim == 0 else K[k]), body_a, (p_a if p_a.ndim == 1 else p_a[k]), body_b, \
        (p_b if p_b.ndim == 1 else p_b[k])


def spring_potential(plant, context, q: np.ndarray, springs, method: str = "auto") -> np.ndarray:
    """Elastic energy (J) of the springs at each row of q (N, nq).

    A spring is (K N/m, body A, p_A in A, body B, p_B in B); K may be an (N,) array and the points
    (N, 3) arrays for springs that differ per sample (e.g. several settings in one call).
    """
    q = _check(plant, q, method)
    springs = _check_springs(springs, q.shape[0])
    kin = _kinematics(plant, context, q, method)
    if kin is not None:
        K, d, _ = _spring_spans(kin, springs)
        return 0.5 * np.einsum("ns,nsi,nsi->n", K, d, d)
    out = np.zeros(q.shape[0])
    for k in range(q.shape[0]):
        plant.SetPositions(context, q[k])
        for K, body_a, p_a, body_b, p_b in (_at(sp, k) for sp in springs):
            d = _drake_point(plant, context, body_a, p_a)[0] - _drake_point(plant, context, body_b, p_b)[0]
            out[k] += 0.5 * K * d @ d
    return out


def spring_generalized_gradient(plant, context, q: np.ndarray, springs, method: str = "auto",
                                kinematics: ChainKinematics | None = None) -> np.ndarray:
    """dV/dq (N, nq) of the springs at each row of q: the joint torques needed to hold them (minus their force).

    Springs as in `spring_potential`. kinematics: a ChainKinematics of this plant and Context along
    these q, to reuse (e.g. for the springs and the gravity torques at the same poses).
    """
    q = _check(plant, q, method)
    springs = _check_springs(springs, q.shape[0])
    kin = kinematics if kinematics is not None else _kinematics(plant, context, q, method)
    if kin is not None:
        if kin.samples != q.shape[0]:
            raise ExoOptError(f"the kinematics given has {kin.samples} samples, q has {q.shape[0]}")
        if kin.kept and all(sp[0].ndim == 0 and sp[2].ndim == 1 and sp[4].ndim == 1 for sp in springs):
            out = np.zeros((q.shape[0], plant.num_velocities()))  # the einsum below, from the kept terms
            for terms in kin.gradient_terms(springs):
                for t in terms:
                    out += t
            return out
        K, d, J_d = _spring_spans(kin, springs)
        return np.einsum("ns,nsi,nsij->nj", K, d, J_d)
    out = np.zeros((q.shape[0], plant.num_positions()))
    for k in range(q.shape[0]):
        plant.SetPositions(context, q[k])
        for K, body_a, p_a, body_b, p_b in (_at(sp, k) for sp in springs):
            pa, Ja = _drake_point(plant, context, body_a, p_a)
            pb, Jb = _drake_point(plant, context, body_b, p_b)
            out[k] += K * (pa - pb) @ (Ja - Jb)
    return out
