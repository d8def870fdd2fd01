"""What a device package tells the rest of the toolkit: plain data, no behaviour.

Each seed device is one package under exo_opt/devices/<name>/ whose `__init__.py` defines
`DEVICE = Device(...)`: its built-in design files, the files its code generates (SDF models,
design files; `exo-opt models --check` proves the checked-in copies equal the generators), its
studies, its command-line verbs and its sweep tasks. Engines never import a device; the registry
(exo_opt.devices) and the CLI read these descriptors. Callables are named as "module:function"
strings so that reading a descriptor imports nothing heavy.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping


def resolve(ref: str):
    """The object named by "package.module:attribute"."""
    module, _, attr = ref.partition(":")
    obj = importlib.import_module(module)
    return getattr(obj, attr) if attr else obj


@dataclass(frozen=True)
class GeneratedFile:
    """A checked-in file produced by `generator(**kwargs)` (text), e.g. an SDF model or a design file."""

    path: Path
    generator: str  # "module:function"
    kwargs: tuple[tuple[str, object], ...] = ()

    @property
    def filename(self) -> str:
        return self.path.name

    def generate(self) -> str:
        return resolve(self.generator)(**dict(self.kwargs))


@dataclass(frozen=True)
class Device:
    """One device package: its seed, designs, generated files, studies and CLI verbs."""

    name: str
    description: str
    seed: str  # the seed paper by reference (authors, title, year, publisher)
    seed_file: str  # the seed's file name in the sources, for code citations
    folder: Path  # the package folder
    designs: Mapping[str, str] = field(default_factory=dict)  # built-in name -> design file in `folder`
    generated: tuple[GeneratedFile, ...] = ()
    studies: Mapping[str, str] = field(default_factory=dict)  # study name -> "module:function(report_dir)"
    # a study's former name -> its name now (`exo-opt study OLD` still runs it, saying the new name on stderr)
    study_aliases: Mapping[str, str] = field(default_factory=dict)
    commands: Mapping[str, tuple[str, str]] = field(default_factory=dict)  # verb -> (module, help)
    linkage: Mapping[str, tuple[str, str]] = field(default_factory=dict)  # `exo-opt linkage NAME`
    synth: Mapping[str, tuple[str, str]] = field(default_factory=dict)  # `exo-opt synth NAME`
    # sweep tasks (`exo-opt sweep CONFIG.toml`, [sweep] task = NAME) -> "module:attribute" naming an
    # exo_opt.sweeps.Task, so the sweep engine runs a device's task without importing the device
    tasks: Mapping[str, str] = field(default_factory=dict)
    # linkage name (as in `linkage`) -> "module:function(**keywords) -> result dict": the engine entry that
    # `exo-opt linkage NAME` and exo_opt.solve_linkage(NAME, ...) both call
    linkage_solvers: Mapping[str, str] = field(default_factory=dict)
    # command ("springs", "synth lan", "lan-dynamics") -> "module:function(**the command's options) -> result": the
    # engine entry the command and its Python-API function (exo_opt.design_springs, synthesize, lan_dynamics) call
    api: Mapping[str, str] = field(default_factory=dict)

    def design_path(self, name: str) -> Path:
        return self.folder / self.designs[name]
