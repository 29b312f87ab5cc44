"""KScene: the actors of one 3D view (net, asymptotic lines, smooth surface, segments).

Data arrive as core arrays; meshes are updated in place when the grid size is unchanged
(``mesh.points = ...``), and copied into the existing mesh otherwise, so that actors are
created once. Works with any pyvista Plotter (pyvistaqt's QtInteractor included).
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from .meshes import (
    grid_mesh,
    grid_points,
    line_points,
    polylines,
    segment_points,
    segments,
    stride_for,
)

__all__ = ["COLORS", "KScene"]

COLORS = {
    "background": "#eef0f2",
    "x_lines": "#9b2226",  # the a0-family (y = const)
    "y_lines": "#0a4c86",  # the b0-family (x = const)
    "plain": "#d8d2c4",
    "smooth": "#8fbf9a",
    "segments": "#222222",
    "highlight": "#ff9f1c",
}
CMAPS = {"phi": "PuOr", "distance": "viridis"}


class KScene:
    """Owns the meshes and actors; ``update_*`` methods take core arrays."""

    def __init__(self, plotter: pv.Plotter) -> None:
        self.plotter = plotter
        # a plain background: a gradient costs a full-screen pass per frame in software GL
        plotter.set_background(COLORS["background"])
        self.meshes: dict[str, pv.DataSet] = {}
        self.actors: dict[str, pv.Actor] = {}
        self.color_by = "phi"
        self._axes = False
        self._luts: dict[str, pv.LookupTable] = {}
        self._bars: dict[str, object] = {}  # colour legends by mode
        self._camera_set = False

    # --- generic in-place update ---------------------------------------------------
    def _put(self, name: str, make, points: np.ndarray, **style) -> pv.DataSet:
        mesh = self.meshes.get(name)
        if mesh is not None and mesh.n_points == len(points):
            mesh.points = points  # in place: no new actor, no new mapper
        elif mesh is not None:
            mesh.copy_from(make(), deep=True)
        else:
            mesh = make()
            self.meshes[name] = mesh
            self.actors[name] = self.plotter.add_mesh(mesh, name=name, reset_camera=False, **style)
        return mesh

    def set_visible(self, name: str, visible: bool) -> None:
        if name in self.actors:
            self.actors[name].SetVisibility(bool(visible))

    def is_visible(self, name: str) -> bool:
        return name in self.actors and bool(self.actors[name].GetVisibility())

    # --- the net -------------------------------------------------------------------
    def update_net(
        self, F: np.ndarray, phi: np.ndarray, distance: np.ndarray | None = None
    ) -> None:
        """The discrete net: quads coloured by phi, distance or plain, and its two
        families of asymptotic lines in two colours."""
        n = F.shape[0] - 1
        # the angle between the asymptotic lines, folded into [0, pi]: white at pi/2, the
        # saturated ends mark the singular curves phi = 0 mod pi where the surface folds
        scal = {"phi": np.arccos(np.cos(phi))}
        if distance is not None:
            scal["distance"] = distance
        mesh = self._put(
            "net",
            lambda: grid_mesh(F, **scal),
            grid_points(F),
            scalars="phi",
            cmap=CMAPS["phi"],
            clim=(0, np.pi),
            smooth_shading=False,
            show_scalar_bar=False,
            ambient=0.25,
            diffuse=0.75,
            specular=0.1,
        )
        for name, v in scal.items():
            mesh.point_data[name] = np.ascontiguousarray(v.T).ravel()
        if distance is None and "distance" in mesh.point_data:
            mesh.point_data.remove("distance")  # stale: the net is plain until it is known
        self._apply_color()
        k = stride_for(n)
        for axis, name in ((0, "x_lines"), (1, "y_lines")):
            self._put(
                name,
                lambda a=axis: polylines(F, a, k),
                line_points(F, axis, k),
                color=COLORS[name],
                line_width=1.0,
            )
        self._fit_camera_once()

    def set_color_by(self, mode: str) -> None:
        self.color_by = mode
        self._apply_color()

    def _apply_color(self) -> None:
        mesh, actor = self.meshes.get("net"), self.actors.get("net")
        if mesh is None:
            return
        mapper = actor.mapper
        mode = self.color_by if self.color_by in mesh.point_data else "plain"
        if mode == "plain":
            mapper.scalar_visibility = False
            actor.prop.color = COLORS["plain"]
        else:
            mapper.scalar_visibility = True
            mesh.set_active_scalars(mode)
            if mode not in self._luts:
                self._luts[mode] = pv.LookupTable(CMAPS[mode])
            if mapper.lookup_table is not self._luts[mode]:
                mapper.lookup_table = self._luts[mode]
            hi = float(np.max(mesh.point_data[mode])) if mode == "distance" else np.pi
            mapper.scalar_range = (0.0, hi if hi > 0 else 1.0)
            mapper.SetScalarModeToUsePointFieldData()
            mapper.SelectColorArray(mode)
        self._show_bar(mode, mapper)

    def _show_bar(self, mode: str, mapper) -> None:
        """A colour legend for phi or the distance; none for plain."""
        titles = {"phi": "phi (folded)", "distance": "distance to smooth"}  # no "|" in VTK fonts
        for m, title in titles.items():
            bar = self._bars.get(m)
            if m == mode and bar is None:
                self._bars[m] = self.plotter.add_scalar_bar(
                    title,
                    mapper=mapper,
                    n_labels=4,
                    fmt="%.2g" if m == "phi" else "%.1e",
                    vertical=False,
                    position_x=0.3,
                    position_y=0.03,
                    height=0.07,
                    width=0.4,
                    color="#333333",
                    title_font_size=12,
                    label_font_size=11,
                )
            elif bar is not None:
                bar.SetVisibility(m == mode)

    # --- the smooth surface, segments, highlights ----------------------------------
    def update_smooth(self, F: np.ndarray, opacity: float) -> None:
        self._put(
            "smooth",
            lambda: grid_mesh(F),
            grid_points(F),
            color=COLORS["smooth"],
            opacity=opacity,
            smooth_shading=True,
            specular=0.3,
        )
        self.actors["smooth"].prop.opacity = opacity

    def update_segments(self, F0: np.ndarray | None, F1: np.ndarray | None) -> None:
        if F0 is None or F1 is None:
            self.set_visible("segments", False)
            return
        k = max(1, (F0.shape[0] - 1) // 16)
        self._put(
            "segments",
            lambda: segments(F0, F1, k),
            segment_points(F0, F1, k),
            color=COLORS["segments"],
            line_width=1.2,
        )
        self.set_visible("segments", True)

    def update_highlight(self, F: np.ndarray | None) -> None:
        """Thick lines along the two coordinate axes (Amsler's straight lines)."""
        if F is None:
            self.set_visible("highlight", False)
            return
        pts = np.concatenate([F[:, 0], F[0, :]])
        m = F.shape[0]

        def make():
            cells = np.concatenate([[m], np.arange(m), [m], np.arange(m, 2 * m)])
            return pv.PolyData(pts, lines=cells)

        self._put("highlight", make, pts, color=COLORS["highlight"], line_width=5)
        self.set_visible("highlight", True)

    # --- camera, axes, pictures ----------------------------------------------------
    def _fit_camera_once(self) -> None:
        if not self._camera_set:
            self.reset_camera()
            self._camera_set = True

    def reset_camera(self, points: np.ndarray | None = None) -> None:
        """The principal-axis view (:func:`principal_view`) of ``points``, by default the
        net's points."""
        mesh = self.meshes.get("net")
        if points is None and mesh is not None:
            points = np.asarray(mesh.points)
        if points is None or len(points) < 3:
            self.plotter.view_isometric()
            self.plotter.reset_camera()
            return
        principal_view(self.plotter, points)

    def show_axes(self, on: bool) -> None:
        if on and not self._axes:
            self.plotter.add_axes()
        elif not on and self._axes:
            self.plotter.hide_axes()
        self._axes = on

    def render(self) -> None:
        self.plotter.render()

    def screenshot(self, path: str | None = None, scale: int = 1, transparent: bool = False):
        """The 3D view at window size times ``scale`` as an array; with ``path``, also a
        PNG written atomically (kviewer.core.files: checked, verified, renamed)."""
        img = self.plotter.screenshot(None, transparent_background=transparent, scale=scale)
        if path is not None:
            from .render import save_png

            save_png(img, path)
        return img


def principal_view(plotter: pv.Plotter, points: np.ndarray) -> None:
    """Look across the smallest principal axis of ``points`` with the longest axis
    horizontal, tilted a little for depth, and fit their bounds into the view."""
    P = points[:: max(1, len(points) // 5000)]
    c = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - c, full_matrices=False)
    long_, mid, short = Vt
    view = short + 0.35 * mid + 0.2 * long_  # oblique, not face-on
    view /= np.linalg.norm(view)
    up = np.cross(view, long_)
    cam = plotter.camera
    cam.focal_point = c
    cam.position = c + 10 * np.ptp(P, axis=0).max() * view
    cam.up = up / np.linalg.norm(up)
    lo, hi = points.min(axis=0), points.max(axis=0)
    plotter.reset_camera(bounds=(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]))
