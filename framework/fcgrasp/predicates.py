"""Exact sign predicates: the only place where fcgrasp decides a sign.

Every closure decision in fcgrasp is the sign of a small determinant of float64 wrenches.
Each predicate here evaluates in float64 first, with a proven forward error bound, and
re-evaluates exactly only the entries whose float value is within that bound of zero.
Float64 values are dyadic rationals, so the exact stage scales each vector by a power of
two to Python integers and computes the determinant with integer arithmetic (positive
scaling of a vector never changes a determinant's sign).

Algorithms (FINDFG, testers, ...) call these functions and never compare a float with
zero, or two floats with each other, to make a decision themselves.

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
intermediate value is an exact integer, so the float sign is exact and certain.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

__all__ = [
    "orient3d",
    "orient3d_filtered",
    "orient3d_subsets",
    "orient2d",
    "exact_orient3d",
    "exact_orient2d",
    "to_exact_ints",
    "orient3d_rows_bound",
    "orient3d_indexed",
    "orient3d_indexed_counted",
    "sort_by_exact_key",
    "quotient_interval",
    "enclosure_keys",
    "ORIENT3D_BOUND",
]

_U = 2.0**-53
ORIENT3D_BOUND = 8.0 * _U  # relative to the permanent
_ORIENT2D_BOUND = 4.0 * _U
_ABS_TINY = 2.0**-1000
_INT_EXACT = 2.0**52  # margin over 2**53 for the rounding of the float permanent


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


_WIDEN = 1.0 + 2.0**-40  # covers the few roundings of the radius computation itself


def quotient_interval(
    num: np.ndarray, num_err: np.ndarray, den: np.ndarray, den_err: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Closed float interval [lo, hi] proven to hold the exact quotient num* / den*.

    num, den: float values with ``|num - num*| <= num_err``, ``|den - den*| <= den_err``
    (e.g. from :func:`orient3d_rows_bound`), broadcast against each other. Where
    ``|den| <= 2 den_err`` (or any value is not finite) the interval is (-inf, +inf).

    Proof of the radius: with ``q = num / den`` (real), ``|num*/den* - q| <=
    (num_err + |q| den_err) / (|den| - den_err)``. The float quotient ``fl(q)`` is within
    ``u |q|`` of q, and ``fl(q) -+ r`` within ``u (|fl(q)| + r)`` of the real end point;
    the term ``2**-50 |fl(q)|`` (8u) plus the relative widening ``1 + 2**-40`` of the
    radius cover these roundings and those of the radius formula (a handful of u each).
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        aden = np.abs(den)
        ok = aden > 2.0 * den_err  # False where den_err is inf or den is NaN
        q = num / den
        aq = np.abs(q)
        rad = (num_err + aq * den_err * _WIDEN) / (aden - den_err)
        rad = rad * _WIDEN + aq * 2.0**-50 + _ABS_TINY
        ok = ok & np.isfinite(rad)  # also rejects non-finite num, num_err and q
        lo = np.where(ok, q - rad, -np.inf)
        hi = np.where(ok, q + rad, np.inf)
    return lo, hi


def _monotone_bits(x: np.ndarray) -> np.ndarray:
    """int64 keys ordered exactly like the float64 values x (no NaN; -0.0 and 0.0 equal)."""
    i = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
    return np.where(i < 0, -(i & np.int64(0x7FFFFFFFFFFFFFFF)), i)


def enclosure_keys(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Integer keys of enclosures [lo, hi] (float64, lo <= hi, may be infinite, no NaN).

    Returns int64 (lo_key, hi_key) with lo_key even and hi_key odd: lo_key is the key of lo
    rounded down to an even key, hi_key that of hi rounded up to an odd one (a slightly
    wider enclosure, +inf above every finite hi). So ``hi_key[a] < lo_key[b]`` proves
    a < b, a hi key never equals a lo key, and two enclosures [lo_key, hi_key] that meet
    are exactly the pairs whose order is not proven.
    """
    return _monotone_bits(lo) & np.int64(-2), _monotone_bits(hi) | np.int64(1)


