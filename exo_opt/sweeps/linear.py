"""Batched evaluation of the design tasks by linearity: one basis per trajectory and geometry.

For fixed (q, v, a) inverse dynamics is linear in the inertial parameters (the regressor form of
Atkeson, An & Hollerbach 1986). On the reduced tree (exo_opt.rnea) the parameters that enter are
each node's composite inertia, which Drake computes from the Context (every body: the subject's
segments, the payload, the drive masses), so one basis (exo_opt.regressor.NodeBasis: the node
regressor along the trajectory) serves every point with the same trajectory (motion, timing law
and samples, the law not depending on the Context) and the same geometry (joint frame poses,
gravity, damping and rotor inertia: `tree_geometry`'s signature), e.g. subjects of one height with
any body mass and payload, and any drive masses. A point then costs one reading of its Context's
parameters and one contraction.

The numbers of a point do not depend on the other points (of its chunk, or evaluated before): every
point takes the same path, its basis is a function of its own trajectory and geometry, built once
per process and kept (`BASES_KEPT` of them, least recently used dropped), and the contraction is the
same for each point. So the CSV is the same whatever the chunking, the workers or an interruption.
Bases that would not fit `BASIS_MAX_BYTES`, and timing laws that depend on the Context (toppra with
torque limits, optimal), take the per-point path (decided by the point alone). Both paths agree to
round-off (tests/test_sweep_linear.py: 1e-10 N·m).

Subjects and payloads (a population sweep) take neither a basis nor a Context per point: SubjectTorques
(below) gives every subject's torques along a timed motion as a weighted sum of anchor torques, computed
from the node parameters the scaling law maps from ONE Context (ParameterMap) and checked against Drake's.

`torque_summaries` serves the torques and timing tasks (peaks, RMS and peak power per point: for subjects
and payloads one compiled pass over a chunk's points, without a TorqueSeries each); `torque_series` gives
the TorqueSeries per point (the same numbers, bit for bit); `size_bases` the size task (the base with every drive mass zero and one
unit-mass torque per actuator site, exo_opt.actuators.torque_basis's TorqueBasis, without 1 + (sites)
inverse-dynamics passes per motion and point).
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np


BASES_KEPT = 32  # per process and task state
BASIS_MAX_BYTES = 64 * 2**20  # a basis is 80 N nv n bytes (401 samples, 7 joints: 1.6 MB)


class BasisCache:
    """NodeBases by (trajectory key, geometry signature), least recently used dropped beyond BASES_KEPT."""

    def __init__(self):
        self._bases: OrderedDict = OrderedDict()

    def get(self, plant, key, params, signature: bytes, traj):
        from ..regressor import node_basis

        k = (key, signature)
        if k in self._bases:
            self._bases.move_to_end(k)
            return self._bases[k]
        basis = node_basis(plant, params, signature, traj.q, traj.v, traj.a)
        self._bases[k] = basis
        while len(self._bases) > BASES_KEPT:
            self._bases.popitem(last=False)
        return basis


def fits(plant, traj) -> bool:
    """True if the trajectory's basis stays under BASIS_MAX_BYTES (a function of the point alone)."""
    from ..rnea import reduced_tree

    tree = reduced_tree(plant)
    return tree is not None and 80 * traj.q.shape[0] * plant.num_velocities() * len(tree.joints) <= BASIS_MAX_BYTES


def _covered(plant, context):
    """(params, signature) of the Context, or None where the reduced tree does not cover it."""
    from ..errors import ExoOptError
    from ..regressor import tree_geometry

    try:
        return tree_geometry(plant, context)
    except ExoOptError:
        return None


# ---------------------------------------------------------------- subjects and payloads without a Context per point

