"""What a new user meets in the first hour (issue 23): flags where they are typed, one flag per
meaning, friction as an angle, clear words for a wrong file, ``validate`` on batch templates."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from fcgrasp import ConfigError
from fcgrasp._cli import main
from fcgrasp.plugins import reset

SMALL = {"contacts": {"count": 12}, "closure": {"enumerator": "bruteforce"}}


@pytest.fixture(autouse=True)
def fresh_plugins():
    reset()
    yield
    reset()


def write(tmp_path: Path, data, name: str = "cfg.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return p


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_before_or_after_the_subcommand_shows_the_traceback(tmp_path, where) -> None:
    bad = write(tmp_path, {"contacts": {"count": 2}})
    argv = ["--debug", "run", str(bad)] if where == "before" else ["run", str(bad), "--debug"]
    with pytest.raises(ConfigError, match="contacts.count"):
        main(argv)
    assert main(["run", str(bad)]) == 2  # without it: one line, status 2


@pytest.mark.parametrize("command", ["validate", "plugins", "example-echo"])
def test_debug_after_any_subcommand_is_accepted(tmp_path, capsys, command) -> None:
    cfg = write(tmp_path, SMALL)
    argv = {"validate": [str(cfg)], "plugins": [], "example-echo": ["hi"]}[command]
    assert main([command, *argv, "--debug"]) == 0
    assert "error" not in capsys.readouterr().err


@pytest.fixture
def little_memory(monkeypatch):
    """A machine of 1 kB: every run's memory estimate exceeds it."""
    monkeypatch.setattr("fcgrasp._budget.machine_memory", lambda: 1000)


def test_run_force_overwrites_the_log_but_keeps_the_memory_check(
    tmp_path, capsys, little_memory
) -> None:
    cfg, out = write(tmp_path, SMALL), tmp_path / "run.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--force"]) == 2
    err = capsys.readouterr().err
    assert "more than this machine's" in err and "--ignore-memory to run anyway" in err
    assert not out.exists()


def test_run_ignore_memory_runs_but_does_not_overwrite(tmp_path, capsys, little_memory) -> None:
    cfg, out = write(tmp_path, SMALL), tmp_path / "run.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--ignore-memory"]) == 0
    assert out.stat().st_size > 0
    capsys.readouterr()
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--ignore-memory"]) == 2
    assert "exists" in capsys.readouterr().err
    flags = ["--ignore-memory", "--force"]
    assert main(["run", str(cfg), "--quiet", "--out", str(out), *flags]) == 0


def test_validate_ignore_memory(tmp_path, capsys, little_memory) -> None:
    cfg = write(tmp_path, SMALL)
    assert main(["validate", str(cfg)]) == 2
    assert "--ignore-memory" in capsys.readouterr().err
    assert main(["validate", str(cfg), "--ignore-memory"]) == 0
