"""Timing laws (cosine, minjerk, toppra, ruckig) of the glowinski9 motions: closed forms, optimality,
refusals with the joint, limit, value and place, and the CLI."""

import json

import numpy as np
import pytest

from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError, InputError
from exo_opt.motion.limits import Limits, check_motion
from exo_opt.motion.profiles import SHAPE_PEAKS, cosine_path, minimum_jerk_path
from exo_opt.motion.timing import Timing, ruckig_profile, timed_motion, toppra_profile
from exo_opt.pipeline import endpoints, timed, timed_torques

DESIGN = g9.design()
V1 = DESIGN.motion("variant1")


def bang_bang_time(dq, vmax, amax):
    """Minimum rest-to-rest time of one joint under |v| <= vmax, |a| <= amax (trapezoid or triangle)."""
    dq = abs(dq)
    return dq / vmax + vmax / amax if dq >= vmax**2 / amax else 2 * np.sqrt(dq / amax)


@pytest.mark.parametrize("dq,vmax,amax", [(1.5, 3.0, 5.0), (1.5, 1.0, 5.0), (0.3, 3.0, 2.0)])
def test_toppra_is_time_optimal_and_within_limits(dq, vmax, amax):
    tr = toppra_profile([0.0], [dq], vmax, amax, samples=2001, gridpoints=401)
    # 401 gridpoints: toppra's piecewise-constant acceleration is within ~0.5 % of the continuous optimum
    assert tr.t[-1] == pytest.approx(bang_bang_time(dq, vmax, amax), rel=5e-3)
    assert np.max(np.abs(tr.v)) <= vmax * (1 + 1e-6) and np.max(np.abs(tr.a)) <= amax * (1 + 1e-6)
    assert tr.q[-1, 0] == pytest.approx(dq) and tr.v[0, 0] == tr.v[-1, 0] == 0.0


def test_ruckig_respects_limits_and_is_slower_than_jerk_free_optimum():
    q0, q1 = [0.0, 0.2], [1.5, -0.7]
    tr = ruckig_profile(q0, q1, 3.0, 5.0, 20.0, samples=4001)
    np.testing.assert_allclose(tr.q[-1], q1, atol=1e-9)
    np.testing.assert_allclose(tr.v[[0, -1]], 0.0, atol=1e-9)
    assert np.max(np.abs(tr.v)) <= 3.0 + 1e-9 and np.max(np.abs(tr.a)) <= 5.0 + 1e-9
    jerk = np.diff(tr.a, axis=0) / np.diff(tr.t)[:, None]
    assert np.max(np.abs(jerk)) <= 20.0 * (1 + 1e-6)
    # a jerk limit can only lengthen the motion beyond the acceleration-limited optimum of the longest joint
    assert tr.t[-1] >= bang_bang_time(1.5, 3.0, 5.0) - 1e-9


def test_ruckig_jerk_of_the_path_matches_finite_differences():
    limits = Limits.make(2, velocity=3.0, acceleration=5.0, jerk=20.0)
    from exo_opt.motion.timing import ruckig_path

    path, _ = ruckig_path(np.array([0.0, 0.2]), np.array([1.5, -0.7]), limits)
    t = np.linspace(0.01, path.duration - 0.01, 997)
    h = 1e-6
    fd = (path.state(t + h)[2] - path.state(t - h)[2]) / (2 * h)
    # away from the phase switches (jerk jumps there), the central difference is exact for piecewise cubics
    away = np.min(np.abs(t[:, None] - path.breaks[None, :]), axis=1) > 1e-4
    np.testing.assert_allclose(fd[away], path.jerk(t)[away], atol=1e-3)


