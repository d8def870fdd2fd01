"""select_for's compiled lightest-first search (exo_opt._rnea_numba.first_feasible) and the scalar selection of the
mass level it finds (sizing._select_group), issue 24: the same drive as the numpy block search for every
requirement, from one any drive meets to one none does (the same refusal), with and without constraints; every
drive the kernel calls infeasible is infeasible for select.evaluate; the scalar selection is select_drive's record
of the same drives bit for bit (types included)."""

import dataclasses
import math
import struct

import numpy as np
import pytest

from exo_opt.actuators import sizing
from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import DriveConstraints, drive_arrays
from exo_opt.actuators.select import JointMotion, _resolve, evaluate, joint_requirement
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.errors import ExoOptError

LINE_FIELDS = {".line_usage", ".margins[speed_torque_line]", ".margin"}  # the line check's exact pass is a BLAS
# product whose last bits depend on which rows are passed together (the blocks pass more rows than the level)


def differences(x, y, path=""):
    """Paths where x and y differ in type or bits (floats compared as their 8 bytes)."""
    if type(x) is not type(y):
        return [f"{path}: type {type(x).__name__} vs {type(y).__name__}"]
    if dataclasses.is_dataclass(x):
        return [d for f in dataclasses.fields(x) for d in differences(getattr(x, f.name), getattr(y, f.name),
                                                                     f"{path}.{f.name}")]
    if isinstance(x, dict):
        if list(x) != list(y):
            return [f"{path}: keys"]
        return [d for k in x for d in differences(x[k], y[k], f"{path}[{k}]")]
    if isinstance(x, (tuple, list)):
        if len(x) != len(y):
            return [f"{path}: length"]
        return [d for i, (a, b) in enumerate(zip(x, y)) for d in differences(a, b, f"{path}[{i}]")]
    if isinstance(x, float):
        return [] if struct.pack("d", x) == struct.pack("d", y) else [f"{path}: {x!r} vs {y!r}"]
    return [] if x == y else [f"{path}: {x!r} vs {y!r}"]


@pytest.fixture(scope="module")
def drives():
    return drive_arrays(load_catalog())


@pytest.fixture(scope="module")
def requirements():
    """Each glowinski9 joint's drives-alone requirement (51 samples per motion), torques and speeds scaled from a
    twentieth (many drives fit) to 30x (none does): the lightest feasible drive moves through the catalog."""
    design = g9.design()
    bases = sizing.build_bases(design, list(design.motions), 51)
    rng = np.random.default_rng(7)
    out = []
    for axis in sizing.sizing_order(bases):
        j = sizing._site(bases, axis).joint_index
        joint = sizing._site(bases, axis).joint
        for s_tau in np.geomspace(0.05, 30.0, 9):
            s_v = float(rng.uniform(0.3, 3.0))
            out.append(joint_requirement(joint, [JointMotion(b.motion, b.traj.t, s_tau * b.base[:, j],
                                                             s_v * b.traj.v[:, j], s_v * s_v * b.traj.a[:, j])
                                                 for b in bases]))
    return out


def _blocks_only(drives, req, cons):
    """select_for as it was: the numpy blocks (the kernel's search switched off)."""
    kept = sizing._first_feasible
    sizing._first_feasible = lambda *a: None
    try:
        return sizing.select_for(drives, req, constraints=cons, count=False)
    finally:
        sizing._first_feasible = kept


