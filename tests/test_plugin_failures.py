"""One broken or clashing plugin never takes the others down, and is named in one line.

Each broken plugin here is a real installed distribution: a ``.dist-info`` folder with an
``entry_points.txt`` in the ``fcgrasp`` group, next to its module, in a folder put on
``sys.path``; the plugin manager finds it through ``importlib.metadata`` like any other.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from fcgrasp import PluginError, plugins
from fcgrasp._cli import main
from fcgrasp.config import load_config

SMALL = {"contacts": {"count": 12}, "closure": {"enumerator": "bruteforce"}}


def install(site: Path, dist: str, module: str, source: str) -> None:
    """A minimal installed distribution ``dist`` 0.1 whose ``fcgrasp`` entry point is ``module``."""
    (site / f"{module}.py").write_text(textwrap.dedent(source))
    info = site / f"{dist.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[fcgrasp]\n{module} = {module}\n")


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A site folder on sys.path, and a fresh plugin manager before and after."""
    d = tmp_path / "site"
    d.mkdir()
    monkeypatch.syspath_prepend(str(d))
    monkeypatch.chdir(tmp_path)  # the CLI logs runs under ./runs
    plugins.reset()
    yield d
    plugins.reset()
    for name, module in list(sys.modules.items()):  # the next test writes other sources
        if str(getattr(module, "__file__", "") or "").startswith(str(tmp_path)):
            del sys.modules[name]


def config(tmp_path: Path, **over) -> Path:
    p = tmp_path / "cfg.yaml"
    p.write_text(yaml.safe_dump({**SMALL, **over}))
    return p


BROKEN = "raise RuntimeError('this plugin is broken')\n"
CLASH = """
import fcgrasp

@fcgrasp.hookimpl
def register_metrics(register):
    register("epsilon", lambda fans, triples: triples[:, 0] * 0.0)
"""


