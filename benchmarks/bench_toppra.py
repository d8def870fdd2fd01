"""Time toppra under velocity, acceleration and joint-torque limits on the 7-joint glowinski9 model.

The same straight joint path (variant 1), the same limits (|v| <= 3 rad/s, |a| <= 50 rad/s²,
|τ| <= 5, 5, 23, 7.5, 2, 2, 2 N·m), 100 gridpoints, the Interpolation discretisation, three ways:

- project: exo_opt.pipeline.timed(design, motion, Timing("toppra", ...)), the command's path: the batched torque
  constraint (one inverse-dynamics call for all 3·100 path coefficients), the solve, and the
  verification of its output (both ends at rest, every gridpoint from both sides, every interval
  midpoint, interior maxima) and the output samples with their torques;
- bare toppra: toppra.algorithm.TOPPRA with JointVelocity/JointAcceleration/JointTorqueConstraint
  and a plain Drake inverse-dynamics callable (3 calls per gridpoint), then the same output samples
  and their torques, unverified;
- Drake: pydrake.multibody.optimization.Toppra (its own context, limits through AddJoint*Limit),
  the s(t) it returns composed with the path, then the same output samples and their torques.

"project, cold caches" is project with the toppra objects kept per poses and limits made afresh. Prints the
median wall time per solve of each over --repeats runs (range, CPU median), the ratios project / bare and
project / Drake, and the durations (they must agree within DURATION_RTOL: the project asks toppra
for 1e-4 below every torque limit, and Drake's discretisation differs in detail).

Then ruckig (same path ends, |v| <= 3, |a| <= 50, |jerk| <= JMAX): the command path (pipeline.timed)
(torques along the output samples and their verification) beside bare ruckig sampled at the same
times. CPU times are printed beside the wall times (the machine is shared).

    python benchmarks/bench_toppra.py [--repeats 15] [--samples 201]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # as exo_opt.cli.main sets them
    os.environ.setdefault(_name, "1")

import numpy as np  # noqa: E402

GRIDPOINTS = 100
VMAX, AMAX = 3.0, 50.0
TAU = np.array([5, 5, 23, 7.5, 2, 2, 2.0])
DURATION_RTOL = 1e-2
JMAX = 1000.0  # rad/s^3, ruckig's jerk limit


def setup():
    from exo_opt.devices.glowinski9 import model as g9
    from exo_opt.pipeline import endpoints

    design = g9.design()
    plant = design.plant()
    q0, q1 = endpoints(plant, design.motion("variant1"))
    return plant, q0, q1


def project(plant, q0, q1, samples):
    """The path `exo-opt torques glowinski9 --motion variant1 --timing toppra --max-vel 3 --max-acc 50 --max-tau
    ...` takes: exo_opt.pipeline.timed on the design's plant (its Context made once, as the command makes it),
    the torque-limited solve, its verification and the torques at the output samples."""
    from exo_opt.motion.timing import Timing
    from exo_opt.pipeline import timed

    if not _CMD:
        ruckig_project(plant, q0, q1, 3)
    design, motion, ctx = _CMD[0]
    tm = timed(design, motion, Timing("toppra", VMAX, AMAX, None, tuple(TAU)), samples, context=ctx)
    assert tm.info["gridpoints"] == GRIDPOINTS
    return tm.path.duration, tm.tau


def project_cold(plant, q0, q1, samples):
    """project, with the toppra objects the project keeps per poses and limits (the straight path's spline, the
    joint velocity / acceleration constraints with the parameters they keep per path and gridpoints:
    exo_opt.motion.timing.clear_caches) made afresh, as in a process's first solve of a motion."""
    from exo_opt.motion.timing import clear_caches

    clear_caches()
    return project(plant, q0, q1, samples)


