"""Replay a run log (MCAP) in the rerun viewer: ``fcgrasp replay RUN.mcap``.

The log is read completely first (:func:`fcgrasp.read_run_log`), so a bad file is an
error before anything is written or spawned. Each view is one module (``docs/replay.md``):

    object_view    /object        the outline, contacts, selected grasp (2-D)
    mesh_view      /mesh          a mesh object in 3-D with the selected grasp (mesh logs)
    wrench_view    /wrench_space  the selected grasp's wrenches, hull, origin, epsilon ball
    summary        /summary, /log the run in text, the run's messages
    plots          /plots         score by rank, score histogram, stage timings

:data:`VIEWS` lists them in layout order; a new view is a module with a
:class:`~fcgrasp._replay.scene.View` and its name here. Display only: no force-closure
decision is made here.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from .._atomic import discard, publish, temp_beside
from ..errors import FcgraspError, InputError
from ..runlog import RunLog, read_run_log
from . import mesh_view, object_view, plots, summary, wrench_view
from .scene import DEFAULT_RANKED, FIRST_RANK, Scene, View, ranked_rows

__all__ = ["replay", "blueprint", "log_to_rerun", "VIEWS"]

VIEWS: tuple[View, ...] = (
    object_view.VIEW,
    summary.SUMMARY,
    mesh_view.VIEW,
    wrench_view.VIEW,
    plots.SCORES,
    plots.TIMINGS,
    summary.LOG,
)
_COLUMN_SHARES = (3, 3, 2)
DEFAULT_GRPC_PORT, DEFAULT_WEB_PORT = 9876, 9090  # rerun's own defaults


def _time_panel() -> Any:
    """The time panel on the ``rank`` timeline, paused where the SDK can say so.

    No released rerun can (checked with 0.46.1 and 0.47.0, docs/replay.md, "The rank
    timeline"): their ``TimePanel`` and its archetype (``TimePanelBlueprint``: state,
    timeline, playback_speed, fps, loop_mode, time_selection) have no play state and no
    time cursor, and a viewer opening a file plays it. An SDK whose ``TimePanel`` takes
    ``play_state`` gets ``paused``; ``--spawn`` pauses its viewer at rank 1 through the
    viewer's control API instead (:func:`_pause_at_first_rank`)."""
    import inspect

    import rerun.blueprint as rrb

    extra = {}
    if "play_state" in inspect.signature(rrb.TimePanel).parameters:
        extra["play_state"] = "paused"
    return rrb.TimePanel(timeline="rank", state="expanded", **extra)


def blueprint(scene: Scene) -> Any:
    """The layout: object and summary | wrench space | plots and log; time panel on
    ``rank``, paused at rank 1."""
    import rerun.blueprint as rrb

    columns: list[list[tuple[Any, float]]] = [[], [], []]
    for view in VIEWS:
        bp = view.blueprint(scene)
        if bp is not None:
            columns[view.column].append((bp, view.share))
    contents, shares = [], []
    for share, col in zip(_COLUMN_SHARES, columns, strict=True):
        if not col:
            continue
        shares.append(share)
        if len(col) == 1:
            contents.append(col[0][0])
        else:
            contents.append(rrb.Vertical(*(v for v, _ in col), row_shares=[s for _, s in col]))
    return rrb.Blueprint(
        rrb.Horizontal(*contents, column_shares=shares),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        _time_panel(),
    )


def log_to_rerun(
    rec: Any, log: RunLog, ranked: np.ndarray, all_fans: bool = False
) -> dict[str, int]:
    """Log the run to the recording stream ``rec`` (every view of :data:`VIEWS`), the
    grasps ``ranked`` (rows, best first) on the ``rank`` timeline; returns counts of what
    was logged."""
    return _log_views(rec, Scene.of(log, ranked, all_fans))


def _log_views(rec: Any, scene: Scene) -> dict[str, int]:
    for view in VIEWS:
        view.log(rec, scene)
    return scene.counts


