"""The bruteforce enumerator and its triple generator."""

from __future__ import annotations

from itertools import combinations

import fcgrasp
import numpy as np
from fcgrasp.testing import lattice_square
from fcgrasp.triples import triples_in_chunks


def test_triples_in_chunks_is_every_triple_in_order() -> None:
    for n, chunk in [(3, 1), (7, 5), (12, 1000), (20, 37)]:
        got = np.concatenate(list(triples_in_chunks(n, chunk)))
        assert got.tolist() == [list(t) for t in combinations(range(n), 3)]
    assert list(triples_in_chunks(2)) == []


def test_bruteforce_equals_exact_over_all_triples(star_fans: fcgrasp.Fans) -> None:
    g = fcgrasp.enumerate_grasps(star_fans, "bruteforce", tester="exact", chunk=997)
    every = np.array(list(combinations(range(len(star_fans)), 3)))
    want = every[fcgrasp.test_grasps(star_fans, every)]
    assert np.array_equal(g.triples, want)
    assert g.stats["tested"] == len(every) and g.stats["unique"] == len(want) > 0


def test_bruteforce_on_a_degenerate_lattice_square() -> None:
    p, n = lattice_square(5)
    fans = fcgrasp.build_fans(p, n, "1/1")
    g = fcgrasp.enumerate_grasps(fans, "bruteforce")
    assert 0 < len(g) < len(p) * (len(p) - 1) * (len(p) - 2) // 6
