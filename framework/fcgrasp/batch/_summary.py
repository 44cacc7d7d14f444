"""``DIR/summary.parquet``: one row per object, kept complete as results arrive.

Columns: ``object`` (absolute path), ``status`` (``ok`` / ``failed``), ``error``, ``n``,
``K``, ``two_finger_pairs``, ``seconds``, ``best_score``, ``top`` (the top-ranked triples,
best first, as lists ``[i, j, k]``), ``log`` (the object's MCAP path). Missing values are
nulls (a failed row has no ``K``; a run with K = 0 has no ``best_score``).

A Parquet file cannot be appended to, and rewriting it whole after every row costs time in
proportion to the rows so far (quadratic over a batch: hours at 100,000 objects). So each
row is first appended to a journal, ``DIR/summary.journal`` (one JSON line, written with
one ``write`` call: a crash loses at most the line being written, and a torn last line is
ignored), and ``summary.parquet`` is rewritten from all the rows when the time since its
last rewrite is at least :data:`REWRITE_RATIO` times that rewrite's duration, and at the
end of every batch, however it ends (a Python exception, Ctrl-C, SIGTERM). The rewrites thus
take at most 1 / (1 + REWRITE_RATIO) of the batch's time (2.5 %), and while a rewrite is
cheap, as for every batch of ordinary size, it happens after every row. Each rewrite goes to
a temporary file renamed over the summary, then empties the journal. After a crash
(SIGKILL, a power cut of the driver) ``summary.parquet`` is a complete file holding the
rows up to its last rewrite and the journal holds the rest; :func:`read_summary` and the
next batch on the folder read both, and that batch folds the journal in.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from .._atomic import replacing
from ..errors import ConfigError, FcgraspError

__all__ = ["SCHEMA", "COLUMNS", "REWRITE_RATIO", "Summary", "read_summary", "journal_path"]

SCHEMA = pa.schema(
    [
        ("object", pa.string()),
        ("status", pa.string()),
        ("error", pa.string()),
        ("n", pa.int64()),
        ("K", pa.int64()),
        ("two_finger_pairs", pa.int64()),
        ("seconds", pa.float64()),
        ("best_score", pa.float64()),
        ("top", pa.list_(pa.list_(pa.int64(), 3))),
        ("log", pa.string()),
        # a mesh object's top grasps in the mesh frame: per grasp, per contact
        # [x, y, z, nx, ny, nz] (RunResult.top_3d); null for a planar object
        ("top_3d", pa.list_(pa.list_(pa.list_(pa.float64(), 6), 3))),
        # an object cut at several heights (mesh-section levels / heights): the cut of each
        # top grasp (RunResult.top_cuts); null for one outline
        ("top_cut", pa.list_(pa.int64())),
    ]
)
COLUMNS = tuple(SCHEMA.names)
#: ``summary.parquet`` is rewritten once the time since its last rewrite is this many times
#: that rewrite's duration (so rewriting takes at most 1/40 of a batch's time)
REWRITE_RATIO = 39.0
#: columns a summary written before they existed may lack (read back as null)
OPTIONAL = ("top_3d", "top_cut")


def journal_path(summary: str | os.PathLike[str]) -> Path:
    """The journal beside a summary file: ``summary.parquet`` -> ``summary.journal``.

    >>> journal_path("runs/parts/summary.parquet").name
    'summary.journal'
    """
    p = Path(summary)
    return p.with_name(f"{p.stem}.journal")


def _journal_rows(path: Path) -> list[dict[str, Any]]:
    """The complete rows of a journal, oldest first (a torn last line is left out; an
    :data:`OPTIONAL` column a line lacks is null)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the batch journal: {exc.strerror or exc}") from None
    required = set(COLUMNS) - set(OPTIONAL)
    rows = []
    for line in data.split(b"\n")[:-1]:  # the piece after the last newline is torn
        try:
            row = json.loads(line)
        except ValueError:
            continue  # a line torn by a crash, with another written after it
        if isinstance(row, dict) and required <= set(row) <= set(COLUMNS):
            rows.append({c: row.get(c) for c in COLUMNS})
    return rows


def _reason(exc: Exception, path: Path) -> str:
    """What went wrong reading ``path``, without the path again (pyarrow's message for a
    missing file is the path itself)."""
    if isinstance(exc, FileNotFoundError):
        return "no such file"
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    text = str(exc).replace(str(path), "").strip(" :'\"")
    return text or type(exc).__name__


