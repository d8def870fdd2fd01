"""lan arm dynamics through the linkage and reflected masses (seed 004_0ab840ec528ecf37.txt, eqs. (26)-(30))."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from exo_opt.devices.lan import arm_dynamics as ad
from exo_opt.devices.lan import reflected_mass as rm
from exo_opt.devices.lan.arm_dynamics import periodic_derivative
from exo_opt.errors import ExoOptError


@pytest.fixture(scope="module")
def human_map():
    return rm.reflected_mass_map(ad.HUMAN_ARM)


def test_paper_reflected_masses_within_the_averaging_spread(human_map):
    """Sect. 5.1: 37.5 / 95.5 kg "average ... in the range of motion", averaging not stated. Ours, the
    plain mean over the 1 deg grid, lies within its own distance from the grid-free integral mean
    (the tolerance of the study); the plain means tend to the integral mean as the grid refines."""
    spread = rm.averaging_spread(ad.HUMAN_ARM, steps_deg=(1.0, 0.5, 0.25))
    plain = spread["plain_mean_by_step_deg"]
    assert plain["1"] == pytest.approx([human_map.grid_mean("M_ap"), human_map.grid_mean("M_ay")], rel=1e-12)
    for j, seed in enumerate((rm.PAPER_M_AP_KG, rm.PAPER_M_AY_KG)):
        integral = spread["integral_mean"][j]
        # a plain mean -> the integral mean as the step halves (M_ay: 95.33, 94.23, 93.71 -> 93.21 kg)
        errs = [abs(plain[k][j] - integral) for k in ("1", "0.5", "0.25")]
        assert errs[0] > errs[1] > errs[2]
        assert abs(plain["1"][j] - seed) <= abs(plain["1"][j] - integral)
    # the trapezoid integral mean is grid-converged: 1 deg and 0.25 deg agree to 0.1 kg (M_ay ~ 93 kg)
    assert human_map.integral_mean("M_ay") == pytest.approx(spread["integral_mean"][1], abs=0.1)
    # the integral mean of M_ay alone misses 95.5 by more than 2 %: the match needs the 1 deg grid
    assert spread["integral_mean"][1] < 0.98 * rm.PAPER_M_AY_KG
    printed = next(r for r in rm.readings(human_map) if r["inertia"].startswith("printed") and r["average"].startswith("plain"))
    assert printed["M_ap_kg"] == pytest.approx(0.5 * human_map.grid_mean("M_ap"), rel=1e-12)  # the printed 1/2 halves them


def test_reflected_masses_scale_as_m_r2(human_map):
    double = rm.reflected_mass_map(ad.arm_params(2 * 2.44, 0.135), 20, 23)
    base = rm.reflected_mass_map(ad.HUMAN_ARM, 20, 23)
    far = rm.reflected_mass_map(ad.arm_params(2.44, 0.270), 20, 23)
    for which in ("M_ap", "M_ay"):
        assert double.grid_mean(which) == pytest.approx(2 * base.grid_mean(which), rel=1e-12)
        assert double.integral_mean(which) == pytest.approx(2 * base.integral_mean(which), rel=1e-12)
        assert far.grid_mean(which) == pytest.approx(4 * base.grid_mean(which), rel=1e-12)


@pytest.mark.parametrize("pose", [(0.0, 0.0), (0.5, 0.6), (-0.3, -0.6), (1.25, 1.15)])
def test_reflected_mass_is_twice_kinetic_energy_of_fd_velocity(pose):
    # J from the analytic chain, v from central differences of the forward chain (h = 1e-7 m: error ~1e-9)
    M = rm.reflected_mass_at(ad.DUMMY_ARM, *pose)
    ke = rm.kinetic_energy_mass(ad.DUMMY_ARM, *pose)
    assert np.allclose(np.diag(M), ke, rtol=1e-6)
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_gravity_at_rest_is_mgr_cos_theta_y():
    from exo_opt.dynamics import gravity_torques

    for arm in (ad.HUMAN_ARM, ad.DUMMY_ARM):
        ap = ad.arm_plant(arm, True)
        q = np.array([[0.3, -0.5], [-0.2, 0.0], [1.0, 1.1]])
        tau = gravity_torques(ap.plant, ap.context, q)
        assert np.allclose(tau[:, 1], arm.gravity_moment * np.cos(q[:, 1]), atol=1e-12)
        assert np.allclose(tau[:, 0], 0.0, atol=1e-12)  # the pitch axis is vertical


@pytest.mark.parametrize("axis", ["pitch", "yaw"])
def test_work_energy_and_virtual_work_along_a_path(axis):
    from exo_opt.dynamics import energy

    path = ad.sinusoid_path(axis, 0.012, 0.5, samples=256)
    loads = ad.axis_loads(ad.DUMMY_ARM, path, gravity=True)
    ap = ad.arm_plant(ad.DUMMY_ARM, True)
    ke, pe = energy(ap.plant, ap.context, path.theta, path.theta_dot)
    dE = periodic_derivative(ke + pe, path.period_s)
    power_joint = np.sum(loads.Q * path.theta_dot, axis=1)
    scale = np.max(np.abs(power_joint))
    assert np.max(np.abs(power_joint - dE)) < 1e-6 * scale  # work-energy: Q . theta_dot = dE/dt
    power_slider = np.sum(loads.spring_force * path.D_dot, axis=1)  # theta_dot and D_dot differentiated independently
    assert np.max(np.abs(power_slider - power_joint)) < 1e-6 * scale  # virtual work through the linkage


def test_two_inertia_model_needs_the_velocity_terms():
    # eq. (32) keeps M_a D_a'' only; with a posture-dependent M_a the velocity terms are not small
    loads = ad.axis_loads(ad.HUMAN_ARM, ad.sinusoid_path("pitch", 0.015, 0.2), gravity=False)
    diff = np.max(np.abs(loads.spring_force[:, 0] - loads.reflected_model_force[:, 0]))
    assert 0.05 * np.max(np.abs(loads.spring_force[:, 0])) < diff < np.max(np.abs(loads.spring_force[:, 0]))


def test_sea_deflection_and_motor_displacement():
    loads = ad.axis_loads(ad.HUMAN_ARM, ad.sinusoid_path("yaw", 0.01, 0.3), gravity=True)
    assert np.allclose(loads.deflection, loads.spring_force / ad.SEA_STIFFNESS_N_PER_M)
    assert np.allclose(loads.motor_displacement, loads.path.D + loads.deflection)  # eq. (31)


def test_misaligned_aligned_case_and_virtual_work():
    m = ad.misaligned_torques(0.2, 0.3, (0.0, 0.0, 0.0), 150.0, 0.0)
    assert np.allclose(m.J_arm, np.eye(2), atol=1e-8)
    assert np.allclose(m.tau_arm_printed, m.tau_arm_virtual_work, atol=1e-9)  # F_y = 0: tau_2 = 0
    d = (0.05, -0.05, 0.05)
    m = ad.misaligned_torques(math.radians(9.5), math.radians(-7.9), d, 120.0, 200.0)
    rng = np.random.default_rng(1)
    for _ in range(5):
        qd = rng.normal(size=2)
        Q = np.array([m.tau_output[0] * math.cos(m.theta_y), m.tau_output[1]])
        assert m.tau_arm_virtual_work @ (m.J_arm @ qd) == pytest.approx(Q @ qd, rel=1e-9)
    assert np.allclose(m.cuff_force_virtual_work, m.tau_arm_virtual_work / ad.R_A_M)  # eq. (28)
    assert not np.allclose(m.tau_arm_printed, m.tau_arm_virtual_work, atol=1e-3)  # printed eq. (27) drops C_y f3 tau_2


@pytest.mark.parametrize("call,msg", [
    (lambda: ad.arm_params(-1.0, 0.135), "--arm-mass"),
    (lambda: ad.arm_params(0.0, 0.135), "--arm-mass"),
    (lambda: ad.arm_params(2.2250738585e-313, 0.135), "--arm-mass"),  # denormal: Drake could not take its inertia
    (lambda: ad.arm_params(2.44, 1e-9), "--arm-com"),
    (lambda: ad.arm_params(float("nan"), 0.135), "--arm-mass"),
    (lambda: ad.arm_params(2.44, 1000.0), "--arm-com"),
    (lambda: ad.arm_params(2.44, float("inf")), "--arm-com"),
    (lambda: ad.arm_params(2.44, 0.135, -0.01), "--arm-gyration"),
    (lambda: rm.reflected_mass_at(ad.HUMAN_ARM, math.radians(80), 0.0), "outside the ROM"),
    (lambda: rm.reflected_mass_at(ad.HUMAN_ARM, float("nan"), 0.0), "finite"),
    (lambda: ad.sinusoid_path("pitch", 0.05, 0.2), "outside the ROM"),
    (lambda: ad.sinusoid_path("roll", 0.01, 0.2), "axis"),
    (lambda: ad.sinusoid_path("yaw", 0.01, -1.0), "frequency"),
    (lambda: ad.sinusoid_path("yaw", 0.01, 0.2, samples=3), "samples"),
    (lambda: ad.misaligned_torques(math.radians(80), 0.0, (0, 0, 0), 1.0, 1.0), "ROM"),
    (lambda: ad.axis_loads(ad.HUMAN_ARM, ad.sinusoid_path("yaw", 0.01, 0.2), stiffness_N_per_m=-1.0), "stiffness"),
])
def test_bad_inputs(call, msg):
    with pytest.raises(ExoOptError, match=msg):
        call()


@settings(max_examples=15, deadline=None)
@given(m=st.floats(0.3, 15.0), r=st.floats(0.05, 0.4), tp=st.floats(-20, 75), ty=st.floats(-40, 70))
def test_reflected_matrix_positive_and_proportional(m, r, tp, ty):
    unit = rm.reflected_mass_at(ad.arm_params(1.0, 1e-1), math.radians(tp), math.radians(ty))
    M = rm.reflected_mass_at(ad.arm_params(m, r), math.radians(tp), math.radians(ty))
    assert np.allclose(M, unit * m * (r / 0.1) ** 2, rtol=1e-9)
    assert np.all(np.linalg.eigvalsh(M) >= -1e-9 * np.max(np.abs(M)))


def test_cli_json(cli):
    code, out, err = cli("lan-dynamics", "--arm-mass", 2.44, "--arm-com", 135, "--json")
    assert code == 0, err
    r = json.loads(out)
    # the CLI's averages are the 1 deg plain means; the seed within their distance from the integral means
    for k in ("ap", "ay"):
        avg, integral, seed = r[f"M_{k}_avg_kg"], r[f"M_{k}_integral_mean_kg"], getattr(rm, f"PAPER_M_{k.upper()}_KG")
        assert abs(avg - seed) <= abs(avg - integral)
    maps = r["maps"]
    assert len(maps["theta_p_deg"]) == 96 and len(maps["theta_y_deg"]) == 111
    assert np.array(maps["M_ap_kg"]).shape == (96, 111) and np.mean(maps["M_ay_kg"]) == pytest.approx(r["M_ay_avg_kg"])


def test_cli_pose_and_text(cli):
    code, out, err = cli("lan-dynamics", "--arm-mass", 1.86, "--arm-com", 143.4, "--arm-gyration", 82.8, "--grid-step", 5,
                         "--theta-p", 10, "--theta-y", 20)
    assert code == 0, err
    assert "M_ap_avg_kg" in out and "pose mass matrix" in out


@pytest.mark.parametrize("args,msg", [
    (("--arm-mass", -1, "--arm-com", 135), "--arm-mass"),
    (("--arm-mass", 2.44, "--arm-com", "nan"), "--arm-com"),
    (("--arm-mass", 2.44, "--arm-com", 1e6), "--arm-com"),
    (("--arm-mass", 2.44, "--arm-com", 135, "--theta-p", 80, "--theta-y", 0), "outside the ROM"),
    (("--arm-mass", 2.44, "--arm-com", 135, "--theta-p", 10), "both --theta-p and --theta-y"),
    (("--arm-mass", 2.44, "--arm-com", 135, "--grid-step", 0), "--grid-step"),
])
def test_cli_bad_inputs(cli, args, msg):
    code, out, err = cli("lan-dynamics", *args)
    assert code == 2 and msg in err and "Traceback" not in err and out == ""


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(-3.2, 3.2), st.floats(-1.55, 1.55)), min_size=1, max_size=12),
       st.sampled_from(["human", "dummy", "forearm"]))
def test_mass_matrix_per_distinct_theta_y_is_drakes_at_every_pose(poses, which):
    """ad.mass_matrix evaluates Drake once per distinct theta_y at theta_p = 0 (the pitch joint turns the arm
    rigidly about a fixed axis): it must equal Drake's CalcMassMatrix at each pose itself to round-off
    (4e-15 relative to the largest entry, ~18 ulps; 9e-16 is the worst of 9,000 random poses), repeated theta_y included."""
    arm = ad.HUMAN_ARM if which != "dummy" else ad.DUMMY_ARM
    ap = ad.arm_plant(arm, False, ad.Forearm(1.5, 0.12, 0.3, "vertical") if which == "forearm" else None)
    tp = np.array([p for p, _ in poses] * 2)
    ty = np.array([y for _, y in poses] * 2)
    tp[len(poses):] = -tp[len(poses):] + 0.1  # the same theta_y at another theta_p
    M = ad.mass_matrix(ap, tp, ty)
    for i in range(len(tp)):
        q = np.zeros(ap.plant.num_positions())
        q[0], q[1] = tp[i], ty[i]
        ap.plant.SetPositions(ap.context, q)
        ref = ap.plant.CalcMassMatrix(ap.context)[:2, :2]
        assert np.max(np.abs(M[i] - ref)) <= 4e-15 * np.max(np.abs(ref)), (tp[i], ty[i])


def test_axis_loads_kernel_agrees_with_the_compiled_kernel_and_drake():
    """axis_loads runs the reduced tree with the numpy kernel (ID_KERNEL: numba's first call would cost 30x the
    study's work): on the study's three paths, with and without gravity, its torques equal the compiled kernel's
    to 1e-14 and Drake's CalcInverseDynamics per sample to 1e-12 relative to the largest torque."""
    from exo_opt.devices.lan import dynamics_study as ds
    from exo_opt.dynamics import inverse_dynamics

    assert ad.ID_KERNEL == "numpy"
    for path in ds.paths().values():
        for gravity in (False, True):
            ap = ad.arm_plant(ad.DUMMY_ARM, gravity)
            Q = ad.axis_loads(ad.DUMMY_ARM, path, gravity=gravity).Q
            scale = np.max(np.abs(Q))
            compiled = inverse_dynamics(ap.plant, ap.context, path.theta, path.theta_dot, path.theta_ddot, kernel="numba")
            drake = inverse_dynamics(ap.plant, ap.context, path.theta, path.theta_dot, path.theta_ddot, method="drake")
            assert np.max(np.abs(Q - compiled)) <= 1e-14 * scale
            assert np.max(np.abs(Q - drake)) <= 1e-12 * scale


def _bytes_equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_reflected_matrix_pieces_are_the_full_state_path_bit_for_bit():
    """reflected_matrix reads the chain Jacobian from chain_adapter.jacobian_unchecked (the pitch chain once per
    distinct theta_p, no joint angles) and writes J^T M J out (reflected_mass._congruence): the same bytes as
    pose_unchecked's J and np.einsum, NaNs included, on ROM grids, a grid beyond the ROM, a path and one pose;
    _congruence also on random full 2 x 2 stacks (einsum's order is not special to the chain's zero entry)."""
    from exo_opt.devices.lan import chain_adapter as chain
    from exo_opt.devices.lan import mechanism as lan

    design = lan.table2_design()
    path = ad.sinusoid_path("yaw", 0.015, 0.2)
    cases = [lan.rom_grid(96, 111), lan.rom_grid(17, 9, margin_deg=30.0), (path.theta[:, 0], path.theta[:, 1]),
             (np.float64(0.3), np.float64(-0.2)), (np.linspace(-0.3, 1.2, 7)[:, None], np.float64(0.1))]
    plant = ad.arm_plant(ad.HUMAN_ARM, False)
    for tp, ty in cases:
        with np.errstate(all="ignore"):
            ref = chain.pose_unchecked(design, tp, ty).J
            J = chain.jacobian_unchecked(design, tp, ty)
        assert _bytes_equal(J, ref)
        M = rm.mass_matrix(plant, *np.broadcast_arrays(tp, ty))
        assert _bytes_equal(rm._congruence(J, M), np.einsum("...ki,...kl,...lj->...ij", J, M, J))
    assert np.isnan(chain.jacobian_unchecked(design, *lan.rom_grid(17, 9, margin_deg=30.0))).any()
    rng = np.random.default_rng(4)
    A, B = rng.normal(size=(5000, 2, 2)), rng.normal(size=(5000, 2, 2))
    assert _bytes_equal(rm._congruence(A, B), np.einsum("...ki,...kl,...lj->...ij", A, B, A))


def test_nested_averaging_maps_equal_the_maps_computed_alone():
    """averaging_spread takes its 0.5 and 1 deg maps from the 0.25 deg one (subgrids): each map's values and its
    plain and integral means are the separately computed map's bit for bit; a step that is no whole multiple of
    the finest (2.5 deg beside 1 deg) is computed on its own, and 5 deg is again a subgrid of 1 deg."""
    for steps in ((1.0, 0.5, 0.25), (5.0, 2.5, 1.0)):
        maps = rm._nested_maps(ad.HUMAN_ARM, steps)
        assert set(maps) == set(steps)
        for step, m in maps.items():
            alone = rm.reflected_mass_map(ad.HUMAN_ARM, *rm.grid_size(step))
            for f in ("M_ap", "M_ay", "M_apy", "theta_p", "theta_y"):
                assert _bytes_equal(getattr(m, f), getattr(alone, f)), (step, f)
            for w in ("M_ap", "M_ay"):
                assert m.grid_mean(w) == alone.grid_mean(w) and m.integral_mean(w) == alone.integral_mean(w), (step, w)
