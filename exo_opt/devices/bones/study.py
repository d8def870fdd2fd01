"""Study `bones`: BONES kinematics, force capability, design study and weight compensation (seed 003, Ch. 4-5).

`compute()` returns a `BonesStudy` (numbers, polytopes, fits, comparison rows); `readme`,
`results_json` and `figures` write reports/bones/: README.md (our numbers beside the
dissertation's, verdicts, assumptions), results.json and figures (lift ratio vs Parameter 1, axis
ratio vs Parameters 2-3, the torque polytope with the 22 N m sphere, the spring linearisation, the
single-spring residual, the cylinder strokes over the joint box).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...studies.compare import (Comparison, Verdict, agreement_sentence, assumptions_markdown, comparison_table,
                                results_with_comparisons, verdict_legend)

SEED = "003_8ea54077b29026e5.txt"
TABLE_4_2_NM = {"yaw": 76.8, "pitch": 50.0, "roll": 42.2, "elbow": 68.0}
# The seed's force figures (Table 4.2, the lift ratio 1.89) need the Diamond's dimensions, which
# the text does not give (Figs. 4.7-4.10 are images; ours are invented, model.py assumption 1):
# those rows are "not reproducible from the seed's data", and this band only says whether ours is
# of the same size (indicative, never a verdict of agreement).
SEED_LIFT_RATIO_TOL = 0.15
NO_GEOMETRY = "the seed does not give the geometry this needs (Figs. 4.7-4.10 are images; ours is invented, assumption 1)"
SEED_SPRING_MODES = {1: "compression", 3: "tension", 4: "tension"}  # Sect. 5.6


def _joint_box_reach(geom, n: int = 7):
    """Cylinder length ranges over an n^4 joint-box grid, and the share of it inside the strokes."""
    from . import kinematics as kin

    lo, hi = np.array(geom.joint_lower_rad), np.array(geom.joint_upper_rad)
    grid = np.array(list(itertools.product(*[np.linspace(a, b, n) for a, b in zip(lo, hi)])))
    Q = np.array([kin.cylinder_lengths_unchecked(t, geom) for t in grid])
    lo_q = np.array([c.retracted_m for c in geom.cylinders]) - 1e-9
    hi_q = np.array([c.extended_m for c in geom.cylinders]) + 1e-9
    inside = np.all((Q >= lo_q) & (Q <= hi_q), axis=1)
    return Q.min(axis=0), Q.max(axis=0), len(grid), float(np.mean(inside))


def _capability_over_rom(geom):
    from .force import torque_capability
    from .compensation import rom_grid

    best = {k: 0.0 for k in TABLE_4_2_NM}
    for t in rom_grid(4):
        cap = torque_capability(t, geom)
        for k in best:
            best[k] = max(best[k], cap[k]["positive"], cap[k]["negative"])
    return best


def _hand_gravity():
    """Eq. (5.2) at home by hand: tau = sum m g (CoM x [0, 0, -1]); pitch hold = +sum m g x, roll hold = +sum m g y."""
    from .model import TABLE_5_1
    from .kinematics import G

    pitch = sum(m * G * c[0] for m, c in TABLE_5_1.values())
    roll = sum(m * G * c[1] for m, c in TABLE_5_1.values())
    return np.array([0.0, pitch, roll, 0.0])


def _polytope_axes(ax, poly, title):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = [poly.vertices[s] for s in poly.simplices]
    ax.add_collection3d(Poly3DCollection(faces, alpha=0.25, facecolor="tab:blue", edgecolor="tab:blue", linewidth=0.3))
    u, v = np.mgrid[0 : 2 * np.pi : 30j, 0 : np.pi : 15j]
    r = 22.0
    ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v), color="tab:red", alpha=0.5, linewidth=0)
    ax.scatter(*poly.vertices.T, s=6, color="k")
    t = poly.max_elevation_torque_nm
    ax.plot([0, 0], [0, t], [0, 0], color="tab:green", lw=2)
    m = np.max(np.abs(poly.vertices)) * 1.05
    ax.set_xlim(-m, m)
    ax.set_ylim(-m, m)
    ax.set_zlim(-m, m)
    ax.set_xlabel("yaw torque (N·m)")
    ax.set_ylabel("pitch torque (N·m)")
    ax.set_zlabel("roll torque (N·m)")
    ax.set_title(title, fontsize=9)



@dataclass(frozen=True)
class BonesStudy:
    """Everything reports/bones shows: plain numbers (results) and what the figures and tables draw."""

    results: dict  # the numbers of results.json (no comparison rows)
    comparisons: dict[str, tuple[Comparison, ...]]  # section -> rows
    strokes: list  # (retracted, extended) m per cylinder
    length_range: tuple  # (min, max) m per cylinder over the joint box
    polys: dict  # case -> TorquePolytope
    summary: dict  # synthesis summary (exo_opt.devices.bones.synthesis)
    p1_in: np.ndarray
    lift: np.ndarray
    mirrored: np.ndarray
    p2_in: np.ndarray
    p3_in: np.ndarray
    axis_ratio: np.ndarray
    lift_p23: np.ndarray
    fits: dict  # numbering -> [SpringFit]
    spring: object  # the single-elastic design
    spring_stats: dict
    drop: np.ndarray  # Sect. 5.6 drop poses (rad)
    tau_drop: np.ndarray  # gravity hold torques along the drop (N m)
    residual_drop: np.ndarray  # unbalanced torques with the single spring (N m)


def _indicative(ours: float, seed: float) -> str:
    """The reason of a row whose seed figure needs the geometry the seed does not give."""
    band = f"±{100 * SEED_LIFT_RATIO_TOL:g} %"
    inside = abs(ours - seed) <= SEED_LIFT_RATIO_TOL * abs(seed)
    return (f"{NO_GEOMETRY}; on ours it is {'within' if inside else 'outside'} {band}, indicative only")


def _table_4_2_rows(t42: dict) -> tuple[Comparison, ...]:
    """Table 4.2 beside our capability: the seed gives bore and pressure but not the lever arms
    (Figs. 4.7-4.10 are images), so no row can be a reproduction; the elbow peak is ours by choice."""
    rows = []
    for k, v in t42.items():
        for pose, ours in (("home", v["home_Nm"]), ("peak over the Table 4.1 ROM", v["rom_peak_Nm"])):
            ok = abs(ours - v["seed_Nm"]) <= SEED_LIFT_RATIO_TOL * abs(v["seed_Nm"])
            if k == "elbow" and ok:
                verdict, reason = Verdict.BY_CONSTRUCTION, "our lever b was sized with this figure in mind (assumption 7)"
            else:
                verdict, reason = Verdict.NOT_REPRODUCIBLE, _indicative(ours, v["seed_Nm"])
                if k == "elbow" and pose == "home":
                    reason += "; θ4 = 0 lies outside Table 4.1, where our lever's moment arm is short"
                elif pose != "home":
                    reason += "; Table 4.2 names no pose for its peak"
            rows.append(Comparison("pure-axis capability", v["seed_Nm"], ours, verdict, reason,
                                   labels={"joint": k, "pose": pose}))
    return tuple(rows)


def _polytope_rows(P: dict) -> tuple[Comparison, ...]:
    ini, fin = P["initial_minus50"], P["final_minus50"]
    roll_ok = ini["positive_roll_Nm"] < 22.0
    lift_ok = ini["max_elevation_torque_Nm"] < 22.0
    return (
        Comparison("initial design at [-50, 0, 0]: outward (+) roll below 22 N·m (N·m)", None, ini["positive_roll_Nm"],
                   Verdict.REPRODUCED if roll_ok else Verdict.DEVIATES, "", "could not roll outward"),
        Comparison("initial design at [-50, 0, 0]: lift below 22 N·m (N·m)", None, ini["max_elevation_torque_Nm"],
                   Verdict.REPRODUCED if lift_ok else Verdict.DEVIATES,
                   "" if lift_ok else "lifting stays strong in our stand-in geometry (assumption 1)", "could not lift"),
        Comparison("initial design at [-50, 0, 0]: share of directions below 22 N·m", None,
                   f"{100 * ini['capped_direction_fraction']:.0f} %",
                   Verdict.REPRODUCED if ini["capped_direction_fraction"] > 0 else Verdict.DEVIATES, "",
                   "the 22 N·m sphere is not contained"),
        Comparison("axis ratio, initial -> final design at [-50, 0, 0]", None, [ini["axis_ratio"], fin["axis_ratio"]],
                   Verdict.REPRODUCED if fin["axis_ratio"] > ini["axis_ratio"] else Verdict.DEVIATES, "",
                   "Parameters 2 and 3 make the polytope rounder"),
    )


def _design_rows(o1: dict, o23: dict, seed_lift: float) -> tuple[Comparison, ...]:
    return (
        Comparison("lift ratio at P1 = 8 in", seed_lift, o1["lift_ratio_at_seed_choice"], Verdict.NOT_REPRODUCIBLE,
                   _indicative(o1["lift_ratio_at_seed_choice"], seed_lift)),
        Comparison("lift ratio at our optimum", None, o1["lift_ratio_at_optimum"], Verdict.NOT_IN_SEED),
        Comparison("Parameter 1 (in): seed's choice, our optimum (scipy)", 8.0, o1["optimum_in"], Verdict.DEVIATES_EXPLAINED,
                   "the seed too passed over a higher-ratio value and kept 8 in for left/right symmetry"),
        Comparison("Parameter 2 (in): seed's choice, our optimum (scipy)", 2.25, o23["optimum_in"][0], Verdict.NOT_REPRODUCIBLE,
                   f"{NO_GEOMETRY}; our optimum is at the bound of the sweep"),
        Comparison("Parameter 3 (in): seed's choice, our optimum (scipy)", 3.0, o23["optimum_in"][1], Verdict.NOT_REPRODUCIBLE,
                   NO_GEOMETRY),
        Comparison("axis ratio at the seed's choice", None, o23["axis_ratio_at_seed_choice"], Verdict.NOT_IN_SEED),
        Comparison("axis ratio at our optimum", None, o23["axis_ratio_at_optimum"], Verdict.NOT_IN_SEED),
    )


def _spring_mode_rows(springs: dict) -> tuple[Comparison, ...]:
    """Sect. 5.6's compression/tension pattern for both cylinder numberings, from the fits."""
    seed = " / ".join(f"#{c} {m}" for c, m in SEED_SPRING_MODES.items())
    rows = []
    for nb, fl in springs.items():
        agrees = all(f["mode"] == SEED_SPRING_MODES[f["cylinder"]] for f in fl)
        rows.append(Comparison("spring modes", seed, " / ".join(f"#{f['cylinder']} {f['mode']}" for f in fl),
                               Verdict.REPRODUCED if agrees else Verdict.DEVIATES_EXPLAINED,
                               "" if agrees else "the modes depend on where the cylinder bases sit, which the text does "
                               "not give (ours: assumption 1)", labels={"numbering": nb}))
    return tuple(rows)


