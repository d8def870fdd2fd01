"""3-D playback: a joint trajectory of any Drake model as a self-contained, offline HTML animation.

`write_playback_html(model_file, weld, joint_names, t, q, out_path, markers)` parses an SDF or
URDF file into a MultibodyPlant + SceneGraph, adds Drake's MeshcatVisualizer, records the motion
as a Meshcat animation (one frame per sample when the samples are uniform, else resampled) and
writes `Meshcat.StaticHtml()`: the three.js viewer and every command inlined in one file, which
plays in a browser with no server and no network. Meshcat listens on localhost only (an ephemeral
port) while the file is made and is closed afterwards.

The model's own visual geometry is drawn (the seed SDFs carry it: exo_opt.sdf_writer.Visual).
Models without any get generated visuals, registered with `RegisterVisualGeometry` before
`Finalize`, all sized from the model's own data and the drawing scale below (`visuals` chooses:
auto = the model's, else generated; model; generated; both; none):
- a capsule per group of welded bodies from its inboard joint's origin to each outboard joint's
  origin (a group at the end of a chain also to each member's centre of mass), radius
  DRAW_LINK_RADIUS_FRACTION x the longest such segment of the model, so the drawing scales with
  the model;
- a cylinder on each revolute or prismatic joint's axis at the joint origin;
- a translucent sphere at each body's centre of mass with the volume of the body's mass at
  DRAW_DENSITY_KG_M3 (a sphere of water), unless a marker sits on that body at its centre of mass
  (the marker then draws that mass).
Markers add what a plant does not know: drives (cylinders fixed to a body, e.g. the catalog motor
and gearhead), springs and linear actuators (bars between a point on one body and a point on
another, their length animated), payloads (spheres); `design_markers(design)` makes the drives
and payload of a design file (exo_opt.design). Tracks (`TrackMarker`) are bars between two world
points given at every sample, for linkage members no body of the model carries.

Several motions of one model play one after another in one page (`Clip`s, `playback_clips_html`),
each held HOLD_S at its end; the caption lists when each starts. One page per study keeps the
reports small: the page's size is mostly the inlined viewer (~2.8 MB), not the frames.
"""

from __future__ import annotations

import html
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence, Union

import numpy as np

from .errors import ExoOptError
from .files import check_input_file, check_output_path, write_text_atomic
from .motion.profiles import MAX_SAMPLES
from .motion.timing import MAX_DURATION_S, MIN_DURATION_S

# Drawing scale (dimensionless or SI; the only numbers not taken from the model)
DRAW_LINK_RADIUS_FRACTION = 0.03  # link capsule radius / the model's longest joint-to-joint segment
DRAW_JOINT_RADIUS_FACTOR = 1.6  # joint cylinder radius / link radius
DRAW_JOINT_LENGTH_FACTOR = 4.0  # joint cylinder length / link radius
DRAW_LINE_RADIUS_FACTOR = 0.5  # default spring / linear-actuator bar radius / link radius
DRAW_DENSITY_KG_M3 = 1000.0  # centre-of-mass spheres: a sphere of water of the body's mass
FALLBACK_LINK_RADIUS_M = 0.01  # link radius of a model with no joint-to-joint segment at all
# camera directions from the scene centre (world frame: x forward, y left, z up); --camera picks one or AZ,EL
CAMERAS = {"iso": (1.0, -1.0, 1.0), "front": (1.0, 0.0, 0.25), "side": (0.0, -1.0, 0.25), "back": (-1.0, 0.0, 0.25),
           "top": (0.0, -0.01, 1.0)}
VIEW_DIRECTION = CAMERAS["iso"]  # isometric: 45 deg azimuth, 35.3 deg elevation
FRAME_MARGIN = 1.05  # the camera's distance: the model's projected box fits the view with this margin
VIEW_ASPECT = 4.0 / 3.0  # the narrowest width / height the framing assumes (a landscape window or frame)
COM_RADIUS_FACTOR = 2.0  # centre-of-mass and payload spheres: radius = this x the link radius x (m / m_max)^(1/3)
FLOOR_FACTOR = 2.0  # the floor square's side / the model's largest horizontal extent
# a seated subject's torso, head and seat (human-worn designs, [subject]): fractions of the standing height H,
# Drillis & Contini via Winter, Biomechanics and Motor Control of Human Movement, Fig. 4.1 (shoulder width 0.259 H,
# hip width 0.191 H, shoulder 0.818 H and hip 0.530 H above the floor standing: trunk 0.288 H; thigh 0.245 H).
# The chest depth (0.12 H), the head (radius 0.065 H, centre 0.12 H above the shoulders) and the seat's thickness
# (0.03 H) are drawing choices, not data.
TORSO = {"shoulder_width": 0.259, "hip_width": 0.191, "trunk": 0.288, "thigh": 0.245, "depth": 0.12,
         "head_radius": 0.065, "head_above": 0.12, "seat": 0.03}
RGBA_SKIN_CONTEXT = (0.85, 0.68, 0.55, 0.35)
RGBA_SEAT = (0.35, 0.35, 0.38, 0.6)
RGBA_FLOOR = (0.80, 0.80, 0.78, 1.0)

# Frames of the animation
MAX_SAMPLE_FPS = 120.0  # uniform samples up to this rate become one frame each
RESAMPLE_FPS = 60.0  # otherwise the motion is resampled (linear in q) at about this rate
# a trajectory's span: the timing laws' duration range; its samples no closer than the finest timed motion's
MIN_SAMPLE_SPACING_S = MIN_DURATION_S / MAX_SAMPLES  # 5 ns: MAX_SAMPLES samples over the shortest motion
MAX_FRAMES = 36_000  # 10 min at 60 fps; more is refused (the file would grow past ~100 MB)

POSITION_TOL_M = 1e-6  # shorter segments are not drawn; a marker this close to a CoM replaces its sphere

RGBA_LINK = (0.22, 0.42, 0.72, 1.0)
RGBA_JOINT = (0.25, 0.25, 0.28, 1.0)
RGBA_COM = (0.95, 0.55, 0.10, 0.45)
RGBA_DRIVE = (0.70, 0.12, 0.12, 1.0)
RGBA_LINE = (0.10, 0.62, 0.22, 1.0)
RGBA_PAYLOAD = (0.12, 0.12, 0.12, 1.0)

LEGEND_GENERATED = ("blue: links joint to joint; grey: joint axes; orange: centres of mass (radius ∝ mass^(1/3); "
                    "Open Controls > Scene > exo_opt > centres_of_mass hides them); ")
LEGEND_MODEL = ("skin (translucent): the human segments; grey: exoskeleton links; ")
LEGEND_MARKERS = ("red: drives; green: springs / linear actuators; black: payload (radius ∝ mass^(1/3), as the "
                  "centres of mass; Open Controls > Scene > exo_opt > payload hides it). ")
LEGEND_CONTROLS = ("The motion plays once and holds its last pose: Open Controls > Animations to replay (reset, play), "
                   "pause or scrub. Drag to orbit, scroll to zoom.")
LEGEND = LEGEND_GENERATED + LEGEND_MARKERS + LEGEND_CONTROLS
HOLD_S = 0.75  # each clip of a several-motion page holds its last pose this long before the next starts
VISUALS = ("auto", "model", "generated", "both", "none")
_VISUAL_ALIASES = {"always": "both", "never": "model"}  # the names of exo-opt 0.1's --visuals

MESHCAT_ROOT = "/drake/visualizer"  # MeshcatVisualizer's default prefix: bodies at ROOT/<model>/<body>
MARKER_ROOT = "/exo_opt"  # lines between two bodies are animated here


