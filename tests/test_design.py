"""The design pipeline on models none of the seeds has: closed forms, drive masses, bad design files."""

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from exo_opt.design import load_design
from exo_opt.errors import ExoOptError
from exo_opt.paths import REPO_ROOT
from exo_opt.pipeline import motion_trajectory, static_torques, torques

EXAMPLE = REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml"
G = 9.81


def urdf_parameters(path: Path) -> dict:
    """Link masses, CoM distances and inertias about the joint axis, read from the URDF text (not Drake)."""
    root = ET.parse(path).getroot()
    links = {}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        links[link.get("name")] = (float(inertial.find("mass").get("value")),
                                   float(inertial.find("origin").get("xyz").split()[0]),
                                   float(inertial.find("inertia").get("iyy")))
    elbow = next(j for j in root.iter("joint") if j.get("name") == "elbow")
    return {"upper": links["upper_link"], "lower": links["lower_link"],
            "l1": float(elbow.find("origin").get("xyz").split()[0])}


def planar_two_link_torques(q, v, a, m1, lc1, I1, m2, lc2, I2, l1, g=G):
    """Textbook 2-link planar arm in a vertical plane (q from the horizontal, positive up)."""
    q1, q2 = q[:, 0], q[:, 1]
    c2, s2 = np.cos(q2), np.sin(q2)
    M11 = I1 + I2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
    M12 = I2 + m2 * (lc2**2 + l1 * lc2 * c2)
    M22 = I2 + m2 * lc2**2
    h = m2 * l1 * lc2 * s2
    g1 = (m1 * lc1 + m2 * l1) * g * np.cos(q1) + m2 * lc2 * g * np.cos(q1 + q2)
    g2 = m2 * lc2 * g * np.cos(q1 + q2)
    tau1 = M11 * a[:, 0] + M12 * a[:, 1] - h * (2 * v[:, 0] * v[:, 1] + v[:, 1] ** 2) + g1
    tau2 = M12 * a[:, 0] + M22 * a[:, 1] + h * v[:, 0] ** 2 + g2
    return np.column_stack([tau1, tau2])


def composite(m, c, I, extra):
    """Mass, CoM and inertia about the CoM of a rod plus point masses [(mass, position)] on its axis."""
    mt = m + sum(mp for mp, _ in extra)
    ct = (m * c + sum(mp * x for mp, x in extra)) / mt
    It = I + m * (c - ct) ** 2 + sum(mp * (x - ct) ** 2 for mp, x in extra)
    return mt, ct, It


@pytest.fixture(scope="module")
def arm():
    return load_design(EXAMPLE)


@pytest.mark.parametrize("motion", ["raise", "reach"])
def test_planar_arm_torques_equal_the_textbook_closed_form(arm, motion):
    # Drake through the design file (URDF, weld, added drive bodies, payload) against the closed form with the
    # drive and payload point masses lumped into the links: equal to round-off (1e-9 N·m on ~10 N·m)
    p = urdf_parameters(arm.model.file and Path(arm.model.file))
    (m1, lc1, I1), (m2, lc2, I2), l1 = p["upper"], p["lower"], p["l1"]
    elbow_drive = arm.actuator("elbow").mass_kg
    m1c, lc1c, I1c = composite(m1, lc1, I1, [(elbow_drive, l1)])  # the elbow drive sits at the elbow, on link 1
    m2c, lc2c, I2c = composite(m2, lc2, I2, [(arm.payload.mass_kg, arm.payload.offset_m[0])])
    ts = torques(arm, arm.motion(motion), samples=301)
    expected = planar_two_link_torques(ts.q, ts.v, ts.a, m1c, lc1c, I1c, m2c, lc2c, I2c, l1)
    np.testing.assert_allclose(ts.tau, expected, atol=1e-9)
    assert np.max(np.abs(ts.v)) <= 3.0 + 1e-9  # the design's [limits] cap holds on the output


