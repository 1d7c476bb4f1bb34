"""Holonomic constraints h(q) = 0 and their parameterizations: MLS §6.1–§6.3, the slot.

A constraint gives, at a state (q, v),

- ``value(q)``: h(q) [m for the slot], shape (k,);
- ``gradient(q)``: ∂h/∂q, shape (k, nv), whose rows are MLS's ∇h_j (eq. (4.58): the joint-space
  directions of the normal force, τ_N = Σ λ_j ∇h_j = gradientᵀ λ);
- ``gradient_dot_v(q, v)``: d/dt(∂h/∂q) q̇, shape (k,), so that
  ḧ = ∂h/∂q q̈ + d/dt(∂h/∂q) q̇ (the acceleration-level constraint of a constrained simulation).

The slot of MLS §6.3 is a line in the xy-plane through the point (l, 0) at the angle α to the x
axis, with normal n = (sin α, −cos α): h(θ) = (p(θ) − (l, 0)) · n, where p is the tip position.
Along it, s is the signed distance from (l, 0), x(s) = l + s cos α, y(s) = s sin α, and
θ = f(s) solves the inverse kinematics of a two-link planar arm (MLS's printed f(s), elbow
down); J = ∂f/∂s and J̇ = d/dt J = f''(s) ṡ.

Errata of the printed formulas (pinarm uses the corrected ones; :func:`printed_jacobian` keeps
the printed J for comparison):

- J, first entry: the printed square root is √(1 − (s² + 2ls cos α + l² + l1² − l2²) /
  (4 l1² (s² + 2ls cos α + l²))); the numerator is the square of that sum (it is 1 − u², u the
  argument of the cos⁻¹ in θ1(s)).
- the controller's last term is written λ n; n is the normal in the plane (2-D, workspace), the
  joint-space direction is ∇h(θ) = J_pᵀ n (eq. (4.63)).
- θ1(s) prints tan⁻¹(s sin α / (l + s cos α)): the angle of the target point, which is
  atan2(y, x) (they agree where x = l + s cos α > 0).
- θ2(s) = π + cos⁻¹(…) lies in (π, 2π); it is the same angle as cos⁻¹(…) − π (elbow joint
  negative): pinarm returns it as printed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError, SingularityError, UnreachableError
from pinarm.robot import Robot
from pinarm.validation import describe, frozen, scalar, vector

__all__ = [
    "HolonomicConstraint",
    "ReducedDynamics",
    "Slot",
    "SlotPoint",
    "printed_gradient",
    "printed_h",
    "printed_jacobian",
    "reduced_dynamics",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class HolonomicConstraint(Protocol):
    """k independent constraints h(q) = 0 on a robot with nv velocity coordinates."""

    dim: int

    def value(self, q: np.ndarray) -> NDArray[np.float64]:
        """h(q) [m for the slot], shape (k,)."""

    def gradient(self, q: np.ndarray) -> NDArray[np.float64]:
        """G(q) = ∂h/∂q, shape (k, nv)."""

    def gradient_dot_v(self, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """Ġ(q, v) v, the velocity product of ḧ = G a + Ġ v, shape (k,)."""

    def evaluate(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(value, gradient, gradient_dot_v) at once, shapes (k,), (k, nv), (k,)."""
        ...


@dataclass(frozen=True)
class SlotPoint:
    """The configuration of the arm at a point s of the slot, and its derivatives along s.

    Attributes:
        s: position along the slot [m].
        q: θ = f(s) [rad], shape (2,).
        J: ∂f/∂s [rad/m], shape (2,).
        d2f: ∂²f/∂s² [rad/m²], shape (2,) (J̇ = d2f · ṡ).
    """

    s: float
    q: np.ndarray
    J: np.ndarray
    d2f: np.ndarray


