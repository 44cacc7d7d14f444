"""``fcgrasp bench``: the seed's Tables 5.1-5.3 and Figure 5.6, and the speed targets.

This package (``fcgrasp_bench``, in the repository's ``benchmarks/``) is a plugin like any
other: its ``bench`` entry point in the ``fcgrasp`` group adds the command through the
``register_commands`` hook. The host knows nothing about benchmarks.

Suites (each writes ``<suite>.md``, CSV tables and ``<suite>_machine.json`` to ``--out``):

    fcgrasp bench table     Tables 5.1-5.3 on the nine gallery objects, n = 200
    fcgrasp bench scaling   Figure 5.6: time against n on object (d), crossover, exponents
    fcgrasp bench findfg    findfg's speed and memory targets, PASS/FAIL
    fcgrasp bench rank      the ranking target: epsilon over 500,000 grasps
    fcgrasp bench keep      rank against closure; keep: all against keep: top up to n = 2000
    fcgrasp bench all       the five in turn

Every method is looked up by registered name; a missing one is reported "not registered"
and its column or target skipped, a missing gallery config falls back to the default
object, marked. ``--quick`` shrinks grids and budgets so a suite ends within two minutes.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from fcgrasp import hookimpl
from fcgrasp.errors import FcgraspError
from fcgrasp.plugins import load_plugin_modules
from fcgrasp.progress import set_quiet

from .harness import Settings, machine_info, say
from .inputs import GALLERY, _gallery_path
from .report import Report

__all__ = ["add_bench_arguments", "register_commands", "run_bench", "preset"]

SUITES = ("table", "scaling", "findfg", "rank", "keep")


def preset(quick: bool, args: argparse.Namespace | None = None) -> Settings:
    """Measurement settings: the full or quick preset, with any explicit overrides."""
    base = (
        Settings(repeats=3, warmup=1, max_seconds=3.0, budget=0.5, quick=True)
        if quick
        else Settings(repeats=5, warmup=1, max_seconds=30.0, budget=30.0)
    )
    if args is None:
        return base
    kw = {k: getattr(args, k) for k in ("repeats", "warmup", "max_seconds", "budget", "seed")}
    return Settings(**{**base.__dict__, **{k: v for k, v in kw.items() if v is not None}})


def _ints(text: str) -> tuple[int, ...]:
    """``"50,100,200"`` or an inclusive range ``"50:1500:50"``."""
    try:
        if ":" in text:
            a, b, *c = (int(x) for x in text.split(":"))
            return tuple(range(a, b + 1, c[0] if c else 1))
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected 50,100,... or start:stop:step, got {text!r}"
        ) from None


def _names(text: str) -> tuple[str, ...]:
    return tuple(x.strip() for x in text.split(",") if x.strip())


@hookimpl
def register_commands(cli) -> None:
    """Add ``fcgrasp bench`` and its suites."""
    b = cli.add_command(
        "bench", run_bench, help="benchmarks: the seed's Tables 5.1-5.3, Figure 5.6, targets"
    )
    add_bench_arguments(b)


def add_bench_arguments(b: argparse.ArgumentParser) -> None:
    """Add the suites and their options to the ``bench`` parser ``b``."""
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("measurement")
    g.add_argument("--out", default="bench-out", help="output directory (default bench-out/)")
    g.add_argument("--quick", action="store_true", help="fewer points, small budgets (< 2 min)")
    g.add_argument("--repeats", type=int, help="timed runs per measurement (5; quick 3)")
    g.add_argument("--warmup", type=int, help="untimed runs first (1)")
    g.add_argument(
        "--max-seconds", type=float, help="cap on timed work per measurement (30; quick 3)"
    )
    g.add_argument(
        "--budget",
        type=float,
        help="brute force estimated to take longer than this (s) is sampled (30; quick 0.5)",
    )
    g.add_argument("--seed", type=int, help="seed of the random samples (0)")
    g.add_argument("--friction", default="1120/6351", help='friction (default "1120/6351")')
    g.add_argument(
        "--plugins",
        type=_names,
        default=(),
        help="extra plugin modules to import (like a config's plugins:), e.g. my_enumerator",
    )
    g.add_argument(
        "--log",
        metavar="FILE",
        help="also run the pipeline once on the suite's main input, logged to FILE (MCAP)",
    )
    suites = b.add_subparsers(dest="suite", required=True)
    t = suites.add_parser("table", parents=[common], help="Tables 5.1-5.3 (gallery objects)")
    t.add_argument("-n", "--contacts", type=int, help="contacts per object (200; quick 100)")
    t.add_argument("--objects", type=_names, default=GALLERY, help="gallery letters (a,...,i)")
    t.add_argument("--testers", type=_names, help="testers to time (default: every registered)")
    s = suites.add_parser("scaling", parents=[common], help="Figure 5.6 (time against n)")
    s.add_argument("--ns", type=_ints, help="n values (50:1500:50; quick 50,100,200,300,400,600)")
    s.add_argument("--low-ns", type=_ints, help="n of the low-friction curve (100:1600:100)")
    s.add_argument("--low-friction", default="349/10000", help="about 2 degrees (349/10000)")
    s.add_argument("--tester", help="brute-force tester (default: the fastest by a pilot)")
    f = suites.add_parser(
        "findfg", parents=[common], help="findfg speed and memory targets, PASS/FAIL"
    )
    f.add_argument("-n", "--contacts", type=int, default=200, help="contacts (200)")
    f.add_argument("--n-large", type=int, default=1000, help="the memory run's n (1000)")
    f.add_argument("--lattice-side", type=int, default=51, help="lattice square side (51)")
    f.add_argument(
        "--low-ns", type=_ints, help="output-sensitivity n (100:1600:100; quick 100,200,400)"
    )
    f.add_argument(
        "--dense-ns", type=_ints, help="n of the findfg vs dense-float rows (200,400; quick -n)"
    )
    r = suites.add_parser("rank", parents=[common], help="ranking target: epsilon speed")
    r.add_argument("--grasps", type=int, default=500_000, help="grasps to score (500000)")
    r.add_argument(
        "--metrics", type=_names, help="metrics to time (default: every registered; quick: epsilon)"
    )
    k = suites.add_parser("keep", parents=[common], help="rank vs closure; keep: all vs keep: top")
    k.add_argument("--ratio-ns", type=_ints, help="n of the rank / closure ratio (200,700)")
    k.add_argument("--ns-all", type=_ints, help="keep: all growth n (200,400,700,1000,1500)")
    k.add_argument("--ns-top", type=_ints, help="keep: top growth n (... 1500,2000)")
    k.add_argument("--top", type=int, default=100, help="grasps kept by keep: top (100)")
    suites.add_parser("all", parents=[common], help="table, scaling, findfg, rank, keep in turn")


def _command(args: argparse.Namespace, suite: str) -> str:
    """The effective command line, every option spelled out (for the report)."""
    skip = {"command", "suite", "debug"}
    parts = ["fcgrasp", "bench", suite]
    for k, v in vars(args).items():
        if k in skip or v is None or v is False or v == ():
            continue
        flag = "--" + k.replace("_", "-")
        if v is True:
            parts.append(flag)
        elif isinstance(v, tuple):
            parts += [flag, ",".join(map(str, v))]
        else:
            parts += [flag, str(v)]
    return " ".join(parts)


def _suite_runner(suite: str, args: argparse.Namespace) -> Callable[[Report, Settings], None]:
    from .scaling import FULL_LOW_NS, FULL_NS, QUICK_LOW_NS, QUICK_NS, run_scaling
    from .table import run_table
    from .targets import run_findfg, run_rank

    quick = args.quick
    friction = args.friction
    out = Path(args.out)
    get = lambda name, default: getattr(args, name, None) or default  # noqa: E731
    if suite == "table":
        n = get("contacts", 100 if quick else 200)
        asked = getattr(args, "objects", None)
        if asked and not any(_gallery_path(x) is not None for x in asked):
            # named objects of which none exists: an error, not the default object's row
            raise FcgraspError(
                f"bench table --objects: no gallery config for {', '.join(map(repr, asked))}"
                f" (the gallery has {','.join(GALLERY)})"
            )
        return lambda rep, st: run_table(
            rep, st, n, friction, get("objects", GALLERY), get("testers", None)
        )
    if suite == "scaling":
        return lambda rep, st: run_scaling(
            rep,
            st,
            get("ns", QUICK_NS if quick else FULL_NS),
            friction,
            get("low_ns", QUICK_LOW_NS if quick else FULL_LOW_NS),
            get("low_friction", "349/10000"),
            get("tester", None),
            out,
        )
    if suite == "findfg":
        return lambda rep, st: run_findfg(
            rep,
            st,
            get("contacts", 200),
            friction,
            get("n_large", 1000),
            get("lattice_side", 51),
            get("low_ns", QUICK_LOW_NS if quick else FULL_LOW_NS),
            args.plugins,
            get("dense_ns", (200, 400)),
        )
    if suite == "keep":
        from .keep import FULL_ALL_NS, FULL_TOP_NS, QUICK_ALL_NS, QUICK_TOP_NS, run_keep

        return lambda rep, st: run_keep(
            rep,
            st,
            friction,
            get("ratio_ns", (100,) if quick else (200, 700)),
            get("ns_all", QUICK_ALL_NS if quick else FULL_ALL_NS),
            get("ns_top", QUICK_TOP_NS if quick else FULL_TOP_NS),
            get("top", 100),
            2000,
            out,
        )
    metrics = get("metrics", ("epsilon",) if quick else None)
    return lambda rep, st: run_rank(rep, st, get("grasps", 500_000), friction, metrics)


def run_bench(args: argparse.Namespace, suites: Sequence[str] | None = None) -> int:
    """Run the suite(s) of ``args``; print each report, write its files under ``--out``."""
    set_quiet(True)  # no progress bars inside timed code
    load_plugin_modules(args.plugins)
    settings = preset(args.quick, args)
    todo = suites or (SUITES if args.suite == "all" else (args.suite,))
    for suite in todo:
        report = Report(suite, _command(args, suite), machine_info(), quick=settings.quick)
        _suite_runner(suite, args)(report, settings)
        if args.log:
            from .logrun import log_run

            gallery = {"table": getattr(args, "objects", GALLERY)[0], "scaling": "d"}.get(suite)
            n = getattr(args, "contacts", None) or 200
            log = Path(args.log) if len(todo) == 1 else Path(args.log).with_suffix(f".{suite}.mcap")
            report.note(log_run(log, gallery, n, args.friction))
        paths = report.write(Path(args.out))
        sys.stdout.write(report.markdown())
        sys.stdout.flush()
        say(f"{suite}: wrote " + ", ".join(str(p) for p in paths))
    return 0
