"""BONES weight compensation (Chapter 5, 003_8ea54077b29026e5.txt): gravity torques -> spring forces -> rates.

* Gravity: the torques that hold the arm still, eq. (5.2), come from the Drake plant `bones`
  (Table 5.1 masses and CoMs), not from a hand sum (the hand sum is the test oracle).
* Three springs in parallel with cylinders 1, 3 and 4: J_s = those rows of J_c over the three
  shoulder angles, F = (J_s^T)^-1 tau, eq. (5.4); F > 0 pushes (compression), F < 0 pulls.
  By default the cylinders are numbered as in eq. (4.5), the Jacobian Sect. 5.2 names; this
  is also the set left after deleting "the 2nd row" (Sect. 5.5) of the 4x3 Diamond Jacobian.
  The Appendix A.2 names are kept as a sensitivity reading (exo_opt/devices/bones/model.py, item 13).
* Sect. 5.6 linearisation: along the drop theta2 = 45 -> -45 deg with theta4 = 40 deg
  (theta1 = theta3 = 0), fit F_i = a_i + s_i q_i by least squares (numpy.polyfit); the spring
  rate is k_i = -s_i (a spring's force falls as it is stretched), free length a_i / k_i.
* Final single-elastic design (Sect. 5.6: 12 in, 1.96 lb/in): an extension spring from a frame
  anchor to a rod's rear end; the text gives no anchor (Fig. 5.6 is a photo), so we choose the
  anchor (and TTV or BTV) that minimises the RMS unbalanced shoulder torque over Table 4.1's ROM
  (scipy minimize), and report the residual tau_hold - tau_spring over that ROM.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from . import kinematics as kin

# "springs in parallel with cylinders 1, 3 and 4" (Sect. 5.5). The seed numbers the cylinders two
# ways: eq. (4.5) q = (TTV-CTL0, TTV-CTR0, BTV-CBL0, BTV-CBR0), the Jacobian Sect. 5.2 says it
# uses; Appendix A.2 (A.14)-(A.17) names q1 = BTV-CBR0, q2 = BTV-CBL0, q3 = TTV-CTL0,
# q4 = TTV-CTR0 but stacks its rows (A.18) in the (4.5) order. Sect. 5.5 "remove the 2nd row"
# of that matrix leaves TTV-CTL0, BTV-CBL0, BTV-CBR0 in either case, the (4.5) set.
# Rows below are 0-based indices into our q, which follows (4.5).
SPRING_ROWS = {"4.5": (0, 2, 3), "A.2": (3, 0, 1)}
DEFAULT_NUMBERING = "4.5"
SINGLE_SPRING_FREE_LENGTH_M = 12 * kin.INCH  # Sect. 5.6 "overall length 12 in", read as free length
SINGLE_SPRING_RATE_N_PER_M = 1.96 * kin.LBF / kin.INCH  # 1.96 lb/in = 343.2 N/m
N_PER_M_PER_LB_PER_IN = kin.LBF / kin.INCH


def hold_torques(thetas: np.ndarray) -> np.ndarray:
    """(N, 4) gravity-holding torques from the Drake plant, eq. (5.2)."""
    from .model import gravity_hold_torques

    return gravity_hold_torques(np.atleast_2d(thetas))


def _rows(numbering: str) -> tuple[int, int, int]:
    try:
        return SPRING_ROWS[numbering]
    except KeyError:
        raise ExoOptError(f"unknown cylinder numbering {numbering!r}; use one of {', '.join(SPRING_ROWS)}") from None


def spring_jacobian(theta_rad, geom: kin.BonesGeometry, numbering: str = DEFAULT_NUMBERING) -> np.ndarray:
    """J_s (3x3): rows of cylinders 1, 3, 4 (in `numbering`), shoulder columns (Sect. 5.5)."""
    return kin.cylinder_jacobian_unchecked(theta_rad, geom)[list(_rows(numbering)), :3]


def spring_forces(theta_rad, tau_shoulder, geom: kin.BonesGeometry, numbering: str = DEFAULT_NUMBERING) -> np.ndarray:
    """F = (J_s^T)^-1 tau (N, + = push), eq. (5.4); refuses a singular J_s."""
    Js = spring_jacobian(theta_rad, geom, numbering)
    if np.linalg.cond(Js) > 1e8:
        raise ExoOptError(
            f"J_s is singular at theta = {np.round(np.degrees(theta_rad), 1).tolist()} deg; "
            "springs on cylinders 1, 3, 4 cannot balance that pose"
        )
    return np.linalg.solve(Js.T, np.asarray(tau_shoulder, dtype=float)[:3])


@dataclass(frozen=True)
class SpringFit:
    """One spring's least-squares force-length line over the Sect. 5.6 drop."""

    cylinder: int  # 1-based, in the seed numbering used
    q_index: int  # 0-based index into our q (eq. 4.5 order)
    rate_n_per_m: float
    free_length_m: float
    mode: str  # "compression", "tension" or "mixed"
    r2: float
    q_m: np.ndarray
    force_n: np.ndarray

    @property
    def rate_lb_per_in(self) -> float:
        return self.rate_n_per_m / N_PER_M_PER_LB_PER_IN

    @property
    def realisable(self) -> bool:
        """A passive linear spring needs a positive rate, a positive free length and one sign of force.

        The fit F = k (L0 - q) with L0 <= 0 is a line no real spring follows (its length cannot
        reach zero, let alone below it); a NaN free length (k = 0) is not realisable either."""
        return self.rate_n_per_m > 0 and self.free_length_m > 0 and self.mode != "mixed"


