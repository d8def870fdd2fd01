"""Parallel sweeps as `exo-opt sweep CONFIG.toml` runs them: serial vs the local pool of 2 vs a Dask LocalCluster of 2.

    python benchmarks/bench_sweeps.py                     # issue 24's two sweeps, 3 repeats of each mode
    python benchmarks/bench_sweeps.py --repeats 5 --only springs|size
    python benchmarks/bench_sweeps.py --batching          # also: batching by linearity vs per point, in this process
    python benchmarks/bench_sweeps.py --no-ceiling        # without the two serial runs at once (the workload's ceiling)
    python benchmarks/bench_sweeps.py --dask-defaults     # also: a LocalCluster with Dask's default configuration

The two sweeps of issue 24 item 3 (written as config files, run through the command's code path:
`exo_opt.devices.plan_for` then `exo_opt.sweeps.run_sweep` with an output folder, so results.csv,
summary.md and summary.png are written as the command writes them):

- springs: the 10,000-point ntu4 spring sweep with the Drake torque check on every point
  (payload 1-7 kg x 25, total body weight 45-120 kg x 20, upper arm 250-340 mm x 20);
- size: the 100-point glowinski9 drive sizing sweep (body mass 50.7-131.8 kg x 10, height
  1.496-1.872 m x 10: the 5th-percentile woman to the 95th-percentile man of the study config
  glowinski9_mass_height.toml, on a 10 x 10 grid), every drive checked on the design's three motions at
  the task's default 401 samples, packaged catalog.

Modes: serial (`--workers 1`), the local pool (`--workers 2`: new workers every run, as the command
starts them) and a Dask LocalCluster of 2 single-threaded worker processes (`--scheduler ADDRESS`),
configured for compute-bound tasks (DASK_COMPUTE: the workers' statistical profiler off; `--dask-defaults`
adds a second cluster with Dask's defaults), its workers restarted and warmed with a small sweep off the
grid before each run (a long-lived cluster's state, none of the measured points' memos). Every run is a fresh
process (`--child`), as the command is: the serial run builds its state and fills its caches as a
user's does. The modes are interleaved within each repeat; medians (and ranges) of:

- wall: the sweep's run (`run_sweep`: points, CSV, summary) and the whole process (interpreter,
  imports, plan included);
- CPU: the evaluating processes' CPU (this run's process for serial; the pool's workers from
  their interpreter's start; the Dask workers over the run) plus the parent's, against serial's CPU.
  A pool whose total CPU is close to serial's and whose workers are busy from t~0 to the end is a 2x
  pool on a quiet machine, whatever else runs: the load average is printed;
- the median run's timeline: per evaluating process, when it was ready, its first chunk's start,
  its busy time, the gaps between its chunks and its idle time at the end.

The machine's own ceiling for two processes, printed beside every ratio (the host's speed moves minute to minute:
on this 2-core KVM machine a pure Python loop took 1.66 s alone and 1.70-3.28 s with two at once):

- the spin ceiling: a pure Python loop (`for i in range(30_000_000): s += i`, as /tmp/spin.py) alone, then two at
  once, measured before and after every run: 2 x (its time alone) / (the later of the pair); each run's spin
  ceiling is the mean of the probes before and after it. It holds no data to speak of: what it loses is the host's
  (cores shared with other guests), not memory traffic;
- the workload's ceiling (every repeat; `--no-ceiling` skips it): two independent serial runs of the same sweep at
  once, 2 x (that repeat's serial run) / (the later run of the pair), and a point's CPU then against alone. Below
  the spin ceiling, the sweep itself slows down beside a copy of itself (memory traffic, page faults).

Per repeat, each mode's ratio (that repeat's serial run / its run) is printed beside its ceilings, and the table
gives the medians of the ratios and of ratio / ceiling. Every run's results.csv is compared with serial's
(identical bytes required). BLAS runs single-threaded, as the command sets it. No test guards these times.
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # before numpy: as the command does
    os.environ.setdefault(_name, "1")
import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SPRINGS = ('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\ncheck_torques = true\n[sweep.grid]\n'
           'payload_kg = { start = 1, stop = 7, num = 25 }\ntbw_kg = { start = 45, stop = 120, num = 20 }\n'
           'upper_arm_mm = { start = 250, stop = 340, num = 20 }\n')
SIZE = ('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.grid]\n'
        'height_m = { start = 1.496, stop = 1.872, num = 10 }\nbody_mass_kg = { start = 50.7, stop = 131.8, num = 10 }\n')
POPULATION = ('[sweep]\ntask = "torques"\nmodel = "glowinski9"\n[sweep.fixed]\nmotion = "variant1"\nsamples = 201\n'
              '[sweep.grid]\nheight_m = { start = 1.496, stop = 1.872, num = 30 }\n'
              'body_mass_kg = { start = 50.7, stop = 131.8, num = 100 }\n')
SWEEPS = {"springs": ("ntu4 springs, Drake torque check on every point", SPRINGS, 10_000),
          "size": ("glowinski9 drive sizing, 3 motions x 401 samples, packaged catalog", SIZE, 100),
          # not one of the two: a sweep whose points cost ~0.06 ms (torques by linearity), --only population
          "population": ("glowinski9 population torques (variant1, 201 samples)", POPULATION, 3_000)}
DEFAULT = ("springs", "size")
# small sweeps off the grids, to warm the Dask workers before each run (after a restart: each worker builds the
# task's state and fills the caches a first point fills, as a long-lived cluster's workers have, but holds none of
# the measured sweep's own points, as a cluster that has not run this sweep before)
WARM = {"springs": ('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.fixed]\ncheck_torques = true\n[sweep.grid]\n'
                    'payload_kg = [1.13, 6.9]\ntbw_kg = [47.3, 118.1]\nupper_arm_mm = [251.5, 338.5]\n'),
        "size": ('[sweep]\ntask = "size"\nmodel = "glowinski9"\n[sweep.grid]\n'
                 'height_m = [1.61, 1.79]\nbody_mass_kg = [61.3, 97.7]\n'),
        "population": POPULATION.replace("num = 100", "num = 2").replace("num = 30", "num = 2")
        .replace("start = 1.496", "start = 1.55").replace("start = 50.7", "start = 55.1")}
# the Dask workers' configuration for compute-bound tasks: no statistical profiler (Dask's default samples every
# task thread's stack every 10 ms; measured with --dask-defaults, it costs the points much CPU; README:
# `DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False dask worker ...`)
DASK_COMPUTE = {"distributed.worker.profile.enabled": False}


def rewarm(addr: str, warm: Path, out: Path) -> None:
    """Restart the cluster's workers (fresh processes: no memo of the measured sweep's points) and warm them with a
    small sweep off its grid, through the command's path."""
    import logging

    from dask.distributed import Client

    logging.getLogger("distributed.nanny").setLevel(logging.ERROR)  # "Restarting worker": asked for, not news
    with Client(addr, timeout="60s") as c:
        c.restart(timeout="120s")
        c.wait_for_workers(2, timeout="120s")
    one_run(warm, out, "dask", addr)


