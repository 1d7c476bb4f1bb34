"""Hand-written closed-form dynamics of the bundled robots, from the formulas of the sources.

One module per bundled robot (:data:`MODULES`), written directly from the source's equations,
without Pinocchio, so that they are an independent check of Pinocchio's algorithms:

=======================  ==========================================================
module                   source
=======================  ==========================================================
planar_2r_point_mass     notes §7.3 (M, Coriolis, G with g along −y)
planar_2r                MLS §2.3, eqs. (4.10)–(4.11), bars of Example 4.2
pendubot                 exam Ex. 4, eq. (20)
elbow_3r                 MLS Example 4.3, Christoffel symbols and eq. (4.25)
scara                    MLS Example 4.4
prr                      exam Ex. 1, M(q), eqs. (1)–(2)
two_mass_elastic         exam Ex. 3, eqs. (7)–(8)
spherical_pendulum       MLS Example 4.1, eq. (4.7)
=======================  ==========================================================

Every module defines, for n joints in Pinocchio's joint order (``robot.joint_names``), functions
that broadcast over leading batch axes (q of shape (n,) or (N, n), and so on), in SI units:

* ``M(q, p)``: joint-space inertia matrix, shape (..., n, n) [kg, kg m, kg m²];
* ``christoffel(q, p)``: Γ with ``Γ[..., i, j, k]`` = Γ_ijk of MLS eq. (4.22),
  shape (..., n, n, n), symmetric in j, k;
* ``C(q, v, p)``: the Coriolis matrix of MLS eq. (4.23), C_ij = Σ_k Γ_ijk v_k, shape (..., n, n)
  (so that Ṁ − 2C is skew-symmetric);
* ``g(q, p, gravity)``: generalized gravity ∂V/∂q, shape (..., n) [N, N m]; ``gravity`` is the
  (3,) gravity vector [m/s²] of the base frame, mapped to the source's g0 (−gravity[1] for the
  planar arms, −gravity[2] for the 3-D robots); a component that the closed form cannot represent
  raises :class:`~pinarm.errors.InputError` naming ``gravity``;
* ``rnea(q, v, a, p, gravity)``: M a + C v + g (+ f_e), shape (..., n);
* ``ERRATA``: the slips found in the source, as :class:`Erratum` records;
* ``NAME``, ``SOURCE``, ``JOINTS`` (the expected Pinocchio joint names) and ``PARAMETERS`` (the
  keys of ``p`` it reads).

``two_mass_elastic`` also defines ``f_e(q, v, p)`` (spring, damper and friction forces).
``p`` is the robot's parameter mapping from robots.toml (``robot.parameters``).

:func:`for_robot` binds a module to a :class:`~pinarm.robot.Robot`'s parameters and gravity;
:data:`MODULES` maps robot names to modules; :data:`ALIASES` lists the bundled robots that reuse
another robot's module with their own parameters.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType, ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError, MetadataError, UnknownNameError
from pinarm.validation import describe

if TYPE_CHECKING:
    from pinarm.robot import Robot


@dataclass(frozen=True)
class Erratum:
    """A slip in a source document and its correction.

    Attributes:
        source: the document (``"MLS ch. 4"``, ``"exam 2024-07-08"``, ``"notes"``).
        location: where in it (``"Example 4.3, Γ312"``).
        printed: the expression as printed.
        corrected: the expression pinarm uses.
        note: why, and how it was checked.
    """

    source: str
    location: str
    printed: str
    corrected: str
    note: str = ""


# --------------------------------------------------------------------------------------------
# Helpers shared by the robot modules (defined before the modules are imported below).


def state(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``x`` as a finite float64 array of shape (..., n); raise InputError naming ``name``."""
    if isinstance(x, str | bytes) or x is None:
        raise InputError(name, f"an array of shape (..., {n})", describe(x))
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, f"an array of numbers of shape (..., {n})", describe(x)) from None
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise InputError(name, f"an array of shape ({n},) or (N, {n})", describe(arr))
    if not np.isfinite(arr).all():
        raise InputError(name, "finite values", "an array containing NaN or inf")
    return arr


def require(p: Mapping[str, float], names: Sequence[str], robot: str) -> tuple[float, ...]:
    """The values of ``p[name]`` for ``names``, as floats; raise InputError naming ``p``."""
    if not isinstance(p, Mapping):
        raise InputError("p", f"a mapping of the {robot} parameters", describe(p))
    missing = [k for k in names if k not in p]
    if missing:
        raise InputError(
            "p",
            f"the {robot} parameters {', '.join(names)}",
            f"a mapping without {', '.join(missing)}",
            "use robot.parameters (robots.toml)",
        )
    values = tuple(float(p[k]) for k in names)
    if not all(math.isfinite(v) for v in values):
        raise InputError("p", "finite parameter values", str(dict(zip(names, values, strict=True))))
    return values


