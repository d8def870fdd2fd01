"""The engine's own sweep tasks, for any design file: torques, timing and size.

Each point may set a subject (a named percentile person, or a body mass and height through the
design's [subject] table), a payload mass, the motion and its timing, and (size) the catalog.
All of it goes into a fresh copy of the worker's Context; the plant is parsed once per process.

Result columns are keyed by actuator label (joint name for a passive joint):
- torques: peak_tau_<j>_Nm, rms_tau_<j>_Nm, peak_power_<j>_W, motion_time_s;
- timing:  motion_time_s, peak_vel_<j>_rad_s, peak_acc_<j>_rad_s2, peak_tau_<j>_Nm;
- size:    the fields of `exo-opt size --json` (exo_opt.actuators.sizing.sizing_json) per joint, the
           actuator label before the unit: drive_<j>, motor_<j>, gearhead_<j>, ratio_<j>, mass_<j>_kg,
           mass_fed_back_<j>_kg, mass_source_<j>, peak_required_<j>_Nm, ..., margin_<j>, binding_<j>,
           margin_<check>_<j> (the `margins` object), unverified_<j> ("check: fields; ..."), notes_<j>,
           excluded_<j> ("reason: drives; ..."), torque_verified_<j>, n_feasible_<j>, n_candidates_<j>;
           and total_mass_kg, iterations. Its drive options are `exo-opt size`'s, one value for every
           joint: allow_unverified, paper_kits, manufacturer, max_winding_C, peak_current_A,
           peak_current_multiple, supply_V, max_ratio, max_reflected_inertia_kg_m2, max_diameter_mm.

Each task has a `run_batch` that evaluates a chunk's points by linearity in the inertial
parameters (exo_opt.sweeps.linear: one basis per trajectory and geometry, per-point otherwise);
`run` is the per-point path, the oracle of the batched one.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExoOptError
from ..motion import timing as _tm
from ..scaling import BODY_MASS_RANGE_KG, HEIGHT_RANGE_M
from .task import Param, Task

def _people() -> tuple[str, ...]:
    from ..anthropometry import PEOPLE

    return tuple(PEOPLE)


SUBJECT_PARAMS = (
    Param("subject", "str", "a named percentile person (exo_opt.anthropometry.PEOPLE), e.g. female_p05, male_p95",
          choices=_people()),  # checked with the config, before any point runs
    Param("body_mass_kg", "float", "the subject's body mass, kg (with height_m)", lo=BODY_MASS_RANGE_KG[0],
          hi=BODY_MASS_RANGE_KG[1]),
    Param("height_m", "float", "the subject's height, m (with body_mass_kg)", lo=HEIGHT_RANGE_M[0], hi=HEIGHT_RANGE_M[1]),
    Param("payload_kg", "float", "mass of the design's [payload], kg", lo=0.0, hi=500.0),
    Param("no_exo", "bool", "the human arm alone (the design's file_without_exo)", default=False),
)
# validation (hostile branch): the timing ranges of exo_opt.motion.timing, shared with the CLI and design files
TIMING_PARAMS = _tm.OPTIONS[:5]  # duration_s, timing, max_vel_rad_s, max_acc_rad_s2, max_jerk_rad_s3


def _samples(default: int) -> Param:
    from ..pipeline import MAX_SAMPLES, MIN_SAMPLES

    return Param("samples", "int", "samples along each motion", default=default, lo=MIN_SAMPLES, hi=MAX_SAMPLES)


class DesignState:
    """Per-process state of a design task: the design, its plants and pristine Contexts, cached trajectories."""

    kind = ""

    def __init__(self, model: str, loader: str | None):
        from ..design import load_design
        from ..device import resolve
        from .linear import BasisCache

        self.design = resolve(loader)(model) if loader else load_design(model)
        d = self.design
        names = tuple(m.name for m in d.motions)
        self.columns_of_joint = {a.joint: a.label for a in d.actuators}
        plant = d.plant()
        self.joints = tuple(self.columns_of_joint.get(j, j) for j in plant.joint_names)
        self._contexts: dict[bool, object] = {}
        self._trajectories: dict = {}
        self.bases = BasisCache()  # torques by linearity (exo_opt.sweeps.linear)
        motion = Param("motion", "str", "a motion of the design (default: its first)", choices=names)
        motion_file = Param("motion_file", "path", "a motion file (JSON or TOML, keys of a [[motions]] table)")
        self.motion_params = (motion, motion_file) if names else (motion_file,)
        self._motion_files: dict = {}

    # ---------------------------------------------------------- shared helpers
    def load_file(self, name: str, path: str) -> None:
        """Load (and cache) a file parameter's file once before the sweep runs (exo_opt.sweeps.check_files)."""
        if name == "motion_file":
            self.motion({"motion_file": path})
        else:
            raise TypeError(f"no loader for file parameter {name}")

    def check(self, names: set[str]) -> None:
        """Parameter combinations refused before the sweep runs."""
        if "subject" in names and names & {"body_mass_kg", "height_m"}:
            raise ExoOptError("give either subject (a named person) or body_mass_kg and height_m, not both")
        if len(names & {"body_mass_kg", "height_m"}) == 1:
            raise ExoOptError("body_mass_kg and height_m go together: give both (or subject)")
        if names & {"subject", "body_mass_kg", "height_m"} and self.design.subject is None:
            raise ExoOptError(f"design {self.design.name} has no [subject] table, so subjects cannot be swept; add "
                              "[subject] (reference_body_mass_kg, reference_height_m, segments) to the design file")
        if {"motion", "motion_file"} <= names:
            raise ExoOptError("give either motion (a motion of the design) or motion_file, not both")
        if "payload_kg" in names and self.design.payload is None:
            raise ExoOptError(f"design {self.design.name} has no [payload]; add [payload] body = ..., mass_kg = ... "
                              "to sweep payload_kg")

    def check_points(self, pts) -> None:
        """Refuse, before the first point runs, a point whose timing cannot run: the checks `exo-opt torques` makes
        on its options (toppra with a jerk limit or without an acceleration limit, a duration for toppra / ruckig,
        no duration for the others), made once per distinct combination of the config's timing parameters."""
        keys = ("motion", "motion_file", "timing", "duration_s", "max_vel_rad_s", "max_acc_rad_s2", "max_jerk_rad_s3")
        seen = set()
        for i, p in enumerate(pts):
            combo = tuple(p.get(k) for k in keys)
            if combo in seen:
                continue
            seen.add(combo)
            try:
                motion = self.motion(p)
                timing = _timing(p, motion) or motion.timing or _tm.Timing()
                from ..pipeline import check_duration

                check_duration(timing, motion, p.get("duration_s"))
            except ExoOptError as exc:
                given = ", ".join(f"{k} = {v!r}" for k, v in zip(keys, combo) if v is not None)
                raise ExoOptError(f"point {i}{f' ({given})' if given else ''}: {exc}") from None

    def context(self, p: dict, reuse=None):
        """A fresh Context of the point's model with its subject and payload set.

        reuse: a Context this returned before for the same model, set again instead of a clone (the
        subject and payload are set from the model's defaults, not on top of what was set; only for
        points that set the same of them, e.g. exo_opt.sweeps.linear's anchors).
        """
        from ..anthropometry import person
        from ..model import point_mass
        from ..scaling import set_person, set_subject

        exo = not p["no_exo"]
        model = self.design.plant(exo)
        if exo not in self._contexts:
            self._contexts[exo] = model.new_context()
        ctx = self._contexts[exo].Clone() if reuse is None else reuse
        if p.get("subject") is not None:
            set_person(self.design, model.plant, ctx, person(p["subject"]))
        elif p.get("body_mass_kg") is not None:
            set_subject(self.design, model.plant, ctx, p["body_mass_kg"], p["height_m"])
        if p.get("payload_kg") is not None:
            model.plant.GetBodyByName("payload").SetSpatialInertiaInBodyFrame(ctx, point_mass(p["payload_kg"]))
        return model, ctx

    def motion(self, p: dict):
        from ..design import motion_from_file

        d = self.design
        if p.get("motion_file") is not None:
            f = p["motion_file"]
            if f not in self._motion_files:
                self._motion_files[f] = motion_from_file(f, d)
            return self._motion_files[f]
        if p.get("motion") is not None:
            return d.motion(p["motion"])
        if not d.motions:
            raise ExoOptError(f"design {d.name} has no [[motions]] to sweep")
        return d.motions[0]

    def trajectory_key(self, p: dict, motion):
        """The key under which the point's timed motion is cached, or None where the law depends on the
        Context (optimal, toppra with torque limits): then every point computes its own."""
        timing = _timing(p, motion)
        used = timing or motion.timing
        if used is not None and (_tm.laws.law(used.kind).uses_plant or used.torque_limits is not None):
            return None
        return (id(motion), timing, p["samples"], p.get("duration_s"), not p["no_exo"])  # motions are kept alive

    def trajectory(self, p: dict, motion, ctx):
        """The timed motion; cached when it does not depend on the Context (trajectory_key)."""
        from ..pipeline import motion_trajectory

        key = self.trajectory_key(p, motion)
        args = (self.design, motion, _timing(p, motion), p["samples"], p.get("duration_s"), not p["no_exo"], ctx)
        if key is None:
            return motion_trajectory(*args)
        if key not in self._trajectories:
            self._trajectories[key] = motion_trajectory(*args)
        return self._trajectories[key]


