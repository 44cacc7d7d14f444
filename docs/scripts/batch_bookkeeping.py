"""The batch's bookkeeping at scale: how much of a batch's wall time the driver spends on
its own work (configs, the summary, the plot) with many tiny objects.

    python docs/scripts/batch_bookkeeping.py --objects 1000 10000 --modes every-row journal

Writes ``--objects`` tiny CSV polygons (a slightly irregular quadrilateral each, so that
every object is a real run: 8 uniform contacts, findfg, epsilon, an MCAP log), runs
``fcgrasp.run_batch`` over them with the ``local`` executor (``--workers``, default 2) into
a fresh folder, and prints one Markdown row per (objects, mode) from the batch's own
timings (``BatchResult.timings``). Modes: ``journal`` (the summary as it is written:
journal lines, rewrites at most 1/40 of the time) and ``every-row`` (the summary rewritten
whole after every row, as fcgrasp did before: ``REWRITE_RATIO = 0``).

    python docs/scripts/batch_bookkeeping.py --rewrite-cost 1000 10000 30000 100000

times one rewrite of ``summary.parquet`` holding that many (synthetic) rows instead, the
median of three: the cost an every-row summary pays per object at that size.
``--plot-cost 10000 100000`` times the summary plot of that many rows of varied K and best
score (the instant rows below are all alike), after its imports.

    python docs/scripts/batch_bookkeeping.py --objects 100000 --instant

is the driver's own work alone at a size whose real runs take hours on 2 cores: the same
files, configs, summary (journal lines and rewrites) and plot, with the executor
``bookkeeping-instant`` (this module, as a plugin), which runs the first object for real and
gives every other object a copy of that row (its ``object`` and ``log`` put in) at once. Its
wall time, less that first run, is then the bookkeeping, to set against the objects' real
time.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import fcgrasp
import numpy as np
from fcgrasp.batch import _summary


def _objects(folder: Path, count: int) -> None:
    rng = np.random.default_rng(0)
    for i in range(count):
        corners = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float) + rng.uniform(-0.5, 0.5, (4, 2))
        text = "x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in corners)
        (folder / f"obj-{i:06d}.csv").write_text(text)


FIRST_RUN = {"seconds": 0.0}  # the first object's real run, left out of an instant wall


def instant(
    job: Callable[[Any], Any],
    tasks: Iterable[Any],
    *,
    workers: int | None = None,
    timeout: float | None = None,
) -> Iterator[tuple[Any, Any]]:
    """The ``bookkeeping-instant`` executor: the first object run for real (in this
    process), every other given a copy of its row at once, so that only the driver works."""
    first = None
    for task in tasks:
        if first is None:
            t0 = time.perf_counter()
            first = job(task)
            FIRST_RUN["seconds"] = time.perf_counter() - t0
            yield task, first
        else:
            yield task, {**first, "object": task["object"], "log": task["log"]}


@fcgrasp.hookimpl
def register_executors(register: Callable[..., None]) -> None:
    register("bookkeeping-instant", instant, "the driver's work alone (batch_bookkeeping.py)")


def _rewrite_cost(sizes: list[int]) -> None:
    print("| rows | one rewrite (s), median of 3 |")
    print("|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            summary = _summary.Summary(Path(tmp) / f"s{size}.parquet")
            for i in range(size):
                obj = f"/data/tiny/obj-{i:06d}.csv"
                summary.rows[obj] = {
                    "object": obj,
                    "status": "ok",
                    "error": None,
                    "n": 8,
                    "K": 20 + i % 7,
                    "two_finger_pairs": 2,
                    "seconds": 0.01 + i * 1e-7,
                    "best_score": 0.1 + i * 1e-9,
                    "top": [[0, 1, 2], [1, 2, 3], [2, 3, 4]],
                    "log": f"/data/out/logs/obj-{i:06d}-0123abcd.mcap",
                }
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                summary.write()
                times.append(time.perf_counter() - t0)
            print(f"| {size} | {sorted(times)[1]:.3f} |", flush=True)


def _plot_cost(sizes: list[int]) -> None:
    t0 = time.perf_counter()
    from fcgrasp.batch import plot_summary

    plot_summary(
        [{"status": "ok", "K": 1, "best_score": 0.1}],
        Path(tempfile.gettempdir()) / "batch_bookkeeping_first.png",
    )
    print(f"imports and a first plot: {time.perf_counter() - t0:.2f} s")
    print("| rows | plot (s) |")
    print("|---|---|")
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            ks, scores = rng.integers(0, 60, size), rng.uniform(0.0, 0.3, size)
            rows = [
                {"status": "ok", "K": int(k), "best_score": float(b)}
                for k, b in zip(ks, scores, strict=True)
            ]
            t0 = time.perf_counter()
            plot_summary(rows, Path(tmp) / f"p{size}.png")
            print(f"| {size} | {time.perf_counter() - t0:.2f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", type=int, nargs="+", default=[1000])
    ap.add_argument("--modes", nargs="+", default=["journal"], choices=["journal", "every-row"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tmp", help="folder for the objects and outputs (default: a temp dir)")
    ap.add_argument("--rewrite-cost", type=int, nargs="+", metavar="ROWS")
    ap.add_argument("--plot-cost", type=int, nargs="+", metavar="ROWS")
    ap.add_argument(
        "--instant", action="store_true", help="the driver's work alone (see the docstring)"
    )
    args = ap.parse_args()
    if args.rewrite_cost:
        _rewrite_cost(args.rewrite_cost)
        return
    if args.plot_cost:
        _plot_cost(args.plot_cost)
        return
    config = {
        "name": "tiny",
        "object": {"type": "polygon", "file": "x.csv"},
        "contacts": {"sampler": "uniform", "count": 8, "seed": 0},
        "closure": {"enumerator": "findfg"},
        "rank": {"metric": "epsilon", "top": 3},
    }
    executor = "local"
    if args.instant:  # this file's folder is sys.path[0]: the plugin is this module by name
        config["plugins"] = [Path(__file__).stem]
        executor = "bookkeeping-instant"
    print(f"# {platform.node()}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    print(
        "| objects | summary | wall (s) | prepare (s) | summary (s) | plot (s) | "
        "bookkeeping (% of wall) | objects/s | wall per object (ms) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    ratio = _summary.REWRITE_RATIO
    with tempfile.TemporaryDirectory(dir=args.tmp) as tmp:
        for count in args.objects:
            data = Path(tmp) / f"objects-{count}"
            data.mkdir()
            _objects(data, count)
            for mode in args.modes:
                _summary.REWRITE_RATIO = 0.0 if mode == "every-row" else ratio
                out = Path(tmp) / f"out-{count}-{mode}"
                t0 = time.perf_counter()
                res = fcgrasp.run_batch(
                    config,
                    [str(data)],
                    out,
                    executor=executor,
                    workers=args.workers,
                    show_progress=False,
                )
                wall = time.perf_counter() - t0
                if args.instant:
                    wall -= sys.modules[Path(__file__).stem].FIRST_RUN["seconds"]
                t = res.timings
                keep = t["prepare"] + t["summary"] + t["plot"]
                print(
                    f"| {count} | {mode}{', instant' if args.instant else ''} | {wall:.1f} "
                    f"| {t['prepare']:.2f} | {t['summary']:.2f} | {t['plot']:.2f} "
                    f"| {100 * keep / wall:.1f} | {count / wall:.1f} | {1e3 * wall / count:.2f} |",
                    flush=True,
                )
                assert res.ok == count, (res.ok, res.failed, res.rows[:1])
                assert len(fcgrasp.batch.read_summary(out / "summary.parquet")) == count
                os.system(f"rm -rf '{out}'")
            os.system(f"rm -rf '{data}'")


if __name__ == "__main__":
    main()
