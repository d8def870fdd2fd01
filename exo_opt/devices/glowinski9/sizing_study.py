"""The sizing section of reports/glowinski: the seed's drive selection redone with datasheet data.

Seed 001_ab6dbec3f0a6a0d3.txt, Sect. 2.7 picks three maxon kits by hand (EC 32 flat + GP 32 A at
z6-z8, 0.24 kg; EC 45 flat + GP 42 C at z5, 0.57 kg; EC 90 flat + GP 62 A at z2-z4, 2.14 kg). This
module redoes that selection with the engine (exo_opt.actuators.sizing) on the packaged catalog
(MGDB + the seed's own maxon rows): for each variant alone and for all three together, the
paper's kits re-checked with the datasheet ratings of their parts where the catalog holds them,
the total drive mass under a cap on the gear ratio, and the reflected inertia J·N² against the
limb's own inertia about each joint (backdrivability).

`compute(samples)` returns a `SizingStudy`; `write(study)` turns it into (markdown, results dict,
figures), the words in templates/sizing.md.j2 and requirements.md.j2, the selected-drive table the
design report's (exo_opt.report_blocks); study.py computes it with its own parts and writes it once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ExoOptError
from . import DEVICE
from . import model as dev

DESIGN_NAME = next(iter(DEVICE.designs))  # the built-in design sized here ("glowinski9")

PAPER_CHOICE = {  # Sect. 2.7, 001_ab6dbec3f0a6a0d3.txt: (kit, mass kg, max torque N·m)
    "z8": ("EC32 flat 267121 + GP32A 166164", 0.24, 1.19), "z7": ("EC32 flat 267121 + GP32A 166164", 0.24, 1.19),
    "z6": ("EC32 flat 267121 + GP32A 166164", 0.24, 1.19), "z5": ("EC45 flat 339285 + GP42C 203129", 0.57, 10.88),
    "z4": ("EC90 flat 429271 + GP62A 110505", 2.14, 39.2), "z3": ("EC90 flat 429271 + GP62A 110505", 2.14, 39.2),
    "z2": ("EC90 flat 429271 + GP62A 110505", 2.14, 39.2),
}
RATIO_CAPS = (20, 30, 40, 50, 75, 100, 150, 200, 300, 500, 1000, None)  # None: no cap
INERTIA_FACTORS = (4.0, 2.0, 1.0, 0.5, 0.25)  # J·N² cap as a multiple of the limb's least inertia about the joint
ALL = "all three"
# a substitute motor for a missing one must have the kit's implied motor mass within this fraction
MASS_MATCH = 0.10


@dataclass(frozen=True)
class KitCheck:
    """One of the paper's kits re-checked with datasheet ratings, under the paper's loads (Table 4 masses)."""

    kit: str  # paper_drive id
    axes: tuple[str, ...]
    motor_part: str  # the paper's part numbers
    gearhead_part: str
    paper_mass_kg: float
    paper_max_torque_Nm: float
    found: tuple[str, ...]  # catalog rows holding the paper's parts with ratings
    missing: tuple[str, ...]  # the paper's parts without datasheet ratings in the catalog
    substitutes: tuple[str, ...]  # motors used instead, and why
    checks: tuple  # (axis, Candidate) per axis and drive
    reference: str = ""  # what is known where no drive could be formed


@dataclass(frozen=True)
class SizingStudy:
    samples: int
    motions: tuple[str, ...]
    ours: dict  # case (each motion, ALL) -> SizingResult (sequential, strict)
    ours_global: object  # SizingResult, ALL, global
    allow_unverified: object  # SizingResult, ALL, --allow-unverified
    paper_kits: object  # SizingResult of the paper's printed kits (peak check only), our loads
    table4_peak_Nm: dict  # axis -> peak requirement with the Table 4 drive masses, every motion
    kit_checks: tuple[KitCheck, ...]
    ratio_caps: tuple  # (cap or None, SizingResult or None, refusal message or "")
    limb_inertia_kg_m2: dict  # axis -> (least, largest) M_jj over the motions' end poses, our drives in place
    inertia_caps: tuple  # (factor, SizingResult or None, refusal message or "")
    catalog_drives: int
    excluded: dict
    issue20: dict | None = None  # compute_requirements: default requirements, transparency front, session


def compute(samples: int = 401, global_part: dict | None = None, caps_part: dict | None = None) -> SizingStudy:
    """Run every sizing of the section (about 25 sequential sizings and one global one).

    Two independent halves (the runner computes them in parallel processes and passes them in): `global_part`
    (all three motions: sequential, global, loose, paper kits) and `caps_part` (each motion alone, the ratio and
    J·N² caps); either absent is computed here.
    """
    g = global_part or compute_global(samples)
    c = caps_part or compute_caps(samples)
    return SizingStudy(samples, g["names"], {**c["alone"], ALL: g["all"]}, g["global"], g["loose"], g["kits"],
                       g["table4_peak"], g["kit_checks"], c["ratio_caps"], c["limb"], c["inertia_caps"],
                       g["catalog_drives"], g["excluded"], c.get("issue20"))


def _inputs(samples: int):
    """(design, motion names, torque bases, catalog, its drives, catalog name): what both halves size with."""
    from ...actuators.catalog import load_catalog
    from ...actuators.drive import drive_arrays
    from ...actuators.sizing import build_bases

    design = dev.design()
    names = tuple(m.name for m in design.motions)
    catalog = load_catalog()
    return design, names, build_bases(design, names, samples), catalog, drive_arrays(catalog), "packaged catalog"


def compute_global(samples: int = 401) -> dict:
    """All three motions together: sequential (top 3), global from it, loose (unverified allowed), the paper's kits."""
    from ...actuators.drive import drive_arrays
    from ...actuators.sizing import paper_kit_drives, size_global, size_sequential

    design, names, bases, catalog, drives, name = _inputs(samples)
    together = size_sequential(drives, bases, 3, 25.0, True, name)
    table4 = {k: dev.ACTUATORS[k][1] for k in dev.ACTUATORS}
    index = {s.label: s.joint_index for s in bases[0].sites}
    return {
        "names": names, "all": together,
        "global": size_global(drives, bases, 25.0, True, name, incumbent=together, top=3),
        "loose": size_sequential(drives, bases, 1, 25.0, False, name),
        "kits": size_sequential(drive_arrays(paper_kit_drives(catalog)), bases, 1, 25.0, False, "paper kits"),
        "table4_peak": {a: max(float(np.max(np.abs(b.torques(table4)[:, index[a]]))) for b in bases) for a in index},
        "kit_checks": paper_kit_checks(catalog, bases, table4), "catalog_drives": len(drives),
        "excluded": dict(drives.excluded),
    }


