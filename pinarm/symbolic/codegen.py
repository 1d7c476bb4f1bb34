"""Generated closed forms: plain Python functions for M, C, g and τ from a :class:`Derivation`.

:func:`generate_source` prints the derived M(q), C(q, q̇), g(q) and τ = M a + C v + g as the
source of a small Python module (common subexpressions shared by ``sympy.cse``, entries printed
by sympy's ``PythonCodePrinter`` with ``math`` and ``NumPyPrinter`` with ``numpy``);
:func:`generate` compiles it with ``compile``/``exec``; :func:`compile_dynamics` derives, generates
and caches on disk in one call. The module holds, for n coordinates:

* ``M(q)``, ``C(q, v)``, ``g(q)``, ``tau(q, v, a)``: one state, scalar ``math`` arithmetic,
  returning float64 arrays of shapes (n, n), (n, n), (n,), (n,);
* ``M_batch(Q)``, ``C_batch(Q, V)``, ``g_batch(Q)``, ``tau_batch(Q, V, A)``: N states at once,
  arrays of shape (N, n) in, (N, n, n) or (N, n) out, numpy vectorized;
* ``NAME``, ``NQ``, ``JOINTS``, ``PARAMETERS``, ``DERIVATION_SECONDS``, ``KEY``.

The scalar functions do not check their inputs (they are the "generated closed form" of the
benchmarks, where a check would cost more than the arithmetic): q, v, a must be sequences of n
floats (a numpy array is turned into Python floats with ``tolist()`` first: ``math`` on numpy
scalars is about three times slower); a wrong length raises ``ValueError`` from the unpacking
and NaN propagates. Measured here: ``tau`` of the 2R arm about 0.85 µs per call against 0.45 µs
for ``pin.rnea``; ``tau_batch`` about 0.04 µs per state for 10⁴ states. Use
``robot.M`` and friends for checked calls. The batch functions check shapes and raise
:class:`~pinarm.errors.InputError`.

With ``parametric=True`` (from a derivation with ``numeric=False``) every function takes one more
argument ``p``, the parameter values in the order of ``PARAMETERS`` (``m1, c1x, ...``); otherwise
the robot's numbers are folded in as exact rationals.

Cache. :func:`compile_dynamics` keeps the generated source in :func:`cache_directory`
(``$PINARM_CACHE/symbolic`` if ``PINARM_CACHE`` is set, else ``$XDG_CACHE_HOME/pinarm/symbolic``,
else ``~/.cache/pinarm/symbolic``), one file per key: the SHA-256 of the URDF file's contents,
of every number of the Pinocchio model the derivation reads (so ``with_gravity`` and
``with_scaled_inertias`` copies get their own entries), the gravity vector, the options, this
module's :data:`FORMAT` and sympy's version. A hit skips the derivation (milliseconds instead
of seconds). Delete the folder to clear it.

The cache executes nothing it did not write, with the guarantees Python's bytecode cache and
numba's cache rely on, and more:

* the folder is created with mode 0700 and used only when it belongs to the user and no one
  else can write it (otherwise a :class:`~pinarm.errors.CacheWarning` says why, and the
  dynamics are derived without the cache);
* a file is read only when it is a regular file (a symbolic link is not followed), belongs to
  the user and is writable by no one else;
* a file is written atomically (a new temporary file in the folder, then ``os.replace``:
  :mod:`pinarm.files`), its first line the SHA-256 of the key and of the whole source after it;
  that digest is checked before anything is compiled, so a truncated, damaged or foreign file
  (one with a copied ``KEY`` line) is never executed;
* the verified module is compiled, executed and each of its functions run once at a random state
  (shapes, finite values, τ = M a + C v + g, batch against scalar, τ against Pinocchio's RNEA);
  any failure to read, verify, compile or run the file means that it is regenerated. Whatever
  the module raises when it is run, ``SystemExit`` included, is contained: a file that passed
  the digest but does not run is reported (CacheWarning) and regenerated.

The digest guards integrity only, not authenticity: it has no secret, so anyone who can write
into the cache folder can also write a matching digest, and pinarm would run that code. The
folder checks above are what keeps others out; the user's own cache folder is trusted like the
user's own files (whatever runs as the user can write there).

Names from the URDF (the robot's and the joints') reach the generated module only as data: the
repr of ``NAME`` and ``JOINTS``; the code's identifiers are pinarm's own (``q1``, ``m1``...).
"""

