"""Parallel springs at a design's joints: torsion springs and zero-free-length extension springs.

A parallel spring shares its joint's load with the drive: the drive supplies the inverse-dynamics torque
minus the spring's torque at every sample, tau_drive = tau_ID(q, v, a) + dV_s/dq (V_s the springs' elastic
energy). Two kinds, both conservative and functions of q only:

- torsion (at a joint): V = 1/2 k (q - theta0)^2, so the spring applies tau_s = -k (q - theta0); k in
  N·m/rad, theta0 the joint angle at which it is relaxed (a preload P at q = 0 is theta0 = P / k).
- zfl (a zero-free-length extension spring between a point of the joint's parent body and a point of its
  child body, adjacent bodies): V = 1/2 K |p_a - p_b|^2 (exo_opt.springs.zfl, eqs. (18)-(20),
  000_c8f17a81b6bcec40.txt). Across a revolute joint of axis u with a, b the attachment points'
  offsets from the axis, dV/dq = K u·(a × R(q) b) = K |a_perp| |b_perp| sin(q + beta): one sinusoid of
  the joint angle, the shape of a link's own gravity torque about a horizontal axis, which is why a zfl
  spring can balance a pendulum exactly (Sect. 3, 000_c8f17a81b6bcec40.txt; 004_0ab840ec528ecf37.txt
  realises one with a preloaded 1.88 N/mm coil spring, pulleys and a cable). Its extension is the
  distance |p_a - p_b| (the zero-free-length realisation), its force K |p_a - p_b|.

Limits checked at every sample (`check_limits`): a torsion spring's deflection |q - theta0| and torque
k |q - theta0|; a zfl spring's extension and force. A spring's mass is carried at its joint's drive site
(it sits by the drive; exo_opt.pipeline.set_drive_masses adds it to the drive mass it places).

`spring_torques` is the one function the torque path calls (exo_opt.pipeline.design_inverse_dynamics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..errors import ExoOptError

KINDS = ("torsion", "zfl")


@dataclass(frozen=True)
class SpringBounds:
    """Where co-selection (`exo-opt size --springs auto`) may put a spring's continuous parameters (SI).

    torsion: stiffness in [stiffness[0], stiffness[1]] N·m/rad, neutral angle in `neutral_rad`.
    zfl: stiffness in N/m, the attachment points' distances from the joint axis in `parent_radius_m`
    and `child_radius_m` (their angle about the axis is free).
    """

    stiffness: tuple[float, float]
    neutral_rad: tuple[float, float] = (-2 * math.pi, 2 * math.pi)
    parent_radius_m: tuple[float, float] = (0.0, 0.0)
    child_radius_m: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class ParallelSpring:
    """One parallel spring of a design (SI inside; see the module docstring for each kind)."""

    name: str
    kind: str  # "torsion" | "zfl"
    joint: str  # the joint it acts on (a moving joint of the plant)
    label: str  # that joint's actuator label (its mass rides with that drive)
    stiffness: float  # N·m/rad (torsion) | N/m (zfl)
    neutral_rad: float = 0.0  # torsion: the joint angle where the spring is relaxed
    parent_body: str = ""  # zfl: the joint's parent body and the attachment point in its frame (m)
    parent_point_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    child_body: str = ""  # zfl: the joint's child body and the attachment point in its frame (m)
    child_point_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mass_kg: float = 0.0
    max_deflection: float = math.inf  # rad (torsion) | m of extension (zfl); inf: not stated
    max_load: float = math.inf  # N·m (torsion) | N (zfl); inf: not stated
    part: str = ""  # catalog row id, "custom" (designed here), or "" (stated in the design file)
    source: str = ""  # where mass and limits come from
    bounds: SpringBounds | None = None  # co-selection bounds (None: the spring is fixed)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ExoOptError(f"spring {self.name}: kind {self.kind!r} is not one of {', '.join(KINDS)}")
        for what, x in (("stiffness", self.stiffness), ("mass_kg", self.mass_kg)):
            if not (math.isfinite(x) and x >= 0):
                raise ExoOptError(f"spring {self.name}: {what} {x!r} must be a finite number >= 0")

    @property
    def units(self) -> tuple[str, str, str]:
        """(stiffness, deflection, load) units of this kind."""
        return ("N·m/rad", "rad", "N·m") if self.kind == "torsion" else ("N/m", "m", "N")


def spring_torques(springs: Sequence[ParallelSpring], model, context, q: np.ndarray) -> np.ndarray:
    """Generalized forces (N, nv) the springs apply at poses q (N, nq): -dV/dq (N·m or N).

    model: an exo_opt.model.Plant; context: its Context (frame poses of a subject's size are read from it).
    The drive's torque is the inverse-dynamics torque minus this.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    from .zfl import reused

    memo = reused(context)
    if memo is not None:  # inside zfl.reuse_kinematics: the same springs along the same q (object) computed once
        key = ("spring_torques", id(q), tuple(
            (s.kind, s.joint, s.stiffness, s.neutral_rad) if s.kind == "torsion" else
            (s.kind, s.stiffness, s.parent_body, tuple(s.parent_point_m), s.child_body, tuple(s.child_point_m))
            for s in springs if s.stiffness != 0.0))
        hit = memo.get(key)
        if hit is not None and hit[0] is q:
            return hit[1]
        out = _spring_torques(springs, model, context, q)
        out.flags.writeable = False  # shared by every caller that asks again
        memo[key] = (q, out)
        return out
    return _spring_torques(springs, model, context, q)


def _spring_torques(springs: Sequence[ParallelSpring], model, context, q: np.ndarray) -> np.ndarray:
    out = np.zeros((q.shape[0], model.plant.num_velocities()))
    zfl = []
    for s in springs:
        if s.stiffness == 0.0:
            continue
        if s.kind == "torsion":
            j = model.joint_index(s.joint)
            out[:, j] -= s.stiffness * (q[:, j] - s.neutral_rad)
        else:
            zfl.append((s.stiffness, s.parent_body, np.asarray(s.parent_point_m, float), s.child_body,
                        np.asarray(s.child_point_m, float)))
    if zfl:
        from .zfl import spring_generalized_gradient

        out -= spring_generalized_gradient(model.plant, context, q, zfl)
    return out


def spring_potential(springs: Sequence[ParallelSpring], model, context, q: np.ndarray) -> np.ndarray:
    """Elastic energy (J) of the springs at each pose q (N, nq)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.zeros(q.shape[0])
    zfl = []
    for s in springs:
        if s.kind == "torsion":
            out += 0.5 * s.stiffness * (q[:, model.joint_index(s.joint)] - s.neutral_rad) ** 2
        else:
            zfl.append((s.stiffness, s.parent_body, np.asarray(s.parent_point_m, float), s.child_body,
                        np.asarray(s.child_point_m, float)))
    if zfl:
        from .zfl import spring_potential as zfl_potential

        out += zfl_potential(model.plant, context, q, zfl)
    return out


def deflection_and_load(spring: ParallelSpring, model, context, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(deflection, load) at each pose: torsion |q - theta0| rad and its torque N·m; zfl the extension m and
    force N (zero free length: extension = the attachment points' distance)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if spring.kind == "torsion":
        d = np.abs(q[:, model.joint_index(spring.joint)] - spring.neutral_rad)
    else:
        from .zfl import chain_kinematics, _drake_point

        kin = chain_kinematics(model.plant, context, q)
        if kin is not None:
            span = kin.spring_ends(spring.parent_body, spring.parent_point_m, spring.child_body, spring.child_point_m,
                                   per_sample=False)[0]
        else:
            pa, pb = np.empty((len(q), 3)), np.empty((len(q), 3))
            for k in range(len(q)):
                model.plant.SetPositions(context, q[k])
                pa[k] = _drake_point(model.plant, context, spring.parent_body, np.asarray(spring.parent_point_m))[0]
                pb[k] = _drake_point(model.plant, context, spring.child_body, np.asarray(spring.child_point_m))[0]
            span = pa - pb
        d = np.linalg.norm(span, axis=1)
    return d, spring.stiffness * d


def check_limits(springs: Sequence[ParallelSpring], model, context, q: np.ndarray, what: str) -> dict:
    """Refuse a spring whose deflection or load exceeds its limit at any pose q (N, nq).

    Returns {spring name: {"max_deflection", "max_load", "deflection_margin", "load_margin"}} (SI; margin
    1 - used/limit, None where the limit is not stated). The refusal names the spring, the limit, the value
    reached, where (sample index of `what`) and the limit.
    """
    out = {}
    for s in springs:
        d, f = deflection_and_load(s, model, context, q)
        du, _, fu = s.units[1], None, s.units[2]
        row = {"max_deflection": float(np.max(d)), "max_load": float(np.max(f)),
               "deflection_margin": None, "load_margin": None}
        for key, values, limit, unit, name in (("deflection_margin", d, s.max_deflection, du,
                                                "maximum deflection" if s.kind == "torsion" else "maximum extension"),
                                               ("load_margin", f, s.max_load, fu,
                                                "maximum torque" if s.kind == "torsion" else "maximum force")):
            if not math.isfinite(limit):
                continue
            i = int(np.argmax(values))
            row[key] = 1.0 - float(values[i]) / limit if limit > 0 else -math.inf
            if values[i] > limit * (1 + 1e-9):
                shown = (f"{math.degrees(values[i]):.4g} deg > {math.degrees(limit):.4g} deg" if unit == "rad" else
                         f"{values[i] * 1e3:.4g} mm > {limit * 1e3:.4g} mm" if unit == "m" else
                         f"{values[i]:.4g} {unit} > {limit:.4g} {unit}")
                raise ExoOptError(f"{what}: spring {s.name} at {s.label} exceeds its {name}: {shown} (sample {i}); "
                                  f"choose a spring with a larger {name}, a lower stiffness or a smaller motion")
        out[s.name] = row
    return out


def springs_of_joint(springs: Sequence[ParallelSpring], joint: str) -> tuple[ParallelSpring, ...]:
    return tuple(s for s in springs if s.joint == joint)


def spring_mass_by_label(springs: Sequence[ParallelSpring]) -> dict[str, float]:
    """actuator label -> total spring mass carried at its drive site (kg)."""
    out: dict[str, float] = {}
    for s in springs:
        out[s.label] = out.get(s.label, 0.0) + s.mass_kg
    return out


# ---------------------------------------------------------------- zfl geometry across one revolute joint

def zfl_geometry(model, context, joint: str):
    """(parent body, child body, X_PF, X_CM, u): the joint's bodies, its frames in them and its axis (in F)."""
    plant = model.plant
    j = plant.GetJointByName(joint)
    if model.joint_kinds[model.joint_index(joint)] != "revolute":
        raise ExoOptError(f"a zfl spring needs a revolute joint; {joint} is {model.joint_kinds[model.joint_index(joint)]}")
    P, C = j.parent_body(), j.child_body()
    X_PF = plant.CalcRelativeTransform(context, P.body_frame(), j.frame_on_parent())
    X_CM = plant.CalcRelativeTransform(context, C.body_frame(), j.frame_on_child())
    u = np.asarray(j.revolute_axis(), dtype=float)
    return P.name(), C.name(), X_PF, X_CM, u / np.linalg.norm(u)


def zfl_points(model, context, joint: str, stiffness: float, amplitude: float, beta: float,
               r_parent: float | None = None, r_child: float | None = None):
    """Attachment points (parent point in P, child point in C) of a zfl spring of `stiffness` N/m across a
    revolute joint whose dV/dq is `amplitude`·sin(q + beta) (N·m).

    |a|·|b| = amplitude / stiffness; the split between the two radii is r_parent (given), else r_child, else
    equal radii (the least extension for that product: |a| + |b| is least at |a| = |b|).
    """
    P, C, X_PF, X_CM, u = zfl_geometry(model, context, joint)
    e1 = np.cross(u, [1.0, 0.0, 0.0])
    if np.linalg.norm(e1) < 1e-6:
        e1 = np.cross(u, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    product = amplitude / stiffness if stiffness > 0 else 0.0
    if r_parent is not None:
        ra = r_parent
        rb = product / ra if ra > 0 else 0.0
    elif r_child is not None:
        rb = r_child
        ra = product / rb if rb > 0 else 0.0
    else:
        ra = rb = math.sqrt(product)
    a_F = ra * e1
    b_M = rb * (math.cos(beta) * e1 + math.sin(beta) * e2)
    return P, tuple(float(x) for x in X_PF.multiply(a_F)), C, tuple(float(x) for x in X_CM.multiply(b_M))


# ---------------------------------------------------------------- least-squares fits (the continuous stage)

def basis(kind: str, q: np.ndarray) -> np.ndarray:
    """Columns phi (N, 2) with dV/dq = phi @ c: torsion (q, 1) [c = (k, -k theta0)], zfl (sin q, cos q)
    [c = A (cos beta, sin beta)]."""
    q = np.asarray(q, dtype=float)
    if kind == "torsion":
        return np.column_stack([q, np.ones_like(q)])
    return np.column_stack([np.sin(q), np.cos(q)])


def fit_coefficients(kind: str, samples: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
                     lower=(-np.inf, -np.inf), upper=(np.inf, np.inf)) -> np.ndarray:
    """c minimising sum over motions of the mean square of tau + phi(q) c (the drive's RMS² with the spring).

    samples: (t, q_joint, tau_joint) per motion (the joint's drive torque without this spring). Bounds on
    c as scipy.optimize.lsq_linear takes them (torsion: lower[0] >= 0 keeps k a spring).
    """
    from scipy.optimize import lsq_linear

    from ..dynamics import trapezoid_weights

    rows, rhs = [], []
    for t, qj, tau in samples:
        w = np.sqrt(trapezoid_weights(np.asarray(t)))  # sums to 1: the mean over the motion
        rows.append(w[:, None] * basis(kind, qj))
        rhs.append(-w * np.asarray(tau))
    A, b = np.vstack(rows), np.concatenate(rhs)
    # a ridge of 1e-9 of the columns' own scale: no effect on a well-posed fit (a relative change ~1e-9), but at a
    # joint the motions do not move the two columns are parallel and it picks the least coefficients (for a zfl
    # spring the least amplitude: the least stored energy, so the lightest spring)
    ridge = math.sqrt(1e-9 * float(np.sum(A * A)) / A.shape[1])
    A, b = np.vstack([A, ridge * np.eye(A.shape[1])]), np.concatenate([b, np.zeros(A.shape[1])])
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    if np.all(np.isinf(lo)) and np.all(np.isinf(hi)):
        return np.linalg.lstsq(A, b, rcond=None)[0]
    return lsq_linear(A, b, bounds=(lo, hi)).x


def fit_peak_coefficients(kind: str, samples: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
                          lower=(-np.inf, -np.inf), upper=(np.inf, np.inf)) -> np.ndarray:
    """c minimising the largest |tau + phi(q) c| over every sample of every motion (the drive's peak with the
    spring): a linear program (scipy.optimize.linprog, HiGHS) in (c, t): min t, -t <= tau_i + phi_i c <= t."""
    from scipy.optimize import linprog

    Phi = np.vstack([basis(kind, q) for _, q, _ in samples])
    tau = np.concatenate([np.asarray(x) for _, _, x in samples])
    n = Phi.shape[0]
    ones = np.ones((n, 1))
    A = np.vstack([np.hstack([Phi, -ones]), np.hstack([-Phi, -ones])])
    b = np.concatenate([-tau, tau])
    bounds = [(None if not np.isfinite(lo) else lo, None if not np.isfinite(hi) else hi)
              for lo, hi in zip(lower, upper)] + [(0, None)]
    res = linprog([0.0, 0.0, 1.0], A_ub=A, b_ub=b, bounds=bounds, method="highs")
    if not res.success:
        raise ExoOptError(f"peak fit of a {kind} spring: {res.message}")
    return res.x[:2]


def fit_torsion(samples: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], stiffness: tuple[float, float],
                neutral_rad: tuple[float, float], w_peak: float = 0.0) -> tuple[float, float]:
    """(k, theta0) of a torsion spring within k in `stiffness` and theta0 in `neutral_rad` minimising the
    joint's mean-square drive torque (w_peak = 0), its peak (w_peak = 1) or the blend of the two coefficient
    vectors. In c = (k, -k theta0) the bounds are linear: k_lo <= c1 <= k_hi, c2 + theta_hi c1 >= 0,
    c2 + theta_lo c1 <= 0, so both problems stay convex: the mean square by SLSQP (2 unknowns), the peak by
    a linear program (HiGHS)."""
    from scipy.optimize import linprog, minimize

    from ..dynamics import trapezoid_weights

    (k_lo, k_hi), (t_lo, t_hi) = stiffness, neutral_rad
    Phi = np.vstack([basis("torsion", q) for _, q, _ in samples])
    tau = np.concatenate([np.asarray(x) for _, _, x in samples])
    G = np.array([[-t_hi, -1.0], [t_lo, 1.0]])  # G c <= 0
    c_rms = c_peak = None
    if w_peak < 1:
        w = np.concatenate([trapezoid_weights(np.asarray(t)) for t, _, _ in samples])
        scale = max(float(w @ tau**2), 1e-300)

        # where the fit is degenerate (a joint the motions do not move: only k (q - theta0) at one angle matters) a
        # ridge of 1e-9 of the columns' scale picks the stiffest spring allowed: the least energy, so the lightest
        # custom spring, for the torque it gives there (no effect, ~1e-9, on a well-posed fit)
        ridge = 1e-9 * float(w @ np.sum(Phi * Phi, axis=1)) / 2 / scale
        k_ref = k_hi if math.isfinite(k_hi) else k_lo

        def f(c):
            r = tau + Phi @ c
            return (float(w @ r**2) / scale + ridge * (c[0] - k_ref) ** 2,
                    2.0 * (Phi.T @ (w * r)) / scale + np.array([2 * ridge * (c[0] - k_ref), 0.0]))

        cons = [{"type": "ineq", "fun": lambda c, g=g: -float(g @ c), "jac": lambda c, g=g: -g} for g in G]
        x0 = np.array([k_ref, -k_ref * 0.5 * (t_lo + t_hi)])
        res = minimize(f, x0, jac=True, method="SLSQP", bounds=[(k_lo, k_hi), (None, None)], constraints=cons,
                       options={"maxiter": 200, "ftol": 1e-12})
        c_rms = res.x
    if w_peak > 0:
        n = len(tau)
        ones = np.ones((n, 1))
        A = np.vstack([np.hstack([Phi, -ones]), np.hstack([-Phi, -ones]), np.hstack([G, np.zeros((2, 1))])])
        b = np.concatenate([-tau, tau, [0.0, 0.0]])
        res = linprog([0.0, 0.0, 1.0], A_ub=A, b_ub=b, bounds=[(k_lo, k_hi), (None, None), (0, None)], method="highs")
        if not res.success:
            raise ExoOptError(f"peak fit of a torsion spring: {res.message}")
        c_peak = res.x[:2]
    c = c_rms if c_peak is None else c_peak if c_rms is None else (1 - w_peak) * c_rms + w_peak * c_peak
    k = float(c[0])
    theta0 = -float(c[1]) / k if k > 0 else 0.5 * (t_lo + t_hi)
    return k, float(np.clip(theta0, t_lo, t_hi))


def torsion_from_coefficients(c) -> tuple[float, float]:
    """(k N·m/rad, theta0 rad) of torsion coefficients c = (k, -k theta0)."""
    k = float(c[0])
    return k, (-float(c[1]) / k if k > 0 else 0.0)


def pendulum_torsion_optimum(m: float, g: float, l: float, q_c: float, half_range: float) -> tuple[float, float]:
    """Closed form: the torsion spring (k, theta0) that best cancels a pendulum's holding torque m g l sin q
    (q = 0 hanging), in least squares over q uniform on [q_c - A, q_c + A] (quasi-static).

    The drive's torque is m g l sin q + k (q - theta0). Projecting sin q onto {1, q - q_c} over the interval:
    slope m g l cos(q_c)·3(sin A - A cos A)/A³, value at q_c m g l sin(q_c)·sin(A)/A, i.e. gravity's first
    harmonic about the range's centre (A -> 0: its tangent). The spring cancels it:
    k = -m g l cos(q_c)·3(sin A - A cos A)/A³ and theta0 = q_c + m g l sin(q_c)·(sin A / A) / k.
    k > 0 (a real spring) needs cos q_c < 0: above the horizontal, where lifting further lowers the holding
    torque. Below it a spring's torque falls as gravity's rises, so the best linear torsion spring is the
    softest one allowed, preloaded (which is why gravity balancing below the horizontal takes zfl springs).
    """
    A = half_range
    slope = m * g * l * math.cos(q_c) * 3.0 * (math.sin(A) - A * math.cos(A)) / A**3
    value = m * g * l * math.sin(q_c) * math.sin(A) / A
    k = -slope
    return k, q_c + value / k


# ---------------------------------------------------------------- custom springs: mass and limits from a material

# A custom spring designed here (no catalog row) gets its mass from the elastic energy it must store at its
# largest deflection, E_max = 1/2 k d_max² (torsion) or 1/2 K L_max² (zfl), over the ideal energy density
# of its wire, times a hardware factor. Stated assumptions (ours; the seeds give no spring masses):
# music wire (ASTM A228), density 7850 kg/m³; helical extension spring: wire in torsion, u = tau²/(4 G)
# per unit volume with G = 79.3 GPa and a working shear stress tau = 800 MPa (about 45 % of the tensile
# strength of 1.5-3 mm music wire, the usual static allowance for the body of an extension spring);
# torsion spring: wire in bending, u = sigma²/(8 E) with E = 200 GPa and sigma = 1400 MPa. The factor 2
# covers hooks or legs, arbour or anchor, and for a zfl spring its pulley and cable (004_0ab840ec528ecf37.txt
# realises zero free length with pulleys and cables).
MATERIAL = {"density_kg_m3": 7850.0, "shear_modulus_Pa": 79.3e9, "youngs_modulus_Pa": 200e9,
            "working_shear_Pa": 800e6, "working_bending_Pa": 1400e6, "hardware_factor": 2.0}


def energy_density_J_per_kg(kind: str) -> float:
    m = MATERIAL
    if kind == "torsion":
        u = m["working_bending_Pa"] ** 2 / (8.0 * m["youngs_modulus_Pa"])
    else:
        u = m["working_shear_Pa"] ** 2 / (4.0 * m["shear_modulus_Pa"])
    return u / m["density_kg_m3"]


def custom_spring_mass_kg(kind: str, stiffness: float, max_deflection: float) -> float:
    """Mass (kg) of a custom spring storing 1/2 k d_max² at its largest deflection (see MATERIAL)."""
    energy = 0.5 * stiffness * max_deflection**2
    return MATERIAL["hardware_factor"] * energy / energy_density_J_per_kg(kind)


def as_custom(spring: ParallelSpring, max_deflection: float) -> ParallelSpring:
    """The spring as a custom part rated for `max_deflection` (its largest along the motions), with its mass
    and load limit from MATERIAL."""
    return replace(spring, mass_kg=custom_spring_mass_kg(spring.kind, spring.stiffness, max_deflection),
                   max_deflection=max_deflection, max_load=spring.stiffness * max_deflection, part="custom",
                   source="custom spring: mass from the stored energy over music wire's energy density "
                          "(exo_opt.springs.parallel.MATERIAL, stated assumptions), rated for the largest "
                          "deflection along the motions")


# ---------------------------------------------------------------- power-off

def power_off_equilibrium(springs: Sequence[ParallelSpring], model, context, q0: np.ndarray,
                          free: Sequence[int] | None = None) -> dict:
    """The pose the arm settles in with every drive unpowered (back-driven without friction), from q0.

    A local minimum of gravity + spring potential energy within the joint limits, reached from q0
    (scipy L-BFGS-B, gradient = the static drive torque): returns {"q": pose (rad), "moved_rad": |q - q0|
    per joint, "potential_drop_J"}. free: indices of the joints that move (default: every joint).
    """
    from scipy.optimize import minimize

    plant = model.plant
    q0 = np.asarray(q0, dtype=float)
    idx = np.arange(len(q0)) if free is None else np.asarray(free, int)

    def full(x):
        q = q0.copy()
        q[idx] = x
        return q

    def energy(x):
        q = full(x)
        q_ = q[None]  # one array for both: one spring kinematics
        plant.SetPositions(context, q)
        e = plant.CalcPotentialEnergy(context) + float(spring_potential(springs, model, context, q_)[0])
        plant.SetPositions(context, q)
        grad = -plant.CalcGravityGeneralizedForces(context) - spring_torques(springs, model, context, q_)[0]
        return e, grad[idx]

    lo, hi = model.lower[idx], model.upper[idx]
    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in zip(lo, hi)]
    from .zfl import reuse_kinematics

    with reuse_kinematics(context):  # the parameters are only read (the positions set): read them once
        res = minimize(energy, q0[idx], jac=True, method="L-BFGS-B", bounds=bounds)
        q = full(res.x)
        drop = float(energy(q0[idx])[0] - res.fun)
    return {"q": q, "moved_rad": np.abs(q - q0), "potential_drop_J": drop}


def spring_facts(s: "ParallelSpring", **extra) -> dict:
    """One spring as the JSON outputs show it (SI, the units named; limits not given are None): `design check`'s
    rows and `size --springs auto`'s; `extra` keys come after the units, before the kind's own keys (a `part`
    among them replaces the spring's own)."""
    out = {"name": s.name, "kind": s.kind, "joint": s.joint, "axis": s.label, "part": extra.pop("part", s.part),
           "stiffness": s.stiffness, "stiffness_unit": s.units[0], "mass_kg": s.mass_kg,
           "max_deflection": s.max_deflection if math.isfinite(s.max_deflection) else None,
           "max_load": s.max_load if math.isfinite(s.max_load) else None,
           "deflection_unit": s.units[1], "load_unit": s.units[2], **extra}
    if s.kind == "torsion":
        out["neutral_deg"] = math.degrees(s.neutral_rad)
    else:
        out.update(parent_body=s.parent_body, parent_point_m=list(s.parent_point_m), child_body=s.child_body,
                   child_point_m=list(s.child_point_m))
    return out
