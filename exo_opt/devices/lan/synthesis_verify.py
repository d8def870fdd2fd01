"""Verification of a lan synthesis result on a dense check of its own output (not only the solver's grid).

The synthesis (synthesis.py) optimises on a 16 x 10 ROM grid: the stroke there is checked at the ends only and
torque > 0 (the slider maps' monotonicity) at the grid points only, so a design can keep every grid constraint and
still use more stroke than the motor has, dip to ~0 N·m between grid points or fold its slider map back. This
module checks a design at every sample of a dense grid over the ROM box, ends and corners included:

- assembly on the device's working modes at every sample;
- the slider map is monotone: dD/dtheta (the torque per newton, F dD/dtheta) > 0 at every sample;
- the stroke used is the map's range (max - min of D over the dense grid), not the ends' difference;
- every margin of synthesis.pitch_terms / yaw_terms (Types 1-5, both slider-cranks, |r4|) at every sample;

and reports the ROM-minimum torque as the dense minimum (the optimisation grid's values included), refined by
zooming into the best cells (`_refine`). What fails is refused naming the chain, the constraint, the value found
and where (theta_p, theta_y in degrees).

Density (measured on the study's optimum; tests/test_lan_synthesis_verify.py checks the result against 6401 and
761 x 881 samples): the pitch minimum moves 2e-8 relative from 801 to 6401 samples; the yaw minimum on 96 x 111 is
2e-4 above its 761 x 881 value, so the minima are refined locally.
PITCH_DENSE = 15 * 100 + 1 and YAW_DENSE = (15 * 10 + 1, 9 * 10 + 1) hold the optimisation grid's lines (each grid
interval split into 100 and 10 x 10 cells); 0.063 deg and 0.63 x 1.22 deg apart.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import mechanism as lan
from . import synthesis as syn

PITCH_DENSE = 1501  # theta_p samples of the pitch check (the 16-point grid's lines included, 0.063 deg apart)
YAW_DENSE = (151, 91)  # theta_p x theta_y samples of the yaw check (the 16 x 10 grid's lines included)
TOL = 1e-6  # the same row tolerance as the grid check (synthesis.chain_objective: SLSQP's constraint tolerance)
REFINE_CELLS = 3  # best dense samples zoomed into (at once, one batch per level)
REFINE_LEVELS = 3  # zoom levels, each a 21-point (pitch) / 11 x 11 (yaw) grid over +-1 cell of the previous


@dataclass(frozen=True)
class Verification:
    """A chain checked at every sample of the dense grid (torques at settings.force_n, N·m; stroke mm)."""

    chain: str
    ok: bool
    min_torque_nm: float  # dense, refined minimum over the ROM (nan when it does not assemble everywhere)
    grid_min_torque_nm: float  # the optimisation grid's minimum (what the solver saw)
    min_at_deg: tuple  # (theta_p,) or (theta_p, theta_y) of the minimum
    stroke_used_mm: float  # the map's range over the dense grid
    violation: str  # "" when ok; else chain, constraint, value found and where
    samples: int


def _where(chain: str, angles) -> str:
    a = [float(np.degrees(v)) for v in angles]
    return f"theta_p = {a[0]:.2f} deg" if chain == "pitch" else f"theta_p = {a[0]:.2f} deg, theta_y = {a[1]:.2f} deg"


def _pitch_blocks(n: int, m: float, pm: float):
    """(name, size, value found from the row, the limit) of pitch_terms' constraint rows (its stroke row skipped)."""
    return [("stroke (ends)", 1, None, None),
            ("Type 4 pitch singularity", 1, lambda r: f"{lan.ROM_THETA_P_DEG[0] - pm - 10 * r:.2f} deg",
             f"<= {lan.ROM_THETA_P_DEG[0] - pm:g} deg"),
            ("Type 5 pitch singularity", 1, lambda r: f"{10 * r + lan.ROM_THETA_P_DEG[1] + pm:.2f} deg",
             f">= {lan.ROM_THETA_P_DEG[1] + pm:g} deg"),
            ("pitch slider-crank dead-centre margin", n, lambda r: f"{10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("pitch slider-crank coupler-normal margin", n, lambda r: f"{10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("|r4p|", 1, lambda r: f"{(syn.R4_MAX_M - r) / lan.MM:.2f} mm", f"<= {syn.R4_MAX_M / lan.MM:g} mm")]  # fmt: skip


def _yaw_blocks(n: int, m: float):
    return [("Type 1 margin (theta5 off 0 deg)", n, lambda r: f"theta5 {10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("Type 3 margin (theta5 off 180 deg)", n, lambda r: f"theta5 {180 - m - 10 * r:.2f} deg", f"<= {180 - m:g} deg"),
            ("Type 2 margin (arc u2-u5 short of alpha24 + alpha45)", n, lambda r: f"{10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("yaw slider-crank dead-centre margin", n, lambda r: f"{10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("yaw slider-crank coupler-normal margin", n, lambda r: f"{10 * r + m:.2f} deg", f">= {m:g} deg"),
            ("|r4y|", 1, lambda r: f"{(syn.R4_MAX_M - r) / lan.MM:.2f} mm", f"<= {syn.R4_MAX_M / lan.MM:g} mm")]  # fmt: skip


def _first_violation(chain, cons, blocks, points) -> str:
    """The worst violated row of the first block that fails (points: angles per sample, rad), or ""."""
    at = 0
    for name, size, found, limit in blocks:
        rows = cons[at:at + size]
        at += size
        if found is None:
            continue
        bad = ~(rows >= -TOL)  # NaN (does not assemble) counts as violated
        if np.any(bad):
            k = int(np.argmin(np.where(np.isfinite(rows), rows, -np.inf)))
            where = _where(chain, points[k]) if size > 1 else "over the whole ROM"
            value = "not assembled" if not np.isfinite(rows[k]) else found(rows[k])
            return f"{chain}: {name} {value} at {where}; needs {limit}"
    return ""


def _refine(chain: str, design, settings, axes, torque) -> tuple[float, tuple]:
    """The minimum of the torque over the ROM box, zoomed into the REFINE_CELLS best dense cells at once: each level a
    grid over +-1 cell around each cell's best point so far (clipped to the ROM). Returns (minimum, angles rad)."""
    flat = torque.ravel()
    order = np.argsort(flat, kind="stable")
    best_v = float(flat[order[0]])
    best_at = tuple(float(ax[i]) for ax, i in zip(axes, np.unravel_index(order[0], torque.shape)))
    cells = order[:REFINE_CELLS]
    centre = np.array([[ax[i] for ax, i in zip(axes, np.unravel_index(k, torque.shape))] for k in cells])  # (k, dims)
    half = np.array([ax[1] - ax[0] for ax in axes])
    live = np.ones(len(cells), bool)  # a cell whose zoom leaves the working modes stops there
    n = 21 if chain == "pitch" else 11
    u = np.linspace(-1.0, 1.0, n)
    for _ in range(REFINE_LEVELS):
        sub = [np.clip(centre[:, d, None] + u * half[d], ax[0], ax[-1]) for d, ax in enumerate(axes)]  # (k, n) each
        with np.errstate(all="ignore"):
            if chain == "pitch":
                tq = syn.pitch_terms(design, settings, tp=sub[0])[0]  # (k, n)
                pts = [sub[0]]
            else:
                TP = np.broadcast_to(sub[0][:, :, None], (len(cells), n, n))
                TY = np.broadcast_to(sub[1][:, None, :], (len(cells), n, n))
                tq = syn.yaw_terms(design, settings, grid=(TP, TY))[0].reshape(len(cells), -1)  # (k, n * n)
                pts = [TP.reshape(len(cells), -1), TY.reshape(len(cells), -1)]
        live &= np.all(np.isfinite(tq), axis=1)
        if not np.any(live):
            break
        j = np.argmin(np.where(np.isfinite(tq), tq, np.inf), axis=1)
        rows = np.arange(len(cells))
        centre = np.where(live[:, None], np.stack([p[rows, j] for p in pts], axis=1), centre)
        half = 2 * half / (n - 1)
        k = int(np.argmin(np.where(live, tq[rows, j], np.inf)))
        if tq[k, j[k]] < best_v:
            best_v, best_at = float(tq[k, j[k]]), tuple(float(c) for c in centre[k])
    return best_v, best_at


def verify(design: lan.LanDesign, chain: str, settings: syn.SynthSettings) -> Verification:
    """Check one chain of a design at every sample of the dense ROM grid (module docstring); torques at
    settings.force_n (N·m)."""
    m, pm = settings.joint_margin_deg, settings.pitch_margin_deg
    with np.errstate(all="ignore"):
        if chain == "pitch":
            grid_tq = syn.pitch_terms(design, settings)[0]
            tp = np.radians(np.linspace(*lan.ROM_THETA_P_DEG, PITCH_DENSE))
            tq, cons = syn.pitch_terms(design, settings, tp=tp)
            D = lan.pitch_chain(design, tp).s_p
            axes, points = (tp,), tp[:, None]
            blocks = _pitch_blocks(len(tp), m, pm)
        else:
            grid_tq = syn.yaw_terms(design, settings)[0]
            dense = replace(settings, n_p=YAW_DENSE[0], n_y=YAW_DENSE[1])
            TP, TY = syn._grid(dense)
            tq, cons, D = syn.yaw_terms(design, dense)
            tq = tq.reshape(TP.shape)
            axes, points = (TP[:, 0], TY[0]), np.stack([TP.ravel(), TY.ravel()], axis=1)
            blocks = _yaw_blocks(TP.size, m)
    grid_min = float(np.min(grid_tq)) if np.all(np.isfinite(grid_tq)) else float("nan")
    samples = int(np.size(tq))
    finite = np.isfinite(tq) & np.isfinite(np.reshape(D, np.shape(tq)))
    flat_tq = np.ravel(tq)
    if not np.all(finite):
        k = int(np.flatnonzero(~np.ravel(finite))[0])
        return Verification(chain, False, float("nan"), grid_min, (), float("nan"),
                            f"{chain}: does not assemble on the working modes at {_where(chain, points[k])}", samples)
    stroke = float(np.max(D) - np.min(D))
    violation = ""
    if np.any(flat_tq <= 0):
        k = int(np.argmin(flat_tq))
        violation = (f"{chain}: slider map not monotone (torque F dD/dtheta {flat_tq[k]:.3g} N·m) at "
                     f"{_where(chain, points[k])}; needs > 0 everywhere")
    elif stroke > settings.stroke_m + TOL:
        violation = (f"{chain}: stroke used (the slider map's range over the ROM) {stroke / lan.MM:.2f} mm; "
                     f"needs <= the motor stroke {settings.stroke_m / lan.MM:g} mm")
    else:
        violation = _first_violation(chain, cons, blocks, points)
    lo, at = _refine(chain, design, settings, axes, tq)
    if np.isfinite(grid_min) and grid_min < lo:  # the grid's own points (equal up to round-off to dense ones)
        lo = grid_min
    return Verification(chain, not violation, lo, grid_min, tuple(float(np.degrees(a)) for a in at),
                        stroke / lan.MM, violation, samples)
