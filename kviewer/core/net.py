"""The discrete K-net: Hirota's equation, its Lax frame, Sym formula and Baecklund chains.

Layout on the grid of (n + 1) x (n + 1) vertices (x, y) = (i eps, j eps), eps = r / n:

* ``a[i, j]`` lives on the horizontal edge (i, j) -> (i + 1, j): array (n, n + 1);
* ``b[i, j]`` lives on the vertical edge (i, j) -> (i, j + 1): array (n + 1, n);
* ``theta[k, i, j]`` (Baecklund angle of step k) and ``phi[i, j]`` live on vertices.

:func:`solve_net` solves the lambda-independent part (Hirota + Baecklund angles) once;
:meth:`KNet.surfaces` then evaluates the frame (discrU, discrV, discFrame) with its exact
lambda-derivative and the Sym formula (discrSym) for any real lambda > 0, which is what
the associated-family animation needs. :func:`iter_surface_rows` does the same in bands
of rows, for grids too large to hold (the convergence study).
"""

from __future__ import annotations

import itertools
import math
import numbers
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from . import _kernels as K
from .curves import Curve, CurveLike, _short, as_curve, check_curve, real_number

__all__ = [
    "LAMBDA_RANGE",
    "MAX_CHAIN",
    "MAX_N",
    "NET_MEMORY_FRACTION",
    "SAMPLINGS",
    "KNet",
    "check_backlund",
    "check_goursat",
    "check_grid",
    "check_integer",
    "check_lam",
    "check_memory",
    "iter_surface_rows",
    "sample_goursat",
    "sample_points",
    "solve_net",
]

SAMPLINGS = ("vertex", "midpoint")
BacklundChain = Sequence[tuple[float, float]]

MAX_N = 2**16
"""Most cells a side. A net of 65536^2 vertices takes about two minutes even streamed
(:func:`iter_surface_rows`, some 25 ns a vertex); beyond it a request is a typo, and
``n = 10**400`` must be refused before any float conversion overflows."""

NET_MEMORY_FRACTION = 0.8
"""A net held in memory may take at most this fraction of the memory free now: the arrays
are allocated at once, and a request beyond it would swap or be killed."""

MAX_CHAIN = 20
"""Most Baecklund steps. Each step costs as much as the seed net and moves the surface by
less than 1, so twenty steps already show everything a chain shows; a chain read from a
file is cut off here rather than run for minutes."""

LAMBDA_RANGE = (1e-6, 1e6)
"""The spectral parameter lambda must lie in this range. F_lambda shrinks like lambda
(or 1 / lambda): at 1e-6 the surface is 1e-6 across, and near 1e-154 the frame's
entries overflow and the net turns NaN. (The family animation uses [1e-3, 1e3].)"""


def _available_bytes() -> int:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")


def check_memory(need: float, what: str, hint: str) -> None:
    """ValueError if ``need`` bytes exceed :data:`NET_MEMORY_FRACTION` of the free memory."""
    free = _available_bytes()
    if need > NET_MEMORY_FRACTION * free:
        raise ValueError(
            f"{what} needs about {need / 2**30:.3g} GiB, more than the "
            f"{NET_MEMORY_FRACTION * free / 2**30:.3g} GiB allowed "
            f"({NET_MEMORY_FRACTION:.0%} of the {free / 2**30:.1f} GiB free); {hint}"
        )


