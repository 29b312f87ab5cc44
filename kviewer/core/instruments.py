"""Instruments for teaching: the Gauss map, a vertex inspector and the singular set of
discrete (and smooth) K-surfaces.

Everything here is measured on the arrays the solvers return, so that a lecture can show
that the theory holds on the screen:

* :func:`gauss_map` -- the unit normal at every vertex: the normal of the plane of the
  vertex star (discrete), or the frame's normal Psi^-1 (-i sigma_3) Psi (smooth).
* :func:`vertex_star` -- what the inspector shows at one vertex: phi, the four edges,
  their lengths and angles, how planar the star is, the normal, and for the squares
  around it the residuals of Hirota's equation (dABeqnHirota) and of the discrete zero
  curvature condition (dZCC) with the matrices discrU, discrV.
* :func:`singular_squares`, :func:`zero_contours`, :func:`singular_set` -- where the
  surface folds (sin phi = 0: the asymptotic lines are tangent, a cuspidal edge), in the
  parameter plane and on the surface.

The Bianchi quadrilateral and the Baecklund cube (3D consistency) are in
:mod:`kviewer.core.consistency`.

Conventions (checked by tests/core/test_instruments.py). A point of R^3 is the su(2)
matrix X = -i (x . sigma), as in the Sym formula (discrSym, contSym); so e3 is
-i sigma_3, and the normal of the frame Psi (discFrame, Frame) is

    N = Psi^-1 (-i sigma_3) Psi = (-2 Re(p q), -2 Im(p q), |p|^2 - |q|^2)

for Psi = [[p, -conj q], [q, conj p]] (the kernels' first-column storage). With this N
the asymptotic directions turn *clockwise* by phi: F_x x F_y = -sin(phi) N for the smooth
surface, and for the discrete one every pair of consecutive edges e_k, e_(k+1) of a
vertex star (order +x, +y, -x, -y) has

    (e_k x e_(k+1)) . N = -|e_k| |e_(k+1)| sin((phi_k + phi_(k+1)) / 2),

phi_k being phi at the far end of e_k (the paper's angle formulas after discrSym, with a
sign). The discrete Gauss map therefore needs no orientation by hand: see
:func:`star_normals`.

Arrays are read for their shapes: F is (nx + 1, ny + 1, 3) and phi (nx + 1, ny + 1),
nx and ny need not be equal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import contourpy
import numpy as np

from .curves import CurveLike
from .grid import check_grid, check_integer
from .net import SAMPLINGS, KNet, check_backlund, check_lam, solve_net
from .smooth import solve_smooth

__all__ = [
    "SingularSet",
    "Square",
    "SquareResiduals",
    "VertexStar",
    "frame_normals",
    "gauss_map",
    "singular_set",
    "singular_squares",
    "square_residuals",
    "star_normals",
    "surface_curve",
    "vertex_star",
    "zero_contours",
]

_DEGENERATE_SIN = 1e-8
"""A vertex star whose four half-sum sines are all below this spans no plane (its points
lie on a line, as on the vacuum seed): its normal is NaN."""

_BAND = 256  # rows of vertices per band in star_normals: temporaries stay O(256 ny)


# --- the Gauss map ---------------------------------------------------------------------


def frame_normals(psi: np.ndarray) -> np.ndarray:
    """The frame's normal N = Psi^-1 (-i sigma_3) Psi, read in R^3 like the Sym formula.

    Parameters
    ----------
    psi : complex array (..., 2) or (..., 4): the first column (p, q) of each SU(2) frame
        Psi = [[p, -conj q], [q, conj p]] (the kernels' storage; more entries, such as
        the lambda-derivatives, are ignored).

    Returns
    -------
    float array (..., 3) of unit vectors (-2 Re(p q), -2 Im(p q), |p|^2 - |q|^2); at
    Psi = 1 (the base point of the seed) this is e3.
    """
    psi = np.asarray(psi)
    if psi.ndim < 1 or psi.shape[-1] < 2:
        raise ValueError(
            f"psi must have the frame's first column on its last axis, got {psi.shape}"
        )
    p, q = psi[..., 0], psi[..., 1]
    pq = p * q
    N = np.stack([-2.0 * pq.real, -2.0 * pq.imag, np.abs(p) ** 2 - np.abs(q) ** 2], axis=-1)
    return N / np.linalg.norm(N, axis=-1, keepdims=True)


def _check_vertex_arrays(F: np.ndarray, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    F = np.asarray(F, dtype=float)
    phi = np.asarray(phi, dtype=float)
    if F.ndim != 3 or F.shape[2] != 3 or F.shape[0] < 2 or F.shape[1] < 2:
        raise ValueError(f"F must be an array (nx + 1, ny + 1, 3) with nx, ny >= 1, got {F.shape}")
    if phi.shape != F.shape[:2]:
        raise ValueError(f"phi must have the shape {F.shape[:2]} of F's vertices, got {phi.shape}")
    return F, phi


def star_normals(F: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The discrete Gauss map: the unit normal of every vertex star's plane.

    A discrete K-surface is an asymptotic net: the five points F, F(i +- 1, j),
    F(i, j +- 1) of every vertex star lie in one plane (the paper, after discrSym). Its
    normal is the cross product of the star's two diagonals,
    (F(i+1, j) - F(i-1, j)) x (F(i, j+1) - F(i, j-1)) = sum_k e_k x e_(k+1), with the
    edges e_k in the order +x, +y, -x, -y. Near the singular curves the four terms of that
    sum cancel (each is -|e_k||e_(k+1)| sin((phi_k + phi_(k+1))/2) N), so each term is
    weighted with minus its sine:

        N ~ -sum_k sin((phi_k + phi_(k+1)) / 2) (e_k x e_(k+1)),

    a sum of non-negative multiples of N. This orients N like the frame's normal
    Psi^-1 (-i sigma_3) Psi (so it converges to the smooth normal, across the singular
    curves too) and fails only where the star lies on a line (then NaN). Boundary and
    corner vertices use the pairs of edges they have.

    Parameters
    ----------
    F : float array (nx + 1, ny + 1, 3), the net (any lambda, any Baecklund stage).
    phi : float array (nx + 1, ny + 1), the angle phi of the same net and stage.

    Returns
    -------
    float array (nx + 1, ny + 1, 3) of unit vectors (NaN rows where the star spans no plane).
    """
    F, phi = _check_vertex_arrays(F, phi)
    nx1, ny1 = phi.shape
    # padded by repetition: a missing neighbour gives the edge 0, so its terms vanish
    Fp = np.ascontiguousarray(np.pad(F, ((1, 1), (1, 1), (0, 0)), mode="edge").transpose(2, 0, 1))
    pp = np.pad(phi, 1, mode="edge")
    out = np.empty_like(F)
    shifts = ((1, 0), (0, 1), (-1, 0), (0, -1))  # +x, +y, -x, -y
    for i0 in range(0, nx1, _BAND):
        i1 = min(i0 + _BAND, nx1)
        centre = Fp[:, i0 + 1 : i1 + 1, 1:-1]
        window = [
            (slice(i0 + 1 + di, i1 + 1 + di), slice(1 + dj, ny1 + 1 + dj)) for di, dj in shifts
        ]
        edges = [Fp[(slice(None),) + w] - centre for w in window]
        ends = [pp[w] for w in window]
        has = [np.any(e != 0, axis=0) for e in edges]
        # the normal does not depend on the star's size: scaled to about 1, the products
        # of a tiny star's edges (r = 1e-300) do not underflow to 0 (a NaN normal)
        size = np.max([np.abs(e).max(axis=0) for e in edges], axis=0)
        size[size == 0] = 1.0
        edges = [e / size for e in edges]
        acc = np.zeros_like(centre)
        big = np.zeros(centre.shape[1:])
        for k in range(4):
            (ux, uy, uz), (vx, vy, vz) = edges[k], edges[(k + 1) % 4]
            s = np.sin(0.5 * (ends[k] + ends[(k + 1) % 4]))
            acc[0] -= s * (uy * vz - uz * vy)
            acc[1] -= s * (uz * vx - ux * vz)
            acc[2] -= s * (ux * vy - uy * vx)
            big = np.maximum(big, np.where(has[k] & has[(k + 1) % 4], np.abs(s), 0.0))
        with np.errstate(invalid="ignore", divide="ignore"):
            N = acc / np.sqrt(acc[0] ** 2 + acc[1] ** 2 + acc[2] ** 2)
        N[:, big < _DEGENERATE_SIN] = np.nan
        out[i0:i1] = N.transpose(1, 2, 0)
    return out


