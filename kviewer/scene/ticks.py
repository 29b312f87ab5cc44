"""Round tick values for the plots that kviewer draws itself (the parameter plane, the web
page's curves), from matplotlib's locator: one rule for every axis."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

__all__ = ["nice_ticks"]


def nice_ticks(lo: float, hi: float, most: int = 6) -> np.ndarray:
    """At most ``most`` round values in [lo, hi] (steps 1, 2, 2.5, 5 times a power of 10).

    >>> nice_ticks(0.0, 4.0, 5).tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0]
    """
    t = MaxNLocator(nbins=most - 1, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    tol = 1e-9 * (hi - lo)
    return t[(t >= lo - tol) & (t <= hi + tol)] + 0.0
