"""Per-anchor 2-D dominance reporting (FINDFG's pairs), and runs of overlapping intervals.

Many independent small problems (one per FINDFG anchor row) are solved in one compiled
call. The float keys given here only *order* points; the callers pass certified
enclosures and exact orders, deciding every sign through ``fcgrasp.predicates``.
"""

from __future__ import annotations

import numpy as np
from fcgrasp.api import TripleIndex, kernel

from .rankset import ctz

__all__ = [
    "dominance_triples",
    "lo_order",
    "overlap_runs",
]


@kernel(inline="always")
def _merge_into(src, dst, a0, a1, a2):  # pragma: no cover - compiled
    """Merge the sorted ranges [a0, a1) and [a1, a2) of src into dst[a0:a2]. The loop
    takes the smaller head by arithmetic, not by a branch: the comparisons of a merge
    are unpredictable, and a mispredicted branch per element cost more than the merge."""
    i, j, o = a0, a1, a0
    while i < a1 and j < a2:
        x = src[i]
        y = src[j]
        right = y < x
        dst[o] = y if right else x
        j += right
        i += 1 - right
        o += 1
    while i < a1:
        dst[o] = src[i]
        i += 1
        o += 1
    while j < a2:
        dst[o] = src[j]
        j += 1
        o += 1


# (pairs, reports) of (xorder, xtie, yorder, ytie, sign, anchors, m, n, first, second,
# seen, pm): numba signature strings (fcgrasp.jit), so that no numba type is built on import
_KERNEL_SIGNATURE = (
    "Tuple((int64[:, ::1], int64))("
    "int64[::1], boolean[::1], int64[::1], boolean[::1], int8[::1], int64[::1], "
    "int64, int64, int64[::1], int64[::1], uint64[::1], uint64[::1])"
)


@kernel(inline="always")
def _or_shifted(seen, v, base, q):  # pragma: no cover - compiled
    """OR the bits of v (word q of a pair-matrix row, bit t = contact 64 q + t) into the
    triple bitmap at ranks base + contact."""
    delta = base & 63
    wq = (base >> 6) + q
    if wq >= 0:
        seen[wq] |= v << np.uint64(delta)
    if delta:
        up = v >> np.uint64(64 - delta)
        if up:
            seen[wq + 1] |= up


@kernel()
def _flush_pairs(j, n, first, second, seen, pm):  # pragma: no cover - compiled
    """Move anchor j's contact pairs (row k of pm: the contacts l > k with {j, k, l}
    reported) into the triple bitmap, clearing pm. Row k splits by where j falls: for
    k > j the triples (j, k, l) are consecutive ranks (one shifted OR per word), for k < j
    those with l > j are too ((k, j, l)), and those with k < l < j ((k, l, j)) are one
    bit each. Every row is read (n^2 / 128 words): cheaper than noting per report which
    rows have a bit."""
    w = (n + 63) >> 6
    one = np.uint64(1)
    for k in range(n):
        row = k * w
        q0 = (k + 1) >> 6
        if k > j:
            base = first[j] + second[k]
            for q in range(q0, w):
                v = pm[row + q]
                if v:
                    _or_shifted(seen, v, base, q)
                    pm[row + q] = 0
            continue
        base = first[k] + second[j]
        qj = j >> 6
        for q in range(q0, w):
            v = pm[row + q]
            if not v:
                continue
            pm[row + q] = 0
            if q < qj:
                low, v = v, np.uint64(0)
            elif q == qj:
                below = (one << np.uint64(j & 63)) - one  # contacts 64 q .. j - 1
                low, v = v & below, v & ~below
            else:
                low = np.uint64(0)
            if v:
                _or_shifted(seen, v, base, q)
            while low:  # k < l < j: the triple (k, l, j)
                bit = low & (~low + one)
                low ^= bit
                r = first[k] + second[(q << 6) + ctz(bit)] + j
                seen[r >> 6] |= one << np.uint64(r & 63)


