"""Review of issue 24's compiled selection (sizing._first_feasible + _select_group) on the edge cases the main test
(test_select_first_feasible.py) does not reach: a user's own catalogs of 1-3 drives, a catalog built around one mass
level of tied drives, a joint that needs no torque (tau = 0) and one that does not move (v = a = 0), ambient
temperatures from -40 to 99 degC (int and float) and a ratio constraint. In each, select_for(count=False) chooses
the drive (or refuses with the message) that the numpy blocks and select.select_drive choose."""

import numpy as np
import pytest

from exo_opt.actuators import sizing
from exo_opt.actuators.catalog import load_catalog
from exo_opt.actuators.drive import DriveConstraints, drive_arrays
from exo_opt.actuators.select import JointMotion, joint_requirement, select_drive
from exo_opt.devices.glowinski9 import model as g9
from exo_opt.errors import ExoOptError


@pytest.fixture(scope="module")
def setup():
    design = g9.design()
    return drive_arrays(load_catalog()), sizing.build_bases(design, list(design.motions), 51)


def _choice(fn):
    try:
        return fn().best.index, None
    except ExoOptError as exc:
        return None, str(exc)


def _three_ways(drives, req, ambient, cons):
    kept = sizing._first_feasible
    sizing._first_feasible = lambda *a: None
    try:
        blocks = _choice(lambda: sizing.select_for(drives, req, ambient_C=ambient, constraints=cons, count=False))
    finally:
        sizing._first_feasible = kept
    new = _choice(lambda: sizing.select_for(drives, req, ambient_C=ambient, constraints=cons, count=False))
    ref = _choice(lambda: select_drive(drives, req, ambient_C=ambient, constraints=cons))
    return new, blocks, ref


def test_edge_catalogs_and_requirements_choose_as_select_drive(setup, monkeypatch):
    drives, bases = setup
    rng = np.random.default_rng(1)
    axes = sizing.sizing_order(bases)
    kinds = ("full", "zero torque", "at rest", "1-3 drives", "tied masses")
    chosen = refused = 0
    used = []
    real = sizing._first_feasible

    def counting(*args):
        out = real(*args)
        used.append(out is not None)
        return out

    monkeypatch.setattr(sizing, "_first_feasible", counting)  # _three_ways switches it off and back on
    for trial in range(40):
        axis, kind = axes[trial % len(axes)], kinds[trial % len(kinds)]
        site = sizing._site(bases, axis)
        j = site.joint_index
        s_tau, s_v = float(np.exp(rng.uniform(np.log(0.02), np.log(20.0)))), float(rng.uniform(0.2, 3.0))
        motions = []
        for b in bases:
            tau = np.zeros(len(b.traj.t)) if kind == "zero torque" else s_tau * b.base[:, j]
            v, a = s_v * b.traj.v[:, j], s_v * s_v * b.traj.a[:, j]
            if kind == "at rest":
                v, a = np.zeros_like(v), np.zeros_like(a)
            motions.append(JointMotion(b.motion, b.traj.t, tau, v, a))
        req = joint_requirement(site.joint, motions)
        d = drives
        if kind == "1-3 drives":
            d = drives.subset(rng.choice(len(drives.mass), size=int(rng.integers(1, 4)), replace=False))
        elif kind == "tied masses":
            level = np.flatnonzero(drives.mass == drives.mass[rng.integers(len(drives.mass))])
            d = drives.subset(np.unique(np.r_[level, rng.choice(len(drives.mass), size=20, replace=False)]))
        ambient = [-40.0, 0.0, 25.0, 60.0, 99.0, 37][trial % 6]
        cons = DriveConstraints(max_ratio=float(rng.uniform(10, 200))) if trial % 3 == 0 else None
        new, blocks, ref = _three_ways(d, req, ambient, cons)
        assert new == blocks == ref, (trial, kind, axis, s_tau, ambient)
        chosen += new[0] is not None
        refused += new[0] is None
    assert chosen >= 10 and refused >= 3, (chosen, refused)  # both outcomes exercised
    assert sum(used) >= 10, used  # and the compiled search decided, not only its numpy fallback
