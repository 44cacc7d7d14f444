"""Orientation predicates: the exact sign of ``det[a, b, c]`` of wrenches and of 2-D
cross products, each a float evaluation with a proven error bound first.

Error bound (orient3d). For ``det = a0 (b1 c2 - b2 c1) + a1 (b2 c0 - b0 c2) + a2 (b0 c1 - b1 c0)``
evaluated in that order in round-to-nearest float64 with unit roundoff ``u = 2**-53``,
``|fl(det) - det| <= 5u P + O(u^2) P`` where ``P`` is the permanent (the same expression with
every term replaced by its absolute value). We use ``8u P`` plus an absolute
``2**-1000 (1 + |a0| + |a1| + |a2|)`` for underflow: each of the six products ``b_i c_j``
may lose up to ``2**-1075`` to underflow, which the outer factor ``a_i`` multiplies (the
sums and the outer products add at most ``3 * 2**-1075``), and the permanent, computed
with the same underflow, may miss the same terms. Without the factor ``1 + sum |a_i|``
an input with components near ``2**95`` and products below ``2**-1022`` got a wrong
certain sign. When every input of an entry is an integer and ``P < 2**52``, every
intermediate value is an exact integer, so the float sign is exact and certain. The
entries the bound leaves uncertain go to the exact stage (:mod:`fcgrasp.predicates._expansion`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._expansion import (
    _ABS_TINY,
    _INT_EXACT,
    _ORIENT2D_BOUND,
    ORIENT3D_BOUND,
    _indexed_sign_kernel,
    _int_det3_sign,
    _rows_sign_kernel,
    _sign_obj,
    to_exact_ints,
)

__all__ = [
    "orient3d",
    "orient3d_filtered",
    "orient3d_subsets",
    "orient2d",
    "exact_orient3d",
    "exact_orient2d",
    "orient3d_rows_bound",
    "orient3d_indexed",
    "orient3d_indexed_counted",
    "dot_sign",
]


def _det3_float(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Float determinant det[a, b, c] and its permanent, broadcast over leading axes."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    m0 = b1 * c2 - b2 * c1
    m1 = b2 * c0 - b0 * c2
    m2 = b0 * c1 - b1 * c0
    det = a0 * m0 + a1 * m1 + a2 * m2
    perm = (
        np.abs(a0) * (np.abs(b1 * c2) + np.abs(b2 * c1))
        + np.abs(a1) * (np.abs(b2 * c0) + np.abs(b0 * c2))
        + np.abs(a2) * (np.abs(b0 * c1) + np.abs(b1 * c0))
    )
    return det, perm


def _certain(
    det: np.ndarray, perm: np.ndarray, bound: float, *vecs: np.ndarray, tiny: Any = _ABS_TINY
) -> np.ndarray:
    """Mask of entries whose float sign is proven (NaN/inf intermediates are never certain).

    tiny: the absolute underflow term (module docstring), a float or broadcast array."""
    ok = np.abs(det) > bound * perm + tiny
    # Small-integer inputs: the float evaluation is exact, zero included.
    small = (perm < _INT_EXACT) & ~ok
    if small.any():
        integral = np.ones(det.shape, dtype=bool)
        for v in vecs:
            vb = np.broadcast_to(v, det.shape + (v.shape[-1],))
            integral &= np.all(vb == np.round(vb), axis=-1)
        ok |= small & integral
    return ok & np.isfinite(det)


def orient3d_filtered(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Float ``det[a, b, c]`` and a boolean mask of the entries whose float sign is proven.

    a, b, c: (..., 3) float64 arrays, broadcast against each other.
    Returns (det, certain), both of the broadcast shape without the last axis.

    >>> import numpy as np
    >>> a, b = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    >>> det, certain = orient3d_filtered(a, b, np.array([[0.0, 0.0, 2.0], [1.0, 1.0, 0.0]]))
    >>> det.tolist(), certain.tolist()
    ([2.0, 0.0], [True, True])
    """
    a, b, c = (np.asarray(x, dtype=np.float64) for x in (a, b, c))
    det, perm = _det3_float(a, b, c)
    return det, _certain(det, perm, ORIENT3D_BOUND, a, b, c, tiny=_underflow_term(a))


