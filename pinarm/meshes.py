"""Mesh files of a URDF and the files they reference, read only from the robot's own folders.

A URDF downloaded from anywhere names its visual meshes (``<mesh filename=...>``), and a mesh
names further files: the images of a Collada (.dae) file's ``<init_from>`` (Pinocchio's meshcat
loader embeds each as a texture), an .obj file's ``mtllib`` materials and their texture maps.
Every one of them is read only from below the URDF's folder or the package folders given to
:func:`pinarm.load` (``package_dirs``; example-robot-data's share folder for its robots), after
symbolic links are resolved. Anything else is refused (an error finding, a URDFError at load):
absolute paths elsewhere, ``../`` escapes, and every URI scheme (``file://``, ``http(s)://``,
``data:``...). A mesh file that does not exist, or a ``package://`` URI that resolves in none of
the folders, is a warning: the dynamics do not need it, only playback does.
"""

from __future__ import annotations

import functools
import os
import re
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import yourdfpy

from pinarm.errors import InputError, MeshWarning
from pinarm.urdf import Finding
from pinarm.validation import describe

__all__ = [
    "Reference",
    "advice",
    "embedded",
    "findings",
    "package_folders",
    "references",
    "roots",
    "unresolved",
    "warn_unresolved",
]

_PACKAGE = "package://"
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]+:")
_MTL_MAPS = ("map_", "bump", "disp", "decal", "refl", "norm")


@dataclass(frozen=True)
class Reference:
    """One file named by a URDF's visual mesh or by a mesh.

    Attributes:
        link: the link whose ``<visual>`` it belongs to.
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
        if resolved.is_file():
            return resolved, "", ""
    where = ", ".join(str(c) for c in candidates)
    if name.startswith(_PACKAGE):
        return None, "warning", f"{name!r} resolves in no package folder (looked for {where})"
    return None, "warning", f"{name!r}: no such file ({where})"


def _folders(allowed: Sequence[Path]) -> str:
    return ", ".join(str(p) for p in allowed)


@functools.lru_cache(maxsize=512)
def _named(path: Path, stamp: tuple[int, int]) -> tuple[str, ...]:
    """The file names a mesh file references (``stamp``: its mtime and size, for the cache)."""
    suffix = path.suffix.lower()
    if suffix == ".dae":
        try:
            # The same parser as Pinocchio's meshcat loader, so that entities expand alike; the
            # image files are the <init_from> of <library_images> (elsewhere it names an id).
            tree = ET.parse(path)
        except ET.ParseError:
            return ()
        return tuple(
            (element.text or "").strip()
            for library in tree.iter()
            if _local_tag(library) == "library_images"
            for element in library.iter()
            if _local_tag(element) == "init_from"
        )
    if suffix in (".obj", ".mtl"):
        names = []
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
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
    parsed: yourdfpy.URDF, urdf: str | Path, package_dirs: Iterable[str | Path]
) -> list[Reference]:
    """Every visual mesh of the URDF and every file those meshes reference, resolved and judged.

    Args:
        parsed: the URDF (:func:`pinarm.urdf.read`).
        urdf: its file.
        package_dirs: folders where ``package://NAME/...`` resolves (each holds ``NAME/``).
    """
    dirs = [Path(p).resolve() for p in package_dirs]
    allowed = roots(urdf, dirs)
    base = Path(urdf).resolve().parent
    out: list[Reference] = []
    for link in parsed.robot.links:
        for visual in link.visuals:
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