@kernel(_KERNEL_SIGNATURE)
def _dominance_kernel(
    xorder, xtie, yorder, ytie, sign, anchors, m, n, first, second, seen, pm
):  # pragma: no cover - compiled
    rows = anchors.shape[0]
    w = (n + 63) >> 6
    one = np.uint64(1)
    low = np.int64(0xFFFFFFFF)
    ky = np.empty(m, np.int64)
    # b points: Y key << 32 | contact, X order then merged by Y (one word per point, so a
    # merge moves one array; the keys of a b and a c point always differ, so comparing
    # packed words compares keys), src and dst swapping per level; c points likewise.
    bk = np.empty(m, np.int64)
    bd = np.empty(m, np.int64)
    ck = np.empty(m, np.int64)
    cd = np.empty(m, np.int64)
    nb = np.empty(m + 1, np.int64)  # b points before each X position
    nc = np.empty(m + 1, np.int64)
    pairs = np.empty((rows * (m // 2 + 1), 2), np.int64)
    npairs = 0
    reports = 0
    for r in range(rows):
        p0 = r * m
        # Y keys 2 class + is_b: b < c exactly when Y(b) < Y(c) (no b key equals a c key).
        cls = 0
        for p in range(p0, p0 + m):
            v = yorder[p]
            if not ytie[p]:
                cls = p - p0
            s = sign[v]
            if s != 0:
                ky[v - p0] = 2 * cls + (1 if s > 0 else 0)
        # Keyed points in X order, c before b inside a class of equal X: then a b point
        # precedes a c point exactly when X(b) < X(c).
        g = ib = ic = 0
        p = p0
        while p < p0 + m:
            q = p + 1
            while q < p0 + m and xtie[q]:
                q += 1
            for want in range(-1, 2, 2):
                for t in range(p, q):
                    v = xorder[t]
                    if sign[v] != want:
                        continue
                    nb[g] = ib
                    nc[g] = ic
                    g += 1
                    if want > 0:
                        bk[ib] = (ky[v - p0] << 32) | ((v - p0) >> 1)
                        ib += 1
                    else:
                        ck[ic] = (ky[v - p0] << 32) | ((v - p0) >> 1)
                        ic += 1
            p = q
        nb[g] = ib
        nc[g] = ic
        j = anchors[r]
        # Bottom-up merge sort by Y over the X positions: when the blocks [s, mid) and
        # [mid, e) merge, every b of the left block and c of the right one has
        # X(b) < X(c); the c's of larger Y are a suffix of the right block's c list.
        # Each reported contact pair {k, l} sets bit max of row min in the pair matrix
        # (repeats of one pair cost one bit), flushed to the triple bitmap per anchor.
        width = 1
        while width < g:
            for s in range(0, g, 2 * width):
                mid = min(s + width, g)
                e = min(s + 2 * width, g)
                b0, b1, b2 = nb[s], nb[mid], nb[e]
                c0, c1, c2 = nc[s], nc[mid], nc[e]
                t = c1
                for i in range(b0, b1):
                    while t < c2 and ck[t] < bk[i]:
                        t += 1
                    if t == c2:
                        break
                    kb = bk[i] & low
                    for u in range(t, c2):
                        kc = ck[u] & low
                        if kc == kb:  # both edges of contact kb: the two-finger pair {j, kb}
                            pairs[npairs, 0] = min(j, kb)
                            pairs[npairs, 1] = max(j, kb)
                            npairs += 1
                            continue
                        lo, hi = min(kb, kc), max(kb, kc)
                        pm[lo * w + (hi >> 6)] |= one << np.uint64(hi & 63)
                        reports += 1
                _merge_into(bk, bd, b0, b1, b2)
                _merge_into(ck, cd, c0, c1, c2)
            bk, bd = bd, bk
            ck, cd = cd, ck
            width *= 2
        _flush_pairs(j, n, first, second, seen, pm)
    return pairs[:npairs], reports


def dominance_triples(
    xorder: np.ndarray,
    xtie: np.ndarray,
    yorder: np.ndarray,
    ytie: np.ndarray,
    sign: np.ndarray,
    anchors: np.ndarray,
    index: TripleIndex,
    seen: np.ndarray,
) -> tuple[np.ndarray, int]:
    """Every pair (b, c) of one anchor row with X(b) < X(c) and Y(b) < Y(c), as FINDFG reports.

    Row r of R rows holds the points ``r * m + column`` (column = 2 * contact + edge);
    sign: (R * m,) int8, +1 for a b point, -1 for a c point, 0 for neither. xorder, yorder:
    (R * m,) point ids, each row's block ``[r m, (r + 1) m)`` sorted by the exact X (Y)
    key, and xtie, ytie: True where a point's key equals the previous one's (in its
    block), so equal keys are exactly the runs of ties. anchors: (R,) the anchor contact
    of each row. A pair from contacts k != l of anchor j is the triple {j, k, l}: its
    rank (:class:`fcgrasp.triples.TripleIndex`) is marked in ``seen``, a bitmap of
    uint64 words (bit ``rank & 63`` of word ``rank >> 6``); a pair from one contact k is
    the two-finger pair {j, k}.

    Returns (pairs, reports): pairs (P, 2) sorted rows, one per report (with repeats),
    reports the number of triple reports (with repeats).

    Per row of g keyed points: a bottom-up merge sort by Y over the points in X order,
    with separate b and c lists; at each merge every b of the left block precedes every
    c of the right block in X, and the c's above the b in Y are a suffix of the right
    block's c list, found by one pointer moving with the b's. So each row costs
    O(g log g) plus O(1) per reported pair (docs/algorithm.md section 3: O(m log m + k)),
    plus the flush of its contact pairs: O(n^2 / 128) words, O(1) per triple whose anchor
    is its largest contact.
    """
    rows = len(anchors)
    n = index.n
    m = len(sign) // max(rows, 1)
    return _dominance_kernel(
        np.ascontiguousarray(xorder, dtype=np.int64),
        np.ascontiguousarray(xtie, dtype=np.bool_),
        np.ascontiguousarray(yorder, dtype=np.int64),
        np.ascontiguousarray(ytie, dtype=np.bool_),
        np.ascontiguousarray(sign, dtype=np.int8),
        np.ascontiguousarray(anchors, dtype=np.int64),
        m,
        n,
        index.first,
        index.second,
        seen,
        np.zeros(n * ((n + 63) >> 6), dtype=np.uint64),
    )


def lo_order(keep: np.ndarray, lo: np.ndarray) -> np.ndarray:
    """Row-wise order of the kept points by lo (the others last).

    The columns of a FINDFG row are ``2 * contact + edge``; along the contacts of one edge
    the keys of a sampled curve rise and fall in a few long monotone stretches, so the
    columns are sorted edge by edge (even ones, then odd ones) with the stable sort
    (a run-detecting merge sort): about 2.4 times faster than quicksort on the default
    ellipse's rows (n = 1000). Equal lo keys overlap, so their order is settled later.
    """
    m = lo.shape[1]
    cols = np.concatenate([np.arange(0, m, 2), np.arange(1, m, 2)])
    keyed = np.where(keep[:, cols], lo[:, cols], np.iinfo(np.int64).max)
    return cols[np.argsort(keyed, axis=1, kind="stable")]


def overlap_runs(keep: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rows in lo order, with the runs of connected overlapping intervals marked.

    keep: (R, m) mask of the points taking part; lo, hi: (R, m) int64, lo <= hi. Returns
    (flat_order, starts, ends): flat indices ``r * m + column`` of every point, row by row
    in lo order (kept points first), and the position ranges [starts, ends) of the
    connected groups of two or more kept intervals. Points of different groups (or
    outside every group) have disjoint intervals, ordered like their positions; points
    of equal exact value share a group. O(m log m) per row.
    """
    order = lo_order(keep, lo)
    return _runs_kernel(np.ascontiguousarray(order), keep, lo, hi)


@kernel()
def _runs_kernel(order, keep, lo, hi):  # pragma: no cover - compiled
    """:func:`overlap_runs` past the sort, one pass per row (no (R, m) temporaries): a
    group starts at a row's first point, at a point not kept, or where lo exceeds the
    largest hi before it; groups of two or more points are returned."""
    rows, m = lo.shape
    flat = np.empty(rows * m, np.int64)
    starts = np.empty(rows * m // 2 + 1, np.int64)
    ends = np.empty(rows * m // 2 + 1, np.int64)
    ng = 0
    for r in range(rows):
        base = r * m
        cur = base
        reach = np.iinfo(np.int64).min
        for p in range(m):
            c = order[r, p]
            at = base + p
            flat[at] = base + c
            kept = keep[r, c]
            if p == 0 or not kept or lo[r, c] > reach:
                if at - cur >= 2:
                    starts[ng] = cur
                    ends[ng] = at
                    ng += 1
                cur = at
            if kept and hi[r, c] > reach:
                reach = hi[r, c]
        if base + m - cur >= 2:
            starts[ng] = cur
            ends[ng] = base + m
            ng += 1
    return flat, starts[:ng], ends[:ng]
