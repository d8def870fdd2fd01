"""Hostile files at every file reader (issue 12): design, motion, parts, catalog, drives, sweep config, trajectory, springs.

Each property starts from a valid document, replaces one value anywhere in it (or deletes a key, or adds
an unknown one) by garbage: NaN, ±inf, huge and tiny numbers, booleans (never numbers), strings, nested
lists and tables. The reader either accepts the document, and then every number it returns is finite,
or raises ExoOptError naming the file and the key it refused; any other exception fails the test.
"""

from __future__ import annotations

import copy
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt.errors import ExoOptError

REPO = Path(__file__).resolve().parents[1]
PLANAR_DIR = REPO / "examples" / "planar_arm"
SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
DELETE = object()  # a mutation that removes the key


# ----------------------------------------------------------------------------- documents and their mutations


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def dumps_toml(doc: dict) -> str:
    """Every top-level key as one inline value: TOML with NaN / inf where a test wants them."""
    return "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in doc.items())


def dumps_json(doc) -> str:
    return json.dumps(doc, allow_nan=True)  # NaN / Infinity literals: the strict reader must refuse them


def leaf_paths(doc, path=()):
    """Key paths of every value in a document (tables and arrays walked)."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield path + (k,)
            yield from leaf_paths(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield path + (i,)
            yield from leaf_paths(v, path + (i,))


def mutate(doc, path, value):
    out = copy.deepcopy(doc)
    node = out
    for k in path[:-1]:
        node = node[k]
    if value is DELETE:
        if isinstance(node, dict):
            del node[path[-1]]
        else:
            node.pop(path[-1])
    else:
        node[path[-1]] = value
    return out


SCALARS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320, 0, 0.0, -1, -1e9, 10**20, True, False, "",
                     "nan", "1e400", "heavy", "../../etc/passwd"]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-10**19, max_value=10**19),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=12),
)
GARBAGE = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.from_regex(r"[a-z_]{1,8}", fullmatch=True), inner, max_size=3)),
    max_leaves=6)


def mutations(doc):
    """(path, value): a garbage value at any path, a deletion, or an unknown key in any table."""
    paths = list(leaf_paths(doc))
    tables = [()] + [p for p in paths if isinstance(_at(doc, p), dict)]
    return st.one_of(
        st.tuples(st.sampled_from(paths), GARBAGE),
        st.tuples(st.sampled_from(paths), st.just(DELETE)),
        st.tuples(st.sampled_from(tables).map(lambda p: p + ("not_a_key_xyz",)), SCALARS),
    )


def _at(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def non_finite(obj, seen=None, depth=0) -> list:
    """NaN / inf numbers anywhere in a parsed result (dataclasses, dicts, lists, numpy arrays)."""
    seen = seen if seen is not None else set()
    if depth > 8 or id(obj) in seen:
        return []
    seen.add(id(obj))
    if isinstance(obj, (bool, str, bytes)) or obj is None:
        return []
    if isinstance(obj, (int, float, np.floating, np.integer)):
        return [] if math.isfinite(float(obj)) else [obj]
    if isinstance(obj, np.ndarray):
        return [] if obj.dtype.kind not in "fc" or np.all(np.isfinite(obj)) else ["array"]
    if isinstance(obj, dict):
        return [x for v in obj.values() for x in non_finite(v, seen, depth + 1)]
    if isinstance(obj, (list, tuple)):
        return [x for v in obj for x in non_finite(v, seen, depth + 1)]
    if hasattr(obj, "__dataclass_fields__"):
        return [x for f in obj.__dataclass_fields__ for x in non_finite(getattr(obj, f), seen, depth + 1)]
    return []


def refused_or_finite(read, path: Path, key_path, value):
    """Call the reader; a refusal must be an ExoOptError naming the file (and the key, where one was changed)."""
    try:
        result = read(path)
    except ExoOptError as exc:
        text = str(exc)
        assert "\n" not in text.strip(), text
        assert path.name in text, (path.name, text)
        key = next((k for k in reversed(key_path) if isinstance(k, str)), None)
        if key is not None and value is not DELETE and key != "not_a_key_xyz":
            # the key it refused is named; or the garbage broke the file's syntax (which it says)
            assert key in text or "TOML" in text or "JSON" in text or any(
                str(k) in text for k in key_path if isinstance(k, str)), (key_path, text)
        return None
    bad = non_finite(result)
    assert bad == [], f"{path.name} accepted with {key_path} = {value!r} and gave non-finite {bad[:3]}"
    return result


def hostile(data, doc, path: Path, read):
    """Draw one mutation of `doc`, write it to `path` (JSON or TOML by suffix), read it: refused_or_finite."""
    key_path, value = data.draw(mutations(doc))
    bad = mutate(doc, key_path, value)
    path.write_text(dumps_json(bad) if path.suffix == ".json" else dumps_toml(bad))
    return refused_or_finite(read, path, key_path, value)


# ----------------------------------------------------------------------------- the readers

DESIGN = {
    "design": {"name": "planar_arm", "description": "2-link arm"},
    "model": {"file": "planar_arm.urdf", "weld": ["base_link"]},
    "limits": {"max_velocity_rad_s": 3.0},
    "actuators": [{"joint": "shoulder", "site": "base_link", "mass_kg": 0.8}, {"joint": "elbow", "mass_kg": 0.4}],
    "motions": [{"name": "raise", "duration_s": 1.5, "start_deg": {"shoulder": -90, "elbow": 0},
                 "end_deg": {"shoulder": 0, "elbow": 90}},
                {"name": "reach", "start_deg": {"shoulder": -30, "elbow": 90}, "end_deg": {"shoulder": 20, "elbow": 10},
                 "timing": "toppra", "max_acceleration_rad_s2": 6.0}],
    "payload": {"body": "lower_link", "mass_kg": 1.0, "offset_m": [0.25, 0, 0]},
}


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    folder = tmp_path_factory.mktemp("planar")
    shutil.copy(PLANAR_DIR / "planar_arm.urdf", folder)
    return folder


@pytest.fixture(scope="module")
def planar_design(planar):
    from exo_opt.design import load_design

    path = planar / "design.toml"
    path.write_text(dumps_toml(DESIGN))
    return load_design(path)


def test_the_documents_are_valid(planar, planar_design):
    """The starting points parse: a refusal in the properties below is the mutation's doing."""
    assert planar_design.name == "planar_arm" and len(planar_design.motions) == 2


