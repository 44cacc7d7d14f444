"""``run_pipeline``: object -> contacts -> fans -> closure -> rank, with run events.

A run builds its :class:`~fcgrasp.plan.RunPlan` once, at the start
(:func:`fcgrasp.planning.build_plan`), and every stage reads only the plan: the
implementations it resolved, their checked options, the parsed friction.
"""

from __future__ import annotations

import contextlib
import dataclasses
import signal
import time
from collections.abc import Iterator, Mapping
from typing import Any

from ._budget import check_memory
from ._cuts import cut_fans, enumerate_cuts, sample_cuts, score_cuts, top_of_cuts
from .api import enumerate_with, score_grasps, top_k
from .config import resolve_config
from .errors import (
    FcgraspError,
    InputError,
    PluginError,
    RunInterrupted,
    _run_failed,
)
from .events import Run, running
from .plan import RunPlan, Stage
from .planning import _stage_of, build_plan
from .plugins import (
    RegistrationFailed,
    _call_each,
    bad_result,
    problems,
)
from .shape import Shape
from .streaming import _stage_chunks, _top_of
from .types import Contacts, Fans, RunResult

__all__ = [
    "run_pipeline",
    "build_shape",
    "sample_contacts",
    "build_fans_of",
]


@contextlib.contextmanager
def _named(source: str | None) -> Iterator[None]:
    """An InputError raised inside names the config file first."""
    try:
        yield
    except InputError as exc:
        if not source or str(exc).startswith(f"{source}: "):
            raise
        raise InputError(f"{source}: {exc}") from exc


def _check_memory_of(plan: RunPlan, force: bool = False) -> int:
    """The plan's estimated peak memory in bytes (:mod:`fcgrasp._budget`); ConfigError
    naming the config's ``contacts.count`` when it exceeds the machine's memory, unless
    ``force``."""
    return check_memory(plan.config["contacts"]["count"], plan.memory, plan.source, force)


def _stage(config: Mapping[str, Any] | RunPlan, section: str, source: str | None) -> Stage:
    if isinstance(config, RunPlan):
        return getattr(config, section)  # type: ignore[no-any-return]
    return _stage_of(config, section, source)


def build_shape(config: Mapping[str, Any] | RunPlan, source: str | None = None) -> Shape:
    """The object stage: the registered shape ``object.type`` built from its parameters
    (``config``: a resolved config, or its plan).

    >>> from fcgrasp import load_config
    >>> shape = build_shape(load_config())
    >>> type(shape).__name__, len(shape.loops()), round(shape.perimeter, 4)
    ('ParametricShape', 1, 5.1054)
    """
    stage = _stage(config, "object", source)
    source = config.source if isinstance(config, RunPlan) else source
    with _named(source):
        shape = stage.impl.impl(**stage.options)
    if not isinstance(shape, Shape):
        raise bad_result(stage.impl, f"returned {type(shape).__name__}, not a Shape")
    return shape


def sample_contacts(
    config: Mapping[str, Any] | RunPlan,
    shape: Shape,
    count: int | None = None,
    source: str | None = None,
) -> Contacts:
    """The contacts stage: ``contacts.sampler`` on ``shape`` (``count`` overrides the
    config's; ``config``: a resolved config, or its plan).

    >>> from fcgrasp import load_config
    >>> cfg = load_config()
    >>> contacts = sample_contacts(cfg, build_shape(cfg), count=8)
    >>> len(contacts), contacts.points[0].tolist(), contacts.normals[0].tolist()
    (8, [1.0, 0.0], [-1.0, -0.0])
    """
    stage = _stage(config, "contacts", source)
    sec = config.config["contacts"] if isinstance(config, RunPlan) else config["contacts"]
    n = int(count if count is not None else sec["count"])
    contacts = stage.impl.impl(shape, n, sec["seed"], **stage.options)
    if not isinstance(contacts, Contacts):
        raise bad_result(stage.impl, f"returned {type(contacts).__name__}, not Contacts")
    return contacts