def compute_caps(samples: int = 401) -> dict:
    """Each motion alone, and all three under each cap on the gear ratio and on J·N² (limb inertia with the
    uncapped drives of all three in place)."""
    from ...actuators.drive import DriveConstraints
    from ...actuators.sizing import size_sequential

    design, names, bases, catalog, drives, name = _inputs(samples)
    alone = {n: size_sequential(drives, [b], 1, 25.0, True, name) for n, b in zip(names, bases)}

    def capped(constraints):
        try:
            return size_sequential(drives, bases, 1, 25.0, True, name, constraints), ""
        except ExoOptError as exc:
            return None, str(exc)

    caps = tuple((c, *capped(None if c is None else DriveConstraints(max_ratio=float(c)))) for c in RATIO_CAPS)
    uncapped = next(r for c, r, _ in caps if c is None)  # the drives of all three motions, no cap: sized above
    limb = limb_inertia(design, bases, uncapped.masses_kg)
    icaps = tuple((f, *capped({a: DriveConstraints(max_reflected_inertia_kg_m2=f * limb[a][0]) for a in limb}))
                  for f in INERTIA_FACTORS)
    return {"alone": alone, "ratio_caps": caps, "limb": limb, "inertia_caps": icaps,
            "issue20": compute_requirements(samples, bases)}


from ...actuators.requirements import pareto_front, transparency_grid, transparency_of  # noqa: E402


def compute_requirements(samples: int = 401, bases=None) -> dict:
    """Issue 20: the design's default requirements (3 rad/s at every joint) against none; the lightest set for each
    pair of bounds on the worst back-drive torque and the worst reflected-inertia ratio (every joint, with the
    default requirements), and its Pareto front; the default session sized beside the single motions."""
    from dataclasses import replace

    from ...actuators.requirements import NONE, Requirements, design_requirements
    from ...actuators.session import session_basis
    from ...actuators.sizing import JointOptions, build_bases, prepare_drives, size_bases, with_requirements

    design = dev.design()
    names = tuple(m.name for m in design.motions)
    if bases is None:  # else the design's motions' bases at these samples, built by the caller (compute_caps)
        bases = build_bases(design, names, samples)
    reqs = {a.label: Requirements(**design_requirements(design, a.label)) for a in design.actuators}
    sets = prepare_drives(design, options={a: JointOptions(requirements=r) for a, r in reqs.items()})
    default = size_bases(sets, bases)
    plain = size_bases(with_requirements(sets, {a: NONE for a in sets.options}), bases)
    try:  # what hold_range adds on top of the default (the worst gravity torque held continuously at every joint)
        held = size_bases(with_requirements(sets, {a: replace(o.requirements, hold_range=True)
                                                   for a, o in sets.options.items()}), bases, count=False)
        held_msg = ""
    except ExoOptError as exc:
        held, held_msg = None, _short(str(exc))
    grid = transparency_grid(sets, bases, short=_short)
    ses = next(iter(design.sessions), None)
    session = transient = None
    if ses is not None:
        sb = session_basis(design, ses, samples)
        session = (ses, size_bases(sets, [sb]))
        transient = session_transient(design, ses, sb, session[1])
    return {"default": default, "plain": plain, "grid": grid, "session": session, "limb": dict(sets.limb_inertia),
            "transient": transient, "hold_range": (held, held_msg)}