def compute() -> BonesStudy:
    from . import model as dev
    from . import kinematics as kin
    from . import force as bf
    from . import compensation as comp
    from . import synthesis as syn

    geom = dev.DEFAULT_GEOMETRY
    initial = geom.with_params(0.0, 0.0, 0.0)
    results: dict = {"seed": SEED}

    # ---- geometry and reach
    qmin, qmax, npose, _ = _joint_box_reach(geom)
    strokes = [(c.retracted_m, c.extended_m) for c in geom.cylinders]
    reach_ok = bool(all(lo - 1e-9 <= a and b <= hi + 1e-9 for a, b, (lo, hi) in zip(qmin, qmax, strokes)))
    results["geometry_mm"] = {
        "upper_arm_LH": 1e3 * geom.upper_arm_m, "TEC0": 1e3 * geom.tec0, "BEC0": 1e3 * geom.bec0,
        **{k.upper(): 1e3 * geom.frame_point(k) for k in ("yt", "yb", "ctl0", "ctr0", "cbl0", "cbr0")},
        "LS_top": 1e3 * geom.ls_top_m, "LS_bottom": 1e3 * geom.ls_bottom_m,
        "elbow_b": 1e3 * geom.elbow_b_m, "elbow_c": 1e3 * geom.elbow_c_m,
        "beta1_deg": np.degrees(geom.beta1_rad), "beta2_deg": np.degrees(geom.beta2_rad),
        "param1_in": geom.param1_m / kin.INCH, "param2_in": geom.param2_m / kin.INCH, "param3_in": geom.param3_m / kin.INCH,
    }
    cyl = geom.diamond_cylinders[0]
    results["cylinders"] = {
        "bore_mm": 1e3 * cyl.bore_m, "rod_mm": 1e3 * cyl.rod_m, "pressure_bar": cyl.pressure_pa / 1e5,
        "push_N": cyl.push_n, "pull_N": cyl.pull_n,
        "stroke_window_mm": [[1e3 * a, 1e3 * b] for a, b in strokes],
        "joint_box_length_range_mm": [[1e3 * a, 1e3 * b] for a, b in zip(qmin, qmax)],
        "joint_box_poses": npose, "joint_box_reachable": reach_ok,
    }
    results["cylinders"]["reachable_fraction_by_upper_arm_mm"] = {
        f"{1e3 * lh:.0f}": _joint_box_reach(dev.make_geometry(lh))[3] for lh in (0.279, 0.288, 0.444)
    }
    home = np.zeros(4)
    results["home"] = {"q_mm": 1e3 * kin.cylinder_lengths(home, geom), "jacobian_mm_per_rad": 1e3 * kin.cylinder_jacobian(home, geom)}

    # ---- force capability
    pose_example = np.radians([-50.0, 0.0, 0.0, 0.0])
    fig415 = geom.with_params(p1=0.0)  # Fig. 4.15 right: P2 = 2.25, P3 = 3 in with "Parameter 1 set to zero"
    cases = {
        "final_home": (home, geom),
        "final_minus50": (pose_example, geom),
        "initial_home": (home, initial),
        "initial_minus50": (pose_example, initial),
        "fig4.15-right_minus50": (pose_example, fig415),
    }
    polys = {k: bf.torque_polytope(t, g) for k, (t, g) in cases.items()}
    results["polytopes"] = {
        k: {
            "theta_deg": np.degrees(p.theta_rad), "max_elevation_torque_Nm": p.max_elevation_torque_nm,
            "max_elevation_torque_lp_Nm": bf.max_elevation_torque_lp(p.theta_rad, cases[k][1]),
            "contains_22Nm_sphere": p.contains_adl_sphere, "weakest_capability_Nm": p.min_facet_distance_nm,
            "weakest_direction_yaw_pitch_roll": p.weakest_direction, "capped_direction_fraction": p.capped_fraction(),
            "axis_lengths_Nm": p.axis_lengths_nm, "axis_ratio": p.axis_ratio,
            "positive_roll_Nm": p.ray_length([0, 0, 1]),
        }
        for k, p in polys.items()
    }
    cap_home = bf.torque_capability(home, geom)
    cap_rom = _capability_over_rom(geom)
    results["table_4_2"] = {
        k: {"seed_Nm": TABLE_4_2_NM[k], "home_Nm": max(cap_home[k].values()), "rom_peak_Nm": cap_rom[k]} for k in TABLE_4_2_NM
    }

    # ---- design study
    p1, lift = syn.sweep_param1(geom)
    mirrored = np.array([syn.lift_ratio(geom.with_params(p1=(16.0 - v) * kin.INCH, p2=0.0, p3=0.0)) for v in p1])
    p2, p3, R = syn.sweep_param23(geom)
    summary = syn.synthesis_summary(geom)
    # the seed: P2 and P3 had "a limited effect on the arm weight lifting capability"; ours over their sweep box at P1 = 8 in
    lift_p23 = np.array([[syn.lift_ratio(geom.with_params(p1=syn.SEED_P1_IN * kin.INCH, p2=a * kin.INCH, p3=b * kin.INCH))
                          for b in syn.P3_RANGE_IN] for a in syn.P2_RANGE_IN])
    results["design_study"] = {**summary, "sweep_param1": {"p1_in": p1, "lift_ratio": lift, "lift_ratio_if_p1_along_minus_y": mirrored},
                               "lift_ratio_at_p23_corners": {"p2_in": syn.P2_RANGE_IN, "p3_in": syn.P3_RANGE_IN, "lift_ratio": lift_p23},
                               "sweep_param23": {"p2_in": p2, "p3_in": p3, "axis_ratio": R}}

    # ---- weight compensation
    hold_home = comp.hold_torques(home)[0]
    hand_home = _hand_gravity()
    fits = {nb: comp.linearise_springs(geom, numbering=nb) for nb in comp.SPRING_ROWS}
    spring, sstats = comp.design_single_spring(geom)
    drop = comp.drop_poses()
    tau_drop = comp.hold_torques(drop)[:, :3]
    res_drop = tau_drop - comp.single_spring_torques(spring, drop, geom)
    results["weight_compensation"] = {
        "hold_torque_home_plant_Nm": hold_home, "hold_torque_home_eq_5_2_Nm": hand_home,
        "springs": {
            nb: [{"cylinder": f.cylinder, "q_index_eq_4_5": f.q_index + 1, "mode": f.mode, "rate_N_per_m": f.rate_n_per_m,
                  "rate_lb_per_in": f.rate_lb_per_in, "free_length_mm": 1e3 * f.free_length_m, "r2": f.r2,
                  "realisable": f.realisable, "force_range_N": [float(f.force_n.min()), float(f.force_n.max())]} for f in fl]
            for nb, fl in fits.items()
        },
        "single_spring": {"vertex": spring.vertex, "anchor_frame_mm": 1e3 * np.array(spring.anchor),
                          "free_length_mm": 1e3 * spring.free_length_m, "rate_N_per_m": spring.rate_n_per_m, **sstats},
        "single_spring_drop_residual_Nm": res_drop,
    }
    comparisons = {
        "table_4_2": _table_4_2_rows(results["table_4_2"]),
        "polytope": _polytope_rows(results["polytopes"]),
        "design_study": _design_rows(summary["param1"], summary["param23"], syn.SEED_LIFT_RATIO_AT_8IN),
        "spring_modes": _spring_mode_rows(results["weight_compensation"]["springs"]),
    }
    return BonesStudy(results, comparisons, strokes, (qmin, qmax), polys, summary, p1, lift, mirrored, p2, p3, R,
                      lift_p23, fits, spring, sstats, drop, tau_drop, res_drop)


