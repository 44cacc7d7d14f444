"""Batched GJK distance (Gilbert, Johnson and Keerthi 1988) from query points to polytopes.

Written here, no collision library. Every row of the batch runs the GJK iteration at
once: the simplex (at most four support points) is kept in fixed slots with an active
mask, and the closest point of the simplex to the query is found by the distance
sub-algorithm in its plain form: the affine projection onto every face (all 15 non-empty
subsets of the four slots), keeping the nearest projection whose barycentric coordinates
are all non-negative. The face it lies on becomes the next simplex; the support point of
the polytope in the direction of the query is added.

A row stops when the simplex contains the query (distance below tolerance), or when the
support point is already a vertex of the face the closest point lies on. In exact
arithmetic that vertex test is GJK's optimality condition: the offset v is orthogonal to
the face, so every point p of the polytope has ``v . p >= v . v`` and the face's closest
point is the polytope's. It is decided on point indices, so rounding cannot keep it from
firing (a gap test ``|v|^2 - v . s`` alone can stay at rounding level forever). A gap
test below ``1e-12 |v|^2`` stops a row too.

A row that has not stopped after ``MAX_ITER`` iterations (the sub-algorithm's tolerance
can make a float GJK cycle between faces) is not given its last iterate: its distance is
computed again by enumeration, a finite method (``nearest_by_enumeration``).
"""

from __future__ import annotations

from itertools import combinations
from typing import NamedTuple

import numpy as np

_SUBSETS = [s for k in (1, 2, 3, 4) for s in combinations(range(4), k)]
MAX_ITER = 32
_LAM_TOL = 1e-12


class GJKResult(NamedTuple):
    """Per row: offset v (K, 3) from the query to the closest point, its norm (K,), and the
    size (K,), smallest barycentric weight (K,) and points (K, 4) of the final simplex (face
    of the hull): indices into the row's points, the first ``size`` of them, then -1."""

    v: np.ndarray
    dist: np.ndarray
    size: np.ndarray
    min_weight: np.ndarray
    simplex: np.ndarray


