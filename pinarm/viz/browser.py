"""Headless Chromium through playwright, and a local web server for the pages it opens.

The system's Chromium (Debian's ``chromium`` package) is driven by playwright with
``executable_path``; playwright's own browser downloads are never used. The flags keep Chromium
off the network (no background requests, no component updates, no QUIC). WebGL runs on
SwiftShader, Chromium's CPU renderer; where it is not enabled by default, the launch is retried
with ``--use-angle=swiftshader --enable-unsafe-swiftshader``.

The README's pictures are made with them by :mod:`pinarm.screenshots`.
"""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pinarm.errors import DependencyError

__all__ = ["ARGS", "SWIFTSHADER_ARGS", "chromium_path", "launch", "serve", "unavailable"]

ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
SWIFTSHADER_ARGS = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader")
_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")


def chromium_path() -> str | None:
    """The system Chromium's executable, or None."""
    for candidate in _CANDIDATES:
        if Path(candidate).is_file():
            return candidate
    return shutil.which("chromium") or shutil.which("chromium-browser")


def unavailable() -> str | None:
    """Why the browser cannot run here (no playwright, no Chromium), or None if it can."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright; the `test` extra has it)"
    if chromium_path() is None:
        return (
            "no system Chromium (/usr/bin/chromium): `apt-get install chromium` as root "
            "(`make test` does it when run as root)"
        )
    return None


_WEBGL = """() => {
  const c = document.createElement("canvas");
  return !!(c.getContext("webgl2") || c.getContext("webgl"));
}"""


@contextmanager
def launch() -> Iterator[Any]:
    """A headless Chromium (playwright ``Browser``) with WebGL; closed on exit.

    Raises:
        DependencyError: playwright or Chromium is missing.
    """
    reason = unavailable()
    if reason is not None:
        raise DependencyError(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = None
        for extra in ((), SWIFTSHADER_ARGS):
            browser = playwright.chromium.launch(
                executable_path=chromium_path(), args=[*ARGS, *extra], headless=True
            )
            page = browser.new_page()
            has_webgl = page.evaluate(_WEBGL)
            page.close()
            if has_webgl or extra:
                break
            browser.close()
        assert browser is not None  # the loop runs at least once
        try:
            yield browser
        finally:
            browser.close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: Any) -> None:
        pass


@contextmanager
def serve(folder: str | Path) -> Iterator[str]:
    """Serve ``folder`` on 127.0.0.1 (a free port) in a thread; yields the base URL."""
    handler = functools.partial(_QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()
