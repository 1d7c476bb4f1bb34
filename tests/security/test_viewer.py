"""The live viewer listens on 127.0.0.1 only and ends with its owner (issue 11, item 2).

`pinarm play` runs in a subprocess; while it serves, every listening socket of its meshcat
server (web, websocket and ZMQ) is on loopback; after SIGTERM or SIGINT to `pinarm play` alone
(not to its process group) no server process remains. A Python process that starts a viewer and
is killed with SIGKILL (no handler, no atexit) takes its server with it too.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
import urllib.request

import psutil
import pytest
from helpers import pinarm_process, read_until

LOOPBACK = {"127.0.0.1", "::1"}


def _listening(process: psutil.Process) -> list[tuple[str, int]]:
    return [
        (c.laddr.ip, c.laddr.port)
        for c in process.net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN
    ]


def _servers(owner: psutil.Process) -> list[psutil.Process]:
    return [p for p in owner.children(recursive=True) if "server" in " ".join(p.cmdline())]


def _gone(processes: list[psutil.Process], timeout: float = 10.0) -> list[psutil.Process]:
    """The processes still alive (not zombies) after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    alive = processes
    while alive and time.monotonic() < deadline:
        alive = [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
        time.sleep(0.1)
    return alive


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_play_listens_on_loopback_and_stops_with_its_owner(signum) -> None:
    process = pinarm_process("play", "planar_2r_tracking")
    servers: list[psutil.Process] = []
    try:
        url = read_until(process, r"meshcat viewer: (http://127\.0\.0\.1:(\d+)/static/)")
        read_until(process, "Ctrl-C to stop")
        servers = _servers(psutil.Process(process.pid))
        assert servers, "no meshcat server process under `pinarm play`"
        sockets = [s for p in servers for s in _listening(p)]
        assert len(sockets) >= 2  # web/websocket and ZMQ
        assert {ip for ip, _ in sockets} <= LOOPBACK, sockets
        assert int(url.group(2)) in {port for _, port in sockets}
        with urllib.request.urlopen(url.group(1), timeout=10) as response:
            assert b"meshcat" in response.read().lower()
        os.kill(process.pid, signum)  # the owner only, not its process group
        process.wait(timeout=20)
        assert _gone(servers) == [], f"server left running after {signal.Signals(signum).name}"
    finally:
        for p in _servers(psutil.Process(process.pid)) if process.poll() is None else []:
            servers.append(p)
        if process.poll() is None:
            process.kill()
            process.wait()
        for p in servers:
            if p.is_running():
                p.kill()


def test_server_ends_when_its_owner_is_killed() -> None:
    code = (
        "from pinarm.viz.meshcat import start_viewer\n"
        "viewer = start_viewer()\n"
        "print('server', viewer.window.server_proc.pid, flush=True)\n"
        "import time; time.sleep(120)\n"
    )
    owner = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, start_new_session=True
    )
    server = None
    try:
        server = psutil.Process(int(read_until(owner, r"^server (\d+)").group(1)))
        assert {ip for ip, _ in _listening(server)} <= LOOPBACK
        owner.kill()  # SIGKILL: no handler, no atexit runs in the owner
        owner.wait()
        assert _gone([server]) == []
    finally:
        if owner.poll() is None:
            owner.kill()
            owner.wait()
        if server is not None and server.is_running():
            server.kill()


def test_host_is_explicit_and_checked() -> None:
    from pinarm.errors import InputError
    from pinarm.viz import server

    with pytest.raises(InputError, match="host"):
        server.start("")
    with pytest.raises(InputError, match="host"):
        server.start(7000)  # type: ignore[arg-type]
    # Another address of the loopback network: host= is applied, and nothing is exposed.
    started = server.start("127.0.0.2")
    try:
        assert started.web_url.startswith("http://127.0.0.2:")
        sockets = _listening(psutil.Process(started.process.pid))
        web = int(re.search(r":(\d+)/static/", started.web_url).group(1))
        assert [ip for ip, port in sockets if port == web] == ["127.0.0.2"]
        assert {ip for ip, port in sockets if port != web} == {"127.0.0.1"}  # ZMQ stays local
    finally:
        server.stop(started.process)
    assert started.process.poll() is not None
