"""Exact arithmetic of the sign predicates: error-free float transformations, Shewchuk's
expansions, the double-double stage, and the Python-integer stage beyond their range.

The compiled kernels here (:func:`fcgrasp.jit.kernel`) decide the sign of ``det[a, b, c]``
from float64 components without Python integers: the determinant is a sum of six triple
products, each formed exactly as a floating-point expansion (Dekker's product with
Veltkamp's splitting, Knuth's TwoSum), and summed exactly (Shewchuk, "Adaptive precision
floating-point arithmetic and fast robust geometric predicates", 1997: two_two_diff,
scale_expansion_zeroelim, fast_expansion_sum_zeroelim). The sum is a nonoverlapping
expansion whose largest component (the last one) has the sign of the exact determinant.
A double-double evaluation with a proven bound (:func:`_dd_det3`) decides most entries
before the expansion is formed. The expansions are exact only without overflow and
underflow: an entry with a nonzero component outside [2**-200, 2**200] is left to the
Python-integer stage (:func:`to_exact_ints`; its products and their rounding errors then
stay within [2**-760, 2**620], far from both limits).
"""

from __future__ import annotations

import numpy as np

from ..jit import kernel

__all__ = ["ORIENT3D_BOUND", "to_exact_ints"]

_U = 2.0**-53
ORIENT3D_BOUND = 8.0 * _U  # relative to the permanent
_ORIENT2D_BOUND = 4.0 * _U
_ABS_TINY = 2.0**-1000
_INT_EXACT = 2.0**52  # margin over 2**53 for the rounding of the float permanent
_SPLITTER = 134217729.0  # 2**27 + 1
_RANGE_LO, _RANGE_HI = 2.0**-200, 2.0**200


@kernel(inline="always")
def _two_sum(a, b):
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@kernel(inline="always")
def _fast_two_sum(a, b):  # |a| >= |b| or a == 0
    x = a + b
    return x, b - (x - a)


@kernel(inline="always")
def _split(a):
    c = _SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


@kernel(inline="always")
def _two_prod(a, b):
    x = a * b
    ahi, alo = _split(a)
    bhi, blo = _split(b)
    err = x - ahi * bhi
    err = err - alo * bhi
    err = err - ahi * blo
    return x, alo * blo - err


@kernel(inline="always")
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


@kernel()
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


@kernel()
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


@kernel(inline="always")
def _in_range(x):
    ax = abs(x)
    return ax == 0.0 or (ax >= _RANGE_LO and ax <= _RANGE_HI)


_DD_BOUND = 128.0 * _U * _U  # stage B, relative to the permanent (proof in _dd_det3)


@kernel(inline="always")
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


@kernel(inline="always")
def _zero_minors(p0, p1, q0, q1):
    """Whether ``p0 q1 - p1 q0 == 0`` exactly: the two exact products (rounded value and
    Dekker's error term, a unique representation) are equal."""
    x, xe = _two_prod(p0, q1)
    y, ye = _two_prod(p1, q0)
    return x == y and xe == ye


@kernel()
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


@kernel()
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


@kernel(inline="always")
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
    tiny = _ABS_TINY * (1.0 + abs(a0) + abs(a1) + abs(a2))  # underflow (predicates doc)
    certain = abs(det) > ORIENT3D_BOUND * perm + tiny
    if not certain and perm < _INT_EXACT and whole[p] and whole[q] and whole[r]:
        certain = True  # small integers: the float evaluation is exact, zero included
    if certain and np.isfinite(det):
        return (1 if det > 0.0 else (-1 if det < 0.0 else 0)), 0
    return _expansion_det3_sign(a0, a1, a2, b0, b1, b2, c0, c1, c2, perm, buf), 1


@kernel()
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


def to_exact_ints(v: np.ndarray) -> np.ndarray:
    """Scale each vector (last axis) of a float64 array by a power of two to Python ints.

    v: (..., d) float64, finite. Returns an object array of the same shape holding Python
    ints, with ``ints[..., :] = v[..., :] * 2**s`` for one integer s per vector, so every
    determinant of such vectors keeps its exact sign.

    >>> import numpy as np
    >>> to_exact_ints(np.array([[0.5, 1.25, -3.0]])).tolist()
    [[4503599627370496, 11258999068426240, -27021597764222976]]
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


def _int_det3_sign(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Sign of ``det[a, b, c]`` for (m, 3) object arrays of Python ints (exact)."""
    det = (
        a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1])
        + a[:, 1] * (b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2])
        + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    )
    return _sign_obj(det)
