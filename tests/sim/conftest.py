"""Fixtures of the simulation tests: a robot whose configuration is not a vector space."""

from __future__ import annotations

import pytest

import pinarm

CONTINUOUS_URDF = """<?xml version="1.0"?>
<robot name="wheel_pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="session")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> pinarm.Robot:
    """A pendulum on a continuous joint: q = (cos θ, sin θ), nq = 2, nv = 1."""
    path = tmp_path_factory.mktemp("wheel") / "wheel_pendulum.urdf"
    path.write_text(CONTINUOUS_URDF)
    return pinarm.load(path)
