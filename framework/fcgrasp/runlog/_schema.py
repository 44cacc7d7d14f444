"""The run log's schemas, from one table each: the protobuf messages of the bulk channels
(descriptors built from :data:`_PB_MESSAGES` at import, no protoc; :func:`proto_text` renders
the same table as the .proto that ``docs/log-format.md`` shows), the JSON Schemas of the
metadata channels (the run record's ``config`` schema from :mod:`fcgrasp.options`), and the
topics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from fractions import Fraction
from typing import Any

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from ..options import config_json_schema

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "READABLE_VERSIONS",
    "PROFILE",
    "TOPICS",
    "PB",
    "PB_SCHEMA",
    "proto_text",
]

FORMAT = "fcgrasp-run"
# 2: grasps logged once (no revisions), rank logs scores only; 3: the /foxglove/* channels;
# 4: /fcgrasp/mesh (the triangles of a mesh-made object)
FORMAT_VERSION = 4
READABLE_VERSIONS = (2, 3, 4)  # 3 and 4 add channels to those of 2, which stay the same
PROFILE = "fcgrasp"  # the MCAP header profile of a run log

# ---------------------------------------------------------------------------- protobuf schemas
_F = descriptor_pb2.FieldDescriptorProto
# message -> [(field, number, type, repeated, nested message type or None, comment)]
_PB_MESSAGES: dict[str, list[tuple[str, int, int, bool, str | None, str]]] = {
    "Polyline": [("xy", 1, _F.TYPE_DOUBLE, True, None, "(m, 2) row-major")],
    "Outline": [
        ("present", 1, _F.TYPE_BOOL, False, None, "false: the shape had no display loops"),
        ("loops", 2, _F.TYPE_MESSAGE, True, "Polyline", "outer boundary first, then holes"),
    ],
    "Contacts": [
        ("count", 1, _F.TYPE_UINT32, False, None, "n"),
        ("points", 2, _F.TYPE_DOUBLE, True, None, "(n, 2)"),
        (
            "normals",
            3,
            _F.TYPE_DOUBLE,
            True,
            None,
            "(n, 2) inward normals, exactly as given (not normalised)",
        ),
        ("has_outline", 4, _F.TYPE_BOOL, False, None, "false: Contacts.outline is None"),
        ("outline", 5, _F.TYPE_MESSAGE, True, "Polyline", "Contacts.outline"),
        ("meta_json", 6, _F.TYPE_STRING, False, None, "Contacts.meta as a JSON object"),
        (
            "has_loops",
            7,
            _F.TYPE_BOOL,
            False,
            None,
            "false: Contacts.loop and Contacts.order are None",
        ),
        ("loop", 8, _F.TYPE_UINT32, True, None, "Contacts.loop: the boundary loop of each contact"),
        ("order", 9, _F.TYPE_UINT32, True, None, "Contacts.order: its position along that loop"),
    ],
    "Fans": [
        ("count", 1, _F.TYPE_UINT32, False, None, "n"),
        (
            "wrenches",
            2,
            _F.TYPE_DOUBLE,
            True,
            None,
            "(n, 2, 3): [i, 0] left edge, [i, 1] right edge; a wrench is "
            "(f_x, f_y, x f_y - y f_x), torque about the frame origin",
        ),
        ("has_friction", 3, _F.TYPE_BOOL, False, None, "false: Fans.friction is None"),
        ("mu", 4, _F.TYPE_DOUBLE, False, None, "tan(alpha) as float64"),
        (
            "friction_ratio",
            5,
            _F.TYPE_STRING,
            False,
            None,
            'exact "p/q" when friction was given as a ratio, else ""',
        ),
        ("friction_text", 6, _F.TYPE_STRING, False, None, "the friction as the user wrote it"),
        (
            "has_contacts",
            7,
            _F.TYPE_BOOL,
            False,
            None,
            "the fans were built from the contacts on /fcgrasp/contacts",
        ),
    ],
    "GraspChunk": [  # field 1 (revision, format 1) is retired
        ("start", 2, _F.TYPE_UINT64, False, None, "first row of this chunk"),
        ("total", 3, _F.TYPE_UINT64, False, None, "K, rows in the whole array"),
        ("has_contact_count", 4, _F.TYPE_BOOL, False, None, "false: Grasps.n is None"),
        ("contact_count", 5, _F.TYPE_UINT32, False, None, "Grasps.n"),
        (
            "ijk",
            6,
            _F.TYPE_UINT32,
            True,
            None,
            "(rows, 3): contact indices i < j < k, rows unique, lexsorted",
        ),
    ],
    "PairChunk": [  # field 1 (revision, format 1) is retired
        (
            "present",
            2,
            _F.TYPE_BOOL,
            False,
            None,
            "false: Grasps.pairs is None (the method does not find pairs)",
        ),
        ("start", 3, _F.TYPE_UINT64, False, None, ""),
        ("total", 4, _F.TYPE_UINT64, False, None, "P"),
        ("ij", 5, _F.TYPE_UINT32, True, None, "(rows, 2): i < j, a two-finger force-closure pair"),
    ],
    "ScoreChunk": [
        ("present", 1, _F.TYPE_BOOL, False, None, "false: Grasps.scores is None"),
        ("start", 2, _F.TYPE_UINT64, False, None, ""),
        ("total", 3, _F.TYPE_UINT64, False, None, "K"),
        (
            "scores",
            4,
            _F.TYPE_DOUBLE,
            True,
            None,
            "(rows,) score of grasp row start + r, higher is better",
        ),
    ],
    "Mesh": [
        ("vertices", 1, _F.TYPE_FLOAT, True, None, "(v, 3) float32, in the mesh's own frame"),
        ("faces", 2, _F.TYPE_UINT32, True, None, "(f, 3) vertex indices of each triangle"),
        ("source_vertices", 3, _F.TYPE_UINT64, False, None, "vertices of the loaded mesh"),
        (
            "source_faces",
            4,
            _F.TYPE_UINT64,
            False,
            None,
            "its triangles; more than f: decimated for display (vertex clustering)",
        ),
    ],
    "Top": [
        (
            "rows",
            1,
            _F.TYPE_UINT64,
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


def _build_protobuf() -> tuple[dict[str, Any], bytes]:
    """Message classes built from descriptors at import (no protoc, no generated code)."""
    fd = descriptor_pb2.FileDescriptorProto(
        name="fcgrasp/runlog.proto", package="fcgrasp", syntax="proto3"
    )
    for name, fields in _PB_MESSAGES.items():
        msg = fd.message_type.add(name=name)
        for fname, number, ftype, repeated, nested, _ in fields:
            f = msg.field.add(name=fname, number=number, type=ftype)
            f.label = _F.LABEL_REPEATED if repeated else _F.LABEL_OPTIONAL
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


PB, PB_SCHEMA = _build_protobuf()


# ------------------------------------------------------------------------------- JSON schemas
_ANY_OBJECT = {"type": "object"}
_CONFIG = dict(config_json_schema())  # the config sections as fcgrasp.options declares them
_CONFIG_DEFS = _CONFIG.pop("$defs", {})
_JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "fcgrasp.RunInfo": {
        "type": "object",
        "required": ["format", "format_version", "name", "config", "versions"],
        "$defs": _CONFIG_DEFS,
        "properties": {
            "format": {"const": FORMAT},
            "format_version": {"type": "integer"},
            "name": {"type": "string"},
            "started_utc": {"type": "string"},
            "config": _CONFIG,
            "versions": {"type": "object", "additionalProperties": {"type": "string"}},
        },
    },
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


_TYPE_NAMES = {
    _F.TYPE_DOUBLE: "double",
    _F.TYPE_FLOAT: "float",
    _F.TYPE_BOOL: "bool",
    _F.TYPE_UINT32: "uint32",
    _F.TYPE_UINT64: "uint64",
    _F.TYPE_STRING: "string",
}


def proto_text() -> str:
    """The .proto equivalent of the descriptors, with the table's comments: what
    ``docs/log-format.md`` shows (``python -m fcgrasp.runlog._schema`` prints it)."""
    out = ['syntax = "proto3";', "package fcgrasp;", ""]
    for name, fields in _PB_MESSAGES.items():
        out.append(f"message {name} {{  // {MESSAGE_NOTES[name]}".rstrip(" /"))
        for number in RESERVED.get(name, ()):
            out.append(f"  reserved {number};  // an earlier format's field")
        for fname, number, ftype, repeated, nested, note in fields:
            kind = nested if nested else _TYPE_NAMES[ftype]
            line = f"  {'repeated ' if repeated else ''}{kind} {fname} = {number};"
            out.append(f"{line}  // {note}" if note else line)
        out.append("}")
    return "\n".join(out) + "\n"


if __name__ == "__main__":  # pragma: no cover
    print(proto_text(), end="")
