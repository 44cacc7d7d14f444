"""One object's job: the whole pipeline on one file, turned into one summary row.

``run_object`` runs in a worker (a local process or a Ray task). It never raises for a bad
object: whatever goes wrong (a broken, empty or hostile file, a file over the size limit)
becomes a ``failed`` row with a one-line error, so one object
cannot take the batch down. A run over its time limit, or one that kills its process, is
stopped from outside by the executor (the process is discarded, never reused half-way).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FcgraspError, InputError
from ..jit import preload
from ..pipeline import run_pipeline
from ..plugins import REGISTRIES, get_plugin_manager, load_plugin_modules, registry
from ..progress import set_quiet

__all__ = ["run_object", "failed_row", "setup"]


def failed_row(task: Mapping[str, Any], error: str, seconds: float = 0.0) -> dict[str, Any]:
    """The summary row of an object that did not complete."""
    return {
        "object": task["object"],
        "status": "failed",
        "error": error.replace("\n", " ") or "failed",
        "n": None,
        "K": None,
        "two_finger_pairs": None,
        "seconds": float(seconds),
        "best_score": None,
        "top": None,
        "log": task["log"] if os.path.exists(task["log"]) else None,
        "top_3d": None,
        "top_cut": None,
    }


def setup() -> None:
    """Prepare a worker process once, before its first object: plugins loaded, registries
    built, the readers' libraries imported, the compiled kernels' start-up paid
    (:func:`fcgrasp.jit.preload`: a no-op where the ``local`` executor's forkserver did it;
    a Ray worker has no such server). Executors call it (as ``run_object.setup``) outside
    the time limit, so an object's time is its own."""
    import threading

    import trimesh
    import trimesh.path  # noqa: F401  (SVG/DXF and mesh sections)
    from tqdm import tqdm

    set_quiet(True)  # the batch shows one bar over objects, not one per run
    # tqdm's default lock is a multiprocessing RLock (a named semaphore); a worker killed on
    # a timeout or Ctrl-C cannot unlink it, and the resource tracker then warns at exit
    tqdm.set_lock(threading.RLock())
    get_plugin_manager()
    for kind in REGISTRIES:
        registry(kind)
    preload()


def run_object(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run the pipeline config ``task["config"]`` and return the object's summary row.

    ``task``: ``object`` (the file), ``config`` (its resolved pipeline config), ``log``
    (the MCAP path), ``max_file_mb`` (None: no limit), ``plugin_folder`` (the config
    file's folder, searched first for its ``plugins:`` modules, or None).

    >>> import os, tempfile
    >>> from pathlib import Path
    >>> from fcgrasp.config import resolve_config
    >>> d = tempfile.TemporaryDirectory()
    >>> csv = Path(d.name, "square.csv")
    >>> _ = csv.write_text("0,0\\n4,0\\n4,4\\n0,4\\n")
    >>> from fcgrasp.batch import object_config
    >>> template = resolve_config({"contacts": {"sampler": "lattice", "count": 12}})
    >>> log = os.path.join(d.name, "square.mcap")
    >>> task = {"object": str(csv), "config": object_config(template, str(csv), log), "log": log}
    >>> row = run_object(task)
    >>> row["status"], row["n"], row["K"], row["top"][:2]
    ('ok', 12, 64, [[0, 2, 7], [1, 6, 8]])
    >>> d.cleanup()
    """
    set_quiet(True)
    t0 = time.perf_counter()
    path = task["object"]
    try:
        limit = task.get("max_file_mb")
        size = os.stat(path).st_size
        if limit is not None and size > limit * 1e6:
            raise InputError(
                f"{path}: the file is {size / 1e6:.1f} MB, over batch.max_file_mb = {limit:g}"
            )
        if size == 0:
            raise InputError(f"{path}: the file is empty")
        plugins = task["config"]["plugins"]
        load_plugin_modules(plugins, folder=task.get("plugin_folder"))  # as load_config does
        Path(task["log"]).unlink(missing_ok=True)  # a rerun replaces the object's log
        # messages name the object (a shape error that already starts with it stays as is)
        result = run_pipeline(task["config"], out=task["log"], source=path)
    except Exception as exc:  # any failure of this object is its row's error
        msg = str(exc).replace("\n", " ").strip()
        if not isinstance(exc, FcgraspError) or not msg:
            msg = f"{type(exc).__name__}: {msg}".rstrip(": ")  # not one of our clear lines
        return failed_row(task, msg, time.perf_counter() - t0)
    seconds = time.perf_counter() - t0
    if not result.log_path:  # the log could not be written (a full disk, a size limit)
        # the logger's own line names the file and the OS error; later ones follow from it
        why = result.failures[0] if result.failures else f"{task['log']}: no log written"
        return failed_row(task, why, seconds)
    g = result.grasps
    scores = g.scores if g.scores is not None else None
    top = g.triples[np.asarray(result.top, dtype=np.int64)]
    return {
        "object": path,
        "status": "ok",
        "error": None,
        "n": int(len(result.contacts)),
        "K": int(len(g)),
        "two_finger_pairs": None if g.pairs is None else int(len(g.pairs)),
        "seconds": float(seconds),
        "best_score": float(scores.max()) if scores is not None and len(scores) else None,
        "top": top.astype(np.int64).tolist(),
        "log": str(result.log_path) if result.log_path else None,
        "top_3d": None
        if result.frame is None
        else [[c["point"] + c["normal"] for c in g] for g in result.top_3d()],
        "top_cut": result.top_cuts(),
    }


run_object.setup = setup  # type: ignore[attr-defined]
