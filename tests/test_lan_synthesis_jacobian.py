"""The lan synthesis' closed-form Jacobian (exo_opt/devices/lan/synthesis_jacobian.py, issue 24 item 4) against
central finite differences of the terms SLSQP sees (synthesis.pitch_terms / yaw_terms), and the solver with it."""

import numpy as np
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from exo_opt.devices.lan import mechanism as lan
from exo_opt.devices.lan import synthesis as syn
from exo_opt.devices.lan import synthesis_jacobian as sj

SET = syn.SynthSettings(starts=0)
BASE = lan.table2_design()
# feasible anchors: Table 2's pitch chain, the study's optimum (printed in reports/lan/README.md) and the
# local optimum from Table 2 at 63 mm; Table 2's own yaw needs 65.39 mm (infeasible at 63), so yaw uses the others
OPT_P = (42.89, 100.0, 42.17, 300.0, 69.63, 69.42)
OPT_Y = (32.88, 61.30, 30.37, 50.78, 88.97, 42.32, 90.0, 12.49)


def _values(chain, x):
    d = syn.with_vector(BASE, syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS, x)
    with np.errstate(all="ignore"):
        if chain == "pitch":
            return np.concatenate(syn.pitch_terms(d, SET))
        return np.concatenate(syn.yaw_terms(d, SET))


def _analytic(chain, x):
    names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
    d = syn.with_vector(BASE, names, x)
    t = sj.tangents(names, syn._FIELD, syn._scale)
    with np.errstate(all="ignore"):
        return np.concatenate(sj.pitch_jacobian(d, SET, t) if chain == "pitch" else sj.yaw_jacobian(d, SET, t))


def _central(chain, x, rel=1e-5):
    """Richardson-extrapolated central differences (error O(h^4)); steps rel * max(1, |x_j|) (mm / deg)."""
    x = np.asarray(x, float)
    J = np.zeros((len(_values(chain, x)), len(x)))
    for j in range(len(x)):
        h = rel * max(1.0, abs(x[j]))
        e = np.zeros(len(x))
        e[j] = 1.0
        d1 = (_values(chain, x + h * e) - _values(chain, x - h * e)) / (2 * h)
        d2 = (_values(chain, x + 0.5 * h * e) - _values(chain, x - 0.5 * h * e)) / h
        J[:, j] = (4 * d2 - d1) / 3
    return J


def _row_errors(Ja, Jf):
    scale = np.max(np.abs(Jf), axis=1, keepdims=True)
    return np.abs(Ja - Jf) / np.where(scale > 0, scale, 1.0)


def _check(chain, x, tol=1e-6):
    """Every row's largest deviation within tol of the row's largest entry (a row's own scale: rows mix N·m,
    deg / 10 and m). A row that misses at the default step is differenced again with steps 10x and 100x shorter
    (Richardson each time): a grid term's minimum can switch samples (a kink) within 1e-5 x 70 deg of a random
    design (seen: alpha78 at 70.15 deg, row 15, the difference 27.9 at rel 1e-5 against 49.10 analytic and 49.10 at
    rel 1e-6 and 1e-7), where the derivative at x is still the one-sided limit both sides agree on; a wrong
    derivative misses at every step."""
    Ja, Jf = _analytic(chain, x), _central(chain, x)
    assert Ja.shape == Jf.shape and np.all(np.isfinite(Ja)) and np.all(np.isfinite(Jf)), chain
    err = _row_errors(Ja, Jf).max(axis=1)
    for rel in (1e-6, 1e-7):
        bad = err > tol
        if not bad.any():
            break
        finer = _central(chain, x, rel)
        err = np.where(bad, np.minimum(err, _row_errors(Ja, finer).max(axis=1)), err)
    assert err.max() <= tol, (chain, err.max(), int(err.argmax()))
    return Ja


def _feasible(chain, x, stroke=True) -> bool:
    """Inside the bounds and every grid constraint held (chain_objective's feasibility); stroke=False: all but
    the yaw stroke (the yaw optimum uses all 63 mm, so most designs near it need a little more)."""
    names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
    lo = np.array([syn.BOUNDS[k][0] for k in names])
    hi = np.array([syn.BOUNDS[k][1] for k in names])
    if np.any(x < lo) or np.any(x > hi):
        return False
    with np.errstate(all="ignore"):
        _, ok, _ = syn.chain_objective(syn.with_vector(BASE, names, x), chain,
                                       SET if stroke else syn.SynthSettings(starts=0, stroke_m=0.5))
    return ok


offsets = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=8, max_size=8)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(offsets, st.sampled_from(["table2", "optimum"]), st.floats(0.05, 3.0))
def test_pitch_jacobian_equals_central_differences_at_feasible_points(off, anchor, size):
    """Random feasible pitch designs near Table 2 and the optimum (offsets up to 3 mm / deg): every row, the
    torques, stroke, Types 4/5, slider-crank margins and |r4|, to 1e-6 of the row's scale."""
    x0 = syn.vector_of(BASE, syn.PITCH_VARS) if anchor == "table2" else np.array(OPT_P)
    x = x0 + size * np.array(off[:6])
    assume(_feasible("pitch", x))
    assume(abs(x[5] - x[4]) > 0.01)  # |alpha89 - alpha78| (Type 5's angle) has a kink at equal spans
    _check("pitch", x)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(offsets, st.floats(0.05, 3.0))
