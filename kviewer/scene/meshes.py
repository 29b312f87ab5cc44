"""Meshes from point arrays F[i, j] of shape (nx + 1, ny + 1, 3) (i along x, j along y).

A lattice on a box [x0, x1] x [y0, y1] has its origin at a vertex (i0, j0), not at the
corner: the asymptotic lines drawn every k-th are the ones through it (``offset``), so
that the curves x = 0 and y = 0 are among them."""

from __future__ import annotations

import numpy as np
import pyvista as pv

__all__ = [
    "grid_mesh",
    "grid_normals",
    "grid_points",
    "grid_shape",
    "grid_surface",
    "is_curve",
    "line_points",
    "net_lines",
    "polylines",
    "segments",
    "stride_for",
]


def grid_points(F: np.ndarray) -> np.ndarray:
    """VTK's structured order (i fastest): float (N, 3)."""
    return np.ascontiguousarray(F.transpose(1, 0, 2).reshape(-1, 3))


GRID_SHAPE = "grid_shape"  # the field data of grid_surface: (nx + 1, ny + 1)


def quads(n1: int, m1: int) -> np.ndarray:
    """The faces (VTK's legacy cell array) of the quads of an n1 x m1 lattice of points in
    VTK's structured order (i fastest: point k is the vertex (k mod n1, k div n1))."""
    k = np.arange(n1 * m1).reshape(m1, n1)  # k[j, i]
    a, b, c, d = k[:-1, :-1], k[:-1, 1:], k[1:, 1:], k[1:, :-1]
    return np.stack([np.full(a.shape, 4), a, b, c, d], axis=-1).ravel()


def grid_surface(F: np.ndarray, **point_data: np.ndarray) -> pv.PolyData:
    """The quads of the net as PolyData, to be drawn, with its lattice's shape
    (:func:`grid_shape`); point_data arrays have F's shape (nx + 1, ny + 1).

    Not a StructuredGrid: VTK's mapper turns a structured grid into polygons again at
    every render after its points moved (a geometry filter and a new index buffer: a
    fifth of a drag's render in a profile; the overlay drag's frame took 86 ms instead
    of 75 in software GL); the quads of a PolyData stay, and only the points that moved
    are sent again."""
    n1, m1 = F.shape[:2]
    mesh = pv.PolyData(grid_points(F), faces=quads(n1, m1))
    mesh.field_data[GRID_SHAPE] = np.array([n1, m1])
    for name, v in point_data.items():
        mesh.point_data[name] = np.ascontiguousarray(v.T).ravel()
    return mesh


def grid_shape(mesh: pv.PolyData) -> tuple[int, int]:
    """(nx + 1, ny + 1) of a mesh of :func:`grid_surface`."""
    n1, m1 = mesh.field_data[GRID_SHAPE]
    return int(n1), int(m1)


def grid_mesh(F: np.ndarray, **point_data: np.ndarray) -> pv.StructuredGrid:
    """The quads of the net as a StructuredGrid (the .vts export; the views draw
    :func:`grid_surface`); point_data arrays have F's shape (nx + 1, ny + 1)."""
    mesh = pv.StructuredGrid()
    mesh.points = grid_points(F)
    mesh.dimensions = (F.shape[0], F.shape[1], 1)
    for name, v in point_data.items():
        mesh.point_data[name] = np.ascontiguousarray(v.T).ravel()
    return mesh


def grid_normals(F: np.ndarray) -> np.ndarray:
    """Unit normals of the surface F[i, j] (float (nx + 1, ny + 1, 3)) at its vertices,
    F_x x F_y from central differences (one-sided at the border), for phong shading;
    (0, 0, 1) where the two are parallel. VTK's normal filter behind pyvista's
    ``smooth_shading`` gives the same picture but cost 7-8 ms a frame of a drag at
    129^2 vertices (a surface extracted and copied in Python at every change).

    >>> x, y = np.meshgrid(np.linspace(0, 1, 3), np.linspace(0, 2, 4), indexing="ij")
    >>> grid_normals(np.stack([x, y, 0 * x], axis=-1))[1, 2]
    array([0., 0., 1.])
    """
    N = np.cross(np.gradient(F, axis=0), np.gradient(F, axis=1))
    length = np.linalg.norm(N, axis=-1, keepdims=True)
    N = np.divide(N, length, out=np.zeros_like(N), where=length > 0)
    N[length[..., 0] == 0] = (0.0, 0.0, 1.0)
    return N


