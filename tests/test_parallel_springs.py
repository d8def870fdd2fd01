"""Parallel springs (exo_opt.springs.parallel) on a 1-DOF pendulum: closed forms, exact balance, limits.

The pendulum: a point mass m at distance l below a revolute joint about y (q = 0 hanging), so its
holding torque is m g l sin q and its inertia about the joint m l² (+ the small inertia we give the link).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from exo_opt.design import load_design
from exo_opt.errors import ExoOptError

M, L, G = 1.5, 0.4, 9.81
I_LINK = 1e-4  # kg·m², the link's own inertia about its CoM (y axis), so Drake accepts it as a rigid body

URDF = f"""<?xml version="1.0"?>
<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 -{L}"/><mass value="{M}"/>
      <inertia ixx="{I_LINK}" ixy="0" ixz="0" iyy="{I_LINK}" iyz="0" izz="{I_LINK}"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="100" velocity="10"/>
  </joint>
</robot>
"""

BASE = """
[model]
file = "pendulum.urdf"
weld = ["base"]

[[actuators]]
joint = "hinge"
label = "h"
mass_kg = 0.0

[[motions]]
name = "swing"
duration_s = 2.0
start_deg = {{ hinge = 10 }}
end_deg = {{ hinge = 100 }}
{springs}
"""


def design_with(tmp_path, springs: str = ""):
    (tmp_path / "pendulum.urdf").write_text(URDF)
    f = tmp_path / "pendulum.toml"
    f.write_text(BASE.format(springs=springs))
    return load_design(f)


def test_torsion_fit_matches_the_closed_form_first_harmonic(tmp_path):
    """Least squares over q uniform on [q_c - A, q_c + A] gives the closed form of
    pendulum_torsion_optimum (the spring that matches gravity's first harmonic about q_c)."""
    from exo_opt.pipeline import static_torques
    from exo_opt.springs.parallel import fit_coefficients, pendulum_torsion_optimum, torsion_from_coefficients

    d = design_with(tmp_path)
    qc, A = math.radians(125), math.radians(30)  # above the horizontal: cos q_c < 0, so k > 0
    q = np.linspace(qc - A, qc + A, 4001)
    tau = static_torques(d, q[:, None])[:, 0]
    assert np.allclose(tau, M * G * L * np.sin(q), atol=1e-9)  # the model is the pendulum we think it is
    # "time" uniform in q: the mean square over the motion is the mean over the range
    k, theta0 = torsion_from_coefficients(fit_coefficients("torsion", [(q, q, tau)], lower=(0, -np.inf)))
    k_ref, theta_ref = pendulum_torsion_optimum(M, G, L, qc, A)
    # trapezoid quadrature on 4001 points: relative error O(h²) ~ 1e-7
    assert k == pytest.approx(k_ref, rel=1e-6)
    assert theta0 == pytest.approx(theta_ref, abs=1e-6)
    # small range: the tangent (k -> m g l cos q_c)
    k_small, _ = pendulum_torsion_optimum(M, G, L, qc, 1e-3)
    assert k_small == pytest.approx(-M * G * L * math.cos(qc), rel=1e-6)
    # below the horizontal the best spring is the softest allowed: the bound binds
    q = np.linspace(0.2, 1.2, 2001)
    k_low, _ = torsion_from_coefficients(fit_coefficients("torsion", [(q, q, M * G * L * np.sin(q))],
                                                          lower=(0.5, -np.inf)))
    assert k_low == pytest.approx(0.5, abs=1e-9)


def test_torsion_spring_enters_the_torque_path(tmp_path):
    """torques() = the pendulum's inverse dynamics minus -k (q - theta0), at every sample."""
    from exo_opt.pipeline import torques

    k, neutral = 4.0, -20.0
    d = design_with(tmp_path, f"""
[[springs]]
kind = "torsion"
joint = "h"
stiffness_Nm_per_rad = {k}
neutral_deg = {neutral}
""")
    ts = torques(d, d.motion("swing"), samples=101)
    q, a = ts.q[:, 0], ts.a[:, 0]
    expected = (M * L**2 + I_LINK) * a + M * G * L * np.sin(q) + k * (q - math.radians(neutral))
    assert np.max(np.abs(ts.tau[:, 0] - expected)) < 1e-9


def test_torque_basis_and_sizing_see_the_spring(tmp_path):
    """The sizing bases (batched RNEA) carry the same spring torque as the per-sample path."""
    from exo_opt.actuators.torque_basis import torque_basis
    from exo_opt.pipeline import torques

    spring = """
[[springs]]
kind = "torsion"
joint = "hinge"
stiffness_Nm_per_rad = 3.0
preload_Nm = 1.0
mass_kg = 0.2
"""
    d = design_with(tmp_path, spring)
    b = torque_basis(d, d.motion("swing"), samples=201)
    ts = torques(d, d.motion("swing"), samples=201)
    # the basis holds the output samples and the law's dense grid (sizing verifies on both): compare at the former
    rows = np.searchsorted(b.traj.t, ts.t)
    assert np.array_equal(b.traj.t[rows], ts.t)
    assert np.allclose(b.base[rows], ts.tau, atol=1e-9)  # drive mass 0 (the spring's mass sits at the drive body)
    q = b.traj.q[:, 0]
    # preload 1 N·m at q = 0 is theta0 = 1/3 rad; the spring's 0.2 kg rides at the drive site (the joint origin:
    # no gravity torque, no inertia about the joint for a point mass on the axis)
    expected = (M * L**2 + I_LINK) * b.traj.a[:, 0] + M * G * L * np.sin(q) + 3.0 * (q - 1.0 / 3.0)
    assert np.max(np.abs(b.base[:, 0] - expected)) < 1e-9


def _zfl_design(tmp_path, r_a: float, r_b: float, K: float, extra: str = ""):
    return design_with(tmp_path, f"""
[[springs]]
kind = "zfl"
joint = "hinge"
stiffness_N_per_mm = {K / 1e3}
parent_point_m = [0, 0, {r_a}]
child_point_m = [0, 0, {-r_b}]
{extra}
""")


def test_zero_free_length_spring_balances_the_pendulum_exactly(tmp_path):
    """K r_a r_b = m g l with the parent point above the pivot and the child point on the line to the mass:
    V_s = const + K r_a r_b cos q cancels m g l (1 - cos q) (000_c8f17a81b6bcec40.txt, eqs. (18)-(20)),
    so the static torque is zero at every pose: residual 0 up to rounding."""
    from exo_opt.pipeline import design_inverse_dynamics

    r_a, r_b = 0.05, 0.3
    d = _zfl_design(tmp_path, r_a, r_b, M * G * L / (r_a * r_b))
    model = d.plant()
    q = np.linspace(-3.0, 3.0, 301)[:, None]
    tau = design_inverse_dynamics(d, model, model.new_context(), q, np.zeros_like(q), np.zeros_like(q))
    assert np.max(np.abs(tau)) < 1e-12 * M * G * L * 1e3
    # a 10 % stiffer spring leaves 10 % of gravity's torque, opposite in sign
    d2 = _zfl_design(tmp_path, r_a, r_b, 1.1 * M * G * L / (r_a * r_b))
    tau2 = design_inverse_dynamics(d2, model, model.new_context(), q, np.zeros_like(q), np.zeros_like(q))
    assert np.allclose(tau2[:, 0], -0.1 * M * G * L * np.sin(q[:, 0]), atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(amplitude=st.floats(0.01, 50.0), beta=st.floats(-math.pi, math.pi), K=st.floats(10.0, 1e4))
def test_zfl_points_realise_the_sinusoid(tmp_path_factory, amplitude, beta, K):
    """zfl_points builds attachment points whose spring gives dV/dq = amplitude·sin(q + beta) exactly."""
    from exo_opt.springs.parallel import ParallelSpring, spring_torques, zfl_points

    d = design_with(tmp_path_factory.mktemp("p"))
    model = d.plant()
    ctx = model.new_context()
    P, pa, C, pb = zfl_points(model, ctx, "hinge", K, amplitude, beta)
    s = ParallelSpring("s", "zfl", "hinge", "h", K, parent_body=P, parent_point_m=pa, child_body=C, child_point_m=pb)
    q = np.linspace(-3, 3, 61)[:, None]
    assert np.allclose(-spring_torques([s], model, ctx, q)[:, 0], amplitude * np.sin(q[:, 0] + beta),
                       atol=1e-10 * max(1.0, amplitude))


def test_spring_beyond_its_limits_is_refused(tmp_path):
    """A torsion spring rated for 30 deg deflected 100 deg along the motion is refused, naming the spring,
    the limit and the value reached; a zfl spring beyond its maximum force likewise."""
    from exo_opt.pipeline import torques

    d = design_with(tmp_path, """
[[springs]]
kind = "torsion"
name = "shoulder_coil"
joint = "hinge"
stiffness_Nm_per_rad = 2.0
neutral_deg = 0
max_deflection_deg = 30
""")
    with pytest.raises(ExoOptError, match=r"shoulder_coil.*maximum deflection: 100 deg > 30 deg"):
        torques(d, d.motion("swing"))
    r_a, r_b, K = 0.05, 0.3, M * G * L / (0.05 * 0.3)
    # the largest distance along 10..100 deg is at 10 deg: sqrt(r_a² + r_b² + 2 r_a r_b cos(10°))
    dmax = math.sqrt(r_a**2 + r_b**2 + 2 * r_a * r_b * math.cos(math.radians(10)))
    d = _zfl_design(tmp_path, r_a, r_b, K, f"max_force_N = {0.99 * K * dmax:.6f}")
    with pytest.raises(ExoOptError, match=r"h_zfl at h exceeds its maximum force: .* N > .* N"):
        torques(d, d.motion("swing"))
    d = _zfl_design(tmp_path, r_a, r_b, K, f"max_force_N = {1.01 * K * dmax:.6f}")
    torques(d, d.motion("swing"))  # within the limit: accepted


def test_power_off_equilibrium(tmp_path):
    """Unpowered, a pendulum with a torsion spring settles where m g l sin q = -k (q - theta0)... = its spring
    balance: solved independently by brentq."""
    from scipy.optimize import brentq

    from exo_opt.springs.parallel import power_off_equilibrium

    k, neutral = 10.0, math.radians(80)
    d = design_with(tmp_path, f"""
[[springs]]
kind = "torsion"
joint = "hinge"
stiffness_Nm_per_rad = {k}
neutral_deg = 80
""")
    model = d.plant()
    eq = power_off_equilibrium(d.springs, model, model.new_context(), np.array([math.radians(100)]))
    q_ref = brentq(lambda q: M * G * L * math.sin(q) + k * (q - neutral), 0.0, math.radians(100))
    assert eq["q"][0] == pytest.approx(q_ref, abs=1e-6)
    assert eq["potential_drop_J"] > 0


@pytest.mark.parametrize("text, message", [
    ('kind = "coil"\njoint = "hinge"', "kind: 'coil' is not one of"),
    ('kind = "torsion"\njoint = "nope"', "not an actuated joint"),
    ('kind = "torsion"\njoint = "hinge"\nstiffness_Nm_per_rad = -1', "out of range"),
    ('kind = "torsion"\njoint = "hinge"\nneutral_deg = 1\npreload_Nm = 1', "either neutral_deg"),
    ('kind = "zfl"\njoint = "hinge"\nneutral_deg = 3', "neutral_deg is not a key of a zfl spring"),
    ('kind = "zfl"\njoint = "hinge"\npart = "NOPE"', "no spring 'NOPE'"),
    ('kind = "torsion"\njoint = "hinge"\npart = "LAN-BALANCER"', "is a extension spring"),
    ('kind = "zfl"\njoint = "hinge"\nstiffness_range_N_per_mm = [0, 2]', "together"),
])
def test_bad_spring_tables_are_refused(tmp_path, text, message):
    with pytest.raises(ExoOptError, match=message):
        design_with(tmp_path, "[[springs]]\n" + text)


def test_catalog_row_gives_rate_and_unknown_limits(tmp_path):
    """A design spring from the packaged catalog's 004 balancer: 1.88 N/mm, limits not found (unchecked)."""
    d = design_with(tmp_path, """
[[springs]]
kind = "zfl"
joint = "hinge"
part = "LAN-BALANCER"
parent_point_m = [0, 0, 0.05]
child_point_m = [0, 0, -0.1]
""")
    s = d.springs[0]
    assert s.stiffness == pytest.approx(1880.0) and s.part == "LAN-BALANCER"
    assert math.isinf(s.max_load) and math.isinf(s.max_deflection)


def test_bounded_torsion_fit_against_a_grid():
    """fit_torsion with bounds on k and theta0 (linear in the coefficients): above the horizontal and unbounded
    it is the closed form; below it, with theta0 bounded, no point of a fine (k, theta0) grid does better."""
    from exo_opt.springs.parallel import fit_torsion, pendulum_torsion_optimum

    qc, A = math.radians(125), math.radians(30)
    q = np.linspace(qc - A, qc + A, 2001)
    k, th = fit_torsion([(q, q, M * G * L * np.sin(q))], (0.0, 1e3), (-10.0, 10.0))
    k_ref, th_ref = pendulum_torsion_optimum(M, G, L, qc, A)
    assert k == pytest.approx(k_ref, rel=1e-4) and th == pytest.approx(th_ref, abs=1e-4)
    q = np.linspace(0.2, 1.4, 801)
    tau = M * G * L * np.sin(q)
    k, th = fit_torsion([(q, q, tau)], (0.0, 20.0), (-2 * math.pi, 2 * math.pi))

    def ms(k_, th_):
        r = tau + k_ * (q - th_)
        return float(np.trapezoid(r**2, q))

    best = min(ms(kk, tt) for kk in np.linspace(0, 20, 201) for tt in np.linspace(-2 * math.pi, 2 * math.pi, 201))
    assert ms(k, th) <= best * (1 + 1e-6)
    assert th == pytest.approx(2 * math.pi, abs=1e-6)  # relaxed as far above as allowed: the largest preload
