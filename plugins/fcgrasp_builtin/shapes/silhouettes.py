"""The union of many projected triangles (a mesh silhouette) as one shapely geometry.

A mesh's projection is not one polygon per triangle: most triangles lie side by side with
a neighbour and form unfolded pieces of surface, and in a scene most pieces lie under
others. :func:`triangle_union` uses both:

1. **Points and orientation.** Projected points are compared exactly (unwelded copies of a
   vertex, and vertices one above the other, are one point). Each triangle is turned
   counter-clockwise by the exact sign of its orientation (``orient_points``); edge-on
   triangles cover no area and are dropped. When the faces form a closed surface (every
   directed edge is used as often as its reverse: :func:`is_cycle`), the view line through
   a covered point crosses the surface as often one way as the other, so the triangles of
   one orientation alone cover the silhouette (up to a set of no area): only the side with
   fewer triangles is kept, which halves the work and drops most folded patches.
2. **Patches.** Two triangles that are the only users of a segment and run it in opposite
   directions lie on its two sides, so they join one patch (connected components of that
   relation; the mesh's own edges are paired first, then segments of points that coincide
   in the projection, so a sheet above another still joins itself). A patch is bounded by
   its segments that did not pair. Patches are built by even-odd nesting of that boundary
   (GEOS ``build_area``, all of them in one call; a patch of one triangle is that
   triangle). A patch whose area is not the sum of its triangles' overlaps itself: one of
   at most ``FOLDED_AS_TRIANGLES`` triangles is replaced by its triangles, a larger one by
   the region where its boundary's winding number is positive (``outlines.fill_geometry``:
   covered by at least one of its triangles).
3. **Union, largest first, hidden pieces skipped.** Patches are taken by decreasing area:
   the ``FIRST`` largest are built and united, then each next batch (three times as many
   as came before) first drops the patches whose bounding box lies in the interior of the
   union so far (prepared GEOS ``contains_properly``: such a patch adds nothing), and only
   the rest are built and united with it.

The result is the union of the projected triangles up to the vertex repair of the folded
patches' fill (``outlines.VERTEX_TOL``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from fcgrasp.api import orient_points

from .outlines import fill_geometry

FOLDED_AS_TRIANGLES = 32
FIRST = 64


def point_ids(v2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct points of (V, d) (compared exactly: -0.0 and 0.0 are one point) and each
    row's index among them.

    Rows are grouped by a 64-bit mix of their coordinates' bit patterns (one integer sort,
    several times faster than a lexicographic sort of the columns); the rows of each group
    are then checked equal, and on a collision (distinct points with one mix) the
    lexicographic sort decides instead, so the grouping is exact either way."""
    v = np.ascontiguousarray(v2, dtype=np.float64) + 0.0  # -0.0 + 0.0 is 0.0
    if len(v) == 0:
        return v, np.zeros(0, dtype=np.int64)
    bits = v.view(np.uint64)
    h = bits[:, 0].copy()
    for col in range(1, v.shape[1]):
        h *= np.uint64(0x9E3779B97F4A7C15)  # wraps modulo 2**64
        h ^= bits[:, col] + (h >> np.uint64(29))
    order = np.argsort(h)
    s = v[order]
    new = np.r_[True, h[order][1:] != h[order][:-1]]
    if np.any(~new[1:] & np.any(s[1:] != s[:-1], axis=1)):  # a collision: sort the columns
        order = np.lexsort(v.T[::-1])
        s = v[order]
        new = np.r_[True, np.any(s[1:] != s[:-1], axis=1)]
    ids = np.empty(len(v), dtype=np.int64)
    ids[order] = np.cumsum(new) - 1
    return s[new], ids


