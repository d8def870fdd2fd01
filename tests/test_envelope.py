"""Drive envelopes as timing limits: Drake's reflected rotor inertia, the envelope, drives files, toppra
under drives (re-checked on a fresh plant) and `exo-opt torques --drives FILE`.

The drives come from the SYNTHETIC catalog (exo_opt.actuators.synthetic: plausible scaling laws, not
datasheet data) where a test needs drives of chosen strength; the last test uses the packaged catalog.
"""

import json

import numpy as np
import pytest

from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import Drive, drives_from_catalog
from exo_opt.actuators.synthetic import synthetic_catalog_toml
from exo_opt.design import load_design
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.dynamics import inverse_dynamics
from exo_opt.errors import ExoOptError
from exo_opt.actuators.drives_file import load_drives_file
from exo_opt.motion.envelope import JointDrive, drive_envelope, joint_drive
from exo_opt.motion.timing import Timing
from exo_opt.pipeline import fastest_motion, set_drive_masses, timed_torques

DESIGN = g9.design()
V1 = DESIGN.motion("variant1")
Z4, Z5 = "z4_shoulder_flexion", "z5_elbow_flexion"


@pytest.fixture(scope="module")
def catalog_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("drives")
    (d / "syn.toml").write_text(synthetic_catalog_toml(12, 10))
    return d


def drives_file(folder, z4=("SYN-M10", "SYN-GH10-04"), z5=("SYN-M05", "SYN-GH05-06"), name="drives.toml"):
    path = folder / name
    path.write_text(f'catalog = "syn.toml"\nz4 = {{ motor = "{z4[0]}", gearhead = "{z4[1]}" }}\n'
                    f'z5_elbow_flexion = {{ motor = "{z5[0]}", gearhead = "{z5[1]}" }}\n')
    return path


@pytest.mark.parametrize("which", ["glowinski9", "planar_arm"])
def test_drake_reflects_rotor_inertia_into_mass_matrix_and_inverse_dynamics(which):
    # J·N² on the joint's diagonal, nowhere else, in both CalcMassMatrix and CalcInverseDynamics; the planar
    # arm's URDF has no actuators: exo_opt.model adds one per joint so drives can go on any model
    from pydrake.multibody.tree import MultibodyForces

    if which == "glowinski9":
        model, joint = DESIGN.plant(), Z4
    else:
        from exo_opt.paths import REPO_ROOT

        model = load_design(REPO_ROOT / "examples/planar_arm/planar_arm.toml").plant()
        joint = model.joint_names[0]
    n = len(model.joint_names)
    k = model.joint_index(joint)
    ctx = model.new_context()
    rng = np.random.default_rng(1)
    q, v, a = rng.uniform(-0.5, 0.5, n), rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)
    p = model.plant

    def mass_and_id():
        p.SetPositions(ctx, q)
        p.SetVelocities(ctx, v)
        f = MultibodyForces(p)
        p.CalcForceElementsContribution(ctx, f)
        return p.CalcMassMatrix(ctx), p.CalcInverseDynamics(ctx, a, f)

    M0, t0 = mass_and_id()
    J, N = 3.5e-6, 85.0
    model.set_rotor_inertia(ctx, joint, J, N)
    M1, t1 = mass_and_id()
    expect = np.zeros((n, n))
    expect[k, k] = J * N**2
    np.testing.assert_allclose(M1 - M0, expect, atol=1e-15)
    np.testing.assert_allclose(t1 - t0, expect @ a, atol=1e-12)
    with pytest.raises(ExoOptError, match="rotor inertia"):
        model.set_rotor_inertia(ctx, joint, -1.0, N)


def test_envelope_of_a_drive():
    cat = load_catalog()
    d = next(x for x in drives_from_catalog(cat) if not x.missing().keys() & {"peak_torque", "speed_torque_line",
                                                                               "peak_speed", "reflected_inertia"})
    jd = joint_drive(d)
    w0, t_st = d.speed_torque_line
    assert (jd.peak_torque, jd.stall_torque, jd.no_load_speed, jd.speed_limit) == (d.peak_torque, t_st, w0,
                                                                                    d.speed_limit)
    assert jd.reflected_inertia == pytest.approx(d.reflected_inertia, rel=1e-12)
    env = drive_envelope(("a", "b"), {"b": jd})
    v = np.array([[0.0, 0.0], [3.0, 0.3 * w0], [0.0, w0]])
    lim = env.torque_limit(v)
    assert np.all(np.isinf(lim[:, 0]))  # no drive on joint a
    np.testing.assert_allclose(lim[:, 1], np.minimum(jd.peak_torque, t_st * (1 - np.abs(v[:, 1]) / w0)))
    assert lim[2, 1] == pytest.approx(0.0, abs=1e-12)  # nothing left at the no-load speed
    # a drive without the data an envelope needs is refused, naming the fields
    bad = Drive(cat.motor("EC45flat-339286"), cat.gearhead("GP42C-203115"))
    with pytest.raises(ExoOptError, match=r"drive EC45flat-339286\+GP42C-203115: the catalog lacks .*max_intermittent"):
        joint_drive(bad)
    with pytest.raises(ExoOptError, match="not moving joints"):
        drive_envelope(("a",), {"c": jd})


