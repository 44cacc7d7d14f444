"""``run_pipeline``: object -> contacts -> fans -> closure -> rank, with run events."""

from __future__ import annotations

import contextlib
import dataclasses
import signal
import time
from collections.abc import Iterator, Mapping
from typing import Any

from ._budget import check_memory, estimate_peak
from ._streaming import iter_grasps, rank_top
from .api import build_fans_for, enumerate_grasps, rank_grasps, top_k
from .config import resolve_config
from .errors import (
    ConfigError,
    FcgraspError,
    InputError,
    PluginError,
    RunInterrupted,
    run_failed,
)
from .events import Run, running
from .options import PipelineConfig, validate_options
from .plan import STAGES
from .plugins import (
    REGISTRIES,
    Registered,
    RegistrationFailed,
    bad_result,
    call_each,
    load_plugin_modules,
    lookup,
    problems,
    registry,
)
from .shape import Shape
from .types import Contacts, RunResult

__all__ = [
    "Run",
    "run_pipeline",
    "check_config",
    "implementation",
    "build_shape",
    "sample_contacts",
    "STAGES",
]

# section -> (registry, the key naming the implementation, positional args the host passes)
_IMPLS = {
    "object": ("shapes", "type", 0),
    "contacts": ("samplers", "sampler", 3),
    "fans": ("fan_builders", "builder", 2),
    "closure": ("enumerators", "enumerator", 1),
}
_METRIC_ARGS = 2  # fans, triples


def implementation(
    config: Mapping[str, Any], section: str, source: str | None = None
) -> tuple[Registered, dict[str, Any]]:
    """The implementation a section names and its options, checked against the option
    model of its signature (ConfigError / PluginError naming ``source`` and the field)."""
    kind, key, skip = _IMPLS[section]
    values = config[section]
    reg = lookup(kind, values[key], f"{section}.{key}", source)
    declared = PipelineConfig.model_fields[section].annotation.model_fields  # type: ignore[union-attr]
    extra = {k: v for k, v in values.items() if k not in declared}
    return reg, validate_options(reg.impl, skip, extra, section, reg.name, source=source)


def metrics(
    config: Mapping[str, Any], source: str | None = None
) -> dict[str, tuple[float, Registered, dict[str, Any]]]:
    """``rank``'s metrics: name -> (weight, implementation, checked options)."""
    rank = config["rank"]
    weights = {rank["metric"]: 1.0} if rank.get("metric") else dict(rank["metrics"])
    options = rank["options"]
    for name in options:
        if name not in weights:
            where = f"{source}: " if source else ""
            raise ConfigError(
                f"{where}rank.options.{name}: options of a metric that rank does not use "
                f"(uses: {', '.join(weights)})"
            )
    out = {}
    for name, weight in weights.items():
        reg = lookup("metrics", name, "rank.metric", source)
        if "proven" in options.get(name, {}):
            raise ConfigError(
                f"{source or 'config'}: rank.options.{name}.proven: not an option "
                "(the enumerator's proof sets it)"
            )
        opts = validate_options(
            reg.impl,
            _METRIC_ARGS,
            options.get(name, {}),
            f"rank.options.{name}",
            name,
            source=source,
        )
        out[name] = (float(weight), reg, opts)
    return out


@contextlib.contextmanager
def _named(source: str | None) -> Iterator[None]:
    """An InputError raised inside names the config file first."""
    try:
        yield
    except InputError as exc:
        if not source or str(exc).startswith(f"{source}: "):
            raise
        raise InputError(f"{source}: {exc}") from exc


def check_config(config: Mapping[str, Any], source: str | None = None) -> None:
    """Load the config's plugins; check every named implementation and its options.

    Every registry is built first, so that each broken plugin is known (a problem) before
    a run starts, whether or not the config uses it.
    """
    load_plugin_modules(config["plugins"])
    for kind in REGISTRIES:
        registry(kind)
    for section in _IMPLS:
        implementation(config, section, source)
    metrics(config, source)


def memory_peak(config: Mapping[str, Any], source: str | None = None, force: bool = False) -> int:
    """The run's estimated peak memory in bytes (:mod:`fcgrasp._budget`); ConfigError when
    it exceeds the machine's memory, unless ``force``."""
    reg, options = implementation(config, "closure", source)
    count = config["contacts"]["count"]
    return check_memory(count, estimate_peak(count, reg.name, reg.impl, options), source, force)


