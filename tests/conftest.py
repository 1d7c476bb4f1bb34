"""Shared fixtures (helpers live in tests/helpers.py)."""

from __future__ import annotations

import pytest
from helpers import BUNDLED, robot

import pinarm


@pytest.fixture(params=BUNDLED)
def bundled_robot(request: pytest.FixtureRequest) -> pinarm.Robot:
    """Each bundled robot in turn."""
    return robot(request.param)
