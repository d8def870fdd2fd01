"""Drive sizing with mass feedback, for the actuators of any design (exo_opt.design).

Seed 001_ab6dbec3f0a6a0d3.txt, Sect. 2.7, sizes by hand, wrist first: a drive for z8-z6, its
mass added to the arm, then z5, then z4-z2. `size_sequential` does the same for any design:
for its actuated joints from the deepest in the kinematic tree to the most proximal it selects
the lightest feasible drive (exo_opt.actuators.select) for the torques of every motion given,
with the masses of the drives chosen so far placed at their drive bodies, and repeats the whole
chain until no selection changes. `size_global` minimises the total drive mass over all
joints together by branch and bound, truncated to the `levels` (default 6) lightest feasible
mass levels per joint: exact when the optimum uses no heavier level (checked against an
exhaustive search on small catalogs in tests/test_sizing.py), otherwise the best assignment
found, never heavier than sequential (its incumbent). Torques come from
exo_opt.actuators.torque_basis: the plant's inverse dynamics evaluated once per site, so a
candidate costs no new pass.

Every joint may have its own options (`JointOptions`): the rating assumptions (max winding
temperature, peak current, supply voltage: drive.DriveAssumptions), the designer's filters (max
ratio, max reflected inertia J·N², max diameter: drive.DriveConstraints) and the manufacturers
allowed. `run_sizing` builds one set of drives per distinct (assumptions, manufacturers).

Unverified checks: by default (`allow_unverified=False`) a drive is selectable only when every
check can be made from its data (strict selection). With `allow_unverified=True` drives whose
thermal, speed or inertia data are missing may be chosen and the checks they could not make are
listed; with the packaged catalog, drives of unknown mass, peak or continuous rating are left
out even then (no placeholders), while a user's catalog keeps them (their mass fed back as the
design's drive mass) and the result says so.

Where a drive's mass loads is the design's choice (its drive body); its rotor inertia J N^2 loads
only its own joint.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import ExoOptError
from .drive import DEFAULT_ASSUMPTIONS, DriveArrays, DriveAssumptions, DriveConstraints, constraint_mask
from .requirements import NONE as NO_REQUIREMENTS, Requirements
from .select import MARGIN_TOL, trapezoid_weights
from .torque_basis import Site, TorqueBasis, distal_to_proximal, torque_basis

MAX_ITERATIONS = 10


@dataclass(frozen=True)
class JointOptions:
    """What a designer fixes for one joint's drive: rating assumptions, filters, manufacturers."""

    assumptions: DriveAssumptions = DEFAULT_ASSUMPTIONS
    constraints: DriveConstraints | None = None
    manufacturers: tuple[str, ...] = ()  # () = every manufacturer of the catalog
    requirements: Requirements = NO_REQUIREMENTS  # capability and transparency (exo_opt.actuators.requirements)

    def __post_init__(self):
        if not isinstance(self.assumptions, DriveAssumptions):
            raise ExoOptError(f"assumptions must be a DriveAssumptions, got {type(self.assumptions).__name__}")
        if self.constraints is not None and not isinstance(self.constraints, DriveConstraints):
            raise ExoOptError(f"constraints must be a DriveConstraints, got {type(self.constraints).__name__}")
        if self.constraints is not None and self.constraints.is_empty():
            object.__setattr__(self, "constraints", None)
        object.__setattr__(self, "manufacturers", tuple(self.manufacturers))
        if not isinstance(self.requirements, Requirements):
            raise ExoOptError(f"requirements must be a Requirements, got {type(self.requirements).__name__}")


@dataclass(frozen=True)
class JointNeed:
    """What one joint's drive must do beyond the motions (exo_opt.design.Requirements) and the states of its
    worst holding torque (requirements.HoldStates; None when no requirement needs it)."""

    requirements: Requirements
    hold: object = None


@dataclass(frozen=True)
class SizingResult:
    """The drive chosen per joint axis, with the ranking and how it was reached."""

    mode: str
    selections: dict  # axis -> select.Selection
    masses_kg: dict  # axis -> drive mass
    iterations: int
    history: tuple  # per iteration: {axis: drive id}
    motions: tuple[str, ...]
    seconds: float
    catalog: str
    nodes: int = 0  # global mode: branch-and-bound nodes visited
    notes: tuple[str, ...] = field(default_factory=tuple)
    design: str = ""
    sites: tuple[Site, ...] = ()
    options: Mapping[str, JointOptions] = field(default_factory=dict)  # axis -> options (run_sizing)
    timings: tuple["MotionTiming", ...] = ()  # how each motion was timed, in `motions` order
    drives: Mapping = field(default_factory=dict)  # axis -> the chosen exo_opt.actuators.drive.Drive
    limb_inertia: Mapping[str, float] = field(default_factory=dict)  # axis -> least M_jj, kg·m² (requirements.py)
    infeasible: Mapping[str, dict] = field(default_factory=dict)  # axis -> select.shortfall (partial answers)

    @property
    def total_mass_kg(self) -> float:
        return float(sum(self.masses_kg.values()))


@dataclass(frozen=True)
class MotionTiming:
    """How one motion the drives were sized for was timed: its law, duration and limits (SI; None: not given)."""

    motion: str
    law: str  # cosine | minjerk | toppra | ruckig | optimal
    duration_s: float
    max_velocity_rad_s: float | None = None  # every joint (the model's own joint speed limits apply too)
    max_acceleration_rad_s2: float | None = None
    max_jerk_rad_s3: float | None = None
    corridor_deg: float | None = None
    how: str = ""  # e.g. the sizing loop's "toppra under 0.78 × the envelopes of the drives of step 1"

    def as_dict(self) -> dict:
        return {"law": self.law, "duration_s": self.duration_s, "max_velocity_rad_s": self.max_velocity_rad_s,
                "max_acceleration_rad_s2": self.max_acceleration_rad_s2, "max_jerk_rad_s3": self.max_jerk_rad_s3,
                "corridor_deg": self.corridor_deg, **({"how": self.how} if self.how else {})}


def motion_timing(basis: TorqueBasis, how: str = "") -> MotionTiming:
    """The MotionTiming of a torque basis (its recorded Timing, default the cosine law; its trajectory's duration)."""
    from ..motion.timing import Timing

    t = basis.timing or Timing()
    return MotionTiming(basis.motion, t.kind, float(basis.traj.t[-1] - basis.traj.t[0]), t.max_velocity,
                        t.max_acceleration, t.max_jerk, None if t.corridor is None else float(np.degrees(t.corridor)),
                        how)


def _site(bases: list[TorqueBasis], axis: str) -> Site:
    for s in bases[0].sites:
        if s.label == axis:
            return s
    raise ExoOptError(f"no actuator {axis!r}; actuators: {', '.join(s.label for s in bases[0].sites)}")


def site_labels(bases: list[TorqueBasis]) -> tuple[str, ...]:
    return tuple(s.label for s in bases[0].sites)


def sizing_order(bases: list[TorqueBasis]) -> tuple[str, ...]:
    """Site labels deepest first (z8 ... z2 for glowinski9, the seed's order)."""
    return tuple(s.label for s in distal_to_proximal(bases[0].sites))


def per_axis(value, labels, kind: type, what: str) -> dict:
    """{label: value} from one value for every joint or a mapping label -> value (missing labels: None)."""
    if value is None or isinstance(value, kind):
        return {a: value for a in labels}
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(labels))
        if unknown:
            raise ExoOptError(f"{what} given for {', '.join(unknown)}, which are not actuators; actuators: "
                              f"{', '.join(labels)}")
        for k, v in value.items():
            if v is not None and not isinstance(v, kind):
                raise ExoOptError(f"{what} for {k!r} must be a {kind.__name__}, got {type(v).__name__}")
        return {a: value.get(a) for a in labels}
    raise ExoOptError(f"{what} must be a {kind.__name__} or a dict actuator -> {kind.__name__}, "
                      f"got {type(value).__name__}")


_REQUIREMENTS: dict = {}  # joint_requirement_for's memo: (basis ids, axis, non-zero masses) -> (bases, requirement)
_REQUIREMENTS_MAX = 1024


def joint_requirement_for(bases: list[TorqueBasis], axis: str, masses: dict, need: JointNeed | None = None):
    """The selection requirement of joint `axis` over every motion, drives of `masses` in place.

    Memoised on the bases (by identity) and the non-zero masses in their order (the order the torques are
    summed in), so a repeat returns the same object, its speed-torque hull computed once: sizings of the
    same bases (sequential under many caps, global's nodes) meet the same loads again and again.
    """
    key = (tuple(map(id, bases)), axis, tuple((k, float(m)) for k, m in masses.items() if m), id(need))
    hit = _REQUIREMENTS.get(key)
    if (hit is not None and len(hit[0]) == len(bases) and all(x is y for x, y in zip(hit[0], bases))
            and hit[2] is need):
        return hit[1]
    req = _joint_requirement(bases, axis, masses)
    if need is not None and not need.requirements.is_empty():
        r = need.requirements
        hold = need.hold.torque(axis, _site(bases, axis).joint_index, masses) if need.hold is not None else 0.0
        req = replace(req, hold_torque=hold, min_speed=float(r.min_speed_rad_s or 0.0), hold_continuous=r.hold_range,
                      min_peak_torque=float(r.min_peak_torque_Nm or 0.0))
    if len(_REQUIREMENTS) >= _REQUIREMENTS_MAX:
        _REQUIREMENTS.clear()
    _REQUIREMENTS[key] = (tuple(bases), req, need)
    return req


# _joint_requirement's memo: (axis, joint, the motions' names and trajectories, torque bytes) -> requirement
_BY_CONTENT: dict = {}
_LOCAL_MEMO_MAX = 512  # its hits and _select_for_once's come within one co-selection step: a few hundred entries


def _joint_requirement(bases: list[TorqueBasis], axis: str, masses: dict):
    """The requirement from the joint's torques along the bases' trajectories; the same object for the same
    torques (bit for bit) along the same trajectories (the same objects): bases that differ only at other joints
    (co-selection's trials: a parallel spring changes its own joint's torque and, by its mass, the proximal ones')
    give the distal joints the same requirement, whose selection size_sequential then reuses (issue 24)."""
    from .select import JointMotion, joint_requirement

    site = _site(bases, axis)
    j = site.joint_index
    taus = _joint_torques(bases, j, masses)
    key = (axis, site.joint, tuple((b.motion, id(b.traj)) for b in bases), b"".join(t.tobytes() for t in taus))
    hit = _BY_CONTENT.get(key)
    if hit is not None and len(hit[0]) == len(bases) and all(x is b.traj for x, b in zip(hit[0], bases)):
        return hit[1]
    req = joint_requirement(site.joint, [JointMotion(b.motion, b.traj.t, tau, b.traj.v[:, j], b.traj.a[:, j])
                                         for b, tau in zip(bases, taus)])
    if len(_BY_CONTENT) >= _LOCAL_MEMO_MAX:
        _BY_CONTENT.clear()
    _BY_CONTENT[key] = (tuple(b.traj for b in bases), req)  # the trajectories kept: their ids stay theirs
    return req


_STACKED: dict = {}  # _joint_torques' memo: (labels, ids of a basis' unit torques) -> (them, stacked (K, N, n))


def _joint_torques(bases: list[TorqueBasis], j: int, masses: dict) -> list[np.ndarray]:
    """Column j of each basis' torques with `masses` (TorqueBasis.torques: base + m·unit in the masses' order, a
    zero mass skipped), by the compiled joint_torques where numba is installed (the same IEEE operations in the
    same order, so the same bits: tests/test_envelope_runs.py), else numpy's column operations."""
    from ..rnea import compiled_kernel

    labels = tuple(masses)
    kernel = compiled_kernel("joint_torques")
    if kernel is None or any(not set(labels) <= b.unit.keys() or b.base.dtype != np.float64
                             or any(b.unit[k].dtype != np.float64 for k in labels) for b in bases):  # numpy's rules
        taus = []
        for b in bases:
            tau = b.base[:, j].copy()
            for k, m in masses.items():
                if m:
                    tau += m * b.unit[k][:, j]
            taus.append(tau)
        return taus
    ms = np.array([float(m) for m in masses.values()])
    taus = []
    for b in bases:
        units = tuple(b.unit[k] for k in labels)
        key = (labels, tuple(map(id, units)))
        hit = _STACKED.get(key)
        if hit is None or any(x is not y for x, y in zip(hit[0], units)):
            if len(_STACKED) >= 64:
                _STACKED.clear()
            hit = _STACKED[key] = (units, np.stack([np.asarray(u, dtype=float) for u in units])
                                   if labels else np.zeros((0,) + b.base.shape))  # the arrays kept: ids stay theirs
        base = np.ascontiguousarray(b.base, dtype=float)
        tau = np.empty(base.shape[0])
        kernel(base, hit[1], ms, j, tau)
        taus.append(tau)
    return taus


