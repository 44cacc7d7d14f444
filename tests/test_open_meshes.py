"""Sections of open CAD meshes (repaired, then closed across their holes by caps that are
not material) and silhouettes of closed ones from one side of their faces.

Real meshes from pybullet_data (pybullet 3.2.7 on PyPI), as shipped, renamed only
(licence: tests/data/LICENSE-pybullet_data.txt): ``objects/mug.obj`` (a household mug,
an open visual mesh) and ``kuka_iiwa/meshes/link_7.stl`` (a robot arm's last link).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from fcgrasp import InputError, read_run, read_run_log, run_pipeline
from fcgrasp.batch import COLUMNS, read_summary
from fcgrasp.batch._job import run_object
from fcgrasp.config import resolve_config
from fcgrasp.plugins import lookup
from fcgrasp_builtin.samplers import random as random_sampler
from fcgrasp_builtin.samplers import uniform
from fcgrasp_builtin.shapes.meshes import consistent_winding, load_mesh, plane_frame
from fcgrasp_builtin.shapes.silhouettes import is_cycle, triangle_union
from shape_checks import assert_inward

DATA = Path(__file__).parent / "data"
MUG = str(DATA / "pybullet-mug.obj")
LINK7 = str(DATA / "pybullet-kuka_iiwa-link_7.stl")


def make(kind: str, **params):
    return lookup("shapes", kind, "object.type").impl(**params)


def _on_caps(shape, points: np.ndarray) -> np.ndarray:
    """(m,) bool: which points lie within 1e-9 x size of one of the shape's cap edges."""
    start = np.concatenate(shape.vertex_loops())
    end = np.concatenate([np.roll(v, -1, axis=0) for v in shape.vertex_loops()])
    caps = shapely.linestrings(np.stack([start, end], axis=1)[shape.cap_edges()])
    size = float(np.hypot(*np.ptp(start, axis=0)))
    d = shapely.distance(shapely.points(points)[:, None], caps[None, :])
    return np.any(d <= 1e-9 * size, axis=1)


@pytest.mark.parametrize("normal", [[1, 0, 0], [0, 1, 0]])
def test_robot_link_section_is_closed_by_caps_without_contacts(normal: list[int]) -> None:
    with pytest.raises(InputError, match=r"open boundary: \d+ loose end.*largest gap is"):
        make("mesh-section", file=LINK7, normal=normal, close="none")
    shape = make("mesh-section", file=LINK7, normal=normal)
    caps = shape.caps()
    assert len(caps) > 0 and np.all(caps[:, 1] > caps[:, 0])
    frac = 1 - shape.material_length / shape.perimeter
    assert 0 < frac < 0.05
    assert any(f"{frac:.1%} of the outline" in n for n in shape.notes)
    for c in (uniform(shape, 400), random_sampler(shape, 400, seed=1)):
        assert not _on_caps(shape, c.points).any()
        assert_inward(c, rel_step=1e-6)  # thin walls: a short step
    # the cap edges' points are on caps: the check can fail
    e = np.nonzero(shape.cap_edges())[0][0]
    mid = (
        np.concatenate(shape.vertex_loops())[e]
        + np.concatenate(shape.vertex_loops())[(e + 1) % len(np.concatenate(shape.vertex_loops()))]
    ) / 2
    assert _on_caps(shape, mid[None])[0]


def test_mug_section_is_closed_and_keeps_its_hole() -> None:
    with pytest.raises(InputError, match="open boundary"):
        make("mesh-section", file=MUG, normal=[1, 0, 0], close="none")
    shape = make("mesh-section", file=MUG, normal=[1, 0, 0])
    assert shape.parts == (2,)  # the handle's hole is kept
    assert shape.material_length <= shape.perimeter


def test_a_capped_section_runs_end_to_end() -> None:
    cfg = {
        "object": {"type": "mesh-section", "file": LINK7, "normal": [1, 0, 0]},
        "contacts": {"sampler": "uniform", "count": 60},
        "fans": {"friction": "1120/6351"},
        "closure": {"enumerator": "findfg"},
    }
    result = run_pipeline(cfg)
    assert len(result.grasps) > 0
    assert any("closed across holes" in n for n in result.object_notes)
    assert 0 < result.contacts.meta["cap_fraction"] < 0.05


def test_consistent_winding_undoes_random_flips() -> None:
    mesh = load_mesh(LINK7)
    mesh.merge_vertices()
    assert mesh.is_winding_consistent
    rng = np.random.default_rng(0)
    flipped = mesh.faces.copy()
    which = rng.random(len(flipped)) < 0.3
    flipped[which] = flipped[which][:, ::-1]
    assert not trimesh.Trimesh(mesh.vertices, flipped, process=False).is_winding_consistent
    fixed = consistent_winding(flipped)
    assert trimesh.Trimesh(mesh.vertices, fixed, process=False).is_winding_consistent
    # each face is the original, or every face of its surface is reversed
    same = np.all(fixed == mesh.faces, axis=1)
    assert same.all() or (~same).all()


