"""The fcgrasp run log: one MCAP file per run, written while the run goes, read back exactly.

Bulk arrays are protobuf messages (packed repeated fields) whose schemas (FileDescriptorSets)
are stored in the file, so any MCAP reader with protobuf support decodes them; small metadata
is JSON with a JSON Schema. Every channel and schema is documented in ``docs/log-format.md``.

The file is written to a temporary file beside the target and renamed when complete, so the
target path only ever holds a complete MCAP (a finished run, or a failed run's record up to
the failure, marked ``failed`` in ``/fcgrasp/status``).
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import tempfile
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from .errors import FcgraspError, InputError
from .types import Contacts, Fans, Friction, Grasps, RunResult

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "PROFILE",
    "TOPICS",
    "RunLog",
    "RunLogWriter",
    "default_log_path",
    "read_run",
    "read_run_log",
]

FORMAT = "fcgrasp-run"
FORMAT_VERSION = 2  # 2: grasps logged once (no revisions), rank logs scores only
PROFILE = "fcgrasp"  # the MCAP header profile of a run log
CHUNK_ROWS = 1 << 20  # rows per bulk message: bounds message size for millions of grasps

# ---------------------------------------------------------------------------- protobuf schemas
_F = descriptor_pb2.FieldDescriptorProto
# message -> [(field, number, type, repeated, nested message type or None)]
_PB_MESSAGES: dict[str, list[tuple[str, int, int, bool, str | None]]] = {
    "Polyline": [("xy", 1, _F.TYPE_DOUBLE, True, None)],
    "Outline": [
        ("present", 1, _F.TYPE_BOOL, False, None),
        ("loops", 2, _F.TYPE_MESSAGE, True, "Polyline"),
    ],
    "Contacts": [
        ("count", 1, _F.TYPE_UINT32, False, None),
        ("points", 2, _F.TYPE_DOUBLE, True, None),
        ("normals", 3, _F.TYPE_DOUBLE, True, None),
        ("has_outline", 4, _F.TYPE_BOOL, False, None),
        ("outline", 5, _F.TYPE_MESSAGE, True, "Polyline"),
        ("meta_json", 6, _F.TYPE_STRING, False, None),
        ("has_loops", 7, _F.TYPE_BOOL, False, None),
        ("loop", 8, _F.TYPE_UINT32, True, None),
        ("order", 9, _F.TYPE_UINT32, True, None),
    ],
    "Fans": [
        ("count", 1, _F.TYPE_UINT32, False, None),
        ("wrenches", 2, _F.TYPE_DOUBLE, True, None),
        ("has_friction", 3, _F.TYPE_BOOL, False, None),
        ("mu", 4, _F.TYPE_DOUBLE, False, None),
        ("friction_ratio", 5, _F.TYPE_STRING, False, None),
        ("friction_text", 6, _F.TYPE_STRING, False, None),
        ("has_contacts", 7, _F.TYPE_BOOL, False, None),
    ],
    "GraspChunk": [  # field 1 (revision, format 1) is retired
        ("start", 2, _F.TYPE_UINT64, False, None),
        ("total", 3, _F.TYPE_UINT64, False, None),
        ("has_contact_count", 4, _F.TYPE_BOOL, False, None),
        ("contact_count", 5, _F.TYPE_UINT32, False, None),
        ("ijk", 6, _F.TYPE_UINT32, True, None),
    ],
    "PairChunk": [  # field 1 (revision, format 1) is retired
        ("present", 2, _F.TYPE_BOOL, False, None),
        ("start", 3, _F.TYPE_UINT64, False, None),
        ("total", 4, _F.TYPE_UINT64, False, None),
        ("ij", 5, _F.TYPE_UINT32, True, None),
    ],
    "ScoreChunk": [
        ("present", 1, _F.TYPE_BOOL, False, None),
        ("start", 2, _F.TYPE_UINT64, False, None),
        ("total", 3, _F.TYPE_UINT64, False, None),
        ("scores", 4, _F.TYPE_DOUBLE, True, None),
    ],
    "Top": [("rows", 1, _F.TYPE_UINT64, True, None)],
}


def _build_protobuf() -> tuple[dict[str, Any], bytes]:
    """Message classes built from descriptors at import (no protoc, no generated code)."""
    fd = descriptor_pb2.FileDescriptorProto(
        name="fcgrasp/runlog.proto", package="fcgrasp", syntax="proto3"
    )
    for name, fields in _PB_MESSAGES.items():
        msg = fd.message_type.add(name=name)
        for fname, number, ftype, repeated, nested in fields:
            f = msg.field.add(name=fname, number=number, type=ftype)
            f.label = _F.LABEL_REPEATED if repeated else _F.LABEL_OPTIONAL
            if nested:
                f.type_name = f".fcgrasp.{nested}"
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fd)
    classes = {
        name: message_factory.GetMessageClass(pool.FindMessageTypeByName(f"fcgrasp.{name}"))
        for name in _PB_MESSAGES
    }
    return classes, descriptor_pb2.FileDescriptorSet(file=[fd]).SerializeToString()


PB, _PB_SCHEMA = _build_protobuf()

# ------------------------------------------------------------------------------- JSON schemas
_ANY_OBJECT = {"type": "object"}
_JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "fcgrasp.RunInfo": {
        "type": "object",
        "required": ["format", "format_version", "name", "config", "versions"],
        "properties": {
            "format": {"const": FORMAT},
            "format_version": {"type": "integer"},
            "name": {"type": "string"},
            "started_utc": {"type": "string"},
            "config": _ANY_OBJECT,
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


def jsonable(obj: Any) -> Any:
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
        return jsonable(obj.tolist())
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | set | frozenset):
        return [jsonable(v) for v in obj]
    return str(obj)


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for dist in ("fcgrasp", "numpy", "mcap", "protobuf", "pluggy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "unknown"
    return out


def default_log_path(name: str, directory: str | Path = "runs") -> Path:
    """``runs/<name>-<UTC timestamp>.mcap``; a numeric suffix if that file already exists."""
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", name) or "run"
    stem = f"{safe}-{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}"
    path, k = Path(directory) / f"{stem}.mcap", 1
    while path.exists():
        k += 1
        path = Path(directory) / f"{stem}-{k}.mcap"
    return path


def _polyline(loop: np.ndarray) -> Any:
    return PB["Polyline"](xy=np.asarray(loop, dtype=np.float64).ravel().tolist())


def _chunks(total: int) -> Iterator[tuple[int, int]]:
    """(start, stop) row ranges of at most CHUNK_ROWS rows; one empty range when total is 0."""
    yield from ((s, min(s + CHUNK_ROWS, total)) for s in range(0, max(total, 1), CHUNK_ROWS))


def check_log_target(path: str | Path, force: bool = False, probe: bool = False) -> None:
    """FcgraspError unless ``path`` can become a log file: not a folder, not an existing file
    (unless ``force``); ``probe`` also creates and removes a temporary file beside it."""
    path = Path(path)
    if path.is_dir():
        raise FcgraspError(
            f"{path}: is a folder; name the log file to write (e.g. {path / 'run.mcap'})"
        )
    if path.exists() and not force:
        raise FcgraspError(
            f"{path}: log file exists; use --force (or log.force: true) to overwrite"
        )
    if probe:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
            os.close(fd)
            os.unlink(tmp)
        except OSError as exc:
            raise FcgraspError(
                f"{path}: cannot write the log file in {path.parent}: {exc.strerror or exc}"
            ) from None


class RunLogWriter:
    """Writes one run log. Use the ``log_*`` methods in run order, then :meth:`finish`
    (renames the temporary file onto ``path``) or :meth:`abort` (removes it)."""

    def __init__(self, path: str | Path, force: bool = False) -> None:
        self.path = Path(path)
        self.force = force
        check_log_target(self.path, force)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(
                dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".part"
            )
        except OSError as exc:
            raise FcgraspError(
                f"{self.path}: cannot write the log file in {self.path.parent}: "
                f"{exc.strerror or exc}"
            ) from None
        self.tmp = Path(tmp)
        self._file = os.fdopen(fd, "wb")
        self._mcap = Writer(self._file, compression=CompressionType.ZSTD)
        self._mcap.start(profile=PROFILE, library=f"fcgrasp {_versions()['fcgrasp']}")
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._time = 0
        self._stage_index = 0
        self._last_stage: str | None = None
        self._timings: dict[str, float] = {}

    # -- low level
    def _channel(self, topic: str) -> int:
        if topic not in self._channels:
            encoding, schema = TOPICS[topic]
            if schema not in self._schemas:
                if encoding == "json":
                    data = json.dumps(_JSON_SCHEMAS[schema]).encode()
                    sid = self._mcap.register_schema(schema, "jsonschema", data)
                else:
                    sid = self._mcap.register_schema(schema, "protobuf", _PB_SCHEMA)
                self._schemas[schema] = sid
            self._channels[topic] = self._mcap.register_channel(
                topic, encoding, self._schemas[schema]
            )
        return self._channels[topic]

    def _write(self, topic: str, message: Any) -> None:
        if TOPICS[topic][0] == "json":
            data = json.dumps(jsonable(message), separators=(",", ":")).encode()
        else:
            data = message.SerializeToString()
        self._time = max(self._time + 1, time.time_ns())  # strictly increasing log times
        self._mcap.add_message(self._channel(topic), self._time, data, self._time)

    # -- records
    def log_run_info(self, config: Mapping[str, Any], name: str) -> None:
        self._write(
            "/fcgrasp/run",
            {
                "format": FORMAT,
                "format_version": FORMAT_VERSION,
                "name": name,
                "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                "config": config,
                "versions": _versions(),
            },
        )

    def log_message(self, level: str, message: str) -> None:
        self._write("/fcgrasp/log", {"level": str(level), "message": str(message)})

    def log_outline(self, loops: Iterable[np.ndarray] | None) -> None:
        loops = None if loops is None else list(loops)
        msg = PB["Outline"](present=loops is not None)
        msg.loops.extend(_polyline(lp) for lp in loops or ())
        self._write("/fcgrasp/outline", msg)

    def log_contacts(self, c: Contacts) -> None:
        msg = PB["Contacts"](
            count=len(c),
            points=c.points.ravel().tolist(),
            normals=c.normals.ravel().tolist(),
            has_outline=c.outline is not None,
            meta_json=json.dumps(jsonable(c.meta)),
            has_loops=c.loop is not None,
        )
        if c.loop is not None:
            msg.loop.extend(c.loop.tolist())
            msg.order.extend(c.order.tolist())
        msg.outline.extend(_polyline(lp) for lp in c.outline or ())
        self._write("/fcgrasp/contacts", msg)

    def log_fans(self, f: Fans) -> None:
        fr = f.friction
        msg = PB["Fans"](
            count=len(f),
            wrenches=f.wrenches.ravel().tolist(),
            has_friction=fr is not None,
            has_contacts=f.contacts is not None,
        )
        if fr is not None:
            msg.mu = fr.mu
            msg.friction_text = fr.text
            if fr.ratio is not None:
                msg.friction_ratio = f"{fr.ratio.numerator}/{fr.ratio.denominator}"
        self._write("/fcgrasp/fans", msg)

    def log_grasps(self, g: Grasps) -> None:
        """Triples and pairs, chunked (the closure stage's grasps, logged once)."""
        total = len(g)
        for s, e in _chunks(total):
            msg = PB["GraspChunk"](
                start=s,
                total=total,
                has_contact_count=g.n is not None,
                ijk=g.triples[s:e].ravel().tolist(),
            )
            if g.n is not None:
                msg.contact_count = g.n
            self._write("/fcgrasp/grasps", msg)
        pairs = g.pairs
        ptotal = 0 if pairs is None else len(pairs)
        for s, e in _chunks(ptotal):
            msg = PB["PairChunk"](present=pairs is not None)
            msg.start, msg.total = s, ptotal
            if pairs is not None:
                msg.ij.extend(pairs[s:e].ravel().tolist())
            self._write("/fcgrasp/pairs", msg)

    def log_scores(self, scores: np.ndarray | None) -> None:
        total = 0 if scores is None else len(scores)
        for s, e in _chunks(total):
            msg = PB["ScoreChunk"](present=scores is not None, start=s, total=total)
            if scores is not None:
                msg.scores.extend(np.asarray(scores[s:e], dtype=np.float64).tolist())
            self._write("/fcgrasp/scores", msg)

    def log_top(self, rows: np.ndarray) -> None:
        self._write("/fcgrasp/top", PB["Top"](rows=np.asarray(rows, dtype=np.int64).tolist()))

    def log_stage(self, stage: str, result: Any, seconds: float) -> None:
        """The stage's record (time, summary, stats) and its data on the bulk channels."""
        summary: dict[str, Any] = {"type": type(result).__name__}
        stats = None
        if stage == "object" and hasattr(result, "loops"):
            summary["name"] = getattr(result, "name", "")
            if getattr(result, "notes", ()):
                summary["notes"] = list(result.notes)
            self.log_outline(result.loops())
        elif isinstance(result, Contacts):
            summary["count"] = len(result)
            self.log_contacts(result)
        elif isinstance(result, Fans):
            summary["count"] = len(result)
            self.log_fans(result)
        elif isinstance(result, Grasps):
            summary["count"] = len(result)
            summary["pairs"] = None if result.pairs is None else len(result.pairs)
            stats = result.stats
            self.log_grasps(result)
            if result.scores is not None:
                self.log_scores(result.scores)
        elif stage == "rank" and isinstance(result, np.ndarray):  # the scores
            summary["count"] = len(result)
            self.log_scores(result)
        record = {"stage": stage, "index": self._stage_index, "seconds": float(seconds)}
        record["summary"] = summary
        if stats is not None:
            record["stats"] = stats
        self._write("/fcgrasp/stage", record)
        self._stage_index += 1
        self._timings[stage] = float(seconds)

    # -- completion
    def finish(
        self,
        status: str = "finished",
        error: BaseException | None = None,
        stage: str | None = None,
        failures: Iterable[str] = (),
    ) -> Path:
        """Write the status record (``stage``: where the run failed, as the pipeline says;
        ``failures``: plugin hooks that raised), close the MCAP and rename it onto ``path``."""
        record: dict[str, Any] = {"status": status, "timings": dict(self._timings)}
        if error is not None:
            record["error"] = str(error) or type(error).__name__
            record["error_type"] = type(error).__name__
        if stage is not None:
            record["failed_stage"] = stage
        if failures:
            record["plugin_failures"] = list(failures)
        self._write("/fcgrasp/status", record)
        self._mcap.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        if self.path.exists() and not self.force:  # appeared while the run went on
            self.abort()
            raise FcgraspError(f"{self.path}: log file appeared during the run; not overwritten")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.tmp, 0o666 & ~umask)  # mkstemp's 0600 is not what a log file should be
        os.replace(self.tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Close and delete the temporary file (nothing is left at ``path``)."""
        try:
            self._file.close()
        finally:
            self.tmp.unlink(missing_ok=True)


# ----------------------------------------------------------------------------------- reading
@dataclass(frozen=True)
class RunLog:
    """Everything a run log holds; fields of stages that did not run are None.

    status: "finished", "failed" (with ``error`` and ``failed_stage``) or "incomplete" (no
    status record: a log whose writer stopped without finishing).
    stages: per stage ``{"seconds", "summary", "stats"?}`` in run order.
    outline: the object's display loops logged at the object stage (may differ from
    ``contacts.outline``).
    """

    path: Path
    info: Mapping[str, Any]
    status: str
    error: str | None
    failed_stage: str | None
    outline: tuple[np.ndarray, ...] | None
    contacts: Contacts | None
    fans: Fans | None
    grasps: Grasps | None
    top: np.ndarray | None
    stages: Mapping[str, Mapping[str, Any]]
    messages: list[tuple[str, str]] = field(default_factory=list)

    @property
    def config(self) -> Mapping[str, Any]:
        return self.info.get("config", {})

    @property
    def timings(self) -> dict[str, float]:
        return {k: float(v["seconds"]) for k, v in self.stages.items()}

    def result(self) -> RunResult:
        """The run as :class:`RunResult`; InputError if the run did not finish."""
        if self.status != "finished":
            why = f": {self.error}" if self.error else ""
            raise InputError(
                f"{self.path}: the logged run is {self.status}"
                + (f" at stage {self.failed_stage}" if self.failed_stage else "")
                + f"{why} (fcgrasp.runlog.read_run_log reads the partial record)"
            )
        missing = [
            name for name in ("contacts", "fans", "grasps", "top") if getattr(self, name) is None
        ]
        if missing:
            raise InputError(f"{self.path}: a finished run log without {', '.join(missing)}")
        return RunResult(
            dict(self.config),
            self.contacts,
            self.fans,
            self.grasps,
            self.top,
            self.timings,
            str(self.path),
        )


def _loops(msg_loops: Any) -> tuple[np.ndarray, ...]:
    return tuple(np.array(lp.xy, dtype=np.float64).reshape(-1, 2) for lp in msg_loops)


def _join(chunks: list[Any], field_name: str, dtype: Any, width: int, what: str) -> np.ndarray:
    """Concatenate chunks, checking that they tile 0..total exactly."""
    total = chunks[0].total if chunks else 0
    parts, at = [], 0
    for c in chunks:
        if c.start != at or c.total != total:
            raise InputError(f"{what}: chunks do not tile 0..{total} (at row {at})")
        a = np.array(getattr(c, field_name), dtype=dtype).reshape(-1, width)
        parts.append(a)
        at += len(a)
    if at != total:
        raise InputError(f"{what}: {at} of {total} rows present")
    out = np.concatenate(parts) if parts else np.zeros((0, width), dtype=dtype)
    return out if width > 1 else out.reshape(-1)


_MAGIC = b"\x89MCAP0\r\n"


def _iter_messages(path: Path) -> Iterator[tuple[str, bytes]]:
    """(topic, raw data) of every message, with bad files turned into InputError."""
    try:
        f = open(path, "rb")
    except FileNotFoundError:
        raise InputError(f"{path}: run log not found") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read run log: {exc}") from None
    with f:
        if f.read(len(_MAGIC)) != _MAGIC:
            raise InputError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
        f.seek(-len(_MAGIC), os.SEEK_END)
        if f.tell() < len(_MAGIC) or f.read(len(_MAGIC)) != _MAGIC:
            raise InputError(
                f"{path}: truncated MCAP (it does not end with the MCAP magic: "
                "a cut-off or unfinished write)"
            )
        f.seek(0)
        try:
            reader = make_reader(f)
            header = reader.get_header()
            if header.profile != PROFILE:
                who = header.library or "an unknown program"
                raise InputError(
                    f"{path}: an MCAP file written by {who!r} (profile {header.profile!r}), "
                    f"not an fcgrasp run log (profile {PROFILE!r})"
                )
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                yield channel.topic, message.data
        except InputError:
            raise
        except Exception as exc:  # the mcap reader raises assorted errors on damaged records
            raise InputError(
                f"{path}: truncated or corrupt MCAP: {type(exc).__name__}: {exc}"
            ) from None


def read_run_log(path: str | Path) -> RunLog:
    """Read an fcgrasp run log, complete or not (see :class:`RunLog`)."""
    path = Path(path)
    info: dict[str, Any] | None = None
    status: dict[str, Any] | None = None
    outline = contacts_msg = fans_msg = top_msg = None
    grasp_chunks: list[Any] = []
    pair_chunks: list[Any] = []
    score_chunks: list[Any] = []
    stages: dict[str, dict[str, Any]] = {}
    messages: list[tuple[str, str]] = []
    for topic, data in _iter_messages(path):
        if topic not in TOPICS:
            continue  # a later format's channel: ignored, not an error
        encoding, schema = TOPICS[topic]
        try:
            if encoding == "json":
                value = json.loads(data)
            else:
                value = PB[schema.split(".", 1)[1]].FromString(data)
        except Exception as exc:
            raise InputError(f"{path}: message on {topic} does not decode: {exc}") from None
        if topic == "/fcgrasp/run":
            if value.get("format") != FORMAT:
                raise InputError(f"{path}: /fcgrasp/run is not an {FORMAT!r} record")
            version = int(value.get("format_version", 0))
            if version != FORMAT_VERSION:
                when = "newer" if version > FORMAT_VERSION else "older"
                raise InputError(
                    f"{path}: log format version {version} is {when} than this fcgrasp reads "
                    f"({FORMAT_VERSION}); run the config again with this fcgrasp"
                )
            info = value
        elif topic == "/fcgrasp/outline":
            outline = _loops(value.loops) if value.present else None
        elif topic == "/fcgrasp/contacts":
            contacts_msg = value
        elif topic == "/fcgrasp/fans":
            fans_msg = value
        elif topic == "/fcgrasp/grasps":
            grasp_chunks.append(value)
        elif topic == "/fcgrasp/pairs":
            pair_chunks.append(value)
        elif topic == "/fcgrasp/scores":
            if value.start == 0:
                score_chunks = []
            score_chunks.append(value)
        elif topic == "/fcgrasp/top":
            top_msg = value
        elif topic == "/fcgrasp/stage":
            stages[value["stage"]] = {k: v for k, v in value.items() if k not in ("stage",)}
        elif topic == "/fcgrasp/log":
            messages.append((value["level"], value["message"]))
        elif topic == "/fcgrasp/status":
            status = value
    if info is None:
        raise InputError(f"{path}: an MCAP file without an fcgrasp run record (/fcgrasp/run)")

    contacts = None
    if contacts_msg is not None:
        contacts = Contacts(
            np.array(contacts_msg.points, dtype=np.float64).reshape(-1, 2),
            np.array(contacts_msg.normals, dtype=np.float64).reshape(-1, 2),
            outline=_loops(contacts_msg.outline) if contacts_msg.has_outline else None,
            meta=json.loads(contacts_msg.meta_json or "{}"),
            loop=np.array(contacts_msg.loop, dtype=np.int64) if contacts_msg.has_loops else None,
            order=np.array(contacts_msg.order, dtype=np.int64) if contacts_msg.has_loops else None,
        )
    fans = None
    if fans_msg is not None:
        friction = None
        if fans_msg.has_friction:
            ratio = None
            if fans_msg.friction_ratio:
                p, q = fans_msg.friction_ratio.split("/")
                ratio = Fraction(int(p), int(q))
            friction = Friction(fans_msg.mu, ratio, fans_msg.friction_text)
        fans = Fans(
            np.array(fans_msg.wrenches, dtype=np.float64).reshape(-1, 2, 3),
            friction,
            contacts if fans_msg.has_contacts else None,
        )
    grasps = None
    if grasp_chunks:
        chunks = grasp_chunks
        triples = _join(chunks, "ijk", np.int64, 3, f"{path}: /fcgrasp/grasps")
        pchunks = pair_chunks
        pairs = None
        if pchunks and pchunks[0].present:
            pairs = _join(pchunks, "ij", np.int64, 2, f"{path}: /fcgrasp/pairs")
        scores = None
        if score_chunks and score_chunks[0].present:
            scores = _join(score_chunks, "scores", np.float64, 1, f"{path}: /fcgrasp/scores")
        last = stages.get("closure") or {}
        grasps = Grasps(
            triples,
            n=chunks[0].contact_count if chunks[0].has_contact_count else None,
            scores=scores if scores is not None and len(scores) == len(triples) else None,
            pairs=pairs,
            stats=last.get("stats", {}),
        )
    top = None if top_msg is None else np.array(top_msg.rows, dtype=np.int64)
    return RunLog(
        path=path,
        info=info,
        status=status["status"] if status else "incomplete",
        error=(status or {}).get("error"),
        failed_stage=(status or {}).get("failed_stage"),
        outline=outline,
        contacts=contacts,
        fans=fans,
        grasps=grasps,
        top=top,
        stages=stages,
        messages=messages,
    )


def read_run(path: str | Path) -> RunResult:
    """Read a finished run's log back as the :class:`RunResult` ``run_pipeline`` returned:
    config, contacts, fans, grasps (triples, n, scores, pairs, stats), top and timings.

    Raises InputError naming the file if it is not a complete fcgrasp run log.
    """
    return read_run_log(path).result()
