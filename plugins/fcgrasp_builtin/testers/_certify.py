"""Float choice of the certificates that ``_common.settled`` checks exactly.

A float tester's answer is accepted only when an exact check of a certificate confirms it
(``fcgrasp.closure``: ``holds_origin`` for "closure", ``separates`` and ``pair_separates``
for "not closure"; docs/testers.md, "Certificates"). Where a tester's own method yields
no certificate (GJK's final tetrahedron, its closest point, a hull facet, an LP's
solution), one is chosen here, in float, from the 20 determinants of the six wrenches:

* "closure": among the C(6, 4) = 15 tetrahedra, the one whose least barycentric weight
  (relative to its largest) is the largest;
* "not closure": among the 15 pairs (a, b) and both sides, the plane through the origin,
  w_a and w_b that leaves the other four wrenches farthest on one side.

Nothing here decides: a poor choice only makes the exact check fail, and the row then
gets the exact sign.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

_TRIPLES = list(combinations(range(6), 3))
_SUBSETS = np.array(_TRIPLES)
_TETRAS = np.array(list(combinations(range(6), 4)))
_PAIRS = np.array(list(combinations(range(6), 2)))
# The weights of tetrahedron (a, b, c, d): [b c d], -[a c d], [a b d], -[a b c].
_TETRA_IDX = np.array([[_TRIPLES.index(tuple(np.delete(t, i))) for i in range(4)] for t in _TETRAS])
_TETRA_SGN = np.array([1.0, -1.0, 1.0, -1.0])
# For pair (a, b) and each other i: [a b i] as +-(the sorted triple's determinant).
_PAIR_IDX = np.array(
    [
        [_TRIPLES.index(tuple(sorted((a, b, i)))) for i in range(6) if i not in (a, b)]
        for a, b in _PAIRS
    ]
)
_PAIR_SGN = np.array(
    [[-1.0 if a < i < b else 1.0 for i in range(6) if i not in (a, b)] for a, b in _PAIRS]
)


def float_dets(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches -> (K, 20) float ``det[w_a, w_b, w_c]`` over ``combinations(6, 3)``."""
    a, b, c = (w[:, _SUBSETS[:, k]] for k in range(3))
    return (c * np.cross(a, b)).sum(axis=-1)


def _relative_min(x: np.ndarray) -> np.ndarray:
    """(..., r) -> (...): the least entry over the largest |entry| (NaN-safe: -inf)."""
    top = np.abs(x).max(axis=-1)
    out = x.min(axis=-1) / np.where(top > 0, top, 1.0)
    return np.where(np.isfinite(out) & (top > 0), out, -np.inf)


def best_tetrahedra(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches -> (K, 4) the tetrahedron most likely to hold the origin."""
    lam = float_dets(w)[:, _TETRA_IDX] * _TETRA_SGN  # (K, 15, 4)
    score = np.maximum(_relative_min(lam), _relative_min(-lam))
    return _TETRAS[np.argmax(score, axis=1)]


def best_pairs(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) wrenches -> ((K, 2) pairs, (K,) sides): the plane through the origin and
    two wrenches most likely to leave the other four on the side ``side``."""
    t = float_dets(w)[:, _PAIR_IDX] * _PAIR_SGN  # (K, 15, 4): [a b i]
    score = np.stack([_relative_min(t), _relative_min(-t)], axis=-1).reshape(len(w), -1)
    best = np.argmax(score, axis=1)
    return _PAIRS[best // 2], np.where(best % 2 == 0, 1, -1).astype(np.int8)
