"""The Panda and the UR5 in the peer libraries: MuJoCo, Drake and the Robotics Toolbox.

Every peer reads the URDF pinarm loads (example-robot-data's), made readable to all of them
by :func:`peer_urdf`: ``<visual>`` and ``<collision>`` removed (no meshes to resolve, no
contacts), ``<mimic>`` removed (the Panda's second finger follows the first through an
equality constraint in MuJoCo and Drake; Pinocchio, and so pinarm, treats both fingers as
independent joints), and the tags Drake does not know (``safety_controller``, ``transmission``,
``gazebo``) dropped. The URDF's ``<dynamics damping>`` is applied alike: pinarm adds it as a
viscous force element, MuJoCo as ``dof_damping`` (a passive force), Drake as joint damping
(a force element) and the Robotics Toolbox as its links' viscous friction ``B``.

Each ``*_arm(robot)`` returns an object with the same three methods, in pinarm's coordinate
order (joints by name), float64 in and out::

    arm.rnea(q, v, a)   # M a + C v + g + D v [N m], shape (nv,)
    arm.M(q)            # joint-space inertia, shape (nv, nv)
    arm.g(q)            # generalized gravity, shape (nv,)

* :func:`mujoco_arm`: an ``mujoco.MjModel`` compiled from the URDF through ``MjSpec`` with
  ``fusestatic`` off (every URDF link is a body, so frames such as ``panda_hand_tcp`` stay),
  constraints disabled (joint limits, the mimic equality: pinarm's simulator does not enforce
  limits either), implicit Euler damping disabled (``mjDSBL_EULERDAMP``: MuJoCo's Euler is then
  the semi-implicit Euler of ``pinarm.sim``), one motor (gear 1, no control limits) per joint
  so that ``ctrl`` is the joint torque, and gravity set to the robot's. ``rnea`` is
  ``mj_inverse``'s ``qfrc_inverse`` (M a + bias − passive), ``M`` is ``mj_fullM`` after
  ``mj_crb``, ``g`` is ``qfrc_bias`` at v = 0. ``timestep`` and ``integrator`` are arguments
  (for simulations: ``arm.model``/``arm.data`` are ready for ``mj_step`` and
  ``mujoco.rollout``).
* :func:`drake_arm`: a continuous ``MultibodyPlant`` with the URDF's root link welded to the
  world (the Panda's ``panda_link0``; the UR5's URDF already has a ``world`` link), gravity set
  to the robot's; ``rnea`` is ``CalcInverseDynamics`` with the force elements' contribution
  (gravity and joint damping, ``CalcForceElementsContribution``) on the right-hand side.
* :func:`rtb_arm`: a Robotics Toolbox ``Robot`` from ``URDFRobot.URDF_read`` with each joint's
  ``B`` set to the URDF damping. RTB's ``rne``/``inertia``/``gravload`` mishandle joints below
  fixed links when the tree branches (the Panda's hand carries two sibling fingers) and are off
  by 1–3 % there; ``massless=`` gives links zero mass and inertia in the URDF (for pinarm too:
  load it with ``pinarm.load(path)``), with which the Panda agrees to rounding.

The peers are imported inside these functions (they are the ``bench`` extra); a missing one
raises ImportError.
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import pinarm

ROBOTS = ("panda", "ur5")
"""The arms every peer loads from the same URDF."""
FINGERS = ("panda_leftfinger", "panda_rightfinger")
"""The Panda's finger links: sibling branches below the fixed hand."""
_UNSUPPORTED = ("safety_controller", "transmission", "gazebo")


