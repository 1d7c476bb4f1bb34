"""The robots and random states the benchmarks share."""

from __future__ import annotations

from typing import Any

import numpy as np


def closed_form_robots() -> tuple[str, ...]:
    """The bundled robots that have a closed form, in ``pinarm.catalog.bundled()``'s order.

    The one list of robot names the benchmarks share (tests/ keeps its own: benchmarks must not
    import tests).
    """
    from pinarm.catalog import bundled
    from pinarm.closed_form import MODULES

    return tuple(name for name in bundled() if name in MODULES)


def robot_states(robot: Any, n: int, seed: int = 0, scale: float = 2.0) -> list[tuple]:
    """n states (q, v, a) of a pinarm Robot: q within the joint limits, v, a in [−scale, scale]."""
    rng = np.random.default_rng(seed)
    return [
        (
            robot.random_configuration(rng),
            rng.uniform(-scale, scale, robot.nv),
            rng.uniform(-scale, scale, robot.nv),
        )
        for _ in range(n)
    ]
