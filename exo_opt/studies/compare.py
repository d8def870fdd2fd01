"""Our numbers beside a seed's: one verdict vocabulary and one comparison table for every study.

A study computes `Comparison` rows (plain data: the quantity, the seed's value and words, ours,
the verdict and its reason); its writer renders them with `comparison_table` into README.md and
with `comparison_json` into results.json. The verdicts, defined once here:

- "reproduced": ours equals the seed's value within the seed's printed precision (half a unit
  of its last printed digit, or the rounding the study states), or the seed's qualitative
  statement holds for ours.
- "reproduced within tolerance": ours lies within a stated tolerance wider than the printing,
  which the study justifies (a figure the seed calls "about", a geometry the seed does not give).
- "matches by construction (not a check)": ours equals the seed's because we took it as an
  input or chose a free parameter to meet it; counted as neither agreement nor deviation.
- "deviates (explained)": outside the tolerance, and the reason names the cause (a slip in the
  seed, or a reading of its data that does reproduce the value).
- "deviates (unexplained)": outside the tolerance; we did not find why.
- "not reproducible from the seed's data": the seed's own data cannot give its figure
  (they contradict it, or a number it needs is missing).
- "not in the seed": the seed gives no value to compare with; ours only.

The assumptions of each device are written once, as the numbered "Assumptions and deviations"
list of a module docstring; `assumptions` reads that list and `assumptions_markdown` renders it,
so a report never carries a second copy.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..report_writer import fmt, markdown_table


class Verdict(StrEnum):
    """How one of our numbers compares with the seed's (definitions in the module docstring)."""

    REPRODUCED = "reproduced"
    WITHIN_TOLERANCE = "reproduced within tolerance"
    BY_CONSTRUCTION = "matches by construction (not a check)"
    DEVIATES_EXPLAINED = "deviates (explained)"
    DEVIATES = "deviates (unexplained)"
    NOT_REPRODUCIBLE = "not reproducible from the seed's data"
    NOT_IN_SEED = "not in the seed"

    @property
    def agrees(self) -> bool:
        """True for the two verdicts that count as a reproduction."""
        return self in (Verdict.REPRODUCED, Verdict.WITHIN_TOLERANCE)


VERDICT_MEANING = {
    Verdict.REPRODUCED: "equal within the seed's printed precision (or the seed's statement holds)",
    Verdict.WITHIN_TOLERANCE: "within the stated tolerance, wider than the seed's printing",
    Verdict.BY_CONSTRUCTION: "an input, or a free choice of ours made to meet the seed's value",
    Verdict.DEVIATES_EXPLAINED: "outside the tolerance; the reason names the cause",
    Verdict.DEVIATES: "outside the tolerance; cause not found",
    Verdict.NOT_REPRODUCIBLE: "the seed's own data cannot give its figure",
    Verdict.NOT_IN_SEED: "the seed gives no value; ours only",
}


def judge(ok: bool, within: Verdict = Verdict.REPRODUCED, otherwise: Verdict = Verdict.DEVIATES) -> Verdict:
    """`within` if the check passed, else `otherwise`."""
    return within if ok else otherwise


def check_value(ours: Any, seed: Any, printed: float | None = None, tolerance: float | None = None,
                otherwise: Verdict = Verdict.DEVIATES) -> Verdict:
    """REPRODUCED if |ours - seed| <= `printed` (half a unit of the seed's last printed digit),
    WITHIN_TOLERANCE if <= `tolerance`, else `otherwise`; lists and tuples compare element by element."""
    diff = np.max(np.abs(np.asarray(ours, dtype=float) - np.asarray(seed, dtype=float)))
    slack = 1e-9 * max(1.0, float(np.max(np.abs(np.asarray(seed, dtype=float)))))
    if printed is not None and diff <= printed + slack:
        return Verdict.REPRODUCED
    if tolerance is not None and diff <= tolerance + slack:
        return Verdict.WITHIN_TOLERANCE
    return otherwise


@dataclass(frozen=True)
class Comparison:
    """One of our numbers beside the seed's.

    `seed` and `ours` are numbers, short texts as printed (None: none), tuples (a range, shown
    "low~high" as the seeds print them) or lists (values at several points, shown "a / b");
    `labels` are leading columns that say which case the row is (subject, payload, motion, ...).
    """

    quantity: str
    seed: Any
    ours: Any
    verdict: Verdict
    reason: str = ""
    seed_words: str = ""
    labels: Mapping[str, Any] = field(default_factory=dict)
    digits: int | None = None  # decimals shown for this row (default: the table's)

    @property
    def deviation_pct(self) -> float | None:
        """100 (ours - seed) / |seed| for two scalar numbers with seed != 0, else None."""
        if not (_is_number(self.seed) and _is_number(self.ours)) or float(self.seed) == 0.0:
            return None
        return 100.0 * (float(self.ours) - float(self.seed)) / abs(float(self.seed))


def _is_number(x: Any) -> bool:
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        return False
    return math.isfinite(float(x))


def _cell(value: Any, digits: int) -> str:
    if isinstance(value, tuple):
        return "~".join(fmt(v, digits) for v in value)
    if isinstance(value, list):
        return " / ".join(fmt(v, digits) for v in value)
    return fmt(value, digits)


