"""``build_plan``: a resolved config turned, once, into the :class:`~fcgrasp.plan.RunPlan`
that a run executes.

Every name the config gives is looked up once (the registered object, not its name, goes
into the plan), every implementation's options are checked once against the option model
of its signature, the friction is parsed once and the memory estimate made once. Errors
name the config file (``source``) and the field: ``FILE: closure.enumerator: unknown
enumerator 'x' (available: ...)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from ._budget import estimate_peak
from .errors import ConfigError
from .hookspecs import ChunkedEnumerator
from .plan import Metric, RunPlan, Stage
from .plugins import REGISTRIES, load_plugin_modules, lookup, registry
from .types import Friction

__all__ = ["build_plan", "IMPLS", "METRIC_CONTEXT"]

# section -> (registry, the key naming the implementation, positional args the host passes)
IMPLS = {
    "object": ("shapes", "type", 0),
    "contacts": ("samplers", "sampler", 3),
    "fans": ("fan_builders", "builder", 2),
    "closure": ("enumerators", "enumerator", 1),
}
METRIC_ARGS = 2  # fans, triples
# Keyword parameters a metric may declare to receive more than (fans, triples): the whole
# grasp set being ranked, and the contacts (``fans.contacts``). Not config options.
METRIC_CONTEXT = ("grasps", "contacts")
# fcgrasp.options (pydantic) is imported where options are checked, not when ``import
# fcgrasp`` loads this module (issue 22)


def _stage_of(config: Mapping[str, Any], section: str, source: str | None = None) -> Stage:
    """The implementation a section names and its options, checked against the option
    model of its signature (ConfigError / PluginError naming ``source`` and the field)."""
    from .options import PipelineConfig, validate_options

    kind, key, skip = IMPLS[section]
    values = config[section]
    reg = lookup(kind, values[key], f"{section}.{key}", source)
    declared = PipelineConfig.model_fields[section].annotation.model_fields  # type: ignore[union-attr]
    extra = {k: v for k, v in values.items() if k not in declared}
    options = validate_options(reg.impl, skip, extra, section, reg.name, source=source)
    chunk_options = None
    if isinstance(reg.impl, ChunkedEnumerator):  # keep: top streams through its own signature
        checked = validate_options(
            reg.impl.chunks, skip, {"chunk": 1, **extra}, section, reg.name, source=source
        )
        chunk_options = MappingProxyType({k: v for k, v in checked.items() if k != "chunk"})
    return Stage(section, reg, MappingProxyType(options), chunk_options)


def metric_of(
    name: str, weight: float, options: Mapping[str, Any], source: str | None = None
) -> Metric:
    """One metric of the ranking, its options checked (``proven`` and the context keywords
    :data:`METRIC_CONTEXT` are the ranking's, never options)."""
    where = f"{source}: " if source else ""
    reg = lookup("metrics", name, "rank.metric", source)
    if "proven" in options:
        raise ConfigError(
            f"{where}rank.options.{name}.proven: not an option (the enumerator's proof sets it)"
        )
    for key in METRIC_CONTEXT:
        if key in options:
            raise ConfigError(
                f"{where}rank.options.{name}.{key}: not an option; the ranking passes it to "
                "the metric"
            )
    from .options import validate_options

    opts = validate_options(
        reg.impl, METRIC_ARGS, options, f"rank.options.{name}", name, source=source
    )
    return Metric(name, float(weight), reg, MappingProxyType(opts))


def _metrics_of(config: Mapping[str, Any], source: str | None = None) -> tuple[Metric, ...]:
    """``rank``'s metrics, in the config's order, with their weights and checked options."""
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
    return tuple(
        metric_of(name, weight, options.get(name, {}), source) for name, weight in weights.items()
    )


def build_plan(config: Mapping[str, Any], source: str | None = None) -> RunPlan:
    """The plan of a resolved config (:func:`fcgrasp.config.resolve_config`,
    :func:`fcgrasp.load_config`): its plugins loaded, every implementation looked up and
    its options checked, the friction parsed, the memory estimated.

    Every registry is built first, so that each broken plugin is known (a problem) before
    a run starts, whether or not the config uses it. The memory estimate is not checked
    here: running (and ``fcgrasp validate``) refuses a plan that cannot fit, unless forced.

    >>> from fcgrasp import load_config
    >>> plan = build_plan(load_config())
    >>> plan.closure.impl.name, plan.friction.text, [m.name for m in plan.metrics]
    ('findfg', '1120/6351', ['epsilon'])
    """
    load_plugin_modules(config["plugins"])
    for kind in REGISTRIES:
        registry(kind)
    stages = {section: _stage_of(config, section, source) for section in IMPLS}
    metrics = _metrics_of(config, source)
    closure = stages["closure"]
    count = int(config["contacts"]["count"])
    memory = estimate_peak(count, closure.name, closure.impl.impl, closure.options)
    return RunPlan(
        config=config,
        source=source,
        friction=Friction.parse(config["fans"]["friction"]),
        metrics=metrics,
        memory=MappingProxyType(memory),
        **stages,
    )
