"""Every timing law keeps every limit it was given, at every sample, ends included (property tests).

The check here is independent of exo_opt.motion.limits: the law's exact path is sampled on a fresh
fine grid (2001 states plus both ends at rest) and the torques come from a fresh Drake context.
Tolerance: 1e-6 relative + 1e-9 absolute (solver round-off), the same as the verifier's.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.motion.timing import Timing, timed_motion

PLANT = g9.load(True)
NAMES = PLANT.joint_names
K4, K5 = NAMES.index("z4_shoulder_flexion"), NAMES.index("z5_elbow_flexion")
DEG = np.pi / 180


def inv_dyn(q, v, a):
    return inverse_dynamics(PLANT.plant, CONTEXT, q, v, a)


CONTEXT = PLANT.new_context()


def within(value, limit):
    return np.all(value <= limit * (1 + 1e-6) + 1e-9)


def assert_keeps(tm, limits_given, smooth_ends: bool = True):
    """Independent check of a returned TimedMotion on a fresh fine grid, the ends at rest included."""
    path = tm.path
    t = np.linspace(0.0, path.duration, 2001)
    q, v, a = path.state(t)
    ctx = PLANT.new_context()
    tau = inverse_dynamics(PLANT.plant, ctx, q, v, a)
    z = np.zeros((2, len(NAMES)))
    tau_rest = inverse_dynamics(PLANT.plant, ctx, np.vstack([path.q_start, path.q_end]), z, z)
    vmax, amax, jmax, tmax = limits_given
    assert within(np.abs(v), vmax) and within(np.abs(tm.trajectory.v), vmax)
    if amax is not None:
        assert within(np.abs(a), amax) and within(np.abs(tm.trajectory.a), amax)
    if jmax is not None and path.jerk_of is not None:
        assert within(np.abs(path.jerk(t)), jmax)
    if tmax is not None:
        assert within(np.abs(tau), tmax) and within(np.abs(tau_rest), tmax) and within(np.abs(tm.tau), tmax)
    assert np.all(q >= PLANT.lower - 1e-9) and np.all(q <= PLANT.upper + 1e-9)
    # the output samples are the path's, ends exactly at rest at the end poses
    np.testing.assert_allclose(tm.trajectory.q[[0, -1]], [path.q_start, path.q_end], atol=1e-12)
    assert np.all(tm.trajectory.v[[0, -1]] == 0.0)
    # a at the ends is the law's one-sided value (exo_opt.motion.profiles.TimedPath.sample): the path's own, and
    # zero to round-off for the smooth laws (cosine: sin(2π) = -2.4e-16 of the peak)
    a_ends = path.state(np.array([0.0, path.duration]))[2]
    np.testing.assert_allclose(tm.trajectory.a[[0, -1]], a_ends, rtol=0, atol=1e-12)
    if smooth_ends:  # every law but toppra (piecewise-constant s̈) starts and stops with zero acceleration
        assert np.all(np.abs(a_ends) <= 1e-12 * (1.0 + np.max(np.abs(a))))
    # the reported peaks match the fine grid's: the checker's grid (DENSE_POINTS) misses a smooth peak by
    # O(h²) ~ 1e-5 relative; near-binding ones are refined to the solver tolerance
    assert np.all(tm.peaks.velocity >= np.max(np.abs(v), axis=0) * (1 - 1e-4))
    if tm.peaks.torque is not None:
        assert np.all(tm.peaks.torque >= np.max(np.abs(tau), axis=0) * (1 - 1e-4) - 1e-9)


poses = st.tuples(st.floats(-80, 0), st.floats(0, 120), st.floats(-80, 0), st.floats(0, 120)).filter(
    lambda p: abs(p[0] - p[2]) + abs(p[1] - p[3]) > 10)


def end_poses(p):
    q0, q1 = PLANT.default_q.copy(), PLANT.default_q.copy()
    q0[[K4, K5]] = np.array(p[:2]) * DEG
    q1[[K4, K5]] = np.array(p[2:]) * DEG
    return q0, q1


def static_need(q0, q1):
    z = np.zeros((2, len(NAMES)))
    return np.max(np.abs(inv_dyn(np.vstack([q0, q1]), z, z)), axis=0)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=poses, law=st.sampled_from(["cosine", "minjerk", "toppra", "ruckig"]), vmax=st.floats(0.3, 3.0),
       amax=st.floats(0.5, 30.0), jmax=st.floats(2.0, 200.0), margin=st.floats(0.9, 2.0),
       duration=st.floats(0.3, 4.0), samples=st.integers(3, 300))
def test_every_law_keeps_its_limits_or_refuses(p, law, vmax, amax, jmax, margin, duration, samples):
    q0, q1 = end_poses(p)
    # torque limits around the static holding torques: some requests are infeasible on purpose
    tlim = margin * static_need(q0, q1) + 0.5
    acc = amax if law != "cosine" or margin > 1.5 else None  # cosine/minjerk: limits are checked, not shaped
    timing = Timing(law, vmax, acc, jmax if law in ("ruckig", "cosine", "minjerk") else None, tuple(tlim))
    try:
        tm = timed_motion(q0, q1, timing, duration if law in ("cosine", "minjerk") else None, samples, inv_dyn,
                          NAMES, lower=PLANT.lower, upper=PLANT.upper)
    except ExoOptError as exc:
        msg = str(exc)
        assert any(n in msg for n in NAMES) or "no timing" in msg or "stop the motion" in msg, msg
        return
    assert_keeps(tm, (vmax, acc, jmax if law != "toppra" else None, tlim), smooth_ends=law != "toppra")
    if law in ("cosine", "minjerk"):
        assert tm.path.duration == pytest.approx(duration)


def test_optimal_keeps_its_limits():
    """Bounded examples of the optimal law (a SNOPT solve each): acceleration, jerk, torque limits kept."""
    from exo_opt.pipeline import timed

    design = g9.design()
    for amax, jmax, tau4 in ((4.0, None, None), (3.0, 8.0, 24.0)):
        torque = None if tau4 is None else tuple(tau4 if j == K4 else np.inf for j in range(len(NAMES)))
        tm = timed(design, design.motion("variant1"), Timing("optimal", None, amax, jmax, torque), 201)
        jerk_lim = jmax if jmax is not None else tm.info["jerk_limit_rad_s3"]
        assert_keeps(tm, (3.0, amax, jerk_lim, None if torque is None else np.array(torque)))
