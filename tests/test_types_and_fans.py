"""Data types and fan construction (docs/algorithm.md section 1)."""

from __future__ import annotations

import fcgrasp
import numpy as np
import pytest
from fcgrasp import Contacts, Fans, Friction, Grasps, InputError


def test_friction_parsing() -> None:
    f = Friction.parse("1120/6351")
    assert f.ratio.numerator == 1120 and f.ratio.denominator == 6351
    assert abs(f.half_angle_degrees - 10.001) < 1e-3
    assert Friction.parse(0.25).ratio is None and Friction.parse("0.25").mu == 0.25
    for bad in ["1/0", "-1/2", "a/b", "x", 0, -0.1, float("nan"), True]:
        with pytest.raises(InputError, match="friction"):
            Friction.parse(bad)


def test_float_friction_gives_unit_edges_at_half_angle() -> None:
    pts = np.array([[1.0, 2.0], [0.0, 0.0]])
    nrm = np.array([[0.0, 2.0], [-3.0, 0.0]])  # not unit: normalised for float mu only
    fans = fcgrasp.build_fans(pts, nrm, 0.5)
    f = fans.wrenches[:, :, :2]
    assert np.allclose(np.linalg.norm(f, axis=2), 1)
    nh = nrm / np.linalg.norm(nrm, axis=1)[:, None]
    cosang = np.einsum("nkd,nd->nk", f, nh)
    assert np.allclose(cosang, 1 / np.hypot(1, 0.5))
    # left edge is n turned towards +90 degrees
    cross = nh[:, 0] * f[:, 0, 1] - nh[:, 1] * f[:, 0, 0]
    assert (cross > 0).all()
    # torque x f_y - y f_x
    w = fans.wrenches
    assert np.allclose(w[:, :, 2], pts[:, None, 0] * w[:, :, 1] - pts[:, None, 1] * w[:, :, 0])
    assert np.array_equal(fans.contacts.normals, nrm)  # kept as given


def test_rational_friction_is_exact_integer_arithmetic() -> None:
    rng = np.random.default_rng(0)
    pts = rng.integers(-50, 50, size=(100, 2)).astype(float)
    nrm = rng.integers(-9, 10, size=(100, 2)).astype(float)
    nrm[(nrm == 0).all(1)] = [1, 0]
    w = fcgrasp.build_fans(pts, nrm, "11/60").wrenches
    p, q = 11, 60
    for i in range(100):
        n = [int(x) for x in nrm[i]]
        t = [-n[1], n[0]]
        x, y = (int(c) for c in pts[i])
        for e, s in ((0, 1), (1, -1)):
            f = [q * n[0] + s * p * t[0], q * n[1] + s * p * t[1]]
            assert w[i, e].tolist() == [f[0], f[1], x * f[1] - y * f[0]]


def test_contacts_validation_names_the_index() -> None:
    with pytest.raises(InputError, match=r"points\[1\]"):
        Contacts([[0, 0], [np.nan, 1]], [[1, 0], [1, 0]])
    with pytest.raises(InputError, match=r"normals\[0\] is zero"):
        Contacts([[0, 0]], [[0, 0]])
    with pytest.raises(InputError, match="shape"):
        Contacts(np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(InputError, match=r"wrenches\[2\]"):
        Fans(np.array([np.eye(3)[:2]] * 2 + [[[np.inf, 0, 0], [0, 1, 0]]]))
    c = Contacts([[0, 0]], [[1, 0]])
    with pytest.raises(ValueError):
        c.points[0, 0] = 1.0  # read-only


def test_grasps_invariants() -> None:
    g = Grasps.from_rows([[2, 1, 0], [0, 1, 2], [3, 1, 0]], n=4)
    assert g.triples.tolist() == [[0, 1, 2], [0, 1, 3]]
    with pytest.raises(InputError, match="sorted"):
        Grasps(np.array([[0, 1, 3], [0, 1, 2]]))
    with pytest.raises(InputError, match="i < j < k"):
        Grasps(np.array([[1, 0, 2]]))
    with pytest.raises(InputError, match=r"has an index outside 0\.\.3"):
        Grasps(np.array([[0, 1, 5]]), n=4)
    assert len(Grasps(np.zeros((0, 3), dtype=np.int64))) == 0


@pytest.mark.parametrize("dtype", [np.int16, np.int32, np.int64])
def test_large_grasps_are_checked_in_one_compiled_pass(dtype) -> None:
    """From 2^16 rows on one compiled pass checks the rows; a bad row still gets the
    numpy checks' message, whatever its position."""
    from fcgrasp.triples import all_triples

    n = 80
    rows = all_triples(n).astype(dtype)  # 82,160 rows
    assert np.array_equal(Grasps(rows, n=n).triples, rows)
    assert Grasps(rows).triples.dtype == np.int16  # n unknown: taken from the rows
    wide = np.zeros((len(rows), 4), dtype=dtype)
    wide[:, :3] = rows
    assert np.array_equal(Grasps(wide[:, :3], n=n).triples, rows)  # not contiguous
    ro = rows.copy()
    ro.setflags(write=False)
    assert len(Grasps(ro, n=n)) == len(rows)
    with pytest.raises(InputError, match=r"has an index outside 0\.\.78"):
        Grasps(rows, n=n - 1)
    for at in (0, 40_000, len(rows) - 1):
        bad = rows.copy()
        bad[[at, at - 1]] = bad[[at - 1, at]]  # two rows swapped (at 0: the first and last)
        with pytest.raises(InputError, match="sorted"):
            Grasps(bad, n=n)
        bad = rows.copy()
        bad[at] = bad[at, ::-1]
        with pytest.raises(InputError, match=rf"triples\[{at}\] = .* is not i < j < k"):
            Grasps(bad, n=n)
        bad = rows.copy()
        bad[at, 0] = -1
        with pytest.raises(InputError, match=rf"triples\[{at}\] = .* has an index below 0"):
            Grasps(bad)


def test_top_k_is_stable_and_exact() -> None:
    s = np.array([1.0, 3.0, 3.0, 2.0, 3.0, 0.0])
    assert fcgrasp.top_k(s, 2).tolist() == [1, 2]
    assert fcgrasp.top_k(s, 4).tolist() == [1, 2, 4, 3]
    assert fcgrasp.top_k(s, 10).tolist() == [1, 2, 4, 3, 0, 5]
    assert fcgrasp.top_k(s, 0).tolist() == []
    rng = np.random.default_rng(1)
    r = rng.integers(0, 5, 1000).astype(float)
    assert fcgrasp.top_k(r, 50).tolist() == np.argsort(-r, kind="stable")[:50].tolist()
