"""Compiled (numba) grasp kernels: the same floating-point operations as the numpy kernels.

:func:`l1_epsilon_triples` computes, grasp by grasp, exactly the arithmetic of
:func:`~fcgrasp_builtin.metrics.wrench_space.l1_epsilon` (the same products, sums and
their order, no fused multiply-add, no reassociation: numba without ``fastmath``, and
numpy's division semantics), so its
values are bit-for-bit those of the numpy kernel; tests compare the two on real grasps.
It reads the six wrenches of a grasp straight from the (n, 2, 3) table, so no (6, 3, C)
column copy is built, and keeps every intermediate in registers.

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
    slot = np.empty((6, 3))
    for g in range(triples.shape[0]):
        _gather(w, triples, g, slot)
        best = np.inf
        for q in range(20):
            v = _triangle_value(slot, q)
            if v < best:  # np.fmin: a NaN candidate (collinear triangle) is skipped
                best = v
        out[g] = best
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