def bare(plant, q0, q1, samples, inv_dyn=None):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from pydrake.multibody.tree import MultibodyForces

    if inv_dyn is None:
        p = plant.plant
        ctx = p.CreateDefaultContext()
        forces = MultibodyForces(p)

        def inv_dyn(q, v, a):
            p.SetPositionsAndVelocities(ctx, np.concatenate([q, v]))
            p.CalcForceElementsContribution(ctx, forces)
            return p.CalcInverseDynamics(ctx, a, forces)

    n = q0.size
    path = ta.SplineInterpolator([0.0, 1.0], np.vstack([q0, q1]), bc_type="natural")
    cons = [constraint.JointVelocityConstraint(np.column_stack([-np.full(n, VMAX), np.full(n, VMAX)])),
            constraint.JointAccelerationConstraint(np.column_stack([-np.full(n, AMAX), np.full(n, AMAX)])),
            constraint.JointTorqueConstraint(inv_dyn, np.column_stack([-TAU, TAU]), np.zeros(n),
                                             discretization_scheme=constraint.DiscretizationType.Interpolation)]
    traj = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, 1, GRIDPOINTS),
                       parametrizer="ParametrizeConstAccel").compute_trajectory(0.0, 0.0)
    t = np.linspace(0.0, traj.duration, samples)
    q, v, a = traj(t), traj(t, 1), traj(t, 2)
    tau = np.array([inv_dyn(q[k], v[k], a[k]) for k in range(samples)])
    return float(traj.duration), tau


_PIN = []


def bare_pinocchio(plant, q0, q1, samples):
    """bare toppra with Pinocchio's RNEA as the callable (the model built once, from the same plant)."""
    import pinocchio as pin

    from bench_inverse_dynamics import pinocchio_model_from_plant

    if not _PIN:
        model = pinocchio_model_from_plant(plant.plant, plant.plant.CreateDefaultContext())
        _PIN.append((model, model.createData()))
    model, data = _PIN[0]
    return bare(plant, q0, q1, samples, lambda q, v, a: pin.rnea(model, data, q, v, a))


_CMD = []


def ruckig_project(plant, q0, q1, samples):
    """The path `exo-opt torques glowinski9 --motion variant1 --timing ruckig --max-vel 3 --max-acc 50
    --max-jerk 1000` takes: exo_opt.pipeline.timed (timed_motion on the design's plant, its Context made once
    as the command makes it), torques at the output samples and the verification."""
    from exo_opt.devices.glowinski9 import model as g9
    from exo_opt.motion.timing import Timing
    from exo_opt.pipeline import timed

    if not _CMD:
        design = g9.design()
        _CMD.append((design, design.motion("variant1"), design.plant().new_context()))
    design, motion, ctx = _CMD[0]
    tm = timed(design, motion, Timing("ruckig", VMAX, AMAX, JMAX), samples, context=ctx)
    return tm.path.duration, tm.tau


def ruckig_project_no_torques(plant, q0, q1, samples):
    """ruckig_project without the torques at the output samples (exo_opt.pipeline.motion_trajectory's path:
    the timed motion and its verification only, what bare ruckig is asked for)."""
    from exo_opt.motion.timing import Timing
    from exo_opt.pipeline import timed

    if not _CMD:
        ruckig_project(plant, q0, q1, 3)
    design, motion, ctx = _CMD[0]
    tm = timed(design, motion, Timing("ruckig", VMAX, AMAX, JMAX), samples, context=ctx, torques=False)
    return tm.path.duration, tm.trajectory.q


def ruckig_bare(plant, q0, q1, samples, states=False):
    """ruckig's offline trajectory, sampled at the output times (no torques, no verification)."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    n = q0.size
    inp = InputParameter(n)
    inp.current_position, inp.target_position = list(q0), list(q1)
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [VMAX] * n, [AMAX] * n, [JMAX] * n
    traj = Trajectory(n)
    assert Ruckig(n).calculate(inp, traj) == Result.Working
    out = [traj.at_time(t) for t in np.linspace(0.0, traj.duration, samples)]
    if states:  # (samples, 3, n): q, v, a
        return float(traj.duration), np.array(out)
    return float(traj.duration), np.array([o[0] for o in out])


def ruckig_bare_pinocchio(plant, q0, q1, samples):
    """bare ruckig, then the torques at its output samples with Pinocchio's RNEA, one call per sample (the model
    built once): the same work as the command's path with torques, minus the verification."""
    import pinocchio as pin

    if not _PIN:
        bare_pinocchio(plant, q0, q1, 3)
    model, data = _PIN[0]
    T, x = ruckig_bare(plant, q0, q1, samples, states=True)
    return T, np.array([pin.rnea(model, data, s[0], s[1], s[2]) for s in x])


