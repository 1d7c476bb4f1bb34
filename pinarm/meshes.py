"""Mesh files of a URDF and the files they reference, read only from the robot's own folders.

A URDF downloaded from anywhere names its visual meshes (``<mesh filename=...>``), and a mesh
names further files: the images of a Collada (.dae) file's ``<init_from>`` (Pinocchio's meshcat
loader embeds each as a texture), an .obj file's ``mtllib`` materials and their texture maps.
Every one of them is read only from below the URDF's folder or the package folders given to
:func:`pinarm.load` (``package_dirs``; example-robot-data's share folder for its robots), after
symbolic links are resolved. Anything else is refused (an error finding, a URDFError at load):
absolute paths elsewhere, ``../`` escapes, and every URI scheme (``file://``, ``http(s)://``,
``data:``...), and anything but a regular file (a named pipe, a device, a folder). A mesh file
that does not exist, a ``package://`` URI that resolves in none of the folders, or a file larger
than :data:`MAX_FILE_BYTES` is a warning: the dynamics do not need it, only playback does.

Check what is used: playback never hands a path to a loader. It reads every mesh and texture
itself with :func:`read` (the same checks again at the time of reading, on the file actually
opened, size-capped) and gives meshcat only those bytes; a Collada file's images are the
``<init_from>`` elements of its ``<library_images>`` (:func:`collada_images`), their text taken
as written (the name the browser's loader looks up), the same names that ``pinarm check`` and
:func:`pinarm.load` judged. Other tags (``<init_from_x>``) are never read.
"""

from __future__ import annotations

import functools
import os
import re
import stat
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin
import yourdfpy

from pinarm.errors import InputError, MeshWarning, ResourceLimitError, URDFError
from pinarm.files import READ_NO_FOLLOW, file_kind
from pinarm.urdf import Finding, quiet
from pinarm.urdf_canonical import CanonicalURDF
from pinarm.validation import describe

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_TOTAL_BYTES",
    "Budget",
    "Reference",
    "advice",
    "build_geometry",
    "collada_images",
    "embedded",
    "findings",
    "images",
    "package_folders",
    "read",
    "references",
    "roots",
    "unresolved",
    "warn_unresolved",
]

MAX_FILE_BYTES = 64 * 2**20
"""Largest mesh, material or texture file pinarm reads [bytes] (64 MiB; example-robot-data's
largest mesh has 29 MB)."""
MAX_TOTAL_BYTES = 256 * 2**20
"""Most bytes of mesh and texture files one playback scene reads and embeds [bytes] (256 MiB;
the Panda's visual meshes have 11 MB)."""

_PACKAGE = "package://"
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]+:")
_MTL_MAPS = ("map_", "bump", "disp", "decal", "refl", "norm")


@dataclass(frozen=True)
class Reference:
    """One file named by a URDF's visual mesh or by a mesh.

    Attributes:
        link: the link whose ``<visual>`` (or ``<collision>``) it belongs to.
        mesh: the mesh as the URDF names it (``package://...`` or a path).
        name: the referenced path as written (the mesh itself, or a texture or material).
        path: the file it resolves to (symbolic links resolved), or None.
        source: the mesh or material file that names it (None for the URDF's mesh itself).
        severity: ``"error"`` (outside the allowed folders, or a URI), ``"warning"`` (the file
            does not exist) or ``""`` (fine).
        problem: what is wrong, in words ("" when fine).
    """

    link: str
    mesh: str
    name: str
    path: Path | None
    source: Path | None
    severity: str
    problem: str

    def finding(self) -> Finding:
        """This reference's problem as a finding of ``pinarm check``, naming link, mesh and path."""
        where = f"link {self.link!r} mesh {self.mesh!r}"
        if self.name != self.mesh:
            where += f" reference {self.name!r}"
        return Finding(self.severity, where, self.problem)


def package_folders(value: str | Path | Iterable[str | Path] | None) -> tuple[Path, ...]:
    """``package_dirs`` as resolved folders: None, one folder or several; InputError for a
    value that is not, or a folder that does not exist."""
    if value is None:
        return ()
    items = [value] if isinstance(value, str | Path) else value
    try:
        paths = tuple(Path(p) for p in items)
    except TypeError:
        raise InputError("package_dirs", "a folder or a list of folders", describe(value)) from None
    for p in paths:
        if not p.is_dir():
            raise InputError("package_dirs", "existing folders", str(p), "no such folder")
    return tuple(p.resolve() for p in paths)


