"""The paper's Fig. 3 experiment: max |F^eps - F| against eps = 2^-k, streamed.

Two references, as in the paper and beyond it:

* ``"smooth"``: the smooth K-surface of the same data (:mod:`kviewer.core.smooth`),
  evaluated at each net's vertices;
* ``"finest"``: the net of the finest eps (the paper's choice), compared at the vertices
  the nets share.

The domain is any box around the origin (a number R, a pair (Rx, Ry) or ((x0, x1),
(y0, y1))); eps = 2^-k on both axes, so the lattices nest: vertex (i, j) of the net of
eps = 2^-k is vertex (s i, s j) of the finest net, s = 2^(k_max - k) (the origin's vertex
too). That is what makes the study cheap:

* all nets are streamed in lock-step, band by band (:func:`iter_surface_rows`), so memory
  stays O(nx) per net even at eps = 2^-11 on [0, 4]^2 (67 million vertices);
* the smooth reference is interpolated once, at the finest net's vertices (in x once per
  element of the y-axis, in y per band as one matrix product), and every coarse net
  reads it at its own vertices, every s-th row and column;
* the distances are maxima taken by one compiled loop per band and net, with no
  temporary arrays.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .curves import CurveLike, as_curve
from .grid import MAX_N, Box, Grid, check_box, check_grid
from .net import SAMPLINGS, BacklundChain, check_backlund, iter_surface_rows
from .smooth import solve_smooth

__all__ = [
    "ConvergenceResult",
    "check_ks",
    "convergence_grids",
    "convergence_study",
    "eps_text",
    "fit_slope",
    "k_range",
]

Progress = Callable[[float, str], None]

_WHOLE_TOL = 1e-9  # a side / eps may miss a whole number by this (relative) much


def fit_slope(eps: np.ndarray, err: np.ndarray) -> float:
    """Least-squares slope of log(err) against log(eps) over the finite, positive pairs."""
    eps, err = np.asarray(eps, float), np.asarray(err, float)
    ok = np.isfinite(err) & (err > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(eps[ok]), np.log(err[ok]), 1)[0])


def eps_text(k: int) -> str:
    """eps = 2^-k as text: "2^-5", and "2^3" for k = -3 (not "2^--3")."""
    return f"2^-{k}" if k >= 0 else f"2^{-k}"


def _whole(v: float) -> int | None:
    k = round(v)
    return int(k) if abs(v - k) <= _WHOLE_TOL * max(1.0, abs(v)) else None


_MOST_K = 60  # eps = 2^-60: far below any side a float can be a multiple of


def _nests(box: Box, k: int) -> str | None:
    """The first side of ``box`` that is no multiple of eps = 2^-k ("x0 = -1.5"), or None."""
    scale = 2.0**k
    for name, v in (("x0", box.x0), ("x1", box.x1), ("y0", box.y0), ("y1", box.y1)):
        if _whole(v * scale) is None:
            return f"{name} = {v:g}"
    return None


def _finest_k(box: Box) -> int:
    """The largest k with at most MAX_N cells a side (-1 if none)."""
    side = max(box.width, box.height)
    hi = int(np.floor(np.log2(MAX_N / side)))
    while hi >= 0 and round(side * 2.0**hi) > MAX_N:  # log2 rounded up at a power of 2
        hi -= 1
    return max(hi, -1)


def k_range(r, most: int | None = None) -> range:
    """The k for which eps = 2^-k gives a lattice of the study on the domain ``r`` (any
    form of :func:`~kviewer.core.grid.check_box`): eps below 2 (Hirota needs
    eps_x eps_y / 4 < 1, so k >= 0), every side a multiple of eps (the origin a vertex
    and the lattices nested) and at most :data:`~kviewer.core.grid.MAX_N` cells a side;
    at most ``most`` too when given. Empty when no k does it (a side like 0.3).

    >>> k_range(4.0), k_range(((-1.5, 1.5), (-4.0, 4.0))), k_range(0.3)
    (range(0, 15), range(1, 14), range(0, 0))
    """
    box = r if isinstance(r, Box) else check_box(r)
    hi = _finest_k(box) if most is None else min(_finest_k(box), most)
    lo = next((k for k in range(hi + 1) if _nests(box, k) is None), None)
    return range(0, 0) if lo is None else range(lo, hi + 1)


def check_ks(r, ks: Sequence[int], most: int | None = None) -> None:
    """ValueError unless every k of ``ks`` is in :func:`k_range` (``r``, ``most``): the
    message names the coarsest or the finest k asked for, the k the domain takes and
    why, e.g. "the finest k is 20, k may be at most 14 here (eps = 2^-k on [0, 4]^2
    needs n = 4 * 2^k cells a side, at most 65536)"."""
    box = r if isinstance(r, Box) else check_box(r)
    ks = sorted(set(int(k) for k in ks))
    if not ks:
        raise ValueError("give at least one k")
    ok = k_range(box, most)
    if ks[0] in ok and ks[-1] in ok:
        return
    hi = _finest_k(box) if most is None else min(_finest_k(box), most)
    if most is not None and most < _finest_k(box):
        finest = f"the finest eps of the convergence animation is {eps_text(most)}"
    else:
        square = box.width == box.height
        side, ax = (box.width, "x") if box.width >= box.height else (box.height, "y")
        cells, along = ("n", "a side") if square else (f"n{ax}", f"along {ax}")
        finest = (
            f"eps = 2^-k on {box} needs {cells} = {side:g} * 2^k cells {along}, at most {MAX_N}"
        )
    nest = f"eps = 2^-k must divide every side of {box}, so that the nets share their vertices"
    if not ok:
        raise ValueError(
            f"no k works on {box}: {nest}, and {_nests(box, max(hi, 0))} is a multiple of no "
            f"eps = 2^-k with k at most {hi} ({finest})"
        )
    if ks[-1] > ok.stop - 1:
        raise ValueError(
            f"the finest k is {ks[-1]}, k may be at most {ok.stop - 1} here ({finest})"
        )
    if ks[0] < 0 and ok.start == 0:
        why = "eps = 2^-k must be below 2: Hirota's equation needs eps^2 / 4 < 1"
    else:
        k = ok.start - 1
        why = f"{nest}; {_nests(box, k)} is not a multiple of eps = {eps_text(k)} = {2.0**-k:g}"
    raise ValueError(f"the coarsest k is {ks[0]}, k must be at least {ok.start} here ({why})")


