"""Robot: a Pinocchio model and data with validated dynamics and kinematics, and :func:`load`.

Equation of motion (MLS eq. (4.24), the notes' eq. (1), the exam's eqs. (7)–(8)):

    M(q) a + C(q, v) v + g(q) + f_e(q, v) = S tau

with M from ``crba`` (Pinocchio 4.1's Python ``crba`` returns the full symmetric matrix), C the
Christoffel-consistent Coriolis matrix of ``computeCoriolisMatrix`` (MLS eq. (4.23), so that
Ṁ − 2C is skew), g the generalized gravity, f_e the force elements (:mod:`pinarm.force_elements`:
springs, dampers, joint friction) and S the actuation matrix (nv × nu). ``rnea(q, v, a)``
returns the left-hand side, ``nle(q, v)`` the same with a = 0, and ``aba(q, v, tau)`` solves
for a.

``rnea``, ``aba``, ``nle`` and ``g`` also take batches, one state per row ((N, nq) and (N, nv)
arrays in, (N, nv) out; ``M``: (N, nv, nv)), computed in C++ threads by
:class:`pinarm.parallel.ParallelDynamics` (``threads``: default the machine's cores up to 8).

Input checks cost little on the hot path. A single-state call hands its arguments to Pinocchio
first: Pinocchio refuses wrong types and sizes itself (Boost's ArgumentError, a ValueError
naming a C++ file), and a NaN, an inf or a magnitude that overflows comes out as a non-finite
result, tested once with operators rather than calls (``0.0 * sum(out.tolist(), 0.0) == 0.0``:
NaN and ±inf make it False). Only then, or when Pinocchio refused, the full diagnosis of
:mod:`pinarm.validation` runs on the arguments and raises the InputError naming the argument at
fault (or converts a list and computes). ``M`` tests its argument instead: ``crba`` works in
local frames, so a NaN in a coordinate that M does not depend on (the first joint's angle) would
not reach its result. The test is chosen per robot when it is built: with revolute joints only,
M depends on q through sines and cosines and a finite q is enough (the same operator test on
q); a prismatic (or any other) joint enters M squared, so q keeps the magnitude bound
(``math.hypot(*q.tolist()) <= 1e100``). What these tests give up: a magnitude beyond 1e100 that
overflows nothing (an angle of 1e150 rad) is computed, not refused; and Pinocchio's converter
reads an (n, 1) column as a vector, so the fast paths of rnea, aba, nle and g do too (M's test
of q refuses it). The benchmark ``benchmarks/dynamics.py`` times each of these choices and the
floor they leave.

A Robot owns one ``pin.Data``: its methods are not thread-safe; use one Robot per thread.
"""

from __future__ import annotations

import difflib
import functools
import math
import os
import threading
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm import catalog, geometry, meshes, urdf, urdf_canonical
from pinarm.catalog import ForceElementSpec, RobotInfo
from pinarm.errors import (
    InputError,
    MetadataError,
    SingularityError,
    UnknownNameError,
    URDFError,
)
from pinarm.force_elements import ForceElements, assemble, joint_slots
from pinarm.limits import JointLimits, joint_limits
from pinarm.parallel import ParallelDynamics, check_normalized, thread_count
from pinarm.validation import MAGNITUDE, describe, fast_path, rows, scalar, vector

__all__ = ["Robot", "load", "robots"]