def roots(urdf: str | Path, package_dirs: Iterable[str | Path]) -> tuple[Path, ...]:
    """The folders files may be read from: the URDF's own and the package folders (resolved)."""
    out = [Path(urdf).resolve().parent]
    out += [Path(p).resolve() for p in package_dirs]
    return tuple(dict.fromkeys(out))


def _inside(path: Path, allowed: Sequence[Path]) -> bool:
    return any(path == root or path.is_relative_to(root) for root in allowed)


def _resolve(
    name: str, base: Path, package_dirs: Sequence[Path], allowed: Sequence[Path]
) -> tuple[Path | None, str, str]:
    """(resolved path or None, severity, problem) of a name relative to ``base``."""
    if name.startswith(_PACKAGE):
        rest = name[len(_PACKAGE) :]
        candidates = [Path(os.path.normpath(d / rest)) for d in package_dirs]
        if not candidates:
            return None, "warning", f"{name!r}: no package folder is given (package_dirs)"
    elif _SCHEME.match(name):
        return None, "error", f"{name!r}: a URI is refused; only files below {_folders(allowed)}"
    else:
        candidates = [base / name]
    for candidate in candidates:
        resolved = candidate.resolve()
        if not _inside(resolved, allowed):
            return (
                None,
                "error",
                f"{name!r} resolves to {resolved}, outside the robot's folders "
                f"{_folders(allowed)}: refused",
            )
        try:
            info = resolved.stat()
        except OSError:
            continue
        if not stat.S_ISREG(info.st_mode):
            kind = file_kind(info.st_mode)
            return None, "error", f"{name!r} resolves to {resolved}, {kind}: refused"
        if info.st_size > MAX_FILE_BYTES:
            return None, "warning", f"{name!r}: {_too_large(resolved, info.st_size)}"
        return resolved, "", ""
    where = ", ".join(str(c) for c in candidates)
    if name.startswith(_PACKAGE):
        return None, "warning", f"{name!r} resolves in no package folder (looked for {where})"
    return None, "warning", f"{name!r}: no such file ({where})"


def _folders(allowed: Sequence[Path]) -> str:
    return ", ".join(str(p) for p in allowed)


def _too_large(path: Path, size: int) -> str:
    return (
        f"{path} has {size} bytes ({size / 2**20:.4g} MiB), more than the limit of "
        f"{MAX_FILE_BYTES / 2**20:.4g} MiB per mesh or texture file (pinarm.meshes.MAX_FILE_BYTES)"
    )


def read(path: str | Path, allowed: Sequence[Path]) -> bytes:
    """The content of the mesh, material or texture file ``path``, checked on the file opened.

    The path is resolved (symbolic links followed) and must lie below one of the ``allowed``
    folders; the file opened (without following a link planted since) must be a regular file
    (not a named pipe, a device or a folder), still below those folders (the kernel's name of
    the open file, where it gives one) and of at most :data:`MAX_FILE_BYTES`.

    Raises:
        URDFError: naming the file: outside the folders, not a regular file, unreadable.
        ResourceLimitError: larger than :data:`MAX_FILE_BYTES` (the size and the limit in the
            message).
    """
    resolved = Path(path).resolve()
    if not _inside(resolved, allowed):
        raise URDFError(str(path), f"resolves to {resolved}, outside {_folders(allowed)}: refused")
    try:
        fd = os.open(resolved, READ_NO_FOLLOW)
    except OSError as exc:
        raise URDFError(str(path), f"cannot be read ({exc})") from None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = file_kind(info.st_mode)
            raise URDFError(str(path), f"{resolved} is {kind}: refused")
        opened = _opened(fd)
        if opened is not None and not _inside(opened, allowed):
            raise URDFError(str(path), f"the file opened is {opened}, outside: refused")
        if info.st_size > MAX_FILE_BYTES:
            raise ResourceLimitError(
                "bytes",
                _too_large(resolved, info.st_size),
                info.st_size,
                f"{MAX_FILE_BYTES} bytes per file",
            )
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:  # it grew since fstat
        raise ResourceLimitError(
            "bytes", _too_large(resolved, len(data)), len(data), f"{MAX_FILE_BYTES} bytes per file"
        )
    return data