def _vec3(value, what: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ExoOptError(f"{what} must be 3 finite numbers (m), got {value!r}")
    return v


def _positive(value, what: str) -> float:
    from .quantities import Quantity

    return Quantity(what, lo=0.0, lo_open=True).check(value, what)


@dataclass(frozen=True)
class DriveMarker:
    """A drive (motor + gearhead) drawn as a cylinder fixed to `body`.

    offset_m: cylinder centre in the body frame (m); axis: its axis in the body frame (any length);
    radius_m, length_m: the drive's outer dimensions (m), e.g. from the actuator catalog.
    is_body: the marker stands for `body` itself (a design's drive_body); it is not drawn when the
    model draws that body's own visual geometry.
    """

    name: str
    body: str
    offset_m: tuple[float, float, float]
    axis: tuple[float, float, float]
    radius_m: float
    length_m: float
    is_body: bool = False


@dataclass(frozen=True)
class LineMarker:
    """A spring or linear actuator drawn as a bar from a point on `body_a` to a point on `body_b`.

    Points in their body frames (m); radius_m None: DRAW_LINE_RADIUS_FACTOR x the link radius.
    """

    name: str
    body_a: str
    point_a_m: tuple[float, float, float]
    body_b: str
    point_b_m: tuple[float, float, float]
    radius_m: float | None = None


@dataclass(frozen=True)
class SphereMarker:
    """A payload (or any lumped mass) drawn as a sphere of `radius_m` at `offset_m` in `body`'s frame."""

    name: str
    body: str
    offset_m: tuple[float, float, float]
    radius_m: float


@dataclass(frozen=True)
class TrackMarker:
    """A bar between two world points known at every sample of a clip: (N, 3) arrays in m, world frame.

    For a linkage member whose ends no body of the model carries (a rod sliding through a grounded
    yoke, a spherical linkage's axes); radius_m None: DRAW_LINE_RADIUS_FACTOR x the link radius.
    """

    name: str
    points_a_m: np.ndarray
    points_b_m: np.ndarray
    radius_m: float | None = None


@dataclass(frozen=True)
class Clip:
    """One motion of a page: times t (N,) s, positions q (N, joints) rad or m, its tracks, a caption name."""

    name: str
    t: np.ndarray
    q: np.ndarray
    tracks: tuple[TrackMarker, ...] = ()
    loads: Mapping[str, np.ndarray] | None = None  # drive marker name -> (N,) load in [0, 1]: colours the drive


LOAD_LEVELS = 5  # a drive coloured by its load shows one of this many colours, green (0) to red (1)


def load_rgba(level: int) -> tuple[float, float, float, float]:
    """The colour of load level 0 .. LOAD_LEVELS - 1: green to red through yellow."""
    x = level / (LOAD_LEVELS - 1)
    return (min(1.0, 2 * x) * 0.85 + 0.1, min(1.0, 2 * (1 - x)) * 0.7 + 0.1, 0.1, 1.0)


Marker = Union[DriveMarker, LineMarker, SphereMarker]


def sphere_radius_m(mass_kg: float, density_kg_m3: float = DRAW_DENSITY_KG_M3) -> float:
    """Radius (m) of a solid sphere of `mass_kg` at `density_kg_m3`: r = (3 m / (4 pi rho))^(1/3)."""
    return (3.0 * float(mass_kg) / (4.0 * math.pi * float(density_kg_m3))) ** (1.0 / 3.0)


def com_radius_m(mass_kg: float, heaviest_kg: float, link_radius_m: float) -> float:
    """Radius (m) of a centre-of-mass or payload sphere, sized to the drawing, not to a density:
    COM_RADIUS_FACTOR x the link radius for the heaviest body, smaller as (m / m_max)^(1/3), so the spheres
    of a chain never swallow its links (a water sphere of a 2 kg segment is 16 cm across)."""
    ratio = max(float(mass_kg), 0.0) / float(heaviest_kg) if heaviest_kg > 0 else 1.0
    return COM_RADIUS_FACTOR * float(link_radius_m) * min(ratio, 8.0) ** (1.0 / 3.0)


def heaviest_body_kg(plant) -> float:
    """The largest finite body mass of a plant (kg; 1 when it has none)."""
    masses = [plant.get_body(_body_index(i)).default_mass() for i in range(1, plant.num_bodies())]
    masses = [m for m in masses if math.isfinite(m) and m > 0]
    return max(masses) if masses else 1.0


def payload_marker(name: str, body: str, offset_m, mass_kg: float,
                   density_kg_m3: float = DRAW_DENSITY_KG_M3, radius_m: float | None = None) -> SphereMarker:
    """A payload of `mass_kg` at `offset_m` in `body`'s frame: a sphere of `radius_m`, else of that mass at the
    density."""
    mass = float(mass_kg)
    if not (math.isfinite(mass) and mass >= 0):
        raise ExoOptError(f"payload {name}: mass {mass_kg!r} kg must be a finite number >= 0")
    radius = sphere_radius_m(mass, density_kg_m3) if radius_m is None else _positive(radius_m, f"payload {name} radius")
    return SphereMarker(name, body, tuple(_vec3(offset_m, f"payload {name} offset")), radius)


def design_markers(design, exo: bool = True) -> tuple[Marker, ...]:
    """The drives and payload of a design (exo_opt.design.Design) as markers on its model file's bodies.

    A drive is a cylinder on its actuated joint's axis at the drive's centre of mass: on its model
    body (`drive_body`), or at the site + offset where the design adds it. Its radius is that of a
    solid cylinder with the body's mass and moment about the axis, r = sqrt(2 I / m); with no such
    moment (an added point mass) a cylinder of the mass at DRAW_DENSITY_KG_M3; its length is its
    diameter (the design gives no drive dimensions before sizing). A drive of zero mass is not
    drawn; neither is a drive body the model draws itself (is_body). The payload is a sphere sized as the
    centres of mass are (`com_radius_m`: to the model file's link radius and heaviest body, not to a density).
    """
    plant = design.plant(exo)
    context = plant.new_context()
    mbp = plant.plant
    markers: list[Marker] = []
    for a in design.actuators if exo else ():
        body = mbp.GetBodyByName(a.drive_body)
        mass = body.default_mass()
        if not mass > 0:
            continue
        joint = mbp.GetJointByName(a.joint)
        axis_F = joint.revolute_axis() if joint.type_name() == "revolute" else joint.translation_axis()
        host, offset = (mbp.GetBodyByName(a.site), np.asarray(a.offset_m, float)) if a.added else \
            (body, np.asarray(body.default_com(), float))
        R_HW = mbp.EvalBodyPoseInWorld(context, host).rotation().inverse()
        axis = R_HW.multiply(joint.frame_on_parent().CalcRotationMatrixInWorld(context).multiply(axis_F))
        M = body.default_spatial_inertia()
        I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        axial = float(axis @ I_cm @ axis) if not a.added else 0.0
        radius = math.sqrt(2.0 * axial / mass) if axial > 0 else (mass / (2.0 * math.pi * DRAW_DENSITY_KG_M3)) ** (1 / 3)
        markers.append(DriveMarker(a.label, host.name(), tuple(offset), tuple(axis), radius, 2.0 * radius,
                                   is_body=not a.added))
    if design.payload is not None and design.payload.mass_kg > 0:
        p = design.payload
        file_plant = _file_plant(design, exo)
        radius = com_radius_m(p.mass_kg, heaviest_body_kg(file_plant), model_link_radius_m(file_plant))
        markers.append(payload_marker("payload", p.body, p.offset_m, p.mass_kg, radius_m=radius))
    return tuple(markers)


def _file_plant(design, exo: bool):
    """The design's model file alone (no added drive or payload bodies), as the playback parses it."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    spec = design.spec(exo)
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    for name, folder in spec.packages:
        parser.package_map().Add(name, str(folder))
    try:
        parser.package_map().PopulateUpstreamToDirectory(str(Path(spec.file).parent), stop_at_directory=Path(spec.file).anchor)
    except Exception:  # no package.xml above the file
        pass
    parser.AddModels(str(spec.file))
    return plant


# ---------------------------------------------------------------- input checks and frames

def check_trajectory(joint_names: Sequence[str], t, q) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(names, t (N,), q (N, n)) as floats; ExoOptError on a shape, NaN/inf, time not increasing, a span
    outside the timing laws' [MIN_DURATION_S, MAX_DURATION_S] or samples closer than MIN_SAMPLE_SPACING_S."""
    names = tuple(str(n) for n in joint_names)
    if len(set(names)) != len(names):
        raise ExoOptError(f"joint names {list(names)} repeat a joint; name each joint once")
    try:
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise ExoOptError("trajectory t and q must be numbers (s and rad or m)") from None
    if t.ndim != 1 or t.size < 1:
        raise ExoOptError(f"trajectory t must be a 1-D array of at least one time (s), got shape {t.shape}")
    if q.ndim == 1 and len(names) == 1:
        q = q[:, None]
    if q.shape != (t.size, len(names)):
        raise ExoOptError(f"trajectory q has shape {q.shape}; expected (samples, joints) = ({t.size}, {len(names)})")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise ExoOptError("trajectory t and q must be finite (no NaN or inf)")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmin(np.diff(t)))
        raise ExoOptError(f"trajectory times must increase strictly: t[{k}] = {t[k]:g} s, t[{k + 1}] = {t[k + 1]:g} s")
    if t.size > 1:
        duration = float(t[-1] - t[0])
        if not MIN_DURATION_S <= duration <= MAX_DURATION_S:
            raise ExoOptError(f"trajectory spans {duration:g} s (t = {t[0]:g} .. {t[-1]:g} s): give a motion of "
                              f"{MIN_DURATION_S:g} s to {MAX_DURATION_S:g} s, the timing laws' duration range")
        k = int(np.argmin(np.diff(t)))
        if not t[k + 1] - t[k] >= MIN_SAMPLE_SPACING_S:
            raise ExoOptError(f"trajectory samples t[{k}] = {t[k]:.17g} s and t[{k + 1}] = {t[k + 1]:.17g} s are "
                              f"{t[k + 1] - t[k]:g} s apart: give samples at least {MIN_SAMPLE_SPACING_S:g} s apart "
                              f"({MAX_SAMPLES:,} samples over {MIN_DURATION_S:g} s)")
    return names, t, q


