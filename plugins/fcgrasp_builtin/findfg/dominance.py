"""Batched, output-sensitive 2-D dominance-pair reporting, and runs of overlapping intervals.

Many independent small problems ("groups", e.g. one per FINDFG anchor) are solved at once
with a few large numpy operations. The float keys given here only *order* points; the
callers pass certified enclosures and decide every sign through ``fcgrasp.predicates``.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = [
    "dominance_pairs",
    "lo_order",
    "overlap_runs",
]


def _inverse_rows(order: np.ndarray) -> np.ndarray:
    """Row-wise inverse permutation of order (R, m): rank[r, order[r, t]] = t."""
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.arange(order.shape[1])[None, :], axis=1)
    return rank


def _expand_ranges(lo: np.ndarray, ln: np.ndarray) -> np.ndarray:
    """Positions of the concatenated ranges [lo, lo + ln) (all ln > 0), as one array."""
    total = int(ln.sum())
    starts = np.cumsum(ln) - ln
    return np.arange(total, dtype=lo.dtype) + np.repeat(lo - starts, ln)


# Prefix bits below this level are answered by direct comparison (at most 2**_DIRECT - 1
# points per query), which is cheaper than tree levels of tiny blocks.
_DIRECT = 3


def dominance_pairs(
    is_b: np.ndarray,
    is_c: np.ndarray,
    kx: np.ndarray,
    ky: np.ndarray,
    b_tags: tuple[np.ndarray, ...] | None = None,
    c_tags: tuple[np.ndarray, ...] | None = None,
) -> Iterator[tuple[list[np.ndarray], list[np.ndarray]]]:
    """Every pair (b, c) of one row with ``kx[b] < kx[c]`` and ``ky[b] < ky[c]``.

    is_b, is_c: (R, m) disjoint masks of the "b" and "c" points of each row (group);
    kx, ky: (R, m) int64 or float keys (any value where neither mask is set) such that no
    b key equals a c key (ties between them may or may not be reported).
    b_tags, c_tags: (R, m) arrays to report for the b and the c point of each pair
    (default: the flat index ``r * m + column``).
    Yields chunks (b_out, c_out): lists with, per tag, one array holding one entry per
    pair of the chunk (consumed chunk by chunk, the pairs are never concatenated).

    Per row of m points: a merge-sort tree over the c points in descending x (one
    sorted-by-y array per level); the c points of larger x than a b point are a prefix of
    that order, whose binary decomposition names at most log m blocks, and in each the c
    points of larger y are a suffix. Each level of every row is built with one full sort
    and queried with one searchsorted per b point, so the cost is O(m log^2 m) per row
    (log m levels of O(m log m)), plus O(1) per reported pair.
    """
    rows, m = is_b.shape
    if b_tags is None:
        b_tags = (np.arange(rows * m, dtype=np.int64).reshape(rows, m),)
    if c_tags is None:
        c_tags = (np.arange(rows * m, dtype=np.int64).reshape(rows, m),)
    ox = np.argsort(-kx, axis=1)
    c_sorted = np.take_along_axis(is_c, ox, axis=1)
    before = np.cumsum(c_sorted, axis=1, dtype=np.int64) - c_sorted  # earlier c points
    rank_x = np.empty_like(before)
    np.put_along_axis(rank_x, ox, before, axis=1)
    rank_y = _inverse_rows(np.argsort(ky, axis=1)) + (np.arange(rows) * m)[:, None]

    bid, cid = np.flatnonzero(is_b), np.flatnonzero(is_c)
    bt = [t.reshape(-1)[bid] for t in b_tags]
    ct = [t.reshape(-1)[cid] for t in c_tags]

    def emit(b_index: np.ndarray, c_pos: np.ndarray, c_tab: list[np.ndarray]):
        return [t[b_index] for t in bt], [t[c_pos] for t in c_tab]

    if len(bid) and len(cid):
        rank_x, rank_y = rank_x.reshape(-1), rank_y.reshape(-1)
        prefix, xpos = rank_x[bid], rank_x[cid]
        ry_c, ry_b = rank_y[cid], rank_y[bid]
        span = rows * m
        levels = max(1, int(is_c.sum(axis=1).max())).bit_length()
        width = 1 << levels  # padded row width in x positions
        gx = (cid // m) * width + xpos  # global x slot of each c point
        row_b = bid // m

        # Low bits: the last (prefix mod 2**_DIRECT) c points of the prefix, compared directly.
        slot_c = np.full(rows * width, -1, dtype=np.int64)
        slot_c[gx] = np.arange(len(cid))
        base = row_b * width + (prefix >> _DIRECT << _DIRECT)
        low = prefix & ((1 << _DIRECT) - 1)
        for o in range(min((1 << _DIRECT) - 1, width)):
            sel = np.flatnonzero(low > o)
            if len(sel) == 0:
                break
            c = slot_c[base[sel] + o]
            hit = ry_c[c] > ry_b[sel]
            yield emit(sel[hit], c[hit], ct)

        for lev in range(_DIRECT, levels + 1):
            take = np.flatnonzero((prefix >> lev) & 1)
            if len(take) == 0:
                continue
            comp = gx >> lev  # block of each c point at this level (rows never mix)
            keys = comp * span + ry_c
            order = np.argsort(keys)
            qcomp = row_b[take] * (width >> lev) + (prefix[take] >> lev) - 1
            lo = np.searchsorted(keys[order], qcomp * span + ry_b[take], side="right")
            ends = np.cumsum(np.bincount(comp, minlength=int(qcomp.max()) + 1))
            ln = ends[qcomp] - lo
            nz = np.flatnonzero(ln)
            if len(nz) == 0:
                continue
            pos = _expand_ranges(lo[nz], ln[nz])
            yield emit(np.repeat(take[nz], ln[nz]), pos, [t[order] for t in ct])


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
