"""Replay of run logs into rerun: headless (--save), verified, read back; bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import fcgrasp
import numpy as np
import pytest
from fcgrasp import rank_grasps
from fcgrasp._cli import main
from fcgrasp._replay import hull_triangles
from fcgrasp._replay.object_view import LABEL_GAP, grasp_labels
from fcgrasp._replay.wrench_view import inner_radius
from fcgrasp.plan import STAGES
from rerun.chunk import RrdReader

RERUN = Path(sys.executable).with_name("rerun")


@pytest.fixture(scope="module")
def logged(tmp_path_factory) -> tuple[Path, fcgrasp.RunResult]:
    out = tmp_path_factory.mktemp("log") / "default.mcap"
    return out, fcgrasp.run_pipeline(out=str(out))  # the default run


@pytest.fixture(scope="module")
def small_logged(tmp_path_factory) -> tuple[Path, fcgrasp.RunResult]:
    """A 24-contact run: replaying every one of its grasps stays fast."""
    out = tmp_path_factory.mktemp("log") / "small.mcap"
    return out, fcgrasp.run_pipeline({"contacts": {"count": 24}}, out=str(out))


def read_rrd(path: Path) -> dict[str, dict[str, list]]:
    """entity -> column -> list of per-row values (static and temporal rows together)."""
    table: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            table[chunk.entity_path][name] += batch.column(name).to_pylist()
    return table


def verify(path: Path) -> None:
    done = subprocess.run(
        [str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert "verified without error" in done.stdout + done.stderr


def test_replay_saves_verified_rrd_with_expected_entities(logged, tmp_path, capsys) -> None:
    log, result = logged
    rrd = tmp_path / "replay.rrd"
    assert main(["replay", str(log), "--save", str(rrd)]) == 0
    assert "ranked" in capsys.readouterr().out
    verify(rrd)
    assert RrdReader(rrd).blueprints(), "the blueprint is saved with the recording"
    t = read_rrd(rrd)
    n, g = len(result.contacts), result.grasps
    k = min(100, len(g))
    assert len(t["/object/contacts"]["Points2D:positions"][0]) == n
    assert len(t["/object/all/normals"]["Arrows2D:vectors"][0]) == n
    assert len(t["/object/all/cones"]["LineStrips2D:strips"][0]) == n
    assert len(t["/object/outline"]["LineStrips2D:strips"][0]) == len(result.contacts.outline)
    assert not [e for e in t if e.startswith("/wrench_space/all")]  # fans only on request
    # the rank timeline: one selected grasp per rank, best first, from rank 1
    assert t["/object/grasp/triangle"]["rank"] == list(range(1, k + 1))
    assert [len(v) for v in t["/wrench_space/grasp/wrenches"]["Arrows3D:vectors"]] == [6] * k
    hulls = t["/wrench_space/grasp/hull"]
    assert len(hulls["rank"]) == k and all(len(v) == 6 for v in hulls["Mesh3D:vertex_positions"])
    assert all(len(f) >= 4 for f in hulls["Mesh3D:triangle_indices"])  # a solid per grasp
    best = g.triples[result.top[0]]
    got = np.array(t["/object/grasp/contacts"]["Points2D:positions"][0])
    assert np.array_equal(got, result.contacts.points[best].astype(np.float32))
    scores = np.concatenate(t["/plots/score_by_rank"]["Scalars:scalars"][-k:])
    assert np.array_equal(scores, np.sort(g.scores)[::-1][:k])
    (hist,) = t["/plots/score_histogram"]["BarChart:values"][0]  # a tensor
    assert sum(hist["buffer"]) == len(g)
    # one bar per stage, at its position in run order, of its time in ms
    for x, stage in enumerate(STAGES):
        (bar,) = t[f"/plots/stage_timings/{stage}"]["BarChart:values"][0]
        assert bar["buffer"] == [pytest.approx(result.timings[stage] * 1e3)]
        assert t[f"/plots/stage_timings/{stage}"]["BarChart:abscissa"][0][0]["buffer"] == [x]
    # the wrench space: the epsilon ball's radius is the score, and it touches the hull
    balls = t["/wrench_space/grasp/epsilon"]
    radii = np.array([b[0][0] for b in balls["Ellipsoids3D:half_sizes"]])
    assert balls["rank"] == list(range(1, k + 1))
    assert np.allclose(radii, np.sort(g.scores)[::-1][:k], rtol=1e-6)
    six = np.array(hulls["Mesh3D:vertex_positions"], dtype=np.float64)
    faces = np.concatenate([np.array(f) for f in hulls["Mesh3D:triangle_indices"]])
    counts = np.array([len(f) for f in hulls["Mesh3D:triangle_indices"]])
    assert np.allclose(inner_radius(six, faces, counts), radii, rtol=1e-5)
    edges = t["/wrench_space/grasp/hull_edges"]["LineStrips3D:strips"]
    assert all(
        len(e) == 3 * len(f) // 2
        for e, f in zip(edges, hulls["Mesh3D:triangle_indices"], strict=True)
    )
    summary = t["/summary"]["TextDocument:text"][0][0]
    assert f"K = {len(g)}" in summary
    # the selected grasp's robustness: its margin in the summary, its regions on the outline
    best_row = result.top[0]
    margin = rank_grasps(result.fans, g, "friction-margin").scores[best_row]
    assert f"friction margin {np.degrees(margin):.4f} deg" in summary
    icr = rank_grasps(result.fans, g, "icr").scores[g.triples.tolist().index(best.tolist())]
    assert f"independent contact regions: {int(icr)} contact steps" in summary
    regions = t["/object/grasp/regions"]
    assert regions["rank"] == list(range(1, k + 1)) and len(regions["LineStrips2D:strips"][0]) == 3
    assert [len(s) for s in regions["LineStrips2D:strips"][0]] == [2 * int(icr) + 1] * 3
    doc = (Path(__file__).parents[1] / "docs" / "replay.md").read_text()
    for entity in t:
        if entity.startswith("/plots/stage_timings/"):
            entity = "/plots/stage_timings/<stage>"  # one entity per stage
        if not entity.startswith("/__"):
            assert f"`{entity}`" in doc, f"{entity} is not documented in docs/replay.md"


def test_replay_all_ranked_all_fans_and_no_overwrite(small_logged, tmp_path, capsys) -> None:
    log, result = small_logged
    rrd = tmp_path / "all.rrd"
    assert main(["replay", str(log), "--save", str(rrd), "--ranked", "0", "--all-fans"]) == 0
    verify(rrd)
    t = read_rrd(rrd)
    n = len(result.contacts)
    assert len(t["/object/grasp/triangle"]["rank"]) == len(result.grasps)
    assert len(t["/wrench_space/all/fans"]["Mesh3D:triangle_indices"][0]) == n
    assert len(t["/wrench_space/all/fan_edges"]["LineStrips3D:strips"][0]) == n
    before = rrd.read_bytes()
    assert main(["replay", str(log), "--save", str(rrd)]) == 2
    assert "exists" in capsys.readouterr().err and rrd.read_bytes() == before


def test_replay_of_failed_run_shows_what_was_logged(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(fcgrasp.pipeline, "build_fans_of", lambda *a, **k: 1 / 0)
    log = tmp_path / "failed.mcap"
    with pytest.raises(fcgrasp.RunFailed) as e:
        fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(log))
    assert isinstance(e.value.cause, ZeroDivisionError) and e.value.stage == "fans"
    rrd = tmp_path / "failed.rrd"
    assert main(["replay", str(log), "--save", str(rrd)]) == 0
    verify(rrd)
    t = read_rrd(rrd)
    assert len(t["/object/contacts"]["Points2D:positions"][0]) == 12
    assert "/wrench_space/axes" not in t and "/object/grasp/triangle" not in t
    assert "failed at stage fans" in t["/summary"]["TextDocument:text"][0][0]


def test_replay_bad_input_errors_and_writes_nothing(logged, tmp_path, capsys) -> None:
    log, _ = logged
    text = tmp_path / "text.mcap"
    text.write_text("not an mcap\n" * 20)
    truncated = tmp_path / "truncated.mcap"
    truncated.write_bytes(log.read_bytes()[: log.stat().st_size * 2 // 3])
    other = tmp_path / "other.mcap"
    from mcap.writer import Writer

    with open(other, "wb") as f:
        w = Writer(f)
        w.start(profile="ros1", library="another-logger")
        w.finish()
    for bad, msg in [(text, "not an MCAP"), (truncated, "truncated"), (other, "another-logger")]:
        out = tmp_path / "out.rrd"
        assert main(["replay", str(bad), "--save", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("fcgrasp: error: ") and msg in err and str(bad) in err
        assert not out.exists()
    assert sorted(os.listdir(tmp_path)) == ["other.mcap", "text.mcap", "truncated.mcap"]


def test_replay_needs_exactly_one_mode(logged, tmp_path, capsys) -> None:
    assert (
        main(["replay", str(logged[0]), "--save", str(tmp_path / "x.rrd"), "--ranked", "-1"]) == 2
    )
    assert "--ranked: must be >= 0" in capsys.readouterr().err and not os.listdir(tmp_path)
    with pytest.raises(SystemExit):
        main(["replay", str(logged[0])])
    with pytest.raises(SystemExit):
        main(["replay", str(logged[0]), "--spawn", "--serve-web"])


def test_hull_triangles_bound_the_convex_hull() -> None:
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(7)
    sets = rng.normal(size=(20, 6, 3))
    faces, counts = hull_triangles(sets)
    assert counts.sum() == len(faces)
    for pts, f in zip(sets, np.split(faces, np.cumsum(counts)[:-1]), strict=True):
        a, b, c = (pts[f[:, i]] for i in range(3))
        volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6  # outward faces: > 0
        assert volume == pytest.approx(ConvexHull(pts).volume, rel=1e-9)
        edges = {(int(u), int(v)) for t in f for u, v in zip(t, np.roll(t, -1), strict=True)}
        assert all((v, u) in edges for u, v in edges)  # closed, consistently oriented


def test_hull_of_every_force_closure_grasp_holds_the_origin(logged) -> None:
    _, result = logged
    w = result.fans.wrenches[result.grasps.triples].reshape(-1, 6, 3)
    w = w / np.linalg.norm(w, axis=2, keepdims=True)
    faces, counts = hull_triangles(w)
    owner = np.repeat(np.arange(len(w)), counts)
    a, b, c = (w[owner, faces[:, i]] for i in range(3))
    origin_side = -np.einsum("ij,ij->i", np.cross(b - a, c - a), a)  # side of 0 to each face
    assert (origin_side < 0).all()  # strictly inside: what force closure means


def test_replay_spawn_without_display_is_one_line(small_logged) -> None:
    log, _ = small_logged
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("WAYLAND_SOCKET", None)
    fcgrasp_exe = Path(sys.executable).with_name("fcgrasp")
    done = subprocess.run(
        [str(fcgrasp_exe), "replay", str(log), "--spawn"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("fcgrasp: error: replay --spawn: no display")
    assert "--save" in lines[0]


def test_grasp_labels_never_collide() -> None:
    pts = np.array([[0.0, 0.0], [0.01, 0.0], [1.0, 0.0]])
    labels = grasp_labels(pts, np.array([101, 102, 150]), gap=0.05)
    assert [text for _, text in labels] == ["101, 102", "150"]
    rng = np.random.default_rng(2)
    for _ in range(200):
        p = rng.uniform(size=(3, 2))
        placed = [q for q, _ in grasp_labels(p, np.arange(3), LABEL_GAP)]
        gaps = [np.hypot(*(a - b)) for i, a in enumerate(placed) for b in placed[i + 1 :]]
        assert all(d >= LABEL_GAP for d in gaps)
