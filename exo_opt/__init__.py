"""exo_opt: design upper-limb exoskeletons from seed papers to sized actuators.

Data flow (see README): subject + device parameters -> Drake plant -> timed motion ->
inverse dynamics -> linkage transmission -> motor/gearhead/spring sizing -> report.
SI units inside; mm and degrees only at the boundary, with the unit in the name.

From Python (each documented in exo_opt/api.py; imported on first use, so `import exo_opt` is fast):
`load_design`, `load_model`, `time_motion`, `torques`, `size`, `size_with_springs`, `sizing_json`,
`design_springs` (the ntu4 springs; `exo_opt.springs` is the spring engine package), `solve_linkage`, `report` (a
design-review folder), `design_check`, `run_sweep` (every form of `exo-opt sweep`), `sweep_tasks`, `catalog_list|show|drives|import_mgdb`,
`synthesize`, `lan_dynamics`, `models`, `animate`, `run_studies`; `to_json` (exo_opt.serialize: a result object as the
command's --json object), `Timing` (exo_opt.motion.timing) and `ExoOptError` (exo_opt.errors).
"""

__version__ = "0.1.0"

_API = {
    "load_design": "exo_opt.api", "load_model": "exo_opt.api", "time_motion": "exo_opt.api", "torques": "exo_opt.api",
    "size": "exo_opt.api", "sizing_json": "exo_opt.api", "design_springs": "exo_opt.api", "solve_linkage": "exo_opt.api",
    "report": "exo_opt.api",
    "size_with_springs": "exo_opt.api", "design_check": "exo_opt.api", "sweep_tasks": "exo_opt.api",
    "catalog_list": "exo_opt.api", "catalog_show": "exo_opt.api", "catalog_drives": "exo_opt.api",
    "catalog_import_mgdb": "exo_opt.api", "synthesize": "exo_opt.api", "lan_dynamics": "exo_opt.api",
    "run_sweep": "exo_opt.api", "models": "exo_opt.api", "animate": "exo_opt.api",
    "run_studies": "exo_opt.api",
    "to_json": "exo_opt.serialize",
    "Timing": "exo_opt.motion.timing", "ExoOptError": "exo_opt.errors",
}
__all__ = ["__version__", *_API]


def __getattr__(name: str):
    """The entry points of `_API`, imported when first asked for (PEP 562)."""
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'exo_opt' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))
