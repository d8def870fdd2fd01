"""Hostile catalog values (hypothesis, bounded): a clear ExoOptError, or a catalog whose every check is sane.

Never a traceback, an overflow, a NaN margin, or a feasible drive with a failing check.
"""

import re
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import Drive, DriveAssumptions, drive_arrays
from exo_opt.actuators.select import MARGIN_CHECKS, MARGIN_TOL, JointMotion, evaluate, joint_requirement, select_drive
from exo_opt.errors import ExoOptError

from test_catalog import COMPACT, MINIMAL

PLAUSIBLE = st.floats(1e-3, 1e3).map(repr)  # values that load, so the drive model meets odd combinations
HOSTILE_CELLS = st.one_of(
    PLAUSIBLE, PLAUSIBLE,
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", "unspecified", "0", "-0", "-1", "1e400", "1e308", "5e-324", "heavy", "1/0", "14976/175",
                     "0x10", "nan", "inf", "-inf", "1e-300", "300", "-273.15", "-274"]),
)
HOSTILE_TOML = st.one_of(
    PLAUSIBLE, PLAUSIBLE,
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["0", "-1", "1e400", '"1e400"', "true", "[]", "{}", '"heavy"', "1e308", "-0.0", "9" * 40,
                     '"3/2"', '"1/0"']),
)

T = np.linspace(0, 1, 41)
REQ = joint_requirement("j", [JointMotion("m", T, 0.5 + 0.3 * np.sin(6 * T), 2 * np.cos(6 * T), -12 * np.sin(6 * T))])


def _check_catalog_behaviour(path):
    try:
        cat = load_catalog(path)
    except ExoOptError as exc:
        assert str(path.name) in str(exc)  # every refusal names the file
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow / invalid-value warning anywhere below
        for assumptions in (DriveAssumptions(), DriveAssumptions(supply_V=12.0, peak_current_A=3.0, max_winding_C=60.0)):
            try:
                drives = drive_arrays(cat, assumptions=assumptions, exclude_unknown=False)
            except ExoOptError:
                continue  # no pair can be formed: a clear refusal
            for prune in (False, True):
                ev = evaluate(drives, REQ, prune=prune)
                for c in MARGIN_CHECKS:
                    assert not np.isnan(ev.margins[c]).any(), c
                ok = ev.feasible(False)
                for c in MARGIN_CHECKS:
                    assert (ev.margins[c][ok] >= -MARGIN_TOL).all()
                assert (ev.peak_required[ok] <= ev.peak_available[ok] * (1 + 1e-6)).all()
            try:
                s = select_drive(drives, REQ, strict=False)
                assert s.best.feasible and np.isfinite(s.best.margin)
            except ExoOptError as exc:
                assert "joint 'j'" in str(exc)


def _numeric_cells(text):
    """(start, end) spans of the numeric cells of the compact tables (not ids, sources, types)."""
    spans = []
    for table in re.finditer(r"csv = '''\n(.*?)'''", text, re.S):
        lines = table.group(1).splitlines()
        header = lines[0].split(",")
        numeric = [i for i, h in enumerate(header) if "[" in h]
        pos = table.start(1) + len(lines[0]) + 1
        for line in lines[1:]:
            cells, start = [], pos
            for cell in line.split(","):
                cells.append((start, start + len(cell)))
                start += len(cell) + 1
            spans += [cells[i] for i in numeric if i < len(cells)]
            pos += len(line) + 1
    return spans


SPANS = _numeric_cells(COMPACT)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(SPANS) - 1), HOSTILE_CELLS), min_size=1, max_size=4))
def test_hostile_compact_cells(tmp_path, edits):
    text = COMPACT
    for k, value in sorted(dict(edits).items(), reverse=True):  # right to left keeps earlier spans valid
        a, b = SPANS[k]
        text = text[:a] + value.replace(",", ";") + text[b:]
    path = tmp_path / "hostile.toml"
    path.write_text(text)
    _check_catalog_behaviour(path)


FIELD_LINES = [m.group(1) for m in re.finditer(r"^(\w+) = \{ value = [^,]+, unit", MINIMAL, re.M)]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(FIELD_LINES) - 1), HOSTILE_TOML), min_size=1, max_size=3))
def test_hostile_row_values(tmp_path, edits):
    text = MINIMAL
    for k, value in dict(edits).items():
        name = FIELD_LINES[k]
        text = re.sub(rf"^{name} = \{{ value = [^,]+,", f"{name} = {{ value = {value},", text, count=1, flags=re.M)
    path = tmp_path / "hostile_rows.toml"
    path.write_text(text)
    _check_catalog_behaviour(path)


ASSUMPTIONS = st.builds(
    DriveAssumptions,
    # the declared ranges (exo_opt.actuators.drive): a winding maximum above -40 °C, the ambient in [-40, 85] °C
    max_winding_C=st.one_of(st.none(), st.floats(-40.0, 300.0, exclude_min=True)),
    peak_current_A=st.one_of(st.none(), st.floats(1e-3, 1e3)),
    peak_current_multiple=st.floats(1.0, 20.0),
    supply_V=st.one_of(st.none(), st.floats(0.05, 100.0)),
)


@settings(max_examples=40, deadline=None)
@given(ASSUMPTIONS, st.floats(0.0, 50.0), st.floats(0.0, 20.0), st.floats(-40.0, 85.0), st.integers(0, 10**6))
def test_hostile_assumptions_and_demands_on_real_drives(assumptions, torque, speed, ambient, seed):
    # 300 MGDB drives under any valid assumptions and a random demand: exact, consistent, never NaN
    cat = _mgdb()
    rng = np.random.default_rng(seed)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mi, gi = cat.pairs()
        pick = np.sort(rng.choice(len(mi), 300, replace=False))
        drives = drive_arrays([Drive(cat.motors[mi[k]], cat.gearheads[gi[k]], assumptions) for k in pick],
                              assumptions=assumptions)
        t = np.linspace(0, 1, 31)
        req = joint_requirement("j", [JointMotion("m", t, torque * np.cos(3 * t), speed * np.sin(3 * t),
                                                  3 * speed * np.cos(3 * t))])
        full, pruned = evaluate(drives, req, ambient), evaluate(drives, req, ambient, prune=True)
        for c in MARGIN_CHECKS:
            assert not np.isnan(full.margins[c]).any() and not np.isnan(pruned.margins[c]).any()
        ok = full.feasible(False)
        assert np.array_equal(ok, pruned.feasible(False))
        assert np.allclose(full.margin[ok], pruned.margin[ok], rtol=0, atol=1e-12)  # the same sums, other blocks
        assert all((full.margins[c][ok] >= -MARGIN_TOL).all() for c in MARGIN_CHECKS)
        assert (drives.peak_torque >= 0).all() and (drives.continuous_torque >= 0).all()


_CACHE = {}


def _mgdb():
    if "cat" not in _CACHE:
        from exo_opt.actuators.catalog import MGDB_CATALOG

        _CACHE["cat"] = load_catalog(MGDB_CATALOG)
    return _CACHE["cat"]
