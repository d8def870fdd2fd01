"""Inverse dynamics of a whole trajectory at once: recursive Newton–Euler on a plant's reduced tree.

Drake evaluates `CalcInverseDynamics` one sample at a time on its full tree, where every welded
part is a body of its own. Here the tree is reduced to one node per moving joint (each welded
subtree merged into one composite body) and the recursive Newton–Euler algorithm (Featherstone,
*Rigid Body Dynamics Algorithms*, 2008, Table 5.1) runs over all samples in one call.

Every number is read from the plant and its Context at each call: composite spatial inertias
(`CalcSpatialInertia` of each welded group about its joint's child frame), the constant poses
between joint frames (`CalcRelativeTransform`), joint damping, actuator reflected inertia and the
gravity field, so subject scaling, drive masses, payloads and frame poses set in the Context flow
through unchanged. Only the structure (which joints, which welded groups, the axes) is cached per
plant. Plants it does not cover (joints other than revolute and prismatic, floating bodies, force
elements other than gravity, gravity disabled on some bodies only) get `None` from
`reduced_tree`/`tree_parameters`; `exo_opt.dynamics.inverse_dynamics` then uses Drake.

What it computes equals Drake's `CalcInverseDynamics(context, a, forces)` with
`forces = CalcForceElementsContribution(context)`:

    tau = M(q) a + C(q, v) v - tau_g(q) + d v + rho^2 I_rotor a

(joint damping d and reflected rotor inertia rho^2 I_rotor included, as Drake includes them).

Two kernels compute the same numbers: plain numpy, and a compiled one (numba, a core dependency),
about 3x faster (benchmarks/bench_inverse_dynamics.py); `kernel="auto"` uses the compiled one
whenever numba is installed (numpy is the fallback without it; see "kernels" below).

Node frames: node i's frame B_i is its joint's child frame M rotated by a constant R_a so that
the joint axis is z; the parent side uses F' = F R_a, so X_F'B(q) is Rz(q) (revolute) or a
translation q e_z (prismatic). Spatial vectors are [angular; linear] in the node frame at its
origin.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import numpy as np

from .errors import ExoOptError

REVOLUTE, PRISMATIC = 0, 1
_TREES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()  # plant -> (tree, reason, scratch)


@dataclass
class _Scratch:
    """A Context of the plant at its default state, into which a caller's parameters are copied.

    Reading the parameters there makes them independent of the caller's state (the poses and
    composite inertias are constant, but their last bits would follow q) and leaves the caller's
    Context untouched; the lock keeps threads from reading each other's parameters.
    """

    context: object
    lock: threading.Lock


@dataclass(frozen=True)
class ReducedTree:
    """The structure of a plant's reduced tree: one node per moving joint, parents first.

    Context-independent only (which joints and bodies, axes); parameters are read per call.
    """

    joints: tuple  # Drake joints, parents before children
    kind: np.ndarray  # (n,) REVOLUTE or PRISMATIC
    parent: np.ndarray  # (n,) parent node, -1 for the bodies welded to the world
    velocity_index: np.ndarray  # (n,) index of the joint's velocity in the plant
    groups: tuple  # per node: BodyIndex of every body welded to the joint's child body
    parent_frames: tuple  # per node: the parent node's joint child frame, or the world frame
    adapt: np.ndarray  # (n, 3, 3) R_MB: columns are node-frame axes in the joint frame, z = joint axis
    model_instances: tuple  # model instances of the moving bodies (for the gravity switch)
    actuators: tuple  # (JointActuator, velocity index) of every joint actuator
    num_velocities: int


@dataclass(frozen=True)
class TreeParameters:
    """Context-dependent parameters of a reduced tree, SI units, node frames (see module doc)."""

    rotation: np.ndarray  # (n, 3, 3) E: parent-node coordinates -> F' coordinates
    offset: np.ndarray  # (n, 3) origin of F' from the parent node's origin, parent-node coordinates (m)
    mass: np.ndarray  # (n,) kg, composite mass of each welded group
    first_moment: np.ndarray  # (n, 3) kg m, mass times CoM, node coordinates
    inertia: np.ndarray  # (n, 3, 3) kg m^2, about the node origin, node coordinates
    gravity: np.ndarray  # (3,) m/s^2 in the world frame (zero where gravity is disabled)
    damping: np.ndarray  # (nv,) N·m·s/rad or N·s/m, joint damping
    reflected_inertia: np.ndarray  # (nv,) kg m^2 or kg, rho^2 I_rotor of the joint actuators


# ---------------------------------------------------------------- structure (cached per plant)

def reduced_tree(plant) -> ReducedTree | None:
    """The reduced tree of a finalized float MultibodyPlant, or None where it is not covered."""
    return _cached(plant)[0]


def unsupported_reason(plant) -> str | None:
    """Why the reduced-tree path does not cover `plant` (None when it does)."""
    return _cached(plant)[1]


def _cached(plant):
    try:
        return _TREES[plant]
    except KeyError:
        pass
    tree, reason = _analyse(plant)
    entry = (tree, reason, None if tree is None else _Scratch(plant.CreateDefaultContext(), threading.Lock()))
    _TREES[plant] = entry
    return entry


def _analyse(plant):
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import (ForceElementIndex, JointIndex, PrismaticJoint, RevoluteJoint,
                                        UniformGravityFieldElement, WeldJoint)

    if not isinstance(plant, MultibodyPlant):  # the float plant only (AutoDiff / symbolic: Drake)
        return None, f"{type(plant).__name__} is not a float MultibodyPlant"
    if not plant.is_finalized():
        return None, "plant is not finalized"
    if plant.num_positions() != plant.num_velocities():
        return None, "positions and velocities differ in number (quaternion joint)"
    for i in range(plant.num_force_elements()):
        element = plant.get_force_element(ForceElementIndex(i))
        if not isinstance(element, UniformGravityFieldElement):
            return None, f"force element {type(element).__name__} is not covered"
    moving = []
    for i in plant.GetJointIndices():
        joint = plant.get_joint(JointIndex(int(i)) if not isinstance(i, JointIndex) else i)
        if isinstance(joint, WeldJoint):
            continue
        if not isinstance(joint, (RevoluteJoint, PrismaticJoint)):
            return None, f"joint {joint.name()} of type {joint.type_name()} is not covered"
        moving.append(joint)
    world = plant.world_body()
    group_of = {b.index(): -1 for b in plant.GetBodiesWeldedTo(world)}
    groups = []
    for k, joint in enumerate(moving):
        bodies = plant.GetBodiesWeldedTo(joint.child_body())
        groups.append(tuple(b.index() for b in bodies))
        for b in bodies:
            group_of[b.index()] = k
    if len(group_of) != plant.num_bodies():
        return None, "a body is attached by no covered joint"
    # parents before children: depth first from the world's welded group
    children = {}
    for k, joint in enumerate(moving):
        children.setdefault(group_of[joint.parent_body().index()], []).append(k)
    order, stack = [], list(reversed(children.get(-1, [])))
    while stack:
        k = stack.pop()
        order.append(k)
        stack.extend(reversed(children.get(k, [])))
    if len(order) != len(moving):
        return None, "joints do not form a tree rooted at the world"
    node_of = {k: i for i, k in enumerate(order)}
    joints = tuple(moving[k] for k in order)
    parent = np.array([node_of.get(group_of[j.parent_body().index()], -1) for j in joints], dtype=np.int64)
    kind = np.array([REVOLUTE if isinstance(j, RevoluteJoint) else PRISMATIC for j in joints], dtype=np.int64)
    adapt = np.array([_frame_with_z(j.revolute_axis() if k == REVOLUTE else j.translation_axis())
                      for j, k in zip(joints, kind)]).reshape(len(joints), 3, 3)
    parent_frames = tuple(plant.world_frame() if p < 0 else joints[p].frame_on_child() for p in parent)
    instances = tuple(sorted({int(plant.get_body(b).model_instance()) for k in order for b in groups[k]}))
    actuators = tuple((plant.get_joint_actuator(i), plant.get_joint_actuator(i).joint().velocity_start())
                      for i in plant.GetJointActuatorIndices())
    tree = ReducedTree(joints, kind, parent, np.array([j.velocity_start() for j in joints], dtype=np.int64),
                       tuple(groups[k] for k in order), parent_frames, adapt, instances, actuators,
                       plant.num_velocities())
    return tree, None


def _frame_with_z(axis) -> np.ndarray:
    """A rotation whose third column is the unit `axis` (the other two complete a right-handed frame)."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