TRANSIENT_DRIVE = ("EC32flat-267121", "GP32A-166167", "z7")  # the seed's wrist motor (a row with both thermal time
# constants) on the packaged maxon file's GP 32 A of a known ratio, at the wrist flexion joint


def session_transient(design, ses, basis, sized) -> dict:
    """The two-node winding transient of the seed's wrist motor over the repeated session (MGDB rows give no
    thermal time constants, so none of our drives can be simulated): the EC 32 flat row of the seed's file
    (τ_w 8.1 s, τ_m 108 s) with the GP 32 A 166167 gearhead, at z7 with the session sizing's drive masses."""
    from ...actuators.catalog import PAPER_CATALOG, load_catalog
    from ...actuators.drive import Drive
    from ...actuators.session import winding_transient

    cat = load_catalog(PAPER_CATALOG)
    mid, gid, axis = TRANSIENT_DRIVE
    drive = Drive(cat.motor(mid), cat.gearhead(gid))
    j = next(s.joint_index for s in basis.sites if s.label == axis)
    tr = winding_transient(drive, basis.traj.t, basis.torques(sized.masses_kg)[:, j], basis.traj.a[:, j], ses.repeat,
                           25.0, history=True)
    return {"drive": drive.id, "axis": axis, **tr}


def limb_inertia(design, bases, masses: dict) -> dict:
    """axis -> (least, largest) diagonal mass-matrix entry [kg·m²] over every motion's start and end pose.

    The inertia the joint's drive moves (exoskeleton + arm + the other drives at `masses`), from
    Drake's CalcMassMatrix; the drive's own reflected inertia J·N² is compared with it.
    """
    from ...pipeline import set_drive_masses

    model = design.plant()
    plant, ctx = model.plant, model.new_context()
    set_drive_masses(design, plant, ctx, masses)
    diag = []
    for b in bases:
        for q in (b.traj.q[0], b.traj.q[-1]):
            plant.SetPositions(ctx, q)
            diag.append(np.diag(plant.CalcMassMatrix(ctx)))
    diag = np.array(diag)
    return {s.label: (float(diag[:, s.joint_index].min()), float(diag[:, s.joint_index].max())) for s in bases[0].sites}


def words(template: str, sentence: str, **values) -> str:
    """One sentence of this package's prose (macro `sentence` of templates/`template`) filled from numbers."""
    from ...templating import environment

    return str(getattr(environment(__package__).get_template(template).module, sentence)(**values))


def _mgdb_row(catalog, part: str, kind: str):
    """The MGDB row (id MM_<part>) of a maxon part number, or None."""
    rows = catalog.motors if kind == "motor" else catalog.gearheads
    return next((r for r in rows if r.id == f"MM_{part}"), None)


