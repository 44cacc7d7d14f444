"""Exact order of FINDFG's keys: proven quotient enclosures, their integer keys, and the
compiled exact sort by a projective key (docs/algorithm.md section 3).

The float keys of FINDFG are quotients of determinants; :func:`quotient_interval` encloses
each exactly, :func:`enclosure_keys` orders the enclosures by integers, and
:func:`sort_by_exact_key` sorts the points whose order the enclosures leave open by the
exact sign of a determinant (:mod:`fcgrasp.predicates._expansion`).
"""

from __future__ import annotations

import numpy as np

from ..jit import kernel
from ._expansion import _ABS_TINY, _in_range, _table_det_sign, _zero_minors
from ._orient import orient3d_indexed

__all__ = ["quotient_interval", "enclosure_keys", "sort_by_exact_key"]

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

    1/3 with exact inputs; a denominator 0.1 +- 0.1 could be zero: no bound.

    >>> import numpy as np
    >>> num, num_err = np.array([1.0, 1.0]), np.array([0.0, 0.1])
    >>> lo, hi = quotient_interval(num, num_err, np.array([3.0, 0.1]), np.array([0.0, 0.1]))
    >>> bool(lo[0] <= 1 / 3 <= hi[0]), float(lo[1]), float(hi[1])
    (True, -inf, inf)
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

    >>> import numpy as np
    >>> lo_key, hi_key = enclosure_keys(np.array([1.0, 2.0, 2.5]), np.array([1.5, 2.0, 3.0]))
    >>> bool(hi_key[0] < lo_key[1]), bool(hi_key[1] < lo_key[2])
    (True, True)
    >>> (lo_key % 2).tolist(), (hi_key % 2).tolist()
    ([0, 0, 0], [1, 1, 1])
    """
    return _monotone_bits(lo) & np.int64(-2), _monotone_bits(hi) | np.int64(1)


@kernel(inline="always")
def _key_cmp(table, whole, m, fixed, side, flip, u, v, buf, state):
    """Sign of key(u) - key(v): ``flip * sign(det[fixed, u, v]) * side[u] * side[v]``."""
    s, x = _table_det_sign(table, whole, fixed, u % m, v % m, buf)
    state[0] += x
    if s == 2:
        state[1] = 1  # out of the expansion's range: the caller redoes this group
        return 0
    return flip * s * side[u] * side[v]


@kernel()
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


@kernel()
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

    Four points sorted by the key with fixed vector e_z (``[e_z u v]`` is the 2-D cross
    product of u and v), sides +1: by angle, the two points on the x axis tie.

    >>> import numpy as np
    >>> table = np.array([[0.0, 0, 1], [1, 1, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]])
    >>> order, tie, checks = sort_by_exact_key(
    ...     table, [1, 2, 3, 4], [0], [4], [0], np.ones(5, np.int8), 1
    ... )
    >>> order.tolist(), tie.tolist()
    ([3, 1, 2, 4], [False, False, False, True])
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