# ---------------------------------------------------------------- parameters (read per call)

def tree_parameters(plant, context, tree: ReducedTree) -> TreeParameters | None:
    """The tree's parameters as set in `context` now; None where the context is not covered.

    `context` is only read (its parameters are copied into a scratch Context of the plant).
    """
    return read_parameters(plant, context, lambda scratch: _read_parameters(plant, scratch, tree))


def read_parameters(plant, context, read):
    """read(scratch): a scratch Context of the plant at its default state with `context`'s parameters.

    Only for plants `reduced_tree` covers. `context` itself is neither changed nor kept.
    """
    scratch = _cached(plant)[2]
    with scratch.lock:
        scratch.context.get_mutable_parameters().SetFrom(context.get_parameters())
        return read(scratch.context)


def _read_parameters(plant, context, tree):
    from pydrake.multibody.tree import ModelInstanceIndex

    gravity_field = plant.gravity_field()
    enabled = {gravity_field.is_enabled(ModelInstanceIndex(m)) for m in tree.model_instances}
    if len(enabled) > 1:
        return None  # gravity on some moving bodies only
    gravity = np.asarray(gravity_field.gravity_vector(), dtype=float) if enabled != {False} else np.zeros(3)
    n = len(tree.joints)
    X = np.empty((n, 3, 4))  # pose of each joint's parent frame F in the parent node's frame M_p
    M = np.empty((n, 6, 6))  # composite spatial inertia of each welded group about M, in M
    damping = np.zeros(tree.num_velocities)
    for i, joint in enumerate(tree.joints):
        X[i] = plant.CalcRelativeTransform(context, tree.parent_frames[i], joint.frame_on_parent()).GetAsMatrix34()
        M[i] = plant.CalcSpatialInertia(context, joint.frame_on_child(), tree.groups[i]).CopyToFullMatrix6()
        damping[tree.velocity_index[i]] = joint.GetDamping(context)
    Ra = tree.adapt
    Ra_parent = np.where((tree.parent < 0)[:, None, None], np.eye(3), Ra[tree.parent])
    RaT = Ra.transpose(0, 2, 1)
    E = RaT @ X[:, :, :3].transpose(0, 2, 1) @ Ra_parent  # (Ra_p^T R_MpF Ra)^T
    r = (Ra_parent.transpose(0, 2, 1) @ X[:, :, 3:])[:, :, 0]
    mass, h, inertia = node_inertias(M, Ra)
    reflected = np.zeros(tree.num_velocities)
    for actuator, index in tree.actuators:
        reflected[index] += actuator.calc_reflected_inertia(context)
    return TreeParameters(E, r, mass, h, inertia, gravity, damping, reflected)


