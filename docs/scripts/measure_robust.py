"""Time the robustness metrics over every grasp of the default run at n = 200 and n = 400.

    .venv/bin/python docs/scripts/measure_robust.py [N ...]

Prints a markdown table (docs/ranking.md, "Speed"): best of 3 wall-clock and CPU seconds of
each metric called as the ranking calls it (the whole enumerated, proven set), and the
critical-friction rate in triples per second.
"""

from __future__ import annotations

import sys
import time

import fcgrasp
from fcgrasp.api import critical_friction, lookup


def best_of(fn, repeat: int = 3) -> tuple[float, float]:
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def measure(n: int) -> None:
    cfg = {"contacts": {"count": n}, "rank": {"metric": "triangle-area"}}
    r = fcgrasp.run_pipeline({**cfg, "log": {"output": None}})
    f, g = r.fans, r.grasps
    jobs = {
        "critical_friction": lambda: critical_friction(r.contacts, g.triples),
        "friction-margin": lambda: fcgrasp.rank_grasps(f, g, "friction-margin"),
        "icr": lambda: fcgrasp.rank_grasps(f, g, "icr"),
        "epsilon (for scale)": lambda: fcgrasp.rank_grasps(f, g, "epsilon"),
    }
    lookup("metrics", "epsilon", "rank.metric")  # registry built before timing
    for name, job in jobs.items():
        job()  # warm-up (numba caches, page faults)
        wall, cpu = best_of(job)
        rate = f"{len(g) / cpu:,.0f}" if name == "critical_friction" else ""
        print(f"| {n} | {len(g):,} | {name} | {wall:.3f} | {cpu:.3f} | {rate} |")


def main(sizes: list[int]) -> None:
    print("| n | K | what | wall s | CPU s | triples/s (CPU) |")
    print("|---:|---:|---|---:|---:|---:|")
    for n in sizes:
        measure(n)


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [200, 400])
