"""The teaching views of a session: the surface, its Gauss map on the unit sphere, the
parameter plane, the Bianchi quadrilateral, and the net being built by Hirota's equation.

Each view draws into a pyvista Plotter (off-screen or pyvistaqt's, no Qt here) from one
:class:`~kviewer.core.session.Session`, with the project's colours and legends:

* :func:`surface_view` -- the 3D view of the window (:class:`~kviewer.scene.scene.KScene`);
* :func:`gauss_view` -- the discrete Gauss map (:func:`~kviewer.core.instruments.star_normals`)
  as a net on a translucent unit sphere, over the smooth normals' image;
* :func:`domain_view` -- the parameter plane (x, y) coloured by phi, the singular curves
  sin phi = 0 (:func:`~kviewer.core.instruments.zero_contours`), the Goursat axes and a
  picked vertex, seen straight from above;
* :func:`bianchi_view` -- F, F1, F2, F12 of
  :func:`~kviewer.core.instruments.bianchi_quadrilateral` (four panels, or overlaid with
  the quadrilateral F, F1, F12, F2 at every k-th vertex), the closing error in a caption;
* :class:`BuildAnimation` -- the net filled in diagonal by diagonal from the origin, then
  each Baecklund step: theta along the x-axis (dBTx), then up and down the columns (dBTy).

Each view comes in two halves, so that a window never waits for one: ``prepare_<view>(s,
*, pipeline, cancel, **options)`` does everything slow (solves, normals, contours, the
Bianchi surfaces) with numpy only and may run on a worker thread; ``draw_<view>(plotter,
data, ...)`` only builds VTK meshes from those arrays (tens of milliseconds).
:func:`prepare_view` / :func:`draw_view` dispatch on the view's name, :func:`mark_pick`
marks a picked vertex in a drawn view, :func:`domain_vertex_at` finds the vertex under a
click in the parameter plane, :func:`clear_view` empties a plotter for the next view.
``<view>_view(plotter, s, ...)`` does both halves at once.

:func:`render_view` writes any of the four views to a PNG (carrying its session, like
every picture kviewer writes). :data:`NOTES` holds the "what you see" note of each view,
for a tooltip or a side panel (``note=True`` also draws it under the caption).
"""

from __future__ import annotations

import math
import textwrap
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pyvista as pv
import vtk

from ..core.budget import picture_estimate
from ..core.files import check_output
from ..core.grid import check_integer
from ..core.instruments import (
    bianchi_quadrilateral,
    frame_normals,
    star_normals,
    zero_contours,
)
from ..core.pipeline import (
    DISPLAY_MAX,
    NetFrame,
    Pipeline,
    SmoothFrame,
    display_indices,
    needs_smooth,
)
from ..core.session import Session
from .camera import BOX, best_direction, fit_view
from .legend import FONT_FILE, ColorLegend, sci, text_property
from .meshes import grid_mesh, grid_points, polylines, stride_for
from .render import check_background, check_finite, origin_among, save_png, show_frames
from .scene import CMAPS, COLORS, KScene, _push_back

__all__ = [
    "BIANCHI_COLORS",
    "BIANCHI_LAYOUTS",
    "DEFAULT_STEPS",
    "DRAW_OPTIONS",
    "KEEP_VERTICES",
    "NOTES",
    "PREPARE_OPTIONS",
    "VIEWS",
    "BianchiData",
    "BuildAnimation",
    "BuildFrame",
    "DomainData",
    "GaussData",
    "SurfaceData",
    "ViewResult",
    "bianchi_steps",
    "bianchi_view",
    "build_frames",
    "check_pick",
    "clear_view",
    "domain_vertex_at",
    "domain_view",
    "draw_bianchi",
    "draw_domain",
    "draw_gauss",
    "draw_surface",
    "draw_view",
    "gauss_view",
    "make_plotter",
    "mark_pick",
    "prepare_bianchi",
    "prepare_domain",
    "prepare_gauss",
    "prepare_surface",
    "prepare_view",
    "render_view",
    "surface_view",
]

VIEWS = ("surface", "gauss", "domain", "bianchi")
BIANCHI_LAYOUTS = ("grid", "overlay")

DEFAULT_STEPS = ((0.6, 0.5), (1.6, 2.2))
"""The Baecklund steps (alpha, theta0) of the Bianchi view when the session's chain has
fewer than two: alphas on either side of 1 and angles apart, so that F1 and F2 lean away
from F in different directions (clear on the generic preset)."""

BIANCHI_COLORS = {
    "F": "#c9c1ae",  # the seed: the project's plain sand, a little darker
    "F1": "#d1603d",  # step 1
    "F2": "#3b7dc4",  # step 2
    "F12": "#5e9e6e",  # both steps
}

NOTES = {
    "surface": (
        "The discrete K-surface F (discrSym: the Sym formula of the Lax frame discFrame) "
        "over the translucent smooth K-surface of the same Goursat data. The red and blue "
        "lines are the two families of asymptotic lines; colour is the angle phi between "
        "them (white at pi/2, saturated where sin phi = 0 and the surface folds). All edges "
        "of the net have one length: a discrete Chebyshev net."
    ),
    "gauss": (
        "The Gauss map: at each vertex the unit normal of its vertex star (the five points "
        "F, F(i +- 1, j), F(i, j +- 1) lie in one plane, the net is asymptotic), drawn on "
        "the unit sphere. It is itself a net with the same two families of lines. The thin "
        "green lines are the smooth normals N = Phi^-1 (-i sigma_3) Phi of the frame "
        "(contFrame): the discrete map converges to them, at O(eps^2) with midpoint "
        "sampling."
    ),
    "domain": (
        "The parameter plane (x, y) of the net, coloured by phi, a solution of Hirota's "
        "equation (dABeqnHirota), the discrete sine-Gordon equation. The Goursat data live "
        "on the axes: a0 = phi_x on y = 0 (red), b0 = phi on x = 0 (blue). The black curves "
        "are sin phi = 0, where the asymptotic lines are tangent and the surface has a "
        "cuspidal edge."
    ),
    "bianchi": (
        "Bianchi permutability: two Baecklund transforms F1, F2 of one surface F (dBTx, "
        "dBTy with parameters alpha1, alpha2) and the fourth surface F12 reached both ways "
        "round. Each Baecklund segment F -> F1 has the constant length "
        "2 lam alpha / (alpha^2 + lam^2) (DBack); F12 and F21 agree to rounding: the 3D "
        "consistency of the discrete theory."
    ),
    "build": (
        "How the net is computed: Hirota's equation (dABeqnHirota) gives the fourth corner "
        "of each square from the other three, so the net fills in diagonal by diagonal from "
        "the Goursat data on the two axes. A Baecklund step then propagates its angle theta "
        "from theta0 at the origin along the x-axis (dBTx) and up and down the columns "
        "(dBTy); the transformed surface appears in that order."
    ),
}

_INK = (0.15, 0.15, 0.15)
_SPHERE = "#dfe4ea"
_SMOOTH_LINES = "#1d6b3a"  # the smooth Gauss map: a dark green of the smooth colour
_SINGULAR = "#111111"
_PICK = "#ff9f1c"  # the picked vertex: orange, clear of the phi colour map's ends


def _nothing() -> None:
    return None


# --- shared pieces ---------------------------------------------------------------------


@dataclass
class ViewResult:
    """What a view drew: its meshes by name (e.g. ``"gauss"``, ``"singular"``), the caption
    shown, the view's note, and numbers the view reports (``closing`` of the Bianchi view,
    ``pixels_per_unit`` and ``focal`` of the domain view)."""

    view: str
    meshes: dict[str, pv.DataSet] = field(default_factory=dict)
    caption: str = ""
    note: str = ""
    numbers: dict[str, float] = field(default_factory=dict)
    actors: dict[str, list] = field(default_factory=dict)  # e.g. "pick": the mark's
    legends: list[ColorLegend] = field(default_factory=list)


def _ascii() -> bool:
    return FONT_FILE is None


def _abs(text: str) -> str:
    """|text|: VTK's text rendering drops "|", so DejaVu's "∣" (U+2223) stands in."""
    bar = "|" if _ascii() else "∣"
    return f"{bar}{text}{bar}"


def _sub(text: str) -> str:
    """F12 -> F₁₂ where the font has subscripts."""
    if _ascii():
        return text
    return text.translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))


