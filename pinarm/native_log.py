"""urdfdom's messages, captured per thread without touching the process's standard error.

urdfdom (the URDF parser inside Pinocchio) reports problems through console_bridge, whose default
handler prints them on file descriptor 2. Redirecting descriptor 2 to silence them is global to
the process: two threads that do it at once restore each other's temporary file, and the
process's standard error is left pointing at a deleted file. Instead, :func:`capture` installs
(once) a console_bridge output handler that hands each message to the thread that is capturing
(console_bridge calls its handler in the thread that logs) and passes the messages of every other
thread on to the handler it replaced, so they still reach the terminal.

The handler is a C++ object built with ctypes: a pointer to a table of three functions (the two
destructors of the Itanium C++ ABI and ``log``). Where console_bridge cannot be found (another
platform or build), :func:`capture` yields an empty buffer and urdfdom prints as usual.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import io
import threading
from collections.abc import Iterator
from pathlib import Path

__all__ = ["capture"]

_local = threading.local()
_lock = threading.Lock()
_installed: list[object] = []  # keeps the handler's ctypes objects alive; [] until installed

_LOG = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_int
)
_DESTRUCTOR = ctypes.CFUNCTYPE(None, ctypes.c_void_p)


def _library() -> ctypes.CDLL | None:
    """The console_bridge already loaded with Pinocchio (found in /proc/self/maps), or None."""
    import pinocchio  # noqa: F401 - loads urdfdom and console_bridge

    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            paths = {line.split()[-1] for line in fh if "libconsole_bridge" in line}
    except OSError:
        return None
    for path in sorted(paths):
        if Path(path).is_file():
            try:
                return ctypes.CDLL(path)
            except OSError:
                continue
    return None


def _string(address: int) -> str:
    """The text of a ``std::string const&`` (libstdc++: data pointer, then length)."""
    data = ctypes.c_void_p.from_address(address).value
    size = ctypes.c_size_t.from_address(address + ctypes.sizeof(ctypes.c_void_p)).value
    if not data or size > 1 << 20:
        return ""
    return ctypes.string_at(data, size).decode("utf-8", errors="replace")


def _install() -> bool:
    with _lock:
        if _installed:
            return _installed[0] is not None
        library = _library()
        if library is None:
            _installed.append(None)
            return False
        try:
            use = library["_ZN14console_bridge16useOutputHandlerEPNS_13OutputHandlerE"]
            get = library["_ZN14console_bridge16getOutputHandlerEv"]
        except AttributeError:
            _installed.append(None)
            return False
        get.restype = ctypes.c_void_p
        use.argtypes = [ctypes.c_void_p]
        previous = get()
        forward = None
        if previous:
            slots = ctypes.c_void_p.from_address(previous).value or 0  # its table of virtuals
            log_slot = slots + 2 * ctypes.sizeof(ctypes.c_void_p)
            forward = _LOG(ctypes.c_void_p.from_address(log_slot).value or 0)

        def log(this: int, text: int, level: int, filename: bytes, line: int) -> None:
            buffer = getattr(_local, "buffer", None)
            if buffer is not None:
                buffer.write(_string(text) + "\n")
            elif forward is not None:
                forward(previous, text, level, filename, line)

        def destroy(this: int) -> None:
            pass

        callbacks = (_DESTRUCTOR(destroy), _DESTRUCTOR(destroy), _LOG(log))
        table = (ctypes.c_void_p * 3)(*(ctypes.cast(c, ctypes.c_void_p) for c in callbacks))
        handler = ctypes.c_void_p(ctypes.addressof(table))
        _installed.extend([callbacks, table, handler])
        use(ctypes.addressof(handler))
        # Hand console_bridge its own handler back before the interpreter (and the callbacks
        # above) goes away.
        atexit.register(use, previous)
        return True


@contextlib.contextmanager
def capture() -> Iterator[io.StringIO]:
    """Collect the urdfdom messages this thread causes; yields the buffer that holds them."""
    buffer = io.StringIO()
    _install()
    outer = getattr(_local, "buffer", None)
    _local.buffer = buffer
    try:
        yield buffer
    finally:
        _local.buffer = outer
        if outer is not None:
            outer.write(buffer.getvalue())
