"""The run log's schemas, from one table each: the protobuf messages of the bulk channels
(descriptors built from :data:`_PB_MESSAGES` on first use, no protoc; :func:`proto_text`
renders the same table as the .proto that ``docs/log-format.md`` shows), the JSON Schemas of
the metadata channels (the run record's ``config`` schema from :mod:`fcgrasp.options`), and
the topics.

``PB`` (the message classes), ``PB_SCHEMA`` (their FileDescriptorSet) and ``_JSON_SCHEMAS``
are built on first access (:func:`pb_classes`, :func:`pb_schema`, :func:`json_schemas`):
protobuf and pydantic are then imported by the run that writes or reads a log, not by
``import fcgrasp`` (issue 22).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from fractions import Fraction
from typing import Any

import numpy as np

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "READABLE_VERSIONS",
    "PROFILE",
    "TOPICS",
    "pb_classes",
    "pb_schema",
    "json_schemas",
    "proto_text",
]

FORMAT = "fcgrasp-run"
# 2: grasps logged once (no revisions), rank logs scores only; 3: the /foxglove/* channels;
# 4: /fcgrasp/mesh (the triangles of a mesh-made object)
FORMAT_VERSION = 4
READABLE_VERSIONS = (2, 3, 4)  # 3 and 4 add channels to those of 2, which stay the same
PROFILE = "fcgrasp"  # the MCAP header profile of a run log

# ---------------------------------------------------------------------------- protobuf schemas
# message -> [(field, number, type, repeated, nested message type or None, comment)]; the
# type is the .proto scalar name ("message" for a nested one): FieldDescriptorProto.TYPE_*
_PB_MESSAGES: dict[str, list[tuple[str, int, str, bool, str | None, str]]] = {
    "Polyline": [("xy", 1, "double", True, None, "(m, 2) row-major")],
    "Outline": [
        ("present", 1, "bool", False, None, "false: the shape had no display loops"),
        ("loops", 2, "message", True, "Polyline", "outer boundary first, then holes"),
    ],
    "Contacts": [
        ("count", 1, "uint32", False, None, "n"),
        ("points", 2, "double", True, None, "(n, 2)"),
        (
            "normals",
            3,
            "double",
            True,
            None,
            "(n, 2) inward normals, exactly as given (not normalised)",
        ),
        ("has_outline", 4, "bool", False, None, "false: Contacts.outline is None"),
        ("outline", 5, "message", True, "Polyline", "Contacts.outline"),
        ("meta_json", 6, "string", False, None, "Contacts.meta as a JSON object"),
        (
            "has_loops",
            7,
            "bool",
            False,
            None,
            "false: Contacts.loop and Contacts.order are None",
        ),
        ("loop", 8, "uint32", True, None, "Contacts.loop: the boundary loop of each contact"),
        ("order", 9, "uint32", True, None, "Contacts.order: its position along that loop"),
    ],
    "Fans": [
        ("count", 1, "uint32", False, None, "n"),
        (
            "wrenches",
            2,
            "double",
            True,
            None,
            "(n, 2, 3): [i, 0] left edge, [i, 1] right edge; a wrench is "
            "(f_x, f_y, x f_y - y f_x), torque about the frame origin",
        ),
        ("has_friction", 3, "bool", False, None, "false: Fans.friction is None"),
        ("mu", 4, "double", False, None, "tan(alpha) as float64"),
        (
            "friction_ratio",
            5,
            "string",
            False,
            None,
            'exact "p/q" when friction was given as a ratio, else ""',
        ),
        ("friction_text", 6, "string", False, None, "the friction as the user wrote it"),
        (
            "has_contacts",
            7,
            "bool",
            False,
            None,
            "the fans were built from the contacts on /fcgrasp/contacts",
        ),
    ],
    "GraspChunk": [  # field 1 (revision, format 1) is retired
        ("start", 2, "uint64", False, None, "first row of this chunk"),
        ("total", 3, "uint64", False, None, "K, rows in the whole array"),
        ("has_contact_count", 4, "bool", False, None, "false: Grasps.n is None"),
        ("contact_count", 5, "uint32", False, None, "Grasps.n"),
        (
            "ijk",
            6,
            "uint32",
            True,
            None,
            "(rows, 3): contact indices i < j < k, rows unique, lexsorted",
        ),
    ],
    "PairChunk": [  # field 1 (revision, format 1) is retired
        (
            "present",
            2,
            "bool",
            False,
            None,
            "false: Grasps.pairs is None (the method does not find pairs)",
        ),
        ("start", 3, "uint64", False, None, ""),
        ("total", 4, "uint64", False, None, "P"),
        ("ij", 5, "uint32", True, None, "(rows, 2): i < j, a two-finger force-closure pair"),
    ],
    "ScoreChunk": [
        ("present", 1, "bool", False, None, "false: Grasps.scores is None"),
        ("start", 2, "uint64", False, None, ""),
        ("total", 3, "uint64", False, None, "K"),
        (
            "scores",
            4,
            "double",
            True,
            None,
            "(rows,) score of grasp row start + r, higher is better",
        ),
    ],
    "Mesh": [
        ("vertices", 1, "float", True, None, "(v, 3) float32, in the mesh's own frame"),
        ("faces", 2, "uint32", True, None, "(f, 3) vertex indices of each triangle"),
        ("source_vertices", 3, "uint64", False, None, "vertices of the loaded mesh"),
        (
            "source_faces",
            4,
            "uint64",
            False,
            None,
            "its triangles; more than f: decimated for display (vertex clustering)",
        ),
    ],
    "Top": [
        (
            "rows",
            1,
            "uint64",
            True,
            None,
            "row indices into the grasps, best first (RunResult.top)",
        )
    ],
}


MESSAGE_NOTES: dict[str, str] = {
    "Polyline": "one closed loop, m points, not repeating the first",
    "Outline": "/fcgrasp/outline",
    "Contacts": "/fcgrasp/contacts",
    "Fans": "/fcgrasp/fans",
    "GraspChunk": "/fcgrasp/grasps (the closure stage's grasps, logged once)",
    "PairChunk": "/fcgrasp/pairs (the closure stage's pairs)",
    "ScoreChunk": "/fcgrasp/scores",
    "Mesh": "/fcgrasp/mesh (format 4: the object's mesh, for display)",
    "Top": "/fcgrasp/top",
}
# field numbers of earlier formats, never to be reused
RESERVED: dict[str, tuple[int, ...]] = {"GraspChunk": (1,), "PairChunk": (1,)}


@functools.cache
def _build_protobuf() -> tuple[dict[str, Any], bytes]:
    """Message classes built from descriptors, once (no protoc, no generated code)."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    field = descriptor_pb2.FieldDescriptorProto
    fd = descriptor_pb2.FileDescriptorProto(
        name="fcgrasp/runlog.proto", package="fcgrasp", syntax="proto3"
    )
    for name, fields in _PB_MESSAGES.items():
        msg = fd.message_type.add(name=name)
        for fname, number, ftype, repeated, nested, _ in fields:
            kind = getattr(field, f"TYPE_{ftype.upper()}")
            f = msg.field.add(name=fname, number=number, type=kind)
            f.label = field.LABEL_REPEATED if repeated else field.LABEL_OPTIONAL
            if nested:
                f.type_name = f".fcgrasp.{nested}"
        for number in RESERVED.get(name, ()):
            msg.reserved_range.add(start=number, end=number + 1)
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fd)
    classes = {
        name: message_factory.GetMessageClass(pool.FindMessageTypeByName(f"fcgrasp.{name}"))
        for name in _PB_MESSAGES
    }
    return classes, descriptor_pb2.FileDescriptorSet(file=[fd]).SerializeToString()


