"""Polygonal objects: validated vertex loops, arc length, corners and exact lattice contacts.

A :class:`PolygonShape` is the one polygon type every polygonal source builds (vertex lists,
CSV files, SVG/DXF outlines, mesh cross-sections). Its constructor validates the loops
with exact predicates (no self-intersection, no touching loops, holes inside the outer
boundary, each loop with three or more vertices and no zero-length edge, no NaN) and
orients them so that the material is on the left of every edge: the outer boundary
counter-clockwise, holes clockwise. The inward normal of an edge is then its direction
turned +90 degrees, for the outer boundary and for holes alike.

Every orientation decision is exact (:func:`orient_points`): decided from the exact signs
of its two products where they settle it, by a float value with a proven error bound where
that does, and otherwise by ``orient3d`` of homogeneous points ``(x, y, 1)``, the exact
sign of the 2-D orientation of three float points.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import InputError
from .predicates import orient3d
from .shape import Shape

__all__ = [
    "PolygonShape",
    "orient_points",
    "nest_loops",
    "segments_intersect",
]

CORNER_POLICIES = ("none", "bisector")


#: the float filter of :func:`orient_points`: |computed - exact| <= ORIENT2D_POINTS_BOUND
#: (|left| + |right|) + 2**-1000 (a rounded difference and product of differences: about 4u;
#: 8u is kept, u = 2**-53; the absolute term covers products that underflow)
ORIENT2D_POINTS_BOUND = 8.0 * 2.0**-53


def orient_points(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact sign (int8) of the orientation of the 2-D points a, b, c (..., 2): +1 left turn.

    The orientation is ``L - R`` with ``L = (ax - cx)(by - cy)`` and ``R = (ay - cy)(bx - cx)``.
    A rounded difference of two floats has the sign of the exact one (zero only when they
    are equal), so the signs of L and R are exact; where they differ (an axis-aligned edge,
    a coincident point: most edge-on triangles of a mesh seen along an axis) the sign is
    decided without arithmetic. Where they agree, the float value with a proven error bound
    decides, and the rest go to ``orient3d`` of the homogeneous points ``(x, y, 1)``.

    >>> import numpy as np
    >>> a, b = np.array([[0, 0], [0, 0], [0, 0]]), np.array([[1, 0], [1, 0], [1, 0]])
    >>> orient_points(a, b, np.array([[0, 1], [0, -1], [2, 0]])).tolist()
    [1, -1, 0]
    """
    a, b, c = np.broadcast_arrays(*(np.asarray(p, dtype=np.float64) for p in (a, b, c)))
    ux, uy = a[..., 0] - c[..., 0], a[..., 1] - c[..., 1]
    vx, vy = b[..., 0] - c[..., 0], b[..., 1] - c[..., 1]
    sl = (np.sign(ux) * np.sign(vy)).astype(np.int8)  # NaN casts to 0: decided below
    sr = (np.sign(uy) * np.sign(vx)).astype(np.int8)
    sign = np.sign(sl - sr).astype(np.int8)
    with np.errstate(over="ignore", invalid="ignore"):
        left, right = ux * vy, uy * vx
        det = left - right
        bound = ORIENT2D_POINTS_BOUND * (np.abs(left) + np.abs(right)) + 2.0**-1000
        sure = (sl != sr) | (sl == 0) | (np.abs(det) > bound)
        sure &= np.isfinite(det) & np.isfinite(bound)
    same = (sl == sr) & (sl != 0)
    sign[same] = np.sign(det[same]).astype(np.int8)
    if not sure.all():

        def h(p: np.ndarray) -> np.ndarray:
            return np.concatenate([p, np.ones(p.shape[:-1] + (1,))], axis=-1)

        idx = np.nonzero(~sure)
        sign[idx] = orient3d(h(a[idx]), h(b[idx]), h(c[idx]))
    return sign