def _timing(p: dict, motion):
    """The Timing the point asks for; None keeps the motion's own (as `exo-opt torques` does)."""
    from ..motion.timing import Timing

    given = (p.get("max_vel_rad_s"), p.get("max_acc_rad_s2"), p.get("max_jerk_rad_s3"))
    if p.get("timing") is None and all(v is None for v in given):
        return None
    base = motion.timing or Timing()
    kind = p.get("timing") or base.kind
    keep = kind == base.kind
    own = (base.max_velocity, base.max_acceleration, base.max_jerk)
    vel, acc, jerk = (v if v is not None else (b if keep else None) for v, b in zip(given, own))
    return Timing(kind, vel, acc, jerk, base.torque_limits if keep else None)


# ---------------------------------------------------------------- torques

class TorquesState(DesignState):
    @property
    def parameters(self):
        return (*self.motion_params, *TIMING_PARAMS, _samples(201), *SUBJECT_PARAMS)

    @property
    def columns(self):
        return (*(c for j in self.joints for c in (f"peak_tau_{j}_Nm", f"rms_tau_{j}_Nm", f"peak_power_{j}_W")),
                "motion_time_s")

    headline = ("peak_tau_{j}_Nm",)


def torques_setup(model: str, loader: str | None) -> TorquesState:
    return TorquesState(model, loader)


