"""``fcgrasp bench``: the chapter's Tables 5.1-5.3 and Figure 5.6, and the speed targets.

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
    fcgrasp bench startup   start-up: import, --help, warm and cold runs, kernel load (not in all)

Every method is looked up by registered name; a missing one is reported "not registered"
and its column or target skipped, a missing gallery config falls back to the default
object, marked. ``--quick`` shrinks grids and budgets so a suite ends within two minutes.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from fcgrasp import FcgraspError, hookimpl
from fcgrasp.api import load_plugin_modules, set_quiet

from .defaults import DEFAULTS, GALLERY, KEEP_BIG_N, SEED_N, default, shown
from .harness import Settings, machine_info, say
from .inputs import _gallery_path
from .report import Report

__all__ = ["add_bench_arguments", "register_commands", "run_bench", "preset", "suite_args"]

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
        "bench", run_bench, help="benchmarks: the chapter's Tables 5.1-5.3, Figure 5.6, targets"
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
    g.add_argument("--friction", help=f"friction ({shown('common', 'friction')})")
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
    t.add_argument(
        "-n", "--contacts", type=int, help=f"contacts per object ({shown('table', 'contacts')})"
    )
    t.add_argument("--objects", type=_names, help=f"gallery letters ({shown('table', 'objects')})")
    t.add_argument("--testers", type=_names, help="testers to time (default: every registered)")
    s = suites.add_parser("scaling", parents=[common], help="Figure 5.6 (time against n)")
    s.add_argument("--ns", type=_ints, help=f"n values ({shown('scaling', 'ns')})")
    s.add_argument(
        "--low-ns", type=_ints, help=f"n of the low-friction curve ({shown('scaling', 'low_ns')})"
    )
    s.add_argument("--low-friction", help=f"about 2 degrees ({shown('scaling', 'low_friction')})")
    s.add_argument("--tester", help="brute-force tester (default: the fastest by a pilot)")
    f = suites.add_parser(
        "findfg", parents=[common], help="findfg speed and memory targets, PASS/FAIL"
    )
    f.add_argument("-n", "--contacts", type=int, help=f"contacts ({shown('findfg', 'contacts')})")
    f.add_argument("--n-large", type=int, help=f"the memory run's n ({shown('findfg', 'n_large')})")
    f.add_argument(
        "--n-huge",
        type=int,
        help=f"n of the second output-write and memory run, 0: none ({shown('findfg', 'n_huge')})",
    )
    f.add_argument(
        "--lattice-side", type=int, help=f"lattice square side ({shown('findfg', 'lattice_side')})"
    )
    f.add_argument(
        "--low-ns", type=_ints, help=f"output-sensitivity n ({shown('findfg', 'low_ns')})"
    )
    f.add_argument(
        "--dense-ns",
        type=_ints,
        help=f"n of the findfg vs dense-float rows ({shown('findfg', 'dense_ns')})",
    )
    r = suites.add_parser("rank", parents=[common], help="ranking target: epsilon speed")
    r.add_argument("--grasps", type=int, help=f"grasps to score ({shown('rank', 'grasps')})")
    r.add_argument(
        "--metrics",
        type=_names,
        help=f"metrics to time ({shown('rank', 'metrics', 'every registered')})",
    )
    k = suites.add_parser("keep", parents=[common], help="rank vs closure; keep: all vs keep: top")
    k.add_argument(
        "--ratio-ns",
        type=_ints,
        help=f"n of the rank / closure ratio ({shown('keep', 'ratio_ns')})",
    )
    k.add_argument("--ns-all", type=_ints, help=f"keep: all growth n ({shown('keep', 'ns_all')})")
    k.add_argument("--ns-top", type=_ints, help=f"keep: top growth n ({shown('keep', 'ns_top')})")
    k.add_argument("--top", type=int, help=f"grasps kept by keep: top ({shown('keep', 'top')})")
    suites.add_parser("all", parents=[common], help="table, scaling, findfg, rank, keep in turn")
    su = suites.add_parser(
        "startup", parents=[common], help="start-up times in fresh processes (issue 22)"
    )
    su.add_argument(
        "--cold-repeats", type=int, default=1, help="runs with a cold numba cache (1; slow)"
    )
    su.add_argument("--doc", type=Path, help="also write the table into this file's section")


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


def suite_args(args: argparse.Namespace, suite: str) -> argparse.Namespace:
    """``args`` with every parameter of ``suite`` that was not given taken from
    :data:`fcgrasp_bench.defaults.DEFAULTS` (full or ``--quick``)."""
    out = argparse.Namespace(**vars(args))
    for name in (*DEFAULTS["common"], *DEFAULTS.get(suite, {})):
        if getattr(out, name, None) is None:
            setattr(out, name, default(suite, name, args.quick))
    return out


def _suite_runner(suite: str, a: argparse.Namespace) -> Callable[[Report, Settings], None]:
    """The suite's run on the resolved parameters ``a`` (:func:`suite_args`)."""
    from .scaling import run_scaling
    from .table import run_table
    from .targets import run_findfg, run_rank

    if suite == "table":
        return lambda rep, st: run_table(rep, st, a.contacts, a.friction, a.objects, a.testers)
    if suite == "scaling":
        return lambda rep, st: run_scaling(
            rep, st, a.ns, a.friction, a.low_ns, a.low_friction, a.tester, Path(a.out)
        )
    if suite == "findfg":
        return lambda rep, st: run_findfg(
            rep,
            st,
            a.contacts,
            a.friction,
            a.n_large,
            a.lattice_side,
            a.low_ns,
            a.plugins,
            a.dense_ns,
            a.n_huge,
        )
    if suite == "startup":
        from .startup import run_startup

        return lambda rep, st: run_startup(rep, st, a.cold_repeats, a.doc)
    if suite == "keep":
        from .keep import run_keep

        return lambda rep, st: run_keep(
            rep, st, a.friction, a.ratio_ns, a.ns_all, a.ns_top, a.top, KEEP_BIG_N, Path(a.out)
        )
    return lambda rep, st: run_rank(rep, st, a.grasps, a.friction, a.metrics)


