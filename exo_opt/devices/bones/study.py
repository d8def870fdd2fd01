"""Study `bones`: BONES kinematics, force capability, design study and weight compensation (seed 003, Ch. 4-5).

`compute()` returns a `BonesStudy` (numbers, polytopes, fits, comparison rows); `readme` (words in
templates/readme.md.j2), `results_json` and `figures` (one `_fig_*` each, FIGURES) write reports/bones/: README.md (our numbers beside the
dissertation's, verdicts, assumptions), results.json and figures (lift ratio vs Parameter 1, axis
ratio vs Parameters 2-3, the torque polytope with the 22 N m sphere, the spring linearisation, the
single-spring residual, the cylinder strokes over the joint box).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...studies import study_name
from ...studies.compare import Comparison, Verdict, render_report, results_with_comparisons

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
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
    # q1-q4 depend on the shoulder angles only (eqs. 4.1-4.5) and q5 on the elbow angle only (4.11): the same
    # per-pose function on the n^3 shoulder poses and the n elbow angles gives every row of the n^4 grid, bit for
    # bit (the grid's last axis is the elbow: row = shoulder pose * n + elbow index)
    shoulder = np.array([kin.cylinder_lengths_unchecked(t, geom)[:4]
                         for t in np.array(list(itertools.product(*axes[:3], axes[3][:1])))])
    elbow = np.array([kin.elbow_length(t4, geom) for t4 in axes[3]])
    Q = np.column_stack([np.repeat(shoulder, n, axis=0), np.tile(elbow, n ** 3)])
    lo_q = np.array([c.retracted_m for c in geom.cylinders]) - 1e-9
    hi_q = np.array([c.extended_m for c in geom.cylinders]) + 1e-9
    inside = np.all((Q >= lo_q) & (Q <= hi_q), axis=1)
    return Q.min(axis=0), Q.max(axis=0), len(Q), float(np.mean(inside))  # len(Q) = n^4 poses


def _capability_over_rom(geom):
    """Each joint's largest pure torque capability over the 4^4 Table 4.1 grid (Table 4.2's ROM peak). The shoulder
    polytope depends on the shoulder angles only and the elbow's lever on theta4 only (J_c's shoulder block and
    J_c[4, 3], eqs. 4.12, A.20): the polytope once per shoulder pose, the same numbers as at each of its 4 grid
    poses; every pose of the grid is still checked (joint range and strokes) as torque_capability checks it."""
    from . import kinematics as kin
    from .compensation import rom_grid
    from .force import elbow_capability, torque_capability

    best = {k: 0.0 for k in TABLE_4_2_NM}
    shoulder: dict[tuple, dict] = {}
    for t in rom_grid(4):
        key = tuple(t[:3])
        if key in shoulder:
            kin.cylinder_lengths(t, geom)
            cap = {**shoulder[key], "elbow": elbow_capability(kin.elbow_jacobian(t[3], geom), geom)}
        else:
            cap = torque_capability(t, geom)
            shoulder[key] = {k: v for k, v in cap.items() if k != "elbow"}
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


def _reach_results(geom) -> tuple[dict, list, tuple]:
    """Geometry, cylinder strokes and reach over the joint box: (results part, strokes (m), (min, max) lengths (m))."""
    from . import model as dev
    from . import kinematics as kin

    qmin, qmax, npose, fraction = _joint_box_reach(geom)
    strokes = [(c.retracted_m, c.extended_m) for c in geom.cylinders]
    reach_ok = bool(all(lo - 1e-9 <= a and b <= hi + 1e-9 for a, b, (lo, hi) in zip(qmin, qmax, strokes)))
    geometry = {
        "upper_arm_LH": 1e3 * geom.upper_arm_m, "TEC0": 1e3 * geom.tec0, "BEC0": 1e3 * geom.bec0,
        **{k.upper(): 1e3 * geom.frame_point(k) for k in ("yt", "yb", "ctl0", "ctr0", "cbl0", "cbr0")},
        "LS_top": 1e3 * geom.ls_top_m, "LS_bottom": 1e3 * geom.ls_bottom_m,
        "elbow_b": 1e3 * geom.elbow_b_m, "elbow_c": 1e3 * geom.elbow_c_m,
        "beta1_deg": np.degrees(geom.beta1_rad), "beta2_deg": np.degrees(geom.beta2_rad),
        "param1_in": geom.param1_m / kin.INCH, "param2_in": geom.param2_m / kin.INCH, "param3_in": geom.param3_m / kin.INCH,
    }
    cyl = geom.diamond_cylinders[0]
    cylinders = {
        "bore_mm": 1e3 * cyl.bore_m, "rod_mm": 1e3 * cyl.rod_m, "pressure_bar": cyl.pressure_pa / 1e5,
        "push_N": cyl.push_n, "pull_N": cyl.pull_n,
        "stroke_window_mm": [[1e3 * a, 1e3 * b] for a, b in strokes],
        "joint_box_length_range_mm": [[1e3 * a, 1e3 * b] for a, b in zip(qmin, qmax)],
        "joint_box_poses": npose, "joint_box_reachable": reach_ok,
    }
    by_arm = {lh: dev.make_geometry(lh) for lh in (0.279, 0.288, 0.444)}  # the default geometry's is scanned above
    cylinders["reachable_fraction_by_upper_arm_mm"] = {
        f"{1e3 * lh:.0f}": fraction if g == geom else _joint_box_reach(g)[3] for lh, g in by_arm.items()
    }
    home = np.zeros(4)
    return ({"geometry_mm": geometry, "cylinders": cylinders,
             "home": {"q_mm": 1e3 * kin.cylinder_lengths(home, geom), "jacobian_mm_per_rad": 1e3 * kin.cylinder_jacobian(home, geom)}},
            strokes, (qmin, qmax))


def _force_results(geom, initial) -> tuple[dict, dict]:
    """Torque polytopes of the initial and final designs and the Table 4.2 capabilities: (results part, polytopes)."""
    from . import force as bf

    home = np.zeros(4)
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
    polytopes = {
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
    table = {k: {"seed_Nm": TABLE_4_2_NM[k], "home_Nm": max(cap_home[k].values()), "rom_peak_Nm": cap_rom[k]} for k in TABLE_4_2_NM}
    return {"polytopes": polytopes, "table_4_2": table}, polys


def _design_results(geom) -> tuple[dict, tuple]:
    """The design study (Figs. 4.17, 4.18): (results part, (summary, p1, lift, mirrored, p2, p3, R, lift_p23))."""
    from . import kinematics as kin
    from . import synthesis as syn

    p1, lift = syn.sweep_param1(geom)
    mirrored = np.array([syn.lift_ratio(geom.with_params(p1=(16.0 - v) * kin.INCH, p2=0.0, p3=0.0)) for v in p1])
    p2, p3, R = syn.sweep_param23(geom)
    summary = syn.synthesis_summary(geom)
    # the seed: P2 and P3 had "a limited effect on the arm weight lifting capability"; ours over their sweep box at P1 = 8 in
    lift_p23 = np.array([[syn.lift_ratio(geom.with_params(p1=syn.SEED_P1_IN * kin.INCH, p2=a * kin.INCH, p3=b * kin.INCH))
                          for b in syn.P3_RANGE_IN] for a in syn.P2_RANGE_IN])
    part = {"design_study": {**summary, "sweep_param1": {"p1_in": p1, "lift_ratio": lift, "lift_ratio_if_p1_along_minus_y": mirrored},
                             "lift_ratio_at_p23_corners": {"p2_in": syn.P2_RANGE_IN, "p3_in": syn.P3_RANGE_IN, "lift_ratio": lift_p23},
                             "sweep_param23": {"p2_in": p2, "p3_in": p3, "axis_ratio": R}}}
    return part, (summary, p1, lift, mirrored, p2, p3, R, lift_p23)


def _compensation_results(geom) -> tuple[dict, tuple]:
    """Weight compensation (Chapter 5): (results part, (fits, spring, stats, drop poses, drop torques, residuals))."""
    from . import compensation as comp

    home = np.zeros(4)
    hold_home = comp.hold_torques(home)[0]
    hand_home = _hand_gravity()
    fits = {nb: comp.linearise_springs(geom, numbering=nb) for nb in comp.SPRING_ROWS}
    spring, sstats = comp.design_single_spring(geom)
    drop = comp.drop_poses()
    tau_drop = comp.hold_torques(drop)[:, :3]
    res_drop = tau_drop - comp.single_spring_torques(spring, drop, geom)
    part = {"weight_compensation": {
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
    }}
    return part, (fits, spring, sstats, drop, tau_drop, res_drop)


def compute() -> BonesStudy:
    """Reach, force capability, the design study and weight compensation of the default geometry."""
    from . import model as dev
    from . import synthesis as syn

    geom = dev.DEFAULT_GEOMETRY
    reach, strokes, length_range = _reach_results(geom)
    force, polys = _force_results(geom, geom.with_params(0.0, 0.0, 0.0))
    design_part, (summary, p1, lift, mirrored, p2, p3, R, lift_p23) = _design_results(geom)
    comp_part, (fits, spring, sstats, drop, tau_drop, res_drop) = _compensation_results(geom)
    results = {"seed": SEED, **reach, **force, **design_part, **comp_part}
    comparisons = {
        "table_4_2": _table_4_2_rows(results["table_4_2"]),
        "polytope": _polytope_rows(results["polytopes"]),
        "design_study": _design_rows(summary["param1"], summary["param23"], syn.SEED_LIFT_RATIO_AT_8IN),
        "spring_modes": _spring_mode_rows(results["weight_compensation"]["springs"]),
    }
    return BonesStudy(results, comparisons, strokes, length_range, polys, summary, p1, lift, mirrored, p2, p3, R,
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


def _fig_cylinder_strokes(study: BonesStudy):
    import matplotlib.pyplot as plt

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
    return fig


def _fig_polytope_minus50(study: BonesStudy):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 4.6))
    for i, (k, title) in enumerate((("initial_minus50", "initial design (P1=P2=P3=0)"), ("final_minus50", "final design (8, 2.25, 3 in)"))):
        _polytope_axes(fig.add_subplot(1, 2, i + 1, projection="3d"), study.polys[k], f"{title}, theta = [-50, 0, 0] deg\nred: 22 N·m sphere, green: max elevation")
    return fig


def _fig_polytope_home(study: BonesStudy):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5.6, 4.8))
    _polytope_axes(fig.add_subplot(1, 1, 1, projection="3d"), study.polys["final_home"], "final design at home [0, 0, 0]\nred: 22 N·m sphere, green: max elevation")
    return fig


def _fig_lift_vs_param1(study: BonesStudy):
    import matplotlib.pyplot as plt

    from . import synthesis as syn

    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot(study.p1_in, study.lift, "-o", ms=3, label="ours (P1 moves S towards +y, our reading)")
    ax.plot(study.p1_in, study.mirrored, "--", color="0.5", label="ours, if P1 moved S towards -y")
    ax.plot([8.0], [syn.SEED_LIFT_RATIO_AT_8IN], "r*", ms=12, label="seed: 1.89 at 8 in (Sect. 4.5.2)")
    o = study.summary["param1"]
    ax.plot([o["optimum_in"]], [o["lift_ratio_at_optimum"]], "ks", label=f"our optimum {o['optimum_in']:.2f} in")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("Parameter 1 (in)")
    ax.set_ylabel("lift ratio (max elevation torque / 22 N·m)")
    ax.set_title("Fig. 4.17 redone: lift ratio at home, P2 = P3 = 0")
    ax.legend(fontsize=7)
    return fig


def _fig_axis_ratio_param23(study: BonesStudy):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.2))
    cs = ax.contourf(study.p3_in, study.p2_in, study.axis_ratio, levels=15, cmap="viridis")
    fig.colorbar(cs, label="shortest / longest polytope axis")
    o = study.summary["param23"]
    ax.plot([3.0], [2.25], "r*", ms=12, label="paper's choice (2.25, 3 in)")
    ax.plot([o["optimum_in"][1]], [o["optimum_in"][0]], "ws", mec="k", ms=10, clip_on=False, zorder=5, label="our optimum (bounded)")
    ax.set_xlabel("Parameter 3 (in)")
    ax.set_ylabel("Parameter 2 (in)")
    ax.set_title("Fig. 4.18 redone: axis ratio at [-50, 0, 0] deg, P1 = 8 in")
    ax.legend(fontsize=7, loc="lower right")
    return fig


def _fig_spring_linearisation(study: BonesStudy):
    import matplotlib.pyplot as plt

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
    return fig


def _fig_single_spring_residual(study: BonesStudy):
    import matplotlib.pyplot as plt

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
    return fig


FIGURES = {"cylinder_strokes": _fig_cylinder_strokes, "polytope_minus50": _fig_polytope_minus50,
           "polytope_home": _fig_polytope_home, "lift_vs_param1": _fig_lift_vs_param1,
           "axis_ratio_param23": _fig_axis_ratio_param23, "spring_linearisation": _fig_spring_linearisation,
           "single_spring_residual": _fig_single_spring_residual}  # file name -> figure writer, in the report's order


def figures(study: BonesStudy) -> dict:
    """File name -> figure (FIGURES)."""
    import matplotlib

    matplotlib.use("Agg")
    return {name: fig(study) for name, fig in FIGURES.items()}


def _readme_rows(study: BonesStudy) -> dict:
    """The README's tables as rows of numbers (the headers are in templates/readme.md.j2)."""
    cyl, wc, sstats = study.results["cylinders"], study.results["weight_compensation"], study.spring_stats
    return {
        "cylinders": [[i + 1, f"{a:.1f} - {b:.1f}", f"{c:.1f} - {d:.1f}"]
                      for i, ((a, b), (c, d)) in enumerate(zip(cyl["stroke_window_mm"], cyl["joint_box_length_range_mm"]))],
        "polytopes": [[k.replace("_minus50", ", [-50,0,0]").replace("_home", ", home"), p["max_elevation_torque_Nm"],
                       p["max_elevation_torque_lp_Nm"], p["contains_22Nm_sphere"], p["weakest_capability_Nm"],
                       f"{100 * p['capped_direction_fraction']:.1f} %", p["positive_roll_Nm"], p["axis_ratio"]]
                      for k, p in study.results["polytopes"].items()],
        "hold": [["Drake plant", *wc["hold_torque_home_plant_Nm"]], ["eq. (5.2) by hand", *wc["hold_torque_home_eq_5_2_Nm"]]],
        "springs": [[nb, f["cylinder"], f["q_index_eq_4_5"], f["mode"], SEED_SPRING_MODES[f["cylinder"]], f["rate_N_per_m"],
                     f["rate_lb_per_in"], f["free_length_mm"], f["r2"], f["realisable"]]
                    for nb, fl in wc["springs"].items() for f in fl],
        "residual": [list(r) for r in zip(("yaw", "pitch", "roll"), sstats["rms_gravity_Nm"], sstats["max_abs_gravity_Nm"],
                                          sstats["rms_unbalanced_Nm"], sstats["max_abs_unbalanced_Nm"])],
    }


def readme(study: BonesStudy) -> str:
    """README.md of reports/bones: the computed study's numbers in templates/readme.md.j2 (no computation here)."""
    from . import model as dev

    r = study.results
    return render_report(
        __package__, "readme.md.j2", name=study_name(__name__), SEED=SEED, SEED_LIFT_RATIO_TOL=SEED_LIFT_RATIO_TOL,
        cyl=r["cylinders"], P=r["polytopes"], wc=r["weight_compensation"], o1=study.summary["param1"],
        cmp=study.comparisons, every=[c for rows in study.comparisons.values() for c in rows], rows=_readme_rows(study),
        span={k: (float(np.min(v)), float(np.max(v))) for k, v in
              (("lift", study.lift), ("mirrored", study.mirrored), ("lift_p23", study.lift_p23))},
        spring=study.spring, anchor_mm=np.round(1e3 * np.array(study.spring.anchor)).tolist(), sstats=study.spring_stats,
        model_doc=dev.__doc__)
