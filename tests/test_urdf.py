"""URDF reading: parse errors name the element; physical-inertia findings; joint dynamics."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import model_difference

from pinarm import catalog, urdf, urdf_canonical
from pinarm.errors import URDFError

PLANAR = (catalog.robots_dir() / "planar_2r.urdf").read_text()


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (("<robot name", "<robt name"), "malformed XML"),
        (
            ('<mass value="2.0"/>', '<mass value="heavy"/>'),
            r"link 'link1' <inertial> <mass>.*heavy",
        ),
        (('<mass value="2.0"/>', ""), r"link 'link1' <inertial>.*<mass> is missing"),
        (('ixy="0.0" ixz="0.0" iyy', 'ixz="0.0" iyy'), r"<inertia>.*ixy is missing"),
        (('<child link="link2"/>', '<child link="link7"/>'), r"joint 'joint2'.*link7"),
        (
            ('lower="-6.283185307179586"', 'lower="nan"'),
            r"joint 'joint1' <limit>.*lower='nan'>: expected a decimal number",
        ),
        (('<joint name="joint2"', '<joint name="joint1"'), r"duplicate joint name"),
    ],
)
def test_parse_errors_name_the_element(tmp_path: Path, edit: tuple[str, str], match: str) -> None:
    old, new = edit
    assert old in PLANAR
    with pytest.raises(URDFError, match=match):
        urdf.read(write(tmp_path, PLANAR.replace(old, new, 1)))


def test_wrong_root_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(URDFError, match="expected <robot>"):
        urdf.read(write(tmp_path, "<sdf/>"))
    with pytest.raises(URDFError, match="no such file"):
        urdf.read(tmp_path / "none.urdf")


def test_inertia_findings(tmp_path: Path) -> None:
    assert urdf.inertia_findings(urdf.read(catalog.robots_dir() / "planar_2r.urdf")) == []
    bad = PLANAR.replace('ixx="0.0008333333333333335"', 'ixx="-1.0"')
    (finding,) = urdf.inertia_findings(urdf.read(write(tmp_path, bad)))
    assert finding.severity == "error"
    assert "positive semi-definite" in finding.message
    assert finding.element == "link 'link1'"


def test_point_masses_are_physical_and_gimbals_are_massless() -> None:
    point = urdf.read(catalog.robots_dir() / "planar_2r_point_mass.urdf")
    assert urdf.inertia_findings(point) == []
    pendulum = urdf.read(catalog.robots_dir() / "spherical_pendulum.urdf")
    (gimbal,) = urdf.massless_moving_links(pendulum)
    assert (gimbal.link, gimbal.joint, gimbal.mass_downstream) == ("gimbal", "phi", True)
    assert "tip" in urdf.moving_links(pendulum)


def test_joint_dynamics(tmp_path: Path) -> None:
    damped = PLANAR.replace(
        '<child link="link2"/>',
        '<child link="link2"/>\n    <dynamics damping="0.2" friction="0.0"/>',
    )
    assert urdf.joint_dynamics(urdf.read(write(tmp_path, damped))) == {"joint2": (0.2, 0.0)}


def test_build_model_and_findings_read_a_path_strictly(tmp_path: Path) -> None:
    path = write(tmp_path, PLANAR)
    document = urdf_canonical.canonical(path)
    assert model_difference(urdf.build_model(path), urdf.build_model(document)) is None
    parsed = urdf.parse(document)
    assert urdf.findings(parsed, path) == urdf.findings(parsed, document) == []
    hidden = write(tmp_path, PLANAR.replace("<inertial>", '<inertial xmlns="urn:x">', 1))
    with pytest.raises(URDFError, match="namespace declaration"):
        urdf.build_model(hidden)
