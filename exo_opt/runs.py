"""The engines behind the commands: each takes a command's options as keywords (SI, or the unit in the name)
and returns a result object that exo_opt.serialize.to_json turns into the command's `--json` object.

exo_opt.api documents them for scripts and the command modules call them, so a script and the command line
share one code path (tests/test_cli_api_equal.py compares their JSON on every command).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .quantities import Quantity
from .errors import ExoOptError, InputError


def design_of(design):
    """A Design as given, or loaded from a built-in name / design file (exo_opt.devices.design_named)."""
    from .design import Design
    from .devices import design_named

    return design if isinstance(design, Design) else design_named(str(design))


# ---------------------------------------------------------------- motions and timing options


def motion_of(design, motion=None, motion_file=None, duration_s: float | None = None, trajectory=None, columns=None,
              filter_hz: float | None = None):
    """The motion the options name: a MotionSpec or motion name (`motion`), a motion file (JSON / TOML; `duration_s`
    stands in for a duration_s it leaves out), a recorded `trajectory` with `columns` ('joint=column,...' or a
    mapping) and `filter_hz`, else the design's first [[motions]] entry."""
    from .design import MotionSpec, motion_from_file, motion_from_recording

    if trajectory is None and (columns is not None or filter_hz is not None):
        raise InputError("columns and filter_hz apply to trajectory FILE only", 'columns', 'filter_hz', 'trajectory')
    if trajectory is not None:
        if not columns:
            raise InputError("trajectory needs columns joint=column,... (which file column is which joint)", 'trajectory', 'columns')
        return motion_from_recording(Path(trajectory), design, _columns(columns), filter_hz)
    if isinstance(motion, MotionSpec):
        return motion
    if isinstance(motion, Path) or (isinstance(motion, str) and motion.lower().endswith((".json", ".toml"))):
        motion_file, motion = motion, None  # the API's motion may be a file path
    if motion is not None:  # '' is a name (design.motion refuses it)
        return design.motion(str(motion))
    if motion_file is not None:
        return motion_from_file(Path(motion_file), design, duration_s)
    if not design.motions:
        raise InputError(f"design {design.name} has no [[motions]]; give motion_file FILE", 'motion_file')
    return design.motions[0]


def _columns(columns) -> dict[str, str]:
    if not isinstance(columns, str):
        return dict(columns)
    out = {}
    for item in columns.split(","):
        key, sep, col = (x.strip() for x in item.partition("="))
        if not sep or not key or not col:
            raise InputError(f"columns: {item!r} is not JOINT=COLUMN", 'columns')
        if key in out:
            raise InputError(f"columns: {key} is given twice", "columns")
        out[key] = col
    return out


def joint_values(text: str, design, what: str, unit: str, hi: float = math.inf) -> dict[str, float]:
    """'z4=23,z5_elbow_flexion=7.5' -> {joint name: value}; labels or joint names, each once, in (0, hi]."""
    plant = design.plant()
    labels = design.labels
    out: dict[str, float] = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        key = key.strip()
        joint = labels.get(key, key)
        if not sep or joint not in plant.joint_names:
            raise ExoOptError(f"{what}: {item!r} is not JOINT={unit} with a joint of {design.name} "
                              f"(labels {', '.join(labels) or 'none'} or joints {', '.join(plant.joint_names)})")
        if joint in out:
            raise ExoOptError(f"{what}: {key} is given twice; give each joint once")
        out[joint] = Quantity(key, lo=0.0, lo_open=True, hi=hi if math.isfinite(hi) else None, unit=unit).parse(
            value, f"{what} {key}")
    return out


def timing_for(design, motion, timing=None, max_vel_rad_s=None, max_acc_rad_s2=None, max_jerk_rad_s3=None,
               torque_limits=None, corridor_deg=None, objective=None):
    """The Timing the options ask for; None: the motion's own timing (else the cosine law).

    timing: a law's name or a Timing (then no limit may be given beside it). A limit given keeps the motion's
    own law and its other limits unless `timing` names another law. torque_limits, N·m: 'z4=23,z5=7.5' (labels or
    joint names, the others free), a {joint: N·m} mapping, or one value per joint of the plant."""
    from .motion import timing as tm
    from .motion.timing import Timing

    declared = {q.name: q for q in tm.OPTIONS}  # the keywords' own ranges (the CLI's --max-vel ... too)
    checked = {k: (v if v is None else declared[k].check(v)) for k, v in
               dict(max_vel_rad_s=max_vel_rad_s, max_acc_rad_s2=max_acc_rad_s2, max_jerk_rad_s3=max_jerk_rad_s3,
                    corridor_deg=corridor_deg).items()}
    max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3, corridor_deg = checked.values()
    given = (max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3, torque_limits, corridor_deg, objective)
    if isinstance(timing, Timing):
        if any(x is not None for x in given):
            raise ExoOptError("give the timing limits either in the Timing or as keywords, not both")
        return timing
    if timing is None and not any(x is not None for x in given):
        return None
    torque = None
    if torque_limits is not None:
        joints = design.plant().joint_names
        limits = (joint_values(torque_limits, design, "--max-tau", "N·m", tm.MAX_TORQUE_NM)
                  if isinstance(torque_limits, str) else
                  dict(torque_limits) if hasattr(torque_limits, "items") else dict(zip(joints, torque_limits)))
        torque = tuple(float(limits.get(j, math.inf)) for j in joints)
    corridor = None if corridor_deg is None else math.radians(corridor_deg)
    return tm.overlay(motion.timing, timing, max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3, torque, corridor,
                      objective)


# ---------------------------------------------------------------- torques


