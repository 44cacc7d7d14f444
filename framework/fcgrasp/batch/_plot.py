"""``DIR/summary.png``: the data set's distributions of K and of the best score."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .._atomic import replacing

__all__ = ["plot_summary"]


def _span(values: list[float]) -> tuple[float, float]:
    """The histogram's range: the values' own, widened when they (nearly) coincide.

    numpy cannot cut a range of a few ulps (objects whose best scores differ in the last bit)
    into finite-sized bins; such values are one bar, centred in a range 1e-6 of their size.
    """
    lo, hi = float(min(values)), float(max(values))
    pad = 1e-6 * max(abs(lo), abs(hi), 1e-300)
    if hi - lo > pad:
        return lo, hi
    return lo - pad, hi + pad


def plot_summary(rows: Iterable[Mapping[str, Any]], path: str | os.PathLike[str]) -> Path:
    """Histograms of K and best score over the ok rows, written (atomically) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")  # files only; never a window
    import matplotlib.pyplot as plt

    rows = list(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    ks = [r["K"] for r in ok]
    best = [r["best_score"] for r in ok if r["best_score"] is not None]
    failed = len(rows) - len(ok)
    fig, (ax_k, ax_s) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    for ax, values, label in ((ax_k, ks, "K (force-closure grasps)"), (ax_s, best, "best score")):
        if values:
            bins = min(30, max(5, len(values) // 4))
            ax.hist(values, bins=bins, range=_span(values), color="tab:blue")
        else:
            ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
        ax.set_xlabel(label)
        ax.set_ylabel("objects")
    fig.suptitle(f"{len(ok)} ok objects, {failed} failed")
    out = Path(path)
    try:
        with replacing(out) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
    finally:
        plt.close(fig)
    return out
