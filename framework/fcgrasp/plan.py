"""The run plan: a config resolved once, before a run starts, into what the run executes.

A contract at the bottom of the host. :func:`fcgrasp.planning.build_plan` builds a
:class:`RunPlan` from a resolved config: each stage's implementation (the registered
object, not its name) with its checked options, the ranking's metrics, the parsed friction
and the memory estimate. ``fcgrasp validate`` builds the plan and stops, ``fcgrasp run``
builds it and executes it, ``fcgrasp batch`` builds one per object; every stage of
:func:`fcgrasp.run_pipeline` reads only the plan.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .types import Friction

__all__ = ["STAGES", "Registered", "Stage", "Metric", "RunPlan", "describe"]

#: the stages of a run, in the order the pipeline executes them: the run-event hooks name
#: them (``fcgrasp_stage_finished``), the log keeps one record per stage, the replay shows
#: them in this order
STAGES = ("object", "contacts", "fans", "closure", "rank")


def describe(plugin: str, distribution: str | None) -> str:
    """``plugin 'NAME' (DIST VERSION)``, for messages about a plugin.

    >>> describe("findfg", "fcgrasp 0.1.0"), describe("mine", None)
    ("plugin 'findfg' (fcgrasp 0.1.0)", "plugin 'mine'")
    """
    return f"plugin {plugin!r}" + (f" ({distribution})" if distribution else "")


@dataclass(frozen=True)
class Registered:
    """One named implementation: what provides it and where it comes from."""

    name: str
    impl: Callable[..., Any]
    plugin: str
    distribution: str | None
    description: str = ""

    @property
    def where(self) -> str:
        """``plugin 'NAME' (DIST VERSION)``, for messages about this implementation."""
        return describe(self.plugin, self.distribution)


@dataclass(frozen=True)
class Stage:
    """One stage's implementation and its options, checked against its signature."""

    section: str  #: the config section: "object", "contacts", "fans" or "closure"
    impl: Registered
    options: Mapping[str, Any]
    #: a streaming enumerator's options checked against its ``chunks`` iterator's own
    #: signature (:class:`fcgrasp.hookspecs.ChunkedEnumerator`; ``chunk`` is passed apart);
    #: None for every other stage
    chunk_options: Mapping[str, Any] | None = None

    @property
    def name(self) -> str:
        """The registered name the config chose."""
        return self.impl.name


@dataclass(frozen=True)
class Metric:
    """One metric of the ranking: its weight, implementation and checked options."""

    name: str
    weight: float
    impl: Registered
    options: Mapping[str, Any]


@dataclass(frozen=True)
class RunPlan:
    """A run as it will execute: built once from a resolved config, read by every stage.

    config:   the resolved config (every section, merged over the default); the run's
              hooks see it as ``run.config`` and the log records it
    source:   what names the config in messages (its file)
    object, contacts, fans, closure: the stages' implementations and options
    metrics:  the ranking's metrics, in the order of the config
    friction: ``fans.friction`` parsed (a float mu or an exact ``"p/q"``)
    memory:   the estimated peak in bytes by part (:mod:`fcgrasp._budget`), before the
              grasps the run finds
    """

    config: Mapping[str, Any]
    source: str | None
    object: Stage
    contacts: Stage
    fans: Stage
    closure: Stage
    metrics: tuple[Metric, ...]
    friction: Friction
    memory: Mapping[str, int]

    @property
    def name(self) -> str:
        """The run's name (``name:``)."""
        return str(self.config["name"])

    @property
    def count(self) -> int:
        """The number of contacts (``contacts.count``)."""
        return int(self.config["contacts"]["count"])

    @property
    def peak(self) -> int:
        """The estimated peak memory in bytes (the sum of :attr:`memory`)."""
        return sum(self.memory.values())
