"""FINDFG's anchor passes: frames, exact sides and key orders, dominance, Case (b) events.

A batch of anchors is a grid of (anchor, wrench) points (docs/findfg.md section 1): the
sides ``[a1 a2 v]`` decided exactly, the keys X and Y as proven enclosures, their exact
orders (runs of overlapping enclosures sorted by exact signs), then one compiled
dominance call marks the batch's triples in the found bitmap. With Case (b) the pass
also records what section 2 needs: exact side signs, classes of equal keys, plane events.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from fcgrasp.api import TripleIndex, normalised_rows
from fcgrasp.predicates import (
    enclosure_keys,
    exact_orient3d,
    orient2d,
    orient3d,
    orient3d_rows_bound,
    quotient_interval,
    sort_by_exact_key,
)

from .case_b import tie_candidates
from .dominance import dominance_triples, overlap_runs
from .rankset import RankSet

__all__ = ["AnchorBatch", "PassResult", "anchor_batches", "exact_anchor_pass", "exact_key_order"]

# Points (anchor, wrench) per batch: bounds the working memory of one batch; smaller
# batches fault fewer fresh pages per call, much smaller ones pay the per-call overhead.
BATCH_POINTS = 1 << 15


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


def anchor_batches(w: np.ndarray, batch_points: int = BATCH_POINTS):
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

    found: RankSet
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

    # Pairs X(b) < X(c) and Y(b) < Y(c): triple ranks marked in the found bitmap,
    # two-finger pairs returned.
    pairs, reports = dominance_triples(
        ox, tie_x, oy, tie_y, sign.reshape(-1), batch.anchors, index, res.found.seen
    )
    res.found.added += reports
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
            tie_candidates(order, tie, batch, m, res, index)
    zero = (sign == 0) & ~own
    if zero.any():  # v in the anchor's fan plane: dependent {a1, a2, v}
        r, c = np.nonzero(zero)
        res.cand_pairs.append(np.stack([batch.anchors[r], c >> 1], axis=1))
