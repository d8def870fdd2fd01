"""The lan 2-DOF parallel shoulder exoskeleton: Table 2 design, both kinematic directions, statics.

Seed: 004_0ab840ec528ecf37.txt (Hsieh, Chen, Chien, Lan). Chains (Fig. 2, Fig. 7):
pitch  D_p -> slider-crank (1),(3) -> theta2p -> theta7 (5) -> 4R (6)-(7) -> theta1 -> theta_p (11)
yaw    D_y -> slider-crank (2),(4) -> theta2y -> theta2 (5);  (theta1, theta2) -> 5R -> theta_y (12)-(13)
The linkage maths lives in exo_opt/linkages/{slider_crank,spherical}.py; this module fixes the
dimensions, branches and conventions, and wires the chain. SI inside; D is relative to the
theta_p = theta_y = 0 pose (r4p, r4y are re-derived so that D = 0 there).

Assumptions and deviations (each is tested in tests/test_lan*.py):
1. Coupler branch: eqs. (3)-(4) print theta3 = asin(...), i.e. cos(theta3) >= 0. That branch
   gives D_p(0) = 79.5 mm instead of 0 and cannot reproduce Table 2; the other branch
   (theta3 = pi - asin(...)) gives D_p = -23.67 .. 39.30 mm for theta_p = -20 .. 75 deg
   (Table 2: -23.67 .. 39.33) and the printed r4p = 34.48 mm to 0.002 mm. Used for both chains.
2. 4R geometry: the ground arc and Link 1's arc are 90 deg (z7, z9 normal to z1), so eq. (7)'s
   third side is c = 3pi/2 - theta1. Working mode theta7 in (0, 180 deg); this puts Type 4
   (theta7 = 0) at theta_p = -30.0 deg and Type 5 (theta7 = 180) at 88.9 deg, as the paper says.
3. 5R axes (the paper omits z, citing [22]): u2 = -x1, u3 = Rz(theta_p) y1, Link 3's arc
   direction is the arm direction turned back by psi about u3 (the reading in which "a nonzero
   psi avoids interference of Link 3 with the upper arm"), theta2 measured about u2 from -y1.
   The arm direction Rz(theta_p) Ry(theta_y) x1 is the one eq. (23) implies. With these, eq. (13)
   holds with z = z1 . u5, the printed arccos must be reflected (theta3 in (180, 360) deg over
   the ROM), Type 2 appears for theta_p < -35 deg and Table 2's D_y range is reproduced
   (-24.57 .. 40.82 mm on a 96 x 111 grid, as printed) - as the extremes over the whole ROM box,
   not at theta_p = 0 (there: -15.4 .. 32.5 mm). The antipodal set (all axes negated) is the same mechanism.
4. 5R modes: working mode (inverse) theta4 < 0, assembly mode (forward) theta5 < 0 at the
   neutral pose; on the other inverse root (theta2 = 237.5 deg at neutral, vs 79.4) the Table 2
   yaw slider-crank cannot even be assembled.
   A pose on the other mode is reported as across Type 1/2/3, never returned silently.
5. Statics, eq. (17): tau_p is the torque about the arm-fixed pitch axis n = a x u3 (so
   tau_p = Q_p / cos(theta_y) with Q_p the generalized force conjugate to theta_p, which explains
   the 1/C_y entry); tau_y = Q_y. Virtual work then gives f3 = -f1 / (f2 C_y) and f4 = 1 / f2,
   which the paper leaves unprinted. Fig. 8's tau_p/tau_7 is taken at tau_2 = 0.
6. Motors: size 14 = 220 N, 63 mm (Sect. 2.2); size 23 = 890 N, stroke not stated -> 63 mm
   assumed. Table 2's D_y range needs 65.39 mm, more than 63 mm: the printed design does not
   fit its own motor stroke in yaw (reported, not hidden).
7. Output torque capability: pitch = |tau_p| with F_p = F_max, F_y = 0 (then tau_y = 0); yaw =
   |tau_y| with F_y = F_max (the pitch motor holds pitch; its force is reported). ROM averages are
   integral means over the theta_p x theta_y box (`rom_mean`, trapezoid rule; the paper does not
   say how it averages). A plain mean of grid values over-weights the box edges (39 x 45 grid:
   pitch 45.6 instead of the converged 44.0 N·m).
8. Output angles: |theta_y| < 90 deg. At theta_y = +-90 deg the arm lies on the pitch axis z1, eq. (17)'s
   1/C_y diverges and theta_p is undefined; the checked entry points refuse such poses.
9. Singularity distance: exact in theta_p for Types 4/5; for the others |g| / |grad g| of the
   signed joint margin g (first order, can misjudge far from the curve); "singular" below 1 deg
   or when the pose lies across a curve.
10. Synthesis (synthesis.py): the paper's objective is in its reference [23], which we do not
   have. Ours: J = min over the ROM of Q_p + min over the ROM of tau_y at F = 890 N and a 63 mm
   stroke, with the stroke, working modes, a 5 deg joint-angle margin to Types 1-3 and the
   slider-crank limits, and Types 4/5 at least 5 deg outside the pitch ROM as constraints.
11. Passive-joint ranges of the adaptive mechanism (adaptive.py): Fig. 11's humeral-head curves
   are not printed as numbers, so the study takes the envelope over every misalignment of the
   Table 3 box (3 levels per axis, corners included) instead of the seed's measured paths.
12. Statics here are quasi-static with the spring deflections x_p, x_y given; the arm dynamics,
   the series elastic actuators and eqs. (26)-(34) are in the dynamics modules (arm_dynamics.py,
   reflected_mass.py, sea.py, balancer.py), whose own assumptions are listed in sea.py and in
   the report's dynamics section.
13. Query limits (`exo-opt linkage lan`, the `lan` sweep task): the SEA deflections stay within the
   potentiometer's reading, |x| <= 6.35 mm (half the Bourns 3048L-5's 12.70 mm travel, centred); the
   motor displacements within the travel Table 2 prints for the ROM (D_p -23.67..39.33, D_y
   -24.57..40.82 mm: the stroke window, refused like a pose outside the ROM); and the statics only
   where the transmission is bounded: the largest output torque per newton of motor force, the
   spectral norm of d(tau_p, tau_y)/d(F_p, F_y), is at most MAX_MOMENT_ARM_M = 0.62 m, twice the
   ROM's largest lever ROM_MAX_MOMENT_ARM_M = 0.31 m (at theta_p = -20, theta_y = 70 deg; the longest
   link is 67 mm). A lever above twice anything the ROM asks for is no lever of the mechanism but the
   divergence next to a singularity (tests/test_hostile_cli.py: every reachable pose beyond it lies
   within 6 deg of one, e.g. theta_p = 75, theta_y = 87 deg: 0.85 m, 3 deg from Type 8): such a pose
   is refused with the nearest singularity's type and distance, so "singular: no" never comes with a
   torque beyond 0.62 m x |F|. (The earlier 1 m bound let 0.85 m, 3 deg from theta_y = 90, through.)
   Type 8 is the output-angle singularity of assumption 8 (theta_y = +-90 deg), at the exact
   distance 90 - |theta_y| deg.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ...errors import ExoOptError, InputError
from ...linkages import slider_crank as sc
from ...linkages import spherical as sp
from ...numerics import wrap_angle

SEED = "004_0ab840ec528ecf37.txt"
DEG = np.pi / 180.0
MM = 1e-3

ROM_THETA_P_DEG = (-20.0, 75.0)  # Sect. 2.1
ROM_THETA_Y_DEG = (-40.0, 70.0)
TABLE2_D_P_MM = (-23.67, 39.33)  # Table 2
TABLE2_D_Y_MM = (-24.57, 40.82)
TABLE2_R4P_MM = 34.48
TABLE2_R4Y_MM = 44.27

# inverse 5R working mode (sign of theta4) and forward assembly mode (sign of theta5): assumption 4
INVERSE_BRANCH = -1
FORWARD_MODE = -1
SINGULAR_TOL_DEG = 1.0  # a pose closer than this (output-space estimate) is flagged singular
THETA_Y_LIMIT_DEG = 90.0  # |theta_y| must stay below this: assumption 8

# Limits of a query's inputs and outputs (assumption 13)
POT_TRAVEL_M = 12.70e-3  # Bourns 3048 datasheet, range code 5 (0.5 in), the paper's 3048L-5-502 (Sect. 2.2)
SEA_TRAVEL_M = 0.5 * POT_TRAVEL_M  # |x_p|, |x_y|: the spring deflection the centred potentiometer reads
MAX_DISPLACEMENT_MM = 1000.0  # |D| a user may give: far beyond the slider-cranks' reach (which refuses sooner)
MAX_MOTOR_FORCE_N = 10_000.0  # |F|: over ten times the strongest motor the seed names (Haydon size 23, 890 N)
STROKE_WINDOW_MM = {"p": TABLE2_D_P_MM, "y": TABLE2_D_Y_MM}  # the motor travel Table 2 prints for the ROM
TABLE2_HALF_UNIT_MM = 0.005  # Table 2 prints the travel to 0.01 mm: a value that rounds to its ends is inside
ROM_MAX_MOMENT_ARM_M = 0.31  # the largest |d tau / d F| (m) over the ROM box (measured: tests/test_hostile_cli.py)
MAX_MOMENT_ARM_M = 2.0 * ROM_MAX_MOMENT_ARM_M  # |d tau / d F| (m) beyond which a pose's statics are refused as singular


@dataclass(frozen=True)
class Motor:
    name: str
    force_n: float
    stroke_m: float


HAYDON_14 = Motor("Haydon size 14", 220.0, 63 * MM)  # Sect. 2.2
HAYDON_23 = Motor("Haydon size 23", 890.0, 63 * MM)  # Sect. 2.2 force; stroke assumed (assumption 6)
PAPER_AVG_TORQUE_890N = {"pitch_Nm": 44.0, "yaw_Nm": 24.0}  # Sect. 2.2, Table 1


@dataclass(frozen=True)
class LanDesign:
    """Design parameters (SI: m, rad); r4p, r4y are derived from the neutral pose."""

    r1p: float
    r2p: float
    r3p: float
    alpha: float
    r1y: float
    r2y: float
    r3y: float
    beta: float
    alpha24: float
    alpha35: float
    alpha45: float
    psi: float
    alpha78: float
    alpha89: float

    @property
    def four_r(self) -> sp.Spherical4R:
        return sp.Spherical4R(self.alpha78, self.alpha89)

    @property
    def five_r(self) -> sp.Spherical5R:
        return sp.Spherical5R(self.alpha24, self.alpha35, self.alpha45, self.psi)

    def pitch_slider_crank(self) -> sc.SliderCrank:
        """Pitch slider-crank with r4 set so that D_p = 0 at theta_p = 0."""
        th7 = sp.theta7_of_theta1(self.four_r, np.pi)
        return _neutral_slider_crank(self.r1p, self.r2p, self.r3p, _float(th7 - self.alpha + 1.5 * np.pi))

    def yaw_slider_crank(self) -> sc.SliderCrank:
        """Yaw slider-crank with r4 set so that D_y = 0 at theta_p = theta_y = 0."""
        th2 = sp.theta2_of_outputs(self.five_r, 0.0, 0.0, INVERSE_BRANCH)
        return _neutral_slider_crank(self.r1y, self.r2y, self.r3y, _float(th2 - self.beta + 0.5 * np.pi))

    def slider_cranks(self) -> tuple[sc.SliderCrank, sc.SliderCrank]:
        return self.pitch_slider_crank(), self.yaw_slider_crank()

    def as_table(self) -> dict[str, float]:
        """Table 2 style values (mm, deg), r4 derived."""
        p, y = self.slider_cranks()
        return {
            "r1p_mm": self.r1p / MM, "r2p_mm": self.r2p / MM, "r3p_mm": self.r3p / MM, "r4p_mm": p.r4 / MM,
            "alpha_deg": self.alpha / DEG,
            "r1y_mm": self.r1y / MM, "r2y_mm": self.r2y / MM, "r3y_mm": self.r3y / MM, "r4y_mm": y.r4 / MM,
            "beta_deg": self.beta / DEG,
            "alpha24_deg": self.alpha24 / DEG, "alpha35_deg": self.alpha35 / DEG,
            "alpha45_deg": self.alpha45 / DEG, "psi_deg": self.psi / DEG,
            "alpha78_deg": self.alpha78 / DEG, "alpha89_deg": self.alpha89 / DEG,
        }  # fmt: skip


def _float(x):
    """x as a float when it is one number; arrays (a batch of designs, see synthesis.py) stay arrays."""
    return float(x) if np.ndim(x) == 0 else x


def _neutral_slider_crank(r1, r2, r3, theta2_neutral) -> sc.SliderCrank:
    """Slider-crank on the cos(theta3) < 0 branch (assumption 1), D = 0 and its transmission sign at neutral.

    Dimensions may be arrays (a batch of designs): r4 and the transmission sign are then arrays too.
    """
    r4 = sc.neutral_r4(r1, r2, r3, theta2_neutral)
    th3 = sc.coupler_angle(sc.SliderCrank(r1, r2, r3, r4), theta2_neutral)
    sign = np.sign(np.sin(theta2_neutral - th3))
    if np.ndim(sign) == 0:
        tsign = int(sign) if np.isfinite(sign) and sign != 0 else -1  # NaN: not assembled, flagged downstream
    else:
        tsign = np.where(np.isfinite(sign) & (sign != 0), sign, -1.0)
    return sc.SliderCrank(r1, r2, r3, r4, -1, tsign)


def table2_design() -> LanDesign:
    """Table 2 of the seed (mm, deg converted to SI)."""
    return LanDesign(
        r1p=65.05 * MM, r2p=66.74 * MM, r3p=39.76 * MM, alpha=230.69 * DEG,
        r1y=41.97 * MM, r2y=36.49 * MM, r3y=57.05 * MM, beta=59.70 * DEG,
        alpha24=84.82 * DEG, alpha35=44.93 * DEG, alpha45=85.11 * DEG, psi=23.36 * DEG,
        alpha78=59.43 * DEG, alpha89=60.57 * DEG,
    )  # fmt: skip


# ------------------------------------------------------------------------------ kinematics


@dataclass(frozen=True)
class PitchChain:
    """Pitch chain at theta_p (rad; arrays broadcast with theta_p): eqs. (1), (3), (5)-(7), (11)."""

    theta1: np.ndarray
    theta7: np.ndarray
    theta2p: np.ndarray
    theta3p: np.ndarray
    s_p: np.ndarray  # slider position D_p - x_p (m)


@dataclass(frozen=True)
class YawChain:
    """Yaw chain at (theta_p, theta_y) (rad): eqs. (2), (4), (5), (12)-(13)."""

    theta2: np.ndarray
    theta2y: np.ndarray
    theta3y: np.ndarray
    s_y: np.ndarray  # slider position D_y - x_y (m)


@dataclass(frozen=True)
class LanState:
    """Every angle (rad) and displacement (m) of the mechanism at one pose (or a grid of poses).

    NaN where the mechanism is not assembled. D_p, D_y are the motor displacements from the
    neutral pose, x_p, x_y the SEA spring deflections; on_branch_p / on_branch_y (forward
    solutions only, else None) say whether the slider-crank stayed on the coupler branch of
    assumption 1.
    """

    theta_p: np.ndarray
    theta_y: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    theta4: np.ndarray
    theta5: np.ndarray
    theta7: np.ndarray
    theta8: np.ndarray
    theta2p: np.ndarray
    theta3p: np.ndarray
    theta2y: np.ndarray
    theta3y: np.ndarray
    D_p: np.ndarray
    D_y: np.ndarray
    x_p: float = 0.0
    x_y: float = 0.0
    on_branch_p: np.ndarray | None = None
    on_branch_y: np.ndarray | None = None

    def scalar(self) -> "LanState":
        """The same state with 0-d arrays as floats (one pose)."""
        return replace(self, **{f.name: _scalar(getattr(self, f.name)) for f in fields(self)})


def _scalar(v):
    return float(v) if np.ndim(v) == 0 and v is not None and not isinstance(v, (bool, np.bool_)) else v


def _state(design: LanDesign, theta_p, theta_y, pitch: PitchChain, yaw: YawChain, D_p, D_y, x_p, x_y,
           on_branch_p=None, on_branch_y=None) -> LanState:
    """The full state: the chains plus the 5R joint angles theta3..theta5 and the 4R's theta8."""
    m5 = design.five_r
    theta4, theta5 = sp.joint_angles(m5, theta_p, theta_y, yaw.theta2)
    return LanState(theta_p=theta_p, theta_y=theta_y, theta1=pitch.theta1, theta2=yaw.theta2,
                    theta3=sp.theta3_of_theta_y(m5, theta_y), theta4=theta4, theta5=theta5, theta7=pitch.theta7,
                    theta8=sp.theta8(design.four_r, pitch.theta7), theta2p=pitch.theta2p, theta3p=pitch.theta3p,
                    theta2y=yaw.theta2y, theta3y=yaw.theta3y, D_p=D_p, D_y=D_y, x_p=x_p, x_y=x_y,
                    on_branch_p=on_branch_p, on_branch_y=on_branch_y)


