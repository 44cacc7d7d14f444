"""Batched dominance-pair reporting and runs of overlapping intervals against brute force."""

from __future__ import annotations

import numpy as np
from fcgrasp_builtin.findfg.dominance import dominance_pairs, overlap_runs


def test_dominance_pairs_match_brute_force() -> None:
    rng = np.random.default_rng(0)
    for rows, m in [(1, 1), (3, 7), (5, 40), (2, 300)]:
        side = rng.integers(0, 3, size=(rows, m))  # 0 b, 1 c, 2 neither
        is_b, is_c = side == 0, side == 1
        kx = 2 * rng.integers(0, 20, size=(rows, m)) + is_b  # b keys odd, c keys even
        ky = 2 * rng.integers(0, 20, size=(rows, m)) + is_b
        got = set()
        for (b,), (c,) in dominance_pairs(is_b, is_c, kx, ky):
            got |= set(zip(b.tolist(), c.tolist(), strict=True))
        fx, fy = kx.reshape(-1), ky.reshape(-1)
        want = {
            (r * m + i, r * m + j)
            for r in range(rows)
            for i in np.flatnonzero(is_b[r])
            for j in np.flatnonzero(is_c[r])
            if fx[r * m + i] < fx[r * m + j] and fy[r * m + i] < fy[r * m + j]
        }
        assert got == want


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