def run_bench(args: argparse.Namespace, suites: Sequence[str] | None = None) -> int:
    """Run the suite(s) of ``args``; print each report, write its files under ``--out``.

    Exit status 1 when any target of any suite is FAIL (the reports are written all the
    same), else 0."""
    set_quiet(True)  # no progress bars inside timed code
    load_plugin_modules(args.plugins)
    settings = preset(args.quick, args)
    todo = suites or (SUITES if args.suite == "all" else (args.suite,))
    asked = getattr(args, "objects", None)
    if asked and not any(_gallery_path(x) is not None for x in asked):
        # named objects of which none exists: an error, not the default object's row
        raise FcgraspError(
            f"bench table --objects: no gallery config for {', '.join(map(repr, asked))}"
            f" (the gallery has {','.join(GALLERY)})"
        )
    failed: list[str] = []
    for suite in todo:
        a = suite_args(args, suite)
        report = Report(suite, _command(a, suite), machine_info(), quick=settings.quick)
        _suite_runner(suite, a)(report, settings)
        if args.log:
            from .logrun import log_run

            gallery = {"table": a.objects[0] if suite == "table" else None, "scaling": "d"}
            n = a.contacts if "contacts" in DEFAULTS.get(suite, {}) else SEED_N
            log = Path(args.log) if len(todo) == 1 else Path(args.log).with_suffix(f".{suite}.mcap")
            report.note(log_run(log, gallery.get(suite), n, a.friction))
        paths = report.write(Path(args.out))
        sys.stdout.write(report.markdown())
        sys.stdout.flush()
        say(f"{suite}: wrote " + ", ".join(str(p) for p in paths))
        failed += [f"{suite}: {t.name}" for t in report.targets if t.passed is False]
    if failed:
        say(f"{len(failed)} target{'s' if len(failed) > 1 else ''} FAIL: " + "; ".join(failed))
        return 1
    return 0
