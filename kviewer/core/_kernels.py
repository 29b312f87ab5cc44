"""Compiled inner loops of the discrete K-net (numba, single-threaded, cached on disk).

All angles travel as unit complex numbers, which turns every recurrence of the paper
into a few complex multiplications and one division, with no trigonometric call:

* ``A = exp(i eps a / 2)`` on horizontal edges, ``B = exp(i b)`` on vertical edges,
* ``T = exp(i theta)`` on vertices (Baecklund angle).

Hirota's (a, b) system (dABeqnHirota) in this form reads, for the quad with bottom edge
``A``, left edge ``B``, top edge ``A2`` and right edge ``B1``::

    A2 = (A - q conj(B)) / (1 - q A B),    B1 = B A A2,        q = eps^2 / 4,

which is the paper's ``exp(i eps a2/2) - exp(i eps a/2) = q (exp(i b1) - exp(-i b))``
together with ``b1 - b = eps (a + a2) / 2``. The Baecklund recurrences dBTx, dBTy are

    T1 = T conj(A)^2 (1 - p conj(T) A) / (1 - p T conj(A)),   p = eps alpha / 2,
    T2 = T (1 - s conj(B T)) / (1 - s B T),                   s = eps / (2 alpha).

An SU(2) matrix ``[[P, -conj(Q)], [Q, conj(P)]]`` is stored as its first column (P, Q);
the frame stores that column and its exact lambda-derivative, so a vertex carries four
complex numbers ``(p, q, dp, dq)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_OPTS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")


@njit(**_OPTS)
def _div(u, v):
    """u / v without the branches of a general complex division (v is never small here:
    |v| >= 1 - q > 0)."""
    vc = v.conjugate()
    return u * vc / (v.real * v.real + v.imag * v.imag)


@njit(**_OPTS)
def _unit(z):
    """z pulled back onto the unit circle: one Newton step for z / |z|, exact to rounding
    when |z| = 1 + O(1e-15), as every product and quotient of unit numbers here is.

    Without it the moduli drift: |T| picks up |A|^2 at every dBTx step and the next
    stage's fields are products of T's, so a stage's deviation from the circle is about
    n times the last one's, and a 10-step chain on 64 cells ends off the circle by 1e1.
    """
    return z * (1.5 - 0.5 * (z.real * z.real + z.imag * z.imag))


_STRIP = 4  # columns swept together: independent dependency chains for the CPU to overlap


@njit(**_OPTS)
def hirota_band(A_row, B_left, q, A_out, B_out):
    """Solve m rows of quads upward from one row of horizontal edges.

    A_row : complex (n,), the horizontal edges of the first row.
    B_left : complex (m,), the vertical edges on the left boundary of the m rows.
    A_out : complex (n, m + 1), filled; column 0 is A_row.
    B_out : complex (n + 1, m), filled.

    Cell (i, j) needs only cells (i - 1, j) and (i, j - 1). The sweep runs up strips of
    _STRIP columns, column i + w lagging w rows behind column i, so that every access runs
    along the contiguous last axis and the strip's cells are independent of each other.
    """
    n = A_row.shape[0]
    m = B_left.shape[0]
    for j in range(m):
        B_out[0, j] = B_left[j]
    Acur = np.empty(_STRIP, np.complex128)
    for i0 in range(0, n, _STRIP):
        width = min(_STRIP, n - i0)
        for w in range(width):
            Acur[w] = A_row[i0 + w]
            A_out[i0 + w, 0] = A_row[i0 + w]
        for jj in range(m + width - 1):
            for w in range(width):
                j = jj - w
                if 0 <= j < m:
                    i = i0 + w
                    A = Acur[w]
                    B = B_out[i, j]
                    A2 = _unit(_div(A - q * B.conjugate(), 1.0 - q * A * B))
                    B_out[i + 1, j] = _unit(B * A * A2)
                    A_out[i, j + 1] = A2
                    Acur[w] = A2


@njit(**_OPTS)
def backlund_row0(A_row, T0, p, T_out):
    """theta along the bottom row from theta(0, 0) by dBTx; T_out complex (n + 1,)."""
    n = A_row.shape[0]
    T = T0
    T_out[0] = T
    for i in range(n):
        Ac = A_row[i].conjugate()
        T = _unit(T * Ac * Ac * _div(1.0 - p * T.conjugate() * A_row[i], 1.0 - p * T * Ac))
        T_out[i + 1] = T


@njit(**_OPTS)
def backlund_band(T_row, B, s, T_out):
    """theta upward by dBTy. T_row (n + 1,), B (n + 1, m), T_out (n + 1, m + 1)."""
    n1, m = B.shape
    for i in range(n1):
        T = T_row[i]
        T_out[i, 0] = T
        for j in range(m):
            BT = B[i, j] * T
            T = _unit(T * _div(1.0 - s * BT.conjugate(), 1.0 - s * BT))
            T_out[i, j + 1] = T


@njit(**_OPTS)
def _apply(P, Q, dP, dQ, p, q, dp, dq):
    """(M, dM/dlam) applied to (psi, dpsi/dlam) for SU(2) pairs, by the product rule."""
    np_ = P * p - Q.conjugate() * q
    nq = Q * p + P.conjugate() * q
    ndp = dP * p - dQ.conjugate() * q + P * dp - Q.conjugate() * dq
    ndq = dQ * p + dP.conjugate() * q + Q * dp + P.conjugate() * dq
    return np_, nq, ndp, ndq


@njit(**_OPTS)
def _sym(p, q, dp, dq, lam, out):
    """Sym formula F = 2 lam Psi^-1 dPsi/dlam, read in R^3 by X = -i (x . sigma)."""
    x11 = p.conjugate() * dp + q.conjugate() * dq
    x21 = p * dq - q * dp
    out[0] = -2.0 * lam * x21.imag
    out[1] = 2.0 * lam * x21.real
    out[2] = -2.0 * lam * x11.imag


@njit(**_OPTS)
def frame_row0(A_row, eps, lam, psi):
    """Frame along the bottom row from Psi(0, 0) = 1 by discrU. psi complex (n + 1, 4)."""
    n = A_row.shape[0]
    g = 1.0 + 0.25 * eps * eps * lam * lam
    c = g**-0.5
    dc = -0.25 * eps * eps * lam * g**-1.5
    Q = -0.5j * eps * lam * c
    dQ = -0.5j * eps * (c + lam * dc)
    p, q, dp, dq = 1.0 + 0.0j, 0.0j, 0.0j, 0.0j
    psi[0, 0], psi[0, 1], psi[0, 2], psi[0, 3] = p, q, dp, dq
    for i in range(n):
        p, q, dp, dq = _apply(c * A_row[i], Q, dc * A_row[i], dQ, p, q, dp, dq)
        psi[i + 1, 0], psi[i + 1, 1], psi[i + 1, 2], psi[i + 1, 3] = p, q, dp, dq


@njit(**_OPTS)
def frame_band(psi, B, eps, lam, T, alpha, stages, F_out):
    """Frames and Sym immersions of m + 1 rows, upward from the row held in ``psi``.

    psi : complex (n + 1, 4), frame of stage 0 on the first row; on return, on the last.
    B : complex (n + 1, m), vertical edges of stage 0.
    T : complex (R, n + 1, m + 1), Baecklund angles of the stages 1..R.
    alpha : float (R,), Baecklund parameters.
    stages : int (S,), which stages (0 = seed) to write into F_out (S, n + 1, m + 1, 3).
    """
    n1, m = B.shape
    R = T.shape[0]
    S = stages.shape[0]
    g = 1.0 + 0.25 * eps * eps / (lam * lam)
    c = g**-0.5
    dc = 0.25 * eps * eps / lam**3 * g**-1.5
    k1 = 0.5j * eps / lam * c
    dk1 = 0.5j * eps * (dc / lam - c / (lam * lam))
    # normalised Baecklund matrices W / sqrt(alpha^2 + lam^2) (DBack), first column
    wn = np.empty(R)
    wd = np.empty(R)
    for k in range(R):
        s2 = alpha[k] * alpha[k] + lam * lam
        wn[k] = alpha[k] / np.sqrt(s2)
        wd[k] = -alpha[k] * lam / s2**1.5
    Qw = np.empty(R, dtype=np.complex128)
    dQw = np.empty(R, dtype=np.complex128)
    for k in range(R):
        s2 = alpha[k] * alpha[k] + lam * lam
        Qw[k] = -1j * lam / np.sqrt(s2)
        dQw[k] = -1j * alpha[k] * alpha[k] / s2**1.5
    for i in range(n1):  # columns are independent: Psi(i, j + 1) = V(b[i, j]) Psi(i, j)
        p, q, dp, dq = psi[i, 0], psi[i, 1], psi[i, 2], psi[i, 3]
        for j in range(m + 1):
            if j > 0:
                Bc = B[i, j - 1].conjugate()
                p, q, dp, dq = _apply(c + 0j, k1 * Bc, dc + 0j, dk1 * Bc, p, q, dp, dq)
            wp, wq, wdp, wdq = p, q, dp, dq
            stage = 0
            for s_ in range(S):
                while stage < stages[s_]:
                    t = T[stage, i, j]
                    wp, wq, wdp, wdq = _apply(
                        wn[stage] * t, Qw[stage], wd[stage] * t, dQw[stage], wp, wq, wdp, wdq
                    )
                    stage += 1
                x11 = wp.conjugate() * wdp + wq.conjugate() * wdq
                x21 = wp * wdq - wq * wdp
                F_out[s_, i, j, 0] = -2.0 * lam * x21.imag
                F_out[s_, i, j, 1] = 2.0 * lam * x21.real
                F_out[s_, i, j, 2] = -2.0 * lam * x11.imag
        psi[i, 0], psi[i, 1], psi[i, 2], psi[i, 3] = p, q, dp, dq


@njit(**_OPTS)
def sym_many(psi, lam, out):
    """Sym formula for an array of frames: psi complex (N, 4), out float (N, 3)."""
    for k in range(psi.shape[0]):
        _sym(psi[k, 0], psi[k, 1], psi[k, 2], psi[k, 3], lam, out[k])


@njit(**_OPTS)
def apply_many(P, Q, dP, dQ, psi, out):
    """(M, dM/dlam) applied to frames, element by element: P, Q, dP, dQ complex (N,),
    psi and out complex (N, 4)."""
    for k in range(psi.shape[0]):
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = _apply(
            P[k], Q[k], dP[k], dQ[k], psi[k, 0], psi[k, 1], psi[k, 2], psi[k, 3]
        )


@njit(**_OPTS)
def angle_sums(Z, start, j0, rows, scale):
    """Sums of the angles of a unit field along its second axis, at some rows only:
    ``out[i, r] = start[i] + sum of scale * angle(Z[i, l + 1] conj(Z[i, l]))`` over the
    edges l from row j0 to row ``rows[r]`` (minus the sum below j0), float
    (Z.shape[0], len(rows)). The sums ``net._outward`` makes of those angles, in the same
    order (equal to rounding), without the full (n, n) arrays of angles and sums: for a
    net shown with every k-th vertex. ``rows`` ascending."""
    nI, nJ = Z.shape
    out = np.empty((nI, rows.size))
    for i in range(nI):
        r = 0
        while r < rows.size and rows[r] < j0:
            r += 1
        below = r  # rows[:below] lie below j0
        acc = 0.0
        j = j0
        while r < rows.size:
            while j < rows[r]:
                z = Z[i, j + 1] * Z[i, j].conjugate()
                acc += np.arctan2(z.imag, z.real) * scale
                j += 1
            out[i, r] = start[i] + acc
            r += 1
        acc = 0.0
        j = j0
        for r in range(below - 1, -1, -1):
            while j > rows[r]:
                z = Z[i, j] * Z[i, j - 1].conjugate()
                acc += np.arctan2(z.imag, z.real) * scale
                j -= 1
            out[i, r] = start[i] - acc
    return out
