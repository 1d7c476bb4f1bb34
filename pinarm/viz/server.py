"""meshcat's server on loopback, ending with the process that started it.

meshcat's own launcher (``meshcat.servers.zmqserver``) binds its web and websocket server on
every interface (tornado's ``listen(port)``), starts it in a session of its own and stops it
only from ``atexit``, so a SIGTERM to its owner leaves it running, listening and orphaned.
:func:`start` runs the same server (meshcat's ``ZMQWebSocketBridge``: the viewer's files,
the websocket and the scene tree) with these changes:

* the web and websocket server listens on ``host`` only (``127.0.0.1`` by default; pass
  another address to reach the viewer from other machines); the ZMQ command socket that the
  owning process drives always listens on ``127.0.0.1``;
* the server stays in its owner's process group (a ``killpg`` reaches both) but ignores SIGINT
  (the owner's Ctrl-C in an interactive session does not kill the viewer);
* the server ends with its owner whatever way the owner ends: it watches a pipe from the
  owner (end of file when the owner exits, even by SIGKILL) and its parent process id;
* the owner stops its servers at exit (``atexit``) and on SIGTERM and SIGHUP (handlers
  installed when those signals have their default action, which they then get back and
  are re-raised with).

The server process runs :func:`main` (``--host HOST --owner PID``), started by :func:`command`
in Python's isolated mode so that nothing is imported from the folder it is started in; it
prints ``zmq_url=...`` and ``web_url=...`` and then nothing else.
"""

from __future__ import annotations

import argparse
import atexit
import functools
import json
import os
import selectors
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinarm.errors import InputError, PinarmError
from pinarm.validation import describe

__all__ = ["LOOPBACK", "ViewerServer", "start", "stop", "stop_all"]

LOOPBACK = "127.0.0.1"
START_TIMEOUT = 60.0
"""Seconds to wait for a server to report its addresses [s]."""


@dataclass(frozen=True)
class ViewerServer:
    """A running server: its process, ZMQ command address and the viewer's web address."""

    process: subprocess.Popen
    zmq_url: str
    web_url: str


_running: list[subprocess.Popen] = []
_hooked = False


