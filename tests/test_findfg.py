"""FINDFG against the exact brute force: generic curved objects, degenerate lattice polygons,
random small-integer fans (every kind of dependent wrench triple), edge cases."""

from __future__ import annotations

from itertools import combinations

import fcgrasp
import numpy as np
import pytest
from fcgrasp.api import build_fans_for
from fcgrasp.closure import positively_spans
from fcgrasp.testing import (
    lattice_polygon_contacts,
    lattice_square,
    random_lattice_polygon,
    star_contacts,
)
from fcgrasp.triples import TripleIndex
from fcgrasp_builtin.findfg import enumerators as E
from fcgrasp_builtin.findfg.case_b import _class_triples
from fcgrasp_builtin.samplers import uniform
from fcgrasp_builtin.shapes.curves import ellipse

LATTICE_FRICTIONS = ["1120/6351", "11/60", "1/2", "1/1"]


def rows(g: fcgrasp.Grasps) -> set[tuple[int, int, int]]:
    return set(map(tuple, g.triples.tolist()))


def two_finger_pairs(fans: fcgrasp.Fans) -> np.ndarray:
    """Oracle: pairs whose four edge wrenches positively span R^3."""
    n = len(fans)
    pairs = np.array(list(combinations(range(n), 2)), dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return pairs
    ok = positively_spans(fans.wrenches[pairs].reshape(-1, 4, 3))
    return pairs[ok]


def check(fans: fcgrasp.Fans) -> tuple[fcgrasp.Grasps, fcgrasp.Grasps]:
    """findfg equals bruteforce+exact; findfg-no-case-b misses exactly the exclusives."""
    want = fcgrasp.enumerate_grasps(fans, "bruteforce", tester="exact")
    got = fcgrasp.enumerate_grasps(fans, "findfg")
    assert np.array_equal(got.triples, want.triples)
    plain = fcgrasp.enumerate_grasps(fans, "findfg-no-case-b")
    missed = rows(got) - rows(plain)
    assert rows(plain) <= rows(got)
    assert len(missed) == got.stats["case_b_exclusive"]
    assert np.array_equal(got.pairs, two_finger_pairs(fans))
    assert np.array_equal(plain.pairs, got.pairs)
    return got, plain


@pytest.mark.parametrize(
    "n,a,k,seed,mu",
    [(60, 0.25, 3, 0, 0.2), (50, 0.06, 4, 1, 0.5), (60, 0.3, 5, 2, 0.05), (45, 0.1, 2, 3, "1/3")],
)
def test_generic_stars(n: int, a: float, k: int, seed: int, mu) -> None:
    p, nrm = star_contacts(n, a, k, seed)
    got, plain = check(fcgrasp.build_fans(p, nrm, mu))
    assert len(got) > 0
    # Generic: no dependent wrench triple, so Case (b) adds nothing.
    assert got.stats["case_b_exclusive"] == 0


@pytest.mark.parametrize("n,friction", [(60, "1120/6351"), (40, 0.3), (57, 0.02)])
def test_ellipses(n: int, friction) -> None:
    fans = build_fans_for(uniform(ellipse(1.0, 0.6), n), friction)
    got, _ = check(fans)
    assert len(got) > 0
    dense = fcgrasp.enumerate_grasps(fans, "dense-float")  # float baseline, fine here
    assert np.array_equal(dense.triples, got.triples)


POLYGONS = {
    "square8": np.array([[0, 0], [8, 0], [8, 8], [0, 8]]),
    "rect": np.array([[0, 0], [9, 0], [9, 4], [0, 4]]),
    "octagon": np.array([[2, 0], [5, 0], [7, 2], [7, 5], [5, 7], [2, 7], [0, 5], [0, 2]]),
    "L": np.array([[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]),
    "triangle": np.array([[0, 0], [8, 0], [0, 6]]),
}


@pytest.mark.parametrize("friction", LATTICE_FRICTIONS)
@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_lattice_polygons(name: str, friction: str) -> None:
    p, nrm = lattice_polygon_contacts(POLYGONS[name])
    check(fcgrasp.build_fans(p, nrm, friction))


def test_random_lattice_polygons_meet_case_b_exclusive_grasps() -> None:
    rng = np.random.default_rng(2026)
    exclusive = tested = polygons = 0
    while polygons < 500:
        v = random_lattice_polygon(rng, size=8, max_vertices=6)
        p, nrm = lattice_polygon_contacts(v)
        if len(p) < 3:
            continue
        got, plain = check(fcgrasp.build_fans(p, nrm, LATTICE_FRICTIONS[polygons % 4]))
        exclusive += got.stats["case_b_exclusive"]
        tested += got.stats["case_b_candidates"]
        polygons += 1
    assert exclusive > 0  # the suite meets grasps only Case (b) finds
    assert tested > 0


def test_random_small_integer_fans() -> None:
    # Entries in -2..2: zero wrenches, parallel edges, repeated wrenches, coplanar triples.
    rng = np.random.default_rng(7)
    exclusive = degenerate = 0
    for _ in range(150):
        n = int(rng.integers(3, 9))
        w = rng.integers(-2, 3, size=(n, 2, 3)).astype(np.float64)
        got, _ = check(fcgrasp.Fans(w))
        exclusive += got.stats["case_b_exclusive"]
        degenerate += int(np.any(np.all(np.cross(w[:, 0], w[:, 1]) == 0, axis=1)))
    assert exclusive > 0 and degenerate > 0


def test_degenerate_anchors_alone_in_a_batch() -> None:
    # Parallel (equal) edges: anchors without a fan plane, one anchor per batch.
    rng = np.random.default_rng(8)
    for _ in range(20):
        w = rng.integers(-2, 3, size=(6, 2, 3)).astype(np.float64)
        w[:3, 1] = w[:3, 0] * rng.integers(1, 3, size=(3, 1))  # edges of 0..2 parallel
        fans = fcgrasp.Fans(w)
        want = fcgrasp.enumerate_grasps(fans, "bruteforce")
        got = fcgrasp.enumerate_grasps(fans, "findfg", batch_points=12)
        assert np.array_equal(got.triples, want.triples)


def test_lattice_square_two_finger_pairs() -> None:
    p, nrm = lattice_square(5)
    got, _ = check(fcgrasp.build_fans(p, nrm, "1/2"))
    assert len(got.pairs) > 0
    assert got.stats["two_finger_pairs"] == len(got.pairs)


@pytest.mark.parametrize("n", [0, 1, 2])
def test_fewer_than_three_contacts(n: int) -> None:
    p, nrm = star_contacts(3, 0.2, 3, 0)
    fans = fcgrasp.build_fans(p[:n], nrm[:n], 0.3) if n else fcgrasp.Fans(np.zeros((0, 2, 3)))
    for method in ("findfg", "findfg-no-case-b", "dense-float"):
        g = fcgrasp.enumerate_grasps(fans, method)
        assert g.triples.shape == (0, 3) and g.n == n


def test_duplicate_contacts_and_equal_normals() -> None:
    p, nrm = star_contacts(20, 0.2, 3, 4)
    p = np.concatenate([p, p[:5]])  # five contacts twice
    nrm = np.concatenate([nrm, nrm[:5]])
    nrm[10:14] = nrm[10]  # equal normals at different points
    check(fcgrasp.build_fans(p, nrm, 0.4))
    ps, ns = lattice_square(4)
    check(fcgrasp.build_fans(np.concatenate([ps, ps]), np.concatenate([ns, ns]), "1/1"))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_wrenches_name_the_index(bad: float) -> None:
    w = np.ones((5, 2, 3))
    w[3, 1, 2] = bad
    with pytest.raises(ValueError, match=r"wrenches\[3\]"):
        fcgrasp.enumerate_grasps(fcgrasp.Fans(w), "findfg")


def test_stats_and_default() -> None:
    from fcgrasp.config import default_config

    assert default_config()["closure"]["enumerator"] == "findfg"  # the one default
    p, nrm = lattice_square(6)
    fans = fcgrasp.build_fans(p, nrm, "1/1")
    g = fcgrasp.enumerate_grasps(fans)
    s = g.stats
    assert s["method"] == "findfg" and s["unique"] == len(g)
    assert s["found"] >= s["unique"] - s["case_b_exclusive"]
    # the phase times are parts of the total, measured around the phases that ran
    parts = [s[k] for k in ("seconds_anchor_passes", "seconds_dedup", "seconds_case_b")]
    assert all(0 < t for t in parts) and sum(parts) <= s["seconds"]
    assert s["seconds_exact"] <= s["seconds_anchor_passes"]
    # Small batches give the same answer (the batch loop and its bookkeeping).
    from fcgrasp_builtin.findfg import enumerators as module

    small = module.findfg(fans, batch_points=64)
    assert np.array_equal(small.triples, g.triples)
    assert np.array_equal(small.pairs, g.pairs)


def test_scaled_float_polygons_and_wide_dynamic_range() -> None:
    # Non-integer inputs with exact ties (scaled lattice polygons, float friction) and
    # wrenches spanning 2**-40 .. 2**40: the exact fallback paths of every predicate.
    rng = np.random.default_rng(11)
    for t in range(40):
        p, nrm = lattice_polygon_contacts(random_lattice_polygon(rng, size=10, max_vertices=7))
        if len(p) >= 3:
            scale = [0.1, 1 / 3, 1e-3, 1e7][t % 4]
            check(fcgrasp.build_fans(p * scale, nrm * 0.7, [0.5, 1.0, "3/4", 0.2][t % 4]))
    for _ in range(40):
        w = rng.integers(-3, 4, size=(7, 2, 3)) * 2.0 ** rng.integers(-40, 40, size=(7, 2, 1))
        check(fcgrasp.Fans(w))


def _turned(v, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.asarray(v, dtype=np.float64) @ np.array([[c, s], [-s, c]])


STRAIGHT = {
    "rect": [[0, 0], [3, 0], [3, 1], [0, 1]],
    "L": [[0, 0], [2, 0], [2, 0.7], [0.7, 0.7], [0.7, 2], [0, 2]],
    "T": [[0, 0], [3, 0], [3, 0.8], [1.9, 0.8], [1.9, 2.5], [1.1, 2.5], [1.1, 0.8], [0, 0.8]],
    "hexagon": [[np.cos(t), np.sin(t)] for t in np.arange(6) * np.pi / 3],
}


@pytest.mark.parametrize("angle", [0.0, 0.41, 1.3])
@pytest.mark.parametrize("name", sorted(STRAIGHT))
def test_straight_edged_polygons_with_float_coordinates(name: str, angle: float) -> None:
    """Rotated polygons with parallel edges: exact and near ties of every kind (contacts on
    one edge share their edge forces; opposite edges have negated or nearly negated ones)."""
    from fcgrasp.polygon import PolygonShape

    shape = PolygonShape([_turned(STRAIGHT[name], angle)], name=name, source="test")
    for n, friction in [(48, "1120/6351"), (41, 0.3)]:
        fans = build_fans_for(uniform(shape, n), friction)
        got, _ = check(fans)
        assert len(got) > 0
        small = fcgrasp.enumerate_grasps(fans, "findfg", batch_points=3 * 2 * n)  # 16 batches
        assert np.array_equal(small.triples, got.triples)


def test_case_b_with_small_batches_on_random_lattice_polygons() -> None:
    """findfg stays exact with a few anchors per batch: the dominance kernel marks the
    found bitmap batch by batch and Case (b) looks candidates up in it meanwhile."""
    rng = np.random.default_rng(11)
    exclusive = polygons = 0
    while polygons < 120:
        p, nrm = lattice_polygon_contacts(random_lattice_polygon(rng, size=8, max_vertices=6))
        if len(p) < 3:
            continue
        fans = fcgrasp.build_fans(p, nrm, LATTICE_FRICTIONS[polygons % 4])
        want = fcgrasp.enumerate_grasps(fans, "bruteforce", tester="exact")
        got = E.findfg(fans, batch_points=4 * len(p))
        assert np.array_equal(got.triples, want.triples)
        exclusive += got.stats["case_b_exclusive"]
        polygons += 1
    assert exclusive > 0


@pytest.mark.parametrize("bits", [0, 1])
def test_case_b_class_scan_matches_its_rules(bits) -> None:
    """The compiled scan of classes of equal keys against the rules written out plainly:
    pairs of one class, both contacts below the anchor, not all three sharing the edge
    forces, every contact's plane split by the other four wrenches, not found yet."""
    rng = np.random.default_rng(bits)
    n, rows = 30, 6
    m = 2 * n
    index = TripleIndex(n)
    anchors = rng.choice(np.arange(5, n), size=rows, replace=False)
    order = np.concatenate([r * m + rng.permutation(m) for r in range(rows)])
    tie = rng.random(rows * m) < 0.6
    tie[::m] = False  # a class never spans two rows
    sidebits = rng.choice(np.array([1, 2, 3, 3, 3], dtype=np.uint8), size=(n, n))
    cone = rng.integers(0, 4, size=n)
    found = np.sort(rng.choice(index.total, size=index.total // 3, replace=False))
    seen = np.zeros((index.total + 63) // 64, np.uint64)
    np.bitwise_or.at(seen, found >> 6, np.uint64(1) << (found & 63).astype(np.uint64))
    got = _class_triples(
        order,
        tie,
        anchors,
        m,
        sidebits,
        cone,
        seen if bits else seen[:0],
        bits,
        index.first,
        index.second,
    )
    want, known = [], set(found.tolist())
    starts = np.flatnonzero(~tie)
    for p, q in zip(starts, [*starts[1:], len(order)], strict=True):
        r = order[p] // m
        a = int(anchors[r])
        ks = [int(k) for k in (order[p:q] - r * m) >> 1 if k < a]
        for s, ku in enumerate(ks):
            for kv in ks[s + 1 :]:
                if ku == kv or cone[ku] == cone[kv] == cone[a]:
                    continue
                sb = sidebits
                if (sb[a, ku] | sb[a, kv]) != 3 or (sb[ku, a] | sb[ku, kv]) != 3:
                    continue
                if (sb[kv, a] | sb[kv, ku]) != 3:
                    continue
                rank = int(index.rank([a], [ku], [kv])[0])
                if bits and rank in known:
                    continue
                want.append(rank)
    assert sorted(got.tolist()) == sorted(want) and len(want) > 0
