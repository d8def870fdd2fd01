"""The tables the design report (`exo-opt report`) and the built-in studies' reports share, and their one renderer.

A table is (header, rows, formats): rows of raw values (numbers stay numbers) and, per column, how a number is
printed (None: the design report's 4 significant digits, an int: that many decimals as exo_opt.report_writer.fmt, a
string: a format spec such as ".3g"). `md_table` renders it as Markdown; exo_opt.design_report renders the same
tuples as HTML with `cell`. The shared tables: the selected drives of a `size --json` object (product names,
every number of the binding check, the margin), peak torques per joint, the springs chosen with the drives and
what each drive must hold if its spring breaks, and the assumptions list.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def fmt(value: Any, digits: int = 3) -> str:
    """A table cell: floats with `digits` significant decimals, None as a dash."""
    if value is None:
        return "—"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(float(value)):
            return "—"
        return f"{float(value):.{digits}f}"
    return str(value)


def cell(value: Any, spec: int | str | None = None) -> str:
    """One table cell: None and non-finite as a dash, booleans yes/no, floats by `spec` (see the module)."""
    if isinstance(spec, int):
        return fmt(value, spec)
    if isinstance(value, float) and spec is not None:
        return "—" if not math.isfinite(value) else format(value, spec)
    if isinstance(value, float):
        return "—" if not math.isfinite(value) else (f"{value:.4g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.3e}")
    return fmt(value)


def md_table(header: Sequence[Any], rows: Sequence[Sequence[Any]], formats: int | str | Sequence | None = None) -> str:
    """A Markdown table; `formats` one spec for every column or one per column (module docstring)."""
    specs = list(formats) if isinstance(formats, (list, tuple)) else [formats] * len(header)

    def text(x, spec=None):
        return cell(x, spec).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(text(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return "\n".join(lines + ["| " + " | ".join(text(c, s) for c, s in zip(row, specs)) + " |" for row in rows])


def bullets(items: Sequence[str], numbered: bool = False) -> str:
    """A Markdown list (the assumptions of every report)."""
    return "\n".join(f"{i}. {x}" if numbered else f"- {x}" for i, x in enumerate(items, start=1))


# ---------------------------------------------------------------- selected drives (size --json joints)

DRIVE_HEADER = ("axis", "drive", "product", "kg", "ratio", "peak req.", "peak avail.", "RMS req.", "cont. avail.",
                "speed req.", "speed avail.", "J·N²", "binding", "margin")
DRIVE_FORMATS = (None, None, None, 3, None, 3, 3, 3, 3, 3, 3, None, None, 3)


def reflected_inertia_text(joint: Mapping, scale: float = 1.0) -> str:
    """J·N² of a chosen drive (over `scale`) to 3 digits; '≥' where the gearhead's inertia is unknown (rotor only)."""
    low = any(str(n).startswith("gearhead inertia unknown") for n in joint.get("notes", ()))
    x = joint.get("reflected_inertia_kg_m2")
    return ("≥" if low else "") + ("—" if x is None or not math.isfinite(x / scale) else f"{x / scale:.3g}")


def drive_rows(joints: Mapping[str, Mapping]) -> list[list[Any]]:
    """One row per joint of a `size --json` object's `joints` (DRIVE_HEADER): ids, product names, the numbers."""
    rows = []
    for j in joints.values():
        ratio = j.get("ratio")
        rows.append([j["axis"], f"{j['motor']} + {j['gearhead']}", f"{j['motor_name']} + {j['gearhead_name']}",
                     j["mass_kg"], "—" if ratio is None else f"{ratio:.4g}", j["peak_required_Nm"],
                     j["peak_available_Nm"], j["rms_required_Nm"], j["continuous_available_Nm"],
                     j["speed_required_rad_s"], j["speed_available_rad_s"], reflected_inertia_text(j), j["binding"],
                     j["margin"]])
    return rows


def drive_table(joints: Mapping[str, Mapping]) -> tuple:
    """(header, rows, formats) of the selected drives (N·m, rad/s, kg·m²; margin 1 − required/available)."""
    return list(DRIVE_HEADER), drive_rows(joints), list(DRIVE_FORMATS)


# ---------------------------------------------------------------- peak torques per joint

TORQUE_COLUMNS = {"peak_abs_tau": ("peak |τ|", "N·m"), "rms_tau": ("RMS τ", "N·m"),
                  "peak_abs_power": ("peak |power|", "W"), "peak_abs_velocity": ("peak |q̇|", "rad/s")}


def torque_label(key: str, case: str = "") -> str:
    """'peak_abs_tau' -> 'peak |τ| (N·m)'; with a case ('arm'): 'peak |τ| arm (N·m)'."""
    name, unit = TORQUE_COLUMNS[key]
    return f"{name}{' ' + case if case else ''} ({unit})"


def torque_table(motions: Mapping[str, Mapping[str, Mapping[str, float]]], formats=None,
                 motion_column: bool = True) -> tuple:
    """(header, rows, formats): per motion and joint the columns {label: {joint: value}} of `motions[m]`."""
    first = next(iter(motions.values()))
    labels = list(first)
    rows = [[*([m] if motion_column else []), j, *(cols[c][j] for c in labels)]
            for m, cols in motions.items() for j in cols[labels[0]]]
    return [*(["motion"] if motion_column else []), "joint", *labels], rows, formats


# ---------------------------------------------------------------- springs chosen with the drives

SPRING_HEADER = ("joint", "kind", "spring", "rate", "unit", "spring kg", "max extension (mm; deg if torsion)",
                 "max force (N; N·m if torsion)", "if it breaks: hold N·m", "drive peak N·m", "held")
SPRING_FORMATS = (None, None, None, ".4g", None, ".3g", ".4g", ".3g", ".3g", ".3g", None)


def spring_rows(cosized: Mapping) -> list[list[Any]]:
    """One row per spring of a `size --springs auto --json` `springs` object: rate, mass, the largest extension and
    force along the motions, and what its drive must hold if it breaks; then any spring of `failure_holding` not
    among them (a continuous spring the catalog stage dropped) with its holding figures only."""
    fails = list(cosized["failure_holding"])
    rows, used = [], set()
    for s in cosized["springs"]:
        zfl = s["kind"] != "torsion"
        along = s.get("along_motions") or {}
        defl = along.get("max_deflection")
        k = next((i for i, f in enumerate(fails) if f["spring"] == s["name"]),
                 next((i for i, f in enumerate(fails) if f["axis"] == s["axis"]), None))
        used.add(k)
        f = fails[k] if k is not None else {}
        rows.append([s["axis"], s["kind"], s["part"], s["stiffness"] / (1e3 if zfl else 1.0),
                     "N/mm" if zfl else "N·m/rad", s["mass_kg"],
                     None if defl is None else defl * (1e3 if zfl else 180 / math.pi), along.get("max_load"),
                     f.get("required_Nm"), f.get("peak_available_Nm"), f.get("held")])
    rows += [[f["axis"], "—", f["spring"], None, "", None, None, None, f["required_Nm"], f["peak_available_Nm"],
              f["held"]] for i, f in enumerate(fails) if i not in used]
    return rows


def spring_table(cosized: Mapping) -> tuple:
    """(header, rows, formats) of the springs chosen with the drives."""
    return list(SPRING_HEADER), spring_rows(cosized), list(SPRING_FORMATS)