def _on_segment(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """For p collinear with segment ab: is p within its bounding box (closed)?"""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return np.all((lo <= p) & (p <= hi), axis=-1)


def segments_intersect(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(m,) bool: do the closed segments ab and cd (m, 2) share a point? Exact.

    >>> import numpy as np
    >>> a, b = np.array([[0, 0], [0, 0]]), np.array([[2, 2], [1, 0]])
    >>> segments_intersect(a, b, np.array([[0, 2], [0, 1]]), np.array([[2, 0], [1, 1]])).tolist()
    [True, False]
    """
    o1, o2 = orient_points(a, b, c), orient_points(a, b, d)
    o3, o4 = orient_points(c, d, a), orient_points(c, d, b)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    return (
        proper
        | ((o1 == 0) & _on_segment(a, b, c))
        | ((o2 == 0) & _on_segment(a, b, d))
        | ((o3 == 0) & _on_segment(c, d, a))
        | ((o4 == 0) & _on_segment(c, d, b))
    )


def _sweep_counts(lo: np.ndarray, hi: np.ndarray, axis: int) -> tuple[np.ndarray, ...]:
    order = np.argsort(lo[:, axis], kind="stable")
    xs = lo[order, axis]
    start = np.arange(len(order)) + 1
    stop = np.searchsorted(xs, hi[order, axis], side="right")
    return order, start, np.maximum(stop - start, 0)


def _candidate_pairs(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i, j), i != j unordered, of boxes [lo, hi] (E, 2) that overlap (closed).

    Sweep along the axis where fewer boxes overlap: boxes sorted by their low side; box i
    meets the boxes whose low side lies in its interval (found with searchsorted), then the
    other axis is compared. The sweep visits every pair that overlaps along its axis, which
    is quadratic on a meander of long parallel edges; when that count exceeds a few per
    box, an STR-tree (shapely/GEOS) of the boxes finds the overlapping pairs instead, at a
    cost that follows their number.
    """
    sweeps = [_sweep_counts(lo, hi, axis) for axis in (0, 1)]
    axis = int(sweeps[1][2].sum() < sweeps[0][2].sum())
    order, start, counts = sweeps[axis]
    if counts.sum() > 16 * len(lo) + 4096:
        import shapely

        boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
        i, j = shapely.STRtree(boxes).query(boxes)  # envelopes: degenerate boxes are fine
        i, j = i[i < j], j[i < j]
    else:
        i = np.repeat(np.arange(len(order)), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        i, j = order[i], order[start[i] + offs]
    keep = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)  # the exact closed test
    return i[keep], j[keep]


def _point_in_loop(p: np.ndarray, loop: np.ndarray) -> bool:
    """Is p (2,) strictly inside the simple loop (m, 2)? p must not lie on the loop."""
    a, b = loop, np.roll(loop, -1, axis=0)
    crosses = (a[:, 1] > p[1]) != (b[:, 1] > p[1])
    if not crosses.any():
        return False
    a, b = a[crosses], b[crosses]
    o = orient_points(a, b, np.broadcast_to(p, a.shape))
    up = b[:, 1] > a[:, 1]
    # the upward ray crossing count to +x: p left of an upward edge or right of a downward one
    return bool(np.count_nonzero(np.where(up, o > 0, o < 0)) % 2)


def _is_ccw(loop: np.ndarray) -> bool:
    """Orientation of a simple loop without collinear vertices, from its lowest-leftmost
    vertex (a convex vertex, so the turn there is the loop's orientation). Exact."""
    k = int(np.lexsort((loop[:, 0], loop[:, 1]))[0])
    m = len(loop)
    turn = orient_points(loop[[k - 1]], loop[[k]], loop[[(k + 1) % m]])  # (1,): see orient3d
    return bool(turn[0] > 0)


def nest_loops(loops: Sequence[np.ndarray]) -> np.ndarray:
    """Depth (L,) int64 of each of disjoint simple loops: how many other loops contain it.

    A square with a square hole, and a square apart:

    >>> import numpy as np
    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> nest_loops([6 * sq, 2 * sq + 2, 6 * sq + 10]).tolist()
    [0, 1, 0]
    """
    depth = np.zeros(len(loops), dtype=np.int64)
    lo = np.array([v.min(axis=0) for v in loops])
    hi = np.array([v.max(axis=0) for v in loops])
    for k, loop in enumerate(loops):
        p = loop[0]
        # only loops whose bounding box holds p can contain it
        (near,) = np.nonzero(np.all((lo <= p) & (p <= hi), axis=1))
        for ell in near:
            if ell != k and _point_in_loop(p, loops[ell]):
                depth[k] += 1
    return depth


def _clean_loop(raw: Any, where: str) -> np.ndarray:
    """One loop as (m, 2) float64, closing duplicate removed, collinear vertices merged."""
    try:
        v = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{where}: expected a list of [x, y] vertices") from None
    if v.ndim != 2 or v.shape[1] != 2:
        raise InputError(f"{where}: expected a list of [x, y] vertices, got shape {v.shape}")
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{where}: vertex {i} is not finite: {v[i].tolist()}")
    if len(v) > 1 and np.array_equal(v[0], v[-1]):
        v = v[:-1]  # a closed polyline repeats its first vertex
    if len(v) < 3:
        raise InputError(f"{where}: a polygon needs at least three vertices, got {len(v)}")
    same = np.all(v == np.roll(v, -1, axis=0), axis=1)
    if same.any():
        i = int(np.argmax(same))
        raise InputError(
            f"{where}: zero-length edge from vertex {i} to vertex {(i + 1) % len(v)} "
            f"(both at {v[i].tolist()})"
        )
    # Merge vertices where the boundary goes straight on (their normal is defined);
    # a vertex where it turns back on itself is a fold, i.e. a self-intersection.
    while True:
        prev, nxt = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
        flat = orient_points(prev, v, nxt) == 0
        if not flat.any():
            break
        if flat.all():
            raise InputError(f"{where}: all vertices are collinear (the polygon has no area)")
        forward = np.einsum("ij,ij->i", v - prev, nxt - v) > 0
        fold = flat & ~forward
        if fold.any():
            i = int(np.argmax(fold))
            raise InputError(
                f"{where}: self-intersecting: the edges at vertex {i} {v[i].tolist()} "
                "fold back over each other"
            )
        v = v[~flat]
        if len(v) < 3:
            raise InputError(f"{where}: all vertices are collinear (the polygon has no area)")
    return v


class PolygonShape(Shape):
    """A polygon with optional holes, validated and oriented (material on the left).

    loops:  the outer boundary first, then holes; each a sequence of (x, y) vertices, in
            either orientation, optionally repeating the first vertex at the end.
    source: names the input in error messages (a file, a config field).
    parts:  for an object of several separate bodies (one rigid object, contacts on every
            part): how many loops each body has, its outer boundary first. Default: one body.
    notes:  lines saying how the outline was made (bodies found, repairs), shown by the
            CLI and recorded in the run log.

    Each loop keeps its first vertex (arc length 0 of the outer boundary); a loop given in
    the other orientation is traversed backwards from it.
    """

    def __init__(
        self,
        loops: Sequence[Any],
        name: str = "polygon",
        source: str = "polygon",
        *,
        parts: Sequence[int] | None = None,
        notes: Sequence[str] = (),
    ):
        self.name = name
        self.source = source
        self.notes = tuple(notes)
        if len(loops) == 0:
            raise InputError(f"{source}: no vertices")
        sizes = [len(loops)] if parts is None else [int(k) for k in parts]
        if sum(sizes) != len(loops) or min(sizes) < 1:
            raise ValueError(f"parts {list(sizes)} do not split {len(loops)} loops into bodies")
        cleaned = [
            _clean_loop(raw, source if len(loops) == 1 else f"{source}: loop {k}")
            for k, raw in enumerate(loops)
        ]
        self._check_simple(cleaned, source)
        # loop k belongs to body owner[k]; the first loop of each body is its outer boundary
        owner = np.repeat(np.arange(len(sizes)), sizes)
        first = np.cumsum(sizes) - sizes
        is_outer = np.zeros(len(cleaned), dtype=bool)
        is_outer[first] = True
        depth = nest_loops(cleaned)
        # An outer boundary lies in no loop, or (another body, an island) in a hole; a hole
        # lies directly inside the outer boundary of its own body.
        for k in range(len(cleaned)):
            outer = int(first[owner[k]])
            if is_outer[k]:
                if depth[k] % 2 == 0:
                    continue
                what = "(the outer boundary) lies inside another loop"
                if len(sizes) > 1:
                    what = "(an outer boundary) lies inside another body, not in a hole"
            elif depth[k] == depth[outer] + 1 and _point_in_loop(cleaned[k][0], cleaned[outer]):
                continue
            elif not _point_in_loop(cleaned[k][0], cleaned[outer]):
                what = "is not inside the outer boundary"
                if len(sizes) > 1:
                    what = f"is not inside the outer boundary of its body (loop {outer})"
            else:
                what = "lies inside a hole"
            raise InputError(
                f"{source}: loop {k} {what}; give the outer boundary first and holes "
                "inside it (holes must not nest)"
            )
        self._parts = tuple(sizes)
        self._vertex_loops = tuple(
            _frozen(loop if _is_ccw(loop) == is_outer[k] else np.roll(loop[::-1], 1, axis=0))
            for k, loop in enumerate(cleaned)
        )
        a = np.concatenate(self._vertex_loops)
        b = np.concatenate([np.roll(v, -1, axis=0) for v in self._vertex_loops])
        d = b - a
        self._start, self._dir = a, d  # edge e runs from start[e] to start[e] + dir[e]
        self._len = np.hypot(d[:, 0], d[:, 1])
        self._cum = np.concatenate([[0.0], np.cumsum(self._len)])
        self._normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / self._len[:, None]
        # the edge arriving at each vertex (vertex e is the start of edge e)
        sizes = [len(v) for v in self._vertex_loops]
        first = np.repeat(np.cumsum(sizes) - sizes, sizes)
        local = np.arange(len(a)) - first
        self._incoming = first + (local - 1) % np.repeat(sizes, sizes)
        self._cap = _frozen_mask(np.zeros(len(a), dtype=bool))

    def with_caps(self, is_cap: np.ndarray) -> PolygonShape:
        """This polygon with the edges flagged in ``is_cap`` (E,) bool (edge e starts at
        vertex e of the concatenated :meth:`vertex_loops`) marked as caps: boundary that is
        not material (``Shape.caps``), e.g. the straight edge a mesh section draws across
        an open mouth. The geometry and its validation are unchanged."""
        is_cap = np.asarray(is_cap, dtype=bool)
        if is_cap.shape != self._cap.shape:
            raise ValueError(f"is_cap has shape {is_cap.shape}, expected {self._cap.shape}")
        if is_cap.all():
            raise InputError(f"{self.source}: every edge of the outline is a cap (no material)")
        out = copy.copy(self)
        out._cap = _frozen_mask(is_cap.copy())
        return out

    def cap_edges(self) -> np.ndarray:
        """(E,) bool: which edges are caps (:meth:`with_caps`); all False by default."""
        return self._cap

    def caps(self) -> np.ndarray:
        if not self._cap.any():
            return np.zeros((0, 2))
        e = np.nonzero(self._cap)[0]
        lo, hi = self._cum[e], self._cum[e + 1]
        new = np.r_[True, lo[1:] != hi[:-1]]  # consecutive cap edges make one interval
        ends = np.r_[np.nonzero(new)[0][1:], len(e)] - 1
        return np.stack([lo[new], hi[ends]], axis=1)

    @staticmethod
    def _check_simple(loops: list[np.ndarray], source: str) -> None:
        starts = np.concatenate(loops)
        ends = np.concatenate([np.roll(v, -1, axis=0) for v in loops])
        loop_of = np.repeat(np.arange(len(loops)), [len(v) for v in loops])
        index = np.concatenate([np.arange(len(v)) for v in loops])
        size = np.repeat([len(v) for v in loops], [len(v) for v in loops])
        i, j = _candidate_pairs(np.minimum(starts, ends), np.maximum(starts, ends))
        # Edges that share a vertex of one loop meet there by construction (folds are
        # rejected in _clean_loop), so only the other pairs may not touch.
        gap = (index[i] - index[j]) % size[i]
        adjacent = (loop_of[i] == loop_of[j]) & ((gap == 1) | (gap == size[i] - 1))
        i, j = i[~adjacent], j[~adjacent]
        hit = segments_intersect(starts[i], ends[i], starts[j], ends[j])
        if hit.any():
            e, f = int(i[np.argmax(hit)]), int(j[np.argmax(hit)])
            if e > f:
                e, f = f, e

            def name(k: int) -> str:
                loop = f"loop {loop_of[k]} " if len(loops) > 1 else ""
                return f"{loop}edge {index[k]} {starts[k].tolist()}-{ends[k].tolist()}"

            raise InputError(f"{source}: self-intersecting: {name(e)} meets {name(f)}")

    # -- Shape interface -------------------------------------------------------------

    def vertex_loops(self) -> tuple[np.ndarray, ...]:
        """Oriented vertex loops (m, 2) float64: outer counter-clockwise, holes clockwise."""
        return self._vertex_loops

    def loops(self) -> tuple[np.ndarray, ...]:
        return self._vertex_loops

    @property
    def parts(self) -> tuple[int, ...]:
        """Loops per body, in loop order (each body: its outer boundary, then its holes)."""
        return self._parts

    @property
    def perimeter(self) -> float:
        return float(self._cum[-1])

    def loop_lengths(self) -> np.ndarray:
        sizes = np.array([len(v) for v in self._vertex_loops])
        ends = np.cumsum(sizes)
        return self._cum[ends] - self._cum[ends - sizes]

    def edge_loops(self) -> np.ndarray:
        """Index (E,) int64 of the loop of each edge (edge e starts at vertex e)."""
        sizes = [len(v) for v in self._vertex_loops]
        return np.repeat(np.arange(len(sizes)), sizes).astype(np.int64)

    def edge_at(self, s: np.ndarray) -> np.ndarray:
        """Index (m,) of the edge holding arc length s (m,) (half-open [start, end))."""
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        return np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self._len) - 1)

    def at_arclength(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        e = self.edge_at(s)
        frac = np.clip((s - self._cum[e]) / self._len[e], 0.0, 1.0)
        return self._start[e] + frac[:, None] * self._dir[e], self._normal[e].copy()

    def corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every vertex is a corner (collinear vertices were merged). Each loop's first
        vertex is listed at the loop's start and again at its end arc length."""
        nin, nout = self._normal[self._incoming], self._normal
        bis = nin + nout
        bis = bis / np.hypot(bis[:, 0], bis[:, 1])[:, None]
        sizes = np.array([len(v) for v in self._vertex_loops])
        first = np.cumsum(sizes) - sizes
        ends = self._cum[first + sizes]
        # insert loop ends before the next loop's start (same arc length): stable order
        s = np.concatenate([self._cum[:-1], ends])
        idx = np.concatenate([np.arange(len(nout)), first])
        rank = np.concatenate([np.ones(len(nout)), np.zeros(len(first))])
        order = np.lexsort((rank, s))
        return s[order], self._start[idx[order]], bis[idx[order]]

    # -- exact lattice contacts --------------------------------------------------------

    @property
    def is_integral(self) -> bool:
        """Are all vertices integers (exactly representable, |coordinate| < 2**52)?"""
        v = self._start
        return bool(np.all(v == np.round(v)) and np.all(np.abs(v) < 2.0**52))

    def lattice_contacts(
        self, corners: str = "none", step: int = 1, return_loops: bool = False
    ) -> tuple[np.ndarray, ...]:
        """Integer contacts along the edges of an integer polygon, in boundary order.

        Every ``step``-th lattice point strictly inside an edge gets the edge's primitive
        integer inward normal (the edge direction turned +90 degrees, divided by the gcd of
        its components). corners="bisector" adds each vertex with the bisector of its two
        edge normals: an integer vector when both primitive normals have the same length
        (then their sum bisects exactly), else the float unit bisector.
        Returns float64 points (m, 2) and normals (m, 2) holding integer values, and with
        ``return_loops`` the loop index (m,) int64 of each contact.
        """
        if corners not in CORNER_POLICIES:
            want = ", ".join(CORNER_POLICIES)
            raise InputError(f"corners: expected one of {want}, got {corners!r}")
        if not isinstance(step, int) or isinstance(step, bool) or step < 1:
            raise InputError(f"step: must be a positive integer, got {step!r}")
        if not self.is_integral:
            raise InputError(
                f"{self.source}: the lattice sampler needs integer vertices "
                "(scale the polygon or use the uniform sampler)"
            )
        a = self._start.astype(np.int64)
        d = self._dir.astype(np.int64)
        g = np.gcd(d[:, 0], d[:, 1])
        u = d // g[:, None]
        prim = np.stack([-u[:, 1], u[:, 0]], axis=1)  # primitive inward normal per edge
        per_edge = (g - 1) // step  # interior lattice points t = step, 2 step, ... < g
        with_corner = int(corners == "bisector")
        # no contact on a cap, nor on a corner where a cap begins or ends
        per_edge[self._cap] = 0
        corner_ok = ~(self._cap | self._cap[self._incoming])
        counts = per_edge + with_corner * corner_ok
        e = np.repeat(np.arange(len(a)), counts)
        k = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        has_corner = (with_corner * corner_ok)[e]
        t = (k + 1 - has_corner) * step  # t = 0 is the corner
        pts = (a[e] + t[:, None] * u[e]).astype(np.float64)
        nrm = prim[e].astype(np.float64)
        if with_corner:
            at = np.nonzero(t == 0)[0]
            nrm[at] = self._corner_normals(prim)[e[at]]
        if return_loops:
            return pts, nrm, self.edge_loops()[e]
        return pts, nrm

    def _corner_normals(self, prim: np.ndarray) -> np.ndarray:
        nin, nout = prim[self._incoming], prim
        exact = np.einsum("ij,ij->i", nin, nin) == np.einsum("ij,ij->i", nout, nout)
        s = nin + nout
        g = np.gcd(s[:, 0], s[:, 1])
        out = np.where(exact[:, None], s // np.maximum(g, 1)[:, None], 0).astype(np.float64)
        unit = nin / np.hypot(*nin.T)[:, None] + nout / np.hypot(*nout.T)[:, None]
        unit /= np.hypot(*unit.T)[:, None]
        out[~exact] = unit[~exact]
        return out


def _frozen_mask(m: np.ndarray) -> np.ndarray:
    m.setflags(write=False)
    return m


def _frozen(v: np.ndarray) -> np.ndarray:
    v = np.ascontiguousarray(v, dtype=np.float64)
    v.setflags(write=False)
    return v