def test_drives_file_errors(catalog_dir):
    good = drives_file(catalog_dir)
    drives = load_drives_file(good, DESIGN)
    assert set(drives) == {Z4, Z5} and drives[Z4].id == "SYN-M10+SYN-GH10-04"
    cases = {
        'catalog = "syn.toml"\nz9 = { motor = "SYN-M06", gearhead = "SYN-GH06-05" }\n': "'z9' is not a joint",
        'catalog = "syn.toml"\nz4 = { motor = "SYN-M06", gearhead = "SYN-GH06-05" }\n'
        'z4_shoulder_flexion = { motor = "SYN-M06", gearhead = "SYN-GH06-05" }\n': "second time",
        'catalog = "syn.toml"\nz4 = { motor = "SYN-M06" }\n': "must be {motor",
        'catalog = "syn.toml"\nz4 = { motor = "NOPE", gearhead = "SYN-GH06-05" }\n': "no motor with id 'NOPE'",
        'catalog = "missing.toml"\nz4 = { motor = "SYN-M06", gearhead = "SYN-GH06-05" }\n': "does not exist",
        'catalog = 3\n': "catalog must be a file name",
        'catalog = "syn.toml"\n': "names no drive",
        # the synthetic motors mount only their own family: M06 on GH05 is not a pair of the catalog
        'catalog = "syn.toml"\nz4 = { motor = "SYN-M06", gearhead = "SYN-GH05-05" }\n':
            "z4: motor SYN-M06 does not mount on gearhead SYN-GH05-05 (not a compatible pair in ",
        'z4 = { motor = ': "not valid TOML",
    }
    for i, (text, needle) in enumerate(cases.items()):
        path = catalog_dir / f"bad{i}.toml"
        path.write_text(text)
        with pytest.raises(ExoOptError, match=needle.replace("{", r"\{").replace("(", r"\(")):
            load_drives_file(path, DESIGN)
    with pytest.raises(ExoOptError, match="does not exist"):
        load_drives_file(catalog_dir / "none.toml", DESIGN)


def fresh_torques(drives, ts):
    """τ of the returned samples on a FRESH context: drive masses and rotor inertias set here, not by the pipeline."""
    plant = DESIGN.plant()
    ctx = plant.new_context()
    set_drive_masses(DESIGN, plant.plant, ctx, {j: d.mass for j, d in drives.items()})
    for j, d in drives.items():
        plant.set_rotor_inertia(ctx, j, d.motor.rotor_inertia + (d.gearhead.inertia or 0.0), d.ratio)
    return inverse_dynamics(plant.plant, ctx, ts.q, ts.v, ts.a)


def envelope_of(drive, v):
    w0, t_st = drive.speed_torque_line
    return np.minimum(drive.peak_torque, t_st * (1 - np.abs(v) / w0))


@pytest.mark.parametrize("z4", [("SYN-M10", "SYN-GH10-04"), ("SYN-M06", "SYN-GH06-07")])
def test_fastest_motion_under_drives_keeps_their_envelopes(catalog_dir, z4):
    drives = load_drives_file(drives_file(catalog_dir, z4=z4, name=f"d_{z4[1]}.toml"), DESIGN)
    res = fastest_motion(DESIGN, V1, drives, max_acceleration=50.0, samples=801)
    ts, tm = res.series, res.motion
    tau = fresh_torques(drives, ts)
    np.testing.assert_allclose(tau, ts.tau, atol=1e-9)
    for joint, d in drives.items():
        k = DESIGN.plant().joint_index(joint)
        lim = envelope_of(d, ts.v[:, k])
        assert np.all(np.abs(tau[:, k]) <= lim * (1 + 1e-6) + 1e-9)
        assert np.all(np.abs(ts.v[:, k]) <= d.speed_limit * (1 + 1e-6))
    # time-optimal: the shoulder drive's envelope is reached somewhere (within 0.5 %)
    k4 = DESIGN.plant().joint_index(Z4)
    assert np.min(envelope_of(drives[Z4], ts.v[:, k4]) - np.abs(tau[:, k4])) <= 5e-3 * drives[Z4].peak_torque
    assert tm.peaks.torque_margin.min() >= -1e-6
    # the tangent refinement never ends slower than its first, conservative pass
    assert tm.info["durations_s"][-1] <= tm.info["durations_s"][0] * (1 + 1e-6)
    if z4[1] == "SYN-GH06-07":  # ratio 166: the speed–torque line binds, above the peak-torque plateau
        d = drives[Z4]
        w0, t_st = d.speed_torque_line
        kink = w0 * (1 - d.peak_torque / t_st)
        on_line = np.abs(ts.v[:, k4]) > kink
        assert np.any(on_line)
        gap = envelope_of(d, ts.v[:, k4]) - np.abs(tau[:, k4])
        assert np.min(gap[on_line]) <= 0.01 * d.peak_torque


