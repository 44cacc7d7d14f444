"""Per-anchor 2-D dominance reporting (FINDFG's pairs), and runs of overlapping intervals.

Many independent small problems (one per FINDFG anchor row) are solved in one compiled
call. The float keys given here only *order* points; the callers pass certified
enclosures and exact orders, deciding every sign through ``fcgrasp.predicates``.
"""

from __future__ import annotations

import numpy as np
from fcgrasp.jit import kernel
from fcgrasp.triples import TripleIndex, mark_rank

__all__ = [
    "dominance_triples",
    "lo_order",
    "overlap_runs",
]


@kernel()
def _merge(key, tag, a0, a1, a2, tk, tt):
    """Merge the sorted ranges [a0, a1) and [a1, a2) of key (tag moves along), in place."""
    i, j, o = a0, a1, 0
    while i < a1 and j < a2:
        if key[j] < key[i]:
            tk[o] = key[j]
            tt[o] = tag[j]
            j += 1
        else:
            tk[o] = key[i]
            tt[o] = tag[i]
            i += 1
        o += 1
    while i < a1:
        tk[o] = key[i]
        tt[o] = tag[i]
        i += 1
        o += 1
    for t in range(o):  # what is left of the right range is in place already
        key[a0 + t] = tk[t]
        tag[a0 + t] = tt[t]