_SELECTED: dict = {}  # _select_for_once's memo: (ids of requirement, drives, constraints; options) -> (them, Selection)


def _select_for_once(drives: DriveArrays, req, top, ambient_C, strict, constraints, count):
    """select_for, made once per (requirement object, drives, constraints, options): the same inputs give the same
    Selection (a refusal is not kept: it raises again)."""
    key = (id(req), id(drives), id(constraints), int(top), float(ambient_C), bool(strict), bool(count))
    hit = _SELECTED.get(key)
    if hit is not None and hit[0] is req and hit[1] is drives and hit[2] is constraints:
        return hit[3]
    sel = select_for(drives, req, top, ambient_C, strict, constraints, count)
    if len(_SELECTED) >= _LOCAL_MEMO_MAX:
        _SELECTED.clear()
    _SELECTED[key] = (req, drives, constraints, sel)
    return sel


def loading_sites(bases: list[TorqueBasis]) -> dict[str, tuple[str, ...]]:
    """axis -> the sites whose drive mass changes that axis's torque (non-zero unit torque) in some motion."""
    labels = site_labels(bases)
    out = {}
    for p in labels:
        j = _site(bases, p).joint_index
        scale = max(max(float(np.max(np.abs(b.unit[k][:, j]))) for b in bases) for k in labels)
        out[p] = tuple(k for k in labels
                       if max(float(np.max(np.abs(b.unit[k][:, j]))) for b in bases) > 1e-12 * max(scale, 1.0))
    return out


def feedback_mass(site: Site, cand) -> float:
    """The mass fed back for a chosen drive: its own, or the design's drive mass where the catalog has none."""
    return float(cand.mass_kg) if cand.mass_kg is not None else float(site.default_mass_kg)


def paper_kit_drives(catalog) -> tuple:
    """The paper's three combined kits (Sect. 2.7) as drives: mass and max output torque as printed.

    Each kit enters as one motor carrying the kit's mass and a 1:1 stage carrying the kit's
    max torque (the ratio is not given; JSON and reports show it as null). Every other check
    (RMS, speed, speed-torque line, thermal, reflected inertia) is unverified for a kit.
    """
    from .catalog import Gearhead, Motor
    from .drive import Drive

    if not catalog.paper_drives:
        raise ExoOptError(f"catalog {catalog.path} has no [[paper_drive]] rows; --paper-kits needs them")
    out = []
    for k in catalog.paper_drives:
        motor = Motor(id=k.id, name=f"paper kit {k.motor} + {k.gearhead}", mass=k.mass, row=k.row)
        gear = Gearhead(id=f"{k.gearhead} (kit)", ratio=1.0, max_intermittent_torque=k.max_torque,
                        efficiency=k.max_efficiency, mass=0.0)
        out.append(Drive(motor, gear))
    return tuple(out)


def build_bases(design, motions, samples: int = 401, timing=None, context=None) -> list[TorqueBasis]:
    """Torque bases of the given motions (MotionSpec, or names of the design's motions), each timed.

    timing: one exo_opt.motion.timing.Timing for every motion, a dict motion name -> Timing, or None
    (each motion's own timing, else the cosine law over its duration_s). context: a Context holding
    the parameters to size for (e.g. a subject's size); default the model's.
    """
    items = [design.motion(m) if isinstance(m, str) else m for m in motions]
    if not items:
        raise ExoOptError("no motions given; name the motions every drive must satisfy (--motions a,b)")
    if not design.actuators:
        raise ExoOptError(f"design {design.name} has no [[actuators]]: nothing to size")
    names = [m.name for m in items]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ExoOptError(f"motion {', '.join(twice)} is given twice; give each motion once (motion files are named "
                          "by their 'name' key, else their file name)")
    if isinstance(timing, Mapping):
        unknown = sorted(set(timing) - {m.name for m in items})
        if unknown:
            raise ExoOptError(f"timings given for {', '.join(unknown)}, which are not among the motions sized "
                              f"({', '.join(m.name for m in items)})")
        return [torque_basis(design, m, samples, timing.get(m.name), context=context) for m in items]
    return [torque_basis(design, m, samples, timing, context=context) for m in items]


def requirement_lower_bounds(req) -> tuple[float, float]:
    """(peak, RMS) lower bounds of a JointRequirement over every reflected inertia a >= 0 (N·m).

    The peak requirement max_t |τ_t + a·q̈_t| is convex and piecewise linear in a, so its least value
    on a >= 0 is at a = 0 or at a breakpoint of its envelope; each motion's mean square
    m0 + 2a·m1 + a²·m2 is least at a = max(0, -m1/m2).
    """
    from .select import _envelope

    c, m, breaks = req.envelope if req.envelope is not None else _envelope(req.tau, req.qdd)
    peak = float(np.min(req.peak_required(np.r_[0.0, breaks[breaks > 0]])))
    m0, m1, m2 = req.rms_moments.T
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(m2 > 0, np.maximum(0.0, -m1 / m2), 0.0)
    rms = float(np.sqrt(max(float(np.max(m0 + a * (2.0 * m1 + a * m2))), 0.0)))
    return peak, rms


_MASS_ORDER: dict[int, tuple] = {}  # id(DriveArrays) -> (the arrays, their indices lightest first, sorted masses)


def mass_order(drives: DriveArrays) -> tuple[np.ndarray, np.ndarray]:
    """(indices, masses): the drives lightest first (unknown masses last), cached per DriveArrays."""
    hit = _MASS_ORDER.get(id(drives))
    if hit is None or hit[0] is not drives:
        mass = np.where(np.isnan(drives.mass), np.inf, drives.mass)
        order = np.argsort(mass, kind="stable")
        if len(_MASS_ORDER) >= 16:
            _MASS_ORDER.clear()
        hit = _MASS_ORDER[id(drives)] = (drives, order, mass[order])
    return hit[1], hit[2]


FIRST_BLOCK = 512  # lightest-first search: drives in the first block; each next block is 4× larger


@dataclass(frozen=True)
class _SortedView:
    """The drives a joint's constraints allow (and, strict, with every check verified), lightest first, with the
    arrays select_for's necessary conditions read, in that order; and the whole set's exclusion counts."""

    drives: DriveArrays
    constraints: object
    index: np.ndarray  # into drives, lightest first (stable: equal masses in index order)
    mass: np.ndarray  # their masses (unknown: inf, last)
    peak: np.ndarray
    continuous: np.ndarray
    speed: np.ndarray
    continuous_speed: np.ndarray
    excluded: dict  # {**drives.excluded, **constraint exclusions}: a Selection's `excluded`
    # the arrays select.evaluate's margins read, in the same order (`_first_feasible`): reflected inertia, the line's
    # (u, v), current per torque, no-load current, resistance, thermal resistance, max winding temperature
    checks: tuple | None = None


_VIEWS: dict = {}  # (id(DriveArrays), constraints (by value), strict) -> _SortedView, least recently used first


def _sorted_view(drives: DriveArrays, constraints, strict: bool) -> _SortedView:
    """The _SortedView of (drives, resolved constraints, strict), built once (issue 24: select_for ran the
    constraint mask and the necessary conditions over all 84,392 drives at each of ~19,000 selections).

    Kept by the constraints' value (a frozen DriveConstraints: the transparency grid makes equal ones anew for each
    sizing), and a constrained view is cut from the unconstrained one (the same drives in the same order: the mass
    order of the drives both masks keep, its arrays' values), not gathered from the whole set again."""
    key = (id(drives), constraints, bool(strict))
    hit = _VIEWS.get(key)
    if hit is not None and hit.drives is drives and hit.constraints == constraints:
        _VIEWS[key] = _VIEWS.pop(key)  # the most recently used last
        return hit
    if constraints is not None:
        base = _sorted_view(drives, None, strict)
        allowed, excluded = constraint_mask(drives, constraints)
        inside = allowed[base.index]
        view = _SortedView(drives, constraints, base.index[inside], base.mass[inside],
                           *(x[inside] for x in (base.peak, base.continuous, base.speed, base.continuous_speed)),
                           {**drives.excluded, **excluded}, tuple(x[inside] for x in base.checks))
    else:
        allowed, excluded = constraint_mask(drives, None)
        if strict:
            allowed = allowed & (drives.n_unverified == 0)
        order, mass = mass_order(drives)
        inside = allowed[order]
        idx = order[inside]
        from .select import _line_coefficients

        u, v = _line_coefficients(drives)
        view = _SortedView(drives, constraints, idx, mass[inside], *(np.ascontiguousarray(x[idx], dtype=float) for x in (
            drives.peak_torque, drives.continuous_torque, drives.speed_limit, drives.continuous_speed_limit)),
            {**drives.excluded, **excluded}, tuple(np.ascontiguousarray(x[idx], dtype=float) for x in (
                drives.reflected_inertia, u, v, drives.current_per_torque, drives.no_load_current, drives.resistance,
                drives.thermal_resistance, drives.max_winding_temperature)))
    while len(_VIEWS) >= 16:  # ~4 MB each on the packaged catalog: the least recently used goes (the unconstrained
        _VIEWS.pop(next(iter(_VIEWS)))  # view each constrained one is cut from stays: it is used at every cut)
    _VIEWS.pop(key, None)
    _VIEWS[key] = view
    return view


def _blocks(view: _SortedView, p_min: float, c_min: float, s_min: float, cs_min: float):
    """The drives of `view` with peak, continuous torque, speed and continuous speed at least these, lightest first,
    in blocks (indices into the DriveArrays) of FIRST_BLOCK, then 4× larger each, never splitting a mass level.
    Compiled where numba is installed (exo_opt._rnea_numba.next_block: it stops at the block, not after all
    84,392 drives), else numpy; the same blocks."""
    kernel = _block_kernel()
    size = FIRST_BLOCK
    if kernel is not None:
        start, n_all = 0, len(view.index)
        found = np.empty(n_all, dtype=np.int64)  # this call's own (a shared scratch would race between threads)
        while start < n_all:
            n, start = kernel(view.peak, view.continuous, view.speed, view.continuous_speed, view.mass, float(p_min),
                              float(c_min), float(s_min), float(cs_min), start, size, found)
            if n == 0:
                return
            yield view.index[found[:n]]
            size *= 4
        return
    inside = ((view.peak >= p_min) & (view.continuous >= c_min) & (view.speed >= s_min)
              & (view.continuous_speed >= cs_min))
    idx, mass = view.index[inside], view.mass[inside]
    start = 0
    while start < len(idx):
        stop = min(start + size, len(idx))
        while stop < len(idx) and mass[stop] == mass[stop - 1]:
            stop += 1
        yield idx[start:stop]
        start, size = stop, size * 4


def _block_kernel():
    """exo_opt._rnea_numba.next_block where numba is installed, else None."""
    from ..rnea import compiled_kernel

    return compiled_kernel("next_block")


# a margin select.evaluate computes within this of the feasibility threshold -MARGIN_TOL is judged by numpy itself:
# the compiled margins are the same formulas in scalar float64, a few ulps (~1e-15 of margins near 0) from numpy's
_FIRST_SLACK = 1e-9


