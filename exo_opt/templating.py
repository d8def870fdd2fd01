"""Report prose as templates: one Jinja2 environment per package, numbers in, words out.

Why Jinja2 (not ``string.Template``): study reports are tables and repeated paragraphs, so the templates need
loops and conditionals; with ``string.Template`` the loops would stay in Python and the prose with them
(issue 23, item 5). Templates live beside the code that computes their numbers, in a ``templates/`` folder of
the package (``exo_opt/devices/lan/templates/readme.md.j2``), and are shipped as package data.

Settings, chosen so a template reads like the Markdown it writes:
- ``StrictUndefined``: a name the result does not carry is an error, never an empty string in a report;
- ``keep_trailing_newline``, ``trim_blocks``, ``lstrip_blocks``: a ``{% ... %}`` line leaves no blank line;
- no autoescape: the output is Markdown, not HTML (the HTML report escapes its own values).

Filters: ``fmt`` formats a number with a Python format spec (``{{ tau | fmt(".2f") }}`` is ``f"{tau:.2f}"``),
``table`` renders a Markdown table from a header row and body rows (cells already strings).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence

import jinja2


def fmt(value, spec: str = "") -> str:
    """``format(value, spec)``: the f-string mini-language inside a template."""
    return format(value, spec)


def table(rows: Iterable[Sequence[object]], header: Sequence[object] | None = None, align: str | None = None) -> str:
    """A Markdown table: ``header`` (or the first row), a rule (``align`` like ``"lrr"``, default left), the rows."""
    body = [[str(c) for c in row] for row in rows]
    head = [str(c) for c in header] if header is not None else body.pop(0)
    rule = ["---:" if a == "r" else ":---:" if a == "c" else "---" for a in (align or "l" * len(head))]
    lines = [head, rule, *body]
    return "\n".join("| " + " | ".join(line) + " |" for line in lines)


@functools.cache
def environment(package: str) -> jinja2.Environment:
    """The Jinja2 environment that loads ``package``'s ``templates/`` folder (cached per package)."""
    env = jinja2.Environment(
        loader=jinja2.PackageLoader(package, "templates"),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    env.filters["fmt"] = fmt
    env.filters["table"] = table
    return env


def render(package: str, name: str, /, **values) -> str:
    """Render template ``name`` of ``package`` (e.g. ``render("exo_opt.devices.lan", "readme.md.j2", r=result)``)."""
    return environment(package).get_template(name).render(**values)
