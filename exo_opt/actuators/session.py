"""A therapy session as one load cycle for sizing: motions, holds and rests, repeated (issue 20).

A design's `[[sessions]]` (exo_opt.design) lists steps, each one of
- `motion = "NAME"` (optionally `reversed = true`: the return stroke, the motion with start and end swapped, timed
  by the same law), which must start where the limb is (unless it is the first motion or follows a rest);
- `hold_s = S`: the limb held still at its pose for S seconds (the static holding torque, drive masses included);
- `rest_s = S`: the limb supported, no torque, for S seconds (it may be moved to the next start meanwhile);
and `repeat = N` times the steps. `session_basis` turns one period into one torque basis (exo_opt.actuators.
torque_basis: τ = base + Σ m_k U_k, each motion step on its output samples and its law's dense grid, each hold
and rest two samples), the steps laid end to end in time. Sizing treats it as one motion:
- peak torque and speed, the speed–torque line: over every sample of the period (every repetition is the same);
- RMS torque (and the thermal check from it) and RMS speed: over one period. This is the heating of the
  repeated session in its periodic steady state only if the period is short against the motor's thermal time
  constants (winding seconds, motor minutes for small motors); a period much longer than them heats the
  winding to the level of its hardest stretch, which the RMS over the period underestimates. Where a catalog row
  gives both thermal time constants (MGDB gives none), `winding_transient` simulates the two-node thermal model
  over the repeated session to its periodic steady state instead of assuming it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..design import SessionSpec, SessionStep  # noqa: F401 (declared with [[sessions]]; SessionStep re-exported)
from ..errors import ExoOptError


def design_session(design, name: str) -> SessionSpec:
    """The design's session of this name (exo_opt.design [[sessions]])."""
    for s in getattr(design, "sessions", ()):
        if s.name == name:
            return s
    known = ", ".join(s.name for s in getattr(design, "sessions", ())) or "none"
    raise ExoOptError(f"design {design.name}: unknown session {name!r}; its sessions: {known} ([[sessions]] in the "
                      "design file)")


def reversed_motion(motion):
    """The return stroke: the MotionSpec with start and end swapped, named "NAME reversed"; its via-points in the
    reverse order at the mirrored times (T - t). A recorded motion is refused: its return stroke is a recording of
    its own (a recording played backwards is not the same movement)."""
    if getattr(motion, "recording", None) is not None:
        raise ExoOptError(f"session step: motion {motion.name} is a recording and cannot be reversed; record the "
                          "return stroke as a motion of its own and name it in the session")
    via = tuple(reversed(tuple(getattr(motion, "via", ()) or ())))
    times = getattr(motion, "via_time_s", None)
    if times is not None:
        times = tuple(float(motion.duration_s) - t for t in reversed(times))
    return replace(motion, name=f"{motion.name} reversed", start=dict(motion.end), end=dict(motion.start),
                   start_deg=dict(getattr(motion, "end_deg", {}) or {}),
                   end_deg=dict(getattr(motion, "start_deg", {}) or {}), via=via, via_time_s=times)


def _ulp_increasing(t: np.ndarray) -> np.ndarray:
    t = t.copy()
    for i in range(1, len(t)):
        if t[i] <= t[i - 1]:
            t[i] = np.nextafter(t[i - 1], np.inf)
    return t