@pytest.mark.parametrize("normal", [[0, 0, 1], [1, 0, 0], [0.3, -0.5, 0.8]])
def test_silhouette_of_a_closed_mesh_from_one_side_is_the_full_union(normal) -> None:
    mesh = trimesh.creation.torus(1.0, 0.4, major_sections=24, minor_sections=12)
    assert is_cycle(np.asarray(mesh.faces))
    n = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    f = plane_frame(mesh.bounds.mean(axis=0), n, None)
    v2 = (mesh.vertices @ f[:3, :3].T + f[:3, 3])[:, :2]
    got, _ = triangle_union(v2, mesh.faces, "torus")
    want = shapely.union_all(shapely.polygons(v2[mesh.faces]))
    assert got.area == pytest.approx(want.area, rel=1e-9)
    assert shapely.symmetric_difference(got, want).area <= 1e-9 * want.area


def test_silhouette_of_an_open_mesh_keeps_both_sides() -> None:
    # a closed box without its top: not a cycle, so back faces are kept
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    keep = ~np.all(box.vertices[box.faces][:, :, 2] > 0.49, axis=1)
    faces = box.faces[keep]
    assert not is_cycle(faces)
    v2 = box.vertices[:, [0, 2]]  # seen along y
    got, _ = triangle_union(v2, faces, "box")
    assert got.area == pytest.approx(1.0, rel=1e-12)


