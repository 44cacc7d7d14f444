"""The plugin manager and the name registries built from the ``register_*`` hooks."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import pluggy

from . import hookspecs
from .errors import PluginError

__all__ = ["Registered", "get_plugin_manager", "load_plugin_modules", "registry", "REGISTRIES"]

# registry name -> the hook that fills it
REGISTRIES = {
    "shapes": "register_shapes",
    "samplers": "register_samplers",
    "fan_builders": "register_fan_builders",
    "enumerators": "register_enumerators",
    "testers": "register_testers",
    "metrics": "register_metrics",
}


@dataclass(frozen=True)
class Registered:
    """One named implementation: what provides it and where it comes from."""

    name: str
    impl: Callable[..., Any]
    plugin: str
    distribution: str | None
    description: str = ""


_pm: pluggy.PluginManager | None = None
_cache: dict[str, dict[str, Registered]] = {}


def get_plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, with every ``fcgrasp`` entry point loaded."""
    global _pm
    if _pm is None:
        pm = pluggy.PluginManager("fcgrasp")
        pm.add_hookspecs(hookspecs)
        try:
            pm.load_setuptools_entrypoints("fcgrasp")
        except Exception as exc:  # a broken third-party plugin: say which
            raise PluginError(f"loading fcgrasp entry-point plugins failed: {exc}") from exc
        _pm = pm
    return _pm


def load_plugin_modules(names: Iterable[str]) -> None:
    """Import and register modules named under ``plugins:`` (already registered: no-op)."""
    pm = get_plugin_manager()
    for name in names:
        if pm.get_plugin(name) is not None:
            continue
        try:
            module = importlib.import_module(name)
        except ImportError as exc:
            raise PluginError(f"plugins: cannot import module {name!r}: {exc}") from exc
        if pm.is_registered(module):
            continue
        pm.register(module, name=name)
        _cache.clear()


def _distributions(pm: pluggy.PluginManager) -> dict[int, str]:
    return {
        id(plugin): f"{dist.project_name} {dist.version}"
        for plugin, dist in pm.list_plugin_distinfo()
    }


def registry(kind: str) -> dict[str, Registered]:
    """All implementations registered for ``kind`` (a key of :data:`REGISTRIES`), by name."""
    if kind in _cache:
        return _cache[kind]
    pm = get_plugin_manager()
    hook = getattr(pm.hook, REGISTRIES[kind])
    dists = _distributions(pm)
    found: dict[str, Registered] = {}
    for impl in hook.get_hookimpls():  # registration order

        def register(
            name: str, fn: Callable[..., Any], description: str = "", _impl: Any = impl
        ) -> None:
            if not isinstance(name, str) or not name:
                raise PluginError(f"plugin {_impl.plugin_name!r} registered an invalid name")
            if name in found:
                raise PluginError(
                    f"{kind} name {name!r} is registered by both plugin "
                    f"{found[name].plugin!r} and plugin {_impl.plugin_name!r}"
                )
            doc = description or " ".join((fn.__doc__ or "").strip().split("\n\n")[0].split())
            found[name] = Registered(name, fn, _impl.plugin_name, dists.get(id(_impl.plugin)), doc)

        impl.function(register=register)
    _cache[kind] = found
    return found


def lookup(kind: str, name: str, field: str, source: str | None = None) -> Registered:
    """The implementation ``name`` of ``kind``, or a PluginError listing the available names
    (prefixed with ``source``, the config file, when given)."""
    reg = registry(kind)
    if name not in reg:
        avail = ", ".join(sorted(reg)) or "none"
        where = f"{source}: " if source else ""
        raise PluginError(
            f"{where}{field}: unknown {kind[:-1].replace('_', ' ')} {name!r} (available: {avail})"
        )
    return reg[name]


def reset() -> None:
    """Forget the plugin manager and caches (tests use this after installing plugins)."""
    global _pm
    _pm = None
    _cache.clear()
