"""The run log's /foxglove/* channels: decoded with Foxglove's own schema package, converted
by rerun's MCAP importer into real views, bounded in size, never in the way of the record."""

from __future__ import annotations

import io
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import fcgrasp
import fcgrasp.runlog as runlog
import numpy as np
import pytest
from fcgrasp.runlog import RunLogWriter, read_run, read_run_log
from fcgrasp.runlog._foxglove import SCENE_GRASPS
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PointCloud_pb2 import PointCloud
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from PIL import Image
from rerun.chunk import RrdReader

RERUN = Path(sys.executable).with_name("rerun")
SMALL = {"name": "small", "contacts": {"count": 24}}
CLASSES = {
    "/foxglove/scene": SceneUpdate,
    "/foxglove/contacts": PointCloud,
    "/foxglove/normals": PosesInFrame,
    "/foxglove/log": Log,
    "/foxglove/picture": CompressedImage,
}


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> tuple[Path, fcgrasp.RunResult]:
    out = tmp_path_factory.mktemp("fg") / "small.mcap"
    return out, fcgrasp.run_pipeline(SMALL, out=str(out))


def foxglove_messages(path: Path) -> dict[str, list]:
    """topic -> the decoded messages of each /foxglove/* channel, in log order, decoded with
    the classes of foxglove-schemas-protobuf (not with the file's own descriptors)."""
    out: dict[str, list] = defaultdict(list)
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            if channel.topic.startswith("/foxglove/"):
                cls = CLASSES[channel.topic]
                assert schema.name == cls.DESCRIPTOR.full_name and schema.encoding == "protobuf"
                assert channel.message_encoding == "protobuf"
                out[channel.topic].append(cls.FromString(message.data))
    return out


def test_foxglove_channels_decode_with_the_schema_package(small) -> None:
    log, result = small
    c, g = result.contacts, result.grasps
    m = foxglove_messages(log)
    assert set(m) == set(CLASSES)
    (cloud,) = m["/foxglove/contacts"]
    assert cloud.frame_id == "object" and cloud.point_stride == 24
    assert [f.name for f in cloud.fields] == ["x", "y", "z"]
    xyz = np.frombuffer(cloud.data, dtype="<f8").reshape(-1, 3)
    assert np.array_equal(xyz[:, :2], c.points) and not xyz[:, 2].any()
    (poses,) = m["/foxglove/normals"]
    q = np.array([[p.orientation.z, p.orientation.w] for p in poses.poses])
    angle = 2 * np.arctan2(q[:, 0], q[:, 1])
    unit = c.normals / np.linalg.norm(c.normals, axis=1, keepdims=True)
    assert np.allclose(np.stack([np.cos(angle), np.sin(angle)], 1), unit, atol=1e-12)
    entities = {e.id: e for update in m["/foxglove/scene"] for e in update.entities}
    k = min(SCENE_GRASPS, len(result.top))
    assert set(entities) == {"outline", "cones"} | {f"grasp-{r}" for r in range(1, k + 1)}
    assert len(entities["outline"].lines) == len(c.outline)
    assert len(entities["cones"].triangles[0].points) == 3 * len(c)
    best = entities["grasp-1"]
    xy = np.array([[p.x, p.y] for p in best.lines[0].points])
    assert np.array_equal(xy, c.points[g.triples[result.top[0]]])
    assert best.texts[0].text.startswith("#1 (") and f"{g.scores[result.top[0]]:.4g}" in (
        best.texts[0].text
    )
    assert m["/foxglove/log"][-1].message == "run finished"
    assert m["/foxglove/log"][-1].level == Log.INFO
    (pic,) = m["/foxglove/picture"]
    assert pic.format == "png"
    with Image.open(io.BytesIO(pic.data)) as img:
        assert img.format == "PNG" and img.size[0] >= 400
    # the record read back is untouched by the extra channels
    assert np.array_equal(read_run(log).grasps.triples, g.triples)