def peer_urdf(robot: pinarm.Robot, massless: Iterable[str] = ()) -> str:
    """The robot's URDF text without geometry, mimic tags and simulator-specific tags.

    Args:
        robot: a robot loaded from a URDF (``robot.info.urdf``).
        massless: names of links whose mass and rotational inertia are set to zero.
    """
    root = ET.parse(robot.info.urdf).getroot()
    massless = set(massless)
    for parent in root.iter():
        for child in list(parent):
            if child.tag in _UNSUPPORTED or (parent.tag == "joint" and child.tag == "mimic"):
                parent.remove(child)
    links = {link.get("name"): link for link in root.iter("link")}
    unknown = massless - set(links)
    if unknown:
        raise ValueError(f"{robot.name}: no link named {sorted(unknown)}")
    for name, link in links.items():
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
        inertial = link.find("inertial")
        if name in massless and inertial is not None:
            inertial.find("mass").set("value", "0")
            inertia = inertial.find("inertia")
            for key in inertia.attrib:
                inertia.set(key, "0")
    return ET.tostring(root, encoding="unicode")


def root_link(urdf_text: str) -> str:
    """The link that is no joint's child."""
    root = ET.fromstring(urdf_text)
    children = {j.find("child").get("link") for j in root.iter("joint")}
    (name,) = [link.get("name") for link in root.iter("link") if link.get("name") not in children]
    return name


def massless_robot(robot: pinarm.Robot, links: Iterable[str], folder: Path) -> pinarm.Robot:
    """pinarm's robot from :func:`peer_urdf` with ``links`` massless (URDF written in folder)."""
    path = Path(folder) / f"{robot.name}_massless.urdf"
    path.write_text(peer_urdf(robot, links), encoding="utf-8")
    return pinarm.load(path, gravity=robot.gravity)


