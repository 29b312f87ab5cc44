"""Knots for a wider domain (issue 15): a spline is continued beyond its knots by its
mirror image, never extrapolated; other curves keep their own values."""

import numpy as np
import pytest

from kviewer.core.curves import MAX_KNOTS, Constant, Formula, Spline, extend_knots, fit_knots
from kviewer.core.session import Session


def assert_extends(old: Spline, new: Spline, lo: float, hi: float, slack: float = 0.01) -> None:
    """The knots cover [lo, hi], the old knots are among them unchanged, and the curve on
    [lo, hi] stays within the range the old curve had on its knots' interval (a cubic
    spline overshoots its knot values a little between them), up to ``slack`` of it."""
    assert new.x[0] == lo and new.x[-1] == hi
    assert set(zip(old.x, old.y)) <= set(zip(new.x, new.y))
    assert new.method == old.method
    inside = old(np.linspace(old.x[0], old.x[-1], 4001))
    y0, y1 = min(inside.min(), min(old.y)), max(inside.max(), max(old.y))
    v = new(np.linspace(lo, hi, 4001))
    margin = slack * (y1 - y0)
    assert y0 - margin <= v.min() and v.max() <= y1 + margin


@pytest.mark.parametrize("name", ["a0", "b0"])
def test_the_generic_curves_mirrored_onto_the_symmetric_square(name):
    s = Session.from_preset("generic")
    old = getattr(s, name)
    new = extend_knots(old, -4.0, 4.0)
    assert_extends(old, new, -4.0, 4.0)
    # the new side is the mirror image: the knots reflected at x = 0 with their values
    assert [(x, y) for x, y in zip(new.x, new.y) if x < 0] == [
        (-x, y) for x, y in reversed(list(zip(old.x, old.y))) if x > 0
    ]
    # what the extrapolated spline did there: far outside the values drawn
    t = np.linspace(-4.0, 0.0, 401)
    assert np.ptp(old(t)) > 2 * np.ptp(old.y)
    # and the session takes the edit (the curves are judged on the whole box)
    s.replace(r=((-4.0, 4.0), (-4.0, 4.0)), **{name: new}).validate()


def test_both_ends_and_a_side_longer_than_the_knots():
    old = Spline((0.0, 0.5, 1.0, 1.5, 2.0), (0.8, 1.1, 1.0, 0.6, 0.7))
    # part of one mirror image on each side. This curve turns at every knot: its cubic
    # spline overshoots between the knots more than the generic curves' (a few per cent
    # inside already), but stays bounded (extrapolated, it reaches 9.5 at x = 3.25)
    new = extend_knots(old, -1.0, 3.25)
    assert_extends(old, new, -1.0, 3.25, slack=0.25)
    assert old(np.array([3.25]))[0] > 9.0
    assert new.x[:3] == (-1.0, -0.5, 0.0) and new.y[:3] == (1.0, 1.1, 0.8)
    assert new.y[-1] == pytest.approx(float(old(0.75)))  # 3.25 mirrors 0.75
    far = extend_knots(old, -7.0, 2.0)  # more than three spans: mirrored again and again
    assert_extends(old, far, -7.0, 2.0, slack=0.25)
    assert np.all(np.diff(far.x) > 1e-3)  # no knot twice where the mirror images meet
    assert np.isclose(far(np.array([-4.0])), old(np.array([0.0])), atol=0.05)  # 2 spans off


def test_the_shape_preserving_splines_stay_within_their_knots():
    old = Spline((0.0, 0.3, 1.0), (0.2, 1.0, -0.5), "pchip")
    new = extend_knots(old, -4.0, 4.0)
    assert_extends(old, new, -4.0, 4.0, slack=1e-12)  # pchip: no overshoot at all


def test_curves_with_their_own_values_and_knots_that_cover_stay_as_they_are():
    f, c = Formula("1 + 0.3*sin(x)"), Constant(1.2)
    assert extend_knots(f, -4.0, 4.0) is f and extend_knots(c, -4.0, 4.0) is c
    s = Spline((-1.0, 0.0, 2.0), (0.1, 0.2, 0.3))
    assert extend_knots(s, -0.5, 1.0) is s
    # shrinking is fit_knots' part: together they give knots on exactly [lo, hi]
    t = extend_knots(fit_knots(s, -0.5, 1.0), -0.5, 1.0)
    assert (t.x[0], t.x[-1]) == (-0.5, 1.0)


def test_many_knots_stay_within_the_files_limit():
    x = np.linspace(0.0, 2.0, 150)
    old = Spline(tuple(x), tuple(0.5 + 0.2 * np.sin(3 * x)))
    new = extend_knots(old, -6.0, 2.0)
    assert len(new.x) <= MAX_KNOTS
    assert_extends(old, new, -6.0, 2.0)
