"""Provenance: every picture, movie and mesh kviewer writes carries the session it shows,
so that the file itself can be opened again as that exact scene.

* PNG: an iTXt chunk with keyword :data:`SESSION_KEY` holding the session's JSON
  (written by :func:`png_bytes`, read by :func:`png_session_text`, both on Pillow;
  :meth:`kviewer.core.session.Session.load` calls the reader for a file that starts with
  the PNG signature: only the chunk headers and text chunks are read, the image data are
  skipped). A PNG with two different sessions is refused as ambiguous.
* MP4: the container's ``comment`` tag; GIF: a comment extension; VTP / VTS: a string
  field-data array named :data:`SESSION_KEY`; PLY and OBJ: a comment line; glTF: the
  asset's ``extras`` (see :mod:`kviewer.scene.export` and :mod:`kviewer.scene.movie`).
* HTML (the interactive scene, :mod:`kviewer.scene.html`): a ``<script
  type="application/json" id="kviewer-session">`` element first in the page's head, read
  here by :func:`html_session_text` from the top of the page only.

numpy and Pillow: no Qt, no VTK.
"""

from __future__ import annotations

import io
import os
import re
import struct
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image
from PIL.PngImagePlugin import PngInfo, PngStream

from .files import write_atomic

if TYPE_CHECKING:
    from .session import Session

__all__ = [
    "MAX_PNG_BYTES",
    "PNG_SIGNATURE",
    "SESSION_KEY",
    "html_session_text",
    "is_html_page",
    "is_picture",
    "png_bytes",
    "png_session_text",
    "save_png",
]

SESSION_KEY = "kviewer-session"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MAX_PNG_BYTES = 64 * 2**20
"""Largest PNG read for its session (64 MiB): a 16384 px picture is smaller; only its
chunk headers and its text chunks are read."""

_TEXT_CHUNKS = (b"tEXt", b"iTXt", b"zTXt")
_HTML_SESSION = re.compile(
    rb'<script type="application/json" id="kviewer-session">(.*?)</script>', re.DOTALL
)
HTML_TOP = 2**16
"""What precedes the session in a page kviewer wrote (its doctype and head), at most."""


def _read_exact(fd: int, n: int) -> bytes:
    out = bytearray()
    while len(out) < n:
        chunk = os.read(fd, n - len(out))
        if not chunk:
            break
        out += chunk
    return bytes(out)


def png_bytes(img: np.ndarray, session: Session | None = None) -> bytes:
    """An RGB(A) uint8 image, array of shape (h, w, 3 or 4), as PNG bytes; with
    ``session``, its JSON in an iTXt chunk :data:`SESSION_KEY`, so that the picture opens
    as the scene it shows (:func:`png_session_text`). RuntimeError for an array that is
    no picture (what a renderer that failed returns)."""
    img = np.asarray(img)
    if img.ndim != 3 or img.shape[2] not in (3, 4) or img.dtype != np.uint8 or img.size == 0:
        raise RuntimeError(f"the renderer returned no picture (array {img.shape}, {img.dtype})")
    info = None
    if session is not None:
        info = PngInfo()
        info.add_itxt(SESSION_KEY, session.to_json())
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG", pnginfo=info)
    return buf.getvalue()


def save_png(img: np.ndarray, path: str, session: Session | None = None) -> None:
    """Write an image as PNG atomically (any case of extension: ``x.PNG`` too), with
    ``session`` in it when given (see :func:`png_bytes`)."""
    write_atomic(path, png_bytes(img, session))


