"""The run log's Foxglove channels: the run in Foxglove's published Protobuf schemas
(``foxglove-schemas-protobuf``), beside fcgrasp's own channels, for viewers that know those
schemas and not ours (Foxglove draws them; rerun's MCAP importer turns ``foxglove.PointCloud``
into Points3D, ``foxglove.Log`` into TextLog and ``foxglove.CompressedImage`` into
EncodedImage). ``docs/log-format.md`` says which channel shows what in which viewer.

Display only and never read back: :func:`fcgrasp.read_run` reads fcgrasp's own channels,
the exact record. Every message is in the frame ``object`` (the object's plane is z = 0).
A scene holds at most :data:`SCENE_GRASPS` grasps, whatever K is.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PackedElementField_pb2 import PackedElementField
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.PointCloud_pb2 import PointCloud
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf import descriptor_pb2
from google.protobuf.timestamp_pb2 import Timestamp

from ..types import Contacts, Fans

__all__ = [
    "FOXGLOVE_TOPICS",
    "FRAME",
    "SCENE_GRASPS",
    "schema_data",
    "contacts_cloud",
    "normal_poses",
    "outline_scene",
    "cones_scene",
    "grasps_scene",
    "log_record",
    "picture",
]

FRAME = "object"
# the picture is a drawing, not a camera image in the object's frame: no frame id. With
# one (``object`` or any other), rerun 0.46's MCAP importer makes an image plane frame of
# it and its 3-D view loses the contacts once the picture arrives (checked with a
# headless viewer: "No transform path from "object" to the view's target frame")
PICTURE_FRAME = ""
SCENE_GRASPS = 10  # grasps put into /foxglove/scene (the best; the rest stay in /fcgrasp/*)

# topic -> message class; in the order the channels first appear in a run
FOXGLOVE_TOPICS: dict[str, Any] = {
    "/foxglove/scene": SceneUpdate,  # outline, cones, top grasps with their labels
    "/foxglove/contacts": PointCloud,  # the contacts as points
    "/foxglove/normals": PosesInFrame,  # each contact's inward normal as a pose
    "/foxglove/log": Log,  # the run's messages and how it ended
    "/foxglove/picture": CompressedImage,  # a PNG of the object, contacts and top grasps
}

_LEVELS = {
    "debug": Log.DEBUG,
    "info": Log.INFO,
    "warning": Log.WARNING,
    "warn": Log.WARNING,
    "error": Log.ERROR,
    "critical": Log.FATAL,
}
_OUTLINE, _CONTACT = Color(r=0.1, g=0.1, b=0.1, a=1.0), Color(r=0.6, g=0.6, b=0.6, a=1.0)
_CONE, _BEST = Color(r=1.0, g=0.6, b=0.15, a=0.35), Color(r=0.84, g=0.15, b=0.16, a=1.0)
_OTHER = Color(r=0.12, g=0.47, b=0.71, a=0.7)


def schema_data(message: Any) -> bytes:
    """The serialized ``FileDescriptorSet`` of ``message``'s .proto file and every file it
    imports (dependencies first): the MCAP schema record a protobuf reader decodes with."""
    files: list[Any] = []
    seen: set[str] = set()

    def add(fd: Any) -> None:
        if fd.name in seen:
            return
        seen.add(fd.name)
        for dep in fd.dependencies:
            add(dep)
        files.append(fd)

    add(message.DESCRIPTOR.file)
    out = descriptor_pb2.FileDescriptorSet()
    for fd in files:
        fd.CopyToProto(out.file.add())
    return out.SerializeToString()


def _stamp(ns: int) -> Timestamp:
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def _p3(xy: np.ndarray) -> list[Point3]:
    return [Point3(x=float(x), y=float(y), z=0.0) for x, y in np.asarray(xy).reshape(-1, 2)]


def _entity(ns: int, ident: str, **primitives: Any) -> SceneEntity:
    return SceneEntity(timestamp=_stamp(ns), frame_id=FRAME, id=ident, **primitives)


def contacts_cloud(c: Contacts, ns: int) -> PointCloud:
    """The n contacts as a point cloud: x, y, z (float64, z = 0) per point."""
    xyz = np.zeros((len(c), 3), dtype="<f8")
    xyz[:, :2] = c.points
    fields = [
        PackedElementField(name=a, offset=8 * k, type=PackedElementField.FLOAT64)
        for k, a in enumerate("xyz")
    ]
    return PointCloud(
        timestamp=_stamp(ns),
        frame_id=FRAME,
        pose=Pose(position=Vector3(), orientation=Quaternion(w=1.0)),
        point_stride=24,
        fields=fields,
        data=xyz.tobytes(),
    )


def normal_poses(c: Contacts, ns: int) -> PosesInFrame:
    """Each contact as a pose at the contact whose x axis is its inward normal."""
    half = 0.5 * np.arctan2(c.normals[:, 1], c.normals[:, 0])
    poses = [
        Pose(position=Vector3(x=float(x), y=float(y)), orientation=Quaternion(z=s, w=w))
        for (x, y), s, w in zip(c.points.tolist(), np.sin(half), np.cos(half), strict=True)
    ]
    return PosesInFrame(timestamp=_stamp(ns), frame_id=FRAME, poses=poses)


def _size(points: np.ndarray) -> float:
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))) or 1.0


def outline_scene(loops: Sequence[np.ndarray], ns: int) -> SceneUpdate:
    """The outline loops as closed line loops (entity ``outline``)."""
    lines = [
        LinePrimitive(
            type=LinePrimitive.LINE_LOOP,
            thickness=2.0,
            scale_invariant=True,
            points=_p3(lp),
            color=_OUTLINE,
        )
        for lp in loops
        if len(lp)
    ]
    return SceneUpdate(entities=[_entity(ns, "outline", lines=lines)])


def cones_scene(c: Contacts, f: Fans, ns: int) -> SceneUpdate:
    """Every contact's friction cone as a translucent triangle (contact, left and right
    edge tips; the force parts of the fan edges), one triangle list (entity ``cones``)."""
    length = 0.08 * _size(c.points)
    dirs = f.wrenches[:, :, :2]
    dirs = dirs / np.linalg.norm(dirs, axis=2, keepdims=True)
    tri = np.stack([c.points, c.points + length * dirs[:, 0], c.points + length * dirs[:, 1]], 1)
    cones = TriangleListPrimitive(points=_p3(tri), color=_CONE)
    return SceneUpdate(entities=[_entity(ns, "cones", triangles=[cones])])


def grasps_scene(
    c: Contacts, triples: np.ndarray, scores: np.ndarray | None, ns: int
) -> SceneUpdate:
    """The best grasps (at most :data:`SCENE_GRASPS`, ``triples`` best first) as contact
    triangles, rank 1 thick and red, each labelled ``#r score`` at its centroid (entity
    ``grasp-r``)."""
    size = _size(c.points)
    entities = []
    for r, t in enumerate(np.asarray(triples)[:SCENE_GRASPS].tolist(), start=1):
        p = c.points[t]
        score = "" if scores is None else f" {scores[r - 1]:.4g}"
        text = f"#{r} ({t[0]}, {t[1]}, {t[2]}){score}"
        centre = p.mean(axis=0)
        label = TextPrimitive(
            pose=Pose(
                position=Vector3(x=float(centre[0]), y=float(centre[1]), z=0.01 * size * r),
                orientation=Quaternion(w=1.0),
            ),
            billboard=True,
            font_size=12.0 if r == 1 else 10.0,
            scale_invariant=True,
            color=_BEST if r == 1 else _OTHER,
            text=text,
        )
        line = LinePrimitive(
            type=LinePrimitive.LINE_LOOP,
            thickness=4.0 if r == 1 else 1.5,
            scale_invariant=True,
            points=_p3(p),
            color=_BEST if r == 1 else _OTHER,
        )
        entities.append(_entity(ns, f"grasp-{r}", lines=[line], texts=[label]))
    return SceneUpdate(entities=entities)


def log_record(level: str, message: str, ns: int) -> Log:
    """One run message (or the status line) as a Foxglove log record named ``fcgrasp``."""
    return Log(
        timestamp=_stamp(ns),
        level=_LEVELS.get(str(level).lower(), Log.UNKNOWN),
        message=str(message),
        name="fcgrasp",
    )


def picture(png: bytes, ns: int) -> CompressedImage:
    """A rendered PNG of the run (:func:`fcgrasp.plot.render_png`)."""
    return CompressedImage(timestamp=_stamp(ns), frame_id=PICTURE_FRAME, data=png, format="png")
