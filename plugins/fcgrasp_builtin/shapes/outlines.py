"""Planar regions from directed boundary segments: fill rule, repair, bodies (shapely/GEOS).

Mesh sections, mesh silhouettes and SVG/DXF drawings all come down to directed segments
whose winding number says where the material is: a section segment runs with the material
on its left (from the face normal), a projected triangle is counter-clockwise, an SVG
subpath runs as drawn. :func:`fill` builds the region (the faces of the segments'
arrangement, by GEOS noding and polygonize, whose winding number passes the fill rule),
repairs it, and :func:`choose_bodies` makes the :class:`~fcgrasp.polygon.PolygonShape`
later stages see, by the ``body`` policy. Exact validation stays with PolygonShape.

Tolerances are relative to the size ``L`` of the input (the diagonal of the bounding box of
all its segments):

- ``VERTEX_TOL`` (1e-7): segment ends closer than ``VERTEX_TOL * L`` are one vertex (the
  first of them is kept, no coordinate is made up); edges that become shorter are dropped
  (zero-length and sliver edges), and so are output vertices that close to the previous one.
- ``GAP_TOL`` (1e-3): where the boundary is open (a mesh with holes in its surface, an open
  chain in a DXF), a loose end is joined by a straight edge to the nearest loose start no
  farther than ``GAP_TOL * L``; loose ends farther apart are an error (naming the largest
  gap), or for a mesh section are closed across the hole by caps that are not material
  (``caps``).
- ``AREA_TOL`` (1e-7): bodies and holes of area below ``AREA_TOL * L**2`` are dropped.
- ``SLIVER_TOL`` (1e-4): so are slivers, bodies and holes thinner than ``SLIVER_TOL * L``
  (mean width 2 area / perimeter): the thin voids left between parts whose faces nearly
  coincide, or a thin flake of material.
- ``TOUCH_TOL`` (1e-6): where a hole touches the outer boundary or another hole at a
  vertex (GEOS allows it, PolygonShape does not: the boundary would pass the point twice),
  the hole's copy of that vertex moves into the hole along its angle's bisector by
  ``TOUCH_TOL * L`` (at most a quarter of its edges' length); where two bodies touch at a
  vertex, the smaller body's copy moves into that body. No other vertex moves.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from fcgrasp import InputError
from fcgrasp.api import PolygonShape, orient_points

from .caps import cap_mask, cap_note, join_across, largest_gap

VERTEX_TOL = 1e-7
GAP_TOL = 1e-3
AREA_TOL = 1e-7
SLIVER_TOL = 1e-4
TOUCH_TOL = 1e-6
FILL_RULES = ("nonzero", "evenodd", "positive")


@dataclass
class Region:
    """The filled region of some segments: its bodies (shapely Polygons, largest area
    first, ties by lowest then leftmost point) and what the repair did."""

    bodies: list[Any]
    size: float
    repairs: dict[str, int] = field(default_factory=dict)
    max_gap: float = 0.0
    #: straight caps (K, 2, 2) drawn across the holes of an open boundary (``caps``):
    #: the outline's edges along them are not material
    caps: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))


class OpenBoundary(InputError):
    """An outline with loose ends beyond the gap tolerance (``fill_geometry``)."""


@contextmanager
def geometry_errors(source: str) -> Iterator[None]:
    """Turn a GEOS failure on a degenerate input into the one-line InputError of ``source``."""
    import shapely

    try:
        yield
    except shapely.errors.ShapelyError as exc:
        raise InputError(f"{source}: geometry error: {exc}".replace("\n", " ")) from None


def size_of(seg: np.ndarray) -> float:
    """The diagonal of the bounding box of segments (S, 2, 2)."""
    pts = seg.reshape(-1, 2)
    return float(np.hypot(*(pts.max(axis=0) - pts.min(axis=0))))


def _clusters(points: np.ndarray, radius: float) -> np.ndarray:
    """Label (P,) of each point: points closer than ``radius`` (transitively) share the
    label, which is the index of the cluster's first point."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(points)
    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return np.arange(n)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, comp = connected_components(g, directed=False)
    first = np.full(comp.max() + 1, n)
    np.minimum.at(first, comp, np.arange(n))
    return first[comp]