def test_yaw_jacobian_equals_central_differences_at_feasible_points(off, size):
    """Random yaw designs near the optimum that keep every grid constraint but the stroke (they may need up to a
    few mm more than 63): torques, theta5 margins, the Type 2 reach, slider-crank margins, |r4| and the slider
    positions D_y, to 1e-6 of each row's scale."""
    x = np.array(OPT_Y) + size * np.array(off)
    assume(_feasible("yaw", x, stroke=False))
    assume(abs(syn.with_vector(BASE, syn.YAW_VARS, x).yaw_slider_crank().r4) > 1e-5)  # |r4| has a kink at 0 (-7.5 mm at the optimum)
    _check("yaw", x)


def test_jacobian_at_the_anchors_and_held_fields():
    """At Table 2 (both chains; its yaw assembles though it needs more stroke) and the optimum; a tangent map
    without some fields holds them fixed (their columns are simply absent)."""
    for chain, x in (("pitch", syn.vector_of(BASE, syn.PITCH_VARS)), ("pitch", np.array(OPT_P)),
                     ("yaw", syn.vector_of(BASE, syn.YAW_VARS)), ("yaw", np.array(OPT_Y))):
        _check(chain, x)
    names = syn.YAW_VARS
    d = syn.with_vector(BASE, names, OPT_Y)
    full = np.concatenate(sj.yaw_jacobian(d, SET, sj.tangents(names, syn._FIELD, syn._scale)))
    part = np.concatenate(sj.yaw_jacobian(d, SET, sj.tangents(names[4:], syn._FIELD, syn._scale)))
    assert np.array_equal(part, full[:, 4:])


def test_slsqp_rows_jacobian_matches_the_forward_difference_one():
    """_analytic_jacobian (the epigraph rows SLSQP sees, t and the D_y span variables included) against the
    forward-difference Jacobian SLSQP used before (numerics.slsqp_jacobian): equal to the forward difference's
    own error (sqrt(eps) steps: ~1e-7 of a row's scale, 1e-5 allowed) at both anchors of each chain."""
    from exo_opt.numerics import slsqp_jacobian

    for chain, x in (("pitch", np.array(OPT_P)), ("yaw", np.array(OPT_Y))):
        names = syn.PITCH_VARS if chain == "pitch" else syn.YAW_VARS
        lo = np.array([syn.BOUNDS[k][0] for k in names], float)
        hi = np.array([syn.BOUNDS[k][1] for k in names], float)
        posed = syn._posed(SET)
        d = syn.with_vector(BASE, names, x)
        with np.errstate(all="ignore"):
            terms = syn.pitch_terms(d, posed) if chain == "pitch" else syn.yaw_terms(d, posed)
        tq = terms[0]
        z = [*x, float(np.min(tq)) - 0.5]
        bounds = list(zip(lo, hi)) + [(0.0, 1e3)]
        if chain == "yaw":
            z += [float(np.min(terms[2])) - 1e-3, float(np.max(terms[2])) + 1e-3]
            bounds += [(-0.2, 0.2), (-0.2, 0.2)]
        z = np.array(z)
        rows = syn._epigraph(BASE, chain, names, posed, lo, hi)[2]
        Ja = syn._analytic_jacobian(BASE, chain, names, posed, lo, hi)(z)
        Jf = slsqp_jacobian(lambda v: rows(v[None])[0], rows, bounds)(z)
        scale = np.max(np.abs(Jf), axis=1, keepdims=True)
        assert Ja.shape == Jf.shape
        assert np.max(np.abs(Ja - Jf) / np.where(scale > 0, scale, 1.0)) <= 1e-5, chain


def test_exact_and_forward_difference_gradients_reach_the_same_local_optima():
    """The local runs from Table 2 (the ones the study prints: pitch 30.23, yaw 15.23 N·m at 63 mm) with the
    exact gradients and with SLSQP's forward differences: both feasible, the same ROM-min torque to 1e-6 relative
    (the report prints 0.01 N·m; the runs stop within SLSQP's ftol, and their last digits move with the BLAS
    thread count), the same design to 0.05 mm / deg (the yaw optimum is flat: the two paths end up to 0.012 deg
    apart with 2 BLAS threads, 4e-4 with 1; these dimensions are not printed)."""
    out = {}
    for mode in ("analytic", "fd"):
        old = syn.GRADIENTS
        try:
            syn.GRADIENTS = mode
            out[mode] = syn.table2_local(syn._posed(SET))
        finally:
            syn.GRADIENTS = old
    for chain in ("pitch", "yaw"):
        a, f = out["analytic"][chain], out["fd"][chain]
        assert a.feasible and f.feasible, chain
        assert np.max(np.abs(np.subtract(a.x, f.x))) <= 0.05, chain
        # SLSQP's objective is the grid minimum (grid_objective_nm): the same to 1e-6 relative. The reported one is the
        # dense check's (synthesis_verify.py), which the solver does not optimise: designs up to 0.05 mm / deg apart
        # give it to 1e-4 relative (measured 1.5e-5 in yaw; the report prints 0.01 N·m of 15)
        assert abs(a.grid_objective_nm - f.grid_objective_nm) <= 1e-6 * f.grid_objective_nm, chain
        assert abs(a.objective_nm - f.objective_nm) <= 1e-4 * f.objective_nm, chain
