"""Bounded resources for URDFs (issue 11 item 4, the URDF part): a joint-count bound checked
before Pinocchio allocates anything, and tree traversals that no depth exhausts."""

from __future__ import annotations

from pathlib import Path

import pytest

import pinarm
from pinarm import urdf
from pinarm.check import check_urdf
from pinarm.errors import ResourceLimitError

INERTIAL = (
    '<inertial><mass value="{m}"/>'
    '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>'
)


def chain(path: Path, kinds: list[str], masses: list[float]) -> Path:
    """A serial chain l0 - j1 - l1 - ... with the given joint types and link masses."""
    parts = ['<?xml version="1.0"?>', '<robot name="chain">', '<link name="l0"/>']
    for i, (kind, mass) in enumerate(zip(kinds, masses, strict=True), start=1):
        extra = (
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
            if kind != "fixed"
            else ""
        )
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.01"/>{extra}</joint>'
        )
        parts.append(f'<link name="l{i}">{INERTIAL.format(m=mass) if mass else ""}</link>')
    parts.append("</robot>")
    path.write_text("\n".join(parts))
    return path


def test_a_1000_joint_urdf_is_refused_before_pinocchio_builds_it(tmp_path, monkeypatch) -> None:
    path = chain(tmp_path / "long.urdf", ["revolute"] * 1000, [0.1] * 1000)

    def never(*args, **kwargs):
        raise AssertionError("Pinocchio must not be reached")

    monkeypatch.setattr(urdf, "build_model", never)
    with pytest.raises(ResourceLimitError) as caught:
        pinarm.load(path)
    message = str(caught.value)
    assert "1000 joint degrees of freedom" in message  # the size
    assert "GB" in message  # the estimate
    assert f"max_joints = {urdf.MAX_JOINTS}" in message  # the limit
    assert caught.value.estimate > 1e9
    report = check_urdf(path)
    assert not report.ok and report.fk_max_error is None
    assert any("max_joints" in f.message for f in report.errors)


def test_max_joints_is_an_argument(tmp_path) -> None:
    path = chain(tmp_path / "twelve.urdf", ["revolute"] * 12, [0.1] * 12)
    with pytest.raises(ResourceLimitError, match="max_joints = 10"):
        pinarm.load(path, max_joints=10)
    assert pinarm.load(path, max_joints=12).nv == 12
    assert not check_urdf(path, max_joints=10).ok


def test_the_mass_sums_of_a_1500_fixed_joint_chain_need_no_recursion(tmp_path) -> None:
    # A massless moving body welded to 1500 fixed links (the last one heavy): the rigid-body
    # mass sums walk 1500 links deep (yourdfpy's reading; Pinocchio refuses such a depth, below).
    kinds = ["revolute"] + ["fixed"] * 1500
    masses = [0.0] * 1500 + [1.0]
    parsed = urdf.read(chain(tmp_path / "deep.urdf", kinds, masses))
    assert urdf.massless_moving_links(parsed) == []
    assert len(urdf.moving_links(parsed)) == 1501
