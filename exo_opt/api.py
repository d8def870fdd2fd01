"""The Python entry points of exo_opt, re-exported lazily by `import exo_opt` (see exo_opt/__init__.py).

Each is a thin, documented call into the engines the command line uses, so a script gets the same
numbers as `exo-opt torques`, `exo-opt size`, `exo-opt springs` and `exo-opt linkage`. SI units
throughout (rad, m, s, kg, N, N·m); where a name ends in `_deg` or `_mm` the value is in degrees or
millimetres. Every user error raises exo_opt.errors.ExoOptError with a message naming the input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence


def load_design(design):
    """Load a design: a design file (TOML) or a built-in design name.

    Parameters
    ----------
    design : str or pathlib.Path
        A built-in name (``"glowinski9"``, ``"ntu4"``, ``"bones"``; see ``exo-opt models``) or the path of
        a design file (format: the docstring of ``exo_opt.design``).

    Returns
    -------
    exo_opt.design.Design
        The validated design: its model, actuators, motions (SI), payload and limits.

    Raises
    ------
    ExoOptError
        Unknown name, missing or malformed file (the message names the file, key and value).

    Examples
    --------
    >>> import exo_opt
    >>> d = exo_opt.load_design("glowinski9")
    >>> [m.name for m in d.motions]
    ['variant1', 'variant2', 'variant3']
    """
    from .devices import design_named

    return design_named(str(design))


def load_model(path, weld: Sequence[str] = ()):
    """Load an SDF or URDF model file as a Drake plant.

    Parameters
    ----------
    path : str or pathlib.Path
        The model file (.sdf or .urdf); package:// URIs are resolved from package.xml files above it.
    weld : sequence of str, optional
        Frames or bodies welded to the world (a URDF root floats otherwise).

    Returns
    -------
    exo_opt.model.Plant
        The finalized MultibodyPlant with its moving joints' names, kinds, limits (rad or m) and defaults.

    Raises
    ------
    ExoOptError
        Missing or unparsable file, an unwelded floating base, a joint with more than one DOF.

    Examples
    --------
    >>> import exo_opt
    >>> p = exo_opt.load_model("examples/planar_arm/planar_arm.urdf", weld=["base_link"])
    >>> p.joint_names
    ('shoulder', 'elbow')
    """
    from .model import ModelSpec, load_plant

    return load_plant(ModelSpec(str(Path(path).resolve()), tuple(weld)))


def _motion(design, motion):
    from .design import MotionSpec, motion_from_file

    if isinstance(motion, MotionSpec):
        return motion
    if isinstance(motion, Path) or (isinstance(motion, str) and motion.lower().endswith((".json", ".toml"))):
        return motion_from_file(Path(motion), design)
    return design.motion(str(motion))


def _timing(timing, options: dict):
    from .motion.timing import Timing

    if timing is None and not options:
        return None
    if isinstance(timing, Timing):
        if options:
            from .errors import ExoOptError

            raise ExoOptError("give the timing limits either in the Timing or as keywords, not both")
        return timing
    return Timing(timing or "cosine", **options)


def time_motion(design, motion, timing=None, samples: int = 201, duration_s: float | None = None, exo: bool = True,
                **timing_options):
    """Time a rest-to-rest motion of a design (positions, velocities, accelerations at every sample).

    Parameters
    ----------
    design : exo_opt.design.Design
        From `load_design`.
    motion : str, pathlib.Path or exo_opt.design.MotionSpec
        A motion of the design by name, a motion file (JSON / TOML), or a MotionSpec.
    timing : str or exo_opt.motion.timing.Timing, optional
        ``"cosine"`` (default unless the motion names its own), ``"toppra"``, ``"ruckig"``, ``"optimal"``.
    samples : int, optional
        Samples along the motion, both ends included (default 201).
    duration_s : float, optional
        Motion time in s for the cosine and optimal laws (default: the motion's).
    exo : bool, optional
        With the exoskeleton (default) or the human arm alone (the design's ``file_without_exo``).
    **timing_options
        Limits of the timing law in SI: ``max_velocity`` (rad/s), ``max_acceleration`` (rad/s²),
        ``max_jerk`` (rad/s³), ``torque_limits`` (N·m per joint, toppra).

    Returns
    -------
    exo_opt.motion.timing.Trajectory
        ``t`` (N,) s and ``q``, ``v``, ``a`` (N, joints) in rad, rad/s, rad/s², joint order of the plant.

    Raises
    ------
    ExoOptError
        Unknown motion, a sample outside the joint limits, a limit the law cannot meet (joint, limit, value).

    Examples
    --------
    >>> import exo_opt
    >>> d = exo_opt.load_design("glowinski9")
    >>> round(float(exo_opt.time_motion(d, "variant1").t[-1]), 6)
    2.0
    """
    from .pipeline import motion_trajectory

    return motion_trajectory(design, _motion(design, motion), _timing(timing, timing_options), samples, duration_s, exo)


def torques(design, motion, timing=None, samples: int = 201, duration_s: float | None = None, exo: bool = True,
            **timing_options):
    """Joint torques by inverse dynamics along a timed motion (as ``exo-opt torques``).

    Parameters
    ----------
    design, motion, timing, samples, duration_s, exo, **timing_options
        As `time_motion`.

    Returns
    -------
    exo_opt.dynamics.TorqueSeries
        ``joints``, ``t`` (s), ``q``, ``v``, ``a``, ``tau`` (N·m), ``power`` (W) per sample; ``peak_abs_tau``,
        ``rms_tau``, ``peak_abs_power`` per joint; ``by_joint(values)`` keys them by joint name.

    Raises
    ------
    ExoOptError
        As `time_motion`; also a passive joint (no actuator) that would need torque.

    Examples
    --------
    >>> import exo_opt
    >>> ts = exo_opt.torques(exo_opt.load_design("glowinski9"), "variant1")
    >>> round(ts.by_joint(ts.peak_abs_tau)["z4_shoulder_flexion"], 1)
    21.9
    """
    from .pipeline import torques as pipeline_torques

    return pipeline_torques(design, _motion(design, motion), _timing(timing, timing_options), samples, duration_s, exo)


def size(design, **options):
    """Select a motor + gearhead for every actuated joint, each drive's mass fed back: ``exo-opt size`` as a call.

    Every keyword is an option of ``exo-opt size`` under its quantity's name (``--max-ratio`` -> ``max_ratio``,
    ``--ambient`` -> ``ambient_C``), declared once in exo_opt.actuators.sizing_run.OPTIONS; per-joint options take a
    number for every joint or a dict ``{"z4": 100, "*": 150}`` (labels or joint names).

    Parameters
    ----------
    design : exo_opt.design.Design
        From `load_design`.
{PARAMETERS}

    Returns
    -------
    exo_opt.actuators.sizing_run.SizeRun
        ``result`` (a SizingResult: per actuated joint the chosen drive with required and available torque, speed,
        the binding check and its margin; ``total_mass_kg``), and what the options added (``fastest``, ``loop``,
        ``cosized``, ``sessions``); ``exo_opt.actuators.sizing_run.size_json(run)`` is the ``exo-opt size --json``
        object. A valid input without a drive at some joint gives ``feasible`` False (the CLI's exit status 1).

    Raises
    ------
    ExoOptError
        A bad option (named), a bad catalog, a timing law that cannot meet a limit.

    Examples
    --------
    >>> import exo_opt
    >>> r = exo_opt.size(exo_opt.load_design("examples/planar_arm/planar_arm.toml"), max_ratio=300, samples=101)
    >>> sorted(r.result.selections), r.feasible
    (['elbow', 'shoulder'], True)
    """
    from .actuators.sizing_run import size_design

    return size_design(design, **options)


def _declare_size():
    """size's signature and parameter list, generated from the declarations (exo_opt.actuators.sizing_run)."""
    import inspect

    from .actuators.sizing_run import OPTIONS
    from .quantities import docstring, signature

    size.__signature__ = signature(OPTIONS, inspect.Parameter("design", inspect.Parameter.POSITIONAL_OR_KEYWORD))
    size.template = getattr(size, "template", size.__doc__)
    size.__doc__ = size.template.replace("{PARAMETERS}", docstring(OPTIONS))


_declare_size()


def size_with_springs(design, motions: Sequence | None = None, catalog=None, spring_catalog=None,
                      mode: str = "sequential", ambient_C: float = 25.0, samples: int = 401,
                      spring_failure: str = "flag"):
    """Drives and parallel springs chosen together, least total mass (as ``exo-opt size --springs auto``).

    Parameters
    ----------
    design : exo_opt.design.Design
        From `load_design`; its [[springs]] with bounds are shaped, or (none given) a zero-free-length
        spring across every actuated revolute joint (exo_opt.actuators.cosize).
    motions : sequence of str, pathlib.Path or MotionSpec, optional
        The motions every drive must meet (default: all of the design's).
    catalog : str or pathlib.Path, optional
        A drive catalog TOML file (default: the packaged one).
    spring_catalog : str or pathlib.Path, optional
        A spring catalog file whose rows join the packaged ones (default: the design's [spring_catalog]).
    mode : {"sequential", "global"}, optional
        How the drives are sized at each step.
    ambient_C : float, optional
        Ambient temperature for the thermal check, °C.
    samples : int, optional
        Samples per motion.
    spring_failure : {"flag", "hold"}, optional
        "hold" refuses a design whose drive cannot hold its joint if the spring breaks.

    Returns
    -------
    exo_opt.actuators.cosize.CoSizeResult
        ``springs`` (the chosen parts and mounting), ``sizing`` (the drives, a SizingResult), ``total_mass_kg``,
        ``drives_alone_kg``, ``failures`` and ``power_off``; ``exo_opt.actuators.cosize.cosize_json(result)`` gives
        the ``springs`` object of ``exo-opt size --springs auto --json``.

    Raises
    ------
    ExoOptError
        No feasible design, a spring beyond its limits, a failure the drive cannot hold under "hold", bad input.

    Examples
    --------
    >>> import exo_opt
    >>> r = exo_opt.size_with_springs(exo_opt.load_design("examples/planar_arm/planar_arm.toml"), samples=101)
    >>> r.total_mass_kg < r.drives_alone_kg
    True
    """
    from .actuators.sizing import build_bases, prepare_drives
    from .springs.catalog import load_spring_catalog
    from .actuators.cosize import co_size

    items = list(design.motions) if motions is None else [_motion(design, m) for m in motions]
    bases = build_bases(design, items, samples)
    rows = load_spring_catalog(spring_catalog if spring_catalog is not None else design.spring_catalog)
    return co_size(design, items, prepare_drives(design, None if catalog is None else Path(catalog)), bases, rows,
                   mode, ambient_C, spring_failure)

def design_springs(subject: str = "male", payload_kg: float = 1.0, catalog=None) -> dict:
    """Zero-free-length springs of the ntu4 exoskeleton for a person and a dumbbell (as ``exo-opt springs``).

    Parameters
    ----------
    subject : str, optional
        A named subject: ``male``, ``female`` (Table 2 of Wang 2010), ``small``, ``mid``, ``large`` (Table 11).
    payload_kg : float, optional
        The dumbbell mass to emulate, kg (1-7 kg is the design's range).
    catalog : str or pathlib.Path, optional
        A spring catalog CSV (``name,rate_N_per_mm``); default the thesis's springs.

    Returns
    -------
    dict
        ``springs_N_per_mm`` (K1-K3), ``admissible_N_per_mm``, ``adjustments_mm`` per exercise and
        ``torque_check`` (free-weight against exoskeleton torques on the Drake model, N·m), as
        ``exo-opt springs ntu4 --json``.

    Raises
    ------
    ExoOptError
        Unknown subject, a payload no catalog spring can serve, a malformed catalog.

    Examples
    --------
    >>> import exo_opt
    >>> s = exo_opt.design_springs("male", 1.0)
    >>> sorted(s["springs_N_per_mm"])
    ['K1', 'K2', 'K3']
    """
    from .anthropometry import subject as named_subject
    from .devices import api_entry

    return api_entry("springs")(named_subject(subject), payload_kg, catalog)


def solve_linkage(mechanism: str, ignore_rom: bool = False, **pose) -> dict:
    """Kinematics and statics of a device linkage at a pose (as ``exo-opt linkage MECHANISM --json``).

    Parameters
    ----------
    mechanism : {"lan", "lan-adaptive", "bones", "cramer"}
        The linkage.
    ignore_rom : bool, optional
        Accept a pose outside the range of motion (reachability is still checked).
    **pose
        lan: ``theta_p_deg``, ``theta_y_deg`` (or ``D_p_mm``, ``D_y_mm``), optional ``F_p_N``, ``F_y_N``,
        ``x_p_mm``, ``x_y_mm``; lan-adaptive: ``theta_p_deg``, ``theta_y_deg``, ``d_mm`` (3 values),
        optional ``R_a_mm``, ``R_i_mm``; bones: ``theta_deg`` (yaw, pitch, roll, elbow), optional
        ``upper_arm_mm``, ``param1_in``, ``param2_in``, ``param3_in``; cramer: ``theta_deg`` (theta_F, theta_R, theta_S).

    Returns
    -------
    dict
        The quantities the command prints (lengths mm, angles deg, forces N, torques N·m); the README's
        glossary explains the names (theta_k, tau_k, in_rom, singular, ...).

    Raises
    ------
    ExoOptError
        A pose outside the range of motion (unless ignore_rom), an unreachable or singular pose, a missing
        or unknown keyword.

    Examples
    --------
    >>> import exo_opt
    >>> r = exo_opt.solve_linkage("lan", theta_p_deg=30, theta_y_deg=20)
    >>> round(r["D_p_mm"], 2)
    18.48
    """
    import inspect

    from .device import resolve
    from .devices import linkage_solvers
    from .errors import ExoOptError

    solvers = linkage_solvers()
    if mechanism not in solvers:
        raise ExoOptError(f"unknown linkage {mechanism!r}; linkages: {', '.join(solvers)}")
    solver = resolve(solvers[mechanism])
    names = [n for n in inspect.signature(solver).parameters if n != "ignore_rom"]
    unknown = set(pose) - set(names)
    if unknown:
        raise ExoOptError(f"linkage {mechanism}: unknown keyword(s) {', '.join(sorted(unknown))}; "
                          f"give {', '.join(names)}")
    return solver(**pose, ignore_rom=ignore_rom)


def sizing_json(result) -> dict[str, Any]:
    """The ``exo-opt size --json`` object of a `size` result (plain data: drives, numbers, margins)."""
    from .actuators.sizing import sizing_json as to_json

    return to_json(result)


def report(design, out, samples: int = 201, size_samples: int = 401):
    """Write a design-review folder for a design (as ``exo-opt report DESIGN --out DIR``).

    Parameters
    ----------
    design : exo_opt.design.Design, str or pathlib.Path
        From `load_design`, or a design file / built-in name.
    out : str or pathlib.Path
        The folder to write (replaced atomically): README.md, report.html (figures embedded, playback in a
        frame), results.json (``schema_version``), the figures as PNG, playback.html.
    samples : int, optional
        Samples per motion for the torques (``exo-opt torques``' default 201).
    size_samples : int, optional
        Samples per motion for the sizing (``exo-opt size``' default 401).

    Returns
    -------
    dict
        The results.json object: ``design``, ``torques`` (per motion, the numbers of ``torques --json``),
        ``sizing`` (the ``size --json`` object), ``fronts``, ``assumptions``.

    Raises
    ------
    ExoOptError
        A bad design, a motion refused, an unwritable folder (nothing is written then).

    Examples
    --------
    >>> import exo_opt, tempfile
    >>> r = exo_opt.report("examples/planar_arm/planar_arm.toml", tempfile.mkdtemp() + "/r")
    >>> sorted(r["torques"])
    ['raise', 'reach']
    """
    from .design import Design
    from .design_report import write

    d = design if isinstance(design, Design) else load_design(design)
    return write(d, Path(out), samples, size_samples)[1].results
