"""The plots (``/plots``): the score of the grasp at each rank, the histogram of all K
scores, and the time of each stage as a bar chart (one bar and one legend entry per stage,
in run order).

    /plots/score_by_rank          TimeSeriesView, on ``rank``
    /plots/score_histogram        BarChartView
    /plots/stage_timings/<stage>  BarChartView: ms of that stage, bar at its position
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..plan import STAGES
from .scene import Scene, View, send_ranked

__all__ = ["SCORES", "TIMINGS", "stage_order"]

_STAGE_COLOURS = [(70, 130, 230), (40, 190, 90), (255, 150, 40), (235, 45, 45), (170, 90, 220)]


def stage_order(timings: dict[str, float]) -> list[str]:
    """The stages in run order (pipeline stages first, then any others as logged)."""
    return [s for s in STAGES if s in timings] + [s for s in timings if s not in STAGES]


def _log_scores(rec: Any, scene: Scene) -> None:
    import rerun as rr

    g = scene.log.grasps
    if g is None or g.scores is None or not len(g.scores):
        return
    scores = g.scores
    hist, bins = np.histogram(scores, bins=min(40, max(1, len(scores))))
    rec.log(
        "/plots/score_histogram",
        rr.BarChart(hist, abscissa=(bins[:-1] + bins[1:]) / 2, widths=np.diff(bins)),
        static=True,
    )
    rec.log("/plots/score_by_rank", rr.SeriesLines(names="score"), static=True)
    if len(scene.ranked):
        send_ranked(rec, scene, "/plots/score_by_rank", rr.Scalars.columns(scalars=scene.scores))


def _log_timings(rec: Any, scene: Scene) -> None:
    import rerun as rr

    timings = scene.log.timings
    for k, stage in enumerate(stage_order(timings)):
        rec.log(
            f"/plots/stage_timings/{stage}",
            rr.BarChart(
                [timings[stage] * 1e3],
                abscissa=[float(k)],
                color=_STAGE_COLOURS[k % len(_STAGE_COLOURS)],
            ),
            static=True,
        )


def _scores_blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    return rrb.Vertical(
        rrb.TimeSeriesView(name="Score by rank", origin="/plots/score_by_rank"),
        rrb.BarChartView(
            name="Score histogram (grasps per score bin)", origin="/plots/score_histogram"
        ),
    )


def _timings_blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    if not scene.log.timings:
        return None
    return rrb.BarChartView(
        name="Stage timings (ms; bars in run order)",
        origin="/plots/stage_timings",
        plot_legend=rrb.PlotLegend(corner="LeftTop"),
    )


SCORES = View("scores", _log_scores, _scores_blueprint, column=2, share=2)
TIMINGS = View("stage timings", _log_timings, _timings_blueprint, column=2, share=1)
