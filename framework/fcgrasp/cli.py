"""The ``fcgrasp`` command line: run, validate, plugins, bench.

Errors print one line ``fcgrasp: error: ...`` on stderr and exit 2 (``--debug`` shows the
traceback instead).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import __version__
from .bench import add_bench_parser, run_bench
from .budget import check_memory, format_bytes
from .config import load_config
from .errors import FcgraspError
from .pipeline import build_shape, check_config, run_pipeline
from .plugins import REGISTRIES, get_plugin_manager, load_plugin_modules, registry
from .progress import set_quiet
from .runlog import check_log_target, default_log_path
from .types import RunResult

COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {}


def command(name: str) -> Callable[[Callable[[argparse.Namespace], int]], Any]:
    def deco(fn: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
        COMMANDS[name] = fn
        return fn

    return deco


def summary(result: RunResult) -> str:
    """The end-of-run summary: sizes, time per stage, the top grasps and their scores."""
    g = result.grasps
    n = len(result.contacts)
    lines = [
        f"run {result.config.get('name', 'run')}: n = {n} contacts, "
        f"K = {len(g)} force-closure grasps of C(n,3) = {n * (n - 1) * (n - 2) // 6}",
    ]
    if g.pairs is not None:
        lines.append(f"two-finger force-closure pairs: {len(g.pairs)}")
    lines.append(
        "time: "
        + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in result.timings.items())
        + f" (total {sum(result.timings.values()) * 1e3:.1f} ms)"
    )
    if len(result.top):
        lines.append(f"top {len(result.top)} grasps (rank, contacts i j k, score):")
        scores = g.scores if g.scores is not None else np.zeros(len(g))
        for r, row in enumerate(result.top, 1):
            i, j, k = g.triples[row]
            lines.append(f"  {r:3d}  {i:5d} {j:5d} {k:5d}  {scores[row]:.6g}")
    if result.log_path:
        lines.append(f"log: {result.log_path}")
    return "\n".join(lines)


@command("run")
def _run(args: argparse.Namespace) -> int:
    set_quiet(args.quiet)
    cfg = load_config(args.config)
    # the CLI always logs: --out, else log.output, else runs/<name>-<timestamp>.mcap
    out = args.out or (cfg.get("log") or {}).get("output") or default_log_path(cfg["name"])
    source = args.config or "default.yaml"
    try:  # before any work: a log that cannot be written is known now
        check_log_target(out, args.force, probe=True)
    except FcgraspError as exc:
        field = "--out" if args.out else f"{source}: log.output"
        raise FcgraspError(f"{field} {exc}") from None
    result = run_pipeline(cfg, out=str(out), force=args.force, source=source)
    print(summary(result))
    return 0


@command("replay")
def _replay(args: argparse.Namespace) -> int:
    from .replay import replay  # rerun is imported only for this command

    ranked = None if args.ranked == 0 else args.ranked
    counts = replay(
        args.log,
        save=args.save,
        spawn=args.spawn,
        serve_web=args.serve_web,
        ranked=ranked,
        force=args.force,
    )
    what = ", ".join(f"{k} {v}" for k, v in counts.items())
    print(f"replayed {args.log}" + (f" into {args.save}" if args.save else "") + f": {what}")
    return 0


@command("validate")
def _validate(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    check_config(cfg, args.config)
    shape = build_shape(cfg, args.config)  # parameters, files, polygon validity
    peak = check_memory(cfg, args.config, force=args.force)
    print(
        f"{args.config}: ok (object {shape.name!r}, {cfg['contacts']['count']} contacts, "
        f"estimated peak memory {format_bytes(peak)} before the grasps it finds)"
    )
    return 0


@command("plugins")
def _plugins(args: argparse.Namespace) -> int:
    if args.config:
        load_plugin_modules(load_config(args.config).get("plugins") or [])
    get_plugin_manager()
    for kind in REGISTRIES:
        print(f"{kind}:")
        for name, reg in sorted(registry(kind).items()):
            where = reg.plugin + (f" ({reg.distribution})" if reg.distribution else "")
            print(f"  {name:22s} {where}  {reg.description}".rstrip())
    return 0


@command("bench")
def _bench(args: argparse.Namespace) -> int:
    return run_bench(args)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fcgrasp", description="Exact enumeration of planar force-closure grasps."
    )
    p.add_argument("--version", action="version", version=f"fcgrasp {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a pipeline (default: the embedded default config)")
    r.add_argument("config", nargs="?", help="YAML config (default: embedded default.yaml)")
    r.add_argument(
        "--out", help="MCAP log file to write (default: runs/<name>-<UTC timestamp>.mcap)"
    )
    r.add_argument(
        "--force",
        action="store_true",
        help="overwrite an existing log file; run even if the memory estimate exceeds memory",
    )
    r.add_argument("--quiet", action="store_true", help="no progress display")
    rp = sub.add_parser("replay", help="replay a run log (MCAP) in the rerun viewer")
    rp.add_argument("log", help="run log written by `fcgrasp run` (.mcap)")
    mode = rp.add_mutually_exclusive_group(required=True)
    mode.add_argument("--save", metavar="OUT.rrd", help="write a rerun recording file")
    mode.add_argument("--spawn", action="store_true", help="open a rerun viewer")
    mode.add_argument("--serve-web", action="store_true", help="serve a web viewer")
    rp.add_argument(
        "--ranked", type=int, default=100, help="grasps on the rank timeline (0: all; default 100)"
    )
    rp.add_argument("--force", action="store_true", help="overwrite an existing --save file")
    v = sub.add_parser("validate", help="check a config without running it")
    v.add_argument("config")
    v.add_argument(
        "--force", action="store_true", help="accept a memory estimate above the machine's memory"
    )
    pl = sub.add_parser("plugins", help="list registered implementations by stage")
    pl.add_argument("config", nargs="?", help="also load the plugins a config names")
    add_bench_parser(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except (FcgraspError, ValueError, OSError) as exc:
        if args.debug:
            raise
        msg = str(exc).replace("\n", " ") or type(exc).__name__
        print(f"fcgrasp: error: {msg}{_note(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"fcgrasp: interrupted{_note(exc)}", file=sys.stderr)
        return 130


def _note(exc: BaseException) -> str:
    note = getattr(exc, "fcgrasp_note", None)
    return f" ({note})" if note else ""


if __name__ == "__main__":
    sys.exit(main())
