"""BONES force capability and design study (seed 003, Sect. 4.5): polytope identities and seed figures."""

import numpy as np
import pytest

from exo_opt.devices.bones.model import DEFAULT_GEOMETRY as G
from exo_opt.devices.bones import kinematics as kin
from exo_opt.devices.bones import force as bf
from exo_opt.devices.bones import synthesis as syn

POSES = [np.zeros(4), np.radians([-50, 0, 0, 0]), np.radians([30, 30, 60, 40]), np.radians([-20, -30, 10, 70])]


def test_cylinder_forces_from_bore_rod_and_pressure():
    c = G.diamond_cylinders[0]
    # 6.3e5 Pa * pi/4 * (1.5 in)^2 and the 7/16 in rod annulus, by hand
    assert c.push_n == pytest.approx(6.3e5 * np.pi / 4 * 0.0381**2, rel=1e-12)
    assert c.push_n == pytest.approx(718.26, abs=0.01)
    assert c.pull_n == pytest.approx(6.3e5 * np.pi / 4 * (0.0381**2 - 0.0111125**2), rel=1e-12)


@pytest.mark.parametrize("theta", POSES)
def test_polytope_vertices_and_elevation_torque(theta):
    poly = bf.torque_polytope(theta, G)
    assert poly.vertices.shape == (16, 3)
    # each vertex is J_d^T F for its extreme force combination (4.13)
    Jd = kin.cylinder_jacobian(theta, G)[:4, :3]
    assert np.allclose(poly.vertices, poly.forces @ Jd)
    # the hull's ray intersection and an LP over the force box agree to LP tolerance (~1e-9 relative)
    assert poly.max_elevation_torque_nm == pytest.approx(bf.max_elevation_torque_lp(theta, G), rel=1e-7)
    # every vertex inside every facet half-space
    assert np.all(poly.vertices @ poly.normals.T <= poly.offsets + 1e-9)


@pytest.mark.parametrize("theta", POSES)
def test_axis_ratio_is_the_generator_conditioning(theta):
    """PCA of the 16 vertices = singular values of the zonotope generators h J_d^T (exact identity)."""
    poly = bf.torque_polytope(theta, G)
    lo, hi = kin.cylinder_forces_limits(G)
    gen = kin.cylinder_jacobian(theta, G)[:4, :3].T * (0.5 * (hi[:4] - lo[:4]))
    s = np.linalg.svd(gen, compute_uv=False)
    assert poly.axis_lengths_nm == pytest.approx(s, rel=1e-9)
    assert poly.axis_ratio == pytest.approx(s[-1] / s[0], rel=1e-9)


def test_sphere_containment_is_consistent():
    for theta, geom in ((np.zeros(4), G), (np.radians([-50, 0, 0, 0]), G.with_params(0, 0, 0))):
        poly = bf.torque_polytope(theta, geom)
        inside = poly.contains_adl_sphere
        assert inside == (len(poly.sphere_caps()) == 0)
        if inside:  # no sampled direction can then fall short of 22 N m
            assert poly.capped_fraction() == 0.0
        # the weakest direction's ray reaches exactly the nearest facet
        assert poly.ray_length(poly.weakest_direction) == pytest.approx(poly.min_facet_distance_nm, rel=1e-9)


def test_final_design_holds_22nm_sphere_at_home_and_example_pose():
    for theta in (np.zeros(4), np.radians([-50, 0, 0, 0])):
        assert bf.torque_polytope(theta, G).contains_adl_sphere


def test_initial_design_fails_the_sphere_at_the_example_pose():
    """Sect. 4.5.2: the original dimensions left the robot weak at [-50, 0, 0] (a cap of the sphere shows)."""
    poly = bf.torque_polytope(np.radians([-50, 0, 0, 0]), G.with_params(0, 0, 0))
    assert not poly.contains_adl_sphere
    assert poly.capped_fraction() > 0.05


def test_lift_ratio_at_8in_beside_seed():
    # seed: 89 % over the 22 N m threshold at P1 = 8 in. Our geometry is invented (assumption 1), so
    # this is no reproduction (the report says "not reproducible from the seed's data"): it guards
    # that our stand-in stays of the seed's size, +-15 %. Ours is 2.13 (P2 = P3 = 0, home pose).
    ours = syn.lift_ratio(G.with_params(p1=8 * kin.INCH, p2=0.0, p3=0.0))
    assert ours == pytest.approx(syn.SEED_LIFT_RATIO_AT_8IN, rel=0.15)


