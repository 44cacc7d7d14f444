"""Replay a run log (MCAP) in the rerun viewer: ``fcgrasp replay RUN.mcap``.

The log is read completely first (:func:`fcgrasp.read_run_log`), so a bad file is an
error before anything is written or spawned. Entities (see ``docs/replay.md``):

    /object/{outline,contacts}                      static 2-D scene
    /object/all/{normals,cones}                     every contact's normal and cone (hidden;
                                                    toggle it in the blueprint panel)
    /object/grasp/{triangle,contacts,cones}         selected grasp, on the ``rank`` timeline
    /object/grasp/regions{,/contacts}               its independent contact regions
    /wrench_space/{axes,fans,fan_edges}             static 3-D wrench space (unit edges)
    /wrench_space/grasp/{wrenches,hull}             selected grasp, on the ``rank`` timeline
    /plots/score_by_rank                            score of the grasp at each rank
    /plots/score_histogram                          bar chart
    /plots/stage_timings                            labelled bars (ms per stage)
    /summary, /log                                  text

Geometry here is display only: no force-closure decision is made from it.
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from ._atomic import discard, publish, temp_beside
from ._runlog import RunLog, read_run_log
from .api import top_k
from .errors import FcgraspError, InputError
from .friction import critical_friction, friction_angle
from .plan import STAGES
from .regions import MAX_DENSE_CONTACTS, MAX_STEPS, contact_regions, windows_of
from .shape import cap_pieces

__all__ = ["replay", "ranked_rows", "blueprint", "log_to_rerun", "DEFAULT_RANKED"]

DEFAULT_RANKED = 100  # grasps put on the rank timeline unless told otherwise
_GREY, _BLUE, _ORANGE, _RED = (160, 160, 160), (70, 130, 230), (255, 150, 40), (230, 60, 60)
_GREEN = (40, 190, 90)
_TRIANGLES = np.array(list(itertools.combinations(range(6), 3)), dtype=np.int64)  # (20, 3)


def ranked_rows(log: RunLog, count: int | None = DEFAULT_RANKED) -> np.ndarray:
    """Row indices into ``log.grasps.triples`` best first: the logged top-k, continued by score
    with the same tie rule (:func:`fcgrasp.top_k`); by row order when there are no scores.
    ``count`` None: every grasp."""
    g = log.grasps
    if g is None or len(g) == 0:
        return np.zeros(0, dtype=np.int64)
    k = len(g) if count is None else min(int(count), len(g))
    if g.scores is None:
        return np.arange(k, dtype=np.int64)
    return top_k(g.scores, max(k, 0 if log.top is None else len(log.top)))[: max(k, 0)]


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(norm > 0, norm, 1.0)


def hull_triangles(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hulls of m sets of 6 points (m, 6, 3), for display: of the 20 candidate
    triangles, those with every other point on one side, oriented outward.

    Returns faces (F, 3) (indices 0..5 into each set, the sets' faces one after another)
    and counts (m,) faces per set.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 6, 3)
    a, b, c = (pts[:, _TRIANGLES[:, i]] for i in range(3))  # (m, 20, 3)
    normal = np.cross(b - a, c - a)
    side = np.einsum("mtk,mpk->mtp", normal, pts) - np.einsum("mtk,mtk->mt", normal, a)[..., None]
    tol = 1e-9 * np.maximum(1.0, np.abs(pts).max(axis=(1, 2)))[:, None, None]
    behind = (side <= tol).all(axis=2)  # (m, 20): every point behind: outward as is
    front = (side >= -tol).all(axis=2)
    flat = np.linalg.norm(normal, axis=2) <= tol[..., 0]
    keep = (behind | front) & ~flat
    faces = np.broadcast_to(_TRIANGLES, keep.shape + (3,))[keep]
    flip = ~behind[keep]
    faces = np.where(flip[:, None], faces[:, ::-1], faces)
    return faces, keep.sum(axis=1)


def blueprint(with_log: bool = True) -> Any:
    """The layout: 2-D scene and summary | 3-D wrench space | plots (and the log, if any)."""
    import rerun.blueprint as rrb

    plots = [
        rrb.TimeSeriesView(name="Score by rank", origin="/plots/score_by_rank"),
        rrb.BarChartView(name="Score distribution", origin="/plots/score_histogram"),
        rrb.Spatial2DView(name="Stage timings (ms, in run order)", origin="/plots/stage_timings"),
    ]
    if with_log:
        plots.append(rrb.TextLogView(name="Log", origin="/log"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(
                    name="Object, contacts, selected grasp",
                    origin="/object",
                    # every contact's cone drowns the selected grasp's at n = 200: hidden,
                    # one click in the blueprint panel shows them
                    overrides={"/object/all": rrb.EntityBehavior(visible=False)},
                ),
                rrb.TextDocumentView(name="Run summary", origin="/summary"),
                row_shares=[3, 2],
            ),
            rrb.Spatial3DView(
                name="Wrench space (unit fan edges; selected grasp and its hull)",
                origin="/wrench_space",
                eye_controls=rrb.EyeControls3D(
                    position=(1.7, -2.0, 1.35), look_target=(0.0, 0.0, 0.0), eye_up=(0.0, 0.0, 1.0)
                ),
            ),
            rrb.Vertical(*plots),
            column_shares=[3, 3, 2],
        ),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="rank", state="expanded"),
    )


def robust_of_ranked(log: RunLog, ranked: np.ndarray) -> dict[str, Any]:
    """Critical friction, friction margin and icr of the ranked grasps, from the log.

    Returns ``alpha`` (the fans' friction angle or None), ``alpha_star``, ``margin`` (m,)
    radians (None without contacts), ``icr`` (m,) int64 or None, ``max_steps`` and
    ``notes``: why a value is missing (no loops in an older log, a partial grasp set, ...).
    """
    c, f, g = log.contacts, log.fans, log.grasps
    out: dict[str, Any] = {"alpha": None, "alpha_star": None, "margin": None, "icr": None}
    opts = ((log.config.get("rank") or {}).get("options") or {}).get("icr") or {}
    steps = opts.get("max_steps", MAX_STEPS)  # the run's icr option, else icr's default
    out["max_steps"] = (
        steps if isinstance(steps, int) and not isinstance(steps, bool) else MAX_STEPS
    )
    out["notes"] = []
    if c is None or g is None or len(ranked) == 0:
        return out
    t = g.triples[ranked]
    out["alpha_star"] = critical_friction(c, t)
    if f is not None and f.friction is not None:
        out["alpha"] = friction_angle(f.friction)
        out["margin"] = out["alpha"] - out["alpha_star"]
    unique = g.stats.get("unique") if g.stats else None
    if c.loop is None:
        out["notes"].append("icr: the log's contacts carry no loops (an older log)")
    elif len(c) > MAX_DENSE_CONTACTS:
        out["notes"].append(f"icr: n > {MAX_DENSE_CONTACTS} contacts, not computed")
    elif isinstance(unique, int) and unique > len(g):
        out["notes"].append("icr: the log holds only the top grasps, not the whole set")
    else:
        out["icr"] = contact_regions(c, g.triples, t, out["max_steps"])
    return out


def _deg(x: float) -> str:
    return f"{np.degrees(x):.4f}"


def _summary_text(log: RunLog, ranked: np.ndarray, robust: dict[str, Any] | None = None) -> str:
    g = log.grasps
    n = 0 if log.contacts is None else len(log.contacts)
    friction = "?" if log.fans is None or log.fans.friction is None else log.fans.friction.text
    lines = [
        f"# Run `{log.info.get('name', '?')}`",
        "",
        f"- log: `{log.path.name}` ({log.status}"
        + (f" at stage {log.failed_stage}: {log.error}" if log.status == "failed" else "")
        + ")",
        f"- contacts n = {n}; force-closure grasps K = {0 if g is None else len(g)}"
        + ("" if g is None or g.pairs is None else f"; two-finger pairs {len(g.pairs)}"),
        f"- friction: {friction}",
        f"- ranked grasps on the `rank` timeline: {len(ranked)}",
        "",
        "| stage | ms |",
        "| --- | ---: |",
        *(f"| {s} | {t * 1e3:.2f} |" for s, t in log.timings.items()),
    ]
    rb = robust or {}
    margin, icr, astar = rb.get("margin"), rb.get("icr"), rb.get("alpha_star")
    if g is not None and len(ranked):
        i, j, k = g.triples[ranked[0]]
        best = [f"- selected grasp (rank 0): ({i}, {j}, {k})"]
        if margin is not None:
            best.append(
                f"  - friction margin {_deg(margin[0])} deg: critical friction "
                f"{_deg(astar[0])} deg of the fans' {_deg(rb['alpha'])} deg"
            )
        elif astar is not None:
            best.append(f"  - critical friction {_deg(astar[0])} deg")
        if icr is not None:
            spacing = log.contacts.meta.get("spacing") if log.contacts is not None else None
            arc = (
                f" (arc length {icr[0] * spacing:.6g})"
                if isinstance(spacing, int | float) and icr[0] >= 0
                else ""
            )
            best.append(
                f"  - independent contact regions: {icr[0]} contact steps per finger{arc}, "
                f"cap {rb['max_steps']}"
            )
        best += [f"  - {note}" for note in rb.get("notes", [])]
        lines += ["", *best]
        head = "| rank | i | j | k | score |"
        rule = "| ---: | ---: | ---: | ---: | ---: |"
        if margin is not None:
            head, rule = head + " margin deg |", rule + " ---: |"
        if icr is not None:
            head, rule = head + " icr |", rule + " ---: |"
        lines += ["", head, rule]
        for r, row in enumerate(ranked[:10]):
            i, j, k = g.triples[row]
            s = "" if g.scores is None else f"{g.scores[row]:.6g}"
            line = f"| {r} | {i} | {j} | {k} | {s} |"
            if margin is not None:
                line += f" {_deg(margin[r])} |"
            if icr is not None:
                line += f" {icr[r]} |"
            lines.append(line)
    return "\n".join(lines)


def log_to_rerun(rec: Any, log: RunLog, ranked: np.ndarray) -> dict[str, int]:
    """Log the run to the recording stream ``rec``; returns counts of what was logged."""
    import rerun as rr

    counts: dict[str, int] = {}
    c, f, g = log.contacts, log.fans, log.grasps
    loops = log.outline or (c.outline if c is not None else None) or ()
    if c is not None:
        lo, hi = c.points.min(axis=0), c.points.max(axis=0)
    elif loops:
        lo, hi = np.min([lp.min(axis=0) for lp in loops], 0), np.max([lp.max(0) for lp in loops], 0)
    else:
        lo, hi = np.zeros(2), np.ones(2)
    size = float(np.linalg.norm(hi - lo)) or 1.0
    arrow, radius = 0.08 * size, 0.004 * size

    caps = log.stages.get("object", {}).get("summary", {}).get("caps")
    if loops:
        closed = [np.vstack([lp, lp[:1]]) for lp in loops]
        dashes: list[np.ndarray] = []
        if caps:  # caps are not material: the material drawn solid, the caps dashed
            closed, dashes = cap_pieces(tuple(loops), np.asarray(caps), size / 100)
        rec.log(
            "/object/outline", rr.LineStrips2D(closed, colors=_GREY, radii=radius / 2), static=True
        )
        counts["outline_loops"] = len(loops)
        if dashes:
            rec.log(
                "/object/caps", rr.LineStrips2D(dashes, colors=_GREY, radii=radius / 4), static=True
            )
            counts["cap_dashes"] = len(dashes)
    cone_dirs = None
    if c is not None:
        labels = [str(i) for i in range(len(c))] if len(c) <= 200 else None
        rec.log(
            "/object/contacts",
            rr.Points2D(
                c.points, radii=1.5 * radius, colors=_BLUE, labels=labels, show_labels=False
            ),
            static=True,
        )
        rec.log(
            "/object/all/normals",
            rr.Arrows2D(
                origins=c.points, vectors=arrow * _unit(c.normals), colors=_BLUE, radii=radius / 3
            ),
            static=True,
        )
        counts["contacts"] = len(c)
    if f is not None:
        cone_dirs = _unit(f.wrenches[:, :, :2])  # (n, 2, 2) force directions of l and r
        if c is not None:
            rec.log(
                "/object/all/cones",
                rr.LineStrips2D(
                    _cone_strips(c.points, cone_dirs, arrow), colors=_ORANGE, radii=radius / 3
                ),
                static=True,
            )
        edges = _unit(f.wrenches)  # (n, 2, 3): a cone is unchanged by scaling its edges
        n = len(f)
        verts = np.concatenate([np.zeros((1, 3)), edges.reshape(-1, 3)])
        tris = np.stack([np.zeros(n, np.int64), 1 + 2 * np.arange(n), 2 + 2 * np.arange(n)], 1)
        rec.log(
            "/wrench_space/fans",
            rr.Mesh3D(
                vertex_positions=verts, triangle_indices=tris, albedo_factor=(255, 150, 40, 40)
            ),
            static=True,
        )
        strips = np.stack([edges[:, 0], np.zeros((n, 3)), edges[:, 1]], axis=1)
        rec.log(
            "/wrench_space/fan_edges",
            rr.LineStrips3D(strips, colors=_ORANGE, radii=0.003),
            static=True,
        )
        axes = np.eye(3) * 1.2
        rec.log(
            "/wrench_space/axes",
            rr.Arrows3D(vectors=axes, colors=_GREY, radii=0.004, labels=["f_x", "f_y", "torque"]),
            static=True,
        )
        counts["fans"] = n

    if g is not None and len(g):
        scores = g.scores
        if scores is not None and len(scores):
            hist, bins = np.histogram(scores, bins=min(40, max(1, len(scores))))
            rec.log(
                "/plots/score_histogram",
                rr.BarChart(hist, abscissa=(bins[:-1] + bins[1:]) / 2, widths=np.diff(bins)),
                static=True,
            )
            rec.log("/plots/score_by_rank", rr.SeriesLines(names="score"), static=True)
    robust = robust_of_ranked(log, ranked)
    if g is not None and len(g):
        _send_ranked(rec, log, ranked, cone_dirs, arrow, radius, robust)
        counts["ranked"] = len(ranked)

    rec.reset_time()
    _log_stage_timings(rec, log.timings)
    rec.log(
        "/summary",
        rr.TextDocument(_summary_text(log, ranked, robust), media_type="text/markdown"),
        static=True,
    )
    for level, message in log.messages:
        rec.log("/log", rr.TextLog(message, level=level.upper()))
    counts["log_messages"] = len(log.messages)
    return counts


def _log_stage_timings(rec: Any, timings: dict[str, float]) -> None:
    """Milliseconds per stage as horizontal bars, one row per stage in run order, each
    labelled with the stage's name and time (a bar chart cannot label its bars)."""
    import rerun as rr

    names = [s for s in STAGES if s in timings] + [s for s in timings if s not in STAGES]
    if not names:
        return
    ms = np.array([timings[s] * 1e3 for s in names])
    width = 6.0 * ms / (ms.max() if ms.max() > 0 else 1.0)  # the slowest stage: 6 units
    rows = -2.0 * np.arange(len(ms), dtype=float)  # rows 2 apart, so labels stand clear
    rec.log(
        "/plots/stage_timings",
        rr.Boxes2D(
            mins=np.stack([np.zeros(len(ms)), rows - 0.6], 1),
            sizes=np.stack([np.maximum(width, 0.05), np.full(len(ms), 1.2)], 1),
            labels=[f"{s}: {t:.2f} ms" for s, t in zip(names, ms, strict=True)],
            colors=_BLUE,
            show_labels=True,
        ),
        static=True,
    )


def _send_ranked(
    rec: Any,
    log: RunLog,
    ranked: np.ndarray,
    cone_dirs: np.ndarray | None,
    arrow: float,
    radius: float,
    robust: dict[str, Any] | None = None,
) -> None:
    """The selected grasp at every rank, as columns on the ``rank`` timeline (one
    ``send_columns`` per entity, so even every grasp of a big run replays quickly)."""
    import rerun as rr

    c, f, g = log.contacts, log.fans, log.grasps
    m = len(ranked)
    if m == 0:
        return
    t = g.triples[ranked]  # (m, 3)
    rank = [rr.TimeColumn("rank", sequence=np.arange(m))]

    def send(entity: str, *columns: Any) -> None:
        rec.send_columns(entity, indexes=rank, columns=[col for cols in columns for col in cols])

    def each(k: int) -> np.ndarray:
        return np.full(m, k, dtype=np.int64)

    def red(k: int) -> list[tuple[int, int, int]]:
        return [_RED] * (k * m)

    scores = None if g.scores is None else g.scores[ranked]
    rb = robust or {}
    margin, icr = rb.get("margin"), rb.get("icr")
    labels = [
        f"rank {r}: ({i}, {j}, {k})"
        + ("" if scores is None else f" score {scores[r]:.6g}")
        + ("" if margin is None else f", margin {np.degrees(margin[r]):.3f} deg")
        + ("" if icr is None else f", icr {icr[r]}")
        for r, (i, j, k) in enumerate(t.tolist())
    ]
    if c is not None:
        p = c.points[t]  # (m, 3, 2)
        send(
            "/object/grasp/triangle",
            rr.LineStrips2D.columns(
                strips=np.concatenate([p, p[:, :1]], axis=1),
                colors=red(1),
                radii=np.full(m, radius),
                labels=labels,
            ).partition(each(1)),
        )
        send(
            "/object/grasp/contacts",
            rr.Points2D.columns(
                positions=p.reshape(-1, 2),
                colors=red(3),
                radii=np.full(3 * m, 3 * radius),
                labels=[str(i) for i in t.ravel().tolist()],
            ).partition(each(3)),
        )
        if icr is not None:
            _send_regions(send, c, t, icr, radius)
        if cone_dirs is not None:
            strips = _cone_strips(p.reshape(-1, 2), cone_dirs[t.ravel()], 1.6 * arrow)
            send(
                "/object/grasp/cones",
                rr.LineStrips2D.columns(
                    strips=strips, colors=red(3), radii=np.full(3 * m, radius / 1.5)
                ).partition(each(3)),
            )
    if f is not None:
        six = _unit(f.wrenches[t].reshape(m, 6, 3))
        send(
            "/wrench_space/grasp/wrenches",
            rr.Arrows3D.columns(
                vectors=six.reshape(-1, 3),
                colors=red(6),
                radii=np.full(6 * m, 0.01),
                labels=[f"{i}{s}" for i in t.ravel().tolist() for s in "lr"],
            ).partition(each(6)),
        )
        faces, per_set = hull_triangles(six)
        send(
            "/wrench_space/grasp/hull",
            rr.Mesh3D.columns(vertex_positions=six.reshape(-1, 3)).partition(each(6)),
            rr.Mesh3D.columns(triangle_indices=faces).partition(per_set),
            rr.Mesh3D.columns(albedo_factor=[(230, 60, 60, 110)] * m).partition(each(1)),
        )
    if scores is not None:
        send("/plots/score_by_rank", rr.Scalars.columns(scalars=scores))


def _send_regions(send: Any, c: Any, t: np.ndarray, icr: np.ndarray, radius: float) -> None:
    """Each ranked grasp's three windows of radius icr: thick strips through the window
    contacts along the outline, and the window contacts themselves."""
    import rerun as rr

    idx, sizes = windows_of(c, t, icr)
    m = len(t)
    pts = c.points[idx]
    per_rank = sizes.reshape(m, 3).sum(axis=1)
    send(
        "/object/grasp/regions",
        rr.LineStrips2D.columns(
            strips=np.split(pts, np.cumsum(sizes)[:-1]),
            colors=[_GREEN] * (3 * m),
            radii=np.full(3 * m, 2.5 * radius),
            labels=[f"icr {r}" for r in icr.tolist() for _ in range(3)],
        ).partition(np.full(m, 3, dtype=np.int64)),
    )
    send(
        "/object/grasp/regions/contacts",
        rr.Points2D.columns(
            positions=pts, colors=[_GREEN] * len(pts), radii=np.full(len(pts), 2.2 * radius)
        ).partition(per_rank),
    )


def _cone_strips(points: np.ndarray, dirs: np.ndarray, length: float) -> np.ndarray:
    """(m, 3, 2) V-shaped strips: left edge tip, contact, right edge tip."""
    return np.stack([points + length * dirs[:, 0], points, points + length * dirs[:, 1]], axis=1)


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
) -> dict[str, int]:
    """Log the run in ``path`` to rerun: into an ``.rrd`` file (``save``), a spawned viewer
    (``spawn``), or a web viewer served from this process (``serve_web``, blocks until
    interrupted). Exactly one of the three.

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
    bp = blueprint(with_log=bool(log.messages))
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
            counts = log_to_rerun(rec, log, rows)
            rec.flush()
        except RuntimeError as exc:
            raise FcgraspError(f"replay --spawn: cannot reach the rerun viewer: {exc}") from None
        return counts
    if serve_web:
        url = rec.serve_grpc(default_blueprint=bp)
        rr.serve_web_viewer(connect_to=url, open_browser=False)
        counts = log_to_rerun(rec, log, rows)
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
        counts = log_to_rerun(rec, log, rows)
        rec.flush()
        rec.disconnect()  # closes the file sink: the .rrd is complete
        publish(tmp, save)
    except BaseException:
        discard(tmp)
        raise
    return counts