def _opened(fd: int) -> Path | None:
    """The path of the open file ``fd`` as the kernel names it (Linux), or None."""
    try:
        return Path(os.readlink(f"/proc/self/fd/{fd}"))
    except OSError:
        return None


def collada_images(data: bytes) -> tuple[str, ...]:
    """The image files a Collada document names: the text of every ``<init_from>`` inside
    ``<library_images>`` (any namespace), as written (``textContent``, what three.js's loader
    requests); elsewhere ``<init_from>`` names an image id. () for a document that does not
    parse."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError:
        return ()
    return tuple(
        "".join(element.itertext())
        for library in root.iter()
        if _local_tag(library) == "library_images"
        for element in library.iter()
        if _local_tag(element) == "init_from"
    )


@dataclass
class Budget:
    """The bytes of mesh and texture files one scene has read, held to ``limit``.

    Attributes:
        limit: the most bytes [bytes] (default :data:`MAX_TOTAL_BYTES`).
        spent: the bytes read so far [bytes].
    """

    limit: int = MAX_TOTAL_BYTES
    spent: int = 0

    def read(self, path: str | Path, allowed: Sequence[Path]) -> bytes:
        """:func:`read` of ``path``, counted; ResourceLimitError past the limit."""
        data = read(path, allowed)
        self.spent += len(data)
        if self.spent > self.limit:
            raise ResourceLimitError(
                "bytes of mesh and texture files",
                f"the scene's files reach {self.spent} bytes ({self.spent / 2**20:.4g} MiB) "
                f"with {path}",
                self.spent,
                f"{self.limit} bytes ({self.limit / 2**20:.4g} MiB) per scene "
                "(pinarm.meshes.MAX_TOTAL_BYTES)",
            )
        return data


def images(
    mesh: Path, data: bytes, allowed: Sequence[Path], budget: Budget
) -> dict[str, tuple[Path, bytes]]:
    """The images the Collada file ``mesh`` (its resolved path; ``data``, its content) names,
    by name as written: each resolved against the mesh's folder, judged as :func:`references`
    judges it and read with :func:`read` (URDFError naming the mesh for one that is refused or
    missing)."""
    out: dict[str, tuple[Path, bytes]] = {}
    for name in collada_images(data):
        if not name or name in out:
            continue
        found, _, problem = _resolve(name, mesh.parent, (), allowed)
        if found is None:
            raise URDFError(str(mesh), f"texture {problem}")
        out[name] = found, budget.read(found, allowed)
    return out


@functools.lru_cache(maxsize=512)
def _named(path: Path, stamp: tuple[int, int]) -> tuple[str, ...]:
    """The file names a mesh file references (``stamp``: its mtime and size, for the cache)."""
    suffix = path.suffix.lower()
    if suffix == ".dae":
        return collada_images(read(path, [path.parent]))
    if suffix in (".obj", ".mtl"):
        names = []
        for line in read(path, [path.parent]).decode("utf-8", errors="replace").splitlines():
            words = line.split()
            if not words:
                continue
            if words[0] == "mtllib" and suffix == ".obj":
                names += words[1:]
            elif suffix == ".mtl" and words[0].lower().startswith(_MTL_MAPS):
                names.append(words[-1])
        return tuple(names)
    return ()


def _local_tag(element: ET.Element) -> str:
    return str(element.tag).rsplit("}", 1)[-1]


def _stamp(path: Path) -> tuple[int, int]:
    stat = path.stat()
    return stat.st_mtime_ns, stat.st_size


def references(
    parsed: yourdfpy.URDF,
    urdf: str | Path,
    package_dirs: Iterable[str | Path],
    kind: str = "visuals",
) -> list[Reference]:
    """Every visual mesh of the URDF and every file those meshes reference, resolved and judged.

    Args:
        parsed: the URDF (:func:`pinarm.urdf.read`).
        urdf: its file.
        package_dirs: folders where ``package://NAME/...`` resolves (each holds ``NAME/``).
        kind: ``"visuals"`` (``<visual>`` meshes) or ``"collisions"`` (``<collision>`` meshes).
    """
    dirs = [Path(p).resolve() for p in package_dirs]
    allowed = roots(urdf, dirs)
    base = Path(urdf).resolve().parent
    out: list[Reference] = []
    for link in parsed.robot.links:
        for visual in getattr(link, kind):
            mesh = visual.geometry.mesh if visual.geometry is not None else None
            if mesh is None or mesh.filename is None:
                continue
            path, severity, problem = _resolve(mesh.filename, base, dirs, allowed)
            out.append(
                Reference(link.name, mesh.filename, mesh.filename, path, None, severity, problem)
            )
            pending = [path] if path is not None else []
            seen: set[Path] = set()
            while pending:  # a mesh, then its materials, then their textures
                current = pending.pop()
                if current in seen:
                    continue
                seen.add(current)
                for name in _named(current, _stamp(current)):
                    if not name:
                        continue
                    found, severity, problem = _resolve(name, current.parent, (), allowed)
                    out.append(
                        Reference(link.name, mesh.filename, name, found, current, severity, problem)
                    )
                    if found is not None and found.suffix.lower() == ".mtl":
                        pending.append(found)
    return out


def embedded(references: Iterable[Reference]) -> tuple[Path, ...]:
    """The files meshcat playback embeds: the meshes and the images their Collada files name."""
    return tuple(
        dict.fromkeys(
            r.path
            for r in references
            if r.path is not None and (r.source is None or r.source.suffix.lower() == ".dae")
        )
    )


def findings(
    parsed: yourdfpy.URDF, urdf: str | Path, package_dirs: Iterable[str | Path] = ()
) -> list[Finding]:
    """The problems of :func:`references` as findings (errors and warnings)."""
    return [r.finding() for r in references(parsed, urdf, package_dirs) if r.severity]


def unresolved(references: Iterable[Reference]) -> list[Reference]:
    """The references that resolve to no file (the warnings of :func:`references`)."""
    return [r for r in references if r.severity == "warning"]


def advice(missing: Sequence[Reference]) -> str:
    """One short message about unresolved references: the first, how many, and the fix."""
    first = missing[0]
    more = f" ({len(missing)} files in all)" if len(missing) > 1 else ""
    text = f"link {first.link!r}: {first.problem}{more}. "
    if first.name.startswith(_PACKAGE):
        package, _, rest = first.name[len(_PACKAGE) :].partition("/")
        text += (
            f"Pass package_dirs=DIR (the command line: --package-dir DIR) where DIR holds the "
            f"package folder, DIR/{package}/{rest}"
        )
    else:
        text += "Put the file there, or correct the URDF's <mesh filename>"
    return text + (
        "; or draw the robot without meshes: export_html(..., meshes=False), "
        "`pinarm play --no-meshes`."
    )


def warn_unresolved(references: Sequence[Reference], stacklevel: int = 3) -> None:
    """Warn (:class:`~pinarm.errors.MeshWarning`) when some references resolve to no file."""
    missing = unresolved(references)
    if missing:
        message = "the robot loads, but its playback needs the meshes: " + advice(missing)
        warnings.warn(MeshWarning(message, missing[0].name, len(missing)), stacklevel=stacklevel)


def build_geometry(
    model: pin.Model,
    document: CanonicalURDF,
    kind: pin.GeometryType,
    urdf: str | Path,
    package_dirs: Iterable[str | Path],
) -> pin.GeometryModel:
    """Pinocchio's visual or collision geometry of ``model``, built from the canonical document's
    text (never the file), every mesh it resolved checked to lie below the robot's folders.

    Raises:
        URDFError: Pinocchio cannot build it, or resolved a mesh outside :func:`roots`.
    """
    what = "visual" if kind == pin.GeometryType.VISUAL else "collision"
    dirs = [str(p) for p in package_dirs]
    try:
        with quiet():
            geometry = pin.buildGeomFromUrdfString(model, document.text, kind, package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        raise URDFError(str(urdf), f"cannot load the {what} geometry: {exc}") from None
    allowed = roots(urdf, package_dirs)
    for g in geometry.geometryObjects:
        # Primitives carry their shape's name ("BOX"); a mesh, the file Pinocchio resolved.
        resolved = Path(g.meshPath).resolve() if "/" in g.meshPath else None
        if resolved is not None and not any(resolved.is_relative_to(r) for r in allowed):
            raise URDFError(
                str(urdf),
                f"Pinocchio resolved the {what} mesh of {g.name!r} to {resolved}, outside the "
                f"robot's folders {', '.join(map(str, allowed))}: refused",
            )
    return geometry