def test_drive_mass_at_its_site_changes_torque_by_m_g_lever(arm):
    # statics: 0.7 kg more at the elbow drive's site raises the shoulder torque by 0.7 g l1 cos(q1), the
    # elbow torque not at all (the drive sits on link 1 at the elbow axis)
    l1 = urdf_parameters(Path(arm.model.file))["l1"]
    plant = arm.plant()
    q = np.array([[0.3, 0.9], [-1.2, 2.0], [1.5, 0.1]])
    ctx = plant.new_context()
    base = static_torques(arm, q, context=ctx)
    from exo_opt.pipeline import set_drive_masses

    set_drive_masses(arm, plant.plant, ctx, {"elbow": arm.actuator("elbow").mass_kg + 0.7})
    delta = static_torques(arm, q, context=ctx) - base
    np.testing.assert_allclose(delta[:, 0], 0.7 * G * l1 * np.cos(q[:, 0]), atol=1e-12)
    np.testing.assert_allclose(delta[:, 1], 0.0, atol=1e-12)
    # the shoulder drive sits on the welded base: its mass loads no joint
    set_drive_masses(arm, plant.plant, ctx, {"shoulder": 5.0})
    np.testing.assert_allclose(static_torques(arm, q, context=ctx) - base - delta, 0.0, atol=1e-12)


def test_glowinski9_design_reproduces_its_report():
    # the packaged design file through the generic pipeline gives the numbers reports/glowinski9 was
    # written with (same Drake model, same timing): peaks equal to 1e-9 N·m
    from exo_opt.devices.glowinski9 import model as g9

    report = json.loads((REPO_ROOT / "reports" / "glowinski9" / "results.json").read_text())
    for name, entry in report["motions"].items():
        for exo, key in ((False, "arm"), (True, "exo")):
            ts = g9.torques_for_motion(name, exo=exo, samples=report["samples"])
            for joint, value in entry[key]["peak_abs_tau_Nm"].items():
                assert ts.by_joint(ts.peak_abs_tau)[joint] == pytest.approx(value, abs=1e-9), (name, key, joint)


def write_design(tmp_path, text: str, urdf: str | None = None) -> Path:
    (tmp_path / "planar_arm.urdf").write_text(urdf or (EXAMPLE.parent / "planar_arm.urdf").read_text())
    path = tmp_path / "d.toml"
    path.write_text(text)
    return path


BASE = """
[model]
file = "planar_arm.urdf"
weld = ["base_link"]
[[actuators]]
joint = "shoulder"
[[actuators]]
joint = "elbow"
[[motions]]
name = "m"
duration_s = 2.0
start_deg = { shoulder = 0 }
end_deg = { shoulder = 45, elbow = 30 }
"""


