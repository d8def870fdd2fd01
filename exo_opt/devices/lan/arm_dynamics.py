"""Upper arm on the lan exoskeleton's spherical joint: a Drake plant, inverse dynamics through the linkage.

Seed: 004_0ab840ec528ecf37.txt, Sect. 5.1 (Fig. 14), Sect. 4.4 eqs. (26)-(28), Sect. 5.3 (dummy arm).
Frame x1 y1 z1 at O_1 = O_h (aligned case): the arm direction is Rz(theta_p) Ry(theta_y) x1 (as in
exo_opt/linkages/spherical.py), so the plant has a revolute `pitch` joint about z1 (world ->
`link1`) and a revolute `yaw` joint about the rotated y axis (`link1` -> `upper_arm`). Roll about the
arm axis is free at the cuff (passive R_a3) and the arm is axisymmetric with zero axial inertia, so
it carries no load and is not modelled (a body spinning freely about its symmetry axis from rest
keeps zero spin and loads the transverse axes as if it had no axial inertia).

Parameter sets (Sect. V): the arm of Sect. 5.1, m = 2.44 kg at r = 135 mm, as a point mass (the
reading of eq. (30) that reproduces the paper's reflected masses, see reflected_mass.py); the
aluminium dummy of Sect. 5.3, 1.86 kg and 286.8 mm, as a uniform rod from O_h (CoM 143.4 mm,
transverse radius of gyration L/sqrt(12) about the CoM).

Assumptions
1. Gravity acts along +z1 (z1, the vertical pitch axis, points down), so positive theta_y raises
   the arm: the CoM height above O_1 is r sin(theta_y). The seed does not print the sense; this one
   makes the yaw ROM -40..70 deg "40 deg below to 70 deg above horizontal" and the large negative
   d_z of Table 3 an upward shrug. Only signs depend on it.
2. The linkage is massless (Sect. 5.1: "the masses of other components are small"); the spring
   force f along a slider is the generalized force of the arm mapped by virtual work,
   f = J^T Q with J = d(theta_p, theta_y)/d(D_ap, D_ay).
3. Motions are periodic (sinusoids in slider space, as in Fig. 17): time derivatives are taken
   spectrally (scipy.fftpack.diff), exact to round-off for the band-limited samples.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from . import chain_adapter as chain
from . import mechanism as lan

SEED = lan.SEED
G = 9.81  # m/s^2
MAX_ARM_MASS_KG = 20.0  # an upper arm (with cuff) heavier than this is not a human arm
MIN_ARM_MASS_KG = 0.1  # lighter than any arm or dummy (Sect. 5.3's dummy: 1.86 kg); below it, a unit slip (g for kg)
MIN_ARM_COM_M = 0.01  # a CoM within 10 mm of the shoulder centre is no arm (Sect. 5.1: 135 mm)
MAX_ARM_COM_M = 0.5  # the CoM lies on the upper arm: well inside half a metre of the shoulder
SEA_STIFFNESS_N_PER_M = 33e3  # Sect. 2.2: measured 33 N/mm
MOTOR_MASS_KG = 18.19  # Sect. 5.1: reflected rotor mass M_m of the Haydon size 14
R_A_M = 0.180  # Sect. 4.4: R_a = R_i = 180 mm


@dataclass(frozen=True)
class ArmParams:
    """An upper arm: mass (kg), shoulder-to-CoM distance (m), transverse radius of gyration about the CoM (m)."""

    name: str
    mass_kg: float
    com_m: float
    gyration_m: float = 0.0  # 0: point mass

    @property
    def inertia_about_shoulder(self) -> float:
        """Transverse moment of inertia about O_h, m (r^2 + k^2) (kg m^2)."""
        return self.mass_kg * (self.com_m**2 + self.gyration_m**2)

    @property
    def gravity_moment(self) -> float:
        """m g r (N·m): the gravity torque about the yaw axis with the arm horizontal."""
        return self.mass_kg * G * self.com_m


def _finite_number(name: str, value) -> float:
    from ...quantities import Quantity

    q = Quantity(name)
    return q.parse(value, name) if isinstance(value, str) else q.check(value, name)


def arm_params(mass_kg, com_m, gyration_m=0.0, name: str = "arm") -> ArmParams:
    """Validated ArmParams (SI). Errors name the input (CLI: --arm-mass kg, --arm-com mm)."""
    m = _finite_number("--arm-mass", mass_kg)
    r = _finite_number("--arm-com", com_m)
    k = _finite_number("--arm-gyration", gyration_m)
    if not MIN_ARM_MASS_KG <= m <= MAX_ARM_MASS_KG:
        raise ExoOptError(f"--arm-mass {m:g} kg is not an upper arm's mass; give a mass in [{MIN_ARM_MASS_KG:g}, "
                          f"{MAX_ARM_MASS_KG:g}] kg (Sect. 5.1: 2.44 kg)")
    if not MIN_ARM_COM_M <= r <= MAX_ARM_COM_M:
        raise ExoOptError(f"--arm-com {r * 1e3:g} mm: the CoM must lie on the upper arm, in [{MIN_ARM_COM_M * 1e3:g}, "
                          f"{MAX_ARM_COM_M * 1e3:g}] mm from the shoulder centre (Sect. 5.1: 135 mm)")
    if not 0.0 <= k <= MAX_ARM_COM_M:
        raise ExoOptError(f"--arm-gyration {k * 1e3:g} mm: give a radius of gyration in [0, {MAX_ARM_COM_M * 1e3:g}] mm (0 = point mass)")
    return ArmParams(name, m, r, k)


HUMAN_ARM = arm_params(2.44, 0.135, 0.0, "arm of Sect. 5.1 (2.44 kg, 135 mm, point mass)")
DUMMY_LENGTH_M = 0.2868  # Sect. 5.3
DUMMY_ARM = arm_params(1.86, DUMMY_LENGTH_M / 2, DUMMY_LENGTH_M / math.sqrt(12.0),
                       "dummy arm of Sect. 5.3 (1.86 kg, 286.8 mm uniform rod)")


@dataclass(frozen=True)
class Forearm:
    """Forearm + hand as one point mass at `com_m` from the elbow; the elbow at `upper_arm_m` along the arm.

    plane "vertical": the elbow flexes in the vertical plane of the arm (axis = the yaw axis, flexion raises
    the forearm); "horizontal": humeral roll of 90 deg, the forearm swings in the horizontal plane.
    """

    mass_kg: float
    com_m: float
    upper_arm_m: float
    plane: str = "vertical"


@dataclass(frozen=True)
class ArmPlant:
    """A finalized Drake MultibodyPlant of the arm and a context (joints: pitch, yaw[, elbow])."""

    plant: object
    context: object
    arm: ArmParams
    forearm: Forearm | None
    gravity: bool


@functools.lru_cache(maxsize=32)
def arm_plant(arm: ArmParams, gravity: bool = True, forearm: Forearm | None = None) -> ArmPlant:
    """The Drake plant of the arm on the spherical joint (module docstring); gravity along +z1 or off."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, RotationalInertia, SpatialInertia

    plant = MultibodyPlant(0.0)
    link1 = plant.AddRigidBody("link1", SpatialInertia.Zero())  # massless linkage, assumption 2
    mk2 = arm.mass_kg * arm.gyration_m**2
    M = SpatialInertia.MakeFromCentralInertia(arm.mass_kg, [arm.com_m, 0.0, 0.0], RotationalInertia(0.0, mk2, mk2))
    if not M.IsPhysicallyValid():
        raise ExoOptError(f"{arm.name}: spatial inertia is not physically valid")
    upper = plant.AddRigidBody("upper_arm", M)
    plant.AddJoint(RevoluteJoint("pitch", plant.world_frame(), link1.body_frame(), [0.0, 0.0, 1.0]))
    plant.AddJoint(RevoluteJoint("yaw", link1.body_frame(), upper.body_frame(), [0.0, 1.0, 0.0]))
    if forearm is not None:
        if forearm.plane not in ("vertical", "horizontal"):
            raise ExoOptError(f"forearm plane {forearm.plane!r}: give 'vertical' or 'horizontal'")
        fore = plant.AddRigidBody("forearm", SpatialInertia.MakeFromCentralInertia(forearm.mass_kg, [forearm.com_m, 0.0, 0.0], RotationalInertia(0.0, 0.0, 0.0)))
        elbow = plant.AddFrame(FixedOffsetFrame("elbow", upper.body_frame(), RigidTransform([forearm.upper_arm_m, 0.0, 0.0])))
        # +angle about +y raises the forearm (as +theta_y raises the arm, z1 down); about z swings it horizontally
        axis = [0.0, 1.0, 0.0] if forearm.plane == "vertical" else [0.0, 0.0, 1.0]
        plant.AddJoint(RevoluteJoint("elbow", elbow, fore.body_frame(), axis))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, G if gravity else 0.0])  # assumption 1
    plant.Finalize()
    return ArmPlant(plant, plant.CreateDefaultContext(), arm, forearm, gravity)


