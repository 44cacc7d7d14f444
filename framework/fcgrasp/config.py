"""Pipeline configurations: YAML files validated into one resolved mapping.

A config has the sections below; every section is optional and falls back to the embedded
default (``fcgrasp/configs/default.yaml``). Keys other than the ones named here are passed
as options to the chosen implementation, which rejects the ones it does not accept.

    name: default                          # names the run (and its log file)
    object:   {type: ellipse, ...params}   # a registered shape and its parameters
    contacts: {sampler: uniform, count: 200, seed: 0, ...options}
    fans:     {builder: coulomb, friction: "1120/6351", ...options}
    closure:  {enumerator: findfg, ...options}
    rank:     {metric: NAME | metrics: {NAME: weight}, top: 10, options: {NAME: {...}},
               keep: all | top, chunk: 1048576}
    log:      {output: PATH | null, force: false}
    plugins:  [module.name, ...]           # extra plugin modules to import

A relative ``object.file`` in a config file is relative to that file's directory, and a
module named under ``plugins:`` is looked for in that directory first (``load_config``
imports and registers the modules a file names).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError, read_input_file
from .plugins import load_plugin_modules

__all__ = ["load_config", "resolve_config", "default_config", "packaged_config_path"]

# section -> (keys with their types; whether other keys are implementation options)
_SCHEMA: dict[str, tuple[dict[str, tuple[type, ...]], bool]] = {
    "object": ({"type": (str,)}, True),
    "contacts": ({"sampler": (str,), "count": (int,), "seed": (int, type(None))}, True),
    "fans": ({"builder": (str,), "friction": (str, int, float)}, True),
    "closure": ({"enumerator": (str,)}, True),
    "rank": (
        {
            "metric": (str,),
            "metrics": (dict,),
            "top": (int,),
            "keep": (str,),
            "chunk": (int,),
            "options": (dict,),
        },
        False,
    ),
    "log": ({"output": (str, type(None)), "force": (bool,)}, False),
}
_TOP = {"name": (str,), "plugins": (list,), **{k: (dict,) for k in _SCHEMA}}
_TYPE_NAMES = {
    str: "a string",
    int: "an integer",
    float: "a number",
    bool: "true/false",
    dict: "a mapping",
    list: "a list",
    type(None): "null",
}


def packaged_config_path(name: str = "default.yaml") -> Path:
    """Path of a config shipped inside the fcgrasp package (``default.yaml``, ``gallery/...``)."""
    return Path(str(resources.files("fcgrasp.configs").joinpath(name)))


def _read_yaml(path: Path) -> Any:
    text = read_input_file(path, "config file", error=ConfigError)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}".replace("\n", " ")) from None


def default_config() -> dict[str, Any]:
    """The embedded default config, resolved."""
    return resolve_config(_read_yaml(packaged_config_path()), source="default.yaml", base=None)


def _type_ok(value: Any, types: tuple[type, ...]) -> bool:
    if isinstance(value, bool) and bool not in types:
        return False
    if float in types and isinstance(value, int):
        return True
    return isinstance(value, types)


def _expect(value: Any, types: tuple[type, ...], where: str) -> None:
    if not _type_ok(value, types):
        want = " or ".join(_TYPE_NAMES.get(t, t.__name__) for t in types)
        raise ConfigError(f"{where}: expected {want}, got {type(value).__name__} {value!r}")


def resolve_config(
    data: Any,
    source: str = "<config>",
    base: Mapping[str, Any] | None = ...,  # type: ignore[assignment]
) -> dict[str, Any]:
    """Validate a config mapping and fill missing sections from ``base``.

    ``base`` defaults to the embedded default config; pass None to validate on its own.
    Raises ConfigError naming ``source`` and the field.
    """
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a config must be a mapping, got {type(data).__name__}")
    for key, value in data.items():
        if key not in _TOP:
            raise ConfigError(f"{source}: unknown key {key!r} (known: {', '.join(sorted(_TOP))})")
        _expect(value, _TOP[key], f"{source}: {key}")
    for section, (fields, open_options) in _SCHEMA.items():
        for key, value in (data.get(section) or {}).items():
            if not isinstance(key, str):
                raise ConfigError(f"{source}: {section}: keys must be strings, got {key!r}")
            if key in fields:
                _expect(value, fields[key], f"{source}: {section}.{key}")
            elif not open_options:
                raise ConfigError(
                    f"{source}: {section}.{key}: unknown key (known: {', '.join(sorted(fields))})"
                )
    for i, mod in enumerate(data.get("plugins") or []):
        _expect(mod, (str,), f"{source}: plugins[{i}]")
    rank = data.get("rank") or {}
    if "metric" in rank and "metrics" in rank:
        raise ConfigError(f"{source}: rank: give either 'metric' or 'metrics', not both")
    for name, w in (rank.get("metrics") or {}).items():
        _expect(w, (float,), f"{source}: rank.metrics.{name}")
    if "count" in (data.get("contacts") or {}) and data["contacts"]["count"] < 3:
        raise ConfigError(f"{source}: contacts.count: need at least 3 contacts")
    if "top" in rank and rank["top"] < 0:
        raise ConfigError(f"{source}: rank.top: must be >= 0")
    if rank.get("keep", "all") not in ("all", "top"):
        raise ConfigError(f"{source}: rank.keep: expected 'all' or 'top', got {rank['keep']!r}")
    if "chunk" in rank and rank["chunk"] < 1:
        raise ConfigError(f"{source}: rank.chunk: must be >= 1")

    if base is ...:
        base = default_config()
    out: dict[str, Any] = copy.deepcopy(dict(base)) if base else {}
    for key, value in data.items():
        if key in _SCHEMA and key in out and key not in ("object",):
            merged = dict(out[key])
            if key == "rank" and ("metric" in value or "metrics" in value):
                merged.pop("metric", None)
                merged.pop("metrics", None)
            if key == "closure" and "enumerator" in value:
                merged = {}  # options of another enumerator do not carry over
            if (
                key == "contacts"
                and "sampler" in value
                and value["sampler"] != merged.get("sampler")
            ):
                merged = {k: v for k, v in merged.items() if k in ("count", "seed")}
            merged.update(value)
            out[key] = merged
        else:
            out[key] = copy.deepcopy(value)
    out.setdefault("name", "run")
    out.setdefault("plugins", [])
    return out


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Read and validate a YAML config file (None: the embedded default)."""
    if path is None:
        return default_config()
    p = Path(path)
    data = _read_yaml(p)
    cfg = resolve_config(data, source=str(p))
    if not (isinstance(data, Mapping) and "name" in data):
        cfg["name"] = p.stem
    obj = cfg["object"]
    if isinstance(obj.get("file"), str) and not Path(obj["file"]).expanduser().is_absolute():
        obj["file"] = str(p.parent / obj["file"])  # relative to the config file
    # plugins: modules next to the config file first; errors name the file
    load_plugin_modules(cfg["plugins"], folder=p.parent, source=str(p))
    return cfg
