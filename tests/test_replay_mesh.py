"""A mesh-made object in the run log (``/fcgrasp/mesh``, format 4) and in the replay's 3-D
mesh view (``/mesh``): the triangles travel in the log, the grasp sits on the mesh where
``RunResult.contacts_3d`` puts it, and a silhouette shows its approach direction."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import fcgrasp
import numpy as np
import pytest
import trimesh
from fcgrasp import runlog
from fcgrasp.runlog._solid import MAX_FACES, decimate
from mcap.reader import make_reader
from rerun.chunk import RrdReader
from test_replay import read_rrd

ROOT = Path(__file__).parents[1]
BOTTLE = ROOT / "examples" / "meshes" / "bottle.stl"  # robosuite's, licence beside it
BREAD = ROOT / "examples" / "meshes" / "bread.stl"
RERUN = Path(sys.executable).with_name("rerun")


def run(tmp: Path, kind: str, mesh: Path, normal: list[float]) -> tuple[Path, fcgrasp.RunResult]:
    out = tmp / f"{kind}.mcap"
    cfg = {
        "object": {"type": kind, "file": str(mesh), "normal": normal},
        "contacts": {"sampler": "uniform", "count": 30, "seed": 0},
        "rank": {"metric": "epsilon", "top": 5},
    }
    return out, fcgrasp.run_pipeline(cfg, out=str(out))


@pytest.fixture(scope="module")
def silhouette(tmp_path_factory) -> tuple[Path, fcgrasp.RunResult]:
    return run(tmp_path_factory.mktemp("sil"), "mesh-silhouette", BOTTLE, [1.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def section(tmp_path_factory) -> tuple[Path, fcgrasp.RunResult]:
    return run(tmp_path_factory.mktemp("sec"), "mesh-section", BREAD, [0.0, 0.0, 1.0])


def topic_bytes(path: Path, topic: str) -> int:
    with open(path, "rb") as f:
        return sum(len(m.data) for _, ch, m in make_reader(f).iter_messages() if ch.topic == topic)


def test_the_log_holds_the_mesh_as_loaded(silhouette) -> None:
    path, result = silhouette
    log = fcgrasp.read_run_log(path)
    mesh = trimesh.load(BOTTLE, force="mesh")
    v, f = log.mesh
    assert np.array_equal(f, np.asarray(mesh.faces))  # small: logged whole
    assert np.array_equal(v, np.asarray(mesh.vertices, dtype=np.float32).astype(np.float64))
    assert np.array_equal(log.frame, result.frame) and np.array_equal(log.approach, [-1, 0, 0])
    # the mesh costs little: its message against the whole log
    assert topic_bytes(path, "/fcgrasp/mesh") <= 0.1 * os.path.getsize(path)
    assert fcgrasp.read_run_log(path).info["format_version"] == 4


def test_a_planar_run_logs_no_mesh_and_a_format_3_log_reads(tmp_path, monkeypatch) -> None:
    out = tmp_path / "planar.mcap"
    fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(out))
    assert topic_bytes(out, "/fcgrasp/mesh") == 0 and fcgrasp.read_run_log(out).mesh is None
    monkeypatch.setattr(runlog._writer, "FORMAT_VERSION", 3)  # a log before /fcgrasp/mesh
    old = tmp_path / "format3.mcap"
    fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(old))
    monkeypatch.undo()
    assert fcgrasp.read_run(old).grasps.triples.shape[1] == 3


def test_decimate_keeps_a_large_mesh_small_and_in_place() -> None:
    big = trimesh.creation.icosphere(subdivisions=5)  # 20 480 triangles
    big.apply_scale([1.0, 0.6, 0.4])
    v, f = decimate(big.vertices, big.faces)
    assert 100 < len(f) <= MAX_FACES and f.max() < len(v)
    assert (f[:, 0] != f[:, 1]).all() and (f[:, 1] != f[:, 2]).all() and (f[:, 0] != f[:, 2]).all()
    # every kept vertex is a mean of the sphere's vertices in one cell: on it, near
    r = np.linalg.norm(v / [1.0, 0.6, 0.4], axis=1)
    assert np.abs(r - 1).max() < 0.1
    assert np.allclose(v.min(axis=0), big.bounds[0], atol=0.06)
    small = decimate(big.vertices, big.faces, 300)[1]
    assert 10 < len(small) <= 300


def test_replay_shows_the_mesh_with_the_grasp(silhouette, section, tmp_path) -> None:
    doc = (ROOT / "docs" / "replay.md").read_text()
    for (path, result), approach in ((silhouette, True), (section, False)):
        rrd = tmp_path / f"{path.stem}.rrd"
        counts = fcgrasp.replay(path, save=rrd)
        done = subprocess.run([str(RERUN), "rrd", "verify", str(rrd)], capture_output=True)
        assert done.returncode == 0, done.stderr
        t = read_rrd(rrd)
        v, f = fcgrasp.read_run_log(path).mesh
        assert counts["mesh_faces"] == len(f)
        assert len(t["/mesh/solid"]["Mesh3D:vertex_positions"][0]) == len(v)
        assert len(t["/mesh/solid"]["Mesh3D:triangle_indices"][0]) == len(f)
        p3, n3 = result.contacts_3d()
        assert len(t["/mesh/contacts"]["Points3D:positions"][0]) == len(p3)
        best = result.grasps.triples[result.top[0]]
        grasp = t["/mesh/grasp/contacts"]
        assert grasp["rank"][0] == 1
        assert np.allclose(grasp["Points3D:positions"][0], p3[best], atol=1e-6)
        normals = np.array(t["/mesh/grasp/normals"]["Arrows3D:vectors"][0])
        assert np.allclose(normals / np.linalg.norm(normals, axis=1)[:, None], n3[best], atol=1e-5)
        # a section's contacts lie on the mesh's surface (the cut runs through it)
        if not approach:
            mesh = trimesh.load(BREAD, force="mesh")
            f = result.frame  # the plane: through f(0, 0, 0), normal f's z column
            seg = trimesh.intersections.mesh_plane(mesh, f[:3, 2], f[:3, 3])  # (m, 2, 3)
            a, d = seg[:, 0], seg[:, 1] - seg[:, 0]
            for q in p3[best]:  # distance to the nearest segment of the cut
                u = np.clip(((q - a) * d).sum(1) / (d * d).sum(1), 0.0, 1.0)
                dist = np.linalg.norm(a + u[:, None] * d - q, axis=1).min()
                assert dist < 1e-6 * np.linalg.norm(mesh.extents)
        arrows = t.get("/mesh/grasp/approach")
        if approach:
            (vec,) = arrows["Arrows3D:vectors"][0]
            assert np.allclose(np.array(vec) / np.linalg.norm(vec), result.approach, atol=1e-6)
        else:
            assert arrows is None
        for entity in t:
            if entity.startswith("/mesh"):
                assert f"`{entity}`" in doc, f"{entity} is not documented in docs/replay.md"
        assert RrdReader(rrd).blueprints()


def test_the_mesh_view_puts_each_cut_on_its_own_plane(tmp_path) -> None:
    """Several cuts (``levels``): every contact of the mesh view is where ``contacts_3d`` puts
    it, by its own cut's transform (the cuts lie at different heights), and so is the
    best grasp."""
    out = tmp_path / "levels.mcap"
    cfg = {
        "object": {"type": "mesh-section", "file": str(BREAD), "normal": [0, 0, 1], "levels": 3},
        "contacts": {"sampler": "uniform", "count": 45, "seed": 0},
        "rank": {"metric": "epsilon", "top": 5},
    }
    result = fcgrasp.run_pipeline(cfg, out=str(out))
    assert len(result.cut_frames) == 3
    counts = fcgrasp.replay(out, save=tmp_path / "levels.rrd")
    assert counts["mesh_faces"] > 0
    t = read_rrd(tmp_path / "levels.rrd")
    p3, _ = result.contacts_3d()
    shown = np.array(t["/mesh/contacts"]["Points3D:positions"][0])
    assert np.allclose(shown, p3, atol=1e-5)
    assert len(np.unique(np.round(p3[:, 2], 6))) == 3  # three planes, not one
    best = result.grasps.triples[result.top[0]]
    assert np.allclose(t["/mesh/grasp/contacts"]["Points3D:positions"][0], p3[best], atol=1e-5)
