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
    """A MotionSpec, a motion of the design by name, or a motion file (exo_opt.runs.motion_of)."""
    from .runs import motion_of

    return motion_of(design, motion)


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
        ``"cosine"`` (default unless the motion names its own), ``"toppra"``, ``"ruckig"``, ``"optimal"``; a limit
        given keeps the motion's own law and its other limits (as ``exo-opt torques``).
    samples : int, optional
        Samples along the motion, both ends included (default 201).
    duration_s : float, optional
        Motion time in s for the cosine and optimal laws (default: the motion's).
    exo : bool, optional
        With the exoskeleton (default) or the human arm alone (the design's ``file_without_exo``).
    **timing_options
        Limits of the timing law, named as in every command (exo_opt.motion.timing.OPTIONS): ``max_vel_rad_s``
        (rad/s), ``max_acc_rad_s2`` (rad/s²), ``max_jerk_rad_s3`` (rad/s³), ``corridor_deg``, ``objective``, and
        ``torque_limits`` (N·m per joint, toppra).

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
    from .runs import timing_for

    spec = _motion(design, motion)
    return motion_trajectory(design, spec, timing_for(design, spec, timing, **timing_options), samples, duration_s, exo)


def torques(design, motion=None, timing=None, samples: int = 201, duration_s: float | None = None, exo: bool = True, *,
            motion_file=None, trajectory=None, columns=None, filter_hz: float | None = None, session: str | None = None,
            drives=None, parts_file=None, max_vel_rad_s=None, max_acc_rad_s2=None, max_jerk_rad_s3=None,
            torque_limits=None, objective: str | None = None, corridor_deg: float | None = None):
    """Joint torques by inverse dynamics along a timed motion (as ``exo-opt torques``, every option of it).

    Parameters
    ----------
    design : exo_opt.design.Design, str or pathlib.Path
        From `load_design`, or a built-in name / design file.
    motion, samples, duration_s, exo
        As `time_motion`; motion None: the design's first [[motions]] entry.
    timing : str or exo_opt.motion.timing.Timing, optional
        A law's name (default: the motion's own, else cosine) or a Timing (then no limit keyword beside it).
    motion_file, trajectory, columns, filter_hz : optional
        A motion file (JSON / TOML); a recorded motion (.mot/.sto/CSV) with its joint=column pairs (a string
        ``'z4=col,...'`` or a mapping) and low-pass cut-off, Hz (`--motion-file`, `--trajectory`, `--columns`,
        `--filter-hz`).
    session : str, optional
        A [[sessions]] entry: then the peak and RMS over one period (a dict, ``torques --session S --json``).
    drives, parts_file : str or pathlib.Path, optional
        A drives file (masses, rotor inertias and torque–speed envelopes as limits); part overrides (JSON).
    max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3 : float, optional
        Timing limits in rad/s, rad/s², rad/s³ (`--max-vel`, `--max-acc`, `--max-jerk`; the quantities of
        exo_opt.motion.timing.OPTIONS, the same names `size` and the sweeps take); a limit given keeps the
        motion's own law and its other limits.
    torque_limits : str, mapping or sequence, optional
        N·m: ``'z4=23,z5=7.5'`` (labels or joints), {joint: N·m} or one value per joint (`--max-tau`).
    objective, corridor_deg : optional
        The optimal law's ``"effort"`` or ``"jerk"`` and its corridor half-width, deg.

    Returns
    -------
    exo_opt.runs.TorquesResult
        ``series`` (exo_opt.dynamics.TorqueSeries: ``t``, ``q``, ``v``, ``a``, ``tau`` N·m, ``power`` W, ``by_joint``),
        ``timed`` (the verified motion: peaks over the law's dense check, limits), ``timing`` (the law used);
        ``exo_opt.serialize.to_json(result)`` is the ``exo-opt torques --json`` object. With `session`: a dict.

    Raises
    ------
    ExoOptError
        As `time_motion`; also a passive joint (no actuator) that would need torque.

    Examples
    --------
    >>> import exo_opt
    >>> r = exo_opt.torques(exo_opt.load_design("glowinski9"), "variant1")
    >>> round(r.series.by_joint(r.series.peak_abs_tau)["z4_shoulder_flexion"], 1)
    21.9
    """
    from .runs import torques_run

    return torques_run(design, motion, timing, samples, duration_s, exo, motion_file=motion_file,
                       trajectory=trajectory, columns=columns, filter_hz=filter_hz, session=session, drives=drives,
                       parts_file=parts_file, max_vel_rad_s=max_vel_rad_s, max_acc_rad_s2=max_acc_rad_s2,
                       max_jerk_rad_s3=max_jerk_rad_s3, torque_limits=torque_limits, objective=objective, corridor_deg=corridor_deg)


def size(design, **options):
    """Select a motor + gearhead for every actuated joint, each drive's mass fed back: ``exo-opt size`` as a call.

    Every keyword is an option of ``exo-opt size`` under its quantity's name (``--max-ratio`` -> ``max_ratio``,
    ``--ambient`` -> ``ambient_C``), declared once in exo_opt.actuators.sizing_run.OPTIONS; per-joint options take a
    number for every joint or a dict ``{"z4": 100, "*": 150}`` (labels or joint names).

    Parameters
    ----------
    design : exo_opt.design.Design, str or pathlib.Path
        From `load_design`, or a built-in name / design file.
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
    from .runs import design_of

    return size_design(design_of(design), **options)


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

def design_springs(subject: str | None = "male", payload_kg: float = 1.0, catalog=None, *, design: str = "ntu4",
                   tbw_kg: float | None = None, upper_arm_mm: float | None = None, forearm_mm: float | None = None,
                   com_upper_mm: float | None = None, com_forearm_mm: float | None = None) -> dict:
    """Zero-free-length springs of the ntu4 exoskeleton for a person and a dumbbell (as ``exo-opt springs ntu4``).

    Parameters
    ----------
    subject : str or None, optional
        A named subject: ``male``, ``female`` (Table 2 of Wang 2010), ``small``, ``mid``, ``large`` (Table 11); None
        with the five custom measures instead (``--tbw``, ``--upper-arm``, ...).
    payload_kg : float, optional
        The dumbbell mass to emulate, kg (1-7 kg is the design's range).
    catalog : str or pathlib.Path, optional
        A spring catalog CSV (``name,rate_N_per_mm``); default the thesis's springs.
    design : str, optional
        The device model (only ``ntu4`` has springs; the command's MODEL).
    tbw_kg, upper_arm_mm, forearm_mm, com_upper_mm, com_forearm_mm : float, optional
        A custom subject: total body weight (kg), shoulder-elbow and elbow-palm lengths, the segments' CoM (mm).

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
    from .devices import api_entry

    return api_entry("springs")(design, subject, payload_kg, catalog, tbw_kg, upper_arm_mm, forearm_mm, com_upper_mm,
                                com_forearm_mm)


def synthesize(mechanism: str, **options) -> dict:
    """Dimensional synthesis of a device's linkage (as ``exo-opt synth MECHANISM --json``).

    lan: ``motor_force_N`` (default 890), ``stroke_mm`` (63), ``starts`` (12 per chain), ``seed`` (0); bones:
    ``upper_arm_mm`` (288). Returns the optimum beside the seed's design (the command's JSON object).

    >>> import exo_opt
    >>> sorted(exo_opt.synthesize("bones"))[:2]
    ['axis_pose_deg', 'final_design']
    """
    from .devices import api_entry, verbs
    from .errors import ExoOptError

    if mechanism not in verbs("synth"):
        raise ExoOptError(f"unknown synthesis {mechanism!r}; syntheses: {', '.join(verbs('synth'))}")
    return api_entry(f"synth {mechanism}")(**options)


def lan_dynamics(arm_mass_kg: float, arm_com_mm: float, arm_gyration_mm: float = 0.0, grid_step_deg: float = 1.0,
                 theta_p_deg: float | None = None, theta_y_deg: float | None = None, no_maps: bool = False) -> dict:
    """Reflected masses of an arm on the lan shoulder over the ROM, seed 004 eqs. (29)-(30) (as ``exo-opt
    lan-dynamics --json``): arm mass kg, CoM distance and gyration radius mm, grid step deg, one pose (deg)."""
    from .devices import api_entry

    return api_entry("lan-dynamics")(arm_mass_kg, arm_com_mm, arm_gyration_mm, grid_step_deg, theta_p_deg, theta_y_deg,
                                     no_maps)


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


def design_check(design) -> dict:
    """Validate a design and summarise it (as ``exo-opt design check DESIGN --json``).

    Returns the summary object: joints (limits, actuators), bodies (kg), actuators, springs, total mass, the
    motions timed and checked, the static torque holding each motion's end pose (N·m), and ``warnings``.

    >>> import exo_opt
    >>> exo_opt.design_check("examples/planar_arm/planar_arm.toml")["model"]
    'planar_arm'
    """
    from .design_facts import design_summary
    from .runs import design_of

    return design_summary(design_of(design))


def sweep_tasks(design=None) -> dict:
    """The sweep tasks, their parameters and result columns (as ``exo-opt sweep [DESIGN] --list-tasks --json``);
    with a design (built-in name or design file) the columns are named after its joints.

    >>> import exo_opt
    >>> "torques" in exo_opt.sweep_tasks()["tasks"]
    True
    """
    from .runs import sweep_task_list

    return sweep_task_list(design)


def catalog_list(kind: str = "motor", manufacturer: str | None = None, type: str | None = None,
                 max_mass_kg: float | None = None, min_cont_torque_Nm: float | None = None, catalog=None,
                 max_winding_C: float | None = None, peak_current_A: float | None = None,
                 peak_current_multiple: float | None = None, supply_V: float | None = None):
    """Motors (``kind="motor"``: continuous and peak torque at the shaft under the drive assumptions) or gearheads
    of a catalog, filtered by manufacturer, type, mass (kg) and continuous torque (N·m) (as ``exo-opt catalog list``).

    The drive assumptions (motors only): the max winding temperature, °C; the drive's peak current, A, or as a
    multiple of the continuous current; the supply voltage, V. ``catalog``: a catalog file (default: packaged).
    Returns an exo_opt.runs.CatalogView: ``to_json(view)`` is the ``--json`` object (``parts``, ``count``, ...).

    >>> import exo_opt
    >>> exo_opt.catalog_list(manufacturer="Maxon", max_mass_kg=0.02).json["kind"]
    'motor'
    """
    from .runs import catalog_list as run

    return run(kind, manufacturer, type, max_mass_kg, min_cont_torque_Nm, catalog, max_winding_C, peak_current_A,
               peak_current_multiple, supply_V)


def catalog_show(part: str, catalog=None, max_winding_C: float | None = None, peak_current_A: float | None = None,
                 peak_current_multiple: float | None = None, supply_V: float | None = None):
    """Every value of one part (id or part number) with its SI unit and source, and a motor's ratings under the
    drive assumptions (as ``exo-opt catalog show PART_ID``; the assumptions as `catalog_list`). Returns a
    CatalogView (``to_json``: the ``--json`` object)."""
    from .runs import catalog_show as run

    return run(part, catalog, max_winding_C, peak_current_A, peak_current_multiple, supply_V)


def catalog_drives(motor: str, catalog=None, max_winding_C: float | None = None, peak_current_A: float | None = None,
                   peak_current_multiple: float | None = None, supply_V: float | None = None):
    """The gearheads a motor mounts on, as drives: mass (kg), ratio, peak and continuous output torque (N·m), speed
    limit (rad/s), reflected inertia (kg·m²) (as ``exo-opt catalog drives --motor ID``). Returns a CatalogView."""
    from .runs import catalog_drives as run

    return run(motor, catalog, max_winding_C, peak_current_A, peak_current_multiple, supply_V)


def catalog_import_mgdb(directory, out):
    """Convert MGDB's CSV files (the folder holding Maxon/, Faulhaber/, ...) into a compact catalog file `out`
    (as ``exo-opt catalog import-mgdb DIR --out FILE``); returns the exo_opt.actuators.mgdb.MgdbSummary."""
    from .actuators.mgdb import import_mgdb

    return import_mgdb(directory, out)


def run_sweep(target=None, workers: int | None = None, scheduler: str | None = None, out=None, resume: bool = False,
          progress: bool = True, list_tasks: bool = False, motion=None, motion_file=None, body_mass_kg=None,
          height_m=None, exo: bool | None = None, samples: int | None = None, backend: str | None = None):
    """A parameter sweep (as ``exo-opt sweep``, every option of it; `exo_opt.sweeps.population` is the population form).

    target: a sweep config (TOML with a [sweep] table: its points run on `workers` local processes or the Dask
    `scheduler`, results.csv and summary.md in `out`, `resume` keeps finished rows), or a design (built-in name or
    file) for the population form: the peak torques of `motion` (or `motion_file`) over `body_mass_kg` x `height_m`
    ('START:STOP:COUNT' or lists, kg and m; `exo`, `samples`, `backend` serial|process|dask). `list_tasks`: the sweep
    tasks (as `sweep_tasks`). Returns an exo_opt.runs.SweepRun: ``to_json(run)`` is the ``--json`` object, ``form``
    says which, ``all_failed`` that every point of a config failed (the command's exit 1).

    >>> import exo_opt
    >>> r = exo_opt.run_sweep("glowinski9", body_mass_kg="60,80", height_m="1.7", samples=11, backend="serial",
    ...                       progress=False)
    >>> [c["body_mass_kg"] for c in r.json["cases"]]
    [60.0, 80.0]
    """
    from .runs import sweep_run

    return sweep_run(target, workers, scheduler, out, resume, progress, list_tasks, motion, motion_file, body_mass_kg,
                     height_m, exo, samples, backend)


def models(check: bool = False, write: bool = False):
    """The built-in designs and device models (as ``exo-opt models``): ``to_json(result)["models"]`` lists each
    device's name, description, seed, built-in designs and generated files; `check` refuses a generated file that
    differs from its generator, `write` regenerates them (``result.wrote``: the paths).

    >>> import exo_opt
    >>> "glowinski9" in [m["name"] for m in exo_opt.models().json["models"]]
    True
    """
    from .runs import models_run

    return models_run(check, write)


def animate(design, out, motion=None, motion_file=None, trajectory=None, columns=None, filter_hz=None,
            exo: bool = True, duration_s=None, timing=None, max_vel_rad_s=None, max_acc_rad_s2=None, max_jerk_rad_s3=None,
            torque_limits=None, objective=None, corridor_deg=None, samples=None, weld=(), visuals: str = "auto",
            camera: str = "iso", colour: str = "none"):
    """Write a 3-D playback of a motion as one HTML file that plays offline (as ``exo-opt animate``).

    design: a design (or built-in name / design file), whose motion is timed as `torques` times it (the motion and
    timing keywords as there), or an SDF / URDF file with `trajectory` (the ``torques --json`` output) and `weld`
    (frames welded to the world). `visuals` auto|model|generated|both|none; `camera` iso|front|side|back|top or
    "AZ,EL" (deg); `colour` "torque": each drive by its joint's |τ|. Returns an exo_opt.runs.AnimateRun: ``json``
    (``to_json``) is the ``--json`` object: the file, frames, frames per second, duration (s), bytes.
    """
    from .runs import animate_run

    return animate_run(design, out, motion, motion_file, trajectory, columns, filter_hz, exo, duration_s, timing,
                       max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3, torque_limits, objective, corridor_deg, samples, weld,
                       visuals, camera, colour)


def run_studies(name: str, out=None, jobs: int | None = None, on_written=None) -> dict:
    """Run seed studies and write their reports under out/<study>/ (as ``exo-opt study NAME[,NAME...]|all``;
    default out: ./reports) on `jobs` worker processes; on_written(run) is called as each report is written.
    Returns the ``study --json`` object: per study its folder, seconds, tasks and verdict counts."""
    from .runs import study_run

    return study_run(name, out, jobs, on_written)


def report(design, out, samples: int = 201, size_samples: int = 401):
    """Write a design-review folder for a design (as ``exo-opt report DESIGN --out DIR``).

    Parameters
    ----------
    design : exo_opt.design.Design, str or pathlib.Path
        From `load_design`, or a design file / built-in name.
    out : str or pathlib.Path
        The folder to write (replaced atomically; an existing one must be empty or an earlier report):
        README.md, report.html (figures embedded, playback in a frame), results.json (``schema_version``), the
        figures as PNG, playback.html.
    samples : int, optional
        Samples per motion for the torques (``exo-opt torques``' default 201).
    size_samples : int, optional
        Samples per motion for the sizing (``exo-opt size``' default 401).

    Returns
    -------
    exo_opt.runs.ReportResult
        ``out`` (the folder), ``files`` (its file names) and ``results``, the results.json object: ``design``,
        ``torques`` (per motion, the numbers of ``torques --json``), ``sizing`` (the ``size --json`` object),
        ``fronts``, ``assumptions``; ``to_json(result)`` is the ``report --json`` object.

    Raises
    ------
    ExoOptError
        A bad design, a motion refused, an unwritable folder (nothing is written then).

    Examples
    --------
    >>> import exo_opt, tempfile
    >>> r = exo_opt.report("examples/planar_arm/planar_arm.toml", tempfile.mkdtemp() + "/r")
    >>> sorted(r.results["torques"])
    ['raise', 'reach']
    """
    from .runs import report_run

    return report_run(design, out, samples, size_samples)
