"""Hook specifications: the plugin author's reference.

Everything a plugin provides or receives is specified here: the hooks below, the
:class:`Register` callback of the ``register_*`` hooks, the :class:`Commands` of
``register_commands``, and a Protocol for every kind of object a plugin registers
(:class:`ShapeSource`, :class:`FileSource`, :class:`Sampler`, :class:`FanBuilder`,
:class:`Enumerator` with its optional :class:`ChunkedEnumerator` and
:class:`EstimatesMemory` parts, :class:`Tester`, :class:`Metric` with its optional
:class:`BoundedMetric` part, :class:`Executor`). The host reads an optional part only
through its Protocol (``isinstance(impl, ChunkedEnumerator)``).

A plugin is a module (or object) with functions marked ``@fcgrasp.hookimpl`` whose names
are the hooks below. It is found through the ``fcgrasp`` entry-point group of an installed
distribution, or named under ``plugins:`` in a pipeline YAML file. A hook implementation
may take any subset of its hook's arguments, by name; an argument the hook does not have,
or a name that is not a hook here, is reported as a problem of that plugin.

Stage implementations are *registered by name*: each ``register_*`` hook receives a
:class:`Register` callback, and a pipeline YAML chooses an implementation by that name. Two
plugins registering the same name in one registry make that name an error naming both. All
``register_*`` hooks are called once per registry build; return values are ignored.

Run-event hooks are called by :func:`fcgrasp.run_pipeline` for every run; every plugin
implementing them is called, one at a time (none is ``firstresult``; wrappers are not
supported), and each returns the files it wrote (see ``fcgrasp_run_started``).
Run loggers subscribe to them (the built-in MCAP logger, ``fcgrasp_builtin.mcap_log``).
Progress bars are not run events: long kernels call :func:`fcgrasp.progress.progress`,
a tqdm bar on stderr shown only when stderr is a terminal and not ``--quiet``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import pluggy

if TYPE_CHECKING:
    import numpy as np

    from .events import Run
    from .shape import Shape
    from .types import Contacts, Fans, Friction, Grasps, RunResult

__all__ = [
    "BoundedMetric",
    "ChunkedEnumerator",
    "Commands",
    "Enumerator",
    "EstimatesMemory",
    "Executor",
    "FanBuilder",
    "FileSource",
    "Metric",
    "Register",
    "Sampler",
    "ShapeSource",
    "Tester",
    "hookimpl",
    "hookspec",
]

hookspec = pluggy.HookspecMarker("fcgrasp")
hookimpl = pluggy.HookimplMarker("fcgrasp")


class Register(Protocol):
    """The callback every ``register_*`` hook receives.

    ``register(name, impl, description="")`` adds ``impl`` to the hook's registry under
    ``name`` (a non-empty string, once per plugin). ``description`` is the one line
    ``fcgrasp plugins`` shows; by default the first paragraph of ``impl``'s docstring.
    A bad name or a non-callable ``impl`` raises :class:`fcgrasp.PluginError`.
    """

    def __call__(self, name: str, impl: Callable[..., Any], description: str = "") -> None: ...


# ------------------------------------------------------- what the register_* hooks register
class ShapeSource(Protocol):
    """``register_shapes``: ``factory(**params) -> Shape`` builds the object from the
    ``object:`` mapping of a config (every key but ``type``); on bad input it raises
    :class:`fcgrasp.InputError` naming the parameter or file."""

    def __call__(self, **params: Any) -> Shape: ...


@runtime_checkable
class FileSource(Protocol):
    """A :class:`ShapeSource` that reads files: it takes a ``file`` parameter and declares
    the extensions it reads as attributes of the registered function, e.g.
    ``mesh_section.extensions = (".stl", ".obj")``. ``fcgrasp batch`` asks the sources:
    a folder pattern matches the files some source reads, and a file whose extension the
    template's source does not read goes to the first source (in registration order)
    whose ``batch_default`` is true for it.

    extensions:    lower-case suffixes with their dot, the files this source reads
    batch_default: whether a batch gives this source such files when the template's own
                   source cannot read them (a second reader of the same files, such as
                   ``mesh-silhouette`` beside ``mesh-section``, says False)
    """

    extensions: tuple[str, ...]
    batch_default: bool

    def __call__(self, *, file: str, **params: Any) -> Shape: ...


class Sampler(Protocol):
    """``register_samplers``: ``sampler(shape, count, seed, **options) -> Contacts``."""

    def __call__(self, shape: Shape, count: int, seed: int | None, **options: Any) -> Contacts: ...


class FanBuilder(Protocol):
    """``register_fan_builders``: ``builder(contacts, friction, **options) -> Fans``."""

    def __call__(self, contacts: Contacts, friction: Friction, **options: Any) -> Fans: ...


class Enumerator(Protocol):
    """``register_enumerators``: ``enumerator(fans, **options) -> Grasps``."""

    def __call__(self, fans: Fans, **options: Any) -> Grasps: ...


@runtime_checkable
class ChunkedEnumerator(Protocol):
    """An :class:`Enumerator` that can stream: its registered function has a ``chunks``
    attribute, ``chunks(fans, chunk=..., **options) -> Iterator[Grasps]``, taking the
    enumerator's options. Chained, the chunks are the whole result in lexicographic order,
    each at most ``chunk`` rows (about: a chunk may end early), and every chunk carries the
    whole run's ``stats`` (``stats["unique"]`` is the total count K). ``keep: top`` and
    :func:`fcgrasp.iter_grasps` use it; an enumerator without it is run whole, then sliced.
    """

    def __call__(self, fans: Fans, **options: Any) -> Grasps: ...

    chunks: Callable[..., Iterator[Grasps]]


@runtime_checkable
class EstimatesMemory(Protocol):
    """An :class:`Enumerator` whose needs are known before it runs: its registered function
    has a ``memory_estimate`` attribute, ``memory_estimate(n, **options) -> int``, the
    bytes it needs for ``n`` contacts whatever it finds (the options are the enumerator's
    own). A run refuses to start when the estimate exceeds the machine's memory (unless
    forced); ``fcgrasp validate`` prints it."""

    def __call__(self, fans: Fans, **options: Any) -> Grasps: ...

    memory_estimate: Callable[..., int]


class Tester(Protocol):
    """``register_testers``: ``tester(fans, triples) -> np.ndarray`` of (K,) bool."""

    def __call__(self, fans: Fans, triples: np.ndarray) -> np.ndarray: ...


class Metric(Protocol):
    """``register_metrics``: ``metric(fans, triples, **options) -> np.ndarray`` of (K,)
    float64 scores, higher is better. Keyword parameters the ranking fills in, never config
    options: ``proven`` (True when every triple is exactly known force closure, so an
    oracle-gated metric need not decide closure again), ``grasps`` and ``contacts`` (see
    ``register_metrics``)."""

    def __call__(self, fans: Fans, triples: np.ndarray, **options: Any) -> np.ndarray: ...


@runtime_checkable
class BoundedMetric(Protocol):
    """A :class:`Metric` with a proven bound: its registered function has an
    ``upper_bound`` attribute, ``upper_bound(fans, triples, *, hint, proven, **options)
    -> np.ndarray``, (K,) values never below the metric's scores with the same options
    (``hint``: triples already kept, whose scores the bound may use; ``proven``: as for
    the metric). ``keep: top`` with that single metric scores exactly only the triples
    whose bound exceeds the lowest kept score."""

    def __call__(self, fans: Fans, triples: np.ndarray, **options: Any) -> np.ndarray: ...

    upper_bound: Callable[..., np.ndarray]


class Executor(Protocol):
    """``register_executors``: ``executor(job, tasks, *, workers, timeout, **options)``
    yields ``(task, outcome)`` as the jobs complete (see ``register_executors``)."""

    def __call__(
        self,
        job: Callable[[Mapping[str, Any]], Any],
        tasks: Iterable[Mapping[str, Any]],
        *,
        workers: int | None,
        timeout: float | None,
        **options: Any,
    ) -> Iterator[tuple[Mapping[str, Any], Any]]: ...


@runtime_checkable
class Commands(Protocol):
    """What the ``register_commands`` hook receives as ``cli``: one plugin's view of the CLI.

    ``cli.add_command(name, handler, help="")`` adds ``fcgrasp NAME`` and returns its
    :class:`argparse.ArgumentParser`, to which the plugin adds its own arguments (and
    subparsers, if it has suites). ``handler(args) -> int`` runs the command on the parsed
    :class:`argparse.Namespace` and returns the exit code; an
    :class:`fcgrasp.FcgraspError` it raises becomes one ``fcgrasp: error:`` line, exit 2.
    A name already taken (a built-in command or another plugin's) is a
    :class:`fcgrasp.PluginError` naming both owners.
    """

    def add_command(
        self,
        name: str,
        handler: Callable[[argparse.Namespace], int],
        help: str = "",
        description: str | None = None,
    ) -> argparse.ArgumentParser: ...


@hookspec
def register_shapes(register: Register) -> None:
    """Register object sources.

    :param register: call ``register(name, factory)``. ``factory(**params) -> Shape``
        (:class:`fcgrasp.Shape`, :class:`ShapeSource`) builds the object from the
        ``object:`` mapping of a config: every key but ``type``, which is the name. On bad
        input it raises :class:`fcgrasp.InputError` naming the parameter or file. A source
        that reads files declares their extensions (:class:`FileSource`), which is how
        ``fcgrasp batch`` finds and routes a data set's files.
    """


@hookspec
def register_samplers(register: Register) -> None:
    """Register contact samplers.

    :param register: call ``register(name, sampler)``.
        ``sampler(shape, count, seed, **options) -> Contacts`` places ``count`` contacts on
        the boundary of ``shape`` (a :class:`fcgrasp.Shape`) with inward unit normals.
        ``seed`` is an int or None; the result is a deterministic function of the arguments.
        Options are the ``contacts:`` keys other than ``sampler``, ``count`` and ``seed``.
    """


@hookspec
def register_fan_builders(register: Register) -> None:
    """Register fan builders.

    :param register: call ``register(name, builder)``.
        ``builder(contacts, friction, **options) -> Fans``: ``contacts`` is a
        :class:`fcgrasp.Contacts`, ``friction`` a parsed :class:`fcgrasp.Friction`. The
        result's ``wrenches`` is (n, 2, 3) float64: index 0 the left cone edge, 1 the
        right, torque about the frame origin (docs/algorithm.md, "Conventions").
    """


@hookspec
def register_enumerators(register: Register) -> None:
    """Register closure enumerators.

    :param register: call ``register(name, enumerator)``.
        ``enumerator(fans, **options) -> Grasps`` returns every force-closure triple of
        ``fans`` (a :class:`fcgrasp.Fans`) as (K, 3) int64 rows i < j < k, unique and
        sorted, with per-run ``stats`` and, if the method finds them, the two-finger
        ``pairs``. Options are the ``closure:`` keys other than ``enumerator``. Optional
        parts: :class:`ChunkedEnumerator` (streaming), :class:`EstimatesMemory` (its
        memory needs, known before it runs).
    """


@hookspec
def register_testers(register: Register) -> None:
    """Register single-query force-closure testers.

    :param register: call ``register(name, tester)``.
        ``tester(fans, triples) -> np.ndarray``: ``triples`` is (K, 3) int64 of distinct
        contact indices; the result is (K,) bool, True where the triple is in force
        closure. A tester is vectorised over the batch where its method allows. Used by
        :func:`fcgrasp.test_grasps` and the ``bruteforce`` enumerator.
    """


@hookspec
def register_metrics(register: Register) -> None:
    """Register grasp quality metrics.

    :param register: call ``register(name, metric)``.
        ``metric(fans, triples, **options) -> np.ndarray``: (K,) float64 scores, higher is
        better, for the (K, 3) int64 ``triples``. Options come from
        ``rank.options.NAME``. Used by :func:`fcgrasp.rank_grasps`.

        A metric that needs more than the triples it scores declares it with keyword
        parameters of these names (``fcgrasp.api.METRIC_CONTEXT``), which the ranking
        fills in and which are never config options:

        * ``grasps``: the :class:`fcgrasp.Grasps` being ranked, i.e. the complete
          enumerated force-closure set (its ``triples`` are the ``triples`` argument);
          e.g. ``icr``. With a ranked set that holds only part of the grasps (its
          ``stats["unique"]`` above its size), a metric that needs them all raises.
        * ``contacts``: ``fans.contacts`` (None for fans built from raw wrenches).

        Metrics without these parameters get only ``fans`` and ``triples``. A metric called
        directly (not through the ranking) gets its defaults, so give them a fallback
        (``icr`` enumerates the set itself when ``grasps`` is None). Optional part:
        :class:`BoundedMetric` (a proven upper bound, for ``keep: top``).
    """


@hookspec
def register_executors(register: Register) -> None:
    """Register batch executors: ``register(name, executor)``; ``fcgrasp batch --executor``
    and ``batch.executor`` choose one by name.

    ``executor(job, tasks, *, workers, timeout, **options)`` runs ``job(task)`` for every
    task of the iterable ``tasks`` (picklable dicts; consume it lazily, it may be long) and
    yields ``(task, outcome)`` pairs as the jobs complete, in any order. ``outcome`` is what
    ``job`` returned, or an exception instance when the job did not return (its worker died,
    it was killed after ``timeout`` seconds, the executor lost it): one object's failure must
    never stop the others. ``workers`` (int or None: the executor's default) bounds the jobs
    run at once. If ``job`` has a ``setup`` attribute, call ``job.setup()`` once in each
    worker process before its first job, outside the time limit. When the consumer closes
    the generator (an interrupt), stop every job still running and release what was
    started. ``options`` come from ``batch.options`` and
    ``--address``; raise :class:`fcgrasp.errors.PluginError` with one line saying what to
    install or set when the executor cannot run.
    """


@hookspec
def register_commands(cli: Commands) -> None:
    """Add subcommands to the ``fcgrasp`` command line (``fcgrasp bench`` is added so).

    :param cli: a :class:`fcgrasp.Commands`; ``cli.add_command(name, handler, help="")``
        adds ``fcgrasp NAME`` and returns its :class:`argparse.ArgumentParser`, to which the
        plugin adds its own arguments. ``handler(args: argparse.Namespace) -> int`` runs the
        command and returns its exit code; an :class:`fcgrasp.FcgraspError` it raises is
        printed as one ``fcgrasp: error:`` line with exit 2. A name already taken (a
        built-in command or another plugin's) is an error naming both.
    """


@hookspec
def fcgrasp_run_started(run: Run) -> str | Sequence[str] | None:
    """A pipeline run starts. Like every run-event hook, an implementation returns the
    files it wrote (a path, a list of them, or None), which the pipeline collects into
    ``RunResult.files`` (or ``RunFailed.files``); one that raises fails the run (a
    ``fcgrasp_run_finished`` one is recorded instead), and the others are still called.

    :param run: the :class:`fcgrasp.Run` context: ``config`` (the resolved mapping),
        ``name``, ``out`` (the log path or None), ``force`` and a ``state`` dict in which
        plugins keep their per-run data.
    """


@hookspec
def fcgrasp_stage_finished(
    run: Run,
    stage: str,
    result: Shape | Contacts | Fans | Grasps | np.ndarray,
    seconds: float,
) -> str | Sequence[str] | None:
    """A stage finished.

    :param run: the run's :class:`fcgrasp.Run`.
    :param stage: one of ``"object"``, ``"contacts"``, ``"fans"``, ``"closure"``, ``"rank"``.
    :param result: the stage's output: a :class:`fcgrasp.Shape`, :class:`fcgrasp.Contacts`,
        :class:`fcgrasp.Fans`, :class:`fcgrasp.Grasps`; for ``"rank"`` the scores, a (K,)
        float64 array over the closure stage's grasps.
    :param seconds: the stage's wall time.
    """


@hookspec
def fcgrasp_run_finished(run: Run, result: RunResult) -> str | Sequence[str] | None:
    """The run completed. ``run.failures`` lists the implementations of this hook that
    raised before this one was called (a logger marked ``trylast`` records them).

    :param run: the run's :class:`fcgrasp.Run`.
    :param result: the :class:`fcgrasp.RunResult` the pipeline returns.
    """


@hookspec
def fcgrasp_run_failed(run: Run, error: BaseException, stage: str) -> str | Sequence[str] | None:
    """The run failed; :class:`fcgrasp.RunFailed` is raised after every plugin has been told.

    :param run: the run's :class:`fcgrasp.Run` (``run.failures``: plugin hooks that raised).
    :param error: what the failing stage raised (KeyboardInterrupt included).
    :param stage: where: ``"start"``, a stage name, or ``"finish"``.
    """


@hookspec
def fcgrasp_log(run: Run, level: str, message: str) -> None:
    """A message of the run, sent by :func:`fcgrasp.events.log` while the run is going on.

    The pipeline sends every plugin problem known at the start of a run as a warning, so a
    run's log says which plugins were broken; implementations may send their own. An
    implementation that raises does not fail the stage that logged: it is recorded in
    ``run.failures`` and not called again in this run.

    :param run: the run's :class:`fcgrasp.Run`.
    :param level: ``"info"``, ``"warning"`` or ``"error"``.
    :param message: one line of text.
    """
