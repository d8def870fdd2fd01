"""The fast paths of the studies give the numbers of their slower references (issue 14, item 5).

Each fast path is checked against an independent slower one: batched lan chain terms against one design
at a time, the batched SLSQP Jacobian against scipy's own per-column differences (and a whole polish run
against SLSQP left to difference by itself), the component 5R math against the stacked axes, the CRAMER
closed-form segment distance against scipy's bounded least squares, the batched SEA frequency response
against a per-frequency solve, the C++ clamp against the Python motor limit in simulation, and the
parallel study runner's schedule (parts, writes, registry order, errors). Exact equality where the
arithmetic is the same operation for operation; stated tolerances where it is not.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.devices.lan import mechanism as lan
from exo_opt.devices.lan import synthesis as syn
from exo_opt.errors import ExoOptError
from exo_opt.linkages import spherical as sp

SMALL = syn.SynthSettings(n_p=6, n_y=5, starts=0)  # a coarse grid keeps SLSQP runs to a fraction of a second


def _designs(chain: str, k: int, seed: int) -> np.ndarray:
    """k parameter vectors around Table 2, some far out (non-assembling: NaN entries), some clipped to the bounds."""
    names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
    rng = np.random.default_rng(seed)
    x0 = syn.vector_of(lan.table2_design(), names)
    X = x0 + rng.normal(0, 1, (k, len(names))) * np.where(np.arange(k) % 2, 1.0, 15.0)[:, None]
    lo = np.array([syn.BOUNDS[n][0] for n in names])
    hi = np.array([syn.BOUNDS[n][1] for n in names])
    X[::3] = np.clip(X[::3], lo, hi)
    return X


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.tobytes() == b.tobytes()  # bit for bit, NaNs and signed zeros included


@pytest.mark.parametrize("chain", ["pitch", "yaw"])
def test_batched_chain_terms_equal_one_design_at_a_time(chain):
    names, dims = (syn.PITCH_VARS, 1) if chain == "pitch" else (syn.YAW_VARS, 2)
    terms = syn.pitch_terms if chain == "pitch" else syn.yaw_terms
    X = _designs(chain, 24, seed=1)
    base = lan.table2_design()
    with np.errstate(all="ignore"):
        batch = terms(syn.with_vectors(base, names, X, dims), syn.SynthSettings())
        for i, x in enumerate(X):
            single = terms(syn.with_vector(base, names, x), syn.SynthSettings())
            assert all(_same(s, b[i]) for s, b in zip(single, batch)), f"design {i}"
    assert any(np.isnan(b).any() for b in batch)  # the sample includes designs that do not assemble


def _polish_constraints(chain: str):
    """The SLSQP constraint function of `_polish` for one chain and its row-batched twin (small grid)."""
    names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
    dims, n = (1, len(names)) if chain == "pitch" else (2, len(names))
    base = lan.table2_design()
    lo = np.array([syn.BOUNDS[k][0] for k in names], float)
    hi = np.array([syn.BOUNDS[k][1] for k in names], float)
    terms = syn.pitch_terms if chain == "pitch" else syn.yaw_terms

    def rows(Z):
        with np.errstate(all="ignore"):
            out = terms(syn.with_vectors(base, names, np.clip(Z[:, :n], lo, hi), dims), SMALL)
        tq, cons = out[0], out[1]
        return np.concatenate([syn._clean(tq - Z[:, n:n + 1]) / 10.0, syn._clean(cons)], axis=1)

    def fun(z):
        return rows(np.asarray(z, float)[None])[0]

    bounds = list(zip(lo, hi)) + [(0.0, 1e3)]
    return fun, rows, bounds, syn.vector_of(base, names)


@pytest.mark.parametrize("chain", ["pitch", "yaw"])
def test_batched_slsqp_jacobian_is_scipys_forward_difference(chain):
    """numerics.slsqp_jacobian == the approx_derivative call SLSQP makes without a jac, bit for bit,
    including at and beyond the bounds (flipped steps, clipping)."""
    from scipy.optimize._numdiff import approx_derivative

    from exo_opt.numerics import slsqp_jacobian

    fun, rows, bounds, x0 = _polish_constraints(chain)
    jac = slsqp_jacobian(fun, rows, bounds)
    lb, ub = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])
    rng = np.random.default_rng(2)
    points = [np.append(x0, 1.0), np.append(np.clip(x0 + 5, lb[:-1], ub[:-1]), 3.0), ub.copy(), lb.copy()]
    points += [np.clip(np.append(x0 + rng.normal(0, 2, len(x0)), 2.0), lb, ub) for _ in range(3)]
    eps = math.sqrt(np.finfo(float).eps)
    for z in points:
        with np.errstate(all="ignore"):
            ref = approx_derivative(fun, z, method="2-point", abs_step=eps, bounds=(lb, ub))
            assert _same(jac(z), ref)
    # and it is a derivative: the torque rows against central differences at an interior point
    z = points[0]
    h = 1e-4
    with np.errstate(all="ignore"):
        J = jac(z)
        for j in range(len(x0)):
            dz = np.zeros_like(z)
            dz[j] = h
            fd = (fun(z + dz) - fun(z - dz)) / (2 * h)
            finite = np.isfinite(fd) & np.isfinite(J[:, j])
            assert np.allclose(J[finite, j], fd[finite], rtol=1e-3, atol=1e-3 * max(1.0, np.abs(fd[finite]).max()))


def test_polish_with_the_batched_jacobian_ends_where_slsqp_alone_ends(monkeypatch):
    """A whole SLSQP polish (pitch chain, coarse grid): SLSQP differencing by itself and with the batched
    Jacobian visit the same iterates and end at the same point, bit for bit."""
    import exo_opt.numerics as numerics

    base = lan.table2_design()
    names = syn.PITCH_VARS
    lo = np.array([syn.BOUNDS[k][0] for k in names], float)
    hi = np.array([syn.BOUNDS[k][1] for k in names], float)
    x0 = syn.vector_of(base, names)
    monkeypatch.setattr(syn, "GRADIENTS", "fd")  # the forward-difference path (the default is the exact Jacobian)
    fast, _ = syn._polish(base, "pitch", names, x0, SMALL, lo, hi)
    monkeypatch.setattr(numerics, "slsqp_jacobian", lambda fun, rows, bounds: None)  # no jac: SLSQP's own loop
    slow, _ = syn._polish(base, "pitch", names, x0, SMALL, lo, hi)
    assert _same(fast, slow)
    assert not _same(fast, x0)  # the polish moved


def test_table2_local_reuses_the_synthesis_runs_only_for_the_same_settings():
    res = syn.SynthResult(SMALL, lan.table2_design(), None, None,
                          [("pitch", syn.ChainResult(("a",), (1.0,), 2.0, True, "table2")),
                           ("yaw", syn.ChainResult(("b",), (3.0,), 4.0, True, "table2"))])
    reused = syn.table2_local(SMALL, res)
    assert reused["pitch"].objective_nm == 2.0 and reused["yaw"].objective_nm == 4.0
    fresh = syn.table2_local(replace(SMALL, stroke_m=0.07), res)  # other settings: computed, not reused
    assert fresh["pitch"].start == "table2" and fresh["pitch"].objective_nm != 2.0


# ------------------------------------------------------------------------------------ spherical 5R


angles = st.floats(-3.5, 3.5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(tp=angles, ty=angles, t2=angles, a24=st.floats(0.3, 1.5), a35=st.floats(0.3, 1.5), psi=st.floats(0.0, 0.8))
def test_component_5r_math_equals_the_stacked_axes(tp, ty, t2, a24, a35, psi):
    """joint_angles, closure_gradient and arc_u2_u5 on (x, y, z) tuples equal the formulas on the stacked axes
    (u*_axis, np.cross, np.sum) bit for bit."""
    m = sp.Spherical5R(a24, a35, 1.48, psi)
    u3, u4, u5 = sp.u3_axis(tp), sp.u4_axis(m, t2), sp.u5_axis(m, tp, ty)
    th4, th5 = sp.joint_angles(m, tp, ty, t2)
    assert _same(th4, sp._signed_angle(u4, np.broadcast_to(sp.U2, u4.shape), u5))
    assert _same(th5, sp._signed_angle(u5, u4, u3))
    assert _same(sp.arc_u2_u5(m, tp, ty), np.arccos(np.clip(np.sum(u5 * sp.U2, -1), -1.0, 1.0)))
    d_p, d_y, d_2 = sp.closure_gradient(m, tp, ty, t2)
    ez = np.array([0.0, 0.0, 1.0])
    assert _same(d_p, np.sum(u4 * np.cross(ez, u5), -1))
    assert _same(d_2, np.sum(u5 * np.stack([0.0 * t2, math.sin(a24) * np.sin(t2), math.sin(a24) * np.cos(t2)], -1), -1))
    # and the closure holds on the inverse solution wherever it exists
    t2s = sp.theta2_of_outputs(m, tp, ty, lan.INVERSE_BRANCH)
    if np.isfinite(t2s):
        assert abs(sp.closure(m, tp, ty, t2s)) < 1e-12


# ------------------------------------------------------------------------------------ CRAMER


def _lsq_distance(p0, d1, q0, d2) -> float:
    from scipy.optimize import lsq_linear

    res = lsq_linear(np.column_stack([d1, -d2]), q0 - p0, bounds=(0.0, 1.0), tol=1e-14)
    return float(np.linalg.norm(p0 + res.x[0] * d1 - q0 - res.x[1] * d2))


def test_segment_distance_closed_form_against_bounded_least_squares():
    """The closed form is the minimum over the unit square: the distance of two points of the segments (so never
    below the true minimum), never above scipy's lsq_linear (to round-off) nor any point of a 201 x 201 grid of
    (s, t). lsq_linear stops short by up to ~1e-7 m on touching pairs (distance 0), so that is the agreement."""
    from exo_opt.devices.cramer.kinematics import segment_distance

    rng = np.random.default_rng(4)
    P = rng.normal(0, 0.2, (300, 4, 3))
    P[::7, 3] = P[::7, 1] * 0.7  # parallel pairs
    P[::11, 2] = P[::11, 0] + 0.5 * P[::11, 1]  # pairs that touch
    d = segment_distance(P[:, 0], P[:, 1], P[:, 2], P[:, 3])
    s = np.linspace(0, 1, 201)
    for (p0, d1, q0, d2), di in zip(P, d):
        ref = _lsq_distance(p0, d1, q0, d2)
        assert di <= ref + 1e-12 and ref - di <= 2e-7
        grid = p0 + s[:, None, None] * d1 - q0 - s[None, :, None] * d2
        assert di <= np.linalg.norm(grid, axis=-1).min() + 1e-12
    with pytest.raises(ExoOptError, match="zero length"):
        segment_distance(np.zeros(3), np.zeros(3), np.ones(3), np.ones(3))


def test_cramer_clearances_batched_equal_one_pose_at_a_time():
    from exo_opt.devices.cramer import kinematics as k
    from exo_opt.devices.cramer.model import CramerGeometry

    rng = np.random.default_rng(5)
    th = np.radians(rng.uniform([-130, -40, -150], [130, 40, 150], size=(300, 3)))
    # the default gimbals sit too far back for a rod to point proximally; these ones do not
    near = CramerGeometry(A=(-0.02, 0.0, 0.12), C=(-0.02, 0.0, -0.12))
    for geom in (k.DEFAULT_GEOMETRY, near):
        margins, back = k.clearance_arrays(th, geom, chunk=64)
        many = k.violations_many(th, geom)
        assert any(many) and not all(many)
        for i, x in enumerate(th):
            assert many[i] == k.violations(x, geom)
            if not back[i]:
                one = k.clearances(x, geom)
                assert list(one) == list(k.MARGIN_KEYS)
                assert all(one[key] == margins[key][i] for key in one)
            else:
                assert many[i] == ["rod_points_back"]
                with pytest.raises(ExoOptError, match="unreachable"):
                    k.clearances(x, geom)
    assert back.any() and not back.all()  # both kinds of pose with the near gimbals
    with pytest.raises(ExoOptError, match="finite"):
        k.clearance_arrays([[0.0, np.nan, 0.0]])


# ------------------------------------------------------------------------------------ lan SEA loop


def test_batched_frequency_response_equals_a_solve_per_frequency():
    from exo_opt.devices.lan import sea

    ax = sea.SeaAxis("pitch", 25.0)
    cl = sea.closed_loop(ax, sea.TABLE4["pitch"])
    f = np.geomspace(0.01, 20.0, 37)
    R = cl.response(f)
    n = cl.A.shape[0]
    for i, fi in enumerate(f):
        w = 2 * math.pi * fi
        z = np.exp(1j * w * cl.period_s)
        u = np.array([1.0, 1j * w, 0.0])
        x = np.linalg.solve(z * np.eye(n) - cl.A, cl.B @ u)
        assert _same(R[i], cl.C @ x + cl.D @ u)
    amp = 0.01
    assert list(sea.tracked_many(ax, cl, amp, f)) == [sea.tracked(ax, cl, amp, fi) for fi in f]
    assert list(sea.tracked_many(ax, cl, amp, f, None)) == [sea.within_limits(ax, cl, amp, fi) for fi in f]


def test_cached_controller_matrices_equal_a_fresh_linearization():
    from pydrake.systems.primitives import Linearize

    from exo_opt.devices.lan import sea

    g = sea.TABLE4["yaw"]
    law = sea.controller_law(g)
    ctx = law.CreateDefaultContext()
    law.get_input_port().FixValue(ctx, np.zeros(4))
    fresh = Linearize(law, ctx, equilibrium_check_tolerance=1e-9)
    cached = sea.controller_matrices(g)
    assert all(_same(a, b) for a, b in zip(cached, (fresh.A(), fresh.B(), fresh.C(), fresh.D())))
    cached[0][0, 0] = 123.0  # a copy: the cache is not touched
    assert _same(sea.controller_matrices(g)[0], fresh.A())


def test_cxx_clamp_simulates_like_the_python_motor_limit(monkeypatch):
    """Fig. 18-style run with a saturating command: Drake's Saturation and the Python MotorLimit give the
    same trajectories bit for bit (the integrator sees the same numbers)."""
    from exo_opt.devices.lan import sea

    ax = sea.SeaAxis("pitch", 30.0, force_max_N=20.0)
    run = lambda: sea.simulate(ax, sea.TABLE4["pitch"], sea.Sinusoid(0.03, 1.5), 0.8)  # noqa: E731
    fast = run()
    assert fast.saturated.any() and not fast.saturated.all()
    monkeypatch.setattr(sea, "_cxx_motor_limit", lambda axis: False)
    slow = run()
    for name in ("t", "D_ref", "D_a", "D_m", "spring_force", "F_cmd", "F_motor", "F_arm"):
        assert _same(getattr(fast, name), getattr(slow, name)), name


# ------------------------------------------------------------------------------------ the runner


def fake_task(kind, name, out_dir, arg):
    """A stand-in for runner._task in the workers: parts return their name, writes list the parts they got."""
    import time

    time.sleep(0.05 if name != "slow" else 0.4)
    if name == "broken":
        return None, 0.0, 0.0, "this study refuses"
    if kind == "part":
        return f"{name}.{arg}", 0.0, 0.01, None
    got = "+".join(sorted(arg)) if kind == "write" else "whole"
    return f"{out_dir}/{name}-{got}", 0.0, 0.02, None


def test_runner_schedules_parts_then_write_and_yields_in_registry_order(tmp_path):
    from exo_opt.studies import runner

    plan = {"slow": runner._Study("slow", ()), "parted": runner._Study("parted", ("a_part", "b_part")),
            "plain": runner._Study("plain", ())}
    out = list(runner._parallel(["slow", "parted", "plain"], tmp_path, 2, task=fake_task, plan=plan))
    assert [r.name for r in out] == ["slow", "parted", "plain"]  # registry order although "slow" ends last
    assert out[1].path.name == "parted-a_part+b_part"  # one write after both parts
    assert plan["parted"].results == {"a_part": "parted.a_part", "b_part": "parted.b_part"}
    assert out[2].path.name == "plain-whole"
    assert out[1].cpu_seconds == pytest.approx(0.04)
    assert [t[0] for t in out[1].tasks][-1] == "parted:write" and len(out[1].tasks) == 3
    plan = {"plain": runner._Study("plain", ()), "broken": runner._Study("broken", ())}
    with pytest.raises(ExoOptError, match="study broken: this study refuses"):
        list(runner._parallel(["plain", "broken"], tmp_path, 2, task=fake_task, plan=plan))


def test_runner_workers_get_the_worker_environment():
    """A fresh process's pool: its workers start with WORKER_ENV (OpenBLAS idle threads sleep soon), the caller's
    own environment untouched."""
    import subprocess
    import sys

    code = ("import os; from concurrent.futures import ProcessPoolExecutor; from exo_opt.studies import runner\n"
            "with ProcessPoolExecutor(1, mp_context=runner._context()) as pool:\n"
            "    print(pool.submit(os.getenv, 'OPENBLAS_THREAD_TIMEOUT').result(), os.getenv('OPENBLAS_THREAD_TIMEOUT'))")
    env = {k: v for k, v in __import__("os").environ.items() if k != "OPENBLAS_THREAD_TIMEOUT"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    from exo_opt.studies import runner

    assert out.stdout.split() == [runner.WORKER_ENV["OPENBLAS_THREAD_TIMEOUT"], "None"], out.stderr


def test_runner_order_and_parts_of_the_registered_studies():
    from exo_opt.studies import runner, studies

    assert runner.study_parts("lan") == ("synthesis_part", "own_stroke_part", "dynamics_part")
    assert runner.study_parts("cramer") == ()
    assert set(runner.EXPECTED_SECONDS) >= {"ntu4", "bones", "cramer"}
    def answer():
        return 42

    assert runner.part({"answer": 7}, answer) == 7 and runner.part(None, answer) == 42 and runner.part({}, answer) == 42
    assert all(n in studies() for n in ("glowinski9", "lan", "cramer"))


def test_study_names_are_device_names_and_old_names_still_work(cli, tmp_path):
    # issue 23 item 7: a device's own study is named after the device (its report folder too); the former names
    # (Device.study_aliases) still run, saying the new name on stderr, and name only registered studies
    from exo_opt.devices import devices, study_aliases
    from exo_opt.studies import current_name, studies

    for d in devices().values():
        if d.studies:
            assert d.name in d.studies, d.name
    assert study_aliases() == {"glowinski": "glowinski9", "ntu": "ntu4"}
    assert set(study_aliases().values()) <= set(studies()) and not set(study_aliases()) & set(studies())
    code, _, err = cli("study", "ntu,nosuch", "--out", tmp_path)
    assert code == 2 and "'ntu' is now called 'ntu4'" in err and "unknown study 'nosuch'" in err
    assert current_name("cramer") == "cramer" and current_name("nosuch") == "nosuch"


def test_study_cli_names_and_jobs(cli, tmp_path):
    code, _, err = cli("study", "cramer,nosuch", "--out", tmp_path)
    assert code == 2 and "unknown study 'nosuch'" in err
    code, _, err = cli("study", "cramer", "--jobs", "0", "--out", tmp_path)
    assert code == 2 and "argument --jobs: '0' is out of range" in err


def pid_task(kind, name, out_dir, arg):
    """A stand-in for runner._task that answers with the process it ran in, that process's parent and whether it
    has this module's FORK_MARK set (only a copy of the test's process has)."""
    import os

    return f"{out_dir}/{name}-{int(FORK_MARK)}-{os.getpid()}-{os.getppid()}", 0.0, 0.01, None


FORK_MARK = False  # set True by the test in its own process


def test_an_aside_study_runs_in_a_process_of_its_own_while_the_server_preloads(tmp_path, monkeypatch):
    """With more studies than workers (the fork server preloads) the first ASIDE study (never one with parts) runs
    in a process this one started (its parent: this process), the others in the pool's workers (children of
    the fork server); the runs come back in registry order; with the preload off (as many studies as workers)
    every study runs in the pool; an error of the aside study stops the run with its message."""
    import os

    from exo_opt.studies import runner

    monkeypatch.setattr(runner, "ASIDE", ("parted", "small", "other"))
    monkeypatch.setattr(sys.modules[__name__], "FORK_MARK", True)

    def plan(*names):
        return {n: runner._Study(n, ("p",) if n == "parted" else ()) for n in names}

    def where(run):  # (pid, parent pid, forked from this process) of the task that wrote it
        mark, pid, ppid = (int(x) for x in run.path.name.rsplit("-", 3)[1:])
        return pid, ppid, bool(mark)

    out = list(runner._parallel(["a", "small", "parted"], tmp_path, 2, task=pid_task, plan=plan("a", "small", "parted")))
    assert [r.name for r in out] == ["a", "small", "parted"]
    assert where(out[1])[1] == os.getpid() and where(out[1])[0] != os.getpid() and where(out[1])[2]  # forked
    assert where(out[0])[1] != os.getpid()  # a pool worker: the fork server's child
    out = list(runner._parallel(["a", "small"], tmp_path, 2, task=pid_task, plan=plan("a", "small")))
    assert all(where(r)[1] != os.getpid() for r in out)
    out = list(runner._parallel(["a", "b", "other"], tmp_path, 2, task=pid_task, plan=plan("a", "b", "other")))
    assert where(out[2])[1] == os.getpid() and all(where(r)[1] != os.getpid() for r in out[:2])
    import threading  # with another thread alive the aside process is spawned, not forked: the same answers

    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    try:
        out = list(runner._parallel(["a", "small", "b"], tmp_path, 2, task=pid_task, plan=plan("a", "small", "b")))
    finally:
        stop.set()
    assert where(out[1])[1] == os.getpid() and not where(out[1])[2]  # spawned
    assert all(where(r)[1] != os.getpid() for r in (out[0], out[2]))
    monkeypatch.setattr(runner, "ASIDE", ("broken",))
    with pytest.raises(ExoOptError, match="study broken: this study refuses"):
        list(runner._parallel(["plain", "broken", "x"], tmp_path, 2, task=fake_task, plan=plan("plain", "broken", "x")))
