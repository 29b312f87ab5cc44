"""The curves a frame shows beside its surface, computed from a :class:`NetFrame` of
:mod:`kviewer.core.pipeline`: the axis curves y = 0 and x = 0, the singular curves
sin phi = 0, the earlier stages of the Baecklund chain and the distance to the smooth
surface. Pure numpy; :func:`kviewer.scene.render.show_frames` draws them."""

from __future__ import annotations

import numpy as np

from .grid import Grid
from .instruments import surface_curve, zero_contours
from .pipeline import NetFrame, SmoothFrame

__all__ = [
    "axis_lines",
    "chain_view",
    "distance",
    "frame_indices",
    "frame_origin",
    "origin_among",
    "singular_lines",
]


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


def origin_among(g: Grid, ix: np.ndarray, iy: np.ndarray) -> tuple[int, int]:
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


def singular_lines(net: NetFrame) -> list[np.ndarray]:
    """The singular curves sin phi = 0 on the shown net: the zero contours of sin phi on
    its vertex grid (:func:`~kviewer.core.instruments.zero_contours`), carried onto the
    surface by bilinear interpolation of F; float arrays (m, 3)."""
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
