"""FINDFG (NSC-AF): every force-closure triple, exact and output-sensitive.

Enumerators registered here:

- ``findfg``: anchor passes (docs/algorithm.md section 3, Lemma 5.5 as 2-D dominance) plus the
  complete Case (b) of section 4. Returns exactly the set of the ``exact`` tester.
- ``findfg-no-case-b``: the anchor passes only: exactly the triples holding a positively
  spanning four-wrench subset (the seed's "modified version").
- ``dense-float``: a benchmark baseline, NOT exact: the same anchor keys in plain float,
  every (positive, negative) pair of every anchor compared densely, bitmap deduplication.

The anchor passes of a batch of anchors run together: every (anchor, wrench) point is one
entry of flat arrays, grouped by anchor. See docs/findfg.md.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from fcgrasp import Fans, Grasps, hookimpl
from fcgrasp.closure import exact_force_closure
from fcgrasp.jit import kernel
from fcgrasp.options import PositiveInt
from fcgrasp.predicates import (
    enclosure_keys,
    exact_orient3d,
    orient2d,
    orient3d,
    orient3d_rows_bound,
    quotient_interval,
    sort_by_exact_key,
)
from fcgrasp.progress import progress
from fcgrasp.scaling import normalised, normalised_rows
from fcgrasp.triples import TripleIndex, mark_ranks, sorted_unique
from fcgrasp.types import index_dtype

from .dominance import dominance_triples, overlap_runs

# Points (anchor, wrench) per batch: bounds the working memory of one batch; smaller
# batches fault fewer fresh pages per call, much smaller ones pay the per-call overhead.
_BATCH_POINTS = 1 << 15
# Two-finger pairs expanded to triples at once (each gives n - 2 ranks).
_PAIR_CHUNK = 1 << 12
# Dedup bitmap: one byte per triple up to this many triples (n <= 1817), one bit beyond.
_BYTE_BITMAP_LIMIT = 1 << 30
# Ranks turned into triples at once when the whole set is built.
_UNRANK_CHUNK = 1 << 22


# ---------------------------------------------------------------- deduplication


class RankSet:
    """A set of triple ranks in [0, total), filled batch by batch.

    Ranks are kept as arrays while few; once they hold more than total / 32 ranks they go
    into a bitmap, and later batches mark it directly. The bitmap is one byte per triple
    up to ``byte_limit`` triples (a plain scatter, the fastest), one bit per triple beyond
    (``total / 8`` bytes: at large n the bitmap is what bounds memory). So memory is
    O(min(found, C(n, 3))), and the ranks come out sorted either way, whole or in chunks.
    """

    def __init__(self, total: int, byte_limit: int = _BYTE_BITMAP_LIMIT) -> None:
        self.total = total
        self.parts: list[np.ndarray] = []
        self.size = 0
        self.seen: np.ndarray | None = None  # bool (total,) or uint8 bits (ceil(total / 8),)
        self.bits = total > byte_limit
        self.added = 0
        self.merged = True  # array mode: parts is [] or one sorted, duplicate-free array

    def add(self, ranks: np.ndarray, reported: int | None = None) -> None:
        """Add ranks; ``reported`` (default len(ranks)) counts reports marked directly in
        :meth:`bitmap` besides them."""
        self.added += len(ranks) if reported is None else reported
        if not len(ranks):
            return
        if self.seen is not None:
            self._mark(ranks)
            return
        self.parts.append(ranks)
        self.merged = False
        self.size += len(ranks)
        if 32 * self.size > self.total:
            if self.bits:
                self.seen = np.zeros((self.total + 7) // 8, dtype=np.uint8)
            else:
                self.seen = np.zeros(self.total, dtype=bool)
            for part in self.parts:
                self._mark(part)
            self.parts = []

    def _mark(self, ranks: np.ndarray) -> None:
        if not self.bits:
            self.seen[ranks] = True
        elif len(ranks):
            mark_ranks(self.seen, 2, ranks)

    def bitmap(self) -> tuple[np.ndarray | None, int]:
        """(uint8 view of the bitmap, 1 for a byte per rank or 2 for a bit), or (None, 0)
        while the set holds arrays: for kernels that mark ranks themselves."""
        if self.seen is None:
            return None, 0
        return self.seen.view(np.uint8), 2 if self.bits else 1

    def room(self) -> int:
        """Ranks that can be added as arrays before the set moves to its bitmap."""
        return max(1, self.total // 32 + 1 - self.size) if self.seen is None else 1 << 62

    def contains(self, ranks: np.ndarray) -> np.ndarray:
        """(len(ranks),) bool: which of ``ranks`` are in the set."""
        ranks = np.asarray(ranks, dtype=np.int64)
        if self.seen is None:
            have = self.sorted()
            at = np.minimum(np.searchsorted(have, ranks), max(len(have) - 1, 0))
            return have[at] == ranks if len(have) else np.zeros(len(ranks), dtype=bool)
        if not self.bits:
            return self.seen[ranks]
        return (self.seen[ranks >> 3] & _BIT[ranks & 7]) != 0

    def __len__(self) -> int:
        if self.seen is None:
            return len(self.sorted())
        if not self.bits:
            return int(np.count_nonzero(self.seen))
        step = 1 << 24
        return int(
            sum(
                int(_POPCOUNT[self.seen[s : s + step]].sum())
                for s in range(0, len(self.seen), step)
            )
        )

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
        """The distinct ranks, increasing, as int64 arrays of about ``size`` (bitmap: one
        block of the bitmap at a time, so no array of every rank is built)."""
        if self.seen is None:
            have = self.sorted()
            for s in range(0, len(have), size):
                yield have[s : s + size]
            return
        block = max(8, min(size, 1 << 26) // 8 * 8)  # triples per bitmap block
        for s in range(0, self.total, block):
            if self.bits:
                part = np.unpackbits(self.seen[s // 8 : (s + block) // 8], bitorder="little")
                idx = np.flatnonzero(part[: self.total - s])
            else:
                idx = np.flatnonzero(self.seen[s : s + block])
            if len(idx):
                yield idx + s


_BIT = (1 << np.arange(8)).astype(np.uint8)
_NO_RANKS = np.zeros(0, dtype=np.int64)
_POPCOUNT = np.array([bin(i).count("1") for i in range(256)], dtype=np.int64)


def unique_pairs(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """Sorted unique unordered pairs (P, 2), rows i < j, of contact arrays a, b."""
    lo, hi = np.minimum(a, b).astype(np.int64), np.maximum(a, b).astype(np.int64)
    key = sorted_unique(lo * n + hi)
    return np.stack([key // n, key % n], axis=1)


# ---------------------------------------------------------------- anchor frames


@dataclass
class AnchorBatch:
    """A batch of anchors, each a row over all 2n wrenches (column = 2 * contact + edge).

    anchors: (B,) contact of each row; a1, a2, e: (B, 3) its edges and the frame vector
    e = +-fl(a1' x a2') chosen with [a1 a2 e] > 0, a1' and a2' the edges each scaled by
    a power of two to a largest component in [1/2, 1) (so that e neither underflows nor
    overflows); where rounding still gives [a1 a2 e] = 0 for edges that are not parallel,
    e = +-(a coordinate axis k with (a1 x a2)_k != 0). Any e with [a1 a2 e] != 0 gives the
    key identities of docs/algorithm.md section 3. degenerate: anchors without a frame
    (parallel edges, exactly), which get no row.
    """

    anchors: np.ndarray
    a1: np.ndarray
    a2: np.ndarray
    e: np.ndarray
    degenerate: np.ndarray


def anchor_batches(w: np.ndarray, batch_points: int = _BATCH_POINTS):
    """Yield AnchorBatch for consecutive anchors of fans w (n, 2, 3), ~batch_points points each."""
    n = len(w)
    per = max(1, batch_points // max(1, 2 * n))
    for s in range(0, n, per):
        anchors = np.arange(s, min(n, s + per), dtype=np.int64)
        a1, a2 = w[anchors, 0], w[anchors, 1]
        e = np.cross(*(normalised_rows(a)[0] for a in (a1, a2)))
        d = orient3d(a1, a2, e)
        lost = np.flatnonzero(d == 0)
        if len(lost):  # rounding, or parallel edges: the exact minors of a1 x a2 decide
            minors = np.stack(
                [
                    orient2d(a1[lost][:, [1, 2]], a2[lost][:, [1, 2]]),
                    orient2d(a2[lost][:, [0, 2]], a1[lost][:, [0, 2]]),
                    orient2d(a1[lost][:, [0, 1]], a2[lost][:, [0, 1]]),
                ],
                axis=1,
            ).astype(np.float64)  # the exact signs of the components of a1 x a2
            k = np.argmax(minors != 0, axis=1)
            axis = np.zeros((len(lost), 3))
            axis[np.arange(len(lost)), k] = minors[np.arange(len(lost)), k]
            e[lost], d[lost] = axis, np.abs(axis).sum(axis=1).astype(np.int8)
        ok = d != 0
        e = e[ok] * d[ok, None]
        yield AnchorBatch(anchors[ok], a1[ok], a2[ok], e, anchors[~ok])


# ---------------------------------------------------------------- exact anchor pass


@dataclass
class PassResult:
    """What the anchor passes found: the ranks of reported triples, two-finger pairs (rows
    of contacts), and the Case-(b) candidates (triple ranks and pairs)."""

    found: RankSet | None
    pairs: list = field(default_factory=list)
    cand_ranks: list = field(default_factory=list)
    cand_pairs: list = field(default_factory=list)
    degenerate: list = field(default_factory=list)
    exact_checks: int = 0
    exact_seconds: float = 0.0  # time in the exact stages (signs past the float filter)
    signs: np.ndarray | None = None  # (n, 2n) int8 exact signs [a1 a2 v] (Case (b) only)
    cone: np.ndarray | None = None  # (n,) id of each contact's pair of edge forces
    # (n, n) uint8 side bits of contact k's wrenches against anchor j's plane (row j, set
    # by j's pass; 3 = "both sides" for anchors without a plane or not yet passed)
    sidebits: np.ndarray | None = None


def exact_key_order(
    flat: np.ndarray, batch: AnchorBatch, sign: np.ndarray, keyed, lo, hi, is_y: bool, res
) -> tuple[np.ndarray, np.ndarray]:
    """Every anchor row's points in exact order of their X (or Y) keys, ties marked.

    The enclosures order every pair of points whose intervals are disjoint; only the
    connected runs of overlapping intervals are sorted by the exact key comparison
    (``predicates.sort_by_exact_key``), O(g log g) signs per run of g points. Returns
    (order, tie): flat indices ``row * m + column``, row by row, keyed points first in
    increasing key; tie[p] is True where the key of order[p] equals that of order[p - 1].
    """
    order, starts, ends = overlap_runs(keyed, lo, hi)
    if len(starts) == 0:  # every enclosure apart: the order is proven, no tie
        return order, np.zeros(len(order), dtype=bool)
    rows, m = sign.shape
    row_of = order[starts] // m
    fixed = 2 * batch.anchors[row_of] + (0 if is_y else 1)  # a1 for Y, a2 for X
    t0 = time.perf_counter()
    order, tie, checks = sort_by_exact_key(
        flat, order, starts, ends, fixed, sign.reshape(-1), 1 if is_y else -1
    )
    res.exact_seconds += time.perf_counter() - t0
    res.exact_checks += checks
    return order, tie


def _tie_candidates(order, tie, batch, m, res, index) -> None:
    """Case-(b) candidates of exactly equal X (or Y) keys in a batch of anchor rows.

    order, tie: the rows' exact key order and its ties (:func:`exact_key_order`); a run
    of ties is a class of equal keys. A pair (u, v) of a class of anchor j is a dependent
    triple {a2, u, v} (or {a1, u, v}). It is taken in the pass of the largest of the
    three contacts only: if u, v belong to contacts k, l < j, the same dependence shows in
    the passes of k and l (there a2 of j and v have equal keys, or one of them lies on the
    anchor's plane, a two-finger candidate). So class members of contacts above j are
    dropped, and pairs from one contact k ({j, k} is the plane event of k's pass).
    The candidate {j, k, l} is kept only if it can be force closure: for each of its
    three contacts with a fan plane the other four wrenches take both sides of it (the
    exact side signs of the three passes, all done by now), and its three contacts do
    not share one pair of edge forces (contacts on one straight edge: six forces of two
    values cannot positively span the plane). Candidates already marked in the found
    bitmap are dropped on the way (found candidates are dropped at the end anyway).
    """
    seen, bits = res.found.bitmap()
    ranks = _class_triples(
        order,
        tie,
        batch.anchors,
        m,
        res.sidebits,
        res.cone,
        seen if bits else np.zeros(0, dtype=np.uint8),
        bits,
        index.first,
        index.second,
    )
    if len(ranks):
        res.cand_ranks.append(ranks)


@kernel()
def _class_triples(order, tie, anchors, m, sidebits, cone, seen, bits, first, second):
    """The kept candidate ranks of the pairs within each class (see :func:`_tie_candidates`).

    Members sharing the anchor's pair of edge forces come first in each class, so their
    pairs among themselves (never kept) are skipped without being visited."""
    out = np.empty(1024, np.int64)
    count = 0
    mem = np.empty(m, np.int64)
    total = order.shape[0]
    p = 0
    while p < total:
        q = p + 1
        while q < total and tie[q]:
            q += 1
        if q - p < 2:
            p = q
            continue
        r = order[p] // m
        a = anchors[r]
        g = 0  # members below a sharing a's edge forces, then the others
        for t in range(p, q):
            k = (order[t] - r * m) >> 1
            if k < a and cone[k] == cone[a]:
                mem[g] = k
                g += 1
        same = g
        for t in range(p, q):
            k = (order[t] - r * m) >> 1
            if k < a and cone[k] != cone[a]:
                mem[g] = k
                g += 1
        for s in range(g):
            ku = mem[s]
            for t in range(max(s + 1, same), g):
                kv = mem[t]
                if ku == kv:
                    continue
                if (sidebits[a, ku] | sidebits[a, kv]) != 3:
                    continue
                if (sidebits[ku, a] | sidebits[ku, kv]) != 3:
                    continue
                if (sidebits[kv, a] | sidebits[kv, ku]) != 3:
                    continue
                lo, mid = min(ku, kv), max(ku, kv)
                rank = first[lo] + second[mid] + a  # a is the largest of the three
                if bits == 1 and seen[rank] != 0:
                    continue
                if bits == 2 and (seen[rank >> 3] >> (rank & 7)) & 1:
                    continue
                if count == out.shape[0]:
                    grown = np.empty(2 * count, np.int64)
                    grown[:count] = out
                    out = grown
                out[count] = rank
                count += 1
        p = q
    return out[:count]


def exact_anchor_pass(
    w: np.ndarray, batch: AnchorBatch, res: PassResult, index: TripleIndex, case_b: bool
) -> None:
    """Lemma 5.5 for a batch of anchors, every sign exact; optionally the Case-(b) events.

    Each point carries certified enclosures of its keys X and Y; they order the points
    except inside runs of overlapping enclosures, which are sorted by exact signs. On
    these exact orders (ties marked) the pairs with X(b) < X(c) and Y(b) < Y(c) are one
    compiled dominance query, and the classes of equal keys are the Case-(b) key ties.
    """
    flat = w.reshape(-1, 3)
    rows, m = len(batch.anchors), len(flat)
    if case_b:
        res.degenerate.append(batch.degenerate)
    if rows == 0:
        return
    # side = [a1 a2 v], X numerator [v a2 e], Y numerator [a1 v e] (= [a2 e v], [e a1 v]).
    side, side_err = orient3d_rows_bound(batch.a1, batch.a2, flat)
    nx, nx_err = orient3d_rows_bound(batch.a2, batch.e, flat)
    ny, ny_err = orient3d_rows_bound(batch.e, batch.a1, flat)
    own = (np.arange(m)[None, :] >> 1) == batch.anchors[:, None]
    sign = np.sign(side).astype(np.int8)
    unsure = ~(np.abs(side) > side_err) & ~own
    if unsure.any():
        t0 = time.perf_counter()
        r, c = np.nonzero(unsure)
        sign[r, c] = exact_orient3d(batch.a1[r], batch.a2[r], flat[c])
        res.exact_seconds += time.perf_counter() - t0
        res.exact_checks += len(r)
    sign[own] = 0
    (x_lo, y_lo), (x_hi, y_hi) = enclosure_keys(
        *quotient_interval(np.stack([nx, ny]), np.stack([nx_err, ny_err]), side, side_err)
    )
    keyed = sign != 0
    ox, tie_x = exact_key_order(flat, batch, sign, keyed, x_lo, x_hi, False, res)
    oy, tie_y = exact_key_order(flat, batch, sign, keyed, y_lo, y_hi, True, res)

    # Pairs X(b) < X(c) and Y(b) < Y(c): triple ranks marked in the rank set (or returned
    # while it holds arrays), two-finger pairs returned.
    found, flat_sign, row = res.found, sign.reshape(-1), 0
    while row < rows:
        seen, bits = found.bitmap()
        ranks, pairs, reports, row = dominance_triples(
            ox,
            tie_x,
            oy,
            tie_y,
            flat_sign,
            batch.anchors,
            index,
            seen,
            bits,
            row,
            found.room(),
        )
        found.add(ranks, reports)
        if len(pairs):
            res.pairs.append(pairs)

    if not case_b:
        return
    res.signs[batch.anchors] = sign
    # Per (anchor j, contact k): bit 0 if a wrench of k lies above j's plane, bit 1 below.
    above = (sign[:, 0::2] > 0) | (sign[:, 1::2] > 0)
    below = (sign[:, 0::2] < 0) | (sign[:, 1::2] < 0)
    res.sidebits[batch.anchors] = above.astype(np.uint8) | (below.astype(np.uint8) << 1)
    for order, tie in ((ox, tie_x), (oy, tie_y)):
        if tie.any():
            _tie_candidates(order, tie, batch, m, res, index)
    zero = (sign == 0) & ~own
    if zero.any():  # v in the anchor's fan plane: dependent {a1, a2, v}
        r, c = np.nonzero(zero)
        res.cand_pairs.append(np.stack([batch.anchors[r], c >> 1], axis=1))


def splits_every_anchor(signs: np.ndarray, tri: np.ndarray, degenerate: np.ndarray) -> np.ndarray:
    """Exact necessary condition for force closure of contact triples tri (K, 3).

    For each contact j of a triple with a fan plane (a1 x a2 != 0: j not in degenerate),
    the four wrenches of the other two contacts must take both signs of [a1 a2 v]
    (signs: (n, 2n) exact signs from the anchor passes); otherwise all six wrenches lie
    in a closed half-space ([a1 a2 .] >= 0 or <= 0) and cannot positively span R^3.
    """
    has_plane = np.ones(len(signs), dtype=bool)
    has_plane[degenerate] = False
    keep = np.ones(len(tri), dtype=bool)
    for t in range(3):
        j = tri[:, t]
        o = np.delete(tri, t, axis=1)
        s = signs[j[:, None], np.concatenate([2 * o, 2 * o + 1], axis=1)]  # (K, 4)
        keep &= ((s > 0).any(axis=1) & (s < 0).any(axis=1)) | ~has_plane[j]
    return keep


def _cat(parts: list, width: int | None = None) -> np.ndarray:
    parts = [p for p in parts if len(p)]
    if not parts:
        return np.zeros((0, width) if width else 0, dtype=np.int64)
    return np.concatenate(parts).astype(np.int64)


@dataclass
class Enumerated:
    """What :func:`enumerate_findfg` found: the triple ranks (a RankSet), pairs and stats."""

    index: TripleIndex
    found: RankSet
    pairs: np.ndarray
    stats: dict


def enumerate_findfg(
    fans: Fans, case_b: bool = True, batch_points: int = _BATCH_POINTS
) -> Enumerated:
    """The anchor passes, two-finger pairs and Case (b): every force-closure triple's rank.

    The ranks stay in their deduplicating RankSet (a bitmap once many), so callers can
    turn them into triples all at once (:func:`findfg`) or chunk by chunk (:func:`iter_findfg`).
    The wrenches are first scaled by one power of two to a largest component in [1/2, 1)
    (exact, no sign changes; :mod:`fcgrasp.scaling`), which keeps the float filters'
    error bounds valid at every magnitude; a set whose range forbids it is refused.
    """
    w = normalised(np.asarray(fans.wrenches, dtype=np.float64), "fans.wrenches")
    n = len(w)
    t0 = time.perf_counter()
    index = TripleIndex(max(n, 0))
    res = PassResult(RankSet(index.total))
    if case_b:
        res.signs = np.zeros((n, 2 * n), dtype=np.int8)
        forces = w[:, :, :2].reshape(n, 4) + 0.0  # + 0.0: -0.0 and 0.0 are one force
        res.cone = np.unique(forces, axis=0, return_inverse=True)[1].reshape(-1)
        res.sidebits = np.full((n, n), 3, dtype=np.uint8)
    if n >= 3:
        with progress(n, "findfg" if case_b else "findfg-no-case-b", unit="anchor") as bar:
            for batch in anchor_batches(w, batch_points):
                exact_anchor_pass(w, batch, res, index, case_b)
                bar.update(len(batch.anchors) + len(batch.degenerate))
    t1 = time.perf_counter()
    pairs = _cat(res.pairs, 2)
    pairs = unique_pairs(pairs[:, 0], pairs[:, 1], n) if len(pairs) else pairs
    found = res.found
    for s in range(0, len(pairs), _PAIR_CHUNK):
        chunk = pairs[s : s + _PAIR_CHUNK]
        seen, bits = found.bitmap()
        if bits:
            found.add(_NO_RANKS, index.mark_with_pair(chunk, seen, bits))
        else:
            found.add(index.with_pair(chunk))
    reported = found.added
    t2 = time.perf_counter()
    touched = tested = exclusive = 0
    if case_b and n >= 3:
        cp = _cat(res.cand_pairs, 2)
        cp = unique_pairs(cp[:, 0], cp[:, 1], n) if len(cp) else cp
        deg = _cat(res.degenerate)
        deg_pairs = np.stack(
            [np.repeat(deg, n), np.tile(np.arange(n, dtype=np.int64), len(deg))], axis=1
        )
        deg_pairs = deg_pairs[deg_pairs[:, 0] != deg_pairs[:, 1]]
        cands = RankSet(index.total)
        cands.add(_cat(res.cand_ranks))
        both = np.concatenate([cp, deg_pairs])
        for s in range(0, len(both), _PAIR_CHUNK):
            cands.add(index.with_pair(both[s : s + _PAIR_CHUNK]))
        cand = cands.sorted()
        del cands
        cand = cand[~found.contains(cand)]
        touched = len(cand)
        tri = index.unrank(cand)
        keep = splits_every_anchor(res.signs, tri, deg)
        cand, tri = cand[keep], tri[keep]
        tested = len(cand)
        if tested:
            fc = exact_force_closure(w, tri)
            exclusive = int(fc.sum())
            found.add(cand[fc].astype(index.dtype))
    t3 = time.perf_counter()
    stats = {
        "method": "findfg" if case_b else "findfg-no-case-b",
        "found": int(reported),
        "unique": len(found),
        "two_finger_pairs": int(len(pairs)),
        "exact_checks": int(res.exact_checks),
        "seconds_exact": float(res.exact_seconds),
        "case_b_candidates": int(touched),
        "case_b_tested": int(tested),
        "case_b_exclusive": int(exclusive),
        "dedup_bytes": int(found.seen.nbytes if found.seen is not None else found.size * 8),
        "seconds_anchor_passes": t1 - t0,
        "seconds_dedup": t2 - t1,
        "seconds_case_b": t3 - t2,
    }
    stats["seconds"] = time.perf_counter() - t0
    return Enumerated(index, found, pairs, stats)


def findfg(fans: Fans, case_b: bool = True, batch_points: PositiveInt = _BATCH_POINTS) -> Grasps:
    """Every force-closure triple of ``fans`` (exact); ``case_b=False`` gives Lemma 5.5 only.

    batch_points: (anchor, wrench) points processed together; bounds the working memory.
    The triples are written chunk by chunk into one array of the compact index dtype.
    """
    t0 = time.perf_counter()
    e = enumerate_findfg(fans, case_b, batch_points)
    n = len(fans)
    triples = np.empty((e.stats["unique"], 3), dtype=index_dtype(max(n, 1)))
    at = 0
    for ranks in e.found.chunks(_UNRANK_CHUNK):
        triples[at : at + len(ranks)] = e.index.unrank(ranks, triples.dtype)
        at += len(ranks)
    e.found = None  # free the bitmap before the result is built
    stats = {**e.stats, "seconds": time.perf_counter() - t0}
    return Grasps(triples, n=n, pairs=e.pairs, stats=stats, proven=True)


def iter_findfg(
    fans: Fans, chunk: int = 1 << 20, case_b: bool = True, batch_points: int = _BATCH_POINTS
) -> Iterator[Grasps]:
    """:func:`findfg`'s triples as lexicographic chunks of at most about ``chunk`` rows.

    The enumeration runs to its end before the first chunk (every chunk carries the same
    stats, whose "unique" is the whole count K); then only the deduplication bitmap and one
    chunk are held, never all K triples.
    """
    e = enumerate_findfg(fans, case_b, batch_points)
    dtype = index_dtype(max(len(fans), 1))
    for ranks in e.found.chunks(max(1, int(chunk))):
        tri = e.index.unrank(ranks, dtype)
        yield Grasps(tri, n=len(fans), pairs=e.pairs, stats=e.stats, proven=True)


def _findfg_memory(n: int, case_b: bool = True, batch_points: int = _BATCH_POINTS) -> int:
    """Bytes findfg needs whatever it finds: the triple bitmap (one byte per triple, used once
    more than 1/32 of the triples are reported, as force closure typically is) and Case (b)'s
    (n, 2n) int8 sign and (n, n) side tables; the batch arrays are bounded by
    ``batch_points``."""
    return n * (n - 1) * (n - 2) // 6 + (3 * n * n if case_b else 0) + 1000 * batch_points


findfg.memory_estimate = _findfg_memory  # read by fcgrasp._budget


def findfg_no_case_b(fans: Fans) -> Grasps:
    """Lemma 5.5 only: exactly the triples holding a positively spanning four-wrench subset."""
    return findfg(fans, case_b=False)


findfg_no_case_b.memory_estimate = lambda n: _findfg_memory(n, case_b=False)


def iter_findfg_no_case_b(fans: Fans, chunk: int = 1 << 20) -> Iterator[Grasps]:
    """:func:`findfg_no_case_b` in chunks (see :func:`iter_findfg`)."""
    return iter_findfg(fans, chunk, case_b=False)


findfg.chunks = iter_findfg  # type: ignore[attr-defined]
findfg_no_case_b.chunks = iter_findfg_no_case_b  # type: ignore[attr-defined]


# ---------------------------------------------------------------- dense float baseline


def dense_float(fans: Fans) -> Grasps:
    """Benchmark baseline, NOT exact: float keys, all (positive, negative) pairs per anchor.

    Float signs and float key comparisons decide everything (no error bounds, no Case (b)),
    so near-degenerate inputs may gain or lose triples; compare speed, not sets.
    """
    w = np.asarray(fans.wrenches, dtype=np.float64)
    n = len(w)
    t0 = time.perf_counter()
    index = TripleIndex(n)
    flat = w.reshape(-1, 3)
    ranks, pairs = [], []
    for j in range(n if n >= 3 else 0):
        a1, a2 = w[j, 0], w[j, 1]
        e = np.cross(a1, a2)
        others = np.flatnonzero(np.arange(2 * n) // 2 != j)
        v = flat[others]
        side = v @ e  # [a1 a2 v] = (a1 x a2) . v
        pos, neg = side > 0, side < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            x = v @ np.cross(a2, e) / side  # [v a2 e] = v . (a2 x e)
            y = v @ np.cross(e, a1) / side  # [a1 v e] = v . (e x a1)
        ib, ic = np.nonzero(
            (x[pos][:, None] < x[neg][None, :]) & (y[pos][:, None] < y[neg][None, :])
        )
        kb, kc = others[pos][ib] // 2, others[neg][ic] // 2
        two = kb == kc
        pairs.append(np.stack([np.full(int(two.sum()), j), kb[two]], axis=1))
        ranks.append(index.rank(np.full(int((~two).sum()), j), kb[~two], kc[~two]))
    pairs = _cat(pairs, 2)
    pairs = unique_pairs(pairs[:, 0], pairs[:, 1], n) if len(pairs) else pairs
    reported = np.concatenate([_cat(ranks), index.with_pair(pairs)])
    seen = np.zeros(index.total, dtype=bool)
    seen[reported] = True
    triples = index.unrank(np.flatnonzero(seen))
    stats = {
        "method": "dense-float",
        "found": int(len(reported)),
        "unique": int(len(triples)),
        "two_finger_pairs": int(len(pairs)),
        "seconds": time.perf_counter() - t0,
    }
    return Grasps(triples, n=n, pairs=pairs, stats=stats)


@hookimpl
def register_enumerators(register):
    register("findfg", findfg, "FINDFG with Case (b): exact, output-sensitive (default)")
    register(
        "findfg-no-case-b",
        findfg_no_case_b,
        "FINDFG anchor passes only (Lemma 5.5): may miss degenerate grasps",
    )
    register(
        "dense-float",
        dense_float,
        "benchmark baseline, NOT exact: dense float anchor passes, bitmap dedup",
    )