def series(state: DesignState, p: dict):
    """The point's TorqueSeries, one inverse-dynamics pass (passive joints checked)."""
    from ..dynamics import torque_series
    from ..pipeline import check_passive

    model, ctx = state.context(p)
    motion = state.motion(p)
    traj = state.trajectory(p, motion, ctx)
    ts = torque_series(model.plant, ctx, model.joint_names, traj.t, traj.q, traj.v, traj.a)
    ts = _net_of_springs(state.design, model, ctx, ts)
    check_passive(state.design, ts, motion.name)
    return ts


def _net_of_springs(design, model, ctx, ts):
    """The series with the design's parallel springs' torques taken out (exo_opt.pipeline.spring_torque_term)."""
    from dataclasses import replace

    from ..pipeline import spring_torque_term

    if not design.springs:
        return ts
    tau = ts.tau - spring_torque_term(design, model, ctx, ts.q)
    return replace(ts, tau=tau, power=tau * ts.v)


def torque_results(state: TorquesState, ts) -> dict:
    """Peak and RMS torque and peak power per joint along a TorqueSeries."""
    return _torque_row(state, float(ts.t[-1]), *(x.tolist() for x in ts.summary()))


def _torque_row(state: TorquesState, motion_time_s: float, peak, rms_, power) -> dict:
    """torque_results' row from TorqueSeries.summary's arrays as lists (exo_opt.sweeps.linear.torque_summaries)."""
    keys = state.__dict__.get("_torque_keys")
    if keys is None:  # the column names once per state (a population sweep calls this per subject)
        keys = state._torque_keys = [(f"peak_tau_{j}_Nm", f"rms_tau_{j}_Nm", f"peak_power_{j}_W") for j in state.joints]
    out = {"motion_time_s": motion_time_s}
    for (kp, kr, kw), pk, rms, pw in zip(keys, peak, rms_, power):
        out[kp], out[kr], out[kw] = pk, rms, pw
    return out