def convergence_grids(r, ks: Sequence[int]) -> list[Grid]:
    """The lattices of eps = 2^-k, k in ``ks`` (ascending, repeats dropped), on the domain
    ``r`` (any form of :func:`~kviewer.core.grid.check_box`).

    Each has n = (width / eps, height / eps) cells and the origin as a vertex; a
    ValueError says which k and which side of the box fails that (before any work).
    """
    box = r if isinstance(r, Box) else check_box(r)
    ks = sorted(set(int(k) for k in ks))
    if not ks:
        raise ValueError("give at least one k")
    grids = []
    for k in ks:
        if not -60 <= k <= 60:
            raise ValueError(f"k must be between -60 and 60, got {k}")
        scale = 2.0**k  # 1 / eps
        cells = []
        for ax, lo, hi in (("x", box.x0, box.x1), ("y", box.y0, box.y1)):
            for name, v in ((f"{ax}0", lo), (f"{ax}1", hi)):
                if _whole(v * scale) is None:
                    raise ValueError(
                        f"the box {box} does not nest at eps = {eps_text(k)}: {name} = {v:g} "
                        f"is not a multiple of eps = {1 / scale:g} (every side must be, so that "
                        "the origin is a vertex and the lattices share their vertices)"
                    )
            cells.append(_whole(hi * scale) - _whole(lo * scale))  # >= 1: lo < 0 or hi > 0
        grids.append(check_grid(box.ranges, tuple(cells)))
    return grids


