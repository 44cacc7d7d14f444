"""Contact samplers: uniform, random and lattice; corners; counts the boundary cannot hold."""

from __future__ import annotations

import math

import fcgrasp
import numpy as np
import pytest
from fcgrasp import ConfigError, InputError
from fcgrasp.polygon import PolygonShape
from fcgrasp.testing import lattice_polygon_contacts, random_lattice_polygon
from fcgrasp_builtin.samplers import lattice, random, uniform
from fcgrasp_builtin.shapes.curves import circle, ellipse, star
from shape_checks import assert_inward

SQUARE = [[0, 0], [6, 0], [6, 6], [0, 6]]


def arclength_of(points: np.ndarray, r: float) -> np.ndarray:
    """Arc length of points on the circle of radius r about the origin, from angle 0."""
    return np.mod(np.arctan2(points[:, 1], points[:, 0]), 2 * np.pi) * r


def test_uniform_is_evenly_spaced_with_offset_and_deterministic() -> None:
    c = uniform(circle(2.0), 40, offset=0.25)
    s = arclength_of(c.points, 2.0)
    step = 4 * np.pi / 40
    assert np.allclose(s, (np.arange(40) + 0.25) * step, atol=1e-9)
    again = uniform(circle(2.0), 40, seed=7, offset=0.25)
    assert np.array_equal(c.points, again.points) and np.array_equal(c.normals, again.normals)
    assert c.meta["sampler"] == "uniform" and c.meta["object"] == "circle"


def test_uniform_on_a_polygon_avoids_corners_by_default() -> None:
    sq = PolygonShape([SQUARE])
    c = uniform(sq, 8)  # an irrational offset by default where there are corners
    assert c.meta["offset"] == pytest.approx(0.381966, abs=1e-6)
    assert np.allclose(c.points[:2], [[3 * 0.381966, 0.0], [3 * 1.381966, 0.0]], atol=1e-5)
    assert_inward(c)
    # with offset 0.5, 6, 10, 14, ... contacts on a square would hit corners; not by default
    for n in (6, 10, 14, 30):
        assert_inward(uniform(sq, n))
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    polygon_circle = PolygonShape([np.stack([np.cos(t), np.sin(t)], 1)])
    for n in (1000, 2000, 4000, 400):
        assert len(uniform(polygon_circle, n)) == n


def test_uniform_contact_on_a_corner_is_an_error_unless_bisector() -> None:
    sq = PolygonShape([SQUARE])
    with pytest.raises(InputError, match=r"contact 0 falls on a corner .* at \[0.0, 0.0\]"):
        uniform(sq, 8, offset=0.0)
    c = uniform(sq, 8, offset=0.0, corners="bisector")
    corner = np.all(c.points == [6.0, 6.0], axis=1)
    assert corner.sum() == 1
    assert np.allclose(c.normals[corner], [[-math.sqrt(0.5), -math.sqrt(0.5)]])
    with pytest.raises(ConfigError, match="contacts.corners: expected one of none, bisector"):
        uniform(sq, 8, corners="round")


def test_corner_at_the_end_of_a_hole_loop_is_that_loops_vertex() -> None:
    frame = PolygonShape([[[0, 0], [8, 0], [8, 8], [0, 8]], [[2, 2], [2, 6], [6, 6], [6, 2]]])
    s_end = frame.perimeter - 1e-12  # just before the end: the hole's first vertex
    pts, nrm = fcgrasp_builtin_sample(frame, np.array([s_end]))
    assert pts.tolist() == [[2.0, 2.0]]
    assert np.allclose(nrm, [[-math.sqrt(0.5), -math.sqrt(0.5)]])  # into the material


def fcgrasp_builtin_sample(shape, s):
    from fcgrasp_builtin.samplers import sample_arclength

    return sample_arclength(shape, s, "bisector", "test")


def test_random_is_seeded_sorted_and_on_the_boundary() -> None:
    shape = star(0.3, 5)
    a, b = random(shape, 50, seed=3), random(shape, 50, seed=3)
    assert np.array_equal(a.points, b.points)
    assert not np.array_equal(a.points, random(shape, 50, seed=4).points)
    e = ellipse(2.0, 1.0)
    c = random(e, 200, seed=0)
    assert np.allclose((c.points[:, 0] / 2) ** 2 + c.points[:, 1] ** 2, 1.0)
    ang = np.mod(np.arctan2(c.points[:, 1], c.points[:, 0]), 2 * np.pi)
    assert np.all(np.diff(ang) > 0)  # sorted along the boundary
    assert_inward(a)


def test_random_covers_the_boundary_uniformly_by_arc_length() -> None:
    c = random(circle(1.0), 4000, seed=1)
    hist, _ = np.histogram(arclength_of(c.points, 1.0), bins=8, range=(0, 2 * np.pi))
    assert hist.min() > 400 and hist.max() < 600  # 500 expected per bin