class Slot:
    """The slot of MLS §6.3: the tip of a planar two-link arm held on a line.

    Args:
        robot: a planar 2R arm in the xy-plane (nv = 2, joints about +z) whose parameters give
            the link lengths (``l1``, ``l2`` or ``L1``, ``L2``), e.g. ``planar_2r``.
        point: a point of the line, (l, 0) in MLS [m], shape (2,).
        angle: α, the line's angle to the x axis [rad].
        elbow: ``"down"`` (MLS's printed solution, θ1 = φ + β, θ2 = π + γ) or ``"up"``.

    Attributes:
        normal: n = (sin α, −cos α), shape (2,).
        direction: t = (cos α, sin α), shape (2,) (s grows along it).
        l1, l2: link lengths [m].
    """

    dim = 1

    def __init__(
        self,
        robot: Robot,
        point: ArrayLike = (1.2, 0.0),
        angle: float = math.pi / 3,
        elbow: str = "down",
    ) -> None:
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
        p = robot.parameters
        l1, l2 = p.get("l1", p.get("L1")), p.get("l2", p.get("L2"))
        if robot.nv != 2 or robot.nq != 2 or l1 is None or l2 is None:
            raise InputError(
                "robot",
                "a planar two-link arm (nq = nv = 2, parameters l1, l2)",
                f"{robot.name} with nq = {robot.nq}, nv = {robot.nv}, parameters {sorted(p)}",
            )
        if elbow not in ("down", "up"):
            raise InputError("elbow", "'down' or 'up'", repr(elbow))
        self.robot = robot
        self.l1, self.l2 = float(l1), float(l2)
        self.point = frozen(vector(point, 2, "point"))
        self.angle = scalar(angle, "angle")
        self.elbow = elbow
        ca, sa = math.cos(self.angle), math.sin(self.angle)
        self.normal = frozen([sa, -ca])
        self.direction = frozen([ca, sa])
        self._model, self._data = robot.model, robot.data
        self._fid = robot.frame_id(None)
        self._zero = np.zeros(2)

    def __repr__(self) -> str:
        return (
            f"Slot({self.robot.name!r}, point={self.point.tolist()}, "
            f"angle={self.angle:.6g} rad, elbow={self.elbow!r})"
        )

    # -------------------------------------------------------------------- kinematics
    def _tip(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(p_xy, J_xy) of the tip, shapes (2,), (2, 2), with one forward-kinematics pass."""
        model, data, fid = self._model, self._data, self._fid
        pin.computeJointJacobians(model, data, q)
        placement = pin.updateFramePlacement(model, data, fid)
        J = pin.getFrameJacobian(model, data, fid, _LWA)[:2]
        return placement.translation[:2], J

    def _bias(self, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """J̇_xy v of the tip [m/s²], shape (2,)."""
        model, data, fid = self._model, self._data, self._fid
        pin.forwardKinematics(model, data, q, v, self._zero)
        return pin.getFrameClassicalAcceleration(model, data, fid, _LWA).linear[:2]

    # ------------------------------------------------------------------- constraint
    def value(self, q: ArrayLike) -> NDArray[np.float64]:
        """h(q) = (p(q) − point) · n [m], shape (1,)."""
        q = vector(q, 2, "q")
        p = self.robot.frame_position(q)[:2]
        return np.array([(p - self.point) @ self.normal])

    def gradient(self, q: ArrayLike) -> NDArray[np.float64]:
        """∂h/∂q = nᵀ J_p(q) [m/rad], shape (1, 2): its row is MLS's ∇h(θ)."""
        q = vector(q, 2, "q")
        _, J = self._tip(q)
        return (self.normal @ J)[None, :]

    def gradient_dot_v(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """d/dt(∂h/∂q) q̇ = n · (J̇_p q̇) [m/s²], shape (1,)."""
        q = vector(q, 2, "q")
        v = vector(v, 2, "v")
        return np.array([self.normal @ self._bias(q, v)])

    def evaluate(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(h, ∂h/∂q, d/dt(∂h/∂q) q̇), shapes (1,), (1, 2), (1,), at a trusted (q, v).

        Two kinematics passes; q and v are not checked (the simulator's hot path).
        """
        p, J = self._tip(q)
        n = self.normal
        bias = self._bias(q, v)
        return np.array([(p - self.point) @ n]), (n @ J)[None, :], np.array([n @ bias])

    # --------------------------------------------------------- slot coordinate s
    def coordinate(self, q: ArrayLike) -> float:
        """s = (p(q) − point) · t [m]: the tip's position along the slot."""
        q = vector(q, 2, "q")
        return float((self.robot.frame_position(q)[:2] - self.point) @ self.direction)

    def coordinate_rate(self, q: ArrayLike, v: ArrayLike) -> float:
        """ṡ = t · J_p(q) q̇ [m/s]."""
        q = vector(q, 2, "q")
        v = vector(v, 2, "v")
        _, J = self._tip(q)
        return float(self.direction @ (J @ v))

    def position(self, s: float) -> NDArray[np.float64]:
        """(x(s), y(s)) = point + s t [m], shape (2,)."""
        return self.point + scalar(s, "s") * self.direction

    def _distance(self, s: float) -> tuple[float, float, float]:
        """(x, y, R) of the slot point s; UnreachableError outside the arm's annulus."""
        x, y = self.point + s * self.direction
        R = math.hypot(x, y)
        lo, hi = abs(self.l1 - self.l2), self.l1 + self.l2
        if not lo <= R <= hi:
            raise UnreachableError("s", s, R, (lo, hi))
        return x, y, R

    # ------------------------------------------------------ parameterization f(s)
    def f(self, s: float) -> NDArray[np.float64]:
        """θ = f(s) [rad], shape (2,): MLS's printed inverse kinematics (elbow down).

        θ1 = atan2(y, x) ± cos⁻¹((R² + l1² − l2²) / (2 l1 R)), θ2 = π ± cos⁻¹((l1² + l2² − R²) /
        (2 l1 l2)), R² = x² + y² = s² + 2 l s cos α + l² (with l the point's distance from the
        base along x for MLS's point (l, 0)); + for elbow down, − for elbow up.

        Raises:
            UnreachableError: the slot point s is out of reach.
        """
        s = scalar(s, "s")
        x, y, R = self._distance(s)
        l1, l2 = self.l1, self.l2
        beta = math.acos(_clip((R * R + l1 * l1 - l2 * l2) / (2.0 * l1 * R)))
        gamma = math.acos(_clip((l1 * l1 + l2 * l2 - R * R) / (2.0 * l1 * l2)))
        phi = math.atan2(y, x)
        if self.elbow == "down":
            return np.array([phi + beta, math.pi + gamma])
        return np.array([phi - beta, math.pi - gamma])

    def jacobian(self, s: float) -> NDArray[np.float64]:
        """J = ∂f/∂s [rad/m], shape (2,): MLS's J with the square restored (module docstring).

        Raises:
            UnreachableError: out of reach.
            SingularityError: at the edge of the annulus (arm stretched or folded), where J is
                infinite.
        """
        s = scalar(s, "s")
        x, y, R = self._distance(s)
        return self._jacobian(s, x, y, R)

    def _jacobian(self, s: float, x: float, y: float, R: float) -> NDArray[np.float64]:
        l1, l2 = self.l1, self.l2
        ca, sa = self.direction
        R2 = R * R
        # With point (px, py): R² = |point + s t|², dR²/ds = 2 (point·t + s).
        half_dR2 = float(self.point @ self.direction) + s
        u = (R2 + l1 * l1 - l2 * l2) / (2.0 * l1 * R)
        w = (l1 * l1 + l2 * l2 - R2) / (2.0 * l1 * l2)
        root_u = 1.0 - u * u
        root_w = 1.0 - w * w
        if not (root_u > 1e-14 and root_w > 1e-14):
            raise SingularityError(
                "∂f/∂s",
                f"at s = {s:.6g} the slot point is at the edge of the reach "
                f"(R = {R:.6g} m), where the arm is stretched or folded",
                s,
            )
        # d/ds atan2(y, x) = (x dy − y dx) / R², (dx, dy) = t.
        dphi = (x * sa - y * ca) / R2
        du = half_dR2 * (R2 - l1 * l1 + l2 * l2) / (2.0 * l1 * R2 * R)
        dbeta = -du / math.sqrt(root_u)
        dgamma = (half_dR2 / (l1 * l2)) / math.sqrt(root_w)
        if self.elbow == "down":
            return np.array([dphi + dbeta, dgamma])
        return np.array([dphi - dbeta, -dgamma])

    def at(self, s: float) -> SlotPoint:
        """θ = f(s), J = ∂f/∂s and ∂²f/∂s² at s.

        ∂²f/∂s² comes from differentiating J_p(f(s)) f'(s) = t once more along s:
        J_p f'' + (J̇_p f')|_(q̇ = f') = 0, so f'' = −J_p⁻¹ (bias acceleration at q̇ = f').
        """
        q = self.f(s)
        x, y, R = self._distance(float(s))
        J = self._jacobian(float(s), x, y, R)
        _, Jp = self._tip(q)
        bias = self._bias(q, J)
        d2f = -np.linalg.solve(Jp, bias)
        return SlotPoint(float(s), q, J, d2f)

    def jacobian_dot(self, s: float, sdot: float) -> NDArray[np.float64]:
        """J̇ = d/dt (∂f/∂s) = ∂²f/∂s² ṡ [rad/(m s)], shape (2,)."""
        return self.at(s).d2f * scalar(sdot, "sdot")

    def state(self, s: float, sdot: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) = (f(s), J(s) ṡ): a state on the slot moving along it at ṡ [m/s]."""
        point = self.at(s)
        return point.q, point.J * scalar(sdot, "sdot")


def _clip(x: float) -> float:
    return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)


def printed_jacobian(slot: Slot, s: float) -> NDArray[np.float64]:
    """MLS §6.3's J(s) exactly as printed (its first entry lacks a square; for comparison).

    Written for MLS's point (l, 0) and elbow down; ``slot.point`` must lie on the x axis.
    """
    if slot.point[1] != 0.0 or slot.elbow != "down":
        raise InputError("slot", "a slot through (l, 0) with elbow 'down'", repr(slot))
    s = scalar(s, "s")
    l0, l1, l2 = float(slot.point[0]), slot.l1, slot.l2
    ca, sa = math.cos(slot.angle), math.sin(slot.angle)
    R2 = s * s + 2 * l0 * s * ca + l0 * l0
    first = -(s + l0 * ca) * (R2 - l1 * l1 + l2 * l2) / (
        2 * l1 * R2**1.5 * math.sqrt(1 - (R2 + l1 * l1 - l2 * l2) / (4 * l1 * l1 * R2))
    ) + l0 * sa / (s * s + l0 * l0 + 2 * l0 * s * ca)
    second = 2 * (s + l0 * ca) / math.sqrt(4 * l1 * l1 * l2 * l2 - (R2 - l1 * l1 - l2 * l2) ** 2)
    return np.array([first, second])


def printed_h(slot: Slot, q: ArrayLike) -> float:
    """MLS's closed form h(θ) = −l1 sin(θ1 − α) − l2 sin(θ1 + θ2 − α) − l sin α [m]."""
    q = vector(q, 2, "q")
    l0, a = float(slot.point[0]), slot.angle
    return (
        -slot.l1 * math.sin(q[0] - a) - slot.l2 * math.sin(q[0] + q[1] - a) - l0 * math.sin(a)
    ) + slot.point[1] * math.cos(a)


def printed_gradient(slot: Slot, q: ArrayLike) -> NDArray[np.float64]:
    """MLS's ∇h(θ) = (−l1 cos(θ1 − α) − l2 cos(θ12 − α), −l2 cos(θ12 − α)) [m/rad]."""
    q = vector(q, 2, "q")
    a = slot.angle
    c12 = math.cos(q[0] + q[1] - a)
    return np.array([-slot.l1 * math.cos(q[0] - a) - slot.l2 * c12, -slot.l2 * c12])


@dataclass(frozen=True)
class ReducedDynamics:
    """MLS eq. (4.61)–(4.62) for the slot: M̃ s̈ + C̃ ṡ + Ñ = F = Jᵀ τ, at one (s, ṡ).

    Attributes:
        M: M̃ = Jᵀ M(f(s)) J [kg].
        C: C̃ = Jᵀ (C(f(s), J ṡ) J + M(f(s)) J̇) [kg/s].
        N: Ñ = Jᵀ N(f(s), J ṡ) [N] (gravity and force elements).
        J: ∂f/∂s [rad/m], shape (2,) (F = J · τ).
        q: f(s) [rad], shape (2,); v: J ṡ [rad/s], shape (2,).
    """

    M: float
    C: float
    N: float
    J: np.ndarray
    q: np.ndarray
    v: np.ndarray

    def acceleration(self, sdot: float, tau: np.ndarray) -> float:
        """s̈ = (Jᵀ τ − C̃ ṡ − Ñ) / M̃ [m/s²]."""
        return (float(self.J @ tau) - self.C * sdot - self.N) / self.M


def reduced_dynamics(robot: Robot, slot: Slot, s: float, sdot: float) -> ReducedDynamics:
    """The projected equation of motion (4.62) of ``robot`` held in ``slot`` at (s, ṡ).

    ``robot`` supplies M, C and N (it may differ from ``slot.robot``, e.g. a plant with a model
    error); ``slot`` supplies f, J and J̇.
    """
    point = slot.at(s)
    sdot = scalar(sdot, "sdot")
    q, J = point.q, point.J
    v = J * sdot
    Jdot = point.d2f * sdot
    M = robot.M(q)
    C = robot.C(q, v)
    N = robot.nle(q, v) - C @ v
    return ReducedDynamics(float(J @ M @ J), float(J @ (C @ J + M @ Jdot)), float(J @ N), J, q, v)
