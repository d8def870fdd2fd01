"""What a joint's drive must be able to do beyond the listed motions, and what the wearer feels through it.

Capability (issue 20; a design file's `[requirements]`, global and per joint, or size's options):
- `min_speed_rad_s` ω_min: the drive reaches ω_min at the output while delivering the joint's worst
  static holding torque τ_hold over its range of motion, on its speed–torque line:
  ω_min/ω0_out + τ_hold/τ_L_out ≤ 1, ω_min ≤ the output speed limit, τ_hold ≤ the peak output torque.
- `hold_range = true`: the drive holds τ_hold continuously: τ_hold ≤ its continuous output torque and
  ≤ the RMS torque that heats its winding to T_max at the ambient (the thermal check at a constant torque).
- `min_peak_torque_Nm`: the peak output torque is at least this.
τ_hold (`hold_states`): the largest |gravity torque| at the joint (v = a = 0, the chosen drives' masses in
place) with the joint at 181 evenly spaced angles over its range of motion (the model's limits) and every
other joint at each combination of the ends and the middle of the box the motions' start and end poses
span (only the ends where that would exceed 729 combinations; a joint no motion moves stays at its pose).
This stands in for "the rest of the arm in its worst pose from the motions' boxes": the worst pose of a
smooth gravity torque lies at those points or between them, where the grid misses it by O(h²). Stated
with every result.

Transparency (`max_backdrive_torque_Nm`, `max_reflected_inertia_ratio`, `backdrivable = true`):
- back-drive torque at the output τ_bd = τ_f·N/η_back, with the motor's Coulomb friction τ_f (the catalog's
  friction_torque, MGDB `coulomb_friction`, else k_t·I_0 from the no-load current), viscous friction
  neglected at the start of motion, and the gearhead's reverse efficiency η_back = 2 − 1/η (the same
  Coulomb friction loss, referred to the other side: a gear of forward efficiency η loses (1 − η) of the
  input power when driven; driven from the output the loss is that fraction of the larger torque, so
  η_back = 1 − (1 − η)/η). η_back ≤ 0 (η ≤ 1/2): self-locking, "not back-drivable" (τ_bd = inf).
  A drive whose friction or efficiency is unknown does not pass a bound on τ_bd.
- reflected inertia ratio J·N²/M_jj: M_jj the joint's own diagonal entry of Drake's mass matrix of the
  design without drive masses (arm + exoskeleton), least over the motions' poses (21 per motion along
  the straight joint path) — the worst case for the wearer.
Both bounds are drive filters (drive.DriveConstraints): the ratio becomes a bound on J·N² per joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..design import Requirements  # declared with the design file's other sections ([requirements])
from ..sizing_quantities import BY_NAME, DESIGN_QUANTITIES, KEYS, QUANTITIES  # noqa: F401  (declared once, below design)
from ..errors import ExoOptError
from ..quantities import Quantity

HOLD_ANGLES = 181  # states over a joint's range of motion for its worst holding torque
HOLD_MAX_COMBINATIONS = 729  # 3^6: the other joints at ends and middles of their box; beyond: ends only
POSES_PER_MOTION = 21  # poses along each motion's straight joint path for the least limb inertia

NONE = Requirements()


def design_requirements(design, label: str) -> dict:
    """The keys of a design's [requirements] for one actuator label: the global ones, replaced by the joint's own."""
    req = getattr(design, "requirements", {}) or {}
    return {k: v for k, v in {**req.get("*", {}), **req.get(label, {})}.items() if k in KEYS}


@dataclass(frozen=True)
class HoldStates:
    """The static states of `hold_states` and, per actuator label, the rows that sweep its joint's range."""

    basis: object  # exo_opt.actuators.torque_basis.TorqueBasis over the states (v = a = 0)
    rows: Mapping[str, np.ndarray] = field(default_factory=dict)
    description: str = ""

    def torque(self, axis: str, joint_index: int, masses: Mapping[str, float]) -> float:
        """Worst |holding torque| [N·m] of the joint over its states with the drive masses in place."""
        r = self.rows[axis]
        tau = self.basis.base[r, joint_index].copy()
        for k, m in masses.items():
            if m:
                tau += m * self.basis.unit[k][r, joint_index]
        return float(np.max(np.abs(tau)))


