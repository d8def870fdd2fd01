"""Study `cramer`: CRAMER's kinematics, range of motion and wrist torque (Ch. 3, 003_8ea54077b29026e5.txt).

Checks the chosen geometry (exo_opt/devices/cramer/model.py) against Table 3.1 (per axis and
over the whole box of combinations), maps where the mechanism stops and why, and computes
the wrist torque the four 30 kg-cm servos can apply (tau = J^T tau_servo) over the ROM.
`compute()` returns a `CramerStudy`; `readme` (words in templates/readme.md.j2), `results_json` and
`figures` (one `_fig_*` each, FIGURES) write it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import model as dev
from .model import DEFAULT_GEOMETRY as G
from .model import ROM_DEG, SERVOS, WRIST_ANGLES
from . import kinematics as k
from . import statics as st
from ...numerics import finite_difference_jacobian
from ...report_writer import write_report
from ...studies import study_name
from ...studies.compare import Comparison, Verdict, comparison_json, render_report

GRID_N = 11  # points per axis over the Table 3.1 box (corners included)
LIMIT_NAMES = {
    "servo_travel_rad": "servo travel", "bushing_near_m": "bushing near gimbal", "bushing_far_m": "bushing off rod end",
    "rod_rod_m": "rods collide", "rod_forearm_m": "rod hits forearm", "rod_points_back": "rod points back",
}


def _axis_extent(axis: int, sign: float) -> tuple[float, list[str]]:
    """Largest |angle| (deg, 0.05 deg resolution) reachable along one wrist axis from home, and what stops it."""
    def bad(deg):
        th = np.zeros(3)
        th[axis] = np.radians(sign * deg)
        return k.violations(th)

    degs = np.arange(1.0, 181.0, 1.0)
    th = np.zeros((len(degs), 3))
    th[:, axis] = np.radians(sign * degs)
    broken = [bool(v) for v in k.violations_many(th)]  # the 1 deg scan in one call; the bisection pose by pose
    if any(broken):
        i = broken.index(True)
        lo, hi = (degs[i - 1] if i else 0.0), degs[i]
        while hi - lo > 0.05:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if bad(mid) else (mid, hi)
        return sign * lo, bad(hi)
    return sign * 180.0, []


def _box_scan() -> dict:
    """Every pose of the GRID_N^3 Table 3.1 grid: margins, servo angles, J singular values, torques."""
    grid = [np.linspace(*ROM_DEG[n], GRID_N) for n in WRIST_ANGLES]
    poses = np.array(list(itertools.product(*grid)))
    q, sig, lim, iso, bad, dx, ok = [], [], [], [], [], [], []
    all_margins, back = k.clearance_arrays(np.radians(poses))
    for p, v in zip(poses, k.violations_of(all_margins, back)):
        th = np.radians(p)
        ok.append(not v)
        if v:
            bad.append((p.tolist(), v))
            continue
        rods = k.rod_vectors(th, G)  # B - A, D - C: the servo angles, the Jacobian and the B_x > A_x margin
        q.append(k.servo_angles_of(*rods))
        J = k.jacobian(th, G, rods=rods)
        sig.append(np.linalg.svd(J, compute_uv=False))
        axis_limits, isotropic = st.torque_limits(J, G.servo_torque, sig[-1])  # one hull for both; J's rank from sig
        lim.append(axis_limits)
        iso.append(isotropic)
        dx.append(min(rods[0][0], rods[1][0]))  # B_x - A_x, D_x - C_x
    keys = list(k.MARGIN_KEYS)
    margins = np.stack([all_margins[key] for key in keys], 1)[np.array(ok)]
    lim = np.array(lim)
    ok_poses = poses[np.array(ok)]
    worst = {key: ok_poses[int(np.argmin(margins[:, j]))].tolist() for j, key in enumerate(keys)}
    return {
        "poses": poses, "ok_poses": ok_poses, "bad": bad, "margins": margins, "keys": keys, "worst": worst,
        "q": np.array(q), "sigma": np.array(sig), "limits": lim, "iso": np.array(iso), "dx": np.array(dx),
    }


def _random_check(n: int = 1500) -> int:
    """Random poses inside the box (between grid points): how many break a limit."""
    rng = np.random.default_rng(0)
    lo = np.radians([ROM_DEG[a][0] for a in WRIST_ANGLES])
    hi = np.radians([ROM_DEG[a][1] for a in WRIST_ANGLES])
    return int(np.count_nonzero(k.first_violations(*k.clearance_arrays(rng.uniform(lo, hi, size=(n, 3)))) >= 0))


def _slice_map(theta_r_deg: float, f_deg: np.ndarray, s_deg: np.ndarray) -> np.ndarray:
    """Code of the first violated limit (0 = reachable) on a theta_F x theta_S slice."""
    codes = {name: i + 1 for i, name in enumerate(LIMIT_NAMES)}
    poses = np.radians([[f, theta_r_deg, s] for s, f in itertools.product(s_deg, f_deg)])
    code_of = np.array([0] + [codes[key] for key in k.FIRST_VIOLATION_KEYS])  # index -1 (reachable) -> 0
    first = code_of[k.first_violations(*k.clearance_arrays(poses)) + 1]
    return first.astype(int).reshape(len(s_deg), len(f_deg))


def _servo_sweeps() -> dict:
    """Servo angles (deg) along each wrist axis through its Table 3.1 range (121 samples), the others at 0."""
    out = {}
    for i, name in enumerate(WRIST_ANGLES):
        deg = np.linspace(*ROM_DEG[name], 121)
        qs = []
        for d in deg:
            th = np.zeros(3)
            th[i] = np.radians(d)
            qs.append(np.degrees(k.servo_angles(th)))
        out[name] = (deg, np.array(qs))
    return out


def _fig_servo_angles(study: "CramerStudy"):
    """Servo angles along each wrist axis through its Table 3.1 range."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharey=True)
    for i, (ax, name) in enumerate(zip(axes, WRIST_ANGLES)):
        deg, qs = study.servo_sweeps[name]
        for j, sname in enumerate(SERVOS):
            ax.plot(deg, qs[:, j], label=sname, ls="--" if j >= 2 else "-")  # dashed: rod 2 (may overlay rod 1)
        ax.axhline(np.degrees(G.servo_travel), color="k", ls=":", lw=0.8)
        ax.axhline(-np.degrees(G.servo_travel), color="k", ls=":", lw=0.8)
        ax.set_xlabel(f"{name} [deg] ({dev.WRIST_ANGLE_LABELS[name]})")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("servo angle [deg]")
    axes[0].legend(fontsize=8)
    fig.suptitle("CRAMER servo angles, eqs. (3.4)-(3.7), one wrist axis at a time (dotted: assumed servo travel)")
    return fig