def opposite_pairs(edges: np.ndarray, among: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Among the directed edges ``edges[among]`` (pairs of point ids below ``n``), the
    pairs (i, j) that are the only two copies of their segment and run opposite ways."""
    e = edges[among]
    forward = e[:, 0] < e[:, 1]
    key = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    order = np.argsort(key)  # the order within a segment's copies does not matter
    ks = key[order]
    start = np.nonzero(np.r_[True, ks[1:] != ks[:-1]])[0]
    two = start[np.diff(np.r_[start, len(ks)]) == 2]
    pair = two[forward[order[two]] != forward[order[two + 1]]]
    return among[order[pair]], among[order[pair + 1]]


def is_cycle(faces: np.ndarray) -> bool:
    """Do the faces (F, 3) form a closed surface: every directed edge (a, b) used as
    often as its reverse (b, a)?"""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    n = int(faces.max()) + 1
    fwd = np.sort(e[:, 0] * n + e[:, 1])
    back = np.sort(e[:, 1] * n + e[:, 0])
    return bool(np.array_equal(fwd, back))


def _ranges(starts: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """The concatenated index ranges [starts[k], stops[k])."""
    n = stops - starts
    if n.sum() == 0:
        return np.zeros(0, dtype=np.int64)
    offset = np.repeat(starts - np.r_[0, np.cumsum(n)[:-1]], n)
    return np.arange(int(n.sum())) + offset


def _build_areas(lines: np.ndarray) -> np.ndarray:
    """GEOS ``build_area`` of each multilinestring, in one call; where GEOS fails (the
    boundary of a folded patch can cross itself), one by one, None for the failures."""
    import shapely

    try:
        return shapely.build_area(lines)
    except shapely.errors.GEOSException:
        out = np.empty(len(lines), dtype=object)
        for k, g in enumerate(lines):
            try:
                out[k] = shapely.build_area(g)
            except shapely.errors.GEOSException:
                out[k] = None
        return out


class _Patches:
    """The patches of counter-clockwise triangles (module docstring, step 2), built on
    demand by :meth:`build`."""

    def __init__(self, pts: np.ndarray, fi: np.ndarray, vid: np.ndarray, where: str, size: float):
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        f = vid[fi]
        m = len(f)
        self.where, self.size = where, size
        tri = pts[f]
        area = 0.5 * np.abs(
            (tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
            - (tri[:, 1, 1] - tri[:, 0, 1]) * (tri[:, 2, 0] - tri[:, 0, 0])
        )
        face = np.tile(np.arange(m), 3)
        ei = np.concatenate([fi[:, [0, 1]], fi[:, [1, 2]], fi[:, [2, 0]]])
        edges = vid[ei]
        i, j = opposite_pairs(ei, np.arange(len(ei)), int(fi.max()) + 1)
        left = np.ones(len(edges), dtype=bool)
        left[i] = left[j] = False
        i2, j2 = opposite_pairs(edges, np.nonzero(left)[0], len(pts))
        i, j = np.concatenate([i, i2]), np.concatenate([j, j2])
        g = coo_matrix((np.ones(len(i)), (face[i], face[j])), shape=(m, m))
        self.n, patch = connected_components(g, directed=False)
        inner = np.zeros(len(edges), dtype=bool)
        inner[i] = inner[j] = True
        bnd = np.nonzero(~inner)[0]
        bnd = bnd[np.argsort(patch[face[bnd]], kind="stable")]
        self.seg = np.stack([pts[edges[bnd, 0]], pts[edges[bnd, 1]]], axis=1)
        self.seg_cuts = np.searchsorted(patch[face[bnd]], np.arange(self.n + 1))
        order = np.argsort(patch, kind="stable")
        self.tri = tri[order]
        self.tri_cuts = np.searchsorted(patch[order], np.arange(self.n + 1))
        self.ntri = np.diff(self.tri_cuts)
        self.area = np.bincount(patch, weights=area, minlength=self.n)
        lo = np.minimum.reduceat(self.tri.min(axis=1), self.tri_cuts[:-1], axis=0)
        hi = np.maximum.reduceat(self.tri.max(axis=1), self.tri_cuts[:-1], axis=0)
        self.bounds = np.concatenate([lo, hi], axis=1)

    def _triangles(self, ks: np.ndarray) -> np.ndarray:
        import shapely

        return shapely.polygons(self.tri[_ranges(self.tri_cuts[ks], self.tri_cuts[ks + 1])])

    def build(self, ks: np.ndarray) -> np.ndarray:
        """Shapely polygons whose union is the union of the patches ``ks``."""
        import shapely

        lone, multi = ks[self.ntri[ks] == 1], ks[self.ntri[ks] > 1]
        out = [self._triangles(lone)]
        if len(multi):
            at = _ranges(self.seg_cuts[multi], self.seg_cuts[multi + 1])
            which = np.repeat(np.arange(len(multi)), np.diff(self.seg_cuts)[multi])
            polys = _build_areas(
                shapely.multilinestrings(shapely.linestrings(self.seg[at]), indices=which)
            )
            got = shapely.area(polys)  # NaN where GEOS failed
            good = np.isclose(got, self.area[multi], rtol=1e-9, atol=0.0)
            out.append(polys[good])
            folded = multi[~good]
            small = self.ntri[folded] <= FOLDED_AS_TRIANGLES
            out.append(self._triangles(folded[small]))
            for k in folded[~small]:
                seg = self.seg[self.seg_cuts[k] : self.seg_cuts[k + 1]]
                piece, _, _ = fill_geometry(seg, "positive", self.where, gaps=None, size=self.size)
                if piece is not None:
                    out.append(np.array([piece], dtype=object))
        return np.concatenate(out)


def triangle_union(
    v2: np.ndarray,
    faces: np.ndarray,
    where: str,
    *,
    one_side: bool = True,
    same_3d: np.ndarray | None = None,
) -> tuple[Any, float]:
    """The union (a shapely geometry) of the triangles ``faces`` (F, 3) of the projected
    points ``v2`` (V, 2), and its size (the diagonal of its bounding box); (None, 0.0) if
    every triangle is edge-on. Module docstring; ``one_side=False`` keeps both sides of a
    closed surface (the same union, slower: for comparison). ``same_3d`` (V,): an id per
    vertex, equal for vertices at the same 3-D point (a visual mesh splits its vertices
    along texture seams), so that a surface closed in space is seen as closed."""
    import shapely

    pts, vid = point_ids(np.asarray(v2, dtype=np.float64))
    faces = np.asarray(faces, dtype=np.int64)
    o = orient_points(pts[vid[faces[:, 0]]], pts[vid[faces[:, 1]]], pts[vid[faces[:, 2]]])
    welded = faces if same_3d is None else np.asarray(same_3d, dtype=np.int64)[faces]
    if len(faces) and one_side and is_cycle(welded):  # one side covers it all
        side = 1 if np.count_nonzero(o > 0) <= np.count_nonzero(o < 0) else -1
        if not np.any(o == side):
            side = -side
        fi, o = faces[o == side], o[o == side]
    else:
        fi, o = faces[o != 0], o[o != 0]
    if len(fi) == 0:
        return None, 0.0
    fi = fi.copy()
    fi[o < 0] = fi[o < 0][:, ::-1]
    used = np.zeros(len(pts), dtype=bool)
    used[vid[fi].ravel()] = True
    lo, hi = pts[used].min(axis=0), pts[used].max(axis=0)
    size = float(np.hypot(*(hi - lo)))
    patches = _Patches(pts, fi, vid, where, size)
    order = np.argsort(-patches.area, kind="stable")
    done = min(FIRST, len(order))
    union = shapely.union_all(patches.build(order[:done]))
    while done < len(order):
        batch = order[done : 4 * done]
        shapely.prepare(union)
        box = shapely.box(*patches.bounds[batch].T)
        batch = batch[~shapely.contains_properly(union, box)]
        pieces = np.concatenate([np.array([union], dtype=object), patches.build(batch)])
        union = shapely.union_all(pieces)
        done *= 4
    return union, size