@pytest.mark.parametrize("law,make", [("minjerk", minimum_jerk_path), ("cosine", cosine_path)])
def test_fixed_duration_laws_against_their_closed_forms(law, make):
    q0, q1, T = np.array([0.2, -0.4]), np.array([-1.0, 0.9]), 1.7
    path = make(q0, q1, T)
    t = np.linspace(0.0, T, 2001)
    q, v, a = path.state(t)
    u, dq = t / T, q1 - q0
    if law == "minjerk":  # Flash & Hogan (1985): q0 + dq (10u³ - 15u⁴ + 6u⁵)
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
    else:  # eq. (15) integrated: q0 + dq (u - sin(2πu)/(2π))
        s = u - np.sin(2 * np.pi * u) / (2 * np.pi)
    np.testing.assert_allclose(q, q0 + np.outer(s, dq), atol=1e-12)
    # v, a, jerk are the exact derivatives (central differences of the closed form, h = 1e-6 s)
    h = 1e-6
    tt = t[1:-1]
    np.testing.assert_allclose(v[1:-1], (path.state(tt + h)[0] - path.state(tt - h)[0]) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(a[1:-1], (path.state(tt + h)[1] - path.state(tt - h)[1]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(path.jerk(tt), (path.state(tt + h)[2] - path.state(tt - h)[2]) / (2 * h), atol=1e-3)
    # rest to rest: zero velocity and acceleration at both ends; peaks as in profiles.SHAPE_PEAKS
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(a[[0, -1]], 0.0, atol=1e-9)
    kv, ka, kj = SHAPE_PEAKS[law]
    np.testing.assert_allclose(np.max(np.abs(v), axis=0), kv * np.abs(dq) / T, rtol=1e-6)
    np.testing.assert_allclose(np.max(np.abs(a), axis=0), ka * np.abs(dq) / T**2, rtol=1e-5)
    np.testing.assert_allclose(np.max(np.abs(path.jerk(t)), axis=0), kj * np.abs(dq) / T**3, rtol=1e-9)


def test_minimum_jerk_has_less_jerk_than_the_cosine_law():
    # the quintic minimises ∫ jerk² dt among rest-to-rest motions: 720 dq²/T⁵ vs 8π⁴ dq²/T⁵ for eq. (15)
    T, dq = 2.0, np.pi / 2
    t = np.linspace(0, T, 20001)
    cost = {law: np.trapezoid(make([0.0], [dq], T).jerk(t)[:, 0] ** 2, t)
            for law, make in (("minjerk", minimum_jerk_path), ("cosine", cosine_path))}
    assert cost["minjerk"] == pytest.approx(720 * dq**2 / T**5, rel=1e-6)
    assert cost["cosine"] == pytest.approx(8 * np.pi**4 * dq**2 / T**5, rel=1e-6)


def test_end_pose_holding_torque_is_refused():
    # issue 11: z4 needs 21.92 N·m to hold the end pose (arm horizontal); toppra used to accept --max-tau z4=21
    k4 = DESIGN.plant().joint_index("z4_shoulder_flexion")
    torque = tuple(21.0 if j == k4 else np.inf for j in range(7))
    with pytest.raises(ExoOptError, match=r"z4 needs 21.92 N·m to hold the end pose; --max-tau z4=21 N·m is below it"):
        timed(DESIGN, V1, Timing("toppra", None, 4.0, None, torque, "cli"))
    # the start pose (arm hanging, forearm forward) needs 6.285 N·m at the elbow
    k5 = DESIGN.plant().joint_index("z5_elbow_flexion")
    torque = tuple(6.0 if j == k5 else np.inf for j in range(7))
    for law in ("toppra", "cosine", "minjerk", "ruckig"):
        timing = Timing(law, None, 4.0 if law in ("toppra", "ruckig") else None, 20.0 if law == "ruckig" else None,
                        torque)
        with pytest.raises(ExoOptError, match=r"z5 needs 6.285 N·m to hold the start pose; torque limit z5=6 N·m"):
            timed(DESIGN, V1, timing)


def test_torque_limited_toppra_keeps_torques_within_limits_at_every_sample():
    limits = np.array([5, 5, 23, 7.5, 2, 2, 2.0])
    res = timed_torques(DESIGN, V1, Timing("toppra", 3.0, 50.0, torque_limits=tuple(limits)), samples=1001)
    ts = res.series
    ratio = np.max(np.abs(ts.tau), axis=0) / limits
    assert ratio.max() <= 1 + 1e-6  # every output sample
    assert res.motion.peaks.torque_margin.min() >= -1e-6  # every checked state (ends, grid, vertices)
    assert ratio.max() >= 0.99  # time-optimal: some limit is active
    model = DESIGN.plant()
    np.testing.assert_allclose(inverse_dynamics(model.plant, model.new_context(), ts.q, ts.v, ts.a), ts.tau)
    cosine = g9.torques_for_motion("variant1", True)
    assert ts.t[-1] < cosine.t[-1]


@pytest.mark.parametrize("motion", ["variant1", "variant2", "variant3"])
def test_toppra_is_never_slower_than_cosine_under_the_cosine_limits(motion):
    # the cosine motion (2 s) is feasible under its own peak velocity, acceleration and torque:
    # the time-optimal timing of the same straight path can only be faster
    spec = DESIGN.motion(motion)
    cos = timed_torques(DESIGN, spec, Timing("cosine"), samples=401)
    p = cos.motion.peaks
    vmax, amax = float(np.max(p.velocity)), float(np.max(p.acceleration))
    torque = tuple(np.maximum(p.torque, 1e-3))
    top = timed_torques(DESIGN, spec, Timing("toppra", vmax, amax, None, torque), samples=401)
    assert top.series.t[-1] <= cos.series.t[-1]
    assert np.all(np.max(np.abs(top.series.tau), axis=0) <= np.array(torque) * (1 + 1e-6))


def test_sampling_does_not_hide_the_dynamic_peak():
    # issue 12: with 2 samples the z5 peak read 6.285 instead of 7.736; the check's internal grid does not
    # depend on the output samples, so the reported peak is the same for 3 and 2001 samples
    timing = Timing("toppra", None, 4.0)
    few = timed_torques(DESIGN, V1, timing, samples=3).motion.peaks.torque
    many = timed_torques(DESIGN, V1, timing, samples=2001).motion.peaks.torque
    np.testing.assert_allclose(few, many, rtol=1e-4, atol=1e-9)
    assert few[DESIGN.plant().joint_index("z5_elbow_flexion")] > 7.7


def test_toppra_failure_is_translated():
    # a pendulum that cannot be held horizontal (limit 0.5 of m·g·l) and may not pass there fast:
    # feasible at both ends, infeasible in the middle -> toppra's FailUncontrollable, in words
    def pendulum(q, v, a):
        return 0.1 * np.asarray(a) + 1.0 * np.sin(np.asarray(q))

    with pytest.raises(ExoOptError, match=r"no timing of the straight path meets the limits .*FailUncontrollable.*"
                                          r"controllable set is empty at s = 0\.\d+.*needs"):
        timed_motion([0.2], [2.9], Timing("toppra", 0.2, 5.0, None, (0.5,)), None, 51, pendulum, ("pendulum",))


def test_limits_accepted_only_where_kept():
    with pytest.raises(ExoOptError, match="jerk"):
        Timing("ruckig", 3.0, 5.0)
    with pytest.raises(ExoOptError, match="acceleration"):
        Timing("toppra")
    with pytest.raises(ExoOptError, match="unbounded jerk"):
        Timing("toppra", 3.0, 5.0, 10.0)
    with pytest.raises(ExoOptError, match="corridor"):
        Timing("toppra", 3.0, 5.0, corridor=0.1)
    for bad in (float("nan"), float("inf"), 0.0, -1.0, True):
        with pytest.raises(ExoOptError, match=r"max_velocity: .* give a finite number > 0"):
            Timing("cosine", bad)
    with pytest.raises(ExoOptError, match="no motion"):
        toppra_profile([0.1], [0.1], 1.0, 1.0)
    for samples in (0, 1, 2, 10**7, 2.5, True):
        with pytest.raises(InputError, match=r"^samples .*: give") as refused:  # the API names its keyword
            timed_motion([0.0], [1.0], Timing("cosine"), 2.0, samples)
        assert refused.value.quantities == ("samples",)  # the CLI words it as --samples (commands.common.api_call)


def test_cosine_and_minjerk_honour_acceleration_and_jerk_limits():
    # a fixed-shape law is checked against the limit; the refusal gives the duration that meets it
    # cosine, 90 deg in 2 s: peak a = 2π (π/2) / 4 = 2.467 rad/s² -> T >= 2 sqrt(2.467 / 1) = 3.14 s
    with pytest.raises(ExoOptError, match=r"cosine timing: z4 needs 2\.467 rad/s² .*at least 3\.142 s"):
        timed(DESIGN, V1, Timing("cosine", None, 1.0))
    tm = timed(DESIGN, V1, Timing("cosine", None, 1.0), duration_s=3.2)
    assert np.max(tm.peaks.acceleration) <= 1.0
    # minjerk, jerk 60 (π/2) / 8 = 11.78 rad/s³ -> limit 10 needs T >= 2 (11.78 / 10)^(1/3) = 2.1123 s, advised
    # rounded up at its printed digits (2.112 s would miss the limit)
    with pytest.raises(ExoOptError, match=r"minjerk timing: z4 needs 11\.78 rad/s³ .*at least 2\.113 s"):
        timed(DESIGN, V1, Timing("minjerk", None, None, 10.0))


def test_straight_path_motion_of_toppra_is_exact():
    q0, q1 = endpoints(DESIGN.plant(), V1)
    limits = Limits.make(7, velocity=3.0, acceleration=5.0)
    from exo_opt.motion.timing import toppra_path

    path, _, _ = toppra_path(q0, q1, limits)
    t = np.linspace(0, path.duration, 3001)
    q, v, a = path.state(t)
    # q stays on the segment; v and a are its time derivatives (between gridpoints)
    s = (q - q0) @ (q1 - q0) / np.dot(q1 - q0, q1 - q0)
    np.testing.assert_allclose(q, q0 + np.outer(s, q1 - q0), atol=1e-12)
    h = 1e-7
    inside = np.min(np.abs(t[:, None] - path.breaks[None, :]), axis=1) > 1e-5
    np.testing.assert_allclose(((path.state(t + h)[0] - path.state(t - h)[0]) / (2 * h))[inside], v[inside],
                               atol=1e-5)
    check_motion(path, limits)  # its own limits hold on the dense grid


def test_cli_timing(cli):
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "ruckig", "--max-acc", 5,
                         "--max-jerk", 20, "--json", "--samples", 101)
    assert code == 0, err
    obj = json.loads(out)
    assert obj["timing"]["kind"] == "ruckig" and obj["timing"]["duration_s"] == pytest.approx(obj["t"][-1])
    assert max(obj["peak_abs_jerk"].values()) <= 20 * (1 + 1e-6)
    # issue 11's reproduction: refused, one line, the joint, the value and the option
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 4,
                         "--max-tau", "z4=21")
    assert code == 2 and out == "" and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "z4 needs 21.92 N·m to hold the end pose; --max-tau z4=21 N·m is below it" in err
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 5,
                         "--duration", 1)
    assert code == 2 and "--duration applies to the cosine" in err
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 5,
                         "--max-tau", "z9=3")
    assert code == 2 and "--max-tau" in err
    # a joint given twice is refused, not silently overwritten (issue 12)
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 5,
                         "--max-tau", "z4=30,z4=5")
    assert code == 2 and "z4 is given twice" in err
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 5,
                         "--max-tau", "z4=30,z4_shoulder_flexion=5")
    assert code == 2 and "given twice" in err
    for bad in ("nan", "inf", "0", "-2"):
        code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--max-vel", bad)
        assert code == 2 and f"--max-vel: '{bad}'" in err and "of rad/s in (0, 1,000]" in err and "Traceback" not in err
    for samples in (0, 1, 2, 10**7):
        code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 4,
                             "--samples", samples)
        assert code == 2 and "--samples" in err and out == ""
    # minjerk from the command line, and a limit it keeps
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "minjerk", "--max-acc", 2,
                         "--duration", 3, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["timing"]["kind"] == "minjerk" and max(obj["peak_abs_acceleration"].values()) <= 2.0


