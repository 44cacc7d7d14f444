"""Faults of a batch, each made to happen for real: the driver killed (SIGKILL), interrupted
(SIGINT to the process group, as a terminal sends Ctrl-C) or terminated (SIGTERM) mid-batch,
a file-size limit (``RLIMIT_FSIZE``) failing the objects' logs or the summary, and the
temporary file of a killed single run. After each, running the same command again gives
every object ok, each row once, and no temporary file anywhere under the output folder.

(The Ray worker node lost mid-batch is in tests/test_batch_ray_cluster.py, on a two-node
cluster.)
The objects are small on purpose: what is tested is the batch's machinery, and the
``slow`` scripts of the test plugin keep a batch running long enough to be hit mid-way.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from fcgrasp.batch import journal_path, read_summary

TESTS = Path(__file__).parent
DATA = TESTS / "data" / "batch"
FCGRASP = Path(sys.executable).with_name("fcgrasp")
ENV = {**os.environ, "PYTHONPATH": str(TESTS / "plugins")}
N = 30  # contacts per object


def _config(folder: Path, batch: str = "") -> Path:
    cfg = folder / "faults.yaml"
    text = (
        "object: {type: test-script, file: x.job}\n"
        f"contacts: {{count: {N}, seed: 0}}\nrank: {{metric: epsilon, top: 3}}\n"
        "plugins: [batch_plugin]\n"
    )
    cfg.write_text(text + (f"batch: {batch}\n" if batch else ""))
    return cfg


def _objects(folder: Path, slow: int, seconds: float = 0.5) -> list[str]:
    """``slow`` ok objects that take ``seconds`` each, and one real mesh."""
    jobs = folder / "objects"
    jobs.mkdir()
    objs = []
    for i in range(slow):
        (jobs / f"slow{i}.job").write_text(f"slow {seconds}")
        objs.append(str(jobs / f"slow{i}.job"))
    mesh = sorted((DATA / "meshes").glob("*.obj"))[0]
    (jobs / mesh.name).write_bytes(mesh.read_bytes())
    return sorted([*objs, str(jobs / mesh.name)])


def _command(cfg: Path, objs: list[str], out: Path) -> list[str]:
    return [str(FCGRASP), "batch", str(cfg), "--objects", *objs, "--out", str(out)]


def _temporary(out: Path) -> list[str]:
    """Every temporary file under ``out``, hidden or not."""
    return sorted(str(p) for p in out.rglob("*") if p.name.endswith(".part"))


def _group_gone(pgid: int, within: float = 30.0) -> bool:
    """True once no process of the group is left (workers, forkserver, resource tracker)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < within:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def _rows_so_far(summary: Path) -> list[dict]:
    try:
        return read_summary(summary)
    except Exception:  # not written yet
        return []


