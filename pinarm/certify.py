"""Certify a loaded robot's dynamics: the properties every rigid-body model must have.

:func:`certify` evaluates, at random states of a loaded :class:`~pinarm.robot.Robot`
(MLS ch. 4, §2–§3):
- M(q) symmetric positive definite (Lemma 4.1 / eq. (4.19));
- Ṁ − 2C skew-symmetric (Lemma 4.2), with Ṁ obtained independently of C, from the derivatives
  of the recursive Newton–Euler algorithm: Ṁ a = ∂(M(q) a)/∂q · v;
- Ṁ = C + Cᵀ against central finite differences of M along q ⊕ h v;
- C(q, v) v = rnea(q, v, 0) − rnea(q, 0, 0) (Pinocchio's RNEA without force elements);
- rnea(q, v, a) = M a + C v + g + f_e (eq. (4.24) plus the force elements);
- g + K x = ∂V/∂q against central finite differences of the potential energy;
- the power balance d(T + V)/dt = vᵀ(M a + ½ Ṁ v + ∂V/∂q) = −vᵀ f_dissipative for the passive
  acceleration a = aba(q, v, 0);
- the energy balance E(t) − E(0) + ∫ P_dissipated dt = 0 along a passive simulation
  (:func:`pinarm.sim.simulate`, fixed-step RK4).

Each property reports the worst residual found, its tolerance and whether it passed.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from rich.markup import escape
from rich.table import Table

from pinarm.errors import InputError, PinarmError, SingularityError
from pinarm.robot import Robot
from pinarm.validation import describe, scalar

__all__ = [
    "FD_TOLERANCE",
    "IDENTITY_TOLERANCE",
    "PD_TOLERANCE",
    "SIM_TOLERANCE",
    "SIM_TOLERANCE_COULOMB",
    "SKEW_TOLERANCE",
    "Certificate",
    "Property",
    "certify",
]

#: Ṁ − 2C skew: ‖N + Nᵀ‖ relative to ‖M‖·‖v‖.
SKEW_TOLERANCE = 1e-9
#: Exact identities (rnea = M a + C v + g + f_e, ...), relative to the size of their terms.
IDENTITY_TOLERANCE = 1e-10
#: Central finite differences, relative.
FD_TOLERANCE = 1e-5
#: M positive definite: λ_min(M) > this times the largest λ_max(M) seen.
PD_TOLERANCE = 1e-12
#: Passive simulation: |E(t) − E(0) + ∫ P dt| relative to the energy exchanged (RK4, dt = 1e-3).
SIM_TOLERANCE = 1e-6
#: Same, when Coulomb friction (a discontinuous force that RK4 integrates to first order) acts.
SIM_TOLERANCE_COULOMB = 5e-2

_TINY = 1e-300


def _fmt(x: float | None) -> str:
    if x is None:
        return "—"
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return f"{x:.3g}"


@dataclass(frozen=True)
class Property:
    """One certified property of a robot's dynamics.

    Attributes:
        name: what is checked.
        residual: the worst value found over the states (relative residual, or for
            ``M positive definite`` the smallest eigenvalue of M).
        tolerance: the bound it is judged against.
        passed: ``residual <= tolerance`` (``residual > tolerance`` when ``sense`` is ``">"``).
        detail: how it was measured and where the worst value occurred.
        sense: ``"<="`` or ``">"``.
    """

    name: str
    residual: float
    tolerance: float
    passed: bool
    detail: str = ""
    sense: str = "<="

    def to_json(self) -> dict[str, Any]:
        """The property as plain JSON types."""
        return {
            "name": self.name,
            "residual": self.residual if math.isfinite(self.residual) else str(self.residual),
            "tolerance": self.tolerance,
            "sense": self.sense,
            "passed": self.passed,
            "detail": self.detail,
        }


@dataclass(frozen=True)
class Certificate:
    """The result of :func:`certify`.

    Attributes:
        robot: the robot's name.
        n_states: random states evaluated.
        seed: their seed.
        properties: the properties, each with its worst residual and tolerance.
    """

    robot: str
    n_states: int
    seed: int
    properties: tuple[Property, ...]

    @property
    def ok(self) -> bool:
        """Every property that ran passed."""
        return all(p.passed for p in self.properties)

    @property
    def failed(self) -> tuple[Property, ...]:
        """The properties that failed."""
        return tuple(p for p in self.properties if not p.passed)

    def to_json(self) -> dict[str, Any]:
        """The certificate as plain JSON types."""
        return {
            "robot": self.robot,
            "ok": self.ok,
            "n_states": self.n_states,
            "seed": self.seed,
            "properties": [p.to_json() for p in self.properties],
        }

    def table(self) -> Table:
        """The properties as a rich table (property, worst, tolerance, verdict, detail)."""
        table = Table(title=escape(f"Dynamics certificate: {self.robot}"))
        table.add_column("property")
        table.add_column("worst", justify="right", no_wrap=True)
        table.add_column("bound", justify="right", no_wrap=True)
        table.add_column("verdict", no_wrap=True)
        table.add_column("detail")
        for p in self.properties:
            if p.passed:
                verdict, style = "passed", "green"
            else:
                verdict, style = "FAILED", "bold red"
            bound = f"{p.sense} {p.tolerance:.3g}"
            table.add_row(
                escape(p.name), _fmt(p.residual), bound, verdict, escape(p.detail), style=style
            )
        passed = sum(p.passed for p in self.properties)
        table.caption = (
            f"{passed}/{len(self.properties)} properties passed at {self.n_states} random "
            f"states (seed {self.seed})"
        )
        return table


class _Worst:
    """Running maximum of a residual, with the state index where it occurred."""

    def __init__(self) -> None:
        self.value = 0.0
        self.at = -1

    def update(self, value: float, state: int) -> None:
        if not value <= self.value:  # NaN counts as worst
            self.value = value if not math.isnan(value) else math.inf
            self.at = state


def _rel(residual: float, scale: float) -> float:
    return residual / max(scale, _TINY) if residual else 0.0


def _norm(x: np.ndarray) -> float:
    return float(np.linalg.norm(x))


def _mdot_from_rnea_derivatives(model: pin.Model, data: pin.Data, q, v) -> np.ndarray:
    """Ṁ(q, v) from ∂(M(q) a)/∂q · v = (∂rnea/∂q (q, 0, a) − ∂g/∂q) v, column by column."""
    nv = model.nv
    zero = np.zeros(nv)
    pin.computeRNEADerivatives(model, data, q, zero, zero)
    dg = np.array(data.dtau_dq)
    out = np.empty((nv, nv))
    for j in range(nv):
        e = np.zeros(nv)
        e[j] = 1.0
        pin.computeRNEADerivatives(model, data, q, zero, e)
        out[:, j] = (np.array(data.dtau_dq) - dg) @ v
    return out


def _energy_residual(
    sim: Any, robot: Any, q0: np.ndarray, v0: np.ndarray, t_final: float, dt: float
) -> tuple[float, float, str | None]:
    """max_t |E(t) − E(0) + ∫P dt| / scale along a passive simulation, the time of the worst,
    and the simulator's error message if it stopped."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging run is reported below
            trajectory = sim.simulate(robot, None, q0, v0, t_final, dt, limits="ignore")
    except PinarmError as exc:
        reason, t = getattr(exc, "reason", None), getattr(exc, "t", None)  # SimulationError
        message = f"stopped at t = {t:.3g} s: {reason}" if reason and t is not None else str(exc)
        return math.inf, math.nan, message if len(message) <= 160 else message[:157] + "..."
    t = np.asarray(trajectory.t, dtype=float)
    qs = np.asarray(trajectory.q, dtype=float)
    vs = np.asarray(trajectory.v, dtype=float)
    kinetic = np.array([robot.kinetic_energy(q, v) for q, v in zip(qs, vs, strict=True)])
    potential = np.array([robot.potential_energy(q) for q in qs])
    power = np.array([robot.dissipated_power(v) for v in vs])
    if t.size >= 3:
        from scipy.integrate import cumulative_simpson

        dissipated = cumulative_simpson(power, x=t, initial=0.0)
    else:
        from scipy.integrate import cumulative_trapezoid

        dissipated = cumulative_trapezoid(power, x=t, initial=0.0)
    energy = kinetic + potential
    balance = energy - energy[0] + dissipated
    scale = float(kinetic.max() + np.ptp(potential) + dissipated[-1])
    k = int(np.argmax(np.abs(balance)))
    return _rel(float(abs(balance[k])), scale), float(t[k]), None