SPIN = ("import time\nt = time.perf_counter()\ns = 0\nfor i in range(30_000_000):\n    s += i\n"
        "print(time.perf_counter() - t)")


def spin_ceiling() -> dict:
    """The host's ceiling for two processes now: the pure Python loop SPIN alone, then two at once (fresh
    interpreters, `-S`; each times its own loop): 2 x alone / the later of the pair (2.0: two cores' worth)."""

    def spins(n: int) -> list[float]:
        procs = [subprocess.Popen([sys.executable, "-S", "-c", SPIN], stdout=subprocess.PIPE, text=True)
                 for _ in range(n)]
        return [float(p.communicate()[0]) for p in procs]

    alone, pair = spins(1)[0], spins(2)
    return {"alone_s": alone, "pair_s": pair, "ceiling": 2 * alone / max(pair)}


def load() -> str:
    return "load average " + " ".join(f"{x:.1f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


# ---------------------------------------------------------------- one run, in a fresh process (as the command)

def child(config: str, out: str, workers: str, scheduler: str) -> None:
    """Run one sweep as `exo-opt sweep CONFIG --out OUT [--workers N | --scheduler A]` does; print its statistics."""
    t0 = time.perf_counter()
    from exo_opt.devices import plan_for
    from exo_opt.sweeps import run_sweep

    plan = plan_for(config)
    t1, c1 = time.perf_counter(), time.process_time()
    outcome = run_sweep(plan, out, int(workers) if workers != "-" else None, scheduler if scheduler != "-" else None,
                        progress=False)
    t2, c2 = time.perf_counter(), time.process_time()
    st = outcome.stats
    assert outcome.ok == len(plan.points), f"{len(plan.points) - outcome.ok} points failed"
    print(json.dumps({"plan_s": t1 - t0, "run_s": t2 - t1, "points_s": st.seconds, "run_cpu_s": c2 - c1,
                      "points_cpu_s": st.parent_cpu_s, "mode": st.mode, "workers": st.workers, "reason": st.reason, "start": st.start,
                      "spans": st.spans, "worker_cpu_s": st.worker_cpu_s, "ready_s": st.ready_s, "pid": os.getpid(),
                      "startup_s": st.startup_s, "points": len(plan.points)}))


def one_run(config: Path, out: Path, mode: str, addr) -> dict:
    """One fresh process running the sweep in `mode`: its statistics, whole-process wall and CPU (its children's
    included: the pool's workers are reaped by it), and this process's CPU meanwhile (a LocalCluster's scheduler)."""
    if mode.startswith("dask"):  # addr: the address, or {mode: address} (two clusters)
        workers, sched = "-", (addr[mode] if isinstance(addr, dict) else addr)
    else:
        workers, sched = {"serial": ("1", "-"), "pool x2": ("2", "-"), "auto": ("-", "-")}[mode]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0, c0 = time.perf_counter(), time.process_time()
    p = subprocess.run([sys.executable, __file__, "--child", str(config), str(out), workers, sched],
                       capture_output=True, text=True, env={**os.environ, "EXO_OPT_NO_PROGRESS": "1"})
    wall, here = time.perf_counter() - t0, time.process_time() - c0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode:
        raise SystemExit(f"{mode} run failed:\n{p.stderr[-3000:]}")
    r = json.loads(p.stdout.strip().splitlines()[-1])
    r["process_s"] = wall
    r["process_cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    r["scheduler_cpu_s"] = here if mode.startswith("dask") else 0.0
    # the evaluating processes' CPU plus this run's process (the parent of a pool; Dask: plus the scheduler)
    r["cpu_s"] = (r["points_cpu_s"] + sum(r["worker_cpu_s"].values()) + r["scheduler_cpu_s"]
                  if mode != "serial" else r["points_cpu_s"])
    r["csv"] = (out / "results.csv").read_bytes()
    return r


def side_by_side(config: Path, out: Path) -> dict:
    """The workload's own ceiling for any 2-process sweep: two independent serial runs (`--workers 1`) of the same
    sweep started together. Returns the pair's wall (start of both to end of the later), each run's own run
    (run_sweep, as the modes' run is timed) and points CPU; with one run's sweep taking s alone, a pool of 2
    cannot beat 2 s / (the later run of the pair) on this machine."""
    env = {**os.environ, "EXO_OPT_NO_PROGRESS": "1"}
    t0 = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, __file__, "--child", str(config), str(out) + f"-{i}", "1", "-"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) for i in (0, 1)]
    outs = [p.communicate() for p in procs]
    wall = time.perf_counter() - t0
    if any(p.returncode for p in procs):
        raise SystemExit(f"side-by-side run failed:\n{[e[-2000:] for _, e in outs]}")
    rs = [json.loads(o.strip().splitlines()[-1]) for o, _ in outs]
    return {"wall_s": wall, "run_s": [r["run_s"] for r in rs], "points_cpu_s": [r["points_cpu_s"] for r in rs]}


