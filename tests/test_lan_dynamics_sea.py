"""lan SEA + impedance controller as a Drake Diagram (seed 004_0ab840ec528ecf37.txt, eqs. (31)-(34), Fig. 15, Table 4)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from exo_opt.devices.lan import sea
from exo_opt.errors import ExoOptError

PITCH = sea.SeaAxis("pitch", 37.5)
YAW = sea.SeaAxis("yaw", 95.5)


def test_plant_transfer_matrix_is_eq34():
    ax = PITCH
    k, Mm, Ma = ax.stiffness_N_per_m, ax.motor_mass_kg, ax.arm_mass_kg
    sys = sea.two_inertia_system(ax)
    A, B, C, D = sys.A(), sys.B(), sys.C(), sys.D()
    for s in (0.7j, 3.0 + 20j, -1.0 + 100j):
        G = C @ np.linalg.solve(s * np.eye(4) - A, B) + D  # rows D_m, D_m', D_a, D_a', f; cols F, F_a
        H11 = k / (Mm * Ma * s**4 + k * (Mm + Ma) * s**2)  # eq. (34) as printed
        H21 = Ma * k / (Mm * Ma * s**2 + k * (Mm + Ma))
        H12 = H11 * (Mm * s**2 + k) / k
        H22 = -H21 * Mm / Ma
        assert np.allclose([G[2, 0], G[2, 1], G[4, 0], G[4, 1]], [H11, H12, H21, H22], rtol=1e-10)


def _free_run(F, x0, T=0.5):
    """Plant alone (Drake Simulator), constant motor force F, no arm force, from a spring deflection x0."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    b = DiagramBuilder()
    plant = b.AddSystem(sea.two_inertia_system(PITCH))
    src = b.AddSystem(ConstantVectorSource([F, 0.0]))
    b.Connect(src.get_output_port(), plant.get_input_port())
    log = LogVectorOutput(plant.get_output_port(), b, 1e-3)
    d = b.Build()
    sim = Simulator(d)
    ctx = sim.get_mutable_context()
    d.GetMutableSubsystemContext(plant, ctx).SetContinuousState([x0, 0.0, 0.0, 0.0])
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.AdvanceTo(T)
    y = log.FindLog(ctx).data()
    Dm, vm, Da, va, f = y
    E = 0.5 * PITCH.motor_mass_kg * vm**2 + 0.5 * PITCH.arm_mass_kg * va**2 + 0.5 * f**2 / PITCH.stiffness_N_per_m
    return E, Dm


def test_energy_balance_without_control():
    E, _ = _free_run(0.0, 0.002)
    assert np.max(np.abs(E - E[0])) < 1e-6 * E[0]  # conservative two-inertia system
    E, Dm = _free_run(30.0, 0.0)
    assert np.max(np.abs((E - E[0]) - 30.0 * (Dm - Dm[0]))) < 1e-6 * np.max(E)  # work of the motor force


def test_simulation_matches_the_sampled_loop_steady_state():
    cl = sea.closed_loop(PITCH, sea.TABLE4["pitch"])
    ref = sea.Sinusoid(0.015, 0.5)
    run = sea.simulate(PITCH, sea.TABLE4["pitch"], ref, 4.0)
    lin = sea.steady_amplitudes(cl, 0.015, 0.5)
    w = run.window(2.0)
    # the start transient (integrator from 0) has decayed to < 1 % after 2 s (slowest pole ~ -4 /s)
    assert np.max(np.abs(run.F_cmd[w])) == pytest.approx(lin["motor_force_N"][0], rel=0.01)
    assert np.max(np.abs(run.tracking_error(2.0))) == pytest.approx(lin["tracking_error_m"][0], rel=0.02)


def test_steady_tracking_error_falls_as_frequency_falls():
    for ax, g in ((PITCH, sea.TABLE4["pitch"]), (YAW, sea.TABLE4["yaw"])):
        cl = sea.closed_loop(ax, g)
        err = sea.steady_amplitudes(cl, 0.015, [0.8, 0.4, 0.2, 0.1, 0.05])["tracking_error_m"]
        assert np.all(np.diff(err) < 0) and err[-1] < 1e-3 * 0.015


