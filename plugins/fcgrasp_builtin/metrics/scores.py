"""Grasp quality metrics: scores (K,) over triples (K, 3), higher is better.

Every metric is ``(fans, triples (K, 3), **options) -> (K,) float64``; docs/ranking.md gives
the formulas and conventions. The epsilon metrics are exactly 0 for the triples that the
exact oracle finds not in force closure and > 0 for the others.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from fcgrasp import Fans, hookimpl
from fcgrasp.options import Positive, Vec2

from . import compiled
from . import wrench_space as ws


def _triples(triples: np.ndarray) -> np.ndarray:
    return np.asarray(triples, dtype=np.int64).reshape(-1, 3)


def _wrench_metric(
    kernel: Callable[[np.ndarray], np.ndarray],
    fans: Fans,
    triples: np.ndarray,
    centroid: Sequence[float] | None,
    length: float | None,
    name: str,
    gated: bool = False,
) -> np.ndarray:
    """The kernel over every triple's six metric wrenches; gated: exactly 0 on the triples
    the exact oracle finds not in force closure, > 0 on the others."""
    w = ws.metric_wrenches(fans, ws.object_frame(fans, centroid, length, name))
    return ws.map_grasps(kernel, w, _triples(triples), fans.wrenches if gated else None)


def epsilon(
    fans: Fans,
    triples: np.ndarray,
    centroid: Vec2 | None = None,
    length: Positive | None = None,
    *,
    proven: bool = False,
) -> np.ndarray:
    """Ferrari-Canny L1 epsilon: radius of the largest origin ball in the six wrenches' hull.

    The compiled kernel (bit-for-bit :func:`wrench_space.l1_epsilon`); proven: every triple
    is known force closure (set by the host for a proven grasp set), the oracle is skipped.
    """
    w = ws.metric_wrenches(fans, ws.object_frame(fans, centroid, length, "epsilon"))
    t = np.asarray(triples).reshape(-1, 3)
    if not np.issubdtype(t.dtype, np.integer):
        t = _triples(t)
    return ws.map_triples(compiled.kernel(), w, t, None if proven else fans.wrenches)


def epsilon_linf(
    fans: Fans,
    triples: np.ndarray,
    centroid: Vec2 | None = None,
    length: Positive | None = None,
) -> np.ndarray:
    """L-infinity epsilon: largest origin ball in the Minkowski sum of the contact wrench sets."""
    return _wrench_metric(ws.linf_epsilon, fans, triples, centroid, length, "epsilon-linf", True)


def volume(
    fans: Fans,
    triples: np.ndarray,
    centroid: Vec2 | None = None,
    length: Positive | None = None,
) -> np.ndarray:
    """Volume of the convex hull of the six metric wrenches (L1 model)."""
    return _wrench_metric(ws.hull_volume, fans, triples, centroid, length, "volume")


def min_singular(
    fans: Fans,
    triples: np.ndarray,
    centroid: Vec2 | None = None,
    length: Positive | None = None,
) -> np.ndarray:
    """Smallest singular value of the grasp matrix of the three normal-force wrenches."""
    return _wrench_metric(ws.min_singular, fans, triples, centroid, length, "min-singular")


def triangle_area(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Area of the triangle of the three contact points."""
    p = ws.contact_points(fans)[_triples(triples)]
    u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def centroid_distance(fans: Fans, triples: np.ndarray, centroid: Vec2 | None = None) -> np.ndarray:
    """Minus the distance from the contact triangle's centroid to the object's centroid."""
    c = ws.object_frame(fans, centroid, 1.0, "centroid-distance").centroid
    mid = ws.contact_points(fans)[_triples(triples)].mean(axis=1)
    return -np.hypot(mid[:, 0] - c[0], mid[:, 1] - c[1])


@hookimpl
def register_metrics(register):
    register("epsilon", epsilon, "Ferrari-Canny L1 epsilon (largest ball in the wrench hull)")
    register("epsilon-linf", epsilon_linf, "epsilon of the L-infinity (Minkowski sum) model")
    register("volume", volume, "volume of the L1 wrench hull")
    register("min-singular", min_singular, "smallest singular value of the grasp matrix")
    register("triangle-area", triangle_area, "area of the contact triangle")
    register("centroid-distance", centroid_distance, "minus contact-centroid to object distance")