def _affine_projection(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Projection of the origin onto the affine hulls of the point sets pts (K, r, 3).

    Returns (lam (K, r) barycentric coordinates, proj (K, 3), ok (K,)): ok is False where
    the r points are (nearly) affinely dependent, and lam and proj are then meaningless.
    """
    k, r = pts.shape[:2]
    if r == 1:
        return np.ones((k, 1)), pts[:, 0], np.ones(k, dtype=bool)
    y0 = pts[:, 0]
    e = pts[:, 1:] - y0[:, None]  # (K, r-1, 3)
    if r == 4:
        # Tetrahedron: solve y0 + E^T mu = 0 directly (Gram would square the condition of
        # the flat, torque-dominated tetrahedra of wrench sets).
        mat = np.swapaxes(e, 1, 2)
        size = np.prod(np.linalg.norm(e, axis=2), axis=1)
        ok = np.abs(np.linalg.det(mat)) > 1e-10 * size
        rhs = -y0
    else:
        mat = np.einsum("kid,kjd->kij", e, e)
        size = np.prod(np.diagonal(mat, axis1=1, axis2=2), axis=1)
        ok = np.linalg.det(mat) > 1e-20 * size  # sine of the face's angles > 1e-10
        rhs = -np.einsum("kid,kd->ki", e, y0)
    mat = np.where(ok[:, None, None], mat, np.eye(r - 1))
    mu = np.linalg.solve(mat, rhs[..., None])[..., 0]
    lam = np.concatenate([1 - mu.sum(axis=1, keepdims=True), mu], axis=1)
    return lam, y0 + np.einsum("ki,kid->kd", mu, e), ok


def _nearest_of_subsets(y: np.ndarray, subsets, active: np.ndarray | None = None):
    """Nearest point to the origin over the simplices conv(y[:, s]) for s in subsets.

    y: (K, m, 3); active: optional (K, m) mask of usable points. Returns (v (K, 3),
    weights (K, m), used (K, m) bool): the nearest point, its barycentric weights and the
    points of the face it lies in the relative interior of.
    """
    k, m = y.shape[:2]
    best = np.full(k, np.inf)
    v = np.zeros((k, 3))
    weights = np.zeros((k, m))
    used = np.zeros((k, m), dtype=bool)
    for sub in subsets:
        idx = list(sub)
        valid = np.ones(k, dtype=bool) if active is None else active[:, idx].all(axis=1)
        if not valid.any():
            continue
        lam, proj, ok = _affine_projection(y[:, idx])
        valid &= ok & (lam >= -_LAM_TOL).all(axis=1)
        norm = (proj * proj).sum(axis=1)
        better = valid & (norm < best * (1 - 1e-12))
        best = np.where(better, norm, best)
        v[better] = proj[better]
        w = np.zeros((k, m))
        w[:, idx] = lam
        weights[better] = w[better]
        u = np.zeros((k, m), dtype=bool)
        u[:, idx] = True
        used[better] = u[better]
    return v, weights, used


def _used_indices(used: np.ndarray, ids: np.ndarray | None = None) -> np.ndarray:
    """(K, m) mask of a face's points -> (K, 4) their indices (``ids`` of them if given),
    in order, padded with -1."""
    order = np.argsort(~used, axis=1, kind="stable")[:, :4]
    idx = order if ids is None else np.take_along_axis(ids, order, axis=1)
    return np.where(np.take_along_axis(used, order, axis=1), idx, -1)


def _result(v: np.ndarray, weights: np.ndarray, used: np.ndarray) -> GJKResult:
    size = used.sum(axis=1)
    minw = np.where(used, weights, np.inf).min(axis=1)
    return GJKResult(v, np.sqrt((v * v).sum(axis=1)), size, minw, _used_indices(used))


def nearest_by_enumeration(points: np.ndarray, query: np.ndarray) -> GJKResult:
    """Distance from each query (K, 3) to the hull of its points (K, m, 3), by enumeration.

    By Caratheodory's theorem the nearest point of the hull lies in the hull of at most
    four of the points (at most three when the query is outside), so the hull's distance is
    the least distance to the simplices of every subset of one to four points; each is the
    affine projection onto the subset when its barycentric coordinates are non-negative.
    C(6,1) + ... + C(6,4) = 56 subsets for six points: finite, no iteration to converge.
    """
    m = points.shape[1]
    subsets = [s for r in range(1, min(m, 4) + 1) for s in combinations(range(m), r)]
    return _result(*_nearest_of_subsets(points - query[:, None], subsets))


def gjk_distance(points: np.ndarray, query: np.ndarray, tol: np.ndarray) -> GJKResult:
    """GJK from each query (K, 3) to the convex hull of its points (K, m, 3).

    tol: (K,) absolute distance below which the query counts as inside the hull. Rows GJK
    does not finish in ``MAX_ITER`` iterations are answered by ``nearest_by_enumeration``.
    """
    q = points - query[:, None]  # the hull seen from the query
    k = len(q)
    y = np.zeros((k, 4, 3))
    ids = np.full((k, 4), -1, dtype=np.int64)  # which point of q sits in each slot
    active = np.zeros((k, 4), dtype=bool)
    y[:, 0] = q[:, 0]
    ids[:, 0] = 0
    active[:, 0] = True
    v = q[:, 0].copy()
    size = np.ones(k, dtype=np.int64)
    minw = np.ones(k)
    face = active.copy()  # each row's slots in its last closest face (ids then unchanged)
    live = np.arange(k)
    for _ in range(MAX_ITER):
        if len(live) == 0:
            break
        vv, wts, used = _nearest_of_subsets(y[live], _SUBSETS, active[live])
        v[live] = vv
        size[live] = used.sum(axis=1)
        minw[live] = np.where(used, wts, np.inf).min(axis=1)
        face[live] = used
        d2 = (vv * vv).sum(axis=1)
        inside = d2 <= tol[live] ** 2
        j = np.argmin(np.einsum("kmd,kd->km", q[live], vv), axis=1)  # support in -v
        s = q[live, j]
        on_face = (used & (ids[live] == j[:, None])).any(axis=1)
        stalled = on_face | (d2 - (vv * s).sum(axis=1) <= 1e-12 * d2)
        go = ~(inside | stalled)
        # Next simplex: the used face, compacted to the first slots, plus the support point.
        order = np.argsort(~used, axis=1, kind="stable")
        ny = np.take_along_axis(y[live], order[..., None], axis=1)
        nid = np.take_along_axis(ids[live], order, axis=1)
        nact = np.take_along_axis(used, order, axis=1)
        slot = np.minimum(used.sum(axis=1), 3)
        rows = np.arange(len(live))
        ny[rows, slot] = s
        nid[rows, slot] = j
        nact[rows, slot] = True
        y[live[go]] = ny[go]
        ids[live[go]] = nid[go]
        active[live[go]] = nact[go]
        live = live[go]
    out = GJKResult(v, np.sqrt((v * v).sum(axis=1)), size, minw, _used_indices(face, ids))
    if len(live):
        fix = nearest_by_enumeration(points[live], query[live])
        for arr, new in zip(out, fix, strict=True):
            arr[live] = new
    return out
