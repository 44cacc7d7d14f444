"""Run events: ``fcgrasp.events.log`` reaches the run's log, and ``fcgrasp plugins`` lists
plugins that implement only run-event hooks."""

from __future__ import annotations

import types

import pytest
from fcgrasp import PluginError, events, hookimpl, plugins, read_run_log, run_pipeline
from fcgrasp._cli import main

SMALL = {"contacts": {"count": 12}, "closure": {"enumerator": "bruteforce"}}


@pytest.fixture
def add_plugin():
    plugins.reset()

    def add(name: str, **hooks):
        module = types.ModuleType(name)
        for hook, fn in hooks.items():
            setattr(module, hook, hookimpl(fn))
        plugins.register_plugin(module, name)
        return module

    yield add
    plugins.reset()


def test_a_stage_logs_through_the_run(add_plugin, tmp_path):
    def chatty(fans, triples):
        assert events.current_run() is not None
        events.log("info", f"scoring {len(triples)}\ngrasps")
        return triples[:, 0] * 0.0

    add_plugin("chatty", register_metrics=lambda register: register("chatty", chatty))
    seen = []
    add_plugin("listener", fcgrasp_log=lambda run, level, message: seen.append((level, message)))
    out = tmp_path / "run.mcap"
    res = run_pipeline({**SMALL, "rank": {"metric": "chatty"}}, out=str(out))
    expected = ("info", f"scoring {len(res.grasps)} grasps")
    assert seen == [expected]
    assert read_run_log(out).messages == [expected]
    assert events.current_run() is None and events.log("info", "after the run") is False
    with pytest.raises(PluginError, match="level 'loud' is not one of info, warning, error"):
        events.log("loud", "x")


def test_plugin_problems_are_warnings_in_the_run_log(add_plugin, tmp_path):
    add_plugin("typo", register_metric=lambda register: None)
    out = tmp_path / "run.mcap"
    run_pipeline(SMALL, out=str(out))
    assert read_run_log(out).messages == [
        (
            "warning",
            "plugin 'typo': 'register_metric' is not an fcgrasp hook "
            "(did you mean 'register_metrics'?)",
        )
    ]


def test_plugins_lists_run_event_only_plugins(add_plugin, capsys):
    add_plugin("watcher", fcgrasp_run_finished=lambda run, result: None)
    assert main(["plugins"]) == 0
    section = capsys.readouterr().out.split("run events:\n", 1)[1]
    lines = section.splitlines()
    assert "  watcher  fcgrasp_run_finished" in lines
    assert any(line.startswith("  builtin_mcap_log (fcgrasp ") for line in lines)
