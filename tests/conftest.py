"""Session-wide guards of the test suite."""

from __future__ import annotations

import os
import secrets

import psutil
import pytest

_SERVERS = ("pinarm.viz.server", "meshcat.servers.zmqserver")


def _servers_of_this_run(token: str) -> list[psutil.Process]:
    """Live meshcat server processes started by this run (they inherit its environment)."""
    found = []
    for process in psutil.process_iter(["cmdline", "status"]):
        try:
            command = " ".join(process.info["cmdline"] or ())
            if not any(name in command for name in _SERVERS):
                continue
            if process.info["status"] == psutil.STATUS_ZOMBIE:
                continue
            if process.environ().get("PINARM_TEST_RUN") == token:
                found.append(process)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return found


@pytest.fixture(scope="session", autouse=True)
def no_process_left_behind():
    """Fail the run if a meshcat server started by the tests outlives them (and stop it)."""
    token = secrets.token_hex(8)
    os.environ["PINARM_TEST_RUN"] = token
    yield
    left = _servers_of_this_run(token)
    for process in left:
        process.kill()
    if left:
        described = ", ".join(f"{p.pid}: {' '.join(p.info['cmdline'])}" for p in left)
        pytest.fail(f"meshcat server processes left running by the tests: {described}")
