"""Progress display for long stages: tqdm on stderr, only when stderr is a terminal."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress", "set_quiet", "is_quiet"]

_quiet = False


def set_quiet(quiet: bool) -> None:
    """Silence every progress bar (the CLI's ``--quiet``).

    >>> was = is_quiet()
    >>> set_quiet(True); is_quiet()
    True
    >>> set_quiet(False); is_quiet()
    False
    >>> set_quiet(was)
    """
    global _quiet
    _quiet = bool(quiet)


def is_quiet() -> bool:
    """Whether ``--quiet`` was given (a compile then prints one line: fcgrasp.jit).

    >>> was = is_quiet()
    >>> set_quiet(True)
    >>> with progress(10, "triples") as bar:  # quiet: a no-op bar, nothing printed
    ...     is_quiet()
    True
    >>> set_quiet(was)
    """
    return _quiet


def progress(total: int, desc: str, unit: str = "it") -> Any:
    """A progress bar over ``total`` units; a no-op bar when quiet or stderr is no terminal.

    >>> with progress(3, "triples") as bar:
    ...     for _ in range(3):
    ...         _ = bar.update(1)
    """
    from tqdm import tqdm  # imported here: ``import fcgrasp`` and ``--help`` never need it

    disable = _quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=desc, unit=unit, disable=disable, leave=False, file=sys.stderr)
