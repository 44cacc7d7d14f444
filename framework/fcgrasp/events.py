"""The run in progress: its :class:`Run` context, and :func:`log`, messages from any stage to
the run's subscribers.

:func:`fcgrasp.run_pipeline` marks its run as current while the stages execute. A stage
implementation that has something to tell the user (an input it adjusted, a fallback it
took) calls :func:`log`; the message goes to every ``fcgrasp_log`` implementation (the
MCAP logger records it; ``fcgrasp replay`` shows it on ``/log``). Outside a run it is
dropped.

This module is a contract at the bottom of the host: it knows no plugin manager. The
pipeline gives each :class:`Run` its ``deliver`` function, which hands a message to the
run's ``fcgrasp_log`` implementations one at a time, so that one that raises is recorded
in ``run.failures`` (naming its plugin) and never keeps the others from hearing it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any

from .errors import PluginError

__all__ = ["LEVELS", "Run", "current_run", "log", "running"]

LEVELS = ("info", "warning", "error")


@dataclass
class Run:
    """The context of one pipeline run, passed to every run-event hook."""

    config: Mapping[str, Any]
    name: str
    out: str | None = None
    force: bool = False
    state: dict[str, Any] = field(default_factory=dict)
    #: run-event hook implementations that raised, one line each naming the plugin
    failures: list[str] = field(default_factory=list)
    #: ``deliver(level, message)``: hands a message to the run's ``fcgrasp_log`` hooks
    #: (the pipeline sets it; None: messages are dropped)
    deliver: Callable[[str, str], None] | None = field(default=None, repr=False, compare=False)

    def log(self, level: str, message: str) -> None:
        """Send a message to the run's ``fcgrasp_log`` implementations (one that raises is
        recorded in ``failures``, the others still get it)."""
        if level not in LEVELS:
            raise PluginError(
                f"fcgrasp.events.log: level {level!r} is not one of {', '.join(LEVELS)}"
            )
        if self.deliver is not None:
            self.deliver(level, " ".join(message.split()))


_current: ContextVar[Run | None] = ContextVar("fcgrasp_current_run", default=None)


def current_run() -> Run | None:
    """The :class:`fcgrasp.Run` whose stages are executing, or None.

    >>> print(current_run())
    None
    >>> with running(Run(config={}, name="demo")) as run:
    ...     current_run() is run, current_run().name
    (True, 'demo')
    """
    return _current.get()


@contextmanager
def running(run: Run) -> Iterator[Run]:
    """Make ``run`` the current run for the duration of the ``with`` block.

    >>> got = []
    >>> run = Run(config={}, name="demo", deliver=lambda level, msg: got.append((level, msg)))
    >>> with running(run):
    ...     log("info", "hello  from   a plugin")
    True
    >>> got, current_run() is None
    ([('info', 'hello from a plugin')], True)
    """
    token = _current.set(run)
    try:
        yield run
    finally:
        _current.reset(token)


def log(level: str, message: str) -> bool:
    """Send ``message`` to the current run's ``fcgrasp_log`` hook; False if no run is going on.

    An implementation that raises does not fail the stage that logged: it is recorded in
    the run's failures (the log of a finished run says so, and the CLI exits 2).

    >>> log("info", "nobody listens")
    False
    >>> run = Run(config={}, name="demo", deliver=lambda level, msg: print(level, msg))
    >>> with running(run):
    ...     log("warning", "mesh has 2 holes")
    warning mesh has 2 holes
    True
    """
    if level not in LEVELS:
        raise PluginError(f"fcgrasp.events.log: level {level!r} is not one of {', '.join(LEVELS)}")
    run = current_run()
    if run is None:
        return False
    run.log(level, message)
    return True
