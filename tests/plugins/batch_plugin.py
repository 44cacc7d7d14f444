"""A shape source for batch tests (named under ``plugins:``): a ``.job`` file is a script
that misbehaves on purpose; any other file goes to the built-in source for its extension.

    sleep S      sleep S seconds in Python, then give up (the job's own time limit fires)
    stuck S      ignore SIGALRM and sleep S seconds (only the executor's kill stops it)
    crash        kill the worker process (SIGKILL), as a segfault in compiled code would
    slow S       sleep S seconds, then give an ellipse: an object that is ok, only slow
    mark DIR S   write DIR/<Ray node id or "local">-<pid> (the object has started there),
                 then as ``slow S``
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

import fcgrasp
from fcgrasp.api import lookup
from fcgrasp.batch import file_types


def scripted(file: str, **options):
    p = Path(file)
    if p.suffix != ".job":
        return lookup("shapes", file_types()[p.suffix.lower()], "object.type").impl(file, **options)
    word, *arg = p.read_text().split()
    if word == "sleep":
        time.sleep(float(arg[0]))
    elif word == "stuck":
        signal.signal(signal.SIGALRM, signal.SIG_IGN)
        time.sleep(float(arg[0]))
    elif word == "crash":
        os.kill(os.getpid(), signal.SIGKILL)
    elif word in ("slow", "mark"):
        if word == "mark":
            where = "local"
            ray = sys.modules.get("ray")
            if ray is not None and ray.is_initialized():
                where = ray.get_runtime_context().get_node_id()
            Path(arg[0], f"{where}-{os.getpid()}").write_text(file)
            arg = arg[1:]
        time.sleep(float(arg[0]))
        return lookup("shapes", "ellipse", "object.type").impl(a=1.0, b=0.6)
    raise fcgrasp.InputError(f"{file}: the script ran to its end")


@fcgrasp.hookimpl
def register_shapes(register):
    register("test-script", scripted, "misbehaving objects for the batch tests")


def limit_after(job, tasks, *, workers=None, timeout=None, after=1, limit=2000):
    """The ``local`` executor, and this (driver) process's file-size limit lowered to
    ``limit`` bytes once ``after`` outcomes are out: the workers, already started, keep
    theirs, so the batch's own writes (journal, summary) are the ones that fail."""
    import resource

    from fcgrasp_builtin.executors.local import local_executor

    for count, item in enumerate(local_executor(job, tasks, workers=workers, timeout=timeout)):
        if count == after:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))
        yield item


@fcgrasp.hookimpl
def register_executors(register):
    register("limit-after", limit_after, "local, then a file-size limit on the batch's writes")
