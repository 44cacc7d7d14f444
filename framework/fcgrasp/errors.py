"""Exceptions that the CLI turns into one clear line and a non-zero exit."""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any


class FcgraspError(Exception):
    """Base class of every error fcgrasp reports to a user (no traceback at the CLI)."""


class ConfigError(FcgraspError, ValueError):
    """A configuration file or mapping is wrong: names the file, the field and the problem."""


class RunFailed(FcgraspError):
    """A pipeline run failed: raised by :func:`fcgrasp.run_pipeline` from the error.

    ``cause``: what the failing stage (or plugin hook) raised; ``stage``: where ("start",
    a stage name, or "finish"); ``log_path``: the run log the logging plugins completed (a
    valid MCAP with status failed) or None; ``files``: every file the plugins wrote;
    ``failures``: the plugin hooks that raised, one line each naming the plugin.
    """

    def __init__(
        self,
        cause: BaseException,
        stage: str,
        log_path: str | None = None,
        files: tuple[str, ...] = (),
        failures: tuple[str, ...] = (),
    ) -> None:
        super().__init__(str(cause).replace("\n", " ") or type(cause).__name__)
        self.cause = cause
        self.stage = stage
        self.log_path = log_path
        self.files = files
        self.failures = failures


@functools.cache
def _run_failed_as(cls: type) -> type:
    try:
        return type(f"RunFailed[{cls.__name__}]", (RunFailed, cls), {"__module__": __name__})
    except TypeError:  # a base class whose layout does not combine (e.g. OSError)
        return RunFailed


def _run_failed(cause: BaseException, stage: str, *args: Any) -> RunFailed:
    """The :class:`RunFailed` for ``cause``, also an instance of the cause's class, so that
    ``except ConfigError`` (or the cause's own type) still catches a failed run."""
    cls = _run_failed_as(type(cause)) if isinstance(cause, Exception) else RunFailed
    return cls(cause, stage, *args)


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: a KeyboardInterrupt carrying the stage, the log path and the
    log's status (``failed``; ``finished`` when the Ctrl-C came while the finished run's
    log was being completed, which is let finish first)."""

    def __init__(
        self,
        stage: str,
        log_path: str | None = None,
        files: tuple[str, ...] = (),
        status: str = "failed",
    ):
        super().__init__(stage)
        self.stage = stage
        self.log_path = log_path
        self.files = files
        self.status = status


class RoundedInputWarning(UserWarning):
    """An input that fcgrasp's documentation calls exact had to be rounded to float64
    (integer contacts with friction "p/q" whose wrenches pass 2**53): the exact
    enumerators then decide the rounded fans, not the true geometry."""


class PluginError(FcgraspError):
    """A plugin could not be loaded, or two plugins registered the same name."""


class InputError(FcgraspError, ValueError):
    """An object, contact set or wrench array is invalid (names the index or source)."""


def read_input_file(
    path: str | os.PathLike[str], what: str, *, binary: bool = False, error: type = InputError
) -> Any:
    """The contents of a user-named file (str, or bytes if ``binary``), or one clear error.

    ``what`` names the file's role in messages ("config file", "polygon file", ...): a
    missing file reads "PATH: config file not found", anything else unreadable
    "PATH: cannot read config file: REASON".

    >>> import tempfile, os
    >>> from pathlib import Path
    >>> d = tempfile.TemporaryDirectory()
    >>> _ = Path(d.name, "a.csv").write_text("0,0\\n")
    >>> read_input_file(os.path.join(d.name, "a.csv"), "polygon file")
    '0,0\\n'
    >>> try:
    ...     read_input_file(os.path.join(d.name, "b.csv"), "polygon file")
    ... except InputError as exc:
    ...     print(str(exc).replace(d.name, "DIR"))
    DIR/b.csv: polygon file not found
    >>> d.cleanup()
    """
    p = Path(path)
    try:
        return p.read_bytes() if binary else p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{p}: {what} not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{p}: cannot read {what}: {exc}") from None
