"""``bm``: convex-hull test with Qhull (scipy.spatial.ConvexHull), one triple at a time.

Substitution: Table 5.1's column BM (docs/benchmarks.md) names a method the source chapter does
not describe.
Under this name fcgrasp supplies the test used by GraspIt!-style planners: build the convex
hull of the six primitive wrenches with Qhull (C. B. Barber, D. P. Dobkin, H. Huhdanpaa,
"The Quickhull algorithm for convex hulls", ACM Trans. Math. Software 22(4), 1996) and
accept the grasp iff the origin is strictly inside every facet, i.e. every facet's plane
offset ``b`` in ``n . x + b <= 0`` (unit outward n) is below ``-1e-10 s`` (s = the set's
largest wrench norm).

Band (``_common``): the margin is ``-max b / s``. A set whose margin is within ``BAND`` of 0
is not answered by the hull but settled by the exact sign, and so is a set Qhull cannot
hull at all (flat input, or a Qhull precision error): neither is ever taken as "not closure"
by itself.

The band is widened where the conditioning's own rounding could move a margin by more
(a frame origin far from the contacts: ``_common.band_for``).

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly on the raw wrenches: for "not closure" the inner normal of
the facet with the largest offset, mapped back; for "closure" a tetrahedron chosen by
``_certify``; else the exact sign.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and how often the band settles a row: docs/testers.md, from the runs of
``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

import numpy as np
from fcgrasp import Fans

from ._common import FloatDecision, blockwise, condition, in_band

TOL = 1e-10
BAND = 1e-6


def hull_margin(w: np.ndarray) -> float:
    """(6, 3) wrenches -> ``-max b / s`` over the Qhull facets ``n . x + b <= 0``: positive
    iff the origin is strictly inside every facet; NaN when Qhull cannot build a 3-D hull."""
    return hull_facet(w)[0]


def hull_facet(w: np.ndarray) -> tuple[float, np.ndarray]:
    """``hull_margin`` and the unit outward normal n of the facet with the largest offset
    b (NaN when there is no hull): with b >= 0, every point has ``-n . x >= b >= 0``, the
    certificate of "not closure"."""
    from scipy.spatial import ConvexHull, QhullError  # when a test runs, not on registering

    try:
        hull = ConvexHull(w)
    except QhullError:
        return float("nan"), np.full(3, np.nan)
    scale = float(np.sqrt((w * w).sum(axis=1)).max())
    top = int(np.argmax(hull.equations[:, 3]))
    return float(-hull.equations[top, 3] / scale), hull.equations[top, :3]


def bm_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) raw wrenches -> the hull's answer, the rows within its band, and for "not
    closure" the outermost facet's inner normal, mapped back to the raw wrenches."""
    cond = condition(w, BAND)
    margin = np.full(len(w), np.nan)
    inner = np.full((len(w), 3), np.nan)
    for k, x in enumerate(cond.w):
        margin[k], normal = hull_facet(x)
        inner[k] = -normal
    closure = margin > TOL
    inner[closure] = np.nan
    return FloatDecision(closure, in_band(margin, cond.band), cond.raw_direction(inner))


def bm(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by Qhull: the origin strictly inside every hull facet, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference, tolerance and band: the module docstring; cost: docs/testers.md.
    Rows Qhull cannot hull, and rows within the band, get the exact sign.
    """
    return blockwise(bm_decision, fans, triples)