# ---------------------------------------------------------------- reporting

def med(xs, unit: str = "") -> str:
    return f"{statistics.median(xs):.2f}{unit} ({min(xs):.2f}-{max(xs):.2f})"


def timeline(r: dict) -> list[str]:
    """Per evaluating process of one run: ready, first chunk, busy, gaps between chunks, idle at the end."""
    end = r["points_s"]
    by: dict = {}
    for pid, a, b, n in r["spans"]:
        by.setdefault(pid, []).append((a, b, n))
    lines = []
    for pid, spans in sorted(by.items(), key=lambda kv: kv[1][0][0]):
        spans.sort()
        busy = sum(b - a for a, b, _ in spans)
        gaps = sum(max(0.0, spans[i + 1][0] - spans[i][1]) for i in range(len(spans) - 1))
        who = "parent" if pid == r["pid"] else "worker"
        ready = r["ready_s"].get(str(pid))
        ready_txt = f"ready {ready[0]:5.2f} s (CPU {ready[1]:.2f} s), " if ready else ""
        lines.append(f"    {who} {pid}: {ready_txt}first chunk {spans[0][0]:5.2f} s, {len(spans)} chunks "
                     f"({sum(n for *_, n in spans):,} points, {min(n for *_, n in spans)}-{max(n for *_, n in spans)} "
                     f"each), busy {busy:6.2f} s = {100 * busy / end:5.1f} % of the run, gaps between chunks "
                     f"{gaps:.3f} s, last end {spans[-1][1]:6.2f} s (idle at the end {end - spans[-1][1]:.2f} s)")
    return lines