def _phi_title() -> tuple[str, list[tuple[float, str]]]:
    if _ascii():
        return "phi, angle of the asymptotic lines", [
            (0.0, "0"),
            (np.pi / 2, "pi/2"),
            (np.pi, "pi"),
        ]
    return "φ, angle of the asymptotic lines", [(0.0, "0"), (np.pi / 2, "π/2"), (np.pi, "π")]


def _phi_legend(renderer, scale: float = 1.0) -> ColorLegend:
    legend = ColorLegend(renderer)
    legend.scale = scale
    title, ticks = _phi_title()
    legend.set(pv.LookupTable(CMAPS["phi"]), 0.0, np.pi, ticks, title)
    return legend


def _font(renderer, scale: float = 1.0) -> int:
    h = renderer.GetSize()[1] or 400
    return round(ColorLegend.font_size(h) * scale)


def _text(
    renderer,
    text: str,
    x: float,
    y: float,
    size: int,
    color=_INK,
    *,
    bold=False,
    halign="left",
    valign="bottom",
) -> vtk.vtkTextActor:
    """A text actor at pixel (x, y) of the renderer's viewport."""
    a = vtk.vtkTextActor()
    a.SetInput(text)
    prop = a.GetTextProperty()
    text_property(prop, size, color)
    prop.SetBold(bold)
    {
        "left": prop.SetJustificationToLeft,
        "center": prop.SetJustificationToCentered,
        "right": prop.SetJustificationToRight,
    }[halign]()
    {
        "bottom": prop.SetVerticalJustificationToBottom,
        "top": prop.SetVerticalJustificationToTop,
        "center": prop.SetVerticalJustificationToCentered,
    }[valign]()
    a.SetPosition(float(x), float(y))
    renderer.AddViewProp(a)
    return a


def _caption(renderer, title: str, note: str | None, scale: float = 1.0) -> float:
    """The title at the top left (and the note wrapped under it); returns the fraction of
    the viewport's height it takes."""
    w, h = renderer.GetSize()
    w, h = max(w, 1), max(h, 1)  # a window not laid out yet
    fs = _font(renderer, scale)
    lines = [title] if title else []
    if note:
        lines += textwrap.wrap(note, max(20, int(w / (0.55 * 0.85 * fs))))
    y = h - 0.6 * fs
    for k, line in enumerate(lines):
        size = fs if k == 0 else round(0.85 * fs)
        _text(renderer, line, 0.8 * fs, y, size, valign="top", bold=(k == 0 and bool(title)))
        y -= 1.3 * size
    return (h - y) / h if lines else 0.0


def _label_rgb(name: str) -> tuple[float, float, float]:
    """A Bianchi surface's colour, darkened enough to read as text on the background."""
    rgb = np.array(pv.Color(BIANCHI_COLORS[name]).float_rgb)
    return tuple(float(v) for v in rgb * min(1.0, 0.45 / max(rgb.mean(), 1e-3)))


def _line_legend(
    renderer, entries: Sequence[tuple[str, str]], top: float, scale: float = 1.0
) -> None:
    """Coloured entries "── text" at the top right, starting ``top`` (a fraction of the
    height) from the top."""
    w, h = renderer.GetSize()
    fs = _font(renderer, scale)
    dash = "--" if _ascii() else "━━"
    y = h * (1 - top) - 0.6 * fs
    for text, color in entries:
        _text(
            renderer,
            f"{dash} {text}",
            w - 0.8 * fs,
            y,
            fs,
            pv.Color(color).float_rgb,
            halign="right",
            valign="top",
        )
        y -= 1.3 * fs


def _quality(plotter: pv.Plotter, peels: int = 6) -> None:
    """Pictures: anti-aliased, translucency by depth peeling (every renderer, ``peels``
    layers: the Gauss map on its sphere has many)."""
    for r in plotter.renderers:
        r.set_background(COLORS["background"])
        if peels:
            r.enable_depth_peeling(number_of_peels=peels, occlusion_ratio=0.0)
    plotter.enable_anti_aliasing("ssaa")


def _line_width(plotter: pv.Plotter) -> float:
    return max(1.0, plotter.window_size[1] / 600)


def _stage_arrays(s: Session, pipe: Pipeline, lam: float | None = None):
    """The net of the session, its shown stage at every vertex and phi there."""
    net = pipe.net(s)
    stage = s.shown_stage
    F = net.surface(s.lam if lam is None else lam, stage)
    return net, F, net.phi(stage), stage


def _shown(shape: tuple[int, int], most: int = DISPLAY_MAX) -> tuple[np.ndarray, np.ndarray]:
    return display_indices(shape[0] - 1, most), display_indices(shape[1] - 1, most)


def _fit_3d(
    plotter: pv.Plotter,
    points: np.ndarray,
    top: float = 0.0,
    bottom: float = 0.0,
    direction=None,
    up=None,
) -> None:
    """A three-quarter view of ``points`` (or along ``direction``) in the active renderer,
    leaving ``top`` and ``bottom`` fractions of its height free."""
    w, h = plotter.renderer.GetSize()
    aspect = w / h if w > 0 and h > 0 else 4 / 3
    if direction is None:
        direction, up = best_direction(points, aspect)
    x0, x1, y0, y1 = BOX
    box = (x0, x1, max(y0, -1.0 + 2 * bottom + 0.04), min(y1, 1.0 - 2 * top - 0.02))
    view = fit_view(points, direction, up, aspect, box=box)
    cam = plotter.renderer.GetActiveCamera()
    cam.SetFocalPoint(*map(float, view.focal))
    cam.SetPosition(*map(float, view.position))
    cam.SetViewUp(*map(float, view.up))
    cam.SetViewAngle(float(view.view_angle))
    cam.SetParallelProjection(False)
    plotter.renderer.ResetCameraClippingRange()
    plotter.renderer.camera_set = True  # else pyvista resets it at the first render


def _net_actors(
    plotter: pv.Plotter,
    name: str,
    F: np.ndarray,
    phi: np.ndarray | None,
    result: ViewResult,
    *,
    color: str | None = None,
    lines: bool = True,
    opacity: float = 1.0,
    line_color: dict | None = None,
    origin: tuple[int, int] = (0, 0),
) -> None:
    """A net as quads (coloured by phi folded into [0, pi], or plain ``color``) with its two
    families of asymptotic lines."""
    data = {} if phi is None else {"phi": np.arccos(np.cos(phi))}
    mesh = grid_mesh(F, **data)
    style = dict(
        smooth_shading=False,
        ambient=0.25,
        diffuse=0.75,
        specular=0.1,
        opacity=opacity,
        show_scalar_bar=False,
        reset_camera=False,
        render=False,
    )
    if phi is None:
        actor = plotter.add_mesh(mesh, color=color or COLORS["plain"], **style)
    else:
        actor = plotter.add_mesh(mesh, scalars="phi", cmap=CMAPS["phi"], clim=(0, np.pi), **style)
    _push_back(actor.mapper, 1.0)
    result.meshes[name] = mesh
    if lines:
        k = stride_for(max(F.shape[:2]) - 1)
        lw = _line_width(plotter)
        for axis, family in ((0, "x_lines"), (1, "y_lines")):
            lc = (line_color or COLORS)[family]
            m = polylines(F, axis, k, origin[1 - axis])  # through the axes x = 0, y = 0
            plotter.add_mesh(m, color=lc, line_width=lw, reset_camera=False, render=False)
            result.meshes[f"{name}_{family}"] = m


# --- the surface -----------------------------------------------------------------------


@dataclass
class SurfaceData:
    """What :func:`draw_surface` shows: the session's net frame and its smooth frame (None
    when the display does not ask for it)."""

    session: Session
    net: NetFrame
    smooth: SmoothFrame | None
    view: str = "surface"


