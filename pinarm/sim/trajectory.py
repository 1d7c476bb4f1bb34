"""The result of a simulation: sampled states, efforts, tip positions, energy and limit records;
its files (``.npz`` and ``.csv``) and its construction from logged samples."""

from __future__ import annotations

import csv
import io
import math
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError, ResourceLimitError
from pinarm.files import writer
from pinarm.robot import Robot
from pinarm.sim.collisions import Contact, contacts
from pinarm.sim.integrators import MAX_MEMORY
from pinarm.sim.limits import LimitViolation, plant_limits
from pinarm.validation import array, describe, frozen, scalar

__all__ = [
    "FORMAT_VERSION",
    "MAX_CSV_BYTES",
    "MAX_ROWS",
    "Trajectory",
    "decay_rate",
    "read_npz",
    "save_npz",
    "tip_and_energy",
]

FORMAT_VERSION = 1
MAX_CSV_BYTES = 2**28
"""Largest CSV file :meth:`Trajectory.read_csv` reads by default [bytes] (256 MiB)."""
MAX_ROWS = 10_000_000
"""Most samples :meth:`Trajectory.read_csv` reads by default."""
CSV_COPIES = 9
"""Peak bytes per CSV value over 8 (the factor of :meth:`Trajectory.read_csv`'s estimate): the
parsed rows, their array and the trajectory's samples, differences and efforts (measured 8.1 for
a file of 50 000 rows of t and 32 positions)."""
_ARRAYS = ("t", "q", "v", "a", "tau", "tip", "energy")
_LAZY: Any = object()  # tip or energy not given: computed from the robot when first read


def _lazy() -> Any:
    return _LAZY


_ROBOT = "robot"  # the .npz member naming the robot (UTF-8 bytes)


def _robot_source(robot: Robot) -> str:
    """What :func:`pinarm.load` takes to load ``robot`` again: its catalog name, or its URDF."""
    from pinarm import catalog

    if robot.name in catalog.robot_names() and catalog.info(robot.name).urdf == robot.info.urdf:
        return robot.name
    return str(Path(robot.info.urdf).resolve())