def _gravity(gravity: ArrayLike) -> NDArray[np.float64]:
    if isinstance(gravity, str | bytes) or gravity is None:
        raise InputError("gravity", "a vector of 3 numbers [m/s²]", describe(gravity))
    try:
        g = np.asarray(gravity, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("gravity", "a vector of 3 numbers [m/s²]", describe(gravity)) from None
    if g.shape != (3,):
        raise InputError("gravity", "a vector of shape (3,) [m/s²]", describe(g))
    if not np.isfinite(g).all():
        raise InputError("gravity", "finite values", str(g.tolist()))
    return g


#: Components of gravity below this magnitude [m/s²] count as zero.
GRAVITY_TOLERANCE = 1e-12


def g0_along(gravity: ArrayLike, axis: int, ignored: Iterable[int], robot: str) -> float:
    """The source's g0 = −``gravity[axis]`` [m/s²] (gravity along −axis).

    Components listed in ``ignored`` do no work on this robot (they are represented exactly, as
    zero); any other nonzero component raises InputError naming ``gravity``.
    """
    g = _gravity(gravity)
    names = "xyz"
    free = set(ignored) | {axis}
    for i in range(3):
        if i not in free and abs(g[i]) > GRAVITY_TOLERANCE:
            raise InputError(
                "gravity",
                f"a gravity vector along {names[axis]} for the {robot} closed form "
                f"(its source has gravity along −{names[axis]})",
                str(g.tolist()),
                f"the {names[i]} component is not represented",
            )
    return float(-g[axis])


def matrix(rows: Sequence[Sequence[Any]]) -> NDArray[np.float64]:
    """Stack broadcastable entries into an array of shape (..., len(rows), len(rows[0]))."""
    entries = np.broadcast_arrays(*[np.asarray(e, dtype=np.float64) for r in rows for e in r])
    batch = entries[0].shape
    return np.stack(entries, axis=-1).reshape((*batch, len(rows), len(rows[0])))


def vector(entries: Sequence[Any]) -> NDArray[np.float64]:
    """Stack broadcastable entries into an array of shape (..., len(entries))."""
    arrays = np.broadcast_arrays(*[np.asarray(e, dtype=np.float64) for e in entries])
    return np.stack(arrays, axis=-1)


def contract(gamma: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
    """C_ij = Σ_k Γ_ijk v_k (MLS eq. (4.23)): (..., n, n, n), (..., n) -> (..., n, n)."""
    return np.einsum("...ijk,...k->...ij", gamma, v)


def matvec(A: np.ndarray, x: np.ndarray) -> NDArray[np.float64]:
    """A x over leading batch axes: (..., n, m), (..., m) -> (..., n)."""
    return np.einsum("...ij,...j->...i", A, x)


# --------------------------------------------------------------------------------------------
# The robot modules import the helpers above, so they are imported after them.

from pinarm.closed_form import (  # noqa: E402
    elbow_3r,
    pendubot,
    planar_2r,
    planar_2r_point_mass,
    prr,
    scara,
    spherical_pendulum,
    two_mass_elastic,
)

#: Robot name -> closed-form module (one per bundled robot of the sources, under its own name).
MODULES: Mapping[str, ModuleType] = MappingProxyType(
    {
        module.NAME: module
        for module in (
            planar_2r_point_mass,
            planar_2r,
            pendubot,
            elbow_3r,
            scara,
            prr,
            two_mass_elastic,
            spherical_pendulum,
        )
    }
)

#: Other bundled robots that :func:`for_robot` binds to one of the modules, with their own
#: parameters from robots.toml: planar_2r_unit (exam Ex. 2, unit bars) is MLS §2.3's arm.
ALIASES: Mapping[str, str] = MappingProxyType({"planar_2r_unit": "planar_2r"})


class ClosedForm:
    """A closed-form module bound to a robot's parameters and gravity.

    Attributes:
        name: the robot name.
        module: the closed-form module.
        parameters: the parameters [SI units] (read-only mapping).
        gravity: the gravity vector [m/s²], shape (3,) (read-only).
        errata: the slips of the source (tuple of :class:`Erratum`).
        n: number of joints.

    Methods take q, v, a of shape (n,) or (N, n) in Pinocchio's joint order and broadcast over
    the leading axes.
    """

    def __init__(
        self,
        module: ModuleType,
        parameters: Mapping[str, float],
        gravity: ArrayLike,
        name: str = "",
    ) -> None:
        self.module = module
        self.name = name or module.NAME
        if not isinstance(parameters, Mapping):
            raise InputError("parameters", "a mapping name -> value", describe(parameters))
        self.parameters: Mapping[str, float] = MappingProxyType(
            {k: float(v) for k, v in parameters.items()}
        )
        self.gravity = _gravity(gravity).copy()
        self.gravity.flags.writeable = False
        self.errata: tuple[Erratum, ...] = tuple(module.ERRATA)
        self.n = len(module.JOINTS)
        require(self.parameters, module.PARAMETERS, self.name)  # fail early on a missing key

    def __repr__(self) -> str:
        return f"ClosedForm({self.name!r}, n={self.n}, gravity={self.gravity.tolist()})"

    def M(self, q: ArrayLike) -> NDArray[np.float64]:
        """Inertia matrix M(q), shape (..., n, n) [kg, kg m, kg m²]."""
        return self.module.M(q, self.parameters)

    def C(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Coriolis matrix of MLS eq. (4.23), shape (..., n, n)."""
        return self.module.C(q, v, self.parameters)

    def christoffel(self, q: ArrayLike) -> NDArray[np.float64]:
        """Christoffel symbols Γ[..., i, j, k] = Γ_ijk of MLS eq. (4.22), shape (..., n, n, n)."""
        return self.module.christoffel(q, self.parameters)

    def g(self, q: ArrayLike) -> NDArray[np.float64]:
        """Generalized gravity g(q), shape (..., n) [N, N m]."""
        return self.module.g(q, self.parameters, self.gravity)

    def f_e(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Force elements f_e(q, v), shape (..., n) [N, N m] (zeros where the robot has none)."""
        f_e = getattr(self.module, "f_e", None)
        if f_e is not None:
            return f_e(q, v, self.parameters)
        q = state(q, self.n, "q")
        v = state(v, self.n, "v")
        return np.zeros(np.broadcast_shapes(q.shape, v.shape))

    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> NDArray[np.float64]:
        """Inverse dynamics M a + C v + g (+ f_e), shape (..., n) [N, N m]."""
        return self.module.rnea(q, v, a, self.parameters, self.gravity)


def _check_point(n: int) -> NDArray[np.float64]:
    # A configuration away from singularities (θ = 0 of the spherical pendulum) and inside
    # every bundled robot's joint limits.
    return np.array([0.3, -0.2, 0.25, 0.1][:n] + [0.1] * max(0, n - 4))


def for_robot(robot: Robot, check: bool = True) -> ClosedForm:
    """The closed form of a bundled robot, bound to ``robot.parameters`` and ``robot.gravity``.

    Args:
        robot: a robot loaded with :func:`pinarm.load` by a bundled name (any gravity).
        check: compare the closed-form M (and g, where gravity is representable) with the
            robot's Pinocchio model at one configuration, so that a model whose inertias differ
            from the parameters (a :meth:`~pinarm.robot.Robot.with_scaled_inertias` copy, an
            edited URDF) is refused instead of giving wrong numbers silently.

    Raises:
        UnknownNameError: the robot has no closed form (e.g. ``ur5``, a URDF path); the names
            of :data:`MODULES` and :data:`ALIASES` have one.
        MetadataError: its joints or inertias do not match the closed form's.
    """
    name = robot.name
    known = [*MODULES, *ALIASES]
    if name not in known or not robot.info.bundled:
        raise UnknownNameError(
            "robot", name, sorted(known), difflib.get_close_matches(name, known, n=3)
        )
    module = MODULES[ALIASES.get(name, name)]
    if tuple(robot.joint_names) != tuple(module.JOINTS):
        raise MetadataError(
            f"{name}: the closed form expects the joints {module.JOINTS}, "
            f"the model has {robot.joint_names}"
        )
    bound = ClosedForm(module, robot.parameters, robot.gravity, name)
    if check:
        q = _check_point(bound.n)
        reference = robot.M(q)
        if np.linalg.norm(bound.M(q) - reference) > 1e-9 * (1.0 + np.linalg.norm(reference)):
            raise MetadataError(
                f"{name}: the closed-form M(q) from robots.toml's parameters differs from the "
                f"model's at q = {q.tolist()}: the model's inertias are not the parameters' "
                "(a with_scaled_inertias copy or an edited URDF?)"
            )
        try:
            g = bound.g(q)
        except InputError:
            pass  # gravity not representable: g() raises when called
        else:
            reference = robot.g(q)
            if np.linalg.norm(g - reference) > 1e-9 * (1.0 + np.linalg.norm(reference)):
                raise MetadataError(
                    f"{name}: the closed-form g(q) differs from the model's at q = {q.tolist()}"
                )
    return bound


__all__ = ["ALIASES", "MODULES", "ClosedForm", "Erratum", "for_robot"]
