"""The run log reader: an fcgrasp MCAP read back exactly, complete or not."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..types import Contacts, Fans, Friction, Grasps, RunResult
from ._schema import FORMAT, PROFILE, READABLE_VERSIONS, TOPICS, pb_classes

__all__ = ["RunLog", "read_run_log", "read_run"]


@dataclass(frozen=True)
class RunLog:
    """Everything a run log holds; fields of stages that did not run are None.

    status: "finished", "failed" (with ``error`` and ``failed_stage``) or "incomplete" (no
    status record: a log whose writer stopped without finishing).
    plugin_failures: one line per plugin hook that raised during the run and was contained
    (a run can be ``finished`` with some: an observer that failed after the result existed).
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
    plugin_failures: tuple[str, ...] = ()
    #: the object's mesh (``/fcgrasp/mesh``, format 4): vertices (v, 3) float64 in the mesh's
    #: frame and triangles (f, 3) int64, decimated for display; None for a planar object
    #: and in older logs
    mesh: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def frame(self) -> np.ndarray | None:
        """The object's 4x4 plane-to-mesh transform (``Shape.frame``), or None."""
        f = self.stages.get("object", {}).get("summary", {}).get("frame")
        return None if f is None else np.asarray(f, dtype=np.float64)

    @property
    def approach(self) -> np.ndarray | None:
        """A silhouette's approach direction in the mesh frame, or None."""
        a = self.stages.get("object", {}).get("summary", {}).get("approach")
        return None if a is None else np.asarray(a, dtype=np.float64)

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
                + f"{why} (fcgrasp.read_run_log reads the partial record)"
            )
        missing = [
            name for name in ("contacts", "fans", "grasps", "top") if getattr(self, name) is None
        ]
        if missing:
            raise InputError(f"{self.path}: a finished run log without {', '.join(missing)}")
        cuts = self.stages.get("object", {}).get("summary", {})  # several cuts: their frames
        return RunResult(
            dict(self.config),
            self.contacts,
            self.fans,
            self.grasps,
            self.top,
            self.timings,
            str(self.path),
            frame=self.frame,
            approach=self.approach,
            cut_heights=tuple(float(h) for h in cuts.get("cut_heights", ())),
            cut_frames=tuple(np.asarray(f, dtype=np.float64) for f in cuts.get("cut_frames", ())),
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
        from mcap.reader import make_reader  # here: ``import fcgrasp`` does not need mcap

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
    """Read an fcgrasp run log, complete or not (see :class:`RunLog`).

    >>> import os, tempfile, fcgrasp
    >>> d = tempfile.TemporaryDirectory()
    >>> log = os.path.join(d.name, "run.mcap")
    >>> result = fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=log)
    >>> run = read_run_log(log)
    >>> run.status, run.info["name"], len(run.contacts), run.stages["closure"]["summary"]
    ('finished', 'default', 12, {'type': 'Grasps', 'count': 40, 'pairs': 2})
    >>> d.cleanup()
    """
    path = Path(path)
    info: dict[str, Any] | None = None
    status: dict[str, Any] | None = None
    outline = contacts_msg = fans_msg = top_msg = mesh = None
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
                value = pb_classes()[schema.split(".", 1)[1]].FromString(data)
        except Exception as exc:
            raise InputError(f"{path}: message on {topic} does not decode: {exc}") from None
        if topic == "/fcgrasp/run":
            if value.get("format") != FORMAT:
                raise InputError(f"{path}: /fcgrasp/run is not an {FORMAT!r} record")
            version = int(value.get("format_version", 0))
            if version not in READABLE_VERSIONS:
                low, high = READABLE_VERSIONS[0], READABLE_VERSIONS[-1]
                when = "newer" if version > high else "older"
                raise InputError(
                    f"{path}: log format version {version} is {when} than this fcgrasp reads "
                    f"({low} to {high}); run the config again with this fcgrasp"
                )
            info = value
        elif topic == "/fcgrasp/outline":
            outline = _loops(value.loops) if value.present else None
        elif topic == "/fcgrasp/mesh":
            mesh = (
                np.array(value.vertices, dtype=np.float64).reshape(-1, 3),
                np.array(value.faces, dtype=np.int64).reshape(-1, 3),
            )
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
        plugin_failures=tuple((status or {}).get("plugin_failures", ())),
        outline=outline,
        contacts=contacts,
        fans=fans,
        grasps=grasps,
        top=top,
        stages=stages,
        messages=messages,
        mesh=mesh,
    )


def read_run(path: str | Path) -> RunResult:
    """Read a finished run's log back as the :class:`RunResult` ``run_pipeline`` returned:
    config, contacts, fans, grasps (triples, n, scores, pairs, stats), top and timings.

    Raises InputError naming the file if it is not a complete fcgrasp run log.

    >>> import os, tempfile, fcgrasp
    >>> d = tempfile.TemporaryDirectory()
    >>> log = os.path.join(d.name, "run.mcap")
    >>> result = fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=log)
    >>> same = read_run(log)
    >>> same.grasps.triples.tolist() == result.grasps.triples.tolist(), same.top[:3].tolist()
    (True, [10, 21, 12])
    >>> d.cleanup()
    """
    return read_run_log(path).result()
