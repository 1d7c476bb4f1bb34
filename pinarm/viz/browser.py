"""Headless Chromium through playwright: screenshots of the tour's pages (the README's pictures).

The system's Chromium (Debian's ``chromium`` package) is driven by playwright with
``executable_path``; playwright's own browser downloads are never used. The flags keep Chromium
off the network (no background requests, no component updates, no QUIC). WebGL runs on
SwiftShader, Chromium's CPU renderer; where it is not enabled by default, the launch is retried
with ``--use-angle=swiftshader --enable-unsafe-swiftshader``.

``python -m pinarm.viz.browser DOCS_DIR`` makes the README's pictures: it runs a small tour
into a temporary folder and writes ``DOCS_DIR/tour-index.png`` and ``DOCS_DIR/playback.png``.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import io
import shutil
import sys
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pinarm.errors import DependencyError

__all__ = [
    "ARGS",
    "SWIFTSHADER_ARGS",
    "chromium_path",
    "launch",
    "readme_pictures",
    "serve",
    "unavailable",
]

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


def _playback(page: Any, url: str, path: Path, seconds: float) -> None:
    page.goto(url)
    page.wait_for_selector("body[data-pinarm-ready='1']", timeout=30_000)
    page.wait_for_timeout(int(seconds * 1000))
    page.screenshot(path=str(path))


README_EXAMPLES = ("planar_2r_computed_torque", "slot", "workspace_vs_joint")
README_PLAYBACK = "workspace_vs_joint/joint_space.html"


def readme_pictures(
    docs: str | Path,
    examples: tuple[str, ...] = README_EXAMPLES,
    playback: str | None = README_PLAYBACK,
) -> list[Path]:
    """Run a small tour and screenshot its index page and one playback into ``docs``.

    Args:
        docs: the folder of the pictures (``tour-index.png``, ``playback.png``).
        examples: the tour's examples.
        playback: the playback page, relative to the tour folder (the first page written when
            None or missing).
    """
    from rich.console import Console

    from pinarm.examples.tour import tour

    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="pinarm-docs-") as tmp:
        out = Path(tmp) / "tour"
        quiet = Console(file=io.StringIO())
        tour(list(examples), as_json=False, out=out, console=quiet, progress=False)
        pages = sorted(out.glob("*/*.html"))
        if playback is not None and (out / playback).is_file():
            chosen = out / playback
        elif pages:
            chosen = pages[0]
        else:
            raise DependencyError(f"none of the examples {examples} has a motion to play")
        with serve(out) as base, launch() as browser:
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            page.goto(f"{base}/index.html")
            page.wait_for_load_state("load")
            index = docs / "tour-index.png"
            page.screenshot(path=str(index))
            view = docs / "playback.png"
            relative = chosen.relative_to(out).as_posix()
            page.set_viewport_size({"width": 900, "height": 560})
            _playback(page, f"{base}/{relative}", view, 2.5)
    return [index, view]


def main(argv: list[str] | None = None) -> int:
    """``python -m pinarm.viz.browser DOCS_DIR``: write the README's pictures; 0 on success."""
    parser = argparse.ArgumentParser(description="screenshots of the tour for the README")
    parser.add_argument("docs", help="folder of the pictures")
    parser.add_argument("--examples", nargs="+", default=list(README_EXAMPLES))
    parser.add_argument(
        "--playback", default=README_PLAYBACK, help="playback page relative to the tour folder"
    )
    args = parser.parse_args(argv)
    for path in readme_pictures(args.docs, tuple(args.examples), args.playback):
        print(path)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
