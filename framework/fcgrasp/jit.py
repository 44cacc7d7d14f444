"""Compiled kernels, loaded on first use: fcgrasp's decorator in place of ``numba.njit``.

Why: importing numba takes about as long as importing numpy twice, and loading a kernel
from numba's on-disk cache initialises numba's compiler in each new process; a command
that prints a help text or checks a config needs neither, and a user should never wait
for a compile without being told. So a kernel module decorates its functions with
:func:`kernel`, and numba is imported, and the kernel loaded from numba's cache
(``cache=True``) or compiled, only when a kernel is first called. A compile first prints
one line on stderr (:data:`NOTICE`) and, on a terminal and without ``--quiet``, a count of
the kernels done; ``fcgrasp compile`` (the README's ``make run``) compiles them up front.

The kernel is the same Python function compiled by numba with the same options as with
``numba.njit`` directly (no ``fastmath``): the same floating-point operations, the same
results bit for bit. A kernel with explicit ``signatures`` is compiled for exactly those
when it is first needed (another argument type is a TypeError); one without is a helper
inlined or called by other kernels, or specialised by numba for the types it meets.
Compiled callers reach a kernel as its numba dispatcher (:meth:`Kernel.dispatcher`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
import threading
import types
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .progress import is_quiet

__all__ = [
    "Kernel",
    "kernel",
    "registered",
    "NOTICE",
    "compiles_seen",
    "AOT_MODULE",
    "aot_dir",
    "build_aot",
    "preload",
]

NOTICE = (
    "fcgrasp: compiling the exact kernels once (about 10 s, longer on a busy machine); "
    "later runs load them from numba's cache (`fcgrasp compile` does it up front)"
)

_REGISTRY: list[Kernel] = []
_LOCK = threading.RLock()


class Kernel:
    """A numba kernel that is compiled or loaded on its first call (module doc).

    Calls from Python go through this object; compiled callers reach it as a numba
    dispatcher (:meth:`dispatcher`). ``py_func`` is the plain Python function.
    """

    def __init__(self, fn: Callable[..., Any], signatures: Sequence[str], options: dict) -> None:
        functools.update_wrapper(self, fn)
        self.py_func = fn
        self.signatures = tuple(signatures)
        self.options = dict(options)
        self._jit: Any = None
        self._impl: Callable[..., Any] | None = None
        _REGISTRY.append(self)

    @property
    def name(self) -> str:
        """``module:qualname``: which kernel this is, in messages and listings."""
        return f"{self.py_func.__module__}:{self.py_func.__qualname__}"

    def __call__(self, *args: Any) -> Any:
        impl = self._impl
        if impl is None:
            try:
                return self._load()(*args)  # a compile, if any, happens here
            finally:
                _end_count()
        return impl(*args)

    def _load(self) -> Callable[..., Any]:
        with _LOCK:
            if self._impl is None:
                aot = _aot_entries(self)
                self._impl = self._call_aot(aot) if aot else self.dispatcher()
            return self._impl

    def _call_aot(self, entries: list[tuple[Callable[..., Any], list[Any]]]) -> Callable[..., Any]:
        """A caller of the ahead-of-time functions: the first whose argument types the
        arguments have exactly (an extension function does not check them itself), else
        numba's dispatcher (a type the build did not meet: loaded or compiled then)."""

        def call(*args: Any) -> Any:
            for fn, spec in entries:
                if _matches(args, spec):
                    return fn(*args)
            return self.dispatcher()(*args)

        return call

    def dispatcher(self) -> Any:
        """The numba dispatcher of this kernel (JIT, cached on disk), its callees first."""
        with _LOCK:
            if self._jit is None:
                _watch_compiles()
                import numba

                fn = _with_dispatchers(self.py_func)
                sigs = list(self.signatures) if self.signatures else []
                if sigs:
                    self._jit = numba.njit(sigs, **self.options)(fn)
                else:
                    self._jit = numba.njit(**self.options)(fn)
            return self._jit


def _names(code: types.CodeType) -> set[str]:
    """Every global name a function's code (and its nested code) may load."""
    found = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            found |= _names(const)
    return found


