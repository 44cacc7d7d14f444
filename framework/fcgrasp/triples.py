"""Contact triples i < j < k of range(n): generating, keying and deduplicating them.

Every module that handles index triples uses these: :class:`TripleIndex` ranks triples
densely in [0, C(n, 3)) in lexicographic order (``findfg`` deduplicates over these ranks),
:func:`triples_in_chunks` and :func:`all_triples` generate them in the same order (the
``bruteforce`` enumerator, the benchmarks), :func:`sample_triples` draws distinct ones
(the benchmarks' timing samples), :func:`triple_keys` keys rows of any order for
set operations, and :func:`unique_rows` / :func:`sorted_unique` deduplicate
(:class:`fcgrasp.Grasps`).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = [
    "TripleIndex",
    "all_triples",
    "sample_triples",
    "sorted_unique",
    "triple_keys",
    "triples_in_chunks",
    "unique_rows",
]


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


def sample_triples(n: int, count: int, seed: int) -> np.ndarray:
    """``count`` distinct triples i < j < k of range(n), drawn uniformly (seeded), sorted.

    All C(n, 3) triples when ``count`` reaches that. Returns (count, 3) int64.
    """
    total = n * (n - 1) * (n - 2) // 6
    if count >= total:
        return all_triples(n)
    rng = np.random.default_rng(seed)
    found = np.zeros((0, 3), dtype=np.int64)
    while len(found) < count:
        t = np.sort(rng.integers(0, n, size=(2 * (count - len(found)) + 16, 3)), axis=1)
        t = t[(t[:, 0] < t[:, 1]) & (t[:, 1] < t[:, 2])]
        found = np.unique(np.concatenate([found, t]), axis=0)
    # a uniform subset of the distinct ones, back in lexicographic order
    pick = np.sort(rng.choice(len(found), size=count, replace=False))
    return np.ascontiguousarray(found[pick])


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


def sorted_unique(a: np.ndarray) -> np.ndarray:
    """np.unique of a 1-D integer array by sort + neighbour test (much faster for ints)."""
    a = np.sort(a)
    if len(a) < 2:
        return a
    keep = np.empty(len(a), dtype=bool)
    keep[0] = True
    np.not_equal(a[1:], a[:-1], out=keep[1:])
    return a[keep]


class TripleIndex:
    """Lexicographic rank of triples i < j < k of range(n) in [0, C(n, 3)).

    rank = f[i] + g[j] - g[i + 1] + (k - j - 1), with f[i] the number of triples whose first
    index is below i and g[j] = sum over j' < j of (n - 1 - j'). Ranks are int32 while
    C(n, 3) < 2**31 (n <= 2345), halving the memory traffic of the hot loop.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        r = np.arange(n + 1, dtype=np.int64)
        rem = np.maximum(n - 1 - r, 0)
        self.g = np.concatenate([[0], np.cumsum(rem)])[: n + 1]
        self.f = np.concatenate([[0], np.cumsum(rem * (rem - 1) // 2)])[: n + 1]
        self.total = n * (n - 1) * (n - 2) // 6
        self.dtype = np.int32 if self.total < 2**31 - 1 else np.int64
        # base[lo * n + mid]: rank of (lo, mid, hi) minus hi.
        lo, mid = np.divmod(np.arange(n * n, dtype=np.int64), n)
        base = self.f[lo] + self.g[mid] - self.g[np.minimum(lo + 1, n)] - mid - 1
        self.base = base.astype(self.dtype)

    def rank(self, i: np.ndarray, j: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Ranks of triples given as three arrays of distinct indices in any order."""
        i, j, k = (np.asarray(x, dtype=self.dtype) for x in (i, j, k))
        lo = np.minimum(np.minimum(i, j), k)
        hi = np.maximum(np.maximum(i, j), k)
        mid = i + j + k - lo - hi
        return self.base[lo * self.n + mid] + hi

    def unrank(self, idx: np.ndarray, dtype: type = np.int64) -> np.ndarray:
        """(K, 3) triples (of ``dtype``) of strictly increasing ranks idx (K,), in O(K + n^2).

        The rows of one first index i, and of one (i, j), are consecutive: their counts come
        from searchsorted over the n + C(n, 2) block boundaries, the rows from repeats.
        """
        n = self.n
        out = np.empty((len(idx), 3), dtype=dtype)
        if len(idx) == 0:
            return out
        i_of, j_of = np.triu_indices(n, k=1)  # every (i, j), lexicographic
        start = self.f[i_of] + self.g[j_of] - self.g[i_of + 1]  # first rank of block (i, j)
        cnt = np.diff(np.searchsorted(idx, np.append(start, self.total)))
        # Chunks of about 2**20 rows keep the temporaries small (and their pages reused).
        cuts = np.searchsorted(np.cumsum(cnt), np.arange(1 << 20, len(idx), 1 << 20))
        lo_b = lo_r = 0
        for hi_b in [*cuts.tolist(), len(cnt)]:
            c = cnt[lo_b:hi_b]
            hi_r = lo_r + int(c.sum())
            part = out[lo_r:hi_r]
            part[:, 0] = np.repeat(i_of[lo_b:hi_b], c)
            part[:, 1] = np.repeat(j_of[lo_b:hi_b], c)
            part[:, 2] = idx[lo_r:hi_r] - np.repeat(start[lo_b:hi_b] - j_of[lo_b:hi_b] - 1, c)
            lo_b, lo_r = hi_b, hi_r
        return out

    def with_pair(self, pairs: np.ndarray) -> np.ndarray:
        """Ranks of every triple {a, b, *} for each row (a, b) of pairs (P, 2)."""
        if len(pairs) == 0:
            return np.zeros(0, dtype=self.dtype)
        third = np.arange(self.n, dtype=np.int64)
        a = np.repeat(pairs[:, 0], self.n)
        b = np.repeat(pairs[:, 1], self.n)
        c = np.tile(third, len(pairs))
        ok = (c != a) & (c != b)
        return self.rank(a[ok], b[ok], c[ok])
