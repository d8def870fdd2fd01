"""Hostile input at every command-line entry point (issue 12): the registry enumerated, never a traceback.

Every command `exo-opt --help` lists is walked from the parser itself (exo_opt.cli.build_parser), so a
new command or option is covered without editing this file, and a command without a base argv here
fails the enumeration test. The properties:
- every number enters through a shared argparse type that states its range (exo_opt.commands.common);
- a user mistake ends in exactly one stderr line naming the input, exit 2, no output file (README);
- hypothesis: random numbers (NaN, ±inf, huge, negative, zero, words) in any numeric option, garbage in
  the structured text options, never give a traceback, and an exit 0 never prints a non-finite number
  (checked on the object handed to print_json, before NaN becomes null) nor breaks the command's own
  bound (lan: |tau| <= 0.62 m x |F| unless refused; torques: the speed cap; the sample count);
- a few runs in a subprocess, where a Drake abort would show as a signal.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import command_leaves as leaves
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_opt.cli import build_parser, main
from exo_opt.commands import common
from exo_opt.quantities import Quantity

REPO = Path(__file__).resolve().parents[1]
PLANAR = str(REPO / "examples" / "planar_arm" / "planar_arm.toml")
PLANAR_URDF = str(REPO / "examples" / "planar_arm" / "planar_arm.urdf")


# ----------------------------------------------------------------------------- the registry


LEAVES = dict(leaves())


def options(parser):
    """The parser's actions other than help, positionals included."""
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]


def numeric(action) -> bool:
    return isinstance(action.type, Quantity) or action.type is common.positive_float


def flag(action) -> str:
    return action.option_strings[0] if action.option_strings else action.dest


# A fast, valid command line of every leaf (after the command path); {tmp} is a fresh folder.
BASES = {
    ("models",): ["--json"],
    ("design", "check"): [PLANAR, "--json"],
    ("torques",): [PLANAR, "--motion", "raise", "--samples", "21", "--json"],
    ("size",): [PLANAR, "--samples", "21", "--json"],
    ("catalog", "list"): ["--limit", "3", "--json"],
    ("catalog", "show"): ["MM_267121", "--json"],
    ("catalog", "drives"): ["--motor", "MM_267121", "--json"],
    ("catalog", "import-mgdb"): ["{tmp}", "--out", "{tmp}/c.toml", "--json"],
    ("sweep",): ["glowinski9", "--backend", "serial", "--body-mass-kg", "70", "--height-m", "1.7", "--samples", "21",
                 "--no-progress", "--json"],
    ("linkage", "lan"): ["--theta-p", "10", "--theta-y", "5", "--json"],
    ("linkage", "lan-adaptive"): ["--theta-p", "10", "--theta-y", "5", "--dx", "1", "--dy", "2", "--dz", "3", "--json"],
    ("linkage", "bones"): ["--theta", "0", "10", "30", "40", "--json"],
    ("linkage", "cramer"): ["--theta", "30", "-5", "40", "--json"],
    ("synth", "lan"): ["--starts", "0", "--json"],
    ("synth", "bones"): ["--json"],
    ("animate",): [PLANAR, "--motion", "raise", "--samples", "21", "--out", "{tmp}/a.html", "--json"],
    ("study",): ["cramer", "--out", "{tmp}/reports", "--json"],
    ("report",): [PLANAR, "--out", "{tmp}/report", "--json"],
    ("springs",): ["ntu4", "--subject", "male", "--payload", "2", "--json"],
    ("lan-dynamics",): ["--arm-mass", "2.44", "--arm-com", "135", "--grid-step", "10", "--no-maps", "--json"],
}
SLOW = {("synth", "lan"), ("study",), ("report",)}  # seconds per run: their numbers are checked at the parser only

