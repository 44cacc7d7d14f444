"""Contact triples i < j < k of range(n): generating, keying and deduplicating them.

Every module that handles index triples uses these (the ``bruteforce`` enumerator, the
benchmarks, :class:`fcgrasp.Grasps`); ``findfg`` ranks triples with its own dense
``TripleIndex`` (lexicographic rank in [0, C(n, 3))), consistent with the order here.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = ["all_triples", "triples_in_chunks", "triple_keys", "unique_rows"]


def triples_in_chunks(n: int, chunk: int = 1 << 18) -> Iterator[np.ndarray]:
    """All triples i < j < k of range(n) in lexicographic order, as (m, 3) int64 chunks.

    Whole blocks of one first index are batched until a chunk holds about ``chunk`` rows,
    so memory stays bounded by the chunk (or one block, C(n-1, 2) rows, if larger).
    """
    rows: list[np.ndarray] = []
    size = 0
    for i in range(n - 2):
        m = n - i - 1
        j, k = np.triu_indices(m, k=1)
        block = np.empty((len(j), 3), dtype=np.int64)
        block[:, 0] = i
        block[:, 1] = j + i + 1
        block[:, 2] = k + i + 1
        rows.append(block)
        size += len(block)
        if size >= chunk:
            yield np.concatenate(rows)
            rows, size = [], 0
    if rows:
        yield np.concatenate(rows)


def all_triples(n: int) -> np.ndarray:
    """All C(n, 3) triples i < j < k in lexicographic order, (C(n, 3), 3) int64."""
    chunks = list(triples_in_chunks(n, chunk=1 << 62))
    return chunks[0] if chunks else np.zeros((0, 3), dtype=np.int64)


def triple_keys(triples: np.ndarray, n: int) -> np.ndarray:
    """(K,) int64 keys ``(i n + j) n + k`` of rows of ``range(n)``: equal iff rows are equal.

    Keys of sorted rows sort like the rows, so set operations on triples are ``np.isin``
    and ``np.unique`` on keys.
    """
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    return (t[:, 0] * n + t[:, 1]) * n + t[:, 2]


def unique_rows(rows: np.ndarray) -> np.ndarray:
    """Unique rows of a (K, c) int64 array in lexicographic order."""
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    if len(rows) == 0:
        return rows.reshape(0, rows.shape[1] if rows.ndim == 2 else 3)
    return np.unique(rows, axis=0)
