"""The exception hierarchy of pinarm: every error it raises is a :class:`PinarmError`."""

from __future__ import annotations

from typing import Any

__all__ = [
    "SIMULATION_STOPS",
    "CacheWarning",
    "DependencyError",
    "InputError",
    "LimitWarning",
    "MeshWarning",
    "MetadataError",
    "NotAnEquilibriumError",
    "NotAnEquilibriumWarning",
    "PinarmError",
    "QPError",
    "ResourceLimitError",
    "SimulationError",
    "SingularityError",
    "URDFError",
    "UncontrollableError",
    "UnknownNameError",
    "UnreachableError",
]


class PinarmError(Exception):
    """Root of every error pinarm raises.

    Every subclass pickles with its message, its fields and a PinarmError it is chained to
    (a process pool, such as the default executor of the sweeps, sends a worker's error back
    pickled): the error is rebuilt from its ``args`` and attributes, not by calling its
    constructor again. Other causes are left out (they may not pickle).
    """

    def __reduce__(self) -> tuple[Any, ...]:
        cause = self.__cause__ if isinstance(self.__cause__, PinarmError) else None
        return _rebuild, (type(self), self.args, self.__dict__, cause)


class InputError(PinarmError, ValueError):
    """An argument has the wrong type, shape, dtype or value.

    Attributes:
        argument: name of the offending argument.
        expected: what was expected, in words.
        received: what was received, in words.
    """

    def __init__(self, argument: str, expected: str, received: Any, hint: str = "") -> None:
        self.argument = argument
        self.expected = expected
        self.received = received
        message = f"{argument}: expected {expected}, received {received}"
        if hint:
            message += f" ({hint})"
        super().__init__(message)


class UnknownNameError(PinarmError, KeyError):
    """A robot, frame or joint name that does not exist; lists the close matches."""

    def __init__(
        self, argument: str, name: str, valid: list[str], close: list[str], hint: str = ""
    ) -> None:
        self.argument = argument
        self.name = name
        self.valid = valid
        self.close = close
        message = f"{argument}: unknown name {name!r}"
        if close:
            message += f"; did you mean {', '.join(repr(c) for c in close)}?"
        else:
            message += "."
        if hint:
            message += f" {hint}."
        elif not valid:
            message += " There are no valid names."
        elif len(valid) <= 40:
            message += f" Valid names: {', '.join(valid)}."
        super().__init__(message)

    def __str__(self) -> str:  # KeyError would quote the whole message
        return self.args[0]


class URDFError(PinarmError):
    """A URDF file that cannot be read or describes a non-physical robot.

    Attributes:
        path: the file.
        element: the URDF element at fault (``link 'arm'``, ``joint 'j1'``), if known.
    """

    def __init__(self, path: str, problem: str, element: str | None = None) -> None:
        self.path = path
        self.element = element
        self.problem = problem
        where = f" [{element}]" if element else ""
        super().__init__(f"{path}{where}: {problem}")


class ResourceLimitError(PinarmError):
    """An input whose processing would exceed a documented resource bound (refused before the
    memory or time is spent).

    Attributes:
        quantity: what is bounded (``"joints"``...).
        estimate: the estimated cost [bytes, or the quantity's own unit].
        limit: the bound, in words (with how to raise it).
    """

    def __init__(self, quantity: str, detail: str, estimate: float, limit: str) -> None:
        self.quantity = quantity
        self.estimate = estimate
        self.limit = limit
        super().__init__(f"too many {quantity}: {detail}; the limit is {limit}")


class MetadataError(PinarmError):
    """robots.toml is inconsistent with a robot's URDF."""


class SingularityError(PinarmError):
    """A matrix that must be invertible is singular at the given state.

    Attributes:
        quantity: what is singular (``"M(q)"``, ``"J_r(q)"``).
        state: the configuration where it happened, if known.
    """

    def __init__(self, quantity: str, detail: str, state: Any = None) -> None:
        self.quantity = quantity
        self.state = state
        super().__init__(f"{quantity} is singular: {detail}")