def paper_kit_checks(catalog, bases, loads: dict) -> tuple[KitCheck, ...]:
    """Each paper kit evaluated, with every check, at each of its joints under `loads` (kg per axis).

    A part in MGDB is used as is. A motor MGDB lacks is replaced by the MGDB motors of the same
    frame: the rotor inertia of the packaged row of that part (or, if it has none, of a sibling
    winding of its family in the packaged data), a motor mass within MASS_MATCH of the kit's mass
    less its gearhead's, and mounting that gearhead. A kit whose gearhead MGDB lacks cannot be formed.
    """
    from ...actuators.drive import Drive, drive_arrays
    from ...actuators.select import candidate, evaluate
    from ...actuators.sizing import joint_requirement_for

    out = []
    for kit in catalog.paper_drives:
        motor_part = catalog.motor(kit.motor).part_number
        gear_part = catalog.gearhead(kit.gearhead).part_number
        motor, gear = _mgdb_row(catalog, motor_part, "motor"), _mgdb_row(catalog, gear_part, "gearhead")
        found = tuple(r.id for r in (motor, gear) if r is not None)
        missing = tuple(f"{kind} {part}" for kind, part, r in (("motor", motor_part, motor),
                                                               ("gearhead", gear_part, gear)) if r is None)
        motors, why, reference = ([motor] if motor is not None else []), [], ""
        if motor is None:
            own = catalog.motor(kit.motor)
            # the part's own packaged row, else a sibling winding of its family (one with a mass first)
            siblings = sorted((m for m in catalog.motors if m.family == own.family and m.rotor_inertia is not None
                               and not m.id.startswith("MM_")), key=lambda m: m.mass is None)
            frame = own if own.rotor_inertia is not None else next(iter(siblings), None)
            if frame is not None and gear is not None:
                target = kit.mass - gear.mass
                motors = [m for m in catalog.motors if m.id.startswith("MM_") and m.rotor_inertia is not None
                          and abs(m.rotor_inertia / frame.rotor_inertia - 1) < 1e-6 and m.mass is not None
                          and abs(m.mass / target - 1) <= MASS_MATCH and gear.id in (m.compatible or ())]
                why = [words("kits.md.j2", "substitute", m=m, frame=frame, kit=kit, gear=gear) for m in motors]
            if frame is not None:
                same = [m.id for m in catalog.motors if m.id.startswith("MM_") and m.rotor_inertia is not None
                        and abs(m.rotor_inertia / frame.rotor_inertia - 1) < 1e-6]
                reference = words("kits.md.j2", "reference", frame=frame, sibling=frame is not own, kit=kit,
                                  gearless=gear is None, same=same)
        checks = []
        if gear is not None:
            for m in motors:
                d = drive_arrays([Drive(m, gear)], exclude_unknown=False)
                for axis in kit.joints:
                    req = joint_requirement_for(bases, axis, {k: v for k, v in loads.items() if k != axis})
                    ev = evaluate(d, req, 25.0, prune=False)
                    checks.append((axis, candidate(d, ev, 0, True)))
        out.append(KitCheck(kit.id, tuple(kit.joints), motor_part, gear_part, float(kit.mass), float(kit.max_torque),
                            found, missing, tuple(why), tuple(checks), reference))
    return tuple(out)


# ---------------------------------------------------------------- writer: numbers for sizing.md.j2, figures, JSON


def _short(message: str) -> str:
    """A refusal without its drive counts and remedy: the joint, the binding check, the closest drive."""
    import re

    text = re.sub(r" \(\d+ candidates \(drives left out: [^)]*\)\)", "", message)
    return text.split("; use a catalog")[0].split(" [sequential")[0]


def _g(x, digits=3) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _jn2(c, scale: float = 1.0) -> str:
    """J·N² of a Candidate (divided by `scale`); '≥' where the gearhead inertia is unknown (rotor only)."""
    low = any(n.startswith("gearhead inertia unknown") for n in c.notes)
    return ("≥" if low else "") + _g(c.reflected_inertia_kg_m2 / scale)


def _order(study: SizingStudy) -> tuple:
    return tuple(study.ours[ALL].history[-1])  # distal to proximal


def case_table(study: SizingStudy) -> str:
    """Section 1's table: the selected drives of each case in the reports' shared drive table (exo_opt.report_blocks)."""
    from ...actuators.sizing import sizing_json
    from ...report_blocks import drive_table, md_table

    order, rows = _order(study), []
    for case in (*study.motions, ALL):
        by_axis = {j["axis"]: j for j in sizing_json(study.ours[case])["joints"].values()}
        header, body, formats = drive_table({a: by_axis[a] for a in order})
        rows += [[case, *r] for r in body]
        rows.append([case, "total", "", "", study.ours[case].total_mass_kg, *[""] * (len(header) - 4)])
    return md_table(["motions", *header], rows, [None, *formats])


