"""Measure the bytes per contact of the contacts and fans stages at their peak, with the run
log's encoding of them: the figure ``fcgrasp._budget.BYTES_PER_CONTACT`` rounds up.

    .venv/bin/python docs/scripts/measure_memory.py

Prints, for the default config's object at n = 250 000 and 1 000 000 contacts with the
``uniform`` and ``random`` samplers, the tracemalloc peak of sampling the contacts, building
the fans and logging both, divided by n.
"""

from __future__ import annotations

import os
import tempfile
import tracemalloc

import fcgrasp
from fcgrasp.api import RunLogWriter, default_config
from fcgrasp.pipeline import build_shape, sample_contacts


def main() -> None:
    cfg = default_config()
    shape = build_shape(cfg)
    friction = cfg["fans"]["friction"]
    for n in (250_000, 1_000_000):
        for sampler in ("uniform", "random"):
            cfg["contacts"].update(count=n, sampler=sampler)
            with tempfile.TemporaryDirectory() as tmp:
                tracemalloc.start()
                log = RunLogWriter(os.path.join(tmp, "run.mcap"))
                contacts = sample_contacts(cfg, shape)
                log.log_contacts(contacts)
                log.log_fans(fcgrasp.build_fans(contacts, None, friction))
                peak = tracemalloc.get_traced_memory()[1]
                tracemalloc.stop()
                log.abort()
            print(f"{sampler:8s} n = {n:8d}: peak {peak / n:.0f} bytes per contact")


if __name__ == "__main__":
    main()
