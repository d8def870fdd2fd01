"""Drive sizing with mass feedback for glowinski9 (issue 3): basis, loop, global, CLI."""

import json

import numpy as np
import pytest

from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import drive_arrays
from exo_opt.actuators.select import JointMotion, evaluate, joint_requirement
from exo_opt.actuators.sizing import (build_bases, joint_requirement_for, paper_kit_drives, size_global,
                                      size_sequential, sizing_order)
from exo_opt.actuators.synthetic import synthetic_catalog, synthetic_catalog_toml
from exo_opt.actuators.torque_basis import sizing_samples, torque_basis, torques_with_drives
from exo_opt.devices.glowinski9 import model as dev
from exo_opt.pipeline import motion_trajectory

MOTIONS = ["variant1", "variant2", "variant3"]
SAMPLES = 201
DESIGN = dev.design()
SITES = [a.label for a in DESIGN.actuators]
JOINT_OF = {a.label: a.joint for a in DESIGN.actuators}
DISTAL_TO_PROXIMAL = ("z8", "z7", "z6", "z5", "z4", "z3", "z2")  # the seed's order (Sect. 2.7)


@pytest.fixture(scope="module")
def bases():
    return build_bases(DESIGN, MOTIONS, SAMPLES)


def test_sizing_order_is_the_papers_wrist_first_order(bases):
    # the generic order (deepest joint of the tree first) must give Sect. 2.7's z8 ... z2
    assert sizing_order(bases) == DISTAL_TO_PROXIMAL


@pytest.fixture(scope="module")
def synthetic():
    return drive_arrays(synthetic_catalog(20, 12))


@pytest.fixture(scope="module")
def sequential(synthetic, bases):
    return size_sequential(synthetic, bases, 3, 25.0, True, "synthetic")


def test_basis_is_exact_linear_model_of_inverse_dynamics():
    # inverse dynamics is linear in each body's inertial parameters: the basis must equal a full
    # Drake pass with the masses set in the Context to round-off (1e-9 N·m on ~20 N·m)
    motion = DESIGN.motion("variant2")
    b = torque_basis(DESIGN, motion, 101)
    rng = np.random.default_rng(1)
    for _ in range(3):
        masses = {k: float(m) for k, m in zip(SITES, rng.uniform(0, 3, len(SITES)))}
        np.testing.assert_allclose(b.torques(masses), torques_with_drives(DESIGN, motion, masses, 101), atol=1e-9)


def test_drive_mass_loads_only_proximal_joints():
    # Fig. 6: actuator z_k sits on the body before joint z_k, so its mass cannot load joint z_k or any
    # joint distal of it
    b = torque_basis(DESIGN, DESIGN.motion("variant3"), 51)
    for k in SITES:
        own = dev.JOINT_NAMES.index(JOINT_OF[k])
        assert np.max(np.abs(b.unit[k][:, own:])) < 1e-12


def test_sequential_result_is_a_fixed_point(sequential, synthetic, bases):
    # the loop's claim: with every chosen drive's mass in place, selecting again at every joint picks the
    # same drive. Re-run the selection from scratch under the final masses and compare.
    from exo_opt.actuators.select import select_drive

    for axis in SITES:
        again = select_drive(synthetic, joint_requirement_for(bases, axis, sequential.masses_kg), 1, 25.0, True)
        assert again.best.drive_id == sequential.selections[axis].best.drive_id, axis
    assert sequential.history[-1] == {a: sequential.selections[a].best.drive_id for a in DISTAL_TO_PROXIMAL}


def test_selected_drives_satisfy_requirements_recomputed_with_their_masses(sequential, synthetic):
    # Recompute every joint's torques by a full Drake pass with ALL chosen drive masses in the model
    # (not the basis), add each drive's own reflected inertia, and check it again.
    masses = sequential.masses_kg
    for axis in SITES:
        j = dev.JOINT_NAMES.index(JOINT_OF[axis])
        motions = []
        for name in MOTIONS:
            traj = sizing_samples(DESIGN, DESIGN.motion(name), SAMPLES)  # the samples sizing checks
            tau = torques_with_drives(DESIGN, DESIGN.motion(name), masses, SAMPLES)[:, j]
            motions.append(JointMotion(name, traj.t, tau, traj.v[:, j], traj.a[:, j]))
        i = sequential.selections[axis].best.index
        ev = evaluate(synthetic.subset([i]), joint_requirement(JOINT_OF[axis], motions), 25.0)
        assert ev.feasible(True)[0], axis
        assert ev.peak_required[0] == pytest.approx(sequential.selections[axis].best.peak_required_Nm, rel=1e-5)


