"""Compiled check of grasp rows for :class:`fcgrasp.types.Grasps`: one pass, no temporaries.

The numpy checks of :mod:`fcgrasp.types` build several (K,) and (K, 3) boolean arrays;
at K = 1.6e8 rows (n = 2000 at moderate friction) they cost seconds and close to a
gigabyte. This kernel only answers "are all rows fine?"; when one is not, the numpy
checks run again and raise their usual messages, so what a caller sees never changes.
Imported only for large arrays (small ones never compile it).
"""

from __future__ import annotations

import numpy as np

from .jit import kernel

__all__ = ["rows_are_sorted_triples"]

# numba signature strings (fcgrasp.jit): read-only and writable arrays of each index dtype
_SIGNATURES = [
    f"boolean(Array({t}, 2, 'C', readonly={ro}), int64)"
    for ro in (True, False)
    for t in ("int16", "int32", "int64")
]


@kernel(_SIGNATURES, nogil=True)
def _check(t, n):  # pragma: no cover - compiled
    """The rows' test, branch-free while indices fit 21 bits: each row's packed key
    (a << 42 | b << 21 | c) must exceed the previous one's (lexicographic order is the
    packed keys' order) and 0 <= a < b < c < n; the verdicts of a block of rows are
    ANDed, so no row costs an unpredictable branch. Wider indices: the row-by-row test."""
    rows = t.shape[0]
    if n <= (1 << 21):
        prev = np.int64(-1)
        r = 0
        while r < rows:
            stop = min(rows, r + 4096)
            ok = True
            for q in range(r, stop):
                a, b, c = np.int64(t[q, 0]), np.int64(t[q, 1]), np.int64(t[q, 2])
                key = (a << 42) | (b << 21) | c
                ok &= (a >= 0) & (a < b) & (b < c) & (c < n) & (key > prev)
                prev = key
            if not ok:
                return False
            r = stop
        return True
    prev0 = prev1 = prev2 = -1
    for r in range(rows):
        a, b, c = np.int64(t[r, 0]), np.int64(t[r, 1]), np.int64(t[r, 2])
        if not (0 <= a < b < c < n):
            return False
        if a < prev0 or (a == prev0 and (b < prev1 or (b == prev1 and c <= prev2))):
            return False
        prev0, prev1, prev2 = a, b, c
    return True


def rows_are_sorted_triples(t: np.ndarray, n: int | None) -> bool:
    """True when every row of the C-contiguous (K, 3) int16/int32/int64 array ``t`` is
    i < j < k within ``0..n-1`` (any non-negative index when n is None) and the rows are
    unique and lexicographically increasing."""
    if n is None:  # int16 indices are below 2**15 anyway: the packed test applies
        n = 1 << 15 if t.dtype == np.int16 else np.iinfo(np.int64).max
    return bool(_check(t, int(n)))
