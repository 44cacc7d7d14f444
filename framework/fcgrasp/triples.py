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

from .jit import kernel

__all__ = [
    "TripleIndex",
    "all_triples",
    "mark_rank",
    "mark_ranks",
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

    >>> [c.tolist() for c in triples_in_chunks(4, chunk=2)]
    [[[0, 1, 2], [0, 1, 3], [0, 2, 3]], [[1, 2, 3]]]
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
    """All C(n, 3) triples i < j < k in lexicographic order, (C(n, 3), 3) int64.

    >>> all_triples(4).tolist()
    [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    """
    chunks = list(triples_in_chunks(n, chunk=1 << 62))
    return chunks[0] if chunks else np.zeros((0, 3), dtype=np.int64)


def sample_triples(n: int, count: int, seed: int) -> np.ndarray:
    """``count`` distinct triples i < j < k of range(n), drawn uniformly (seeded), sorted.

    All C(n, 3) triples when ``count`` reaches that. Returns (count, 3) int64.

    >>> t = sample_triples(100, 3, seed=0)
    >>> t.shape, bool((t[:, 0] < t[:, 1]).all() and (t[:, 1] < t[:, 2]).all())
    ((3, 3), True)
    >>> len(sample_triples(4, 10, seed=0))
    4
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

    >>> triple_keys([[0, 1, 2], [1, 2, 3]], 4).tolist()
    [6, 27]
    """
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    return (t[:, 0] * n + t[:, 1]) * n + t[:, 2]


def unique_rows(rows: np.ndarray) -> np.ndarray:
    """Unique rows of a (K, c) int64 array in lexicographic order.

    >>> import numpy as np
    >>> unique_rows(np.array([[1, 2, 3], [0, 1, 2], [1, 2, 3]])).tolist()
    [[0, 1, 2], [1, 2, 3]]
    """
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    if len(rows) == 0:
        return rows.reshape(0, rows.shape[1] if rows.ndim == 2 else 3)
    return np.unique(rows, axis=0)


def sorted_unique(a: np.ndarray) -> np.ndarray:
    """np.unique of a 1-D integer array by sort + neighbour test (much faster for ints).

    >>> import numpy as np
    >>> sorted_unique(np.array([5, 1, 5, 3, 1])).tolist()
    [1, 3, 5]
    """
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
        self._base: np.ndarray | None = None
        # The same split in two short tables: rank(lo, mid, hi) = first[lo] + second[mid] + hi
        # (what compiled loops use: 2n entries stay in cache, n^2 do not).
        r = np.arange(n, dtype=np.int64)
        self.first = self.f[:n] - self.g[np.minimum(r + 1, n)]
        self.second = self.g[:n] - r - 1

    @property
    def base(self) -> np.ndarray:
        """(n * n,) base[lo * n + mid]: rank of (lo, mid, hi) minus hi, built on first use
        (n^2 entries: FINDFG's compiled loops use :attr:`first` and :attr:`second`)."""
        if self._base is None:
            n = self.n
            lo, mid = np.divmod(np.arange(n * n, dtype=np.int64), n)
            base = self.f[lo] + self.g[mid] - self.g[np.minimum(lo + 1, n)] - mid - 1
            self._base = base.astype(self.dtype)
        return self._base

    def rank(self, i: np.ndarray, j: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Ranks of triples given as three arrays of distinct indices in any order."""
        i, j, k = (np.asarray(x, dtype=self.dtype) for x in (i, j, k))
        lo = np.minimum(np.minimum(i, j), k)
        hi = np.maximum(np.maximum(i, j), k)
        mid = i + j + k - lo - hi
        return self.base[lo * self.n + mid] + hi

    def unrank(self, idx: np.ndarray, dtype: type = np.int64) -> np.ndarray:
        """(K, 3) triples (of ``dtype``) of strictly increasing ranks idx (K,), in O(K + B).

        The rows of one (i, j) are consecutive ranks (a block): the first rank's block is
        found by two binary searches, then one compiled pass walks the blocks along with
        the ranks, so B is the number of blocks the ranks span (at most C(n, 2)).
        """
        out = np.empty((len(idx), 3), dtype=dtype)
        if len(idx):
            _unrank_kernel(np.ascontiguousarray(idx, dtype=np.int64), self.n, self.f, self.g, out)
        return out

    def with_pair(self, pairs: np.ndarray) -> np.ndarray:
        """Ranks of every triple {a, b, *} for each row (a, b), a != b, of pairs (P, 2)."""
        pairs = np.ascontiguousarray(pairs, dtype=np.int64).reshape(-1, 2)
        out = np.empty(len(pairs) * max(self.n - 2, 0), dtype=self.dtype)
        _pair_ranks(pairs, self.n, self.first, self.second, _NO_BITMAP, 0, out)
        return out


_NO_BITMAP = np.zeros(0, dtype=np.uint8)


@kernel(inline="always")
def mark_rank(seen, bits, rank):
    """Mark rank in the uint8 bitmap seen: one byte per rank (bits == 1) or one bit (2)."""
    if bits == 1:
        seen[rank] = 1
    else:
        q = rank >> 3
        seen[q] = seen[q] | np.uint8(1 << (rank & 7))


@kernel()
def mark_ranks(seen: np.ndarray, bits: int, ranks: np.ndarray) -> None:
    """Mark every rank of ``ranks`` in ``seen`` (see :func:`mark_rank`)."""
    for t in range(ranks.shape[0]):
        mark_rank(seen, bits, ranks[t])


@kernel()
def _pair_ranks(pairs, n, first, second, seen, bits, out):
    """Ranks of {a, b, c}, c != a, b, of each pair: marked (bits 1, 2) or written to out."""
    count = 0
    for p in range(pairs.shape[0]):
        a, b = min(pairs[p, 0], pairs[p, 1]), max(pairs[p, 0], pairs[p, 1])
        for c in range(n):
            if c < a:
                rank = first[c] + second[a] + b
            elif a < c < b:
                rank = first[a] + second[c] + b
            elif c > b:
                rank = first[a] + second[b] + c
            else:
                continue
            if bits:
                mark_rank(seen, bits, rank)
            else:
                out[count] = rank
            count += 1
    return count


@kernel()
def _unrank_kernel(idx, n, f, g, out):
    """Write the triples of the increasing ranks idx to out (see TripleIndex.unrank)."""
    r = idx[0]
    i = np.searchsorted(f, r, side="right") - 1  # f[i]: first rank with first index i
    off = f[i] - g[i + 1]  # block (i, j) starts at off + g[j]
    j = np.searchsorted(g, r - off, side="right") - 1
    start = off + g[j]
    end = start + (n - 1 - j)
    for t in range(idx.shape[0]):
        r = idx[t]
        while r >= end:
            j += 1
            if j > n - 2:
                i += 1
                j = i + 1
                off = f[i] - g[i + 1]
            start = off + g[j]
            end = start + (n - 1 - j)
        out[t, 0] = i
        out[t, 1] = j
        out[t, 2] = j + 1 + (r - start)
