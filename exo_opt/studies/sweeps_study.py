"""Study `sweeps`: a population sizing of the 9-DOF arm and a payload x body-weight sweep of the spring exoskeleton.

Cross-device (exo_opt.studies.CROSS_DEVICE): it runs the sweep configs shipped in
exo_opt/studies/sweep_configs/ through the same code as `exo-opt sweep CONFIG.toml`
(exo_opt.devices.plan_for), in memory (`compute()` -> `SweepsStudy`), and writes worst-case tables and figures
(`write`: the words in exo_opt/studies/templates/sweeps_readme.md.j2).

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

from dataclasses import dataclass
from pathlib import Path

CONFIGS = Path(__file__).resolve().parent / "sweep_configs"
JOINTS = ("z2", "z3", "z4", "z5", "z6", "z7", "z8")
ADJUST = ("lateral_raise_l_A1C_mm", "frontal_raise_l_SA2_mm", "curl_l_SA3_mm")


def _run(name: str) -> tuple:
    """The config's plan and rows, every point evaluated in this process (workers=1). A sweep's rows do not depend
    on where its points run (exo_opt.sweeps: chunk independence), and the study already runs beside the others in
    `exo-opt study all`'s worker processes (and its parts beside each other): a pool of its own there would
    oversubscribe the cores and start more interpreters, each importing Drake and building the task's state again.
    The automatic mode decided by wall-time estimates, so under load it did start one."""
    from ..devices import plan_for
    from ..sweeps import run_sweep

    plan = plan_for(CONFIGS / f"{name}.toml")
    out = run_sweep(plan, None, workers=1, progress=False)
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


@dataclass(frozen=True)
class SweepsStudy:
    """The rows of the four sweeps (exo_opt.sweeps.run_sweep) and the catalog they select from."""

    people: list  # glowinski9_people: the six percentile people, sized
    mass_height: list  # glowinski9_mass_height: body mass x height, sized
    catalog: dict  # catalog_facts()
    payload_tbw: list  # ntu4_payload_tbw: springs over payload x total body weight
    ntu_people: list  # ntu4_people: springs for the percentile people's arms


# The runner's independent parts (exo_opt/studies/runner.py): the two glowinski9 sizing sweeps share one process's
# task state (the design, the catalog's drive sets, the reference torque bases: exo_opt.sweeps.task.state_for), so
# they stay one part; the two ntu4 spring sweeps are the other.
PARTS = ("sizing_part", "springs_part")


def sizing_part() -> tuple:
    """The glowinski9 sizing sweeps' rows (people, body mass x height) and the catalog they select from."""
    return _run("glowinski9_people")[1], _run("glowinski9_mass_height")[1], catalog_facts()


def springs_part() -> tuple:
    """The ntu4 spring sweeps' rows (payload x body weight, the percentile people)."""
    return _run("ntu4_payload_tbw")[1], _run("ntu4_people")[1]


def compute(parts: dict | None = None) -> SweepsStudy:
    """Run the four sweep configs in memory. parts: results of PARTS computed elsewhere (by name; the missing ones
    are computed here)."""
    from .runner import part

    people, mass_height, catalog = part(parts, sizing_part)
    payload_tbw, ntu_people = part(parts, springs_part)
    return SweepsStudy(people, mass_height, catalog, payload_tbw, ntu_people)


def population_numbers(study: SweepsStudy) -> dict:
    """Worst cases per joint, the people's table, the checks left open and the drive masses of the sizing sweeps."""
    from ..anthropometry import PEOPLE

    ok, ok_grid = _ok(study.people), _ok(study.mass_height)
    worst = []
    for j in JOINTS:
        key = f"peak_required_{j}_Nm"
        top, low, grid_top = max(ok, key=lambda r: r[key]), min(ok, key=lambda r: r[key]), max(ok_grid, key=lambda r: r[key])
        worst.append((j, top[key], top["subject"], top[f"drive_{j}"], top[f"binding_{j}"], low[key], low["subject"],
                      grid_top[key], f"{grid_top['body_mass_kg']:.1f} kg, {grid_top['height_m']:.3f} m"))
    unverified = {}  # joint -> {check text: points}
    for r in ok + ok_grid:
        for j in JOINTS:
            for item in filter(None, (r[f"unverified_{j}"] or "").split("; ")):
                unverified.setdefault(j, {}).setdefault(item.split(":")[0], 0)
                unverified[j][item.split(":")[0]] += 1
    masses = [r["total_mass_kg"] for r in ok + ok_grid]
    return {
        "worst": worst, "n_ok": sum(r["status"] == "ok" for r in study.people + study.mass_height),
        "rows": [(r["subject"], PEOPLE[r["subject"]].stature_m, PEOPLE[r["subject"]].body_mass_kg,
                  *(r[f"peak_required_{j}_Nm"] for j in ("z2", "z3", "z4", "z5")), r["total_mass_kg"],
                  " ".join(f"{j}:{r[f'motor_{j}']}" for j in ("z2", "z4", "z5"))) for r in ok],
        "unverified": [(j, sorted(v.items())) for j, v in sorted(unverified.items())],
        "not_torque_verified": sorted({j for r in ok + ok_grid for j in JOINTS if not r[f"torque_verified_{j}"]}),
        "catalog_mass": sum(r[f"mass_source_{j}"] == "catalog" for r in ok + ok_grid for j in JOINTS),
        "n_selected": len(JOINTS) * len(ok + ok_grid), "masses": (min(masses), max(masses)),
    }


