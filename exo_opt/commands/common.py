"""Small helpers shared by the command modules (JSON output, parsing of lists)."""

from __future__ import annotations

import math
import sys
from typing import Any

from ..errors import ExoOptError
from ..quantities import Quantity
from ..report import dumps_json, stamped


def print_json(obj: Any) -> None:
    """One JSON object on stdout (numpy converted, NaN -> null), stamped with the schema and tool version."""
    sys.stdout.write(dumps_json(stamped(obj), indent=None) + "\n")


from ..errors import parse_csv_list  # noqa: E402,F401 (re-exported for the commands)


def design_argument(text: str):
    """A design from a built-in name or a design file path (exo_opt.devices.design_named)."""
    from ..devices import design_named

    return design_named(text)


def motion_argument(design, name: str | None, file, duration_s: float | None = None):
    """The motion named on the command line (--motion NAME), read from --motion-file FILE (--duration
    `duration_s` stands in for a duration_s the file leaves out), or with neither the design's first motion."""
    from ..design import motion_from_file

    if name is not None:  # '' is a name (design.motion refuses it)
        return design.motion(name)
    if file is not None:
        return motion_from_file(file, design, duration_s)
    if not design.motions:
        raise ExoOptError(f"design {design.name} has no [[motions]]; give --motion-file FILE")
    return design.motions[0]


MOTION_HELP = "a motion of the design (default: its first [[motions]] entry; e.g. variant1 of glowinski9)"


def parse_joint_values(text: str, design, what: str, unit: str, hi: float = math.inf) -> dict[str, float]:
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


class Number(Quantity):
    """argparse type: a finite number (or whole number, whole=True: integer literals only) in a stated range,
    an exo_opt.quantities.Quantity without a name (its checker and messages: "'x' is out of range: give ...")."""

    def __init__(self, lo: float | None = None, hi: float | None = None, unit: str = "", *, lo_open: bool = False,
                 hi_open: bool = False, whole: bool = False, why: str = ""):
        super().__init__("", "int" if whole else "float", lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, unit=unit,
                         why=why)

    def __repr__(self) -> str:
        return f"Number({self.describe()})"


class SampleCount(Number):
    """argparse type: a sample count in [MIN_SAMPLES, MAX_SAMPLES] of exo_opt.motion.profiles."""

    def __init__(self):
        from ..motion.profiles import MAX_SAMPLES, MIN_SAMPLES

        super().__init__(MIN_SAMPLES, MAX_SAMPLES, "samples", whole=True)


def positive_float(text: str) -> float:
    """argparse type: a positive finite number (NaN, inf, 0 and negatives refused with the value named)."""
    import argparse

    try:
        return POSITIVE(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number") from None


POSITIVE = Number(0.0, None, lo_open=True)
sample_count = SampleCount()


def angle_deg(limit: float = 360.0, why: str = "") -> Number:
    """argparse type: an angle in degrees within ±limit."""
    return Number(-limit, limit, "deg", why=why)


# --plot / --csv: the options every command shares (their writers: exo_opt.commands.outputs)

def add_plot_argument(p, what: str) -> None:
    """--plot FILE.png (or .svg, .pdf) on a command's parser."""
    from pathlib import Path

    p.add_argument("--plot", type=Path, default=None, metavar="FILE.png",
                   help=f"also write a figure of {what} (.png, .svg or .pdf)")


def check_outputs(args) -> None:
    """Refuse unwritable or mistyped --plot / --csv paths before computing (exit 2, nothing written).

    Each folder is really written to (a temporary file made and removed), and every output of the
    command is checked before any is written."""
    from ..files import check_output_path
    from ..plots import check_figure_path

    if getattr(args, "plot", None) is not None:
        args.plot = check_figure_path(args.plot, "--plot")
    if getattr(args, "csv", None) is not None:
        args.csv = check_output_path(args.csv, "--csv", CSV_SUFFIXES)  # never the --plot file: suffixes differ


CSV_SUFFIXES = (".csv",)
