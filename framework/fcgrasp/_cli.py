"""The ``fcgrasp`` command line: run, replay, validate, plugins, and plugins' commands.

Plugins add subcommands through the ``register_commands`` hook (``fcgrasp bench`` is one,
from the ``fcgrasp_bench`` package in ``benchmarks/``). fcgrasp's own errors
(:class:`fcgrasp.FcgraspError`: bad config, bad input, plugin problems) and I/O errors
print one line ``fcgrasp: error: ...`` on stderr and exit 2 (``--debug`` shows the
traceback instead); any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ._budget import format_bytes
from ._cuts import check_count
from ._startup import restore_interrupt
from ._version import __version__
from .config import load_config
from .errors import FcgraspError, InputError, PluginError, RunFailed, RunInterrupted
from .pipeline import _check_memory_of, build_shape, run_pipeline
from .planning import build_plan
from .plot import _check_plot_target, plot_run
from .plugins import (
    REGISTRIES,
    _call_contained,
    _distribution_of,
    _report_problem,
    get_plugin_manager,
    problems,
    registry,
)
from .progress import set_quiet
from .runlog._writer import _check_log_target, _default_log_path
from .types import Friction, RunResult

Handler = Callable[[argparse.Namespace], int]
RUN_EVENTS = (
    "fcgrasp_run_started",
    "fcgrasp_stage_finished",
    "fcgrasp_run_finished",
    "fcgrasp_run_failed",
    "fcgrasp_log",
)
COMMANDS: dict[str, Handler] = {}


def command(name: str) -> Callable[[Handler], Handler]:
    def deco(fn: Handler) -> Handler:
        COMMANDS[name] = fn
        return fn

    return deco


@dataclass(frozen=True)
class PluginCommand:
    """A subcommand a plugin added: its handler and where it comes from."""

    name: str
    handler: Handler
    plugin: str
    distribution: str | None
    help: str = ""


class PluginCommands:
    """One plugin's :class:`fcgrasp.Commands` (the ``cli`` its ``register_commands`` hook
    receives): the commands it adds go to the ``fcgrasp`` parser, named after the plugin."""

    def __init__(
        self,
        subparsers: argparse._SubParsersAction,
        added: dict[str, PluginCommand],
        plugin: str,
        distribution: str | None,
    ) -> None:
        self._sub = subparsers
        self._added = added
        self._plugin = plugin
        self._distribution = distribution

    def add_command(
        self, name: str, handler: Handler, help: str = "", description: str | None = None
    ) -> argparse.ArgumentParser:
        """Add ``fcgrasp NAME``; a name already taken is a PluginError naming both owners."""
        if not isinstance(name, str) or not name or name.startswith("-"):
            raise PluginError(f"plugin {self._plugin!r} added an invalid command name {name!r}")
        if not callable(handler):
            raise PluginError(f"plugin {self._plugin!r}: command {name!r} has no callable handler")
        if name in COMMANDS:
            raise PluginError(
                f"plugin {self._plugin!r} added command {name!r}, a built-in fcgrasp command"
            )
        if name in self._added:
            raise PluginError(
                f"command {name!r} is added by both plugin {self._added[name].plugin!r} "
                f"and plugin {self._plugin!r}"
            )
        parser = self._sub.add_parser(name, help=help, description=description or help)
        debug_flag(parser)
        self._added[name] = PluginCommand(name, handler, self._plugin, self._distribution, help)
        return parser


# commands the plugins added while building the parser (name -> PluginCommand)
PLUGIN_COMMANDS: dict[str, PluginCommand] = {}
_LISTED: list[bool] = []  # non-empty once `fcgrasp plugins` has printed the problems


def summary(result: RunResult) -> str:
    """The end-of-run summary: sizes, time per stage, the top grasps and their scores."""
    g = result.grasps
    n = len(result.contacts)
    kept = g.stats.get("keep") == "top"  # only the top grasps are held; K is counted
    lines = [
        f"run {result.config.get('name', 'run')}: n = {n} contacts, "
        f"K = {plural(g.stats['unique'] if kept else len(g), 'force-closure grasp')} of "
        f"C(n,3) = {n * (n - 1) * (n - 2) // 6:,}"
        + (f" ({len(g):,} kept: keep top)" if kept else ""),
    ]
    lines += [f"object: {note}" for note in result.object_notes]
    if g.pairs is not None:
        lines.append(f"two-finger force-closure pairs: {len(g.pairs)}")
    lines.append(
        "time: "
        + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in result.timings.items())
        + f" (total {sum(result.timings.values()) * 1e3:.1f} ms)"
    )
    cuts = result.top_cuts()  # an object cut at several heights: each grasp's cut
    if result.cut_heights:
        counts = result.contacts.meta.get("cut_counts", [])
        lines.append(
            f"cuts: {len(result.cut_heights)} at heights "
            + ", ".join(f"{h:.6g}" for h in result.cut_heights)
            + f" along the normal ({', '.join(map(str, counts))} contacts)"
        )
    if len(result.top):
        head = "rank, contacts i j k, score" + (", cut" if cuts is not None else "")
        lines.append(f"top {plural(len(result.top), 'grasp')} ({head}):")
        scores = g.scores if g.scores is not None else np.zeros(len(g))
        for r, row in enumerate(result.top, 1):
            i, j, k = g.triples[row]
            cut = "" if cuts is None else f"  cut {cuts[r - 1]}"
            lines.append(f"  {r:3d}  {i:5d} {j:5d} {k:5d}  {scores[row]:.6g}{cut}")
    if result.log_path:
        lines.append(f"log: {result.log_path}")
    return "\n".join(lines)


@command("run")
def _run(args: argparse.Namespace) -> int:
    set_quiet(args.quiet)
    cfg = load_config(args.config)
    # the CLI always logs: --out, else log.output, else runs/<name>-<timestamp>.mcap
    out = args.out or cfg["log"]["output"] or _default_log_path(cfg["name"])
    source = args.config or "default.yaml"
    try:  # before any work: a log that cannot be written is known now
        _check_log_target(out, args.force, probe=True)
    except FcgraspError as exc:
        field = "--out" if args.out else f"{source}: log.output"
        raise FcgraspError(f"{field} {exc}") from None
    _friction_warning(cfg, source)
    if args.plot:
        _check_plot_target(args.plot, args.force)
    result = run_pipeline(
        cfg, out=str(out), force=args.force, ignore_memory=args.ignore_memory, source=source
    )
    print(summary(result))
    if args.plot:
        print(f"plot: {plot_run(result, args.plot)}")
    for line in result.failures:  # an observer failed after the result existed
        where = f"log {result.log_path}: status finished, the failure recorded"
        _error(f"{line} ({where if result.log_path else 'no log'})")
    return 2 if result.failures else 0


@command("replay")
def _replay(args: argparse.Namespace) -> int:
    from ._replay import replay  # rerun is imported only for this command

    ranked = None if args.ranked == 0 else args.ranked
    counts = replay(
        args.log,
        save=args.save,
        spawn=args.spawn,
        serve_web=args.serve_web,
        ranked=ranked,
        force=args.force,
        all_fans=args.all_fans,
        port=args.port,
        web_port=args.web_port,
    )
    what = ", ".join(f"{k} {v}" for k, v in counts.items())
    print(f"replayed {args.log}" + (f" into {args.save}" if args.save else "") + f": {what}")
    return 0


@command("validate")
def _validate(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    _friction_warning(cfg, args.config)
    if cfg["batch"]["objects"]:
        return _validate_template(cfg, args)
    plan = build_plan(cfg, args.config)  # every registry built: each broken plugin reported
    shape = build_shape(plan)  # parameters, files, polygon validity
    try:
        check_count(shape, plan.count)  # an object cut at several heights: 3 per cut
    except InputError as exc:
        raise InputError(f"{args.config}: {exc}") from None
    peak = _check_memory_of(plan, force=args.ignore_memory)
    print(
        f"{args.config}: ok (object {shape.name!r}, {plan.count} contacts, "
        f"estimated peak memory {format_bytes(peak)} before the grasps it finds)"
    )
    return 0


def _friction_warning(cfg: dict, source: str) -> None:
    """``fcgrasp: warning:`` for a bare mu above 1.5, naming its angle (see
    :meth:`fcgrasp.Friction.large_mu_warning`)."""
    line = Friction.parse(cfg["fans"]["friction"]).large_mu_warning()
    if line:
        print(f"fcgrasp: warning: {source}: fans.friction: {line}", file=sys.stderr)


def _validate_template(cfg: dict, args: argparse.Namespace) -> int:
    """``validate`` of a batch template (a config with ``batch.objects``): every matched file
    gets its object config, checked like a run's, so a file type that no source reads, or
    an option its source does not take, is known before the batch starts."""
    from collections import Counter
    from pathlib import Path

    from .batch._objects import match_objects, object_config, reads  # pyarrow: templates only

    files = match_objects(cfg["batch"]["objects"], field=f"{args.config}: batch.objects")
    sources = reads()
    kinds: Counter[tuple[str, str]] = Counter()
    plan = None
    for file in files:
        one = object_config(cfg, file, "validate.mcap", source=args.config)
        kind = (Path(file).suffix.lower() or "(none)", one["object"]["type"])
        if kind[1] in sources and kind[0] not in sources[kind[1]]:
            raise FcgraspError(
                f"{args.config}: {file}: {kind[1]!r} does not read {kind[0]!r} files, and no "
                f"built-in source does (its row would fail)"
            )
        if kind not in kinds:  # every registry; the sampler, builder, ...; this source's options
            plan = build_plan(one, f"{args.config} (for {file})")
        kinds[kind] += 1
    assert plan is not None  # match_objects matched a file at least
    peak = _check_memory_of(plan, force=args.ignore_memory)  # every object's count and closure
    what = ", ".join(f"{n} {ext} -> {otype}" for (ext, otype), n in sorted(kinds.items()))
    print(
        f"{args.config}: ok as a batch template ({plural(len(files), 'file')}: {what}; "
        f"{cfg['contacts']['count']} contacts, estimated peak memory {format_bytes(peak)} "
        "per object before the grasps it finds)"
    )
    return 0


def plural(n: int, word: str) -> str:
    """``1 file``, ``2 files``, ``63,232 grasps``."""
    return f"{n} {word}" if n == 1 else f"{n:,} {word}s"


@command("plugins")
def _plugins(args: argparse.Namespace) -> int:
    if args.config:
        load_config(args.config)  # imports and registers the plugins it names
    get_plugin_manager()
    rows: dict[str, list[tuple[str, str, str]]] = {}  # stage -> (name, where, description)
    for kind in REGISTRIES:
        rows[kind] = [
            (
                name,
                reg.plugin + (f" ({reg.distribution})" if reg.distribution else ""),
                reg.description.replace("``", ""),  # a docstring's line, read in a terminal
            )
            for name, reg in sorted(registry(kind).items())
        ]
    rows["commands"] = [
        (name, cmd.plugin + (f" ({cmd.distribution})" if cmd.distribution else ""), cmd.help)
        for name, cmd in sorted(PLUGIN_COMMANDS.items())
    ]
    # one column width for every stage, so that the descriptions line up
    width = max((len(w) for stage in rows.values() for _, w, _ in stage), default=0)
    for stage, entries in rows.items():
        print(f"{stage}:")
        for name, where, description in entries:
            print(f"  {name:22s} {where:{width}s}  {description}".rstrip())
    pm = get_plugin_manager()
    print("run events:")
    for name, plugin in sorted(pm.list_name_plugin(), key=lambda np_: str(np_[0])):
        mine = {h.name for h in pm.get_hookcallers(plugin) or ()}
        hooks = [event for event in RUN_EVENTS if event in mine]
        if hooks:
            dist = _distribution_of(plugin)
            where = str(name) + (f" ({dist})" if dist else "")
            print(f"  {where}  {', '.join(hooks)}")
    _LISTED.append(True)
    found = problems()
    if found:
        print("problems:")
        for line in found:
            print(f"  {line}")
    return 0


def debug_flag(parser: argparse.ArgumentParser) -> None:
    """``--debug`` after the subcommand too (``fcgrasp run x.yaml --debug``); its default is
    left to the top-level flag, so that ``fcgrasp --debug run`` keeps working."""
    parser.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors"
    )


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
    r.add_argument("--force", action="store_true", help="overwrite an existing log file")
    r.add_argument(
        "--ignore-memory",
        action="store_true",
        help="run even if the memory estimate exceeds the machine's memory",
    )
    r.add_argument("--quiet", action="store_true", help="no progress display")
    r.add_argument(
        "--plot",
        metavar="PICTURE",
        help="also draw the object, contacts and top grasps to PICTURE (.png, .svg or .pdf)",
    )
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
    rp.add_argument(
        "--all-fans",
        action="store_true",
        help="also draw every contact's fan in the wrench space (default: the selected grasp's)",
    )
    rp.add_argument(
        "--port",
        type=int,
        help="gRPC port of the --spawn viewer or of the --serve-web stream (default 9876)",
    )
    rp.add_argument(
        "--web-port", type=int, help="HTTP port of the --serve-web viewer (default 9090)"
    )
    v = sub.add_parser("validate", help="check a config without running it")
    v.add_argument("config")
    v.add_argument(
        "--ignore-memory",
        "--force",  # its earlier name, still accepted: validate writes nothing
        dest="ignore_memory",
        action="store_true",
        help="accept a memory estimate above the machine's memory",
    )
    pl = sub.add_parser("plugins", help="list registered implementations by stage")
    pl.add_argument("config", nargs="?", help="also load the plugins a config names")
    for command_parser in (r, rp, v, pl):
        debug_flag(command_parser)
    _add_plugin_commands(sub)
    return p


def _add_plugin_commands(sub: argparse._SubParsersAction) -> None:
    """Call every ``register_commands`` implementation, each with its own :class:`Commands`.

    A plugin whose hook raises loses the commands it had not added yet (the problem is
    listed by ``fcgrasp plugins``); the other plugins' commands stay.
    """
    PLUGIN_COMMANDS.clear()
    pm = get_plugin_manager()

    def cli_for(plugin: str) -> dict[str, PluginCommands]:
        dist = _distribution_of(pm.get_plugin(plugin))
        return {"cli": PluginCommands(sub, PLUGIN_COMMANDS, plugin, dist)}

    for outcome in _call_contained("register_commands", cli_for, order="registration"):
        if outcome.error is not None:
            _report_problem(outcome.plugin, "register_commands", outcome.error)


def main(argv: Sequence[str] | None = None) -> int:
    restore_interrupt()  # from here on Ctrl-C is a KeyboardInterrupt that _main handles
    try:
        code = _main(argv)
    except KeyboardInterrupt:  # while plugins load, before a command runs
        print("fcgrasp: interrupted", file=sys.stderr)
        return 130
    _warn_problems()
    return code


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is Ctrl-C: a KeyboardInterrupt, or the SystemError a compiled (numba)
    function raises when the interrupt arrived while it ran ("returned a result with an
    exception set", the KeyboardInterrupt as its cause)."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


_SAID: list[str] = []  # the error lines printed by this command


def _error(line: str) -> None:
    """Print one ``fcgrasp: error:`` line (kept, so that no warning repeats it)."""
    _SAID.append(line)
    print(f"fcgrasp: error: {line}", file=sys.stderr)


def _warn_problems() -> None:
    """Every plugin problem met, one ``fcgrasp: warning:`` line each (``plugins`` lists them),
    except those an error line already gave."""
    if _LISTED:
        return
    for line in problems():
        if not any(line in said for said in _SAID):
            print(f"fcgrasp: warning: {line}", file=sys.stderr)


def _main(argv: Sequence[str] | None) -> int:
    _LISTED.clear()
    _SAID.clear()
    try:
        parser = build_parser()
    except FcgraspError as exc:  # the plugin manager itself could not be built
        if "--debug" in (sys.argv[1:] if argv is None else argv):
            raise
        _error(str(exc))
        return 2
    args = parser.parse_args(argv)
    handler = COMMANDS.get(args.command) or PLUGIN_COMMANDS[args.command].handler
    try:
        return handler(args)
    except RunFailed as exc:
        if _interrupted(exc.cause):  # Ctrl-C inside a compiled kernel: numba's SystemError
            note = _log_note(exc.log_path, "failed", exc.stage)
            print(f"fcgrasp: interrupted at stage {exc.stage} ({note})", file=sys.stderr)
            return 130
        if args.debug:
            raise
        note = _log_note(exc.log_path, "failed", exc.stage)
        for line in exc.failures[1:] if isinstance(exc.cause, PluginError) else exc.failures:
            _error(line)  # e.g. the logger's own
        if not isinstance(exc.cause, FcgraspError | OSError):  # a bug: its traceback
            _error(f"the run failed at stage {exc.stage} ({note})")
            raise exc.cause from None
        _error(f"{exc} ({note})")
        return 2
    except RunInterrupted as exc:
        note = _log_note(exc.log_path, exc.status, exc.stage)
        print(f"fcgrasp: interrupted at stage {exc.stage} ({note})", file=sys.stderr)
        return 130
    except (FcgraspError, OSError) as exc:  # user errors and I/O; anything else is a bug
        if args.debug:
            raise
        _error(str(exc).replace("\n", " ") or type(exc).__name__)
        return 2
    except (KeyboardInterrupt, SystemError) as exc:
        if not _interrupted(exc) or (args.debug and not isinstance(exc, KeyboardInterrupt)):
            raise
        print("fcgrasp: interrupted", file=sys.stderr)
        return 130


def _log_note(path: str | None, status: str, stage: str) -> str:
    if not path:
        return "no log file written"
    return f"log written to {path}: a valid MCAP of the run up to stage {stage}, status {status}"


if __name__ == "__main__":
    sys.exit(main())