def test_each_choice_is_the_lightest_feasible(sequential, synthetic, bases):
    for axis in DISTAL_TO_PROXIMAL:
        ev = evaluate(synthetic, joint_requirement_for(bases, axis, sequential.masses_kg), 25.0)
        ok = ev.feasible(True)
        assert sequential.selections[axis].best.mass_kg == pytest.approx(np.min(synthetic.mass[ok]))


def test_global_is_never_heavier_than_sequential(synthetic, bases, sequential):
    glob = size_global(synthetic, bases, 25.0, True, "synthetic", incumbent=sequential)
    assert glob.total_mass_kg <= sequential.total_mass_kg + 1e-12
    # and it is a valid assignment: every chosen drive feasible under the others' masses
    for axis in SITES:
        ev = evaluate(synthetic, joint_requirement_for(bases, axis, glob.masses_kg), 25.0)
        assert ev.feasible(True)[glob.selections[axis].best.index]


def test_global_lists_top_n_chosen_first(synthetic, bases, sequential):
    # --top N must hold in global mode too (it was silently 1)
    glob = size_global(synthetic, bases, 25.0, True, "synthetic", incumbent=sequential, top=3)
    for axis in SITES:
        sel = glob.selections[axis]
        assert len(sel.candidates) == min(3, sel.n_feasible) and sel.candidates[0] == sel.best
        assert len({c.drive_id for c in sel.candidates}) == len(sel.candidates)


def test_heavier_distal_drives_raise_proximal_requirement(bases):
    # mass feedback matters: the shoulder requirement grows with the distal drives' mass
    light = joint_requirement_for(bases, "z4", {k: 0.1 for k in ("z5", "z6", "z7", "z8")})
    heavy = joint_requirement_for(bases, "z4", {k: 1.0 for k in ("z5", "z6", "z7", "z8")})
    assert heavy.peak_torque > light.peak_torque + 1.0


def test_paper_kits_reproduce_the_papers_choice_distal_of_the_shoulder(bases):
    # Sect. 2.7: EC32+GP32A kits at z6-z8, EC45+GP42C at z5, EC90+GP62A at z4. Selecting the lightest kit
    # whose printed max torque covers our peak (mass fed back) must give the same kits there. (At z2 and
    # z3 the paper used the 2.14 kg kit for uniformity; our requirement there is met by the 0.57 kg kit.)
    kits = drive_arrays(paper_kit_drives(load_catalog()))
    result = size_sequential(kits, bases, 1, 25.0, False, "paper kits")
    chosen = {a: result.selections[a].best.motor for a in SITES}
    assert chosen["z8"] == chosen["z7"] == chosen["z6"] == "paper-z6-z8"
    assert chosen["z5"] == "paper-z5"
    assert chosen["z4"] == "paper-z2-z4"


def test_cli_json(cli, tmp_path):
    cat = tmp_path / "syn.toml"
    cat.write_text(synthetic_catalog_toml(10, 10))
    code, out, err = cli("size", "glowinski9", "--catalog", cat, "--strict", "--json", "--motions",
                         "variant1,variant3", "--samples", "101")
    assert code == 0, err
    obj = json.loads(out)
    assert set(obj["joints"]) == set(dev.JOINT_NAMES)
    for j in obj["joints"].values():
        for key in ("motor", "gearhead", "ratio", "mass_kg", "peak_required_Nm", "rms_required_Nm",
                    "peak_available_Nm", "continuous_available_Nm", "speed_required_rad_s", "speed_available_rad_s"):
            assert key in j
        assert j["peak_required_Nm"] <= j["peak_available_Nm"] and j["rms_required_Nm"] <= j["continuous_available_Nm"]
    assert obj["total_mass_kg"] == pytest.approx(sum(j["mass_kg"] for j in obj["joints"].values()))
    assert obj["iterations"] >= 1 and obj["catalog"].endswith("syn.toml")


