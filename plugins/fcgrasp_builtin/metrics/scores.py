"""Grasp quality metrics: scores (K,) over triples (K, 3), higher is better.

Every metric is ``(fans, triples (K, 3), **options) -> (K,) float64``; docs/ranking.md gives
the formulas and conventions. The epsilon metrics are exactly 0 for the triples that the
exact oracle finds not in force closure and > 0 for the others.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from fcgrasp import Fans, InputError, hookimpl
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


# Triangles the upper bound always uses (the two "one edge of each contact" triangles of
# like edges, the minimisers most often found on smooth objects), plus those minimising
# epsilon for the hint grasps, up to _BOUND_TRIANGLES in all.
_BOUND_BASE = (5, 14)  # (0, 2, 4) and (1, 3, 5) in combinations(range(6), 3) order
_BOUND_TRIANGLES = 6


def epsilon_upper_bound(
    fans: Fans,
    triples: np.ndarray,
    centroid: Vec2 | None = None,
    length: Positive | None = None,
    *,
    hint: np.ndarray | None = None,
    proven: bool = False,
) -> np.ndarray:
    """A proven upper bound of :func:`epsilon` per triple, several times cheaper.

    epsilon is the minimum of 20 candidate values (one per triangle of the six wrenches);
    the minimum over a subset of them, computed by the same operations, is >= it in
    floating point too. The subset: fixed triangles plus the minimisers of the ``hint``
    grasps (e.g. the best kept so far, whose minimisers resemble those of the grasps that
    can still beat them). For a ranking that keeps the top k: grasps whose bound is not
    above the k-th score so far need no exact score. Never below TINY (a non-closure
    grasp scores 0 <= bound), so ``proven`` changes nothing.
    """
    del proven  # the bound holds with or without closure
    w = ws.metric_wrenches(fans, ws.object_frame(fans, centroid, length, "epsilon"))
    t = np.asarray(triples).reshape(-1, 3)
    if not np.issubdtype(t.dtype, np.integer):
        t = _triples(t)
    qs = list(_BOUND_BASE)
    if hint is not None and len(hint):
        h = np.ascontiguousarray(np.asarray(hint).reshape(-1, 3))
        arg = np.empty(len(h), dtype=np.int64)
        compiled.l1_epsilon_subset(w, h, np.arange(20), np.empty(len(h)), arg)
        counts = np.bincount(arg[arg >= 0], minlength=20)
        for q in np.argsort(-counts, kind="stable"):
            if len(qs) >= _BOUND_TRIANGLES or counts[q] == 0:
                break
            if q not in qs:
                qs.append(int(q))
    out = np.empty(len(t))
    if len(t) and (t.min() < 0 or t.max() >= len(w)):
        raise InputError(f"triples: contact indices outside 0..{len(w) - 1}")
    if len(t):
        arg = np.empty(len(t), dtype=np.int64)
        compiled.l1_epsilon_subset(w, t, np.array(qs, dtype=np.int64), out, arg)
        np.maximum(out, ws.TINY, out=out)
    return out


epsilon.upper_bound = epsilon_upper_bound  # type: ignore[attr-defined]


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
