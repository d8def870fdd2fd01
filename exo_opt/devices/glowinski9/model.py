"""The 9-DOF arm exoskeleton of Głowiński et al. (2014), seed 001_ab6dbec3f0a6a0d3.txt.

The DH chain of Table 2 carries the human arm of Table 4 (upper arm, forearm, hand) and,
in the `exo` variant, the exoskeleton links and the actuators z2–z8 of Table 4. The seated
patient of Sect. 2.7 has the base (z0) and spine (z1) joints locked: they are fixed joints
in the SDF, leaving the 7 moving joints z2–z8.

Joint coordinates are anatomical angles, zero in the anatomical position (arm hanging along
the torso, elbow and wrist straight), with the signs of Table 1. The DH angle is
theta_i = sign_i * q_i + offset_i (Table 2 gives no offsets; they follow from putting the
DH zero pose, which has the upper arm abducted 90 deg and the elbow bent 90 deg, onto the
anatomical zero). World frame: x forward (anterior), y left, z up; gravity -z.

Assumptions and deviations (decided once here; reports/glowinski9 renders this list):
1. Timing: eq. (16) as printed cannot reach the end angle. The cosine profile's mean velocity is
   half its peak, so q_dot_max = dq/T stops halfway; we use q_dot_max = 2 dq/T and refuse motions
   whose peak exceeds the 3 rad/s cap of Sect. 2.6 or whose angles leave Table 1.
2. Base frame z0 is vertical (the base joint turns the trunk, +-45 deg, Table 2), x0 points
   to the right of the subject, y0 forward. d_b, a_2, d_2 are not given; with base and spine
   locked they only translate the shoulder and cannot change a joint torque, so they are 0.
   Table 2 gives no joint offsets: they follow from putting its zero pose (upper arm abducted
   90 deg, elbow bent 90 deg) onto the anatomical zero, theta_DH = +-q + offset.
3. Segment centres of mass at mid-length (Table 4 gives none). Mid-length reproduces the
   paper's 12.5 N·m at shoulder z4 with the arm straight forward (we get 12.44 N·m).
4. Table 1 ranges are the joint limits, read as coordinate ranges: shoulder flexion
   [-180, 80] deg (flexion negative), abduction [-180, 50] (abduction negative), shoulder
   rotation and forearm pronation/supination [-90, 90], wrist flexion [-90, 70], wrist
   deviation [-15, 40]. The elbow entry ("flexion -10, extension +145") cannot be anatomy as
   printed; we read it as the elbow's range with flexion positive, [-10, 145] deg. Table 2's
   elbow range (-90..+70) repeats the wrist's and is ignored.
5. Table 4's inertia tensors are taken as principal moments about the segment CoM with the
   Table's y element about the segment's long axis (the anatomical Y of Sect. 2.1 with the
   arm hanging), x about the anterior axis, z about the lateral axis. The hand's tensor
   (0.13, 0.82, 0.20)e-3 kg m^2 violates the triangle inequality (0.82 > 0.13 + 0.20), so no
   rigid body has it; we lower its largest moment to the sum of the other two (0.33e-3).
6. Exoskeleton links (upper arm, forearm, hand exo) are rods on the segment axis with CoM at
   their mid-length, measured from the proximal joint; the long-axis element of their
   tensors is the small one (0.01e-4), as in Table 4.
7. Actuator z_k drives the joint about axis z_k and sits on body k, the link before that joint
   (Fig. 6: "body k ... with mass (k+1)th actuator"), centred on its own axis at an axial
   offset of (segment radius + half its Table 4 length) to the lateral/outer side, with its
   smallest principal moment about its axis. Offsets: shoulder 0.10 m, elbow 0.075 m, forearm
   rotation 0.05 m distal of the elbow, wrist 0.065 m. The paper gives no positions. On its
   own axis an actuator's mass cannot load its own joint, but it loads the others: the z6
   drive's 0.05 m along the forearm adds 0.12-0.13 N·m to the variant-1 peaks at z4 and z5
   (0.5 % and 2 %), and the figures taken with the arm hanging come from the offsets alone
   (variant 2's z3 at A; variant 3's exo - arm differences at A, the z8 drive's moment).
8. Variant postures are ours where the text gives words only (each motion's source in
   glowinski9.toml says what the text gives). Variant 3's B is chosen with the forearm vertical
   because the text's z4 figures (11.9 N·m, 5.0 N·m above the arm alone) rule out a horizontal
   upper arm; the check of that posture is therefore partly circular.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import ExoOptError
from ...anthropometry import WINTER_LENGTH_FRACTION, WINTER_MASS_FRACTION
from ...sdf_writer import joint_xml, link_xml, model_xml, pose_from_transform

SEED = "001_ab6dbec3f0a6a0d3.txt"
DEG = np.pi / 180.0

# Table 4, 001_ab6dbec3f0a6a0d3.txt: length (m), mass (kg), principal inertia (kg m^2) as printed (x, y, z)
UPPER_ARM_M, FOREARM_M, HAND_M = 0.3132, 0.2808, 0.1942  # l_u, l_f, l_w of Table 2
SEGMENTS = {
    "upper_arm": (UPPER_ARM_M, 2.17, (5.13e-3, 1.77e-3, 5.75e-3)),
    "forearm": (FOREARM_M, 1.30, (1.50e-3, 1.63e-3, 3.13e-3)),
    "hand": (HAND_M, 0.49, (0.13e-3, 0.82e-3, 0.20e-3)),
}
EXO_LINKS = {
    "upper_arm_exo": (0.28, 0.5, (3.29e-4, 0.01e-4, 3.29e-4)),
    "forearm_exo": (0.24, 0.50, (3.29e-4, 0.01e-4, 3.29e-4)),
    "hand_exo": (0.10, 0.20, (15.3e-5, 0.02e-5, 15.3e-5)),
}
# actuator: (length m, mass kg, principal moments sorted small-first: axial, transverse, transverse)
ACTUATORS = {
    "z2": (0.081, 2.14, (1.46e-3, 4.25e-3, 4.25e-3)),
    "z3": (0.081, 2.14, (1.46e-3, 4.25e-3, 4.25e-3)),
    "z4": (0.081, 2.14, (1.46e-3, 4.25e-3, 4.25e-3)),
    "z5": (0.0589, 0.57, (0.13e-3, 1.65e-3, 1.65e-3)),
    "z6": (0.0589, 0.24, (0.03e-3, 0.08e-3, 0.08e-3)),
    "z7": (0.0589, 0.24, (0.03e-3, 0.08e-3, 0.08e-3)),
    "z8": (0.0589, 0.24, (0.03e-3, 0.08e-3, 0.08e-3)),
}


@dataclass(frozen=True)
class DhJoint:
    """One row of Table 2 plus the anatomical coordinate it is driven by."""

    axis: str  # z_{i-1}: the joint's axis label in the paper
    name: str  # SDF joint name
    alpha_deg: float
    a: float
    d: float
    sign: int  # theta = sign * q + offset
    offset_deg: float
    lower_deg: float  # Table 1
    upper_deg: float
    moving: bool = True


# Table 2, 001_ab6dbec3f0a6a0d3.txt (rows 1..9); limits from Table 1 (assumption 4)
DH_TABLE = (
    DhJoint("z0", "z0_base", 90.0, 0.0, 0.0, 1, 0.0, -45.0, 45.0, moving=False),
    DhJoint("z1", "z1_spine", -90.0, 0.0, 0.0, 1, 0.0, -15.0, 15.0, moving=False),
    DhJoint("z2", "z2_shoulder_rotation", 90.0, 0.0, 0.0, 1, 0.0, -90.0, 90.0),
    DhJoint("z3", "z3_shoulder_abduction", 90.0, 0.0, 0.0, -1, -90.0, -180.0, 50.0),
    DhJoint("z4", "z4_shoulder_flexion", 0.0, UPPER_ARM_M, 0.0, 1, 0.0, -180.0, 80.0),
    DhJoint("z5", "z5_elbow_flexion", 90.0, 0.0, 0.0, -1, 90.0, -10.0, 145.0),
    DhJoint("z6", "z6_forearm_pronation", -90.0, 0.0, FOREARM_M, 1, 0.0, -90.0, 90.0),
    DhJoint("z7", "z7_wrist_flexion", -90.0, 0.0, 0.0, 1, -90.0, -90.0, 70.0),
    DhJoint("z8", "z8_wrist_deviation", 0.0, HAND_M, 0.0, 1, 0.0, -15.0, 40.0),
)
LINKS = ("torso", "trunk", "shoulder_link2", "shoulder_link3", "shoulder_link4",
         "upper_arm_link5", "elbow_link6", "forearm_link7", "wrist_link8", "hand_link9")  # body i = DH frame i
MOVING = tuple(j for j in DH_TABLE if j.moving)
JOINT_NAMES = tuple(j.name for j in MOVING)
AXIS_OF_JOINT = {j.name: j.axis for j in MOVING}
JOINT_OF_AXIS = {j.axis: j.name for j in MOVING}
DURATION_S = 2.0  # Sect. 2.7: "The time of movement was 2 s."

# Where each actuator sits: body index k (DH frame k), axial offset (m) along +-z_k (assumption 7)
ACTUATOR_SITES = {
    "z2": (2, +0.10),
    "z3": (3, -0.10),
    "z4": (4, -0.10),
    "z5": (5, -0.075),
    "z6": (6, +0.05),
    "z7": (7, -0.065),
    "z8": (8, +0.065),
}
# ... and where that puts it on the subject in the anatomical position (the reports quote these words)
ACTUATOR_SITE_WORDS = {
    "z2": "above the shoulder on the vertical axis",
    "z3": "in front of the shoulder on the antero-posterior axis",
    "z4": "lateral of the shoulder on the flexion axis",
    "z5": "lateral of the elbow",
    "z6": "on the forearm axis, distal of the elbow",
    "z7": "lateral of the wrist",
    "z8": "on the dorsal side of the wrist",
}


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Eq. (3), 001_ab6dbec3f0a6a0d3.txt: Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def forward_kinematics(q_rad) -> list[np.ndarray]:
    """World poses of DH frames 0..9 for the 7 anatomical angles (rad), eq. (4); the test oracle."""
    q = dict(zip(JOINT_NAMES, np.asarray(q_rad, dtype=float)))
    T = BASE_POSE.copy()
    frames = [T]
    for j in DH_TABLE:
        theta = j.sign * q.get(j.name, 0.0) + j.offset_deg * DEG
        T = T @ dh_matrix(theta, j.d, j.a, j.alpha_deg * DEG)
        frames.append(T)
    return frames


# Base frame 0 in the world (assumption 2): x0 = right = -y_world, y0 = forward = x_world, z0 = up.
BASE_POSE = np.array([[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _segment_parts(exo: bool, mass_scale: float = 1.0, length_scale: float = 1.0):
    """(link name, DH body, mass, CoM in body frame, 3x3 inertia in body frame) of every mass.

    mass_scale / length_scale scale the human segments of Table 4 (inertia by mass x length^2);
    the exoskeleton links follow the segment lengths (telescopic, same mass), the actuators are
    unchanged. Both 1 gives Table 4 (the SDF).
    """
    layout = _segment_layout(length_scale)
    parts = []
    groups = [(SEGMENTS, mass_scale)] + ([(EXO_LINKS, 1.0)] if exo else [])
    for group, m_scale in groups:
        for name, (length, mass, moments) in group.items():
            seg = name.replace("_exo", "")
            body, axis, seg_len = layout[seg]
            length *= length_scale
            # exo rods start at the proximal joint (assumption 6): CoM at length/2 from it
            com = axis * (seg_len - length / 2.0)
            Ix, Iy, Iz = (m_scale * length_scale**2 * I for I in moments)
            if name == "hand":  # assumption 5: lower the largest moment to the sum of the others
                Iy = min(Iy, Ix + Iz)
            parts.append((name, body, mass * m_scale, tuple(com), _inertia_with_long_axis(axis, Iy, (Ix, Iz))))
    if exo:
        for k, (length, mass, (axial, t1, t2)) in ACTUATORS.items():
            body, offset = ACTUATOR_SITES[k]
            z = np.array([0.0, 0.0, 1.0])
            parts.append((f"actuator_{k}", body, mass, tuple(z * offset), _inertia_with_long_axis(z, axial, (t1, t2))))
    return parts


def _segment_layout(length_scale: float = 1.0) -> dict[str, tuple[int, np.ndarray, float]]:
    """segment -> (DH body, unit long axis in the body frame pointing from its origin to the proximal joint, length m).

    Upper arm on body 5 (origin at the elbow, segment along -x5); forearm on body 7 (origin at
    the wrist, segment along +y7, since z6 = -y7); hand on body 9 (origin at the hand tip, -x9).
    """
    return {
        "upper_arm": (5, np.array([-1.0, 0.0, 0.0]), UPPER_ARM_M * length_scale),
        "forearm": (7, np.array([0.0, 1.0, 0.0]), FOREARM_M * length_scale),
        "hand": (9, np.array([-1.0, 0.0, 0.0]), HAND_M * length_scale),
    }


# Visual geometry (for looking at only; no mass): see `part_visuals`
MIN_DRAWN_RADIUS_M = 0.006  # thinner rods are drawn at this radius so they show through the translucent arm


def part_visuals(name: str) -> tuple:
    """The visual shapes (exo_opt.sdf_writer.Visual) of one part of `_segment_parts`, in its link frame.

    Human segments: a capsule from the distal to the proximal joint, radius that of a solid cylinder
    with the segment's Table 4 mass and long-axis moment, r = sqrt(2 I_y / m) (upper arm 40 mm,
    forearm 50 mm, hand 37 mm with the lowered moment of assumption 5). Exoskeleton rods: the rod of
    assumption 6 from the proximal joint over its Table 4 length; the same formula gives 1.4-2 mm,
    drawn at MIN_DRAWN_RADIUS_M. Actuators: a cylinder of Table 4's length on the joint axis at the
    site of assumption 7, radius from its mass and axial moment (z2-z4 37 mm, z5 21 mm, z6-z8 16 mm).
    """
    from ...sdf_writer import solid_cylinder_radius, visual_along_axis, visual_between

    if name.startswith("actuator_"):
        k = name.removeprefix("actuator_")
        length, mass, (axial, _, _) = ACTUATORS[k]
        _, offset = ACTUATOR_SITES[k]
        return (visual_along_axis(f"{name}_visual", (0.0, 0.0, offset), (0.0, 0.0, 1.0),
                                  solid_cylinder_radius(mass, axial), length, "drive"),)
    seg = name.replace("_exo", "")
    _, axis, seg_len = _segment_layout()[seg]
    length, mass, (_, I_long, _) = (EXO_LINKS if name.endswith("_exo") else SEGMENTS)[name]
    if name == "hand":
        I_long = min(I_long, SEGMENTS["hand"][2][0] + SEGMENTS["hand"][2][2])  # assumption 5
    radius = solid_cylinder_radius(mass, I_long)
    if name.endswith("_exo"):
        return (visual_between(f"{name}_visual", axis * seg_len, axis * (seg_len - length),
                               max(radius, MIN_DRAWN_RADIUS_M), "exo", "cylinder"),)
    return (visual_between(f"{name}_visual", np.zeros(3), axis * seg_len, radius, "human"),)


def _inertia_with_long_axis(axis: np.ndarray, I_long: float, I_transverse: tuple[float, float]) -> np.ndarray:
    """Diagonal inertia in the body frame with I_long about the body axis parallel to `axis`."""
    k = int(np.argmax(np.abs(axis)))
    others = [i for i in range(3) if i != k]
    diag = np.zeros(3)
    diag[k] = I_long
    diag[others[0]], diag[others[1]] = I_transverse
    return np.diag(diag)


def sdf_text(exo: bool = True) -> str:
    """SDFormat of the seated arm (exo=False) or arm + exoskeleton (exo=True)."""
    body = ""
    # link poses: body i relative to body i-1 is A_i at q = 0 (theta = offset_i)
    body += link_xml(LINKS[0], 0.0, pose=pose_from_transform(BASE_POSE))
    body += joint_xml("world_weld", "fixed", "world", LINKS[0])
    for i, j in enumerate(DH_TABLE, start=1):
        A = dh_matrix(j.offset_deg * DEG, j.d, j.a, j.alpha_deg * DEG)
        body += link_xml(LINKS[i], 0.0, pose=pose_from_transform(A), relative_to=LINKS[i - 1])
        kind = "revolute" if j.moving else "fixed"
        body += joint_xml(
            j.name, kind, LINKS[i - 1], LINKS[i], relative_to=LINKS[i - 1],
            axis=(0.0, 0.0, float(j.sign)), axis_expressed_in=LINKS[i - 1],
            lower=j.lower_deg * DEG, upper=j.upper_deg * DEG,
        )
    for name, b, mass, com, inertia in _segment_parts(exo):
        body += link_xml(name, mass, com=com, inertia=inertia, relative_to=LINKS[b], visuals=part_visuals(name))
        body += joint_xml(f"{name}_weld", "fixed", LINKS[b], name, relative_to=LINKS[b])
    kind = "with exoskeleton (Table 4 exo links and actuators z2-z8)" if exo else "human arm only"
    return model_xml(
        "glowinski9_exo" if exo else "glowinski9_arm",
        body,
        f"Generated by exo_opt.devices.glowinski9.sdf_text(exo={exo}); do not edit. "
        f"Seated 9-DOF arm exoskeleton of {SEED}, {kind}.",
    )


# ---------------------------------------------------------------- motions (Sect. 3, Fig. 9-11)

@dataclass(frozen=True)
class Motion:
    """A rest-to-rest motion: start and end anatomical angles (deg) per joint, 2 s cosine timing."""

    name: str
    description: str
    start_deg: dict
    end_deg: dict
    source: str
    duration_s: float = DURATION_S


MOTIONS = {
    "variant1": Motion(
        "variant1",
        "A: arm hanging, elbow bent 90 deg (forearm forward) -> B: arm straight forward, horizontal",
        {"z4_shoulder_flexion": 0.0, "z5_elbow_flexion": 90.0},
        {"z4_shoulder_flexion": -90.0, "z5_elbow_flexion": 0.0},
        "Sect. 3, Fig. 9: 'from position A, where arm was bent at the elbow to position B, where hand was "
        "straight forward'; only z4 and z5 move ('angles theta4, theta5 ... only'); 'maximum angular velocity "
        "in shoulder and the elbow flexion was about 90 deg/s' = 2*90 deg/2 s for the cosine profile.",
    ),
    "variant2": Motion(
        "variant2",
        "A: arm straight down -> B: upper arm lateral and horizontal, elbow bent 90 deg, hand up along the spine axis",
        {},
        {"z2_shoulder_rotation": -90.0, "z4_shoulder_flexion": -90.0, "z5_elbow_flexion": 90.0},
        "Sect. 3, Fig. 10: 'from position A where arm is straight down along torso, to position B where hand is "
        "directed along the axis of the spine with the elbow bent'; the text plots the shoulder z2 angle and the "
        "elbow, and puts the largest torque in z4 'during flexion': shoulder rotation z2 -90, z4 -90 and elbow 90 "
        "deg raise the upper arm sideways with the forearm vertical (peaks 90 deg/s).",
    ),
    "variant3": Motion(
        "variant3",
        "A: arm straight down -> B: hand raised forward-right, hand centre 0.2 m above the shoulder",
        {},
        {"z2_shoulder_rotation": -45.0, "z4_shoulder_flexion": -55.0, "z5_elbow_flexion": 125.0},
        "Sect. 3, Fig. 11: 'from position A, where arm is straight down along torso to position B, where hand is "
        "directed in the forward-right side of torso about 0.2 m higher than shoulder'. No angles are given. "
        "z2 = -45 deg turns the flexion plane to forward-right. The text adds that z4 needs 11.9 N·m with the "
        "exoskeleton, 5.0 N·m more than the arm alone (so about 6.9 N·m): a horizontal upper arm alone already "
        "needs at least 8.8 N·m, so the upper arm must be well below horizontal. We take the forearm vertical: "
        "flexion 55 deg and elbow 125 deg put the hand centre 0.198 m above the shoulder.",
    ),
}


# ---------------------------------------------------------------- subjects of other sizes

# By Winter's fractions (exo_opt.anthropometry; Winter is reference [1] of the seed and the source
# of its Table 4) the arm is 0.050 of body mass and 0.440 of height, so Table 4's arm (3.96 kg,
# 0.788 m) is that of a 79.2 kg, 1.79 m subject; another subject scales Table 4 uniformly.
ARM_MASS_FRACTION = sum(WINTER_MASS_FRACTION.values())
ARM_LENGTH_FRACTION = sum(WINTER_LENGTH_FRACTION.values())
REFERENCE_BODY_MASS_KG = sum(m for _, m, _ in SEGMENTS.values()) / ARM_MASS_FRACTION
REFERENCE_HEIGHT_M = sum(L for L, _, _ in SEGMENTS.values()) / ARM_LENGTH_FRACTION
LENGTH_JOINTS = {"z4_shoulder_flexion": "a", "z6_forearm_pronation": "d", "z8_wrist_deviation": "a"}  # l_u, l_f, l_w


def check_subject(body_mass_kg: float, height_m: float) -> None:
    """Refuse a non-physical subject (adult-range bounds; the scaling is uniform, not a regression)."""
    if not (np.isfinite(body_mass_kg) and 20.0 <= body_mass_kg <= 250.0):
        raise ExoOptError(f"body mass {body_mass_kg} kg is outside 20-250 kg; give the subject's mass in kg")
    if not (np.isfinite(height_m) and 1.0 <= height_m <= 2.3):
        raise ExoOptError(f"height {height_m} m is outside 1.0-2.3 m; give the subject's height in metres")


def set_subject(plant, context, body_mass_kg: float, height_m: float, exo: bool = True) -> None:
    """Scale the arm of Table 4 to a subject in the Context: segment inertias and the DH lengths.

    No re-parsing: masses, CoMs and inertias go into the bodies' spatial inertias, and the
    lengths l_u, l_f, l_w into the poses of the joints' child frames.
    """
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    check_subject(body_mass_kg, height_m)
    s_m, s_L = body_mass_kg / REFERENCE_BODY_MASS_KG, height_m / REFERENCE_HEIGHT_M
    for name, _body, mass, com, I in _segment_parts(exo, s_m, s_L):
        plant.GetBodyByName(name).SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
            mass, np.asarray(com), RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])))
    for j in DH_TABLE:
        if j.name in LENGTH_JOINTS:
            a, d = (j.a * s_L, j.d) if LENGTH_JOINTS[j.name] == "a" else (j.a, j.d * s_L)
            A = dh_matrix(j.offset_deg * DEG, d, a, j.alpha_deg * DEG)
            plant.GetJointByName(j.name).frame_on_child().SetPoseInParentFrame(context, RigidTransform(np.linalg.inv(A)))


# ---------------------------------------------------------------- the packaged design file

DESIGN_FILE = Path(__file__).resolve().parent / "glowinski9.toml"
SDF_FILES = {True: DESIGN_FILE.with_name("glowinski9_exo.sdf"), False: DESIGN_FILE.with_name("glowinski9_arm.sdf")}


def load(exo: bool = True):
    """The plant (exo_opt.model.Plant) of the generated SDF: arm + exoskeleton, or the arm alone."""
    from ...model import load_sdf

    return load_sdf(SDF_FILES[exo])


def design_text() -> str:
    """The packaged design file glowinski9.toml (format: exo_opt.design), generated from the tables above."""
    from ...files import dumps_toml

    doc = {
        "design": {
            "name": "glowinski9",
            "description": "9-DOF arm exoskeleton of Glowinski et al. (2014), seated: base and spine welded, "
                           "7 moving joints z2-z8, anatomical joint angles (Table 1 signs)",
            "source": f"{SEED}: DH chain of Table 2, masses and inertias of Table 4, ranges of Table 1, "
                      "motions of Sect. 3 (Fig. 9-11); assumptions in exo_opt/devices/glowinski9/model.py",
        },
        "model": {"file": "glowinski9_exo.sdf", "file_without_exo": "glowinski9_arm.sdf"},
        # Sect. 2.6: "the peak of angular velocity ... lower than 3 rad/s"
        "limits": {"max_velocity_rad_s": 3.0},
        # issue 20: every drive must move its joint at the seed's 3 rad/s cap (Sect. 2.6) while giving the joint's
        # worst holding torque over its range, not only the three listed motions (exo_opt.actuators.requirements)
        "requirements": {"min_speed_rad_s": 3.0},
        # a therapy session (issue 20; the seed gives none, so every number is an ASSUMPTION): each variant out,
        # held 5 s at its end pose, back, then 5 s of rest with the limb supported; the round repeated 10 times
        "sessions": [{"name": "therapy", "repeat": 10,
                      "description": "each variant out, hold 5 s, back, rest 5 s; 10 rounds",
                      "source": "ASSUMED (issue 20): the seed (Sect. 3) gives single motions, no session",
                      "steps": [step for m in MOTIONS for step in (
                          {"motion": m}, {"hold_s": 5.0}, {"motion": m, "reversed": True}, {"rest_s": 5.0})]}],
        # actuator z_k drives joint z_k; the SDF's actuator body is the drive (assumption 7)
        "actuators": [{"joint": JOINT_OF_AXIS[k], "label": k, "drive_body": f"actuator_{k}"} for k in ACTUATORS],
        "motions": [{"name": m.name, "duration_s": m.duration_s, "description": m.description, "source": m.source,
                     "start_deg": dict(m.start_deg), "end_deg": dict(m.end_deg)} for m in MOTIONS.values()],
        # Winter's fractions: Table 4's arm is that of a REFERENCE_BODY_MASS_KG, REFERENCE_HEIGHT_M subject
        "subject": {"reference_body_mass_kg": REFERENCE_BODY_MASS_KG, "reference_height_m": REFERENCE_HEIGHT_M,
                    "segments": list(SEGMENTS), "telescopic": list(EXO_LINKS),
                    "length_joints": list(LENGTH_JOINTS)},
    }
    return dumps_toml(doc, header=(
        "Generated by exo_opt.devices.glowinski9.model.design_text(); do not edit (exo-opt models --write).\n"
        f"The built-in design `glowinski9`: the seated arm exoskeleton of {SEED}."))


@functools.lru_cache(maxsize=1)
def design():
    """The packaged glowinski9 design (exo_opt.design.Design), loaded once."""
    from ...design import load_design

    return load_design(DESIGN_FILE)


def torques_for_motion(name: str, exo: bool = True, **kwargs):
    """Torques (TorqueSeries) of a packaged motion through the design pipeline (exo_opt.pipeline.torques)."""
    from ...pipeline import torques

    d = design()
    return torques(d, d.motion(name), exo=exo, **kwargs)