def gauss_map(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
    sampling: str = "midpoint",
    smooth: bool = False,
) -> np.ndarray:
    """The Gauss map (unit normals) of the surface of ``discrete_surface`` or
    ``smooth_surface`` with the same arguments, at the same vertices.

    Discrete (default): the normal of each vertex star's plane (:func:`star_normals`).
    Smooth (``smooth=True``): the normal of the smooth frame, N = Phi^-1 (-i sigma_3) Phi
    (Frame), at the same vertices (interpolated like ``smooth_surface``). Both are
    oriented alike, so that the discrete map converges to the smooth one (at O(eps^2)
    with midpoint sampling, O(eps) with vertex sampling), and neither flips across the
    singular curves sin phi = 0, where
    F_x x F_y = -sin(phi) N changes sign.

    Parameters are those of ``kviewer.discrete_surface``: the domain ``r`` (R, (Rx, Ry) or
    a box ((x0, x1), (y0, y1)) around the origin), ``n`` (an int or (nx, ny)), ``lam``,
    ``backlund``, ``sampling`` (checked, but without effect on the smooth map). The
    normals belong to the last surface of the chain.

    Returns
    -------
    float64 array (nx + 1, ny + 1, 3) of unit vectors, entry [i, j] at the vertex (i, j)
    of ``discrete_surface``. A discrete vertex star that spans no
    plane (all its points on a line, as on the vacuum seed a0 = b0 = 0) has NaN.

    Raises
    ------
    ValueError for the same arguments as ``discrete_surface`` / ``smooth_surface``.
    """
    lam, grid, solved = _solve(a0, b0, r, n, lam, backlund, sampling, smooth)
    if smooth:
        (psi,) = solved.frames(lam, [solved.stages - 1])
        N = solved.on_grid(frame_normals(psi), (grid.nx, grid.ny))
        return N / np.linalg.norm(N, axis=-1, keepdims=True)
    return star_normals(solved.surface(lam), solved.phi(solved.stages - 1))