def session_basis(design, session: SessionSpec, samples: int = 401, timing=None, context=None,
                  cache: dict | None = None, motions=None):
    """One period of `session` as one TorqueBasis named after it (module docstring); timing as for build_bases
    (one Timing for every motion step, a dict motion name -> Timing, or None: each motion's own); motions: a dict
    name -> MotionSpec replacing the design's (e.g. with another duration)."""
    from ..motion.profiles import Trajectory
    from ..pipeline import endpoints
    from .torque_basis import TorqueBasis, torque_basis

    cache = {} if cache is None else cache
    plant = design.plant()
    labels = [s.label for s in _sites(design)]
    parts = []  # (t, q, v, a, base, unit) per step
    pose = None
    after_rest = True
    first_pose = None
    for k, step in enumerate(session.steps, start=1):
        where = f"session {session.name}, step {k} ({step.describe()})"
        if step.kind == "motion":
            m = (motions or {}).get(step.motion) or design.motion(step.motion)
            m = reversed_motion(m) if step.reversed else m
            q0, _ = endpoints(plant, m)
            if pose is not None and not after_rest and not np.allclose(q0, pose, atol=1e-9):
                raise ExoOptError(f"{where}: the motion starts at another pose than the limb is in (the previous step "
                                  "ends elsewhere); put a rest_s step before it (the limb supported and moved) or "
                                  "reverse a motion")
            key = (m.name, id(timing) if not isinstance(timing, dict) else id(timing.get(step.motion)))
            if key not in cache:
                t_m = timing.get(step.motion) if isinstance(timing, dict) else timing
                cache[key] = torque_basis(design, m, samples, t_m, context=context)
            b = cache[key]
            first_pose = b.traj.q[0] if first_pose is None else first_pose
            parts.append((b.traj.t - b.traj.t[0], b.traj.q, b.traj.v, b.traj.a, b.base, b.unit, b))
            pose, after_rest = b.traj.q[-1], False
        else:
            if pose is None:  # a hold or rest before any motion: at the first motion's start pose
                first = next((s for s in session.steps if s.kind == "motion"), None)
                if first is None:
                    raise ExoOptError(f"session {session.name}: no motion step; give at least one motion")
                m = design.motion(first.motion)
                pose = endpoints(plant, reversed_motion(m) if first.reversed else m)[0]
            q = np.tile(pose, (2, 1))
            zeros = np.zeros_like(q)
            t = np.array([0.0, step.seconds])
            if step.kind == "hold":
                b = torque_basis(design, _Named(f"{session.name} hold"), traj=Trajectory(t, q, zeros, zeros),
                                 context=context)
                base, unit = b.base, b.unit
            else:  # rest: the limb supported, the drives give no torque
                base = np.zeros_like(q)
                unit = {lab: np.zeros_like(q) for lab in labels}
                after_rest = True
            parts.append((t, q, zeros, zeros, base, unit, None))
    motions = [p[6] for p in parts if p[6] is not None]
    if not motions:
        raise ExoOptError(f"session {session.name}: no motion step; give at least one motion")
    if session.repeat > 1 and not after_rest and not np.allclose(pose, first_pose, atol=1e-9):
        raise ExoOptError(f"session {session.name}: it ends at another pose than it starts, so it cannot repeat "
                          f"{session.repeat} times; end it with the return stroke (reversed = true) or a rest_s step")
    offsets = np.cumsum([0.0] + [p[0][-1] for p in parts[:-1]])
    t = _ulp_increasing(np.concatenate([p[0] + off for p, off in zip(parts, offsets)]))
    q, v, a, base = (np.vstack([p[i] for p in parts]) for i in (1, 2, 3, 4))
    unit = {lab: np.vstack([p[5][lab] for p in parts]) for lab in labels}
    ref = motions[0]
    return TorqueBasis(session.name, Trajectory(t, q, v, a), base, unit, ref.sites, design.name, ref.timing,
                       ref.passive, ref.passive_tolerance_Nm)


class _Named:
    def __init__(self, name):
        self.name, self.timing = name, None


def _sites(design):
    from .torque_basis import sites_of

    return sites_of(design)