def mass_matrix(ap: ArmPlant, theta_p, theta_y) -> np.ndarray:
    """Drake mass matrix M(q) over (theta_p, theta_y) at every pose (..., 2, 2), kg m^2.

    M does not depend on theta_p: the pitch joint is the first of the chain, about a fixed axis, so turning
    it turns the whole arm rigidly and leaves its kinetic energy unchanged. Drake's M is therefore evaluated
    once per distinct theta_y, at theta_p = 0 (a ROM grid of n_p x n_y poses needs n_y calls, not n_p n_y;
    Drake at the pose itself differs by round-off, 9e-16 of the largest entry at worst, tests/test_lan_dynamics.py).
    """
    tp, ty = np.broadcast_arrays(np.asarray(theta_p, float), np.asarray(theta_y, float))
    values, inverse = np.unique(ty.ravel(), return_inverse=True)
    plant, context = ap.plant, ap.context
    set_positions, calc = plant.SetPositions, plant.CalcMassMatrix
    per_y = np.empty((len(values), 2, 2))
    q = np.zeros(plant.num_positions())  # theta_p and the other joints (the elbow) at 0; SetPositions copies q
    for i, y in enumerate(values.tolist()):
        q[1] = y
        set_positions(context, q)
        per_y[i] = calc(context)[:2, :2]
    return per_y[inverse.ravel()].reshape(tp.shape + (2, 2))


