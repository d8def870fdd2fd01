"""Drake plants from model files (SDF or URDF): parse once, weld, add drive and payload bodies.

A `ModelSpec` says what to build: the model file, the frames welded to the world, the
gravity vector, the bodies that carry drive masses and the payload. `load_plant(spec)` parses
it once per process (cached on the spec) into a finalized continuous-time MultibodyPlant;
design parameters (masses, CoMs, inertias, frame offsets) are then set in a Context, never by
re-parsing. Only 1-DOF joints (revolute, prismatic) may move; a floating base that is not
welded is refused.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ExoOptError
from .files import check_input_file

SUPPORTED_JOINTS = ("revolute", "prismatic")


@dataclass(frozen=True)
class AddedBody:
    """A body the toolkit adds to the model, welded to `parent` at `offset_m` (its origin = its CoM).

    Used for drives placed at an actuator site and for a payload; its mass is set in the Context
    (default `mass_kg`, a point mass at the origin).
    """

    name: str
    parent: str
    offset_m: tuple[float, float, float]
    mass_kg: float = 0.0


@dataclass(frozen=True)
class ModelSpec:
    """Everything that fixes the plant's structure (hashable: plants are cached on it)."""

    file: str  # absolute path of the SDF / URDF file
    weld: tuple[str, ...] = ()  # frames (or bodies) welded to the world frame at the identity
    gravity_m_s2: tuple[float, float, float] | None = None  # None: Drake's default (0, 0, -9.81)
    added: tuple[AddedBody, ...] = ()
    packages: tuple[tuple[str, str], ...] = ()  # package name -> folder, for package:// URIs


@dataclass
class Plant:
    """A finalized continuous-time MultibodyPlant with the facts callers need (SI units)."""

    plant: object  # pydrake MultibodyPlant_[float]
    sdf_path: Path  # the model file (SDF or URDF)
    joint_names: tuple[str, ...]  # moving (1-DOF) joints in velocity order
    joint_kinds: tuple[str, ...]  # "revolute" | "prismatic", same order
    lower: np.ndarray  # position limits (rad or m); -inf where none
    upper: np.ndarray
    velocity_limits: np.ndarray  # |v| limits (rad/s or m/s); inf where none
    default_q: np.ndarray  # default positions
    actuators: tuple[int, ...] = ()  # JointActuatorIndex (as int) of each joint, same order

    def new_context(self):
        return self.plant.CreateDefaultContext()

    def body(self, name: str):
        return self.plant.GetBodyByName(name)

    def joint_index(self, name: str) -> int:
        return self.joint_names.index(name)

    def set_rotor_inertia(self, context, joint: str, rotor_inertia_kg_m2: float, gear_ratio: float) -> None:
        """Put a drive's rotor inertia J (motor side, kg·m²) and reduction N on `joint` in `context`.

        Drake's JointActuator then reflects J·N² onto the joint in the mass matrix and in
        CalcInverseDynamics (checked in tests/test_envelope.py).
        """
        J, N = float(rotor_inertia_kg_m2), float(gear_ratio)
        if not (np.isfinite(J) and J >= 0 and np.isfinite(N) and N > 0):
            raise ExoOptError(f"{joint}: rotor inertia {J} kg·m² and gear ratio {N} must be finite, >= 0 and > 0")
        from pydrake.multibody.tree import JointActuatorIndex

        actuator = self.plant.get_joint_actuator(JointActuatorIndex(self.actuators[self.joint_index(joint)]))
        actuator.SetRotorInertia(context, J)
        actuator.SetGearRatio(context, N)


def load_sdf(path: str | Path) -> Plant:
    """The plant of a model file as it stands (no welds or added bodies)."""
    return load_plant(ModelSpec(str(Path(path).resolve())))