def results_json(study: BonesStudy) -> dict:
    return results_with_comparisons(study.results, study.comparisons)


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study, report_dir: Path) -> Path:
    """The report folder from a computed study (exo_opt.studies: run = write(compute()))."""
    from ...studies.playback_section import write_with_playback
    from . import scene

    return write_with_playback(report_dir, readme(study), results_json(study), figures(study), scene)


def figures(study: BonesStudy) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import synthesis as syn

    figures = {}
    qmin, qmax = study.length_range
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    names = ["1 TTV-CTL0", "2 TTV-CTR0", "3 BTV-CBL0", "4 BTV-CBR0", "5 elbow"]
    for i, ((lo, hi), a, b) in enumerate(zip(study.strokes, qmin, qmax)):
        ax.barh(i, 1e3 * (hi - lo), left=1e3 * lo, color="0.85", edgecolor="k")
        ax.barh(i, 1e3 * (b - a), left=1e3 * a, height=0.4, color="tab:blue")
    ax.set_yticks(range(5), names)
    ax.set_ylabel("cylinder (eq. 4.5 order)")
    ax.set_xlabel("cylinder length (mm): grey stroke window, blue range over the joint box")
    ax.set_title("BONES cylinders stay inside their strokes over the joint range")
    figures["cylinder_strokes"] = fig

    polys = study.polys
    fig = plt.figure(figsize=(11, 4.6))
    for i, (k, title) in enumerate((("initial_minus50", "initial design (P1=P2=P3=0)"), ("final_minus50", "final design (8, 2.25, 3 in)"))):
        _polytope_axes(fig.add_subplot(1, 2, i + 1, projection="3d"), polys[k], f"{title}, theta = [-50, 0, 0] deg\nred: 22 N·m sphere, green: max elevation")
    figures["polytope_minus50"] = fig
    fig = plt.figure(figsize=(5.6, 4.8))
    _polytope_axes(fig.add_subplot(1, 1, 1, projection="3d"), polys["final_home"], "final design at home [0, 0, 0]\nred: 22 N·m sphere, green: max elevation")
    figures["polytope_home"] = fig

    summary = study.summary
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot(study.p1_in, study.lift, "-o", ms=3, label="ours (P1 moves S towards +y, our reading)")
    ax.plot(study.p1_in, study.mirrored, "--", color="0.5", label="ours, if P1 moved S towards -y")
    ax.plot([8.0], [syn.SEED_LIFT_RATIO_AT_8IN], "r*", ms=12, label="seed: 1.89 at 8 in (Sect. 4.5.2)")
    o = summary["param1"]
    ax.plot([o["optimum_in"]], [o["lift_ratio_at_optimum"]], "ks", label=f"our optimum {o['optimum_in']:.2f} in")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("Parameter 1 (in)")
    ax.set_ylabel("lift ratio (max elevation torque / 22 N·m)")
    ax.set_title("Fig. 4.17 redone: lift ratio at home, P2 = P3 = 0")
    ax.legend(fontsize=7)
    figures["lift_vs_param1"] = fig
    fig, ax = plt.subplots(figsize=(6, 4.2))
    cs = ax.contourf(study.p3_in, study.p2_in, study.axis_ratio, levels=15, cmap="viridis")
    fig.colorbar(cs, label="shortest / longest polytope axis")
    o = summary["param23"]
    ax.plot([3.0], [2.25], "r*", ms=12, label="paper's choice (2.25, 3 in)")
    ax.plot([o["optimum_in"][1]], [o["optimum_in"][0]], "ws", mec="k", ms=10, clip_on=False, zorder=5, label="our optimum (bounded)")
    ax.set_xlabel("Parameter 3 (in)")
    ax.set_ylabel("Parameter 2 (in)")
    ax.set_title("Fig. 4.18 redone: axis ratio at [-50, 0, 0] deg, P1 = 8 in")
    ax.legend(fontsize=7, loc="lower right")
    figures["axis_ratio_param23"] = fig

    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, (nb, fl) in zip(axs, study.fits.items()):
        for f in fl:
            line = ax.plot(1e3 * f.q_m, f.force_n, "o", ms=3, label=f"#{f.cylinder} ({f.mode}, k = {f.rate_lb_per_in:.1f} lb/in)")
            qq = np.linspace(f.q_m.min(), f.q_m.max(), 2)
            ax.plot(1e3 * qq, f.rate_n_per_m * (f.free_length_m - qq), "-", color=line[0].get_color())
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("spring/cylinder length (mm)")
        ax.set_ylabel("required spring force (N, + push)")
        ax.set_title(f"Fig. 5.1 redone, cylinders numbered as in ({nb})", fontsize=9)
        ax.legend(fontsize=7)
    figures["spring_linearisation"] = fig
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.6))
    th2 = np.degrees(study.drop[:, 1])
    for j, n in enumerate(("yaw", "pitch", "roll")):
        axs[0].plot(th2, study.tau_drop[:, j], "--", label=f"{n} gravity")
        axs[0].plot(th2, study.residual_drop[:, j], "-", label=f"{n} residual")
    axs[0].set_xlabel("theta2 (deg), theta4 = 40 deg")
    axs[0].set_ylabel("holding torque (N·m)")
    axs[0].set_title("single 12 in, 1.96 lb/in spring: along the Sect. 5.6 drop", fontsize=9)
    axs[0].legend(fontsize=7)
    x = np.arange(3)
    sstats = study.spring_stats
    axs[1].bar(x - 0.2, sstats["rms_gravity_Nm"], 0.4, label="no spring (RMS)")
    axs[1].bar(x + 0.2, sstats["rms_unbalanced_Nm"], 0.4, label="with spring (RMS)")
    axs[1].set_xticks(x, ["yaw", "pitch", "roll"])
    axs[1].set_ylabel("unbalanced torque over Table 4.1 ROM (N·m)")
    axs[1].legend(fontsize=7)
    figures["single_spring_residual"] = fig
    return figures


