"""ntu4: the 4-DOF spring-loaded exoskeleton of Wang (2010) that emulates free-weight exercise."""

from pathlib import Path

from ...device import Device, GeneratedFile

_HERE = Path(__file__).resolve().parent

DEVICE = Device(
    name="ntu4",
    description="4-DOF spring-loaded exoskeleton emulating free-weight exercise (zero-free-length springs)",
    seed="S.-Y. Wang, \"An upper limb exoskeleton for pinpointed muscular exercises with overextension injury "
         "prevention\", Master thesis, National Taiwan University, 2010",
    seed_file="000_c8f17a81b6bcec40.txt",
    folder=_HERE,
    designs={"ntu4": "ntu4.toml"},
    generated=(GeneratedFile(_HERE / "ntu4.sdf", "exo_opt.devices.ntu4.model:sdf_text"),
               GeneratedFile(_HERE / "ntu4.toml", "exo_opt.devices.ntu4.model:design_text")),
    studies={"ntu4": "exo_opt.devices.ntu4.study:run"},
    study_aliases={"ntu": "ntu4"},  # the study's name until issue 23 (study name = device name)
    commands={"springs": ("exo_opt.devices.ntu4.cmd_springs",
                          "design the zero-free-length springs of the ntu4 exoskeleton")},
    tasks={"springs": "exo_opt.devices.ntu4.tasks:SPRINGS"},
    api={"springs": "exo_opt.devices.ntu4.cmd_springs:springs"},
)
