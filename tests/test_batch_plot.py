"""The batch summary plot: histograms of K and of the best score (fcgrasp.batch._plot)."""

from __future__ import annotations

import numpy as np
import pytest
from fcgrasp.batch._plot import plot_summary


def _row(k: int, best: float | None, status: str = "ok") -> dict:
    return {"status": status, "K": k, "best_score": best}


@pytest.mark.parametrize(
    "best",
    [
        # three meshes whose best epsilon differ in the last bit (examples/batch.yaml's)
        [0.17367033648627694, 0.17367033648627697, 0.17367033648627697],
        [0.0, 0.0, 0.0],
        [1e300, np.nextafter(1e300, np.inf)],
    ],
)
def test_scores_that_nearly_coincide_are_one_bar(tmp_path, best):
    rows = [_row(100 + i, b) for i, b in enumerate(best)] + [_row(0, None, "failed")]
    out = plot_summary(rows, tmp_path / "summary.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.png"]  # no temporary left


def test_scores_of_one_value_read_without_an_offset_and_one_object_is_singular():
    """Three meshes' best epsilon is sin(alpha) to 7 digits: the score axis reads plain
    numbers (no "1e-7+1.7367e-1" offset), and a one-object batch says "1 ok object"."""
    from fcgrasp.batch._plot import summary_figure

    best = [0.17367033648627694, 0.1736703370, 0.1736703390]
    fig = summary_figure([_row(300_000 + i, b) for i, b in enumerate(best)])
    fig.canvas.draw()  # the tick labels and the offset text exist once drawn
    ax_s = fig.axes[1]
    assert ax_s.xaxis.get_offset_text().get_text() == ""
    labels = [t.get_text() for t in ax_s.get_xticklabels() if t.get_text()]
    assert labels and all(len(t) <= 7 for t in labels), labels
    one = summary_figure([_row(10, 0.5)])
    assert one._suptitle.get_text() == "1 ok object, 0 failed"
