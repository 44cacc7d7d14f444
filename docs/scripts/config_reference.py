"""Write docs/config.md, the configuration reference, from the option declarations.

Every section and key comes from :class:`fcgrasp.options.PipelineConfig` (type, meaning),
its default from ``configs/default.yaml`` (the one place defaults live), and each built-in
plugin's options from its signature (:func:`fcgrasp.options.options_model`, the model the
pipeline checks them with). ``tests/test_docs.py`` fails when docs/config.md differs from
what this script writes.

    python docs/scripts/config_reference.py docs/config.md
"""

from __future__ import annotations

import inspect
import sys
import typing
from pathlib import Path
from typing import Any

from fcgrasp.api import REGISTRIES, default_config, registry
from fcgrasp.options import PipelineConfig, options_model

# registry -> (the config field naming an implementation, where its options go, the
# positional arguments the host passes, keyword arguments the host passes)
KINDS: dict[str, tuple[str, str, int, tuple[str, ...]]] = {
    "shapes": ("object.type", "object", 0, ()),
    "samplers": ("contacts.sampler", "contacts", 3, ()),
    "fan_builders": ("fans.builder", "fans", 2, ()),
    "enumerators": ("closure.enumerator", "closure", 1, ()),
    "testers": ("closure.tester (bruteforce)", "(none: a tester takes no options)", 2, ()),
    "metrics": (
        "rank.metric / rank.metrics",
        "rank.options.NAME",
        2,
        ("proven", "grasps", "contacts"),
    ),
    "executors": ("batch.executor", "batch.options", 2, ("workers", "timeout")),
}
SECTION_ORDER = ("name", "plugins", "object", "contacts", "fans", "closure", "rank", "log", "batch")


def _type(annotation: Any) -> str:
    """A short, readable name of a (pydantic) annotation."""
    text = str(annotation)
    for old, new in (
        ("typing.", ""),
        ("Annotated[", ""),
        ("NoneType", "null"),
        ("<class '", ""),
        ("'>", ""),
    ):
        text = text.replace(old, new)
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _type(typing.get_args(annotation)[0])
    if origin is typing.Union or type(annotation).__name__ == "UnionType":
        return " or ".join(_type(a) for a in typing.get_args(annotation))
    if origin is typing.Literal:
        return " / ".join(str(a) for a in typing.get_args(annotation))
    if origin is tuple and typing.get_args(annotation)[-1:] == (Ellipsis,):
        return f"list[{_type(typing.get_args(annotation)[0])}]"
    if origin in (list, tuple, dict):
        args = ", ".join(_type(a) for a in typing.get_args(annotation))
        return f"{origin.__name__}[{args}]"
    if isinstance(annotation, type):
        return {"NoneType": "null"}.get(annotation.__name__, annotation.__name__)
    return text.split("[")[0] if "Annotated" in str(annotation) else text


def _cell(value: Any) -> str:
    text = "null" if value is None else repr(value) if isinstance(value, str) else str(value)
    if isinstance(value, bool):
        text = str(value).lower()
    return "`" + text.replace("|", "\\|") + "`"


def _sections() -> list[str]:
    default = default_config()
    out = []
    for name in SECTION_ORDER:
        field = PipelineConfig.model_fields[name]
        model = field.annotation
        if not (isinstance(model, type) and hasattr(model, "model_fields")):
            out += [f"### `{name}`", "", f"{_type(model)}, default {_cell(default[name])}.", ""]
            continue
        doc = inspect.cleandoc(model.__doc__ or "").split("\n\n")[0]
        extra = model.model_config.get("extra") == "allow"
        out += [f"### `{name}:`", ""]
        if doc and not doc.startswith(("A section whose", "Usage docs")):
            out += [doc.replace("\n", " "), ""]
        out += ["| key | type | default | meaning |", "|---|---|---|---|"]
        for key, f in model.model_fields.items():
            value = default[name].get(key, "(none)")
            shown = _cell(value) if key in default[name] else "(none)"
            meaning = (f.description or "").replace("|", "\\|")
            out.append(f"| `{key}` | {_type(f.annotation)} | {shown} | {meaning} |")
        if extra:
            out += ["", "Other keys are the options of the chosen implementation (below)."]
        out.append("")
    return out


def _implementations() -> list[str]:
    out = []
    for kind in REGISTRIES:
        field, where, skip, host = KINDS[kind]
        out += [f"### {kind.replace('_', ' ')} (`{field}`; options: `{where}`)", ""]
        for name, reg in sorted(registry(kind).items()):
            if reg.distribution is None or not reg.distribution.startswith("fcgrasp "):
                continue  # built-in plugins only
            model = options_model(reg.impl, skip)
            rows = [(key, f) for key, f in model.model_fields.items() if key not in host]
            desc = f" {reg.description.rstrip('.')}." if reg.description else ""
            out.append(f"- **`{name}`**:{desc}" + ("" if rows else " No options."))
            for key, f in rows:
                default = "required" if f.is_required() else f"default {_cell(f.default)}"
                out.append(f"  - `{key}`: {_type(f.annotation)}, {default}")
        out.append("")
    return out


def render() -> str:
    """The whole of docs/config.md."""
    lines = [
        "# Configuration reference",
        "",
        "<!-- Generated by docs/scripts/config_reference.py from the option declarations",
        "     (fcgrasp.options and the built-in plugins' signatures); do not edit by hand:",
        "     tests/test_docs.py fails when this file is out of date. -->",
        "",
        "A config is a YAML file of the sections below; every section and key is optional",
        "and falls back to the embedded default, `configs/default.yaml` (the defaults shown",
        "here). Unknown keys, wrong types and unknown names are errors naming the file and",
        "the field. `fcgrasp validate FILE` checks a config (or a batch template) without",
        "running it. The run log stores the resolved config with its JSON Schema",
        "(docs/log-format.md).",
        "",
        "## Sections",
        "",
        *_sections(),
        "## Built-in implementations and their options",
        "",
        "A section's other keys (a metric's: `rank.options.NAME`) are the chosen",
        "implementation's options, declared by its signature; `fcgrasp plugins` lists",
        "every registered name, third-party ones included.",
        "",
        *_implementations(),
    ]
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    target = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/config.md")
    target.write_text(render())
    print(f"wrote {target}")
