"""`exo-opt report DESIGN.toml --out DIR`: one folder about a designer's own exoskeleton, for a design review.

The folder (written atomically by exo_opt.report_writer.write_report, like the study reports) holds
- README.md: the design, the torques per motion, the drives chosen and every check's margin, the
  mass-versus-duration front, the assumptions, with the figures beside it;
- report.html: the same page self-contained (figures embedded as data URIs, the tables) with the
  3-D playback of every motion in a frame (playback.html beside it; both open offline);
- results.json (`schema_version`): every number of the page; the torques are those of
  `exo-opt torques DESIGN --motion M --json` (the design's own drive masses, the motion's own
  timing, 201 samples) and the sizing is `exo-opt size DESIGN --json` (all motions, defaults);
- design.png (a labelled 3-D picture of the model at its first motion's start pose),
  torques_<motion>.png, sizing.png, front_duration.png, front_transparency.png, playback.html.

Beside the single motions: each chosen drive's transparency (reflected-inertia ratio, back-drive torque,
back-drivable), the unverified checks and the requirements' mass cost (`size --json`'s
`mass_without_requirements_kg`); the design's [[sessions]] (`torques --session S --json` and
`size --session S1,... --json`); its [[springs]] (`size --springs auto --json`'s `springs`, and the
peak torques with and without the springs' torque); the mass-versus-transparency front (the lightest set
under each pair of bounds on back-drive torque and inertia ratio, exo_opt.actuators.requirements).

Sizing results are rendered generically from the `size --json` object: every field a joint
carries (its checks, margins, unverified checks and whatever a later version adds) becomes a
row of the drives table, so the report follows the sizing without code here.
"""

from __future__ import annotations

import base64
import html
import math
import re
from dataclasses import dataclass, replace
from io import BytesIO
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .errors import ExoOptError

TORQUE_SAMPLES = 201  # `exo-opt torques`' default
SIZE_SAMPLES = 401  # `exo-opt size`' default
DURATION_SCALES = (0.6, 0.75, 0.9, 1.0, 1.25, 1.5, 2.0)  # front: each fixed-duration motion's time x this
SCALED_LAWS = ("cosine", "minjerk")  # laws whose duration is given (toppra / ruckig find theirs; optimal is costly)
TEMPLATE = Path(__file__).with_name("templates") / "design_report.html"
REPORT_KIND = "design report"
VOLATILE = ("seconds",)  # wall-clock fields: in results.json, not in the page (which regenerates byte for byte)


@dataclass(frozen=True)
class DesignReport:
    """What `write` puts in the folder: results (JSON-able), README text, figures (stem -> PNG bytes), playback."""

    results: dict
    readme: str
    html: str
    figures: dict
    playback: str


# ---------------------------------------------------------------- numbers


def motion_torques(design, motion, samples: int = TORQUE_SAMPLES) -> tuple[dict, Any, Any]:
    """(the numbers `exo-opt torques --json` prints for the motion, its TorqueSeries, the TimedMotion)."""
    from .motion.timing import Timing
    from .pipeline import timed_torques

    timed = timed_torques(design, motion, None, samples)
    ts, tm = timed.series, timed.motion
    peaks = tm.peaks
    out = {
        "timing": (motion.timing or Timing()).kind, "duration_s": float(ts.t[-1]), "samples": int(len(ts.t)),
        "description": motion.description, "joints": list(ts.joints),
        "peak_abs_tau": ts.by_joint(peaks.torque), "rms_tau": ts.by_joint(ts.rms_tau),
        "peak_abs_power": ts.by_joint(ts.peak_abs_power), "peak_abs_velocity": ts.by_joint(peaks.velocity),
        "peak_abs_acceleration": ts.by_joint(peaks.acceleration), "verified_points": peaks.points,
        "units": {"peak_abs_tau": "N*m", "rms_tau": "N*m", "peak_abs_power": "W", "peak_abs_velocity": "rad/s",
                  "peak_abs_acceleration": "rad/s^2"},
    }
    return out, ts, tm


def drive_sets_of(design, motions):
    """The drive sets `exo-opt size DESIGN` sizes with and no option given: the design's [catalog] files (else the
    packaged catalog) and each joint's [requirements] (global, then its own)."""
    from pathlib import Path as _Path

    from .actuators.requirements import Requirements, design_requirements
    from .actuators.sizing import JointOptions, prepare_drives

    options = {a.label: JointOptions(requirements=Requirements(**design_requirements(design, a.label)))
               for a in design.actuators}
    catalog = _Path(",".join(design.catalog)) if design.catalog else None
    return prepare_drives(design, catalog, options=options, motions=list(motions))


def sizing(design, samples: int = SIZE_SAMPLES):
    """(size --json object or {'refused': message}, SizingResult or None, DriveSets, bases) as `exo-opt size`."""
    from .actuators.requirements import mass_without_requirements
    from .actuators.sizing import build_bases, size_bases, sizing_json

    if not design.actuators:
        return {"refused": f"design {design.name} has no [[actuators]]: nothing to size"}, None, None, None
    if not design.motions:
        return {"refused": f"design {design.name} has no [[motions]]: nothing to size for; add [[motions]]"}, \
            None, None, None
    motions = list(design.motions)
    bases = build_bases(design, motions, samples)
    drive_sets = drive_sets_of(design, motions)
    try:
        result = size_bases(drive_sets, bases)
    except ExoOptError as exc:  # no drive meets a joint: a finding of the review, stated
        return {"refused": str(exc)}, None, drive_sets, bases
    obj = sizing_json(result)
    unconstrained = mass_without_requirements(drive_sets, bases)  # as `size --json` adds it
    if unconstrained is not None:
        obj["mass_without_requirements_kg"] = unconstrained
    return obj, result, drive_sets, bases


