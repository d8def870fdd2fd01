"""The population sweep as `exo-opt sweep glowinski9 --body-mass-kg ... --height-m ...` evaluates it, beside Pinocchio.

The same config `population_sweep` builds (exo_opt.sweeps.population.population_config: task torques, glowinski9
with the exoskeleton, motion variant3, 201 samples by default, the grid body mass x height), its
points evaluated by the task's batch function on a warm per-process state (`run_batch`, what every
chunk of the serial runner and of each pool worker calls), timed per repeat:
- a process's first chunk: a fresh basis cache, parameter map and anchor torques (exo_opt.sweeps.linear:
  one Drake Context at the check point, Drake's parameters read there, the ParameterMap read from it, then
  the motion's anchors: their reduced-tree passes and the check against Drake's parameters in one compiled
  call), whatever the number of subjects;
- a further motion in that process: its anchors and check only (the model's parameter map and Drake's
  check-point parameters kept: they do not depend on the motion);
- the anchors kept (every chunk of a process after its first), and the first chunk's fixed cost alone.
Beside it: the per-point Context path of before (a Context clone, set_subject and a parameter read per point,
then the same basis), and Pinocchio's RNEA in a Python loop over the samples of each subject, on a Pinocchio
model built from that subject's Drake Context (untimed: the peer gets its models for free). Every subject's
peak torques are checked against Pinocchio's. Prints medians and ranges of the repeats per subject-sample,
wall and CPU time, and the ratios to Pinocchio measured in this run (the machine is shared: judge by CPU).

    python benchmarks/bench_population_sweep.py [--masses 6,60] [--heights 5] [--samples 201] [--repeats 5]

--masses: a comma-separated list, one population per entry (default 6 and 60 masses x 5 heights: 30 and 300
subjects, the issue's two cases), each measured and printed in turn in the same run.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from bench_inverse_dynamics import pinocchio_model_from_plant


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--masses", default="6,60", help="comma-separated numbers of body masses (one run each)")
    parser.add_argument("--heights", type=int, default=5)
    parser.add_argument("--samples", type=int, default=201)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    try:
        counts = [int(x) for x in str(args.masses).split(",")]
    except ValueError:
        parser.error(f"--masses {args.masses!r}: give whole numbers separated by commas, e.g. 6,60")
    for k, count in enumerate(counts):
        if k:
            print()
        population(count, args)
    return 0


def population(n_masses: int, args) -> None:
    import pinocchio as pin

    from exo_opt.devices import builtin_designs
    from exo_opt.design import load_design
    from exo_opt.sweeps.population import population_config
    from exo_opt.sweeps import linear, make_plan, parse_config
    from exo_opt.sweeps import tasks as T
    from exo_opt.sweeps.task import point_values, state_for

    design = load_design(builtin_designs()["glowinski9"])
    masses = np.linspace(50.0, 110.0, n_masses)
    heights = np.linspace(1.55, 1.95, args.heights)
    text = population_config(design, masses, heights, "variant3", True, args.samples)
    plan = make_plan(parse_config(text, Path(design.path).parent / "population-sweep.toml"), T.ENGINE_TASKS)
    state = state_for(plan.task, plan.model, plan.loader)
    points = [point_values(state, p) for p in plan.points]
    n_subjects = len(points)

    def fresh(keep_map=False):
        state.bases = linear.BasisCache()
        state.__dict__.pop("_subject_torques", None)
        if not keep_map:
            state.__dict__.pop("_parameter_maps", None)

    def project():
        fresh()
        return T.torques_batch(state, points)

    def per_context():  # the path of before: a Context per point, then the same basis
        fresh()
        real = linear.subject_torques
        linear.subject_torques = lambda *args: None
        try:
            return T.torques_batch(state, points)
        finally:
            linear.subject_torques = real

    # Pinocchio: one model per subject from its Drake Context (untimed), RNEA per sample (timed)
    motion = state.motion(points[0])
    traj = state.trajectory(points[0], motion, state.context(points[0])[1])
    q, v, a = traj.q, traj.v, traj.a
    plant = design.plant(True).plant
    models = []
    for p in points:
        _, ctx = state.context(p)
        models.append(pinocchio_model_from_plant(plant, ctx))
    datas = [m.createData() for m in models]

    def pinocchio():
        out = []
        for model, data in zip(models, datas):
            tau = np.empty_like(q)
            for k in range(len(q)):
                tau[k] = pin.rnea(model, data, q[k], v[k], a[k])
            out.append(tau)
        return out

    def project_warm():  # the anchors kept: every chunk after a process's first
        return T.torques_batch(state, points)

    def new_motion():  # a further motion: its anchors, the model's parameter map kept
        fresh(keep_map=True)
        return T.torques_batch(state, points)

    def anchors():  # the first chunk's fixed cost alone: the parameter map, its check point and the anchors
        fresh()
        linear.subject_torques(state, points[0], motion, state.trajectory_key(points[0], motion))

    names = {"exo_opt run_batch, a process's first chunk": project, "exo_opt, a further motion (map kept)": new_motion,
             "exo_opt, anchors kept (later chunks)": project_warm, "  first chunk's fixed cost alone": anchors,
             "exo_opt run_batch (Context per point)": per_context, "Pinocchio RNEA loop": pinocchio}
    ours, old, peer = project(), per_context(), pinocchio()
    cols = [f"peak_tau_{c}_Nm" for c in state.joints]
    worst = 0.0
    for r, s, tau in zip(ours, old, peer):
        assert not isinstance(r, BaseException), r
        peak = np.max(np.abs(tau), axis=0)
        worst = max(worst, max(abs(r[c] - x) for c, x in zip(cols, peak)), max(abs(r[c] - s[c]) for c in cols))
    if worst > 1e-8:
        raise SystemExit(f"peak torques disagree with Pinocchio / the per-point path by {worst:.2e} N·m")
    wall = {k: [] for k in names}
    cpu = {k: [] for k in names}
    for _ in range(args.repeats):
        for k, fn in names.items():
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[k].append(time.perf_counter() - t0)
            cpu[k].append(time.process_time() - c0)
    per = n_subjects * len(q)
    peer_med = statistics.median(wall["Pinocchio RNEA loop"])
    print(f"population sweep, glowinski9 exo, {n_subjects} subjects ({n_masses} masses x {args.heights} heights) "
          f"x {len(q)} samples, {args.repeats} repeats; peaks agree with Pinocchio to {worst:.1e} N·m")
    print(f"  {'path':<42} {'µs/subject-sample':>18} {'range':>17} {'CPU µs':>8} {'/ Pinocchio':>12} {'range':>13}")
    peer_runs = wall["Pinocchio RNEA loop"]
    for k in names:
        med = statistics.median(wall[k])
        ratios = [x / y for x, y in zip(wall[k], peer_runs)]
        print(f"  {k:<42} {med / per * 1e6:18.3f} {min(wall[k]) / per * 1e6:8.3f}-{max(wall[k]) / per * 1e6:<8.3f} "
              f"{statistics.median(cpu[k]) / per * 1e6:8.3f} {med / peer_med:12.3f} {min(ratios):6.3f}-{max(ratios):<6.3f}")
    cpu_peer = statistics.median(cpu["Pinocchio RNEA loop"])
    print(f"  CPU / Pinocchio's CPU (medians): " + ", ".join(
        f"{k.strip()} {statistics.median(cpu[k]) / cpu_peer:.3f}" for k in names if k != "Pinocchio RNEA loop"))


if __name__ == "__main__":
    raise SystemExit(main())
