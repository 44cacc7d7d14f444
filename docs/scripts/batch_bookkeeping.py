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
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import fcgrasp
import numpy as np
from fcgrasp.batch import _summary


def _objects(folder: Path, count: int) -> None:
    rng = np.random.default_rng(0)
    for i in range(count):
        corners = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float) + rng.uniform(-0.5, 0.5, (4, 2))
        text = "x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in corners)
        (folder / f"obj-{i:06d}.csv").write_text(text)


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", type=int, nargs="+", default=[1000])
    ap.add_argument("--modes", nargs="+", default=["journal"], choices=["journal", "every-row"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tmp", help="folder for the objects and outputs (default: a temp dir)")
    ap.add_argument("--rewrite-cost", type=int, nargs="+", metavar="ROWS")
    args = ap.parse_args()
    if args.rewrite_cost:
        _rewrite_cost(args.rewrite_cost)
        return
    config = {
        "name": "tiny",
        "object": {"type": "polygon", "file": "x.csv"},
        "contacts": {"sampler": "uniform", "count": 8, "seed": 0},
        "closure": {"enumerator": "findfg"},
        "rank": {"metric": "epsilon", "top": 3},
    }
    print(f"# {platform.node()}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    print(
        "| objects | summary | wall (s) | prepare (s) | summary (s) | plot (s) | "
        "bookkeeping (% of wall) | objects/s |"
    )
    print("|---|---|---|---|---|---|---|---|")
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
                    config, [str(data)], out, workers=args.workers, show_progress=False
                )
                wall = time.perf_counter() - t0
                t = res.timings
                keep = t["prepare"] + t["summary"] + t["plot"]
                print(
                    f"| {count} | {mode} | {wall:.1f} | {t['prepare']:.2f} | {t['summary']:.2f} "
                    f"| {t['plot']:.2f} | {100 * keep / wall:.1f} | {count / wall:.1f} |",
                    flush=True,
                )
                assert res.ok == count, (res.ok, res.failed, res.rows[:1])
                assert len(fcgrasp.batch.read_summary(out / "summary.parquet")) == count
                os.system(f"rm -rf '{out}'")
            os.system(f"rm -rf '{data}'")


if __name__ == "__main__":
    main()
