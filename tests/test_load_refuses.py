"""pinarm.load refuses every URDF that pinarm check reports an error for, naming the element;
check names a zero axis as such (issue 12 item 3, issue 11 item 5)."""

from __future__ import annotations

from pathlib import Path

import pytest

import pinarm
from pinarm.check import check_urdf
from pinarm.errors import URDFError

ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="{joint_xyz}" rpy="0 0 0"/>
    <axis xyz="{axis}"/>
    <limit lower="{lower}" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="{com}"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
</robot>
"""
GOOD = {
    "joint_xyz": "0 0 0.1",
    "axis": "0 0 1",
    "lower": "-1",
    "com": "0.5 0 0",
    "mass": "1.0",
    "ixx": "0.1",
}
# edit -> (element named, words of check's message)
BAD = {
    "lower_above_upper": ({"lower": "2"}, "joint 'j1'", "lower limit 2 > upper limit 1"),
    "zero_axis": ({"axis": "0 0 0"}, "joint 'j1'", "zero joint axis"),
    "nan_axis": ({"axis": "0 nan 1"}, "joint 'j1'", "axis"),
    "nan_in_inertial_origin": ({"com": "nan 0 0"}, "link 'l1'", "urdfdom would drop"),
    "huge_mass": ({"mass": "1e308"}, "link 'l1'", "beyond 1e+06 kg"),
    "huge_inertia": ({"ixx": "1e300"}, "link 'l1'", "kg m^2"),
    "far_centre_of_mass": ({"com": "1e300 0 0"}, "link 'l1'", "beyond 1000 m"),
    "far_joint": ({"joint_xyz": "0 0 5e3"}, "joint 'j1'", "beyond 1000 m"),
}


def write(tmp_path: Path, name: str, **edit: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(ARM.format(**{**GOOD, **edit}))
    return path


def test_the_good_arm_loads_and_passes(tmp_path: Path) -> None:
    path = write(tmp_path, "good")
    assert check_urdf(path).ok
    assert pinarm.load(path).nv == 1


@pytest.mark.parametrize("case", sorted(BAD))
def test_check_reports_and_load_refuses(tmp_path: Path, case: str) -> None:
    edit, element, words = BAD[case]
    path = write(tmp_path, case, **edit)
    report = check_urdf(path)
    errors = [f for f in report.errors if f.element.startswith(element)]
    assert errors, report.findings
    assert any(words in f.message for f in errors), errors
    with pytest.raises(URDFError) as caught:
        pinarm.load(path)
    assert caught.value.element is not None and caught.value.element.startswith(element)
    assert words in str(caught.value)


def test_zero_axis_is_named_not_a_placement_difference(tmp_path: Path) -> None:
    report = check_urdf(write(tmp_path, "zero_axis", axis="0 0 0"))
    assert [f.element for f in report.errors] == ["joint 'j1'"]
    assert "differ by" not in report.errors[0].message