@SETTINGS
@given(data=st.data())
def test_design_files(planar, data):
    from exo_opt.design import load_design

    design = hostile(data, DESIGN, planar / "hostile_design.toml", load_design)
    if design is not None:
        for a in design.actuators:
            assert 0 <= a.mass_kg <= 500
        for m in design.motions:
            assert m.duration_s is None or 1e-3 <= m.duration_s <= 3600


MOTION = {"start_deg": {"shoulder": -90, "elbow": 0}, "end_deg": {"shoulder": 0, "elbow": 90}, "duration_s": 1.5,
          "timing": "cosine"}


@SETTINGS
@given(data=st.data(), form=st.sampled_from(["json", "toml"]))
def test_motion_files(planar, planar_design, data, form):
    from exo_opt.design import motion_from_file

    m = hostile(data, MOTION, planar / f"hostile_motion.{form}", lambda p: motion_from_file(p, planar_design))
    if m is not None:
        lo, hi = planar_design.plant().lower, planar_design.plant().upper
        for side in (m.start, m.end):
            for j, x in side.items():
                k = planar_design.plant().joint_index(j)
                assert lo[k] - 1e-9 <= x <= hi[k] + 1e-9


PARTS = {"upper_link": {"mass_kg": 2.0, "com_m": [0.15, 0, 0], "inertia_kg_m2": [0.001, 0.015, 0.015]},
         "lower_link": {"mass_kg": 1.2}}


@SETTINGS
@given(data=st.data())
def test_parts_files(planar, planar_design, data):
    from exo_opt.pipeline import apply_part_overrides, load_parts_file

    plant = planar_design.plant()

    def read(p):
        overrides = load_parts_file(p)
        context = plant.new_context()
        apply_part_overrides(plant.plant, context, overrides, source=f"parts file {p}")
        return [plant.plant.GetBodyByName(b).CalcSpatialInertiaInBodyFrame(context) for b in overrides]

    for M in hostile(data, PARTS, planar / "hostile_parts.json", read) or ():
        assert M.IsPhysicallyValid() and 0 < M.get_mass() <= 500 and np.linalg.norm(M.get_com()) <= 2.0


CATALOG_TEXT = (REPO / "tests" / "test_catalog.py").read_text().split('MINIMAL = """', 1)[1].split('"""', 1)[0]


@pytest.fixture(scope="module")
def catalog_doc():
    import tomllib

    return tomllib.loads(CATALOG_TEXT)


@SETTINGS
@given(data=st.data())
def test_catalog_files(tmp_path, catalog_doc, data):
    from exo_opt.actuators.catalog import load_catalog

    cat = hostile(data, catalog_doc, tmp_path / "hostile_catalog.toml", load_catalog)
    if cat is not None:
        for m in cat.motors:
            if m.max_winding_temperature is not None:
                assert -273.15 < m.max_winding_temperature <= 300
            for name in ("thermal_resistance_winding_housing", "thermal_resistance_housing_ambient"):
                assert getattr(m, name) is None or getattr(m, name) > 0
            if m.nominal_speed is not None and m.no_load_speed is not None:
                assert m.nominal_speed <= m.no_load_speed


@SETTINGS
@given(data=st.data())
def test_drives_files(planar, planar_design, data):
    from exo_opt.actuators.drives_file import load_drives_file

    (planar / "cat.toml").write_text(CATALOG_TEXT)
    doc = {"catalog": "cat.toml", "shoulder": {"motor": "M1", "gearhead": "G1"}, "elbow": {"motor": "M1", "gearhead": "G1"}}
    hostile(data, doc, planar / "hostile_drives.toml", lambda p: load_drives_file(p, planar_design))


