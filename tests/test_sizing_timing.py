"""`size --timing`: drives chosen for the motions as timed, re-checked on a fresh plant with the datasheet
formulas; `--fastest`; the timing options refused where they cannot apply (exit 2, nothing on stdout)."""

import json

import numpy as np
import pytest

from exo_opt.actuators.select import JointMotion, evaluate, joint_requirement
from exo_opt.actuators.sizing import run_sizing, size_sequential, build_bases
from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import drive_arrays
from exo_opt.actuators.sizing_loop import fastest_motions, kinematic_timing
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.motion.timing import TOPPRA_MARGIN, Timing
from exo_opt.pipeline import motion_trajectory, set_drive_masses

DESIGN = g9.design()
SAMPLES = 101
TOPPRA = Timing("toppra", None, 5.0)
TOL = 1e-6  # the selection's margin tolerance (select.MARGIN_TOL): round-off, far below any real shortfall


@pytest.fixture(scope="module")
def toppra_sized():
    return run_sizing(DESIGN, list(DESIGN.motions), samples=SAMPLES, timing=TOPPRA)


def fresh_torques(drives: dict, traj, rotors: bool = True):
    """τ along traj on a NEW Context: the drives' masses and (optionally) rotor inertias set here by hand."""
    plant = DESIGN.plant()
    ctx = plant.new_context()
    set_drive_masses(DESIGN, plant.plant, ctx, {a: d.mass for a, d in drives.items()})
    if rotors:
        for a, d in drives.items():
            plant.set_rotor_inertia(ctx, DESIGN.actuator(a).joint, d.motor.rotor_inertia + (d.gearhead.inertia or 0.0),
                                    d.ratio)
    return inverse_dynamics(plant.plant, ctx, traj.q, traj.v, traj.a)


def trapezoid_rms(t, x):
    return float(np.sqrt(np.trapezoid(x * x, t) / (t[-1] - t[0])))


def test_drives_for_a_toppra_timed_motion_meet_their_checks_on_a_fresh_plant(toppra_sized):
    res = toppra_sized
    assert {t.law for t in res.timings} == {"toppra"}
    for timing_of, motion in zip(res.timings, DESIGN.motions):
        # the motion re-timed independently: the same toppra law on the design's model
        traj = motion_trajectory(DESIGN, motion, TOPPRA, SAMPLES)
        assert timing_of.duration_s == pytest.approx(traj.t[-1], rel=1e-12)
        assert np.max(np.abs(traj.a)) <= 5.0 * (1 + 1e-6)
        tau = fresh_torques(res.drives, traj)  # Drake carries J·N²·q̈ through the JointActuators
        for a, d in res.drives.items():
            k = DESIGN.plant().joint_index(DESIGN.actuator(a).joint)
            w0, t_line = d.speed_torque_line
            # the datasheet checks, written out: peak, RMS, speed, speed–torque line at every sample
            assert np.max(np.abs(tau[:, k])) <= d.peak_torque * (1 + TOL), a
            assert trapezoid_rms(traj.t, tau[:, k]) <= d.continuous_torque * (1 + TOL), a
            assert np.max(np.abs(traj.v[:, k])) <= d.speed_limit * (1 + TOL), a
            assert np.max(np.abs(traj.v[:, k]) / w0 + np.abs(tau[:, k]) / t_line) <= 1 + TOL, a
    # thermal (and the rest once more) by the selection's own evaluation of the fresh-plant link torques
    for a, d in res.drives.items():
        k = DESIGN.plant().joint_index(DESIGN.actuator(a).joint)
        parts = []
        for motion in DESIGN.motions:
            traj = motion_trajectory(DESIGN, motion, TOPPRA, SAMPLES)
            link = fresh_torques(res.drives, traj, rotors=False)[:, k]
            parts.append(JointMotion(motion.name, traj.t, link, traj.v[:, k], traj.a[:, k]))
        ev = evaluate(drive_arrays([d], assumptions=d.assumptions), joint_requirement(a, parts), prune=False)
        assert ev.feasible(True)[0] and ev.margin[0] >= -TOL, (a, dict((c, m[0]) for c, m in ev.margins.items()))


def test_the_timing_changes_the_requirement(toppra_sized):
    # the toppra motions (1.12-1.33 s at 5 rad/s²) ask more of the shoulder than the 2 s cosine motions
    cosine = run_sizing(DESIGN, list(DESIGN.motions), samples=SAMPLES)
    assert {t.law for t in cosine.timings} == {"cosine"} and {t.duration_s for t in cosine.timings} == {2.0}
    z4_t, z4_c = (r.selections["z4"].best.peak_required_Nm for r in (toppra_sized, cosine))
    assert z4_t > z4_c
    assert toppra_sized.total_mass_kg >= cosine.total_mass_kg


