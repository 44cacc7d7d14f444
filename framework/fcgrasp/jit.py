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
import sys
import threading
import types
from collections.abc import Callable, Sequence
from typing import Any

from .progress import is_quiet

__all__ = ["Kernel", "kernel", "registered", "NOTICE", "compiles_seen"]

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
                self._impl = self.dispatcher()
            return self._impl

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
