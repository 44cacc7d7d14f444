"""The benchmarks' parameters when a flag is not given: for a full run and for ``--quick``.

The one place they live: ``fcgrasp bench`` resolves every suite's parameters from here
(the report's command line spells them all out) and its flags' help shows them. The
n = 200 contacts and the friction 1120/6351 are the chapter's experiment (its section 5.5,
:mod:`fcgrasp_bench.chapter`), not the pipeline's defaults (``configs/default.yaml``).
"""

from __future__ import annotations

from typing import Any

__all__ = ["DEFAULTS", "SEED_N", "SEED_FRICTION", "LOW_FRICTION", "GALLERY", "default", "shown"]

SEED_N = 200
SEED_FRICTION = "1120/6351"  # arctan ~ 10.001 degrees
LOW_FRICTION = "349/10000"  # arctan(0.0349) ~ 1.9996 degrees
GALLERY = tuple("abcdefghi")  # the chapter's nine test objects, Figure 3.4

FULL_NS = tuple(range(50, 1501, 50))  # the chapter's grid (Figure 5.6)
QUICK_NS = (50, 100, 200, 300, 400, 600)
FULL_LOW_NS = tuple(range(100, 1601, 100))  # output sensitivity: scaling and findfg
QUICK_LOW_NS = (100, 200, 400)
FULL_ALL_NS = (200, 400, 700, 1000, 1500)
FULL_TOP_NS = (200, 400, 700, 1000, 1500, 2000)
QUICK_ALL_NS = (100, 200)
QUICK_TOP_NS = (100, 200, 300)
KEEP_BIG_N = 2000  # the keep: top memory run
LATTICE_SIDE = 51  # the lattice square of the findfg targets (and of "lattice-square")

# suite -> parameter (the flag's dest) -> (full run, --quick); "common": every suite's flags
DEFAULTS: dict[str, dict[str, tuple[Any, Any]]] = {
    "common": {"friction": (SEED_FRICTION, SEED_FRICTION)},
    "table": {"contacts": (SEED_N, 100), "objects": (GALLERY, GALLERY), "testers": (None, None)},
    "scaling": {
        "ns": (FULL_NS, QUICK_NS),
        "low_ns": (FULL_LOW_NS, QUICK_LOW_NS),
        "low_friction": (LOW_FRICTION, LOW_FRICTION),
        "tester": (None, None),
    },
    "findfg": {
        "contacts": (SEED_N, SEED_N),
        "n_large": (1000, 1000),
        "n_huge": (2000, 0),  # --quick: no n = 2000 runs (over a minute of the two)
        "lattice_side": (LATTICE_SIDE, LATTICE_SIDE),
        "low_ns": (FULL_LOW_NS, QUICK_LOW_NS),
        "dense_ns": ((200, 400), (200, 400)),
    },
    "rank": {"grasps": (500_000, 500_000), "metrics": (None, ("epsilon",))},
    "keep": {
        "ratio_ns": ((200, 700), (100,)),
        "ns_all": (FULL_ALL_NS, QUICK_ALL_NS),
        "ns_top": (FULL_TOP_NS, QUICK_TOP_NS),
        "top": (100, 100),
    },
}


def default(suite: str, name: str, quick: bool) -> Any:
    """The value of ``suite``'s parameter ``name`` when its flag is not given."""
    table = DEFAULTS["common"] if name in DEFAULTS["common"] else DEFAULTS[suite]
    return table[name][1 if quick else 0]


def _text(value: Any) -> str:
    if isinstance(value, tuple):
        if len(value) > 3 and all(isinstance(v, int) for v in value):
            steps = {b - a for a, b in zip(value[:-1], value[1:], strict=True)}
            if len(steps) == 1:
                return f"{value[0]}:{value[-1]}:{steps.pop()}"
        return ",".join(map(str, value))
    return f"{value:,}" if isinstance(value, int) else str(value)


def shown(suite: str, name: str, none: str = "") -> str:
    """The default for a flag's help: ``200; quick 100``, ``51``, or ``none`` for None."""
    full, quick = (_text(v) if v is not None else none for v in DEFAULTS[suite][name])
    return full if full == quick else f"{full}; quick {quick}"
