"""The build animation: the net filled in diagonal by diagonal from the origin by
Hirota's equation, then each Baecklund step: theta along the x-axis (dBTx), then up and
down the columns (dBTy). The part of the net present in a frame is
:func:`kviewer.core.geometry.filled_cells`; this module draws it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ...core.geometry import filled_cells
from ...core.grid import check_integer
from ...core.pipeline import Pipeline, check_finite, display_indices
from ...core.session import Session
from ..meshes import grid_surface, stride_for
from ..scene import CMAPS, COLORS, push_back
from ._base import ViewResult, fit_3d, line_width, picture_quality
from ._text import add_text, bars, font, phi_legend, plain

__all__ = ["NOTE", "BuildAnimation", "BuildFrame", "build_frames"]

NOTE = (
    "How the net is computed: Hirota's equation (dABeqnHirota) gives the fourth corner "
    "of each square from the other three, so the net fills in diagonal by diagonal from "
    "the Goursat data on the two axes. A Baecklund step then propagates its angle theta "
    "from theta0 at the origin along the x-axis (dBTx) and up and down the columns "
    "(dBTy); the transformed surface appears in that order."
)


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
        # the captions count the session's net (the inspector's indices i, j), not the
        # shown vertices: |i - i0| and |j - j0| of each shown row and column
        self._fi, self._fj = np.abs(ix - g.i0), np.abs(iy - g.j0)
        self.cells = (g.nx, g.ny)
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

    def reached(self, t: int) -> tuple[int, int]:
        """How far frame t has come, and where it goes, in the session's net (its
        lattice indices, as the inspector counts them): the diagonal |i - i0| + |j - j0|
        filled by Hirota's equation, |i - i0| along the x-axis, |j - j0| up and down the
        columns; (reached, last)."""
        _, mask = self.filled(t)
        phase = self.frames[t].phase
        if phase == "hirota":
            d = self._fi[:, None] + self._fj[None, :]
            return int(d[mask].max()), int(d.max())
        if phase == "x":
            return int(self._fi[mask.any(axis=1)].max()), int(self._fi.max())
        return int(self._fj[mask.any(axis=0)].max()), int(self._fj.max())

    def caption_of(self, t: int) -> str:
        fr = self.frames[t]
        r, last = self.reached(t)
        if fr.phase == "hirota":
            d = f"{bars('i − i₀')} + {bars('j − j₀')}" if not plain() else "|i - i0| + |j - j0|"
            return f"Hirota's equation (dABeqnHirota): the squares with {d} ≤ {r} (of {last})"
        th = "θ" if not plain() else "theta"
        if fr.phase == "x":
            i = bars("i − i₀") if not plain() else "|i - i0|"
            return f"Baecklund step {fr.stage}: {th} along the x-axis (dBTx), {i} ≤ {r} (of {last})"
        j = bars("j − j₀") if not plain() else "|j - j0|"
        return (
            f"Baecklund step {fr.stage}: {th} up and down the columns (dBTy), {j} ≤ {r} (of {last})"
        )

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
        a["lines_actor"].prop.line_width = (3.0 if fr.phase == "x" else 1.3) * line_width(plotter)
        a["caption"].SetInput(self.caption_of(t) if self.caption else "")
        return ViewResult(
            "build",
            {"net": a["net_mesh"], "lines": a["lines_mesh"]},
            self.caption_of(t),
            NOTE,
            legends=[a["legend"]],
        )

    def _setup(self, plotter: pv.Plotter) -> None:
        self._plotter = plotter
        if self.quality:  # pictures and movies; a window keeps its cheap defaults
            picture_quality(plotter)
        else:
            plotter.renderer.set_background(COLORS["background"])
        lw = line_width(plotter)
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
        push_back(act.mapper, 1.0)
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
            m = grid_surface(F)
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
                push_back(actor.mapper, 3.0)
                a[kind].append(actor)
        ren = plotter.renderer
        legend = phi_legend(ren)
        fs = font(ren)
        w, h = ren.GetSize()
        a["caption"] = add_text(ren, "", 0.8 * fs, h - 0.6 * fs, fs, valign="top")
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
        fit_3d(plotter, pooled, top=2.0 * fs / h, bottom=legend.top_fraction(h))


def _partial_net(
    F: np.ndarray, phi: np.ndarray, mask: np.ndarray, origin: tuple[int, int] = (0, 0)
) -> dict[str, pv.PolyData]:
    """The vertices of ``mask`` of a net (exactly those points), the quads with all four
    corners among them coloured by phi, and the asymptotic lines (every k-th) between
    neighbouring vertices present (``family`` 0 along x, 1 along y)."""
    pts = F[mask] if mask.any() else np.zeros((0, 3))
    faces, seg, family = filled_cells(mask, stride_for(max(mask.shape) - 1), origin)
    quads = pv.PolyData(pts, faces=faces) if len(pts) else pv.PolyData()
    if len(pts):
        quads.point_data["phi"] = np.arccos(np.cos(phi[mask]))
    if len(seg) and len(pts):
        lines = pv.PolyData(pts, lines=np.c_[np.full(len(seg), 2), seg].ravel())
        lines.cell_data["family"] = family
    else:  # a lone vertex: the point itself (a vertex cell), so the frame is not empty
        lines = pv.PolyData(pts)
        lines.cell_data["family"] = np.zeros(lines.n_cells)
    return {"quads": quads, "lines": lines}


def build_frames(s: Session, **options) -> BuildAnimation:
    """The build animation of the session (:class:`BuildAnimation`)."""
    return BuildAnimation(s, **options)