@functools.lru_cache(maxsize=None)
def load_plant(spec: ModelSpec) -> Plant:
    """Parse, weld, add bodies, finalize (cached per process and spec)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant
    path = Path(spec.file)
    check_input_file(path, "model file", "give the path of an SDF or URDF file")
    if path.suffix.lower() not in (".sdf", ".urdf", ".xml"):
        raise ExoOptError(f"model file {path}: expected an .sdf or .urdf file")
    plant = MultibodyPlant(time_step=0.0)
    _parse(plant, spec, path)
    for frame in spec.weld:
        plant.WeldFrames(plant.world_frame(), _frame(plant, frame, path), RigidTransform())
    for added in spec.added:
        parent = _body(plant, added.parent, path, f"site of {added.name}")
        body = plant.AddRigidBody(added.name, parent.model_instance(), point_mass(added.mass_kg))
        plant.WeldFrames(parent.body_frame(), body.body_frame(), RigidTransform(np.asarray(added.offset_m, float)))
    _add_missing_actuators(plant)
    if spec.gravity_m_s2 is not None:
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(spec.gravity_m_s2, dtype=float))
    plant.Finalize()
    check_bodies(plant, path)
    floating = sorted(plant.get_body(b).name() for b in plant.GetFloatingBaseBodies())
    if floating:
        raise ExoOptError(f"model file {path}: body {floating[0]!r} has a floating base; weld it to the world "
                          f"([model] weld = [{floating[0]!r}])")
    actuator_of = {plant.get_joint_actuator(a).joint().index(): int(a) for a in plant.GetJointActuatorIndices()}
    rows = []
    for i in range(plant.num_joints()):
        joint = plant.get_joint(_joint_index(i))
        if joint.num_velocities() == 0:
            continue
        kind = joint.type_name()
        if joint.num_velocities() > 1 or kind not in SUPPORTED_JOINTS:
            raise ExoOptError(f"model file {path}: joint {joint.name()!r} is {kind} with {joint.num_velocities()} "
                              f"DOF; only 1-DOF {' or '.join(SUPPORTED_JOINTS)} joints are supported")
        rows.append((joint.velocity_start(), joint.name(), kind, float(joint.position_lower_limits()[0]),
                     float(joint.position_upper_limits()[0]),
                     float(min(-joint.velocity_lower_limits()[0], joint.velocity_upper_limits()[0])),
                     float(joint.default_positions()[0]), actuator_of[joint.index()]))
    rows.sort()
    if not rows:
        raise ExoOptError(f"model file {path}: no moving joint (every joint is fixed)")
    cols = list(zip(*rows))
    return Plant(plant, path, tuple(cols[1]), tuple(cols[2]), np.array(cols[3]), np.array(cols[4]),
                 np.array(cols[5]), np.array(cols[6]), tuple(cols[7]))


MAX_BODY_MASS_KG = 500.0  # a body (or part, drive, payload) heavier than this on an arm is a unit slip
MAX_COM_OFFSET_M = 2.0  # a body's centre of mass farther than this from its frame is a unit slip (mm read as m)
_INERTIA_WORDS = ("inertia", "mass")  # strict-parse errors that mean a non-physical body, not a mere warning


def _parser(plant, spec: ModelSpec, path: Path):
    """A Drake Parser for `plant` with the design's package:// folders and those above the file."""
    from pydrake.multibody.parsing import Parser

    parser = Parser(plant)
    for name, folder in spec.packages:
        parser.package_map().Add(name, folder)
    try:
        parser.package_map().PopulateUpstreamToDirectory(str(path.parent), stop_at_directory=str(path.anchor))
    except Exception:  # no package.xml above the file: nothing to add
        pass
    return parser


def _parse(plant, spec: ModelSpec, path: Path) -> None:
    """Parse the model file into `plant`, refusing a file Drake cannot parse or whose bodies are not physical.

    Drake only warns about some non-physical inertias (a zero mass with a rotational inertia) and then
    drops them; a strict parse turns those warnings into errors, which are refused. A file with other
    warnings (unsupported tags) is parsed again leniently, as Drake would, so real-world models load.
    """
    def first_line(exc):
        return str(exc).strip().splitlines()[0].rstrip(".") if str(exc).strip() else type(exc).__name__

    from pydrake.multibody.plant import MultibodyPlant

    scratch = MultibodyPlant(time_step=0.0)  # kept alive while its parser runs
    strict = _parser(scratch, spec, path)
    strict.SetStrictParsing()
    try:
        strict.AddModels(str(path))
    except Exception as exc:
        if any(word in str(exc).lower() for word in _INERTIA_WORDS):
            raise ExoOptError(f"model file {path}: a body's inertia is not physical: {first_line(exc)}; fix its "
                              "<inertial> (mass > 0 where it has a rotational inertia)") from None
    try:
        _parser(plant, spec, path).AddModels(str(path))
    except Exception as exc:  # Drake reports parse errors as RuntimeError with the parser's text
        raise ExoOptError(f"model file {path} could not be parsed: {first_line(exc)}") from None


