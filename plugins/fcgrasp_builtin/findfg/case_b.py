"""FINDFG's Case (b) (docs/algorithm.md section 4): the dependent wrench triples Lemma 5.5
misses, collected during the anchor passes and decided exactly at the end.

During a pass (:func:`tie_candidates`): the pairs of each class of exactly equal keys,
pruned by the exact side signs. After all passes (:func:`case_b_grasps`): those, the
plane events ({j, k, *} with a wrench of k on j's fan plane) and the anchors without a
plane ({j, *, *}), minus what was found, filtered by :func:`splits_every_anchor` and
decided by the exact oracle. See docs/findfg.md section 2.
"""

from __future__ import annotations

import numpy as np
from fcgrasp.api import TripleIndex, exact_force_closure, kernel

from .rankset import RankSet, concat, unique_pairs

__all__ = ["case_b_grasps", "splits_every_anchor", "tie_candidates"]

# Pairs expanded to candidate triples at once (each gives n - 2 ranks).
PAIR_CHUNK = 1 << 12


def tie_candidates(order, tie, batch, m, res, index) -> None:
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
    ranks = _class_triples(
        order,
        tie,
        batch.anchors,
        m,
        res.sidebits,
        res.cone,
        res.found.seen,
        1,
        index.first,
        index.second,
    )
    if len(ranks):
        res.cand_ranks.append(ranks)


# the one argument type the enumerator passes (its own writable arrays): compiled for exactly
# that, no other specialisation (issue 22)
_CLASS_TRIPLES_SIGNATURE = (
    "int64[::1](int64[::1], boolean[::1], int64[::1], int64, uint8[:, ::1], int64[::1], "
    "uint64[::1], int64, int64[::1], int64[::1])"
)


@kernel(_CLASS_TRIPLES_SIGNATURE)
def _class_triples(order, tie, anchors, m, sidebits, cone, seen, bits, first, second):
    """The kept candidate ranks of the pairs within each class (see :func:`tie_candidates`);
    with ``bits`` nonzero, those already marked in the found bitmap ``seen`` (uint64
    words) are dropped.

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
                if bits and (seen[rank >> 6] >> np.uint64(rank & 63)) & np.uint64(1):
                    continue
                if count == out.shape[0]:
                    grown = np.empty(2 * count, np.int64)
                    grown[:count] = out
                    out = grown
                out[count] = rank
                count += 1
        p = q
    return out[:count]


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


def case_b_grasps(w: np.ndarray, index: TripleIndex, res, found: RankSet) -> tuple[int, int, int]:
    """Decide the Case-(b) candidates of the passes ``res`` and add the force-closure ones
    to ``found``. Returns (candidates not found by the passes, tested by the oracle after
    the necessary condition, force closure: the Case-(b)-exclusive grasps)."""
    n = index.n
    cp = concat(res.cand_pairs, 2)
    cp = unique_pairs(cp[:, 0], cp[:, 1], n) if len(cp) else cp
    deg = concat(res.degenerate)
    deg_pairs = np.stack(
        [np.repeat(deg, n), np.tile(np.arange(n, dtype=np.int64), len(deg))], axis=1
    )
    deg_pairs = deg_pairs[deg_pairs[:, 0] != deg_pairs[:, 1]]
    cands = RankSet(index.total, dense=False)
    cands.add(concat(res.cand_ranks))
    both = np.concatenate([cp, deg_pairs])
    for s in range(0, len(both), PAIR_CHUNK):
        cands.add(index.with_pair(both[s : s + PAIR_CHUNK]))
    cand = cands.sorted()
    del cands
    cand = cand[~found.contains(cand)]
    touched = len(cand)
    tri = index.unrank(cand)
    keep = splits_every_anchor(res.signs, tri, deg)
    cand, tri = cand[keep], tri[keep]
    tested = len(cand)
    exclusive = 0
    if tested:
        fc = exact_force_closure(w, tri)
        exclusive = int(fc.sum())
        found.add(cand[fc])
    return touched, tested, exclusive
