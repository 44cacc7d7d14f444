"""``fcgrasp batch``: the pipeline over a data set of object files (docs/batch.md).

Added through the ``register_commands`` hook like any plugin's command. Flags override the
config's ``batch:`` section (its defaults: ``configs/default.yaml``), and
:class:`fcgrasp.options.BatchSection` checks the result. Exit status: 0 when every object
is ok, 1 when any failed, 2 for a bad config or command line, 130 on Ctrl-C (the summary
keeps every finished row).
"""

from __future__ import annotations

import argparse
import sys

from fcgrasp import hookimpl


def _batch(args: argparse.Namespace) -> int:
    from fcgrasp.api import set_quiet
    from fcgrasp.batch import run_batch

    set_quiet(args.quiet)
    result = None
    try:
        result = run_batch(
            args.config,
            args.objects,
            args.out,
            executor=args.executor,
            workers=args.workers,
            timeout=args.timeout,
            max_file_mb=args.max_file_mb,
            force=True if args.force else None,
            address=args.address,
        )
    except KeyboardInterrupt:
        print(
            "fcgrasp: interrupted (the summary keeps every finished object; "
            "run the same command again to go on)",
            file=sys.stderr,
        )
        return 130
    ok, failed = result.ok, result.failed
    line = (
        f"batch: {len(result.rows)} object{'' if len(result.rows) == 1 else 's'}: "
        f"{ok} ok, {failed} failed "
        f"({result.ran} run, {result.skipped} already ok); summary: {result.summary}"
    )
    if result.plot:
        line += f"; plot: {result.plot}"
    print(line)
    for row in result.rows:
        if row["status"] != "ok":
            err = row["error"]
            print(
                f"  failed: {err}"
                if err.startswith(row["object"])
                else f"  failed: {row['object']}: {err}"
            )
    return result.exit_code


@hookimpl
def register_commands(cli):
    p = cli.add_command(
        "batch",
        _batch,
        help="run the pipeline over many object files (local processes or Ray)",
    )
    p.add_argument("config", nargs="?", help="YAML config whose object: is the template")
    p.add_argument(
        "--objects",
        nargs="+",
        metavar="PATTERN",
        help="object files: globs (** recurses), files or folders (default: batch.objects)",
    )
    p.add_argument("--out", help="output folder: summary.parquet, summary.png, logs/")
    p.add_argument("--executor", help="registered executor: local, ray, ... (batch.executor)")
    p.add_argument(
        "--workers", type=int, help="jobs at once (default: batch.workers, else the usable cores)"
    )
    p.add_argument("--timeout", type=float, help="seconds per object (default: batch.timeout)")
    p.add_argument(
        "--max-file-mb", type=float, help="larger files fail their row (default: batch.max_file_mb)"
    )
    p.add_argument("--address", help="Ray cluster address (default: $FCGRASP_RAY_ADDRESS)")
    p.add_argument("--force", action="store_true", help="run objects already ok again")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
