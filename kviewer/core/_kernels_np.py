"""The kernels of :mod:`kviewer.core._kernels` in numpy, for small nets: the same
recurrences, in the same order of operations, vectorised along what is independent (the
anti-diagonals of Hirota's sweep, the columns of the frame), with Python loops over
what is not. Equal to the numba kernels to rounding (tests/core/test_kernels_np.py).

Why a second implementation: numba costs some 0.7 s in a new process before its first
kernel runs (its import, then its typing registries the first time a cached kernel is
loaded), more than a whole solve of a net of 128 x 128 cells in numpy. The first picture
of ``kviewer render`` and the window's first surface are solved here, without importing
numba (:func:`pick`). A large net uses numba; so does every net once
:func:`kviewer.core.warm.warm` has loaded its kernels (the window does it on a thread
after its first surface), or once these have taken :data:`RENT_S` in all: numba solves a
net of 128 x 128 cells in 1.4 ms, this in 13, so a process that solves many (a notebook's
loop) pays numba's load once it has paid a third of it in numpy. A ski-rental rule: it
costs at most RENT_S more than numba from the start, and at most numba's load more than
numpy throughout.
"""

from __future__ import annotations

import contextlib
import functools
import sys
import threading
import time

import numpy as np

SMALL = 160 * 160  # vertices: numpy solves a net this size in a few tens of milliseconds
RENT_S = 0.25  # seconds in these kernels after which numba's are used (its load: 0.7 s)
_numba = False  # numba's kernels are loaded: every net uses them
_here = threading.local()  # .numba: this thread's nets use them (the warm-up's)
_spent = 0.0  # seconds spent in these kernels so far


def pick(vertices: int | None = None):
    """The kernels for a net of ``vertices`` vertices (None: the elementwise kernels,
    ``sym_many`` and ``apply_many``, which numpy runs within a few milliseconds at any
    size): numpy's up to :data:`SMALL` until numba's are loaded or these have taken
    :data:`RENT_S`, numba's otherwise."""
    small = vertices is None or vertices <= SMALL
    if small and _spent < RENT_S and not (_numba or getattr(_here, "numba", False)):
        return sys.modules[__name__]
    from . import _kernels

    return _kernels


@contextlib.contextmanager
def numba_here():
    """Within: this thread's nets use numba's kernels, whatever their size (the warm-up
    compiles or loads them so; other threads keep numpy's until it is done)."""
    _here.numba = True
    try:
        yield
    finally:
        _here.numba = False


def numba_loaded() -> None:
    """From now on every net uses numba's kernels (they are compiled and loaded)."""
    global _numba
    _numba = True


def _div(u, v):
    return u * v.conjugate() / (v.real * v.real + v.imag * v.imag)


def _unit(z):
    return z * (1.5 - 0.5 * (z.real * z.real + z.imag * z.imag))


def hirota_band(A_row, B_left, q, A_out, B_out):
    """As the numba kernel: cell (i, j) of an anti-diagonal i + j = d needs only cells of
    the diagonal d - 1, so each diagonal is one vector step."""
    n, m = A_row.shape[0], B_left.shape[0]
    B_out[0, :] = B_left
    A_out[:, 0] = A_row
    for d in range(n + m - 1):
        i = np.arange(max(0, d - m + 1), min(n - 1, d) + 1)
        j = d - i
        A = A_out[i, j]
        B = B_out[i, j]
        A2 = _unit(_div(A - q * B.conjugate(), 1.0 - q * A * B))
        B_out[i + 1, j] = _unit(B * A * A2)
        A_out[i, j + 1] = A2


def backlund_row0(A_row, T0, p, T_out):
    T = complex(T0)
    T_out[0] = T
    for i, A in enumerate(A_row.tolist()):
        Ac = A.conjugate()
        T = _unit(T * Ac * Ac * _div(1.0 - p * T.conjugate() * A, 1.0 - p * T * Ac))
        T_out[i + 1] = T


def backlund_band(T_row, B, s, T_out):
    T = np.array(T_row, dtype=np.complex128)
    T_out[:, 0] = T
    for j in range(B.shape[1]):
        BT = B[:, j] * T
        T = _unit(T * _div(1.0 - s * BT.conjugate(), 1.0 - s * BT))
        T_out[:, j + 1] = T


