"""The compiled exact stage of fcgrasp.predicates, stage by stage, against Fractions.

Inputs are near-degenerate (rounded linear combinations, wrenches of rotated rectangles)
and exactly degenerate (parallel force parts, repeated or scaled rows, exact dyadic
combinations), where a float sign is wrong or undecided.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from fcgrasp import predicates as P
from fcgrasp.predicates import _expansion as PE

U = 2.0**-53


def fraction_det3(a, b, c) -> Fraction:
    a, b, c = ([Fraction(float(x)) for x in v] for v in (a, b, c))
    return (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        + a[1] * (b[2] * c[0] - b[0] * c[2])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
    )


def sign(x) -> int:
    return (x > 0) - (x < 0)


def hard_triples(seed: int, count: int) -> np.ndarray:
    """(count, 3, 3) rows a, b, c: a mix of near-degenerate and exactly degenerate."""
    rng = np.random.default_rng(seed)
    out = np.empty((count, 3, 3))
    for i in range(count):
        kind = i % 6
        a = rng.normal(size=3) * 10.0 ** rng.integers(-3, 4)
        b = rng.normal(size=3) * 10.0 ** rng.integers(-3, 4)
        if kind == 0:  # rounded combination: a near-tie
            c = rng.normal() * a + rng.normal() * b
        elif kind == 1:  # exact dyadic combination: det = 0
            c = 0.5 * a - 4.0 * b
        elif kind == 2:  # wrenches of one straight edge (equal force parts): det = 0
            f = rng.normal(size=2)
            a, b, c = (np.array([f[0], f[1], rng.normal()]) for _ in range(3))
        elif kind == 3:  # opposite forces of a rotated rectangle's two sides: near-tie / 0
            t = rng.uniform(0.0, 2.0 * np.pi)
            n1 = np.array([np.cos(t), np.sin(t)])
            n2 = -np.array([np.cos(t + np.pi), np.sin(t + np.pi)])  # ~n1, rounding differs
            a = np.array([*n1, rng.normal()])
            b = np.array([*(-n2), rng.normal()])
            c = np.array([*n1, rng.normal()])
        elif kind == 4:  # a repeated row
            c = a.copy()
        else:  # tiny perturbation of a dependent triple
            c = a + b
            c[int(rng.integers(3))] *= 1.0 + U * rng.integers(-4, 5)
        out[i] = a, b, c
    return out


def test_stage_b_error_bound_holds() -> None:
    """Stage B's value is within its proven bound of the exact determinant."""
    tri = hard_triples(0, 600)
    for a, b, c in tri:
        res = PE._dd_det3(*a, *b, *c)
        perm = float(sum(abs(Fraction(x)) for x in _perm_terms(a, b, c)))
        exact = fraction_det3(a, b, c)
        assert abs(Fraction(res) - exact) <= Fraction(61 * U * U) * Fraction(perm) + Fraction(
            abs(res)
        ) * Fraction(U) + Fraction(2.0**-1000)


def _perm_terms(a, b, c):
    return [
        a[0] * b[1] * c[2],
        a[0] * b[2] * c[1],
        a[1] * b[2] * c[0],
        a[1] * b[0] * c[2],
        a[2] * b[0] * c[1],
        a[2] * b[1] * c[0],
    ]


def test_expansion_stage_alone_matches_fractions() -> None:
    """perm = inf disables stage B: the sign then comes from the full expansion."""
    buf = np.empty(80)
    for a, b, c in hard_triples(1, 900):
        got = PE._expansion_det3_sign(*a, *b, *c, np.inf, buf)
        assert got == sign(fraction_det3(a, b, c))


def test_whole_stage_matches_fractions_and_finds_exact_zeros() -> None:
    tri = hard_triples(2, 1200)
    got = P.exact_orient3d(tri[:, 0], tri[:, 1], tri[:, 2])
    want = [sign(fraction_det3(a, b, c)) for a, b, c in tri]
    assert got.tolist() == want
    assert want.count(0) > 300 and want.count(1) > 100 and want.count(-1) > 100