def pitch_chain(design: LanDesign, theta_p, pc: sc.SliderCrank | None = None) -> PitchChain:
    """Pitch chain for theta_p (rad): theta1, theta7, theta2p, theta3p, D_p - x_p (m)."""
    pc = pc or design.pitch_slider_crank()
    theta1 = np.asarray(theta_p, float) + np.pi  # eq. (11)
    theta7 = sp.theta7_of_theta1(design.four_r, theta1)
    theta2p = theta7 - design.alpha + 1.5 * np.pi  # eq. (5)
    s_p, theta3p = sc.slider_of_crank(pc, theta2p)
    return PitchChain(theta1, theta7, theta2p, theta3p, s_p)


def yaw_chain(design: LanDesign, theta_p, theta_y, yc: sc.SliderCrank | None = None, u5=None) -> YawChain:
    """Yaw chain for (theta_p, theta_y) (rad): theta2, theta2y, theta3y, D_y - x_y (m).
    u5: axis 5 at (theta_p, theta_y) if the caller has it (spherical.theta2_of_outputs)."""
    yc = yc or design.yaw_slider_crank()
    theta2 = wrap_angle(sp.theta2_of_outputs(design.five_r, theta_p, theta_y, INVERSE_BRANCH, u5=u5))
    theta2y = wrap_angle(theta2 - design.beta + 0.5 * np.pi)  # eq. (5)
    s_y, theta3y = sc.slider_of_crank(yc, theta2y)
    return YawChain(theta2, theta2y, theta3y, s_y)


