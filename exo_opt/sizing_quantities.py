"""The quantities a design's sizing tables and `exo-opt size` declare, once (issue 23 item 1): the drive options
(exo_opt.actuators.drive.DriveAssumptions and DriveConstraints fields, a design's [drive] table) and each joint's
requirements (exo_opt.design.Requirements, a design's [requirements] table).

They sit below both the design file reader (exo_opt.design, which checks the tables where they enter) and the
drive model (exo_opt.actuators), so neither imports the other's layer for them; each is an
exo_opt.quantities.Quantity (name, unit, range, default, help): the CLI options, the API keywords, the sweep
parameters and the design-file checks are generated from these declarations.
"""

from __future__ import annotations

from .quantities import Quantity

MAX_PLAUSIBLE_WINDING_C = 300.0
# The ambient of the thermal check: -40 to 85 °C, the industrial range drive electronics are rated for (the one
# range of the CLI, the API, sweeps and select.evaluate). A maximum winding temperature must lie above the ambient,
# so its lower bound is the ambient's lower bound, open (checked against the ambient itself where both are known).
AMBIENT = Quantity("ambient_C", help="ambient temperature for the thermal check, °C", default=25.0, lo=-40.0,
                   hi=85.0, unit="°C", flag="--ambient")
AMBIENT_RANGE_C = (AMBIENT.lo, AMBIENT.hi)
ASSUMPTIONS = (  # DriveAssumptions' fields, declared once (CLI options, API keywords, sweep parameters)
    Quantity("max_winding_C", help="max winding temperature, °C (default: the catalog's, else BLDC 125, DC 100)",
             lo=AMBIENT.lo, lo_open=True, hi=MAX_PLAUSIBLE_WINDING_C, unit="°C", per_joint=True),
    Quantity("peak_current_A", help="drive electronics' peak current, A (default: 2 × the motor's continuous current)",
             lo=0.0, lo_open=True, hi=1e4, unit="A", per_joint=True),
    Quantity("peak_current_multiple", help="peak current as a multiple of the continuous current (default 2)",
             lo=1.0, hi=20.0, per_joint=True),
    Quantity("supply_V", help="supply voltage, V (default: each motor's nominal voltage)", lo=0.0, lo_open=True,
             hi=1e4, unit="V", per_joint=True),
)
CONSTRAINTS = (  # DriveConstraints' designer filters
    Quantity("max_ratio", help="largest gear ratio allowed", lo=1.0, hi=1e6, per_joint=True),
    Quantity("max_reflected_inertia_kg_m2", help="largest reflected inertia J·N² at the output, kg·m² "
             "(backdrivability)", lo=0.0, lo_open=True, hi=1e3, unit="kg·m²", per_joint=True),
    Quantity("max_diameter_mm", help="largest drive diameter, mm (only drives whose catalog rows give it can pass)",
             lo=0.0, lo_open=True, hi=1e5, unit="mm", per_joint=True),
)

QUANTITIES = (  # one joint's requirements ([requirements] keys, `size` options, API keywords), declared once
    Quantity("min_speed_rad_s", help="output speed, rad/s, the drive must reach while giving the joint's worst "
             "holding torque over its range (on its speed–torque line; default the design's [requirements], "
             "glowinski9: 3; 0: none)", lo=0.0, hi=100.0, unit="rad/s", flag="--min-speed", per_joint=True),
    Quantity("hold_range", "bool", "every drive holds its joint's worst gravity torque over its range continuously"),
    Quantity("min_peak_torque_Nm", help="least peak output torque, N·m", lo=0.0, lo_open=True, hi=1e5, unit="N·m",
             per_joint=True),
    Quantity("max_backdrive_torque_Nm", help="largest output torque that back-drives the drive (motor friction "
             "through the gearhead's 2 − 1/η), N·m", lo=0.0, lo_open=True, hi=1e5, unit="N·m", per_joint=True),
    Quantity("max_reflected_inertia_ratio", help="largest J·N² over the limb's own least inertia at the joint",
             lo=0.0, lo_open=True, hi=1e6, per_joint=True),
    Quantity("backdrivable", "bool", "only back-drivable gearheads (reverse efficiency 2 − 1/η > 0)"),
)
KEYS = tuple(q.name for q in QUANTITIES)
# requirements of the whole design (the top [requirements] table only, not per joint)
DESIGN_QUANTITIES = (
    Quantity("spring_failure", "str", "with springs: hold refuses a design whose drive cannot hold the arm if a "
             "spring breaks; flag (default) reports it", choices=("hold", "flag")),
)
BY_NAME = {q.name: q for q in QUANTITIES + DESIGN_QUANTITIES}
