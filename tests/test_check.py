"""pinarm.check: URDF findings and yourdfpy-vs-Pinocchio forward kinematics."""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import ALL_BUNDLED, ARM, LIMIT, inertial
from rich.console import Console

import pinarm
from pinarm import catalog
from pinarm.check import FK_TOLERANCE, UrdfReport, check_urdf


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return path


def arm(tmp_path: Path, name: str, limit: str = LIMIT, inertia: str | None = None) -> Path:
    return write(tmp_path, name, ARM.format(limit=limit, inertial=inertia or inertial()))


def only(report: UrdfReport, severity: str):
    found = [f for f in report.findings if f.severity == severity]
    assert len(found) == 1, report.findings
    return found[0]


# --------------------------------------------------------------------- bundled robots
@pytest.mark.parametrize("name", ALL_BUNDLED)
def test_bundled_urdf_passes_check(name):
    report = check_urdf(catalog.info(name).urdf)
    assert report.ok, report.errors
    assert report.n_configurations == 20
    assert report.n_links >= 3
    assert report.fk_max_error is not None
    assert report.fk_max_error <= FK_TOLERANCE


def test_spherical_pendulum_gimbal_is_a_warning_only():
    report = check_urdf(catalog.info("spherical_pendulum").urdf)
    warning = only(report, "warning")
    assert warning.element == "link 'gimbal'"
    assert "gimbal" in warning.message
    assert report.ok


def test_tip_frames_fixed_to_massive_links_are_not_reported():
    report = check_urdf(catalog.info("planar_2r_point_mass").urdf)
    assert report.findings == ()


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova"])
def test_example_robot_data_fk_agrees(name):
    if name not in pinarm.robots():
        pytest.skip("example-robot-data is not installed")
    report = check_urdf(catalog.info(name).urdf, n_configurations=10, seed=3)
    assert report.ok, report.errors
    assert report.n_configurations == 10
    assert report.fk_max_error <= FK_TOLERANCE
    if name == "panda":  # finger joint 2 mimics finger joint 1
        assert any("mimic" in w.message for w in report.warnings)


# --------------------------------------------------------------------- bad files
def test_malformed_xml(tmp_path):
    text = ARM.format(limit=LIMIT, inertial=inertial())
    report = check_urdf(write(tmp_path, "malformed", text[:-30]))
    error = only(report, "error")
    assert "malformed XML" in error.message
    assert not report.ok
    assert report.fk_max_error is None
    assert report.n_configurations == 0


def test_missing_file(tmp_path):
    report = check_urdf(tmp_path / "nowhere.urdf")
    assert "no such file" in only(report, "error").message
    assert not report.ok


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        (b"\x00\x01\xff binary", "malformed XML"),
        (b"<sdf version='1.6'/>", "root element"),
        (b"<robot name='r'/>", "no <link>"),
    ],
)
def test_never_raises_on_garbage(tmp_path, text, problem):
    path = tmp_path / "garbage.urdf"
    path.write_bytes(text)
    report = check_urdf(path)
    assert problem in only(report, "error").message


@pytest.mark.parametrize(
    ("name", "inertia", "message"),
    [
        ("negative", inertial(mass=-1.0), "mass must be >= 0"),
        ("triangle", inertial(izz=0.3), "triangle inequality"),
        ("nonpsd", inertial(ixy=0.5), "positive semi-definite"),
    ],
    ids=["negative_mass", "triangle_inequality", "not_positive_semidefinite"],
)
def test_bad_inertial_is_an_error_of_its_link(tmp_path, name, inertia, message):
    report = check_urdf(arm(tmp_path, name, inertia=inertia))
    error = only(report, "error")
    assert error.element == "link 'arm'"
    assert message in error.message
    assert report.fk_max_error <= FK_TOLERANCE  # the kinematics are still compared


def test_lower_limit_above_upper(tmp_path):
    limit = '<limit lower="1" upper="-1" effort="10" velocity="2"/>'
    report = check_urdf(arm(tmp_path, "limits", limit=limit))
    error = only(report, "error")
    assert error.element == "joint 'j1'"
    assert "lower limit 1 > upper limit -1" in error.message