def inverse_unchecked(design: LanDesign, theta_p, theta_y, x_p=0.0, x_y=0.0) -> LanState:
    """(theta_p, theta_y) rad -> full state incl. D_p, D_y (m); NaN where not assembled."""
    theta_p, theta_y = np.broadcast_arrays(np.asarray(theta_p, float), np.asarray(theta_y, float))
    pitch = pitch_chain(design, theta_p)
    yaw = yaw_chain(design, theta_p, theta_y)
    return _state(design, theta_p, theta_y, pitch, yaw, pitch.s_p + x_p, yaw.s_y + x_y, x_p, x_y)


def forward_unchecked(design: LanDesign, D_p, D_y, x_p=0.0, x_y=0.0) -> LanState:
    """(D_p, D_y) m -> full state incl. theta_p, theta_y (rad); NaN where not assembled."""
    D_p, D_y = np.broadcast_arrays(np.asarray(D_p, float), np.asarray(D_y, float))
    pc, yc = design.slider_cranks()
    theta2p, theta3p, ok_p = sc.crank_of_slider(pc, D_p - x_p)
    theta7 = wrap_angle(theta2p + design.alpha - 1.5 * np.pi)  # eq. (5)
    theta7 = np.where(np.sin(theta7) > 0, theta7, np.nan)  # 4R working mode (0, pi)
    theta1 = sp.theta1_of_theta7(design.four_r, theta7)
    theta_p = theta1 - np.pi  # eq. (11)
    theta2y, theta3y, ok_y = sc.crank_of_slider(yc, D_y - x_y)
    theta2 = wrap_angle(theta2y + design.beta - 0.5 * np.pi)  # eq. (5)
    theta_y = wrap_angle(sp.theta_y_of_inputs(design.five_r, theta_p, theta2, FORWARD_MODE))
    pitch = PitchChain(theta1, theta7, theta2p, theta3p, D_p - x_p)
    yaw = YawChain(theta2, theta2y, theta3y, D_y - x_y)
    return _state(design, theta_p, theta_y, pitch, yaw, D_p, D_y, x_p, x_y, ok_p, ok_y)