def _first_feasible(view: _SortedView, req, p_min: float, c_min: float, s_min: float, cs_min: float,
                    ambient_C: float, strict: bool):
    """The drives (indices into the DriveArrays) of the lightest mass level of `view` that holds a feasible drive,
    found by exo_opt._rnea_numba.first_feasible (every check of select.evaluate, drive by drive, lightest first);
    the level's drives the kernel finds failing a check by more than _FIRST_SLACK are left out. None where that
    kernel cannot decide (numba missing, not strict, capability requirements, a margin within _FIRST_SLACK of the
    threshold before a feasible drive, no feasible drive): select_for's blocks then. select_drive on these drives
    makes the blocks' choice: the blocks never split a mass level, every lighter drive and every drive left out
    fails a check by more than the slack (so is infeasible), and the ranking is lightest first (ties: margin, then
    index). Only the line check's exact pass (a BLAS product over the rows passed together) can differ from the
    blocks' in its last bits (tests/test_select_first_feasible.py)."""
    from ..rnea import compiled_kernel

    kernel = compiled_kernel("first_feasible")
    if (kernel is None or not strict or view.checks is None or req.min_speed > 0 or req.hold_continuous
            or req.min_peak_torque > 0 or req.envelope is None or isinstance(ambient_C, bool)
            or not isinstance(ambient_C, (int, float)) or not math.isfinite(ambient_C)):
        return None
    from .select import COPPER_ALPHA, REFERENCE_TEMPERATURE_C

    c, m, _ = req.envelope
    keep = np.empty(len(view.mass), dtype=np.bool_)  # this call's own (a shared scratch would race between threads)
    ok, lo, hi = kernel(view.peak, view.continuous, view.speed, view.continuous_speed, view.mass, *view.checks,
                        np.ascontiguousarray(c, dtype=float), np.ascontiguousarray(m, dtype=float),
                        np.ascontiguousarray(req.rms_moments, dtype=float), float(req.peak_speed), float(req.rms_speed),
                        *(np.ascontiguousarray(x, dtype=float) for x in (req.tau, req.qdd, req.speed)),
                        float(p_min), float(c_min), float(s_min), float(cs_min), float(ambient_C), COPPER_ALPHA,
                        REFERENCE_TEMPERATURE_C, MARGIN_TOL, _FIRST_SLACK, keep)
    if not ok:
        return None
    return view.index[lo:hi][keep[lo:hi]]


_GROUP_MAX = 16  # _select_group's scalar pass: a mass level of at most this many drives (else numpy's evaluate)


def _div(a: float, b: float) -> float:
    """a / b with IEEE's results where b is 0 (±inf, NaN for 0/0), as numpy divides."""
    if b != 0.0 or a != a or b != b:
        return a / b
    return math.nan if a == 0.0 else math.copysign(math.inf, a) * math.copysign(1.0, b)


def _max(a: float, b: float) -> float:
    """np.maximum of two floats (a NaN wins)."""
    return a if (a >= b or a != a) else b


def _select_group(drives: DriveArrays, group: np.ndarray, req, ambient_C: float, strict: bool, constraints, excluded):
    """`_select_subset(drives, group, req, 1, ambient_C, strict, constraints, excluded)` for a small group (one mass
    level of `_first_feasible`), the same Selection bit for bit, without numpy's per-call cost on a handful of
    drives (issue 24: ~4,300 selections of a glowinski9 spring co-design, ~0.5 ms each in select.evaluate and
    select.candidate): each drive's margins in Python floats with select.evaluate's operations in its order (IEEE
    arithmetic is the same bits in a scalar as in numpy's elementwise loops), the line check's probe and exact
    pass by the requirement's own numpy methods on the rows evaluate would pass them (the same matrix, so the same
    BLAS bits), ranked and recorded as select.ranked_top and select.candidate do. None: none of them is feasible
    (the caller then searches as before)."""
    from .drive import AMBIENT
    from .select import (MARGIN_CHECKS, Candidate, Selection, _line_coefficients, _nan_to_one, _resolve)
    from .drive import COPPER_ALPHA, REFERENCE_TEMPERATURE_C

    if req.min_speed > 0 or req.hold_continuous or req.min_peak_torque > 0 or req.envelope is None:
        return None  # capability requirements: evaluate's own margins
    ambient_C = AMBIENT.check(ambient_C)
    con = _resolve(constraints, req.joint)
    alpha = COPPER_ALPHA
    k0 = 1.0 + alpha * (ambient_C - REFERENCE_TEMPERATURE_C)
    gi = [int(x) for x in group]
    col = {f: getattr(drives, f)[group].tolist() for f in (
        "reflected_inertia", "peak_torque", "continuous_torque", "speed_limit", "continuous_speed_limit",
        "current_per_torque", "no_load_current", "resistance", "thermal_resistance", "max_winding_temperature",
        "mass", "diameter", "friction_torque", "backdrive_torque", "efficiency")}
    u_all, v_all = _line_coefficients(drives, group)
    u_l, v_l = u_all.tolist(), v_all.tolist()
    nu = drives.n_unverified[group].tolist()
    c_env, m_env, breaks = req.envelope
    moments = req.rms_moments.tolist()
    tol = MARGIN_TOL
    rows = []
    for r in range(len(gi)):
        a = col["reflected_inertia"][r]
        worst = None
        for m0, m1, m2 in moments:
            x = m0 + a * (2.0 * m1 + a * m2)
            worst = x if worst is None else _max(worst, x)
        rms = math.sqrt(_max(worst, 0.0))
        k = int(np.searchsorted(breaks, a, side="right"))
        last = len(c_env) - 1
        peak = float(c_env[k]) + float(m_env[k]) * a
        for j in (min(max(k - 1, 0), last), min(max(k + 1, 0), last)):
            peak = _max(peak, float(c_env[j]) + float(m_env[j]) * a)
        cpt, i0 = col["current_per_torque"][r], col["no_load_current"][r]
        res, rth, tmax = col["resistance"][r], col["thermal_resistance"][r], col["max_winding_temperature"][r]
        current = rms * cpt + (i0 if cpt > 0 else 0.0)
        rr = res * rth
        p0 = current * current * rr
        dT = _div(p0 * k0, 1.0 - alpha * p0) if alpha * p0 < 1.0 else math.inf
        if rr > 0:
            head = _max(tmax - ambient_C, 0.0)
            q = _div(head, (k0 + alpha * head) * res * rth)
            i_max = math.sqrt(q) if q >= 0 else math.nan
        else:
            i_max = math.inf
        limit = _div(_max(i_max - i0, 0.0), cpt) if cpt > 0 else math.inf
        thermal = 1.0 - _div(rms, limit)
        margins = {
            "peak_torque": 1.0 - _div(peak, col["peak_torque"][r]),
            "rms_torque": 1.0 - _div(rms, col["continuous_torque"][r]),
            "peak_speed": 1.0 - _div(req.peak_speed, col["speed_limit"][r]),
            "continuous_speed": 1.0 - _div(req.rms_speed, col["continuous_speed_limit"][r]),
            "thermal": 1.0 if thermal != thermal else thermal,
            "min_speed": 1.0, "hold": 1.0, "min_peak_torque": 1.0,
        }
        margins = {c: _nan_to_one(x) for c, x in margins.items()}
        other = min(margins.values())
        u, v = u_l[r], v_l[r]
        lower = _max(v * peak, u * req.peak_speed)
        upper = u * req.peak_speed + v * peak
        rows.append([margins, other, lower, upper, lower, upper <= lower, rms, peak, dT, limit])
    # the line check's probe and exact pass: evaluate's numpy expressions, on the rows it would pass them
    need = [r for r, x in enumerate(rows) if x[1] >= -tol and 1.0 - x[2] >= -tol and x[1] > 1.0 - x[3]]
    if need:
        ia = np.array(need)
        a_n = drives.reflected_inertia[group][ia]
        p = req.probe
        x = np.abs(req.tau[p][None, :] + a_n[:, None] * req.qdd[p][None, :])
        probe = (u_all[ia, None] * req.speed[p][None, :] + v_all[ia, None] * x).max(axis=1)
        use = np.maximum(np.array([rows[r][4] for r in need]), probe)
        for r, val in zip(need, use.tolist()):
            rows[r][4] = val
        still = [k for k, r in enumerate(need) if 1.0 - rows[r][4] >= -tol]
        if still:
            ib = ia[still]
            exact = req.line_usage(a_n[still], u_all[ib], v_all[ib])
            for k, val in zip(still, exact.tolist()):
                rows[need[k]][4] = val
                rows[need[k]][5] = True
    best, best_key = None, None
    for r, row in enumerate(rows):
        margins = row[0]
        margins["speed_torque_line"] = 1.0 - row[4]
        margin, binding = margins[MARGIN_CHECKS[0]], 0
        for k, c in enumerate(MARGIN_CHECKS[1:], 1):
            if margins[c] < margin:
                margin, binding = margins[c], k
        row.append(margin)
        feasible = not (margin < -tol) and (nu[r] == 0 or not strict)
        row.append(feasible)
        if feasible:
            mass = col["mass"][r]
            key = (math.inf if mass != mass else mass, nu[r], -margin)
            if best is None or key < best_key:
                best, best_key = r, key
    if best is None or any(x != x for row in rows for x in row[0].values()):
        return None  # none feasible, or a NaN margin (numpy's minimum and nanmin rules then decide: never met)
    r = best
    margins, usage = {c: _nan_to_one(rows[r][0][c]) for c in MARGIN_CHECKS}, rows[r][4]
    i = gi[r]
    if not rows[r][5]:
        usage = float(req.line_usage(drives.reflected_inertia[i:i + 1], u_all[r:r + 1], v_all[r:r + 1])[0])
        margins["speed_torque_line"] = 1.0 - usage
    binding = min(MARGIN_CHECKS, key=lambda c: margins[c])
    d = drives.drives[i]
    mass, dia = col["mass"][r], col["diameter"][r]
    _, _, _, _, _, _, rms, peak, dT, limit = rows[r][:10]
    with np.errstate(divide="ignore", invalid="ignore"):
        rev = float(2.0 - 1.0 / np.float64(col["efficiency"][r]))
    cand = Candidate(
        index=i, drive_id=d.id, motor=d.motor.id, gearhead=d.gearhead.id, ratio=d.ratio,
        mass_kg=None if mass != mass else mass, margin=margins[binding], binding=binding,
        margins=margins, unverified=d.missing(), feasible=True,
        peak_required_Nm=peak, rms_required_Nm=rms,
        peak_available_Nm=col["peak_torque"][r], continuous_available_Nm=col["continuous_torque"][r],
        speed_required_rad_s=float(req.peak_speed), speed_available_rad_s=col["speed_limit"][r],
        line_usage=usage, winding_temperature_C=ambient_C + dT,
        reflected_inertia_kg_m2=col["reflected_inertia"][r],
        thermal_available_Nm=limit, max_winding_temperature_C=col["max_winding_temperature"][r],
        diameter_mm=None if dia != dia else dia * 1e3, notes=d.notes(),
        rms_speed_required_rad_s=float(req.rms_speed),
        continuous_speed_available_rad_s=col["continuous_speed_limit"][r],
        unchecked=d.unchecked(), hold_torque_Nm=req.hold_torque, min_speed_rad_s=req.min_speed,
        min_speed_usage=0.0, min_peak_torque_Nm=req.min_peak_torque,
        friction_torque_Nm=col["friction_torque"][r], backdrive_torque_Nm=col["backdrive_torque"][r],
        reverse_efficiency=rev,
    )
    return Selection(req.joint, cand, (cand,), None, len(drives), strict, float(ambient_C), drives.assumptions,
                     con, dict(excluded))


