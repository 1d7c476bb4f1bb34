"""Files pinarm writes: never through a symbolic link it did not create, never truncating one.

Every writer of pinarm (the tour's pages, figures and results, HTML playbacks, ``.npz``
trajectories, the symbolic code cache) goes through this module:

* :func:`write_bytes`, :func:`write_text` and :func:`writer` put the content into a new
  temporary file in the destination's folder, opened with ``O_CREAT | O_EXCL | O_NOFOLLOW``
  (neither an existing file nor a planted symbolic link can be opened that way), and rename it
  over the destination with :func:`os.replace`, which replaces a symbolic link itself, never its
  target. So no existing file is opened for writing, let alone truncated (a hard link to the old
  file keeps the old content), and a reader sees the old file or the whole new one. On an error
  the temporary file is removed and the destination is left as it was.
* the destination must be absent, a regular file or a symbolic link (``lstat``, checked before
  the temporary file is made and again just before the rename): a device (``/dev/full``,
  ``/dev/null``), a named pipe, a socket or a folder in its place is refused (``EEXIST``;
  ``EISDIR`` for a folder), so that writing as root never replaces one of them by a file. A
  symbolic link is replaced by the file (the link itself, never its target, as above).
* :func:`make_folder` creates a folder pinarm writes into and refuses a symbolic link (or a
  file) in its place: what pinarm writes lands where its name says.

The folder of a destination is opened once and the temporary file is created and renamed
relative to that descriptor (``dir_fd``), so swapping the folder for a link between the steps
does not redirect the write. Errors are :class:`OSError`; the public writers of pinarm turn them
into :class:`~pinarm.errors.InputError` naming their ``path`` argument.
"""

from __future__ import annotations

import errno
import os
import secrets
import stat
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import BinaryIO

__all__ = ["READ_NO_FOLLOW", "file_kind", "make_folder", "write_bytes", "write_text", "writer"]

_NEW = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC | getattr(os, "O_NOFOLLOW", 0)
_FOLDER = os.O_RDONLY | os.O_CLOEXEC | getattr(os, "O_DIRECTORY", 0)


def make_folder(path: str | os.PathLike[str]) -> Path:
    """Create the folder ``path`` (and its parents) unless it exists; return it.

    Raises:
        OSError: ``path`` is a symbolic link (``ELOOP``) or not a folder (``ENOTDIR``), or it
            cannot be created.
    """
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    mode = os.lstat(path).st_mode
    if stat.S_ISLNK(mode):
        raise OSError(errno.ELOOP, "a symbolic link in place of a folder pinarm writes into", path)
    if not stat.S_ISDIR(mode):
        raise OSError(errno.ENOTDIR, "not a folder", path)
    return path


@contextmanager
def writer(
    path: str | os.PathLike[str], *, mode: int = 0o666, dir_fd: int | None = None
) -> Iterator[BinaryIO]:
    """A binary file to write ``path``'s new content into; published when the block ends.

    Args:
        path: the destination (relative to ``dir_fd`` when given: a name in that folder).
        mode: permission bits of the new file (the umask applies).
        dir_fd: an open descriptor of the destination's folder (default: its parent folder).

    Raises:
        OSError: the folder cannot be opened or written, or the destination is something other
            than a regular file or a symbolic link (a device, a named pipe, a folder...).
    """
    path = Path(path)
    folder = os.open(path.parent, _FOLDER) if dir_fd is None else os.dup(dir_fd)
    try:
        _replaceable(path, folder)
        for _ in range(100):
            temporary = f".{path.name[:64]}.{secrets.token_hex(6)}.tmp"
            try:
                fd = os.open(temporary, _NEW, mode, dir_fd=folder)
                break
            except FileExistsError:
                continue
        else:  # pragma: no cover - 100 collisions of 48 random bits
            raise OSError(errno.EEXIST, "no free temporary name", str(path.parent))
        try:
            with os.fdopen(fd, "wb") as fh:
                yield fh
            _replaceable(path, folder)
            os.replace(temporary, path.name, src_dir_fd=folder, dst_dir_fd=folder)
        except BaseException:
            with suppress(FileNotFoundError):
                os.unlink(temporary, dir_fd=folder)
            raise
    finally:
        os.close(folder)


def _replaceable(path: Path, folder: int) -> None:
    """Refuse (OSError EEXIST) a destination that exists and is neither a regular file nor a
    symbolic link (``lstat``, relative to the open ``folder``)."""
    try:
        mode = os.lstat(path.name, dir_fd=folder).st_mode
    except FileNotFoundError:
        return
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        kind = file_kind(mode)
        code = errno.EISDIR if stat.S_ISDIR(mode) else errno.EEXIST
        raise OSError(code, f"{kind} is in place of the file to write: refused", str(path))


_KINDS = {
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFIFO: "a named pipe",
    stat.S_IFSOCK: "a socket",
    stat.S_IFDIR: "a folder",
}

READ_NO_FOLLOW = os.O_RDONLY | os.O_CLOEXEC | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0)
"""``os.open`` flags for reading a file pinarm checked: never through a symbolic link, never
blocking on a named pipe (its ``fstat`` then refuses it)."""


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` that is not a regular file is, for messages ("a named
    pipe", "a character device"...)."""
    return _KINDS.get(stat.S_IFMT(mode), "not a regular file")


def write_bytes(
    path: str | os.PathLike[str], data: bytes, *, mode: int = 0o666, dir_fd: int | None = None
) -> Path:
    """Replace ``path`` by a file holding ``data`` (see :func:`writer`); return the path."""
    with writer(path, mode=mode, dir_fd=dir_fd) as fh:
        fh.write(data)
    return Path(path)


def write_text(
    path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8", mode: int = 0o666
) -> Path:
    """Replace ``path`` by a file holding ``text`` (see :func:`writer`); return the path."""
    return write_bytes(path, text.encode(encoding), mode=mode)
