"""Joint torques as a linear function of the drive masses: one inverse-dynamics pass per site.

Inverse dynamics is exactly linear in the inertial parameters of each body. A drive of mass m
at actuator site k is the design's drive body scaled to mass m (same CoM, unit inertia: a model
body that is the drive keeps its shape; a drive body the design adds is a point mass), so for
fixed (q, v, a)

    tau(t) = tau_base(t) + sum_k m_k * U_k(t)

with tau_base the design without drives and U_k the torque of a unit-mass drive at site k. A
candidate drive then costs a multiply-add, not a fresh inverse-dynamics pass. Its rotor inertia
reflected through the gear, J N^2 qddot, is added on its own joint by the selection
(exo_opt.actuators.select).

The samples a basis holds are the motion's output samples AND the dense internal grid its timing
law was verified on (exo_opt.motion.limits: every smooth piece from inside at both ends and
inside, DENSE_POINTS over the motion), merged in time order (`sizing_trajectory`). Sizing thus
sees the peaks the law's verification sees, whatever --samples is (issue 26 item 3: 4 output
samples of a 2 s cosine put its peak speed at 1.178 instead of 1.571 rad/s). Where a law's
acceleration jumps between pieces (toppra), both one-sided states are kept, 1 ulp apart in time,
so the trapezoidal RMS gives the jump no weight and the peak sees both sides.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..dynamics import inverse_dynamics
from ..motion.profiles import Trajectory


@dataclass(frozen=True)
class Site:
    """One actuated joint and the body that carries its drive (from a design's [[actuators]])."""

    label: str  # the actuator's short name, e.g. "z4"
    joint: str
    joint_index: int  # velocity index in the plant
    body: str  # the drive body
    default_mass_kg: float  # the design's drive mass (fed back where a catalog drive's mass is unknown)
    depth: int  # moving joints from the world to this one (1 = proximal); sizing goes deepest first


def sites_of(design) -> tuple[Site, ...]:
    """The actuator sites of a design (exo_opt.design.Design), in its [[actuators]] order."""
    plant = design.plant()
    depth = joint_depths(plant)
    return tuple(Site(a.label, a.joint, plant.joint_index(a.joint), a.drive_body, a.mass_kg, depth[a.joint])
                 for a in design.actuators)


def joint_depths(plant) -> dict[str, int]:
    """Moving joints on the path from the world to each moving joint, itself included."""
    from pydrake.multibody.tree import JointIndex

    mbp = plant.plant
    inboard = {}  # child body index -> joint
    for i in range(mbp.num_joints()):
        j = mbp.get_joint(JointIndex(i))
        inboard[j.child_body().index()] = j
    out = {}
    for name in plant.joint_names:
        j, d = mbp.GetJointByName(name), 0
        while j is not None:
            d += j.num_velocities() > 0
            j = inboard.get(j.parent_body().index())
        out[name] = d
    return out


def distal_to_proximal(sites) -> tuple[Site, ...]:
    """Sites ordered deepest first (the seed's wrist-first order for a serial arm)."""
    order = sorted(range(len(sites)), key=lambda i: (-sites[i].depth, -i))
    return tuple(sites[i] for i in order)


@dataclass(frozen=True)
class TorqueBasis:
    """tau = base + sum_k m_k U[k] along one motion of a design."""

    motion: str
    traj: Trajectory
    base: np.ndarray  # (N, n) N·m, all drive masses zero
    unit: dict  # site label -> (N, n) N·m per kg
    sites: tuple[Site, ...] = ()
    design: str = ""
    timing: object = None  # the exo_opt.motion.timing.Timing that timed `traj` (None: not recorded)
    passive: tuple[tuple[str, int], ...] = ()  # (joint, velocity index) of every moving joint without an actuator
    passive_tolerance_Nm: float = float("inf")  # the design's tolerance on a passive joint's torque

    def check_passive(self, masses: dict) -> None:
        """Refuse, as `exo-opt torques` does (pipeline.check_passive), a passive joint that would need torque with
        the drive masses in place."""
        from ..errors import ExoOptError

        if not self.passive:
            return
        tau = self.torques(masses)
        for joint, k in self.passive:
            peak = float(np.max(np.abs(tau[:, k])))
            if peak > self.passive_tolerance_Nm:
                i = int(np.argmax(np.abs(tau[:, k])))
                raise ExoOptError(f"motion {self.motion}: passive joint {joint} would need {peak:.4g} N·m (at t = "
                                  f"{self.traj.t[i]:.3g} s) but has no actuator (tolerance {self.passive_tolerance_Nm:g}"
                                  f" N·m); add an [[actuators]] entry for {joint!r} or change the motion")

    def torques(self, masses: dict) -> np.ndarray:
        """(N, n) joint torques with drive masses (kg, by site label) at the sites; missing sites weigh 0."""
        tau = self.base.copy()
        for k, m in masses.items():
            if m:
                tau += m * self.unit[k]
        return tau


def sizing_trajectory(path, traj: Trajectory, points: int | None = None) -> Trajectory:
    """The output samples `traj` of a TimedPath merged with its dense verification grid (module docstring).

    A grid state at the time of an output sample with the same state is dropped; states at equal times
    that differ (the two sides of an acceleration jump) are kept, each later one 1 ulp after the one before.
    """
    from ..motion.limits import DENSE_POINTS, internal_times

    tg, piece = internal_times(path, DENSE_POINTS if points is None else points)
    qg, vg, ag = path.state(tg, piece)
    tv, pv = _vertices(tg, piece, (np.abs(vg), np.abs(ag)))
    if len(tv):  # the interior maxima of |q̇| and |q̈| between grid states: peak speed to O(h⁴), not O(h²)
        qv, vv, av = path.state(tv, pv)
        tg, qg, vg, ag = np.r_[tg, tv], np.vstack([qg, qv]), np.vstack([vg, vv]), np.vstack([ag, av])
    t = np.concatenate([traj.t, tg])
    q, v, a = (np.concatenate([x, y]) for x, y in ((traj.q, qg), (traj.v, vg), (traj.a, ag)))
    order = np.lexsort((np.r_[np.zeros(len(traj.t)), np.ones(len(tg))], t))  # output samples first at a tie
    t, q, v, a = t[order], q[order], v[order], a[order]
    state = np.hstack([q, v, a])
    scale = max(1.0, float(np.max(np.abs(state))))
    same = np.r_[False, (t[1:] == t[:-1]) & np.all(np.abs(state[1:] - state[:-1]) <= 1e-12 * scale, axis=1)]
    keep = ~same
    t, q, v, a = t[keep].copy(), q[keep], v[keep], a[keep]
    for i in range(1, len(t)):  # in order, so a nudge that reaches the next time is nudged past it too
        if t[i] <= t[i - 1]:
            t[i] = np.nextafter(t[i - 1], np.inf)
    return Trajectory(t, q, v, a)


def _vertices(t, piece, quantities) -> tuple[np.ndarray, np.ndarray]:
    """(t, piece) of the vertex of the parabola through every local maximum of a quantity (G, n) and its two
    neighbours inside one piece (as exo_opt.motion.limits refines near-binding quantities)."""
    t0, t1, t2 = t[:-2], t[1:-1], t[2:]
    same = (piece[:-2] == piece[1:-1]) & (piece[1:-1] == piece[2:]) & (t0 < t1) & (t1 < t2)
    out_t, out_p = [], []
    for r in quantities:
        r0, r1, r2 = r[:-2], r[1:-1], r[2:]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            d1 = (r1 - r0) / (t1 - t0)[:, None]
            d2 = (r2 - r1) / (t2 - t1)[:, None]
            curv = (d2 - d1) / (t2 - t0)[:, None]
            vertex = 0.5 * (t0 + t1)[:, None] - d1 / (2.0 * curv)
        ok = (same[:, None] & (r1 >= r0) & (r1 >= r2) & (r1 > 0) & np.isfinite(vertex) & (curv < 0)
              & (vertex > t0[:, None]) & (vertex < t2[:, None]))
        rows, _ = np.nonzero(ok)
        out_t.append(vertex[ok])
        out_p.append(piece[1:-1][rows])
    return np.concatenate(out_t), np.concatenate(out_p).astype(piece.dtype)


def torque_basis(design, motion, samples: int = 401, timing=None, traj: Trajectory | None = None,
                 context=None, path=None, timed_motion=None) -> TorqueBasis:
    """Base and unit-mass torques along a motion of `design`: 1 + (number of sites) inverse-dynamics passes.

    context: a Context of the design's plant holding other parameters (a subject's size, a
    payload) to size for; a copy is used (default: the model's defaults). The Timing used (given,
    the motion's own, or the cosine law; its speed cap the design's where it gives none) is recorded in
    the basis; with `traj` given, `timing` only labels it, and `path` (its TimedPath, if given) adds the
    dense grid (`sizing_trajectory`); without `traj` the law's own output and grid are used: `timed_motion`, the
    TimedMotion of exo_opt.pipeline.timed(design, motion, timing, samples) on a default Context where the caller
    has it already (a time-optimal law's solve is seconds), else timed here.
    """
    from ..motion.timing import Timing
    from ..pipeline import design_inverse_dynamics, set_drive_masses, spring_torque_term, timed

    sites = sites_of(design)
    model = design.plant()
    plant = model.plant
    context = model.new_context() if context is None else context.Clone()
    if traj is None:
        tm = timed_motion or timed(design, motion, timing, samples, context=context, torques=False)
        traj = sizing_trajectory(tm.path, tm.trajectory)
        timing = timing or motion.timing or Timing()
        if timing.max_velocity is None and design.max_velocity_rad_s is not None:  # record the cap that applied
            timing = replace(timing, max_velocity=float(design.max_velocity_rad_s))
    elif path is not None:
        traj = sizing_trajectory(path, traj)
    set_drive_masses(design, plant, context, {s.label: 0.0 for s in sites})
    springs = spring_torque_term(design, model, context, traj.q)  # the same in every pass: masses move no frame
    base = design_inverse_dynamics(design, model, context, traj.q, traj.v, traj.a,
                                   spring_term=springs)  # parallel springs' torques out
    unit = {}
    for s in sites:
        set_drive_masses(design, plant, context, {s.label: 1.0})
        unit[s.label] = design_inverse_dynamics(design, model, context, traj.q, traj.v, traj.a,
                                                spring_term=springs) - base
        set_drive_masses(design, plant, context, {s.label: 0.0})
    actuated = {a.joint for a in design.actuators}
    passive = tuple((j, model.joint_index(j)) for j in model.joint_names if j not in actuated)
    return TorqueBasis(motion.name, traj, base, unit, sites, design.name, timing, passive,
                       float(design.passive_tolerance_Nm))


def torques_with_drives(design, motion, masses: dict, samples: int = 401) -> np.ndarray:
    """Reference: a full inverse-dynamics pass with the drive masses set in the Context (test oracle), at the
    samples a torque basis holds (`sizing_samples`)."""
    from ..pipeline import set_drive_masses

    model = design.plant()
    context = model.new_context()
    set_drive_masses(design, model.plant, context, {s.label: masses.get(s.label, 0.0) for s in sites_of(design)})
    traj = sizing_samples(design, motion, samples)
    return inverse_dynamics(model.plant, context, traj.q, traj.v, traj.a)


def sizing_samples(design, motion, samples: int = 401, timing=None) -> Trajectory:
    """The samples sizing checks a motion at: its output samples and its law's dense grid (`sizing_trajectory`)."""
    from ..pipeline import timed

    tm = timed(design, motion, timing, samples, torques=False)
    return sizing_trajectory(tm.path, tm.trajectory)