TRANSPARENCY_FIELDS = (("reflected_inertia_kg_m2", "reflected inertia J·N² (kg·m²)"),
                       ("limb_inertia_kg_m2", "limb inertia M_jj, least (kg·m²)"),
                       ("reflected_inertia_ratio", "reflected inertia ratio J·N²/M_jj"),
                       ("friction_torque_Nm", "motor friction torque (N·m)"),
                       ("reverse_efficiency", "reverse efficiency"),
                       ("backdrive_torque_Nm", "back-drive torque at the output (N·m)"),
                       ("backdrivable", "back-drivable"))


def session_part(design, samples: int = TORQUE_SAMPLES, size_samples: int = SIZE_SAMPLES) -> dict:
    """The design's [[sessions]]: per session the torques `exo-opt torques DESIGN --session S --json` prints,
    and the sizing `exo-opt size DESIGN --session S1,S2,... --json` prints (every session together; {'refused'}
    when no drive set fits). {} without sessions."""
    from .actuators.requirements import mass_without_requirements
    from .actuators.session import session_basis, session_json, session_torques
    from .actuators.sizing import size_bases, sizing_json

    if not design.sessions:
        return {}
    sessions = list(design.sessions)
    names = list(dict.fromkeys(st.motion for ses in sessions for st in ses.steps if st.kind == "motion"))
    motions = {n: design.motion(n) for n in names}
    timings = {n: None for n in names}  # each motion's own law, as the commands without timing options
    torques = {ses.name: session_torques(design, ses.name, samples, timings, motions) for ses in sessions}
    out = {"torques": torques, "sizing": None}
    if not design.actuators:
        return out
    cache: dict = {}
    bases = [session_basis(design, ses, size_samples, None, cache=cache, motions=motions) for ses in sessions]
    sets = drive_sets_of(design, motions.values())  # the session's motions bound the requirements' states
    try:
        result = size_bases(sets, bases)
    except ExoOptError as exc:
        out["sizing"] = {"refused": str(exc)}
        return out
    result = replace(result, timings=tuple(replace(t, how=f"session: {ses.describe()}")
                                           for t, ses in zip(result.timings, sessions)))
    obj = sizing_json(result)
    obj["sessions"] = session_json(sessions, bases, result, 25.0)
    unconstrained = mass_without_requirements(sets, bases)
    if unconstrained is not None:
        obj["mass_without_requirements_kg"] = unconstrained
    out["sizing"] = obj
    return out


def springs_part(design, drive_sets, bases, samples: int = TORQUE_SAMPLES) -> dict | None:
    """A design with [[springs]]: `exo-opt size DESIGN --springs auto --json`'s `springs` object (the springs
    chosen with the drives, their loads, each drive's holding torque if its spring breaks) and, per motion, the
    peak |τ| the drives supply with the design's springs as written and without their torque (`exo-opt torques
    --json` on the design; the same arm with the springs' mass still riding with the drives, i.e. the design file
    without its [[springs]] and each drive's mass_kg raised by its springs' mass). None without springs."""
    from .actuators.cosize import co_size, cosize_json
    from .pipeline import timed_torques
    from .springs.catalog import load_spring_catalog

    if not design.springs:
        return None
    bare = replace(design, springs=())
    with_without = {}
    for m in design.motions:
        w = timed_torques(design, m, None, samples)
        wo = timed_torques(bare, m, None, samples)
        with_without[m.name] = {"with_springs": w.series.by_joint(w.motion.peaks.torque),
                                "without_springs": wo.series.by_joint(wo.motion.peaks.torque)}
    out = {"peak_abs_tau_Nm": with_without, "cosized": None}
    if drive_sets is None or bases is None:
        return out
    try:
        r = co_size(design, list(design.motions), drive_sets, bases, load_spring_catalog(design.spring_catalog))
    except ExoOptError as exc:
        out["cosized"] = {"refused": str(exc)}
        return out
    out["cosized"] = cosize_json(r)
    return out


def transparency_front(drive_sets, bases) -> dict:
    """Total drive mass against the worst back-drive torque and reflected-inertia ratio: the lightest set under each
    pair of bounds on them (exo_opt.actuators.requirements.transparency_grid, as glowinski9's sizing study) and
    the Pareto front of those sets."""
    from .actuators.requirements import (BACKDRIVE_BOUNDS_NM, INERTIA_RATIO_BOUNDS, transparency_front_json,
                                         transparency_grid)

    if drive_sets is None:
        return {"grid": [], "pareto_front": []}
    out = transparency_front_json(transparency_grid(drive_sets, bases))
    out["bounds"] = {"max_backdrive_torque_Nm": list(BACKDRIVE_BOUNDS_NM),
                     "max_reflected_inertia_ratio": list(INERTIA_RATIO_BOUNDS)}
    return out


