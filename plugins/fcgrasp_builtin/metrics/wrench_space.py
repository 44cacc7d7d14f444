"""Wrench-space grasp quality, vectorised over grasps (docs/ranking.md has every formula).

The metric wrench of a fan edge is the fan's wrench rescaled to unit force, with torque
taken about the object's centroid c and divided by a characteristic length L:

    w^ = (f_x, f_y, ((p - c) x f) / L) / |f|

so every metric is invariant under rigid motions of the object (c moves with it) and
under the positive per-edge scaling of "p/q" fans. A grasp is six such wrenches, slot
``2 c + e`` for contact c (0, 1, 2 in the triple's order) and edge e (0 = l, 1 = r).

Kernels take columns (6, 3, C): ``cols[s, j]`` is component j of slot s over C grasps,
contiguous, so each step is a handful of (C,) array operations on cache-sized chunks.
Closure (epsilon > 0 or not) is never decided by these floats: :func:`map_grasps` gates
with the exact oracle on the fans' own wrenches.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
from fcgrasp import Fans, InputError
from fcgrasp.api import loops_centroid, positively_spans

__all__ = [
    "ObjectFrame",
    "contact_points",
    "object_frame",
    "metric_wrenches",
    "map_grasps",
    "map_triples",
    "l1_epsilon",
    "linf_epsilon",
    "hull_volume",
    "min_singular",
]

# The smallest positive normal float: the score of force-closure grasps whose float value
# rounds to <= 0 (the origin within rounding error of the hull's boundary).
TINY = np.finfo(np.float64).tiny
_CHUNK = 8192  # grasps per kernel call: (6, 3, C) columns stay in cache
_PROVEN_CHUNK = 1 << 16  # grasps per compiled call on a proven set: short calls, same values
_TRIANGLES = tuple(combinations(range(6), 3))  # the 20 candidate facets of six wrenches
_CONTACT_PAIRS = ((0, 1), (0, 2), (1, 2))
# Volume: deterministic perturbation of relative size 2**-36 that makes every hull facet a
# triangle (no four coplanar wrenches), so a strict side test finds each facet once.
_PERTURB_SCALE = 2.0**-36


@functools.cache
def _perturb() -> np.ndarray:
    """The (6, 3, 1) perturbation, drawn once on first use (numpy.random is not imported
    when the plugin registers: ``fcgrasp --help``, issue 22)."""
    return np.random.default_rng(20261214).uniform(-1.0, 1.0, size=(6, 3, 1))


@dataclass(frozen=True)
class ObjectFrame:
    """Reference point and length of the torque scale: centroid (2,), length L > 0."""

    centroid: np.ndarray
    length: float


def contact_points(fans: Fans) -> np.ndarray:
    """Contact points (n, 2): the fans' contacts, else where each fan's two edge lines meet.

    A fan edge (f, tau) acts along the line {p : p x f = tau}; the l and r edges of one
    contact are never parallel, so the 2 x 2 system has one solution.
    """
    if fans.contacts is not None:
        return fans.contacts.points
    f, tau = fans.wrenches[:, :, :2], fans.wrenches[:, :, 2]
    # p x f = x f_y - y f_x = tau for both edges; Cramer's rule
    det = f[:, 0, 0] * f[:, 1, 1] - f[:, 0, 1] * f[:, 1, 0]
    bad = det == 0
    if bad.any():
        raise InputError(f"wrenches[{int(np.argmax(bad))}]: parallel edges, no contact point")
    x = (f[:, 0, 0] * tau[:, 1] - f[:, 1, 0] * tau[:, 0]) / det
    y = (f[:, 0, 1] * tau[:, 1] - f[:, 1, 1] * tau[:, 0]) / det
    return np.stack([x, y], axis=1)


def object_frame(
    fans: Fans, centroid: Sequence[float] | None, length: float | None, metric: str
) -> ObjectFrame:
    """The torque frame of ``fans``' object (defaults in docs/ranking.md).

    centroid: default the area centroid of ``contacts.outline``, else the mean contact point.
    length: default the largest distance from the centroid to an outline vertex (the
    farthest point of a polyline is a vertex), else to a contact point. Both options are
    checked by the metrics' declared types (``Vec2``, ``Positive``) before they get here.
    """
    loops = fans.contacts.outline if fans.contacts is not None else None
    loops = tuple(lp for lp in loops or () if len(lp))
    if centroid is not None:
        c = np.asarray(centroid, dtype=np.float64)
    else:
        c = loops_centroid(loops) if loops else np.full(2, np.nan)
        if not np.isfinite(c).all():  # no outline, or one of zero area
            c = contact_points(fans).mean(axis=0)
    if length is not None:
        ell = float(length)
    else:
        far = np.concatenate(loops) if loops else contact_points(fans)
        ell = float(np.max(np.hypot(far[:, 0] - c[0], far[:, 1] - c[1])))
        if not ell > 0:
            raise InputError(f"metric {metric}: every contact is at the centroid, no length")
    return ObjectFrame(c, ell)


def metric_wrenches(fans: Fans, frame: ObjectFrame) -> np.ndarray:
    """Metric wrenches (n, 2, 3) of every fan edge: unit force, torque about c over L."""
    w = fans.wrenches
    f = w[:, :, :2]
    fnorm = np.hypot(f[:, :, 0], f[:, :, 1])
    zero = ~(fnorm > 0).all(axis=1)
    if zero.any():
        raise InputError(f"wrenches[{int(np.argmax(zero))}]: an edge of zero force (pure torque)")
    cx, cy = frame.centroid
    # (p - c) x f = p x f - c x f, with p x f the fan's own torque
    tau = (w[:, :, 2] - (cx * f[:, :, 1] - cy * f[:, :, 0])) / frame.length
    out = np.concatenate([f, tau[:, :, None]], axis=2)
    return out / fnorm[:, :, None]


def map_grasps(
    kernel: Callable[[np.ndarray], np.ndarray],
    wrenches: np.ndarray,
    triples: np.ndarray,
    closure_of: np.ndarray | None = None,
) -> np.ndarray:
    """Apply a column kernel (6, 3, C) -> (C,) to every grasp, chunk by chunk.

    wrenches: (n, 2, 3) metric wrenches; triples: (K, 3) contact indices. Returns (K,).
    closure_of: the fans' own wrenches (n, 2, 3): then a grasp that the exact oracle finds
    not in force closure gets exactly 0 (the kernel runs only on the others), and a
    force-closure grasp at least TINY.
    """
    triples = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    out = np.zeros(len(triples))
    for s in range(0, len(triples), _CHUNK):
        t = triples[s : s + _CHUNK]
        if closure_of is None:
            out[s : s + len(t)] = kernel(_columns(wrenches, t))
            continue
        fc = positively_spans(closure_of[t].reshape(len(t), 6, 3))
        if fc.any():
            out[s : s + len(t)][fc] = np.maximum(kernel(_columns(wrenches, t[fc])), TINY)
    return out


def map_triples(
    kernel: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    wrenches: np.ndarray,
    triples: np.ndarray,
    closure_of: np.ndarray | None = None,
) -> np.ndarray:
    """Like :func:`map_grasps`, for a kernel ``(wrenches, triples (C, 3), out (C,))`` that
    reads each grasp's wrenches itself; always gated: 0 where the exact oracle finds no
    force closure, at least TINY elsewhere. closure_of None: every triple is known force
    closure (a ``proven`` grasp set), the oracle is skipped.
    """
    triples = np.asarray(triples).reshape(-1, 3)
    out = np.zeros(len(triples))
    if len(triples) and (triples.min() < 0 or triples.max() >= len(wrenches)):
        raise InputError(f"triples: contact indices outside 0..{len(wrenches) - 1}")
    if closure_of is None:
        # chunked, so that Python (and Ctrl-C) gets control between compiled calls
        for s in range(0, len(triples), _PROVEN_CHUNK):
            part = out[s : s + _PROVEN_CHUNK]
            np.maximum(kernel(wrenches, triples[s : s + _PROVEN_CHUNK], part), TINY, out=part)
        return out
    for s in range(0, len(triples), _CHUNK):
        t = triples[s : s + _CHUNK].astype(np.int64)
        fc = positively_spans(closure_of[t].reshape(len(t), 6, 3))
        if fc.any():
            tf = t[fc]
            out[s : s + len(t)][fc] = np.maximum(kernel(wrenches, tf, np.empty(len(tf))), TINY)
    return out


def _columns(wrenches: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(wrenches[t].reshape(len(t), 6, 3).transpose(1, 2, 0))


def _cross(u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]


def _dot(n: tuple[np.ndarray, ...], p: np.ndarray) -> np.ndarray:
    return n[0] * p[0] + n[1] * p[1] + n[2] * p[2]


def _norm(n: tuple[np.ndarray, ...]) -> np.ndarray:
    return np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])


def _dot_into(n: tuple[np.ndarray, ...], p: np.ndarray, out: np.ndarray, tmp: np.ndarray) -> None:
    """out = n . p, in place (the epsilon kernel's inner step; buffers of shape (C,))."""
    np.multiply(n[0], p[0], out=out)
    for j in (1, 2):
        np.multiply(n[j], p[j], out=tmp)
        out += tmp


def l1_epsilon(cols: np.ndarray) -> np.ndarray:
    """min over unit u of max_s u . w_s (the support function h(u) of the hull), per grasp.

    Every facet normal of the hull is the normal of a triangle of three of the six wrenches,
    and h(u) >= epsilon for every u when the origin is inside, so the minimum of h over the
    20 triangles' normals (both orientations) is exactly the distance to the nearest facet.
    No facet test: coplanar or repeated wrenches only repeat a candidate. Collinear
    triangles (zero normal) give 0/0 and are skipped by fmin. Negative when the origin is
    outside the hull. In place on (C,) buffers: the hot loop of ranking.
    """
    size = cols.shape[2]
    best = np.full(size, np.inf)
    hi, lo, h, tmp = (np.empty(size) for _ in range(4))
    edges: dict[tuple[int, int], np.ndarray] = {}  # w_b - w_a, shared by triangles
    with np.errstate(invalid="ignore", divide="ignore"):
        for a, b, c in _TRIANGLES:
            for e in ((a, b), (a, c)):
                if e not in edges:
                    edges[e] = cols[e[1]] - cols[e[0]]
            n = _cross(edges[a, b], edges[a, c])
            _dot_into(n, cols[a], hi, tmp)  # the plane's value, shared by a, b, c
            lo[:] = hi
            for d in range(6):
                if d not in (a, b, c):
                    _dot_into(n, cols[d], h, tmp)
                    np.maximum(hi, h, out=hi)
                    np.minimum(lo, h, out=lo)
            np.negative(lo, out=lo)
            np.minimum(hi, lo, out=hi)
            _dot_into(n, n, h, tmp)
            np.sqrt(h, out=h)
            np.divide(hi, h, out=hi)
            np.fmin(best, hi, out=best)
    return best


def linf_epsilon(cols: np.ndarray) -> np.ndarray:
    """min over unit u of the support function of W_0 + W_1 + W_2, W_i = conv{0, l_i, r_i}.

    h(u) = sum_i max(0, u . l_i, u . r_i). A facet of a Minkowski sum of three triangles is
    parallel to one triangle (normal l_i x r_i) or to an edge of two of them (e x e', edges
    l, r, r - l), so the minimum over these 3 + 27 normals, both orientations, is exact.
    """
    normals = [_cross(cols[2 * i], cols[2 * i + 1]) for i in range(3)]
    for i, j in _CONTACT_PAIRS:
        ei = (cols[2 * i], cols[2 * i + 1], cols[2 * i + 1] - cols[2 * i])
        ej = (cols[2 * j], cols[2 * j + 1], cols[2 * j + 1] - cols[2 * j])
        normals += [_cross(u, v) for u in ei for v in ej]
    best = np.full(cols.shape[2], np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        for n in normals:
            hp = hm = 0.0
            for i in range(3):
                dl, dr = _dot(n, cols[2 * i]), _dot(n, cols[2 * i + 1])
                hp = hp + np.maximum(np.maximum(dl, dr), 0.0)
                hm = hm - np.minimum(np.minimum(dl, dr), 0.0)
            best = np.fmin(best, np.minimum(hp, hm) / _norm(n))
    return best


def hull_volume(cols: np.ndarray) -> np.ndarray:
    """Volume of the convex hull of the six wrenches, per grasp.

    Sum over facet triangles of the tetrahedron volume to the vertex mean g. The wrenches
    are first moved by a fixed perturbation of relative size 2**-36 (so no four are
    coplanar and a strict one-side test finds each facet triangle once); the volume is off
    by about that relative amount.
    """
    scale = np.abs(cols).max(axis=(0, 1))
    p = cols + _perturb() * (_PERTURB_SCALE * scale)
    g = p.mean(axis=0)
    vol = np.zeros(cols.shape[2])
    for a, b, c in _TRIANGLES:
        n = _cross(p[b] - p[a], p[c] - p[a])
        h0 = _dot(n, p[a])
        above = below = np.ones(cols.shape[2], dtype=bool)
        for d in range(6):
            if d not in (a, b, c):
                s = _dot(n, p[d]) - h0
                above, below = above & (s > 0), below & (s < 0)
        vol += np.where(above | below, np.abs(_dot(n, g) - h0), 0.0)
    return vol / 6.0


def min_singular(cols: np.ndarray) -> np.ndarray:
    """Smallest singular value of the 3 x 3 grasp matrix of the contact normals' wrenches.

    Column i is the metric wrench of the unit inward normal force at contact i: the sum of
    its two unit edge wrenches (2 cos(alpha) times it), rescaled to unit force.
    """
    g = cols[0::2] + cols[1::2]  # (3 contacts, 3 components, C)
    g = g / np.hypot(g[:, 0], g[:, 1])[:, None]
    return np.linalg.svd(g.transpose(2, 1, 0), compute_uv=False)[:, -1]
