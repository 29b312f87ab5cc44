"""Provenance: every picture, movie and mesh kviewer writes carries the session it shows,
so that the file itself can be opened again as that exact scene.

* PNG: an iTXt chunk with keyword :data:`SESSION_KEY` holding the session's JSON
  (written by :func:`kviewer.scene.render.png_bytes`, read here by :func:`png_session_text`,
  which :meth:`kviewer.core.session.Session.load` calls for a file that starts with the
  PNG signature: only the chunk headers are read, the image data are skipped). A PNG
  with two different sessions is refused as ambiguous.
* MP4: the container's ``comment`` tag; GIF: a comment extension; VTP / VTS: a string
  field-data array named :data:`SESSION_KEY`; PLY and OBJ: a comment line; glTF: the
  asset's ``extras`` (see :mod:`kviewer.scene.export` and :mod:`kviewer.scene.movie`).
* HTML (the interactive scene, :mod:`kviewer.scene.html`): a ``<script
  type="application/json" id="kviewer-session">`` element first in the page's head, read
  here by :func:`html_session_text` from the top of the page only.

Pure Python (struct, zlib): no Qt, no VTK.
"""

from __future__ import annotations

import os
import re
import struct
import zlib

__all__ = [
    "MAX_PNG_BYTES",
    "PNG_SIGNATURE",
    "SESSION_KEY",
    "html_session_text",
    "is_html_page",
    "is_picture",
    "png_session_text",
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


def _inflate(data: bytes, limit: int) -> bytes:
    d = zlib.decompressobj()
    try:
        out = d.decompress(data, limit + 1)
    except zlib.error as exc:
        raise ValueError(f"its kviewer session chunk is corrupt ({exc})") from None
    if len(out) > limit:
        raise ValueError(f"its kviewer session is too large (over {limit} bytes)")
    return out


def png_session_text(fd: int, limit: int) -> bytes:
    """The session JSON (UTF-8 bytes, at most ``limit``) in the PNG open at ``fd`` (its
    position just after the 8-byte signature). Every chunk up to IEND is looked at:
    ValueError with a one-line reason for a truncated or corrupt PNG, a bad checksum,
    no kviewer session in it, or two different ones (which one the picture shows is
    ambiguous, so neither is taken). A PNG cut short after its session chunk still
    gives that session (the picture is damaged, not the session)."""
    found: bytes | None = None
    while True:
        head = _read_exact(fd, 8)
        if len(head) < 8 and found is not None:
            return found
        if len(head) < 8:
            raise ValueError("a truncated PNG (it ends before its IEND chunk)")
        length, kind = struct.unpack(">I4s", head)
        if length > 2**31 - 1:
            raise ValueError("a corrupt PNG (a chunk longer than 2^31 bytes)")
        if kind == b"IEND":
            if found is not None:
                return found
            raise ValueError(
                "a PNG without a kviewer session (not written by kviewer, or its text "
                "chunks were stripped)"
            )
        if kind not in _TEXT_CHUNKS or length > 4 * limit:
            os.lseek(fd, length + 4, os.SEEK_CUR)  # the data and the CRC
            continue
        data = _read_exact(fd, length + 4)
        if len(data) < length + 4:
            raise ValueError("a truncated PNG (it ends inside a text chunk)")
        text = _session_chunk(kind, data, length, limit)
        if text is None or text == found:
            continue  # another text chunk, or the same session again
        if found is not None:
            raise ValueError(
                f"a PNG with two different kviewer sessions (two {SESSION_KEY!r} text "
                "chunks): which one it shows is ambiguous, so neither is opened"
            )
        found = text


def _session_chunk(kind: bytes, data: bytes, length: int, limit: int) -> bytes | None:
    """The session JSON of one text chunk (``data``: its body and CRC), or None if the
    chunk is some other text."""
    body, crc = data[:length], struct.unpack(">I", data[length:])[0]
    key, sep, rest = body.partition(b"\0")
    if not sep or key != SESSION_KEY.encode("latin-1"):
        return None
    if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
        raise ValueError("its kviewer session chunk is corrupt (bad checksum)")
    if kind == b"tEXt":
        text = rest
    elif kind == b"zTXt":
        text = _inflate(rest[1:], limit)
    else:  # iTXt: flag, method, language\0, translated keyword\0, text
        if len(rest) < 2:
            raise ValueError("its kviewer session chunk is corrupt (too short)")
        flag, rest = rest[0], rest[2:]
        _lang, _, rest = rest.partition(b"\0")
        _tkey, _, text = rest.partition(b"\0")
        if flag:
            text = _inflate(text, limit)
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
