"""reports/glowinski, section "Parallel springs": drives alone against drives + springs chosen together.

For each motion set (the three variants together and each alone) and each gear-ratio cap (none, 100, 50):
the drives alone (exo_opt.actuators.sizing), and drives with parallel springs co-selected over the whole
chain with mass feedback (exo_opt.actuators.cosize, `exo-opt size glowinski9 --springs auto`: a zero-free-
length spring across every actuated joint, then the nearest catalog springs). Beside them a CORDS-style
comparison: one linear torsion spring per joint, each fitted once to its own joint's drives-alone torque
(no mass feedback into the springs), sized by the same engine with the same checks; CORDS's springs are
linear torsion springs chosen one joint at a time and the packaged catalog has no torsion row, so both
sides' continuous springs are custom parts under the same material model (exo_opt.springs.parallel.MATERIAL).
Every number is computed here; the words are templates/springs.md.j2, the spring table the design report's
(exo_opt.report_blocks).
"""

from __future__ import annotations

import math

import numpy as np

from . import model as dev
from ...errors import ExoOptError

SAMPLES = 201  # per motion: co-selection sizes some 40 times per case
CAPS = (None, 100, 50)
ALL = "all three"
FIGURE_CAP = 50
# CORDS-style torsion springs: stiffness within 0-50 N·m/rad, neutral angle within one turn (our bounds)
TORSION_BOUNDS = dict(stiffness=(0.0, 50.0), neutral_rad=(-2 * math.pi, 2 * math.pi))


def _torsion_candidates(design):
    from ...springs.parallel import ParallelSpring, SpringBounds

    return tuple(ParallelSpring(f"{a.label}_torsion", "torsion", a.joint, a.label, 0.0,
                                bounds=SpringBounds(**TORSION_BOUNDS)) for a in design.actuators)


_SETUP: dict = {}  # samples -> (design, motion names, torque bases, spring catalog rows): the last one made


def compute(samples: int = SAMPLES, caps=CAPS) -> dict:
    """Every case of the section: {(motion set, cap): {"alone", "springs", "cords"} or refusal messages}; caps: the
    gear-ratio caps to compute (a subset of CAPS: each cap's cases are independent of the others', so the study
    runner computes them in separate parts and `merge` joins them)."""
    from ...actuators.drive import DriveConstraints
    from ...actuators.sizing import JointOptions, build_bases, prepare_drives, size_bases
    from ...springs.catalog import load_spring_catalog
    from ...actuators.cosize import co_size

    if samples not in _SETUP:  # one process computing several caps' parts builds these once (the same objects,
        design = dev.design()  # so the sizing memos, keyed on them, serve every cap)
        names = tuple(m.name for m in design.motions)
        _SETUP.clear()
        _SETUP[samples] = (design, names, build_bases(design, names, samples), load_spring_catalog())
    design, names, all_bases, rows = _SETUP[samples]
    sets = {ALL: names, **{n: (n,) for n in names}}
    by_name = dict(zip(names, all_bases))
    out = {}
    for cap in caps:
        opts = None if cap is None else JointOptions(constraints=DriveConstraints(max_ratio=float(cap)))
        drive_sets = prepare_drives(design, options=opts)
        for label, motion_names in sets.items():
            bases = [by_name[n] for n in motion_names]
            motions = [design.motion(n) for n in motion_names]
            case = {}
            try:
                case["alone"] = size_bases(drive_sets, bases, count=False)
            except ExoOptError as exc:
                case["alone"] = str(exc)
            variants = [("springs", {}),
                        ("cords", {"candidates": _torsion_candidates(design), "catalog_stage": False, "rounds": 1})]
            if label == ALL:
                variants.append(("hold", {"spring_failure": "hold"}))
            for key, kw in variants:
                try:
                    case[key] = co_size(design, motions, drive_sets, bases, rows, **kw)
                except ExoOptError as exc:
                    case[key] = str(exc)
            out[(label, cap)] = case
    return {"cases": out, "samples": samples, "sets": list(sets)}


def merge(pieces) -> dict:
    """compute()'s result from the results of compute(caps=...) over disjoint caps, in CAPS order (the cases'
    order, which the tables and results.json follow)."""
    pieces = list(pieces)
    cases = {}
    for cap in CAPS:
        for p in pieces:
            cases.update({k: v for k, v in p["cases"].items() if k[1] == cap})
    return {"cases": cases, "samples": pieces[0]["samples"], "sets": pieces[0]["sets"]}


def _mass(x) -> float | None:
    return None if isinstance(x, str) else float(x.total_mass_kg)


def _cap(c) -> str:
    return "none" if c is None else f"≤ {c}"


def results(data: dict) -> dict:
    """The section's part of results.json (every number the section prints)."""
    from ...actuators.cosize import cosize_json

    out = []
    for (label, cap), case in data["cases"].items():
        row = {"motions": label, "max_ratio": cap}
        a = case["alone"]
        row["drives_alone_kg"] = _mass(a)
        if not isinstance(a, str):
            row["drives_alone"] = {ax: {"drive": s.best.drive_id, "mass_kg": s.best.mass_kg}
                                   for ax, s in a.selections.items()}
        for key in ("springs", "cords", "hold"):
            if key not in case:
                continue
            r = case[key]
            if isinstance(r, str):
                row[key] = {"refused": r}
                continue
            j = cosize_json(r)
            j.pop("history")
            j.pop("seconds")  # a wall time: results.json must reproduce
            j["drives"] = {ax: {"drive": s.best.drive_id, "mass_kg": s.best.mass_kg, "binding": s.best.binding}
                           for ax, s in r.sizing.selections.items()}
            row[key] = j
        out.append(row)
    return {"samples": data["samples"], "cases": out, "torsion_bounds": {
        "stiffness_Nm_per_rad": list(TORSION_BOUNDS["stiffness"]),
        "neutral_deg": [math.degrees(x) for x in TORSION_BOUNDS["neutral_rad"]]}}


