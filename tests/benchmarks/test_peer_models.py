"""benchmarks/peer_models.py: MuJoCo, Drake and RTB models of the Panda and the UR5 agree with
pinarm (RTB on the Panda only with massless fingers), and MuJoCo's Euler is pinarm's."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import close, random_states, robot

from benchmarks import peer_models

pytest.importorskip("mujoco")
pytest.importorskip("pydrake")
pytest.importorskip("roboticstoolbox")


def test_stripped_urdf_has_no_geometry_mimic_or_simulator_tags() -> None:
    text = peer_models.peer_urdf(robot("panda"))
    for tag in ("<visual", "<collision", "<mimic", "<safety_controller", "<transmission"):
        assert tag not in text
    assert peer_models.root_link(text) == "panda_link0"
    assert peer_models.root_link(peer_models.peer_urdf(robot("ur5"))) == "world"
    with pytest.raises(ValueError, match="no link named"):
        peer_models.peer_urdf(robot("panda"), ["panda_thumb"])


@pytest.mark.parametrize("name", peer_models.ROBOTS)
@pytest.mark.parametrize("peer", ["mujoco_arm", "drake_arm"])
def test_mujoco_and_drake_agree_with_pinarm(name: str, peer: str) -> None:
    r = robot(name)
    arm = getattr(peer_models, peer)(r)
    for q, v, a in random_states(r, 3, seed=4):
        close(arm.rnea(q, v, a), r.rnea(q, v, a), 1e-13)
        close(arm.M(q), r.M(q), 1e-13)
        close(arm.g(q), r.g(q), 1e-13)


def test_rtb_agrees_on_the_ur5_and_with_massless_fingers_on_the_panda(tmp_path) -> None:
    ur5 = robot("ur5")
    arm = peer_models.rtb_arm(ur5)
    for q, v, a in random_states(ur5, 2, seed=5):
        close(arm.rnea(q, v, a), ur5.rnea(q, v, a), 1e-13)
    panda = robot("panda")
    (q, v, a), *_ = random_states(panda, 1, seed=5)
    wrong = peer_models.rtb_arm(panda).M(q)
    assert 1e-3 < np.abs(wrong - panda.M(q)).max() / np.abs(panda.M(q)).max() < 0.1
    light = peer_models.massless_robot(panda, peer_models.FINGERS, tmp_path)
    arm = peer_models.rtb_arm(panda, peer_models.FINGERS)
    close(arm.rnea(q, v, a), light.rnea(q, v, a), 1e-13)
    close(arm.M(q), light.M(q), 1e-13)
    close(arm.g(q), light.g(q), 1e-13)


def test_mujoco_euler_steps_are_semi_implicit_euler() -> None:
    import mujoco

    r = robot("panda")
    arm = peer_models.mujoco_arm(r, timestep=1e-3, integrator="Euler")
    q, v = r.neutral() + 0.1, np.zeros(r.nv)
    arm.data.qpos[:], arm.data.qvel[:] = q, v
    for _ in range(50):
        v = v + 1e-3 * r.aba(q, v, np.zeros(r.nu))
        q = q + 1e-3 * v
        mujoco.mj_step(arm.model, arm.data)
    close(arm.data.qpos, q, 1e-12)
    close(arm.data.qvel, v, 1e-12)