def prepare_surface(
    s: Session, *, pipeline: Pipeline | None = None, cancel: Callable[[], None] = _nothing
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
    top = _caption(plotter.renderer, title, NOTES["surface"] if note else None)
    if fit:
        scene.set_view(
            fit_view(
                scene.frame_points(),
                *best_direction(scene.frame_points(), scene.aspect()),
                scene.aspect(),
                box=scene.box(top=top),
            )
        )
    result = ViewResult("surface", dict(scene.meshes), title, NOTES["surface"])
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


# --- the Gauss map ---------------------------------------------------------------------


@dataclass
class GaussData:
    """The Gauss map of the shown stage at the shown vertices ix, iy (at most
    DISPLAY_MAX cells a side): ``normals`` float (mx, my, 3) (NaN where the star spans no
    plane), ``phi`` folded into [0, pi] (mx, my), the quads with four finite corners
    (``faces``, VTK's cell array on the points in grid order), the line families as
    (points, cells), the smooth normals (or None) and max |N^eps - N|, the camera
    direction and up, the points to frame; ``full``: the star normals at every vertex
    (kept up to :data:`KEEP_VERTICES`, else None) for a picked vertex. ``mesh`` and
    ``mesh_phi``: the grid the quads and lines are drawn on, ``normals`` with each cell
    cut into m x m on the sphere where the cells are large (a coarse net), so that the
    flat quads do not sink under the sphere (None: ``normals`` itself)."""

    session: Session
    ix: np.ndarray
    iy: np.ndarray
    normals: np.ndarray
    phi: np.ndarray
    faces: np.ndarray
    lines: dict[str, tuple[np.ndarray, np.ndarray]]
    smooth: np.ndarray | None
    smooth_lines: dict[str, tuple[np.ndarray, np.ndarray]]
    max_normal_error: float | None
    direction: np.ndarray
    up: np.ndarray
    frame_points: np.ndarray
    full: np.ndarray | None
    mesh: np.ndarray | None = None  # the quads' points: ``normals`` refined (see _refine)
    mesh_phi: np.ndarray | None = None
    view: str = "gauss"

    def normal_at(self, i: int, j: int) -> np.ndarray | None:
        """The star normal of the full-resolution vertex (i, j) (the nearest shown one
        when the full map is not kept); None where the star spans no plane."""
        if self.full is not None:
            N = self.full[i, j]
        else:
            a = int(np.argmin(np.abs(self.ix - i)))
            b = int(np.argmin(np.abs(self.iy - j)))
            N = self.normals[a, b]
        return None if not np.all(np.isfinite(N)) else np.asarray(N, float)


KEEP_VERTICES = 1025**2
"""Up to this many vertices a view's data keeps its per-vertex arrays at full resolution
(for a picked vertex); beyond, the nearest shown vertex stands in."""


def _smooth_normals(s: Session, pipe: Pipeline, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    """The smooth frame's normal N = Phi^-1 (-i sigma_3) Phi of the shown stage at the
    vertices (ix, iy) of the session's lattice: float (len(ix), len(iy), 3)."""
    sol = pipe.smooth(s, (s.lam, 1.0))
    key = (id(sol), s.lam, s.shown_stage)
    with _NODE_NORMALS_LOCK:
        nodes = _NODE_NORMALS.get(key)
    if nodes is None or nodes[0]() is not sol:
        (psi,) = sol.frames(s.lam, [s.shown_stage])  # the frame march: seconds
        nodes = (weakref.ref(sol), frame_normals(psi))  # the cache keeps no solution
        with _NODE_NORMALS_LOCK:
            _NODE_NORMALS[key] = nodes
            while len(_NODE_NORMALS) > 4:
                _NODE_NORMALS.popitem(last=False)
    g = s.grid
    N = sol.y.interpolate(sol.x.interpolate(nodes[1], g.xs[ix], 0), g.ys[iy], 1)
    return N / np.linalg.norm(N, axis=-1, keepdims=True)


# the smooth normals at the solution's nodes, by (solution, lambda, stage): a change of n,
# of the sampling or of the display does not march the frame again
_NODE_NORMALS: OrderedDict = OrderedDict()
_NODE_NORMALS_LOCK = threading.Lock()


def _grid_faces(ok: np.ndarray) -> np.ndarray:
    """VTK's cell array of the quads (i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1) of a
    grid of vertices (mx, my) whose four corners are ``ok``, on the points in grid order
    (:func:`~kviewer.scene.meshes.grid_points`: i fastest)."""
    mx, my = ok.shape
    q = ok[:-1, :-1] & ok[1:, :-1] & ok[1:, 1:] & ok[:-1, 1:]
    ii, jj = np.nonzero(q)
    p = jj * mx + ii
    return np.c_[np.full(len(p), 4), p, p + 1, p + 1 + mx, p + mx].ravel()


def _line_runs(
    F: np.ndarray, axis: int, k: int, start: int, ok: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Every k-th line along ``axis`` (0: the x-lines j = start, start + k, ...) of a grid
    of points (mx, my, 3), broken where ``ok`` is False (runs of one point dropped):
    points (N, 3) and VTK's cell array of polylines."""
    P = F[:, start::k].transpose(1, 0, 2) if axis == 0 else F[start::k, :]
    good = (
        np.ones(P.shape[:2], bool)
        if ok is None
        else (ok[:, start::k].T if axis == 0 else ok[start::k, :])
    )
    padded = np.pad(good, ((0, 0), (1, 1)))
    d = np.diff(padded.astype(np.int8), axis=1)
    (r0, c0), (_, c1) = np.nonzero(d == 1), np.nonzero(d == -1)
    n = c1 - c0
    keep = n >= 2
    r0, c0, n = r0[keep], c0[keep], n[keep]
    if not len(n):
        return np.zeros((0, 3)), np.zeros(0, np.int64)
    pts = np.concatenate([P[r, c : c + m] for r, c, m in zip(r0, c0, n)])
    first = np.concatenate([[0], np.cumsum(n)[:-1]])
    cells = np.concatenate([np.r_[m, np.arange(f, f + m)] for f, m in zip(first, n)])
    return np.ascontiguousarray(pts), cells


def _facing(N: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The unit direction d (towards the camera) from which the largest area of the map's
    quads faces the camera: the maximum of sum area * max(0, centre . d) over 400
    directions (the image may wrap around the sphere, so its mean can point nowhere)."""
    from .camera import _fibonacci

    P = N.transpose(1, 0, 2).reshape(-1, 3)
    q = faces.reshape(-1, 5)[:, 1:]
    if not len(q):
        return np.array([0.0, 0.0, 1.0])
    q = q[:: max(1, len(q) // 4096)]  # a sample of the quads is enough to choose a view
    a, b, c, d = (P[q[:, k]] for k in range(4))
    A = 0.5 * np.linalg.norm(np.cross(c - a, d - b), axis=1)
    C = (a + b + c + d) / 4
    C = C / np.maximum(np.linalg.norm(C, axis=1, keepdims=True), 1e-12)
    cands = _fibonacci(200)
    cands = np.concatenate([cands, -cands])
    score = np.maximum(C @ cands.T, 0.0).T @ A
    return cands[int(np.argmax(score))]


REFINE_ANGLE = 0.08
"""Largest angle (radians) a drawn edge of the Gauss map spans: a chord of angle a sags
a^2 / 8 under the unit sphere, here 8e-4, well above the sphere drawn at radius 0.992."""


def _refine(N: np.ndarray, values: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Each cell of a grid of unit vectors N (mx, my, 3) cut into m x m: new points
    bilinear in the cell, put back on the unit sphere; ``values`` (mx, my) bilinear. NaN
    corners make their cells' points NaN. Returns ((mx - 1) m + 1, (my - 1) m + 1) grids."""
    if m <= 1:
        return N, values
    mx, my = values.shape

    def split(count: int) -> tuple[np.ndarray, np.ndarray]:
        t = np.arange((count - 1) * m + 1) / m
        i = np.minimum(np.floor(t).astype(int), count - 2)
        return i, t - i

    i, f = split(mx)
    j, g = split(my)
    f, g = f[:, None], g[None, :]
    w = [(1 - f) * (1 - g), f * (1 - g), (1 - f) * g, f * g]
    corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
    R = sum(wk[..., None] * N[np.ix_(a, b)] for wk, (a, b) in zip(w, corners))
    V = sum(wk * values[np.ix_(a, b)] for wk, (a, b) in zip(w, corners))
    with np.errstate(invalid="ignore", divide="ignore"):
        R = R / np.linalg.norm(R, axis=-1, keepdims=True)
    return R, V


def _refinement(N: np.ndarray) -> int:
    """How many parts each cell of the Gauss map needs (see :data:`REFINE_ANGLE`), at most
    as many as keep the drawn grid within DISPLAY_MAX cells a side."""
    cos = []
    for a, b in ((N[1:], N[:-1]), (N[:, 1:], N[:, :-1])):
        c = np.sum(a * b, axis=-1)
        cos.append(np.nanmin(c) if np.isfinite(c).any() else 1.0)
    angle = float(np.arccos(np.clip(min(cos), -1.0, 1.0)))
    most = max(1, DISPLAY_MAX // max(1, max(N.shape[:2]) - 1))
    return int(min(most, max(1, math.ceil(angle / REFINE_ANGLE))))


def prepare_gauss(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    smooth: bool = True,
    cancel: Callable[[], None] = _nothing,
) -> GaussData:
    """The star normals (:func:`star_normals`) of the shown stage, the quads and lines of
    their net on the sphere, the smooth normals (with ``smooth``) and the camera: numpy
    only, thread-safe (``pipeline`` used by this thread only)."""
    pipe = pipeline or Pipeline()
    _, F, phi, _ = _stage_arrays(s, pipe)
    check_finite(F, "the net")
    cancel()
    N = star_normals(F, phi)
    ix, iy = _shown(phi.shape)
    sub = np.ix_(ix, iy)
    Ns, phis = N[sub], phi[sub]
    folded = np.arccos(np.cos(phis))
    m = _refinement(Ns)
    mesh, mesh_phi = _refine(Ns, folded, m)
    finite = np.all(np.isfinite(mesh), axis=-1)
    faces = _grid_faces(finite)
    Nclean = np.where(finite[..., None], mesh, 0.0)
    k = stride_for(max(Ns.shape[:2]) - 1, 12)  # fewer lines than on the surface: it is small
    origin = origin_among(s.grid, ix, iy)
    lines = {
        family: _line_runs(1.003 * Nclean, axis, k * m, (origin[1 - axis] * m) % (k * m), finite)
        for axis, family in ((0, "x_lines"), (1, "y_lines"))
    }
    cancel()
    Nsm, smooth_lines, err = None, {}, None
    if smooth:
        Nsm = _smooth_normals(s, pipe, ix, iy)
        Nsm_mesh, _ = _refine(Nsm, np.zeros(Nsm.shape[:2]), m)
        smooth_lines = {
            # under the discrete lines: seen where the two differ (drawn over them, a
            # green core muddied the red and blue of the two families)
            family: _line_runs(1.0015 * Nsm_mesh, axis, k * m, (origin[1 - axis] * m) % (k * m))
            for axis, family in ((0, "smooth_x"), (1, "smooth_y"))
        }
        err = float(np.nanmax(np.linalg.norm(Nsm - Ns, axis=-1)))
    # look at the image from outside the sphere, from where most of it faces the camera;
    # frame the image's front part and a rim of sphere around it
    d = _facing(Nclean, faces)
    P = mesh[finite]
    front = P[P @ d >= 0.05]
    reach = float(np.arccos(np.clip(front @ d, -1, 1)).max()) if len(front) else math.pi / 2
    reach = min(reach + math.radians(12), math.pi / 2)
    sph = _sphere_points()
    pts = np.concatenate([front, sph[sph @ d >= math.cos(reach)]])
    z = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    up = z - (z @ d) * d
    full = N if N.shape[0] * N.shape[1] <= KEEP_VERTICES else None
    return GaussData(
        s, ix, iy, Ns, folded, faces, lines, Nsm, smooth_lines, err,
        d, up / np.linalg.norm(up), pts, full, mesh, mesh_phi,
    )  # fmt: skip


def _sphere_points() -> np.ndarray:
    """Points of the unit sphere, for framing (a 48 x 24 latitude-longitude grid)."""
    t, p = np.meshgrid(np.linspace(0, 2 * np.pi, 48), np.linspace(0, np.pi, 24))
    return np.stack([np.sin(p) * np.cos(t), np.sin(p) * np.sin(t), np.cos(p)], -1).reshape(-1, 3)


_SPHERE_MESHES: dict[str, pv.PolyData] = {}


def _sphere_meshes() -> tuple[pv.PolyData, pv.PolyData]:
    """The sphere (a little inside the unit sphere, so the map on it is never hidden by
    it) and its parallels and meridians as one polyline mesh; made once."""
    if not _SPHERE_MESHES:
        _SPHERE_MESHES["sphere"] = pv.Sphere(radius=0.992, theta_resolution=96, phi_resolution=64)
        t = np.linspace(0, 2 * np.pi, 181)
        rings = []
        for lat in np.radians([-60, -30, 0, 30, 60]):
            rings.append(np.stack([np.cos(lat) * np.cos(t), np.cos(lat) * np.sin(t),
                                   np.full_like(t, np.sin(lat))], 1))  # fmt: skip
        for lon in np.radians(np.arange(0, 180, 30)):
            rings.append(np.stack([np.cos(t) * np.cos(lon), np.cos(t) * np.sin(lon), np.sin(t)], 1))
        m = len(t)
        cells = np.concatenate([np.r_[m, np.arange(r * m, (r + 1) * m)] for r in range(len(rings))])
        _SPHERE_MESHES["graticule"] = pv.PolyData(0.993 * np.concatenate(rings), lines=cells)
    return _SPHERE_MESHES["sphere"], _SPHERE_MESHES["graticule"]


def _polydata(points: np.ndarray, cells: np.ndarray) -> pv.PolyData:
    return pv.PolyData(points, lines=cells) if len(cells) else pv.PolyData(np.zeros((1, 3)))


def draw_gauss(
    plotter: pv.Plotter,
    data: GaussData,
    *,
    pick: tuple[int, int] | None = None,
    caption: bool = True,
    note: bool = False,
    fit: bool = True,
) -> ViewResult:
    """The Gauss map of :func:`prepare_gauss` in ``plotter``: the star normals as a quad
    net on the unit sphere, coloured by phi, with its two families of lines in the net's
    colours; the smooth normals' lines (thin, dark green) when prepared; the normal of a
    picked vertex (i, j) as an orange marker. Seen from outside the sphere, from where most
    of the image faces the camera (``fit``).

    The sphere is opaque and hides the far side of the map: a translucent sphere without
    depth peeling composites its own far and near triangles in mesh order, which showed
    as grey saw teeth over the map. The map's quads are unlit (a sheet that folds back
    near sin phi = 0, where the Gauss map folds, keeps its colour) and translucent (where
    the map covers the sphere twice, near its folds, both sheets show, darker), so they
    need no depth peeling either. ``result.numbers["max_normal_error"]`` is
    max |N^eps - N| at the shown vertices."""
    s = data.session
    result = ViewResult("gauss", note=NOTES["gauss"])
    lw = _line_width(plotter)
    sphere, graticule = _sphere_meshes()
    plotter.add_mesh(
        sphere, color=_SPHERE, specular=0.3, specular_power=30, smooth_shading=True,
        reset_camera=False, render=False,
    )  # fmt: skip
    plotter.add_mesh(
        graticule, color="#b7c0ca", line_width=max(1.0, 0.6 * lw), reset_camera=False, render=False
    )
    grid = data.normals if data.mesh is None else data.mesh
    values = data.phi if data.mesh_phi is None else data.mesh_phi
    pts = grid_points(np.where(np.isfinite(grid), grid, 0.0))
    mesh = pv.PolyData(pts, faces=data.faces) if len(data.faces) else pv.PolyData(pts)
    mesh.point_data["phi"] = np.ascontiguousarray(values.T).ravel()
    actor = plotter.add_mesh(
        mesh, scalars="phi", cmap=CMAPS["phi"], clim=(0, np.pi), show_scalar_bar=False,
        lighting=False, smooth_shading=False, opacity=0.6, reset_camera=False, render=False,
    )  # fmt: skip
    _push_back(actor.mapper, 1.0)
    result.meshes["gauss"] = mesh
    for family, (P, cells) in data.lines.items():
        m = _polydata(P, cells)
        plotter.add_mesh(
            m, color=COLORS[family], line_width=1.6 * lw, reset_camera=False, render=False
        )
        result.meshes[f"gauss_{family}"] = m
    entries = [
        ("x-lines (a₀ family)" if not _ascii() else "x-lines (a0 family)", COLORS["x_lines"]),
        ("y-lines (b₀ family)" if not _ascii() else "y-lines (b0 family)", COLORS["y_lines"]),
    ]
    if data.smooth is not None:
        for family, (P, cells) in data.smooth_lines.items():
            m = _polydata(P, cells)
            plotter.add_mesh(
                m,
                color=_SMOOTH_LINES,
                line_width=max(1.0, 0.7 * lw),
                reset_camera=False,
                render=False,
            )
            result.meshes[f"gauss_{family}"] = m
        result.meshes["smooth"] = pv.PolyData(grid_points(data.smooth))
        result.numbers["max_normal_error"] = float(data.max_normal_error)
        entries.append(("smooth normals N", _SMOOTH_LINES))
    legend = _phi_legend(plotter.renderer)
    result.legends.append(legend)
    title = ""
    if caption:
        stage = f", stage {s.shown_stage}" if s.chain else ""
        title = f"Gauss map: unit normals of the vertex stars{stage}"
        if data.smooth is not None:
            diff = _abs("Nᵋ − N") if not _ascii() else _abs("N_eps - N")
            title += f"  (max {diff} = {sci(result.numbers['max_normal_error'])})"
    top = _caption(plotter.renderer, title, NOTES["gauss"] if note else None)
    _line_legend(plotter.renderer, entries, top)
    if fit:
        _fit_3d(
            plotter,
            data.frame_points,
            top=top + 0.02,
            bottom=legend.top_fraction(plotter.renderer.GetSize()[1]),
            direction=data.direction,
            up=data.up,
        )
    result.caption = title
    if pick is not None:
        mark_pick(plotter, data, result, pick)
    return result


def gauss_view(
    plotter: pv.Plotter,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    smooth: bool = True,
    caption: bool = True,
    note: bool = False,
) -> ViewResult:
    """:func:`prepare_gauss` and :func:`draw_gauss` in one."""
    data = prepare_gauss(s, pipeline=pipeline, smooth=smooth)
    return draw_gauss(plotter, data, caption=caption, note=note)


# --- the parameter plane ---------------------------------------------------------------


def _nice_ticks(lo: float, hi: float, most: int = 6) -> np.ndarray:
    span = hi - lo
    raw = span / max(1, most - 1)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    t = np.arange(math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9) + 1) * step
    return t + 0.0


def _fmt_tick(v: float) -> str:
    text = f"{v:g}"
    return text.replace("-", "−") if not _ascii() else text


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


def check_pick(s: Session, pick) -> tuple[int, int] | None:
    """A picked vertex (i, j) of the session's net, checked: ValueError with the reason."""
    if pick is None:
        return None
    if not isinstance(pick, (tuple, list)) or len(pick) != 2:
        raise ValueError(f"pick must be a vertex (i, j), got {pick!r}")
    pi, pj = (check_integer(v, "a picked vertex index") for v in pick)
    g = s.grid
    if not (0 <= pi <= g.nx and 0 <= pj <= g.ny):
        raise ValueError(f"vertex ({pi}, {pj}) is outside the net 0..{g.nx} x 0..{g.ny}")
    return pi, pj


def prepare_domain(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    phi: str = "net",
    cancel: Callable[[], None] = _nothing,
) -> DomainData:
    """phi on the parameter plane (the net's, or the smooth solution's at the same
    vertices) and its curves sin phi = 0 (:func:`zero_contours`): numpy only."""
    if phi not in ("net", "smooth"):
        raise ValueError(f"phi must be 'net' or 'smooth', got {phi!r}")
    pipe = pipeline or Pipeline()
    g = s.grid
    ix, iy = display_indices(g.nx), display_indices(g.ny)
    if phi == "net":
        values = pipe.net(s).phi(s.shown_stage)[np.ix_(ix, iy)]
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
    result = ViewResult("domain", note=NOTES["domain"])
    mesh = grid_mesh(plane, phi=np.arccos(np.cos(data.values)))
    plotter.add_mesh(
        mesh, scalars="phi", cmap=CMAPS["phi"], clim=(0, np.pi), show_scalar_bar=False,
        lighting=False, reset_camera=False, render=False,
    )  # fmt: skip
    result.meshes["plane"] = mesh
    lw = _line_width(plotter)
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
            sing, color=_SINGULAR, line_width=3.5 * lw, reset_camera=False, render=False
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
    fs = _font(ren)
    legend = _phi_legend(ren)
    result.legends.append(legend)
    title = ""
    if caption:
        stage = f", stage {s.shown_stage}" if s.chain else ""
        which = "the net's φ" if not _ascii() else "the net's phi"
        if data.which == "smooth":
            which = which.replace("the net's", "the smooth")
        title = f"Parameter plane (x, y), coloured by {which}{stage}"
    top = _caption(ren, title, NOTES["domain"] if note else None)
    entries = [
        ("y = 0: a₀" if not _ascii() else "y = 0: a0", COLORS["x_lines"]),
        ("x = 0: b₀" if not _ascii() else "x = 0: b0", COLORS["y_lines"]),
        ("sin φ = 0" if not _ascii() else "sin phi = 0", _SINGULAR),
    ]
    _line_legend(ren, entries, top)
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
    for t in _nice_ticks(b.x0, b.x1):
        marks += [[t, b.y0, z], [t, b.y0 - tick, z]]
        x, y = px(t, b.y0 - tick)
        _text(ren, _fmt_tick(t), x, y - 0.25 * fs, round(0.85 * fs), halign="center", valign="top")
    for t in _nice_ticks(b.y0, b.y1):
        marks += [[b.x0, t, z], [b.x0 - tick, t, z]]
        x, y = px(b.x0 - tick, t)
        _text(ren, _fmt_tick(t), x - 0.3 * fs, y, round(0.85 * fs), halign="right", valign="center")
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
    _text(ren, "x", x, y - 1.5 * fs, fs, halign="center", valign="top", bold=True)
    x, y = px(b.x0 - tick, (b.y0 + b.y1) / 2)
    _text(ren, "y", x - 2.9 * fs, y, fs, halign="right", valign="center", bold=True)
    result.caption = title
    result.numbers.update(pixels_per_unit=scale, focal_x=fx, focal_y=fy)
    if pick is not None:
        mark_pick(plotter, data, result, pick)
    return result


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


# --- a picked vertex -------------------------------------------------------------------


def mark_pick(plotter: pv.Plotter, data, result: ViewResult, pick) -> None:
    """Mark the vertex ``pick`` (i, j) of the net (full-resolution indices; None: no
    mark) in a drawn view, replacing its earlier mark: an orange disc with its (i, j) in
    the parameter plane, an orange ball at the vertex's normal on the Gauss map (none
    where the star spans no plane); other views have no mark. The mark's actors are
    ``result.actors["pick"]``."""
    for actor in result.actors.pop("pick", []):
        plotter.renderer.RemoveActor(actor)
    result.meshes.pop("pick", None)
    result.numbers.pop("pick_i", None)
    result.numbers.pop("pick_j", None)
    if pick is None or data.view not in ("gauss", "domain"):
        return
    pi, pj = check_pick(data.session, pick)
    ren = plotter.renderer
    fs = _font(ren)
    lw = _line_width(plotter)
    actors = []
    if data.view == "domain":
        g = data.session.grid
        scale = result.numbers["pixels_per_unit"]
        z = 4e-3 * max(g.box.width, g.box.height)
        P = np.array([g.xs[pi], g.ys[pj], z])
        rad = 0.4 * fs / scale
        disc = pv.Disc(center=P, inner=0.0, outer=rad, c_res=24)
        actors.append(
            plotter.add_mesh(disc, color=_PICK, lighting=False, reset_camera=False, render=False)
        )
        rim = pv.Circle(radius=rad, resolution=48).translate(P, inplace=False)
        actors.append(
            plotter.add_mesh(
                rim.extract_feature_edges(),
                color=_SINGULAR,
                line_width=lw,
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
        text_property(prop, round(0.85 * fs), _INK)
        prop.SetBold(True)
        prop.SetBackgroundColor(1.0, 1.0, 1.0)
        prop.SetBackgroundOpacity(0.8)
        ren.AddActor(label)
        actors.append(label)
    else:
        N = data.normal_at(pi, pj)
        if N is not None:
            ball = pv.Sphere(radius=0.035, center=1.01 * N, theta_resolution=16, phi_resolution=12)
            actors.append(
                plotter.add_mesh(ball, color=_PICK, specular=0.3, reset_camera=False, render=False)
            )
            result.meshes["pick"] = ball
    result.actors["pick"] = actors
    result.numbers.update(pick_i=pi, pick_j=pj)


# --- the Bianchi quadrilateral ---------------------------------------------------------


def bianchi_steps(s: Session) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two Baecklund steps of the Bianchi view: the first two of the session's chain,
    or :data:`DEFAULT_STEPS` when it has fewer. The seed is the session's net itself."""
    if len(s.chain) >= 2:
        return tuple(map(float, s.chain[0])), tuple(map(float, s.chain[1]))  # type: ignore[return-value]
    return DEFAULT_STEPS


@dataclass
class BianchiData:
    """F, F1, F2, F12 of the Bianchi quadrilateral at the shown vertices (each float
    (mx, my, 3)), the two steps (alpha, theta0), the closing error max |F12 - F21| and the
    origin's shown vertex."""

    session: Session
    surfaces: dict[str, np.ndarray]
    steps: tuple[tuple[float, float], tuple[float, float]]
    closing: float
    origin: tuple[int, int]
    direction: np.ndarray  # the camera's, for all four
    up: np.ndarray
    view: str = "bianchi"


def prepare_bianchi(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    steps=None,
    aspect: float = 4 / 3,
    cancel: Callable[[], None] = _nothing,
) -> BianchiData:
    """The four surfaces of :func:`bianchi_quadrilateral` of the session's net (seed:
    a0, b0) and two Baecklund steps (``steps``, default :func:`bianchi_steps`): numpy
    only (the quadrilateral solves its own two nets, chains [1, 12] and [2, 21]). The
    camera direction is chosen for a view (or each of the grid's panels) of ``aspect``
    (width / height)."""
    del pipeline
    step1, step2 = bianchi_steps(s) if steps is None else steps
    g = s.grid
    ix, iy = display_indices(g.nx), display_indices(g.ny)
    cancel()
    q = bianchi_quadrilateral(s.a0, s.b0, s.r, s.n, step1, step2, lam=s.lam, sampling=s.sampling)
    cancel()
    sub = np.ix_(ix, iy)
    surfaces = {"F": q.F[sub], "F1": q.F1[sub], "F2": q.F2[sub], "F12": q.F12[sub]}
    for name, F in surfaces.items():
        check_finite(F, f"the surface {name}")
    pooled = np.concatenate([F.reshape(-1, 3) for F in surfaces.values()])
    d, up = best_direction(pooled, float(aspect))
    return BianchiData(s, surfaces, q.steps, float(q.closing), origin_among(s.grid, ix, iy), d, up)


def draw_bianchi(
    plotter: pv.Plotter,
    data: BianchiData,
    *,
    layout: str = "grid",
    join: int | None = None,
    caption: bool = True,
    note: bool = False,
    fit: bool = True,
) -> ViewResult:
    """F, F1, F2, F12 of :func:`prepare_bianchi`.

    layout "grid": a ``Plotter(shape=(2, 2))`` (see :func:`make_plotter`), one surface
    a panel (F, F1 / F2, F12), all seen from one camera; "overlay": the four surfaces in
    one view, translucent, with the quadrilateral F -> F1 -> F12 -> F2 -> F joined at
    every ``join``-th vertex (default 8 a side: more is a tangle; 0: not joined). The
    closing error max |F12 - F21| is in the caption and in ``result.numbers["closing"]``.
    """
    if layout not in BIANCHI_LAYOUTS:
        raise ValueError(f"layout must be one of {BIANCHI_LAYOUTS}, got {layout!r}")
    if layout == "grid" and tuple(plotter.shape) != (2, 2):
        raise ValueError("the grid layout needs a Plotter with shape=(2, 2) (make_plotter)")
    if join is not None:
        join = check_integer(join, "join")
        if join < 0:
            raise ValueError(f"join must be at least 0, got {join}")
    surfaces = data.surfaces
    (a1, t1), (a2, t2) = data.steps
    closing = (
        f"max {_abs(_sub('F12') + ' − ' + _sub('F21'))} = {sci(data.closing)}"
        if not _ascii()
        else f"max |F12 - F21| = {sci(data.closing)}"
    )
    result = ViewResult("bianchi", note=NOTES["bianchi"], numbers={"closing": data.closing})
    lw = _line_width(plotter)
    pooled = np.concatenate([F.reshape(-1, 3) for F in surfaces.values()])
    alpha = "α" if not _ascii() else "alpha"
    theta = "θ" if not _ascii() else "theta"
    labels = {
        "F": "F  (seed)",
        "F1": f"{_sub('F1')}  ({alpha}₁ = {a1:g}, {theta}₁ = {t1:.3g})"
        if not _ascii()
        else f"F1  (alpha1 = {a1:g}, theta1 = {t1:.3g})",
        "F2": f"{_sub('F2')}  ({alpha}₂ = {a2:g}, {theta}₂ = {t2:.3g})"
        if not _ascii()
        else f"F2  (alpha2 = {a2:g}, theta2 = {t2:.3g})",
        "F12": f"{_sub('F12')} = {_sub('F21')}",
    }
    title = "Bianchi quadrilateral" if caption else ""
    if layout == "grid":
        d, up = data.direction, data.up
        for k, name in enumerate(surfaces):
            plotter.subplot(k // 2, k % 2)
            ren = plotter.renderer
            _net_actors(
                plotter, name, surfaces[name], None, result, color=BIANCHI_COLORS[name],
                origin=data.origin,
            )  # fmt: skip
            fs = _font(ren, 1.6)
            w, h = ren.GetSize()
            y = h - 0.5 * fs
            if name == "F" and (title or note):  # the title (and note) above F's label
                y = h * (1 - _caption(ren, title, NOTES["bianchi"] if note else None, 1.6))
            _text(ren, labels[name], 0.8 * fs, y, fs, _label_rgb(name), bold=True, valign="top")
            top = (h - y) / h
            bottom = 0.0
            if name == "F12":
                _text(ren, closing, w / 2, 0.5 * fs, round(0.9 * fs), halign="center")
                bottom = 1.6 * fs / h
            if fit:
                _fit_3d(plotter, pooled, top=top + 1.8 * fs / h, bottom=bottom, direction=d, up=up)
        plotter.subplot(0, 0)
        for ren in plotter.renderers:  # panel borders: a thin line between the four
            ren.SetBackground(*pv.Color(COLORS["background"]).float_rgb)
    else:
        ren = plotter.renderer
        for name, F in surfaces.items():
            _net_actors(
                plotter, name, F, None, result, color=BIANCHI_COLORS[name], lines=False,
                opacity=0.55,
            )  # fmt: skip
        F = surfaces["F"]
        k = max(1, -(-(max(F.shape[:2]) - 1) // 8)) if join is None else join
        if k:
            sel = (slice(None, None, k), slice(None, None, k))
            quad = np.stack([surfaces[n][sel].reshape(-1, 3) for n in ("F", "F1", "F12", "F2")], 1)
            m = len(quad)
            pts = quad.reshape(-1, 3)
            cells = np.c_[np.full(m, 5), np.arange(4 * m).reshape(m, 4), 4 * np.arange(m)].ravel()
            quads = pv.PolyData(pts, lines=cells)
            plotter.add_mesh(
                quads, color=COLORS["segments"], line_width=lw, reset_camera=False, render=False
            )
            result.meshes["quadrilaterals"] = quads
        top = _caption(
            ren, title + (f"   {closing}" if title else ""), NOTES["bianchi"] if note else None
        )
        _line_legend(ren, [(labels[n], _label_rgb(n)) for n in surfaces], top)
        if fit:
            _fit_3d(plotter, pooled, top=top + 0.05, direction=data.direction, up=data.up)
    result.caption = f"{title}  {closing}".strip()
    return result


def bianchi_view(
    plotter: pv.Plotter,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    steps=None,
    layout: str = "grid",
    join: int | None = None,
    caption: bool = True,
    note: bool = False,
) -> ViewResult:
    """:func:`prepare_bianchi` and :func:`draw_bianchi` in one."""
    if layout not in BIANCHI_LAYOUTS:
        raise ValueError(f"layout must be one of {BIANCHI_LAYOUTS}, got {layout!r}")
    if layout == "grid" and tuple(plotter.shape) != (2, 2):
        raise ValueError("the grid layout needs a Plotter with shape=(2, 2) (make_plotter)")
    w, h = plotter.window_size
    data = prepare_bianchi(s, pipeline=pipeline, steps=steps, aspect=w / h if w and h else 4 / 3)
    return draw_bianchi(plotter, data, layout=layout, join=join, caption=caption, note=note)


# --- any view --------------------------------------------------------------------------

PREPARE_OPTIONS = {
    "surface": set(),
    "gauss": {"smooth"},
    "domain": {"phi"},
    "bianchi": {"steps", "aspect"},
}
DRAW_OPTIONS = {
    "surface": set(),
    "gauss": {"pick"},
    "domain": {"pick"},
    "bianchi": {"layout", "join"},
}


def _check_view(view: str) -> None:
    if view not in VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")


def prepare_view(
    view: str,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    cancel: Callable[[], None] = _nothing,
    **options,
):
    """The slow half of ``view`` (:data:`VIEWS`): solves, normals, contours, surfaces;
    numpy only, so a worker thread may run it (``pipeline`` used by that thread only;
    ``cancel`` is called between phases and may raise to stop). ``options`` are
    :data:`PREPARE_OPTIONS`. Returns the view's data for :func:`draw_view`."""
    _check_view(view)
    extra = set(options) - PREPARE_OPTIONS[view]
    if extra:
        raise ValueError(f"the {view} view has no option {', '.join(sorted(extra))}")
    fn = {
        "surface": prepare_surface,
        "gauss": prepare_gauss,
        "domain": prepare_domain,
        "bianchi": prepare_bianchi,
    }[view]
    return fn(s, pipeline=pipeline, cancel=cancel, **options)


def draw_view(plotter: pv.Plotter, data, **options) -> ViewResult:
    """The fast half: draw prepared ``data`` into ``plotter`` (VTK only, the thread that
    owns the plotter). ``options``: caption, note, fit (frame the camera; False keeps
    the user's), and :data:`DRAW_OPTIONS` of the view."""
    extra = set(options) - DRAW_OPTIONS[data.view] - {"caption", "note", "fit"}
    if extra:
        raise ValueError(f"the {data.view} view has no option {', '.join(sorted(extra))}")
    fn = {
        "surface": draw_surface,
        "gauss": draw_gauss,
        "domain": draw_domain,
        "bianchi": draw_bianchi,
    }[data.view]
    # pyvista renders the window after every add_mesh once it is shown (50-150 ms each in
    # software GL): not while a view is built; the caller renders once
    was = plotter.suppress_rendering
    plotter.suppress_rendering = True
    try:
        return fn(plotter, data, **options)
    finally:
        plotter.suppress_rendering = was


def clear_view(plotter: pv.Plotter, result: ViewResult | None) -> None:
    """Remove everything a view drew (its legends' layout observers too), for the next
    one; the camera is kept."""
    if result is not None:
        for legend in result.legends:
            legend.renderer.RemoveObserver(legend._observer)
        result.legends.clear()
        result.actors.clear()
    for ren in plotter.renderers:
        ren.clear_actors()  # pyvista's bookkeeping of what add_mesh added
        ren.RemoveAllViewProps()  # and the text actors added to VTK directly


# --- the build animation ---------------------------------------------------------------


@dataclass(frozen=True)
class BuildFrame:
    """One frame of the build: ``stage`` 0 is Hirota's fill (``t`` = the diagonal
    |i - i0| + |j - j0| reached, in shown vertices); stage k >= 1 is Baecklund step k in
    ``phase`` "x" (theta along the x-axis, |i - i0| <= t) or "y" (the columns, all i,
    |j - j0| <= t)."""

    stage: int
    phase: str
    t: int


class BuildAnimation:
    """The net being built, frame by frame (see the module docstring).

    ``len(anim)`` frames; ``anim.show(plotter, t)`` draws frame t into ``plotter``: the
    first call creates the actors and the camera (one for all frames), later calls update
    the meshes in place, so a movie writer loops ``for t in range(len(anim))``, shows and
    takes a screenshot. Frames are counted on the shown vertices (at most ``most`` cells
    a side: every k-th vertex of a larger net, with its own i0, j0). ``quality`` gives
    the plotter anti-aliasing and depth peeling (pictures, movies); a window's view
    keeps its cheap defaults with False. Making one is numpy only (a worker may).
    """

    def __init__(
        self,
        s: Session,
        *,
        pipeline: Pipeline | None = None,
        most: int = 64,
        ghost: bool = True,
        caption: bool = True,
        quality: bool = True,
    ) -> None:
        most = check_integer(most, "most")
        if most < 1:
            raise ValueError(f"most must be at least 1, got {most}")
        pipe = pipeline or Pipeline()
        net = pipe.net(s)
        g = net.grid
        ix, iy = display_indices(g.nx, most), display_indices(g.ny, most)
        self.stages = s.shown_stage
        F = net.surfaces(s.lam, list(range(self.stages + 1)))
        sub = np.ix_(ix, iy)
        self.F = [Fk[sub] for Fk in F]
        for k, Fk in enumerate(self.F):
            check_finite(Fk, f"stage {k} of the net")
        self.phi = [net.phi(k)[sub] for k in range(self.stages + 1)]
        # the origin among the shown vertices (display_indices keeps the multiples of k)
        self.i0 = (
            int(np.flatnonzero(ix == g.i0)[0]) if g.i0 in ix else int(np.argmin(abs(ix - g.i0)))
        )
        self.j0 = (
            int(np.flatnonzero(iy == g.j0)[0]) if g.j0 in iy else int(np.argmin(abs(iy - g.j0)))
        )
        mx, my = len(ix), len(iy)
        I, J = np.meshgrid(np.arange(mx), np.arange(my), indexing="ij")
        self._di, self._dj = np.abs(I - self.i0), np.abs(J - self.j0)
        self.ghost, self.caption, self.quality = ghost, caption, quality
        frames = [BuildFrame(0, "hirota", t) for t in range(int((self._di + self._dj).max()) + 1)]
        for k in range(1, self.stages + 1):
            frames += [BuildFrame(k, "x", t) for t in range(int(self._di.max()) + 1)]
            frames += [BuildFrame(k, "y", t) for t in range(1, int(self._dj.max()) + 1)]
        self.frames = frames
        self.session = s
        self._plotter: pv.Plotter | None = None
        self._actors: dict = {}

    def __len__(self) -> int:
        return len(self.frames)

    def filled(self, t: int) -> tuple[int, np.ndarray]:
        """The surface being built in frame t and its vertices present there: (stage,
        bool (mx, my))."""
        fr = self.frames[check_integer(t, "t")] if 0 <= t < len(self.frames) else None
        if fr is None:
            raise ValueError(f"frame {t} is out of range 0..{len(self.frames) - 1}")
        if fr.phase == "hirota":
            return 0, self._di + self._dj <= fr.t
        if fr.phase == "x":
            return fr.stage, (self._dj == 0) & (self._di <= fr.t)
        return fr.stage, self._dj <= fr.t

    def caption_of(self, t: int) -> str:
        fr = self.frames[t]
        if fr.phase == "hirota":
            T = int((self._di + self._dj).max())
            d = f"{_abs('i − i₀')} + {_abs('j − j₀')}" if not _ascii() else "|i - i0| + |j - j0|"
            return f"Hirota's equation (dABeqnHirota): the squares with {d} ≤ {fr.t} (of {T})"
        th = "θ" if not _ascii() else "theta"
        if fr.phase == "x":
            i = _abs("i − i₀") if not _ascii() else "|i - i0|"
            return f"Baecklund step {fr.stage}: {th} along the x-axis (dBTx), {i} ≤ {fr.t}"
        j = _abs("j − j₀") if not _ascii() else "|j - j0|"
        return f"Baecklund step {fr.stage}: {th} up and down the columns (dBTy), {j} ≤ {fr.t}"

    def show(self, plotter: pv.Plotter, t: int) -> ViewResult:
        """Draw frame t into ``plotter`` (actors made on the first call)."""
        stage, mask = self.filled(t)
        if plotter is not self._plotter:
            self._setup(plotter)
        a = self._actors
        part = _partial_net(self.F[stage], self.phi[stage], mask, (self.i0, self.j0))
        a["net_mesh"].copy_from(part["quads"], deep=True)
        a["lines_mesh"].copy_from(part["lines"], deep=True)
        # the stages done: the seed (and earlier steps) ghosted once a step is under way
        for k, mesh in enumerate(a["done"]):
            mesh.SetVisibility(k < stage)
        for k, actor in enumerate(a["ghosts"]):
            actor.SetVisibility(self.ghost and k == stage)
        fr = self.frames[t]
        for k, (ax_y0, ax_x0) in enumerate(a["axes"]):
            # the seed's axes are its data; a step's axes appear with its lines
            ax_y0.SetVisibility(k == stage == 0)
            ax_x0.SetVisibility(k == stage == 0)
        # theta along the x-axis is a curve: drawn thick while dBTx runs
        a["lines_actor"].prop.line_width = (3.0 if fr.phase == "x" else 1.3) * _line_width(plotter)
        a["caption"].SetInput(self.caption_of(t) if self.caption else "")
        return ViewResult(
            "build",
            {"net": a["net_mesh"], "lines": a["lines_mesh"]},
            self.caption_of(t),
            NOTES["build"],
            legends=[a["legend"]],
        )

    def _setup(self, plotter: pv.Plotter) -> None:
        self._plotter = plotter
        if self.quality:  # pictures and movies; a window keeps its cheap defaults
            _quality(plotter)
        else:
            plotter.renderer.set_background(COLORS["background"])
        lw = _line_width(plotter)
        a = self._actors = {}
        # made from the whole seed, so that the arrays the mappers colour by exist
        empty = _partial_net(self.F[0], self.phi[0], np.ones_like(self._di, bool))
        a["net_mesh"], a["lines_mesh"] = empty["quads"], empty["lines"]
        act = plotter.add_mesh(
            a["net_mesh"],
            scalars="phi",
            cmap=CMAPS["phi"],
            clim=(0, np.pi),
            show_scalar_bar=False,
            ambient=0.25,
            diffuse=0.75,
            reset_camera=False,
            render=False,
        )
        _push_back(act.mapper, 1.0)
        a["lines_actor"] = plotter.add_mesh(
            a["lines_mesh"],
            scalars="family",
            preference="cell",
            cmap=[COLORS["x_lines"], COLORS["y_lines"]],
            clim=(0, 1),
            show_scalar_bar=False,
            line_width=1.3 * lw,
            reset_camera=False,
            render=False,
        )
        # the whole of each surface, very faint, to be filled; earlier stages as ghosts
        a["ghosts"], a["done"] = [], []
        for F in self.F:
            m = grid_mesh(F)
            for kind, opacity in (("ghosts", 0.08), ("done", 0.25)):
                actor = plotter.add_mesh(
                    m,
                    color=COLORS["ghost"],
                    opacity=opacity,
                    reset_camera=False,
                    render=False,
                    smooth_shading=True,
                    specular=0.0,
                )
                _push_back(actor.mapper, 3.0)
                a[kind].append(actor)
        ren = plotter.renderer
        legend = _phi_legend(ren)
        fs = _font(ren)
        w, h = ren.GetSize()
        a["caption"] = _text(ren, "", 0.8 * fs, h - 0.6 * fs, fs, valign="top")
        a["legend"] = legend
        # the Goursat data, given from the start: the curves y = 0 (an x-line, from a0)
        # and x = 0 (a y-line, from b0) of each surface, drawn thick
        a["axes"] = []
        for F in self.F:
            pair = []
            for pts, color in (
                (F[:, self.j0], COLORS["x_lines"]),
                (F[self.i0, :], COLORS["y_lines"]),
            ):
                pair.append(
                    plotter.add_mesh(
                        pv.lines_from_points(pts),
                        color=color,
                        line_width=3.0 * lw,
                        reset_camera=False,
                        render=False,
                    )
                )
            a["axes"].append(pair)
        pooled = np.concatenate([F.reshape(-1, 3) for F in self.F])
        _fit_3d(plotter, pooled, top=2.0 * fs / h, bottom=legend.top_fraction(h))


def _partial_net(
    F: np.ndarray, phi: np.ndarray, mask: np.ndarray, origin: tuple[int, int] = (0, 0)
) -> dict[str, pv.PolyData]:
    """The vertices of ``mask`` of a net (exactly those points), the quads with all four
    corners among them coloured by phi, and the asymptotic lines (every k-th) between
    neighbouring vertices present (``family`` 0 along x, 1 along y)."""
    mx, my = mask.shape
    index = np.full(mask.shape, -1)
    index[mask] = np.arange(int(mask.sum()))
    pts = F[mask] if mask.any() else np.zeros((0, 3))
    q = mask[:-1, :-1] & mask[1:, :-1] & mask[1:, 1:] & mask[:-1, 1:]
    ii, jj = np.nonzero(q)
    corners = np.stack(
        [index[ii, jj], index[ii + 1, jj], index[ii + 1, jj + 1], index[ii, jj + 1]], 1
    )
    faces = np.c_[np.full(len(corners), 4), corners].ravel()
    quads = pv.PolyData(pts, faces=faces) if len(pts) else pv.PolyData()
    if len(pts):
        quads.point_data["phi"] = np.arccos(np.cos(phi[mask]))
    k = stride_for(max(mx, my) - 1)
    segs, fam = [], []
    ex = mask[:-1, :] & mask[1:, :]  # x-edges (i, j)-(i + 1, j) on the lines j = 0, k, ...
    ex[:, (np.arange(my) - origin[1]) % k != 0] = False  # lines through the origin
    a, b = np.nonzero(ex)
    segs.append(np.stack([index[a, b], index[a + 1, b]], 1))
    fam.append(np.zeros(len(a)))
    ey = mask[:, :-1] & mask[:, 1:]
    ey[(np.arange(mx) - origin[0]) % k != 0, :] = False
    a, b = np.nonzero(ey)
    segs.append(np.stack([index[a, b], index[a, b + 1]], 1))
    fam.append(np.ones(len(a)))
    seg = np.concatenate(segs)
    if len(seg) and len(pts):
        lines = pv.PolyData(pts, lines=np.c_[np.full(len(seg), 2), seg].ravel())
        lines.cell_data["family"] = np.concatenate(fam)
    else:  # a lone vertex: the point itself (a vertex cell), so the frame is not empty
        lines = pv.PolyData(pts)
        lines.cell_data["family"] = np.zeros(lines.n_cells)
    return {"quads": quads, "lines": lines}


def build_frames(s: Session, **options) -> BuildAnimation:
    """The build animation of the session (:class:`BuildAnimation`)."""
    return BuildAnimation(s, **options)


# --- plotters and pictures -------------------------------------------------------------


def make_plotter(
    view: str, size: tuple[int, int] = (1200, 900), *, layout: str = "grid", off_screen: bool = True
) -> pv.Plotter:
    """An off-screen plotter for ``view`` at ``size`` (the Bianchi grid has four panels)."""
    if view not in VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
    shape = (2, 2) if view == "bianchi" and layout == "grid" else (1, 1)
    return pv.Plotter(
        off_screen=off_screen,
        window_size=[int(v) for v in size],
        shape=shape,
        border=shape != (1, 1),
        border_color="#c8ccd2",
        border_width=1,
    )


def render_view(
    s: Session,
    view: str,
    path: str | None,
    *,
    size: tuple[int, int] = (1200, 900),
    pipeline: Pipeline | None = None,
    background: str | None = None,
    caption: bool = True,
    note: bool = False,
    **options,
) -> np.ndarray:
    """Render one view of the session off-screen and write it to the PNG ``path`` (written
    atomically, carrying the session); None writes nothing. Returns the image (h, w, 3).

    ``options`` go to the view: gauss ``smooth``, ``pick``; domain ``phi``, ``pick``;
    bianchi ``steps``, ``layout``, ``join``. ValueError for an unknown view, a bad option
    or size, before any work.
    """
    _check_view(view)
    extra = set(options) - PREPARE_OPTIONS[view] - DRAW_OPTIONS[view]
    if extra:
        raise ValueError(f"the {view} view has no option {', '.join(sorted(extra))}")
    if view == "bianchi" and options.get("layout", "grid") not in BIANCHI_LAYOUTS:
        raise ValueError(f"layout must be one of {BIANCHI_LAYOUTS}, got {options['layout']!r}")
    check_pick(s, options.get("pick"))
    picture_estimate(size, 1).check(True)
    background = check_background(background)
    if path is not None:
        if not str(path).lower().endswith(".png"):
            raise ValueError("a view is written as a .png file")
        check_output(path)
    prep = {k: v for k, v in options.items() if k in PREPARE_OPTIONS[view]}
    if view == "bianchi":
        prep.setdefault("aspect", size[0] / size[1])
    draw = {k: v for k, v in options.items() if k in DRAW_OPTIONS[view]}
    data = prepare_view(view, s, pipeline=pipeline, **prep)
    plotter = make_plotter(view, size, layout=options.get("layout", "grid"))
    try:
        if view != "surface":
            # the Gauss map needs no depth peeling (see draw_gauss)
            _quality(plotter, 0 if view == "gauss" else 6)
        draw_view(plotter, data, caption=caption, note=note, **draw)
        if background is not None:
            for r in plotter.renderers:
                r.set_background(background)
        plotter.render()
        img = plotter.screenshot(None)
    finally:
        plotter.close()
    if path is not None:
        save_png(img, path, s)
    return img
