"""Inverse dynamics along sampled trajectories with Drake's MultibodyPlant (gravity included).

tau = M(q) a + C(q, v) v - tau_g(q) - tau_force_elements: Drake's `CalcInverseDynamics` with the
plant's force elements (gravity, joint damping) as applied forces. Whole trajectories go through
the reduced-tree recursive Newton–Euler pass of exo_opt.rnea (same numbers, all samples in one
call) where it covers the plant; otherwise, and with `method="drake"`, Drake runs per sample.
`inverse_dynamics_at_sample` is the lean one-sample-at-a-time Drake path (the per-sample fallback uses it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ExoOptError


@dataclass(frozen=True)
class TorqueSeries:
    """Joint torques and mechanical power along a trajectory (SI, joint order of the plant)."""

    joints: tuple[str, ...]
    t: np.ndarray  # (N,)
    q: np.ndarray  # (N, n)
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray  # (N, n) N·m
    power: np.ndarray  # (N, n) W, tau * v

    @property
    def peak_abs_tau(self) -> np.ndarray:
        return np.abs(self.tau).max(axis=0)

    @property
    def rms_tau(self) -> np.ndarray:
        # np.trapezoid(tau**2, t, axis=0)'s own operations, in its order (the same bits), without its
        # argument handling (~40 µs a call: population sweeps call it once per subject)
        y = self.tau**2
        return np.sqrt((np.diff(self.t)[:, None] * (y[1:] + y[:-1]) / 2.0).sum(0) / (self.t[-1] - self.t[0]))

    @property
    def peak_abs_power(self) -> np.ndarray:
        return np.abs(self.power).max(axis=0)

    def summary(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(peak_abs_tau, rms_tau, peak_abs_power) at once: the same bits as the three properties, in
        one compiled pass where numba is installed (~2 µs instead of ~60 µs for 201 samples x 9 joints:
        a population sweep summarises every subject)."""
        from .rnea import compiled_kernels_available

        tau = self.tau
        # one joint: numpy sums a contiguous column pairwise, not row by row; the properties then
        if not (compiled_kernels_available() and tau.ndim == 2 and tau.shape[1] >= 2 and len(self.t) >= 2
                and tau.dtype == float
                and self.v.shape == tau.shape and self.t.dtype == float):
            return self.peak_abs_tau, self.rms_tau, self.peak_abs_power
        from . import _rnea_numba

        out = np.empty((3, tau.shape[1]))
        _rnea_numba.series_summary(np.ascontiguousarray(tau), np.ascontiguousarray(self.v, dtype=float),
                                   np.ascontiguousarray(self.t), out[0], out[1], out[2])
        return out[0], out[1], out[2]

    def by_joint(self, values: np.ndarray) -> dict[str, float]:
        return {j: float(x) for j, x in zip(self.joints, values)}


def validated_trajectory(plant, q, v, a):
    """q, v, a as float (N, nv) arrays of one length, finite; ExoOptError naming the input otherwise."""
    q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
    n = plant.num_velocities()
    for name, x in (("q", q), ("v", v), ("a", a)):
        if x.ndim != 2 or x.shape[1] != n:
            raise ExoOptError(f"trajectory {name} has shape {x.shape}; expected (samples, {n})")
        if not np.all(np.isfinite(x)):
            raise ExoOptError(f"trajectory {name} contains NaN or inf")
    if q.shape[0] != v.shape[0] or q.shape[0] != a.shape[0]:
        raise ExoOptError(f"trajectory q, v, a have {q.shape[0]}, {v.shape[0]}, {a.shape[0]} samples; "
                          "give the same number of each")
    return q, v, a


# Below this many samples Drake's per-sample call beats the reduced tree's fixed cost (reading its
# parameters from the Context, ~0.1-0.25 ms, and for numpy some 500 array operations, ~0.5 ms):
# crossovers of `benchmarks/bench_inverse_dynamics.py --crossover` on glowinski9_exo were between
# 32 and 64 samples (numpy) and 8 and 16 (compiled).
RNEA_MIN_SAMPLES = {"numpy": 64, "compiled": 16}
METHODS = ("auto", "rnea", "drake")


def inverse_dynamics(plant, context, q: np.ndarray, v: np.ndarray, a: np.ndarray, *,
                     method: str = "auto", kernel: str = "auto") -> np.ndarray:
    """Generalized forces (N, nv) that produce accelerations a at states (q, v), gravity included.

    method: "auto" (the reduced-tree pass of exo_opt.rnea where it covers the plant and the
    trajectory has RNEA_MIN_SAMPLES samples or more; Drake otherwise), "rnea" (the reduced tree,
    or an error saying why not), "drake" (Drake's CalcInverseDynamics per sample). All give the
    same torques to ~1e-13 N·m.
    kernel: the reduced tree's kernel, "auto", "numpy" or "numba" (see exo_opt.rnea).
    The Drake path leaves the last sample's state in `context`; the reduced tree leaves it as it was.
    """
    if method not in METHODS:
        raise ExoOptError(f"inverse dynamics method {method!r}: use one of {', '.join(METHODS)}")
    q, v, a = validated_trajectory(plant, q, v, a)
    if method == "rnea" or (method == "auto" and q.shape[0] >= _rnea_min_samples()):
        tau = _reduced_tree_inverse_dynamics(plant, context, q, v, a, kernel)
        if tau is not None:
            return tau
        if method == "rnea":
            from .rnea import unsupported_reason

            raise ExoOptError(f"the reduced-tree inverse dynamics does not cover this plant: "
                              f"{unsupported_reason(plant) or 'its Context (gravity on some bodies only)'}; "
                              "use method='drake'")
    return drake_inverse_dynamics(plant, context, q, v, a)


