"""Files that appear whole or not at all: written to a temporary file beside the target,
then renamed onto it (``os.replace`` is atomic within a folder). The run log writer,
``fcgrasp replay --save`` and the batch summary and plot all use it.

A temporary file ``.NAME.XXXXXXXX.part`` is locked (``flock``) by the process writing it
from its creation until it is renamed or deleted. The kernel drops the lock when that
process ends, however it ends (SIGKILL, a crash, the out-of-memory killer), so an unlocked
temporary file is one that nobody will ever finish: :func:`sweep_stale` deletes those, and
every process sweeps a folder once, the first time it creates a temporary file there. So
the next run that writes to a folder removes what a killed run left in it, and never a file
that another live process is still writing. (Without ``fcntl``, not on Linux or macOS, or
on a file system without ``flock``, nothing is locked and nothing is swept.)
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

try:
    import fcntl
except ImportError:  # pragma: no cover - not a POSIX system
    fcntl = None  # type: ignore[assignment]

__all__ = ["temp_beside", "publish", "discard", "replacing", "sweep_stale"]

# ``.NAME.XXXXXXXX.part``: tempfile.mkstemp's eight random characters
_TEMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.part$")
_locks: dict[str, int] = {}  # temporary file -> the descriptor holding its lock
_swept: set[str] = set()  # folders this process has swept


def _unlock(tmp: str | Path) -> None:
    fd = _locks.pop(os.fspath(tmp), None)
    if fd is not None:
        os.close(fd)


def sweep_stale(folder: str | Path) -> list[Path]:
    """Delete the temporary files in ``folder`` that no live process holds (see the module
    docstring); return them. Other files, and temporary files being written, are left."""
    removed: list[Path] = []
    if fcntl is None:
        return removed
    try:
        entries = list(os.scandir(folder))
    except OSError:  # no folder (yet), or not readable: nothing of ours to remove
        return removed
    for entry in entries:
        if not _TEMP_NAME.match(entry.name) or entry.path in _locks:
            continue
        try:
            fd = os.open(entry.path, os.O_RDONLY | os.O_NOFOLLOW)
        except OSError:  # gone meanwhile, a symlink, or not ours to open
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            # still the file we locked (not renamed, nor replaced by a new one)
            if os.lstat(entry.path).st_ino == os.fstat(fd).st_ino:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:  # locked: a live writer (or it vanished meanwhile)
            pass
        finally:
            os.close(fd)
    return removed


def temp_beside(path: str | Path) -> tuple[BinaryIO, Path]:
    """An open binary file ``.NAME.XXXXXXXX.part`` in ``path``'s folder (created if
    missing), locked by this process until :func:`publish` or :func:`discard`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    folder = os.path.abspath(path.parent)
    if folder not in _swept:
        _swept.add(folder)
        sweep_stale(folder)
    while True:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
        if fcntl is None:
            return os.fdopen(fd, "wb"), Path(tmp)
        lock = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW)
        try:
            fcntl.flock(lock, fcntl.LOCK_EX)
        except OSError:  # a file system without locks: unlocked, and never swept there
            os.close(lock)
            return os.fdopen(fd, "wb"), Path(tmp)
        try:  # a sweeper may have deleted the file between its creation and the lock
            mine = os.lstat(tmp).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            mine = False
        if mine:
            _locks[tmp] = lock
            return os.fdopen(fd, "wb"), Path(tmp)
        os.close(lock)
        os.close(fd)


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
    _unlock(tmp)
    return Path(path)


def discard(tmp: str | Path, file: BinaryIO | None = None) -> None:
    """Close ``file`` (if given) and delete ``tmp``: nothing is left behind. A failing close
    (the buffered rest cannot be written: the very error that got the file discarded) is
    not raised: the file is deleted anyway, and the caller's own error stays the one seen."""
    try:
        if file is not None:
            with contextlib.suppress(OSError):
                file.close()
    finally:
        try:
            Path(tmp).unlink(missing_ok=True)
        finally:
            _unlock(tmp)


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that takes a file name; renamed onto
    ``path`` when the block completes, deleted when it raises."""
    file, tmp = temp_beside(path)
    file.close()
    try:
        yield tmp
        publish(tmp, path)
    except BaseException:
        discard(tmp)
        raise