def animation_frames(t: np.ndarray, q: np.ndarray, frames_per_second: float | None = None) -> tuple[float, np.ndarray]:
    """(fps, q at every frame): one frame per sample when uniform and <= MAX_SAMPLE_FPS, else resampled.

    Resampling is linear in q at `frames_per_second` (default RESAMPLE_FPS), rounded up so that a
    whole number of frames spans [t0, tN]: the first and last frames are the first and last samples.
    """
    fps, times = frame_times(t, frames_per_second)
    return fps, _resample(t, q, times)


def _resample(t: np.ndarray, values: np.ndarray, times: np.ndarray | None) -> np.ndarray:
    """values (N, k) at `times` (linear; None: the samples themselves)."""
    values = np.asarray(values, dtype=float)
    if times is None:
        return values.copy()
    if values.shape[1] == 0:
        return np.zeros((times.size, 0))
    return np.column_stack([np.interp(times, t, values[:, j]) for j in range(values.shape[1])])


def frame_times(t: np.ndarray, frames_per_second: float | None = None) -> tuple[float, np.ndarray | None]:
    """(fps, the time of every frame) as `animation_frames` picks them; None: one frame per sample."""
    n = t.size
    if n == 1:
        return (RESAMPLE_FPS if frames_per_second is None else _positive(frames_per_second, "frames per second")), None
    duration = float(t[-1] - t[0])
    dt = np.diff(t)
    uniform = float(np.max(np.abs(dt - duration / (n - 1)))) <= 1e-9 * duration / (n - 1)
    if frames_per_second is None and uniform and (n - 1) / duration <= MAX_SAMPLE_FPS:
        target, intervals = (n - 1) / duration, n - 1
    else:
        target = RESAMPLE_FPS if frames_per_second is None else _positive(frames_per_second, "frames per second")
        intervals = max(1, math.ceil(duration * target - 1e-9))
    if intervals + 1 > MAX_FRAMES:
        raise ExoOptError(f"a {duration:g} s motion at {target:.4g} frames/s needs {intervals + 1} frames, more than "
                          f"{MAX_FRAMES}; play a shorter motion or fewer samples / frames per second")
    if intervals == n - 1 and frames_per_second is None and uniform:
        return target, None
    times = t[0] + duration * np.arange(intervals + 1) / intervals
    times[-1] = t[-1]
    return intervals / duration, times


def _check_markers(markers: Sequence[Marker]) -> tuple[Marker, ...]:
    markers = tuple(markers)
    names = [m.name for m in markers]
    for m in markers:
        if not isinstance(m, (DriveMarker, LineMarker, SphereMarker)):
            raise ExoOptError(f"marker {m!r} is not a DriveMarker, LineMarker or SphereMarker")
        if not m.name or names.count(m.name) > 1:
            raise ExoOptError(f"marker names must be non-empty and unique; got {names}")
        if isinstance(m, DriveMarker):
            _vec3(m.offset_m, f"drive {m.name} offset")
            if np.linalg.norm(_vec3(m.axis, f"drive {m.name} axis")) == 0:
                raise ExoOptError(f"drive {m.name}: axis must not be zero")
            _positive(m.radius_m, f"drive {m.name} radius (m)")
            _positive(m.length_m, f"drive {m.name} length (m)")
        elif isinstance(m, LineMarker):
            _vec3(m.point_a_m, f"line {m.name} point a")
            _vec3(m.point_b_m, f"line {m.name} point b")
            if m.radius_m is not None:
                _positive(m.radius_m, f"line {m.name} radius (m)")
        else:
            _vec3(m.offset_m, f"sphere {m.name} offset")
            _positive(m.radius_m, f"sphere {m.name} radius (m)")
    return markers


# ---------------------------------------------------------------- the plant and its visuals

@dataclass(frozen=True)
class _Visual:
    body: object  # RigidBody
    X_BG: object  # RigidTransform
    shape: object  # pydrake.geometry.Shape
    name: str
    rgba: tuple[float, float, float, float]


_DRAKE_MATH: list = []  # (RigidTransform, RotationMatrix), imported on first use


def _drake_math():
    """(RigidTransform, RotationMatrix) of pydrake.math, imported once: the recording makes several per frame, and
    `from pydrake.math import ...` inside them cost 1/5 of a page (pydrake resolves those names through its module
    __getattr__ at every import: 11,000 lookups in lan's page)."""
    if not _DRAKE_MATH:
        from pydrake.math import RigidTransform, RotationMatrix

        _DRAKE_MATH.extend((RigidTransform, RotationMatrix))
    return _DRAKE_MATH[0], _DRAKE_MATH[1]


def _pose_along(a: np.ndarray, b: np.ndarray):
    """X_BG of a shape centred between a and b with its z axis along b - a."""
    RigidTransform, RotationMatrix = _drake_math()
    return RigidTransform(RotationMatrix.MakeFromOneVector(b - a, 2), (a + b) / 2.0)


def _axis_pose(origin: np.ndarray, axis: np.ndarray):
    RigidTransform, RotationMatrix = _drake_math()
    return RigidTransform(RotationMatrix.MakeFromOneVector(axis, 2), origin)


def count_visual_geometries(plant) -> int:
    """Number of visual geometries registered on the plant's bodies (works before Finalize)."""
    return sum(len(plant.GetVisualGeometriesForBody(plant.get_body(_body_index(i)))) for i in range(plant.num_bodies()))


def _body_index(i: int):
    from pydrake.multibody.tree import BodyIndex

    return BodyIndex(i)


def model_link_radius_m(plant) -> float:
    """The generated link radius: DRAW_LINK_RADIUS_FRACTION x the longest joint-to-joint segment."""
    lengths = [float(np.linalg.norm(b - a)) for _, a, b in _segments(plant)]
    return DRAW_LINK_RADIUS_FRACTION * max(lengths) if lengths else FALLBACK_LINK_RADIUS_M