SWEEP = {"sweep": {"task": "springs", "model": "ntu4", "fixed": {"payload_kg": 2.0},
                   "grid": {"tbw_kg": [60.0, 80.0]},
                   "random": {"n": 2, "seed": 1, "forearm_mm": {"uniform": [300.0, 380.0]}}}}


@SETTINGS
@given(data=st.data())
def test_sweep_configs(tmp_path, data):
    from exo_opt.devices import plan_for

    plan = hostile(data, SWEEP, tmp_path / "hostile_sweep.toml", plan_for)
    if plan is not None:
        assert 1 <= len(plan.points) <= 1_000_000


TRAJECTORY = {"joints": ["shoulder", "elbow"], "t": [0.0, 0.5, 1.0], "q": [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]]}


@SETTINGS
@given(data=st.data())
def test_trajectory_files(tmp_path, data):
    from exo_opt.runs import read_trajectory

    out = hostile(data, TRAJECTORY, tmp_path / "hostile_trajectory.json", read_trajectory)
    if out is not None:
        _, t, q = out
        assert np.all(np.diff(t) > 0) and q.shape == (t.size, 2)


@SETTINGS
@given(rows=st.lists(st.tuples(st.text(alphabet="abcK123 ", max_size=6), SCALARS.map(str)), min_size=1, max_size=4))
def test_spring_catalogs(tmp_path, rows):
    from exo_opt.devices.ntu4.spring_catalog import load_catalog

    path = tmp_path / "hostile_springs.csv"
    path.write_text("name,rate_N_per_mm\n" + "".join(f"{n},{r}\n" for n, r in rows))
    springs = refused_or_finite(load_catalog, path, (), None)
    for s in springs or ():
        assert math.isfinite(s.rate) and s.rate > 0 and s.name.strip()


@pytest.mark.parametrize("text", ["", "\x00\xff", "[[[", "a = 1\na = 2", "x = nan", '"\\ud800" = 1', "key = 1e400"])
def test_broken_syntax_is_one_error_naming_the_file(planar, planar_design, text):
    """Bytes that are not TOML / JSON at all, given to every reader: one ExoOptError naming the file."""
    from exo_opt.actuators.catalog import load_catalog
    from exo_opt.runs import read_trajectory
    from exo_opt.devices import plan_for
    from exo_opt.design import load_design, motion_from_file
    from exo_opt.actuators.drives_file import load_drives_file
    from exo_opt.pipeline import load_parts_file

    readers = {"d.toml": load_design, "m.toml": lambda p: motion_from_file(p, planar_design),
               "m.json": lambda p: motion_from_file(p, planar_design), "p.json": load_parts_file,
               "c.toml": load_catalog, "dr.toml": lambda p: load_drives_file(p, planar_design), "s.toml": plan_for,
               "t.json": read_trajectory}
    for name, read in readers.items():
        path = planar / f"broken_{name}"
        path.write_bytes(text.encode("utf-8", "surrogatepass"))
        with pytest.raises(ExoOptError) as info:
            read(path)
        assert path.name in str(info.value), str(info.value)


def numeric_paths(doc):
    return [p for p in leaf_paths(doc) if isinstance(_at(doc, p), (int, float)) and not isinstance(_at(doc, p), bool)]


def test_booleans_are_not_numbers_in_any_file(planar, planar_design, catalog_doc, tmp_path):
    """Every number of every document, replaced by true: refused, naming the file (JSON and TOML alike)."""
    from exo_opt.actuators.catalog import load_catalog
    from exo_opt.runs import read_trajectory
    from exo_opt.devices import plan_for
    from exo_opt.design import load_design, motion_from_file
    from exo_opt.pipeline import apply_part_overrides, load_parts_file

    plant = planar_design.plant()

    def parts(p):
        apply_part_overrides(plant.plant, plant.new_context(), load_parts_file(p), source=f"parts file {p}")

    cases = [(DESIGN, "toml", load_design, planar), (MOTION, "json", lambda p: motion_from_file(p, planar_design), planar),
             (MOTION, "toml", lambda p: motion_from_file(p, planar_design), planar), (PARTS, "json", parts, planar),
             (catalog_doc, "toml", load_catalog, tmp_path), (SWEEP, "toml", plan_for, tmp_path),
             (TRAJECTORY, "json", read_trajectory, tmp_path)]
    checked = 0
    for doc, form, read, folder in cases:
        for key_path in numeric_paths(doc):
            bad = mutate(doc, key_path, True)
            path = folder / f"bool_{checked}.{form}"
            path.write_text(dumps_json(bad) if form == "json" else dumps_toml(bad))
            with pytest.raises(ExoOptError) as info:
                read(path)
            assert path.name in str(info.value), (key_path, str(info.value))
            checked += 1
    assert checked > 60
