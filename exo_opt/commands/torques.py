"""`exo-opt torques MODEL|DESIGN.toml --motion NAME`: joint torques by inverse dynamics along a timed motion."""

from __future__ import annotations

from pathlib import Path

from ..motion import timing as tm
from ..motion.timing import TIMINGS
from .common import Number, sample_count

DURATION = Number(tm.MIN_DURATION_S, tm.MAX_DURATION_S, "s")
MAX_VEL = Number(0.0, tm.MAX_VELOCITY_RAD_S, "rad/s", lo_open=True)
MAX_ACC = Number(0.0, tm.MAX_ACCELERATION_RAD_S2, "rad/s^2", lo_open=True)
MAX_JERK = Number(0.0, tm.MAX_JERK_RAD_S3, "rad/s^3", lo_open=True)


def add_arguments(p) -> None:
    p.add_argument("model", help="a design file (DESIGN.toml) or a built-in design (see `exo-opt models`)")
    from .common import MOTION_HELP

    g = p.add_mutually_exclusive_group()
    g.add_argument("--motion", help=MOTION_HELP)
    g.add_argument("--motion-file", type=Path,
                   help='JSON or TOML with the keys of a [[motions]] table: {"start_deg": {joint: deg}, '
                        '"end_deg": {...}, "duration_s": 2}')
    g.add_argument("--trajectory", type=Path,
                   help="a recorded motion: OpenSim .mot/.sto or CSV (time column and units in the header), with "
                        "--columns; filtered and differentiated as a [[motions]] file = ... (exo_opt.motion.recorded)")
    p.add_argument("--columns", default=None,
                   help="with --trajectory: joint=column pairs, 'z4=r_shoulder_elev,z5=r_elbow_flex' (actuator labels "
                        "or joint names)")
    p.add_argument("--filter-hz", type=Number(0.1, 1000.0, "Hz"), default=None,
                   help="with --trajectory: the low-pass cut-off, Hz (default 6, Winter's convention for joint angles)")
    g.add_argument("--session", help="a [[sessions]] entry of the design: peak and RMS over one period "
                                     "(exo_opt/actuators/session.py)")
    p.add_argument("--no-exo", action="store_true",
                   help="the human arm alone (the design's [model] file_without_exo)")
    add_timing_arguments(p)
    p.add_argument("--drives", type=Path, default=None,
                   help="TOML file of drives per joint, each looked up in a catalog: 'z4 = { motor = \"ID\", "
                        "gearhead = \"ID\" }' and optionally 'catalog = \"FILE.toml\"' (default: the packaged "
                        "catalog). Their masses and rotor inertias go into the model and their torque–speed "
                        "envelopes become timing limits")
    p.add_argument("--samples", type=sample_count, default=201, help="samples along the motion, 3 to 200,000")
    p.add_argument("--parts-file", type=Path, help="JSON of part mass/CoM/inertia overrides set in the Context")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    from .outputs import add_torque_outputs

    add_torque_outputs(p)  # --plot FILE.png, --csv FILE


def add_timing_arguments(p) -> None:
    """The timing options `torques`, `size` and `animate` share (--duration, --timing, --max-vel, --max-acc, --max-jerk,
    --max-tau, --corridor-deg); `timing_from_args` reads them back."""
    p.add_argument("--duration", type=DURATION, default=None,
                   help=f"motion time in s for the {tm.laws.duration_text()} timings (default: the motion's)")
    p.add_argument("--timing", choices=TIMINGS, default=None,
                   help=f"default cosine, unless the motion names its own. {tm.laws.help_text()}")
    p.add_argument("--max-vel", type=MAX_VEL, default=None,
                   help="joint speed limit, rad/s (default: the design's [limits] max_velocity_rad_s)")
    p.add_argument("--max-acc", type=MAX_ACC, default=None,
                   help=f"joint acceleration limit, rad/s^2 ({_kept('acceleration')})")
    p.add_argument("--max-jerk", type=MAX_JERK, default=None,
                   help=f"joint jerk limit, rad/s^3 ({_kept('jerk')}; optimal's default: the minimum-jerk law's peak "
                        "60·max|Δq|/T³)")
    p.add_argument("--max-tau", default=None,
                   help="joint torque limits, N·m: 'z4=23,z5=7.5' (actuator labels or joint names; others free); "
                        f"{_kept('torque')}")
    p.add_argument("--objective", choices=("effort", "jerk"), default=None,
                   help="optimal only: minimise effort ∫Στ² dt (default) or jerk ∫Σq‴² dt (human-like, Flash & Hogan) "
                        "under the same limits")
    p.add_argument("--corridor-deg", type=Number(0.0, tm.MAX_CORRIDOR_DEG, "deg", lo_open=True), default=None,
                   help="optimal only: half-width of the corridor around the straight joint path, deg (default 10)")