# ------------------------------------------------------------------------------ motions


@dataclass(frozen=True)
class ArmPath:
    """A periodic motion sampled uniformly over one period: angles (rad) and slider travels D_a (m) with rates."""

    axis: str  # "pitch" or "yaw": the slider that moves sinusoidally
    amplitude_m: float
    frequency_hz: float
    t: np.ndarray  # (N,) s
    theta: np.ndarray  # (N, 2) theta_p, theta_y
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    D: np.ndarray  # (N, 2) D_ap, D_ay
    D_dot: np.ndarray
    D_ddot: np.ndarray
    J: np.ndarray  # (N, 2, 2) d theta / d D

    @property
    def period_s(self) -> float:
        return 1.0 / self.frequency_hz


def periodic_derivative(y: np.ndarray, period: float, order: int = 1) -> np.ndarray:
    """d^order y/dt^order of samples of one period (axis 0), spectrally (scipy.fftpack.diff), assumption 3."""
    from scipy.fftpack import diff

    y = np.asarray(y, float)
    if y.ndim == 1:
        return diff(y, order=order, period=period)
    return np.stack([diff(y[:, j], order=order, period=period) for j in range(y.shape[1])], axis=1)


def _check_motion(amplitude_m, frequency_hz, samples):
    a = _finite_number("amplitude (m)", amplitude_m)
    f = _finite_number("frequency (Hz)", frequency_hz)
    if not a > 0:
        raise ExoOptError(f"amplitude {a * 1e3:g} mm: give a positive slider amplitude")
    if not 0 < f <= 50.0:
        raise ExoOptError(f"frequency {f:g} Hz: give a frequency in (0, 50] Hz (arm motions are slow)")
    if not (isinstance(samples, (int, np.integer)) and 16 <= samples <= 1 << 16):
        raise ExoOptError(f"samples {samples!r}: give an integer between 16 and 65536 per period")
    return a, f