# ---------------------------------------------------------------- advice that passes when followed (hostile review)

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

ADVICE = r"lengthen the duration to at least ([0-9.e+]+) s"


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(law=st.sampled_from(["cosine", "minjerk"]), flag=st.sampled_from(["--max-vel", "--max-acc", "--max-jerk"]),
       limit=st.floats(0.05, 1.5))
def test_advised_duration_fed_back_is_accepted(cli, law, flag, limit):
    """The printed minimum duration is rounded up at its printed digits, so following it passes (6.283 s did not)."""
    import re

    base = ["torques", "glowinski9", "--motion", "variant1", "--timing", law, flag, f"{limit:.6g}"]
    code, out, err = cli(*base)
    if code == 0:  # the default duration already keeps this limit
        return
    m = re.search(ADVICE, err)
    assert code == 2 and m, err
    code, out, err = cli(*base, "--duration", m.group(1), "--json")
    assert code == 0, err


@pytest.mark.parametrize("law,flag,limit,advised", [("cosine", "--max-vel", "0.5", "6.284"),
                                                    ("minjerk", "--max-acc", "1", "3.012")])
def test_advised_duration_is_rounded_up(cli, law, flag, limit, advised):
    """pi·2 / 0.5 = 6.2832 s and sqrt(10/sqrt(3)·pi/2) = 3.0110 s: printed 6.284 and 3.012, not 6.283 / 3.011."""
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", law, flag, limit)
    assert code == 2 and f"at least {advised} s" in err