def ruckig_bare_kernel(plant, q0, q1, samples):
    """bare ruckig, then the torques at its output samples with this project's batched inverse dynamics (the
    command's torque call: exo_opt.dynamics.inverse_dynamics on the design's Context, parameters read per call)."""
    from exo_opt.dynamics import inverse_dynamics

    if not _CMD:
        ruckig_project(plant, q0, q1, 3)
    design, _, ctx = _CMD[0]
    T, x = ruckig_bare(plant, q0, q1, samples, states=True)
    return T, inverse_dynamics(design.plant().plant, ctx, x[:, 0], x[:, 1], x[:, 2])


def drake(plant, q0, q1, samples):
    from pydrake.multibody.optimization import Toppra
    from pydrake.multibody.tree import MultibodyForces
    from pydrake.trajectories import PiecewisePolynomial

    p = plant.plant
    n = q0.size
    path = PiecewisePolynomial.FirstOrderHold([0.0, 1.0], np.column_stack([q0, q1]))
    toppra = Toppra(path, p, np.linspace(0.0, 1.0, GRIDPOINTS))
    toppra.AddJointVelocityLimit(-np.full(n, VMAX), np.full(n, VMAX))
    toppra.AddJointAccelerationLimit(-np.full(n, AMAX), np.full(n, AMAX))
    toppra.AddJointTorqueLimit(-TAU, TAU)
    s_traj = toppra.SolvePathParameterization()
    T = s_traj.end_time()
    t = np.linspace(0.0, T, samples)
    s = np.array([s_traj.value(tk)[0, 0] for tk in t])
    sd = np.array([s_traj.EvalDerivative(tk, 1)[0, 0] for tk in t])
    sdd = np.array([s_traj.EvalDerivative(tk, 2)[0, 0] for tk in t])
    dq = q1 - q0
    q, v, a = q0 + np.outer(np.clip(s, 0, 1), dq), np.outer(sd, dq), np.outer(sdd, dq)
    ctx = p.CreateDefaultContext()
    forces = MultibodyForces(p)
    tau = np.empty_like(q)
    for k in range(samples):
        p.SetPositionsAndVelocities(ctx, np.concatenate([q[k], v[k]]))
        p.CalcForceElementsContribution(ctx, forces)
        tau[k] = p.CalcInverseDynamics(ctx, a[k], forces)
    return float(T), tau


