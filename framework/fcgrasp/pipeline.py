"""``run_pipeline``: object -> contacts -> fans -> closure -> rank, with run events."""

from __future__ import annotations

import contextlib
import dataclasses
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from .api import build_fans_for, enumerate_grasps, rank_grasps, top_k
from .budget import check_memory
from .config import resolve_config
from .errors import ConfigError, InputError
from .events import running
from .options import PipelineConfig, validate_options
from .plugins import (
    Registered,
    bad_result,
    get_plugin_manager,
    load_plugin_modules,
    lookup,
    problems,
)
from .shape import Shape
from .streaming import iter_grasps, rank_top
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

STAGES = ("object", "contacts", "fans", "closure", "rank")


@dataclass
class Run:
    """The context of one pipeline run, passed to every run-event hook."""

    config: Mapping[str, Any]
    name: str
    out: str | None = None
    force: bool = False
    state: dict[str, Any] = field(default_factory=dict)

    def log(self, level: str, message: str) -> None:
        get_plugin_manager().hook.fcgrasp_log(run=self, level=level, message=message)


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
    options = rank.get("options") or {}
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
    """Load the config's plugins; check every named implementation and its options."""
    load_plugin_modules(config["plugins"])
    for section in _IMPLS:
        implementation(config, section, source)
    metrics(config, source)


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


def run_pipeline(
    config: Mapping[str, Any] | None = None,
    *,
    out: str | None = None,
    force: bool = False,
    source: str = "config",
) -> RunResult:
    """Run a pipeline config (a mapping, checked and completed from the default).

    out: MCAP log path (overrides ``log.output``); logging plugins write it.
    force: overwrite an existing log file, and run even when the memory estimate exceeds
    the machine's memory. source: names the config in messages (its file).
    """
    cfg = resolve_config(dict(config or {}), source=source)
    check_config(cfg, source)
    log = cfg["log"]
    force = force or bool(log["force"])
    check_memory(cfg, source, force=force)
    hook = get_plugin_manager().hook
    run = Run(cfg, cfg["name"], out or log["output"], force)
    timings: dict[str, float] = {}

    def stage(name: str, fn: Any) -> Any:
        t0 = time.perf_counter()
        with running(run), _named(source):  # fcgrasp.events.log reaches this run
            result = fn()
        timings[name] = time.perf_counter() - t0
        hook.fcgrasp_stage_finished(run=run, stage=name, result=result, seconds=timings[name])
        return result

    hook.fcgrasp_run_started(run=run)
    try:
        for line in problems():  # so that the run's log says which plugins were broken
            hook.fcgrasp_log(run=run, level="warning", message=line)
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
            chunks = iter_grasps(fans, ename, rank["chunk"], **eopts)
            with running(run):
                kept = rank_top(fans, chunks, spec, ropts, k)
            ranked, top = kept.grasps, kept.top
            for name, secs, res in (
                ("closure", kept.closure_seconds, ranked.replace(scores=None)),
                ("rank", kept.rank_seconds, ranked),
            ):
                timings[name] = secs
                hook.fcgrasp_stage_finished(run=run, stage=name, result=res, seconds=secs)
        else:
            grasps = stage("closure", lambda: enumerate_grasps(fans, ename, **eopts))
            ranked = stage("rank", lambda: rank_grasps(fans, grasps, spec, ropts))
            top = top_k(ranked.scores, k)
        result = RunResult(
            cfg, contacts, fans, ranked, top, dict(timings), run.out, tuple(shape.notes)
        )
    except BaseException as exc:
        hook.fcgrasp_run_failed(run=run, error=exc)
        if run.state.get("failure_note"):  # e.g. what became of the log; the CLI prints it
            exc.fcgrasp_note = run.state["failure_note"]  # type: ignore[attr-defined]
        raise
    hook.fcgrasp_run_finished(run=run, result=result)
    if run.state.get("log_path"):  # set by a logging plugin once its file is complete
        result = dataclasses.replace(result, log_path=run.state["log_path"])
    return result