def test_broken_and_clashing_plugins_leave_the_rest_working(site, tmp_path, capsys):
    install(site, "broken-dist", "broken_fcgrasp_mod", BROKEN)
    install(site, "clash-dist", "clash_fcgrasp_mod", CLASH)
    cfg = config(tmp_path, rank={"metric": "triangle-area"})

    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "triangle-area" in out and "perimeter" in out  # the others are all listed
    problems = out.split("problems:\n", 1)[1].splitlines()
    assert any(
        "plugin 'broken_fcgrasp_mod' (broken-dist 0.1): cannot load entry point "
        "'broken_fcgrasp_mod': RuntimeError: this plugin is broken" in line
        for line in problems
    )
    (clash,) = [line for line in problems if "'epsilon' is registered by both" in line]
    assert "plugin 'builtin_metrics'" in clash and "plugin 'clash_fcgrasp_mod'" in clash

    assert main(["validate", str(cfg)]) == 0
    io = capsys.readouterr()
    assert io.out.startswith(f"{cfg}: ok (object ")
    warnings = io.err.splitlines()
    assert all(w.startswith("fcgrasp: warning: plugin") or "epsilon" in w for w in warnings)
    assert any("broken-dist 0.1" in w for w in warnings)

    assert main(["run", str(cfg), "--quiet"]) == 0  # uses none of their names
    assert "K = " in capsys.readouterr().out

    # the clashing name itself: one line naming both plugins, exit 2
    assert main(["run", str(config(tmp_path, rank={"metric": "epsilon"})), "--quiet"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("fcgrasp: error: rank.metric: metrics name 'epsilon' is registered")
    assert "plugin 'builtin_metrics'" in err[0] and "plugin 'clash_fcgrasp_mod'" in err[0]


def test_wrong_signature_and_misspelled_hook_are_one_line_each(site, capsys):
    install(
        site,
        "sig-dist",
        "sig_fcgrasp_mod",
        """
        import fcgrasp

        @fcgrasp.hookimpl
        def register_metrics(reg):
            reg("never", lambda fans, triples: None)
        """,
    )
    install(
        site,
        "typo-dist",
        "typo_fcgrasp_mod",
        """
        import fcgrasp

        @fcgrasp.hookimpl
        def register_metric(register):
            register("typo-metric", lambda fans, triples: None)
        """,
    )
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    problems = out.split("problems:\n", 1)[1].splitlines()
    assert len(problems) == 2
    assert problems[0].strip() == (
        "plugin 'sig_fcgrasp_mod' (sig-dist 0.1): register_metrics(reg) does not match the "
        "hook register_metrics(register): no argument 'reg'"
    )
    assert problems[1].strip() == (
        "plugin 'typo_fcgrasp_mod' (typo-dist 0.1): 'register_metric' is not an fcgrasp hook "
        "(did you mean 'register_metrics'?)"
    )
    assert "never" not in out and "typo-metric" not in out


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("return [1.0, 2.0]", "'bad-metric' returned shape (2,), expected ("),
        ("return 'abc'", "'bad-metric' returned str ("),
        ("return triples.astype(float)", "'bad-metric' returned shape ("),
    ],
)
def test_wrong_result_names_the_plugin(site, tmp_path, capsys, body, expected):
    install(
        site,
        "badret-dist",
        "badret_fcgrasp_mod",
        f"""
        import fcgrasp

        def bad(fans, triples):
            {body}

        @fcgrasp.hookimpl
        def register_metrics(register):
            register("bad-metric", bad)
        """,
    )
    cfg = config(tmp_path, rank={"metric": "bad-metric"})
    assert main(["run", str(cfg), "--quiet"]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("fcgrasp: error: plugin 'badret_fcgrasp_mod' (badret-dist 0.1): ")
    assert expected in line


def test_raising_register_hook_loses_only_that_plugin(site, tmp_path, capsys):
    install(
        site,
        "raise-dist",
        "raise_fcgrasp_mod",
        """
        import fcgrasp

        @fcgrasp.hookimpl
        def register_testers(register):
            register("half", lambda fans, triples: None)
            raise KeyError("oops")
        """,
    )
    assert "half" not in plugins.registry("testers") and "exact" in plugins.registry("testers")
    assert plugins.problems() == [
        "plugin 'raise_fcgrasp_mod' (raise-dist 0.1): register_testers raised KeyError: 'oops'"
    ]


def test_config_folder_module_is_found_first_and_errors_name_the_file(site, tmp_path, capsys):
    lab = tmp_path / "lab"
    lab.mkdir()
    (lab / "near_fcgrasp_plugin.py").write_text(
        textwrap.dedent(
            """
            import fcgrasp

            @fcgrasp.hookimpl
            def register_metrics(register):
                register("near", lambda fans, triples: -triples[:, 2].astype(float))
            """
        )
    )
    cfg = lab / "run.yaml"
    cfg.write_text(
        yaml.safe_dump({**SMALL, "plugins": ["near_fcgrasp_plugin"], "rank": {"metric": "near"}})
    )
    assert main(["run", str(cfg), "--quiet"]) == 0
    assert "near" in plugins.registry("metrics")

    bad = lab / "bad.yaml"
    bad.write_text(yaml.safe_dump({**SMALL, "plugins": ["near_fcgrasp_plugin", "nowhere_mod"]}))
    with pytest.raises(PluginError, match=rf"^{bad}: plugins\[1\]: cannot import module"):
        load_config(bad)
    assert main(["validate", str(bad)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"fcgrasp: error: {bad}: plugins[1]: cannot import module 'nowhere_mod'")

    (lab / "typo_near.py").write_text(
        "import fcgrasp\n\n@fcgrasp.hookimpl\ndef register_metric(register):\n    pass\n"
    )
    typo = lab / "typo.yaml"
    typo.write_text(yaml.safe_dump({**SMALL, "plugins": ["typo_near"]}))
    assert main(["validate", str(typo)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line == (
        f"fcgrasp: error: {typo}: plugins[0]: plugin 'typo_near': 'register_metric' is not an "
        "fcgrasp hook (did you mean 'register_metrics'?)"
    )


def _run_and_read(cfg: Path, out: Path, capsys) -> tuple[int, list[str], object]:
    from fcgrasp import read_run_log

    code = main(["run", str(cfg), "--quiet", "--out", str(out)])
    err = capsys.readouterr().err.splitlines()
    assert [p.name for p in out.parent.iterdir() if p.name.endswith(".part")] == []
    return code, err, read_run_log(out)


def test_raising_register_hook_keeps_the_runs_log(site, tmp_path, capsys):
    """A run that needs a name of a plugin whose register hook raised fails with its log
    completed (status failed, naming the plugin) and one line naming plugin and
    distribution; a run that needs none of its names runs, the problem in its log."""
    install(
        site,
        "raise-dist",
        "raise_fcgrasp_mod",
        """
        import fcgrasp

        @fcgrasp.hookimpl
        def register_metrics(register):
            raise RuntimeError("no metrics today")
        """,
    )
    problem = "plugin 'raise_fcgrasp_mod' (raise-dist 0.1): register_metrics raised RuntimeError"
    code, err, log = _run_and_read(
        config(tmp_path, rank={"metric": "mine"}), tmp_path / "a.mcap", capsys
    )
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("fcgrasp: error: ") and problem in err[0]
    assert "unknown metric 'mine'" in err[0] and "status failed" in err[0]
    assert log.status == "failed" and log.failed_stage == "start" and problem in log.error

    code, err, log = _run_and_read(config(tmp_path), tmp_path / "b.mcap", capsys)
    assert code == 0 and err == [f"fcgrasp: warning: {problem}: no metrics today"]
    assert log.status == "finished" and log.messages == [
        ("warning", f"{problem}: no metrics today")
    ]


def test_raising_log_hook_is_contained(site, tmp_path, capsys):
    """An ``fcgrasp_log`` implementation that raises does not fail the stage that logged:
    the run finishes, the MCAP logger still records the message and the failure, and the
    CLI prints one line naming plugin and distribution (exit 2)."""
    install(
        site,
        "loud-dist",
        "loud_fcgrasp_mod",
        """
        import fcgrasp
        from fcgrasp import events

        def chatty(fans, triples):
            events.log("info", "scoring")
            events.log("info", "scored")
            return triples[:, 0] * 0.0

        @fcgrasp.hookimpl
        def register_metrics(register):
            register("chatty", chatty)

        @fcgrasp.hookimpl
        def fcgrasp_log(run, level, message):
            raise ValueError("cannot log " + message)
        """,
    )
    code, err, log = _run_and_read(
        config(tmp_path, rank={"metric": "chatty"}), tmp_path / "c.mcap", capsys
    )
    failure = (
        "plugin 'loud_fcgrasp_mod' (loud-dist 0.1): fcgrasp_log raised ValueError: cannot log "
        "scoring"
    )
    where = f"log {tmp_path / 'c.mcap'}: status finished, the failure recorded"
    assert code == 2 and err == [f"fcgrasp: error: {failure} ({where})"]
    assert log.status == "finished" and log.grasps is not None
    assert log.messages == [("info", "scoring"), ("info", "scored")]  # the logger heard both