def test_torque_capability_at_home_beside_table_4_2():
    # Table 4.2: 76.8, 50.0, 42.2 N m (shoulder). Same +-15 % size guard as the lift ratio (invented
    # geometry, not a reproduction).
    cap = bf.torque_capability(np.zeros(4), G)
    for joint, seed in (("yaw", 76.8), ("pitch", 50.0), ("roll", 42.2)):
        assert max(cap[joint].values()) == pytest.approx(seed, rel=0.15)
    # the pattern yaw > pitch > roll of Table 4.2
    assert max(cap["yaw"].values()) > max(cap["pitch"].values()) > max(cap["roll"].values())


def test_optimisers_beat_or_match_the_grid_and_the_seed_choice():
    o1 = syn.optimise_param1(G)
    p1, lift = syn.sweep_param1(G, n=13)
    assert o1.value >= lift.max() - 1e-6  # bounded search refines the best grid node
    assert o1.value >= o1.value_at_seed - 1e-9
    o23 = syn.optimise_param23(G)
    assert o23.value >= o23.value_at_seed - 1e-9
    # the seed's claim that P2, P3 round the polytope: its choice beats the initial (0, 0)
    assert o23.value_at_seed > syn.axis_ratio(G.with_params(p1=8 * kin.INCH, p2=0.0, p3=0.0))


def test_force_rows_on_invented_geometry_are_not_called_reproduced():
    """Table 4.2 and the lift ratio need the Diamond's dimensions, which the seed does not give: a
    row of ours within the +-15 % band is still 'not reproducible', never an agreement."""
    from exo_opt.devices.bones import study
    from exo_opt.studies.compare import Verdict

    t42 = {"yaw": {"seed_Nm": 76.8, "home_Nm": 80.0, "rom_peak_Nm": 98.0},
           "elbow": {"seed_Nm": 68.0, "home_Nm": 37.8, "rom_peak_Nm": 66.8}}
    rows = {(r.labels["joint"], r.labels["pose"]): r for r in study._table_4_2_rows(t42)}
    assert rows["yaw", "home"].verdict == Verdict.NOT_REPRODUCIBLE and "within ±15 %" in rows["yaw", "home"].reason
    assert "outside ±15 %" in rows["yaw", "peak over the Table 4.1 ROM"].reason
    assert rows["elbow", "peak over the Table 4.1 ROM"].verdict == Verdict.BY_CONSTRUCTION  # lever b chosen for it
    assert not any(r.verdict.agrees for r in rows.values())
    o1 = {"lift_ratio_at_seed_choice": 1.90, "lift_ratio_at_optimum": 2.0, "optimum_in": 4.0}
    o23 = {"optimum_in": [4.0, 0.0], "axis_ratio_at_seed_choice": 0.3, "axis_ratio_at_optimum": 0.35}
    lift = study._design_rows(o1, o23, 1.89)[0]
    assert lift.verdict == Verdict.NOT_REPRODUCIBLE and "indicative" in lift.reason


@pytest.mark.parametrize("geom", [G, G.with_params(p1=0.0, p2=0.0, p3=0.0), G.with_params(p2=0.05, p3=0.08)],
                         ids=["final", "initial", "raised"])
def test_capability_over_rom_once_per_shoulder_pose_is_the_per_pose_scan_bit_for_bit(geom):
    """The ROM peak of Table 4.2 from one polytope per shoulder pose (the elbow's lever per pose) equals the scan of
    torque_capability at every one of the 256 grid poses, bit for bit; a geometry with a pose out of stroke is
    still refused."""
    from exo_opt.devices.bones import study as bs
    from exo_opt.devices.bones.compensation import rom_grid
    from exo_opt.errors import ExoOptError

    best = {k: 0.0 for k in bs.TABLE_4_2_NM}
    for t in rom_grid(4):
        cap = bf.torque_capability(t, geom)
        for k in best:
            best[k] = max(best[k], cap[k]["positive"], cap[k]["negative"])
    assert bs._capability_over_rom(geom) == best
    # an elbow cylinder 10 cm long: the largest elbow angles of the grid leave its stroke, after a shoulder pose's
    # first grid pose passed (the once-per-shoulder-pose path must check the pose itself)
    from dataclasses import replace

    short = replace(G, elbow_cylinder=replace(G.elbow_cylinder, stroke_m=0.10))
    assert [kin.elbow_length(t4, short) <= short.elbow_cylinder.extended_m for t4 in rom_grid(4)[:4, 3]] == \
        [True, True, True, False]
    for scan in (lambda: [bf.torque_capability(t, short) for t in rom_grid(4)], lambda: bs._capability_over_rom(short)):
        with pytest.raises(ExoOptError, match=r"unreachable at theta = .*: cylinder 5 would need 340\.8 mm"):
            scan()
