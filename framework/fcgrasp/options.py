"""Options declared once: the config sections and every implementation's options as types.

The sections of a pipeline config are pydantic models (:class:`PipelineConfig`); every
registered implementation's options are a model derived from its signature
(:func:`options_model`), so a third-party plugin declares its options with a plain function
``def metric(fans, triples, scale: float = 1.0)``. The checks, the messages
(``FILE: section.key: ...``), what ``fcgrasp validate`` covers and the JSON Schema stored in
the run log (:func:`config_json_schema`) all come from these declarations.

Defaults live in ``configs/default.yaml`` only: the section models require every field that
file gives, and a user's config is checked after it is merged with that default.

Plugin authors may annotate options with the types below (``Positive``, ``Vec2``, ...): a
plain ``float`` / ``int`` / ``str`` / ``bool`` annotation is checked strictly too (a YAML
string ``"2"`` is not a number; ``1.0`` is not an integer).
"""

from __future__ import annotations

import functools
import inspect
import math
import typing
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    TypeAdapter,
    ValidationError,
    create_model,
    model_validator,
)
from pydantic.fields import FieldInfo

from .errors import ConfigError, InputError
from .plugins import registry
from .types import Friction

__all__ = [
    "Finite",
    "Positive",
    "NonNegative",
    "PositiveInt",
    "NonNegativeInt",
    "Vec2",
    "Vec3",
    "TesterName",
    "Weights",
    "Corners",
    "checked",
    "PipelineConfig",
    "options_model",
    "validate_options",
    "validate_sections",
    "config_json_schema",
    "format_validation_error",
]


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as Python values (the Python API may pass them)."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


_Plain = BeforeValidator(_plain)

# -------------------------------------------------------------------- types for options
Finite = Annotated[float, _Plain, Strict(), Field(allow_inf_nan=False)]
"""A finite number (an integer is accepted, a string is not)."""
Positive = Annotated[float, _Plain, Strict(), Field(gt=0, allow_inf_nan=False)]
"""A finite number > 0."""
NonNegative = Annotated[float, _Plain, Strict(), Field(ge=0, allow_inf_nan=False)]
"""A finite number >= 0."""
PositiveInt = Annotated[int, _Plain, Strict(), Field(gt=0)]
NonNegativeInt = Annotated[int, _Plain, Strict(), Field(ge=0)]
Vec2 = Annotated[tuple[Finite, Finite], _Plain]
"""A point or direction ``[x, y]`` of finite numbers."""
Vec3 = Annotated[tuple[Finite, Finite, Finite], _Plain]
"""A point or direction ``[x, y, z]`` of finite numbers."""


def _registered(kind: str, what: str) -> Callable[[str], str]:
    def check(name: str) -> str:
        reg = registry(kind)
        if name not in reg:
            raise ValueError(f"unknown {what} {name!r} (available: {', '.join(sorted(reg))})")
        return name

    return check


Corners = Literal["none", "bisector"]
"""A contact sampler's corner policy (``fcgrasp.polygon.CORNER_POLICIES``)."""

TesterName = Annotated[str, Strict(), AfterValidator(_registered("testers", "tester"))]
"""The name of a registered single-query tester."""

_Name = Annotated[str, Strict(), Field(min_length=1)]
_Count = Annotated[int, _Plain, Strict(), Field(ge=3)]


def _friction(v: Any) -> Any:
    try:
        Friction.parse(v)
    except InputError as exc:
        raise ValueError(str(exc).removeprefix("friction: ")) from None
    return v


def _weights(v: dict[str, float]) -> dict[str, float]:
    if not v:
        raise ValueError("at least one metric is needed")
    if all(w == 0 for w in v.values()):
        raise ValueError("every weight is 0: at least one must be non-zero")
    return v


# ------------------------------------------------------------------------ config sections
class _Options(BaseModel):
    """A section whose other keys are the chosen implementation's options."""

    model_config = ConfigDict(extra="allow")