def stride_for(n: int, most: int = 32) -> int:
    """Draw every k-th asymptotic line so that at most ``most`` lines show per family."""
    return max(1, int(np.ceil(n / most)))


def line_points(F: np.ndarray, axis: int, stride: int = 1, offset: int = 0) -> np.ndarray:
    """Points of the asymptotic polylines running along ``axis`` (0: x-lines j = const),
    every ``stride``-th line through line ``offset`` (the origin's row or column)."""
    start = offset % stride
    if axis == 0:
        P = F[:, start::stride].transpose(1, 0, 2)  # (lines, points along x, 3)
    else:
        P = F[start::stride, :]  # (lines, points along y, 3)
    return np.ascontiguousarray(P.reshape(-1, 3))


def polylines(F: np.ndarray, axis: int, stride: int = 1, offset: int = 0) -> pv.PolyData:
    """One family of asymptotic lines of the net as polylines (a0-lines for axis 0),
    every ``stride``-th through line ``offset`` (see :func:`line_points`)."""
    pts = line_points(F, axis, stride, offset)
    n_lines = len(range(offset % stride, F.shape[1 - axis], stride))
    length = F.shape[axis]
    idx = np.arange(n_lines * length).reshape(n_lines, length)
    cells = np.hstack([np.full((n_lines, 1), length), idx]).ravel()
    return pv.PolyData(pts, lines=cells)


def net_lines(F: np.ndarray, stride: int = 1) -> pv.PolyData:
    """Both families of asymptotic polylines, every ``stride``-th line through line 0;
    cell data ``family`` is 0 for the a0-lines (y = const) and 1 for the b0-lines."""
    xl, yl = polylines(F, 0, stride), polylines(F, 1, stride)
    both = xl.merge(yl, merge_points=False)
    both.cell_data["family"] = np.concatenate([np.zeros(xl.n_cells, int), np.ones(yl.n_cells, int)])
    return both


def is_curve(F: np.ndarray, tol: float = 1e-9, most: int = 32) -> bool:
    """Whether the surface F (float (nx + 1, ny + 1, 3)) has no area: its tangents
    F_x, F_y parallel or zero at every vertex, |F_x x F_y| <= ``tol`` times the largest
    |F_x| |F_y| (the vacuum's stage 0 is a straight line: its quads draw nothing).
    Looked at on at most ``most`` + 1 vertices a side (each ghost of every frame asks:
    14 ms at 257^2 vertices, 0.2 ms on the sample); a curve is one on every sample."""
    F = F[:: max(1, (F.shape[0] - 1) // most), :: max(1, (F.shape[1] - 1) // most)]
    Fx, Fy = np.gradient(F, axis=0), np.gradient(F, axis=1)
    area = np.linalg.norm(np.cross(Fx, Fy), axis=-1)
    scale = np.linalg.norm(Fx, axis=-1) * np.linalg.norm(Fy, axis=-1)
    return bool(area.max() <= tol * scale.max())


def _sub(F: np.ndarray, stride, offset) -> np.ndarray:
    (kx, ky), (ox, oy) = np.broadcast_to(stride, 2), np.broadcast_to(offset, 2)
    return F[ox % kx :: kx, oy % ky :: ky]


def segment_points(F0: np.ndarray, F1: np.ndarray, stride, offset=(0, 0)) -> np.ndarray:
    a = _sub(F0, stride, offset).reshape(-1, 3)
    b = _sub(F1, stride, offset).reshape(-1, 3)
    return np.ascontiguousarray(np.stack([a, b], axis=1).reshape(-1, 3))


def segments(F0: np.ndarray, F1: np.ndarray, stride, offset=(0, 0)) -> pv.PolyData:
    """Straight segments F0[i, j] -> F1[i, j] on every stride-th vertex (Baecklund pairs):
    ``stride`` and ``offset`` (a vertex on the grid of segments, the origin's) are one
    int or one per axis."""
    pts = segment_points(F0, F1, stride, offset)
    m = len(pts) // 2
    cells = np.hstack([np.full((m, 1), 2), np.arange(2 * m).reshape(m, 2)]).ravel()
    return pv.PolyData(pts, lines=cells)
