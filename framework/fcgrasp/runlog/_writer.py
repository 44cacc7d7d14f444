"""The run log writer: one MCAP file per run, written while the run goes.

The file is written to a temporary file beside the target (:mod:`fcgrasp._atomic`) and
renamed when complete, so the target path only ever holds a complete MCAP (a finished run,
or a failed run's record up to the failure, marked ``failed`` in ``/fcgrasp/status``).
"""

from __future__ import annotations

import json
import os
import platform
import re
import time
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from .._atomic import discard, publish, temp_beside
from .._preview import render_preview
from ..errors import FcgraspError
from ..plot import picture_of
from ..types import Contacts, Fans, Grasps
from ._schema import (
    FORMAT,
    FORMAT_VERSION,
    PROFILE,
    TOPICS,
    _jsonable,
    json_schemas,
    pb_classes,
    pb_schema,
)

# mcap's writer, protobuf and the Foxglove schemas (._foxglove) are imported by the writer's
# constructor: the mcap_log plugin imports this module to register, and ``fcgrasp --help``
# must not pay for them (issue 22)
from ._solid import mesh_message_fields

__all__ = ["RunLogWriter", "CHUNK_ROWS"]

CHUNK_ROWS = 1 << 20  # rows per bulk message: bounds message size for millions of grasps


