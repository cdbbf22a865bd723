"""The figures (dynamics.figures): files written, PDFs reproducible, legends clear of the data.

A legend (or an inset) "hides data" when a point of a plotted line, inside the axes it belongs
to, falls in the legend's box on the canvas; lines are sampled densely between their vertices,
since a straight segment can cross a box with both ends outside it.
"""
from __future__ import annotations

import re

import numpy as np
import pytest




@pytest.fixture(scope="module")
def data():
    from dynamics import figures
    from dynamics.coefficients import load
    # one _Data for the module: the bifurcation diagram is computed once for every figure
    return figures._Data(load())


def _canvas_points(line, per_segment=20):
    xy = np.asarray(line.get_xydata(), dtype=float)
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) > 1 and line.get_linestyle() not in ("None", "none", "", " "):
        t = np.linspace(0, 1, per_segment, endpoint=False)
        dense = xy[:-1, None, :] + t[None, :, None] * (xy[1:] - xy[:-1])[:, None, :]
        xy = np.vstack([dense.reshape(-1, 2), xy[-1:]])
    return line.get_transform().transform(xy)


def _inside(box, p):
    return (p[:, 0] >= box.x0) & (p[:, 0] <= box.x1) & (p[:, 1] >= box.y0) & (p[:, 1] <= box.y1)


def _all_axes(fig):
    out = []
    for ax in fig.axes:
        out += [ax] + [a for a in ax.child_axes if a not in out]
    return out


def hidden_data(fig):
    """(what, axes title or label, number of data points) for every legend or inset box that
    covers plotted points; empty when nothing is hidden."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    axes = [ax for ax in _all_axes(fig) if ax.name != "3d"]
    boxes = [("figure legend", None, lg.get_window_extent(r)) for lg in fig.legends]
    boxes += [("legend", ax, ax.get_legend().get_window_extent(r)) for ax in axes
              if ax.get_legend() is not None]
    boxes += [("inset", ax, child.get_window_extent(r)) for ax in axes for child in ax.child_axes]
    found = []
    for what, owner, box in boxes:
        for ax in axes:
            if what == "inset" and ax is not owner:
                continue                        # an inset only covers its parent's data
            frame = ax.get_window_extent(r)
            for line in ax.get_lines():
                p = _canvas_points(line)
                p = p[_inside(frame, p)]        # clipped away: not drawn
                n = int(_inside(box, p).sum())
                if n:
                    found.append((what, ax.get_title() or ax.get_ylabel(), n))
    return found


def _legend_texts(fig):
    legends = list(fig.legends) + [ax.get_legend() for ax in _all_axes(fig)
                                   if ax.get_legend() is not None]
    return [t.get_text() for lg in legends for t in lg.get_texts()]


@pytest.mark.parametrize("name", ["fig2a", "fig6c", "fig4", "fig5", "fig6", "fig7"])
def test_legends_hide_no_data(data, name):
    import matplotlib.pyplot as plt

    from dynamics import figures
    fig = figures.figure(name, data)
    try:
        assert hidden_data(fig) == []
        texts = _legend_texts(fig)
        assert texts
        # legends speak words, not the paper's LaTeX labels ("fig:noshear", "eq. (quadratic ...)")
        for t in texts:
            assert not re.search(r"\b(fig|eq|sec|ssec)[:.]", t), t
        # axis labels of one figure share one size, whether mathematics or words
        sizes = {a.get_fontsize() for ax in fig.axes for a in (ax.xaxis.label, ax.yaxis.label)
                 if a.get_text()}
        assert len(sizes) == 1, sizes
    finally:
        plt.close(fig)


def test_check_finds_a_legend_on_a_curve():
    """The check itself: a legend put on top of a line is reported."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    x = np.linspace(0, 1, 5)
    ax.plot(x, x, label="diagonal")
    ax.legend(loc="center")
    try:
        assert hidden_data(fig)
    finally:
        plt.close(fig)


def test_fig7_names_every_colour(data):
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    from dynamics import figures
    fig = figures.figure("fig7", data)
    try:
        lg = fig.axes[0].get_legend()
        named = {mcolors.to_hex(h.get_color()) for h in lg.legend_handles}
        drawn = {mcolors.to_hex(ln.get_color()) for ax in fig.axes for ln in ax.get_lines()
                 if ln.get_linestyle() == "None" or ln.get_marker() not in ("None", "", None)}
        assert drawn <= named, drawn - named
    finally:
        plt.close(fig)


def test_written_and_reproducible(data, tmp_path):
    from dynamics import figures
    a = figures.render(data, tmp_path / "a", ["fig2a", "fig6c"])
    assert sorted(p.name for p in a) == ["fig2a.pdf", "fig2a.png", "fig6c.pdf", "fig6c.png"]
    for p in a:
        assert p.stat().st_size > 1000
        if p.suffix == ".pdf":
            assert b"CreationDate" not in p.read_bytes()
    # same data, same bytes (one figure again is enough: the date was the only varying part)
    figures.render(data, tmp_path / "b", ["fig2a"])
    pdfs = [(tmp_path / d / "fig2a.pdf").read_bytes() for d in "ab"]
    assert pdfs[0] == pdfs[1]
