"""The batch's bookkeeping without running objects: the summary's journal and rewrites, the
per-extension configs, the progress lines off a terminal, stale temporary files."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from fcgrasp import load_config
from fcgrasp._atomic import sweep_stale, temp_beside
from fcgrasp.batch import (
    COLUMNS,
    BatchProgress,
    Summary,
    _summary,
    journal_path,
    object_config,
    read_summary,
)
from fcgrasp.batch._runner import _ObjectConfigs
from fcgrasp.config import packaged_config_path


def _row(i: int, status: str = "ok") -> dict:
    ok = status == "ok"
    return {
        **dict.fromkeys(COLUMNS),  # the columns a planar object leaves null (top_3d, ...)
        "object": f"/d/obj-{i:04d}.csv",
        "status": status,
        "error": None if ok else f"/d/obj-{i:04d}.csv: broken",
        "n": 8 if ok else None,
        "K": 3 * i if ok else None,
        "two_finger_pairs": 1 if ok else None,
        "seconds": 0.1 * i,
        "best_score": 0.25 if ok else None,
        "top": [[0, 1, 2]] if ok else None,
        "log": f"/o/logs/obj-{i:04d}.mcap",
    }


def test_every_row_is_journaled_and_the_summary_rewritten_when_due(tmp_path, monkeypatch):
    path = tmp_path / "summary.parquet"
    monkeypatch.setattr(_summary, "REWRITE_RATIO", 1e9)  # after the first: never due
    s = Summary(path)
    for i in range(5):
        s.add(_row(i, "failed" if i == 3 else "ok"))
    assert pq.read_table(path).num_rows == 1  # the first row's rewrite only
    lines = journal_path(path).read_bytes().splitlines()
    assert [json.loads(x)["object"] for x in lines] == [f"/d/obj-{i:04d}.csv" for i in (1, 2, 3, 4)]
    assert read_summary(path) == [_row(i, "failed" if i == 3 else "ok") for i in range(5)]
    s.close()  # the end of a batch: everything in the file, no journal
    assert pq.read_table(path).to_pylist() == [
        _row(i, "failed" if i == 3 else "ok") for i in range(5)
    ]
    assert not journal_path(path).exists()


def test_a_crash_leaves_a_complete_summary_and_the_journal_folds_in(tmp_path, monkeypatch):
    """A driver killed mid-batch: no close(); the journal's last line torn by the crash."""
    path = tmp_path / "summary.parquet"
    monkeypatch.setattr(_summary, "REWRITE_RATIO", 1e9)
    s = Summary(path)
    for i in range(4):
        s.add(_row(i))
    s.add({**_row(1), "status": "failed", "error": "again", "K": None})  # a rerun's row wins
    with open(journal_path(path), "ab") as f:
        f.write(b'{"object": "/d/torn.csv", "sta')  # the write the crash cut
    del s
    assert pq.read_table(path).num_rows == 1  # complete, readable, up to its last rewrite
    rows = read_summary(path)
    assert [r["object"] for r in rows] == [f"/d/obj-{i:04d}.csv" for i in range(4)]
    assert rows[1]["status"] == "failed" and rows[1]["error"] == "again"
    again = Summary(path)  # the next batch on the folder
    assert set(again.rows) == {r["object"] for r in rows}
    again.close()
    assert pq.read_table(path).to_pylist() == rows and not journal_path(path).exists()


def test_a_journal_alone_is_a_summary(tmp_path):
    path = tmp_path / "summary.parquet"
    journal_path(path).write_text(json.dumps(_row(7)) + "\n")
    assert read_summary(path) == [_row(7)]
    with pytest.raises(Exception, match="cannot read the batch summary"):
        read_summary(tmp_path / "none.parquet")


def test_rewrites_stay_a_small_share_of_the_time(tmp_path, monkeypatch):
    """With the real ratio, the time between two rewrites is at least 39 times a rewrite:
    rows arriving faster than that are journaled only (here: all but the first)."""
    path = tmp_path / "summary.parquet"
    s = Summary(path)
    s.add(_row(0))
    s._last_write = 3600.0  # as if the last rewrite had taken an hour
    for i in range(1, 50):
        s.add(_row(i))
    assert pq.read_table(path).num_rows == 1 and len(read_summary(path)) == 50
    s.close()
    assert pq.read_table(path).num_rows == 50
    assert tuple(pq.read_table(path).column_names) == COLUMNS


def test_configs_per_extension_are_what_object_config_gives():
    cfg = load_config(packaged_config_path("gallery/i.yaml"))
    cfg = {**cfg, "object": {**cfg["object"], "scale": 0.5}}
    configs = _ObjectConfigs(cfg, "t.yaml")
    files = ["/d/a.stl", "/d/b.stl", "/d/k.svg", "/d/p.csv", "/d/q.csv", "/e/B.STL"]
    for f in files:
        log = f"/o/logs/{Path(f).stem}.mcap"
        assert configs.config(f, log) == object_config(cfg, f, log, "t.yaml"), f
    assert sorted(c["object"]["type"] for c in configs.checked()) == [
        "mesh-section",
        "polygon",
        "vector",
    ]


def test_progress_lines_off_a_terminal():
    out = io.StringIO()
    bar = BatchProgress(5, "local", every=2, seconds=1e9, stream=out)
    for ok in (True, False, True, True, True):
        bar.update(ok)
    bar.close()
    lines = out.getvalue().splitlines()
    assert [x.split(",")[0] for x in lines] == [
        "batch (local): 2/5 objects",
        "batch (local): 4/5 objects",
        "batch (local): 5/5 objects",
    ]
    assert ", 1 ok, 1 failed, " in lines[0] and " objects/s, ETA " in lines[0]
    assert lines[2].startswith("batch (local): 5/5 objects, 4 ok, 1 failed, ")
    assert "ETA" not in lines[2]
    quiet = io.StringIO()
    timed = BatchProgress(1000, "ray", stream=quiet, seconds=0.0)  # a line every time
    timed.update(True)
    assert quiet.getvalue().startswith("batch (ray): 1/1000 objects, 1 ok, 0 failed")


HOLD = """
import sys, time
from fcgrasp._atomic import temp_beside
file, tmp = temp_beside(sys.argv[1])
print(tmp, flush=True)
sys.stdin.read()
"""


def test_sweep_removes_only_unlocked_temporary_files(tmp_path):
    other = tmp_path / ".notes.part"  # not a name fcgrasp makes
    other.write_text("keep")
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(tmp_path / "live.mcap")],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        live = Path(holder.stdout.readline().strip())  # a live process's temporary file
        dead = tmp_path / ".run.mcap.abcd1234.part"
        dead.write_bytes(b"left by a killed run")
        # this process's first temporary file in the folder sweeps it
        file, mine = temp_beside(tmp_path / "mine.mcap")
        assert not dead.exists() and live.exists() and mine.exists() and other.exists()
        dead.write_bytes(b"left by another killed run")
        assert sweep_stale(tmp_path) == [dead]  # this process's own, open, is kept too
        file.close()
    finally:
        holder.stdin.close()
        holder.wait(timeout=60)
    assert live.exists()  # its writer ended without cleaning up: now it is stale
    assert sweep_stale(tmp_path) == [live]
    assert sorted(os.listdir(tmp_path)) == sorted([other.name, mine.name])
