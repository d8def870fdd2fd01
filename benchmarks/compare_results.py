"""Compare two report trees (e.g. `exo-opt study all` before and after a change): same numbers?

    python benchmarks/compare_results.py OLD_REPORTS NEW_REPORTS [--ignore KEY ...]

For every study folder in both trees: results.json byte-identical, or else a walk of both JSON trees
that prints, per key path (list indices folded to [*]), the largest relative change
|a - b| / max(|a|, |b|) of the numbers and the largest absolute change, and every non-numeric
difference (strings, booleans, null, missing keys); README.md byte-identical or its changed lines
(README.md holds every printed number, so an identical README means no printed digit moved); and the
figures (.png) and other files (e.g. playback pages) that differ. Exit status 1 when a non-numeric difference or a README change is found.
--ignore drops keys with that name everywhere (e.g. a wall time).
"""

from __future__ import annotations

import argparse
import difflib
import json
import sys
from pathlib import Path


def walk(a, b, path: str, changes: dict, ignore: set) -> None:
    """Fill changes[path] with (max relative, max absolute) numeric changes, or a list of other differences."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in ignore:
                continue
            if k not in a or k not in b:
                changes.setdefault(f"{path}.{k}", []).append("only in " + ("new" if k not in a else "old"))
                continue
            walk(a[k], b[k], f"{path}.{k}" if path else k, changes, ignore)
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            changes.setdefault(path, []).append(f"length {len(a)} -> {len(b)}")
            return
        for x, y in zip(a, b):
            walk(x, y, f"{path}[*]", changes, ignore)
        return
    numeric = (int, float)
    if isinstance(a, numeric) and isinstance(b, numeric) and not isinstance(a, bool) and not isinstance(b, bool):
        if a == b:
            changes.setdefault(path, (0.0, 0.0))
            return
        scale = max(abs(a), abs(b))
        rel, absolute = abs(a - b) / scale if scale > 0 else 0.0, abs(a - b)
        old = changes.get(path, (0.0, 0.0))
        if isinstance(old, list):
            return
        changes[path] = (max(old[0], rel), max(old[1], absolute))
        return
    if a != b:
        changes.setdefault(path, [])
        if isinstance(changes[path], tuple):
            changes[path] = []
        changes[path].append(f"{a!r} -> {b!r}"[:200])


def compare_study(old: Path, new: Path, ignore: set) -> bool:
    """Print the comparison of one study folder; True when no printed number or non-numeric value changed."""
    ok = True
    name = new.name
    ja, jb = old / "results.json", new / "results.json"
    if ja.read_bytes() == jb.read_bytes():
        print(f"{name}: results.json byte-identical")
    else:
        changes: dict = {}
        walk(json.loads(ja.read_text()), json.loads(jb.read_text()), "", changes, ignore)
        moved = {k: v for k, v in changes.items() if isinstance(v, list) or v[0] > 0}
        if not moved:
            print(f"{name}: results.json equal as numbers (differs only in formatting or ignored keys)")
        else:
            print(f"{name}: results.json differs in {len(moved)} of {len(changes)} key paths:")
            for k, v in sorted(moved.items(), key=lambda kv: (isinstance(kv[1], tuple), kv[0])):
                if isinstance(v, list):
                    ok = False
                    print(f"  {k}: NOT NUMERIC: {'; '.join(v[:3])}{' ...' if len(v) > 3 else ''}")
                else:
                    print(f"  {k}: max relative change {v[0]:.2e}, max absolute {v[1]:.2e}")
    ra, rb = old / "README.md", new / "README.md"
    if ra.read_bytes() == rb.read_bytes():
        print(f"{name}: README.md byte-identical (no printed number changed)")
    else:
        ok = False
        print(f"{name}: README.md differs:")
        for line in difflib.unified_diff(ra.read_text().splitlines(), rb.read_text().splitlines(), lineterm="", n=0):
            print("  " + line[:240])
    for what, files in (("figures", lambda d: d.glob("*.png")),
                        ("other files", lambda d: (p for p in d.iterdir() if p.is_file() and p.suffix != ".png"
                                                   and p.name not in ("README.md", "results.json")))):
        names = sorted({p.name for p in files(old)} | {p.name for p in files(new)})
        differ = [f for f in names if not ((old / f).exists() and (new / f).exists()) or (old / f).read_bytes() != (new / f).read_bytes()]
        if names:
            print(f"{name}: {len(names) - len(differ)} of {len(names)} {what} byte-identical" + (f"; differ: {', '.join(differ)}" if differ else ""))
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--ignore", action="append", default=[], help="a key name to skip everywhere (repeatable)")
    args = ap.parse_args(argv)
    names = sorted({p.parent.name for p in args.old.glob("*/results.json")} & {p.parent.name for p in args.new.glob("*/results.json")})
    if not names:
        print("no study folder with a results.json in both trees", file=sys.stderr)
        return 2
    ok = all([compare_study(args.old / n, args.new / n, set(args.ignore)) for n in names])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
