"""The exact single-query force-closure test (docs/algorithm.md section 2): the oracle.

A set S of wrenches positively spans R^3 iff some pair of S is independent and, for every
pair a, b of S with a x b != 0, the values [a b c] over c in S take both a strictly
positive and a strictly negative value.

For three contacts S holds six wrenches, so the test needs the exact signs of the
C(6, 3) = 20 determinants of its triples. Given that some determinant is non-zero (S spans
R^3), a pair whose four determinants are all zero is exactly a parallel pair (a x b = 0,
skipped): were a x b != 0, all six wrenches would lie in the plane of a and b.

Certificates (docs/testers.md, "Certificates"). A float tester's answer is accepted only
when one of these exact checks confirms it, as a filtered predicate accepts its float
value: :func:`holds_origin` (four wrenches whose tetrahedron holds the origin strictly:
closure), :func:`separates` (a direction c with ``c . w >= 0`` for every wrench: not
closure) and :func:`pair_separates` (the same with ``c = +-(w_a x w_b)``, decided as
signs of ``[w_a w_b w_i]``). Each is a sufficient condition, decided exactly.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from .predicates import dot_sign, orient3d, orient3d_subsets

__all__ = [
    "exact_force_closure",
    "holds_origin",
    "pair_separates",
    "positively_spans",
    "separates",
    "spans_from_signs",
]

# Chunk of triples evaluated at once: bounds memory to a few tens of MB.
_CHUNK = 8192


def _tables(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index tables for a set of m wrenches.

    Returns (subsets (C(m,3), 3), pair_idx (C(m,2), m-2), pair_sgn (C(m,2), m-2)): for each
    pair (p, q) and each other r, the position of the sorted subset {p, q, r} in ``subsets``
    and the sign that turns det(sorted) into [p q r].
    """
    subsets = list(combinations(range(m), 3))
    pos = {s: k for k, s in enumerate(subsets)}
    pair_idx, pair_sgn = [], []
    for p, q in combinations(range(m), 2):
        row_i, row_s = [], []
        for r in range(m):
            if r in (p, q):
                continue
            row_i.append(pos[tuple(sorted((p, q, r)))])
            row_s.append(-1 if p < r < q else 1)  # (p, r, q) is one transposition of (p, q, r)
        pair_idx.append(row_i)
        pair_sgn.append(row_s)
    return np.array(subsets), np.array(pair_idx), np.array(pair_sgn, dtype=np.int8)


_TABLES = {m: _tables(m) for m in (4, 6)}


def positively_spans(w: np.ndarray) -> np.ndarray:
    """Exactly decide, for each set of m wrenches, whether it positively spans R^3.

    w: (K, m, 3) float64 with m in (4, 6). Returns (K,) bool.

    The six wrenches +-e_x, +-e_y, +-e_z span R^3 positively; five of them do not:

    >>> import numpy as np
    >>> w = np.vstack([np.eye(3), -np.eye(3)])
    >>> positively_spans(np.stack([w, w[[0, 1, 2, 3, 4, 2]]])).tolist()
    [True, False]
    """
    w = np.asarray(w, dtype=np.float64)
    k, m = w.shape[0], w.shape[1]
    subsets = _TABLES[m][0]
    out = np.empty(k, dtype=bool)
    for s in range(0, k, _CHUNK):
        out[s : s + _CHUNK] = spans_from_signs(orient3d_subsets(w[s : s + _CHUNK], subsets))
    return out


def spans_from_signs(sg: np.ndarray) -> np.ndarray:
    """The criterion of this module's docstring from exact signs: sg (K, C(m, 3)) int8, the
    signs of ``det[w_a, w_b, w_c]`` for the subsets ``combinations(range(m), 3)`` in
    order (m in (4, 6)). Returns (K,) bool: whether each set positively spans R^3.

    >>> import numpy as np
    >>> from itertools import combinations
    >>> w = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, -1, -1]], dtype=float)
    >>> sg = np.array([[np.sign(np.linalg.det(w[list(c)])) for c in combinations(range(4), 3)]])
    >>> sg.astype(int).tolist(), spans_from_signs(sg.astype(np.int8)).tolist()
    ([[1, -1, 1, -1]], [True])
    """
    sg = np.asarray(sg, dtype=np.int8)
    m = {4: 4, 20: 6}[sg.shape[1]]
    _, pair_idx, pair_sgn = _TABLES[m]
    t = sg[:, pair_idx] * pair_sgn  # (k, pairs, m-2): the signs of [p q r]
    both = (t > 0).any(axis=2) & (t < 0).any(axis=2)
    parallel = ~(t != 0).any(axis=2)
    return (both | parallel).all(axis=1) & (sg != 0).any(axis=1)


