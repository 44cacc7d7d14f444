"""Ctrl-C during a run: one line, exit 130, the log completed (status failed), no .part file.

A real ``fcgrasp run`` subprocess gets SIGINT while a chosen stage is computing: a tiny
observer plugin (named under ``plugins:``, next to the config) prints each finished stage,
so the test knows which stage is running when it sends the signal. The closure and rank
stages are the long ones (object, contacts and fans take milliseconds). How fast the run
answers is measured outside the suite (docs/benchmarks.md has no timed claims from here);
the timeout below only keeps a hung run from hanging the suite.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fcgrasp import read_run_log

FCGRASP = Path(sys.executable).with_name("fcgrasp")
WATCH = """
import sys
import fcgrasp

@fcgrasp.hookimpl(trylast=True)  # after the logger has written the stage
def fcgrasp_stage_finished(run, stage, result, seconds):
    print(f"finished {stage}", file=sys.stderr, flush=True)
"""


# Runs whose interrupted stage lasts seconds on an idle machine, so that the signal sent
# 0.3 s after the stage before it lands inside it: closure of 1,000 contacts; the rank
# stage of 400 contacts with a slow metric.
LONG = {
    "fans": "contacts: {count: 1000}\n",
    "closure": "contacts: {count: 400}\nrank: {metric: friction-margin}\n",
}


COMMANDS = {"script": [str(FCGRASP)], "module": [sys.executable, "-m", "fcgrasp"]}


@pytest.mark.parametrize("command", ["script", "module"])
@pytest.mark.parametrize("after", ["fans", "closure"])  # interrupts closure, then rank
def test_sigint_in_a_long_stage_is_one_line_and_a_complete_log(
    tmp_path: Path, after, command
) -> None:
    (tmp_path / "stagewatch.py").write_text(WATCH)
    cfg = tmp_path / "long.yaml"
    cfg.write_text(f"name: long\n{LONG[after]}plugins: [stagewatch]\n")
    out = tmp_path / "long.mcap"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.Popen(
        [*COMMANDS[command], "run", str(cfg), "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
        # a shell's background job ignores SIGINT, and its children inherit that: undo it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    lines = []
    for line in proc.stderr:  # read until the stage before the target has finished
        lines.append(line)
        if line.strip() == f"finished {after}":
            break
    assert lines and lines[-1].strip() == f"finished {after}", "".join(lines)
    time.sleep(0.3)  # inside the next stage
    assert proc.poll() is None, "the run ended before the signal; make it longer"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    rest = [x for x in err.splitlines() if x.strip() and not x.startswith("finished ")]
    assert proc.returncode == 130, err
    assert len(rest) == 1 and rest[0].startswith("fcgrasp: interrupted"), err
    assert not list(tmp_path.glob("*.part")), "a temporary log was left behind"
    log = read_run_log(out)
    assert log.status == "failed"
    assert log.failed_stage == {"fans": "closure", "closure": "rank"}[after]


SELF_INTERRUPT = """
import os, signal, time
import fcgrasp

@fcgrasp.hookimpl
def fcgrasp_run_finished(run, result):  # before the logger's (trylast) completes the log
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.2)  # a KeyboardInterrupt would come here if the signal were not held
"""


def test_sigint_while_the_finished_run_is_logged_keeps_the_log(tmp_path: Path) -> None:
    """A Ctrl-C after the last stage waits for the log: complete, status finished, exit 130."""
    (tmp_path / "selfint.py").write_text(SELF_INTERRUPT)
    cfg = tmp_path / "short.yaml"
    cfg.write_text("name: short\ncontacts: {count: 60}\nplugins: [selfint]\n")
    out = tmp_path / "short.mcap"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run(
        [str(FCGRASP), "run", str(cfg), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert proc.returncode == 130, proc.stderr
    assert len(lines) == 1 and lines[0].startswith("fcgrasp: interrupted at stage finish"), lines
    assert "status finished" in lines[0]
    assert not list(tmp_path.glob("*.part"))
    log = read_run_log(out)
    assert log.status == "finished"


HANDLER = """
import signal
import sys
import fcgrasp

@fcgrasp.hookimpl
def fcgrasp_run_started(run):
    print("handler", signal.getsignal(signal.SIGINT).__qualname__, file=sys.stderr, flush=True)
"""


@pytest.mark.parametrize(
    "command", [[str(FCGRASP)], [sys.executable, "-m", "fcgrasp"], [sys.executable, "-mfcgrasp"]]
)
def test_the_command_and_python_m_fcgrasp_handle_ctrl_c_alike(tmp_path: Path, command) -> None:
    """``python -m fcgrasp`` is the command too: its runs get the SIGINT handler that keeps
    a KeyboardInterrupt out of numba's machinery (fcgrasp._startup), not Python's default."""
    (tmp_path / "handler_probe.py").write_text(HANDLER)
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text("name: tiny\ncontacts: {count: 30}\nplugins: [handler_probe]\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run(
        [*command, "run", str(cfg), "--out", str(tmp_path / "t.mcap"), "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "handler _interrupt" in proc.stderr.splitlines(), proc.stderr


def test_a_program_importing_fcgrasp_keeps_its_own_ctrl_c() -> None:
    code = "import signal, fcgrasp; print(signal.getsignal(signal.SIGINT).__qualname__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "default_int_handler", out.stderr
