"""Provenance: pictures, movies and meshes carry the session they show, and a picture is
accepted wherever a session file is (``kviewer picture.png``, ``kviewer render
picture.png``, Session.load); vector pictures (SVG / PDF) with the lines as paths."""

from __future__ import annotations

import dataclasses
import json
import os
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

from kviewer.core.provenance import SESSION_KEY
from kviewer.core.session import Session

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def kviewer(*args, cwd=None):
    env = dict(os.environ)
    env.pop("DISPLAY", None)  # headless, as on a server
    return subprocess.run(
        [sys.executable, "-m", "kviewer", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
        cwd=cwd,
    )


def test_render_then_render_the_picture_gives_the_same_scene(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    r = kviewer("render", "--preset", "amsler", "--out", a, "--size", 320, 240, "--n", 24)
    assert r.returncode == 0, r.stderr
    s = Session.from_preset("amsler").replace(n=24)
    assert Session.load(a) == s
    r = kviewer("render", a, "--out", b, "--size", 320, 240)  # the picture as the session
    assert r.returncode == 0, r.stderr
    assert Session.load(b) == s
    from PIL import Image

    ia, ib = np.asarray(Image.open(a)), np.asarray(Image.open(b))
    assert ia.shape == (240, 320, 3)
    assert np.mean(np.abs(ia.astype(int) - ib.astype(int))) < 1.0  # the same picture


def _png_chunks(data: bytes):
    i, out = 8, []
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        out.append((data[i + 4 : i + 8], i, n))
        i += 12 + n
    return out


def test_a_png_without_a_session_or_broken_is_refused_in_one_line(tmp_path):
    from PIL import Image

    from kviewer.core.provenance import png_bytes

    plain = tmp_path / "plain.png"
    Image.new("RGB", (8, 8)).save(plain)
    with pytest.raises(ValueError, match="without a kviewer session") as e:
        Session.load(plain)
    assert "\n" not in str(e.value)
    s = Session.from_preset("dini")
    data = png_bytes(np.zeros((4, 4, 3), np.uint8), s)
    good = tmp_path / "good.png"
    good.write_bytes(data)
    assert Session.load(good) == s
    kind, at, n = next(c for c in _png_chunks(data) if c[0] == b"iTXt")
    bad = bytearray(data)
    bad[at + 8 + n - 3] ^= 0x20  # one byte of the JSON changed: the CRC no longer fits
    (tmp_path / "crc.png").write_bytes(bytes(bad))
    with pytest.raises(ValueError, match="bad checksum"):
        Session.load(tmp_path / "crc.png")
    (tmp_path / "cut.png").write_bytes(data[: at + 4])
    with pytest.raises(ValueError, match="truncated"):
        Session.load(tmp_path / "cut.png")
    # a compressed iTXt (as other tools write it) is read too
    body = SESSION_KEY.encode() + b"\0\1\0\0\0" + zlib.compress(s.to_json().encode())
    chunk = struct.pack(">I", len(body)) + b"iTXt" + body
    chunk += struct.pack(">I", zlib.crc32(b"iTXt" + body) & 0xFFFFFFFF)
    plain_data = plain.read_bytes()
    iend = plain_data.rindex(b"IEND") - 4
    (tmp_path / "z.png").write_bytes(plain_data[:iend] + chunk + plain_data[iend:])
    assert Session.load(tmp_path / "z.png") == s
    huge = tmp_path / "huge.png"
    with open(huge, "wb") as fh:
        fh.write(data[:8])
        fh.truncate(65 * 2**20)  # sparse: refused by its size, never read
    with pytest.raises(ValueError, match="too large"):
        Session.load(huge)


def _with_text_chunk(data: bytes, kind: bytes, body: bytes) -> bytes:
    """The PNG ``data`` with one more text chunk just before its IEND."""
    chunk = struct.pack(">I", len(body)) + kind + body
    chunk += struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    iend = data.rindex(b"IEND") - 4
    return data[:iend] + chunk + data[iend:]


def test_a_png_with_two_different_sessions_is_refused_as_ambiguous(tmp_path):
    """Before: the first of the two opened, silently (issue 15)."""
    from kviewer.core.provenance import png_bytes

    s, other = Session.from_preset("dini"), Session.from_preset("amsler")
    data = png_bytes(np.zeros((4, 4, 3), np.uint8), s)
    two = tmp_path / "two.png"
    two.write_bytes(
        _with_text_chunk(data, b"tEXt", SESSION_KEY.encode() + b"\0" + other.to_json().encode())
    )
    with pytest.raises(ValueError, match="two different kviewer sessions") as e:
        Session.load(two)
    assert "ambiguous" in str(e.value) and "\n" not in str(e.value)
    # the same session twice is no ambiguity; another tool's text chunk is no session
    same = tmp_path / "same.png"
    same.write_bytes(
        _with_text_chunk(data, b"tEXt", SESSION_KEY.encode() + b"\0" + s.to_json().encode())
    )
    assert Session.load(same) == s
    noted = tmp_path / "noted.png"
    noted.write_bytes(_with_text_chunk(data, b"tEXt", b"Comment\0" + other.to_json().encode()))
    assert Session.load(noted) == s
    # from the command line: one line, status 2, nothing written
    r = kviewer("render", two, "--out", tmp_path / "x.png")
    assert r.returncode == 2 and "x.png" not in os.listdir(tmp_path)
    err = r.stderr.strip()
    assert err.startswith("kviewer: cannot read") and "\n" not in err
    assert err.endswith(
        f"two.png': a PNG with two different kviewer sessions (two '{SESSION_KEY}' text "
        "chunks): which one it shows is ambiguous, so neither is opened"
    )


def test_movies_carry_their_session(tmp_path):
    import imageio_ffmpeg
    from PIL import Image

    from kviewer.core.animation import AnimationSettings
    from kviewer.scene.movie import write_movie

    s = Session.from_preset("amsler").replace(n=16)
    settings = AnimationSettings(fps=4, seconds=1)
    write_movie(s, settings, tmp_path / "m.gif", size=(96, 64))
    assert Session.from_json(Image.open(tmp_path / "m.gif").info["comment"]) == s
    write_movie(s, settings, tmp_path / "m.mp4", size=(96, 64))
    meta = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", tmp_path / "m.mp4"]
        + ["-f", "ffmetadata", "-"],
        capture_output=True,
        text=True,
    ).stdout
    line = next(ln for ln in meta.splitlines() if ln.startswith("comment="))
    assert Session.from_json(line[len("comment=") :]) == s


def test_meshes_carry_their_session(tmp_path):
    import pyvista as pv

    from kviewer.scene.export import export_session_mesh

    s = Session.from_preset("pseudosphere").replace(n=16)
    for ext in ("vtp", "vts"):
        export_session_mesh(s, tmp_path / f"m.{ext}")
        note = pv.read(tmp_path / f"m.{ext}").field_data[SESSION_KEY][0]
        assert Session.from_json(str(note)) == s
    export_session_mesh(s, tmp_path / "m.ply")
    head = (tmp_path / "m.ply").read_bytes().split(b"end_header")[0].decode()
    line = next(ln for ln in head.splitlines() if ln.startswith(f"comment {SESSION_KEY} "))
    assert Session.from_json(line.split(" ", 2)[2]) == s
    assert pv.read(tmp_path / "m.ply").n_points == 17 * 17  # still a valid PLY
    export_session_mesh(s, tmp_path / "m.obj", "lines")
    line = (tmp_path / "m.obj").read_text().splitlines()[1]
    assert Session.from_json(line.split(" ", 2)[2]) == s
    export_session_mesh(s, tmp_path / "m.gltf")
    doc = json.loads((tmp_path / "m.gltf").read_text())
    assert Session.from_dict(doc["asset"]["extras"][SESSION_KEY]) == s


LINE_COLOURS = ("#9b2226", "#0a4c86")  # kviewer.scene.scene.COLORS x_lines, y_lines


def svg_stroke_paths(path) -> dict[str, int]:
    """How many <path> elements of the SVG stroke in each colour."""
    root = ET.parse(path).getroot()
    counts: dict[str, int] = {}
    for e in root.iter():
        if e.tag.rsplit("}", 1)[-1] != "path":
            continue
        style = e.get("style", "") + ";stroke:" + e.get("stroke", "")
        for c in LINE_COLOURS:
            if f"stroke: {c}" in style or f"stroke:{c}" in style:
                counts[c] = counts.get(c, 0) + 1
    return counts


def test_vector_pictures_from_the_command_line(tmp_path):
    svg, pdf = tmp_path / "fig.svg", tmp_path / "fig.pdf"
    r = kviewer("render", "--preset", "amsler", "--n", 24, "--size", 480, 320, "--out", svg)
    assert r.returncode == 0, r.stderr
    counts = svg_stroke_paths(svg)
    assert all(counts.get(c, 0) >= 10 for c in LINE_COLOURS), counts  # both families
    r = kviewer("render", "--preset", "amsler", "--n", 24, "--size", 480, 320, "--out", pdf)
    assert r.returncode == 0, r.stderr
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and b"%%EOF" in data[-64:] and len(data) > 10000
    r = kviewer("render", "--preset", "amsler", "--out", tmp_path / "x.eps")
    assert r.returncode == 2 and "must be a .png, .svg or .pdf" in r.stderr
    assert sorted(os.listdir(tmp_path)) == ["fig.pdf", "fig.svg"]  # nothing else left


def test_hidden_lines_are_left_out_of_the_svg(tmp_path):
    """A line behind the surface is not drawn: Amsler's folds hide part of its lines, so
    the SVG has fewer line vertices than the net has, and some."""
    from kviewer.scene.render import render_session

    s = Session.from_preset("amsler").replace(n=24)
    render_session(s, str(tmp_path / "a.svg"), size=(480, 320))
    root = ET.parse(tmp_path / "a.svg").getroot()
    vertices = sum(
        e.get("d", "").count("L")
        for e in root.iter()
        if e.tag.endswith("path") and any(c in e.get("style", "") for c in LINE_COLOURS)
    )
    # 2 families x 25 lines x 24 segments, if every one were visible
    assert 0 < vertices < 2 * 25 * 24


def _svg_polylines(path, colour: str) -> list[np.ndarray]:
    """The stroked paths of ``colour`` in an SVG kviewer wrote, in pixels from the top."""
    import re

    runs = []
    for e in ET.parse(path).getroot().iter():
        if e.tag.endswith("path") and f"stroke: {colour}" in e.get("style", ""):
            nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", e.get("d", ""))]
            runs.append(np.array(nums).reshape(-1, 2))
    return runs


@pytest.mark.parametrize("name", ["amsler", "vacuum", "breather"])
def test_the_svg_draws_the_highlighted_axes_where_the_png_shows_them(tmp_path, name):
    """The SVG's line pieces against the PNG of the same view (issue 18: "one highlighted
    curve is broken into pieces where the PNG shows it whole"): every green pixel of the
    PNG's axes is on a piece of the SVG, so a curve the PNG shows whole is whole in the
    SVG, and the SVG draws little axis where the PNG has none."""
    from scipy.ndimage import distance_transform_edt

    from kviewer.scene.render import render_session
    from kviewer.scene.scene import COLORS

    s = Session.from_preset(name)
    s = s.replace(
        display=dataclasses.replace(
            s.display, highlight_axes=True, show_lines=False, show_smooth=False
        )
    )
    w, h = 640, 480
    png = render_session(s, str(tmp_path / "a.png"), size=(w, h))[..., :3].astype(float)
    render_session(s, str(tmp_path / "a.svg"), size=(w, h))
    colour = COLORS["highlight"]
    runs = _svg_polylines(tmp_path / "a.svg", colour)
    assert runs
    rgb = np.array([int(colour[k : k + 2], 16) for k in (1, 3, 5)], float)
    green = np.linalg.norm(png - rgb, axis=-1) < 40
    # rasterise the SVG's pieces (their vertices, densified to half a pixel)
    drawn = np.zeros((h, w), bool)
    for run in runs:
        for a, b in zip(run[:-1], run[1:]):
            t = np.linspace(0, 1, int(np.hypot(*(b - a)) * 2) + 2)[:, None]
            p = a + t * (b - a)
            drawn[
                np.clip(p[:, 1].astype(int), 0, h - 1), np.clip(p[:, 0].astype(int), 0, w - 1)
            ] = True
    to_svg = distance_transform_edt(~drawn)
    to_png = distance_transform_edt(~green)
    missing = green & (to_svg > 4)  # the PNG shows the axis, the SVG has nothing near
    extra = drawn & (to_png > 4)
    assert missing.sum() <= 0.01 * green.sum(), (missing.sum(), green.sum())
    # measured 0.3-2 % (Amsler, vacuum) and 20 % on the breather, whose axes run along
    # its folds: a piece grazing a fold is within the SVG's depth tolerance there
    assert extra.sum() <= 0.25 * drawn.sum(), (extra.sum(), drawn.sum())
