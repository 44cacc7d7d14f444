"""fcgrasp: exact enumeration of all planar three-finger frictional force-closure grasps.

Public API (stable)::

    fans = fcgrasp.build_fans(points, normals, "1120/6351")
    grasps = fcgrasp.enumerate_grasps(fans)              # every force-closure triple
    ok = fcgrasp.test_grasps(fans, triples, "exact")     # single queries
    ranked = fcgrasp.rank_grasps(fans, grasps, "triangle-area")
    for chunk in fcgrasp.iter_grasps(fans, chunk=1 << 20): ...  # the same grasps, chunked
    alpha_star = fcgrasp.critical_friction(contacts, triples)  # least closing friction
    result = fcgrasp.run_pipeline(config, out="run.mcap")
    same = fcgrasp.read_run("run.mcap")                  # the logged run, as a RunResult
    log = fcgrasp.read_run_log("failed.mcap")            # any log, finished or not
    fcgrasp.replay("run.mcap", save="run.rrd")           # the run in rerun (docs/replay.md)
    fcgrasp.plot_run(result, "run.png")                  # a picture, matplotlib (or a RunLog)
    batch = fcgrasp.run_batch("cfg.yaml", ["meshes/*.stl"], "out")  # docs/batch.md

Plugins import these names and the modules docs/plugins.md lists (the plugin API, checked
by tests/test_plugin_api.py). Modules whose names start with an underscore (``_cli``,
``_replay``, ``_budget``, ``_atomic``, ``batch._job``, ...) are
internal and may change; their public entry points are the names below (``Commands`` is what
a ``register_commands`` hook receives) and the ``fcgrasp`` command (``python -m fcgrasp``).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from . import _startup  # noqa: F401  (first: Ctrl-C while the `fcgrasp` command imports)
from ._version import __version__ as __version__
from .errors import (
    ConfigError,
    FcgraspError,
    InputError,
    PluginError,
    RunFailed,
    RunInterrupted,
)
from .events import Run
from .hookspecs import Commands, hookimpl
from .shape import Shape
from .types import Contacts, Fans, Friction, Grasps, RunResult

if TYPE_CHECKING:
    from ._replay import replay
    from .api import build_fans, enumerate_grasps, rank_grasps, test_grasps, top_k
    from .batch import run_batch
    from .config import load_config
    from .friction import critical_friction
    from .pipeline import run_pipeline
    from .plot import plot_run
    from .runlog import RunLog, read_run, read_run_log
    from .streaming import iter_grasps, rank_top

# The functions are imported on first use (PEP 562), so that ``import fcgrasp`` (and a
# plugin's ``from fcgrasp import hookimpl``) loads the types, not the pipeline, the log and
# the config checks (issue 22); ``from fcgrasp import run_pipeline`` works as before.
_LAZY = {
    "RunLog": "runlog",
    "read_run": "runlog",
    "read_run_log": "runlog",
    "iter_grasps": "streaming",
    "rank_top": "streaming",
    "build_fans": "api",
    "enumerate_grasps": "api",
    "test_grasps": "api",
    "rank_grasps": "api",
    "top_k": "api",
    "load_config": "config",
    "critical_friction": "friction",
    "run_pipeline": "pipeline",
    "plot_run": "plot",
    "run_batch": "batch",  # pyarrow
    "replay": "_replay",  # rerun
}

__all__ = [
    "run_batch",
    "build_fans",
    "enumerate_grasps",
    "test_grasps",
    "rank_grasps",
    "iter_grasps",
    "rank_top",
    "top_k",
    "critical_friction",
    "run_pipeline",
    "read_run",
    "read_run_log",
    "RunLog",
    "replay",
    "plot_run",
    "Commands",
    "load_config",
    "hookimpl",
    "Run",
    "Shape",
    "Contacts",
    "Fans",
    "Friction",
    "Grasps",
    "RunResult",
    "FcgraspError",
    "ConfigError",
    "InputError",
    "PluginError",
    "RunFailed",
    "RunInterrupted",
]


def __getattr__(name: str) -> object:
    """A public function (:data:`_LAZY`), or a submodule named as an attribute
    (``fcgrasp.api`` after ``import fcgrasp``), imported on first access."""
    module = _LAZY.get(name)
    if module is not None:
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value
        return value
    if not name.startswith("__"):
        try:
            return importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
    raise AttributeError(f"module 'fcgrasp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
