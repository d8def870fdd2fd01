"""lan gravity balancer (Sect. 2.3), linear-actuator catalog and selection (seed 004_0ab840ec528ecf37.txt)."""

import math

import numpy as np
import pytest

from exo_opt.devices.lan import arm_dynamics as ad
from exo_opt.devices.lan import balancer as bl
from exo_opt.devices.lan import linear_actuators as la
from exo_opt.devices.lan import selection as sel
from exo_opt.errors import ExoOptError

TY = np.radians(np.linspace(-40, 70, 23))


@pytest.mark.parametrize("arm", [ad.HUMAN_ARM, ad.DUMMY_ARM])
def test_balancer_residual_zero_where_zfl_condition_holds(arm):
    b = bl.design_balancer(arm.gravity_moment, 1880.0, a_over_b=1.7)
    assert b.stiffness_N_per_m * b.a_m * b.b_m == pytest.approx(arm.gravity_moment, rel=1e-12)
    res = bl.residual_torque(arm, b, TY, theta_p=0.4)
    assert np.max(np.abs(res)) < 1e-12 * arm.gravity_moment * 1e3
    unbalanced = bl.residual_torque(arm, None, TY)
    assert np.allclose(unbalanced, arm.gravity_moment * np.cos(TY), atol=1e-12)


def test_balancer_preload_error_residual_closed_form():
    arm = ad.HUMAN_ARM
    b0 = bl.design_balancer(arm.gravity_moment)
    eps = 0.003
    b = bl.Balancer(b0.stiffness_N_per_m, b0.a_m, b0.b_m, eps)
    res = bl.residual_torque(arm, b, TY)
    # m g r cos - k (s + eps) a b cos / s = -k a b eps cos / s
    expect = -b.stiffness_N_per_m * b.a_m * b.b_m * eps * np.cos(TY) / b.length(TY)
    assert np.allclose(res, expect, atol=1e-12)
    assert b.preload_N == pytest.approx(b.stiffness_N_per_m * (math.hypot(b.a_m, b.b_m) + eps))


def test_balancer_elbow_closed_form():
    arm = ad.HUMAN_ARM
    fa = bl.forearm_for(arm)
    b = bl.design_balancer(bl.gravity_moment(arm, fa, 0.0))
    for elbow in (0.0, 0.7, 1.6):
        res = bl.residual_torque(arm, b, TY, 0.0, fa, elbow)
        expect = fa.mass_kg * ad.G * fa.com_m * (np.cos(TY + elbow) - np.cos(TY))  # vertical-plane flexion raises the forearm
        assert np.allclose(res, expect, atol=1e-12)


def test_forearm_from_winter():
    fa = bl.forearm_for(ad.HUMAN_ARM)
    assert fa.mass_kg == pytest.approx((0.016 + 0.006) * 2.44 / 0.028)
    assert 0.1 < fa.com_m < 0.25 and fa.upper_arm_m == pytest.approx(0.135 / 0.436)


@pytest.mark.parametrize("args,msg", [((-1.0,), "moment"), ((3.0, 0.0), "rate"), ((3.0, 1880.0, float("nan")), "ratio"),
                                      ((3.0, 1880.0, 1.0, float("inf")), "preload")])
def test_balancer_bad_inputs(args, msg):
    with pytest.raises(ExoOptError, match=msg):
        bl.design_balancer(*args)


# ------------------------------------------------------------------------------ catalog


def test_packaged_catalog_has_the_seed_figures():
    cat = la.load_linear_catalog()
    s14, s23 = cat.actuator("haydon-size14"), cat.actuator("haydon-size23")
    assert (s14.max_force, s14.stroke, s14.moving_mass) == (220.0, pytest.approx(0.063), 18.19)
    assert s23.max_force == 890.0 and s23.stroke is None and s23.moving_mass is None
    assert set(s14.not_found) == {"no_load_speed", "mass"} and s14.sources["max_force"] == "SEED-004"


def _row(**over):
    row = {"id": "x", "source": "S", "max_force": {"value": 100, "unit": "N"}, "stroke": {"value": 50, "unit": "mm"},
           "no_load_speed": {"value": 20, "unit": "mm/s"}, "moving_mass": {"value": 3, "unit": "kg"}, "mass": {"value": 400, "unit": "g"}}
    row.update(over)
    return {k: v for k, v in row.items() if v is not None}


