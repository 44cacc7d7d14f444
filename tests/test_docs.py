"""Every command the docs show runs, as written (README.md, docs/*.md, examples/README.md).

The shell blocks (```sh) of each page run in order, in a fresh folder that holds the
repository's ``configs/``, ``docs/``, ``examples/`` and ``.venv`` (links), so relative paths
work as they do from a clone. ``fcgrasp ...`` lines run in this process (``fcgrasp._cli.main``,
one import for the whole page); other lines run in bash. The Python blocks (```python) run
as scripts, after the page's shell blocks, in the same folder.

An HTML comment right before a block (invisible on the rendered page) adapts it:

    <!-- docs-test: skip: REASON -->                  the block is not run (REASON says why)
    <!-- docs-test: skip "PREFIX": REASON -->         a line starting with PREFIX is not run
    <!-- docs-test: quick "PREFIX" ARGS -->           a line starting with PREFIX runs with
                                                      ARGS appended (a long command's quick form)
    <!-- docs-test: parse "PREFIX": REASON -->        a ``fcgrasp`` line starting with PREFIX is
                                                      only parsed by the real parser (its flags
                                                      checked); REASON names the test that runs it

Several directives go in one comment, one per line. A changed flag or default fails here.
"""

from __future__ import annotations

import functools
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "examples" / "README.md"]
# pages whose commands are not yet all runnable here (issue 23's list): their blocks are
# collected (the directives checked) but not run
NOT_YET: set[str] = set()
FENCE = re.compile(
    r"(?:<!--\s*docs-test:(?P<note>.*?)-->\s*\n)?```(?P<lang>\w*)\n(?P<body>.*?)```", re.S
)
DIRECTIVE = re.compile(
    r'^\s*(?P<verb>skip|quick|parse)(?:\s+"(?P<prefix>[^"]+)")?\s*:?\s*(?P<rest>.*)$'
)
SHELL_CHARS = set("|&;<>()$`*?[]{}~'\"\\")


