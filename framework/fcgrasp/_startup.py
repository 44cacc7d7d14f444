"""Ctrl-C in the ``fcgrasp`` command: one line, exit 130, at any moment.

While the command is still importing its modules (numpy, scipy, mcap and the plugins take
a noticeable time on a busy machine), an interrupt would otherwise print Python's
traceback of the import machinery: here it prints one line and exits, nothing has been
written yet. :func:`fcgrasp._cli.main` then installs :func:`_interrupt`: Ctrl-C is a
KeyboardInterrupt (the commands handle it: logs are completed), except where an exception
would land inside numba's machinery and leave it broken (a crash, or the interrupt
swallowed): while numba generates machine code or loads a kernel from its cache (the
signal is sent again every 50 ms until that is over), and in a callback from
compiled code into Python (the KeyboardInterrupt is raised in the kernel's caller as soon
as the kernel has returned). Only the command is affected (the console script, or
``python -m fcgrasp``): a program that imports fcgrasp keeps its own SIGINT handling.
"""

from __future__ import annotations

import _signal  # builtin (the ``signal`` module would import ``enum`` first: a longer window)
import os
import sys
from types import FrameType  # already imported by ``site``, as is ``os``

__all__ = ["quiet_interrupt_while_importing", "restore_interrupt"]


def _quiet_exit(signum: int, frame: object) -> None:
    sys.stderr.write("fcgrasp: interrupted\n")
    sys.stderr.flush()
    os._exit(130)


def _is_the_command() -> bool:
    """Whether this process is the ``fcgrasp`` command: the console script, or
    ``python -m fcgrasp`` (while the package imports, ``sys.argv[0]`` is then ``-m``; the
    interpreter's own arguments say which module runs)."""
    argv0 = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if argv0 in ("fcgrasp", "fcgrasp.exe"):
        return True
    orig = list(getattr(sys, "orig_argv", []))
    return "-mfcgrasp" in orig or any(
        a == "-m" and b == "fcgrasp" for a, b in zip(orig, orig[1:], strict=False)
    )


def quiet_interrupt_while_importing() -> None:
    """Exit quietly on SIGINT, if this process is the ``fcgrasp`` command still importing."""
    if _is_the_command() and _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _quiet_exit)


def _in_llvm(frame: FrameType | None) -> bool:
    """Whether numba is turning LLVM IR into machine code or loading a kernel from its cache
    (this thread holds numba's compiler lock, and llvmlite's bindings, LLVM's ctypes
    callbacks, numba's code generation or its cache are on the stack). Typing and lowering,
    the rest of a compilation, may be interrupted: the run then ends and the kernel is never
    called."""
    module = sys.modules.get("numba.core.compiler_lock")
    lock = getattr(module, "global_compiler_lock", None)
    if lock is None or not lock.is_locked():
        return False
    while frame is not None:
        if frame.f_code.co_filename.endswith(_LLVM) or _LLVMLITE in frame.f_code.co_filename:
            return True
        frame = frame.f_back
    return False


_LLVM = tuple(os.path.join("numba", "core", f) for f in ("codegen.py", "caching.py"))
_LLVMLITE = os.sep + "llvmlite" + os.sep
_CALLBACK = os.path.join("numba", "core", "serialize.py")


def _caller_of_compiled_code(frame: FrameType | None) -> FrameType | None:
    """The frame that called the compiled kernel, if ``frame`` is in a callback from one
    (compiled code calls ``numba.core.serialize`` to unpickle its Python constants)."""
    inside = False
    while frame is not None:
        if frame.f_code.co_filename.endswith(_CALLBACK):
            inside = True
        elif inside:
            return frame
        frame = frame.f_back
    return None


def _raise_in(frame: FrameType) -> None:
    """KeyboardInterrupt at ``frame``'s next line or return: right after the kernel."""

    def local(fr: FrameType, event: str, arg: object) -> object:
        sys.settrace(None)
        fr.f_trace = None
        raise KeyboardInterrupt

    frame.f_trace = local
    frame.f_trace_lines = True
    sys.settrace(lambda *args: None)  # tracing on; no other frame is traced


def _interrupt(signum: int, frame: FrameType | None) -> None:
    """SIGINT: KeyboardInterrupt where it is safe (see the module doc)."""
    if _in_llvm(frame):  # the same signal again in 50 ms
        import threading

        again = threading.Timer(0.05, os.kill, (os.getpid(), _signal.SIGINT))
        again.daemon = True
        again.start()
        return
    caller = _caller_of_compiled_code(frame)
    if caller is not None:
        _raise_in(caller)
        return
    raise KeyboardInterrupt


def restore_interrupt() -> None:
    """From here on Ctrl-C is a KeyboardInterrupt (outside the JIT, see the module doc)."""
    if _signal.getsignal(_signal.SIGINT) is _quiet_exit:
        _signal.signal(_signal.SIGINT, _interrupt)


quiet_interrupt_while_importing()