def duration_front(design, drive_sets, samples: int = SIZE_SAMPLES, scales: Sequence[float] = DURATION_SCALES) -> dict:
    """Total drive mass against motion time: every cosine / minimum-jerk motion's duration x each scale, sized
    together with the design's other motions (their own timing), as `exo-opt size --duration S` would per motion.

    Empty `points` when no motion has a given duration. A scale refused (a speed limit broken, no drive)
    is kept with the reason.
    """
    from .actuators.sizing import build_bases, size_bases
    from .motion.timing import Timing

    scalable = [m.name for m in design.motions if (m.timing or Timing()).kind in SCALED_LAWS]
    out = {"scaled_motions": scalable, "laws": list(SCALED_LAWS), "points": []}
    if not scalable or drive_sets is None:
        return out
    for s in scales:
        motions = [replace(m, duration_s=m.duration_s * s) if m.name in scalable else m for m in design.motions]
        point = {"scale": float(s), "durations_s": {m.name: float(m.duration_s) for m in motions if m.name in scalable}}
        try:
            r = size_bases(drive_sets, build_bases(design, motions, samples), count=False)
            point.update(total_mass_kg=float(r.total_mass_kg),
                         drives={site.joint: r.selections[site.label].best.drive_id for site in r.sites})
        except ExoOptError as exc:
            point.update(total_mass_kg=None, refused=str(exc))
        out["points"].append(point)
    return out


def assumptions(design, size_obj: Mapping) -> list[str]:
    """The statements the numbers rest on: the report's own, then the sizing's (shared and per joint)."""
    out = [
        "torques: inverse dynamics on the Drake model with the design's own drive masses ([[actuators]] mass_kg), "
        f"each motion timed by its own law (cosine unless it names one), {TORQUE_SAMPLES} samples, peaks verified "
        "on the law's dense check (as `exo-opt torques --json`)",
        f"sizing: `exo-opt size` defaults: every motion of the design, sequential mode, packaged catalog, "
        f"{SIZE_SAMPLES} samples, 25 °C ambient, every check of a selected drive made",
        f"mass-versus-duration front: the duration of every {'/'.join(SCALED_LAWS)} motion times "
        f"{', '.join(f'{s:g}' for s in DURATION_SCALES)}, the other motions as timed",
    ]
    shared = (size_obj.get("assumptions") or {}).get("statements") or []
    out += [f"sizing: {s}" for s in shared]
    for joint, j in (size_obj.get("joints") or {}).items():
        own = (j.get("assumptions") or {}).get("statements") or []
        out += [f"sizing at {joint}: {s}" for s in own if s not in shared]
        out += [f"{joint}: {n}" for n in j.get("notes", [])]
    out += [f"sizing: {n}" for n in size_obj.get("notes", [])]
    return list(dict.fromkeys(out))


# ---------------------------------------------------------------- figures


def _posed(design):
    """(model, plant, context) at the first motion's start pose (the default pose without motions)."""
    from .pipeline import endpoints

    model = design.plant()
    plant = model.plant
    ctx = model.new_context()
    q0 = endpoints(model, design.motions[0])[0] if design.motions else model.default_q
    positions = plant.GetPositions(ctx)
    for k, name in enumerate(model.joint_names):
        positions[plant.GetJointByName(name).position_start()] = q0[k]
    plant.SetPositions(ctx, positions)
    return model, plant, ctx


def _draw_joints(ax, design, model, plant, ctx) -> list:
    """Joints as grey dots, those at one origin under one label ("z2, z3, z4"); their positions (mm)."""
    groups: list[tuple[np.ndarray, list[str]]] = []
    P = []
    for name in model.joint_names:
        p = 1e3 * plant.GetJointByName(name).frame_on_child().CalcPoseInWorld(ctx).translation()
        P.append(p)
        label = next((a.label for a in design.actuators if a.joint == name), None)
        short = (label or name) + ("" if label is not None else " (passive)")
        for q, names in groups:
            if np.linalg.norm(q - p) < 1.0:  # mm
                names.append(short)
                break
        else:
            groups.append((p, [short]))
    for p, names in groups:
        ax.scatter(*p, s=40, color="#404048", depthshade=False)
        ax.text(*p, ", ".join(names) + "  ", fontsize=8, color="#202024", ha="right")
    return P


def _draw_masses(ax, design, plant, ctx) -> list:
    """Centres of mass (area ∝ mass; drives red squares) and the payload; their positions (mm)."""
    from .model import body_names

    P = []
    drive_bodies = {a.drive_body: a for a in design.actuators}
    for name in body_names(plant):
        body = plant.GetBodyByName(name)
        m = float(body.get_mass(ctx))
        if not (math.isfinite(m) and m > 0):
            continue
        p = 1e3 * plant.EvalBodyPoseInWorld(ctx, body).multiply(np.asarray(body.CalcCenterOfMassInBodyFrame(ctx)))
        a = drive_bodies.get(name)
        if a is not None:
            ax.scatter(*p, s=30 + 60 * m, marker="s", color="tab:red", depthshade=False)
            ax.text(*p, f"  drive {a.label} {m:.3g} kg", fontsize=7, color="tab:red")
        else:
            ax.scatter(*p, s=30 + 60 * m, color="tab:orange", alpha=0.8, depthshade=False)
            ax.text(*p, f"  {name} {m:.3g} kg", fontsize=7, color="#8a4a00")
        P.append(p)
    if design.payload is not None and design.payload.mass_kg > 0:
        pl = design.payload
        X = plant.EvalBodyPoseInWorld(ctx, plant.GetBodyByName(pl.body))
        p = 1e3 * X.multiply(np.asarray(pl.offset_m, float))
        ax.scatter(*p, s=30 + 60 * pl.mass_kg, marker="D", color="black", depthshade=False)
        ax.text(*p, f"  payload {pl.mass_kg:.3g} kg", fontsize=7)
        P.append(p)
    return P


