"""Writing files atomically: every export goes to a temporary name beside the target
and is renamed into place only when complete, so a failed or cancelled export leaves no
broken file behind."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator

__all__ = ["atomic_path"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path with the same extension; rename it to ``path`` on success."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(folder):
        raise OSError(f"no such folder: {folder}")
    ext = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(prefix=".kviewer-", suffix=".part" + ext, dir=folder)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