def sinusoid_path(axis: str, amplitude_m: float, frequency_hz: float, hold_deg: float = 0.0,
                  offset_m: float = 0.0, samples: int = 256, design=None) -> ArmPath:
    """The slider of `axis` moves D = offset + A sin(2 pi f t); the other output angle is held at hold_deg.

    Pitch (Fig. 17(a), 18(a)): D_ap sinusoid, theta_y = hold (the yaw motor follows). Yaw (Fig. 17(b),
    18(b)): D_ay sinusoid about the D_y of (theta_p, theta_y) = (hold, 0), theta_p = hold. Every sample
    must lie inside the ROM (Sect. 2.1); otherwise ExoOptError names the extreme.
    """
    design = design or lan.table2_design()
    a, f = _check_motion(amplitude_m, frequency_hz, samples)
    hold = math.radians(_finite_number("hold angle (deg)", hold_deg))
    t = np.arange(samples) / (samples * f)
    s = offset_m + a * np.sin(2 * np.pi * f * t)
    if axis == "pitch":
        tp, _ = chain.angles_of_displacements(design, s, 0.0)
        ty = np.full_like(tp, hold)
    elif axis == "yaw":
        base = chain.pose_checked(design, hold, 0.0)
        tp0, ty = chain.angles_of_displacements(design, float(base.D_p), float(base.D_y) + s)
        tp = np.full_like(ty, hold)
        if np.all(np.isfinite(tp0)) and np.max(np.abs(tp0 - hold)) > 1e-9:
            raise ExoOptError("internal: the yaw slider moved the pitch angle")  # pragma: no cover
    else:
        raise ExoOptError(f"axis {axis!r}: give 'pitch' or 'yaw'")
    bad = ~(np.isfinite(tp) & np.isfinite(ty)) | ~lan.in_rom(tp, ty)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        where = (f"theta_p = {math.degrees(tp[i]):.1f} deg, theta_y = {math.degrees(ty[i]):.1f} deg"
                 if np.isfinite(tp[i]) and np.isfinite(ty[i]) else "a pose the linkage cannot reach")
        raise ExoOptError(
            f"{axis} motion of amplitude {a * 1e3:g} mm about {offset_m * 1e3:g} mm reaches {where}, outside the ROM "
            f"(theta_p {lan.ROM_THETA_P_DEG}, theta_y {lan.ROM_THETA_Y_DEG} deg); give a smaller amplitude or another offset"
        )
    pose = chain.pose_unchecked(design, tp, ty)
    theta = np.stack([tp, ty], axis=1)
    D = np.stack([pose.D_p, pose.D_y], axis=1)
    T = 1.0 / f
    return ArmPath(axis, a, f, t, theta, periodic_derivative(theta, T), periodic_derivative(theta, T, 2),
                   D, periodic_derivative(D, T), periodic_derivative(D, T, 2), pose.J)


# ------------------------------------------------------------------------------ inverse dynamics


@dataclass(frozen=True)
class AxisLoads:
    """Inverse dynamics of the arm along a path, mapped to the two SEAs (N, m; columns pitch, yaw)."""

    path: ArmPath
    arm: ArmParams
    gravity: bool
    Q: np.ndarray  # (N, 2) generalized forces conjugate to theta_p, theta_y (N·m), Drake inverse dynamics
    spring_force: np.ndarray  # (N, 2) f = k x along each slider, f = J^T Q (N)
    deflection: np.ndarray  # (N, 2) x = f / k (m)
    motor_displacement: np.ndarray  # (N, 2) D = D_a + x (m), eq. (31)
    motor_force: np.ndarray  # (N, 2) F = f + M_m D_ddot, eq. (32)-(33) (N)
    motor_velocity: np.ndarray  # (N, 2) m/s
    motor_acceleration: np.ndarray  # (N, 2) m/s^2
    reflected_model_force: np.ndarray  # (N, 2) diag(J^T M J) D_a_ddot: the two-inertia model's arm force (N)
    stiffness_N_per_m: float
    motor_mass_kg: float

    @property
    def peak_motor_force(self) -> np.ndarray:
        return np.max(np.abs(self.motor_force), axis=0)


# The reduced-tree kernel of `axis_loads`: numpy. A path is a 2-joint arm over ~256 samples, 13 ms for numpy in a
# fresh process against 0.40 s for the compiled kernel's first call (numba's import and cached code; 0.6 ms after),
# and the lan study makes 6 such calls; the two kernels agree to 1.7e-16 relative on the study's paths.
ID_KERNEL = "numpy"


def axis_loads(arm: ArmParams, path: ArmPath, gravity: bool = True, stiffness_N_per_m: float = SEA_STIFFNESS_N_PER_M,
               motor_mass_kg: float = MOTOR_MASS_KG) -> AxisLoads:
    """Drake inverse dynamics along `path`, mapped through the linkage Jacobian to spring and motor forces."""
    from ...dynamics import inverse_dynamics

    k = _finite_number("SEA stiffness (N/m)", stiffness_N_per_m)
    mm = _finite_number("motor mass (kg)", motor_mass_kg)
    if not k > 0:
        raise ExoOptError(f"SEA stiffness {k / 1e3:g} N/mm: give a positive stiffness (Sect. 2.2: 33 N/mm)")
    if not mm >= 0:
        raise ExoOptError(f"motor mass {mm:g} kg: give a mass >= 0 (Sect. 5.1: M_m = 18.19 kg)")
    ap = arm_plant(arm, gravity)
    Q = inverse_dynamics(ap.plant, ap.context, path.theta, path.theta_dot, path.theta_ddot, kernel=ID_KERNEL)
    JT = np.swapaxes(path.J, -1, -2)
    f = np.einsum("nij,nj->ni", JT, Q)  # virtual work: f . dD_a = Q . dtheta
    x = f / k
    T = path.period_s
    D_m = path.D + x
    v_m = path.D_dot + periodic_derivative(x, T)
    a_m = path.D_ddot + periodic_derivative(x, T, 2)
    M = mass_matrix(ap, path.theta[:, 0], path.theta[:, 1])
    MD = np.einsum("nki,nkl,nlj->nij", path.J, M, path.J)
    model = np.einsum("nii->ni", MD) * path.D_ddot
    return AxisLoads(path, arm, gravity, Q, f, x, D_m, f + mm * a_m, v_m, a_m, model, k, mm)