def exact_force_closure(wrenches: np.ndarray, triples: np.ndarray) -> np.ndarray:
    """Exact force closure of contact triples.

    wrenches: (n, 2, 3) float64 fan edges. triples: (K, 3) integer contact indices.
    Returns (K,) bool: True iff the six edge wrenches positively span R^3.

    >>> from fcgrasp import build_fans
    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> exact_force_closure(fans.wrenches, [[0, 1, 7], [0, 1, 2]]).tolist()
    [True, False]
    """
    triples = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    return positively_spans(np.asarray(wrenches, dtype=np.float64)[triples].reshape(-1, 6, 3))


def holds_origin(w: np.ndarray, tetra: np.ndarray) -> np.ndarray:
    """Exactly, whether the four wrenches ``w[k, tetra[k]]`` positively span R^3.

    w: (K, m, 3) float64; tetra: (K, 4) indices into m (rows with an index < 0 get False).
    Why it proves closure: for four vectors a, b, c, d of R^3, ``[b c d] a - [a c d] b +
    [a b d] c - [a b c] d = 0``, so the origin is a strictly positive combination of them,
    and they span R^3, iff ``[b c d], -[a c d], [a b d], -[a b c]`` are non-zero and of one
    sign (four exact orientations). A set holding such four positively spans R^3.

    >>> import numpy as np
    >>> t = np.array([[[1.0, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]])
    >>> holds_origin(t, [[0, 1, 2, 3]]).tolist(), holds_origin(t + 2.0, [[0, 1, 2, 3]]).tolist()
    ([True], [False])
    """
    w = np.asarray(w, dtype=np.float64)
    tetra = np.asarray(tetra, dtype=np.int64).reshape(-1, 4)
    ok = (tetra >= 0).all(axis=1)
    out = np.zeros(len(tetra), dtype=bool)
    if not ok.any():
        return out
    rows = np.flatnonzero(ok)
    a, b, c, d = (w[rows, tetra[rows, i]] for i in range(4))
    # one call for the four orientations [b c d], [a c d], [a b d], [a b c]
    s = orient3d(np.stack([b, a, a, a]), np.stack([c, c, b, b]), np.stack([d, d, d, c]))
    s = s * np.array([1, -1, 1, -1], dtype=np.int8)[:, None]
    out[rows] = (s != 0).all(axis=0) & (s == s[0]).all(axis=0)
    return out


def separates(w: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Exactly, whether ``direction[k]`` (non-zero) has ``direction[k] . w[k, i] >= 0`` for
    every wrench i: then the set lies in a closed half-space through the origin, which is
    not interior to its hull, so the set does not positively span R^3.

    w: (K, m, 3) float64; direction: (K, 3) float64 (rows zero or not finite get False).

    >>> import numpy as np
    >>> w = np.array([[[1.0, 0, 0], [0, 1, 0], [0, 0, 1e-300]]])
    >>> separates(w, [[1.0, 1, 1]]).tolist(), separates(w, [[1.0, -1, 0]]).tolist()
    ([True], [False])
    """
    w = np.asarray(w, dtype=np.float64)
    c = np.asarray(direction, dtype=np.float64).reshape(-1, 3)
    ok = np.isfinite(c).all(axis=1) & (c != 0).any(axis=1)
    out = np.zeros(len(c), dtype=bool)
    if ok.any():
        rows = np.flatnonzero(ok)
        out[rows] = (dot_sign(c[rows, None, :], w[rows]) >= 0).all(axis=1)
    return out


def pair_separates(w: np.ndarray, pair: np.ndarray, side: np.ndarray) -> np.ndarray:
    """Exactly, whether ``c = side (w_a x w_b)`` separates (:func:`separates`) for the pair
    ``(a, b) = pair[k]``: ``side [w_a w_b w_i] >= 0`` for every other i, one of them
    non-zero (then ``w_a x w_b != 0``; ``c . w_a = c . w_b = 0``). Needs no rounded c.

    w: (K, m, 3) float64; pair: (K, 2) distinct indices into m; side: (K,) +1 or -1.

    >>> import numpy as np
    >>> w = np.array([[[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 2]]])
    >>> pair_separates(w, [[0, 1]], [1]).tolist(), pair_separates(w, [[0, 1]], [-1]).tolist()
    ([True], [False])
    """
    w = np.asarray(w, dtype=np.float64)
    pair = np.asarray(pair, dtype=np.int64).reshape(-1, 2)
    k, m = w.shape[0], w.shape[1]
    rows = np.arange(k)
    a, b = w[rows, pair[:, 0]], w[rows, pair[:, 1]]
    keep = np.ones((k, m), dtype=bool)
    keep[rows, pair[:, 0]] = keep[rows, pair[:, 1]] = False  # [a b a] = [a b b] = 0
    others = w[keep].reshape(k, m - 2, 3)
    sg = orient3d(a[:, None], b[:, None], others) * np.asarray(side, dtype=np.int8).reshape(-1, 1)
    return (sg >= 0).all(axis=1) & (sg > 0).any(axis=1)
