"""Putting pipeline frames into a KScene, and rendering a session off-screen.

What a frame shows beside its surface (axis curves, singular curves, the chain's stages)
is computed in :mod:`kviewer.core.frame_lines`, the PNG with its session written by
:func:`kviewer.core.provenance.save_png`; here they are drawn and rendered."""

from __future__ import annotations

import os
import re

import numpy as np
import pyvista as pv

from ..core.budget import picture_cells, picture_estimate
from ..core.files import check_output
from ..core.frame_lines import axis_lines, chain_view, distance, frame_origin, singular_lines
from ..core.pipeline import (
    NetFrame,
    Pipeline,
    SmoothFrame,
    check_finite,
    estimate_picture,
    needs_smooth,
)
from ..core.provenance import save_png
from ..core.session import Session
from .camera import View
from .offscreen import offscreen_plotter
from .scene import KScene

__all__ = [
    "check_background",
    "PICTURE_FORMATS",
    "picture_format",
    "render_frames",
    "render_session",
    "show_frames",
]


def show_frames(scene: KScene, s: Session, net: NetFrame, smooth: SmoothFrame | None) -> None:
    """Show what the session asks for; the smooth part only if given."""
    d = s.display
    scene.update_net(net.F, net.phi, distance(net, smooth), origin=frame_origin(net))
    scene.set_color_by(d.color_by)
    scene.set_visible("net", d.show_net)
    for name in ("x_lines", "y_lines"):
        scene.set_visible(name, d.show_lines)  # on their own too: the net as a wireframe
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
    view: View | None = None,
) -> np.ndarray:
    """Render frames already solved (the window's) off-screen, at ``size`` times ``scale``
    exactly, through ``view`` (the window's camera, :func:`~kviewer.scene.camera.widen_view`
    to the picture's aspect) or else framed anew for that aspect, anti-aliased,
    translucency by depth peeling; ``tubes``: the asymptotic lines as shaded tubes;
    ``background``: a colour (name or #rrggbb) instead of the view's. Written atomically
    to ``path``: a PNG carrying ``s``, or an SVG / PDF (:mod:`kviewer.scene.vector`).
    Returns the image array (the raster part for SVG / PDF). Safe on a worker thread
    beside an on-screen view (its own off-screen render window; tried with pyvistaqt's
    QtInteractor rendering at 50 Hz)."""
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
        if view is None:
            scene.reset_camera()
        else:
            scene.set_view(view)
        if fmt != "png":
            from .vector import write_vector

            return write_vector(scene, path, s, transparent=transparent)
        img = scene.screenshot(None, transparent=transparent)
    finally:
        plotter.close()
    save_png(img, path, s)
    return img
