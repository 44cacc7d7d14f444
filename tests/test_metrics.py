"""Quality metrics: against scipy's ConvexHull, invariances, closure gating, top-k, YAML."""

from __future__ import annotations

from itertools import combinations

import fcgrasp
import numpy as np
import pytest
from fcgrasp import ConfigError, Contacts, Fans, load_config, rank_grasps, run_pipeline, top_k
from fcgrasp.closure import exact_force_closure
from fcgrasp.config import default_config
from fcgrasp.testing import (
    lattice_polygon_contacts,
    lattice_square,
    random_lattice_polygon,
    star_contacts,
)
from fcgrasp_builtin.metrics import scores as M
from fcgrasp_builtin.metrics import wrench_space as ws
from scipy.spatial import ConvexHull

ALL_METRICS = ["epsilon", "epsilon-linf", "volume", "min-singular", "triangle-area"]
ALL_METRICS += ["centroid-distance"]


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _ellipse_contacts(n: int, a: float, b: float, phase: float = 0.3) -> Contacts:
    """n contacts on an ellipse, with its outline (a 400-gon) for the object frame."""
    t = 2 * np.pi * np.arange(n) / n + phase
    pts = np.stack([a * np.cos(t), b * np.sin(t)], 1)
    nrm = -np.stack([b * np.cos(t), a * np.sin(t)], 1)
    s = 2 * np.pi * np.arange(400) / 400
    outline = (np.stack([a * np.cos(s), b * np.sin(s)], 1),)
    return Contacts(pts, nrm, outline=outline)


def _reference_frame(contacts: Contacts) -> tuple[np.ndarray, float]:
    """Centroid and length computed here independently: triangle-fan area centroid."""
    if contacts.outline is None:
        c = contacts.points.mean(axis=0)
        far = contacts.points
    else:
        loop = contacts.outline[0]
        p0, p1, p2 = loop[0], loop[1:-1], loop[2:]
        area = 0.5 * _cross2(p1 - p0, p2 - p0)
        c = ((p0 + p1 + p2) / 3 * area[:, None]).sum(axis=0) / area.sum()
        far = loop
    return c, float(np.linalg.norm(far - c, axis=1).max())


def _reference_wrenches(contacts: Contacts, mu: float) -> np.ndarray:
    """(n, 2, 3) unit-force edge wrenches, torque about the centroid over L, from scratch."""
    c, ell = _reference_frame(contacts)
    nh = contacts.normals / np.linalg.norm(contacts.normals, axis=1)[:, None]
    th = np.stack([-nh[:, 1], nh[:, 0]], 1)
    al = np.arctan(mu)
    out = []
    for f in (np.cos(al) * nh + np.sin(al) * th, np.cos(al) * nh - np.sin(al) * th):
        r = contacts.points - c
        out.append(np.column_stack([f, (r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]) / ell]))
    return np.stack(out, axis=1)


def _flat(points: np.ndarray) -> bool:
    return bool(np.linalg.matrix_rank(points - points[0], tol=1e-12) < 3)


def _hull_epsilon(points: np.ndarray) -> float:
    """Largest origin ball in conv(points) by qhull (0 when the origin is not inside)."""
    if _flat(points):  # qhull needs full dimension; a flat hull holds no ball
        return 0.0
    eq = ConvexHull(points).equations  # n . x + off <= 0 inside, |n| = 1
    return max(0.0, float((-eq[:, 3]).min()))


def _hull_volume(points: np.ndarray) -> float:
    return 0.0 if _flat(points) else float(ConvexHull(points).volume)


def _minkowski_points(w6: np.ndarray) -> np.ndarray:
    """The 27 sums of one of {0, l_i, r_i} per contact: W_0 + W_1 + W_2 is their hull."""
    sets = [np.stack([np.zeros(3), w6[2 * i], w6[2 * i + 1]]) for i in range(3)]
    return (sets[0][:, None, None] + sets[1][None, :, None] + sets[2][None, None, :]).reshape(-1, 3)


