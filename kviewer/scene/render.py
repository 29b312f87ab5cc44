"""Putting pipeline frames into a KScene, and rendering a session off-screen."""

from __future__ import annotations

import io
import os
import re

import numpy as np
import pyvista as pv

from ..core.budget import picture_cells, picture_estimate
from ..core.files import check_output, write_atomic
from ..core.pipeline import NetFrame, Pipeline, SmoothFrame, estimate_picture, needs_smooth
from ..core.provenance import SESSION_KEY
from ..core.session import Session
from .offscreen import offscreen_plotter
from .scene import KScene

__all__ = [
    "axis_lines",
    "chain_view",
    "check_background",
    "check_finite",
    "distance",
    "frame_indices",
    "frame_origin",
    "PICTURE_FORMATS",
    "picture_format",
    "png_bytes",
    "render_frames",
    "render_session",
    "save_png",
    "show_frames",
]


def check_finite(F: np.ndarray, what: str) -> None:
    """A non-finite point is an error, never a NaN mesh, picture or file."""
    if not np.all(np.isfinite(F)):
        raise ValueError(f"{what} has non-finite points (NaN or inf): nothing was written")


def distance(net: NetFrame, smooth: SmoothFrame | None) -> np.ndarray | None:
    """|F^eps - F| at the shown vertices when the smooth frame matches the net, else None
    (measured over the full net by ``Pipeline.smooth_frame(net=...)``)."""
    return smooth.distance if net.matches(smooth) else None


def frame_indices(net: NetFrame) -> tuple[np.ndarray, np.ndarray]:
    """The vertex indices (along x, along y) of the full lattice that ``net.F`` shows:
    every vertex, or every k-th and the last of each axis (the frame's ``shown``)."""
    return net.shown


def frame_origin(net: NetFrame) -> tuple[int, int]:
    """The vertex of ``net.F`` at the origin (x, y) = (0, 0), or the nearest one shown."""
    return origin_among(net.grid, *frame_indices(net))


def origin_among(g, ix: np.ndarray, iy: np.ndarray) -> tuple[int, int]:
    """The origin's vertex among the shown vertex indices ix, iy of the lattice ``g``
    (the nearest shown one when a stride skips it), as indices into ix and iy."""
    return int(np.argmin(np.abs(ix - g.i0))), int(np.argmin(np.abs(iy - g.j0)))


def axis_lines(net: NetFrame) -> tuple[np.ndarray, np.ndarray]:
    """The curves y = 0 and x = 0 of the net: its row j0 and its column i0, at the shown
    vertices and the origin's (exact even when the view leaves the origin's row out),
    float (p, 3) and (q, 3)."""
    g = net.grid
    ix, iy = frame_indices(net)
    ix, iy = np.union1d(ix, [g.i0]), np.union1d(iy, [g.j0])
    row, col = net.axes
    return row[ix], col[iy]


def show_frames(scene: KScene, s: Session, net: NetFrame, smooth: SmoothFrame | None) -> None:
    """Show what the session asks for; the smooth part only if given."""
    d = s.display
    scene.update_net(net.F, net.phi, distance(net, smooth), origin=frame_origin(net))
    scene.set_color_by(d.color_by)
    scene.set_visible("net", d.show_net)
    for name in ("x_lines", "y_lines"):
        scene.set_visible(name, d.show_net and d.show_lines)
    # a smooth surface of other data (stale during a drag) is hidden, not shown wrong
    show = d.show_smooth and smooth is not None and smooth.key.data == net.key.data
    if show:
        scene.update_smooth(smooth.F, d.smooth_opacity)
    scene.set_visible("smooth", show)
    scene.update_segments(net.F_prev if d.show_segments else None, net.F)
    scene.update_highlight(axis_lines(net) if d.highlight_axes else None)
    scene.update_singular(singular_lines(net) if d.show_singular else None)
    scene.update_chain(*(chain_view(net) if d.show_chain else (None, None)))
    scene.show_axes(d.show_axes)


def singular_lines(net: NetFrame) -> list[np.ndarray]:
    """The singular curves sin phi = 0 on the shown net: the zero contours of sin phi on
    its vertex grid (:func:`~kviewer.core.instruments.zero_contours`), carried onto the
    surface by bilinear interpolation of F; float arrays (m, 3)."""
    from ..core.instruments import surface_curve, zero_contours

    x, y = np.arange(net.F.shape[0], dtype=float), np.arange(net.F.shape[1], dtype=float)
    return [
        surface_curve(net.F, x, y, c) for c in zero_contours(np.sin(net.phi), x, y) if len(c) > 1
    ]


def chain_view(net: NetFrame) -> tuple[list[np.ndarray] | None, list[str] | None]:
    """The earlier stages of the chain a view ghosts beside the frame, and the labels
    F0, F1, ... of those stages and of the frame itself (a blend of the Baecklund
    animation is labelled "Fk → Fk+1" and ghosts stage k). (None, None) without the
    stages (``Pipeline.net_frame(stages=True)``) or without a chain."""
    if net.F_stages is None or len(net.F_stages) < 2:
        return None, None
    steps = len(net.F_stages) - 1
    u = min(max(float(net.key.stage), 0.0), float(steps))
    k = int(np.floor(u + 1e-9))
    if abs(u - round(u)) < 1e-9:  # a stage of the chain itself
        k = int(round(u))
        return list(net.F_stages[:k]), [f"F{i}" for i in range(k + 1)]
    return list(net.F_stages[: k + 1]), [f"F{i}" for i in range(k + 1)] + [f"F{k} → F{k + 1}"]


