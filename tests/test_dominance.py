"""Per-anchor dominance reporting and runs of overlapping intervals against brute force."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from fcgrasp.triples import TripleIndex
from fcgrasp_builtin.findfg.dominance import dominance_triples, overlap_runs


def _exact_order(keys: np.ndarray, rng) -> tuple[np.ndarray, np.ndarray]:
    """Flat ids of each row sorted by key (ties in random order), and the tie marks."""
    rows, m = keys.shape
    order = np.empty(rows * m, dtype=np.int64)
    tie = np.zeros(rows * m, dtype=bool)
    for r in range(rows):
        perm = rng.permutation(m)
        o = perm[np.argsort(keys[r, perm], kind="stable")]
        order[r * m : (r + 1) * m] = r * m + o
        tie[r * m + 1 : (r + 1) * m] = keys[r, o[1:]] == keys[r, o[:-1]]
    return order, tie


@pytest.mark.parametrize("split", [False, True])
def test_dominance_triples_match_brute_force(split) -> None:
    """The triples marked and the two-finger pairs returned (with their repeats) are the
    brute-force dominance pairs; ``split``: the rows in several calls on one bitmap."""
    rng = np.random.default_rng(0)
    for n, rows in [(3, 2), (6, 5), (25, 7), (70, 9), (150, 3)]:
        m = 2 * n
        index = TripleIndex(n)
        anchors = rng.choice(n, size=rows, replace=rows > n)
        sign = rng.integers(-1, 2, size=(rows, m)).astype(np.int8)
        sign[(np.arange(m)[None, :] >> 1) == anchors[:, None]] = 0  # the anchor's own edges
        kx = rng.integers(0, max(2, m // 3), size=(rows, m))  # many ties
        ky = rng.integers(0, max(2, m // 3), size=(rows, m))
        ox, tx = _exact_order(kx, rng)
        oy, ty = _exact_order(ky, rng)
        want_ranks, want_pairs = Counter(), Counter()
        for r in range(rows):
            j = int(anchors[r])
            for b in np.flatnonzero(sign[r] > 0):
                for c in np.flatnonzero(sign[r] < 0):
                    if kx[r, b] < kx[r, c] and ky[r, b] < ky[r, c]:
                        kb, kc = int(b) >> 1, int(c) >> 1
                        if kb == kc:
                            want_pairs[(min(j, kb), max(j, kb))] += 1
                        else:
                            want_ranks[int(index.rank([j], [kb], [kc])[0])] += 1
        seen = np.zeros((index.total + 63) // 64, np.uint64)
        cuts = [0, rows // 2, rows] if split else [0, rows]
        got_pairs, reports = Counter(), 0
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            part = slice(a * m, b * m)
            pairs, rep = dominance_triples(
                ox[part] - a * m,
                tx[part],
                oy[part] - a * m,
                ty[part],
                sign[a:b].reshape(-1),
                anchors[a:b],
                index,
                seen,
            )
            got_pairs.update(map(tuple, pairs.tolist()))
            reports += rep
        marked = np.unpackbits(seen.view(np.uint8), bitorder="little")[: index.total]
        assert set(np.flatnonzero(marked).tolist()) == set(want_ranks)
        assert got_pairs == want_pairs and reports == sum(want_ranks.values())


def test_overlap_runs_match_brute_force() -> None:
    """Runs = connected components (size >= 2) of the overlap graph of kept intervals."""
    rng = np.random.default_rng(1)
    rows, m = 4, 30
    lo = rng.integers(0, 100, size=(rows, m))
    hi = lo + rng.integers(0, 6, size=(rows, m))
    keep = rng.random((rows, m)) < 0.8
    order, starts, ends = overlap_runs(keep, lo, hi)
    fl, fh, fk = lo.reshape(-1), hi.reshape(-1), keep.reshape(-1)
    assert sorted(order.tolist()) == list(range(rows * m))
    label = {}
    for g, (a, b) in enumerate(zip(starts.tolist(), ends.tolist(), strict=True)):
        rows_of = {p // m for p in order[a:b].tolist()}
        assert len(rows_of) == 1 and b - a >= 2
        for p in order[a:b].tolist():
            assert fk[p]
            label[p] = g
    for r in range(rows):
        kept = [r * m + i for i in range(m) if fk[r * m + i]]
        for x in kept:
            for y in kept:
                if x < y and fl[x] <= fh[y] and fl[y] <= fh[x]:  # overlapping: one run
                    assert x in label and label.get(x) == label.get(y)
        # points of different runs (or alone) are ordered: disjoint, increasing positions
        pos = {p: i for i, p in enumerate(order.tolist())}
        for x in kept:
            for y in kept:
                if label.get(x, -x - 1) != label.get(y, -y - 1) and pos[x] < pos[y]:
                    assert fh[x] < fl[y]