def merge_vertices(seg: np.ndarray, radius: float) -> tuple[np.ndarray, int, int]:
    """Segments with ends closer than ``radius`` made one vertex (the first one's
    coordinates), zero-length results dropped. Returns (segments, vertices merged,
    edges dropped)."""
    pts = seg.reshape(-1, 2)
    # exact duplicates first (most shared ends are), then near ones among the distinct
    uniq, inv = np.unique(pts, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    label = _clusters(uniq, radius) if radius > 0 else np.arange(len(uniq))
    merged = int(np.count_nonzero(label != np.arange(len(uniq))))
    out = uniq[label][inv].reshape(seg.shape)
    keep = np.any(out[:, 0] != out[:, 1], axis=1)
    return out[keep], merged, int(np.count_nonzero(~keep))


def close_gaps(
    seg: np.ndarray, radius: float, directed: bool = True
) -> tuple[np.ndarray, int, float, int]:
    """Join each loose end of the segments to the nearest loose start within ``radius``,
    nearest pairs first. Directed: an end has more edges in than out, a start more out than
    in. Undirected: every vertex of odd degree is both. Returns (segments, gaps closed,
    largest gap closed, loose ends left)."""
    from scipy.spatial import cKDTree

    pts, idx = np.unique(seg.reshape(-1, 2), axis=0, return_inverse=True)
    idx = idx.reshape(-1, 2)
    n_in = np.bincount(idx[:, 1], minlength=len(pts))
    n_out = np.bincount(idx[:, 0], minlength=len(pts))
    if directed:
        balance = n_in - n_out
        ends = np.repeat(np.nonzero(balance > 0)[0], balance[balance > 0])
        starts = np.repeat(np.nonzero(balance < 0)[0], -balance[balance < 0])
    else:
        ends = starts = np.nonzero((n_in + n_out) % 2 == 1)[0]
    if len(ends) == 0:
        return seg, 0, 0.0, 0
    near = cKDTree(pts[ends]).sparse_distance_matrix(
        cKDTree(pts[starts]), radius, output_type="ndarray"
    )
    if not directed:  # each unordered pair once, never a vertex with itself
        near = near[near["i"] < near["j"]]
    near = near[np.lexsort((near["j"], near["i"], near["v"]))]  # nearest pairs first
    used_e = np.zeros(len(ends), bool)
    used_s = np.zeros(len(starts), bool)
    joins, gap = [], 0.0
    for e, s, dist in zip(near["i"].tolist(), near["j"].tolist(), near["v"].tolist(), strict=True):
        if used_e[e] or used_s[s] or (not directed and (used_e[s] or used_s[e])):
            continue
        used_e[e] = used_s[s] = True
        if not directed:
            used_e[s] = used_s[e] = True
        joins.append((e, s))
        gap = max(gap, dist)
    if joins:
        e, s = np.array(joins).T
        extra = np.stack([pts[ends[e]], pts[starts[s]]], axis=1)
        seg = np.concatenate([seg, extra[np.any(extra[:, 0] != extra[:, 1], axis=1)]])
    return seg, len(joins), gap, int(np.count_nonzero(~used_e))


def winding_numbers(points: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Winding number (P,) int64 of the directed segments (S, 2, 2) about each point: the
    signed count of crossings of the ray from the point towards +x. Candidate segments come
    from an STR-tree query of the rays; each crossing side is an exact orientation."""
    import shapely

    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    xmax = float(seg[:, :, 0].max()) + 1.0
    tree = shapely.STRtree(shapely.linestrings(seg))
    out = np.zeros(len(points), dtype=np.int64)
    for lo in range(0, len(points), 4096):  # rays in chunks: bounded memory
        chunk = points[lo : lo + 4096]
        ends = np.stack([np.full(len(chunk), xmax), chunk[:, 1]], axis=1)
        pi, sj = tree.query(shapely.linestrings(np.stack([chunk, ends], axis=1)))
        a, b, p = seg[sj, 0], seg[sj, 1], chunk[pi]
        crosses = (a[:, 1] > p[:, 1]) != (b[:, 1] > p[:, 1])
        o = orient_points(a, b, p)
        up = b[:, 1] > a[:, 1]
        w = np.where(up, o > 0, 0).astype(np.int64) - np.where(~up, o < 0, 0)
        out[lo : lo + 4096] = np.bincount(pi, weights=w * crosses, minlength=len(chunk))
    return out


def _polygons(geom: Any) -> list[Any]:
    import shapely

    parts = shapely.get_parts(geom)
    out = []
    for g in parts:
        if g.geom_type == "Polygon":
            out.append(g)
        elif g.geom_type in ("MultiPolygon", "GeometryCollection"):
            out.extend(_polygons(g))
    return out


def fill_geometry(
    seg: Any,
    rule: str,
    source: str,
    *,
    gaps: str | None = "directed",
    size: float | None = None,
    caps: list[np.ndarray] | None = None,
) -> tuple[Any, dict[str, int], float]:
    """The region (a shapely geometry, None if nothing is filled) of directed segments
    (S, 2, 2) under ``rule`` (nonzero, evenodd, or positive: winding > 0), before the
    output repairs. ``gaps``: how loose ends are joined: "directed" (an end to a start),
    "undirected" (odd-degree vertices in pairs, for even-odd fills of undirected chains)
    or None (not at all). Loose ends left beyond the gap tolerance are an error, unless
    ``caps`` is a list (directed gaps only): then they are joined across the holes
    (``caps.join_across``) and the caps' segments are appended to it. Returns (geometry,
    repair counts, largest gap closed within the tolerance)."""
    import shapely

    if rule not in FILL_RULES:
        raise InputError(
            f"{source}: fill rule must be one of {', '.join(FILL_RULES)}, got {rule!r}"
        )
    seg = np.asarray(seg, dtype=np.float64).reshape(-1, 2, 2)
    if not np.isfinite(seg).all():
        raise InputError(f"{source}: the outline has non-finite coordinates")
    seg = seg[np.any(seg[:, 0] != seg[:, 1], axis=1)]
    repairs = {"vertices merged": 0, "short edges dropped": 0, "gaps closed": 0}
    if len(seg) == 0:
        return None, repairs, 0.0
    size = size_of(seg) if size is None else size
    seg, merged, dropped = merge_vertices(seg, VERTEX_TOL * size)
    repairs["vertices merged"] = merged
    repairs["short edges dropped"] = dropped
    max_gap = 0.0
    if gaps is not None and len(seg):
        seg, joined, max_gap, loose = close_gaps(seg, GAP_TOL * size, gaps == "directed")
        repairs["gaps closed"] = joined
        if loose and caps is not None and gaps == "directed":
            seg, cap = join_across(seg)
            caps.append(cap)
        elif loose:
            widest = f"; the largest gap is {largest_gap(seg):.3g}" if gaps == "directed" else ""
            raise OpenBoundary(
                f"{source}: open boundary: {loose} loose end(s) farther than the gap "
                f"tolerance {GAP_TOL:g} x size ({GAP_TOL * size:.3g}) from any other{widest}"
            )
    if len(seg) == 0:
        return None, repairs, max_gap
    noded = shapely.node(shapely.multilinestrings(shapely.linestrings(seg)))
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    faces = faces[shapely.area(faces) > 0]
    if len(faces) == 0:
        return None, repairs, max_gap
    reps = shapely.get_coordinates(shapely.point_on_surface(faces))
    w = winding_numbers(reps, seg)
    keep = {"nonzero": w != 0, "evenodd": w % 2 == 1, "positive": w > 0}[rule]
    if not keep.any():
        return None, repairs, max_gap
    try:
        region = shapely.coverage_union_all(faces[keep])
    except shapely.errors.GEOSException:
        region = shapely.union_all(faces[keep])
    return region, repairs, max_gap


def fill(
    seg: Any,
    rule: str,
    source: str,
    *,
    gaps: str | None = "directed",
    size: float | None = None,
    caps: bool = False,
) -> Region:
    """:func:`fill_geometry`, repaired and split into bodies (:func:`region_of`); with
    ``caps``, what stays open is closed across the holes (``Region.caps``)."""
    seg = np.asarray(seg, dtype=np.float64).reshape(-1, 2, 2)
    if len(seg) == 0:
        raise InputError(f"{source}: no closed area")
    size = size_of(seg) if size is None else size
    drawn: list[np.ndarray] | None = [] if caps else None
    geom, repairs, gap = fill_geometry(seg, rule, source, gaps=gaps, size=size, caps=drawn)
    if geom is None:
        raise InputError(f"{source}: no closed area (nothing is filled by the {rule} rule)")
    region = region_of(geom, size, repairs, gap, source)
    if drawn:
        region.caps = np.concatenate(drawn)
    return region


def _nudged(ring: np.ndarray, k: int, delta: float, inside: Any) -> np.ndarray | None:
    """Vertex k of the ring moved by up to ``delta`` along the bisector of its angle, to
    the side that lies in the shapely polygon ``inside``; None if neither side does."""
    import shapely

    p = ring[k]
    a, b = ring[k - 1] - p, ring[(k + 1) % len(ring)] - p
    la, lb = float(np.hypot(*a)), float(np.hypot(*b))
    step = min(delta, 0.25 * la, 0.25 * lb)
    d = a / la + b / lb
    if not np.any(d):  # the boundary goes straight on: the edge's normal
        d = np.array([-a[1], a[0]]) / la
    d = d / np.hypot(*d)
    for side in (1.0, -1.0):
        q = p + side * step * d
        if shapely.contains_xy(inside, q[0], q[1]):
            return q
    return None


def _open_touches(bodies: list[Any], delta: float) -> tuple[list[Any], int]:
    """Bodies (shapely Polygons, largest first) with every vertex their rings share opened
    (module docstring, ``TOUCH_TOL``). Returns (bodies, vertices moved)."""
    import shapely

    rings = []  # (body, ring index in the body: 0 outer, then holes, coordinates)
    for i, poly in enumerate(bodies):
        rings.append((i, 0, np.asarray(poly.exterior.coords)[:-1]))
        rings += [(i, h + 1, np.asarray(r.coords)[:-1]) for h, r in enumerate(poly.interiors)]
    pts = np.concatenate([r for _, _, r in rings])
    of = np.repeat(np.arange(len(rings)), [len(r) for _, _, r in rings])
    at = np.concatenate([np.arange(len(r)) for _, _, r in rings])
    _, inv, cnt = np.unique(pts, axis=0, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    shared = np.nonzero(cnt[inv] > 1)[0]
    if len(shared) == 0:
        return bodies, 0
    coords = [r.copy() for _, _, r in rings]
    moved = 0
    for g in np.unique(inv[shared]):
        occ = np.nonzero(inv == g)[0]
        # keep the copy on the largest body's outer boundary; move the others
        occ = sorted(occ.tolist(), key=lambda o: rings[of[o]][:2])
        for o in occ[1:]:
            r = int(of[o])
            body, kind, _ = rings[r]
            if r == of[occ[0]]:
                continue  # a ring touching itself: left to validation
            q = _nudged(coords[r], int(at[o]), delta, shapely.Polygon(coords[r]))
            if q is not None:
                coords[r][int(at[o])] = q
                moved += 1
    out = []
    for i in range(len(bodies)):
        mine = [c for (b, _, _), c in zip(rings, coords, strict=True) if b == i]
        out.append(shapely.Polygon(mine[0], mine[1:]))
    return out, moved


def _without_repeats(region: Any, tol: float) -> Any:
    """The region with vertices closer than ``tol`` to the previous one removed; a ring
    that would keep fewer than three vertices (a speck or a sliver between two merged
    points) is dropped, and a polygon whose outer ring is, with its holes."""
    import shapely

    try:
        return shapely.remove_repeated_points(region, tol)
    except shapely.errors.GEOSException:
        pass
    out = []
    for poly in _polygons(region):
        rings = []
        for ring in [poly.exterior, *poly.interiors]:
            try:
                rings.append(shapely.remove_repeated_points(shapely.Polygon(ring), tol).exterior)
            except shapely.errors.GEOSException:
                rings.append(None)
        if rings[0] is not None:
            out.append(shapely.Polygon(rings[0], [r for r in rings[1:] if r is not None]))
    return shapely.MultiPolygon(out)


def region_of(
    region: Any, size: float, repairs: dict[str, int], max_gap: float, source: str
) -> Region:
    """The output repairs (module docstring) of a filled geometry, split into bodies."""
    import shapely

    before = shapely.get_num_coordinates(region)
    region = _without_repeats(region, VERTEX_TOL * size)
    repairs["vertices merged"] += int(before - shapely.get_num_coordinates(region))
    if not shapely.is_valid(region):
        region = shapely.make_valid(region)
    tiny, thin = AREA_TOL * size * size, SLIVER_TOL * size

    def negligible(ring: Any) -> bool:
        poly = shapely.Polygon(ring)
        return poly.area < tiny or 2 * poly.area < thin * poly.length

    bodies, small = [], 0
    for poly in _polygons(region):
        if negligible(poly.exterior):
            small += 1
            continue
        holes = [r for r in poly.interiors if not negligible(r)]
        small += len(poly.interiors) - len(holes)
        bodies.append(shapely.Polygon(poly.exterior, holes))
    repairs["tiny or sliver loops dropped"] = small
    if not bodies:
        raise InputError(f"{source}: no closed area above the area tolerance")
    bodies.sort(key=lambda b: (-b.area, b.bounds[1], b.bounds[0]))
    bodies, moved = _open_touches(bodies, TOUCH_TOL * size)
    repairs["touching vertices opened"] = moved
    return Region(bodies, size, repairs, max_gap)


def parse_body(body: Any, source: str) -> str | int:
    """``body``: "largest" (default, also None), "all", or an index (0 = the largest)."""
    if body is None:
        return "largest"
    if body in ("largest", "all"):
        return body
    if isinstance(body, bool) or not isinstance(body, int) or body < 0:
        raise InputError(f"{source}: body must be 'largest', 'all' or an index >= 0, got {body!r}")
    return body


def _singular(what: str) -> str:
    return (
        what.replace("vertices", "vertex")
        .replace("edges", "edge")
        .replace("gaps", "gap")
        .replace("loops", "loop")
    )


def _canonical(ring: Any) -> np.ndarray:
    v = np.asarray(ring.coords, dtype=np.float64)[:-1]
    return np.roll(v, -int(np.lexsort((v[:, 0], v[:, 1]))[0]), axis=0)


def choose_bodies(region: Region, body: Any, source: str, name: str) -> PolygonShape:
    """The PolygonShape of the region's body (or bodies) chosen by the ``body`` policy,
    with notes on what was found, taken and repaired."""
    policy = parse_body(body, source)
    k = len(region.bodies)
    if policy == "all":
        taken = list(range(k))
    elif policy == "largest":
        taken = [0]
    elif policy >= k:
        raise InputError(
            f"{source}: body {policy} does not exist: {k} bod{'y' if k == 1 else 'ies'} "
            f"found (0 = the largest .. {k - 1})"
        )
    else:
        taken = [policy]
    loops: list[np.ndarray] = []
    parts: list[int] = []
    for i in taken:
        poly = region.bodies[i]
        rings = [_canonical(poly.exterior)] + sorted(
            (_canonical(r) for r in poly.interiors), key=lambda v: (v[0, 1], v[0, 0])
        )
        loops += rings
        parts.append(len(rings))
    total = sum(b.area for b in region.bodies)
    share = sum(region.bodies[i].area for i in taken) / total
    if k == 1:
        what = "1 body"
    elif policy == "all":
        what = f"{k} bodies, all taken as one rigid object"
    else:
        why = "the largest" if taken == [0] else f"body {taken[0]}, by decreasing area"
        what = f"{k} bodies, took {why} ({share:.1%} of the area)"
    notes = [f"{source}: {what}"]
    done = [f"{v} {_singular(key) if v == 1 else key}" for key, v in region.repairs.items() if v]
    if done:
        gap = f" (largest gap {region.max_gap:.3g})" if region.repairs.get("gaps closed") else ""
        notes.append(f"{source}: repaired: {', '.join(done)}{gap}")
    shape = PolygonShape(loops, name=name, source=source, parts=parts, notes=notes)
    if len(region.caps) == 0:
        return shape
    # the repairs move a vertex by at most TOUCH_TOL * L (VERTEX_TOL merges come before)
    shape = shape.with_caps(cap_mask(shape, region.caps, 2 * TOUCH_TOL * region.size))
    note = cap_note(shape, source)
    if note is not None:
        shape.notes = (*shape.notes, note)
    return shape


def segments_of_loops(loops: Sequence[np.ndarray], closed: bool = True) -> np.ndarray:
    """Directed segments (S, 2, 2) of polylines (m, 2), each closed back to its start."""
    out = []
    for v in loops:
        v = np.asarray(v, dtype=np.float64)
        if len(v) < 2:
            continue
        w = np.roll(v, -1, axis=0) if closed else v[1:]
        out.append(np.stack([v[: len(w)], w], axis=1))
    return np.concatenate(out) if out else np.zeros((0, 2, 2))
