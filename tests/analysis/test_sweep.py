"""pinarm.analysis.sweep.diverged: divergence told from user-code errors by SimulationError.kind,
whatever the reason's wording."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

from pinarm.analysis.sweep import diverged
from pinarm.errors import SimulationError
from pinarm.sim import simulate


def test_diverged_reads_the_kind_not_the_reason() -> None:
    r = robot("planar_2r_point_mass")

    def raising(t, q, v):
        raise RuntimeError("nothing was raised here")  # " raised " in the reason both ways

    with pytest.raises(SimulationError) as info:
        simulate(r, raising, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3)
    assert not diverged(info.value)

    def exploding(t, q, v):
        return np.full(2, np.inf)

    with pytest.raises(SimulationError) as info:
        simulate(r, exploding, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3)
    assert diverged(info.value)
    worded = SimulationError("the state raised to 1e300", 0.0, [0.0], [0.0], None, "diverged")
    assert diverged(worded)  # the old text test (" raised " in the reason) said False
    assert not diverged(SimulationError("over a limit", 0.0, [0.0], [0.0], None, "limit"))
