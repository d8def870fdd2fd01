"""Design files: one TOML file describes one exoskeleton design for every engine of the toolkit.

```toml
[design]                       # optional metadata
name = "my_arm"
description = "..."
source = "..."                 # where the numbers come from

[model]
file = "arm.urdf"              # SDF or URDF, relative to this file; package:// URIs resolved
weld = ["base_link"]           # frames welded to the world (default: none)
gravity_m_s2 = [0, 0, -9.81]   # optional
file_without_exo = "arm_only.sdf"   # optional: the human arm alone, for with/without comparisons
packages = { my_robot = "meshes_root" }   # optional, extra package:// folders

[limits]                       # optional
max_velocity_rad_s = 3.0       # speed cap of every timing law (and of the model's own joint limits)
passive_torque_tolerance_Nm = 1e-6

[[actuators]]
joint = "shoulder"
label = "z4"                   # optional short name (default: the joint)
site = "base_link"             # body that carries the drive's mass (default: the joint's parent)
offset_m = [0, 0.05, 0]        # drive's centre of mass in the site frame (default: the joint origin)
mass_kg = 0.5                  # optional: drive mass used before sizing (default 0)
# or: drive_body = "motor_link" — a body of the model that is the drive (its mass is replaced by
# the selected drive's mass, its CoM and unit inertia kept)

[[motions]]
name = "raise"
duration_s = 2.0
start_deg = { shoulder = 0, elbow = 0 }     # revolute joints in deg; prismatic joints: start_mm
end_deg = { shoulder = 90, elbow = 45 }
timing = "cosine"              # optional: cosine | minjerk | toppra | ruckig | optimal | kinopt, with
max_acceleration_rad_s2 = 5    # its limits: max_velocity_rad_s, max_acceleration_rad_s2,
                               # max_jerk_rad_s3, max_torque_Nm = { joint = N·m }
objective = "effort"           # optimal only: effort (default) or jerk
description = "..."            # optional
source = "..."                 # optional
via_deg = [ { shoulder = 45, elbow = 10 } ]   # optional via-points (every moving joint), minjerk/toppra/optimal
via_time_s = [0.8]             # optional: when (default: the law's choice)

[[motions]]                    # a recorded motion (exo_opt.motion.recorded): a file instead of start/end
name = "drink"
file = "drink.mot"             # OpenSim .mot/.sto or CSV with units in the header, relative to this file
columns = { shoulder = "r_shoulder_elev", elbow = "r_elbow_flex" }
scale = { shoulder = -1 }      # optional, per joint: q = scale·q_file + offset_deg
offset_deg = { elbow = 0 }
time_range_s = [0.5, 4.0]      # optional crop; filter_hz = 6 (default); retime = false (default)

[payload]                      # optional
body = "lower_link"
mass_kg = 1.0
offset_m = [0, 0, -0.3]

[subject]                      # optional: how a subject of another body mass and height maps on
reference_body_mass_kg = 79.2  # the subject the model's human segments represent
reference_height_m = 1.79
segments = ["upper_arm"]       # human bodies: mass with body mass, lengths with height (inertia m·L²)
telescopic = ["upper_arm_exo"] # exoskeleton bodies that follow the segment lengths (mass kept)
length_joints = ["elbow"]      # joints whose frame offsets scale with height

[catalog]                      # optional: the catalogs `size` uses (default: the packaged one)
files = ["packaged", "my_drives.toml"]   # merged; "packaged" = the packaged catalog

[requirements]                 # optional, what `size` asks beyond the motions (exo_opt.actuators.requirements)
min_speed_rad_s = 3.0          # reach 3 rad/s while giving the worst holding torque over the range
hold_range = true              # hold that torque continuously
min_peak_torque_Nm = 2.0
max_backdrive_torque_Nm = 1.0  # transparency: torque that back-drives the drive at the output
max_reflected_inertia_ratio = 5.0   # J·N² over the limb's own least inertia at the joint
backdrivable = true            # gearhead reverse efficiency 2 − 1/η > 0
spring_failure = "hold"        # design-wide (not per joint): size --springs auto refuses a design whose drive
                               # cannot hold the arm if a spring breaks ("flag", the default: reports it)
[requirements.z8]              # per joint (label or joint name): its own values replace the global ones
min_speed_rad_s = 2.0

[drive]                        # optional: drive options of `size` (exo_opt.actuators.drive ASSUMPTIONS, CONSTRAINTS)
max_ratio = 150                # for every joint; [drive.z8] for one joint; the command-line options replace them
[drive.z8]
max_ratio = 300

[[sessions]]                   # optional: a therapy session `size --session therapy` sizes for
name = "therapy"
repeat = 10                    # the steps, repeated (RMS over one period)
steps = [{ motion = "raise" }, { hold_s = 5 }, { motion = "raise", reversed = true }, { rest_s = 10 }]

[[springs]]                    # optional: parallel springs (exo_opt.springs.parallel), on actuated joints
kind = "torsion"               # a torsion spring at the joint: tau = -k (q - neutral)
joint = "shoulder"             # joint name or actuator label
stiffness_Nm_per_rad = 5.0     # or part = "ID" (a spring catalog row: rate, limits, mass)
neutral_deg = -30              # or preload_Nm (the spring's torque at q = 0)
mass_kg = 0.05                 # carried at the joint's drive site
max_deflection_deg = 180       # limits checked at every sample (max_torque_Nm too)
stiffness_range_Nm_per_rad = [0, 20]   # optional bounds for `size --springs auto`; neutral_range_deg too

[[springs]]
kind = "zfl"                   # zero-free-length extension spring, joint's parent body <-> child body
joint = "elbow"
stiffness_N_per_mm = 1.88
parent_point_m = [0, 0.05, 0]  # in the parent body's frame
child_point_m = [0.2, 0, 0]    # in the child body's frame
max_extension_mm = 300         # max_force_N too
parent_radius_range_mm = [0, 80]   # optional bounds for --springs auto (distances from the joint axis);
child_radius_range_mm = [0, 300]   # with stiffness_range_N_per_mm

[spring_catalog]               # optional: your spring rows beside the packaged ones (exo_opt/springs/catalog.py)
file = "my_springs.toml"
```

Joints named in no motion stay at their default positions. Joints without an `[[actuators]]`
entry are passive: a motion that needs more than `passive_torque_tolerance_Nm` there is
refused. Every error names the file, the key and the value. SI inside; degrees and mm only in
the keys that say so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping


from .errors import ExoOptError
from .files import read_toml, resolve_path
from .model import MAX_BODY_MASS_KG, AddedBody, ModelSpec, Plant, body_names, load_plant
from .motion import timing as tm
from .motion.timing import TIMINGS, Timing
from .sizing_quantities import ASSUMPTIONS, CONSTRAINTS, DESIGN_QUANTITIES, KEYS, QUANTITIES

DEG = math.pi / 180.0
# [[motions]] keys of a recorded motion (exo_opt.motion.recorded); `file` makes a motion a recording
RECORDED_KEYS = ("file", "columns", "offset_deg", "scale", "time_range_s", "filter_hz", "retime")
DEFAULT_PASSIVE_TOLERANCE_NM = 1e-6
# a drive or payload this far from its body is a typo, not a design (m)
MAX_OFFSET_M = 5.0
MAX_PART_MASS_KG = MAX_BODY_MASS_KG


MAX_LINEAR_VELOCITY_M_S = 100.0  # [limits] max_velocity_m_s: far beyond any exoskeleton slider

@dataclass(frozen=True)
class Actuator:
    """An actuated joint and the body that carries its drive's mass."""

    joint: str
    label: str
    drive_body: str  # body whose mass is the drive's (a model body, or one this design adds)
    site: str  # the body the drive sits on
    offset_m: tuple[float, float, float]  # drive CoM in the site frame (added drive bodies)
    mass_kg: float  # drive mass before sizing (model body: its own mass in the model file)
    added: bool  # True: the toolkit adds `drive_body` as a point mass at site + offset