def select_for(drives: DriveArrays, req, top: int = 1, ambient_C: float = 25.0, strict: bool = True,
               constraints: DriveConstraints | None = None, count: bool = True):
    """select.select_drive, exactly, on the drives that meet its necessary conditions only.

    A drive whose peak or continuous torque is below the requirement's lower bounds
    (`requirement_lower_bounds`), whose speed limit is below the peak speed, or (strict) with an
    unverified check cannot be feasible, so the feasible set, the ranking and n_feasible are those of
    the whole set; n_candidates and the constraints' exclusion counts are the whole set's. With no
    feasible drive the whole set is evaluated, for select's message on the closest one.
    count=False (top 1 only): the remaining drives the joint's constraints allow are searched lightest first
    in blocks that never split a mass level, stopping at the first block with a feasible drive: the same
    choice (the ranking is lightest first, so the lightest feasible mass level lies whole in that block, and
    a drive the constraints exclude is never feasible), without counting the feasible drives (n_feasible None).
    """
    from .select import _resolve, select_drive

    peak, rms = requirement_lower_bounds(req)
    slack = 1.0 - 2.0 * MARGIN_TOL
    if not count and top == 1:
        view = _sorted_view(drives, _resolve(constraints, req.joint), strict)
        group = _first_feasible(view, req, peak * slack, rms * slack, req.peak_speed * slack, req.rms_speed * slack,
                                ambient_C, strict)
        if group is not None:
            sel = (_select_group(drives, group, req, ambient_C, strict, constraints, view.excluded)
                   if len(group) <= _GROUP_MAX else None)
            if sel is None:
                sel = _select_subset(drives, group, req, top, ambient_C, strict, constraints, view.excluded)
            if sel is not None:
                return replace(sel, n_feasible=None)
        for block in _blocks(view, peak * slack, rms * slack, req.peak_speed * slack, req.rms_speed * slack):
            sel = _select_subset(drives, block, req, top, ambient_C, strict, constraints, view.excluded)
            if sel is not None:
                return replace(sel, n_feasible=None)
        return select_drive(drives, req, top, ambient_C, strict, constraints=constraints)
    keep = ((drives.peak_torque >= peak * slack) & (drives.continuous_torque >= rms * slack)
            & (drives.speed_limit >= req.peak_speed * slack)
            & (drives.continuous_speed_limit >= req.rms_speed * slack))
    if strict:
        keep &= drives.n_unverified == 0
    idx = np.flatnonzero(keep)
    if len(idx) > len(drives) // 2:  # copying most of the arrays costs more than it saves
        return select_drive(drives, req, top, ambient_C, strict, constraints=constraints)
    return (_select_subset(drives, idx, req, top, ambient_C, strict, constraints)
            or select_drive(drives, req, top, ambient_C, strict, constraints=constraints))


def _select_subset(drives: DriveArrays, idx, req, top, ambient_C, strict, constraints, excluded=None):
    """select_drive on drives.subset(idx) with indices, candidate count and exclusions of the whole set; None: none
    fits. excluded: the whole set's exclusions where the caller has them (`_SortedView.excluded`)."""
    from .select import select_drive

    if not len(idx):
        return None
    try:
        sel = select_drive(drives.subset(idx), req, top, ambient_C, strict, constraints=constraints)
    except ExoOptError:
        return None
    if excluded is None:
        _, by_constraints = constraint_mask(drives, sel.constraints)
        excluded = {**drives.excluded, **by_constraints}
    return replace(sel, best=replace(sel.best, index=int(idx[sel.best.index])),
                   candidates=tuple(replace(c, index=int(idx[c.index])) for c in sel.candidates),
                   n_candidates=len(drives), excluded=dict(excluded))


class NoFeasibleDesign(ExoOptError):
    """No drive of the catalog fits some joint: the design as asked has no answer (exit status 1, not 2: the input
    was valid). `result` holds the partial sizing where one was made (SizingResult.infeasible names the joints)."""

    no_feasible_design = True  # exo_opt.cli: exit status 1

    def __init__(self, message: str, result: "SizingResult | None" = None):
        super().__init__(message)
        self.result = result


def _selection_error(exc: ExoOptError, mode: str, axis: str, iteration: int, masses: dict) -> ExoOptError:
    loads = ", ".join(f"{k} {m:.3g} kg" for k, m in masses.items() if m and k != axis)
    where = f"{mode} sizing, iteration {iteration}" + (f", with the drives chosen so far ({loads})" if loads else "")
    return NoFeasibleDesign(f"{exc} [{where}]")


_LOADS: dict = {}  # _loads' memo: ids of the unit torque arrays -> (those arrays, loads)


def _loads(bases: list[TorqueBasis], order) -> dict:
    """axis -> the masses (in `order`) whose unit torque at its joint is not exactly zero in some basis; the same
    for bases sharing their unit torques (the same arrays: co-selection's adjusted bases, ~1,000 sizings)."""
    units = tuple(b.unit[k] for b in bases for k in order)
    key = (tuple(order), tuple(map(id, units)))
    hit = _LOADS.get(key)
    if hit is not None and all(x is y for x, y in zip(hit[0], units)):
        return hit[1]
    loads = {a: tuple(k for k in order if any(np.any(b.unit[k][:, _site(bases, a).joint_index]) for b in bases))
             for a in order}
    if len(_LOADS) >= 64:
        _LOADS.clear()
    _LOADS[key] = (units, loads)  # the arrays kept: their ids stay theirs
    return loads


def size_sequential(drives, bases, top: int = 1, ambient_C: float = 25.0, strict: bool = True,
                    catalog: str = "", constraints=None, count: bool = True, needs=None,
                    partial: bool = False) -> SizingResult:
    """The paper's procedure, automated: distal to proximal, iterated until the selection is stable.

    drives: one DriveArrays for every joint, or a dict axis -> DriveArrays; constraints: one
    DriveConstraints, a dict axis -> DriveConstraints, or None. count=False: the same drives, found
    lightest first without counting the feasible ones (`select_for`; n_feasible None; top 1 only).
    needs: a dict axis -> JointNeed (capability requirements), or None. partial=True: a joint no drive fits is
    recorded (`SizingResult.infeasible`: select.shortfall) with the design's drive mass fed back for it, and the
    others are sized (their drives carry that mass); otherwise the first such joint raises NoFeasibleDesign.
    """
    t0 = time.perf_counter()
    order = sizing_order(bases)
    needs = needs or {}
    dsets = per_axis(drives, order, DriveArrays, "drives")
    cons = per_axis(constraints, order, DriveConstraints, "constraints")
    masses = {k: 0.0 for k in order}
    selections: dict = {}
    history = []
    infeasible: dict = {}
    # a joint's requirement depends only on the masses whose unit torque at its joint is not exactly zero (a
    # drive that does not load it adds exactly 0.0 at every sample): where those are the masses of the last
    # iteration, its requirement is the same numbers and so is select_for's choice, which is kept instead of being
    # made again (issue 24: the confirming last iteration re-made every selection)
    loads = _loads(bases, order)
    last: dict = {}  # axis -> the loading masses its kept selection was made under
    for iteration in range(1, MAX_ITERATIONS + 1):
        changed = False
        for axis in order:
            need = needs.get(axis)
            key = tuple(masses[k] for k in loads[axis])
            if axis in selections and last.get(axis) == key and (need is None or need.requirements.is_empty()):
                continue  # the same requirement numbers: the same selection, the same fed-back mass
            last.pop(axis, None)
            req = joint_requirement_for(bases, axis, masses, need)
            try:
                sel = _select_for_once(dsets[axis], req, top, ambient_C, strict, cons[axis], count)
            except ExoOptError as exc:
                if not partial:
                    raise _selection_error(exc, "sequential", axis, iteration, masses) from None
                from .select import evaluate, shortfall

                ev = evaluate(dsets[axis], req, ambient_C, prune=True, constraints=cons[axis])
                changed |= axis in selections or axis not in infeasible
                selections.pop(axis, None)
                infeasible[axis] = shortfall(dsets[axis], ev, strict)
                masses[axis] = float(_site(bases, axis).default_mass_kg)
                continue
            if axis not in selections or selections[axis].best.drive_id != sel.best.drive_id:
                changed = True
            infeasible.pop(axis, None)
            selections[axis] = sel
            masses[axis] = feedback_mass(_site(bases, axis), sel.best)
            last[axis] = key
        history.append({a: selections[a].best.drive_id if a in selections else None for a in order})
        if not changed:
            break
    else:
        raise ExoOptError(f"sequential sizing did not settle in {MAX_ITERATIONS} iterations; "
                          "the selection oscillates between drives — try --mode global")
    return SizingResult("sequential", selections, masses, iteration, tuple(history),
                        tuple(b.motion for b in bases), time.perf_counter() - t0, catalog,
                        design=bases[0].design, sites=bases[0].sites, timings=tuple(motion_timing(b) for b in bases),
                        drives=chosen_drives(dsets, selections), infeasible=infeasible)


def size_global(drives, bases, ambient_C: float = 25.0, strict: bool = True, catalog: str = "",
                incumbent: SizingResult | None = None, levels: int = 6, top: int = 1,
                constraints=None, needs=None, rank: bool = True, tight: bool = False) -> SizingResult:
    """Minimum total drive mass over all joints together (branch and bound, distal to proximal).

    At each joint the branches are its feasible drives grouped by distinct (fed-back) mass,
    lightest first (at most `levels` mass levels; within a level the highest-margin drive). A
    node is cut when its mass so far plus a lower bound on the drives still open reaches the best
    total found (`_MassBound`: for each open joint, the lightest drive whose peak AND continuous
    torque cover lower bounds of that joint's peak and RMS requirement over every admissible
    choice of the open drives). The sequential result is the starting incumbent, so global is
    never heavier than it. Candidates are examined in mass order in blocks, from each joint's
    pool of drives that meet the root's necessary conditions, and the scan stops at the levels'
    count or where no lighter total is possible. `top`: candidates listed per joint (the chosen
    drive first, then the best-ranked others under the final loads).

    A node's requirement counts the drives chosen so far, which for a serial chain sized distal
    first are all the drives that load the joint. Where a drive chosen later also loads a joint
    (`loading_sites`), each leaf is re-checked under its final masses; the search then covers the
    assignments whose partial loads admit each choice (still never heavier than sequential).
    rank=False: the chosen drives only (each checked under the final loads), without each joint's ranking and
    feasible count (`least_total_mass`: a total mass is all it reports).
    tight=True: the bound also requires the thermal limit, the speed-torque line and the RMS speed
    (`_MassBound.lightest_tight`). It is still a lower bound, so a cut subtree holds no leaf lighter than the
    best found then, every leaf the plain search accepts is met and accepted in the same order, and the best
    total and choice are the plain search's; only `nodes` is smaller (so not the count the reports print).
    """
    from .select import Selection, evaluate

    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or levels < 1:
        raise ExoOptError(f"levels must be a whole number >= 1, got {levels!r}")
    t0 = time.perf_counter()
    order = sizing_order(bases)
    dsets = per_axis(drives, order, DriveArrays, "drives")
    cons = per_axis(constraints, order, DriveConstraints, "constraints")
    needs = needs or {}
    incumbent = incumbent or size_sequential(dsets, bases, 1, ambient_C, strict, catalog, cons, needs=needs)
    best = {"mass": incumbent.total_mass_kg, "choice": {a: incumbent.selections[a].best.index for a in order}}
    loads = loading_sites(bases)
    # a joint loaded by a drive chosen after it (not a serial chain sized distal first) is re-checked at the leaves
    later = {a: set(loads[a]) & set(order[i + 1:]) for i, a in enumerate(order)}
    leaf_check = any(later.values())
    bound = _MassBound(dsets, cons, bases, strict, loads, needs, float(ambient_C) if tight else None)
    first_kg = best["mass"]
    pools: dict = {}  # axis -> its _Pool, cut at the first incumbent, made when the search first branches there

    def pool(axis):
        if axis not in pools:
            pools[axis] = _Pool(dsets[axis], bound, axis, first_kg)
        return pools[axis]
    requirements: dict = {}
    nodes = 0

    def requirement(axis, masses):
        key = (axis, tuple(round(masses.get(k, 0.0), 12) for k in loads[axis]))
        if key not in requirements:
            requirements[key] = joint_requirement_for(bases, axis, {k: masses[k] for k in loads[axis] if k in masses},
                                                      needs.get(axis))
        return requirements[key]

    def leaf_ok(choice, masses) -> bool:
        for a in order:
            if later[a]:
                i = choice[a]
                ev = evaluate(dsets[a].subset([i]), joint_requirement_for(bases, a, masses, needs.get(a)), ambient_C,
                              prune=True,
                              constraints=cons[a])
                if not ev.feasible(strict)[0]:
                    return False
        return True

    def branch(depth: int, masses: dict, choice: dict, total: float) -> None:
        nonlocal nodes
        nodes += 1
        remaining = order[depth:]
        parts = bound.remaining(masses, remaining, best["mass"] - total)
        if total + sum(parts) >= best["mass"] - 1e-12:
            return
        if not remaining:
            if not leaf_check or leaf_ok(choice, masses):
                best["mass"], best["choice"] = total, dict(choice)
            return
        axis = remaining[0]
        rest = sum(parts[1:])
        for i, m in pool(axis).levels(requirement(axis, masses), ambient_C, strict, levels,
                                       lambda: best["mass"] - total - rest):
            if total + m + rest >= best["mass"] - 1e-12:
                break
            branch(depth + 1, {**masses, axis: m}, {**choice, axis: i}, total + m)

    branch(0, {}, {}, 0.0)
    # re-evaluate the winning assignment to report each joint's ranking with its final loads
    masses = {a: float(bound.fed[a][best["choice"][a]]) for a in order}  # _Pool.fed_mass
    selections = {}
    for axis in order:
        req = joint_requirement_for(bases, axis, masses, needs.get(axis))
        chosen = _candidate_at(dsets[axis], req, best["choice"][axis], ambient_C, strict, cons[axis])
        if not rank:
            selections[axis] = Selection(req.joint, chosen, (chosen,), None, len(dsets[axis]), strict,
                                         float(ambient_C), dsets[axis].assumptions, cons[axis])
            continue
        sel = select_for(dsets[axis], req, top, ambient_C, strict, cons[axis])
        others = tuple(c for c in sel.candidates if c.drive_id != chosen.drive_id)
        selections[axis] = replace(sel, best=chosen, candidates=((chosen,) + others)[:top])
    return SizingResult("global", selections, masses, 1, ({a: selections[a].best.drive_id for a in order},),
                        tuple(b.motion for b in bases), time.perf_counter() - t0, catalog, nodes,
                        design=bases[0].design, sites=bases[0].sites, timings=tuple(motion_timing(b) for b in bases),
                        drives=chosen_drives(dsets, selections))