def build_shape(config: Mapping[str, Any], source: str | None = None) -> Shape:
    """The object stage: the registered shape ``object.type`` built from its parameters."""
    reg, params = implementation(config, "object", source)
    with _named(source):
        shape = reg.impl(**params)
    if not isinstance(shape, Shape):
        raise bad_result(reg, f"returned {type(shape).__name__}, not a Shape")
    return shape


def sample_contacts(
    config: Mapping[str, Any], shape: Shape, count: int | None = None, source: str | None = None
) -> Contacts:
    """The contacts stage: ``contacts.sampler`` on ``shape`` (``count`` overrides the config's)."""
    reg, options = implementation(config, "contacts", source)
    sec = config["contacts"]
    n = int(count if count is not None else sec["count"])
    contacts = reg.impl(shape, n, sec["seed"], **options)
    if not isinstance(contacts, Contacts):
        raise bad_result(reg, f"returned {type(contacts).__name__}, not Contacts")
    return contacts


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
    """
    if config is not None and not isinstance(config, Mapping):
        raise TypeError(
            f"run_pipeline: config must be a mapping (load a file with fcgrasp.load_config), "
            f"got {type(config).__name__}"
        )
    cfg = resolve_config(dict(config or {}), source=source)
    broken: RegistrationFailed | None = None
    try:
        check_config(cfg, source)
    except RegistrationFailed as exc:  # a plugin's failure, not bad input: logged below
        broken = exc
    log = cfg["log"]
    force = force or bool(log["force"])
    if broken is None:
        memory_peak(cfg, source, force=ignore_memory)
    run = Run(cfg, cfg["name"], out or log["output"], force)
    run.deliver = lambda level, message: call_each(
        run, "fcgrasp_log", run=run, level=level, message=message
    )
    timings: dict[str, float] = {}
    files: list[str] = []
    at = ["start"]  # the stage running now

    def hooks_ok(name: str, **kwargs: Any) -> None:
        """Run-event hooks before the result exists: one that raised fails the run (with
        its own error if that is a user error, e.g. a log file that exists)."""
        errors: list[Exception] = []
        files.extend(call_each(run, name, errors, run=run, **kwargs))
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
        shape = stage("object", lambda: build_shape(cfg, source))
        contacts = stage("contacts", lambda: sample_contacts(cfg, shape, source=source))
        freg, fopts = implementation(cfg, "fans", source)
        friction = cfg["fans"]["friction"]
        fans = stage("fans", lambda: build_fans_for(contacts, friction, freg.name, **fopts))
        ereg, eopts = implementation(cfg, "closure", source)
        ename = ereg.name
        rank = cfg["rank"]
        spec, ropts, k = rank.get("metric") or rank["metrics"], rank["options"], rank["top"]
        if rank["keep"] == "top":  # chunk by chunk: only the top k are held
            at[0] = "closure"
            chunks = iter_grasps(fans, ename, rank["chunk"], **eopts)
            with running(run), _named(source):
                kept = rank_top(fans, chunks, spec, ropts, k)
            ranked, top = kept.grasps, kept.top
            finished("closure", ranked.replace(scores=None), kept.closure_seconds)
            at[0] = "rank"
            finished("rank", ranked.scores, kept.rank_seconds)
        else:
            grasps = stage("closure", lambda: enumerate_grasps(fans, ename, **eopts))
            scores = stage("rank", lambda: rank_grasps(fans, grasps, spec, ropts).scores)
            ranked = grasps.replace(scores=scores)
            top = top_k(scores, k)
        at[0] = "finish"
        result = RunResult(
            cfg, contacts, fans, ranked, top, dict(timings), run.out, tuple(shape.notes)
        )
    except BaseException as exc:
        failed = call_each(run, "fcgrasp_run_failed", run=run, error=exc, stage=at[0])
        files += failed
        log_path = run.out if run.out and str(run.out) in failed else None
        if isinstance(exc, KeyboardInterrupt):
            raise RunInterrupted(at[0], log_path, tuple(files)) from exc
        raise run_failed(exc, at[0], log_path, tuple(files), tuple(run.failures)) from exc
    with _interrupt_held() as interrupted:  # the finished run's log is completed first
        files += call_each(run, "fcgrasp_run_finished", run=run, result=result)
    log_path = run.out if run.out and str(run.out) in files else None
    if interrupted:
        raise RunInterrupted("finish", log_path, tuple(files), status="finished")
    return dataclasses.replace(
        result,
        log_path=log_path,
        files=tuple(dict.fromkeys(files)),
        failures=tuple(run.failures),
    )