def test_cli_no_drive_fits(cli, tmp_path):
    # the smallest synthetic motor (31 g) with its two gearheads cannot drive the shoulder
    text = synthetic_catalog_toml(2, 2)
    cat = tmp_path / "tiny.toml"
    cat.write_text(text[: text.index("[[motor]]", text.index("SYN-M00"))])
    code, out, err = cli("size", "glowinski9", "--catalog", cat, "--strict")
    # issue 20: no feasible design is exit 1 (2 stays bad input), with the joints that fit and per failing joint why
    assert code == 1 and "Traceback" not in err
    assert "NO FEASIBLE DESIGN" in out and "joint 'z" in out and "closest" in out and "short by" in out


def test_cli_bad_inputs(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[[motor]]\nid = 'M1'\nfoo = 3\n")
    code, _, err = cli("size", "glowinski9", "--catalog", bad)
    assert code == 2 and "bad.toml" in err and "Traceback" not in err
    code, _, err = cli("size", "glowinski9", "--motions", "variant1,nosuch")
    assert code == 2 and "unknown motion 'nosuch'" in err
    code, _, err = cli("size", "lan")
    assert code == 2 and "glowinski9" in err


@pytest.mark.parametrize("rating", ["peak_torque", "continuous_torque"])
def test_mass_bound_admits_a_drive_within_the_feasibility_tolerance(synthetic, bases, rating):
    # _MassBound must never exclude a drive that `evaluate` calls feasible. evaluate accepts a requirement
    # up to MARGIN_TOL (1e-6) above the available torque, so a drive whose peak (or continuous) torque is
    # 5e-7 below the requirement is feasible and the bound must still count it.
    from dataclasses import replace

    from exo_opt.actuators.sizing import _MassBound, loading_sites

    req = joint_requirement_for(bases, "z8", {})
    ev = evaluate(synthetic, req, 25.0)
    i = int(np.flatnonzero(ev.feasible(True))[np.argmin(synthetic.mass[ev.feasible(True)])])
    # no reflected inertia anywhere, so the bound's peak and RMS are the requirement's exactly;
    # drive i just below it, every other drive far below it
    need = req.peak_torque if rating == "peak_torque" else req.rms_torque
    value = np.full(len(synthetic), 0.5 * need)
    value[i] = need * (1 - 5e-7)
    drives = replace(synthetic, **{rating: value}, reflected_inertia=np.zeros(len(synthetic)))
    assert evaluate(drives.subset([i]), req, 25.0).feasible(True)[0]
    order = sizing_order(bases)
    bound = _MassBound({a: drives for a in order}, {a: None for a in order}, bases, True, loading_sites(bases))
    assert bound.remaining({}, ("z8",))[0] <= drives.mass[i]


def _coupled(bases, keep, scale):
    """Bases cut to the sites `keep`, with unit torques scaled: scale[(site, axis)] multiplies site's load on axis."""
    from dataclasses import replace

    out = []
    for b in bases:
        unit = {k: b.unit[k].copy() for k in keep}
        for (k, axis), f in scale.items():
            unit[k][:, next(s.joint_index for s in b.sites if s.label == axis)] *= f
        out.append(replace(b, unit=unit, sites=tuple(s for s in b.sites if s.label in keep)))
    return out


def _exhaustive(drives, bases, order):
    """Least total mass over every feasible assignment (each distinct mass level at each joint, distal first),
    each leaf re-checked under its final masses; pruned only by the incumbent (exact: masses are >= 0)."""
    best = [np.inf]

    def rec(depth, masses, total):
        if total >= best[0]:
            return
        if depth == len(order):
            if all(evaluate(drives, joint_requirement_for(bases, a, masses), 25.0).feasible(True)[
                    np.flatnonzero(drives.mass == masses[a])].any() for a in order):
                best[0] = total
            return
        axis = order[depth]
        ok = evaluate(drives, joint_requirement_for(bases, axis, masses), 25.0).feasible(True)
        for m in sorted(set(drives.mass[ok].tolist())):
            rec(depth + 1, {**masses, axis: m}, total + m)

    rec(0, {}, 0.0)
    return best[0]


@pytest.fixture(scope="module")
def packaged_sub():
    # a seeded sample of 400 fully documented packaged drives under 1 kg
    d = drive_arrays(load_catalog())
    pool = np.flatnonzero((d.n_unverified == 0) & (d.mass < 1.0))
    return d.subset(np.sort(np.random.default_rng(5).choice(pool, 400, replace=False)))


@pytest.mark.parametrize("counterweight", [False, True])
def test_global_equals_exhaustive_search_on_a_small_sub_catalog(packaged_sub, counterweight):
    # z5, z4, z3 of glowinski9 on a packaged sub-catalog, against an exhaustive enumeration of every feasible mass
    # level per joint. As modelled, lighter distal drives only lower the proximal loads and sequential is optimal;
    # with the z5 drive's load on z4 reversed and tripled (a counterweight) a heavier z5 drive lightens z4's, the
    # greedy distal-first choice is no longer optimal and global (all levels) must find the lighter optimum.
    scale = {("z5", "z4"): -3.0} if counterweight else {}
    bases = _coupled(build_bases(DESIGN, MOTIONS, 51), ("z5", "z4", "z3"), scale)
    order = sizing_order(bases)
    seq = size_sequential(packaged_sub, bases, 1, 25.0, True, "sub")
    glob = size_global(packaged_sub, bases, 25.0, True, "sub", incumbent=seq, levels=10**6)
    best = _exhaustive(packaged_sub, bases, order)
    assert glob.total_mass_kg == pytest.approx(best, rel=1e-12)
    if counterweight:
        assert glob.total_mass_kg < seq.total_mass_kg - 1e-3 and glob.nodes > 1
    else:
        assert glob.total_mass_kg == pytest.approx(seq.total_mass_kg, rel=1e-12)
    for axis in order:
        ev = evaluate(packaged_sub, joint_requirement_for(bases, axis, glob.masses_kg), 25.0)
        assert ev.feasible(True)[glob.selections[axis].best.index], axis
    # the default truncation to 6 mass levels is never heavier than sequential
    assert size_global(packaged_sub, bases, 25.0, True, "sub", incumbent=seq).total_mass_kg <= seq.total_mass_kg


def test_global_rechecks_leaves_when_a_later_drive_loads_an_earlier_joint(packaged_sub):
    # make the z3 drive (chosen last) load z5 (chosen first): a node's requirement at z5 cannot include it, so the
    # branch and bound must re-check each leaf under its final masses (it then searches the assignments whose
    # partial loads admit each choice, as the exhaustive reference does; never heavier than sequential)
    bases = _coupled(build_bases(DESIGN, MOTIONS, 51), ("z5", "z4", "z3"), {})
    for b in bases:
        j5 = next(s.joint_index for s in b.sites if s.label == "z5")
        b.unit["z3"][:, j5] = 0.8 * b.unit["z5"][:, next(s.joint_index for s in b.sites if s.label == "z4")]
    order = sizing_order(bases)
    seq = size_sequential(packaged_sub, bases, 1, 25.0, True, "sub")
    glob = size_global(packaged_sub, bases, 25.0, True, "sub", incumbent=seq, levels=10**6)
    for axis in order:
        ev = evaluate(packaged_sub, joint_requirement_for(bases, axis, glob.masses_kg), 25.0)
        assert ev.feasible(True)[glob.selections[axis].best.index], axis
    assert glob.total_mass_kg <= seq.total_mass_kg
    assert glob.total_mass_kg == pytest.approx(_exhaustive(packaged_sub, bases, order), rel=1e-12)


def test_packaged_catalog_has_no_placeholders(cli):
    # the packaged catalog (MGDB + the seed's maxon entries) excludes drives with an unknown mass, peak or
    # continuous rating, so every joint gets a drive whose torque capability and mass are known
    code, out, err = cli("size", "glowinski9", "--json", "--samples", 51, "--motions", "variant1")
    assert code == 0, err
    joints = json.loads(out)["joints"]
    for name, j in joints.items():
        assert j["torque_verified"] is True and j["unverified"] == {}, name  # no unverified check by default
        assert j["mass_kg"] is not None and j["mass_source"] == "catalog", name
    code, out, err = cli("size", "glowinski9", "--samples", 51, "--motions", "variant1")
    assert code == 0 and "placeholders" not in out and "unverified at" not in out


def test_mass_bound_compiled_bounds_have_the_numpy_bits():
    """_MassBound._bounds's compiled elementwise part gives the numpy expressions' (peak, RMS) bit for bit, on
    random torque intervals, accelerations and reflected-inertia bins (signs, zeros, ties, several motions)."""
    from exo_opt.actuators import sizing
    from exo_opt.actuators.select import trapezoid_weights
    from exo_opt.rnea import compiled_kernels_available

    if not compiled_kernels_available():
        pytest.skip("numba not installed: _bounds has only its numpy form")
    rng = np.random.default_rng(7)
    for trial in range(300):
        lengths = rng.integers(3, 260, size=rng.integers(1, 5))
        m = int(lengths.sum())
        mb = object.__new__(sizing._MassBound)
        a = rng.normal(0.0, 10.0, m)
        a[rng.random(m) < 0.1] = 0.0
        mb.acc = {"x": a}
        mb.weights = {"x": [trapezoid_weights(np.sort(rng.random(k)) * 2.0) for k in lengths]}
        mb.segments = {"x": sizing._segments(mb.weights["x"])}
        mb.kernel = sizing._excess_kernel()
        lo = rng.normal(0.0, 3.0, m)
        hi = lo + np.abs(rng.normal(0.0, 2.0, m)) * (rng.random(m) < 0.8)
        r_lo = float(rng.choice([0.0, rng.random()]))
        r_hi = r_lo + float(rng.random())
        got = mb._bounds("x", lo, hi, r_lo, r_hi)
        mb.kernel = None  # the numpy form
        fallback = mb._bounds("x", lo, hi, r_lo, r_hi)
        # the expressions _bounds had before it was compiled (issue 24), as the oracle
        lo2, hi2 = lo + np.minimum(r_lo * a, r_hi * a), hi + np.maximum(r_lo * a, r_hi * a)
        d = np.where(lo2 > 0, lo2, np.where(hi2 < 0, -hi2, 0.0))
        rms, start = 0.0, 0
        for w in mb.weights["x"]:
            seg = d[start:start + len(w)]
            rms = max(rms, float(np.sqrt(max(w @ (seg * seg), 0.0))))
            start += len(w)
        assert got == fallback == (float(np.max(d)), rms), (trial, got, fallback)


def test_global_sizings_pruned_levels_and_lean_bound_are_the_plain_ones(synthetic, bases):
    """issue 24: `_Pool.levels` evaluates only the drives under the budget that meet the node's necessary
    conditions, and `_MassBound.lightest` skips a bin's RMS where no drive reaches its peak bound. Both must give
    what the plain forms give: the same lightest masses as `lightest_reference`, and the same (drive, mass) levels,
    in order, as evaluating whole blocks, up to the first level at or above the budget (where the search stops)."""
    from exo_opt.actuators.sizing import _MassBound, _Pool, loading_sites

    order = sizing_order(bases)
    dsets = {a: synthetic for a in order}
    bound = _MassBound(dsets, {a: None for a in order}, bases, True, loading_sites(bases))

    def plain_levels(pool, req, n_levels, budget):
        found, last = 0, None
        for start, stop in pool.blocks:
            if pool.mass[start] >= budget:
                return
            ev = evaluate(pool.block(start, stop), req, 25.0, prune=True)
            ok = np.flatnonzero(ev.feasible(True))
            for k in ok[np.lexsort((-ev.margin[ok], ev.n_unverified[ok], pool.mass[start + ok]))]:
                mk = float(pool.mass[start + k])
                if last is not None and mk == last:
                    continue
                last = mk
                yield int(pool.index[start + k]), mk
                found += 1
                if found >= n_levels:
                    return

    def until(levels, budget):
        out = []
        for i, m in levels:
            if m >= budget:
                break
            out.append((i, m))
        return out

    rng = np.random.default_rng(3)
    checked = 0
    for trial in range(60):
        depth = int(rng.integers(0, len(order)))
        masses = {a: float(rng.choice(synthetic.mass)) for a in order[:depth]}
        open_axes = order[depth:]
        cap = float(rng.uniform(0.05, 3.0))
        lower: dict = {}
        for p in open_axes:
            m = bound.lightest(p, masses, open_axes, cap, lower)
            assert m == bound.lightest_reference(p, masses, open_axes, cap, lower), (trial, p)
            lower[p] = m if np.isfinite(m) else 0.0
        axis = open_axes[0]
        pool = _Pool(synthetic, bound, axis, float(rng.uniform(0.5, 6.0)))
        req = joint_requirement_for(bases, axis, masses)
        for budget in (float(rng.uniform(0.0, 2.0)), np.inf):
            n_levels = int(rng.integers(1, 8))
            got = list(pool.levels(req, 25.0, True, n_levels, lambda: budget))
            want = list(plain_levels(pool, req, n_levels, budget))
            assert until(got, budget) == until(want, budget), (trial, budget)
            assert got == until(got, budget) or budget == np.inf  # nothing at or above the budget evaluated
            checked += len(want)
    assert checked > 50  # the cases reach feasible levels


def test_lean_global_paths_give_the_counted_ones(synthetic, bases):
    """issue 24: size_bases (global, top 1) makes its sequential incumbent without counting feasible drives, and
    least_total_mass (mass_without_requirements) skips the rankings; both must give what the counted sizing gives:
    the same selections, nodes and total."""
    from exo_opt.actuators.sizing import DriveSets, JointOptions, least_total_mass, size_bases

    order = sizing_order(bases)
    ds = DriveSets(DESIGN.name, {a: synthetic for a in order}, {a: JointOptions() for a in order}, "synthetic", True)
    seq = size_sequential(ds.sets, bases, 1, 25.0, True, "synthetic", ds.constraints, True)
    want = size_global(ds.sets, bases, 25.0, True, "synthetic", incumbent=seq, constraints=ds.constraints)
    got = size_bases(ds, bases, "global")
    assert got.nodes == want.nodes and got.masses_kg == want.masses_kg
    # repr: a candidate's unknown friction is NaN, which == never matches
    assert repr({a: s.best for a, s in got.selections.items()}) == repr({a: s.best for a, s in want.selections.items()})
    assert {a: s.n_feasible for a, s in got.selections.items()} == {a: s.n_feasible for a, s in want.selections.items()}
    assert least_total_mass(ds, bases, "global") == want.total_mass_kg
    assert least_total_mass(ds, bases, "sequential") == seq.total_mass_kg


@pytest.mark.parametrize("case", ["plain", "counterweight", "later_load"])
def test_tight_bound_gives_the_plain_global_sizing(packaged_sub, case):
    """issue 24: least_total_mass's search (size_global tight=True) bounds with the thermal limit, the
    speed-torque line and the RMS speed too. A valid lower bound cuts only subtrees without a lighter leaf, so the
    choice and the total must be the plain search's (and the exhaustive optimum where levels are not truncated),
    with no more nodes; the counterweight case is one where global beats sequential, the later-load case one
    where leaves are re-checked under their final masses."""
    bases = _coupled(build_bases(DESIGN, MOTIONS, 51), ("z5", "z4", "z3"),
                     {("z5", "z4"): -3.0} if case == "counterweight" else {})
    if case == "later_load":
        for b in bases:
            j5 = next(s.joint_index for s in b.sites if s.label == "z5")
            b.unit["z3"][:, j5] = 0.8 * b.unit["z5"][:, next(s.joint_index for s in b.sites if s.label == "z4")]
    order = sizing_order(bases)
    seq = size_sequential(packaged_sub, bases, 1, 25.0, True, "sub")
    for levels in (6, 10**6):
        plain = size_global(packaged_sub, bases, 25.0, True, "sub", incumbent=seq, levels=levels, rank=False)
        tight = size_global(packaged_sub, bases, 25.0, True, "sub", incumbent=seq, levels=levels, rank=False,
                            tight=True)
        assert {a: s.best.index for a, s in tight.selections.items()} == \
            {a: s.best.index for a, s in plain.selections.items()}
        assert tight.masses_kg == plain.masses_kg and tight.total_mass_kg == plain.total_mass_kg
        assert tight.nodes <= plain.nodes
    assert tight.total_mass_kg == pytest.approx(_exhaustive(packaged_sub, bases, order), rel=1e-12)
    if case == "counterweight":
        assert tight.total_mass_kg < seq.total_mass_kg - 1e-3  # the search had to leave the incumbent


@pytest.mark.parametrize("seed", range(4))
def test_tight_bound_lies_between_the_plain_bound_and_the_lightest_feasible_drive(packaged_sub, bases, seed):
    """`_MassBound.lightest_tight` adds necessary conditions to `lightest` (the same peak and RMS bounds), so it
    is never below it, and it must never exceed the lightest drive `evaluate` finds feasible for any admissible
    choice of the open drives: here the open drives' masses drawn from their usable range (each open axis at most
    the cap less the others' lower bounds, as the bound assumes), the drive then evaluated with its exact loads."""
    from exo_opt.actuators.sizing import _MassBound, loading_sites

    order = sizing_order(bases)
    dsets = {a: packaged_sub for a in order}
    cons = {a: None for a in order}
    plain = _MassBound(dsets, cons, bases, True, loading_sites(bases))
    tight = _MassBound(dsets, cons, bases, True, loading_sites(bases), tight_ambient_C=25.0)
    rng = np.random.default_rng(seed)
    fed = packaged_sub.mass
    for trial in range(8):
        depth = int(rng.integers(0, len(order)))
        masses = {a: float(rng.choice(fed)) for a in order[:depth]}
        open_axes = order[depth:]
        p = open_axes[0]
        # every open mass loading p at its extremes and a random value: the bound holds for each
        for pick in ("low", "high", "random"):
            others = {}
            for k in open_axes[1:]:
                ok = fed[tight.usable[k]]
                others[k] = float({"low": ok.min(), "high": ok.max()}.get(pick, rng.choice(ok)))
            lower = {}  # p is bounded first: no lower bounds of earlier open axes
            m_plain = plain.lightest(p, masses, open_axes, np.inf, lower)
            m_tight = tight.lightest_tight(p, masses, open_axes, np.inf, lower)
            assert m_plain <= m_tight, (trial, p)
            ev = evaluate(packaged_sub, joint_requirement_for(bases, p, {**masses, **others}), 25.0)
            feasible = ev.feasible(True)
            if feasible.any():
                assert m_tight <= fed[feasible].min(), (trial, p, pick)


@pytest.mark.parametrize("strict", [True, False])
def test_sorted_views_cut_from_the_unconstrained_one_are_the_gathered_ones(packaged_sub, strict):
    """issue 24: _sorted_view keeps views by the constraints' value and cuts a constrained view from the
    unconstrained one; it must hold what gathering from the whole set gives: the drives the constraints (and, strict,
    verification) keep, lightest first (stable), every array's values in that order, the exclusion counts."""
    from exo_opt.actuators import sizing
    from exo_opt.actuators.drive import DriveConstraints, constraint_mask
    from exo_opt.actuators.select import _line_coefficients

    d = packaged_sub
    for c in (None, DriveConstraints(max_ratio=60.0), DriveConstraints(max_reflected_inertia_kg_m2=1e-4,
                                                                      max_backdrive_torque_Nm=0.5),
              DriveConstraints()):
        sizing._VIEWS.clear()
        if c is not None:
            sizing._sorted_view(d, DriveConstraints(max_ratio=1e3), strict)  # a different value: not this view
        view = sizing._sorted_view(d, c, strict)
        again = sizing._sorted_view(d, None if c is None else DriveConstraints(**c.__dict__), strict)
        assert again is view  # an equal value, a new object: the same view
        allowed, excluded = constraint_mask(d, c)
        if strict:
            allowed = allowed & (d.n_unverified == 0)
        mass = np.where(np.isnan(d.mass), np.inf, d.mass)
        order = np.argsort(mass, kind="stable")
        idx = order[allowed[order]]
        assert np.array_equal(view.index, idx) and view.mass.tobytes() == mass[idx].tobytes()
        u, v = _line_coefficients(d)
        want = [d.peak_torque, d.continuous_torque, d.speed_limit, d.continuous_speed_limit]
        got = [view.peak, view.continuous, view.speed, view.continuous_speed]
        want += [d.reflected_inertia, u, v, d.current_per_torque, d.no_load_current, d.resistance,
                 d.thermal_resistance, d.max_winding_temperature]
        got += list(view.checks)
        for x, y in zip(want, got):
            assert np.ascontiguousarray(x[idx], dtype=float).tobytes() == y.tobytes() and y.flags.c_contiguous
        assert view.excluded == {**d.excluded, **excluded}
