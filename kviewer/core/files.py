"""Atomic file writing: everything kviewer writes goes to a temporary name beside the
target and is renamed into place only when complete, so a failed or cancelled write
never leaves a broken file (and never replaces a good one)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator

__all__ = ["atomic_path", "default_file_mode", "write_atomic"]


def default_file_mode() -> int:
    """0666 less the process umask: the mode a plain open() would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path with the same extension; rename it to ``path`` on success,
    remove it on any failure."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(folder):
        raise OSError(f"no such folder: {folder}")
    ext = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(prefix=".kviewer-", suffix=".part" + ext, dir=folder)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, default_file_mode())  # mkstemp's 0600 is not what a user expects
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