@dataclass
class Block:
    page: Path
    line: int
    lang: str
    body: str
    skip: str | None = None
    skip_lines: dict[str, str] = field(default_factory=dict)
    quick: dict[str, str] = field(default_factory=dict)
    parse: dict[str, str] = field(default_factory=dict)

    def where(self, offset: int = 0) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line + offset}"


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` with their docs-test directives."""
    text = page.read_text()
    out = []
    for m in FENCE.finditer(text):
        b = Block(page, text[: m.start("body")].count("\n") + 1, m["lang"], m["body"])
        for raw in (m["note"] or "").strip().splitlines():
            d = DIRECTIVE.match(raw)
            assert d, f"{b.where()}: unknown docs-test directive {raw!r}"
            if d["verb"] == "skip" and d["prefix"] is None:
                b.skip = d["rest"].strip() or "no reason given"
            elif d["verb"] == "skip":
                b.skip_lines[d["prefix"]] = d["rest"]
            elif d["verb"] == "parse":
                assert d["rest"].strip(), f"{b.where()}: parse needs a reason"
                b.parse[d["prefix"]] = d["rest"]
            else:
                b.quick[d["prefix"]] = d["rest"]
        assert b.skip is None or b.skip != "no reason given", f"{b.where()}: skip needs a reason"
        out.append(b)
    return out


def commands(block: Block) -> list[tuple[int, str]]:
    """(line offset, command) of a shell block: continuation lines joined, a heredoc kept
    whole with its body, comments dropped."""
    lines = block.body.splitlines()
    out: list[tuple[int, str]] = []
    i = 0
    while i < len(lines):
        start, line = i, lines[i]
        while line.rstrip().endswith("\\") and i + 1 < len(lines):
            i += 1
            line = line.rstrip()[:-1].rstrip() + " " + lines[i].strip()
        while _open_quote(line) and i + 1 < len(lines):  # a quoted argument over lines
            i += 1
            line = line + "\n" + lines[i]
        here = re.search(r"<<-?\s*'?(\w+)'?", line)
        if here:
            end = here.group(1)
            body = []
            while i + 1 < len(lines) and lines[i + 1].strip() != end:
                i += 1
                body.append(lines[i])
            i += 1
            line = "\n".join([line, *body, end])
        i += 1
        cmd = line if here else _drop_comment(line)
        if cmd.strip():
            out.append((start, cmd.strip()))
    return out


def _open_quote(line: str) -> bool:
    """Whether ``line`` ends inside a quoted string (it goes on on the next line)."""
    try:
        shlex.split(line, comments=True)
    except ValueError:
        return True
    return False


def _drop_comment(line: str) -> str:
    """``line`` without its trailing ``# comment`` (a # inside quotes stays)."""
    quote = None
    for k, c in enumerate(line):
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k].rstrip()
    return line


@pytest.fixture(scope="module")
def venv_bin() -> Path:
    return Path(sys.executable).parent


def _folder(tmp: Path) -> Path:
    for name in ("configs", "docs", "examples"):
        (tmp / name).symlink_to(ROOT / name)
    (tmp / ".venv").symlink_to(Path(sys.prefix))
    return tmp


def _run_line(cmd: str, block: Block, offset: int, cwd: Path, env: dict, capsys) -> str | None:
    """Run one command; the failure's description, or None."""
    for prefix, args in block.quick.items():
        if " ".join(cmd.split()).startswith(prefix):
            cmd = f"{cmd} {args}"
    if any(" ".join(cmd.split()).startswith(p) for p in block.parse):
        from fcgrasp._cli import build_parser

        try:
            build_parser().parse_args(shlex.split(cmd)[1:])
        except SystemExit as exc:
            return f"{block.where(offset)}: `{cmd}` does not parse (exit {exc.code})"
        return None
    plain = "\n" not in cmd and not (set(cmd) & (SHELL_CHARS - {"'", '"'}))
    argv = shlex.split(cmd) if plain else None
    if argv and "\n" not in cmd and Path(argv[0]).name == "fcgrasp":
        from fcgrasp._cli import main
        from fcgrasp.plugins import reset

        reset()
        capsys.readouterr()
        try:
            code = main(argv[1:])
        except SystemExit as exc:  # argparse: a flag the docs show that the parser refuses
            code = exc.code
        finally:
            reset()
        said = capsys.readouterr()
        if code != 0:
            return f"{block.where(offset)}: `{cmd}` exited {code}: {said.err.strip()[-2000:]}"
        return None
    r = subprocess.run(
        ["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=900
    )
    if r.returncode != 0:
        return f"{block.where(offset)}: `{cmd}` exited {r.returncode}: {r.stderr.strip()[-2000:]}"
    return None


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_of_the_page_runs_as_written(page, tmp_path, monkeypatch, capsys, venv_bin):
    if str(page.relative_to(ROOT)) in NOT_YET:
        blocks(page)
        pytest.skip("not yet runnable as written (issue 23)")
    cwd = _folder(tmp_path)
    monkeypatch.chdir(cwd)
    env = {**os.environ, "PATH": f"{venv_bin}{os.pathsep}{os.environ['PATH']}"}
    env["MPLBACKEND"] = "Agg"
    failures = []
    ran = 0
    page_blocks = blocks(page)
    for block in page_blocks:
        if block.lang not in ("sh", "bash") or block.skip:
            continue
        for offset, cmd in commands(block):
            if any(" ".join(cmd.split()).startswith(p) for p in block.skip_lines):
                continue
            ran += 1
            failure = _run_line(cmd, block, offset, cwd, env, capsys)
            if failure:
                failures.append(failure)
    for block in page_blocks:
        if block.lang != "python" or block.skip:
            continue
        ran += 1
        script = cwd / f"block-{block.line}.py"
        script.write_text(block.body)
        r = subprocess.run(
            [sys.executable, str(script)],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            timeout=900,
        )
        if r.returncode != 0:
            failures.append(
                f"{block.where()}: python block exited {r.returncode}: {r.stderr[-2000:]}"
            )
    assert not failures, "\n\n".join(failures)


def test_the_collector_reads_directives_and_commands(tmp_path):
    page = tmp_path / "p.md"
    page.write_text(
        'x\n<!-- docs-test: quick "fcgrasp bench" --quick\n  skip "make": recursion -->\n'
        "```sh\nfcgrasp run a.yaml   # a # comment\nmake test\nfcgrasp batch x \\\n"
        "    --out y\npython - <<'EOF'\nprint('# not a comment')\nEOF\n```\n"
        "<!-- docs-test: skip: needs a display -->\n```sh\nrerun x.rrd\n```\n"
    )
    ROOT_ = ROOT
    try:
        globals()["ROOT"] = tmp_path
        first, second = blocks(page)
    finally:
        globals()["ROOT"] = ROOT_
    assert first.quick == {"fcgrasp bench": "--quick"} and first.skip_lines == {"make": "recursion"}
    assert [c for _, c in commands(first)] == [
        "fcgrasp run a.yaml",
        "make test",
        "fcgrasp batch x --out y",
        "python - <<'EOF'\nprint('# not a comment')\nEOF",
    ]
    assert second.skip == "needs a display"


