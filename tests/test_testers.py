"""The baseline testers (nsc, bm, llc, gjk, liu, zw, lp) against the exact oracle.

Generic inputs: 3 curved objects x 17,000 sampled triples = 51,000 triples for every
tester (the LP testers solve their LPs stacked, ``_lp.solve_blocks``, checked below
against one linprog call per triple). Degenerate lattice inputs: the disagreement counts
documented in docs/testers.md.
"""

from __future__ import annotations

import fcgrasp
import numpy as np
import pytest
from fcgrasp import InputError
from fcgrasp.testing import lattice_polygon_contacts, lattice_square, star_contacts
from fcgrasp.triples import triples_in_chunks
from scipy.optimize import linprog

BASELINES = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]
PER_OBJECT = 17_000


def ellipse_contacts(n: int, a: float, b: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n random contacts on the ellipse (a cos t, b sin t) with inward normals."""
    t = np.sort(np.random.default_rng(seed).uniform(0, 2 * np.pi, n))
    p = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    return p, -np.stack([np.cos(t) / a, np.sin(t) / b], axis=1)


# Three different curved objects, each with its own friction (float mu).
OBJECTS = {
    "star a=0.3 k=5": (star_contacts(60, 0.3, 5, seed=11), 0.3),
    "star a=0.08 k=3": (star_contacts(60, 0.08, 3, seed=12), 0.2),
    "ellipse 2x1": (ellipse_contacts(60, 2.0, 1.0, seed=13), 0.5),
}


@pytest.fixture(scope="module")
def generic_cases() -> dict[str, tuple[fcgrasp.Fans, np.ndarray, np.ndarray]]:
    """Per object: fans, the sampled triples (PER_OBJECT, 3), and exact's answers."""
    out = {}
    for k, (name, ((p, n), mu)) in enumerate(OBJECTS.items()):
        fans = fcgrasp.build_fans(p, n, mu)
        tri = np.concatenate(list(triples_in_chunks(len(fans))))
        rng = np.random.default_rng(100 + k)
        tri = tri[rng.permutation(len(tri))[:PER_OBJECT]]
        out[name] = (fans, tri, fcgrasp.test_grasps(fans, tri, "exact"))
    return out


def test_generic_samples_are_mixed(generic_cases) -> None:
    total = sum(len(t) for _, t, _ in generic_cases.values())
    assert total >= 50_000
    for _, _, ex in generic_cases.values():
        assert 0.05 < ex.mean() < 0.95  # both answers well represented


@pytest.mark.parametrize("tester", BASELINES)
def test_tester_equals_exact_on_generic_triples(tester: str, generic_cases) -> None:
    for name, (fans, tri, ex) in generic_cases.items():
        got = fcgrasp.test_grasps(fans, tri, tester)
        bad = np.nonzero(got != ex)[0]
        assert len(bad) == 0, (name, tester, tri[bad[:5]].tolist())


def one_lp_per_triple(w: np.ndarray, tester: str) -> np.ndarray:
    """Liu's z* or the textbook LP's t* by one dense linprog call per (6, 3) set, NaN if none."""
    out = np.full(len(w), np.nan)
    for q, x in enumerate(w):
        if tester == "liu":
            c = x.mean(axis=0)
            res = linprog(c, A_ub=x - c, b_ub=np.ones(6), bounds=(None, None), method="highs")
        else:
            a_eq = np.vstack([np.hstack([x.T, np.zeros((3, 1))]), [1.0] * 6 + [0.0]])
            a_ub = np.hstack([-np.eye(6), np.ones((6, 1))])
            cost = np.r_[np.zeros(6), -1.0]
            res = linprog(cost, a_ub, np.zeros(6), a_eq, [0, 0, 0, 1], (None, None), method="highs")
        out[q] = -res.fun if res.status == 0 else np.nan
    return out


@pytest.mark.parametrize("tester", ["liu", "lp"])
def test_stacked_lps_give_each_triples_own_optimum(tester: str, generic_cases) -> None:
    from fcgrasp_builtin.testers import _common, _lp, liu, lp

    optimum = {"liu": liu.liu_exit, "lp": lp.lp_margin}[tester]
    fans, tri, _ = generic_cases["star a=0.3 k=5"]
    w = _common.conditioned(_common.triple_wrenches(fans, tri[:300]))
    # Two sets no LP can solve: the six wrenches on the plane tau = 1 (origin outside its
    # affine hull: lp infeasible), and six copies of one wrench (rank 1: both skip it).
    w[17] = [[1, 0, 1], [0, 1, 1], [-1, -1, 1], [2, 0, 1], [0, 2, 1], [1, 1, 1]]
    w[200] = [1.0, 2.0, 3.0]
    want = one_lp_per_triple(w, tester)
    assert np.isnan(want[[17, 200]]).all()
    for batch in (1, 7, 64, 512):
        _lp.BATCH, saved = batch, _lp.BATCH
        try:
            got = optimum(w)
        finally:
            _lp.BATCH = saved
        assert np.array_equal(np.isnan(got), np.isnan(want)), batch
        ok = ~np.isnan(want)
        assert np.abs(got[ok] - want[ok]).max() < 1e-7, batch


def test_stacked_solve_reports_each_lps_own_status() -> None:
    from fcgrasp_builtin.testers import _lp

    # 50 LPs "min -x s.t. x <= k, x >= 0" (optimum -k); LP 10 infeasible, LP 30 unbounded.
    a_ub, b_ub = np.ones((50, 1, 1)), np.arange(50.0).reshape(50, 1)
    b_ub[10], a_ub[30] = -1.0, 0.0
    lps = _lp.BlockLPs(-np.ones((50, 1)), a_ub, b_ub, np.zeros((50, 0, 1)), np.zeros((50, 0)),
                       np.zeros(1), np.full(1, np.inf))  # fmt: skip
    for batch in (1, 8, 64):
        status, value = _lp.solve_blocks(lps, batch)
        assert status[10] == 2 and status[30] == 3, batch
        ok = np.ones(50, dtype=bool)
        ok[[10, 30]] = False
        assert (status[ok] == 0).all() and np.isnan(value[~ok]).all(), batch
        assert np.allclose(value[ok], -np.arange(50.0)[ok]), batch


def lattice_fans() -> dict[str, fcgrasp.Fans]:
    """Degenerate inputs with exact integer wrenches: rows of docs/testers.md's table."""
    tri = np.array([[0, 0], [12, 0], [0, 9]])
    p12, n12 = lattice_square(12)
    p6, n6 = lattice_square(6)
    return {
        "square 8": fcgrasp.build_fans(*lattice_square(8), "1120/6351"),
        "triangle": fcgrasp.build_fans(*lattice_polygon_contacts(tri), "1120/6351"),
        "far square": fcgrasp.build_fans(p12 + [100000007, 33333333], n12, "1120/6351"),
        "doubled": fcgrasp.build_fans(np.repeat(p6, 2, 0), np.repeat(n6, 2, 0), "1120/6351"),
    }


# Measured disagreements with exact (false positives, false negatives) on lattice_fans()
# (docs/testers.md): none. llc refuses the doubled square (coincident contact points are
# outside its domain).
LATTICE_DISAGREEMENTS = {t: (0, 0) for t in BASELINES}


@pytest.mark.parametrize("tester", BASELINES)
def test_lattice_disagreements_are_as_documented(tester: str) -> None:
    fp = fn = 0
    for name, fans in lattice_fans().items():
        tri = np.concatenate(list(triples_in_chunks(len(fans))))
        ex = fcgrasp.test_grasps(fans, tri, "exact")
        if tester == "llc" and name == "doubled":
            with pytest.raises(InputError, match="coincident contact points"):
                fcgrasp.test_grasps(fans, tri, tester)
            continue
        got = fcgrasp.test_grasps(fans, tri, tester)
        fp += int((got & ~ex).sum())
        fn += int((~got & ex).sum())
    assert (fp, fn) == LATTICE_DISAGREEMENTS[tester]


@pytest.mark.parametrize("tester", BASELINES)
def test_bruteforce_with_each_tester(tester: str) -> None:
    p, n = star_contacts(16, 0.25, 4, seed=5)
    fans = fcgrasp.build_fans(p, n, 0.3)
    want = fcgrasp.enumerate_grasps(fans, "bruteforce", tester="exact")
    got = fcgrasp.enumerate_grasps(fans, "bruteforce", tester=tester, chunk=100)  # 6 chunks
    assert got.triples.tolist() == want.triples.tolist()
    assert 0 < len(got) < 560
    assert got.stats["tester"] == tester and got.stats["tested"] == 560
    assert got.stats["unique"] == len(got)


@pytest.mark.parametrize("tester", BASELINES)
def test_empty_batch(tester: str, star_fans) -> None:
    assert fcgrasp.test_grasps(star_fans, np.zeros((0, 3), dtype=np.int64), tester).shape == (0,)


def test_bruteforce_sub_batches_cover_every_triple_once() -> None:
    from fcgrasp_builtin.bruteforce import _next_batch

    p, n = star_contacts(30, 0.3, 5, seed=6)
    fans = fcgrasp.build_fans(p, n, 0.3)
    tri = np.concatenate(list(triples_in_chunks(30)))
    want = tri[fcgrasp.test_grasps(fans, tri, "exact")]
    got = fcgrasp.enumerate_grasps(fans, "bruteforce", tester="nsc", chunk=1000)  # 5 chunks
    assert got.triples.tolist() == want.tolist()
    # Sub-batches: grow at most twofold, aim at the time target, stay within the chunk.
    assert _next_batch(256, 256, 1e-9, 1000) == 512
    assert _next_batch(512, 512, 100.0, 1000) == 256
    assert _next_batch(512, 100, 1e-9, 1000) == 512  # a chunk's tail keeps the size
    assert _next_batch(800, 800, 1e-9, 1000) == 1000


def _random_integer_fans(rng: np.random.Generator, with_zero_force: bool) -> fcgrasp.Fans:
    """Fans of six contacts from raw small-integer wrenches; some edges pure torques."""
    w = rng.integers(-2, 3, size=(6, 2, 3)).astype(np.float64)
    if with_zero_force:
        w[rng.choice(6, size=2, replace=False), rng.integers(0, 2), :2] = 0
    return fcgrasp.Fans(w)


@pytest.mark.parametrize("tester", BASELINES)
def test_tester_answers_as_exact_or_refuses_on_raw_integer_fans(tester: str) -> None:
    """Every tester, on raw small-integer fans (zero-force edges included), either gives
    exact's answer on every triple or refuses the batch with an InputError."""
    rng = np.random.default_rng(11)
    answered = refused = 0
    for s in range(40):
        fans = _random_integer_fans(rng, with_zero_force=s % 2 == 1)
        tri = np.concatenate(list(triples_in_chunks(6)))
        ex = fcgrasp.test_grasps(fans, tri, "exact")
        try:
            got = fcgrasp.test_grasps(fans, tri, tester)
        except InputError as exc:
            assert str(exc).startswith(f"{tester}: ") or "converge" in str(exc), exc
            refused += 1
            continue
        assert got.tolist() == ex.tolist(), (tester, s, fans.wrenches.tolist())
        answered += 1
    assert answered > 0  # the domain is not empty
    if tester == "nsc":
        assert refused >= 20  # every set with a zero-force edge


def test_nsc_refuses_zero_force_edges_it_used_to_answer_wrongly() -> None:
    w = np.array([[[0, 0, 1], [1, 0, 0]], [[0, 0, -1], [-1, 0, 0]], [[0, 1, 0], [0, -1, 0]]], float)
    fans = fcgrasp.Fans(w)
    assert fcgrasp.test_grasps(fans, [[0, 1, 2]], "exact").tolist() == [True]
    with pytest.raises(InputError, match="zero force"):
        fcgrasp.test_grasps(fans, [[0, 1, 2]], "nsc")


@pytest.mark.parametrize("tester", ["nsc", "llc"])
def test_band_leaves_generic_rows_to_the_float_method(tester: str, generic_cases) -> None:
    from fcgrasp_builtin.testers import _common, llc, nsc

    kernel = {"nsc": nsc.nsc_decision, "llc": llc.llc_decision}[tester]
    unsure = total = 0
    for fans, tri, _ in generic_cases.values():
        for s in range(0, len(tri), 1024):
            unsure += int(kernel(_common.triple_wrenches(fans, tri[s : s + 1024])).unsure.sum())
        total += len(tri)
    assert unsure < 1e-3 * total


def test_nsc_band_flags_near_antiparallel_forces_and_resolves_exact_ones() -> None:
    from fcgrasp.closure import positively_spans
    from fcgrasp_builtin.testers import _common, nsc

    fans = lattice_fans()["square 8"]  # opposite sides: exactly antiparallel edge forces
    w = _common.triple_wrenches(fans, np.concatenate(list(triples_in_chunks(len(fans)))))
    assert not nsc.nsc_decision(w).unsure.any()  # exact zeros are told apart from near ones
    # Turn every force by about 1e-9 rad: antiparallel pairs become near-antiparallel.
    a = 1e-9 * np.random.default_rng(1).standard_normal(w.shape[:2])
    turned = w.copy()
    turned[..., 0] = np.cos(a) * w[..., 0] - np.sin(a) * w[..., 1]
    turned[..., 1] = np.sin(a) * w[..., 0] + np.cos(a) * w[..., 1]
    d = nsc.nsc_decision(turned)
    assert d.unsure.any()
    f = turned[..., :2]
    fp, fq = f[:, nsc._PAIRS[:, 0]], f[:, nsc._PAIRS[:, 1]]
    norms = np.linalg.norm(fp, axis=-1) * np.linalg.norm(fq, axis=-1)
    cross = np.abs(_common.cross2(fp, fq)) / norms
    assert (((cross > 0) & (cross <= nsc.BAND)).any(axis=1) | ~d.unsure).all()
    assert np.array_equal(_common.settled(turned, d), positively_spans(turned))


def test_llc_band_flags_a_cone_edge_through_another_contact() -> None:
    from fcgrasp.closure import positively_spans
    from fcgrasp_builtin.testers import _common, llc

    normals = np.array([[0.0, 1.0], [-2.0, -2.0], [-2.0, 2.0]])
    for delta, unsure in ((0.0, True), (1e-9, True), (1e-2, False)):
        # Contact 0's cone edge (0.5, 1) passes through (1, 2): contact 1 is delta from it.
        points = np.array([[0.0, 0.0], [1.0, 2.0 + delta], [-1.5, 1.0]])
        fans = fcgrasp.build_fans(points, normals, 0.5)
        w = _common.triple_wrenches(fans, np.array([[0, 1, 2]]))
        d = llc.llc_decision(w)
        assert d.unsure.tolist() == [unsure], delta
        assert _common.settled(w, d).tolist() == positively_spans(w).tolist() == [True]


def test_gjk_distance_equals_the_enumerated_distance() -> None:
    """The shared GJK (gjk, zw) gives the hull distance that enumerating every simplex of
    one to four points gives, for queries inside and outside, on random and integer sets."""
    from fcgrasp_builtin.testers import _gjk

    rng = np.random.default_rng(5)
    pts = np.concatenate([rng.normal(size=(2000, 6, 3)), rng.integers(-2, 3, (2000, 6, 3))])
    query = np.concatenate([rng.normal(size=(2000, 3)), rng.integers(-1, 2, (2000, 3))])
    got = _gjk.gjk_distance(pts, query, np.full(len(pts), 1e-10))
    want = _gjk.nearest_by_enumeration(pts, query)
    assert np.abs(got.dist - want.dist).max() < 1e-9
    assert 0.1 < (want.dist < 1e-10).mean() < 0.9  # queries inside and outside
    # The reported simplex: ``size`` point indices, and a tetrahedron holding the query.
    from fcgrasp_builtin.testers.gjk import tetrahedron_depth

    for res in (got, want):
        assert ((res.simplex >= 0).sum(axis=1) == res.size).all()
        tet = (res.size == 4) & (res.min_weight > 1e-9)
        y = np.take_along_axis(pts[tet], res.simplex[tet][..., None], axis=1) - query[tet, None]
        assert tet.sum() > 300 and (tetrahedron_depth(y) > 0).all()


def test_gjk_band_in_a_tetrahedron_is_a_distance_not_a_weight() -> None:
    """Boundary triples of a star far from the frame origin (1e9): the conditioning's
    rounding (of order eps 1e9 s) can move the origin into a flat GJK tetrahedron, where
    its smallest barycentric weight lies above the band though its distance to a face lies
    within it (a weight is that distance over a height). gjk's band is the distance to the
    tetrahedron's faces, so such rows go to the exact sign."""
    from fcgrasp.testing import closure_triples, friction_boundary_cases
    from fcgrasp_builtin.testers import _common, gjk

    p, n = star_contacts(40, 0.3, 5, seed=3)
    fc = closure_triples(p, n, 24, 2)
    far, t, _ = friction_boundary_cases(p + [1e9 + 7, 1e9 / 3], n, fc)
    ex = fcgrasp.test_grasps(far, t, "exact")
    w = _common.triple_wrenches(far, t)
    res = gjk.gjk_decision(w)
    weight_only = (res.closure != ex) & ~res.unsure  # float answers wrong outside the band
    assert not weight_only.any()
    assert fcgrasp.test_grasps(far, t, "gjk").tolist() == ex.tolist()


@pytest.mark.parametrize("cap", [1, 3])
def test_gjk_and_zw_answer_as_exact_when_gjk_hits_its_iteration_cap(
    cap: int, monkeypatch, generic_cases
) -> None:
    """With the GJK iteration capped low, most rows stop unfinished; those are answered by
    the enumeration fallback, never by the last iterate, and gjk and zw still equal exact
    (or zw refuses) on generic, lattice and raw integer fans."""
    from fcgrasp_builtin.testers import _gjk

    fallback = [0]
    enumerate_rows = _gjk.nearest_by_enumeration

    def counted(points: np.ndarray, query: np.ndarray) -> _gjk.GJKResult:
        fallback[0] += len(points)
        return enumerate_rows(points, query)

    monkeypatch.setattr(_gjk, "MAX_ITER", cap)
    monkeypatch.setattr(_gjk, "nearest_by_enumeration", counted)
    rng = np.random.default_rng(3)
    cases = [(f, t[:1500]) for f, t in (v[:2] for v in generic_cases.values())]
    for fans in lattice_fans().values():
        tri = np.concatenate(list(triples_in_chunks(len(fans))))
        cases.append((fans, tri[rng.permutation(len(tri))[:1500]]))
    six = np.concatenate(list(triples_in_chunks(6)))
    cases += [(_random_integer_fans(rng, s % 2 == 1), six) for s in range(20)]
    for tester in ("gjk", "zw"):
        before = fallback[0]
        for fans, tri in cases:
            ex = fcgrasp.test_grasps(fans, tri, "exact")
            try:
                got = fcgrasp.test_grasps(fans, tri, tester)
            except InputError as exc:
                assert tester == "zw" and "converge" in str(exc), exc
                continue
            assert got.tolist() == ex.tolist(), (tester, cap, fans.wrenches.tolist()[:2])
        assert fallback[0] - before > 5000  # the fallback answered many rows


def test_gjk_finishes_generic_rows_without_the_fallback(monkeypatch, generic_cases) -> None:
    """GJK's own stopping test (the support point already on the closest face) ends every
    row of the generic samples within the cap: the fallback is for cycling, not routine."""
    from fcgrasp_builtin.testers import _gjk

    def refuse(points: np.ndarray, query: np.ndarray) -> None:
        raise AssertionError(f"{len(points)} rows hit the GJK iteration cap")

    monkeypatch.setattr(_gjk, "nearest_by_enumeration", refuse)
    for fans, tri, ex in generic_cases.values():
        for tester in ("gjk", "zw"):
            assert fcgrasp.test_grasps(fans, tri[:4000], tester).tolist() == ex[:4000].tolist()
