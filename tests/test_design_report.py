"""`exo-opt report DESIGN --out DIR`: a complete, atomic folder whose numbers are the commands' JSON.

The report is written once per module (about 10 s); its torques are compared with `exo-opt torques
--json` per motion and its sizing with `exo-opt size --json`, field by field (exactly: the same
functions on the same inputs; only the sizing's wall-clock `seconds` differs). The shipped
examples/planar_arm/report must equal a fresh one up to that clock and float round-off (1e-9 relative).
"""

import base64
import json
import math
import re
from pathlib import Path

import pytest

from exo_opt import design_report as dr
from exo_opt.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "planar_arm" / "planar_arm.toml"
SHIPPED = ROOT / "examples" / "planar_arm" / "report"
VOLATILE = {"seconds"}  # wall-clock time of the sizing


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "r"
    assert main(["report", str(EXAMPLE), "--out", str(out)]) == 0
    return out


def run_json(capsys, *args) -> dict:
    capsys.readouterr()
    assert main([str(a) for a in args]) == 0
    return json.loads(capsys.readouterr().out)


def close(a, b, rel=0.0, path="") -> list[str]:
    """Paths where two JSON values differ (numbers beyond `rel`), volatile keys skipped."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) ^ set(b):
            return [f"{path}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a if k not in VOLATILE for d in close(a[k], b[k], rel, f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: lengths {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in close(x, y, rel, f"{path}[{i}]")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        ok = a == b or math.isclose(a, b, rel_tol=rel, abs_tol=rel * 1e-6)
        return [] if ok else [f"{path}: {a} != {b}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def test_folder_is_complete(folder):
    names = {p.name for p in folder.iterdir()}
    results = json.loads((folder / "results.json").read_text())
    assert results["schema_version"] >= 1 and results["report"] == "design report"
    assert {"README.md", "report.html", "results.json", "playback.html", "design.png"} <= names
    assert set(results["figures"]) <= names and len(results["figures"]) >= 4
    assert {f"torques_{m}.png" for m in ("raise", "reach")} <= names
    d = results["design"]
    assert [j["joint"] for j in d["joints"]] == ["shoulder", "elbow"]
    assert {a["joint"]: a["site"] for a in d["actuators"]} == {"shoulder": "base_link", "elbow": "upper_link"}
    assert results["assumptions"] and all(isinstance(s, str) for s in results["assumptions"])
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".tmp-")]  # staging removed


def test_torques_equal_torques_json(folder, capsys):
    results = json.loads((folder / "results.json").read_text())
    for motion, numbers in results["torques"].items():
        cmd = run_json(capsys, "torques", EXAMPLE, "--motion", motion, "--json")
        assert numbers["duration_s"] == cmd["timing"]["duration_s"]
        assert numbers["timing"] == cmd["timing"]["kind"]
        assert numbers["joints"] == cmd["joints"]
        for key in ("peak_abs_tau", "rms_tau", "peak_abs_power", "peak_abs_velocity", "peak_abs_acceleration"):
            assert numbers[key] == cmd[key], (motion, key)


def test_sizing_equals_size_json(folder, capsys):
    results = json.loads((folder / "results.json").read_text())
    cmd = run_json(capsys, "size", EXAMPLE, "--json")
    sizing = results["sizing"]
    for k in ("schema_version", "exo_opt_version", "files_written"):
        cmd.pop(k, None)
    assert close(sizing, cmd) == []
    assert sizing["total_mass_kg"] > 0 and set(sizing["joints"]) == {"shoulder", "elbow"}


def test_readme_and_html_show_every_check_margin(folder):
    results = json.loads((folder / "results.json").read_text())
    readme = (folder / "README.md").read_text()
    page = (folder / "report.html").read_text()
    for joint in results["sizing"]["joints"].values():
        for check, margin in joint["margins"].items():
            label = dr.field_label(f"margins.{check}")
            assert label in readme and html_escape(label) in page
            assert f"{margin:.4g}" in readme
        assert joint["drive"] in readme and joint["drive"] in page
    for fig in results["figures"]:  # every figure embedded as a data URI, byte for byte
        data = base64.b64encode((folder / fig).read_bytes()).decode()
        assert f"data:image/png;base64,{data}" in page
        assert f"({fig})" in readme
    assert 'src="playback.html"' in page
    assert not re.search(r"""(src|href)=["']https?:""", page)  # nothing fetched from the network


def html_escape(text):
    import html

    return html.escape(text)