def build_fans_of(plan: RunPlan, contacts: Contacts) -> Fans:
    """The fans stage: ``fans.builder`` on the contacts with the plan's parsed friction.

    >>> from fcgrasp import load_config
    >>> from fcgrasp.planning import build_plan
    >>> plan = build_plan(load_config())
    >>> fans = build_fans_of(plan, sample_contacts(plan, build_shape(plan), count=8))
    >>> fans.wrenches.shape, fans.friction.text
    ((8, 2, 3), '1120/6351')
    """
    stage = plan.fans
    fans = stage.impl.impl(contacts, plan.friction, **stage.options)
    if not isinstance(fans, Fans):
        raise bad_result(stage.impl, f"returned {type(fans).__name__}, not Fans")
    return fans


@contextlib.contextmanager
def _interrupt_held() -> Iterator[list[int]]:
    """Hold a Ctrl-C (SIGINT) until the block ends; the yielded list says whether one came.

    Used around the finished run's ``fcgrasp_run_finished`` hooks: they only complete what
    the stages already wrote (the top grasps, the log's summary), so the wait is short,
    and an interrupt inside them would throw away a log whose run has finished. Outside
    the main thread (where signal handlers cannot be set) nothing is held.
    """
    held: list[int] = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, frame: held.append(signum))
    except ValueError:  # not the main thread of the main interpreter
        yield held
        return
    try:
        yield held
    finally:  # None: a handler not set from Python; the default is the closest
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


