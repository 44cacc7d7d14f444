"""``DIR/summary.parquet``: one row per object, rewritten atomically as results arrive.

Columns: ``object`` (absolute path), ``status`` (``ok`` / ``failed``), ``error``, ``n``,
``K``, ``two_finger_pairs``, ``seconds``, ``best_score``, ``top`` (the top-ranked triples,
best first, as lists ``[i, j, k]``), ``log`` (the object's MCAP path). Missing values are
nulls (a failed row has no ``K``; a run with K = 0 has no ``best_score``).

Every write goes to a temporary file in the same folder that is then renamed over the
summary, so a reader (or a crash, or Ctrl-C) only ever sees a complete file holding every
row finished so far.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from .._atomic import replacing
from ..errors import ConfigError

__all__ = ["SCHEMA", "COLUMNS", "Summary", "read_summary"]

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
    ]
)
COLUMNS = tuple(SCHEMA.names)
#: columns a summary written before they existed may lack (read back as null)
OPTIONAL = ("top_3d",)


def read_summary(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a summary file, as dicts (one clear error if it is not one).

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
    ConfigError DIR/nothing.parquet: cannot read the batch summary: DIR/nothing.parquet
    >>> d.cleanup()
    """
    p = Path(path)
    try:
        table = pq.read_table(p)
    except (OSError, pa.ArrowException) as exc:
        raise ConfigError(f"{p}: cannot read the batch summary: {exc}") from None
    missing = [c for c in COLUMNS if c not in table.column_names and c not in OPTIONAL]
    if missing:
        raise ConfigError(f"{p}: not a batch summary (no column {', '.join(missing)})")
    have = [c for c in COLUMNS if c in table.column_names]
    return [{c: row.get(c) for c in COLUMNS} for row in table.select(have).to_pylist()]


class Summary:
    """The rows of a batch by object, and the file they are written to."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.rows: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            for row in read_summary(self.path):
                self.rows[row["object"]] = row

    def done(self, obj: str) -> bool:
        """True when ``obj`` has an ok row whose log is still there (resuming skips it)."""
        row = self.rows.get(obj)
        return bool(row and row["status"] == "ok" and row["log"] and os.path.exists(row["log"]))

    def add(self, row: Mapping[str, Any]) -> None:
        """Record (or replace) an object's row and write the file."""
        self.rows[row["object"]] = {c: row.get(c) for c in COLUMNS}
        self.write()

    def table(self, objects: Iterable[str] | None = None) -> pa.Table:
        """The rows (of ``objects``, default all) as an Arrow table, sorted by object."""
        keys = sorted(self.rows if objects is None else (o for o in objects if o in self.rows))
        return pa.Table.from_pylist([self.rows[k] for k in keys], schema=SCHEMA)

    def write(self) -> None:
        """Write every row to a temporary file and rename it over the summary."""
        with replacing(self.path) as tmp:
            pq.write_table(self.table(), tmp)
