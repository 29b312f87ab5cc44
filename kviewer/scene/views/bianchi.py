"""The Bianchi view: F, F1, F2, F12 of
:func:`~kviewer.core.consistency.bianchi_quadrilateral`, four panels of one camera or
overlaid with the quadrilateral F, F1, F12, F2 at every k-th vertex, the closing error
max |F12 - F21| in a caption."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ...core.consistency import bianchi_quadrilateral
from ...core.frame_lines import origin_among
from ...core.grid import check_integer
from ...core.pipeline import Pipeline, check_finite, display_indices
from ...core.session import Session
from ..camera import best_direction
from ..legend import sci
from ..meshes import grid_surface, polylines, stride_for
from ..scene import COLORS, push_back
from ._base import View, ViewResult, fit_3d, line_width, nothing
from ._text import add_caption, add_line_legend, add_text, bars, font, plain, subscript

__all__ = [
    "BIANCHI_COLORS",
    "BIANCHI_LAYOUTS",
    "DEFAULT_STEPS",
    "NOTE",
    "VIEW",
    "BianchiData",
    "bianchi_steps",
    "bianchi_view",
    "draw_bianchi",
    "prepare_bianchi",
]

NOTE = (
    "Bianchi permutability: two Baecklund transforms F1, F2 of one surface F (dBTx, "
    "dBTy with parameters alpha1, alpha2) and the fourth surface F12 reached both ways "
    "round. Each Baecklund segment F -> F1 has the constant length "
    "2 lam alpha / (alpha^2 + lam^2) (DBack); F12 and F21 agree to rounding: the 3D "
    "consistency of the discrete theory."
)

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
    cancel: Callable[[], None] = nothing,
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


def _layout(layout: str) -> str:
    if layout not in BIANCHI_LAYOUTS:
        raise ValueError(f"layout must be one of {BIANCHI_LAYOUTS}, got {layout!r}")
    return layout


def _join(join) -> int | None:
    """Every how many vertices the overlay joins the quadrilateral (None: the default)."""
    if join is None:
        return None
    join = check_integer(join, "join")
    if join < 0:
        raise ValueError(f"join must be at least 0, got {join}")
    return join


def _check(s: Session, options: dict) -> None:
    """The draw options of the Bianchi view (its layout and ``join``), before any work."""
    _layout(options.get("layout", "grid"))
    _join(options.get("join"))


def _check_plotter(plotter: pv.Plotter, layout: str) -> None:
    if _layout(layout) == "grid" and tuple(plotter.shape) != (2, 2):
        raise ValueError("the grid layout needs a Plotter with shape=(2, 2) (make_plotter)")


def _label_rgb(name: str) -> tuple[float, float, float]:
    """A Bianchi surface's colour, darkened enough to read as text on the background."""
    rgb = np.array(pv.Color(BIANCHI_COLORS[name]).float_rgb)
    return tuple(float(v) for v in rgb * min(1.0, 0.45 / max(rgb.mean(), 1e-3)))