def jacobian(design: LanDesign, st: LanState) -> np.ndarray:
    """d(theta_p, theta_y)/d(D_p, D_y) (rad/m), shape (..., 2, 2), analytic chain (8)-(10), (14)."""
    pc, yc = design.slider_cranks()
    dth1 = pitch_rate(design, pc, st.theta2p, st.theta3p, st.theta7)
    return yaw_jacobian(design, yc, dth1, st.theta_p, st.theta_y, st.theta2, st.theta2y, st.theta3y)


def pitch_rate(design: LanDesign, pc: sc.SliderCrank, theta2p, theta3p, theta7):
    """d theta_p / d D_p (rad/m) of the pitch chain's angles, eqs. (8), (10): jacobian's J[..., 0, 0]."""
    dth7 = sc.crank_rate(pc, theta2p, theta3p)  # eq. (8): theta7_dot = theta2p_dot
    return sp.rate_4r(design.four_r, theta7) * dth7  # eq. (10)


def yaw_jacobian(design: LanDesign, yc: sc.SliderCrank, dth1, theta_p, theta_y, theta2, theta2y, theta3y, u5=None):
    """jacobian from the pitch rate dth1 (pitch_rate) and the yaw chain's angles; u5: axis 5 at (theta_p, theta_y)
    if the caller has it (spherical.f12)."""
    dth2 = sc.crank_rate(yc, theta2y, theta3y)  # eq. (9)
    f1, f2 = sp.f12(design.five_r, theta_p, theta_y, theta2, u5=u5)  # eq. (14)
    J = np.zeros(np.shape(theta_p) + (2, 2))
    J[..., 0, 0] = dth1
    J[..., 1, 0] = f1 * dth1
    J[..., 1, 1] = f2 * dth2
    return J


@dataclass(frozen=True)
class Statics:
    """Joint and output torques (N·m) of motor forces F_p, F_y (N), eqs. (15)-(17).

    tau_p is about the arm-fixed pitch axis, Q_p, Q_y the generalized forces conjugate to
    (theta_p, theta_y) (F . dD = Q . dtheta); f1..f4 the coefficients of eqs. (14), (17).
    """

    tau7: np.ndarray
    tau1: np.ndarray
    tau2: np.ndarray
    tau_p: np.ndarray
    tau_y: np.ndarray
    Q_p: np.ndarray
    Q_y: np.ndarray
    f1: np.ndarray
    f2: np.ndarray
    f3: np.ndarray
    f4: np.ndarray