@dataclass(frozen=True)
class TorquesResult:
    """A torques run (`exo-opt torques`): the design and motion, the timing law used, the torque series
    (exo_opt.dynamics.TorqueSeries: t, q, v, a, tau, power) and the verified timed motion (peaks over the law's
    dense check, limits kept, drive envelope). Its JSON (`__json__`) is the `torques --json` object."""

    design: Any
    motion: Any
    exo: bool
    timing: Any  # exo_opt.motion.timing.Timing
    series: Any
    timed: Any  # exo_opt.pipeline.TimedMotion
    files_written: tuple[Path, ...] = field(default=())

    def __json__(self) -> dict:
        import numpy as np

        from .paths import repo_relative

        design, ts, tm, used, exo = self.design, self.series, self.timed, self.timing, self.exo
        lim, peaks, kinds = tm.limits, tm.peaks, design.plant(exo).joint_kinds
        return {
            "model": design.name,
            "design": repo_relative(design.path),
            "motion": self.motion.name,
            "exo": exo,
            "timing": {"kind": used.kind, "duration_s": float(ts.t[-1]),
                       **velocity_caps(lim.velocity, ts.joints, kinds),
                       "max_acceleration_rad_s2": used.max_acceleration,
                       "max_jerk_rad_s3": (finite_or_none(lim.jerk, ts.joints) if np.any(np.isfinite(lim.jerk))
                                           else None),
                       "torque_limits_Nm": None if used.torque_limits is None
                       else finite_or_none(used.torque_limits, ts.joints),
                       "corridor_deg": (None if tm.info.get("corridor_rad") is None
                                        else float(np.degrees(tm.info["corridor_rad"]))),
                       "verified_points": peaks.points,
                       "law": {k: v for k, v in tm.info.items() if k != "position_extrema"}},
            "drives": drive_facts(tm, ts),
            "joints": list(ts.joints),
            "t": ts.t, "q": ts.q, "v": ts.v, "a": ts.a, "tau": ts.tau,
            "power": ts.power,
            "peak_abs_tau": ts.by_joint(peaks.torque),
            "peak_abs_tau_at_samples": ts.by_joint(ts.peak_abs_tau),
            "peak_abs_velocity": ts.by_joint(peaks.velocity),
            "peak_abs_acceleration": ts.by_joint(peaks.acceleration),
            "peak_abs_jerk": None if peaks.jerk is None else ts.by_joint(peaks.jerk),
            "rms_tau": ts.by_joint(ts.rms_tau),
            "peak_abs_power": ts.by_joint(ts.peak_abs_power),
            "units": json_units(kinds),
            "joint_units": {j: joint_units(k) for j, k in zip(ts.joints, kinds)},
            "conventions": {"a_at_ends": "one-sided: a at t = 0 is the limit from t = 0+, at t = T from T-; toppra's "
                                         "first / last interval's constant acceleration, tau from it"},
            "sdf": repo_relative(Path(design.spec(exo).file)),
            "files_written": [str(f) for f in self.files_written],
        }


def torques_run(design, motion=None, timing=None, samples: int = 201, duration_s: float | None = None,
                exo: bool = True, *, motion_file=None, trajectory=None, columns=None, filter_hz=None, session=None,
                drives=None, parts_file=None, max_vel_rad_s=None, max_acc_rad_s2=None, max_jerk_rad_s3=None,
                torque_limits=None, objective=None, corridor_deg=None):
    """`exo-opt torques`: a TorquesResult, or with `session` the session's peak / RMS object (a dict)."""
    from .actuators.drives_file import load_drives_file
    from .motion.timing import Timing
    from .pipeline import load_parts_file, timed_torques

    design = design_of(design)
    limits = dict(max_vel_rad_s=max_vel_rad_s, max_acc_rad_s2=max_acc_rad_s2, max_jerk_rad_s3=max_jerk_rad_s3,
                  torque_limits=torque_limits, corridor_deg=corridor_deg, objective=objective)
    if session is not None:
        for name, value in (("drives", drives), ("parts_file", parts_file), ("exo", not exo),
                            ("motion", motion), ("motion_file", motion_file), ("trajectory", trajectory)):
            if value:
                raise InputError(f"{name} does not apply to session (its torques are reported as peak and RMS per "
                                 "joint over one period); drop one", name, "session")  # exo: the command's --no-exo
        return session_torques_run(design, session, samples, duration_s, timing, limits)
    motion = motion_of(design, motion, motion_file, duration_s, trajectory, columns, filter_hz)
    overrides = load_parts_file(Path(parts_file)) if parts_file else None
    drive_set = load_drives_file(Path(drives), design) if drives else None
    used = timing_for(design, motion, timing, **limits)
    result = timed_torques(design, motion, used, samples, duration_s, exo, overrides, drives=drive_set)
    return TorquesResult(design, motion, exo, used or motion.timing or Timing(), result.series, result.motion)


def session_torques_run(design, session: str, samples: int, duration_s, timing, limits: dict) -> dict:
    """`torques --session NAME`: per actuated joint the peak |τ| and the RMS τ over one period, with the design's
    drive masses (exo_opt.actuators.session.session_torques)."""
    from dataclasses import replace

    from .actuators.session import design_session, session_torques

    ses = design_session(design, session)
    names = list(dict.fromkeys(st.motion for st in ses.steps if st.kind == "motion"))
    motions = {n: design.motion(n) for n in names}
    if duration_s is not None:
        motions = {n: replace(m, duration_s=duration_s) for n, m in motions.items()}
    timings = {n: timing_for(design, m, timing, **limits) for n, m in motions.items()}
    return session_torques(design, ses.name, samples, timings, motions)


def joint_units(kind: str) -> dict[str, str]:
    """The units of q, v, a and tau for a joint of type `kind` (a prismatic joint's are linear)."""
    if kind == "prismatic":
        return {"q": "m", "v": "m/s", "a": "m/s^2", "tau": "N"}
    return {"q": "rad", "v": "rad/s", "a": "rad/s^2", "tau": "N*m"}


