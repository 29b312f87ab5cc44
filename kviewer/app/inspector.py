"""The vertex inspector: the numbers of one vertex star of the net, for a lecture.

Click a vertex of the net (in the 3D view) and the panel shows what the theory says and
what the net does there: phi, the four edges and their lengths (one length along x and
one along y: a discrete Chebyshev net), the angles between the edges against the paper's
prediction from phi, how planar the five points of the star are (they lie in one plane),
the star's normal (a point of the Gauss map), and the residuals of Hirota's equation
(dABeqnHirota) and of the zero-curvature condition of the Lax matrices (discrU, discrV)
on the squares around the vertex. Everything comes from
:func:`kviewer.core.instruments.vertex_star` on the frame shown (no solve).
"""

from __future__ import annotations

import html
import math

import numpy as np
import pyvista as pv
from PySide6.QtCore import QObject, Qt, Signal
from PySide6.QtWidgets import QLabel, QScrollArea, QVBoxLayout, QWidget
from vtkmodules.vtkRenderingCore import vtkCellPicker

from ..core.instruments import VertexStar, vertex_star
from ..core.pipeline import NetFrame
from ..core.text import format_number
from ..scene.meshes import grid_shape

__all__ = ["InspectorPanel", "VertexPicker", "inspect"]

EDGE_NAMES = ("+x", "+y", "-x", "-y")
ANGLE_NAMES = ("+x / +y", "+y / -x", "-x / -y", "-y / +x")
HINT = (
    "Click a vertex of the net to see its star: the five points F, F(x +- eps_x), "
    "F(y +- eps_y) lie in one plane, all x-edges have one length and all y-edges another, "
    "and Hirota's equation holds on every square."
)


def inspect(frame: NetFrame, i: int, j: int) -> VertexStar:
    """The star of vertex (i, j) (full-resolution indices) of the frame shown. Needs the
    frame's full arrays (kept up to :data:`kviewer.core.pipeline.KEEP_NET_VERTICES`)."""
    if frame.phi_full is None:
        raise ValueError("the inspector keeps the net up to 1025 x 1025 vertices: use a smaller n")
    blend = isinstance(frame.key.stage, float)  # an animation frame between two stages
    return vertex_star(
        frame.F_full,
        frame.phi_full,
        i,
        j,
        net=None if blend else frame.net,
        lam=frame.lam,
        stage=-1 if blend else int(frame.key.stage),
    )


def _num(v: float | None, digits: int = 6) -> str:
    if v is None:
        return "-"
    return format_number(v, digits) if abs(v) >= 1e-4 or v == 0 else f"{v:.2e}"


def _vec(v: np.ndarray | None) -> str:
    return "-" if v is None else "(" + ", ".join(_num(float(c), 4) for c in v) + ")"


