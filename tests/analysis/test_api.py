"""pinarm.analysis's public names resolve."""

from __future__ import annotations

import pinarm.analysis


def test_every_name_in_all_resolves() -> None:
    for name in pinarm.analysis.__all__:
        assert getattr(pinarm.analysis, name) is not None
    assert len(set(pinarm.analysis.__all__)) == len(pinarm.analysis.__all__)