def node_inertias(M, Ra):
    """(mass (n,), first moment (n, 3), inertia about the origin (n, 3, 3)) in node coordinates,
    of spatial inertia matrices M (n, 6, 6) (Drake's CopyToFullMatrix6, about and in the joint
    child frame) and the node frames' rotations Ra (n, 3, 3)."""
    RaT = Ra.transpose(0, 2, 1)
    skew = M[:, :3, 3:]  # m [c]x
    h = (RaT @ np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)[:, :, None])[:, :, 0]
    return M[:, 3, 3].copy(), h, RaT @ M[:, :3, :3] @ Ra


# ---------------------------------------------------------------- kernels

# kernel="auto" is the compiled (numba) kernel whenever numba is installed (a core dependency): per
# call it beats numpy at every trajectory length (benchmarks/bench_inverse_dynamics.py --crossover),
# and one kernel everywhere keeps reports the same on every install. numba's import and the loading
# of the cached machine code cost ~0.6 s once per process; compiling them (an empty cache: a fresh
# install or a changed _rnea_numba.py) takes ~5 s for rnea and ~8 s for the regressor, once per
# installation: `python -m exo_opt.rnea` does it at install time (README), and a command that
# meets an empty cache says so on stderr before it compiles.
_COMPILED: list = []  # [module or None] once imported
_WARNED: set = set()  # kernels whose empty cache was announced


