"""Single-joint drive selection: hand-computed checks, thermal model, exactness, brute force, constraints."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from exo_opt.actuators.catalog import PAPER_CATALOG, load_catalog
from exo_opt.actuators.drive import Drive, DriveAssumptions, DriveConstraints, drive_arrays
from exo_opt.actuators.select import (
    COPPER_ALPHA, MARGIN_CHECKS, MARGIN_TOL, JointMotion, candidate, evaluate, joint_requirement, rank, select_drive,
)
from exo_opt.actuators.synthetic import synthetic_catalog
from exo_opt.errors import ExoOptError

from test_catalog import MINIMAL, write

# every selection quantity is a float64 closed form, an envelope or a hull maximum: round-off only
F32 = 1e-12


@pytest.fixture(scope="module")
def syn():
    return drive_arrays(synthetic_catalog())


@pytest.fixture(scope="module")
def paper():
    # the seed's maxon file alone, kept whole (its drives lack motor masses: a catalog would exclude them)
    return drive_arrays(load_catalog(PAPER_CATALOG), exclude_unknown=False)


@pytest.fixture(scope="module")
def packaged():
    return drive_arrays(load_catalog())


def cosine_motion(name="v1", amp=1.0, T=2.0, S=2000, g=3.0, inertia=0.5):
    """A rest-to-rest cosine move with a gravity-like load, τ = g·cos q + I·q̈."""
    t = np.linspace(0, T, S)
    q = amp * (1 - np.cos(np.pi * t / T)) / 2
    qd = amp * np.pi / T / 2 * np.sin(np.pi * t / T)
    qdd = amp * (np.pi / T) ** 2 / 2 * np.cos(np.pi * t / T)
    return JointMotion(name, t, g * np.cos(q) + inertia * qdd, qd, qdd)


def one(tmp_path):
    return drive_arrays(load_catalog(write(tmp_path, MINIMAL)))


def test_requirements_hand_computed(tmp_path):
    A = one(tmp_path)  # 50:1, η 0.75, J = 100 g·cm² -> a = 1e-5*2500 = 0.025 kg·m²
    a = 100e-7 * 50**2
    t = np.linspace(0, 1, 1001)
    # τ = 0, constant q̈ = 4 rad/s²: the requirement is the drive's own inertia torque a·q̈
    r = joint_requirement("j", [JointMotion("m", t, 0 * t, 0 * t, 4 + 0 * t)])
    ev = evaluate(A, r)
    assert ev.peak_required[0] == pytest.approx(a * 4, rel=F32)
    assert ev.rms_required[0] == pytest.approx(a * 4, rel=1e-12)
    # τ = sin over one period: RMS 1/√2 (trapezoid on 1001 samples: error < 1e-6)
    r = joint_requirement("j", [JointMotion("m", t, np.sin(2 * np.pi * t), 0 * t, 0 * t)])
    assert r.rms_torque == pytest.approx(1 / np.sqrt(2), rel=1e-6)
    # speed–torque line: |q̇| = ω0_out/4, |τ| = τs_out/4 -> usage 0.5, margin 0.5
    w0 = 4000 * 2 * np.pi / 60 / 50
    ts = 0.3 * 50 * 0.75
    r = joint_requirement("j", [JointMotion("m", t, ts / 4 + 0 * t, w0 / 4 + 0 * t, 0 * t)])
    ev = evaluate(A, r)
    assert ev.line_usage[0] == pytest.approx(0.5, rel=F32)
    assert ev.margins["speed_torque_line"][0] == pytest.approx(0.5, rel=F32)
    assert ev.margins["peak_speed"][0] == pytest.approx(1 - (w0 / 4) / w0, rel=1e-12)
    # continuous = min(50 mNm·50·0.75, 2 N·m) = 1.875 N·m
    assert ev.margins["rms_torque"][0] == pytest.approx(1 - (ts / 4) / 1.875, rel=1e-12)


@pytest.mark.parametrize("ambient", [25.0, 40.0])
def test_thermal_against_fixed_point_iteration(tmp_path, ambient):
    A = one(tmp_path)
    tau0 = 1.2  # N·m constant, q̈ = 0
    t = np.linspace(0, 1, 11)
    ev = evaluate(A, joint_requirement("j", [JointMotion("m", t, tau0 + 0 * t, 0 * t, 0 * t)]), ambient_C=ambient)
    # by hand: I = τ/(k_t·N·η) = 1.2/(0.05·50·0.75) = 0.64 A; R25 = 2 Ω; R_th = 4 + 6 K/W
    current = tau0 / (0.05 * 50 * 0.75)
    assert current == pytest.approx(0.64)
    temp = ambient
    for _ in range(200):  # independent fixed-point iteration T = T_a + I²R(T)R_th
        temp = ambient + current**2 * 2.0 * (1 + COPPER_ALPHA * (temp - 25.0)) * 10.0
    assert ev.winding_temperature_C[0] == pytest.approx(temp, rel=1e-10)
    # the thermal torque limit heats the winding exactly to 125 °C
    lim = ev.thermal_torque[0]
    i_lim = lim / (0.05 * 50 * 0.75)
    assert ambient + i_lim**2 * 2.0 * (1 + COPPER_ALPHA * 100.0) * 10.0 == pytest.approx(125.0, rel=1e-10)
    assert ev.margins["thermal"][0] == pytest.approx(1 - tau0 / lim, rel=1e-12)


def test_thermal_runaway_is_infeasible_not_nan(tmp_path):
    A = one(tmp_path)
    t = np.linspace(0, 1, 11)
    # α·I²R·R_th ≥ 1 needs I ≥ sqrt(1/(0.0039·2·10)) = 3.58 A, i.e. τ ≥ 6.7 N·m
    ev = evaluate(A, joint_requirement("j", [JointMotion("m", t, 8 + 0 * t, 0 * t, 0 * t)]))
    assert np.isinf(ev.winding_temperature_C[0]) and np.isfinite(ev.margins["thermal"][0])
    assert ev.margins["thermal"][0] < 0 and ev.failed[0]


def test_evaluate_matches_brute_force(syn):
    motions = [cosine_motion("v1"), cosine_motion("v2", amp=1.5, T=1.0, S=700, g=2.0)]
    r = joint_requirement("z5", motions)
    ev = evaluate(syn, r)
    a = syn.reflected_inertia[:, None]
    peak = np.max([np.abs(m.tau + a * m.qdd).max(axis=1) for m in motions], axis=0)
    usage = np.max([(np.abs(m.qd) / syn.no_load_speed_out[:, None]
                     + np.abs(m.tau + a * m.qdd) / syn.stall_torque_out[:, None]).max(axis=1) for m in motions], axis=0)

    def rms(m):
        x = (m.tau + a * m.qdd) ** 2
        return np.sqrt(np.trapezoid(x, m.t, axis=1) / (m.t[-1] - m.t[0]))

    assert np.allclose(ev.peak_required, peak, rtol=F32)
    assert np.allclose(ev.line_usage, usage, rtol=F32)
    assert np.allclose(ev.rms_required, np.max([rms(m) for m in motions], axis=0), rtol=1e-10)
    # pruning changes nothing about feasibility or the margins of feasible drives
    evp = evaluate(syn, r, prune=True)
    assert (evp.feasible() == ev.feasible()).all() and ev.feasible().any() and (~ev.feasible()).any()
    f = ev.feasible()
    assert np.array_equal(evp.margin[f], ev.margin[f])


def test_lightest_feasible_and_top_n_ordering(syn):
    r = joint_requirement("z5", [cosine_motion()])
    s = select_drive(syn, r, top=10)
    ev = evaluate(syn, r)
    f = ev.feasible()
    assert s.best.mass_kg == pytest.approx(ev.mass[f].min(), rel=1e-12)
    masses = [c.mass_kg for c in s.candidates]
    assert masses == sorted(masses)
    for c1, c2 in zip(s.candidates, s.candidates[1:]):
        if c1.mass_kg == c2.mass_kg:
            assert c1.margin >= c2.margin
    b = s.best
    assert b.feasible and b.margin >= -MARGIN_TOL and not b.unverified
    assert b.peak_required_Nm <= b.peak_available_Nm and b.rms_required_Nm <= b.continuous_available_Nm
    assert b.speed_required_rad_s <= b.speed_available_rad_s


def test_ties_broken_by_margin(tmp_path):
    # two gearheads of equal mass, ratios 50 and 60: the one with the larger margin wins
    g2 = MINIMAL.split("[[gearhead]]", 1)[1].replace('id = "G1"', 'id = "G2"').replace(
        'ratio = { value = 50, unit = "1" }', 'ratio = { value = 60, unit = "1" }')
    A = drive_arrays(load_catalog(write(tmp_path, MINIMAL + "[[gearhead]]" + g2)))
    t = np.linspace(0, 1, 101)
    r = joint_requirement("j", [JointMotion("m", t, 1.0 + 0 * t, 0.1 + 0 * t, 0 * t)])
    s = select_drive(A, r, top=2)
    ev = evaluate(A, r)
    assert ev.mass[0] == ev.mass[1]
    assert s.best.index == int(np.argmax(ev.margin)) and s.candidates[1].margin <= s.best.margin


@pytest.mark.parametrize("scale_acc", [True, False])
def test_monotone_larger_requirement_never_weaker_drive(syn, scale_acc):
    base = cosine_motion(inertia=0.3)
    prev_feasible, prev = None, None
    for k in (0.5, 1.0, 1.5, 2.0, 3.0, 4.0):
        qdd = base.qdd * k if scale_acc else 0 * base.qdd  # k·(τ + a·q̈) or τ·k with q̈ = 0
        m = JointMotion("v", base.t, base.tau * k, base.qd, qdd)
        r = joint_requirement("z4", [m])
        feas = evaluate(syn, r).feasible()
        s = select_drive(syn, r)
        if prev_feasible is not None:
            assert not (feas & ~prev_feasible).any()  # feasible sets are nested
            assert s.best.mass_kg >= prev.best.mass_kg
            assert s.best.continuous_available_Nm >= prev.best.rms_required_Nm
            assert s.best.peak_available_Nm >= prev.best.peak_required_Nm
        prev_feasible, prev = feas, s


def test_several_motions_worst_case_counts(syn):
    easy = cosine_motion("easy", g=0.5, inertia=0.1)
    hard = cosine_motion("hard", amp=2.0, T=0.8, S=900, g=4.0)
    s_easy = select_drive(syn, joint_requirement("z6", [easy]))
    s_both = select_drive(syn, joint_requirement("z6", [easy, hard]))
    s_hard = select_drive(syn, joint_requirement("z6", [hard]))
    assert s_both.best.drive_id == s_hard.best.drive_id
    assert s_both.best.mass_kg >= s_easy.best.mass_kg
    assert joint_requirement("z6", [easy, hard]).motions == ("easy", "hard")


def test_nothing_fits_names_joint_binding_closest_shortfall(syn):
    m = cosine_motion(g=1e4)
    with pytest.raises(ExoOptError) as e:
        select_drive(syn, joint_requirement("z2", [m]))
    msg = str(e.value)
    assert "joint 'z2'" in msg and "binding requirement" in msg and "closest candidate SYN-M" in msg
    assert "short by" in msg or "thermal" in msg


def test_missing_data_is_reported_not_passed(paper):
    t = np.linspace(0, 1, 200)
    r = joint_requirement("z8", [JointMotion("v1", t, 0.5 + 0 * t, np.sin(t), np.cos(t))])
    with pytest.raises(ExoOptError, match=r"joint 'z8'.*no drive in the catalog is verified.*mass: motor\.mass"):
        select_drive(paper, r)
    s = select_drive(paper, r, strict=False, top=5)
    assert s.best.drive_id == "EC32flat-267121+GP32A-166167"  # best-documented drive first
    assert s.best.mass_kg is None and s.best.unverified == {"mass": ("motor.mass",)}
    assert all(c.unverified for c in s.candidates)


def test_bad_motion_input_rejected():
    t = np.linspace(0, 1, 10)
    with pytest.raises(ExoOptError, match="same length"):
        joint_requirement("z1", [JointMotion("m", t, t[:5], t, t)])
    with pytest.raises(ExoOptError, match="strictly increasing"):
        joint_requirement("z1", [JointMotion("m", t[::-1], t, t, t)])
    with pytest.raises(ExoOptError, match="non-finite"):
        joint_requirement("z1", [JointMotion("m", t, t * np.nan, t, t)])
    with pytest.raises(ExoOptError, match="no motion"):
        joint_requirement("z1", [])


# --- exactness of the fast forms against direct maxima over the samples --------------------------------
finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 60).flatmap(lambda n: st.tuples(
    st.lists(finite, min_size=n, max_size=n), st.lists(finite, min_size=n, max_size=n),
    st.lists(finite, min_size=n, max_size=n))),
    st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10), st.floats(0, 10)), min_size=1, max_size=20))
def test_envelope_and_hull_equal_direct_maxima(samples, drives):
    tau, qdd, qd = (np.array(x) for x in samples)
    r = joint_requirement("j", [JointMotion("m", np.arange(len(tau), dtype=float), tau, qd, qdd)])
    a, u, v = (np.array(x) for x in zip(*drives))
    b = np.abs(tau[None, :] + a[:, None] * qdd[None, :])
    scale = 1.0 + np.abs(tau).max() + a * np.abs(qdd).max()
    assert np.all(np.abs(r.peak_required(a) - b.max(axis=1)) <= 1e-12 * scale)
    usage = (u[:, None] * np.abs(qd)[None, :] + v[:, None] * b).max(axis=1)
    assert np.all(np.abs(r.line_usage(a, u, v) - usage) <= 1e-12 * (1.0 + u * np.abs(qd).max() + v * scale))


def brute_force_feasible(drive: Drive, motions, ambient_C=25.0):
    """An independent per-drive check from the Drive's scalar ratings and the raw samples (no envelope,
    no hull, no closed-form thermal): fixed-point iteration of the winding temperature."""
    a = drive.reflected_inertia
    peak = rms = speed = usage = 0.0
    w0, ts = drive.speed_torque_line
    for m in motions:
        req = m.tau + a * m.qdd
        peak = max(peak, np.abs(req).max())
        rms = max(rms, math.sqrt(np.trapezoid(req**2, m.t) / (m.t[-1] - m.t[0])))
        speed = max(speed, np.abs(m.qd).max())
        usage = max(usage, (np.abs(m.qd) / w0 + np.abs(req) / ts).max())
    mot, g = drive.motor, drive.gearhead
    i = rms / (mot.torque_constant * g.ratio * g.efficiency) + (mot.no_load_current or 0.0)
    rth = mot.thermal_resistance_winding_housing + mot.thermal_resistance_housing_ambient
    t = ambient_C
    for _ in range(2000):
        t = ambient_C + i * i * mot.terminal_resistance * (1 + COPPER_ALPHA * (t - 25.0)) * rth
        if t > 1e4:
            break
    t_max = mot.max_winding_temperature or (125.0 if mot.type == "BLDC" else 100.0)
    tol = 1 + 1e-9
    return (peak <= drive.peak_torque * tol and rms <= drive.continuous_torque * tol and speed <= drive.speed_limit * tol
            and usage <= tol and t <= t_max + 1e-6)


def test_lightest_feasible_equals_brute_force_on_a_filtered_sub_catalog(packaged):
    # a synthetic elbow-like requirement (moving, gravity-loaded) on 1,500 Maxon drives under 0.3 kg with
    # complete thermal data (a seeded sample of 50,000 such); the brute force loops over the drives one by one
    motions = [cosine_motion("up", amp=1.2, T=1.5, S=300, g=0.8, inertia=0.05),
               cosine_motion("fast", amp=0.8, T=0.7, S=200, g=0.5, inertia=0.05)]
    r = joint_requirement("elbow", motions)
    pool = np.flatnonzero((packaged.mass < 0.3) & packaged.known["thermal"]
                          & np.array([i.startswith("MM_") for i in packaged.ids]))
    sub = packaged.subset(np.sort(np.random.default_rng(3).choice(pool, 1500, replace=False)))
    ok = np.array([brute_force_feasible(sub.drives[i], motions) for i in range(len(sub))])
    ev = evaluate(sub, r, prune=True)
    assert ok.sum() > 20 and (~ok).sum() > 20  # the requirement separates the sub-catalog
    assert np.array_equal(ev.feasible(), ok)
    best = select_drive(sub, r, top=3).best
    assert best.mass_kg == pytest.approx(sub.mass[ok].min(), rel=1e-15)
    same = np.flatnonzero(ok & (sub.mass == sub.mass[ok].min()))
    assert best.index in same and best.margin == pytest.approx(ev.margin[same].max(), rel=1e-12)


def test_pruned_evaluation_is_exact_on_the_packaged_catalog(packaged):
    # feasibility and the margins of feasible drives are the same with and without pruning; the full pass
    # equals direct maxima over the samples on a random subset
    motions = [cosine_motion("a", amp=1.5, T=1.2, S=400, g=6.0, inertia=0.2), cosine_motion("b", S=300, g=4.0)]
    r = joint_requirement("shoulder", motions)
    full, pruned = evaluate(packaged, r), evaluate(packaged, r, prune=True)
    f = full.feasible(False)
    assert np.array_equal(pruned.feasible(False), f) and 100 < f.sum() < len(packaged) / 2
    assert np.allclose(pruned.margin[f], full.margin[f], rtol=0, atol=1e-12)  # same sums in other BLAS blocks
    assert (pruned.exact.sum() < len(packaged) / 4)  # most drives are decided by the free bounds
    assert np.all(pruned.line_usage <= full.line_usage * (1 + 1e-12))  # elsewhere a lower bound
    idx = np.random.default_rng(0).choice(len(packaged), 500, replace=False)
    a = packaged.reflected_inertia[idx, None]
    usage = np.max([(np.abs(m.qd) / packaged.no_load_speed_out[idx, None]
                     + np.abs(m.tau + a * m.qdd) / packaged.stall_torque_out[idx, None]).max(axis=1) for m in motions], 0)
    assert np.allclose(full.line_usage[idx], usage, rtol=1e-12, atol=0)
    # a candidate's reported line usage is exact even where the evaluation kept a bound
    i = int(np.flatnonzero(f & ~pruned.exact)[0])
    assert candidate(packaged, pruned, i).line_usage == pytest.approx(full.line_usage[i], rel=1e-12)


def test_drive_failing_only_the_thermal_check_is_rejected(packaged):
    # MM_267121 + MM_166164 at 60 °C ambient holding 0.78 N·m: rated continuous 0.81395 N·m passes, but the
    # winding would pass 125 °C: by hand I_max² = 65/((1 + 0.0039·35 + 0.0039·65)·13.8·15.79) -> 0.4633 A,
    # thermal torque (0.4633 − 0.0369)·0.049·51.242·0.7 = 0.7494 N·m < 0.78 N·m
    i = packaged.ids.index("MM_267121+MM_166164")
    one = packaged.subset([i])
    t = np.linspace(0, 2, 101)
    r = joint_requirement("z6", [JointMotion("hold", t, 0.78 + 0 * t, 0 * t, 0 * t)])
    ev = evaluate(one, r, ambient_C=60.0)
    i_max = math.sqrt(65 / ((1 + 0.0039 * 35 + 0.0039 * 65) * 13.8 * 15.79))
    assert ev.thermal_torque[0] == pytest.approx((i_max - 0.0369) * 0.049 * 51.2419825072886 * 0.7, rel=1e-12)
    assert ev.winding_temperature_C[0] > 125.0
    assert [c for c in MARGIN_CHECKS if ev.margins[c][0] < 0] == ["thermal"]
    assert not ev.feasible(True)[0] and not ev.feasible(False)[0]
    assert evaluate(one, r, ambient_C=25.0).feasible(True)[0]  # at 25 °C it holds the load
    with pytest.raises(ExoOptError, match=r"binding requirement thermal.*steady winding temperature"):
        select_drive(one, r, ambient_C=60.0)


def test_strict_packaged_selection_is_fully_known_and_reports_assumptions(packaged):
    r = joint_requirement("elbow", [cosine_motion(g=4.0, inertia=0.2)])
    s = select_drive(packaged, r, top=5, strict=True)
    assert all(not c.unverified and c.mass_kg is not None for c in s.candidates)
    assert s.excluded == dict(packaged.excluded) and s.assumptions == DriveAssumptions()
    assert any("°C assumed" in n for n in s.best.notes)
    # non-strict may pick a drive with an unverified (thermal) check, but says so on the candidate
    loose = select_drive(packaged, r, top=50, strict=False)
    assert loose.best.mass_kg <= s.best.mass_kg
    for c in loose.candidates:
        assert c.feasible and (c.unverified == {} or set(c.unverified) == {"thermal"})


def test_constraints_globally_and_per_joint(packaged):
    r4 = joint_requirement("z4", [cosine_motion(g=8.0, inertia=0.3)])
    r5 = joint_requirement("z5", [cosine_motion(g=8.0, inertia=0.3)])
    free = select_drive(packaged, r4)
    assert free.best.ratio > 60  # the lightest drive uses a high reduction
    cap = {"z4": DriveConstraints(max_ratio=60, max_reflected_inertia_kg_m2=0.5)}
    s4, s5 = select_drive(packaged, r4, constraints=cap), select_drive(packaged, r5, constraints=cap)
    assert s4.best.ratio <= 60 and s4.best.reflected_inertia_kg_m2 <= 0.5 and s4.best.mass_kg >= free.best.mass_kg
    assert s4.excluded["ratio > 60"] > 0 and s4.constraints == cap["z4"]
    assert s5.best.drive_id == free.best.drive_id and s5.constraints is None  # other joints untouched
    glob = select_drive(packaged, r5, constraints=DriveConstraints(max_ratio=60))
    assert glob.best.ratio <= 60
    with pytest.raises(ExoOptError, match=r"joint 'z4': the constraints exclude every one.*diameter unknown"):
        select_drive(packaged, r4, constraints=DriveConstraints(max_diameter_mm=50))
    with pytest.raises(ExoOptError, match=r"joint 'z4': no drive.*ratio > 5: .*closest candidate"):
        select_drive(packaged, r4, constraints={"*": DriveConstraints(max_ratio=5)})


def test_rank_lightest_first_over_the_packaged_catalog(packaged):
    r = joint_requirement("wrist", [cosine_motion(g=0.3, inertia=0.01)])
    ev = evaluate(packaged, r, prune=True)
    order = rank(ev)
    m = ev.mass[order]
    assert np.all(np.diff(m) >= 0) and len(order) == ev.feasible().sum()


def test_motor_that_cannot_turn_at_the_supply_fails_every_demand(packaged):
    # MM_267121 (24 V, k_e = k_t = 0.049) + MM_166164 (51.24:1, η 0.7), holding or moving 0.01 N·m.
    # 1 V: ω0 = 474.38 − 23/0.049 = 5.0 rad/s, line intercept 5.0·0.049²/13.8 = 0.87 mN·m (0.031 N·m out): it
    # holds, and moves at 0.05 rad/s (usage 0.05/0.0976 + 0.01/0.0312 = 0.83). 0.5 V: ω0 < 0, no line: it fails.
    cat = load_catalog()
    t = np.linspace(0, 1, 51)
    for volts, qd, ok in ((1.0, 0.0, True), (1.0, 0.05, True), (0.5, 0.0, False), (0.5, 0.05, False)):
        d = Drive(cat.motor("MM_267121"), cat.gearhead("MM_166164"), DriveAssumptions(supply_V=volts))
        arr = drive_arrays([d], assumptions=d.assumptions)
        assert arr.no_load_speed_out[0] == pytest.approx(max(474.380490692059 - (24 - volts) / 0.049, 0) / d.ratio)
        assert arr.peak_torque[0] >= 0 and arr.stall_torque_out[0] >= 0
        r = joint_requirement("j", [JointMotion("m", t, 0.01 + 0 * t, qd + 0 * t, 0 * t)])
        for prune in (False, True):
            ev = evaluate(arr, r, prune=prune)
            assert not any(np.isnan(ev.margins[c][0]) for c in MARGIN_CHECKS)
            assert bool(ev.feasible(True)[0]) is ok, (volts, qd, prune)


def test_sample_count_is_bounded():
    from exo_opt.actuators.select import MAX_SAMPLES

    t = np.linspace(0, 1, MAX_SAMPLES // 2 + 1)
    m = JointMotion("m", t, 0 * t, 0 * t, 0 * t)
    with pytest.raises(ExoOptError, match=f"more than {MAX_SAMPLES} samples"):
        joint_requirement("j", [m, m])


def test_lightest_first_is_the_one_ranking_rule():
    # lightest first, unknown mass (None / NaN) last; equal mass: fewer unverified checks, then higher margin.
    # The lan device's linear-actuator selection uses the same function (exo_opt.devices.lan.selection).
    from exo_opt.actuators.select import lightest_first
    from exo_opt.devices.lan import selection as lan_selection

    mass = [0.5, None, 0.2, 0.2, 0.2, float("nan")]
    n_unverified = [0, 0, 1, 0, 0, 0]
    margin = [0.9, 0.9, 0.9, 0.1, 0.3, 0.5]
    assert lightest_first(mass, n_unverified, margin).tolist() == [4, 3, 2, 0, 1, 5]
    assert lan_selection.lightest_first is lightest_first


def test_compiled_skyline_keeps_the_points_the_python_sweep_keeps():
    """exo_opt._rnea_numba.skyline is the Python staircase sweep step for step (issue 24): the same
    points on random clouds, with ties (integer grids) and repeated points."""
    import numpy as np

    from exo_opt.actuators.select import _pareto, _pareto_python
    from exo_opt.rnea import compiled_kernels_available

    rng = np.random.default_rng(0)
    for trial in range(300):
        n = int(rng.integers(1, 400))
        pts = rng.integers(-3, 4, (n, 3)).astype(float) if trial % 2 else rng.normal(size=(n, 3))
        order = np.lexsort((-pts[:, 2], -pts[:, 1], -pts[:, 0]))
        expected = pts[_pareto_python(order, pts)]
        assert np.array_equal(_pareto(pts), expected), trial
        # and it is the skyline: no kept point dominated by any point
        for p in expected:
            assert not np.any(np.all(pts >= p, axis=1) & np.any(pts > p, axis=1))
    assert compiled_kernels_available() in (True, False)


def test_compiled_envelope_hull_keeps_the_lines_the_python_pass_keeps():
    """exo_opt._rnea_numba.envelope_hull is `_envelope`'s Python hull pass step for step (issue 24): the same
    lines, bit for bit, on random and rounded (tied) samples at several scales; and the envelope it gives is the
    maximum of the lines on a >= 0."""
    import numpy as np

    from exo_opt.actuators.select import _envelope, _hull, _hull_python

    rng = np.random.default_rng(3)
    for trial in range(300):
        n = int(rng.integers(1, 300))
        tau, qdd = rng.normal(size=n) * rng.choice([1e-3, 1.0, 1e3]), rng.normal(size=n)
        if trial % 3 == 0:
            tau, qdd = np.round(tau, 1), np.round(qdd, 1)
        c, m = np.concatenate([tau, -tau]), np.concatenate([qdd, -qdd])
        order = np.lexsort((c, m))
        for x, y in zip(_hull(c[order], m[order]), _hull_python(c[order], m[order])):
            assert np.array_equal(x, y), trial
        hc, hm, breaks = _envelope(tau, qdd)
        a = np.abs(rng.normal(size=20)) * 10
        k = np.searchsorted(breaks, a, side="right")
        direct = np.max(np.abs(tau[None, :] + a[:, None] * qdd[None, :]), axis=1)
        assert np.allclose(hc[k] + hm[k] * a, direct, rtol=1e-12, atol=1e-12 * np.max(np.abs(c))), trial


def test_ranked_top_is_the_full_rankings_head():
    """select_drive's linear-time top-1 (select.ranked_top) picks what the full lightest_first sort puts first, with
    ties in mass, unverified count and margin, NaN/inf masses and margins and signed zeros (issue 24: the sort of
    ~20,000 feasible drives per joint was a seventh of a population sweep's time)."""
    from exo_opt.actuators.select import rank, ranked_top

    class Ev:
        def __init__(self, mass, nu, margin, ok):
            self.mass, self.n_unverified, self.margin, self._ok = mass, nu, margin, ok

        def feasible(self, strict=True):
            return self._ok

    rng = np.random.default_rng(24)
    for _ in range(3000):
        n = int(rng.integers(0, 30))
        ev = Ev(rng.choice([0.1, 0.2, np.nan, np.inf, -0.0, 0.0], n), rng.integers(0, 3, n),
                rng.choice([0.5, 0.1, np.nan, -0.0, 0.0, np.inf, -np.inf], n), rng.random(n) < 0.7)
        full = rank(ev)
        for top in (1, 3):
            order, n_feasible = ranked_top(ev, True, top)
            assert np.array_equal(order, full[:top]) and n_feasible == len(full)


def test_sweep_order_is_lexsorts_order():
    """_pareto's sweep order (sorted by x and y, the runs that tie in both by z; issue 24) is np.lexsort's
    (-z, -y, -x) order exactly: ties, repeated points, signed zeros and NaN."""
    import numpy as np

    from exo_opt.actuators.select import _pareto, _sweep_order

    rng = np.random.default_rng(11)
    for trial in range(2000):
        n = int(rng.integers(1, 300))
        pts = rng.integers(-2, 3, (n, 3)).astype(float) if trial % 2 else rng.normal(size=(n, 3))
        if trial % 3 == 0:
            pts[pts == 0] = -0.0
        if trial % 4 == 0:
            pts[rng.integers(0, n, 3)] = pts[0]  # repeated points
        if trial % 7 == 0:
            pts[rng.integers(0, n), rng.integers(0, 3)] = np.nan
        expected = np.lexsort((-pts[:, 2], -pts[:, 1], -pts[:, 0]))
        assert np.array_equal(_sweep_order(pts), expected), trial
        assert _pareto(pts, few_ties=True).tobytes() == _pareto(pts).tobytes(), trial


@settings(max_examples=300, deadline=None)
@given(hnp.arrays(np.float64, st.integers(1, 300), elements=st.floats(allow_nan=True, allow_infinity=True)),
       st.sampled_from([None, -np.inf]))
def test_nan_to_num_is_numpys(x, neginf):
    """select._nan_to_num (evaluate's margins, issue 24) gives np.nan_to_num's bits: NaN -> 1, +inf -> the largest
    float, -inf -> the most negative one (or kept with neginf=-inf), finite values and zeros' signs untouched."""
    from exo_opt.actuators.select import _nan_to_num

    kw = {} if neginf is None else {"neginf": neginf}
    assert _nan_to_num(x, **kw).tobytes() == np.nan_to_num(x, nan=1.0, **kw).tobytes()


def test_joint_requirement_memo_gives_the_same_requirement_and_still_checks_the_torque():
    """joint_requirement keeps what depends only on t, q̇, q̈ (select._TRAJECTORY, issue 24): a requirement made
    with that memo warm equals, field for field and bit for bit, one made cold, and a non-finite torque along a
    kept motion is still refused (as is a motion whose t does not increase)."""
    import dataclasses

    from exo_opt.actuators import select as sel

    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 2.0, 301)
    qd, qdd = np.sin(3 * t), 3 * np.cos(3 * t)
    motions = [JointMotion("a", t, rng.normal(size=301), qd, qdd), JointMotion("b", t[:200], rng.normal(size=200),
                                                                             qd[:200], qdd[:200])]
    sel._TRAJECTORY.clear()
    cold = joint_requirement("j", motions)
    warm = joint_requirement("j", motions)
    assert sel._TRAJECTORY  # the motions were kept
    for f in dataclasses.fields(cold):
        a, b = getattr(cold, f.name), getattr(warm, f.name)
        if isinstance(a, tuple) and a and isinstance(a[0], np.ndarray):
            assert all(x.tobytes() == y.tobytes() for x, y in zip(a, b)), f.name
        elif isinstance(a, np.ndarray):
            assert a.tobytes() == b.tobytes(), f.name
        else:
            assert a == b, f.name
    bad = motions[0].tau.copy()
    bad[5] = np.nan
    with pytest.raises(ExoOptError, match="non-finite"):
        joint_requirement("j", [JointMotion("a", t, bad, qd, qdd)])
    with pytest.raises(ExoOptError, match="strictly increasing"):
        joint_requirement("j", [JointMotion("a", t[::-1].copy(), motions[0].tau, qd, qdd)])


