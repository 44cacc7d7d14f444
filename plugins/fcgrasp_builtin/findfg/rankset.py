"""FINDFG's deduplication: a set of triple ranks, one bit per triple, and its compiled scans.

Triples are ranked in the lexicographic combinatorial index ``[0, C(n, 3))``
(:class:`fcgrasp.triples.TripleIndex`: ``rank = first[lo] + second[mid] + hi``). The
anchor passes mark their triples in a bitmap of ``ceil(C(n, 3) / 64)`` uint64 words (bit
``r & 63`` of word ``r >> 6`` is rank r); the set of every force-closure triple is then
read straight out of the bitmap in rank order, which is lexicographic order, into the
compact triple dtype (no array of ranks is built). n = 1000: 21 MB; n = 2000: 166 MB.

Small sets (Case (b)'s candidates) stay arrays until they would outweigh the bitmap.
See docs/findfg.md section 3.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from fcgrasp.api import TripleIndex, kernel, sorted_unique

__all__ = ["RankSet", "concat", "ctz", "mark_pairs", "mark_ranks", "unique_pairs"]


_DEBRUIJN = 0x03F79D71B4CB0A89
_DEBRUIJN_TABLE = np.zeros(64, dtype=np.int64)
for _b in range(64):
    _DEBRUIJN_TABLE[((_DEBRUIJN << _b) & 0xFFFFFFFFFFFFFFFF) >> 58] = _b


@kernel("int64(uint64)", inline="always")
def ctz(low):  # pragma: no cover - compiled
    """Index of the single set bit of ``low`` (a power of two): a de Bruijn product."""
    return _DEBRUIJN_TABLE[np.int64((low * np.uint64(_DEBRUIJN)) >> np.uint64(58))]


@kernel("int64(uint64[::1])")
def _popcount(words):  # pragma: no cover - compiled
    total = 0
    m1, m2 = np.uint64(0x5555555555555555), np.uint64(0x3333333333333333)
    m4, h01 = np.uint64(0x0F0F0F0F0F0F0F0F), np.uint64(0x0101010101010101)
    for q in range(words.shape[0]):
        x = words[q]
        x = x - ((x >> np.uint64(1)) & m1)
        x = (x & m2) + ((x >> np.uint64(2)) & m2)
        x = (x + (x >> np.uint64(4))) & m4
        total += np.int64((x * h01) >> np.uint64(56))
    return total


@kernel("void(uint64[::1], int64[::1])")
def mark_ranks(words, ranks):  # pragma: no cover - compiled
    """Set the bits of ``ranks`` in the bitmap ``words``."""
    for t in range(ranks.shape[0]):
        r = ranks[t]
        words[r >> 6] |= np.uint64(1) << np.uint64(r & 63)


# (count, word, its bits not done yet) to resume a scan from (numba signature strings:
# fcgrasp.jit, so that no numba type is built on import)
_RESUME = "Tuple((int64, int64, uint64))"


@kernel(f"{_RESUME}(uint64[::1], int64, uint64, int64[::1])")
def _bitmap_ranks(words, q, rest, out):  # pragma: no cover - compiled
    """Ranks of the set bits, from the bits ``rest`` of word q on, into out until it is
    full; returns (count, word, its bits not done yet) to resume from."""
    count = 0
    cap = out.shape[0]
    total = words.shape[0]
    w = rest
    while True:
        while w:
            if count == cap:
                return count, q, w
            low = w & (~w + np.uint64(1))
            w ^= low
            out[count] = (q << 6) + ctz(low)
            count += 1
        q += 1
        if q >= total:
            return count, q, np.uint64(0)
        w = words[q]


def _triples_kernel(words, n, f, g, q, rest, out):  # pragma: no cover - compiled
    """The triples of the set bits, from the bits ``rest`` of word q on, in rank
    (= lexicographic) order, into out (K, 3) until it is full; returns (count, word, its
    bits not done yet) to resume from. The ranks of one (i, j) are one block
    ``[f[i] - g[i + 1] + g[j], + n - 1 - j)``: the first block is found by binary search,
    then the blocks are walked along with the ranks."""
    count = 0
    cap = out.shape[0]
    total = words.shape[0]
    w = rest
    while w == 0:
        q += 1
        if q >= total:
            return 0, q, np.uint64(0)
        w = words[q]
    r = (q << 6) + ctz(w & (~w + np.uint64(1)))
    i = min(np.searchsorted(f, r, side="right") - 1, n - 3)  # f[i]: first rank of i
    off = f[i] - g[i + 1]  # block (i, j) starts at off + g[j]
    j = max(min(np.searchsorted(g, r - off, side="right") - 1, n - 2), i + 1)
    start = off + g[j]
    end = start + (n - 1 - j)
    while True:
        while w:
            if count == cap:
                return count, q, w
            low = w & (~w + np.uint64(1))
            w ^= low
            r = (q << 6) + ctz(low)
            while r >= end:
                j += 1
                if j > n - 2:
                    i += 1
                    j = i + 1
                    off = f[i] - g[i + 1]
                start = off + g[j]
                end = start + (n - 1 - j)
            out[count, 0] = i
            out[count, 1] = j
            out[count, 2] = j + 1 + (r - start)
            count += 1
        q += 1
        if q >= total:
            return count, q, np.uint64(0)
        w = words[q]


_bitmap_triples = kernel(
    [
        f"{_RESUME}(uint64[::1], int64, int64[::1], int64[::1], int64, uint64, {dt}[:, ::1])"
        for dt in ("int16", "int32", "int64")
    ]
)(_triples_kernel)


@kernel("int64(uint64[::1], int64[:, ::1], int64, int64[::1], int64[::1])")
def mark_pairs(words, pairs, n, first, second):  # pragma: no cover - compiled
    """Set the bits of every triple {a, b, c}, c != a, b, of each pair (a, b) of pairs;
    returns how many were set (with repeats)."""
    count = 0
    for p in range(pairs.shape[0]):
        a, b = min(pairs[p, 0], pairs[p, 1]), max(pairs[p, 0], pairs[p, 1])
        for c in range(n):
            if c < a:
                r = first[c] + second[a] + b
            elif a < c < b:
                r = first[a] + second[c] + b
            elif c > b:
                r = first[a] + second[b] + c
            else:
                continue
            words[r >> 6] |= np.uint64(1) << np.uint64(r & 63)
            count += 1
    return count


class RankSet:
    """A set of triple ranks in [0, total): a bitmap of uint64 words, or sorted arrays while
    few (``dense=False``: until they would outweigh the bitmap, 64 ranks per word)."""

    def __init__(self, total: int, dense: bool = True) -> None:
        self.total = total
        self.parts: list[np.ndarray] = []
        self.size = 0
        self.added = 0
        self.merged = True  # array mode: parts is [] or one sorted, duplicate-free array
        self.seen: np.ndarray | None = None  # uint64 words, bit r & 63 of word r >> 6
        if dense:
            self._to_bitmap()

    def _to_bitmap(self) -> None:
        self.seen = np.zeros(max(1, (self.total + 63) // 64), dtype=np.uint64)
        for p in self.parts:
            mark_ranks(self.seen, np.ascontiguousarray(p, dtype=np.int64))
        self.parts, self.size, self.merged = [], 0, True

    def add(self, ranks: np.ndarray, reported: int | None = None) -> None:
        """Add ranks; ``reported`` (default len(ranks)) counts reports marked directly in
        :attr:`seen` by a kernel besides them."""
        self.added += len(ranks) if reported is None else reported
        if not len(ranks):
            return
        if self.seen is not None:
            mark_ranks(self.seen, np.ascontiguousarray(ranks, dtype=np.int64))
            return
        self.parts.append(ranks)
        self.merged = False
        self.size += len(ranks)
        if 64 * self.size > self.total:
            self._to_bitmap()

    def contains(self, ranks: np.ndarray) -> np.ndarray:
        """(len(ranks),) bool: which of ``ranks`` are in the set."""
        ranks = np.asarray(ranks, dtype=np.int64)
        if self.seen is None:
            have = self.sorted()
            at = np.minimum(np.searchsorted(have, ranks), max(len(have) - 1, 0))
            return have[at] == ranks if len(have) else np.zeros(len(ranks), dtype=bool)
        bit = (ranks & 63).astype(np.uint64)
        return ((self.seen[ranks >> 6] >> bit) & np.uint64(1)) != 0

    def __len__(self) -> int:
        if self.seen is None:
            return len(self.sorted())
        return int(_popcount(self.seen))

    @property
    def nbytes(self) -> int:
        """Bytes held: the bitmap, or the arrays."""
        if self.seen is not None:
            return int(self.seen.nbytes)
        return int(sum(p.nbytes for p in self.parts))

    def sorted(self) -> np.ndarray:
        """The distinct ranks, increasing, int64 (in array mode the parts are merged once)."""
        if self.seen is not None:
            return np.concatenate([np.zeros(0, dtype=np.int64), *self.chunks(1 << 62)])
        if not self.parts:
            return np.zeros(0, dtype=np.int64)
        if not self.merged:
            self.parts = [sorted_unique(np.concatenate(self.parts)).astype(np.int64)]
            self.size, self.merged = len(self.parts[0]), True
        return self.parts[0]

    def chunks(self, size: int) -> Iterator[np.ndarray]:
        """The distinct ranks, increasing, as int64 arrays of at most ``size``."""
        if self.seen is None:
            have = self.sorted()
            for s in range(0, len(have), size):
                yield have[s : s + size]
            return
        q, rest = 0, self.seen[0]
        while q < len(self.seen):
            out = np.empty(max(1, min(size, 1 << 24)), dtype=np.int64)
            count, q, rest = _bitmap_ranks(self.seen, q, rest, out)
            if count:
                yield out[:count]

    def triples(self, index: TripleIndex, dtype: np.dtype) -> np.ndarray:
        """The set's triples in lexicographic order, (K, 3) of ``dtype``, in one array."""
        if self.seen is None:
            return index.unrank(self.sorted(), dtype)
        out = np.empty((len(self), 3), dtype=dtype)
        if len(out):
            _bitmap_triples(self.seen, index.n, index.f, index.g, 0, self.seen[0], out)
        return out

    def triple_chunks(self, index: TripleIndex, dtype: np.dtype, size: int) -> Iterator:
        """The set's triples in lexicographic order, as (k, 3) arrays, k <= ``size``."""
        if self.seen is None:
            ranks = self.sorted()
            for s in range(0, len(ranks), size):
                yield index.unrank(ranks[s : s + size], dtype)
            return
        q, rest = 0, self.seen[0]
        while q < len(self.seen):
            out = np.empty((max(1, size), 3), dtype=dtype)
            count, q, rest = _bitmap_triples(self.seen, index.n, index.f, index.g, q, rest, out)
            if count:
                yield out[:count] if count == len(out) else out[:count].copy()


def unique_pairs(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """Sorted unique unordered pairs (P, 2), rows i < j, of contact arrays a, b."""
    lo, hi = np.minimum(a, b).astype(np.int64), np.maximum(a, b).astype(np.int64)
    key = sorted_unique(lo * n + hi)
    return np.stack([key // n, key % n], axis=1)


def concat(parts: list, width: int | None = None) -> np.ndarray:
    """The non-empty arrays of ``parts`` joined as int64 ((0,) or (0, width) if none)."""
    parts = [p for p in parts if len(p)]
    if not parts:
        return np.zeros((0, width) if width else 0, dtype=np.int64)
    return np.concatenate(parts).astype(np.int64)
