"""Compiled (numba) grasp kernels: the same floating-point operations as the numpy kernels.

:func:`l1_epsilon_triples` computes, grasp by grasp, exactly the arithmetic of
:func:`~fcgrasp_builtin.metrics.wrench_space.l1_epsilon` (the same products, sums and
their order, no fused multiply-add, no reassociation: numba without ``fastmath``, and
numpy's division semantics), so its values are bit-for-bit those of the numpy kernel;
tests compare the two on real grasps. It gathers the wrenches of a block of grasps at a
time from the (n, 2, 3) table into small columns (no (6, 3, C) copy of the whole set), so
the loop over the block's grasps runs in SIMD lanes.

Compiled code is cached next to this module (numba ``cache=True``), so only the first
run after an install pays the compilation.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numba
import numpy as np

__all__ = ["kernel", "l1_epsilon_triples", "l1_epsilon_subset"]

# Same order as wrench_space._TRIANGLES: a < b < c over the six slots 2 contact + edge.
_TRIANGLES = np.array(list(combinations(range(6), 3)), dtype=np.int64)
# The three slots outside each triangle, in increasing order (the order _triangle_value
# visits them in).
_OTHERS = np.array([[d for d in range(6) if d not in t] for t in _TRIANGLES], dtype=np.int64)
# Grasps per block of the vectorised kernel: six (3, BLOCK) columns stay in the L1 cache.
BLOCK = 128


def kernel() -> Any:
    """The compiled ``l1_epsilon_triples(w (n, 2, 3), triples (K, 3), out (K,))``."""
    return l1_epsilon_triples


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _gather(w, triples, g, slot):  # pragma: no cover - compiled
    """The six edge wrenches of grasp ``g`` into ``slot`` (6, 3): slot 2 c + e."""
    for c in range(3):
        k = triples[g, c]
        for e in range(2):
            for j in range(3):
                slot[2 * c + e, j] = w[k, e, j]


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _triangle_value(slot, q):  # pragma: no cover - compiled
    """The candidate value of triangle ``q`` of the 20: the larger of the two one-sided
    extents of the other three wrenches along the triangle's normal, over its length
    (NaN for a collinear triangle), with numpy's NaN propagation."""
    a, b, c = _TRIANGLES[q, 0], _TRIANGLES[q, 1], _TRIANGLES[q, 2]
    u0 = slot[b, 0] - slot[a, 0]
    u1 = slot[b, 1] - slot[a, 1]
    u2 = slot[b, 2] - slot[a, 2]
    v0 = slot[c, 0] - slot[a, 0]
    v1 = slot[c, 1] - slot[a, 1]
    v2 = slot[c, 2] - slot[a, 2]
    n0 = u1 * v2 - u2 * v1
    n1 = u2 * v0 - u0 * v2
    n2 = u0 * v1 - u1 * v0
    hi = n0 * slot[a, 0] + n1 * slot[a, 1] + n2 * slot[a, 2]
    lo = hi
    for d in range(6):
        if d != a and d != b and d != c:
            h = n0 * slot[d, 0] + n1 * slot[d, 1] + n2 * slot[d, 2]
            # np.maximum / np.minimum: NaN propagates
            if h > hi or h != h:
                hi = h
            if h < lo or h != h:
                lo = h
    lo = -lo
    if lo < hi or lo != lo:
        hi = lo
    return hi / np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)


@numba.njit(cache=True, nogil=True, error_model="numpy")  # x / 0: inf or NaN
def l1_epsilon_triples(w, triples, out):  # pragma: no cover - compiled
    """Blocks of :data:`BLOCK` grasps, each wrench coordinate a contiguous column of the
    block: the inner loop over a block's grasps has no branch (selects only), so the
    compiler turns it into SIMD lanes. Each grasp still gets exactly the operations of
    :func:`_triangle_value`, in the same order, so the values are the same bits."""
    count = triples.shape[0]
    cols = np.empty((6, 3, BLOCK))
    best = np.empty(BLOCK)
    for start in range(0, count, BLOCK):
        m = min(BLOCK, count - start)
        for c in range(3):
            for i in range(m):
                k = triples[start + i, c]
                for e in range(2):
                    for j in range(3):
                        cols[2 * c + e, j, i] = w[k, e, j]
        best[:m] = np.inf
        for q in range(20):
            pa = cols[_TRIANGLES[q, 0]]
            pb = cols[_TRIANGLES[q, 1]]
            pc = cols[_TRIANGLES[q, 2]]
            d0 = cols[_OTHERS[q, 0]]
            d1 = cols[_OTHERS[q, 1]]
            d2 = cols[_OTHERS[q, 2]]
            for i in range(m):
                u0 = pb[0, i] - pa[0, i]
                u1 = pb[1, i] - pa[1, i]
                u2 = pb[2, i] - pa[2, i]
                v0 = pc[0, i] - pa[0, i]
                v1 = pc[1, i] - pa[1, i]
                v2 = pc[2, i] - pa[2, i]
                n0 = u1 * v2 - u2 * v1
                n1 = u2 * v0 - u0 * v2
                n2 = u0 * v1 - u1 * v0
                hi = n0 * pa[0, i] + n1 * pa[1, i] + n2 * pa[2, i]
                lo = hi
                h = n0 * d0[0, i] + n1 * d0[1, i] + n2 * d0[2, i]
                hi = h if (h > hi or h != h) else hi  # np.maximum: NaN propagates
                lo = h if (h < lo or h != h) else lo
                h = n0 * d1[0, i] + n1 * d1[1, i] + n2 * d1[2, i]
                hi = h if (h > hi or h != h) else hi
                lo = h if (h < lo or h != h) else lo
                h = n0 * d2[0, i] + n1 * d2[1, i] + n2 * d2[2, i]
                hi = h if (h > hi or h != h) else hi
                lo = h if (h < lo or h != h) else lo
                lo = -lo
                hi = lo if (lo < hi or lo != lo) else hi
                v = hi / np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
                best[i] = v if v < best[i] else best[i]  # np.fmin: NaN candidates skipped
        out[start : start + m] = best[:m]
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def l1_epsilon_subset(w, triples, qs, out, arg):  # pragma: no cover - compiled
    """min over the triangles ``qs`` (indices into the 20) only: per grasp, the same
    candidate values as :func:`l1_epsilon_triples`, so the result is >= its value (an
    upper bound of epsilon, exactly, whatever the subset); arg: the minimising triangle."""
    slot = np.empty((6, 3))
    for g in range(triples.shape[0]):
        _gather(w, triples, g, slot)
        best = np.inf
        where = -1
        for i in range(qs.shape[0]):
            q = qs[i]
            v = _triangle_value(slot, q)
            if v < best:
                best = v
                where = q
        out[g] = best
        arg[g] = where
    return out