def _simulation_property(
    robot: Any, rng: np.random.Generator, t_final: float, dt: float
) -> Property:
    """Energy balance along a passive simulation; retried once at dt / 10 if it fails at dt.

    RK4's energy error is O(dt⁴) for smooth dynamics, but light links with strong joint damping
    make a model stiff: at too large a step the balance fails, or the simulation diverges. The
    model property is that the balance holds as dt → 0, hence the retry at a tenth of the step.
    """
    name = "energy balance, passive simulation"
    sim = importlib.import_module("pinarm.sim")  # looked up at call time: tests substitute it

    q0 = robot.random_configuration(rng)
    v0 = rng.uniform(-1.0, 1.0, robot.nv)
    coulomb = robot.force_elements.has_coulomb
    tolerance = SIM_TOLERANCE_COULOMB if coulomb else SIM_TOLERANCE
    what = "|E(t) − E(0) + ∫P dt| / (max T + range V + ∫P)"
    residual, t_worst, failure = _energy_residual(sim, robot, q0, v0, t_final, dt)
    note = ""
    if not residual <= tolerance:
        first = f"simulation failed ({failure})" if failure else f"residual {residual:.3g}"
        note = f"; at dt = {dt:g} s: {first}, the model is stiff for RK4 at that step"
        dt = dt / 10.0
        residual, t_worst, failure = _energy_residual(sim, robot, q0, v0, t_final, dt)
    if failure is not None:
        detail = f"the passive simulation failed at dt = {dt:g} s: {failure}" + note
        return Property(name, math.inf, tolerance, False, detail)
    detail = (
        f"{what} over {t_final:g} s, RK4 dt = {dt:g} s; worst at t = {t_worst:.3g} s"
        + note
        + ("; Coulomb friction is discontinuous: first-order accurate" if coulomb else "")
    )
    return Property(name, residual, tolerance, bool(residual <= tolerance), detail)