class _Closed(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ObjectSection(_Options):
    type: _Name = Field(description="a registered shape; other keys are its parameters")


class ContactsSection(_Options):
    sampler: _Name = Field(description="a registered contact sampler")
    count: _Count = Field(description="number of contacts (>= 3)")
    seed: NonNegativeInt | None = Field(description="seed of the sampler's random numbers")


class FansSection(_Options):
    builder: _Name = Field(description="a registered fan builder")
    friction: Annotated[Any, AfterValidator(_friction)] = Field(
        description='mu = tan(alpha): a positive number, an exact ratio "p/q", or the '
        'half-angle alpha in degrees, "10deg" or {degrees: 10}'
    )


class ClosureSection(_Options):
    enumerator: _Name = Field(description="a registered closure enumerator")


Weights = Annotated[dict[str, Finite], AfterValidator(_weights)]
"""Metric weights ``{name: weight}``: finite, at least one non-zero."""


class RankSection(_Closed):
    metric: _Name | None = Field(None, description="one registered metric")
    metrics: Weights | None = Field(None, description="a weighted sum: {metric: weight}")
    top: NonNegativeInt = Field(description="how many best grasps the result lists")
    keep: Literal["all", "top"] = Field(
        description="all: every grasp and score; top: chunk by chunk, only the top best"
    )
    chunk: PositiveInt = Field(description="grasps per chunk with keep: top")
    options: dict[str, dict[str, Any]] = Field(
        description="per-metric options: {metric: {option: value}}"
    )

    @model_validator(mode="after")
    def _one_spec(self) -> RankSection:
        if (self.metric is None) == (self.metrics is None):
            raise ValueError("give exactly one of 'metric' or 'metrics'")
        return self


class LogSection(_Closed):
    output: Annotated[str, Strict()] | None = Field(description="MCAP log path, or null")
    force: Annotated[bool, Strict()] = Field(description="overwrite an existing log file")
    picture: Annotated[bool, Strict()] = Field(
        description="draw the /foxglove/picture PNG at the run's end"
    )


class BatchSection(_Closed):
    """``fcgrasp batch`` settings (docs/batch.md); its flags and ``run_batch``'s arguments
    win over them."""

    objects: list[Annotated[str, Strict()]] = Field(
        description="object files: globs, files or folders"
    )
    out: Annotated[str, Strict()] | None = Field(description="output folder")
    executor: _Name = Field(description="a registered executor")
    workers: PositiveInt | None = Field(description="jobs at once (null: the executor's own)")
    timeout: Positive | None = Field(description="seconds per object (null: no limit)")
    max_file_mb: Positive = Field(description="larger files fail their row")
    force: Annotated[bool, Strict()] = Field(description="rerun ok objects")
    address: Annotated[str, Strict()] | None = Field(description="Ray cluster address")
    options: dict[str, Any] = Field(description="the executor's options")


class PipelineConfig(_Closed):
    """A resolved pipeline config (``configs/default.yaml`` merged with a user's file)."""

    name: Annotated[str, Strict()]
    plugins: list[Annotated[str, Strict()]] = Field(description="plugin modules to import")
    object: ObjectSection
    contacts: ContactsSection
    fans: FansSection
    closure: ClosureSection
    rank: RankSection
    log: LogSection
    batch: BatchSection


SECTIONS = ("object", "contacts", "fans", "closure", "rank", "log", "batch")


@functools.lru_cache(maxsize=1)
def config_json_schema() -> dict[str, Any]:
    """The JSON Schema of a resolved config (what ``/fcgrasp/run`` stores as ``config``)."""
    return PipelineConfig.model_json_schema()


# -------------------------------------------------------------------------- error messages
def _path(loc: tuple[Any, ...], data: Any, missing: bool) -> str:
    """The parts of a pydantic error location that index into ``data``, as ``a.b[2]`` (drops
    the tags pydantic adds for union members and validators)."""
    out = ""
    at = data
    for i, part in enumerate(loc):
        if isinstance(at, Mapping) and part in at:
            out += f".{part}"
            at = at[part]
        elif isinstance(part, int) and isinstance(at, list | tuple) and 0 <= part < len(at):
            out += f"[{part}]"
            at = at[part]
        elif missing and i == len(loc) - 1 and not isinstance(part, int):
            out += f".{part}"
    return out.lstrip(".")


def _yaml_number_hint(value: Any, want_int: bool) -> str:
    if not isinstance(value, str):
        return ""
    try:
        f = float(value)
    except ValueError:
        return ""
    if not math.isfinite(f):
        return ""
    if want_int and f.is_integer():
        fix = f"write {int(f)}"
    else:
        fix = "write it with a dot and a signed exponent (1.0e+9) or as plain digits"
    return f" (YAML reads {value!r} as a string, not a number: {fix})"


def _literal_values(err: Mapping[str, Any]) -> list[str]:
    expected = str((err.get("ctx") or {}).get("expected", ""))
    return [v.strip().strip("'") for v in expected.replace(" or ", ",").split(",") if v.strip()]


def _describe(err: Mapping[str, Any]) -> str:
    kind, msg, value = err["type"], str(err["msg"]), err.get("input")
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix) :]
    if kind == "missing":
        return "too few items" if isinstance(err["loc"][-1], int) else "missing (required)"
    if kind == "extra_forbidden":
        return "unknown key"
    hint = ""
    if kind in ("int_type", "int_parsing", "int_from_float"):
        msg = "expected an integer"
        hint = _yaml_number_hint(value, True)
    elif kind in ("float_type", "float_parsing"):
        msg = "expected a number"
        hint = _yaml_number_hint(value, False)
    elif kind == "finite_number":
        msg = "expected a finite number"
    elif kind in ("string_type", "bool_type", "dict_type", "list_type", "tuple_type"):
        msg = (
            "expected "
            + {
                "string_type": "a string",
                "bool_type": "true/false",
                "dict_type": "a mapping",
                "list_type": "a list",
                "tuple_type": "a list",
            }[kind]
        )
    ctx = err.get("ctx") or {}
    bounds = {"greater_than": "gt", "greater_than_equal": "ge", "less_than": "lt"}
    bounds["less_than_equal"] = "le"
    if kind in bounds:
        op = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}[bounds[kind]]
        msg = f"must be {op} {ctx.get(bounds[kind])}"
    elif kind in ("model_type", "model_attributes_type"):
        msg = "expected a mapping"
    elif kind == "literal_error":
        msg = "expected one of " + ", ".join(str(e) for e in _literal_values(err))
    got = "" if kind.startswith("value_error") else f", got {type(value).__name__} {value!r}"
    return f"{msg}{got}{hint}"