def check_integer(value, what: str) -> int:
    """``value`` as an int if it is an integer (an int, or a float with an integer value;
    not a bool); ValueError otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{what} must be an integer, got {_short(value)}")
    if isinstance(value, numbers.Integral):
        return int(value)
    v = float(value)
    if not (math.isfinite(v) and v.is_integer()):
        raise ValueError(f"{what} must be an integer, got {_short(value)}")
    return int(v)


def check_grid(r: float, n: int, *, bytes_per_vertex: float = 0.0) -> float:
    """Validate the domain [0, r]^2 with n cells a side and return eps = r / n.

    Raises ValueError for n < 1 or n > :data:`MAX_N`, r <= 0, eps >= 2 (Hirota's equation
    needs eps^2/4 < 1), and for a grid whose arrays (``bytes_per_vertex`` each vertex)
    exceed :data:`NET_MEMORY_FRACTION` of the free memory.
    """
    n = check_integer(n, "n")
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    if n > MAX_N:
        raise ValueError(f"n = {_short(n)} is too large (at most {MAX_N})")
    r = real_number(r, "r")
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"r must be positive and finite, got {r!r}")
    eps = r / n
    if eps >= 2.0:
        raise ValueError(f"eps = r/n = {eps:g} must be below 2 (Hirota needs eps^2/4 < 1)")
    if bytes_per_vertex * (n + 1) ** 2 > 2**26:  # below 64 MiB, not worth reading meminfo
        check_memory(
            bytes_per_vertex * (n + 1) ** 2,
            f"a grid of {n + 1} x {n + 1} vertices",
            "use a smaller n (the convergence study streams large grids)",
        )
    return eps


def check_lam(lam: float) -> float:
    """lambda as a float if it lies in :data:`LAMBDA_RANGE`; ValueError otherwise."""
    lam = real_number(lam, "lambda")
    lo, hi = LAMBDA_RANGE
    if not (math.isfinite(lam) and lam > 0):
        raise ValueError(f"lambda must be positive and finite, got {lam!r}")
    if not lo <= lam <= hi:
        raise ValueError(f"lambda = {lam:g} is outside [{lo:g}, {hi:g}]")
    return lam


def check_backlund(backlund: BacklundChain, eps: float | None) -> list[tuple[float, float]]:
    """Validate a chain of Baecklund steps (alpha, theta0); return it as a list of floats.

    Any iterable is read once (a generator works), and at most :data:`MAX_CHAIN` steps.
    The discrete steps dBTx, dBTy need eps alpha / 2 < 1 and eps / (2 alpha) < 1.
    """
    if isinstance(backlund, (str, bytes, dict)) or not isinstance(backlund, Iterable):
        raise ValueError("the Baecklund chain must be a sequence of pairs (alpha, theta0)")
    steps = list(itertools.islice(backlund, MAX_CHAIN + 1))
    if len(steps) > MAX_CHAIN:
        raise ValueError(f"a Baecklund chain may have at most {MAX_CHAIN} steps")
    chain = []
    for k, step in enumerate(steps):
        if isinstance(step, (str, bytes, dict)) or not isinstance(step, Iterable):
            raise ValueError(f"Baecklund step {k + 1} must be a pair (alpha, theta0)")
        pair = list(itertools.islice(step, 3))
        if len(pair) != 2:
            raise ValueError(f"Baecklund step {k + 1} must be a pair (alpha, theta0)")
        alpha = real_number(pair[0], f"Baecklund step {k + 1}: alpha")
        theta0 = real_number(pair[1], f"Baecklund step {k + 1}: theta0")
        if not (math.isfinite(alpha) and math.isfinite(theta0)):
            raise ValueError(f"Baecklund step {k + 1}: alpha and theta0 must be finite")
        if alpha <= 0:
            raise ValueError(f"Baecklund step {k + 1}: alpha = {alpha:g} must be positive")
        if eps is not None:
            if eps * alpha / 2 >= 1:
                raise ValueError(
                    f"Baecklund step {k + 1}: eps*alpha/2 = {eps * alpha / 2:.3g} must be "
                    f"below 1 (alpha < {2 / eps:.3g} at eps = {eps:.3g})"
                )
            if eps / (2 * alpha) >= 1:
                raise ValueError(
                    f"Baecklund step {k + 1}: eps/(2 alpha) = {eps / (2 * alpha):.3g} must be "
                    f"below 1 (alpha > {eps / 2:.3g} at eps = {eps:.3g})"
                )
        chain.append((alpha, theta0))
    return chain


def check_goursat(a0: CurveLike, b0: CurveLike, r: float) -> tuple[Curve, Curve, float, float]:
    """The Goursat data as curves, judged on all of [0, r] (:func:`check_curve`): the one
    check that the net, the smooth reference, the session and the API go through.

    Returns (a0, b0, max |a0|, max |b0|); ValueError names the curve and where it fails.
    """
    a0, b0 = as_curve(a0), as_curve(b0)
    amax = check_curve(a0, 0.0, r, "a0")
    bmax = check_curve(b0, 0.0, r, "b0")
    return a0, b0, amax, bmax


def sample_points(r: float, n: int, sampling: str = "midpoint") -> np.ndarray:
    """Where the net samples a0 and b0: (i + 1/2) eps (midpoint) or i eps (vertex), i < n."""
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {sampling!r}")
    return (np.arange(n) + (0.5 if sampling == "midpoint" else 0.0)) * (r / n)


def sample_goursat(
    a0: CurveLike, b0: CurveLike, r: float, n: int, sampling: str = "midpoint"
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete Goursat data: a on the bottom edges and b on the left edges.

    ``"vertex"`` takes a0(i eps), b0(j eps), the left/bottom vertex of each edge, as in
    Theorem Kapprox; ``"midpoint"`` takes a0((i + 1/2) eps), b0((j + 1/2) eps).

    Returns
    -------
    a_row, b_col : float arrays of shape (n,).
    """
    t = sample_points(r, n, sampling)
    a_row = np.asarray(as_curve(a0)(t), dtype=float)
    b_col = np.asarray(as_curve(b0)(t), dtype=float)
    for name, v in (("a0", a_row), ("b0", b_col)):
        if v.shape != (n,):
            raise ValueError(f"{name} must give one value per sample point")
        if not np.all(np.isfinite(v)):
            bad = t[~np.isfinite(v)][0]
            raise ValueError(f"{name} is not finite at {bad:g}")
    return a_row, b_col