def test_pipeline_torques_carry_the_reflected_inertia(catalog_dir):
    drives = load_drives_file(drives_file(catalog_dir), DESIGN)
    res = fastest_motion(DESIGN, V1, drives, max_acceleration=50.0)
    ts = res.series
    no_rotor = {j: JointDrive(**{**joint_drive(d).__dict__, "rotor_inertia": 0.0}) for j, d in drives.items()}
    bare = timed_torques(DESIGN, V1, Timing("cosine"), drives=no_rotor)  # same masses, J = 0
    plant = DESIGN.plant()
    ctx = plant.new_context()
    set_drive_masses(DESIGN, plant.plant, ctx, {j: d.mass for j, d in drives.items()})
    tau_bare = inverse_dynamics(plant.plant, ctx, ts.q, ts.v, ts.a)  # the toppra motion, rotors left out
    for joint, d in drives.items():
        k = plant.joint_index(joint)
        np.testing.assert_allclose(ts.tau[:, k] - tau_bare[:, k], joint_drive(d).reflected_inertia * ts.a[:, k],
                                   atol=1e-9)
    # more inertia cannot make the fastest motion faster
    assert ts.t[-1] >= fastest_motion(DESIGN, V1, no_rotor, max_acceleration=50.0).series.t[-1] * (1 - 1e-6)
    assert bare.series.t[-1] == 2.0


def test_drive_envelopes_check_the_fixed_duration_laws(catalog_dir):
    drives = load_drives_file(drives_file(catalog_dir, z4=("SYN-M05", "SYN-GH05-05")), DESIGN)
    # a 6.9 N·m peak cannot hold the arm horizontal (about 21 N·m): every law refuses
    for timing in (Timing("cosine"), Timing("minjerk"), Timing("toppra", None, 5.0)):
        with pytest.raises(ExoOptError, match=r"z4 needs .* N·m to hold the end pose; drive SYN-M05\+SYN-GH05-05 gives "
                                              r"6\.884 N·m at 0 rad/s"):
            timed_torques(DESIGN, V1, timing, drives=drives)


def test_cli_drives(cli, catalog_dir):
    path = drives_file(catalog_dir)
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 50,
                         "--drives", path, "--json")
    assert code == 0, err
    obj = json.loads(out)
    d4 = obj["drives"][Z4]
    assert d4["drive"] == "SYN-M10+SYN-GH10-04" and d4["min_envelope_margin"] >= -1e-6
    k4 = obj["joints"].index(Z4)
    tau = np.array(obj["tau"])[:, k4]
    assert np.all(np.abs(tau) <= np.array(d4["envelope_Nm"]) * (1 + 1e-6))
    # a Maxon motor on a Faulhaber gearhead (packaged catalog): not a pair its compatibility table lists
    (catalog_dir / "mixed.toml").write_text('z4 = { motor = "MM_397172", gearhead = "FH_38A_R240:1" }\n')
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--drives", catalog_dir / "mixed.toml")
    assert code == 2 and out == "" and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "z4: motor MM_397172 does not mount on gearhead FH_38A_R240:1" in err
    assert "`exo-opt catalog drives --motor MM_397172`" in err
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--drives", catalog_dir / "none.toml")
    assert code == 2 and "does not exist" in err and out == ""
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--no-exo", "--drives", path)
    assert code == 2 and "not --no-exo" in err


def test_optimal_motion_under_drives_keeps_their_envelopes(catalog_dir):
    drives = load_drives_file(drives_file(catalog_dir), DESIGN)
    res = timed_torques(DESIGN, V1, Timing("optimal"), samples=401, drives=drives)
    ts = res.series
    tau = fresh_torques(drives, ts)
    for joint, d in drives.items():
        k = DESIGN.plant().joint_index(joint)
        assert np.all(np.abs(tau[:, k]) <= envelope_of(d, ts.v[:, k]) * (1 + 1e-6) + 1e-9)
    assert res.motion.peaks.torque_margin.min() >= -1e-6