def test_equal_limits_and_zero_effort_are_warnings(tmp_path):
    limit = '<limit lower="0.5" upper="0.5" effort="0" velocity="0"/>'
    report = check_urdf(arm(tmp_path, "frozen", limit=limit))
    assert report.ok
    messages = " | ".join(w.message for w in report.warnings)
    assert "cannot move" in messages
    assert "effort limit 0" in messages
    assert "velocity limit 0" in messages
    assert len(report.warnings) == 3


def test_negative_velocity_limit_is_refused_by_pinocchio(tmp_path):
    limit = '<limit lower="-1" upper="1" effort="10" velocity="-1"/>'
    report = check_urdf(arm(tmp_path, "negative_velocity", limit=limit))
    assert "velocity limit -1" in only(report, "warning").message
    assert "Pinocchio cannot build" in only(report, "error").message


def test_missing_limit_on_a_revolute_joint(tmp_path):
    report = check_urdf(arm(tmp_path, "nolimit", limit=""))
    assert not report.ok
    assert all(e.element == "joint 'j1'" for e in report.errors)
    assert any("needs <limit" in e.message for e in report.errors)
    # Pinocchio refuses the file too; urdfdom's message is kept, without the C++ location.
    assert any("Pinocchio cannot build" in e.message for e in report.errors)
    assert report.fk_max_error is None


def test_moving_link_with_zero_mass_is_a_warning(tmp_path):
    report = check_urdf(
        arm(
            tmp_path,
            "zeromass",
            inertia='<visual><geometry><box size="1 1 1"/></geometry></visual>',
        )
    )
    warning = only(report, "warning")
    assert warning.element == "link 'arm'"
    assert "singular" in warning.message
    assert report.ok
    assert report.fk_max_error <= FK_TOLERANCE


CHAIN = """<?xml version="1.0"?>
<robot name="chain">
  <link name="base"/>
  <joint name="a" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="0.6 0 0.8"/>
  </joint>
  <link name="l1">{inertial}</link>
  <joint name="b" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0" rpy="0 0.4 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.3" effort="10" velocity="1"/>
  </joint>
  <link name="l2">{inertial}</link>
  <joint name="c" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
    <mimic joint="a" multiplier="-0.5" offset="0.2"/>
  </joint>
  <link name="l3">{inertial}</link>
  <joint name="tool" type="fixed">
    <parent link="l3"/><child link="tool0"/><origin xyz="0 0 0.2" rpy="1 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
"""


def test_continuous_prismatic_and_mimic_joints_fk_agree(tmp_path):
    report = check_urdf(write(tmp_path, "chain", CHAIN.format(inertial=inertial())))
    assert report.ok, report.errors
    assert report.fk_max_error <= FK_TOLERANCE
    assert report.n_links == 5
    assert [w.element for w in report.warnings] == ["joint 'c'"]
    assert "mimic" in report.warnings[0].message


def test_fk_disagreement_is_an_error(tmp_path, monkeypatch):
    def shifted(document):
        model = pin.buildModelFromXML(document.text)
        model.jointPlacements[1].translation += np.array([0.0, 0.0, 1e-6])
        return model, []

    monkeypatch.setattr("pinarm.check._build_pinocchio", shifted)
    report = check_urdf(arm(tmp_path, "shifted"))
    error = only(report, "error")
    assert "differ by" in error.message
    assert report.fk_max_error == pytest.approx(1e-6, rel=1e-6)


def test_report_json_and_table(tmp_path):
    report = check_urdf(arm(tmp_path, "limits", limit=LIMIT.replace('"-1"', '"2"')))
    payload = json.loads(json.dumps(report.to_json()))
    assert payload["ok"] is False
    assert payload["errors"] == 1
    assert payload["findings"][0]["element"] == "joint 'j1'"
    assert payload["n_configurations"] == 20
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.path = "other"  # type: ignore[misc]
    out = io.StringIO()
    Console(file=out, width=120).print(report.table())
    assert "lower limit 2 > upper limit 1" in out.getvalue()


def test_findings_on_the_canonical_document_name_the_line_of_the_original(tmp_path):
    report = check_urdf(arm(tmp_path, "limits", limit=LIMIT.replace('"-1"', '"2"')))
    (error,) = report.errors
    assert (error.element, error.line) == ("joint 'j1'", 4)  # <joint name="j1"> in ARM
    with pytest.raises(pinarm.URDFError, match="line 4: joint 'j1': lower limit 2 > upper"):
        pinarm.load(arm(tmp_path, "limits", limit=LIMIT.replace('"-1"', '"2"')))