def _g(x, d=3) -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{d}g}"


def _tables(cases: dict, axes) -> tuple[list, list]:
    """The first two tables: masses per case (summary) and per joint, drives alone against drives with springs."""
    summary, per_joint = [], []
    for (label, cap), case in cases.items():
        a, s, c, h = case["alone"], case["springs"], case["cords"], case.get("hold")
        ok = not isinstance(s, str)
        summary.append((label, _cap(cap), _g(_mass(a), 4), _g(None if isinstance(c, str) else c.total_mass_kg, 4),
                        _g(s.continuous_total_kg if ok else None, 4), _g(_mass(s), 4),
                        f"{s.sizing.total_mass_kg:.4g} + {s.spring_mass_kg:.3g}" if ok else "—",
                        f"{100 * (1 - s.total_mass_kg / _mass(a)):.0f} %" if ok and _mass(a) is not None else "—",
                        "—" if h is None else ("refused" if isinstance(h, str) else f"{h.total_mass_kg:.4g}")))
        if isinstance(a, str) or not ok:
            continue
        cells = []
        for ax in axes:
            spring = sum(x.mass_kg for x in s.springs if x.label == ax)
            cells.append(f"{a.selections[ax].best.mass_kg:.3g} → {s.sizing.selections[ax].best.mass_kg:.3g}"
                         + (f" + {spring:.2g}" if spring else ""))
        per_joint.append((label, _cap(cap), *cells))
    return summary, per_joint


def _key_values(key: dict) -> dict:
    """The chosen case's (all three motions, FIGURE_CAP) drives, springs, failures, power-off and motionless joints."""
    from ...actuators.cosize import cosize_json
    from ...report_blocks import md_table, spring_table

    s, a = key["springs"], key["alone"]
    drive_rows = [(ax, a.selections[ax].best.drive_id, a.selections[ax].best.mass_kg, sel.best.drive_id,
                   sel.best.mass_kg, sel.best.binding) for ax, sel in s.sizing.selections.items()]
    moves = {m: [(j.split("_")[0], p["moved_deg"][j], p["q_deg"][j]) for j in p["moved_deg"] if p["moved_deg"][j] > 0.5]
             for m, p in s.power_off.items()}
    still = [x.label for x in s.springs if all(float(np.ptp(b.traj.q[:, next(
        y.joint_index for y in b.sites if y.label == x.label)])) < 1e-9 for b in s.bases)]
    return {"key": True, "s": s, "drive_rows": drive_rows, "spring_table": md_table(*spring_table(cosize_json(s))),
            "unverified": sorted({u for v in s.unverified.values() for u in v}),
            "not_held": [f for f in s.failures if not f.held], "h": key.get("hold"), "alone_kg": _mass(a),
            "power_off": list(moves.items()), "still": still}


def markdown(data: dict) -> str:
    """The section (templates/springs.md.j2) from the cases' numbers."""
    from ...report_blocks import md_table
    from ...templating import render
    from .sizing_study import DESIGN_NAME

    cases = data["cases"]
    axes = [a.label for a in dev.design().actuators]
    summary, per_joint = _tables(cases, axes)
    key = cases[(ALL, FIGURE_CAP)]
    s, a, c = key["springs"], key["alone"], key["cords"]
    v = _key_values(key) if not isinstance(s, str) and not isinstance(a, str) else {"key": False, "s": s}
    heavier = [f"{lab} at ratio {_cap(cap)}" for (lab, cap), cs in cases.items()
               if not isinstance(cs["cords"], str) and _mass(cs["alone"]) is not None
               and cs["cords"].total_mass_kg > _mass(cs["alone"]) + 1e-9]
    return render(__package__, "springs.md.j2", md_table=md_table, design_name=DESIGN_NAME, summary=summary,
                  axes=axes, per_joint=per_joint, cap=FIGURE_CAP, samples=data["samples"],
                  cords=None if isinstance(c, str) else c, heavier=heavier, **v)


def figure(data: dict):
    import matplotlib.pyplot as plt

    case = data["cases"][(ALL, FIGURE_CAP)]
    s, a = case["springs"], case["alone"]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    if isinstance(s, str) or isinstance(a, str):
        for ax in axes.ravel():
            ax.set_ylabel("torque (N·m)")
            ax.text(0.5, 0.5, "no feasible design", ha="center")
        return fig
    design = dev.design()
    from ...actuators.sizing import build_bases

    plain = build_bases(design, [b.motion for b in s.bases], data["samples"])
    for col, (b_s, b_a) in enumerate(zip(s.bases, plain)):
        for row, axis in enumerate(("z4", "z5")):
            ax = axes[row, col]
            j = next(x.joint_index for x in b_s.sites if x.label == axis)
            ax.plot(b_a.traj.t, b_a.torques(dict(a.masses_kg))[:, j], "k--", label="drives alone")
            ax.plot(b_s.traj.t, b_s.torques(dict(s.sizing.masses_kg))[:, j], "C0-", label="drives + springs")
            ax.set_title(f"{b_s.motion}, {axis}", fontsize=9)
            ax.set_ylabel(f"{axis} drive torque (N·m)")
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def write(data: dict):
    """(markdown, results dict, figures) of the section."""
    return markdown(data), results(data), {"springs": figure(data)}
