"""Input generators for testing enumerators and testers against the exact oracle.

Generic curved objects (random stars, ellipses) and degenerate lattice polygons with
integer contacts and normals, for use with friction "p/q" (exact integer wrenches).
Used by fcgrasp's own suite; plugin authors may test their enumerators the same way.
"""

from __future__ import annotations

import numpy as np

from .api import build_fans, test_grasps
from .polygon import PolygonShape
from .triples import all_triples
from .types import Fans

__all__ = [
    "star_contacts",
    "lattice_square",
    "lattice_polygon_contacts",
    "random_lattice_polygon",
    "friction_boundary_cases",
    "closure_triples",
    "boundary_test_cases",
]

# Relative friction offsets from the closure boundary used by ``friction_boundary_cases``.
BOUNDARY_OFFSETS = (0.0, 1e-14, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-5)


def star_contacts(n: int, a: float, k: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n random contacts on the star r = 1 + a cos(k theta), with unit inward normals.

    Returns points (n, 2) and normals (n, 2); for a < 1 / (1 + k^2) the star is convex.

    >>> p, n = star_contacts(5, 0.1, 3, seed=0)
    >>> p.shape, n.shape, np.allclose(np.linalg.norm(n, axis=1), 1)
    ((5, 2), (5, 2), True)
    """
    rng = np.random.default_rng(seed)
    th = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 1 + a * np.cos(k * th)
    dr = -a * k * np.sin(k * th)
    p = np.stack([r * np.cos(th), r * np.sin(th)], 1)
    d = np.stack([dr * np.cos(th) - r * np.sin(th), dr * np.sin(th) + r * np.cos(th)], 1)
    nrm = np.stack([-d[:, 1], d[:, 0]], 1)
    return p, nrm / np.linalg.norm(nrm, axis=1)[:, None]


def lattice_polygon_contacts(vertices: np.ndarray, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Integer contacts along the edges of a simple integer polygon.

    Every lattice point strictly inside an edge (every ``step``-th one) becomes a contact
    with the edge's primitive integer inward normal (the edge direction turned +90 degrees,
    divided by the gcd). Corners get no contact. Returns float64 arrays (m, 2), (m, 2).
    The same implementation as the ``lattice`` sampler (:class:`fcgrasp.polygon.PolygonShape`).

    >>> p, n = lattice_polygon_contacts(np.array([[0, 0], [4, 0], [0, 4]]), step=2)
    >>> p.tolist(), n.tolist()
    ([[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], [[0.0, 1.0], [-1.0, -1.0], [1.0, 0.0]])
    """
    return PolygonShape([vertices], source="lattice polygon").lattice_contacts(step=step)


def lattice_square(side: int, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Integer contacts on the edges of the square [0, side]^2 (corners excluded).

    >>> p, n = lattice_square(2)
    >>> p.tolist()
    [[1.0, 0.0], [2.0, 1.0], [1.0, 2.0], [0.0, 1.0]]
    >>> n.tolist()
    [[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]]
    """
    sq = np.array([[0, 0], [side, 0], [side, side], [0, side]])
    return lattice_polygon_contacts(sq, step)


def random_lattice_polygon(
    rng: np.random.Generator, size: int = 6, max_vertices: int = 6
) -> np.ndarray:
    """A random simple counter-clockwise polygon with integer vertices in [0, size]^2.

    Star-shaped about its vertex centroid (vertices sorted by angle), so possibly
    non-convex; collinear or repeated vertices are dropped. Returns (m, 2) int64, m >= 3.

    >>> v = random_lattice_polygon(np.random.default_rng(0), size=6, max_vertices=5)
    >>> v.dtype, len(v) >= 3, bool((v >= 0).all() and (v <= 6).all())
    (dtype('int64'), True, True)
    """
    while True:
        m = int(rng.integers(3, max_vertices + 1))
        v = rng.integers(0, size + 1, size=(m, 2))
        v = np.unique(v, axis=0)
        if len(v) < 3:
            continue
        c = v.mean(axis=0)
        ang = np.arctan2(v[:, 1] - c[1], v[:, 0] - c[0])
        v = v[np.argsort(ang, kind="stable")]
        # drop vertices collinear with their neighbours
        keep = []
        for i in range(len(v)):
            a, b, d = v[i - 1], v[i], v[(i + 1) % len(v)]
            if (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]) != 0:
                keep.append(i)
        v = v[keep]
        if len(v) < 3:
            continue
        x, y = v[:, 0], v[:, 1]
        area2 = int(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        if area2 <= 0 or _self_intersects(v):
            continue
        return v


def _self_intersects(v: np.ndarray) -> bool:
    def orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> int:
        return int(np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])))

    m = len(v)
    for i in range(m):
        for j in range(i + 1, m):
            if abs(i - j) in (1, m - 1):
                continue
            a, b, c, d = v[i], v[(i + 1) % m], v[j], v[(j + 1) % m]
            if orient(a, b, c) * orient(a, b, d) <= 0 and orient(c, d, a) * orient(c, d, b) <= 0:
                return True
    return False


def friction_boundary_cases(
    points: np.ndarray,
    normals: np.ndarray,
    triples: np.ndarray,
    offsets: tuple[float, ...] = BOUNDARY_OFFSETS,
    mu_max: float = 1.0,
) -> tuple[Fans, np.ndarray, np.ndarray]:
    """Contact triples placed at their force-closure boundary in friction, for testers.

    For each triple that is force closure at ``mu_max`` and not at ``mu_max * 1e-9``, the
    friction coefficient is bisected with the exact test down to adjacent floats lo < hi
    (closure at hi, not at lo). Each such triple then appears twice per offset d: its three
    contacts with friction ``hi * (1 + d)`` (closure, the origin inside by a margin of
    order d) and with ``lo * (1 - d)`` (not closure, outside by that much). A float test
    with a tolerance answers "not closure" at the small d unless it treats its band.

    Returns (fans, triples (K, 3), offset (K,)): raw-wrench ``Fans`` of three contacts per
    case, each case's triple (3c, 3c + 1, 3c + 2) and its d. ``exact`` gives the answers.

    Two closure triples of a star-shaped object, each put just inside and just outside
    its friction boundary (offsets 0 and 1e-9): the exact tester tells them apart.

    >>> p, n = star_contacts(40, 0.3, 5, seed=3)
    >>> t = closure_triples(p, n, 2, seed=0)
    >>> fans, triples, offset = friction_boundary_cases(p, n, t, offsets=(0.0, 1e-9))
    >>> len(triples), offset[:4].tolist(), test_grasps(fans, triples)[:4].tolist()
    (8, [0.0, 0.0, 1e-09, 1e-09], [True, False, True, False])
    """
    pts, nrm = np.asarray(points, dtype=np.float64), np.asarray(normals, dtype=np.float64)
    one = np.array([[0, 1, 2]])

    def closure(row: np.ndarray, mu: float) -> bool:
        return bool(test_grasps(build_fans(pts[row], nrm[row], float(mu)), one, "exact")[0])

    blocks, offs = [], []
    for row in np.asarray(triples, dtype=np.int64).reshape(-1, 3):
        lo, hi = mu_max * 1e-9, mu_max
        if not closure(row, hi) or closure(row, lo):
            continue
        while True:
            mid = (lo + hi) / 2
            if mid in (lo, hi):
                break
            lo, hi = (lo, mid) if closure(row, mid) else (mid, hi)
        for d in offsets:
            for mu in (hi * (1 + d), lo * (1 - d)):
                blocks.append(build_fans(pts[row], nrm[row], float(mu)).wrenches)
                offs.append(d)
    w = np.concatenate(blocks) if blocks else np.zeros((0, 2, 3))
    k = len(offs)
    return Fans(w), np.arange(3 * k, dtype=np.int64).reshape(k, 3), np.array(offs)


def closure_triples(
    points: np.ndarray, normals: np.ndarray, k: int, seed: int, friction: float = 1.0
) -> np.ndarray:
    """k distinct random force-closure triples (exact test) of the contacts at ``friction``,
    (k, 3) int64, drawn with ``numpy.random.default_rng(seed)``.

    >>> p, n = lattice_square(4)
    >>> t = closure_triples(p, n, 3, seed=0, friction=0.2)
    >>> t.shape, test_grasps(build_fans(p, n, 0.2), t).tolist()
    ((3, 3), [True, True, True])
    """
    fans = build_fans(points, normals, friction)
    tri = all_triples(len(fans))
    fc = tri[test_grasps(fans, tri, "exact")]
    return fc[np.random.default_rng(seed).choice(len(fc), size=k, replace=False)]


def boundary_test_cases() -> tuple[Fans, np.ndarray, np.ndarray]:
    """The friction-boundary cases of fcgrasp's suite and of docs/testers.md: 24 closure
    triples of ``star_contacts(40, 0.3, 5, seed=3)`` and 12 of ``lattice_square(8)``
    through :func:`friction_boundary_cases`, in one raw-wrench ``Fans``.

    Returns (fans, triples (K, 3), offset (K,)) as :func:`friction_boundary_cases` does.

    >>> fans, triples, offset = boundary_test_cases()
    >>> triples.shape, sorted(set(offset.tolist()))[:3]
    ((544, 3), [0.0, 1e-14, 1e-12])
    """
    parts = []
    for (p, n), k, seed in ((star_contacts(40, 0.3, 5, seed=3), 24, 2), (lattice_square(8), 12, 4)):
        parts.append(friction_boundary_cases(p, n, closure_triples(p, n, k, seed)))
    w = np.concatenate([f.wrenches for f, _, _ in parts])
    offsets = np.concatenate([d for _, _, d in parts])
    return Fans(w), np.arange(len(w), dtype=np.int64).reshape(-1, 3), offsets