def _rigid_groups(plant) -> dict[int, tuple[int, object]]:
    """body index -> (root body index, X_root_body) of bodies welded together (not merged into the world)."""
    world = int(plant.world_body().index())
    weld_parent = {}
    for i in plant.GetJointIndices():
        j = plant.get_joint(i)
        if j.type_name() == "weld" and int(j.parent_body().index()) != world:
            X_PC = (j.frame_on_parent().GetFixedPoseInBodyFrame().multiply(j.X_FM())
                    .multiply(j.frame_on_child().GetFixedPoseInBodyFrame().inverse()))
            weld_parent[int(j.child_body().index())] = (int(j.parent_body().index()), X_PC)
    groups = {}
    for index in range(plant.num_bodies()):
        root, X = index, None
        while root in weld_parent:
            root, X_PC = weld_parent[root][0], weld_parent[root][1]
            X = X_PC if X is None else X_PC.multiply(X)
        groups[index] = (root, X)
    return groups


def _distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    s = float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * ab)))


def _segments(plant) -> list[tuple[object, np.ndarray, np.ndarray]]:
    """(root body, a, b) in the root's frame, per group of welded bodies: a is the group's inboard
    joint origin, b each outboard joint origin of its members; a group with no outboard moving
    joint (the end of a chain) also reaches to each member's centre of mass. Ends on a segment
    already drawn add nothing."""
    from pydrake.math import RigidTransform

    world = int(plant.world_body().index())
    groups = _rigid_groups(plant)
    in_root = {i: (RigidTransform() if X is None else X) for i, (_, X) in groups.items()}
    inboard: dict[int, tuple[object, np.ndarray]] = {}
    ends: dict[int, list[np.ndarray]] = {}
    moving_out: set[int] = set()
    for i in plant.GetJointIndices():
        j = plant.get_joint(i)
        child, parent = int(j.child_body().index()), int(j.parent_body().index())
        if groups[child][0] == child:  # a group's root: its inboard joint
            inboard[child] = (j, j.frame_on_child().GetFixedPoseInBodyFrame().translation())
        if parent == world:
            continue
        root = groups[parent][0]
        ends.setdefault(root, []).append(in_root[parent].multiply(j.frame_on_parent().GetFixedPoseInBodyFrame().translation()))
        if j.num_velocities() > 0:
            moving_out.add(root)
    out = []
    for root, (joint, a) in inboard.items():
        if root == world:
            continue
        points = list(ends.get(root, []))
        if root not in moving_out and joint.num_velocities() > 0:
            for member, (r, _) in groups.items():
                body = plant.get_body(_body_index(member))
                if r == root and body.default_mass() > 0:
                    points.append(in_root[member].multiply(np.asarray(body.default_com(), dtype=float)))
        drawn: list[np.ndarray] = []
        for b in sorted(points, key=lambda p: -float(np.linalg.norm(p - a))):  # longest first
            if np.linalg.norm(b - a) > POSITION_TOL_M and all(_distance_to_segment(b, a, c) > POSITION_TOL_M for c in drawn):
                drawn.append(b)
                out.append((plant.get_body(_body_index(root)), np.asarray(a, float), np.asarray(b, float)))
    return out


def generated_visuals(plant, markers: Sequence[Marker] = ()) -> list[_Visual]:
    """Links, joint axes and centre-of-mass spheres of an un-finalized plant, sized from its data."""
    from pydrake.geometry import Capsule, Cylinder, Sphere

    r_link = model_link_radius_m(plant)
    heaviest = heaviest_body_kg(plant)
    visuals = []
    for k, (body, a, b) in enumerate(_segments(plant)):
        visuals.append(_Visual(body, _pose_along(a, b), Capsule(r_link, float(np.linalg.norm(b - a))),
                               f"exo_opt_link_{k}", RGBA_LINK))
    for i in plant.GetJointIndices():
        j = plant.get_joint(i)
        kind = j.type_name()
        if kind not in ("revolute", "prismatic"):
            continue
        axis = j.revolute_axis() if kind == "revolute" else j.translation_axis()
        X_CJ = j.frame_on_child().GetFixedPoseInBodyFrame()
        visuals.append(_Visual(j.child_body(), _axis_pose(X_CJ.translation(), X_CJ.rotation().multiply(axis)),
                               Cylinder(DRAW_JOINT_RADIUS_FACTOR * r_link, DRAW_JOINT_LENGTH_FACTOR * r_link),
                               f"exo_opt_joint_{j.name()}", RGBA_JOINT))
    fixed = [(_body(plant, m.body, f"marker {m.name}").index(), np.asarray(m.offset_m, float))
             for m in markers if isinstance(m, (DriveMarker, SphereMarker))]
    for i in range(plant.num_bodies()):
        body = plant.get_body(_body_index(i))
        mass = body.default_mass()
        if body.index() == plant.world_body().index() or not (math.isfinite(mass) and mass > 0):
            continue
        com = np.asarray(body.default_com(), dtype=float)
        if any(index == body.index() and np.linalg.norm(offset - com) <= POSITION_TOL_M for index, offset in fixed):
            continue  # the marker draws this mass
        visuals.append(_Visual(body, _axis_pose(com, np.array([0.0, 0.0, 1.0])),
                               Sphere(com_radius_m(mass, heaviest, r_link)), "exo_opt_com", RGBA_COM))
    return visuals


def _marker_visuals(plant, markers: Sequence[Marker]) -> list[_Visual]:
    from pydrake.geometry import Cylinder, Sphere

    out = []
    for m in markers:
        if isinstance(m, DriveMarker):
            out.append(_Visual(_body(plant, m.body, f"marker {m.name}"), _axis_pose(np.asarray(m.offset_m, float), np.asarray(m.axis, float)),
                               Cylinder(float(m.radius_m), float(m.length_m)), f"exo_opt_drive_{m.name}", RGBA_DRIVE))
        elif isinstance(m, SphereMarker):
            out.append(_Visual(_body(plant, m.body, f"marker {m.name}"), _axis_pose(np.asarray(m.offset_m, float), np.array([0.0, 0.0, 1.0])),
                               Sphere(float(m.radius_m)), f"exo_opt_sphere_{m.name}", RGBA_PAYLOAD))
    return out


def _body(plant, name: str, what: str):
    try:
        return plant.GetBodyByName(name)
    except RuntimeError:
        bodies = sorted({plant.get_body(_body_index(i)).name() for i in range(plant.num_bodies())})
        raise ExoOptError(f"{what}: the model has no body {name!r} (or more than one); bodies: {', '.join(bodies)}") from None


def _frame(plant, name: str, what: str):
    if name == "world":
        return plant.world_frame()
    try:
        return plant.GetFrameByName(name)
    except RuntimeError:
        raise ExoOptError(f"{what}: the model has no frame {name!r} (or more than one); "
                          "give a body or frame name of the model, or 'world'") from None


def _weld_frames(plant, weld) -> None:
    from pydrake.math import RigidTransform

    for item in weld:
        if isinstance(item, str) or len(item) not in (2, 3):
            raise ExoOptError(f"weld {item!r}: give (parent frame, child frame) or (parent, child, 4x4 pose of child in parent)")
        parent, child = _frame(plant, item[0], "weld"), _frame(plant, item[1], "weld")
        X = RigidTransform() if len(item) == 2 else item[2]
        if not isinstance(X, RigidTransform):
            T = np.asarray(X, dtype=float)
            if T.shape != (4, 4) or not np.all(np.isfinite(T)):
                raise ExoOptError(f"weld {item[0]} -> {item[1]}: the pose must be a 4x4 homogeneous transform")
            try:
                X = RigidTransform(T)
            except (RuntimeError, ValueError):
                raise ExoOptError(f"weld {item[0]} -> {item[1]}: the pose's rotation is not a proper rotation") from None
        try:
            plant.WeldFrames(parent, child, X)
        except RuntimeError as exc:
            raise ExoOptError(f"weld {item[0]} -> {item[1]}: {exc}") from None


