"""Issue 24's cheaper sizing steps, held to the bits of what they replace.

- select._envelope keeps each slope's highest line per run of equal slopes (`_highest_per_slope`, the runs kept per
  q̈ by `_kept_slope_runs`) instead of sorting every line by slope and intercept: the same lines as lexsort's
  (`_envelope(..., sort=True)`, the oracle), ties and ±0 included; and whole requirements built with it against
  the body before it (`_old_joint_requirement`).
- sizing._joint_torques (compiled joint_torques) against its numpy path.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.actuators import select as S


def _old_joint_requirement(joint, motions):
    """select.joint_requirement with lexsort's envelope (the oracle)."""
    motions = [S._as_motion(m) for m in motions]
    taus, qdds, speeds, moments, speed_ms = [], [], [], [], []
    for m in motions:
        t, tau, qd, qdd = [np.asarray(x, float).ravel() for x in (m.t, m.tau, m.qd, m.qdd)]
        w = S.trapezoid_weights(t)
        moments.append([w @ (tau * tau), w @ (tau * qdd), w @ (qdd * qdd)])
        speed_ms.append(w @ (qd * qd))
        taus.append(tau)
        qdds.append(qdd)
        speeds.append(np.abs(qd))
    tau, qdd, speed = (np.concatenate(x) for x in (taus, qdds, speeds))
    moments = np.array(moments)
    return S.JointRequirement(
        joint=joint, motions=tuple(m.name for m in motions), tau=tau, qdd=qdd, speed=speed, rms_moments=moments,
        peak_speed=float(speed.max()), peak_torque=float(np.abs(tau).max()),
        rms_torque=float(np.sqrt(moments[:, 0].max())), peak_acceleration=float(np.abs(qdd).max()),
        rms_speed=float(np.sqrt(max(max(speed_ms), 0.0))),
        probe=np.unique(np.concatenate([[np.argmax(np.abs(tau)), np.argmax(np.abs(qdd)), np.argmax(speed)],
                                        np.linspace(0, len(tau) - 1, 48).astype(int)])),
        envelope=S._envelope(tau, qdd, sort=True))


def _same_bits(a: S.JointRequirement, b: S.JointRequirement) -> None:
    for f in dataclasses.fields(S.JointRequirement):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "envelope":
            assert all(np.asarray(u).tobytes() == np.asarray(v).tobytes() for u, v in zip(x, y))
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), f.name
        else:
            assert np.asarray(x).tobytes() == np.asarray(y).tobytes() or x == y, f.name


def _motions(rng, lengths, rest: bool, ties: bool):
    out = []
    for k, n in enumerate(lengths):
        t = np.cumsum(rng.uniform(0.001, 0.02, n))
        qd, qdd, tau = rng.normal(size=n), rng.normal(size=n) * 10, rng.normal(size=n) * 3
        if rest:  # at rest at both ends: q̇ = q̈ = 0 (ties in slope, ±0 among the lines)
            qd[:3] = qd[-3:] = qdd[:3] = qdd[-3:] = 0.0
            qdd[1] = -0.0
        if ties:  # repeated accelerations and torques (a held pose, a quantised signal)
            qdd = np.round(qdd)
            tau = np.round(tau, 1)
        out.append(S.JointMotion(f"m{k}", t, tau, qd, qdd))
    return out


@pytest.mark.parametrize("rest", [False, True])
@pytest.mark.parametrize("ties", [False, True])
def test_requirements_have_the_lexsort_envelopes_bits(rest, ties):
    rng = np.random.default_rng(7 + 2 * rest + ties)
    for lengths in ([2], [50], [201, 150, 97]):
        motions = _motions(rng, lengths, rest, ties)
        _same_bits(S.joint_requirement("j", motions), _old_joint_requirement("j", motions))
        for _ in range(3):  # other torques along the same motions: the kept slope runs serve them
            other = [dataclasses.replace(m, tau=rng.normal(size=len(m.t)) * 5) for m in motions]
            _same_bits(S.joint_requirement("j", other), _old_joint_requirement("j", other))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([-2.0, -1.0, -0.0, 0.0, 0.5, 1.0, 3.0]),
                          st.sampled_from([-1.0, -0.0, 0.0, 2.0, 7.0])), min_size=1, max_size=40))
def test_highest_line_per_slope_is_the_sorted_envelopes(pairs):
    """The envelope by runs of equal slopes (no sort of the intercepts) has lexsort's bits, ties and ±0 included."""
    qdd, tau = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    got, expected = S._envelope(tau, qdd), S._envelope(tau, qdd, sort=True)
    assert all(g.tobytes() == e.tobytes() for g, e in zip(got, expected))


def test_compiled_joint_torques_have_the_numpy_columns_bits(monkeypatch):
    """sizing._joint_torques (compiled joint_torques) against its numpy path (TorqueBasis.torques' column) on the
    glowinski9 bases, with zero, -0.0 and mixed masses at every joint."""
    from exo_opt.actuators import sizing
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.rnea import compiled_kernels_available

    if not compiled_kernels_available():
        pytest.skip("numba is not installed")
    design = dev.design()
    bases = sizing.build_bases(design, [m.name for m in design.motions], 41)
    labels = list(bases[0].unit)
    rng = np.random.default_rng(11)
    numpy_path = []
    for trial in range(6):
        masses = {k: float(rng.choice([0.0, -0.0, rng.uniform(0.05, 2.0)])) for k in labels}
        if trial == 0:
            masses = {k: 0.0 for k in labels}
        for j in range(bases[0].base.shape[1]):
            got = sizing._joint_torques(bases, j, masses)
            with monkeypatch.context() as m:
                m.setattr("exo_opt.rnea.compiled_kernel", lambda name: None)
                expected = sizing._joint_torques(bases, j, masses)
            numpy_path.append(expected)
            assert [g.tobytes() for g in got] == [e.tobytes() for e in expected]
            assert all(np.array_equal(e, b.torques(masses)[:, j]) for e, b in zip(expected, bases))
    assert len(numpy_path) == 6 * bases[0].base.shape[1]