# The quantity names a domain refusal may use instead of the flag (the flag's own words, never "input")
ALIASES = {
    "--theta": ("theta", "yaw", "pitch", "roll", "elbow", "pose"),
    "--theta-p": ("theta_p", "pose", "motor displacements"),
    "--theta-y": ("theta_y", "pose", "motor displacements"),
    "--dp": ("D_p", "--dp"),
    "--dy": ("D_y", "--dy", "d_y", "misalignment"),
    "--dx": ("misalignment",),
    "--dz": ("misalignment",),
    "--ra": ("R_a", "misalignment"),
    "--xp": ("motor displacements",),
    "--xy": ("motor displacements",),
    "--duration": ("duration", "needs"),
    "--max-vel": ("velocity limit", "speed"),
    "--samples": ("samples",),
    "--payload": ("payload",),
    "--body-mass-kg": ("body mass",),
    "--height-m": ("height",),
    "--corridor-deg": ("corridor",),
    "--motions": ("motion",),
}


def argv_of(path, tmp: Path) -> list[str]:
    return [*path, *(a.replace("{tmp}", str(tmp)) for a in BASES[path])]


def with_value(argv: list[str], action, value: str, index: int = 0) -> list[str]:
    """argv with `value` given to `action` (the index-th of an nargs option), added if absent."""
    opt = flag(action)
    argv = list(argv)
    index = index % action.nargs if isinstance(action.nargs, int) else 0
    if action.option_strings and opt in argv:
        i = argv.index(opt)
        argv[i + 1 + index] = value
        return argv
    if not action.option_strings:  # a positional: the first argument after the command path
        return argv
    n = action.nargs if isinstance(action.nargs, int) else 1
    vals = ["0"] * n
    vals[index] = value
    return argv + [opt, *vals]


class Run:
    """One in-process run: exit code, stdout, stderr and the objects handed to print_json."""

    def __init__(self, code, out, err, printed):
        self.code, self.out, self.err, self.printed = code, out, err, printed


@pytest.fixture
def run(capsys, monkeypatch):
    printed: list = []
    original = common.print_json

    def capture(obj):
        printed.append(obj.__json__() if hasattr(obj, "__json__") else obj)  # a result object: its JSON view, NaN kept
        original(obj)

    monkeypatch.setattr(common, "print_json", capture)
    monkeypatch.setenv("EXO_OPT_NO_PROGRESS", "1")

    def go(argv):
        printed.clear()
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code
        out, err = capsys.readouterr()
        return Run(code, out, err, list(printed))

    return go


def non_finite(obj, where="") -> list[str]:
    """Paths of the NaN / ±inf numbers in a result object (None is an honest 'unknown')."""
    if isinstance(obj, dict):
        return [p for k, v in obj.items() for p in non_finite(v, f"{where}.{k}")]
    if isinstance(obj, (list, tuple)):
        return [p for i, v in enumerate(obj) for p in non_finite(v, f"{where}[{i}]")]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc" and not np.all(np.isfinite(obj)):
            return [where]
        return [] if obj.dtype.kind in "fciub" else non_finite(obj.tolist(), where)
    if isinstance(obj, (float, np.floating)) and not math.isfinite(float(obj)):
        return [where]
    if hasattr(obj, "__dataclass_fields__"):
        return non_finite({k: getattr(obj, k) for k in obj.__dataclass_fields__}, where)
    return []


def one_line_refusal(r: Run, *names: str) -> None:
    """README: one line on stderr naming the input, exit 2, no traceback; on stdout nothing, or with --json the
    JSON error object holding that line's message."""
    assert r.code == 2, (r.code, r.err[-500:])
    assert r.err.count("\n") == 1 and r.err.endswith("\n"), r.err
    assert "Traceback" not in r.err
    if r.out:
        obj = json.loads(r.out)
        assert r.out.count("\n") == 1 and obj["exit_status"] == 2 and obj["error"] in r.err, r.out
    assert "error:" in r.err
    if names:
        assert any(n in r.err for n in names), (names, r.err)


# ----------------------------------------------------------------------------- the enumeration


def test_every_command_has_a_base_and_every_number_a_stated_range():
    assert set(LEAVES) == set(BASES), "add a fast base command line to BASES for every new command"
    raw = [f"{' '.join(path)} {flag(a)}" for path, p in LEAVES.items() for a in options(p)
           if a.type in (float, int) or (isinstance(a.type, type) and issubclass(a.type, (int, float)))]
    assert raw == [], f"options still typed float/int (route them through exo_opt.commands.common.Number): {raw}"
    for path, p in LEAVES.items():
        for a in options(p):
            if isinstance(a.type, Quantity) and a.type.kind in ("float", "int"):
                text = a.type.describe()
                assert "number" in text and (a.type.lo is not None or a.type.hi is not None or path == ()), (path, text)


