"""``python -m fcgrasp_bench.child SPEC``: one timed enumeration in a fresh process.

SPEC is JSON: ``{"input": "default", "n": 1000, "friction": "1120/6351",
"method": "findfg", "options": {}, "warmup_n": 100, "repeats": 1, "plugins": []}``. The warm-up runs
the method once on ``warmup_n`` contacts of the same input (imports, first calls), so the
timed runs exclude it. Prints one JSON line: seconds of each timed run (fans to sorted
unique triples, taken as an array), K, the resident set size after the imports and the
process's peak (``getrusage(RUSAGE_SELF).ru_maxrss``, KiB on Linux).

``"output_write": true`` also times, after each run (its result freed), filling a fresh
(K, 3) int16 array: the time to write the answer, the reference of docs/benchmarks.md
("against the output write"), in the same process as the run it is compared with.
``"stream": true`` consumes ``iter_grasps`` chunk by chunk instead (never all K triples).

With ``"pipeline": {config}`` instead of an input and method, the child runs
``run_pipeline`` on that config (``contacts.count`` set to ``n``; the warm-up on
``warmup_n`` contacts) and reports the closure and rank stage times of each timed run,
K (``stats["unique"]``) and the grasps held.
"""

from __future__ import annotations

import json
import resource
import sys
import time

# the keys a SPEC may leave out, and their values
SPEC_DEFAULTS = {"options": {}, "warmup_n": 0, "repeats": 1, "plugins": []}


def main(argv: list[str]) -> int:
    spec = {**SPEC_DEFAULTS, **json.loads(argv[0])}
    from fcgrasp import iter_grasps
    from fcgrasp.api import enumerate_grasps, load_plugin_modules
    from fcgrasp_bench.inputs import make_input

    load_plugin_modules(spec["plugins"])
    if "pipeline" in spec:
        return _pipeline(spec)
    friction, method, opts = spec["friction"], spec["method"], spec["options"]
    if spec["warmup_n"]:
        enumerate_grasps(make_input(spec["input"], spec["warmup_n"], friction).fans, method, **opts)
    fans = make_input(spec["input"], spec["n"], friction).fans
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    seconds, writes, k = [], [], 0
    for _ in range(int(spec["repeats"])):
        t0 = time.perf_counter()
        if spec.get("stream"):
            k = sum(len(part) for part in iter_grasps(fans, method, **opts))
        else:
            k = len(enumerate_grasps(fans, method, **opts).triples)
        seconds.append(time.perf_counter() - t0)
        if spec.get("output_write"):
            writes.append(_output_write(k))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    out = {"seconds": seconds, "K": k, "n": len(fans), "rss_before_kib": before}
    if writes:
        out["output_write_seconds"] = writes
    print(json.dumps({**out, "peak_rss_kib": peak}))
    return 0


def _output_write(k: int) -> float:
    """Seconds to fill a fresh (k, 3) int16 array: writing the answer, nothing else."""
    import numpy as np

    t0 = time.perf_counter()
    a = np.empty((k, 3), dtype=np.int16)
    a.fill(1)
    dt = time.perf_counter() - t0
    del a
    return dt


def _pipeline(spec: dict) -> int:
    from fcgrasp.pipeline import run_pipeline

    def config(n: int) -> dict:
        cfg = dict(spec["pipeline"])
        cfg["contacts"] = {**cfg.get("contacts", {}), "count": n}
        cfg["log"] = {"output": None}
        return cfg

    if spec["warmup_n"]:
        run_pipeline(config(spec["warmup_n"]))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    runs = []
    for _ in range(int(spec["repeats"])):
        t0 = time.perf_counter()
        r = run_pipeline(config(spec["n"]))
        total = time.perf_counter() - t0
        g = r.grasps
        runs.append(
            {**{k: r.timings[k] for k in ("closure", "rank")}, "total": total, "held": len(g)}
        )
        k = int(g.stats.get("unique", len(g)))
        del r, g
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    out = {"runs": runs, "K": k, "n": spec["n"], "rss_before_kib": before, "peak_rss_kib": peak}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
