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
"""

from __future__ import annotations

from . import _startup  # noqa: F401  (first: Ctrl-C while the `fcgrasp` command imports)
from .api import build_fans, enumerate_grasps, rank_grasps, test_grasps, top_k
from .config import load_config
from .errors import (
    ConfigError,
    FcgraspError,
    InputError,
    PluginError,
    RunFailed,
    RunInterrupted,
)
from .friction import critical_friction
from .hookspecs import hookimpl
from .pipeline import Run, run_pipeline
from .runlog import read_run
from .shape import Shape
from .streaming import iter_grasps, rank_top
from .types import Contacts, Fans, Friction, Grasps, RunResult

__version__ = "0.1.0"

__all__ = [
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