def _kit_values(study: SizingStudy, order) -> dict:
    """Sections 1-2: per joint against the paper, the re-checked kits' rows and where their printed maximum lies."""
    allr = study.ours[ALL]
    cmp_rows = [(a, PAPER_CHOICE[a][0], PAPER_CHOICE[a][1], PAPER_CHOICE[a][2], study.table4_peak_Nm[a], c.drive_id,
                 c.mass_kg, _g(c.ratio, 4), c.peak_required_Nm, c.peak_available_Nm, PAPER_CHOICE[a][1] / c.mass_kg,
                 kit.motor, kit.mass_kg)
                for a in order for c, kit in [(allr.selections[a].best, study.paper_kits.selections[a].best)]]
    checks = [(k, axis, c) for k in study.kit_checks for axis, c in k.checks]
    kit_rows = [(k.kit, axis, c.drive_id, c.mass_kg, k.paper_mass_kg, _g(c.ratio, 4), c.peak_required_Nm,
                 c.peak_available_Nm, k.paper_max_torque_Nm, c.rms_required_Nm, c.continuous_available_Nm,
                 c.speed_required_rad_s, c.speed_available_rad_s, c.winding_temperature_C,
                 _g(c.reflected_inertia_kg_m2), c.binding, c.margin, c.feasible) for k, axis, c in checks]
    rules = []
    for k in study.kit_checks:
        for axis, c in k.checks[:1] if len({x.drive_id for _, x in k.checks}) == 1 else k.checks:
            f = k.paper_max_torque_Nm
            where = ("below its continuous rating" if f < c.continuous_available_Nm else
                     "between its continuous and our peak rating" if f <= c.peak_available_Nm else
                     "above our peak rating")
            rules.append({"f": f, "c": c, "kit": k.kit, "where": where})
    covers = [a for a in order if allr.masses_kg[a] >= max(study.ours[n].masses_kg[a] for n in study.motions) - 1e-12]
    cover = {"lighter": [a for a in order if a not in covers] if len(covers) != len(order) else [],
             "setters": [(a, max(study.motions, key=lambda n: study.ours[n].masses_kg[a])) for a in order]}
    changed = [a for a in order if study.allow_unverified.selections[a].best.drive_id != allr.selections[a].best.drive_id]
    return {"cmp_rows": cmp_rows, "kit_rows": kit_rows, "kit_checks": [(axis, c) for _, axis, c in checks],
            "rules": rules, "cover": cover, "changed": changed,
            "same_global": all(study.ours_global.selections[a].best.drive_id == allr.selections[a].best.drive_id
                               for a in order)}


def _cap_values(study: SizingStudy, order) -> dict:
    """Section 3: the ratio caps, the limb's inertia against J·N², the caps on J·N²."""
    allr, limb = study.ours[ALL], study.limb_inertia_kg_m2
    cap_rows, cap_points = [], []
    for cap, res, msg in study.ratio_caps:
        label = "none" if cap is None else f"{cap}"
        if res is None:
            cap_rows.append((label, None, None, None, None, "refused: " + _short(msg)))
            continue
        worst = max(order, key=lambda a: res.selections[a].best.reflected_inertia_kg_m2 / limb[a][0])
        cap_rows.append((label, res.total_mass_kg, res.masses_kg["z4"], sum(res.masses_kg[a] for a in ("z2", "z3", "z4")),
                         f"{worst} {_jn2(res.selections[worst].best, limb[worst][0])}", ""))
        cap_points.append((cap, res))
    kit_jn2 = {axis: c.reflected_inertia_kg_m2 for k in study.kit_checks for axis, c in k.checks}
    inertia_rows = [(a, _g(limb[a][0]), _g(limb[a][1]), _jn2(c), _jn2(c, limb[a][0]), _g(c.ratio, 4),
                     _g(kit_jn2.get(a)), _g(kit_jn2[a] / limb[a][0]) if a in kit_jn2 else "—")
                    for a in order for c in [allr.selections[a].best]]
    icap_rows = [(f"{f:g}", None, None, "refused: " + _short(msg)) if res is None else
                 (f"{f:g}", res.total_mass_kg, res.masses_kg["z4"],
                  ", ".join(f"{a} {res.selections[a].best.ratio:.0f}" for a in order))
                 for f, res, msg in study.inertia_caps]
    return {"cap_rows": cap_rows, "cap_points": cap_points, "inertia_rows": inertia_rows, "icap_rows": icap_rows,
            "at200": next((r for c, r, _ in study.ratio_caps if c == 200 and r is not None), None),
            "feasible_caps": [c for c, r, _ in study.ratio_caps if r is not None and c is not None],
            "refused_caps": [c for c, r, _ in study.ratio_caps if r is None and c is not None], "limb": limb,
            "worst_all": max(order, key=lambda a: allr.selections[a].best.reflected_inertia_kg_m2 / limb[a][0]),
            "ione": next((r for f, r, _ in study.inertia_caps if f == 1.0), None)}


def markdown(study: SizingStudy, design_name: str) -> str:
    """The sizing section (templates/sizing.md.j2) from the study's numbers."""
    from ...report_blocks import md_table
    from ...templating import render

    order = _order(study)
    return render(__package__, "sizing.md.j2", study=study, ALL=ALL, order=order, paper=PAPER_CHOICE,
                  paper_total=sum(PAPER_CHOICE[a][1] for a in order), design_name=design_name,
                  case_table=case_table(study), md_table=md_table, jn2=_jn2, **_kit_values(study, order),
                  **_cap_values(study, order))


