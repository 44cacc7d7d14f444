"""The ``register_commands`` hook: plugins add ``fcgrasp`` subcommands with their own
arguments and handlers (the example plugin's ``example-echo``; ``bench`` from benchmarks/)."""

from __future__ import annotations

import types

import pytest
from fcgrasp import FcgraspError, hookimpl, plugins
from fcgrasp._cli import main


@pytest.fixture
def extra_plugin():
    """Register module-like plugins for one test, then forget the plugin manager."""
    plugins.reset()

    def add(name: str, **hooks):
        module = types.ModuleType(name)
        for hook, fn in hooks.items():
            setattr(module, hook, hookimpl(fn))
        plugins.get_plugin_manager().register(module, name=name)

    yield add
    plugins.reset()


def test_entry_point_plugin_adds_a_command_with_arguments(capsys):
    assert main(["example-echo", "hello", "world", "--exit-code", "3"]) == 3
    assert capsys.readouterr().out == "hello world\n"
    assert main(["example-echo"]) == 0


def test_plugins_lists_commands_and_their_distribution(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    commands = out.split("commands:\n", 1)[1]
    assert "example-echo" in commands and "(fcgrasp-example 0.1.0)" in commands
    assert "bench" in commands and "bench (fcgrasp " in commands


def test_bench_is_a_plugin_command(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0
    assert "{table,scaling,findfg,rank,keep,all,startup}" in capsys.readouterr().out


def test_the_hook_receives_the_public_commands_type(extra_plugin, capsys):
    import fcgrasp

    seen = []
    extra_plugin("typed", register_commands=lambda cli: seen.append(cli))
    assert main(["plugins"]) == 0
    capsys.readouterr()
    assert len(seen) == 1 and isinstance(seen[0], fcgrasp.Commands)


def test_handler_errors_are_one_line(extra_plugin, capsys):
    def fail(args):
        raise FcgraspError("cannot do that")

    extra_plugin("failing", register_commands=lambda cli: cli.add_command("fail", fail))
    assert main(["fail"]) == 2
    assert capsys.readouterr().err == "fcgrasp: error: cannot do that\n"


def test_clashing_and_raising_plugins_lose_only_their_commands(extra_plugin, capsys):
    extra_plugin("takes_run", register_commands=lambda cli: cli.add_command("run", print))
    extra_plugin("takes_echo", register_commands=lambda cli: cli.add_command("example-echo", print))

    def boom(cli):
        raise RuntimeError("boom")

    extra_plugin("raising", register_commands=boom)
    assert main(["example-echo", "still", "works"]) == 0  # the first owner keeps it
    assert capsys.readouterr().out == "still works\n"
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "plugin 'takes_run' added command 'run', a built-in fcgrasp command" in out
    assert "command 'example-echo' is added by both plugin 'example' and plugin 'takes_echo'" in out
    assert "plugin 'raising': register_commands raised RuntimeError: boom" in out
