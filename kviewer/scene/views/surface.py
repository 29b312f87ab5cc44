"""The surface view: the window's 3D view (:class:`~kviewer.scene.scene.KScene`) of the
discrete K-surface over the smooth one, as a view among the others."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pyvista as pv

from ...core.pipeline import (
    DISPLAY_MAX,
    NetFrame,
    Pipeline,
    SmoothFrame,
    check_finite,
    needs_smooth,
)
from ...core.session import Session
from ..camera import best_direction, fit_view
from ..render import show_frames
from ..scene import KScene
from ._base import View, ViewResult, nothing
from ._text import add_caption

__all__ = ["NOTE", "VIEW", "SurfaceData", "draw_surface", "prepare_surface", "surface_view"]

NOTE = (
    "The discrete K-surface F (discrSym: the Sym formula of the Lax frame discFrame) "
    "over the translucent smooth K-surface of the same Goursat data. The red and blue "
    "lines are the two families of asymptotic lines; colour is the angle phi between "
    "them (white at pi/2, saturated where sin phi = 0 and the surface folds). All edges "
    "of the net have one length: a discrete Chebyshev net."
)


@dataclass
class SurfaceData:
    """What :func:`draw_surface` shows: the session's net frame and its smooth frame (None
    when the display does not ask for it)."""

    session: Session
    net: NetFrame
    smooth: SmoothFrame | None
    view: str = "surface"


def prepare_surface(
    s: Session, *, pipeline: Pipeline | None = None, cancel: Callable[[], None] = nothing
) -> SurfaceData:
    """The solves of the 3D view (net frame, smooth frame): numpy only, thread-safe."""
    pipe = pipeline or Pipeline()
    net = pipe.net_frame(s, most=DISPLAY_MAX, stages=s.display.show_chain, cancel=cancel)
    check_finite(net.F, "the net")
    cancel()
    smooth = (
        pipe.smooth_frame(s, net=net, most=DISPLAY_MAX, cancel=cancel) if needs_smooth(s) else None
    )
    return SurfaceData(s, net, smooth)


def draw_surface(
    plotter: pv.Plotter,
    data: SurfaceData,
    *,
    caption: bool = True,
    note: bool = False,
    fit: bool = True,
) -> ViewResult:
    """The window's 3D view of the session (net, lines, smooth surface as the session's
    display options say) in ``plotter``, framed for its size."""
    s = data.session
    scene = KScene(plotter)
    scene.set_quality(export=True)
    show_frames(scene, s, data.net, data.smooth)
    title = "The discrete K-surface and the smooth one" if caption else ""
    top = add_caption(plotter.renderer, title, NOTE if note else None)
    if fit:
        scene.set_view(
            fit_view(
                scene.frame_points(),
                *best_direction(scene.frame_points(), scene.aspect()),
                scene.aspect(),
                box=scene.box(top=top),
            )
        )
    result = ViewResult("surface", dict(scene.meshes), title, NOTE)
    smooth = data.smooth
    if smooth is not None and smooth.max_distance is not None:
        result.numbers["max_distance"] = float(smooth.max_distance)
    return result


def surface_view(
    plotter: pv.Plotter,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    caption: bool = True,
    note: bool = False,
) -> ViewResult:
    """:func:`prepare_surface` and :func:`draw_surface` in one."""
    return draw_surface(plotter, prepare_surface(s, pipeline=pipeline), caption=caption, note=note)


VIEW = View(
    name="surface",
    title="3D surface",
    note=NOTE,
    prepare=prepare_surface,
    draw=draw_surface,
    summary="the 3D view (default)",
    busy="Solving the net and the smooth surface …",
    panel=False,
    peels=None,  # KScene sets its own quality
)