def test_lattice_gives_integer_points_and_primitive_inward_normals() -> None:
    tri = PolygonShape([[[0, 0], [6, 3], [0, 9]]])
    c = lattice(tri, 15)  # all of them: 2 + 5 + 8 lattice points inside the edges
    pts, nrm = c.points.astype(np.int64), c.normals.astype(np.int64)
    assert np.array_equal(c.points, pts) and np.array_equal(c.normals, nrm)
    assert pts[:2].tolist() == [[2, 1], [4, 2]] and nrm[0].tolist() == [-1, 2]
    assert np.all(np.gcd(nrm[:, 0], nrm[:, 1]) == 1)
    assert_inward(c)


def test_lattice_hole_normals_point_into_the_material() -> None:
    frame = PolygonShape([[[0, 0], [8, 0], [8, 8], [0, 8]], [[2, 2], [6, 2], [6, 6], [2, 6]]])
    c = lattice(frame, 28 + 12)
    assert len(c) == 40
    hole = np.all((c.points >= 2) & (c.points <= 6), axis=1)
    assert hole.sum() == 12
    # on the hole, the normal points away from the hole's centre (4, 4)
    assert np.all(np.einsum("ij,ij->i", c.points[hole] - 4.0, c.normals[hole]) > 0)
    assert_inward(c)


def test_lattice_count_picks_evenly_and_too_many_is_an_error() -> None:
    sq = PolygonShape([SQUARE])  # 4 * 5 = 20 lattice points strictly inside edges
    assert len(lattice(sq, 20)) == 20
    c = lattice(sq, 10)
    all_pts = lattice(sq, 20).points
    assert np.array_equal(c.points, all_pts[::2])
    with pytest.raises(InputError, match="holds only 20 lattice contacts .* 21 requested"):
        lattice(sq, 21)
    assert len(lattice(sq, 24, corners="bisector")) == 24


def test_lattice_corners_bisector_is_integer_when_exact() -> None:
    c = lattice(PolygonShape([SQUARE]), 24, corners="bisector")
    corner = np.all(c.points == [0, 0], axis=1)
    assert c.normals[corner].tolist() == [[1.0, 1.0]]
    # unequal primitive normals (1, 0) and (-1, 2): the float unit bisector
    tri = PolygonShape([[[0, 0], [6, 3], [0, 9]]])
    c = lattice(tri, 12, corners="bisector")
    at0 = c.normals[np.all(c.points == [0, 0], axis=1)][0]
    want = np.array([1.0, 0.0]) + np.array([-1.0, 2.0]) / math.sqrt(5)
    assert np.allclose(at0, want / np.linalg.norm(want))


def test_lattice_needs_an_integer_polygon() -> None:
    with pytest.raises(InputError, match="lattice needs a polygon with integer vertices"):
        lattice(circle(1.0), 10)
    with pytest.raises(InputError, match="needs integer vertices"):
        lattice(PolygonShape([[[0, 0], [1.5, 0], [0, 2]]]), 3)


def test_lattice_matches_the_testing_helper_and_gives_exact_wrenches() -> None:
    rng = np.random.default_rng(5)
    for _ in range(10):
        v = random_lattice_polygon(rng, size=8)
        shape = PolygonShape([v])
        p, n = lattice_polygon_contacts(v)
        if len(p) < 3:
            continue
        c = lattice(shape, len(p))
        assert np.array_equal(c.points, p) and np.array_equal(c.normals, n)
        w = fcgrasp.build_fans(c.points, c.normals, "1120/6351").wrenches
        assert np.all(w == np.round(w))


def test_count_larger_than_distinct_points_is_an_error() -> None:
    # far from the origin floats are 2 apart: an 8 x 8 square holds few distinct points
    x0 = 1e16
    far = PolygonShape([[[x0, 0], [x0 + 8, 0], [x0 + 8, 8], [x0, 8]]], name="far")
    assert len(uniform(far, 8)) == 8
    with pytest.raises(InputError, match="100 contacts do not fit on object 'far' as distinct"):
        uniform(far, 100)


@pytest.mark.parametrize("count", [0, -3, 2.5, True])
def test_bad_counts(count) -> None:
    with pytest.raises(ConfigError, match="contacts.count: (must be > 0|expected an integer)"):
        uniform(circle(1.0), count)


def test_uniform_bad_offset() -> None:
    with pytest.raises(ConfigError, match="contacts.offset: expected a finite number"):
        uniform(circle(1.0), 10, offset=float("nan"))


def test_samplers_run_from_yaml_through_the_pipeline() -> None:
    base = {
        "object": {"type": "polygon", "vertices": [[0, 0], [12, 0], [12, 6], [0, 6]]},
        "fans": {"friction": "1120/6351"},
    }
    for sampler in ("uniform", "random", "lattice"):
        cfg = {**base, "contacts": {"sampler": sampler, "count": 12, "seed": 2}}
        result = fcgrasp.run_pipeline(cfg)
        assert len(result.contacts) == 12 and result.contacts.meta["sampler"] == sampler
        assert_inward(result.contacts)
    bad = {**base, "contacts": {"sampler": "lattice", "count": 12, "step": 0}}
    with pytest.raises(ConfigError, match=r"config: contacts.step: must be > 0, got int 0"):
        fcgrasp.run_pipeline(bad)
