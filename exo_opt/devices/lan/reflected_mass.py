"""Reflected masses of the arm seen by the pitch and yaw SEAs, eqs. (29)-(30) of 004_0ab840ec528ecf37.txt.

The arm's kinetic energy in slider coordinates is T = 1/2 D_dot^T (J^T M J) D_dot with M(q) Drake's mass
matrix over (theta_p, theta_y) and J = d(theta_p, theta_y)/d(D_ap, D_ay); the diagonal entries are the
masses each motor accelerates, M_ap = (J^T M J)_11 and M_ay = (J^T M J)_22, and the off-diagonal entry
couples the two axes (the two-inertia model of eqs. (31)-(34) drops it).

Eq. (29) prints M_ap = I_ap h_p1^2 + I_ay h_p2^2 with h = dtheta_a/dD_a, which is exactly the diagonal of
J^T M J for the gimbal's M = diag(I_ap, I_ay). Eq. (30) prints I_ap = 1/2 m (r cos theta_ay)^2 and
I_ay = 1/2 m r^2. With those halves, m = 2.44 kg and r = 135 mm give ROM means of 18.8 / 47.7 kg, half
of the paper's 37.5 / 95.5 kg. Without the halves (I = m r^2, the point mass's moments, which is what
Drake's mass matrix gives) they are 37.50 / 95.33 kg as a plain mean over the 1 deg grid of the ROM box
(96 x 111 poses), and 37.63 / 93.2 kg as an integral mean over the box. The printed 1/2 looks like the
1/2 of the kinetic energy 1/2 I omega^2 carried into the inertia. `readings()` tabulates all four.

The seed says only "the average value ... in the range of motion", not how it averaged. M_ay rises to
~3,400 kg at a corner of the box, so a plain grid mean (which over-weights the edges) depends on the
grid: 95.33 kg at 1 deg, 94.23 at 0.5 deg, 93.71 at 0.25 deg, tending to the integral mean 93.2 kg
(M_ap: 37.50, 37.57, 37.60 -> 37.63). `averaging_spread()` measures this; the study compares the seed
with the 1 deg plain mean, with the distance from it to the integral mean as the tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from . import chain_adapter as chain
from . import mechanism as lan
from .arm_dynamics import ArmParams, arm_plant, mass_matrix

PAPER_M_AP_KG = 37.5  # Sect. 5.1, aligned arm m = 2.44 kg, r = 135 mm
PAPER_M_AY_KG = 95.5
PAPER_M_M_KG = 18.19
GRID_1DEG = (96, 111)  # theta_p -20..75, theta_y -40..70 in 1 deg steps


@dataclass(frozen=True)
class ReflectedMassMap:
    """Reflected masses over the ROM box (kg), grid axes in rad; M_apy is the pitch-yaw coupling term."""

    arm: ArmParams
    theta_p: np.ndarray  # (n_p,)
    theta_y: np.ndarray  # (n_y,)
    M_ap: np.ndarray  # (n_p, n_y)
    M_ay: np.ndarray
    M_apy: np.ndarray

    @property
    def grids(self):
        return np.meshgrid(self.theta_p, self.theta_y, indexing="ij")

    def grid_mean(self, which: str) -> float:
        """Plain mean of the grid values: the paper's average (module docstring)."""
        return float(np.mean(getattr(self, which)))

    def integral_mean(self, which: str) -> float:
        """Integral mean over the theta_p x theta_y box (trapezoid rule, mechanism.rom_mean)."""
        TP, TY = self.grids
        return lan.rom_mean(getattr(self, which), TP, TY)


def reflected_matrix(arm: ArmParams, theta_p, theta_y, design=None) -> np.ndarray:
    """J^T M J (kg) at every pose (..., 2, 2), poses in rad, unchecked (NaN where not assembled)."""
    design = design or lan.table2_design()
    theta_p, theta_y = np.broadcast_arrays(np.asarray(theta_p, float), np.asarray(theta_y, float))
    J = chain.jacobian_unchecked(design, theta_p, theta_y)  # pose_unchecked's J, the same numbers
    M = mass_matrix(arm_plant(arm, False), theta_p, theta_y)
    return _congruence(J, M)