from __future__ import annotations

import hashlib
import hmac
import json
import keyword
import logging
import os
import stat
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy
import pinocchio as pin
import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter

from pinarm.errors import CacheWarning, InputError, PinarmError
from pinarm.files import READ_NO_FOLLOW, write_bytes
from pinarm.robot import Robot
from pinarm.symbolic.derivation import Derivation
from pinarm.symbolic.derive import DEFAULT_MAX_JOINTS, derive, model_digest

__all__ = [
    "FORMAT",
    "GeneratedDynamics",
    "cache_directory",
    "cache_key",
    "compile_dynamics",
    "generate",
    "generate_source",
]

FORMAT = 2
"""Version of the generated code; part of the cache key (2: names only as data, so that no entry
written by an earlier pinarm from a hostile name is served)."""

_FUNCTIONS = ("M", "C", "g", "tau", "M_batch", "C_batch", "g_batch", "tau_batch")

log = logging.getLogger("pinarm.symbolic")
log.addHandler(logging.NullHandler())


# ------------------------------------------------------------------------------ printing
def _header(derivation: Derivation, parametric: bool, key: str) -> list[str]:
    parameters = tuple(s.name for s in derivation.parameters) if parametric else ()
    # The robot's and the joints' names come from the URDF: they appear only as the repr of
    # NAME and JOINTS (data), never in the docstring or as identifiers.
    return [
        f'"""Dynamics of the robot NAME, generated by pinarm.symbolic.codegen (format {FORMAT}).',
        "",
        "M(q) a + C(q, v) v + g(q) = tau; q in the order of the joints JOINTS.",
        "Scalar functions take sequences of floats and do not check them; *_batch functions",
        "take arrays of shape (N, n). Do not edit: the file is regenerated from the robot model.",
        '"""',
        "",
        "import math",
        "",
        "import numpy",
        "",
        "try:",
        "    from pinarm.errors import InputError",
        "except ImportError:  # the module also runs without pinarm",
        "    InputError = ValueError",
        "",
        "_ndarray = numpy.ndarray",
        "",
        f"NAME = {derivation.robot!r}",
        f"NQ = {derivation.n}",
        f"JOINTS = {tuple(derivation.joints)!r}",
        f"PARAMETERS = {parameters!r}",
        f"DERIVATION_SECONDS = {derivation.seconds!r}",
        f"KEY = {key!r}",
        f"SYMPY_VERSION = {sp.__version__!r}",
        "",
    ]


def _batch_check(names: Sequence[str], n: int) -> list[str]:
    lines = []
    for name in names:
        lines += [
            f"    {name} = numpy.asarray({name}, dtype=float)",
            f"    if {name}.ndim != 2 or {name}.shape[1] != {n}:",
            f"        raise InputError({name!r}, 'an array of shape (N, {n})', "
            f"f'an array of shape {{{name}.shape}}')",
        ]
    if len(names) > 1:
        first = names[0]
        for name in names[1:]:
            lines += [
                f"    if {name}.shape != {first}.shape:",
                f"        raise InputError({name!r}, f'the shape of {first}, {{{first}.shape}}', "
                f"f'{{{name}.shape}}')",
            ]
    return lines


