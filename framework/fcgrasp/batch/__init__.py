"""Batch runs: the same pipeline over a data set of object files, one machine or a cluster.

``fcgrasp.run_batch(config, objects, out)`` (and ``fcgrasp batch``) matches the object
files, builds one pipeline config per file from the config's ``object:`` template, runs
every object in isolation through an executor plugin (``register_executors``: ``local``
process pool, ``ray``), and keeps ``OUT/summary.parquet`` and ``OUT/summary.png`` up to
date. See docs/batch.md.
"""

from __future__ import annotations

from ._job import run_object
from ._objects import file_types, match_objects, object_config, reads
from ._plot import plot_summary
from ._progress import BatchProgress
from ._runner import BatchResult, run_batch
from ._summary import COLUMNS, SCHEMA, Summary, journal_path, read_summary

__all__ = [
    "run_batch",
    "BatchResult",
    "run_object",
    "match_objects",
    "object_config",
    "file_types",
    "reads",
    "read_summary",
    "Summary",
    "COLUMNS",
    "SCHEMA",
    "plot_summary",
    "BatchProgress",
    "journal_path",
]