def _congruence(J: np.ndarray, M: np.ndarray) -> np.ndarray:
    """J^T M J of (..., 2, 2) stacks: np.einsum("...ki,...kl,...lj->...ij", J, M, J) written out, in einsum's own
    order (k outer, l inner, each term (J_ki M_kl) J_lj added left to right), so the same bits at a quarter of
    its cost (tests/test_lan_dynamics.py compares the bytes)."""
    out = np.empty(np.broadcast_shapes(J.shape, M.shape))
    for i in range(2):
        for j in range(2):
            acc = None
            for k in range(2):
                for l in range(2):
                    t = (J[..., k, i] * M[..., k, l]) * J[..., l, j]
                    acc = t if acc is None else acc + t
            out[..., i, j] = acc
    return out


def reflected_mass_map(arm: ArmParams, n_p: int = GRID_1DEG[0], n_y: int = GRID_1DEG[1], design=None) -> ReflectedMassMap:
    """M_ap, M_ay, M_apy over a uniform n_p x n_y grid of the ROM box (default: 1 deg steps)."""
    for name, n in (("n_p", n_p), ("n_y", n_y)):
        if not (isinstance(n, (int, np.integer)) and 2 <= n <= 2000):
            raise ExoOptError(f"grid size {name} = {n!r}: give an integer between 2 and 2000")
    TP, TY = lan.rom_grid(n_p, n_y)
    return _map_of(arm, TP, TY, reflected_matrix(arm, TP, TY, design))


def _map_of(arm: ArmParams, TP, TY, MD) -> ReflectedMassMap:
    """The map of J^T M J values MD (n_p, n_y, 2, 2) on the rom_grid TP, TY (its M_* are views of MD, as always)."""
    if not np.all(np.isfinite(MD)):
        raise ExoOptError("the ROM grid contains poses the linkage cannot reach; check the design")  # pragma: no cover
    return ReflectedMassMap(arm, TP[:, 0], TY[0], MD[..., 0, 0], MD[..., 1, 1], MD[..., 0, 1])


def _nested_maps(arm: ArmParams, steps_deg, design=None) -> dict:
    """reflected_mass_map(arm, *grid_size(step)) for each step (deg), the finest computed and each coarser one
    taken from it where its grid is a subgrid (every k-th angle, k = step / finest an integer, the very same
    radians: checked), else computed. J^T M J is computed pose by pose, so a subgrid's values are the coarse
    map's bit for bit; they are copied into an array of the coarse map's own layout, so that its means sum in
    the same order too (tests/test_lan_dynamics.py)."""
    finest = min(steps_deg)
    TPf, TYf = lan.rom_grid(*grid_size(finest))
    MDf = reflected_matrix(arm, TPf, TYf, design)
    maps = {}
    for step in steps_deg:
        TP, TY = lan.rom_grid(*grid_size(step))
        k = round(step / finest)
        if step == finest:
            maps[step] = _map_of(arm, TPf, TYf, MDf)
        elif abs(step / finest - k) < 1e-12 and np.array_equal(TP, TPf[::k, ::k]) and np.array_equal(TY, TYf[::k, ::k]):
            maps[step] = _map_of(arm, TP, TY, np.ascontiguousarray(MDf[::k, ::k]))
        else:
            maps[step] = _map_of(arm, TP, TY, reflected_matrix(arm, TP, TY, design))
    return maps


def reflected_mass_at(arm: ArmParams, theta_p: float, theta_y: float, design=None) -> np.ndarray:
    """J^T M J (kg, 2 x 2) at one pose (rad) inside the ROM; ExoOptError naming the pose otherwise."""
    design = design or lan.table2_design()
    for name, v in (("theta_p", theta_p), ("theta_y", theta_y)):
        if not math.isfinite(v):
            raise ExoOptError(f"{name} = {v} is not a finite angle; give degrees inside the ROM")
    if not bool(lan.in_rom(theta_p, theta_y)):
        raise ExoOptError(f"pose theta_p = {math.degrees(theta_p):g}, theta_y = {math.degrees(theta_y):g} deg is outside the ROM "
                          f"(theta_p {lan.ROM_THETA_P_DEG}, theta_y {lan.ROM_THETA_Y_DEG} deg); give a pose inside it")
    chain.pose_checked(design, theta_p, theta_y)
    return reflected_matrix(arm, theta_p, theta_y, design)


