"""Issue 26 (second pass): the new surfaces of this turn (recorded-motion files, sessions, springs and spring
catalogs, one's own drive rows, report folders) under the hostile suite and hypothesis strategies.

Each failure the hostile table (notes, i26b_hostile.py) found is a named test here, written before its fix;
the property tests cover the numeric inputs of the recording reader, the session parser and the spring keys."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from exo_opt.errors import ExoOptError
from exo_opt.paths import REPO_ROOT

EXAMPLES = REPO_ROOT / "examples" / "planar_arm"


from conftest import exo, one_line_refusal  # noqa: E402  (the one runner and refusal check)



def planar_design(folder: Path, extra: str = "", base: str = "planar_arm.toml") -> Path:
    """The planar-arm example (or its springs variant) copied into `folder` with `extra` TOML appended."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "planar_arm.urdf").write_text((EXAMPLES / "planar_arm.urdf").read_text())
    p = folder / "design.toml"
    p.write_text((EXAMPLES / base).read_text() + "\n" + extra + "\n")
    return p


# ------------------------------------------------------------------ property tests: the recording reader

@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(values=st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=10, max_size=60),
       dt=st.floats(1e-3, 0.1))
def test_any_finite_recording_round_trips_through_write_mot_and_read_table(tmp_path_factory, values, dt):
    """write_mot prints 8 decimals; read_table gives back every finite angle and time to that precision."""
    from exo_opt.motion.recorded import read_table, write_mot

    folder = tmp_path_factory.mktemp("rt")
    t = np.arange(len(values)) * dt
    write_mot(folder / "r.mot", t, {"a": np.array(values)})
    table = read_table(folder / "r.mot")
    names = [n.lower() for n in table.names]
    np.testing.assert_allclose(table.data[:, names.index("time")], t, atol=1e-8)
    np.testing.assert_allclose(table.data[:, names.index("a")], values, atol=1e-8)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scale=st.one_of(st.floats(-100, 100, allow_nan=False), st.floats(allow_nan=True, allow_infinity=True)),
       offset=st.one_of(st.floats(-1e4, 1e4), st.floats(allow_nan=True, allow_infinity=True)))
def test_design_scale_and_offset_accepted_in_range_and_refused_outside_naming_the_key(tmp_path_factory, scale,
                                                                                       offset):
    """[[motions]] scale in [-100, 100] without 0 and offset_deg in [-1e4, 1e4] are accepted (the model angle is
    then scale·file + offset, checked by test_recorded's property); anything else, NaN and inf included, is
    refused naming the key."""
    from exo_opt.design import load_design
    from exo_opt.motion.recorded import write_mot

    folder = tmp_path_factory.mktemp("so")
    t = np.arange(0, 1.0, 0.01)
    write_mot(folder / "r.mot", t, {"a": np.zeros(len(t))})
    extra = ('[[motions]]\nname = "rec"\nfile = "r.mot"\ncolumns = { shoulder = "a" }\n'
             f'scale = {{ shoulder = {_toml(scale)} }}\noffset_deg = {{ shoulder = {_toml(offset)} }}\n')
    p = planar_design(folder, extra)
    scale_ok = math.isfinite(scale) and -100 <= scale <= 100 and scale != 0
    offset_ok = math.isfinite(offset) and -1e4 <= offset <= 1e4
    if scale_ok and offset_ok:
        # the file holds 0 deg: the model angle is the offset, accepted inside the shoulder's URDF limits
        if -1.5708 - 1e-9 <= math.radians(offset) <= 2.0944 + 1e-9:  # planar_arm.urdf's shoulder <limit>
            assert load_design(p).motion("rec") is not None
            return
        with pytest.raises(ExoOptError, match="outside the joint's limits"):
            load_design(p)
        return
    with pytest.raises(ExoOptError) as e:
        load_design(p)
    named = [k for k, ok in (("scale", scale_ok), ("offset_deg", offset_ok)) if not ok]
    assert any(k in str(e.value) for k in named), str(e.value)