def _with_dispatchers(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` with the kernels among its globals replaced by their numba dispatchers (numba
    types a call to a dispatcher, not to a :class:`Kernel`); the module is left as it is."""
    glb = fn.__globals__  # type: ignore[attr-defined]
    used = {n: glb[n] for n in _names(fn.__code__) if isinstance(glb.get(n), Kernel)}
    if not used:
        return fn
    overlay = dict(glb)
    for n, k in used.items():
        overlay[n] = k.dispatcher()
    copy = types.FunctionType(
        fn.__code__,
        overlay,
        fn.__name__,
        fn.__defaults__,  # type: ignore[attr-defined]
        fn.__closure__,  # type: ignore[attr-defined]
    )
    copy.__qualname__ = fn.__qualname__
    copy.__module__ = fn.__module__
    copy.__doc__ = fn.__doc__
    copy.__kwdefaults__ = fn.__kwdefaults__  # type: ignore[attr-defined]
    return copy


def kernel(
    signatures: str | Sequence[str] = (), **options: Any
) -> Callable[[Callable[..., Any]], Kernel]:
    """Decorate a numba kernel (``numba.njit``'s options; ``cache=True`` is implied).

    signatures: numba signature strings; with them the kernel is compiled for exactly
    those types and ``fcgrasp compile`` builds it ahead of time (module doc).

    Nothing is compiled (nor numba imported) until the first call; a kernel defined where
    numba cannot cache it (here, a docstring) says ``cache=False``:

    >>> import numpy as np
    >>> @kernel(cache=False)
    ... def total(x):
    ...     s = 0.0
    ...     for v in x:
    ...         s += v
    ...     return s
    >>> total(np.arange(4.0))
    6.0
    """
    sigs = (signatures,) if isinstance(signatures, str) else tuple(signatures)
    options.setdefault("cache", True)

    def wrap(fn: Callable[..., Any]) -> Kernel:
        return Kernel(fn, sigs, options)

    return wrap


def registered() -> list[Kernel]:
    """Every kernel decorated so far (in the modules imported so far), in order.

    >>> import fcgrasp.triples
    >>> "fcgrasp.triples:_pair_ranks" in [k.name for k in registered()]
    True
    """
    return list(_REGISTRY)


# ---------------------------------------------------------------- ahead-of-time module
#
# ``fcgrasp compile`` builds one extension module (numba.pycc) holding every kernel that
# was called from Python during its runs, for each argument type it met, and writes next
# to it a manifest: the digest of every kernel module's source it was built from, and the
# argument types of each function. A process then loads the kernels from that module
# without importing numba, unless a source changed since (the manifest is then stale and
# numba's JIT is used, as without the module).

AOT_MODULE = "_fcgrasp_kernels"
_AOT_OPTIONS = {"cache", "inline", "nogil"}  # the numba options an AOT build may drop


def aot_dir() -> Path:
    """Where the ahead-of-time module and its manifest live: ``$FCGRASP_KERNEL_DIR``, else
    the ``__pycache__`` folder of the fcgrasp package.

    >>> import os
    >>> os.environ.get("FCGRASP_KERNEL_DIR") or aot_dir().name
    '__pycache__'
    """
    env = os.environ.get("FCGRASP_KERNEL_DIR")
    return Path(env) if env else Path(__file__).resolve().parent / "__pycache__"


def _platform_tag() -> str:
    import importlib.machinery

    return f"{sys.implementation.cache_tag}{importlib.machinery.EXTENSION_SUFFIXES[0]}"


def _digest(path: str | os.PathLike[str]) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


_aot_state: dict[str, Any] = {}


def _fresh_manifest(folder: Path) -> dict[str, Any] | None:
    """The manifest in ``folder`` if it was built on this platform from the current kernel
    sources (every digest equal), else None (none there, unreadable, or stale)."""
    try:
        manifest = json.loads((folder / f"{AOT_MODULE}.json").read_text())
        fresh = manifest["tag"] == _platform_tag() and all(
            _digest(p) == d for p, d in manifest["sources"].items()
        )
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return manifest if fresh else None


def _aot_module() -> tuple[Any, dict[str, Any]]:
    """The ahead-of-time module and its manifest, if they match the current sources."""
    if "module" not in _aot_state:
        module, manifest = None, {}
        if not os.environ.get("FCGRASP_NO_AOT"):
            folder = aot_dir()
            manifest = _fresh_manifest(folder) or {}
            try:
                if manifest:
                    import importlib.util

                    spec = importlib.util.spec_from_file_location(
                        AOT_MODULE, folder / manifest["file"]
                    )
                    if spec is not None and spec.loader is not None:
                        module = importlib.util.module_from_spec(spec)
                        spec.loader.exec_module(module)
            except (OSError, ValueError, KeyError, TypeError, ImportError):
                module = None
        _aot_state.update(module=module, manifest=manifest if module is not None else {})
    return _aot_state["module"], _aot_state["manifest"]


def _aot_entries(k: Kernel) -> list[tuple[Callable[..., Any], list[Any]]]:
    """``k``'s ahead-of-time functions and their argument types (empty: none built)."""
    module, manifest = _aot_module()
    if module is None:
        return []
    out = []
    for name, spec in manifest.get("kernels", {}).get(k.name, []):
        fn = getattr(module, name, None)
        if fn is None:
            return []
        out.append((fn, [_np_spec(s) for s in spec]))
    return out


def _np_spec(s: list[Any]) -> tuple[Any, ...]:
    """A manifest argument type with its numpy dtype resolved once."""
    if s[0] == "array":
        import numpy as np

        return ("array", np.dtype(s[1]), s[2], s[3], s[4])
    return tuple(s)


def _matches(args: tuple[Any, ...], spec: list[Any]) -> bool:
    """Whether ``args`` have exactly the argument types ``spec`` (numba's typeof of them)."""
    import numpy as np

    if len(args) != len(spec):
        return False
    for a, s in zip(args, spec, strict=True):
        kind = s[0]
        if kind == "array":
            if type(a) is not np.ndarray or a.dtype != s[1] or a.ndim != s[2]:
                return False
            flags = a.flags
            if not flags.aligned or (s[4] and not flags.writeable):
                return False
            if (s[3] == "C" and not flags.c_contiguous) or (s[3] == "F" and not flags.f_contiguous):
                return False
        elif kind == "int":
            if isinstance(a, (bool, np.bool_)) or not (
                (isinstance(a, int) and s[1] == "int64")
                or (isinstance(a, np.integer) and a.dtype.name == s[1])
            ):
                return False
        elif kind == "float":
            if not (
                (isinstance(a, float) and s[1] == "float64")
                or (isinstance(a, np.floating) and a.dtype.name == s[1])
            ):
                return False
        elif kind == "bool":
            if not isinstance(a, (bool, np.bool_)):
                return False
        else:
            return False
    return True


def _spec_of(t: Any) -> list[Any] | None:
    """The manifest form of a numba argument type (None: not one the guard can check)."""
    from numba.core import types as nt

    if isinstance(t, nt.Array) and t.aligned and t.layout in ("C", "F", "A"):
        return ["array", str(t.dtype), t.ndim, t.layout, bool(t.mutable)]
    if isinstance(t, nt.Boolean):
        return ["bool"]
    if isinstance(t, nt.Integer):
        return ["int", str(t)]
    if isinstance(t, nt.Float):
        return ["float", str(t)]
    return None


def _exportable(k: Kernel) -> list[list[list[Any]]]:
    """The argument specs of ``k``'s numba signatures an ahead-of-time build would export
    (none for a kernel whose options pycc would drop, or never compiled here)."""
    disp = k._jit
    if disp is None or set(k.options) - _AOT_OPTIONS:
        return []
    specs = [[_spec_of(t) for t in args] for args in disp.signatures]
    return [sp for sp in specs if all(x is not None for x in sp)]


def aot_is_current(kernels: Sequence[Kernel]) -> bool:
    """Whether the ahead-of-time module on disk matches the current sources and holds every
    signature :func:`build_aot` would export for ``kernels`` (then a build would change
    nothing: ``fcgrasp compile`` skips it)."""
    manifest = _fresh_manifest(aot_dir())
    try:
        if manifest is None or not (aot_dir() / manifest["file"]).is_file():
            return False
        built = manifest["kernels"]
    except (KeyError, TypeError):
        return False
    for k in kernels:
        want = _exportable(k)
        have = [spec for _, spec in built.get(k.name, [])]
        if want and sorted(map(repr, want)) != sorted(map(repr, have)):
            return False
    return True


def build_aot(kernels: Sequence[Kernel], folder: Path | None = None) -> tuple[Path, int]:
    """Build the ahead-of-time module of ``kernels`` (each for every argument type numba
    compiled or loaded it for in this process) into ``folder`` (:func:`aot_dir`), with its
    manifest; both written through temporary names. Returns (module path, functions)."""
    import shutil
    import tempfile
    import warnings

    folder = aot_dir() if folder is None else folder
    folder.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc is "pending deprecation" in numba
        from numba.pycc import CC

    _compiles["noticed"] = True  # the build is the announced step: no NOTICE for it
    cc = CC(AOT_MODULE)
    cc.verbose = False
    kernels_out: dict[str, list[Any]] = {}
    sources: dict[str, str] = {}
    count = 0
    for k in registered():  # every kernel module's source: a change makes the build stale
        src = k.py_func.__code__.co_filename
        sources.setdefault(src, _digest(src))
    for k in kernels:
        disp = k._jit
        # pycc compiles with its own flags: a kernel with options that change the compiled
        # arithmetic (error_model, fastmath, ...) would not be the same function; it stays
        # with numba's JIT. nogil only releases the GIL around the call (no fcgrasp caller
        # runs kernels in threads): the same operations, kept (the grasp-row check, which
        # otherwise imports numba, scipy and numba's registries in every process: issue 22)
        if disp is None or set(k.options) - _AOT_OPTIONS:
            continue
        entries = []
        for i, args in enumerate(disp.signatures):
            spec = [_spec_of(t) for t in args]
            if any(s is None for s in spec):
                continue
            full = disp.overloads[args].signature
            name = f"{k.name.replace('.', '_').replace(':', '__')}__{i}"
            cc.export(name, full)(_with_dispatchers(k.py_func))
            entries.append([name, spec])
            count += 1
        if entries:
            kernels_out[k.name] = entries
    with tempfile.TemporaryDirectory(prefix="fcgrasp-aot-") as tmp:
        cc.output_dir = tmp
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cc.compile()
        built = next(Path(tmp).glob(f"{AOT_MODULE}*"))
        digest = _digest(built)[:16]
        target = folder / f"{AOT_MODULE}-{digest}{built.suffix}"
        shutil.copyfile(built, folder / (target.name + ".tmp"))
        os.replace(folder / (target.name + ".tmp"), target)
    manifest = {
        "tag": _platform_tag(),
        "file": target.name,
        "sources": sources,
        "kernels": kernels_out,
    }
    man = folder / f"{AOT_MODULE}.json"
    tmp_man = folder / f"{AOT_MODULE}.json.tmp"
    try:
        tmp_man.write_text(json.dumps(manifest, indent=1))
        os.replace(tmp_man, man)
    finally:
        tmp_man.unlink(missing_ok=True)
    for old in folder.glob(f"{AOT_MODULE}-*"):  # earlier builds
        if old != target and not old.name.endswith(".tmp"):
            old.unlink(missing_ok=True)
    _aot_state.clear()
    return target, count


def preload() -> bool:
    """Pay the kernels' per-process start-up now, before a batch worker's first object (in
    the ``local`` executor's forkserver, whose forked workers inherit it, and in every
    worker's setup): load the ahead-of-time module if there is a current one, and import
    numba and initialise its compiler's registries (numba imports scipy for them) unless
    that module covers every kernel; the kernels it cannot hold (``error_model='numpy'``:
    the epsilon metrics, the friction candidates) always need numba. Returns whether the
    ahead-of-time module is used.

    >>> preload() in (True, False)  # True where `fcgrasp compile` built a current module
    True
    """
    module, _ = _aot_module()
    if module is not None and not any(set(k.options) - _AOT_OPTIONS for k in registered()):
        return True
    import numba  # noqa: F401
    from numba.core.registry import cpu_target

    cpu_target.typing_context.refresh()  # numba's registries, loaded by its first compile
    cpu_target.target_context.refresh()
    return module is not None


# ---------------------------------------------------------------- the compile notice

_compiles = {"count": 0, "depth": 0, "noticed": False}
_watching = False


def compiles_seen() -> int:
    """How many kernels numba compiled in this process (not counting cache loads).

    >>> before = compiles_seen()
    >>> import numpy as np
    >>> @kernel(cache=False)
    ... def double(x):
    ...     return 2 * x
    >>> int(double(np.int64(3))), compiles_seen() - before
    (6, 1)
    """
    return _compiles["count"]


def _watch_compiles() -> None:
    """Install (once) a numba listener that prints :data:`NOTICE` before the first compile
    of the process and counts the kernels compiled (a cache load is no compile)."""
    global _watching
    if _watching:
        return
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            if _compiles["depth"] == 0 and not _compiles["noticed"]:
                _compiles["noticed"] = True
                sys.stderr.write(NOTICE + "\n")
                sys.stderr.flush()
            _compiles["depth"] += 1

        def on_end(self, ev: Any) -> None:
            _compiles["depth"] -= 1
            if _compiles["depth"] == 0:
                _compiles["count"] += 1
                if not is_quiet() and sys.stderr.isatty():
                    sys.stderr.write(f"\r  kernels compiled: {_compiles['count']}")
                    sys.stderr.flush()
                    _compiles["counting"] = True

    event.register("numba:compile", _Listener())  # for the rest of the process
    _watching = True


def _end_count() -> None:
    """Clear the count line of :func:`_watch_compiles` once a kernel's first call is over."""
    if _compiles.pop("counting", False):
        sys.stderr.write("\r\x1b[K")
        sys.stderr.flush()
