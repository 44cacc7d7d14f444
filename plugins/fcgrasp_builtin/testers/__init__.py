"""The single-query force-closure testers of the benchmark tables (docs/benchmarks.md), and the LP.

One module per tester; each takes ``(fans, triples (K, 3) int64) -> (K,) bool`` and decides
by its own float method and tolerance (none calls another tester or ``exact``). What each
computes, its reference and its tolerance are in its module docstring; its cost and its
disagreements with ``exact`` on degenerate lattice inputs are in docs/testers.md (written
from the runs of ``docs/scripts/measure_testers.py``).
"""

from __future__ import annotations

from fcgrasp import hookimpl

from . import bm, gjk, liu, llc, lp, nsc, zw

TESTERS = {
    "nsc": (nsc.nsc, "force/torque decomposition (docs/algorithm.md section 2), vectorised float"),
    "bm": (bm.bm, "convex hull by Qhull (scipy), origin strictly inside every facet"),
    "llc": (llc.llc, "Li-Liu-Cai 2003 planar force-focus condition, vectorised float"),
    "gjk": (gjk.gjk, "GJK distance origin-to-hull, penetration depth on the boundary"),
    "liu": (liu.liu, "Liu 1999 ray-shooting LP from the wrench centroid (scipy HiGHS)"),
    "zw": (zw.zw, "Zhu-Wang 2003 Q-distance by GJK ray casting, vectorised float"),
    "lp": (lp.lp, "textbook LP: full rank and a strictly positive null combination"),
}


@hookimpl
def register_testers(register):
    for name, (impl, description) in TESTERS.items():
        register(name, impl, description=description)