@pytest.mark.parametrize("path", sorted(BASES), ids=" ".join)
def test_user_mistakes_are_one_line_exit_2_and_write_nothing(run, tmp_path, path):
    """Every option of every command: a NaN number, a missing file, an unknown name -> one line, exit 2."""
    parser = LEAVES[path]
    base = argv_of(path, tmp_path)
    cases = []
    for a in options(parser):
        if numeric(a):
            cases.append((with_value(base, a, "nan"), (flag(a),)))
            cases.append((with_value(base, a, "1e400"), (flag(a),)))
            cases.append((with_value(base, a, "twelve"), (flag(a),)))
        elif a.type is Path and a.option_strings:
            missing = str(tmp_path / "missing" / "nothing.toml")
            if a.dest in ("out", "plot", "csv"):
                blocker = tmp_path / "afile"
                blocker.write_text("")
                missing = str(blocker / "x.png")
            cases.append((with_value(base, a, missing), (flag(a), "missing", "afile")))
    if path in (("torques",), ("size",), ("animate",), ("design", "check")):
        cases.append(([*path, str(tmp_path / "nope.toml"), *base[len(path) + 1:]], ("nope.toml",)))
    if path == ("study",):
        cases.append(([*path, "nope"], ("'nope'",)))
    if path in (("catalog", "show"),):
        cases.append(([*path, "NO_SUCH_PART"], ("NO_SUCH_PART",)))
    assert cases or path == ("models",), path
    before = sorted(p.name for p in tmp_path.rglob("*"))
    for argv, names in cases:
        r = run(argv)
        one_line_refusal(r, *names)
    after = sorted(p.name for p in tmp_path.rglob("*") if p.name not in ("afile",))
    assert [n for n in after if n not in before and n != "afile"] == [], "a refused command wrote a file"


# ----------------------------------------------------------------------------- hostile numbers

SPECIAL = ["nan", "NaN", "inf", "-inf", "Infinity", "1e400", "-1e400", "1e308", "-1e308", "0", "-0", "-1", "1e-320",
           "1e9", "-1e9", "12abc", "", " ", "0x10", "true", "None", "1,2", "3.5", "1e3", "-1e1", "٣"]


def hostile_number():
    return st.one_of(
        st.sampled_from(SPECIAL),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(min_value=-10**30, max_value=10**30).map(str),
        st.floats(min_value=-1e4, max_value=1e4).map(lambda x: f"{x:.6g}"),
        st.text(max_size=8),
    )


def in_range(action):
    """A valid value of a numeric option: the computed path gets exercised too."""
    t = action.type
    if not isinstance(t, Quantity) or t.lo is None or t.hi is None:
        return st.floats(min_value=1e-3, max_value=1e3).map(lambda x: f"{x:.6g}")
    if t.whole:
        return st.integers(min_value=int(t.lo), max_value=int(min(t.hi, t.lo + 50))).map(str)
    return st.floats(min_value=t.lo, max_value=t.hi, exclude_min=t.lo_open, exclude_max=t.hi_open).map(repr)


STRUCTURED = {  # options that parse their own text: garbage for them
    "--max-tau": ["shoulder=nan", "shoulder=1e400", "shoulder=-1", "shoulder=5,shoulder=6", "nope=3", "=", ",", "shoulder"],
    "--max-ratio": ["1e400", "shoulder=0", "nan", "shoulder=3,shoulder=4", "150,200", "x=1"],
    "--supply-V": ["-1", "inf", "elbow=nan", "0"],
    "--max-winding-C": ["-400", "20", "1e9", "nan"],
    "--peak-current-A": ["0", "-3", "nan", "shoulder=inf"],
    "--body-mass-kg": ["nan", "50:110:1e9", "50:110:0", "-70", "1e9", ":", "70,70"],
    "--height-m": ["0", "inf", "1.7:1.6:3", "9"],
    "--manufacturer": ["", ",", "+", "shoulder="],
    "--motions": ["", ",", "nope", "raise,raise"],
}


