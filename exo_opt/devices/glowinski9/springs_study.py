"""reports/glowinski, section "Parallel springs": drives alone against drives + springs chosen together.

For each motion set (the three variants together and each alone) and each gear-ratio cap (none, 100, 50):
the drives alone (exo_opt.actuators.sizing), and drives with parallel springs co-selected over the whole
chain with mass feedback (exo_opt.actuators.cosize, `exo-opt size glowinski9 --springs auto`: a zero-free-
length spring across every actuated joint, then the nearest catalog springs). Beside them a CORDS-style
comparison: one linear torsion spring per joint, each fitted once to its own joint's drives-alone torque
(no mass feedback into the springs), sized by the same engine with the same checks; CORDS's springs are
linear torsion springs chosen one joint at a time and the packaged catalog has no torsion row, so both
sides' continuous springs are custom parts under the same material model (exo_opt.springs.parallel.MATERIAL).
Every number is computed here.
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


def compute(samples: int = SAMPLES) -> dict:
    """Every case of the section: {(motion set, cap): {"alone", "springs", "cords"} or refusal messages}."""
    from ...actuators.drive import DriveConstraints
    from ...actuators.sizing import JointOptions, build_bases, prepare_drives, size_bases
    from ...springs.catalog import load_spring_catalog
    from ...actuators.cosize import co_size

    design = dev.design()
    names = tuple(m.name for m in design.motions)
    sets = {ALL: names, **{n: (n,) for n in names}}
    all_bases = build_bases(design, names, samples)
    by_name = dict(zip(names, all_bases))
    rows = load_spring_catalog()
    out = {}
    for cap in CAPS:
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


def markdown(data: dict) -> str:
    from ...report_writer import markdown_table

    cases = data["cases"]
    summary = []
    for (label, cap), case in cases.items():
        a, s, c = case["alone"], case["springs"], case["cords"]
        h = case.get("hold")
        summary.append((label, _cap(cap), _g(_mass(a), 4),
                        _g(None if isinstance(c, str) else c.total_mass_kg, 4),
                        _g(None if isinstance(s, str) else s.continuous_total_kg, 4),
                        _g(_mass(s), 4),
                        "—" if isinstance(s, str) else f"{s.sizing.total_mass_kg:.4g} + {s.spring_mass_kg:.3g}",
                        "—" if isinstance(s, str) or _mass(a) is None else
                        f"{100 * (1 - s.total_mass_kg / _mass(a)):.0f} %",
                        "—" if h is None else ("refused" if isinstance(h, str) else f"{h.total_mass_kg:.4g}")))
    axes = [a.label for a in dev.design().actuators]
    per_joint = []
    for (label, cap), case in cases.items():
        a, s = case["alone"], case["springs"]
        if isinstance(a, str) or isinstance(s, str):
            continue
        cells = []
        for ax in axes:
            spring = sum(x.mass_kg for x in s.springs if x.label == ax)
            cells.append(f"{a.selections[ax].best.mass_kg:.3g} → {s.sizing.selections[ax].best.mass_kg:.3g}"
                         + (f" + {spring:.2g}" if spring else ""))
        per_joint.append((label, _cap(cap), *cells))
    key = cases[(ALL, FIGURE_CAP)]
    s, a, c = key["springs"], key["alone"], key["cords"]
    lines = ["## Parallel springs", "",
             "A parallel spring shares a joint's load with its drive: the drive supplies the inverse-dynamics torque "
             "minus the spring's at every sample (`exo_opt.pipeline.design_inverse_dynamics`, the path the torques, "
             "timing and sizing all take). `exo-opt size glowinski9 --springs auto` puts a zero-free-length (zfl) "
             "extension spring across every actuated joint, between its parent and child bodies, chooses stiffness "
             "and attachment points within bounds (80 mm from the joint axis on the parent body, 250 mm on the "
             "child, 0-5 N/mm) together with the drives, with mass feedback, then the nearest catalog springs; "
             "the result is rebuilt on a fresh Context and every check re-made at every sample "
             "(`exo_opt/actuators/cosize.py`). A CORDS-style design (one linear torsion spring per joint, each fitted "
             "once to its own joint's drives-alone torque, no mass feedback into the springs; stiffness 0-50 "
             "N·m/rad) goes through the same sizing with the same checks. Springs without a catalog row are custom "
             "parts: mass from the energy they store at their largest deflection along the motions over music "
             "wire's energy density, times 2 for hooks, anchors, pulley and cable (`exo_opt.springs.parallel."
             "MATERIAL`, our assumptions; the seeds give no spring masses).", "",
             markdown_table(["motions", "gear ratio", "drives alone kg", "CORDS-style torsion kg",
                             "zfl, custom springs kg", "zfl, catalog springs kg", "drives + springs kg",
                             "saved", "zfl, hold if a spring breaks kg"], summary), "",
             "Per joint, kg: drive alone → drive with spring + spring:", "",
             markdown_table(["motions", "gear ratio", *axes], per_joint), ""]
    if not isinstance(s, str) and not isinstance(a, str):
        rows = []
        for ax, sel in s.sizing.selections.items():
            sp = next((x for x in s.springs if x.label == ax), None)
            fail = next((f for f in s.failures if f.axis == ax), None)
            lim = s.limits.get(sp.name, {}) if sp else {}
            rows.append((ax, a.selections[ax].best.drive_id, a.selections[ax].best.mass_kg, sel.best.drive_id,
                         sel.best.mass_kg, sel.best.binding, sp.part if sp else "none",
                         _g(sp.stiffness / 1e3, 4) if sp else "—", _g(sp.mass_kg) if sp else "—",
                         _g(lim.get("max_deflection", None) and lim["max_deflection"] * 1e3, 4) if sp else "—",
                         _g(lim.get("max_load")) if sp else "—",
                         _g(fail.required_Nm) if fail else "—", _g(fail.peak_available_Nm) if fail else "—"))
        lines += [f"Per joint, all three motions, gear ratio ≤ {FIGURE_CAP} (`exo-opt size glowinski9 --springs auto "
                  f"--max-ratio {FIGURE_CAP}`, here at {data['samples']} samples per motion):", "",
                  markdown_table(["joint", "drive alone", "kg", "drive with spring", "kg", "binding", "spring",
                                  "rate N/mm", "spring kg", "max extension mm", "max force N",
                                  "if it breaks: hold N·m", "drive peak N·m"], rows), ""]
        unver = sorted({u for v in s.unverified.values() for u in v})
        lines += [f"What binds: {', '.join(f'{ax} {sel.best.binding}' for ax, sel in s.sizing.selections.items())}. "
                  f"The catalog springs are the seeds' (SPEC K1-K3 of 000, the 1.88 N/mm balancer of 004): their "
                  f"rates are sourced, their limits and masses are not, so "
                  f"{'those checks are listed as unverified (' + '; '.join(unver) + ')' if unver else 'every check is made'}"
                  f" and the masses are the custom-spring estimate. With your own rows "
                  f"(`--spring-catalog FILE`) the limits are checked at every sample.", ""]
        held = [f for f in s.failures if not f.held]
        lines += ["**Spring failure.** If a spring breaks, its drive meets the joint's torque without it: " + (
            "; ".join(f"{f.axis} needs {f.required_Nm:.3g} N·m against a peak of {f.peak_available_Nm:.3g} N·m"
                      for f in held) + ". These drives cannot hold the arm alone: the design is flagged "
            "(`--spring-failure flag`, the default)."
            if held else "every drive holds its joint without its spring."), ""]
        h = key.get("hold")
        if h is not None:
            lines += [("With `--spring-failure hold` co-selection keeps only drives whose peak torque covers their "
                       "joint's torque without its spring and runs again: " + (
                           f"refused ({h})" if isinstance(h, str) else
                           f"{h.total_mass_kg:.4g} kg ({h.sizing.total_mass_kg:.4g} kg of drives + "
                           f"{h.spring_mass_kg:.3g} kg of springs), still below the {_mass(a):.4g} kg of the drives "
                           "alone" if h.total_mass_kg < _mass(a) else f"{h.total_mass_kg:.4g} kg") +
                       " (last column of the first table for every cap)."), ""]
        po = s.power_off
        still = [x.label for x in s.springs if all(float(np.ptp(b.traj.q[:, next(
            y.joint_index for y in b.sites if y.label == x.label)])) < 1e-9 for b in s.bases)]
        still_text = (f" The springs at {', '.join(still)} were fitted at joints the motions do not move, so nothing "
                      "shapes them away from that one angle, and they can push the unpowered arm far out of the "
                      "motions' range: a reason to size for holding over the joints' range as well." if still else "")
        lines += ["**Power-off.** With every drive unpowered and back-driven without friction, the arm settles at a "
                  "local minimum of gravity + spring energy; from each motion's end pose: " + "; ".join(
                      f"{m}: " + (", ".join(f"{j.split('_')[0]} {p['moved_deg'][j]:.3g}° to {p['q_deg'][j]:.4g}°"
                                            for j in p["moved_deg"] if p["moved_deg"][j] > 0.5) or "stays")
                      for m, p in po.items()) + "." + still_text, ""]
    if not isinstance(c, str):
        lines += [f"**CORDS-style comparison** (all three motions, ratio ≤ {FIGURE_CAP}): linear torsion springs "
                  f"give {c.total_mass_kg:.4g} kg (" + ", ".join(
                      f"{x.label} {x.stiffness:.3g} N·m/rad" for x in c.springs) +
                  f") against {s.total_mass_kg:.4g} kg for the whole-chain zfl co-design. Below the horizontal a "
                  "linear spring's torque falls as the arm rises while gravity's grows, so the best torsion spring is "
                  "the softest allowed, preloaded (`exo_opt.springs.parallel.pendulum_torsion_optimum`); a zfl "
                  "spring follows gravity's sinusoid at every angle." + (
                      " Fitted to each joint's torque rather than to the mass, CORDS-style springs are kept whatever "
                      "they cost; where they make the design heavier than the drives alone (" + ", ".join(
                          f"{lab} at ratio {_cap(cap)}" for (lab, cap), cs in cases.items()
                          if not isinstance(cs["cords"], str) and _mass(cs["alone"]) is not None
                          and cs["cords"].total_mass_kg > _mass(cs["alone"]) + 1e-9) +
                      ") a designer would drop them." if any(
                          not isinstance(cs["cords"], str) and _mass(cs["alone"]) is not None
                          and cs["cords"].total_mass_kg > _mass(cs["alone"]) + 1e-9 for cs in cases.values()) else ""),
                  ""]
    lines += ["![Parallel springs](springs.png)", "",
              f"*Figure: drive torque at z4 and z5 along each motion, drives alone (dashed) and with the co-selected "
              f"springs (solid), gear ratio ≤ {FIGURE_CAP}.*"]
    return "\n".join(lines)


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
