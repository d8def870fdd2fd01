"""plots.cached_text_layout's and _ticks_once's keys on a matplotlib whose get_figure takes no `root` argument
(3.7-3.9, which pyproject's matplotlib>=3.7 admits): the keys must not need 3.10's get_figure(root=True) (review
of issue 24: on those versions every text layout inside a study's drawing raised TypeError). Each key is the same
as with the 3.10 call (a figure's dpi: a subfigure's is its root's)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from exo_opt import plots


def test_keys_need_no_root_keyword(monkeypatch):
    fig = plt.figure(dpi=90)
    sub = fig.subfigures(1, 2)[1]
    ax = sub.add_subplot()
    ax.plot([0, 1], [0, 2])
    text = ax.set_title("panel")
    renderer = fig.canvas.get_renderer()
    want_text, want_ticks = plots._layout_key(text, renderer), plots._ticks_key(ax.xaxis)
    for artist in (text, ax):  # only these two: matplotlib itself calls get_figure(root=...) elsewhere
        monkeypatch.setattr(artist, "get_figure", lambda a=artist: a.figure, raising=False)
    assert plots._layout_key(text, renderer) == want_text
    assert plots._ticks_key(ax.xaxis) == want_ticks
    assert want_text[11] == 90 and want_ticks[3] == 90  # the root's dpi, through the subfigure
    plt.close(fig)