def statics(design: LanDesign, st: LanState, F_p, F_y) -> Statics:
    """Motor forces (N, along +D) -> tau7, tau1, tau2, tau_p, tau_y (N·m), eqs. (15)-(17).

    Also the generalized forces Q_p, Q_y conjugate to (theta_p, theta_y): F . dD = Q . dtheta.
    """
    pc, yc = design.slider_cranks()
    tau7 = sc.crank_torque(pc, st.theta2p, st.theta3p, F_p)  # eq. (16)
    tau2 = sc.crank_torque(yc, st.theta2y, st.theta3y, F_y)  # eq. (16)
    tau1 = tau7 / sp.rate_4r(design.four_r, st.theta7)  # eq. (15): tau1/tau7 = 1/(dtheta1/dtheta7)
    f1, f2 = sp.f12(design.five_r, st.theta_p, st.theta_y, st.theta2)
    cy = np.cos(st.theta_y)
    f3 = -f1 / (f2 * cy)  # eq. (17), by virtual work (assumption 5)
    f4 = 1.0 / f2
    tau_p = tau1 / cy + f3 * tau2  # eq. (17)
    tau_y = f4 * tau2
    return Statics(tau7=tau7, tau1=tau1, tau2=tau2, tau_p=tau_p, tau_y=tau_y, Q_p=tau_p * cy, Q_y=tau_y,
                   f1=f1, f2=f2, f3=f3, f4=f4)


def torque_ratios(design: LanDesign, st: LanState) -> tuple[np.ndarray, np.ndarray]:
    """Fig. 8: tau_p/tau_7 (at tau_2 = 0) and tau_y/tau_2 over a state grid."""
    s = statics(design, st, 1.0, 1.0)
    return (s.tau1 / s.tau7) / np.cos(st.theta_y), s.f4


@dataclass(frozen=True)
class TorqueCapability:
    """Output torque capability (N·m) at a motor force limit, and the pitch force the yaw case needs (N)."""

    pitch: np.ndarray  # |tau_p| with F_p = F_max, F_y = 0
    yaw: np.ndarray  # |tau_y| with F_y = F_max, the pitch motor holding tau_p = 0
    yaw_pitch_hold_force: np.ndarray  # |F_p| that holds tau_p = 0 in the yaw case


def torque_capability(design: LanDesign, st: LanState, force_n: float) -> TorqueCapability:
    """Output torque capability (assumption 7) with motor force limit force_n (N)."""
    sp_ = statics(design, st, force_n, 0.0)
    sy = statics(design, st, 0.0, force_n)
    # pitch-motor force that keeps tau_p = 0 while the yaw motor pushes force_n
    k1 = statics(design, st, 1.0, 0.0).tau_p
    fp_hold = -sy.tau_p / k1
    return TorqueCapability(pitch=np.abs(sp_.tau_p), yaw=np.abs(sy.tau_y), yaw_pitch_hold_force=np.abs(fp_hold))


# ------------------------------------------------------------------------------ singularities

SINGULARITY_NAMES = {
    1: "Type 1 (5R, Links 3-4 extended, theta5 = 180 deg)",
    2: "Type 2 (5R, Links 2-4 extended, theta4 = 180 deg)",
    3: "Type 3 (5R, Links 3-4 folded, theta5 = 0 deg)",
    4: "Type 4 (4R, theta7 = 0 deg)",
    5: "Type 5 (4R, theta7 = 180 deg)",
    6: "pitch slider-crank limit (dead centre or coupler normal to the slider)",
    7: "yaw slider-crank limit (dead centre or coupler normal to the slider)",
    8: "output angles (theta_y = +-90 deg: the arm on the pitch axis, eq. (17)'s 1/cos(theta_y))",
}


def joint_margins(design: LanDesign, st: LanState) -> dict[int, np.ndarray]:
    """Signed margins (rad) to each singularity type; > 0 on the working side, NaN where not assembled.

    Types 1/3 use theta5 (nominal sign removed), Type 2 the arc between axes 2 and 5 against its
    reach alpha24 + alpha45 (defined even where the 5R cannot close), Types 4/5 the exact
    theta_p distance, 6/7 the slider-crank angles, 8 the exact theta_y distance to +-90 deg.
    """
    m5 = design.five_r
    th5n = st.theta5 * FORWARD_MODE
    th5u = np.where(th5n > -0.5 * np.pi, th5n, th5n + 2 * np.pi)
    t4, t5 = sp.type45_theta_p(design.four_r)
    reach2 = design.alpha24 + design.alpha45 - sp.arc_u2_u5(m5, st.theta_p, st.theta_y)
    th4n = st.theta4 * INVERSE_BRANCH
    m2 = np.where(np.isfinite(th4n) & (th4n < 0), -np.abs(reach2), reach2)
    out = {1: np.pi - th5u, 2: m2, 3: th5u, 4: st.theta_p - t4, 5: t5 - st.theta_p,
           8: np.radians(THETA_Y_LIMIT_DEG) - np.abs(st.theta_y)}
    for k, (theta2, theta3) in ((6, (st.theta2p, st.theta3p)), (7, (st.theta2y, st.theta3y))):
        dead, perp = sc.margins_deg(theta2, theta3)
        out[k] = np.radians(np.minimum(dead, perp))
    return out


@dataclass(frozen=True)
class SingularityDistance:
    """How far a pose is from one singularity type (deg); negative: the pose lies across it."""

    type: int
    name: str
    joint_margin_deg: float
    distance_deg: float | None  # output-space estimate |g| / |grad g|; None where the gradient vanishes
    crossed: bool


@dataclass(frozen=True)
class NearestSingularity:
    """The nearest singularity of a pose, and the distance to every type defined there."""

    nearest: SingularityDistance
    singular: bool  # across a curve, or closer than SINGULAR_TOL_DEG
    all: tuple[SingularityDistance, ...]


