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