@dataclass
class ConvergenceResult:
    """Errors per mesh size. err_finest[-1] is nan (the finest net is the reference);
    the table leaves that cell empty.

    ``r`` is the domain in its shortest form (a number R for [0, R]^2, as before; a pair
    or a box otherwise), ``box`` the same as a :class:`~kviewer.core.grid.Box`.
    """

    r: float | tuple
    ks: np.ndarray
    sampling: str
    err_smooth: np.ndarray | None
    err_finest: np.ndarray | None
    seconds: float = 0.0
    lam: float = 1.0
    chain: list = field(default_factory=list)
    box: Box | None = None

    def __post_init__(self) -> None:
        if self.box is None:
            self.box = check_box(self.r)

    @property
    def eps(self) -> np.ndarray:
        return 2.0 ** -self.ks.astype(float)

    @property
    def nx(self) -> np.ndarray:
        """Cells along x per k: int (len(ks),)."""
        return np.rint(self.box.width / self.eps).astype(int)

    @property
    def ny(self) -> np.ndarray:
        return np.rint(self.box.height / self.eps).astype(int)

    @property
    def n(self) -> np.ndarray:
        """Cells a side per k, int (len(ks),) when nx = ny; else the pairs, (len(ks), 2)."""
        nx, ny = self.nx, self.ny
        return nx if np.array_equal(nx, ny) else np.stack([nx, ny], axis=1)

    @property
    def slope_smooth(self) -> float:
        return fit_slope(self.eps, self.err_smooth) if self.err_smooth is not None else np.nan

    @property
    def slope_finest(self) -> float:
        return fit_slope(self.eps, self.err_finest) if self.err_finest is not None else np.nan

    def slope_text(self, reference: str, digits: int = 3, why: bool = True) -> str:
        """The slope against ``reference`` ("smooth" or "finest") in words: "slope 1.998
        against the smooth surface", or "no slope against ... (why)" where there is none
        (a rate needs two errors; the finest net has none against itself); the reason
        only with ``why``."""
        err, slope, against = {
            "smooth": (self.err_smooth, self.slope_smooth, "the smooth surface"),
            "finest": (self.err_finest, self.slope_finest, "the finest net"),
        }[reference]
        if np.isfinite(slope):
            return f"slope {slope:.{digits}f} against {against}"
        if not why:
            return f"no slope against {against}"
        if err is None and reference == "finest" and len(self.ks) == 1:
            why = "one net only: it is the finest"
        elif err is None:
            why = "not computed"
        elif reference == "finest" and len(self.ks) < 3:
            why = "a rate needs two nets coarser than the finest, i.e. three values of k"
        elif reference == "smooth" and len(self.ks) < 2:
            why = "a rate needs two nets, i.e. two values of k"
        else:
            why = "fewer than two nets with a finite, nonzero error"
        return f"no slope against {against} ({why})"

    @property
    def not_finite(self) -> list[int]:
        """The k whose net has a non-finite error (it blew up): empty cells in the table."""
        bad = np.zeros(len(self.ks), dtype=bool)
        if self.err_smooth is not None:
            bad |= ~np.isfinite(self.err_smooth)
        if self.err_finest is not None:  # its last, the reference's own, is no error
            bad[:-1] |= ~np.isfinite(self.err_finest[:-1])
        return [int(k) for k in self.ks[bad]]

    def table(self) -> str:
        """CSV text: k, eps, n, err_smooth, err_finest (nx, ny instead of n when the box
        is not square). A cell with no number is empty, never "nan": err_finest of the
        finest net (the reference has no error against itself), and the errors of a net
        that is not finite (see :attr:`not_finite`)."""
        square = np.array_equal(self.nx, self.ny)
        lines = ["k,eps,n,err_smooth,err_finest" if square else "k,eps,nx,ny,err_smooth,err_finest"]
        for i, k in enumerate(self.ks):
            es = "" if self.err_smooth is None else _cell(self.err_smooth[i])
            ef = "" if self.err_finest is None else _cell(self.err_finest[i])
            n = f"{self.nx[i]}" if square else f"{self.nx[i]},{self.ny[i]}"
            lines.append(f"{k},{self.eps[i]:.10g},{n},{es},{ef}")
        return "\n".join(lines) + "\n"