def design_figure(design):
    """A labelled 3-D picture of the model at the first motion's start pose (default pose without motions):
    links joint to joint, joints, centres of mass (area ∝ mass), drive sites and the payload."""
    import matplotlib.pyplot as plt

    from . import plots
    from .playback import _segments

    model, plant, ctx = _posed(design)
    fig = plt.figure(figsize=(9.0, 6.5))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    P = []
    for body, a, b in _segments(plant):
        X = plant.EvalBodyPoseInWorld(ctx, body)
        pa, pb = 1e3 * X.multiply(a), 1e3 * X.multiply(b)
        ax.plot(*zip(pa, pb), color="#35598f", linewidth=3, solid_capstyle="round")
        P += [pa, pb]
    P += _draw_joints(ax, design, model, plant, ctx) + _draw_masses(ax, design, plant, ctx)
    X = np.array(P) if P else np.zeros((1, 3))
    lo, hi = X.min(axis=0), X.max(axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2 * 1.1, 1.0)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (mm)"), ax.set_ylabel("y (mm)"), ax.set_zlabel("z (mm)")
    ax.locator_params(nbins=5)
    ax.view_init(elev=20, azim=-60)
    pose = f"start pose of {design.motions[0].name}" if design.motions else "default pose"
    ax.set_title(f"{design.name} at the {pose}: links (blue), joints (grey), centres of mass (orange, area ∝ mass), "
                 "drives (red), payload (black)", fontsize=8)
    plots.apply_style(fig)
    return fig


def front_figure(front: Mapping, design_name: str, sized_mass_kg: float | None):
    """Total drive mass against the scale of the fixed-duration motions' time (refused scales marked)."""
    import matplotlib.pyplot as plt

    from . import plots

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    pts = [p for p in front["points"] if p["total_mass_kg"] is not None]
    ax.plot([p["scale"] for p in pts], [p["total_mass_kg"] for p in pts], "o-", label="lightest drives found")
    refused = [p["scale"] for p in front["points"] if p["total_mass_kg"] is None]
    if refused:
        y = min((p["total_mass_kg"] for p in pts), default=0.0)
        ax.plot(refused, [y] * len(refused), "rx", ms=9, label="refused (no drive, or a speed limit)")
    if sized_mass_kg is not None:
        ax.plot([1.0], [sized_mass_kg], "k*", ms=12, label="the design's own durations")
    ax.set_xlabel(f"duration of {', '.join(front['scaled_motions'])} / the design's (×)")
    ax.set_ylabel("total drive mass (kg)")
    ax.set_title(f"{design_name}: drive mass against motion duration", fontsize=9)
    ax.grid(alpha=0.3)
    plots.legend_outside(ax)
    plots.apply_style(fig)
    return fig


def transparency_figure(front: Mapping, design_name: str):
    """Total drive mass against the worst back-drive torque, the worst reflected-inertia ratio as colour: every
    feasible set of the bounds grid, the Pareto front marked."""
    import matplotlib.pyplot as plt

    from .plots import STYLE, apply_style, quantity_label

    pts = [g for g in front["grid"] if g["total_mass_kg"] is not None and g["worst_backdrive_Nm"] is not None]
    par = [p for p in front["pareto_front"] if p["worst_backdrive_Nm"] is not None]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    sc = ax.scatter([p["worst_backdrive_Nm"] for p in pts], [p["total_mass_kg"] for p in pts],
                    c=[p["worst_inertia_ratio"] for p in pts], cmap="viridis", s=36, label="lightest set under a bound pair")
    ax.plot([p["worst_backdrive_Nm"] for p in par], [p["total_mass_kg"] for p in par], "o", mfc="none", mec="C3",
            ms=11, label="Pareto front (mass, back-drive, inertia ratio)")
    fig.colorbar(sc, ax=ax, label="worst reflected inertia ratio J·N²/M_jj")
    ax.set_xlabel(quantity_label("worst_backdrive_torque_Nm"))
    ax.set_ylabel(quantity_label("total_drive_mass_kg"))
    ax.set_title(f"{design_name}: drive mass against transparency")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=STYLE["legend.fontsize"])
    apply_style(fig)
    return fig


def png_bytes(fig) -> bytes:
    """The figure as PNG bytes, drawn as the study reports draw theirs (exo_opt.report_writer.save_png); closed."""
    import matplotlib.pyplot as plt

    from .report_writer import save_png

    buffer = BytesIO()
    try:
        save_png(fig, buffer)
    finally:
        plt.close(fig)
    return buffer.getvalue()


# ---------------------------------------------------------------- generic tables of JSON objects


def flatten(value: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """(dotted key, scalar) pairs of a JSON value: dicts recursed, lists of scalars joined; lists of objects
    are left to `object_lists`; an empty dict or list is 'none'."""
    if isinstance(value, Mapping):
        if not value:
            return [(prefix, "none")]
        out = []
        for k, v in value.items():
            if isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v):
                continue
            out += flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    if isinstance(value, list):
        if not value:
            return [(prefix, "none")]
        from .report_blocks import cell

        return [(prefix, "; ".join(cell(x) for x in value))]
    return [(prefix, value)]