def leaf_strategy(path):
    parser = LEAVES[path]
    nums = [a for a in options(parser) if numeric(a)]
    texts = [a for a in options(parser) if a.option_strings and flag(a) in STRUCTURED]
    choices = [st.tuples(st.sampled_from(nums), st.one_of(hostile_number(), st.sampled_from(nums).flatmap(in_range)),
                         st.integers(0, 3))] if nums else []
    if texts:
        choices.append(st.sampled_from(texts).flatmap(
            lambda a: st.tuples(st.just(a), st.sampled_from(STRUCTURED[flag(a)]), st.just(0))))
    return st.one_of(*choices)


FUZZED = sorted(p for p in BASES if p not in SLOW and leaf_strategy(p) is not None and any(
    numeric(a) or (a.option_strings and flag(a) in STRUCTURED) for a in options(LEAVES[p])))


def check_output(path, argv, r: Run):
    """Invariants of a successful run: finite numbers, and the command's own bounds."""
    assert r.code == 0, r.err
    bad = [p for obj in r.printed for p in non_finite(obj)]
    assert bad == [], f"{' '.join(argv)}: non-finite output at {bad[:5]}"
    if not r.printed:
        return
    res = r.printed[-1]
    if path == ("linkage", "lan"):
        from exo_opt.devices.lan import mechanism as lan

        force = math.hypot(res["F_p_N"], res["F_y_N"])
        assert max(abs(res["tau_p_Nm"]), abs(res["tau_y_Nm"])) <= lan.MAX_MOMENT_ARM_M * force + 1e-9
        assert res["torque_per_force_m"] <= lan.MAX_MOMENT_ARM_M
        if "--ignore-rom" not in argv:
            assert res["in_rom"] and res["in_stroke"]
    if path == ("torques",):
        t, v = np.asarray(res["t"]), np.asarray(res["v"])
        assert t[0] == 0 and t[-1] > 0 and np.all(np.diff(t) > 0)
        assert len(t) == int(argv[argv.index("--samples") + 1])
        cap = 3.0 if "--max-vel" not in argv else float(argv[argv.index("--max-vel") + 1])
        assert np.max(np.abs(v)) <= cap * (1 + 1e-9)  # the design's [limits] max_velocity_rad_s = 3
    if path == ("linkage", "bones"):
        for q, (lo, hi) in zip(res["q_mm"], res["stroke_window_mm"]):
            assert lo - 1e-6 <= q <= hi + 1e-6


@pytest.mark.parametrize("path", FUZZED, ids=" ".join)
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_hostile_values_never_traceback_nor_silent(run, tmp_path, path, data):
    action, value, index = data.draw(leaf_strategy(path))
    argv = with_value(argv_of(path, tmp_path), action, value, index)
    r = run(argv)  # an unexpected exception fails the test with its traceback
    if r.code == 2:
        names = (flag(action), action.dest, *ALIASES.get(flag(action), ()))
        one_line_refusal(r, *names)
    elif r.code == 1 and path == ("size",):  # no feasible design (documented exit 1), e.g. a faster toppra motion
        res = r.printed[-1]  # the joints that fit, and per failing joint its binding check and shortfall
        assert res["feasible"] is False and res["infeasible"], r.err
        assert all(v["shortfall"] > 0 and v["binding"] for v in res["infeasible"].values())
    else:
        check_output(path, argv, r)


@pytest.mark.parametrize("path", sorted(SLOW), ids=" ".join)
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_slow_commands_check_every_number_at_the_parser(path, data):
    """synth lan / study: parsing alone refuses what is out of range, and passes only in-range numbers."""
    parser = build_parser()
    nums = [a for a in options(LEAVES[path]) if numeric(a)]
    if not nums:
        return
    action = data.draw(st.sampled_from(nums))
    value = data.draw(hostile_number())
    argv = with_value(argv_of(path, Path("/tmp")), action, value)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        assert exc.code == 2
        return
    x = getattr(args, action.dest)
    t = action.type
    assert math.isfinite(x) and (t.lo is None or x >= t.lo) and (t.hi is None or x <= t.hi)


