"""The run in progress, run events, and :func:`log`: messages from any stage to the run's
subscribers.

:func:`fcgrasp.run_pipeline` marks its run as current while the stages execute. A stage
implementation that has something to tell the user (an input it adjusted, a fallback it
took) calls :func:`log`; the message goes to every ``fcgrasp_log`` implementation (the
MCAP logger records it; ``fcgrasp replay`` shows it on ``/log``). Outside a run it is
dropped.

Every run event (the four run hooks and ``fcgrasp_log``) is delivered by
:func:`call_each`: one implementation at a time, so that one that raises is recorded in
``run.failures`` (naming its plugin) and never keeps the others, the run's logger among
them, from hearing the event.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TYPE_CHECKING, Any

from .errors import PluginError

if TYPE_CHECKING:
    from .pipeline import Run

__all__ = ["LEVELS", "call_each", "current_run", "log", "running"]

LEVELS = ("info", "warning", "error")

_current: ContextVar[Run | None] = ContextVar("fcgrasp_current_run", default=None)


def current_run() -> Run | None:
    """The :class:`fcgrasp.Run` whose stages are executing, or None."""
    return _current.get()


@contextmanager
def running(run: Run) -> Iterator[Run]:
    """Make ``run`` the current run for the duration of the ``with`` block."""
    token = _current.set(run)
    try:
        yield run
    finally:
        _current.reset(token)


def _files(value: Any) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str | os.PathLike):
        return [str(value)]
    return [str(v) for v in value]


def call_each(
    run: Run, name: str, /, errors: list[Exception] | None = None, **kwargs: Any
) -> list[str]:
    """Call every implementation of run-event hook ``name`` in pluggy's order, one at a time:
    one that raises is recorded in ``run.failures`` (naming its plugin and distribution;
    the exception in ``errors``), is not called again for this hook in this run, and the
    others are still called. Returns the files they wrote."""
    from .plugins import describe, distribution_of, get_plugin_manager

    failed = run.state.setdefault("events.failed", set())
    files: list[str] = []
    for impl in reversed(getattr(get_plugin_manager().hook, name).get_hookimpls()):
        if (name, id(impl)) in failed:
            continue
        try:
            files += _files(impl.function(*[kwargs[a] for a in impl.argnames]))
        except Exception as exc:
            failed.add((name, id(impl)))
            who = describe(impl.plugin_name, distribution_of(impl.plugin))
            run.failures.append(f"{who}: {name} raised {type(exc).__name__}: {exc}")
            if errors is not None:
                errors.append(exc)
    return files


def send(run: Run, level: str, message: str) -> None:
    """Deliver one ``fcgrasp_log`` message of ``run`` to every implementation (contained)."""
    if level not in LEVELS:
        raise PluginError(f"fcgrasp.events.log: level {level!r} is not one of {', '.join(LEVELS)}")
    call_each(run, "fcgrasp_log", run=run, level=level, message=" ".join(message.split()))


def log(level: str, message: str) -> bool:
    """Send ``message`` to the current run's ``fcgrasp_log`` hook; False if no run is going on.

    An implementation that raises does not fail the stage that logged: it is recorded in
    the run's failures (the log of a finished run says so, and the CLI exits 2).
    """
    if level not in LEVELS:
        raise PluginError(f"fcgrasp.events.log: level {level!r} is not one of {', '.join(LEVELS)}")
    run = current_run()
    if run is None:
        return False
    send(run, level, message)
    return True
