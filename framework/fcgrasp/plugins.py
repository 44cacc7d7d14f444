"""The plugin manager and the name registries built from the ``register_*`` hooks.

One broken plugin never takes the others down. An entry point that fails to import, a
plugin with a hook implementation whose arguments the hook does not have, a function
marked ``@hookimpl`` under a name that is not a hook (``register_metric``), a
``register_*`` hook that raises, and a name two plugins register are each kept as one
line naming the plugin (:func:`problems`; ``fcgrasp plugins`` lists them, every other
command prints them as warnings). Only what they concern is lost: the broken plugin, or
the clashing name, which is then an error when a config asks for it.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import os
import sys
from collections.abc import Callable, Container, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pluggy

from . import hookspecs
from .errors import PluginError
from .events import Run
from .plan import Registered, describe

__all__ = [
    "Registered",
    "Outcome",
    "get_plugin_manager",
    "load_plugin_modules",
    "lookup",
    "problems",
    "register_plugin",
    "registry",
    "REGISTRIES",
]

# registry name -> the hook that fills it
REGISTRIES = {
    "shapes": "register_shapes",
    "samplers": "register_samplers",
    "fan_builders": "register_fan_builders",
    "enumerators": "register_enumerators",
    "testers": "register_testers",
    "metrics": "register_metrics",
    "executors": "register_executors",
}

_HOOKS = {
    name: fn
    for name, fn in vars(hookspecs).items()
    if callable(fn) and getattr(fn, "fcgrasp_spec", None) is not None
}


_pm: pluggy.PluginManager | None = None
_dists: dict[int, str] = {}  # id(plugin object) -> "distribution version"
_cache: dict[str, dict[str, Registered]] = {}
_clashes: dict[str, dict[str, str]] = {}  # registry -> name -> the clash message
_problems: dict[tuple[str, str], str] = {}  # (plugin, where) -> one-line message


def _report_problem(plugin: str, where: str, exc: BaseException | str) -> None:
    """Keep a plugin's failure (``where``: the hook or step) for :func:`problems`."""
    if isinstance(exc, str):
        msg = exc
    elif isinstance(exc, PluginError):
        msg = str(exc)
    else:
        obj = _pm.get_plugin(plugin) if _pm is not None else None
        who = describe(plugin, _dists.get(id(obj)) if obj is not None else None)
        msg = f"{who}: {where} raised {type(exc).__name__}: {exc}"
    _problems[(plugin, where)] = " ".join(msg.split())


def problems() -> list[str]:
    """One line per plugin failure met so far, each naming the plugin.

    >>> problems()
    []
    """
    return [msg for _, msg in sorted(_problems.items())]


def get_plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, with every loadable ``fcgrasp`` entry point.

    >>> pm = get_plugin_manager()
    >>> "builtin_findfg" in {name for name, _ in pm.list_name_plugin()}
    True
    """
    global _pm
    if _pm is None:
        pm = pluggy.PluginManager("fcgrasp")
        pm.add_hookspecs(hookspecs)
        _pm = pm
        _load_entry_points(pm)
    return _pm


def _not_an_interrupt(exc: BaseException) -> None:
    """Raise KeyboardInterrupt if ``exc`` came from one: a Ctrl-C while a compiled extension
    initialises reaches Python as that module's ImportError (pybind11's "initialization
    failed", the interrupt as its cause), which would otherwise be taken for a broken
    plugin and the Ctrl-C lost: the command went on as if it had not been pressed."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            raise KeyboardInterrupt from exc
        seen.add(id(e))
        e = e.__cause__ or e.__context__


def _load_entry_points(pm: pluggy.PluginManager) -> None:
    """Load the ``fcgrasp`` entry points one by one; a failing one is a problem, not fatal."""
    import importlib.metadata  # here, not at import: ``import fcgrasp`` does not read them

    for dist in importlib.metadata.distributions():
        where = None  # "name version", read once per distribution (each read parses METADATA)
        for ep in dist.entry_points:
            if ep.group != "fcgrasp" or pm.get_plugin(ep.name) is not None:
                continue
            if where is None:
                where = f"{dist.metadata['name']} {dist.version}"
            if ep.name in {name for (name, _) in _problems}:
                continue  # the same distribution seen twice on sys.path
            try:
                plugin = ep.load()
            except Exception as exc:
                _not_an_interrupt(exc)
                _report_problem(
                    ep.name,
                    "load",
                    f"{describe(ep.name, where)}: cannot load entry point {ep.value!r}: "
                    f"{type(exc).__name__}: {exc}",
                )
                continue
            try:
                register_plugin(plugin, ep.name, where)
            except PluginError as exc:
                _report_problem(ep.name, "load", exc)