def test_new_sizing_fields_appear_without_code():
    """A field the sizing adds later (requirements, transparency, ...) is a row of the drives table."""
    results = json.loads((SHIPPED / "results.json").read_text())
    for j in results["sizing"]["joints"].values():
        j["transparency"] = {"reflected_inertia_ratio": 0.42}
        j["requirements"] = {"min_margin": {"required": 0.1, "met": True}}
    text = dr.readme(results)
    assert "transparency: reflected inertia ratio" in text and "0.42" in text
    assert "requirements: min margin required" in text


def test_shipped_example_matches_a_fresh_report(folder):
    shipped = json.loads((SHIPPED / "results.json").read_text())
    fresh = json.loads((folder / "results.json").read_text())
    assert close(shipped, fresh, rel=1e-9) == []
    assert sorted(p.name for p in SHIPPED.iterdir()) == sorted(p.name for p in folder.iterdir())
    # the page leaves out the wall-clock fields, so its text regenerates exactly (figures are compared by
    # results.json's numbers only: their pixels depend on matplotlib's version and fonts)
    assert (SHIPPED / "README.md").read_text() == (folder / "README.md").read_text()


def test_refusals_leave_no_folder(cli, tmp_path):
    code, out, err = cli("report", tmp_path / "missing.toml", "--out", tmp_path / "r")
    assert code == 2 and ("not found" in err or "does not exist" in err), err
    assert not (tmp_path / "r").exists()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, out, err = cli("report", EXAMPLE, "--out", blocker)
    assert code == 2 and "not a folder" in err and blocker.read_text() == "x"


def test_field_labels_carry_units():
    assert dr.field_label("peak_required_Nm") == "peak required (N·m)"
    assert dr.field_label("margins.rms_torque") == "margins: RMS torque"
    assert dr.field_label("reflected_inertia_kg_m2") == "reflected inertia (kg·m²)"


def test_a_design_without_motions_gets_its_design_section_and_the_reason(cli, tmp_path):
    import shutil

    shutil.copy(EXAMPLE.with_name("planar_arm.urdf"), tmp_path)
    text = EXAMPLE.read_text()
    (tmp_path / "d.toml").write_text(text[:text.index("[[motions]]")] + text[text.index("[payload]"):])
    code, out, err = cli("report", tmp_path / "d.toml", "--out", tmp_path / "r", "--json")
    assert code == 0, err
    results = json.loads((tmp_path / "r" / "results.json").read_text())
    assert results["torques"] == {} and "no [[motions]]" in results["sizing"]["refused"]
    assert results["playback"] is None and not (tmp_path / "r" / "playback.html").exists()
    assert "Sizing refused: design planar_arm has no [[motions]]" in (tmp_path / "r" / "README.md").read_text()


# ------------------------------------------------ sessions, requirements, springs, the transparency front

SESSION = """
[[sessions]]
name = "shift"
repeat = 5
description = "raise, hold 2 s, lower, rest 3 s"
steps = [{ motion = "raise" }, { hold_s = 2.0 }, { motion = "raise", reversed = true }, { rest_s = 3.0 }]
"""
SPRINGS = ROOT / "examples" / "planar_arm" / "planar_arm_springs.toml"


def _strip(obj: dict) -> dict:
    return {k: v for k, v in obj.items() if k not in ("schema_version", "exo_opt_version", "files_written")}


@pytest.fixture(scope="module")
def session_design(tmp_path_factory):
    """The planar arm with a [requirements] (1 rad/s at the holding torque) and one [[sessions]] entry."""
    import shutil

    d = tmp_path_factory.mktemp("ses")
    shutil.copy(EXAMPLE.with_name("planar_arm.urdf"), d / "planar_arm.urdf")
    text = EXAMPLE.read_text().replace("[[actuators]]", "[requirements]\nmin_speed_rad_s = 1.0\n\n[[actuators]]", 1)
    (d / "arm.toml").write_text(text + SESSION)
    return d / "arm.toml"


@pytest.fixture(scope="module")
def session_results(session_design):
    from exo_opt.design import load_design
    from exo_opt.report_writer import to_jsonable

    return json.loads(json.dumps(to_jsonable(dr.build(load_design(session_design), playback=False).results)))


@pytest.fixture(scope="module")
def springs_results():
    from exo_opt.design import load_design
    from exo_opt.report_writer import to_jsonable

    return json.loads(json.dumps(to_jsonable(dr.build(load_design(SPRINGS), playback=False).results)))