def test_thermal_constants_kept_for_a_large_drive_set_give_the_same_evaluation():
    """select._thermal_constants keeps the thermal limits of large drive sets (issue 24): an evaluation with them kept
    equals one made cold, bit for bit, and the kept arrays (an Evaluation's thermal_torque) are read-only."""
    from exo_opt.actuators import select as sel

    d = drive_arrays(load_catalog())
    assert len(d) >= sel._CONSTANTS_MIN
    t = np.linspace(0.0, 1.5, 151)
    req = joint_requirement("j", [JointMotion("m", t, 0.3 * np.sin(4 * t), 2 * np.cos(4 * t), -8 * np.sin(4 * t))])
    for ambient in (25.0, 40.0):
        sel._CONSTANTS.clear()
        cold = evaluate(d, req, ambient, prune=True)
        warm = evaluate(d, req, ambient, prune=True)
        assert sel._CONSTANTS and not warm.thermal_torque.flags.writeable
        for name in ("winding_temperature_C", "thermal_torque", "margin", "binding", "failed"):
            assert getattr(cold, name).tobytes() == getattr(warm, name).tobytes(), name
        for c in MARGIN_CHECKS:
            assert cold.margins[c].tobytes() == warm.margins[c].tobytes(), c
        # and the kept constants are what a set too small to keep computes for the same drives (elementwise)
        idx = np.arange(0, len(d), 17)
        assert len(idx) < sel._CONSTANTS_MIN
        small = evaluate(d.subset(idx), req, ambient, prune=False)
        whole = evaluate(d, req, ambient, prune=False)
        assert small.thermal_torque.flags.writeable
        for name in ("winding_temperature_C", "thermal_torque"):
            assert getattr(small, name).tobytes() == getattr(whole, name)[idx].tobytes(), name
        assert small.margins["thermal"].tobytes() == whole.margins["thermal"][idx].tobytes()