def json_units(kinds) -> dict[str, str]:
    """`units` of torques --json: one unit per array where every joint has the same type, else 'per joint'."""
    kinds = set(kinds)
    per = joint_units(kinds.pop()) if len(kinds) == 1 else {k: "per joint: see joint_units" for k in ("q", "v", "a", "tau")}
    return {"t": "s", **per, "power": "W"}


def velocity_caps(caps, joints, kinds) -> dict:
    """The speed caps: max_velocity_rad_s of the revolute joints, max_velocity_m_s of the prismatic ones (if any)."""
    out = {"max_velocity_rad_s": finite_or_none([c for c, k in zip(caps, kinds) if k != "prismatic"],
                                                [j for j, k in zip(joints, kinds) if k != "prismatic"])}
    if "prismatic" in kinds:
        out["max_velocity_m_s"] = finite_or_none([c for c, k in zip(caps, kinds) if k == "prismatic"],
                                                 [j for j, k in zip(joints, kinds) if k == "prismatic"])
    return out


def finite_or_none(values, joints) -> dict:
    return {j: (float(v) if math.isfinite(v) else None) for j, v in zip(joints, values)}


def drive_facts(tm, ts) -> dict | None:
    """Per driven joint: the drive, its ratings, and how close the motion comes to its envelope."""
    env = tm.limits.envelope
    if env is None:
        return None
    out = {}
    for j, (joint, d) in enumerate(zip(env.joints, env.drives)):
        if d is None:
            continue
        out[joint] = {"drive": d.drive_id, "gear_ratio": d.gear_ratio, "mass_kg": d.mass_kg,
                      "peak_torque_Nm": d.peak_torque, "stall_torque_Nm": d.stall_torque,
                      "no_load_speed_rad_s": d.no_load_speed, "speed_limit_rad_s": d.speed_limit,
                      "rotor_inertia_kg_m2": d.rotor_inertia, "reflected_inertia_kg_m2": d.reflected_inertia,
                      "envelope_Nm": env.torque_limit(ts.v)[:, j],
                      "min_envelope_margin": float(tm.peaks.torque_margin[j]),
                      "notes": list(d.notes)}
    return out


# ---------------------------------------------------------------- design check, report, sweep tasks


def sweep_task_list(design=None) -> dict:
    """`sweep [DESIGN] --list-tasks`: every sweep task, its parameters and result columns; with a design, the
    columns of the tasks that take any design are that design's (its joints and labels)."""
    from .devices import LOADER, builtin_designs, sweep_tasks
    from .sweeps import state_for

    if design is not None:
        design = str(design)
        design_of(design)  # a missing or bad design file is refused here, by name
    out = {}
    for name, task in sweep_tasks().items():
        if task.models:
            if design is not None and design not in task.models:
                continue  # a device task: it runs on its own models only
            model = task.models[0]
        else:
            model = design if design is not None else sorted(builtin_designs())[0]
        state = state_for(task, model, None if task.models else LOADER)
        out[name] = {
            "summary": task.summary, "models": list(task.models) or "any design (built-in name or design file)",
            "columns_for": model,
            "parameters": [{"name": p.name, "kind": p.kind, "help": p.help, "default": p.default,
                            "range": p.describe() if not (p.choices and p.name == "motion") else "a motion of the design",
                            **({"choices": list(p.choices)} if p.choices else {})} for p in state.parameters],
            "columns": list(state.columns),
        }
    return {"design": design, "tasks": out}


@dataclass(frozen=True)
class ReportResult:
    """A design-review folder written (`exo-opt report`): the folder, its file names, the results.json object.
    Its JSON is what `report --json` prints: the folder, its files and the sized total mass."""

    out: Path
    files: tuple[str, ...]
    results: dict

    def __json__(self) -> dict:
        return {"out": str(self.out), "files": list(self.files), "total_mass_kg": self.results["sizing"].get("total_mass_kg")}


def report_run(design, out, samples: int = 201, size_samples: int = 401) -> ReportResult:
    """Check the folder `out` (before any computing), build the design's report and write it atomically."""
    from .design_report import check_report_folder, write
    from .files import check_folder_writable

    folder = check_report_folder(out)  # its parent takes the new folder
    if folder.is_dir():  # an existing folder is swapped out: one nobody can write in (/proc, read-only) is refused now
        check_folder_writable(folder, "--out")
    written, rep = write(design_of(design), folder, samples, size_samples)
    return ReportResult(written, tuple(sorted(p.name for p in written.iterdir())), rep.results)


# ---------------------------------------------------------------- catalog list | show | drives

# list filters: beyond these no catalog part exists (the catalog's own plausibility bounds are in catalog.py)
MAX_FILTER_MASS_KG = 1000.0
MAX_FILTER_TORQUE_NM = 1e5
_MOTOR_ONLY = (("--max-winding-C", "max_winding_C"), ("--peak-current-A", "peak_current_A"),
               ("--peak-current-multiple", "peak_current_multiple"), ("--supply-V", "supply_V"))


def drive_assumptions(max_winding_C=None, peak_current_A=None, peak_current_multiple=None, supply_V=None):
    """The DriveAssumptions of the catalog's options (exo_opt.actuators.drive)."""
    from .actuators.drive import DEFAULT_PEAK_CURRENT_MULTIPLE, DriveAssumptions

    if peak_current_multiple is not None and peak_current_A is not None:
        raise InputError("give either peak_current_A or peak_current_multiple, not both", 'peak_current_A', 'peak_current_multiple')
    try:
        return DriveAssumptions(max_winding_C, peak_current_A, DEFAULT_PEAK_CURRENT_MULTIPLE
                                if peak_current_multiple is None else peak_current_multiple, supply_V)
    except ExoOptError as exc:
        raise InputError(f"{exc} (max_winding_C, peak_current_A, peak_current_multiple, supply_V)", 'max_winding_C', 'peak_current_A', 'peak_current_multiple', 'supply_V') from None


