"""The paper's Fig. 3 as a matplotlib figure: max |F^eps - F| against the mesh size eps on
log-log axes, one line against the smooth surface and one against the finest net (the
paper's way), with slope-1 and slope-2 guides.

One drawing for every front end: ``kviewer convergence`` writes it as PNG
(:func:`kviewer.scene.export.write_convergence`), the window's convergence dialog draws it
on its Qt canvas. The eps axis is labelled as the paper labels it: a tick at each eps of
the study, written 2^-k, and no minor labels (matplotlib's own "2x10^-3 3x10^-3 ..."
overlapped); where the figure is too narrow for every label, every second (third, ...)
one is written, from the finest eps.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import (
    FixedLocator,
    LogFormatterSciNotation,
    LogLocator,
    NullFormatter,
    NullLocator,
)

__all__ = ["draw_convergence", "eps_label"]


def eps_label(k: int) -> str:
    """eps = 2^-k as a tick label (mathtext): "$2^{-5}$", "$2^{3}$" for k = -3."""
    return f"$2^{{{-int(k)}}}$"


def draw_convergence(fig: Figure, result) -> Axes:
    """Draw the study ``result`` (a :class:`~kviewer.core.convergence.ConvergenceResult`)
    into ``fig`` as one log-log axes (returned), laid out tightly; the slopes are in the
    legend in words (:meth:`~kviewer.core.convergence.ConvergenceResult.slope_text`:
    "no slope against the finest net" where there is none, never "nan")."""
    ax = fig.add_subplot(111)
    eps = result.eps
    anchor = None  # where the slope guides start: half the first error there
    for err, reference, note, style in (
        (result.err_smooth, "smooth", "", "o-"),
        (result.err_finest, "finest", " (the paper's way)", "s--"),
    ):
        if err is None:
            continue
        ok = np.isfinite(err) & (err > 0)
        ax.loglog(eps[ok], err[ok], style, label=result.slope_text(reference, 2, why=False) + note)
        if anchor is None and ok.any():
            anchor = (eps[ok][0], err[ok][0])
    e0, y0 = anchor if anchor is not None else (eps[0], 1.0)
    y0 /= 2  # half below the data: a guide through it hid under a study of that slope
    ax.loglog(eps, y0 * eps / e0, ":", color="gray", label="slope 1")
    ax.loglog(eps, y0 * (eps / e0) ** 2, "-.", color="gray", label="slope 2")
    ax.set_xlabel(r"mesh size $\varepsilon = 2^{-k}$")
    ax.set_ylabel(r"$\max\ |F^\varepsilon - F|$")
    box = result.box
    where = f"r = {box.x1:g}" if box.is_quadrant and box.x1 == box.y1 else str(box)
    ax.set_title(f"{where}, {result.sampling} sampling")
    ax.grid(True, which="major", alpha=0.3)
    _eps_ticks(ax, [int(k) for k in result.ks], eps)
    _error_ticks(ax)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _thin_eps_labels(fig, ax, [int(k) for k in result.ks])
    return ax


def _eps_ticks(ax: Axes, ks: list[int], eps: np.ndarray, stride: int = 1) -> None:
    """Major ticks at the study's eps, every ``stride``-th labelled from the finest."""
    last = len(ks) - 1
    labels = [eps_label(k) if (last - i) % stride == 0 else "" for i, k in enumerate(ks)]
    ax.xaxis.set_major_locator(FixedLocator(list(eps)))
    ax.set_xticks(list(eps), labels=labels)
    ax.xaxis.set_minor_locator(NullLocator())
    if len(eps) == 1:  # one eps: a decade around it, not a zero-width axis
        ax.set_xlim(eps[0] / 2, eps[0] * 2)


def _error_ticks(ax: Axes) -> None:
    """The error axis: decades; within less than two of them, also 2 and 5 times each
    (labelled), so that there are labels at all; minor ticks unlabelled."""
    lo, hi = ax.get_ylim()
    if lo > 0 and np.log10(hi / lo) < 2:
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _overlapping(fig: Figure, labels) -> bool:
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in labels if t.get_visible() and t.get_text()]
    return any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])


def _thin_eps_labels(fig: Figure, ax: Axes, ks: list[int]) -> None:
    """Label every second, third, ... eps while their labels would overlap."""
    if not hasattr(fig.canvas, "get_renderer"):  # a canvas that cannot measure text
        return
    stride = 1
    while stride < len(ks) and _overlapping(fig, ax.get_xticklabels()):
        stride += 1
        _eps_ticks(ax, ks, 2.0 ** -np.asarray(ks, float), stride)