def _solve(a0, b0, r, n, lam, backlund, sampling, smooth):
    """The checks of ``discrete_surface`` / ``smooth_surface`` and the solve: (lam, the
    lattice, the KNet or, with ``smooth``, the SmoothSolution)."""
    lam = check_lam(lam)
    chain = check_backlund(backlund, None)  # a generator is read once, here
    if not isinstance(smooth, (bool, np.bool_)):
        raise ValueError(f"smooth must be True or False, got {smooth!r}")
    if not smooth:
        net = solve_net(a0, b0, r, n, backlund=chain, sampling=sampling)
        return lam, net.grid, net
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {sampling!r}")
    grid = check_grid(r, n, bytes_per_vertex=48)
    return lam, grid, solve_smooth(a0, b0, grid.box.spec(), backlund=chain, lam_range=(lam,))


# --- the vertex inspector --------------------------------------------------------------


def _net_stage(net: KNet, stage: int) -> int:
    stage = check_integer(stage, "stage")
    R = len(net.chain)
    s = stage if stage >= 0 else R + 1 + stage
    if not 0 <= s <= R:
        raise ValueError(f"stage {stage} is out of range 0..{R} (or -{R + 1}..-1)")
    return s


@dataclass(frozen=True)
class SquareResiduals:
    """Residuals of the equations of the net on a block of squares.

    Square (i, j) has the corners (i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1); with
    A = exp(i eps a/2) on its bottom edge, A2 on its top edge, B = exp(i b) on its left
    edge and B1 on its right edge:

    * ``hirota`` = |A2 - A - q (B1 - conj B)|, q = eps^2/4: Hirota's equation
      (dABeqnHirota, in the form exp(i eps a2/2) - exp(i eps a/2) = q (e^{i b1} - e^{-i b}));
    * ``hirota_b`` = |B1 - B A A2|: its second half, b1 - b = eps (a + a2)/2 (dAB);
    * ``zero_curvature`` = ||V(b1) U(a) - U(a2) V(b)|| (Frobenius norm) with the Lax
      matrices discrU, discrV at lambda: the discrete zero curvature condition dZCC, the
      compatibility of the frame equations discFrame around the square.

    All three are rounding noise (~1e-15) on a solved net, of any Baecklund stage.

    Attributes
    ----------
    i0, j0 : the lower-left square of the block.
    hirota, hirota_b, zero_curvature : float arrays (mx, my) for squares (i0 + k, j0 + l).
    """

    i0: int
    j0: int
    hirota: np.ndarray
    hirota_b: np.ndarray
    zero_curvature: np.ndarray