def test_need_just_above_the_limit_prints_apart_from_it(cli):
    """T = 3.141 s against a 1 rad/s² limit: the cosine needs (pi/2)·(2 pi / 3.141²) = 1.0004 rad/s², not '1'."""
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--max-acc", 1, "--duration", 3.141)
    assert code == 2 and "needs 1.0004 rad/s²" in err, err


def test_toppra_reports_its_first_interval_acceleration_at_t0(cli):
    """toppra's s̈ is constant per interval: a(0+) is the first interval's, ±4 rad/s² here, not the 0 printed before."""
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 4,
                         "--samples", 5, "--json")
    assert code == 0, err
    r = json.loads(out)
    a = np.asarray(r["a"])
    peak = max(r["peak_abs_acceleration"].values())
    assert 4.0 * (1 - 1e-5) < np.max(np.abs(a[0])) <= peak * (1 + 1e-9)  # the limit check saw this value
    assert 4.0 * (1 - 1e-5) < np.max(np.abs(a[-1])) <= peak * (1 + 1e-9)
    assert "one-sided" in r["conventions"]["a_at_ends"]


RUCKIG_CASES = [((0.0, 0.2), (1.5, -0.7), 3.0, 5.0, 20.0), ((0.3, -0.4, 1.0), (-1.2, 0.9, 1.05), 0.8, 30.0, 90.0),
                ((0.0,), (0.05,), 3.0, 50.0, 1000.0)]