class QPError(PinarmError):
    """A quadratic program that has no solution, or that the solver did not solve.

    Attributes:
        problem: what the QP was for (``"redundancy: task acceleration"``...).
        status: the solver's status (``"primal_infeasible"``, ``"max_iter_reached"``...; see
            :data:`pinarm.qp.STATUSES`), or ``"not_run"`` when the data was refused before.
        result: the solver's :class:`pinarm.qp.QPResult`, when the solver ran.
    """

    def __init__(self, problem: str, status: str, detail: str = "", result: Any = None) -> None:
        self.problem = problem
        self.status = status
        self.result = result
        message = f"{problem}: the QP was not solved (solver status {status!r})"
        if detail:
            message += f": {detail}"
        super().__init__(message)


class NotAnEquilibriumError(InputError):
    """A state-input pair that should be an equilibrium is not one (and the caller asked to refuse).

    Attributes:
        residual: ‖ẋ‖∞ = max(‖v‖∞, ‖a‖∞) at the pair [SI units of velocity and acceleration].
    """

    def __init__(self, argument: str, residual: float, detail: str = "") -> None:
        self.residual = residual
        super().__init__(
            argument,
            "an equilibrium (v = 0 and aba(q, 0, tau) = 0)",
            f"a state with ‖ẋ‖∞ = {residual:.3g}",
            detail,
        )


class UncontrollableError(InputError):
    """A pair (A, B) that is not controllable was given where controllability is required.

    Attributes:
        rank: numerical rank of the controllability matrix.
        n: the state dimension.
    """

    def __init__(self, argument: str, rank: int, n: int, hint: str = "") -> None:
        self.rank = rank
        self.n = n
        super().__init__(
            argument,
            f"a controllable pair (controllability matrix of rank n = {n})",
            f"a pair whose controllability matrix has rank {rank}",
            hint or "its uncontrollable modes cannot be moved by state feedback",
        )


class NotAnEquilibriumWarning(UserWarning):
    """Linearization away from an equilibrium: A and B are still the Jacobians of f, but the
    drift f(x0, u0) ≠ 0 is not zero, so ẋ ≈ f0 + A δx + B δu is affine, not linear, and the
    eigenvalues of A say nothing about the stability of x0."""

    def __init__(self, message: str, residual: Any = None) -> None:
        super().__init__(message)
        self.residual = residual


class CacheWarning(UserWarning):
    """A disk cache pinarm cannot trust (a folder owned by someone else or writable by others)
    or cannot write: the work goes on without it."""


class MeshWarning(UserWarning):
    """A robot loaded whose visual meshes (or the files they reference) do not all resolve: the
    dynamics do not need them, playback does (or draws the robot without meshes when asked).

    Attributes:
        uri: the first unresolved mesh URI or path, as the URDF writes it.
        count: how many references do not resolve.
    """

    def __init__(self, message: str, uri: str = "", count: int = 0) -> None:
        super().__init__(message)
        self.uri = uri
        self.count = count


class LimitWarning(UserWarning):
    """A simulated motion exceeded a joint limit its URDF declares (position, velocity or
    effort); emitted once per kind of limit, naming each joint, when it first happened and the
    worst value.

    Attributes:
        kind: ``"position"``, ``"velocity"`` or ``"effort"``.
        violations: the :class:`pinarm.sim.LimitViolation` records of that kind.
    """

    def __init__(self, message: str, kind: str = "", violations: tuple[Any, ...] = ()) -> None:
        super().__init__(message)
        self.kind = kind
        self.violations = violations


class CollisionWarning(UserWarning):
    """A simulated motion brought links into contact (with each other or an obstacle); emitted
    once per run, naming each link pair, when it first touched and its deepest penetration.

    Attributes:
        contacts: the :class:`pinarm.sim.collisions.Contact` records, in order of first time.
    """

    def __init__(self, message: str, contacts: tuple[Any, ...] = ()) -> None:
        super().__init__(message)
        self.contacts = contacts