def stop(process: subprocess.Popen, timeout: float = 5.0) -> None:
    """Stop a server process (SIGTERM, then SIGKILL after ``timeout`` seconds) and reap it."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    if process.stdin is not None:
        process.stdin.close()
    if process in _running:
        _running.remove(process)


def stop_all() -> None:
    """Stop every server this process started."""
    for process in list(_running):
        stop(process)


def _on_signal(signum: int, frame: Any) -> None:
    stop_all()
    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)  # end as the signal's default action would have


def _hook() -> None:
    """Stop the servers at exit and on SIGTERM/SIGHUP (where those have their default action)."""
    global _hooked
    if _hooked:
        return
    _hooked = True
    atexit.register(stop_all)
    if threading.current_thread() is not threading.main_thread():
        return
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is not None and signal.getsignal(signum) == signal.SIG_DFL:
            signal.signal(signum, _on_signal)


def start(host: str = LOOPBACK, timeout: float = START_TIMEOUT) -> ViewerServer:
    """Start a meshcat server whose web and websocket server listens on ``host``.

    Args:
        host: the address the viewer's web server binds (``"127.0.0.1"``: this machine only;
            ``"0.0.0.0"``: every IPv4 interface).
        timeout: seconds to wait for the server to report its addresses [s].

    Raises:
        InputError: ``host`` is not a non-empty string.
        PinarmError: the server did not start (its reason in the message).
    """
    if not isinstance(host, str) or not host.strip() or any(c.isspace() for c in host):
        raise InputError("host", "an address such as '127.0.0.1' or '0.0.0.0'", describe(host))
    _hook()
    process = subprocess.Popen(
        [*command(), "--host", host, "--owner", str(os.getpid())],
        stdin=subprocess.PIPE,  # its end of file tells the server that this process ended
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        bufsize=0,
    )
    _running.append(process)
    try:
        found = _addresses(process, timeout)
    except BaseException:
        stop(process)
        raise
    return ViewerServer(process, found["zmq_url"], found["web_url"])


_BOOT = (
    "import json, sys; sys.path[:0] = json.loads(sys.argv.pop(1)); "
    "from pinarm.viz.server import main; sys.exit(main())"
)


def command() -> list[str]:
    """The server's command line (without ``--host`` and ``--owner``): this Python in isolated
    mode (``-I``: neither the current folder nor ``PYTHON*`` variables reach ``sys.path``, so a
    module planted in the folder the user runs from is never imported), with the pinarm this
    process runs first on the path and then the absolute folders of ``PYTHONPATH`` (relative
    ones would name the current folder)."""
    root = str(Path(__file__).resolve().parents[2])
    extra = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if os.path.isabs(p)]
    paths = json.dumps(list(dict.fromkeys([root, *extra])))
    return [sys.executable, "-I", "-u", "-c", _BOOT, paths]


def _addresses(process: subprocess.Popen, timeout: float) -> dict[str, str]:
    found: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    stdout = process.stdout
    assert stdout is not None, "the server is started with stdout=PIPE"
    with selectors.DefaultSelector() as selector:
        selector.register(stdout, selectors.EVENT_READ)
        while "web_url" not in found:
            if not selector.select(max(0.0, deadline - time.monotonic())):
                raise PinarmError(f"the meshcat server did not start within {timeout:g} s")
            line = stdout.readline().decode("utf-8", "replace").strip()
            if not line:
                status = process.wait()
                raise PinarmError(f"the meshcat server exited at start (status {status})")
            name, _, value = line.partition("=")
            if name == "error":
                raise PinarmError(f"cannot start the meshcat server: {value}")
            found[name] = value
    stdout.close()
    return found


# ------------------------------------------------------------------------------ the server
def _watch_owner(owner: int) -> None:
    """End this process when the owner ends: end of file on stdin, or a new parent."""

    def pipe() -> None:
        while sys.stdin.buffer.read(4096):
            pass
        os._exit(0)

    def parent() -> None:
        while os.getppid() == owner:
            time.sleep(0.5)
        os._exit(0)

    for target in (pipe, parent):
        threading.Thread(target=target, daemon=True).start()


def _netloc(host: str) -> str:
    return f"[{host}]" if ":" in host else host


def _bridge(host: str) -> Any:
    """meshcat's ZMQWebSocketBridge with its ZMQ socket on loopback and its web server on
    ``host`` (meshcat binds the latter on every interface)."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class Bridge(ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            app.listen = functools.partial(app.listen, address=host)
            return app

    bridge = Bridge(host=LOOPBACK)
    bridge.web_url = f"http://{_netloc(host)}:{bridge.fileserver_port}/static/"
    return bridge


def main(argv: list[str] | None = None) -> int:
    """The server process (``--owner PID [--host HOST]``): prints its URLs, runs until its owner
    goes away; 0 when it stopped, 1 when it could not start."""
    parser = argparse.ArgumentParser(description="meshcat's server, ending with its owner")
    parser.add_argument("--host", default=LOOPBACK, help="address of the web server")
    parser.add_argument("--owner", type=int, required=True, help="process id of the owner")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _watch_owner(args.owner)
    try:
        bridge = _bridge(args.host)
    except Exception as exc:
        print(f"error={type(exc).__name__}: {exc}", flush=True)
        return 1
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}", flush=True)
    quiet = os.open(os.devnull, os.O_WRONLY)
    for fd in (1, 2):  # nobody reads the pipe any more: a full pipe would block the server
        os.dup2(quiet, fd)
    bridge.run()
    return 0


if __name__ == "__main__":  # pragma: no cover - the server process
    sys.exit(main())