def test_rerun_mcap_importer_turns_foxglove_channels_into_views(small, tmp_path) -> None:
    """`rerun mcap convert` then `rerun rrd print`: Points3D, TextLog and EncodedImage from
    the foxglove channels; fcgrasp's own channels stay generic structs (docs/log-format.md)."""
    log, result = small
    rrd = tmp_path / "run.rrd"
    done = subprocess.run(
        [str(RERUN), "mcap", "convert", str(log), "-o", str(rrd)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    printed = subprocess.run(
        [str(RERUN), "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=120
    )
    assert printed.returncode == 0, printed.stderr
    lines = printed.stdout.splitlines()

    def columns(entity: str) -> str:
        return " ".join(ln for ln in lines if f" - {entity} - " in ln)

    assert "Points3D:positions" in columns("/foxglove/contacts")
    assert "TextLog:text" in columns("/foxglove/log")
    assert "EncodedImage:blob" in columns("/foxglove/picture")
    t: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if ":" in name:  # components (timeline columns are nanosecond timestamps)
                t[chunk.entity_path][name] += batch.column(name).to_pylist()
    (points,) = t["/foxglove/contacts"]["Points3D:positions"]
    assert np.allclose(np.array(points)[:, :2], result.contacts.points)
    assert "run finished" in t["/foxglove/log"]["TextLog:text"][-1]
    (blob,) = t["/foxglove/picture"]["EncodedImage:blob"]
    assert bytes(np.array(blob[0], dtype=np.uint8)[:8]) == b"\x89PNG\r\n\x1a\n"
    # fcgrasp's own channels: the importer knows nothing of them (generic structs only)
    assert any(c.startswith("fcgrasp.Outline") for c in t["/fcgrasp/outline"])
    ours = [e for e in t if e.startswith("/fcgrasp/")]
    assert not any(c.startswith(("Points", "LineStrips")) for e in ours for c in t[e])


def test_a_scene_holds_the_best_grasps_only(tmp_path) -> None:
    """Millions of grasps do not go into a scene: at most SCENE_GRASPS, best first."""
    rng = np.random.default_rng(5)
    n = 40
    contacts = fcgrasp.Contacts(rng.normal(size=(n, 2)), rng.normal(size=(n, 2)))
    fans = fcgrasp.api.build_fans_for(contacts, 0.3)
    triples = np.array([t for t in np.ndindex(n, n, n) if t[0] < t[1] < t[2]][:5000])
    scores = rng.normal(size=len(triples))
    w = RunLogWriter(tmp_path / "many.mcap")
    w.log_run_info({}, "many")
    w.log_stage("contacts", contacts, 0.1)
    w.log_stage("fans", fans, 0.1)
    w.log_stage("closure", fcgrasp.Grasps(triples, n=n), 0.1)
    w.log_stage("rank", scores, 0.1)
    top = np.argsort(-scores, kind="stable")[:500]
    w.log_top(top)
    w.finish()
    m = foxglove_messages(tmp_path / "many.mcap")
    grasps = [e for u in m["/foxglove/scene"] for e in u.entities if e.id.startswith("grasp-")]
    assert [e.id for e in grasps] == [f"grasp-{r}" for r in range(1, SCENE_GRASPS + 1)]
    for e, row in zip(grasps, top, strict=False):
        xy = np.array([[p.x, p.y] for p in e.lines[0].points])
        assert np.array_equal(xy, contacts.points[triples[row]])


def test_a_picture_that_cannot_be_drawn_costs_only_the_picture(tmp_path, monkeypatch) -> None:
    def broken(*args, **kwargs):
        raise RuntimeError("no renderer")

    monkeypatch.setattr(runlog._writer, "_render_picture", broken)
    out = tmp_path / "run.mcap"
    result = fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(out))
    log = read_run_log(out)
    assert log.status == "finished" and np.array_equal(log.grasps.triples, result.grasps.triples)
    m = foxglove_messages(out)
    assert "/foxglove/picture" not in m
    said = [r.message for r in m["/foxglove/log"]]
    assert said[-2:] == ["no picture: RuntimeError('no renderer')", "run finished"]


def test_a_failed_run_says_so_on_the_foxglove_log(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(fcgrasp.pipeline, "build_fans_of", lambda *a, **k: 1 / 0)
    out = tmp_path / "failed.mcap"
    with pytest.raises(fcgrasp.RunFailed):
        fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(out))
    m = foxglove_messages(out)
    last = m["/foxglove/log"][-1]
    assert last.level == Log.ERROR and last.message.startswith("run failed at stage fans: ")
    assert len(m["/foxglove/contacts"]) == 1 and len(m["/foxglove/picture"]) == 1
    assert not [e for u in m["/foxglove/scene"] for e in u.entities if e.id == "cones"]


def test_log_picture_false_leaves_the_picture_out(tmp_path) -> None:
    out = tmp_path / "run.mcap"
    fcgrasp.run_pipeline({"contacts": {"count": 12}, "log": {"picture": False}}, out=str(out))
    m = foxglove_messages(out)
    assert set(m) == set(CLASSES) - {"/foxglove/picture"}
    assert read_run_log(out).config["log"]["picture"] is False