def save_npz(path: str | os.PathLike[str], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` to a ``.npz`` file (the suffix is added if missing); the path written.

    Raises InputError naming ``path`` when the file cannot be written.
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    try:
        with writer(path) as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]  # numpy's stub: allow_pickle
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    return path


def read_npz(path: str | os.PathLike[str], max_bytes: float = MAX_MEMORY) -> dict[str, np.ndarray]:
    """The arrays of a ``.npz`` file, refused before inflating when they would exceed a budget.

    Every member's declared inflated size (zip directory) and its ``.npy`` header's shape and
    dtype are checked first: their total must stay within ``max_bytes``, each header must fit
    its member, and object arrays (pickles) are refused. Only then is anything decompressed, and
    never more than the declared bytes.

    Raises:
        InputError: naming ``path``, for a missing or unreadable file, a member that is not a
            plain ``.npy`` array, or sizes beyond the budget (with the estimate and the limit).
    """
    path = Path(path)
    expected = "a .npz file of numeric arrays"
    out: dict[str, np.ndarray] = {}
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            declared = sum(info.file_size for info in infos)
            if declared > max_bytes or len(infos) > 1000:
                raise InputError(
                    "path",
                    f"{expected} that inflates to at most max_bytes = {max_bytes:.4g} bytes",
                    f"{path}: {len(infos)} members declaring {declared:.4g} bytes once inflated",
                )
            for info in infos:
                out[info.filename.removesuffix(".npy")] = _read_member(archive, info, path)
    except (OSError, zipfile.BadZipFile, ValueError, EOFError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("path", expected, str(path), str(exc)) from None
    return out


def _read_member(
    archive: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path
) -> NDArray[np.float64]:
    """One ``.npy`` member, its header checked against its declared size before reading."""
    fmt = np.lib.format
    with archive.open(info) as member:
        version = fmt.read_magic(member)
        if version == (1, 0):
            shape, fortran, dtype = fmt.read_array_header_1_0(member)
        elif version == (2, 0):
            shape, fortran, dtype = fmt.read_array_header_2_0(member)
        else:
            raise InputError("path", ".npy members of format 1.0 or 2.0", f"{path}: {version}")
        if dtype.hasobject or dtype.kind not in "biuf":
            raise InputError(
                "path",
                "numeric arrays (no pickled objects)",
                f"{path}: member {info.filename} of dtype {dtype}",
            )
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes > info.file_size:
            raise InputError(
                "path",
                "members whose .npy header fits their size",
                f"{path}: member {info.filename} declares {info.file_size} bytes, its header "
                f"{nbytes} bytes of data",
            )
        data = member.read(nbytes)
    if len(data) != nbytes:
        raise InputError("path", "complete members", f"{path}: member {info.filename} is short")
    return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")


def tip_and_energy(
    robot: Robot, Q: np.ndarray, V: np.ndarray
) -> tuple[np.ndarray | None, np.ndarray]:
    """Tip positions [m], shape (N, 3) (None without a tip frame), and energies T + V [J],
    shape (N,), of ``robot`` at the sampled states; read-only. One pass of Pinocchio's
    ``computeMechanicalEnergy`` (forward kinematics, T, gravity V) and ``updateFramePlacement``
    per sample, in a Data of its own; the force elements' spring energy added in one product."""
    model = robot.model
    data = model.createData()
    n = Q.shape[0]
    energy = np.empty(n)
    fid = None if robot.tip is None else robot.frame_id()
    tip = None if fid is None else np.empty((n, 3))
    mechanical = pin.computeMechanicalEnergy
    place = pin.updateFramePlacement
    if tip is None:
        for k, (q, v) in enumerate(zip(Q, V, strict=True)):
            energy[k] = mechanical(model, data, q, v)
    else:
        for k, (q, v) in enumerate(zip(Q, V, strict=True)):
            energy[k] = mechanical(model, data, q, v)
            tip[k] = place(model, data, fid).translation
    fe = robot.force_elements
    if not fe.empty and fe.stiffness.any():
        X = Q if fe.q_index.shape[0] == Q.shape[1] else Q[:, fe.q_index]
        energy += 0.5 * np.einsum("ij,jk,ik->i", X, fe.stiffness, X)
    energy.flags.writeable = False
    if tip is not None:
        tip.flags.writeable = False
    return tip, energy


@dataclass(frozen=True, eq=False, repr=False)
class Trajectory:
    """N samples of a motion; row k is the state at time t[k].

    a[k] and tau[k] are the acceleration and the applied (saturated) actuator efforts at the
    state (t[k], q[k], v[k]). The arrays are float64 and read-only. In the partial trajectory of
    a :class:`~pinarm.errors.SimulationError`, the last sample's a (and tau) are NaN when the
    failure happened at that state or in the step that followed it. Arrays given read-only
    are kept as they are; any other is copied.

    Attributes:
        t: sample times [s], shape (N,), increasing, N >= 1.
        q: configurations [rad, m], shape (N, nq).
        v: velocities [rad/s, m/s], shape (N, nv).
        a: accelerations [rad/s², m/s²], shape (N, nv).
        tau: actuator efforts [N m, N], shape (N, nu) (NaN where unknown).
        tip: tip-frame positions in the base frame [m], shape (N, 3), or None (no tip frame,
            no robot). Computed from ``robot`` when first read if not given.
        energy: total mechanical energy T + V of ``robot`` (the plant) [J], shape (N,), or
            None without a robot. Computed when first read if not given.
        limit_violations: the :class:`~pinarm.sim.limits.LimitViolation` records of the
            URDF limits the motion exceeded (empty when none), in order of first time.
        robot: the robot (the plant) the samples belong to, or None.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    tip: np.ndarray | None = field(default_factory=_lazy)
    energy: np.ndarray | None = field(default_factory=_lazy)
    limit_violations: tuple[LimitViolation, ...] = ()
    robot: Robot | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name, ndim in (("t", 1), ("q", 2), ("v", 2), ("a", 2), ("tau", 2)):
            set_(self, name, _read_only(getattr(self, name), ndim, name))
        robot = self.robot
        if robot is not None and not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot or None", describe(robot))
        n = self.t.shape[0]
        if n == 0:
            raise InputError("t", "at least one sample time", describe(self.t))
        for name, ndim in (("tip", 2), ("energy", 1)):
            value = self.__dict__[name]
            if value is _LAZY:
                if robot is None:
                    set_(self, name, None)
                else:
                    object.__delattr__(self, name)
            elif value is not None:
                set_(self, name, _read_only(value, ndim, name))
        for name in ("q", "v", "a", "tau", "tip", "energy"):
            arr = self.__dict__.get(name)
            if arr is not None and arr.shape[0] != n:
                raise InputError(name, f"{n} rows (one per sample time)", describe(arr))
        if self.a.shape[1] != self.v.shape[1]:
            raise InputError("a", f"{self.v.shape[1]} columns (nv)", describe(self.a))
        tip = self.__dict__.get("tip")
        if tip is not None and tip.shape[1] != 3:
            raise InputError("tip", "shape (N, 3)", describe(tip))
        if n > 1 and not (np.diff(self.t) > 0).all():
            raise InputError("t", "increasing sample times", describe(self.t))
        if robot is not None and (self.nq, self.nv, self.nu) != (robot.nq, robot.nv, robot.nu):
            raise InputError(
                "robot",
                f"a robot with nq, nv, nu = {self.nq}, {self.nv}, {self.nu} (the samples')",
                f"{robot.name} with nq, nv, nu = {robot.nq}, {robot.nv}, {robot.nu}",
            )
        set_(self, "limit_violations", tuple(self.limit_violations))

    def __getattr__(self, name: str) -> Any:
        # Reached only for the lazy tip and energy (deleted from the instance until first read).
        state = self.__dict__
        if name in ("tip", "energy") and state.get("robot") is not None and "q" in state:
            tip, energy = tip_and_energy(state["robot"], state["q"], state["v"])
            state.setdefault("tip", tip)
            state.setdefault("energy", energy)
            return state[name]
        raise AttributeError(f"'Trajectory' object has no attribute {name!r}")

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        text = f"Trajectory(n={len(self)}, t=[{self.t[0]:g}, {self.t[-1]:g}] s, nq={self.nq}"
        if self.robot is not None:
            text += f", robot={self.robot.name!r}"
        if self.limit_violations:
            text += f", limit_violations={len(self.limit_violations)}"
        return text + ")"

    @property
    def nq(self) -> int:
        """Configuration size."""
        return self.q.shape[1]

    @property
    def nv(self) -> int:
        """Velocity size."""
        return self.v.shape[1]

    @property
    def nu(self) -> int:
        """Number of actuator efforts."""
        return self.tau.shape[1]

    @property
    def duration(self) -> float:
        """``t[-1] − t[0]`` [s]."""
        return float(self.t[-1] - self.t[0])

    def collisions(self) -> tuple[Contact, ...]:
        """The link pairs in contact at some sample (self-collision and the robot's obstacles
        as they are now), each with its first contact time and deepest penetration
        (:class:`pinarm.sim.collisions.Contact`), in order of first time; tests every sample.

        Raises:
            InputError: the trajectory has no robot.
            PinarmError: the robot has no collision geometry.
        """
        if self.robot is None:
            raise InputError("robot", "a trajectory with a robot (Trajectory(robot=...))", None)
        return contacts(self.robot, self.t, self.q)

    # ------------------------------------------------------------------------- from samples
    @classmethod
    def from_samples(
        cls,
        t: Any,
        q: ArrayLike,
        v: ArrayLike | None = None,
        a: ArrayLike | None = None,
        tau: ArrayLike | None = None,
        robot: Robot | None = None,
    ) -> Trajectory:
        """A trajectory from logged samples; missing derivatives by finite differences.

        v (from q) and a (from v) are second-order finite differences on the sample times,
        uniform or not (one-sided three-point formulas at the ends, two points when N = 2);
        with a robot whose configuration is not a vector space (nq ≠ nv) the differences of q
        are taken on the manifold, ``pinocchio.difference``. Without tau, a robot gives the
        inverse dynamics Sᵀ (M a + C v + g + f_e), the efforts that produce the motion on its
        actuated joints; without a robot tau is NaN of shape (N, nv).

        Args:
            t: sample times [s], shape (N,), increasing.
            q: configurations [rad, m], shape (N, nq).
            v: velocities [rad/s, m/s], shape (N, nv), or None.
            a: accelerations [rad/s², m/s²], shape (N, nv), or None.
            tau: efforts [N m, N], shape (N, nu), or None.
            robot: the robot the samples belong to: gives the manifold, tau, the tip, the
                energy and the limit violations.

        Raises:
            InputError: naming the argument, for a wrong shape, non-finite values,
                non-increasing times, a configuration off the manifold, or derivatives
                asked of fewer than two samples.
        """
        if robot is not None and not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot or None", describe(robot))
        t = _finite(t, 1, "t")
        n = t.shape[0]
        if n == 0:
            raise InputError("t", "at least one sample time", describe(t))
        if n > 1 and not (np.diff(t) > 0).all():
            raise InputError("t", "increasing sample times", f"t = {_excerpt(t)}")
        nq = robot.nq if robot is not None else None
        q = _finite(q, 2, "q", n, nq)
        nq = q.shape[1]
        nv = robot.nv if robot is not None else nq
        if robot is not None and nq != nv:
            for k, qk in enumerate(q):
                if not pin.isNormalized(robot.model, qk, 1e-9):
                    raise InputError(
                        "q", "configurations of norm-1 unit-complex parts", f"q[{k}] = {qk}"
                    )
        if (v is None or a is None) and n < 2:
            raise InputError("t", "at least 2 samples to difference", describe(t))
        v_names = _names(robot, nq, nv, None)[1]
        if v is None:
            with np.errstate(over="ignore", invalid="ignore"):  # refused just below
                v = _derivative(t, q, robot.model if robot is not None and nq != nv else None)
            _derived(v, "v", "q", t, v_names)
        else:
            v = _finite(v, 2, "v", n, nv)
        if a is None:
            with np.errstate(over="ignore", invalid="ignore"):
                a = _derivative(t, v, None)
            _derived(a, "a", "v", t, v_names)
        else:
            a = _finite(a, 2, "a", n, nv)
        if tau is not None:
            tau = _finite(tau, 2, "tau", n, robot.nu if robot is not None else None)
        elif robot is not None:
            S = robot.S
            tau = np.array([S.T @ robot.rnea(q[k], v[k], a[k]) for k in range(n)])
        else:
            tau = np.full((n, nv), np.nan)
        violations: tuple[LimitViolation, ...] = ()
        if robot is not None:
            violations = plant_limits(robot).violations(t, q, v, tau)
        return cls(t, q, v, a, tau, limit_violations=violations, robot=robot)

    # ------------------------------------------------------------------------------ .npz
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the trajectory's arrays to a ``.npz`` file (the suffix is added if missing).

        Returns:
            The path written.
        """
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        for name in ("tip", "energy"):
            if arrays[name] is None:
                del arrays[name]
        if self.robot is not None:  # UTF-8 bytes: the reader accepts numeric arrays only
            named = np.frombuffer(_robot_source(self.robot).encode("utf-8"), dtype=np.uint8)
            arrays[_ROBOT] = named
        return save_npz(path, {"format_version": np.array(FORMAT_VERSION), **arrays})

    @staticmethod
    def saved_robot(path: str | os.PathLike[str], max_bytes: float = MAX_MEMORY) -> str | None:
        """The robot a ``.npz`` file written by :meth:`save` belongs to: its catalog name, or
        the path of its URDF (None when it was saved without a robot). The file does not
        re-attach it by itself (a file from elsewhere loads no URDF); do it with
        ``Trajectory.load(path, robot=pinarm.load(Trajectory.saved_robot(path)))``."""
        named = read_npz(path, max_bytes).get(_ROBOT)
        if named is None:
            return None
        try:
            return bytes(np.asarray(named, dtype=np.uint8)).decode("utf-8")
        except (UnicodeDecodeError, ValueError, TypeError):
            raise InputError(
                "path", "a robot name in UTF-8", f"{path}: member {_ROBOT!r} is not one"
            ) from None

    @classmethod
    def load(
        cls,
        path: str | os.PathLike[str],
        robot: Robot | None = None,
        max_bytes: float = MAX_MEMORY,
    ) -> Trajectory:
        """Read a trajectory written by :meth:`save`.

        Args:
            path: the ``.npz`` file.
            robot: the robot it belongs to (gives the limit violations; the tip and energy
                are the file's when it has them, else computed from the robot). The file names
                the robot it was saved with (:meth:`saved_robot`) but is not attached to it
                unless given: ``Trajectory.load(path, robot=pinarm.load("panda_arm"))``.
            max_bytes: budget of the inflated arrays [bytes]; a file declaring more is refused
                before it is decompressed (:func:`read_npz`).
        """
        contents = read_npz(path, max_bytes)
        required = ("t", "q", "v", "a", "tau")
        missing = [key for key in required if key not in contents]
        if missing:
            raise InputError(
                "path",
                "a .npz file written by Trajectory.save",
                f"{path} without the arrays {', '.join(missing)}",
            )
        trajectory = cls(
            t=contents["t"],
            q=contents["q"],
            v=contents["v"],
            a=contents["a"],
            tau=contents["tau"],
            tip=contents.get("tip", _LAZY),
            energy=contents.get("energy", _LAZY),
            robot=robot,
        )
        if robot is None:
            return trajectory
        violations = plant_limits(robot).violations(
            trajectory.t, trajectory.q, trajectory.v, trajectory.tau
        )
        object.__setattr__(trajectory, "limit_violations", violations)
        return trajectory

    # ------------------------------------------------------------------------------- .csv
    def columns(self) -> list[str]:
        """The CSV header: ``t``, ``q_<coordinate>``..., ``v_...``, ``a_...``, ``tau_...``,
        then ``tip_x``, ``tip_y``, ``tip_z`` and ``energy`` when known; coordinates are named
        after the robot's joints (:attr:`pinarm.limits.JointLimits.q_names`), or numbered
        without a robot."""
        q_names, v_names, u_names = _names(self.robot, self.nq, self.nv, self.nu)
        header = ["t", *(f"q_{x}" for x in q_names), *(f"v_{x}" for x in v_names)]
        header += [f"a_{x}" for x in v_names] + [f"tau_{x}" for x in u_names]
        if self.tip is not None:
            header += ["tip_x", "tip_y", "tip_z"]
        if self.energy is not None:
            header.append("energy")
        return header

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the samples to a CSV file: one header row (:meth:`columns`), then one row per
        sample, every number with 17 significant digits (read back exactly).

        Returns:
            The path written.
        """
        path = Path(path)
        blocks = [self.t[:, None], self.q, self.v, self.a, self.tau]
        if self.tip is not None:
            blocks.append(self.tip)
        if self.energy is not None:
            blocks.append(self.energy[:, None])
        header = io.StringIO()
        csv.writer(header, lineterminator="").writerow(self.columns())
        try:
            with writer(path) as fh:
                np.savetxt(
                    fh,
                    np.hstack(blocks),
                    fmt="%.17g",
                    delimiter=",",
                    header=header.getvalue(),
                    comments="",
                )
        except OSError as exc:
            raise InputError("path", "a writable file path", str(path), str(exc)) from None
        return path

    @classmethod
    def read_csv(
        cls,
        path: str | os.PathLike[str],
        robot: Robot | None = None,
        max_bytes: int = MAX_CSV_BYTES,
        max_rows: int = MAX_ROWS,
        max_memory: float = MAX_MEMORY,
    ) -> Trajectory:
        """Read samples from a CSV file with a header row naming every column.

        Columns ``t`` and ``q_*`` are required; ``v_*``, ``a_*`` and ``tau_*`` are optional
        (missing ones come from :meth:`from_samples`: finite differences, inverse dynamics);
        ``tip_x, tip_y, tip_z`` and ``energy`` are read without a robot and recomputed with
        one. With a robot the coordinates must be named after its joints (as :meth:`to_csv`
        writes them); without one they are read in the order of the file.

        Args:
            path: the file.
            robot: the robot the samples belong to.
            max_bytes: largest file read [bytes]; larger ones are refused before reading.
            max_rows: most samples read.
            max_memory: budget of the samples in memory [bytes] (default 1 GiB): the file's
                size and its header and first row give an estimate (rows × columns × 8 bytes
                × :data:`CSV_COPIES`) refused before the rows are read, and the rows read so far
                are held to it too.

        Raises:
            InputError: naming ``path``: a missing, too large or malformed file (unknown or
                repeated columns, a row of the wrong length, a value that is not a number, a
                field longer than the csv module reads), or naming the column at fault
                (``q`` for samples whose finite differences overflow).
            ResourceLimitError: the samples would not fit in ``max_memory``.
        """
        columns = read_csv_columns(path, robot, max_bytes, max_rows, max_memory)
        trajectory = cls.from_samples(
            columns.t, columns.q, columns.v, columns.a, columns.tau, robot=robot
        )
        if robot is None and columns.tip is not None:
            object.__setattr__(trajectory, "tip", frozen(columns.tip))
        if robot is None and columns.energy is not None:
            object.__setattr__(trajectory, "energy", frozen(columns.energy))
        return trajectory


@dataclass(frozen=True)
class CsvColumns:
    """The sample blocks of a trajectory CSV file as read (:func:`read_csv_columns`), unchecked
    beyond the file's own format: each an array of the file's rows, or None when absent.

    Attributes:
        t: shape (N,) [s].
        q: shape (N, nq).
        v: shape (N, nv) or None.
        a: shape (N, nv) or None.
        tau: shape (N, nu) or None.
        tip: shape (N, 3) or None.
        energy: shape (N,) or None.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64] | None
    a: NDArray[np.float64] | None
    tau: NDArray[np.float64] | None
    tip: NDArray[np.float64] | None
    energy: NDArray[np.float64] | None


def read_csv_columns(
    path: str | os.PathLike[str],
    robot: Robot | None = None,
    max_bytes: int = MAX_CSV_BYTES,
    max_rows: int = MAX_ROWS,
    max_memory: float = MAX_MEMORY,
) -> CsvColumns:
    """The columns of a trajectory CSV file (:meth:`Trajectory.read_csv`'s reading and its
    checks of the file, without :meth:`Trajectory.from_samples`'s checks of the samples: a
    log with repeated or unordered times is read as it is)."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError("path", "a readable CSV file", str(path), str(exc)) from None
    if size > max_bytes:
        raise InputError(
            "path",
            f"a CSV file of at most max_bytes = {max_bytes} bytes",
            f"{path} of {size} bytes",
        )
    max_memory = scalar(max_memory, "max_memory", positive=True)
    try:
        with path.open(encoding="utf-8", newline="") as stream:
            reader = csv.reader(stream)
            header = next(reader, None)
            if not header:
                raise InputError("path", "a CSV file with a header row", f"{path}: empty")
            rows = _rows(reader, size, len(header), max_rows, max_memory, path)
    except csv.Error as exc:
        raise InputError(
            "path", "a well-formed CSV file", f"{path}, line {reader.line_num}: {exc}"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("path", "a readable UTF-8 CSV file", str(path), str(exc)) from None
    header = [name.strip() for name in header]
    index = _column_index(header, path)
    q_names, v_names, u_names = _names(robot, None, None, None)

    def block(prefix: str, names: tuple[str, ...] | None, required: bool) -> Any:
        present = [name for name in header if name.startswith(prefix)]
        if names is None:
            if required and not present:
                raise InputError("path", f"columns {prefix}*", f"{path}: none")
            return rows[:, [index[x] for x in present]] if present else None
        wanted = [prefix + x for x in names]
        if not present and not required:
            return None
        if present != wanted:
            raise InputError(
                "path",
                f"the columns {', '.join(wanted)} ({robot.name if robot else ''})",
                f"{path}: {', '.join(present) or 'none'}",
            )
        return rows[:, [index[x] for x in wanted]]

    known = {"t", "tip_x", "tip_y", "tip_z", "energy"}
    unknown = [x for x in header if x not in known and not x.startswith(("q_", "v_", "a_", "tau_"))]
    if unknown or "t" not in index:
        raise InputError(
            "path",
            "columns t, q_*, and optionally v_*, a_*, tau_*, tip_x/y/z, energy",
            f"{path}: " + (f"unknown columns {', '.join(unknown)}" if unknown else "no t"),
        )
    tip_names = ("tip_x", "tip_y", "tip_z")
    return CsvColumns(
        t=rows[:, index["t"]],
        q=block("q_", q_names, True),
        v=block("v_", v_names, False),
        a=block("a_", v_names, False),
        tau=block("tau_", u_names, False),
        tip=rows[:, [index[x] for x in tip_names]] if set(tip_names) <= index.keys() else None,
        energy=rows[:, index["energy"]] if "energy" in index else None,
    )


def _read_only(x: ArrayLike, ndim: int, name: str) -> NDArray[np.float64]:
    """``x`` itself when it is a read-only float64 array of ``ndim`` dimensions (the
    simulators' own samples: no copy), else a read-only float64 copy (InputError naming
    ``name`` for values that are not numbers or have another number of dimensions)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == ndim and not x.flags.writeable:
        return x
    return array(x, ndim, name, read_only=True)


def _names(
    robot: Robot | None, nq: int | None, nv: int | None, nu: int | None
) -> tuple[Any, Any, Any]:
    """Coordinate names of q, v and tau columns: the robot's joints, or numbers (None when
    the count is unknown)."""
    if robot is not None:
        limits = robot.limits
        actuated = np.argmax(np.asarray(robot.S), axis=0) if robot.nu else []
        return limits.q_names, limits.v_names, tuple(limits.v_names[i] for i in actuated)

    def numbers(count: int | None) -> tuple[str, ...] | None:
        return None if count is None else tuple(str(i) for i in range(count))

    return numbers(nq), numbers(nv), numbers(nu)


def _column_index(header: list[str], path: Path) -> dict[str, int]:
    index: dict[str, int] = {}
    for i, name in enumerate(header):
        if name in index:
            raise InputError("path", "distinct column names", f"{path}: {name!r} repeated")
        index[name] = i
    return index


def _rows(
    reader: Any,
    size: int,
    width: int,
    max_rows: int,
    max_memory: float,
    path: Path,
) -> NDArray[np.float64]:
    """The numeric rows after the header, shape (N, width); InputError for a malformed row,
    ResourceLimitError when the rows would not fit in ``max_memory`` (estimated from the file's
    size and the first row's length before the others are read, then counted as they are)."""
    values: list[NDArray[np.float64]] = []
    per_row = 8.0 * width * CSV_COPIES
    for row in reader:
        line_number = reader.line_num
        if not row:
            continue
        if len(values) >= max_rows:
            raise InputError("path", f"at most max_rows = {max_rows} samples", f"{path}: more rows")
        if len(row) != width:
            raise InputError(
                "path",
                f"rows of {width} values (as many as the header names)",
                f"{path}, line {line_number}: {len(row)} values",
            )
        if not values:  # the file's size over the first row's length: the number of rows
            rows = size / (sum(map(len, row)) + len(row))
            _fits(rows * per_row, max_memory, f"{path}: about {rows:.3g} rows of {width} columns")
        elif len(values) * per_row > max_memory:
            _fits(len(values) * per_row, max_memory, f"{path}: {len(values)}+ rows")
        try:
            values.append(np.array([float(x) for x in row]))
        except ValueError:
            raise InputError(
                "path", "numbers", f"{path}, line {line_number}: {','.join(row)[:80]!r}"
            ) from None
    if not values:
        raise InputError("path", "at least one sample row", f"{path}: none")
    return np.array(values)


def _fits(estimate: float, max_memory: float, detail: str) -> None:
    if estimate > max_memory:
        raise ResourceLimitError(
            "CSV samples",
            f"{detail} need about {estimate / 2**20:.4g} MiB",
            estimate,
            f"max_memory = {max_memory / 2**20:.4g} MiB (read_csv(max_memory=...))",
        )


def _finite(
    x: ArrayLike, ndim: int, name: str, rows: int | None = None, columns: int | None = None
) -> NDArray[np.float64]:
    """``x`` as a float64 array of ``ndim`` dimensions, ``rows`` × ``columns`` when given, with
    finite values; InputError naming ``name`` otherwise."""
    arr = array(x, ndim, name)
    if rows is not None and arr.shape[0] != rows:
        raise InputError(name, f"{rows} rows (one per sample time)", describe(x))
    if columns is not None and arr.shape[1] != columns:
        raise InputError(name, f"{columns} columns", describe(x))
    bad = np.flatnonzero(~np.isfinite(arr.ravel()))
    if bad.size:
        where = np.unravel_index(bad[0], arr.shape)
        raise InputError(
            name, "finite values", f"{arr.ravel()[bad[0]]} at index {tuple(map(int, where))}"
        )
    return arr


def _derived(x: np.ndarray, name: str, source: str, t: np.ndarray, names: tuple[str, ...]) -> None:
    """InputError naming ``source`` when ``x``, its finite differences, has a value that is not
    finite (samples such as ±1e308 overflow), naming the column ``{name}_<coordinate>`` and
    the sample."""
    bad = np.flatnonzero(~np.isfinite(x.ravel()))
    if bad.size:
        k, j = (int(i) for i in np.unravel_index(bad[0], x.shape))
        raise InputError(
            source,
            f"samples whose finite differences {name} = d{source}/dt are finite",
            f"{name}_{names[j]} = {x[k, j]} at sample {k} (t = {t[k]:g} s)",
        )


def _excerpt(x: np.ndarray) -> str:
    return str(x[:6].tolist())[:-1] + (", ...]" if x.shape[0] > 6 else "]")


def _derivative(t: np.ndarray, x: np.ndarray, model: pin.Model | None) -> NDArray[np.float64]:
    """dx/dt at the sample times, shape (N, nv): second-order differences (``np.gradient``) on
    a vector space; on a manifold the same three-point formula applied to the tangent vectors
    d_i = x_j ⊖ x_k (``pinocchio.difference``): with offsets s1, s2 of the two neighbours,
    ẋ ≈ (s2² d1 − s1² d2) / (s1 s2 (s2 − s1))."""
    n = t.shape[0]
    if model is None:
        return np.gradient(x, t, axis=0, edge_order=2 if n > 2 else 1)
    out = np.empty((n, model.nv))
    difference = pin.difference
    if n == 2:
        out[:] = difference(model, x[0], x[1]) / (t[1] - t[0])
        return out
    for k in range(n):
        j1, j2 = (1, 2) if k == 0 else (n - 2, n - 3) if k == n - 1 else (k - 1, k + 1)
        s1, s2 = t[j1] - t[k], t[j2] - t[k]
        d1, d2 = difference(model, x[k], x[j1]), difference(model, x[k], x[j2])
        out[k] = (s2 * s2 * d1 - s1 * s1 * d2) / (s1 * s2 * (s2 - s1))
    return out


def decay_rate(t: Any, signal: Any, start: float | None = None, stop: float | None = None) -> float:
    """Measured exponential rate λ [1/s] of a decaying signal, ‖x(t)‖ ≈ c e^{−λ t}.

    The least-squares slope of ln ‖x(t)‖ over the samples with start <= t <= stop and
    ‖x‖ > 1e-11 ‖x‖_max (below that, rounding errors dominate).

    Args:
        t: times [s], shape (N,).
        signal: values, shape (N,) or (N, k) (the norm of each row is used).
        start: first time of the fit [s] (default: the first sample).
        stop: last time of the fit [s] (default: the last sample).
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(signal, dtype=float)
    norm = np.abs(x) if x.ndim == 1 else np.linalg.norm(x, axis=1)
    if norm.shape != t.shape:
        raise InputError("signal", f"{t.shape[0]} rows (one per time)", describe(signal))
    mask = (t >= (t[0] if start is None else start)) & (t <= (t[-1] if stop is None else stop))
    mask &= norm > 1e-11 * norm.max()
    if mask.sum() < 2:
        raise InputError("signal", "at least two samples above the rounding floor", mask.sum())
    slope = np.polyfit(t[mask], np.log(norm[mask]), 1)[0]
    return float(-slope) if math.isfinite(slope) else math.nan
