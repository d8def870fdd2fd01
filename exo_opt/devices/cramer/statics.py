"""CRAMER wrist torque capability: the polytope J^T [-tau_max, tau_max]^4 and its extents.

With four servos driving three wrist angles, tau_wrist = J^T tau_servo (Sect. 3.4.2,
003_8ea54077b29026e5.txt) maps the servo-torque box onto a zonotope in wrist-torque space,
the convex hull of the 16 images of the box corners (scipy.spatial.ConvexHull). From its
facets we read the largest pure torque about each wrist axis (both signs) and the radius
of the largest torque ball about the origin (the torque available in every direction).
"""

from __future__ import annotations

import itertools

import numpy as np

from ...errors import ExoOptError
from ...numerics import ray_exit_distances

CORNERS = np.array(list(itertools.product((-1.0, 1.0), repeat=4)))  # 16 x 4 sign patterns


def polytope_vertices(J: np.ndarray, tau_max: float) -> np.ndarray:
    """The 16 wrist torques (16x3, N m) of the servo-torque box corners tau_max * (+-1, ..., +-1)."""
    return tau_max * CORNERS @ np.asarray(J, dtype=float)


def torque_hull(J: np.ndarray, tau_max: float, singular_values=None) -> "scipy.spatial.ConvexHull":  # noqa: F821
    """Convex hull of the wrist-torque polytope; a rank-deficient J (singular pose) is an error.

    singular_values: J's, `np.linalg.svd(J, compute_uv=False)`, where the caller has them (the box scan): the rank
    is then counted from them as np.linalg.matrix_rank counts it from the same call, not computed again."""
    from scipy.spatial import ConvexHull  # here, not at import: importing the study needs numpy only

    J = np.asarray(J, dtype=float)
    tol = 1e-9 * max(1.0, np.abs(J).max())
    rank = np.linalg.matrix_rank(J, tol=tol) if singular_values is None else int(np.count_nonzero(
        np.asarray(singular_values) > tol))
    if rank < 3:
        raise ExoOptError("CRAMER: the Jacobian is singular at this pose, the torque polytope is flat; "
                          "choose a pose away from the singularity")
    return ConvexHull(polytope_vertices(J, tau_max))


def axis_torque_limits(J: np.ndarray, tau_max: float) -> np.ndarray:
    """Largest pure torque (N m) about each wrist axis, shape (3,), the same for both signs
    (the polytope is symmetric about 0). Along a unit direction e the ray t e leaves the hull
    at t = min over facets with n.e > 0 of -offset / (n.e) (scipy: n.x + offset <= 0 inside).
    """
    return _axis_limits(torque_hull(J, tau_max).equations)


def isotropic_torque(J: np.ndarray, tau_max: float) -> float:
    """Radius (N m) of the largest ball about zero inside the polytope: torque in every direction."""
    return _isotropic(torque_hull(J, tau_max).equations)


def torque_limits(J: np.ndarray, tau_max: float, singular_values=None) -> tuple[np.ndarray, float]:
    """(axis_torque_limits, isotropic_torque) from one convex hull (the box scan needs both at every pose);
    singular_values: as in `torque_hull`."""
    eq = torque_hull(J, tau_max, singular_values).equations
    return _axis_limits(eq), _isotropic(eq)


def _axis_limits(eq: np.ndarray) -> np.ndarray:
    return ray_exit_distances(eq[:, :3], -eq[:, 3], np.eye(3))  # ray_exit_distance along each axis, the same bits


def _isotropic(eq: np.ndarray) -> float:
    return float(np.min(-eq[:, 3]))
