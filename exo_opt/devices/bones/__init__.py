"""bones: the BONES pneumatic arm exoskeleton of Klein (2009): Diamond Structure shoulder + elbow cylinder."""

from pathlib import Path

from ...device import Device, GeneratedFile

_HERE = Path(__file__).resolve().parent
SEED = ("J. Klein, \"Performance enhancing mechanisms for human manipulation\", PhD dissertation, "
        "University of California, Irvine, 2009")

DEVICE = Device(
    name="bones",
    description="BONES pneumatic arm exoskeleton: Diamond Structure parallel shoulder + elbow cylinder",
    seed=SEED,
    seed_file="003_8ea54077b29026e5.txt",
    folder=_HERE,
    designs={"bones": "bones.toml"},
    generated=(GeneratedFile(_HERE / "bones.sdf", "exo_opt.devices.bones.model:sdf_text"),
               GeneratedFile(_HERE / "bones.toml", "exo_opt.devices.bones.model:design_text")),
    studies={"bones": "exo_opt.devices.bones.study:run"},
    linkage={"bones": ("exo_opt.devices.bones.cmd_linkage", "BONES Diamond Structure + elbow cylinder, seed 003")},
    linkage_solvers={"bones": "exo_opt.devices.bones.cmd_linkage:linkage"},
    synth={"bones": ("exo_opt.devices.bones.cmd_synth",
                     "BONES Diamond Structure parameters (lift ratio, polytope roundness), seed 003")},
    api={"synth bones": "exo_opt.devices.bones.cmd_synth:synth"},
)
