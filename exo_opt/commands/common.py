"""Small helpers shared by the command modules (JSON output, parsing of lists)."""

from __future__ import annotations

import math
import sys
from typing import Any

from ..errors import ExoOptError
from ..quantities import Quantity
from ..report_writer import dumps_json, stamped


def print_json(obj: Any) -> None:
    """One JSON object on stdout (numpy converted, NaN -> null), stamped with the schema and tool version."""
    sys.stdout.write(dumps_json(stamped(obj), indent=None) + "\n")


from ..errors import parse_csv_list  # noqa: E402,F401 (re-exported for the commands)


def design_argument(text: str):
    """A design from a built-in name or a design file path (exo_opt.devices.design_named)."""
    from ..devices import design_named

    return design_named(text)


def motion_argument(design, name: str | None, file, duration_s: float | None = None):
    """The motion of --motion NAME or --motion-file FILE (--duration `duration_s` stands in for a duration_s the
    file leaves out), with neither the design's first motion (exo_opt.runs.motion_of)."""
    from ..runs import motion_of

    return motion_of(design, name, file, duration_s)


MOTION_HELP = "a motion of the design (default: its first [[motions]] entry; e.g. variant1 of glowinski9)"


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


def folder_path(text: str):
    """An --out folder: a non-empty path ('' would be the current folder, silently)."""
    import argparse
    from pathlib import Path

    if not text.strip():
        raise argparse.ArgumentTypeError("the folder is empty; give a folder path (. for the current one)")
    return Path(text)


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


# ---------------------------------------------------------------- the timing options (torques, size, animate)

def add_timing_arguments(p) -> None:
    """The timing options `torques` and `animate` take, generated from their one declaration
    (exo_opt.motion.timing.OPTIONS: --duration, --timing, --max-vel, --max-acc, --max-jerk, --objective,
    --corridor-deg, dest = the quantity's name, as `size` and the sweeps name them) plus --max-tau (per joint:
    KEYWORDS names its API keyword); `timing_from_args` reads them back."""
    from ..motion import timing as tm
    from ..quantities import add_argument

    for q in tm.OPTIONS:
        add_argument(p, q, f"; {q.describe()}" if q.kind not in ("str", "bool") else "")
    p.add_argument("--max-tau", default=None,
                   help="joint torque limits, N·m: 'z4=23,z5=7.5' (actuator labels or joint names; others free); "
                        f"{_kept('torque')}")


def _kept(kind: str) -> str:
    """'toppra, ruckig, kinopt: a constraint; cosine, minjerk: checked' from the registry (exo_opt.motion.laws)."""
    from ..motion import timing as tm

    keep = [n for n, w in tm.laws.LAWS.items() if kind in w.keeps]
    refuse = [n for n, w in tm.laws.LAWS.items() if kind in w.refuses]
    check = [n for n in tm.laws.LAWS if n not in keep and n not in refuse]
    return "; ".join(part for part in (f"{', '.join(keep)}: a constraint" if keep else "",
                                       f"{', '.join(check)}: checked" if check else "",
                                       f"{', '.join(refuse)}: refused" if refuse else "") if part)


def timing_from_args(args, design, motion):
    """The Timing the timing options ask for (None: the motion's own timing, else the cosine law; exo_opt.runs)."""
    from ..runs import timing_for

    return timing_for(design, motion, args.timing, args.max_vel_rad_s, args.max_acc_rad_s2, args.max_jerk_rad_s3,
                      args.max_tau,
                      args.corridor_deg, getattr(args, "objective", None))


def recorded_argument(design, args):
    """The motion of --trajectory FILE --columns joint=col,... (None without --trajectory)."""
    from ..runs import motion_of

    if getattr(args, "trajectory", None) is None and getattr(args, "columns", None) is None \
            and getattr(args, "filter_hz", None) is None:
        return None
    return motion_of(design, trajectory=args.trajectory, columns=args.columns, filter_hz=args.filter_hz)


# ---------------------------------------------------------------- one API call per command

# option dest -> the API keyword where the two differ (every other dest is its API keyword); --no-exo is
# dest="exo" (store_false) where the API takes exo. tests/test_cli_api_equal.py walks the parser against this.
KEYWORDS = {"model": "design", "max_tau": "torque_limits"}
OUTPUT_FLAGS = ("json", "plot", "csv")  # what a command writes; the API returns the result object instead
SELECTORS = ("command", "design_command", "catalog_command", "mechanism")  # which (sub)command: not an option


def declare_api(p, function: str, outputs: tuple[str, ...] = ()) -> None:
    """Name the API function ("module:function") a (sub)command's options are the keywords of (api_call calls it);
    `outputs`: its options that shape only the printed output, besides OUTPUT_FLAGS (no keyword of the function)."""
    p.set_defaults(_api=function, _outputs=OUTPUT_FLAGS + tuple(outputs), _parser=p)


def api_call(args):
    """The command's one call: its declared API function (declare_api) with the parsed options as keywords."""
    from ..device import resolve
    from ..errors import cli_flags

    with cli_flags(option_flags(args._parser), substitute=True):  # the engine names keywords, the CLI its flags
        return resolve(args._api)(**api_keywords(args, args._outputs))


def option_flags(parser) -> dict[str, str]:
    """API keyword -> its long flag for a (sub)command's options (`torque_limits` -> `--max-tau`, `json` ->
    `--json`): the one map from the names the engine's messages use to what the user typed (errors.cli_flags)."""
    return {KEYWORDS.get(a.dest, a.dest): flag for a in parser._actions
            for flag in [next((o for o in a.option_strings if o.startswith("--")), None)] if flag}


def api_keywords(args, outputs=OUTPUT_FLAGS) -> dict:
    """The parsed options as the keywords of the command's API function: every option but the output flags and the
    subcommand selectors, renamed by KEYWORDS (a dest the function lacks is a TypeError at the call: no drift)."""
    return {KEYWORDS.get(k, k): v for k, v in vars(args).items()
            if not k.startswith("_") and k not in outputs and k not in SELECTORS}
