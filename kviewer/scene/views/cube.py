"""The Baecklund cube view: three Baecklund transforms F1, F2, F3 of the session's net at
one vertex, the cube F, F1, F2, F3, F12, F13, F23, F123 they span
(:func:`~kviewer.core.consistency.baecklund_cube`), its closing error in a caption, and
in a corner the lattice Z^2 x Z of the paper's Fig. 1, in which a surface and its
transforms are the layers of one lattice.

The corners are balls with their names, the twelve edges are drawn in the colour of
their Baecklund direction, the six faces (Bianchi quadrilaterals, not planar) lightly
shaded. Every label is a text actor anchored at its corner (it follows the camera when
the view is turned) and the camera is fitted so that every label lies inside the
picture at any size.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ...core.consistency import CUBE_EDGES, CUBE_FACES, CUBE_NAMES, baecklund_cube
from ...core.geometry import graph_direction
from ...core.net import check_backlund
from ...core.pipeline import Pipeline
from ...core.session import Session
from .. import _vtk as vtk
from ..camera import fit_view
from ..legend import sci, text_property
from ..meshes import grid_surface
from ._base import View, ViewResult, check_pick, nothing
from ._text import INK, add_caption, add_text, bars, font, plain, subscript, text_box

__all__ = [
    "CUBE_COLORS",
    "DEFAULT_CUBE_STEPS",
    "NOTE",
    "VIEW",
    "CubeData",
    "cube_steps",
    "cube_view",
    "draw_cube",
    "prepare_cube",
]

NOTE = (
    "Three-dimensional consistency. The paper treats a Baecklund transformation as a "
    "third lattice direction: a surface F and its transforms F1, F2, ... are the layers "
    "of one lattice Z^2 x Z (Fig. 1, the corner), mesh eps along x and y and 1 across. "
    "Its equations are consistent on every cube, and so are three Baecklund steps: from "
    "F the steps 1, 2, 3 give F1, F2, F3; Bianchi permutability closes each face, and "
    "F123 comes out the same whichever face it is reached by. Each edge of direction k "
    "has the length 2 lam alpha_k / (alpha_k^2 + lam^2) (DBack); F1, F2, F3 lie in the "
    "tangent plane of F."
)

DEFAULT_CUBE_STEPS = ((0.4, 5.7), (1.2, 4.4), (2.8, 0.4))
"""The Baecklund steps (alpha, theta0) of the cube when the session's chain has fewer than
three: chosen among a few hundred for a cube that reads well (no face seen crossed, the
corners clear of each other and of the edges) on the generic preset; the vertex is then
picked where the cube draws clearest (:func:`~kviewer.core.consistency.baecklund_cube`)."""

CUBE_COLORS = {1: "#d1603d", 2: "#3b7dc4", 3: "#3f9b57"}
"""The three Baecklund directions: step 1 orange-red, step 2 blue (as in the Bianchi
view), step 3 green."""

_FACE = "#9aa6b4"
_BALL = "#3a3f45"
_BALL_RADIUS = 0.04  # of the mean edge length
_LATTICE = "#8d99a6"
_HALO = "#eef0f2"  # the views' background


def cube_steps(s: Session) -> tuple[tuple[float, float], ...]:
    """The three Baecklund steps of the cube: the first three of the session's chain, or
    :data:`DEFAULT_CUBE_STEPS` when it has fewer. The seed is the session's net itself."""
    if len(s.chain) >= 3:
        return tuple(tuple(map(float, step)) for step in s.chain[:3])
    return DEFAULT_CUBE_STEPS


@dataclass
class CubeData:
    """The cube at its vertex: the eight corners by name (float (3,) each), the steps,
    the closing error (max distance of the three routes to F123), the edges' error
    against DBack's length, the vertex (i, j) and the camera's direction and up."""

    session: Session
    points: dict[str, np.ndarray]
    steps: tuple[tuple[float, float], ...]
    lengths: np.ndarray
    closing: float
    closing_net: float
    edge_error: float
    vertex: tuple[int, int]
    direction: np.ndarray
    up: np.ndarray
    view: str = "cube"


