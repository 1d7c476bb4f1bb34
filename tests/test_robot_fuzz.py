"""Random shapes and values at every public Robot method: a correct result or a PinarmError."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pinarm

NAMES = ("planar_2r_point_mass", "pendubot", "scara", "two_mass_elastic", "kinova")

# (method, arguments as sizes: "q" -> nq, "v" -> nv, "u" -> nu)
METHODS = {
    "M": ("q",),
    "C": ("q", "v"),
    "Mdot": ("q", "v"),
    "g": ("q",),
    "nle": ("q", "v"),
    "rnea": ("q", "v", "v"),
    "aba": ("q", "v", "u"),
    "kinetic_energy": ("q", "v"),
    "potential_energy": ("q",),
    "energy": ("q", "v"),
    "force_element_force": ("q", "v"),
    "dissipated_power": ("v",),
    "generalized_force": ("u",),
    "tip_position": ("q",),
    "tip_jacobian": ("q",),
    "tip_bias_acceleration": ("q", "v"),
    "frame_placement": ("q",),
    "frame_position": ("q",),
    "frame_jacobian": ("q",),
    "frame_bias_acceleration": ("q", "v"),
    "normalize": ("q",),
    "with_gravity": ("3",),
    "with_scaled_inertias": ("j",),
}

elements = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-10, max_value=10),
    st.integers(min_value=-5, max_value=5),
)


def argument(size: int):
    """A value that is often right (a vector of the right size) and often wrong."""
    shapes = st.one_of(
        st.just((size,)),
        st.integers(0, size + 2).map(lambda n: (n,)),
        hnp.array_shapes(min_dims=0, max_dims=3, max_side=4),
    )
    arrays = shapes.flatmap(
        lambda shape: st.one_of(
            hnp.arrays(np.float64, shape, elements=st.floats(-10, 10)),
            hnp.arrays(np.float64, shape, elements=st.floats(allow_nan=True, allow_infinity=True)),
            hnp.arrays(np.int64, shape, elements=st.integers(-3, 3)),
        )
    )
    return st.one_of(
        arrays,
        st.lists(elements, min_size=0, max_size=size + 2),
        st.sampled_from([None, "text", 1.5, {"a": 1}, b"raw", [[1, 2], [3]]]),
    )


@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_result_is_correct_or_a_pinarm_error(name: str, method: str, data: st.DataObject) -> None:
    r = robot(name)
    sizes = {"q": r.nq, "v": r.nv, "u": r.nu, "3": 3, "j": r.model.njoints - 1}
    args = [data.draw(argument(sizes[kind]), label=kind) for kind in METHODS[method]]
    try:
        result = getattr(r, method)(*args)
    except pinarm.PinarmError:
        return
    if isinstance(result, pinarm.Robot):
        assert result.nq == r.nq
        return
    result = np.asarray(result, dtype=float)
    assert np.isfinite(result).all(), f"{method} returned non-finite values without an error"