def _assert_complete_rerun(cmd: list[str], objs: list[str], out: Path) -> None:
    """The same command again: exit 0, every object ok, one row each, nothing temporary."""
    again = subprocess.run(cmd + ["--quiet"], env=ENV, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stdout + again.stderr
    assert again.stderr == "", again.stderr
    table = pq.read_table(out / "summary.parquet")  # the file itself, as any reader sees it
    assert sorted(table["object"].to_pylist()) == objs  # each object once
    assert set(table["status"].to_pylist()) == {"ok"}
    assert _temporary(out) == []
    assert not journal_path(out / "summary.parquet").exists()


@pytest.mark.parametrize(
    ("sig", "target", "code"),
    [
        (signal.SIGKILL, "driver", -signal.SIGKILL),
        (signal.SIGINT, "group", 130),
        (signal.SIGTERM, "driver", 143),
        (signal.SIGTERM, "group", 143),
    ],
    ids=["sigkill-driver", "sigint-group", "sigterm-driver", "sigterm-group"],
)
def test_driver_stopped_mid_batch_then_the_same_command_finishes(tmp_path, sig, target, code):
    cfg = _config(tmp_path)
    objs = _objects(tmp_path, slow=6)
    out = tmp_path / "out"
    cmd = _command(cfg, objs, out) + ["--workers", "2"]
    proc = subprocess.Popen(
        cmd + ["--quiet"],
        env=ENV,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a shell's background job ignores SIGINT, and its children inherit that: undo it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    summary = out / "summary.parquet"
    t0 = time.monotonic()
    while len(_rows_so_far(summary)) < 2 and time.monotonic() - t0 < 240:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    seen = len(_rows_so_far(summary))
    assert 2 <= seen < len(objs), "the batch ended before the signal; make it longer"
    if target == "group":
        os.killpg(proc.pid, sig)
    else:
        os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert _group_gone(proc.pid), "a worker outlived the batch"
    if sig == signal.SIGKILL:
        assert err == ""
    else:  # stopped by the batch itself: one line, and nothing temporary left
        what = "interrupted" if sig == signal.SIGINT else "terminated"
        assert err.startswith(f"fcgrasp: {what} (the summary keeps"), err
        assert err.count("\n") == 1, err
        assert _temporary(out) == []
    rows = read_summary(summary)  # complete and readable, every finished row in it
    assert seen <= len(rows) < len(objs) + 1
    assert len({r["object"] for r in rows}) == len(rows)
    _assert_complete_rerun(cmd, objs, out)


def _fsize_limit(limit: int):
    def preexec() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))

    return preexec


def test_logs_over_a_file_size_limit_fail_their_rows_the_summary_is_complete(tmp_path):
    """``RLIMIT_FSIZE`` of 16 kB on the batch and its workers: every object's log (about
    28 kB) and the plot (about 26 kB) fail, the summary (a few kB) is written."""
    cfg = _config(tmp_path)
    objs = _objects(tmp_path, slow=3, seconds=0)
    out = tmp_path / "out"
    cmd = _command(cfg, objs, out) + ["--workers", "2"]
    proc = subprocess.run(
        cmd + ["--quiet"],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_fsize_limit(16_000),
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    rows = read_summary(out / "summary.parquet")
    assert sorted(r["object"] for r in rows) == objs
    for row in rows:
        assert row["status"] == "failed" and row["log"] is None
        err = row["error"]
        assert "[Errno 27] File too large" in err and str(out / "logs") in err, err
        assert "\n" not in err
    failed = [x for x in proc.stdout.splitlines() if x.startswith("  failed: ")]
    assert len(failed) == len(objs)
    assert proc.stderr.splitlines() == [
        f"fcgrasp: warning: {out / 'summary.png'}: cannot write the plot: [Errno 27] File too large"
    ]
    assert not (out / "summary.png").exists()
    assert _temporary(out) == [] and list((out / "logs").iterdir()) == []
    _assert_complete_rerun(cmd, objs, out)


def test_summary_over_a_file_size_limit_is_one_line_and_the_last_summary_stays(tmp_path):
    """The batch's own process gets a 2 kB file-size limit after two objects (the workers,
    started before, keep theirs): the next summary rewrite fails."""
    cfg = _config(tmp_path, batch="{executor: limit-after, options: {after: 2, limit: 2000}}")
    objs = _objects(tmp_path, slow=6, seconds=0.2)
    out = tmp_path / "out"
    cmd = _command(cfg, objs, out) + ["--workers", "2"]
    proc = subprocess.run(cmd + ["--quiet"], env=ENV, capture_output=True, text=True, timeout=300)
    summary = out / "summary.parquet"
    assert proc.returncode == 2, proc.stdout + proc.stderr
    line = f"fcgrasp: error: {summary}: cannot write the batch summary: "
    assert proc.stderr.startswith(line) and proc.stderr.count("\n") == 1, proc.stderr
    assert "File too large" in proc.stderr
    assert _temporary(out) == []
    table = pq.read_table(summary)  # the last complete rewrite, readable as it is
    assert 1 <= table.num_rows < len(objs)
    rows = read_summary(summary)  # with the journal: every row finished before the failure
    assert 2 <= len(rows) < len(objs) and {r["status"] for r in rows} == {"ok"}
    assert set(table["object"].to_pylist()) <= {r["object"] for r in rows}
    _assert_complete_rerun(_command(_config(tmp_path), objs, out) + ["--workers", "2"], objs, out)


WATCH = """
import sys
import fcgrasp

@fcgrasp.hookimpl(trylast=True)
def fcgrasp_stage_finished(run, stage, result, seconds):
    print(f"finished {stage}", file=sys.stderr, flush=True)
"""

HOLD = """
import sys, time
from fcgrasp._atomic import temp_beside
file, tmp = temp_beside(sys.argv[1])
print(tmp, flush=True)
time.sleep(600)
"""


def test_a_killed_runs_temporary_log_is_removed_by_the_next_run_there(tmp_path):
    """``fcgrasp run`` killed (SIGKILL) mid-run leaves its hidden ``.part`` log; the next run
    writing to that folder removes it, and leaves the one a live process is writing."""
    (tmp_path / "stagewatch.py").write_text(WATCH)
    cfg = tmp_path / "long.yaml"
    cfg.write_text("name: long\ncontacts: {count: 1000}\nplugins: [stagewatch]\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.Popen(
        [str(FCGRASP), "run", str(cfg), "--out", str(tmp_path / "long.mcap"), "--quiet"],
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    for line in proc.stderr:  # the log is open once a stage has finished
        if line.strip() == "finished fans":
            break
    proc.kill()
    proc.wait(timeout=60)
    stale = _temporary(tmp_path)
    assert len(stale) == 1 and Path(stale[0]).name.startswith(".long.mcap."), stale
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(tmp_path / "live.mcap")], stdout=subprocess.PIPE, text=True
    )
    try:
        live = holder.stdout.readline().strip()
        assert Path(live).exists()
        short = tmp_path / "short.yaml"
        short.write_text("name: short\ncontacts: {count: 30}\n")
        run = subprocess.run(
            [str(FCGRASP), "run", str(short), "--out", str(tmp_path / "short.mcap"), "--quiet"],
            capture_output=True,
            text=True,
            env=env,
            cwd=tmp_path,
            timeout=300,
        )
        assert run.returncode == 0, run.stderr
        assert _temporary(tmp_path) == [live]  # the killed run's file is gone, the live one kept
    finally:
        holder.kill()
        holder.wait()
    assert (tmp_path / "short.mcap").exists() and not (tmp_path / "long.mcap").exists()


