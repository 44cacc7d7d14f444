"""``dense-float``: a benchmark baseline, NOT exact (docs/findfg.md section 6).

The same anchor keys as FINDFG in plain float, every (positive, negative) pair of every
anchor compared densely, bitmap deduplication: what exactness costs is measured against it.
"""

from __future__ import annotations

import time

import numpy as np
from fcgrasp import Fans, Grasps
from fcgrasp.api import TripleIndex

from .rankset import concat, unique_pairs

__all__ = ["dense_float"]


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
    pairs = concat(pairs, 2)
    pairs = unique_pairs(pairs[:, 0], pairs[:, 1], n) if len(pairs) else pairs
    reported = np.concatenate([concat(ranks), index.with_pair(pairs)])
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