# ----------------------------------------------------------------------------- issue 12, one by one

G = ["torques", "glowinski9", "--motion", "variant1"]


def lan_torques_bounded(r: Run):
    from exo_opt.devices.lan import mechanism as lan

    res = r.printed[-1]
    assert max(abs(res["tau_p_Nm"]), abs(res["tau_y_Nm"])) <= lan.MAX_MOMENT_ARM_M * math.hypot(220, 220)


# reproduction -> argv, and the refusal's words (or a check of the accepted output)
REPRODUCTIONS = {
    "max-vel nan bypasses the speed cap": ([*G, "--max-vel", "nan", "--duration", "0.1"], "--max-vel"),
    "max-tau given twice": ([*G, "--max-tau", "z4=30,z4=5"], "given twice"),
    "samples 1 (toppra)": ([*G, "--timing", "toppra", "--max-acc", "4", "--samples", "1"], "--samples"),
    "samples 2 misses the peak": ([*G, "--samples", "2"], "--samples"),
    "samples 0 toppra": ([*G, "--timing", "toppra", "--max-acc", "4", "--samples", "0"], "--samples"),
    "samples 0 ruckig": ([*G, "--timing", "ruckig", "--max-acc", "4", "--max-jerk", "50", "--samples", "0"], "--samples"),
    "samples 0 optimal": ([*G, "--timing", "optimal", "--samples", "0"], "--samples"),
    "samples 1e7": ([*G, "--samples", "10000000"], "--samples"),
    "size samples 2": (["size", "glowinski9", "--samples", "2"], "--samples"),
    "animate samples 1e7": (["animate", "glowinski9", "--motion", "variant1", "--samples", "10000000", "--out",
                             "{tmp}/a.html"], "--samples"),
    "sweep samples 0": (["sweep", "glowinski9", "--samples", "0"], "--samples"),
    "sweep workers 1000": (["sweep", "glowinski9", "--workers", "1000", "--backend", "process"], "--workers"),
    "lan xp 1e6 (beyond the SEA's travel)": (["linkage", "lan", "--theta-p", "10", "--theta-y", "0", "--xp", "1e6"],
                                             "--xp"),
    "lan xp inside its travel, D_p outside the stroke": (
        ["linkage", "lan", "--theta-p", "75", "--theta-y", "0", "--xp", "6"], "travel Table 2 gives the motors"),
    "lan dp -40 (outside the stroke)": (["linkage", "lan", "--dp", "-40", "--dy", "0"], "--dp -40"),
    "lan theta-p -30 (Type 4: 1.07e8 N·m)": (["linkage", "lan", "--theta-p", "-30", "--theta-y", "0", "--ignore-rom"],
                                            "Type 4"),
    "lan theta-y 89.999 (474,145 N·m, 'singular: no')": (
        ["linkage", "lan", "--theta-p", "0", "--theta-y", "89.999", "--ignore-rom"], "output angles"),
    "lan forward onto Type 4": (["linkage", "lan", "--dp", "-49.752", "--dy", "-5.506", "--ignore-rom"], "Type 4"),
    "lan fp 1e300": (["linkage", "lan", "--theta-p", "10", "--theta-y", "0", "--fp", "1e300"], "--fp"),
    "lan-adaptive theta-p 200": (["linkage", "lan-adaptive", "--theta-p", "200", "--theta-y", "0", "--dx", "0", "--dy",
                                  "0", "--dz", "0"], "--theta-p"),
    "lan-adaptive theta-p 95, ROM ignored: beyond Type 5": (
        ["linkage", "lan-adaptive", "--theta-p", "95", "--theta-y", "0", "--dx", "0", "--dy", "0", "--dz", "0",
         "--ignore-rom"], "Type 5"),
    "lan-adaptive ra 1e300": (["linkage", "lan-adaptive", "--theta-p", "10", "--theta-y", "0", "--dx", "0", "--dy", "0",
                               "--dz", "0", "--ra", "1e300"], "--ra"),
    "synth lan motor-force 1e300": (["synth", "lan", "--motor-force", "1e300"], "--motor-force"),
    "synth lan motor-force 0": (["synth", "lan", "--motor-force", "0"], "--motor-force"),
    "synth lan motor-force nan": (["synth", "lan", "--motor-force", "nan"], "--motor-force"),
    "synth lan motor-force inf": (["synth", "lan", "--motor-force", "inf"], "--motor-force"),
    "synth lan seed -1": (["synth", "lan", "--seed", "-1"], "--seed"),
    "synth bones upper arm 1e9": (["synth", "bones", "--upper-arm-mm", "1e9"], "--upper-arm-mm"),
    "bones theta nan": (["linkage", "bones", "--theta", "0", "nan", "0", "0"], "--theta"),
    "bones param 1e300": (["linkage", "bones", "--theta", "0", "10", "30", "40", "--param1-in", "1e300"], "--param1-in"),
    "cramer theta inf": (["linkage", "cramer", "--theta", "inf", "0", "0"], "--theta"),
    "springs negative mass": (["springs", "ntu4", "--tbw", "-80", "--upper-arm", "280", "--forearm", "350",
                               "--com-upper", "150", "--com-forearm", "150", "--payload", "1"], "--tbw"),
    "springs 1e9 mm arm": (["springs", "ntu4", "--tbw", "80", "--upper-arm", "1e9", "--forearm", "350",
                            "--com-upper", "150", "--com-forearm", "150", "--payload", "1"], "--upper-arm"),
    "springs CoM beyond the arm": (["springs", "ntu4", "--tbw", "80", "--upper-arm", "280", "--forearm", "350",
                                    "--com-upper", "300", "--com-forearm", "150", "--payload", "1"], "centre of mass"),
    "springs payload nan": (["springs", "ntu4", "--subject", "male", "--payload", "nan"], "--payload"),
    "lan-dynamics negative mass": (["lan-dynamics", "--arm-mass", "-2", "--arm-com", "135"], "--arm-mass"),
    "catalog max-winding -400": (["catalog", "drives", "--motor", "MM_267121", "--max-winding-C", "-400"],
                                 "--max-winding-C"),
    "catalog limit 0": (["catalog", "list", "--limit", "0"], "--limit"),
    "size ambient below absolute zero": (["size", "glowinski9", "--ambient", "-300"], "--ambient"),
    "size top 0": (["size", "glowinski9", "--top", "0"], "--top"),
    "negative number in exponent notation is a value": (["linkage", "lan", "--theta-p", "-1e1", "--theta-y", "0",
                                                         "--json"], None),
}


