"""What every view module shares: the registry entry :class:`View`, what a drawing
returns (:class:`ViewResult`), the check of a picked vertex, and the pictures' quality,
line width and 3D framing."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pyvista as pv

from ...core.grid import check_integer
from ...core.session import Session
from ..camera import BOX, best_direction, fit_view
from ..legend import ColorLegend
from ..scene import COLORS

__all__ = [
    "PICK",
    "SINGULAR",
    "View",
    "ViewResult",
    "check_pick",
    "fit_3d",
    "line_width",
    "nothing",
    "picture_quality",
    "replace_mark",
]

PICK = "#ff9f1c"  # the picked vertex: orange, clear of the phi colour map's ends
SINGULAR = "#111111"  # the curves sin phi = 0


def nothing() -> None:
    return None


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


def _no_check(s: Session, options: dict) -> None:
    return None


@dataclass(frozen=True)
class View:
    """One view, as every front end (window, CLI, web, notebook) finds it in
    :data:`kviewer.scene.views.VIEWS`.

    name, title : its key (``--view NAME``) and its name in a chooser ("Gauss map").
    note : what a student sees in it (a tooltip, the panel's note, ``note=True``).
    prepare : ``prepare(s, *, pipeline, cancel, **prepare_options) -> data``, the slow
        half: numpy only, thread-safe; ``data.session`` is ``s`` and ``data.view`` the
        view's name.
    draw : ``draw(plotter, data, *, caption, note, fit, **draw_options) -> ViewResult``,
        the fast half: VTK only, on the thread that owns the plotter.
    prepare_options, draw_options : the names of the view's own options; a prepare option
        ``aspect`` is given the picture's width / height by the front end.
    summary : what the view shows, in a phrase (the CLI's help).
    busy : what a window says while the view is prepared.
    panel : whether the window's teaching-views panel offers it (the 3D surface is the
        window's main view).
    grid : the subplots (rows, columns) of the layout "grid" of a view with a ``layout``
        draw option (the Bianchi view: one surface a panel); None: one renderer.
    check : ``check(s, options)``: ValueError for a bad option, before any work (a picked
        vertex is checked for every view that takes ``pick``).
    mark : ``mark(plotter, data, result, (i, j)) -> actors``: mark a picked vertex in the
        drawn view (a view with a ``pick`` draw option has one).
    vertex_at : ``vertex_at(renderer, data, x, y) -> (i, j) | None``: the vertex under a
        click at a display position; such a view is flat, and clicks pick instead of
        turning it.
    report : ``report(result) -> str``: the view's numbers in one line of ASCII, for a
        status line ("" for none).
    peels : depth-peeling layers of a picture (:func:`~kviewer.scene.views.render_view`);
        None: the view sets its pictures' quality itself.
    """

    name: str
    title: str
    note: str
    prepare: Callable[..., object]
    draw: Callable[..., ViewResult]
    prepare_options: frozenset[str] = frozenset()
    draw_options: frozenset[str] = frozenset()
    summary: str = ""
    busy: str = ""
    panel: bool = True
    grid: tuple[int, int] | None = None
    check: Callable[[Session, dict], None] = _no_check
    mark: Callable[..., list] | None = None
    vertex_at: Callable[..., tuple[int, int] | None] | None = None
    report: Callable[[ViewResult], str] | None = None
    peels: int | None = 6

    def plotter_shape(self, layout: str = "grid") -> tuple[int, int]:
        """The subplots a plotter for ``layout`` of this view needs."""
        return self.grid if self.grid is not None and layout == "grid" else (1, 1)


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


def replace_mark(mark, plotter: pv.Plotter, data, result: ViewResult, pick) -> None:
    """Mark the vertex ``pick`` (i, j) of the net (None: no mark) in a drawn view with
    the view's ``mark`` (None: the view has none), replacing its earlier mark; the
    mark's actors are ``result.actors["pick"]``, its indices ``result.numbers``."""
    for actor in result.actors.pop("pick", []):
        plotter.renderer.RemoveActor(actor)
    result.meshes.pop("pick", None)
    result.numbers.pop("pick_i", None)
    result.numbers.pop("pick_j", None)
    if pick is None or mark is None:
        return
    pi, pj = check_pick(data.session, pick)
    result.actors["pick"] = mark(plotter, data, result, (pi, pj))
    result.numbers.update(pick_i=pi, pick_j=pj)


def picture_quality(plotter: pv.Plotter, peels: int = 6) -> None:
    """Pictures: anti-aliased, translucency by depth peeling (every renderer, ``peels``
    layers: the Gauss map on its sphere has many)."""
    for r in plotter.renderers:
        r.set_background(COLORS["background"])
        if peels:
            r.enable_depth_peeling(number_of_peels=peels, occlusion_ratio=0.0)
    plotter.enable_anti_aliasing("ssaa")


def line_width(plotter: pv.Plotter) -> float:
    """The views' unit of line width: one pixel per 600 of the window's height."""
    return max(1.0, plotter.window_size[1] / 600)


def fit_3d(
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