def prepare_cube(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    steps=None,
    vertex=None,
    aspect: float = 4 / 3,
    cancel: Callable[[], None] = nothing,
) -> CubeData:
    """The cube of :func:`baecklund_cube` of the session's net (seed: a0, b0) and three
    Baecklund steps (``steps``, default :func:`cube_steps`) at ``vertex`` (default: where
    it draws clearest): numpy only (three nets are solved, one a route to F123). The
    camera direction is the one the cube reads best from, whatever the frame's
    ``aspect`` (taken as every view takes it)."""
    del pipeline
    steps = cube_steps(s) if steps is None else tuple(steps)
    cancel()
    c = baecklund_cube(s.a0, s.b0, s.r, s.n, steps, vertex=vertex, lam=s.lam, sampling=s.sampling)
    cancel()
    points = {k: np.asarray(v, float) for k, v in c.points.items()}
    pooled = np.array([points[k] for k in CUBE_NAMES])
    if not np.isfinite(pooled).all():
        raise ValueError("the Baecklund cube is not finite (a net blew up): lower eps or alpha")
    d, up = _camera(points)
    del aspect  # the drawing's direction reads the cube, not the frame
    return CubeData(
        s, points, c.steps, c.lengths, c.closing, c.closing_net, c.edge_error,
        (c.i, c.j), d, up,
    )  # fmt: skip