def _kept(kind: str) -> str:
    """'toppra, ruckig, kinopt: a constraint; cosine, minjerk: checked' from the registry (exo_opt.motion.laws)."""
    keep = [n for n, w in tm.laws.LAWS.items() if kind in w.keeps]
    refuse = [n for n, w in tm.laws.LAWS.items() if kind in w.refuses]
    check = [n for n in tm.laws.LAWS if n not in keep and n not in refuse]
    return "; ".join(part for part in (f"{', '.join(keep)}: a constraint" if keep else "",
                                       f"{', '.join(check)}: checked" if check else "",
                                       f"{', '.join(refuse)}: refused" if refuse else "") if part)


def timing_from_args(args, design, motion):
    """The Timing the options ask for (None: the motion's own timing, else the cosine law)."""
    import math

    from ..motion.timing import Timing
    from .common import parse_joint_values

    corridor_deg = args.corridor_deg
    objective = getattr(args, "objective", None)
    given = (args.max_vel, args.max_acc, args.max_jerk, args.max_tau, corridor_deg, objective)
    if args.timing is None and not any(x is not None for x in given):
        return None
    base = motion.timing or Timing()
    kind = args.timing or base.kind
    keep = kind == base.kind
    torque = None
    if args.max_tau is not None:
        limits = parse_joint_values(args.max_tau, design, "--max-tau", "N·m", tm.MAX_TORQUE_NM)
        torque = tuple(limits.get(j, math.inf) for j in design.plant().joint_names)
    elif keep:
        torque = base.torque_limits

    def pick(arg, own):
        return arg if arg is not None else (own if keep else None)

    corridor = None if corridor_deg is None else math.radians(corridor_deg)
    return Timing(kind, pick(args.max_vel, base.max_velocity), pick(args.max_acc, base.max_acceleration),
                  pick(args.max_jerk, base.max_jerk), torque, "cli", pick(corridor, base.corridor),
                  pick(objective, base.objective))


def recorded_argument(design, args):
    """The motion of --trajectory FILE --columns joint=col,... (None without --trajectory)."""
    from ..design import motion_from_recording
    from ..errors import ExoOptError

    trajectory = getattr(args, "trajectory", None)
    if trajectory is None:
        if getattr(args, "columns", None) is not None or getattr(args, "filter_hz", None) is not None:
            raise ExoOptError("--columns and --filter-hz apply to --trajectory FILE only")
        return None
    if not args.columns:
        raise ExoOptError("--trajectory needs --columns joint=column,... (which file column is which joint)")
    columns = {}
    for item in args.columns.split(","):
        key, sep, col = (x.strip() for x in item.partition("="))
        if not sep or not key or not col:
            raise ExoOptError(f"--columns: {item!r} is not JOINT=COLUMN")
        if key in columns:
            raise ExoOptError(f"--columns: {key} is given twice")
        columns[key] = col
    return motion_from_recording(trajectory, design, columns, args.filter_hz)