def torques_run(state: TorquesState, p: dict) -> dict:
    """Peak and RMS torque and peak power per joint along the point's timed motion."""
    return torque_results(state, series(state, p))


def torques_batch(state: TorquesState, points: list[dict]) -> list:
    """torques_run for many points, torques by linearity in the inertial parameters (exo_opt.sweeps.linear)."""
    from .linear import torque_summaries

    out = []
    for x in torque_summaries(state, points):
        try:
            out.append(x if isinstance(x, BaseException) else _torque_row(state, *x[:4]))
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out.append(exc)
    return out


TORQUES = Task("torques", "peak / RMS joint torque and peak power along a timed motion of a design (any model)",
               "exo_opt.sweeps.tasks:torques_setup", "exo_opt.sweeps.tasks:torques_run",
               run_batch="exo_opt.sweeps.tasks:torques_batch")


# ---------------------------------------------------------------- timing

class TimingState(TorquesState):
    @property
    def columns(self):
        return ("motion_time_s", *(c for j in self.joints for c in
                                   (f"peak_vel_{j}_rad_s", f"peak_acc_{j}_rad_s2", f"peak_tau_{j}_Nm")))

    headline = ("motion_time_s",)


def timing_setup(model: str, loader: str | None) -> TimingState:
    return TimingState(model, loader)


def timing_results(state: TimingState, ts) -> dict:
    """The timed motion's duration and per-joint peak speed, acceleration and torque."""
    import numpy as np

    out = {"motion_time_s": float(ts.t[-1])}
    for k, j in enumerate(state.joints):
        out[f"peak_vel_{j}_rad_s"] = float(np.max(np.abs(ts.v[:, k])))
        out[f"peak_acc_{j}_rad_s2"] = float(np.max(np.abs(ts.a[:, k])))
        out[f"peak_tau_{j}_Nm"] = float(ts.peak_abs_tau[k])
    return out


def _timing_row(state: TimingState, motion_time_s: float, vel, acc, peak_tau) -> dict:
    """timing_results' row from per-joint lists (the motion's peak speeds and accelerations, the peak torques)."""
    out = {"motion_time_s": motion_time_s}
    for j, pv, pa, pt in zip(state.joints, vel, acc, peak_tau):
        out[f"peak_vel_{j}_rad_s"], out[f"peak_acc_{j}_rad_s2"], out[f"peak_tau_{j}_Nm"] = pv, pa, pt
    return out


def timing_run(state: TimingState, p: dict) -> dict:
    """The timed motion's duration and per-joint peak speed, acceleration and torque."""
    return timing_results(state, series(state, p))


