"""A run-event hook that raises never loses the run's log: the MCAP
is completed (status failed naming the plugin, or for an observer failing after the result
exists, finished with the failure recorded), no ``.part`` file is left, and the CLI prints
one line naming the plugin and its distribution."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from fcgrasp import read_run_log

EXE = str(Path(sys.executable).parent / "fcgrasp")
SMALL = "contacts: {count: 12}\nclosure: {enumerator: bruteforce}\nplugins: [boom]\n"
PLUGIN = """
import fcgrasp

@fcgrasp.hookimpl
def {hook}({args}):
    raise RuntimeError("boom in {hook}")
"""
HOOKS = {
    "fcgrasp_run_started": "run",
    "fcgrasp_stage_finished": "run, stage, result, seconds",
    "fcgrasp_run_finished": "run, result",
}


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    procs = {}
    for hook, args in HOOKS.items():
        d = tmp_path_factory.mktemp(hook)
        (d / "boom.py").write_text(PLUGIN.format(hook=hook, args=args))
        (d / "cfg.yaml").write_text(SMALL)
        cmd = [EXE, "run", "cfg.yaml", "--quiet", "--out", "run.mcap"]
        procs[hook] = (d, subprocess.Popen(cmd, cwd=d, stderr=subprocess.PIPE, text=True))
    out = {}
    for hook, (d, p) in procs.items():
        _, err = p.communicate(timeout=120)
        out[hook] = (d, p.returncode, err)
    return out


@pytest.mark.parametrize("hook", list(HOOKS))
def test_a_raising_hook_keeps_the_log_whole(outcomes, hook: str) -> None:
    d, code, err = outcomes[hook]
    assert code == 2 and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert f"plugin 'boom': {hook} raised RuntimeError: boom in {hook}" in err, err
    assert (
        sorted(p.name for p in d.iterdir() if p.suffix == ".part" or p.name.startswith(".")) == []
    )
    log = read_run_log(d / "run.mcap")
    if hook == "fcgrasp_run_finished":  # the result existed: finished, the failure recorded
        assert log.status == "finished" and log.grasps is not None
        assert "status finished, the failure recorded" in err
    else:
        assert log.status == "failed" and f"boom in {hook}" in log.error
        assert log.failed_stage == ("start" if hook == "fcgrasp_run_started" else "object")
        assert "status failed" in err


def test_run_finished_failure_is_in_the_status_record(outcomes) -> None:
    from mcap.reader import make_reader

    d, _, _ = outcomes["fcgrasp_run_finished"]
    import json

    with open(d / "run.mcap", "rb") as f:
        status = [
            json.loads(m.data)
            for _, c, m in make_reader(f).iter_messages()
            if c.topic == "/fcgrasp/status"
        ]
    line = "plugin 'boom': fcgrasp_run_finished raised RuntimeError: boom in fcgrasp_run_finished"
    assert status[0]["plugin_failures"] == [line]
    assert read_run_log(d / "run.mcap").plugin_failures == (line,)  # the reader shows it too
