"""Compiled kernels, loaded on first use: fcgrasp's decorator in place of ``numba.njit``.

Why: importing numba takes about as long as importing numpy twice, and loading a kernel
from numba's on-disk cache initialises numba's whole compiler in each new process (about
0.2 s); a command that prints a help text or checks a config needs neither, and a user
should never wait for a compile without being told. So a kernel module decorates its
functions with :func:`kernel` and nothing is imported, loaded or compiled until a kernel
is first called. Then the kernel comes

1. from the ahead-of-time compiled extension module that ``fcgrasp compile`` builds (the
   README's ``make run`` does it): a plain extension module, loaded without importing
   numba, when it holds this kernel with the call's argument types and was built from the
   current source of every kernel module; or else
2. from numba's JIT with ``cache=True`` (the same function, the same floating-point
   operations): a cache hit loads it quietly; a compile first prints one line on stderr
   (:data:`NOTICE`) and, on a terminal and without ``--quiet``, a count of the kernels done.

Both compile the same Python function with the same numba options (no ``fastmath``), so
their results are identical bit for bit (tests/test_jit.py compares them).

A kernel with explicit ``signatures`` is compiled for exactly those (numba compiles them
when the kernel is first needed; another argument type is a TypeError); one without is a
helper inlined or called by other kernels, or specialised lazily by numba for the types it
meets. Kernels are registered on decoration (:func:`registered`): ``fcgrasp compile``
exports every kernel that has signatures.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import sys
import threading
import types
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "Kernel",
    "kernel",
    "registered",
    "aot_dir",
    "AOT_MODULE",
    "NOTICE",
    "set_quiet",
    "compiles_seen",
]

AOT_MODULE = "_fcgrasp_kernels"
NOTICE = (
    "fcgrasp: compiling the exact kernels once (about 10-60 s); later runs load them from "
    "numba's cache (`fcgrasp compile` builds them ahead of time)"
)

_REGISTRY: list[Kernel] = []
_LOCK = threading.RLock()
_quiet = False


def set_quiet(quiet: bool) -> None:
    """With ``quiet`` a compile prints only :data:`NOTICE`, no progress count."""
    global _quiet
    _quiet = bool(quiet)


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
        self._aot: tuple[Callable[..., Any], ...] = ()
        _REGISTRY.append(self)

    @property
    def name(self) -> str:
        """``module:qualname``, the key of the kernel in the ahead-of-time module."""
        return f"{self.py_func.__module__}:{self.py_func.__qualname__}"

    def export_names(self) -> list[str]:
        """The ahead-of-time module's names of this kernel's signatures, in order."""
        base = self.name.replace(".", "_").replace(":", "__")
        return [f"{base}__{i}" for i in range(len(self.signatures))]

    def __call__(self, *args: Any) -> Any:
        impl = self._impl
        if impl is None:
            impl = self._load()
        return impl(*args)

    def _load(self) -> Callable[..., Any]:
        with _LOCK:
            if self._impl is None:
                aot = _aot_functions(self)
                if aot and len(aot) == 1:
                    self._aot = aot
                    self._impl = aot[0]  # the one signature: no Python in between
                elif aot:
                    self._aot = aot
                    self._impl = self._call_aot
                else:
                    self._impl = self.dispatcher()
            return self._impl

    def _call_aot(self, *args: Any) -> Any:
        """Several signatures: the first ahead-of-time function that takes the arguments
        (one with other types refuses them with a TypeError before it runs)."""
        for fn in self._aot:
            try:
                return fn(*args)
            except TypeError:
                continue
        return self.dispatcher()(*args)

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
    """
    sigs = (signatures,) if isinstance(signatures, str) else tuple(signatures)
    options.setdefault("cache", True)

    def wrap(fn: Callable[..., Any]) -> Kernel:
        return Kernel(fn, sigs, options)

    return wrap


def registered() -> list[Kernel]:
    """Every kernel decorated so far (in the modules imported so far), in order."""
    return list(_REGISTRY)


# ---------------------------------------------------------------- ahead-of-time module


def aot_dir() -> Path:
    """Where ``fcgrasp compile`` writes the ahead-of-time module and its manifest:
    ``$FCGRASP_KERNEL_DIR``, else the ``__pycache__`` folder of the fcgrasp package."""
    env = os.environ.get("FCGRASP_KERNEL_DIR")
    return Path(env) if env else Path(__file__).resolve().parent / "__pycache__"


def _tag() -> str:
    """The interpreter, platform and numpy ABI the module is built for."""
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    return f"{sys.implementation.cache_tag}{suffix}"


def file_digest(path: str | os.PathLike[str]) -> str:
    """sha256 of a file's bytes (the manifest's record of each kernel module's source)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


_aot_state: dict[str, Any] = {}


def _aot_module() -> tuple[types.ModuleType | None, dict[str, Any]]:
    """The ahead-of-time module and its manifest, if built from the current sources."""
    if "module" in _aot_state:
        return _aot_state["module"], _aot_state["manifest"]
    module, manifest = None, {}
    folder = aot_dir()
    man_path = folder / f"{AOT_MODULE}.json"
    try:
        manifest = json.loads(man_path.read_text())
        fresh = manifest.get("tag") == _tag() and all(
            file_digest(p) == d for p, d in manifest.get("sources", {}).items()
        )
        so = folder / manifest["file"]
        if fresh and so.is_file():
            spec = importlib.util.spec_from_file_location(AOT_MODULE, so)
            if spec is not None and spec.loader is not None:
                module = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(module)
    except (OSError, ValueError, KeyError, ImportError):
        module, manifest = None, {}
    if module is None:
        manifest = {}
    _aot_state.update(module=module, manifest=manifest)
    return module, manifest


def _aot_functions(k: Kernel) -> tuple[Callable[..., Any], ...]:
    """The ahead-of-time functions of ``k``'s signatures, or () if any is missing."""
    if not k.signatures or os.environ.get("FCGRASP_NO_AOT"):
        return ()
    module, manifest = _aot_module()
    if module is None or manifest.get("kernels", {}).get(k.name) != list(k.signatures):
        return ()
    fns = tuple(getattr(module, n, None) for n in k.export_names())
    return fns if all(f is not None for f in fns) else ()


def reset_aot() -> None:
    """Forget the ahead-of-time module (after ``fcgrasp compile`` rebuilt it); kernels
    already loaded keep what they have."""
    _aot_state.clear()


# ---------------------------------------------------------------- the compile notice

_compiles = {"count": 0, "depth": 0, "noticed": False}
_watching = False


def compiles_seen() -> int:
    """How many kernels numba compiled in this process (not counting cache loads)."""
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
                if not _quiet and sys.stderr.isatty():
                    sys.stderr.write(f"\r  kernels compiled: {_compiles['count']}")
                    sys.stderr.flush()

    event.install_listener("numba:compile", _Listener())
    _watching = True