def _fig_torque_polytope_home(study: "CramerStudy"):
    """The wrist torque polytope at home with the pure-axis limits and the largest ball."""
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    J0, hull = study.home_jacobian, study.home_hull
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection([hull.points[s] for s in hull.simplices], alpha=0.25,
                                         facecolor="tab:blue", edgecolor="tab:blue", lw=0.3))
    lim0 = st.axis_torque_limits(J0, G.servo_torque)
    for i, c in enumerate(("tab:red", "tab:green", "tab:purple")):
        e = np.zeros(3)
        e[i] = lim0[i]
        ax.plot(*np.stack([-e, e]).T, color=c, lw=2, label=f"{WRIST_ANGLES[i]}: +-{lim0[i]:.2f} N·m")
    r = st.isotropic_torque(J0, G.servo_torque)
    u, v = np.mgrid[0:2 * np.pi:30j, 0:np.pi:15j]
    ax.plot_wireframe(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v), color="k", lw=0.3)
    m = 1.1 * np.abs(hull.points).max()
    ax.set(xlim=(-m, m), ylim=(-m, m), zlim=(-m, m), xlabel="tau_F [N·m]", ylabel="tau_R [N·m]", zlabel="tau_S [N·m]")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Wrist torque polytope at home (4 x {G.servo_torque:.2f} N·m);\nwire ball: {r:.2f} N·m in every direction")
    return fig


