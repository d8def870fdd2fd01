"""A timed motion's samples as CSV (`exo-opt torques ... --csv FILE`): one row per sample, units in the header.
The first and last rows carry the one-sided acceleration (the limit from inside the motion: toppra's
first / last interval value, not 0), as the JSON's "conventions" says.

Columns: t_s, then per joint (in the plant's joint order) q, v, a and the joint effort, each named
`<quantity>_<joint>_<unit>`: rad, rad_s, rad_s2, Nm for revolute joints; m, m_s, m_s2, N for
prismatic ones. SI throughout (the JSON output's units); 17 significant digits, so a value read
back is the value computed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

UNITS = {"revolute": ("rad", "rad_s", "rad_s2", "Nm"), "prismatic": ("m", "m_s", "m_s2", "N")}


def csv_header(joints: Sequence[str], kinds: Sequence[str]) -> list[str]:
    """Column names with units (see the module docstring)."""
    names = ["t_s"]
    for joint, kind in zip(joints, kinds):
        q, v, a, effort = UNITS[kind]
        names += [f"q_{joint}_{q}", f"v_{joint}_{v}", f"a_{joint}_{a}", f"tau_{joint}_{effort}"]
    return names


def trajectory_csv(ts, kinds: Sequence[str]) -> str:
    """CSV text of a TorqueSeries (exo_opt.dynamics): t, and q, v, a, tau per joint."""
    n = len(ts.joints)
    columns = [ts.t[:, None]] + [np.column_stack([ts.q[:, j], ts.v[:, j], ts.a[:, j], ts.tau[:, j]]) for j in range(n)]
    table = np.hstack(columns)
    lines = [",".join(csv_header(ts.joints, kinds))]
    lines += [",".join(f"{x:.17g}" for x in row) for row in table]
    return "\n".join(lines) + "\n"


def write_trajectory_csv(ts, kinds: Sequence[str], path) -> Path:
    """Write `trajectory_csv` to path atomically (check the path first with files.check_output_path)."""
    from .files import write_text_atomic

    return write_text_atomic(Path(path), trajectory_csv(ts, kinds))