def _part_id(option: str, text: str) -> str:
    """A part id or part number as given, refused when empty (it would match nothing or anything)."""
    if not text.strip():
        raise ExoOptError(f"{option} is empty; give a part id (MM_267121) or part number (267121), "
                          "see `exo-opt catalog list`")
    return text


def _norm(text: str) -> str:
    from .actuators.sizing import normalized_name

    return normalized_name(text)


def _fnum(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


@dataclass(frozen=True)
class CatalogView:
    """What a `catalog` action found: its JSON object (`json`, printed by --json) and, for the text output, the
    drive assumptions used and the number of parts of that kind in the catalog."""

    json: dict
    assumptions: Any = None  # exo_opt.actuators.drive.DriveAssumptions
    total: int = 0

    def __json__(self) -> dict:
        return self.json


def catalog_list(kind: str = "motor", manufacturer=None, type=None, max_mass_kg=None, min_cont_torque_Nm=None,
                 catalog=None, max_winding_C=None, peak_current_A=None, peak_current_multiple=None,
                 supply_V=None) -> CatalogView:
    """`catalog list`: motors (ratings at the shaft under the drive assumptions) or gearheads, filtered."""
    import numpy as np

    from .actuators.catalog import load_catalog
    from .actuators.drive import motor_ratings

    if kind not in ("motor", "gearhead"):
        raise InputError(f"kind {kind!r}: give motor or gearhead", 'kind')
    for name, value, hi, unit in (("--max-mass-kg", max_mass_kg, MAX_FILTER_MASS_KG, "kg"),
                                  ("--min-cont-torque-Nm", min_cont_torque_Nm, MAX_FILTER_TORQUE_NM, "N·m")):
        if value is not None and not (isinstance(value, (int, float)) and 0.0 <= value <= hi):  # NaN fails too
            raise ExoOptError(f"{name} {value!r}: give a finite number of {unit} in [0, {hi:g}]")
    if kind == "gearhead":
        given = [opt for opt, value in zip((o for o, _ in _MOTOR_ONLY),
                                           (max_winding_C, peak_current_A, peak_current_multiple, supply_V))
                 if value is not None]
        if given:
            raise ExoOptError(f"{', '.join(given)}: drive assumptions for motors, which do not apply to "
                              "--kind gearhead; drop them, or list motors (--kind motor)")
    assumptions = drive_assumptions(max_winding_C, peak_current_A, peak_current_multiple, supply_V)
    cat = load_catalog(None if catalog is None else Path(catalog))
    rows = cat.motors if kind == "motor" else cat.gearheads
    if type is not None:
        types = sorted({r.type for r in rows if r.type})
        if _norm(type) not in {_norm(t) for t in types}:
            raise InputError(f"type {type!r}: the catalog's {kind}s are of the types {', '.join(types)}", 'type')
    mans = sorted({r.manufacturer for r in rows if r.manufacturer})
    if manufacturer is not None and _norm(manufacturer) not in {_norm(m) for m in mans}:
        raise InputError(f"manufacturer {manufacturer!r}: the catalog's manufacturers are {', '.join(mans)}", 'manufacturer')
    mi, gi = cat.pairs()
    if kind == "motor":
        rat = motor_ratings(rows, assumptions)
        n_gear = np.bincount(mi, minlength=len(rows))
        cont, peak, mass = rat["continuous_torque"], rat["peak_torque"], rat["mass"]
    else:
        n_gear = np.bincount(gi, minlength=len(rows))
        cont = np.array([np.nan if g.max_continuous_torque is None else g.max_continuous_torque for g in rows])
        peak = np.array([np.nan if g.max_intermittent_torque is None else g.max_intermittent_torque for g in rows])
        mass = np.array([np.nan if g.mass is None else g.mass for g in rows])
    keep = np.ones(len(rows), bool)
    if manufacturer is not None:
        keep &= np.array([_norm(r.manufacturer) == _norm(manufacturer) for r in rows])
    if type is not None:
        keep &= np.array([_norm(r.type) == _norm(type) for r in rows])
    with np.errstate(invalid="ignore"):
        if max_mass_kg is not None:
            keep &= mass <= max_mass_kg  # unknown mass (NaN) never passes a mass filter
        if min_cont_torque_Nm is not None:
            keep &= cont >= min_cont_torque_Nm
    parts = []
    for i in np.flatnonzero(keep):
        r = rows[i]
        item = {"id": r.id, "manufacturer": r.manufacturer, "part_number": r.part_number, "type": r.type,
                "mass_kg": _fnum(mass[i]), "continuous_torque_Nm": _fnum(cont[i]), "peak_torque_Nm": _fnum(peak[i])}
        if kind == "motor":
            item.update(nominal_voltage_V=r.nominal_voltage, compatible_gearheads=int(n_gear[i]),
                        max_winding_C=_fnum(rat["max_winding_C"][i]))
        else:
            item.update(ratio=r.ratio, efficiency=r.efficiency, motors_mounting=int(n_gear[i]))
        parts.append(item)
    return CatalogView({"catalog": str(cat.path), "kind": kind, "count": len(parts),
                        "assumptions": assumptions.as_dict() if kind == "motor" else None, "parts": parts},
                       assumptions, len(rows))


def catalog_show(part: str, catalog=None, max_winding_C=None, peak_current_A=None, peak_current_multiple=None,
                 supply_V=None) -> CatalogView:
    """`catalog show PART_ID`: every value of a part (id or part number) with its SI unit and source."""
    from .actuators.catalog import Motor, load_catalog, part_fields, part_kind
    from .actuators.drive import motor_ratings

    _part_id("PART_ID", part)
    assumptions = drive_assumptions(max_winding_C, peak_current_A, peak_current_multiple, supply_V)
    cat = load_catalog(None if catalog is None else Path(catalog))
    found = cat.find(part)
    if not found:
        raise ExoOptError(f"no part with id or part number {part!r} in {cat.path}; "
                          "see `exo-opt catalog list` (ids look like MM_267121, FH_2264W012BP4, EC32flat-267121)")
    mi, gi = cat.pairs()
    out = []
    for row in found:
        kind = part_kind(row)
        item = {"kind": kind, "id": row.id, "row": row.row, "name": row.name, "manufacturer": row.manufacturer,
                "part_number": row.part_number, "type": row.type, "family": row.family, "notes": row.notes,
                "fields": part_fields(row)}
        if isinstance(row, Motor):
            rat = motor_ratings([row], assumptions)
            item["compatible_gearheads"] = int((mi == cat._motor_index[row.id]).sum())
            item["derived"] = {
                "continuous_torque": {"value": _fnum(rat["continuous_torque"][0]), "unit": "N·m"},
                "peak_torque": {"value": _fnum(rat["peak_torque"][0]), "unit": "N·m"},
                "no_load_speed_at_supply": {"value": _fnum(rat["no_load_speed"][0]), "unit": "rad/s"},
                "line_torque": {"value": _fnum(rat["line_torque"][0]), "unit": "N·m"},
                "max_winding_temperature": {"value": _fnum(rat["max_winding_C"][0]), "unit": "°C"},
            }
            item["assumptions"] = assumptions.as_dict()
        elif kind == "gearhead":
            item["motors_mounting"] = int((gi == cat._gear_index[row.id]).sum())
        out.append(item)
    return CatalogView({"catalog": str(cat.path), "query": part, "parts": out}, assumptions)


def catalog_drives(motor: str, catalog=None, max_winding_C=None, peak_current_A=None, peak_current_multiple=None,
                   supply_V=None) -> CatalogView:
    """`catalog drives --motor ID`: the gearheads a motor mounts on, as drives (mass, ratio, output torques)."""
    import numpy as np

    from .actuators.catalog import Motor, load_catalog
    from .actuators.drive import RATINGS_REQUIRED, Drive, drive_arrays

    _part_id("--motor", motor)
    assumptions = drive_assumptions(max_winding_C, peak_current_A, peak_current_multiple, supply_V)
    cat = load_catalog(None if catalog is None else Path(catalog))
    motors = [r for r in cat.find(motor) if isinstance(r, Motor)]
    if not motors:
        raise InputError(f"motor {motor!r}: no motors have that id or part number in {cat.path}; "
                          "see `exo-opt catalog list`", 'motor')
    if len(motors) > 1:
        raise InputError(f"motor {motor!r} names {len(motors)} motors ({', '.join(m.id for m in motors)}); "
                          "give one id", 'motor')
    m = motors[0]
    mi, gi = cat.pairs()
    gears = [cat.gearheads[j] for j in gi[mi == cat._motor_index[m.id]]]
    rows = []
    if gears:
        arr = drive_arrays([Drive(m, g, assumptions) for g in gears], assumptions=assumptions, exclude_unknown=False)
        for k in np.argsort(arr.ratio, kind="stable"):
            missing = [c for c in RATINGS_REQUIRED if not arr.known[c][k]]
            rows.append({
                "gearhead": gears[k].id, "ratio": float(arr.ratio[k]),
                "mass_kg": _fnum(arr.mass[k]),
                "peak_torque_Nm": _fnum(arr.peak_torque[k]) if arr.known["peak_torque"][k] else None,
                "continuous_torque_Nm": _fnum(arr.continuous_torque[k]) if arr.known["rms_torque"][k] else None,
                "speed_limit_rad_s": _fnum(arr.speed_limit[k]) if arr.known["peak_speed"][k] else None,
                "reflected_inertia_kg_m2": _fnum(arr.reflected_inertia[k]) if arr.known["reflected_inertia"][k] else None,
                "efficiency": _fnum(arr.efficiency[k]),
                "usable": not missing,
                "unknown": [u.replace("rms_torque", "continuous_torque") for u in missing],
            })
    return CatalogView({"catalog": str(cat.path), "motor": m.id, "count": len(rows),
                        "assumptions": assumptions.as_dict(), "drives": rows}, assumptions)


# ---------------------------------------------------------------- sweep


@dataclass(frozen=True)
class SweepRun:
    """A `sweep` run: its JSON object (`json`) and what the text output needs besides. form: "tasks" (--list-tasks),
    "config" (a sweep config: the summary; all_failed when every point failed) or "population" (a design's peak
    torques over body mass x height; design, motion and backend for the table)."""

    json: dict
    form: str
    all_failed: bool = False
    design: Any = None
    motion: str | None = None
    backend: str | None = None

    def __json__(self) -> dict:
        return self.json


def is_sweep_config(target) -> bool:
    """Whether `target` is a sweep config (a .toml file with a [sweep] table) rather than a design."""
    import tomllib

    path = Path(target)
    if path.suffix.lower() == ".toml" and path.is_dir():
        return True  # the config reader says it is a folder
    if path.suffix.lower() != ".toml" or not path.is_file():
        return False
    try:
        return "sweep" in tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError, RecursionError):
        return True  # let the config reader name the problem


