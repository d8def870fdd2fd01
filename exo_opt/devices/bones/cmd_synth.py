"""`exo-opt synth bones [--json]`: Sect. 4.5.2 design study of BONES (Parameters 1-3), optimum beside the paper's choice.

Stage 1 maximises the lift ratio (max pure-elevation torque / 22 N m) over Parameter 1;
stage 2 maximises the polytope's shortest/longest axis ratio over Parameters 2 and 3
(003_8ea54077b29026e5.txt, Figs. 4.17-4.18). See exo_opt/devices/bones/synthesis.py.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    from .cmd_linkage import upper_arm_type

    p.add_argument("--upper-arm-mm", type=upper_arm_type(), default=None, help="upper-arm length LH, 279-444 mm (default 288)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    from ...commands.common import declare_api

    declare_api(p, "exo_opt.devices.bones.cmd_synth:synth")


def synth(upper_arm_mm: float | None = None) -> dict:
    """Parameters 1-3 optimised beside the paper's choice for an upper-arm length (mm; default 288): the engine
    entry of `exo-opt synth bones` and exo_opt.synthesize("bones", ...) (Device.api)."""
    from .cmd_linkage import geometry_from_args
    from .synthesis import synthesis_summary

    return synthesis_summary(geometry_from_args(upper_arm_mm))


def run(args) -> int:
    from ...commands.common import api_call, print_json
    from ...report_writer import text_table

    res = api_call(args)
    if args.json:
        print_json(res)
        return 0
    p1, p23 = res["param1"], res["param23"]
    rows = [
        ["Parameter 1 (in)", p1["optimum_in"], p1["seed_choice_in"]],
        ["  lift ratio", p1["lift_ratio_at_optimum"], p1["lift_ratio_at_seed_choice"]],
        ["  lift ratio, seed's figure", None, p1["seed_lift_ratio_at_8in"]],
        ["Parameter 2 (in)", p23["optimum_in"][0], p23["seed_choice_in"][0]],
        ["Parameter 3 (in)", p23["optimum_in"][1], p23["seed_choice_in"][1]],
        ["  axis ratio", p23["axis_ratio_at_optimum"], p23["axis_ratio_at_seed_choice"]],
    ]
    pose = lambda deg: ", ".join(f"{v:g}" for v in deg)  # noqa: E731
    print(f"BONES design study (lift at theta = {pose(res['lift_pose_deg'])} deg, axis ratio at theta = "
          f"{pose(res['axis_pose_deg'])} deg; yaw, pitch, roll, elbow)")
    print(text_table(["quantity", "our optimum", "paper's choice"], rows, 3))
    print(f"initial design (P1 = P2 = P3 = 0): lift ratio {res['initial_design']['lift_ratio']:.3f}, "
          f"axis ratio {res['initial_design']['axis_ratio']:.3f}; final design: lift ratio "
          f"{res['final_design']['lift_ratio']:.3f}, axis ratio {res['final_design']['axis_ratio']:.3f}")
    return 0