@pytest.mark.parametrize("change,needles", [
    (("[model]", "[model]\ncolour = 'red'"), ["[model]", "unknown key", "colour"]),
    (("[[motions]]", "[oops]\nx = 1\n[[motions]]"), ["top level", "oops"]),
    (('joint = "elbow"', 'joint = "knee"'), ["joint", "no joint 'knee'", "shoulder, elbow"]),
    (('end_deg = { shoulder = 45, elbow = 30 }', 'end_deg = { shoulder = 45, wrist = 30 }'), ["no moving joint 'wrist'"]),
    (('end_deg = { shoulder = 45, elbow = 30 }', 'end_deg = { shoulder = 45, elbow = 170 }'),
     ["elbow = 170 deg", "outside the joint's limits", "[0, 150"]),
    (('weld = ["base_link"]', 'weld = []'), ["floating base", "weld"]),
    (('weld = ["base_link"]', 'weld = ["nowhere"]'), ["no frame or body named 'nowhere'"]),
    (('duration_s = 2.0', 'duration_s = true'), ["duration_s", "is not a number"]),
    (('duration_s = 2.0', 'duration_s = nan'), ["duration_s", "is not finite"]),
    (('duration_s = 2.0', 'duration_s = 0'), ["duration_s", "out of range", "[0.001"]),
    (('file = "planar_arm.urdf"', 'file = "missing.urdf"'), ["[model].file", "does not exist"]),
    (('[[actuators]]\njoint = "elbow"', '[[actuators]]\njoint = "elbow"\nsite = "moon"'), ["site", "no body 'moon'"]),
    (('[[actuators]]\njoint = "elbow"', '[[actuators]]\njoint = "elbow"\noffset_m = [0, 0, 1e3]'), ["offset_m", "out of range"]),
    (('[[actuators]]\njoint = "elbow"', '[[actuators]]\njoint = "shoulder"'), ["appears twice"]),
    (("[[motions]]", "[payload]\nbody = 'lower_link'\nmass_kg = -1\n[[motions]]"), ["[payload].mass_kg", "out of range"]),
    (('end_deg = { shoulder = 45, elbow = 30 }', 'end_deg = { shoulder = 45, shoulder = 30 }'), ["not valid TOML"]),
    (('start_deg = { shoulder = 0 }', 'start_mm = { shoulder = 0 }'), ["shoulder is revolute", "start_deg"]),
    (('name = "m"', 'name = "m"\ntiming = "warp"'), ["timing", "'warp'"]),
    (('name = "m"\nduration_s = 2.0', 'name = "m"\ntiming = "toppra"'), ["timing", "acceleration limit"]),
    # issue 26: a duration for toppra was silently ignored; refused as the CLI refuses --duration with it
    (('name = "m"', 'name = "m"\ntiming = "toppra"\nmax_acceleration_rad_s2 = 5'), ["duration_s", "toppra"]),
])
def test_bad_design_files_name_file_key_and_value(tmp_path, change, needles):
    old, new = change
    assert old in BASE
    path = write_design(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(ExoOptError) as exc:
        load_design(path)
    message = str(exc.value)
    assert "d.toml" in message
    for n in needles:
        assert n in message, (n, message)


def test_passive_joint_that_needs_torque_is_refused(tmp_path):
    path = write_design(tmp_path, BASE.replace('[[actuators]]\njoint = "elbow"\n', ""))
    d = load_design(path)
    with pytest.raises(ExoOptError, match=r"passive joint elbow would need .* N·m .* no actuator"):
        torques(d, d.motion("m"), samples=51)


def test_passive_joint_within_tolerance_is_accepted(tmp_path):
    # a lower link hanging straight down needs no elbow torque at rest: the passive joint holds itself
    text = BASE.replace('[[actuators]]\njoint = "elbow"\n', "").replace(
        "start_deg = { shoulder = 0 }\nend_deg = { shoulder = 45, elbow = 30 }",
        "start_deg = { shoulder = -90 }\nend_deg = { shoulder = -90 }")
    d = load_design(write_design(tmp_path, text))
    ts = torques(d, d.motion("m"), samples=21, timing=None)
    assert np.max(np.abs(ts.tau[:, 1])) <= d.passive_tolerance_Nm


def test_unnamed_joints_stay_at_their_default_positions(tmp_path):
    # the motion names only the shoulder: the elbow stays at the model's default position (0) throughout
    d = load_design(write_design(tmp_path, BASE.replace("end_deg = { shoulder = 45, elbow = 30 }",
                                                        "end_deg = { shoulder = 45 }")))
    traj = motion_trajectory(d, d.motion("m"), samples=11)
    np.testing.assert_array_equal(traj.q[:, 1], 0.0)
    assert traj.q[-1, 0] == pytest.approx(math.radians(45))


def test_prismatic_joint_in_mm(tmp_path):
    urdf = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="carriage"><inertial><origin xyz="0 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="carriage"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="100" velocity="1"/></joint>
</robot>"""
    (tmp_path / "slider.urdf").write_text(urdf)
    path = tmp_path / "s.toml"
    path.write_text('[model]\nfile = "slider.urdf"\nweld = ["base"]\n[[actuators]]\njoint = "lift"\n'
                    '[[motions]]\nname = "up"\nduration_s = 1.0\nstart_mm = { lift = 0 }\nend_mm = { lift = 200 }\n')
    d = load_design(path)
    ts = torques(d, d.motion("up"), samples=101)
    # a vertical slider lifting 2 kg: F = m (g + a)
    np.testing.assert_allclose(ts.tau[:, 0], 2.0 * (G + ts.a[:, 0]), atol=1e-9)
    assert ts.q[-1, 0] == pytest.approx(0.2)


def test_example_runs_from_the_command_line(cli):
    code, out, err = cli("torques", str(EXAMPLE), "--motion", "raise", "--json", "--samples", 51)
    assert code == 0, err
    obj = json.loads(out)
    assert obj["joints"] == ["shoulder", "elbow"] and obj["model"] == "planar_arm"
    assert obj["design"] == "examples/planar_arm/planar_arm.toml"
    code, out, err = cli("design", "check", str(EXAMPLE), "--json")
    assert code == 0, err
    s = json.loads(out)
    # 2.0 + 1.2 kg links, 0.8 + 0.4 kg drives, 1 kg payload
    assert s["total_mass_kg"] == pytest.approx(5.4)
    assert s["static_torque_at_end_Nm"]["raise"]["elbow"] == pytest.approx(0.0, abs=1e-12)
    assert [a["site"] for a in s["actuators"]] == ["base_link", "upper_link"]


def test_cli_design_file_errors_exit_2_without_traceback(cli, tmp_path):
    bad = write_design(tmp_path, BASE.replace('joint = "elbow"', 'joint = "knee"'))
    code, out, err = cli("torques", str(bad), "--motion", "m")
    assert code == 2 and out == "" and "Traceback" not in err and "no joint 'knee'" in err
    code, out, err = cli("design", "check", str(tmp_path / "nothere.toml"))
    assert code == 2 and "does not exist" in err


def _module_name(path: Path) -> str:
    return ".".join(path.relative_to(REPO_ROOT).with_suffix("").parts)


def _imports(path: Path) -> set[str]:
    """Every dotted name a module imports (module level and inside functions alike), relative imports resolved;
    `from a import b` gives both a and a.b."""
    import ast

    pkg_parts = _module_name(path).split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = pkg_parts[: len(pkg_parts) - node.level + 1] if node.level else []
            target = ".".join(base + ([node.module] if node.module else []))
            out.add(target)
            out |= {f"{target}.{a.name}" for a in node.names}
    return out


def test_architecture_engines_never_import_a_device():
    # the import graph, from the source: no module outside exo_opt/devices, exo_opt/commands and the CLI
    # imports exo_opt.devices, except the interface layers (the Python API and the commands' engines exo_opt.runs,
    # the studies) which may call the
    # registry exo_opt.devices (its functions) but import no device; no device imports another device or
    # the CLI (its verbs may use the CLI's shared helpers in exo_opt.commands.common)
    pkg = REPO_ROOT / "exo_opt"
    glue = {"exo_opt.cli", "exo_opt.__init__", "exo_opt.__main__", "exo_opt.studies.__init__"}
    device_names = {p.parent.name for p in (pkg / "devices").glob("*/__init__.py")}
    module_name, imports = _module_name, _imports

    violations = []
    for path in pkg.rglob("*.py"):
        mod = module_name(path)
        imp = imports(path)
        if mod.startswith("exo_opt.devices."):
            device = mod.split(".")[2]
            if device == "__init__":
                continue
            for target in imp:
                if target.startswith("exo_opt.devices.") and target.split(".")[2] != device:
                    violations.append((mod, target))
                if target.startswith(("exo_opt.commands", "exo_opt.cli")) and not target.startswith(
                        "exo_opt.commands.common"):  # the CLI's shared helpers (JSON output, parsing) are allowed
                    violations.append((mod, target))
        elif not mod.startswith("exo_opt.commands") and mod not in glue:
            registry_ok = mod in ("exo_opt.api", "exo_opt.runs") or mod.startswith("exo_opt.studies.")  # the registry
            violations += [(mod, t) for t in imp if t.startswith("exo_opt.devices") and not (
                registry_ok and (t.split(".") + [""])[2] not in device_names)]
            violations += [(mod, t) for t in imp if t.startswith(("exo_opt.commands", "exo_opt.cli"))]  # nor the CLI
    assert violations == []
    from exo_opt.devices import devices

    assert device_names == set(devices()) and device_names  # it walked every registered device, none other


def package_graph() -> dict[str, set[str]]:
    """The import graph between exo_opt's packages, from the source: a node is a top-level module or subpackage
    of exo_opt (each device package its own node, the registry exo_opt/devices/__init__.py the node "devices");
    an edge a -> b when a module of a imports a module of b, at module level or inside a function."""
    pkg = REPO_ROOT / "exo_opt"

    def node(dotted: str) -> str | None:
        parts = dotted.split(".")[1:]
        if not parts or parts[0] == "__init__":
            return None
        if parts[0] == "devices" and len(parts) > 1 and parts[1] != "__init__":
            return f"devices.{parts[1]}"
        return parts[0]

    def is_module(dotted: str) -> bool:  # a module or package, not a name imported from one
        p = REPO_ROOT.joinpath(*dotted.split("."))
        return p.with_suffix(".py").is_file() or p.is_dir()

    graph: dict[str, set[str]] = {}
    for path in pkg.rglob("*.py"):
        a = node(_module_name(path))
        if a is None:
            continue
        graph.setdefault(a, set())
        for target in _imports(path):
            b = node(target) if target.startswith("exo_opt.") and is_module(target) else None
            if b is not None and b != a:
                graph[a].add(b)
                graph.setdefault(b, set())
    return graph


def test_no_import_cycle_between_packages():
    # issue 23 item 3: the packages form layers; an import from a lower package up to a higher one closes a
    # cycle (report -> api -> ... -> report was one). Every edge a -> b whose target reaches back to a is named.
    graph = package_graph()

    def reach(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for b in graph[todo.pop()] - seen:
                seen.add(b)
                todo.append(b)
        return seen

    back = sorted((a, b) for a, targets in graph.items() for b in targets if a in reach(b))
    assert back == [], f"import cycles between packages through these edges: {back}"
    assert {"design", "pipeline", "actuators", "cli", "commands", "devices.glowinski9"} <= set(graph)  # it saw them
    assert "actuators" in graph["sweeps"] and "design" in graph["pipeline"]  # and it sees imports inside functions


def test_no_api_name_is_also_a_submodule():
    # `exo_opt.report(...)` is the design-review function; a submodule exo_opt/report.py would replace it on the
    # package as soon as anything imported the module (the report helpers are exo_opt/report_writer.py)
    import exo_opt

    pkg = REPO_ROOT / "exo_opt"
    clash = [n for n in exo_opt._API if (pkg / f"{n}.py").exists() or (pkg / n).is_dir()]
    assert clash == []
    import exo_opt.report_writer  # noqa: F401

    assert exo_opt.report.__module__ == "exo_opt.api"


def test_readme_layout_names_every_package():
    # the README's Layout section is drawn from the tree: every top-level module and package of exo_opt and every
    # device package is named there (a new module without its line fails here)
    readme = (REPO_ROOT / "README.md").read_text()
    layout = readme[readme.index("## Layout"):readme.index("## Performance")]
    pkg = REPO_ROOT / "exo_opt"
    names = {p.stem for p in pkg.glob("*.py") if p.stem not in ("__init__", "__main__")}
    names |= {p.parent.name for p in [*pkg.glob("*/__init__.py"), *pkg.glob("devices/*/__init__.py")]}
    assert names and [n for n in sorted(names) if n not in layout] == []


def test_adding_a_device_is_one_folder_and_one_registry_line():
    # every device folder is registered, and every registered name is a folder with a DEVICE
    from exo_opt.devices import PACKAGES, devices

    folders = sorted(p.parent.name for p in (REPO_ROOT / "exo_opt" / "devices").glob("*/__init__.py"))
    assert sorted(PACKAGES) == folders
    assert sorted(devices()) == folders


@pytest.mark.parametrize("text,needle", [
    ('{"hand": {"mass_kg": 1, "mass_kg": 2}}', "given twice"),
    ('{"hand": {"com_m": [NaN, 0, 0]}}', "NaN is not a number"),
    ('{"hand": {"mass_kg": Infinity}}', "Infinity is not a number"),
    ('{"hand": {"mass_kg": true}}', "is not a number: give a finite number of kg"),
    ('{"hand": {"mass_kg": 0}}', "out of range: give a finite number of kg in [1e-06, 500]"),
    ('{"hand": {"mass_kg": 1e-300}}', "out of range: give a finite number of kg in [1e-06, 500]"),
    ('{"hand": {"com_m": [1000, 0, 0]}}', "out of range: give a finite number of m in [-2, 2]"),
    ('[' * 100000, "not valid JSON"),
])
def test_hostile_parts_files_are_refused(cli, tmp_path, text, needle):
    # issue 12: each of these exited 0 with a wrong answer, aborted in Drake or raised a traceback
    f = tmp_path / "parts.json"
    f.write_text(text)
    code, out, err = cli("torques", "glowinski9", "--motion", "variant1", "--parts-file", f)
    assert code == 2 and out == "" and "Traceback" not in err and needle in err, err