def sweep_run(target=None, workers=None, scheduler=None, out=None, resume: bool = False, progress: bool = True,
              list_tasks: bool = False, motion=None, motion_file=None, body_mass_kg=None, height_m=None, exo=None,
              samples=None, backend=None) -> SweepRun:
    """`exo-opt sweep`: --list-tasks; a sweep config (its points on a local pool or Dask, resumable CSV in `out`);
    or, given a design or any population option, the population form (peak torques over body mass x height)."""
    from .files import check_input_file

    if list_tasks:
        if target is not None and is_sweep_config(target):
            raise InputError(f"list_tasks takes a design (built-in name or design file), not the sweep config {target}", 'list_tasks')
        return SweepRun(sweep_task_list(target), "tasks")
    if not target:
        raise InputError("give a sweep config (CONFIG.toml with a [sweep] table), or list_tasks", 'list_tasks')
    if Path(target).suffix.lower() == ".toml" and not Path(target).is_file():  # missing, a folder, a loop, a device
        check_input_file(Path(target), "sweep config or design file", "give a sweep config (CONFIG.toml with a "
                                                                      "[sweep] table) or a design file")
    population = (motion, motion_file, body_mass_kg, height_m, exo, samples, backend)
    if any(v is not None for v in population) or not is_sweep_config(target):
        if out is not None or resume:
            unused = [f for f, v in (("--out", out), ("--resume", resume)) if v]
            raise InputError(f"{' and '.join(unused)} {'apply' if len(unused) > 1 else 'applies'} to a sweep config "
                              "(CONFIG.toml with a [sweep] table); the population form prints its table (use json to "
                              "keep it)", 'json')
        return population_run(target, workers, scheduler, progress, *population)
    return config_run(target, workers, scheduler, out, resume, progress)