def test_zero_impedance_keeps_spring_force_near_zero():
    g = sea.TABLE4["yaw"]
    hand = sea.HandMotion(sea.Sinusoid(0.015, 0.6))
    zero = sea.simulate(YAW, sea.ImpedanceGains(0.0, 0.0, g.K_p, g.K_i, g.K_d), None, 2.5, arm_force=hand)
    free = sea.simulate(YAW, sea.ImpedanceGains(0, 0, 0, 0, 0), None, 2.5, arm_force=hand)
    locked = YAW.stiffness_N_per_m * 0.015 / math.sqrt(2)  # RMS spring force if the motor did not move
    assert np.ptp(zero.D_a[zero.window(0.8)]) > 0.025  # the hand really moves the arm (~30 mm peak to peak)
    assert zero.rms(zero.spring_force, 0.8) < 0.5 * free.rms(free.spring_force, 0.8)
    assert zero.rms(zero.spring_force, 0.8) < 0.005 * locked


def test_interaction_force_is_K_v_times_error():
    g = sea.TABLE4["pitch"]
    run = sea.simulate(PITCH, g, None, 3.0, arm_force=25.0)
    assert run.D_a[-1] == pytest.approx(25.0 / g.K_v, rel=1e-4)  # integral action: f = f_ref exactly at rest
    assert run.spring_force[-1] == pytest.approx(-25.0, rel=1e-4)


def test_unstable_gain_set_is_reported():
    g = sea.TABLE4["pitch"]
    assert sea.closed_loop(PITCH, g).stable
    bad = replace(g, K_d=0.0)
    cl = sea.closed_loop(PITCH, bad)
    assert not cl.stable and np.max(cl.s_poles.real[np.isfinite(cl.s_poles.real)]) > 0
    with pytest.raises(ExoOptError, match="unstable"):
        sea.saturation_frequency(PITCH, bad, 0.01)
    # without the force feedforward Table 4 is unstable at a ROM corner's reflected mass (pitch ~ 400 kg)
    assert not sea.closed_loop(replace(PITCH, arm_mass_kg=400.0), replace(g, force_feedforward=False)).stable
    assert sea.closed_loop(replace(PITCH, arm_mass_kg=400.0), g).stable


def test_saturation_frequency_against_simulation():
    ax, g, A = YAW, sea.TABLE4["yaw"], 0.015
    f_sat = sea.saturation_frequency(ax, g, A, max_error_fraction=None)
    assert 0.5 < f_sat < 5.0
    for factor, saturates in ((0.9, False), (1.1, True)):
        f = factor * f_sat
        run = sea.simulate(ax, g, sea.Sinusoid(A, f), 3.0 / f)
        steady = run.window(1.5 / f)
        assert bool(run.saturated[steady].any()) is saturates
    assert sea.saturation_frequency(replace(ax, force_max_N=890.0), g, A, max_error_fraction=None) > f_sat


def test_force_speed_line_is_kept_at_every_sample():
    ax = replace(PITCH, no_load_speed_m_s=0.02)
    run = sea.simulate(ax, sea.TABLE4["pitch"], sea.Sinusoid(0.015, 0.3), 4.0)
    assert run.saturated.any()
    assert np.all(np.abs(run.F_motor) <= sea.available_force(ax, run.v_m) + 1e-9)
    assert np.all(np.abs(run.F_motor) <= ax.force_max_N + 1e-9)


@pytest.mark.parametrize("call,msg", [
    (lambda: sea.two_inertia_system(replace(PITCH, arm_mass_kg=-1.0)), "reflected arm mass"),
    (lambda: sea.two_inertia_system(replace(PITCH, stiffness_N_per_m=float("nan"))), "stiffness"),
    (lambda: sea.closed_loop(PITCH, replace(sea.TABLE4["pitch"], K_p=float("inf"))), "K_p"),
    (lambda: sea.simulate(PITCH, sea.TABLE4["pitch"], None, 0.0), "duration"),
    (lambda: sea.simulate(PITCH, sea.TABLE4["pitch"], None, 1e4), "ticks"),
    (lambda: sea.Sinusoid(0.01, 0.0), "frequency"),
    (lambda: sea.simulate(PITCH, sea.TABLE4["pitch"], None, 0.1, arm_force=float("nan")), "arm force"),
    (lambda: sea.simulate(replace(PITCH, no_load_speed_m_s=0.0), sea.TABLE4["pitch"], None, 0.1), "no-load speed"),
])
def test_bad_inputs(call, msg):
    with pytest.raises(ExoOptError, match=msg):
        call()