@dataclass
class _Scene:
    diagram: object
    plant: object
    meshcat: object
    visualizer: object
    position_indices: list[int]
    lines: tuple[tuple[LineMarker, object, object], ...]  # (marker, body a, body b)
    fixed: tuple[tuple[object, np.ndarray, float], ...]  # drives and spheres: (body, centre in body, reach m)
    link_radius_m: float
    legend: str
    coms: tuple[tuple[object, np.ndarray, float, str], ...] = ()  # (body, CoM in body, radius m, meshcat path)
    loads: tuple = ()  # (drive name, body, X_BG) of the drives coloured by load


def _set_loads(scene: _Scene, plant_context, load: dict, shown: dict, time: float) -> None:
    """Move the load-coloured copies of each drive with its body and show the copy of the drive's load level
    (visibility recorded only where the level changes)."""
    for name, body, X_BG in scene.loads:
        if name not in load:
            continue
        scene.meshcat.SetTransform(f"{MARKER_ROOT}/drive_load/{name}",
                                   scene.plant.EvalBodyPoseInWorld(plant_context, body).multiply(X_BG), time)
        level = min(LOAD_LEVELS - 1, int(round(float(load[name]) * (LOAD_LEVELS - 1))))
        if shown.get(name) != level:
            for lv in range(LOAD_LEVELS):
                if name not in shown or lv in (level, shown[name]):
                    scene.meshcat.SetProperty(f"{MARKER_ROOT}/drive_load/{name}/{lv}", "visible", lv == level, time)
            shown[name] = level


def _bodies_with_model_visuals(plant) -> set[int]:
    return {i for i in range(plant.num_bodies()) if plant.GetVisualGeometriesForBody(plant.get_body(_body_index(i)))}


def _drop_model_visuals(plant, scene_graph) -> None:
    """Remove the visual geometry the parser registered (visuals 'generated' / 'none')."""
    source = plant.get_source_id()
    for i in range(plant.num_bodies()):
        for geometry in plant.GetVisualGeometriesForBody(plant.get_body(_body_index(i))):
            scene_graph.RemoveGeometry(source, geometry)


def check_visuals(visuals: str) -> str:
    """The visuals mode (aliases resolved); ExoOptError naming the choices."""
    mode = _VISUAL_ALIASES.get(visuals, visuals)
    if mode not in VISUALS:
        raise ExoOptError(f"visuals {visuals!r}: choose {', '.join(VISUALS)}")
    return mode


def _build_scene(model_file: Path, weld, packages, joint_names, markers, track_specs, visuals: str, fps: float,
                 context=(), load_names=()) -> _Scene:
    from pydrake.geometry import Cylinder, Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Rgba
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    parser = Parser(plant)
    for name, folder in packages:  # package:// URIs, as exo_opt.model.load_plant resolves them
        parser.package_map().Add(name, str(folder))
    try:
        parser.package_map().PopulateUpstreamToDirectory(str(model_file.parent), stop_at_directory=model_file.anchor)
    except Exception:  # no package.xml above the file
        pass
    try:
        parser.AddModels(str(model_file))
    except RuntimeError as exc:
        raise ExoOptError(f"model file {model_file} could not be parsed: {str(exc).splitlines()[0]}") from None
    _weld_frames(plant, weld)
    lines = tuple((m, _body(plant, m.body_a, f"line {m.name}"), _body(plant, m.body_b, f"line {m.name}"))
                  for m in markers if isinstance(m, LineMarker))
    link_radius = model_link_radius_m(plant)
    has_own = count_visual_geometries(plant) > 0
    own = visuals in ("model", "both") or (visuals == "auto" and has_own)
    generate = visuals in ("generated", "both") or (visuals == "auto" and not has_own)
    covered = _bodies_with_model_visuals(plant) if own else set()
    if not own:
        _drop_model_visuals(plant, scene_graph)
    kept = tuple(m for m in markers if not (isinstance(m, DriveMarker) and m.is_body
                                            and int(_body(plant, m.body, f"marker {m.name}").index()) in covered))
    drawn = _marker_visuals(plant, kept)
    if generate:
        drawn += generated_visuals(plant, kept)
    # centres of mass and payloads are drawn under MARKER_ROOT/centres_of_mass and /payload: one toggle each
    coms = [v for v in drawn if v.name == "exo_opt_com" or v.name.startswith("exo_opt_sphere_")]
    drawn = [v for v in drawn if v not in coms]
    for v in drawn:
        plant.RegisterVisualGeometry(v.body, v.X_BG, v.shape, v.name, np.array(v.rgba))
    plant.Finalize()

    indices = []
    for name in joint_names:
        try:
            joint = plant.GetJointByName(name)
        except RuntimeError:
            moving = [plant.get_joint(i).name() for i in plant.GetJointIndices() if plant.get_joint(i).num_positions() == 1]
            raise ExoOptError(f"joint {name!r} is not in {model_file.name}; 1-DOF joints: {', '.join(moving)}") from None
        if joint.num_positions() != 1:
            raise ExoOptError(f"joint {name!r} has {joint.num_positions()} positions; playback drives 1-DOF joints only")
        indices.append(joint.position_start())

    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # no "Meshcat listening on ..." line on the user's terminal
    try:
        meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
    finally:
        drake_log.setLevel(level)
    params = MeshcatVisualizerParams()
    params.publish_period = 1.0 / fps  # the recording's frame rate is 1 / publish_period
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)

    bars = [(m.name, m.radius_m) for m, _, _ in lines] + list(track_specs)
    for name, radius_m in bars:
        radius = DRAW_LINE_RADIUS_FACTOR * link_radius if radius_m is None else float(radius_m)
        meshcat.SetObject(f"{MARKER_ROOT}/{name}/bar", Cylinder(radius, 1.0), Rgba(*RGBA_LINE))
    from pydrake.geometry import Sphere

    com_items = []
    for k, v in enumerate(coms):
        payload = v.name.startswith("exo_opt_sphere_")
        path = (f"{MARKER_ROOT}/payload/{v.name[len('exo_opt_sphere_'):]}" if payload
                else f"{MARKER_ROOT}/centres_of_mass/{v.body.name()}")
        if any(p == path for *_, p in com_items):  # two bodies of one name (model instances): keep both
            path = f"{path}_{k}"
        meshcat.SetObject(path, Sphere(v.shape.radius()), Rgba(*(RGBA_PAYLOAD if payload else RGBA_COM)))
        com_items.append((v.body, np.asarray(v.X_BG.translation(), float), float(v.shape.radius()), path))
    load_items = []
    for m in markers:  # a drive coloured by its load: LOAD_LEVELS coloured copies over it, one visible at a time
        if isinstance(m, DriveMarker) and m.name in load_names:
            for level in range(LOAD_LEVELS):
                meshcat.SetObject(f"{MARKER_ROOT}/drive_load/{m.name}/{level}",
                                  Cylinder(1.04 * float(m.radius_m), 1.04 * float(m.length_m)), Rgba(*load_rgba(level)))
            load_items.append((m.name, _body(plant, m.body, m.name),
                               _axis_pose(np.asarray(m.offset_m, float), np.asarray(m.axis, float))))
    for name, shape, X_W, rgba in context:  # the subject's torso, head and seat: fixed in the world
        meshcat.SetObject(f"{MARKER_ROOT}/subject/{name}", shape, Rgba(*rgba))
        meshcat.SetTransform(f"{MARKER_ROOT}/subject/{name}", X_W)
    fixed = tuple((_body(plant, m.body, m.name), np.asarray(m.offset_m, float),
                   float(m.radius_m) if isinstance(m, SphereMarker) else math.hypot(m.radius_m, m.length_m / 2))
                  for m in kept if isinstance(m, (DriveMarker, SphereMarker)))
    legend = ((LEGEND_MODEL if own and has_own else "") + (LEGEND_GENERATED if generate else "") + LEGEND_MARKERS
              + LEGEND_CONTROLS)
    if context:
        legend = "skin (translucent box and sphere): the seated subject's torso and head, grey: the seat; " + legend
    if load_items:
        legend = "drives coloured by load, green (none) to red (the motion's peak |τ| of the joint); " + legend
    return _Scene(builder.Build(), plant, meshcat, visualizer, indices, lines, fixed, link_radius, legend, tuple(com_items),
                  tuple(load_items))


