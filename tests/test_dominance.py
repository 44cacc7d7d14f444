"""Batched dominance-pair, interval-overlap and overlap-group reporting against brute force."""

from __future__ import annotations

import numpy as np
from fcgrasp_builtin.findfg.dominance import dominance_pairs, interval_overlaps, overlap_groups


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


def test_overlaps_and_groups_match_brute_force() -> None:
    rng = np.random.default_rng(1)
    rows, m = 4, 30
    lo = rng.integers(0, 100, size=(rows, m))
    hi = lo + rng.integers(0, 6, size=(rows, m))
    keep = rng.random((rows, m)) < 0.8
    u, v = interval_overlaps(keep, lo, hi)
    got = {tuple(sorted(p)) for p in zip(u.tolist(), v.tolist(), strict=True)}
    fl, fh, fk = lo.reshape(-1), hi.reshape(-1), keep.reshape(-1)
    want = {
        (r * m + i, r * m + j)
        for r in range(rows)
        for i in range(m)
        for j in range(i + 1, m)
        if fk[r * m + i]
        and fk[r * m + j]
        and fl[r * m + i] <= fh[r * m + j]
        and fl[r * m + j] <= fh[r * m + i]
    }
    assert got == want and len(u) == len(want)
    pts, grp = overlap_groups(keep, lo, hi)
    label = dict(zip(pts.tolist(), grp.tolist(), strict=True))
    for a, b in want:  # overlapping points share a group
        assert label[a] == label[b]
    assert np.all(np.diff(grp) >= 0)