def _toml(x: float) -> str:
    """A float as TOML writes it (nan, inf, -inf, else repr)."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


# ------------------------------------------------------------------ property tests: the session parser

_STROKES: dict = {}


def _strokes():
    """The planar arm's `raise` out and back torque bases (computed once) and the design."""
    if not _STROKES:
        from exo_opt.actuators.session import reversed_motion
        from exo_opt.actuators.torque_basis import torque_basis
        from exo_opt.design import load_design

        d = load_design(EXAMPLES / "planar_arm.toml")
        _STROKES.update(design=d, out=torque_basis(d, d.motion("raise"), 101),
                        back=torque_basis(d, reversed_motion(d.motion("raise")), 101))
    return _STROKES


def _isq(t, x):
    return float(np.sum(np.diff(t) * (x[1:] ** 2 + x[:-1] ** 2) / 2))  # trapezoid of x², as sizing's RMS


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(repeat=st.integers(1, 10_000), hold=st.floats(1e-3, 3600.0), rest=st.floats(1e-3, 3600.0))
def test_any_repeat_and_hold_in_range_gives_the_hand_rms(tmp_path_factory, repeat, hold, rest):
    """A session [raise, hold H, raise reversed, rest R] × N parses for any N in [1, 10^4] and H, R in (0, 3600]
    s, and its RMS is the hand formula sqrt((∫τ²_out + H·τ_hold² + ∫τ²_back)/(T_out + H + T_back + R)) whatever
    N (every period is the same); its peak is the strokes' peak."""
    from exo_opt.actuators.select import JointMotion, joint_requirement
    from exo_opt.actuators.session import session_basis
    from exo_opt.design import load_design

    s = _strokes()
    folder = tmp_path_factory.mktemp("ses")
    p = planar_design(folder, f'[[sessions]]\nname = "s"\nrepeat = {repeat}\nsteps = [{{ motion = "raise" }}, '
                              f'{{ hold_s = {hold!r} }}, {{ motion = "raise", reversed = true }}, '
                              f'{{ rest_s = {rest!r} }}]\n')
    d = load_design(p)
    (spec,) = d.sessions
    assert spec.repeat == repeat
    b = session_basis(d, spec, 101)
    masses = {a.label: 0.5 for a in d.actuators}
    for label in ("shoulder", "elbow"):
        j = next(x.joint_index for x in b.sites if x.label == label)
        out, back = s["out"].torques(masses)[:, j], s["back"].torques(masses)[:, j]
        t_out, t_back = s["out"].traj.t, s["back"].traj.t
        period = t_out[-1] + hold + t_back[-1] + rest
        hand = math.sqrt((_isq(t_out, out) + hold * out[-1] ** 2 + _isq(t_back, back)) / period)
        tau = b.torques(masses)[:, j]
        req = joint_requirement(label, [JointMotion("s", b.traj.t, tau, b.traj.v[:, j], b.traj.a[:, j])])
        assert b.traj.t[-1] == pytest.approx(period, rel=1e-9)
        assert req.rms_torque == pytest.approx(hand, rel=1e-6)
        assert req.peak_torque == pytest.approx(max(np.abs(out).max(), np.abs(back).max()), rel=1e-9)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(repeat=st.one_of(st.integers(-10**12, 0), st.integers(10_001, 10**400), st.floats(allow_nan=True)),
       hold=st.one_of(st.floats(max_value=0.0), st.floats(min_value=3600.0, exclude_min=True),
                      st.just(float("nan"))))