# ---------------------------------------------------------------- recording

def _bar_pose(pa: np.ndarray, pb: np.ndarray):
    """(X_W of a bar frame: origin midway, z along a -> b; its length m)."""
    d = pb - pa
    length = math.sqrt(float(d.dot(d)))  # np.linalg.norm's operations on a vector (dot, then sqrt), without its checks
    if length <= POSITION_TOL_M:
        return _drake_math()[0](pa), 0.0
    return _pose_along(pa, pb), length


def _line_ends(plant, plant_context, m: LineMarker, body_a, body_b):
    """Both ends of a line marker in the world (m)."""
    pa = plant.EvalBodyPoseInWorld(plant_context, body_a).multiply(np.asarray(m.point_a_m, float))
    pb = plant.EvalBodyPoseInWorld(plant_context, body_b).multiply(np.asarray(m.point_b_m, float))
    return pa, pb


def _set_bar(scene: _Scene, name: str, pa, pb, time, points: list) -> None:
    X, length = _bar_pose(np.asarray(pa, float), np.asarray(pb, float))
    scene.meshcat.SetTransform(f"{MARKER_ROOT}/{name}", X, time)
    scene.meshcat.SetProperty(f"{MARKER_ROOT}/{name}/bar", "scale", [1.0, 1.0, max(length, 1e-9)], time)
    points.extend(((np.asarray(pa, float), 0.0), (np.asarray(pb, float), 0.0)))


def _set_frame(scene: _Scene, context, plant_context, q_frame, frame: int | None, fps: float, points: list,
               tracks: dict | None = None, hidden: Sequence[str] = ()) -> None:
    """Pose the plant at q_frame and publish (recorded at `frame` when it is not None).

    tracks: {name: (point a, point b)} in the world at this frame; `hidden` tracks are made invisible.
    """
    positions = scene.plant.GetPositions(plant_context)
    positions[scene.position_indices] = q_frame
    scene.plant.SetPositions(plant_context, positions)
    # a quarter frame past the frame's start, so the recorder's floor(t * fps) is `frame` exactly
    time = None if frame is None else (frame + 0.25) / fps
    context.SetTime(0.0 if time is None else time)
    scene.diagram.ForcedPublish(context)
    for m, body_a, body_b in scene.lines:
        _set_bar(scene, m.name, *_line_ends(scene.plant, plant_context, m, body_a, body_b), time, points)
    RigidTransform = _drake_math()[0]
    for body, com, _, path in scene.coms:
        scene.meshcat.SetTransform(path, RigidTransform(scene.plant.EvalBodyPoseInWorld(plant_context, body).multiply(com)),
                                   time)
    for name, (pa, pb) in (tracks or {}).items():
        scene.meshcat.SetProperty(f"{MARKER_ROOT}/{name}", "visible", True, time)
        _set_bar(scene, name, pa, pb, time, points)
    for name in hidden:
        scene.meshcat.SetProperty(f"{MARKER_ROOT}/{name}", "visible", False, time)


def _scene_points(scene: _Scene, plant_context) -> list[tuple[np.ndarray, float]]:
    """(point in world, radius around it) of every body origin, centre of mass (with its sphere) and marker."""
    plant = scene.plant
    out = [(plant.EvalBodyPoseInWorld(plant_context, body).multiply(centre), reach) for body, centre, reach in scene.fixed]
    for i in range(1, plant.num_bodies()):
        body = plant.get_body(_body_index(i))
        X = plant.EvalBodyPoseInWorld(plant_context, body)
        out.append((X.translation(), 0.0))
        mass = body.default_mass()
        if math.isfinite(mass) and mass > 0:
            out.append((X.multiply(np.asarray(body.default_com(), float)), 0.0))
    for body, com, radius, _ in scene.coms:
        out.append((plant.EvalBodyPoseInWorld(plant_context, body).multiply(com), radius))
    return out


def _aim_camera(scene: _Scene, points: list[tuple[np.ndarray, float]], view_direction) -> None:
    """Camera on `view_direction` from the centre of everything the motion sweeps, at the distance where the
    swept box, projected on the view, fills it to 1 / FRAME_MARGIN; a floor under it (FLOOR_FACTOR x its
    horizontal extent, the grid scaled to it)."""
    from pydrake.geometry import Box, Rgba
    from pydrake.math import RigidTransform

    P = np.array([p for p, _ in points])
    pad = np.array([r for _, r in points]) + scene.link_radius_m
    lo, hi = (P - pad[:, None]).min(axis=0), (P + pad[:, None]).max(axis=0)
    centre = (lo + hi) / 2.0
    d = np.asarray(view_direction, float)
    d = d / np.linalg.norm(d)
    right = np.cross(-d, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-9 else np.array([0.0, -1.0, 0.0])
    up = np.cross(right, -d)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) - centre
    # default perspective camera: 75 deg vertical field of view, the horizontal one VIEW_ASPECT x as wide at least;
    # each corner of the swept box at depth w toward the camera and offsets u, v in the view needs a distance
    # D >= w + FRAME_MARGIN * max(|u| / A, |v|) / tan(fov / 2) to be inside the view
    tan = math.tan(math.radians(75.0 / 2.0))
    lateral = np.maximum(np.abs(corners @ right) / VIEW_ASPECT, np.abs(corners @ up))
    distance = max(float(np.max(corners @ d + FRAME_MARGIN * lateral / tan)), 5 * scene.link_radius_m / tan)
    half = float(np.max(lateral))
    scene.meshcat.SetCameraPose(centre + distance * d, centre)
    side = FLOOR_FACTOR * max(float(hi[0] - lo[0]), float(hi[1] - lo[1]), float(hi[2] - lo[2]) / 2)
    thick = 0.01 * side
    floor_z = float(lo[2]) - 2 * scene.link_radius_m
    scene.meshcat.SetObject(f"{MARKER_ROOT}/floor", Box(side, side, thick), Rgba(*RGBA_FLOOR))
    scene.meshcat.SetTransform(f"{MARKER_ROOT}/floor", RigidTransform([centre[0], centre[1], floor_z - thick / 2]))
    scene.meshcat.SetTransform("/Grid", RigidTransform([centre[0], centre[1], floor_z + 1e-4 * side]))
    scene.meshcat.SetProperty("/Grid", "scale", [side / 20.0] * 3)  # meshcat's grid: 20 x 20 in 40 cells
    scene.meshcat.SetProperty("/Axes", "visible", False)


def camera_direction(text: str) -> tuple[float, float, float]:
    """A --camera value: a name of CAMERAS, or 'AZ,EL' in degrees (azimuth from +x toward +y, elevation above the
    floor) -> a direction from the scene centre to the camera (world frame)."""
    key = str(text).strip().lower()
    if key in CAMERAS:
        return CAMERAS[key]
    parts = key.split(",")
    try:
        az, el = (float(x) for x in parts)
    except ValueError:
        raise ExoOptError(f"--camera {text!r}: give one of {', '.join(CAMERAS)} or AZ,EL in degrees "
                          "(e.g. 45,30)") from None
    if not (math.isfinite(az) and math.isfinite(el) and -90.0 < el < 90.0):
        raise ExoOptError(f"--camera {text!r}: the elevation must be a finite number of degrees in (-90, 90) and "
                          "the azimuth finite")
    a, e = math.radians(az), math.radians(el)
    return (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))