def chosen_drives(dsets: Mapping[str, DriveArrays], selections: Mapping) -> dict:
    """axis -> the Drive object of each selection's best candidate (built from its catalog rows on demand)."""
    return {a: dsets[a].drives[sel.best.index] for a, sel in selections.items()}


def _candidate_at(drives, req, i: int, ambient_C, strict, constraints):
    """The Candidate record of drive i (its index in `drives`) for a requirement."""
    from .select import candidate, evaluate

    ev = evaluate(drives.subset([i]), req, ambient_C, prune=False, constraints=constraints)
    c = candidate(drives.subset([i]), ev, 0, strict)
    if not c.feasible:
        raise AssertionError(f"global sizing chose {c.drive_id}, infeasible under the final loads")  # a bug, not input
    return replace(c, index=int(i))


def _fed_masses(drives: DriveArrays, default_kg: float) -> np.ndarray:
    """The mass each drive feeds back: its own, or the design's drive mass where unknown (non-strict)."""
    return np.where(np.isfinite(drives.mass), drives.mass, float(default_kg))


class _MassBound:
    """A lower bound on the drive mass still to come, valid for every admissible choice of the open drives.

    For an open joint p, tau_p(t) = c(t) + sum_open m_k U_kp(t) + r a_p(t), with each open mass m_k
    in [its own lower bound (or lightest usable drive), the best total found less the mass so far
    and the other open lower bounds] (a heavier drive cannot be in a better assignment). p's usable
    drives are split into bins of reflected inertia r (a factor R_BIN apart; r = 0 for unknown
    inertias, as in evaluate), so r lies in the bin's [r_lo, r_hi]. At each sample the torque then
    lies in an interval [lo, hi]; its distance d(t) from 0 bounds |tau_p(t) + r a_p(t)| from below, so
    max_t d bounds the peak requirement and the worst motion's sqrt(sum_t w_t d(t)^2) (select's
    trapezoid weights) the RMS one. A feasible drive needs peak and continuous torque above these
    (less evaluate's tolerance MARGIN_TOL, doubled for round-off), so the lightest such drive of the
    bin (a query on the skyline of (peak, continuous, -mass)) bounds p over that bin, and the
    lightest over the bins bounds p. Usable: allowed by p's constraints, fast enough for p's peak
    speed, and verified in strict mode. Unknown masses feed back the design's drive mass (non-strict).
    """

    R_BIN = 3.0

    def __init__(self, dsets: Mapping[str, DriveArrays], cons: Mapping, bases, strict: bool, loads, needs=None,
                 tight_ambient_C: float | None = None):
        needs = needs or {}
        self.tight = tight_ambient_C is not None
        self.members: dict = {}  # tight: axis -> per bin (in self.bins' order) its drives' columns, lightest first
        self.speed_order: dict = {}  # tight: axis -> (|q̇| of the stacked samples, fastest first; that order)

        self.loads = loads
        self.usable, self.fed = {}, {}
        self.m_lo, self.m_hi, self.bins = {}, {}, {}
        self.base, self.unit, self.acc, self.weights = {}, {}, {}, {}
        self.segments = {}  # axis -> [(weights, start, stop)]: each motion's rows of the stacked samples
        slack = 1.0 - 2.0 * MARGIN_TOL

        def usable(axis, d):
            site = _site(bases, axis)
            j = site.joint_index
            speed = max(float(np.max(np.abs(b.traj.v[:, j]))) for b in bases)
            ok = constraint_mask(d, cons[axis])[0]
            ok &= ~(speed > d.speed_limit * (1.0 + 2.0 * MARGIN_TOL))
            need = needs.get(axis)
            w_min = float(need.requirements.min_speed_rad_s or 0.0) if need is not None else 0.0
            if w_min > 0:  # min_speed needs ω_min below the speed limit and the no-load speed, whatever the loads
                ok &= (d.speed_limit >= w_min * slack) & (d.no_load_speed_out > w_min * slack)
            if strict:
                ok &= d.n_unverified == 0
            return ok, _fed_masses(d, site.default_mass_kg), need, w_min

        pre = {axis: usable(axis, d) for axis, d in dsets.items()}
        built: list = []  # (drives, usable, fed, kept, bins, members) of the joints done so far
        self._tight_memo: list = []  # (drives, _tight_cols' columns)
        heaviest = {a: float(p[1][p[0]].max()) if p[0].any() else 0.0 for a, p in pre.items()}
        for axis, d in dsets.items():
            site = _site(bases, axis)
            j = site.joint_index
            ok, fed, need, w_min = pre[axis]
            if need is not None and need.hold is not None:
                # the holding torque's least value over every admissible drive mass (each in [0, heaviest usable]):
                # a drive that cannot give it (on its line at ω_min; continuously with hold_range) never fits
                r = need.hold.rows[axis]
                lo = need.hold.basis.base[r, j].copy()
                hi = lo.copy()
                for k, u in need.hold.basis.unit.items():
                    x = heaviest.get(k, 0.0) * u[r, j]
                    lo += np.minimum(x, 0.0)
                    hi += np.maximum(x, 0.0)
                h = float(np.max(np.where(lo > 0, lo, np.where(hi < 0, -hi, 0.0))))
                with np.errstate(invalid="ignore", divide="ignore"):
                    cap = np.minimum(d.peak_torque, d.stall_torque_out * (1.0 - w_min / d.no_load_speed_out))
                ok = ok & (np.nan_to_num(cap, nan=np.inf) >= h * slack) if w_min > 0 else ok
                if need.requirements.hold_range:
                    ok = ok & (d.continuous_torque >= h * slack)
                if need.requirements.min_peak_torque_Nm:
                    ok = ok & (d.peak_torque >= need.requirements.min_peak_torque_Nm * slack)
            self.usable[axis], self.fed[axis] = ok, fed
            self.m_lo[axis] = float(fed[ok].min()) if ok.any() else 0.0
            self.m_hi[axis] = float(fed[ok].max()) if ok.any() else 0.0
            kept = self._tight_kept(d, ok, bases, j) if self.tight else None
            hit = next((h for h in built if h[0] is d and np.array_equal(h[1], ok) and np.array_equal(h[2], fed)
                        and (kept is None or np.array_equal(h[3], kept))), None)
            if hit is None:  # joints with the same drives, usable set and fed masses share their bins (the same)
                hit = (d, ok, fed, kept, *self._bin_list(d, ok, fed, kept, tight_ambient_C))
                built.append(hit)
            self.bins[axis], members = hit[4], hit[5]
            if self.tight:
                self.members[axis] = members
                speed = np.concatenate([np.abs(b.traj.v[:, j]) for b in bases])
                order = np.argsort(-speed, kind="stable")
                self.speed_order[axis] = (np.ascontiguousarray(speed[order]), order)
            self.base[axis] = np.concatenate([b.base[:, j] for b in bases])
            self.unit[axis] = {k: np.concatenate([b.unit[k][:, j] for b in bases]) for k in loads[axis]}
            self.acc[axis] = np.concatenate([b.traj.a[:, j] for b in bases])
            self.weights[axis] = [trapezoid_weights(b.traj.t) for b in bases]
            self.segments[axis] = _segments(self.weights[axis])
        self.kernel = _excess_kernel()  # looked up once (33,000 _bounds calls in a global sizing)

    def _bin_list(self, d: DriveArrays, ok: np.ndarray, fed: np.ndarray, kept, ambient_C) -> tuple[list, list]:
        """(bins, members) of one joint: its usable drives split by reflected inertia (class docstring), the bins
        lightest first as (r_lo, r_hi, least fed mass, skyline of (peak, continuous, -mass)); tight (kept given):
        no skyline, and per bin its kept drives' `_tight_cols`, lightest first. The drives are grouped by one stable
        sort, so each bin holds its drives in index order, as a boolean mask per bin gives them."""
        r = d.reflected_inertia
        pos = ok & (r > 0)
        group = np.full(len(r), -1)
        group[ok & (r == 0)] = 0
        if pos.any():
            group[pos] = 1 + np.floor(np.log(r[pos] / r[pos].min()) / np.log(self.R_BIN)).astype(int)
        idx = np.flatnonzero(group >= 0)
        idx = idx[np.argsort(group[idx], kind="stable")]  # bins in increasing group, each in index order
        g = group[idx]
        cuts = np.flatnonzero(g[1:] != g[:-1]) + 1
        cols = self._tight_cols(d, ambient_C) if kept is not None else None
        bins, members = [], []
        for member in np.split(idx, cuts) if len(idx) else []:
            rr = r[member]
            if kept is None:  # the skyline made when a search first reaches the bin (most are never reached)
                sky = _Skyline(d, member, fed)
            else:  # tight: no skyline (lightest_tight scans the bin's drives); its drives lightest first
                sky = None
                k = member[kept[member]]
                k = k[np.argsort(fed[k], kind="stable")]
                members.append((np.ascontiguousarray(fed[k]), *(np.ascontiguousarray(c[k]) for c in cols)))
            bins.append((float(rr.min()), float(rr.max()), float(fed[member].min()), sky))
        ranked = sorted(range(len(bins)), key=lambda i: bins[i][2])  # sorted()'s order (stable)
        return [bins[i] for i in ranked], [members[i] for i in ranked] if kept is not None else []

    @staticmethod
    def _tight_kept(d: DriveArrays, ok: np.ndarray, bases, j: int) -> np.ndarray:
        """The drives of `ok` also fast enough for joint j's RMS speed (select's continuous-speed check: the
        speeds do not depend on the drives), for `lightest_tight`."""
        rms_speed = 0.0
        for b in bases:
            w = trapezoid_weights(b.traj.t)
            v = b.traj.v[:, j]
            rms_speed = max(rms_speed, math.sqrt(max(float(w @ (v * v)), 0.0)))
        return ok & ~(rms_speed > d.continuous_speed_limit * (1.0 + 2.0 * MARGIN_TOL))

    def _tight_cols(self, d: DriveArrays, ambient_C: float) -> tuple:
        """(peak, continuous-or-thermal, u, v) of every drive for `lightest_tight`: the continuous torque capped
        by the thermal torque limit (the RMS output torque that heats the winding to its maximum at `ambient_C`:
        select's thermal check is exactly τ_rms ≤ that limit) and the speed-torque line coefficients
        (u, v) = (1/ω0_out, 1/τ_L_out). A NaN is made a value that never fails a drive (inf, or 0 for u and v): a
        bound may only keep too many. Made once per DriveArrays of the sizing."""
        from .select import _line_coefficients, _thermal

        hit = next((c for x, c in self._tight_memo if x is d), None)
        if hit is None:
            _, thermal_limit, _ = _thermal(d, np.zeros(len(d)), ambient_C)
            cont = np.fmin(d.continuous_torque, thermal_limit)  # fmin: a NaN limit is no limit
            u, v = _line_coefficients(d)
            hit = (np.nan_to_num(d.peak_torque, nan=np.inf), np.nan_to_num(cont, nan=np.inf),
                   np.nan_to_num(u, nan=0.0), np.nan_to_num(v, nan=0.0))
            self._tight_memo.append((d, hit))
        return hit

    def lightest_tight(self, axis: str, masses: dict, open_axes, cap: float, lower: Mapping[str, float]) -> float:
        """`lightest` with more of select's checks as necessary conditions (tight_ambient_C given): besides peak
        and continuous torque (the latter capped by the thermal limit), the speed-torque line at every sample,
        u·|q̇_t| + v·d(t) ≤ 1 with d(t) the distance bound of `lightest` (≤ |τ_t + r·q̈_t| for every admissible
        choice, so a drive failing it fails select's exact line check), and the RMS speed.
        A lower bound still, never above the lightest drive evaluate can find feasible; tighter: on glowinski9's
        unconstrained global sizing it proves the sequential incumbent optimal at the root (1 node, not 476).
        The RMS speed is `_tight_kept`'s, the thermal and line columns `_tight_cols`'.
        Each bin's drives are scanned lightest first until one passes; the line check runs on the samples no other
        is both faster and more loaded at (the staircase of (|q̇|, d) fastest first: for u, v ≥ 0 the maximum over
        all samples is attained there)."""
        lo, hi = self._mass_interval(axis, masses, open_axes, cap, lower)
        a = self.acc[axis]
        lo, hi = np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float)
        kernel = self.kernel
        sq = np.empty(a.shape[0])
        slack = 1.0 - 2.0 * MARGIN_TOL
        segments = self.segments[axis]
        speed, order = self.speed_order[axis]
        best = np.inf
        for (r_lo, r_hi, least, _), (fed, peaks, conts, u, v) in zip(self.bins[axis], self.members[axis]):
            if least >= best:  # lightest bins first
                break
            if not len(fed):
                continue
            if kernel is not None and a.dtype == np.float64:
                peak = float(kernel(lo, hi, a, r_lo, r_hi, sq))
            else:
                lo_r = lo + np.minimum(r_lo * a, r_hi * a)
                hi_r = hi + np.maximum(r_lo * a, r_hi * a)
                dd = np.where(lo_r > 0, lo_r, np.where(hi_r < 0, -hi_r, 0.0))
                peak, sq[:] = float(np.max(dd)), dd * dd
            if peak != peak:  # a NaN torque bound: nothing can be ruled out in this bin
                best = min(best, float(fed[0]))
                continue
            rms = 0.0
            for w, start, stop in segments:
                rms = max(rms, math.sqrt(max(float(w @ sq[start:stop]), 0.0)))
            ok = np.flatnonzero((peaks >= peak * slack) & (conts >= rms * slack))
            if not len(ok) or float(fed[ok[0]]) >= best:
                continue
            d = np.sqrt(sq)[order]  # d(t) fastest sample first (sqrt(d²): d to an ulp, far inside the slack)
            stair = d > np.r_[-np.inf, np.maximum.accumulate(d)[:-1]]  # no faster sample carries as much
            s_k, d_k = speed[stair], d[stair]
            for c0 in range(0, len(ok), 256):  # lightest first: the first chunk with a pass has the bin's lightest
                k = ok[c0:c0 + 256]
                with np.errstate(invalid="ignore", over="ignore"):
                    usage = (u[k, None] * s_k[None, :] + v[k, None] * d_k[None, :]).max(axis=1)
                fits = ~(usage * slack > 1.0)  # NaN (0·inf): not ruled out
                if fits.any():
                    best = min(best, float(fed[k[int(np.argmax(fits))]]))
                    break
        return best

    def _mass_interval(self, axis: str, masses: dict, open_axes, cap: float, lower: Mapping[str, float]):
        """(c, lo, hi) per sample: the torque with the chosen masses, and the range the open ones add."""
        committed = sum(lower.values())
        c = self.base[axis].copy()
        lo = np.zeros_like(c)
        hi = np.zeros_like(c)
        for k, u in self.unit[axis].items():
            if k in masses:
                c += masses[k] * u
            elif k in open_axes and k != axis:
                m_lo = max(lower.get(k, 0.0), self.m_lo[k])
                m_hi = max(min(self.m_hi[k], cap - (committed - lower.get(k, 0.0))), m_lo)
                lo += np.minimum(m_lo * u, m_hi * u)
                hi += np.maximum(m_lo * u, m_hi * u)
        return c + lo, c + hi

    def _bounds(self, axis: str, lo: np.ndarray, hi: np.ndarray, r_lo: float, r_hi: float) -> tuple[float, float]:
        a = self.acc[axis]
        kernel = self.kernel
        if kernel is not None and lo.dtype == hi.dtype == a.dtype == np.float64:
            # compiled (issue 24: ~33,000 calls in a global sizing): the same elementwise IEEE operations as
            # below, then the same dot products on the same d² values, so the same bits
            sq = np.empty(a.shape[0])
            peak = kernel(lo if lo.flags.c_contiguous else np.ascontiguousarray(lo),
                          hi if hi.flags.c_contiguous else np.ascontiguousarray(hi), a, float(r_lo), float(r_hi), sq)
        else:
            lo = lo + np.minimum(r_lo * a, r_hi * a)
            hi = hi + np.maximum(r_lo * a, r_hi * a)
            d = np.where(lo > 0, lo, np.where(hi < 0, -hi, 0.0))
            peak = float(np.max(d))
            sq = d * d
        rms = 0.0
        for w, start, stop in self.segments[axis]:
            rms = max(rms, math.sqrt(max(float(w @ sq[start:stop]), 0.0)))  # correctly rounded, as np.sqrt
        return float(peak), rms

    def requirement_bounds(self, axis: str, masses: dict, open_axes, cap: float,
                           lower: Mapping[str, float] | None = None, r_lo: float = 0.0,
                           r_hi: float | None = None) -> tuple[float, float]:
        """(peak, RMS) lower bounds of joint `axis` for a drive of reflected inertia in [r_lo, r_hi]
        (default: any of its usable drives), `masses` chosen and `open_axes` open."""
        lo, hi = self._mass_interval(axis, masses, open_axes, cap, lower or {})
        if r_hi is None:
            r_hi = max((b[1] for b in self.bins[axis]), default=0.0)
        return self._bounds(axis, lo, hi, r_lo, r_hi)

    def lightest(self, axis: str, masses: dict, open_axes, cap: float, lower: Mapping[str, float]) -> float:
        """The lightest usable drive of `axis` whose peak and continuous torque can cover its bounds; inf if none.

        Compiled: `_bounds`'s kernel per bin with one scratch array, the RMS only where some drive of the bin's
        skyline covers the peak bound (else no drive of it can), the skyline's columns kept apart (`_Skyline`):
        the same numbers, operation for operation, as `lightest_reference` (issue 24: ~33,000 bins a sizing)."""
        lo, hi = self._mass_interval(axis, masses, open_axes, cap, lower)
        a = self.acc[axis]
        kernel = self.kernel
        if kernel is None or not (lo.dtype == hi.dtype == a.dtype == np.float64):
            return self._lightest(axis, lo, hi)
        lo, hi = np.ascontiguousarray(lo), np.ascontiguousarray(hi)
        sq = np.empty(a.shape[0])
        slack = 1.0 - 2.0 * MARGIN_TOL
        segments = self.segments[axis]
        best = np.inf
        for r_lo, r_hi, least, sky in self.bins[axis]:
            if least >= best:  # lightest bins first
                break
            need = float(kernel(lo, hi, a, r_lo, r_hi, sq)) * slack
            peaks, conts, neg_mass, top_peak = sky.columns()
            if not top_peak >= need:  # no drive of the bin reaches the peak bound (or it is NaN): none is ok
                continue
            rms = 0.0
            for w, start, stop in segments:
                rms = max(rms, math.sqrt(max(float(w @ sq[start:stop]), 0.0)))  # _bounds's, step for step
            ok = (peaks >= need) & (conts >= rms * slack)
            if ok.any():
                best = min(best, float(-neg_mass[ok].max()))  # np.max's reduction, without its wrapper
        return best

    def lightest_reference(self, axis: str, masses: dict, open_axes, cap: float, lower: Mapping[str, float]) -> float:
        """`lightest` as first written: `_bounds` per bin, then the skyline query (the numpy path; tests' oracle)."""
        return self._lightest(axis, *self._mass_interval(axis, masses, open_axes, cap, lower))

    def _lightest(self, axis: str, lo: np.ndarray, hi: np.ndarray) -> float:
        slack = 1.0 - 2.0 * MARGIN_TOL
        best = np.inf
        for r_lo, r_hi, least, sky in self.bins[axis]:  # lightest bins first
            if least >= best:
                break
            peak, rms = self._bounds(axis, lo, hi, r_lo, r_hi)
            ok = (sky[:, 0] >= peak * slack) & (sky[:, 1] >= rms * slack)
            if ok.any():
                best = min(best, float(-np.max(sky[ok, 2])))
        return best

    def remaining(self, masses: dict, open_axes, cap: float = np.inf) -> list[float]:
        """Per open axis (in order) the lightest drive mass it can still take; inf where none can fit.

        Axes are bounded in the given (sizing) order, so an open drive that loads a later axis
        enters that axis's bound with its own lower bound as its least mass.
        """
        out = []
        lower: dict[str, float] = {}
        lightest = self.lightest_tight if self.tight else self.lightest
        for p in open_axes:
            m = lightest(p, masses, open_axes, cap, lower)
            out.append(m)
            if not np.isfinite(m):
                break
            lower[p] = m
        return out