def config_run(target, workers, scheduler, out, resume: bool, progress: bool) -> SweepRun:
    from .devices import plan_for
    from .sweeps import SweepInterrupted, run_sweep

    plan = plan_for(target)
    out = Path(out) if out is not None else Path.cwd() / "sweeps" / Path(target).stem
    try:
        outcome = run_sweep(plan, out, workers, scheduler, resume, progress=progress)
    except SweepInterrupted as exc:
        exc.kept = f"the finished rows are in {out / 'results.csv'}; "
        raise
    st, ok = outcome.stats, outcome.ok
    summary = {"task": plan.task.name, "model": plan.model, "points": len(plan.points), "ok": ok,
               "errors": outcome.finished - ok, "ran": st.done, "kept_from_earlier_run": outcome.skipped,
               "seconds": st.seconds, "points_per_s": st.done / st.seconds if st.seconds > 0 else None, "mode": st.mode,
               "workers": st.workers, "reason": st.reason, "results": str(out / "results.csv")}
    # every point failed: no result at all, so not a success (exit 1, README "Sweeps"); some failed: exit 0, counted
    all_failed = outcome.complete and len(plan.points) > 0 and ok == 0
    if all_failed:
        summary["first_error"] = next(r["error"] for r in outcome.rows if r["status"] == "error")
    return SweepRun(summary, "config", all_failed)


def population_run(target, workers, scheduler, progress: bool, motion=None, motion_file=None, body_mass_kg=None,
                   height_m=None, exo=None, samples=None, backend=None) -> SweepRun:
    """The population form: peak torques over body mass (kg) x height (m), 'START:STOP:COUNT' or lists."""
    from .sweeps.population import parse_values, population_sweep

    design = design_of(target)
    backend = backend or "process"
    if scheduler and backend != "dask":
        raise InputError("scheduler is a Dask address; add backend dask", 'scheduler', 'backend')
    if workers is not None and backend != "process":
        raise InputError(f"workers {workers} sizes a local process pool; backend {backend} "
                          f"{'runs in this process' if backend == 'serial' else 'uses the cluster workers'}: drop "
                          "workers or use backend process", 'workers', 'backend')
    if backend == "dask" and not scheduler:
        raise InputError("backend dask runs on a Dask cluster: give its address, scheduler tcp://HOST:PORT", 'backend', 'scheduler')
    spec = motion_of(design, None, motion_file) if motion_file else motion_of(design, motion)
    masses = parse_values("50:110:7" if body_mass_kg is None else body_mass_kg, "--body-mass-kg")
    heights = parse_values("1.55:1.95:5" if height_m is None else height_m, "--height-m")
    out = population_sweep(design, masses, heights, spec.name, exo is not False, samples or 201, backend, workers,
                           scheduler, motion_file=motion_file, progress=progress)
    return SweepRun(out, "population", design=design, motion=spec.name, backend=backend)


# ---------------------------------------------------------------- models


@dataclass(frozen=True)
class ModelsRun:
    """`exo-opt models`: the devices with their built-in designs and generated files (`json`), or the files
    rewritten (`write`), or the check that every generated file matches its generator (`check`)."""

    json: dict
    wrote: tuple[Path, ...] = ()

    def __json__(self) -> dict:
        return self.json


def models_run(check: bool = False, write: bool = False) -> ModelsRun:
    """The built-in designs and device models; `write` regenerates their files, `check` refuses stale ones."""
    from .devices import check_generated, devices, write_generated
    from .paths import repo_relative

    if check and write:
        raise InputError("give either check or write, not both", 'check', 'write')
    if write:
        wrote = tuple(write_generated())
        return ModelsRun({"wrote": [repo_relative(p) for p in wrote]}, wrote)
    if check:
        stale = check_generated()
        if stale:
            raise InputError(f"generated files differ from their generators: {', '.join(stale)}; "
                              "run `exo-opt models write`", 'write')
        return ModelsRun({"stale": []})
    return ModelsRun({"models": [{"name": d.name, "description": d.description, "seed": d.seed,
                                  "designs": {n: repo_relative(d.design_path(n)) for n in d.designs},
                                  "files": [repo_relative(f.path) for f in d.generated]} for d in devices().values()]})


# ---------------------------------------------------------------- animate

MODEL_SUFFIXES = (".sdf", ".urdf")
HTML_SUFFIXES = (".html", ".htm")
RECORDING_SUFFIXES = (".mot", ".sto", ".csv")  # --trajectory of a recording: filtered and timed as a recorded motion