def _function(
    name: str,
    arguments: Sequence[str],
    unpack: dict[str, Sequence[sp.Symbol]],
    entries: dict[tuple[int, ...], sp.Expr],
    shape: tuple[int, ...],
    batch: bool,
    parameters: Sequence[sp.Symbol],
    doc: str,
    symmetric: bool = False,
) -> list[str]:
    """The source of one function returning an array of ``shape`` (after the batch axis).

    ``entries`` holds the nonzero entries; with ``symmetric`` only those with i <= j, which
    are mirrored.
    """
    args = list(arguments) + (["p"] if parameters else [])
    lines = [f"def {name}({', '.join(args)}):", f'    """{doc}"""']
    if batch:
        lines += _batch_check(list(arguments), len(next(iter(unpack.values()))))
        for arg, symbols in unpack.items():
            for k, s in enumerate(symbols):
                lines.append(f"    {s.name} = {arg}[:, {k}]")
    else:
        for arg, symbols in unpack.items():  # floats: math on numpy scalars is slower
            names = ", ".join(s.name for s in symbols)
            lines.append(f"    {names}, = {arg}.tolist() if type({arg}) is _ndarray else {arg}")
    if parameters:
        lines.append(f"    {', '.join(s.name for s in parameters)}, = p")
    printer = NumPyPrinter() if batch else PythonCodePrinter({"fully_qualified_modules": True})
    keys = [k for k, e in entries.items() if e != 0]
    replacements, reduced = sp.cse([entries[k] for k in keys], symbols=sp.numbered_symbols("x_"))
    for sym, expr in replacements:
        lines.append(f"    {sym.name} = {printer.doprint(expr)}")
    text = {k: printer.doprint(e) for k, e in zip(keys, reduced, strict=True)}
    if batch:
        lines.append(
            f"    out = numpy.zeros(({arguments[0]}.shape[0], {', '.join(map(str, shape))}))"
        )
        for index, t in text.items():
            lines.append(f"    out[:, {', '.join(map(str, index))}] = {t}")
            if symmetric and index[0] != index[1]:
                lines.append(f"    out[:, {index[1]}, {index[0]}] = out[:, {index[0]}, {index[1]}]")
        lines.append("    return out")
    elif len(shape) == 1:
        body = ", ".join(text.get((i,), "0.0") for i in range(shape[0]))
        lines.append(f"    return numpy.array([{body}], dtype=float)")
    else:
        if symmetric:  # name the upper triangle once, mirror it
            for i, j in sorted(text):
                lines.append(f"    m_{i}_{j} = {text[i, j]}")
                text[i, j] = text[j, i] = f"m_{i}_{j}"
        lines.append("    return numpy.array([")
        for i in range(shape[0]):
            row = ", ".join(text.get((i, j), "0.0") for j in range(shape[1]))
            lines.append(f"        [{row}],")
        lines.append("    ], dtype=float)")
    lines += ["", ""]
    return lines


def generate_source(derivation: Derivation, *, parametric: bool = False, key: str = "") -> str:
    """The Python source of the module described in the module docstring.

    Args:
        derivation: from :func:`pinarm.symbolic.derive`.
        parametric: functions take the parameter vector ``p`` (needs ``numeric=False``);
            otherwise the robot's numbers are substituted.
        key: the cache key recorded in the module (informative).
    """
    if parametric and derivation.numeric:
        raise InputError(
            "parametric",
            "False for a derivation with numeric=True (it has no parameter symbols)",
            True,
            "derive(robot, numeric=False) first",
        )
    n = derivation.n
    symbols = [*derivation.q, *derivation.qd, *derivation.qdd, *derivation.parameters]
    bad = [s.name for s in symbols if not s.name.isidentifier() or keyword.iskeyword(s.name)]
    if bad:  # pinarm names them (q1, m1, ...): never a name from the URDF
        raise InputError("derivation", "symbols named by Python identifiers", repr(bad[:3]))

    def prepare(expr: sp.Expr) -> sp.Expr:
        return expr if parametric else derivation.substitute(expr)

    M = derivation.M.applyfunc(prepare)
    C = derivation.C.applyfunc(prepare)
    g = derivation.g.applyfunc(prepare)
    qd, qdd = sp.Matrix(derivation.qd), sp.Matrix(derivation.qdd)
    tau = M * qdd + C * qd + g
    parameters = list(derivation.parameters) if parametric else []
    q, v, a = derivation.q, derivation.qd, derivation.qdd
    Entries = dict[tuple[int, ...], sp.Expr]
    m_entries: Entries = {(i, j): M[i, j] for i in range(n) for j in range(i, n)}
    c_entries: Entries = {(i, j): C[i, j] for i in range(n) for j in range(n)}
    g_entries: Entries = {(i,): g[i] for i in range(n)}
    t_entries: Entries = {(i,): tau[i] for i in range(n)}
    lines = _header(derivation, parametric, key)
    for batch in (False, True):
        suffix = "_batch" if batch else ""
        Q, Vv, A = ("Q", "V", "A") if batch else ("q", "v", "a")
        shape_note = "(N, n, n)" if batch else "(n, n)"
        vec_note = "(N, n)" if batch else "(n,)"
        lines += _function(
            "M" + suffix,
            [Q],
            {Q: q},
            m_entries,
            (n, n),
            batch,
            parameters,
            f"Inertia matrix M(q), shape {shape_note}.",
            symmetric=True,
        )
        lines += _function(
            "C" + suffix,
            [Q, Vv],
            {Q: q, Vv: v},
            c_entries,
            (n, n),
            batch,
            parameters,
            f"Coriolis matrix C(q, v) of the Christoffel symbols, shape {shape_note}.",
        )
        lines += _function(
            "g" + suffix,
            [Q],
            {Q: q},
            g_entries,
            (n,),
            batch,
            parameters,
            f"Generalized gravity g(q), shape {vec_note}.",
        )
        lines += _function(
            "tau" + suffix,
            [Q, Vv, A],
            {Q: q, Vv: v, A: a},
            t_entries,
            (n,),
            batch,
            parameters,
            f"Inverse dynamics M(q) a + C(q, v) v + g(q), shape {vec_note}.",
        )
    return "\n".join(lines).rstrip() + "\n"


