"""Catalog: bundled names, example-robot-data names, metadata consistent with the URDFs."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import ALL_BUNDLED, BUNDLED, robot

import pinarm
from pinarm import catalog


def test_names_bundled_first_then_example_robot_data() -> None:
    names = pinarm.robots()
    assert tuple(names[: len(BUNDLED)]) == BUNDLED
    assert tuple(names[: len(ALL_BUNDLED)]) == ALL_BUNDLED  # later bundled ones next
    for name in ("ur5", "panda", "double_pendulum", "talos_arm", "kinova"):
        assert name in names


@pytest.mark.parametrize("name", ["ur5", "panda", "double_pendulum", "talos_arm", "kinova"])
def test_example_robot_data_robots_load(name: str) -> None:
    r = robot(name)
    assert r.nv >= 2
    assert r.tip is not None
    assert np.array_equal(r.gravity, [0.0, 0.0, -9.81])
    assert r.visual_model.ngeoms > 0  # meshes resolve from the share folder


def test_example_robot_data_share_is_found() -> None:
    share = catalog.example_robot_data_share()
    assert share is not None and (share / "example-robot-data" / "robots").is_dir()


@pytest.mark.parametrize("name", ALL_BUNDLED)
def test_bundled_metadata_is_consistent(name: str) -> None:
    info = catalog.info(name)
    r = robot(name)
    assert info.bundled and info.urdf.is_file()
    assert info.source and info.section and info.title
    assert info.tip in {f.name for f in r.model.frames}
    for key, q in info.configurations.items():
        assert len(q) == r.nq, key
    assert r.visual_model.ngeoms > 0  # every bundled URDF can be drawn


def test_reference_configurations_of_the_design() -> None:
    for name in ("planar_2r_point_mass", "planar_2r"):
        assert "hanging" in catalog.info(name).configurations
    assert "upright" in catalog.info("pendubot").configurations


def test_actuation_of_the_underactuated_robots() -> None:
    assert catalog.info("pendubot").actuated == ("joint1",)
    assert catalog.info("two_mass_elastic").actuated == ("B_theta",)
    kinds = [spec.kind for spec in catalog.info("two_mass_elastic").force_elements]
    assert kinds == ["spring", "damper", "viscous", "viscous"]