def springs_numbers(study: SweepsStudy) -> dict:
    """Body-weight spread of the settings, the largest torque error and the payloads each person's arm fits."""
    ok_tbw = _ok(study.payload_tbw)
    spread = {c: max(abs(r[c] - s[c]) for r in ok_tbw for s in ok_tbw if r["payload_kg"] == s["payload_kg"])
              for c in ADJUST}
    feasible = []
    for s in dict.fromkeys(r["subject"] for r in study.ntu_people):
        mine = [r for r in study.ntu_people if r["subject"] == s]
        ok_p = [r["payload_kg"] for r in mine if r["status"] == "ok"]
        first = next((r for r in mine if r["status"] == "ok"), None)
        feasible.append((s, f"{min(ok_p):g}-{max(ok_p):g}" if ok_p else "none", len(mine) - len(ok_p),
                         *(max(r[c] for r in mine if r["status"] == "ok") if ok_p else None for c in ADJUST),
                         first["m_u_kg"] if first else None))
    return {"spread": spread, "max_spread": max(spread.values()), "n_ok_tbw": len(ok_tbw), "feasible": feasible,
            "worst_err": max(r["max_torque_error_Nm"] for r in ok_tbw + _ok(study.ntu_people)),
            "errors": sorted({r["error"] for r in study.payload_tbw + study.ntu_people if r["status"] == "error"})}


def _fig_population(study: SweepsStudy):
    import matplotlib.pyplot as plt
    import numpy as np

    ok, grid = _ok(study.people), study.mass_height
    ok_grid = _ok(grid)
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
    return fig


def _fig_springs(study: SweepsStudy):
    import matplotlib.pyplot as plt

    from ..plots import quantity_label

    ok_tbw, ok_people = _ok(study.payload_tbw), _ok(study.ntu_people)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6))
    for ax, c in zip(axes, ADJUST):
        for s in dict.fromkeys(r["subject"] for r in study.ntu_people):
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
    return fig


def results_json(study: SweepsStudy, pop: dict, spr: dict) -> dict:
    """results.json: every sweep's rows, the catalog, the worst cases and the spring spreads."""
    return {"population": {"catalog": study.catalog, "people": study.people, "mass_height": study.mass_height,
                           "worst_case": pop["worst"]},
            "springs": {"payload_tbw": study.payload_tbw, "people": study.ntu_people,
                        "max_torque_error_Nm": spr["worst_err"], "max_spread_over_body_weight_mm": spr["spread"]}}


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study: SweepsStudy, report_dir: Path) -> Path:
    """The report folder from the computed sweeps: README.md (templates/sweeps_readme.md.j2), results.json, figures."""
    from ..anthropometry import PERCENTILE_SOURCE
    from ..plots import check_figures
    from ..report_writer import write_report
    from . import study_name
    from .compare import render_report

    pop, spr = population_numbers(study), springs_numbers(study)
    readme = render_report(__package__, "sweeps_readme.md.j2", name=study_name(__name__), s=study, cat=study.catalog,
                           pop=pop, spr=spr, PERCENTILE_SOURCE=PERCENTILE_SOURCE, ADJUST_MAX=[f"max {c}" for c in ADJUST])
    return write_report(report_dir, readme, results_json(study, pop, spr),
                        check_figures({"population": _fig_population(study), "springs": _fig_springs(study)}))
