"""Parallel springs chosen together with the drives: `exo-opt size DESIGN --springs auto`.

The drive at a joint with a parallel spring supplies tau_ID - tau_spring at every sample
(exo_opt.pipeline.design_inverse_dynamics); a spring's mass rides with its joint's drive. Co-selection:

1. Continuous stage. For each spring with bounds (the design's [[springs]] bounds, or by default a zfl
   spring across every actuated revolute joint, DEFAULT_ZFL_BOUNDS), the parameters within its bounds that
   minimise the sum over the motions of the mean square of its joint's drive torque (a bounded linear
   least squares: dV/dq is linear in two coefficients for both kinds, exo_opt.springs.parallel.basis), with
   the drive and spring masses of the previous round in place; the springs as custom parts (mass from the
   stored energy, parallel.MATERIAL); then the drives sized for the spring-adjusted torques by the sizing
   engine (exo_opt.actuators.sizing.size_bases: every check sizing has); repeated (mass feedback) until the
   total settles or ROUNDS rounds.
2. Catalog stage. For each spring in turn, its NEAREST nearest catalog rows by stiffness (and "no spring"),
   each with its other parameters refitted at that stiffness, the drives re-sized, and the lightest total
   (drives + springs) kept; a row's limits and mass are the catalog's, or where a row lacks them the
   custom-spring estimate with the check listed as unverified.
3. Verification. The chosen springs go into the design; the torque bases are rebuilt on a fresh Context
   through the torque path (spring torques and limits at every sample), the drives re-sized from them
   (must be the same drives) and every check of every drive re-made at every sample (verify_drives).

Reported with the result: per spring the torque its drive must hold if the spring breaks (the joint's torque
without that spring, max over the samples) against the drive's peak torque, refused or flagged per
`spring_failure = "hold" | "flag"`, and the static equilibrium at power-off (drives unpowered and
back-driven without friction, from each motion's end pose).

A torsion spring's bounds are linear in its coefficients (parallel.fit_torsion: exact); a zfl spring's
amplitude bound k_max·r_parent,max·r_child,max is applied by scaling the fitted coefficients onto it (a
stated simplification of the bounded problem). The stages are greedy and their result depends on the order
of the springs: a good design, not a proven optimum.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

import numpy as np

from ..errors import ExoOptError
from ..springs.zfl import reuse_kinematics
from ..springs.parallel import (ParallelSpring, SpringBounds, as_custom, check_limits, deflection_and_load, fit_coefficients,
                       fit_peak_coefficients, fit_torsion, power_off_equilibrium, spring_mass_by_label, spring_torques,
                       zfl_points)

# --springs auto on a design without [[springs]]: a zfl spring across every actuated revolute joint, its
# stiffness within the packaged catalog's range (0-5 N/mm), its attachment points within 80 mm of the joint
# axis on the parent body and 250 mm on the child body (an upper arm's or forearm's length). Our defaults.
DEFAULT_ZFL_BOUNDS = SpringBounds(stiffness=(0.0, 5000.0), parent_radius_m=(0.0, 0.08), child_radius_m=(0.0, 0.25))
ROUNDS = 3
NEAREST = 2
FAILURE_MODES = ("hold", "flag")
HOLD_ATTEMPTS = 4


@dataclass(frozen=True)
class SpringFailure:
    """What the drive must hold if one spring breaks (N·m; max |torque| over the motions' samples)."""

    spring: str
    axis: str
    required_Nm: float
    peak_available_Nm: float

    @property
    def held(self) -> bool:
        return self.required_Nm <= self.peak_available_Nm * (1 + 1e-9)


@dataclass(frozen=True)
class CoSizeResult:
    """Drives and springs chosen together, with the stages that led there."""

    sizing: object  # exo_opt.actuators.sizing.SizingResult of the final drives (verified)
    springs: tuple[ParallelSpring, ...]  # the chosen springs (catalog rows; k = 0 springs dropped)
    continuous: tuple[ParallelSpring, ...]  # the continuous stage's custom springs
    continuous_total_kg: float
    drives_alone_kg: float
    history: tuple = ()  # per round / step: (stage, total kg, note)
    failures: tuple[SpringFailure, ...] = ()
    power_off: Mapping = field(default_factory=dict)  # motion -> {"q_deg": {...}, "moved_deg": {...}}
    limits: Mapping = field(default_factory=dict)  # spring -> check_limits row
    unverified: Mapping = field(default_factory=dict)  # spring -> checks its catalog row cannot make
    spring_failure: str = "flag"
    seconds: float = 0.0
    design: object = None  # the design with the chosen springs (exo_opt.design.Design)
    bases: tuple = ()  # its torque bases, rebuilt on a fresh Context (the verification's)

    @property
    def spring_mass_kg(self) -> float:
        return float(sum(s.mass_kg for s in self.springs))

    @property
    def total_mass_kg(self) -> float:
        return float(self.sizing.total_mass_kg) + self.spring_mass_kg


def candidate_springs(design) -> tuple[ParallelSpring, ...]:
    """The springs co-selection may shape: the design's springs with bounds, else DEFAULT_ZFL_BOUNDS springs."""
    with_bounds = tuple(s for s in design.springs if s.bounds is not None)
    if with_bounds:
        return with_bounds
    if design.springs:
        raise ExoOptError(f"design {design.name}: its [[springs]] give no bounds, so --springs auto has nothing to "
                          "choose; add stiffness_range_* (and the other ranges) to the springs to shape")
    model = design.plant()
    out = []
    for a in design.actuators:
        if model.joint_kinds[model.joint_index(a.joint)] != "revolute":
            continue
        j = model.plant.GetJointByName(a.joint)
        out.append(ParallelSpring(f"{a.label}_zfl", "zfl", a.joint, a.label, 0.0, parent_body=j.parent_body().name(),
                                  child_body=j.child_body().name(), bounds=DEFAULT_ZFL_BOUNDS))
    if not out:
        raise ExoOptError(f"design {design.name} has no actuated revolute joint for a parallel spring")
    return tuple(out)


def _spring_mass_torques(basis_, springs) -> np.ndarray:
    """(N, n) torque of the springs' masses at their drive sites (exact: linear in the site masses)."""
    out = np.zeros_like(basis_.base)
    for label, m in spring_mass_by_label(springs).items():
        if m:
            out += m * basis_.unit[label]
    return out


def adjusted_bases(bases, springs, model, context) -> list:
    """The torque bases with the springs' torques subtracted and their masses at the drive sites."""
    out = []
    for b in bases:
        base = b.base - spring_torques(springs, model, context, b.traj.q) + _spring_mass_torques(b, springs)
        out.append(replace(b, base=base))
    return out


def _joint_samples(bases, springs_other, model, context, joint_index: int, masses: Mapping):
    """(t, q_j, tau_j) per motion: the joint's drive torque with the drive masses and the other springs."""
    out = []
    for b in adjusted_bases(bases, springs_other, model, context):
        out.append((b.traj.t, b.traj.q[:, joint_index], b.torques(dict(masses))[:, joint_index]))
    return out


OBJECTIVES = (0.0, 0.5, 1.0)  # weights w of the peak-optimal coefficients in (1 - w) c_rms + w c_peak
# the continuous stage fits the mean square only (the thermal and RMS checks, which bind most drives); trying
# the peak and blended fits there too made the final design heavier on glowinski9 (1.748 against 1.697 kg at
# ratio <= 50: the greedy steps are path-dependent), so they are tried in the catalog stage only
CONTINUOUS_OBJECTIVES = (0.0,)
# a zfl spring's mass grows with its amplitude: the catalog stage also tries the mean-square fit scaled down
AMPLITUDE_SCALES = ()  # tried (0.8, 0.6) on glowinski9 at ratio <= 50: 3 g lighter (1.694 kg) at 4x the time


_FITTED: dict = {}  # _fitted's memo: (fit, kind, bounds' and samples' bytes) -> coefficients (read-only)
_FITTED_MAX = 128  # ~45 kB of key a fit along glowinski9's three motions


def _fitted(fit, kind: str, samples, lower, upper) -> np.ndarray:
    """fit(kind, samples, lower, upper) (parallel.fit_coefficients or fit_peak_coefficients), made once per content:
    the same numbers in, the same solver, the same coefficients out; co-selection meets the same fit again across a
    study's cases (~1 in 8 of the peak fits on glowinski9: the spring_failure = "hold" re-selections). A refusal is
    not kept (it raises again)."""
    key = (fit, kind, np.asarray(lower, dtype=float).tobytes(), np.asarray(upper, dtype=float).tobytes(),
           tuple((len(s),) + tuple(np.asarray(x, dtype=float).tobytes() for x in s) for s in samples))
    hit = _FITTED.get(key)
    if hit is None:
        hit = np.asarray(fit(kind, samples, lower, upper), dtype=float)
        hit.flags.writeable = False
        if len(_FITTED) >= _FITTED_MAX:
            _FITTED.clear()
        _FITTED[key] = hit
    return hit


def _fit(spring: ParallelSpring, samples, model, context, stiffness: float | None = None,
         w_peak: float = 0.0, scale: float = 1.0, fits: dict | None = None) -> ParallelSpring:
    """The spring's parameters within its bounds that minimise its joint's drive torque: the mean square over the
    motions (w_peak = 0: RMS and thermal), the peak (w_peak = 1: a linear program) or a blend of the two
    coefficient vectors; with `stiffness` given, only the remaining ones (neutral angle; zfl amplitude and phase).
    fits: a dict kept by a caller fitting the same `samples` several times (the blend needs both fits, which the
    pure objectives have made): each fit is made once per kind and bounds."""
    b = spring.bounds

    def once(fit, lower, upper):
        if fits is None:
            return _fitted(fit, spring.kind, samples, lower, upper)
        key = (fit, spring.kind, tuple(map(float, lower)), tuple(map(float, upper)))
        if key not in fits:
            fits[key] = _fitted(fit, spring.kind, samples, lower, upper)
        return fits[key]

    def coefficients(lower, upper):
        c = once(fit_coefficients, lower, upper) if w_peak < 1 else 0.0
        if w_peak > 0:
            c = (1 - w_peak) * c + w_peak * once(fit_peak_coefficients, lower, upper)
        return np.asarray(c, dtype=float)

    if spring.kind == "torsion":
        k_range = b.stiffness if stiffness is None else (stiffness, stiffness)
        k, theta0 = fit_torsion(samples, k_range, b.neutral_rad, w_peak)
        return replace(spring, stiffness=k, neutral_rad=theta0)
    k_max = b.stiffness[1] if stiffness is None else stiffness
    a_max = k_max * b.parent_radius_m[1] * b.child_radius_m[1]
    c = scale * coefficients((-a_max, -a_max), (a_max, a_max))
    amplitude = float(np.hypot(*c))
    if amplitude > a_max:
        c = c * (a_max / amplitude)
        amplitude = a_max
    beta = float(np.arctan2(c[1], c[0]))
    if amplitude <= 1e-12:
        return replace(spring, stiffness=0.0, parent_point_m=(0.0, 0.0, 0.0), child_point_m=(0.0, 0.0, 0.0))
    if stiffness is None:  # the least stiffness that reaches the amplitude within the radii: the least force
        k = max(amplitude / (b.parent_radius_m[1] * b.child_radius_m[1]), b.stiffness[0])
    else:
        k = stiffness
    ra, rb = _radii(amplitude / k, b)
    P, pa, C, pb = zfl_points(model, context, spring.joint, k, amplitude, beta, r_parent=ra)
    return replace(spring, stiffness=float(k), parent_body=P, parent_point_m=pa, child_body=C, child_point_m=pb)


def _radii(product: float, b: SpringBounds) -> tuple[float, float]:
    """Parent and child radii with ra·rb = product within the bounds, as equal as the bounds allow (the least
    extension for that product)."""
    (a_lo, a_hi), (b_lo, b_hi) = b.parent_radius_m, b.child_radius_m
    r = math.sqrt(product)
    ra = min(max(r, a_lo, product / b_hi if b_hi > 0 else a_lo), a_hi)
    rb = product / ra if ra > 0 else 0.0
    if not (b_lo - 1e-12 <= rb <= b_hi + 1e-12):
        raise ExoOptError(f"no attachment radii give {product:.4g} m² within the bounds {b.parent_radius_m} m, "
                          f"{b.child_radius_m} m")
    return ra, rb


def _largest_deflection(spring, bases, model, context) -> float:
    return max(float(np.max(deflection_and_load(spring, model, context, b.traj.q)[0])) for b in bases)


def _custom(spring, bases, model, context) -> ParallelSpring:
    if spring.stiffness == 0.0:
        return replace(spring, mass_kg=0.0, part="none")
    return as_custom(spring, _largest_deflection(spring, bases, model, context))


def _from_row(spring, row, bases, model, context, stated=(math.inf, math.inf)) -> tuple[ParallelSpring, tuple[str, ...]]:
    """The spring made of a catalog row: its rate (already fitted), its limits where the row gives them (the
    design's stated limits where tighter or where the row has none), its mass where the row gives it, else the
    custom estimate; what neither gives is listed as unverified."""
    custom = as_custom(spring, _largest_deflection(spring, bases, model, context))
    row_d = math.inf if row.max_deflection is None else row.max_deflection
    row_l = math.inf if row.max_load is None else row.max_load
    s = replace(spring, part=row.id, source=row.source,
                mass_kg=row.mass_kg if row.mass_kg is not None else custom.mass_kg,
                max_deflection=min(row_d, stated[0]), max_load=min(row_l, stated[1]))
    missing = []
    if not math.isfinite(s.max_deflection):
        missing.append("max deflection (not in the catalog row nor the design)")
    if not math.isfinite(s.max_load):
        missing.append("max load (not in the catalog row nor the design)")
    if row.mass_kg is None:
        missing.append("mass (not in the catalog row: custom-spring estimate used)")
    return s, tuple(missing)


def _size(drive_sets, bases, springs, model, context, mode, ambient_C):
    from .sizing import size_bases

    res = size_bases(drive_sets, adjusted_bases(bases, springs, model, context), mode, 1, ambient_C, count=False)
    return res, float(res.total_mass_kg) + float(sum(s.mass_kg for s in springs))


def co_size(design, motions, drive_sets, bases, rows=(), mode: str = "sequential", ambient_C: float = 25.0,
            spring_failure: str = "flag", candidates: Sequence[ParallelSpring] | None = None,
            catalog_stage: bool = True, rounds: int = ROUNDS) -> CoSizeResult:
    """Drives and parallel springs of least total mass (`_co_size`); with spring_failure = "hold", a drive must
    also hold its joint if its spring breaks: where one cannot, that joint's drives are narrowed to those whose
    peak output torque covers the torque without the spring, and co-selection runs again (the torque depends on
    the masses chosen, so up to HOLD_ATTEMPTS times); refused, naming the joint and torque, when none can."""
    if spring_failure not in FAILURE_MODES:
        raise ExoOptError(f"spring_failure {spring_failure!r}: use hold or flag")
    first = _first_co_size(design, motions, drive_sets, bases, rows, mode, ambient_C, spring_failure, candidates,
                           catalog_stage, rounds)
    r, need = first, {}
    for attempt in range(HOLD_ATTEMPTS):
        bad = [f for f in r.failures if not f.held]
        if not bad or spring_failure == "flag":
            return replace(r, drives_alone_kg=first.drives_alone_kg,
                           history=r.history if r is first else first.history[:1] + r.history[1:])
        for f in bad:
            need[f.axis] = max(need.get(f.axis, 0.0), f.required_Nm)
        sets = dict(drive_sets.sets)
        for axis, tau in need.items():
            keep = np.flatnonzero(drive_sets.sets[axis].peak_torque >= tau * (1 + 1e-9))
            if len(keep) == 0:
                raise ExoOptError(f"spring_failure = \"hold\": if its spring breaks the drive at {axis} must hold "
                                  f"{tau:.4g} N·m, more than any drive of the catalog offers; choose spring_failure = "
                                  "\"flag\" to accept the risk, or lighten the arm")
            sets[axis] = drive_sets.sets[axis].subset(keep)
        try:
            r = _co_size(design, motions, replace(drive_sets, sets=sets), bases, rows, mode, ambient_C,
                         spring_failure, candidates, catalog_stage, rounds)
        except ExoOptError as exc:
            raise ExoOptError(f"spring_failure = \"hold\" (drives at {', '.join(need)} must hold "
                              f"{', '.join(f'{t:.4g}' for t in need.values())} N·m without their springs): {exc}") from None
    f = next(f for f in r.failures if not f.held)
    raise ExoOptError(f"spring_failure = \"hold\": if spring {f.spring} breaks, the drive at {f.axis} must hold "
                      f"{f.required_Nm:.4g} N·m but its peak torque is {f.peak_available_Nm:.4g} N·m after "
                      f"{HOLD_ATTEMPTS} re-selections; choose spring_failure = \"flag\" to accept it")


_FIRST: list = []  # the last few (inputs, result) of _first_co_size


def _first_co_size(design, motions, drive_sets, bases, rows, mode, ambient_C, spring_failure, candidates, catalog_stage,
                   rounds) -> CoSizeResult:
    """co_size's first co-selection: `_co_size`, reused when the same inputs (the same objects) come again with the
    other spring_failure (the first co-selection does not depend on it: it only decides what happens after), as a
    study asking for "flag" and then "hold" on the same case does (issue 24)."""
    inputs = (design, tuple(motions), drive_sets, tuple(bases), rows, candidates)
    values = (mode, float(ambient_C), bool(catalog_stage), int(rounds))
    for old_inputs, old_values, r in _FIRST:
        if (old_values == values and len(old_inputs[1]) == len(inputs[1]) and len(old_inputs[3]) == len(inputs[3])
                and all(a is b for a, b in zip(old_inputs[:1] + old_inputs[2:3] + old_inputs[4:],
                                                 inputs[:1] + inputs[2:3] + inputs[4:]))
                and all(a is b for a, b in zip(old_inputs[1], inputs[1]))
                and all(a is b for a, b in zip(old_inputs[3], inputs[3]))):
            return replace(r, spring_failure=spring_failure)
    r = _co_size(design, motions, drive_sets, bases, rows, mode, ambient_C, spring_failure, candidates, catalog_stage,
                 rounds)
    _FIRST.append((inputs, values, r))
    del _FIRST[:-4]
    return r


def _co_size(design, motions, drive_sets, bases, rows=(), mode: str = "sequential", ambient_C: float = 25.0,
             spring_failure: str = "flag", candidates: Sequence[ParallelSpring] | None = None,
             catalog_stage: bool = True, rounds: int = ROUNDS) -> CoSizeResult:
    """Drives and parallel springs of least total mass (module docstring). bases: the design's torque bases
    (exo_opt.actuators.sizing.build_bases of the design; rebuilt here without the springs to shape where those
    are the design's own [[springs]], whose stated limits and mass bound the part chosen); rows: spring catalog
    rows (exo_opt.springs.catalog); candidates: the springs to shape (default candidate_springs(design));
    rounds: continuous rounds (1: each spring fitted once to the drives-alone torques, no mass feedback into the
    springs, as a one-joint-at-a-time tool such as CORDS does); catalog_stage False: keep the continuous stage's
    custom springs."""
    from .sizing import size_bases

    if spring_failure not in FAILURE_MODES:
        raise ExoOptError(f"spring_failure {spring_failure!r}: use hold or flag")
    t0 = time.perf_counter()
    model = design.plant()
    context = model.new_context()
    with reuse_kinematics(context):  # the context is only read here: spring kinematics along each motion once
        cands = list(candidate_springs(design) if candidates is None else candidates)
        fixed = tuple(s for s in design.springs if s.bounds is None)
        if fixed:  # the bases carry the fixed springs' torques and masses (design_inverse_dynamics)
            cands = [s for s in cands if s.name not in {f.name for f in fixed}]
        if any(s.bounds is not None for s in design.springs):  # bases made with the springs to shape as written:
            from .sizing import build_bases      # rebuild them without those (same timings and samples)

            bases = build_bases(replace(design, springs=fixed), [b.motion for b in bases], len(bases[0].traj.t),
                                {b.motion: b.timing for b in bases})
        alone = size_bases(drive_sets, bases, mode, 1, ambient_C, count=False)
        history = [("drives alone", float(alone.total_mass_kg), "")]
        masses = dict(alone.masses_kg)
        springs = [replace(s, stiffness=0.0) for s in cands]
        best_total, best = math.inf, None
        for round_ in range(1, rounds + 1):
            total, res = math.inf, None
            for i, s in enumerate(springs):  # each spring in turn: the objective (RMS, peak, blend) sizing likes best
                others = springs[:i] + springs[i + 1:]
                samples = _joint_samples(bases, others, model, context, model.joint_index(s.joint), masses)
                trials = []
                for w in CONTINUOUS_OBJECTIVES:
                    cand = _custom(_fit(s, samples, model, context, w_peak=w), bases, model, context)
                    trial = others[:i] + [cand] + others[i:]
                    try:
                        r_, t_ = _size(drive_sets, bases, trial, model, context, mode, ambient_C)
                    except ExoOptError:
                        continue
                    trials.append((t_, w, cand, r_))
                if not trials:
                    raise ExoOptError(f"co-selection, continuous stage round {round_}: no spring at {s.label} leaves a "
                                      "feasible set of drives")
                total, _, springs[i], res = min(trials, key=lambda x: (x[0], x[1]))
            history.append((f"continuous round {round_}", total, ", ".join(
                f"{s.name} {s.stiffness:.4g} {s.units[0]}" for s in springs if s.stiffness)))
            masses = dict(res.masses_kg)
            if total < best_total - 1e-9:
                best_total, best = total, (list(springs), res)
            else:
                break
        continuous, cont_total = tuple(best[0]), best_total
        springs = list(best[0])
        if total > best_total:  # the last round was worse: refit from the best round's masses
            masses = dict(best[1].masses_kg)
        unverified: dict = {}
        stated = {c.name: (c.max_deflection, c.max_load) for c in cands}
        if catalog_stage:
            springs, unverified, steps = _catalog_stage(drive_sets, bases, springs, rows, model, context, mode,
                                                        ambient_C, masses, stated)
            history += steps
        chosen = tuple(s for s in springs if s.stiffness > 0)
        selected, _ = _size(drive_sets, bases, springs, model, context, mode, ambient_C)
        final = replace(design, springs=fixed + chosen)
        result, limits, failures, power_off, fresh = verify(final, motions, drive_sets, bases, mode, ambient_C,
                                                            spring_failure)
        differ = [a for a in result.selections
                  if result.selections[a].best.drive_id != selected.selections[a].best.drive_id]
        history.append(("verification", float(result.total_mass_kg) + sum(s.mass_kg for s in chosen),
                        "re-sized on the fresh bases: the same drives" if not differ else
                        f"re-sized on the fresh bases: other drives at {', '.join(differ)} (reported: the fresh ones)"))
        return CoSizeResult(result, chosen, continuous, cont_total, float(alone.total_mass_kg), tuple(history),
                            failures, power_off, limits, {s.name: unverified.get(s.name, ()) for s in chosen},
                            spring_failure, time.perf_counter() - t0, final, tuple(fresh))


def _catalog_stage(drive_sets, bases, springs, rows, model, context, mode, ambient_C, masses, stated=None,
                   passes: int = 1):
    """Each spring in turn: its nearest catalog rows (and none), refitted and re-sized; the lightest kept.
    Repeated over the springs (coordinate descent) until a pass changes nothing or `passes` passes. stated:
    spring -> (max deflection, max load) the design states for that spring (inf: none), kept as limits."""
    from ..springs.catalog import nearest_rows

    springs = list(springs)
    targets = {s.name: s.stiffness for s in springs}  # the continuous stage's rates: where to look in the catalog
    missing: dict = {}
    steps = []
    incumbent = math.inf
    for pass_ in range(1, passes + 1):
        changed = False
        for i, s in enumerate(springs):
            others = springs[:i] + springs[i + 1:]
            options = [(replace(s, stiffness=0.0, mass_kg=0.0, part="none"), ())]
            if targets[s.name] > 0:
                samples = _joint_samples(bases, others, model, context, model.joint_index(s.joint), masses)
                fits: dict = {}  # these samples' fits by kind and bounds: each objective's made once
                for row in nearest_rows(rows, s.kind, targets[s.name], NEAREST):
                    for w, scale in [(w, 1.0) for w in OBJECTIVES] + [(0.0, x) for x in AMPLITUDE_SCALES]:
                        try:
                            fitted = _fit(replace(s, stiffness=targets[s.name]), samples, model, context,
                                          stiffness=row.stiffness, w_peak=w, scale=scale, fits=fits)
                        except ExoOptError:
                            continue  # the row's rate cannot be mounted within the bounds
                        if fitted.stiffness > 0:
                            options.append(_from_row(fitted, row, bases, model, context,
                                                     (stated or {}).get(s.name, (math.inf, math.inf))))
            best = None
            sized: dict = {}  # (torque along the motions, mass) -> sizing: rows whose refit gives the same spring
            for cand, miss in options:  # torque and mass (zfl at equal radii: E = 2A whatever the rate) size once
                trial = others[:i] + [cand] + others[i:]
                try:
                    for b in bases:
                        check_limits([cand], model, context, b.traj.q, f"motion {b.motion}")
                    key = (round(cand.mass_kg, 12), *(tuple(np.round(spring_torques([cand], model, context, b.traj.q)[
                        :, model.joint_index(cand.joint)], 10)) for b in bases))
                    if key not in sized:
                        sized[key] = _size(drive_sets, bases, trial, model, context, mode, ambient_C)
                    res, total = sized[key]
                except ExoOptError as exc:
                    steps.append((f"catalog pass {pass_} {s.name}", math.nan, f"{cand.part}: refused ({exc})"))
                    continue
                steps.append((f"catalog pass {pass_} {s.name}", total, cand.part))
                if best is None or total < best[0] - 1e-9:
                    best = (total, cand, miss, res)
            if best is None:
                raise ExoOptError(f"co-selection: no catalog spring (nor none) at {s.label} gives a feasible design")
            if pass_ > 1 and best[0] >= incumbent - 1e-9:
                continue  # no better than what this spring has: keep it
            changed = changed or best[1] != s
            incumbent = best[0]
            springs[i] = best[1]
            missing[best[1].name] = best[2]
            masses = dict(best[3].masses_kg)
        if not changed:
            break
    return springs, missing, steps


def verify(final, motions, drive_sets, bases, mode, ambient_C, spring_failure):
    """Rebuild the bases of the design with its chosen springs on a fresh Context (spring torques and limits at
    every sample through the torque path), size from them (the same drives as co-selection must come out),
    re-make every drive check at every sample, then the spring-failure and power-off facts."""
    from .sizing import build_bases, size_bases
    from .sizing_loop import verify_drives
    from ..pipeline import set_drive_masses

    timing = {b.motion: b.timing for b in bases}
    fresh = build_bases(final, [m for m in motions], len(bases[0].traj.t), timing)
    result = size_bases(drive_sets, fresh, mode, 1, ambient_C, count=False)
    verify_drives(final, result, [(b.motion, b.traj) for b in fresh], ambient_C)
    model = final.plant()
    ctx = model.new_context()
    from .sizing import feedback_mass

    sites = {s.label: s for s in result.sites}
    set_drive_masses(final, model.plant, ctx, {a: feedback_mass(sites[a], result.selections[a].best)
                                               for a in result.drives})
    # the Context's parameters are only read from here on (power_off_equilibrium sets positions only): the spring
    # kinematics along each motion are built once for the limits, the failure torques and the power-off poses
    with reuse_kinematics(ctx):
        limits = {}
        for b in fresh:
            for name, row in check_limits(final.springs, model, ctx, b.traj.q, f"motion {b.motion}").items():
                old = limits.get(name)
                limits[name] = row if old is None else {k: (max(old[k], row[k]) if k.startswith("max") else
                                                            (None if row[k] is None else min(old[k], row[k])))
                                                        for k in row}
        failures = []
        for s in final.springs:
            j = model.joint_index(s.joint)
            tau_s = [spring_torques([s], model, ctx, b.traj.q)[:, j] for b in fresh]
            # the drive torque at the spring's joint with every spring but this one: the torque along the motion
            # plus the broken spring's own torque
            need = max(float(np.max(np.abs(b.torques(dict(result.masses_kg))[:, j] + ts))) for b, ts in zip(fresh, tau_s))
            avail = float(result.selections[s.label].best.peak_available_Nm)
            failures.append(SpringFailure(s.name, s.label, need, avail))
        power_off = {}
        for m in motions:
            from ..pipeline import endpoints

            _, q1 = endpoints(model, m)
            eq = power_off_equilibrium(final.springs, model, ctx, q1)
            power_off[m.name] = {"q_deg": {j: float(np.degrees(x)) for j, x in zip(model.joint_names, eq["q"])},
                                 "moved_deg": {j: float(np.degrees(x)) for j, x in zip(model.joint_names, eq["moved_rad"])},
                                 "potential_drop_J": eq["potential_drop_J"]}
    return result, limits, tuple(failures), power_off, fresh


def cosize_json(r: CoSizeResult) -> dict:
    """The `springs` object of `exo-opt size --springs auto --json`."""
    from ..springs.parallel import spring_facts

    def spring_json(s: ParallelSpring) -> dict:
        return spring_facts(s, source=s.source)

    return {
        "springs": [dict(spring_json(s), along_motions=r.limits.get(s.name), unverified=list(r.unverified.get(s.name, ())))
                    for s in r.springs],
        "continuous": [spring_json(s) for s in r.continuous if s.stiffness > 0],
        "continuous_total_kg": r.continuous_total_kg,
        "drives_alone_kg": r.drives_alone_kg, "drive_mass_kg": float(r.sizing.total_mass_kg),
        "spring_mass_kg": r.spring_mass_kg, "total_mass_kg": r.total_mass_kg,
        "spring_failure": r.spring_failure,
        "failure_holding": [{"spring": f.spring, "axis": f.axis, "required_Nm": f.required_Nm,
                             "peak_available_Nm": f.peak_available_Nm, "held": f.held} for f in r.failures],
        "power_off": dict(r.power_off),
        "history": [{"stage": a, "total_kg": (None if not math.isfinite(b) else b), "note": c} for a, b, c in r.history],
        "seconds": r.seconds,
        "verified": "bases rebuilt with the chosen springs on a fresh Context; drives re-sized from them and every "
                    "drive check re-made at every sample; spring limits checked at every sample",
    }


def print_springs(j: dict) -> None:
    """The readable part of `size --springs auto`: the springs, their loads, failure holding, power-off."""
    from ..report_writer import text_table

    print("\nparallel springs chosen with the drives (zfl: zero-free-length extension spring across the joint):")
    rows = []
    for s in j["springs"]:
        along = s.get("along_motions") or {}
        rows.append((s["axis"], s["kind"], s["part"], s["stiffness"] / (1e3 if s["kind"] == "zfl" else 1.0),
                     "N/mm" if s["kind"] == "zfl" else "N·m/rad", s["mass_kg"], along.get("max_deflection"),
                     along.get("max_load"), "; ".join(s["unverified"]) or "—"))
    print(text_table(["joint", "kind", "part", "rate", "unit", "kg", "max defl (m|rad)", "max load (N|N·m)",
                      "unverified"], rows, digits=4))
    print(f"drives {j['drive_mass_kg']:.4g} kg + springs {j['spring_mass_kg']:.4g} kg = {j['total_mass_kg']:.4g} kg "
          f"(drives alone {j['drives_alone_kg']:.4g} kg; continuous custom springs {j['continuous_total_kg']:.4g} kg)")
    for f in j["failure_holding"]:
        state = "held" if f["held"] else ("REFUSED" if j["spring_failure"] == "hold" else "FLAG: not held")
        print(f"if {f['spring']} breaks: {f['axis']} must hold {f['required_Nm']:.4g} N·m, its drive's peak is "
              f"{f['peak_available_Nm']:.4g} N·m: {state}")
    for m, p in j["power_off"].items():
        moved = {k: v for k, v in p["moved_deg"].items() if v > 0.5}
        print(f"power-off from the end of {m}: " + (", ".join(f"{k} moves {v:.3g} deg to {p['q_deg'][k]:.4g} deg"
                                                              for k, v in moved.items()) or "stays (within 0.5 deg)"))
    print(f"verified: {j['verified']}")