def _cell(v: float) -> str:
    """A table cell: the number, or empty where there is none (never "nan")."""
    return f"{v:.6e}" if np.isfinite(v) else ""


# --- compiled distances ----------------------------------------------------------------
_OPTS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")


@njit(**_OPTS)
def _max_dist2(F, R):
    """max over the band of |F[i, l] - R[i, :, l]|^2; F float (nx + 1, m, 3), R float
    (nx + 1, 3, m) (the reference in the layout its matrix product gives). NaN if any."""
    best = 0.0
    for i in range(F.shape[0]):
        for l in range(F.shape[1]):
            d0 = F[i, l, 0] - R[i, 0, l]
            d1 = F[i, l, 1] - R[i, 1, l]
            d2 = F[i, l, 2] - R[i, 2, l]
            d = d0 * d0 + d1 * d1 + d2 * d2
            if d > best:
                best = d
            elif d != d:
                return d
    return best


@njit(**_OPTS)
def _coarse_dist2(C, F, R, s, l0, with_fine, with_ref):
    """A coarse net's rows against the fine band they fall in: coarse vertex (i, l) is
    fine vertex (s i, l0 + s l) of the band. C float (nc + 1, mc, 3); F, R as in
    :func:`_max_dist2`. Returns (max |C - R|^2, max |C - F|^2); a part not asked for is 0."""
    best_r = 0.0
    best_f = 0.0
    nan = False
    for i in range(C.shape[0]):
        fi = s * i
        for l in range(C.shape[1]):
            fl = l0 + s * l
            c0, c1, c2 = C[i, l, 0], C[i, l, 1], C[i, l, 2]
            if with_ref:
                d0 = c0 - R[fi, 0, fl]
                d1 = c1 - R[fi, 1, fl]
                d2 = c2 - R[fi, 2, fl]
                d = d0 * d0 + d1 * d1 + d2 * d2
                if d > best_r:
                    best_r = d
                elif d != d:
                    nan = True
            if with_fine:
                d0 = c0 - F[fi, fl, 0]
                d1 = c1 - F[fi, fl, 1]
                d2 = c2 - F[fi, fl, 2]
                d = d0 * d0 + d1 * d1 + d2 * d2
                if d > best_f:
                    best_f = d
                elif d != d:
                    nan = True
    if nan:
        return np.nan, np.nan
    return best_r, best_f


_NO_REF = np.zeros((0, 3, 0))


def _fmax(a: float, b: float) -> float:
    """max that keeps NaN (a net that blew up must not read as converged)."""
    return a if a != a or a >= b else b


# --- the smooth reference at the finest net's vertices ---------------------------------
class _FineReference:
    """The smooth surface at the finest lattice's vertices, row band by row band.

    Per element of the y-axis, the node values are interpolated in x to the nx + 1
    vertex columns (float (nx + 1, 3, N + 1), contiguous along the y nodes), and each
    band's rows are one matrix product with the band's barycentric weights: O(nx m
    (N + 1)) work, no copies. The bands pass through the elements in runs (up from the
    x-axis, then down), so two elements are kept: each is interpolated once or twice,
    and the memory is that of two elements, not of the whole y-axis.
    """

    def __init__(self, sol, values: np.ndarray, grid: Grid) -> None:
        self.nodes = np.ascontiguousarray(values.transpose(0, 2, 1))  # (Nx, 3, Ny)
        self.x, self.xs = sol.x, grid.xs
        self.y, self.ys, self.N1 = sol.y, grid.ys, sol.y.nodes.shape[1]
        self._kept: dict[int, np.ndarray] = {}

    def _element(self, e: int) -> np.ndarray:
        """Element e of the y-axis at the vertex columns: float ((nx + 1) 3, N + 1)."""
        G = self._kept.get(e)
        if G is None:
            if len(self._kept) == 2:
                self._kept.pop(next(iter(self._kept)))
            block = np.ascontiguousarray(self.nodes[:, :, e * self.N1 : (e + 1) * self.N1])
            G = self.x.interpolate(block, self.xs, 0).reshape(len(self.xs) * 3, self.N1)
            self._kept[e] = G
        return G

    def rows(self, j: int, m: int) -> np.ndarray:
        """Reference at the vertex rows j..j + m - 1: float (nx + 1, 3, m)."""
        nx1 = len(self.xs)
        blocks = self.y.interpolation_blocks(self.ys[j : j + m])
        if len(blocks) == 1:
            e, _, W = blocks[0]
            return (self._element(e) @ W.T).reshape(nx1, 3, m)
        out = np.empty((nx1 * 3, m))
        for e, idx, W in blocks:  # idx: consecutive rows (the ys ascend)
            out[:, idx[0] : idx[-1] + 1] = self._element(e) @ W.T
        return out.reshape(nx1, 3, m)


