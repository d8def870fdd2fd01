"""Study `sweeps`: a population sizing of the 9-DOF arm and a payload x body-weight sweep of the spring exoskeleton.

Cross-device (exo_opt.studies.CROSS_DEVICE): it runs the sweep configs shipped in
exo_opt/studies/sweep_configs/ through the same code as `exo-opt sweep CONFIG.toml`
(exo_opt.devices.plan_for), in memory, and writes worst-case tables and figures.

1. glowinski9 (001_ab6dbec3f0a6a0d3.txt): drive sizing for the six percentile people (5th / 50th /
   95th, female and male; stature and body mass from Fryar et al. 2025, exo_opt.anthropometry) and
   over body mass x height between the 5th-percentile woman and the 95th-percentile man, every
   drive checked against the design's three motions; the catalog is a config parameter (the
   packaged MGDB catalog here, ~84,000 drives).
2. ntu4 (000_c8f17a81b6bcec40.txt): the spring design over payload x body weight (Table 2's male
   arm) and for the percentile people's arms over the 1-7 kg payloads, each point checked on the
   Drake model (exoskeleton torques = free-weight torques).

Grid sizes keep the study short inside `exo-opt study all`: 26 sizing points (6 people + 4 heights x 5
body masses) at 201 samples, where each point's selection over the whole catalog (14 joint selections
of ~84,000 drives) costs ~0.3-0.5 s, and 286 spring points at ~2 ms each with the Drake check.
"""

from __future__ import annotations

from pathlib import Path

CONFIGS = Path(__file__).resolve().parent / "sweep_configs"
JOINTS = ("z2", "z3", "z4", "z5", "z6", "z7", "z8")
ADJUST = ("lateral_raise_l_A1C_mm", "frontal_raise_l_SA2_mm", "curl_l_SA3_mm")


def _run(name: str) -> tuple:
    from ..devices import plan_for
    from ..sweeps import run_sweep

    plan = plan_for(CONFIGS / f"{name}.toml")
    out = run_sweep(plan, None, progress=False)
    return plan, out.rows


def _ok(rows):
    return [r for r in rows if r["status"] == "ok"]


def catalog_facts() -> dict:
    """What the sizing sweeps select from: the packaged catalog's files, parts and drives (computed)."""
    from ..actuators.catalog import PACKAGED_CATALOG, load_catalog
    from ..actuators.drive import drive_arrays
    from ..paths import repo_relative

    cat = load_catalog()
    drives = drive_arrays(cat)
    return {"path": str(repo_relative(PACKAGED_CATALOG)), "files": [Path(f).name for f in cat.files],
            "motors": len(cat.motors), "gearheads": len(cat.gearheads), "drives": len(drives),
            "excluded": dict(drives.excluded),
            "manufacturers": sorted({m.manufacturer for m in cat.motors if m.manufacturer})}


