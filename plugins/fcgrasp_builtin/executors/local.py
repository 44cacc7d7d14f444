"""The ``local`` batch executor: a pool of worker processes on this machine.

Each worker is a long-lived process: it runs ``job.setup()`` once (when the job has one),
then one job at a time, and sends each outcome back through a pipe. The pool watches every
worker: one that dies (a crash in compiled code, the kernel's out-of-memory killer) fails
only its own object and is replaced, and one still busy ``timeout`` seconds after its job
was handed over is killed and replaced. A killed process is never reused, so an object
stopped half-way cannot leave a library half-initialised for the next one. Workers ignore
SIGINT and SIGTERM: Ctrl-C or a ``kill`` reaches the batch, which stops them all. On Linux a
worker also dies with the pool's server process, which ends when the batch's process ends,
however it ends (SIGKILL included): no orphan goes on writing to the output folder while
the same batch is started again.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from fcgrasp import PluginError, hookimpl

__all__ = ["local_executor", "usable_cores"]

_READY = "ready"
_SETUP_FAILED = "setup failed"


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _die_with_parent() -> None:
    """Linux: SIGKILL this process when its parent (the forkserver) ends. The forkserver
    ends as soon as the batch's process is gone, so a worker busy with an object when the
    batch is killed does not outlive it. (A worker whose parent is already gone when this
    runs finds the batch's end of its pipe closed and returns.)"""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # no prctl: the pipe still ends an idle worker
        pass


def _serve(conn: Connection, job: Callable[[Any], Any]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    _die_with_parent()
    setup = getattr(job, "setup", None)
    try:
        try:
            if setup is not None:
                setup()
        except Exception as exc:
            conn.send((_SETUP_FAILED, f"{type(exc).__name__}: {exc}"))
            return
        conn.send(_READY)
    except OSError:  # the batch is gone (interrupted during the setup): nothing to tell
        return
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        try:
            outcome = job(task)
        except Exception as exc:  # the job should not raise; report it as this task's
            outcome = RuntimeError(f"{type(exc).__name__}: {exc}")
        try:
            conn.send(outcome)
        except OSError:  # the batch is gone (interrupted): nothing to tell
            return


@dataclass
class _Worker:
    process: Any
    conn: Connection
    ready: bool = False
    task: Any = None
    started: float = 0.0


def _context() -> Any:
    # forkserver: workers start from a clean server process (no threads or open files of
    # the caller) that has the job's modules imported once, and ignores SIGINT and SIGTERM
    # before that (``_ignore_signals``), so its workers ignore them from their start
    if sys.platform.startswith("linux"):
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(
            [f"{__package__}._ignore_signals", "fcgrasp.batch", f"{__package__}._preload_kernels"]
        )
        _start_server()
        return ctx
    return mp.get_context("spawn")


def _start_server() -> None:
    """Start the forkserver (and multiprocessing's resource tracker) with SIGINT and SIGTERM
    blocked: each is a new interpreter, and a Ctrl-C reaching one while it still imports
    ``site`` (before ``_ignore_signals``) killed it with a "Fatal Python error" traceback
    under the batch's one line. They inherit the blocked signals (they ignore them anyway);
    a signal that came meanwhile reaches this process as soon as they are started."""
    from multiprocessing import forkserver

    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        forkserver.ensure_running()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)


def local_executor(
    job: Callable[[Any], Any],
    tasks: Iterable[Any],
    *,
    workers: int | None = None,
    timeout: float | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Run ``job`` over ``tasks`` in ``workers`` processes (default: the usable cores)."""
    size = workers or usable_cores()
    ctx = _context()
    source = iter(tasks)
    pool: list[_Worker] = []
    exhausted = False
    lost_at_start = 0
    retry: list[Any] = []

    def spawn() -> _Worker:
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_serve, args=(child, job), daemon=True)
        proc.start()
        child.close()
        return _Worker(proc, parent)

    def retire(w: _Worker) -> None:
        if w.process.is_alive():
            w.process.kill()
        w.process.join()
        w.conn.close()
        pool.remove(w)

    try:
        while True:
            while (retry or not exhausted) and len(pool) < size:
                pool.append(spawn())
            for w in list(pool):
                if w.ready and w.task is None and (retry or not exhausted):
                    task = retry.pop() if retry else next(source, None)
                    if task is None:
                        exhausted = True
                        continue
                    try:
                        w.conn.send(task)
                    except OSError:  # an idle worker that died: the task waits for another
                        retry.append(task)
                        retire(w)
                        continue
                    w.task, w.started = task, time.monotonic()
            active = [w for w in pool if not w.ready or w.task is not None]
            if not active:
                return  # every task handed out and answered
            wait_for = None
            if timeout:
                busy = [w.started for w in active if w.task is not None]
                if busy:
                    wait_for = max(0.0, min(busy) + timeout - time.monotonic())
            ready = wait([w.conn for w in active] + [w.process.sentinel for w in active], wait_for)
            now = time.monotonic()
            for w in active:
                message: Any = None
                got = False
                if w.conn in ready:
                    try:
                        message, got = w.conn.recv(), True
                    except (EOFError, OSError):  # it died: its sentinel tells the same
                        pass
                if got and not w.ready:
                    if message != _READY:
                        raise PluginError(f"executor 'local': worker {message[0]}: {message[1]}")
                    w.ready, lost_at_start = True, 0
                    continue
                if got:
                    task, w.task = w.task, None
                    yield task, message
                    continue
                if w.conn in ready or w.process.sentinel in ready:
                    w.process.join()
                    code = w.process.exitcode
                    why = f"killed by signal {-code}" if code and code < 0 else f"exit {code}"
                    task = w.task
                    retire(w)
                    if task is None:  # died while starting: a few times is bad luck
                        lost_at_start += 1
                        if lost_at_start > 3 * size:
                            raise PluginError(f"executor 'local': workers die at start ({why})")
                        continue
                    yield task, RuntimeError(f"the worker process died ({why})")
                elif w.task is not None and timeout and now - w.started >= timeout:
                    task = w.task
                    retire(w)
                    yield task, TimeoutError(f"timed out after {timeout:g} s (batch.timeout)")
    finally:
        for w in pool:
            if w.task is None and w.ready:
                try:
                    w.conn.send(None)  # done: exit
                except OSError:
                    pass
            else:  # still running or starting: interrupted or abandoned
                w.process.kill()
        for w in pool:
            w.process.join(timeout=5)
            if w.process.is_alive():
                w.process.kill()
                w.process.join()
            w.conn.close()


@hookimpl
def register_executors(register):
    register("local", local_executor, "process pool on this machine (default: usable cores)")
