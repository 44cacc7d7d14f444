"""``fcgrasp batch`` / ``fcgrasp.run_batch``: real objects and broken files through the local
process pool and through Ray (a real local instance, 2 CPUs), summary, resume, interrupt.

The real objects: 24 meshes of pybullet's ``random_urdfs`` set (tests/data/batch/meshes,
zlib licence, see README there), the gallery's key (SVG, and as DXF) and torus (PLY), and a
CSV polygon: 28 files of every kind a template can take.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import fcgrasp
import numpy as np
import pyarrow.parquet as pq
import pytest
import trimesh
from fcgrasp._cli import main
from fcgrasp.batch import COLUMNS, read_summary
from fcgrasp.config import packaged_config_path

TESTS = Path(__file__).parent
DATA = TESTS / "data" / "batch"
GALLERY = TESTS.parent / "configs" / "gallery"
N = 30  # contacts per object: small, the batch machinery is what is tested
SAME = ("object", "status", "error", "n", "K", "two_finger_pairs", "best_score", "top")


def _write_config(path: Path, **extra: str) -> Path:
    lines = [
        "name: t",
        "object: {type: mesh-section, file: template.obj}",
        f"contacts: {{count: {N}, seed: 0}}",
        "rank: {metric: epsilon, top: 5}",
    ]
    lines += [f"{k}: {v}" for k, v in extra.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> dict:
    """The real objects and a folder of broken ones, and a config using them."""
    root = tmp_path_factory.mktemp("dataset")
    real = root / "real"
    shutil.copytree(DATA / "meshes", real)
    for name in ("key.svg", "torus.ply"):
        shutil.copy(GALLERY / name, real / name)
    shutil.copy(DATA / "pinched-octagon.csv", real / "pinched-octagon.csv")
    (real / "key.dxf").write_text(trimesh.load_path(GALLERY / "key.svg").export(file_type="dxf"))
    broken = root / "broken"
    broken.mkdir()
    (broken / "empty.stl").write_bytes(b"")
    rng = np.random.default_rng(7)
    (broken / "garbage.stl").write_bytes(rng.bytes(3000))
    (broken / "truncated.ply").write_bytes((GALLERY / "torus.ply").read_bytes()[:2000])
    (broken / "nan.obj").write_text("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (broken / "two-points.csv").write_text("x,y\n0,0\n1,0\n")
    lol = "".join(f' <!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">\n' for i in range(2, 10))
    (broken / "bomb.svg").write_text(  # billion laughs: entity expansion
        '<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol1 "lol">\n'
        f'{lol}]>\n<svg xmlns="http://www.w3.org/2000/svg">'
        '<path d="M0 0 L10 0 L10 10 Z"/><text>&lol9;</text></svg>\n'
    )
    huge = trimesh.creation.icosphere(subdivisions=5)  # ~0.7 MB as OBJ: over the limit below
    huge.export(broken / "huge.obj")
    config = _write_config(root / "batch.yaml", batch="{max_file_mb: 0.5}")
    return {"root": root, "real": real, "broken": broken, "config": config}


def _rows(out: Path) -> dict[str, dict]:
    return {r["object"]: r for r in read_summary(out / "summary.parquet")}


@pytest.fixture(scope="module")
def local_run(dataset, tmp_path_factory) -> dict:
    """A first local batch over 8 real objects, then the whole data set into the same
    folder (which resumes: the 8 are skipped)."""
    out = tmp_path_factory.mktemp("local")
    first = sorted(dataset["real"].glob("*.obj"))[:8]
    r1 = fcgrasp.run_batch(
        dataset["config"], [str(p) for p in first], out, workers=2, show_progress=False
    )
    rows1 = _rows(out)
    r2 = fcgrasp.run_batch(
        dataset["config"],
        [str(dataset["real"]), str(dataset["broken"] / "*")],
        out,
        workers=2,
        show_progress=False,
    )
    return {"out": out, "first": r1, "rows1": rows1, "all": r2, "rows": _rows(out)}


def test_local_batch_real_objects_ok_broken_files_failed(dataset, local_run):
    rows = local_run["rows"]
    real = {str(p) for p in dataset["real"].iterdir()}
    broken = {str(p) for p in dataset["broken"].iterdir()}
    assert len(real) >= 20 and set(rows) == real | broken
    for obj in real:
        r = rows[obj]
        assert r["status"] == "ok", r["error"]
        assert r["n"] == N and r["K"] > 0 and r["error"] is None
        assert r["best_score"] > 0 and len(r["top"]) == min(5, r["K"])
        # the row is what the object's own log holds
        run = fcgrasp.read_run(r["log"])
        assert len(run.grasps) == r["K"] and len(run.contacts) == N
        assert run.grasps.triples[run.top].tolist() == r["top"]
        assert float(run.grasps.scores.max()) == r["best_score"]
        assert run.grasps.pairs is not None and len(run.grasps.pairs) == r["two_finger_pairs"]
    for obj in broken:
        r = rows[obj]
        assert r["status"] == "failed" and r["K"] is None and r["top"] is None
        assert "\n" not in r["error"] and len(r["error"]) < 400
    err = {Path(o).name: r["error"] for o, r in rows.items() if o in broken}
    assert err["empty.stl"].endswith("the file is empty")
    assert "over batch.max_file_mb = 0.5" in err["huge.obj"]
    assert "amplification" in err["bomb.svg"] or "entity" in err["bomb.svg"].lower()
    assert "at least three vertices" in err["two-points.csv"]
    assert all(e.startswith(str(dataset["broken"])) for e in err.values()), err
    assert local_run["all"].exit_code == 1 and local_run["first"].exit_code == 0


def test_summary_columns_types_and_plot(local_run):
    out = local_run["out"]
    table = pq.read_table(out / "summary.parquet")
    assert tuple(table.column_names) == COLUMNS
    assert (
        str(table.schema.field("top").type) == "list<element: fixed_size_list<element: int64>[3]>"
    )
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []  # no temp files
    png = out / "summary.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    assert matplotlib.image.imread(png).shape[:2] == (400, 1000)
    logs = sorted((out / "logs").iterdir())
    oks = [r for r in local_run["rows"].values() if r["status"] == "ok"]
    assert {r["log"] for r in oks} <= {str(p) for p in logs}  # one MCAP per object


@pytest.mark.parametrize("ks", [[0, 1, 1, 2, 4, 4, 7], [3, 1_215_047, 167_802, 40_000, 9]])
def test_summary_plot_has_integer_axes_and_labels_that_fit(ks):
    from fcgrasp.batch._plot import integer_bins, summary_figure

    rows = [{"status": "ok", "K": k, "best_score": 0.01 * i} for i, k in enumerate(ks)]
    rows.append({"status": "failed", "K": None, "best_score": None})
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = summary_figure(rows)
    canvas = FigureCanvasAgg(fig)  # what savefig draws with
    canvas.draw()
    renderer = canvas.get_renderer()
    ax_k, ax_s = fig.axes
    for ax in (ax_k, ax_s):  # counts of objects: integer ticks
        assert all(float(t).is_integer() for t in ax.get_yticks())
    assert all(float(t).is_integer() for t in ax_k.get_xticks())
    assert all(float(e).is_integer() or float(e + 0.5).is_integer() for e in integer_bins(ks))
    fig_box = fig.bbox
    for ax in (ax_k, ax_s):
        lo, hi = sorted(ax.get_xlim())
        ticks = [t for t in ax.xaxis.get_major_ticks() if lo <= t.get_loc() <= hi]
        boxes = [t.label1.get_window_extent(renderer) for t in ticks if t.label1.get_text()]
        assert all(a.x1 <= b.x0 for a, b in zip(boxes, boxes[1:], strict=False))  # no overlap
        for box in boxes + [ax.xaxis.label.get_window_extent(renderer)]:
            assert fig_box.x0 <= box.x0 and box.x1 <= fig_box.x1 and box.y0 >= fig_box.y0


def test_resume_skips_ok_rows_and_force_reruns(dataset, local_run, tmp_path):
    rows1, rows, r2 = local_run["rows1"], local_run["rows"], local_run["all"]
    assert r2.skipped == 8 and r2.ran == len(rows) - 8
    for obj, row in rows1.items():  # skipped rows are kept as they were, timing and all
        assert rows[obj] == row
    out = tmp_path / "again"
    shutil.copytree(local_run["out"], out)
    failed = sum(r["status"] == "failed" for r in rows.values())
    patterns = [str(dataset["real"]), str(dataset["broken"] / "*")]
    again = fcgrasp.run_batch(dataset["config"], patterns, out, workers=2, show_progress=False)
    assert again.ran == failed and again.skipped == len(rows) - failed  # failed rows retried
    some = [str(p) for p in sorted(dataset["real"].glob("*.obj"))[:3]]
    forced = fcgrasp.run_batch(
        dataset["config"], some, out, force=True, workers=2, show_progress=False
    )
    assert forced.ran == 3 and forced.skipped == 0
    new = _rows(out)
    for obj in some:
        assert {k: new[obj][k] for k in SAME} == {k: rows[obj][k] for k in SAME}
        assert new[obj]["seconds"] != rows[obj]["seconds"]  # really run again
    assert len(new) == len(rows)  # rows of objects outside this batch are kept


def test_replay_opens_an_objects_log(local_run, tmp_path):
    from fcgrasp import replay

    row = next(r for r in local_run["rows"].values() if r["status"] == "ok")
    counts = replay(row["log"], save=str(tmp_path / "obj.rrd"), ranked=5)
    assert counts and (tmp_path / "obj.rrd").stat().st_size > 0


def _script(folder: Path, name: str, text: str) -> str:
    p = folder / name
    p.write_text(text)
    return str(p)


def _script_config(folder: Path) -> Path:
    """A config whose object is the test plugin's job script (named per object file)."""
    cfg = folder / "script.yaml"
    cfg.write_text(
        "object: {type: test-script, file: x.job}\n"
        f"contacts: {{count: {N}}}\nplugins: [batch_plugin]\n"
    )
    return cfg