def mass_figure(study: SizingStudy):
    """sizing.png: drive mass per joint, the paper's kits against ours (each variant alone, all three)."""
    import matplotlib.pyplot as plt

    order, allr = _order(study), study.ours[ALL]
    fig, ax = plt.subplots(figsize=(10, 4.2))
    x = np.arange(len(order))
    series = [("paper (Sect. 2.7)", [PAPER_CHOICE[a][1] for a in order])]
    series += [(f"ours, {n} alone", [study.ours[n].masses_kg[a] for a in order]) for n in study.motions]
    series += [(f"ours, {ALL}", [allr.masses_kg[a] for a in order])]
    width = 0.8 / len(series)
    for i, (label, vals) in enumerate(series):
        ax.bar(x - 0.4 + width * (i + 0.5), vals, width, label=label)
    ax.set_yscale("log"), ax.set_xticks(x, order), ax.set_ylabel("drive mass (kg)")
    ax.set_title("drive mass per joint: the paper's kits vs our selection (packaged catalog, every check made)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def ratio_cap_figure(study: SizingStudy):
    """sizing_ratio_cap.png: total and z4 mass against the ratio cap; J·N² over the limb's inertia per joint."""
    import matplotlib.pyplot as plt

    order, limb = _order(study), study.limb_inertia_kg_m2
    v = _cap_values(study, order)
    cap_points, refused_caps, paper_total = v["cap_points"], v["refused_caps"], sum(PAPER_CHOICE[a][1] for a in order)
    fig2, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.2))
    caps_x = [c if c is not None else 3000 for c, _ in cap_points]
    ax1.plot(caps_x, [r.total_mass_kg for _, r in cap_points], "o-", label="total, 7 drives")
    ax1.plot(caps_x, [r.masses_kg["z4"] for _, r in cap_points], "s-", label="z4 (shoulder flexion)")
    ax1.axhline(paper_total, color="k", ls="--", lw=1, label=f"paper's seven kits {paper_total:.2f} kg")
    ax1.axhline(PAPER_CHOICE["z4"][1], color="grey", ls=":", lw=1, label="paper's shoulder kit 2.14 kg")
    if refused_caps:
        ax1.axvspan(min(RATIO_CAPS[:-1]) * 0.9, max(refused_caps), color="r", alpha=0.1,
                    label=f"no drive fits (cap ≤ {max(refused_caps)})")
    ax1.set_xscale("log"), ax1.set_xlabel("gear ratio cap (rightmost: none)"), ax1.set_ylabel("drive mass (kg)")
    ax1.set_title("drive mass vs the cap on the gear ratio"), ax1.legend(fontsize=8)
    for a in order:
        ax2.plot(caps_x, [r.selections[a].best.reflected_inertia_kg_m2 / limb[a][0] for _, r in cap_points], "o-",
                 label=a)
    ax2.axhline(1.0, color="k", ls="--", lw=1)
    ax2.set_xscale("log"), ax2.set_yscale("log"), ax2.set_xlabel("gear ratio cap (rightmost: none)")
    ax2.set_ylabel("J·N² / limb inertia about the joint")
    ax2.set_title("reflected inertia of the chosen drives (backdrivability)"), ax2.legend(fontsize=8, ncol=2)
    fig2.tight_layout()
    return fig2


def _kit_check_json(k: KitCheck) -> dict:
    return {"kit": k.kit, "axes": list(k.axes), "motor_part": k.motor_part, "gearhead_part": k.gearhead_part,
            "paper_mass_kg": k.paper_mass_kg, "paper_max_torque_Nm": k.paper_max_torque_Nm,
            "in_mgdb": list(k.found), "missing": list(k.missing), "substitutes": list(k.substitutes),
            "reference": k.reference,
            "checks": [{"axis": axis, "drive": c.drive_id, "mass_kg": c.mass_kg, "ratio": c.ratio,
                        "peak_required_Nm": c.peak_required_Nm, "peak_available_Nm": c.peak_available_Nm,
                        "rms_required_Nm": c.rms_required_Nm, "continuous_available_Nm": c.continuous_available_Nm,
                        "speed_required_rad_s": c.speed_required_rad_s,
                        "speed_available_rad_s": c.speed_available_rad_s,
                        "winding_temperature_C": c.winding_temperature_C,
                        "reflected_inertia_kg_m2": c.reflected_inertia_kg_m2, "margins": dict(c.margins),
                        "binding": c.binding, "feasible": c.feasible} for axis, c in k.checks]}