def readings(rm: ReflectedMassMap) -> list[dict]:
    """The four readings of eqs. (29)-(30) x averaging, with the paper's 37.5 / 95.5 kg (module docstring).

    Only meaningful for a point-mass arm (the printed 1/2 halves every inertia, so it halves the masses).
    """
    rows = []
    for label, scale in (("printed eq. (30): I = 1/2 m r^2", 0.5), ("point mass: I = m r^2 (Drake)", 1.0)):
        for avg, f in (("plain mean, 1 deg grid", rm.grid_mean), ("integral mean over the box (trapezoid, same grid)", rm.integral_mean)):
            ap, ay = scale * f("M_ap"), scale * f("M_ay")
            rows.append({"inertia": label, "average": avg, "M_ap_kg": ap, "M_ay_kg": ay,
                         "M_ap_vs_paper": ap / PAPER_M_AP_KG - 1.0, "M_ay_vs_paper": ay / PAPER_M_AY_KG - 1.0})
    return rows


def grid_size(step_deg: float) -> tuple[int, int]:
    """(n_p, n_y) of a rom_grid with step_deg steps over the ROM box, ends included."""
    spans = [hi - lo for lo, hi in (lan.ROM_THETA_P_DEG, lan.ROM_THETA_Y_DEG)]
    n = [round(sp_ / step_deg) + 1 for sp_ in spans]
    if any(abs((k - 1) * step_deg - sp_) > 1e-9 for k, sp_ in zip(n, spans)):
        raise ExoOptError(f"grid step {step_deg!r} deg does not divide the ROM box {spans} deg; give a divisor such as 1 or 0.5")
    return n[0], n[1]


def averaging_spread(arm: ArmParams, steps_deg=(1.0, 0.5, 0.25), design=None) -> dict:
    """How the ROM average of (M_ap, M_ay) depends on the averaging (kg): the plain mean on grids of
    each step (deg), and the integral mean (trapezoid) on the finest grid, the grid-free definition."""
    maps = _nested_maps(arm, steps_deg, design)  # the coarser grids are subgrids of the finest: computed once
    finest = maps[min(steps_deg)]
    return {"plain_mean_by_step_deg": {f"{k:g}": [m.grid_mean("M_ap"), m.grid_mean("M_ay")] for k, m in maps.items()},
            "integral_mean": [finest.integral_mean("M_ap"), finest.integral_mean("M_ay")],
            "integral_step_deg": min(steps_deg)}


def kinetic_energy_mass(arm: ArmParams, theta_p: float, theta_y: float, design=None, h: float = 1e-7) -> np.ndarray:
    """(M_ap, M_ay) = 2 T for a unit slider velocity, T from Drake's CalcKineticEnergy, the joint velocity
    from central differences of the forward chain (an independent check of J and of J^T M J)."""
    design = design or lan.table2_design()
    pose = chain.pose_unchecked(design, theta_p, theta_y)
    ap = arm_plant(arm, False)
    out = np.empty(2)
    D = np.array([float(pose.D_p), float(pose.D_y)])
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        tp1, ty1 = chain.angles_of_displacements(design, *(D + e))
        tp0, ty0 = chain.angles_of_displacements(design, *(D - e))
        v = np.array([float(tp1 - tp0), float(ty1 - ty0)]) / (2 * h)
        ap.plant.SetPositions(ap.context, [theta_p, theta_y])
        ap.plant.SetVelocities(ap.context, v)
        out[j] = 2.0 * ap.plant.CalcKineticEnergy(ap.context)
    return out
