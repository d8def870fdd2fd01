"""Gravity balancer of the lan shoulder: the parallelogram + preloaded coil spring of Sect. 2.3 (Fig. 4).

Seed: 004_0ab840ec528ecf37.txt, Sect. 2.3 (details in its [22], not available). The parallelogram's proximal
short link is part of Link 1 (it stays vertical: Link 1 turns about the vertical pitch axis z1), its top long
link is rigid with Link 3 (parallel to the arm). A spring from a point A on the proximal short link, a above
the bottom pivot, to a point B on the bottom long link, b from the same pivot, has length
s^2 = a^2 + b^2 - 2 a b sin(theta_y) (the parallelogram translates the bottom link, which leaves s unchanged,
so A and B are taken at O_1 on Link 1 and on the arm). A zero-free-length spring stores V = 1/2 k s^2 and
exerts -k a b cos(theta_y) about the yaw axis; gravity needs +m g r cos(theta_y): the balance is exact for
every theta_y when k a b = m g r. The coil spring emulates zero free length through the cable and pulley,
preloaded so that its extension equals s; a preload error eps (extension = s + eps) leaves a residual.

Potential and generalized forces come from exo_opt.springs.zfl on the Drake arm plant (arm_dynamics),
gravity from Drake; the preload error scales the zero-free-length force by (1 + eps/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from .arm_dynamics import G, ArmParams, Forearm, arm_plant

PAPER_STIFFNESS_N_PER_M = 1880.0  # Sect. 2.3: measured 1.88 N/mm

# Winter (2009), Table 4.1 (reference [1] of 001_ab6dbec3f0a6a0d3.txt): CoM / segment length from the proximal end
WINTER_COM_FRACTION = {"upper_arm": 0.436, "forearm": 0.430, "hand": 0.506}


@dataclass(frozen=True)
class Balancer:
    """Spring rate k (N/m), attachments a (on the vertical short link), b (on the arm-parallel link) (m)."""

    stiffness_N_per_m: float
    a_m: float
    b_m: float
    preload_error_m: float = 0.0  # spring extension minus the attachment distance s (0: exact zero free length)

    @property
    def moment_N_m(self) -> float:
        """k a b: the gravity moment m g r it balances."""
        return self.stiffness_N_per_m * self.a_m * self.b_m

    def length(self, theta_y) -> np.ndarray:
        """Attachment distance s (m) at yaw theta_y (rad)."""
        ty = np.asarray(theta_y, float)
        return np.sqrt(self.a_m**2 + self.b_m**2 - 2 * self.a_m * self.b_m * np.sin(ty))

    def force(self, theta_y) -> np.ndarray:
        """Spring force k (s + eps) (N)."""
        return self.stiffness_N_per_m * (self.length(theta_y) + self.preload_error_m)

    @property
    def preload_N(self) -> float:
        """Spring force at the neutral pose theta_y = 0, k (sqrt(a^2 + b^2) + eps): the preload to set."""
        return float(self.force(0.0))

    def springs(self):
        """The spring in exo_opt.springs.zfl form: (k, body A, p_A, body B, p_B); z1 points down (arm_dynamics)."""
        return [(self.stiffness_N_per_m, "link1", np.array([0.0, 0.0, -self.a_m]), "upper_arm", np.array([self.b_m, 0.0, 0.0]))]


def _positive(name, x, hi=None) -> float:
    from ...quantities import Quantity

    return Quantity(name, lo=0.0, lo_open=True, hi=hi).check(x, name)


def design_balancer(moment_N_m: float, stiffness_N_per_m: float = PAPER_STIFFNESS_N_PER_M, a_over_b: float = 1.0,
                    preload_error_m: float = 0.0) -> Balancer:
    """Attachments that balance a gravity moment m g r (N·m) with spring rate k: a b = m g r / k, a / b given."""
    M = _positive("gravity moment m g r (N·m)", moment_N_m, 1e3)
    k = _positive("balancer spring rate (N/m)", stiffness_N_per_m, 1e7)
    ratio = _positive("attachment ratio a/b", a_over_b, 1e3)
    eps = float(preload_error_m)
    if not math.isfinite(eps):
        raise ExoOptError(f"preload error {eps} m is not finite")
    ab = M / k
    b = math.sqrt(ab / ratio)
    return Balancer(k, ratio * b, b, eps)


def forearm_for(arm: ArmParams) -> Forearm:
    """Forearm + hand of the person whose upper arm is `arm`, by Winter's fractions (WINTER_* above and in
    exo_opt.anthropometry): body mass m_u / 0.028, height from the upper-arm length r / 0.436 / 0.186."""
    from ...anthropometry import WINTER_LENGTH_FRACTION as L, WINTER_MASS_FRACTION as W

    body = arm.mass_kg / W["upper_arm"]
    upper = arm.com_m / WINTER_COM_FRACTION["upper_arm"]
    height = upper / L["upper_arm"]
    lf, lh = L["forearm"] * height, L["hand"] * height
    mf, mh = W["forearm"] * body, W["hand"] * body
    com = (mf * WINTER_COM_FRACTION["forearm"] * lf + mh * (lf + WINTER_COM_FRACTION["hand"] * lh)) / (mf + mh)
    return Forearm(mf + mh, com, upper)


def gravity_moment(arm: ArmParams, forearm: Forearm | None = None, elbow_rad: float = 0.0) -> float:
    """m g r of the arm (and forearm at elbow angle, whose in-line part only) about the yaw axis (N·m)."""
    M = arm.gravity_moment
    if forearm is not None:
        M += forearm.mass_kg * G * (forearm.upper_arm_m + forearm.com_m * math.cos(elbow_rad))
    return M


def residual_torque(arm: ArmParams, balancer: Balancer | None, theta_y, theta_p: float = 0.0,
                    forearm: Forearm | None = None, elbow_rad: float = 0.0) -> np.ndarray:
    """Static yaw torque (N·m) the yaw motor must supply: Drake gravity + the balancer spring (zfl engine).

    theta_y: array (rad); positive: the motor must push the arm up. balancer None: no spring.
    """
    from ...dynamics import gravity_torques
    from ...springs.zfl import spring_generalized_gradient, spring_potential

    ty = np.atleast_1d(np.asarray(theta_y, float))
    if not np.all(np.isfinite(ty)) or not math.isfinite(theta_p) or not math.isfinite(elbow_rad):
        raise ExoOptError("balancer residual: give finite angles")
    ap = arm_plant(arm, True, forearm)
    q = np.zeros((len(ty), ap.plant.num_positions()))
    q[:, 0], q[:, 1] = theta_p, ty
    if forearm is not None:
        q[:, 2] = elbow_rad
    tau = gravity_torques(ap.plant, ap.context, q)[:, 1]
    if balancer is not None:
        grad = spring_generalized_gradient(ap.plant, ap.context, q, balancer.springs())[:, 1]
        if balancer.preload_error_m:
            s = np.sqrt(2.0 * spring_potential(ap.plant, ap.context, q, balancer.springs()) / balancer.stiffness_N_per_m)
            grad = grad * (1.0 + balancer.preload_error_m / s)  # k (s + eps) ds/dq
        tau = tau + grad
    return tau
