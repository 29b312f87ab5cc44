"""Atomic file writing: everything kviewer writes goes to a temporary name beside the
target and is renamed into place only when complete and verified, so a failed, cancelled
or interrupted write never leaves a broken file (and never replaces a good one).

* :func:`check_output` looks at the target's folder *before* any work: missing, not a
  folder, not writable or read-only is a one-line OSError.
* :func:`atomic_path` yields a temporary path ``.kviewer-XXXX.part.<ext>`` (the extension
  in lower case, so a writer that dispatches on it accepts ``x.PNG``); on success the file
  is flushed to disk (fsync), checked (non-empty, and by the caller's ``verify``), then
  renamed; on any failure it is removed.
* :func:`write_atomic` writes bytes through Python's own I/O, whose every error (a full
  disk included) is an OSError, and checks the size that reached the disk.
* Temporary paths alive at any moment are kept in a registry; :func:`install_cleanup`
  (called by the command line) removes them on SIGINT, SIGTERM, SIGHUP and at exit.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import os
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator

from .text import format_bytes

__all__ = [
    "PART_PREFIX",
    "atomic_path",
    "check_output",
    "cleanup_partials",
    "default_file_mode",
    "free_bytes",
    "install_cleanup",
    "live_partials",
    "write_atomic",
]

PART_PREFIX = ".kviewer-"
PART_TAG_ENV = "KVIEWER_PART_TAG"

_live: set[str] = set()
_lock = threading.Lock()


def default_file_mode() -> int:
    """0666 less the process umask: the mode a plain open() would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def live_partials() -> list[str]:
    """The temporary files being written right now."""
    with _lock:
        return sorted(_live)


def part_prefix() -> str:
    """The prefix of this process's temporary files: ``.kviewer-``, plus the tag in
    KVIEWER_PART_TAG when a parent set one (the window does for the movies it runs in a
    separate process, so that it can remove what a crashed or killed one left)."""
    tag = os.environ.get(PART_TAG_ENV, "")
    return f"{PART_PREFIX}{tag}-" if tag.isalnum() else PART_PREFIX


def cleanup_partials() -> None:
    """Remove every temporary file still being written (safe to call from a signal
    handler or at exit: it only unlinks)."""
    with _lock:
        paths = list(_live)
        _live.clear()
    for p in paths:
        with contextlib.suppress(OSError):
            os.unlink(p)


_installed = False


def install_cleanup(signals: tuple[int, ...] | None = None) -> None:
    """On SIGINT, SIGTERM and SIGHUP: remove the temporary files, restore the default
    handler and exit with status 128 + signum (SystemExit, so ``finally`` blocks run);
    at exit: remove them too. Call once, from the main thread (the command line does)."""
    global _installed
    if _installed or threading.current_thread() is not threading.main_thread():
        return
    sigs = signals or tuple(
        getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)
    )

    def handler(signum, frame):  # noqa: ARG001
        cleanup_partials()
        signal.signal(signum, signal.SIG_DFL)  # a second signal ends the process at once
        raise SystemExit(128 + signum)

    for s in sigs:
        signal.signal(s, handler)
    atexit.register(cleanup_partials)
    _installed = True


def free_bytes(folder: str) -> int:
    """Bytes an unprivileged writer may still put in ``folder``'s file system."""
    st = os.statvfs(folder)
    return st.f_bavail * st.f_frsize


def _describe(exc: OSError) -> str:
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    if exc.errno == errno.EDQUOT:
        return "disk quota exceeded"
    if exc.errno == errno.EROFS:
        return "read-only file system"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    return exc.strerror or str(exc)


def check_output(path: str | os.PathLike, need_bytes: int = 0) -> str:
    """Check that ``path`` can be written, before any work is done: its folder exists, is
    a folder, is writable (tried with a real file, so read-only mounts and root's
    permissions are seen as they are) and has ``need_bytes`` free. Returns the absolute
    path; raises a one-line OSError."""
    path = os.fspath(path)
    if not path or path.endswith(os.sep):
        raise OSError(f"cannot write {path!r}: give a file name")
    full = os.path.abspath(path)
    folder = os.path.dirname(full)
    if not os.path.exists(folder):
        raise OSError(f"cannot write {path}: no such folder: {folder}")
    if not os.path.isdir(folder):
        raise OSError(f"cannot write {path}: {folder} is not a folder")
    if os.path.isdir(full):
        raise OSError(f"cannot write {path}: it is a folder")
    if os.path.exists(full) and not os.path.isfile(full):
        raise OSError(f"cannot write {path}: not a regular file")
    try:
        fd, probe = tempfile.mkstemp(prefix=PART_PREFIX, suffix=".probe", dir=folder)
    except OSError as exc:
        raise OSError(f"cannot write in {folder}: {_describe(exc)}") from None
    os.close(fd)
    os.unlink(probe)
    if need_bytes > 0:
        free = free_bytes(folder)
        if free < need_bytes:
            raise OSError(
                f"cannot write {path}: it needs {format_bytes(need_bytes)}, "
                f"only {format_bytes(free)} free in {folder}"
            )
    return full


def _fsync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(
    path: str | os.PathLike,
    verify: Callable[[str], None] | None = None,
    need_bytes: int = 0,
) -> Iterator[str]:
    """Yield a temporary path beside ``path`` with the same extension in lower case.
    When the block ends without an exception the file is synced to disk, must be
    non-empty and pass ``verify(tmp)`` (which raises OSError or ValueError), and is then
    renamed to ``path``; on any failure, or a signal, it is removed."""
    path = os.fspath(path)
    check_output(path, need_bytes)
    folder = os.path.dirname(os.path.abspath(path))
    ext = os.path.splitext(path)[1].lower()
    try:
        fd, tmp = tempfile.mkstemp(prefix=part_prefix(), suffix=".part" + ext, dir=folder)
    except OSError as exc:
        raise OSError(f"cannot write in {folder}: {_describe(exc)}") from None
    os.close(fd)
    with _lock:
        _live.add(tmp)
    try:
        yield tmp
        try:
            _fsync(tmp)  # a full disk may only show here (delayed allocation)
            size = os.path.getsize(tmp)
        except OSError as exc:
            raise OSError(f"cannot write {path}: {_describe(exc)}") from None
        if size == 0:
            raise OSError(f"cannot write {path}: nothing was written (is the disk full?)")
        if verify is not None:
            verify(tmp)
        os.chmod(tmp, default_file_mode())  # mkstemp's 0600 is not what a user expects
        os.replace(tmp, path)
    finally:
        with _lock:
            _live.discard(tmp)
        if os.path.exists(tmp):
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically; a full disk or any I/O error is a one-line
    OSError and leaves neither ``path`` nor a temporary file."""
    path = os.fspath(path)

    def same_size(tmp: str) -> None:
        if os.path.getsize(tmp) != len(data):
            raise OSError(f"cannot write {path}: the file on disk is incomplete")

    with atomic_path(path, verify=same_size, need_bytes=len(data)) as tmp:
        try:
            with open(tmp, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise OSError(f"cannot write {path}: {_describe(exc)}") from None