@pytest.mark.parametrize("q0,q1,vmax,amax,jmax", RUCKIG_CASES)
def test_ruckig_state_is_ruckigs_own_at_every_time(q0, q1, vmax, amax, jmax):
    """The vectorised evaluation of ruckig's 7-phase profiles equals ruckig's Trajectory.at_time."""
    from ruckig import InputParameter, Ruckig, Trajectory

    from exo_opt.motion.timing import ruckig_path

    q0, q1 = np.array(q0), np.array(q1)
    n = q0.size
    path, _ = ruckig_path(q0, q1, Limits.make(n, velocity=vmax, acceleration=amax, jerk=jmax))
    inp = InputParameter(n)
    inp.current_position, inp.target_position = q0.tolist(), q1.tolist()
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [vmax] * n, [amax] * n, [jmax] * n
    traj = Trajectory(n)
    Ruckig(n).calculate(inp, traj)
    assert path.duration == traj.duration
    t = np.concatenate([np.linspace(0.0, traj.duration, 997), path.breaks, [traj.duration * 1.01]])
    ref = np.array([traj.at_time(float(tk)) for tk in t])
    for got, want in zip(path.state(t), (ref[:, 0], ref[:, 1], ref[:, 2])):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("q0,q1,vmax,amax,jmax", RUCKIG_CASES)
def test_ruckig_without_torque_limits_is_checked_at_its_exact_extrema(q0, q1, vmax, amax, jmax):
    """No torque limit: ruckig's kinematic limits are verified at the profile's own extrema (no grid). The
    peaks reported are the true maxima: never below a fine grid's (20,001 states, spacing h), and above it by
    no more than the grid can miss between two states (the next derivative's limit times h)."""
    q0, q1 = np.array(q0), np.array(q1)
    tm = timed_motion(q0, q1, Timing("ruckig", vmax, amax, jmax), None, 51)
    t = np.linspace(0.0, tm.path.duration, 20001)
    _, v, a = tm.path.state(t)
    jerk = tm.path.jerk(t)
    h = t[1]
    for peak, fine, lim, miss in ((tm.peaks.velocity, v, vmax, amax * h), (tm.peaks.acceleration, a, amax, jmax * h),
                                  (tm.peaks.jerk, jerk, jmax, 0.0)):
        fine = np.max(np.abs(fine), axis=0)
        assert np.all(peak >= fine * (1 - 1e-12))
        assert np.all(peak <= fine + miss + 1e-12)
        assert np.all(peak <= lim * (1 + 1e-6) + 1e-9)
    assert tm.peaks.points < 51 + 2 + 100  # the output samples, both ends at rest and a few extrema, no grid
    # the same motion checked the old way, on the dense grid with interior refinement: the same verdict and
    # peaks no larger than the exact ones
    dense = check_motion(tm.path, tm.limits, samples=tm.trajectory)
    assert np.all(dense.velocity <= tm.peaks.velocity * (1 + 1e-12))
    np.testing.assert_allclose(dense.acceleration, tm.peaks.acceleration, rtol=1e-6)


