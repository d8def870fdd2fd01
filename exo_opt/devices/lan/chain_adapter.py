"""The one place where the dynamics modules read the lan chain (mechanism.py / adaptive.py) outputs.

mechanism.py returns its states and statics as string-keyed dicts today; a parallel change turns
them into dataclasses. Every dict access of arm_dynamics, reflected_mass, balancer, selection and
dynamics_study goes through the functions below, so switching to attribute access is an edit of
this file only. Units SI (m, rad, N, N·m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import mechanism as lan


def _get(st, key):
    """st[key] for a dict state, st.key for a dataclass state (the only access the dynamics modules make)."""
    return st[key] if isinstance(st, dict) else getattr(st, key)


@dataclass(frozen=True)
class ChainPose:
    """Output angles, motor (slider) displacements and the chain Jacobian at one pose or a grid.

    J = d(theta_p, theta_y)/d(D_p, D_y) (rad/m), shape (..., 2, 2); D are slider travels D - x.
    """

    theta_p: np.ndarray
    theta_y: np.ndarray
    D_p: np.ndarray
    D_y: np.ndarray
    J: np.ndarray


def _pose(design, st) -> ChainPose:
    return ChainPose(np.asarray(_get(st, "theta_p"), float), np.asarray(_get(st, "theta_y"), float),
                     np.asarray(_get(st, "D_p"), float), np.asarray(_get(st, "D_y"), float),
                     np.asarray(lan.jacobian(design, st), float))


def pose_unchecked(design, theta_p, theta_y) -> ChainPose:
    """Inverse chain over arrays of output angles (NaN where not assembled)."""
    return _pose(design, lan.inverse_unchecked(design, theta_p, theta_y))


def jacobian_unchecked(design, theta_p, theta_y) -> np.ndarray:
    """`pose_unchecked(design, theta_p, theta_y).J` (rad/m, (..., 2, 2)) without the rest of the state: the pitch
    chain and its rate once per distinct theta_p (they depend on theta_p alone: a ROM grid of n_p x n_y poses
    needs n_p evaluations), the yaw chain at every pose with axis 5 computed once for the chain and eq. (14).
    Elementwise numpy and the same functions, so the same numbers bit for bit (tests/test_lan_dynamics.py)."""
    from ...linkages import spherical as sp

    theta_p, theta_y = np.broadcast_arrays(np.asarray(theta_p, float), np.asarray(theta_y, float))
    values, inverse = np.unique(theta_p.ravel(), return_inverse=True)
    pc, yc = design.slider_cranks()
    pitch = lan.pitch_chain(design, values, pc)
    dth1 = np.asarray(lan.pitch_rate(design, pc, pitch.theta2p, pitch.theta3p, pitch.theta7))[inverse.reshape(theta_p.shape)]
    u5 = sp._u5(design.five_r, *sp._floats(theta_p, theta_y))
    yaw = lan.yaw_chain(design, theta_p, theta_y, yc, u5=u5)
    return np.asarray(lan.yaw_jacobian(design, yc, dth1, theta_p, theta_y, yaw.theta2, yaw.theta2y, yaw.theta3y, u5=u5), float)


def pose_checked(design, theta_p: float, theta_y: float) -> ChainPose:
    """Inverse chain at one pose; ExoOptError (from mechanism.solve_inverse) where it cannot be reached."""
    return _pose(design, lan.solve_inverse(design, theta_p, theta_y))


def angles_of_displacements(design, D_p, D_y) -> tuple[np.ndarray, np.ndarray]:
    """Forward chain (theta_p, theta_y) of slider travels (m), NaN where not assembled."""
    st = lan.forward_unchecked(design, D_p, D_y)
    return np.asarray(_get(st, "theta_p"), float), np.asarray(_get(st, "theta_y"), float)


def output_statics(design, theta_p, theta_y, F_p, F_y) -> dict[str, np.ndarray]:
    """tau_p, tau_y (eq. (17)), f3, f4 and the generalized forces Q_p, Q_y for motor forces F_p, F_y (N)."""
    s = lan.statics(design, lan.inverse_unchecked(design, theta_p, theta_y), F_p, F_y)
    return {k: np.asarray(_get(s, k), float) for k in ("tau_p", "tau_y", "f3", "f4", "Q_p", "Q_y")}


def adaptive_arm_angles(theta_p: float, theta_y: float, d, r_a: float, r_i: float) -> tuple[float, float]:
    """(theta_ap, theta_ay) of the arm for exoskeleton angles and misalignment d (checked, eqs. (19)-(23))."""
    from . import adaptive

    r = adaptive.forward(theta_p, theta_y, d, r_a, r_i)
    return r.theta_ap, r.theta_ay