def population_section():
    import matplotlib.pyplot as plt
    import numpy as np

    from ..anthropometry import PEOPLE, PERCENTILE_SOURCE
    from ..report_writer import markdown_table

    _, people = _run("glowinski9_people")
    _, grid = _run("glowinski9_mass_height")
    cat = catalog_facts()
    ok, ok_grid = _ok(people), _ok(grid)
    worst = []
    for j in JOINTS:
        key = f"peak_required_{j}_Nm"
        top = max(ok, key=lambda r: r[key])
        low = min(ok, key=lambda r: r[key])
        grid_top = max(ok_grid, key=lambda r: r[key])
        worst.append((j, top[key], top["subject"], top[f"drive_{j}"], top[f"binding_{j}"], low[key], low["subject"],
                      grid_top[key], f"{grid_top['body_mass_kg']:.1f} kg, {grid_top['height_m']:.3f} m"))
    rows = [(r["subject"], PEOPLE[r["subject"]].stature_m, PEOPLE[r["subject"]].body_mass_kg,
             *(r[f"peak_required_{j}_Nm"] for j in ("z2", "z3", "z4", "z5")), r["total_mass_kg"],
             " ".join(f"{j}:{r[f'motor_{j}']}" for j in ("z2", "z4", "z5"))) for r in ok]
    unverified = {}  # joint -> {check text: points}
    for r in ok + ok_grid:
        for j in JOINTS:
            for item in filter(None, (r[f"unverified_{j}"] or "").split("; ")):
                unverified.setdefault(j, {}).setdefault(item.split(":")[0], 0)
                unverified[j][item.split(":")[0]] += 1
    not_torque_verified = sorted({j for r in ok + ok_grid for j in JOINTS if not r[f"torque_verified_{j}"]})
    catalog_mass = sum(r[f"mass_source_{j}"] == "catalog" for r in ok + ok_grid for j in JOINTS)
    masses = [r["total_mass_kg"] for r in ok + ok_grid]
    n_sel = len(JOINTS) * len(ok + ok_grid)
    fed_back = ("Every drive chosen here feeds back its catalog mass" if catalog_mass == n_sel else
                f"{catalog_mass} of {n_sel} chosen drives feed back their catalog mass (the others the design's drive "
                "mass)")

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.3))
    x = np.arange(len(ok))
    shown = ("z2", "z3", "z4", "z5")
    for n, j in enumerate(shown):  # the people are categories: markers side by side per person, no joining lines
        axes[0].plot(x + 0.15 * (n - (len(shown) - 1) / 2), [r[f"peak_required_{j}_Nm"] for r in ok], "os^D"[n],
                     ms=5, linestyle="none", label=j)
    axes[0].set_xticks(list(x), [r["subject"] for r in ok], rotation=45, ha="right", fontsize=8)
    axes[0].set_xlim(-0.5, len(ok) - 0.5)
    axes[0].set_xlabel("person (percentile of stature and body mass; categories)")
    axes[0].set_ylabel("peak required torque over 3 motions (N·m)"), axes[0].grid(alpha=0.3)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    axes[0].set_title("percentile people")
    for h in sorted({r["height_m"] for r in grid}):
        mine = sorted((r for r in ok_grid if r["height_m"] == h), key=lambda r: r["body_mass_kg"])
        axes[1].plot([r["body_mass_kg"] for r in mine], [r["peak_required_z4_Nm"] for r in mine], "o-", label=f"{h:.3f} m")
        axes[2].plot([r["body_mass_kg"] for r in mine], [r["total_mass_kg"] for r in mine], "o-", label=f"{h:.3f} m")
    axes[1].set_xlabel("body mass (kg)"), axes[1].set_ylabel("z4 peak required torque (N·m)")
    axes[1].set_title("body mass x height"), axes[1].grid(alpha=0.3)
    axes[1].legend(title="height", fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[2].set_xlabel("body mass (kg)"), axes[2].set_ylabel("total drive mass, 7 joints (kg)")
    axes[2].set_title("drive mass (catalog masses fed back)"), axes[2].grid(alpha=0.3)
    fig.tight_layout()
    excluded = ", ".join(f"{n} {why}" for why, n in cat["excluded"].items()) or "none"
    gaps = "; ".join(f"{j}: " + ", ".join(f"{c} ({n} points)" for c, n in sorted(v.items()))
                     for j, v in sorted(unverified.items()))
    gaps_text = (f"**Checks the datasheets leave open** at the chosen drives (`unverified_<joint>` in the CSV): {gaps}; "
                 f"drives without a peak or continuous torque rating: {', '.join(not_torque_verified) or 'none'}."
                 if gaps or not_torque_verified else
                 "Every chosen drive has every check made (drives whose datasheets leave a check open are not "
                 "selectable by default; `allow_unverified = true` in `[sweep.fixed]` admits them and lists the gaps "
                 "per point in `unverified_<joint>`).")
    md = f"""## 1. Population sizing of the 9-DOF arm exoskeleton (glowinski9)

Configs `exo_opt/studies/sweep_configs/glowinski9_people.toml` ({len(people)} points) and
`glowinski9_mass_height.toml` ({len(grid)} points), task `size`: for each subject, the design's human
segments are scaled in the Drake Context (Winter's fractions; the exoskeleton links follow the lengths and keep
their mass) and every joint gets the lightest catalog drive meeting all three motions (variant1-3, 201 samples,
sequential sizing with mass feedback, `exo-opt size`'s default: every check made). People: {PERCENTILE_SOURCE}; a
percentile person pairs the stature and the body mass of one percentile (a bounding convention, not a real
person; the body mass x height grid covers the combinations in between).
{sum(r['status'] == 'ok' for r in people + grid)} of {len(people) + len(grid)} points sized without error.

**Catalog.** The packaged catalog `{cat['path']}` ({' + '.join(cat['files'])}): {cat['motors']:,} motors and
{cat['gearheads']:,} gearheads of {', '.join(cat['manufacturers'])}, forming {cat['drives']:,} motor-gearhead
drives with a known mass and peak and continuous rating (left out for unknown ratings: {excluded}).
{fed_back}, so the total drive mass follows the person: {min(masses):.3f}-{max(masses):.3f} kg over everyone
sized.

**Worst cases** (peak required torque includes each drive's reflected rotor inertia; binding: the check with the
smallest margin):

{markdown_table(["joint", "max N·m", "who", "drive chosen there", "binding", "min N·m", "who", "max over the grid N·m",
                 "at"], worst, digits=3)}

{markdown_table(["person", "stature m", "mass kg", "z2 N·m", "z3 N·m", "z4 N·m", "z5 N·m", "total drive kg",
                 "motors z2 / z4 / z5"], rows, digits=3)}

{gaps_text}

Figure `population.png`: peak required torque per person; z4's and the total drive mass over body mass for each
height.
"""
    return md, {"catalog": cat, "people": people, "mass_height": grid, "worst_case": worst}, fig


def springs_section():
    import matplotlib.pyplot as plt

    from ..report_writer import markdown_table

    _, tbw = _run("ntu4_payload_tbw")
    _, people = _run("ntu4_people")
    ok_tbw, ok_people = _ok(tbw), _ok(people)
    spread = {c: max(abs(r[c] - s[c]) for r in ok_tbw for s in ok_tbw if r["payload_kg"] == s["payload_kg"])
              for c in ADJUST}
    worst_err = max(r["max_torque_error_Nm"] for r in ok_tbw + ok_people)
    subjects = list(dict.fromkeys(r["subject"] for r in people))
    feasible = []
    for s in subjects:
        mine = [r for r in people if r["subject"] == s]
        ok_p = [r["payload_kg"] for r in mine if r["status"] == "ok"]
        first = next((r for r in mine if r["status"] == "ok"), None)
        feasible.append((s, f"{min(ok_p):g}-{max(ok_p):g}" if ok_p else "none", len(mine) - len(ok_p),
                         *(max(r[c] for r in mine if r["status"] == "ok") if ok_p else None for c in ADJUST),
                         first["m_u_kg"] if first else None))
    errors = sorted({r["error"] for r in tbw + people if r["status"] == "error"})
    from ..plots import quantity_label

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6))
    for ax, c in zip(axes, ADJUST):
        for s in subjects:
            pts = sorted((r["payload_kg"], r[c]) for r in ok_people if r["subject"] == s)
            if pts:
                ax.plot(*zip(*pts), "o-", ms=3, label=s)
        pts = sorted({(r["payload_kg"], r[c]) for r in ok_tbw if r["tbw_kg"] == ok_tbw[0]["tbw_kg"]})
        ax.plot(*zip(*pts), "k--", lw=1, label="Table 2 male (any TBW)")
        ax.axhspan(0, 120, color="g", alpha=0.05, label="lead-screw travel 0-120 mm")
        ax.set_xlabel("payload (kg)"), ax.set_ylabel(quantity_label(c)), ax.grid(alpha=0.3)
    handles = {}
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.tight_layout(rect=(0, 0.16, 1, 1))  # one legend below the panels, off their data
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=7, frameon=False)
    md = f"""## 2. Spring exoskeleton (ntu4): payload x body weight

Configs `ntu4_payload_tbw.toml` ({len(tbw)} points: payload 1-7 kg x total body weight 45-120 kg, Table 2's male
arm, r_SE 280 mm, r_EH 352 mm) and `ntu4_people.toml` ({len(people)} points: the six percentile people's arms, by
Winter's fractions of their stature, segment masses by Clauser's eqs. (47)-(48), over 1-7 kg), task `springs`:
the catalog springs inside the admissible ranges (44)-(46), the attachment lengths of eqs. (27), (37), (43) and,
at every point, the Drake check that the exoskeleton's static joint torques equal the free weight's over every
exercise: the largest difference anywhere is {worst_err:.1e} N·m.

**Body weight does not move the settings.** Over 45-120 kg the attachment lengths at a given payload differ by
at most {max(spread.values()):.3g} mm: the design conditions contain the payload and the arm lengths but no
segment mass (the springs emulate the dumbbell; the arm's own weight is the user's, as with a free weight).
{len(ok_tbw)} of {len(tbw)} payload x body-weight points fit the adjustment window.

**Arm length does.** Per percentile person (payloads that fit the lead-screw travel and the largest setting used):

{markdown_table(["person", "payloads that fit kg", "error points", *(f"max {c}" for c in ADJUST), "m_u kg"],
                feasible, digits=1)}

{('Error rows (the design refuses, with its reason): ' + '; '.join(f'"{e}"' for e in errors[:4])) if errors else
 'No point was refused.'}

Figure `springs.png`: the three adjustable lengths against payload per person (dashed: Table 2's male arm,
identical for every body weight); the shaded band is the 0-120 mm lead-screw travel.
"""
    return md, {"payload_tbw": tbw, "people": people, "max_torque_error_Nm": worst_err,
                "max_spread_over_body_weight_mm": spread}, fig


