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
    batch:    {objects: [PATTERN, ...], out: DIR, executor: local, workers: N, timeout: S,
               max_file_mb: M, force: false, address: ray://..., options: {...}}
    plugins:  [module.name, ...]           # extra plugin modules to import

A relative ``object.file`` (and a relative ``batch.objects`` pattern) in a config file is
relative to that file's directory, and a module named under ``plugins:`` is looked for in
that directory first (``load_config`` imports and registers the modules a file names).
``batch:`` is read by ``fcgrasp batch`` only (docs/batch.md).
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import ConfigError, read_input_file
from .plugins import load_plugin_modules

if TYPE_CHECKING:
    import yaml

# PyYAML and fcgrasp.options (pydantic) are imported where a config is read or checked, so
# that ``import fcgrasp`` does not pay for them (issue 22)

__all__ = ["load_config", "resolve_config", "default_config", "packaged_config_path"]


def packaged_config_path(name: str = "default.yaml") -> Path:
    """Path of a config shipped inside the fcgrasp package (``default.yaml``, ``gallery/...``).

    >>> path = packaged_config_path()
    >>> path.name, path.is_file()
    ('default.yaml', True)
    """
    return Path(str(resources.files("fcgrasp.configs").joinpath(name)))


def _duplicate_keys(node: yaml.Node, path: str, source: str) -> None:
    """ConfigError for a mapping that repeats a key (YAML would silently keep the last)."""
    import yaml

    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            where = f"{path}.{key}" if path else str(key)
            if key is not None and key in seen:
                raise ConfigError(
                    f"{source}: {where}: duplicate key (lines {seen[key]} and "
                    f"{key_node.start_mark.line + 1}; YAML would silently keep the last)"
                )
            if key is not None:
                seen[key] = key_node.start_mark.line + 1
            _duplicate_keys(value_node, where, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _duplicate_keys(item, f"{path}[{i}]", source)


# object files a user may pass where a config is expected: what each is, for the message
_OBJECT_FILES = {
    **dict.fromkeys((".stl", ".obj", ".ply", ".off", ".glb", ".gltf", ".3mf"), "a mesh"),
    ".svg": "a drawing",
    ".dxf": "a drawing",
    ".csv": "a polygon file",
}
# PyYAML's contexts, as a user reads them
_CONTEXTS = {
    "while parsing a flow mapping": "in the mapping opened at",
    "while parsing a flow sequence": "in the list opened at",
    "while parsing a block mapping": "in the mapping that starts at",
    "while parsing a block collection": "in the list that starts at",
    "while scanning a quoted scalar": "in the string opened at",
    "while scanning a simple key": "in the key that starts at",
}


def yaml_error_line(path: str | Path, exc: yaml.YAMLError) -> str:
    """``PATH:LINE:COL: problem (in the mapping opened at LINE:COL)``: PyYAML's error as one
    line that editors and terminals link to, without its ``"<unicode string>"`` marks."""
    import yaml

    if not isinstance(exc, yaml.MarkedYAMLError) or exc.problem_mark is None:
        return f"{path}: not valid YAML: {exc}".replace("\n", " ")
    mark, problem = exc.problem_mark, str(exc.problem or "")
    if problem.startswith("expected <block end>"):
        problem = "this line's indentation does not match the lines above it"
    else:
        problem = problem.split(", but got ")[0].split(", but found ")[0]
    line = f"{path}:{mark.line + 1}:{mark.column + 1}: {problem}"
    if exc.context and exc.context_mark is not None:
        where = _CONTEXTS.get(exc.context, f"{exc.context} at")
        line += f" ({where} {exc.context_mark.line + 1}:{exc.context_mark.column + 1})"
    return line.replace("\n", " ")


def _read_yaml(path: Path) -> Any:
    import yaml

    kind = _OBJECT_FILES.get(path.suffix.lower())
    if kind is not None:
        raise ConfigError(
            f"{path} is {kind}, not a YAML config: use it as object.file in a config "
            f"(examples/ has one per kind), or give it to fcgrasp batch --objects"
        )
    text = read_input_file(path, "config file", error=ConfigError)
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise ConfigError(
                f"{path}: the config file is empty (write at least one section; "
                "'{}' runs the default)"
            )
        _duplicate_keys(node, "", str(path))
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ConfigError(yaml_error_line(path, exc)) from None
    finally:
        loader.dispose()


@functools.lru_cache(maxsize=1)
def _default() -> dict[str, Any]:
    return resolve_config(_read_yaml(packaged_config_path()), source="default.yaml", base=None)


def default_config() -> dict[str, Any]:
    """The embedded default config (``configs/default.yaml``), resolved: the one place every
    default of the pipeline lives.

    >>> cfg = default_config()
    >>> sorted(cfg)
    ['batch', 'closure', 'contacts', 'fans', 'log', 'name', 'object', 'plugins', 'rank']
    >>> cfg["closure"]
    {'enumerator': 'findfg'}
    """
    return copy.deepcopy(_default())


def _merge(base: Mapping[str, Any], data: Mapping[str, Any]) -> dict[str, Any]:
    """``data``'s sections over ``base``'s. ``object`` is replaced whole; another sampler or
    enumerator drops the base's options for the old one; a metric replaces the metrics."""
    from .options import SECTIONS

    out: dict[str, Any] = copy.deepcopy(dict(base))
    for key, value in data.items():
        old = out.get(key)
        if key in SECTIONS and key != "object" and isinstance(old, Mapping):
            if not isinstance(value, Mapping):
                out[key] = copy.deepcopy(value)  # the check names the section
                continue
            merged = dict(old)
            if key == "rank" and ("metric" in value or "metrics" in value):
                merged.pop("metric", None)
                merged.pop("metrics", None)
            if key == "closure" and "enumerator" in value:
                merged = {}  # options of another enumerator do not carry over
            if key == "contacts" and "sampler" in value and value["sampler"] != old.get("sampler"):
                merged = {k: v for k, v in merged.items() if k in ("count", "seed")}
            merged.update(copy.deepcopy(dict(value)))
            out[key] = merged
        else:
            out[key] = copy.deepcopy(value)
    return out


def resolve_config(
    data: Any,
    source: str = "<config>",
    base: Mapping[str, Any] | None = ...,  # type: ignore[assignment]
) -> dict[str, Any]:
    """Merge a config mapping over ``base`` and check it against the declared sections
    (:class:`fcgrasp.options.PipelineConfig`).

    ``base`` defaults to the embedded default config; pass None to check ``data`` on its
    own. Raises ConfigError naming ``source`` and the full field.

    >>> cfg = resolve_config({"contacts": {"count": 50}})
    >>> cfg["contacts"], cfg["object"]["type"]
    ({'sampler': 'uniform', 'count': 50, 'seed': 0}, 'ellipse')
    >>> try:
    ...     resolve_config({"contacts": {"count": -1}}, source="my.yaml")
    ... except ConfigError as exc:
    ...     print(exc)
    my.yaml: contacts.count: must be >= 3, got int -1
    """
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a config must be a mapping, got {type(data).__name__}")
    for key in data:
        if not isinstance(key, str):
            raise ConfigError(f"{source}: keys must be strings, got {key!r}")
    from .options import validate_sections

    out = _merge(default_config() if base is ... else (base or {}), data)
    validate_sections(out, source)
    return out


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Read and validate a YAML config file (None: the embedded default).

    A path that is not absolute in ``object.file`` or ``batch.objects`` is read relative
    to the config file.

    >>> cfg = load_config()
    >>> cfg["object"], cfg["fans"]["friction"]
    ({'type': 'ellipse', 'a': 1.0, 'b': 0.6}, '1120/6351')
    >>> load_config(packaged_config_path())["contacts"]
    {'sampler': 'uniform', 'count': 200, 'seed': 0}
    """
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
    batch = cfg["batch"]
    if batch["objects"]:
        batch["objects"] = [
            pat if Path(pat).expanduser().is_absolute() else str(p.parent / pat)
            for pat in batch["objects"]
        ]
    # plugins: modules next to the config file first; errors name the file
    load_plugin_modules(cfg["plugins"], folder=p.parent, source=str(p))
    return cfg