# ---------------------------------------------------------------- compiled exact stage
#
# Exact sign of det[a, b, c] from float64 components without Python integers: the
# determinant is a sum of six triple products, each formed exactly as a floating-point
# expansion (Dekker's product with Veltkamp's splitting, Knuth's TwoSum), and summed
# exactly (Shewchuk, "Adaptive precision floating-point arithmetic and fast robust
# geometric predicates", 1997: two_two_diff, scale_expansion_zeroelim,
# fast_expansion_sum_zeroelim). The sum is a nonoverlapping expansion whose largest
# component (the last one) has the sign of the exact determinant. The expansions are
# exact only without overflow and underflow: an entry with a nonzero component outside
# [2**-200, 2**200] is left to the Python-integer stage (its products and their rounding
# errors then stay within [2**-760, 2**620], far from both limits).

_SPLITTER = 134217729.0  # 2**27 + 1
_RANGE_LO, _RANGE_HI = 2.0**-200, 2.0**200


@numba.njit(cache=True, inline="always")
def _two_sum(a, b):
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@numba.njit(cache=True, inline="always")
def _fast_two_sum(a, b):  # |a| >= |b| or a == 0
    x = a + b
    return x, b - (x - a)


@numba.njit(cache=True, inline="always")
def _split(a):
    c = _SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


@numba.njit(cache=True, inline="always")
def _two_prod(a, b):
    x = a * b
    ahi, alo = _split(a)
    bhi, blo = _split(b)
    err = x - ahi * bhi
    err = err - alo * bhi
    err = err - ahi * blo
    return x, alo * blo - err


@numba.njit(cache=True, inline="always")
def _cofactor(p, q, r, s, out):
    """out[0:4] = p q - r s exactly (Shewchuk's two_two_diff; components increasing)."""
    x1, x0 = _two_prod(p, q)
    y1, y0 = _two_prod(r, s)
    # two_one_diff(x1, x0, y0) -> (i, t1, t0); then two_one_diff(i, t1, y1) ...
    i, o0 = _two_sum(x0, -y0)
    j, o1 = _two_sum(x1, i)
    # (j, o1, o0) = x - y0; subtract y1
    i, o1b = _two_sum(o1, -y1)
    k, o2 = _two_sum(j, i)
    out[0] = o0
    out[1] = o1b
    out[2] = o2
    out[3] = k


@numba.njit(cache=True)
def _scale_zeroelim(e, elen, b, h):
    """h = e * b (Shewchuk's scale_expansion_zeroelim); returns the length of h."""
    bhi, blo = _split(b)
    q = e[0] * b
    ahi, alo = _split(e[0])
    err = ((q - ahi * bhi) - alo * bhi) - ahi * blo
    hh = alo * blo - err
    hl = 0
    if hh != 0.0:
        h[hl] = hh
        hl += 1
    for i in range(1, elen):
        enow = e[i]
        p1 = enow * b
        ahi, alo = _split(enow)
        err = ((p1 - ahi * bhi) - alo * bhi) - ahi * blo
        p0 = alo * blo - err
        s, hh = _two_sum(q, p0)
        if hh != 0.0:
            h[hl] = hh
            hl += 1
        q, hh = _fast_two_sum(p1, s)
        if hh != 0.0:
            h[hl] = hh
            hl += 1
    if q != 0.0 or hl == 0:
        h[hl] = q
        hl += 1
    return hl