def _signature_problems(plugin: object, name: str, distribution: str | None) -> list[str]:
    """What is wrong with ``plugin``'s hook implementations, one line each (and the hook)."""
    pm = get_plugin_manager()
    found = []
    for attr in dir(plugin):
        opts = pm.parse_hookimpl_opts(plugin, attr)
        if opts is None:
            continue
        hook = opts.get("specname") or attr
        spec = _HOOKS.get(hook)
        who = describe(name, distribution)
        if spec is None:
            if not opts.get("optionalhook"):
                close = difflib.get_close_matches(hook, _HOOKS, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                found.append(f"{who}: {hook!r} is not an fcgrasp hook{hint}")
            continue
        want = list(inspect.signature(spec).parameters)
        try:
            got = list(inspect.signature(getattr(plugin, attr)).parameters)
        except (TypeError, ValueError):
            got = []
        extra = [a for a in got if a not in want]
        if extra:
            found.append(
                f"{who}: {hook}({', '.join(got)}) does not match the hook "
                f"{hook}({', '.join(want)}): no argument {', '.join(map(repr, extra))}"
            )
    return found


def register_plugin(plugin: object, name: str, distribution: str | None = None) -> None:
    """Check and register one plugin object (module, class instance) under ``name``.

    A hook implementation with arguments its hook does not have rejects the whole plugin
    (PluginError, one line naming it); a function marked as a hook under an unknown hook
    name is kept as a problem and the rest of the plugin registered.

    >>> from fcgrasp import hookimpl
    >>> class Doubles:
    ...     @hookimpl
    ...     def register_metrics(self, register):
    ...         register("doubles", lambda fans, triples: [2.0] * len(triples), "all twos")
    >>> register_plugin(Doubles(), "doubles-plugin")
    >>> registry("metrics")["doubles"].plugin
    'doubles-plugin'
    >>> reset()  # forget the plugin again (a fresh manager from the entry points)
    >>> "doubles" in registry("metrics")
    False
    """
    pm = get_plugin_manager()
    issues = _signature_problems(plugin, name, distribution)
    bad = [m for m in issues if "does not match the hook" in m]
    if bad:
        raise PluginError(bad[0])
    for msg in issues:
        _report_problem(name, "hooks", msg)
    try:
        pm.register(plugin, name=name)
    except ValueError as exc:  # already registered under another name, or name taken
        raise PluginError(f"{describe(name, distribution)}: {exc}") from None
    except pluggy.PluginValidationError as exc:
        if pm.get_plugin(name) is plugin:
            pm.unregister(plugin)
        raise PluginError(f"{describe(name, distribution)}: {' '.join(str(exc).split())}") from None
    if distribution:
        _dists[id(plugin)] = distribution
    _cache.clear()
    _clashes.clear()


def load_plugin_modules(
    names: Iterable[str], folder: str | Path | None = None, source: str = "plugins"
) -> None:
    """Import and register modules named under ``plugins:`` (already registered: no-op).

    ``folder`` (the config file's folder) is searched first; ``source`` (the config file)
    starts every message, e.g. ``lab.yaml: plugins[0]: cannot import module 'x': ...``.
    Unlike an entry point, a module a config asks for must load: any problem is an error.

    >>> import sys, tempfile
    >>> from pathlib import Path
    >>> d = tempfile.TemporaryDirectory()
    >>> _ = Path(d.name, "my_metric.py").write_text(
    ...     "from fcgrasp import hookimpl\\n"
    ...     "@hookimpl\\n"
    ...     "def register_metrics(register):\\n"
    ...     "    register('ones', lambda fans, triples: [1.0] * len(triples), 'all ones')\\n"
    ... )
    >>> load_plugin_modules(["my_metric"], folder=d.name)
    >>> registry("metrics")["ones"].description
    'all ones'
    >>> d.cleanup()
    >>> del sys.modules["my_metric"]; reset()  # forget it again
    """
    pm = get_plugin_manager()
    for i, name in enumerate(names):
        field = f"{source}: plugins[{i}]" if source != "plugins" else f"plugins[{i}]"
        if pm.get_plugin(name) is not None:
            continue
        try:
            module = _import(name, folder)
        except Exception as exc:
            _not_an_interrupt(exc)
            raise PluginError(
                f"{field}: cannot import module {name!r}: {type(exc).__name__}: {exc}"
            ) from exc
        if pm.is_registered(module):
            continue
        try:
            register_plugin(module, name)
        except PluginError as exc:
            raise PluginError(f"{field}: {exc}") from None
        unknown = [m for (p, w), m in _problems.items() if p == name and w == "hooks"]
        if unknown:
            pm.unregister(module)
            _problems.pop((name, "hooks"), None)  # an error now, not also a warning
            raise PluginError(f"{field}: {unknown[0]}")


def _import(name: str, folder: str | Path | None) -> Any:
    """Import ``name``, with ``folder`` first on ``sys.path`` if its top package is there."""
    top = name.split(".")[0]
    if folder is not None:
        d = Path(folder).resolve()
        if (d / f"{top}.py").is_file() or (d / top / "__init__.py").is_file():
            sys.path.insert(0, str(d))
            try:
                return importlib.import_module(name)
            finally:
                if sys.path and sys.path[0] == str(d):
                    del sys.path[0]
    return importlib.import_module(name)


def _distribution_of(plugin: object) -> str | None:
    """``"name version"`` of the distribution whose entry point registered ``plugin``."""
    get_plugin_manager()
    return _dists.get(id(plugin))


def registry(kind: str) -> dict[str, Registered]:
    """All implementations registered for ``kind`` (a key of :data:`REGISTRIES`), by name.

    A name two plugins register is left out (it is an error at :func:`lookup`), and a
    plugin whose hook raises, or calls ``register`` wrongly, contributes nothing to this
    registry; both are kept as :func:`problems`.

    >>> sorted(registry("enumerators"))
    ['bruteforce', 'dense-float', 'findfg', 'findfg-no-case-b']
    >>> registry("testers")["exact"].distribution.split()[0]
    'fcgrasp'
    """
    if kind in _cache:
        return _cache[kind]
    found: dict[str, Registered] = {}
    clashes: dict[str, str] = {}
    second: dict[str, str] = {}  # clashing name -> a later plugin registering it
    mine: dict[str, dict[str, Registered]] = {}  # plugin -> what it registered

    def register_for(plugin: str) -> dict[str, Any]:
        """The ``register`` callback one plugin's hook receives (it fills ``mine[plugin]``)."""
        dist = _distribution_of(get_plugin_manager().get_plugin(plugin))
        own = mine.setdefault(plugin, {})

        def register(name: str, fn: Callable[..., Any], description: str = "") -> None:
            who = describe(plugin, dist)
            if not isinstance(name, str) or not name:
                raise PluginError(f"{who}: {REGISTRIES[kind]}: invalid name {name!r}")
            if not callable(fn):
                raise PluginError(
                    f"{who}: {REGISTRIES[kind]}: {name!r} is a {type(fn).__name__}, not a callable"
                )
            if name in own:
                raise PluginError(f"{who}: {REGISTRIES[kind]}: {name!r} registered twice")
            doc = description or " ".join((fn.__doc__ or "").strip().split("\n\n")[0].split())
            own[name] = Registered(name, fn, plugin, dist, str(doc))

        return {"register": register}

    for outcome in _call_contained(REGISTRIES[kind], register_for, order="registration"):
        if outcome.error is not None:
            _report_problem(outcome.plugin, REGISTRIES[kind], outcome.error)
            continue
        for name, reg in mine.get(outcome.plugin, {}).items():
            if name in clashes:
                clashes[name] += f" and plugin {reg.plugin!r}"
                second[name] = reg.plugin
            elif name in found:
                first = found.pop(name)
                clashes[name] = (
                    f"{kind} name {name!r} is registered by both plugin {first.plugin!r} "
                    f"and plugin {reg.plugin!r}"
                )
                second[name] = reg.plugin
            else:
                found[name] = reg
    for name, msg in clashes.items():
        _report_problem(second[name], f"{kind}:{name}", msg)
    _cache[kind] = found
    _clashes[kind] = clashes
    return found


@dataclass(frozen=True)
class Outcome:
    """What one plugin's implementation of a hook gave: its value, or the exception it
    raised (``who`` names the plugin and its distribution, for the message)."""

    plugin: str
    who: str
    value: Any = None
    error: Exception | None = None


def _call_contained(
    hook: str,
    kwargs: Mapping[str, Any] | Callable[[str], Mapping[str, Any]],
    *,
    skip: Container[str] = (),
    order: str = "call",
) -> Iterator[Outcome]:
    """The one way the host calls a hook: every plugin implementing ``hook``, one at a time,
    each through pluggy's own caller for that plugin alone
    (:meth:`pluggy.PluginManager.subset_hook_caller`), so that one that raises is an
    :class:`Outcome` naming it and never keeps the others from being called. The outcomes
    come one by one, each before the next plugin is called (a ``trylast`` logger sees the
    failures recorded before it).

    ``kwargs``: the hook's arguments, or a function of the plugin's name giving them (a
    ``register`` callback of its own); pluggy passes each implementation the ones it takes.
    ``skip``: plugin names not to call. ``order``: ``"call"`` (pluggy's: the last
    registered first, ``tryfirst``/``trylast`` respected) or ``"registration"``.
    """
    pm = get_plugin_manager()
    impls = getattr(pm.hook, hook).get_hookimpls()  # registration order, trylast first
    if order == "call":
        impls = impls[::-1]
    plugins = pm.get_plugins()
    for impl in impls:
        if impl.plugin_name in skip:
            continue
        who = describe(impl.plugin_name, _distribution_of(impl.plugin))
        alone = pm.subset_hook_caller(hook, [p for p in plugins if p is not impl.plugin])
        args = kwargs(impl.plugin_name) if callable(kwargs) else kwargs
        try:
            values = alone(**args)
        except Exception as exc:
            _not_an_interrupt(exc)  # a Ctrl-C inside a plugin stops the command
            yield Outcome(impl.plugin_name, who, error=exc)
            continue
        yield Outcome(impl.plugin_name, who, values[0] if values else None)


class RegistrationFailed(PluginError):
    """A name a config uses is not registered while a plugin's registration hook for that
    kind failed: the broken plugin may be why, so this is a plugin failure of the run (the
    pipeline starts the run's log and fails it), not bad input."""


def registration_problems(kind: str) -> list[str]:
    """The problems of the plugins whose ``register_<kind>`` hook raised or called
    ``register`` wrongly (each contributed nothing to the registry)."""
    hook = REGISTRIES[kind]
    return [msg for (_, where), msg in sorted(_problems.items()) if where == hook]


def lookup(kind: str, name: str, field: str, source: str | None = None) -> Registered:
    """The implementation ``name`` of ``kind``, or a PluginError listing the available names
    (prefixed with ``source``, the config file, when given); a :class:`RegistrationFailed`
    naming the broken plugins when a plugin's ``register_<kind>`` hook failed.

    >>> lookup("enumerators", "findfg", "closure.enumerator").where
    "plugin 'builtin_findfg' (fcgrasp 0.1.0)"
    >>> try:
    ...     lookup("enumerators", "fndfg", "closure.enumerator", source="my.yaml")
    ... except PluginError as exc:
    ...     print(exc)
    my.yaml: closure.enumerator: unknown enumerator 'fndfg' (available: bruteforce, ...)
    """
    reg = registry(kind)
    if name not in reg:
        if name in _clashes.get(kind, {}):
            raise PluginError(f"{field}: {_clashes[kind][name]}")
        avail = ", ".join(sorted(reg)) or "none"
        where = f"{source}: " if source else ""
        msg = f"{where}{field}: unknown {kind[:-1].replace('_', ' ')} {name!r} (available: {avail})"
        broken = registration_problems(kind)
        if broken:
            raise RegistrationFailed(
                f"{msg}; it may be one a broken plugin did not register: {'; '.join(broken)}"
            )
        raise PluginError(msg)
    return reg[name]


def bad_result(reg: Registered, what: str) -> PluginError:
    """The error for an implementation that returned the wrong thing: names its plugin."""
    return PluginError(f"{reg.where}: {reg.name!r} {what}")


def reset() -> None:
    """Forget the plugin manager and caches (tests use this after installing plugins)."""
    global _pm
    _pm = None
    _dists.clear()
    _cache.clear()
    _clashes.clear()
    _problems.clear()


def _files(value: Any) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str | os.PathLike):
        return [str(value)]
    return [str(v) for v in value]


def _call_each(
    run: Run, name: str, /, errors: list[Exception] | None = None, **kwargs: Any
) -> list[str]:
    """Call every implementation of run-event hook ``name`` (:func:`_call_contained`): one
    that raises is recorded in ``run.failures`` (naming its plugin and distribution; the
    exception in ``errors``) and is not called again for this hook in this run, and the
    others are still called. Returns the files they wrote."""
    failed = run.state.setdefault("events.failed", set())
    skip = {plugin for hook, plugin in failed if hook == name}
    files: list[str] = []
    for outcome in _call_contained(name, kwargs, skip=skip):
        if outcome.error is None:
            files += _files(outcome.value)
            continue
        exc = outcome.error
        failed.add((name, outcome.plugin))
        run.failures.append(f"{outcome.who}: {name} raised {type(exc).__name__}: {exc}")
        if errors is not None:
            errors.append(exc)
    return files