# ------------------------------------------------------------------------------ compiling
@dataclass(frozen=True)
class GeneratedDynamics:
    """Compiled generated functions (see the module docstring for their signatures).

    Attributes:
        name: the robot's name.
        nq: number of coordinates n.
        parameters: names of the parameter vector ``p`` (empty unless parametric).
        source: the generated Python source.
        key: the cache key ("" when generated without a robot).
        path: the cache file, or None.
        from_cache: whether the source was read from the cache.
        derivation_seconds: wall time of the derivation that produced the source [s].
    """

    name: str
    nq: int
    parameters: tuple[str, ...]
    source: str
    key: str
    path: Path | None
    from_cache: bool
    derivation_seconds: float
    M: Callable[..., numpy.ndarray]
    C: Callable[..., numpy.ndarray]
    g: Callable[..., numpy.ndarray]
    tau: Callable[..., numpy.ndarray]
    M_batch: Callable[..., numpy.ndarray]
    C_batch: Callable[..., numpy.ndarray]
    g_batch: Callable[..., numpy.ndarray]
    tau_batch: Callable[..., numpy.ndarray]


def _load(source: str, filename: str, key: str, path: Path | None, hit: bool) -> GeneratedDynamics:
    """Compile and run ``source``; PinarmError when that raises anything, SystemExit included
    (a module must not end its caller)."""
    namespace: dict[str, object] = {"__name__": f"pinarm_generated_{key[:12] or 'dynamics'}"}
    try:
        code = compile(source, filename, "exec")
        exec(code, namespace)  # the source is pinarm's own output (or its verified cache of it)
    except BaseException as exc:
        raise PinarmError(
            f"the generated module {filename} cannot be run: it raised {type(exc).__name__}: {exc}"
        ) from exc
    return GeneratedDynamics(
        name=str(namespace["NAME"]),
        nq=int(namespace["NQ"]),  # type: ignore[call-overload]
        parameters=tuple(namespace["PARAMETERS"]),  # type: ignore[arg-type]
        source=source,
        key=key,
        path=path,
        from_cache=hit,
        derivation_seconds=float(namespace["DERIVATION_SECONDS"]),  # type: ignore[arg-type]
        **{f: namespace[f] for f in _FUNCTIONS},  # type: ignore[arg-type]
    )


def generate(derivation: Derivation, *, parametric: bool = False) -> GeneratedDynamics:
    """Generate and compile the functions of ``derivation`` (no disk cache)."""
    source = generate_source(derivation, parametric=parametric)
    return _load(source, f"<pinarm generated {derivation.robot}>", "", None, False)


def cache_directory() -> Path:
    """Where :func:`compile_dynamics` keeps generated sources (see the module docstring)."""
    root = os.environ.get("PINARM_CACHE")
    if root:
        return Path(root).expanduser() / "symbolic"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "pinarm" / "symbolic"


def cache_key(robot: Robot, **options: object) -> str:
    """SHA-256 of the robot's URDF contents, model numbers, gravity and the options."""
    h = hashlib.sha256()
    h.update(f"pinarm.symbolic.codegen format {FORMAT}; sympy {sp.__version__}\n".encode())
    urdf = getattr(robot.info, "urdf", None)
    if urdf is not None and Path(urdf).is_file():
        h.update(Path(urdf).read_bytes())
    h.update(model_digest(robot).encode())
    h.update(numpy.asarray(robot.gravity, dtype=numpy.float64).tobytes())
    h.update(json.dumps(options, sort_keys=True, default=str).encode())
    return h.hexdigest()