def _loop_by_blocks(axis, gains):
    """closed_loop's matrices as np.block writes them (the reference for its in-place assembly)."""
    from pydrake.systems.analysis import DiscreteTimeApproximation

    plant = DiscreteTimeApproximation(sea.two_inertia_system(axis), sea.PERIOD_S)
    Ad, Bd, Cd = plant.A(), plant.B(), plant.C()
    Ac, Bc, Cc, Dc = sea.controller_matrices(gains)
    Sy, Sr = np.zeros((4, 5)), np.zeros((4, 2))
    Sy[0, 4] = Sy[1, 2] = Sr[2, 0] = Sr[3, 1] = 1.0
    nz = Ac.shape[0]
    F_x, F_z, F_r = Dc @ Sy @ Cd, Cc, Dc @ Sr
    A = np.block([[Ad + Bd[:, :1] @ F_x, Bd[:, :1] @ F_z], [Bc @ Sy @ Cd, Ac]])
    B = np.block([[Bd[:, :1] @ F_r, Bd[:, 1:]], [Bc @ Sr, np.zeros((nz, 1))]])
    C = np.block([[Cd, np.zeros((Cd.shape[0], nz))], [F_x, F_z]])
    D = np.vstack([np.zeros((Cd.shape[0], 3)), np.hstack([F_r, np.zeros((1, 1))])])
    return A, B, C, D


@pytest.mark.parametrize("axis_name", ["pitch", "yaw"])
def test_closed_loop_assembly_and_stacked_poles_are_bit_for_bit(axis_name):
    """closed_loop writes its blocks in place with the mass-independent products kept per controller; the
    ROM poles take one stacked eigvals over many masses (sea.loop_poles): both give exactly the numbers of
    np.block and of each loop's own z_poles, with and without the force feedforward."""
    masses = [0.5, 13.07, 37.5, 95.5, 474.6, 3872.2]
    for ff in (True, False):
        g = replace(sea.TABLE4[axis_name], force_feedforward=ff)
        for m in masses:
            axis = sea.SeaAxis(axis_name, m)
            cl = sea.closed_loop(axis, g)
            for got, ref in zip((cl.A, cl.B, cl.C, cl.D), _loop_by_blocks(axis, g)):
                assert got.shape == ref.shape and got.tobytes() == ref.tobytes()
        z = sea.loop_poles(sea.SeaAxis(axis_name, 1.0), g, masses)
        for row, m in zip(z, masses):
            own = sea.closed_loop(sea.SeaAxis(axis_name, m), g).z_poles.astype(complex)
            assert row.astype(complex).tobytes() == own.tobytes(), m


def test_periodic_response_stacked_solve_equals_one_solve_per_harmonic():
    """periodic_response solves every kept harmonic in one stacked call: the same numbers, bit for bit, as
    one np.linalg.solve per harmonic (the loop it replaced), with and without max_harmonic."""
    cl = sea.closed_loop(sea.SeaAxis("yaw", 80.0, no_load_speed_m_s=0.05), sea.TABLE4["yaw"])
    rng = np.random.default_rng(3)
    for N, kmax in ((400, None), (5000, 64), (64, 3)):
        u = rng.normal(size=(N, 3))
        U = np.fft.rfft(u, axis=0)
        Y = np.zeros((U.shape[0], cl.C.shape[0]), complex)
        n = cl.A.shape[0]
        for m in range(U.shape[0] if kmax is None else min(U.shape[0], kmax + 1)):
            z = np.exp(2j * math.pi * m / N)
            Y[m] = cl.C @ np.linalg.solve(z * np.eye(n) - cl.A, cl.B @ U[m]) + cl.D @ U[m]
        ref = np.fft.irfft(Y, n=N, axis=0)
        assert sea.periodic_response(cl, u, max_harmonic=kmax).tobytes() == ref.tobytes(), (N, kmax)