@dataclass(frozen=True)
class MotionSpec:
    """A rest-to-rest motion: start and end positions (SI: rad or m) of the joints it names."""

    name: str
    start: Mapping[str, float]
    end: Mapping[str, float]
    duration_s: float
    timing: Timing | None = None  # None: the cosine law
    description: str = ""
    source: str = ""
    start_deg: Mapping[str, float] = field(default_factory=dict)  # as written (boundary units), for reports
    end_deg: Mapping[str, float] = field(default_factory=dict)
    via: tuple[Mapping[str, float], ...] = ()  # via-points (rad) between start and end, each naming every moving joint
    via_time_s: tuple[float, ...] | None = None  # when the motion passes each via-point (None: the law's choice)
    recording: Any = None  # exo_opt.motion.recorded.Recording of a [[motions]] file = ... (start/end: its ends)


@dataclass(frozen=True)
class Payload:
    body: str
    mass_kg: float
    offset_m: tuple[float, float, float]


@dataclass(frozen=True)
class SubjectScaling:
    """How a subject of body mass M and height H maps onto the model (uniform scaling)."""

    reference_body_mass_kg: float
    reference_height_m: float
    segments: tuple[str, ...]
    telescopic: tuple[str, ...] = ()
    length_joints: tuple[str, ...] = ()


# [[sessions]]: the duty a drive must survive (exo_opt.actuators.session sizes over it)
MAX_STEP_S = 3600.0  # a hold or rest of more than an hour is no step of a session
MAX_REPEAT = 10_000


@dataclass(frozen=True)
class SessionStep:
    """One step: kind "motion" (motion name, reversed), "hold" or "rest" (seconds)."""

    kind: str
    motion: str = ""
    reversed: bool = False
    seconds: float = 0.0

    def describe(self) -> str:
        if self.kind == "motion":
            return f"{self.motion}{' reversed' if self.reversed else ''}"
        return f"{self.kind} {self.seconds:g} s"


@dataclass(frozen=True)
class SessionSpec:
    """A validated session: its steps (one period) repeated `repeat` times."""

    name: str
    steps: tuple[SessionStep, ...]
    repeat: int = 1
    description: str = ""
    source: str = ""

    def describe(self) -> str:
        return f"{' → '.join(s.describe() for s in self.steps)}, × {self.repeat}"


# [requirements]: what each joint's drive must do beyond the motions (exo_opt.actuators.requirements checks it)
@dataclass(frozen=True)
class Requirements:
    """One joint's capability and transparency requirements (None / False: not required); SI."""

    min_speed_rad_s: float | None = None
    hold_range: bool = False
    min_peak_torque_Nm: float | None = None
    max_backdrive_torque_Nm: float | None = None
    max_reflected_inertia_ratio: float | None = None
    backdrivable: bool = False

    def __post_init__(self):
        for q in QUANTITIES:
            if getattr(self, q.name) is not None:
                object.__setattr__(self, q.name, q.check(getattr(self, q.name)))

    @property
    def needs_hold(self) -> bool:
        return bool(self.min_speed_rad_s) or self.hold_range

    def is_empty(self) -> bool:
        return self == Requirements()

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in KEYS if getattr(self, k) not in (None, False)}


PACKAGED_NAME = "packaged"  # in a [catalog] list (and size --catalog): the packaged catalog


@dataclass(frozen=True)
class Design:
    """A validated design file."""

    path: Path
    name: str
    description: str
    source: str
    model: ModelSpec
    model_without_exo: ModelSpec | None
    actuators: tuple[Actuator, ...]
    motions: tuple[MotionSpec, ...]
    payload: Payload | None
    max_velocity_rad_s: float | None  # [limits]: revolute joints
    passive_tolerance_Nm: float
    subject: SubjectScaling | None
    # [requirements]: "*" (every joint) and actuator label -> {key: value} (KEYS)
    requirements: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    sessions: tuple = ()  # [[sessions]]: SessionSpec, their motions checked
    catalog: tuple[str, ...] = ()  # [catalog] files: "packaged" or absolute paths, merged (exo_opt.actuators.catalog)
    springs: tuple = ()  # exo_opt.springs.parallel.ParallelSpring, one per [[springs]]
    spring_catalog: str | None = None  # [spring_catalog] file (absolute), None: the packaged rows only
    max_velocity_m_s: float | None = None  # [limits]: prismatic joints (a separate key: m/s is not rad/s)
    drive: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # [drive]: "*" / label -> drive options

    def motion(self, name: str) -> MotionSpec:
        for m in self.motions:
            if m.name == name:
                return m
        known = ", ".join(m.name for m in self.motions) or "none"
        raise ExoOptError(f"design {self.name}: unknown motion {name!r}; its motions: {known} (or --motion-file FILE)")

    def motion_file(self, path: str | Path, duration_s: float | None = None) -> MotionSpec:
        """A motion of this design read from a file (`motion_from_file`), for engines that do not import this module."""
        return motion_from_file(path, self, duration_s)

    def actuator(self, key: str) -> Actuator:
        """The actuator of a joint name or label."""
        for a in self.actuators:
            if key in (a.joint, a.label):
                return a
        raise ExoOptError(f"design {self.name}: no actuator {key!r}; actuators: "
                          f"{', '.join(f'{a.label} ({a.joint})' if a.label != a.joint else a.joint for a in self.actuators)}")

    def spec(self, exo: bool = True) -> ModelSpec:
        if exo:
            return self.model
        if self.model_without_exo is None:
            raise ExoOptError(f"design {self.name}: [model] has no file_without_exo, so --no-exo has no model; "
                              "add file_without_exo = \"arm_only.sdf\" to the design file")
        return self.model_without_exo

    def plant(self, exo: bool = True) -> Plant:
        return load_plant(self.spec(exo))

    @property
    def labels(self) -> dict[str, str]:
        """label -> joint name of every actuated joint."""
        return {a.label: a.joint for a in self.actuators}


# ---------------------------------------------------------------- reading

_TOP = {"design", "model", "limits", "actuators", "motions", "payload", "subject", "requirements", "drive", "sessions",
        "catalog", "springs", "spring_catalog"}
_KEYS = {
    "design": {"name", "description", "source"},
    "model": {"file", "weld", "gravity_m_s2", "file_without_exo", "packages"},
    "limits": {"max_velocity_rad_s", "max_velocity_m_s", "passive_torque_tolerance_Nm"},
    "actuators": {"joint", "label", "site", "offset_m", "mass_kg", "drive_body"},
    "motions": {"name", "duration_s", "start_deg", "end_deg", "start_mm", "end_mm", "timing", "description",
                "source", "max_velocity_rad_s", "max_acceleration_rad_s2", "max_jerk_rad_s3", "max_torque_Nm",
                "via_deg", "via_time_s", "objective", *RECORDED_KEYS},
    "payload": {"body", "mass_kg", "offset_m"},
    "subject": {"reference_body_mass_kg", "reference_height_m", "segments", "telescopic", "length_joints"},
    "springs": {"kind", "joint", "name", "part", "stiffness_Nm_per_rad", "stiffness_N_per_mm", "neutral_deg",
                "preload_Nm", "parent_point_m", "child_point_m", "mass_kg", "max_deflection_deg", "max_torque_Nm",
                "max_extension_mm", "max_force_N", "stiffness_range_Nm_per_rad", "neutral_range_deg",
                "stiffness_range_N_per_mm", "parent_radius_range_mm", "child_radius_range_mm"},
    "spring_catalog": {"file"},
}