def _net_actors(
    plotter: pv.Plotter,
    name: str,
    F: np.ndarray,
    result: ViewResult,
    *,
    lines: bool = True,
    opacity: float = 1.0,
    origin: tuple[int, int] = (0, 0),
) -> None:
    """A surface's quads in its colour, with its two families of asymptotic lines."""
    mesh = grid_surface(F)
    actor = plotter.add_mesh(
        mesh, color=BIANCHI_COLORS[name], smooth_shading=False, ambient=0.25, diffuse=0.75,
        specular=0.1, opacity=opacity, show_scalar_bar=False, reset_camera=False, render=False,
    )  # fmt: skip
    push_back(actor.mapper, 1.0)
    result.meshes[name] = mesh
    if lines:
        k = stride_for(max(F.shape[:2]) - 1)
        lw = line_width(plotter)
        for axis, family in ((0, "x_lines"), (1, "y_lines")):
            m = polylines(F, axis, k, origin[1 - axis])  # through the axes x = 0, y = 0
            plotter.add_mesh(
                m, color=COLORS[family], line_width=lw, reset_camera=False, render=False
            )
            result.meshes[f"{name}_{family}"] = m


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
    _check_plotter(plotter, layout)
    join = _join(join)
    surfaces = data.surfaces
    (a1, t1), (a2, t2) = data.steps
    closing = (
        f"max {bars(subscript('F12') + ' − ' + subscript('F21'))} = {sci(data.closing)}"
        if not plain()
        else f"max |F12 - F21| = {sci(data.closing)}"
    )
    result = ViewResult("bianchi", note=NOTE, numbers={"closing": data.closing})
    lw = line_width(plotter)
    pooled = np.concatenate([F.reshape(-1, 3) for F in surfaces.values()])
    alpha = "α" if not plain() else "alpha"
    theta = "θ" if not plain() else "theta"
    labels = {
        "F": "F  (seed)",
        "F1": f"{subscript('F1')}  ({alpha}₁ = {a1:g}, {theta}₁ = {t1:.3g})"
        if not plain()
        else f"F1  (alpha1 = {a1:g}, theta1 = {t1:.3g})",
        "F2": f"{subscript('F2')}  ({alpha}₂ = {a2:g}, {theta}₂ = {t2:.3g})"
        if not plain()
        else f"F2  (alpha2 = {a2:g}, theta2 = {t2:.3g})",
        "F12": f"{subscript('F12')} = {subscript('F21')}",
    }
    title = "Bianchi quadrilateral" if caption else ""
    if layout == "grid":
        d, up = data.direction, data.up
        for k, name in enumerate(surfaces):
            plotter.subplot(k // 2, k % 2)
            ren = plotter.renderer
            _net_actors(plotter, name, surfaces[name], result, origin=data.origin)
            fs = font(ren, 1.6)
            w, h = ren.GetSize()
            y = h - 0.5 * fs
            if name == "F" and (title or note):  # the title (and note) above F's label
                y = h * (1 - add_caption(ren, title, NOTE if note else None, 1.6))
            add_text(ren, labels[name], 0.8 * fs, y, fs, _label_rgb(name), bold=True, valign="top")
            top = (h - y) / h
            bottom = 0.0
            if name == "F12":
                add_text(ren, closing, w / 2, 0.5 * fs, round(0.9 * fs), halign="center")
                bottom = 1.6 * fs / h
            if fit:
                fit_3d(plotter, pooled, top=top + 1.8 * fs / h, bottom=bottom, direction=d, up=up)
        plotter.subplot(0, 0)
        for ren in plotter.renderers:  # panel borders: a thin line between the four
            ren.SetBackground(*pv.Color(COLORS["background"]).float_rgb)
    else:
        ren = plotter.renderer
        for name, F in surfaces.items():
            _net_actors(plotter, name, F, result, lines=False, opacity=0.55)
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
        top = add_caption(ren, title + (f"   {closing}" if title else ""), NOTE if note else None)
        add_line_legend(ren, [(labels[n], _label_rgb(n)) for n in surfaces], top)
        if fit:
            fit_3d(plotter, pooled, top=top + 0.05, direction=data.direction, up=data.up)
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
    _check_plotter(plotter, layout)
    w, h = plotter.window_size
    data = prepare_bianchi(s, pipeline=pipeline, steps=steps, aspect=w / h if w and h else 4 / 3)
    return draw_bianchi(plotter, data, layout=layout, join=join, caption=caption, note=note)


def _report(result: ViewResult) -> str:
    return f"max |F12 - F21| = {result.numbers['closing']:.2e}"


VIEW = View(
    name="bianchi",
    title="Bianchi quadrilateral",
    note=NOTE,
    prepare=prepare_bianchi,
    draw=draw_bianchi,
    prepare_options=frozenset({"steps", "aspect"}),
    draw_options=frozenset({"layout", "join"}),
    summary="the Bianchi quadrilateral F, F1, F2, F12 of the chain's first two steps (or "
    "two default steps) with its closing error",
    busy="Solving the two Baecklund transforms and the fourth surface …",
    grid=(2, 2),
    check=_check,
    report=_report,
)
