"""The Gauss map view: the discrete Gauss map (:func:`~kviewer.core.instruments.star_normals`)
as a net on the unit sphere, over the smooth normals' image.

The sphere's geometry (the cells cut finer on it, the broken line runs, the direction it
is seen from) is :mod:`kviewer.core.geometry`; the smooth normals come from the pipeline
(:meth:`~kviewer.core.pipeline.Pipeline.smooth_normals`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ...core.frame_lines import origin_among
from ...core.geometry import (
    facing_direction,
    grid_faces,
    line_runs,
    refine_on_sphere,
    sphere_points,
    sphere_refinement,
)
from ...core.instruments import star_normals
from ...core.pipeline import DISPLAY_MAX, Pipeline, check_finite, display_indices
from ...core.session import Session
from ..legend import sci
from ..meshes import grid_points, stride_for
from ..scene import CMAPS, COLORS, push_back
from ._base import PICK, View, ViewResult, fit_3d, line_width, nothing, replace_mark
from ._text import add_caption, add_line_legend, bars, phi_legend, plain

__all__ = [
    "KEEP_VERTICES",
    "NOTE",
    "VIEW",
    "GaussData",
    "draw_gauss",
    "gauss_view",
    "mark_gauss",
    "prepare_gauss",
]

NOTE = (
    "The Gauss map: at each vertex the unit normal of its vertex star (the five points "
    "F, F(i +- 1, j), F(i, j +- 1) lie in one plane, the net is asymptotic), drawn on "
    "the unit sphere. It is itself a net with the same two families of lines. The thin "
    "green lines are the smooth normals N = Phi^-1 (-i sigma_3) Phi of the frame "
    "(contFrame): the discrete map converges to them, at O(eps^2) with midpoint "
    "sampling."
)

KEEP_VERTICES = 1025**2
"""Up to this many vertices a view's data keeps its per-vertex arrays at full resolution
(for a picked vertex); beyond, the nearest shown vertex stands in."""

_SPHERE = "#dfe4ea"
_SMOOTH_LINES = "#1d6b3a"  # the smooth Gauss map: a dark green of the smooth colour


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
    mesh: np.ndarray | None = None  # the quads' points: ``normals`` refined on the sphere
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


def prepare_gauss(
    s: Session,
    *,
    pipeline: Pipeline | None = None,
    smooth: bool = True,
    cancel: Callable[[], None] = nothing,
) -> GaussData:
    """The star normals (:func:`star_normals`) of the shown stage, the quads and lines of
    their net on the sphere, the smooth normals (with ``smooth``) and the camera: numpy
    only, thread-safe (``pipeline`` used by this thread only)."""
    pipe = pipeline or Pipeline()
    net = pipe.net(s)
    F, phi = net.surface(s.lam, s.shown_stage), net.phi(s.shown_stage)
    check_finite(F, "the net")
    cancel()
    N = star_normals(F, phi)
    ix, iy = display_indices(phi.shape[0] - 1), display_indices(phi.shape[1] - 1)
    sub = np.ix_(ix, iy)
    Ns, phis = N[sub], phi[sub]
    folded = np.arccos(np.cos(phis))
    m = sphere_refinement(Ns, DISPLAY_MAX)
    mesh, mesh_phi = refine_on_sphere(Ns, folded, m)
    finite = np.all(np.isfinite(mesh), axis=-1)
    faces = grid_faces(finite)
    Nclean = np.where(finite[..., None], mesh, 0.0)
    k = stride_for(max(Ns.shape[:2]) - 1, 12)  # fewer lines than on the surface: it is small
    origin = origin_among(s.grid, ix, iy)
    lines = {
        family: line_runs(1.003 * Nclean, axis, k * m, (origin[1 - axis] * m) % (k * m), finite)
        for axis, family in ((0, "x_lines"), (1, "y_lines"))
    }
    cancel()
    Nsm, smooth_lines, err = None, {}, None
    if smooth:
        Nsm = pipe.smooth_normals(s, ix, iy)
        Nsm_mesh, _ = refine_on_sphere(Nsm, np.zeros(Nsm.shape[:2]), m)
        smooth_lines = {
            # under the discrete lines: seen where the two differ (drawn over them, a
            # green core muddied the red and blue of the two families)
            family: line_runs(1.0015 * Nsm_mesh, axis, k * m, (origin[1 - axis] * m) % (k * m))
            for axis, family in ((0, "smooth_x"), (1, "smooth_y"))
        }
        gap = np.linalg.norm(Nsm - Ns, axis=-1)  # NaN where a star spans no plane
        err = float(np.nanmax(gap)) if np.isfinite(gap).any() else math.nan  # (vacuum seed)
    # look at the image from outside the sphere, from where most of it faces the camera;
    # frame the image's front part and a rim of sphere around it
    d = facing_direction(Nclean, faces)
    P = mesh[finite]
    front = P[P @ d >= 0.05]
    reach = float(np.arccos(np.clip(front @ d, -1, 1)).max()) if len(front) else math.pi / 2
    reach = min(reach + math.radians(12), math.pi / 2)
    sph = sphere_points()
    pts = np.concatenate([front, sph[sph @ d >= math.cos(reach)]])
    z = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    up = z - (z @ d) * d
    full = N if N.shape[0] * N.shape[1] <= KEEP_VERTICES else None
    return GaussData(
        s, ix, iy, Ns, folded, faces, lines, Nsm, smooth_lines, err,
        d, up / np.linalg.norm(up), pts, full, mesh, mesh_phi,
    )  # fmt: skip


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
    result = ViewResult("gauss", note=NOTE)
    lw = line_width(plotter)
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
    push_back(actor.mapper, 1.0)
    result.meshes["gauss"] = mesh
    for family, (P, cells) in data.lines.items():
        m = _polydata(P, cells)
        plotter.add_mesh(
            m, color=COLORS[family], line_width=1.6 * lw, reset_camera=False, render=False
        )
        result.meshes[f"gauss_{family}"] = m
    entries = [
        ("x-lines (a₀ family)" if not plain() else "x-lines (a0 family)", COLORS["x_lines"]),
        ("y-lines (b₀ family)" if not plain() else "y-lines (b0 family)", COLORS["y_lines"]),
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
    legend = phi_legend(plotter.renderer)
    result.legends.append(legend)
    title = ""
    if caption:
        stage = f", stage {s.shown_stage}" if s.chain else ""
        title = f"Gauss map: unit normals of the vertex stars{stage}"
        if data.smooth is not None:
            diff = bars("Nᵋ − N") if not plain() else bars("N_eps - N")
            title += f"  (max {diff} = {sci(result.numbers['max_normal_error'])})"
    top = add_caption(plotter.renderer, title, NOTE if note else None)
    add_line_legend(plotter.renderer, entries, top)
    if fit:
        fit_3d(
            plotter,
            data.frame_points,
            top=top + 0.02,
            bottom=legend.top_fraction(plotter.renderer.GetSize()[1]),
            direction=data.direction,
            up=data.up,
        )
    result.caption = title
    if pick is not None:
        replace_mark(mark_gauss, plotter, data, result, pick)
    return result


def mark_gauss(plotter: pv.Plotter, data: GaussData, result: ViewResult, pick) -> list:
    """An orange ball at the normal of the picked vertex (i, j) (none where its star
    spans no plane): its actors."""
    N = data.normal_at(*pick)
    if N is None:
        return []
    ball = pv.Sphere(radius=0.035, center=1.01 * N, theta_resolution=16, phi_resolution=12)
    result.meshes["pick"] = ball
    return [plotter.add_mesh(ball, color=PICK, specular=0.3, reset_camera=False, render=False)]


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


def _report(result: ViewResult) -> str:
    error = result.numbers.get("max_normal_error")
    return "" if error is None else f"max |N_eps - N| = {error:.2e} at the shown vertices"


VIEW = View(
    name="gauss",
    title="Gauss map",
    note=NOTE,
    prepare=prepare_gauss,
    draw=draw_gauss,
    prepare_options=frozenset({"smooth"}),
    draw_options=frozenset({"pick"}),
    summary="the Gauss map on the unit sphere",
    busy="Computing the Gauss map (star normals and the smooth normals) …",
    mark=mark_gauss,
    report=_report,
    peels=0,  # the map needs no depth peeling (see draw_gauss)
)
