"""fcgrasp.predicates: exact signs against Fraction arithmetic, on hard inputs."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from fcgrasp.predicates import orient2d, orient3d, orient3d_filtered, to_exact_ints


def fraction_det3(a, b, c) -> int:
    a, b, c = ([Fraction(float(x)) for x in v] for v in (a, b, c))
    d = (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
    )
    return (d > 0) - (d < 0)


def test_orient3d_matches_fractions_on_near_degenerate_inputs() -> None:
    rng = np.random.default_rng(7)
    a = rng.normal(size=(2000, 3))
    b = rng.normal(size=(2000, 3))
    # c = combination of a and b plus a perturbation at the rounding level, or exactly zero
    lam = rng.normal(size=(2000, 2))
    eps = rng.choice([0.0, 1e-17, 1e-15, 1e-12], size=(2000, 1))
    c = lam[:, :1] * a + lam[:, 1:] * b + eps * rng.normal(size=(2000, 3))
    got, unsure = orient3d(a, b, c, return_uncertain=True)
    want = np.array([fraction_det3(*v) for v in zip(a, b, c, strict=True)])
    assert np.array_equal(got, want)
    assert unsure > 100  # the exact stage really ran


def test_orient3d_zero_is_exact_for_dependent_vectors() -> None:
    a = np.array([[0.1, 0.2, 0.3]])
    b = np.array([[0.7, -0.3, 1e-300]])
    assert orient3d(a, b, a)[0] == 0
    assert orient3d(a, b, 2 * a - 0.5 * b)[0] == fraction_det3(a[0], b[0], 2 * a[0] - 0.5 * b[0])


def test_integer_inputs_are_decided_by_floats() -> None:
    rng = np.random.default_rng(3)
    a, b, c = (rng.integers(-1000, 1000, size=(500, 3)).astype(float) for _ in range(3))
    c[:100] = a[:100] + b[:100]  # exactly dependent: det 0
    det, certain = orient3d_filtered(a, b, c)
    assert certain.all()
    assert (det[:100] == 0).all()


def test_broadcasting_and_orient2d() -> None:
    a = np.array([1.0, 0.0, 0.0])
    b = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    assert orient3d(a, b, np.array([0.0, 0.0, 1.0])).tolist() == [1, -1]
    u = np.array([[0.1, 0.3], [1.0, 2.0]])
    v = np.array([[0.2, 0.6], [1.0, 2.0 + 2**-50]])
    assert orient2d(u, v).tolist() == [
        (Fraction(0.1) * Fraction(0.6) > Fraction(0.3) * Fraction(0.2))
        - (Fraction(0.1) * Fraction(0.6) < Fraction(0.3) * Fraction(0.2)),
        1,
    ]


def test_to_exact_ints_scales_by_a_power_of_two() -> None:
    v = np.array([[0.5, -3.25, 1e-20], [0.0, 0.0, 0.0]])
    ints = to_exact_ints(v)
    r = Fraction(int(ints[0, 0])) / Fraction(0.5)
    for x, i in zip(v[0], ints[0], strict=True):
        assert Fraction(int(i)) == r * Fraction(float(x))
    assert r.denominator == 1 and (r.numerator & (r.numerator - 1)) == 0  # a power of two
    assert ints[1].tolist() == [0, 0, 0]


def test_single_vectors_through_the_exact_stage() -> None:
    a, b, c = [0.1, 0.0, 1.0], [0.2, 0.0, 1.0], [0.3, 0.0, 1.0]
    assert int(orient3d(a, b, c)) == fraction_det3(a, b, c)
    assert orient3d(a, b, c, return_uncertain=True)[1] == 1
    # nearly parallel decimal pairs (x, y), (k x, k y): the float values' exact signs are
    # -1, 0 and 1, all of which must come out as the rationals' sign
    rng = np.random.default_rng(5)
    u = np.round(rng.uniform(-1, 1, size=(400, 2)), 3)
    v = u * np.round(rng.uniform(0.1, 9, size=(400, 1)), 1)
    want = []
    for a, b in zip(u, v, strict=True):
        d = Fraction(a[0]) * Fraction(b[1]) - Fraction(a[1]) * Fraction(b[0])
        want.append((d > 0) - (d < 0))
    assert set(want) == {-1, 0, 1}
    assert orient2d(u, v).tolist() == want
    assert int(orient2d(u[0], v[0])) == want[0]


def _orient_points_exact(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> list[int]:
    out = []
    for p, q, r in zip(a.tolist(), b.tolist(), c.tolist(), strict=True):
        p, q, r = ([Fraction(x) for x in v] for v in (p, q, r))
        d = (p[0] - r[0]) * (q[1] - r[1]) - (p[1] - r[1]) * (q[0] - r[0])
        out.append((d > 0) - (d < 0))
    return out


def test_orient_points_matches_fractions_on_mesh_like_degenerate_points() -> None:
    """The sign shortcuts of ``orient_points`` (exact signs of L and R) and its float filter
    against Fraction arithmetic: axis-aligned and coincident points (edge-on triangles of a
    mesh seen along an axis), near-collinear ones, tiny (underflowing products) and huge."""
    from fcgrasp.polygon import orient_points

    rng = np.random.default_rng(7)
    m = 4000
    a, b, c = (rng.normal(size=(m, 2)) for _ in range(3))
    k = m // 8
    c[:k] = a[:k] + rng.random((k, 1)) * (b[:k] - a[:k])  # near collinear
    b[k : 2 * k, 0] = c[k : 2 * k, 0] = a[k : 2 * k, 0]  # one x: exactly collinear
    b[2 * k : 3 * k, 1] = a[2 * k : 3 * k, 1]  # an axis-aligned edge, any third point
    c[3 * k : 4 * k] = a[3 * k : 4 * k]  # a coincident pair
    g = rng.integers(-2, 3, size=(k, 3, 2)).astype(float)  # small integers: many zeros
    a[4 * k : 5 * k], b[4 * k : 5 * k], c[4 * k : 5 * k] = g[:, 0], g[:, 1], g[:, 2]
    for scale, rows in ((1e-160, slice(5 * k, 6 * k)), (1e150, slice(6 * k, 7 * k))):
        a[rows], b[rows], c[rows] = a[rows] * scale, b[rows] * scale, c[rows] * scale
    c[7 * k :] = a[7 * k :] + (b[7 * k :] - a[7 * k :]) * 0.5  # midpoints (rounded)
    got = orient_points(a, b, c)
    assert got.dtype == np.int8
    assert got.tolist() == _orient_points_exact(a, b, c)
    assert set(got.tolist()) == {-1, 0, 1}
