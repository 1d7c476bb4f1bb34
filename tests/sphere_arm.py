"""A 3R planar arm whose links are spheres (collision geometry with closed-form distances), for
the geometry, simulation and viewer tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

import pinarm

_INERTIAL = """<inertial><mass value="1"/><origin xyz="0 0 0"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"""


def _link(name: str, collision: str) -> str:
    return f'<link name="{name}">{_INERTIAL}{collision}</link>'


def _sphere(x: float, r: float = 0.05) -> str:
    return (
        f'<collision><origin xyz="{x} 0 0"/><geometry><sphere radius="{r}"/></geometry></collision>'
    )


def _joint(name: str, parent: str, child: str, x: float) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-3.1" upper="3.1" effort="100" velocity="50"/></joint>'
    )


# A 3R planar arm whose links are spheres: closed-form distances. Sphere centres: link1 at 0.25 m
# along link 1's x, link2 at 0.4 m along link 2's (joint 2 at 0.5 m), link3 at 0.3 m along
# link 3's (joint 3 at 0.4 m from joint 2); the base carries a sphere at the origin.
URDF = (
    '<robot name="spheres">'
    + _link("base", _sphere(0.0))
    + _link("link1", _sphere(0.25))
    + _link("link2", _sphere(0.4))
    + _link("link3", _sphere(0.3))
    + _joint("j1", "base", "link1", 0.0)
    + _joint("j2", "link1", "link2", 0.5)
    + _joint("j3", "link2", "link3", 0.4)
    + "</robot>"
)


def centres(q: np.ndarray) -> dict[str, np.ndarray]:
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    j2 = 0.5 * np.array([np.cos(a1), np.sin(a1), 0.0])
    j3 = j2 + 0.4 * np.array([np.cos(a2), np.sin(a2), 0.0])
    return {
        "base": np.zeros(3),
        "link1": j2 / 2,
        "link2": j2 + 0.4 * np.array([np.cos(a2), np.sin(a2), 0.0]),
        "link3": j3 + 0.3 * np.array([np.cos(a3), np.sin(a3), 0.0]),
    }


def load(folder: Path) -> pinarm.Robot:
    """The arm, its URDF written into ``folder``."""
    path = folder / "spheres.urdf"
    path.write_text(URDF)
    return pinarm.load(path)


def rigid(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    """A 4×4 transform: a rotation ``yaw`` [rad] about z and a translation [m]."""
    T = np.eye(4)
    T[:3, :3] = pin.utils.rotate("z", yaw)
    T[:3, 3] = (x, y, z)
    return T
