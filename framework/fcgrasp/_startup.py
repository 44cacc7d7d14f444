"""Ctrl-C while the ``fcgrasp`` command is still importing its modules: one line, exit 130.

Importing numpy, scipy, mcap and the plugins takes a noticeable time on a busy machine, and
an interrupt there would otherwise print Python's traceback of the import machinery. Only
the console script is affected (a program that imports fcgrasp keeps its own SIGINT
handling), nothing has been written yet, and :func:`fcgrasp._cli.main` restores Python's
default handler before any command runs.
"""

from __future__ import annotations

import _signal  # builtin (the ``signal`` module would import ``enum`` first: a longer window)
import os  # already imported by ``site``
import sys

__all__ = ["quiet_interrupt_while_importing", "restore_interrupt"]


def _quiet_exit(signum: int, frame: object) -> None:
    sys.stderr.write("fcgrasp: interrupted\n")
    sys.stderr.flush()
    os._exit(130)


def quiet_interrupt_while_importing() -> None:
    """Exit quietly on SIGINT, if this process is the ``fcgrasp`` command still importing."""
    argv0 = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if argv0 in ("fcgrasp", "fcgrasp.exe") and (
        _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler
    ):
        _signal.signal(_signal.SIGINT, _quiet_exit)


def restore_interrupt() -> None:
    """Back to Python's KeyboardInterrupt (the commands handle it: logs are completed)."""
    if _signal.getsignal(_signal.SIGINT) is _quiet_exit:
        _signal.signal(_signal.SIGINT, _signal.default_int_handler)


quiet_interrupt_while_importing()