def _deviation(row: Comparison) -> str:
    d = row.deviation_pct
    return "—" if d is None else f"{d:+.1f} %"


def comparison_table(rows: Sequence[Comparison], digits: int = 3, unit: str = "", words: bool = False,
                     label_headers: Mapping[str, str] | None = None, quantity_header: str = "quantity") -> str:
    """The markdown table: labels, quantity, seed, ours, deviation, [seed's words,] verdict, reason."""
    labels = list(rows[0].labels) if rows else []
    names = label_headers or {}
    u = f" ({unit})" if unit else ""
    headers = [names.get(k, k) for k in labels] + [quantity_header, f"seed{u}", f"ours{u}", "deviation"]
    headers += ["seed's words"] if words else []
    headers += ["verdict", "reason"]
    body = []
    for r in rows:
        d = digits if r.digits is None else r.digits
        line = [r.labels.get(k, "") for k in labels] + [r.quantity, _cell(r.seed, d), _cell(r.ours, d), _deviation(r)]
        line += [r.seed_words] if words else []
        body.append(line + [str(r.verdict), r.reason])
    return markdown_table(headers, body, digits)


def comparison_json(rows: Iterable[Comparison]) -> list[dict]:
    """results.json form of comparison rows: labels, quantity, seed, ours, deviation_pct, verdict, reason, seed_words."""
    return [{**dict(r.labels), "quantity": r.quantity, "seed": r.seed, "ours": r.ours,
             "deviation_pct": r.deviation_pct, "verdict": str(r.verdict), "reason": r.reason,
             "seed_words": r.seed_words} for r in rows]


def results_with_comparisons(results: Mapping[str, Any], comparisons: Mapping[str, Sequence[Comparison]]) -> dict:
    """A study's results.json: its numbers and, under "comparisons", every row with its verdict, by section."""
    return {**results, "comparisons": {k: comparison_json(v) for k, v in comparisons.items()}}


def tally(rows: Iterable[Comparison]) -> dict[str, int]:
    """Verdict -> number of rows, in the vocabulary's order (verdicts with no row left out)."""
    rows = list(rows)
    return {str(v): n for v in Verdict if (n := sum(r.verdict == v for r in rows))}


def agreement_sentence(rows: Sequence[Comparison], what: str = "cells") -> str:
    """"N of M cells reproduce" (+ how many match by construction)."""
    n_ok = sum(r.verdict.agrees for r in rows)
    n_built = sum(r.verdict == Verdict.BY_CONSTRUCTION for r in rows)
    extra = f" ({n_built} more match by construction)" if n_built else ""
    return f"{n_ok} of {len(rows)} {what} reproduce{extra}"


def verdict_legend(rows: Iterable[Comparison] | None = None) -> str:
    """A markdown list of the verdicts (those used in `rows`, or all) and what each means."""
    used = set(Verdict) if rows is None else {r.verdict for r in rows}
    return "\n".join(f"- **{v}**: {VERDICT_MEANING[v]}" for v in Verdict if v in used)


# ---------------------------------------------------------------- assumptions, written once

_HEADER = "Assumptions and deviations"
_ITEM = re.compile(r"^(\s*)(\d+)\.\s+(.*)$")


def assumptions(doc: str) -> list[str]:
    """The numbered items of the "Assumptions and deviations" list of a docstring, each one line.

    The list starts at the line beginning with that title (an underline of dashes is skipped) and
    runs to the end of the docstring; items are "N. text" at one indentation, continuation lines
    are more indented. Refuses a list whose numbers do not run 1, 2, 3, ...
    """
    if not doc or _HEADER not in doc:
        raise ValueError(f"docstring has no {_HEADER!r} list")
    lines = doc[doc.index(_HEADER):].splitlines()[1:]
    items: list[list[str]] = []
    indent = None
    for line in lines:
        if not line.strip() or set(line.strip()) == {"-"}:
            continue
        m = _ITEM.match(line)
        if m and (indent is None or len(m.group(1)) == indent):
            indent = len(m.group(1))
            if int(m.group(2)) != len(items) + 1:
                raise ValueError(f"assumption {m.group(2)} follows {len(items)}: renumber the list")
            items.append([m.group(3).strip()])
        elif items:
            items[-1].append(line.strip())
        else:
            raise ValueError(f"text before the first numbered assumption: {line.strip()!r}")
    if not items:
        raise ValueError(f"the {_HEADER!r} list has no numbered item")
    return [" ".join(parts) for parts in items]


def assumptions_markdown(doc: str, source: str) -> str:
    """The numbered list of `assumptions(doc)` as markdown, with the module it comes from."""
    from ..report_blocks import bullets  # the one list renderer of every report (the design report's too)

    return f"(From `{source}`, where each decision is made once.)\n\n{bullets(assumptions(doc), numbered=True)}"


def render_report(package: str, name: str, /, **values) -> str:
    """A study's report prose: template `name` of `package` (exo_opt.templating.render) with the comparison
    helpers above and `markdown_table` (exo_opt.report_writer) callable inside it, so the template holds the words and
    the headers, the writer only the numbers."""
    from ..templating import render

    return render(package, name, markdown_table=markdown_table, comparison_table=comparison_table,
                  agreement_sentence=agreement_sentence, verdict_legend=verdict_legend,
                  assumptions_markdown=assumptions_markdown, **values)
