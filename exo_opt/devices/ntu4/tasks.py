"""Sweep task `springs` of the ntu4 device: the spring design of `exo-opt springs ntu4` at one point.

Parameters (the CLI options with their units): subject (a thesis subject male / female / small /
mid / large, or a percentile person female_p05 ... male_p95 whose arm comes from
exo_opt.anthropometry.arm_subject), tbw_kg, upper_arm_mm, forearm_mm, com_upper_mm,
com_forearm_mm (each overrides the subject's measure; a length given without its CoM keeps the
subject's CoM fraction), payload_kg, catalog (a spring CSV) and check_torques (the Drake
free-weight vs exoskeleton check of every exercise).

Results: the catalog springs K1-K3 (N/mm), every attachment length (mm) of the lateral raise,
frontal raise and curl, the Clauser segment masses, and (check_torques) the largest
|exoskeleton - free weight| joint torque over all exercises and angles. A point whose settings
leave the adjustment window, or for which no catalog spring fits, is an error row with the
design's own message.
"""

from __future__ import annotations

from ...anthropometry import measure_range
from ...sweeps.task import Param, Task
from .springs import MAX_PAYLOAD_KG

SUBJECT_NAMES = ("male", "female", "small", "mid", "large",
                 "female_p05", "female_p50", "female_p95", "male_p05", "male_p50", "male_p95")
_ADJUST = (("lateral_raise", ("l_A1C", "l_CP", "l_PB1")), ("frontal_raise", ("l_SA2", "l_EB2", "l_SA3", "l_EB3")),
           ("curl", ("l_SA2", "l_EB2", "l_SA3", "l_EB3")))


class SpringsState:
    parameters = (
        Param("subject", "str", "whose arm: a thesis subject or a percentile person", default="male",
              choices=SUBJECT_NAMES),
        *(Param(key, "float", what, lo=measure_range(key)[0], hi=measure_range(key)[1],
                lo_open=measure_range(key)[0] == 0.0) for key, what in (  # the ranges of exo-opt springs
            ("tbw_kg", "total body weight, kg"), ("upper_arm_mm", "shoulder-elbow length r_SE, mm"),
            ("forearm_mm", "elbow-palm length r_EH, mm"), ("com_upper_mm", "shoulder -> upper-arm centre of mass, mm"),
            ("com_forearm_mm", "elbow -> forearm centre of mass, mm"))),
        Param("payload_kg", "float", "dumbbell mass to emulate, kg", default=1.0, lo=0.0, hi=MAX_PAYLOAD_KG,
              lo_open=True),
        Param("catalog", "path", "spring catalog CSV (name,rate_N_per_mm; default: the thesis's SPEC springs)"),
        Param("check_torques", "bool", "check on the Drake model that the springs give the free-weight torques",
              default=True),
    )
    columns = ("K1_N_per_mm", "K2_N_per_mm", "K3_N_per_mm",
               *(f"{ex}_{k}_mm" for ex, keys in _ADJUST for k in keys), "m_u_kg", "m_f_kg", "max_torque_error_Nm")
    headline = ("lateral_raise_l_A1C_mm", "frontal_raise_l_SA2_mm", "curl_l_SA3_mm")

    def __init__(self):
        from . import model as ntu4
        from .spring_catalog import load_catalog

        self.model = ntu4.load()
        self._catalogs = {None: load_catalog()}

    def check(self, names: set[str]) -> None:
        pass

    def load_file(self, name: str, path: str) -> None:
        """The spring catalog, loaded once before the sweep runs (exo_opt.sweeps.check_files)."""
        if name != "catalog":
            raise TypeError(f"no loader for file parameter {name}")
        self.catalog(path)

    def catalog(self, path):
        from .spring_catalog import load_catalog

        if path not in self._catalogs:
            self._catalogs[path] = load_catalog(path)
        return self._catalogs[path]


def setup(model: str, loader) -> SpringsState:
    return SpringsState()


def subject_of(p: dict):
    """The point's arm: the named subject with the measures the point overrides (boundary units)."""
    from ...anthropometry import any_subject, make_subject

    base = any_subject(p["subject"]).as_mm_dict()
    ua, fa = p.get("upper_arm_mm") or base["upper_arm_mm"], p.get("forearm_mm") or base["forearm_mm"]
    cu = p.get("com_upper_mm") or base["com_upper_mm"] * ua / base["upper_arm_mm"]
    cf = p.get("com_forearm_mm") or base["com_forearm_mm"] * fa / base["forearm_mm"]
    overridden = any(p.get(k) is not None for k in ("tbw_kg", "upper_arm_mm", "forearm_mm", "com_upper_mm",
                                                      "com_forearm_mm"))
    return make_subject(f"{p['subject']}*" if overridden else p["subject"], p.get("tbw_kg") or base["tbw_kg"],
                        ua, fa, cu, cf)


def run(state: SpringsState, p: dict) -> dict:
    """Springs, attachment lengths and (optionally) the torque check for one subject and payload."""
    from . import model as ntu4
    from .spring_catalog import design_for

    subj = subject_of(p)
    d, _ = design_for(subj, p["payload_kg"], state.catalog(p.get("catalog")))
    out = {f"{k}_N_per_mm": v for k, v in d.rates.as_N_per_mm().items()}
    adj = d.adjustments_mm()
    for ex, keys in _ADJUST:
        for k in keys:
            out[f"{ex}_{k}_mm"] = adj[ex][k]
    out["m_u_kg"], out["m_f_kg"] = subj.m_u, subj.m_f
    if p["check_torques"]:
        out["max_torque_error_Nm"] = max(c["max_abs_diff_Nm"] for c in ntu4.torque_check(state.model, d).values())
    return out


SPRINGS = Task("springs", "ntu4 zero-free-length springs and attachment lengths for a subject and payload",
               "exo_opt.devices.ntu4.tasks:setup", "exo_opt.devices.ntu4.tasks:run", models=("ntu4",))