def _camera(points: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The direction the cube reads best from (:func:`~kviewer.core.geometry.graph_direction`:
    fewest crossing edges, corners apart) and the up vector that puts F at the bottom and
    F123 at the top, as the lattice's layers rise."""
    index = {k: n for n, k in enumerate(CUBE_NAMES)}
    P = np.array([points[k] for k in CUBE_NAMES])
    edges = [(index[a], index[b]) for a, b, _ in CUBE_EDGES]
    d = graph_direction(P, edges, [[index[c] for c in f] for f in CUBE_FACES])
    rise = points["F123"] - points["F"]
    up = rise - (rise @ d) * d
    if np.linalg.norm(up) < 1e-9 * (np.linalg.norm(rise) + 1e-300):
        up = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    return d, up / np.linalg.norm(up)


def _bilinear(points: dict[str, np.ndarray], face, m: int = 8) -> np.ndarray:
    """The bilinear patch spanned by a face's four corners: float (m + 1, m + 1, 3)."""
    a, b, c, d = (points[k] for k in face)
    u = np.linspace(0.0, 1.0, m + 1)[:, None, None]
    v = np.linspace(0.0, 1.0, m + 1)[None, :, None]
    return (1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * c + (1 - u) * v * d


def _sample_faces(points: dict[str, np.ndarray]) -> np.ndarray:
    return np.concatenate([_bilinear(points, f, 4).reshape(-1, 3) for f in CUBE_FACES])


def _faces_mesh(points: dict[str, np.ndarray], m: int = 8) -> pv.PolyData:
    """The six faces as bilinear patches of m x m quads each."""
    return pv.merge([grid_surface(_bilinear(points, face, m)) for face in CUBE_FACES])


def _names(plain_text: bool) -> dict[str, str]:
    return {k: (k if plain_text else subscript(k)) for k in CUBE_NAMES}


def _label(renderer, text: str, at: np.ndarray, offset, size: int, color=INK) -> vtk.vtkTextActor:
    """A text actor ``offset`` pixels (dx, dy) from the world point ``at``, justified away
    from it, so that it follows the point when the camera turns."""
    a = vtk.vtkTextActor()
    a.SetInput(text)
    prop = a.GetTextProperty()
    text_property(prop, size, color)
    prop.SetBold(True)
    prop.SetBackgroundColor(*pv.Color(_HALO).float_rgb)  # readable over a face or a tube
    prop.SetBackgroundOpacity(0.75)
    ref = vtk.vtkCoordinate()
    ref.SetCoordinateSystemToWorld()
    ref.SetValue(*map(float, at))
    pos = a.GetPositionCoordinate()
    pos.SetCoordinateSystemToDisplay()
    pos.SetReferenceCoordinate(ref)
    a._kviewer_ref = ref  # keep the reference alive with the actor
    _set_offset(a, offset)
    renderer.AddViewProp(a)
    return a


def _display(renderer, P: np.ndarray) -> np.ndarray:
    """World points (N, 3) to display pixels (N, 2) through the renderer's camera."""
    out = []
    for p in P:
        renderer.SetWorldPoint(*map(float, p), 1.0)
        renderer.WorldToDisplay()
        out.append(renderer.GetDisplayPoint()[:2])
    return np.array(out)


def _place_labels(renderer, labels: dict, points: dict, gap: float, radius: float) -> None:
    """Put each corner's label beside its ball (of world ``radius``), ``gap`` pixels off
    it: of eight directions around the ball, the one whose text covers the fewest other
    balls and labels placed before it, away from the cube's projected middle at a tie."""
    names = list(labels)
    P = np.array([points[k] for k in names])
    px = _display(renderer, P)
    cam = renderer.GetActiveCamera()
    right = np.cross(cam.GetDirectionOfProjection(), cam.GetViewUp())
    right /= np.linalg.norm(right)
    ball = np.linalg.norm(_display(renderer, P + radius * right) - px, axis=1)  # pixels
    mid = px.mean(axis=0)
    taken: list[tuple[float, float, float, float]] = []
    order = np.argsort(-np.linalg.norm(px - mid, axis=1))  # the outer corners first
    for n in order:
        a, p, r = labels[names[n]], px[n], ball[n]
        out = p - mid
        out = out / (np.linalg.norm(out) or 1.0)
        best = None
        for t in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
            d = np.array([np.cos(t), np.sin(t)])
            _set_offset(a, (r + gap) * d)
            box = text_box(a, renderer)
            cost = sum(
                _overlap(box, _ball_box(q, s)) for m, (q, s) in enumerate(zip(px, ball)) if m != n
            )
            cost += sum(_overlap(box, other) for other in taken)
            key = (cost, -float(d @ out))
            if best is None or key < best[0]:
                best = (key, d)
        _set_offset(a, (r + gap) * best[1])
        taken.append(text_box(a, renderer))


def _set_offset(actor, offset) -> None:
    """Justify the label away from its anchor and put it ``offset`` pixels off it."""
    dx, dy = float(offset[0]), float(offset[1])
    prop = actor.GetTextProperty()
    if abs(dx) < 0.3 * abs(dy):
        prop.SetJustificationToCentered()
    else:
        (prop.SetJustificationToLeft if dx > 0 else prop.SetJustificationToRight)()
    if abs(dy) < 0.3 * abs(dx):
        prop.SetVerticalJustificationToCentered()
    else:
        (prop.SetVerticalJustificationToBottom if dy > 0 else prop.SetVerticalJustificationToTop)()
    actor.GetPositionCoordinate().SetValue(dx, dy)


def _ball_box(p, r) -> tuple[float, float, float, float]:
    return p[0] - r, p[0] + r, p[1] - r, p[1] + r


def _overlap(a, b) -> float:
    """The area two pixel boxes (x0, x1, y0, y1) share."""
    w = min(a[1], b[1]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[2], b[2])
    return max(w, 0.0) * max(h, 0.0)


def _width(renderer, text: str, size: int) -> float:
    """Pixels ``text`` takes at ``size``."""
    a = vtk.vtkTextActor()
    a.SetInput(text)
    text_property(a.GetTextProperty(), size)
    box = [0.0] * 4
    a.GetBoundingBox(renderer, box)
    return box[1] - box[0]


def _lines(renderer, parts: list[str], size: int, room: float) -> list[str]:
    """``parts`` joined by "; " into as few lines as fit in ``room`` pixels."""
    lines: list[str] = []
    for part in parts:
        if lines and _width(renderer, f"{lines[-1]}; {part}", size) <= room:
            lines[-1] = f"{lines[-1]}; {part}"
        else:
            lines.append(part)
    return lines


def _shrink_to(actor: vtk.vtkTextActor, renderer, room: float) -> vtk.vtkTextActor:
    """Make a text actor's font smaller until its text fits in ``room`` pixels (a narrow
    window clips no label)."""
    prop = actor.GetTextProperty()
    while prop.GetFontSize() > 6:
        x0, x1, _, _ = text_box(actor, renderer)
        if x1 - x0 <= room:
            break
        prop.SetFontSize(prop.GetFontSize() - 1)
    return actor


def _inside(renderer, actors, box) -> bool:
    x0, x1, y0, y1 = box
    for a in actors:
        bx0, bx1, by0, by1 = text_box(a, renderer)
        if bx0 < x0 or bx1 > x1 or by0 < y0 or by1 > y1:
            return False
    return True


def _fit(plotter, data: CubeData, labels: dict, region, gap: float) -> None:
    """Fit the camera so that the cube and every corner's label lie in ``region`` (pixels
    x0, x1, y0, y1 of the renderer): the cube is framed in a box shrunk until they do."""
    ren = plotter.renderer
    w, h = ren.GetSize()
    aspect = w / h if w > 0 and h > 0 else 4 / 3
    x0, x1, y0, y1 = region
    ndc = (2 * x0 / w - 1, 2 * x1 / w - 1, 2 * y0 / h - 1, 2 * y1 / h - 1)
    cam = ren.GetActiveCamera()
    shrink = 1.0
    for _ in range(24):
        cx, cy = (ndc[0] + ndc[1]) / 2, (ndc[2] + ndc[3]) / 2
        hx, hy = shrink * (ndc[1] - ndc[0]) / 2, shrink * (ndc[3] - ndc[2]) / 2
        box = (cx - hx, cx + hx, cy - hy, cy + hy)
        view = fit_view(_sample_faces(data.points), data.direction, data.up, aspect, box=box)
        cam.SetFocalPoint(*map(float, view.focal))
        cam.SetPosition(*map(float, view.position))
        cam.SetViewUp(*map(float, view.up))
        cam.SetViewAngle(float(view.view_angle))
        cam.SetParallelProjection(False)
        ren.ResetCameraClippingRange()
        _place_labels(ren, labels, data.points, gap, _ball_radius(data))
        if _inside(ren, labels.values(), region):
            break
        shrink *= 0.92
    ren.camera_set = True  # else pyvista resets it at the first render


def _ball_radius(data: CubeData) -> float:
    return _BALL_RADIUS * float(np.mean(data.lengths))


def _lattice(renderer, x0: float, y0: float, size: float, fs: int) -> list:
    """The paper's Fig. 1 in pixels from (x0, y0), ``size`` wide: three layers of an
    eps-lattice (a surface F and its transforms after one and two Baecklund steps)
    stacked along the Baecklund direction, mesh eps within a layer and 1 between
    layers. Returns its actors (added to ``renderer``)."""
    m = 3  # cells of a layer a side
    ex, ey = np.array([1.0, 0.0]), np.array([0.5, 0.3])  # x and y, obliquely
    cell = size / (m * 1.5)
    rise = cell * m * 0.3 + 1.1 * cell  # from a layer to the next
    small = round(0.85 * fs)
    layer_pts, layer_lines, step_pts, step_lines = [], [], [], []

    def seg(pts, lines, p, q) -> None:
        pts.extend([p, q])
        lines.append((len(pts) - 2, len(pts) - 1))

    base = np.array([x0 + 1.2 * small, y0 + 1.2 * small])  # room for the 1 and the eps
    for z in range(3):
        o = base + np.array([0.0, z * rise])
        for t in range(m + 1):
            seg(layer_pts, layer_lines, o + cell * t * ey, o + cell * (t * ey + m * ex))
            seg(layer_pts, layer_lines, o + cell * t * ex, o + cell * (t * ex + m * ey))
    for i, j in ((0, 0), (1, 2), (3, 1)):  # the Baecklund edges at three vertices
        p = base + cell * (i * ex + j * ey)
        for z in range(2):
            q = p + np.array([0.0, z * rise])
            seg(step_pts, step_lines, q, q + np.array([0.0, rise]))
    actors = [
        _polyline_actor(layer_pts, layer_lines, _LATTICE, 1.0),
        _polyline_actor(step_pts, step_lines, CUBE_COLORS[1], 2.0),
    ]
    for a in actors:
        renderer.AddViewProp(a)
    eps = "eps" if plain() else "ε"
    below = base + cell * (m / 2) * ex
    actors.append(
        add_text(
            renderer, eps, below[0], below[1] - 0.25 * small, small, halign="center", valign="top"
        )  # fmt: skip
    )
    side = base + cell * (m * ex + (m / 2) * ey)
    actors.append(add_text(renderer, eps, side[0] + 0.3 * small, side[1] - 0.6 * small, small))
    one = base + np.array([-0.3 * small, 0.5 * rise])
    actors.append(
        add_text(
            renderer,
            "1",
            one[0],
            one[1],
            small,
            pv.Color(CUBE_COLORS[1]).float_rgb,
            bold=True,
            halign="right",
            valign="center",
        )  # fmt: skip
    )
    for z, text in enumerate(("surface F", "1 step", "2 steps")):
        at = base + cell * (m * ex + m * ey) + np.array([0.5 * small, z * rise])
        actors.append(add_text(renderer, text, at[0], at[1], small, valign="center"))
    title = "Z^2 x Z (Fig. 1)" if plain() else "Z² × Z  (Fig. 1)"
    top = base[1] + 2 * rise + cell * m * 0.3
    actors.append(add_text(renderer, title, x0, top + 0.6 * small, small, bold=True))
    return actors


def _polyline_actor(pts, lines, color, width: float) -> vtk.vtkActor2D:
    """2D line segments in display pixels (a layer of the lattice picture)."""
    P = vtk.vtkPoints()
    for p in pts:
        P.InsertNextPoint(float(p[0]), float(p[1]), 0.0)
    cells = vtk.vtkCellArray()
    for a, b in lines:
        cells.InsertNextCell(2)
        cells.InsertCellPoint(a)
        cells.InsertCellPoint(b)
    poly = vtk.vtkPolyData()
    poly.SetPoints(P)
    poly.SetLines(cells)
    mapper = vtk.vtkPolyDataMapper2D()
    mapper.SetInputData(poly)
    actor = vtk.vtkActor2D()
    actor.SetMapper(mapper)
    actor.GetProperty().SetColor(*pv.Color(color).float_rgb)
    actor.GetProperty().SetLineWidth(width)
    return actor


def draw_cube(
    plotter: pv.Plotter,
    data: CubeData,
    *,
    lattice: bool = True,
    caption: bool = True,
    note: bool = False,
    fit: bool = True,
) -> ViewResult:
    """The cube of :func:`prepare_cube`: the eight corners as balls with their names, the
    twelve edges in the colours of their directions (:data:`CUBE_COLORS`), the six faces
    lightly shaded; a legend of the three steps, the closing error max |F123 - F123'|
    over the three routes in the caption (and in ``result.numbers["closing"]``), and with
    ``lattice`` the lattice Z^2 x Z of the paper's Fig. 1 in the lower left corner."""
    ren = plotter.renderer
    w, h = ren.GetSize()
    w, h = max(w, 1), max(h, 1)
    fs = font(ren)
    P = data.points
    L = float(np.mean(data.lengths))
    result = ViewResult(
        "cube",
        note=NOTE,
        numbers={
            "closing": data.closing,
            "closing_net": data.closing_net,
            "edge_error": data.edge_error,
        },
    )
    faces = _faces_mesh(P)
    plotter.add_mesh(
        faces, color=_FACE, opacity=0.22, smooth_shading=True, ambient=0.3,
        show_scalar_bar=False, reset_camera=False, render=False,
    )  # fmt: skip
    result.meshes["faces"] = faces
    for d in (1, 2, 3):
        pts = np.array([[P[a], P[b]] for a, b, k in CUBE_EDGES if k == d]).reshape(-1, 3)
        edges = pv.PolyData(pts, lines=np.c_[np.full(4, 2), np.arange(8).reshape(4, 2)].ravel())
        tube = edges.tube(radius=0.018 * L, n_sides=16)
        plotter.add_mesh(
            tube, color=CUBE_COLORS[d], smooth_shading=True, specular=0.2,
            reset_camera=False, render=False,
        )  # fmt: skip
        result.meshes[f"edges{d}"] = edges
    balls = pv.merge([pv.Sphere(radius=_ball_radius(data), center=P[k]) for k in CUBE_NAMES])
    plotter.add_mesh(
        balls, color=_BALL, smooth_shading=True, specular=0.4, reset_camera=False, render=False
    )
    result.meshes["corners"] = pv.PolyData(np.array([P[k] for k in CUBE_NAMES]))

    names = _names(plain())
    alpha, theta = ("alpha", "theta") if plain() else ("α", "θ")
    F123 = names["F123"]
    closing = (
        f"closing error  max {bars(F123 + ' − ' + F123 + chr(0x2032))} = {sci(data.closing)}"
        if not plain()
        else f"closing error  max |F123 - F123'| = {sci(data.closing)}"
    )
    title = "Baecklund cube: three steps at one vertex" if caption else ""
    top = add_caption(ren, title, NOTE if note else None)
    # the steps, top right, under the caption: the colour key of the edges
    y = h * (1 - top) - 0.3 * fs
    dash = "--" if plain() else "━━"
    for k, (a, t) in enumerate(data.steps, start=1):
        sub = str(k) if plain() else subscript(str(k))
        edge = data.lengths[k - 1]
        text = f"{dash} step {k}: {alpha}{sub} = {a:g}, {theta}{sub} = {t:.3g}   edge {edge:.3f}"
        rgb = pv.Color(CUBE_COLORS[k]).float_rgb
        key = add_text(ren, text, w - 0.8 * fs, y, fs, rgb, halign="right", valign="top")
        _shrink_to(key, ren, w - 1.6 * fs)
        y -= 1.3 * fs
    legend_bottom = y
    i, j = data.vertex
    where = (
        f"at vertex ({i}, {j}) of the net; over all its vertices {sci(data.closing_net)}; "
        f"each edge within {sci(data.edge_error)} of its length"
    )
    # from the bottom up: the vertex and the whole net's error (in as many lines as the
    # width needs), then the closing error
    room = w - 1.6 * fs
    y = 0.5 * fs
    small = round(0.85 * fs)
    for line in reversed(_lines(ren, where.split("; "), small, room)):
        _shrink_to(add_text(ren, line, w / 2, y, small, INK, halign="center"), ren, room)
        y += 1.25 * small
    _shrink_to(
        add_text(ren, closing, w / 2, y + 0.1 * fs, fs, INK, halign="center", bold=True), ren, room
    )
    bottom = y + 1.5 * fs
    left = 0.8 * fs
    top_y, right_x = legend_bottom - 0.3 * fs, w - 0.8 * fs
    region = (left, right_x, bottom, top_y)
    if lattice:  # the cube beside it (a wide window) or above it (a tall one)
        result.actors["lattice"] = _lattice(ren, left, bottom, min(0.2 * w, 0.26 * h), fs)
        boxes = [
            text_box(a, ren) for a in result.actors["lattice"] if isinstance(a, vtk.vtkTextActor)
        ]
        beside = (max(b[1] for b in boxes) + 0.8 * fs, right_x, bottom, top_y)
        above = (left, right_x, max(b[3] for b in boxes) + 0.5 * fs, top_y)
        region = max(beside, above, key=lambda r: min(r[1] - r[0], r[3] - r[2]))
    labels = {k: _label(ren, names[k], P[k], (0.0, 0.0), round(1.1 * fs)) for k in CUBE_NAMES}
    result.actors["labels"] = list(labels.values())
    if fit:
        _fit(plotter, data, labels, region, gap=0.35 * fs)
    else:  # the user's camera: the labels beside their balls as it shows them
        _place_labels(ren, labels, P, 0.35 * fs, _ball_radius(data))
    result.caption = f"{title}  {closing}".strip()
    return result


def cube_view(
    plotter: pv.Plotter,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    steps=None,
    vertex=None,
    lattice: bool = True,
    caption: bool = True,
    note: bool = False,
) -> ViewResult:
    """:func:`prepare_cube` and :func:`draw_cube` in one."""
    w, h = plotter.window_size
    data = prepare_cube(
        s, pipeline=pipeline, steps=steps, vertex=vertex, aspect=w / h if w and h else 4 / 3
    )
    return draw_cube(plotter, data, lattice=lattice, caption=caption, note=note)


def _check(s: Session, options: dict) -> None:
    """The cube's options (three steps, a vertex of the net, lattice), before any work."""
    steps = options.get("steps")
    if steps is not None:
        if isinstance(steps, (str, bytes)) or len(steps) != 3:
            raise ValueError(f"the cube needs three steps (alpha, theta0), got {steps!r}")
        check_backlund(steps, s.grid.eps)
    check_pick(s, options.get("vertex"))
    if not isinstance(options.get("lattice", True), bool):
        raise ValueError(f"lattice must be true or false, got {options['lattice']!r}")


def _report(result: ViewResult) -> str:
    return f"closing error max |F123 - F123'| = {result.numbers['closing']:.2e}"


VIEW = View(
    name="cube",
    title="Baecklund cube",
    note=NOTE,
    prepare=prepare_cube,
    draw=draw_cube,
    prepare_options=frozenset({"steps", "vertex", "aspect"}),
    draw_options=frozenset({"lattice"}),
    summary="the cube F, F1, F2, F3, ..., F123 of three Baecklund steps at a vertex (the "
    "chain's first three or three default steps) with its closing error, and the lattice "
    "Z^2 x Z of the paper's Fig. 1",
    busy="Solving three Baecklund chains to F123 …",
    check=_check,
    report=_report,
)
