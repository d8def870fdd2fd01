"""glowinski9: the 9-DOF arm exoskeleton of Głowiński et al. (2014) — model, motions, study, sizing."""

from pathlib import Path

from ...device import Device, GeneratedFile

_HERE = Path(__file__).resolve().parent
_MODEL = "exo_opt.devices.glowinski9.model"

DEVICE = Device(
    name="glowinski9",
    description="9-DOF arm exoskeleton (DH chain, seated: base and spine welded, 7 moving joints), Maxon drive sizing",
    seed="S. Głowiński, T. Krzyżyński, S. Pecolt, I. Maciejewski, \"Design of motion trajectory of an arm "
         "exoskeleton\", Archive of Applied Mechanics, Springer, 2014",
    seed_file="001_ab6dbec3f0a6a0d3.txt",
    folder=_HERE,
    designs={"glowinski9": "glowinski9.toml"},
    generated=(
        GeneratedFile(_HERE / "glowinski9_exo.sdf", f"{_MODEL}:sdf_text", (("exo", True),)),
        GeneratedFile(_HERE / "glowinski9_arm.sdf", f"{_MODEL}:sdf_text", (("exo", False),)),
        GeneratedFile(_HERE / "glowinski9.toml", f"{_MODEL}:design_text"),
    ),
    studies={"glowinski9": "exo_opt.devices.glowinski9.study:run",
             "timing": "exo_opt.devices.glowinski9.timing_study:run"},
    study_aliases={"glowinski": "glowinski9"},  # the study's name until issue 23 (study name = device name)
)