@numba.njit(cache=True)
def _sum_zeroelim(e, elen, f, flen, h):
    """h = e + f (Shewchuk's fast_expansion_sum_zeroelim); returns the length of h."""
    enow = e[0]
    fnow = f[0]
    ei = 0
    fi = 0
    if (fnow > enow) == (fnow > -enow):
        q = enow
        ei += 1
        enow = e[ei] if ei < elen else 0.0
    else:
        q = fnow
        fi += 1
        fnow = f[fi] if fi < flen else 0.0
    hl = 0
    if ei < elen and fi < flen:
        if (fnow > enow) == (fnow > -enow):
            q, hh = _fast_two_sum(enow, q)
            ei += 1
            enow = e[ei] if ei < elen else 0.0
        else:
            q, hh = _fast_two_sum(fnow, q)
            fi += 1
            fnow = f[fi] if fi < flen else 0.0
        if hh != 0.0:
            h[hl] = hh
            hl += 1
        while ei < elen and fi < flen:
            if (fnow > enow) == (fnow > -enow):
                q, hh = _two_sum(q, enow)
                ei += 1
                enow = e[ei] if ei < elen else 0.0
            else:
                q, hh = _two_sum(q, fnow)
                fi += 1
                fnow = f[fi] if fi < flen else 0.0
            if hh != 0.0:
                h[hl] = hh
                hl += 1
    while ei < elen:
        q, hh = _two_sum(q, enow)
        ei += 1
        enow = e[ei] if ei < elen else 0.0
        if hh != 0.0:
            h[hl] = hh
            hl += 1
    while fi < flen:
        q, hh = _two_sum(q, fnow)
        fi += 1
        fnow = f[fi] if fi < flen else 0.0
        if hh != 0.0:
            h[hl] = hh
            hl += 1
    if q != 0.0 or hl == 0:
        h[hl] = q
        hl += 1
    return hl


@numba.njit(cache=True, inline="always")
def _in_range(x):
    ax = abs(x)
    return ax == 0.0 or (ax >= _RANGE_LO and ax <= _RANGE_HI)


_DD_BOUND = 128.0 * _U * _U  # stage B, relative to the permanent (proof in _dd_det3)