def _fig_torque_over_rom(study: "CramerStudy"):
    """Max pure torque per axis (and in any direction) over the Table 3.1 box."""
    import matplotlib.pyplot as plt

    box = study.box
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.boxplot([box["limits"][:, i] for i in range(3)] + [box["iso"]], whis=(0, 100))
    ax.set_xticks([1, 2, 3, 4], [*(f"{n}" for n in WRIST_ANGLES), "any direction"])
    ax.set_ylabel("max wrist torque [N·m]")
    ax.set_title(f"Torque capability over the {len(box['ok_poses'])} poses of the Table 3.1 box (min to max)")
    ax.grid(alpha=0.3)
    return fig


def _fig_reachability_slices(study: "CramerStudy"):
    """Where the mechanism stops (first limit broken) on theta_F x theta_S slices."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    slices, f_deg, s_deg = study.slices, study.f_deg, study.s_deg
    colors = ["#d9f2d9", "#f4a582", "#92c5de", "#0571b0", "#ca0020", "#7b3294", "#404040"]
    cmap = ListedColormap(colors)
    fig, axes = plt.subplots(1, len(slices), figsize=(5 * len(slices), 4.4), sharey=True)
    for ax, (tr, code) in zip(axes, slices.items()):
        ax.pcolormesh(f_deg, s_deg, code, cmap=cmap, vmin=-0.5, vmax=len(colors) - 0.5, shading="nearest")
        (f0, f1), (s0, s1) = ROM_DEG["theta_F"], ROM_DEG["theta_S"]
        ax.plot([f0, f1, f1, f0, f0], [s0, s0, s1, s1, s0], "k--", lw=1.2)
        ax.set_title(f"theta_R = {tr:g} deg")
        ax.set_xlabel("theta_F [deg]")
    axes[0].set_ylabel("theta_S [deg]")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colors]
    fig.legend(handles, ["reachable", *LIMIT_NAMES.values()], loc="lower center", ncol=7, fontsize=8)
    fig.suptitle("Where CRAMER stops (first limit broken); dashed: Table 3.1 box")
    fig.subplots_adjust(bottom=0.22)
    return fig


FIGURES = {"servo_angles": _fig_servo_angles, "torque_polytope_home": _fig_torque_polytope_home,
           "torque_over_rom": _fig_torque_over_rom, "reachability_slices": _fig_reachability_slices}  # file name -> writer


def figures(study: "CramerStudy") -> dict:
    """File name -> figure (FIGURES)."""
    return {name: fig(study) for name, fig in FIGURES.items()}


def compute() -> "CramerStudy":
    """Axis extents, the box scan, random poses, reachability slices, Jacobian checks and torques."""
    extents = {n: [_axis_extent(i, -1.0), _axis_extent(i, 1.0)] for i, n in enumerate(WRIST_ANGLES)}
    box = _box_scan()
    n_random_bad = _random_check()
    f_deg, s_deg = np.arange(-130.0, 131.0, 5.0), np.arange(-150.0, 151.0, 5.0)
    slices = {tr: _slice_map(tr, f_deg, s_deg) for tr in (ROM_DEG["theta_R"][0], 0.0, ROM_DEG["theta_R"][1])}

    J0 = k.jacobian(np.zeros(3))
    fd_err = max(float(np.abs(k.jacobian(np.radians(p)) - finite_difference_jacobian(k.servo_angles, np.radians(p))).max())
                 for p in box["ok_poses"][:: max(1, len(box["ok_poses"]) // 40)])
    home_lim = st.axis_torque_limits(J0, G.servo_torque)
    min_lim = box["limits"].min(axis=0)
    argmin_lim = [box["ok_poses"][int(np.argmin(box["limits"][:, i]))].tolist() for i in range(3)]
    m = box["margins"].min(axis=0)
    margin_txt = {key: (f"{np.degrees(v):.2f} deg" if key.endswith("_rad") else f"{1e3 * v:.1f} mm")
                  for key, v in zip(box["keys"], m)}
    q_deg = np.degrees(box["q"])

    results = {
        "seed": dev.SEED,
        "geometry": G.as_mm(),
        "seed_values": {
            "servo": dev.SERVO_MODEL, "servo_torque_kgf_cm": dev.SERVO_TORQUE_KGF_CM,
            "table_3_1_printed_deg": dev.TABLE_3_1_PRINTED_DEG, "rom_deg_as_read": ROM_DEG,
            "adl_range_deg_as_read": dev.ADL_RANGE_DEG,
        },
        "servo_torque_Nm": G.servo_torque,
        "home": {"q_deg": np.degrees(k.servo_angles(np.zeros(3))), "jacobian": J0,
                 "max_torque_Nm": dict(zip(WRIST_ANGLES, home_lim)),
                 "isotropic_torque_Nm": st.isotropic_torque(J0, G.servo_torque)},
        "axis_extents_deg": {n: {"min": e[0][0], "min_stopped_by": e[0][1], "max": e[1][0], "max_stopped_by": e[1][1]}
                             for n, e in extents.items()},
        "box": {
            "grid_points_per_axis": GRID_N, "poses": len(box["poses"]), "unreachable": box["bad"],
            "random_poses": 1500, "random_unreachable": n_random_bad,
            "min_margins": dict(zip(box["keys"], m)), "worst_pose_deg": box["worst"],
            "servo_range_deg": {s: [q_deg[:, j].min(), q_deg[:, j].max()] for j, s in enumerate(SERVOS)},
            "min_B_x_minus_A_x_mm": 1e3 * box["dx"].min(),
            "jacobian_singular_values_min_max": [box["sigma"][:, -1].min(), box["sigma"][:, 0].max()],
            "max_torque_Nm_min_over_box": dict(zip(WRIST_ANGLES, min_lim)),
            "max_torque_Nm_max_over_box": dict(zip(WRIST_ANGLES, box["limits"].max(axis=0))),
            "weakest_pose_deg": dict(zip(WRIST_ANGLES, argmin_lim)),
            "isotropic_torque_Nm_min_max": [box["iso"].min(), box["iso"].max()],
        },
        "jacobian_fd_max_abs_error": fd_err,
    }

    comparisons = _comparisons(box, n_random_bad, home_lim, fd_err)
    return CramerStudy(results, comparisons, extents, box, n_random_bad, slices, f_deg, s_deg, home_lim, min_lim,
                       argmin_lim, margin_txt, q_deg, fd_err, _servo_sweeps(), J0, st.torque_hull(J0, G.servo_torque))


def _comparisons(box: dict, n_random_bad: int, home_lim, fd_err: float) -> tuple[Comparison, ...]:
    """The dissertation's statements beside ours: servo torque, the B_x > A_x condition, the box, torque, Jacobian."""
    return (
        Comparison("servo torque", "30 kg-cm each (Sect. 3.3)", f"{G.servo_torque:.3f} N·m", Verdict.REPRODUCED,
                   "unit conversion"),
        Comparison("B_x = A_x, D_x = C_x outside the workspace (Sect. 3.4.1)", "stated",
                   f"smallest B_x - A_x over the box {1e3 * box['dx'].min():.0f} mm",
                   Verdict.REPRODUCED if box["dx"].min() > 0 else Verdict.DEVIATES),
        Comparison(f"Table 3.1 box, every combination ({GRID_N}^3 grid + 1500 random poses)", '"range of motion of CRAMER"',
                   f"{len(box['poses']) - len(box['bad'])}/{len(box['poses'])} grid and {1500 - n_random_bad}/1500 random "
                   "poses reachable", Verdict.BY_CONSTRUCTION if not box["bad"] and n_random_bad == 0 else Verdict.DEVIATES,
                   "reachable everywhere because the geometry was chosen so (assumption 1)"
                   if not box["bad"] and n_random_bad == 0 else "NOT everywhere, see below"),
        Comparison("wrist torque capability", None,
                   f"at home {home_lim[0]:.2f} / {home_lim[1]:.2f} / {home_lim[2]:.2f} N·m (F / R / S)", Verdict.NOT_IN_SEED,
                   "only 'higher torques' wanted, Sect. 3.5"),
        Comparison("Jacobian, Appendix A.1", "analytic (A.2)-(A.3)",
                   f"implemented as printed; max deviation from finite differences {fd_err:.1e} rad/rad",
                   Verdict.REPRODUCED if fd_err < 1e-8 else Verdict.DEVIATES),
    )


