"""Bianchi permutability: the fourth surface of a Baecklund quadrilateral, algebraically.

For two Baecklund steps (alpha1, theta1) and (alpha2, theta2) of one seed, the products of
Baecklund matrices (DBack) W(alpha2, theta12) W(alpha1, theta1) and
W(alpha1, theta21) W(alpha2, theta2) agree for every lambda exactly when
theta12 + theta1 = theta21 + theta2 =: S with

    exp(i S) = (alpha2 e^{-i theta2} - alpha1 e^{-i theta1})
             / (alpha2 e^{-i theta1} - alpha1 e^{-i theta2}).

This holds pointwise, for smooth and discrete surfaces alike, so the fourth surface
F12 = F21 needs no new solve. (For the vacuum it is the 2-soliton,
S = 2 arctan(K tan((theta1 - theta2)/2)), K = (alpha1 + alpha2)/(alpha2 - alpha1).)
"""

from __future__ import annotations

import numpy as np

from .net import KNet

__all__ = ["bianchi_fourth", "bianchi_theta0", "permutability_phase"]


def permutability_phase(alpha1: float, T1: np.ndarray, alpha2: float, T2: np.ndarray) -> np.ndarray:
    """exp(i S) from T_k = exp(i theta_k) (arrays of one shape). Raises ValueError where
    the quadrilateral degenerates (alpha1 = alpha2 with theta1 = theta2)."""
    num = alpha2 * T2.conj() - alpha1 * T1.conj()
    den = alpha2 * T1.conj() - alpha1 * T2.conj()
    if np.any(np.abs(den) < 1e-12 * (alpha1 + alpha2)):
        raise ValueError("degenerate Bianchi quadrilateral: the two steps coincide")
    e = num / den
    return e / np.abs(e)


def bianchi_theta0(
    alpha1: float, theta1: float, alpha2: float, theta2: float
) -> tuple[float, float]:
    """theta(0, 0) of the steps that close the quadrilateral.

    Returns (theta12, theta21): the chain [(alpha1, theta1), (alpha2, theta12)] and the
    chain [(alpha2, theta2), (alpha1, theta21)] end on the same surface F12 = F21.
    """
    eS = permutability_phase(
        alpha1, np.exp(1j * np.array(theta1)), alpha2, np.exp(1j * np.array(theta2))
    )
    S = float(np.angle(eS))
    return S - theta1, S - theta2


def bianchi_fourth(net1: KNet, net2: KNet) -> KNet:
    """The two-step net seed -> F1 -> F12 built algebraically from two one-step nets
    with the same seed (net1: step (alpha1, theta1), net2: step (alpha2, theta2))."""
    if len(net1.chain) != 1 or len(net2.chain) != 1:
        raise ValueError("bianchi_fourth takes two nets with one Baecklund step each")
    if net1.grid != net2.grid or not np.array_equal(net1.B, net2.B):
        raise ValueError("bianchi_fourth needs two transforms of the same seed net")
    (alpha1, th1), (alpha2, th2) = net1.chain[0], net2.chain[0]
    T1, T2 = net1.T[0], net2.T[0]
    T12 = permutability_phase(alpha1, T1, alpha2, T2) * T1.conj()
    th12, _ = bianchi_theta0(alpha1, th1, alpha2, th2)
    return KNet(
        grid=net1.grid,
        A=net1.A,
        B=net1.B,
        T=np.stack([T1, T12]),
        chain=[(alpha1, th1), (alpha2, th12)],
        a_row=net1.a_row,
        b_col=net1.b_col,
    )