@numba.njit(cache=True, inline="always")
def _dd_det3(a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """Stage B: det[a, b, c] to about 106 bits, and its proven error bound.

    Cofactor i is ``x_i - y_i`` of two exact products (x, x') and (y, y') (Dekker):
    ``m_i = s_i + (t_i + x'_i - y'_i)`` with (s_i, t_i) = TwoSum(x_i, -y_i) exact. Then
    ``det = sum a_i s_i + sum a_i (t_i + x'_i - y'_i)``: the three products a_i s_i are
    exact pairs (P_i, p_i); the small second sum (each tail at most u of its head) is
    evaluated in float with error below 23 u^2 P (P the permanent); the seven terms are
    summed by cascaded TwoSum (Ogita, Rump, Oishi, Sum2: error at most
    ``u |S| + gamma_6^2 sum |terms|``, with sum |terms| <= (1 + 4u) P). So
    ``|res - det| <= u |res| + 61 u^2 P`` (rounded up, plus 2**-1000), and the sign of res
    is proven when ``|res| > 128 u^2 P + 2**-1000`` (the u |res| term is absorbed: with
    ``|res| > 128 u^2 P``, ``u |res| + 61 u^2 P < |res|``). Valid without underflow and
    overflow (callers check the range).
    """
    x, xe = _two_prod(b1, c2)
    y, ye = _two_prod(b2, c1)
    s0, t0 = _two_sum(x, -y)
    r0 = (t0 + xe) - ye
    x, xe = _two_prod(b2, c0)
    y, ye = _two_prod(b0, c2)
    s1, t1 = _two_sum(x, -y)
    r1 = (t1 + xe) - ye
    x, xe = _two_prod(b0, c1)
    y, ye = _two_prod(b1, c0)
    s2, t2 = _two_sum(x, -y)
    r2 = (t2 + xe) - ye
    p0, q0 = _two_prod(a0, s0)
    p1, q1 = _two_prod(a1, s1)
    p2, q2 = _two_prod(a2, s2)
    small = a0 * r0 + a1 * r1 + a2 * r2
    s, e = _two_sum(p0, p1)
    s, f = _two_sum(s, p2)
    e += f
    s, f = _two_sum(s, q0)
    e += f
    s, f = _two_sum(s, q1)
    e += f
    s, f = _two_sum(s, q2)
    e += f
    s, f = _two_sum(s, small)
    e += f
    return s + e


@numba.njit(cache=True, inline="always")
def _zero_minors(p0, p1, q0, q1):
    """Whether ``p0 q1 - p1 q0 == 0`` exactly: the two exact products (rounded value and
    Dekker's error term, a unique representation) are equal."""
    x, xe = _two_prod(p0, q1)
    y, ye = _two_prod(p1, q0)
    return x == y and xe == ye


@numba.njit(cache=True)
def _expansion_det3_sign(a0, a1, a2, b0, b1, b2, c0, c1, c2, perm, buf):
    """Exact sign of det[a, b, c] (+1, 0, -1), or 2 when a component is out of range.

    perm: the float permanent (stage B's bound); buf: float64 scratch of >= 68 entries.
    A structural zero first (the force columns of rank <= 1, exactly: wrenches of
    parallel forces), then stage B (double-double), then the exact expansion."""
    if not (
        _in_range(a0)
        and _in_range(a1)
        and _in_range(a2)
        and _in_range(b0)
        and _in_range(b1)
        and _in_range(b2)
        and _in_range(c0)
        and _in_range(c1)
        and _in_range(c2)
    ):
        return 2
    if _zero_minors(a0, a1, b0, b1) and _zero_minors(a0, a1, c0, c1):
        if _zero_minors(b0, b1, c0, c1):
            return 0  # the first two columns have rank <= 1 (e.g. parallel forces)
    res = _dd_det3(a0, a1, a2, b0, b1, b2, c0, c1, c2)
    # perm is a float sum of products: (1 + 5u) covers its rounding.
    if abs(res) > _DD_BOUND * (perm * (1.0 + 8.0 * _U)) + _ABS_TINY:
        return 1 if res > 0.0 else -1
    m = buf[0:4]
    s0 = buf[4:12]
    s1 = buf[12:20]
    s2 = buf[20:28]
    t = buf[28:44]
    d = buf[44:68]
    _cofactor(b1, c2, b2, c1, m)
    l0 = _scale_zeroelim(m, 4, a0, s0)
    _cofactor(b2, c0, b0, c2, m)
    l1 = _scale_zeroelim(m, 4, a1, s1)
    _cofactor(b0, c1, b1, c0, m)
    l2 = _scale_zeroelim(m, 4, a2, s2)
    lt = _sum_zeroelim(s0, l0, s1, l1, t)
    ld = _sum_zeroelim(t, lt, s2, l2, d)
    top = d[ld - 1]
    return 1 if top > 0.0 else (-1 if top < 0.0 else 0)


@numba.njit(cache=True)
def _rows_sign_kernel(a, b, c, out):
    """out[i] = exact sign of det[a[i], b[i], c[i]] (2: out of range, for the int stage)."""
    buf = np.empty(80)
    for i in range(a.shape[0]):
        a0, a1, a2 = a[i, 0], a[i, 1], a[i, 2]
        b0, b1, b2 = b[i, 0], b[i, 1], b[i, 2]
        c0, c1, c2 = c[i, 0], c[i, 1], c[i, 2]
        perm = (
            abs(a0) * (abs(b1 * c2) + abs(b2 * c1))
            + abs(a1) * (abs(b2 * c0) + abs(b0 * c2))
            + abs(a2) * (abs(b0 * c1) + abs(b1 * c0))
        )
        out[i] = _expansion_det3_sign(a0, a1, a2, b0, b1, b2, c0, c1, c2, perm, buf)


@numba.njit(cache=True, inline="always")
def _table_det_sign(table, whole, p, q, r, buf):
    """(sign of det[table[p], table[q], table[r]], 1 if decided past the float filter).

    The sign is 2 where a component is out of the expansion's range (int stage)."""
    a0, a1, a2 = table[p, 0], table[p, 1], table[p, 2]
    b0, b1, b2 = table[q, 0], table[q, 1], table[q, 2]
    c0, c1, c2 = table[r, 0], table[r, 1], table[r, 2]
    m0 = b1 * c2 - b2 * c1
    m1 = b2 * c0 - b0 * c2
    m2 = b0 * c1 - b1 * c0
    det = a0 * m0 + a1 * m1 + a2 * m2
    perm = (
        abs(a0) * (abs(b1 * c2) + abs(b2 * c1))
        + abs(a1) * (abs(b2 * c0) + abs(b0 * c2))
        + abs(a2) * (abs(b0 * c1) + abs(b1 * c0))
    )
    tiny = _ABS_TINY * (1.0 + abs(a0) + abs(a1) + abs(a2))  # underflow (module docstring)
    certain = abs(det) > ORIENT3D_BOUND * perm + tiny
    if not certain and perm < _INT_EXACT and whole[p] and whole[q] and whole[r]:
        certain = True  # small integers: the float evaluation is exact, zero included
    if certain and np.isfinite(det):
        return (1 if det > 0.0 else (-1 if det < 0.0 else 0)), 0
    return _expansion_det3_sign(a0, a1, a2, b0, b1, b2, c0, c1, c2, perm, buf), 1


@numba.njit(cache=True)
def _indexed_sign_kernel(table, whole, ia, ib, ic, out):
    """Signs of det[table[ia], table[ib], table[ic]]: float filter, then the expansion.

    Returns the number of entries the float filter left to the expansion stage; out holds
    2 where an entry is out of the expansion's range (for the Python-integer stage)."""
    buf = np.empty(80)
    nexact = 0
    for i in range(ia.shape[0]):
        s, x = _table_det_sign(table, whole, ia[i], ib[i], ic[i], buf)
        out[i] = s
        nexact += x
    return nexact


@numba.njit(cache=True, inline="always")
def _key_cmp(table, whole, m, fixed, side, flip, u, v, buf, state):
    """Sign of key(u) - key(v): ``flip * sign(det[fixed, u, v]) * side[u] * side[v]``."""
    s, x = _table_det_sign(table, whole, fixed, u % m, v % m, buf)
    state[0] += x
    if s == 2:
        state[1] = 1  # out of the expansion's range: the caller redoes this group
        return 0
    return flip * s * side[u] * side[v]


@numba.njit(cache=True)
def _merge_sort(a, b, n, table, whole, m, f, side, flip, buf, state):
    """Stable merge sort of a[:n] by the exact key (b: scratch); True if it ends in b."""
    src, dst = a, b
    in_b = False
    w = 1
    while w < n:
        for s in range(0, n, 2 * w):
            i, mid = s, min(s + w, n)
            j, end = mid, min(s + 2 * w, n)
            k = s
            while i < mid and j < end:
                if _key_cmp(table, whole, m, f, side, flip, src[i], src[j], buf, state) <= 0:
                    dst[k] = src[i]
                    i += 1
                else:
                    dst[k] = src[j]
                    j += 1
                k += 1
            while i < mid:
                dst[k] = src[i]
                i += 1
                k += 1
            while j < end:
                dst[k] = src[j]
                j += 1
                k += 1
        src, dst = dst, src
        in_b = not in_b
        w *= 2
    return in_b


@numba.njit(cache=True)
def _sort_groups_kernel(table, whole, m, order, starts, ends, fixed, side, flip, tie, tmp):
    """Sort each range order[starts[g]:ends[g]] by the exact key order; mark the ties.

    Structural ties first: the points whose force part (first two components) is
    exactly parallel to that of the fixed vector f (or zero), with f's nonzero, form one
    class of equal keys without any comparison (f, u, v then have force columns of rank
    1, so det[f u v] = 0). The other points are merge sorted, and that class is placed
    by a binary search with one representative.
    Returns (comparisons past the float filter, 1 if an entry was out of range: then
    the caller redoes every group with Python integers, and order is left part sorted)."""
    buf = np.empty(80)
    state = np.zeros(2, dtype=np.int64)
    for g in range(starts.shape[0]):
        lo, hi, f = starts[g], ends[g], fixed[g]
        n = hi - lo
        run = order[lo:hi]
        scratch = tmp[lo:hi]
        f0, f1 = table[f, 0], table[f, 1]
        # _zero_minors is exact only inside the expansions' range (like the expansion
        # stage): a group with a force component outside it goes to the integer stage
        fine = _in_range(f0) and _in_range(f1)
        for t in range(n):
            u = run[t] % m
            fine = fine and _in_range(table[u, 0]) and _in_range(table[u, 1])
        if not fine:
            state[1] = 1
            return state[0], state[1]
        npar = 0
        if f0 != 0.0 or f1 != 0.0:
            for t in range(n):  # stable partition: parallel ones to scratch's tail
                u = run[t] % m
                if _zero_minors(f0, f1, table[u, 0], table[u, 1]):
                    npar += 1
        if npar < 2:
            npar = 0
        nq = n - npar
        at = 0
        if npar:
            iq, ip = 0, nq
            for t in range(n):
                u = run[t] % m
                if _zero_minors(f0, f1, table[u, 0], table[u, 1]):
                    scratch[ip] = run[t]
                    ip += 1
                else:
                    scratch[iq] = run[t]
                    iq += 1
            for t in range(n):
                run[t] = scratch[t]
        if _merge_sort(run, scratch, nq, table, whole, m, f, side, flip, buf, state):
            for t in range(nq):
                run[t] = scratch[t]
        if npar:
            rep = run[nq]
            top = nq  # at: the first position whose key is >= the class's key
            while at < top:
                mid = (at + top) // 2
                if _key_cmp(table, whole, m, f, side, flip, run[mid], rep, buf, state) < 0:
                    at = mid + 1
                else:
                    top = mid
            for t in range(npar):
                scratch[t] = run[nq + t]
            for t in range(nq - 1, at - 1, -1):
                run[t + npar] = run[t]
            for t in range(npar):
                run[at + t] = scratch[t]
        tie[lo] = False
        for t in range(1, n):
            if npar and at < t < at + npar:
                tie[lo + t] = True
                continue
            c = _key_cmp(table, whole, m, f, side, flip, run[t - 1], run[t], buf, state)
            tie[lo + t] = c == 0
    return state[0], state[1]


def to_exact_ints(v: np.ndarray) -> np.ndarray:
    """Scale each vector (last axis) of a float64 array by a power of two to Python ints.

    v: (..., d) float64, finite. Returns an object array of the same shape holding Python
    ints, with ``ints[..., :] = v[..., :] * 2**s`` for one integer s per vector, so every
    determinant of such vectors keeps its exact sign.
    """
    v = np.asarray(v, dtype=np.float64)
    if not np.isfinite(v).all():
        raise ValueError("to_exact_ints: non-finite value")
    mant, ex = np.frexp(v)
    mi = (mant * 2.0**53).astype(np.int64)  # exact: |mant| < 1 has 53 significant bits
    e = ex.astype(np.int64) - 53
    big = np.iinfo(np.int64).max
    emin = np.where(mi != 0, e, big).min(axis=-1, keepdims=True)
    emin = np.where(emin == big, 0, emin)
    shift = np.where(mi != 0, e - emin, 0)
    return mi.astype(object) << shift.astype(object)


def _sign_obj(x: np.ndarray) -> np.ndarray:
    return (x > 0).astype(np.int8) - (x < 0).astype(np.int8)


def exact_orient3d(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Exact sign of ``det[a, b, c]`` for (m, 3) float64 rows: int8 array of -1, 0, +1.

    The compiled expansion stage decides every row whose components lie in its range; the
    others (if any) go to Python integers.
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


def _int_det3_sign(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Sign of ``det[a, b, c]`` for (m, 3) object arrays of Python ints (exact)."""
    det = (
        a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1])
        + a[:, 1] * (b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2])
        + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    )
    return _sign_obj(det)


def orient3d(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, *, return_uncertain: bool = False
) -> np.ndarray | tuple[np.ndarray, int]:
    """Exact sign of ``det[a, b, c]`` (orient3d of three wrenches).

    a, b, c: (..., 3) float64 arrays, broadcast against each other.
    Returns an int8 array of -1, 0, +1 of the broadcast shape without the last axis; with
    ``return_uncertain=True`` also the number of entries decided by the exact stage.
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
    """
    return orient3d_indexed_counted(table, ia, ib, ic)[0]


def orient3d_indexed_counted(
    table: np.ndarray, ia: np.ndarray, ib: np.ndarray, ic: np.ndarray
) -> tuple[np.ndarray, int]:
    """:func:`orient3d_indexed` and the number of entries decided past the float filter."""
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


def sort_by_exact_key(
    table: np.ndarray,
    order: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    fixed: np.ndarray,
    side: np.ndarray,
    flip: int,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Sort ranges of points exactly by a projective key, and mark the exact ties.

    The key of a point u (a row of ``table``, given as ``u % len(table)``) against a fixed
    vector f compares as ``sign(key(u) - key(v)) = flip * [f u v] * side[u] * side[v]``:
    the FINDFG keys X (f = a2, flip = -1) and Y (f = a1, flip = +1) of docs/algorithm.md
    section 3, with side the exact signs of ``[a1 a2 u]`` (nonzero).
    order: int64 point ids; each range ``order[starts[g]:ends[g]]`` is sorted (stably) by
    the exact key with fixed vector ``table[fixed[g]]``. Returns (sorted order, tie,
    exact_checks): tie[p] is True where the key of order[p] equals that of order[p - 1]
    (within one range), exact_checks the comparisons decided past the float filter.
    O(g log g) comparisons per range of g points (a merge sort in compiled code).
    """
    table = np.ascontiguousarray(table, dtype=np.float64).reshape(-1, 3)
    order = np.array(order, dtype=np.int64)
    starts, ends, fixed = (np.ascontiguousarray(x, dtype=np.int64) for x in (starts, ends, fixed))
    side = np.ascontiguousarray(side, dtype=np.int8)
    tie = np.zeros(len(order), dtype=bool)
    if len(starts) == 0:
        return order, tie, 0
    whole = np.all(table == np.round(table), axis=1)
    m = len(table)
    keep = order.copy()
    checks, out_of_range = _sort_groups_kernel(
        table, whole, m, order, starts, ends, fixed, side, int(flip), tie, np.empty_like(order)
    )
    if out_of_range:  # components beyond the expansions' range: Python integers, slowly
        import functools

        order = keep
        for lo, hi, f in zip(starts.tolist(), ends.tolist(), fixed.tolist(), strict=True):

            def cmp(u: int, v: int, f: int = f) -> int:
                s = int(orient3d_indexed(table, np.array([f]), [u % m], [v % m])[0])
                return flip * s * int(side[u]) * int(side[v])

            part = sorted(order[lo:hi].tolist(), key=functools.cmp_to_key(cmp))
            order[lo:hi] = part
            tie[lo] = False
            for t in range(lo + 1, hi):
                tie[t] = cmp(part[t - lo - 1], part[t - lo]) == 0
            checks += 2 * (hi - lo)
    return order, tie, int(checks)


def exact_orient2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact sign of ``a0 b1 - a1 b0`` for (m, 2) float64 rows."""
    a, b = (to_exact_ints(np.asarray(x, dtype=np.float64).reshape(-1, 2)) for x in (a, b))
    return _sign_obj(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def orient2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact sign of the 2-D cross product ``a0 b1 - a1 b0``; a, b: (..., 2) float64."""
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
