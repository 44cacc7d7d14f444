"""``bm``: convex-hull test with Qhull (scipy.spatial.ConvexHull), one triple at a time.

Substitution: the seed's Table 5.1 column BM names a method the chapter does not describe.
Under this name fcgrasp supplies the test used by GraspIt!-style planners: build the convex
hull of the six primitive wrenches with Qhull (C. B. Barber, D. P. Dobkin, H. Huhdanpaa,
"The Quickhull algorithm for convex hulls", ACM Trans. Math. Software 22(4), 1996) and
accept the grasp iff the origin is strictly inside every facet, i.e. every facet's plane
offset ``b`` in ``n . x + b <= 0`` (unit outward n) is below ``-1e-10 s`` (s = the set's
largest wrench norm). A set Qhull cannot build a 3-D hull of is not force closure when it
is exactly flat (rank < 3); a full-rank one is hulled again with joggle (``QJ``), and if
that fails the error is reported, never taken as an answer.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from fcgrasp import Fans
from fcgrasp.errors import InputError
from fcgrasp.predicates import orient3d
from scipy.spatial import ConvexHull, QhullError

from ._common import conditioned, triple_wrenches

TOL = 1e-10


def bm_spans(w: np.ndarray, options: str | None = None) -> bool | None:
    """(6, 3) wrenches -> True iff the origin is strictly inside their Qhull hull; None when
    Qhull cannot build a 3-D hull (flat input, or a precision error: :func:`bm` tells which)."""
    try:
        hull = ConvexHull(w, qhull_options=options)
    except QhullError:
        return None
    scale = float(np.sqrt((w * w).sum(axis=1)).max())
    return bool((hull.equations[:, 3] < -TOL * scale).all())


def _flat(w: np.ndarray) -> bool:
    """Whether the (6, 3) raw wrenches have rank < 3, decided exactly (every 3x3 minor 0)."""
    a, b, c = (w[list(ix)] for ix in zip(*combinations(range(6), 3), strict=True))
    return not np.any(orient3d(a, b, c))


def bm(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by Qhull: the origin strictly inside every hull facet, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.

    When Qhull cannot build the hull, the triple is "not closure" only if its wrenches are
    exactly flat (rank < 3: no interior). A full-rank set Qhull finds flat is hulled again
    with Qhull's joggle (``QJ``, input perturbed by about 1e-11 of its width) and decided
    with the same tolerance; if that fails too, an InputError, never a silent "no".
    """
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    w = conditioned(triple_wrenches(fans, t))
    out = np.zeros(len(t), dtype=bool)
    for r, x in enumerate(w):
        ok = bm_spans(x)
        if ok is None and not _flat(fans.wrenches[t[r]].reshape(6, 3)):
            ok = bm_spans(x, "QJ")  # full rank but nearly flat for Qhull: joggled input
            if ok is None:
                raise InputError(
                    f"bm: Qhull failed on triples[{r}] = {t[r].tolist()}, whose wrenches span "
                    "R^3 (a precision error, outside bm's float domain); use 'exact'"
                )
            ok = False
        out[r] = ok
    return out
