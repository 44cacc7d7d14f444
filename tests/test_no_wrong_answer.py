"""No wrong answer at any scale (issue 29): every component against the independent rational
oracle (tests/rational_oracle.py) on the issue's reproducers and on scale sweeps over
powers of two from 2^-1000 to 2^1000, points and normals separately; the exact key sort
at magnitudes past the expansions' range; the "p/q" rounding warning; and an input that
needs the Case (b) tie-class scan."""

from __future__ import annotations

import warnings
from fractions import Fraction
from itertools import combinations

import fcgrasp
import numpy as np
import pytest
from fcgrasp.errors import InputError, RoundedInputWarning
from fcgrasp.predicates import sort_by_exact_key
from fcgrasp.scaling import normalised, normalised_rows
from fcgrasp_builtin.findfg import anchors
from rational_oracle import positively_spans_rational

TESTERS = ["exact", "nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]


def _rows(w: np.ndarray) -> list[tuple[Fraction, ...]]:
    return [tuple(Fraction(float(x)) for x in r) for r in np.asarray(w).reshape(-1, 3)]


def oracle(fans: fcgrasp.Fans) -> tuple[set, set, set]:
    """(force-closure triples, triples with a spanning four-wrench subset, two-finger pairs)."""
    n = len(fans)
    rows = [_rows(fans.wrenches[i]) for i in range(n)]
    pairs = {
        p for p in combinations(range(n), 2) if positively_spans_rational(rows[p[0]] + rows[p[1]])
    }
    fc, four = set(), set()
    for t in combinations(range(n), 3):
        six = rows[t[0]] + rows[t[1]] + rows[t[2]]
        if positively_spans_rational(six):
            fc.add(t)
            if any(positively_spans_rational(list(s)) for s in combinations(six, 4)):
                four.add(t)
    return fc, four, pairs


def as_set(a: np.ndarray) -> set:
    return {tuple(map(int, r)) for r in a}


def check_enumerators(fans: fcgrasp.Fans) -> None:
    fc, four, pairs = oracle(fans)
    got = fcgrasp.enumerate_grasps(fans, "findfg")
    assert as_set(got.triples) == fc
    assert as_set(got.pairs) == pairs
    plain = fcgrasp.enumerate_grasps(fans, "findfg-no-case-b")
    assert as_set(plain.triples) == four
    assert as_set(plain.pairs) == pairs


def check_testers(fans: fcgrasp.Fans, testers=TESTERS) -> None:
    fc, _, _ = oracle(fans)
    every = np.array(list(combinations(range(len(fans)), 3)), dtype=np.int64)
    for name in testers:
        got = fcgrasp.test_grasps(fans, every, tester=name)
        assert as_set(every[got]) == fc, name


BASE = [[1, 0], [2, 0], [5, 6]], [[0, 1], [0, 1], [0, -1]]
THIN = [[1, 0], [2, 0], [6, 1]], [[0, 1], [0, 1], [-1, 0]]


@pytest.mark.parametrize("scale", [2.0**-560, 2.0**-1000, 2.0**600, 2.0**900])
def test_issue_reproducers_items_1_and_2(scale):
    """Underflow (2^-560: findfg-no-case-b was empty, the pairs missed (0, 2)) and
    overflow (2^600: findfg raised 'to_exact_ints: non-finite value')."""
    fans = fcgrasp.build_fans(BASE[0], np.array(BASE[1]) * scale, "3/4")
    check_enumerators(fans)
    assert as_set(fcgrasp.enumerate_grasps(fans, "findfg").pairs) >= {(0, 2)}


@pytest.mark.parametrize("scale", [1e-10, 2.0**480, 2.0**-700, 1.0])
def test_issue_reproducer_item_3_testers(scale):
    """liu and lp said closure at 1e-10 (not closure), gjk and zw said "not closure" at 2^480."""
    check_testers(fcgrasp.build_fans(THIN[0], np.array(THIN[1]) * scale, "3/4"))


def _base_sets(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        p = rng.integers(-6, 7, size=(5, 2)).astype(float)
        nrm = rng.integers(-3, 4, size=(5, 2)).astype(float)
        if np.all(np.any(nrm != 0, axis=1)):
            out.append((p, nrm))
    return out


SWEEP = list(range(-1000, 1001, 125))


@pytest.mark.parametrize("k", SWEEP)
@pytest.mark.parametrize("what", ["points", "normals"])
def test_scale_sweep_enumerators(k, what):
    """Points (or normals) times 2^k, friction exact and float: findfg, its pairs and
    findfg-no-case-b equal the oracle's sets (or the fans are refused as not finite)."""
    for p, nrm in _base_sets(2, seed=k % 7):
        for fr in ("3/4", 0.5):
            pp, nn = (p * 2.0**k, nrm) if what == "points" else (p, nrm * 2.0**k)
            try:
                fans = fcgrasp.build_fans(pp, nn, fr)
            except InputError as exc:
                assert "not finite" in str(exc)
                continue
            check_enumerators(fans)


@pytest.mark.parametrize("k", SWEEP[::2])
@pytest.mark.parametrize("what", ["points", "normals"])
def test_scale_sweep_testers(k, what):
    """Every tester answers as the oracle, or refuses, at every scale."""
    p, nrm = _base_sets(1, seed=3 + k % 5)[0]
    pp, nn = (p * 2.0**k, nrm) if what == "points" else (p, nrm * 2.0**k)
    try:
        fans = fcgrasp.build_fans(pp, nn, "3/4")
    except InputError:
        return
    fc, _, _ = oracle(fans)
    every = np.array(list(combinations(range(len(fans)), 3)), dtype=np.int64)
    for name in TESTERS:
        try:
            got = fcgrasp.test_grasps(fans, every, tester=name)
        except InputError:
            continue  # a documented refusal (nsc, llc domains)
        assert as_set(every[got]) == fc, name


@pytest.mark.parametrize("shift", [2.0**30, 1e15, 2.0**80])
def test_far_and_coincident_contacts(shift):
    for p, nrm in _base_sets(2, seed=11):
        check_enumerators(fcgrasp.build_fans(p + shift, nrm, "3/4"))
        q = p.copy()
        q[1], q[3] = q[0], q[2]
        check_enumerators(fcgrasp.build_fans(q * shift, nrm, 0.5))


def test_normalised_is_exact_or_refuses():
    w = np.array([[3.0, -(2.0**-1070), 0.0], [2.0**500, 1.0, 5.0]])
    with pytest.raises(InputError, match=r"wrenches: components from .* 2\^1021"):
        normalised(w)
    ok = np.array([[3.0, -(2.0**-600), 0.0], [2.0**400, 1.0, 5.0]])
    s = normalised(ok)
    assert 0.5 <= np.abs(s).max() < 1 and np.array_equal(np.ldexp(s, 401), ok)
    rows, fine = normalised_rows(np.stack([w, ok]))
    assert fine.tolist() == [False, True] and np.array_equal(rows[1], s)
    fans = fcgrasp.Fans(np.array([w.reshape(2, 3)[[0, 1]]] * 3))
    with pytest.raises(InputError, match="fans.wrenches"):
        fcgrasp.enumerate_grasps(fans, "findfg")
    # the testers decide such a set exactly instead of refusing it
    assert fcgrasp.test_grasps(fans, [[0, 1, 2]], tester="gjk").tolist() == [False]


def test_float_filter_counts_underflow_times_the_outer_factor():
    """det = -2^-990 + 2^-985 > 0, but the product b0 c2 = 2^-1080 underflows to 0 and the
    outer factor 2^95 hid that from the filter's absolute 2^-1000: a certain wrong sign."""
    a = np.array([1.0, 2.0**95, 0.0])
    b = np.array([-(2.0**-585), -(2.0**-495), 0.0])
    c = np.array([0.0, 0.0, 2.0**-495])
    assert fcgrasp.predicates.orient3d(a, b, c) == 1
    table = np.stack([a, b, c])
    assert fcgrasp.predicates.orient3d_indexed(table, [0], [1], [2]).tolist() == [1]
    from fcgrasp.predicates import orient3d_rows_bound

    det, err = orient3d_rows_bound(b[None], c[None], a[None])
    assert not abs(det[0, 0]) > err[0, 0]  # not certain: the exact stage decides
    w = np.stack([a, b, c, a + c, b - a, c])[None]
    assert fcgrasp.closure.positively_spans(w)[0] == positively_spans_rational(_rows(w[0]))


def _exact_det(a, b, c) -> int:
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = (map(Fraction, map(float, v)) for v in (a, b, c))
    d = a0 * (b1 * c2 - b2 * c1) + a1 * (b2 * c0 - b0 * c2) + a2 * (b0 * c1 - b1 * c0)
    return (d > 0) - (d < 0)


@pytest.mark.parametrize("scale", [2.0**-560, 2.0**-300, 1.0, 2.0**300])
def test_sort_by_exact_key_ties_are_exact_zeros(scale):
    """FINDFG's X keys against an anchor (a1, a2) sort in exact order, with a tie exactly
    where det[a2 u v] = 0, also where the force parts' products underflow (the structural
    class of force parts parallel to a2's was formed there without the range check)."""
    rng = np.random.default_rng(4)
    table = rng.integers(-3, 4, size=(16, 3)).astype(float)
    table[0], table[1] = [1.0, 0.0, 2.0], [1.0, 1.0, -1.0]  # a1, a2
    table[2:6, :2] = table[1, :2]  # force parts parallel to a2's: one class of equal keys
    table[6:9, 0] = 1.0
    table[6:9, 1] = 1.0 + 2.0**-40
    table[:, :2] *= scale
    side = np.array([_exact_det(table[0], table[1], v) for v in table], dtype=np.int8)
    pts = np.flatnonzero(side != 0)
    order, tie, _ = sort_by_exact_key(table, pts, [0], [len(pts)], [1], side, -1)
    assert sorted(order.tolist()) == pts.tolist()
    for p in range(1, len(order)):
        u, v = order[p - 1], order[p]
        s = -_exact_det(table[1], table[u], table[v]) * side[u] * side[v]
        assert s <= 0
        assert tie[p] == (s == 0)
    assert tie.any()  # the parallel class is there


def test_pq_fans_past_2_53_warn():
    """Integer points near 1e15 with "1/1000": q |x| |n| passes 2^53 and the wrenches are
    rounded; the builder says so. Below that it stays silent (exact integer wrenches)."""
    p = np.array([[1e15, 3.0], [1e15 + 7, -5.0], [1e15 - 3, 2.0]])
    nrm = np.array([[1.0, 1.0], [-1.0, 3.0], [0.0, -1.0]])
    with pytest.warns(RoundedInputWarning, match=r"'1/1000' .* past the 2\^53"):
        fcgrasp.build_fans(p, nrm, "1/1000")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fcgrasp.build_fans(p - [1e15, 0.0], nrm, "1/1000")
        fcgrasp.build_fans(p, nrm, 0.001)  # float mu: rounded by definition, no claim


# Six wrenches, two per "contact", positively spanning R^3 with no positively spanning
# four-wrench subset and no dependent triple holding both edges of one contact (no wrench
# in another contact's fan plane) nor a parallel edge pair: the only dependent triples
# take one edge from each contact (l1 + l2 + l3 = 0, r1 + r2 + l3 = 0, r3 + r2 + l1 = 0).
# Only the tie-class scan (equal X or Y keys) names this triple as a Case (b) candidate.
TIE_ONLY = np.array(
    [
        [[1.0, 0.0, 0.0], [0.5, 0.5, 1.0]],
        [[0.0, 1.0, 0.0], [0.5, 0.5, -1.0]],
        [[-1.0, -1.0, 0.0], [-1.5, -0.5, 1.0]],
    ]
)


def test_case_b_tie_scan_is_needed():
    """The input exists for which the tie-class scan changes the result (issue 29 item 6)."""
    rows = _rows(TIE_ONLY)
    assert positively_spans_rational(rows)
    assert not any(positively_spans_rational(list(s)) for s in combinations(rows, 4))
    # the lemma's other conditions fail: no contact's edges parallel, no wrench of one
    # contact in another's fan plane, so neither the degenerate nor the plane events apply
    for j in range(3):
        assert np.cross(TIE_ONLY[j, 0], TIE_ONLY[j, 1]).any()  # small dyadics: exact
        others = [v for k in range(3) if k != j for v in TIE_ONLY[k]]
        assert all(_exact_det(TIE_ONLY[j, 0], TIE_ONLY[j, 1], v) != 0 for v in others)
    fans = fcgrasp.Fans(TIE_ONLY)
    got = fcgrasp.enumerate_grasps(fans, "findfg")
    assert got.triples.tolist() == [[0, 1, 2]] and got.stats["case_b_exclusive"] == 1
    assert fcgrasp.enumerate_grasps(fans, "findfg-no-case-b").triples.tolist() == []
    # scaled and translated (a shear of the torque axis), the same
    for s in (2.0**-300, 2.0**300):
        shear = TIE_ONLY.copy()
        shear[..., 2] += 3 * shear[..., 0] - 2 * shear[..., 1]
        assert fcgrasp.enumerate_grasps(fcgrasp.Fans(shear * s), "findfg").triples.tolist() == [
            [0, 1, 2]
        ]


def test_case_b_tie_scan_alone_finds_it(monkeypatch):
    """Without the tie-class scan findfg misses the triple: the scan is not redundant."""
    monkeypatch.setattr(anchors, "tie_candidates", lambda *a, **k: None)  # the pass's scan
    assert fcgrasp.enumerate_grasps(fcgrasp.Fans(TIE_ONLY), "findfg").triples.tolist() == []


def _exact_edges_close(points, normals, alpha: float) -> bool:
    """The rational oracle on the exact edges n +- mu t, mu = the float tan(alpha) exactly."""
    mu = Fraction(float(np.tan(alpha)))
    rows = []
    for (x, y), (nx, ny) in zip(points, normals, strict=True):
        x, y, nx, ny = (Fraction(float(v)) for v in (x, y, nx, ny))
        for s in (1, -1):
            fx, fy = nx - s * mu * ny, ny + s * mu * nx
            rows.append((fx, fy, x * fy - y * fx))
    return positively_spans_rational(rows)


def _check_alpha(points, normals) -> float:
    a = float(fcgrasp.critical_friction(fcgrasp.Contacts(points, normals), [[0, 1, 2]])[0])
    if a == np.pi / 2:
        assert not _exact_edges_close(points, normals, np.arctan(2.0**60))
    else:
        assert a < np.pi / 2
        assert _exact_edges_close(points, normals, a * (1 + 1e-9) if a > 0 else 1e-300)
        if a > 0:
            assert not _exact_edges_close(points, normals, a * (1 - 1e-9))
    return a


def test_critical_friction_issue_reproducers():
    """Item 4: coincident points (was 0.1609, exact 1.3258), an exactly antipodal pair far
    from the frame origin (was 1.2e-9 at 1e9 and 1.55e-3 at 1e15, exact 0), thin families
    (alpha* below 1e-8), and "never" exactly pi/2."""
    a = _check_alpha([[2, 3], [-2, 2], [2, 3]], [[-3, -1], [0, 3], [2, 0]])
    assert abs(a - 1.3258) < 1e-4
    for s in (1e9, 1e15):
        assert _check_alpha([[s, 0], [s, 4], [s + 3, 1]], [[0, 1], [0, -1], [-1, 0.3]]) == 0.0
    for d in (1e-9, 1e-12, 1e-15):
        a = _check_alpha([[0, 0], [d, 1], [5, -3]], [[0, 1], [0, -1], [-1, 1]])
        assert 0 < a < 1e-8
    never = _check_alpha([[0, 0], [1, 0], [2, 0]], [[0, 1], [0, 1], [0, 1]])
    assert never == np.pi / 2


@pytest.mark.parametrize("k", [-1000, -500, -100, 0, 100, 500, 1000])
def test_critical_friction_scale_sweep(k):
    """Points times 2^k and, separately, normals times 2^k: the bracket holds exactly."""
    for p, nrm in _base_sets(2, seed=5):
        for pp, nn in ((p * 2.0**k, nrm), (p, nrm * 2.0**k)):
            c = fcgrasp.Contacts(pp, nn)
            every = np.array(list(combinations(range(len(pp)), 3)), dtype=np.int64)
            for t, a in zip(every, fcgrasp.critical_friction(c, every), strict=True):
                if a == np.pi / 2:
                    assert not _exact_edges_close(pp[t], nn[t], np.arctan(2.0**60))
                    continue
                assert _exact_edges_close(pp[t], nn[t], a * (1 + 1e-9) if a > 0 else 1e-300)
                if a > 0:
                    assert not _exact_edges_close(pp[t], nn[t], a * (1 - 1e-9))