def read_summary(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a summary file, as dicts, sorted by object (one clear error if it is not
    one), with the rows its journal holds that a crash kept from being rewritten into it.

    >>> import os, tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> path = os.path.join(d.name, "summary.parquet")
    >>> summary = Summary(path)
    >>> summary.add({"object": "a.stl", "status": "ok", "n": 100, "K": 120, "best_score": 0.12})
    >>> summary.write()
    >>> [(r["object"], r["status"], r["K"]) for r in read_summary(path)]
    [('a.stl', 'ok', 120)]
    >>> try:
    ...     read_summary(os.path.join(d.name, "nothing.parquet"))
    ... except Exception as exc:
    ...     print(type(exc).__name__, str(exc).replace(d.name, "DIR"))
    ConfigError DIR/nothing.parquet: cannot read the batch summary: no such file
    >>> d.cleanup()
    """
    p = Path(path)
    journal = journal_path(p)
    rows: dict[str, dict[str, Any]] = {}
    if p.exists() or not journal.exists():
        try:
            table = pq.read_table(p)
        except (OSError, pa.ArrowException) as exc:
            raise ConfigError(f"{p}: cannot read the batch summary: {_reason(exc, p)}") from None
        missing = [c for c in COLUMNS if c not in table.column_names and c not in OPTIONAL]
        if missing:
            raise ConfigError(f"{p}: not a batch summary (no column {', '.join(missing)})")
        have = [c for c in COLUMNS if c in table.column_names]
        rows = {r["object"]: {c: r.get(c) for c in COLUMNS} for r in table.select(have).to_pylist()}
    for row in _journal_rows(journal):
        rows[row["object"]] = row
    return [rows[k] for k in sorted(rows)]


class Summary:
    """The rows of a batch by object, their journal and the summary file (module docstring).

    ``seconds``: the time spent writing the journal and the summary, for the batch's
    bookkeeping figures.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.journal = journal_path(self.path)
        self.rows: dict[str, dict[str, Any]] = {}
        if self.path.exists() or self.journal.exists():
            for row in read_summary(self.path):
                self.rows[row["object"]] = row
        self._fd: int | None = None
        self._pending = self.journal.exists()  # rows the summary file does not hold yet
        self._last_write = 0.0  # duration of the last rewrite
        self._last_end = float("-inf")  # when it ended (monotonic)
        self.seconds = 0.0

    def done(self, obj: str) -> bool:
        """True when ``obj`` has an ok row whose log is still there (resuming skips it)."""
        row = self.rows.get(obj)
        return bool(row and row["status"] == "ok" and row["log"] and os.path.exists(row["log"]))

    def _append(self, row: Mapping[str, Any]) -> None:
        if self._fd is None:
            try:
                self._fd = os.open(self.journal, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o666)
            except OSError as exc:
                raise self._error("journal", self.journal, exc) from None
        line = json.dumps(row, separators=(",", ":")).encode() + b"\n"
        try:
            written = os.write(self._fd, line)
            if written != len(line):  # a short write (a file-size limit, a full disk)
                raise OSError(27, os.strerror(27))
        except OSError as exc:
            raise self._error("journal", self.journal, exc) from None

    def add(self, row: Mapping[str, Any]) -> None:
        """Record (or replace) an object's row: journal it, and rewrite the summary file
        when that is due (module docstring)."""
        t0 = time.perf_counter()
        clean = {c: row.get(c) for c in COLUMNS}
        self.rows[clean["object"]] = clean
        try:
            self._append(clean)
        finally:
            self._pending = True
            self.seconds += time.perf_counter() - t0
        if time.monotonic() - self._last_end >= REWRITE_RATIO * self._last_write:
            self.write()

    def table(self, objects: Iterable[str] | None = None) -> pa.Table:
        """The rows (of ``objects``, default all) as an Arrow table, sorted by object."""
        keys = sorted(self.rows if objects is None else (o for o in objects if o in self.rows))
        return pa.Table.from_pylist([self.rows[k] for k in keys], schema=SCHEMA)

    def write(self) -> None:
        """Rewrite the summary file from every row (a temporary file renamed over it), then
        empty the journal."""
        t0 = time.perf_counter()
        try:
            try:
                with replacing(self.path) as tmp:
                    pq.write_table(self.table(), tmp)
            except (OSError, pa.ArrowException) as exc:
                raise self._error("summary", self.path, exc) from None
            if self._fd is not None:
                os.ftruncate(self._fd, 0)  # O_APPEND: the next line goes at the start
            elif self.journal.exists():
                self.journal.unlink()
            self._pending = False
        finally:
            end = time.perf_counter()
            self._last_write = end - t0
            self._last_end = time.monotonic()
            self.seconds += self._last_write

    def close(self) -> None:
        """Rewrite the summary if a row is not in it yet, and remove the (empty) journal."""
        try:
            if self._pending and self.rows:
                self.write()
        finally:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None
        if not self._pending:
            self.journal.unlink(missing_ok=True)

    @staticmethod
    def _error(what: str, path: Path, exc: BaseException) -> FcgraspError:
        """One line naming the file and the OS error (pyarrow's own text for the rest)."""
        errno = getattr(exc, "errno", None)
        reason = os.strerror(errno) if errno else str(exc).replace("\n", " ")
        if errno:
            reason = f"[Errno {errno}] {reason}"
        return FcgraspError(f"{path}: cannot write the batch {what}: {reason}")
