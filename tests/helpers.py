"""Helpers shared by the tests (tests/ is on sys.path): cached robots, seeded random states."""

from __future__ import annotations

import functools

import numpy as np

import pinarm

BUNDLED = (
    "planar_2r_point_mass",
    "planar_2r",
    "pendubot",
    "elbow_3r",
    "scara",
    "prr",
    "two_mass_elastic",
    "spherical_pendulum",
)


@functools.cache
def robot(name: str) -> pinarm.Robot:
    """A robot loaded once per session (do not mutate it)."""
    return pinarm.load(name)


def random_states(
    r: pinarm.Robot, n: int, seed: int = 0, scale: float = 2.0
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """n states (q, v, a): q within the joint limits, v and a uniform in [-scale, scale]."""
    rng = np.random.default_rng(seed)
    return [
        (
            r.random_configuration(rng),
            rng.uniform(-scale, scale, r.nv),
            rng.uniform(-scale, scale, r.nv),
        )
        for _ in range(n)
    ]
