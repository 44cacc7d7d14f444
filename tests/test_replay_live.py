"""The replay's live modes for real: ``--spawn`` opens the rerun viewer shipped in rerun-sdk
(under a virtual X display) paused at rank 1; ``--serve-web`` serves the web viewer's page
and the recording over gRPC, read back by a headless rerun viewer; the saved blueprint
asks for the ``rank`` timeline, paused.

Needs Xvfb (``--spawn`` only) and a Vulkan driver (Mesa's lavapipe: ``apt-get install xvfb
mesa-vulkan-drivers``); each test that lacks one skips, naming it.
"""

from __future__ import annotations

import glob
import inspect
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import fcgrasp
import pytest
import rerun as rr
import rerun_cli
from rerun.chunk import RrdReader

FCGRASP = Path(sys.executable).with_name("fcgrasp")
VIEWER = str(Path(rerun_cli.__file__).with_name("rerun"))  # the native viewer binary
RANKED = 12


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def need_vulkan() -> None:
    icds = glob.glob("/usr/share/vulkan/icd.d/*.json") + glob.glob("/etc/vulkan/icd.d/*.json")
    if not icds:
        pytest.skip("no Vulkan driver for the rerun viewer (apt-get install mesa-vulkan-drivers)")


@pytest.fixture(scope="module")
def small_log(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("live") / "small.mcap"
    fcgrasp.run_pipeline({"contacts": {"count": 24}}, out=str(out))
    return out


@pytest.fixture
def xvfb(monkeypatch):
    """A virtual X display of its own (Xvfb picks a free number), DISPLAY set to it."""
    if shutil.which("Xvfb") is None:
        pytest.skip("no Xvfb for a windowed viewer (apt-get install xvfb)")
    need_vulkan()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", "1", "-screen", "0", "1280x800x24"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        display = proc.stdout.readline().strip()
        assert display.isdigit(), "Xvfb did not report its display"
        monkeypatch.setenv("DISPLAY", f":{display}")
        monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
        monkeypatch.setenv("WGPU_BACKEND", "vulkan")
        yield f":{display}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def cursor(viewer: rr.Viewer, recording_id: str) -> tuple[str | None, int | None]:
    (rec,) = [r for r in viewer.get_state().recordings if r.store_id.endswith(recording_id)]
    return rec.current_timeline, rec.current_time


def test_spawn_opens_a_viewer_paused_at_rank_1(small_log, xvfb, monkeypatch) -> None:
    spawned: list[rr.Viewer] = []
    spawn = rr.Viewer.spawn.__func__

    def keep(cls, **kw):  # the test quits the viewer it made the replay start
        spawned.append(spawn(cls, **kw))
        return spawned[-1]

    monkeypatch.setattr(rr.Viewer, "spawn", classmethod(keep))
    port = free_port()
    try:
        counts = fcgrasp.replay(small_log, spawn=True, ranked=RANKED, port=port)
        assert spawned and spawned[0].url == f"rerun+http://127.0.0.1:{port}/proxy"
        assert counts["ranked"] == RANKED and counts["paused_at_rank"] == 1
        viewer = rr.Viewer.connect(spawned[0].url)
        assert cursor(viewer, "fcgrasp-small") == ("rank", 1)
        time.sleep(1.5)  # a playing viewer moves on at 30 ranks a second
        assert cursor(viewer, "fcgrasp-small") == ("rank", 1)
        names = {v.name for v in viewer.get_state().views}
        assert any(n.startswith("Object, contacts, selected grasp") for n in names), names
    finally:
        for v in spawned:
            v.quit()


def test_serve_web_serves_the_page_and_the_recording(small_log) -> None:
    need_vulkan()
    grpc, web = free_port(), free_port()
    proc = subprocess.Popen(
        [str(FCGRASP), "replay", str(small_log), "--serve-web", "--ranked", str(RANKED)]
        + ["--port", str(grpc), "--web-port", str(web)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    viewer = None
    try:
        line = proc.stdout.readline()
        assert f"http://localhost:{web}/?url=" in line, line + proc.stderr.read()
        url = f"rerun+http://127.0.0.1:{grpc}/proxy"
        assert f"(gRPC {url})" in line
        with urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=10) as page:
            html = page.read().decode()
        assert "<title>Rerun Viewer" in html
        with urllib.request.urlopen(f"http://127.0.0.1:{web}/re_viewer_bg.wasm", timeout=30) as w:
            assert w.read(4) == b"\0asm"  # the web viewer itself
        # the gRPC stream, as the web viewer receives it: read by a headless native viewer
        viewer = rr.Viewer.spawn(
            headless=True, port=free_port(), executable_path=VIEWER, hide_welcome_screen=True
        )
        viewer.open(url)
        deadline, ranks = time.monotonic() + 30, None
        while time.monotonic() < deadline and ranks != (1, RANKED):
            for r in viewer.get_state().recordings:
                if r.store_id.endswith("fcgrasp-small"):
                    ranks = {t.name: (t.start, t.end) for t in r.timelines}.get("rank")
            time.sleep(0.2)
        assert ranks == (1, RANKED)
    finally:
        if viewer is not None:
            viewer.quit()
        proc.send_signal(signal.SIGINT)  # Ctrl-C
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert f"ranked {RANKED}" in out


def test_saved_blueprint_is_on_the_rank_timeline(small_log, tmp_path) -> None:
    """The saved blueprint's time panel: the ``rank`` timeline, expanded; paused too once
    the SDK's TimePanel can say so (rerun-sdk 0.46.1 and 0.47.0 cannot: docs/replay.md)."""
    rrd = tmp_path / "small.rrd"
    fcgrasp.replay(small_log, save=rrd)
    reader = RrdReader(rrd)
    (bp,) = reader.blueprints()
    panel: dict[str, object] = {}
    for chunk in reader.stream(store=bp):
        if chunk.entity_path == "/time_panel":
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                if name.startswith("TimePanelBlueprint:"):
                    panel[name] = batch.column(name).to_pylist()[-1][0]
    assert panel["TimePanelBlueprint:timeline"] == "rank"
    assert panel["TimePanelBlueprint:state"] == 3  # rerun's PanelState.Expanded
    if "play_state" in inspect.signature(rr.blueprint.TimePanel).parameters:
        assert panel["TimePanelBlueprint:play_state"] == 1  # PlayState.Paused
    else:
        assert "TimePanelBlueprint:play_state" not in panel


@pytest.mark.parametrize("flag", ["--port", "--web-port"])
def test_replay_port_out_of_range_is_one_line(small_log, flag, capsys) -> None:
    from fcgrasp._cli import main

    assert main(["replay", str(small_log), "--serve-web", flag, "70000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"fcgrasp: error: replay {flag}: a TCP port 1..65535, got 70000"]


def test_serve_web_on_a_port_in_use_is_one_line(small_log, capsys) -> None:
    from fcgrasp._cli import main

    with socket.socket() as busy:
        busy.bind(("0.0.0.0", 0))
        busy.listen()
        port = busy.getsockname()[1]
        code = main(["replay", str(small_log), "--serve-web", "--port", str(port)])
    assert code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("fcgrasp: error: replay --serve-web: cannot serve: Failed to listen")