_MISMATCH = ("_type", "literal_error", "_parsing", "is_instance_of")


def format_validation_error(
    exc: ValidationError, data: Any, *, source: str, prefix: str = "", known: Any = None
) -> str:
    """One line: ``SOURCE: PREFIX.FIELD: what is wrong, got ...`` for the first error.

    >>> from pydantic import TypeAdapter, ValidationError
    >>> try:
    ...     TypeAdapter(Positive).validate_python(-2)
    ... except ValidationError as exc:
    ...     print(format_validation_error(exc, -2, source="my.yaml", prefix="contacts.count"))
    my.yaml: contacts.count: must be > 0, got int -2
    """
    errs = exc.errors(include_url=False)
    err = errs[0]
    field = _path(tuple(err["loc"]), data, err["type"] == "missing")
    full = ".".join(p for p in (prefix, field) if p).replace(".[", "[")
    # the members of a union each report on the same field: one message for them all
    same = [e for e in errs if _path(tuple(e["loc"]), data, e["type"] == "missing") == field]
    fit = [e for e in same if not e["type"].endswith(_MISMATCH)]  # the member of its type
    if len(same) > 1 and len(fit) == 1:
        err, same = fit[0], fit
    if len(same) > 1 and all(e.get("input") is err.get("input") for e in same):
        wants = dict.fromkeys(_describe(e).split(", got ")[0] for e in same)
        what = " or ".join(w.removeprefix("expected ") if i else w for i, w in enumerate(wants))
        value = err.get("input")
        what += f", got {type(value).__name__} {value!r}"
    else:
        what = _describe(err)
    if err["type"] == "extra_forbidden" and known:
        what += f" (known: {', '.join(sorted(known))})"
    paths = {_path(tuple(e["loc"]), data, e["type"] == "missing") for e in errs}
    others = [p for p in paths if not (p.startswith(field) or field.startswith(p))]
    more = f" (and {len(others)} more)" if others else ""
    return f"{source}: {full or 'config'}: {what}{more}".replace("\n", " ")


def validate_sections(data: Mapping[str, Any], source: str) -> PipelineConfig:
    """Check a merged config mapping against :class:`PipelineConfig` (ConfigError).

    >>> from fcgrasp.config import default_config
    >>> cfg = default_config()
    >>> validate_sections({**cfg, "contacts": {**cfg["contacts"], "count": 2}}, "my.yaml")
    Traceback (most recent call last):
    fcgrasp.errors.ConfigError: my.yaml: contacts.count: must be >= 3, got int 2
    """
    try:
        return PipelineConfig.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        known = None
        if err["type"] == "extra_forbidden":
            loc = tuple(err["loc"])
            model: Any = PipelineConfig
            for part in loc[:-1]:
                model = typing.get_type_hints(model).get(part, None)
            known = list(getattr(model, "model_fields", {}) or PipelineConfig.model_fields)
        raise ConfigError(format_validation_error(exc, data, source=source, known=known)) from None


def validate_batch(data: Mapping[str, Any], source: str) -> BatchSection:
    """Check batch settings (the config's ``batch:`` with the arguments given over it)."""
    try:
        return BatchSection.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(
            format_validation_error(exc, data, source=source, prefix="batch")
        ) from None


# ------------------------------------------------------------------ implementation options
_STRICT_SCALARS = (bool, int, float, str)


def _strict(tp: Any) -> Any:
    """A plain scalar annotation (or ``X | None`` of them) made strict."""
    if tp in _STRICT_SCALARS:
        return Annotated[tp, _Plain, Strict()]
    origin = typing.get_origin(tp)
    if origin is typing.Union or type(tp).__name__ == "UnionType":
        return typing.Union[tuple(_strict(a) for a in typing.get_args(tp))]  # noqa: UP007
    return tp