def _rnea_min_samples() -> int:
    from .rnea import compiled_kernels_enabled

    return RNEA_MIN_SAMPLES["compiled" if compiled_kernels_enabled() else "numpy"]


def _reduced_tree_inverse_dynamics(plant, context, q, v, a, kernel):
    from .rnea import reduced_tree, rnea, tree_parameters

    tree = reduced_tree(plant)
    params = None if tree is None else tree_parameters(plant, context, tree)
    return None if params is None else rnea(tree, params, q, v, a, kernel)


def inverse_dynamics_parameters_kept(plant, context):
    """f(q, v, a) -> `inverse_dynamics(plant, context, q, v, a)` (method and kernel "auto"), the same torques, for a
    caller that calls it several times while `context`'s parameters stay as they are (e.g. one timed motion:
    exo_opt.pipeline.timed): the reduced tree's parameters are read from `context` on the first call that uses the
    tree and kept (a read costs ~0.1 ms: a Context copy and 4 Drake calls per joint)."""
    kept = []

    def f(q, v, a):
        q, v, a = validated_trajectory(plant, q, v, a)
        if q.shape[0] >= _rnea_min_samples():
            from .rnea import reduced_tree, rnea, tree_parameters

            tree = reduced_tree(plant)
            if tree is not None:
                if not kept:
                    kept.append(tree_parameters(plant, context, tree))
                if kept[0] is not None:
                    return rnea(tree, kept[0], q, v, a, "auto")
        return drake_inverse_dynamics(plant, context, q, v, a)

    return f


def drake_inverse_dynamics(plant, context, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Drake's CalcInverseDynamics with the force elements, one sample at a time.

    q, v, a: (N, nv) float arrays as `validated_trajectory` returns them (not checked again here).
    """
    at_sample = inverse_dynamics_at_sample(plant, context)
    tau = np.empty_like(a)
    for k in range(q.shape[0]):
        tau[k] = at_sample(q[k], v[k], a[k])
    return tau


def inverse_dynamics_at_sample(plant, context):
    """f(q, v, a) -> tau for one sample (nv-vectors): Drake's calls with nothing else per call.

    For callers that need one sample at a time many times (the per-sample Drake fallback of
    `inverse_dynamics`, benchmarks): the MultibodyForces, the state buffer and the bound methods are made once, and
    `context` is reused (its state is overwritten at each call; its parameters are read by Drake
    at each call, so changes to them are seen). The inputs are not checked (the caller's code, not
    a user, supplies them; Drake refuses wrong sizes).
    """
    from pydrake.multibody.tree import MultibodyForces

    forces = MultibodyForces(plant)
    n = plant.num_positions()
    x = np.empty(n + plant.num_velocities())
    set_state = plant.SetPositionsAndVelocities
    force_elements = plant.CalcForceElementsContribution
    calc = plant.CalcInverseDynamics

    def at_sample(q, v, a):
        x[:n] = q
        x[n:] = v
        set_state(context, x)
        force_elements(context, forces)
        return calc(context, a, forces)

    return at_sample


def gravity_torques(plant, context, q: np.ndarray) -> np.ndarray:
    """Joint torques that hold the plant still at each pose q (N, nv): -tau_g(q)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.empty((q.shape[0], plant.num_velocities()))
    for k in range(q.shape[0]):
        plant.SetPositions(context, q[k])
        out[k] = -plant.CalcGravityGeneralizedForces(context)
    return out


def energy(plant, context, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy (J) at each sample."""
    q, v = np.atleast_2d(q), np.atleast_2d(v)
    ke, pe = np.empty(len(q)), np.empty(len(q))
    for k in range(len(q)):
        plant.SetPositions(context, q[k])
        plant.SetVelocities(context, v[k])
        ke[k] = plant.CalcKineticEnergy(context)
        pe[k] = plant.CalcPotentialEnergy(context)
    return ke, pe


def torque_series(plant, context, joints, t, q, v, a) -> TorqueSeries:
    """Inverse dynamics plus power along (t, q, v, a)."""
    tau = inverse_dynamics(plant, context, q, v, a)
    return TorqueSeries(tuple(joints), np.asarray(t), np.asarray(q), np.asarray(v), np.asarray(a), tau, tau * v)


def trapezoid_weights(t: np.ndarray) -> np.ndarray:
    """Weights w (sum 1) with w @ x the time-weighted (trapezoidal) mean of samples x at strictly increasing t."""
    dt = np.diff(t)
    w = np.zeros(len(t))
    w[:-1] += dt / 2
    w[1:] += dt / 2
    return w / (t[-1] - t[0])