# A subject of body mass M and height H (exo_opt.scaling.set_subject: s_m = M / M_ref, s_L = H / H_ref)
# scales the segments' masses by s_m, their CoMs by s_L, their central inertias by s_m s_L^2, the
# telescopic links' CoMs and inertias by s_L and s_L^2, and the length joints' frame translations by
# s_L; a payload of P kg is a point mass at its body's origin. So the reduced tree's node parameters
# are polynomials (ParameterMap, built from ONE Context): the joint frame offsets affine in s_L, each
# node's mass, first moment and inertia about its origin (rest + s_m segments + P payload) of degree
# <= 2 in s_L. Along one timed motion (its q, v, a do not depend on the subject: trajectory_key) the
# recursion's velocities and accelerations are then affine in s_L, the body moments quadratic, the
# forces affine, so the torques are exactly (up to round-off) of degree HEIGHT_DEGREE = 2 in H, affine
# in s_m and in P (so are a zero-free-length spring's: quadratic in the attachment points). Torques
# at ANCHOR_HEIGHTS_M (Chebyshev points of the height range: Lagrange interpolation there amplifies
# round-off by < 1.7), per kind (the rest, the segments per unit s_m, the payload per kg; the last
# two without damping and rotor inertia, linear in the parameters) from one compiled call
# (exo_opt._rnea_numba.anchor_torques) give every subject's torques as a weighted sum of those anchor
# torques: no Context clone, set_subject or parameter read per point or per anchor (~1 ms each before:
# 11 Contexts per motion). Drake stays the source of truth: each motion's map is checked when it is
# built, along the whole motion, against the torques of Drake's own parameters (tree_geometry of a
# Context set to CHECK_POINT, off the anchors; that Context, its parameters and the ParameterMap read
# from it are kept per state and model: they do not depend on the motion), so a model whose torques
# are not this polynomial (another scaling) takes the per-point path.
HEIGHT_DEGREE = 2
CHECK_POINT = (77.7, 1.777, 0.37)  # body mass kg, height m, payload kg: not an anchor
CHECK_TOL = 1e-9  # relative to max(1 N·m, max |tau|): round-off of the anchors is ~1e-14


def _anchor_heights():
    from ..scaling import HEIGHT_RANGE_M

    lo, hi = HEIGHT_RANGE_M
    k = np.arange(HEIGHT_DEGREE + 1)
    return (lo + hi) / 2 + (hi - lo) / 2 * np.cos((2 * k + 1) * np.pi / (2 * HEIGHT_DEGREE + 2))


ANCHOR_HEIGHTS_M = _anchor_heights()
REST, SEGMENTS, PAYLOAD = 0, 1, 2  # kinds of node parameters in a ParameterMap