def test_saturation_frequencies_side_by_side_equal_one_bisection_each():
    """sea.saturation_frequencies runs the amplitudes' bisections side by side: each result equals
    saturation_frequency's for that amplitude exactly, with and without the error criterion, with a
    force-speed line, and at both ends (0.0: not even at f_lo; f_hi: tracked throughout)."""
    amps = [0.5e-3, 2e-3, 6e-3, 15e-3, 25e-3, 0.2]
    seen = set()
    for axis_name in ("pitch", "yaw"):
        g = sea.TABLE4[axis_name]
        for force, v0 in ((220.0, None), (890.0, None), (220.0, 0.05), (220.0, 0.005), (1e9, None)):
            axis = sea.SeaAxis(axis_name, 40.0, force_max_N=force, no_load_speed_m_s=v0)
            cl = sea.closed_loop(axis, g)
            for mef in (0.1, None):
                got = sea.saturation_frequencies(axis, g, amps, cl=cl, max_error_fraction=mef)
                ref = [sea.saturation_frequency(axis, g, a, cl=cl, max_error_fraction=mef) for a in amps]
                assert got == ref, (axis_name, force, v0, mef)
                seen.update("zero" if f == 0.0 else "top" if f == 20.0 else "bisected" for f in got)
    assert seen == {"zero", "top", "bisected"}
    with pytest.raises(ExoOptError, match="amplitude"):
        sea.saturation_frequencies(sea.SeaAxis("pitch", 40.0), sea.TABLE4["pitch"], [1e-3, -1e-3])


_RUN_FIELDS = ("t", "D_ref", "D_a", "D_m", "v_m", "v_a", "spring_force", "F_cmd", "F_motor", "F_arm")


@pytest.mark.parametrize("friction,offset,gains", [
    (0.0, 0.0, "zero impedance"), (5.0, 0.0, "zero impedance"), (10.0, 0.004, "table 4"), (0.0, -0.003, "motor free"),
])
def test_cxx_hand_and_friction_simulate_like_the_python_systems(monkeypatch, friction, offset, gains):
    """Fig. 19-style runs: the hand impedance built of Drake's C++ blocks (sea._add_hand) and the friction as a
    SymbolicVectorSystem give the trajectories of the Python Hand and MotorLimit bit for bit (the same IEEE
    operations in the same order, libm's sin, cos and tanh): the integrator takes the same steps. With an offset
    the hand adds a constant, a reference runs beside the hand in the Table 4 case."""
    g = sea.TABLE4["yaw"]
    gains = {"zero impedance": sea.ImpedanceGains(0.0, 0.0, g.K_p, g.K_i, g.K_d), "table 4": g,
             "motor free": sea.ImpedanceGains(0, 0, 0, 0, 0)}[gains]
    axis = replace(YAW, motor_friction_N=friction)
    hand = sea.HandMotion(sea.Sinusoid(0.015, 0.6, offset), stiffness_N_per_m=4e3, damping_Ns_per_m=80.0)
    ref = sea.Sinusoid(0.01, 0.4) if gains is g else None
    fast = sea.simulate(axis, gains, ref, 0.9, arm_force=hand)
    monkeypatch.setattr(sea, "_cxx_hand", lambda: False)
    monkeypatch.setattr(sea, "_cxx_motor_limit", lambda axis: False)
    slow = sea.simulate(axis, gains, ref, 0.9, arm_force=hand)
    assert np.ptp(fast.F_arm) > 1.0  # the hand really pushes
    for name in _RUN_FIELDS:
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), name


def test_friction_system_is_motor_limits_second_output():
    """sea._friction_system at random forces and speeds (around the 1 mm/s smoothing and far from it) equals the
    Python MotorLimit's F - friction tanh(v / 1 mm/s) bit for bit, and its state stays 0 (derivative 0)."""
    rng = np.random.default_rng(7)
    for friction in (0.5, 5.0, 10.0):
        fric = sea._friction_system(friction)
        py = sea.motor_limit_system(replace(PITCH, motor_friction_N=friction, force_max_N=1e9))
        cf, cp = fric.CreateDefaultContext(), py.CreateDefaultContext()
        assert fric.EvalTimeDerivatives(cf).CopyToVector().tolist() == [0.0]
        for F, v in zip(rng.uniform(-300, 300, 300), np.concatenate([rng.normal(0, 2e-3, 200), rng.normal(0, 0.2, 100)])):
            fric.get_input_port().FixValue(cf, [F, v])
            py.get_input_port().FixValue(cp, [F, v])
            assert fric.get_output_port().Eval(cf)[0] == py.get_output_port().Eval(cp)[1]