def _check_display() -> None:
    """Refuse ``--spawn`` where a native viewer cannot open a window (Linux without X11 or
    Wayland), before a viewer is started: it would fail with its own log and the SDK would
    wait for it to connect."""
    if not sys.platform.startswith("linux"):
        return
    if any(os.environ.get(v) for v in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")):
        return
    raise FcgraspError(
        "replay --spawn: no display (DISPLAY and WAYLAND_DISPLAY are unset), so the rerun "
        "viewer cannot open a window; use --save OUT.rrd (then `rerun OUT.rrd` where there is "
        "a display) or --serve-web"
    )


def _check_port(flag: str, port: int | None) -> None:
    if port is not None and not 1 <= port <= 65535:
        raise InputError(f"replay {flag}: a TCP port 1..65535, got {port}")


def _pause_at_first_rank(viewer: Any, recording_id: str, ranks: int, wait: float = 20.0) -> bool:
    """Once the viewer holds all ``ranks`` grasps of the recording, put its time cursor on
    rank 1 and pause it (the viewer's control API: rerun-sdk's ``rr.Viewer.set_time``).
    False when the recording has not arrived within ``wait`` seconds."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        for r in viewer.get_state().recordings:
            if not r.store_id.endswith(f":{recording_id}"):
                continue
            end = {t.name: t.end for t in r.timelines}.get("rank")
            if end is not None and end >= FIRST_RANK + ranks - 1:
                viewer.set_time(
                    "rank", sequence=FIRST_RANK, play_state="paused", recording=r.store_id
                )
                return True
        time.sleep(0.1)
    return False


def _spawn(rec: Any, scene: Scene, bp: Any, port: int | None) -> dict[str, int]:
    """A native viewer (started, or the one already listening on ``port``), the run logged
    to it, its cursor paused at rank 1."""
    import rerun as rr

    _check_display()
    # the viewer ships in rerun-sdk beside this Python, which need not be on PATH
    beside = Path(sys.executable).with_name("rerun")
    port = DEFAULT_GRPC_PORT if port is None else port
    try:
        viewer = rr.Viewer.spawn(
            port=port, executable_path=str(beside) if beside.exists() else None
        )
        rec.connect_grpc(viewer.url, default_blueprint=bp)
        counts = _log_views(rec, scene)
        rec.flush()
        if len(scene.ranked):
            paused = _pause_at_first_rank(viewer, rec.get_recording_id(), len(scene.ranked))
            if paused:
                counts["paused_at_rank"] = FIRST_RANK
            else:
                print(
                    "fcgrasp: warning: replay --spawn: the viewer did not report the recording "
                    "in time; it was not paused at rank 1",
                    file=sys.stderr,
                )
    except RuntimeError as exc:
        raise FcgraspError(f"replay --spawn: cannot reach the rerun viewer: {exc}") from None
    return counts


def _serve_web(
    rec: Any, scene: Scene, bp: Any, path: Path, port: int | None, web_port: int | None
) -> dict[str, int]:
    """The run served over gRPC (``port``) to a web viewer served on ``web_port``, until
    interrupted (Ctrl-C, SIGINT) or terminated (SIGTERM)."""
    import rerun as rr

    web_port = DEFAULT_WEB_PORT if web_port is None else web_port
    try:
        url = rec.serve_grpc(
            grpc_port=DEFAULT_GRPC_PORT if port is None else port, default_blueprint=bp
        )
        rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=url)
    except RuntimeError as exc:  # a port in use: "Failed to listen: Address already in use"
        raise FcgraspError(f"replay --serve-web: cannot serve: {exc}") from None
    counts = _log_views(rec, scene)
    rec.flush()
    print(
        f"fcgrasp: serving the replay of {path}: open http://localhost:{web_port}/?url="
        f"{quote(url, safe='')} (gRPC {url}); Ctrl-C to stop",
        flush=True,
    )
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        while True:
            time.sleep(1)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
    return counts


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def replay(
    path: str | Path,
    *,
    save: str | Path | None = None,
    spawn: bool = False,
    serve_web: bool = False,
    ranked: int | None = DEFAULT_RANKED,
    force: bool = False,
    all_fans: bool = False,
    port: int | None = None,
    web_port: int | None = None,
) -> dict[str, int]:
    """Log the run in ``path`` to rerun: into an ``.rrd`` file (``save``), a spawned viewer
    (``spawn``), or a web viewer served from this process (``serve_web``, blocks until
    interrupted). Exactly one of the three. ``all_fans``: also draw every contact's fan in
    the wrench space (by default only the selected grasp's wrenches). ``port``: the gRPC
    port of the spawned viewer or of the served stream (default 9876); ``web_port``: the
    web viewer's HTTP port (default 9090).

    Bad input raises InputError before anything is written. An existing ``save`` file is
    kept unless ``force``; the ``.rrd`` is written to a temporary file and renamed.
    Returns how many entities each view logged.

    >>> import os, tempfile, fcgrasp
    >>> d = tempfile.TemporaryDirectory()
    >>> log = os.path.join(d.name, "run.mcap")
    >>> result = fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=log)
    >>> counts = replay(log, save=os.path.join(d.name, "run.rrd"))
    >>> counts["contacts"], counts["ranked"], sorted(os.listdir(d.name))
    (12, 40, ['run.mcap', 'run.rrd'])
    >>> d.cleanup()
    """
    if sum([save is not None, bool(spawn), bool(serve_web)]) != 1:
        raise InputError("replay: choose exactly one of --save OUT.rrd, --spawn, --serve-web")
    if ranked is not None and ranked < 0:
        raise InputError(f"replay --ranked: must be >= 0, got {ranked}")
    _check_port("--port", port)
    _check_port("--web-port", web_port)
    if save is not None:
        save = Path(save)
        if save.exists() and not force:
            raise FcgraspError(f"{save}: exists; use --force to overwrite")
    log = read_run_log(path)
    rows = ranked_rows(log, ranked)

    import rerun as rr

    rec = rr.RecordingStream("fcgrasp", recording_id=f"fcgrasp-{log.path.stem}")
    rec.set_log_time_enabled(False)  # the only timeline is `rank`
    rec.set_log_tick_enabled(False)
    scene = Scene.of(log, rows, all_fans)
    bp = blueprint(scene)
    if spawn:
        return _spawn(rec, scene, bp, port)
    if serve_web:
        return _serve_web(rec, scene, bp, Path(path), port, web_port)
    file, tmp = temp_beside(save)
    file.close()  # rerun writes the file itself
    try:
        rec.save(tmp, default_blueprint=bp)
        counts = _log_views(rec, scene)
        rec.flush()
        rec.disconnect()  # closes the file sink: the .rrd is complete
        publish(tmp, save)
    except BaseException:
        discard(tmp)
        raise
    return counts