@dataclass(frozen=True)
class ParameterMap:
    """A reduced tree's parameters for any subject and payload, by the scaling law, in node frames (exo_opt.rnea):

        offset r = offset[0] + s_L offset[1],  parameter x = sum_j s_L^j (x[REST, j] + s_m x[SEGMENTS, j] + P x[PAYLOAD, j])

    for x in mass, first_moment, inertia (s_m, s_L: exo_opt.scaling's scales; P: payload kg). Rotations do not scale.
    """

    rotation: np.ndarray  # (n, 3, 3) E
    offset: np.ndarray  # (2, n, 3) m
    mass: np.ndarray  # (3 kinds, 3 powers of s_L, n) kg
    first_moment: np.ndarray  # (3, 3, n, 3) kg m
    inertia: np.ndarray  # (3, 3, n, 3, 3) kg m^2

    def at(self, kinds, scales) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(mass (S, n), first moment (S, n, 3), inertia (S, n, 3, 3)) of every kind at every s_L in `scales`,
        height-major (set l K + k: kinds[k] at scales[l])."""
        w = np.array([[1.0, s, s * s] for s in scales])
        kinds = list(kinds)
        return tuple(np.einsum("lj,kj...->lk...", w, x[kinds]).reshape(len(scales) * len(kinds), *x.shape[2:])
                     for x in (self.mass, self.first_moment, self.inertia))


_MAP_STRUCTURE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()  # plant -> {law key: _MapStructure}


@dataclass(frozen=True)
class _MapStructure:
    """What parameter_map reads, per plant and law (Context-independent: Drake objects, indices, defaults).

    bodies: per body of a node (node, body frame, child body frame or None where it is the child body itself);
    kind, scaled (set_subject scales it: its default inertia is used), M6 (default 6x6 inertia of a scaled body,
    the unit point mass of the swept payload, None: read from the Context); joints: per node (child frame, its
    default pose where set_subject scales it, else None; the same for the parent-side frame; the frame it is read
    against: the parent node's child body frame or the world frame, None where that is the frame's own body).
    """

    bodies: tuple
    kind: np.ndarray
    scaled: np.ndarray
    M6: tuple
    joints: tuple


def _map_structure(design, plant, tree, subject: bool, payload: bool) -> _MapStructure | None:
    sub = design.subject if subject else None
    law = (None if sub is None else (tuple(sub.segments), tuple(sub.telescopic), tuple(sub.length_joints)), payload)
    per_plant = _MAP_STRUCTURE.setdefault(plant, {})
    if law in per_plant:
        return per_plant[law]
    seg = set(sub.segments) if sub else set()
    tel = set(sub.telescopic) if sub else set()
    lengths = set(sub.length_joints) if sub else set()
    out = None
    if not any(plant.HasJointNamed(name) for name in lengths - {j.name() for j in tree.joints}):  # else: a weld
        def scaled_pose(joint, frame):  # set_subject's: the default pose in the body, translation x s_L
            if joint.name() in lengths and hasattr(frame, "SetPoseInParentFrame"):
                return frame.GetFixedPoseInBodyFrame().GetAsMatrix34()
            return None

        bodies, kind, scaled, M6, joints = [], [], [], [], []
        world = plant.world_frame()
        for i, joint in enumerate(tree.joints):
            child = joint.frame_on_child()
            C = child.body()
            for b in tree.groups[i]:
                body = plant.get_body(b)
                name = body.name()
                bodies.append((i, body, None if body.index() == C.index() else C.body_frame()))
                if name in seg or name in tel:
                    kind.append(SEGMENTS if name in seg else REST)
                    scaled.append(True)
                    M6.append(body.default_spatial_inertia().CopyToFullMatrix6())
                elif payload and name == "payload":  # exo_opt.model.point_mass: 1 kg at the body origin, per kg
                    kind.append(PAYLOAD)
                    scaled.append(False)
                    M6.append(np.diag([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))
                else:
                    kind.append(REST)
                    scaled.append(False)
                    M6.append(None)
            parent_side = joint.frame_on_parent()
            P = parent_side.body()
            p = tree.parent[i]
            base = world if p < 0 else tree.joints[p].frame_on_child().body().body_frame()
            joints.append((child, scaled_pose(joint, child), parent_side, scaled_pose(joint, parent_side), P,
                           None if (p >= 0 and base.body().index() == P.index()) else base))
        out = _MapStructure(tuple(bodies), np.array(kind, dtype=np.int64), np.array(scaled), tuple(M6), tuple(joints))
    per_plant[law] = out
    return out


_EYE34 = np.hstack([np.eye(3), np.zeros((3, 1))])


def parameter_map(design, plant, context, subject: bool, payload: bool) -> ParameterMap | None:
    """The ParameterMap of `plant` from `context` (read once): the bodies set_subject scales from their default
    inertias and the length joints' frames from their default poses, as set_subject sets them; every other body,
    weld and frame as `context` holds it (the subject does not change them). subject / payload: which are swept
    (not swept: the Context's own). None where the reduced tree does not cover the plant or a length joint is a
    weld (its frames would move welded bodies: not this map)."""
    from ..rnea import compiled_kernel, reduced_tree

    tree = reduced_tree(plant)
    if tree is None or (subject and design.subject is None):
        return None
    st = _map_structure(design, plant, tree, subject, payload)
    if st is None:
        return None
    n = len(tree.joints)
    node = np.array([b[0] for b in st.bodies], dtype=np.int64)
    X_CB = np.array([_EYE34 if f is None else plant.CalcRelativeTransform(context, f, body.body_frame()).GetAsMatrix34()
                     for _, body, f in st.bodies])
    M6 = np.array([m if m is not None else body.CalcSpatialInertiaInBodyFrame(context).CopyToFullMatrix6()
                   for m, (_, body, _) in zip(st.M6, st.bodies)])
    R_CM, m0, m1 = np.empty((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    X_PF, f0, f1, X_CP = np.empty((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.empty((n, 3, 4))
    for i, (child, child_default, side, side_default, P, base) in enumerate(st.joints):
        for R, t0, t1, frame, default in ((R_CM, m0, m1, child, child_default), (X_PF, f0, f1, side, side_default)):
            if default is not None:  # translation x s_L (set_subject)
                R[i], t1[i] = default[:, :3], default[:, 3]
            else:
                X = frame.CalcPoseInBodyFrame(context).GetAsMatrix34()
                R[i], t0[i] = X[:, :3], X[:, 3]
        X_CP[i] = _EYE34 if base is None else plant.CalcRelativeTransform(context, base, P.body_frame()).GetAsMatrix34()
    mass, h, I = np.empty((3, 3, n)), np.empty((3, 3, n, 3)), np.empty((3, 3, n, 3, 3))
    E, offset = np.empty((n, 3, 3)), np.empty((2, n, 3))
    args = (node, st.kind, st.scaled, M6, X_CB, R_CM, m0, m1, tree.adapt, X_PF, f0, f1, X_CP, tree.parent)
    kernel = compiled_kernel("subject_parameters")
    if kernel is not None:
        kernel(*args, mass, h, I, E, offset)
    else:
        _subject_parameters_numpy(*args, mass, h, I, E, offset)
    return ParameterMap(E, offset, mass, h, I)


def _subject_parameters_numpy(node, kind, scaled, M6, X_CB, R_CM, m0, m1, Ra, X_PF, f0, f1, X_CP, parent,
                              mass, h, I, E, offset) -> None:
    """exo_opt._rnea_numba.subject_parameters in numpy (without numba; the same numbers to round-off)."""
    m = M6[:, 3, 3]
    mc = np.stack([M6[:, 2, 4], M6[:, 0, 5], M6[:, 1, 3]], axis=1)  # m [c]x's entries (rnea.node_inertias')
    c = np.divide(mc, m[:, None], out=np.zeros_like(mc), where=m[:, None] > 0)

    def Q(a, b):  # (a . b) 1 - a b^T, per row
        return np.einsum("bi,bi->b", a, b)[:, None, None] * np.eye(3) - a[:, :, None] * b[:, None, :]

    Ic = M6[:, :3, :3] - m[:, None, None] * Q(c, c)  # central inertia
    RT = R_CM[node].transpose(0, 2, 1)
    R_MB = RT @ X_CB[:, :, :3]
    q0 = (RT @ (X_CB[:, :, 3] - m0[node])[:, :, None])[:, :, 0]
    q1 = -(RT @ m1[node][:, :, None])[:, :, 0]
    Rc = (R_MB @ c[:, :, None])[:, :, 0]
    d0 = q0 + np.where(scaled[:, None], 0.0, Rc)  # the CoM in the node's joint frame: d0 + s_L d1
    d1 = q1 + np.where(scaled[:, None], Rc, 0.0)
    Ic_M = R_MB @ Ic @ R_MB.transpose(0, 2, 1)
    mm = m[:, None, None]
    mass[:], h[:], I[:] = 0.0, 0.0, 0.0
    np.add.at(mass, (kind, 0, node), m)
    np.add.at(h, (kind, 0, node), m[:, None] * d0)
    np.add.at(h, (kind, 1, node), m[:, None] * d1)
    np.add.at(I, (kind, 0, node), mm * Q(d0, d0) + np.where(scaled[:, None, None], 0.0, Ic_M))
    np.add.at(I, (kind, 1, node), mm * (Q(d0, d1) + Q(d1, d0)))
    np.add.at(I, (kind, 2, node), mm * Q(d1, d1) + np.where(scaled[:, None, None], Ic_M, 0.0))
    RaT = Ra.transpose(0, 2, 1)
    h[:] = (RaT @ h[..., None])[..., 0]
    I[:] = RaT @ I @ Ra
    eye = np.eye(3)
    R_Cm = np.where((parent < 0)[:, None, None], eye, R_CM[parent])
    p0 = np.where((parent < 0)[:, None], 0.0, m0[parent])
    p1 = np.where((parent < 0)[:, None], 0.0, m1[parent])
    R_CP, p_CP = X_CP[:, :, :3], X_CP[:, :, 3]
    rot = R_Cm.transpose(0, 2, 1) @ R_CP @ X_PF
    t0 = (R_Cm.transpose(0, 2, 1) @ (p_CP + (R_CP @ f0[:, :, None])[:, :, 0] - p0)[:, :, None])[:, :, 0]
    t1 = (R_Cm.transpose(0, 2, 1) @ ((R_CP @ f1[:, :, None])[:, :, 0] - p1)[:, :, None])[:, :, 0]
    Ra_parent = np.where((parent < 0)[:, None, None], eye, Ra[parent])
    E[:] = RaT @ rot.transpose(0, 2, 1) @ Ra_parent  # as exo_opt.rnea._read_parameters
    RpT = Ra_parent.transpose(0, 2, 1)
    offset[0], offset[1] = (RpT @ t0[:, :, None])[:, :, 0], (RpT @ t1[:, :, None])[:, :, 0]


@dataclass(frozen=True)
class SubjectTorques:
    """Joint torques (N, nv) along one timed motion for any subject and payload, from anchor torques.

    heights None: the model's own subject (only a payload swept). Rows of `anchors` (each an (N, nv)
    array raveled), per anchor height l: the torques of every body but the segments' (subject swept)
    and the payload's (payload swept), springs taken out; then (subject swept) the segments' per unit
    of s_m; then (payload swept) the payload's per kg.
    """

    traj: object  # the timed motion (pipeline's trajectory: t, q, v, a)
    heights: np.ndarray | None  # (L,) m
    anchors: np.ndarray  # (parts * L, N * nv) N·m, N·m, N·m/kg
    shape: tuple  # (N, nv)
    subject: bool
    payload: bool
    reference: tuple = (1.0, 1.0)  # the design's reference body mass kg and height m (s_m, s_L = M / M_ref, H / H_ref)
    _weights: dict = field(default_factory=dict, compare=False, repr=False)  # height m -> Lagrange weights

    def coefficients(self, body_mass_kg: float | None, height_m: float | None, payload_kg: float | None) -> list:
        """The weights of the anchors' rows for one point: (Lagrange weight of the height) x (1, s_m, payload)."""
        if self.heights is None:
            w = [1.0]
        else:  # subjects share heights: the weights are kept per height (a function of it alone)
            w = self._weights.get(height_m)
            if w is None:
                w = self._weights[height_m] = _lagrange(self.heights, height_m)
        c = list(w)
        if self.subject:
            s_m = body_mass_kg / self.reference[0]  # set_subject's scale, the same float
            c += [s_m * x for x in w]
        if self.payload:
            c += [payload_kg * x for x in w]
        return c

    def torques(self, body_mass_kg: float | None, height_m: float | None, payload_kg: float | None) -> np.ndarray:
        """The point's torques (N, nv): the anchors' rows weighted left to right (weighted_rows), the same
        operations for every point (chunk-independent bit for bit; the same bits as `summaries`)."""
        c = np.array([self.coefficients(body_mass_kg, height_m, payload_kg)])
        out = np.empty((1, self.anchors.shape[1]))
        _weighted_rows(c, self.anchors, out)
        return out.reshape(self.shape)

    def summaries(self, coefficients: np.ndarray) -> np.ndarray:
        """(P, 3, nv): per point (a row of coefficients), the TorqueSeries.summary of its torques (peak |tau|,
        RMS tau, peak |tau v| per joint) without building them one by one: the same bits as summary()."""
        from ..rnea import compiled_kernel

        c = np.ascontiguousarray(coefficients, dtype=float)
        out = np.empty((c.shape[0], 3, self.shape[1]))
        kernel = compiled_kernel("weighted_summaries")
        if kernel is not None and self.shape[0] >= 2 and self.shape[1] >= 2:  # TorqueSeries.summary's compiled case
            kernel(c, self.anchors, np.ascontiguousarray(self.traj.v, dtype=float),
                   np.ascontiguousarray(self.traj.t, dtype=float), out)
            return out
        from ..dynamics import TorqueSeries

        tau = np.empty_like(c, shape=(c.shape[0], self.anchors.shape[1]))
        _weighted_rows(c, self.anchors, tau)
        t = self.traj
        for k, row in enumerate(tau):
            x = row.reshape(self.shape)
            out[k] = TorqueSeries((), t.t, t.q, t.v, t.a, x, x * t.v).summary()
        return out


