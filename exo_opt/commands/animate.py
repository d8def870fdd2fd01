"""`exo-opt animate MODEL|DESIGN.toml --motion NAME --out FILE.html`: 3-D playback, offline in a browser.

MODEL is a built-in design (see `exo-opt models`) or a design file: its motion is timed as
`exo-opt torques` times it, and its drives and payload are drawn. A bare SDF / URDF file plays a
`--trajectory FILE.json` (the `exo-opt torques --json` output: joints, t, q in SI units). The
engine is exo_opt.playback; this module only parses arguments and picks the trajectory.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExoOptError
from .common import Number, sample_count

MODEL_SUFFIXES = (".sdf", ".urdf")
TIMING_OPTIONS = ("timing", "duration", "max_vel", "max_acc", "max_jerk", "max_tau", "corridor_deg", "samples")
HTML_SUFFIXES = (".html", ".htm")
RECORDING_SUFFIXES = (".mot", ".sto", ".csv")  # --trajectory of a recording: filtered and timed as a recorded motion


def add_arguments(p) -> None:
    p.add_argument("model", help="a design file (DESIGN.toml), a built-in design (see `exo-opt models`), "
                                 "or an SDF / URDF file with --trajectory")
    from .common import MOTION_HELP

    g = p.add_mutually_exclusive_group()
    g.add_argument("--motion", help=MOTION_HELP)
    g.add_argument("--motion-file", type=Path, help="JSON or TOML with the keys of a [[motions]] table")
    g.add_argument("--trajectory", type=Path,
                   help='JSON {"joints": [...], "t": [s], "q": [[rad or m per joint]]}, e.g. `exo-opt torques ... --json`; '
                        'or a recording (.mot/.sto/.csv) of a design with --columns, as `exo-opt torques --trajectory`')
    p.add_argument("--columns", default=None,
                   help="with a recording as --trajectory: joint=column pairs, 'z4=r_shoulder_elev,z5=r_elbow_flex'")
    p.add_argument("--filter-hz", type=Number(0.1, 1000.0, "Hz"), default=None,
                   help="with a recording as --trajectory: the low-pass cut-off, Hz (default 6)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.html",
                   help="the HTML file to write (.html; self-contained, plays offline)")
    p.add_argument("--no-exo", action="store_true", help="the human arm alone (the design's [model] file_without_exo)")
    from .common import add_timing_arguments

    add_timing_arguments(p)  # every timing law and limit `exo-opt torques` takes, defined once
    p.add_argument("--samples", type=sample_count, default=None, help="samples along the motion, 3 to 200,000 (default: 201)")
    p.add_argument("--weld", action="append", default=[], metavar="FRAME",
                   help="an SDF / URDF file: weld this frame to the world (repeatable), e.g. base_link")
    p.add_argument("--visuals", choices=("auto", "model", "generated", "both", "none"), default="auto",
                   help="what to draw besides the drives, springs and payload: auto = the model's own visual geometry, "
                        "or generated links / joint axes / mass spheres if it has none; model; generated; both; none")
    p.add_argument("--camera", default="iso", metavar="VIEW",
                   help="where the camera looks from: iso (isometric), front, side, back, top, or AZ,EL in degrees "
                        "(azimuth from +x toward +y, elevation above the floor, e.g. 45,30); it frames the motion's "
                        "bounding box")
    p.add_argument("--colour", choices=("none", "torque"), default="none",
                   help="torque: colour each drive by its joint's |τ| along the motion, green (0) to red (the motion's "
                        "peak |τ| at that joint); a design's motion only")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args) -> int:
    from ..files import check_output_path
    from ..playback import animation_frames, camera_direction, check_trajectory, write_playback_html
    from .common import print_json

    out = check_output_path(args.out, "--out", HTML_SUFFIXES)  # the playback is a web page
    view = camera_direction(args.camera)
    given = [f"--{k.replace('_', '-')}" for k in TIMING_OPTIONS if getattr(args, k) is not None]
    if args.trajectory is not None and given and not _recording(args):
        raise ExoOptError(f"{', '.join(given)} time a motion; a --trajectory file is already timed")
    model_file, weld, packages, markers, title, (joints, t, q) = resolve(args)
    joints, t, q = check_trajectory(joints, t, q)
    context = ()
    if Path(args.model).suffix.lower() not in MODEL_SUFFIXES:  # a design: a human-worn one gets its subject drawn
        from ..playback import subject_context
        from .common import design_argument

        context = subject_context(design_argument(args.model), not args.no_exo)
    loads = None
    if args.colour == "torque":
        loads = torque_loads(args, joints, t, q)
    written = write_playback_html(model_file, weld, joints, t, q, out, markers, title=title, visuals=args.visuals,
                                  packages=packages, view_direction=view, context=context, loads=loads)
    fps, frames = animation_frames(t, q)
    summary = {"out": str(written), "model_file": str(model_file), "title": title, "frames": len(frames),
               "frames_per_second": fps, "duration_s": float(t[-1] - t[0]), "bytes": written.stat().st_size}
    if args.json:
        print_json(summary)
    else:
        print(f"wrote {written} ({summary['frames']} frames at {fps:.4g} frames/s, {summary['duration_s']:.4g} s, "
              f"{summary['bytes'] / 1e6:.2f} MB): open it in a browser, no server needed")
    return 0


def torque_loads(args, joints, t, q) -> dict:
    """Drive label -> |τ(t)| / max |τ| of its joint along the played motion (inverse dynamics on the design)."""
    import numpy as np

    if Path(args.model).suffix.lower() in MODEL_SUFFIXES or args.trajectory is not None or args.no_exo:
        raise ExoOptError("--colour torque needs a design's motion (not a model file, a --trajectory or --no-exo): "
                          "the torques come from the design's drives and payload")
    from ..pipeline import torques
    from .common import design_argument, motion_argument
    from .common import timing_from_args

    design = design_argument(args.model)
    motion = motion_argument(design, args.motion, args.motion_file, args.duration)
    ts = torques(design, motion, timing_from_args(args, design, motion), 201 if args.samples is None else args.samples,
                 args.duration, True)  # as resolve() times it, so its samples are the played ones
    if ts.t.shape != np.shape(t) or not np.allclose(ts.t, t):
        raise ExoOptError("--colour torque: the torques' samples differ from the played motion's")
    tau = ts.tau
    out = {}
    for act in design.actuators:
        k = list(ts.joints).index(act.joint)
        peak = float(np.max(np.abs(tau[:, k])))
        out[act.label] = np.abs(tau[:, k]) / peak if peak > 0 else np.zeros_like(t)
    return out


def resolve(args):
    """(model file, welds, packages, markers, title, (joint names, t, q)) of the command line."""
    path = Path(args.model)
    if path.suffix.lower() in MODEL_SUFFIXES:
        from ..files import check_input_file

        check_input_file(path, "model file", "give an SDF or URDF file, a design file or a built-in design")
        if args.trajectory is None:
            raise ExoOptError(f"model file {path}: give its motion with --trajectory FILE.json, or write a design "
                              "file with [[motions]] for it (see `exo-opt design`)")
        if _recording(args):
            raise ExoOptError(f"--trajectory {args.trajectory.name}: a recording maps its columns onto a design's "
                              "joints; give a design file (or a built-in design) instead of the model file")
        if args.no_exo:
            raise ExoOptError("--no-exo applies to a design with [model] file_without_exo")
        weld = tuple(("world", frame) for frame in args.weld)
        return path, weld, (), (), f"{path.name}: {args.trajectory.name}", read_trajectory(args.trajectory)
    from ..motion.timing import Timing
    from ..pipeline import motion_trajectory
    from ..playback import design_markers
    from .common import design_argument, motion_argument
    from .common import timing_from_args

    if args.weld:
        raise ExoOptError("--weld applies to an SDF / URDF file; a design welds its frames in [model] weld")
    design = design_argument(args.model)
    exo = not args.no_exo
    spec = design.spec(exo)
    files = (spec.file, tuple(("world", frame) for frame in spec.weld), spec.packages, design_markers(design, exo))
    who = f"{design.name}{'' if exo else ' (arm alone)'}"
    if args.trajectory is not None and not _recording(args):
        return (*files, f"{who}: {args.trajectory.name}", read_trajectory(args.trajectory))
    from .common import recorded_argument

    motion = (recorded_argument(design, args) if args.trajectory is not None
              else motion_argument(design, args.motion, args.motion_file, args.duration))
    timing = timing_from_args(args, design, motion)
    traj = motion_trajectory(design, motion, timing, 201 if args.samples is None else args.samples, args.duration, exo)
    kind = (timing or motion.timing or Timing()).kind  # as the pipeline picks it
    about = f": {motion.description}" if motion.description else ""
    return (*files, f"{who}, {motion.name}{about}; {kind} timing, {traj.t[-1]:.3g} s",
            (design.plant(exo).joint_names, traj.t, traj.q))


def _recording(args) -> bool:
    """--trajectory names a recording (exo_opt.motion.recorded) rather than a timed JSON trajectory."""
    if args.trajectory is None:
        if args.columns is not None or args.filter_hz is not None:
            raise ExoOptError("--columns and --filter-hz apply to a recording given as --trajectory FILE.mot/.sto/.csv")
        return False
    is_rec = args.trajectory.suffix.lower() in RECORDING_SUFFIXES
    if not is_rec and (args.columns is not None or args.filter_hz is not None):
        raise ExoOptError("--columns and --filter-hz apply to a recording (.mot, .sto or .csv), not a JSON trajectory")
    return is_rec


def read_trajectory(path: Path):
    """(joint names, t, q) of a trajectory JSON file, checked (shapes, finite, increasing time)."""
    import json

    from ..files import read_json
    from ..playback import check_trajectory

    data = read_json(path, "trajectory file")
    if not isinstance(data, dict) or not all(k in data for k in ("joints", "t", "q")):
        raise ExoOptError(f"trajectory file {path}: needs an object with 'joints', 't' (s) and 'q' (rad or m), "
                          "as `exo-opt torques ... --json` writes")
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
