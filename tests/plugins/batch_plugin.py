"""A shape source for batch tests (named under ``plugins:``): a ``.job`` file is a script
that misbehaves on purpose; any other file goes to the built-in source for its extension.

    sleep S      sleep S seconds in Python, then give up (the job's own time limit fires)
    stuck S      ignore SIGALRM and sleep S seconds (only the executor's kill stops it)
    crash        kill the worker process (SIGKILL), as a segfault in compiled code would
"""

from __future__ import annotations

import os
import signal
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
    raise fcgrasp.InputError(f"{file}: the script ran to its end")


@fcgrasp.hookimpl
def register_shapes(register):
    register("test-script", scripted, "misbehaving objects for the batch tests")