def timing_batch(state: TimingState, points: list[dict]) -> list:
    """timing_run for many points (torques by linearity, exo_opt.sweeps.linear; the peak speeds and accelerations
    once per timed motion: the points of one subject map share it)."""
    import numpy as np

    from .linear import torque_summaries

    out, kept = [], {}
    summaries = torque_summaries(state, points)  # kept alive: the motions' ids below are theirs
    for x in summaries:
        try:
            if isinstance(x, BaseException):
                out.append(x)
                continue
            motion_time_s, peak_tau, _, _, motion = x
            vel_acc = kept.get(id(motion))
            if vel_acc is None:  # timing_results' maxima, per joint (the same values)
                vel_acc = kept[id(motion)] = (np.abs(motion.v).max(axis=0).tolist(), np.abs(motion.a).max(axis=0).tolist())
            out.append(_timing_row(state, motion_time_s, *vel_acc, peak_tau))
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out.append(exc)
    return out


TIMING = Task("timing", "duration and peak speed / acceleration / torque of a timed motion (toppra, ruckig, ...)",
              "exo_opt.sweeps.tasks:timing_setup", "exo_opt.sweeps.tasks:timing_run",
              run_batch="exo_opt.sweeps.tasks:timing_batch")


# ---------------------------------------------------------------- size

SIZE_JOINT_KEYS = ("drive", "motor", "gearhead", "ratio", "mass_kg", "mass_fed_back_kg", "mass_source",
                   "peak_required_Nm", "rms_required_Nm", "peak_available_Nm", "continuous_available_Nm",
                   "thermal_available_Nm", "speed_required_rad_s", "speed_available_rad_s", "line_usage",
                   "winding_temperature_C", "max_winding_temperature_C", "reflected_inertia_kg_m2", "diameter_mm",
                   "margin", "binding", "torque_verified", "n_feasible", "n_candidates",
                   # issue 20: speed ratings, transparency, capability requirements
                   "rms_speed_required_rad_s", "continuous_speed_available_rad_s", "motor_speed_peak_rad_s",
                   "motor_speed_rms_rad_s", "no_load_speed_out_rad_s", "limb_inertia_kg_m2", "reflected_inertia_ratio",
                   "friction_torque_Nm", "reverse_efficiency", "backdrive_torque_Nm", "backdrivable", "hold_torque_Nm")
SIZE_JOINT_TEXTS = ("unverified", "notes", "excluded", "unchecked_limits")
SIZE_JOINT_KEYS += ("motor_name", "gearhead_name")  # issue 25 item 4: product names beside the catalog ids  # JSON objects / lists as one text cell each
SIZE_TOTAL_KEYS = ("total_mass_kg", "iterations")
_UNIT_SUFFIXES = ("_kg_m2", "_rad_s", "_Nm", "_kg", "_C", "_mm")



def joint_column(key: str, label: str) -> str:
    """A per-joint result column: the `exo-opt size --json` key with the actuator label before its unit
    (peak_required_Nm at z4 -> peak_required_z4_Nm; margin -> margin_z4)."""
    for unit in _UNIT_SUFFIXES:
        if key.endswith(unit):
            return f"{key[:-len(unit)]}_{label}{unit}"
    return f"{key}_{label}"


