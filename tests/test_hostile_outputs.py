"""Hostile output paths and inputs of the output-writing commands: refused first, one line, exit 2, nothing written.

- every output option of every command (--out, --plot, --csv) is really tried before computing: a folder
  where no file can be made (root in /proc and /sys, where os.access says yes; a chmod 0o555 folder for
  other users) is refused with the option named, and a write that fails later (disk full) is one line too;
- all outputs of one command are written or none (--csv ok.csv --plot BAD leaves no ok.csv);
- an output name must carry the suffix of what is written (--csv README.md would overwrite the README);
- a folder given as an input file says it is a folder;
- `animate` plays only trajectories whose span and sample spacing a timed motion can have, and takes every
  timing law `torques` takes.
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import pytest

from exo_opt.cli import build_parser, main
from exo_opt.paths import REPO_ROOT

PLANAR = str(REPO_ROOT / "examples" / "planar_arm" / "planar_arm.toml")
EARLY = "cannot create a file in folder"  # the words of the check before computing (files.check_folder_writable)

# (command path, option) -> (fast base command line, the output name to give in a folder; "" = the folder itself)
OUTPUTS = {
    (("torques",), "--csv"): ([PLANAR, "--motion", "raise", "--samples", "21"], "x.csv"),
    (("torques",), "--plot"): ([PLANAR, "--motion", "raise", "--samples", "21"], "x.png"),
    (("size",), "--plot"): ([PLANAR, "--samples", "21"], "x.png"),
    (("linkage", "lan"), "--plot"): (["--theta-p", "10", "--theta-y", "5"], "x.png"),
    (("linkage", "lan-adaptive"), "--plot"): (["--theta-p", "10", "--theta-y", "5", "--dx", "1", "--dy", "2",
                                               "--dz", "3"], "x.svg"),
    (("linkage", "bones"), "--plot"): (["--theta", "0", "10", "30", "40"], "x.pdf"),
    (("linkage", "cramer"), "--plot"): (["--theta", "30", "-5", "40"], "x.png"),
    (("animate",), "--out"): ([PLANAR, "--motion", "raise", "--samples", "21"], "x.html"),
    (("catalog", "import-mgdb"), "--out"): (["{tmp}"], "mg.toml"),
    (("study",), "--out"): (["cramer"], ""),
    (("report",), "--out"): ([PLANAR], ""),
    (("sweep",), "--out"): (["{tmp}/c.toml", "--workers", "1", "--no-progress"], ""),
}
SWEEP_CONFIG = '[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.grid]\npayload_kg = [1, 2]\n'


def leaves(parser, path=()):
    """(command path, parser) of every leaf command."""
    subs = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    if not subs:
        yield path, parser
        return
    for name, p in subs[0].choices.items():
        yield from leaves(p, path + (name,))


def output_options():
    """(command path, option) of every option that names a file or folder the command writes."""
    found = set()
    for path, p in leaves(build_parser()):
        for a in p._actions:
            says_write = "write" in (a.help or "").lower() and a.type is Path
            if a.option_strings and (a.dest in ("out", "plot", "csv") or says_write):
                found.add((path, a.option_strings[0]))
    return found


def run(capsys, argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def refused(code, out, err, *names):
    assert code == 2, (code, err[-800:])
    assert "Traceback" not in err and err.count("\n") == 1 and out == "", err
    for n in names:
        assert n in err, (n, err)


def unwritable_folders(tmp_path) -> list[Path]:
    """Folders where no file can be made: /proc and /sys (os.access says yes to root), or a chmod 0o555 folder."""
    folders = [Path(p) for p in ("/proc", "/sys") if Path(p).is_dir() and not _can_create(Path(p))]
    if os.geteuid() != 0:
        ro = tmp_path / "read-only"
        ro.mkdir()
        ro.chmod(0o555)
        folders.append(ro)
    if not folders:
        pytest.skip("no folder here refuses new files (root without /proc and /sys)")
    return folders


def _can_create(folder: Path) -> bool:
    import tempfile

    try:
        fd, name = tempfile.mkstemp(dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(name)
    return True


def files_under(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# ----------------------------------------------------------------------------- 1. unwritable outputs


def test_every_output_option_is_covered():
    assert output_options() == set(OUTPUTS), "add the new output option to OUTPUTS (and check it before computing)"


@pytest.mark.parametrize("key", sorted(OUTPUTS), ids=lambda k: f"{' '.join(k[0])} {k[1]}")
def test_an_unwritable_output_is_refused_before_computing(capsys, tmp_path, key):
    (path, option), (base, name) = key, OUTPUTS[key]
    (tmp_path / "c.toml").write_text(SWEEP_CONFIG)
    argv_base = [*path, *(a.replace("{tmp}", str(tmp_path)) for a in base)]
    before = files_under(tmp_path)
    for folder in unwritable_folders(tmp_path):
        target = folder / name if name else folder
        code, out, err = run(capsys, [*argv_base, option, target])
        refused(code, out, err, option, str(folder), EARLY)
    assert files_under(tmp_path) == before + (["read-only"] if os.geteuid() != 0 else [])


def test_no_half_output_when_one_of_two_paths_is_unwritable(capsys, tmp_path):
    ok = tmp_path / "ok.csv"
    for folder in unwritable_folders(tmp_path):
        code, out, err = run(capsys, ["torques", PLANAR, "--motion", "raise", "--samples", "21", "--csv", ok,
                                      "--plot", folder / "x.png"])
        refused(code, out, err, "--plot", EARLY)
        assert not ok.exists()


def test_a_write_failing_after_the_check_is_one_line_and_writes_nothing(capsys, tmp_path, monkeypatch):
    """Disk full while writing the second output: one line naming it, exit 2, neither file, no temporary left."""
    import exo_opt.files as files

    stage = files._stage

    def full(path, data):
        if Path(path).suffix == ".png":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return stage(path, data)

    monkeypatch.setattr(files, "_stage", full)
    csv, png = tmp_path / "a.csv", tmp_path / "a.png"
    code, out, err = run(capsys, ["torques", PLANAR, "--motion", "raise", "--samples", "21", "--csv", csv,
                                  "--plot", png])
    refused(code, out, err, str(png), os.strerror(errno.ENOSPC), "nothing written")
    assert files_under(tmp_path) == []


def test_a_failing_write_of_every_writer_is_an_exo_opt_error(tmp_path, monkeypatch):
    """The atomic writers and the report writer turn an OSError into ExoOptError naming the path."""
    import exo_opt.files as files
    from exo_opt.errors import ExoOptError
    from exo_opt.report_writer import write_report

    def full(path, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files, "_stage", full)
    with pytest.raises(ExoOptError, match="a.csv"):
        files.write_text_atomic(tmp_path / "a.csv", "x\n")
    monkeypatch.undo()

    def full_text(self, *a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_text", full_text)
    with pytest.raises(ExoOptError, match="report"):
        write_report(tmp_path / "rep", "# r", {"x": 1})
    monkeypatch.undo()
    assert files_under(tmp_path) == []


# ----------------------------------------------------------------------------- 2. output names


@pytest.mark.parametrize("argv, option, suffix", [
    (["torques", PLANAR, "--motion", "raise", "--samples", "21", "--csv"], "--csv", ".csv"),
    (["torques", PLANAR, "--motion", "raise", "--samples", "21", "--plot"], "--plot", ".png"),
    (["animate", PLANAR, "--motion", "raise", "--samples", "21", "--out"], "--out", ".html"),
    (["catalog", "import-mgdb", "{tmp}", "--out"], "--out", ".toml"),
])
def test_an_output_name_without_its_suffix_is_refused_and_the_file_kept(capsys, tmp_path, argv, option, suffix):
    readme = tmp_path / "README.md"
    readme.write_text("keep me\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code, out, err = run(capsys, [*argv, readme])
    refused(code, out, err, option, str(readme), suffix)
    assert readme.read_text() == "keep me\n" and files_under(tmp_path) == ["README.md"]


def test_csv_with_its_suffix_is_written(capsys, tmp_path):
    code, out, err = run(capsys, ["torques", PLANAR, "--motion", "raise", "--samples", "21", "--csv",
                                  tmp_path / "T.CSV"])
    assert code == 0, err
    assert (tmp_path / "T.CSV").read_text().startswith("t_s,")


# ----------------------------------------------------------------------------- 3. a folder as an input file


@pytest.mark.parametrize("argv", [
    ["catalog", "list", "--catalog", "{dir}"],
    ["torques", PLANAR, "--motion-file", "{dir}"],
    ["torques", PLANAR, "--motion", "raise", "--drives", "{dir}"],
    ["torques", PLANAR, "--motion", "raise", "--parts-file", "{dir}"],
    ["animate", "{dir}/m.sdf", "--trajectory", "{dir}/m.sdf", "--out", "{tmp}/a.html"],
    ["sweep", "{dir}/c.toml"],
], ids=lambda a: " ".join(a[:2]))
def test_a_folder_given_as_an_input_file_says_it_is_a_folder(capsys, tmp_path, argv):
    folder = tmp_path / "afolder"
    for sub in ("m.sdf", "c.toml"):  # folders with a file's name
        (folder / sub).mkdir(parents=True)
    argv = [a.replace("{dir}", str(folder)).replace("{tmp}", str(tmp_path)) for a in argv]
    code, out, err = run(capsys, argv)
    refused(code, out, err, "is a folder; give a file")
    assert "does not exist" not in err


def test_the_readers_say_a_folder_is_a_folder(tmp_path):
    from exo_opt.errors import ExoOptError
    from exo_opt.files import read_json, read_toml

    for read in (read_json, read_toml):
        with pytest.raises(ExoOptError, match=f"thing {tmp_path} is a folder; give a file"):
            read(tmp_path, "thing")
        with pytest.raises(ExoOptError, match="does not exist"):
            read(tmp_path / "missing", "thing")


# ----------------------------------------------------------------------------- 4. trajectory span and spacing


@pytest.mark.parametrize("t, words", [
    ([0.0, 2e-300], "spans 2e-300 s"),
    ([0.0, 2e9], "spans 2e+09 s"),
    ([0.0, 0.9999e-3], "spans 0.0009999 s"),
    ([0.0, 3600.001], "spans 3600 s"),
    ([0.0, 1e-12, 1.0], "1e-12 s apart"),
])
def test_animate_refuses_a_trajectory_no_timed_motion_can_have(capsys, tmp_path, t, words):
    traj = tmp_path / "t.json"
    traj.write_text(json.dumps({"joints": ["z4_shoulder_flexion"], "t": t, "q": [[0.1 * k] for k in range(len(t))]}))
    out = tmp_path / "a.html"
    code, stdout, err = run(capsys, ["animate", "glowinski9", "--trajectory", traj, "--out", out])
    refused(code, stdout, err, str(traj), words, "0.001 s" if "spans" in words else "5e-09 s")
    assert not out.exists()


def test_the_trajectory_bounds_are_the_timing_laws_and_their_ends_are_accepted():
    import numpy as np

    from exo_opt.motion.profiles import MAX_SAMPLES
    from exo_opt.motion.timing import MAX_DURATION_S, MIN_DURATION_S
    from exo_opt.playback import MIN_SAMPLE_SPACING_S, check_trajectory

    assert MIN_SAMPLE_SPACING_S == MIN_DURATION_S / MAX_SAMPLES
    for t in ([0.0, MIN_DURATION_S], [5.0, 5.0 + MAX_DURATION_S], [0.0, MIN_SAMPLE_SPACING_S, 1.0], [7.0]):
        names, tt, q = check_trajectory(["j"], t, np.zeros(len(t)))
        assert tt.tolist() == t


# ----------------------------------------------------------------------------- 5. animate's timing laws


def test_animate_takes_every_timing_option_torques_takes():
    from exo_opt.motion.timing import TIMINGS

    def timing_options(path):
        p = dict(leaves(build_parser()))[path]
        return {a.option_strings[0]: (a.choices and tuple(a.choices), getattr(a.type, "describe", lambda: a.type)(),
                                      a.default) for a in p._actions
                if a.option_strings and a.option_strings[0] in ("--timing", "--duration", "--max-vel", "--max-acc",
                                                                "--max-jerk", "--max-tau", "--corridor-deg",
                                                                "--objective")}

    torques = timing_options(("torques",))
    assert timing_options(("animate",)) == torques and len(torques) == 8
    # size's are generated from exo_opt.motion.timing.OPTIONS: the same choices, ranges and defaults; no --max-tau
    # (the torques follow from the drives size chooses)
    assert timing_options(("size",)) == {k: v for k, v in torques.items() if k != "--max-tau"}
    assert tuple(timing_options(("animate",))["--timing"][0]) == TIMINGS


def test_animate_plays_the_minjerk_motion_torques_times(capsys, tmp_path):
    argv = [PLANAR, "--motion", "raise", "--samples", "21", "--timing", "minjerk", "--duration", "1.5", "--json"]
    code, out, err = run(capsys, ["animate", *argv, "--out", tmp_path / "a.html"])
    assert code == 0, err
    played = json.loads(out)
    code, out, err = run(capsys, ["torques", *argv])
    assert code == 0, err
    timed = json.loads(out)
    assert timed["timing"]["kind"] == "minjerk" and "minjerk timing" in played["title"]
    assert played["duration_s"] == timed["t"][-1] == 1.5
    assert played["frames"] == len(timed["t"])  # uniform samples at 13.3 frames/s: one frame each