@pytest.mark.parametrize("doc,msg", [
    ({"sources": {"S": "s"}, "linear_actuator": [_row(stroke=None)]}, "missing required field 'stroke'"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(stroke={"value": 50, "unit": "furlong"})]}, "wrong unit"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": -5, "unit": "N"})]}, "positive"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": float("nan"), "unit": "N"})]}, "finite"),
    ({"sources": {"T": "t"}, "linear_actuator": [_row()]}, "unknown source"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(), _row()]}, "duplicate"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(colour={"value": 1, "unit": "N"})]}, "unknown field"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(not_found=["mass"])]}, "both given and listed"),
    ({"sources": {"S": "s"}, "linear_actuator": []}, "empty"),
    ({"motor": []}, "unknown top-level"),
    # through the engine's sourced-row parser: hostile values end in a message, never a traceback
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": 10**400, "unit": "N"})]}, "beyond the float range"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": 1e9, "unit": "N"})]}, "'max_force' = 1e.09 N is beyond the plausible maximum"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(no_load_speed={"value": 1e-300, "unit": "m/s"})]}, "plausible minimum"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": 5, "unit": ["N"]})]}, "wrong unit"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": 5})]}, "needs both 'value' and 'unit'"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(mass={"value": 0, "unit": "kg"})]}, "'mass' must be positive"),
    # rod speed is linear: the rotary catalog's angular units are refused
    ({"sources": {"S": "s"}, "linear_actuator": [_row(no_load_speed={"value": 5, "unit": "rpm"})]}, r"wrong unit 'rpm'; use one of \['mm/s', 'm/s', 'in/s'\]"),
    ({"sources": {"S": "s"}, "linear_actuator": [_row(mass=None, not_specified=["mass"])]}, r"unknown field\(s\) \['not_specified'\]"),
])
def test_catalog_validation(doc, msg):
    with pytest.raises(ExoOptError, match=msg):
        la.parse_linear_catalog(doc, "user.toml")


def test_catalog_units_and_missing_file(tmp_path):
    cat = la.parse_linear_catalog({"sources": {"S": "s"}, "linear_actuator": [_row(max_force={"value": 0.1, "unit": "kN"},
                                                                                     stroke={"value": 2, "unit": "in"},
                                                                                     max_speed={"value": 1, "unit": "in/s"},
                                                                                     continuous_force={"value": 10, "unit": "lbf"})]})
    a = cat.actuators[0]
    assert a.max_force == pytest.approx(100.0) and a.stroke == pytest.approx(0.0508) and a.mass == pytest.approx(0.4)
    # exact conversions: international inch 0.0254 m, pound-force 4.4482216152605 N
    assert a.max_speed == pytest.approx(0.0254, rel=1e-15) and a.continuous_force == pytest.approx(44.482216152605, rel=1e-15)
    assert a.no_load_speed == pytest.approx(0.02)
    with pytest.raises(ExoOptError, match="does not exist"):
        la.load_linear_catalog(tmp_path / "nope.toml")


# ------------------------------------------------------------------------------ selection


def _motion(F=10.0, a=0.5, v=0.01, D=0.02, n=101):
    t = np.linspace(0, 2 * math.pi, n)
    return sel.AxisMotion("m", t, F * np.sin(t), v * np.cos(t), -a * np.sin(t), D * np.sin(t))


def _catalog(*rows):
    return la.parse_linear_catalog({"sources": {"S": "s"}, "linear_actuator": list(rows)}, "user.toml")


def test_margins_by_hand():
    act = _catalog(_row(continuous_force={"value": 80, "unit": "N"})).actuators[0]
    c = sel.evaluate(act, "pitch", [_motion()], strict=True)
    t = np.linspace(0, 2 * math.pi, 101)
    F = 10 * np.sin(t) + 3.0 * (-0.5 * np.sin(t))  # f + M_m D_m''
    assert c.peak_required_N == pytest.approx(np.max(np.abs(F)))
    assert c.margins["peak_force"] == pytest.approx(1 - np.max(np.abs(F)) / 100.0)
    usage = np.max(np.abs(0.01 * np.cos(t)) / 0.02 + np.abs(F) / 100.0)
    assert c.margins["force_speed_line"] == pytest.approx(1 - usage)
    assert c.margins["stroke"] == pytest.approx(1 - 0.04 / 0.05, rel=1e-3)
    assert c.margins["rms_force"] == pytest.approx(1 - np.sqrt(np.trapezoid(F**2, t) / t[-1]) / 80.0)
    assert c.feasible and c.binding == min(c.margins, key=c.margins.get) and not c.unverified
    no_cont = sel.evaluate(_catalog(_row()).actuators[0], "pitch", [_motion()], strict=True)
    assert not no_cont.feasible and no_cont.unverified == {"rms_force": ("continuous_force",)}


def test_stroke_the_actuator_lacks_is_a_clear_error():
    cat = la.load_linear_catalog()
    one = la.LinearCatalog(cat.path, (cat.actuator("haydon-size14"),))
    with pytest.raises(ExoOptError, match=r"stroke.*65\.4 mm required vs stroke 63 mm"):
        sel.select_actuator(one, "yaw", [_motion(D=0.01)], travel_required_m=0.0654, strict=False)