class SizeState(DesignState):
    def __init__(self, model: str, loader: str | None):
        from ..actuators.torque_basis import sites_of

        super().__init__(model, loader)
        self.labels = tuple(a.label for a in self.design.actuators)
        self.sites = sites_of(self.design)
        self._drive_sets: dict = {}
        self._references: dict = {}

    @property
    def parameters(self):
        from ..actuators.sizing_run import BY_NAME, sweep_options

        return (
            Param("motions", "str", "comma-separated motions every drive must satisfy (default: all of the design's)"),
            Param("session", "str", "comma-separated [[sessions]] of the design to size for instead of single motions "
                                    "(exo_opt/actuators/session.py)"),
            Param("catalog", "path", "motor / gearhead catalog TOML (default: the packaged one)"),
            BY_NAME["mode"], BY_NAME["ambient_C"], BY_NAME["allow_unverified"], BY_NAME["paper_kits"],
            Param("count_feasible", "bool", "count every joint's feasible drives (n_feasible_<j>, as exo-opt size "
                  "--json); false: the same choice, found lightest first, n_feasible empty", default=True),
            Param("manufacturer", "str", "motor makers allowed, comma-separated (e.g. Maxon,Faulhaber; default: all)"),
            *sweep_options(), _samples(401), *SUBJECT_PARAMS)

    def load_file(self, name: str, path: str) -> None:
        if name == "catalog":
            from ..actuators.catalog import load_catalog

            load_catalog(Path(path))  # every row checked (the points' drive sets load it again, with their options)
        else:
            super().load_file(name, path)

    def check(self, names: set[str]) -> None:
        super().check(names)
        if "no_exo" in names:
            raise ExoOptError("size sizes the exoskeleton's drives: no_exo does not apply")
        if {"session", "motions"} <= names:
            raise ExoOptError("give either motions or session, not both")
        from ..actuators.sizing_run import sweep_options

        if "paper_kits" in names and names & {"manufacturer", *(q.name for q in sweep_options())}:
            raise ExoOptError("paper_kits takes no drive options (assumptions, constraints, manufacturer): the kits are "
                              "the paper's printed mass and maximum torque only")

    @property
    def columns(self):
        from ..actuators.select import MARGIN_CHECKS

        per = (*SIZE_JOINT_KEYS, *(f"margin_{c}" for c in MARGIN_CHECKS), *SIZE_JOINT_TEXTS)
        return (*(joint_column(k, j) for j in self.labels for k in per), *SIZE_TOTAL_KEYS)

    headline = ("total_mass_kg", "peak_required_{j}_Nm")

    def drive_sets(self, p: dict):
        """The point's drive sets (exo_opt.actuators.sizing.prepare_drives, as `exo-opt size` builds them from
        its options), once per process and options."""
        from ..actuators.sizing import prepare_drives
        from ..actuators.sizing_run import check_options, joint_options, sweep_options

        makers = tuple(m.strip() for m in (p.get("manufacturer") or "").replace("+", ",").split(",") if m.strip())
        o = check_options({**{q.name: p.get(q.name) for q in sweep_options()}, "ambient_C": p["ambient_C"],
                           "paper_kits": p.get("paper_kits"),
                           "manufacturer": makers or None})
        opts = joint_options(self.design, o)  # the design's [requirements] and these options, as `size` does
        motions = self.size_motions(p)  # they bound the holding states and the limb inertia (as `size` does)
        key = (p.get("catalog"), p["paper_kits"], tuple(opts.items()), p["allow_unverified"],
               tuple(m.name for m in motions))
        if key not in self._drive_sets:
            path = Path(p["catalog"]) if p.get("catalog") else None
            self._drive_sets[key] = prepare_drives(self.design, path, p["allow_unverified"], p["paper_kits"], opts,
                                                   motions)
        return self._drive_sets[key]

    def reference_basis(self, p: dict, motion, ctx):
        """The torque basis (exo_opt.actuators.torque_basis) of the first point to use this timed motion: its
        trajectory and Timing serve every point whose trajectory_key it shares (None where the law depends on
        the Context)."""
        from ..actuators.torque_basis import torque_basis

        key = self.trajectory_key(p, motion)
        if key is None:
            return None
        if key not in self._references:
            self._references[key] = torque_basis(self.design, motion, p["samples"], context=ctx)
        return self._references[key]

    def check_points(self, pts) -> None:
        """The motions of every point exist (refused before the first point, naming it), besides the timing checks."""
        super().check_points(pts)
        for i, m in enumerate(dict.fromkeys(p.get("motions") for p in pts)):
            try:
                self.size_motions({"motions": m})
            except ExoOptError as exc:
                raise ExoOptError(f"motions = {m!r}: {exc}") from None

    def size_motions(self, p: dict) -> list:
        """The motions every drive must satisfy at this point (default: all of the design's)."""
        from ..errors import parse_csv_list

        d = self.design
        if p.get("session"):  # the motions of the sessions' steps
            from ..actuators.session import design_session

            ses = [design_session(d, n.strip()) for n in p["session"].split(",") if n.strip()]
            return [d.motion(n) for n in dict.fromkeys(st.motion for x in ses for st in x.steps if st.kind == "motion")]
        names = parse_csv_list(p["motions"], "motions") if p.get("motions") is not None else []  # ',a' refused
        motions = [d.motion(n) for n in names] if names else list(d.motions)
        if not motions:
            raise ExoOptError(f"design {d.name} has no [[motions]] to size for; name them in motions = \"a,b\"")
        return motions