def _weighted_rows(c, A, out) -> None:
    """exo_opt._rnea_numba.weighted_rows (compiled), or the same operations in numpy without numba."""
    from ..rnea import compiled_kernel

    kernel = compiled_kernel("weighted_rows")
    if kernel is not None:
        kernel(c, A, out)
        return
    for p in range(c.shape[0]):
        out[p] = c[p, 0] * A[0]
        for k in range(1, c.shape[1]):
            out[p] += c[p, k] * A[k]


def _lagrange(nodes, x: float) -> list:
    """Weights w_l with sum_l w_l f(nodes_l) = the interpolating polynomial of f at x (plain floats: ~µs)."""
    nodes = [float(v) for v in nodes]
    w = []
    for l, xl in enumerate(nodes):
        num = den = 1.0
        for m, xm in enumerate(nodes):
            if m != l:
                num *= x - xm
                den *= xl - xm
        w.append(num / den)
    return w


def subject_of(p: dict) -> tuple[float, float] | None:
    """(body mass kg, height m) the point's Context gets, or None for the model's own subject."""
    if p.get("subject") is not None:
        from ..anthropometry import person

        who = person(p["subject"])
        return who.body_mass_kg, who.stature_m
    if p.get("body_mass_kg") is not None:
        return p["body_mass_kg"], p["height_m"]
    return None


