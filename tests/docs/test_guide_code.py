"""The guide's code runs: every ```python block of docs/, page by page, in one namespace per page.

A page's blocks run in order in a fresh namespace with a temporary working directory (the
blocks write files such as ``motion.npz``), so that the docs cannot drift from the code.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"
FENCE = re.compile(r"^```python\n(.*?)^```\s*$", re.S | re.M)
PAGES = sorted(
    path
    for path in DOCS.rglob("*.md")
    if "hooks" not in path.relative_to(DOCS).parts and FENCE.search(path.read_text("utf-8"))
)


def blocks(page: Path) -> list[str]:
    """The page's Python code blocks, in order."""
    return FENCE.findall(page.read_text(encoding="utf-8"))


def test_the_guide_has_code() -> None:
    names = {p.relative_to(DOCS).as_posix() for p in PAGES}
    assert {"index.md", "getting-started.md", "concepts.md", "guide/dynamics.md"} <= names
    assert sum(len(blocks(p)) for p in PAGES) >= 40


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(DOCS).as_posix())
def test_code_blocks_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "__docs__"}
    for i, code in enumerate(blocks(page)):
        exec(compile(code, f"{page.relative_to(DOCS)} (block {i + 1})", "exec"), namespace)