def size_setup(model: str, loader: str | None) -> SizeState:
    return SizeState(model, loader)


def size_point_bases(state: SizeState, p: dict) -> list:
    """The point's torque bases, one per motion: 1 + (sites) inverse-dynamics passes each (torque_basis)."""
    from ..actuators.torque_basis import torque_basis

    _, ctx = state.context({**p, "no_exo": False})
    if p.get("session"):  # one basis per session, its motion steps timed as the design says
        from ..actuators.session import design_session, session_basis

        cache: dict = {}
        return [session_basis(state.design, design_session(state.design, n.strip()), p["samples"], context=ctx,
                              cache=cache) for n in p["session"].split(",") if n.strip()]
    out = []
    for m in state.size_motions(p):
        ref = state.reference_basis(p, m, ctx)
        out.append(torque_basis(state.design, m, p["samples"], context=ctx) if ref is None else
                   torque_basis(state.design, m, p["samples"], ref.timing, ref.traj, context=ctx))
    return out


def size_run(state: SizeState, p: dict) -> dict:
    """Drive per actuated joint for the point's subject / payload over its motions (exo_opt.actuators.sizing)."""
    return size_results(state, p, size_point_bases(state, p))


def size_batch(state: SizeState, points: list[dict]) -> list:
    """size_run for many points: the torque bases by linearity in the inertial parameters (exo_opt.sweeps.linear)."""
    from .linear import size_bases

    out = []
    for p, bases in zip(points, size_bases(state, points)):
        try:
            out.append(bases if isinstance(bases, BaseException) else size_results(state, p, bases))
        except Exception as exc:  # noqa: BLE001 - the point's error row
            out.append(exc)
    return out


def size_results(state: SizeState, p: dict, bases) -> dict:
    """Size every joint on the point's torque bases as `exo-opt size` does; the columns are its --json fields."""
    from ..actuators.sizing import size_bases, sizing_json

    result = size_bases(state.drive_sets(p), bases, p["mode"], 1, p["ambient_C"], count=p["count_feasible"])
    return flatten_sizing_json(sizing_json(result))


def flatten_sizing_json(obj: dict) -> dict:
    """The scalar result columns of one `exo-opt size --json` object (see SizeState.columns)."""
    out = {k: obj[k] for k in SIZE_TOTAL_KEYS}
    for j in obj["joints"].values():
        label = j["axis"]
        for key in SIZE_JOINT_KEYS:
            out[joint_column(key, label)] = j[key]
        for check, margin in j["margins"].items():
            out[joint_column(f"margin_{check}", label)] = margin
        out[joint_column("unverified", label)] = "; ".join(f"{c}: {', '.join(f)}" for c, f in j["unverified"].items())
        out[joint_column("notes", label)] = "; ".join(j["notes"])
        out[joint_column("excluded", label)] = "; ".join(f"{why}: {n}" for why, n in j.get("excluded", {}).items())
        out[joint_column("unchecked_limits", label)] = "; ".join(j.get("unchecked_limits", {}))
    return out


SIZE = Task("size", "motor + gearhead per actuated joint (mass fed back) for a subject, payload and motions",
            "exo_opt.sweeps.tasks:size_setup", "exo_opt.sweeps.tasks:size_run", run_batch="exo_opt.sweeps.tasks:size_batch")

ENGINE_TASKS = {t.name: t for t in (TORQUES, TIMING, SIZE)}