def test_accept_states_refuses_what_check_motion_refuses():
    """A kinematic peak above its limit is not accepted by the fast check; check_motion then names it."""
    from exo_opt.motion.limits import accept_states
    from exo_opt.motion.timing import _ruckig_path

    q0, q1 = np.array([0.0, 0.2]), np.array([1.5, -0.7])
    limits = Limits.make(2, velocity=3.0, acceleration=5.0, jerk=20.0)
    path, _, (t, piece, q, v, a, _) = _ruckig_path(q0, q1, limits)
    jerk = path.jerk(t, piece)
    peaks = accept_states(limits, q, v, a, jerk)
    assert peaks is not None and np.max(peaks.acceleration) == pytest.approx(5.0, rel=1e-9)
    for kind in ("velocity", "acceleration", "jerk"):
        lower = dict(velocity=3.0, acceleration=5.0, jerk=20.0, names=("j0", "j1"))
        lower[kind] = getattr(peaks, kind) * (1 - 1e-5)
        tight = Limits.make(2, **lower)
        assert accept_states(tight, q, v, a, jerk) is None
        with pytest.raises(ExoOptError, match=rf"j[01] needs .* {kind} limit j[01]="):
            check_motion(path, tight, grid="none", extra=[(t, piece, q, v, a, None)], refine=False)
    upper = Limits.make(2, upper=np.max(q, axis=0) - 1e-6, velocity=3.0, acceleration=5.0, jerk=20.0)
    assert accept_states(upper, q, v, a, jerk) is None


def test_compiled_ruckig_evaluation_has_the_numpy_bits():
    """ruckig's profiles evaluated by the compiled kernel (used once the kernels are loaded) and by numpy: the same
    phase and the same IEEE operations, so the same bits, at the output samples, random times (before 0 and past
    the end included), every break and the exact-extrema states; 200 random motions of 1-7 joints."""
    pytest.importorskip("numba")
    from exo_opt import rnea
    from exo_opt.motion.timing import _ruckig_path

    rng = np.random.default_rng(24)
    loaded = list(rnea._COMPILED)
    try:
        for _ in range(200):
            n = int(rng.integers(1, 8))
            q0 = rng.uniform(-1.0, 1.0, n)
            q1 = q0 + rng.uniform(-2.0, 2.0, n) * (rng.random(n) > 0.2)
            if np.allclose(q0, q1):
                continue
            limits = Limits.make(n, velocity=rng.uniform(0.1, 5.0, n), acceleration=rng.uniform(1.0, 100.0, n),
                                 jerk=rng.uniform(10.0, 5000.0, n))
            rnea._COMPILED[:] = [None]  # as in a process that has not loaded the kernels
            path_np, _, ext_np = _ruckig_path(q0, q1, limits)
            rnea._COMPILED[:] = []
            assert rnea.compiled_kernels_available()
            path_nb, _, ext_nb = _ruckig_path(q0, q1, limits)
            t = np.concatenate([np.linspace(0.0, path_np.duration, 201), path_np.breaks,
                                rng.uniform(-0.1, 1.1 * path_np.duration, 50)])
            for x, y in zip(path_np.state(t), path_nb.state(t)):
                assert np.array_equal(x, y)
            for x, y in zip(ext_np[:5], ext_nb[:5]):
                assert np.array_equal(x, y)
    finally:
        rnea._COMPILED[:] = loaded


