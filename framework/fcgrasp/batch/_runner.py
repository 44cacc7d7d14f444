"""``run_batch``: the pipeline over every matched object file, through an executor plugin.

The settings come from the arguments, else the config's ``batch:`` section (merged over
``configs/default.yaml``'s, where the defaults live), checked by
:class:`fcgrasp.options.BatchSection`.
Each object runs the whole pipeline in isolation (:func:`fcgrasp.batch._job.run_object`)
and logs to ``OUT/logs/<stem>-<hash>.mcap``; its row goes to ``OUT/summary.parquet`` as
soon as it arrives. Objects whose row is already ok (and whose log is still there) are
skipped unless ``force``, so running the same batch again goes on where it stopped.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._atomic import sweep_stale
from ..api import call_with_options
from ..config import load_config, resolve_config
from ..errors import ConfigError, FcgraspError
from ..options import validate_batch
from ..planning import build_plan
from ..plugins import load_plugin_modules, lookup
from ._job import failed_row, run_object
from ._objects import log_name, match_objects, object_config
from ._plot import plot_summary
from ._progress import BatchProgress
from ._summary import Summary

__all__ = ["run_batch", "BatchResult"]


@dataclass
class BatchResult:
    """What a batch did: the summary and plot files and the rows of its objects."""

    summary: Path
    plot: Path | None
    rows: list[dict[str, Any]] = field(default_factory=list)
    ran: int = 0
    skipped: int = 0
    interrupted: bool = False
    #: seconds: ``prepare`` (configs and checks before the first object), ``summary`` (the
    #: journal and summary writes), ``plot``, ``total`` (the whole call)
    timings: dict[str, float] = field(default_factory=dict)
    #: what went wrong outside the objects without stopping the batch (the plot unwritten)
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> int:
        return sum(r["status"] == "ok" for r in self.rows)

    @property
    def failed(self) -> int:
        return len(self.rows) - self.ok

    @property
    def exit_code(self) -> int:
        """0 when every object is ok, 1 when any failed (the CLI's exit status)."""
        return 1 if self.failed else 0


def _describe(exc: BaseException) -> str:
    """One line for an executor's failure outcome (a time-out reads as itself)."""
    msg = str(exc).replace("\n", " ").strip()
    if isinstance(exc, (FcgraspError, TimeoutError)) and msg:
        return msg
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


def run_batch(
    config: str | os.PathLike[str] | Mapping[str, Any] | None = None,
    objects: Sequence[str] | None = None,
    out: str | os.PathLike[str] | None = None,
    *,
    executor: str | None = None,
    workers: int | None = None,
    timeout: float | None = None,
    max_file_mb: float | None = None,
    force: bool | None = None,
    address: str | None = None,
    show_progress: bool = True,
    progress: Mapping[str, Any] | None = None,
) -> BatchResult:
    """Run the pipeline of ``config`` (a YAML path or a mapping) over every object file.

    ``objects``: glob patterns, files or folders (default ``batch.objects``); ``out``: the
    output folder (default ``batch.out``). A bad config, pattern or executor raises
    :class:`fcgrasp.ConfigError` / :class:`fcgrasp.PluginError` before any object runs; a
    bad object only fails its row. On KeyboardInterrupt the running jobs are stopped, the
    summary holds every finished row, and the interrupt is raised again.

    ``show_progress``: a bar on a terminal, else a line now and then
    (:class:`fcgrasp.batch.BatchProgress`, whose options ``progress`` gives).

    One polygon file (a CSV of vertices) in a temporary folder, through one worker:

    >>> import os, tempfile
    >>> from pathlib import Path
    >>> d = tempfile.TemporaryDirectory()
    >>> _ = Path(d.name, "square.csv").write_text("0,0\\n4,0\\n4,4\\n0,4\\n")
    >>> cfg = {"contacts": {"sampler": "lattice", "count": 12}, "fans": {"friction": "1/5"}}
    >>> out = os.path.join(d.name, "out")
    >>> batch = run_batch(cfg, [d.name], out, workers=1, show_progress=False)
    >>> batch.ok, batch.failed, batch.rows[0]["K"], sorted(os.listdir(out))
    (1, 0, 64, ['logs', 'summary.parquet', 'summary.png'])
    >>> d.cleanup()
    """
    started = time.perf_counter()
    folder = None  # where the config's plugins: modules may live
    if config is None or isinstance(config, (str, os.PathLike)):
        cfg = load_config(config)
        source = str(config or "default.yaml")
        folder = str(Path(config).parent.absolute()) if config is not None else None
    else:
        cfg = resolve_config(dict(config), source="config")
        source = "config"
    given = {
        "objects": [os.fspath(p) for p in objects] if objects else None,
        "out": os.fspath(out) if out is not None else None,
        "executor": executor,
        "workers": workers,
        "timeout": timeout,
        "max_file_mb": max_file_mb,
        "force": force,
        "address": address,
    }
    settings = validate_batch(
        {**cfg["batch"], **{k: v for k, v in given.items() if v is not None}}, source
    )
    patterns = settings.objects
    if not patterns:
        raise ConfigError(f"{source}: no objects: give --objects PATTERN or batch.objects")
    out = settings.out
    if not out:
        raise ConfigError(f"{source}: no output folder: give --out DIR or batch.out")
    name = settings.executor
    options = dict(settings.options)
    if settings.address is not None:
        options["address"] = settings.address
    # the config's plugins first: the template may name a plugin's shape or executor
    load_plugin_modules(cfg["plugins"], folder=folder)
    run_executor = lookup("executors", name, "batch.executor").impl
    limits = {"timeout": settings.timeout, "max_file_mb": settings.max_file_mb}
    workers, force = settings.workers, settings.force

    out_dir = Path(out)
    files = match_objects(patterns, "--objects" if objects else f"{source}: batch.objects")
    configs = _ObjectConfigs(cfg, source)
    tasks = []
    for f in files:
        log = str((out_dir / "logs" / log_name(f)).absolute())
        tasks.append(
            {
                "object": f,
                "config": configs.config(f, log),
                "log": log,
                "max_file_mb": limits["max_file_mb"],
                "plugin_folder": folder,
            }
        )
    # one plan per object type met: the configs of one type differ only in object.file, name
    # and log.output, so a bad name or option of any object fails before any work
    for config in configs.checked():
        build_plan(config)
    prepared = time.perf_counter()

    out_dir.mkdir(parents=True, exist_ok=True)
    for folder_ in (out_dir, out_dir / "logs"):
        sweep_stale(folder_)  # what a killed batch (or a killed worker) left
    summary = Summary(out_dir / "summary.parquet")
    todo = [t for t in tasks if force or not summary.done(t["object"])]
    result = BatchResult(summary.path, None, skipped=len(tasks) - len(todo))
    # built even with nothing to run, so that a wrong option is always reported
    jobs: Iterator[tuple[Mapping[str, Any], Any]] = call_with_options(
        run_executor,
        "batch",
        name,
        run_object,
        iter(todo),
        workers=workers,
        timeout=limits["timeout"],
        **options,
    )
    if not todo:
        jobs.close()
    bar = BatchProgress(len(todo), name, **(progress or {})) if show_progress else None
    try:
        for task, outcome in jobs:
            row = outcome if isinstance(outcome, dict) else failed_row(task, _describe(outcome))
            summary.add(row)
            result.ran += 1
            if bar is not None:
                bar.update(row["status"] == "ok")
    except KeyboardInterrupt:
        result.interrupted = True
        raise
    finally:
        close = getattr(jobs, "close", None)
        try:
            if close is not None:
                close()  # stops the executor's running jobs
        finally:
            if bar is not None:
                bar.close()
            try:
                summary.close()  # a row recorded when the interrupt came is kept too
            finally:
                for folder_ in (out_dir, out_dir / "logs"):
                    sweep_stale(folder_)  # the temporary logs of the jobs stopped
        result.rows = [summary.rows[t["object"]] for t in tasks if t["object"] in summary.rows]
        t0 = time.perf_counter()
        if result.rows:
            try:
                result.plot = plot_summary(result.rows, out_dir / "summary.png")
            except FcgraspError as exc:  # the rows are safe in the summary: say it, go on
                result.warnings.append(str(exc))
        now = time.perf_counter()
        result.timings = {
            "prepare": prepared - started,
            "summary": summary.seconds,
            "plot": now - t0,
            "total": now - started,
        }
    return result


class _ObjectConfigs:
    """Each object's pipeline config (``object_config``), validated once per file extension:
    the configs of two files of one extension differ only in ``object.file``, ``name`` and
    ``log.output``, which are put into a copy of the first one's (validating 100,000 configs
    field by field took minutes before the first object ran)."""

    def __init__(self, template: Mapping[str, Any], source: str) -> None:
        self.template, self.source = template, source
        self.first: dict[str, dict[str, Any]] = {}  # extension -> its first config

    def config(self, file: str, log: str) -> dict[str, Any]:
        ext = Path(file).suffix.lower()
        first = self.first.get(ext)
        if first is None:
            first = self.first[ext] = object_config(self.template, file, log, self.source)
            return first
        return {
            **first,
            "name": f"{self.template['name']}-{Path(file).stem}",
            "object": {**first["object"], "file": file},
            "log": {**first["log"], "output": log},
        }

    def checked(self) -> list[dict[str, Any]]:
        """One config per object type met (for ``build_plan``)."""
        by_type = {c["object"]["type"]: c for c in reversed(list(self.first.values()))}
        return list(by_type.values())