class _Reader:
    """Typed access to a parsed TOML table with errors that name the file and key."""

    def __init__(self, path: Path, what: str = "design file"):
        self.path, self.what = path, what

    def fail(self, key: str, message: str):
        raise ExoOptError(f"{self.what} {self.path}: {key}: {message}")

    def table(self, data: Any, key: str, allowed: set[str]) -> dict:
        if not isinstance(data, dict):
            self.fail(key, f"must be a table, got {type(data).__name__}")
        unknown = sorted(set(data) - allowed)
        if unknown:
            self.fail(key, f"unknown key(s) {unknown}; allowed: {', '.join(sorted(allowed))}")
        return data

    def string(self, data: dict, key: str, where: str, default: str | None = None) -> str:
        value = data.get(key, default)
        if value is None:
            self.fail(f"{where}.{key}", "is required (a string)")
        if not isinstance(value, str) or not value.strip():
            self.fail(f"{where}.{key}", f"must be a non-empty string, got {value!r}")
        return value

    def number(self, data: dict, key: str, where: str, default: float | None = None, lo: float = -math.inf,
               hi: float = math.inf, lo_open: bool = False, unit: str = "") -> float:
        value = data.get(key, default)
        if value is None:
            self.fail(f"{where}.{key}", f"is required (a number{', ' + unit if unit else ''})")
        return self.check_number(value, f"{where}.{key}", lo, hi, lo_open, unit)

    def check_number(self, value: Any, key: str, lo: float = -math.inf, hi: float = math.inf,
                     lo_open: bool = False, unit: str = "") -> float:
        """The value as a float, checked by the one checker (exo_opt.quantities.Quantity)."""
        from .quantities import Quantity

        q = Quantity(key, lo=lo if math.isfinite(lo) else None, hi=hi if math.isfinite(hi) else None,
                     lo_open=lo_open, unit=unit)
        problem = q.fault(value)
        if problem is not None:
            self.fail(key, f"{value!r} {problem}")
        return float(value)

    def vector3(self, data: dict, key: str, where: str, default=None, bound: float = MAX_OFFSET_M) -> tuple:
        value = data.get(key, default)
        if value is None:
            self.fail(f"{where}.{key}", "is required ([x, y, z])")
        if not isinstance(value, list) or len(value) != 3:
            self.fail(f"{where}.{key}", f"must be a list of 3 numbers [x, y, z], got {value!r}")
        return tuple(self.check_number(v, f"{where}.{key}[{i}]", -bound, bound) for i, v in enumerate(value))

    def strings(self, data: dict, key: str, where: str) -> tuple[str, ...]:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
            self.fail(f"{where}.{key}", f"must be a list of names, got {value!r}")
        if len(set(value)) != len(value):
            self.fail(f"{where}.{key}", f"lists a name twice: {value!r}")
        return tuple(value)


def load_design(path: str | Path) -> Design:
    """Read a design file, validate every key and check every name and limit against its model."""
    path = resolve_path(path, "design file")
    return resolve_design(parse_design(read_toml(path, "design file"), path))


@dataclass(frozen=True)
class ParsedDesign:
    """A design file whose keys, types and ranges are checked, before its names meet the model."""

    path: Path
    meta: Mapping[str, str]
    model: ModelSpec  # without added bodies
    model_without_exo: ModelSpec | None
    actuators: tuple[Mapping[str, Any], ...]
    motions: tuple[Mapping[str, Any], ...]
    payload: Payload | None
    max_velocity_rad_s: float | None
    passive_tolerance_Nm: float
    subject: SubjectScaling | None
    requirements: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # "*" / joint key -> values
    sessions: tuple = ()  # SessionSpec (motion names checked by resolve_design)
    catalog: tuple[str, ...] = ()  # [catalog] files, resolved against the design file's folder
    springs: tuple = ()  # checked [[springs]] tables (parse_springs)
    spring_catalog: str | None = None
    max_velocity_m_s: float | None = None
    drive: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # "*" / joint key -> values


def parse_catalog_key(r: "_Reader", data: Any, path: Path) -> tuple[str, ...]:
    """[catalog] files = ["packaged", "my_drives.toml"]: the catalogs `size` merges (names relative to this file)."""
    t = r.table(data, "[catalog]", {"files"})
    files = r.strings(t, "files", "[catalog]")
    if not files:
        r.fail("[catalog].files", "name at least one catalog file (or \"packaged\")")
    out = []
    for f in files:
        if f == PACKAGED_NAME:
            out.append(f)
            continue
        full = (path.parent / f).resolve()
        if not full.is_file():
            r.fail("[catalog].files", f"{f!r} is not a file (names are relative to {path.parent})")
        out.append(str(full))
    return tuple(out)


