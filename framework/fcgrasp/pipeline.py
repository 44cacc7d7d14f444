"""``run_pipeline``: object -> contacts -> fans -> closure -> rank, with run events."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .api import DEFAULT_ENUMERATOR, build_fans_for, call_with_options, rank_grasps, top_k
from .api import enumerate_grasps as _enumerate
from .config import resolve_config
from .errors import ConfigError
from .events import running
from .plugins import bad_result, get_plugin_manager, load_plugin_modules, lookup, problems
from .shape import Shape
from .streaming import DEFAULT_CHUNK, iter_grasps, rank_top
from .types import Contacts, RunResult

__all__ = ["Run", "run_pipeline", "check_config", "build_shape", "sample_contacts", "STAGES"]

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


def _split(section: Mapping[str, Any], *named: str) -> tuple[list[Any], dict[str, Any]]:
    return [section.get(k) for k in named], {k: v for k, v in section.items() if k not in named}


def _rank_spec(rank: Mapping[str, Any]) -> Any:
    return rank.get("metrics") or rank.get("metric") or "epsilon"


def check_config(config: Mapping[str, Any]) -> None:
    """Load the config's plugins and check that every named implementation exists."""
    load_plugin_modules(config.get("plugins") or [])
    lookup("shapes", config["object"]["type"], "object.type")
    lookup("samplers", config["contacts"].get("sampler", "uniform"), "contacts.sampler")
    lookup("fan_builders", config["fans"].get("builder", "coulomb"), "fans.builder")
    lookup(
        "enumerators", config["closure"].get("enumerator", DEFAULT_ENUMERATOR), "closure.enumerator"
    )
    spec = _rank_spec(config.get("rank") or {})
    for name in [spec] if isinstance(spec, str) else list(spec):
        lookup("metrics", name, "rank.metric")


def build_shape(config: Mapping[str, Any]) -> Shape:
    """The object stage: the registered shape ``object.type`` built from its parameters."""
    (otype,), params = _split(config["object"], "type")
    reg = lookup("shapes", otype, "object.type")
    shape = call_with_options(reg.impl, "object", otype, **params)
    if not isinstance(shape, Shape):
        raise bad_result(reg, f"returned {type(shape).__name__}, not a Shape")
    return shape


def sample_contacts(config: Mapping[str, Any], shape: Shape, count: int | None = None) -> Contacts:
    """The contacts stage: ``contacts.sampler`` on ``shape`` (``count`` overrides the config's)."""
    (sname, n, seed), options = _split(config["contacts"], "sampler", "count", "seed")
    sname = sname or "uniform"
    reg = lookup("samplers", sname, "contacts.sampler")
    n = int(count if count is not None else (n or 200))
    contacts = call_with_options(reg.impl, "contacts", sname, shape, n, seed, **options)
    if not isinstance(contacts, Contacts):
        raise bad_result(reg, f"returned {type(contacts).__name__}, not Contacts")
    return contacts


def run_pipeline(
    config: Mapping[str, Any] | None = None, *, out: str | None = None, force: bool = False
) -> RunResult:
    """Run a pipeline config (a mapping, validated and completed from the default).

    out: MCAP log path (overrides ``log.output``); logging plugins write it.
    """
    if config is not None and not isinstance(config, Mapping):
        raise TypeError(
            f"run_pipeline: config must be a mapping (load a file with fcgrasp.load_config), "
            f"got {type(config).__name__}"
        )
    cfg = resolve_config(dict(config or {}), source="config")
    check_config(cfg)
    hook = get_plugin_manager().hook
    log = cfg.get("log") or {}
    run = Run(
        cfg, cfg.get("name", "run"), out or log.get("output"), force or bool(log.get("force"))
    )
    timings: dict[str, float] = {}

    def stage(name: str, fn: Any) -> Any:
        t0 = time.perf_counter()
        with running(run):  # fcgrasp.events.log reaches this run
            result = fn()
        timings[name] = time.perf_counter() - t0
        hook.fcgrasp_stage_finished(run=run, stage=name, result=result, seconds=timings[name])
        return result

    hook.fcgrasp_run_started(run=run)
    try:
        for line in problems():  # so that the run's log says which plugins were broken
            hook.fcgrasp_log(run=run, level="warning", message=line)
        shape = stage("object", lambda: build_shape(cfg))
        contacts = stage("contacts", lambda: sample_contacts(cfg, shape))
        (bname, friction), fopts = _split(cfg["fans"], "builder", "friction")
        if friction is None:
            raise ConfigError("fans.friction: missing")
        fans = stage(
            "fans", lambda: build_fans_for(contacts, friction, bname or "coulomb", **fopts)
        )
        (ename,), eopts = _split(cfg["closure"], "enumerator")
        ename = ename or DEFAULT_ENUMERATOR
        rank = cfg.get("rank") or {}
        spec, ropts, k = _rank_spec(rank), rank.get("options"), rank.get("top", 10)
        if rank.get("keep", "all") == "top":  # chunk by chunk: only the top k are held
            chunks = iter_grasps(fans, ename, rank.get("chunk", DEFAULT_CHUNK), **eopts)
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
            grasps = stage("closure", lambda: _enumerate(fans, ename, **eopts))
            ranked = stage("rank", lambda: rank_grasps(fans, grasps, spec, ropts))
            top = top_k(ranked.scores if ranked.scores is not None else np.zeros(len(ranked)), k)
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
