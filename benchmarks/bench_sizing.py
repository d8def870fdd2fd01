"""Time drive sizing of the 7 glowinski9 joints over the three variants on the packaged catalog (issue 10).

Catalog: the packaged one (MGDB + the seed's maxon rows), every compatible motor + gearhead pair
with a known mass, peak and continuous rating (84,392 drives). Fast path: exo_opt's sequential
sizing, whose torques come from one inverse-dynamics pass per actuator site (torque_basis) and
whose candidate checks are vectorised; and global mode (branch and bound). Peers in the same run:

- naive: re-run Drake inverse dynamics for every candidate at every joint with that drive's mass
  in the model (its rotor inertia J·N²·q̈ added by the same `evaluate`), then check it alone.
  (A drive at site z_k loads only joints proximal of z_k, so the candidate's own mass does not
  change its own joint's torque: a per-joint pass would suffice; the issue asks for this
  baseline.) Timed on `--naive-candidates` drives per joint (every k-th of the catalog), scaled to
  the whole catalog and the iterations sequential sizing needs; its verdicts are checked against
  the fast path's on that subset.
- per joint: sequential sizing with one fresh inverse-dynamics pass per joint per iteration
  (distal drives' masses set in the Context), the same vectorised checks, no torque basis.
- global without the basis: every branch-and-bound node would need a pass per motion; its cost
  is the node count times one timed pass.

    python benchmarks/bench_sizing.py [--repeats 5] [--global-repeats 3] [--naive-candidates 40]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

MOTIONS = ("variant1", "variant2", "variant3")


def DESIGN():
    """The packaged glowinski9 design (built-in name `glowinski9`)."""
    from exo_opt.devices.glowinski9.model import design

    return design()


def naive_joint_check(drives, index, axis, masses, samples, ambient_C):
    """Feasibility of drives[index] at joint `axis` by a fresh inverse-dynamics pass per candidate."""
    from exo_opt.actuators.select import JointMotion, evaluate, joint_requirement
    from exo_opt.dynamics import inverse_dynamics
    from exo_opt.pipeline import motion_trajectory, set_drive_masses

    design = DESIGN()
    model = design.plant()
    ctx = model.new_context()
    sites = [a.label for a in design.actuators]
    joint = design.actuator(axis).joint
    j = model.joint_index(joint)
    # the trajectories do not depend on the candidate: built once, so only the inverse dynamics is re-run
    trajs = {name: motion_trajectory(design, design.motion(name), samples=samples) for name in MOTIONS}
    out = []
    for i in index:
        set_drive_masses(design, model.plant, ctx, {k: masses.get(k, 0.0) for k in sites} | {axis: drives.mass[i]})
        per_motion = []
        for name, traj in trajs.items():
            tau = inverse_dynamics(model.plant, ctx, traj.q, traj.v, traj.a)[:, j]
            per_motion.append(JointMotion(name, traj.t, tau, traj.v[:, j], traj.a[:, j]))
        ev = evaluate(drives.subset([i]), joint_requirement(joint, per_motion), ambient_C)
        out.append(bool(ev.feasible(True)[0]))
    return np.array(out)


def per_joint_sequential(drives, samples, ambient_C=25.0):
    """The second peer: sequential sizing with one fresh inverse-dynamics pass per joint per iteration
    (distal drives' masses set in the Context), the same vectorised checks, no torque basis."""
    from exo_opt.actuators.select import JointMotion, joint_requirement, select_drive
    from exo_opt.actuators.sizing import MAX_ITERATIONS, feedback_mass
    from exo_opt.actuators.torque_basis import distal_to_proximal, sites_of
    from exo_opt.dynamics import inverse_dynamics
    from exo_opt.pipeline import motion_trajectory, set_drive_masses

    design = DESIGN()
    model = design.plant()
    ctx = model.new_context()
    trajs = {name: motion_trajectory(design, design.motion(name), samples=samples) for name in MOTIONS}
    sites = distal_to_proximal(sites_of(design))
    masses, chosen = {s.label: 0.0 for s in sites}, {}
    for iteration in range(1, MAX_ITERATIONS + 1):
        changed = False
        for site in sites:
            axis = site.label
            set_drive_masses(design, model.plant, ctx, masses)
            j = site.joint_index
            per_motion = []
            for name, traj in trajs.items():
                tau = inverse_dynamics(model.plant, ctx, traj.q, traj.v, traj.a)[:, j]
                per_motion.append(JointMotion(name, traj.t, tau, traj.v[:, j], traj.a[:, j]))
            best = select_drive(drives, joint_requirement(site.joint, per_motion), 1, ambient_C).best
            changed |= chosen.get(axis) != best.drive_id
            chosen[axis], masses[axis] = best.drive_id, feedback_mass(site, best)
        if not changed:
            return chosen, masses, iteration
    raise RuntimeError("did not settle")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--global-repeats", type=int, default=3)
    parser.add_argument("--naive-candidates", type=int, default=40)
    parser.add_argument("--samples", type=int, default=401)
    args = parser.parse_args(argv)

    from exo_opt.actuators.catalog import load_catalog
    from exo_opt.actuators.drive import drive_arrays
    from exo_opt.actuators.select import evaluate
    from exo_opt.actuators.sizing import build_bases, joint_requirement_for, size_global, size_sequential, sizing_order
    from exo_opt.dynamics import inverse_dynamics
    from exo_opt.pipeline import motion_trajectory, set_drive_masses

    t0 = time.perf_counter()
    drives = drive_arrays(load_catalog())
    t_catalog = time.perf_counter() - t0
    fast = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        bases = build_bases(DESIGN(), MOTIONS, args.samples)  # includes the 1 + 7 inverse-dynamics passes per motion
        result = size_sequential(drives, bases, 1, 25.0, True, "packaged")
        fast.append(time.perf_counter() - t0)
    t_fast = statistics.median(fast)

    glob_times = []
    for _ in range(args.global_repeats):
        t0 = time.perf_counter()
        glob = size_global(drives, bases, 25.0, True, "packaged", incumbent=result)
        glob_times.append(time.perf_counter() - t0)
    t_global = statistics.median(glob_times)

    # naive: per joint (the sequential order, one pass), a fresh inverse-dynamics run per candidate
    step = max(1, len(drives) // args.naive_candidates)
    subset = np.arange(0, len(drives), step)[: args.naive_candidates]
    masses, t_naive_subset, agree = {}, 0.0, True
    for axis in sizing_order(bases):
        t0 = time.perf_counter()
        verdict = naive_joint_check(drives, subset, axis, masses, args.samples, 25.0)
        t_naive_subset += time.perf_counter() - t0
        fast_ev = evaluate(drives, joint_requirement_for(bases, axis, masses), 25.0)
        agree &= bool(np.array_equal(verdict, fast_ev.feasible(True)[subset]))
        masses[axis] = result.masses_kg[axis]
    t_naive = t_naive_subset * len(drives) / len(subset) * result.iterations

    per_joint = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        chosen, _, _ = per_joint_sequential(drives, args.samples)
        per_joint.append(time.perf_counter() - t0)
    t_per_joint = statistics.median(per_joint)
    agree &= chosen == {a: result.selections[a].best.drive_id for a in chosen}
    agree &= glob.total_mass_kg <= result.total_mass_kg + 1e-12

    design = DESIGN()
    model = design.plant()
    ctx = model.new_context()
    set_drive_masses(design, model.plant, ctx, result.masses_kg)
    trajs = [motion_trajectory(design, design.motion(m), samples=args.samples) for m in MOTIONS]
    node_id = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        for tr in trajs:
            inverse_dynamics(model.plant, ctx, tr.q, tr.v, tr.a)
        node_id.append(time.perf_counter() - t0)
    t_node_id = statistics.median(node_id)

    print(f"drive sizing, glowinski9, 7 joints x 3 motions x {args.samples} samples, packaged catalog: "
          f"{len(drives):,} drives (MGDB + the seed's maxon rows; excluded {dict(drives.excluded)}); "
          f"catalog load + drive arrays {t_catalog:.2f} s (not in the times below)")
    print(f"  exo_opt sequential (median of {args.repeats}, incl. the torque basis): {t_fast:.2f} s, "
          f"{result.iterations} iterations, total drive mass {result.total_mass_kg:.3f} kg")
    print(f"  exo_opt global (median of {args.global_repeats}): {t_global:.2f} s "
          f"({min(glob_times):.2f}-{max(glob_times):.2f}), {glob.nodes} nodes, "
          f"total {glob.total_mass_kg:.3f} kg; without the basis each node adds {t_node_id * 1e3:.1f} ms of inverse "
          f"dynamics -> +{glob.nodes * t_node_id:.1f} s ({(t_global + glob.nodes * t_node_id) / t_global:.1f}x)")
    print(f"  naive re-run-inverse-dynamics per candidate: {t_naive_subset:.2f} s for {len(subset)} candidates "
          f"x 7 joints -> {t_naive:,.0f} s for {len(drives):,} candidates x {result.iterations} iterations (scaled)")
    print(f"  per-joint peer (one inverse-dynamics pass per joint per iteration, same vectorised checks): "
          f"{t_per_joint:.2f} s (median of {args.repeats})")
    print(f"  verdicts and selections of all paths agree: {agree}")
    print(f"  ratio naive / exo_opt sequential: {t_naive / t_fast:,.0f}x;  per-joint peer / exo_opt sequential: "
          f"{t_per_joint / t_fast:.2f}x")
    return 0 if agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