def parse_sessions(r: "_Reader", data: Any) -> tuple:
    """[[sessions]]: name, steps = [{motion = "M", reversed = true?} | {hold_s = S} | {rest_s = S}, ...], repeat = N
    (exo_opt.actuators.session)."""
    if not isinstance(data, list):
        r.fail("[[sessions]]", "must be an array of tables ([[sessions]])")
    out = []
    for i, t in enumerate(data, start=1):
        where = f"[[sessions]] #{i}"
        r.table(t, where, {"name", "steps", "repeat", "description", "source"})
        name = r.string(t, "name", where)
        where = f"[[sessions]] #{i} ({name})"
        repeat = t.get("repeat", 1)
        if isinstance(repeat, bool) or not isinstance(repeat, int) or not 1 <= repeat <= MAX_REPEAT:
            r.fail(f"{where}.repeat", f"must be a whole number from 1 to {MAX_REPEAT}, got {repeat!r}")
        steps = t.get("steps")
        if not isinstance(steps, list) or not steps:
            r.fail(f"{where}.steps", "must be a non-empty list of steps: {motion = \"NAME\"}, {hold_s = S}, {rest_s = S}")
        parsed = []
        for k, st in enumerate(steps, start=1):
            w = f"{where}.steps[{k}]"
            r.table(st, w, {"motion", "reversed", "hold_s", "rest_s"})
            kinds = [x for x in ("motion", "hold_s", "rest_s") if x in st]
            if len(kinds) != 1:
                r.fail(w, f"give exactly one of motion, hold_s, rest_s (got {kinds or 'none'})")
            if "reversed" in st and "motion" not in st:
                r.fail(f"{w}.reversed", "applies to a motion step only")
            if "motion" in st:
                rev = st.get("reversed", False)
                if not isinstance(rev, bool):
                    r.fail(f"{w}.reversed", f"must be true or false, got {rev!r}")
                parsed.append(SessionStep("motion", r.string(st, "motion", w), rev))
            else:
                key = kinds[0]
                parsed.append(SessionStep(key[:-2], seconds=r.number(st, key, w, lo=0.0, hi=MAX_STEP_S, lo_open=True,
                                                                     unit="s")))
        out.append(SessionSpec(name, tuple(parsed), repeat, str(t.get("description", "")), str(t.get("source", ""))))
    names = [x.name for x in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        r.fail("[[sessions]]", f"session name {dup[0]!r} appears twice")
    return tuple(out)


def parse_requirements(r: "_Reader", data: Any, name: str = "requirements") -> dict[str, dict[str, Any]]:
    """[requirements] (or [drive]): keys of exo_opt.sizing_quantities.QUANTITIES (ASSUMPTIONS and
    CONSTRAINTS) for every joint, DESIGN_QUANTITIES for the design, and sub-tables [requirements.JOINT] (label or
    joint name, checked by resolve_design) with the joint keys for one joint; each value checked by its declaration."""
    from .errors import InputError

    joint_qs, design_qs = (ASSUMPTIONS + CONSTRAINTS, ()) if name == "drive" else (QUANTITIES, DESIGN_QUANTITIES)
    table = r.table(data, f"[{name}]", set(data) if isinstance(data, dict) else set())
    out: dict[str, dict[str, Any]] = {}

    def values(t: Mapping, where: str, allowed) -> dict[str, Any]:
        got: dict[str, Any] = {}
        for k, v in t.items():
            if k not in allowed:
                r.fail(where, f"unknown key {k!r}; allowed: {', '.join(allowed)} (or a [{name}.JOINT] table)")
            try:
                got[k] = allowed[k].check(v, k)
            except InputError as exc:
                r.fail(f"{where}.{k}", str(exc).removeprefix(f"{k}: "))
        if name == "drive" and {"peak_current_A", "peak_current_multiple"} <= set(got):
            r.fail(where, "gives both peak_current_A and peak_current_multiple; keep one of them")
        return got

    joint_keys = {q.name: q for q in joint_qs}
    top = {k: v for k, v in table.items() if not isinstance(v, dict)}
    if top:
        out["*"] = values(top, f"[{name}]", {**joint_keys, **{q.name: q for q in design_qs}})
    for k, v in table.items():
        if isinstance(v, dict):
            out[k] = values(v, f"[{name}.{k}]", joint_keys)
    return out


def parse_design(data: Mapping[str, Any], path: Path) -> ParsedDesign:
    """Check the keys, types and ranges of a parsed TOML document (names are checked by resolve_design)."""
    r = _Reader(path)
    r.table(data, "top level", _TOP)
    meta = r.table(data.get("design", {}), "[design]", _KEYS["design"])
    meta = {k: r.string(meta, k, "[design]") for k in meta}
    if "model" not in data:
        r.fail("[model]", "is required: [model] file = \"my_arm.urdf\"")
    model = r.table(data["model"], "[model]", _KEYS["model"])
    weld = r.strings(model, "weld", "[model]")
    gravity = r.vector3(model, "gravity_m_s2", "[model]", bound=100.0) if "gravity_m_s2" in model else None
    packages = model.get("packages", {})
    if not isinstance(packages, dict) or not all(isinstance(v, str) for v in packages.values()):
        r.fail("[model].packages", "must be a table of package name = \"folder\"")
    pk = tuple(sorted((k, str(resolve_path(path.parent / v, '[model].packages'))) for k, v in packages.items()))
    spec = ModelSpec(_model_file(r, path, r.string(model, "file", "[model]"), "[model].file"), weld, gravity, (), pk)
    spec_without = None
    if "file_without_exo" in model:
        f = _model_file(r, path, r.string(model, "file_without_exo", "[model]"), "[model].file_without_exo")
        spec_without = ModelSpec(f, weld, gravity, (), pk)
    limits = r.table(data.get("limits", {}), "[limits]", _KEYS["limits"])
    vcap = None
    if "max_velocity_rad_s" in limits:
        vcap = r.number(limits, "max_velocity_rad_s", "[limits]", lo=0.0, hi=tm.MAX_VELOCITY_RAD_S, lo_open=True,
                        unit="rad/s")
    lcap = None
    if "max_velocity_m_s" in limits:  # prismatic joints' cap (max_velocity_rad_s caps the revolute ones)
        lcap = r.number(limits, "max_velocity_m_s", "[limits]", lo=0.0, hi=MAX_LINEAR_VELOCITY_M_S, lo_open=True,
                        unit="m/s")
    tol = r.number(limits, "passive_torque_tolerance_Nm", "[limits]", DEFAULT_PASSIVE_TOLERANCE_NM, lo=0.0,
                   hi=1e6, unit="N·m")

    raw_act = data.get("actuators", [])
    if not isinstance(raw_act, list):
        r.fail("[[actuators]]", "must be an array of tables ([[actuators]])")
    actuators = []
    for i, a in enumerate(raw_act, start=1):
        where = f"[[actuators]] #{i}"
        r.table(a, where, _KEYS["actuators"])
        joint = r.string(a, "joint", where)
        where = f"[[actuators]] #{i} ({joint})"
        entry: dict[str, Any] = {"joint": joint, "label": r.string(a, "label", where, joint), "where": where}
        if "drive_body" in a:
            if {"site", "offset_m", "mass_kg"} & set(a):
                r.fail(where, "give either drive_body (a body of the model that is the drive) or site/offset_m/mass_kg")
            entry["drive_body"] = r.string(a, "drive_body", where)
        else:
            if "site" in a:
                entry["site"] = r.string(a, "site", where)
            if "offset_m" in a:
                entry["offset_m"] = r.vector3(a, "offset_m", where)
            entry["mass_kg"] = r.number(a, "mass_kg", where, 0.0, lo=0.0, hi=MAX_PART_MASS_KG, unit="kg")
        actuators.append(entry)
    for key in ("joint", "label"):
        seen = [e[key] for e in actuators]
        dup = sorted({x for x in seen if seen.count(x) > 1})
        if dup:
            r.fail("[[actuators]]", f"{key} {dup[0]!r} appears twice; one actuator per joint")

    raw_motions = data.get("motions", [])
    if not isinstance(raw_motions, list):
        r.fail("[[motions]]", "must be an array of tables ([[motions]])")
    motions = [parse_motion(r, m, f"[[motions]] #{i}") for i, m in enumerate(raw_motions, start=1)]
    names = [m["name"] for m in motions]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        r.fail("[[motions]]", f"motion name {dup[0]!r} appears twice")

    payload = None
    if "payload" in data:
        p = r.table(data["payload"], "[payload]", _KEYS["payload"])
        payload = Payload(r.string(p, "body", "[payload]"),
                          r.number(p, "mass_kg", "[payload]", lo=0.0, hi=MAX_PART_MASS_KG, unit="kg"),
                          r.vector3(p, "offset_m", "[payload]", [0.0, 0.0, 0.0]))
    subject = None
    if "subject" in data:
        s = r.table(data["subject"], "[subject]", _KEYS["subject"])
        subject = SubjectScaling(
            r.number(s, "reference_body_mass_kg", "[subject]", lo=20.0, hi=250.0, unit="kg"),
            r.number(s, "reference_height_m", "[subject]", lo=1.0, hi=2.3, unit="m"),
            r.strings(s, "segments", "[subject]"), r.strings(s, "telescopic", "[subject]"),
            r.strings(s, "length_joints", "[subject]"))
        if not subject.segments:
            r.fail("[subject].segments", "name at least one human segment body")
    requirements = parse_requirements(r, data["requirements"]) if "requirements" in data else {}
    drive = parse_requirements(r, data["drive"], "drive") if "drive" in data else {}
    sessions = parse_sessions(r, data["sessions"]) if "sessions" in data else ()
    catalog = parse_catalog_key(r, data["catalog"], path) if "catalog" in data else ()
    springs, spring_catalog = parse_springs(r, data, path)
    return ParsedDesign(path, meta, spec, spec_without, tuple(actuators), tuple(motions), payload, vcap, tol, subject,
                        requirements, sessions, catalog, springs, spring_catalog, lcap, drive)


def _model_file(r: _Reader, path: Path, name: str, key: str) -> str:
    f = resolve_path(path.parent / name, f"design file {path}: {key}")
    if f.is_dir():
        r.fail(key, f"{name!r} is a folder ({f}); give the path of an SDF or URDF file, relative to the design file")
    if not f.is_file():
        r.fail(key, f"{name!r} does not exist (looked for {f}); paths are relative to the design file")
    return str(f)


def parse_motion(r: _Reader, m: Any, where: str) -> dict:
    """Keys, types and ranges of one motion table (joint names are checked by resolve_motion)."""
    r.table(m, where, _KEYS["motions"])
    name = r.string(m, "name", where)
    where = f"{where} ({name})"
    if "file" in m:
        return parse_recorded_motion(r, m, where, name)
    kind = m.get("timing", "cosine")
    if kind not in TIMINGS:
        r.fail(f"{where}.timing", f"{kind!r} is not one of {', '.join(TIMINGS)}")
    needs_duration = tm.laws.takes_duration(kind)  # the others find the shortest duration themselves
    if not needs_duration and "duration_s" in m:  # the CLI refuses --duration with them: so does the file
        r.fail(f"{where}.duration_s", f"does not apply to timing {kind!r}, which finds the shortest duration itself; "
                                      f"remove duration_s or use one of the {tm.laws.duration_text()} timings")
    duration = None
    if needs_duration or "duration_s" in m:
        duration = r.number(m, "duration_s", where, lo=tm.MIN_DURATION_S, hi=tm.MAX_DURATION_S, unit="s")
    out: dict[str, Any] = {"name": name, "where": where, "duration_s": duration,
                           "description": str(m.get("description", "")), "source": str(m.get("source", ""))}
    for side in ("start", "end"):
        for unit, bound in (("deg", 1e4), ("mm", 1e5)):
            key = f"{side}_{unit}"
            table = m.get(key, {})
            if not isinstance(table, dict):
                r.fail(f"{where}.{key}", "must be a table of joint = value")
            out[key] = {j: r.check_number(v, f"{where}.{key}.{j}", -bound, bound, unit=unit) for j, v in table.items()}
        both = set(out[f"{side}_deg"]) & set(out[f"{side}_mm"])
        if both:
            r.fail(where, f"joint {sorted(both)[0]!r} is in both {side}_deg and {side}_mm")
    if not any(out[k] for k in ("start_deg", "end_deg", "start_mm", "end_mm")):
        r.fail(where, "names no joint: give end_deg (and start_deg) = { joint = angle }")
    if not (out["end_deg"] or out["end_mm"]):  # a start alone would move every joint it names back to 0
        r.fail(where, "has no end pose: give end_deg = { joint = angle } (end_mm for prismatic joints)")
    tau = m.get("max_torque_Nm")
    if tau is not None and not isinstance(tau, dict):
        r.fail(f"{where}.max_torque_Nm", "must be a table of joint = N·m")
    out["timing"] = {
        "kind": kind,
        "max_velocity": _optional(r, m, "max_velocity_rad_s", where, "rad/s", tm.MAX_VELOCITY_RAD_S),
        "max_acceleration": _optional(r, m, "max_acceleration_rad_s2", where, "rad/s^2", tm.MAX_ACCELERATION_RAD_S2),
        "max_jerk": _optional(r, m, "max_jerk_rad_s3", where, "rad/s^3", tm.MAX_JERK_RAD_S3),
        "max_torque": {j: r.check_number(v, f"{where}.max_torque_Nm.{j}", 0.0, tm.MAX_TORQUE_NM, True, "N·m")
                       for j, v in (tau or {}).items()},
        "objective": m.get("objective"),
    }
    out.update(parse_via(r, m, where, duration))
    return out


def parse_recorded_motion(r: _Reader, m: Mapping, where: str, name: str) -> dict:
    """A [[motions]] table with file = "...": the recording's keys (types, ranges); the file is read by resolve_motion.

    file: OpenSim .mot/.sto or .csv, relative to the design file; columns = {joint = "column"}; offset_deg and
    scale = {joint = number} (q_model = scale·q_file + offset_deg); time_range_s = [t0, t1]; filter_hz (default
    exo_opt.motion.recorded.DEFAULT_FILTER_HZ); retime = true slows the recording uniformly to meet the limits.
    """
    from .motion import recorded as rc

    for key in ("start_deg", "end_deg", "start_mm", "end_mm", "via_deg", "via_time_s", "duration_s"):
        if key in m:
            r.fail(f"{where}.{key}", "does not apply to a recorded motion (file = ...): the recording gives the poses "
                                     "and times; crop it with time_range_s")
    kind = m.get("timing", "recorded")
    if kind != "recorded":
        r.fail(f"{where}.timing", f"a recorded motion keeps its recorded timing (timing = \"recorded\"), not {kind!r}")
    f = m["file"]
    if not isinstance(f, str) or not f.strip():
        r.fail(f"{where}.file", f"must be the path of a recording file, got {f!r}")
    cols = m.get("columns")
    if not isinstance(cols, dict) or not cols or not all(isinstance(v, str) and v for v in cols.values()):
        r.fail(f"{where}.columns", 'must be a table of joint = "file column", e.g. { shoulder = "r_shoulder_elev" }')
    tables = {}
    for key, lo, hi, unit in (("offset_deg", -1e4, 1e4, "deg"), ("scale", -100.0, 100.0, "")):
        t = m.get(key, {})
        if not isinstance(t, dict):
            r.fail(f"{where}.{key}", "must be a table of joint = number")
        tables[key] = {j: r.check_number(v, f"{where}.{key}.{j}", lo, hi, unit=unit) for j, v in t.items()}
        for j in tables[key]:
            if j not in cols:
                r.fail(f"{where}.{key}.{j}", f"{j!r} is not in columns")
    for j, x in tables["scale"].items():
        if x == 0:
            r.fail(f"{where}.scale.{j}", "must not be 0")
    tr = m.get("time_range_s")
    if tr is not None:
        if not isinstance(tr, list) or len(tr) != 2:
            r.fail(f"{where}.time_range_s", "must be [start, end] in s")
        tr = tuple(r.check_number(x, f"{where}.time_range_s[{k}]", -1e6, 1e6, unit="s") for k, x in enumerate(tr))
        if not tr[0] < tr[1]:
            r.fail(f"{where}.time_range_s", f"{list(tr)}: the start must be before the end")
    fhz = r.number(m, "filter_hz", where, rc.DEFAULT_FILTER_HZ, rc.MIN_FILTER_HZ, rc.MAX_FILTER_HZ, unit="Hz")
    retime = m.get("retime", False)
    if not isinstance(retime, bool):
        r.fail(f"{where}.retime", f"must be true or false, got {retime!r}")
    tau = m.get("max_torque_Nm")
    if tau is not None and not isinstance(tau, dict):
        r.fail(f"{where}.max_torque_Nm", "must be a table of joint = N·m")
    return {"name": name, "where": where, "duration_s": None, "description": str(m.get("description", "")),
            "source": str(m.get("source", "")), "start_deg": {}, "end_deg": {}, "start_mm": {}, "end_mm": {},
            "via_deg": [], "via_time_s": None,
            "recorded": {"file": str(_recording_path(r, r.path.parent / f, f"{where}.file")), "columns": dict(cols),
                         **tables,
                         "time_range_s": tr, "filter_hz": fhz, "retime": retime},
            "timing": {"kind": "recorded",
                       "max_velocity": _optional(r, m, "max_velocity_rad_s", where, "rad/s", tm.MAX_VELOCITY_RAD_S),
                       "max_acceleration": _optional(r, m, "max_acceleration_rad_s2", where, "rad/s^2",
                                                     tm.MAX_ACCELERATION_RAD_S2),
                       "max_jerk": _optional(r, m, "max_jerk_rad_s3", where, "rad/s^3", tm.MAX_JERK_RAD_S3),
                       "max_torque": {j: r.check_number(v, f"{where}.max_torque_Nm.{j}", 0.0, tm.MAX_TORQUE_NM, True,
                                                        "N·m") for j, v in (tau or {}).items()}}}


def resolve_recording(r: _Reader, m: Mapping[str, Any], plant: Plant, labels: Mapping[str, str]):
    """Read and check the recording of a parsed recorded motion against the model (joint names, kinds, limits)."""
    from .motion.recorded import load_recording

    where, spec = m["where"], m["recorded"]
    columns, lower, upper = {}, {}, {}
    for key, col in spec["columns"].items():
        joint = labels.get(key, key)
        if joint not in plant.joint_names:
            r.fail(f"{where}.columns.{key}", f"no moving joint {key!r}; joints: {', '.join(plant.joint_names)}")
        k = plant.joint_index(joint)
        if plant.joint_kinds[k] != "revolute":
            r.fail(f"{where}.columns.{key}", f"{joint} is {plant.joint_kinds[k]}: recordings take revolute joints only")
        if joint in columns:
            r.fail(f"{where}.columns.{key}", f"{joint} is given twice (by name and by label)")
        columns[joint] = col
        lower[joint], upper[joint] = float(plant.lower[k]), float(plant.upper[k])

    def by_joint(table):
        return {labels.get(k, k): v for k, v in table.items()}

    try:
        return load_recording(spec["file"], columns, lower, upper, by_joint(spec["offset_deg"]), by_joint(spec["scale"]),
                              spec["time_range_s"], spec["filter_hz"], spec["retime"])
    except ExoOptError as exc:
        r.fail(f"{where}.file", str(exc))


def parse_via(r: _Reader, m: Mapping, where: str, duration: float | None) -> dict:
    """via_deg = [ {joint = deg, ...}, ... ] and via_time_s = [s, ...] of a motion table (types, ranges, counts)."""
    raw = m.get("via_deg", [])
    if not isinstance(raw, list) or not all(isinstance(p, dict) and p for p in raw):
        r.fail(f"{where}.via_deg", "must be an array of tables of joint = deg, e.g. [ {shoulder = -45, elbow = 30} ]")
    via = [{j: r.check_number(v, f"{where}.via_deg[{k}].{j}", -1e4, 1e4, unit="deg") for j, v in p.items()}
           for k, p in enumerate(raw)]
    times = m.get("via_time_s")
    if times is not None:
        if not via:
            r.fail(f"{where}.via_time_s", "is given without via_deg")
        if not isinstance(times, list) or len(times) != len(via):
            r.fail(f"{where}.via_time_s", f"must be an array of {len(via)} times in s (one per via-point)")
        hi = duration if duration is not None else tm.MAX_DURATION_S
        times = [r.check_number(t, f"{where}.via_time_s[{k}]", 0.0, hi, True, "s") for k, t in enumerate(times)]
        if any(b <= a for a, b in zip(times, times[1:])) or (duration is not None and times[-1] >= duration):
            r.fail(f"{where}.via_time_s", f"{times} must increase strictly inside (0, duration_s)")
        times = tuple(times)
    return {"via_deg": via, "via_time_s": times}


def resolve_via(r: _Reader, m: Mapping[str, Any], plant: Plant, labels: Mapping[str, str],
                start: Mapping[str, float], end: Mapping[str, float]) -> tuple[dict[str, float], ...]:
    """Each via-point as {joint: rad}, naming every joint the motion moves (start differs from end); checked
    against the model's joint limits (revolute joints only: via_deg)."""
    where = m["where"]
    moving = {j for j in set(start) | set(end) if start.get(j, plant.default_q[plant.joint_index(j)])
              != end.get(j, plant.default_q[plant.joint_index(j)])}
    out = []
    for k, point in enumerate(m.get("via_deg", [])):
        resolved = {}
        for key, value in point.items():
            joint = labels.get(key, key)
            at = f"{where}.via_deg[{k}].{key}"
            if joint not in plant.joint_names:
                r.fail(at, f"no moving joint {key!r}; joints: {', '.join(plant.joint_names)}")
            i = plant.joint_index(joint)
            if plant.joint_kinds[i] != "revolute":
                r.fail(at, f"{joint} is {plant.joint_kinds[i]}: via-points take revolute joints (deg) only")
            x = value * DEG
            if not plant.lower[i] - 1e-9 <= x <= plant.upper[i] + 1e-9:
                r.fail(at, f"{joint} = {value:g} deg is outside the joint's limits [{plant.lower[i] / DEG:g}, "
                           f"{plant.upper[i] / DEG:g}] deg in the model")
            if joint in resolved:
                r.fail(at, f"{joint} is given twice (by name and by label)")
            resolved[joint] = x
        missing = sorted(moving - set(resolved))
        if missing:
            r.fail(f"{where}.via_deg[{k}]", f"names no angle for {', '.join(missing)}, which the motion moves; give "
                                            "every moving joint in every via-point")
        out.append(resolved)
    return tuple(out)


def _optional(r: _Reader, m: Mapping, key: str, where: str, unit: str, hi: float) -> float | None:
    return None if key not in m else r.number(m, key, where, lo=0.0, hi=hi, lo_open=True, unit=unit)


# ---------------------------------------------------------------- checking against the model

def resolve_design(parsed: ParsedDesign) -> Design:
    """Check every joint and body name and every angle against the model; add drive and payload bodies."""
    r = _Reader(parsed.path)
    base = _load(r, parsed.model, "[model]")  # the model as written: names are checked here first
    plant = base.plant
    bodies = sorted(body_names(plant))
    listing = ", ".join(bodies)
    actuators, added = [], []
    for e in parsed.actuators:
        where = e["where"]
        if not plant.HasJointNamed(e["joint"]):
            r.fail(f"{where}.joint", f"no joint {e['joint']!r} in {Path(parsed.model.file).name}; moving joints: "
                                     f"{', '.join(base.joint_names)}")
        if e["joint"] not in base.joint_names:
            r.fail(f"{where}.joint", f"{e['joint']!r} is a fixed joint; only moving joints can be actuated")
        joint = plant.GetJointByName(e["joint"])
        if "drive_body" in e:
            if e["drive_body"] not in bodies:
                r.fail(f"{where}.drive_body", f"no body {e['drive_body']!r}; bodies: {listing}")
            db = plant.GetBodyByName(e["drive_body"])
            ctx = base.new_context()
            site = _inboard_body(plant, db)
            X = plant.CalcRelativeTransform(ctx, site.body_frame(), db.body_frame())
            actuators.append(Actuator(e["joint"], e["label"], e["drive_body"], site.name(),
                                      tuple(float(x) for x in X.translation()), float(db.default_mass()), False))
            continue
        site = e.get("site", joint.parent_body().name())
        if site not in bodies:
            r.fail(f"{where}.site", f"no body {site!r}; bodies: {listing}")
        if "offset_m" in e:
            offset = e["offset_m"]
        else:  # the joint origin, expressed in the site frame
            ctx = base.new_context()
            X = plant.CalcRelativeTransform(ctx, plant.GetBodyByName(site).body_frame(), joint.frame_on_parent())
            offset = tuple(float(x) for x in X.translation())
        name = f"drive_{e['label']}"
        if name in bodies:
            r.fail(where, f"the model already has a body named {name!r}; rename it or give drive_body = {name!r}")
        added.append(AddedBody(name, site, offset, e["mass_kg"]))
        actuators.append(Actuator(e["joint"], e["label"], name, site, offset, e["mass_kg"], True))
    springs = resolve_springs(r, parsed, base, actuators)
    if springs:  # a spring's mass rides with its joint's drive (exo_opt.springs.parallel)
        from .springs.parallel import spring_mass_by_label

        extra = spring_mass_by_label(springs)
        added = [AddedBody(b.name, b.parent, b.offset_m, b.mass_kg + extra.get(b.name[len("drive_"):], 0.0))
                 for b in added]
    payload = ()
    if parsed.payload is not None:
        if parsed.payload.body not in bodies:
            r.fail("[payload].body", f"no body {parsed.payload.body!r}; bodies: {listing}")
        payload = (AddedBody("payload", parsed.payload.body, parsed.payload.offset_m, parsed.payload.mass_kg),)
    if parsed.subject is not None:
        s = parsed.subject
        for key, names in (("segments", s.segments), ("telescopic", s.telescopic)):
            for b in names:
                if b not in bodies:
                    r.fail(f"[subject].{key}", f"no body {b!r}; bodies: {listing}")
        for j in s.length_joints:
            if not plant.HasJointNamed(j):
                r.fail("[subject].length_joints", f"no joint {j!r}")
    m = parsed.model
    spec = ModelSpec(m.file, m.weld, m.gravity_m_s2, tuple(added) + payload, m.packages)
    full = _load(r, spec, "[model]")
    labels = {a.label: a.joint for a in actuators}
    motions = tuple(resolve_motion(r, mo, full, labels) for mo in parsed.motions)
    without = None
    if parsed.model_without_exo is not None:
        w = parsed.model_without_exo
        without = ModelSpec(w.file, w.weld, w.gravity_m_s2, payload, w.packages)
        arm = _load(r, without, "[model].file_without_exo")
        for mo in motions:
            for j in (*mo.start, *mo.end, *(j for point in mo.via for j in point)):
                if j not in arm.joint_names:
                    r.fail("[model].file_without_exo", f"motion {mo.name!r} moves joint {j!r}, which the arm-only "
                                                       "model lacks")
    meta = parsed.meta
    keys = {a.joint: a.label for a in actuators} | {a.label: a.label for a in actuators}
    tables = {"requirements": {}, "drive": {}}  # per joint: labels as keys
    for name, out in tables.items():
        for k, v in getattr(parsed, name).items():
            if k != "*" and k not in keys:
                r.fail(f"[{name}.{k}]", f"{k!r} is not an actuated joint; give a label "
                                        f"({', '.join(a.label for a in actuators)}) or a joint name")
            label = "*" if k == "*" else keys[k]
            if label in out:
                r.fail(f"[{name}.{k}]", f"joint {label} is given twice; give each joint once")
            out[label] = dict(v)
    requirements = tables["requirements"]
    known = {mo.name for mo in motions}
    for i, ses in enumerate(parsed.sessions, start=1):
        for k, st in enumerate(ses.steps, start=1):
            if st.kind == "motion" and st.motion not in known:
                r.fail(f"[[sessions]] #{i} ({ses.name}).steps[{k}].motion", f"no motion {st.motion!r}; motions: "
                                                                           f"{', '.join(sorted(known)) or 'none'}")
    return Design(parsed.path, meta.get("name", parsed.path.stem), meta.get("description", ""),
                  meta.get("source", ""), spec, without, tuple(actuators), motions, parsed.payload,
                  parsed.max_velocity_rad_s, parsed.passive_tolerance_Nm, parsed.subject, requirements,
                  tuple(parsed.sessions), tuple(parsed.catalog), springs, parsed.spring_catalog,
                  parsed.max_velocity_m_s, tables["drive"])


def _load(r: _Reader, spec: ModelSpec, key: str) -> Plant:
    """load_plant with the design file and key named in any error."""
    try:
        return load_plant(spec)
    except ExoOptError as exc:
        r.fail(key, str(exc))


def _inboard_body(plant, body):
    """The body a body hangs from (its inboard joint's parent), or the body itself if it has none."""
    from pydrake.multibody.tree import JointIndex

    for i in range(plant.num_joints()):
        j = plant.get_joint(JointIndex(i))
        if j.child_body().index() == body.index():
            return j.parent_body()
    return body


def resolve_motion(r: _Reader, m: Mapping[str, Any], plant: Plant, labels: Mapping[str, str]) -> MotionSpec:
    """Joint names (or actuator labels) and positions of a parsed motion, checked against the plant's limits."""
    where = m["where"]
    values: dict[str, dict[str, float]] = {"start": {}, "end": {}}
    for side in ("start", "end"):
        for unit, scale, kind in (("deg", DEG, "revolute"), ("mm", 1e-3, "prismatic")):
            for key, value in m[f"{side}_{unit}"].items():
                joint = labels.get(key, key)
                if joint not in plant.joint_names:
                    r.fail(f"{where}.{side}_{unit}.{key}",
                           f"no moving joint {key!r}; joints: {', '.join(plant.joint_names)}")
                k = plant.joint_index(joint)
                if plant.joint_kinds[k] != kind:
                    other = "deg" if unit == "mm" else "mm"
                    r.fail(f"{where}.{side}_{unit}.{key}", f"{joint} is {plant.joint_kinds[k]}: give it in {side}_{other}")
                x = value * scale
                lo, hi = plant.lower[k], plant.upper[k]
                if not (lo - 1e-9 <= x <= hi + 1e-9):
                    r.fail(f"{where}.{side}_{unit}.{key}", f"{joint} = {value:g} {unit} is outside the joint's limits "
                                                           f"[{lo / scale:g}, {hi / scale:g}] {unit} in the model")
                if joint in values[side]:
                    r.fail(f"{where}.{side}_{unit}.{key}", f"{joint} is given twice (by name and by label)")
                values[side][joint] = x
    t = m["timing"]
    torque = None
    if t["max_torque"]:
        torque = {}
        for key, v in t["max_torque"].items():
            joint = labels.get(key, key)
            if joint not in plant.joint_names:
                r.fail(f"{where}.max_torque_Nm.{key}", f"no moving joint {key!r}")
            torque[joint] = v
    timing = None
    if t["kind"] != "cosine" or torque or any(t[k] is not None for k in ("max_velocity", "max_acceleration", "max_jerk",
                                                                          "objective")):
        try:
            timing = Timing(t["kind"], t["max_velocity"], t["max_acceleration"], t["max_jerk"],
                            None if torque is None else tuple(torque.get(j, math.inf) for j in plant.joint_names),
                            source="design", objective=t.get("objective"))
        except ExoOptError as exc:
            r.fail(f"{where}.timing", str(exc))
    shown = {side: {**m[f"{side}_deg"], **m[f"{side}_mm"]} for side in ("start", "end")}
    via = resolve_via(r, m, plant, labels, values["start"], values["end"])
    recording, duration = None, m["duration_s"]
    if m.get("recorded"):
        recording = resolve_recording(r, m, plant, labels)
        values = {"start": dict(zip(recording.joints, recording.q[0].tolist())),
                  "end": dict(zip(recording.joints, recording.q[-1].tolist()))}
        shown = {side: {j: math.degrees(x) for j, x in values[side].items()} for side in ("start", "end")}
        duration = float(recording.t[-1])
        if timing is None:
            timing = Timing("recorded", source="design")
    return MotionSpec(m["name"], values["start"], values["end"], duration, timing, m["description"],
                      m["source"], shown["start"], shown["end"], via, m.get("via_time_s"), recording)


def motion_from_file(path: str | Path, design: Design, duration_s: float | None = None) -> MotionSpec:
    """A motion from a JSON or TOML file with the keys of one [[motions]] table (name defaults to the file stem).

    duration_s (s, e.g. the command line's --duration, already checked there) stands in for a duration_s the
    file does not give; the file's own duration_s is read and checked either way.
    """
    from .files import read_json

    path = Path(path)
    data = read_toml(path, "motion file") if path.suffix.lower() == ".toml" else read_json(path, "motion file")
    r = _Reader(path, "motion file")
    if not isinstance(data, dict):
        r.fail("top level", "must be an object with end_deg (and start_deg, duration_s)")
    data = {"name": path.stem, **data}
    takes = data.get("timing", "cosine") not in tm.laws.found_duration()
    if duration_s is not None and "duration_s" not in data and takes:
        data["duration_s"] = duration_s
    if "duration_s" not in data and takes:
        r.fail("duration_s", f"is required (a number, s) by the {tm.laws.duration_text()} timings: add duration_s "
                             "to the file (or give --duration S where the command takes it)")
    return resolve_motion(r, parse_motion(r, data, "motion"), design.plant(), design.labels)


def motion_from_recording(path: str | Path, design: Design, columns: Mapping[str, str],
                          filter_hz: float | None = None) -> MotionSpec:
    """A recorded motion straight from a file (`torques --trajectory FILE --columns joint=col,...`): the keys of a
    recorded [[motions]] table (file, columns, filter_hz), its name the file's stem."""
    from .files import check_input_file

    path = check_input_file(Path(path), "--trajectory", "give an OpenSim .mot/.sto or a .csv recording")
    data: dict[str, Any] = {"name": path.stem, "file": str(path.resolve()), "columns": dict(columns)}
    if filter_hz is not None:
        data["filter_hz"] = filter_hz
    r = _Reader(path, "--trajectory")
    return resolve_motion(r, parse_motion(r, data, "motion"), design.plant(), design.labels)


# ---------------------------------------------------------------- [[springs]]: parallel springs

def _pair(r: _Reader, s: Mapping, key: str, where: str, lo: float, hi: float, unit: str):
    """An optional [lo, hi] range key (checked, ordered), or None."""
    if key not in s:
        return None
    v = s[key]
    if not isinstance(v, list) or len(v) != 2:
        r.fail(f"{where}.{key}", f"must be [low, high] ({unit}), got {v!r}")
    a, b = (r.check_number(x, f"{where}.{key}[{i}]", lo, hi, unit=unit) for i, x in enumerate(v))
    if a > b:
        r.fail(f"{where}.{key}", f"[{a:g}, {b:g}]: the low end is above the high end")
    return (a, b)


_SPRING_KIND_KEYS = {
    "torsion": {"stiffness_Nm_per_rad", "neutral_deg", "preload_Nm", "max_deflection_deg", "max_torque_Nm",
                "stiffness_range_Nm_per_rad", "neutral_range_deg"},
    "zfl": {"stiffness_N_per_mm", "parent_point_m", "child_point_m", "max_extension_mm", "max_force_N",
            "stiffness_range_N_per_mm", "parent_radius_range_mm", "child_radius_range_mm"},
}


def parse_springs(r: _Reader, data: Mapping, path: Path) -> tuple[tuple, str | None]:
    """Keys, types and ranges of the [[springs]] tables and of [spring_catalog] (names: resolve_springs)."""
    catalog = None
    if "spring_catalog" in data:
        c = r.table(data["spring_catalog"], "[spring_catalog]", _KEYS["spring_catalog"])
        f = (path.parent / r.string(c, "file", "[spring_catalog]")).resolve()
        if not f.is_file():
            r.fail("[spring_catalog].file", f"{c['file']!r} does not exist (looked for {f}); paths are relative to "
                                            "the design file")
        catalog = str(f)
    raw = data.get("springs", [])
    if not isinstance(raw, list):
        r.fail("[[springs]]", "must be an array of tables ([[springs]])")
    out = []
    for i, s in enumerate(raw, start=1):
        where = f"[[springs]] #{i}"
        r.table(s, where, _KEYS["springs"])
        kind = r.string(s, "kind", where)
        if kind not in _SPRING_KIND_KEYS:
            r.fail(f"{where}.kind", f"{kind!r} is not one of {', '.join(_SPRING_KIND_KEYS)}")
        joint = r.string(s, "joint", where)
        where = f"[[springs]] #{i} ({joint})"
        other = sorted((set(s) & set().union(*_SPRING_KIND_KEYS.values())) - _SPRING_KIND_KEYS[kind])
        if other:
            r.fail(where, f"{other[0]} is not a key of a {kind} spring; its keys: "
                          f"{', '.join(sorted(_SPRING_KIND_KEYS[kind]))}")
        e: dict[str, Any] = {"kind": kind, "joint": joint, "where": where, "name": s.get("name")}
        if e["name"] is not None:
            e["name"] = r.string(s, "name", where)
        if "part" in s:
            e["part"] = r.string(s, "part", where)
        stiff = "stiffness_Nm_per_rad" if kind == "torsion" else "stiffness_N_per_mm"
        if "part" in s and stiff in s:
            r.fail(where, f"give either part (a catalog row: its rate) or {stiff}, not both")
        scale = 1.0 if kind == "torsion" else 1e3
        e["stiffness"] = r.number(s, stiff, where, 0.0, lo=0.0, hi=1e4, unit=stiff.split("_", 1)[1]) * scale
        e["mass_kg"] = None if "mass_kg" not in s else r.number(s, "mass_kg", where, lo=0.0, hi=MAX_PART_MASS_KG,
                                                                  unit="kg")
        if kind == "torsion":
            if "neutral_deg" in s and "preload_Nm" in s:
                r.fail(where, "give either neutral_deg (the relaxed angle) or preload_Nm (the torque at q = 0)")
            e["neutral"] = r.number(s, "neutral_deg", where, 0.0, lo=-3600.0, hi=3600.0, unit="deg") * DEG
            if "preload_Nm" in s:
                e["preload"] = r.number(s, "preload_Nm", where, lo=-1e4, hi=1e4, unit="N·m")
            e["max_deflection"] = r.number(s, "max_deflection_deg", where, math.inf, lo=0.0, hi=3600.0, lo_open=True,
                                           unit="deg") * DEG if "max_deflection_deg" in s else None
            e["max_load"] = r.number(s, "max_torque_Nm", where, lo=0.0, hi=1e4, lo_open=True, unit="N·m") \
                if "max_torque_Nm" in s else None
            rng = _pair(r, s, "stiffness_range_Nm_per_rad", where, 0.0, 1e4, "N·m/rad")
            neutral = _pair(r, s, "neutral_range_deg", where, -3600.0, 3600.0, "deg")
            e["bounds"] = None if rng is None else {"stiffness": rng, "neutral_rad": tuple(
                x * DEG for x in (neutral or (-360.0, 360.0)))}
            if neutral is not None and rng is None:
                r.fail(where, "neutral_range_deg bounds co-selection: give stiffness_range_Nm_per_rad too")
        else:
            e["parent_point_m"] = r.vector3(s, "parent_point_m", where, [0.0, 0.0, 0.0])
            e["child_point_m"] = r.vector3(s, "child_point_m", where, [0.0, 0.0, 0.0])
            e["max_deflection"] = r.number(s, "max_extension_mm", where, lo=0.0, hi=1e5, lo_open=True,
                                           unit="mm") * 1e-3 if "max_extension_mm" in s else None
            e["max_load"] = r.number(s, "max_force_N", where, lo=0.0, hi=1e6, lo_open=True, unit="N") \
                if "max_force_N" in s else None
            rng = _pair(r, s, "stiffness_range_N_per_mm", where, 0.0, 1e4, "N/mm")
            pr = _pair(r, s, "parent_radius_range_mm", where, 0.0, MAX_OFFSET_M * 1e3, "mm")
            cr = _pair(r, s, "child_radius_range_mm", where, 0.0, MAX_OFFSET_M * 1e3, "mm")
            given = [x is not None for x in (rng, pr, cr)]
            if any(given) and not all(given):
                r.fail(where, "co-selection bounds of a zfl spring: give stiffness_range_N_per_mm, "
                              "parent_radius_range_mm and child_radius_range_mm together")
            e["bounds"] = None if rng is None else {"stiffness": (rng[0] * 1e3, rng[1] * 1e3),
                                                    "parent_radius_m": (pr[0] * 1e-3, pr[1] * 1e-3),
                                                    "child_radius_m": (cr[0] * 1e-3, cr[1] * 1e-3)}
        out.append(e)
    return tuple(out), catalog


def resolve_springs(r: _Reader, parsed: ParsedDesign, base: Plant, actuators) -> tuple:
    """The design's ParallelSprings: joints checked (actuated, the right kind), catalog rows looked up."""
    from .springs.parallel import ParallelSpring, SpringBounds

    if not parsed.springs:
        return ()
    by_key = {}
    for a in actuators:
        by_key[a.joint] = by_key[a.label] = a
    rows = None
    out, names = [], set()
    for e in parsed.springs:
        where = e["where"]
        a = by_key.get(e["joint"])
        if a is None:
            r.fail(f"{where}.joint", f"{e['joint']!r} is not an actuated joint; a parallel spring shares an actuated "
                                     f"joint's load (its mass rides with that drive); actuators: "
                                     f"{', '.join(x.label for x in actuators)}")
        k = base.joint_index(a.joint)
        if base.joint_kinds[k] != "revolute":
            r.fail(f"{where}.joint", f"{a.joint} is {base.joint_kinds[k]}; parallel springs act on revolute joints")
        name = e["name"] or f"{a.label}_{e['kind']}"
        if name in names:
            r.fail(f"{where}.name", f"spring name {name!r} appears twice; give each spring a name")
        names.add(name)
        stiffness, mass, dmax, lmax, part, source = e["stiffness"], e["mass_kg"], e["max_deflection"], e["max_load"], \
            "", "design file"
        if "part" in e:
            from .springs.catalog import find_row, load_spring_catalog

            if rows is None:
                try:
                    rows = load_spring_catalog(parsed.spring_catalog)
                except ExoOptError as exc:
                    r.fail("[spring_catalog]", str(exc))
            try:
                row = find_row(rows, e["part"])
            except ExoOptError as exc:
                r.fail(f"{where}.part", str(exc))
            if row.spring_kind != e["kind"]:
                r.fail(f"{where}.part", f"{row.id} is a {row.kind} spring; a {e['kind']} spring needs a "
                                        f"{'torsion' if e['kind'] == 'torsion' else 'extension'} row")
            stiffness, part, source = row.stiffness, row.id, row.source
            mass = row.mass_kg if mass is None else mass
            dmax = row.max_deflection if dmax is None else dmax
            lmax = row.max_load if lmax is None else lmax
        j = base.plant.GetJointByName(a.joint)
        bounds = None if e["bounds"] is None else SpringBounds(**e["bounds"])
        common = dict(name=name, kind=e["kind"], joint=a.joint, label=a.label, stiffness=stiffness,
                      mass_kg=0.0 if mass is None else mass, max_deflection=math.inf if dmax is None else dmax,
                      max_load=math.inf if lmax is None else lmax, part=part, source=source, bounds=bounds)
        if e["kind"] == "torsion":
            neutral = e["neutral"]
            if "preload" in e:
                if stiffness <= 0:
                    r.fail(f"{where}.preload_Nm", "a preload needs a stiffness above 0")
                neutral = e["preload"] / stiffness
            out.append(ParallelSpring(neutral_rad=neutral, **common))
        else:
            out.append(ParallelSpring(parent_body=j.parent_body().name(), parent_point_m=e["parent_point_m"],
                                      child_body=j.child_body().name(), child_point_m=e["child_point_m"], **common))
    return tuple(out)


def _recording_path(r: "_Reader", path: Path, key: str) -> Path:
    """A [[motions]] file made absolute; a symlink loop refused naming the key (issue 26, second pass)."""
    from .files import resolve_path

    try:
        return resolve_path(path, "recording")
    except ExoOptError as exc:
        r.fail(key, str(exc))