def _box(plant, motions) -> tuple[np.ndarray, np.ndarray]:
    from ..pipeline import endpoints

    poses = [q for m in motions for q in endpoints(plant, m)] or [plant.default_q]
    poses = np.array(poses)
    return poses.min(axis=0), poses.max(axis=0)


def hold_states(design, motions, axes) -> HoldStates:
    """The states of the worst holding torque of each of `axes` (module docstring) as one torque basis."""
    import itertools
    from types import SimpleNamespace

    from ..motion.profiles import Trajectory
    from .torque_basis import torque_basis

    plant = design.plant()
    lo_box, hi_box = _box(plant, motions)
    lower, upper = np.asarray(plant.lower, float), np.asarray(plant.upper, float)
    labels = {a.label: a.joint for a in design.actuators}
    states, rows = [], {}
    for axis in axes:
        j = plant.joint_index(labels[axis])
        if not (math.isfinite(lower[j]) and math.isfinite(upper[j])):
            raise ExoOptError(f"joint {labels[axis]}: its range of motion is unbounded, so the worst holding torque "
                              "over it (min_speed_rad_s, hold_range) is not defined; give the joint finite limits")
        others = [k for k in range(len(lower)) if k != j and hi_box[k] > lo_box[k]]
        levels = 3 if 3 ** len(others) <= HOLD_MAX_COMBINATIONS else 2
        values = [np.linspace(lo_box[k], hi_box[k], levels) for k in others]
        angles = np.linspace(lower[j], upper[j], HOLD_ANGLES)
        start = sum(len(s) for s in states)
        block = []
        for combo in itertools.product(*values) if others else [()]:
            q = np.tile(0.5 * (lo_box + hi_box), (HOLD_ANGLES, 1))
            for k, x in zip(others, combo):
                q[:, k] = x
            q[:, j] = angles
            block.append(q)
        block = np.vstack(block)
        states.append(block)
        rows[axis] = np.arange(start, start + len(block))
    q = np.vstack(states)
    zeros = np.zeros_like(q)
    traj = Trajectory(np.arange(len(q), dtype=float), q, zeros, zeros)
    basis = torque_basis(design, SimpleNamespace(name="static holding states", timing=None), traj=traj)
    return HoldStates(basis, rows, f"worst holding torque: each joint at {HOLD_ANGLES} angles over its range, the others "
                                   "at the ends and middle of the motions' box")


def limb_inertia(design, motions) -> dict[str, float]:
    """actuator label -> least M_jj [kg·m²] over the motions' poses (module docstring), drive masses zero."""
    from ..pipeline import endpoints, set_drive_masses

    model = design.plant()
    plant = model.plant
    ctx = model.new_context()
    set_drive_masses(design, plant, ctx, {a.label: 0.0 for a in design.actuators})
    poses = []
    for m in motions:
        q0, q1 = endpoints(model, m)
        poses += [q0 + s * (q1 - q0) for s in np.linspace(0.0, 1.0, POSES_PER_MOTION)]
    if not poses:
        poses = [model.default_q]
    least = np.full(plant.num_velocities(), np.inf)
    for q in poses:
        plant.SetPositions(ctx, q)
        least = np.minimum(least, np.diag(plant.CalcMassMatrix(ctx)))
    return {a.label: float(least[model.joint_index(a.joint)]) for a in design.actuators}


# ------------------------------------------- mass against transparency (the design report, glowinski's study)

BACKDRIVE_BOUNDS_NM = (None, 1.0, 0.5, 0.3, 0.2, 0.1)  # bounds on the worst back-drive torque of the set
INERTIA_RATIO_BOUNDS = (None, 20.0, 10.0, 5.0, 3.0, 2.0)  # bounds on the worst J·N² / least limb inertia


