"""The fcgrasp run log: one MCAP file per run, written while the run goes, read back exactly.

Bulk arrays are protobuf messages (packed repeated fields) whose schemas (FileDescriptorSets)
are stored in the file, so any MCAP reader with protobuf support decodes them; small metadata
is JSON with a JSON Schema. Every channel and schema is documented in ``docs/log-format.md``.

One concern per module: :mod:`._schema` (the message and JSON-Schema tables, the topics),
:mod:`._writer` (:class:`RunLogWriter`), :mod:`._reader` (:func:`read_run_log`, :func:`read_run`),
:mod:`._solid` (the object's mesh, decimated for display), :mod:`._foxglove` (the Foxglove
channels).
"""

from __future__ import annotations

from typing import Any

from . import _schema
from ._reader import RunLog, read_run, read_run_log
from ._schema import (
    _PB_MESSAGES,
    FORMAT,
    FORMAT_VERSION,
    PROFILE,
    READABLE_VERSIONS,
    TOPICS,
)
from ._writer import RunLogWriter

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "PROFILE",
    "TOPICS",
    "PB",
    "READABLE_VERSIONS",
    "RunLog",
    "RunLogWriter",
    "read_run",
    "read_run_log",
    "_JSON_SCHEMAS",
    "_PB_MESSAGES",
]


def __getattr__(name: str) -> Any:
    # PB and _JSON_SCHEMAS are built on first access (protobuf, pydantic): ._schema
    if name in ("PB", "_JSON_SCHEMAS"):
        return getattr(_schema, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