def results(study: SizingStudy) -> dict:
    """The sizing section's part of results.json."""
    from ...actuators.sizing import sizing_json

    order = _order(study)
    v = _kit_values(study, order)
    return {
        "motions": list(study.motions), "samples": study.samples, "catalog_drives": study.catalog_drives,
        "catalog_excluded": study.excluded,
        "ours": {case: sizing_json(r) for case, r in study.ours.items()},
        "ours_global": sizing_json(study.ours_global), "global_equals_sequential": v["same_global"],
        "allow_unverified": sizing_json(study.allow_unverified), "allow_unverified_changes": v["changed"],
        "paper_kits_printed_figures": sizing_json(study.paper_kits),
        "peak_required_with_table4_masses_Nm": study.table4_peak_Nm,
        "paper_total_kg": sum(PAPER_CHOICE[a][1] for a in order),
        "paper_kits_datasheet_check": [_kit_check_json(k) for k in study.kit_checks],
        "ratio_caps": [{"max_ratio": c, "total_mass_kg": None if r is None else r.total_mass_kg,
                        "masses_kg": None if r is None else dict(r.masses_kg),
                        "ratios": None if r is None else {a: r.selections[a].best.ratio for a in order},
                        "reflected_inertia_kg_m2": None if r is None else
                        {a: r.selections[a].best.reflected_inertia_kg_m2 for a in order},
                        "refused": m or None} for c, r, m in study.ratio_caps],
        "limb_inertia_kg_m2": {a: list(v) for a, v in study.limb_inertia_kg_m2.items()},
        "reflected_inertia_caps": [{"factor_of_limb_inertia": f, "total_mass_kg": None if r is None else r.total_mass_kg,
                                    "masses_kg": None if r is None else dict(r.masses_kg), "refused": m or None}
                                   for f, r, m in study.inertia_caps],
    }


def write(study: SizingStudy, design_name: str = DESIGN_NAME):
    """(markdown, results dict, figures) of the sizing section."""
    md, res = markdown(study, design_name), results(study)
    figs = {"sizing": mass_figure(study), "sizing_ratio_cap": ratio_cap_figure(study)}
    if study.issue20 is not None:
        order = _order(study)
        md2, res2, figs2 = write_requirements(study.issue20, sum(PAPER_CHOICE[a][1] for a in order), order,
                                              design_name)
        md += "\n" + md2
        res["requirements"] = res2
        figs.update(figs2)
    return md, res, figs


def _requirement_values(part: dict, order) -> dict:
    """Issue 20's numbers for requirements.md.j2: per joint with and without the default requirements, hold_range,
    the transparency grid and its Pareto front, the session sizing."""
    from ...actuators.sizing import sizing_json

    default, plain = part["default"], part["plain"]
    dj, joint_of = sizing_json(default)["joints"], {s.label: s.joint for s in default.sites}
    rows = [(a, p.drive_id, p.mass_kg, p.speed_available_rad_s, c.drive_id, c.mass_kg,
             dj[joint_of[a]]["no_load_speed_out_rad_s"], c.hold_torque_Nm, c.binding,
             _g(c.reflected_inertia_kg_m2 / default.limb_inertia[a]), _g(c.backdrive_torque_Nm))
            for a in order for c, p in [(default.selections[a].best, plain.selections[a].best)]]
    held, held_msg = part.get("hold_range", (None, "not computed"))
    pts, grid_rows = [], []
    for bd, ir, res, msg in part["grid"]:
        label_bd, label_ir = ("none" if x is None else f"{x:g}" for x in (bd, ir))
        if res is None:
            grid_rows.append((label_bd, label_ir, None, None, None, "refused: " + msg))
            continue
        wb, wr = transparency_of(res)
        pts.append((res.total_mass_kg, wb, wr, label_bd, label_ir))
        grid_rows.append((label_bd, label_ir, res.total_mass_kg, _g(wb), _g(wr), ""))
    dwb, dwr = transparency_of(default)
    out = {"default": default, "plain": plain, "rows": rows, "held": held, "held_msg": held_msg, "pts": pts,
           "grid_rows": grid_rows, "front": pareto_front(pts), "dwb": dwb, "dwr": dwr, "session": part["session"],
           "transient": part.get("transient"),
           "slowest": min(plain.selections[a].best.speed_available_rad_s for a in order)}
    if part["session"] is not None:
        sres = part["session"][1]
        out["session_rows"] = [(a, default.selections[a].best.rms_required_Nm, sres.selections[a].best.rms_required_Nm,
                                default.selections[a].best.peak_required_Nm, sres.selections[a].best.peak_required_Nm,
                                sres.selections[a].best.drive_id, sres.selections[a].best.mass_kg) for a in order]
        out["rms_up"] = [r[0] for r in out["session_rows"] if r[2] > r[1]]
    return out