def nearest_singularity(design: LanDesign, theta_p: float, theta_y: float, h: float = 1e-4) -> NearestSingularity:
    """Nearest singularity of an output pose (rad): type, name, joint margin and output distance (deg).

    The output-space distance is |g| / |grad g| of each signed margin g(theta_p, theta_y) (exact for
    Types 4/5, first order for the others); margins < 0 mean the pose lies across that singularity.
    """
    pts_p = theta_p + np.array([0.0, h, -h, 0.0, 0.0])
    pts_y = theta_y + np.array([0.0, 0.0, 0.0, h, -h])
    st = inverse_unchecked(design, pts_p, pts_y)
    g = joint_margins(design, st)
    rows = []
    for k, v in g.items():
        if not np.isfinite(v[0]):
            continue
        grad = np.array([(v[1] - v[2]) / (2 * h), (v[3] - v[4]) / (2 * h)])
        dist = abs(v[0]) / np.linalg.norm(grad) if np.all(np.isfinite(grad)) and np.linalg.norm(grad) > 1e-9 else None
        rows.append(SingularityDistance(type=k, name=SINGULARITY_NAMES[k], joint_margin_deg=float(np.degrees(v[0])),
                                        distance_deg=None if dist is None else float(np.degrees(dist)) * (1 if v[0] >= 0 else -1),
                                        crossed=bool(v[0] < 0)))  # fmt: skip
    if not rows:
        raise ExoOptError(f"pose theta_p = {np.degrees(theta_p):.2f} deg, theta_y = {np.degrees(theta_y):.2f} deg: no singularity measure is defined")
    crossed = [r for r in rows if r.crossed]
    key = (lambda r: abs(r.distance_deg) if r.distance_deg is not None else abs(r.joint_margin_deg))
    best = min(crossed or rows, key=key)
    singular = bool(best.crossed or (best.distance_deg is not None and abs(best.distance_deg) < SINGULAR_TOL_DEG))
    return NearestSingularity(best, singular, tuple(rows))


def moment_arm(design: LanDesign, st: LanState) -> np.ndarray:
    """The largest output torque per newton of motor force (m): spectral norm of d(tau_p, tau_y)/d(F_p, F_y)."""
    a, b = statics(design, st, 1.0, 0.0), statics(design, st, 0.0, 1.0)
    m11, m12, m21, m22 = a.tau_p, b.tau_p, a.tau_y, b.tau_y
    fro2 = m11**2 + m12**2 + m21**2 + m22**2
    det = m11 * m22 - m12 * m21
    return np.sqrt(0.5 * (fro2 + np.sqrt(np.maximum(fro2**2 - 4.0 * det**2, 0.0))))


def check_transmission(design: LanDesign, st: LanState) -> NearestSingularity:
    """The pose's nearest singularity; InputError when its statics diverge (moment arm > MAX_MOMENT_ARM_M, assumption 13)."""
    ns = nearest_singularity(design, st.theta_p, st.theta_y)
    arm = float(moment_arm(design, st))
    if not arm <= MAX_MOMENT_ARM_M:  # NaN included
        near = ns.nearest
        away = (f"{abs(near.distance_deg):.3g} deg" if near.distance_deg is not None
                else f"joint margin {abs(near.joint_margin_deg):.3g} deg")
        raise InputError(
            f"pose (theta_p, theta_y) = ({np.degrees(st.theta_p):.6g}, {np.degrees(st.theta_y):.6g}) deg is {away} from the "
            f"{near.name} singularity: its output torque reaches {arm:.3g} N·m per N of motor force, beyond the "
            f"{MAX_MOMENT_ARM_M:g} m bound of a non-singular pose (twice the ROM's largest, {ROM_MAX_MOMENT_ARM_M:g} m), so its statics are not "
            "meaningful; give a pose farther from the singularity", "theta_p", "theta_y")
    return ns


def in_stroke(st: LanState) -> bool:
    """Both motor displacements inside the travel Table 2 prints for the ROM (STROKE_WINDOW_MM, assumption 13),
    compared at the table's printed precision (0.01 mm: half a unit, TABLE2_HALF_UNIT_MM, either side), so the
    ROM corner theta_p = -20 deg (D_p = -23.6706 mm, printed -23.67) is inside."""
    return all(lo - TABLE2_HALF_UNIT_MM <= float(getattr(st, f"D_{k}")) / MM <= hi + TABLE2_HALF_UNIT_MM
               for k, (lo, hi) in STROKE_WINDOW_MM.items())


# ------------------------------------------------------------------------------ checked entry points


def in_rom(theta_p, theta_y) -> np.ndarray:
    tp, ty = np.degrees(theta_p), np.degrees(theta_y)
    eps = 1e-9
    return (
        (tp >= ROM_THETA_P_DEG[0] - eps) & (tp <= ROM_THETA_P_DEG[1] + eps)
        & (ty >= ROM_THETA_Y_DEG[0] - eps) & (ty <= ROM_THETA_Y_DEG[1] + eps)
    )  # fmt: skip