def test_out_of_range_components_go_to_integers() -> None:
    """Components outside [2**-200, 2**200] would underflow/overflow in the expansions."""
    a = np.array([[1e-250, 1.0, 3.0], [1e250, 2.0, 1.0], [3.0, 1e-300, 5e-310]])
    b = np.array([[2e-250, 1.0, 3.0], [1.0, 1e250, 1.0], [1.0, 2.0, 1e-300]])
    c = np.array([[3e-250, 1.0, 3.0], [1e250, 1e250, 2.0], [1.0, 1.0, 1.0]])
    out = np.empty(3, dtype=np.int8)
    PE._rows_sign_kernel(a, b, c, out)
    assert (out == 2).all()  # left to the integer stage
    got = P.exact_orient3d(a, b, c)
    assert got.tolist() == [sign(fraction_det3(*t)) for t in zip(a, b, c, strict=True)]


@pytest.mark.parametrize("turn", [0.0, 0.41, 1.0])
def test_indexed_signs_on_rotated_rectangle_wrenches(turn: float) -> None:
    """All signs over a table of fan edges of contacts on a rotated rectangle's sides."""
    rng = np.random.default_rng(3)
    cs, sn = np.cos(turn), np.sin(turn)
    rows = []
    for k, (px, py, nx, ny) in enumerate(
        [(0.0, 0.0, 0.0, 1.0), (3.0, 0.0, -1.0, 0.0), (0.0, 1.0, 0.0, -1.0), (0.0, 0.0, 1.0, 0.0)]
    ):
        for s in np.linspace(0.1, 0.9, 5):
            p = np.array([px + (3.0 * s if k % 2 == 0 else 0.0), py + (s if k % 2 else 0.0)])
            p = np.array([cs * p[0] - sn * p[1], sn * p[0] + cs * p[1]])
            n = np.array([cs * nx - sn * ny, sn * nx + cs * ny])
            for ang in (0.17, -0.17):
                f = np.array(
                    [
                        np.cos(ang) * n[0] - np.sin(ang) * n[1],
                        np.sin(ang) * n[0] + np.cos(ang) * n[1],
                    ]
                )
                rows.append([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    table = np.array(rows)
    ia, ib, ic = (rng.integers(0, len(table), 3000) for _ in range(3))
    got, nexact = P.orient3d_indexed_counted(table, ia, ib, ic)
    want = [
        sign(fraction_det3(table[i], table[j], table[k]))
        for i, j, k in zip(ia, ib, ic, strict=True)
    ]
    assert got.tolist() == want
    assert nexact > 0 and want.count(0) > 0


def test_sort_by_exact_key_ranks_match_fraction_keys() -> None:
    """Ranks and ties of the FINDFG keys X = [v a2 e] / [a1 a2 v], Y = [a1 v e] / [a1 a2 v]
    against Fractions, on points with exactly equal and nearly equal keys."""
    rng = np.random.default_rng(5)
    f = np.array([0.6, 0.8])
    g = np.array([0.8, -0.6])
    rows = [[*f, 0.3], [*g, -0.2]]  # a1, a2
    for _ in range(40):
        kind = rng.integers(3)
        if kind == 0:  # force parallel to a2: X ties exactly with the others of this kind
            rows.append([*(g * rng.choice([-1.0, 1.0, 2.0])), rng.normal()])
        elif kind == 1:  # near ties
            rows.append([*(g + 1e-16 * rng.normal(size=2)), rng.normal()])
        else:
            rows.append(rng.normal(size=3))
    table = np.array(rows)
    a1, a2 = table[0], table[1]
    e = np.cross(a1, a2)
    pts = np.arange(2, len(table))
    side = np.array([sign(fraction_det3(a1, a2, table[p])) for p in range(len(table))])
    pts = pts[side[pts] != 0]
    for is_y in (False, True):
        keys = {}
        for p in pts:
            v = table[p]
            num = fraction_det3(a1, v, e) if is_y else fraction_det3(v, a2, e)
            keys[p] = num / fraction_det3(a1, a2, v)
        order, tie, _ = P.sort_by_exact_key(
            table,
            pts,
            np.array([0]),
            np.array([len(pts)]),
            np.array([0 if is_y else 1]),
            side.astype(np.int8),
            1 if is_y else -1,
        )
        got = [keys[p] for p in order]
        assert got == sorted(got)
        assert tie[1:].tolist() == [got[i] == got[i - 1] for i in range(1, len(got))]
        if not is_y:
            assert tie.sum() > 3  # the parallel-force class