def test_the_configuration_reference_is_up_to_date():
    """docs/config.md is what docs/scripts/config_reference.py writes from the declarations
    (a new option, default or plugin changes it: rerun the script)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "config_reference", ROOT / "docs" / "scripts" / "config_reference.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from fcgrasp.plugins import reset

    reset()
    want = module.render()
    have = (ROOT / "docs" / "config.md").read_text()
    assert have == want, "docs/config.md is stale: python docs/scripts/config_reference.py"
    for section in ("object", "contacts", "fans", "closure", "rank", "log", "batch"):
        assert f"### `{section}:`" in have
    assert "- **`findfg`**:" in have and "- **`mesh-section`**:" in have


def api_modules() -> list[str]:
    """``fcgrasp`` and the public modules docs/plugins.md's plugin API section names: its
    table's, those commands may use, and those the names of ``fcgrasp.api`` come from."""
    import importlib.util

    text = (ROOT / "docs" / "plugins.md").read_text()
    section = text.split("## What a plugin may import")[1].split("Everything else is internal")[0]
    found = {"fcgrasp"}
    for name in re.findall(r"`(fcgrasp\.[a-z]\w*)`", section):
        if importlib.util.find_spec(name) is not None:
            found.add(name)
    return sorted(found)


API_MODULES = api_modules()

# Public functions with no ``>>>`` example, each with the reason.
NO_EXAMPLE = {
    "fcgrasp.jit.build_aot": "builds a C extension with numba.pycc (about a minute): too slow "
    "for a docstring; tests/test_startup.py builds and uses one",
}


def public_functions(module: str) -> list[tuple[str, object]]:
    """The functions a module offers: its ``__all__`` (else its names without a leading
    underscore), defined in fcgrasp."""
    import importlib
    import inspect

    mod = importlib.import_module(module)
    names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
    out = []
    for name in names:
        obj = getattr(mod, name)
        if inspect.isfunction(obj) and obj.__module__.split(".")[0] == "fcgrasp":
            out.append((f"{module}.{name}", obj))
    return out


def test_every_public_function_has_an_example():
    """Each function of ``fcgrasp.__all__`` and of the plugin-API modules shows a ``>>>``
    example (run by test_docstring_examples_run), or is in NO_EXAMPLE with its reason."""
    assert "fcgrasp.api" in API_MODULES and "fcgrasp.streaming" in API_MODULES
    seen = {
        f"{fn.__module__}.{fn.__qualname__}": fn
        for m in API_MODULES
        for _, fn in public_functions(m)
    }
    assert "fcgrasp.batch._runner.run_batch" in seen and len(seen) > 100
    missing = [n for n, fn in seen.items() if ">>>" not in (fn.__doc__ or "")]
    assert sorted(set(missing) - set(NO_EXAMPLE)) == []
    assert sorted(set(NO_EXAMPLE) - set(missing)) == [], "NO_EXAMPLE lists a function with one"


@functools.cache
def doctests() -> dict[str, list]:
    """The doctests of each public module: its own functions and classes, then the functions
    it exports from a private module (``fcgrasp.run_batch``, from ``fcgrasp.batch._runner``),
    each under the first module (sorted) that exports it, so each runs once."""
    import doctest
    import importlib

    finder = doctest.DocTestFinder()
    found = {m: finder.find(importlib.import_module(m)) for m in API_MODULES}
    names = {t.name for tests in found.values() for t in tests}
    for m in API_MODULES:
        for _, fn in public_functions(m):
            name = f"{fn.__module__}.{fn.__qualname__}"
            if name not in names:
                names.add(name)
                found[m] += finder.find(fn, name)
    return {m: [t for t in tests if t.examples] for m, tests in found.items()}


@pytest.mark.parametrize("module", API_MODULES)
def test_docstring_examples_run(module):
    """The examples in the public modules' docstrings (``>>>``) give what they show."""
    import doctest

    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in doctests()[module]:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, result
