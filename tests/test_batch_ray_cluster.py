"""A Ray worker node lost mid-batch, on a real two-node cluster on this machine
(``ray.cluster_utils.Cluster``, one CPU per node), then the batch resumed on a fresh node.

Its own module: a process joins one Ray instance at a time, and the other Ray tests
(tests/test_batch.py) need no second node, so they run on a cheaper local instance.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import fcgrasp
import pytest
from fcgrasp.batch import read_summary

TESTS = Path(__file__).parent
N = 30  # contacts per object: small, the batch machinery is what is tested


@pytest.fixture(scope="module")
def ray_cluster():
    """A head and a worker node of one CPU each, both on 127.0.0.1 (tests/conftest.py keeps
    Ray from swapping that for the machine's address) and without a dashboard, and this
    process connected to it as the driver; shut down at the end of the module.
    ``.worker`` is the current worker node (a test that removes it puts a fresh one there)."""
    ray = pytest.importorskip("ray")
    from ray.cluster_utils import Cluster

    # Ray's memory monitor kills workers when the whole machine is short of memory; the
    # test machine is shared, and those kills would be the neighbours' doing, not ours
    saved = os.environ.get("RAY_memory_monitor_refresh_ms")
    os.environ["RAY_memory_monitor_refresh_ms"] = "0"
    node = {"num_cpus": 1, "node_ip_address": "127.0.0.1"}
    cluster = Cluster(
        initialize_head=True,
        head_node_args={**node, "include_dashboard": False},
        shutdown_at_exit=False,
        enable_token_auth=False,
    )
    try:
        cluster.worker = cluster.add_node(**node)
        cluster.node_args = node
        cluster.wait_for_nodes()
        ray.init(
            address=cluster.address,
            log_to_driver=False,
            logging_level="WARNING",
            runtime_env={"env_vars": {"PYTHONPATH": str(TESTS / "plugins")}},
        )
        assert cluster.address.startswith("127.0.0.1:")
        assert [n["NodeManagerAddress"] for n in ray.nodes()] == ["127.0.0.1"] * 2
        assert ray.cluster_resources().get("CPU") == 2  # both nodes are up
        yield cluster
    finally:
        ray.shutdown()
        cluster.shutdown()
        if saved is None:
            os.environ.pop("RAY_memory_monitor_refresh_ms", None)
        else:
            os.environ["RAY_memory_monitor_refresh_ms"] = saved


def _script_config(folder: Path) -> Path:
    """A config whose object is the test plugin's job script (named per object file)."""
    cfg = folder / "script.yaml"
    cfg.write_text(
        "object: {type: test-script, file: x.job}\n"
        f"contacts: {{count: {N}}}\nplugins: [batch_plugin]\n"
    )
    return cfg


def test_ray_worker_node_lost_mid_batch_then_resume_on_a_fresh_node(ray_cluster, tmp_path):
    """The worker node is removed (its raylet killed) while it runs an object: that
    object's row fails, the head node finishes the others, and the same batch run again,
    once a fresh node has joined, runs only the lost objects: all ok, no temporary file."""
    marks = tmp_path / "marks"
    marks.mkdir()
    cfg = _script_config(tmp_path)
    jobs = []
    for i in range(4):
        (tmp_path / f"m{i}.job").write_text(f"mark {marks} 2")
        jobs.append(str(tmp_path / f"m{i}.job"))
    out = tmp_path / "out"
    worker = ray_cluster.worker
    done, removed = threading.Event(), threading.Event()

    def remove_when_busy() -> None:
        while not done.is_set():
            if any(m.name.startswith(worker.node_id) for m in marks.iterdir()):
                ray_cluster.remove_node(worker, allow_graceful=False)
                removed.set()
                return
            time.sleep(0.05)

    watcher = threading.Thread(target=remove_when_busy)
    watcher.start()
    try:
        res = fcgrasp.run_batch(cfg, jobs, out, executor="ray", show_progress=False)
    finally:
        done.set()
        watcher.join()
    assert removed.is_set(), res.rows  # the node was lost while it ran an object
    lost = [r for r in res.rows if r["status"] == "failed"]
    assert 1 <= len(lost) < len(jobs), res.rows
    assert all(r["error"].startswith("RuntimeError: ray task failed") for r in lost), lost
    ray_cluster.worker = ray_cluster.add_node(**ray_cluster.node_args)
    ray_cluster.wait_for_nodes()
    again = fcgrasp.run_batch(cfg, jobs, out, executor="ray", show_progress=False)
    assert again.ran == len(lost) and again.skipped == len(jobs) - len(lost)
    assert again.failed == 0
    rows = read_summary(out / "summary.parquet")
    assert sorted(r["object"] for r in rows) == sorted(jobs)  # each object once
    assert all(r["status"] == "ok" for r in rows)
    assert [p for p in out.rglob("*") if p.name.endswith(".part")] == []