_crba, _rnea, _aba = pin.crba, pin.rnea, pin.aba
# crba's convention passed explicitly (its default): Boost then skips filling in the default
# argument, which is measurably cheaper (dynamics benchmark), and the result is the same.
_LOCAL = pin.Convention.LOCAL
# ABA in Pinocchio's WORLD convention: the one abaInParallel runs (so a batch row equals the
# single-state call bit for bit), and faster than the LOCAL default here (dynamics benchmark).
_WORLD = pin.Convention.WORLD
_nle, _gravity = pin.nonLinearEffects, pin.computeGeneralizedGravity
_hypot = math.hypot
# Joints whose coordinate enters M(q) only through sines and cosines: a robot made of these alone
# has a finite M for every finite q.
_ROTATIONS = frozenset(
    {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
)
# What Pinocchio's bindings (and the fast paths around them) raise for arguments they refuse:
# Boost's ArgumentError (a TypeError) for a wrong type, ValueError for a wrong size,
# AttributeError for an object without ``tolist``.
_REFUSED = (TypeError, ValueError, AttributeError)


def _is_batch(x: ArrayLike) -> bool:
    """True for a 2-D array or nested sequence (one state per row)."""
    try:
        return np.ndim(x) == 2
    except ValueError:  # ragged nested lists
        return False


_REFERENCES = {
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


class Robot:
    """A robot model with its dynamics and kinematics; build it with :func:`pinarm.load`.

    Attributes:
        model: the ``pin.Model`` (do not change it in place; use :meth:`with_gravity`).
        data: the ``pin.Data`` that every method works in.
        info: the robot's metadata (:class:`pinarm.catalog.RobotInfo`).
        force_elements: springs, dampers and friction added to the dynamics.
    """

    def __init__(
        self,
        model: pin.Model,
        info: RobotInfo,
        force_elements: ForceElements,
    ) -> None:
        self.model = model
        self.data = model.createData()
        # Held by the calls that leave state in self.data for a later step to read (forward
        # kinematics, then a frame update): threads sharing this robot get their own answers.
        self._kinematics = threading.Lock()
        self.info = info
        self.force_elements = force_elements
        self._fe = None if force_elements.empty else force_elements
        self._nq = model.nq
        self._nv = model.nv
        self._needs_normalization = model.nq != model.nv
        # The fast paths of M, g, nle, rnea: every robot whose q is a plain vector.
        self._plain = not self._needs_normalization
        self._fast_qv = fast_path(model.nq, model.nv)
        # M's fast-path test of q: finiteness alone for revolute joints, else a magnitude bound.
        self._rotations_only = all(j.shortname() in _ROTATIONS for j in model.joints[1:])
        self._parallel: dict[int, ParallelDynamics] = {}
        self._frame_ids: dict[str, int] = {}
        self._visual_model: pin.GeometryModel | None = None
        self._collision_model: geometry.CollisionModel | None = None
        self._visual_files: tuple[Path, ...] = ()
        actuated = info.actuated
        joint_names = list(model.names)[1:]
        if actuated is None:
            actuated = tuple(joint_names)
        columns: list[int] = []
        for name in actuated:
            if not model.existJointName(name):
                raise MetadataError(
                    f"{info.name}: actuated joint {name!r} is not in the model "
                    f"(joints: {', '.join(joint_names)})"
                )
            jid = model.getJointId(name)
            columns.extend(range(model.idx_vs[jid], model.idx_vs[jid] + model.nvs[jid]))
        self._S = np.zeros((self._nv, len(columns)))
        self._S[columns, range(len(columns))] = 1.0
        self._S.flags.writeable = False
        self._fully_actuated = columns == list(range(self._nv))
        self._actuated = tuple(actuated)
        self._plain_aba = self._plain and self._fully_actuated
        if info.tip is not None and info.tip not in {f.name for f in model.frames}:
            raise MetadataError(f"{info.name}: tip frame {info.tip!r} is not in the model")

    # ----------------------------------------------------------------- sizes and metadata
    @property
    def name(self) -> str:
        """The robot's name (catalog name, or the URDF's)."""
        return self.info.name

    @property
    def nq(self) -> int:
        """Number of configuration coordinates."""
        return self._nq

    @property
    def nv(self) -> int:
        """Number of velocity coordinates."""
        return self._nv

    @property
    def nu(self) -> int:
        """Number of actuated velocity coordinates."""
        return self._S.shape[1]

    @property
    def S(self) -> NDArray[np.float64]:
        """Actuation matrix, shape (nv, nu): generalized force = S tau (read-only)."""
        return self._S

    @property
    def fully_actuated(self) -> bool:
        """True when S is the identity: every velocity coordinate actuated, in order (nu = nv)."""
        return self._fully_actuated

    @property
    def gravity(self) -> NDArray[np.float64]:
        """Gravity vector in the base frame [m/s²], shape (3,) (a copy)."""
        return np.array(self.model.gravity.linear)

    @property
    def tip(self) -> str | None:
        """Name of the tip frame, or None."""
        return self.info.tip

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in model order (the universe excluded)."""
        return tuple(self.model.names)[1:]

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of the model's frames (links, joints, fixed frames such as tips), in model order
        (the universe excluded); any of them can be a ``tip`` or a ``frame`` argument."""
        return tuple(f.name for f in self.model.frames)[1:]

    @property
    def actuated_joints(self) -> tuple[str, ...]:
        """Names of the actuated joints, in the order of tau's entries."""
        return self._actuated

    @property
    def parameters(self) -> dict[str, float]:
        """The closed-form parameters from robots.toml [SI units] (a copy)."""
        return dict(self.info.parameters)

    @functools.cached_property
    def limits(self) -> JointLimits:
        """The URDF's position, velocity and effort limits and which of them it declares
        (:class:`pinarm.limits.JointLimits`); none for a robot whose metadata says its URDF's
        ``<limit>`` values are placeholders (``urdf_limits = false``: the textbook robots)."""
        return joint_limits(self.model, declared=self.info.urdf_limits)

    @property
    def masses(self) -> NDArray[np.float64]:
        """Mass carried by each joint's body (fixed links merged) [kg], shape (njoints - 1,)."""
        return np.array([inertia.mass for inertia in self.model.inertias][1:])

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # Pickles (for process pools) as its model, metadata, force elements and obstacles; the
        # copy gets a fresh Data and loads its visual and collision geometry again when asked.
        obstacles = () if self._collision_model is None else self.obstacles.values()
        return (
            _restore_robot,
            (self.model, self.info, self.force_elements, tuple(obstacles)),
        )

    def __repr__(self) -> str:
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, nu={self.nu}, "
            f"gravity={self.gravity.tolist()}, tip={self.tip!r})"
        )

    def configuration(self, name: str) -> NDArray[np.float64]:
        """A named reference configuration from robots.toml (``hanging``, ``upright``...)."""
        configurations = self.info.configurations
        if not configurations:
            raise UnknownNameError(
                "name",
                name,
                [],
                [],
                f"{self.name} has no named configurations; use robot.neutral() or "
                f"robot.random_configuration()",
            )
        if name not in configurations:
            raise UnknownNameError(
                "name",
                name,
                sorted(configurations),
                difflib.get_close_matches(name, list(configurations), n=3),
            )
        q = np.array(configurations[name])
        if q.shape != (self.nq,):
            raise MetadataError(
                f"{self.name}: configuration {name!r} has {q.size} values, the model nq={self.nq}"
            )
        return q

    def neutral(self) -> NDArray[np.float64]:
        """The neutral configuration (zero angles, identity rotations), shape (nq,)."""
        return pin.neutral(self.model)

    def random_configuration(self, rng: np.random.Generator | None = None) -> NDArray[np.float64]:
        """A configuration drawn uniformly within the joint limits ([−π, π] where unlimited)."""
        rng = np.random.default_rng() if rng is None else rng
        lower = np.full(self.nv, -np.pi)
        upper = np.full(self.nv, np.pi)
        for jid in range(1, self.model.njoints):
            iq, iv = self.model.idx_qs[jid], self.model.idx_vs[jid]
            if self.model.nqs[jid] == 1 and self.model.nvs[jid] == 1:
                lo, hi = self.model.lowerPositionLimit[iq], self.model.upperPositionLimit[iq]
                if math.isfinite(lo) and math.isfinite(hi) and lo < hi:
                    lower[iv], upper[iv] = lo, hi
        return pin.integrate(self.model, self.neutral(), rng.uniform(lower, upper))

    def with_gravity(self, gravity: Sequence[float] | np.ndarray) -> Robot:
        """A copy of this robot with another gravity vector [m/s²], shape (3,)."""
        gravity = vector(gravity, 3, "gravity")
        model = self.model.copy()
        model.gravity.linear = gravity
        return Robot(model, self.info, self.force_elements)

    def with_scaled_inertias(self, scale: ArrayLike) -> Robot:
        """A copy whose link masses and rotational inertias are multiplied by ``scale``.

        ``scale`` is one factor for every body or one per joint (shape (njoints − 1,)); the
        centres of mass stay where they are. Use it for a plant that differs from the model a
        controller uses (e.g. ``scale=1.1``: every link 10 % heavier).
        """
        n = self.model.njoints - 1
        if isinstance(scale, int | float) and not isinstance(scale, bool):
            factors = np.full(n, float(scale))
        else:
            factors = vector(scale, n, "scale")
        if not (factors > 0).all():
            raise InputError("scale", "factors > 0", describe(scale))
        model = self.model.copy()
        for jid in range(1, model.njoints):
            inertia = model.inertias[jid]
            factor = float(factors[jid - 1])
            model.inertias[jid] = pin.Inertia(
                factor * inertia.mass, inertia.lever, factor * inertia.inertia
            )
        return Robot(model, self.info, self.force_elements)

    # ------------------------------------------------------------------------ checks
    def _q(self, q: ArrayLike) -> NDArray[np.float64]:
        q = vector(q, self._nq, "q")
        if self._needs_normalization and not pin.isNormalized(self.model, q, 1e-9):
            raise InputError(
                "q",
                "a configuration whose unit-complex and quaternion parts have norm 1",
                describe(q),
                "use robot.normalize(q) or pinocchio.normalize",
            )
        return q

    def normalize(self, q: ArrayLike) -> NDArray[np.float64]:
        """q with its unit-complex and quaternion parts normalized, shape (nq,)."""
        return pin.normalize(self.model, vector(q, self._nq, "q"))

    def frame_id(self, frame: str | None = None) -> int:
        """Index of a frame in ``model.frames`` (default: the tip), for direct Pinocchio calls.

        URDF joints and links may share a name; the link's (BODY) frame is preferred, as in every
        frame method of this class. Raises UnknownNameError (with close matches) for an unknown
        name and MetadataError when ``frame`` is None and the robot has no tip frame.
        """
        return self._frame(frame)

    def _frame(self, frame: str | None) -> int:
        name = self.info.tip if frame is None else frame
        if name is None:
            raise MetadataError(
                f"{self.name} has no tip frame: load it with pinarm.load(..., tip=FRAME) or pass "
                f"a frame name to the frame methods (robot.frame_names lists them)"
            )
        fid = self._frame_ids.get(name)
        if fid is not None:
            return fid
        names = [f.name for f in self.model.frames]
        matches = [i for i, n in enumerate(names) if n == name]
        if not matches:
            raise UnknownNameError(
                "frame", str(name), names, difflib.get_close_matches(str(name), names, n=3)
            )
        # URDF joints and links may share a name: prefer the body frame (the link).
        bodies = [i for i in matches if self.model.frames[i].type == pin.FrameType.BODY]
        fid = (bodies or matches)[0]
        self._frame_ids[name] = fid
        return fid

    # ----------------------------------------------------------------------- dynamics
    def parallel(self, threads: int | None = None) -> ParallelDynamics:
        """The batch engine of this robot's model on ``threads`` threads (made once, then reused).

        Its ``rnea``/``aba`` are the bare algorithms (no force elements, generalized forces);
        the batch forms of :meth:`rnea`, :meth:`aba`, :meth:`nle` and :meth:`g` use it.
        """
        n = thread_count(threads)
        engine = self._parallel.get(n)
        if engine is None:
            engine = self._parallel[n] = ParallelDynamics(self.model, n)
        return engine

    def g_rows(self, Q: np.ndarray, threads: int | None = None) -> NDArray[np.float64]:
        """:meth:`g` of a checked batch (float64, shape (N, nq), rows finite; the unchecked
        entry of the batched controllers): shape (N, nv), through ``rneaInParallel``."""
        zeros = np.zeros((Q.shape[0], self._nv))
        return self.parallel(threads).rnea_rows(Q, zeros, zeros)

    def rnea_rows(
        self, Q: np.ndarray, V: np.ndarray, A: np.ndarray, threads: int | None = None
    ) -> NDArray[np.float64]:
        """:meth:`rnea` of a checked batch (float64, shapes (N, nq), (N, nv), (N, nv), rows
        finite), force elements included: shape (N, nv), through ``rneaInParallel``."""
        out = self.parallel(threads).rnea_rows(Q, V, A)
        if self._fe is not None:
            out += self._fe.force_rows(Q, V)
        return out

    def _rows(self, q: ArrayLike, *others: tuple[Any, str, int]) -> tuple[np.ndarray, ...]:
        """A batch checked: q (N, nq), then each (value, name, width) (N, width), N rows each."""
        Q = rows(q, self._nq, "q")
        if self._needs_normalization:
            check_normalized(self.model, Q, "q")
        out = [Q]
        for value, name, width in others:
            X = rows(value, width, name)
            if X.shape[0] != Q.shape[0]:
                raise InputError(name, f"{Q.shape[0]} rows, as many as q", describe(X))
            out.append(X)
        return tuple(out)

    def M(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint-space inertia matrix M(q) [kg, kg m, kg m²], shape (nv, nv), symmetric.

        MLS eq. (4.19), Pinocchio's ``crba`` (its Python binding returns the full matrix). On a
        batch q of shape (N, nq): shape (N, nv, nv).
        """
        try:
            if self._plain:  # crba first: it refuses batches and lists before any tolist()
                out = _crba(self.model, self.data, q, _LOCAL)
                if (
                    0.0 * sum(q.tolist(), 0.0) == 0.0  # type: ignore[union-attr]
                    if self._rotations_only
                    else _hypot(*q.tolist()) <= MAGNITUDE  # type: ignore[union-attr]
                ):
                    return out
        except _REFUSED:
            pass
        if _is_batch(q):
            (Q,) = self._rows(q)
            out = np.empty((Q.shape[0], self._nv, self._nv))
            model, data = self.model, self.data
            for i, row in enumerate(Q):
                out[i] = _crba(model, data, row, _LOCAL)
            return out
        return _crba(self.model, self.data, self._q(q), _LOCAL)

    def C(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Coriolis matrix C(q, v) of MLS eq. (4.23) (Christoffel symbols), shape (nv, nv).

        C(q, v) v is the Coriolis and centrifugal force, and Ṁ − 2C is skew-symmetric.
        """
        if not self._fast_qv(q, v) or self._needs_normalization:
            q, v = self._q(q), vector(v, self._nv, "v")
        return pin.computeCoriolisMatrix(self.model, self.data, q, v)

    def Mdot(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Time derivative of M along (q, v): Ṁ = C + Cᵀ (MLS Lemma 4.2), shape (nv, nv)."""
        C = self.C(q, v)
        return C + C.T

    def g(self, q: ArrayLike, threads: int | None = None) -> NDArray[np.float64]:
        """Generalized gravity g(q) = ∂V/∂q [N, N m], shape (nv,) (MLS's N, the notes' G).

        On a batch q of shape (N, nq): shape (N, nv), RNEA at v = a = 0 on ``threads`` threads.
        """
        try:
            if self._plain:
                out = _gravity(self.model, self.data, q)
                if 0.0 * sum(out.tolist(), 0.0) == 0.0:
                    return out
        except _REFUSED:
            pass
        if _is_batch(q):
            (Q,) = self._rows(q)
            return self.g_rows(Q, threads)
        return _gravity(self.model, self.data, self._q(q))

    def force_element_force(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """f_e(q, v): springs, dampers and joint friction [N, N m], shape (nv,)."""
        q = self._q(q)
        v = vector(v, self._nv, "v")
        if self._fe is None:
            return np.zeros(self._nv)
        return self._fe.force(q, v)

    def nle(self, q: ArrayLike, v: ArrayLike, threads: int | None = None) -> NDArray[np.float64]:
        """Nonlinear effects C(q, v) v + g(q) + f_e(q, v) [N, N m], shape (nv,).

        On a batch (q shape (N, nq), v shape (N, nv)): shape (N, nv), on ``threads`` threads.
        """
        try:
            if self._plain:
                out = _nle(self.model, self.data, q, v)
                if self._fe is not None:
                    out += self._fe.force(q, v)  # type: ignore[arg-type]
                if 0.0 * sum(out.tolist(), 0.0) == 0.0:
                    return out
        except _REFUSED:
            pass
        if _is_batch(q):
            Q, V = self._rows(q, (v, "v", self._nv))
            return self.rnea_rows(Q, V, np.zeros_like(V), threads)
        q, v = self._q(q), vector(v, self._nv, "v")
        out = _nle(self.model, self.data, q, v)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def rnea(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, threads: int | None = None
    ) -> NDArray[np.float64]:
        """Inverse dynamics M(q) a + C(q, v) v + g(q) + f_e(q, v) [N, N m], shape (nv,).

        Pinocchio's recursive Newton–Euler algorithm (MLS §2.4), plus the force elements. On a
        batch (q shape (N, nq), v and a shape (N, nv)): shape (N, nv), through
        ``pinocchio.rneaInParallel`` on ``threads`` threads (default: the cores, up to 8).
        """
        try:
            if self._plain:
                out = _rnea(self.model, self.data, q, v, a)
                if self._fe is not None:
                    out += self._fe.force(q, v)  # type: ignore[arg-type]
                if 0.0 * sum(out.tolist(), 0.0) == 0.0:
                    return out
        except _REFUSED:
            pass
        if _is_batch(q):
            Q, V, A = self._rows(q, (v, "v", self._nv), (a, "a", self._nv))
            return self.rnea_rows(Q, V, A, threads)
        q, v, a = self._q(q), vector(v, self._nv, "v"), vector(a, self._nv, "a")
        out = _rnea(self.model, self.data, q, v, a)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def generalized_force(self, tau: ArrayLike) -> NDArray[np.float64]:
        """S tau: the joint-space force of the actuator efforts tau, shape (nu,) -> (nv,)."""
        tau = vector(tau, self.nu, "tau")
        return tau.copy() if self._fully_actuated else self._S @ tau

    def aba(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, threads: int | None = None
    ) -> NDArray[np.float64]:
        """Forward dynamics a = M⁻¹ (S tau − C v − g − f_e) [m/s², rad/s²], shape (nv,).

        Pinocchio's articulated-body algorithm (its WORLD convention, as ``abaInParallel``:
        a batch row equals the single call). ``tau`` has one entry per actuated coordinate
        (shape (nu,)). On a batch (q (N, nq), v (N, nv), tau (N, nu)): shape (N, nv), through
        ``pinocchio.abaInParallel`` on ``threads`` threads. Raises SingularityError where M(q)
        is singular (e.g. the spherical pendulum at θ = 0), where the result would be inf or NaN.
        """
        try:
            # With force elements, tau's length is tested first: tau - f_e would broadcast.
            if self._plain_aba and (self._fe is None or len(tau) == self._nv):  # type: ignore[arg-type]
                force = tau if self._fe is None else tau - self._fe.force(q, v)  # type: ignore[arg-type]
                out = _aba(self.model, self.data, q, v, force, _WORLD)
                if 0.0 * sum(out.tolist(), 0.0) == 0.0:
                    return out
        except _REFUSED:
            pass
        if _is_batch(q):
            Q, V, TAU = self._rows(q, (v, "v", self._nv), (tau, "tau", self.nu))
            F = TAU if self._fully_actuated else TAU @ self._S.T
            if self._fe is not None:
                F = F - self._fe.force_rows(Q, V)
            return self.parallel(threads).aba_rows(Q, V, F)
        q, v, tau = self._q(q), vector(v, self._nv, "v"), vector(tau, self.nu, "tau")
        force = tau if self._fully_actuated else self._S @ tau
        if self._fe is not None:
            force = force - self._fe.force(q, v)
        a = _aba(self.model, self.data, q, v, force, _WORLD)
        if not _hypot(*a.tolist()) < math.inf:
            raise SingularityError(
                "M(q)",
                f"the articulated-body algorithm divided by zero at q = {q.tolist()} "
                f"({self.name}): the acceleration is undefined there",
                q.copy(),
            )
        return a

    def kinetic_energy(self, q: ArrayLike, v: ArrayLike) -> float:
        """T = ½ vᵀ M(q) v [J] (MLS eq. (4.18))."""
        q = self._q(q)
        v = vector(v, self._nv, "v")
        return float(pin.computeKineticEnergy(self.model, self.data, q, v))

    def potential_energy(self, q: ArrayLike) -> float:
        """V = gravity potential − Σ m gravity·p_c + spring potential [J]."""
        q = self._q(q)
        energy = float(pin.computePotentialEnergy(self.model, self.data, q))
        if self._fe is not None:
            energy += self._fe.potential(q)
        return energy

    def energy(self, q: ArrayLike, v: ArrayLike) -> float:
        """Total mechanical energy T + V [J]."""
        return self.kinetic_energy(q, v) + self.potential_energy(q)

    def dissipated_power(self, v: ArrayLike) -> float:
        """Power the force elements dissipate, vᵀ D v + F_c·|v| >= 0 [W]."""
        v = vector(v, self._nv, "v")
        return 0.0 if self._fe is None else self._fe.dissipation(v)

    # ---------------------------------------------------------------------- kinematics
    def frame_placement(self, q: ArrayLike, frame: str | None = None) -> NDArray[np.float64]:
        """Homogeneous transform of a frame (default: the tip) in the base, shape (4, 4) [m]."""
        q = self._q(q)
        fid = self._frame(frame)
        with self._kinematics:
            pin.forwardKinematics(self.model, self.data, q)
            return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def frame_position(self, q: ArrayLike, frame: str | None = None) -> NDArray[np.float64]:
        """Position of a frame's origin in the base [m], shape (3,)."""
        q = self._q(q)
        fid = self._frame(frame)
        with self._kinematics:
            pin.forwardKinematics(self.model, self.data, q)
            return np.array(pin.updateFramePlacement(self.model, self.data, fid).translation)

    def _reference(self, reference: str) -> pin.ReferenceFrame:
        if reference not in _REFERENCES:
            raise UnknownNameError("reference", str(reference), list(_REFERENCES), [])
        return _REFERENCES[reference]

    def frame_jacobian(
        self, q: ArrayLike, frame: str | None = None, reference: str = "local_world_aligned"
    ) -> NDArray[np.float64]:
        """Frame Jacobian J(q), rows (linear, angular), shape (6, nv).

        ``reference``: ``"local_world_aligned"`` (velocity of the frame's origin in base axes),
        ``"local"`` (body twist, MLS's body Jacobian) or ``"world"`` (spatial twist).
        """
        q = self._q(q)
        fid = self._frame(frame)
        rf = self._reference(reference)
        return pin.computeFrameJacobian(self.model, self.data, q, fid, rf)

    def frame_bias_acceleration(
        self,
        q: ArrayLike,
        v: ArrayLike,
        frame: str | None = None,
        reference: str = "local_world_aligned",
    ) -> NDArray[np.float64]:
        """J̇(q, v) v, shape (6,): d/dt (J v) = J a + J̇ v for the Jacobian of the same reference.

        For ``local_world_aligned`` the linear part is the classical acceleration of the frame's
        origin at a = 0 (Pinocchio's spatial acceleration plus ω × v).
        """
        q = self._q(q)
        v = vector(v, self._nv, "v")
        fid = self._frame(frame)
        rf = self._reference(reference)
        with self._kinematics:
            pin.forwardKinematics(self.model, self.data, q, v, np.zeros(self._nv))
            if rf == pin.ReferenceFrame.LOCAL_WORLD_ALIGNED:
                motion = pin.getFrameClassicalAcceleration(self.model, self.data, fid, rf)
            else:
                motion = pin.getFrameAcceleration(self.model, self.data, fid, rf)
            return np.array(motion.vector)

    def tip_position(self, q: ArrayLike) -> NDArray[np.float64]:
        """Position of the tip frame's origin in the base [m], shape (3,)."""
        return self.frame_position(q, None)

    def tip_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Translational Jacobian of the tip position, ∂p/∂q·(velocity map), shape (3, nv)."""
        return self.frame_jacobian(q, None)[:3]

    def tip_bias_acceleration(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """J̇ v of the tip position: p̈ = J a + J̇ v [m/s²], shape (3,)."""
        return self.frame_bias_acceleration(q, v, None)[:3]

    # ------------------------------------------------------------------------ geometry
    @property
    def visual_model(self) -> pin.GeometryModel:
        """The visual geometry (loaded on first use; meshes of example-robot-data included).

        Meshes and the files they reference are read only from below the URDF's folder and
        ``info.package_dirs`` (:mod:`pinarm.meshes`); a mesh outside them, or one that does not
        exist, raises URDFError naming the link and the path (``pinarm check`` reports the same).
        """
        if self._visual_model is None:
            self._visual_model, self._visual_files = _visual_geometry(self.info)
        return self._visual_model

    @property
    def visual_files(self) -> tuple[Path, ...]:
        """The files the visual geometry is drawn from (meshes and the Collada textures that
        playback embeds), resolved, in order."""
        if self._visual_model is None:
            self.visual_model  # noqa: B018 - loads them
        return self._visual_files

    # ------------------------------------------------------------------- collisions
    @property
    def collision_model(self) -> geometry.CollisionModel:
        """The collision geometry and obstacles (:class:`pinarm.geometry.CollisionModel`, built
        on first use: the URDF's ``<collision>`` meshes as convex hulls, the joints locked as in
        the model, the pairs of ``info.srdf`` or example-robot-data's SRDF disabled)."""
        if self._collision_model is None:
            info = self.info
            srdf = info.srdf if info.srdf is not None else geometry.default_srdf(info.urdf)
            document = _document(info)
            built = geometry.build(
                urdf.build_model(document),
                info.urdf,
                document=document,
                package_dirs=info.package_dirs,
                locked=info.locked_joints,
                srdf=srdf,
            )
            self._collision_model = geometry.CollisionModel(built, self.name)
        return self._collision_model

    @property
    def collision_pairs(self) -> tuple[tuple[str, str], ...]:
        """The link pairs checked for contact (obstacles included), by link name."""
        return self.collision_model.pairs

    @property
    def has_collision_geometry(self) -> bool:
        """True when the URDF has ``<collision>`` elements (builds the collision model)."""
        return self.collision_model.has_geometry

    def in_collision(self, q: ArrayLike) -> bool:
        """True when any checked pair (self-collision or obstacle) is in contact at q."""
        return self.collision_model.in_collision(self._q(q))

    def collisions(self, q: ArrayLike) -> tuple[tuple[str, str], ...]:
        """The link pairs in contact at q, by link (or obstacle) name."""
        return self.collision_model.collisions(self._q(q))

    def min_distance(self, q: ArrayLike) -> float:
        """The smallest signed distance over the checked pairs at q [m] (≤ 0 in contact)."""
        return self.collision_model.min_distance(self._q(q))

    def distances(self, q: ArrayLike) -> tuple[geometry.Distance, ...]:
        """Each checked link pair's signed distance, closest points (base frame) and normal."""
        return self.collision_model.distances(self._q(q))

    @property
    def has_obstacles(self) -> bool:
        """True when obstacles were added (does not build the collision model)."""
        return self._collision_model is not None and bool(self._collision_model.obstacles)

    @property
    def obstacles(self) -> Mapping[str, geometry.Obstacle]:
        """The obstacles added with :meth:`add_obstacle`, by name."""
        return self.collision_model.obstacles

    def add_obstacle(self, name: str, shape: geometry.Shape, placement: Any) -> geometry.Obstacle:
        """Add an obstacle fixed in the base frame: ``shape`` (``pinarm.geometry.Box``,
        ``Sphere``, ``Cylinder``, ``Mesh``) at ``placement`` (``pin.SE3`` or 4×4 rigid
        transform [m]), checked against every link. Copies made by ``with_gravity`` and
        ``with_scaled_inertias`` do not carry obstacles; pickled copies do."""
        return self.collision_model.add_obstacle(name, shape, placement)

    def remove_obstacle(self, name: str) -> None:
        """Remove the obstacle ``name``."""
        self.collision_model.remove_obstacle(name)


def _restore_robot(
    model: pin.Model,
    info: RobotInfo,
    force_elements: ForceElements,
    obstacles: tuple[geometry.Obstacle, ...],
) -> Robot:
    robot = Robot(model, info, force_elements)
    for obstacle in obstacles:
        robot.add_obstacle(obstacle.name, obstacle.shape, obstacle.placement)
    return robot


def _document(info: RobotInfo) -> urdf_canonical.CanonicalURDF:
    """The canonical URDF the robot was loaded from (read again only for an info not made by
    :func:`load`)."""
    if info.urdf_text:
        return urdf_canonical.canonical(info.urdf, info.urdf_text.encode())
    return urdf_canonical.canonical(info.urdf)


def _visual_geometry(info: RobotInfo) -> tuple[pin.GeometryModel, tuple[Path, ...]]:
    """The visual geometry of ``info``'s URDF, reduced like its model, and the files it reads."""
    document = _document(info)
    parsed = urdf.parse(document)
    references = meshes.references(parsed, info.urdf, info.package_dirs)
    # Missing meshes are warnings of `pinarm check`, but playback cannot do without them.
    errors = [r.finding() for r in references if r.severity == "error"]
    urdf.refuse(info.urdf, errors, "cannot load the visual geometry: ")
    missing = meshes.unresolved(references)
    if missing:
        raise URDFError(
            str(info.urdf), "cannot load the visual geometry: " + meshes.advice(missing)
        )
    full = urdf.build_model(document)
    geometry = meshes.build_geometry(
        full, document, pin.GeometryType.VISUAL, info.urdf, info.package_dirs
    )
    _, reduced = _reduce(full, info.locked_joints, geometry)
    return reduced, meshes.embedded(references)


def _locked(model: pin.Model, locked: Any) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """``locked_joints`` as (joint, configuration values) pairs, checked against the model."""
    if locked is None:
        return ()
    if isinstance(locked, str):
        locked = [locked]
    if isinstance(locked, Mapping):
        items = list(locked.items())
    elif isinstance(locked, Sequence | set | frozenset):
        items = [(name, None) for name in locked]
    else:
        raise InputError(
            "locked_joints", "joint names or a mapping name -> value", describe(locked)
        )
    joint_names = list(model.names)[1:]
    out = []
    for name, value in items:
        if not isinstance(name, str) or not model.existJointName(name):
            close = difflib.get_close_matches(str(name), joint_names, n=3)
            raise UnknownNameError("locked_joints", str(name), joint_names, close)
        jid = model.getJointId(name)
        iq, nq = model.idx_qs[jid], model.nqs[jid]
        neutral = pin.neutral(model)[iq : iq + nq]
        if value is None:
            values = neutral
        elif nq == 2 and model.nvs[jid] == 1 and np.ndim(value) == 0:  # continuous: an angle
            angle = scalar(value, f"locked_joints[{name!r}]")
            values = np.array([math.cos(angle), math.sin(angle)])
        else:
            values = vector(np.atleast_1d(value), nq, f"locked_joints[{name!r}]")
        lower = model.lowerPositionLimit[iq : iq + nq]
        upper = model.upperPositionLimit[iq : iq + nq]
        if nq == 1 and not lower[0] <= values[0] <= upper[0]:
            raise InputError(
                f"locked_joints[{name!r}]",
                f"a value within the joint limits [{lower[0]:g}, {upper[0]:g}]",
                float(values[0]),
            )
        out.append((name, tuple(float(x) for x in values)))
    return tuple(out)


def _reduce(
    model: pin.Model,
    locked: tuple[tuple[str, tuple[float, ...]], ...],
    geometry: pin.GeometryModel | None = None,
) -> tuple[pin.Model, pin.GeometryModel | None]:
    """The model (and geometry) with the joints ``locked`` fixed (``pinocchio.buildReducedModel``:
    each locked body's inertia is merged into the body it is now welded to)."""
    if not locked:
        return model, geometry
    q_ref = pin.neutral(model)
    ids = []
    for name, values in locked:
        jid = model.getJointId(name)
        q_ref[model.idx_qs[jid] : model.idx_qs[jid] + model.nqs[jid]] = values
        ids.append(jid)
    if geometry is None:
        return pin.buildReducedModel(model, ids, q_ref), None
    reduced, (reduced_geometry,) = pin.buildReducedModel(model, [geometry], ids, q_ref)
    return reduced, reduced_geometry


def _without_locked(
    specs: tuple[ForceElementSpec, ...],
    dynamics: dict[str, tuple[float, float]],
    locked: set[str],
) -> tuple[list[ForceElementSpec], dict[str, tuple[float, float]]]:
    """Force elements once ``locked`` joints are at rest: a damper to a locked joint becomes
    viscous friction of the other one; friction of a locked joint vanishes; a spring to a locked
    joint (an anchor whose offset the elements cannot express) is refused."""
    kept = []
    for spec in specs:
        touched = [j for j in spec.joints if j in locked]
        if not touched:
            kept.append(spec)
        elif spec.kind == "spring":
            raise InputError(
                "locked_joints",
                "joints that carry no spring",
                f"{touched[0]!r}, an end of a spring on {list(spec.joints)}",
                "pass force_elements=False to drop the force elements",
            )
        elif spec.kind == "damper" and len(touched) == 1:
            (other,) = [j for j in spec.joints if j not in locked]
            kept.append(ForceElementSpec("viscous", (other,), spec.coefficient))
    return kept, {j: value for j, value in dynamics.items() if j not in locked}


def load(
    source: str | os.PathLike[str],
    *,
    gravity: Sequence[float] | np.ndarray | None = None,
    tip: str | None = None,
    package_dirs: str | Path | Sequence[str | Path] | None = None,
    locked_joints: Sequence[str] | Mapping[str, Any] | None = None,
    force_elements: bool = True,
    max_joints: int = urdf.MAX_JOINTS,
    srdf: str | os.PathLike[str] | None = None,
) -> Robot:
    """Load a robot by catalog name (see :func:`pinarm.robots`) or from a URDF path.

    Args:
        source: a bundled robot (``"planar_2r_point_mass"``...), an example-robot-data robot
            (``"ur5"``, ``"panda"``...), ``"panda_arm"`` (the Panda with its fingers locked), or
            the path of a URDF file (the robot then takes its ``<robot name>``).
        gravity: gravity vector [m/s²], shape (3,); default: the robot's metadata (−z for
            example-robot-data robots and URDF paths).
        tip: the tip frame's name (a link or joint frame); default: the robot's metadata (none
            for a URDF path).
        package_dirs: a folder or folders where ``package://NAME/...`` mesh URIs resolve (each
            holds the package folder ``NAME``), searched before the default ones (the URDF's
            folder; example-robot-data's share folder for its robots). Meshes and the files they
            reference are read only from below these folders and the URDF's own.
        locked_joints: joint names held at their neutral value, or a mapping name -> value [rad
            or m; an angle for a continuous joint, else one value per configuration coordinate],
            removed from the model with ``pinocchio.buildReducedModel`` (the locked bodies'
            inertia carried by the body they are welded to; the visual model reduced alike).
        force_elements: False leaves out the force elements (URDF ``<dynamics damping
            friction>`` and robots.toml's springs, dampers and friction): the rigid-body
            dynamics alone, ``robot.rnea`` equal to ``pinocchio.rnea``.
        max_joints: the largest number of joint degrees of freedom accepted (default
            ``pinarm.urdf.MAX_JOINTS``), checked before Pinocchio allocates anything.
        srdf: an SRDF file whose ``<disable_collisions>`` pairs the collision checks skip
            (default: example-robot-data's SRDF for its robots that ship one; none otherwise);
            its link names are checked against the URDF's here.

    Raises:
        UnknownNameError: an unknown robot, tip frame or locked joint (with close matches).
        URDFError: a missing or malformed file (URDF or SRDF; an SRDF naming an unknown link),
            or one that ``pinarm check`` reports an error
            for (non-physical inertia, lower > upper limit, zero or non-finite axis, absurd
            values, an ``<inertial>`` that urdfdom would drop, a mesh outside the package).
        ResourceLimitError: more joint degrees of freedom than ``max_joints``.
        InputError: bad gravity, package folders, locked values or max_joints.

    Warns:
        MeshWarning: a visual mesh (or a file it references) resolves to no file; the warning
            names the first and the folder layout ``package_dirs`` must have.
    """
    if isinstance(max_joints, bool) or not isinstance(max_joints, int | np.integer):
        raise InputError("max_joints", "an integer >= 1", describe(max_joints))
    if max_joints < 1:
        raise InputError("max_joints", "an integer >= 1", int(max_joints))
    if isinstance(source, os.PathLike) or (isinstance(source, str) and source.endswith(".urdf")):
        path = Path(source)
        document = urdf_canonical.canonical(path)
        urdf.joint_count_guard(document, int(max_joints))
        parsed = urdf.parse(document)
        info = catalog.path_info(path, parsed.robot.name or path.stem)
    elif isinstance(source, str):
        info = catalog.info(source)
        document = urdf_canonical.canonical(info.urdf)
        urdf.joint_count_guard(document, int(max_joints))
        parsed = urdf.parse(document)
    else:
        raise InputError("source", "a robot name or a URDF path", describe(source))
    extra_dirs = meshes.package_folders(package_dirs)
    dirs = extra_dirs + tuple(p for p in info.package_dirs if p not in extra_dirs)
    references = meshes.references(parsed, info.urdf, dirs)
    found = urdf.findings(parsed, document) + [r.finding() for r in references if r.severity]
    urdf.refuse(info.urdf, urdf.located([f for f in found if f.severity == "error"], document))
    meshes.warn_unresolved(references)
    full = urdf.build_model(document)
    urdf.refuse(info.urdf, urdf.located(urdf.model_findings(full), document))
    locked = dict(info.locked_joints)
    locked.update(_locked(full, locked_joints))
    locked_pairs = tuple(locked.items())
    model, _ = _reduce(full, locked_pairs)
    if locked_pairs and model.nq == 0:
        raise InputError(
            "locked_joints",
            "at least one joint left free (a robot with nq = 0 has no dynamics)",
            f"all {len(locked_pairs)} joints of {info.name} locked: {', '.join(locked)}",
        )
    model.gravity.linear = np.array(
        info.gravity if gravity is None else vector(gravity, 3, "gravity")
    )
    if tip is not None:
        names = [f.name for f in model.frames]
        if not isinstance(tip, str) or tip not in names:
            raise UnknownNameError(
                "tip", str(tip), names, difflib.get_close_matches(str(tip), names, n=3)
            )
    info = replace(
        info,
        tip=info.tip if tip is None else tip,
        package_dirs=dirs,
        locked_joints=locked_pairs,
        force_elements=info.force_elements if force_elements else (),
        urdf_text=document.text,
        srdf=info.srdf if srdf is None else _srdf(srdf, parsed),
    )
    dynamics = urdf.joint_dynamics(parsed) if force_elements else {}
    specs, dynamics = _without_locked(info.force_elements, dynamics, set(locked))
    elements = assemble(specs, joint_slots(model), model.nv, dynamics)
    return Robot(model, info, elements)


def _srdf(srdf: Any, parsed: Any) -> Path:
    """load's ``srdf`` argument, checked: a path whose pairs name links of the URDF."""
    if not isinstance(srdf, str | os.PathLike):
        raise InputError("srdf", "the path of an SRDF file", describe(srdf))
    path = Path(srdf).resolve()
    geometry.disabled_pairs(path, [link.name for link in parsed.robot.links])
    return path


def robots() -> list[str]:
    """The names :func:`load` accepts: bundled robots, then example-robot-data's."""
    return catalog.robot_names()
