"""The numpy geometry behind kviewer's pictures: directions on the unit sphere, a grid of
unit vectors cut finer on the sphere, the quads and broken line runs of a grid with holes,
and the part of a net filled in so far. No VTK: the views of :mod:`kviewer.scene.views`
turn these arrays into meshes, and each function here can be tested on its own.

A grid of points is float (mx, my, 3), i along x and j along y. A *cell array* is the flat
form VTK and pyvista take, ``(n, p_0, ..., p_{n-1}, n, ...)``; unless said otherwise its
indices are into the grid's points in column-major order (i fastest: point ``j mx + i``),
the order of :func:`kviewer.scene.meshes.grid_points`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "REFINE_ANGLE",
    "facing_direction",
    "fibonacci_directions",
    "drawing_score",
    "drawing_scores",
    "filled_cells",
    "graph_direction",
    "grid_faces",
    "line_runs",
    "refine_on_sphere",
    "sphere_points",
    "sphere_refinement",
]

REFINE_ANGLE = 0.08
"""Largest angle (radians) a drawn edge of the Gauss map spans: a chord of angle a sags
a^2 / 8 under the unit sphere, here 8e-4, well above the sphere drawn at radius 0.992."""


def fibonacci_directions(count: int) -> np.ndarray:
    """``count`` nearly uniform unit vectors on the upper half sphere (z >= 0): float
    (count, 3). A direction and its opposite show the same outline.

    >>> d = fibonacci_directions(100)
    >>> d.shape, bool(np.allclose(np.linalg.norm(d, axis=1), 1)), bool((d[:, 2] >= 0).all())
    ((100, 3), True, True)
    """
    i = np.arange(count) + 0.5
    z = 1.0 - i / count
    rho = np.sqrt(1.0 - z * z)
    t = math.pi * (3.0 - math.sqrt(5.0)) * i
    return np.stack([rho * np.cos(t), rho * np.sin(t), z], axis=1)


def sphere_points(n_lon: int = 48, n_lat: int = 24) -> np.ndarray:
    """Points of the unit sphere on an ``n_lon`` x ``n_lat`` latitude-longitude grid (for
    framing a picture of it): float (n_lon n_lat, 3)."""
    t, p = np.meshgrid(np.linspace(0, 2 * np.pi, n_lon), np.linspace(0, np.pi, n_lat))
    return np.stack([np.sin(p) * np.cos(t), np.sin(p) * np.sin(t), np.cos(p)], -1).reshape(-1, 3)


def grid_faces(ok: np.ndarray) -> np.ndarray:
    """The cell array of the quads (i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1) of a
    grid of vertices whose four corners are ``ok`` (bool (mx, my)).

    >>> grid_faces(np.ones((2, 2), bool)).tolist()
    [4, 0, 1, 3, 2]
    """
    mx, my = ok.shape
    q = ok[:-1, :-1] & ok[1:, :-1] & ok[1:, 1:] & ok[:-1, 1:]
    ii, jj = np.nonzero(q)
    p = jj * mx + ii
    return np.c_[np.full(len(p), 4), p, p + 1, p + 1 + mx, p + mx].ravel()


def line_runs(
    F: np.ndarray, axis: int, k: int, start: int, ok: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Every k-th line along ``axis`` (0: the x-lines j = start, start + k, ...) of a grid
    of points F (mx, my, 3), broken where ``ok`` (bool (mx, my)) is False, runs of one
    point dropped: points float (N, 3) and the cell array of polylines on them.

    >>> P, cells = line_runs(np.zeros((4, 1, 3)), 0, 1, 0, np.array([[1], [1], [0], [1]], bool))
    >>> len(P), cells.tolist()
    (2, [2, 0, 1])
    """
    P = F[:, start::k].transpose(1, 0, 2) if axis == 0 else F[start::k, :]
    good = (
        np.ones(P.shape[:2], bool)
        if ok is None
        else (ok[:, start::k].T if axis == 0 else ok[start::k, :])
    )
    padded = np.pad(good, ((0, 0), (1, 1)))
    d = np.diff(padded.astype(np.int8), axis=1)
    (r0, c0), (_, c1) = np.nonzero(d == 1), np.nonzero(d == -1)
    n = c1 - c0
    keep = n >= 2
    r0, c0, n = r0[keep], c0[keep], n[keep]
    if not len(n):
        return np.zeros((0, 3)), np.zeros(0, np.int64)
    pts = np.concatenate([P[r, c : c + m] for r, c, m in zip(r0, c0, n)])
    first = np.concatenate([[0], np.cumsum(n)[:-1]])
    cells = np.concatenate([np.r_[m, np.arange(f, f + m)] for f, m in zip(first, n)])
    return np.ascontiguousarray(pts), cells