def test_local_isolates_timeouts_and_crashes(dataset, tmp_path):
    """A job over its time limit (in Python, or stuck where the signal cannot reach) and a
    worker killed mid-job fail their own rows only; the pool replaces the workers."""
    cfg = _script_config(tmp_path)
    jobs = [
        _script(tmp_path, "slow.job", "sleep 30"),
        _script(tmp_path, "stuck.job", "stuck 30"),
        _script(tmp_path, "crash.job", "crash"),
    ]
    reals = [str(p) for p in sorted(dataset["real"].glob("*.obj"))[:3]]
    res = fcgrasp.run_batch(
        cfg, jobs + reals, tmp_path / "out", timeout=4.0, workers=2, show_progress=False
    )
    rows = {Path(r["object"]).name: r for r in res.rows}
    assert rows["slow.job"]["error"] == "timed out after 4 s (batch.timeout)"
    assert rows["stuck.job"]["error"] == "timed out after 4 s (batch.timeout)"
    assert "worker process died (killed by signal 9)" in rows["crash.job"]["error"]
    assert all(rows[Path(r).name]["status"] == "ok" for r in reals)
    assert res.exit_code == 1


def test_cli_exit_codes_and_one_line_errors(dataset, tmp_path, capsys):
    cfg, out = dataset["config"], str(tmp_path / "o")
    reals = [str(p) for p in sorted(dataset["real"].glob("*.obj"))[:2]]
    assert main(["batch", str(cfg), "--objects", *reals, "--out", out, "--quiet"]) == 0
    assert "2 objects: 2 ok, 0 failed" in capsys.readouterr().out
    empty = str(dataset["broken"] / "empty.stl")
    assert main(["batch", str(cfg), "--objects", reals[0], empty, "--out", out]) == 1
    text = capsys.readouterr().out
    assert "1 ok, 1 failed (1 run, 1 already ok)" in text and "empty.stl" in text
    ellipse = tmp_path / "ellipse.yaml"
    ellipse.write_text("object: {type: ellipse, a: 1, b: 0.5}\n")
    odd = tmp_path / "points.xyz"
    odd.write_text("0 0 0\n")
    bad = [
        ([str(cfg), "--objects", str(tmp_path / "nothing*.stl"), "--out", out], "no file matches"),
        ([str(cfg), "--objects", *reals, "--out", out, "--executor", "nope"], "unknown executor"),
        ([str(ellipse), "--objects", str(odd), "--out", out], "no built-in source reads '.xyz'"),
        ([str(cfg), "--objects", *reals], "no output folder"),
        ([str(cfg), "--out", out], "no objects"),
        ([str(cfg), "--objects", *reals, "--out", out, "--address", "x"], "batch.address"),
    ]
    for args, what in bad:
        assert main(["batch", *args]) == 2, args
        err = capsys.readouterr().err
        assert err.startswith("fcgrasp: error: ") and what in err and err.count("\n") == 1, err
    # a flag is checked by the same declaration as the config's key
    assert main(["batch", str(cfg), "--objects", *reals, "--out", out, "--workers", "0"]) == 2
    assert "batch.workers: must be > 0, got int 0" in capsys.readouterr().err


