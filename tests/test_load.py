"""pinarm.load's options (tip, package_dirs, locked_joints, force_elements, max_joints), the
arm-only Panda, frame names and the name of a robot loaded from a path."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest
from helpers import close, random_states, robot

import pinarm
from pinarm.catalog import ForceElementSpec
from pinarm.errors import InputError, UnknownNameError
from pinarm.robot import _without_locked

FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def test_panda_arm_is_the_panda_without_fingers() -> None:
    arm = robot("panda_arm")
    assert (arm.nq, arm.nv, arm.nu) == (7, 7, 7)
    assert arm.tip == "panda_hand_tcp"
    assert arm.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert not set(FINGERS) & set(arm.joint_names)
    assert "panda_arm" in pinarm.robots()
    assert pinarm.robots().index("panda_arm") == pinarm.robots().index("panda") + 1
    assert arm.configuration("ready").shape == (7,)


def test_panda_arm_dynamics_equal_the_full_pandas_arm_rows() -> None:
    arm, full = robot("panda_arm"), robot("panda")
    for q, v, a in random_states(arm, 5, seed=3):
        # The fingers held at their locked position (0 m), at rest.
        q9, v9, a9 = np.r_[q, 0.0, 0.0], np.r_[v, 0.0, 0.0], np.r_[a, 0.0, 0.0]
        close(arm.M(q), full.M(q9)[:7, :7])
        close(arm.g(q), full.g(q9)[:7])
        close(arm.rnea(q, v, a), full.rnea(q9, v9, a9)[:7])
        close(arm.tip_position(q), full.tip_position(q9))


def test_panda_arm_hand_carries_the_finger_masses() -> None:
    arm, full = robot("panda_arm"), robot("panda")
    assert arm.masses.sum() == pytest.approx(full.masses.sum(), rel=1e-15)
    assert arm.masses[-1] == pytest.approx(full.masses[6] + full.masses[7] + full.masses[8])


def test_panda_arm_keeps_the_arm_damping_and_drops_the_fingers() -> None:
    specs = robot("panda_arm").force_elements.specs
    assert {s.joints[0] for s in specs} == {f"panda_joint{i}" for i in range(1, 8)}
    assert all(s.kind == "viscous" and s.coefficient == 0.003 for s in specs)


def test_panda_arm_visual_model_is_reduced_alike() -> None:
    arm, full = robot("panda_arm"), robot("panda")
    assert arm.visual_model.ngeoms == full.visual_model.ngeoms
    data, geometry_data = arm.model.createData(), arm.visual_model.createData()
    q = arm.configuration("ready")
    pin.forwardKinematics(arm.model, data, q)
    pin.updateGeometryPlacements(arm.model, data, arm.visual_model, geometry_data)
    full_data, full_geometry = full.model.createData(), full.visual_model.createData()
    pin.forwardKinematics(full.model, full_data, np.r_[q, 0.0, 0.0])
    pin.updateGeometryPlacements(full.model, full_data, full.visual_model, full_geometry)
    for a, b in zip(geometry_data.oMg, full_geometry.oMg, strict=True):
        close(a.homogeneous, b.homogeneous)


def test_locked_joints_by_name_and_by_value() -> None:
    full = robot("ur5")
    by_name = pinarm.load("ur5", locked_joints=["elbow_joint"])
    by_value = pinarm.load("ur5", locked_joints={"elbow_joint": 0.4})
    assert by_name.nv == by_value.nv == full.nv - 1
    assert "elbow_joint" not in by_value.joint_names
    rng = np.random.default_rng(1)
    q5 = rng.uniform(-1, 1, 5)
    q6 = np.insert(q5, 2, 0.4)  # elbow_joint is UR5's third joint
    keep = [0, 1, 3, 4, 5]
    close(by_value.M(q5), full.M(q6)[np.ix_(keep, keep)])
    close(by_value.g(q5), full.g(q6)[keep])
    close(by_name.g(q5), full.g(np.insert(q5, 2, 0.0))[keep])


def test_locked_joints_errors() -> None:
    with pytest.raises(UnknownNameError, match="elbow_joint"):
        pinarm.load("ur5", locked_joints=["elbow_jiont"])
    with pytest.raises(InputError, match="joint limits"):
        pinarm.load("panda", locked_joints={"panda_finger_joint1": 0.5})
    with pytest.raises(InputError, match="locked_joints"):
        pinarm.load("ur5", locked_joints={"elbow_joint": float("nan")})
    with pytest.raises(InputError, match="locked_joints"):
        pinarm.load("ur5", locked_joints=3)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="spring"):
        pinarm.load("two_mass_elastic", locked_joints=["B_theta"])


def test_locking_a_joint_keeps_a_damper_to_it_as_friction() -> None:
    specs = pinarm.catalog.info("two_mass_elastic").force_elements
    without_spring = tuple(s for s in specs if s.kind != "spring")
    kept, dynamics = _without_locked(without_spring, {"M_q": (0.1, 0.0)}, {"M_q"})
    # damper D (v_M − v_B) with v_M = 0 is D v_B on B_theta; M_q's own friction vanishes.
    assert kept == [
        ForceElementSpec("viscous", ("B_theta",), 0.2),
        ForceElementSpec("viscous", ("B_theta",), 0.5),
    ]
    assert dynamics == {}


def test_force_elements_false_gives_raw_pinocchio() -> None:
    for name in ("panda", "two_mass_elastic"):
        rigid = pinarm.load(name, force_elements=False)
        damped = robot(name)
        assert rigid.force_elements.empty and not damped.force_elements.empty
        data = rigid.model.createData()
        for q, v, a in random_states(rigid, 3):
            assert np.array_equal(rigid.rnea(q, v, a), pin.rnea(rigid.model, data, q, v, a))
            assert not np.allclose(damped.rnea(q, v, a), rigid.rnea(q, v, a), rtol=0, atol=1e-12)


def test_tip_option() -> None:
    ur5 = pinarm.load("ur5", tip="wrist_2_link")
    assert ur5.tip == "wrist_2_link"
    q = np.full(6, 0.3)
    close(ur5.tip_position(q), robot("ur5").frame_position(q, "wrist_2_link"))
    with pytest.raises(UnknownNameError, match="did you mean 'tool0'"):
        pinarm.load("ur5", tip="tool1")
    path_robot = pinarm.load(pinarm.catalog.info("planar_2r").urdf, tip="tip")
    assert path_robot.tip == "tip" and path_robot.tip_position([0.0, 0.0])[0] == pytest.approx(1.8)


def test_robot_from_a_path_takes_the_urdf_robot_name(tmp_path) -> None:
    source = pinarm.catalog.info("planar_2r").urdf.read_text()
    path = tmp_path / "some_file_name.urdf"
    path.write_text(source.replace('<robot name="planar_2r"', '<robot name="my_arm"'))
    assert pinarm.load(path).name == "my_arm"
    assert pinarm.load(str(path)).name == "my_arm"


def test_frame_names() -> None:
    panda = robot("panda_arm")
    names = panda.frame_names
    assert isinstance(names, tuple) and "universe" not in names
    assert {"panda_hand_tcp", "panda_link7", "panda_joint3"} <= set(names)
    for name in names:
        panda.frame_id(name)


def test_configuration_of_a_robot_without_configurations() -> None:
    with pytest.raises(UnknownNameError) as caught:
        robot("ur5").configuration("home")
    assert "Valid names: ." not in str(caught.value)
    assert "no named configurations" in str(caught.value)


def test_package_dirs_errors(tmp_path) -> None:
    with pytest.raises(InputError, match="package_dirs"):
        pinarm.load("ur5", package_dirs=tmp_path / "missing")
    with pytest.raises(InputError, match="package_dirs"):
        pinarm.load("ur5", package_dirs=3)
    extra = pinarm.load("ur5", package_dirs=tmp_path)
    assert extra.info.package_dirs[0] == tmp_path.resolve()


def test_loaded_options_survive_pickling() -> None:
    arm = pickle.loads(pickle.dumps(robot("panda_arm")))
    assert arm.nv == 7 and arm.info.locked_joints == robot("panda_arm").info.locked_joints
    assert arm.visual_model.ngeoms == robot("panda").visual_model.ngeoms


def test_load_argument_errors() -> None:
    with pytest.raises(InputError, match="source"):
        pinarm.load(3)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="max_joints"):
        pinarm.load("ur5", max_joints=0)
    with pytest.raises(InputError, match="max_joints"):
        pinarm.load("ur5", max_joints=True)  # type: ignore[arg-type]


def test_a_robot_without_tip_says_how_to_name_one(tmp_path) -> None:
    bare = pinarm.load(pinarm.catalog.info("planar_2r").urdf)
    with pytest.raises(pinarm.MetadataError, match=r"tip=FRAME"):
        bare.tip_position([0.0, 0.0])


def test_locking_every_joint_is_refused() -> None:
    with pytest.raises(InputError, match="locked_joints") as info:
        pinarm.load("planar_2r", locked_joints=["joint1", "joint2"])
    assert "all 2 joints of planar_2r locked: joint1, joint2" in str(info.value)
    assert pinarm.load("panda", locked_joints=list(FINGERS)).nq == 7


def test_masses_print_as_numbers() -> None:
    masses = robot("panda_arm").masses
    assert masses.dtype == np.float64 and masses.shape == (7,)
    assert "np.float64" not in repr(masses) and "np.float64" not in str(masses.tolist())