def check_bodies(plant, path: Path) -> None:
    """Refuse a model body whose mass, centre of mass or inertia is not a physical rigid body of an arm."""
    from pydrake.multibody.tree import BodyIndex

    for i in range(1, plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        M = body.default_spatial_inertia()
        mass, com = float(M.get_mass()), np.asarray(M.get_com(), float)
        where = f"model file {path}: body {body.name()!r}"
        if not (np.isfinite(mass) and 0.0 <= mass <= MAX_BODY_MASS_KG):
            raise ExoOptError(f"{where}: mass {mass:g} kg is outside [0, {MAX_BODY_MASS_KG:g}] kg; check its units")
        if not (np.all(np.isfinite(com)) and np.linalg.norm(com) <= MAX_COM_OFFSET_M):
            raise ExoOptError(f"{where}: centre of mass {com.tolist()} m is more than {MAX_COM_OFFSET_M:g} m from "
                              "its frame; check its units (m, not mm)")
        if not M.IsPhysicallyValid():
            raise ExoOptError(f"{where}: its inertia is not physically valid (Drake's SpatialInertia.IsPhysicallyValid)")


def _add_missing_actuators(plant) -> None:
    """A JointActuator (rotor inertia 0, gear ratio 1: no effect until a drive is set) on every
    1-DOF joint the model file leaves unactuated, so drives can be put on any joint."""
    have = {plant.get_joint_actuator(a).joint().index() for a in plant.GetJointActuatorIndices()}
    for i in range(plant.num_joints()):
        joint = plant.get_joint(_joint_index(i))
        if joint.num_velocities() == 1 and joint.type_name() in SUPPORTED_JOINTS and joint.index() not in have:
            name = f"{joint.name()}_drive"
            while plant.HasJointActuatorNamed(name, joint.model_instance()):
                name += "_"
            plant.AddJointActuator(name, joint)


def point_mass(mass_kg: float):
    """A Drake SpatialInertia of a point mass at the body origin."""
    from pydrake.multibody.tree import SpatialInertia, UnitInertia

    return SpatialInertia(float(mass_kg), np.zeros(3), UnitInertia(0.0, 0.0, 0.0))


def _frame(plant, name: str, path: Path):
    if plant.HasFrameNamed(name):
        return plant.GetFrameByName(name)
    if plant.HasBodyNamed(name):
        return plant.GetBodyByName(name).body_frame()
    raise ExoOptError(f"model file {path}: no frame or body named {name!r} to weld; bodies: "
                      f"{', '.join(body_names(plant))}")


def _body(plant, name: str, path: Path, what: str):
    if not plant.HasBodyNamed(name):
        raise ExoOptError(f"model file {path}: {what}: no body named {name!r}; bodies: {', '.join(body_names(plant))}")
    return plant.GetBodyByName(name)


def body_names(plant) -> list[str]:
    """Names of the plant's bodies other than the world."""
    from pydrake.multibody.tree import BodyIndex

    return [plant.get_body(BodyIndex(i)).name() for i in range(1, plant.num_bodies())]


def _joint_index(i: int):
    from pydrake.multibody.tree import JointIndex

    return JointIndex(i)


def check_spatial_inertia(name: str, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
    """Refuse a non-physical inertia (negative mass, non-symmetric, not PD, triangle inequality)."""
    I = np.asarray(inertia, dtype=float)
    if I.shape == (3,):
        I = np.diag(I)
    if not np.isfinite(mass) or mass < 0:
        raise ExoOptError(f"{name}: mass {mass} kg is not physical; give a mass >= 0")
    if I.shape != (3, 3) or not np.all(np.isfinite(I)) or not np.allclose(I, I.T, atol=1e-12):
        raise ExoOptError(f"{name}: inertia must be a finite symmetric 3x3 matrix (kg m^2)")
    eig = np.linalg.eigvalsh(I)
    tol = 1e-12 * max(1.0, float(np.max(np.abs(eig))))
    if np.any(eig < -tol):
        raise ExoOptError(f"{name}: inertia {np.round(eig, 9).tolist()} kg m^2 has a negative principal moment")
    a, b, c = sorted(eig)
    if c > a + b + tol:
        raise ExoOptError(
            f"{name}: principal moments {a:.3g}, {b:.3g}, {c:.3g} kg m^2 violate the triangle inequality "
            "(largest must not exceed the sum of the other two); check the inertia values"
        )
