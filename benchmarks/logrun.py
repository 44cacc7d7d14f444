"""``--log FILE``: one pipeline run on a suite's main input, logged for replay.

The benchmarks time bare API calls; for looking at what they measured, ``--log`` runs
:func:`fcgrasp.run_pipeline` once on the same object, contact count and friction (the
enumerator ``findfg`` if registered) with ``out=FILE``, so an installed logging plugin
(MCAP) writes the run. Without such a plugin nothing is written, and the report
says so.
"""

from __future__ import annotations

from pathlib import Path

from fcgrasp.api import load_config
from fcgrasp.pipeline import run_pipeline

from .harness import is_registered
from .inputs import _gallery_path

__all__ = ["log_run"]


def log_run(path: Path, gallery: str | None, n: int, friction: str) -> str:
    """Run the pipeline on gallery object ``gallery`` (or the default) and log it to ``path``.

    Returns a sentence for the report's notes.
    """
    source = _gallery_path(gallery) if gallery else None
    cfg = load_config(source)
    cfg["contacts"] = {**cfg["contacts"], "count": n}
    cfg["fans"] = {**cfg["fans"], "friction": friction}
    if is_registered("enumerators", "findfg"):
        cfg["closure"] = {"enumerator": "findfg"}
    cfg["name"] = f"bench-{cfg.get('name', 'run')}"
    path.unlink(missing_ok=True)  # only a file this run writes counts
    result = run_pipeline(cfg, out=str(path), force=True)
    what = f"{source.name if source else 'default.yaml'}, n = {n}, friction {friction}"
    if result.log_path and Path(result.log_path).is_file():
        return f"run log ({what}, {cfg['closure']['enumerator']}): {result.log_path}"
    return f"--log {path}: no logging plugin wrote a file (is the MCAP logger installed?)"