def test_size_json_is_a_drives_file(cli, tmp_path):
    # the drives `size` chose, saved as JSON, time a motion under their envelopes (issue 11's loop by hand);
    # the packaged catalog: every drive of the sizing has the data its envelope needs
    code, out, err = cli("size", "glowinski9", "--motions", "variant1", "--json")
    assert code == 0, err
    sized = json.loads(out)
    path = tmp_path / "drives.json"
    path.write_text(out)
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--timing", "toppra", "--max-acc", 50,
                         "--drives", path, "--json")
    assert code == 0, err
    obj = json.loads(out)
    for joint, row in sized["joints"].items():
        d = obj["drives"][joint]
        assert d["drive"] == f"{row['motor']}+{row['gearhead']}"
        k = obj["joints"].index(joint)
        assert np.all(np.abs(np.array(obj["tau"])[:, k]) <= np.array(d["envelope_Nm"]) * (1 + 1e-6))
    bad = tmp_path / "bad.json"
    bad.write_text('{"joints": {"z4_shoulder_flexion": {"motor": "MM_397172"}}}')
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--drives", bad)
    assert code == 2 and "joints.z4_shoulder_flexion has no motor and gearhead" in err and out == ""


def test_envelope_rows_are_the_row_by_row_tangents_bit_for_bit():
    # TorqueEnvelopeConstraint builds every torque-limited joint's and every driven joint's rows in array blocks; they
    # must be the module docstring's rows joint by joint (+τ_j, -τ_j per limit; peak +, peak -, tangent +, tangent -
    # per drive), the same floats in the same order (toppra's LP solves depend on the order), on random
    # coefficients, limits, scales, tangent points and drive sets
    from exo_opt.motion.envelope import DriveEnvelope
    from exo_opt.motion.toppra_constraints import TorqueEnvelopeConstraint

    rng = np.random.default_rng(7)
    for trial in range(30):
        n, m = int(rng.integers(1, 8)), int(rng.integers(3, 40))
        a, b, c, ps = (rng.normal(size=(m, n)) * 10 for _ in range(4))
        torque = np.where(rng.random(n) < 0.5, rng.uniform(1, 50, n), np.inf)
        drives = [None if rng.random() < 0.3 else JointDrive(f"d{j}", *rng.uniform(1, 60, 2), *rng.uniform(2, 30, 2),
                                                                1e-6, 100.0, 0.3) for j in range(n)]
        col = lambda attr: np.array([np.inf if d is None else getattr(d, attr) for d in drives])  # noqa: E731
        env = None if trial % 5 == 0 else DriveEnvelope(tuple(f"j{j}" for j in range(n)), tuple(drives),
                                                        col("peak_torque"), col("stall_torque"), col("no_load_speed"),
                                                        col("speed_limit"))
        scale = rng.uniform(0.8, 1.0, n)
        tangent = rng.uniform(0.0, 3.0, m)
        tc = TorqueEnvelopeConstraint(None, torque, env, tangent, scale)
        tc.path_coefficients = lambda path, grid: (a, b, c, ps)
        grid = np.linspace(0.0, 1.0, m)
        got = tc.compute_constraint_params(object(), grid)
        ra, rb, rc = [], [], []

        def pair(j, slope, value):
            for sgn in (1.0, -1.0):
                ra.append(sgn * a[:, j]), rb.append(sgn * b[:, j] + slope), rc.append(sgn * c[:, j] - value)

        for j in np.flatnonzero(np.isfinite(torque)):
            pair(j, 0.0, torque[j] * scale[j])
        if env is not None:
            xh = np.maximum(tangent, 1e-12)
            for j in np.flatnonzero(env.driven):
                T_pk, T_st = env.peak_torque[j] * scale[j], env.stall_torque[j] * scale[j]
                k = np.abs(ps[:, j]) / env.no_load_speed[j]
                pair(j, 0.0, T_pk)
                pair(j, T_st * k / (2.0 * np.sqrt(xh)), T_st * (1.0 - 0.5 * k * np.sqrt(xh)))
        if not ra:
            ra, rb, rc = [np.zeros(m)], [np.zeros(m)], [-np.ones(m)]
        from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

        A, B, C = (np.column_stack(r) for r in (ra, rb, rc))
        want = canlinear_colloc_to_interpolate(A, B, C, np.eye(A.shape[1]), np.zeros(A.shape[1]), None, None, grid,
                                               identical=True)
        assert len(got) == len(want)
        for x, y in zip(got, want):
            if y is None:
                assert x is None
            else:
                assert np.asarray(x).tobytes() == np.asarray(y).tobytes() and np.shape(x) == np.shape(y)
