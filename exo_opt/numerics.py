"""Numerical helpers shared by the linkage and dynamics code (finite differences, root polish)."""

from __future__ import annotations

from typing import Callable

import numpy as np


def finite_difference_jacobian(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian df/dx (m x n) of a vector function; the test oracle for Jacobians."""
    x = np.asarray(x, dtype=float)
    f0 = np.atleast_1d(np.asarray(f(x), dtype=float))
    J = np.zeros((f0.size, x.size))
    for j in range(x.size):
        dx = np.zeros_like(x)
        dx[j] = h
        J[:, j] = (np.atleast_1d(f(x + dx)) - np.atleast_1d(f(x - dx))) / (2 * h)
    return J


def wrap_angle(a):
    """Angle(s) wrapped to (-pi, pi]."""
    return -((-np.asarray(a) + np.pi) % (2 * np.pi) - np.pi)


def ray_exit_distance(normals: np.ndarray, offsets: np.ndarray, direction) -> float:
    """How far the ray from the origin along `direction` stays inside {x: n·x <= b}; 0 if the origin is outside."""
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    if np.any(offsets < 0):
        return 0.0
    nu = normals @ u
    pos = nu > 1e-12
    return float(np.min(offsets[pos] / nu[pos]))


def ray_exit_distances(normals: np.ndarray, offsets: np.ndarray, directions) -> np.ndarray:
    """`ray_exit_distance` along each row of `directions` (K, 3) at once, the same numbers bit for bit: each
    direction normalised and projected on the normals as there (one `normals @ u` per direction; a single
    (K, 3) @ (3, m) product would sum in another order), the quotients and their minimum over the facets vectorised.
    A direction that meets no facet (an unbounded set) gives inf here, where ray_exit_distance raises."""
    U = np.asarray(directions, dtype=float)
    if np.any(offsets < 0):
        return np.zeros(len(U))
    nu = np.array([normals @ (u / np.linalg.norm(u)) for u in U]).reshape(len(U), len(offsets))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(nu > 1e-12, offsets / nu, np.inf).min(axis=1, initial=np.inf)


def _is_autodiff(a) -> bool:
    return not isinstance(a, (float, int, np.floating, np.integer))


def rot_x(a) -> np.ndarray:
    """Elementary rotation about x by a (rad); float or Drake AutoDiffXd scalars."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=object if _is_autodiff(a) else float)


def rot_y(a) -> np.ndarray:
    """Elementary rotation about y by a (rad); float or Drake AutoDiffXd scalars."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=object if _is_autodiff(a) else float)


def rot_z(a) -> np.ndarray:
    """Elementary rotation about z by a (rad); float or Drake AutoDiffXd scalars."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=object if _is_autodiff(a) else float)


def slsqp_jacobian(fun: Callable[[np.ndarray], np.ndarray], fun_rows: Callable[[np.ndarray], np.ndarray],
                   bounds) -> Callable[[np.ndarray], np.ndarray]:
    """A constraint `jac` for scipy's SLSQP that returns the forward-difference Jacobian SLSQP computes
    itself when given none (step sqrt(machine eps), flipped or shortened at the bounds), evaluating the
    n perturbed points in one call `fun_rows(X)` (k x n -> k x m) instead of n calls of `fun`.

    Same numbers: scipy's own `approx_derivative` builds the steps and the quotients; only the map over
    the perturbed points is batched, so the Jacobian is bit-identical whenever fun_rows(X)[i] equals
    fun(X[i]) bit for bit (elementwise numpy code does: tests/test_study_numbers.py checks it). Old scipy
    without the `workers` argument of approx_derivative: scipy's per-column loop, the same numbers.
    bounds: SLSQP's (lo, hi) pairs, None for no bound.
    """
    import inspect

    from scipy.optimize._numdiff import approx_derivative

    batched = "workers" in inspect.signature(approx_derivative).parameters
    lb = np.array([-np.inf if b[0] is None else float(b[0]) for b in bounds])
    ub = np.array([np.inf if b[1] is None else float(b[1]) for b in bounds])
    step = float(np.sqrt(np.finfo(float).eps))  # scipy.optimize._optimize._epsilon, SLSQP's default eps

    def rows_map(_fun, points):
        return list(fun_rows(np.array(list(points))))

    def jac(x):
        x = np.asarray(x, float)
        if np.any((x < lb) | (x > ub)):  # as SLSQP's _check_clip_x
            x = np.clip(x, lb, ub)
        more = {"workers": rows_map} if batched else {}  # scipy < 1.16 has no workers: its own loop
        return approx_derivative(fun, x, method="2-point", abs_step=step, bounds=(lb, ub), **more)

    return jac


def ceil_text(x: float, digits: int = 4) -> str:
    """x printed to `digits` significant digits, rounded UP (toward +inf), so an advised minimum passes when fed back.

    E.g. ceil_text(6.28318) = '6.284' (where '%.4g' gives 6.283, just short of the need).
    """
    import math

    text = f"{x:.{digits}g}"
    if not math.isfinite(x) or float(text) >= x:
        return text
    step = 10.0 ** (math.floor(math.log10(abs(x))) - digits + 1)  # one unit in the last printed digit
    n = math.ceil(x / step)
    while float(text := f"{n * step:.{digits}g}") < x:  # the product's round-off can land one unit short
        n += 1
    return text


def distinct_digits(value: float, limit: float, digits: int = 4, most: int = 12) -> int:
    """The fewest significant digits (at least `digits`) at which value and limit print differently."""
    for d in range(digits, most + 1):
        if f"{value:.{d}g}" != f"{limit:.{d}g}":
            return d
    return most


def distinct_text(value: float, limit: float, digits: int = 4, most: int = 12) -> str:
    """value to `digits` significant digits, more where needed so it prints differently from `limit`.

    A need just above a limit ('needs 1.0003 rad/s²' against a limit of 1) must not print as the limit.
    """
    for d in range(digits, most + 1):
        text = f"{value:.{d}g}"
        if text != f"{limit:.{d}g}":
            return text
    return f"{value:.{most}g}"