def subject_torques(state, p: dict, motion, key) -> SubjectTorques | None:
    """The SubjectTorques of the point's timed motion (cached on `state` per trajectory key and kind of
    point), or None where the point needs its own Context (no subject or payload swept, a law that
    depends on the Context, a model the reduced tree does not cover or that fails the check)."""
    swept = (p.get("subject") is not None or p.get("body_mass_kg") is not None, p.get("payload_kg") is not None)
    if key is None or not any(swept):
        return None
    maps = state.__dict__.setdefault("_subject_torques", {})
    k = (key, swept)
    if k not in maps:
        maps[k] = _build_subject_torques(state, p, motion, *swept)
    return maps[k]


def _check_point(state, p: dict, subject: bool, payload: bool):
    """(model, its Context at CHECK_POINT, Drake's TreeParameters there, the ParameterMap read from that Context)
    of the point's model and kind, or None where the reduced tree does not cover them: once per state (none of it
    depends on the motion; a process's first map pays it), kept for every motion's SubjectTorques."""
    kept = state.__dict__.setdefault("_parameter_maps", {})
    k = (not p["no_exo"], subject, payload)
    if k not in kept:
        mass, height, load = CHECK_POINT
        check = {**p, "subject": None, "body_mass_kg": mass if subject else None,
                 "height_m": height if subject else None, "payload_kg": load if payload else None}
        model, ctx = state.context(check)  # the one Context: Drake's parameters at the check point
        geometry = _covered(model.plant, ctx)
        pmap = None if geometry is None else parameter_map(state.design, model.plant, ctx, subject, payload)
        kept[k] = None if pmap is None else (check, model, ctx, geometry[0], pmap)
    return kept[k]


