"""The float testers answer as ``exact`` by construction (issue 29, item 3).

A float tester's answer is kept only when an exact check of a certificate confirms it
(``fcgrasp.closure.holds_origin``, ``separates``, ``pair_separates``; docs/testers.md,
"Certificates"); otherwise the row gets the exact sign. These tests make the float
methods wrong outside their bands (bands shrunk, the rounding headroom removed, the
scaling removed, or a float kernel replaced by one that answers every row wrongly) and
check, first, that the float answer IS wrong on some rows outside the band (so each test
can fail) and then that the shipped tester still answers as ``exact``.
"""

from __future__ import annotations

import importlib
from fractions import Fraction
from itertools import combinations

import fcgrasp
import numpy as np
import pytest
from fcgrasp.closure import holds_origin, pair_separates, positively_spans, separates
from fcgrasp.predicates import dot_sign
from fcgrasp.testing import (
    boundary_test_cases,
    closure_triples,
    friction_boundary_cases,
    lattice_square,
    star_contacts,
)
from fcgrasp.triples import all_triples
from fcgrasp_builtin.testers import _certify, _common

BASELINES = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]
BANDED = ["nsc", "bm", "gjk", "liu", "zw", "lp"]  # module BAND read at call time


def _module(name: str):
    return importlib.import_module(f"fcgrasp_builtin.testers.{name}")


def _decision(name: str):
    return getattr(_module(name), f"{name}_decision")


def _float_wrong_outside_band(name: str, fans, tri, ex) -> int:
    d = _decision(name)(_common.triple_wrenches(fans, tri))
    return int(((d.closure != ex) & ~d.unsure).sum())


def test_dot_sign_is_exact() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(size=(400, 3)) * 2.0 ** rng.integers(-300, 300, size=(400, 1))
    b = rng.normal(size=(400, 3)) * 2.0 ** rng.integers(-300, 300, size=(400, 1))
    # near-orthogonal pairs: b's last component chosen so that a . b rounds to about 0
    b[::2, 2] = -(a[::2, 0] * b[::2, 0] + a[::2, 1] * b[::2, 1]) / a[::2, 2]
    b[1::4] = [[1.0, 1.0, 0.0]]
    a[1::4] = [[1.0, -1.0, 2.0**-1074]]  # products below the normal range
    want = [
        np.sign(sum(Fraction(x) * Fraction(y) for x, y in zip(u, v, strict=True)))
        for u, v in zip(a, b, strict=True)
    ]
    got = dot_sign(a, b)
    assert got.tolist() == [int(x) for x in want]
    assert (got == 0).sum() < len(got)  # not all decided as zero
    assert dot_sign(np.array([1.0, 2.0, 3.0]), np.array([3.0, 0.0, -1.0])) == 0
    huge = np.array([[2.0**1000, 2.0**1000, 0.0]])
    assert dot_sign(huge, np.array([[2.0**100, -(2.0**99), 0.0]])).tolist() == [1]  # overflows


