"""The Fig. 3 figure (kviewer.scene.convergence_plot): its eps axis labelled as the paper
labels it, 2^-k at the study's eps and nothing between, and no two labels on top of each
other (measured with matplotlib's own renderer)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from kviewer.core.convergence import ConvergenceResult
from kviewer.scene.convergence_plot import draw_convergence


def study(ks, rate: float = 2.0, c: float = 0.4) -> ConvergenceResult:
    """A study with errors c eps^rate against the smooth surface and the finest net."""
    ks = np.asarray(ks)
    eps = 2.0 ** -ks.astype(float)
    finest = c * (eps**rate - eps[-1] ** rate)
    finest[-1] = np.nan
    return ConvergenceResult(4.0, ks, "midpoint", c * eps**rate, finest)


def figure(result, size=(6.4, 4.8)):
    fig = Figure(figsize=size, dpi=120)
    FigureCanvasAgg(fig)
    return fig, draw_convergence(fig, result)


def texts(labels) -> list[str]:
    return [t.get_text() for t in labels]


def boxes(fig, ax):
    renderer = fig.canvas.get_renderer()
    shown = [
        t
        for t in (*ax.get_xticklabels(), *ax.get_yticklabels())
        + (*ax.xaxis.get_minorticklabels(), *ax.yaxis.get_minorticklabels())
        if t.get_visible() and t.get_text()
    ]
    return [t.get_window_extent(renderer) for t in shown]


def assert_apart(fig, ax) -> None:
    bb = boxes(fig, ax)
    for i, a in enumerate(bb):
        for b in bb[i + 1 :]:
            assert not a.overlaps(b), (a, b)


def test_the_eps_axis_is_labelled_2_to_the_minus_k_at_the_studys_eps_only():
    """Before: matplotlib labelled the minor ticks of the log axis, "2x10^-3 3x10^-3
    4x10^-3 ...", on top of each other."""
    ks = list(range(5, 12))  # the paper's k = 5, ..., 11
    fig, ax = figure(study(ks))
    fig.canvas.draw()
    assert texts(ax.get_xticklabels()) == [f"$2^{{-{k}}}$" for k in ks]
    np.testing.assert_allclose(ax.get_xticks(), 2.0 ** -np.array(ks, float))
    assert not any(texts(ax.xaxis.get_minorticklabels()))
    assert not any(texts(ax.yaxis.get_minorticklabels()))
    assert sum(bool(t) for t in texts(ax.get_yticklabels())) >= 2  # the errors have labels
    assert_apart(fig, ax)


@pytest.mark.parametrize(
    "ks,size",
    [
        (range(3, 17), (6.4, 4.8)),  # many eps
        (range(5, 12), (3.2, 2.4)),  # a small figure
        (range(5, 7), (6.4, 4.8)),  # errors within a decade: labels there all the same
        ([7], (6.4, 4.8)),  # one net
    ],
)
def test_no_two_labels_overlap_at_any_range_or_size(ks, size):
    ks = list(ks)
    fig, ax = figure(study(ks), size)
    fig.canvas.draw()
    shown = [t for t in texts(ax.get_xticklabels()) if t]
    assert shown and set(shown) <= {f"$2^{{-{k}}}$" for k in ks}
    assert shown[-1] == f"$2^{{-{ks[-1]}}}$"  # the finest eps is always labelled
    assert_apart(fig, ax)
    assert sum(bool(t) for t in texts(ax.get_yticklabels())) >= 1


def test_a_missing_slope_is_said_in_words_not_nan():
    fig, ax = figure(study([6, 7]))
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "no slope against the finest net (the paper's way)" in legend
    assert not any("nan" in t for t in legend)


def test_the_slope_guides_are_apart_from_a_study_of_that_slope():
    """The slope-2 guide went through the first error, so under a study of order 2 it
    hid exactly beneath the data (a usability trial). It runs parallel, a factor 2
    below."""
    result = study([3, 4, 5, 6, 7])
    fig, ax = figure(result)
    lines = {line.get_label(): line for line in ax.get_lines()}
    guide, data = lines["slope 2"], next(v for k, v in lines.items() if "smooth" in k)
    ratio = np.asarray(guide.get_ydata()) / np.interp(
        guide.get_xdata(), data.get_xdata()[::-1], data.get_ydata()[::-1]
    )
    np.testing.assert_allclose(ratio, 0.5)