def test_session_torques_and_sizing_equal_the_commands(session_design, session_results, capsys):
    ses = session_results["sessions"]
    assert list(ses["torques"]) == ["shift"]
    cmd = _strip(run_json(capsys, "torques", session_design, "--session", "shift", "--json"))
    assert close(ses["torques"]["shift"], cmd) == []
    cmd = _strip(run_json(capsys, "size", session_design, "--session", "shift", "--json"))
    assert close(ses["sizing"], cmd) == []
    # the session's RMS is over holds and rests too: below the raise's own RMS at the shoulder is not implied,
    # but its peak is the raise's peak (the reversed raise and the hold carry no larger torque at the shoulder)
    raise_peak = session_results["torques"]["raise"]["peak_abs_tau"]["shoulder"]
    assert ses["torques"]["shift"]["joints"]["shoulder"]["peak_Nm"] == pytest.approx(raise_peak, rel=2e-2)


def test_requirements_mass_and_transparency_in_the_page(session_design, session_results, capsys):
    cmd = _strip(run_json(capsys, "size", session_design, "--json"))
    assert close(session_results["sizing"], cmd) == []  # mass_without_requirements_kg included
    assert "mass_without_requirements_kg" in cmd
    page = dr.readme(session_results)
    assert "## Transparency and requirements" in page and "## Sessions" in page
    for j in cmd["joints"].values():
        assert f"{j['backdrive_torque_Nm']:.4g}" in page and f"{j['reflected_inertia_ratio']:.4g}" in page


def test_transparency_front_points_are_the_sizing_under_their_bounds(session_design, session_results, capsys):
    front = session_results["fronts"]["mass_vs_transparency"]
    assert front["pareto_front"] and len(front["grid"]) == 36
    for p in front["pareto_front"]:  # each front point: `size --json` with its bounds gives the same mass
        args = ["size", session_design, "--json"]
        if p["max_backdrive_torque_Nm"] is not None:
            args += ["--max-backdrive-torque-Nm", p["max_backdrive_torque_Nm"]]
        if p["max_reflected_inertia_ratio"] is not None:
            args += ["--max-reflected-inertia-ratio", p["max_reflected_inertia_ratio"]]
        cmd = run_json(capsys, *args)
        assert cmd["total_mass_kg"] == pytest.approx(p["total_mass_kg"], rel=1e-12)
        worst_bd = max(j["backdrive_torque_Nm"] for j in cmd["joints"].values())
        assert worst_bd == pytest.approx(p["worst_backdrive_Nm"], rel=1e-12)
    pts = [(g["total_mass_kg"], g["worst_backdrive_Nm"], g["worst_inertia_ratio"]) for g in front["grid"]
           if g["total_mass_kg"] is not None]
    for p in front["pareto_front"]:  # no feasible set beats a front point in all three
        q0 = (p["total_mass_kg"], p["worst_backdrive_Nm"], p["worst_inertia_ratio"])
        assert not any(all(a <= b for a, b in zip(q, q0)) and q != q0 for q in pts)


def test_springs_equal_size_springs_auto_json(springs_results, capsys, tmp_path):
    from exo_opt.design import load_design
    from exo_opt.springs.parallel import spring_mass_by_label

    sp = springs_results["springs"]
    cmd = run_json(capsys, "size", SPRINGS, "--springs", "auto", "--json")["springs"]
    assert close(sp["cosized"], cmd) == []
    # without the springs' torque: the design file without its [[springs]], each drive carrying its springs' mass
    extra = spring_mass_by_label(load_design(SPRINGS).springs)
    text = SPRINGS.read_text().split("[[springs]]")[0]
    for label, m in (("shoulder", 0.8), ("elbow", 0.4)):
        text, n = re.subn(rf"^mass_kg = {m}\b", f"mass_kg = {m + extra.get(label, 0.0)!r}", text, count=1,
                          flags=re.M)
        assert n == 1
    import shutil

    shutil.copy(SPRINGS.with_name("planar_arm.urdf"), tmp_path / "planar_arm.urdf")
    (tmp_path / "bare.toml").write_text(text)
    for m, x in sp["peak_abs_tau_Nm"].items():  # with the springs as written: torques --json of the design
        with_ = run_json(capsys, "torques", SPRINGS, "--motion", m, "--json")["peak_abs_tau"]
        without = run_json(capsys, "torques", tmp_path / "bare.toml", "--motion", m, "--json")["peak_abs_tau"]
        assert x["with_springs"] == with_
        assert close(x["without_springs"], without, rel=1e-12) == []
    page = dr.readme(springs_results)
    assert "## Parallel springs" in page
    from exo_opt.report_blocks import md_table, spring_table

    assert md_table(*spring_table(sp["cosized"])) in page  # the springs table every report shares
    for f in sp["cosized"]["failure_holding"]:  # what each drive must hold if its spring breaks, 3 digits
        assert f"| {f['required_Nm']:.3g} | {f['peak_available_Nm']:.3g} | {'yes' if f['held'] else 'no'} |" in page