def subject_context(design, exo: bool = True) -> tuple:
    """(name, shape, X_W, rgba) of a seated subject's torso, head and seat for a human-worn design ([subject]):
    sized from its reference height by TORSO, the torso's top at the highest joint origin of the model at its
    default pose (the shoulder), medial of it toward the world origin (else toward +y: a right arm in the
    x-forward, y-left, z-up frame of the built-in designs). () for a design without a subject."""
    from pydrake.geometry import Box, Sphere
    from pydrake.math import RigidTransform

    if design.subject is None:
        return ()
    H = float(design.subject.reference_height_m)
    model = design.plant(exo)
    ctx = model.new_context()
    origins = np.array([model.plant.GetJointByName(n).frame_on_child().CalcPoseInWorld(ctx).translation()
                        for n in model.joint_names])
    shoulder = origins[np.argmax(origins[:, 2])]
    medial = -shoulder[:2]
    medial = medial / np.linalg.norm(medial) if np.linalg.norm(medial) > 0.05 else np.array([0.0, 1.0])
    width, depth, trunk = TORSO["shoulder_width"] * H, TORSO["depth"] * H, TORSO["trunk"] * H
    gap = 2 * model_link_radius_m(model.plant)  # clear of the arm's links
    c = shoulder[:2] + medial * (width / 2 + gap)
    yaw = math.atan2(medial[1], medial[0]) - math.pi / 2  # the torso's width along the medial direction
    from pydrake.math import RotationMatrix

    R = RotationMatrix.MakeZRotation(yaw)
    top = float(shoulder[2])
    seat_t, thigh, hip = TORSO["seat"] * H, TORSO["thigh"] * H, TORSO["hip_width"] * H
    forward = np.array([-medial[1], medial[0]]) if medial[1] >= 0 else np.array([medial[1], -medial[0]])
    seat_c = c + forward * (thigh / 2 - depth / 2)
    return (
        ("torso", Box(depth, width, trunk), RigidTransform(R, [c[0], c[1], top - trunk / 2]), RGBA_SKIN_CONTEXT),
        ("head", Sphere(TORSO["head_radius"] * H), RigidTransform([c[0], c[1], top + TORSO["head_above"] * H]),
         RGBA_SKIN_CONTEXT),
        ("seat", Box(thigh + depth / 2, max(hip, width * 0.9), seat_t),
         RigidTransform(R, [seat_c[0], seat_c[1], top - trunk - seat_t / 2]), RGBA_SEAT),
    )


def _check_clips(joint_names, clips: Sequence[Clip]) -> tuple[tuple[str, ...], tuple[Clip, ...]]:
    if not clips:
        raise ExoOptError("give at least one motion (clip) to play")
    out, names = [], None
    for c in clips:
        if not isinstance(c, Clip):
            raise ExoOptError(f"{c!r} is not a playback Clip")
        try:
            names, t, q = check_trajectory(joint_names, c.t, c.q)
        except ExoOptError as exc:
            raise ExoOptError(f"motion {c.name}: {exc}") from None
        tracks = []
        for tr in c.tracks:
            a, b = (np.asarray(x, dtype=float) for x in (tr.points_a_m, tr.points_b_m))
            if a.shape != (t.size, 3) or b.shape != (t.size, 3) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                raise ExoOptError(f"motion {c.name}: track {tr.name} needs finite (samples, 3) = ({t.size}, 3) "
                                  f"world points (m) at both ends; got {a.shape} and {b.shape}")
            if tr.radius_m is not None:
                _positive(tr.radius_m, f"track {tr.name} radius (m)")
            tracks.append(TrackMarker(tr.name, a, b, tr.radius_m))
        if len({tr.name for tr in tracks}) != len(tracks):
            raise ExoOptError(f"motion {c.name}: track names must be unique")
        loads = None
        if c.loads:
            loads = {}
            for name, x in c.loads.items():
                x = np.asarray(x, dtype=float)
                if x.shape != t.shape or not np.all(np.isfinite(x)):
                    raise ExoOptError(f"motion {c.name}: the load of drive {name} needs {t.size} finite values")
                loads[str(name)] = np.clip(x, 0.0, 1.0)
        out.append(Clip(c.name, t, q, tuple(tracks), loads))
    return names, tuple(out)


def _track_specs(clips: Sequence[Clip], markers: Sequence[Marker]) -> tuple[tuple[str, float | None], ...]:
    """(name, radius) of every track of the page, each once; a track keeps one radius across clips."""
    specs: dict[str, float | None] = {}
    for c in clips:
        for tr in c.tracks:
            if specs.get(tr.name, tr.radius_m) != tr.radius_m:
                raise ExoOptError(f"track {tr.name} has different radii in different motions")
            specs[tr.name] = tr.radius_m
    clash = set(specs) & {m.name for m in markers if isinstance(m, LineMarker)}
    if clash:
        raise ExoOptError(f"track and line marker names must differ: {', '.join(sorted(clash))}")
    return tuple(specs.items())


def _clip_frames(clip: Clip, fps: float | None, single: bool) -> tuple[float, np.ndarray, dict]:
    """(fps, q per frame, {track: (a, b) per frame}, {drive: load per frame}); several clips use one fixed rate."""
    if single:
        fps, times = frame_times(clip.t, fps)
    else:  # frame k at k / fps from the clip's start; the last frame is the clip's last sample
        n = max(1, math.ceil((clip.t[-1] - clip.t[0]) * fps - 1e-9)) if clip.t.size > 1 else 0
        times = np.minimum(clip.t[0] + np.arange(n + 1) / fps, clip.t[-1])
    q = _resample(clip.t, clip.q, times)
    tracks = {tr.name: (_resample(clip.t, tr.points_a_m, times), _resample(clip.t, tr.points_b_m, times))
              for tr in clip.tracks}
    loads = {name: _resample(clip.t, x[:, None], times)[:, 0] for name, x in (clip.loads or {}).items()}
    return fps, q, tracks, loads