# ------------------------------------------------------------------------------ misaligned arm, eqs. (26)-(28)


@dataclass(frozen=True)
class MisalignedTorques:
    """Torques on a misaligned arm for given output torques (N·m, rad, m)."""

    theta_p: float
    theta_y: float
    d_m: tuple[float, float, float]
    J_arm: np.ndarray  # eq. (26): d(theta_ap, theta_ay)/d(theta_p, theta_y)
    tau_output: np.ndarray  # (tau_p, tau_y) of eq. (17)
    tau_arm_printed: np.ndarray  # eq. (27) as printed
    tau_arm_virtual_work: np.ndarray  # J^-T (Q_p, Q_y): virtual work with eq. (14)
    cuff_force_printed: np.ndarray  # eq. (28): (F_ep, F_ey) = tau_a / R_a
    cuff_force_virtual_work: np.ndarray


def arm_jacobian(theta_p: float, theta_y: float, d, r_a: float = R_A_M, r_i: float = R_A_M, h: float = 1e-6) -> np.ndarray:
    """Eq. (26): J = d(theta_ap, theta_ay)/d(theta_p, theta_y) by central differences of eqs. (19)-(23)."""
    J = np.empty((2, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        plus = chain.adaptive_arm_angles(theta_p + e[0], theta_y + e[1], d, r_a, r_i)
        minus = chain.adaptive_arm_angles(theta_p - e[0], theta_y - e[1], d, r_a, r_i)
        J[:, j] = (np.array(plus) - np.array(minus)) / (2 * h)
    return J


def misaligned_torques(theta_p: float, theta_y: float, d, F_p: float, F_y: float, design=None,
                       r_a: float = R_A_M, r_i: float = R_A_M) -> MisalignedTorques:
    """Eqs. (26)-(28): the torques and cuff forces the motors' F_p, F_y (N) deliver to an arm misaligned by d (m).

    Both eq. (27) as printed, J^-T [[C_y, -C_y f3/f4], [0, 1]] (tau_p, tau_y) = J^-T (tau_1, tau_y), and the
    virtual-work map J^-T (C_y tau_p, tau_y) = J^-T (Q_p, Q_y) are returned: they differ by J^-T (C_y f3 tau_2, 0),
    i.e. whenever the yaw motor pushes (see dynamics_study for the size of the difference).
    """
    design = design or lan.table2_design()
    _finite_number("theta_p", theta_p), _finite_number("theta_y", theta_y)
    F_p, F_y = _finite_number("F_p (N)", F_p), _finite_number("F_y (N)", F_y)
    chain.pose_checked(design, theta_p, theta_y)  # refuses poses the mechanism cannot reach
    if not bool(lan.in_rom(theta_p, theta_y)):
        raise ExoOptError(f"pose theta_p = {math.degrees(theta_p):g}, theta_y = {math.degrees(theta_y):g} deg is outside the ROM "
                          f"(theta_p {lan.ROM_THETA_P_DEG}, theta_y {lan.ROM_THETA_Y_DEG} deg); give a pose inside it")
    d = np.asarray(d, float)
    s = chain.output_statics(design, theta_p, theta_y, F_p, F_y)
    J = arm_jacobian(theta_p, theta_y, d, r_a, r_i)
    cy = math.cos(theta_y)
    tau = np.array([float(s["tau_p"]), float(s["tau_y"])])
    P = np.array([[cy, -cy * float(s["f3"]) / float(s["f4"])], [0.0, 1.0]])  # eq. (27)
    JinvT = np.linalg.inv(J).T
    printed = JinvT @ P @ tau
    vw = JinvT @ np.array([float(s["Q_p"]), float(s["Q_y"])])
    return MisalignedTorques(theta_p, theta_y, tuple(d.tolist()), J, tau, printed, vw, printed / r_a, vw / r_a)
