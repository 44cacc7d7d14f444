"""``gjk``: GJK distance from the origin to the hull of the six wrenches, vectorised, float.

Reference: E. G. Gilbert, D. W. Johnson, S. S. Keerthi, "A fast procedure for computing
the distance between complex objects in three-dimensional space", IEEE J. Robotics and
Automation 4(2):193-203, 1988; used as a force-closure test since the origin is interior
to the convex hull of the primitive wrenches iff the grasp is force closure.

Decision, per set of six wrenches W (scale s = largest wrench norm):

* GJK distance from the origin to conv(W) above 1e-10 s: not force closure.
* GJK stops with the origin inside a tetrahedron of W, every barycentric weight above
  1e-9: force closure (a tetrahedron's interior lies in the hull's interior).
* Otherwise the origin is on, or within tolerance of, the boundary of the simplex GJK
  found, which says nothing about the hull's boundary. Then the penetration depth (the
  distance from the origin to the nearest facet plane of conv(W), what EPA would return)
  decides: force closure iff it exceeds 1e-10 s. With six points the facets are found
  directly among the 20 planes through three of them (all other points on one side).

Band: near each of these thresholds the float answer is not used. A tolerance answers
"not closure" for an origin inside by less than it, and rounding (mostly of the
conditioning, for a far frame origin) can move a margin by more. So a row whose deciding
margin is within ``BAND`` = 1e-6 s (10^4 above the tolerances) of its threshold is
``unsure`` and gets the exact sign of its raw wrenches (``_common.settled``): a GJK
distance in (1e-10 s, 1e-6 s]; in a GJK tetrahedron, a distance from the origin to one of
its face planes within 1e-6 s of 0 (a margin in units of s: the barycentric weight is that
distance over a height, small anywhere in a flat tetrahedron); a penetration depth within
1e-6 s of 0, or no facet (a hull flat within tolerance). A row GJK puts clearly outside
(distance above 1e-6 s) or clearly inside a tetrahedron keeps its float answer.

How often each path (and the band) decides: docs/testers.md (``measure_testers.py paths``).

The band is widened where the conditioning's own rounding could move a margin by more
(a frame origin far from the contacts: ``_common.band_for``).

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly on the raw wrenches: GJK's final tetrahedron for "closure"
(one chosen by ``_certify`` where the penetration depth decided), GJK's closest point or
the nearest facet's inner normal, mapped back, for "not closure"; else the exact sign.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from fcgrasp import Fans

from ._common import FloatDecision, blockwise, condition, in_band, scale_of
from ._gjk import gjk_distance

TOL = 1e-10
WEIGHT_TOL = 1e-9
# Half-width, in units of s, of the band around each threshold (distance, distance to the
# faces of GJK's tetrahedron, penetration depth) where the float answer is not used.
BAND = 1e-6
_PLANES = np.array(list(combinations(range(6), 3)))
_FACES = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])  # face i: opposite point i


def tetrahedron_depth(y: np.ndarray) -> np.ndarray:
    """(K, 4, 3) tetrahedra -> (K,) signed distance from the origin to the nearest face plane.

    Positive when the origin is on the inner side of every face (that of the opposite
    point), NaN for a face of zero area. The distance, not the barycentric weight: a weight
    is that distance over the opposite point's height, small for any point of a flat
    tetrahedron.
    """
    a, b, c = (y[:, _FACES[:, k]] for k in range(3))  # (K, 4, 3)
    nrm = np.cross(b - a, c - a)
    nn = np.linalg.norm(nrm, axis=-1)
    offset = (nrm * a).sum(axis=-1)  # n . a: the origin is on the side of sign(-offset)
    opposite = (nrm * y).sum(axis=-1) - offset  # n . (y_i - a)
    depth = -offset * np.sign(opposite) / np.where(nn > 0, nn, np.nan)
    return depth.min(axis=1)


def penetration_depth(w: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """(K, m, 3) points -> (K,) distance from the origin to the nearest hull facet plane.

    Positive when the origin is inside every facet, negative outside, -inf for a flat hull.
    tol: (K,) absolute tolerance for a point to count as on a plane.
    """
    return nearest_facet(w, tol)[0]


def nearest_facet(w: np.ndarray, tol: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``penetration_depth`` and the (K, 3) unit outward normal of the facet giving it
    (NaN for a flat hull): with the origin outside it, minus that normal has every point
    on its positive side, the certificate of "not closure"."""
    a, b, c = (w[:, _PLANES[:, k]] for k in range(3))  # (K, 20, 3)
    nrm = np.cross(b - a, c - a)
    nn = np.linalg.norm(nrm, axis=-1, keepdims=True)
    plane = nn[..., 0] > 1e-12 * scale_of(w)[:, None] ** 2
    nrm = nrm / np.where(nn > 0, nn, 1.0)
    side = np.einsum("kpd,kmd->kpm", nrm, w) - (nrm * a).sum(axis=-1)[..., None]  # (K, 20, m)
    t = tol[:, None, None]
    below = (side <= t).all(axis=-1)
    above = (side >= -t).all(axis=-1)
    flat = below & above
    facet = plane & (below | above) & ~flat
    # Outward normal: away from the points. The origin's depth is the offset a . n_out.
    offset = (nrm * a).sum(axis=-1)
    depths = np.where(facet, np.where(below, offset, -offset), np.inf)
    best = np.argmin(depths, axis=1)
    rows = np.arange(len(w))
    normal = np.where(below[rows, best, None], nrm[rows, best], -nrm[rows, best])
    has = facet.any(axis=1)
    depth = np.where(has, depths[rows, best], -np.inf)
    return depth, np.where(has[:, None], normal, np.nan)


def gjk_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) wrenches -> GJK's answer (the origin strictly inside conv(W)) and its band.

    ``closure`` is the float method's own answer; ``unsure`` marks the rows whose deciding
    margin (distance outside, distance to the faces of GJK's tetrahedron inside, or
    penetration depth) is within ``BAND`` of its threshold (the module docstring). The
    certificates: GJK's closest point (outside) or the nearest facet's inner normal (origin
    outside it), mapped back to the raw wrenches; GJK's final tetrahedron (inside).
    """
    cond = condition(w, BAND)
    w, band = cond.w, cond.band
    s = scale_of(w)
    tol = TOL * s
    res = gjk_distance(w, np.zeros((len(w), 3)), tol)
    touching = res.dist <= tol
    tetra = touching & (res.size == 4)
    inside = tetra & (res.min_weight > WEIGHT_TOL)
    # Outside by less than the band (touching rows are decided below, by their own margin).
    unsure = ~touching & in_band(res.dist, band * s)
    tetra = np.where(inside[:, None], res.simplex, -1)
    direction = np.where(touching[:, None], np.nan, res.v)
    if inside.any():
        y = np.take_along_axis(w[inside], res.simplex[inside][..., None], axis=1)
        unsure[inside] = in_band(tetrahedron_depth(y), (band * s)[inside])
    rest = touching & ~inside
    if rest.any():
        depth, normal = nearest_facet(w[rest], tol[rest])
        inside[rest] = depth > tol[rest]
        # A hull flat within tolerance (depth -inf) with the origin on it is undecided too.
        unsure[rest] = in_band(depth, (band * s)[rest]) | np.isneginf(depth)
        direction[rest] = -normal
    return FloatDecision(inside, unsure, cond.raw_direction(direction), tetra)


def gjk(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by GJK distance (plus penetration depth on the boundary), in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.
    """
    return blockwise(gjk_decision, fans, triples)