class UnreachableError(PinarmError, ValueError):
    """A point of a constraint surface that the arm cannot reach.

    Attributes:
        argument: the offending argument (``"s"``).
        value: its value.
        distance: the distance of the target point from the base [m].
        reach: the interval of reachable distances (|l1 − l2|, l1 + l2) [m].
    """

    def __init__(self, argument: str, value: float, distance: float, reach: tuple[float, float]):
        self.argument = argument
        self.value = value
        self.distance = distance
        self.reach = reach
        super().__init__(
            f"{argument} = {value:.6g}: the slot point is at {distance:.6g} m from the base, "
            f"outside the arm's reach [{reach[0]:.6g}, {reach[1]:.6g}] m; choose a point of the "
            "slot within that annulus"
        )


class DependencyError(PinarmError, ImportError):
    """An optional dependency is missing; the message says how to install it."""


class IdentificationError(PinarmError):
    """Identified parameters that cannot be had or used: the consistency problem not solved,
    or a least-squares estimate that is no physical body (and a Robot was asked of it).

    Attributes:
        body: the body (link) or joint at fault, or None.
        status: the solver's status, or ``"not_physical"``.
    """

    def __init__(self, message: str, body: str | None = None, status: str = "") -> None:
        self.body = body
        self.status = status
        super().__init__(message)


class SimulationError(PinarmError):
    """A simulation stopped before ``t_final``: the state diverged (NaN, inf) or M(q) or a
    controller's Jacobian became singular, user code raised, or a limit was exceeded.

    Attributes:
        t: time of the last state reached [s].
        q: configuration there, shape (nq,).
        v: velocity there, shape (nv,).
        reason: what went wrong, in words.
        trajectory: the partial :class:`pinarm.sim.Trajectory`, from the start up to and
            including the state at ``t``.
        kind: why, one of :data:`SIMULATION_STOPS`: ``"diverged"`` (a non-finite or
            overflowing state, acceleration or effort, or a singular M(q), then chained to
            its SingularityError), ``"raised"`` (an exception of user code, the controller or
            the disturbance, chained to it), ``"limit"`` (``limits="stop"``) or
            ``"collision"`` (``collisions="stop"``). Given by the
            simulator that raises it; when it gives none, derived from the chained cause when
            read (none, or the SingularityError of M(q): ``"diverged"``; any other: ``"raised"``).
        diverged: True when ``kind`` is ``"diverged"``.
    """

    def __init__(
        self, reason: str, t: float, q: Any, v: Any, trajectory: Any, kind: str | None = None
    ) -> None:
        if kind is not None and kind not in SIMULATION_STOPS:
            raise InputError("kind", f"one of {SIMULATION_STOPS} or None", repr(kind))
        self.reason = reason
        self.t = t
        self.q = q
        self.v = v
        self.trajectory = trajectory
        self._kind = kind
        super().__init__(
            f"simulation stopped at t = {t:.6g} s, q = {_floats(q)}, v = {_floats(v)}: {reason}"
        )

    @property
    def kind(self) -> str:
        """Why the simulation stopped: ``"diverged"``, ``"raised"``, ``"limit"`` or
        ``"collision"``."""
        if self._kind is not None:
            return self._kind
        cause = self.__cause__
        if cause is None or (isinstance(cause, SingularityError) and cause.quantity == "M(q)"):
            return "diverged"
        return "raised"

    @property
    def diverged(self) -> bool:
        """True when the motion diverged (``kind == "diverged"``)."""
        return self.kind == "diverged"


SIMULATION_STOPS = ("diverged", "raised", "limit", "collision")
"""The values of :attr:`SimulationError.kind`."""


def _rebuild(
    cls: type[PinarmError], args: tuple[Any, ...], state: dict[str, Any], cause: Any
) -> PinarmError:
    """The unpickled error: an instance of ``cls`` with ``args``, the attributes ``state`` and
    the cause (the constructors take other arguments than the message ``args`` holds)."""
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    error.__cause__ = cause
    return error


def _floats(values: Any) -> str:
    return "[" + ", ".join(f"{float(x):.6g}" for x in values) + "]"
