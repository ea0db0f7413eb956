"""Files: reading those other people made (regular files only, never more bytes than asked
for), and writing shade's own atomically (atomic_write).

A FIFO, a device or a socket can block an open() or a read() forever, or never end (/dev/zero).
So every file shade reads from a path it was given, or found named in another file (a mesh's MTL,
textures and buffers, a PNG's record, a scene, an @list), is opened without blocking and checked
with fstat before a byte is read.
"""
from __future__ import annotations

import errno
import os
import stat
import tempfile

from .errors import ShadeError


class NotRegular(OSError):
    """A path that is a FIFO, device, socket or folder: reading it could block or never end."""


def open_regular(path, label: str | None = None):
    """A binary file object for `path` (symlinks followed) when it is a regular file; NotRegular
    otherwise, raised at once (the open does not block). Other OSErrors pass through."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise NotRegular(f"{label or os.fspath(path)} is not a regular file (a FIFO, device or socket?)")
    except BaseException:
        os.close(fd)
        raise
    return os.fdopen(fd, "rb")


def read_regular(path, limit: int) -> bytes:
    """At most limit + 1 bytes of a regular file (open_regular): a result longer than `limit`
    says the file is over it, without reading the rest."""
    with open_regular(path) as f:
        return f.read(limit + 1)


def open_own(path, flags: int, create: bool = True) -> int:
    """A descriptor for a file shade keeps in a folder it writes to (OUTDIR's manifest and lock),
    opened with `flags` (and created when missing, with `create`): never through a symbolic link
    (a planted link would aim the write elsewhere), never a FIFO or device. NotRegular otherwise."""
    try:
        fd = os.open(path, flags | (os.O_CREAT if create else 0) | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_NONBLOCK", 0), 0o666)
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.ENXIO):  # a symbolic link; a FIFO nobody reads
            raise NotRegular(f"{os.fspath(path)} is a symbolic link, a FIFO or a device, not a file shade "
                             "made") from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise NotRegular(f"{os.fspath(path)} is not a regular file (a FIFO, device or socket?)")
    return fd


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str, write, to_path: bool = False) -> None:
    """write(f) into a temporary file beside `path`, then rename it over `path`; a failure leaves
    no temporary file and any old `path` intact. to_path: write(name) gets the temporary file's
    name instead, for writers that open it themselves (it keeps the extension of `path`)."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".",
                                   suffix=os.path.splitext(path)[1] if to_path else ".part", dir=folder)
    except OSError as exc:
        raise ShadeError(f"cannot write into {folder}: {exc.strerror}") from exc
    try:
        if to_path:
            os.close(fd)
            write(tmp)
        else:
            with os.fdopen(fd, "wb") as f:
                write(f)
        os.chmod(tmp, os.stat(path).st_mode & 0o7777 if os.path.exists(path) else 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise ShadeError(f"cannot write {path}: {exc.strerror or exc}") from exc
        raise