class _Coarse:
    """One coarser net streamed beside the finest: its bands wait here until the fine
    band that holds their rows comes (the bands of both run upward from the x-axis row,
    then downward, but no order is assumed)."""

    def __init__(self, rows, grid: Grid, s: int) -> None:
        self.rows, self.grid, self.s = rows, grid, s
        self.produced = np.zeros(grid.ny + 1, dtype=bool)
        self.chunks: list[list] = []  # [first row, F (nx + 1, m, 3), rows not yet used]

    def _rows_in(self, j: int, m: int) -> tuple[int, int]:
        """The coarse rows jc with j <= s jc < j + m (those in the fine rows j..j + m - 1)."""
        return -(-j // self.s), -(-(j + m) // self.s)

    def pull_for(self, j: int, m: int) -> int:
        """Compute bands until the rows in the fine band j..j + m - 1 are all there;
        returns the vertices made."""
        lo, hi = self._rows_in(j, m)
        made = 0
        while not self.produced[lo:hi].all():
            jc, C = next(self.rows)
            self.produced[jc : jc + C.shape[1]] = True
            self.chunks.append([jc, C, C.shape[1]])
            made += C.shape[0] * C.shape[1]
        return made

    def compare(self, j: int, F: np.ndarray, R: np.ndarray | None, with_fine: bool):
        """(max |C - F_smooth|, max |C - F_finest|) over this net's rows in the fine band
        F (float (nx + 1, m, 3), its first row j) and its reference R (or None: 0.0);
        the rows used are let go."""
        lo, hi = self._rows_in(j, F.shape[1])
        best_r = best_f = 0.0
        for chunk in list(self.chunks):
            jc, C, _ = chunk
            a, b = max(lo, jc), min(hi, jc + C.shape[1])
            if a >= b:
                continue
            dr, df = _coarse_dist2(
                C[:, a - jc : b - jc], F, _NO_REF if R is None else R,
                self.s, self.s * a - j, with_fine, R is not None,
            )  # fmt: skip
            best_r, best_f = _fmax(best_r, float(np.sqrt(dr))), _fmax(best_f, float(np.sqrt(df)))
            chunk[2] -= b - a
            if chunk[2] == 0:
                self.chunks.remove(chunk)
        return best_r, best_f


class _Ahead:
    """A generator of bands run in a thread of its own, up to ``depth`` bands ahead: the
    net's kernels release the GIL, so the finest net's next band is solved while this
    one is compared (the matrix products and distance loops release it too). Exceptions
    come out of the iteration; :meth:`close` stops the thread (a cancelled study)."""

    _DONE = object()

    def __init__(self, bands: Iterator, depth: int = 2) -> None:
        self._queue: queue.Queue = queue.Queue(depth)
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._run, args=(bands,), name="kviewer-convergence-bands", daemon=True
        )
        self._thread.start()

    def _put(self, item) -> bool:
        while not self._stop.is_set():
            try:
                self._queue.put(item, timeout=0.05)
                return True
            except queue.Full:
                pass
        return False

    def _run(self, bands: Iterator) -> None:
        try:
            for item in bands:
                if not self._put(item):
                    return
            self._put(self._DONE)
        except BaseException as exc:  # noqa: BLE001 (raised again in the consumer)
            self._put(exc)

    def __iter__(self):
        while True:
            item = self._queue.get()
            if item is self._DONE:
                return
            if isinstance(item, BaseException):
                raise item
            yield item

    def close(self) -> None:
        self._stop.set()
        self._thread.join()