def _lax(A: np.ndarray, B: np.ndarray, eps_x: float, eps_y: float, lam: float):
    """discrU(a; lam) and discrV(b; lam) as 2x2 complex matrices, from A = exp(i eps a/2)
    and B = exp(i b): arrays (..., 2, 2)."""
    cu = (1 + eps_x**2 * lam**2 / 4) ** -0.5
    cv = (1 + eps_y**2 / lam**2 / 4) ** -0.5
    U = np.empty(A.shape + (2, 2), complex)
    U[..., 0, 0], U[..., 1, 1] = A, A.conj()
    U[..., 0, 1] = U[..., 1, 0] = -0.5j * eps_x * lam
    V = np.empty(B.shape + (2, 2), complex)
    V[..., 0, 0] = V[..., 1, 1] = 1
    V[..., 0, 1], V[..., 1, 0] = 0.5j * eps_y / lam * B, 0.5j * eps_y / lam * B.conj()
    return cu * U, cv * V


def square_residuals(
    net: KNet,
    *,
    lam: float = 1.0,
    stage: int = -1,
    squares: tuple[int, int, int, int] | None = None,
) -> SquareResiduals:
    """Hirota and zero-curvature residuals (see :class:`SquareResiduals`) of squares.

    Parameters
    ----------
    net : a solved net (:func:`kviewer.core.solve_net`).
    lam : spectral parameter of the Lax matrices (the Hirota residuals do not depend on it).
    stage : 0 = the seed, k = after k Baecklund steps, -1 = the last. A stage's fields
        come from the seed's by dBTfin: A~ = A T(i+1, j) conj T(i, j),
        B~ = B T(i, j) T(i, j+1), T = exp(i theta).
    squares : (i0, i1, j0, j1): the squares i0 <= i < i1, j0 <= j < j1 (default all).

    Returns
    -------
    :class:`SquareResiduals` with arrays (i1 - i0, j1 - j0).
    """
    lam = check_lam(lam)
    stage = _net_stage(net, stage)
    nx, ny = net.A.shape[0], net.B.shape[1]
    if squares is None:
        squares = (0, nx, 0, ny)
    if not isinstance(squares, (tuple, list)) or len(squares) != 4:
        raise ValueError(f"squares must be a tuple (i0, i1, j0, j1), got {squares!r}")
    i0, i1, j0, j1 = (check_integer(v, "a square index") for v in squares)
    if not (0 <= i0 < i1 <= nx and 0 <= j0 < j1 <= ny):
        raise ValueError(
            f"squares ({i0}, {i1}, {j0}, {j1}) must satisfy 0 <= i0 < i1 <= {nx} "
            f"and 0 <= j0 < j1 <= {ny}"
        )
    A = net.A[i0:i1, j0 : j1 + 1].copy()
    B = net.B[i0 : i1 + 1, j0:j1].copy()
    for k in range(stage):  # dBTfin
        T = net.T[k, i0 : i1 + 1, j0 : j1 + 1]
        A *= T[1:, :] * T[:-1, :].conj()
        B *= T[:, :-1] * T[:, 1:]
    eps_x, eps_y = net.grid.eps
    q = eps_x * eps_y / 4
    Ab, At, Bl, Br = A[:, :-1], A[:, 1:], B[:-1, :], B[1:, :]
    hirota = np.abs(At - Ab - q * (Br - Bl.conj()))
    hirota_b = np.abs(Br - Bl * Ab * At)
    U, V = _lax(A, B, eps_x, eps_y, lam)
    zc = V[1:, :] @ U[:, :-1] - U[:, 1:] @ V[:-1, :]
    return SquareResiduals(i0, j0, hirota, hirota_b, np.linalg.norm(zc, axis=(-2, -1)))


@dataclass(frozen=True)
class Square:
    """The residuals of one square (i, j) (see :class:`SquareResiduals`)."""

    i: int
    j: int
    hirota: float
    hirota_b: float
    zero_curvature: float


