"""A session opened from the page: a JSON session or a PNG kviewer wrote, read in memory.

The upload is bounded (:data:`MAX_UPLOAD_BYTES`) and never written to disk: the PNG's
session chunk is read from an anonymous in-memory file (``memfd``) by the same reader
:meth:`Session.load` uses, and the JSON by :meth:`Session.from_json`, so a file
opened in the browser gets the same checks and the same refusals as one opened in the
window. The client's file name is only shown, never used as a path.
"""

from __future__ import annotations

import os

from ..core.pipeline import estimate_net
from ..core.provenance import PNG_SIGNATURE, png_session_text
from ..core.session import MAX_SESSION_BYTES, Session

__all__ = [
    "MAX_NET_BYTES",
    "MAX_NET_SECONDS",
    "MAX_UPLOAD_BYTES",
    "check_size",
    "session_from_upload",
]

MAX_UPLOAD_BYTES = 2**20
"""Largest file taken from a browser (1 MiB): a session has a few kilobytes, a kviewer
PNG of the default size a few hundred."""
MAX_NET_SECONDS = 2.0  # a net estimated above this is refused: the machine is shared
MAX_NET_BYTES = 512 * 2**20


def session_from_upload(data: bytes) -> Session:
    """The session in an uploaded file (JSON text, or a PNG carrying one); ValueError with
    a one-line reason for anything else."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise ValueError("no file was received")
    data = bytes(data)
    if len(data) > MAX_UPLOAD_BYTES:
        raise ValueError(
            f"the file has {len(data)} bytes; at most {MAX_UPLOAD_BYTES} (1 MiB) are taken"
        )
    if not data:
        raise ValueError("the file is empty")
    if not data.startswith(PNG_SIGNATURE):
        return Session.from_json(data)
    fd = os.memfd_create("kviewer-upload", os.MFD_CLOEXEC)
    try:
        os.write(fd, data)
        os.lseek(fd, len(PNG_SIGNATURE), os.SEEK_SET)
        text = png_session_text(fd, MAX_SESSION_BYTES)
    finally:
        os.close(fd)
    return Session.from_json(text)


def check_size(s: Session) -> None:
    """Refuse a net too large for a machine a class shares (ValueError with its estimate:
    the desktop app asks first instead)."""
    seconds, nbytes = estimate_net(s.n, len(s.chain) + 1)
    if seconds > MAX_NET_SECONDS or nbytes > MAX_NET_BYTES:
        nx, ny = s.cells
        raise ValueError(
            f"a net of {nx} x {ny} cells is too large for the web view (about "
            f"{seconds:.1f} s and {nbytes / 2**20:.0f} MiB; at most {MAX_NET_SECONDS:g} s "
            f"and {MAX_NET_BYTES // 2**20} MiB): open it in the desktop app"
        )