def _underflow_term(a: np.ndarray) -> np.ndarray:
    """``2**-1000 (1 + |a0| + |a1| + |a2|)`` for the outer vector a of ``a . (b x c)``."""
    return _ABS_TINY * (1.0 + np.abs(a).sum(axis=-1))


def orient3d_rows_bound(
    b: np.ndarray, c: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Float ``det[b_r, c_r, v_s]`` for every row r of b, c (R, 3) and every v_s of v (S, 3).

    Returns (det, err), both (R, S), with ``|det - exact| <= err``: ``err = 8u P +
    2**-1000 (1 + |v_s|_1)`` (module docstring; v is the outer factor here), 0 where the
    small-integer path makes the float value exact, +inf where an intermediate is not
    finite; the sign of det is proven where ``|det| > err``.
    The cofactors ``b_r x c_r`` are formed once per row and dotted
    with every v (a matrix product, in any summation order: a length-3 dot product with
    exact or rounded cofactors stays within 4u of the permanent, inside the 8u bound).

    >>> import numpy as np
    >>> b, c = np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]])
    >>> det, err = orient3d_rows_bound(b, c, np.array([[0.0, 0, 3], [0.1, 0.2, -0.3]]))
    >>> det.tolist(), bool((np.abs(det) > err).all())
    ([[3.0, -0.3]], True)
    """
    b, c, v = (np.asarray(x, dtype=np.float64) for x in (b, c, v))
    cof = np.stack(
        [
            b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1],
            b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2],
            b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0],
        ],
        axis=1,
    )
    pcof = np.stack(
        [
            np.abs(b[:, 1] * c[:, 2]) + np.abs(b[:, 2] * c[:, 1]),
            np.abs(b[:, 2] * c[:, 0]) + np.abs(b[:, 0] * c[:, 2]),
            np.abs(b[:, 0] * c[:, 1]) + np.abs(b[:, 1] * c[:, 0]),
        ],
        axis=1,
    )
    det = cof @ v.T
    perm = pcof @ np.abs(v).T
    err = ORIENT3D_BOUND * perm + _underflow_term(v)[None, :]
    row_int = np.all(b == np.round(b), axis=1) & np.all(c == np.round(c), axis=1)
    col_int = np.all(v == np.round(v), axis=1)
    if row_int.any() and col_int.any():
        exact = (perm < _INT_EXACT) & row_int[:, None] & col_int[None, :]
        err[exact] = 0.0
    err[~(np.isfinite(det) & np.isfinite(perm))] = np.inf
    return det, err


def exact_orient3d(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact sign of ``det[a, b, c]`` for (m, 3) float64 rows: int8 array of -1, 0, +1.

    The compiled expansion stage decides every row whose components lie in its range; the
    others (if any) go to Python integers.

    >>> import numpy as np
    >>> a = np.array([[1.0, 0, 0], [1, 2, 3]])
    >>> b, c = np.array([[0.0, 1, 0], [4, 5, 6]]), np.array([[0.0, 0, 1], [7, 8, 9]])
    >>> exact_orient3d(a, b, c).tolist()
    [1, 0]
    """
    a, b, c = (
        np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(-1, 3)) for x in (a, b, c)
    )
    sign = np.empty(len(a), dtype=np.int8)
    if len(a):
        _rows_sign_kernel(a, b, c, sign)
    return _int_fallback(sign, a, b, c)


