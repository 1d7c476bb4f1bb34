"""notes §20–§22: the tour entry's two routes agree and its errata are real."""

from __future__ import annotations

import math

import numpy as np

from pinarm.examples import planar_2r_computed_torque as example


def rows() -> dict[str, object]:
    return {row.quantity: row for row in example.run().rows}


def test_two_routes_agree() -> None:
    report = example.run()
    assert report.ok, report.checks


def test_values_by_a_third_route_by_hand() -> None:
    """u, M, G and τ written out with math from the notes' §7.3 formulas."""
    L1, L2, m1, m2, g0 = 1.0, 0.8, 2.0, 1.5, 9.81
    t1, t2, w1, w2 = 0.5, 0.2, 0.8, -0.3
    e = (math.sin(1) - t1, 0.5 * math.cos(1) - t2)
    de = (math.cos(1) - w1, -0.5 * math.sin(1) - w2)
    u = (-math.sin(1) + 20 * de[0] + 100 * e[0], -0.5 * math.cos(1) + 20 * de[1] + 100 * e[1])
    c2, s2 = math.cos(t2), math.sin(t2)
    M = np.array(
        [
            [
                (m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c2,
                m2 * L2**2 + m2 * L1 * L2 * c2,
            ],
            [m2 * L2**2 + m2 * L1 * L2 * c2, m2 * L2**2],
        ]
    )
    h = m2 * L1 * L2 * s2
    coriolis = np.array([-h * (2 * w1 + w2) * w2, h * w1**2])
    G = np.array(
        [
            (m1 + m2) * g0 * L1 * math.cos(t1) + m2 * g0 * L2 * math.cos(t1 + t2),
            m2 * g0 * L2 * math.cos(t1 + t2),
        ]
    )
    tau = M @ np.array(u) + coriolis + G
    found = rows()
    assert np.allclose(found["u = θ̈_d + K_v ė + K_p e [rad/s²]"].value, u, rtol=1e-13)
    assert np.allclose(found["M(θ) [kg m²]"].value, M, rtol=1e-13)
    assert np.allclose(found["G(θ) [N m]"].value, G, rtol=1e-13)
    assert np.allclose(found["τ = M u + C θ̇ + G [N m]"].value, tau, rtol=1e-13)
    assert np.allclose(found["C θ̇ [N m]"].value, coriolis, rtol=1e-13)


def test_errata_are_flagged_and_agreements_are_not() -> None:
    verdicts = {q: r.verdict for q, r in rows().items()}
    assert verdicts["u = θ̈_d + K_v ė + K_p e [rad/s²]"] == "erratum"
    assert verdicts["τ = M u + C θ̇ + G [N m]"] == "erratum"
    assert verdicts["C(θ, θ̇), the notes' factorization [N m s]"] == "erratum"
    assert verdicts["M(θ) [kg m²]"] == "agrees"
    assert verdicts["G(θ) [N m]"] == "agrees"
    assert verdicts["θ_d(1) [rad]"] == "agrees"
