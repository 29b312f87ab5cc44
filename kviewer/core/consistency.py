"""Three-dimensional consistency, measured: the Bianchi quadrilateral and the Baecklund
cube of discrete (and smooth) K-surfaces.

* :func:`bianchi_quadrilateral` -- two Baecklund transforms F1, F2 of one seed F and
  the fourth surface F12 reached both ways round (3D consistency, DBack).
* :func:`baecklund_cube` -- three transforms F1, F2, F3 at a vertex, the cube they span
  and F123 reached by three routes (the cube closes: 3D consistency).

Conventions and array shapes are those of :mod:`kviewer.core.instruments`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .backlund import bianchi_theta0
from .curves import CurveLike, real_number
from .geometry import drawing_score, drawing_scores, fibonacci_directions
from .grid import check_grid, check_integer
from .net import check_backlund, check_lam, solve_net

__all__ = [
    "CUBE_EDGES",
    "CUBE_FACES",
    "CUBE_NAMES",
    "BaecklundCube",
    "BianchiQuadrilateral",
    "ConsistencyCube",
    "baecklund_cube",
    "bianchi_quadrilateral",
]


@dataclass(frozen=True)
class ConsistencyCube:
    """The 3D consistency cube at a vertex: the lattice direction x (or y) and the two
    Baecklund directions.

    Its eight corners are F, F1, F2, F12 at the vertex (i, j) and at its neighbour
    (i + 1, j) (or (i, j + 1)). F12 is reached two ways round (step 1 then 2, and step 2
    then 1, as F21); the cube closes when they agree. Every Baecklund edge has the
    constant length 2 lam alpha / (alpha^2 + lam^2) of its step (DBack).

    Attributes
    ----------
    i, j : the vertex; direction : "x" or "y".
    F, F1, F2, F12, F21 : float arrays (2, 3), at the vertex and at its neighbour.
    closing : max |F12 - F21| over the two points.
    d1 : float (4,), |F1 - F| and |F12 - F2| at both points (step 1's edges).
    d2 : float (4,), |F2 - F| and |F21 - F1| at both points (step 2's edges).
    """

    i: int
    j: int
    direction: str
    F: np.ndarray
    F1: np.ndarray
    F2: np.ndarray
    F12: np.ndarray
    F21: np.ndarray
    closing: float
    d1: np.ndarray
    d2: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """The eight corners, float (8, 3): F, F1, F2, F12 at the vertex, then at its
        neighbour."""
        return np.concatenate(
            [np.stack([s[k] for s in (self.F, self.F1, self.F2, self.F12)]) for k in (0, 1)]
        )


@dataclass(frozen=True)
class BianchiQuadrilateral:
    """Four surfaces F, F1, F2, F12 of Bianchi permutability, and F12 the other way round.

    F1 = step (alpha1, theta1) of F, F2 = step (alpha2, theta2) of F; F12 = step
    (alpha2, theta12) of F1, F21 = step (alpha1, theta21) of F2, with theta12, theta21
    from :func:`kviewer.core.bianchi_theta0` unless given. Then F12 = F21 to rounding,
    for every lambda (the products of Baecklund matrices W agree, DBack).

    Attributes
    ----------
    F, F1, F2, F12, F21 : float arrays (nx + 1, ny + 1, 3) at lambda ``lam``.
    steps : ((alpha1, theta1), (alpha2, theta2)); theta12, theta21 : the closing angles.
    closing : max |F12 - F21| over the net.
    """

    F: np.ndarray
    F1: np.ndarray
    F2: np.ndarray
    F12: np.ndarray
    F21: np.ndarray
    steps: tuple[tuple[float, float], tuple[float, float]]
    theta12: float
    theta21: float
    lam: float
    closing: float

    def cube(self, i: int, j: int, direction: str = "x") -> ConsistencyCube:
        """The consistency cube at the vertex (i, j) and its neighbour in ``direction``."""
        if direction not in ("x", "y"):
            raise ValueError(f"direction must be 'x' or 'y', got {direction!r}")
        nx, ny = self.F.shape[0] - 1, self.F.shape[1] - 1
        i = check_integer(i, "i")
        j = check_integer(j, "j")
        di, dj = (1, 0) if direction == "x" else (0, 1)
        if not (0 <= i <= nx - di and 0 <= j <= ny - dj):
            raise ValueError(
                f"vertex ({i}, {j}) and its {direction}-neighbour must lie in the net "
                f"0..{nx} x 0..{ny}"
            )
        at = [(i, j), (i + di, j + dj)]
        pick = [
            np.array([S[p] for p in at]) for S in (self.F, self.F1, self.F2, self.F12, self.F21)
        ]
        F, F1, F2, F12, F21 = pick
        norm = np.linalg.norm
        d1 = np.concatenate([norm(F1 - F, axis=-1), norm(F12 - F2, axis=-1)])
        d2 = np.concatenate([norm(F2 - F, axis=-1), norm(F21 - F1, axis=-1)])
        return ConsistencyCube(
            i, j, direction, F, F1, F2, F12, F21, float(norm(F12 - F21, axis=-1).max()), d1, d2
        )


def _step(step, what: str) -> tuple[float, float]:
    """One Baecklund step (alpha, theta0), checked like a chain's."""
    try:
        return check_backlund([step], None)[0]
    except ValueError as exc:
        raise ValueError(f"{what}: {str(exc).replace('Baecklund step 1: ', '')}") from None


def bianchi_quadrilateral(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    step1: tuple[float, float],
    step2: tuple[float, float],
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
    sampling: str = "midpoint",
    theta12: float | None = None,
    theta21: float | None = None,
) -> BianchiQuadrilateral:
    """The Bianchi quadrilateral of two Baecklund steps of one discrete K-net.

    Parameters
    ----------
    a0, b0, r, n, lam, sampling : as for ``kviewer.discrete_surface``.
    step1, step2 : the steps (alpha1, theta1), (alpha2, theta2) applied to the seed.
    backlund : steps that make the seed first (default: the net of (a0, b0) itself).
    theta12, theta21 : theta(0, 0) of the second steps; default the values that close the
        quadrilateral (:func:`kviewer.core.bianchi_theta0`). Give another to see it open.

    Two nets are solved: chain [step1, (alpha2, theta12)] and [step2, (alpha1, theta21)].

    Raises
    ------
    ValueError for bad arguments, and where the quadrilateral degenerates
    (alpha1 = alpha2 with theta1 = theta2).
    """
    lam = check_lam(lam)
    seed = check_backlund(backlund, None)
    (al1, th1), (al2, th2) = _step(step1, "step1"), _step(step2, "step2")
    t12, t21 = bianchi_theta0(al1, th1, al2, th2)
    if theta12 is not None:
        t12 = real_number(theta12, "theta12")
    if theta21 is not None:
        t21 = real_number(theta21, "theta21")
    for name, t in (("theta12", t12), ("theta21", t21)):
        if not math.isfinite(t):
            raise ValueError(f"{name} must be finite, got {t!r}")
    k = len(seed)
    net12 = solve_net(a0, b0, r, n, backlund=seed + [(al1, th1), (al2, t12)], sampling=sampling)
    net21 = solve_net(a0, b0, r, n, backlund=seed + [(al2, th2), (al1, t21)], sampling=sampling)
    F, F1, F12 = net12.surfaces(lam, [k, k + 1, k + 2])
    F2, F21 = net21.surfaces(lam, [k + 1, k + 2])
    return BianchiQuadrilateral(
        F=F,
        F1=F1,
        F2=F2,
        F12=F12,
        F21=F21,
        steps=((al1, th1), (al2, th2)),
        theta12=float(t12),
        theta21=float(t21),
        lam=lam,
        closing=float(np.linalg.norm(F12 - F21, axis=-1).max()),
    )


# --- the cube of three Baecklund directions -------------------------------------------

CUBE_NAMES = ("F", "F1", "F2", "F3", "F12", "F13", "F23", "F123")
"""The corners of the Baecklund cube: the seed, its three transforms, the three surfaces
of two steps and the one of all three."""

CUBE_EDGES = tuple(
    (a, b, d)
    for d in (1, 2, 3)
    for a in CUBE_NAMES
    for b in CUBE_NAMES
    if str(d) not in a and set(b[1:]) == set(a[1:]) | {str(d)}
)
"""The twelve edges (a, b, direction): b is a transformed once more, by step ``direction``
(F -> F1, F2 -> F12, F23 -> F123, ... for direction 1), four a direction."""

CUBE_FACES = (
    ("F", "F1", "F12", "F2"),
    ("F", "F1", "F13", "F3"),
    ("F", "F2", "F23", "F3"),
    ("F1", "F12", "F123", "F13"),
    ("F2", "F12", "F123", "F23"),
    ("F3", "F13", "F123", "F23"),
)
"""The six faces, each a Bianchi quadrilateral: three at F, three at F123."""


@dataclass(frozen=True)
class BaecklundCube:
    """The cube of three Baecklund directions at one vertex: 3D consistency (DBack).

    Three Baecklund steps (alpha_k, theta_k) of one seed F give F1, F2, F3; by Bianchi
    permutability on each face at F, the surfaces F12, F13, F23 of two steps; and on each
    face at F1, F2, F3 the surface of all three. Three-dimensional consistency is that
    these three agree: F123 is one surface, whichever face (whichever order of the
    steps) it is reached by.

    Attributes
    ----------
    i, j : the vertex; steps : ((alpha1, theta1), (alpha2, theta2), (alpha3, theta3)).
    lam : the spectral parameter of the immersions.
    points : the corners at the vertex by name (:data:`CUBE_NAMES`), float (3,) each;
        F123 is the first route's.
    routes : float (3, 3), F123 reached three ways at the vertex: from F12 on the face at
        F1 (steps 1, 2, 3), from F23 on the face at F2 (2, 3, 1) and from F13 on the face
        at F3 (3, 1, 2).
    closing : the largest distance between two routes, at the vertex.
    closing_net : the same, over every vertex of the net.
    lengths : float (3,), the length 2 lam alpha_k / (alpha_k^2 + lam^2) every edge of
        direction k has (DBack).
    edge_error : max over the twelve edges of | |b - a| - lengths[direction - 1] |.
    """

    i: int
    j: int
    steps: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
    lam: float
    points: dict[str, np.ndarray]
    routes: np.ndarray
    closing: float
    closing_net: float
    lengths: np.ndarray
    edge_error: float

    def edge(self, a: str, b: str) -> np.ndarray:
        """The edge from corner ``a`` to corner ``b``: float (3,)."""
        return self.points[b] - self.points[a]


def baecklund_cube(
    a0: CurveLike,
    b0: CurveLike,
    r,
    n,
    steps: Sequence[tuple[float, float]],
    *,
    vertex: tuple[int, int] | None = None,
    lam: float = 1.0,
    sampling: str = "midpoint",
) -> BaecklundCube:
    """The cube of three Baecklund steps of the discrete K-net of (a0, b0) at a vertex.

    Parameters
    ----------
    a0, b0, r, n, lam, sampling : as for ``kviewer.discrete_surface``.
    steps : three Baecklund steps (alpha_k, theta_k) of the seed, theta_k = theta(0, 0).
    vertex : (i, j) of the net; default the vertex whose cube draws clearest (no face
        seen crossed, few edges crossing, the corners clear of each other and of the
        edges: :func:`kviewer.core.geometry.drawing_scores`).

    Three nets are solved, chains 1-2-3, 2-3-1 and 3-1-2, each step after the first with
    the angle theta(0, 0) that closes its Bianchi quadrilateral
    (:func:`kviewer.core.bianchi_theta0`): the last step of each closes one of the three
    faces at F1, F2, F3, so the three F123 are three independent routes.

    Raises
    ------
    ValueError for bad arguments, and where a face degenerates (two equal steps).
    """
    lam = check_lam(lam)
    if isinstance(steps, (str, bytes)) or len(steps) != 3:
        raise ValueError(f"the Baecklund cube needs three steps (alpha, theta0), got {steps!r}")
    (a1, t1), (a2, t2), (a3, t3) = (_step(s, f"step{k + 1}") for k, s in enumerate(steps))
    grid = check_grid(r, n)
    if vertex is not None:
        i, j = (check_integer(v, "a vertex index") for v in vertex)
        if not (0 <= i <= grid.nx and 0 <= j <= grid.ny):
            raise ValueError(f"vertex ({i}, {j}) is outside the net 0..{grid.nx} x 0..{grid.ny}")
    # the faces at F: the second steps that close them
    t12, t21 = bianchi_theta0(a1, t1, a2, t2)
    t13, t31 = bianchi_theta0(a1, t1, a3, t3)
    t23, t32 = bianchi_theta0(a2, t2, a3, t3)
    # the faces at F1, F2, F3: the third step of each route closes one of them
    t12_3 = bianchi_theta0(a2, t12, a3, t13)[0]  # at F1: F12 -> F123 (alpha3)
    t23_1 = bianchi_theta0(a3, t23, a1, t21)[0]  # at F2: F23 -> F231 (alpha1)
    t31_2 = bianchi_theta0(a1, t31, a2, t32)[0]  # at F3: F31 -> F312 (alpha2)
    chains = (
        [(a1, t1), (a2, t12), (a3, t12_3)],
        [(a2, t2), (a3, t23), (a1, t23_1)],
        [(a3, t3), (a1, t31), (a2, t31_2)],
    )
    surfaces = [
        solve_net(a0, b0, r, n, backlund=chain, sampling=sampling).surfaces(lam) for chain in chains
    ]  # each float (4, nx + 1, ny + 1, 3): F, one step, two, three
    (F, F1, F12, Fa), (_, F2, F23, Fb), (_, F3, F13, Fc) = surfaces
    ends = np.stack([Fa, Fb, Fc])
    spread = max(float(np.linalg.norm(ends[p] - ends[q], axis=-1).max()) for p, q in _PAIRS)
    if vertex is None:
        i, j = _clearest([F, F1, F2, F3, F12, F13, F23, Fa])
    at = (slice(None), i, j)
    routes = ends[at]
    points = {
        "F": F[i, j], "F1": F1[i, j], "F2": F2[i, j], "F3": F3[i, j],
        "F12": F12[i, j], "F13": F13[i, j], "F23": F23[i, j], "F123": routes[0],
    }  # fmt: skip
    alphas = np.array([a1, a2, a3])
    lengths = 2 * lam * alphas / (alphas**2 + lam**2)
    edge_error = max(
        abs(float(np.linalg.norm(points[b] - points[a])) - lengths[d - 1]) for a, b, d in CUBE_EDGES
    )
    return BaecklundCube(
        i=i,
        j=j,
        steps=((a1, t1), (a2, t2), (a3, t3)),
        lam=lam,
        points={k: v.copy() for k, v in points.items()},
        routes=routes.copy(),
        closing=max(float(np.linalg.norm(routes[p] - routes[q])) for p, q in _PAIRS),
        closing_net=spread,
        lengths=lengths,
        edge_error=float(edge_error),
    )


_PAIRS = ((0, 1), (0, 2), (1, 2))


def _clearest(corners: list[np.ndarray], most: int = 400) -> tuple[int, int]:
    """The vertex whose cube (eight corners, each float (nx + 1, ny + 1, 3)) draws
    clearest (:func:`~kviewer.core.geometry.drawing_scores`, seen from the best of 100
    directions: no crossed face, few crossing edges, the corners clear of each other and
    of the edges), among at most about ``most`` vertices spread over the net."""
    nx, ny = corners[0].shape[0] - 1, corners[0].shape[1] - 1
    k = max(1, math.ceil(math.sqrt((nx + 1) * (ny + 1) / most)))
    I, J = np.meshgrid(np.arange(0, nx + 1, k), np.arange(0, ny + 1, k), indexing="ij")
    I, J = I.ravel(), J.ravel()
    P = np.stack([C[I, J] for C in corners], axis=1)  # (B, 8, 3)
    finite = np.isfinite(P).all(axis=(1, 2))
    index = {name: n for n, name in enumerate(CUBE_NAMES)}
    edges = [(index[a], index[b]) for a, b, _ in CUBE_EDGES]
    faces = [[index[c] for c in f] for f in CUBE_FACES]
    bowties, crossings, clear = drawing_scores(
        np.where(finite[:, None, None], P, 0.0), edges, faces, fibonacci_directions(100)
    )
    score = drawing_score(bowties, crossings, clear).max(axis=1)
    score[~finite] = -np.inf
    best = int(np.argmax(score))
    return int(I[best]), int(J[best])