def _build_subject_torques(state, p, motion, subject: bool, payload: bool):
    from ..pipeline import spring_torque_term
    from ..rnea import reduced_tree

    point = _check_point(state, p, subject, payload)
    if point is None:
        return None
    check, model, ctx, drake, pmap = point
    mass, height, load = CHECK_POINT
    plant = model.plant
    traj = state.trajectory({**p, **{k: check[k] for k in ("subject", "body_mass_kg", "height_m", "payload_kg")}},
                            motion, ctx)
    ref = (state.design.subject.reference_body_mass_kg, state.design.subject.reference_height_m) if subject else (1.0, 1.0)
    heights = ANCHOR_HEIGHTS_M if subject else None
    scales = [h / ref[1] for h in heights] if subject else [1.0]
    kinds = [REST] + ([SEGMENTS] if subject else []) + ([PAYLOAD] if payload else [])
    L = len(scales)
    tau = _anchor_torques(reduced_tree(plant), pmap, kinds, scales, drake, traj)
    extra = drake.damping * traj.v + drake.reflected_inertia * traj.a  # not scaled by the subject
    spring = spring_torque_term(state.design, model, ctx, traj.q)  # parallel springs (pipeline), as per point
    springs = [spring] * L
    if subject and not isinstance(spring, float):  # springs on a subject's frames: at each anchor height
        springs = []
        c_h = None
        for h in heights:
            _, c_h = state.context({**check, "height_m": float(h)}, c_h)
            springs.append(spring_torque_term(state.design, model, c_h, traj.q))
    K = len(kinds)
    parts = [tau[l * K] + extra - springs[l] for l in range(L)]
    for k in range(1, K):
        parts += [tau[l * K + k] for l in range(L)]
    out = SubjectTorques(traj, heights, np.array([x.ravel() for x in parts]), tau.shape[1:], subject, payload, ref)
    want = tau[-1] + extra - spring
    got = out.torques(mass if subject else None, height if subject else None, load if payload else None)
    if not (np.all(np.isfinite(out.anchors))
            and np.max(np.abs(got - want)) <= CHECK_TOL * max(1.0, float(np.max(np.abs(want))))):
        return None  # not the scaling this map assumes: every point reads its own Context
    return out


def _anchor_torques(tree, pmap: ParameterMap, kinds: list, scales: list, drake, traj) -> np.ndarray:
    """(L K + 1, N, nv): the reduced-tree torques (no damping, no rotor inertia) of every kind at every s_L in
    `scales` (set l K + k) by the map, then of Drake's parameters `drake` (TreeParameters at the check point) on
    Drake's geometry, along the trajectory: one compiled call (exo_opt._rnea_numba.anchor_torques), or
    exo_opt.rnea.rnea_sets on the same sets without numba."""
    from ..rnea import _c_order, compiled_kernel, rnea_sets

    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (traj.q, traj.v, traj.a))
    out = np.empty((len(scales) * len(kinds) + 1, *q.shape))
    kernel = compiled_kernel("anchor_torques")
    if kernel is not None:
        kernel(*_c_order(tree.kind, tree.parent, tree.velocity_index, pmap.rotation, pmap.offset[0], pmap.offset[1],
                         scales, kinds, pmap.mass, pmap.first_moment, pmap.inertia, drake.rotation, drake.offset,
                         drake.mass, drake.first_moment, drake.inertia, drake.gravity), q, v, a, out)
        return out
    L, n = len(scales), len(drake.mass)
    sets = [np.concatenate([x, y[None]]) for x, y in zip(pmap.at(kinds, scales),
                                                          (drake.mass, drake.first_moment, drake.inertia))]
    group = [l for l in range(L) for _ in kinds] + [L]  # the last set: Drake's parameters, on Drake's geometry
    rotation = np.concatenate([np.broadcast_to(pmap.rotation, (L, n, 3, 3)), drake.rotation[None]])
    offset = np.concatenate([pmap.offset[0] + np.array(scales)[:, None, None] * pmap.offset[1], drake.offset[None]])
    return rnea_sets(tree, rotation, offset, group, *sets, drake.gravity, q, v, a)


