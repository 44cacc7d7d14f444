"""Configs, the pipeline, the CLI and plugin loading."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import fcgrasp
import numpy as np
import pytest
import yaml
from fcgrasp import ConfigError, PluginError
from fcgrasp._cli import main
from fcgrasp.config import load_config, packaged_config_path
from fcgrasp.plugins import load_plugin_modules, registry, reset

SMALL = {"contacts": {"count": 12}, "closure": {"enumerator": "bruteforce"}}


def write(tmp_path: Path, data, name: str = "cfg.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return p


@pytest.fixture(autouse=True)
def fresh_plugins():
    reset()
    yield
    reset()


def test_default_config_is_packaged_and_mirrors_the_repository_copy() -> None:
    pkg = packaged_config_path()
    repo = Path(__file__).parents[1] / "configs" / "default.yaml"
    assert pkg.read_text() == repo.read_text()
    cfg = load_config()
    assert cfg["name"] == "default" and "friction" in cfg["fans"]


@pytest.mark.parametrize(
    "data,match",
    [
        ({"objekt": {}}, r"objekt: unknown key \(known: batch, closure, contacts"),
        ({"contacts": {"count": "many"}}, r"contacts.count: expected an integer"),
        ({"contacts": {"count": 2}}, r"contacts.count: must be >= 3, got int 2"),
        ({"fans": {"friction": [1]}}, r"fans.friction: expected"),
        ({"log": {"colour": True}}, r"log.colour: unknown key"),
        (
            {"rank": {"metric": "x", "metrics": {"y": 1}}},
            r"rank: give exactly one of 'metric' or 'metrics'",
        ),
        ("[1, 2]", r"a config must be a mapping"),
        ("a: [1,", r"cfg.yaml:1:7: expected the node content"),
    ],
)
def test_bad_configs_name_the_file_and_field(tmp_path: Path, data, match: str) -> None:
    p = write(tmp_path, data)
    with pytest.raises(ConfigError, match=match) as e:
        load_config(p)
    assert str(p) in str(e.value)


def test_missing_file_and_unknown_names(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "nope.yaml")
    cfg = {**SMALL, "closure": {"enumerator": "nosuch"}}
    with pytest.raises(
        PluginError,
        match=r"closure.enumerator: unknown enumerator 'nosuch' \(available: .*bruteforce",
    ):
        fcgrasp.run_pipeline(cfg)
    with pytest.raises(ConfigError, match=r"closure.wobble: unknown option of 'bruteforce'"):
        fcgrasp.run_pipeline({**SMALL, "closure": {"enumerator": "bruteforce", "wobble": 1}})


def test_run_pipeline_end_to_end_matches_the_api() -> None:
    res = fcgrasp.run_pipeline({**SMALL, "rank": {"metric": "triangle-area", "top": 3}})
    fans = fcgrasp.build_fans(
        res.contacts.points, res.contacts.normals, res.config["fans"]["friction"]
    )
    assert np.array_equal(fans.wrenches, res.fans.wrenches)
    g = fcgrasp.enumerate_grasps(fans, "bruteforce")
    assert np.array_equal(g.triples, res.grasps.triples)
    assert len(res.top) == 3
    best = res.grasps.scores[res.top]
    assert (np.diff(best) <= 0).all() and best[0] == res.grasps.scores.max()
    assert set(res.timings) == {"object", "contacts", "fans", "closure", "rank"}


def test_run_events_reach_plugins() -> None:
    seen = []

    class Listener:
        @fcgrasp.hookimpl
        def fcgrasp_run_started(self, run):
            seen.append(("start", run.name))

        @fcgrasp.hookimpl
        def fcgrasp_stage_finished(self, run, stage, result, seconds):
            seen.append((stage, type(result).__name__))

        @fcgrasp.hookimpl
        def fcgrasp_run_finished(self, run, result):
            seen.append(("done", len(result.grasps)))

        @fcgrasp.hookimpl
        def fcgrasp_run_failed(self, run, error):
            seen.append(("failed", type(error).__name__))

    from fcgrasp.plugins import get_plugin_manager

    get_plugin_manager().register(Listener(), name="listener")
    small = {**SMALL, "name": "ev"}
    res = fcgrasp.run_pipeline(small)
    assert [s[0] for s in seen] == [
        "start",
        "object",
        "contacts",
        "fans",
        "closure",
        "rank",
        "done",
    ]
    assert seen[-1][1] == len(res.grasps) and seen[2] == ("contacts", "Contacts")
    seen.clear()
    with pytest.raises(ConfigError, match=r"config: fans.wobble: unknown option of 'coulomb'"):
        fcgrasp.run_pipeline({**SMALL, "fans": {"friction": "1/2", "wobble": 3}})
    assert seen == []  # options are checked before the run starts
    flat = {"type": "polygon", "vertices": [[0, 0], [1, 1], [2, 2]]}
    with pytest.raises(fcgrasp.RunFailed) as e:
        fcgrasp.run_pipeline({**small, "object": flat})
    assert isinstance(e.value.cause, fcgrasp.InputError) and e.value.stage == "object"
    assert seen == [("start", "ev"), ("failed", "InputError")]


def test_plugins_named_in_yaml_and_duplicate_names(tmp_path: Path) -> None:
    cfg = {**SMALL, "plugins": ["yaml_plugin"], "rank": {"metric": "first-index", "top": 2}}
    res = fcgrasp.run_pipeline(cfg)
    assert res.grasps.triples[res.top[0], 0] == res.grasps.triples[:, 0].min()
    with pytest.raises(PluginError, match="cannot import module 'no_such_mod'"):
        load_plugin_modules(["no_such_mod"])
    load_plugin_modules(["dup_plugin"])
    # the clashing name is an error naming both plugins; every other name still works
    with pytest.raises(
        PluginError,
        match=r"rank.metric: metrics name 'triangle-area' is registered by both plugin "
        r"'builtin_metrics' and plugin 'dup_plugin'",
    ):
        fcgrasp.run_pipeline({**SMALL, "rank": {"metric": "triangle-area"}})
    assert "triangle-area" not in registry("metrics") and "epsilon" in registry("metrics")
    assert fcgrasp.run_pipeline({**SMALL, "rank": {"metric": "epsilon"}}).grasps.scores.size


def test_example_plugin_is_an_installed_distribution(tmp_path: Path) -> None:
    reg = registry("metrics")["perimeter"]
    assert reg.distribution.startswith("fcgrasp-example")
    cfg = {
        **SMALL,
        "rank": {"metric": "perimeter", "top": 1, "options": {"perimeter": {"scale": 2.0}}},
    }
    res = fcgrasp.run_pipeline(cfg)
    p = res.contacts.points[res.grasps.triples[res.top[0]]]
    per = sum(np.linalg.norm(p[a] - p[a - 1]) for a in range(3))
    assert res.grasps.scores[res.top[0]] == pytest.approx(2 * per)


def test_cli_run_validate_plugins(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # the CLI logs every run under ./runs
    p = write(tmp_path, {**SMALL, "name": "tiny"})
    assert main(["run", str(p), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "run tiny: n = 12 contacts" in out and "top" in out
    assert main(["validate", str(p)]) == 0
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "perimeter" in out and "fcgrasp-example 0.1.0" in out and "bruteforce" in out


def test_cli_errors_are_one_line_without_traceback(tmp_path: Path) -> None:
    bad = write(tmp_path, {"contacts": {"count": "x"}})
    exe = Path(sys.executable).parent / "fcgrasp"
    for args in ([str(bad)], [str(tmp_path / "missing.yaml")]):
        r = subprocess.run([str(exe), "run", *args], capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 2
        assert r.stderr.startswith("fcgrasp: error: ") and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
    r = subprocess.run([str(exe), "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "contacts.count" in r.stderr
