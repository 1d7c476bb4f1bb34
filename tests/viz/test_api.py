"""The public names of pinarm.viz: sorted, resolvable, and importing it starts nothing heavy."""

from __future__ import annotations

import subprocess
import sys

import pinarm.viz
from pinarm.viz import plots, site


def test_all_resolves_and_is_sorted() -> None:
    for module in (pinarm.viz, plots, site):
        assert module.__all__ == sorted(module.__all__)
        for name in module.__all__:
            assert getattr(module, name) is not None


def test_import_is_light() -> None:
    code = (
        "import sys, pinarm.viz; "
        "print(sorted(m for m in ('meshcat', 'matplotlib', 'playwright') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