@dataclass(frozen=True)
class VertexStar:
    """What the inspector shows at the vertex (i, j) of a discrete K-net.

    Edges are listed in the order +x, +y, -x, -y (counter-clockwise in the parameter
    plane): ``edges[k] = F(neighbour k) - F(i, j)``, None where the vertex is on the
    boundary and that neighbour does not exist.

    Attributes
    ----------
    i, j : the vertex; point : float (3,), F(i, j); phi : the angle phi there.
    edges : four float arrays (3,) or None; lengths : four floats or None. All edges of a
        K-net at lambda have one length along x, eps_x lam / (1 + eps_x^2 lam^2 / 4), and
        one along y, (eps_y / lam) / (1 + eps_y^2 / (4 lam^2)) (discrU, discrV; at
        lambda = 1 on a square lattice both are eps l, l = (1 + eps^2/4)^-1: a discrete
        Chebyshev net).
    angles : four floats in [0, pi] or None, the angle between edges k and k + 1
        (+x/+y, +y/-x, -x/-y, -y/+x).
    angles_phi : the same angles as the paper predicts them from phi (after discrSym):
        (phi_0 + phi_1)/2, pi - (phi_1 + phi_2)/2, (phi_2 + phi_3)/2, pi - (phi_3 + phi_0)/2,
        phi_k at the end of edge k, folded into [0, pi].
    planarity : the largest distance of the star's points from their best plane, divided
        by the mean edge length (rounding noise for a K-net: the star is planar).
    normal : float (3,), the star plane's unit normal as in :func:`star_normals`.
    squares : the squares with a corner at (i, j) and their residuals (needs the net).
    """

    i: int
    j: int
    point: np.ndarray
    phi: float
    edges: tuple[np.ndarray | None, ...]
    lengths: tuple[float | None, ...]
    angles: tuple[float | None, ...]
    angles_phi: tuple[float | None, ...]
    planarity: float
    normal: np.ndarray
    squares: tuple[Square, ...] = ()


def vertex_star(
    F: np.ndarray,
    phi: np.ndarray,
    i: int,
    j: int,
    *,
    net: KNet | None = None,
    lam: float = 1.0,
    stage: int = -1,
) -> VertexStar:
    """The inspector's numbers at the vertex (i, j): see :class:`VertexStar`.

    Parameters
    ----------
    F : float array (nx + 1, ny + 1, 3), the net F^eps (discrSym) at lambda ``lam``.
    phi : float array (nx + 1, ny + 1), phi of the same net and stage (KNet.phi).
    i, j : the vertex, 0 <= i <= nx, 0 <= j <= ny.
    net : the solved net F came from; with it the squares around the vertex get their
        Hirota and zero-curvature residuals (:func:`square_residuals`), at ``lam`` and
        ``stage``, which must be those F was evaluated at.

    Costs O(1): only the 3 x 3 vertices around (i, j) are read.
    """
    F = np.asarray(F)
    phi = np.asarray(phi)
    if F.ndim != 3 or F.shape[2] != 3 or phi.shape != F.shape[:2]:
        raise ValueError(
            f"F must be (nx + 1, ny + 1, 3) and phi (nx + 1, ny + 1), got {F.shape} and {phi.shape}"
        )
    nx, ny = F.shape[0] - 1, F.shape[1] - 1
    i = check_integer(i, "i")
    j = check_integer(j, "j")
    if not (0 <= i <= nx and 0 <= j <= ny):
        raise ValueError(f"vertex ({i}, {j}) is outside the net 0..{nx} x 0..{ny}")
    if net is not None and (net.A.shape[0], net.B.shape[1]) != (nx, ny):
        raise ValueError(
            f"the net has {net.A.shape[0]} x {net.B.shape[1]} squares, F has {nx} x {ny}"
        )
    # the 3 x 3 window around (i, j), clipped to the net
    wi0, wi1, wj0, wj1 = max(i - 1, 0), min(i + 2, nx + 1), max(j - 1, 0), min(j + 2, ny + 1)
    Fw = np.asarray(F[wi0:wi1, wj0:wj1], dtype=float)
    pw = np.asarray(phi[wi0:wi1, wj0:wj1], dtype=float)
    ci, cj = i - wi0, j - wj0
    centre = Fw[ci, cj]
    edges: list[np.ndarray | None] = []
    ends: list[float | None] = []
    for di, dj in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        a, b = ci + di, cj + dj
        if 0 <= a < Fw.shape[0] and 0 <= b < Fw.shape[1]:
            edges.append(Fw[a, b] - centre)
            ends.append(float(pw[a, b]))
        else:
            edges.append(None)
            ends.append(None)
    lengths = tuple(None if e is None else float(np.linalg.norm(e)) for e in edges)
    angles: list[float | None] = []
    angles_phi: list[float | None] = []
    for k in range(4):
        e, f = edges[k], edges[(k + 1) % 4]
        if e is None or f is None:
            angles.append(None)
            angles_phi.append(None)
            continue
        c = float(np.dot(e, f) / (np.linalg.norm(e) * np.linalg.norm(f)))
        angles.append(math.acos(min(1.0, max(-1.0, c))))
        half = 0.5 * (ends[k] + ends[(k + 1) % 4])
        predicted = half if k % 2 == 0 else math.pi - half
        angles_phi.append(math.acos(math.cos(predicted)))  # folded into [0, pi]
    pts = np.array([centre] + [centre + e for e in edges if e is not None])
    sv = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=True)
    normal_fit = sv[2][-1]
    dist = np.abs((pts - pts.mean(axis=0)) @ normal_fit).max()
    mean_len = float(np.mean([v for v in lengths if v is not None]))
    planarity = float(dist / mean_len) if mean_len > 0 else math.nan
    normal = star_normals(Fw, pw)[ci, cj]
    squares: tuple[Square, ...] = ()
    if net is not None:
        si0, si1, sj0, sj1 = max(i - 1, 0), min(i + 1, nx), max(j - 1, 0), min(j + 1, ny)
        res = square_residuals(net, lam=lam, stage=stage, squares=(si0, si1, sj0, sj1))
        squares = tuple(
            Square(
                si0 + a,
                sj0 + b,
                float(res.hirota[a, b]),
                float(res.hirota_b[a, b]),
                float(res.zero_curvature[a, b]),
            )
            for a in range(si1 - si0)
            for b in range(sj1 - sj0)
        )
    return VertexStar(
        i=i,
        j=j,
        point=centre.copy(),
        phi=float(pw[ci, cj]),
        edges=tuple(edges),
        lengths=lengths,
        angles=tuple(angles),
        angles_phi=tuple(angles_phi),
        planarity=planarity,
        normal=normal,
        squares=squares,
    )


