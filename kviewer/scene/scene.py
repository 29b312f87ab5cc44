"""KScene: the actors of one 3D view (net, asymptotic lines, smooth surface, segments).

Data arrive as core arrays; meshes are updated in place when the grid size is unchanged
(``mesh.points = ...``), and copied into the existing mesh otherwise, so that actors are
created once. Works with any pyvista Plotter (pyvistaqt's QtInteractor included).
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from . import _vtk as vtk
from .camera import BOX, View, apply_view, best_direction, fit_view, off_frame
from .legend import ColorLegend, sci, text_property
from .meshes import (
    grid_normals,
    grid_points,
    grid_shape,
    grid_surface,
    is_curve,
    line_points,
    net_lines,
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
    "highlight": "#00a86b",  # the curves x = 0, y = 0: a green no colour map here uses
    "ghost": "#8d99a6",  # earlier stages of a Baecklund chain, desaturated
    "star": "#d6007e",  # the inspector's picked vertex star: magenta, in no map or line
    "singular": "#111111",  # sin phi = 0: black, as in the parameter plane view
}
CMAPS = {"phi": "PuOr", "distance": "viridis"}


class KScene:
    """Owns the meshes and actors; ``update_*`` methods take core arrays."""

    def __init__(self, plotter: pv.Plotter) -> None:
        self.plotter = plotter
        # a plain background: a gradient costs a full-screen pass per frame in software GL
        plotter.set_background(COLORS["background"])
        self.meshes: dict[str, pv.DataSet] = {}
        self._layouts: dict[str, tuple] = {}  # what fixes each mesh's cells (see _put)
        self.actors: dict[str, pv.Actor] = {}
        self.color_by = "phi"
        self._axes = False
        self._luts: dict[str, pv.LookupTable] = {}
        self._legend: ColorLegend | None = None
        self._camera_set = False
        self._ghosts = 0  # ghosted earlier chain stages shown
        self._origin = (0, 0)  # the net's vertex nearest to the origin (see update_net)
        self._labels: list = []  # F0, F1, ... text actors at the stages' corners
        self.line_width = 1.0
        self._tubes = False
        self.font_scale = 1.0  # see set_font_scale
        self._veil = None  # the 2D actor that dims the view (see set_dimmed)

    # --- generic in-place update ---------------------------------------------------
    def _put(self, name: str, make, points: np.ndarray, layout=None, **style) -> pv.DataSet:
        """Show ``points`` in mesh ``name``: in place when its ``layout`` (what fixes the
        cells: a grid's shape, the lines' stride and offset) is the one shown, else the
        mesh ``make()`` builds is copied in. Equal point counts are not enough: a net of
        64 x 128 cells has as many points as one of 128 x 64."""
        mesh = self.meshes.get(name)
        layout = (len(points), layout)
        if mesh is not None and self._layouts.get(name) == layout:
            mesh.points = points  # in place: no new actor, no new mapper
        elif mesh is not None:
            mesh.copy_from(make(), deep=True)
        else:
            mesh = make()
            self.meshes[name] = mesh
            self.actors[name] = self.plotter.add_mesh(  # drawn with the rest, once
                mesh, name=name, reset_camera=False, render=False, **style
            )
        self._layouts[name] = layout
        return mesh

    def set_visible(self, name: str, visible: bool) -> None:
        if name in self.actors:
            self.actors[name].SetVisibility(bool(visible))
        if name == "net":
            self._sync_legend()  # a legend only for what is shown

    def is_visible(self, name: str) -> bool:
        return name in self.actors and bool(self.actors[name].GetVisibility())

    @property
    def dimmed(self) -> bool:
        return self._veil is not None and bool(self._veil.GetVisibility())

    def set_dimmed(self, on: bool) -> None:
        """Dim everything shown (surfaces, lines, legend) under a veil of the background
        colour: the frame is not the one asked for (a newer one is being computed)."""
        if not on:
            if self._veil is not None:
                self._veil.SetVisibility(False)
            return
        if self._veil is None:
            corners = vtk.vtkPoints()
            for x, y in ((0, 0), (1, 0), (1, 1), (0, 1)):
                corners.InsertNextPoint(x, y, 0)
            quad = vtk.vtkCellArray()
            quad.InsertNextCell(4, [0, 1, 2, 3])
            poly = vtk.vtkPolyData()
            poly.SetPoints(corners)
            poly.SetPolys(quad)
            where = vtk.vtkCoordinate()
            where.SetCoordinateSystemToNormalizedViewport()
            mapper = vtk.vtkPolyDataMapper2D()
            mapper.SetInputData(poly)
            mapper.SetTransformCoordinate(where)
            self._veil = vtk.vtkActor2D()
            self._veil.SetMapper(mapper)
            self._veil.GetProperty().SetColor(pv.Color(COLORS["background"]).float_rgb)
            self._veil.GetProperty().SetOpacity(0.6)
        renderer = self.plotter.renderer
        renderer.RemoveViewProp(self._veil)  # drawn last: over the legend and the labels
        renderer.AddViewProp(self._veil)
        self._veil.SetVisibility(True)

    # --- the net -------------------------------------------------------------------
    def update_net(
        self,
        F: np.ndarray,
        phi: np.ndarray,
        distance: np.ndarray | None = None,
        origin: tuple[int, int] = (0, 0),
    ) -> None:
        """The discrete net: quads coloured by phi, distance or plain, and its two
        families of asymptotic lines in two colours.

        F : float (mx + 1, my + 1, 3); phi and distance : float (mx + 1, my + 1);
        origin : the vertex (i, j) of F at the origin (x, y) = (0, 0) (the nearest one
        when the view leaves vertices out): the lines drawn every k-th pass through it,
        so that x = 0 and y = 0 are drawn.
        """
        n = max(F.shape[0], F.shape[1]) - 1
        # the angle between the asymptotic lines, folded into [0, pi]: white at pi/2, the
        # saturated ends mark the singular curves phi = 0 mod pi where the surface folds
        scal = {"phi": np.arccos(np.cos(phi))}
        if distance is not None:
            scal["distance"] = distance
        mesh = self._put(
            "net",
            lambda: grid_surface(F, **scal),
            grid_points(F),
            F.shape[:2],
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
        # the lines run along the quads' edges: the quads step back in depth, so the
        # lines are drawn whole instead of dashed by depth fighting
        push_back(self.actors["net"].mapper, 1.0)
        self._apply_color()
        k = stride_for(n)
        self._origin = origin
        for axis, name in ((0, "x_lines"), (1, "y_lines")):
            o = origin[1 - axis]  # x-lines are rows j = const: through row j0
            self._put(
                name,
                lambda a=axis, o=o: polylines(F, a, k, o),
                line_points(F, axis, k, o),
                (F.shape[:2], k, o % k),
                color=COLORS[name],
                line_width=self.line_width,
            )
            self.actors[name].prop.line_width = self.line_width
            self.actors[name].prop.render_lines_as_tubes = self._tubes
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
        """The colour legend of phi (ticks at 0, π/2, π) or of the distance (in
        scientific notation); none for plain or while the net is hidden."""
        if mode == "plain":
            self._legend_mode = None
            self._sync_legend()
            return
        if self._legend is None:
            self._legend = ColorLegend(self.plotter.renderer)
            self._legend.scale = self.font_scale
        lo, hi = mapper.scalar_range
        if mode == "phi":
            ticks = [(0.0, "0"), (np.pi / 2, "π/2"), (np.pi, "π")]
            title = "φ, angle of the asymptotic lines"
            if self._legend_ascii():
                ticks = [(0.0, "0"), (np.pi / 2, "pi/2"), (np.pi, "pi")]
                title = "phi, angle of the asymptotic lines"
        else:
            ticks = [(lo + (hi - lo) * t, sci(lo + (hi - lo) * t)) for t in (0.0, 0.5, 1.0)]
            ticks[0] = (lo, sci(lo))
            title = "distance to the smooth surface"
        self._legend.set(mapper.lookup_table, lo, hi, ticks, title)
        self._legend_mode = mode
        self._sync_legend()

    @staticmethod
    def _legend_ascii() -> bool:
        from .legend import FONT_FILE

        return FONT_FILE is None

    def _sync_legend(self) -> None:
        if self._legend is not None:
            mode = getattr(self, "_legend_mode", None)
            self._legend.set_visible(mode is not None and self.is_visible("net"))

    def legend_content(self) -> tuple | None:
        """What the colour legend shows, (lookup table, lo, hi, ticks, title) as
        :meth:`ColorLegend.content` gives it, or None while no legend is shown."""
        if self._legend is None or not self._legend.visible:
            return None
        return self._legend.content()

    def legend_fraction(self) -> float:
        """The fraction of the view's height the colour legend takes at the bottom."""
        if self._legend is None or not self._legend.visible:
            return 0.0
        return self._legend.top_fraction(self.plotter.window_size[1])

    # --- the smooth surface, segments, highlights ----------------------------------
    def _put_smooth(self, name: str, F: np.ndarray, **style) -> None:
        """A smoothly shaded surface on a grid (phong, with the normals of
        :func:`~kviewer.scene.meshes.grid_normals`)."""
        mesh = self._put(
            name,
            lambda: grid_surface(F),
            grid_points(F),
            F.shape[:2],
            interpolation="phong",
            **style,
        )
        mesh.point_data["Normals"] = grid_points(grid_normals(F))
        mesh.point_data.active_normals_name = "Normals"

    def update_smooth(self, F: np.ndarray, opacity: float) -> None:
        self._put_smooth(
            "smooth", F, color=COLORS["smooth"], opacity=opacity, specular=0.3, specular_power=20.0
        )
        # where the two surfaces nearly coincide the net (and its lines) is in front
        push_back(self.actors["smooth"].mapper, 3.0)
        self.actors["smooth"].prop.opacity = opacity

    def update_segments(self, F0: np.ndarray | None, F1: np.ndarray | None) -> None:
        if F0 is None or F1 is None:
            self.set_visible("segments", False)
            return
        k = tuple(max(1, (m - 1) // 16) for m in F0.shape[:2])
        o = self._origin
        self._put(
            "segments",
            lambda: segments(F0, F1, k, o),
            segment_points(F0, F1, k, o),
            (F0.shape[:2], k, o),
            color=COLORS["segments"],
            line_width=1.2,
        )
        self.set_visible("segments", True)

    def update_highlight(self, lines: tuple[np.ndarray, np.ndarray] | None) -> None:
        """Thick lines along the two coordinate curves y = 0 and x = 0 (Amsler's straight
        lines): ``lines`` is (the net's row j0, float (p, 3); its column i0, float (q, 3)),
        see :func:`~kviewer.core.frame_lines.axis_lines`; None hides them."""
        if lines is None:
            self.set_visible("highlight", False)
            return
        row, col = (np.asarray(v, dtype=float).reshape(-1, 3) for v in lines)
        pts = np.concatenate([row, col])
        p, q = len(row), len(col)

        def make():
            cells = np.concatenate([[p], np.arange(p), [q], np.arange(p, p + q)])
            return pv.PolyData(pts, lines=cells)

        self._put("highlight", make, pts, (p, q), color=COLORS["highlight"])
        self.actors["highlight"].prop.line_width = self.highlight_width
        self.actors["highlight"].prop.render_lines_as_tubes = self._tubes
        self.set_visible("highlight", True)

    def update_singular(self, curves: list[np.ndarray] | None) -> None:
        """The singular curves sin phi = 0 on the surface (cuspidal edges): polylines,
        float arrays (m, 3); None or an empty list hides them."""
        if not curves:
            self.set_visible("singular", False)
            return
        pts = np.concatenate(curves)
        sizes = [len(c) for c in curves]

        def make():
            starts = np.cumsum([0] + sizes[:-1])
            cells = np.concatenate([np.r_[m, s + np.arange(m)] for s, m in zip(starts, sizes)])
            return pv.PolyData(pts, lines=cells)

        self._put("singular", make, pts, tuple(sizes), color=COLORS["singular"])
        prop = self.actors["singular"].prop
        prop.line_width = 3 * max(self.line_width, 1.0)
        prop.render_lines_as_tubes = self._tubes
        self.actors["singular"].mapper.SetResolveCoincidentTopologyToPolygonOffset()
        self.set_visible("singular", True)

    def update_star(self, points: np.ndarray | None) -> None:
        """The picked vertex star of the inspector: ``points`` float (k, 3), the vertex
        first and then its neighbours (2 to 4 of them); the edges drawn thick from the
        vertex, the five points as dots. None hides it."""
        if points is None:
            self.set_visible("star", False)
            return
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        k = len(pts)

        def make():
            cells = np.concatenate([[2, 0, m] for m in range(1, k)]) if k > 1 else None
            mesh = pv.PolyData(pts, lines=cells) if cells is not None else pv.PolyData(pts)
            mesh.verts = np.concatenate([[1, m] for m in range(k)])
            return mesh

        self._put("star", make, pts, k, color=COLORS["star"], point_size=10.0)
        prop = self.actors["star"].prop
        prop.line_width = 4 * max(self.line_width, 1.0)
        prop.render_points_as_spheres = True
        self.actors["star"].mapper.SetResolveCoincidentTopologyToPolygonOffset()
        self.set_visible("star", True)

    @property
    def highlight_width(self) -> float:
        """The highlighted curves x = 0, y = 0: six times as wide as the other lines."""
        return 6.0 * max(self.line_width, 1.0)

    # --- the chain together -----------------------------------------------------------
    def update_chain(
        self, stages: list[np.ndarray] | None, labels: list[str] | None = None
    ) -> None:
        """Earlier stages of a Baecklund chain, ghosted (translucent, desaturated), and
        text labels (F0, F1, ...) at a corner of each stage; ``labels`` has one more
        entry than ``stages``, for the stage shown (the net). None hides them."""
        stages = stages or []
        for k, F in enumerate(stages):
            name, curve = f"ghost{k}", f"ghost{k}_curve"
            flat = is_curve(F)
            if flat:  # quads without area draw nothing (scattered dots in a browser)
                k_lines = stride_for(max(F.shape[:2]) - 1, 8)
                lines = net_lines(F, k_lines)
                self._put(
                    curve,
                    lambda lines=lines: lines,
                    np.asarray(lines.points),
                    (F.shape[:2], k_lines),
                    color=COLORS["ghost"],
                )
                self.actors[curve].prop.line_width = 2.5 * self.line_width  # as the net's
            else:
                self._put_smooth(
                    name, F, color=COLORS["ghost"], opacity=0.28, specular=0.0, ambient=0.3
                )
            self.set_visible(curve, flat)
            self.set_visible(name, not flat)
        for k in range(len(stages), self._ghosts):
            self.set_visible(f"ghost{k}", False)
            self.set_visible(f"ghost{k}_curve", False)
        self._ghosts = len(stages)
        corners = [F for F in stages]
        net = self.meshes.get("net")
        if labels and net is not None:
            corners.append(None)  # the net's own corner, read from its mesh below
        shown = labels if labels and len(labels) == len(corners) else []
        while len(self._labels) < len(shown):
            a = vtk.vtkTextActor()
            a.GetPositionCoordinate().SetCoordinateSystemToWorld()
            self.plotter.renderer.AddViewProp(a)
            self._labels.append(a)
        h = self.plotter.window_size[1]
        fs = round(ColorLegend.font_size(h) * self.font_scale)
        far = self._far_corner()
        for a, text, F in zip(self._labels, shown, corners):
            if F is None:
                n1, m1 = grid_shape(net)
                P = np.asarray(net.points).reshape(m1, n1, 3).transpose(1, 0, 2)
            else:
                P = F
            corner = P[far]  # where the chain's stages part most
            a.SetInput(text)
            text_property(a.GetTextProperty(), round(1.15 * fs), (0.1, 0.1, 0.1))
            a.GetTextProperty().SetBold(True)
            a.GetPositionCoordinate().SetValue(*map(float, corner))
            a.SetVisibility(True)
        for a in self._labels[len(shown) :]:
            a.SetVisibility(False)

    def _far_corner(self) -> tuple[int, int]:
        """The net's corner farthest from the origin's vertex (in cells): on [0, r]^2 the
        corner (r, r); on a box around the origin the farthest of its four corners."""
        net = self.meshes.get("net")
        if net is None:
            return -1, -1
        mx, my = (d - 1 for d in grid_shape(net))
        io, jo = self._origin
        i = mx if mx - io >= io else 0
        j = my if my - jo >= jo else 0
        return i, j

    # --- looks: pictures and movies -----------------------------------------------------
    def set_quality(self, export: bool, tubes: bool = False) -> None:
        """Exports (off-screen pictures and movies): anti-aliasing, depth peeling for the
        translucent surfaces, lines as wide as the picture is large (optionally as
        tubes). The window keeps the cheap defaults (no MSAA: software GL)."""
        h = self.plotter.window_size[1]
        self.line_width = max(1.0, h / 600) if export else 1.0
        self._tubes = bool(export and tubes)
        if export:
            # VTK's depth peeling itself: pyvista's enable_depth_peeling first probes
            # support with a render window of its own (0.15 s of a 3 s picture; every
            # OpenGL 3.2 context VTK 9 runs on has it, and VTK falls back to blending)
            r = self.plotter.renderer
            r.SetUseDepthPeeling(True)
            r.SetMaximumNumberOfPeels(6)
            r.SetOcclusionRatio(0.0)
            self.plotter.render_window.AlphaBitPlanesOn()
            self.plotter.enable_anti_aliasing("ssaa")
        for name in ("x_lines", "y_lines", "highlight"):
            if name in self.actors:
                wide = self.highlight_width if name == "highlight" else self.line_width
                self.actors[name].prop.line_width = wide
                self.actors[name].prop.render_lines_as_tubes = self._tubes

    def set_quick(self, on: bool) -> None:
        """While a knot is dragged: translucent surfaces blended in the order drawn, not
        by VTK's order-independent pass (a full-view pass that cost about 15 ms of a
        60 ms frame in software GL). One translucent colour over opaque surfaces (the
        smooth surface over its net) looks the same either way; the ghosts of a chain
        drawn with it may be blended out of order until the drag ends."""
        self.plotter.renderer.SetUseOIT(not on)

    def set_caption(self, text: str | None) -> None:
        """A caption at the top left (a movie's lambda, stage or eps), sized from the
        view's height; None removes it."""
        a = getattr(self, "_caption", None)
        if a is None:
            if not text:
                return
            a = self._caption = vtk.vtkTextActor()
            self.plotter.renderer.AddViewProp(a)
        h = self.plotter.window_size[1]
        fs = round(ColorLegend.font_size(h) * self.font_scale)
        text_property(a.GetTextProperty(), fs)
        a.GetTextProperty().SetVerticalJustificationToTop()
        a.SetPosition(0.8 * fs, h - 0.7 * fs)
        a.SetInput(text or "")
        a.SetVisibility(bool(text))

    def set_font_scale(self, factor: float) -> None:
        """Text (legend, captions, chain labels) ``factor`` times its usual size: the
        window's presentation mode. Applies from the next frame shown."""
        self.font_scale = float(factor)
        if self._legend is not None:
            self._legend.scale = self.font_scale
            self._legend._size = None  # lay out again at the next render

    # --- camera, axes, pictures ----------------------------------------------------
    def _fit_camera_once(self) -> None:
        if not self._camera_set:
            self.reset_camera()
            self._camera_set = True

    def frame_points(self) -> np.ndarray | None:
        """The points of what is shown (net, smooth surface, ghosted stages, segments),
        float (N, 3), None before the first frame."""
        pts = [
            np.asarray(self.meshes[name].points)
            for name in self.meshes
            if self.is_visible(name) and name not in ("x_lines", "y_lines")
        ]
        if not pts and "net" in self.meshes:
            pts = [np.asarray(self.meshes["net"].points)]
        return np.concatenate(pts) if pts else None

    def aspect(self) -> float:
        w, h = self.plotter.window_size
        return w / h if w > 0 and h > 0 else 4 / 3

    def box(self, top: float = 0.0) -> tuple[float, float, float, float]:
        """The part of the frame the surface is fitted into (normalised device
        coordinates): above the colour legend, below ``top`` (a fraction of the height
        kept free at the top, for a movie's caption)."""
        x0, x1, y0, y1 = BOX
        bottom = 2.0 * self.legend_fraction()
        return x0, x1, max(y0, -1.0 + bottom + 0.04), y1 - 2.0 * top

    def reset_camera(self, points: np.ndarray | None = None, aspect: float | None = None) -> None:
        """A three-quarter view of ``points`` (by default what is shown) that shows it
        largest (:func:`~kviewer.scene.camera.best_direction`), fitted to a frame of
        ``aspect`` (by default the view's): see :func:`~kviewer.scene.camera.fit_view`."""
        points = self.frame_points() if points is None else points
        aspect = aspect or self.aspect()
        if points is None or len(points) < 3:
            self.plotter.view_isometric()
            self.plotter.reset_camera()
            return
        d, up = best_direction(points, aspect)
        self.set_view(fit_view(points, d, up, aspect, box=self.box()))

    def fit(self, points: np.ndarray | None = None, aspect: float | None = None) -> None:
        """Keep the direction the camera looks in and fit its focal point and distance
        so that ``points`` (by default what is shown) fill a frame of ``aspect``."""
        points = self.frame_points() if points is None else points
        if points is None or len(points) < 3:
            return
        cam = self.plotter.camera
        d = np.asarray(cam.GetPosition()) - np.asarray(cam.GetFocalPoint())
        if np.linalg.norm(d) == 0:
            return self.reset_camera(points, aspect)
        aspect = aspect or self.aspect()
        up = np.asarray(cam.GetViewUp())
        self.set_view(fit_view(points, d, up, aspect, box=self.box()))

    def view(self) -> View:
        """The camera as a :class:`~kviewer.scene.camera.View`."""
        cam = self.plotter.camera
        return View(
            np.asarray(cam.GetFocalPoint(), dtype=float),
            np.asarray(cam.GetPosition(), dtype=float),
            np.asarray(cam.GetViewUp(), dtype=float),
            float(cam.GetViewAngle()),
        )

    def needs_fit(self) -> bool:
        """Whether what is shown has left the frame's box (over the legend, off the
        picture) or shrunk below half of it: see :func:`~kviewer.scene.camera.off_frame`."""
        points = self.frame_points()
        if points is None or len(points) < 3 or self.view().distance == 0:
            return False
        return off_frame(points, self.view(), self.aspect(), self.box())

    def set_view(self, view: View) -> None:
        apply_view(self.plotter.camera, view)
        self.plotter.renderer.ResetCameraClippingRange()
        self._camera_set = True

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
        self.plotter.render()  # pyvista's screenshot reads the window without rendering
        img = self.plotter.screenshot(None, transparent_background=transparent, scale=scale)
        if path is not None:
            from ..core.provenance import save_png

            save_png(img, path)
        return img


def push_back(mapper, amount: float) -> None:
    """Resolve coincident topology for this mapper's polygons: push them back in depth
    (VTK's relative polygon offset, in units of the depth slope and of the depth
    resolution), so that lines on them and surfaces that nearly coincide win."""
    mapper.SetResolveCoincidentTopologyToPolygonOffset()
    mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(amount, 4.0 * amount)