class _Skyline:
    """One bin's skyline of (peak, continuous, -fed mass) (select._pareto; no cap: 1e300, above any requirement),
    made on first use from the bin's drives (`d`'s rows `member`, in index order) and kept: a search reaches only
    its joints' lightest bins (issue 24: ~70 skylines a size --mode global, most never read). Indexed like the
    array (`sky[:, 0]`); `columns()`: its peak, continuous and -mass columns (contiguous) and the largest peak."""

    __slots__ = ("_src", "_sky", "_cols")

    def __init__(self, d: DriveArrays, member: np.ndarray, fed: np.ndarray):
        self._src, self._sky, self._cols = (d, member, fed), None, None

    def points(self) -> np.ndarray:
        if self._sky is None:
            from .select import _pareto

            d, member, fed = self._src
            pts = np.c_[d.peak_torque[member], d.continuous_torque[member], -fed[member]]
            self._sky = _pareto(np.where(np.isinf(pts), 1e300, pts))
            self._src = None
        return self._sky

    def __getitem__(self, key):
        return self.points()[key]

    def columns(self) -> tuple:
        if self._cols is None:
            sky = self.points()
            self._cols = (np.ascontiguousarray(sky[:, 0]), np.ascontiguousarray(sky[:, 1]),
                          np.ascontiguousarray(sky[:, 2]), _top_peak(sky[:, 0]))
        return self._cols


def _top_peak(peaks: np.ndarray) -> float:
    """The largest peak torque of a skyline (-inf if empty; inf if one is NaN, so its bin is never skipped)."""
    if not len(peaks):
        return -np.inf
    return np.inf if np.isnan(peaks).any() else float(np.max(peaks))


def _segments(weights) -> list:
    """[(w, start, stop)]: each motion's trapezoid weights and its rows of the motions' samples stacked in turn."""
    stops = np.cumsum([w.shape[0] for w in weights]).tolist()
    return [(w, start, stop) for w, start, stop in zip(weights, [0] + stops[:-1], stops)]


def _excess_kernel():
    """exo_opt._rnea_numba.requirement_excess where numba is installed (a core dependency), else None."""
    from ..rnea import compiled_kernel

    return compiled_kernel("requirement_excess")


