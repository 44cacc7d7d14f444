"""The run in progress, and :func:`log`: messages from any stage to the run's subscribers.

:func:`fcgrasp.run_pipeline` marks its run as current while the stages execute. A stage
implementation that has something to tell the user (an input it adjusted, a fallback it
took) calls :func:`log`; the message goes to every ``fcgrasp_log`` implementation (the
MCAP logger records it; ``fcgrasp replay`` shows it on ``/log``). Outside a run it is
dropped.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TYPE_CHECKING

from .errors import PluginError

if TYPE_CHECKING:
    from .pipeline import Run

__all__ = ["LEVELS", "current_run", "log", "running"]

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


def log(level: str, message: str) -> bool:
    """Send ``message`` to the current run's ``fcgrasp_log`` hook; False if no run is going on."""
    if level not in LEVELS:
        raise PluginError(f"fcgrasp.events.log: level {level!r} is not one of {', '.join(LEVELS)}")
    run = current_run()
    if run is None:
        return False
    from .plugins import get_plugin_manager

    get_plugin_manager().hook.fcgrasp_log(run=run, level=level, message=" ".join(message.split()))
    return True
