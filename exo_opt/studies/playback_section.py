"""The 3-D playback page of a study report: its file name and the README section that links it.

A study writes one page (exo_opt.playback) beside its figures through
`exo_opt.report_writer.write_report(..., files={PLAYBACK_FILE: page})`; several motions play in turn in
that one page, so a report carries the ~2.8 MB viewer once.
"""

from __future__ import annotations

PLAYBACK_FILE = "playback.html"
HEADING = "## 3-D playback"


def playback_section(page: str, what: str) -> str:
    """Markdown linking the page: what it shows, its size, how to open it."""
    mb = len(page.encode("utf-8")) / 1e6
    return (f"{HEADING}\n\n[{PLAYBACK_FILE}]({PLAYBACK_FILE}) ({mb:.1f} MB, self-contained: open it in a browser, "
            f"offline, no server): {what} The caption over the view lists when each motion starts and what each "
            "colour is; Open Controls > Animations replays, pauses or scrubs.\n")


def with_playback(readme: str, page: str, what: str) -> str:
    """The README with the playback section inserted before "## Assumptions and deviations" (else at the end)."""
    section = playback_section(page, what)
    marker = "\n## Assumptions and deviations"
    if marker in readme:
        head, tail = readme.split(marker, 1)
        return f"{head.rstrip()}\n\n{section}{marker}{tail}"
    return f"{readme.rstrip()}\n\n{section}"


def write_with_playback(report_dir, readme: str, results: dict, figures: dict, scene):
    """Write a study's report folder with its 3-D playback page beside the figures, linked from the README.

    scene: the device's scene module (exo_opt/devices/NAME/scene.py: `page()` -> the HTML, `ABOUT` -> what it
    shows). The figures
    pass exo_opt.plots.check_figures (a labelled y axis with its unit on every panel) before anything is
    written; the folder is swapped in atomically (exo_opt.report_writer.write_report).
    """
    from ..plots import check_figures
    from ..report_writer import write_report

    page = scene.page()
    return write_report(report_dir, with_playback(readme, page, scene.ABOUT), results, check_figures(figures),
                        files={PLAYBACK_FILE: page})
