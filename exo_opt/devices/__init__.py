"""The device registry: one line per device package under exo_opt/devices/.

Adding a device: create exo_opt/devices/<name>/ with an `__init__.py` that defines
`DEVICE = exo_opt.device.Device(...)`, and add its name to PACKAGES below. Nothing else in the
toolkit changes: the CLI, `exo-opt models`, `exo-opt study` and the built-in design names all
read the descriptors. Engines never import this module.
"""

from __future__ import annotations

import functools
import importlib
from pathlib import Path

from ..device import Device, GeneratedFile

# `exo-opt study all` runs the studies in this order
PACKAGES: tuple[str, ...] = ("glowinski9", "ntu4", "lan", "bones", "cramer")


@functools.lru_cache(maxsize=None)
def devices() -> dict[str, Device]:
    """Every registered device, by name."""
    out = {}
    for name in PACKAGES:
        dev = importlib.import_module(f"{__name__}.{name}").DEVICE
        assert dev.name == name, f"exo_opt.devices.{name} describes {dev.name!r}"
        out[name] = dev
    return out


def builtin_designs() -> dict[str, Path]:
    """Built-in design name -> packaged design file (TOML)."""
    return {n: d.design_path(n) for d in devices().values() for n in d.designs}


LOADER = "exo_opt.devices:design_named"  # sweep workers' design loader: built-in names or design files


def design_named(text: str):
    """A design (exo_opt.design.Design) from a built-in name (see `exo-opt models`) or a design file path."""
    import difflib

    from ..design import load_design
    from ..errors import ExoOptError

    builtin = builtin_designs()
    if text in builtin:
        return load_design(builtin[text])
    if not text.strip():
        raise ExoOptError(f"model: the name is empty; give a design file (DESIGN.toml) or a built-in design: "
                          f"{', '.join(sorted(builtin))} (see `exo-opt models`)")
    path = Path(text)
    if path.is_dir():
        raise ExoOptError(f"model {text!r} is a folder; give a design file (DESIGN.toml) in it or a built-in design: "
                          f"{', '.join(sorted(builtin))}")
    if path.suffix.lower() in (".urdf", ".sdf", ".xml"):  # a model file, not a design: TOML's parser would say "invalid"
        raise ExoOptError(f"model {text!r} is a model file (URDF/SDF), not a design file; write a design file "
                          f"(DESIGN.toml) whose [model] file = \"{path.name}\" names it, with its actuators and "
                          "motions (see examples/planar_arm/planar_arm.toml)")
    if path.suffix.lower() == ".toml" or path.exists():
        return load_design(path)
    if path.suffix or len(path.parts) > 1:  # a path, not a name: say so
        near = difflib.get_close_matches(path.name, [p.name for p in path.parent.glob("*.toml")] if path.parent.is_dir()
                                         else [], n=1, cutoff=0.6)
        raise ExoOptError(f"design file {text!r} not found" + (f"; did you mean {path.parent / near[0]}?" if near else
                                                               "; give the path of a design file (DESIGN.toml)"))
    near = difflib.get_close_matches(text, list(builtin), n=1, cutoff=0.6)
    if near:
        raise ExoOptError(f"unknown model {text!r}; did you mean {near[0]}? (built-in designs: "
                          f"{', '.join(sorted(builtin))}; or give a design file DESIGN.toml)")
    raise ExoOptError(f"unknown model {text!r}: give a design file (DESIGN.toml) or a built-in design: "
                      f"{', '.join(sorted(builtin))} (see `exo-opt models`)")


def sweep_tasks() -> dict:
    """Every sweep task: the engine's (torques, timing, size) and the devices' (springs, lan, synth)."""
    from ..device import resolve
    from ..sweeps.tasks import ENGINE_TASKS

    return {**ENGINE_TASKS, **{name: resolve(ref) for name, ref in tasks().items()}}


def plan_for(config_path):
    """The checked plan of a sweep config file (what `exo-opt sweep CONFIG.toml` runs; also used by studies)."""
    from ..sweeps import make_plan, read_config

    return make_plan(read_config(config_path), sweep_tasks(), LOADER, tuple(builtin_designs()))


def generated_files() -> list[GeneratedFile]:
    return [f for d in devices().values() for f in d.generated]


def studies() -> dict[str, str]:
    """Study name -> "module:function", in registry order."""
    return {n: ref for d in devices().values() for n, ref in d.studies.items()}


def study_aliases() -> dict[str, str]:
    """A study's former name -> its name now, from every device (Device.study_aliases)."""
    return {old: new for d in devices().values() for old, new in d.study_aliases.items()}


def tasks() -> dict[str, str]:
    """Sweep task name -> "module:attribute" of an exo_opt.sweeps.Task, from every device."""
    return {n: ref for d in devices().values() for n, ref in d.tasks.items()}


def verbs(kind: str) -> dict[str, tuple[str, str]]:
    """CLI verbs the devices add: kind "commands", "linkage" or "synth"."""
    return {n: v for d in devices().values() for n, v in getattr(d, kind).items()}


def linkage_solvers() -> dict[str, str]:
    """Linkage name -> "module:function(**keywords) -> result dict", from every device."""
    return {n: ref for d in devices().values() for n, ref in d.linkage_solvers.items()}


def api_entries() -> dict[str, str]:
    """Command ("springs", "synth lan", ...) -> "module:function" of its engine entry, from every device (Device.api)."""
    return {n: ref for d in devices().values() for n, ref in d.api.items()}


def api_entry(name: str):
    """The function a device declares for the command `name` (Device.api); unknown: ExoOptError naming the known."""
    from ..device import resolve
    from ..errors import ExoOptError

    entries = api_entries()
    if name not in entries:
        raise ExoOptError(f"unknown {name!r}; known: {', '.join(entries)}")
    return resolve(entries[name])


def check_generated() -> list[str]:
    """Names of checked-in generated files that differ from (or lack) their generator's output."""
    return [f.filename for f in generated_files() if not f.path.exists() or f.path.read_text() != f.generate()]


def write_generated() -> list[Path]:
    """Regenerate every generated file of every device."""
    written = []
    for f in generated_files():
        f.path.write_text(f.generate())
        written.append(f.path)
    return written
