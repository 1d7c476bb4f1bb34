"""pinarm.symbolic.poe: MLS Proposition 4.3 (product of exponentials) against Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import BUNDLED, close
from scipy.linalg import expm

import pinarm
from pinarm.symbolic.poe import (
    adjoint,
    bracket,
    hat,
    inverse,
    poe_mass_matrix,
    poe_model,
    twist_exp,
)

ROBOTS = (*BUNDLED, "ur5", "panda")


def twist_hat(xi):
    out = np.zeros((4, 4))
    out[:3, :3] = hat(xi[3:])
    out[:3, 3] = xi[:3]
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_poe_mass_matrix_and_coriolis_equal_pinocchio(name):
    robot = pinarm.load(name)
    model, data = robot.model, robot.model.createData()
    poe = poe_model(robot)
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        crba = pin.crba(model, data, q)
        crba = np.triu(crba) + np.triu(crba, 1).T
        close(poe.M(q), crba)
        close(poe.C(q, v), pin.computeCoriolisMatrix(model, data, q, v))
    close(poe_mass_matrix(robot, q), robot.M(q))


def test_elbow_and_scara_twists_are_the_printed_ones():
    p = pinarm.load("elbow_3r").parameters
    l0, l1 = p["l0"], p["l1"]
    twists = poe_model(pinarm.load("elbow_3r")).twists  # MLS Example 4.3
    close(twists[0], [0, 0, 0, 0, 0, 1])
    close(twists[1], [0, -l0, 0, -1, 0, 0])
    close(twists[2], [0, -l0, l1, -1, 0, 0])
    p = pinarm.load("scara").parameters
    twists = poe_model(pinarm.load("scara")).twists  # MLS Example 4.4
    close(twists[0], [0, 0, 0, 0, 0, 1])
    close(twists[1], [p["l1"], 0, 0, 0, 0, 1])
    close(twists[2], [p["l1"] + p["l2"], 0, 0, 0, 0, 1])
    close(twists[3], [0, 0, 1, 0, 0, 0])


def test_link_frames_and_inertias_of_the_elbow():
    p = pinarm.load("elbow_3r").parameters
    poe = poe_model(pinarm.load("elbow_3r"))
    # link frames at the centres of mass, aligned with the base at θ = 0 (robots.toml's note)
    origins = [(0, 0, p["r0"]), (0, p["r1"], p["l0"]), (0, p["l1"] + p["r2"], p["l0"])]
    for i, origin in enumerate(origins):
        close(poe.link_frames[i][:3, :3], np.eye(3))
        close(poe.link_frames[i][:3, 3], origin)
        close(np.diag(poe.link_inertias[i])[:3], [p[f"m{i + 1}"]] * 3)
        close(np.diag(poe.link_inertias[i])[3:], [p[f"I{a}{i + 1}"] for a in "xyz"])
    # ℳ' of eq. (4.28) for a frame translated by p: [[m I, −m p̂], [m p̂, 𝓘 − m p̂²]]
    Mp = poe.transformed_inertias[1]
    m, c = p["m2"], np.array(origins[1])
    close(Mp[:3, 3:], -m * hat(c))
    close(Mp[3:, 3:], np.diag([p["Ix2"], p["Iy2"], p["Iz2"]]) - m * hat(c) @ hat(c))


def test_se3_helpers_against_matrix_formulas():
    rng = np.random.default_rng(11)
    for _ in range(5):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        xi = np.concatenate((rng.normal(size=3), w))
        theta = rng.uniform(-3, 3)
        g = twist_exp(xi, theta)
        close(g, expm(twist_hat(xi) * theta))
        prismatic = np.concatenate((rng.normal(size=3), np.zeros(3)))
        close(twist_exp(prismatic, theta), expm(twist_hat(prismatic) * theta))
        close(inverse(g) @ g, np.eye(4))
        eta = rng.normal(size=6)
        moved = g @ twist_hat(eta) @ inverse(g)  # Ad_g η = (g η̂ g⁻¹)^∨
        close(
            adjoint(g) @ eta,
            np.concatenate((moved[:3, 3], [moved[2, 1], moved[0, 2], moved[1, 0]])),
        )
        commutator = twist_hat(xi) @ twist_hat(eta) - twist_hat(eta) @ twist_hat(xi)
        expected = np.concatenate(
            (commutator[:3, 3], [commutator[2, 1], commutator[0, 2], commutator[1, 0]])
        )
        close(bracket(xi, eta), expected)  # eq. (4.26)
