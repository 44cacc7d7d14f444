"""Memory estimates: refuse a run that cannot fit before it starts computing.

A run's peak is estimated from the contact count alone, before anything is computed: the
contact and fan arrays with the samplers' temporaries, plus what the enumerator declares
through the ``memory_estimate(n, **options) -> bytes`` attribute of its function
(:class:`fcgrasp.hookspecs.EstimatesMemory`; ``findfg``: its triple bitmap and Case (b)
sign table). The grasps a run finds are not
counted (their number is known only after the closure stage), so the estimate is a lower
bound of the peak: a run it refuses cannot fit.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import Any

from .errors import ConfigError
from .hookspecs import EstimatesMemory

__all__ = ["BYTES_PER_CONTACT", "estimate_peak", "machine_memory", "check_memory", "format_bytes"]

# Bytes per contact of the contacts and fans stages at their peak, with the run log's
# encoding of them: contacts (n, 2) points and normals, fans (n, 2, 3) wrenches, the
# samplers' arc-length temporaries and the log's protobuf copies (docs/scripts/measure_memory.py
# measures them with tracemalloc).
BYTES_PER_CONTACT = 300


def machine_memory() -> int:
    """Physical memory of this machine in bytes (0 if the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 0


def estimate_peak(
    count: int, enumerator: str, impl: Callable[..., Any], options: Mapping[str, Any]
) -> dict[str, int]:
    """Estimated bytes by part ("contacts and fans", and the enumerator's name) of a run of
    ``count`` contacts whose closure stage is ``impl`` (registered as ``enumerator``) with
    its checked ``options``."""
    n = int(count)
    parts = {"contacts and fans": BYTES_PER_CONTACT * n}
    if isinstance(impl, EstimatesMemory) and callable(impl.memory_estimate):
        parts[f"enumerator {enumerator}"] = int(impl.memory_estimate(n, **options))
    return parts


def format_bytes(b: float) -> str:
    """``b`` bytes for people: "512 bytes", "4.2 GiB", beyond TiB "1.7e+20 bytes"."""
    if b >= 1024**5:
        return f"{b:.2g} bytes"
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB"):
        if b < 1024 or unit == "TiB":
            return f"{b:.0f} {unit}" if unit == "bytes" else f"{b:.1f} {unit}"
        b /= 1024
    raise AssertionError  # pragma: no cover


def check_memory(
    count: int, parts: Mapping[str, int], source: str | None = None, force: bool = False
) -> int:
    """The estimated peak in bytes (the sum of :func:`estimate_peak`'s ``parts``);
    ConfigError when it exceeds the machine's memory, unless ``force``."""
    total = sum(parts.values())
    have = machine_memory()
    if have and total > have and not force:
        where = f"{source}: " if source else ""
        detail = ", ".join(f"{k} {format_bytes(v)}" for k, v in parts.items())
        raise ConfigError(
            f"{where}contacts.count: {count} contacts need an estimated "
            f"{format_bytes(total)} at peak ({detail}), more than this machine's "
            f"{format_bytes(have)} of memory: use a smaller count, or --ignore-memory to run anyway"
        )
    return total