@pytest.mark.parametrize("name", sorted(REPRODUCTIONS))
def test_issue_12_reproduction(run, tmp_path, name):
    argv, words = REPRODUCTIONS[name]
    r = run([a.replace("{tmp}", str(tmp_path)) for a in argv])
    if words is None:
        check_output(("linkage", "lan"), argv, r)
        lan_torques_bounded(r)
        assert r.printed[-1]["theta_p_deg"] == -10.0
        return
    one_line_refusal(r, words)
    assert not (tmp_path / "a.html").exists()


def test_lan_torque_bound_holds_over_the_rom_and_bites_only_near_singularities():
    """Assumption 13 of lan/mechanism.py, measured: ROM max 0.31 m; beyond 0.62 m, within 6 deg of a singularity."""
    from exo_opt.devices.lan import mechanism as lan
    from exo_opt.errors import ExoOptError

    d = lan.table2_design()
    TP, TY = lan.rom_grid(96, 111)
    arm = lan.moment_arm(d, lan.inverse_unchecked(d, TP, TY))
    assert 0.30 < float(np.max(arm)) <= lan.ROM_MAX_MOMENT_ARM_M  # the figure the bound (twice it) is built on
    rng = np.random.default_rng(1)
    tp, ty = rng.uniform(-40, 100, 6000), rng.uniform(-90, 90, 6000)
    arm = lan.moment_arm(d, lan.inverse_unchecked(d, np.radians(tp), np.radians(ty)))
    worst, seen = 0.0, 0
    for k in np.flatnonzero(arm > lan.MAX_MOMENT_ARM_M):
        try:
            s = lan.solve_inverse(d, np.radians(tp[k]), np.radians(ty[k]))
        except ExoOptError:
            continue
        seen += 1
        ns = lan.nearest_singularity(d, s.theta_p, s.theta_y)
        worst = max(worst, min(abs(r.distance_deg) for r in ns.all if r.distance_deg is not None))
        with pytest.raises(ExoOptError, match="singularity"):
            lan.check_transmission(d, s)
    assert seen > 20 and worst < 7.0


