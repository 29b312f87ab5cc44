"""A session opened from the page: a JSON session or a PNG kviewer wrote, read in memory.

The upload is bounded (:data:`MAX_UPLOAD_BYTES`) and never written to disk: the PNG's
session chunk is read from an anonymous in-memory file (``memfd``) by the same reader
:meth:`Session.load` uses, and the JSON by :meth:`Session.from_json`, so a file
opened in the browser gets the same checks and the same refusals as one opened in the
window. The client's file name is only shown, never used as a path.
"""

from __future__ import annotations

import os

from ..core.provenance import PNG_SIGNATURE, png_session_text
from ..core.session import MAX_SESSION_BYTES, Session
from .rules import MAX_UPLOAD_BYTES

__all__ = ["session_from_upload"]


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