def pb_classes() -> dict[str, Any]:
    """The protobuf message class of each message of :data:`_PB_MESSAGES`, by name."""
    return _build_protobuf()[0]


def pb_schema() -> bytes:
    """The serialized FileDescriptorSet of those messages (the MCAP schema record)."""
    return _build_protobuf()[1]


# ------------------------------------------------------------------------------- JSON schemas
_ANY_OBJECT = {"type": "object"}


@functools.cache
def json_schemas() -> dict[str, dict[str, Any]]:
    """The JSON Schema of each JSON channel, by schema name; the run record's ``config`` is
    the config sections as :mod:`fcgrasp.options` declares them (built once, on first use)."""
    from ..options import config_json_schema

    config = dict(config_json_schema())
    defs = config.pop("$defs", {})
    return {
        "fcgrasp.RunInfo": {
            "type": "object",
            "required": ["format", "format_version", "name", "config", "versions"],
            "$defs": defs,
            "properties": {
                "format": {"const": FORMAT},
                "format_version": {"type": "integer"},
                "name": {"type": "string"},
                "started_utc": {"type": "string"},
                "config": config,
                "versions": {"type": "object", "additionalProperties": {"type": "string"}},
            },
        },
        **_OTHER_SCHEMAS,
    }


_OTHER_SCHEMAS: dict[str, dict[str, Any]] = {
    "fcgrasp.Stage": {
        "type": "object",
        "required": ["stage", "index", "seconds"],
        "properties": {
            "stage": {"type": "string"},
            "index": {"type": "integer"},
            "seconds": {"type": "number"},
            "summary": _ANY_OBJECT,
            "stats": _ANY_OBJECT,
        },
    },
    "fcgrasp.Log": {
        "type": "object",
        "required": ["level", "message"],
        "properties": {"level": {"type": "string"}, "message": {"type": "string"}},
    },
    "fcgrasp.Status": {
        "type": "object",
        "required": ["status"],
        "properties": {
            "status": {"enum": ["finished", "failed"]},
            "error": {"type": "string"},
            "error_type": {"type": "string"},
            "failed_stage": {"type": "string"},
            "plugin_failures": {"type": "array", "items": {"type": "string"}},
            "timings": {"type": "object", "additionalProperties": {"type": "number"}},
        },
    },
}