@dataclass(frozen=True)
class AnimateRun:
    """`exo-opt animate`: the playback page written; `json` is what --json prints (file, frames, duration, size)."""

    json: dict

    def __json__(self) -> dict:
        return self.json


def animate_run(design, out, motion=None, motion_file=None, trajectory=None, columns=None, filter_hz=None,
                exo: bool = True, duration_s=None, timing=None, max_vel_rad_s=None, max_acc_rad_s2=None,
                max_jerk_rad_s3=None, torque_limits=None, objective=None, corridor_deg=None, samples=None, weld=(),
                visuals: str = "auto", camera: str = "iso", colour: str = "none") -> AnimateRun:
    """A 3-D playback of a design's motion (timed as `torques` times it) or of a model file's `trajectory`, written
    to `out` (.html, self-contained); colour="torque" colours each drive by its joint's |τ| along the motion."""
    from .files import check_output_path
    from .playback import animation_frames, camera_direction, check_trajectory, subject_context, write_playback_html

    out = check_output_path(Path(out), "--out", HTML_SUFFIXES)  # the playback is a web page
    view = camera_direction(camera)
    timing_options = dict(timing=timing, max_vel_rad_s=max_vel_rad_s, max_acc_rad_s2=max_acc_rad_s2,
                          max_jerk_rad_s3=max_jerk_rad_s3, torque_limits=torque_limits, objective=objective, corridor_deg=corridor_deg)
    timing_given = {"timing": timing, "duration_s": duration_s, "max_vel_rad_s": max_vel_rad_s,
                    "max_acc_rad_s2": max_acc_rad_s2, "max_jerk_rad_s3": max_jerk_rad_s3, "torque_limits": torque_limits,
                    "corridor_deg": corridor_deg, "samples": samples}
    given = [k for k, v in timing_given.items() if v is not None]
    recording = trajectory is not None and _recording(trajectory, columns, filter_hz)
    if trajectory is not None and given and not recording:
        raise InputError(f"{', '.join(given)} time a motion; a trajectory file is already timed", *given, "trajectory")
    model_file = _model_file(design)
    if model_file is not None:
        from .files import check_input_file

        check_input_file(model_file, "model file", "give an SDF or URDF file, a design file or a built-in design")
        if trajectory is None:
            raise InputError(f"model file {model_file}: give its motion with trajectory FILE.json, or write a design "
                              "file with [[motions]] for it (see `exo-opt design`)", 'trajectory')
        if recording:
            raise InputError(f"trajectory {Path(trajectory).name}: a recording maps its columns onto a design's "
                              "joints; give a design file (or a built-in design) instead of the model file", 'trajectory')
        if not exo:
            raise InputError("exo applies to a design with [model] file_without_exo", "exo")  # exo=False: --no-exo
        files = (model_file, tuple(("world", frame) for frame in weld), (), ())
        title, (joints, t, q) = f"{model_file.name}: {Path(trajectory).name}", read_trajectory(Path(trajectory))
        d = None
    else:
        from .playback import design_markers

        if weld:
            raise InputError("weld applies to an SDF / URDF file; a design welds its frames in its [model] table", 'weld')
        d = design_of(design)
        spec = d.spec(exo)
        files = (spec.file, tuple(("world", frame) for frame in spec.weld), spec.packages, design_markers(d, exo))
        title, (joints, t, q) = _design_motion(d, exo, motion, motion_file, trajectory, columns, filter_hz, recording,
                                               duration_s, samples, timing_options)
    joints, t, q = check_trajectory(joints, t, q)
    context = () if d is None else subject_context(d, exo)  # a human-worn design gets its subject drawn
    loads = None
    if colour == "torque":
        if d is None or trajectory is not None or not exo:
            raise InputError("colour torque needs a design's motion (not a model file, a trajectory or the arm alone (exo)): "
                              "the torques come from the design's drives and payload", "colour", "trajectory", "exo")
        loads = _torque_loads(d, motion, motion_file, duration_s, samples, timing_options, t)
    model, welds, packages, markers = files
    written = write_playback_html(model, welds, joints, t, q, out, markers, title=title, visuals=visuals,
                                  packages=packages, view_direction=view, context=context, loads=loads)
    fps, frames = animation_frames(t, q)
    return AnimateRun({"out": str(written), "model_file": str(model), "title": title, "frames": len(frames),
                       "frames_per_second": fps, "duration_s": float(t[-1] - t[0]), "bytes": written.stat().st_size})


def _model_file(design) -> Path | None:
    """design as an SDF / URDF file path, or None (a design or built-in name)."""
    if isinstance(design, (str, Path)) and Path(design).suffix.lower() in MODEL_SUFFIXES:
        return Path(design)
    return None


def _design_motion(design, exo, motion, motion_file, trajectory, columns, filter_hz, recording, duration_s, samples,
                   timing_options):
    """(title, (joint names, t, q)) of a design's motion, timed as `torques` times it, or of its timed --trajectory."""
    from .motion.timing import Timing
    from .pipeline import motion_trajectory

    who = f"{design.name}{'' if exo else ' (arm alone)'}"
    if trajectory is not None and not recording:
        return f"{who}: {Path(trajectory).name}", read_trajectory(Path(trajectory))
    spec = motion_of(design, motion, motion_file, duration_s, trajectory, columns, filter_hz)
    used = timing_for(design, spec, **timing_options)
    traj = motion_trajectory(design, spec, used, 201 if samples is None else samples, duration_s, exo)
    kind = (used or spec.timing or Timing()).kind  # as the pipeline picks it
    about = f": {spec.description}" if spec.description else ""
    return (f"{who}, {spec.name}{about}; {kind} timing, {traj.t[-1]:.3g} s",
            (design.plant(exo).joint_names, traj.t, traj.q))