def bench(name: str, repeats: int, addr: dict, tmp: Path, ceiling: bool = True) -> None:
    title, text, n = SWEEPS[name]
    config = tmp / f"{name}.toml"
    config.write_text(text)
    print(f"\n## {title}: {n:,} points ({load()})")
    runs: dict = {"serial": [], "pool x2": [], **{mode: [] for mode in addr}}
    spin: dict = {mode: [] for mode in runs}  # per mode and repeat: the spin ceiling around its run
    pairs: list = []
    for k in range(repeats):
        probe = spin_ceiling()
        for mode in runs:
            if mode in addr:
                rewarm(addr[mode], tmp / f"warm-{name}.toml", tmp / f"warm-{name}-{mode.replace(' ', '')}-{k}")
            r = one_run(config, tmp / f"{name}-{mode.replace(' ', '')}-{k}", mode, addr)
            assert r["points"] == n, r["points"]
            after = spin_ceiling()
            r["spin"] = (probe["ceiling"] + after["ceiling"]) / 2
            probe = after
            runs[mode].append(r)
            ratio = "" if mode == "serial" else f"{runs['serial'][k]['run_s'] / r['run_s']:.2f}x serial, "
            print(f"  repeat {k + 1} {mode:<13}: run {r['run_s']:7.2f} s wall, CPU {r['cpu_s']:7.2f} s ({ratio}spin "
                  f"ceiling {r['spin']:.2f}x; {r['mode']} x{r['workers']}; {load()})", flush=True)
        if ceiling:
            pair = side_by_side(config, tmp / f"{name}-pair-{k}")
            after = spin_ceiling()
            pair["ceiling"] = 2 * runs["serial"][k]["run_s"] / max(pair["run_s"])
            pair["spin"] = (probe["ceiling"] + after["ceiling"]) / 2
            pairs.append(pair)
            print(f"  repeat {k + 1} 2 serial runs at once: runs {pair['run_s'][0]:.2f} s and {pair['run_s'][1]:.2f} s "
                  f"({pair['wall_s']:.2f} s wall for both processes), points CPU {pair['points_cpu_s'][0]:.2f} s and "
                  f"{pair['points_cpu_s'][1]:.2f} s: the workload's ceiling {pair['ceiling']:.2f}x (spin ceiling "
                  f"{pair['spin']:.2f}x; {load()})", flush=True)
    reference = runs["serial"][0]["csv"]
    same = all(r["csv"] == reference for rs in runs.values() for r in rs)
    s_run = statistics.median(r["run_s"] for r in runs["serial"])
    s_proc = statistics.median(r["process_s"] for r in runs["serial"])
    s_cpu = statistics.median(r["cpu_s"] for r in runs["serial"])
    print(f"\n  {'mode':<14}{'run s (range)':>24}{'x serial':>9}{'process s (range)':>24}{'x serial':>9}"
          f"{'CPU s (range)':>24}{'/ serial':>9}{'workers CPU s':>14}{'parent CPU s':>13}{'start-up s':>11}")
    for mode, rs in runs.items():
        run_s, proc_s, cpu = (statistics.median(r[k] for r in rs) for k in ("run_s", "process_s", "cpu_s"))
        wcpu = statistics.median(sum(r["worker_cpu_s"].values()) for r in rs)
        pcpu = statistics.median(r["points_cpu_s"] + r["scheduler_cpu_s"] for r in rs)
        start = [r["startup_s"] for r in rs if r["startup_s"] is not None]
        print(f"  {mode:<14}{med([r['run_s'] for r in rs]):>24}{s_run / run_s:>9.2f}"
              f"{med([r['process_s'] for r in rs]):>24}{s_proc / proc_s:>9.2f}{med([r['cpu_s'] for r in rs]):>24}"
              f"{cpu / s_cpu:>9.2f}{wcpu:>14.2f}{pcpu:>13.2f}{(statistics.median(start) if start else 0):>11.2f}")
    print(f"  results.csv of every run identical to serial's: {'yes' if same else 'NO'}")
    for mode, rs in runs.items():
        r = sorted(rs, key=lambda r: r["run_s"])[len(rs) // 2]
        print(f"  {mode}, the median run ({r['points_s']:.2f} s of points, {r['run_s'] - r['points_s']:.2f} s CSV "
              f"open and summary; plan {r['plan_s']:.2f} s): {r['reason'] or r['mode']}"
              + (f", workers started by {r['start']}" if r.get("start") else ""))
        print("\n".join(timeline(r)))
    print(f"\n  against the machine's ceilings (per repeat: that repeat's serial run / the mode's run; medians, ranges):")
    for mode, rs in runs.items():
        if mode == "serial":
            continue
        ratio = [runs["serial"][k]["run_s"] / r["run_s"] for k, r in enumerate(rs)]
        line = (f"  {mode:<14} {med(ratio, 'x')} serial; spin ceiling {med([r['spin'] for r in rs], 'x')}, the ratio / "
                f"it {med([q / r['spin'] for q, r in zip(ratio, rs)])}")
        if pairs:
            line += (f"; the workload's ceiling {med([p['ceiling'] for p in pairs], 'x')}, the ratio / it "
                     f"{med([q / p['ceiling'] for q, p in zip(ratio, pairs)])}")
        print(line)
    if pairs:
        alone = statistics.median(r["points_cpu_s"] for r in runs["serial"])
        both = statistics.median(c for p in pairs for c in p["points_cpu_s"])
        print(f"  two independent serial runs at once: a point's CPU {both / alone:.2f}x its cost alone; the workload's "
              f"ceiling {med([p['ceiling'] for p in pairs], 'x')} against the spin ceiling {med([p['spin'] for p in pairs], 'x')} "
              f"in the same minutes: no 2-process mode can beat the workload's ceiling here")
    if not same:
        raise SystemExit("results differ from serial's")


def batching() -> None:
    """Batched by linearity vs per point, in this process (CPU time, medians of 3)."""
    from exo_opt.devices import LOADER, builtin_designs, sweep_tasks
    from exo_opt.sweeps import make_plan, parse_config
    from exo_opt.sweeps import tasks as T
    from exo_opt.sweeps.task import point_values, state_for

    def population(n_mass: int, n_height: int, samples: int, task: str) -> str:
        fixed = f'motion = "variant1"\nsamples = {samples}\n' if task == "torques" else f"samples = {samples}\n"
        return (f'[sweep]\ntask = "{task}"\nmodel = "glowinski9"\n[sweep.fixed]\n{fixed}'
                f'[sweep.grid]\nheight_m = {{ start = 1.496, stop = 1.872, num = {n_height} }}\n'
                f'body_mass_kg = {{ start = 50.7, stop = 131.8, num = {n_mass} }}\n')

    print(f"\n## batching by linearity vs per point (this process, CPU time per point, median of 3; {load()})")
    print(f"{'sweep':<58}{'per point ms':>14}{'batched ms':>12}{'x faster':>10}")
    for title, text, run_one, run_batch, n in (
            ("glowinski9 torques, 300 subjects (10 heights x 30 masses)", population(30, 10, 201, "torques"),
             T.torques_run, T.torques_batch, 300),
            ("glowinski9 torque bases of size, 30 subjects x 3 motions", population(10, 3, 401, "size"),
             None, None, 30)):
        p = make_plan(parse_config(text, Path.cwd() / "bench.toml"), sweep_tasks(), LOADER, tuple(builtin_designs()))
        state = state_for(p.task, p.model, p.loader)
        pts = [point_values(state, x) for x in p.points][:n]
        if run_one is None:  # the size task: its bases (the selection after them is the same either way)
            from exo_opt.actuators.torque_basis import torque_basis
            from exo_opt.sweeps.linear import size_bases

            def run_one(s, x):
                _, ctx = s.context(x)
                return [torque_basis(s.design, m, x["samples"], context=ctx) for m in s.size_motions(x)]

            def run_batch(s, xs):
                return size_bases(s, xs)
        run_batch(state, pts[:4])
        one, many = [], []
        for _ in range(3):
            t0 = time.process_time()
            for x in pts:
                run_one(state, x)
            one.append((time.process_time() - t0) / len(pts))
            t0 = time.process_time()
            run_batch(state, pts)
            many.append((time.process_time() - t0) / len(pts))
        a, b = statistics.median(one), statistics.median(many)
        print(f"{title:<58}{1e3 * a:>14.2f}{1e3 * b:>12.2f}{a / b:>10.2f}")


def break_even(repeats: int) -> None:
    """Serial vs a pool of 2 (forked workers) vs the automatic mode on springs sweeps of about 0.1-4 s of work: the
    run's wall (run_sweep: points, CSV and summary, what a user waits for; the pool's parent imports the summary's
    matplotlib while its workers run, serial after the last point) and CPU, and what the automatic mode chose."""
    print(f"# break-even of the local pool: serial vs pool x2 vs automatic on short ntu4 springs sweeps (Drake check; "
          f"{load()}; spin ceiling {spin_ceiling()['ceiling']:.2f}x)")
    print(f"{'points':>8}{'serial s':>10}{'pool s':>10}{'x serial':>10}{'auto s':>10}{'x serial':>10}{'serial CPU':>12}"
          f"{'pool CPU':>10}  automatic mode")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for n_pay, n_tbw in ((5, 10), (10, 15), (20, 25), (25, 40), (25, 80)):
            config = tmp / f"be-{n_pay}-{n_tbw}.toml"
            config.write_text(SPRINGS.replace("num = 25", f"num = {n_pay}").replace(
                "tbw_kg = { start = 45, stop = 120, num = 20 }", f"tbw_kg = {{ start = 45, stop = 120, num = {n_tbw} }}")
                .replace("upper_arm_mm = { start = 250, stop = 340, num = 20 }\n", ""))
            got: dict = {"serial": [], "pool x2": [], "auto": []}
            for k in range(repeats):
                for mode in got:
                    got[mode].append(one_run(config, tmp / f"be-{n_pay}-{n_tbw}-{mode[:4]}-{k}", mode, ""))
            s, p, a = ([statistics.median(r[x] for r in got[m]) for x in ("run_s", "cpu_s")] for m in got)
            chose = dict.fromkeys(r["reason"] for r in got["auto"])
            print(f"{n_pay * n_tbw:>8,}{s[0]:>10.3f}{p[0]:>10.3f}{s[0] / p[0]:>10.2f}{a[0]:>10.3f}{s[0] / a[0]:>10.2f}"
                  f"{s[1]:>12.3f}{p[1]:>10.3f}  {' / '.join(chose)}")
    print("(s: the run's wall, run_sweep: points, CSV and summary; CPU: the evaluating processes' and the parent's "
          "during the points; medians)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", choices=tuple(SWEEPS), action="append")
    ap.add_argument("--batching", action="store_true")
    ap.add_argument("--break-even", action="store_true",
                    help="only: serial vs pool x2 vs automatic on short springs sweeps (the automatic mode's "
                         "FORK_BREAK_EVEN_S)")
    ap.add_argument("--ceiling", action="store_true", help="(the default; kept for old command lines)")
    ap.add_argument("--no-ceiling", action="store_true",
                    help="skip the two independent serial runs at once per repeat (the workload's ceiling; the spin "
                         "ceiling is always measured)")
    ap.add_argument("--dask-defaults", action="store_true",
                    help="also a LocalCluster with Dask's default worker configuration (its profiler on)")
    ap.add_argument("--quick", action="store_true", help="smaller grids (2,000 and 20 points), for a trial run only")
    args = ap.parse_args()
    if args.quick:
        SWEEPS["springs"] = (*SWEEPS["springs"][:1], SPRINGS.replace("num = 25", "num = 5"), 2_000)
        SWEEPS["size"] = (*SWEEPS["size"][:1], SIZE.replace("num = 10", "num = 2", 1).replace("num = 10", "num = 10"), 20)
    if args.break_even:
        return break_even(args.repeats)
    import contextlib

    import dask
    from dask.distributed import LocalCluster

    print(f"# parallel sweeps as `exo-opt sweep CONFIG.toml` runs them ({load()})")
    names = args.only or list(DEFAULT)
    configs = {"dask x2": DASK_COMPUTE, **({"dask x2 defaults": {}} if args.dask_defaults else {})}
    with tempfile.TemporaryDirectory() as d, contextlib.ExitStack() as stack:
        tmp = Path(d)
        addr = {}
        for mode, conf in configs.items():
            with dask.config.set(conf):  # the workers take the configuration they start with (the nanny passes it)
                cluster = stack.enter_context(LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                           dashboard_address=None))
            addr[mode] = cluster.scheduler_address
        print("Dask LocalCluster(s) of 2 single-threaded workers, restarted and warmed (a small sweep off the grid) "
              "before each run: " + "; ".join(f"{m}: {c or 'Dask defaults'}" for m, c in configs.items()))
        for name in names:
            (tmp / f"warm-{name}.toml").write_text(WARM[name])
            bench(name, args.repeats, addr, tmp, not args.no_ceiling)
    if args.batching:
        batching()
    print(f"\n(end: {load()})")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        child(*sys.argv[2:6])
    else:
        main()