# topic -> (message encoding, schema name)
TOPICS: dict[str, tuple[str, str]] = {
    "/fcgrasp/run": ("json", "fcgrasp.RunInfo"),
    "/fcgrasp/outline": ("protobuf", "fcgrasp.Outline"),
    "/fcgrasp/mesh": ("protobuf", "fcgrasp.Mesh"),
    "/fcgrasp/contacts": ("protobuf", "fcgrasp.Contacts"),
    "/fcgrasp/fans": ("protobuf", "fcgrasp.Fans"),
    "/fcgrasp/grasps": ("protobuf", "fcgrasp.GraspChunk"),
    "/fcgrasp/pairs": ("protobuf", "fcgrasp.PairChunk"),
    "/fcgrasp/scores": ("protobuf", "fcgrasp.ScoreChunk"),
    "/fcgrasp/top": ("protobuf", "fcgrasp.Top"),
    "/fcgrasp/stage": ("json", "fcgrasp.Stage"),
    "/fcgrasp/log": ("json", "fcgrasp.Log"),
    "/fcgrasp/status": ("json", "fcgrasp.Status"),
}


def _jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON values: numpy scalars and arrays become Python numbers and lists,
    Fractions "p/q" strings, non-finite floats the strings "NaN", "Infinity", "-Infinity",
    anything else unknown its ``str``."""
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, bool | int | str) or obj is None:
        return obj
    if isinstance(obj, float):
        if math.isfinite(obj):
            return obj
        return "NaN" if math.isnan(obj) else ("Infinity" if obj > 0 else "-Infinity")
    if isinstance(obj, Fraction):
        return f"{obj.numerator}/{obj.denominator}"
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | set | frozenset):
        return [_jsonable(v) for v in obj]
    return str(obj)


def proto_text() -> str:
    """The .proto equivalent of the descriptors, with the table's comments: what
    ``docs/log-format.md`` shows (``python -m fcgrasp.runlog._schema`` prints it)."""
    out = ['syntax = "proto3";', "package fcgrasp;", ""]
    for name, fields in _PB_MESSAGES.items():
        out.append(f"message {name} {{  // {MESSAGE_NOTES[name]}".rstrip(" /"))
        for number in RESERVED.get(name, ()):
            out.append(f"  reserved {number};  // an earlier format's field")
        for fname, number, ftype, repeated, nested, note in fields:
            kind = nested if nested else ftype
            line = f"  {'repeated ' if repeated else ''}{kind} {fname} = {number};"
            out.append(f"{line}  // {note}" if note else line)
        out.append("}")
    return "\n".join(out) + "\n"


_LAZY = {"PB": pb_classes, "PB_SCHEMA": pb_schema, "_JSON_SCHEMAS": json_schemas}


def __getattr__(name: str) -> Any:
    # PB, PB_SCHEMA and _JSON_SCHEMAS as module attributes, built on first access
    if name in _LAZY:
        return _LAZY[name]()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":  # pragma: no cover
    print(proto_text(), end="")
