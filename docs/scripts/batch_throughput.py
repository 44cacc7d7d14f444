"""Batch throughput, objects per minute: the ``local`` executor against ``ray``, on this machine.

    pip install pybullet          # its pybullet_data holds the random_urdfs mesh set
    python docs/scripts/batch_throughput.py --objects 200 --rounds 2 --workers 2

Takes the first ``--objects`` meshes of pybullet_data's ``random_urdfs`` set (or ``--data``
files), runs ``fcgrasp.run_batch`` over them with each executor in turn, alternating
``--rounds`` times (so both see the same machine load), every run from scratch
(``force``) into a temporary folder, and prints a Markdown table. Ray is started once
(``ray.init(num_cpus=workers)``), before the timed runs; its start-up is timed apart.
Pipeline: contacts uniform ``--n`` (60), findfg, epsilon, MCAP log per object.
"""

from __future__ import annotations

import argparse
import glob
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import fcgrasp


def _meshes(args: argparse.Namespace) -> list[str]:
    if args.data:
        files = sorted(glob.glob(args.data))
    else:
        import pybullet_data

        files = sorted(glob.glob(os.path.join(pybullet_data.getDataPath(), "random_urdfs/*/*.obj")))
    if len(files) < args.objects:
        raise SystemExit(f"only {len(files)} meshes found, {args.objects} asked for")
    return files[: args.objects]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--data", help="glob of mesh files (default: pybullet_data random_urdfs)")
    args = ap.parse_args()
    files = _meshes(args)
    config = {
        "name": "throughput",
        "object": {"type": "mesh-section", "file": files[0]},
        "contacts": {"sampler": "uniform", "count": args.n, "seed": 0},
        "closure": {"enumerator": "findfg"},
        "rank": {"metric": "epsilon", "top": 10},
    }
    import ray

    t0 = time.perf_counter()
    ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
    ray_start = time.perf_counter() - t0
    times: dict[str, list[float]] = {"local": [], "ray": []}
    results: dict[str, list] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for executor in ("local", "ray"):
                out = Path(tmp) / f"{executor}-{r}"
                t0 = time.perf_counter()
                res = fcgrasp.run_batch(
                    config,
                    files,
                    out,
                    executor=executor,
                    workers=args.workers,
                    force=True,
                    show_progress=False,
                )
                times[executor].append(time.perf_counter() - t0)
                results[executor] = res.rows
                print(
                    f"round {r} {executor}: {times[executor][-1]:.1f} s, "
                    f"{res.ok} ok, {res.failed} failed",
                    flush=True,
                )
    ray.shutdown()
    same = ["object", "status", "error", "n", "K", "two_finger_pairs", "best_score", "top"]
    agree = all(
        {k: a[k] for k in same} == {k: b[k] for k in same}
        for a, b in zip(results["local"], results["ray"], strict=True)
    )
    ok = sum(r["status"] == "ok" for r in results["local"])
    print()
    print(
        f"{args.objects} meshes (pybullet_data random_urdfs), n = {args.n}, "
        f"{args.workers} workers, {platform.python_version()}, {os.cpu_count()} cores; "
        f"{ok} ok; rows identical between executors: {agree}"
    )
    print()
    print("| executor | wall time per batch (s), each round | objects/min (median) |")
    print("|---|---|---|")
    for executor, ts in times.items():
        per_min = args.objects / statistics.median(ts) * 60
        print(f"| {executor} | {', '.join(f'{t:.1f}' for t in ts)} | {per_min:.0f} |")
    print()
    print(f"Ray start-up (ray.init, once, not in the times above): {ray_start:.1f} s")


if __name__ == "__main__":
    main()
