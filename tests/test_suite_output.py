"""The test suite's own output: no test writes past pytest's capture (a stray line in the
output of `make test` is noise a user cannot act on; a test logs what it measures instead)."""

from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parent


def test_no_test_prints_past_the_capture() -> None:
    found = []
    for path in sorted(TESTS.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            escapes = (
                isinstance(node, ast.Attribute)
                and node.attr == "disabled"
                and isinstance(node.value, ast.Name)
                and node.value.id in ("capsys", "capfd")
            ) or (isinstance(node, ast.Attribute) and node.attr in ("__stdout__", "__stderr__"))
            if escapes:
                found.append(f"{path.relative_to(TESTS)}:{node.lineno}")
    assert found == []
