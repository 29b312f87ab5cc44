"""The domain edit without a window (issue 10): knots kept inside a new interval, the cell
counts that keep the origin a vertex, the k of eps = 2^-k, and the one edit that puts a
session on a new domain (:func:`kviewer.core.session.domain_changes`)."""

import numpy as np
import pytest

from kviewer.core.curves import Formula, Spline, fit_knots
from kviewer.core.grid import Box, check_grid, k_of, k_of_grid, origin_cells
from kviewer.core.session import Session, domain_changes


def test_fit_knots_keeps_the_knots_inside_and_the_curve_close():
    s = Spline((0.0, 1.0, 2.0, 3.0, 4.0), (1.0, 0.5, 0.2, 0.4, 0.1))
    # growing: nothing to move (the spline extrapolates)
    assert fit_knots(s, -2.0, 5.0) is s
    # shrinking: the knot beyond each end moves to it with the curve's value there
    t = fit_knots(s, 0.5, 2.5)
    assert t.x == (0.5, 1.0, 2.0, 2.5)
    np.testing.assert_allclose(t.y, s(np.array(t.x)), rtol=1e-12)
    # an interval between two knots: a straight piece through the curve's ends
    u = fit_knots(s, 1.2, 1.8)
    assert u.x == (1.2, 1.8)
    # a knot on the new end stays exactly as it was
    assert fit_knots(s, 0.0, 3.0).x == (0.0, 1.0, 2.0, 3.0)
    assert fit_knots(Formula("x"), 0.0, 1.0) == Formula("x")


def test_origin_cells_is_the_nearest_count_that_keeps_the_origin_a_vertex():
    assert origin_cells([(-1.0, 3.0)], 128) == 128
    assert origin_cells([(-1.0, 3.0)], 130) == 132  # 128 and 132 as near: the finer
    assert origin_cells([(-1.0, 4.0)], 128) == 130
    assert origin_cells([(-1.0, 3.0), (-1.0, 2.0)], 128) == 132  # a multiple of 4 and 3
    assert origin_cells([(-1.0, 3.0)], 1) == 4  # and eps < 2
    assert origin_cells([(-1.0, np.sqrt(2) * 1e3)], 128) is None


def test_domain_changes_is_one_edit_with_the_curves_and_cells():
    s = Session.from_preset("generic")
    changes, note = domain_changes(s, ((-1.0, 2.0), (-2.0, 2.0)))
    new = s.replace(**changes)
    assert new.box == Box(-1.0, 2.0, -2.0, 2.0) and new.n == 126 and note
    assert max(new.a0.x) == 2.0 and max(new.b0.x) == 2.0
    changes, note = domain_changes(s, ((-1.0, 3.0), (0.0, 4.0)), same_n=False)
    assert s.replace(**changes).n == 128
    assert note == "new knots for a0 on [-1, 0]: mirrored at the ends, not extrapolated"
    changes, note = domain_changes(s, ((0.0, 3.0), (0.0, 4.0)), same_n=False)
    assert note == ""  # knots cut at 3, none new
    with pytest.raises(ValueError, match="must contain 0"):
        domain_changes(s, ((0.5, 3.0), (0.0, 4.0)))


def test_k_of_names_eps_2_to_the_minus_k_and_nothing_else():
    assert k_of(3.0, 96) == 5  # eps = 3 / 96 = 2^-5
    assert k_of(1.0, 1) == 0
    assert k_of(32.0, 2) == -4  # eps = 16, the coarsest k named
    assert k_of(64.0, 2) is None  # eps = 32: beyond K_MIN
    assert k_of(3.0, 100) is None  # eps = 0.03 is no power of 2
    assert k_of_grid(check_grid(((-1.0, 3.0), (-2.0, 2.0)), 256)) == 6
    assert k_of_grid(check_grid(((-1.0, 3.0), (-2.0, 2.0)), (256, 128))) is None