def test_inverse_dynamics_with_kept_parameters_is_inverse_dynamics():
    """The callable pipeline.timed uses (parameters read once per timed motion) gives inverse_dynamics' torques bit
    for bit, on both of its paths (Drake per sample below RNEA_MIN_SAMPLES, the reduced tree above), and a new one
    sees a changed Context (the parameters are kept per callable, not per Context)."""
    from exo_opt.devices.glowinski9 import model as g9
    from exo_opt.dynamics import inverse_dynamics, inverse_dynamics_parameters_kept

    plant = g9.design().plant()
    ctx = plant.new_context()
    rng = np.random.default_rng(5)
    kept = inverse_dynamics_parameters_kept(plant.plant, ctx)
    for m in (2, 3, 40, 203):
        q, v, a = (rng.uniform(-1.0, 1.0, (m, plant.plant.num_velocities())) for _ in range(3))
        assert np.array_equal(kept(q, v, a), inverse_dynamics(plant.plant, ctx, q, v, a))
    body = plant.plant.GetJointByName(plant.joint_names[-1]).child_body()  # the distal link
    body.SetMass(ctx, body.get_mass(ctx) + 1.0)
    q, v, a = (rng.uniform(-1.0, 1.0, (50, plant.plant.num_velocities())) for _ in range(3))
    fresh = inverse_dynamics_parameters_kept(plant.plant, ctx)(q, v, a)
    assert np.array_equal(fresh, inverse_dynamics(plant.plant, ctx, q, v, a))
    assert not np.array_equal(fresh, kept(q, v, a))  # the old callable kept the old parameters, as documented


def test_toppra_kept_spline_and_constraints_change_nothing():
    """The straight path's spline and the joint velocity / acceleration constraints kept per poses and limits give
    the motion a fresh solve gives, bit for bit."""
    from exo_opt.motion.timing import clear_caches

    q0, q1 = np.array([0.1, -0.4, 0.8]), np.array([1.2, 0.5, -0.3])

    def solve():
        tm = timed_motion(q0, q1, Timing("toppra", 2.0, 9.0), None, 101)
        return tm.path.duration, tm.trajectory.q, tm.trajectory.a, tm.peaks.velocity, tm.peaks.acceleration

    clear_caches()
    cold = solve()
    warm = solve()
    assert cold[0] == warm[0]
    for x, y in zip(cold[1:], warm[1:]):
        assert np.array_equal(x, y)


def test_lean_toppra_kinematic_constraints_are_toppras_but_for_the_description():
    """The joint velocity / acceleration constraints the toppra law builds hold the state toppra's own constructors
    give (every attribute but the description string), so toppra's methods see the same constraint."""
    import toppra.constraint as constraint

    from exo_opt.motion.timing import _lean_kinematic_classes

    lim = np.column_stack([-np.array([1.0, 2.5, 3.0]), np.array([1.0, 2.5, 3.0])])
    for lean, theirs in zip(_lean_kinematic_classes(), (constraint.JointVelocityConstraint,
                                                         constraint.JointAccelerationConstraint)):
        ours, ref = vars(lean(lim)), vars(theirs(lim))
        assert set(ours) == set(ref)
        for key in ref:
            if key != "_format_string":
                assert np.array_equal(ours[key], ref[key]) if isinstance(ref[key], np.ndarray) else ours[key] == ref[key]
    with pytest.raises(ValueError, match="Bad velocity limits"):
        _lean_kinematic_classes()[0](np.array([[1.0, 0.5]]))


def _toppra_problems():
    """(constraints, path, gridpoints) of toppra problems the toppra law meets: kinematic limits only, a torque
    constraint (a nonlinear stand-in for inverse dynamics), a drive-like tight torque limit, a curved spline through
    via-points, and infeasible ones (a torque limit below the static need: no controllable set)."""
    import toppra as ta

    from exo_opt.motion.timing import _kinematic_constraints
    from exo_opt.motion.toppra_constraints import TorqueEnvelopeConstraint

    rng = np.random.default_rng(7)
    out = []
    for trial in range(12):
        n = int(rng.integers(1, 6))
        q0, q1 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        vmax, amax = rng.uniform(0.5, 4.0, n), rng.uniform(2.0, 60.0, n)
        grid = np.linspace(0.0, 1.0, int(rng.integers(3, 160)))
        if trial % 3 == 2:
            points = np.vstack([q0, rng.uniform(-1, 1, (2, n)), q1])
            path = ta.SplineInterpolator(np.linspace(0, 1, 4), points, bc_type="natural")
        else:
            path = ta.SplineInterpolator([0.0, 1.0], np.vstack([q0, q1]), bc_type="natural")
        cons = list(_kinematic_constraints(vmax.tobytes(), amax.tobytes()))
        W = rng.normal(size=(n, n))

        def inv_dyn(q, v, a, W=W, n=n):
            return a @ (W @ W.T + n * np.eye(n)) + 0.4 * v * np.abs(v) + 2.0 * np.sin(q)

        if trial % 4:
            limit = rng.uniform(2.5, 8.0, n) if trial % 4 != 3 else np.full(n, 0.5)  # 0.5 < the static 2 sin(q)
            cons.append(TorqueEnvelopeConstraint(inv_dyn, limit, None, None, np.full(n, 1 - 1e-4)))
        out.append((cons, path, grid))
    return out