def star_html(star: VertexStar, frame: NetFrame) -> str:
    """The inspector's text for one star, as a small HTML document."""
    g = frame.grid
    x, y = (star.i - g.i0) * g.eps_x, (star.j - g.j0) * g.eps_y
    lam = frame.lam
    lx = g.eps_x * lam / (1 + g.eps_x**2 * lam**2 / 4)
    ly = g.eps_y / lam / (1 + g.eps_y**2 / (4 * lam**2))
    rows = [
        f"<b>vertex ({star.i}, {star.j})</b> at x = {_num(x)}, y = {_num(y)}",
        f"phi = {_num(star.phi)} &nbsp; (sin phi = {_num(math.sin(star.phi), 4)})",
        f"F = {_vec(star.point)}",
        "<br><b>edges</b> (discrU, discrV): length, and the theory's "
        f"{_num(lx)} along x, {_num(ly)} along y",
    ]
    for name, e, length in zip(EDGE_NAMES, star.edges, star.lengths):
        rows.append(f"&nbsp; {name}: {_vec(e)} &nbsp; |e| = {_num(length)}")
    rows.append("<br><b>angles</b> between the edges, and from phi (after discrSym)")
    for name, a, p in zip(ANGLE_NAMES, star.angles, star.angles_phi):
        rows.append(f"&nbsp; {name}: {_num(a)} &nbsp; predicted {_num(p)}")
    rows += [
        f"<br><b>planarity</b> of the star: {_num(star.planarity)} "
        "(largest distance from its plane / mean edge)",
        f"<b>normal</b> (Gauss map): {_vec(star.normal)}",
    ]
    if star.squares:
        rows.append("<br><b>squares</b> with a corner here: residuals of")
        rows.append("&nbsp; Hirota (dABeqnHirota), its b-relation, zero curvature (dZCC)")
        for sq in star.squares:
            rows.append(
                f"&nbsp; ({sq.i}, {sq.j}): {_num(sq.hirota)}, {_num(sq.hirota_b)}, "
                f"{_num(sq.zero_curvature)}"
            )
    elif frame.net is None:
        rows.append("<br>(square residuals: the net is kept up to 1025 x 1025 vertices)")
    else:
        rows.append("<br>(square residuals: not for a frame between two stages)")
    return "<br>".join(rows)


