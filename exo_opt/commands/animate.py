"""`exo-opt animate MODEL|DESIGN.toml --motion NAME --out FILE.html`: 3-D playback, offline in a browser.

MODEL is a built-in design (see `exo-opt models`) or a design file: its motion is timed as
`exo-opt torques` times it, and its drives and payload are drawn. A bare SDF / URDF file plays a
`--trajectory FILE.json` (the `exo-opt torques --json` output: joints, t, q in SI units). The
engine is exo_opt.runs.animate_run (exo_opt.animate), which picks the trajectory; exo_opt.playback draws it.
"""

from __future__ import annotations

from pathlib import Path

from .common import Number, declare_api, sample_count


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
    p.add_argument("--no-exo", dest="exo", action="store_false",
                   help="the human arm alone (the design's [model] file_without_exo)")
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
    declare_api(p, "exo_opt.api:animate")


def run(args) -> int:
    from .common import api_call, print_json

    s = api_call(args).json
    if args.json:
        print_json(s)
    else:
        print(f"wrote {s['out']} ({s['frames']} frames at {s['frames_per_second']:.4g} frames/s, {s['duration_s']:.4g} s, "
              f"{s['bytes'] / 1e6:.2f} MB): open it in a browser, no server needed")
    return 0
