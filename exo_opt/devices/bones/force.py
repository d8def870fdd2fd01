"""BONES force capability: the polytope of shoulder torques spanned by the four Diamond cylinders.

Seed: 003_8ea54077b29026e5.txt, Sect. 4.5.2 and 4.5.4. With each Diamond cylinder force in
[-pull, +push], tau = J_d^T F (4.13, shoulder columns, 3 torques from 4 forces) fills a zonotope
whose 16 vertices are the extreme combinations; its convex hull (scipy ConvexHull) gives the
facets. The maximum pure-elevation torque is where the +theta2 ray leaves the hull; the 22 N m
sphere is contained when every facet plane lies at least 22 N m from the origin; the axis ratio
is shortest/longest principal axis of the vertex cloud (= sigma_min/sigma_max of the generator
matrix, i.e. 1/cond of J_d^T for equal push/pull ranges, the conditioning link the text draws).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from ...numerics import ray_exit_distance, ray_exit_distances
from . import kinematics as kin

ADL_SPHERE_NM = 22.0  # Sect. 4.5.2: maximum torque required in ADLs (Table 4.2)
JOINTS = ("yaw", "pitch", "roll")


@dataclass(frozen=True)
class TorquePolytope:
    """The shoulder-torque polytope at one pose (N m, axes yaw/pitch/roll = theta1..theta3)."""

    theta_rad: np.ndarray  # (4,)
    vertices: np.ndarray  # (16, 3) all extreme combinations
    forces: np.ndarray  # (16, 4) the cylinder forces of each vertex
    hull_vertices: np.ndarray  # indices into vertices
    normals: np.ndarray  # (m, 3) outward unit facet normals
    offsets: np.ndarray  # (m,) facet plane distances from the origin: n . tau <= offset
    simplices: np.ndarray  # (m, 3) vertex indices of each triangular facet (for drawing)

    def ray_length(self, direction) -> float:
        """How far the ray from the origin along `direction` stays inside (N m); 0 if origin outside."""
        return ray_exit_distance(self.normals, self.offsets, direction)

    @property
    def max_elevation_torque_nm(self) -> float:
        """Largest pure pitch (theta2, lifting) torque: the +theta2 ray meets the hull (Fig. 4.16)."""
        return self.ray_length([0.0, 1.0, 0.0])

    @property
    def min_facet_distance_nm(self) -> float:
        """Weakest direction's capability: the nearest facet plane (negative if origin outside)."""
        return float(np.min(self.offsets))

    @property
    def weakest_direction(self) -> np.ndarray:
        return self.normals[int(np.argmin(self.offsets))]

    @property
    def contains_adl_sphere(self) -> bool:
        return self.min_facet_distance_nm >= ADL_SPHERE_NM

    def sphere_caps(self, radius: float = ADL_SPHERE_NM) -> list[dict]:
        """Facets that cut the sphere (the visible caps): outward normal and plane distance."""
        return [
            {"normal": n.tolist(), "distance_Nm": float(b)}
            for n, b in zip(self.normals, self.offsets)
            if b < radius
        ]

    def capped_fraction(self, radius: float = ADL_SPHERE_NM, samples: int = 2000) -> float:
        """Fraction of directions (Fibonacci sphere) in which the capability is below `radius`."""
        r = ray_exit_distances(self.normals, self.offsets, fibonacci_sphere(samples))  # ray_length per direction
        return float(np.mean(r < radius))

    @property
    def axis_lengths_nm(self) -> np.ndarray:
        """Principal semi-axes (descending) of the 16 vertices about their centroid (PCA)."""
        c = self.vertices - self.vertices.mean(axis=0)
        return np.sqrt(np.sort(np.linalg.eigvalsh(c.T @ c / len(c)))[::-1])

    @property
    def axis_ratio(self) -> float:
        """Shortest over longest principal axis (Fig. 4.18); 1 = round."""
        a = self.axis_lengths_nm
        return float(a[-1] / a[0])


def fibonacci_sphere(n: int) -> np.ndarray:
    """n nearly uniform unit vectors."""
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    th = np.pi * (1 + 5**0.5) * k
    return np.column_stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)])