def compile_dynamics(
    robot: Robot,
    *,
    parametric: bool = False,
    simplify: bool = True,
    max_joints: int | None = DEFAULT_MAX_JOINTS,
    cache: bool = True,
    cache_dir: str | Path | None = None,
) -> GeneratedDynamics:
    """Derive (or read from the cache) and compile the generated dynamics of ``robot``.

    A cached file is used only when every check of the module docstring's "Cache" passes; any
    failure to read, verify, compile or run it means that the source is derived again (and the
    file rewritten): never an exception, never a result of a file pinarm did not write.

    Args:
        robot: a :class:`pinarm.Robot` with revolute and prismatic joints.
        parametric: functions take the parameter vector ``p`` (``PARAMETERS`` gives the order).
        simplify: passed to :func:`pinarm.symbolic.derive` (``trigsimp`` of small entries).
        max_joints: passed to :func:`pinarm.symbolic.derive`.
        cache: read and write the disk cache.
        cache_dir: the cache folder (default :func:`cache_directory`).

    Warns:
        CacheWarning: the cache folder is not a folder owned by the user and writable by no
            one else, or cannot be created or written: the work goes on without the cache.

    Example:
        >>> dyn = compile_dynamics(pinarm.load("planar_2r"))      # doctest: +SKIP
        >>> dyn.tau([0.5, 0.2], [0.8, -0.3], [25.7, 8.3])           # doctest: +SKIP
    """
    options = {"parametric": bool(parametric), "simplify": bool(simplify)}
    key = cache_key(robot, **options)
    folder = Path(cache_dir).expanduser() if cache_dir is not None else cache_directory()
    name = f"{_safe(robot.name)}-{key[:24]}.py"
    folder_fd = _open_cache(folder) if cache else None
    try:
        if folder_fd is not None:
            source = _read_entry(folder_fd, name, key)
            if source is not None:
                loaded = _trusted(source, folder / name, key, robot, parametric)
                if loaded is not None:
                    return loaded
        derivation = derive(robot, numeric=not parametric, simplify=simplify, max_joints=max_joints)
        source = generate_source(derivation, parametric=parametric, key=key)
        path = None
        if folder_fd is not None:
            try:
                write_bytes(name, _entry(key, source), mode=0o600, dir_fd=folder_fd)
                path = folder / name
            except OSError as exc:
                _distrust(folder, f"cannot be written ({exc})")
    finally:
        if folder_fd is not None:
            os.close(folder_fd)
    return _load(source, str(path or f"<pinarm generated {robot.name}>"), key, path, False)


# ------------------------------------------------------------------------------ the cache
_DIGEST = b"# pinarm cache entry, sha256 of the key and the source: "
_MAX_ENTRY_BYTES = 64 * 2**20
"""Larger cache files are not read (generated modules of 6 joints take well under 1 MB)."""


def _distrust(folder: Path, why: str, stacklevel: int = 3) -> None:
    """Warn the caller of :func:`compile_dynamics` (``stacklevel`` frames up) that the cache at
    ``folder`` is not used, and why."""
    warnings.warn(
        f"pinarm: the code cache {folder} {why}; working without the cache",
        CacheWarning,
        stacklevel=stacklevel,
    )


def _open_cache(folder: Path) -> int | None:
    """A descriptor of the cache folder (created 0700), or None (with a warning) when it is
    not a folder owned by the user that no one else can write."""
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        fd = os.open(folder, os.O_RDONLY | os.O_CLOEXEC | getattr(os, "O_DIRECTORY", 0))
    except OSError as exc:
        _distrust(folder, f"cannot be created or opened ({exc})", stacklevel=4)
        return None
    info = os.fstat(fd)
    why = None
    if info.st_uid != os.geteuid():
        why = f"belongs to uid {info.st_uid}, not to this user (uid {os.geteuid()})"
    elif info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        why = f"is writable by others (mode {stat.filemode(info.st_mode)}; chmod 700 it)"
    if why is not None:
        os.close(fd)
        _distrust(folder, why, stacklevel=4)
        return None
    return fd


def _digest_line(key: str, body: bytes) -> bytes:
    return _DIGEST + hashlib.sha256(key.encode() + b"\n" + body).hexdigest().encode()


