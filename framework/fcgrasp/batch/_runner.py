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
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..api import call_with_options
from ..config import load_config, resolve_config
from ..errors import ConfigError, FcgraspError
from ..options import validate_batch
from ..planning import build_plan
from ..plugins import load_plugin_modules, lookup
from ..progress import progress
from ._job import failed_row, run_object
from ._objects import log_name, match_objects, object_config
from ._plot import plot_summary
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
) -> BatchResult:
    """Run the pipeline of ``config`` (a YAML path or a mapping) over every object file.

    ``objects``: glob patterns, files or folders (default ``batch.objects``); ``out``: the
    output folder (default ``batch.out``). A bad config, pattern or executor raises
    :class:`fcgrasp.ConfigError` / :class:`fcgrasp.PluginError` before any object runs; a
    bad object only fails its row. On KeyboardInterrupt the running jobs are stopped, the
    summary holds every finished row, and the interrupt is raised again.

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
    run_executor = lookup("executors", name, "batch.executor").impl
    limits = {"timeout": settings.timeout, "max_file_mb": settings.max_file_mb}
    workers, force = settings.workers, settings.force

    load_plugin_modules(cfg["plugins"])  # the template may name a plugin's shape
    out_dir = Path(out)
    files = match_objects(patterns, "--objects" if objects else f"{source}: batch.objects")
    tasks = []
    for f in files:
        log = str((out_dir / "logs" / log_name(f)).absolute())
        ocfg = object_config(cfg, f, log, source)
        tasks.append(
            {
                "object": f,
                "config": ocfg,
                "log": log,
                "max_file_mb": limits["max_file_mb"],
                "plugin_folder": folder,
            }
        )
    for t in tasks:  # one plan per object: a bad name or option fails before any work
        build_plan(t["config"])

    out_dir.mkdir(parents=True, exist_ok=True)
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
    bar = progress(len(todo), desc=f"batch ({name})", unit="obj") if show_progress else None
    failed = 0
    try:
        for task, outcome in jobs:
            row = outcome if isinstance(outcome, dict) else failed_row(task, _describe(outcome))
            summary.add(row)
            result.ran += 1
            failed += row["status"] != "ok"
            if bar is not None:
                bar.set_postfix(ok=result.ran - failed, failed=failed, refresh=False)
                bar.update(1)
    except KeyboardInterrupt:
        result.interrupted = True
        raise
    finally:
        close = getattr(jobs, "close", None)
        if close is not None:
            close()  # stops the executor's running jobs
        if bar is not None:
            bar.close()
        if summary.rows:
            summary.write()  # a row recorded in memory when the interrupt came is kept too
        result.rows = [summary.rows[t["object"]] for t in tasks if t["object"] in summary.rows]
        if result.rows:
            result.plot = plot_summary(result.rows, out_dir / "summary.png")
    return result