def test_batch_section_of_the_config_and_cli_precedence(dataset, tmp_path, capsys):
    real = dataset["real"]
    cfg = _write_config(
        tmp_path / "c.yaml",
        batch=f"{{objects: ['{real}/0*.obj'], out: {tmp_path / 'from-config'}, workers: 1}}",
    )
    assert main(["batch", str(cfg), "--quiet"]) == 0
    n0 = len(list(real.glob("0*.obj")))
    assert len(read_summary(tmp_path / "from-config" / "summary.parquet")) == n0 > 0
    assert main(["batch", str(cfg), "--objects", str(real / "key.svg"), "--out", "cli"]) == 0
    capsys.readouterr()
    assert [r["object"] for r in read_summary(Path("cli") / "summary.parquet")] == [
        str(real / "key.svg")
    ]
    shutil.rmtree("cli")
    bad = _write_config(tmp_path / "bad.yaml", batch="{workers: 0}")
    assert main(["batch", str(bad), "--objects", str(real / "key.svg"), "--out", "x"]) == 2
    assert "batch.workers: must be > 0" in capsys.readouterr().err


def test_ray_missing_says_how_to_install(dataset, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    real = str(next(dataset["real"].glob("*.obj")))
    args = ["batch", str(dataset["config"]), "--objects", real, "--out", str(tmp_path / "o")]
    assert main([*args, "--executor", "ray"]) == 2
    assert capsys.readouterr().err == (
        "fcgrasp: error: executor 'ray' needs Ray, which is not installed: "
        "pip install 'fcgrasp[ray]'\n"
    )
    assert not (tmp_path / "o" / "summary.parquet").exists()


def _group_gone(pgid: int, within: float = 20.0) -> bool:
    """True once no process of the group is left (the pool's forkserver and resource
    tracker leave a moment after the batch, when they see it gone)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < within:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


def test_interrupt_keeps_the_summary_and_resume_finishes(dataset, tmp_path):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) mid-batch: exit
    130, a complete summary of the rows finished so far, no process left; the same command
    then runs only the rest."""
    cfg = tmp_path / "slow.yaml"
    cfg.write_text(
        "object: {type: test-script, file: x.job}\n"
        f"contacts: {{count: {N}}}\nplugins: [batch_plugin]\n"
    )
    objs = [str(p) for p in sorted(dataset["real"].glob("*.obj"))[:4]]
    objs += [_script(tmp_path, f"s{i}.job", "sleep 1") for i in range(4)]
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "fcgrasp", "batch", str(cfg), "--objects", *objs]
    cmd += ["--out", str(out), "--workers", "2", "--timeout", "0.5", "--quiet"]
    env = {**os.environ, "PYTHONPATH": str(TESTS / "plugins")}
    proc = subprocess.Popen(
        cmd,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        # a shell's background job ignores SIGINT, and its children inherit that: undo it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    summary = out / "summary.parquet"
    t0 = time.monotonic()
    while not summary.exists() and time.monotonic() - t0 < 60 and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.decode().endswith("run the same command again to go on)\n"), err
    assert err.count(b"\n") == 1, err  # one line, no worker's traceback
    assert _group_gone(proc.pid)  # no worker outlived the batch
    done = read_summary(summary)
    assert 1 <= len(done) < len(objs)
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []
    ok_before = sum(r["status"] == "ok" for r in done)
    rc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    assert rc.returncode == 1, rc.stderr  # the sleep scripts time out: failed rows
    assert f"({len(objs) - ok_before} run, {ok_before} already ok)" in rc.stdout
    assert len(read_summary(summary)) == len(objs)


def test_local_workers_ignore_sigint_from_their_start():
    """A worker ignores SIGINT already while its job is unpickled, before the executor's
    code runs in it: a Ctrl-C reaching a worker the pool is starting (it starts one for
    every worker it kills on a timeout) prints no traceback of that worker."""
    from fcgrasp_builtin.executors.local import local_executor
    from sigint_at_birth import HandlerAtBirth

    outcomes = dict(local_executor(HandlerAtBirth(), range(4), workers=2))
    assert outcomes == {0: True, 1: True, 2: True, 3: True}


# --- Ray: a real local instance, started once for the module -------------------------
# (the two-node cluster, for a worker node lost mid-batch, is tests/test_batch_ray_cluster.py)


@pytest.fixture(scope="module")
def ray_session():
    """Ray's own local instance (2 CPUs, no dashboard), every process of it on 127.0.0.1
    (tests/conftest.py keeps Ray from swapping that for the machine's address)."""
    ray = pytest.importorskip("ray")
    # Ray's memory monitor kills workers when the whole machine is short of memory; the
    # test machine is shared, and those kills would be the neighbours' doing, not ours
    saved = os.environ.get("RAY_memory_monitor_refresh_ms")
    os.environ["RAY_memory_monitor_refresh_ms"] = "0"
    ray.init(
        address="local",  # its own instance, never another test's cluster on this machine
        _node_ip_address="127.0.0.1",
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        logging_level="WARNING",
        runtime_env={"env_vars": {"PYTHONPATH": str(TESTS / "plugins")}},
    )
    try:
        assert {n["NodeManagerAddress"] for n in ray.nodes()} == {"127.0.0.1"}
        assert ray.get_runtime_context().gcs_address.startswith("127.0.0.1:")
        yield ray
    finally:
        ray.shutdown()
        if saved is None:
            os.environ.pop("RAY_memory_monitor_refresh_ms", None)
        else:
            os.environ["RAY_memory_monitor_refresh_ms"] = saved


def test_ray_gives_the_same_rows_as_local(dataset, local_run, ray_session, tmp_path):
    out = tmp_path / "ray"
    patterns = [str(dataset["real"]), str(dataset["broken"] / "*")]
    res = fcgrasp.run_batch(dataset["config"], patterns, out, executor="ray", show_progress=False)
    assert ray_session.is_initialized()  # the caller's instance is left running
    ray_rows, local_rows = _rows(out), local_run["rows"]
    assert set(ray_rows) == set(local_rows) and len(ray_rows) >= 28
    for obj, row in local_rows.items():
        assert {k: ray_rows[obj][k] for k in SAME} == {k: row[k] for k in SAME}, obj
    assert res.exit_code == 1 and res.ran == len(local_rows)
    again = fcgrasp.run_batch(dataset["config"], patterns, out, executor="ray", show_progress=False)
    assert again.skipped == res.ok and again.ran == res.failed  # resuming under Ray too


def test_ray_isolates_a_crashed_worker_and_a_timeout(dataset, ray_session, tmp_path):
    cfg = _script_config(tmp_path)
    jobs = [
        _script(tmp_path, "crash.job", "crash"),
        _script(tmp_path, "slow.job", "sleep 30"),
        _script(tmp_path, "stuck.job", "stuck 30"),
        _script(tmp_path, "quick.job", "sleep 0"),
    ]
    res = fcgrasp.run_batch(
        cfg, jobs, tmp_path / "out", executor="ray", timeout=4.0, show_progress=False
    )
    rows = {Path(r["object"]).name: r for r in res.rows}
    assert rows["crash.job"]["error"].startswith("RuntimeError: ray task failed")
    assert rows["slow.job"]["error"] == "timed out after 4 s (batch.timeout)"
    assert rows["stuck.job"]["error"] == "timed out after 4 s (batch.timeout)"
    assert rows["quick.job"]["error"].endswith("quick.job: the script ran to its end")


def test_template_type_follows_the_file_where_it_must():
    from fcgrasp import load_config
    from fcgrasp.batch import object_config

    cfg = load_config(packaged_config_path("gallery/i.yaml"))  # mesh-section, origin, normal
    mesh = object_config(cfg, "/d/part.stl", "/o/part.mcap")
    assert mesh["object"] == {**cfg["object"], "file": "/d/part.stl"}
    assert mesh["log"]["output"] == "/o/part.mcap" and mesh["name"] == "gallery-i-part"
    svg = object_config({**cfg, "object": {**cfg["object"], "scale": 0.5}}, "/d/k.svg", "/o/k")
    assert svg["object"] == {"type": "vector", "file": "/d/k.svg", "scale": 0.5}
    csv = object_config(cfg, "/d/p.csv", "/o/p")["object"]
    assert csv == {"type": "polygon", "file": "/d/p.csv"}
    sil = {**cfg, "object": {"type": "mesh-silhouette", "file": "x.obj", "normal": [0, 1, 0]}}
    assert object_config(sil, "/d/a.ply", "/o/a")["object"] == {
        "type": "mesh-silhouette",
        "file": "/d/a.ply",
        "normal": [0, 1, 0],
    }


def test_ray_batch_sigterm_is_handled_like_ctrl_c(ray_session, tmp_path):
    """``fcgrasp batch --executor ray --address`` (this module's instance) gets SIGTERM
    mid-batch: exit 143, one line (ray.init had replaced the batch's SIGTERM handler with its
    own sys.exit)."""
    shutil.copy(TESTS / "plugins" / "batch_plugin.py", tmp_path / "batch_plugin.py")
    cfg = _script_config(tmp_path)  # its plugin module beside it, as the workers find it
    jobs = [_script(tmp_path, f"s{i}.job", "slow 1") for i in range(6)]
    out = tmp_path / "out"
    address = ray_session.get_runtime_context().gcs_address
    cmd = [str(Path(sys.executable).with_name("fcgrasp")), "batch", str(cfg), "--objects", *jobs]
    cmd += ["--out", str(out), "--executor", "ray", "--address", address, "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 240 and proc.poll() is None:
        try:
            if read_summary(out / "summary.parquet"):
                break
        except fcgrasp.ConfigError:  # not written yet
            pass
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert [x for x in err.splitlines() if x.strip()] == [
        "fcgrasp: terminated (the summary keeps every finished object; "
        "run the same command again to go on)"
    ]
    assert 1 <= len(read_summary(out / "summary.parquet")) < len(jobs)
    logs = sorted(os.listdir(out / "logs"))
    time.sleep(4)  # a task still running would finish its object (1 s) and log it by now
    assert sorted(os.listdir(out / "logs")) == logs  # the job's tasks stopped with it
    assert [x for x in logs if x.endswith(".part")] == []


def test_a_plugin_source_declares_its_extension_and_batch_asks_it(tmp_path):
    """A third-party source that reads ``.step`` (tests/plugins/step_source.py declares it)
    gets the ``.step`` files of a folder in a batch, with no change to the host; a file no
    source reads is not part of the data set."""
    data = tmp_path / "data"
    data.mkdir()
    (data / "square.step").write_text("ISO-10303-21;\n0 0\n2 0\n2 2\n0 2\n")
    (data / "notes.txt").write_text("not an object")
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("object: {type: polygon}\ncontacts: {count: 12}\nplugins: [step_source]\n")
    res = fcgrasp.run_batch(cfg, [str(data)], tmp_path / "out", workers=1, show_progress=False)
    assert [Path(r["object"]).name for r in res.rows] == ["square.step"]
    (row,) = res.rows
    assert row["status"] == "ok" and row["n"] == 12 and row["K"] > 0
    assert fcgrasp.read_run(row["log"]).config["object"]["type"] == "step"


_LISTENERS = """
import os, subprocess
from fcgrasp_builtin.executors.ray_tasks import ray_executor

def job(task):
    return os.getpid()

for _ in ray_executor(job, [1], workers=1):  # the instance is up while a result is in hand
    ss = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
    for line in ss.splitlines():
        if f"pid={os.getpid()}," in line or any(
            name in line for name in ("gcs_server", "raylet", "ray::")
        ):  # this driver and the instance's servers
            print(line.split()[3], line.split()[-1])
"""


@pytest.mark.skipif(shutil.which("ss") is None, reason="needs ss (iproute2) to list listeners")
def test_a_local_ray_instance_listens_on_loopback_only(tmp_path):
    """The batch's own local Ray instance (no address given) listens on 127.0.0.1 only, as
    its executor promises: started in a process without the suite's Ray setting, its servers
    (GCS, raylet, workers) bind no other address (Ray on Linux turns 127.0.0.1 into the
    machine's address unless multi-node clusters are off)."""
    pytest.importorskip("ray")
    env = {k: v for k, v in os.environ.items() if k != "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"}
    out = subprocess.run(
        [sys.executable, "-c", _LISTENERS], env=env, capture_output=True, text=True, timeout=240
    )
    assert out.returncode == 0, out.stderr[-2000:]
    ours = [
        line
        for line in out.stdout.splitlines()
        if any(name in line for name in ("gcs_server", "raylet", "ray::", "python"))
    ]
    assert ours, out.stdout  # the instance's servers were seen
    assert all(
        line.split()[0].rsplit(":", 1)[0] in ("127.0.0.1", "[::ffff:127.0.0.1]") for line in ours
    ), ours