def test_study_saturation_frequencies_hold_at_every_lower_frequency_of_a_dense_grid():
    """saturation_frequency checks a 160-point log grid and bisects the first failing interval, so the README's
    "inside the force limit at every lower frequency" rests on the grid's gaps: for the study's own loops (both
    axes, both Haydon motors, the study's amplitudes, with and without the 10 % error criterion, and the
    tracking limit) every frequency of a 20,001-point log grid below each result is tracked too (ratio 1.0004
    between neighbours, 125 per gap of the scan), and the first dense failure lies at most 1e-3 above it."""
    from exo_opt.devices.lan import arm_dynamics as ad
    from exo_opt.devices.lan import dynamics_study as ds

    p = ds.paths()
    masses = {k: ds.path_mean_mass(ad.DUMMY_ARM, p[k]) for k in ("pitch 0.2 Hz", "yaw 0.2 Hz")}
    amps = np.array([2.0, 4.0, 6.0, 10.0, 15.0, 20.0, 25.0]) * 1e-3
    dense = np.geomspace(0.01, 20.0, 20001)
    cases = 0
    for axis, key in (("pitch", "pitch 0.2 Hz"), ("yaw", "yaw 0.2 Hz")):
        j = 0 if axis == "pitch" else 1
        for force, a_list, criteria in [(f, amps, (0.1, None)) for f in ds.HAYDON_FORCES_N.values()] + [(1e9, amps[:1], (0.1,))]:
            ax = ds._axis(axis, masses[key][j], force)
            cl = sea.closed_loop(ax, sea.TABLE4[axis])
            R = cl.response(dense)
            for mef in criteria:
                for a, f in zip(a_list, sea.saturation_frequencies(ax, sea.TABLE4[axis], a_list, cl=cl, max_error_fraction=mef)):
                    ok = sea._tracked_rows(ax, R, a, mef)
                    assert np.all(ok[dense < f]), (axis, force, a, mef, f)
                    if f < 20.0:
                        first = dense[np.argmin(ok)]
                        assert f <= first <= f * (1 + 1e-3), (axis, force, a, mef, f, first)  # within one dense step (1.0004)
                    cases += 1
    assert cases == 2 * (2 * 2 * 7 + 1)


@pytest.mark.parametrize("case", ["fig18 pitch", "fig19 yaw friction 10 N", "push", "offset reference"])
def test_held_controller_simulates_like_the_controller_and_a_zero_order_hold(monkeypatch, case):
    """simulate's controller with its hold as one discrete LinearSystem (sea.held_controller_system: state [z, h],
    h+ = C z + D u) against Drake's ZeroOrderHold after controller_system: every logged signal bit for bit (the
    extra terms of the merged system are exact zeros; the hold samples the command from the state before the
    tick's update, as Drake evaluates simultaneous updates), tracking, zero impedance with friction, a push."""
    g = sea.TABLE4["pitch" if "pitch" in case else "yaw"]
    ax = PITCH if "pitch" in case else YAW
    kwargs = {}
    if case == "fig18 pitch":
        args = (g, sea.Sinusoid(0.015, 0.2), 1.2)
    elif case == "offset reference":
        args = (g, sea.Sinusoid(0.01, 0.4, 0.003), 0.8)
    elif case == "push":
        args, kwargs = (g, None, 0.8), {"arm_force": 20.0}
    else:
        ax = replace(YAW, motor_friction_N=10.0)
        args = (sea.ImpedanceGains(0.0, 0.0, g.K_p, g.K_i, g.K_d), None, 0.8)
        kwargs = {"arm_force": sea.HandMotion(sea.Sinusoid(0.015, 0.6))}
    fast = sea.simulate(ax, *args, **kwargs)
    monkeypatch.setattr(sea, "_held_controller", lambda: False)
    slow = sea.simulate(ax, *args, **kwargs)
    assert np.ptp(fast.F_cmd) > 1.0  # the controller really commands
    for name in _RUN_FIELDS:
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), name
