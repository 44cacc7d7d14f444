"""The run summary (``/summary``, markdown) and the run's log messages (``/log``).

The summary: run name, log status, n, K, pairs, friction, stage times; the selected grasp
(rank 1) with its friction margin and independent contact regions; the first ten ranked
grasps with their score, margin and icr.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .scene import FIRST_RANK, Scene, View

__all__ = ["SUMMARY", "LOG", "summary_text"]


def _deg(x: float) -> str:
    return f"{np.degrees(x):.4f}"


def summary_text(scene: Scene) -> str:
    """The markdown of ``/summary``."""
    log, ranked, rb = scene.log, scene.ranked, scene.robust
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
    margin, icr, astar = rb.get("margin"), rb.get("icr"), rb.get("alpha_star")
    if g is None or not len(ranked):
        return "\n".join(lines)
    i, j, k = g.triples[ranked[0]]
    best = [f"- selected grasp (rank {FIRST_RANK}): ({i}, {j}, {k})"]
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
        line = f"| {FIRST_RANK + r} | {i} | {j} | {k} | {s} |"
        if margin is not None:
            line += f" {_deg(margin[r])} |"
        if icr is not None:
            line += f" {icr[r]} |"
        lines.append(line)
    return "\n".join(lines)


def _log_summary(rec: Any, scene: Scene) -> None:
    import rerun as rr

    rec.log(
        "/summary",
        rr.TextDocument(summary_text(scene), media_type="text/markdown"),
        static=True,
    )


def _log_messages(rec: Any, scene: Scene) -> None:
    import rerun as rr

    rec.reset_time()  # no timeline: each message its own row (static rows would replace)
    for level, message in scene.log.messages:
        rec.log("/log", rr.TextLog(message, level=level.upper()))
    scene.counts["log_messages"] = len(scene.log.messages)


def _summary_blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    return rrb.TextDocumentView(name="Run summary", origin="/summary")


def _log_blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    return rrb.TextLogView(name="Log", origin="/log") if scene.log.messages else None


SUMMARY = View("summary", _log_summary, _summary_blueprint, column=0, share=2)
LOG = View("log", _log_messages, _log_blueprint, column=2, share=1)
