"""A sweep's read-back and summary (exo_opt.sweeps.results.parse_cell, summary.worst_cases) and the runner's idle
hook (the summary's imports while a pool's workers run): faster code paths, the same values."""

import math
import time
import types

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_opt.sweeps import make_plan, parse_config, run_sweep
from exo_opt.sweeps.task import Param, Task
from exo_opt.sweeps.results import cell, parse_cell
from exo_opt.sweeps.summary import worst_cases


def _parse_cell_reference(text):
    """parse_cell as it was before its fast path for cells with a point (int() first, then float())."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _same(a, b) -> bool:
    return type(a) is type(b) and (a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)))


CELL_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(cell), st.integers().map(cell), st.booleans().map(cell),
    st.text(alphabet="0123456789.-+eE_ infnaINFtrue ", max_size=12), st.text(max_size=20),
    st.sampled_from(["1.", ".5", "1_0.5", " 1.5 ", "1.2.3", "nan.", "1e5", "-0.0", "١.٢", "12", "-3", "1_000"]))


@settings(max_examples=400, deadline=None)
@given(CELL_TEXT)
def test_parse_cell_reads_every_text_as_before(text):
    assert _same(parse_cell(text), _parse_cell_reference(text))


def _worst_cases_reference(plan, rows):
    """worst_cases as it was before its one-pass loop (max() / min() over the finite numbers of each column)."""
    ok = [r for r in rows if r["status"] == "ok"]
    axes = [*plan.config.grid, *plan.config.random]
    out = []
    for c in plan.columns:
        vals = [(r[c], r) for r in ok if isinstance(r.get(c), (int, float)) and not isinstance(r.get(c), bool)
                and math.isfinite(r[c])]
        if not vals:
            continue
        hi = max(vals, key=lambda t: t[0])
        lo = min(vals, key=lambda t: t[0])
        where = (lambda r: ", ".join(f"{a}={r[a]:g}" if isinstance(r[a], float) else f"{a}={r[a]}" for a in axes)
                 or f"point {r['point']}")
        out.append((c, hi[0], where(hi[1]), lo[0], where(lo[1])))
    return out


VALUE = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.sampled_from([0.5, -0.5, 1.0, 2.0, 0.0, -0.0]),
                  st.floats(allow_nan=True, allow_infinity=True), st.just("text"))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["ok", "ok", "error"]), VALUE, VALUE), max_size=25))
def test_worst_cases_are_the_first_row_at_the_maximum_and_minimum_as_before(cells):
    plan = types.SimpleNamespace(columns=("y", "z", "absent"),
                                 config=types.SimpleNamespace(grid={"x": None}, random={}))
    rows = [{"point": i, "x": 0.5 * i, "status": s, "y": y, "z": z} for i, (s, y, z) in enumerate(cells)]
    assert worst_cases(plan, rows) == _worst_cases_reference(plan, rows)


# a task whose points take 20 ms each (a sleep): long enough for both forked workers to be busy, whatever the load
def _slow_setup(model, loader):
    class S:
        parameters = (Param("x", "float", "a number"),)
        columns = ("y",)
        headline = ("y",)

        def check(self, names):
            pass
    return S()


def _slow_run(state, p):
    time.sleep(0.02)
    return {"y": p["x"] ** 2}


SLOW = Task("slow", "test", f"{__name__}:_slow_setup", f"{__name__}:_slow_run", models=("test",))


@pytest.mark.parametrize("raises", [False, True])
def test_the_idle_work_runs_once_while_the_pool_works_and_its_error_is_not_the_sweeps(tmp_path, monkeypatch, raises):
    """execute's idle: called once, after every worker has its chunks queued and before the last row arrives; an
    exception there does not end the sweep (the summary, done again after the last point, reports its own)."""
    from exo_opt.sweeps import runner

    calls = []
    real = runner.execute

    def execute(job, write, workers=None, client=None, progress=None, idle=None):
        seen = []

        def counting(rows):
            seen.extend(rows)
            write(rows)

        def work():
            calls.append(len(seen))
            if raises:
                raise RuntimeError("idle failed")
        assert idle is not None  # an output folder and figures: the summary's imports are offered
        return real(job, counting, workers, client, progress, work)

    monkeypatch.setattr("exo_opt.sweeps.execute", execute)
    monkeypatch.setattr(runner, "START_METHOD", "fork")  # ready at once: the test task lives in this module
    plan = make_plan(parse_config('[sweep]\ntask = "slow"\n[sweep.grid]\nx = { start = 0, stop = 1, num = 120 }\n',
                                  tmp_path / "c.toml"), {"slow": SLOW})
    out = run_sweep(plan, tmp_path / "two", workers=2, progress=False)
    assert out.ok == 120 and out.stats.mode == "pool"
    assert len(calls) == 1 and calls[0] < 120  # once, before the last rows: while the workers ran
    assert (tmp_path / "two" / "summary.png").exists()
    calls.clear()
    run_sweep(plan, tmp_path / "one", workers=1, progress=False)
    assert calls == []  # in this process: nothing runs beside the points
    assert (tmp_path / "one" / "results.csv").read_bytes() == (tmp_path / "two" / "results.csv").read_bytes()
    assert (tmp_path / "one" / "summary.md").read_text().split("\n")[5:] == \
        (tmp_path / "two" / "summary.md").read_text().split("\n")[5:]  # after the line with the run's seconds


# a task with awkward cells: text with commas, quotes and non-ASCII letters, infinities, error rows
def _text_setup(model, loader):
    class S:
        parameters = (Param("x", "float", "a number"),)
        columns = ("y", "t", "big")
        headline = ("y",)

        def check(self, names):
            pass
    return S()


def _text_run(state, p):
    k = round(p["x"] * 20)
    if k % 7 == 3:
        raise ValueError(f'point {k}: "no", not, this one')
    return {"y": p["x"] ** 2, "t": ["a,b", 'say "hi"', "Größe µ", "", "plain"][k % 5], "big": math.inf if k % 4 else -k}


TEXT = Task("text", "test", f"{__name__}:_text_setup", f"{__name__}:_text_run", models=("test",))


def test_the_rows_kept_in_memory_are_the_file_read_back_after_a_fresh_run_and_a_resume(tmp_path):
    """results.csv is rewritten at the end, and the summary drawn, from the rows kept in memory as written
    (CsvSink.rows): the same bytes and values as reading the file back, rows kept by --resume included."""
    from exo_opt.sweeps.results import load_results

    cfg = '[sweep]\ntask = "text"\n[sweep.grid]\nx = { start = 0, stop = 1, num = 21 }\n'
    plan = make_plan(parse_config(cfg, tmp_path / "c.toml"), {"text": TEXT})
    full = run_sweep(plan, tmp_path / "full", workers=1, progress=False)
    text = (tmp_path / "full" / "results.csv").read_text(encoding="utf-8")
    assert full.finished == 21 and 0 < full.ok < 21 and '"a,b"' in text and '""hi""' in text
    assert full.rows == load_results(tmp_path / "full" / "results.csv")
    lines = text.splitlines(keepends=True)
    part = tmp_path / "part"
    part.mkdir()
    (part / "config.toml").write_text(cfg)
    (part / "results.csv").write_text("".join([lines[0], *lines[15:], *lines[4:9]]), encoding="utf-8")  # any order
    resumed = run_sweep(plan, part, workers=1, resume=True, progress=False)
    assert resumed.skipped == 12 and resumed.finished == 21
    assert (part / "results.csv").read_bytes() == (tmp_path / "full" / "results.csv").read_bytes()
    assert resumed.rows == load_results(part / "results.csv") == full.rows
    assert (part / "summary.md").read_text().split("\n")[5:] == \
        (tmp_path / "full" / "summary.md").read_text().split("\n")[5:]
