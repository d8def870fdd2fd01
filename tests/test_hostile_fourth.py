"""Hostile input, fourth pass: exo_opt.size / exo_opt.torques keywords and a design file's [drive] table.

Each refusal is an ExoOptError naming the input (no traceback), exit status 2 on the command line."""

import math
import shutil
from pathlib import Path

import pytest

import exo_opt
from exo_opt.errors import ExoOptError

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "examples" / "planar_arm" / "planar_arm.toml"


def planar_with(tmp_path, extra: str) -> Path:
    """A copy of the planar arm example with `extra` TOML appended (the URDF beside it)."""
    for f in (ROOT / "examples" / "planar_arm").iterdir():
        if f.is_file():
            shutil.copy(f, tmp_path / f.name)
    path = tmp_path / PLANAR.name
    path.write_text(path.read_text() + "\n" + extra + "\n")
    return path


def test_size_takes_a_design_path_like_torques():
    """exo_opt.size(path, ...) used to fail with AttributeError once the options passed their checks."""
    with pytest.raises(ExoOptError, match="max_ratio"):
        exo_opt.size(str(PLANAR), max_ratio=float("nan"))
    with pytest.raises(ExoOptError, match=r"max_ratio: 'nosuch' is not an actuated joint"):
        exo_opt.size(str(PLANAR), max_ratio={"nosuch": 3})


@pytest.mark.parametrize("kw, named", [
    (dict(max_winding_C={"nosuch": 100}), "max_winding_C: 'nosuch'"),
    (dict(peak_current_A={"nosuch": 3}), "peak_current_A: 'nosuch'"),
    (dict(max_ratio={"shoulder": 3, "shoulder_joint_does_not_exist": 4}), "max_ratio: 'shoulder_joint"),
    (dict(motions=[1]), "motions: 1 is not a motion name"),
    (dict(motion_file=[1]), "motion_file: 1 is not a file path"),
    (dict(max_ratio={"*": math.nan}), r"max_ratio \*: nan is not finite"),
])
def test_size_keywords_refused_by_name(kw, named):
    with pytest.raises(ExoOptError, match=named):
        exo_opt.size(exo_opt.load_design(str(PLANAR)), **kw)


@pytest.mark.parametrize("kw, named", [
    (dict(max_vel_rad_s=math.nan), "max_vel_rad_s: nan is not finite"),
    (dict(max_vel_rad_s=0), "max_vel_rad_s: 0 is out of range"),
    (dict(max_vel_rad_s=-1), "max_vel_rad_s: -1 is out of range"),
    (dict(max_vel_rad_s=1e9), "max_vel_rad_s: 1000000000.0 is out of range"),  # the CLI's (0, 1000] too
    (dict(max_acc_rad_s2=True), "max_acc_rad_s2: True is not a number"),
    (dict(corridor_deg=1e9), "corridor_deg: 1000000000.0 is out of range"),
])
def test_torques_timing_keywords_checked_as_the_cli_does(kw, named):
    with pytest.raises(ExoOptError, match=named):
        exo_opt.torques("glowinski9", **kw)


def test_drive_table_winding_below_ambient_names_the_file_table(tmp_path, cli):
    path = planar_with(tmp_path, "[drive.elbow]\nmax_winding_C = 10")
    code, out, err = cli("size", path)
    assert code == 2 and "Traceback" not in err
    assert "[drive.elbow] max_winding_C = 10 °C" in err and "--max-winding-C" not in err  # not a flag the user gave


def test_drive_table_winding_replaced_by_the_option_is_not_checked(tmp_path, cli):
    """The command-line option replaces the file's value, so the file's (too low) value no longer refuses."""
    path = planar_with(tmp_path, "[drive]\nmax_winding_C = 10")
    code, out, err = cli("size", path, "--max-winding-C", "150", "--samples", "51")
    assert code in (0, 1), err
    assert "max_winding_C" not in err


def test_drive_table_both_peak_currents_names_the_file(tmp_path, cli):
    path = planar_with(tmp_path, "[drive]\npeak_current_multiple = 2\n[drive.elbow]\npeak_current_A = 3")
    code, out, err = cli("size", path)
    assert code == 2 and "Traceback" not in err
    assert "[drive] tables give both peak_current_A and peak_current_multiple" in err
    assert "--peak-current" not in err  # the user gave no such flag


def test_design_check_refuses_both_peak_currents_in_one_drive_table(tmp_path, cli):
    path = planar_with(tmp_path, "[drive.elbow]\npeak_current_A = 3\npeak_current_multiple = 2")
    code, out, err = cli("design", "check", path)
    assert code == 2 and "Traceback" not in err
    assert "[drive.elbow]" in err and "both peak_current_A and peak_current_multiple" in err
