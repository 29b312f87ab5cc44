"""The parameter plane view: the box (x, y) coloured by phi, the singular curves
sin phi = 0 (:func:`~kviewer.core.instruments.zero_contours`), the Goursat axes and a
picked vertex, seen straight from above and laid out in pixels; a click finds the vertex
under it (:func:`domain_vertex_at`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ...core.instruments import zero_contours
from ...core.pipeline import Pipeline, display_indices
from ...core.session import Session
from .. import _vtk as vtk
from ..legend import text_property
from ..meshes import grid_surface
from ..scene import CMAPS, COLORS
from ..ticks import nice_ticks
from ._base import (
    PICK,
    SINGULAR,
    View,
    ViewResult,
    check_pick,
    line_width,
    nothing,
    replace_mark,
)
from ._text import INK, add_caption, add_line_legend, add_text, font, phi_legend, plain

__all__ = [
    "NOTE",
    "VIEW",
    "DomainData",
    "domain_vertex_at",
    "domain_view",
    "draw_domain",
    "mark_domain",
    "prepare_domain",
]

NOTE = (
    "The parameter plane (x, y) of the net, coloured by phi, a solution of Hirota's "
    "equation (dABeqnHirota), the discrete sine-Gordon equation. The Goursat data live "
    "on the axes: a0 = phi_x on y = 0 (red), b0 = phi on x = 0 (blue). The black curves "
    "are sin phi = 0, where the asymptotic lines are tangent and the surface has a "
    "cuspidal edge."
)


def _tick_label(v: float) -> str:
    text = f"{v:g}"
    return text.replace("-", "−") if not plain() else text


@dataclass
class DomainData:
    """The parameter plane: phi (``which``: "net" or "smooth") of the shown stage at the
    shown vertices xs, ys, and the curves sin phi = 0 (each float (m, 2))."""

    session: Session
    which: str
    xs: np.ndarray
    ys: np.ndarray
    values: np.ndarray
    curves: list[np.ndarray]
    view: str = "domain"


def prepare_domain(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    phi: str = "net",
    cancel: Callable[[], None] = nothing,
) -> DomainData:
    """phi on the parameter plane (the net's, or the smooth solution's at the same
    vertices) and its curves sin phi = 0 (:func:`zero_contours`): numpy only."""
    if phi not in ("net", "smooth"):
        raise ValueError(f"phi must be 'net' or 'smooth', got {phi!r}")
    pipe = pipeline or Pipeline()
    g = s.grid
    ix, iy = display_indices(g.nx), display_indices(g.ny)
    if phi == "net":
        values = pipe.net(s).phi_at(s.shown_stage, ix, iy)  # not all n^2 vertices
    else:
        sol = pipe.smooth(s, (s.lam, 1.0))
        values = sol.y.interpolate(
            sol.x.interpolate(sol.b[s.shown_stage], g.xs[ix], 0), g.ys[iy], 1
        )
    cancel()
    xs, ys = g.xs[ix], g.ys[iy]
    return DomainData(s, phi, xs, ys, values, zero_contours(np.sin(values), xs, ys))


def draw_domain(
    plotter: pv.Plotter,
    data: DomainData,
    *,
    pick: tuple[int, int] | None = None,
    caption: bool = True,
    note: bool = False,
    fit: bool = True,
) -> ViewResult:
    """The parameter plane (x, y) of the session's box, coloured by phi of the shown stage
    (the net's or the smooth solution's), with the curves sin phi = 0 (black), the Goursat
    axes y = 0 (red: a0) and x = 0 (blue: b0), the box's ticks and an optional picked
    vertex (i, j) of the net. Parallel projection straight from above, laid out in pixels
    for the renderer's size (always: ``fit`` is ignored); ``result.numbers`` has the pixel
    scale and focal point (pixel = centre + (point - focal) * pixels_per_unit)."""
    del fit
    s = data.session
    g = s.grid
    pick = check_pick(s, pick)
    X, Y = np.meshgrid(data.xs, data.ys, indexing="ij")
    plane = np.stack([X, Y, np.zeros_like(X)], axis=-1)
    result = ViewResult("domain", note=NOTE)
    mesh = grid_surface(plane, phi=np.arccos(np.cos(data.values)))
    plotter.add_mesh(
        mesh, scalars="phi", cmap=CMAPS["phi"], clim=(0, np.pi), show_scalar_bar=False,
        lighting=False, reset_camera=False, render=False,
    )  # fmt: skip
    result.meshes["plane"] = mesh
    lw = line_width(plotter)
    b = g.box
    ext = max(b.width, b.height)
    z = 1e-3 * ext  # lines over the plane (no parallax: the projection is parallel)
    curves = data.curves
    if curves:
        pts = np.concatenate([np.c_[c, np.full(len(c), 2 * z)] for c in curves])
        lens = np.array([len(c) for c in curves])
        first = np.concatenate([[0], np.cumsum(lens)[:-1]])
        cells = np.concatenate([np.r_[m, np.arange(f, f + m)] for f, m in zip(first, lens)])
        sing = pv.PolyData(pts, lines=cells)
        # black on a white halo: it reads on both saturated ends of the colour map
        plotter.add_mesh(
            sing.copy(), color="white", line_width=7.0 * lw, reset_camera=False, render=False
        )
        plotter.add_mesh(
            sing, color=SINGULAR, line_width=3.5 * lw, reset_camera=False, render=False
        )
        result.meshes["singular"] = sing
    for name, a, c in (
        ("axis_y0", [[b.x0, 0, 3 * z], [b.x1, 0, 3 * z]], COLORS["x_lines"]),
        ("axis_x0", [[0, b.y0, 3 * z], [0, b.y1, 3 * z]], COLORS["y_lines"]),
    ):
        line = pv.Line(a[0], a[1])
        plotter.add_mesh(line, color=c, line_width=6.0 * lw, reset_camera=False, render=False)
        result.meshes[name] = line
    # the layout in pixels: legend at the bottom, caption at the top, tick labels left and below
    ren = plotter.renderer
    w, h = ren.GetSize()
    fs = font(ren)
    legend = phi_legend(ren)
    result.legends.append(legend)
    title = ""
    if caption:
        stage = f", stage {s.shown_stage}" if s.chain else ""
        which = "the net's φ" if not plain() else "the net's phi"
        if data.which == "smooth":
            which = which.replace("the net's", "the smooth")
        title = f"Parameter plane (x, y), coloured by {which}{stage}"
    top = add_caption(ren, title, NOTE if note else None)
    entries = [
        ("y = 0: a₀" if not plain() else "y = 0: a0", COLORS["x_lines"]),
        ("x = 0: b₀" if not plain() else "x = 0: b0", COLORS["y_lines"]),
        ("sin φ = 0" if not plain() else "sin phi = 0", SINGULAR),
    ]
    add_line_legend(ren, entries, top)
    bottom_px = legend.top_fraction(h) * h + 3.0 * fs
    top_px = top * h + 1.2 * fs
    # the line legend (top right) beside the plane, or above it where that leaves the
    # plane larger (a tall, narrow view: a dock)
    left_px, right_px = 4.2 * fs, 8.5 * fs
    beside = min((w - left_px - right_px) / b.width, (h - bottom_px - top_px) / b.height)
    above = min((w - left_px - 1.5 * fs) / b.width, (h - bottom_px - top_px - 4.2 * fs) / b.height)
    if above > beside:
        right_px, top_px, scale = 1.5 * fs, top_px + 4.2 * fs, above
    else:
        scale = beside
    scale = max(scale, 1e-6 / ext)  # a tiny window: still a valid camera
    cx = left_px + (w - left_px - right_px) / 2  # the box's centre in pixels
    cy = bottom_px + (h - bottom_px - top_px) / 2
    fx = (b.x0 + b.x1) / 2 - (cx - w / 2) / scale
    fy = (b.y0 + b.y1) / 2 - (cy - h / 2) / scale
    cam = ren.GetActiveCamera()
    cam.SetParallelProjection(True)
    cam.SetFocalPoint(fx, fy, 0.0)
    cam.SetPosition(fx, fy, 10.0 * ext)
    cam.SetViewUp(0.0, 1.0, 0.0)
    cam.SetParallelScale(h / (2 * scale))
    ren.ResetCameraClippingRange()
    ren.camera_set = True

    def px(x: float, y: float) -> tuple[float, float]:
        return w / 2 + (x - fx) * scale, h / 2 + (y - fy) * scale

    tick = 0.45 * fs / scale
    marks = [[b.x0, b.y0, z], [b.x1, b.y0, z], [b.x1, b.y1, z], [b.x0, b.y1, z]]  # outline
    size = round(0.85 * fs)
    for t in nice_ticks(b.x0, b.x1):
        marks += [[t, b.y0, z], [t, b.y0 - tick, z]]
        x, y = px(t, b.y0 - tick)
        add_text(ren, _tick_label(t), x, y - 0.25 * fs, size, halign="center", valign="top")
    for t in nice_ticks(b.y0, b.y1):
        marks += [[b.x0, t, z], [b.x0 - tick, t, z]]
        x, y = px(b.x0 - tick, t)
        add_text(ren, _tick_label(t), x - 0.3 * fs, y, size, halign="right", valign="center")
    m = (len(marks) - 4) // 2
    cells = np.r_[
        5, 0, 1, 2, 3, 0, np.c_[np.full(m, 2), 4 + np.arange(2 * m).reshape(m, 2)].ravel()
    ]
    plotter.add_mesh(
        pv.PolyData(np.array(marks, float), lines=cells),
        color="#555555",
        line_width=lw,
        reset_camera=False,
        render=False,
    )
    x, y = px((b.x0 + b.x1) / 2, b.y0 - tick)
    add_text(ren, "x", x, y - 1.5 * fs, fs, halign="center", valign="top", bold=True)
    x, y = px(b.x0 - tick, (b.y0 + b.y1) / 2)
    add_text(ren, "y", x - 2.9 * fs, y, fs, halign="right", valign="center", bold=True)
    result.caption = title
    result.numbers.update(pixels_per_unit=scale, focal_x=fx, focal_y=fy)
    if pick is not None:
        replace_mark(mark_domain, plotter, data, result, pick)
    return result


def mark_domain(plotter: pv.Plotter, data: DomainData, result: ViewResult, pick) -> list:
    """An orange disc at the picked vertex (i, j) with its (i, j) beside it: its actors."""
    pi, pj = pick
    ren = plotter.renderer
    fs = font(ren)
    g = data.session.grid
    scale = result.numbers["pixels_per_unit"]
    z = 4e-3 * max(g.box.width, g.box.height)
    P = np.array([g.xs[pi], g.ys[pj], z])
    rad = 0.4 * fs / scale
    disc = pv.Disc(center=P, inner=0.0, outer=rad, c_res=24)
    actors = [plotter.add_mesh(disc, color=PICK, lighting=False, reset_camera=False, render=False)]
    rim = pv.Circle(radius=rad, resolution=48).translate(P, inplace=False)
    actors.append(
        plotter.add_mesh(
            rim.extract_feature_edges(),
            color=SINGULAR,
            line_width=line_width(plotter),
            reset_camera=False,
            render=False,
        )
    )
    result.meshes["pick"] = disc
    label = vtk.vtkBillboardTextActor3D()  # stays beside the mark, in pixels
    label.SetInput(f"({pi}, {pj})")
    label.SetPosition(*map(float, P))
    label.SetDisplayOffset(int(0.7 * fs), int(0.3 * fs))
    prop = label.GetTextProperty()
    text_property(prop, round(0.85 * fs), INK)
    prop.SetBold(True)
    prop.SetBackgroundColor(1.0, 1.0, 1.0)
    prop.SetBackgroundOpacity(0.8)
    ren.AddActor(label)
    actors.append(label)
    return actors


def domain_vertex_at(renderer, data: DomainData, x: float, y: float) -> tuple[int, int] | None:
    """The vertex (i, j) of the net (full resolution) nearest to the point of the
    parameter plane under the display position (x, y) (VTK's: pixels, origin at the
    bottom left) of the domain view drawn in ``renderer``; None outside the box (by more
    than half a cell)."""
    renderer.SetDisplayPoint(float(x), float(y), 0.0)
    renderer.DisplayToWorld()
    X, Y, _, W = renderer.GetWorldPoint()
    if W == 0:
        return None
    X, Y = X / W, Y / W
    g = data.session.grid
    i = int(np.argmin(np.abs(g.xs - X)))
    j = int(np.argmin(np.abs(g.ys - Y)))
    if abs(g.xs[i] - X) > 0.5 * g.eps_x + 1e-12 or abs(g.ys[j] - Y) > 0.5 * g.eps_y + 1e-12:
        return None
    return i, j


def domain_view(
    plotter: pv.Plotter,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    phi: str = "net",
    pick: tuple[int, int] | None = None,
    caption: bool = True,
    note: bool = False,
) -> ViewResult:
    """:func:`prepare_domain` and :func:`draw_domain` in one."""
    check_pick(s, pick)
    data = prepare_domain(s, pipeline=pipeline, phi=phi)
    return draw_domain(plotter, data, pick=pick, caption=caption, note=note)


VIEW = View(
    name="domain",
    title="Parameter plane",
    note=NOTE,
    prepare=prepare_domain,
    draw=draw_domain,
    prepare_options=frozenset({"phi"}),
    draw_options=frozenset({"pick"}),
    summary="the parameter plane coloured by phi with the singular curves sin phi = 0 "
    "and the Goursat axes",
    busy="Computing phi on the parameter plane and its curves sin phi = 0 …",
    mark=mark_domain,
    vertex_at=domain_vertex_at,
)
