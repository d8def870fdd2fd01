"""`exo-opt size --springs auto`: drives and parallel springs chosen together (exo_opt.actuators.cosize).

On the worked example (examples/planar_arm, a 2-link arm in a vertical plane) with the packaged catalogs:
the co-selected design is re-verified independently here, through the per-sample torque path on a fresh
Context, and must be lighter than the drives alone.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from exo_opt.errors import ExoOptError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "planar_arm" / "planar_arm.toml"


def sized_torques(design, traj, masses):
    """The drives' torques at a sizing basis' samples (the output samples and the law's dense grid), through the
    per-sample torque path (springs out) in a fresh Context with the drive (+ spring) masses set."""
    from exo_opt.pipeline import design_inverse_dynamics, set_drive_masses

    model = design.plant()
    ctx = model.new_context()
    set_drive_masses(design, model.plant, ctx, masses)
    return design_inverse_dynamics(design, model, ctx, traj.q, traj.v, traj.a)


def basis_traj(result, motion):
    """The samples the co-selection's verification sized `motion` at (its rebuilt torque basis)."""
    return next(b for b in result.bases if b.motion == motion.name).traj


@pytest.fixture(scope="module")
def cosized():
    from exo_opt.actuators.sizing import build_bases, prepare_drives
    from exo_opt.design import load_design
    from exo_opt.springs.catalog import load_spring_catalog
    from exo_opt.actuators.cosize import co_size

    d = load_design(EXAMPLE)
    bases = build_bases(d, list(d.motions), 201)
    return d, co_size(d, list(d.motions), prepare_drives(d), bases, load_spring_catalog())


def test_springs_make_the_design_lighter(cosized):
    d, r = cosized
    assert r.springs, "no spring chosen"
    assert r.total_mass_kg < r.drives_alone_kg
    assert r.total_mass_kg == pytest.approx(r.sizing.total_mass_kg + sum(s.mass_kg for s in r.springs))
    # sizing from the bases rebuilt with the springs through the torque path picks the drives co-selection did
    assert r.history[-1][0] == "verification" and r.history[-1][2].endswith("the same drives")


def test_cosized_design_reverified_on_a_fresh_context(cosized):
    """The sizing's RMS requirement at every joint equals the RMS of the per-sample torque path's torques with
    the chosen springs and drive (+ spring) masses in a new Context, plus the rotor's J·N²·q̈; and each is within
    the chosen drive's continuous rating. Spring limits hold at every sample."""
    from exo_opt.actuators.drive import drive_arrays
    from exo_opt.actuators.select import trapezoid_weights
    from exo_opt.pipeline import torques
    from exo_opt.springs.parallel import check_limits

    d, r = cosized
    final = replace(d, springs=r.springs)
    res = r.sizing
    for a in d.actuators:
        c = res.selections[a.label].best
        jn2 = float(drive_arrays([res.drives[a.label]]).reflected_inertia[0])
        rms = []
        for m in d.motions:
            traj = basis_traj(r, m)
            tau_all = sized_torques(final, traj, res.masses_kg)
            j = final.plant().joint_index(a.joint)
            tau = tau_all[:, j] + jn2 * traj.a[:, j]
            w = trapezoid_weights(traj.t)
            rms.append(math.sqrt(float(np.sum(w * tau**2))))  # weights sum to 1
            model = final.plant()
            check_limits(final.springs, model, model.new_context(), traj.q, m.name)  # raises if exceeded
        assert max(rms) == pytest.approx(c.rms_required_Nm, rel=1e-6)
        assert max(rms) <= min(c.continuous_available_Nm, c.thermal_available_Nm) * (1 + 1e-9)


def test_failure_holding_is_the_torque_without_the_spring(cosized):
    """If a spring breaks its drive meets the joint's torque without it: the max |τ| of the design without
    that spring (same drive and spring masses)."""
    from exo_opt.pipeline import torques

    d, r = cosized
    for f in r.failures:
        s = next(x for x in r.springs if x.name == f.spring)
        others = tuple(x for x in r.springs if x.name != f.spring)
        broken = replace(d, springs=others)
        masses = {a: m + s.mass_kg * (a == s.label) for a, m in r.sizing.masses_kg.items()}  # its mass stays
        need = max(float(np.max(np.abs(sized_torques(broken, basis_traj(r, m), masses)[
            :, broken.plant().joint_index(s.joint)]))) for m in d.motions)
        assert f.required_Nm == pytest.approx(need, rel=1e-9)


def test_hold_gives_drives_that_hold_the_arm_without_their_springs(cosized, monkeypatch):
    """spring_failure = "hold": every drive's peak covers its joint's torque if its spring breaks (narrowed drive
    sets, checked by the same verification); refused, naming the joint and torque, when the re-selections run
    out. (The greedy stages promise no ordering of the "hold" and "flag" totals, so none is asserted.)"""
    from exo_opt.actuators.sizing import build_bases, prepare_drives
    from exo_opt.actuators import cosize
    from exo_opt.springs.catalog import load_spring_catalog

    d, flagged = cosized
    args = (d, list(d.motions), prepare_drives(d), build_bases(d, list(d.motions), 201), load_spring_catalog())
    r = cosize.co_size(*args, spring_failure="hold")
    assert all(f.held for f in r.failures)
    for f in r.failures:
        assert r.sizing.selections[f.axis].best.peak_available_Nm >= f.required_Nm
    if all(f.held for f in flagged.failures):
        pytest.skip("every drive already holds its joint without the spring")
    monkeypatch.setattr(cosize, "HOLD_ATTEMPTS", 0)
    with pytest.raises(ExoOptError, match=r'spring_failure = "hold": if spring \S+ breaks, the drive at \S+ must '
                                          r'hold [0-9.]+ N·m but its peak torque is'):
        cosize.co_size(*args, spring_failure="hold")


def test_a_row_beyond_its_limit_is_refused_in_the_catalog_stage(tmp_path):
    """A user's row nearest in rate but rated for 1 N is refused along the motion (named in the history) and
    not chosen."""
    from exo_opt.actuators.sizing import build_bases, prepare_drives
    from exo_opt.design import load_design
    from exo_opt.springs.catalog import load_spring_catalog
    from exo_opt.actuators.cosize import co_size

    f = tmp_path / "mine.toml"
    f.write_text('[[spring]]\nid = "TINY"\nkind = "extension"\nrate_N_per_mm = 1.3\nmax_extension_mm = 500\n'
                 'max_force_N = 1\nmass_g = 5\nsource = "test row"\n')
    d = load_design(EXAMPLE)
    r = co_size(d, list(d.motions), prepare_drives(d), build_bases(d, list(d.motions), 101), load_spring_catalog(f))
    assert all(s.part != "TINY" for s in r.springs)
    assert any("TINY: refused" in note and "maximum force" in note for _, _, note in r.history)


def test_cli_springs_json(cli):
    code, out, err = cli("size", str(EXAMPLE), "--springs", "auto", "--samples", 101, "--json")
    assert code == 0, err
    j = json.loads(out)["springs"]
    assert j["total_mass_kg"] < j["drives_alone_kg"]
    assert j["total_mass_kg"] == pytest.approx(j["drive_mass_kg"] + j["spring_mass_kg"])
    assert {s["axis"] for s in j["springs"]} <= {"shoulder", "elbow"}
    assert set(j["power_off"]) == {"raise", "reach"}  # the example's two motions


@pytest.mark.parametrize("args, message", [
    (("--spring-catalog", "x.toml"), "--spring-catalog applies with --springs auto"),
    (("--springs", "auto", "--duration-max", "2", "--max-acc", "5"), "does not combine with --duration-max"),
    (("--springs", "auto", "--spring-failure", "maybe"), "invalid choice"),
    (("--springs", "auto", "--top", "3"), "drop --top"),
    (("--spring-failure", "hold"), "--spring-failure applies with --springs auto"),
    (("--springs", "auto", "--spring-catalog", "missing.toml"), "missing.toml"),
])
def test_cli_bad_spring_options(cli, args, message):
    code, out, err = cli("size", str(EXAMPLE), "--samples", 51, *args)
    assert code == 2 and out == "" and "Traceback" not in err, (code, out, err)
    assert message in err


SPRINGS_EXAMPLE = EXAMPLE.with_name("planar_arm_springs.toml")


def test_example_design_with_springs_torques_and_statics():
    """examples/planar_arm/planar_arm_springs.toml: `torques` and the static holding torques are the plain arm's
    minus the springs' generalized forces, which are minus the gradient of their energy (central differences)."""
    from exo_opt.design import load_design
    from exo_opt.pipeline import static_torques, torques
    from exo_opt.springs.parallel import spring_potential, spring_torques

    d, plain = load_design(SPRINGS_EXAMPLE), load_design(EXAMPLE)
    model = d.plant()
    ctx = model.new_context()
    m = d.motion("raise")
    # the same drive + spring masses in both (the springs' masses ride with the drives)
    masses = {a.label: a.mass_kg + sum(s.mass_kg for s in d.springs if s.label == a.label) for a in d.actuators}
    ts, ts0 = torques(d, m, samples=51), torques(plain, m, samples=51, drive_masses=masses)
    tau_s = spring_torques(d.springs, model, ctx, ts.q)
    assert np.allclose(ts.tau, ts0.tau - tau_s, atol=1e-9)
    h = 1e-6
    for k in range(2):
        dq = np.zeros_like(ts.q)
        dq[:, k] = h
        grad = (spring_potential(d.springs, model, ctx, ts.q + dq) - spring_potential(d.springs, model, ctx, ts.q - dq)) / (2 * h)
        assert np.allclose(-tau_s[:, k], grad, atol=1e-6 * max(1.0, float(np.max(np.abs(grad)))))
    ctx0 = plain.plant().new_context()
    from exo_opt.pipeline import set_drive_masses

    set_drive_masses(plain, plain.plant().plant, ctx0, masses)
    assert np.allclose(static_torques(d, ts.q), static_torques(plain, ts.q, context=ctx0) - tau_s, atol=1e-9)


def test_auto_keeps_the_design_stated_limits():
    """--springs auto on the example: the shoulder spring the design bounds keeps its stated 400 N / 400 mm as
    limits, checked along the motions; the fixed elbow spring stays as written."""
    from exo_opt.actuators.sizing import build_bases, prepare_drives
    from exo_opt.design import load_design
    from exo_opt.springs.catalog import load_spring_catalog
    from exo_opt.actuators.cosize import co_size

    d = load_design(SPRINGS_EXAMPLE)
    r = co_size(d, list(d.motions), prepare_drives(d), build_bases(d, list(d.motions), 101), load_spring_catalog())
    assert r.total_mass_kg < r.drives_alone_kg
    shoulder = [s for s in r.design.springs if s.label == "shoulder"]
    elbow = [s for s in r.design.springs if s.label == "elbow"]
    assert elbow == [s for s in d.springs if s.label == "elbow"]
    for s in shoulder:
        assert s.max_load <= 400.0 and s.max_deflection <= 0.4
        assert r.limits[s.name]["max_load"] <= 400.0


def test_sweeps_see_the_springs():
    """The sweeps' torques (batched by linearity and per point) and size bases carry the springs: the same
    torques as the design pipeline, and the plain arm's minus the springs' generalized forces."""
    from exo_opt.actuators.torque_basis import torque_basis
    from exo_opt.devices import LOADER, sweep_tasks
    from exo_opt.devices import builtin_designs
    from exo_opt.paths import REPO_ROOT
    from exo_opt.pipeline import torques
    from exo_opt.sweeps import make_plan, parse_config
    from exo_opt.sweeps import tasks as T
    from exo_opt.sweeps.linear import BasisCache, size_bases
    from exo_opt.sweeps.task import point_values, state_for

    def points(text):
        plan = make_plan(parse_config(text, REPO_ROOT / "c.toml"), sweep_tasks(), LOADER, tuple(builtin_designs()))
        state = state_for(plan.task, plan.model, plan.loader)
        state.bases = BasisCache()
        return state, [point_values(state, p) for p in plan.points]

    state, pts = points(f'[sweep]\ntask = "torques"\nmodel = "{SPRINGS_EXAMPLE}"\n[sweep.fixed]\nmotion = "raise"\n'
                        'samples = 101\n[sweep.grid]\npayload_kg = [1.0, 2.0]\n')
    batch = T.torques_batch(state, pts)
    d = state.design
    ts = torques(d, d.motion("raise"), samples=101)  # the design's own payload: 1 kg
    assert batch[0]["peak_tau_shoulder_Nm"] == pytest.approx(float(ts.peak_abs_tau[0]), rel=1e-9)
    assert batch[0]["rms_tau_elbow_Nm"] == pytest.approx(float(ts.rms_tau[1]), rel=1e-9)
    for p, b in zip(pts, batch):
        one = T.torques_run(state, p)
        assert all(one[k] == pytest.approx(b[k], rel=1e-9, abs=1e-10) for k in b)
    state, pts = points(f'[sweep]\ntask = "size"\nmodel = "{SPRINGS_EXAMPLE}"\n[sweep.fixed]\nmotions = "raise"\n'
                        'samples = 101\n[sweep.grid]\npayload_kg = [1.0, 2.0]\n')
    (b,) = size_bases(state, pts[:1])[0]
    ref = torque_basis(d, d.motion("raise"), 101)
    assert np.max(np.abs(b.base - ref.base)) < 1e-9


def test_design_check_lists_the_springs(cli):
    code, out, err = cli("design", "check", str(SPRINGS_EXAMPLE), "--json")
    assert code == 0, err
    springs = {s["name"]: s for s in json.loads(out)["springs"]}
    assert springs["shoulder_zfl"]["stiffness"] == pytest.approx(1000.0) and springs["shoulder_zfl"]["co_selected"]
    assert springs["elbow_torsion"]["neutral_deg"] == pytest.approx(150.0)
    assert springs["elbow_torsion"]["max_deflection"] == pytest.approx(math.radians(270))