def winding_transient(drive, t: np.ndarray, tau: np.ndarray, qdd: np.ndarray, repeat: int, ambient_C: float,
                      max_periods: int | None = None, tol_K: float = 0.01, history: bool = False) -> dict | None:
    """Two-node thermal model of the winding over the repeated session (module docstring); None where the motor row
    lacks either thermal time constant or the thermal resistances.

    C_w·dT_w/dt = P − (T_w − T_h)/R_th1, C_h·dT_h/dt = (T_w − T_h)/R_th1 − (T_h − T_a)/R_th2, with
    C_w = τ_w/R_th1 and C_h = τ_m/R_th2 (the datasheet's winding and motor time constants), P = I²·R25·(1 +
    α(T_w − 25 °C)), I = |τ + J·N²·q̈|/(k_t·N·η) + I_0 at each sample, held over each interval (zero-order hold);
    each interval integrated exactly for the linear part (matrix exponential, scipy) with P at the interval's
    start temperature. Runs `repeat` periods, or to the periodic steady state (T_w at the period's end changing
    less than tol_K) if that comes first; returns the peak winding temperature, the periods run, whether the
    steady state was reached, and the sampled T_w of the last period (history=True: of every period, as
    (time, T_w) arrays, for a plot).
    """
    from scipy.linalg import expm

    from .drive import COPPER_ALPHA, REFERENCE_TEMPERATURE_C, drive_arrays

    m = drive.motor
    if None in (m.thermal_time_constant_winding, m.thermal_time_constant_motor, m.thermal_resistance_winding_housing,
                m.thermal_resistance_housing_ambient, m.terminal_resistance, m.torque_constant):
        return None
    A = drive_arrays([drive], assumptions=drive.assumptions)
    cpt, i0 = float(A.current_per_torque[0]), float(A.no_load_current[0])
    jn2 = float(A.reflected_inertia[0])
    r1, r2 = m.thermal_resistance_winding_housing, m.thermal_resistance_housing_ambient
    cw, ch = m.thermal_time_constant_winding / r1, m.thermal_time_constant_motor / r2
    current = np.abs(np.asarray(tau) + jn2 * np.asarray(qdd)) * cpt + i0
    dt = np.diff(np.asarray(t, float))
    # x = (T_w − T_a, T_h − T_a): x' = M x + b·P
    M = np.array([[-1 / (r1 * cw), 1 / (r1 * cw)], [1 / (r1 * ch), -1 / (r1 * ch) - 1 / (r2 * ch)]])
    b = np.array([1 / cw, 0.0])
    steps = []
    for h in np.unique(dt):  # the exact discretisation per distinct interval (few: uniform samples, holds, rests)
        big = np.zeros((3, 3))
        big[:2, :2], big[:2, 2] = M * h, b * h
        e = expm(big)
        steps.append((h, e[:2, :2], e[:2, 2]))
    table = {h: (F, g) for h, F, g in steps}
    x = np.zeros(2)
    peak, last_end, periods, steady = -math.inf, None, 0, False
    limit = repeat if max_periods is None else min(repeat, max_periods)
    trace = None
    hist_t, hist_w = [], []
    for periods in range(1, limit + 1):
        tw = np.empty(len(t))
        tw[0] = x[0]
        for k, h in enumerate(dt):
            temp = ambient_C + x[0]
            p = current[k] ** 2 * m.terminal_resistance * (1 + COPPER_ALPHA * (temp - REFERENCE_TEMPERATURE_C))
            F, g = table[h]
            x = F @ x + g * p
            tw[k + 1] = x[0]
        peak = max(peak, float(tw.max()) + ambient_C)
        trace = tw + ambient_C
        if history:
            hist_t.append(np.asarray(t, float) - t[0] + (periods - 1) * (t[-1] - t[0]))
            hist_w.append(trace)
        if last_end is not None and abs(x[0] - last_end) < tol_K:
            steady = True
            break
        last_end = x[0]
    t_max = float(A.max_winding_temperature[0])
    out = {"peak_winding_C": peak, "periods": periods, "steady": steady, "trace_C": trace, "max_winding_C": t_max,
           "within_max": bool(peak <= t_max)}
    if history:
        out["history"] = (np.concatenate(hist_t), np.concatenate(hist_w))
    return out


def session_torques(design, name: str, samples: int, timings: dict, motions: dict) -> dict:
    """Per actuated joint the peak |τ| (N·m), the RMS τ over one period (N·m) and the peak |q̇| (rad/s) of the
    design's session `name`, with the design's drive masses (`exo-opt torques DESIGN --session NAME`).
    motions: {name: MotionSpec} of the session's motions (a duration override applied), timings: {name: Timing}."""
    from .select import trapezoid_weights

    ses = design_session(design, name)
    b = session_basis(design, ses, samples, timings, motions=motions)
    masses = {a.label: a.mass_kg for a in design.actuators}
    b.check_passive(masses)
    tau = b.torques(masses)
    w = trapezoid_weights(b.traj.t)
    rows = {}
    for s in b.sites:
        x = tau[:, s.joint_index]
        rows[s.joint] = {"peak_Nm": float(np.max(np.abs(x))), "rms_Nm": float(np.sqrt(w @ (x * x))),
                         "peak_speed_rad_s": float(np.max(np.abs(b.traj.v[:, s.joint_index])))}
    return {"model": design.name, "session": ses.name, "steps": ses.describe(), "repeat": ses.repeat,
            "period_s": float(b.traj.t[-1]), "drive_masses_kg": masses, "joints": rows,
            "assumption": "RMS over one period (every repetition is the same); drive masses: the design's"}


SESSION_ASSUMPTION = ("RMS torque, RMS speed and the thermal check over one period of each session: the period's "
                      "heating is its periodic steady state only if the period is short against the motor's thermal "
                      "time constants; where a catalog row gives them, the two-node winding transient over the "
                      "repeated session is reported (winding_transient)")


def session_json(sessions, bases, result, ambient_C: float) -> dict:
    """Per session its steps, repeat and period; per joint the winding transient where the row allows it."""
    out = {}
    for ses, b in zip(sessions, bases):
        joints = {}
        for site in result.sites:
            d = result.drives.get(site.label)
            if d is None:
                continue
            j = site.joint_index
            tr = winding_transient(d, b.traj.t, b.torques(result.masses_kg)[:, j], b.traj.a[:, j], ses.repeat,
                                   ambient_C, max_periods=500)
            joints[site.joint] = None if tr is None else {k: v for k, v in tr.items() if k != "trace_C"}
        out[ses.name] = {"steps": ses.describe(), "repeat": ses.repeat, "period_s": float(b.traj.t[-1] - b.traj.t[0]),
                         "description": ses.description, "source": ses.source, "assumption": SESSION_ASSUMPTION,
                         "winding_transient": joints}
    return out