def test_grasps_of_a_section_and_a_silhouette_in_the_mesh_frame() -> None:
    mesh = load_mesh(LINK7)
    for kind, normal, x_axis in [
        ("mesh-section", [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ("mesh-section", [0.0, 0.6, 0.8], None),
        ("mesh-silhouette", [0.0, 0.0, 1.0], None),
    ]:
        obj = {"type": kind, "file": LINK7, "normal": normal, "scale": 100.0}
        if x_axis is not None:
            obj["x_axis"] = x_axis
        cfg = {
            "object": obj,
            "contacts": {"sampler": "uniform", "count": 40},
            "fans": {"friction": "1120/6351"},
            "rank": {"top": 3},
        }
        result = run_pipeline(cfg)
        p3, n3 = result.contacts_3d()
        n = np.asarray(normal) / np.linalg.norm(normal)
        assert np.allclose(np.linalg.norm(n3, axis=1), 1.0)
        assert np.allclose(n3 @ n, 0.0, atol=1e-12)  # normals lie in the plane
        origin = mesh.bounds.mean(axis=0)
        assert np.allclose((p3 - origin) @ n, 0.0, atol=1e-12)  # points on the plane
        if kind == "mesh-section":  # a section's contacts lie on the mesh's cut
            lines = trimesh.intersections.mesh_plane(mesh, n, origin)
            a, d = lines[:, 0], lines[:, 1] - lines[:, 0]
            w = p3[:, None, :] - a[None]
            t = np.clip(np.einsum("pkj,kj->pk", w, d) / np.einsum("kj,kj->k", d, d), 0, 1)
            dist = np.linalg.norm(w - t[..., None] * d[None], axis=2).min(axis=1)
            size = np.linalg.norm(mesh.extents)
            assert np.median(dist) < 1e-12 * size
            assert dist.max() < 1e-3 * size  # seams joined within the gap tolerance
            assert result.approach is None
        else:
            assert np.allclose(result.approach, -n)
        top = result.top_3d()
        assert len(top) == 3 and all(len(g) == 3 for g in top)
        i = top[0][0]["contact"]
        assert np.allclose(top[0][0]["point"], p3[i]) and np.allclose(top[0][0]["normal"], n3[i])
    planar = run_pipeline({"object": {"type": "ellipse"}, "contacts": {"count": 20}})
    assert planar.frame is None and planar.top_3d() == []
    with pytest.raises(ValueError, match="planar"):
        planar.contacts_3d()


def test_the_log_stores_the_frame_and_the_caps(tmp_path: Path) -> None:
    cfg = {
        "object": {"type": "mesh-section", "file": LINK7, "normal": [1, 0, 0]},
        "contacts": {"sampler": "uniform", "count": 30},
        "fans": {"friction": "1120/6351"},
    }
    result = run_pipeline(cfg, out=str(tmp_path / "run.mcap"))
    summary = read_run_log(result.log_path).stages["object"]["summary"]
    assert np.array_equal(np.array(summary["frame"]), result.frame)
    back = read_run(result.log_path)  # the RunResult read back keeps the frame
    assert np.array_equal(back.frame, result.frame) and back.approach is None
    assert back.top_3d() == result.top_3d()
    assert "approach" not in summary
    caps = np.array(summary["caps"])
    assert len(caps) > 0 and 0 < summary["cap_fraction"] < 0.05


def test_the_batch_row_gives_the_top_grasps_in_the_mesh_frame(tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    cfg = resolve_config(
        {
            "object": {"type": "mesh-silhouette", "file": LINK7},
            "contacts": {"sampler": "uniform", "count": 30},
            "fans": {"friction": "1120/6351"},
            "rank": {"top": 2},
        }
    )
    log = str(tmp_path / "link7.mcap")
    row = run_object({"object": LINK7, "config": cfg, "log": log, "max_file_mb": None})
    assert row["status"] == "ok"
    want = read_run(log).top_3d()
    assert row["top_3d"] == [[c["point"] + c["normal"] for c in g] for g in want]
    assert len(row["top_3d"]) == 2
    # a summary written before the column existed reads back with it null
    old = {c: [row[c]] for c in COLUMNS if c != "top_3d"}
    pq.write_table(pa.table(old), tmp_path / "old.parquet")
    (back,) = read_summary(tmp_path / "old.parquet")
    assert back["top_3d"] is None and back["top"] == row["top"]


def test_silhouette_of_a_closed_mesh_with_split_vertices_is_seen_closed() -> None:
    # a visual mesh splits vertices along texture seams: the same surface, closed in space
    mesh = trimesh.creation.torus(1.0, 0.4, major_sections=24, minor_sections=12)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces).copy()
    half = np.arange(len(f)) < len(f) // 2
    v = np.concatenate([v, v])  # the second half of the faces uses copies
    f[~half] += len(mesh.vertices)
    assert not is_cycle(f)
    same = np.unique(v, axis=0, return_inverse=True)[1].reshape(-1)
    assert is_cycle(same[f])
    v2 = v[:, :2]
    got, _ = triangle_union(v2, f, "seams", same_3d=same)
    want = shapely.union_all(shapely.polygons(v2[f]))
    assert got.area == pytest.approx(want.area, rel=1e-9)


def test_cap_pieces_split_the_outline_into_material_and_dashes() -> None:
    from fcgrasp.shape import cap_pieces

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    material, dashes = cap_pieces((square,), np.array([[1.0, 2.0]]), 0.1)  # edge 1 is a cap
    assert len(material) == 1
    assert np.array_equal(material[0], square[[2, 3, 0, 1]])  # edges 2, 3, 0 in order
    assert len(dashes) == 10 and all(np.allclose(d[:, 0], 1.0) for d in dashes)
    assert sum(float(np.hypot(*(d[1] - d[0]))) for d in dashes) == pytest.approx(0.5)
    whole, none = cap_pieces((square,), np.zeros((0, 2)), 0.1)
    assert none == [] and np.array_equal(whole[0], np.vstack([square, square[:1]]))


def test_replay_draws_the_caps_dashed(tmp_path: Path) -> None:
    import rerun as rr
    from fcgrasp._replay import log_to_rerun

    cfg = {
        "object": {"type": "mesh-section", "file": LINK7, "normal": [1, 0, 0]},
        "contacts": {"sampler": "uniform", "count": 20},
        "fans": {"friction": "1120/6351"},
    }
    result = run_pipeline(cfg, out=str(tmp_path / "run.mcap"))
    log = read_run_log(result.log_path)
    rec = rr.RecordingStream("fcgrasp-test-caps")
    rec.save(str(tmp_path / "caps.rrd"))
    counts = log_to_rerun(rec, log, np.asarray(result.top))
    rec.flush()
    assert counts["cap_dashes"] > 0


def _collision(p: np.ndarray) -> np.ndarray:
    """A point other than the 2-D point ``p`` whose bit mix in ``point_ids`` is p's."""
    k, s = np.uint64(0x9E3779B97F4A7C15), np.uint64(29)
    bits = np.array([p], dtype=np.float64).view(np.uint64)[0]
    with np.errstate(over="ignore"):
        h1 = bits[0] * k
        target = h1 ^ (bits[1] + (h1 >> s))
        for x in np.linspace(1.0, 2.0, 64):
            hx = np.array([x]).view(np.uint64)[0] * k
            y = np.array([(target ^ hx) - (hx >> s)], dtype=np.uint64).view(np.float64)[0]
            if np.isfinite(y) and x != p[0]:
                return np.array([x, y])
    raise AssertionError("no collision found")


def test_point_ids_group_exactly_equal_points_even_on_a_collision() -> None:
    from fcgrasp_builtin.shapes.silhouettes import point_ids

    v = np.asarray(load_mesh(LINK7).vertices, dtype=np.float64)
    v = np.concatenate([v, v[::3], [[0.0, 0.0, 0.0], [-0.0, 0.0, -0.0]]])
    pts, ids = point_ids(v)
    want, inv = np.unique(v + 0.0, axis=0, return_inverse=True)
    assert len(pts) == len(want) and np.array_equal(pts[ids], v + 0.0)
    assert len(np.unique(np.stack([ids, inv.reshape(-1)], axis=1), axis=0)) == len(want)
    p = np.array([0.25, -1.5])
    q = _collision(p)
    two = np.array([p, q, p])
    pts, ids = point_ids(two)  # one mix, two points: the lexicographic fallback decides
    assert len(pts) == 2 and ids[0] == ids[2] != ids[1]
