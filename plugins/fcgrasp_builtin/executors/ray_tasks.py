"""The ``ray`` batch executor: one Ray task per object, on a local instance or a cluster.

Needs the ``ray`` extra (``pip install 'fcgrasp[ray]'``). The cluster is ``address`` (the
``--address`` option or ``batch.address``), else the ``FCGRASP_RAY_ADDRESS`` environment
variable, else a local Ray instance is started with ``workers`` CPUs (default: all) and
shut down at the end. When Ray is already initialised in this process, that instance is
used as it is and left running.

Every node must have fcgrasp (and the config's plugins) installed and see the object files
and the output folder at the same paths (a shared file system), since each task reads its
file and writes its MCAP there.

Results are gathered as they complete (``ray.wait``). At most ``max_in_flight`` tasks are
submitted at a time (default: twice the cluster's CPUs), and a new one only when one
finishes, so a data set of thousands of objects never sits in Ray's object store at once.
A task whose worker dies fails its object only (no retries: a file that crashes a worker
would crash it again). With a ``timeout``, a task still running that long after it was
submitted is cancelled (its worker process is killed, never reused half-way); so that the
clock starts when the task does, at most one task per CPU is then in flight (on a cluster
shared with other work a task may still wait for a CPU on that clock). Each worker process
runs ``job.setup()`` before its first job.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from fcgrasp import PluginError, hookimpl

__all__ = ["ray_executor", "ADDRESS_ENV"]

ADDRESS_ENV = "FCGRASP_RAY_ADDRESS"
LOCAL_ONLY_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"  # Ray's switch for multi-node clusters


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise PluginError(
            "executor 'ray' needs Ray, which is not installed: pip install 'fcgrasp[ray]'"
        ) from None
    return ray


_prepared: set[int] = set()  # ids of the jobs whose setup ran in this (worker) process


def _call(job: Callable[[Any], Any], task: Any) -> Any:
    """The Ray task: ``job(task)``, after ``job.setup()`` once per worker process."""
    setup = getattr(job, "setup", None)
    if setup is not None and id(job) not in _prepared:
        setup()
        _prepared.add(id(job))
    return job(task)


def ray_executor(
    job: Callable[[Any], Any],
    tasks: Iterable[Any],
    *,
    workers: int | None = None,
    timeout: float | None = None,
    address: str | None = None,
    max_in_flight: int | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Run ``job`` over ``tasks`` as Ray tasks (see the module docstring)."""
    address = address or os.environ.get(ADDRESS_ENV) or None
    if address is None and "ray" not in sys.modules:
        # Ray on Linux turns a node address of 127.0.0.1 into this machine's network address
        # and its servers then listen on every interface; without multi-node clusters (read
        # when ray is imported) it keeps 127.0.0.1, as a local instance of its own needs
        os.environ.setdefault(LOCAL_ONLY_ENV, "0")
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        # ray.init replaces this process's SIGTERM handler with its own (sys.exit(15)): the
        # batch's (``fcgrasp batch`` handles SIGTERM as Ctrl-C) is put back after it
        sigterm = signal.getsignal(signal.SIGTERM)
        if address:
            ray.init(address=address, log_to_driver=False, logging_level="WARNING")
        else:
            # a new local instance of its own ("local": never a cluster some other process
            # started on this machine), reachable from this machine only
            ray.init(
                address="local",
                _node_ip_address="127.0.0.1",
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                logging_level="WARNING",
            )
        started = True
        if threading.current_thread() is threading.main_thread() and sigterm is not None:
            signal.signal(signal.SIGTERM, sigterm)
    remote = ray.remote(num_cpus=1, max_retries=0)(_call)
    cpus = int(ray.cluster_resources().get("CPU", 1)) or 1
    slots = min(workers, cpus) if workers else cpus
    cap = max_in_flight or (slots if timeout else 2 * slots)
    pending: dict[Any, tuple[Any, float]] = {}  # ref -> (task, submitted at)
    source = iter(tasks)
    job_ref = ray.put(job)
    try:
        exhausted = False
        while True:
            while not exhausted and len(pending) < cap:
                task = next(source, None)
                if task is None:
                    exhausted = True
                else:
                    pending[remote.remote(job_ref, task)] = (task, time.monotonic())
            if not pending:
                return
            wait_for = None
            if timeout:
                first = min(t0 for _, t0 in pending.values())
                wait_for = max(0.0, first + timeout - time.monotonic())
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=wait_for)
            for ref in ready:
                task, _ = pending.pop(ref)
                try:
                    outcome = ray.get(ref)
                except Exception as exc:  # the task's worker died, or Ray lost the task
                    outcome = RuntimeError(f"ray task failed: {type(exc).__name__}: {exc}")
                yield task, outcome
            if timeout:
                now = time.monotonic()
                for ref, (task, t0) in list(pending.items()):
                    if now - t0 >= timeout:
                        del pending[ref]
                        ray.cancel(ref, force=True)
                        yield task, TimeoutError(f"timed out after {timeout:g} s (batch.timeout)")
    finally:
        if started:
            # ending the connection ends this job, and Ray kills its workers: the running
            # tasks stop with it. They are not cancelled first: a force-cancelled task's
            # reply arriving while ray.shutdown tears the driver down fails Ray's own check
            # ("Tried to complete task that was not pending") and ends the process with
            # exit 1 and no line (SIGTERM mid-batch: 14 of 50 such drivers; none of 30
            # without the cancels, whose tasks stopped all the same)
            ray.shutdown()
        else:  # the caller's instance stays: stop this batch's tasks in it
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # already finished or gone
                    pass


@hookimpl
def register_executors(register):
    register("ray", ray_executor, "one Ray task per object (local instance or --address)")
