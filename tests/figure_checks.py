"""Checks of matplotlib figures a user looks at: no text drawn over another."""

from __future__ import annotations

from itertools import combinations
from typing import Any


def _visible(texts: list[Any], renderer: Any) -> list[tuple[str, Any]]:
    return [
        (t.get_text(), t.get_window_extent(renderer))
        for t in texts
        if t.get_visible() and t.get_text().strip()
    ]


def text_overlaps(fig: Any) -> list[str]:
    """The pairs of texts of ``fig`` that overlap once it is drawn (as savefig draws it):
    the axes titles and the figure's title among themselves, and the tick labels of each
    axis among themselves (major and minor together)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    groups = []
    titles = [fig._suptitle] if fig._suptitle is not None else []
    for ax in fig.axes:
        titles += [ax.title, ax._left_title, ax._right_title]
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            ticks = [
                t.label1
                for t in axis.get_major_ticks() + axis.get_minor_ticks()
                if lo <= t.get_loc() <= hi
            ]
            groups.append(_visible(ticks, renderer))
    groups.append(_visible(titles, renderer))
    return [
        f"{a!r} overlaps {b!r}"
        for group in groups
        for (a, box_a), (b, box_b) in combinations(group, 2)
        if box_a.overlaps(box_b)
    ]