def _annotation(fn: Callable[..., Any], param: inspect.Parameter, hints: dict[str, Any]) -> Any:
    tp = hints.get(param.name, param.annotation)
    if tp is inspect.Parameter.empty:
        return Any
    if isinstance(tp, str):  # an annotation that did not resolve (e.g. under TYPE_CHECKING)
        try:
            tp = eval(tp, getattr(fn, "__globals__", {}))  # noqa: S307 - the plugin's own names
        except Exception:
            return Any
    tp = _strict(tp)
    try:
        TypeAdapter(tp, config=ConfigDict(arbitrary_types_allowed=True))
    except Exception:  # a type pydantic cannot check: accept any value
        return Any
    return tp


@functools.cache
def options_model(fn: Callable[..., Any], skip: int) -> type[BaseModel]:
    """The options of implementation ``fn``: its parameters after the ``skip`` positional
    ones the host passes (shape, count, seed; contacts, friction; fans; fans, triples).

    Each option's type is its annotation (Any when unannotated) and its default the
    signature's; ``**kwargs`` allows other options unchecked.
    """
    sig = inspect.signature(fn)
    try:
        hints = typing.get_type_hints(fn, include_extras=True)
    except Exception:
        hints = {}
    params = list(sig.parameters.values())
    fields: dict[str, Any] = {}
    extra = "forbid"
    for p in params[skip:]:
        if p.kind is p.VAR_KEYWORD:
            extra = "allow"
        if p.kind not in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD):
            continue
        default = ... if p.default is inspect.Parameter.empty else p.default
        fields[p.name] = (_annotation(fn, p, hints), FieldInfo(default=default))
    name = (
        getattr(fn, "__qualname__", "options").replace(".", "_").replace("<", "").replace(">", "")
    )
    return create_model(  # type: ignore[call-overload,no-any-return]
        f"{name}_options",
        __config__=ConfigDict(extra=extra, arbitrary_types_allowed=True),
        **fields,
    )


def validate_options(
    fn: Callable[..., Any],
    skip: int,
    options: Mapping[str, Any],
    field: str,
    name: str,
    *,
    source: str | None = None,
) -> dict[str, Any]:
    """``options`` checked against ``fn``'s option model: the validated values of the given
    keys (defaults are left to the function). ConfigError ``SOURCE: FIELD.KEY: ...``.

    >>> def sampler(shape, count: Positive = 10, seed: int = 0):
    ...     return count
    >>> validate_options(sampler, 1, {"count": 12}, "contacts", "mine")
    {'count': 12.0}
    >>> validate_options(sampler, 1, {"cont": 12}, "contacts", "mine", source="my.yaml")
    Traceback (most recent call last):
    fcgrasp.errors.ConfigError: my.yaml: contacts.cont: unknown option of 'mine' (accepted: ...)
    """
    model = options_model(fn, skip)
    where = f"{source}: " if source else ""
    if model.model_config.get("extra") == "forbid":
        accepted = list(model.model_fields)
        for key in options:
            if key not in accepted:
                raise ConfigError(
                    f"{where}{field}.{key}: unknown option of {name!r} "
                    f"(accepted: {', '.join(accepted) or 'none'})"
                )
    try:
        m = model.model_validate(dict(options))
    except ValidationError as exc:
        msg = format_validation_error(exc, dict(options), source=source or "", prefix=field)
        raise ConfigError(msg if source else msg.removeprefix(": ")) from None
    out = {k: getattr(m, k) for k in m.model_fields_set if k in model.model_fields}
    out.update({k: options[k] for k in (m.model_extra or {})})
    return out


def checked(section: str, skip: int = 0) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate an implementation so that direct Python calls check its options too, against
    the same model the pipeline uses (``section`` names them in messages; the first
    ``skip`` parameters are not checked).

    >>> @checked("rank")
    ... def area(fans, triples, scale: Positive = 1.0):
    ...     return scale
    >>> area(None, None, scale=2)
    2.0
    >>> area(None, None, scale=-1)
    Traceback (most recent call last):
    fcgrasp.errors.ConfigError: rank.scale: must be > 0, got int -1
    """

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        sig = inspect.signature(fn)
        names = list(sig.parameters)

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            bound = sig.bind(*args, **kwargs)
            given = {
                k: v
                for k, v in bound.arguments.items()
                if names.index(k) >= skip
                and sig.parameters[k].kind is not sig.parameters[k].VAR_KEYWORD
            }
            bound.arguments.update(validate_options(fn, skip, given, section, fn.__name__))
            return fn(*bound.args, **bound.kwargs)

        return wrapper

    return deco
