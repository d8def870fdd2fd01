"""--plot / --csv files of the commands: the options and the writes after computing.

The options' shared parts (add_plot_argument, check_outputs: every path checked before computing)
are in exo_opt.commands.common, where the device verbs may use them.

The engines are exo_opt.plots (figures) and exo_opt.export (CSV); every file is written atomically
and its path is checked before any computing, so a bad path costs no work and leaves no file.
"""

from __future__ import annotations

from pathlib import Path


def add_torque_outputs(p) -> None:
    """--plot and --csv of `exo-opt torques`."""
    from .common import add_plot_argument

    add_plot_argument(p, "q, q̇, τ and power per joint against time, limits dashed red")
    p.add_argument("--csv", type=Path, default=None, metavar="FILE.csv",
                   help="also write (a .csv name) every sample as CSV: t_s, then q, v, a, tau per joint (SI, units in the header)")


def write_torque_outputs(args, design, exo: bool, ts, timing_kind: str, limits) -> list[Path]:
    """The --plot figure and --csv table of a torques run; the paths written.

    limits: the exo_opt.motion.limits.Limits the timed motion kept (positions, speeds, torques; inf: none).
    """
    kinds = design.plant(exo).joint_kinds
    files = []  # every output rendered first, then all written or none (files.write_files_atomic)
    if args.csv is not None:
        from ..export import trajectory_csv

        files.append((args.csv, trajectory_csv(ts, kinds).encode("utf-8")))
    if args.plot is not None:
        from ..plots import figure_bytes, torques_figure

        title = f"{design.name}{'' if exo else ' (arm alone)'}: {timing_kind} timing, {ts.t[-1]:.4g} s"
        fig = torques_figure(ts, kinds, limits.lower, limits.upper, limits.velocity, limits.torque, title)
        files.append((args.plot, figure_bytes(fig, args.plot)))
    from ..files import write_files_atomic

    return write_files_atomic(files)


def write_size_plot(args, design, result, motions, drive_sets, bases=None) -> list[Path]:
    """The --plot figure of a sizing run (required against available torque-speed per joint); drive_sets:
    the DriveSets it was sized on; bases: the torque bases it was sized for (the motions as timed),
    default rebuilt from `motions`."""
    if args.plot is None:
        return []
    from ..actuators.operating_points import sizing_operating_points
    from ..plots import save_figure, sizing_figure

    points = sizing_operating_points(design, result, motions, drive_sets, args.samples, bases)
    title = f"{result.mode} sizing of {design.name} over {', '.join(result.motions)}"
    return [save_figure(sizing_figure(points, title), args.plot)]