def _entry(key: str, source: str) -> bytes:
    """The cache file of ``source``: a digest line, then the source."""
    body = source.encode("utf-8")
    return _digest_line(key, body) + b"\n" + body


def _read_entry(folder_fd: int, name: str, key: str) -> str | None:
    """The source in the cache file ``name`` if it is a regular file of the user's, writable by
    no one else, whose whole content matches its recorded digest for ``key``; else None."""
    try:
        fd = os.open(name, READ_NO_FOLLOW, dir_fd=folder_fd)
    except OSError as exc:  # missing, or a symbolic link (ELOOP): regenerate
        if not isinstance(exc, FileNotFoundError):
            log.info("code cache %s: not read (%s)", name, exc)
        return None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            why = "not a regular file"
        elif info.st_uid != os.geteuid():
            why = f"owned by uid {info.st_uid}"
        elif info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            why = f"writable by others ({stat.filemode(info.st_mode)})"
        elif info.st_size > _MAX_ENTRY_BYTES:
            why = f"{info.st_size} bytes"
        else:
            why = None
            data = fh.read(_MAX_ENTRY_BYTES + 1)
    if why is None:
        header, _, body = data.partition(b"\n")
        if not hmac.compare_digest(header, _digest_line(key, body)):
            why = "its content does not match its recorded digest"
        else:
            try:
                return body.decode("utf-8")
            except UnicodeDecodeError:
                why = "not UTF-8"
    log.info("code cache %s: not used (%s)", name, why)
    return None


def _trusted(
    source: str, path: Path, key: str, robot: Robot, parametric: bool
) -> GeneratedDynamics | None:
    """The verified cached ``source`` compiled and run once, or None if anything fails."""
    try:
        loaded = _load(source, str(path), key, path, True)
    except PinarmError as exc:  # a verified file that does not run: not pinarm's output
        warnings.warn(
            f"pinarm: the code cache file {path} passed its digest check but does not run "
            f"({exc.__cause__.__class__.__name__}: {exc.__cause__}); pinarm did not write it "
            "(anyone who can write the cache folder can): it is derived again and rewritten",
            CacheWarning,
            stacklevel=4,
        )
        return None
    try:
        if loaded.key != key or loaded.nq != robot.nq or loaded.name != robot.name:
            raise ValueError("the module's KEY, NQ or NAME differ from the robot's")
        _smoke_test(loaded, robot, parametric)
    except BaseException as exc:  # a cached file must never end the caller
        log.info("code cache %s: not used (%s: %s)", path.name, type(exc).__name__, exc)
        return None
    return loaded


def _smoke_test(dyn: GeneratedDynamics, robot: Robot, parametric: bool) -> None:
    """Run every function once: shapes, finite values, τ = M a + C v + g, the batch functions
    against the scalar ones and, with the robot's numbers, τ against Pinocchio's RNEA."""
    n = robot.nq
    rng = numpy.random.default_rng(0)
    q, v, a = (rng.uniform(-1.0, 1.0, n) for _ in range(3))
    extra = (rng.uniform(0.5, 1.5, len(dyn.parameters)),) if parametric else ()
    M, C, g, tau = dyn.M(q, *extra), dyn.C(q, v, *extra), dyn.g(q, *extra), dyn.tau(q, v, a, *extra)
    batch = (
        dyn.M_batch(q[None], *extra)[0],
        dyn.C_batch(q[None], v[None], *extra)[0],
        dyn.g_batch(q[None], *extra)[0],
        dyn.tau_batch(q[None], v[None], a[None], *extra)[0],
    )
    for single, many, shape in zip(
        (M, C, g, tau), batch, ((n, n), (n, n), (n,), (n,)), strict=True
    ):
        if not (single.shape == many.shape == shape and numpy.isfinite(single).all()):
            raise ValueError(f"a function returned shape {single.shape}, expected {shape}")
        _agree(single, many, "the batch and scalar functions")
    _agree(tau, M @ a + C @ v + g, "tau and M a + C v + g")
    if not parametric:
        _agree(tau, pin.rnea(robot.model, robot.model.createData(), q, v, a), "Pinocchio's rnea")


def _agree(x: numpy.ndarray, y: numpy.ndarray, what: str) -> None:
    if not numpy.allclose(x, y, rtol=1e-9, atol=1e-9 * max(1.0, float(numpy.abs(y).max()))):
        raise ValueError(f"the cached functions disagree with {what}")


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name) or "robot"