def _versions() -> dict[str, str]:
    from importlib import metadata  # here: the import costs ``import fcgrasp`` 20-30 ms

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for dist in ("fcgrasp", "numpy", "mcap", "protobuf", "pluggy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "unknown"
    return out


def _default_log_path(name: str, directory: str | Path = "runs") -> Path:
    """``runs/<name>-<UTC timestamp>.mcap``; a numeric suffix if that file already exists."""
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", name) or "run"
    stem = f"{safe}-{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}"
    path, k = Path(directory) / f"{stem}.mcap", 1
    while path.exists():
        k += 1
        path = Path(directory) / f"{stem}-{k}.mcap"
    return path


def _polyline(loop: np.ndarray) -> Any:
    return pb_classes()["Polyline"](xy=np.asarray(loop, dtype=np.float64).ravel().tolist())


def _chunks(total: int) -> Iterator[tuple[int, int]]:
    """(start, stop) row ranges of at most CHUNK_ROWS rows; one empty range when total is 0."""
    yield from ((s, min(s + CHUNK_ROWS, total)) for s in range(0, max(total, 1), CHUNK_ROWS))


def _check_log_target(path: str | Path, force: bool = False, probe: bool = False) -> None:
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
            file, tmp = temp_beside(path)
            discard(tmp, file)
        except OSError as exc:
            raise FcgraspError(
                f"{path}: cannot write the log file in {path.parent}: {exc.strerror or exc}"
            ) from None


def _render_picture(writer: RunLogWriter, rows: np.ndarray) -> bytes:
    """The PNG of ``/foxglove/picture``: the picture of what was logged (``_preview``)."""
    g = writer._grasps
    if g is not None and writer._scores is not None and len(writer._scores) == len(g):
        g = g.replace(scores=writer._scores)
    run = SimpleNamespace(
        contacts=writer._contacts,
        fans=writer._fans,
        grasps=g,
        outline=writer._outline,
        top=rows,
        config=writer._config,
    )
    return render_preview(picture_of(run))


class RunLogWriter:
    """Writes one run log. Use the ``log_*`` methods in run order, then :meth:`finish`
    (renames the temporary file onto ``path``) or :meth:`abort` (removes it)."""

    def __init__(self, path: str | Path, force: bool = False) -> None:
        self.path = Path(path)
        self.force = force
        _check_log_target(self.path, force)
        try:
            self._file, self.tmp = temp_beside(self.path)
        except OSError as exc:
            raise FcgraspError(
                f"{self.path}: cannot write the log file in {self.path.parent}: "
                f"{exc.strerror or exc}"
            ) from None
        from mcap.writer import CompressionType, Writer

        from . import _foxglove

        self._fg = _foxglove
        self._mcap = Writer(self._file, compression=CompressionType.ZSTD)
        self._mcap.start(profile=PROFILE, library=f"fcgrasp {_versions()['fcgrasp']}")
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._time = 0
        self._stage_index = 0
        self._last_stage: str | None = None
        self._timings: dict[str, float] = {}
        # what the Foxglove channels draw at the end (references, not copies)
        self._contacts: Contacts | None = None
        self._grasps: Grasps | None = None
        self._scores: np.ndarray | None = None
        self._outline: list[np.ndarray] | None = None
        self._top: np.ndarray | None = None
        self._fans: Fans | None = None
        self._config: Mapping[str, Any] = {}
        self._picture = True

    # -- low level
    def _channel(self, topic: str) -> int:
        if topic not in self._channels and topic in self._fg.FOXGLOVE_TOPICS:
            cls = self._fg.FOXGLOVE_TOPICS[topic]
            name = cls.DESCRIPTOR.full_name
            if name not in self._schemas:
                self._schemas[name] = self._mcap.register_schema(
                    name, "protobuf", self._fg.schema_data(cls)
                )
            self._channels[topic] = self._mcap.register_channel(
                topic, "protobuf", self._schemas[name]
            )
        if topic not in self._channels:
            encoding, schema = TOPICS[topic]
            if schema not in self._schemas:
                if encoding == "json":
                    data = json.dumps(json_schemas()[schema]).encode()
                    sid = self._mcap.register_schema(schema, "jsonschema", data)
                else:
                    sid = self._mcap.register_schema(schema, "protobuf", pb_schema())
                self._schemas[schema] = sid
            self._channels[topic] = self._mcap.register_channel(
                topic, encoding, self._schemas[schema]
            )
        return self._channels[topic]

    def _write(self, topic: str, message: Any) -> None:
        if topic in TOPICS and TOPICS[topic][0] == "json":
            data = json.dumps(_jsonable(message), separators=(",", ":")).encode()
        else:
            data = message.SerializeToString()
        self._time = max(self._time + 1, time.time_ns())  # strictly increasing log times
        try:
            self._mcap.add_message(self._channel(topic), self._time, data, self._time)
        except OSError as exc:
            raise self._naming_the_log(exc) from None

    def _naming_the_log(self, exc: OSError) -> OSError:
        """The OS error of a write (a full disk, a file-size limit) naming the log file: the
        message then says which file could not be written."""
        if exc.filename is not None or exc.errno is None:
            return exc
        return type(exc)(exc.errno, exc.strerror, str(self.path))

    def _show(self, topic: str, build: Any, *args: Any) -> None:
        """A Foxglove channel's message ``build(*args, ns)``, stamped with its log time."""
        ns = max(self._time + 1, time.time_ns())
        self._write(topic, build(*args, ns))

    # -- records
    def log_run_info(self, config: Mapping[str, Any], name: str) -> None:
        self._config = {**config, "name": name}
        self._picture = bool((config.get("log") or {}).get("picture", True))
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
        self._show("/foxglove/log", self._fg.log_record, level, message)

    def log_outline(self, loops: Iterable[np.ndarray] | None) -> None:
        loops = None if loops is None else list(loops)
        msg = pb_classes()["Outline"](present=loops is not None)
        msg.loops.extend(_polyline(lp) for lp in loops or ())
        self._write("/fcgrasp/outline", msg)
        if loops:
            self._outline = loops
            self._show("/foxglove/scene", self._fg.outline_scene, loops)

    def log_contacts(self, c: Contacts) -> None:
        msg = pb_classes()["Contacts"](
            count=len(c),
            points=c.points.ravel().tolist(),
            normals=c.normals.ravel().tolist(),
            has_outline=c.outline is not None,
            meta_json=json.dumps(_jsonable(c.meta)),
            has_loops=c.loop is not None,
        )
        if c.loop is not None:
            msg.loop.extend(c.loop.tolist())
            msg.order.extend(c.order.tolist())
        msg.outline.extend(_polyline(lp) for lp in c.outline or ())
        self._write("/fcgrasp/contacts", msg)
        self._contacts = c
        if self._outline is None and c.outline:
            self._outline = list(c.outline)
            self._show("/foxglove/scene", self._fg.outline_scene, self._outline)
        self._show("/foxglove/contacts", self._fg.contacts_cloud, c)
        self._show("/foxglove/normals", self._fg.normal_poses, c)

    def log_fans(self, f: Fans) -> None:
        fr = f.friction
        msg = pb_classes()["Fans"](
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
        self._fans = f
        c = f.contacts if f.contacts is not None else self._contacts
        if c is not None and len(c) == len(f):
            self._show("/foxglove/scene", self._fg.cones_scene, c, f)

    def log_grasps(self, g: Grasps) -> None:
        """Triples and pairs, chunked (the closure stage's grasps, logged once)."""
        self._grasps = g
        total = len(g)
        for s, e in _chunks(total):
            msg = pb_classes()["GraspChunk"](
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
            msg = pb_classes()["PairChunk"](present=pairs is not None)
            msg.start, msg.total = s, ptotal
            if pairs is not None:
                msg.ij.extend(pairs[s:e].ravel().tolist())
            self._write("/fcgrasp/pairs", msg)

    def log_scores(self, scores: np.ndarray | None) -> None:
        self._scores = scores
        total = 0 if scores is None else len(scores)
        for s, e in _chunks(total):
            msg = pb_classes()["ScoreChunk"](present=scores is not None, start=s, total=total)
            if scores is not None:
                msg.scores.extend(np.asarray(scores[s:e], dtype=np.float64).tolist())
            self._write("/fcgrasp/scores", msg)

    def log_top(self, rows: np.ndarray) -> None:
        self._top = np.asarray(rows, dtype=np.int64)
        self._write("/fcgrasp/top", pb_classes()["Top"](rows=self._top.tolist()))

    def _show_result(self, line: str) -> None:
        """The Foxglove channels that close a run: the top grasps' scene, the picture of the
        run and the status line. A picture that cannot be rendered is said on
        ``/foxglove/log``; it never costs the run its log."""
        c, g = self._contacts, self._grasps
        rows = self._top if self._top is not None else np.zeros(0, np.int64)
        if c is not None and g is not None and len(rows) and g.n in (None, len(c)):
            t = g.triples[rows[: self._fg.SCENE_GRASPS]]
            s = None if self._scores is None else self._scores[rows[: self._fg.SCENE_GRASPS]]
            self._show("/foxglove/scene", self._fg.grasps_scene, c, t, s)
        if c is not None and self._picture:
            try:
                png = _render_picture(self, rows)
            except Exception as exc:  # display only: the exact record is complete
                self._show("/foxglove/log", self._fg.log_record, "warning", f"no picture: {exc!r}")
            else:
                self._show("/foxglove/picture", self._fg.picture, png)
        level = "info" if line.startswith("run finished") else "error"
        self._show("/foxglove/log", self._fg.log_record, level, line)

    def log_stage(self, stage: str, result: Any, seconds: float) -> None:
        """The stage's record (time, summary, stats) and its data on the bulk channels."""
        summary: dict[str, Any] = {"type": type(result).__name__}
        stats = None
        if stage == "object" and hasattr(result, "loops"):
            summary["name"] = getattr(result, "name", "")
            if getattr(result, "notes", ()):
                summary["notes"] = list(result.notes)
            if getattr(result, "frame", None) is not None:  # a mesh's outline: its 3-D frame
                summary["frame"] = np.asarray(result.frame, dtype=np.float64).tolist()
            if getattr(result, "cuts", ()):  # several cuts: each one's height and frame
                summary["cut_heights"] = [float(h) for h in result.heights]
                summary["cut_frames"] = [
                    np.asarray(c.frame, dtype=np.float64).tolist() for c in result.cuts
                ]
                summary["cut_loops"] = [len(c.loops()) for c in result.cuts]  # outline order
            if getattr(result, "approach", None) is not None:
                summary["approach"] = np.asarray(result.approach, dtype=np.float64).tolist()
            caps = result.caps() if hasattr(result, "caps") else ()
            if len(caps):  # boundary that is not material: arc-length intervals
                summary["caps"] = np.asarray(caps, dtype=np.float64).tolist()
                summary["cap_fraction"] = 1.0 - result.material_length / result.perimeter
            self.log_outline(result.loops())
            if getattr(result, "solid", None) is not None:
                mesh = pb_classes()["Mesh"](**mesh_message_fields(result.solid))
                self._write("/fcgrasp/mesh", mesh)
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
        line = f"run {status}" + (f" at stage {stage}" if stage and status != "finished" else "")
        self._show_result(line + (f": {record['error']}" if error is not None else ""))
        self._write("/fcgrasp/status", record)
        try:
            self._mcap.finish()
            self._file.flush()
            os.fsync(self._file.fileno())  # before the check below: a full disk fails here
            self._file.close()
        except OSError as exc:
            raise self._naming_the_log(exc) from None
        if self.path.exists() and not self.force:  # appeared while the run went on
            self.abort()
            raise FcgraspError(f"{self.path}: log file appeared during the run; not overwritten")
        return publish(self.tmp, self.path)

    def abort(self) -> None:
        """Close and delete the temporary file (nothing is left at ``path``)."""
        discard(self.tmp, self._file)