def certify(
    robot: Any,
    n_states: int = 100,
    seed: int = 0,
    *,
    simulation: bool = True,
    sim_time: float = 1.0,
    sim_dt: float = 1e-3,
) -> Certificate:
    """Certify the structural properties of a loaded robot's dynamics at random states.

    States: q = ``robot.random_configuration(rng)``; v and a uniform in [−1, 1] per coordinate.

    Args:
        robot: a :class:`pinarm.Robot`.
        n_states: random states evaluated.
        seed: seed of the random generator.
        simulation: also run the passive-simulation energy balance.
        sim_time: duration of that simulation [s].
        sim_dt: its fixed RK4 step [s].

    Returns:
        The :class:`Certificate`; ``certificate.ok`` is False when a property failed.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
    if robot.nv == 0:
        raise InputError("robot", "a robot with at least one joint", f"{robot.name} (nv = 0)")
    n_states = int(scalar(n_states, "n_states", positive=True))
    model = robot.model
    data = model.createData()
    nv = robot.nv
    rng = np.random.default_rng(seed)
    zero = np.zeros(nv)
    tau0 = np.zeros(robot.nu)
    fe = robot.force_elements
    h = 1e-5

    min_eig, max_eig, min_at = math.inf, 0.0, -1
    asym, skew, mdot_fd, coriolis = _Worst(), _Worst(), _Worst(), _Worst()
    rnea, grad_v, power = _Worst(), _Worst(), _Worst()
    singular: list[int] = []
    for k in range(n_states):
        q = robot.random_configuration(rng)
        v = rng.uniform(-1.0, 1.0, nv)
        a = rng.uniform(-1.0, 1.0, nv)
        M = robot.M(q)
        nM = _norm(M)
        nv_ = _norm(v)

        # M from RNEA columns (gravity-free): symmetric, and equal to crba's.
        g_plain = pin.rnea(model, data, q, zero, zero).copy()
        M_rnea = np.column_stack([pin.rnea(model, data, q, zero, e) - g_plain for e in np.eye(nv)])
        asym.update(_rel(max(_norm(M_rnea - M_rnea.T), _norm(M_rnea - M)), nM), k)
        eig = np.linalg.eigvalsh(M)
        max_eig = max(max_eig, float(eig[-1]))
        if not eig[0] >= min_eig:
            min_eig, min_at = float(eig[0]), k

        # Ṁ − 2C skew, with Ṁ independent of C.
        C = robot.C(q, v)
        Mdot_rnea = _mdot_from_rnea_derivatives(model, data, q, v)
        N = Mdot_rnea - 2.0 * C
        skew.update(_rel(_norm(N + N.T), nM * nv_), k)

        # Ṁ = C + Cᵀ vs central differences of M along q ⊕ h v.
        Mdot = robot.Mdot(q, v)
        M_plus = robot.M(pin.integrate(model, q, h * v))
        M_minus = robot.M(pin.integrate(model, q, -h * v))
        fd = (M_plus - M_minus) / (2.0 * h)
        mdot_fd.update(_rel(_norm(Mdot - fd), _norm(fd) + nM * nv_), k)

        # C v = rnea(q, v, 0) − rnea(q, 0, 0) without force elements.
        Cv = C @ v
        bias = pin.rnea(model, data, q, v, zero) - g_plain
        coriolis.update(_rel(_norm(Cv - bias), _norm(C) * nv_ + _norm(bias)), k)

        # rnea = M a + C v + g + f_e.
        g = robot.g(q)
        f_e = robot.force_element_force(q, v)
        tau = robot.rnea(q, v, a)
        rhs = M @ a + Cv + g + f_e
        scale = nM * _norm(a) + _norm(C) * nv_ + _norm(g) + _norm(f_e) + _norm(tau)
        rnea.update(_rel(_norm(tau - rhs), scale), k)

        # ∂V/∂q = g + K x (the conservative part of f_e) vs central differences of V.
        dissipative = fe.dissipative_force(v)
        grad_V = g + (f_e - dissipative)
        V = robot.potential_energy(q)
        dV = (
            robot.potential_energy(pin.integrate(model, q, h * v))
            - robot.potential_energy(pin.integrate(model, q, -h * v))
        ) / (2.0 * h)
        grad_v.update(_rel(abs(dV - float(v @ grad_V)), nv_ * (_norm(grad_V) + abs(V))), k)

        # Power balance of the passive motion: d(T + V)/dt = −vᵀ f_dissipative.
        try:
            acc = robot.aba(q, v, tau0)
        except SingularityError:
            singular.append(k)
            continue
        dE = float(v @ (M @ acc + 0.5 * (Mdot @ v) + grad_V))
        P = robot.dissipated_power(v)
        lost = -float(v @ dissipative)
        scale = nv_ * (nM * _norm(acc) + 0.5 * _norm(Mdot) * nv_ + _norm(grad_V)) + abs(P)
        power.update(_rel(max(abs(dE - lost), abs(P + lost)), scale), k)

    def at(w: _Worst) -> str:
        return f"worst at state #{w.at}" if w.at >= 0 else "exact at every state"

    pd_tol = PD_TOLERANCE * max_eig
    properties = [
        Property(
            "M symmetric, = crba",
            asym.value,
            IDENTITY_TOLERANCE,
            asym.value <= IDENTITY_TOLERANCE,
            f"M from RNEA columns: ‖M − Mᵀ‖, ‖M − crba‖ / ‖M‖; {at(asym)}",
        ),
        Property(
            "M positive definite",
            min_eig,
            pd_tol,
            min_eig > pd_tol,
            f"smallest eigenvalue of M at state #{min_at} (bound: {PD_TOLERANCE:g} x largest "
            f"eigenvalue {max_eig:.3g})",
            sense=">",
        ),
        Property(
            "Ṁ − 2C skew",
            skew.value,
            SKEW_TOLERANCE,
            skew.value <= SKEW_TOLERANCE,
            f"‖N + Nᵀ‖ / (‖M‖ ‖v‖), Ṁ from ∂(M a)/∂q·v (RNEA derivatives); {at(skew)}",
        ),
        Property(
            "Ṁ = C + Cᵀ vs finite differences",
            mdot_fd.value,
            FD_TOLERANCE,
            mdot_fd.value <= FD_TOLERANCE,
            f"central differences of M along q ⊕ h v, h = {h:g}; {at(mdot_fd)}",
        ),
        Property(
            "C v = rnea(q, v, 0) − rnea(q, 0, 0)",
            coriolis.value,
            IDENTITY_TOLERANCE,
            coriolis.value <= IDENTITY_TOLERANCE,
            f"Pinocchio's RNEA without force elements; {at(coriolis)}",
        ),
        Property(
            "rnea = M a + C v + g + f_e",
            rnea.value,
            IDENTITY_TOLERANCE,
            rnea.value <= IDENTITY_TOLERANCE,
            at(rnea),
        ),
        Property(
            "g + K x = ∂V/∂q vs finite differences",
            grad_v.value,
            FD_TOLERANCE,
            grad_v.value <= FD_TOLERANCE,
            f"directional derivative of V along v, h = {h:g}; {at(grad_v)}",
        ),
        Property(
            "power balance d(T+V)/dt = −vᵀ f_diss",
            power.value,
            IDENTITY_TOLERANCE,
            power.value <= IDENTITY_TOLERANCE,
            "vᵀ(M a + ½ Ṁ v + ∂V/∂q) at a = aba(q, v, 0); "
            + at(power)
            + (f"; M singular at states {singular} (skipped)" if singular else ""),
        ),
    ]
    if simulation:
        # Its own random stream, so that its initial state does not depend on n_states.
        sim_rng = np.random.default_rng((seed, 1))
        properties.append(_simulation_property(robot, sim_rng, sim_time, sim_dt))
    return Certificate(robot.name, n_states, seed, tuple(properties))