def readme(study: BonesStudy) -> str:
    """README.md of reports/bones from the computed study (no computation here)."""
    from . import model as dev
    from ...report_writer import markdown_table

    results, summary, spring, sstats = study.results, study.summary, study.spring, study.spring_stats
    lift, mirrored, lift_p23 = study.lift, study.mirrored, study.lift_p23
    cmp = study.comparisons
    cyl = results["cylinders"]
    P = results["polytopes"]
    wc = results["weight_compensation"]
    o1 = summary["param1"]
    every = [r for rows in cmp.values() for r in rows]
    lines = [
        "# BONES: Diamond Structure kinematics, force capability, design study, weight compensation",
        "",
        f"Seed: `{SEED}`, Chapters 4-5 and Appendix A.2. Reproduce with `exo-opt study bones`; "
        "single poses with `exo-opt linkage bones --theta YAW PITCH ROLL ELBOW`, the optimisation with `exo-opt synth bones`.",
        "",
        "The dissertation gives only some dimensions. The rest are **chosen here** (see Assumptions). So the force numbers "
        "are predictions of *our* geometry. They can agree with the seed's in pattern and order of magnitude, not digit for digit.",
        "",
        "## Geometry and reach",
        "",
        f"Cylinders: bore {cyl['bore_mm']:.1f} mm, rod {cyl['rod_mm']:.1f} mm (7/16 in, assumed), {cyl['pressure_bar']:.1f} bar gauge: "
        f"push {cyl['push_N']:.1f} N, pull {cyl['pull_N']:.1f} N.",
        "",
        markdown_table(
            ["cylinder", "stroke window (mm)", "length range over joint box (mm)"],
            [[i + 1, f"{a:.1f} - {b:.1f}", f"{c:.1f} - {d:.1f}"]
             for i, ((a, b), (c, d)) in enumerate(zip(cyl["stroke_window_mm"], cyl["joint_box_length_range_mm"]))],
        ),
        "",
        f"All five cylinders stay inside their strokes on a {cyl['joint_box_poses']}-pose grid over the joint box: "
        f"**{'yes' if cyl['joint_box_reachable'] else 'NO'}** (figure `cylinder_strokes.png`). "
        "The diamond is laid out once for LH = 288 mm. The share of that grid still reachable with other upper-arm lengths is "
        + ", ".join(f"{k} mm: {100 * v:.1f} %" for k, v in cyl["reachable_fraction_by_upper_arm_mm"].items())
        + ". A long arm loses a few corners of the box (for example [50, -45, 81, 0] deg at 444 mm); `exo-opt linkage bones` reports such a pose as unreachable.",
        "",
        "## Torque capability beside Table 4.2",
        "",
        "Pure-axis capability: how far the ray along ± each joint axis stays inside the polytope, with the other two shoulder torques zero. "
        "The elbow value is the cylinder force times dq5/dθ4. Table 4.2 does not say at which pose its \"peak\" holds, so we give home and the peak over a 4^4 grid of the Table 4.1 ROM.",
        "",
        comparison_table(cmp["table_4_2"], digits=1, unit="N·m"),
        "",
        "The capability depends on the lever arms of the Diamond, and the seed does not give them (Figs. 4.7-4.10 are images), so none of "
        "these rows is a reproduction: they are \"not reproducible from the seed's data\". Whether ours lies within "
        f"±{100 * SEED_LIFT_RATIO_TOL:g} % of the seed's is said in the reason as an indication of size only. "
        "The elbow at home (θ4 = 0, outside Table 4.1) has a short moment arm.",
        "",
        "Our elbow lever b was chosen with the 68 N·m figure in mind (see assumption 7), so the elbow row is a consistency check, not a prediction. "
        "The shoulder rows are predictions of our geometry; their order yaw > pitch > roll is that of Table 4.2.",
        "",
        "## Force polytope and the 22 N·m sphere (Sect. 4.5.2, Fig. 4.15)",
        "",
        markdown_table(
            ["design, pose", "max elevation (N·m)", "LP check (N·m)", "22 N·m sphere inside", "weakest (N·m)", "directions < 22 N·m", "+roll (N·m)", "axis ratio"],
            [[k.replace("_minus50", ", [-50,0,0]").replace("_home", ", home"), p["max_elevation_torque_Nm"], p["max_elevation_torque_lp_Nm"],
              p["contains_22Nm_sphere"], p["weakest_capability_Nm"], f"{100 * p['capped_direction_fraction']:.1f} %", p["positive_roll_Nm"], p["axis_ratio"]]
             for k, p in P.items()],
            2,
        ),
        "",
        "The seed's statements about Fig. 4.15 beside ours:",
        "",
        comparison_table(cmp["polytope"], digits=3, words=True),
        "",
        f"{agreement_sentence(cmp['polytope'], 'statements')}: the sphere shows a cap at [-50, 0, 0] in the initial design "
        "(outward roll among the weak directions), but lifting stays strong in our stand-in geometry. "
        f"The roundness gain: the axis ratio goes from {P['initial_minus50']['axis_ratio']:.3f} to {P['final_minus50']['axis_ratio']:.3f} "
        f"(final design), and to {P['fig4.15-right_minus50']['axis_ratio']:.3f} with P2 = 2.25 in and P3 = 3 in alone, Parameter 1 at zero as in Fig. 4.15 "
        f"(row 'fig4.15-right'; there the sphere is {'inside' if P['fig4.15-right_minus50']['contains_22Nm_sphere'] else 'still capped'}). "
        "Figures: `polytope_minus50.png`, `polytope_home.png`.",
        "",
        "## Design study (Figs. 4.17, 4.18)",
        "",
        comparison_table(cmp["design_study"], digits=3),
        "",
        "The lift ratio and the optima of Parameters 2 and 3 depend on dimensions the seed does not give, so those rows are "
        f"\"not reproducible from the seed's data\" (ours within ±{100 * SEED_LIFT_RATIO_TOL:g} % of 1.89 is only an indication of size). "
        "With our literal reading (P1 moves S towards +y), the lift ratio hardly depends on Parameter 1 "
        f"({lift.min():.2f} to {lift.max():.2f} over 0-12 in) and peaks near {o1['optimum_in']:.1f} in. "
        "The seed says P1 had the greatest influence on lifting and that the optimiser favoured a value other than 8 in (Fig. 4.17 itself is an image). "
        f"The mirrored reading (P1 moves S towards -y, grey dashed line in `lift_vs_param1.png`) rises through 8 in ({mirrored.min():.2f} to {mirrored.max():.2f}); "
        "it is shown as a sensitivity check only. At 8 in both readings give the same geometry, so neither direction changes our "
        f"{o1['lift_ratio_at_seed_choice']:.2f} against the seed's 1.89: that gap comes from the invented dimensions. "
        f"Unlike the seed (P2 and P3 had \"a limited effect\" on lifting), in our geometry P2 and P3 move the lift ratio more than P1 does: "
        f"{lift_p23.min():.2f} to {lift_p23.max():.2f} over their sweep box at P1 = 8 in. "
        "Parameters 2 and 3 reshape the polytope as the seed says, and the seed's choice is rounder than the initial design. "
        "In our geometry, raising TEC further keeps helping up to the bound of the sweep.",
        "",
        "## Weight compensation (Chapter 5)",
        "",
        markdown_table(
            ["holding torque at home (N·m)", "yaw", "pitch", "roll", "elbow"],
            [["Drake plant", *wc["hold_torque_home_plant_Nm"]], ["eq. (5.2) by hand", *wc["hold_torque_home_eq_5_2_Nm"]]],
            3,
        ),
        "",
        "Springs in parallel with cylinders 1, 3, 4, eq. (5.4), linearised over the drop from 45 to -45 deg with θ4 = 40 deg (Fig. 5.1). "
        "The seed numbers the cylinders two ways: (4.5) and the names of Appendix A.2. Ours is (4.5): Sect. 5.2 says the springs use "
        "\"the Jacobian from (4.5)\", and removing \"the 2nd row\" (Sect. 5.5) leaves these three cylinders. The A.2 names are a sensitivity reading.",
        "",
        markdown_table(
            ["numbering", "spring on cylinder", "our q index", "mode (ours)", "mode (seed)", "rate (N/m)", "rate (lb/in)", "free length (mm)", "R^2", "passive spring can do it"],
            [[nb, f["cylinder"], f["q_index_eq_4_5"], f["mode"], SEED_SPRING_MODES[f["cylinder"]],
              f["rate_N_per_m"], f["rate_lb_per_in"], f["free_length_mm"], f["r2"], f["realisable"]]
             for nb, fl in wc["springs"].items() for f in fl],
            2,
        ),
        "",
        comparison_table(cmp["spring_modes"]),
        "",
        "'mixed' = the required force changes sign along the drop. The modes depend on where the cylinder bases sit "
        "relative to TTV and BTV, which the text does not give (ours sit at mid-height between them, assumption 1), so "
        "this is a check of our invented layout, not of the method.",
        "A negative rate means the required force grows as the spring shortens, which no passive spring can supply; "
        "a free length at or below zero (the fitted line reaches zero force only at a non-positive length) is no real spring either. "
        "The seed built only the two tension springs.",
        "",
        f"Single-elastic final design: 12 in (taken as free length), 1.96 lb/in = {spring.rate_n_per_m:.1f} N/m, from a frame anchor at "
        f"{np.round(1e3 * np.array(spring.anchor)).tolist()} mm (frame coordinates) to {spring.vertex}. The anchor is chosen by us (scipy, L-BFGS-B) because the seed gives none. "
        "It ends on the bounds of the allowed region (at most 70 cm behind S, within the plate outline), so a longer lever would help. "
        f"Unbalanced torque over the Table 4.1 ROM ({sstats['poses']} poses):",
        "",
        markdown_table(
            ["joint", "gravity RMS (N·m)", "gravity max (N·m)", "residual RMS (N·m)", "residual max (N·m)"],
            [[n, a, b, c, d] for n, a, b, c, d in zip(("yaw", "pitch", "roll"), sstats["rms_gravity_Nm"], sstats["max_abs_gravity_Nm"],
                                                      sstats["rms_unbalanced_Nm"], sstats["max_abs_unbalanced_Nm"])],
            2,
        ),
        "",
        "The seed reports no residual number, only that the robot 'remained in equilibrium for a wide range of arm configurations', which friction helps. "
        "One spring cannot cancel three torque components. It roughly halves the pitch torque and adds some yaw and roll torque. "
        "Figures: `spring_linearisation.png`, `single_spring_residual.png`.",
        "",
        "## Verdicts",
        "",
        f"Over the comparison tables above: {agreement_sentence(every, 'comparisons')}. The verdicts used:",
        "",
        verdict_legend(every),
        "",
        "## Assumptions and deviations",
        "",
        assumptions_markdown(dev.__doc__, "exo_opt/devices/bones/model.py"),
    ]
    return "\n".join(lines)