def transparency_figure(v: dict, paper_total: float):
    """sizing_transparency.png: total drive mass against the worst back-drive torque, the ratio as colour."""
    import matplotlib.pyplot as plt

    pts, front, default, dwb = v["pts"], v["front"], v["default"], v["dwb"]
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    finite = [p for p in pts if np.isfinite(p[1])]
    sc = ax.scatter([p[1] for p in finite], [p[0] for p in finite], c=[np.log10(p[2]) for p in finite], cmap="viridis",
                    s=28, label="lightest set under a pair of bounds")
    fr = [p for p in front if np.isfinite(p[1])]
    ax.scatter([p[1] for p in fr], [p[0] for p in fr], s=110, facecolors="none", edgecolors="r",
               label="Pareto front (mass, back-drive, J·N² ratio)")
    for p in fr:
        ax.annotate(f"ratio {p[2]:.3g}", (p[1], p[0]), textcoords="offset points", xytext=(6, 4), fontsize=7)
    if np.isfinite(dwb):
        ax.plot([dwb], [default.total_mass_kg], "k*", ms=14, label=f"chosen: default requirements, {default.total_mass_kg:.2f} kg")
    ax.axhline(paper_total, color="grey", ls=":", label=f"seed's kits {paper_total:.2f} kg (transparency not given)")
    ax.set_xscale("log"), ax.set_xlabel("worst back-drive torque at the output, N·m (τ_f·N/(2 − 1/η))")
    ax.set_ylabel("total drive mass, kg"), ax.set_yscale("log")
    fig.colorbar(sc, ax=ax, label="log10 worst J·N² / least limb inertia")
    ax.set_title("mass against transparency (every set meets 3 rad/s at every joint)", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def thermal_figure(tr: dict, ses):
    """sizing_session_thermal.png: the seed's wrist motor's winding temperature over the repeated session."""
    import matplotlib.pyplot as plt

    fig_t, axt = plt.subplots(figsize=(8, 3.4))
    ht, hw = tr["history"]
    axt.plot(ht / 60.0, hw, lw=0.8)
    axt.axhline(tr["max_winding_C"], color="r", ls="--", lw=1, label=f"max winding {tr['max_winding_C']:g} °C")
    axt.set_xlabel("time, min"), axt.set_ylabel("winding temperature, °C")
    axt.set_title(f"{tr['drive']} at {tr['axis']}: {ses.name} repeated ({tr['periods']} periods, two-node model)",
                  fontsize=9)
    axt.legend(fontsize=8)
    fig_t.tight_layout()
    return fig_t


def write_requirements(part: dict, paper_total: float, order, design_name: str = DESIGN_NAME):
    """(markdown, results, figures) of issue 20's part: default requirements, the transparency front, the session."""
    from ...actuators.sizing import sizing_json
    from ...report_blocks import md_table
    from ...templating import render

    v = _requirement_values(part, order)
    md = render(__package__, "requirements.md.j2", md_table=md_table, g=_g, paper_total=paper_total,
                design_name=design_name, **v)
    held, tr, front = v["held"], v["transient"], v["front"]
    results = {"default_requirements": sizing_json(v["default"]), "without_requirements_kg": v["plain"].total_mass_kg,
               "with_hold_range_kg": None if held is None else held.total_mass_kg,
               "transparency_grid": [{"max_backdrive_torque_Nm": bd, "max_reflected_inertia_ratio": ir,
                                      "total_mass_kg": None if r is None else r.total_mass_kg,
                                      "worst": None if r is None else list(transparency_of(r)), "refused": m or None}
                                     for bd, ir, r, m in part["grid"]],
               "pareto_front": [{"total_mass_kg": p[0], "worst_backdrive_Nm": p[1], "worst_inertia_ratio": p[2]}
                                for p in front],
               "session": None if v["session"] is None else sizing_json(v["session"][1])}
    figs = {"sizing_transparency": transparency_figure(v, paper_total)}
    if tr is not None:
        results["session_winding_transient"] = {k: x for k, x in tr.items() if k not in ("history", "trace_C")}
        if v["session"] is not None:
            figs["sizing_session_thermal"] = thermal_figure(tr, v["session"][0])
    return md, results, figs
