"""Plugins import only the documented plugin API (docs/plugins.md): the benchmarks, the
test plugins and the built-ins are held to it, so the list stays true; every other host
module is private (its name starts with an underscore)."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fcgrasp.triples import (
    TripleIndex,
    all_triples,
    sorted_unique,
    triple_keys,
    triples_in_chunks,
    unique_rows,
)

ROOT = Path(__file__).resolve().parents[1]

# what a plugin imports (docs/plugins.md, "What a plugin may import")
PLUGIN_API = {
    "fcgrasp",
    "fcgrasp.api",
    "fcgrasp.hookspecs",
    "fcgrasp.options",
    "fcgrasp.predicates",
    "fcgrasp.testing",
}
# what a command (``register_commands``) or a script may import besides
COMMANDS_API = {"fcgrasp.pipeline", "fcgrasp.batch"}
# the public modules that own the names the API re-exports (stable names for scripts)
HOMES = {
    "fcgrasp.closure",
    "fcgrasp.config",
    "fcgrasp.errors",
    "fcgrasp.events",
    "fcgrasp.friction",
    "fcgrasp.jit",
    "fcgrasp.plan",
    "fcgrasp.planning",
    "fcgrasp.plot",
    "fcgrasp.plugins",
    "fcgrasp.polygon",
    "fcgrasp.progress",
    "fcgrasp.regions",
    "fcgrasp.runlog",
    "fcgrasp.scaling",
    "fcgrasp.shape",
    "fcgrasp.streaming",
    "fcgrasp.triples",
    "fcgrasp.types",
}
HOST = ROOT / "framework" / "fcgrasp"


def fcgrasp_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] == "fcgrasp":
                found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "fcgrasp"}
    return found


SOURCES = sorted(
    p
    for folder in ("benchmarks", "plugins", "tests/plugins", "docs/scripts")
    for p in (ROOT / folder).rglob("*.py")
)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_plugins_import_only_the_plugin_api(path: Path) -> None:
    assert fcgrasp_imports(path) <= PLUGIN_API | COMMANDS_API


def host_modules() -> set[str]:
    names = set()
    for path in HOST.rglob("*.py"):
        parts = ("fcgrasp", *path.relative_to(HOST).with_suffix("").parts)
        names.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names - {"fcgrasp.__main__"}


def test_every_host_module_is_plugin_api_or_private() -> None:
    public = {m for m in host_modules() if not any(p.startswith("_") for p in m.split("."))}
    assert public == PLUGIN_API | COMMANDS_API | HOMES


def test_the_documented_api_is_the_checked_one() -> None:
    text = (ROOT / "docs" / "plugins.md").read_text()
    section = text.split("## What a plugin may import")[1].split("\n## ")[0]
    table = [line for line in section.splitlines() if line.startswith("| `fcgrasp")]
    documented = {m for line in table for m in re.findall(r"`(fcgrasp[.\w]*)`", line.split("|")[1])}
    assert documented == PLUGIN_API
    for module in COMMANDS_API | HOMES:  # named in the section too
        assert f"`{module}`" in section, module


def test_the_api_re_exports_the_homes_objects() -> None:
    import fcgrasp.api as api

    for name in api.__all__:
        obj = getattr(api, name)
        home = getattr(obj, "__module__", None)
        if home and home.startswith("fcgrasp.") and not home.startswith("fcgrasp.api"):
            module = sys.modules[home]
            assert getattr(module, name, obj) is obj, name


def test_public_entry_points_of_private_modules() -> None:
    import fcgrasp
    from fcgrasp._replay import replay
    from fcgrasp.hookspecs import Commands
    from fcgrasp.runlog import RunLog, read_run_log

    assert fcgrasp.Commands is Commands and fcgrasp.replay is replay
    assert fcgrasp.read_run_log is read_run_log and fcgrasp.RunLog is RunLog
    assert set(fcgrasp.__all__) <= set(dir(fcgrasp)) | {"run_batch", "replay"}
    assert all(getattr(fcgrasp, name) is not None for name in fcgrasp.__all__)
    script = Path(sys.executable).with_name("fcgrasp")  # the console script of pyproject
    for cmd in ([sys.executable, "-m", "fcgrasp"], [str(script)]):
        out = subprocess.run([*cmd, "--version"], capture_output=True, text=True, check=True)
        assert out.stdout.strip() == f"fcgrasp {fcgrasp.__version__}"


def test_triples_generate_key_and_deduplicate() -> None:
    import itertools

    t = all_triples(9)
    assert t.tolist() == [list(c) for c in itertools.combinations(range(9), 3)]
    assert np.array_equal(np.concatenate(list(triples_in_chunks(9, chunk=5))), t)
    keys = triple_keys(t, 9)
    assert np.all(np.diff(keys) > 0)  # keys of sorted rows sort like the rows
    shuffled = np.concatenate([t[::-1], t[:4]])
    assert np.array_equal(unique_rows(shuffled), t)
    assert all_triples(2).shape == (0, 3) and unique_rows(np.zeros((0, 3))).shape == (0, 3)
    assert sorted_unique(np.array([5, 1, 5, 3, 1])).tolist() == [1, 3, 5]


def test_triple_index_ranks_in_the_generation_order() -> None:
    n = 11
    t = all_triples(n)
    index = TripleIndex(n)
    assert index.total == len(t)
    ranks = index.rank(t[:, 2], t[:, 0], t[:, 1])  # any order of the three indices
    assert np.array_equal(ranks, np.arange(len(t)))
    assert np.array_equal(index.unrank(np.arange(len(t))), t)
    rng = np.random.default_rng(0)  # subsets and runs starting inside a block (i, j)
    for size in (1, 2, 17, len(t) // 3):
        sel = np.sort(rng.choice(len(t), size=size, replace=False))
        assert np.array_equal(index.unrank(sel, np.int16), t[sel])
    for s in range(0, len(t), 7):
        assert np.array_equal(index.unrank(np.arange(s, min(s + 5, len(t)))), t[s : s + 5])
    with_pair = np.sort(index.with_pair(np.array([[3, 7]])))
    expected = [r for r, row in enumerate(t.tolist()) if 3 in row and 7 in row]
    assert with_pair.tolist() == expected