def test_fastest_motion_is_never_slower_than_the_motion_sized_for(toppra_sized):
    # drives sized for a straight-path motion admit it, so toppra under their envelopes and the same limits
    # finds one at least as fast; with 4x the acceleration it cannot be slower than with the original limit.
    # Tolerance: toppra is asked to stay TOPPRA_MARGIN below every torque limit, which may cost that much time
    slack = 1 + 2 * TOPPRA_MARGIN
    f5 = fastest_motions(DESIGN, toppra_sized, list(DESIGN.motions), kinematic_timing(5.0), SAMPLES)
    f20 = fastest_motions(DESIGN, toppra_sized, list(DESIGN.motions), kinematic_timing(20.0), SAMPLES)
    for t, a, b in zip(toppra_sized.timings, f5, f20):
        assert a.duration_s <= t.duration_s * slack
        assert b.duration_s <= a.duration_s * slack
        assert a.binding and b.binding  # a time-optimal motion runs into some limit
        for c in (*a.checks.values(), *b.checks.values()):  # the envelope checks hold at every sample
            assert min(c.margins[k] for k in ("peak_torque", "speed_torque_line", "peak_speed")) >= -TOL


def test_sizing_json_names_each_motions_timing(cli):
    code, out, err = cli("size", "glowinski9", "--timing", "minjerk", "--duration", 1.5, "--samples", SAMPLES, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert {m: (t["law"], t["duration_s"]) for m, t in obj["timings"].items()} == \
        {m.name: ("minjerk", 1.5) for m in DESIGN.motions}
    code, out, err = cli("size", "glowinski9", "--timing", "toppra", "--max-acc", 5, "--samples", SAMPLES, "--json",
                         "--motions", "variant1", "--fastest")
    assert code == 0, err
    obj = json.loads(out)
    t = obj["timings"]["variant1"]
    assert t["law"] == "toppra" and t["max_acceleration_rad_s2"] == 5.0 and t["max_velocity_rad_s"] == 3.0
    assert t["duration_s"] == pytest.approx(motion_trajectory(DESIGN, DESIGN.motion("variant1"), TOPPRA, SAMPLES).t[-1])
    f = obj["fastest"]["variant1"]
    assert f["duration_s"] <= t["duration_s"] * (1 + 1e-6) and f["binding"]
    assert set(f["checks"]) == set(obj["history"][-1])


def test_count_false_finds_the_same_drives():
    # the lightest-first search (no count of the feasible drives) chooses exactly what the full ranking does
    drives = drive_arrays(load_catalog())
    for timing in (None, TOPPRA):
        bases = build_bases(DESIGN, list(DESIGN.motions), SAMPLES, timing)
        full, fast = size_sequential(drives, bases), size_sequential(drives, bases, count=False)
        for a, sel in full.selections.items():
            assert fast.selections[a].best == sel.best
            assert fast.selections[a].n_feasible is None and sel.n_feasible >= 1


@pytest.mark.parametrize("max_ratio", [None, 100.0, 50.0])
def test_count_false_with_constraints_equals_the_full_ranking(max_ratio):
    """The lightest-first search over the drives the joint's constraints allow (issue 24: a cached mass-sorted view,
    searched by exo_opt._rnea_numba.next_block, or numpy) returns the full ranking's best drive with its numbers, and
    the whole set's candidate count and exclusions; the compiled and numpy block searches agree."""
    from exo_opt.actuators import sizing
    from exo_opt.actuators.drive import DriveConstraints
    from exo_opt.actuators.select import select_drive

    drives = drive_arrays(load_catalog())
    cons = None if max_ratio is None else DriveConstraints(max_ratio=max_ratio)
    bases = build_bases(DESIGN, list(DESIGN.motions), SAMPLES)
    full = size_sequential(drives, bases, constraints=cons)
    kernel = sizing._block_kernel
    try:
        for compiled in (True, False):
            sizing._block_kernel = kernel if compiled else (lambda: None)  # None: the numpy search
            fast = size_sequential(drives, bases, constraints=cons, count=False)
            for a, sel in full.selections.items():
                got = fast.selections[a]
                assert got.best == sel.best, (a, compiled)
                assert got.n_candidates == sel.n_candidates == len(drives)
                assert got.excluded == sel.excluded and got.constraints == sel.constraints
                req = sizing.joint_requirement_for(bases, a, full.masses_kg)
                assert select_drive(drives, req, constraints=cons).best == sel.best
    finally:
        sizing._block_kernel = kernel


def test_compiled_block_search_gives_the_numpy_blocks():
    """exo_opt._rnea_numba.next_block (select_for's lightest-first blocks) gives the numpy search's blocks, bit for
    bit, on random views: tied and unknown (inf) masses, NaN limits, empty views, thresholds above everything."""
    from exo_opt.actuators import sizing
    from exo_opt.actuators.sizing import _SortedView, _blocks

    rng = np.random.default_rng(1)
    kernel = sizing._block_kernel
    assert kernel() is not None  # numba is a core dependency: the compiled search is there to compare
    try:
        for trial in range(200):
            n = int(rng.integers(0, 4000))
            mass = np.sort(np.round(rng.uniform(0.1, 2.0, n), int(rng.integers(1, 4))))
            if n and trial % 5 == 0:
                mass[n - int(rng.integers(0, n + 1)):] = np.inf
            limits = [rng.uniform(0.0, 10.0, n) for _ in range(4)]
            if n:
                limits[0][rng.integers(0, n, 5)] = np.nan
            view = _SortedView(None, None, rng.permutation(n), mass, *limits, {})
            th = [float(x) for x in rng.uniform(0.0, 11.0 if trial % 7 == 0 else 9.0, 4)]
            sizing._block_kernel = kernel
            compiled = [b.copy() for b in _blocks(view, *th)]
            sizing._block_kernel = lambda: None
            plain = list(_blocks(view, *th))
            assert len(compiled) == len(plain), trial
            assert all(np.array_equal(a, b) for a, b in zip(compiled, plain)), trial
    finally:
        sizing._block_kernel = kernel


def refused(cli, *args):
    code, out, err = cli("size", "glowinski9", "--samples", 51, *args)
    assert code == 2, (args, out, err)
    assert out == "" and "Traceback" not in err, (args, err)
    return err.strip().splitlines()[-1]  # argparse prints its usage first; ours is one line


@pytest.mark.parametrize("args, message", [
    (("--timing", "bogus"), "invalid choice"),
    (("--timing", "toppra"), "needs an acceleration limit"),
    (("--timing", "ruckig", "--max-acc", "5"), "needs a jerk limit"),
    (("--timing", "toppra", "--max-acc", "5", "--max-jerk", "10"), "--max-jerk does not apply to --timing toppra"),
    (("--timing", "toppra", "--max-acc", "5", "--duration", "1"), "--duration applies to the cosine, minjerk and"),
    (("--timing", "cosine", "--corridor-deg", "5"), "corridor applies to --timing optimal only"),
    (("--timing", "cosine", "--duration", "0.5"), "lengthen the duration to at least 1.048 s"),  # pi/3 = 1.0472, up
    (("--timing", "cosine", "--max-acc", "1"), "lengthen the duration to at least"),
    # size has no --max-tau (the torques follow from the drives it chooses): the parser refuses it
    (("--max-tau", "z4=20"), "unrecognized arguments: --max-tau"),
    (("--timing", "toppra", "--max-acc", "nan"), "--max-acc: 'nan' is not finite"),
    (("--timing", "toppra", "--max-acc=-inf"), "--max-acc: '-inf' is not finite"),
    (("--timing", "toppra", "--max-acc", "0"), "--max-acc: '0' is out of range"),
    (("--max-vel", "1e400"), "--max-vel: '1e400' is not finite"),
    (("--duration", "inf"), "--duration: 'inf' is not finite"),
    (("--fastest",), "needs an acceleration limit: give --max-acc"),
    (("--fastest", "--paper-kits", "--max-acc", "5"), "the paper's kits have no speed–torque data"),
    (("--duration-max", "2"), "needs an acceleration limit: give --max-acc"),
    (("--duration-max", "nan", "--max-acc", "5"), "--duration-max: 'nan' is not finite"),
    (("--duration-max", "0", "--max-acc", "5"), "--duration-max: '0' is out of range"),
    (("--duration-max", "1e7", "--max-acc", "5"), "s in [0.001, 3,600]"),
    (("--duration-max", "2", "--duration", "2", "--max-acc", "5"), "either --duration"),
    (("--duration-max", "2", "--timing", "toppra", "--max-acc", "5"), "give --timing cosine, minjerk or optimal"),
    (("--duration-max", "2", "--max-acc", "5", "--max-jerk", "50"), "--max-jerk does not apply to --duration-max"),
    (("--duration-max", "2", "--max-acc", "5", "--top", "3"), "--top applies to a single sizing"),
    (("--duration-max", "0.3", "--max-acc", "20"), "no straight-path motion of 0.3 s or less meets the kinematic"),
])
def test_hostile_timing_options_are_refused(cli, args, message):
    assert message in refused(cli, *args)