def convergence_study(
    a0: CurveLike,
    b0: CurveLike,
    r,
    ks: Sequence[int],
    *,
    sampling: str = "midpoint",
    lam: float = 1.0,
    backlund: BacklundChain = (),
    references: Sequence[str] = ("smooth", "finest"),
    progress: Progress | None = None,
    band: int = 64,
) -> ConvergenceResult:
    """Measure max |F^eps - F| for eps = 2^-k, k in ``ks``, on the domain ``r``.

    ``r`` is a number R ([0, R]^2), a pair (Rx, Ry) or a box ((x0, x1), (y0, y1)) around
    the origin; every side must be a multiple of every eps (the lattices nest, the
    origin a vertex: :func:`convergence_grids` says why not). ``band`` is the finest
    net's rows per band. Returns a :class:`ConvergenceResult`; ``progress(fraction,
    message)`` is called as work proceeds.
    """
    t_start = time.perf_counter()
    bad = [name for name in references if name not in ("smooth", "finest")]
    if bad:
        raise ValueError(f"unknown reference {bad[0]!r}: use 'smooth' and/or 'finest'")
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {sampling!r}")
    box = check_box(r)
    grids = convergence_grids(box, ks)
    ks = np.array(sorted(set(int(k) for k in ks)))
    for g in grids:
        check_backlund(backlund, g.eps)
    a0, b0 = as_curve(a0), as_curve(b0)
    report = progress or (lambda f, m: None)
    use_smooth = "smooth" in references
    use_finest = "finest" in references and len(ks) > 1
    fine = grids[-1]

    ref = None
    if use_smooth:
        report(0.0, "smooth reference")
        sol = solve_smooth(a0, b0, box.ranges, backlund=backlund, lam_range=(lam,))
        ref = _FineReference(sol, sol.surface_nodes(lam), fine)
    err_s = np.zeros(len(ks))
    err_f = np.full(len(ks), np.nan)
    if use_finest:
        err_f[:-1] = 0.0

    def stream(g: Grid, rows: int):
        return iter_surface_rows(
            a0, b0, box.ranges, (g.nx, g.ny), lam=lam, backlund=backlund,
            sampling=sampling, band=rows,
        )  # fmt: skip

    coarse = []
    for g in grids[:-1]:
        s = fine.nx // g.nx
        coarse.append(_Coarse(stream(g, max(8, -(-band // s))), g, s))
    work = sum(g.vertices for g in grids)
    done = 0
    bands = _Ahead(stream(fine, band))
    try:
        for j, F in bands:
            m = F.shape[1]
            R = ref.rows(j, m) if ref is not None else None
            if R is not None:
                err_s[-1] = _fmax(err_s[-1], float(np.sqrt(_max_dist2(F, R))))
            done += F.shape[0] * m
            for i, c in enumerate(coarse):
                done += c.pull_for(j, m)
                dr, df = c.compare(j, F, R, use_finest)
                err_s[i] = _fmax(err_s[i], dr)
                if use_finest:
                    err_f[i] = _fmax(err_f[i], df)
            report(
                done / work,
                f"nets of eps = {eps_text(ks[0])} .. {eps_text(ks[-1])}, streamed together",
            )
    finally:
        bands.close()
    report(1.0, "done")
    return ConvergenceResult(
        r=box.spec(),
        ks=ks,
        sampling=sampling,
        err_smooth=err_s if use_smooth else None,
        err_finest=err_f if use_finest else None,
        seconds=time.perf_counter() - t_start,
        lam=float(lam),
        chain=check_backlund(backlund, None),
        box=box,
    )