def drop_poses(samples: int = 19, elbow_deg: float = 40.0) -> np.ndarray:
    """Sect. 5.6: theta2 from 45 to -45 deg, theta4 = 40 deg, theta1 = theta3 = 0 (rad)."""
    th2 = np.radians(np.linspace(45.0, -45.0, samples))
    return np.column_stack([np.zeros(samples), th2, np.zeros(samples), np.full(samples, np.radians(elbow_deg))])


def linearise_springs(
    geom: kin.BonesGeometry, poses: np.ndarray | None = None, numbering: str = DEFAULT_NUMBERING
) -> list[SpringFit]:
    """Spring rates and modes of the three parallel springs, Sect. 5.6 / Fig. 5.1."""
    poses = drop_poses() if poses is None else poses
    rows = _rows(numbering)
    tau = hold_torques(poses)
    F = np.array([spring_forces(t, tau_k, geom, numbering) for t, tau_k in zip(poses, tau)])
    Q = np.array([kin.cylinder_lengths_unchecked(t, geom)[list(rows)] for t in poses])
    fits = []
    for j, (label, row) in enumerate(zip((1, 3, 4), rows)):
        s, a = np.polyfit(Q[:, j], F[:, j], 1)
        pred = a + s * Q[:, j]
        ss = np.sum((F[:, j] - F[:, j].mean()) ** 2)
        r2 = 1.0 - np.sum((F[:, j] - pred) ** 2) / ss if ss > 0 else 1.0
        k = -s
        mode = "compression" if np.all(F[:, j] > 0) else "tension" if np.all(F[:, j] < 0) else "mixed"
        fits.append(SpringFit(label, row, float(k), float(a / k) if k != 0 else float("nan"), mode, float(r2), Q[:, j], F[:, j]))
    return fits


# ---------------------------------------------------------------- single elastic (final design)


def rom_grid(n: int = 4) -> np.ndarray:
    """An n^4 grid over Table 4.1's ROM (rad)."""
    from .model import TABLE_4_1_ROM_DEG

    axes = [np.radians(np.linspace(lo, hi, n)) for lo, hi in TABLE_4_1_ROM_DEG.values()]
    return np.array(list(itertools.product(*axes)))


@dataclass(frozen=True)
class SingleSpring:
    """An extension spring from a frame anchor (frame coordinates, m) to TTV or BTV."""

    vertex: str  # "TTV" or "BTV"
    anchor: tuple[float, float, float]
    free_length_m: float = SINGLE_SPRING_FREE_LENGTH_M
    rate_n_per_m: float = SINGLE_SPRING_RATE_N_PER_M


def _vertex_data(poses, geom):
    X = {"TTV": [], "BTV": []}
    D = {"TTV": [], "BTV": []}
    for t in poses:
        p, dt, db = kin.vertex_jacobians(t, geom)
        X["TTV"].append(p["TTV"])
        X["BTV"].append(p["BTV"])
        D["TTV"].append(dt)
        D["BTV"].append(db)
    return {k: np.array(v) for k, v in X.items()}, {k: np.array(v) for k, v in D.items()}


def _spring_torques(spring: SingleSpring, X, D, geom) -> np.ndarray:
    a = np.array(spring.anchor, dtype=float)
    a[1] -= geom.param1_m - geom.param1_sym_m  # frame point -> {F0}
    d = X[spring.vertex] - a
    L = np.linalg.norm(d, axis=1)
    T = spring.rate_n_per_m * np.maximum(L - spring.free_length_m, 0.0)  # extension spring: no push
    dL = np.einsum("ni,nij->nj", d / L[:, None], D[spring.vertex])  # (N, 3)
    return -T[:, None] * dL  # pulling shortens L


def single_spring_torques(spring: SingleSpring, poses: np.ndarray, geom: kin.BonesGeometry) -> np.ndarray:
    """Shoulder torques (N, 3) the spring applies (generalized forces, N m)."""
    X, D = _vertex_data(poses, geom)
    return _spring_torques(spring, X, D, geom)


def design_single_spring(geom: kin.BonesGeometry, poses: np.ndarray | None = None) -> tuple[SingleSpring, dict]:
    """Choose the anchor (and rod end) minimising the RMS unbalanced shoulder torque over the ROM."""
    from scipy.optimize import minimize

    poses = rom_grid() if poses is None else poses
    tau = hold_torques(poses)[:, :3]
    X, D = _vertex_data(poses, geom)
    # anchors on the frame: within the 76.2 x 86.3 cm plate footprint, behind the yokes
    bounds = [(-0.70, -0.36), (-0.38, 0.38), (-0.43, 0.43)]
    best = None
    for vertex in ("TTV", "BTV"):
        x0s = [np.array([-0.5, 0.0, z]) for z in (-0.40, 0.0, 0.40)]
        for x0 in x0s:
            def cost(a, vertex=vertex):
                r = tau - _spring_torques(SingleSpring(vertex, tuple(a)), X, D, geom)
                return float(np.mean(r**2))

            res = minimize(cost, x0, bounds=bounds, method="L-BFGS-B")
            if best is None or res.fun < best[0]:
                best = (res.fun, SingleSpring(vertex, tuple(float(v) for v in res.x)))
    spring = best[1]
    residual = tau - _spring_torques(spring, X, D, geom)
    stats = {
        "poses": len(poses),
        "rms_unbalanced_Nm": np.sqrt(np.mean(residual**2, axis=0)),
        "max_abs_unbalanced_Nm": np.max(np.abs(residual), axis=0),
        "rms_gravity_Nm": np.sqrt(np.mean(tau**2, axis=0)),
        "max_abs_gravity_Nm": np.max(np.abs(tau), axis=0),
    }
    return spring, stats