def diamond_jacobian(theta_rad, geom: kin.BonesGeometry, check: bool = True) -> np.ndarray:
    """J_d (4x3): Diamond cylinder rows, shoulder columns of J_c."""
    J = kin.cylinder_jacobian(theta_rad, geom) if check else kin.cylinder_jacobian_unchecked(theta_rad, geom)
    return J[:4, :3]


def torque_polytope(theta_rad, geom: kin.BonesGeometry, check: bool = True) -> TorquePolytope:
    """The 16-vertex torque polytope at a pose (scipy ConvexHull for the facets)."""
    th = np.asarray(theta_rad, dtype=float)
    return _polytope(th, diamond_jacobian(th, geom, check), geom)


def _polytope(th: np.ndarray, Jd: np.ndarray, geom: kin.BonesGeometry) -> TorquePolytope:
    """torque_polytope from the pose's Diamond Jacobian J_d (4x3), already computed."""
    from scipy.spatial import ConvexHull, QhullError

    lo, hi = kin.cylinder_forces_limits(geom)
    F = np.array(list(itertools.product(*zip(lo[:4], hi[:4]))))  # 16 x 4
    V = F @ Jd  # tau^T = F^T J_d
    try:
        hull = ConvexHull(V)
    except QhullError as exc:
        raise ExoOptError(
            f"the torque polytope at theta = {np.round(np.degrees(th), 1).tolist()} deg is flat "
            "(the Diamond Jacobian is singular there); choose another pose or geometry"
        ) from exc
    normals = hull.equations[:, :3]
    offsets = -hull.equations[:, 3]  # n . x + d <= 0  ->  n . x <= -d
    return TorquePolytope(th, V, F, hull.vertices, normals, offsets, hull.simplices)


def max_elevation_torque_lp(theta_rad, geom: kin.BonesGeometry, check: bool = True) -> float:
    """Max pure-pitch torque by linear programming (scipy linprog): the independent check of the hull."""
    from scipy.optimize import linprog

    Jd = diamond_jacobian(theta_rad, geom, check)
    lo, hi = kin.cylinder_forces_limits(geom)
    # variables [F1..F4, t]; maximise t s.t. J_d^T F = (0, t, 0)
    A_eq = np.hstack([Jd.T, -np.array([[0.0], [1.0], [0.0]])])
    res = linprog(
        c=[0, 0, 0, 0, -1.0], A_eq=A_eq, b_eq=np.zeros(3),
        bounds=[*zip(lo[:4], hi[:4]), (None, None)], method="highs",
    )
    if not res.success:
        raise ExoOptError(f"linprog failed for the elevation torque: {res.message}")
    return float(res.x[-1])


def torque_capability(theta_rad, geom: kin.BonesGeometry) -> dict[str, dict[str, float]]:
    """Pure-axis torque capability (N m) of each joint at one pose, both directions.

    Shoulder joints: the polytope ray along +/- each axis (the other two shoulder torques zero).
    Elbow: push/pull force of the elbow cylinder times |dq5/dtheta4| (decoupled).
    """
    th = np.asarray(theta_rad, dtype=float)
    J = kin.cylinder_jacobian(th, geom)  # checked pose; one Jacobian for the polytope (J_d) and the elbow
    poly = _polytope(th, J[:4, :3], geom)
    out = {}
    for i, name in enumerate(JOINTS):
        e = np.zeros(3)
        e[i] = 1.0
        out[name] = {"positive": poly.ray_length(e), "negative": poly.ray_length(-e)}
    out["elbow"] = elbow_capability(J[4, 3], geom)
    return out


def elbow_capability(dq5_dtheta4: float, geom: kin.BonesGeometry) -> dict[str, float]:
    """The elbow's pure torque capability (N m, both directions) from its cylinder's lever dq5/dtheta4 (m/rad)."""
    arm = abs(dq5_dtheta4)
    cyl = geom.elbow_cylinder
    sgn = np.sign(dq5_dtheta4)
    # +theta4 torque needs F along sign(J): push if J>0
    return {
        "positive": arm * (cyl.push_n if sgn > 0 else cyl.pull_n),
        "negative": arm * (cyl.pull_n if sgn > 0 else cyl.push_n),
    }