CASES = {
    "star-float-mu": lambda: (Contacts(*star_contacts(30, 0.2, 3, seed=4)), 0.4),
    "ellipse-pq": lambda: (_ellipse_contacts(36, 1.3, 0.7), "1120/6351"),
    # integer contacts and 45-degree cones: many coplanar and collinear wrenches
    "lattice-square-1/1": lambda: (Contacts(*lattice_square(7)), "1/1"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_against_scipy_convex_hull(case: str) -> None:
    contacts, friction = CASES[case]()
    fans = fcgrasp.build_fans(contacts, None, friction)
    ref_w = _reference_wrenches(contacts, fans.friction.mu)
    rng = np.random.default_rng(11)
    all_triples = np.array(list(combinations(range(len(contacts)), 3)))
    tri = all_triples[rng.choice(len(all_triples), 250, replace=False)]
    tri = tri[np.lexsort(tri.T[::-1])]
    fc = exact_force_closure(fans.wrenches, tri)
    assert 20 < fc.sum() < len(tri) - 20  # both kinds are checked
    got = {name: rank_grasps(fans, fcgrasp.Grasps(tri), name).scores for name in ALL_METRICS}
    np.testing.assert_array_equal(got["epsilon"] > 0, fc)
    np.testing.assert_array_equal(got["epsilon-linf"] > 0, fc)
    c, ell = _reference_frame(contacts)
    for r, t in enumerate(tri):
        w6 = ref_w[t].reshape(6, 3)
        assert got["epsilon"][r] == pytest.approx(_hull_epsilon(w6), abs=1e-12)
        assert got["volume"][r] == pytest.approx(_hull_volume(w6), rel=1e-7, abs=1e-10)
        assert got["epsilon-linf"][r] == pytest.approx(
            _hull_epsilon(_minkowski_points(w6)), abs=1e-12
        )
        normals = (w6[0::2] + w6[1::2]) / np.linalg.norm((w6[0::2] + w6[1::2])[:, :2], axis=1)[
            :, None
        ]
        sv = np.linalg.svd(normals.T, compute_uv=False)[-1]
        assert got["min-singular"][r] == pytest.approx(sv, rel=1e-9, abs=1e-14)
        p = contacts.points[t]
        area = 0.5 * abs(_cross2(p[1] - p[0], p[2] - p[0]))
        assert got["triangle-area"][r] == pytest.approx(area, rel=1e-12)
        assert got["centroid-distance"][r] == pytest.approx(
            -np.linalg.norm(p.mean(axis=0) - c), rel=1e-9, abs=1e-12
        )
    assert ell > 0


def _rigid(contacts: Contacts, angle: float, shift: np.ndarray) -> Contacts:
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    outline = tuple(loop @ rot.T + shift for loop in contacts.outline or ())
    return Contacts(
        contacts.points @ rot.T + shift, contacts.normals @ rot.T, outline=outline or None
    )


@pytest.mark.parametrize("with_outline", [True, False])
def test_rigid_motion_invariance(with_outline: bool) -> None:
    contacts = _ellipse_contacts(24, 1.0, 0.55, phase=0.1)
    if not with_outline:
        contacts = Contacts(contacts.points, contacts.normals)
    moved = _rigid(contacts, 2.1, np.array([7.5, -3.25]))
    tri = np.array(list(combinations(range(24), 3)))
    a, b = (fcgrasp.build_fans(c, None, 0.3) for c in (contacts, moved))
    assert not np.allclose(a.wrenches[..., 2], b.wrenches[..., 2])  # torques do change
    for name in ALL_METRICS:
        sa = rank_grasps(a, fcgrasp.Grasps(tri), name).scores
        sb = rank_grasps(b, fcgrasp.Grasps(tri), name).scores
        np.testing.assert_allclose(sb, sa, rtol=1e-7, atol=1e-11, err_msg=name)
        if name.startswith("epsilon"):
            np.testing.assert_array_equal(sb > 0, sa > 0)


def test_relabelling_invariance() -> None:
    contacts = Contacts(*star_contacts(20, 0.25, 4, seed=2))
    perm = np.random.default_rng(3).permutation(20)
    relabelled = Contacts(contacts.points[perm], contacts.normals[perm])
    fa = fcgrasp.build_fans(contacts, None, 0.35)
    fb = fcgrasp.build_fans(relabelled, None, 0.35)
    tri = np.array(list(combinations(range(20), 3)))
    inv = np.argsort(perm)  # contact i of the original is contact inv[i] after relabelling
    gb = fcgrasp.Grasps.from_rows(inv[tri])
    # row of gb holding the relabelled version of each original triple
    pos = {tuple(r): k for k, r in enumerate(gb.triples.tolist())}
    rows = np.array([pos[tuple(sorted(r))] for r in inv[tri].tolist()])
    for name in ALL_METRICS:
        sa = rank_grasps(fa, fcgrasp.Grasps(tri), name).scores
        sb = rank_grasps(fb, gb, name).scores[rows]
        np.testing.assert_allclose(sb, sa, rtol=1e-7, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("friction", ["1120/6351", "1/2", "1/1"])
def test_epsilon_positive_exactly_on_force_closure_of_degenerate_lattice_polygons(
    friction: str,
) -> None:
    rng = np.random.default_rng(5)
    checked = boundary = closed = 0
    for _ in range(20):
        verts = random_lattice_polygon(rng, size=9, max_vertices=6)
        p, n = lattice_polygon_contacts(verts)
        if len(p) < 3:
            continue
        fans = fcgrasp.build_fans(p, n, friction)
        tri = np.array(list(combinations(range(len(p)), 3)))
        fc = exact_force_closure(fans.wrenches, tri)
        for name in ("epsilon", "epsilon-linf"):
            s = rank_grasps(fans, fcgrasp.Grasps(tri), name).scores
            np.testing.assert_array_equal(s > 0, fc, err_msg=name)
            assert (s[~fc] == 0).all() and (s >= 0).all()
        # degenerate inputs are exercised: non-FC triples with the origin on the boundary
        frame = ws.object_frame(fans, None, None, "epsilon")
        raw = ws.map_grasps(ws.l1_epsilon, ws.metric_wrenches(fans, frame), tri)
        boundary += int((np.abs(raw[~fc]) < 1e-12).sum())
        checked += len(tri)
        closed += int(fc.sum())
    assert checked > 1000 and closed > 100
    # the chapter's friction makes no exact boundary case on these small polygons; 1/2, 1/1 do
    assert boundary > 0 or friction == "1120/6351"


def test_origin_on_a_facet_is_zero_and_inside_is_positive() -> None:
    # Raw fans (no contacts; the frame comes from the options). Torques >= 0 and the three
    # zero-torque forces positively span the plane: the origin is inside the facet z = 0.
    facet = np.array(
        [[[1, 0, 0], [0, 1, 0]], [[-1, -1, 0], [1, 0, 1]], [[0, 1, 1], [-1, 0, 1]]], float
    )
    opts = {name: {"centroid": [0.0, 0.0], "length": 1.0} for name in ALL_METRICS[:2]}
    g = fcgrasp.Grasps(np.array([[0, 1, 2]]))
    assert not exact_force_closure(facet, g.triples)[0]
    for name in ("epsilon", "epsilon-linf"):
        assert rank_grasps(Fans(facet), g, name, opts).scores[0] == 0.0
    inside = facet.copy()
    inside[2, 1, 2] = -1.0  # one torque turned negative: force closure
    assert exact_force_closure(inside, g.triples)[0]
    unit = inside / np.linalg.norm(inside[..., :2], axis=2)[..., None]
    s = rank_grasps(Fans(inside), g, "epsilon", opts).scores[0]
    assert s > 0 and s == pytest.approx(_hull_epsilon(unit.reshape(6, 3)), abs=1e-15)
    barely = facet.copy()
    barely[2, 1, 2] = -1e-300  # force closure, the origin a hair inside the facet
    assert exact_force_closure(barely, g.triples)[0]
    for name in ("epsilon", "epsilon-linf"):
        s = rank_grasps(Fans(barely), g, name, opts).scores[0]
        assert 0 < s < 1e-290, name


def test_zero_force_edges_are_rejected() -> None:
    w = np.array([[[1, 0, 0], [0, 1, 0]], [[-1, -1, 0], [0, 0, 1]], [[0, 1, 1], [-1, 0, 1]]])
    opts = {"epsilon": {"centroid": [0.0, 0.0], "length": 1.0}}
    with pytest.raises(fcgrasp.InputError, match=r"wrenches\[1\]: an edge of zero force"):
        rank_grasps(Fans(w), fcgrasp.Grasps(np.array([[0, 1, 2]])), "epsilon", opts)


def test_contact_points_recovered_from_raw_fans() -> None:
    fans = fcgrasp.build_fans(*star_contacts(15, 0.2, 3, seed=1), "3/7")
    raw = Fans(fans.wrenches)
    np.testing.assert_allclose(ws.contact_points(raw), fans.contacts.points, atol=1e-12)
    tri = np.array(list(combinations(range(15), 3)))
    for name in ALL_METRICS:
        np.testing.assert_allclose(
            rank_grasps(raw, fcgrasp.Grasps(tri), name).scores,
            rank_grasps(fans, fcgrasp.Grasps(tri), name).scores,
            rtol=1e-9,
            atol=1e-12,
            err_msg=name,
        )


def test_options_length_and_centroid() -> None:
    fans = fcgrasp.build_fans(_ellipse_contacts(20, 1.0, 0.6), None, 0.3)
    g = fcgrasp.Grasps(np.array(list(combinations(range(20), 3))))
    base = rank_grasps(fans, g, "min-singular").scores
    other = rank_grasps(fans, g, "min-singular", {"min-singular": {"length": 3.0}}).scores
    assert not np.allclose(base, other)
    frame = ws.object_frame(fans, None, None, "epsilon")
    assert frame.length == pytest.approx(1.0) and np.allclose(frame.centroid, 0, atol=1e-12)
    same = rank_grasps(fans, g, "epsilon", {"epsilon": {"length": 1.0, "centroid": [0, 0]}})
    np.testing.assert_allclose(same.scores, rank_grasps(fans, g, "epsilon").scores, atol=1e-12)
    for bad, msg in [
        ({"length": -1.0}, r"rank.options.epsilon.length: must be > 0, got float -1.0"),
        ({"length": "big"}, r"rank.options.epsilon.length: expected a number, got str 'big'"),
        ({"centroid": [1.0]}, r"rank.options.epsilon.centroid: too few items"),
        ({"centroid": [1.0, float("nan")]}, r"epsilon.centroid\[1\]: expected a finite number"),
        ({"radius": 1.0}, "rank.options.epsilon.radius: unknown option"),
    ]:
        with pytest.raises(ConfigError, match=msg):
            rank_grasps(fans, g, "epsilon", {"epsilon": bad})


def test_empty_grasps() -> None:
    fans = fcgrasp.build_fans(*star_contacts(6, 0.2, 3, seed=0), 0.3)
    for name in ALL_METRICS:
        assert rank_grasps(fans, fcgrasp.Grasps(np.zeros((0, 3), np.int64)), name).scores.shape == (
            0,
        )


def _top_k_reference(scores: np.ndarray, k: int) -> np.ndarray:
    key = np.where(np.isnan(scores), np.inf, -scores)
    return np.argsort(key, kind="stable")[:k]


@pytest.mark.parametrize("seed", range(4))
def test_top_k_is_stable_and_matches_a_full_sort(seed: int) -> None:
    rng = np.random.default_rng(seed)
    scores = rng.integers(0, 5, size=300).astype(np.float64)  # many ties
    scores[rng.choice(300, 10, replace=False)] = np.nan
    scores[:3] = -np.inf
    for k in (0, 1, 2, 7, 60, 61, 150, 299, 300, 400):
        got = top_k(scores, k)
        np.testing.assert_array_equal(got, _top_k_reference(scores, k), err_msg=f"k={k}")
        assert got.dtype == np.int64


def test_top_k_ties_at_threshold_keep_lowest_indices() -> None:
    scores = np.zeros(10_000)
    scores[[9000, 17]] = 1.0
    np.testing.assert_array_equal(top_k(scores, 5), [17, 9000, 0, 1, 2])


def test_weighted_combination_from_yaml(tmp_path) -> None:
    path = tmp_path / "weighted.yaml"
    path.write_text(
        "contacts: {count: 30}\nrank: {metrics: {epsilon: 1.0, triangle-area: 0.2}, top: 20}\n",
        encoding="utf-8",
    )
    result = run_pipeline(load_config(path))
    g, fans = result.grasps, result.fans
    want = M.epsilon(fans, g.triples) + 0.2 * M.triangle_area(fans, g.triples)
    np.testing.assert_allclose(g.scores, want, rtol=1e-12)
    assert len(result.top) == 20
    np.testing.assert_array_equal(result.top, _top_k_reference(want, 20))


def test_default_config_ranks_by_epsilon() -> None:
    assert default_config()["rank"]["metric"] == "epsilon"
    result = run_pipeline({"contacts": {"count": 24}})
    fans, g = result.fans, result.grasps
    assert len(g) > 0 and (g.scores > 0).all()  # every enumerated grasp is force closure
    np.testing.assert_array_equal(g.scores, M.epsilon(fans, g.triples))


def test_all_metrics_registered() -> None:
    from fcgrasp.plugins import registry

    assert set(ALL_METRICS) <= set(registry("metrics"))