class InspectorPanel(QWidget):
    """The inspector's dock content: the picked vertex's numbers, or a hint."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.label = QLabel(HINT, wordWrap=True)
        self.label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.label.setAlignment(Qt.AlignTop | Qt.AlignLeft)
        scroll = QScrollArea(widgetResizable=True)
        scroll.setWidget(self.label)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(4, 4, 4, 4)
        lay.addWidget(scroll)
        self.star: VertexStar | None = None
        self.vertex: tuple[int, int] | None = None

    def show_vertex(self, frame: NetFrame, i: int, j: int) -> VertexStar | None:
        """Show vertex (i, j) of ``frame``; a clear message instead if it cannot be."""
        try:
            star = inspect(frame, i, j)
        except ValueError as exc:
            self.star, self.vertex = None, None
            self.label.setText(html.escape(str(exc)))
            return None
        self.star, self.vertex = star, (i, j)
        self.label.setText(star_html(star, frame))
        return star

    def clear(self) -> None:
        self.star, self.vertex = None, None
        self.label.setText(HINT)


class VertexPicker(QObject):
    """A click on the net (press and release within a few pixels: a drag rotates the
    camera and picks nothing) picks the vertex drawn nearest to the pointer, and says
    ``picked(k, m)`` (indices into the arrays drawn: :attr:`NetFrame.shown
    <kviewer.core.pipeline.NetFrame.shown>` gives the lattice's) or ``missed()``.

    Where the pointer's ray meets the net, the vertex is the corner of the front-most
    quad hit that is drawn nearest to the pointer. Where it passes beside the net (a
    vertex on the outline or on a fold of the surface, where the quads are seen edge on:
    the cuspidal edges of a Baecklund transform are full of them) a vertex drawn within
    :attr:`SLOP` pixels of the pointer that nothing hides is picked instead."""

    picked = Signal(int, int)  # the vertex (k, m) of the mesh drawn
    missed = Signal()  # a click on no vertex of the net
    SLOP = 4  # pixels a click may move, and may miss a vertex by

    def __init__(self, plotter, actor_of) -> None:
        super().__init__()
        self.plotter = plotter
        self.actor_of = actor_of  # () -> the actor to pick on, or None
        self._press: tuple[int, int] | None = None
        self._picker = vtkCellPicker()
        self._picker.SetTolerance(0.0005)
        self._iren = plotter.iren.interactor
        # pyvista's add_observer: its interactor style swallows release events, so the
        # release is observed on the style (pyvista issue 4976)
        plotter.iren.add_observer("LeftButtonPressEvent", self._on_press)
        plotter.iren.add_observer("LeftButtonReleaseEvent", self._on_release)

    def _on_press(self, _obj, _event) -> None:
        self._press = self._iren.GetEventPosition()

    def _on_release(self, _obj, _event) -> None:
        if self._press is None:
            return
        x, y = self._iren.GetEventPosition()
        x0, y0 = self._press
        self._press = None
        if abs(x - x0) > self.SLOP or abs(y - y0) > self.SLOP:
            return
        self.pick(x, y)

    def pick(self, x: float, y: float) -> tuple[int, int] | None:
        """Pick at display position (x, y) (VTK's pixels, origin bottom left): the vertex
        (k, m) of the mesh drawn, also emitted as ``picked``; None (and ``missed``) if no
        vertex of the net is drawn there."""
        actor = self.actor_of()
        vertex = None
        if actor is not None and actor.GetVisibility():
            mesh = pv.wrap(actor.GetMapper().GetInput())
            vertex = self._hit_corner(actor, mesh, x, y)
            if vertex is None:
                vertex = self._drawn_near(actor, mesh, x, y)
        if vertex is None:
            self.missed.emit()
            return None
        self.picked.emit(*vertex)
        return vertex

    def _ray(self, actor, x: float, y: float) -> tuple[np.ndarray, int] | None:
        """Where the ray through (x, y) first meets the actor: (point, cell id)."""
        self._picker.InitializePickList()
        self._picker.AddPickList(actor)
        self._picker.PickFromListOn()
        if not self._picker.Pick(x, y, 0, self.plotter.renderer):
            return None
        cell = self._picker.GetCellId()
        return (np.array(self._picker.GetPickPosition()), cell) if cell >= 0 else None

    def _display(self, points: np.ndarray) -> np.ndarray:
        """The display positions (VTK's pixels) of points, float (N, 3) -> (N, 2)."""
        renderer = self.plotter.renderer
        w, h = renderer.GetSize()
        x0, y0 = renderer.GetOrigin()
        m = renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(w / h, -1, 1)
        M = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        q = np.c_[points, np.ones(len(points))] @ M.T
        ndc = q[:, :2] / q[:, 3:]
        return np.c_[x0 + (ndc[:, 0] + 1) * w / 2, y0 + (ndc[:, 1] + 1) * h / 2]

    @staticmethod
    def _vertex(mesh, pid: int) -> tuple[int, int]:
        nx1 = grid_shape(mesh)[0]  # VTK's structured order: i fastest
        return int(pid % nx1), int(pid // nx1)

    def _hit_corner(self, actor, mesh, x: float, y: float) -> tuple[int, int] | None:
        hit = self._ray(actor, x, y)
        if hit is None:
            return None
        ids = mesh.get_cell(hit[1]).point_ids
        P = np.asarray(mesh.points)[ids]
        d = np.linalg.norm(self._display(P) - (x, y), axis=1)
        return self._vertex(mesh, ids[int(np.argmin(d))])

    def _drawn_near(self, actor, mesh, x: float, y: float) -> tuple[int, int] | None:
        """The vertex drawn nearest to (x, y), within SLOP pixels, that is the first thing
        the ray through its own position meets (or that the ray passes beside: it is on
        the outline); None if there is none."""
        P = np.asarray(mesh.points)
        xy = self._display(P)
        d2 = ((xy - (x, y)) ** 2).sum(axis=1)
        near = np.flatnonzero(d2 <= self.SLOP**2)
        n1, m1 = grid_shape(mesh)
        G = P.reshape(m1, n1, 3)
        for pid in near[np.argsort(d2[near])][:16]:
            i, j = self._vertex(mesh, int(pid))
            star = G[max(j - 1, 0) : j + 2, max(i - 1, 0) : i + 2].reshape(-1, 3)
            reach = np.linalg.norm(star - P[pid], axis=1).max()  # its edges' length
            hit = self._ray(actor, *xy[pid])
            if hit is None or np.linalg.norm(hit[0] - P[pid]) <= reach:
                return i, j
        return None