def object_lists(value: Mapping) -> dict[str, list[Mapping]]:
    """The fields of an object holding lists of objects (e.g. a joint's ranked candidates `top`)."""
    return {k: v for k, v in value.items() if isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v)}


def transposed_rows(objects: Mapping[str, Mapping]) -> tuple[list[str], list[list[Any]]]:
    """(header, rows) of per-name objects: one row per dotted field (union in first-seen order), one column per name."""
    flat = {name: dict(flatten(obj)) for name, obj in objects.items()}
    keys = list(dict.fromkeys(k for f in flat.values() for k in f))
    return ["field", *objects], [[k, *(flat[n].get(k, "—") for n in objects)] for k in keys]


def field_label(key: str) -> str:
    """'peak_required_Nm' -> 'peak required (N·m)'; 'margins.rms_torque' -> 'margins: rms torque' (plots.quantity_label)."""
    from .plots import quantity_label

    parts = key.split(".")
    last = quantity_label(parts[-1])
    if len(parts) == 1:
        return last
    return parts[0].replace("_", " ") + ": " + " ".join([*(p.replace("_", " ") for p in parts[1:-1]), last])


# ---------------------------------------------------------------- the report


def build(design, samples: int = TORQUE_SAMPLES, size_samples: int = SIZE_SAMPLES, playback: bool = True) -> DesignReport:
    """Compute everything the folder holds for a design (exo_opt.design.Design)."""
    from .design_facts import design_summary
    from .playback import design_clip, design_playback_html
    from .plots import torques_figure

    summary = design_summary(design)
    summary.pop("motions_checked", None)  # the torques section holds them
    figures: dict[str, bytes] = {"design": png_bytes(design_figure(design))}
    torques = {}
    kinds = design.plant().joint_kinds
    for m in design.motions:
        numbers, ts, tm = motion_torques(design, m, samples)
        lim = tm.limits
        title = f"{design.name}, {m.name}: {numbers['timing']} timing, {ts.t[-1]:.4g} s"
        stem = f"torques_{_stem(m.name)}"
        figures[stem] = png_bytes(torques_figure(ts, kinds, lim.lower, lim.upper, lim.velocity, lim.torque, title))
        torques[m.name] = {**numbers, "figure": f"{stem}.png"}
    size_obj, result, drive_sets, bases = sizing(design, size_samples)
    if result is not None:
        from .actuators.operating_points import sizing_operating_points
        from .plots import sizing_figure

        points = sizing_operating_points(design, result, list(design.motions), drive_sets, size_samples, bases)
        figures["sizing"] = png_bytes(sizing_figure(points, f"{design.name}: required against available, per drive"))
    front = duration_front(design, drive_sets, size_samples) if result is not None else \
        {"scaled_motions": [], "laws": list(SCALED_LAWS), "points": []}
    if front["points"]:
        figures["front_duration"] = png_bytes(front_figure(front, design.name, size_obj.get("total_mass_kg")))
    tfront = transparency_front(drive_sets, bases) if result is not None else {"grid": [], "pareto_front": []}
    if tfront["pareto_front"]:
        figures["front_transparency"] = png_bytes(transparency_figure(tfront, design.name))
    sessions = session_part(design, samples, size_samples)
    springs = springs_part(design, drive_sets if result is not None else None, bases, samples)
    results = {
        "report": REPORT_KIND,
        "design": summary,
        "torques": torques,
        "sizing": size_obj,
        "sessions": sessions,
        "springs": springs,
        "fronts": {"mass_vs_duration": front, "mass_vs_transparency": tfront},
        "assumptions": assumptions(design, size_obj),
        "figures": [f"{s}.png" for s in figures],
        "playback": "playback.html" if playback else None,
    }
    page = ""
    if playback and design.motions:
        page = design_playback_html(design, [design_clip(design, m, samples=samples) for m in design.motions],
                                    title=f"{design.name}: {', '.join(m.name for m in design.motions)}")
    elif playback:
        results["playback"] = None
    from .report_writer import stamped, to_jsonable

    results = stamped(to_jsonable(results))
    return DesignReport(results, readme(results), html_page(results, figures), figures, page)