def test_lean_toppra_is_toppras_solver_bit_for_bit():
    """The toppra law's TOPPRA (the seidel solver made directly, toppra's two passes written out on floats) returns
    toppra's own TOPPRA's path speeds, accelerations, controllable sets and return code exactly, feasible or not."""
    import toppra.algorithm as algo

    from exo_opt.motion.timing import _lean_toppra_class

    lean = _lean_toppra_class()
    codes = set()
    for cons, path, grid in _toppra_problems():
        for sd_start in (0.0, 0.05):
            ours = lean(cons, path, grid)
            theirs = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
            assert type(ours.solver_wrapper) is type(theirs.solver_wrapper)  # toppra's own choice: seidel
            a = ours.compute_parameterization(sd_start, 0.0, return_data=True)
            b = theirs.compute_parameterization(sd_start, 0.0, return_data=True)
            assert ours.problem_data.return_code == theirs.problem_data.return_code
            codes.add(theirs.problem_data.return_code.name)
            for x, y in zip(a, b):
                assert (x is None and y is None) or (x.shape == y.shape and x.tobytes() == y.tobytes())
    assert {"Ok", "FailUncontrollable"} <= codes  # both outcomes were compared


def test_toppra_kinematic_constraints_keep_their_parameters_per_path_and_gridpoints():
    """The kept parameters are toppra's own for that path and those gridpoints, recomputed for another path or other
    gridpoints, and read-only (nothing may change what the next solve reuses)."""
    import toppra as ta
    import toppra.constraint as constraint

    from exo_opt.motion.timing import _lean_kinematic_classes

    lim = np.column_stack([-np.array([1.0, 2.5]), np.array([1.0, 2.5])])
    p1 = ta.SplineInterpolator([0.0, 1.0], np.array([[0.0, 0.1], [1.0, -0.5]]), bc_type="natural")
    p2 = ta.SplineInterpolator([0.0, 0.5, 1.0], np.array([[0.0, 0.1], [0.7, 0.4], [1.0, -0.5]]), bc_type="natural")
    g1, g2 = np.linspace(0, 1, 11), np.linspace(0, 1, 17)
    for lean, theirs in zip(_lean_kinematic_classes(), (constraint.JointVelocityConstraint,
                                                         constraint.JointAccelerationConstraint)):
        ours, ref = lean(lim), theirs(lim)
        first = ours.compute_constraint_params(p1, g1)
        assert ours.compute_constraint_params(p1, g1) is first  # kept
        for path, grid in ((p1, g1), (p2, g1), (p1, g2), (p2, g2)):
            got, want = ours.compute_constraint_params(path, grid), ref.compute_constraint_params(path, grid)
            for x, y in zip(got, want):
                assert (x is None and y is None) or (x.tobytes() == y.tobytes() and not x.flags.writeable)


def test_accept_states_over_blocks_is_over_their_rows():
    """accept_states on tuples of blocks gives the peaks and verdicts of the stacked rows."""
    from exo_opt.motion.limits import accept_states

    rng = np.random.default_rng(3)
    q, v, a = (rng.normal(size=(2, 30, 3)) for _ in range(3))
    jerk = rng.normal(size=(12, 3))
    for scale in (10.0, 1.5, 1.0):  # loose, near and tight: accepted or not alike
        limits = Limits.make(3, lower=-scale, upper=scale, velocity=scale, acceleration=scale, jerk=scale)
        stacked = accept_states(limits, np.vstack(q), np.vstack(v), np.vstack(a), jerk)
        blocks = accept_states(limits, tuple(q), tuple(v), tuple(a), jerk)
        assert (stacked is None) == (blocks is None)
        if stacked is not None:
            for f in ("velocity", "acceleration", "jerk", "points"):
                assert np.array_equal(getattr(stacked, f), getattr(blocks, f))