def _int_fallback(sign: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Replace the entries the expansion stage left (sign 2) by Python-integer signs."""
    left = np.flatnonzero(sign == 2)
    if len(left):
        sign[left] = _int_det3_sign(
            to_exact_ints(a[left]), to_exact_ints(b[left]), to_exact_ints(c[left])
        )
    return sign


def orient3d(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, *, return_uncertain: bool = False
) -> np.ndarray | tuple[np.ndarray, int]:
    """Exact sign of ``det[a, b, c]`` (orient3d of three wrenches).

    a, b, c: (..., 3) float64 arrays, broadcast against each other.
    Returns an int8 array of -1, 0, +1 of the broadcast shape without the last axis; with
    ``return_uncertain=True`` also the number of entries decided by the exact stage.

    The doubles nearest 0.1, ..., 0.9 have determinant +4.16e-18 exactly; the float
    cross-then-dot product gets its sign wrong, orient3d does not:

    >>> import numpy as np
    >>> a, b = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    >>> orient3d(a, b, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1.0, 1.0, 0.0]])).tolist()
    [1, -1, 0]
    >>> m = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]])
    >>> bool(np.cross(m[0], m[1]) @ m[2] < 0), int(orient3d(*m))
    (True, 1)
    """
    a, b, c = (np.asarray(x, dtype=np.float64) for x in (a, b, c))
    if max(a.ndim, b.ndim, c.ndim) == 1:  # three single vectors: a batch of one
        sign, nu = orient3d(a[None], b[None], c[None], return_uncertain=True)
        return (sign[0], nu) if return_uncertain else sign[0]
    det, certain = orient3d_filtered(a, b, c)
    sign = np.sign(det).astype(np.int8)
    unsure = ~certain
    nu = int(unsure.sum())
    if nu:
        shape = det.shape + (3,)
        idx = np.nonzero(unsure)
        sign[idx] = exact_orient3d(
            np.broadcast_to(a, shape)[idx],
            np.broadcast_to(b, shape)[idx],
            np.broadcast_to(c, shape)[idx],
        )
    return (sign, nu) if return_uncertain else sign


def orient3d_subsets(w: np.ndarray, subsets: np.ndarray) -> np.ndarray:
    """Exact signs of ``det[w[:, a], w[:, b], w[:, c]]`` for every row (a, b, c) of ``subsets``.

    w: (K, m, 3) float64, K sets of m vectors; subsets: (S, 3) integer indices into m.
    Returns (K, S) int8 of -1, 0, +1, equal to :func:`orient3d` entry by entry. Faster for
    many subsets of one set: each cross product ``w_a x w_b`` is formed once, the float
    stage runs on contiguous (K,) columns, and a first filter uses the per-set bound
    ``perm <= 6 M^3`` (M the largest |component| of the set) so that only the entries it
    leaves uncertain need their permanent; the still uncertain go to the exact stage.

    >>> import numpy as np
    >>> w = np.array([[[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0]]])
    >>> orient3d_subsets(w, np.array([[0, 1, 2], [0, 1, 3], [1, 0, 2]])).tolist()
    [[1, 0, -1]]
    """
    w = np.asarray(w, dtype=np.float64)
    subsets = np.asarray(subsets, dtype=np.int64).reshape(-1, 3)
    k = w.shape[0]
    cols = np.ascontiguousarray(w.transpose(1, 2, 0))  # (m, 3, K): column [i, j] is contiguous
    det = np.empty((subsets.shape[0], k))
    crosses: dict[tuple[int, int], tuple[np.ndarray, ...]] = {}
    for s, (ia, ib, ic) in enumerate(subsets.tolist()):
        if (ia, ib) not in crosses:
            a, b = cols[ia], cols[ib]
            crosses[ia, ib] = (
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            )
        x, c = crosses[ia, ib], cols[ic]
        # det[a, b, c] = c . (a x b), the evaluation order the module's bound covers
        det[s] = c[0] * x[0] + c[1] * x[1] + c[2] * x[2]
    # Each of the permanent's six terms is at most M^3; 6 * 8u * M^3 (computed with a
    # relative rounding below 4u) exceeds the 5u perm + O(u^2) error bound.
    big = np.abs(cols).max(axis=(0, 1))
    ok = np.abs(det) > (6.0 * ORIENT3D_BOUND) * (big * big * big) + _ABS_TINY  # False for NaN
    sign = np.sign(det).astype(np.int8)
    unsure = np.nonzero(~ok)
    if len(unsure[0]):
        sub, row = subsets[unsure[0]], unsure[1]
        a, b, c = w[row, sub[:, 0]], w[row, sub[:, 1]], w[row, sub[:, 2]]
        _, perm = _det3_float(a, b, c)  # the permanent of |[a b c]|, any expansion order
        d = det[unsure]
        ok = np.abs(d) > ORIENT3D_BOUND * perm + _underflow_term(c)
        # small-integer inputs: the float evaluation is exact, zero included
        integral = np.all(a == np.round(a), axis=1) & np.all(b == np.round(b), axis=1)
        integral &= np.all(c == np.round(c), axis=1)
        ok |= (perm < _INT_EXACT) & integral & np.isfinite(d)
        unsure = (unsure[0][~ok], unsure[1][~ok])
    if len(unsure[0]):
        sub, row = subsets[unsure[0]], unsure[1]
        sign[unsure] = exact_orient3d(w[row, sub[:, 0]], w[row, sub[:, 1]], w[row, sub[:, 2]])
    return np.ascontiguousarray(sign.T)


def orient3d_indexed(
    table: np.ndarray, ia: np.ndarray, ib: np.ndarray, ic: np.ndarray
) -> np.ndarray:
    """Exact sign of ``det[table[ia], table[ib], table[ic]]`` for index arrays ia, ib, ic.

    table: (t, 3) float64 vectors; ia, ib, ic: integer arrays of one shape. Returns int8
    signs of that shape. One compiled pass per entry: the gather, the float filter of
    :func:`orient3d` (which rows are integers is decided once per table row), and for the
    entries it leaves the exact expansion stage.

    >>> import numpy as np
    >>> table = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> orient3d_indexed(table, [0, 1, 0], [1, 0, 1], [2, 2, 0]).tolist()
    [1, -1, 0]
    """
    return orient3d_indexed_counted(table, ia, ib, ic)[0]


def orient3d_indexed_counted(
    table: np.ndarray, ia: np.ndarray, ib: np.ndarray, ic: np.ndarray
) -> tuple[np.ndarray, int]:
    """:func:`orient3d_indexed` and the number of entries decided past the float filter.

    >>> import numpy as np
    >>> table = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> signs, past_filter = orient3d_indexed_counted(table, [0], [1], [2])
    >>> signs.tolist(), past_filter
    ([1], 0)
    """
    table = np.ascontiguousarray(table, dtype=np.float64).reshape(-1, 3)
    ia, ib, ic = np.broadcast_arrays(*(np.asarray(x, dtype=np.int64) for x in (ia, ib, ic)))
    shape = ia.shape
    ia, ib, ic = (np.ascontiguousarray(x).reshape(-1) for x in (ia, ib, ic))
    sign = np.empty(len(ia), dtype=np.int8)
    nexact = 0
    if len(ia):
        if ia.min() < -len(table) or max(ia.max(), ib.max(), ic.max()) >= len(table):
            raise IndexError("orient3d_indexed: index out of range")
        if min(ib.min(), ic.min()) < -len(table):
            raise IndexError("orient3d_indexed: index out of range")
        t = len(table)
        ia, ib, ic = ia % t, ib % t, ic % t  # numpy semantics for negative indices
        whole = np.all(table == np.round(table), axis=1)
        nexact = int(_indexed_sign_kernel(table, whole, ia, ib, ic, sign))
        left = np.flatnonzero(sign == 2)
        if len(left):
            ints = to_exact_ints(table)
            sign[left] = _int_det3_sign(ints[ia[left]], ints[ib[left]], ints[ic[left]])
    return sign.reshape(shape), nexact


def exact_orient2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact sign of ``a0 b1 - a1 b0`` for (m, 2) float64 rows.

    >>> import numpy as np
    >>> a, b = np.array([[1.0, 0.0], [3.0, 1.0]]), np.array([[0.0, 1.0], [6.0, 2.0]])
    >>> exact_orient2d(a, b).tolist()
    [1, 0]
    """
    a, b = (to_exact_ints(np.asarray(x, dtype=np.float64).reshape(-1, 2)) for x in (a, b))
    return _sign_obj(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def orient2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact sign of the 2-D cross product ``a0 b1 - a1 b0``; a, b: (..., 2) float64.

    >>> import numpy as np
    >>> orient2d(np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 1.0], [2.0, 0.0]])).tolist()
    [1, 0]
    """
    a, b = (np.asarray(x, dtype=np.float64) for x in (a, b))
    if max(a.ndim, b.ndim) == 1:  # two single vectors: a batch of one
        return orient2d(a[None], b[None])[0]
    p, q = a[..., 0] * b[..., 1], a[..., 1] * b[..., 0]
    det = p - q
    certain = _certain(det, np.abs(p) + np.abs(q), _ORIENT2D_BOUND, a, b)
    sign = np.sign(det).astype(np.int8)
    unsure = ~certain
    if unsure.any():
        shape = det.shape + (2,)
        idx = np.nonzero(unsure)
        sign[idx] = exact_orient2d(np.broadcast_to(a, shape)[idx], np.broadcast_to(b, shape)[idx])
    return sign


def dot_sign(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact sign of the dot product ``a . b`` of (..., 3) float64 vectors, broadcast.

    Why: a certificate "every wrench w has c . w >= 0" (all of them in a closed half-space,
    so the origin is not interior to their hull) is only a proof when each sign is exact.
    Float first: ``fl(a0 b0 + a1 b1 + a2 b2)`` is within ``3u P / (1 - 3u)`` of the exact
    value (``P = sum |a_i b_i|``, Higham, Accuracy and Stability, 3.1); the filter takes
    ``8u P`` plus the absolute ``2**-1000`` for underflow (each product loses at most
    2**-1075). Entries it leaves (and any non-finite product) go to Python integers, each
    vector scaled by its own power of two (``to_exact_ints``: positive scalings keep the
    sign). Inputs must be finite. Returns int8 -1, 0, +1 of the broadcast shape.

    The float sum of this dot product is 0 (1e16 + 1 rounds to 1e16); its exact sign is +1:

    >>> import numpy as np
    >>> dot_sign(np.array([1e16, 1.0, -1.0]), np.array([1.0, 1.0, 1e16])).tolist()
    1
    """
    a, b = (np.asarray(x, dtype=np.float64) for x in (a, b))
    if max(a.ndim, b.ndim) == 1:  # two single vectors: a batch of one
        return dot_sign(a[None], b[None])[0]
    a, b = np.broadcast_arrays(a, b)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):  # left to the exact stage
        p0, p1, p2 = a[..., 0] * b[..., 0], a[..., 1] * b[..., 1], a[..., 2] * b[..., 2]
        dot = p0 + p1 + p2
        perm = np.abs(p0) + np.abs(p1) + np.abs(p2)
    certain = (np.abs(dot) > ORIENT3D_BOUND * perm + _ABS_TINY) & np.isfinite(perm)
    sign = np.where(certain, np.sign(np.where(certain, dot, 0.0)), 0).astype(np.int8)
    idx = np.nonzero(~certain)
    if len(idx[0]):
        x, y = to_exact_ints(a[idx]), to_exact_ints(b[idx])
        sign[idx] = _sign_obj(x[:, 0] * y[:, 0] + x[:, 1] * y[:, 1] + x[:, 2] * y[:, 2])
    return sign