# ------------------------------------------------------------------------------ MuJoCo
@dataclass
class MujocoArm:
    """A MuJoCo model of a pinarm robot; ``qpos``/``dof``: MuJoCo's index of each coordinate."""

    model: Any
    data: Any
    qpos: np.ndarray
    dof: np.ndarray
    same_order: bool

    def _set(self, q: np.ndarray, v: np.ndarray) -> None:
        d = self.data
        if self.same_order:
            d.qpos[:] = q
            d.qvel[:] = v
        else:
            d.qpos[self.qpos] = q
            d.qvel[self.dof] = v

    def _out(self, x: np.ndarray) -> np.ndarray:
        return x.copy() if self.same_order else x[self.dof]

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        import mujoco

        self._set(q, v)
        if self.same_order:
            self.data.qacc[:] = a
        else:
            self.data.qacc[self.dof] = a
        mujoco.mj_inverse(self.model, self.data)
        return self._out(self.data.qfrc_inverse)

    def M(self, q: np.ndarray) -> np.ndarray:
        import mujoco

        self._set(q, np.zeros_like(q))
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_crb(self.model, self.data)
        full = np.empty((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, full)
        return full if self.same_order else full[np.ix_(self.dof, self.dof)]

    def g(self, q: np.ndarray) -> np.ndarray:
        import mujoco

        self._set(q, np.zeros_like(q))
        self.data.qacc[:] = 0.0
        mujoco.mj_inverse(self.model, self.data)
        return self._out(self.data.qfrc_bias)


def mujoco_arm(robot: pinarm.Robot, timestep: float = 1e-3, integrator: str = "Euler") -> MujocoArm:
    """The robot in MuJoCo (see the module docstring); ``integrator``: ``mjtIntegrator`` name
    without its prefix (``"Euler"``, ``"RK4"``, ``"implicit"``, ``"implicitfast"``)."""
    import mujoco

    root = ET.fromstring(peer_urdf(robot))
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true")
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    for name in robot.joint_names:
        motor = spec.add_actuator()
        motor.name = f"{name}_motor"
        motor.target = name
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.set_to_motor()
        motor.ctrllimited = 0
    model = spec.compile()
    disable = mujoco.mjtDisableBit
    model.opt.disableflags |= disable.mjDSBL_CONSTRAINT | disable.mjDSBL_EULERDAMP
    model.opt.gravity[:] = robot.gravity
    model.opt.timestep = timestep
    model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    qpos = np.array([model.joint(n).qposadr[0] for n in robot.joint_names])
    dof = np.array([model.joint(n).dofadr[0] for n in robot.joint_names])
    if model.nq != robot.nq or model.nv != robot.nv:
        raise ValueError(f"{robot.name}: MuJoCo has nq={model.nq}, nv={model.nv}")
    same = bool((qpos == np.arange(robot.nq)).all() and (dof == np.arange(robot.nv)).all())
    return MujocoArm(model, mujoco.MjData(model), qpos, dof, same)


# ------------------------------------------------------------------------------- Drake
@dataclass
class DrakeArm:
    """A Drake MultibodyPlant of a pinarm robot; ``qpos``/``dof``: Drake's indices."""

    plant: Any
    context: Any
    forces: Any
    qpos: np.ndarray
    dof: np.ndarray

    def _set(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        x = np.zeros(self.plant.num_positions())
        x[self.qpos] = q
        self.plant.SetPositions(self.context, x)
        w = np.zeros(self.plant.num_velocities())
        if v is not None:
            w[self.dof] = v
        self.plant.SetVelocities(self.context, w)

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        self._set(q, v)
        vd = np.zeros(self.plant.num_velocities())
        vd[self.dof] = a
        self.plant.CalcForceElementsContribution(self.context, self.forces)
        return self.plant.CalcInverseDynamics(self.context, vd, self.forces)[self.dof]

    def M(self, q: np.ndarray) -> np.ndarray:
        self._set(q)
        return self.plant.CalcMassMatrix(self.context)[np.ix_(self.dof, self.dof)]

    def g(self, q: np.ndarray) -> np.ndarray:
        self._set(q)
        return -self.plant.CalcGravityGeneralizedForces(self.context)[self.dof]


def drake_arm(robot: pinarm.Robot) -> DrakeArm:
    """The robot in Drake (see the module docstring)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import MultibodyForces

    text = peer_urdf(robot)
    plant = MultibodyPlant(time_step=0.0)
    Parser(plant).AddModelsFromString(text, "urdf")
    base = root_link(text)
    if base != "world":
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(base))
    plant.mutable_gravity_field().set_gravity_vector(robot.gravity)
    plant.Finalize()
    if plant.num_positions() != robot.nq or plant.num_velocities() != robot.nv:
        raise ValueError(
            f"{robot.name}: Drake has nq={plant.num_positions()}, nv={plant.num_velocities()}"
        )
    joints = [plant.GetJointByName(n) for n in robot.joint_names]
    qpos = np.array([j.position_start() for j in joints])
    dof = np.array([j.velocity_start() for j in joints])
    return DrakeArm(plant, plant.CreateDefaultContext(), MultibodyForces(plant), qpos, dof)


# ------------------------------------------------------------------ Robotics Toolbox
@dataclass
class RtbArm:
    """A Robotics Toolbox ``Robot`` of a pinarm robot (same joint order, checked by name)."""

    robot: Any

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return self.robot.rne(q, v, a)

    def M(self, q: np.ndarray) -> np.ndarray:
        return self.robot.inertia(q)

    def g(self, q: np.ndarray) -> np.ndarray:
        return self.robot.gravload(q)


def rtb_arm(robot: pinarm.Robot, massless: Iterable[str] = ()) -> RtbArm:
    """The robot in the Robotics Toolbox, ``massless`` links with zero mass and inertia."""
    import roboticstoolbox as rtb
    from roboticstoolbox.models.URDF import URDFRobot

    text = peer_urdf(robot, massless)
    joints = {j.get("name"): j for j in ET.fromstring(text).iter("joint")}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{robot.name}.urdf"
        path.write_text(text, encoding="utf-8")
        links, name, _ = URDFRobot.URDF_read(path)
    arm = rtb.Robot(links, name=name)
    arm.gravity = robot.gravity
    moving = [link for link in arm.links if link.isjoint]
    children = [joints[n].find("child").get("link") for n in robot.joint_names]
    if [link.name for link in moving] != children:
        raise ValueError(
            f"{robot.name}: RTB's joint links {[link.name for link in moving]} are not the "
            f"child links of pinarm's joints {children}"
        )
    for link, joint in zip(moving, robot.joint_names, strict=True):
        dynamics = joints[joint].find("dynamics")
        link.B = 0.0 if dynamics is None else float(dynamics.get("damping", 0.0))
    return RtbArm(arm)