def _stem(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _design_section(results: Mapping) -> list:
    """The design: file, model, gravity, the figure, joints, bodies, drive sites, payload, warnings."""
    d = results["design"]
    blocks = [("text", f"Design file `{d['design']}`, model `{d['model_file']}`, gravity "
                       f"({', '.join(f'{g:g}' for g in d['gravity_m_s2'])}) m/s². Total mass {d['total_mass_kg']:.4g} kg."),
              ("figure", "design.png"),
              ("table", (["joint", "type", "lower", "upper", "unit", "actuator"],
                         [[j["joint"], j["type"], j["lower"], j["upper"], j["unit"], j["actuator"] or "passive"]
                          for j in d["joints"]])),
              ("table", (["body", "mass (kg)"], [[b, m] for b, m in d["bodies_kg"].items()]))]
    if d["actuators"]:
        blocks.append(("table", (["actuator", "joint", "drive body", "site", "offset (m)", "drive mass (kg)", "added"],
                                 [[a["label"], a["joint"], a["drive_body"], a["site"], a["offset_m"], a["drive_mass_kg"],
                                   a["added_by_design"]] for a in d["actuators"]])))
    if d.get("payload"):
        p = d["payload"]
        blocks.append(("text", f"Payload {p['mass_kg']:g} kg on `{p['body']}` at {p['offset_m']} m."))
    blocks += [("text", f"Warning: {w}") for w in d.get("warnings", [])]
    return blocks


def _torques_section(results: Mapping) -> list:
    """Per motion the peaks `torques --json` prints (the reports' shared torque table) and its figure."""
    from .report_blocks import TORQUE_COLUMNS, torque_label, torque_table

    blocks = [("text", "Per motion, as `exo-opt torques DESIGN --motion M --json` prints it (the design's drive "
                       "masses; N·m, W, rad/s).")]
    for name, t in results["torques"].items():
        blocks.append(("text", f"**{name}**{': ' + t['description'] if t.get('description') else ''} — {t['timing']} "
                               f"timing, {t['duration_s']:.4g} s, {t['samples']} samples (limits verified at "
                               f"{t['verified_points']} states)."))
        cols = {torque_label(k): {j: t[k][j] for j in t["joints"]} for k in TORQUE_COLUMNS}
        blocks.append(("table", torque_table({name: cols}, motion_column=False)))
        blocks.append(("figure", t["figure"]))
    for name, tau in results["design"].get("static_torque_at_end_Nm", {}).items():
        blocks.append(("text", f"Static torque holding the end pose of {name} (N·m): "
                               + ", ".join(f"{j} {v:.4g}" for j, v in tau.items()) + "."))
    return blocks


def _drives_section(results: Mapping) -> list:
    """The sizing: the selected drives (the reports' shared drive table), then every field of `size --json`."""
    from .report_blocks import drive_table

    s = results["sizing"]
    if "refused" in s:
        return [("text", f"Sizing refused: {s['refused']}")]
    top = {k: v for k, v in s.items() if (not isinstance(v, (Mapping, list)) or k in ("motions",)) and k not in VOLATILE}
    blocks = [("text", "The selected drives (product names; N·m, rad/s, kg·m²; margin = 1 − required/available of "
                       "the binding check; ≥: the gearhead's inertia unknown, J·N² counts the rotor only):"),
              ("table", drive_table(s["joints"])),
              ("text", "As `exo-opt size DESIGN --json` prints it: per joint every field of the sizing "
                       "(required and available values, the binding check, every check's margin "
                       "1 − required/available, unverified checks)."),
              ("table", (["", "value"], [[field_label(k), v] for k, v in flatten(top)]))]
    header, rows = transposed_rows(s["joints"])
    blocks.append(("table", (header, [[field_label(r[0]), *r[1:]] for r in rows])))
    blocks.append(("text", "Unverified checks: " + (_unverified(s["joints"]) or
                                                    "none (every check of every selected drive was made).")))
    for joint, j in s["joints"].items():
        for key, items in object_lists(j).items():
            cols = list(dict.fromkeys(k for it in items for k in it))
            blocks += [("text", f"{joint}: {key}"), ("table", (cols, [[it.get(c, "—") for c in cols] for it in items]))]
    for key, value in s.items():
        if isinstance(value, Mapping) and value and all(isinstance(v, Mapping) for v in value.values()) \
                and key != "joints":
            header, rows = transposed_rows(value)
            blocks += [("text", f"{field_label(key)}:"),
                       ("table", (header, [[field_label(r[0]), *r[1:]] for r in rows]))]
    if "sizing.png" in results["figures"]:
        blocks.append(("figure", "sizing.png"))
    return blocks


def _unverified(joints: Mapping) -> str:
    """'z2: rms_torque; …' of the joints with unverified checks ('' when none)."""
    return "; ".join(f"{j}: {', '.join(map(str, v['unverified']))}" for j, v in joints.items() if v.get("unverified"))


def _duration_section(f: Mapping) -> list:
    if not f["points"]:
        return [("text", "No front: no motion of the design is timed over a given duration (cosine or minimum "
                         "jerk), or no drive was sized.")]
    return [("text", f"The durations of {', '.join(f['scaled_motions'])} (the motions timed over a given "
                     "duration) scaled, every motion sized together, as above."),
            ("table", (["scale", "durations (s)", "total drive mass (kg)", "note"],
                       [[p["scale"], ", ".join(f"{k} {v:.4g}" for k, v in p["durations_s"].items()),
                         p["total_mass_kg"], p.get("refused", "")] for p in f["points"]])),
            ("figure", "front_duration.png")]


def _transparency_front_section(tf: Mapping, figures: Sequence[str]) -> list:
    blocks = [("text", "The lightest drive set when every joint's back-drive torque and reflected-inertia ratio "
                       "J·N²/M_jj are bounded (on top of the design's own requirements; — = no bound), every "
                       "motion sized together; the Pareto front: the sets no other set beats in mass, worst "
                       "back-drive torque and worst ratio at once."),
              ("table", (["max back-drive (N·m)", "max ratio", "total drive mass (kg)", "worst back-drive (N·m)",
                          "worst ratio", "note"],
                         [[g["max_backdrive_torque_Nm"], g["max_reflected_inertia_ratio"], g["total_mass_kg"],
                           g["worst_backdrive_Nm"], g["worst_inertia_ratio"], g["refused"] or ""] for g in tf["grid"]])),
              ("text", "Pareto front:"),
              ("table", (["total drive mass (kg)", "worst back-drive (N·m)", "worst ratio",
                          "max back-drive bound (N·m)", "max ratio bound"],
                         [[p["total_mass_kg"], p["worst_backdrive_Nm"], p["worst_inertia_ratio"],
                           p["max_backdrive_torque_Nm"], p["max_reflected_inertia_ratio"]] for p in tf["pareto_front"]]))]
    if "front_transparency.png" in figures:
        blocks.append(("figure", "front_transparency.png"))
    return blocks


def sections(results: Mapping) -> list[tuple[str, list[tuple[str, Any]]]]:
    """The report as (heading, blocks); a block is ('text', str), ('table', (header, rows[, formats])),
    ('figure', file), ('list', [str]). README.md and report.html render the same blocks (exo_opt.report_blocks)."""
    out = [("The design", _design_section(results))]
    if results.get("playback"):
        out.append(("Playback", [("text", "Every motion of the design in turn, in 3-D (drag to orbit, scroll to zoom): "
                                          "[playback.html](playback.html), offline.")]))
    out += [("Torques per motion", _torques_section(results)), ("Drives", _drives_section(results))]
    out += _sizing_extras(results)
    out.append(("Drive mass against motion duration", _duration_section(results["fronts"]["mass_vs_duration"])))
    tf = results["fronts"].get("mass_vs_transparency") or {"grid": [], "pareto_front": []}
    if tf["grid"]:
        out.append(("Drive mass against transparency", _transparency_front_section(tf, results["figures"])))
    out.append(("Assumptions", [("list", results["assumptions"])]))
    return out


def _requirements_section(s: Mapping) -> list:
    """Transparency of each chosen drive, the unverified checks and the requirements' mass cost."""
    joints = s["joints"]
    rows = [[label, *[joints[j].get(k) for j in joints]] for k, label in TRANSPARENCY_FIELDS
            if any(k in joints[j] for j in joints)]
    blocks = [("text", "What the wearer feels through each chosen drive (exo_opt.actuators.requirements: "
                       "back-drive torque τ_f·N/η_back, reflected inertia against the joint's least own inertia)."),
              ("table", (["", *joints], rows)),
              ("text", "Unverified checks: " + (_unverified(joints) or "none."))]
    plain = s.get("mass_without_requirements_kg")
    if plain is None:
        blocks.append(("text", "Requirements: none of the design's joints has a capability or transparency "
                               "requirement, so they cost no mass."))
    elif isinstance(plain, str):
        blocks.append(("text", f"Requirements: without them the sizing finds {plain}."))
    else:
        blocks.append(("text", f"Requirements' mass cost: {s['total_mass_kg']:.4g} kg with the design's "
                               f"requirements, {plain:.4g} kg without ({s['total_mass_kg'] - plain:+.4g} kg)."))
    return blocks


def _sessions_section(ses: Mapping) -> list:
    """Per session its torques (`torques --session S --json`) and the sizing of every session together."""
    blocks = [("text", "Per session, as `exo-opt torques DESIGN --session S --json` prints it (the design's "
                       "drive masses; RMS over one period).")]
    for name, t in ses["torques"].items():
        blocks.append(("text", f"**{name}**: {t['steps']}, period {t['period_s']:.4g} s."))
        blocks.append(("table", (["joint", "peak |τ| (N·m)", "RMS τ (N·m)", "peak |q̇| (rad/s)"],
                                 [[j, r["peak_Nm"], r["rms_Nm"], r["peak_speed_rad_s"]] for j, r in t["joints"].items()])))
    z = ses.get("sizing")
    if z is not None and "refused" in z:
        blocks.append(("text", f"Sizing for the sessions refused: {z['refused']}"))
    elif z is not None:
        blocks.append(("text", f"Sized for every session together, as `exo-opt size DESIGN --session "
                               f"{','.join(ses['torques'])} --json`: total drive mass {z['total_mass_kg']:.4g} kg."))
        blocks.append(("table", (["joint", "drive", "mass (kg)", "binding", "margin", "RMS required (N·m)", "winding °C"],
                                 [[j, v.get("drive"), v.get("mass_kg"), v.get("binding"), v.get("margin"),
                                   v.get("rms_required_Nm"), v.get("winding_temperature_C")]
                                  for j, v in z["joints"].items()])))
        blocks += [("text", f"{name}: {x['assumption']}") for name, x in z.get("sessions", {}).items()]
    return blocks


def _springs_section(sp: Mapping) -> list:
    """Peak torques with and without the design's springs; the springs chosen with the drives (the reports' shared
    spring table, with what each drive must hold if its spring breaks)."""
    from .report_blocks import cell, spring_table

    rows = [[m, j, x["with_springs"][j], x["without_springs"][j]]
            for m, x in sp["peak_abs_tau_Nm"].items() for j in x["with_springs"]]
    blocks = [("text", "Peak |τ| the drives supply per motion with the design's springs as written and without "
                       "their torque (their mass still carried with the drives; N·m, `exo-opt torques --json`)."),
              ("table", (["motion", "joint", "with springs", "without springs"], rows))]
    c = sp.get("cosized")
    if c is not None and "refused" in c:
        blocks.append(("text", f"Springs chosen with the drives: refused: {c['refused']}"))
    elif c is not None:
        blocks.append(("text", f"Springs chosen with the drives, as `exo-opt size DESIGN --springs auto --json`: "
                               f"drives {c['drive_mass_kg']:.4g} kg + springs {c['spring_mass_kg']:.4g} kg = "
                               f"{c['total_mass_kg']:.4g} kg (drives alone, no springs: {cell(c['drives_alone_kg'])} kg). "
                               f"Largest extension and force along the motions; if a spring breaks (spring failure: "
                               f"{c['spring_failure']}), its drive must hold the joint alone:"))
        blocks.append(("table", spring_table(c)))
    return blocks


def _sizing_extras(results: Mapping) -> list[tuple[str, list]]:
    """Sections of the sizing's transparency and requirements' cost, the sessions and the springs."""
    out = []
    if "refused" not in results["sizing"]:
        out.append(("Transparency and requirements", _requirements_section(results["sizing"])))
    if results.get("sessions"):
        out.append(("Sessions", _sessions_section(results["sessions"])))
    if results.get("springs"):
        out.append(("Parallel springs", _springs_section(results["springs"])))
    return out


def readme(results: Mapping) -> str:
    """README.md of the folder (markdown; figures beside it), the blocks through exo_opt.report_blocks."""
    from .report_blocks import bullets, md_table

    d = results["design"]
    lines = [f"# Design report: {d['model']}", "",
             f"Written by `exo-opt report {d['design']}` (exo_opt {results.get('exo_opt_version', '')}). "
             "`report.html` is this page with the figures embedded and the 3-D playback; every number is in "
             "`results.json`.".replace(" ()", ""), ""]
    render = {"text": lambda v: v, "figure": lambda v: f"![{v}]({v})", "table": lambda v: md_table(*v),
              "list": bullets}
    for heading, blocks in sections(results):
        lines += [f"## {heading}", ""]
        for kind, value in blocks:
            lines += [render[kind](value), ""]
    return "\n".join(lines)


def _md_inline(text: str) -> str:
    """Escaped text with **bold**, `code` and [label](href) of the blocks as HTML."""
    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
    return re.sub(r"\[(.+?)\]\((.+?)\)", r'<a href="\2">\1</a>', t)


def _html_table(header: Sequence, rows: Sequence[Sequence], formats=None) -> str:
    """A table block as HTML, its cells as the Markdown's (exo_opt.report_blocks.cell)."""
    from .report_blocks import cell

    specs = list(formats) if isinstance(formats, (list, tuple)) else [formats] * len(header)
    head = "".join(f"<th>{html.escape(cell(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(cell(c, s))}</td>" for c, s in zip(row, specs)) + "</tr>"
                   for row in rows)
    return f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def html_page(results: Mapping, figures: Mapping[str, bytes]) -> str:
    """report.html: every block of `sections`, the figures as data URIs, the playback in a frame."""
    from string import Template

    def figure(value):
        data = base64.b64encode(figures[Path(value).stem]).decode("ascii")
        return (f'<figure><img class="figure" alt="{html.escape(value)}" src="data:image/png;base64,{data}">'
                f'<figcaption>{html.escape(value)}</figcaption></figure>')

    render = {"text": lambda v: f"<p>{_md_inline(v)}</p>", "figure": figure, "table": lambda v: _html_table(*v),
              "list": lambda v: "<ul>" + "".join(f"<li>{_md_inline(x)}</li>" for x in v) + "</ul>"}
    body = []
    for heading, blocks in sections(results):
        body.append(f"<h2>{html.escape(heading)}</h2>")
        body += [render[kind](value) for kind, value in blocks]
        if heading == "Playback":
            body.append('<iframe id="playback" src="playback.html" title="3-D playback"></iframe>')
    d = results["design"]
    return Template(TEMPLATE.read_text()).substitute(
        title=html.escape(f"Design report: {d['model']}"), design=html.escape(d["design"]), body="\n".join(body))