def run(report_dir: Path) -> Path:
    from ..report_writer import write_report

    md1, res1, fig1 = population_section()
    md2, res2, fig2 = springs_section()
    readme = f"""# Sweeps: population sizing and a payload x body-weight spring design

Regenerate: `exo-opt study sweeps` (or `python studies/sweeps.py`). The sweeps are the config files in
`exo_opt/studies/sweep_configs/`; each runs on its own with `exo-opt sweep CONFIG.toml` (results.csv,
summary.md, summary.png in `sweeps/<name>/`).

{md1}
{md2}
## Assumptions and deviations

- Percentile people pair the stature and body mass of one percentile of U.S. adults aged 20 and older (NHANES
  August 2021-August 2023); their arms scale with Winter's segment fractions (Winter 2009, Table 4.1), which is
  exact for the glowinski9 design's proportions (its Table 4 arm is a {79.2:g} kg, 1.79 m subject by those
  fractions) and an approximation for any real person.
- ntu4 arms of percentile people: r_SE = 0.186 H, r_EH = (0.146 + 0.506 x 0.108) H (elbow to the middle of the
  palm), CoMs at Winter's 0.436 / 0.430 fractions; the thesis's own subjects keep its Table 2 / Table 11 values.
- Sizing uses 201 samples per motion (the `exo-opt size` default is 401) and 26 subjects to keep `study all`
  short: each subject's selection runs over the whole packaged catalog (exo_opt/studies/sweeps.py).
"""
    from ..plots import check_figures

    return write_report(report_dir, readme, {"population": res1, "springs": res2},
                        check_figures({"population": fig1, "springs": fig2}))