@dataclass(frozen=True)
class CramerStudy:
    """Everything reports/cramer shows: plain numbers (results), comparison rows and figure data."""

    results: dict
    comparisons: tuple[Comparison, ...]
    extents: dict  # axis -> [(min deg, stopped by), (max deg, stopped by)]
    box: dict  # the GRID_N^3 box scan (_box_scan)
    n_random_bad: int
    slices: dict  # theta_R deg -> first-limit code map
    f_deg: np.ndarray
    s_deg: np.ndarray
    home_limits_Nm: np.ndarray
    min_limits_Nm: np.ndarray
    weakest_pose_deg: list
    margin_text: dict
    servo_deg_over_box: np.ndarray
    fd_error: float
    servo_sweeps: dict
    home_jacobian: np.ndarray
    home_hull: object


def results_json(study: CramerStudy) -> dict:
    return {**study.results, "comparisons": comparison_json(study.comparisons)}


def run(report_dir: Path) -> Path:
    return write(compute(), report_dir)


def write(study, report_dir: Path) -> Path:
    """The report folder from a computed study (exo_opt.studies: run = write(compute()))."""
    from ...plots import check_figures

    return write_report(report_dir, readme(study), results_json(study), check_figures(figures(study)))


def _readme_rows(study: CramerStudy) -> dict:
    """The README's tables as rows of strings and numbers (the headers are in templates/readme.md.j2)."""
    box, lims = study.box, study.box["limits"]
    ranges = []
    for n in WRIST_ANGLES:
        (lo, lo_by), (hi, hi_by) = study.extents[n]
        t_lo, t_hi = ROM_DEG[n]
        why = ", ".join(sorted({LIMIT_NAMES[x] for x in lo_by + hi_by})) or "none up to 180 deg"
        ranges.append([f"{n} ({dev.WRIST_ANGLE_LABELS[n]})", f"{t_lo:g} .. {t_hi:g}", f"{t_hi - t_lo:g}",
                       f"{dev.ADL_RANGE_DEG[n]:g}", f"{lo:.1f} .. {hi:.1f}", f"{hi - lo:.1f}", why,
                       "yes" if lo <= t_lo and hi >= t_hi else "NO"])
    return {
        "ranges": ranges,
        "margins": [[LIMIT_NAMES[key], study.margin_text[key], np.round(box["worst"][key], 1).tolist()] for key in box["keys"]],
        "servos": [[s, f"{q.min():.1f}", f"{q.max():.1f}"] for s, q in zip(SERVOS, study.servo_deg_over_box.T)],
        "torques": [[n, f"{study.home_limits_Nm[i]:.2f}",
                     f"{study.min_limits_Nm[i]:.2f} at {np.round(study.weakest_pose_deg[i], 1).tolist()}",
                     f"{lims[:, i].max():.2f}"] for i, n in enumerate(WRIST_ANGLES)],
    }


def readme(study: CramerStudy) -> str:
    """README.md of reports/cramer: the computed study's numbers in templates/readme.md.j2 (no computation here)."""
    box = study.box
    return render_report(
        __package__, "readme.md.j2", name=study_name(__name__), SEED=dev.SEED, G=G, geo=G.as_mm(), study=study,
        results=study.results, extents=study.extents, box=box, margin_text=study.margin_text,
        home_q_deg=np.round(study.results["home"]["q_deg"], 2).tolist(), rows=_readme_rows(study),
        sigma=(box["sigma"][:, -1].min(), box["sigma"][:, 0].max()), iso=(box["iso"].min(), box["iso"].max()),
        model_doc=dev.__doc__)