def run_pipeline(
    config: Mapping[str, Any] | None = None,
    *,
    out: str | None = None,
    force: bool = False,
    ignore_memory: bool = False,
    source: str = "config",
) -> RunResult:
    """Run a pipeline config (a mapping, checked and completed from the default).

    out: MCAP log path (overrides ``log.output``); logging plugins write it.
    force: overwrite an existing log file (as ``log.force``). ignore_memory: run even when
    the memory estimate exceeds the machine's memory. source: names the config in messages
    (its file).

    Raises :class:`fcgrasp.RunFailed` (the stage, the cause, the log written) when a stage
    or a plugin's run-event hook fails, :class:`fcgrasp.RunInterrupted` on Ctrl-C.

    The default ellipse with 12 contacts, logged to a temporary folder:

    >>> import os, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     result = run_pipeline({"contacts": {"count": 12}}, out=os.path.join(d, "run.mcap"))
    ...     os.listdir(d)
    ['run.mcap']
    >>> len(result.contacts), len(result.grasps), result.grasps.triples[result.top[0]].tolist()
    (12, 40, [0, 5, 7])
    """
    if config is not None and not isinstance(config, Mapping):
        raise TypeError(
            f"run_pipeline: config must be a mapping (load a file with fcgrasp.load_config), "
            f"got {type(config).__name__}"
        )
    cfg = resolve_config(dict(config or {}), source=source)
    plan: RunPlan | None = None
    broken: RegistrationFailed | None = None
    try:
        plan = build_plan(cfg, source)
    except RegistrationFailed as exc:  # a plugin's failure, not bad input: logged below
        broken = exc
    log = cfg["log"]
    force = force or bool(log["force"])
    if plan is not None:
        _check_memory_of(plan, force=ignore_memory)
    run = Run(cfg, cfg["name"], out or log["output"], force)
    run.deliver = lambda level, message: _call_each(
        run, "fcgrasp_log", run=run, level=level, message=message
    )
    timings: dict[str, float] = {}
    files: list[str] = []
    at = ["start"]  # the stage running now

    def hooks_ok(name: str, **kwargs: Any) -> None:
        """Run-event hooks before the result exists: one that raised fails the run (with
        its own error if that is a user error, e.g. a log file that exists)."""
        errors: list[Exception] = []
        files.extend(_call_each(run, name, errors, run=run, **kwargs))
        if errors:
            if isinstance(errors[0], FcgraspError) and not isinstance(errors[0], PluginError):
                run.failures.pop(-len(errors))
                raise errors[0]
            raise PluginError(run.failures[-len(errors)])

    def finished(name: str, result: Any, seconds: float) -> None:
        timings[name] = seconds
        hooks_ok("fcgrasp_stage_finished", stage=name, result=result, seconds=seconds)

    def stage(name: str, fn: Any) -> Any:
        at[0] = name
        t0 = time.perf_counter()
        with running(run), _named(source):  # fcgrasp.events.log reaches this run
            result = fn()
        finished(name, result, time.perf_counter() - t0)
        return result

    try:
        hooks_ok("fcgrasp_run_started")
        for line in problems():  # so that the run's log says which plugins were broken
            run.log("warning", line)
        if broken is not None:
            raise broken
        assert plan is not None  # built, or broken
        p = plan  # every stage reads only the plan
        shape = stage("object", lambda: build_shape(p))
        parts: list[Contacts] = []  # an object cut at several heights: each cut's contacts

        def contacts_of() -> Contacts:
            if not shape.cuts:
                return sample_contacts(p, shape)
            merged, each = sample_cuts(lambda cut, n: sample_contacts(p, cut, n), shape, p.count)
            parts.extend(each)
            return merged

        contacts = stage("contacts", contacts_of)
        fans = stage("fans", lambda: build_fans_of(p, contacts))
        per_cut = cut_fans(fans, parts) if parts else None  # the cuts never mix (_cuts)
        rank = cfg["rank"]
        k = rank["top"]
        if rank["keep"] == "top":  # chunk by chunk: only the top k are held
            at[0] = "closure"
            with running(run), _named(source):
                if per_cut is None:
                    chunks = _stage_chunks(p.closure, fans, rank["chunk"])
                    kept = _top_of(fans, chunks, p.metrics, k)
                else:
                    kept = top_of_cuts(p.closure, per_cut, p.metrics, k, rank["chunk"])
            ranked, top = kept.grasps, kept.top
            finished("closure", ranked.replace(scores=None), kept.closure_seconds)
            at[0] = "rank"
            finished("rank", ranked.scores, kept.rank_seconds)
        else:
            grasps = stage(
                "closure",
                lambda: (
                    enumerate_with(p.closure.impl, fans, p.closure.options)
                    if per_cut is None
                    else enumerate_cuts(p.closure, per_cut)
                ),
            )
            scores = stage(
                "rank",
                lambda: (
                    score_grasps(fans, grasps, p.metrics)
                    if per_cut is None
                    else score_cuts(per_cut, grasps, p.metrics)
                ),
            )
            ranked = grasps.replace(scores=scores)
            top = top_k(scores, k)
        at[0] = "finish"
        result = RunResult(
            cfg,
            contacts,
            fans,
            ranked,
            top,
            dict(timings),
            run.out,
            tuple(shape.notes),
            frame=shape.frame,
            approach=shape.approach,
            cut_heights=tuple(shape.heights),
            cut_frames=tuple(c.frame for c in shape.cuts if c.frame is not None),
        )
    except BaseException as exc:
        failed = _call_each(run, "fcgrasp_run_failed", run=run, error=exc, stage=at[0])
        files += failed
        log_path = run.out if run.out and str(run.out) in failed else None
        if isinstance(exc, KeyboardInterrupt):
            raise RunInterrupted(at[0], log_path, tuple(files)) from exc
        raise _run_failed(exc, at[0], log_path, tuple(files), tuple(run.failures)) from exc
    with _interrupt_held() as interrupted:  # the finished run's log is completed first
        files += _call_each(run, "fcgrasp_run_finished", run=run, result=result)
    log_path = run.out if run.out and str(run.out) in files else None
    if interrupted:
        raise RunInterrupted("finish", log_path, tuple(files), status="finished")
    return dataclasses.replace(
        result,
        log_path=log_path,
        files=tuple(dict.fromkeys(files)),
        failures=tuple(run.failures),
    )