def compiled_kernels_available() -> bool:
    """True if the compiled (numba) kernels can be used (imports them on the first call)."""
    if not _COMPILED:
        try:
            from . import _rnea_numba
        except ImportError:
            _rnea_numba = None
        _COMPILED.append(_rnea_numba)
    return _COMPILED[0] is not None


def compiled_kernel(name: str):
    """The compiled kernel `name` of exo_opt._rnea_numba, or None without numba (the caller's numpy path then)."""
    return getattr(_COMPILED[0], name) if compiled_kernels_available() else None


def numba_installed() -> bool:
    """True if numba can be imported (without importing it: ~0.5 s)."""
    if _COMPILED:
        return _COMPILED[0] is not None
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def use_compiled_kernels() -> bool:
    """True if kernel="auto" uses the compiled kernels (numba installed); imports them.

    Kept for callers of the time when "auto" meant numpy unless this was called; "auto" now uses
    the compiled kernels whenever numba is installed.
    """
    return compiled_kernels_available()


def compiled_kernels_enabled() -> bool:
    """True if kernel="auto" uses the compiled kernels: numba is installed (not imported by this check)."""
    return numba_installed()


def kernel_cache_is_warm(name: str) -> bool | None:
    """True if numba's cache holds machine code of kernel `name` ("rnea", "regressor") for this
    source; None where that cannot be told (numba missing, a numba without this cache layout)."""
    if not compiled_kernels_available():
        return None
    try:
        import os

        cache = getattr(_COMPILED[0], name)._cache
        return os.path.exists(cache._cache_file._index_path)
    except AttributeError:
        return None


def _announce_compile(name: str) -> None:
    """One stderr line before numba compiles a kernel for lack of cached machine code."""
    if name in _WARNED:
        return
    _WARNED.add(name)
    if kernel_cache_is_warm(name) is False:
        import sys

        print(f"exo-opt: compiling the {name} kernel once for this installation (~5-10 s; later runs "
              "load it from numba's cache; `python -m exo_opt.rnea` does this at install time)",
              file=sys.stderr, flush=True)


def _kernel_module(kernel: str, name: str = "rnea"):
    """The compiled kernel module to use, or None for numpy."""
    if kernel not in ("auto", "numba", "numpy"):
        raise ExoOptError(f"inverse dynamics kernel {kernel!r}: use 'auto', 'numba' or 'numpy'")
    if kernel == "numpy":
        return None
    if not compiled_kernels_available():
        if kernel == "numba":
            raise ExoOptError("kernel 'numba' needs numba: pip install numba")
        return None
    _announce_compile(name)
    return _COMPILED[0]


def _c_order(*arrays):
    """The arrays as C-ordered int64 / float64: one machine-code signature per kernel, the one
    `compile_kernels` puts in the cache (numba specialises on dtype and memory layout)."""
    return tuple(np.ascontiguousarray(x, dtype=np.int64 if np.asarray(x).dtype.kind in "iu" else float)
                 for x in arrays)