PICTURE_FORMATS = ("png", "svg", "pdf")


def picture_format(path: str) -> str:
    """The format of a picture's file name (png, svg or pdf, any case), else ValueError."""
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if ext not in PICTURE_FORMATS:
        raise ValueError("a picture must be a .png, .svg or .pdf file")
    return ext


_HEX = re.compile(r"#([0-9a-fA-F]{3}|[0-9a-fA-F]{6})")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9 _:-]*")  # "lightgrey", "light grey", "tab:blue", "w"


def check_background(colour: str | None) -> str | None:
    """A background colour as "#rrggbb" (None stays None): "#rgb", "#rrggbb" or a name
    pyvista knows (the CSS and matplotlib names: "lightgrey", "tab:blue", "w"); anything
    else a one-line ValueError that says what was typed and what is accepted. Strict:
    "#12345" is refused, not read as another colour."""
    if colour is None:
        return None
    text = colour if isinstance(colour, str) else None
    if text is not None and _HEX.fullmatch(text):
        digits = text[1:] if len(text) == 7 else "".join(2 * d for d in text[1:])
        return "#" + digits.lower()
    if text is not None and _NAME.fullmatch(text) and not _HEX.fullmatch("#" + text):
        try:
            return pv.Color(text).hex_rgb
        except (ValueError, TypeError):
            pass
    raise ValueError(
        f"unknown background colour {colour!r}: give #rgb, #rrggbb or a colour name "
        "(white, lightgrey, tab:blue, ...)"
    )


def png_bytes(img: np.ndarray, session: Session | None = None) -> bytes:
    """An RGB(A) uint8 image as PNG bytes; with ``session``, its JSON in an iTXt chunk
    ``kviewer-session`` (:mod:`kviewer.core.provenance`), so that the picture opens as
    the scene it shows."""
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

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


def render_session(
    s: Session,
    path: str,
    *,
    size: tuple[int, int] = (1200, 900),
    scale: int = 1,
    transparent: bool = False,
    pipeline: Pipeline | None = None,
    yes: bool = False,
    tubes: bool = False,
    background: str | None = None,
) -> np.ndarray:
    """Render the session's 3D view off-screen to a PNG, SVG or PDF (written atomically,
    the PNG with the session in it); returns the image array. The format, the picture's
    size and the output folder are checked before any work (ValueError / OSError), and
    what it costs (:func:`~kviewer.core.pipeline.estimate_picture`): over the budget it
    needs ``yes``, beyond the memory this process can have it is refused. The net is
    shown at one cell a pixel at most (a finer one streamed, every k-th vertex kept).
    See :func:`render_frames`."""
    fmt = picture_format(path)
    background = check_background(background)
    estimate_picture(s, size, scale, fmt).check(yes)
    check_output(path)
    pipe = pipeline or Pipeline()
    most = picture_cells(size, scale)
    net = pipe.net_frame(s, most=most, full=False, stages=s.display.show_chain)
    smooth = pipe.smooth_frame(s, net=net, most=most) if needs_smooth(s) else None
    return render_frames(
        s,
        net,
        smooth,
        path,
        size=size,
        scale=scale,
        transparent=transparent,
        tubes=tubes,
        background=background,
    )


def render_frames(
    s: Session,
    net: NetFrame,
    smooth: SmoothFrame | None,
    path: str,
    *,
    size: tuple[int, int] = (1920, 1080),
    scale: int = 1,
    transparent: bool = False,
    tubes: bool = False,
    background: str | None = None,
) -> np.ndarray:
    """Render frames already solved (the window's) off-screen, at ``size`` times ``scale``
    exactly, framed for that aspect, anti-aliased, translucency by depth peeling;
    ``tubes``: the asymptotic lines as shaded tubes; ``background``: a colour (name or
    #rrggbb) instead of the view's. Written atomically to ``path``: a PNG carrying ``s``,
    or an SVG / PDF (:mod:`kviewer.scene.vector`). Returns the image array (the raster
    part for SVG / PDF). Safe on a worker thread beside an on-screen view (its own
    off-screen render window; tried with pyvistaqt's QtInteractor rendering at 50 Hz)."""
    fmt = picture_format(path)
    # the size's bounds (16384 px a side), and VTK's buffers against the memory there is:
    # VTK aborts the process (std::bad_alloc) where it cannot allocate them
    picture_estimate(size, scale, fmt).check(True)
    check_output(path)
    check_finite(net.F, "the net")
    if smooth is not None:
        check_finite(smooth.F, "the smooth surface")
    background = check_background(background)
    # rendered at its final size (not tiled up by VTK): the legend's fonts and the lines
    # are sized from the picture's height, and the camera is framed for its aspect
    plotter = offscreen_plotter(*(int(v) * int(scale) for v in size))
    try:
        scene = KScene(plotter)
        if background is not None:
            plotter.set_background(background)
        scene.set_quality(export=True, tubes=tubes and fmt == "png")
        show_frames(scene, s, net, smooth)
        scene.reset_camera()
        if fmt != "png":
            from .vector import write_vector

            return write_vector(scene, path, s, transparent=transparent)
        img = scene.screenshot(None, transparent=transparent)
    finally:
        plotter.close()
    save_png(img, path, s)
    return img
