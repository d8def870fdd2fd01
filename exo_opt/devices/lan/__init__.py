"""lan: the parallel actuated shoulder exoskeleton of Hsieh, Chen, Chien and Lan (slider-crank + spherical)."""

from pathlib import Path

from ...device import Device

DEVICE = Device(
    name="lan",
    description="2-DOF parallel shoulder exoskeleton: slider-crank + 4R/5R spherical linkages, adaptive mechanism",
    seed="H.-C. Hsieh, D.-F. Chen, L. Chien, C.-C. Lan, \"Design of a parallel actuated exoskeleton for adaptive "
         "and safe robotic shoulder rehabilitation\", IEEE/ASME Transactions on Mechatronics, 2017",
    seed_file="004_0ab840ec528ecf37.txt",
    folder=Path(__file__).resolve().parent,
    studies={"lan": "exo_opt.devices.lan.study:run"},
    linkage={
        "lan": ("exo_opt.devices.lan.cmd_linkage", "2-DOF parallel shoulder (slider-crank + spherical), seed 004"),
        "lan-adaptive": ("exo_opt.devices.lan.cmd_adaptive", "adaptive mechanism of the lan shoulder, seed 004"),
    },
    commands={"lan-dynamics": ("exo_opt.devices.lan.cmd_dynamics",
                               "reflected masses of an arm on the lan shoulder over the ROM, seed 004 eqs. (29)-(30)")},
    synth={"lan": ("exo_opt.devices.lan.cmd_synth",
                   "slider-crank + spherical dimensions of the lan shoulder, seed 004")},
    tasks={"lan": "exo_opt.devices.lan.tasks:LAN", "synth": "exo_opt.devices.lan.tasks:SYNTH"},
    linkage_solvers={"lan": "exo_opt.devices.lan.cmd_linkage:linkage",
                     "lan-adaptive": "exo_opt.devices.lan.cmd_adaptive:linkage"},
    api={"synth lan": "exo_opt.devices.lan.cmd_synth:synth", "lan-dynamics": "exo_opt.devices.lan.cmd_dynamics:evaluate"},
)
