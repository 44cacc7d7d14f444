"""The MCAP run logger: writes ``run.out`` (when set) through the run-event hooks.

The file is written to a temporary file and renamed when the run ends; each hook returns
the file it completed, and the pipeline collects it into the result (or the
:class:`fcgrasp.RunFailed` error). A run that fails still leaves a valid MCAP at ``run.out``
holding everything logged up to the failure, its ``/fcgrasp/status`` record saying
``failed``, the failing stage and the error. If the log itself cannot be completed, the
temporary file is removed, nothing is left, and the hook raises (the pipeline reports it).

``fcgrasp_run_finished`` runs last (``trylast``), so the failures of other plugins'
``fcgrasp_run_finished`` are recorded in the status record of the finished run.

It writes through ``fcgrasp.api.RunLogWriter``, the writing half of the log format whose
reading half (``fcgrasp.read_run``, ``fcgrasp.replay``) is the host's (docs/plugins.md).
"""

from __future__ import annotations

from fcgrasp import hookimpl
from fcgrasp.api import RunLogWriter

_KEY = "mcap_log.writer"


@hookimpl
def fcgrasp_run_started(run):
    if not run.out:
        return None
    writer = RunLogWriter(run.out, force=run.force)
    run.state[_KEY] = writer
    try:
        writer.log_run_info(run.config, run.name)
    except BaseException:
        run.state.pop(_KEY, None)
        writer.abort()
        raise
    return None


@hookimpl
def fcgrasp_stage_finished(run, stage, result, seconds):
    writer = run.state.get(_KEY)
    if writer is not None:
        writer.log_stage(stage, result, seconds)


@hookimpl
def fcgrasp_log(run, level, message):
    writer = run.state.get(_KEY)
    if writer is not None:
        writer.log_message(level, message)


@hookimpl(trylast=True)
def fcgrasp_run_finished(run, result):
    writer = run.state.pop(_KEY, None)
    if writer is None:
        return None
    try:
        writer.log_top(result.top)
        return str(writer.finish("finished", failures=run.failures))
    except BaseException:
        writer.abort()
        raise


@hookimpl
def fcgrasp_run_failed(run, error, stage):
    writer = run.state.pop(_KEY, None)
    if writer is None:
        return None
    try:
        return str(writer.finish("failed", error, stage=stage, failures=run.failures))
    except BaseException:  # the log cannot be completed: leave nothing behind
        writer.abort()
        raise
