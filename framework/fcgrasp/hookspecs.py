"""Hook specifications: the plugin author's reference.

A plugin is a module (or object) with functions marked ``@fcgrasp.hookimpl`` whose names
are the hooks below. It is found through the ``fcgrasp`` entry-point group of an installed
distribution, or named under ``plugins:`` in a pipeline YAML file.

Stage implementations are *registered by name*: each ``register_*`` hook receives a
``register(name, impl, description="")`` callback, and a pipeline YAML chooses an
implementation by that name. Two plugins registering the same name in one registry is an
error that names both. All ``register_*`` hooks are called once per registry build; return
values are ignored.

Run-event hooks are called by :func:`fcgrasp.run_pipeline` for every run; every plugin
implementing them is called (none is ``firstresult``) and their return values are ignored.
Loggers and progress displays subscribe to them.
"""

from __future__ import annotations

from typing import Any

import pluggy

hookspec = pluggy.HookspecMarker("fcgrasp")
hookimpl = pluggy.HookimplMarker("fcgrasp")


@hookspec
def register_shapes(register: Any) -> None:
    """Register object sources: ``register(name, factory)``.

    ``factory(**params) -> fcgrasp.shape.Shape`` builds the object from the ``object:``
    mapping of a config (every key but ``type``, which is the name). Raise
    :class:`fcgrasp.errors.InputError` naming the parameter or file on bad input.
    """


@hookspec
def register_samplers(register: Any) -> None:
    """Register contact samplers: ``register(name, sampler)``.

    ``sampler(shape, count, seed, **options) -> fcgrasp.Contacts`` places ``count`` contacts
    on the boundary of ``shape`` with inward normals. ``seed`` is an int (or None) and the
    result must be a deterministic function of its arguments.
    """


@hookspec
def register_fan_builders(register: Any) -> None:
    """Register fan builders: ``register(name, builder)``.

    ``builder(contacts, friction, **options) -> fcgrasp.Fans``: ``contacts`` is a
    :class:`fcgrasp.Contacts`, ``friction`` a parsed :class:`fcgrasp.Friction`. The result's
    ``wrenches`` is (n, 2, 3): index 0 the left cone edge, 1 the right, torque about the
    frame origin (ALGORITHM.md section 1).
    """


@hookspec
def register_enumerators(register: Any) -> None:
    """Register closure enumerators: ``register(name, enumerator)``.

    ``enumerator(fans, **options) -> fcgrasp.Grasps`` returns the force-closure triples of
    ``fans`` (rows i < j < k, unique, sorted), with per-run ``stats`` and, if the method
    finds them, the two-finger pairs. Options come from the ``closure:`` mapping.
    """


@hookspec
def register_testers(register: Any) -> None:
    """Register single-query force-closure testers: ``register(name, tester)``.

    ``tester(fans, triples) -> np.ndarray``: ``triples`` is (K, 3) int64 of distinct
    contact indices; returns (K,) bool, True where the triple is in force closure. A tester
    is vectorised over the batch where its method allows. Used by
    :func:`fcgrasp.test_grasps` and the ``bruteforce`` enumerator.
    """


@hookspec
def register_metrics(register: Any) -> None:
    """Register grasp quality metrics: ``register(name, metric)``.

    ``metric(fans, triples, **options) -> np.ndarray``: (K,) float64 scores, higher is
    better, for the (K, 3) triples. Used by :func:`fcgrasp.rank_grasps`.

    A metric that needs more than the triples it scores declares it with keyword
    parameters of these names (``fcgrasp.api.METRIC_CONTEXT``), which the ranking fills in
    and which are never config options:

    * ``grasps``: the :class:`fcgrasp.Grasps` being ranked, i.e. the complete enumerated
      force-closure set (its ``triples`` are the ``triples`` argument); e.g. ``icr``.
    * ``contacts``: ``fans.contacts`` (None for fans built from raw wrenches).

    Metrics without these parameters are called exactly as before. A metric called
    directly (not through the ranking) gets its defaults, so give them a fallback (``icr``
    enumerates the set itself when ``grasps`` is None).
    """


@hookspec
def fcgrasp_run_started(run: Any) -> None:
    """A pipeline run starts. ``run`` is the :class:`fcgrasp.pipeline.Run` context: its
    ``config`` (the resolved mapping), ``name``, ``out`` (log path or None), ``force`` and a
    ``state`` dict that plugins may use to keep per-run data."""


@hookspec
def fcgrasp_stage_finished(run: Any, stage: str, result: Any, seconds: float) -> None:
    """A stage finished. ``stage`` is one of "object", "contacts", "fans", "closure",
    "rank"; ``result`` is its output (Shape, Contacts, Fans, Grasps, or the ranked Grasps);
    ``seconds`` its wall time."""


@hookspec
def fcgrasp_run_finished(run: Any, result: Any) -> None:
    """The run completed; ``result`` is the :class:`fcgrasp.RunResult`."""


@hookspec
def fcgrasp_run_failed(run: Any, error: BaseException) -> None:
    """The run failed with ``error`` (re-raised after every plugin has been told)."""


@hookspec
def fcgrasp_log(run: Any, level: str, message: str) -> None:
    """A log message of the run ("info", "warning", "error")."""