def solve_inverse(design: LanDesign, theta_p: float, theta_y: float, x_p: float = 0.0, x_y: float = 0.0) -> LanState:
    """Checked inverse: a pose (rad) -> state; InputError naming the quantity if it cannot be reached."""
    _finite(theta_p=theta_p, theta_y=theta_y)
    tp_deg, ty_deg = np.degrees(theta_p), np.degrees(theta_y)
    if not abs(ty_deg) < THETA_Y_LIMIT_DEG:
        raise InputError(
            f"output yaw theta_y = {ty_deg:g} deg: the output angles need |theta_y| < 90 deg (at +-90 the arm lies on the "
            f"pitch axis and eq. (17)'s 1/cos(theta_y) diverges); give a yaw inside the ROM ({ROM_THETA_Y_DEG[0]:g} to "
            f"{ROM_THETA_Y_DEG[1]:g} deg)", "theta_y")
    t4, t5 = (np.degrees(v) for v in sp.type45_theta_p(design.four_r))
    if not (t4 < tp_deg < t5):
        k, edge = (4, t4) if tp_deg <= t4 else (5, t5)
        raise InputError(
            f"output pitch theta_p = {tp_deg:g} deg is beyond the {SINGULARITY_NAMES[k]} singularity at theta_p = {edge:.1f} deg; "
            f"the 4R works only for {t4:.1f} < theta_p < {t5:.1f} deg; give a pitch inside it (ROM {ROM_THETA_P_DEG[0]:g} to "
            f"{ROM_THETA_P_DEG[1]:g} deg)", "theta_p")
    st = inverse_unchecked(design, theta_p, theta_y, x_p, x_y).scalar()
    pose = f"(theta_p, theta_y) = ({tp_deg:g}, {ty_deg:g}) deg"
    if not np.isfinite(st.theta2):
        raise InputError(
            f"{pose} lies inside the Type 2 singularity region of the 5R (axis 5 out of reach of Links 2 and 4); "
            f"give a pose inside the ROM (theta_y {ROM_THETA_Y_DEG[0]:g} to {ROM_THETA_Y_DEG[1]:g} deg)", "theta_p", "theta_y")
    if np.sign(st.theta5) != FORWARD_MODE:
        k = 1 if abs(st.theta5) > 0.5 * np.pi else 3
        raise InputError(
            f"{pose} lies across the {SINGULARITY_NAMES[k]} singularity: the 5R would have to switch assembly mode, "
            "so the mechanism cannot reach it from the ROM; give a pose on the ROM side of that curve", "theta_p", "theta_y")
    for D, name in ((st.D_p, "pitch"), (st.D_y, "yaw")):
        if not np.isfinite(D):
            raise InputError(f"{pose}: the {name} slider-crank cannot be assembled there (coupler too short); give a pose "
                             "nearer the ROM", "theta_p", "theta_y")
    return st


def solve_forward(design: LanDesign, D_p: float, D_y: float, x_p: float = 0.0, x_y: float = 0.0) -> LanState:
    """Checked forward: motor displacements (m, from the neutral pose) -> state; InputError if unreachable."""
    _finite(D_p=D_p, D_y=D_y)
    st = forward_unchecked(design, D_p, D_y, x_p, x_y).scalar()
    for theta2, on_branch, name, D, x in ((st.theta2p, st.on_branch_p, "p", D_p, x_p),
                                          (st.theta2y, st.on_branch_y, "y", D_y, x_y)):
        chain = "pitch" if name == "p" else "yaw"
        what = f"{chain} motor displacement D_{name} = {D / MM:g} mm"
        at_fault = (f"D_{name}",)
        if x != 0:
            what += f" with spring deflection x_{name} = {x / MM:g} mm (slider travel D - x = {(D - x) / MM:g} mm)"
            at_fault += (f"x_{name}",)
        if not np.isfinite(theta2):
            raise InputError(f"{what} is beyond the reach of its slider-crank; give a displacement nearer 0 (Table 2: "
                             f"D_p {TABLE2_D_P_MM}, D_y {TABLE2_D_Y_MM} mm)", *at_fault)
        if not bool(on_branch):
            raise InputError(f"{what} needs the other coupler branch of its slider-crank (past cos(theta3) = 0); give a "
                             "displacement nearer 0", *at_fault)
    both = f"motor displacements D_p = {D_p / MM:g} mm, D_y = {D_y / MM:g} mm"
    if all(lo <= D / MM <= hi for D, (lo, hi) in ((D_p, TABLE2_D_P_MM), (D_y, TABLE2_D_Y_MM))):
        # each inside its Table 2 travel (each motor's extremes over the ROM), yet not every pair in that box is a ROM pose
        fix = (f"each lies within Table 2's travel (D_p {TABLE2_D_P_MM}, D_y {TABLE2_D_Y_MM} mm), but those are each "
               "motor's extremes over the ROM and not every pair of them is reachable; give a pair a ROM pose reaches "
               "(the inverse form --theta-p/--theta-y prints it)")
    else:
        fix = f"give displacements within Table 2's ranges D_p {TABLE2_D_P_MM}, D_y {TABLE2_D_Y_MM} mm"
    if not np.isfinite(st.theta7):
        raise InputError(f"pitch motor displacement D_p = {D_p / MM:g} mm drives the 4R past Type 4 or 5 (theta7 outside "
                         f"0..180 deg); give a displacement within Table 2's D_p range {TABLE2_D_P_MM} mm", "D_p")
    if not np.isfinite(st.theta_y):
        raise InputError(
            f"{both} cannot close the 5R (beyond Type 1/3, theta5 would pass 0 or 180 deg); {fix}", "D_y", "D_p")
    if not abs(st.theta_y) < np.radians(THETA_Y_LIMIT_DEG):
        raise InputError(
            f"{both} give theta_y = {np.degrees(st.theta_y):.2f} deg, at or beyond +-90 deg where the "
            f"output angles (and eq. (17)'s 1/cos(theta_y)) are undefined; {fix}", "D_p", "D_y")
    if np.sign(st.theta4) != INVERSE_BRANCH:
        raise InputError(
            f"{both} put the 5R on its other working mode (across the {SINGULARITY_NAMES[2]}); {fix}", "D_p", "D_y")
    return st


def _finite(**values) -> None:
    for name, v in values.items():
        if not np.isfinite(v):
            raise InputError(f"{name} = {float(v)} is not a finite number; give a number", name)


def rom_grid(n_p: int = 39, n_y: int = 45, margin_deg: float = 0.0):
    """Uniform theta_p x theta_y grid (rad) over the ROM box, optionally enlarged by margin_deg."""
    tp = np.radians(np.linspace(ROM_THETA_P_DEG[0] - margin_deg, ROM_THETA_P_DEG[1] + margin_deg, n_p))
    ty = np.radians(np.linspace(ROM_THETA_Y_DEG[0] - margin_deg, ROM_THETA_Y_DEG[1] + margin_deg, n_y))
    return np.meshgrid(tp, ty, indexing="ij")