def playback_clips_html(model_file, weld, joint_names: Sequence[str], clips: Sequence[Clip],
                        markers: Sequence[Marker] = (), title: str | None = None, visuals: str = "auto",
                        frames_per_second: float | None = None, view_direction=VIEW_DIRECTION, packages=(),
                        hold_s: float = HOLD_S, context=()) -> str:
    """The offline HTML animation (a string) of one or more motions (`Clip`s) of the model, played in turn.

    model_file: SDF or URDF path; weld: (parent, child[, 4x4 pose]) frame names to weld
    ('world' for the world frame); joint_names: the 1-DOF joints of every clip's q columns (others
    keep their default positions); markers: DriveMarker / LineMarker / SphereMarker (`design_markers`
    makes them from a design); visuals: auto (the model's own visual geometry, generated when it has
    none), model, generated, both or none; packages: (name, folder) pairs for package:// URIs.
    One clip plays as `playback_html`; several play at RESAMPLE_FPS (or frames_per_second), each
    holding its last pose `hold_s` s, and the caption lists when each starts.
    """
    model_file = Path(model_file)
    check_input_file(model_file, "model file", "give the path of an SDF or URDF file")
    visuals = check_visuals(visuals)
    d = _vec3(view_direction, "view direction")
    if np.linalg.norm(d) == 0:
        raise ExoOptError("view direction must not be zero")
    names, clips = _check_clips(joint_names, clips)
    markers = _check_markers(markers)
    specs = _track_specs(clips, markers)
    single = len(clips) == 1
    hold = 0.0 if single else float(hold_s)
    if not (math.isfinite(hold) and hold >= 0):
        raise ExoOptError(f"hold {hold_s!r} s must be a finite number >= 0")
    rate = frames_per_second if single else (RESAMPLE_FPS if frames_per_second is None
                                             else _positive(frames_per_second, "frames per second"))
    parts, fps = [], None
    for c in clips:
        fps, q, tracks, loads = _clip_frames(c, rate, single)
        parts.append((c, q, tracks, loads))
    load_names = tuple(dict.fromkeys(n for *_, loads in parts for n in loads))
    drives = {m.name for m in markers if isinstance(m, DriveMarker)}
    if set(load_names) - drives:
        raise ExoOptError(f"loads given for {', '.join(sorted(set(load_names) - drives))}: not drive markers of the page "
                          f"({', '.join(sorted(drives)) or 'none'})")
    total = sum(len(q) for _, q, *_ in parts) + (len(parts) - 1) * round(hold * fps)
    if total > MAX_FRAMES:
        raise ExoOptError(f"the motions need {total} frames at {fps:.4g} frames/s, more than {MAX_FRAMES}; "
                          "play fewer or shorter motions")
    scene = _build_scene(model_file, tuple(weld), tuple(packages), names, markers, specs, visuals, fps, tuple(context),
                         load_names)
    _check_joint_limits(scene.plant, names, clips, model_file)
    context = scene.diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyMutableContextFromRoot(context)
    points: list[tuple[np.ndarray, float]] = []
    scene.visualizer.StartRecording(True)
    recording = scene.meshcat.get_mutable_recording()  # lines and bodies share one animation
    stride = max(1, total // 200)  # camera framing from <= ~200 poses
    frame, starts = 0, []
    all_tracks = [name for name, _ in specs]
    shown: dict = {}  # drive -> the load level shown
    for n, (c, q, tracks, loads) in enumerate(parts):
        starts.append((frame / fps, c))
        hidden = [name for name in all_tracks if name not in tracks]
        held = round(hold * fps) if n < len(parts) - 1 else 0
        for k in range(len(q) + held):
            i = min(k, len(q) - 1)
            at = {name: (a[i], b[i]) for name, (a, b) in tracks.items()}
            _set_frame(scene, context, plant_context, q[i], frame, fps, points, at, hidden)
            _set_loads(scene, plant_context, {name: x[i] for name, x in loads.items()}, shown, (frame + 0.25) / fps)
            if frame % stride == 0 or k == len(q) - 1:
                points.extend(_scene_points(scene, plant_context))
            frame += 1
    scene.visualizer.StopRecording()
    recording.set_repetitions(1)  # play once, autoplay, and hold the last pose (clamp when finished)
    recording.set_autoplay(True)
    recording.set_clamp_when_finished(True)
    scene.visualizer.PublishRecording()
    c0, q0, tracks0, _ = parts[0]
    _set_frame(scene, context, plant_context, q0[0], None, fps, [],  # the scene at rest shows the first frame
               {name: (a[0], b[0]) for name, (a, b) in tracks0.items()}, [nm for nm in all_tracks if nm not in tracks0])
    _aim_camera(scene, points, d)
    text = scene.meshcat.StaticHtml()
    if single:
        duration = float(c0.t[-1] - c0.t[0])
        heading = title or f"{model_file.stem}: {len(q0)} frames, {duration:g} s"
    else:
        plan = "; ".join(f"{start:.1f} s {c.name}" for start, c in starts)
        heading = f"{title or model_file.stem} — {len(parts)} motions, starting at {plan}"
    return _with_title(text, heading, scene.legend)


def _check_joint_limits(plant, names: Sequence[str], clips: Sequence[Clip], model_file: Path) -> None:
    """Refuse a clip whose q leaves a joint's position limits in the model (a pose the model cannot take)."""
    for k, name in enumerate(names):
        joint = plant.GetJointByName(name)
        lo, hi = float(joint.position_lower_limits()[0]), float(joint.position_upper_limits()[0])
        tol = 1e-6 * max(1.0, abs(lo) if math.isfinite(lo) else 1.0, abs(hi) if math.isfinite(hi) else 1.0)
        for c in clips:
            col = np.asarray(c.q, float)[:, k]
            bad = np.flatnonzero((col < lo - tol) | (col > hi + tol))
            if bad.size:
                i = int(bad[0])
                raise ExoOptError(f"{c.name}: joint {name!r} reaches {col[i]:.6g} at t = {float(c.t[i]):.6g} s, outside "
                                  f"its limits [{lo:.6g}, {hi:.6g}] (rad or m) in {model_file.name}; give positions "
                                  "inside them")


def playback_html(model_file, weld, joint_names: Sequence[str], t, q, markers: Sequence[Marker] = (),
                  title: str | None = None, visuals: str = "auto", frames_per_second: float | None = None,
                  view_direction=VIEW_DIRECTION, packages=(), tracks: Sequence[TrackMarker] = (), context=(),
                  loads=None) -> str:
    """The offline HTML animation (a string) of trajectory (t s, q rad or m per joint) on the model.

    Arguments as `playback_clips_html` with one clip (t, q, its `tracks` and `loads`: drive marker name -> (N,)
    load in [0, 1], shown as the drive's colour).
    """
    return playback_clips_html(model_file, weld, joint_names, [Clip("motion", t, q, tuple(tracks), loads)], markers,
                               title, visuals, frames_per_second, view_direction, packages, context=context)


def _with_title(page: str, title: str, legend: str = LEGEND) -> str:
    """The page with its <title> and a caption box (title and legend) over the 3-D view."""
    safe = html.escape(title)
    caption = (f'<div id="exo-opt-caption" style="position:absolute;left:8px;top:8px;max-width:55vw;z-index:10;'
               f'font:12px sans-serif;background:rgba(255,255,255,0.75);padding:3px 6px;border-radius:4px">'
               f'<b>{safe}</b><details><summary style="font-size:11px;cursor:pointer">legend and controls</summary>'
               f'<span style="font-size:11px">{html.escape(legend)}</span></details></div>')
    page = page.replace("<title>Drake MeshCat</title>", f"<title>{safe}</title>", 1)
    return page.replace("<body>", f"<body>\n  {caption}", 1)


def write_playback_html(model_file, weld, joint_names: Sequence[str], t, q, out_path, markers: Sequence[Marker] = (),
                        title: str | None = None, visuals: str = "auto", frames_per_second: float | None = None,
                        view_direction=VIEW_DIRECTION, packages=(), tracks: Sequence[TrackMarker] = (), context=(),
                        loads=None) -> Path:
    """Write the offline HTML animation to out_path (temporary file + rename) and return the path.

    Arguments as `playback_html`; out_path is checked before anything is computed.
    """
    out = check_output_path(out_path, "output file")
    text = playback_html(model_file, weld, joint_names, t, q, markers, title, visuals, frames_per_second,
                         view_direction, packages, tracks, context, loads)
    return write_text_atomic(out, text)


# ---------------------------------------------------------------- a design's motions in one page

def design_clip(design, motion, exo: bool = True, samples: int = 201, tracks=None) -> Clip:
    """A Clip of a design's motion (exo_opt.design.MotionSpec) timed as `exo-opt torques` times it.

    tracks: None, or a function (joint names, q (N, joints)) -> TrackMarkers of the clip.
    """
    from .pipeline import motion_trajectory

    traj = motion_trajectory(design, motion, None, samples, None, exo)
    joints = design.plant(exo).joint_names
    return Clip(motion.name, traj.t, traj.q, tuple(tracks(joints, traj.q)) if tracks else ())


def design_playback_html(design, clips: Sequence[Clip], exo: bool = True, title: str | None = None,
                         markers: Sequence[Marker] | None = None, visuals: str = "auto",
                         view_direction=VIEW_DIRECTION) -> str:
    """One page playing `clips` (see `design_clip`) on a design's model, with its drives and payload, and for a
    human-worn design (a [subject]) the seated subject's torso, head and seat (`subject_context`)."""
    spec = design.spec(exo)
    return playback_clips_html(spec.file, tuple(("world", frame) for frame in spec.weld), design.plant(exo).joint_names,
                               clips, design_markers(design, exo) if markers is None else markers,
                               title or design.name, visuals, packages=spec.packages, view_direction=view_direction,
                               context=subject_context(design, exo))