def _torque_loads(design, motion, motion_file, duration_s, samples, timing_options, t) -> dict:
    """Drive label -> |τ(t)| / max |τ| of its joint along the played motion (inverse dynamics on the design)."""
    import numpy as np

    from .pipeline import torques

    spec = motion_of(design, motion, motion_file, duration_s)
    ts = torques(design, spec, timing_for(design, spec, **timing_options), 201 if samples is None else samples,
                 duration_s, True)  # as the playback times it, so its samples are the played ones
    if ts.t.shape != np.shape(t) or not np.allclose(ts.t, t):
        raise InputError("colour torque: the torques' samples differ from the played motion's", 'colour')
    out = {}
    for act in design.actuators:
        k = list(ts.joints).index(act.joint)
        peak = float(np.max(np.abs(ts.tau[:, k])))
        out[act.label] = np.abs(ts.tau[:, k]) / peak if peak > 0 else np.zeros_like(t)
    return out


def _recording(trajectory, columns, filter_hz) -> bool:
    """--trajectory names a recording (exo_opt.motion.recorded) rather than a timed JSON trajectory."""
    is_rec = Path(trajectory).suffix.lower() in RECORDING_SUFFIXES
    if not is_rec and (columns is not None or filter_hz is not None):
        raise InputError("columns and filter_hz apply to a recording (.mot, .sto or .csv), not a JSON trajectory", 'columns', 'filter_hz')
    return is_rec


def read_trajectory(path: Path):
    """(joint names, t, q) of a trajectory JSON file, checked (shapes, finite, increasing time)."""
    import json

    from .files import read_json
    from .playback import check_trajectory

    data = read_json(path, "trajectory file")
    if not isinstance(data, dict) or not all(k in data for k in ("joints", "t", "q")):
        raise InputError(f"trajectory file {path}: needs an object with 'joints', 't' (s) and 'q' (rad or m), "
                          "as `exo-opt torques ... json` writes", 'json')
    joints = data["joints"]
    if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints):
        raise ExoOptError(f"trajectory file {path}: 'joints' must be a list of joint names")
    for key in ("t", "q"):
        bad = _not_numbers(data[key])
        if bad is not _NUMBERS:
            raise ExoOptError(f"trajectory file {path}: '{key}' holds {json.dumps(bad)}: give finite numbers (s, rad "
                              "or m); null, true and false are not numbers")
    try:
        return check_trajectory(joints, data["t"], data["q"])
    except ExoOptError as exc:
        raise ExoOptError(f"trajectory file {path}: {exc}") from None


_NUMBERS = object()  # _not_numbers found nothing else


def _not_numbers(value):
    """The first item of a (nested) list that is not an int or float (booleans are not), else _NUMBERS."""
    if isinstance(value, list):
        for v in value:
            bad = _not_numbers(v)
            if bad is not _NUMBERS:
                return bad
        return _NUMBERS
    return _NUMBERS if isinstance(value, (int, float)) and not isinstance(value, bool) else value


# ---------------------------------------------------------------- study


def study_run(name: str, out=None, jobs: int | None = None, on_written=None) -> dict:
    """`exo-opt study NAME[,NAME...]|all`: run seed studies into out/<study>/ (default ./reports) on `jobs` worker
    processes; {"studies": [per study its folder, seconds, tasks and verdict counts]}. on_written(run): called as each
    report is written (the command prints a line)."""
    from .files import FolderLock, resolve_path
    from .paths import default_reports_dir
    from .report_writer import check_writable
    from .studies import current_name, studies

    known = studies()
    out = resolve_path(out or default_reports_dir(), "--out")
    if name == "all":
        names = list(known)
    else:
        asked = [current_name(n.strip()) for n in name.split(",")]
        unknown = [n for n in asked if n not in known]
        if unknown or not asked:
            raise ExoOptError(f"unknown study {', '.join(repr(n) for n in unknown) or repr(name)}; "
                              f"studies: {', '.join(known)} (several joined by commas) or 'all'")
        names = [n for n in known if n in asked]  # registry order, each once
    for n in names:  # before any computing: an unwritable --out fails now, not after minutes of work
        check_writable(out / n)
    locks = []  # one writer per report folder (a lock beside it; the kernel drops it if this process dies)
    try:
        for n in names:
            locks.append(FolderLock(out, f"--out (study {n})", f".{n}.exo-opt.lock"))
        return {"studies": _studies(names, out, jobs, on_written)}
    finally:
        for lock in locks:
            lock.release()


def _studies(names, out, jobs, on_written) -> list[dict]:
    from .progress import describe
    from .studies.runner import run_studies

    summary = []
    describe(f"exo-opt study {', '.join(names)} (0/{len(names)} written)")
    for i, run in enumerate(run_studies(names, out, jobs), start=1):  # registry order, whichever ends first
        describe(f"exo-opt study {', '.join(names)} ({i}/{len(names)} written)")
        summary.append({"study": run.name, "path": str(run.path), "seconds": run.seconds, "cpu_seconds": run.cpu_seconds,
                        "tasks": [{"task": t, "seconds": w, "cpu_seconds": c} for t, w, c in run.tasks],
                        "verdicts": verdict_counts(run.path)})
        if on_written is not None:
            on_written(run)
    return summary


def verdict_counts(report_dir: Path) -> dict[str, int]:
    """How many times each verdict appears in a report's results.json (keys named "verdict")."""
    import json
    from collections import Counter

    counts: Counter = Counter()

    def walk(x):
        if isinstance(x, dict):
            for k, v in x.items():
                if k == "verdict" and isinstance(v, str):
                    counts[v] += 1
                else:
                    walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(json.loads((Path(report_dir) / "results.json").read_text()))
    return dict(counts)
