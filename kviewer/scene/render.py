"""Putting pipeline frames into a KScene, and rendering a session off-screen."""

from __future__ import annotations

import numpy as np
import pyvista as pv

from ..core.pipeline import NetFrame, Pipeline, SmoothFrame
from ..core.session import Session
from .scene import KScene

__all__ = ["distance", "render_session", "show_frames"]


def distance(net: NetFrame, smooth: SmoothFrame | None) -> np.ndarray | None:
    """|F^eps - F| per vertex when the smooth frame matches the net, else None."""
    if not net.matches(smooth):
        return None
    return np.linalg.norm(net.F - smooth.F, axis=-1)


def show_frames(scene: KScene, s: Session, net: NetFrame, smooth: SmoothFrame | None) -> None:
    """Show what the session asks for; the smooth part only if given."""
    d = s.display
    scene.update_net(net.F, net.phi, distance(net, smooth))
    scene.set_color_by(d.color_by)
    scene.set_visible("net", d.show_net)
    for name in ("x_lines", "y_lines"):
        scene.set_visible(name, d.show_net and d.show_lines)
    # a smooth surface of other data (stale during a drag) is hidden, not shown wrong
    show = d.show_smooth and smooth is not None and smooth.data == net.data
    if show:
        scene.update_smooth(smooth.F, d.smooth_opacity)
    scene.set_visible("smooth", show)
    scene.update_segments(net.F_prev if d.show_segments else None, net.F)
    scene.update_highlight(net.F if s.preset == "amsler" else None)
    scene.show_axes(d.show_axes)


def render_session(
    s: Session,
    path: str,
    *,
    size: tuple[int, int] = (1200, 900),
    scale: int = 1,
    transparent: bool = False,
    pipeline: Pipeline | None = None,
) -> np.ndarray:
    """Render the session's 3D view off-screen to a PNG; returns the image array."""
    pipe = pipeline or Pipeline()
    net = pipe.net_frame(s)
    smooth = (
        pipe.smooth_frame(s)
        if (s.display.show_smooth or s.display.color_by == "distance")
        else None
    )
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    try:
        scene = KScene(plotter)
        show_frames(scene, s, net, smooth)
        scene.reset_camera()
        return scene.screenshot(path, scale=scale, transparent=transparent)
    finally:
        plotter.close()
