"""Replay a run log (MCAP) in the rerun viewer: ``fcgrasp replay RUN.mcap``.

The log is read completely first (:func:`fcgrasp.read_run_log`), so a bad file is an
error before anything is written or spawned. Each view is one module (``docs/replay.md``):

    object_view    /object        the outline, contacts, selected grasp (2-D)
    wrench_view    /wrench_space  the selected grasp's wrenches, hull, origin, epsilon ball
    summary        /summary, /log the run in text, the run's messages
    plots          /plots         score by rank, score histogram, stage timings

:data:`VIEWS` lists them in layout order; a new view is a module with a
:class:`~fcgrasp._replay.scene.View` and its name here. Display only: no force-closure
decision is made here.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from .._atomic import discard, publish, temp_beside
from ..errors import FcgraspError, InputError
from ..runlog import RunLog, read_run_log
from . import object_view, plots, summary, wrench_view
from .scene import DEFAULT_RANKED, Scene, View, ranked_rows

__all__ = ["replay", "blueprint", "log_to_rerun", "VIEWS"]

VIEWS: tuple[View, ...] = (
    object_view.VIEW,
    summary.SUMMARY,
    wrench_view.VIEW,
    plots.SCORES,
    plots.TIMINGS,
    summary.LOG,
)
_COLUMN_SHARES = (3, 3, 2)


def _time_panel() -> Any:
    """The time panel on the ``rank`` timeline, paused where the SDK can say so: the viewer
    then opens on rank 1 (the best grasp) and stays there until the user steps or plays.
    rerun-sdk 0.46's TimePanel has no play state (later releases take ``play_state``);
    there the viewer plays the timeline from rank 1 once when it opens."""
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


def replay(
    path: str | Path,
    *,
    save: str | Path | None = None,
    spawn: bool = False,
    serve_web: bool = False,
    ranked: int | None = DEFAULT_RANKED,
    force: bool = False,
    all_fans: bool = False,
) -> dict[str, int]:
    """Log the run in ``path`` to rerun: into an ``.rrd`` file (``save``), a spawned viewer
    (``spawn``), or a web viewer served from this process (``serve_web``, blocks until
    interrupted). Exactly one of the three. ``all_fans``: also draw every contact's fan in
    the wrench space (by default only the selected grasp's wrenches).

    Bad input raises InputError before anything is written. An existing ``save`` file is
    kept unless ``force``; the ``.rrd`` is written to a temporary file and renamed.
    """
    if sum([save is not None, bool(spawn), bool(serve_web)]) != 1:
        raise InputError("replay: choose exactly one of --save OUT.rrd, --spawn, --serve-web")
    if ranked is not None and ranked < 0:
        raise InputError(f"replay --ranked: must be >= 0, got {ranked}")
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
        _check_display()
        # the viewer ships in rerun-sdk beside this Python, which need not be on PATH
        beside = Path(sys.executable).with_name("rerun")
        try:
            rr.spawn(
                recording=rec,
                default_blueprint=bp,
                executable_path=str(beside) if beside.exists() else None,
            )
            counts = _log_views(rec, scene)
            rec.flush()
        except RuntimeError as exc:
            raise FcgraspError(f"replay --spawn: cannot reach the rerun viewer: {exc}") from None
        return counts
    if serve_web:
        url = rec.serve_grpc(default_blueprint=bp)
        rr.serve_web_viewer(connect_to=url, open_browser=False)
        counts = _log_views(rec, scene)
        print(
            f"fcgrasp: serving the replay of {path}: open http://localhost:9090/?url="
            f"{quote(url, safe='')} (gRPC {url}); Ctrl-C to stop",
            flush=True,
        )
        try:
            while True:
                time.sleep(1)
        except KeyboardInterrupt:
            pass
        return counts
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
