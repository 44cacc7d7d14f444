"""The objects of a batch: file patterns matched, and one pipeline config per file.

The config's ``object:`` section is a template: its ``file`` is replaced by each matched
file. The batch asks the shape sources which files they read: each file source declares
its extensions (:class:`fcgrasp.hookspecs.FileSource`). When the template's type is a file
source that does not read the file's extension, the type follows the extension (with the
built-ins a mesh goes to ``mesh-section``, SVG/DXF to ``vector``, CSV to ``polygon``; a
plugin's source claims its own, ``.step`` say) and the template's other options carry over
where that type accepts them; a ``mesh-silhouette`` template keeps its type for every
mesh. So does a template whose type reads no file (the default config's ellipse): every
file goes to the source for its extension, and the rest of the config applies. A source
that declares no extensions but reads a file (a plugin's) keeps the template as it is,
with only ``file`` replaced.
"""

from __future__ import annotations

import copy
import glob
import hashlib
import inspect
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ..config import resolve_config
from ..errors import ConfigError
from ..hookspecs import FileSource
from ..plugins import lookup, registry

__all__ = ["file_types", "reads", "match_objects", "object_config", "log_name"]


def reads() -> dict[str, frozenset[str]]:
    """Every registered file source -> the extensions it reads (lower case, with the dot).

    >>> sorted(reads()["polygon"]), sorted(reads()["vector"])
    (['.csv'], ['.dxf', '.svg'])
    """
    return {
        name: frozenset(str(e).lower() for e in reg.impl.extensions)
        for name, reg in registry("shapes").items()
        if isinstance(reg.impl, FileSource)
    }


def file_types() -> dict[str, str]:
    """File extension -> the shape source a batch gives such a file by default: the first
    registered source reading it whose ``batch_default`` is true.

    >>> file_types()[".stl"], file_types()[".csv"], file_types()[".svg"]
    ('mesh-section', 'polygon', 'vector')
    """
    out: dict[str, str] = {}
    for name, reg in registry("shapes").items():
        if isinstance(reg.impl, FileSource) and reg.impl.batch_default:
            for ext in reg.impl.extensions:
                out.setdefault(str(ext).lower(), name)
    return out


def match_objects(patterns: Iterable[str], field: str = "--objects") -> list[str]:
    """The files that ``patterns`` name, as absolute paths, sorted and without repeats.

    A pattern is a glob (``**`` recurses), a file, or a directory (every file in it, at any
    depth, whose extension a registered source reads). A pattern that matches nothing is an
    error naming it: a typo should not quietly shrink a data set.

    >>> import os, tempfile
    >>> from pathlib import Path
    >>> d = tempfile.TemporaryDirectory()
    >>> for name in ("a.csv", "b.csv", "notes.txt"):
    ...     _ = Path(d.name, name).write_text("0,0\\n4,0\\n4,4\\n0,4\\n")
    >>> [os.path.basename(f) for f in match_objects([d.name])]
    ['a.csv', 'b.csv']
    >>> [os.path.basename(f) for f in match_objects([os.path.join(d.name, "*.csv"), d.name])]
    ['a.csv', 'b.csv']
    >>> try:
    ...     match_objects([os.path.join(d.name, "*.stl")])
    ... except Exception as exc:
    ...     print(type(exc).__name__, str(exc).replace(d.name, "DIR"))
    ConfigError --objects: no file matches 'DIR/*.stl'
    >>> d.cleanup()
    """
    found: dict[str, None] = {}
    known = file_types()
    for pattern in patterns:
        expanded = os.path.expanduser(pattern)
        hits: list[str] = []
        if os.path.isdir(expanded):
            hits = [
                str(p)
                for p in Path(expanded).rglob("*")
                if p.is_file() and p.suffix.lower() in known
            ]
        else:
            hits = [h for h in glob.glob(expanded, recursive=True) if not os.path.isdir(h)]
        if not hits:
            raise ConfigError(f"{field}: no file matches {pattern!r}")
        for h in sorted(hits):
            found.setdefault(os.path.abspath(h), None)
    return sorted(found)


def _accepted(shape_type: str) -> set[str] | None:
    """Option names the shape factory takes (None: it takes any)."""
    params = inspect.signature(lookup("shapes", shape_type, "object.type").impl).parameters
    if any(p.kind is p.VAR_KEYWORD for p in params.values()):
        return None
    return {n for n, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}


def source_for(file: str, source: str, ttype: str) -> str:
    """The source that reads ``file`` (by its extension, :func:`file_types`), for a template
    whose type ``ttype`` reads no file; ConfigError naming the file when none does."""
    otype = file_types().get(Path(file).suffix.lower())
    if otype is None:
        raise ConfigError(
            f"{source}: {file}: no built-in source reads {Path(file).suffix or 'extensionless'!r}"
            f" files (object.type {ttype!r} reads no file; sources: "
            + ", ".join(f"{k} for {'/'.join(sorted(v))}" for k, v in sorted(reads().items()) if v)
            + ")"
        )
    return otype


def object_section(template: Mapping[str, Any], file: str, source: str) -> dict[str, Any]:
    """The ``object:`` section for ``file`` from the template (see the module docstring)."""
    ttype = template.get("type")
    sources = reads()
    ext = Path(file).suffix.lower()
    if ttype in sources:
        otype = ttype if ext in sources[ttype] else file_types().get(ext, ttype)
    else:
        otype = ttype
        accepted = _accepted(ttype)
        if accepted is not None and "file" not in accepted:
            # a shape that reads no file (the default ellipse): each file goes to the source
            # for its extension, and the rest of the config applies
            otype = source_for(file, source, ttype)
    section = {k: copy.deepcopy(v) for k, v in template.items() if k not in ("type", "file")}
    if otype != ttype:
        accepted = _accepted(otype)
        if accepted is not None:
            section = {k: v for k, v in section.items() if k in accepted}
    return {"type": otype, "file": file, **section}


def log_name(file: str) -> str:
    """The MCAP file name of an object: its stem and a short hash of its absolute path, so
    that files of the same name in different folders keep apart."""
    digest = hashlib.sha1(os.path.abspath(file).encode()).hexdigest()[:8]
    return f"{Path(file).stem}-{digest}.mcap"


def object_config(
    template: Mapping[str, Any], file: str, log: str, source: str = "config"
) -> dict[str, Any]:
    """The whole pipeline config of one object: the (resolved) template with its object
    replaced, named after the file and logging to ``log``; validated like any config.

    >>> from fcgrasp.config import default_config
    >>> cfg = object_config(default_config(), "/data/can.stl", "/out/logs/can.mcap")
    >>> cfg["name"], cfg["object"], cfg["log"]["output"]
    ('default-can', {'type': 'mesh-section', 'file': '/data/can.stl'}, '/out/logs/can.mcap')
    """
    data = {k: copy.deepcopy(v) for k, v in template.items() if k != "batch"}
    data["object"] = object_section(template["object"], file, source)
    data["name"] = f"{template['name']}-{Path(file).stem}"
    # the worker removes an earlier log itself: log.force would also skip the memory check
    data["log"] = {**template["log"], "output": log, "force": False}
    return resolve_config(data, source=source)