def test_certificate_checks() -> None:
    e = np.eye(3)
    octa = np.vstack([e, -e])[None]  # closure, but no four of the six hold the origin
    assert positively_spans(octa).tolist() == [True]
    tetras = np.array(list(combinations(range(6), 4)))
    assert not holds_origin(np.repeat(octa, len(tetras), axis=0), tetras).any()
    simplex = np.vstack([e, [[-1.0, -1.0, -1.0]], e[:2]])[None]
    assert holds_origin(simplex, [[0, 1, 2, 3]]).tolist() == [True]
    assert holds_origin(simplex, [[0, 1, 2, -1]]).tolist() == [False]
    half = np.vstack([e, e[:2] - e[2], e[0] + e[1]])[None]  # all with x + y >= 0
    assert separates(half, [[1.0, 1.0, 0.0]]).tolist() == [True]
    assert separates(half, [[0.0, 0.0, 0.0]]).tolist() == [False]  # c = 0 proves nothing
    assert separates(half, [[np.nan, 1.0, 0.0]]).tolist() == [False]
    assert separates(octa, [[1.0, 1.0, 0.0]]).tolist() == [False]
    flat = np.array([[[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [1, 1, 0], [2, 0, 0]]])
    assert pair_separates(flat, [[0, 1]], [1]).tolist() == [False]  # all [a b i] = 0
    pair, side = _certify.best_pairs(half)
    assert pair_separates(half, pair, side).tolist() == [True]


def test_settled_never_keeps_a_wrong_float_answer() -> None:
    """A float method wrong on every row and sure of it, with wrong certificates too."""
    rng = np.random.default_rng(1)
    generic = rng.normal(size=(300, 6, 3))
    lattice = rng.integers(-2, 3, size=(300, 6, 3)).astype(float)
    w = np.concatenate([generic, lattice])
    ex = positively_spans(w)
    assert 0 < ex.sum() < len(ex)
    wrong = _common.FloatDecision(
        closure=~ex,
        unsure=np.zeros(len(w), dtype=bool),
        direction=rng.normal(size=(len(w), 3)),
        tetra=np.tile([0, 1, 2, 3], (len(w), 1)),
    )
    _common.TALLY.clear()
    assert (_common.settled(w, wrong) == ex).all()
    assert _common.TALLY["overruled"] == len(w)
    right = _common.FloatDecision(closure=ex, unsure=np.zeros(len(w), dtype=bool))
    _common.TALLY.clear()
    assert (_common.settled(w, right) == ex).all()
    # the chosen certificates confirm every generic row (the lattice rows may need exact)
    assert _common.TALLY["chosen"] >= len(generic)


@pytest.mark.parametrize("tester", BASELINES)
def test_a_float_kernel_wrong_everywhere_is_overruled(tester: str, monkeypatch) -> None:
    """Replace the tester's float kernel by its negation, sure of every row: the shipped
    tester must still answer as exact (every row's certificate fails exactly)."""
    mod = _module(tester)
    real = _decision(tester)

    def flipped(w: np.ndarray) -> _common.FloatDecision:
        d = real(w)
        return d._replace(closure=~d.closure, unsure=np.zeros(len(w), dtype=bool))

    monkeypatch.setattr(mod, f"{tester}_decision", flipped)
    p, n = star_contacts(30, 0.3, 5, seed=4)
    fans = fcgrasp.build_fans(p, n, 0.4)
    tri = all_triples(30)[::9]
    ex = fcgrasp.test_grasps(fans, tri, "exact")
    assert 0 < ex.sum() < len(ex)
    assert (fcgrasp.test_grasps(fans, tri, tester) == ex).all()


@pytest.fixture(scope="module")
def boundary_cases():
    fans, tri, _ = boundary_test_cases()
    return fans, tri, fcgrasp.test_grasps(fans, tri, "exact")


@pytest.mark.parametrize("tester", BANDED)
def test_tester_answers_as_exact_with_its_band_removed(
    tester: str, boundary_cases, monkeypatch
) -> None:
    """With BAND = 0 the float methods answer the friction-boundary cases wrongly outside
    the band (measured: 1 to 75 rows of 544); the certificates overrule every one."""
    fans, tri, ex = boundary_cases
    monkeypatch.setattr(_module(tester), "BAND", 0.0)
    assert _float_wrong_outside_band(tester, fans, tri, ex) > 0
    assert (fcgrasp.test_grasps(fans, tri, tester) == ex).all()


def test_testers_answer_as_exact_far_from_the_frame_origin_without_headroom(monkeypatch) -> None:
    """ROUNDING_HEADROOM = 0: bands that ignore the conditioning's rounding, 1e11 from the
    frame origin; bm, gjk, liu, zw and lp were wrong outside them (docs/testers.md)."""
    monkeypatch.setattr(_common, "ROUNDING_HEADROOM", 0.0)
    p, n = star_contacts(40, 0.3, 5, seed=3)
    p = p + [1e11, -1e11 / 3]
    fans, tri, _ = friction_boundary_cases(p, n, closure_triples(p, n, 16, 2))
    ex = fcgrasp.test_grasps(fans, tri, "exact")
    for tester in ["bm", "gjk", "liu", "zw", "lp"]:
        assert _float_wrong_outside_band(tester, fans, tri, ex) > 0, tester
        assert (fcgrasp.test_grasps(fans, tri, tester) == ex).all(), tester


def test_issue_reproducer_without_the_scaling(monkeypatch) -> None:
    """The issue's liu/lp reproducer (1e-10 fans, "closure" for a non-closure triple) with
    the power-of-two scaling switched off: the LPs are wrong again, the answer is not."""
    monkeypatch.setattr(_common, "normalised_rows", lambda w: (w.copy(), np.ones(len(w), bool)))
    fans = fcgrasp.build_fans(
        [[1, 0], [2, 0], [6, 1]], np.array([[0, 1], [0, 1], [-1, 0]]) * 1e-10, "3/4"
    )
    tri = np.array([[0, 1, 2]])
    assert fcgrasp.test_grasps(fans, tri, "exact").tolist() == [False]
    for tester in ["liu", "lp"]:
        assert _decision(tester)(_common.triple_wrenches(fans, tri)).closure.tolist() == [True]
        assert fcgrasp.test_grasps(fans, tri, tester).tolist() == [False], tester


@pytest.mark.parametrize("tester", BASELINES)
def test_certificates_confirm_generic_and_lattice_rows(tester: str) -> None:
    """The filter is worth having: on generic curved contacts every row outside the band
    is certified (none goes to the exact sign), and the methods' own certificates (GJK's,
    Qhull's, the LPs', nsc's force gap) are the ones used where they exist."""
    p, n = star_contacts(60, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(60)[:: 7 if tester != "bm" else 41]
    _common.TALLY.clear()
    fcgrasp.test_grasps(fans, tri, tester)
    t = _common.TALLY
    assert t["rows"] == len(tri) and t["exact"] == 0, dict(t)
    if tester in ("gjk", "zw"):
        assert t["native"] == len(tri) - t["band"], dict(t)
    if tester in ("bm", "liu", "lp", "nsc"):  # their own certificates for "not closure"
        assert t["native"] > 0.5 * len(tri), dict(t)
    lat = lattice_square(8)
    fans = fcgrasp.build_fans(*lat, "1120/6351")
    tri = all_triples(len(fans))[::5]
    ex = fcgrasp.test_grasps(fans, tri, "exact")
    assert (fcgrasp.test_grasps(fans, tri, tester) == ex).all()