def _has_pinocchio() -> bool:
    import importlib.util

    return importlib.util.find_spec("pinocchio") is not None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--samples", type=int, default=201, help="output samples (trajectory and torques)")
    ap.add_argument("--only", choices=("toppra", "ruckig"), help="time one law and its peers only")
    args = ap.parse_args(argv)
    plant, q0, q1 = setup()
    runs = {} if args.only == "ruckig" else {"project": project, "project, cold caches": project_cold,
                                              "bare toppra": bare, "Drake Toppra": drake}
    try:
        import pinocchio  # noqa: F401

        if args.only != "ruckig":
            runs["bare toppra, Pinocchio"] = bare_pinocchio
    except ImportError:
        print("(Pinocchio not installed: pip install pin; no Pinocchio peer)")
    timing_runs = {} if args.only == "toppra" else {"ruckig project": ruckig_project,
                                                         "ruckig project, no torques": ruckig_project_no_torques,
                                                         "ruckig bare": ruckig_bare,
                                                         "ruckig bare + our torques": ruckig_bare_kernel}
    if args.only != "toppra" and _has_pinocchio():
        timing_runs["ruckig bare + Pinocchio"] = ruckig_bare_pinocchio
    for f in (*runs.values(), *timing_runs.values()):  # warm up: imports, plant caches
        f(plant, q0, q1, args.samples)
    times = {k: [] for k in (*runs, *timing_runs)}
    cpu = {k: [] for k in times}
    durations = {}
    peaks, torques = {}, {}
    for _ in range(args.repeats):
        for name, f in (*runs.items(), *timing_runs.items()):  # interleaved, so machine noise hits all alike
            time.sleep(0.002)  # yield first: on a shared machine a call right after a long one is often preempted
            t0, c0 = time.perf_counter(), time.process_time()
            T, tau = f(plant, q0, q1, args.samples)
            times[name].append(time.perf_counter() - t0)
            cpu[name].append(time.process_time() - c0)
            durations[name] = T
            if name in runs:
                peaks[name] = np.max(np.abs(tau), axis=0) / TAU
            elif name in ("ruckig project", "ruckig bare + Pinocchio", "ruckig bare + our torques"):
                torques[name] = tau
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"toppra on glowinski9 variant 1: {GRIDPOINTS} gridpoints, |v|<={VMAX} rad/s, |a|<={AMAX} rad/s², "
          f"|tau|<={TAU.tolist()} N·m, {args.samples} output samples, {args.repeats} repeats")
    print(f"{'':24s} {'median ms':>10s} {'range ms':>15s} {'CPU ms':>8s} {'duration s':>11s} {'max |tau|/limit':>16s}")
    for k in times:
        peak = f"{np.max(peaks[k]):16.6f}" if k in peaks else f"{'-':>16s}"
        print(f"{k:24s} {1e3 * med[k]:10.2f} {1e3 * min(times[k]):7.2f}-{1e3 * max(times[k]):<7.2f} "
              f"{1e3 * statistics.median(cpu[k]):8.2f} {durations[k]:11.5f} {peak}")
    mc = {k: statistics.median(v) for k, v in cpu.items()}

    def spread(a, b) -> str:
        """The per-repeat CPU ratios a_i / b_i (each pair run back to back in one interleaved round): median and
        range, beside the ratio of the medians."""
        r = [x / y for x, y in zip(cpu[a], cpu[b])]
        return f"per-repeat CPU ratio median {statistics.median(r):.2f}, range {min(r):.2f}-{max(r):.2f}"

    agree = True
    if runs:
        print(f"ratio project / bare toppra  = {med['project'] / med['bare toppra']:.2f}")
        print(f"ratio project / Drake Toppra = {med['project'] / med['Drake Toppra']:.2f}")
        if "bare toppra, Pinocchio" in med:
            for k in ("project", "project, cold caches"):
                print(f"ratio {k} / bare toppra with a Pinocchio callable = "
                      f"{med[k] / med['bare toppra, Pinocchio']:.2f} (CPU {mc[k] / mc['bare toppra, Pinocchio']:.2f}; "
                      f"{spread(k, 'bare toppra, Pinocchio')})")
        ref = durations["project"]
        agree = all(abs(durations[k] - ref) <= DURATION_RTOL * ref for k in runs)
    if timing_runs:
        def ratio(a, b, what):
            print(f"ratio {a} / {b} = {med[a] / med[b]:.2f} (CPU {mc[a] / mc[b]:.2f}; {spread(a, b)}){what}")

        print(f"ruckig, jerk limit {JMAX:g} rad/s³. 'ruckig project' is the command's path: the timing, the torques at "
              f"the {args.samples} output samples and both rest poses, and the verification (every limit at the output "
              "samples, both ends at rest and the profile's exact extrema); 'no torques' leaves the torques out.")
        ratio("ruckig project, no torques", "ruckig bare", " -- the same work: timing and samples (the project "
              "also verifies)")
        if "ruckig bare + Pinocchio" in med:
            ratio("ruckig project", "ruckig bare + Pinocchio", " -- the same work: timing, samples, torques at the "
                  "samples (the project also verifies)")
        ratio("ruckig project", "ruckig bare + our torques", " -- the same work, the peer's torques by our kernel")
        ratio("ruckig project", "ruckig bare", " -- NOT the same work: the peer computes no torques")
        for k in torques:
            if k != "ruckig project":
                print(f"max |tau| difference, ruckig project vs {k}: "
                      f"{np.max(np.abs(torques[k] - torques['ruckig project'])):.2e} N·m")
        agree = agree and abs(durations["ruckig project"] - durations["ruckig bare"]) <= 1e-9 * durations["ruckig bare"]
    print(f"durations agree within {DURATION_RTOL:.0%}: {'yes' if agree else 'NO'}")
    return 0 if agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