# --- the singular set ------------------------------------------------------------------


def singular_squares(phi: np.ndarray) -> np.ndarray:
    """The squares of the net where the surface folds: sin phi changes sign.

    phi is the angle between the asymptotic lines; where sin phi = 0 they are tangent and
    the surface has a cuspidal edge (F_x x F_y = -sin(phi) N vanishes). A square is
    marked when sin phi at its four corners is not of one strict sign (a corner with
    sin phi = 0 exactly counts as a change).

    Parameters
    ----------
    phi : float array (nx + 1, ny + 1) on the vertices.

    Returns
    -------
    bool array (nx, ny); entry (i, j) is the square with lower-left corner (i, j).
    """
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 2 or phi.shape[0] < 2 or phi.shape[1] < 2:
        raise ValueError(f"phi must be an array (nx + 1, ny + 1) with nx, ny >= 1, got {phi.shape}")
    s = np.sin(phi)
    corners = np.stack([s[:-1, :-1], s[1:, :-1], s[1:, 1:], s[:-1, 1:]])
    return (corners.min(axis=0) <= 0) & (corners.max(axis=0) >= 0)


def _check_axes(shape: tuple[int, int], x, y) -> tuple[np.ndarray, np.ndarray]:
    x = np.arange(shape[0], dtype=float) if x is None else np.asarray(x, dtype=float)
    y = np.arange(shape[1], dtype=float) if y is None else np.asarray(y, dtype=float)
    if x.shape != (shape[0],) or y.shape != (shape[1],):
        raise ValueError(
            f"x and y must hold {shape[0]} and {shape[1]} coordinates, got {x.shape} and {y.shape}"
        )
    if not (np.all(np.diff(x) > 0) and np.all(np.diff(y) > 0)):
        raise ValueError("x and y must be increasing")
    return x, y


