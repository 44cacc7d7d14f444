"""The ``bruteforce`` enumerator: every one of the C(n, 3) triples through a tester."""

from __future__ import annotations

import time

import numpy as np
from fcgrasp import Fans, Grasps, hookimpl
from fcgrasp.api import lookup, progress, triples_in_chunks
from fcgrasp.options import PositiveInt, TesterName


def bruteforce(fans: Fans, tester: TesterName = "exact", chunk: PositiveInt = 1 << 18) -> Grasps:
    """Test all C(n, 3) triples with the registered ``tester`` (bounded memory, chunked).

    Triples are generated ``chunk`` at a time (memory bound) and handed to the tester in
    sub-batches sized to take about ``_BATCH_SECONDS`` each, so the progress display moves
    steadily with fast vectorised testers and with per-triple LP testers alike.
    """
    test = lookup("testers", tester, "closure.tester").impl
    n = len(fans)
    total = n * (n - 1) * (n - 2) // 6
    t0 = time.perf_counter()
    found = []
    batch = min(_FIRST_BATCH, chunk)
    with progress(total, f"bruteforce[{tester}]", unit="triple") as bar:
        for tri in triples_in_chunks(n, chunk):
            start = 0
            while start < len(tri):
                part = tri[start : start + batch]
                t1 = time.perf_counter()
                found.append(part[np.asarray(test(fans, part), dtype=bool)])
                bar.update(len(part))
                start += len(part)
                batch = _next_batch(batch, len(part), time.perf_counter() - t1, chunk)
    triples = np.concatenate(found) if found else np.zeros((0, 3), dtype=np.int64)
    stats = {
        "method": "bruteforce",
        "tester": tester,
        "tested": total,
        "unique": len(triples),
        "seconds": time.perf_counter() - t0,
    }
    # Only the exact oracle proves closure; the float baselines' answers are checked again.
    return Grasps(triples, n=n, stats=stats, proven=tester == "exact")


_FIRST_BATCH = 256
_BATCH_SECONDS = 0.5


def _next_batch(batch: int, done: int, seconds: float, chunk: int) -> int:
    """Sub-batch size aiming at ``_BATCH_SECONDS`` per call, at most doubling, within chunk."""
    if done < batch:  # the tail of a chunk says little about the rate
        return batch
    rate = done / max(seconds, 1e-6)
    return int(min(chunk, 2 * batch, max(_FIRST_BATCH, rate * _BATCH_SECONDS)))


@hookimpl
def register_enumerators(register):
    register("bruteforce", bruteforce)