@pytest.mark.parametrize("max_ratio", [None, 50.0])
def test_the_compiled_search_makes_the_blocks_choice(drives, requirements, max_ratio):
    cons = None if max_ratio is None else DriveConstraints(max_ratio=max_ratio)
    used = refused = 0
    for req in requirements:
        try:
            old = _blocks_only(drives, req, cons)
        except ExoOptError as exc:
            with pytest.raises(ExoOptError) as new:
                sizing.select_for(drives, req, constraints=cons, count=False)
            assert str(new.value) == str(exc)  # the same refusal, naming the joint, the check and the shortfall
            refused += 1
            continue
        new = sizing.select_for(drives, req, constraints=cons, count=False)
        assert new.best.index == old.best.index and new.best.drive_id == old.best.drive_id, req.joint
        for d in differences(new, old):
            field = d.split(":")[0].replace(".best", "").replace(".candidates[0]", "")
            assert field in LINE_FIELDS, d
            a, b = (float(x) for x in d.split(": ")[1].split(" vs "))
            assert abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1.0), d
        view = sizing._sorted_view(drives, _resolve(cons, req.joint), True)
        peak, rms = sizing.requirement_lower_bounds(req)
        slack = 1.0 - 2.0 * sizing.MARGIN_TOL
        used += sizing._first_feasible(view, req, peak * slack, rms * slack, req.peak_speed * slack,
                                       req.rms_speed * slack, 25.0, True) is not None
    assert refused >= 1 and used >= len(requirements) // 2, (refused, used)  # both paths exercised


def test_what_the_kernel_rules_out_evaluate_rules_out(drives, requirements):
    """Every drive lighter than the level found, and every drive of the level the kernel drops, is infeasible for
    select.evaluate; the level holds a feasible drive."""
    from exo_opt.rnea import compiled_kernel

    assert compiled_kernel("first_feasible") is not None  # numba is a core dependency
    view = sizing._sorted_view(drives, None, True)
    found = 0
    for req in requirements:
        peak, rms = sizing.requirement_lower_bounds(req)
        slack = 1.0 - 2.0 * sizing.MARGIN_TOL
        th = (peak * slack, rms * slack, req.peak_speed * slack, req.rms_speed * slack)
        group = sizing._first_feasible(view, req, *th, 25.0, True)
        if group is None:
            continue
        found += 1
        pos = np.searchsorted(view.mass, drives.mass[group[0]], side="left")  # the level's first position
        lighter = view.index[:pos]
        ev = evaluate(drives.subset(lighter), req, prune=True) if len(lighter) else None
        assert ev is None or not ev.feasible(True).any(), req.joint
        level = view.index[(view.mass == drives.mass[group[0]])]
        dropped = np.setdiff1d(level, group)
        if len(dropped):
            assert not evaluate(drives.subset(dropped), req, prune=True).feasible(True).any(), req.joint
        assert evaluate(drives.subset(group), req, prune=True).feasible(True).any(), req.joint
    assert found >= len(requirements) // 2


def test_the_scalar_selection_is_select_drives_record(drives, requirements):
    """_select_group on the level's drives: select_drive's Selection of the same drives (via _select_subset), every
    float the same bits and type."""
    for max_ratio in (None, 50.0):
        cons = None if max_ratio is None else DriveConstraints(max_ratio=max_ratio)
        view = sizing._sorted_view(drives, _resolve(cons, "*"), True)
        checked = 0
        for req in requirements:
            peak, rms = sizing.requirement_lower_bounds(req)
            slack = 1.0 - 2.0 * sizing.MARGIN_TOL
            group = sizing._first_feasible(view, req, peak * slack, rms * slack, req.peak_speed * slack,
                                           req.rms_speed * slack, 25.0, True)
            if group is None:
                continue
            got = sizing._select_group(drives, group, req, 25.0, True, cons, view.excluded)
            ref = sizing._select_subset(drives, group, req, 1, 25.0, True, cons, view.excluded)
            assert (got is None) == (ref is None)
            if ref is not None:
                assert differences(got, dataclasses.replace(ref, n_feasible=None)) == [], req.joint
                checked += 1
        assert checked >= 10


def test_capability_requirements_take_numpy_evaluate(drives, requirements):
    """A requirement with a holding torque or a minimum speed is not judged by the kernel (its margins are
    evaluate's own): the numpy blocks decide, as before."""
    req = dataclasses.replace(requirements[0], min_speed=0.5, hold_torque=0.01)
    view = sizing._sorted_view(drives, None, True)
    assert sizing._first_feasible(view, req, 0.0, 0.0, 0.0, 0.0, 25.0, True) is None
    assert sizing._select_group(drives, view.index[:3], req, 25.0, True, None, {}) is None
    assert math.isfinite(sizing.select_for(drives, req, count=False).best.margin)