def test_lan_type8_distance_is_exact():
    from exo_opt.devices.lan import mechanism as lan

    d = lan.table2_design()
    ns = lan.nearest_singularity(d, 0.0, np.radians(89.5))
    assert ns.nearest.type == 8 and ns.singular
    assert abs(ns.nearest.distance_deg - 0.5) < 1e-6


def test_optimal_and_cosine_keep_or_refuse_max_acc(run):
    """Issue 12: --max-acc 4 with optimal and 1 with cosine were echoed while |a| reached 20.3 and 2.47 rad/s²."""
    r = run([*G, "--max-acc", "1", "--json"])
    one_line_refusal(r, "--max-acc")
    r = run([*G, "--timing", "optimal", "--max-acc", "4", "--samples", "41", "--json"])
    if r.code == 2:
        one_line_refusal(r, "max-acc", "acceleration")
        return
    res = r.printed[-1]
    assert np.max(np.abs(np.asarray(res["a"]))) <= 4.0 * (1 + 1e-6)
    assert max(res["peak_abs_acceleration"].values()) <= 4.0 * (1 + 1e-6)  # the dense check, not just the samples


# ----------------------------------------------------------------------------- aborts: in a subprocess


def write(folder: Path, name: str, text: str) -> str:
    (folder / name).write_text(text)
    return str(folder / name)