class _Pool:
    """One joint's candidate drives for branch and bound, in mass order, cut to the root's necessary conditions.

    A drive stays if it is usable (`_MassBound`), meets the peak and RMS lower bounds with every
    other drive open, and is lighter than the incumbent's total. Blocks of growing size end at a
    change of mass, so a level is never split.
    """

    FIRST_BLOCK = 512

    def __init__(self, drives: DriveArrays, bound: _MassBound, axis: str, incumbent_kg: float):
        peak, rms = bound.requirement_bounds(axis, {}, tuple(bound.usable), incumbent_kg)
        slack = 1.0 - 2.0 * MARGIN_TOL
        fed = bound.fed[axis]
        keep = (bound.usable[axis] & (drives.peak_torque >= peak * slack)
                & (drives.continuous_torque >= rms * slack) & (fed <= incumbent_kg * (1 + 1e-12)))
        idx = np.flatnonzero(keep)
        idx = idx[np.argsort(fed[idx], kind="stable")]
        self.index, self.mass, self._fed = idx, fed[idx], fed
        self.peak, self.continuous = drives.peak_torque[idx], drives.continuous_torque[idx]  # levels' pre-filter
        self.blocks = []
        start, size = 0, self.FIRST_BLOCK
        while start < len(idx):
            stop = min(start + size, len(idx))
            while stop < len(idx) and self.mass[stop] == self.mass[stop - 1]:
                stop += 1
            self.blocks.append((start, stop))
            start, size = stop, size * 4
        self._drives, self._arrays = drives, {}

    def block(self, start: int, stop: int) -> DriveArrays:
        """The drives of the block starting at `start`, made on first use (most nodes reach only the first)."""
        arr = self._arrays.get(start)
        if arr is None:
            arr = self._arrays[start] = self._drives.subset(self.index[start:stop])
        return arr

    def fed_mass(self, i: int) -> float:
        return float(self._fed[i])

    def levels(self, req, ambient_C: float, strict: bool, n_levels: int, budget):
        """Up to n_levels (drive index, fed mass): per distinct mass the feasible drive of highest margin.

        budget(): the heaviest mass still worth a branch (re-read per block, as the incumbent improves).
        Evaluated per block are only the drives lighter than the budget (the caller stops at the first mass at or
        above it, and the budget only falls; 1e-9 kg above it keeps any drive round-off could let through) that
        meet the node's own necessary conditions (`requirement_lower_bounds`, as select_for): the same feasible
        drives, margins and order (issue 24: most drives of the larger blocks were evaluated for nothing).
        """
        from .select import evaluate

        found, last, lower = 0, None, None
        slack = 1.0 - 2.0 * MARGIN_TOL
        for start, stop in self.blocks:
            cap = budget()
            if self.mass[start] >= cap:
                return
            n_under = int(np.searchsorted(self.mass[start:stop], cap + 1e-9, side="left"))
            if lower is None:
                lower = requirement_lower_bounds(req)
            rows = np.flatnonzero((self.peak[start:start + n_under] >= lower[0] * slack)
                                  & (self.continuous[start:start + n_under] >= lower[1] * slack))
            if len(rows):
                arr = self.block(start, stop)
                ev = evaluate(arr if len(rows) == stop - start else arr.subset(rows), req, ambient_C, prune=True)
                feasible = np.flatnonzero(ev.feasible(strict))
                ok = rows[feasible]  # positions in the block
                m = self.mass[start + ok]
                ranked = ok[np.lexsort((-ev.margin[feasible], ev.n_unverified[feasible], m))]
                for k in ranked:
                    mk = float(self.mass[start + k])
                    if last is not None and mk == last:
                        continue
                    last = mk
                    yield int(self.index[start + k]), mk
                    found += 1
                    if found >= n_levels:
                        return
            if n_under < stop - start:  # the rest of the pool is at least as heavy as the budget
                return


def joint_drive_sets(catalog, labels, options: Mapping[str, JointOptions], exclude_unknown: bool,
                     pairing: str = "mounts") -> dict[str, DriveArrays]:
    """axis -> the drives it may use: one drive_arrays per distinct assumptions, cut to its manufacturers."""
    from .drive import drive_arrays

    built: dict = {}
    subsets: dict = {}
    out = {}
    for axis in labels:
        opt = options[axis]
        if opt.assumptions not in built:
            built[opt.assumptions] = drive_arrays(catalog, pairing, opt.assumptions, exclude_unknown)
        key = (opt.assumptions, opt.manufacturers)
        if key not in subsets:
            subsets[key] = manufacturer_subset(built[opt.assumptions], opt.manufacturers, catalog)
        out[axis] = subsets[key]
    return out


def normalized_name(text: str) -> str:
    """A maker's or type's name compared without case, spaces or punctuation ("Allied Motion" = "allied-motion")."""
    return "".join(ch for ch in text.lower() if ch.isalnum())


_norm = normalized_name


def catalog_manufacturers(catalog) -> tuple[str, ...]:
    """The manufacturers of the catalog's motors, sorted."""
    return tuple(sorted({m.manufacturer for m in catalog.motors if m.manufacturer}))


def manufacturer_subset(drives: DriveArrays, names, catalog) -> DriveArrays:
    """The drives whose motor is made by one of `names` (case and punctuation ignored); all if names is empty."""
    names = tuple(names)
    if not names:
        return drives
    known = {_norm(m): m for m in catalog_manufacturers(catalog)}
    wanted = []
    for n in names:
        if not isinstance(n, str) or _norm(n) not in known:
            raise ExoOptError(f"manufacturer {n!r} is not in the catalog; its manufacturers: {', '.join(known.values())}")
        if _norm(n) in wanted:
            raise ExoOptError(f"manufacturer {n!r} is given twice; name each once")
        wanted.append(_norm(n))
    motors = drives.drives.motors
    per_motor = np.array([_norm(m.manufacturer) in wanted for m in motors], bool)
    keep = per_motor[np.asarray(drives.drives.motor_index)]
    if not keep.any():
        raise ExoOptError(f"no drive of the catalog has a motor by {', '.join(known[w] for w in wanted)} "
                          "(after leaving out drives with unknown ratings)")
    sub = drives.subset(np.flatnonzero(keep))
    excluded = dict(drives.excluded)
    n_out = int((~keep).sum())
    if n_out:
        excluded[f"manufacturer not {' or '.join(known[w] for w in wanted)}"] = n_out
    return replace(sub, excluded=excluded)


@dataclass(frozen=True)
class DriveSets:
    """The drives each joint may use, ready for sizing (`prepare_drives`): built once, sized against many motions."""

    design: str
    sets: Mapping[str, DriveArrays]  # axis -> drives
    options: Mapping[str, JointOptions]  # axis -> the options they were built with
    catalog: str  # how results name the catalog
    strict: bool  # every check of a selectable drive can be made
    notes: tuple[str, ...] = ()
    paper_kits: bool = False
    needs: Mapping[str, JointNeed] = field(default_factory=dict)  # axis -> capability requirements (where any)
    limb_inertia: Mapping[str, float] = field(default_factory=dict)  # axis -> least M_jj over the motions' poses, kg·m²

    @property
    def constraints(self) -> dict:
        """axis -> DriveConstraints: the options' own, with the transparency requirements as filters."""
        return {a: transparency_constraints(o.constraints, o.requirements, self.limb_inertia.get(a))
                for a, o in self.options.items()}


def with_requirements(drive_sets: "DriveSets", requirements: Mapping[str, Requirements]) -> "DriveSets":
    """The same drive sets with other requirements per axis (options and needs kept consistent). A requirement that
    needs the holding states (min_speed, hold_range) reuses the sets' own; sets prepared without them refuse it."""
    hold = next((n.hold for n in drive_sets.needs.values() if n.hold is not None), None)
    opts = {a: replace(o, requirements=requirements.get(a, o.requirements)) for a, o in drive_sets.options.items()}
    needs = {}
    for a, o in opts.items():
        r = o.requirements
        if r.is_empty():
            continue
        h = drive_sets.needs[a].hold if a in drive_sets.needs and drive_sets.needs[a].hold is not None else hold
        if r.needs_hold and (h is None or a not in h.rows):
            raise ExoOptError(f"joint {a}: min_speed_rad_s / hold_range need the holding states; prepare the drives "
                              "with these requirements (prepare_drives)")
        needs[a] = JointNeed(r, h if r.needs_hold else None)
    return replace(drive_sets, options=opts, needs=needs)


def transparency_constraints(c: DriveConstraints | None, r: Requirements, limb_inertia: float | None):
    """DriveConstraints with a joint's transparency requirements added: the inertia ratio as a bound on J·N²
    (ratio × the limb's least own inertia), the back-drive torque bound, back-drivability."""
    if r.max_reflected_inertia_ratio is None and r.max_backdrive_torque_Nm is None and not r.backdrivable:
        return c
    c = c or DriveConstraints()
    jn2 = c.max_reflected_inertia_kg_m2
    if r.max_reflected_inertia_ratio is not None:
        if limb_inertia is None:
            raise ExoOptError("max_reflected_inertia_ratio needs the limb's inertia (prepare_drives with the design)")
        bound = r.max_reflected_inertia_ratio * limb_inertia
        jn2 = bound if jn2 is None else min(jn2, bound)
    bd = c.max_backdrive_torque_Nm
    if r.max_backdrive_torque_Nm is not None:
        bd = r.max_backdrive_torque_Nm if bd is None else min(bd, r.max_backdrive_torque_Nm)
    return replace(c, max_reflected_inertia_kg_m2=jn2, max_backdrive_torque_Nm=bd,
                   backdrivable=c.backdrivable or r.backdrivable)


def prepare_drives(design, catalog_path: Path | None = None, allow_unverified: bool = False,
                   paper_kits: bool = False,
                   options: JointOptions | Mapping[str, JointOptions] | None = None, motions=None) -> DriveSets:
    """Load the catalog and build every joint's drives under its options (module docstring).

    options: one JointOptions for every joint or a dict actuator label -> JointOptions (labels
    not in it get JointOptions()). allow_unverified=False (default): only drives whose every
    check can be made are selectable. paper_kits: the paper's three kits, peak check only
    (their other checks cannot be made; they are listed as unverified). motions: the MotionSpecs whose poses
    bound the holding-torque states and the limb inertia (requirements.py; default the design's motions).
    """
    from ..paths import repo_relative
    from .catalog import PACKAGED_CATALOG_LABEL, load_catalog
    from .drive import drive_arrays

    labels = tuple(a.label for a in design.actuators)
    if not labels:
        raise ExoOptError(f"design {design.name} has no [[actuators]]: nothing to size")
    if options is None or isinstance(options, JointOptions):
        opts = {a: options or JointOptions() for a in labels}
    else:
        opts = per_axis(options, labels, JointOptions, "options")
        opts = {a: v or JointOptions() for a, v in opts.items()}
    catalog = load_catalog(catalog_path)
    name = repo_relative(Path(catalog_path)) if catalog_path else PACKAGED_CATALOG_LABEL
    notes: list[str] = []
    if paper_kits:
        if any(o != JointOptions() for o in opts.values()):
            raise ExoOptError("--paper-kits takes no drive options (assumptions, constraints, manufacturers): the "
                              "kits are the paper's printed mass and maximum torque only")
        dsets = {a: drive_arrays(paper_kit_drives(catalog)) for a in labels}
        allow_unverified = True
        name += ", paper kits (Sect. 2.7)"
        notes.append("paper kits: compared by the paper's printed mass and maximum torque only (Sect. 2.7): the "
                     "peak requirement against the printed maximum; no datasheet check can be made, so every check is "
                     "listed as unverified")
    else:
        # unknown mass / peak / continuous ratings are kept only on request and never for the packaged catalog
        exclude_unknown = not (allow_unverified and catalog_path is not None)
        if not exclude_unknown:
            notes.append("user catalog with --allow-unverified: drives of unknown mass or torque rating are kept; "
                         "an unknown mass feeds back the design's drive mass")
        try:
            dsets = joint_drive_sets(catalog, labels, opts, exclude_unknown)
        except ExoOptError as exc:
            if catalog_path is not None and "known mass, peak and continuous rating" in str(exc):
                raise ExoOptError(f"catalog {name}: no drive has a known mass, peak and continuous rating, so none can "
                                  "be sized with every check made; complete the catalog, or allow unverified checks "
                                  "(--allow-unverified: an unknown mass then feeds back the design's drive mass and "
                                  "the checks that cannot be made are listed)") from None
            raise
    from .requirements import hold_states, limb_inertia

    motions = list(design.motions) if motions is None else list(motions)
    hold_axes = [a for a in labels if opts[a].requirements.needs_hold]
    hold = hold_states(design, motions, hold_axes) if hold_axes else None
    needs = {a: JointNeed(opts[a].requirements, hold if a in hold_axes else None)
             for a in labels if not opts[a].requirements.is_empty()}
    if needs and paper_kits:
        raise ExoOptError("--paper-kits takes no requirements (the kits have only a mass and a maximum torque); "
                          "drop the design's [requirements] with --no-requirements")
    if hold is not None:
        notes.append(f"requirements: {hold.description} (exo_opt/actuators/requirements.py)")
    inertia = limb_inertia(design, motions) if motions else {}
    return DriveSets(design.name, dsets, opts, name, not allow_unverified, tuple(notes), paper_kits, needs, inertia)


