"""The viewer server imports nothing from the folder it is started in (issue 23, item 7: with
``python -m pinarm.viz.server`` the current folder came first on sys.path, and a planted
``umsgpack.py`` ran inside the server)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pinarm
from pinarm.viz import server

ROOT = str(Path(pinarm.__file__).resolve().parents[1])

# The owner runs isolated too (-I), so that only the server could import the planted modules.
OWNER = f"""
import sys
sys.path.insert(0, {ROOT!r})
from pinarm.viz import server
started = server.start()
print("started", started.web_url, flush=True)
server.stop(started.process)
print("stopped", started.process.poll() is not None, flush=True)
"""

PLANTED = """
import pathlib
pathlib.Path(__file__).with_name("RAN-" + __name__).write_text("planted code ran")
raise ImportError("planted")
"""


def test_a_module_planted_in_the_current_folder_is_not_imported(tmp_path: Path) -> None:
    for name in ("umsgpack", "json", "zmq", "tornado", "meshcat", "argparse"):
        (tmp_path / f"{name}.py").write_text(PLANTED)
    planted_package = tmp_path / "pinarm"
    planted_package.mkdir()
    (planted_package / "__init__.py").write_text(PLANTED)
    done = subprocess.run(
        [sys.executable, "-I", "-c", OWNER],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "started http://127.0.0.1:" in done.stdout and "stopped True" in done.stdout
    ran = sorted(p.name for p in tmp_path.glob("RAN-*")) + sorted(
        p.name for p in planted_package.glob("RAN-*")
    )
    assert ran == [], f"planted modules ran in the server: {ran}"


def test_the_command_is_isolated_and_names_this_pinarm() -> None:
    command = server.command()
    assert command[:3] == [sys.executable, "-I", "-u"] and "-m" not in command
    assert "pinarm.viz.server" in command[4]  # what the suite's process guard looks for
    assert command[5].startswith(f'["{ROOT}"')