def png_session_text(fd: int, limit: int) -> bytes:
    """The session JSON (UTF-8 bytes, at most ``limit``) in the PNG open at ``fd`` (its
    position just after the 8-byte signature). Every chunk up to IEND is looked at
    (Pillow's chunk reader decodes, decompresses and checks the text chunks; the others,
    the image data among them, are skipped): ValueError with a one-line reason for a
    truncated or corrupt PNG, a bad checksum, no kviewer session in it, or two different
    ones (which one the picture shows is ambiguous, so neither is taken). A PNG cut short
    after its session chunk still gives that session (the picture is damaged, not the
    session)."""
    key = SESSION_KEY.encode("latin-1")
    found: bytes | None = None
    with open(fd, "rb", closefd=False) as fh:
        stream = PngStream(fh)
        while True:
            try:
                kind, pos, length = stream.read()
            except (SyntaxError, struct.error):  # fewer than 8 bytes, or no chunk type
                if found is not None:
                    return found
                raise ValueError("a truncated PNG (it ends before its IEND chunk)") from None
            if length > 2**31 - 1:
                raise ValueError("a corrupt PNG (a chunk longer than 2^31 bytes)")
            if kind == b"IEND":
                if found is not None:
                    return found
                raise ValueError(
                    "a PNG without a kviewer session (not written by kviewer, or its text "
                    "chunks were stripped)"
                )
            head = fh.read(len(key) + 1) if kind in _TEXT_CHUNKS else b""
            if head != key + b"\0" or length > 4 * limit:
                fh.seek(pos + length + 4)  # another chunk: its data and CRC skipped
                continue
            fh.seek(pos)
            text = _session_chunk(stream, kind, pos, length, limit)
            if text == found:
                continue  # the same session again
            if found is not None:
                raise ValueError(
                    f"a PNG with two different kviewer sessions (two {SESSION_KEY!r} text "
                    "chunks): which one it shows is ambiguous, so neither is opened"
                )
            found = text


def _session_chunk(stream: PngStream, kind: bytes, pos: int, length: int, limit: int) -> bytes:
    """The session JSON of the text chunk at ``pos``, read by Pillow's handler for its kind
    (tEXt latin-1, iTXt UTF-8, zTXt and compressed iTXt inflated)."""
    try:
        data = stream.call(kind, pos, length)
        stream.crc(kind, data)
    except OSError:  # Pillow's read of fewer bytes than the chunk has
        raise ValueError("a truncated PNG (it ends inside a text chunk)") from None
    except SyntaxError as exc:
        reason = "bad checksum" if "checksum" in str(exc) else exc
        raise ValueError(f"its kviewer session chunk is corrupt ({reason})") from None
    except ValueError:  # Pillow's bound on decompressed text
        raise ValueError(f"its kviewer session is too large (over {limit} bytes)") from None
    value = stream.im_text.pop(SESSION_KEY, None)
    if value is None:  # Pillow drops a text it cannot inflate or decode
        raise ValueError("its kviewer session chunk is corrupt (not text Pillow can read)")
    text = str(value).encode("latin-1" if kind == b"tEXt" else "utf-8")
    if len(text) > limit:
        raise ValueError(f"its kviewer session is too large ({len(text)} bytes)")
    return text


def is_picture(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a PNG or an HTML page (by its first bytes; False if it cannot be
    read): a session opened from a picture or a page is a new untitled document, never
    saved over it."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(PNG_SIGNATURE))
    except OSError:
        return False
    return head == PNG_SIGNATURE or is_html_page(head)


def is_html_page(head: bytes) -> bool:
    """Whether a file's first bytes are those of an HTML page (``<!DOCTYPE html``, any
    case): a JSON session starts with ``{``, never with ``<``."""
    return head[:8].lower() == b"<!doctyp"


def html_session_text(fd: int, limit: int) -> bytes:
    """The session JSON (at most ``limit`` bytes) in the HTML page open at ``fd``: the text
    of its ``kviewer-session`` script element, which a page kviewer writes puts first in
    its head, so only the top of the page is read (:data:`HTML_TOP` plus ``limit``
    bytes), whatever the size of the scene below it. ValueError with a one-line reason
    for a page without one."""
    top = _read_exact(fd, HTML_TOP + limit + 64)
    found = _HTML_SESSION.search(top)
    if found is None:
        raise ValueError(
            "an HTML page without a kviewer session near its top (not a scene kviewer "
            "wrote, or its session element was removed)"
        )
    return found.group(1).strip()