def rom_mean(values, TP, TY) -> float:
    """Integral mean over the theta_p x theta_y box of grid values (trapezoid rule on a rom_grid), assumption 7."""
    tp, ty = TP[:, 0], TY[0]
    inner = np.trapezoid(np.asarray(values, float), ty, axis=1)
    return float(np.trapezoid(inner, tp) / ((tp[-1] - tp[0]) * (ty[-1] - ty[0])))


def singularity_curves(design: LanDesign, tp_deg=(-60.0, 100.0), ty_deg=(-100.0, 120.0), n: int = 241) -> dict[int, list[np.ndarray]]:
    """Fig. 9: singular curves in the (theta_p, theta_y) plane (deg), as polylines per type.

    Types 1/3: the zero set of sin(theta5) on the working mode, split by the sign of cos(theta5);
    Type 2: arc(u2, u5) = alpha24 + alpha45 (contourpy); Types 4/5: vertical lines.
    """
    import contourpy

    tp = np.radians(np.linspace(*tp_deg, n))
    ty = np.radians(np.linspace(*ty_deg, n))
    TP, TY = np.meshgrid(tp, ty, indexing="xy")
    m5 = design.five_r
    u5 = sp._u5(m5, *sp._floats(TP, TY))  # axis 5 once for theta2, theta5 and the arc (the same numbers)
    th2 = sp.theta2_of_outputs(m5, TP, TY, INVERSE_BRANCH, u5=u5)
    th5 = sp.theta5_of(m5, TP, TY, th2, u5=u5)
    reach = design.alpha24 + design.alpha45 - sp.arc_u2_u5(m5, TP, TY, u5=u5)
    out: dict[int, list[np.ndarray]] = {1: [], 2: [], 3: [], 4: [], 5: []}
    gen = contourpy.contour_generator(np.degrees(tp), np.degrees(ty), np.ma.masked_invalid(np.sin(th5)))
    for line in gen.lines(0.0):
        pts = np.radians(line)
        t2 = sp.theta2_of_outputs(m5, pts[:, 0], pts[:, 1], INVERSE_BRANCH)
        _, t5 = sp.joint_angles(m5, pts[:, 0], pts[:, 1], t2)
        kind = np.where(np.cos(t5) < 0, 1, 3)
        cuts = np.flatnonzero(np.diff(kind)) + 1
        for seg, k in zip(np.split(line, cuts), np.split(kind, cuts)):
            if len(seg) > 1:
                out[int(k[0])].append(seg)
    for line in contourpy.contour_generator(np.degrees(tp), np.degrees(ty), reach).lines(0.0):
        out[2].append(line)
    t4, t5_ = (np.degrees(v) for v in sp.type45_theta_p(design.four_r))
    out[4].append(np.array([[t4, ty_deg[0]], [t4, ty_deg[1]]]))
    out[5].append(np.array([[t5_, ty_deg[0]], [t5_, ty_deg[1]]]))
    return out


def type1_theta_y_deg(design: LanDesign, theta_p_deg: float, bracket_deg=(-80.0, -40.0)) -> float:
    """theta_y (deg) of the Type 1 curve (sin theta5 = 0, cos theta5 < 0) at one theta_p (deg), by
    root finding (scipy brentq) rather than the contour grid: the check of `singularity_curves`."""
    from scipy.optimize import brentq

    m5 = design.five_r
    tp = np.radians(theta_p_deg)

    def sin5(ty_deg):
        ty = np.radians(ty_deg)
        return float(np.sin(sp.joint_angles(m5, tp, ty, sp.theta2_of_outputs(m5, tp, ty, INVERSE_BRANCH))[1]))

    ty = brentq(sin5, *bracket_deg, xtol=1e-10)
    t5 = sp.joint_angles(m5, tp, np.radians(ty), sp.theta2_of_outputs(m5, tp, np.radians(ty), INVERSE_BRANCH))[1]
    if np.cos(t5) >= 0:
        raise ExoOptError(f"the root at theta_p = {theta_p_deg:g} deg is Type 3, not Type 1; narrow bracket_deg")
    return float(ty)


@dataclass(frozen=True)
class SingularityStatements:
    """The paper's Sect. 3.3 statements measured on our curves (deg; None where a curve is absent)."""

    type1_max_theta_y_deg_over_rom_pitch: float | None
    type2_max_theta_p_deg: float | None
    type3_max_theta_p_deg_over_rom_yaw: float | None
    type4_theta_p_deg: float
    type5_theta_p_deg: float


def singularity_statements(design: LanDesign, n: int = 241, curves: dict | None = None) -> SingularityStatements:
    """The paper's Sect. 3.3 statements measured on our curves (deg), contoured on an n x n grid.

    curves: `singularity_curves(design, n=n)` when the caller has them already (the study draws them too)."""
    curves = singularity_curves(design, n=n) if curves is None else curves
    pts = {k: np.vstack(v) if v else np.zeros((0, 2)) for k, v in curves.items()}
    in_p = lambda a: a[(a[:, 0] >= ROM_THETA_P_DEG[0]) & (a[:, 0] <= ROM_THETA_P_DEG[1])]  # noqa: E731
    in_y = lambda a: a[(a[:, 1] >= ROM_THETA_Y_DEG[0]) & (a[:, 1] <= ROM_THETA_Y_DEG[1])]  # noqa: E731
    t1 = in_p(pts[1])
    t3 = in_y(pts[3])
    t4, t5 = (float(np.degrees(v)) for v in sp.type45_theta_p(design.four_r))
    return SingularityStatements(
        type1_max_theta_y_deg_over_rom_pitch=float(t1[:, 1].max()) if len(t1) else None,
        type2_max_theta_p_deg=float(pts[2][:, 0].max()) if len(pts[2]) else None,
        type3_max_theta_p_deg_over_rom_yaw=float(t3[:, 0].max()) if len(t3) else None,
        type4_theta_p_deg=t4,
        type5_theta_p_deg=t5,
    )
