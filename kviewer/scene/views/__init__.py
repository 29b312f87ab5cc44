"""The views of a session: the surface, its Gauss map on the unit sphere, the parameter
plane, the Bianchi quadrilateral, and the net being built by Hirota's equation.

Each view draws into a pyvista Plotter (off-screen or pyvistaqt's, no Qt here) from one
:class:`~kviewer.core.session.Session`, with the project's colours and legends. A view
is one module and one entry of :data:`VIEWS` (a :class:`View`: name, title, a student's
note, its two halves and their options), which every front end reads -- the window's
panel, the CLI's ``--view``, a web page:

* :mod:`.surface` -- the 3D view of the window (:class:`~kviewer.scene.scene.KScene`);
* :mod:`.gauss` -- the discrete Gauss map as a net on the unit sphere, over the smooth
  normals' image;
* :mod:`.domain` -- the parameter plane coloured by phi, the singular curves
  sin phi = 0, the Goursat axes and a picked vertex, seen straight from above;
* :mod:`.bianchi` -- F, F1, F2, F12 of the Bianchi quadrilateral (four panels, or
  overlaid), the closing error in a caption;
* :mod:`.cube` -- the cube F, F1, F2, F3, ..., F123 of three Baecklund steps at a vertex,
  its closing error, and the lattice Z^2 x Z of the paper's Fig. 1 in a corner.

:mod:`.build` holds the build animation (:class:`BuildAnimation`), which is frames rather
than one picture. The views' text helpers are in :mod:`._text`, what they share beside
(:class:`View`, :class:`ViewResult`, framing) in :mod:`._base`; their numpy geometry is
:mod:`kviewer.core.geometry`.

Each view comes in two halves, so that a window never waits for one: ``prepare(s, *,
pipeline, cancel, **options)`` does everything slow (solves, normals, contours, the
Bianchi surfaces) with numpy only and may run on a worker thread; ``draw(plotter, data,
...)`` only builds VTK meshes from those arrays (tens of milliseconds).
:func:`prepare_view` / :func:`draw_view` dispatch on the view's name, :func:`mark_pick`
marks a picked vertex in a drawn view, :func:`clear_view` empties a plotter for the next
view, :func:`render_view` writes a view to a PNG (carrying its session, like every
picture kviewer writes). ``<view>_view(plotter, s, ...)`` does both halves at once.

To add a view: write ``kviewer/scene/views/<name>.py`` with its data class, its
``prepare_<name>`` and ``draw_<name>`` and ``VIEW = View(...)``, and add ``<name>.VIEW``
to :data:`VIEWS` below; the CLI's ``--view`` and the window's panel then offer it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

import numpy as np
import pyvista as pv

from ...core.budget import picture_estimate
from ...core.files import check_output
from ...core.pipeline import Pipeline
from ...core.provenance import save_png
from ...core.session import Session
from ..catalog import VIEW_NAMES
from ..offscreen import offscreen_plotter
from ..render import check_background
from ._base import View, ViewResult, check_pick, nothing, picture_quality, replace_mark
from .bianchi import (
    BIANCHI_COLORS,
    BIANCHI_LAYOUTS,
    DEFAULT_STEPS,
    BianchiData,
    bianchi_steps,
    bianchi_view,
    draw_bianchi,
    prepare_bianchi,
)
from .build import NOTE as BUILD_NOTE
from .build import BuildAnimation, BuildFrame, build_frames
from .domain import DomainData, domain_vertex_at, domain_view, draw_domain, prepare_domain
from .gauss import KEEP_VERTICES, GaussData, draw_gauss, gauss_view, prepare_gauss
from .surface import SurfaceData, draw_surface, prepare_surface, surface_view

__all__ = [
    "BIANCHI_COLORS",
    "BIANCHI_LAYOUTS",
    "DEFAULT_STEPS",
    "KEEP_VERTICES",
    "NOTES",
    "VIEWS",
    "BianchiData",
    "BuildAnimation",
    "BuildFrame",
    "DomainData",
    "GaussData",
    "SurfaceData",
    "View",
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

VIEWS: dict[str, View] = {
    v.name: importlib.import_module(f".{v.name}", __name__).VIEW for v in VIEW_NAMES
}
"""Every view by name, in the order a chooser lists them: the module of each name the
catalog (:data:`kviewer.scene.catalog.VIEW_NAMES`, light enough for ``--help``) lists, its
``VIEW``. A new view is its module and its line in the catalog."""

NOTES: dict[str, str] = {name: v.note for name, v in VIEWS.items()} | {"build": BUILD_NOTE}
"""The "what you see" note of each view and of the build animation, for a tooltip or a
side panel (``note=True`` also draws it under the caption)."""

_DRAW_ALWAYS = frozenset({"caption", "note", "fit"})


def _view(name: str) -> View:
    view = VIEWS.get(name) if isinstance(name, str) else None
    if view is None:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {name!r}")
    return view


def _refuse_extra(view: View, options, allowed: frozenset[str]) -> None:
    extra = set(options) - allowed
    if extra:
        raise ValueError(f"the {view.name} view has no option {', '.join(sorted(extra))}")


def prepare_view(
    view: str,
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    cancel: Callable[[], None] = nothing,
    **options,
):
    """The slow half of ``view`` (:data:`VIEWS`): solves, normals, contours, surfaces;
    numpy only, so a worker thread may run it (``pipeline`` used by that thread only;
    ``cancel`` is called between phases and may raise to stop). ``options`` are the
    view's ``prepare_options``. Returns the view's data for :func:`draw_view`."""
    v = _view(view)
    _refuse_extra(v, options, v.prepare_options)
    return v.prepare(s, pipeline=pipeline, cancel=cancel, **options)


def draw_view(plotter: pv.Plotter, data, **options) -> ViewResult:
    """The fast half: draw prepared ``data`` into ``plotter`` (VTK only, the thread that
    owns the plotter). ``options``: caption, note, fit (frame the camera; False keeps
    the user's), and the view's ``draw_options``."""
    v = _view(data.view)
    _refuse_extra(v, options, v.draw_options | _DRAW_ALWAYS)
    # pyvista renders the window after every add_mesh once it is shown (50-150 ms each in
    # software GL): not while a view is built; the caller renders once
    was = plotter.suppress_rendering
    plotter.suppress_rendering = True
    try:
        return v.draw(plotter, data, **options)
    finally:
        plotter.suppress_rendering = was


def mark_pick(plotter: pv.Plotter, data, result: ViewResult, pick) -> None:
    """Mark the vertex ``pick`` (i, j) of the net (full-resolution indices; None: no
    mark) in a drawn view, replacing its earlier mark: an orange disc with its (i, j) in
    the parameter plane, an orange ball at the vertex's normal on the Gauss map (none
    where the star spans no plane); views without a ``mark`` have none. The mark's
    actors are ``result.actors["pick"]``."""
    v = VIEWS.get(data.view)
    replace_mark(None if v is None else v.mark, plotter, data, result, pick)


def clear_view(plotter: pv.Plotter, result: ViewResult | None) -> None:
    """Remove everything a view drew (its legends' layout observers too), for the next
    one; the camera is kept."""
    if result is not None:
        for legend in result.legends:
            legend.detach()
        result.legends.clear()
        result.actors.clear()
    for ren in plotter.renderers:
        ren.clear_actors()  # pyvista's bookkeeping of what add_mesh added
        ren.RemoveAllViewProps()  # and the text actors added to VTK directly


def make_plotter(
    view: str, size: tuple[int, int] = (1200, 900), *, layout: str = "grid"
) -> pv.Plotter:
    """An off-screen plotter for ``view`` at ``size`` (the Bianchi grid has four panels)."""
    shape = _view(view).plotter_shape(layout)
    return offscreen_plotter(
        *(int(v) for v in size),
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
    bianchi ``steps``, ``layout``, ``join``; cube ``steps``, ``vertex``, ``lattice``.
    ValueError for an unknown view, a bad option or size, before any work.
    """
    v = _view(view)
    _refuse_extra(v, options, v.prepare_options | v.draw_options)
    v.check(s, options)
    check_pick(s, options.get("pick"))
    picture_estimate(size, 1).check(True)
    background = check_background(background)  # "#abc" -> "#aabbcc"
    if path is not None:
        if not str(path).lower().endswith(".png"):
            raise ValueError("a view is written as a .png file")
        check_output(path)
    prep = {k: val for k, val in options.items() if k in v.prepare_options}
    if "aspect" in v.prepare_options:
        prep.setdefault("aspect", size[0] / size[1])
    draw = {k: val for k, val in options.items() if k in v.draw_options}
    data = prepare_view(view, s, pipeline=pipeline, **prep)
    plotter = make_plotter(view, size, layout=options.get("layout", "grid"))
    try:
        if v.peels is not None:
            picture_quality(plotter, v.peels)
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
