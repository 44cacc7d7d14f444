"""``bm``: convex-hull test with Qhull (scipy.spatial.ConvexHull), one triple at a time.

Substitution: the seed's Table 5.1 column BM names a method the chapter does not describe.
Under this name fcgrasp supplies the test used by GraspIt!-style planners: build the convex
hull of the six primitive wrenches with Qhull (C. B. Barber, D. P. Dobkin, H. Huhdanpaa,
"The Quickhull algorithm for convex hulls", ACM Trans. Math. Software 22(4), 1996) and
accept the grasp iff the origin is strictly inside every facet, i.e. every facet's plane
offset ``b`` in ``n . x + b <= 0`` (unit outward n) is below ``-1e-10 s`` (s = the set's
largest wrench norm). A flat set (Qhull cannot build a 3-D hull) is not force closure.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

import numpy as np
from fcgrasp import Fans
from scipy.spatial import ConvexHull, QhullError

from ._common import per_triple

TOL = 1e-10


def bm_spans(w: np.ndarray) -> bool:
    """(6, 3) wrenches -> True iff the origin is strictly inside their Qhull hull."""
    try:
        hull = ConvexHull(w)
    except QhullError:
        return False  # flat or degenerate: no 3-D hull, so no interior
    scale = float(np.sqrt((w * w).sum(axis=1)).max())
    return bool((hull.equations[:, 3] < -TOL * scale).all())


def bm(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by Qhull: the origin strictly inside every hull facet, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.
    """
    return per_triple(bm_spans, fans, triples)