def mass_without_requirements(drive_sets, bases, mode: str = "sequential", ambient_C: float = 25.0):
    """The total drive mass of the same sizing without the capability and transparency requirements (kg), a
    sentence when that sizing fails, or None when no joint has a requirement (`size --json`'s
    `mass_without_requirements_kg`)."""
    from .sizing import least_total_mass, with_requirements

    if not any(not o.requirements.is_empty() for o in drive_sets.options.values()):
        return None
    plain = with_requirements(drive_sets, {a: NONE for a in drive_sets.options})
    try:  # size_bases(plain, ...).total_mass_kg without its report's rankings
        return least_total_mass(plain, bases, mode, ambient_C)
    except ExoOptError as exc:
        return f"no feasible set ({str(exc).split(';')[0]})"


def transparency_of(res) -> tuple[float, float]:
    """(worst back-drive torque N·m, worst J·N² / least limb inertia) of a sizing's chosen drives (inf: a drive
    that is not back-drivable or whose friction is unknown)."""
    bd = max((c.backdrive_torque_Nm if np.isfinite(c.backdrive_torque_Nm) else np.inf)
             for c in (s.best for s in res.selections.values()))
    ratio = max(res.selections[a].best.reflected_inertia_kg_m2 / res.limb_inertia[a] for a in res.selections)
    return float(bd), float(ratio)


def pareto_front(points) -> list:
    """The points (mass, back-drive, ratio, ...) no other point beats or equals in all three (lower is better)."""
    out = []
    for p in points:
        if not any(q is not p and q[0] <= p[0] and q[1] <= p[1] and q[2] <= p[2] and (q[:3] != p[:3])
                   for q in points):
            if not any(o[:3] == p[:3] for o in out):
                out.append(p)
    return sorted(out)


def transparency_grid(drive_sets, bases, backdrive_bounds=BACKDRIVE_BOUNDS_NM,
                      ratio_bounds=INERTIA_RATIO_BOUNDS, short=lambda text: text.split(";")[0]) -> list[tuple]:
    """For each pair (bound on every joint's back-drive torque N·m, bound on every joint's reflected inertia
    ratio; None = no bound) on top of the joints' own requirements: (bd, ratio, SizingResult or None, reason);
    short(message) shortens a refusal that names no binding requirement."""
    import re
    from dataclasses import replace

    from .sizing import size_bases, with_requirements

    grid = []
    for bd in backdrive_bounds:
        for ir in ratio_bounds:
            reqs = {a: replace(o.requirements, max_backdrive_torque_Nm=bd, max_reflected_inertia_ratio=ir)
                    for a, o in drive_sets.options.items()}
            try:
                res = size_bases(with_requirements(drive_sets, reqs), bases, count=False)
            except ExoOptError as exc:
                m = re.search(r"joint '([^']+)'.*?binding requirement (\w+)", str(exc))
                grid.append((bd, ir, None, f"no drive at {m.group(1)} (binding {m.group(2)})" if m else
                             short(str(exc))))
                continue
            grid.append((bd, ir, res, ""))
    return grid


def transparency_front_json(grid) -> dict:
    """The grid of `transparency_grid` and its Pareto front (total mass, worst back-drive, worst ratio) as JSON."""
    pts = [(r.total_mass_kg, *transparency_of(r), bd, ir) for bd, ir, r, _ in grid if r is not None]
    front = pareto_front(pts)

    def num(x):
        return None if x is None or x == float("inf") else float(x)

    return {"grid": [{"max_backdrive_torque_Nm": bd, "max_reflected_inertia_ratio": ir,
                      "total_mass_kg": None if r is None else float(r.total_mass_kg),
                      "worst_backdrive_Nm": None if r is None else num(transparency_of(r)[0]),
                      "worst_inertia_ratio": None if r is None else num(transparency_of(r)[1]),
                      "drives": None if r is None else {s.joint: r.selections[s.label].best.drive_id for s in r.sites},
                      "refused": m or None} for bd, ir, r, m in grid],
            "pareto_front": [{"total_mass_kg": float(p[0]), "worst_backdrive_Nm": num(p[1]),
                              "worst_inertia_ratio": num(p[2]), "max_backdrive_torque_Nm": p[3],
                              "max_reflected_inertia_ratio": p[4]} for p in front]}