def _mass_and_payload(p: dict) -> tuple[float | None, float | None, float | None]:
    """(body mass kg, height m, payload kg) of the point (None: not swept), checked as the per-point path checks them."""
    from ..scaling import check_subject

    subject = subject_of(p)
    if subject is not None:
        check_subject(*subject)  # set_subject's check and message (before any map is built)
    payload = p.get("payload_kg")
    if payload is not None:
        from ..model import point_mass

        point_mass(payload)  # Drake's own check of the mass, as the per-point path makes it
    mass, height = (None, None) if subject is None else (float(subject[0]), float(subject[1]))
    return mass, height, None if payload is None else float(payload)


# ---------------------------------------------------------------- torques and timing

def _point_series(state, p: dict, motion, key):
    """The TorqueSeries of a point no SubjectTorques serves (its basis, or the per-point path), passive joints checked."""
    from ..dynamics import TorqueSeries
    from ..pipeline import check_passive, spring_torque_term
    from .tasks import series

    if key is None:  # the law depends on the Context (optimal, toppra with torque limits): per point, timed once
        return series(state, p)
    model, ctx = state.context(p)
    traj = state.trajectory(p, motion, ctx)
    geometry = _covered(model.plant, ctx) if fits(model.plant, traj) else None
    if geometry is None:  # the per-point path (no basis applies)
        return series(state, p)
    params, signature = geometry
    tau = state.bases.get(model.plant, key, params, signature, traj).torques(params)
    tau = tau - spring_torque_term(state.design, model, ctx, traj.q)  # parallel springs (pipeline)
    ts = TorqueSeries(tuple(model.joint_names), traj.t, traj.q, traj.v, traj.a, tau, tau * traj.v)
    check_passive(state.design, ts, motion.name)
    return ts


def _mapped_series(state, p, motion, smap, who):
    """The TorqueSeries of a point from its SubjectTorques, passive joints checked."""
    from ..dynamics import TorqueSeries
    from ..pipeline import check_passive

    traj = smap.traj
    tau = smap.torques(*who)
    ts = TorqueSeries(tuple(state.design.plant(not p["no_exo"]).joint_names), traj.t, traj.q, traj.v, traj.a, tau,
                      tau * traj.v)
    check_passive(state.design, ts, motion.name)
    return ts


def _each_point(state, points):
    """Per point (index, p, motion, trajectory key, its SubjectTorques or None, (mass, height, payload)) or
    (index, exception): the motion, key and timing law looked up once per distinct combination of a point's
    motion and timing parameters (a population sweep's points share them)."""
    seen = {}
    names = ("motion", "motion_file", "timing", "duration_s", "max_vel_rad_s", "max_acc_rad_s2", "max_jerk_rad_s3",
             "samples", "no_exo")
    for i, p in enumerate(points):
        try:
            combo = tuple(p.get(k) for k in names)
            hit = seen.get(combo)
            if hit is None:
                motion = state.motion(p)
                hit = seen[combo] = (motion, state.trajectory_key(p, motion))
            motion, key = hit
            if key is None:
                yield i, p, motion, key, None, None
                continue
            who = _mass_and_payload(p)  # checked first: a bad subject gets its own message
            yield i, p, motion, key, subject_torques(state, p, motion, key), who  # (its own cache per kind)
        except Exception as exc:  # noqa: BLE001 - the point's error row
            yield i, exc


def _live_points(state, points: list[dict], out: list):
    """_each_point's points that did not fail before their evaluation, as (index, p, motion, key, map, who); the
    Exception of each one that did written into `out` at its index."""
    for i, *rest in _each_point(state, points):
        if len(rest) == 1:
            out[i] = rest[0]
        else:
            yield (i, *rest)


def torque_series(state, points: list[dict]) -> list:
    """Per point, the TorqueSeries of its timed motion (passive joints checked) or the Exception it raised.

    state: a tasks.DesignState (its `bases` a BasisCache); points: complete parameter dicts.
    """
    out = [None] * len(points)
    for i, p, motion, key, smap, who in _live_points(state, points, out):
        try:
            out[i] = (_mapped_series(state, p, motion, smap, who) if smap is not None
                      else _point_series(state, p, motion, key))
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out[i] = exc
    return out


