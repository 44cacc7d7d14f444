"""Float choice of the certificates that ``_common.settled`` checks exactly.

A float tester's answer is accepted only when an exact check of a certificate confirms it
(``fcgrasp.closure``: ``holds_origin`` for "closure", ``separates`` and ``pair_separates``
for "not closure"; docs/testers.md, "Certificates"). Where a tester's own method yields
no certificate (GJK's final tetrahedron, its closest point, a hull facet, an LP's
solution), one is chosen here, in float, from the 20 determinants of the six wrenches:

* "closure": among the C(6, 4) = 15 tetrahedra, one whose four float barycentric weights
  have one sign;
* "not closure": among the 15 pairs (a, b) and both sides, a plane through the origin,
  w_a and w_b with the other four wrenches on one side in float.

The first that fits is taken: a float weight or determinant that is wrong only near 0
makes the exact check fail, and comparisons are cheaper than ranking by margins.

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
    """(K, 6, 3) wrenches -> (20, K) float ``det[w_a, w_b, w_c]`` over ``combinations(6, 3)``
    (the layout of ``fcgrasp.predicates.orient3d_subsets``'s float stage: contiguous columns,
    each cross product formed once)."""
    cols = np.ascontiguousarray(np.asarray(w, dtype=np.float64).transpose(1, 2, 0))
    out = np.empty((len(_SUBSETS), cols.shape[2]))
    crosses: dict[tuple[int, int], tuple[np.ndarray, ...]] = {}
    for s, (ia, ib, ic) in enumerate(_TRIPLES):
        if (ia, ib) not in crosses:
            a, b = cols[ia], cols[ib]
            crosses[ia, ib] = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                               a[0] * b[1] - a[1] * b[0])  # fmt: skip
        x, c = crosses[ia, ib], cols[ic]
        out[s] = c[0] * x[0] + c[1] * x[1] + c[2] * x[2]
    return out


def best_tetrahedra(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches -> (K, 4) a tetrahedron whose float barycentric weights are all
    of one sign (the first of the 15; the first tetrahedron where none is)."""
    lam = float_dets(w)[_TETRA_IDX] * _TETRA_SGN[None, :, None]  # (15, 4, K)
    ok = (lam > 0).all(axis=1) | (lam < 0).all(axis=1)  # (15, K)
    return _TETRAS[np.argmax(ok, axis=0)]


def best_pairs(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) wrenches -> ((K, 2) pairs, (K,) sides): a plane through the origin and two
    wrenches with the float ``side [a b i]`` of the four others all >= 0, one > 0 (the
    first of the 30; the first pair where none is)."""
    t = float_dets(w)[_PAIR_IDX] * _PAIR_SGN[..., None]  # (15, 4, K): [a b i]
    some = (t != 0).any(axis=1)
    ok = np.concatenate([(t >= 0).all(axis=1) & some, (t <= 0).all(axis=1) & some])  # (30, K)
    best = np.argmax(ok, axis=0)
    return _PAIRS[best % 15], np.where(best < 15, 1, -1).astype(np.int8)
