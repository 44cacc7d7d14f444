"""Stand-ins for the benchmarked names other issues provide, for tests/test_bench.py.

Registers ``findfg``, ``findfg-no-case-b``, ``dense-float`` (brute force with the exact
tester), a tester ``nsc`` (the exact tester) and a metric ``epsilon`` (triangle area),
each only if no installed plugin provides that name already, so the bench suites can be
exercised on every column before the real implementations are merged.

``findfg-no-case-b`` here drops the last triple ``findfg`` finds, so Table 5.2's
Case-(b)-exclusive count is known (1) when both are these stand-ins.
"""

from __future__ import annotations

import pluggy
from fcgrasp import Grasps, hookimpl, hookspecs
from fcgrasp.plugins import REGISTRIES
from fcgrasp_builtin.bruteforce import bruteforce
from fcgrasp_builtin.exact import exact
from fcgrasp_builtin.metrics.scores import triangle_area


def _installed() -> dict[str, set[str]]:
    """Names every entry-point plugin registers, per registry (without this module)."""
    pm = pluggy.PluginManager("fcgrasp")
    pm.add_hookspecs(hookspecs)
    pm.load_setuptools_entrypoints("fcgrasp")
    names: dict[str, set[str]] = {}
    for kind, hook in REGISTRIES.items():
        names[kind] = set()
        getattr(pm.hook, hook)(register=lambda name, fn, description="", k=kind: names[k].add(name))
    return names


INSTALLED = _installed()


def fake_findfg(fans) -> Grasps:
    g = bruteforce(fans, "exact")
    return g.replace(stats={"found": 3 * len(g), "unique": len(g)})


def fake_findfg_no_case_b(fans) -> Grasps:
    g = bruteforce(fans, "exact")
    return Grasps(g.triples[:-1], n=g.n, stats={"found": 3 * (len(g) - 1), "unique": len(g) - 1})


def _register(kind: str, register, name: str, fn) -> None:
    if name not in INSTALLED[kind]:
        register(name, fn, "test stand-in (tests/bench_fakes.py)")


@hookimpl
def register_enumerators(register):
    _register("enumerators", register, "findfg", fake_findfg)
    _register("enumerators", register, "findfg-no-case-b", fake_findfg_no_case_b)
    _register("enumerators", register, "dense-float", lambda fans: bruteforce(fans, "exact"))


@hookimpl
def register_testers(register):
    _register("testers", register, "nsc", exact)


@hookimpl
def register_metrics(register):
    _register("metrics", register, "epsilon", triangle_area)