def test_selection_strict_nonstrict_and_json():
    cat = la.load_linear_catalog()
    loads = ad.axis_loads(ad.DUMMY_ARM, ad.sinusoid_path("yaw", 0.015, 0.2), gravity=False)
    motions = {k: [v] for k, v in sel.axis_motions(loads, "yaw 0.2 Hz").items()}
    with pytest.raises(ExoOptError, match="verified feasible"):
        sel.size_linear(cat, motions, strict=True)
    res = sel.size_linear(cat, motions, strict=False)
    js = sel.linear_sizing_json(res)
    assert {j["actuator"] for j in js["joints"].values()} == {"haydon-size14"}  # fewer unverified checks than size 23
    y = js["joints"]["yaw"]
    assert {"peak_required_N", "peak_available_N", "speed_required_mm_s", "stroke_required_mm", "stroke_available_mm",
            "margin", "binding", "margins", "unverified", "top", "n_feasible"} <= set(y)
    assert y["peak_required_N"] <= y["peak_available_N"] and "force_speed_line" in y["unverified"]
    big = sel.size_linear(cat, motions, {"pitch": 0.0, "yaw": 0.0654}, strict=False)
    assert big.selections["yaw"].best.actuator == "haydon-size23" and "stroke" in big.selections["yaw"].best.unverified


def test_selection_bad_motion():
    act = la.load_linear_catalog().actuators[0]
    m = _motion()
    bad = sel.AxisMotion("m", m.t, m.spring_force * np.nan, m.motor_velocity, m.motor_acceleration, m.motor_displacement)
    with pytest.raises(ExoOptError, match="non-finite"):
        sel.evaluate(act, "pitch", [bad])
    with pytest.raises(ExoOptError, match="no motion"):
        sel.evaluate(act, "pitch", [])


def test_spring_rate_trade_off_and_choice():
    from exo_opt.devices.lan import sea

    opts = sel.spring_rate_options([10e3, 33e3, 50e3], 40.0, 18.19, 220.0, sea.TABLE4["pitch"], adc_bits=12)
    dx = sel.POT_TRAVEL_M / 4096
    assert [o.force_resolution_N for o in opts] == pytest.approx([10e3 * dx, 33e3 * dx, 50e3 * dx])
    assert [o.fits_sensor for o in opts] == [False, False, True]  # 220 N / k within +-6.35 mm needs k >= 34.6 N/mm
    assert np.all(np.diff([o.natural_frequency_hz for o in opts]) > 0)
    assert sel.select_spring_rate(opts, 1.0, 1.0).stiffness_N_per_m == 50e3
    assert sel.select_spring_rate(opts, 1e3, 1.0) is None


def test_tracking_bandwidth_scan_in_one_response_equals_one_response_per_frequency():
    """tracking_bandwidth scans its 200 frequencies with one batched response: the bandwidth is exactly the one
    found with one response per frequency (the loop it replaced), over stiff, soft and unstable-gain loops."""
    from dataclasses import replace

    from exo_opt.devices.lan import sea

    def by_loop(cl, f_lo=0.01, f_hi=200.0):
        gain = lambda f: abs(cl.response(f)[0, 2])  # noqa: E731
        grid = np.geomspace(f_lo, f_hi, 200)
        g = np.array([gain(f) for f in grid])
        below = np.flatnonzero(g < 1 / math.sqrt(2))
        if not len(below):
            return float(f_hi)
        i = int(below[0])
        if i == 0:
            return float(f_lo)
        lo, hi = grid[i - 1], grid[i]
        for _ in range(40):
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if gain(mid) >= 1 / math.sqrt(2) else (lo, mid)
        return float(lo)

    seen = set()
    for axis in ("pitch", "yaw"):
        for k in (5e3, 33e3, 200e3):
            for mass in (3.0, 40.0, 400.0):
                for g in (sea.TABLE4[axis], replace(sea.TABLE4[axis], K_v=0.0, B_v=0.0)):
                    cl = sea.closed_loop(sea.SeaAxis(axis, mass, stiffness_N_per_m=k), g)
                    got = sel.tracking_bandwidth(cl)
                    assert got == by_loop(cl), (axis, k, mass)
                    seen.add("bisected" if 0.01 < got < 200.0 else "end")
    assert "bisected" in seen


def test_balancer_spring_choice():
    opts = sel.balancer_spring_options(ad.HUMAN_ARM.gravity_moment, [500.0, 1880.0, 5000.0], 0.06, TY)
    assert [o.fits for o in opts] == [False, True, True]
    assert sel.select_balancer_spring(opts).stiffness_N_per_m == 1880.0
    with pytest.raises(ExoOptError, match="no balancer spring"):
        sel.select_balancer_spring(sel.balancer_spring_options(ad.HUMAN_ARM.gravity_moment, [100.0], 0.01, TY))