def compile_kernels() -> dict:
    """Fill numba's cache with every compiled kernel (a two-joint chain, 3 samples; the sizing's
    skyline sweep on 3 points); seconds per kernel.

    `python -m exo_opt.rnea` runs it (the README's install step), so no command waits for a compile.
    """
    import time

    if not compiled_kernels_available():
        raise ExoOptError("the compiled kernels need numba: pip install numba")
    mod = _COMPILED[0]
    kind, parent, vi = np.array([REVOLUTE, PRISMATIC]), np.array([-1, 0]), np.array([0, 1])
    E, r = np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3))
    mass, h, inertia, g = np.ones(2), np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), np.array([0, 0, -9.81])
    q = v = a = np.zeros((3, 2))  # C-ordered float64, as rnea() passes them
    out = {}
    t0 = time.perf_counter()
    mod.rnea(*_c_order(kind, parent, vi, E, r, mass, h, inertia, g), q, v, a, np.empty((3, 2)))
    out["rnea"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.regressor(*_c_order(kind, parent, vi, E, r, g), q, v, a, np.zeros((3, 2, 2, 10)))
    out["regressor"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.skyline(np.zeros(3), np.zeros(3), np.empty(3, dtype=np.bool_))
    out["skyline"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.point_jacobians(np.zeros((3, 1, 3)), np.zeros((2, 3, 3)), np.zeros((2, 3, 3, 3)), np.ones(2, dtype=np.bool_),
                        np.ones((2, 1), dtype=np.bool_), vi, np.zeros((3, 1, 3, 2)))
    out["point_jacobians"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.joint_torques(np.zeros((3, 2)), np.zeros((2, 3, 2)), np.ones(2), 0, np.empty(3))
    out["joint_torques"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.series_summary(np.zeros((3, 2)), np.zeros((3, 2)), np.arange(3.0), *np.empty((3, 2)))
    out["series_summary"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.requirement_excess(np.zeros(3), np.zeros(3), np.zeros(3), 0.0, 1.0, np.empty(3))
    out["requirement_excess"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.ruckig_states(np.zeros((2, 8)), np.zeros((5, 2, 8)), np.zeros(3), *np.empty((3, 3, 2)))
    out["ruckig_states"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.envelope_hull(np.zeros(3), np.arange(3.0), np.empty(3, dtype=np.bool_))
    out["envelope_hull"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    x = np.zeros(3)
    mod.next_block(x, x, x, x, x, 0.0, 0.0, 0.0, 0.0, 0, 2, np.empty(3, dtype=np.int64))
    out["next_block"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.first_feasible(*[x] * 13, x, x, np.zeros((1, 3)), 0.0, 0.0, x, x, x, *[0.0] * 9, np.empty(3, dtype=np.bool_))
    out["first_feasible"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.rnea_sets(*_c_order(kind, parent, vi, E[None], r[None], np.zeros(1, dtype=np.int64), mass[None], h[None],
                            inertia[None], g), q, v, a, np.empty((1, 3, 2)))
    out["rnea_sets"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    one = np.ones(1)
    mod.anchor_torques(*_c_order(kind, parent, vi, E, r, r, one, np.zeros(1, dtype=np.int64), np.zeros((1, 3, 2)),
                                 np.zeros((1, 3, 2, 3)), np.zeros((1, 3, 2, 3, 3)), E, r, mass, h, inertia, g), q, v, a,
                       np.empty((2, 3, 2)))
    out["anchor_torques"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.weighted_summaries(np.ones((2, 1)), np.zeros((1, 6)), np.zeros((3, 2)), np.arange(3.0), np.empty((2, 3, 2)))
    out["weighted_summaries"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    mod.weighted_rows(np.ones((2, 1)), np.zeros((1, 6)), np.empty((2, 6)))
    out["weighted_rows"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    nodes = np.zeros(1, dtype=np.int64)
    mod.subject_parameters(nodes, nodes, np.zeros(1, dtype=np.bool_), np.zeros((1, 6, 6)), np.zeros((1, 3, 4)),
                           E[:1], r[:1], r[:1], E[:1], E[:1], r[:1], r[:1], np.zeros((1, 3, 4)), parent[:1],
                           np.empty((3, 3, 1)), np.empty((3, 3, 1, 3)), np.empty((3, 3, 1, 3, 3)), np.empty((1, 3, 3)),
                           np.empty((2, 1, 3)))
    out["subject_parameters"] = time.perf_counter() - t0
    return out


def rnea(tree: ReducedTree, params: TreeParameters, q, v, a, kernel: str = "auto") -> np.ndarray:
    """Generalized forces (N, nv) at samples (q, v, a) (each (N, nv), float, C order) on the tree."""
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    compiled = _kernel_module(kernel)
    vi = tree.velocity_index
    tau = np.empty_like(a)
    if compiled is not None:
        compiled.rnea(*_c_order(tree.kind, tree.parent, vi, params.rotation, params.offset, params.mass,
                                params.first_moment, params.inertia, params.gravity), q, v, a, tau)
    else:
        spatial = _spatial_matrices(params)
        qT, vT, aT = (np.ascontiguousarray(x[:, vi].T) for x in (q, v, a))  # node-major rows
        tauT = np.empty_like(qT)
        for start in range(0, q.shape[0], _CHUNK):
            s = slice(start, start + _CHUNK)
            tauT[:, s] = _rnea_numpy(tree, params, qT[:, s], vT[:, s], aT[:, s], spatial)
        tau[:, vi] = tauT.T
    tau += params.damping * v + params.reflected_inertia * a
    return tau


def rnea_sets(tree: ReducedTree, rotation, offset, group, mass, first_moment, inertia, gravity, q, v, a,
              kernel: str = "auto") -> np.ndarray:
    """Generalized forces (S, N, nv) of S parameter sets along one trajectory (q, v, a, each (N, nv)), without
    damping and reflected inertia (add them for a whole set; without them the forces are linear in the set's
    node parameters). Set s: node parameters mass[s] (n,), first_moment[s] (n, 3), inertia[s] (n, 3, 3) on
    the geometry rotation[group[s]] (n, 3, 3), offset[group[s]] (n, 3) (TreeParameters' layout); sets sorted
    by group. Compiled: the kinematics once per geometry, the force recursion once per set (`rnea`'s numbers)."""
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    group = np.ascontiguousarray(group, dtype=np.int64)
    if np.any(np.diff(group) < 0):
        raise ValueError("rnea_sets: sets must be sorted by group")
    compiled = _kernel_module(kernel)
    out = np.empty((len(group), *a.shape))
    if compiled is not None:
        compiled.rnea_sets(*_c_order(tree.kind, tree.parent, tree.velocity_index, rotation, offset, group, mass,
                                     first_moment, inertia, gravity), q, v, a, out)
        return out
    zero = np.zeros(tree.num_velocities)
    for s, g in enumerate(group):
        params = TreeParameters(rotation[g], offset[g], mass[s], first_moment[s], inertia[s], gravity, zero, zero)
        out[s] = rnea(tree, params, q, v, a, kernel="numpy")
    return out


def node_regressor(tree: ReducedTree, params: TreeParameters, q, v, a, kernel: str = "auto") -> np.ndarray:
    """Y (N, nv, n, 10): torque per unit of each node's inertial parameter, so that

    rnea(...) = sum over nodes i, parameters c of Y[:, :, i, c] * pi[i, c] + damping v + reflected a,
    with pi[i] = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] of node i (node frame, origin).
    Only the rotation, offset and gravity of `params` are used.
    """
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    compiled = _kernel_module(kernel, "regressor")
    vi, n = tree.velocity_index, len(tree.joints)
    Y = np.zeros((q.shape[0], tree.num_velocities, n, 10))
    if compiled is not None:
        compiled.regressor(*_c_order(tree.kind, tree.parent, vi, params.rotation, params.offset, params.gravity),
                           q, v, a, Y)
        return Y
    X = _spatial_matrices(params)[0]
    qT, vT, aT = (np.ascontiguousarray(x[:, vi].T) for x in (q, v, a))  # node-major rows
    for start in range(0, q.shape[0], _CHUNK):
        s = slice(start, start + _CHUNK)
        Y[s][:, vi] = regressor_numpy(tree, params, qT[:, s], vT[:, s], aT[:, s], X).transpose(3, 0, 1, 2)
    return Y


# ---------------------------------------------------------------- numpy kernel (samples innermost)

_CHUNK = 1024  # samples per numpy pass: bounded temporaries, cache-sized (512-2048 measured alike)


def skew(x) -> np.ndarray:
    """[x]x (..., 3, 3) of vectors x (..., 3)."""
    x = np.asarray(x, dtype=float)
    S = np.zeros(x.shape + (3,))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -x[..., 2], x[..., 1], -x[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = x[..., 2], -x[..., 1], x[..., 0]
    return S


def _spatial_matrices(p):
    """Per node: X (6, 6) taking [w; u] of the parent node to F' coordinates, and the spatial inertia (6, 6)."""
    n = len(p.mass)
    X, Ispatial = np.zeros((n, 6, 6)), np.zeros((n, 6, 6))
    S = skew(p.first_moment)
    X[:, :3, :3] = X[:, 3:, 3:] = p.rotation
    X[:, 3:, :3] = -p.rotation @ skew(p.offset)  # u' = E (u + w x r) = E u - E [r] w
    Ispatial[:, :3, :3], Ispatial[:, :3, 3:], Ispatial[:, 3:, :3] = p.inertia, S, -S
    Ispatial[:, 3:, 3:] = p.mass[:, None, None] * np.eye(3)
    return X, Ispatial


def _add_cross(out, a, b):
    """out += a x b over axis -2 of (..., 3, N) arrays, in place (no stacked temporaries)."""
    a0, a1, a2 = a[..., 0, :], a[..., 1, :], a[..., 2, :]
    b0, b1, b2 = b[..., 0, :], b[..., 1, :], b[..., 2, :]
    out[..., 0, :] += a1 * b2 - a2 * b1
    out[..., 1, :] += a2 * b0 - a0 * b2
    out[..., 2, :] += a0 * b1 - a1 * b0


def _rotate_z(x, y, c, s):
    """(x, y) <- Rz(q)^T (x, y) in place: coordinates in the frame turned by q about z."""
    x0 = x.copy()
    x *= c
    x += s * y
    y *= c
    y -= s * x0


def _rnea_numpy(tree, p, q, qd, qdd, spatial):
    """tau (n, N) of the tree's joints (node order) for q, qd, qdd given as (n, N) arrays.

    spatial: _spatial_matrices(p), made once per call.
    """
    X, Ispatial = spatial
    motion, cq, sq = _forward_numpy(tree, p, q, qd, qdd, X)
    n = len(tree.joints)
    force = _body_force(Ispatial, motion)  # all nodes at once
    tau = np.empty(q.shape)
    for i in range(n - 1, -1, -1):
        tau[i] = force[i, 2] if tree.kind[i] == REVOLUTE else force[i, 5]
        if tree.parent[i] >= 0:
            force[tree.parent[i]] += _transmit_numpy(tree.kind[i], X[i], force[i], cq[i], sq[i], q[i])
    return tau


def _forward_numpy(tree, p, q, qd, qdd, X):
    """Motion of every node (n, 2, 6, N): velocity [w; u] and spatial acceleration [dw; du], node
    coordinates; and cos q, sin q. X: the nodes' constant motion transforms (_spatial_matrices)."""
    n, N = q.shape
    cq, sq = np.cos(q), np.sin(q)
    motion = np.empty((n, 2, 6, N))
    world = np.zeros((2, 6, N))
    world[1, 3:] = -p.gravity[:, None]  # gravity as an upward acceleration of the base
    for i in range(n):
        m = motion[i]
        np.matmul(X[i], world if tree.parent[i] < 0 else motion[tree.parent[i]], out=m)
        vel, acc = m[0], m[1]
        if tree.kind[i] == REVOLUTE:
            xy = m.reshape(2, 2, 3, N)  # [vel, acc] x [angular, linear] x xyz
            _rotate_z(xy[:, :, 0], xy[:, :, 1], cq[i], sq[i])
            vel[2] += qd[i]
            # + S qdd + v x (S qd): qd [w_y, -w_x, 0, u_y, -u_x, 0]
            acc[0::3] += vel[1::3] * qd[i]
            acc[1::3] -= vel[0::3] * qd[i]
            acc[2] += qdd[i]
        else:
            # B = F' + q e_z: u += w x (q e_z) (velocity and acceleration), then + S qd, + S qdd + v x S qd
            m[:, 3] += m[:, 1] * q[i]
            m[:, 4] -= m[:, 0] * q[i]
            vel[5] += qd[i]
            acc[3] += vel[1] * qd[i]
            acc[4] -= vel[0] * qd[i]
            acc[5] += qdd[i]
    return motion, cq, sq


def _body_force(Ispatial, motion):
    """I a + v x* (I v) (..., 6, N) of spatial inertias (..., 6, 6) moving with motion (..., 2, 6, N) = [v, a]."""
    h = np.matmul(Ispatial[..., None, :, :], motion)
    Iv, Ia = h[..., 0, :, :], h[..., 1, :, :]
    w, u = motion[..., 0, :3, :], motion[..., 0, 3:, :]
    # + v x* h = [w x n + u x f; w x f] with h = [n; f] = I v
    _add_cross(Ia[..., :3, :], w, Iv[..., :3, :])
    _add_cross(Ia[..., :3, :], u, Iv[..., 3:, :])
    _add_cross(Ia[..., 3:, :], w, Iv[..., 3:, :])
    return Ia


def _transmit_numpy(kind, X, f, c, s, q):
    """A node's spatial force f (..., 6, N) as seen by its parent (parent coordinates, about its origin)."""
    f = f.copy()
    if kind == REVOLUTE:  # Rz(q) back to F': the inverse rotation
        _rotate_z(f[..., 0::3, :], f[..., 1::3, :], c, -s)
    else:  # moment about the F' origin: n + (q e_z) x f
        f[..., 0, :] -= q * f[..., 4, :]
        f[..., 1, :] += q * f[..., 3, :]
    return np.matmul(X.T, f)  # force transform: the transpose of the motion transform


def regressor_numpy(tree, p, q, qd, qdd, X) -> np.ndarray:
    """Y (n_joints, n_nodes, 10, N): joint torque (node order) per unit of each node's inertial parameter."""
    n, N = q.shape
    motion, cq, sq = _forward_numpy(tree, p, q, qd, qdd, X)
    Y = np.zeros((n, n, 10, N))
    for i in range(n):
        f = _body_force(_UNIT_INERTIAS, motion[i])  # (10, 6, N)
        j = i
        while True:
            Y[j, i] = f[:, 2] if tree.kind[j] == REVOLUTE else f[:, 5]
            if tree.parent[j] < 0:
                break
            f = _transmit_numpy(tree.kind[j], X[j], f, cq[j], sq[j], q[j])
            j = tree.parent[j]
    return Y


def _unit_inertias():
    """Spatial inertia matrices (6, 6) of the 10 unit parameters [m, h_xyz, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]."""
    units = []
    for c in range(10):
        M = np.zeros((6, 6))
        if c == 0:
            M[3:, 3:] = np.eye(3)
        elif c <= 3:
            S = skew(np.eye(3)[c - 1])
            M[:3, 3:], M[3:, :3] = S, -S
        elif c <= 6:
            M[c - 4, c - 4] = 1.0
        else:
            a, b = ((0, 1), (0, 2), (1, 2))[c - 7]
            M[a, b] = M[b, a] = 1.0
        units.append(M)
    return np.array(units)


_UNIT_INERTIAS = _unit_inertias()


def compile_bytecode() -> tuple[bool, float]:
    """Byte-compile the exo_opt package (its .pyc files, as a non-editable `pip install` does): a process that
    imports it then reads the bytecode instead of compiling each module's source again (~0.5 s CPU for the whole
    package; every process of `exo-opt study all` imports most of it), also where Python does not write .pyc files
    itself (PYTHONDONTWRITEBYTECODE, a read-only checkout at run time). (all compiled, seconds)."""
    import compileall
    import time
    from pathlib import Path

    t0 = time.perf_counter()
    ok = compileall.compile_dir(str(Path(__file__).resolve().parent), quiet=1)
    return bool(ok), time.perf_counter() - t0


if __name__ == "__main__":  # python -m exo_opt.rnea: compile the kernels into numba's cache (install step)
    for _name, _seconds in compile_kernels().items():
        print(f"{_name}: {_seconds:.2f} s (cached: {kernel_cache_is_warm(_name)})")
    _ok, _seconds = compile_bytecode()
    print(f"bytecode: {_seconds:.2f} s ({'every module compiled' if _ok else 'some modules could not be compiled'})")