PYBIND_INTERRUPTED = """
try:
    raise KeyboardInterrupt  # Ctrl-C while a compiled extension initialises...
except KeyboardInterrupt as exc:  # ...reaches Python as pybind11 reports it
    raise ImportError("initialization failed") from exc
"""


@pytest.mark.parametrize("command", ["run", "batch"])
def test_ctrl_c_inside_an_extensions_initialisation_is_an_interrupt(tmp_path, capsys, command):
    """A Ctrl-C during a plugin's import that a compiled extension turns into ImportError
    (seen in the batch's Ctrl-C loop: the command went on, and the whole batch ran)."""
    from fcgrasp._cli import main

    (tmp_path / "ext_init_interrupted.py").write_text(PYBIND_INTERRUPTED)
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        "name: c\nobject: {type: polygon, file: p.csv}\ncontacts: {count: 30}\n"
        "plugins: [ext_init_interrupted]\n"
    )
    (tmp_path / "p.csv").write_text("x,y\n0,0\n2,0\n2,1\n0,1\n")
    if command == "run":
        args = ["run", str(cfg), "--out", str(tmp_path / "r.mcap"), "--quiet"]
    else:
        args = ["batch", str(cfg), "--objects", str(tmp_path / "p.csv"), "--out", str(tmp_path)]
    assert main([*args, "--quiet"] if command == "batch" else args) == 130
    err = capsys.readouterr().err
    assert err.startswith("fcgrasp: interrupted") and err.count("\n") == 1, err
    assert not (tmp_path / "r.mcap").exists() and not (tmp_path / "summary.parquet").exists()