def test_hostile_models_and_files_never_abort(tmp_path):
    """Corrupted / non-physical SDF and URDF behind a design, NaN trajectories: exit 2, never a signal."""
    urdf = Path(PLANAR_URDF).read_text()
    design = Path(PLANAR).read_text()
    cases = {
        "garbage.urdf": "garbage <robot",
        "truncated.urdf": urdf[:700],
        "zero_mass.urdf": urdf.replace('<mass value="2.0"/>', '<mass value="0"/>', 1),
        "huge_mass.urdf": urdf.replace('<mass value="2.0"/>', '<mass value="1e300"/>', 1),
        "nan_mass.urdf": urdf.replace('<mass value="2.0"/>', '<mass value="nan"/>', 1),
        "far_com.urdf": urdf.replace('<origin xyz="0.15 0 0"', '<origin xyz="150 0 0"', 1),
        "binary.urdf": "\x00\xff\xfe",
        "neg_mass.sdf": '<?xml version="1.0"?><sdf version="1.7"><model name="m"><link name="base_link"><inertial>'
                        '<mass>-1</mass></inertial></link></model></sdf>',
    }
    assert cases["far_com.urdf"] != urdf, "the planar URDF's first CoM origin moved; update this test"
    for name, text in cases.items():
        write(tmp_path, name, text)
        toml = write(tmp_path, name + ".toml", design.replace("planar_arm.urdf", name))
        commands = [["design", "check", toml]]
        if name in ("zero_mass.urdf", "far_com.urdf"):  # the loads the pipeline shares: one timed run too
            commands.append(["torques", toml, "--motion", "raise", "--samples", "5"])
        for argv in commands:
            p = subprocess.run([sys.executable, "-m", "exo_opt", *argv], capture_output=True, text=True, timeout=120,
                               env={**os.environ, "EXO_OPT_NO_PROGRESS": "1"})
            assert p.returncode == 2, (name, p.returncode, p.stderr[-800:])
            assert "Traceback" not in p.stderr and p.stdout == ""
            lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
            assert len(lines) == 1 and name in lines[0], (name, p.stderr)
    traj = write(tmp_path, "t.json", json.dumps({"joints": ["shoulder", "elbow"], "t": [0, 1, 2],
                                                  "q": [[0, 0], [1e300, 0], [0, 0]]}))
    p = subprocess.run([sys.executable, "-m", "exo_opt", "animate", PLANAR_URDF, "--weld", "base_link", "--trajectory",
                        traj, "--out", str(tmp_path / "t.html")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "outside its limits" in p.stderr and not (tmp_path / "t.html").exists(), p.stderr


SOLVER_EXTREMES = [  # the solvers at the ends of the accepted ranges: a refusal or a verified result, never an abort
    [*G, "--timing", "toppra", "--max-acc", "1e-300", "--samples", "5"],
    [*G, "--timing", "toppra", "--max-acc", "1e6", "--max-vel", "1e3", "--samples", "5"],
    [*G, "--timing", "ruckig", "--max-acc", "1e-6", "--max-jerk", "1e-6", "--samples", "5"],
    [*G, "--timing", "optimal", "--corridor-deg", "1e-300", "--samples", "5"],
    [*G, "--timing", "toppra", "--max-acc", "4", "--max-tau", "z4=1e-300", "--samples", "5"],
]


def test_solver_extremes_in_a_subprocess():
    """One interpreter runs them in turn: a Drake / solver abort would end it with a signal."""
    script = ("import sys, json\nfrom exo_opt.cli import main\n"
              "for argv in json.loads(sys.argv[1]):\n"
              "    try:\n        code = main(argv)\n    except SystemExit as exc:\n        code = exc.code\n"
              "    print('EXIT', code, flush=True)\n")
    p = subprocess.run([sys.executable, "-c", script, json.dumps(SOLVER_EXTREMES)], capture_output=True, text=True,
                       timeout=300, env={**os.environ, "EXO_OPT_NO_PROGRESS": "1"})
    assert p.returncode == 0, (p.returncode, p.stderr[-2000:])  # negative: killed by a signal (an abort)
    codes = [int(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("EXIT")]
    assert len(codes) == len(SOLVER_EXTREMES) and set(codes) <= {0, 2}, (codes, p.stderr[-2000:])
    assert "Traceback" not in p.stderr
    assert codes[0] == 2 and "longer than 3600 s" in p.stderr  # 2.5e150 s of toppra is refused, not printed


@pytest.mark.parametrize("path,state,pairs", [
    (("linkage", "lan"), "exo_opt.devices.lan.tasks:LanState",
     {"--dp": "dp_mm", "--dy": "dy_mm", "--xp": "xp_mm", "--xy": "xy_mm", "--fp": "fp_N", "--fy": "fy_N"}),
    (("synth", "lan"), "exo_opt.devices.lan.tasks:SynthState",
     {"--motor-force": "motor_force_N", "--stroke": "stroke_mm", "--starts": "starts", "--seed": "seed"}),
    (("springs",), "exo_opt.devices.ntu4.tasks:SpringsState",
     {"--tbw": "tbw_kg", "--upper-arm": "upper_arm_mm", "--forearm": "forearm_mm", "--com-upper": "com_upper_mm",
      "--com-forearm": "com_forearm_mm", "--payload": "payload_kg"}),
])
def test_a_sweep_parameter_takes_the_range_of_its_cli_option(path, state, pairs):
    # a sweep config must accept and refuse what the command line does (the two had drifted: motor force
    # 1e5 vs 1e4 N, seed 2^31 vs 2^32, displacement 500 vs 1000 mm)
    from exo_opt.device import resolve

    cls = resolve(state)
    declared = cls.__dict__.get("parameters")  # a class attribute, or set by __init__
    params = {p.name: p for p in (declared if isinstance(declared, tuple) else cls().parameters)}
    actions = {flag(a): a for a in options(LEAVES[path])}
    for option, name in pairs.items():
        t, p = actions[option].type, params[name]
        assert (t.lo, t.hi, t.lo_open) == (p.lo, p.hi, p.lo_open), (option, t.describe(), p)
