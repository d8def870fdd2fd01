"""What a sizing result asks of each chosen drive: the motions' (speed, torque) operating points beside the
drive's ratings, for `size --plot` and the design report's figure (exo_opt.plots.sizing_figure draws them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sizing import build_bases, joint_requirement_for, prepare_drives


@dataclass(frozen=True)
class DriveOperatingPoints:
    """One joint's chosen drive and what the motions ask of it, at the joint (output) side (SI).

    torque: |τ + J N² q̈| per sample (N·m), the drive's own reflected inertia included as sizing
    checks it; speed: |q̇| per sample (rad/s); motion: the motion name of each sample.
    line: (no-load output speed rad/s, torque intercept N·m) of the speed–torque line, None if unknown.
    """

    joint: str
    axis: str
    drive: str
    torque: np.ndarray
    speed: np.ndarray
    motion: tuple[str, ...]
    peak_available_Nm: float
    continuous_available_Nm: float
    rms_required_Nm: float
    speed_available_rad_s: float
    line: tuple[float, float] | None
    binding: str
    margin: float


def sizing_operating_points(design, result, motions, drive_sets=None, samples: int = 401, bases=None,
                            catalog_path=None, paper_kits: bool = False,
                            allow_unverified: bool = False) -> list[DriveOperatingPoints]:
    """Per joint of a SizingResult: the chosen drive's ratings and the motions' operating points.

    motions: the MotionSpecs the result was sized for; drive_sets: the DriveSets it was sized on
    (exo_opt.actuators.sizing.prepare_drives; default: prepared again from catalog_path, paper_kits,
    allow_unverified and the result's options); bases: the torque bases it was sized for (e.g. timed
    motions; default rebuilt from `motions`). The requirements are taken with the chosen drives' masses
    in place, so the chosen drive's speed–torque line is the one its checks used.
    """
    if drive_sets is None:
        drive_sets = prepare_drives(design, catalog_path, allow_unverified, paper_kits, result.options)
    dsets = drive_sets.sets
    bases = build_bases(design, list(motions), samples) if bases is None else list(bases)
    out = []
    for site in result.sites:
        c = result.selections[site.label].best
        drives = dsets[site.label]
        ids = drives.ids
        i = c.index if 0 <= c.index < len(ids) and ids[c.index] == c.drive_id else ids.index(c.drive_id)
        req = joint_requirement_for(bases, site.label, result.masses_kg)
        w0, ts = float(drives.no_load_speed_out[i]), float(drives.stall_torque_out[i])
        line = (w0, ts) if math.isfinite(w0) and math.isfinite(ts) and w0 > 0 and ts > 0 else None
        names = tuple(n for b in bases for n in [b.motion] * len(b.traj.t))
        out.append(DriveOperatingPoints(site.joint, site.label, c.drive_id,
                                        np.abs(req.tau + c.reflected_inertia_kg_m2 * req.qdd), np.asarray(req.speed),
                                        names, c.peak_available_Nm, c.continuous_available_Nm, c.rms_required_Nm,
                                        c.speed_available_rad_s, line, c.binding, c.margin))
    return out
