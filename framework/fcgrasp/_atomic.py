"""Files that appear whole or not at all: written to a temporary file beside the target,
then renamed onto it (``os.replace`` is atomic within a folder). The run log writer,
``fcgrasp replay --save`` and the batch summary and plot all use it."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = ["temp_beside", "publish", "discard", "replacing"]


def temp_beside(path: str | Path) -> tuple[BinaryIO, Path]:
    """An open binary file ``.NAME.XXXX.part`` in ``path``'s folder (created if missing)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    return os.fdopen(fd, "wb"), Path(tmp)


def publish(tmp: str | Path, path: str | Path, *, sync: BinaryIO | None = None) -> Path:
    """Rename the complete ``tmp`` onto ``path`` with the umask's permissions (mkstemp's
    0600 is not what a shared result should be); ``sync``: an open file to flush, fsync and
    close first."""
    if sync is not None:
        sync.flush()
        os.fsync(sync.fileno())
        sync.close()
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)
    return Path(path)


def discard(tmp: str | Path, file: BinaryIO | None = None) -> None:
    """Close ``file`` (if given) and delete ``tmp``: nothing is left behind."""
    try:
        if file is not None:
            file.close()
    finally:
        Path(tmp).unlink(missing_ok=True)


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that takes a file name; renamed onto
    ``path`` when the block completes, deleted when it raises."""
    file, tmp = temp_beside(path)
    file.close()
    try:
        yield tmp
    except BaseException:
        discard(tmp)
        raise
    publish(tmp, path)