def zero_contours(
    values: np.ndarray, x: np.ndarray | None = None, y: np.ndarray | None = None
) -> list[np.ndarray]:
    """The curves values = 0 of a function on a grid (marching squares, by contourpy).

    Each edge of the grid whose two ends have opposite signs holds one point of the
    curve, by linear interpolation; a saddle cell (signs + - + -) is resolved by the mean
    of its corners. Cells with a NaN corner are left out.

    Parameters
    ----------
    values : float array (nx + 1, ny + 1), e.g. sin phi.
    x, y : increasing coordinates of the grid lines, arrays (nx + 1,), (ny + 1,)
        (default: the indices 0..nx, 0..ny).

    Returns
    -------
    list of float arrays (m, 2) of points (x, y); a closed curve repeats its first point.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[0] < 2 or v.shape[1] < 2:
        raise ValueError(
            f"values must be an array (nx + 1, ny + 1) with nx, ny >= 1, got {v.shape}"
        )
    x, y = _check_axes(v.shape, x, y)
    # contourpy's z is indexed (row y, column x); masked corners leave their cells out
    z = np.ma.masked_invalid(v.T)
    gen = contourpy.contour_generator(
        x, y, z, name="serial", corner_mask=False, line_type=contourpy.LineType.Separate
    )
    return [np.asarray(c, dtype=float) for c in gen.lines(0.0)]


def surface_curve(F: np.ndarray, x: np.ndarray, y: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The image on the surface of a curve in the parameter plane, by bilinear
    interpolation of F inside each square.

    Parameters
    ----------
    F : float array (nx + 1, ny + 1, 3); x, y : increasing grid coordinates (nx + 1,),
        (ny + 1,); points : float array (m, 2) of (x, y) inside the grid.

    Returns
    -------
    float array (m, 3).
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 3 or F.shape[2] != 3 or F.shape[0] < 2 or F.shape[1] < 2:
        raise ValueError(f"F must be an array (nx + 1, ny + 1, 3), got {F.shape}")
    x, y = _check_axes(F.shape[:2], x, y)
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2:
        raise ValueError(f"points must be an array (m, 2), got {P.shape}")
    tol = 1e-9 * max(x[-1] - x[0], y[-1] - y[0])
    if np.any((P[:, 0] < x[0] - tol) | (P[:, 0] > x[-1] + tol)) or np.any(
        (P[:, 1] < y[0] - tol) | (P[:, 1] > y[-1] + tol)
    ):
        raise ValueError("points must lie inside the grid")
    i = np.clip(np.searchsorted(x, P[:, 0], side="right") - 1, 0, len(x) - 2)
    j = np.clip(np.searchsorted(y, P[:, 1], side="right") - 1, 0, len(y) - 2)
    u = ((P[:, 0] - x[i]) / (x[i + 1] - x[i]))[:, None]
    w = ((P[:, 1] - y[j]) / (y[j + 1] - y[j]))[:, None]
    return (
        (1 - u) * (1 - w) * F[i, j]
        + u * (1 - w) * F[i + 1, j]
        + u * w * F[i + 1, j + 1]
        + (1 - u) * w * F[i, j + 1]
    )


@dataclass(frozen=True)
class SingularSet:
    """The singular set sin phi = 0 of one surface (see :func:`singular_set`).

    Attributes
    ----------
    x, y : vertex coordinates, arrays (nx + 1,), (ny + 1,); phi : float (nx + 1, ny + 1);
    squares : bool (nx, ny), :func:`singular_squares` of phi;
    curves : list of float arrays (m, 2), the curves sin phi = 0 in the parameter plane;
    images : list of float arrays (m, 3), the same curves on the surface.
    """

    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    squares: np.ndarray
    curves: list[np.ndarray]
    images: list[np.ndarray]


def singular_set(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
    sampling: str = "midpoint",
    smooth: bool = False,
) -> SingularSet:
    """Where the surface of ``discrete_surface`` (or ``smooth_surface`` with
    ``smooth=True``) of the same arguments folds: the curves sin phi = 0.

    phi is the discrete phi of the net (KNet.phi), or the smooth phi (b = phi, contABeqn)
    at the same vertices ((i - i0) eps_x, (j - j0) eps_y); the curves are
    :func:`zero_contours` of sin phi on the vertex grid, their images
    :func:`surface_curve` of the surface (the cuspidal edges). The squares are
    :func:`singular_squares` of phi. Last surface of the chain.
    """
    lam, grid, solved = _solve(a0, b0, r, n, lam, backlund, sampling, smooth)
    if smooth:
        phi = solved.on_grid(solved.b[-1], (grid.nx, grid.ny))
        F = solved.surface((grid.nx, grid.ny), lam)
    else:
        phi, F = solved.phi(solved.stages - 1), solved.surface(lam)
    x, y = grid.xs, grid.ys
    curves = zero_contours(np.sin(phi), x, y)
    return SingularSet(
        x=x,
        y=y,
        phi=phi,
        squares=singular_squares(phi),
        curves=curves,
        images=[surface_curve(F, x, y, c) for c in curves],
    )