def _stage_fields(A_row: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Horizontal edge field of the next stage, exp(i eps a~/2), from dBTfin."""
    return A_row * T[1:] * T[:-1].conj()


@dataclass
class KNet:
    """A solved discrete K-net and its Baecklund chain (lambda-independent data).

    Attributes
    ----------
    r, n, eps : domain [0, r]^2, cells a side, mesh size.
    A : complex array (n, n + 1), exp(i eps a / 2) on horizontal edges (seed).
    B : complex array (n + 1, n), exp(i b) on vertical edges (seed).
    T : complex array (R, n + 1, n + 1), exp(i theta_k) on vertices, step k = 1..R.
    chain : the R steps (alpha, theta0).
    a_row, b_col : the real Goursat samples of the seed, arrays (n,).
    """

    r: float
    n: int
    eps: float
    A: np.ndarray
    B: np.ndarray
    T: np.ndarray
    chain: list[tuple[float, float]]
    a_row: np.ndarray
    b_col: np.ndarray
    _phi: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def stages(self) -> int:
        """Number of surfaces in the chain, seed included (R + 1)."""
        return len(self.chain) + 1

    def _stage(self, stage: int) -> int:
        stage = stage if stage >= 0 else self.stages + stage
        if not 0 <= stage < self.stages:
            raise IndexError(f"stage {stage} out of range 0..{self.stages - 1}")
        return stage

    def surfaces(self, lam: float = 1.0, stages: Sequence[int] | None = None) -> np.ndarray:
        """Immersions F_lambda of the requested stages (default: all).

        Returns
        -------
        float array of shape (S, n + 1, n + 1, 3); F[s, i, j] is the point at (i eps, j eps)
        of stage ``stages[s]`` (0 = seed, k = after k Baecklund steps).
        """
        lam = check_lam(lam)
        st = list(range(self.stages)) if stages is None else [self._stage(s) for s in stages]
        order = np.argsort(st, kind="stable")
        F = np.empty((len(st), self.n + 1, self.n + 1, 3))
        psi = np.empty((self.n + 1, 4), dtype=np.complex128)
        K.frame_row0(self.A[:, 0], self.eps, lam, psi)
        alpha = np.array([s[0] for s in self.chain], dtype=float)
        st_sorted = np.asarray(st, dtype=np.int64)[order]
        K.frame_band(psi, self.B, self.eps, lam, self.T, alpha, st_sorted, F)
        if np.any(order != np.arange(len(st))):
            F[order] = F.copy()
        if not math.isfinite(float(np.sum(F))):  # one pass: NaN and inf survive a sum
            raise ValueError(
                f"the discrete surface is not finite at lambda = {lam:g} (eps = {self.eps:g}"
                + (f", alphas {', '.join(f'{a:g}' for a, _ in self.chain)}" if self.chain else "")
                + "): try a lambda nearer 1"
            )
        return F

    def surface(self, lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda of one stage (default: the last): float array (n + 1, n + 1, 3)."""
        return self.surfaces(lam, [stage])[0]

    # --- real fields -------------------------------------------------------------------
    def a(self, stage: int = 0) -> np.ndarray:
        """a = delta_x phi on horizontal edges of a stage: float array (n, n + 1)."""
        stage = self._stage(stage)
        # column j + 1 from column j: the increments are O(eps) angles, so no unwrapping
        # ambiguity; start from the real samples.
        A = self.A
        steps = np.angle(A[:, 1:] * A[:, :-1].conj()) * (2.0 / self.eps)
        a = np.concatenate([self.a_row[:, None], steps], axis=1).cumsum(axis=1)
        for k in range(stage):
            dtheta = np.angle(self.T[k, 1:, :] * self.T[k, :-1, :].conj())
            a = a + 2.0 * dtheta / self.eps
        return a

    def b(self, stage: int = 0) -> np.ndarray:
        """b = (phi(x, y) + phi(x, y + eps)) / 2 on vertical edges: float (n + 1, n)."""
        stage = self._stage(stage)
        a0 = self.a(0)
        b = np.empty((self.n + 1, self.n))
        b[0] = self.b_col
        b[1:] = self.b_col + np.cumsum(0.5 * self.eps * (a0[:, :-1] + a0[:, 1:]), axis=0)
        for k in range(stage):
            th = self.theta(k + 1)
            b = b + th[:, :-1] + th[:, 1:]
        return b

    def theta(self, step: int) -> np.ndarray:
        """Real Baecklund angle of step ``step`` (1..R) on vertices: float (n + 1, n + 1)."""
        if not 1 <= step <= len(self.chain):
            raise IndexError(f"Baecklund step {step} out of range 1..{len(self.chain)}")
        T = self.T[step - 1]
        theta0 = self.chain[step - 1][1]
        col0 = theta0 + np.concatenate([[0.0], np.angle(T[1:, 0] * T[:-1, 0].conj()).cumsum()])
        inc = np.angle(T[:, 1:] * T[:, :-1].conj()).cumsum(axis=1)
        return np.concatenate([col0[:, None], col0[:, None] + inc], axis=1)

    def phi(self, stage: int = 0) -> np.ndarray:
        """The angle phi on vertices, float array (n + 1, n + 1).

        phi is defined from (a, b) by dAB up to a mode c (-1)^j; the choice made here,
        phi(0, 0) = (3 b[0, 0] - b[0, 1]) / 2, removes that mode to second order so that
        phi is a smooth function of y. The edge angles of the net do not depend on it.
        """
        stage = self._stage(stage)
        if stage in self._phi:  # lambda-independent: an animation asks again and again
            return self._phi[stage]
        if stage > 0:
            phi = self.phi(stage - 1) + 2 * self.theta(stage)
        else:
            b0 = self.b_col
            phi00 = (3 * b0[0] - b0[1]) / 2 if self.n > 1 else b0[0]
            # phi(0, j + 1) = 2 b(0, j) - phi(0, j): (-1)^j phi(0, j) is a running sum
            sign = (-1.0) ** np.arange(self.n + 1)
            psi = np.concatenate([[phi00], phi00 + np.cumsum(2 * sign[1:] * b0)])
            phi_y = sign * psi
            phi = np.empty((self.n + 1, self.n + 1))
            phi[0] = phi_y
            phi[1:] = phi_y + self.eps * np.cumsum(self.a(0), axis=0)
        self._phi[stage] = phi
        return phi


def _start(a_row: np.ndarray, b_col: np.ndarray, eps: float, chain):
    """Bottom-row state: edge fields of every stage and the angles T of every step."""
    A_row = np.exp(0.5j * eps * a_row)
    B_left = np.exp(1j * b_col)
    T_rows = np.empty((len(chain), len(a_row) + 1), dtype=np.complex128)
    A_stage = A_row
    for k, (alpha, theta0) in enumerate(chain):
        K.backlund_row0(A_stage, np.exp(1j * theta0), eps * alpha / 2, T_rows[k])
        A_stage = _stage_fields(A_stage, T_rows[k])
    return A_row, B_left, T_rows


def _solve_band(A_row, B_left, T_rows, eps, chain):
    """m rows of Hirota and the Baecklund angles above the rows given."""
    n, m = len(A_row), len(B_left)
    A = np.empty((n, m + 1), dtype=np.complex128)
    B = np.empty((n + 1, m), dtype=np.complex128)
    K.hirota_band(A_row, B_left, eps * eps / 4, A, B)
    T = np.empty((len(chain), n + 1, m + 1), dtype=np.complex128)
    B_stage = B
    for k, (alpha, _) in enumerate(chain):
        K.backlund_band(T_rows[k], B_stage, eps / (2 * alpha), T[k])
        if k + 1 < len(chain):
            B_stage = B_stage * T[k, :, :-1] * T[k, :, 1:]
    return A, B, T


def net_bytes_per_vertex(R: int) -> int:
    """Bytes a solved net of a chain of R steps holds per vertex: A, B, T (16 B each) and
    F for every stage (24 B), transients included."""
    return 32 + 16 * R + 24 * (R + 1)


def _prepare(a0, b0, r, n, backlund, sampling, bytes_per_vertex=None):
    """Every check before a solve, cheapest first, nothing allocated before the budget.
    ``bytes_per_vertex(R)`` sizes the arrays of a chain of R steps (None: streamed)."""
    chain = check_backlund(backlund, None)
    bpv = 0.0 if bytes_per_vertex is None else bytes_per_vertex(len(chain))
    eps = check_grid(r, n, bytes_per_vertex=bpv)
    chain = check_backlund(chain, eps)
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {_short(sampling)}")
    a0, b0, _, _ = check_goursat(a0, b0, float(r))
    a_row, b_col = sample_goursat(a0, b0, r, n, sampling)
    return eps, chain, a_row, b_col


def solve_net(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    backlund: BacklundChain = (),
    sampling: str = "midpoint",
) -> KNet:
    """Solve Hirota's equation and a Baecklund chain on [0, r]^2 with n cells a side.

    Parameters
    ----------
    a0, b0 : curves (or numbers, formula strings, vectorised callables) on [0, r].
    backlund : sequence of (alpha, theta0): step k has parameter alpha_k > 0 and
        theta_k(0, 0) = theta0_k, applied to the surface of step k - 1.
    sampling : ``"midpoint"`` (default, second order) or ``"vertex"`` (Theorem Kapprox).
    """
    eps, chain, a_row, b_col = _prepare(
        a0, b0, r, n, backlund, sampling, bytes_per_vertex=net_bytes_per_vertex
    )
    A_row, B_left, T_rows = _start(a_row, b_col, eps, chain)
    A, B, T = _solve_band(A_row, B_left, T_rows, eps, chain)
    return KNet(r=float(r), n=int(n), eps=eps, A=A, B=B, T=T, chain=chain, a_row=a_row, b_col=b_col)


def iter_surface_rows(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    lam: float = 1.0,
    backlund: BacklundChain = (),
    sampling: str = "midpoint",
    band: int = 64,
) -> Iterator[tuple[int, np.ndarray]]:
    """The last surface of the chain, in bands of rows, in O(n * band) memory.

    Yields
    ------
    (j0, F) with F float (n + 1, m, 3): the points (i eps, (j0 + l) eps), l < m. The bands
    cover j = 0..n exactly once, in order.
    """
    lam = check_lam(lam)
    eps, chain, a_row, b_col = _prepare(a0, b0, r, n, backlund, sampling)
    A_row, B_left, T_rows = _start(a_row, b_col, eps, chain)
    psi = np.empty((n + 1, 4), dtype=np.complex128)
    K.frame_row0(A_row, eps, lam, psi)
    alpha = np.array([s[0] for s in chain], dtype=float)
    stage = np.array([len(chain)], dtype=np.int64)
    j0 = 0
    while j0 < n:
        m = min(band, n - j0)
        A, B, T = _solve_band(A_row, B_left[j0 : j0 + m], T_rows, eps, chain)
        F = np.empty((1, n + 1, m + 1, 3))
        K.frame_band(psi, B, eps, lam, T, alpha, stage, F)
        last = j0 + m == n
        yield j0, F[0] if last else F[0, :, :m]
        A_row, T_rows = A[:, -1].copy(), T[:, :, -1].copy()
        # psi now holds row j0 + m; the next band starts there and recomputes that row
        # through frame_band's j = 0 branch, which does not advance psi.
        j0 += m