def test_repeat_or_hold_out_of_range_refused_naming_the_key(tmp_path_factory, repeat, hold):
    """A repeat outside [1, 10^4] (or not a whole number) or a hold outside (0, 3600] s is refused naming
    the session key, never a traceback (TOML integers beyond 64 bits included)."""
    from exo_opt.design import load_design

    folder = tmp_path_factory.mktemp("bad")
    rep = repr(repeat) if isinstance(repeat, int) else _toml(repeat)
    for extra, key in ((f'repeat = {rep}\nsteps = [{{ motion = "raise" }}, {{ rest_s = 1.0 }}]', "repeat"),
                       (f'steps = [{{ motion = "raise" }}, {{ hold_s = {_toml(hold)} }}]', "hold_s")):
        p = planar_design(folder, f'[[sessions]]\nname = "s"\n{extra}\n')
        with pytest.raises(ExoOptError) as e:
            load_design(p)
        assert key in str(e.value), str(e.value)


# ------------------------------------------------------------------ property tests: the spring keys

_SPRING = ('[[springs]]\nkind = "zfl"\njoint = "shoulder"\nstiffness_N_per_mm = {k}\nparent_point_m = [0, 0, {p}]\n'
           'child_point_m = [0.2, 0, 0]\n')


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(k=st.one_of(st.floats(0, 1e4), st.floats(allow_nan=True, allow_infinity=True)),
       p=st.one_of(st.floats(-0.5, 0.5), st.floats(allow_nan=True, allow_infinity=True)))
def test_spring_stiffness_and_attachment_accepted_within_bounds_refused_outside_naming_the_key(
        tmp_path_factory, k, p):
    """stiffness_N_per_mm in [0, 1e4] is accepted (and kept, in N/m); outside, NaN and inf are refused naming
    stiffness_N_per_mm; an attachment point beyond the design's offset bound (1 km away, inf) is refused
    naming parent_point_m."""
    from exo_opt.design import MAX_OFFSET_M, load_design

    folder = tmp_path_factory.mktemp("spr")
    path = planar_design(folder, _SPRING.format(k=_toml(k), p=_toml(p)))
    k_ok = math.isfinite(k) and 0 <= k <= 1e4
    p_ok = math.isfinite(p) and abs(p) <= MAX_OFFSET_M
    if k_ok and p_ok:
        d = load_design(path)
        (sp,) = d.springs
        assert sp.stiffness == pytest.approx(k * 1e3, rel=1e-12, abs=1e-300)
        assert sp.parent_point_m[2] == pytest.approx(p, rel=1e-12, abs=1e-300)
        return
    with pytest.raises(ExoOptError) as e:
        load_design(path)
    assert ("stiffness_N_per_mm" if not k_ok else "parent_point_m") in str(e.value), str(e.value)


# ------------------------------------------------------------------ found by the hostile table (each before its fix)

def test_hostile_recorded_motion_file_that_is_a_symlink_loop_is_one_line(tmp_path):
    """Hostile table: [[motions]] file = a symlink loop gave `RuntimeError: Symlink loop` (a traceback)."""
    os.symlink(tmp_path / "b.mot", tmp_path / "a.mot")
    os.symlink(tmp_path / "a.mot", tmp_path / "b.mot")
    p = planar_design(tmp_path, '[[motions]]\nname = "rec"\nfile = "a.mot"\ncolumns = { shoulder = "x" }\n')
    one_line_refusal(exo("torques", p, "--motion", "rec"), "symlink loop", "a.mot")


@pytest.mark.parametrize("out", ["", ".", "mine"])
def test_hostile_report_out_onto_a_folder_that_is_not_a_report_keeps_its_files(tmp_path, out):
    """Hostile table: `report DESIGN --out mine` (a folder of the user's) and `--out ''` / `--out .` (the current
    folder) replaced the whole folder with the report, deleting every file in it (the design itself included).
    An existing folder that is neither empty nor a report is refused before computing; nothing is touched."""
    p = planar_design(tmp_path / "work")
    (tmp_path / "work" / "mine").mkdir()
    (tmp_path / "work" / "mine" / "precious.txt").write_text("keep")
    before = sorted(x.name for x in (tmp_path / "work").rglob("*"))
    one_line_refusal(exo("report", p.name, "--out", out, cwd=tmp_path / "work"), "not", "report")
    assert sorted(x.name for x in (tmp_path / "work").rglob("*")) == before
