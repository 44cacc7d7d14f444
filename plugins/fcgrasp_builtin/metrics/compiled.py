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

import numpy as np
from fcgrasp.api import kernel as jit_kernel

__all__ = ["kernel", "l1_epsilon_triples", "l1_epsilon_subset"]

# Same order as wrench_space._TRIANGLES: a < b < c over the six slots 2 contact + edge.
_TRIANGLES = np.array(list(combinations(range(6), 3)), dtype=np.int64)
# The three slots outside each triangle, in increasing order.
_OTHERS = np.array([[d for d in range(6) if d not in t] for t in _TRIANGLES], dtype=np.int64)
# Grasps per block of the vectorised kernel: six (3, BLOCK) columns stay in the L1 cache.
BLOCK = 128


def kernel() -> Any:
    """The compiled ``l1_epsilon_triples(w (n, 2, 3), triples (K, 3), out (K,))``."""
    return l1_epsilon_triples


@jit_kernel(nogil=True, error_model="numpy", inline="always")
def _gather(w, triples, start, m, cols):  # pragma: no cover - compiled
    """The six edge wrenches of grasps ``start .. start + m`` into the columns ``cols``
    (6, 3, BLOCK): slot 2 c + e, coordinate j, grasp i."""
    for c in range(3):
        for i in range(m):
            k = triples[start + i, c]
            for e in range(2):
                for j in range(3):
                    cols[2 * c + e, j, i] = w[k, e, j]


@jit_kernel(nogil=True, error_model="numpy", inline="always")
def _triangle_value(cols, q, i):  # pragma: no cover - compiled
    """The candidate value of triangle ``q`` of the 20 for grasp ``i`` of the block: the
    larger of the two one-sided extents of the other three wrenches along the triangle's
    normal, over its length (NaN for a collinear triangle), with numpy's NaN propagation.
    Selects only, no branch, so a loop over ``i`` runs in SIMD lanes."""
    pa = cols[_TRIANGLES[q, 0]]
    pb = cols[_TRIANGLES[q, 1]]
    pc = cols[_TRIANGLES[q, 2]]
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
    for t in range(3):
        d = cols[_OTHERS[q, t]]
        h = n0 * d[0, i] + n1 * d[1, i] + n2 * d[2, i]
        hi = h if (h > hi or h != h) else hi  # np.maximum / np.minimum: NaN propagates
        lo = h if (h < lo or h != h) else lo
    lo = -lo
    hi = lo if (lo < hi or lo != lo) else hi
    return hi / np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)


@jit_kernel(nogil=True, error_model="numpy")  # x / 0: inf or NaN
def l1_epsilon_triples(w, triples, out):  # pragma: no cover - compiled
    """Blocks of :data:`BLOCK` grasps, each wrench coordinate a contiguous column of the
    block, the 20 triangles' values taken over the block's grasps in SIMD lanes."""
    count = triples.shape[0]
    cols = np.empty((6, 3, BLOCK))
    best = np.empty(BLOCK)
    for start in range(0, count, BLOCK):
        m = min(BLOCK, count - start)
        _gather(w, triples, start, m, cols)
        best[:m] = np.inf
        for q in range(20):
            for i in range(m):
                v = _triangle_value(cols, q, i)
                best[i] = v if v < best[i] else best[i]  # np.fmin: NaN candidates skipped
        out[start : start + m] = best[:m]
    return out


@jit_kernel(nogil=True, error_model="numpy")
def l1_epsilon_subset(w, triples, qs, out, arg):  # pragma: no cover - compiled
    """min over the triangles ``qs`` (indices into the 20) only: per grasp, the same
    candidate values as :func:`l1_epsilon_triples`, so the result is >= its value (an
    upper bound of epsilon, exactly, whatever the subset); arg: the minimising triangle."""
    count = triples.shape[0]
    cols = np.empty((6, 3, BLOCK))
    best = np.empty(BLOCK)
    where = np.empty(BLOCK, np.int64)
    for start in range(0, count, BLOCK):
        m = min(BLOCK, count - start)
        _gather(w, triples, start, m, cols)
        best[:m] = np.inf
        where[:m] = -1
        for r in range(qs.shape[0]):
            q = qs[r]
            for i in range(m):
                v = _triangle_value(cols, q, i)
                lower = v < best[i]
                best[i] = v if lower else best[i]
                where[i] = q if lower else where[i]
        out[start : start + m] = best[:m]
        arg[start : start + m] = where[:m]
    return out