REPORT_MARKERS = ("report.html", "results.json")  # a folder holding both is a design report (write below)


def check_report_folder(out_dir) -> Path:
    """The report folder `out_dir`, checked before any computing: writable (exo_opt.report_writer.check_writable), and,
    when it exists, empty or a design report already (REPORT_MARKERS). The folder is replaced as a whole, so
    any other existing folder (the current folder for `--out ''` or `.`, a folder of one's own files) is refused
    rather than deleted (issue 26, second pass)."""
    from .errors import ExoOptError
    from .report_writer import check_writable

    if str(out_dir).strip() in ("", "."):
        raise ExoOptError(f"--out {str(out_dir)!r} is the current folder, which the report would replace with all "
                          "its files (not a report folder); give a new folder, e.g. --out report")
    out = check_writable(Path(out_dir))
    if out.is_dir():
        from .files import check_folder_writable

        check_folder_writable(out, "--out")  # one nobody can write in (/proc, read-only) is refused as such first
        names = sorted(x.name for x in out.iterdir())
        if names and not all((out / m).is_file() for m in REPORT_MARKERS):
            raise ExoOptError(f"--out {out} exists and is not a report folder (it holds {names[0]!r}"
                              f"{f' and {len(names) - 1} more' if len(names) > 1 else ''}); the report replaces "
                              "its folder as a whole: give a new or empty folder")
    return out


def write(design, out_dir, samples: int = TORQUE_SAMPLES, size_samples: int = SIZE_SAMPLES) -> tuple[Path, DesignReport]:
    """Build the report of a design and write its folder atomically (exo_opt.report_writer.write_report)."""
    from .report_writer import write_report

    out = check_report_folder(out_dir)  # before any computing
    rep = build(design, samples, size_samples)
    files: dict[str, str | bytes] = {f"{stem}.png": data for stem, data in rep.figures.items()}
    files["report.html"] = rep.html
    if rep.playback:
        files["playback.html"] = rep.playback
    return write_report(out, rep.readme, rep.results, files=files), rep
