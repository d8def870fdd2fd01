"""Linear SEA + cascaded impedance controller of the lan shoulder as a Drake systems Diagram.

Seed: 004_0ab840ec528ecf37.txt, Sect. 2.2, 5.1-5.4, eqs. (31)-(34), Fig. 15, Table 4. One axis (pitch or yaw) is
the two-inertia system of eqs. (32)-(33),

    M_m D_m'' = F - k x,    M_a D_a'' = F_a + k x,    x = D_m - D_a  (eq. (31)),  f = k x,

a Drake `LinearSystem` (state D_m, D_m', D_a, D_a'; inputs F, F_a; outputs D_m, D_m', D_a, D_a', f); its
transfer matrix is eq. (34) (tests/test_lan_dynamics_sea.py checks H11, H12, H21, H22 as printed).
The controller (Fig. 15) runs at 1 kHz (Sect. 5.4): an outer virtual spring-damper
f_ref = K_v (D_ref - D_a) + B_v (D_ref' - D_a'), an inner PID on the spring-force error e = f_ref - f,
F = K_p e + K_i sum(e T) + K_d (e - e_prev)/T, with D_a' the backward difference of D_a (the paper derives
D_a from the encoder and the potentiometer). It is a discrete `SymbolicVectorSystem` whose output feeds
through; a zero-order hold keeps each tick's command (in simulation a state of the controller's own discrete
`LinearSystem`, `held_controller_system`: one system and one periodic event fewer than a Drake `ZeroOrderHold`
after it, the same numbers). Between the hold and the motor Drake's `Saturation`
applies the force limit |F| <= F_max and a `SymbolicVectorSystem` an optional smoothed Coulomb friction on
the motor; when a no-load speed v0 is given, a Python system applies the force-speed line
|F| <= F_max (1 - |D_m'|/v0) (symmetric in the braking quadrant: conservative) instead. The arm force F_a
comes from a source (zero, a constant push, or a hand impedance of Drake blocks that imposes a manual
motion, Fig. 19).

For poles and frequency responses the same controller drives the plant's exact zero-order-hold
discretization (Drake `DiscreteTimeApproximation`) and Drake `Linearize` gives the closed loop; that is the
sampled hybrid loop exactly (the hold and the discretization describe the same samples), limits inactive.

Assumptions and deviations
1. Table 4's inner gains are read as a parallel PID on the force error (K_p dimensionless, K_i in 1/s,
   K_d in s) plus a feedforward of the force reference: F = f_ref + K_p e + K_i int e + K_d e'. Fig. 15's
   block layout is not in the text. Without the feedforward (F = PID(e) alone) the Table 4 gains are
   unstable where the reflected mass is large (pitch above about 154 kg, yaw above about 1,090 kg: corners
   of the ROM), which contradicts Sect. 5.2 ("tuned to achieve stability within the range of motion");
   with it, the loop is stable over the whole ROM (dynamics_study reports both readings).
2. M_a is constant per run (the paper's two-inertia model); it is the reflected mass at the pose or the
   mean along the experiment's path. Poles are computed for every pose of the ROM.
3. No friction by default (eqs. (32)-(33) neglect it); the paper blames motor friction for its 7 N RMS
   residual (Sect. 5.4), so `motor_friction_N` lets a study show what friction does.
4. The Haydon steppers' force-speed curve is not in the seed or in any source found; without a
   no-load speed only the force limit acts.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from ...errors import ExoOptError

PERIOD_S = 1e-3  # Sect. 5.4: 1 kHz on the NI cRIO 9066
SEA_STIFFNESS_N_PER_M = 33e3  # Sect. 2.2
MOTOR_MASS_KG = 18.19  # Sect. 5.1
FRICTION_SMOOTHING_M_S = 1e-3  # tanh(v / 1 mm/s) for the optional Coulomb friction


@dataclass(frozen=True)
class ImpedanceGains:
    """Table 4 style gains: K_v (N/m), B_v (N s/m), inner PID K_p (1), K_i (1/s), K_d (s).

    force_feedforward: the motor command is f_ref + PID(e) (assumption 1); False: PID(e) alone.
    """

    K_v: float
    B_v: float
    K_p: float
    K_i: float
    K_d: float
    force_feedforward: bool = True

    def as_table4(self) -> dict:
        return {"K_v_N_per_mm": self.K_v / 1e3, "B_v_Ns_per_mm": self.B_v / 1e3, "K_p": self.K_p,
                "K_i_per_s": self.K_i, "K_d_s": self.K_d, "force_feedforward": self.force_feedforward}


TABLE4 = {  # Table 4
    "pitch": ImpedanceGains(K_v=50e3, B_v=1e3, K_p=0.65, K_i=10.0, K_d=0.05),
    "yaw": ImpedanceGains(K_v=50e3, B_v=1e3, K_p=2.9, K_i=12.0, K_d=0.04),
}


@dataclass(frozen=True)
class SeaAxis:
    """One SEA axis: masses (kg), spring (N/m), motor limits (N, m/s), optional motor friction (N)."""

    name: str
    arm_mass_kg: float  # M_ap or M_ay, reflected arm mass
    motor_mass_kg: float = MOTOR_MASS_KG
    stiffness_N_per_m: float = SEA_STIFFNESS_N_PER_M
    force_max_N: float = 220.0
    no_load_speed_m_s: float | None = None
    motor_friction_N: float = 0.0


def _check(name: str, value, lo=0.0, strict=True) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ExoOptError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(x) or (x <= lo if strict else x < lo):
        raise ExoOptError(f"{name} = {value!r} must be a finite number {'>' if strict else '>='} {lo:g}")
    return x


def check_axis(axis: SeaAxis) -> SeaAxis:
    _check(f"{axis.name}: reflected arm mass (kg)", axis.arm_mass_kg)
    _check(f"{axis.name}: motor mass (kg)", axis.motor_mass_kg)
    _check(f"{axis.name}: SEA stiffness (N/m)", axis.stiffness_N_per_m)
    _check(f"{axis.name}: motor force limit (N)", axis.force_max_N)
    _check(f"{axis.name}: motor friction (N)", axis.motor_friction_N, strict=False)
    if axis.no_load_speed_m_s is not None:
        _check(f"{axis.name}: motor no-load speed (m/s)", axis.no_load_speed_m_s)
    return axis


def check_gains(g: ImpedanceGains) -> ImpedanceGains:
    for k in ("K_v", "B_v", "K_p", "K_i", "K_d"):
        _check(f"gain {k}", getattr(g, k), strict=False)
    return g


# ------------------------------------------------------------------------------ blocks


def two_inertia_system(axis: SeaAxis):
    """Eqs. (32)-(33) as a continuous Drake LinearSystem (x = [D_m, D_m', D_a, D_a'], u = [F, F_a])."""
    from pydrake.systems.primitives import LinearSystem

    check_axis(axis)
    k, mm, ma = axis.stiffness_N_per_m, axis.motor_mass_kg, axis.arm_mass_kg
    A = np.array([[0, 1, 0, 0], [-k / mm, 0, k / mm, 0], [0, 0, 0, 1], [k / ma, 0, -k / ma, 0]], float)
    B = np.array([[0, 0], [1 / mm, 0], [0, 0], [0, 1 / ma]], float)
    C = np.vstack([np.eye(4), [k, 0, -k, 0]])
    return LinearSystem(A, B, C, np.zeros((5, 2)))


def controller_system(gains: ImpedanceGains, period_s: float = PERIOD_S):
    """Fig. 15 at 1 kHz: inputs [f, D_a, D_ref, D_ref'], state [sum e T, e_prev, D_a_prev], output F (feedthrough).

    Written symbolically (`controller_law`) and turned into a discrete Drake LinearSystem by Drake's
    Linearize (exact: the law is linear); a discrete SymbolicVectorSystem cannot sit in a diagram with
    continuous state (it refuses CalcTimeDerivatives).
    """
    from pydrake.systems.primitives import LinearSystem

    return LinearSystem(*controller_matrices(gains, period_s), period_s)


def held_controller_system(gains: ImpedanceGains, period_s: float = PERIOD_S):
    """controller_system followed by a ZeroOrderHold of its command, as one discrete LinearSystem: state
    [z, h] with z+ = A z + B u, h+ = C z + D u (the command the hold samples at a tick, from the state before the
    tick's update, as Drake evaluates simultaneous updates), output h. One system and one periodic event fewer
    per tick; the extra terms are exact zeros, so the same numbers (tests/test_lan_dynamics_sea.py)."""
    from pydrake.systems.primitives import LinearSystem

    A, B, C, D = controller_matrices(gains, period_s)
    nz = A.shape[0]
    A2 = np.zeros((nz + 1, nz + 1))
    A2[:nz, :nz], A2[nz, :nz] = A, C[0]
    B2 = np.vstack([B, D])
    C2 = np.zeros((1, nz + 1))
    C2[0, nz] = 1.0
    return LinearSystem(A2, B2, C2, np.zeros((1, B.shape[1])), period_s)


def _held_controller() -> bool:
    """simulate builds the controller with its hold as one system (held_controller_system); False: a Drake
    ZeroOrderHold after controller_system (the test's reference, the same numbers)."""
    return True


@functools.lru_cache(maxsize=64)
def _controller_matrices(gains: ImpedanceGains, period_s: float) -> tuple:
    from pydrake.systems.primitives import Linearize

    law = controller_law(gains, period_s)
    ctx = law.CreateDefaultContext()
    law.get_input_port().FixValue(ctx, np.zeros(4))
    c = Linearize(law, ctx, equilibrium_check_tolerance=1e-9)
    return c.A(), c.B(), c.C(), c.D()


def controller_matrices(gains: ImpedanceGains, period_s: float = PERIOD_S) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of `controller_system`: Drake's Linearize of `controller_law`, cached per gains and period
    (the poles over the ROM build thousands of loops with the same two controllers); copies, safe to modify."""
    return tuple(m.copy() for m in _controller_matrices(check_gains(gains), float(period_s)))


def controller_law(gains: ImpedanceGains, period_s: float = PERIOD_S):
    """The control law of Fig. 15 as a discrete SymbolicVectorSystem (see controller_system)."""
    from pydrake.symbolic import MakeVectorVariable
    from pydrake.systems.primitives import SymbolicVectorSystem

    check_gains(gains)
    T = _check("controller period (s)", period_s)
    f, Da, Dr, vr = MakeVectorVariable(4, "u")
    I, e_prev, Da_prev = MakeVectorVariable(3, "z")
    v_est = (Da - Da_prev) / T
    f_ref = gains.K_v * (Dr - Da) + gains.B_v * (vr - v_est)
    e = f_ref - f
    I_next = I + T * e
    F = gains.K_p * e + gains.K_i * I_next + gains.K_d * (e - e_prev) / T
    if gains.force_feedforward:
        F = F + f_ref
    return SymbolicVectorSystem(state=[I, e_prev, Da_prev], input=[f, Da, Dr, vr],
                                dynamics=[I_next, e, Da], output=[F], time_period=T)


def motor_limit_system(axis: SeaAxis):
    """Inputs [F_cmd, D_m'] -> [F applied, F - friction]: force limit, force-speed line, Coulomb friction.

    A small Python VectorSystem, used by `simulate` only with a force-speed line (without one, `_add_motor_limit`
    builds the same numbers from C++ blocks; the tests compare the two). The arithmetic is `available_force`'s
    on Python floats (the same IEEE operations, without numpy's per-call overhead: the integrator calls
    it several times per controller tick).
    """
    from pydrake.systems.framework import VectorSystem

    check_axis(axis)
    F_max, v0, friction = float(axis.force_max_N), axis.no_load_speed_m_s, float(axis.motor_friction_N)

    class MotorLimit(VectorSystem):
        def __init__(self):
            VectorSystem.__init__(self, 2, 2, True)

        def DoCalcVectorOutput(self, context, u, x, y):
            F = float(u[0])
            lim = F_max if v0 is None else F_max * max(1.0 - abs(float(u[1])) / v0, 0.0)
            F = min(max(F, -lim), lim)
            y[0] = F
            y[1] = F - friction * math.tanh(u[1] / FRICTION_SMOOTHING_M_S)

    return MotorLimit()


def _cxx_motor_limit(axis: SeaAxis) -> bool:
    """The motor limit is built of Drake's C++ blocks (no force-speed line: a clamp to +-F_max, and friction)."""
    return axis.no_load_speed_m_s is None


def _cxx_hand() -> bool:
    """The hand impedance is built of Drake's C++ blocks (`_add_hand`; the tests compare it with the Python `Hand`)."""
    return True


def _add_motor_limit(b, axis: SeaAxis, command_port, speed_port) -> tuple:
    """Add the motor limit to builder b; returns its output ports (F applied, F - friction).

    Without a force-speed line it is Drake's C++ Saturation (min(max(F, -F_max), F_max), the same numbers as
    `motor_limit_system`), and with friction `_friction_system` after it: no Python call per integrator stage.
    With a force-speed line: the Python `motor_limit_system`.
    """
    from pydrake.systems.primitives import Demultiplexer, Multiplexer, Saturation

    if _cxx_motor_limit(check_axis(axis)):
        sat = b.AddSystem(Saturation([-float(axis.force_max_N)], [float(axis.force_max_N)]))
        b.Connect(command_port, sat.get_input_port())
        if axis.motor_friction_N == 0.0:
            return sat.get_output_port(), sat.get_output_port()
        fmux = b.AddSystem(Multiplexer([1, 1]))
        b.Connect(sat.get_output_port(), fmux.get_input_port(0))
        b.Connect(speed_port, fmux.get_input_port(1))
        fric = b.AddSystem(_friction_system(float(axis.motor_friction_N)))
        b.Connect(fmux.get_output_port(), fric.get_input_port())
        return sat.get_output_port(), fric.get_output_port()
    limit = b.AddSystem(motor_limit_system(axis))
    lmux = b.AddSystem(Multiplexer([1, 1]))
    b.Connect(command_port, lmux.get_input_port(0))
    b.Connect(speed_port, lmux.get_input_port(1))
    b.Connect(lmux.get_output_port(), limit.get_input_port())
    ldemux = b.AddSystem(Demultiplexer(2, 1))
    b.Connect(limit.get_output_port(), ldemux.get_input_port())
    return ldemux.get_output_port(0), ldemux.get_output_port(1)


def _friction_system(friction_N: float):
    """Inputs [F, D_m'] -> F - friction tanh(D_m' / FRICTION_SMOOTHING_M_S): `motor_limit_system`'s second output,
    as a C++ SymbolicVectorSystem (Drake evaluates the same division, libm tanh, product and difference).

    A SymbolicVectorSystem needs continuous state to sit in a hybrid diagram (it refuses CalcTimeDerivatives
    without): it carries one state that stays 0 (derivative 0; its error estimate is 0, so the integrator's
    error norm, a maximum over the states, and with it every step are those of the diagram without it)."""
    from pydrake.symbolic import Expression, MakeVectorVariable, tanh
    from pydrake.systems.primitives import SymbolicVectorSystem

    F, v = MakeVectorVariable(2, "u")
    (z,) = MakeVectorVariable(1, "z")
    return SymbolicVectorSystem(state=[z], input=[F, v], dynamics=[Expression(0.0)],
                                output=[F - friction_N * tanh(v / FRICTION_SMOOTHING_M_S)])


def available_force(axis: SeaAxis, speed_m_s) -> np.ndarray:
    """The force the motor can give at a speed (N): F_max, or F_max (1 - |v|/v0) clipped at 0."""
    v = np.abs(np.asarray(speed_m_s, float))
    if axis.no_load_speed_m_s is None:
        return np.full_like(v, axis.force_max_N)
    return axis.force_max_N * np.clip(1.0 - v / axis.no_load_speed_m_s, 0.0, None)


# ------------------------------------------------------------------------------ arm-side forces and references


@dataclass(frozen=True)
class Sinusoid:
    """D(t) = offset + amplitude sin(2 pi f t) (m, Hz)."""

    amplitude_m: float
    frequency_hz: float
    offset_m: float = 0.0

    def __post_init__(self):
        _check("sinusoid amplitude (m)", self.amplitude_m, strict=False)
        _check("sinusoid frequency (Hz)", self.frequency_hz)
        _check("sinusoid offset (m)", abs(self.offset_m), strict=False)

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.frequency_hz

    def value(self, t):
        return self.offset_m + self.amplitude_m * np.sin(self.omega * np.asarray(t, float))

    def rate(self, t):
        return self.amplitude_m * self.omega * np.cos(self.omega * np.asarray(t, float))


@dataclass(frozen=True)
class HandMotion:
    """A hand that imposes D_h(t) on the arm side through an impedance (Fig. 19's manual motion).

    F_a = M_a D_h'' + K_h (D_h - D_a) + B_h (D_h' - D_a'); assumed hand impedance 5 N/mm, 100 N s/m.
    """

    motion: Sinusoid
    stiffness_N_per_m: float = 5e3
    damping_Ns_per_m: float = 100.0


@dataclass(frozen=True)
class PeriodicForce:
    """F_a(t) given by samples over one period (s, N), repeated and interpolated linearly (e.g. unbalanced gravity)."""

    t: np.ndarray
    force_N: np.ndarray
    period_s: float

    def __post_init__(self):
        t, F = np.asarray(self.t, float), np.asarray(self.force_N, float)
        if t.ndim != 1 or t.shape != F.shape or len(t) < 2 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(F))):
            raise ExoOptError("periodic arm force: give finite samples t, F of the same length >= 2")
        _check("periodic arm force period (s)", self.period_s)

    def value(self, t):
        return np.interp(np.mod(t, self.period_s), np.asarray(self.t, float), np.asarray(self.force_N, float), period=self.period_s)


def _arm_force_system(axis: SeaAxis, arm_force):
    """Source of F_a: None -> 0, a number -> that constant, a PeriodicForce, a HandMotion -> the hand impedance."""
    from pydrake.systems.framework import VectorSystem
    from pydrake.systems.primitives import ConstantVectorSource

    if arm_force is None or isinstance(arm_force, (int, float)):
        value = float(arm_force or 0.0)
        if not math.isfinite(value):
            raise ExoOptError(f"arm force {arm_force!r} N is not a finite number")
        return ConstantVectorSource([value]), False
    if isinstance(arm_force, PeriodicForce):
        class Series(VectorSystem):
            def __init__(self):
                VectorSystem.__init__(self, 2, 1, False)

            def DoCalcVectorOutput(self, context, u, x, y):
                y[0] = float(arm_force.value(context.get_time()))

        return Series(), True
    if not isinstance(arm_force, HandMotion):
        raise ExoOptError(f"arm force {arm_force!r}: give None, a constant (N), a PeriodicForce or a HandMotion")
    m, h = arm_force.motion, arm_force
    _check("hand stiffness (N/m)", h.stiffness_N_per_m, strict=False), _check("hand damping (N s/m)", h.damping_Ns_per_m, strict=False)

    w, A, off = m.omega, m.amplitude_m, m.offset_m
    Aw, mass, K, B = m.amplitude_m * m.omega, axis.arm_mass_kg, h.stiffness_N_per_m, h.damping_Ns_per_m

    class Hand(VectorSystem):
        def __init__(self):
            VectorSystem.__init__(self, 2, 1, True)

        def DoCalcVectorOutput(self, context, u, x, y):
            # Sinusoid.value / .rate inlined (the same numpy sin/cos and operation order), called per integrator stage
            t = context.get_time()
            Dh, vh, ah = off + A * np.sin(w * t), Aw * np.cos(w * t), -A * w * w * math.sin(w * t)
            y[0] = mass * ah + K * (Dh - u[0]) + B * (vh - u[1])

    return Hand(), True


def _add_hand(b, axis: SeaAxis, hand: HandMotion, plant_output_port):
    """Add `_arm_force_system`'s hand impedance to builder b from Drake's C++ blocks; returns its output port F_a.

    F_a = M_a D_h'' + K_h (D_h - D_a) + B_h (D_h' - D_a') with the Python `Hand`'s operations, in its order, on
    the three entries of one vector: Sine systems give ((A w) w) sin(w t), A sin(w t) and (A w) cos(w t) (libm's
    sin and cos, as numpy's and math's); an Adder adds the offset and -D_a, -D_a' (a selection MatrixGain of the
    plant output: one coefficient -1 per row); a 1 x 3 MatrixGain [-M_a, K_h, B_h] gives
    M_a ((-A w) w) sin + K_h (D_h - D_a) + B_h (D_h' - D_a') (-M_a (((A w) w) sin) is M_a ((-A w) w) sin
    exactly; Eigen's 1 x 3 product multiplies and sums left to right, as Python does: the runs are
    byte-identical, which the tests check). The same numbers as the Python `Hand` without a Python call per
    integrator stage, in few systems (each system costs the simulator about 0.5 us per step;
    tests/test_lan_dynamics_sea.py compares the runs)."""
    from pydrake.systems.primitives import Adder, ConstantVectorSource, MatrixGain, Multiplexer, Sine

    m = hand.motion
    _check("hand stiffness (N/m)", hand.stiffness_N_per_m, strict=False), _check("hand damping (N s/m)", hand.damping_Ns_per_m, strict=False)
    w, A, off = m.omega, m.amplitude_m, m.offset_m
    # one-entry Sines: a Sine of several entries computes them with Eigen's vectorised sin, not libm's
    accel = b.AddSystem(Sine((A * w) * w, w, 0.0, 1, True))
    wave = b.AddSystem(Sine(A, w, 0.0, 1, True))
    hand_mux = b.AddSystem(Multiplexer([1, 1, 1]))  # [((A w) w) sin, A sin, (A w) cos]
    for i, port in enumerate((accel.get_output_port(0), wave.get_output_port(0), wave.get_output_port(1))):
        b.Connect(port, hand_mux.get_input_port(i))
    select = np.zeros((3, 5))
    select[1, 2] = select[2, 3] = -1.0  # -D_a, -D_a' of [D_m, D_m', D_a, D_a', f]
    minus_arm = b.AddSystem(MatrixGain(select))
    b.Connect(plant_output_port, minus_arm.get_input_port())
    terms = [hand_mux.get_output_port()]
    if off != 0.0:  # off + A sin(w t): the sum is the same in either order
        terms.append(b.AddSystem(ConstantVectorSource([0.0, off, 0.0])).get_output_port())
    terms.append(minus_arm.get_output_port())
    inner = b.AddSystem(Adder(len(terms), 3))
    for i, port in enumerate(terms):
        b.Connect(port, inner.get_input_port(i))
    total = b.AddSystem(MatrixGain(np.array([[-axis.arm_mass_kg, hand.stiffness_N_per_m, hand.damping_Ns_per_m]], float)))
    b.Connect(inner.get_output_port(), total.get_input_port())
    return total.get_output_port()


# ------------------------------------------------------------------------------ simulation


@dataclass(frozen=True)
class SeaRun:
    """One simulated run, logged at every controller tick (SI)."""

    axis: SeaAxis
    gains: ImpedanceGains
    t: np.ndarray
    D_ref: np.ndarray
    D_a: np.ndarray
    D_m: np.ndarray
    v_m: np.ndarray
    v_a: np.ndarray
    spring_force: np.ndarray  # f = k x (N)
    F_cmd: np.ndarray  # controller command (N)
    F_motor: np.ndarray  # applied after the limits (N)
    F_arm: np.ndarray  # arm-side input F_a (N)

    @property
    def saturated(self) -> np.ndarray:
        """Samples where a limit cut the command (relative tolerance 1e-9)."""
        return np.abs(self.F_cmd - self.F_motor) > 1e-9 * max(1.0, self.axis.force_max_N)

    def window(self, t0: float):
        return self.t >= t0 - 1e-12

    def tracking_error(self, t0: float = 0.0) -> np.ndarray:
        w = self.window(t0)
        return (self.D_ref - self.D_a)[w]

    def rms(self, x: np.ndarray, t0: float = 0.0) -> float:
        return float(np.sqrt(np.mean(np.asarray(x)[self.window(t0)] ** 2)))


def simulate(axis: SeaAxis, gains: ImpedanceGains, reference: Sinusoid | None, duration_s: float,
             arm_force=None, period_s: float = PERIOD_S, accuracy: float = 1e-8) -> SeaRun:
    """Simulate the closed loop from rest on the reference (initial velocities matched to it).

    reference None: D_ref = 0 (e.g. zero impedance, K_v = B_v = 0, under a HandMotion).
    """
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (ConstantVectorSource, Demultiplexer, LogVectorOutput, Multiplexer, Sine,
                                            ZeroOrderHold)

    check_axis(axis), check_gains(gains)
    dur = _check("duration (s)", duration_s)
    if dur / period_s > 2e6:
        raise ExoOptError(f"duration {dur:g} s is {dur / period_s:.3g} controller ticks; give at most 2e6 ticks (2000 s)")
    # few systems: each costs the simulator about 0.5 us per step (context time and state propagation, events)
    b = DiagramBuilder()
    plant = b.AddSystem(two_inertia_system(axis))
    demux = b.AddSystem(Demultiplexer(5, 1))
    b.Connect(plant.get_output_port(), demux.get_input_port())
    held = _held_controller()
    ctrl = b.AddSystem(held_controller_system(gains, period_s) if held else controller_system(gains, period_s))
    if reference is not None:
        mux = b.AddSystem(Multiplexer([1, 1, 1, 1]))
        ref = b.AddSystem(Sine(reference.amplitude_m, reference.omega, 0.0, 1, True))
        ref_pos = ref.get_output_port(0)
        if reference.offset_m != 0.0:
            from pydrake.systems.primitives import Adder

            off = b.AddSystem(ConstantVectorSource([reference.offset_m]))
            add = b.AddSystem(Adder(2, 1))
            b.Connect(ref.get_output_port(0), add.get_input_port(0))
            b.Connect(off.get_output_port(), add.get_input_port(1))
            ref_pos = add.get_output_port()
        b.Connect(ref_pos, mux.get_input_port(2))
        b.Connect(ref.get_output_port(1), mux.get_input_port(3))
    else:
        mux = b.AddSystem(Multiplexer([1, 1, 2]))
        zero = b.AddSystem(ConstantVectorSource([0.0, 0.0]))
        b.Connect(zero.get_output_port(), mux.get_input_port(2))
    b.Connect(demux.get_output_port(4), mux.get_input_port(0))  # f
    b.Connect(demux.get_output_port(2), mux.get_input_port(1))  # D_a
    b.Connect(mux.get_output_port(), ctrl.get_input_port())
    if held:
        hold = ctrl  # its output is the held command
    else:
        hold = b.AddSystem(ZeroOrderHold(period_s, 1))
        b.Connect(ctrl.get_output_port(), hold.get_input_port())
    applied, to_plant = _add_motor_limit(b, axis, hold.get_output_port(), demux.get_output_port(1))  # D_m'
    if isinstance(arm_force, HandMotion) and _cxx_hand():
        arm_out = _add_hand(b, axis, arm_force, plant.get_output_port())
    else:
        src, needs_state = _arm_force_system(axis, arm_force)
        src = b.AddSystem(src)
        if needs_state:
            amux = b.AddSystem(Multiplexer([1, 1]))
            b.Connect(demux.get_output_port(2), amux.get_input_port(0))
            b.Connect(demux.get_output_port(3), amux.get_input_port(1))
            b.Connect(amux.get_output_port(), src.get_input_port())
        arm_out = src.get_output_port()
    umux = b.AddSystem(Multiplexer([1, 1]))
    b.Connect(to_plant, umux.get_input_port(0))
    b.Connect(arm_out, umux.get_input_port(1))
    b.Connect(umux.get_output_port(), plant.get_input_port())
    # one logger of every logged signal side by side (a Multiplexer copies the values): one publish event per
    # tick instead of five, the same samples; rows 0-4 plant output, 5 command, 6 applied, 7 F - friction,
    # 8-11 controller input [f, D_a, D_ref, D_ref'], 12 F_a
    logged = [plant.get_output_port(), hold.get_output_port(), applied, to_plant, mux.get_output_port(), arm_out]
    everything = b.AddSystem(Multiplexer([port.size() for port in logged]))
    for i, port in enumerate(logged):
        b.Connect(port, everything.get_input_port(i))
    logger = LogVectorOutput(everything.get_output_port(), b, period_s)
    diagram = b.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    if isinstance(arm_force, HandMotion):
        D0, v0 = arm_force.motion.offset_m, arm_force.motion.amplitude_m * arm_force.motion.omega
    elif reference is not None:
        D0, v0 = reference.offset_m, reference.amplitude_m * reference.omega
    else:
        D0, v0 = 0.0, 0.0
    diagram.GetMutableSubsystemContext(plant, ctx).SetContinuousState([D0, v0, D0, v0])
    diagram.GetMutableSubsystemContext(ctrl, ctx).SetDiscreteState([0.0, 0.0, D0 - v0 * period_s] + [0.0] * held)
    integ = sim.get_mutable_integrator()
    integ.set_target_accuracy(accuracy)
    integ.set_maximum_step_size(period_s)
    sim.AdvanceTo(dur)
    log = logger.FindLog(ctx)
    data = log.data()
    Y = data[:5]
    return SeaRun(axis, gains, log.sample_times(), data[10], Y[2], Y[0], Y[1], Y[3], Y[4], data[5], data[6], data[12])


# ------------------------------------------------------------------------------ linear analysis


@dataclass(frozen=True)
class ClosedLoop:
    """Discrete closed loop (period T): x+ = A x + B u, y = C x + D u with u = [D_ref, D_ref', F_a],
    y = [D_m, D_m', D_a, D_a', f, F]; from Drake Linearize of the sampled loop (limits inactive)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    period_s: float

    @functools.cached_property
    def z_poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    @property
    def s_poles(self) -> np.ndarray:
        """Equivalent continuous poles ln(z)/T (rad/s); a pole at z = 0 maps to -inf."""
        return s_of_z(self.z_poles, self.period_s)

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.z_poles)))

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0 - 1e-12

    def response(self, frequency_hz) -> np.ndarray:
        """Steady-state output phasors per unit reference amplitude D_ref = sin(w t): (len(f), 6) complex.

        One batched solve of (z I - A) x = B u over all frequencies (numpy's stacked solve and matmul give
        each frequency the same LAPACK/BLAS result as a loop would)."""
        f = np.atleast_1d(np.asarray(frequency_hz, float))
        w = 2 * math.pi * f
        z = np.exp(1j * w * self.period_s)
        u = np.stack([np.ones_like(w), 1j * w, np.zeros_like(w)], -1).astype(complex)  # sin -> phasor 1; its rate j w
        x = np.linalg.solve(z[:, None, None] * np.eye(self.A.shape[0]) - self.A, np.matmul(self.B, u[..., None]))
        return (np.matmul(self.C, x) + np.matmul(self.D, u[..., None]))[..., 0]


def closed_loop(axis: SeaAxis, gains: ImpedanceGains, period_s: float = PERIOD_S) -> ClosedLoop:
    """The sampled closed loop: Drake's ZOH discretization of the plant (DiscreteTimeApproximation) and
    Drake's Linearize of the controller, joined in feedback here (Drake's Linearize of a Diagram needs a
    single discrete state group, and the loop has two)."""
    check_axis(axis), check_gains(gains)
    Ad, Bd, Cd = _discrete_plant(float(axis.motor_mass_kg), float(axis.arm_mass_kg), float(axis.stiffness_N_per_m),
                                 float(period_s))
    F_x, F_z, F_r, BcSyCd, BcSr, Ac = _controller_feedback(gains, float(period_s), Cd.tobytes())
    nx, nz = Ad.shape[0], Ac.shape[0]
    # the blocks of [[Ad + Bd_F F_x, Bd_F F_z], [Bc Sy Cd, Ac]] etc. (F = F_x x + F_z z + F_r r), written in place
    A = np.empty((nx + nz, nx + nz))
    A[:nx, :nx] = Ad + Bd[:, :1] @ F_x
    A[:nx, nx:] = Bd[:, :1] @ F_z
    A[nx:, :nx] = BcSyCd
    A[nx:, nx:] = Ac
    B = np.zeros((nx + nz, 3))
    B[:nx, :2] = Bd[:, :1] @ F_r
    B[:nx, 2:] = Bd[:, 1:]
    B[nx:, :2] = BcSr
    C = np.zeros((Cd.shape[0] + 1, nx + nz))
    C[:-1, :nx] = Cd
    C[-1:, :nx] = F_x
    C[-1:, nx:] = F_z
    D = np.zeros((Cd.shape[0] + 1, 3))
    D[-1:, :2] = F_r
    return ClosedLoop(A, B, C, D, period_s)


@functools.lru_cache(maxsize=4096)
def _discrete_plant(motor_mass_kg: float, arm_mass_kg: float, stiffness_N_per_m: float, period_s: float) -> tuple:
    """(Ad, Bd, Cd) of Drake's DiscreteTimeApproximation of `two_inertia_system` (read-only), kept per masses,
    stiffness and period: the only inputs of the plant (the force limits and friction act in the loop, not in
    it). The ROM poles build each pose's plant for both readings of Fig. 15, the K_d bisection the same two
    plants 30 times; 4096 entries (under 4 MB) hold the study's ~1,000 poses."""
    from pydrake.systems.analysis import DiscreteTimeApproximation

    plant = DiscreteTimeApproximation(two_inertia_system(SeaAxis("plant", arm_mass_kg, motor_mass_kg, stiffness_N_per_m)),
                                      period_s)
    out = (plant.A(), plant.B(), plant.C())
    for m in out:
        m.setflags(write=False)
    return out


@functools.lru_cache(maxsize=64)
def _controller_feedback(gains: ImpedanceGains, period_s: float, plant_C: bytes) -> tuple:
    """The mass-independent products of `closed_loop` for a controller and the plant's output matrix (its bytes,
    5 x 4): F_x, F_z, F_r, Bc Sy Cd, Bc Sr, Ac (read-only; the poles over the ROM build thousands of loops
    that differ only in the arm mass)."""
    Cd = np.frombuffer(plant_C, float).reshape(5, 4)
    Ac, Bc, Cc, Dc = controller_matrices(gains, period_s)
    Sy = np.zeros((4, 5))  # controller input w = [f, D_a, D_ref, D_ref'] = Sy y + Sr r
    Sy[0, 4] = Sy[1, 2] = 1.0
    Sr = np.zeros((4, 2))
    Sr[2, 0] = Sr[3, 1] = 1.0
    out = (Dc @ Sy @ Cd, Cc, Dc @ Sr, Bc @ Sy @ Cd, Bc @ Sr, Ac)
    for m in out:
        m.setflags(write=False)
    return out


def s_of_z(z, period_s: float) -> np.ndarray:
    """Equivalent continuous poles ln(z)/T (rad/s) of z-plane poles z (any shape); z = 0 maps to -inf."""
    z = np.asarray(z).astype(complex)
    out = np.full(z.shape, -np.inf + 0j)
    nz = np.abs(z) > 0
    out[nz] = np.log(z[nz]) / period_s
    return out


def loop_poles(axis: SeaAxis, gains: ImpedanceGains, arm_masses_kg, period_s: float = PERIOD_S) -> np.ndarray:
    """z-plane poles (len(masses), n) of `closed_loop` for each reflected arm mass (kg): one stacked eigvals
    (LAPACK's geev per matrix, as ClosedLoop.z_poles calls it) over the loops of the masses."""
    A = np.stack([closed_loop(replace(axis, arm_mass_kg=float(m)), gains, period_s).A for m in np.ravel(arm_masses_kg)])
    return np.linalg.eigvals(A)


def periodic_response(cl: ClosedLoop, u: np.ndarray, max_harmonic: int | None = None) -> np.ndarray:
    """Steady periodic outputs (N, 6) of the sampled loop for inputs u (N, 3) = [D_ref, D_ref', F_a] given at
    the N ticks of one period (exact for the linear loop: every DFT harmonic through (zI - A)^-1).
    max_harmonic: keep only the input harmonics up to it (smooth inputs; faster for long periods)."""
    u = np.asarray(u, float)
    if u.ndim != 2 or u.shape[1] != 3 or len(u) < 2 or not np.all(np.isfinite(u)):
        raise ExoOptError("periodic inputs must be finite samples of shape (N >= 2, 3): D_ref, D_ref', F_a")
    N, n = len(u), cl.A.shape[0]
    U = np.fft.rfft(u, axis=0)
    Y = np.zeros((U.shape[0], cl.C.shape[0]), complex)
    k = U.shape[0] if max_harmonic is None else min(U.shape[0], max_harmonic + 1)
    # one stacked solve (LAPACK's gesv per harmonic, as a loop of solves calls it: the same numbers); z and the
    # right-hand sides computed per harmonic exactly as before
    z = np.array([np.exp(2j * math.pi * m / N) for m in range(k)])
    X = np.linalg.solve(z[:, None, None] * np.eye(n) - cl.A, np.stack([cl.B @ U[m] for m in range(k)])[..., None])
    for m in range(k):
        Y[m] = cl.C @ X[m, :, 0] + cl.D @ U[m]
    return np.fft.irfft(Y, n=N, axis=0)


def steady_amplitudes(cl: ClosedLoop, amplitude_m: float, frequency_hz) -> dict[str, np.ndarray]:
    """Steady-state amplitudes for D_ref = A sin(2 pi f t): tracking error, spring force, command, motor speed."""
    R = cl.response(frequency_hz) * amplitude_m
    return {"tracking_error_m": np.abs(amplitude_m - R[:, 2]), "spring_force_N": np.abs(R[:, 4]),
            "motor_force_N": np.abs(R[:, 5]), "motor_speed_m_s": np.abs(R[:, 1]), "phasors": R}


def within_limits(axis: SeaAxis, cl: ClosedLoop, amplitude_m: float, frequency_hz: float, phases: int = 720) -> bool:
    """Steady state of A sin(2 pi f t) stays inside the force limit and force-speed line at every phase."""
    return bool(_within_limits(axis, cl.response(frequency_hz) * amplitude_m, phases)[0])


def _within_limits(axis: SeaAxis, R: np.ndarray, phases: int = 720) -> np.ndarray:
    """Per row of phasors R (n, 6): the steady state stays inside the limits at every phase."""
    ph = _phases(phases)
    F = np.abs((R[:, 5, None] * ph).real)
    if axis.no_load_speed_m_s is None:  # available_force is F_max at every speed: the speeds are not needed
        return np.all(F <= axis.force_max_N, axis=1)
    v = np.abs((R[:, 1, None] * ph).real)
    return np.all(F <= available_force(axis, v), axis=1)


@functools.lru_cache(maxsize=8)
def _phases(phases: int) -> np.ndarray:
    """exp(j phi) at `phases` phases over one period (read-only; the saturation scans ask thousands of times)."""
    ph = np.exp(1j * np.linspace(0, 2 * math.pi, phases, endpoint=False))
    ph.setflags(write=False)
    return ph


def tracked(axis: SeaAxis, cl: ClosedLoop, amplitude_m: float, frequency_hz: float,
            max_error_fraction: float | None = 0.1) -> bool:
    """Inside the limits (within_limits) and, unless max_error_fraction is None, with a steady tracking
    error amplitude of at most that fraction of the amplitude."""
    return bool(tracked_many(axis, cl, amplitude_m, [frequency_hz], max_error_fraction)[0])


def tracked_many(axis: SeaAxis, cl: ClosedLoop, amplitude_m: float, frequencies_hz,
                 max_error_fraction: float | None = 0.1) -> np.ndarray:
    """`tracked` at each of several frequencies (Hz), from one batched frequency response."""
    return _tracked_rows(axis, cl.response(frequencies_hz), amplitude_m, max_error_fraction)


def _tracked_rows(axis: SeaAxis, R: np.ndarray, amplitude_m, max_error_fraction: float | None) -> np.ndarray:
    """tracked_many's test on phasors R (n, 6) per unit amplitude at amplitude_m (m; a number or one per row)."""
    ok = _within_limits(axis, R * amplitude_m)
    if max_error_fraction is not None:
        ok &= ~(np.abs(1.0 - R[:, 2]) > max_error_fraction)
    return ok


SATURATION_GRID = 160  # log-spaced frequencies of saturation_frequency's scan


def saturation_frequency(axis: SeaAxis, gains: ImpedanceGains, amplitude_m: float, f_lo: float = 0.01,
                         f_hi: float = 20.0, cl: ClosedLoop | None = None, max_error_fraction: float | None = 0.1) -> float:
    """Highest frequency (Hz) in [f_lo, f_hi] up to which A sin(2 pi f t) is tracked without hitting a limit
    (steady state of the linear loop). What is checked: every frequency of a SATURATION_GRID-point log grid from
    f_lo below the result, then 40 bisection steps inside the first failing grid interval; a failure between two
    grid points that both pass is not seen (for the study's loops a 400,001-point grid finds none below any
    result, and tests/test_lan_dynamics_sea.py checks 20,001 points). With max_error_fraction (default 10 %), a
    frequency whose steady error exceeds that fraction of the amplitude is not tracked either. f_hi: tracked at
    every grid frequency up to f_hi; 0.0: not even at f_lo."""
    a = _check("amplitude (m)", amplitude_m)
    cl = cl or closed_loop(axis, gains)
    if not cl.stable:
        raise ExoOptError(f"{axis.name}: the closed loop with gains {gains.as_table4()} is unstable "
                          f"(spectral radius {cl.spectral_radius:.4f}); no saturation frequency exists")
    grid = np.geomspace(f_lo, f_hi, SATURATION_GRID)
    ok = tracked_many(axis, cl, a, grid, max_error_fraction)
    if not ok[0]:
        return 0.0
    if ok.all():
        return float(f_hi)
    i = int(np.argmin(ok))  # first failing grid point
    lo, hi = grid[i - 1], grid[i]
    for _ in range(40):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if tracked(axis, cl, a, mid, max_error_fraction) else (lo, mid)
    return float(lo)


def saturation_frequencies(axis: SeaAxis, gains: ImpedanceGains, amplitudes_m, f_lo: float = 0.01, f_hi: float = 20.0,
                           cl: ClosedLoop | None = None, max_error_fraction: float | None = 0.1) -> list[float]:
    """`saturation_frequency` at each amplitude (m), the bisections run side by side: one frequency response of
    the grid for all amplitudes and one per bisection step for every amplitude still bisecting (a stacked
    response computes each frequency as a response of that frequency alone: the same numbers, tested)."""
    amps = [_check("amplitude (m)", a) for a in amplitudes_m]
    cl = cl or closed_loop(axis, gains)
    if not cl.stable:
        raise ExoOptError(f"{axis.name}: the closed loop with gains {gains.as_table4()} is unstable "
                          f"(spectral radius {cl.spectral_radius:.4f}); no saturation frequency exists")

    def ok_rows(R, a):  # tracked_many's test on phasors R (per unit amplitude) at amplitudes a (a number or per row)
        return _tracked_rows(axis, R, a, max_error_fraction)

    grid = np.geomspace(f_lo, f_hi, SATURATION_GRID)
    R = cl.response(grid)
    out, bracket = [0.0] * len(amps), {}
    for k, a in enumerate(amps):
        ok = ok_rows(R, a)
        if not ok[0]:
            out[k] = 0.0
        elif ok.all():
            out[k] = float(f_hi)
        else:
            i = int(np.argmin(ok))  # first failing grid point
            bracket[k] = [grid[i - 1], grid[i]]
    if bracket:
        active = np.array([amps[k] for k in bracket])[:, None]
        for _ in range(40):
            mids = [math.sqrt(lo * hi) for lo, hi in bracket.values()]
            ok = ok_rows(cl.response(mids), active)
            for j, b in enumerate(bracket.values()):
                b[:] = (mids[j], b[1]) if ok[j] else (b[0], mids[j])
        for k, (lo, _) in bracket.items():
            out[k] = float(lo)
    return out


def with_arm_mass(axis: SeaAxis, mass_kg: float) -> SeaAxis:
    return replace(axis, arm_mass_kg=float(mass_kg))