def joint_units(kind: str) -> dict[str, str]:
    """The units of q, v, a and tau for a joint of type `kind` (a prismatic joint's are linear)."""
    if kind == "prismatic":
        return {"q": "m", "v": "m/s", "a": "m/s^2", "tau": "N"}
    return {"q": "rad", "v": "rad/s", "a": "rad/s^2", "tau": "N*m"}


def json_units(plant) -> dict[str, str]:
    """`units` of torques --json: one unit per array where every joint has the same type, else 'per joint'."""
    kinds = set(plant.joint_kinds)
    per = joint_units(kinds.pop()) if len(kinds) == 1 else {k: "per joint: see joint_units" for k in ("q", "v", "a", "tau")}
    return {"t": "s", **per, "power": "W"}


def velocity_caps_json(caps, joints, kinds) -> dict:
    """The speed caps: max_velocity_rad_s of the revolute joints, max_velocity_m_s of the prismatic ones (if any)."""
    out = {"max_velocity_rad_s": finite_or_none([c for c, k in zip(caps, kinds) if k != "prismatic"],
                                                [j for j, k in zip(joints, kinds) if k != "prismatic"])}
    if "prismatic" in kinds:
        out["max_velocity_m_s"] = finite_or_none([c for c, k in zip(caps, kinds) if k == "prismatic"],
                                                 [j for j, k in zip(joints, kinds) if k == "prismatic"])
    return out


def finite_or_none(values, joints) -> dict:
    import numpy as np

    return {j: (float(v) if np.isfinite(v) else None) for j, v in zip(joints, values)}


def drives_json(tm, ts) -> dict | None:
    """Per driven joint: the drive, its ratings, and how close the motion comes to its envelope."""
    env = tm.limits.envelope
    if env is None:
        return None
    out = {}
    for j, (joint, d) in enumerate(zip(env.joints, env.drives)):
        if d is None:
            continue
        limit = env.torque_limit(ts.v)[:, j]
        out[joint] = {"drive": d.drive_id, "gear_ratio": d.gear_ratio, "mass_kg": d.mass_kg,
                      "peak_torque_Nm": d.peak_torque, "stall_torque_Nm": d.stall_torque,
                      "no_load_speed_rad_s": d.no_load_speed, "speed_limit_rad_s": d.speed_limit,
                      "rotor_inertia_kg_m2": d.rotor_inertia, "reflected_inertia_kg_m2": d.reflected_inertia,
                      "envelope_Nm": limit,
                      "min_envelope_margin": float(tm.peaks.torque_margin[j]),
                      "notes": list(d.notes)}
    return out