def torque_summaries(state, points: list[dict]) -> list:
    """Per point, (motion time s, peak |tau|, RMS tau, peak |tau v|, the timed motion) (lists of floats per joint:
    TorqueSeries.summary's bits; the motion: anything with its v and a, shared by the points of one map) of its
    timed motion, passive joints checked, or the Exception it raised: `torque_series` without a TorqueSeries per
    point where a SubjectTorques serves it (one compiled pass per map over its points)."""
    out = [None] * len(points)
    groups = {}  # id(SubjectTorques) -> (it, motion, no_exo, [(index, p, who)], [coefficients])
    for i, p, motion, key, smap, who in _live_points(state, points, out):
        try:
            if smap is not None:
                g = groups.setdefault(id(smap), (smap, motion, p["no_exo"], [], []))
                g[4].append(smap.coefficients(*who))
                g[3].append((i, p, who))
                continue
            ts = _point_series(state, p, motion, key)
            out[i] = (float(ts.t[-1]), *(x.tolist() for x in ts.summary()), ts)
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out[i] = exc
    design = state.design
    for smap, motion, no_exo, which, rows in groups.values():
        actuated = {a.joint for a in design.actuators}
        passive = [k for k, j in enumerate(design.plant(not no_exo).joint_names) if j not in actuated]
        t_end = float(smap.traj.t[-1])
        summary = smap.summaries(np.array(rows))
        over = (summary[:, 0, passive] > design.passive_tolerance_Nm).any(axis=1) if passive else [False] * len(rows)
        for (i, p, who), values, bad in zip(which, summary.tolist(), over):
            if bad:  # check_passive's test on the peaks (every point); its message from the point's series:
                try:
                    _mapped_series(state, p, motion, smap, who)
                except Exception as exc:  # noqa: BLE001 - the point's error row
                    out[i] = exc
                    continue
            out[i] = (t_end, *values, smap.traj)
    return out


# ---------------------------------------------------------------- size

def size_bases(state, points: list[dict]) -> list:
    """Per point, its TorqueBases (one per motion, exo_opt.actuators.torque_basis) or the Exception it raised.

    The base: the point's Context with every drive mass zero; the unit torque of site k: the change of
    the node parameters when its drive weighs 1 kg (read from the Context, as torque_basis sets it)
    through the basis, so each is exactly linear in that drive's mass.
    """
    from ..actuators.torque_basis import TorqueBasis
    from ..pipeline import set_drive_masses, spring_torque_term
    from ..regressor import node_parameters, tree_geometry
    from .tasks import size_point_bases

    d = state.design
    sites = state.sites
    zero = {s.label: 0.0 for s in sites}
    plant = d.plant().plant
    out = []
    for p in points:
        try:
            motions = state.size_motions(p)
            keys = [state.trajectory_key(p, m) for m in motions]
            _, ctx = state.context({**p, "no_exo": False})
            refs = [state.reference_basis(p, m, ctx) for m in motions]  # each timed motion's trajectory and Timing
            set_drive_masses(d, plant, ctx, zero)
            geometry = _covered(plant, ctx)
            if (p.get("session") or geometry is None or any(r is None for r in refs)
                    or not all(fits(plant, r.traj) for r in refs)):  # sessions: the per-point path
                out.append(size_point_bases(state, p))  # the per-point path
                continue
            params, signature = geometry
            pi0 = node_parameters(params)
            unit_pi = {}
            for s in sites:  # a 1 kg drive at the site (torque_basis's unit): the node parameters it changes
                set_drive_masses(d, plant, ctx, {s.label: 1.0})
                unit_pi[s.label] = node_parameters(tree_geometry(plant, ctx)[0]) - pi0
                set_drive_masses(d, plant, ctx, {s.label: 0.0})
            bases = []
            for motion, key, ref in zip(motions, keys, refs):
                basis = state.bases.get(plant, key, params, signature, ref.traj)
                base = basis.torques(params) - spring_torque_term(d, d.plant(), ctx, ref.traj.q)  # parallel springs
                bases.append(TorqueBasis(motion.name, ref.traj, base,
                                         {label: basis.contract(dpi) for label, dpi in unit_pi.items()}, sites, d.name,
                                         ref.timing, ref.passive, ref.passive_tolerance_Nm))
            out.append(bases)
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out.append(exc)
    return out