@kernel()
def _dominance_kernel(
    xorder, xtie, yorder, ytie, sign, anchors, m, first, second, seen, bits, start, limit, out
):
    rows = anchors.shape[0]
    ky = np.empty(m, np.int64)
    bk = np.empty(m, np.int64)  # b points: Y key and contact, X order then merged by Y
    bc = np.empty(m, np.int64)
    ck = np.empty(m, np.int64)  # c points likewise
    cc = np.empty(m, np.int64)
    tk = np.empty(m, np.int64)
    tt = np.empty(m, np.int64)
    nb = np.empty(m + 1, np.int64)  # b points before each X position
    nc = np.empty(m + 1, np.int64)
    pairs = np.empty((max(rows - start, 0) * (m // 2 + 1), 2), np.int64)
    count = 0  # ranks written to out
    npairs = 0
    reports = 0
    r = start
    while r < rows and count < limit:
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
                        bk[ib] = ky[v - p0]
                        bc[ib] = (v - p0) >> 1
                        ib += 1
                    else:
                        ck[ic] = ky[v - p0]
                        cc[ic] = (v - p0) >> 1
                        ic += 1
            p = q
        nb[g] = ib
        nc[g] = ic
        j = anchors[r]
        # Bottom-up merge sort by Y over the X positions: when the blocks [s, mid) and
        # [mid, e) merge, every b of the left block and c of the right one has
        # X(b) < X(c); the c's of larger Y are a suffix of the right block's c list.
        w = 1
        while w < g:
            for s in range(0, g - w, 2 * w):
                mid = s + w
                e = min(s + 2 * w, g)
                b0, b1, b2 = nb[s], nb[mid], nb[e]
                c0, c1, c2 = nc[s], nc[mid], nc[e]
                t = c1
                for i in range(b0, b1):
                    while t < c2 and ck[t] < bk[i]:
                        t += 1
                    if t == c2:
                        break
                    kb = bc[i]
                    lo, hi = min(j, kb), max(j, kb)
                    for u in range(t, c2):
                        kc = cc[u]
                        if kc == kb:  # both edges of contact kb: the two-finger pair {j, kb}
                            pairs[npairs, 0] = lo
                            pairs[npairs, 1] = hi
                            npairs += 1
                            continue
                        if kc < lo:
                            rank = first[kc] + second[lo] + hi
                        elif kc < hi:
                            rank = first[lo] + second[kc] + hi
                        else:
                            rank = first[lo] + second[hi] + kc
                        reports += 1
                        if bits:
                            mark_rank(seen, bits, rank)
                        else:
                            if count == out.shape[0]:
                                grown = np.empty(2 * out.shape[0] + 1024, out.dtype)
                                grown[:count] = out[:count]
                                out = grown
                            out[count] = rank
                            count += 1
                _merge(bk, bc, b0, b1, b2, tk, tt)
                _merge(ck, cc, c0, c1, c2, tk, tt)
            w *= 2
        r += 1
    return out[:count], pairs[:npairs], reports, r


def dominance_triples(
    xorder: np.ndarray,
    xtie: np.ndarray,
    yorder: np.ndarray,
    ytie: np.ndarray,
    sign: np.ndarray,
    anchors: np.ndarray,
    index: TripleIndex,
    seen: np.ndarray | None = None,
    bits: int = 0,
    start: int = 0,
    limit: int = 1 << 62,
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Every pair (b, c) of one anchor row with X(b) < X(c) and Y(b) < Y(c), as FINDFG reports.

    Row r of R rows holds the points ``r * m + column`` (column = 2 * contact + edge);
    sign: (R * m,) int8, +1 for a b point, -1 for a c point, 0 for neither. xorder, yorder:
    (R * m,) point ids, each row's block ``[r m, (r + 1) m)`` sorted by the exact X (Y)
    key, and xtie, ytie: True where a point's key equals the previous one's (in its
    block), so equal keys are exactly the runs of ties. anchors: (R,) the anchor contact
    of each row. A pair from contacts k != l of anchor j is the triple {j, k, l}, given
    by its rank ``base[lo * n + mid] + hi`` (:class:`fcgrasp.triples.TripleIndex`); a
    pair from one contact k is the two-finger pair {j, k}.

    With ``bits`` 1 or 2 the ranks are marked in the uint8 bitmap ``seen`` (a byte or a
    bit per rank) instead of returned. Rows from ``start`` on are done, stopping after the
    first row that brings the returned ranks to ``limit`` or more. Returns (ranks, pairs,
    reports, next_row): ranks int64 (with repeats), pairs (P, 2) sorted rows, reports the
    number of triple reports (marked or returned), next_row the first row not done.

    Per row of g keyed points: a bottom-up merge sort by Y over the points in X order,
    with separate b and c lists; at each merge every b of the left block precedes every
    c of the right block in X, and the c's above the b in Y are a suffix of the right
    block's c list, found by one pointer moving with the b's. So each row costs
    O(g log g) plus O(1) per reported pair (docs/algorithm.md section 3: O(m log m + k)).
    """
    rows = len(anchors)
    m = len(sign) // max(rows, 1)
    out = np.empty(0 if bits else 1 << 16, dtype=np.int64)
    return _dominance_kernel(
        np.ascontiguousarray(xorder, dtype=np.int64),
        np.ascontiguousarray(xtie, dtype=np.bool_),
        np.ascontiguousarray(yorder, dtype=np.int64),
        np.ascontiguousarray(ytie, dtype=np.bool_),
        np.ascontiguousarray(sign, dtype=np.int8),
        np.ascontiguousarray(anchors, dtype=np.int64),
        m,
        index.first,
        index.second,
        seen if seen is not None else np.zeros(0, dtype=np.uint8),
        int(bits),
        int(start),
        int(limit),
        out,
    )


def lo_order(keep: np.ndarray, lo: np.ndarray) -> np.ndarray:
    """Row-wise order of the kept points by lo (the others last)."""
    return np.argsort(np.where(keep, lo, np.iinfo(np.int64).max), axis=1)


def overlap_runs(keep: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rows in lo order, with the runs of connected overlapping intervals marked.

    keep: (R, m) mask of the points taking part; lo, hi: (R, m) int64, lo <= hi. Returns
    (flat_order, starts, ends): flat indices ``r * m + column`` of every point, row by row
    in lo order (kept points first), and the position ranges [starts, ends) of the
    connected groups of two or more kept intervals. Points of different groups (or
    outside every group) have disjoint intervals, ordered like their positions; points
    of equal exact value share a group. O(m log m) per row.
    """
    rows, m = lo.shape
    order = lo_order(keep, lo)
    los = np.take_along_axis(lo, order, axis=1)
    kept = np.take_along_axis(keep, order, axis=1)
    his = np.where(kept, np.take_along_axis(hi, order, axis=1), np.iinfo(np.int64).min)
    reach = np.maximum.accumulate(his, axis=1)
    new = np.ones((rows, m), dtype=bool)
    new[:, 1:] = los[:, 1:] > reach[:, :-1]
    new |= ~kept
    starts = np.flatnonzero(new.reshape(-1))
    sizes = np.diff(np.append(starts, rows * m))
    big = sizes >= 2
    flat = (order + (np.arange(rows) * m)[:, None]).reshape(-1)
    return flat, starts[big], starts[big] + sizes[big]
