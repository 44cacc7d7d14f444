"""The public Python API: each function looks its implementation up by registered name.

The pipeline calls the same code with the implementations its :class:`~fcgrasp.plan.RunPlan`
resolved (:func:`enumerate_with`, :func:`score_grasps`), so a run and these functions give
the same grasps and scores.

It is also the plugin API's one module of host services (docs/plugins.md, "What a plugin may
import"): the names below ``# for implementations`` are re-exported from the modules that own
them, so that a plugin imports ``fcgrasp``, ``fcgrasp.api``, ``fcgrasp.hookspecs``,
``fcgrasp.options``, ``fcgrasp.predicates`` and ``fcgrasp.testing`` and nothing else.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._version import __version__

# for implementations: the host services a plugin uses, from the modules that own them
from .closure import (
    exact_force_closure,
    holds_origin,
    pair_separates,
    positively_spans,
    separates,
)
from .config import default_config, load_config, packaged_config_path
from .errors import ConfigError, RoundedInputWarning, read_input_file
from .events import log
from .friction import critical_friction, friction_angle
from .jit import kernel, preload
from .plan import Metric, Registered
from .planning import METRIC_CONTEXT, metric_of
from .plugins import REGISTRIES, bad_result, load_plugin_modules, lookup, registry
from .polygon import PolygonShape, orient_points
from .progress import progress, set_quiet
from .regions import MAX_STEPS, contact_regions, windows_of
from .scaling import normalised, normalised_rows
from .shape import CutStack, cap_pieces, loops_centroid
from .triples import (
    TripleIndex,
    all_triples,
    sample_triples,
    sorted_unique,
    triple_keys,
    triples_in_chunks,
)
from .types import Contacts, Fans, Friction, Grasps, index_dtype, query_triples

if TYPE_CHECKING:
    from .runlog import RunLogWriter

__all__ = [
    "build_fans",
    "enumerate_grasps",
    "test_grasps",
    "rank_grasps",
    "top_k",
    "call_with_options",
    "enumerate_with",
    "resolve_metrics",
    "score_grasps",
    "METRIC_CONTEXT",
    "build_fans_for",
    # for implementations (re-exported; RunLogWriter on first use: it imports mcap)
    "default_config",
    "load_config",
    "packaged_config_path",
    "lookup",
    "registry",
    "REGISTRIES",
    "load_plugin_modules",
    "log",
    "progress",
    "set_quiet",
    "kernel",
    "preload",
    "exact_force_closure",
    "positively_spans",
    "holds_origin",
    "separates",
    "pair_separates",
    "critical_friction",
    "friction_angle",
    "normalised",
    "normalised_rows",
    "PolygonShape",
    "CutStack",
    "orient_points",
    "contact_regions",
    "windows_of",
    "MAX_STEPS",
    "cap_pieces",
    "loops_centroid",
    "TripleIndex",
    "all_triples",
    "sample_triples",
    "sorted_unique",
    "triple_keys",
    "triples_in_chunks",
    "index_dtype",
    "read_input_file",
    "RoundedInputWarning",
    "RunLogWriter",
]

# fcgrasp.options (pydantic) is imported on the first call that checks options: ``import
# fcgrasp`` does not pay for it (issue 22)


@functools.cache
def _weights_adapter() -> Any:
    """The pydantic adapter that checks ``{metric: weight}``, built once on first use."""
    from pydantic import TypeAdapter

    from .options import Weights

    return TypeAdapter(Weights)


def call_with_options(
    fn: Callable[..., Any], field: str, name: str, /, *args: Any, **options: Any
) -> Any:
    """Call ``fn(*args, **options)`` with ``options`` checked against the option model
    derived from ``fn``'s signature (:func:`fcgrasp.options.options_model`).

    ``field`` names the config section (e.g. "closure") and ``name`` the implementation,
    so a message reads "closure.foo: unknown option of 'bruteforce' ...".

    >>> def scale(x, factor: float = 1.0):
    ...     return x * factor
    >>> call_with_options(scale, "rank", "scale", 3, factor=2)
    6.0
    >>> try:
    ...     call_with_options(scale, "rank", "scale", 3, factr=2)
    ... except Exception as exc:
    ...     print(type(exc).__name__, exc)
    ConfigError rank.factr: unknown option of 'scale' (accepted: factor)
    """
    from .options import validate_options

    return fn(*args, **validate_options(fn, len(args), options, field, name))


def build_fans(
    points: Any,
    normals: Any = None,
    friction: float | str | Friction | None = None,
    builder: str | None = None,
) -> Fans:
    """Contact wrench fans of contacts ``points`` (n, 2) with inward ``normals`` (n, 2), or
    of sampled :class:`Contacts` directly: ``build_fans(contacts, friction)``.

    friction: a float ``mu = tan(alpha)``, an exact string ``"p/q"`` or an angle ``"10deg"``
    (docs/algorithm.md section 1). builder: a registered fan builder (default: the default
    config's). Returns :class:`Fans` with wrenches (n, 2, 3).

    >>> fans = build_fans([[1, 0], [-1, 0], [0, 1]], [[-1, 0], [1, 0], [0, -1]], "1/5")
    >>> fans.wrenches.shape
    (3, 2, 3)
    >>> build_fans(fans.contacts, "1/5").wrenches.tolist() == fans.wrenches.tolist()
    True
    """
    if isinstance(points, Contacts):
        if friction is None:  # build_fans(contacts, friction)
            normals, friction = None, normals
        if normals is not None:
            raise TypeError("build_fans: give Contacts, or points and normals, not both")
        contacts = points
    else:
        contacts = Contacts(points, normals)
    if friction is None:
        raise TypeError("build_fans: friction is required (a float mu, 'p/q' or '10deg')")
    return build_fans_for(contacts, friction, builder)


def build_fans_for(
    contacts: Contacts,
    friction: float | str | Friction,
    builder: str | None = None,
    **options: Any,
) -> Fans:
    """The fans of ``contacts`` by the registered fan builder ``builder`` (default: the
    default config's) with its keyword ``options`` checked: :func:`build_fans` for an
    implementation that holds :class:`Contacts` already.

    >>> from fcgrasp.testing import lattice_square
    >>> contacts = Contacts(*lattice_square(4))
    >>> fans = build_fans_for(contacts, "10deg", "coulomb")
    >>> fans.wrenches.shape, fans.friction.text, round(fans.friction.half_angle_degrees, 6)
    ((12, 2, 3), '10deg', 10.0)
    >>> try:
    ...     build_fans_for(contacts, 0.2, "columb")
    ... except Exception as exc:
    ...     print(type(exc).__name__, exc)
    PluginError fans.builder: unknown fan builder 'columb' (available: coulomb)
    """
    builder = builder or default_config()["fans"]["builder"]
    reg = lookup("fan_builders", builder, "fans.builder")
    fans = call_with_options(
        reg.impl, "fans", builder, contacts, Friction.parse(friction), **options
    )
    if not isinstance(fans, Fans):
        raise bad_result(reg, f"returned {type(fans).__name__}, not Fans")
    return fans


# The distribution whose enumerators may hand over a ``proven`` grasp set: this host's own
# (the entry points of the built-ins), by its exact name and version.
_OWN_DISTRIBUTION = f"fcgrasp {__version__}"


def need(value: Any, kind: type, name: str, where: str) -> None:
    """TypeError unless ``value`` is a ``kind``: the public functions take fcgrasp's own
    types, and a plain array or list there is a caller's mistake, not an AttributeError."""
    if not isinstance(value, kind):
        hint = {Fans: " (build it with fcgrasp.build_fans)", Grasps: " (from enumerate_grasps)"}
        raise TypeError(
            f"{where}: {name} must be fcgrasp.{kind.__name__}{hint.get(kind, '')}, "
            f"got {type(value).__name__}"
        )


def enumerate_grasps(fans: Fans, method: str | None = None, **options: Any) -> Grasps:
    """Every force-closure triple of ``fans``, by the registered enumerator ``method``
    (default: the default config's ``closure.enumerator``).

    The result's ``proven`` mark is kept only from this project's own enumerators (a
    third-party enumerator's grasps are checked again by the gated metrics).

    Twelve integer contacts on the edges of a 4 x 4 square, friction mu = 1/5 (exact):

    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> grasps = enumerate_grasps(fans)
    >>> len(grasps), grasps.triples[:3].tolist(), grasps.proven
    (64, [[0, 1, 7], [0, 1, 8], [0, 2, 6]], True)
    """
    need(fans, Fans, "fans", "enumerate_grasps")
    method = method or default_config()["closure"]["enumerator"]
    reg = lookup("enumerators", method, "closure.enumerator")
    from .options import validate_options

    return enumerate_with(reg, fans, validate_options(reg.impl, 1, options, "closure", method))


def enumerate_with(reg: Registered, fans: Fans, options: Mapping[str, Any]) -> Grasps:
    """The grasps of enumerator ``reg`` with its checked ``options`` (a run plan's closure
    stage), checked against ``fans`` (:func:`checked_grasps`).

    >>> from fcgrasp.plugins import lookup
    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> len(enumerate_with(lookup("enumerators", "findfg", "closure.enumerator"), fans, {}))
    64
    """
    return checked_grasps(reg, fans, reg.impl(fans, **options))


def checked_grasps(reg: Any, fans: Fans, grasps: Any) -> Grasps:
    """An enumerator's result, checked against ``fans``; its ``proven`` mark is kept only
    when the enumerator ``reg`` (a :class:`~fcgrasp.plugins.Registered`) is our own."""
    if not isinstance(grasps, Grasps):
        raise bad_result(reg, f"returned {type(grasps).__name__}, not Grasps")
    if (grasps.n is not None and grasps.n != len(fans)) or (
        len(grasps) and int(grasps.triples.max()) >= len(fans)
    ):
        raise bad_result(reg, f"returned triples of other than the {len(fans)} contacts given")
    if grasps.proven and reg.distribution != _OWN_DISTRIBUTION:
        grasps = grasps.replace(proven=False)
    return grasps


def test_grasps(fans: Fans, triples: Any, tester: str = "exact") -> np.ndarray:
    """(K,) bool: force closure of each contact triple, by the registered ``tester``.

    Three contacts on one edge of the square cannot close it; the first grasp found can:

    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> test_grasps(fans, [[0, 1, 7], [0, 1, 2]]).tolist()
    [True, False]
    """
    need(fans, Fans, "fans", "test_grasps")
    t = query_triples(triples, len(fans))
    reg = lookup("testers", tester, "tester")
    out = checked_array(reg, reg.impl(fans, t), np.bool_, len(t))
    return out


test_grasps.__test__ = False  # not a pytest test, despite its name


def rank_grasps(
    fans: Fans,
    grasps: Grasps,
    metric: str | Mapping[str, float] | None = None,
    options: Mapping[str, Mapping[str, Any]] | None = None,
) -> Grasps:
    """Score every grasp; returns ``grasps`` with ``scores`` (K,) set (higher is better).

    The grasps keep their (lexicographic) order; the best first are
    ``ranked.triples[fcgrasp.top_k(ranked.scores, k)]``.

    metric: a registered metric name, or a mapping ``{name: weight}`` for a weighted sum
    (finite weights, at least one non-zero); default: the default config's.
    options: per-metric keyword options, ``{name: {option: value}}``.

    A metric with a keyword parameter ``proven`` is told ``proven=True`` when the grasps
    carry the ``proven`` mark (every triple is exactly known force closure), so an
    oracle-gated metric need not decide closure again; it is not a user option.

    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> ranked = rank_grasps(fans, enumerate_grasps(fans), "triangle-area")
    >>> best = top_k(ranked.scores, 2)
    >>> ranked.triples[best].tolist(), ranked.scores[best].tolist()
    ([[0, 3, 8], [0, 4, 8]], [6.0, 6.0])
    """
    need(fans, Fans, "fans", "rank_grasps")
    need(grasps, Grasps, "grasps", "rank_grasps")
    if metric is None:
        rank = default_config()["rank"]
        metric = rank.get("metric") or rank["metrics"]
    return grasps.replace(scores=score_grasps(fans, grasps, resolve_metrics(metric, options)))


def resolve_metrics(
    metric: str | Mapping[str, float], options: Mapping[str, Mapping[str, Any]] | None = None
) -> tuple[Metric, ...]:
    """A metric name or ``{name: weight}`` with per-metric options, as the ranking's
    :class:`~fcgrasp.plan.Metric` list (what a run plan holds): weights and options checked.

    >>> [(m.name, m.weight) for m in resolve_metrics({"epsilon": 1, "triangle-area": 0.5})]
    [('epsilon', 1.0), ('triangle-area', 0.5)]
    >>> try:
    ...     resolve_metrics({"epsilon": float("inf")})
    ... except ConfigError as exc:
    ...     print(exc)
    rank.metrics.epsilon: expected a finite number, got float inf
    """
    from pydantic import ValidationError

    from .options import format_validation_error

    weights = {metric: 1.0} if isinstance(metric, str) else dict(metric)
    try:
        weights = _weights_adapter().validate_python(weights)
    except ValidationError as exc:
        msg = format_validation_error(exc, weights, source="", prefix="rank.metrics")
        raise ConfigError(msg.removeprefix(": ")) from None
    return tuple(
        metric_of(name, weight, dict((options or {}).get(name, {})))
        for name, weight in weights.items()
    )


def score_grasps(fans: Fans, grasps: Grasps, metrics: Sequence[Metric]) -> np.ndarray:
    """(K,) float64: the weighted sum of ``metrics`` (checked options) over ``grasps``.

    A metric with a keyword parameter ``proven`` is told ``proven=True`` when the grasps
    carry the ``proven`` mark; one declaring :data:`METRIC_CONTEXT` keywords gets them.

    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> grasps = enumerate_grasps(fans)
    >>> s = score_grasps(fans, grasps, resolve_metrics({"triangle-area": 2.0}))
    >>> area = rank_grasps(fans, grasps, "triangle-area").scores
    >>> s[:3].tolist(), s.tolist() == (2 * area).tolist()
    ([4.0, 4.0, 8.0], True)
    """
    total = np.zeros(len(grasps))
    for m in metrics:
        opts = dict(m.options)
        if grasps.proven and "proven" in inspect.signature(m.impl.impl).parameters:
            opts["proven"] = True
        opts.update(_metric_context(m.impl.impl, m.name, fans, grasps, opts))
        s = m.impl.impl(fans, grasps.triples, **opts)
        total += m.weight * checked_array(m.impl, s, np.float64, len(grasps))
    return total


def checked_array(reg: Any, value: Any, dtype: type, k: int) -> np.ndarray:
    """``value`` as a (k,) array of ``dtype``, or a PluginError naming the implementation."""
    try:
        out = np.asarray(value)
        if dtype is np.bool_ and out.dtype != np.bool_:
            if out.dtype.kind not in "iu" or not np.isin(out, (0, 1)).all():
                raise TypeError(f"{out.dtype} values")
        out = out.astype(dtype)
    except (TypeError, ValueError) as exc:
        raise bad_result(reg, f"returned {type(value).__name__} ({exc}), not an array") from None
    if out.shape != (k,):
        raise bad_result(reg, f"returned shape {out.shape}, expected ({k},)")
    return out


def _metric_context(
    impl: Callable[..., Any], name: str, fans: Fans, grasps: Grasps, options: Mapping[str, Any]
) -> dict[str, Any]:
    """The context keywords ``impl`` declares (METRIC_CONTEXT), to pass beside its options."""
    for key in METRIC_CONTEXT:
        if key in options:
            raise ConfigError(
                f"rank.options.{name}.{key}: not an option; the ranking passes it to the metric"
            )
    params = inspect.signature(impl).parameters
    ctx: dict[str, Any] = {}
    if "grasps" in params:
        ctx["grasps"] = grasps
    if "contacts" in params:
        ctx["contacts"] = fans.contacts
    return ctx


def top_k(scores: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k highest scores, best first; ties keep the lower index first.

    Selects with ``partition`` (O(K)) and sorts only the selected k, however many scores
    tie at the threshold. NaN scores rank last, tied with -inf.

    >>> top_k([0.2, 0.5, 0.2, float("nan"), 0.9], 4).tolist()
    [4, 1, 0, 2]
    """
    scores = np.asarray(scores, dtype=np.float64)
    k = max(0, min(int(k), len(scores)))
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    neg = np.where(np.isnan(scores), np.inf, -scores)
    if k < len(scores):
        kth = np.partition(neg, k - 1)[k - 1]
        better = np.flatnonzero(neg < kth)
        tied = np.flatnonzero(neg == kth)[: k - len(better)]  # the lowest indices among ties
        cand = np.concatenate([better, tied])
    else:
        cand = np.arange(len(scores))
    order = np.argsort(neg[cand], kind="stable")
    return cand[order].astype(np.int64)


def __getattr__(name: str) -> object:
    # the log's writer imports mcap, which a plugin that writes no log never needs
    if name == "RunLogWriter":
        from .runlog import RunLogWriter

        return RunLogWriter
    raise AttributeError(f"module 'fcgrasp.api' has no attribute {name!r}")
