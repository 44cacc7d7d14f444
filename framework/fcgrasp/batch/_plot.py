"""``DIR/summary.png``: the data set's distributions of K and of the best score.

Counts are integers, so both count axes have integer ticks, and K (an integer) is binned on
integer edges with integer ticks; tick labels use thousands separators and at most six
ticks per axis, so they fit under each other at any K.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import replacing
from ..errors import FcgraspError

__all__ = ["plot_summary", "summary_figure", "integer_bins"]


def integer_bins(values: list[int], most: int = 30) -> np.ndarray:
    """Histogram edges for integer ``values``: one bin per integer when the range is at most
    ``most`` wide, else at most ``most`` bins whose edges are integers (half-integers for
    one bin per integer, so each bar is centred on its value)."""
    lo, hi = int(min(values)), int(max(values))
    if hi - lo + 1 <= most:
        return np.arange(lo, hi + 2) - 0.5
    return np.unique(np.round(np.linspace(lo, hi + 1, most + 1)))


def _span(values: list[float]) -> tuple[float, float]:
    """The histogram's range: the values' own, widened when they (nearly) coincide.

    numpy cannot cut a range of a few ulps (objects whose best scores differ in the last bit)
    into finite-sized bins, and ticks over a range of 1e-7 read as an offset; values within
    0.1 % of each other are one bar, centred in a range 1 % of their size.
    """
    lo, hi = float(min(values)), float(max(values))
    scale = max(abs(lo), abs(hi), 1e-300)
    if hi - lo > 1e-3 * scale:
        return lo, hi
    # (nearly) one value: a range of 1 % of it, so that its ticks need four digits, not an
    # offset ("1e-7+1.7367e-1")
    mid = 0.5 * (lo + hi)
    return mid - 5e-3 * scale, mid + 5e-3 * scale


def plot_summary(rows: Iterable[Mapping[str, Any]], path: str | os.PathLike[str]) -> Path:
    """Histograms of K and best score over the ok rows, written (atomically) to ``path``.

    A file that cannot be written (a full disk, a file-size limit) raises FcgraspError, one
    line naming it and the OS error; nothing is left at ``path`` or beside it.

    >>> import os, tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> rows = [{"object": "a.stl", "status": "ok", "K": 120, "best_score": 0.12},
    ...         {"object": "b.stl", "status": "ok", "K": 480, "best_score": 0.05},
    ...         {"object": "c.stl", "status": "failed", "K": None, "best_score": None}]
    >>> png = plot_summary(rows, os.path.join(d.name, "summary.png"))
    >>> png.name, png.read_bytes()[:4]
    ('summary.png', b'\\x89PNG')
    >>> d.cleanup()
    """
    fig = summary_figure(rows)
    out = Path(path)
    try:
        with replacing(out) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
    except OSError as exc:
        reason = f"[Errno {exc.errno}] {exc.strerror}" if exc.errno else str(exc)
        raise FcgraspError(f"{out}: cannot write the plot: {reason}") from None
    return out


def summary_figure(rows: Iterable[Mapping[str, Any]]) -> Any:
    """The matplotlib Figure of :func:`plot_summary` (10 x 4 inches)."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import FuncFormatter, MaxNLocator, ScalarFormatter

    rows = list(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    ks = [int(r["K"]) for r in ok]
    best = [r["best_score"] for r in ok if r["best_score"] is not None]
    failed = len(rows) - len(ok)
    fig = Figure(figsize=(10, 4), layout="constrained")  # no pyplot: no window, no state
    ax_k, ax_s = fig.subplots(1, 2)
    thousands = FuncFormatter(lambda v, _: f"{v:,.0f}")
    for ax, values, label in ((ax_k, ks, "K (force-closure grasps)"), (ax_s, best, "best score")):
        if values:
            if ax is ax_k:
                ax.hist(
                    values,
                    bins=integer_bins(ks),
                    color="tab:blue",
                    edgecolor="white",
                    linewidth=0.5,
                )
            else:
                bins = min(30, max(5, len(values) // 4))
                ax.hist(
                    values,
                    bins=bins,
                    range=_span(values),
                    color="tab:blue",
                    edgecolor="white",
                    linewidth=0.5,
                )
        else:
            ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
        ax.set_xlabel(label)
        ax.set_ylabel("objects")
        ax.yaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
        ax.yaxis.set_major_formatter(thousands)
    ax_k.xaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
    ax_k.xaxis.set_major_formatter(thousands)
    ax_s.xaxis.set_major_locator(MaxNLocator(nbins=6))
    plain = ScalarFormatter(useOffset=False)
    plain.set_powerlimits((-4, 5))
    ax_s.xaxis.set_major_formatter(plain)
    fig.suptitle(f"{len(ok)} ok object{'' if len(ok) == 1 else 's'}, {failed} failed")
    return fig
