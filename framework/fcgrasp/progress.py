"""Progress display for long stages: tqdm on stderr, only when stderr is a terminal."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress", "set_quiet", "is_quiet"]

_quiet = False


def set_quiet(quiet: bool) -> None:
    """Silence every progress bar (the CLI's ``--quiet``)."""
    global _quiet
    _quiet = bool(quiet)


def is_quiet() -> bool:
    """Whether ``--quiet`` was given (a compile then prints one line: fcgrasp.jit)."""
    return _quiet


def progress(total: int, desc: str, unit: str = "it") -> Any:
    """A progress bar over ``total`` units; a no-op bar when quiet or stderr is no terminal."""
    from tqdm import tqdm  # imported here: ``import fcgrasp`` and ``--help`` never need it

    disable = _quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=desc, unit=unit, disable=disable, leave=False, file=sys.stderr)
