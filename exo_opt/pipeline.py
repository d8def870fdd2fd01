"""The design pipeline: a design's motion, timed, through inverse dynamics to joint torques.

Plain functions over a `Design` (exo_opt.design) and its cached plant; every parameter that
changes per call (drive masses, payload mass, part overrides, a subject's size) is set in a
Context, never by re-parsing. Used by `exo-opt torques`, `size`, `sweep` and `design check`
for any design file, the built-in seed devices included.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .design import Design, MotionSpec
from .dynamics import TorqueSeries, gravity_torques, inverse_dynamics, inverse_dynamics_parameters_kept
from .errors import ExoOptError
from .model import (MAX_BODY_MASS_KG, MAX_COM_OFFSET_M, Plant, body_names, check_spatial_inertia, point_mass,
                    rigid_body_problem)
from .motion.profiles import MAX_SAMPLES, MIN_SAMPLES, Trajectory, check_samples  # noqa: F401 (re-exported)
from .motion import laws
from .motion.timing import TimedMotion, Timing, timed_motion

if TYPE_CHECKING:
    from .motion.envelope import DriveEnvelope


@dataclass(frozen=True)
class MotionSetup:
    """What a timed motion needs: the plant, its Context and the end poses (full joint vectors, SI)."""

    plant: Plant
    context: object
    q_start: np.ndarray
    q_end: np.ndarray


def endpoints(plant: Plant, motion: MotionSpec) -> tuple[np.ndarray, np.ndarray]:
    """Start and end joint vectors: the joints the motion names, the others at their default positions.

    Both poses are checked against the model's joint limits here, the one place every command (torques,
    size, sweep, animate, design check) takes them from; the message is in the design's units.
    """
    q0, q1 = plant.default_q.copy(), plant.default_q.copy()
    for side, q in (("start", q0), ("end", q1)):
        named = getattr(motion, side)
        for joint, x in named.items():
            if joint not in plant.joint_names:
                raise ExoOptError(f"motion {motion.name}: joint {joint!r} is not in this model; joints: "
                                  f"{', '.join(plant.joint_names)}")
            q[plant.joint_index(joint)] = x
        if ((q >= plant.lower - 1e-9) & (q <= plant.upper + 1e-9)).all():  # the loop below, at once
            continue
        for k, joint in enumerate(plant.joint_names):
            if plant.lower[k] - 1e-9 <= q[k] <= plant.upper[k] + 1e-9:
                continue
            scale, unit = (1e3, "mm") if plant.joint_kinds[k] == "prismatic" else (180.0 / np.pi, "deg")
            why = f"{side}_{unit}" if joint in named else "its default position: the motion does not name it"
            raise ExoOptError(f"motion {motion.name}: the {side} pose puts {joint} at {q[k] * scale:.4g} {unit} ({why}), "
                              f"outside its limits [{plant.lower[k] * scale:.4g}, {plant.upper[k] * scale:.4g}] "
                              f"{unit} in the model; give {joint} in {side}_{unit} within them")
    return q0, q1


def via_points(plant: Plant, motion: MotionSpec, q0: np.ndarray) -> np.ndarray | None:
    """The motion's via-points as full joint vectors (k, n), joints a via-point does not name at the start pose's value
    (design.resolve_via made every via-point name every joint the motion moves); None without via-points."""
    if not motion.via:
        return None
    out = np.tile(q0, (len(motion.via), 1))
    for k, point in enumerate(motion.via):
        for joint, x in point.items():
            out[k, plant.joint_index(joint)] = x
    return out


def recording_input(plant: Plant, motion: MotionSpec, q0: np.ndarray):
    """(Recording, the other joints' positions (n,), plant index per recorded joint) of a recorded motion, else None."""
    rec = motion.recording
    if rec is None:
        return None
    missing = [j for j in rec.joints if j not in plant.joint_names]
    if missing:
        raise ExoOptError(f"motion {motion.name}: the recording moves {', '.join(missing)}, which this model lacks")
    return rec, q0, [plant.joint_index(j) for j in rec.joints]


def check_finite_torques(joints, tau: np.ndarray, what: str) -> None:
    """Refuse torques that are not finite numbers (a model Drake cannot evaluate in double precision)."""
    bad = ~np.all(np.isfinite(np.atleast_2d(tau)), axis=0)
    if np.any(bad):
        joint = joints[int(np.argmax(bad))]
        raise ExoOptError(f"{what}: the torque at joint {joint} is not a finite number; check the model file's "
                          "poses, masses and inertias (units: m, kg, kg·m²)")


def linear_joints(plant: Plant) -> tuple[bool, ...]:
    """Per joint: prismatic (positions in m, speeds in m/s, efforts in N) rather than revolute."""
    return tuple(k == "prismatic" for k in plant.joint_kinds)


def velocity_limits(design: Design, plant: Plant, timing: Timing) -> np.ndarray:
    """Per-joint speed cap (rad/s for a revolute joint, m/s for a prismatic one), within the model's own: the
    timing's (--max-vel, every joint in its own unit), else the design's [limits] max_velocity_rad_s (revolute
    joints) and max_velocity_m_s (prismatic joints)."""
    if timing.max_velocity is not None:
        cap = np.full(len(plant.joint_kinds), float(timing.max_velocity))
    else:
        linear_cap = getattr(design, "max_velocity_m_s", None)
        cap = np.array([(linear_cap if lin else design.max_velocity_rad_s) for lin in linear_joints(plant)], dtype=object)
        cap = np.array([np.inf if c is None else float(c) for c in cap], dtype=float)
    return np.minimum(plant.velocity_limits, cap)


def joint_labels(design: Design, plant: Plant) -> tuple[str, ...]:
    """Each joint's actuator label (e.g. z4) where the design gives one, else its name: for messages."""
    label = {a.joint: a.label for a in design.actuators}
    return tuple(label.get(j, j) for j in plant.joint_names)


def apply_drives(design: Design, plant: Plant, context, drives: Mapping) -> DriveEnvelope:
    """Put drives on their joints in `context` and return their envelope (exo_opt.motion.envelope).

    drives: {actuator label or joint name: Drive or JointDrive}. Each drive's rotor inertia and
    reduction go on the joint's Drake JointActuator (the plant then carries J·N²); its mass, where
    the catalog gives it, replaces the design's drive mass at the actuator's site.
    """
    from .motion.envelope import JointDrive, drive_envelope, joint_drive

    per_joint = {}
    for key, drive in drives.items():
        joint = design.labels.get(key, key)
        if joint not in plant.joint_names:
            raise ExoOptError(f"drive for {key!r}: not a joint of {design.name}; joints: {', '.join(plant.joint_names)}")
        if joint in per_joint:
            raise ExoOptError(f"two drives for joint {joint}; give each joint once")
        per_joint[joint] = drive if isinstance(drive, JointDrive) else joint_drive(drive)
    masses = {}
    for joint, d in per_joint.items():
        plant.set_rotor_inertia(context, joint, d.rotor_inertia, d.gear_ratio)
        if d.mass_kg is not None:
            if joint not in {a.joint for a in design.actuators}:
                raise ExoOptError(f"drive for {joint}: the design has no [[actuators]] entry there to carry its mass")
            masses[joint] = d.mass_kg
    if masses:
        set_drive_masses(design, plant.plant, context, masses)
    return drive_envelope(plant.joint_names, per_joint)


def check_duration(timing: Timing, motion: MotionSpec, duration_s: float | None) -> float | None:
    """The motion time the timing law is given (None for the laws that find the shortest): a duration for those
    is refused, and so is none for the laws that take one (exo_opt.motion.laws)."""
    if not laws.takes_duration(timing.kind) and duration_s is not None:
        raise ExoOptError(f"--duration applies to the {laws.duration_text()} timings; {timing.kind} finds the "
                          "shortest duration itself")
    T = motion.duration_s if duration_s is None else duration_s
    if T is None and laws.takes_duration(timing.kind):
        raise ExoOptError(f"motion {motion.name} has no duration_s; give --duration S or a duration_s in the design")
    return T


def timed(design: Design, motion: MotionSpec, timing: Timing | None = None, samples: int = 201,
          duration_s: float | None = None, exo: bool = True, context=None, drives: Mapping | None = None,
          torques: bool = True) -> TimedMotion:
    """The timed, verified motion (exo_opt.motion.timing.TimedMotion): `timing` overrides the motion's own
    (default the cosine law); `drives` ({label or joint: Drive}) are put in `context` and their
    envelopes become timing limits. Refused when any limit cannot be kept (exo_opt.motion.limits).
    torques=False skips the output samples' torques where no limit needs them.
    """
    plant = design.plant(exo)
    samples = check_samples(samples)
    timing = timing or motion.timing or Timing()
    if laws.law(timing.kind).recorded and duration_s is not None:
        raise ExoOptError(f"--duration does not apply to the recorded motion {motion.name}: its duration is the "
                          "recording's (crop it with time_range_s; retime = true slows it to meet the limits)")
    T = check_duration(timing, motion, duration_s)
    q0, q1 = endpoints(plant, motion)
    context = context if context is not None else plant.new_context()
    envelope = None
    if drives:
        if not exo:
            raise ExoOptError("drives apply to the model with the exoskeleton, not --no-exo")
        envelope = apply_drives(design, plant, context, drives)
    vcap = velocity_limits(design, plant, timing)
    via, via_times, recording = via_points(plant, motion, q0), motion.via_time_s, recording_input(plant, motion, q0)
    if recording is not None and not laws.law(timing.kind).recorded:
        # another law times the recording's path shape: through points at equal arc length (motion.recorded)
        from .motion.recorded import path_points

        why = laws.law(timing.kind).via
        if why is not None:
            raise ExoOptError(f"motion {motion.name}: timing {timing.kind} cannot time a recorded path shape (it goes "
                              f"through many points): {why}")
        points, times = path_points(*recording)
        q0, q1, via, recording = points[0], points[-1], points[1:-1], None
        via_times = None
        if laws.takes_duration(timing.kind):  # at the recording's own times, scaled to the duration asked
            via_times = tuple(times[1:-1] * (T / times[-1]))

    # the Context's parameters stay as they are until timed_motion returns: its inverse-dynamics calls (toppra: the
    # path coefficients, the verification, the output samples) read the reduced tree's parameters once
    kept = inverse_dynamics_parameters_kept(plant.plant, context)

    def inv_dyn(q, v, a):
        return design_inverse_dynamics(design, plant, context, q, v, a, kept)

    try:
        tm = timed_motion(q0, q1, timing, T, samples, inv_dyn, joint_labels(design, plant), None, vcap,
                          plant.lower, plant.upper, envelope, torques=torques, plant=plant.plant, context=context,
                          via=via, via_times=via_times, recording=recording, linear=linear_joints(plant))
    except ExoOptError as exc:
        raise ExoOptError(f"motion {motion.name}: {exc}") from None
    if design.springs:  # every spring's deflection and load limits at every sample
        from .springs.parallel import check_limits

        check_limits(design.springs, plant, context, tm.trajectory.q, f"motion {motion.name}")
    return tm


def design_inverse_dynamics(design: Design, plant: Plant, context, q, v, a, inverse=None,
                            spring_term=None) -> np.ndarray:
    """The joint torques the drives supply (N, nv): inverse dynamics minus the design's parallel springs' torques.

    The one place spring torques enter the torque path (timing limits, `torques`, the sizing bases, sweeps,
    the sizing loop's verification): tau_drive = tau_ID(q, v, a) + dV_s/dq (exo_opt.springs.parallel).
    spring_term: `spring_torque_term` at these q on a Context of the same geometry, where the caller has it (a
    spring's torque depends on the poses and the frames only, not on masses or rotor inertias: the torque
    basis's passes and the verification's rotor Context differ in those only).
    """
    tau = inverse_dynamics(plant.plant, context, q, v, a) if inverse is None else inverse(q, v, a)
    return tau - (spring_torque_term(design, plant, context, q) if spring_term is None else spring_term)


def spring_torque_term(design: Design, plant: Plant, context, q) -> np.ndarray | float:
    """The generalized forces (N, nv) the design's parallel springs apply at poses q, 0.0 without springs: what
    every torque path subtracts from the inverse dynamics (here, and the sweeps' batched paths)."""
    if not design.springs or plant.plant is not design.plant().plant:  # springs act on the exo model only
        return 0.0
    from .springs.parallel import spring_torques

    return spring_torques(design.springs, plant, context, np.atleast_2d(np.asarray(q, dtype=float)))


def motion_trajectory(design: Design, motion: MotionSpec, timing: Timing | None = None, samples: int = 201,
                      duration_s: float | None = None, exo: bool = True, context=None,
                      drives: Mapping | None = None) -> Trajectory:
    """The timed motion's output samples (rad, s); see `timed` (every limit verified)."""
    return timed(design, motion, timing, samples, duration_s, exo, context, drives, torques=False).trajectory


@dataclass(frozen=True)
class TimedTorques:
    """Torques along a verified timed motion, with the law's checked peaks and the drives' envelope."""

    series: TorqueSeries
    motion: TimedMotion


def timed_torques(design: Design, motion: MotionSpec, timing: Timing | None = None, samples: int = 201,
                  duration_s: float | None = None, exo: bool = True, overrides: Mapping | None = None,
                  drive_masses: Mapping[str, float] | None = None, drives: Mapping | None = None) -> TimedTorques:
    """`torques` plus the verified motion (peaks over the dense check, drive envelope, law facts)."""
    plant = design.plant(exo)
    context = plant.new_context()
    if overrides:
        apply_part_overrides(plant.plant, context, overrides)
    if drive_masses:
        if not exo:
            raise ExoOptError("drive masses apply to the model with the exoskeleton, not --no-exo")
        set_drive_masses(design, plant.plant, context, drive_masses)
    tm = timed(design, motion, timing, samples, duration_s, exo, context, drives)
    for tau in (tm.tau, tm.peaks.torque):  # the output samples and the dense check's peaks
        if tau is not None:
            check_finite_torques(plant.joint_names, tau, f"motion {motion.name}")
    traj = tm.trajectory
    ts = TorqueSeries(plant.joint_names, traj.t, traj.q, traj.v, traj.a, tm.tau, tm.tau * traj.v)
    check_passive(design, ts, f"motion {motion.name}")
    return TimedTorques(ts, tm)


def torques(design: Design, motion: MotionSpec, timing: Timing | None = None, samples: int = 201,
            duration_s: float | None = None, exo: bool = True, overrides: Mapping | None = None,
            drive_masses: Mapping[str, float] | None = None, drives: Mapping | None = None) -> TorqueSeries:
    """Inverse-dynamics joint torques along the timed motion, passive joints checked.

    overrides: {body: {mass_kg, com_m, inertia_kg_m2}} set in the Context (checked); drive_masses:
    {actuator label or joint: kg} replacing the design's drive masses (exo model only); drives:
    {label or joint: Drive} (their masses, rotor inertias and envelopes; see `timed`).
    """
    return timed_torques(design, motion, timing, samples, duration_s, exo, overrides, drive_masses, drives).series


def fastest_motion(design: Design, motion: MotionSpec, drives: Mapping, max_acceleration: float,
                   samples: int = 201, max_velocity: float | None = None, torque_limits=None,
                   overrides: Mapping | None = None) -> TimedTorques:
    """The fastest straight-path motion the drives can perform: toppra under their envelopes (and the
    speed cap, `max_acceleration` rad/s², optional torque limits per joint); duration = .series.t[-1].

    The sizing loop's entry point: drives {label or joint: Drive (exo_opt.actuators.drive) or JointDrive}.
    """
    timing = Timing("toppra", max_velocity, max_acceleration, None,
                    None if torque_limits is None else tuple(torque_limits))
    return timed_torques(design, motion, timing, samples, None, True, overrides, None, drives)


def check_passive(design: Design, ts: TorqueSeries, what: str) -> None:
    """Refuse torque at a joint without an actuator beyond the design's passive tolerance."""
    actuated = {a.joint for a in design.actuators}
    for k, joint in enumerate(ts.joints):
        if joint in actuated:
            continue
        peak = float(np.max(np.abs(ts.tau[:, k])))
        if peak > design.passive_tolerance_Nm:
            i = int(np.argmax(np.abs(ts.tau[:, k])))
            raise ExoOptError(f"{what}: passive joint {joint} would need {peak:.4g} N·m (at t = {ts.t[i]:.3g} s) but "
                              f"has no actuator (tolerance {design.passive_tolerance_Nm:g} N·m); add an [[actuators]] "
                              f"entry for {joint!r} or change the motion")


def static_torques(design: Design, q: np.ndarray, exo: bool = True, context=None) -> np.ndarray:
    """Joint torques (N·m) that hold the design still at each pose q (N, nv): gravity's, minus the parallel
    springs' torques (exo model)."""
    plant = design.plant(exo)
    context = context if context is not None else plant.new_context()
    tau = gravity_torques(plant.plant, context, q) - spring_torque_term(design, plant, context, q)
    check_finite_torques(plant.joint_names, tau, f"design {design.name}: static torques")
    return tau


# ---------------------------------------------------------------- parameters in the Context

def drive_spatial_inertia(plant, body_name: str, mass: float):
    """The drive body's default inertia scaled to `mass` kg (same CoM and unit inertia)."""
    from pydrake.multibody.tree import SpatialInertia

    M = plant.GetBodyByName(body_name).default_spatial_inertia()
    return SpatialInertia(float(mass), M.get_com(), M.get_unit_inertia())


def set_drive_masses(design: Design, plant, context, masses: Mapping[str, float]) -> None:
    """Put drives of the given masses (kg; keyed by actuator label or joint) at their bodies in `context`.

    A parallel spring's mass (design.springs) rides with its joint's drive and is added here.
    """
    spring_kg = {}
    if design.springs:
        from .springs.parallel import spring_mass_by_label

        spring_kg = spring_mass_by_label(design.springs)
    for key, m in masses.items():
        a = design.actuator(key)
        m = float(m)
        if not (np.isfinite(m) and 0.0 <= m <= MAX_BODY_MASS_KG):
            raise ExoOptError(f"drive mass of {a.label}: {m} kg is outside [0, {MAX_BODY_MASS_KG:g}] kg")
        m += spring_kg.get(a.label, 0.0)
        body = plant.GetBodyByName(a.drive_body)
        if a.added:
            body.SetSpatialInertiaInBodyFrame(context, point_mass(m))
        else:
            body.SetSpatialInertiaInBodyFrame(context, drive_spatial_inertia(plant, a.drive_body, m))


def load_parts_file(path: Path) -> dict:
    """A JSON object of part overrides: {body: {"mass_kg": m, "com_m": [x,y,z], "inertia_kg_m2": [...]}}."""
    from .files import read_json

    path = Path(path)
    data = read_json(path, "parts file")
    if not isinstance(data, dict):
        raise ExoOptError(f"parts file {path}: expected an object keyed by part (body) name")
    return data


# The lightest part an override may name: 1 mg, a thousandth of the lightest screw on a device (~1 g). Below it
# a mass is a unit slip or an attempt at "no body" (1e-300 kg), and its inertia ratios lose all precision.
MIN_PART_MASS_KG = 1e-6


def apply_part_overrides(plant, context, overrides: Mapping, source: str = "parts file") -> None:
    """Set mass / CoM / inertia of named bodies in the Context after checking they are physical.

    mass_kg: [MIN_PART_MASS_KG, 500] kg; com_m: within MAX_COM_OFFSET_M of the body frame; inertia_kg_m2: 3 principal
    moments or a 3x3 matrix about the CoM (kg·m²), a physically valid rotational inertia.
    """
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    for part, spec in overrides.items():
        if not plant.HasBodyNamed(part):
            raise ExoOptError(f"{source}: unknown part {part!r}; parts of this model: {', '.join(body_names(plant))}")
        if not isinstance(spec, dict) or set(spec) - {"mass_kg", "com_m", "inertia_kg_m2"} or not spec:
            raise ExoOptError(f"{source}: part {part!r} takes an object with mass_kg, com_m and/or inertia_kg_m2")
        body = plant.GetBodyByName(part)
        if body.index() == plant.world_body().index():  # its "inertia" is NaN: nothing to override
            raise ExoOptError(f"{source}: part {part!r} is the fixed world, which has no mass to set; parts of this "
                              f"model: {', '.join(body_names(plant))}")
        default = body.default_spatial_inertia()
        mass = _number(spec.get("mass_kg", default.get_mass()), f"{source}: part {part!r} mass_kg", MIN_PART_MASS_KG,
                       MAX_BODY_MASS_KG, "kg")
        com = _vector(spec.get("com_m", list(default.get_com())), f"{source}: part {part!r} com_m", 3,
                      MAX_COM_OFFSET_M, "m")
        if "inertia_kg_m2" in spec:
            raw = spec["inertia_kg_m2"]
            if isinstance(raw, list) and raw and isinstance(raw[0], list):
                I = np.array([_vector(row, f"{source}: part {part!r} inertia_kg_m2", 3, 1e3, "kg·m²") for row in raw])
            else:
                I = np.diag(_vector(raw, f"{source}: part {part!r} inertia_kg_m2", 3, 1e3, "kg·m²"))
        else:  # the model's own inertia about its CoM, unchanged
            I = default.Shift(default.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        check_spatial_inertia(f"{source}: part {part!r}", mass, com, I)
        spatial = SpatialInertia.MakeFromCentralInertia(
            mass, com, RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))
        problem = rigid_body_problem(spatial)
        if problem:
            raise ExoOptError(f"{source}: part {part!r}: mass {mass:g} kg at CoM {com.tolist()} m is not a physically "
                              f"valid rigid body: {problem}; fix its inertia_kg_m2")
        body.SetSpatialInertiaInBodyFrame(context, spatial)


def _number(x, what: str, lo: float, hi: float, unit: str, open_lo: bool = False) -> float:
    from .quantities import Quantity

    return Quantity(what, lo=lo, hi=hi, lo_open=open_lo, unit=unit).check(x, what)


def _vector(x, what: str, n: int, bound: float, unit: str) -> np.ndarray:
    if not isinstance(x, (list, tuple)) or len(x) != n:
        raise ExoOptError(f"{what} must be a list of {n} numbers ({unit}), got {x!r}")
    return np.array([_number(v, f"{what}[{i}]", -bound, bound, unit) for i, v in enumerate(x)])