def _apply(P, Q, dP, dQ, p, q, dp, dq):
    """The numba kernels' product rule, on arrays or on Python complex numbers."""
    Pc, Qc = P.conjugate(), Q.conjugate()
    return (
        P * p - Qc * q,
        Q * p + Pc * q,
        dP * p - dQ.conjugate() * q + P * dp - Qc * dq,
        dQ * p + dP.conjugate() * q + Q * dp + Pc * dq,
    )


def _sym_into(p, q, dp, dq, lam, out):
    x11 = p.conjugate() * dp + q.conjugate() * dq
    x21 = p * dq - q * dp
    out[..., 0] = -2.0 * lam * x21.imag
    out[..., 1] = 2.0 * lam * x21.real
    out[..., 2] = -2.0 * lam * x11.imag


def frame_row0(A_row, eps, lam, psi):
    g = 1.0 + 0.25 * eps * eps * lam * lam
    c = g**-0.5
    dc = -0.25 * eps * eps * lam * g**-1.5
    Q = -0.5j * eps * lam * c
    dQ = -0.5j * eps * (c + lam * dc)
    p, q, dp, dq = 1.0 + 0.0j, 0.0j, 0.0j, 0.0j
    rows = [(p, q, dp, dq)]
    for A in A_row.tolist():  # sequential: Python complex numbers, one vertex a step
        p, q, dp, dq = _apply(c * A, Q, dc * A, dQ, p, q, dp, dq)
        rows.append((p, q, dp, dq))
    psi[...] = rows


def frame_band(psi, B, eps, lam, T, alpha, stages, F_out):
    """As the numba kernel, every column at once (they are independent), row by row."""
    m = B.shape[1]
    g = 1.0 + 0.25 * eps * eps / (lam * lam)
    c = g**-0.5
    dc = 0.25 * eps * eps / lam**3 * g**-1.5
    k1 = 0.5j * eps / lam * c
    dk1 = 0.5j * eps * (dc / lam - c / (lam * lam))
    s2 = alpha * alpha + lam * lam
    wn, wd = alpha / np.sqrt(s2), -alpha * lam / s2**1.5
    Qw, dQw = -1j * lam / np.sqrt(s2), -1j * alpha * alpha / s2**1.5
    p, q, dp, dq = (psi[:, k].copy() for k in range(4))
    for j in range(m + 1):
        if j > 0:
            Bc = B[:, j - 1].conjugate()
            p, q, dp, dq = _apply(c + 0j, k1 * Bc, dc + 0j, dk1 * Bc, p, q, dp, dq)
        w = (p, q, dp, dq)
        stage = 0
        for s_, want in enumerate(stages.tolist()):
            while stage < want:
                t = T[stage, :, j]
                w = _apply(wn[stage] * t, Qw[stage], wd[stage] * t, dQw[stage], *w)
                stage += 1
            _sym_into(*w, lam, F_out[s_, :, j])
    psi[:, 0], psi[:, 1], psi[:, 2], psi[:, 3] = p, q, dp, dq


def sym_many(psi, lam, out):
    _sym_into(psi[:, 0], psi[:, 1], psi[:, 2], psi[:, 3], lam, out)


def apply_many(P, Q, dP, dQ, psi, out):
    out[:, 0], out[:, 1], out[:, 2], out[:, 3] = _apply(
        P, Q, dP, dQ, psi[:, 0], psi[:, 1], psi[:, 2], psi[:, 3]
    )


def angle_sums(Z, start, j0, rows, scale):
    """As the numba kernel, through the full arrays of angles (a small net's)."""
    ang = np.angle(Z[:, 1:] * Z[:, :-1].conjugate()) * scale
    up = np.cumsum(ang[:, j0:], axis=1)
    down = np.cumsum(ang[:, j0 - 1 :: -1], axis=1) if j0 else np.zeros((Z.shape[0], 0))
    out = np.empty((Z.shape[0], rows.size))
    for r, row in enumerate(rows.tolist()):
        if row > j0:
            out[:, r] = start + up[:, row - j0 - 1]
        elif row < j0:
            out[:, r] = start - down[:, j0 - row - 1]
        else:
            out[:, r] = start
    return out


def _timed(kernel):
    @functools.wraps(kernel)
    def timed(*args):
        global _spent
        t = time.perf_counter()
        try:
            return kernel(*args)
        finally:
            _spent += time.perf_counter() - t

    return timed


for _name in (
    "hirota_band",
    "backlund_row0",
    "backlund_band",
    "frame_row0",
    "frame_band",
    "sym_many",
    "apply_many",
    "angle_sums",
):
    globals()[_name] = _timed(globals()[_name])
