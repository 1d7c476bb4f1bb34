"""Identification.to_urdf: the identified model written as a URDF and loaded back by pinarm."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.identification import Measurements, identify


@pytest.fixture(scope="module")
def identified(truth: Any) -> Any:
    return identify(truth.nominal, truth.exact(120, seed=20), method="consistent")


def test_round_trip_through_load(identified: Any, truth: Any, tmp_path: Path) -> None:
    path = identified.to_urdf(tmp_path / "panda_identified.urdf")
    loaded = pinarm.load(path, package_dirs=truth.nominal.info.package_dirs)
    model = identified.robot.model
    assert loaded.nq == loaded.nv == 7  # the locked fingers are fixed joints in the file
    for jid in range(1, 8):
        assert np.allclose(
            loaded.model.inertias[jid].toDynamicParameters(),
            model.inertias[jid].toDynamicParameters(),
            rtol=1e-12,
            atol=1e-14,
        )
    assert np.allclose(loaded.force_elements.damping, identified.robot.force_elements.damping)
    assert np.allclose(loaded.force_elements.coulomb, identified.robot.force_elements.coulomb)
    Q, V, A = truth.states(truth.robot, 20, seed=21)
    assert np.allclose(loaded.rnea(Q, V, A), identified.robot.rnea(Q, V, A), atol=1e-10)
    # the identified model is the true plant (exact data); its offsets are in no URDF element
    assert np.allclose(loaded.rnea(Q, V, A) + truth.offset, truth.torque(Q, V, A), atol=1e-6)
    root = ET.parse(path).getroot()
    fingers = [j for j in root.findall("joint") if j.get("name", "").startswith("panda_finger")]
    assert fingers and all(j.get("type") == "fixed" for j in fingers)
    assert all(j.find("mimic") is None and j.find("limit") is None for j in fingers)
    # the links merged into link 7 lost their <inertial>; link 7 carries the whole body
    links = {link.get("name"): link for link in root.findall("link")}
    for name in ("panda_link8", "panda_hand", "panda_leftfinger", "panda_rightfinger"):
        assert links[name].find("inertial") is None
    joint4 = next(j for j in root.findall("joint") if j.get("name") == "panda_joint4")
    dynamics = joint4.find("dynamics")
    assert dynamics is not None
    assert float(dynamics.get("friction", "nan")) == pytest.approx(truth.coulomb[3], abs=1e-6)
    assert float(dynamics.get("damping", "nan")) == pytest.approx(truth.viscous[3], abs=1e-6)


def test_a_bundled_robot_round_trip(tmp_path: Path) -> None:
    """PRR (exam Ex. 1): no locked joints, no friction; gravity passed again on load."""
    r = robot("prr")
    rng = np.random.default_rng(22)
    Q = np.array([r.random_configuration(rng) for _ in range(60)])
    V, A = rng.uniform(-2, 2, (60, 3)), rng.uniform(-2, 2, (60, 3))
    data = Measurements(np.arange(60) * 1e-2, Q, r.rnea(Q, V, A), V, A, cutoff=None)
    result = identify(r, data, method="consistent", friction=())
    path = result.to_urdf(tmp_path / "prr.urdf")
    loaded = pinarm.load(path, gravity=r.gravity)
    assert np.allclose(loaded.rnea(Q, V, A), result.robot.rnea(Q, V, A), atol=1e-10)
    assert np.allclose(loaded.rnea(Q, V, A), r.rnea(Q, V, A), atol=1e-6)


def test_an_unwritable_path_names_it(identified: Any, tmp_path: Path) -> None:
    with pytest.raises(pinarm.InputError) as error:
        identified.to_urdf(tmp_path / "missing" / "folder" / "x.urdf")
    assert error.value.argument == "path"
    (tmp_path / "target.urdf").write_text("old")
    link = tmp_path / "link.urdf"
    link.symlink_to(tmp_path / "target.urdf")
    identified.to_urdf(link)  # replaces the link itself, never writes through it
    assert (tmp_path / "target.urdf").read_text() == "old" and not link.is_symlink()
