"""The README's pictures: a small tour, screenshotted in headless Chromium.

``python -m pinarm.screenshots DOCS_DIR`` runs a small tour into a temporary folder, serves it
on 127.0.0.1 and writes ``DOCS_DIR/tour-index.png`` (the index page) and
``DOCS_DIR/playback.png`` (one playback, after 2.5 s of animation). It sits on top of the tour
(:mod:`pinarm.examples.tour`) and the browser (:mod:`pinarm.viz.browser`), beside the CLI.
"""

from __future__ import annotations

import argparse
import io
import sys
import tempfile
from pathlib import Path
from typing import Any

from pinarm.errors import DependencyError, PinarmError
from pinarm.files import make_folder, write_bytes
from pinarm.viz.browser import launch, serve

__all__ = ["README_EXAMPLES", "README_PLAYBACK", "main", "readme_pictures"]

README_EXAMPLES = ("planar_2r_computed_torque", "slot", "workspace_vs_joint")
README_PLAYBACK = "workspace_vs_joint/joint_space.html"


def _playback(page: Any, url: str, path: Path, seconds: float) -> None:
    page.goto(url)
    page.wait_for_selector("body[data-pinarm-ready='1']", timeout=30_000)
    page.wait_for_timeout(int(seconds * 1000))
    write_bytes(path, page.screenshot())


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

    Raises:
        DependencyError: playwright or Chromium is missing, or no example has a motion.
    """
    from rich.console import Console

    from pinarm.examples.tour import tour

    docs = make_folder(docs)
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
            index = write_bytes(docs / "tour-index.png", page.screenshot())
            view = docs / "playback.png"
            relative = chosen.relative_to(out).as_posix()
            page.set_viewport_size({"width": 900, "height": 560})
            _playback(page, f"{base}/{relative}", view, 2.5)
    return [index, view]


def main(argv: list[str] | None = None) -> int:
    """``python -m pinarm.screenshots DOCS_DIR``: write the README's pictures; 0 on success,
    2 with the message on stderr when pinarm refuses (an unknown example, no motion to play,
    no Chromium)."""
    parser = argparse.ArgumentParser(description="screenshots of the tour for the README")
    parser.add_argument("docs", help="folder of the pictures")
    parser.add_argument("--examples", nargs="+", default=list(README_EXAMPLES))
    parser.add_argument(
        "--playback", default=README_PLAYBACK, help="playback page relative to the tour folder"
    )
    args = parser.parse_args(argv)
    try:
        paths = readme_pictures(args.docs, tuple(args.examples), args.playback)
    except PinarmError as exc:
        print(f"pinarm.screenshots: error: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
