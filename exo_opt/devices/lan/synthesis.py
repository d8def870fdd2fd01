"""Dimensional synthesis of the lan shoulder's slider-cranks and spherical mechanisms.

Seed: 004_0ab840ec528ecf37.txt, Sect. 3.1 / Table 2 ("optimized in order to maximize the output
torques tau_p and tau_y given the motor force and displacement [23]"; [23] is not available).

Objective. By virtual work the ROM-mean of the generalized output torque of a chain that uses the
whole stroke S is F S / (ROM span), whatever the dimensions (exactly so for pitch), so the mean
cannot rank designs. We maximise the torque the device can guarantee everywhere in the ROM:

    J = min_ROM Q_p(theta_p) + min_ROM tau_y(theta_p, theta_y)      (N·m, motor force F)

with Q_p = tau_p cos(theta_y) the pitch torque at theta_y = 0 (tau_p itself only adds the common
1/cos(theta_y) factor) and tau_y the yaw torque with F_y = F. The pitch chain (r1p, r2p, r3p,
alpha, alpha78, alpha89) and the yaw chain (r1y, r2y, r3y, beta, alpha24, alpha35, alpha45, psi)
separate, so each is optimised on its own. Each start (Table 2 plus Latin-hypercube points, scipy.stats.qmc's
algorithm, pre-screened for assembly) runs SLSQP in epigraph form (max t s.t. torque_i >= t and every
constraint >= 0 on the grid), restarted from its own end point until it stops moving or its line search fails
at an infeasible point (`_local`), with the exact gradients of the objective and of every constraint row
(synthesis_jacobian.py, closed form). Every run's end is then verified on its own output (`verified_objective`,
synthesis_verify.py): a dense ROM grid with the ends, a monotone slider map, the map's range as the stroke used and
every margin at every sample; the reported ROM-min torques are the dense minima, and a run that fails there is
infeasible with the reason (chain, constraint, value, angle) in ChainResult.violation.

Constraints (all >= 0 in `_constraints`):
- stroke: D_p(75) - D_p(-20) <= S and max - min of D_y over the ROM box <= S (D = 0 at neutral);
  torques keep the sign of Table 2's (D increasing with theta), so the maps are monotone;
- every ROM grid point assembles on the working modes of the device (assumptions 1-4 of
  exo_opt/devices/lan/mechanism.py);
- singularity margin: Types 1 and 3 (theta5 off 0/180 deg), Type 2 (arc u2-u5 short of
  alpha24 + alpha45) and both slider-cranks (dead centre and coupler normal to the slider) by at
  least `joint_margin_deg` (default 5 deg) on the ROM grid; Types 4/5 at least
  `pitch_margin_deg` (default 5 deg) outside the pitch ROM;
- bounds (body interference / compactness, `BOUNDS`): link lengths 20-100 mm (the motors sit
  side by side behind the shoulder; Table 2's are 36-67 mm), span angles 30-90 deg (Sect. 3.1:
  ideally 90 deg for range, larger spans collide with the body), psi 10-45 deg (a nonzero psi is
  needed to clear the arm), crank offsets alpha 180-300 deg, beta 0-120 deg, derived |r4| <= 150 mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from . import mechanism as lan
from ...errors import ExoOptError, InputError
from ...quantities import Quantity
from ...linkages import slider_crank as sc
from ...linkages import spherical as sp

PITCH_VARS = ("r1p_mm", "r2p_mm", "r3p_mm", "alpha_deg", "alpha78_deg", "alpha89_deg")
YAW_VARS = ("r1y_mm", "r2y_mm", "r3y_mm", "beta_deg", "alpha24_deg", "alpha35_deg", "alpha45_deg", "psi_deg")
BOUNDS = {
    "r1p_mm": (20, 100), "r2p_mm": (20, 100), "r3p_mm": (20, 100), "alpha_deg": (180, 300),
    "alpha78_deg": (30, 90), "alpha89_deg": (30, 90),
    "r1y_mm": (20, 100), "r2y_mm": (20, 100), "r3y_mm": (20, 100), "beta_deg": (0, 120),
    "alpha24_deg": (30, 90), "alpha35_deg": (30, 90), "alpha45_deg": (30, 90), "psi_deg": (10, 45),
}  # fmt: skip
R4_MAX_M = 0.150
MAX_STARTS = 500  # per chain: each start is a local SLSQP run (~0.1 s); more is a typo, not a study
MAX_SEED = 2**32 - 1  # numpy's seed range
STROKE_RANGE_M = (0.005, 0.5)  # a motor stroke (m) the synthesis takes (validation, hostile branch)
# The inputs of `exo-opt synth lan`, declared once: its options, the API keywords of exo_opt.synthesize("lan", ...)
# and the parameters of the sweep task `synth` (devices/lan/tasks.py) come from these.
QUANTITIES = (
    Quantity("motor_force_N", "float", "motor force limit (N; default 890 = Haydon size 23, Sect. 2.2)",
             default=lan.HAYDON_23.force_n, lo=0.0, hi=lan.MAX_MOTOR_FORCE_N, lo_open=True, unit="N",
             flag="--motor-force"),
    Quantity("stroke_mm", "float", "motor stroke (mm; default 63, assumption 6)", default=lan.HAYDON_23.stroke_m / lan.MM,
             lo=STROKE_RANGE_M[0] / lan.MM, hi=STROKE_RANGE_M[1] / lan.MM, unit="mm", flag="--stroke"),
    Quantity("starts", "int", "Latin-hypercube starts per chain besides Table 2 (default 12)", default=12, lo=0,
             hi=MAX_STARTS),
    Quantity("seed", "int", "random seed of the starts (default 0)", default=0, lo=0, hi=MAX_SEED),
)
_FIELD = {"r1p_mm": "r1p", "r2p_mm": "r2p", "r3p_mm": "r3p", "alpha_deg": "alpha", "alpha78_deg": "alpha78",
          "alpha89_deg": "alpha89", "r1y_mm": "r1y", "r2y_mm": "r2y", "r3y_mm": "r3y", "beta_deg": "beta",
          "alpha24_deg": "alpha24", "alpha35_deg": "alpha35", "alpha45_deg": "alpha45", "psi_deg": "psi"}  # fmt: skip


@dataclass(frozen=True)
class SynthSettings:
    force_n: float = lan.HAYDON_23.force_n
    stroke_m: float = lan.HAYDON_23.stroke_m
    joint_margin_deg: float = 5.0
    pitch_margin_deg: float = 5.0
    n_p: int = 16  # ROM grid (theta_p)
    n_y: int = 10  # ROM grid (theta_y)
    starts: int = 12
    seed: int = 0


def _scale(name: str) -> float:
    return lan.MM if name.endswith("_mm") else lan.DEG


def with_vector(base: lan.LanDesign, names, x) -> lan.LanDesign:
    """A design with the named parameters (mm / deg values) replaced."""
    return replace(base, **{_FIELD[n]: float(v) * _scale(n) for n, v in zip(names, x)})


def with_vectors(base: lan.LanDesign, names, X, grid_dims: int) -> lan.LanDesign:
    """A batch of designs: row i of X (k x len(names), mm / deg) replaces the named parameters.

    The fields become arrays of shape (k,) + (1,) * grid_dims, so that every function of the
    chains broadcasts them against a ROM grid of grid_dims axes (1 for pitch, 2 for yaw) and
    returns one row per design. Each value is computed exactly as `with_vector` computes it, and
    the chain functions are elementwise, so row i equals the single-design result bit for bit
    (tests/test_study_numbers.py checks it).
    """
    X = np.asarray(X, float)
    shape = (len(X),) + (1,) * grid_dims
    return replace(base, **{_FIELD[n]: (X[:, j] * _scale(n)).reshape(shape) for j, n in enumerate(names)})


def vector_of(design: lan.LanDesign, names) -> np.ndarray:
    return np.array([getattr(design, _FIELD[n]) / _scale(n) for n in names])


def _grid(settings: SynthSettings):
    return lan.rom_grid(settings.n_p, settings.n_y)


def _rows(batch: tuple, *parts) -> np.ndarray:
    """Concatenate constraint parts along the last axis: one vector (batch ()) or one row per design (batch (k,)).

    A part without the leading batch axis (a number) is the same for every design.
    """
    out = []
    for p in parts:
        p = np.asarray(p, float)
        if batch and p.shape[:1] != batch:
            p = np.broadcast_to(p, batch + p.shape)
        out.append(np.reshape(p, batch + (-1,)))
    return np.concatenate(out, axis=-1)


def pitch_terms(design: lan.LanDesign, settings: SynthSettings, tp=None):
    """(torques Q_p on the theta_p grid (N·m), constraint vector >= 0) of the pitch chain.

    `design` may be a batch (`with_vectors(..., grid_dims=1)`): then both come as one row per design.
    tp: the theta_p samples (rad; default settings.n_p over the pitch ROM); the stroke row uses its ends.
    """
    tp = np.radians(np.linspace(*lan.ROM_THETA_P_DEG, settings.n_p)) if tp is None else tp
    pc = design.pitch_slider_crank()
    ch = lan.pitch_chain(design, tp, pc)
    batch = np.shape(ch.s_p)[:-1]
    rate = sc.crank_rate(pc, ch.theta2p, ch.theta3p) * sp.rate_4r(design.four_r, ch.theta7)
    torque = settings.force_n / rate  # Q_p = F dD_p/dtheta_p
    dead, perp = sc.margins_deg(ch.theta2p, ch.theta3p)
    t4, t5 = (np.degrees(v) for v in sp.type45_theta_p(design.four_r))
    m = settings.joint_margin_deg
    cons = _rows(batch,
        settings.stroke_m - (ch.s_p[..., -1] - ch.s_p[..., 0]),
        (lan.ROM_THETA_P_DEG[0] - settings.pitch_margin_deg - t4) / 10, (t5 - lan.ROM_THETA_P_DEG[1] - settings.pitch_margin_deg) / 10,
        (dead - m) / 10, (perp - m) / 10,
        R4_MAX_M - abs(pc.r4),
    )  # fmt: skip
    return torque, cons


def yaw_terms(design: lan.LanDesign, settings: SynthSettings, grid=None):
    """(torques tau_y on the ROM grid (N·m), constraint vector >= 0 without the stroke, D_y values) of the yaw chain.

    `design` may be a batch (`with_vectors(..., grid_dims=2)`): then all three come as one row per design.
    grid: (TP, TY) sample arrays (rad; default `_grid(settings)`).
    """
    TP, TY = _grid(settings) if grid is None else grid
    yc = design.yaw_slider_crank()
    m5 = design.five_r
    u5 = sp._u5(m5, *sp._floats(TP, TY))  # axis 5 over the grid, once for the chain, the rate, theta5 and the arc
    ch = lan.yaw_chain(design, TP, TY, yc, u5=u5)
    batch = np.shape(ch.s_y)[:-2]
    f2, th5, arc = sp.yaw_rate_theta5_arc(m5, TP, TY, ch.theta2, u5=u5)  # f12's f2, joint_angles' theta5, arc_u2_u5
    rate = f2 * sc.crank_rate(yc, ch.theta2y, ch.theta3y)
    torque = settings.force_n / rate  # tau_y = F dD_y/dtheta_y
    th5n = np.degrees(th5) * lan.FORWARD_MODE
    reach = np.degrees(design.alpha24 + design.alpha45 - arc)
    dead, perp = sc.margins_deg(ch.theta2y, ch.theta3y)
    m = settings.joint_margin_deg
    cons = _rows(batch,
        (th5n - m) / 10, (180 - m - th5n) / 10, (reach - m) / 10,
        (dead - m) / 10, (perp - m) / 10, R4_MAX_M - abs(yc.r4),
    )  # fmt: skip
    return np.reshape(torque, batch + (-1,)), cons, np.reshape(ch.s_y, batch + (-1,))


def _clean(v: np.ndarray) -> np.ndarray:
    """Infeasible (non-assembling) entries count as clearly violated, never NaN to the optimiser."""
    return np.where(np.isfinite(v), v, -1.0)


@dataclass(frozen=True)
class ChainResult:
    names: tuple[str, ...]
    x: tuple[float, ...]
    objective_nm: float  # min torque over the ROM (N·m), verified on the dense check (synthesis_verify.py)
    feasible: bool  # every constraint held on the optimisation grid and at every sample of the dense check
    start: str
    grid_objective_nm: float = float("nan")  # the optimisation grid's min torque (what SLSQP maximised)
    violation: str = ""  # why the run is infeasible (chain, constraint, value found, where), "" when feasible


@dataclass(frozen=True)
class SynthResult:
    settings: SynthSettings
    design: lan.LanDesign
    pitch: ChainResult
    yaw: ChainResult
    runs: list = field(default_factory=list)


def chain_objective(design: lan.LanDesign, chain: str, settings: SynthSettings) -> tuple[float, bool, dict]:
    """(min ROM torque N·m, feasible, details) of one chain of a design."""
    if chain == "pitch":
        tq, cons = pitch_terms(design, settings)
        extra = {"D_range_mm": None}
    else:
        tq, cons, D = yaw_terms(design, settings)
        span = np.nanmax(D) - np.nanmin(D) if np.all(np.isfinite(D)) else np.inf
        cons = np.append(cons, settings.stroke_m - span)
        extra = {"D_range_mm": span / lan.MM}
    cons = _clean(cons)
    ok = bool(np.all(np.isfinite(tq)) and np.all(tq > 0) and np.all(cons >= -1e-6))
    worst = float(np.min(cons)) if cons.size else 0.0
    finite = bool(np.all(np.isfinite(tq)))
    mean = float(np.mean(tq)) if finite else float("nan")
    return float(np.min(tq)) if finite else float("nan"), ok, {"worst_constraint": worst, "mean_nm": mean, **extra}


def verified_objective(design: lan.LanDesign, chain: str, settings: SynthSettings) -> tuple[float, bool, dict]:
    """(min ROM torque N·m, feasible, details) of one chain, verified on its own output: `chain_objective` on the
    optimisation grid, then synthesis_verify.verify at every sample of a dense ROM grid (assembly, monotone slider
    map, the map's range as the stroke used, every margin). The torque is the dense minimum; details keep the grid's
    as grid_min_torque_Nm, the stroke used (D_range_mm, the map's range), where the minimum is (min_at_deg) and the
    violation found ("" when feasible)."""
    from . import synthesis_verify as sv

    grid_obj, grid_ok, info = chain_objective(design, chain, settings)
    v = sv.verify(design, chain, settings)
    violation = v.violation
    if not violation and not grid_ok:  # the dense samples contain the grid's up to round-off: name the grid's row
        violation = f"{chain}: a constraint of the optimisation grid fails (worst row {info['worst_constraint']:.3g})"
    return v.min_torque_nm, not violation, {**info, "grid_min_torque_Nm": grid_obj, "D_range_mm": v.stroke_used_mm,
                                            "min_at_deg": list(v.min_at_deg), "violation": violation}


def _verified(base: lan.LanDesign, chain: str, r: ChainResult, settings: SynthSettings) -> ChainResult:
    """A run with its objective and feasibility from `verified_objective` at settings.force_n."""
    with np.errstate(all="ignore"):
        obj, ok, info = verified_objective(with_vector(base, r.names, r.x), chain, settings)
    return replace(r, objective_nm=obj, feasible=ok, grid_objective_nm=info["grid_min_torque_Nm"],
                   violation=info["violation"])


# Force invariance. Every torque is F times a function of the dimensions (Q_p = F dD_p/dtheta_p),
# and no constraint depends on F, so the optimal dimensions do not depend on the motor force. The
# solvers' tolerances, the epigraph variable's bounds and the infeasible sentinel are absolute,
# though, so the problem is posed at one reference force (the Haydon motor's, Table 2's) whatever
# the user's force, and only the reported torques are the user's (exact: F / F_REF times the posed ones).
F_REF_N = lan.HAYDON_23.force_n


def _posed(settings: SynthSettings) -> SynthSettings:
    """The settings the solvers see: the user's, at the reference force F_REF_N."""
    return replace(settings, force_n=F_REF_N)


def _local(base: lan.LanDesign, chain: str, x0: np.ndarray, settings: SynthSettings, start: str) -> ChainResult:
    """One local run: maximise the ROM-min torque s.t. every grid constraint >= 0, SLSQP in epigraph form
    (`_polish`) from x0, restarted from its own end point until it stops moving (at most LOCAL_ROUNDS runs).

    A round whose line search failed at an infeasible point ends the run (it is not restarted).
    A restart resets SLSQP's quasi-Newton Hessian, which a run started far from the optimum ends with badly
    scaled: with SLSQP's forward differences the first yaw run from Table 2 stopped at 15.16 N·m and the second
    reached the local optimum 15.23 N·m (with the exact gradients the first reaches it and the second no longer
    moves). (This replaced a derivative-free COBYLA phase before the polish: scipy's
    COBYLA is pure Python since scipy 1.16 and was 3/4 of the study's synthesis time; the study's optimum and
    its Table 2 local runs are the same points, tests/test_lan_synthesis.py.)

    Solved at the reference force (`_posed`), so the dimensions found do not depend on settings.force_n;
    the objective is reported at settings.force_n.
    """
    user, settings = settings, _posed(settings)

    names = PITCH_VARS if chain == "pitch" else YAW_VARS
    lo = np.array([BOUNDS[k][0] for k in names], float)
    hi = np.array([BOUNDS[k][1] for k in names], float)
    x = np.clip(np.asarray(x0, float), lo, hi)
    for _ in range(LOCAL_ROUNDS):
        with np.errstate(all="ignore"):
            xn, status = _polish(base, chain, names, x, settings, lo, hi)
            # a round whose line search failed (SLSQP status 4 or 8) at an infeasible point is not restarted: from
            # there a restart only wanders (up to LOCAL_ROUNDS failed rounds, 0.7 s for one study start)
            failed = status in (4, 8) and not chain_objective(with_vector(base, names, xn), chain, settings)[1]
        moved = not np.array_equal(xn, x)
        x = xn
        if not moved or failed:
            break
    result = ChainResult(tuple(names), tuple(float(v) for v in x), float("nan"), False, start)
    return _verified(base, chain, result, user)  # verified on its own output, at the user's force


LOCAL_ROUNDS = 8  # SLSQP runs per start at most (each of at most 100 iterations); the study's runs need 2-3


def _epigraph(base, chain, names, settings, lo, hi):
    """(terms, assemble, rows) of `_polish`'s constraint rows: the chain terms of a design (batch), the rows from
    z (k x len(z)) and those terms, and the rows of a batch Z (k x len(z)) of epigraph points."""
    n = len(names)
    grid_dims = 1 if chain == "pitch" else 2

    def terms(designs):
        with np.errstate(all="ignore"):
            if chain == "pitch":
                tq, cons = pitch_terms(designs, settings)
                return tq, cons, None
            return yaw_terms(designs, settings)

    def assemble(z, tq, cons, D):
        """Constraint rows from z (k x len(z)) and the chain terms of its designs (one row each)."""
        parts = [_clean(tq - z[:, n:n + 1]) / 10.0, _clean(cons)]
        if D is not None:
            parts += [_clean(D - z[:, n + 1:n + 2]) * 100, _clean(z[:, n + 2:n + 3] - D) * 100,
                      ((settings.stroke_m - (z[:, n + 2] - z[:, n + 1])) * 100)[:, None]]
        return np.concatenate(parts, axis=1)

    def cons_rows(Z):
        Z = np.atleast_2d(np.asarray(Z, float))
        X, inverse = np.unique(np.clip(Z[:, :n], lo, hi), axis=0, return_inverse=True)  # t, lo, hi steps share a design
        tq, cons, D = terms(with_vectors(base, names, X, grid_dims))
        inverse = inverse.ravel()
        return assemble(Z, tq[inverse], cons[inverse], None if D is None else D[inverse])

    return terms, assemble, cons_rows


def _polish(base, chain, names, x0, settings, lo, hi) -> tuple[np.ndarray, int]:
    """SLSQP on: max t s.t. torque_i >= t and every grid constraint >= 0 (D_y span via lo/hi variables).
    Returns (design vector, SLSQP's status).

    GRADIENTS "analytic": the objective's exact gradient (it is linear) and the constraint Jacobian in closed form
    (`_analytic_jacobian`, synthesis_jacobian.py). "fd": SLSQP's own forward difference (`numerics.slsqp_jacobian`),
    with the perturbed designs evaluated as one batch (the same numbers as scipy's per-column loop).
    """
    from scipy.optimize import minimize

    from ...numerics import slsqp_jacobian

    n = len(names)
    terms, assemble, cons_rows = _epigraph(base, chain, names, settings, lo, hi)

    last: dict[bytes, np.ndarray] = {}

    def cons_fun(z):  # SLSQP asks for the constraints at x, then for their Jacobian there (whose f0 is this)
        z = np.asarray(z, float)
        key = z.tobytes()
        if key not in last:
            tq, cons, D = terms(with_vector(base, names, np.clip(z[:n], lo, hi)))
            last.clear()
            last[key] = assemble(z[None], tq[None], cons[None], None if D is None else D[None])[0]
        return last[key].copy()

    tq0, _, D0 = terms(with_vector(base, names, x0))
    z0 = [*x0, float(np.min(tq0))]
    bounds = list(zip(lo, hi)) + [(0.0, 1e3)]
    if D0 is not None:
        z0 += [float(np.min(D0)), float(np.max(D0))]
        bounds += [(-0.2, 0.2), (-0.2, 0.2)]
    if GRADIENTS == "analytic":
        con = {"type": "ineq", "fun": cons_fun, "jac": _analytic_jacobian(base, chain, names, settings, lo, hi)}
        grad = np.zeros(len(z0))
        grad[n] = -0.1
        jac = lambda z: grad  # noqa: E731  (the objective -t/10 is linear)
    else:
        con = {"type": "ineq", "fun": cons_fun, "jac": slsqp_jacobian(cons_fun, cons_rows, bounds)}
        jac = None
    res = minimize(lambda z: -z[n] / 10.0, np.array(z0), method="SLSQP", jac=jac, bounds=bounds,
                   constraints=[con], options={"maxiter": 100, "ftol": 1e-8})  # fmt: skip
    return np.clip(res.x[:n], lo, hi), res.status


GRADIENTS = "analytic"  # "analytic" (synthesis_jacobian) or "fd" (SLSQP's own forward differences, batched)


def _analytic_jacobian(base, chain, names, settings, lo, hi):
    """SLSQP's constraint `jac` for `_polish`'s rows, from the closed-form tangents of synthesis_jacobian.

    Rows whose value is not finite (synthesis._clean's sentinel -1) get a zero row, as a difference of the
    constant sentinel would; so do the tangents at a non-differentiable point (NaN there)."""
    from . import synthesis_jacobian as sj

    n = len(names)
    t = sj.tangents(names, _FIELD, _scale)

    def jac(z):
        z = np.asarray(z, float)
        design = with_vector(base, names, np.clip(z[:n], lo, hi))
        with np.errstate(all="ignore"):
            if chain == "pitch":
                dtq, dcons = sj.pitch_jacobian(design, settings, t)
                dD = None
            else:
                dtq, dcons, dD = sj.yaw_jacobian(design, settings, t)
        blocks = [dtq / 10.0, dcons] + ([] if dD is None else [dD * 100, -dD * 100])
        d = np.concatenate(blocks)
        finite = np.all(np.isfinite(d), axis=1)  # a NaN tangent: its value is NaN too (a row _clean replaces)
        J = np.zeros((len(d) + (dD is not None), len(z)))
        J[: len(d), :n] = np.where(finite[:, None], d, 0.0)
        k, m = len(dtq), len(dtq) + len(dcons)
        J[:k, n] = np.where(finite[:k], -0.1, 0.0)  # (tq - t) / 10
        if dD is not None:
            nd = len(dD)
            J[m:m + nd, n + 1] = np.where(finite[m:m + nd], -100.0, 0.0)  # (D - lo) * 100
            J[m + nd:m + 2 * nd, n + 2] = np.where(finite[m + nd:m + 2 * nd], 100.0, 0.0)  # (hi - D) * 100
            J[-1, n + 1], J[-1, n + 2] = 100.0, -100.0  # (S - (hi - lo)) * 100
        return J

    return jac


def latin_hypercube(d: int, n: int, seed: int) -> np.ndarray:
    """n points (n x d) of a scrambled Latin hypercube in [0, 1)^d: scipy.stats.qmc.LatinHypercube(d, seed=seed)
    .random(n) bit for bit (its algorithm and random stream, tests/test_lan_synthesis.py checks it).

    Written out because importing scipy.stats costs about 0.6 s CPU per process, as much as the study's
    whole pitch synthesis; scipy stays the reference in the test.
    """
    rng = np.random.default_rng(seed)
    samples = rng.uniform(size=(n, d))
    perms = np.tile(np.arange(1, n + 1), (d, 1))
    for i in range(d):
        rng.shuffle(perms[i, :])
    return (perms.T - samples) / n


def _starts(chain: str, settings: SynthSettings, base: lan.LanDesign) -> list[tuple[str, np.ndarray]]:
    names = PITCH_VARS if chain == "pitch" else YAW_VARS
    lo = np.array([BOUNDS[k][0] for k in names], float)
    hi = np.array([BOUNDS[k][1] for k in names], float)
    out = [("table2", vector_of(lan.table2_design(), names))]
    if settings.starts <= 0:
        return out
    # oversample, keep the candidates that assemble over the ROM (others start SLSQP blind)
    pool = latin_hypercube(len(names), max(8 * settings.starts, 32), settings.seed) * (hi - lo) + lo
    scored = []
    for x in pool:
        with np.errstate(all="ignore"):
            obj, _, info = chain_objective(with_vector(base, names, x), chain, settings)
        scored.append((info["worst_constraint"] if np.isfinite(obj) else -1e9, x))
    scored.sort(key=lambda s: -s[0])
    out += [(f"lhs{i}", x) for i, (_, x) in enumerate(scored[: settings.starts])]
    return out


def synthesize(settings: SynthSettings = SynthSettings()) -> SynthResult:
    """Multi-start SLSQP on both chains; the best feasible run of each chain forms the design.

    The solve is force-invariant (`_posed`), so it runs once per process for settings that differ
    only in the motor force (a sweep over the force, `synth lan` at several forces); the torques
    are then evaluated at each force.
    """
    # validation (hostile branch): the force bounded like every lan motor force, the stroke range named once
    if not (np.isfinite(settings.force_n) and 0 < settings.force_n <= lan.MAX_MOTOR_FORCE_N):
        raise InputError(f"motor force {settings.force_n:g} N: give a positive force up to {lan.MAX_MOTOR_FORCE_N:g} N",
                         "force_n")
    if not (np.isfinite(settings.stroke_m) and STROKE_RANGE_M[0] <= settings.stroke_m <= STROKE_RANGE_M[1]):
        raise InputError(f"motor stroke {settings.stroke_m / lan.MM:g} mm: give a stroke between "
                         f"{STROKE_RANGE_M[0] / lan.MM:g} and {STROKE_RANGE_M[1] / lan.MM:g} mm", "stroke_m")
    posed = _synthesize_posed(_posed(settings))
    if settings.force_n == F_REF_N:
        return replace(posed, settings=settings, runs=list(posed.runs))  # the kept solve's list stays its own
    base = lan.table2_design()
    runs = [(chain, _at_force(base, chain, r, settings)) for chain, r in posed.runs]
    best = {c: _at_force(base, c, getattr(posed, c), settings) for c in ("pitch", "yaw")}
    return SynthResult(settings, posed.design, best["pitch"], best["yaw"], runs)


def _at_force(base, chain: str, r: ChainResult, settings: SynthSettings) -> ChainResult:
    """A run solved at F_REF_N, its objective and feasibility evaluated (verified) at settings.force_n."""
    return _verified(base, chain, r, settings)


_POSED_KEPT = 16


def _synthesize_posed(settings: SynthSettings) -> SynthResult:
    """The synthesis at the reference force (settings.force_n == F_REF_N), kept for _POSED_KEPT settings."""
    if settings in _POSED:
        return _POSED[settings]
    base = lan.table2_design()
    best, runs = {}, []
    for chain in ("pitch", "yaw"):
        for label, x0 in _starts(chain, settings, base):
            r = _local(base, chain, x0, settings, label)
            runs.append((chain, r))
            if r.feasible and (chain not in best or r.objective_nm > best[chain].objective_nm):
                best[chain] = r
        if chain not in best:
            tried = [r for c, r in runs if c == chain and r.violation]
            why = f" (e.g. run {tried[0].start}: {tried[0].violation})" if tried else ""
            raise ExoOptError(
                f"no feasible {chain} design found for stroke {settings.stroke_m / lan.MM:g} mm within the bounds "
                f"(at any motor force: the optimum does not depend on it){why}; give another stroke (the seed's 63 mm "
                f"has feasible designs; a short one folds the slider map back, a long one leaves the chains unable to "
                f"assemble within the bounds) or more starts"
            )
    design = with_vector(with_vector(base, PITCH_VARS, best["pitch"].x), YAW_VARS, best["yaw"].x)
    if len(_POSED) >= _POSED_KEPT:
        _POSED.pop(next(iter(_POSED)))
    _POSED[settings] = SynthResult(settings, design, best["pitch"], best["yaw"], runs)
    return _POSED[settings]


_POSED: dict = {}


def table2_local(settings: SynthSettings, done: SynthResult | None = None) -> dict[str, ChainResult]:
    """SLSQP started at Table 2 (is Table 2 a local optimum of J?).

    `done`: a synthesis with the same settings, whose Table 2 starts are this very computation (the
    first start of each chain); their results are returned instead of running them again.
    """
    if done is not None and done.settings == settings:
        return {c: next(r for ch, r in done.runs if ch == c and r.start == "table2") for c in ("pitch", "yaw")}
    base = lan.table2_design()
    return {c: _local(base, c, vector_of(base, PITCH_VARS if c == "pitch" else YAW_VARS), settings, "table2") for c in ("pitch", "yaw")}


def summary(design: lan.LanDesign, settings: SynthSettings) -> dict:
    """Objective, feasibility and ROM means of a design (N·m, mm), verified on the dense check (`verified_objective`):
    min torques and J are the dense minima (grid_min_torque_Nm / grid_objective_Nm: the optimisation grid's),
    D_range_mm the stroke each slider map uses over the ROM (its range)."""
    out = {}
    for chain in ("pitch", "yaw"):
        with np.errstate(all="ignore"):
            obj, ok, info = verified_objective(design, chain, settings)
        out[chain] = {"min_torque_Nm": obj, "feasible": ok, **info}
    out["objective_Nm"] = out["pitch"]["min_torque_Nm"] + out["yaw"]["min_torque_Nm"]
    out["grid_objective_Nm"] = out["pitch"]["grid_min_torque_Nm"] + out["yaw"]["grid_min_torque_Nm"]
    return out