def run(args) -> int:
    import numpy as np

    from ..actuators.drives_file import load_drives_file
    from ..paths import repo_relative
    from ..pipeline import load_parts_file, timed_torques
    from ..report_writer import text_table
    from .common import design_argument, motion_argument, print_json

    from .common import check_outputs
    from .outputs import write_torque_outputs

    check_outputs(args)  # --plot / --csv paths before any computing
    design = design_argument(args.model)
    if args.session is not None:
        return session_command(args, design)
    motion = recorded_argument(design, args) or motion_argument(design, args.motion, args.motion_file, args.duration)
    overrides = load_parts_file(args.parts_file) if args.parts_file else None
    drives = load_drives_file(args.drives, design) if args.drives else None
    exo = not args.no_exo
    timing = timing_from_args(args, design, motion)
    result = timed_torques(design, motion, timing, args.samples, args.duration, exo, overrides, drives=drives)
    ts, tm = result.series, result.motion
    from ..motion.timing import Timing

    used = timing or motion.timing or Timing()
    lim = tm.limits
    peaks = tm.peaks
    written = write_torque_outputs(args, design, exo, ts, used.kind, lim)
    if args.json:
        print_json({
            "model": design.name,
            "design": repo_relative(design.path),
            "motion": motion.name,
            "exo": exo,
            "timing": {"kind": used.kind, "duration_s": float(ts.t[-1]),
                       **velocity_caps_json(lim.velocity, ts.joints, design.plant(exo).joint_kinds),
                       "max_acceleration_rad_s2": used.max_acceleration,
                       "max_jerk_rad_s3": (finite_or_none(lim.jerk, ts.joints) if np.any(np.isfinite(lim.jerk))
                                           else None),
                       "torque_limits_Nm": None if used.torque_limits is None
                       else finite_or_none(used.torque_limits, ts.joints),
                       "corridor_deg": (None if tm.info.get("corridor_rad") is None
                                        else float(np.degrees(tm.info["corridor_rad"]))),
                       "verified_points": peaks.points,
                       "law": {k: v for k, v in tm.info.items() if k != "position_extrema"}},
            "drives": drives_json(tm, ts),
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
            "units": json_units(design.plant(exo)),
            "joint_units": {j: joint_units(k) for j, k in zip(ts.joints, design.plant(exo).joint_kinds)},
            "conventions": {"a_at_ends": "one-sided: a at t = 0 is the limit from t = 0+, at t = T from T-; toppra's "
                                         "first / last interval's constant acceleration, tau from it"},
            "sdf": repo_relative(Path(design.spec(exo).file)),
            "files_written": [str(f) for f in written],
        })
        return 0
    print(f"{design.name}{'' if exo else ' (arm alone)'}, motion {motion.name}"
          f"{': ' + motion.description if motion.description else ''}; {used.kind} timing, {ts.t[-1]:.4g} s, "
          f"{len(ts.t)} samples (limits verified at {peaks.points} states)")
    kinds = design.plant(exo).joint_kinds
    rows = [(j, pk, rms, pw) for j, pk, rms, pw in zip(ts.joints, peaks.torque, ts.rms_tau, ts.peak_abs_power)]
    if "prismatic" in kinds:  # a slider's effort is a force: each row says its unit
        rows = [(f"{j} ({'N' if k == 'prismatic' else 'N·m'})", *rest) for (j, *rest), k in zip(rows, kinds)]
        heads = ["joint (unit)", "peak |tau|", "RMS tau", "peak |power| W"]
    else:
        heads = ["joint", "peak |tau| N·m", "RMS tau N·m", "peak |power| W"]
    print(text_table(heads, rows, digits=3))
    for f in written:
        print(f"wrote {f}")
    return 0


def session_command(args, design) -> int:
    """`exo-opt torques DESIGN --session NAME`: per actuated joint the peak |τ| and the RMS τ over one period, with
    the design's drive masses (no other option of torques applies but the timing options and --samples/--json)."""
    from dataclasses import replace

    from ..actuators.session import design_session, session_torques
    from ..errors import ExoOptError
    from ..report_writer import text_table
    from .common import print_json

    for flag, value in (("--drives", args.drives), ("--parts-file", getattr(args, "parts_file", None)),
                        ("--no-exo", args.no_exo), ("--plot", getattr(args, "plot", None)),
                        ("--csv", getattr(args, "csv", None))):
        if value:
            raise ExoOptError(f"{flag} does not apply to --session (a session's torques are reported as peak and RMS "
                              "per joint); drop one")
    ses = design_session(design, args.session)
    names = list(dict.fromkeys(st.motion for st in ses.steps if st.kind == "motion"))
    motions = {n: design.motion(n) for n in names}
    if args.duration is not None:
        motions = {n: replace(m, duration_s=args.duration) for n, m in motions.items()}
    timings = {n: timing_from_args(args, design, m) for n, m in motions.items()}
    obj = session_torques(design, ses.name, args.samples, timings, motions)
    if args.json:
        print_json(obj)
        return 0
    rows = obj["joints"]
    print(f"session {ses.name} of {design.name}: {ses.describe()} (period {obj['period_s']:.4g} s), drive masses as "
          "in the design")
    print(text_table(["joint", "peak |τ| N·m", "RMS τ N·m", "peak |q̇| rad/s"],
                     [(j, r["peak_Nm"], r["rms_Nm"], r["peak_speed_rad_s"]) for j, r in rows.items()], digits=4))
    return 0