def facing_direction(N: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The unit direction d (towards the camera) from which the largest area of a map's
    quads faces the camera: the maximum of sum area * max(0, centre . d) over 400
    directions (a Gauss map may wrap around the sphere, so its mean can point nowhere).

    N : float (mx, my, 3), the map's points (finite); faces : the cell array of its quads.
    Returns float (3,); (0, 0, 1) when there are no quads.
    """
    P = N.transpose(1, 0, 2).reshape(-1, 3)
    q = faces.reshape(-1, 5)[:, 1:]
    if not len(q):
        return np.array([0.0, 0.0, 1.0])
    q = q[:: max(1, len(q) // 4096)]  # a sample of the quads is enough to choose a view
    a, b, c, d = (P[q[:, k]] for k in range(4))
    A = 0.5 * np.linalg.norm(np.cross(c - a, d - b), axis=1)
    C = (a + b + c + d) / 4
    C = C / np.maximum(np.linalg.norm(C, axis=1, keepdims=True), 1e-12)
    cands = fibonacci_directions(200)
    cands = np.concatenate([cands, -cands])
    score = np.maximum(C @ cands.T, 0.0).T @ A
    return cands[int(np.argmax(score))]


def refine_on_sphere(N: np.ndarray, values: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Each cell of a grid of unit vectors N (mx, my, 3) cut into m x m: new points
    bilinear in the cell, put back on the unit sphere; ``values`` (mx, my) bilinear. NaN
    corners make their cells' points NaN. Returns float ((mx - 1) m + 1, (my - 1) m + 1, 3)
    and ((mx - 1) m + 1, (my - 1) m + 1); N and values themselves for m <= 1."""
    if m <= 1:
        return N, values
    mx, my = values.shape

    def split(count: int) -> tuple[np.ndarray, np.ndarray]:
        t = np.arange((count - 1) * m + 1) / m
        i = np.minimum(np.floor(t).astype(int), count - 2)
        return i, t - i

    i, f = split(mx)
    j, g = split(my)
    f, g = f[:, None], g[None, :]
    w = [(1 - f) * (1 - g), f * (1 - g), (1 - f) * g, f * g]
    corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
    R = sum(wk[..., None] * N[np.ix_(a, b)] for wk, (a, b) in zip(w, corners))
    V = sum(wk * values[np.ix_(a, b)] for wk, (a, b) in zip(w, corners))
    with np.errstate(invalid="ignore", divide="ignore"):
        R = R / np.linalg.norm(R, axis=-1, keepdims=True)
    return R, V


def sphere_refinement(N: np.ndarray, most: int, angle: float = REFINE_ANGLE) -> int:
    """How many parts m each cell of a grid of unit vectors N (mx, my, 3) needs so that no
    edge spans more than ``angle`` (see :data:`REFINE_ANGLE`), at most as many as keep
    the refined grid within ``most`` cells a side (:func:`refine_on_sphere`)."""
    cos = []
    for a, b in ((N[1:], N[:-1]), (N[:, 1:], N[:, :-1])):
        c = np.sum(a * b, axis=-1)
        cos.append(np.nanmin(c) if np.isfinite(c).any() else 1.0)
    spanned = float(np.arccos(np.clip(min(cos), -1.0, 1.0)))
    cap = max(1, most // max(1, max(N.shape[:2]) - 1))
    return int(min(cap, max(1, math.ceil(spanned / angle))))


def filled_cells(
    mask: np.ndarray, k: int, origin: tuple[int, int] = (0, 0)
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The part of a net that is there: its vertices ``mask`` (bool (mx, my)), taken in
    the order of ``F[mask]`` (row-major), the quads with all four corners among them and
    every k-th asymptotic line through ``origin`` between neighbouring vertices present.

    Returns the quads' cell array on the points ``F[mask]``, the line segments int (m, 2)
    (pairs of those points) and their family float (m,) (0: along x, 1: along y).

    >>> faces, seg, fam = filled_cells(np.array([[1, 1], [1, 0]], bool), 1)
    >>> faces.size, seg.tolist(), fam.tolist()
    (0, [[0, 2], [0, 1]], [0.0, 1.0])
    """
    mx, my = mask.shape
    index = np.full(mask.shape, -1)
    index[mask] = np.arange(int(mask.sum()))
    q = mask[:-1, :-1] & mask[1:, :-1] & mask[1:, 1:] & mask[:-1, 1:]
    ii, jj = np.nonzero(q)
    corners = np.stack(
        [index[ii, jj], index[ii + 1, jj], index[ii + 1, jj + 1], index[ii, jj + 1]], 1
    )
    faces = np.c_[np.full(len(corners), 4), corners].ravel()
    segs, fam = [], []
    ex = mask[:-1, :] & mask[1:, :]  # x-edges (i, j)-(i + 1, j) on the lines j = j0 + k m
    ex[:, (np.arange(my) - origin[1]) % k != 0] = False
    a, b = np.nonzero(ex)
    segs.append(np.stack([index[a, b], index[a + 1, b]], 1))
    fam.append(np.zeros(len(a)))
    ey = mask[:, :-1] & mask[:, 1:]
    ey[(np.arange(mx) - origin[0]) % k != 0, :] = False
    a, b = np.nonzero(ey)
    segs.append(np.stack([index[a, b], index[a, b + 1]], 1))
    fam.append(np.ones(len(a)))
    return faces, np.concatenate(segs), np.concatenate(fam)


def drawing_scores(
    points: np.ndarray, edges, faces=(), directions: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How well a graph in space reads in the parallel projection along each direction.

    ``points`` float (B, N, 3): B placements of one graph of N vertices; ``edges`` pairs
    and ``faces`` quadruples of vertex indices; ``directions`` float (D, 3) (default
    :func:`fibonacci_directions` (400)). Returns three arrays (B, D): the faces drawn
    crossed (a bow tie: two opposite sides cross), the crossings of edges that share no
    vertex, and the clearance: the least distance of a vertex from another vertex or
    from an edge not its own, relative to the drawing's size (larger reads better).
    """
    P = np.asarray(points, float)
    E = np.asarray(list(edges), int).reshape(-1, 2)
    Fc = np.asarray(list(faces), int).reshape(-1, 4)
    D = fibonacci_directions(400) if directions is None else np.asarray(directions, float)
    a = np.where(np.abs(D[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(D, a)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(D, u)
    Q = np.stack([P @ u.T, P @ v.T], axis=-1).transpose(0, 2, 1, 3)  # (B, D, N, 2)

    def side(a, b, c):
        return np.sign((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
                       - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))  # fmt: skip

    def cross(p1, p2, q1, q2):
        return (side(p1, p2, q1) * side(p1, p2, q2) < 0) & (side(q1, q2, p1) * side(q1, q2, p2) < 0)

    pe, qe = np.triu_indices(len(E), 1)
    apart = np.array([not set(E[i]) & set(E[j]) for i, j in zip(pe, qe)], bool)
    pe, qe = pe[apart], qe[apart]
    ends = Q[:, :, E]  # (B, D, M, 2, 2)
    crossings = cross(ends[:, :, pe, 0], ends[:, :, pe, 1], ends[:, :, qe, 0], ends[:, :, qe, 1])
    crossings = crossings.sum(axis=-1)
    q = Q[:, :, Fc]  # (B, D, F, 4, 2)
    bowties = (
        cross(q[..., 0, :], q[..., 1, :], q[..., 2, :], q[..., 3, :])
        | cross(q[..., 1, :], q[..., 2, :], q[..., 3, :], q[..., 0, :])
    ).sum(axis=-1)
    vi, vj = np.triu_indices(P.shape[1], 1)
    least = np.linalg.norm(Q[:, :, vi] - Q[:, :, vj], axis=-1).min(axis=-1)
    for k in range(P.shape[1]):
        own = (E == k).any(axis=1)
        if own.all():
            continue
        e0, e1 = ends[:, :, ~own, 0], ends[:, :, ~own, 1]
        ab = e1 - e0
        qk = Q[:, :, k : k + 1]
        t = ((qk - e0) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300)
        foot = e0 + np.clip(t, 0.0, 1.0)[..., None] * ab
        least = np.minimum(least, np.linalg.norm(qk - foot, axis=-1).min(axis=-1))
    size = np.ptp(Q, axis=2).max(axis=-1)
    return bowties, crossings, least / np.maximum(size, 1e-300)


def drawing_score(bowties: np.ndarray, crossings: np.ndarray, clear: np.ndarray) -> np.ndarray:
    """One number for :func:`drawing_scores` (larger reads better): the clearance, less
    0.03 a crossed face and 0.01 a crossing. Clearance comes first: an edge-on view has
    no crossings, but its corners lie on each other's edges."""
    return clear - 0.03 * bowties - 0.01 * crossings


def graph_direction(
    points: np.ndarray, edges, faces=(), directions: np.ndarray | None = None
) -> np.ndarray:
    """The direction to look at a graph in space from: the best :func:`drawing_score` of
    the candidate ``directions``. ``points`` float (N, 3); returns a unit float (3,),
    from the upper half sphere.

    A cube is best seen off its faces and its body diagonals:

    >>> P = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    >>> E = [(a, b) for a in range(8) for b in range(a + 1, 8) if abs(P[a] - P[b]).sum() == 1]
    >>> d = graph_direction(P, E)
    >>> bool(np.abs(d).max() < 0.99 and abs(np.abs(d).sum() - 3 ** 0.5) > 0.05)
    True
    """
    D = fibonacci_directions(400) if directions is None else np.asarray(directions, float)
    d = D[int(np.argmax(drawing_score(*drawing_scores(points[None], edges, faces, D))[0]))]
    d = d / np.linalg.norm(d)
    return d if d[2] >= 0 else -d