def size_bases(drive_sets: DriveSets, bases: list[TorqueBasis], mode: str = "sequential", top: int = 1,
               ambient_C: float = 25.0, levels: int = 6, count: bool = True, partial: bool = False) -> SizingResult:
    """Size every joint for the torque bases with prepared drives (sequential, or global from the sequential
    result). count=False (sequential, top 1): feasible drives not counted (size_sequential), faster.
    partial=True: where some joint has no feasible drive, the sequential result for the others is returned with
    `infeasible` set (global mode then stays sequential: it needs a feasible incumbent)."""
    if mode not in ("sequential", "global"):
        raise ExoOptError(f"unknown sizing mode {mode!r}; use sequential or global")
    d = drive_sets
    for b in bases:  # a passive joint that needs torque without drives is refused before any selection
        b.check_passive({})
    cons = d.constraints
    # global, top 1: the sequential pass is only the incumbent (its choices, not its counts), so it need not count
    # the feasible drives (select_for count=False: the same choices); where it is the answer (no feasible design)
    # it is made again with the counts the report shows (issue 24)
    lean = mode == "global" and top == 1
    seq = size_sequential(d.sets, bases, top, ambient_C, d.strict, d.catalog, cons,
                          (count or mode == "global") and not lean, needs=d.needs, partial=partial)
    if lean and seq.infeasible:
        seq = size_sequential(d.sets, bases, top, ambient_C, d.strict, d.catalog, cons, True, needs=d.needs,
                              partial=partial)
    res = seq if mode == "sequential" or seq.infeasible else size_global(d.sets, bases, ambient_C, d.strict, d.catalog, incumbent=seq,
                                                        top=top, constraints=cons, levels=levels, needs=d.needs)
    for b in bases:  # and with the chosen drives' masses in place (design check / torques refuse the same)
        b.check_passive(res.masses_kg)
    return replace(res, notes=d.notes, options=dict(d.options), limb_inertia=dict(d.limb_inertia))


def least_total_mass(drive_sets: DriveSets, bases: list[TorqueBasis], mode: str = "sequential",
                     ambient_C: float = 25.0, levels: int = 6) -> float:
    """size_bases(...).total_mass_kg (top 1), without what only a report needs: the sequential pass without
    counting the feasible drives (`select_for` count=False: the same choices, so the same incumbent) and the global
    result without each joint's ranking (rank=False) and with the tighter bound (tight=True: the same best, fewer
    nodes). The same searches' results, so the same total (issue 24: `mass_without_requirements` re-ran the whole
    reported sizing for one number)."""
    if mode not in ("sequential", "global"):
        raise ExoOptError(f"unknown sizing mode {mode!r}; use sequential or global")
    d = drive_sets
    for b in bases:
        b.check_passive({})
    cons = d.constraints
    res = size_sequential(d.sets, bases, 1, ambient_C, d.strict, d.catalog, cons, False, needs=d.needs)
    if mode == "global":
        res = size_global(d.sets, bases, ambient_C, d.strict, d.catalog, incumbent=res, top=1, constraints=cons,
                          levels=levels, needs=d.needs, rank=False, tight=True)
    for b in bases:
        b.check_passive(res.masses_kg)
    return res.total_mass_kg


def run_sizing(design, motions, catalog_path: Path | None = None, mode: str = "sequential", top: int = 1,
               ambient_C: float = 25.0, allow_unverified: bool = False, samples: int = 401,
               paper_kits: bool = False, timing=None, options: JointOptions | Mapping[str, JointOptions] | None = None,
               levels: int = 6) -> SizingResult:
    """Load the catalog, build the torque bases of the motions as timed, size every joint (module docstring).

    timing: one Timing for every motion, a dict motion name -> Timing, or None (each motion's own, else
    the cosine law; build_bases). options, allow_unverified, paper_kits: see `prepare_drives`.
    """
    if mode not in ("sequential", "global"):
        raise ExoOptError(f"unknown sizing mode {mode!r}; use sequential or global")
    drive_sets = prepare_drives(design, catalog_path, allow_unverified, paper_kits, options)
    bases = build_bases(design, motions, samples, timing)
    return size_bases(drive_sets, bases, mode, top, ambient_C, levels)


def sizing_json(result: SizingResult) -> dict:
    """The `exo-opt size --json` object: per joint the chosen drive and its numbers.

    Top level: the assumptions every joint shares (`assumptions`), `manufacturers` when filtered;
    a joint lists `assumptions` / `manufacturers` only where its own differ, `constraints` only where
    some apply, and `excluded` (reason -> drives left out) where any were.
    """
    opts = result.options or {}
    shared = _shared(opts, "assumptions", DEFAULT_ASSUMPTIONS)
    common = shared
    if shared is None:  # per-joint assumptions: the top level keeps those most joints share, the others list theirs
        from collections import Counter

        common = Counter(o.assumptions for o in opts.values()).most_common(1)[0][0]
    shared_m = _shared(opts, "manufacturers", ())
    joints = {}
    for site in result.sites:
        axis = site.label
        if axis not in result.selections:  # no feasible drive (partial answer): in "infeasible"
            continue
        sel = result.selections[axis]
        c = sel.best
        o = opts.get(axis, JointOptions())
        j = {
            "axis": axis, "drive": c.drive_id, "motor": c.motor, "gearhead": c.gearhead,
            "motor_name": product_name(result.drives[axis].motor) if axis in result.drives else c.motor,
            "gearhead_name": product_name(result.drives[axis].gearhead) if axis in result.drives else c.gearhead,
            "ratio": None if c.gearhead.endswith("(kit)") else c.ratio, "mass_kg": c.mass_kg,
            "mass_fed_back_kg": result.masses_kg[axis],
            "mass_source": "catalog" if c.mass_kg is not None else "design's drive mass (drive mass not in catalog)",
            "peak_required_Nm": c.peak_required_Nm, "rms_required_Nm": c.rms_required_Nm,
            "peak_available_Nm": c.peak_available_Nm, "continuous_available_Nm": c.continuous_available_Nm,
            "thermal_available_Nm": c.thermal_available_Nm,
            "speed_required_rad_s": c.speed_required_rad_s, "speed_available_rad_s": c.speed_available_rad_s,
            "rms_speed_required_rad_s": c.rms_speed_required_rad_s,
            "continuous_speed_available_rad_s": _finite(c.continuous_speed_available_rad_s),  # null: no rating
            "motor_speed_peak_rad_s": c.speed_required_rad_s * c.ratio,
            "motor_speed_rms_rad_s": c.rms_speed_required_rad_s * c.ratio,
            "line_usage": c.line_usage,
            "winding_temperature_C": c.winding_temperature_C, "max_winding_temperature_C": c.max_winding_temperature_C,
            "reflected_inertia_kg_m2": c.reflected_inertia_kg_m2, "diameter_mm": c.diameter_mm,
            "limb_inertia_kg_m2": result.limb_inertia.get(axis),
            "reflected_inertia_ratio": (c.reflected_inertia_kg_m2 / result.limb_inertia[axis]
                                        if result.limb_inertia.get(axis) else None),
            "friction_torque_Nm": c.friction_torque_Nm, "reverse_efficiency": c.reverse_efficiency,
            "backdrive_torque_Nm": _finite(c.backdrive_torque_Nm),  # null: not back-drivable or friction unknown
            "backdrivable": bool(c.reverse_efficiency > 0),
            "hold_torque_Nm": c.hold_torque_Nm, "no_load_speed_out_rad_s": _no_load_out(result, axis),
            "margin": c.margin, "binding": c.binding, "margins": dict(c.margins),
            "unverified": {k: list(v) for k, v in c.unverified.items() if v},
            # limits without data that do not block strict selection (drive.Drive.unchecked: no MGDB gearhead input speed)
            "unchecked_limits": {k: list(v) for k, v in c.unchecked.items()},
            "torque_verified": not any(c.unverified.get(k) for k in ("peak_torque", "rms_torque")),
            "notes": list(c.notes),
            "n_feasible": sel.n_feasible, "n_candidates": sel.n_candidates,
            "top": [{"drive": x.drive_id, "mass_kg": x.mass_kg, "ratio": x.ratio, "margin": x.margin,
                     "binding": x.binding, "reflected_inertia_kg_m2": x.reflected_inertia_kg_m2}
                    for x in sel.candidates],
        }
        if not o.requirements.is_empty():
            j["requirements"] = o.requirements.as_dict()
        if sel.constraints is not None and not sel.constraints.is_empty():
            j["constraints"] = {k: v for k, v in sel.constraints.as_dict().items() if v is not None}
        if shared is None and o.assumptions != common:
            j["assumptions"] = o.assumptions.as_dict()
        if shared_m is None and o.manufacturers:
            j["manufacturers"] = list(o.manufacturers)
        if sel.excluded:
            j["excluded"] = dict(sel.excluded)
        joints[site.joint] = j
    first = next(iter(result.selections.values()), None)
    strict = first.strict if first is not None else not any("allow-unverified" in n for n in result.notes)
    out = {"model": result.design, "mode": result.mode, "motions": list(result.motions), "joints": joints,
           "total_mass_kg": float(sum(result.masses_kg[a] for a in result.selections)),
           "iterations": result.iterations,
           "history": list(result.history), "catalog": result.catalog, "seconds": result.seconds,
           "strict": strict, "allow_unverified": not strict,
           "ambient_C": first.ambient_C if first is not None else None,
           "timings": {t.motion: t.as_dict() for t in result.timings}, "notes": list(result.notes),
           "feasible": not result.infeasible}
    if result.infeasible:
        names = {s.label: s.joint for s in result.sites}
        out["infeasible"] = {names[a]: {"axis": a, **{k: v for k, v in info.items() if k != "joint"},
                                        "mass_fed_back_kg": result.masses_kg[a]}
                             for a, info in result.infeasible.items()}
    if result.mode == "global":
        out["nodes"] = result.nodes
    if shared is not None:
        out["assumptions"] = (shared if opts or first is None else first.assumptions).as_dict()
    else:  # never dropped: the common ones here, the joints that differ name theirs (issue 26)
        out["assumptions"] = {**common.as_dict(), "joints_with_their_own": sorted(
            site.joint for site in result.sites if opts.get(site.label, JointOptions()).assumptions != common)}
    if shared_m:
        out["manufacturers"] = list(shared_m)
    return out


def product_name(row) -> str:
    """A catalog row's product name for people: its `name`, else maker and part number (MGDB rows), else its id."""
    if row.name:
        return row.name
    text = f"{row.manufacturer} {row.part_number}".strip()
    return text or row.id


def _finite(x: float | None) -> float | None:
    """x, or None where it is infinite or NaN (JSON null: no such limit / not known)."""
    return None if x is None or not np.isfinite(x) else float(x)


def _no_load_out(result: SizingResult, axis: str) -> float | None:
    """The chosen drive's no-load output speed ω0(V)/N [rad/s] (its speed–torque line), None if unknown."""
    d = result.drives.get(axis)
    line = None if d is None or d.gearhead.id.endswith("(kit)") else d.speed_torque_line
    return None if line is None else line[0]


def _shared(opts: Mapping[str, JointOptions], name: str, default):
    """The value of JointOptions.<name> every joint shares (default if no options), else None."""
    values = {getattr(o, name) for o in opts.values()}
    if not values:
        return default
    return values.pop() if len(values) == 1 else None
