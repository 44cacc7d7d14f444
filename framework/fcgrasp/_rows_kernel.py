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
    prev0 = prev1 = prev2 = -1
    for r in range(t.shape[0]):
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
    return bool(_check(t, np.iinfo(np.int64).max if n is None else int(n)))
