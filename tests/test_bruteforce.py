"""The bruteforce enumerator and its triple generator."""

from __future__ import annotations

from itertools import combinations

import fcgrasp
import numpy as np
from fcgrasp.testing import lattice_square
from fcgrasp.triples import triples_in_chunks
from rational_oracle import positively_spans_by_lp


def test_triples_in_chunks_is_every_triple_in_order() -> None:
    for n, chunk in [(3, 1), (7, 5), (12, 1000), (20, 37)]:
        got = np.concatenate(list(triples_in_chunks(n, chunk)))
        assert got.tolist() == [list(t) for t in combinations(range(n), 3)]
    assert list(triples_in_chunks(2)) == []


def test_bruteforce_equals_findfg_and_an_independent_exact_lp(star_fans: fcgrasp.Fans) -> None:
    """bruteforce (every triple through the oracle) against FINDFG, a different algorithm,
    on all triples, and against the rational LP of tests/rational_oracle.py on a sample."""
    g = fcgrasp.enumerate_grasps(star_fans, "bruteforce", tester="exact", chunk=997)
    every = np.array(list(combinations(range(len(star_fans)), 3)))
    assert g.stats["tested"] == len(every)
    assert np.array_equal(g.triples, fcgrasp.enumerate_grasps(star_fans, "findfg").triples)
    assert 0 < len(g) < len(every)
    rng = np.random.default_rng(3)
    sample = every[rng.choice(len(every), size=300, replace=False)]
    found = {tuple(t) for t in g.triples.tolist()}
    w = star_fans.wrenches
    for t in sample:
        assert (tuple(t.tolist()) in found) == positively_spans_by_lp(w[t].reshape(6, 3)), t


def test_bruteforce_on_a_degenerate_lattice_square() -> None:
    p, n = lattice_square(5)
    fans = fcgrasp.build_fans(p, n, "1/1")
    g = fcgrasp.enumerate_grasps(fans, "bruteforce")
    assert 0 < len(g) < len(p) * (len(p) - 1) * (len(p) - 2) // 6
