"""Curves, safe formulas and the ValueErrors of bad input."""

import time

import numpy as np
import pytest

from kviewer import discrete_surface, smooth_surface
from kviewer.core import Constant, Formula, Spline, curve_from_dict, solve_net


def test_spline_interpolates_its_knots_and_round_trips():
    s = Spline((0.0, 1.0, 2.5, 4.0), (0.2, 0.9, -0.3, 0.4))
    np.testing.assert_allclose(s(np.array(s.x)), s.y, atol=1e-14)
    assert curve_from_dict(s.to_dict()) == s
    np.testing.assert_array_equal(s.breakpoints, s.x)


def test_formula_evaluates_numpy_expressions():
    f = Formula("0.5 + 0.3*sin(2*x) + sech(x)**2 - pi/10")
    x = np.linspace(0, 2, 5)
    np.testing.assert_allclose(f(x), 0.5 + 0.3 * np.sin(2 * x) + 1 / np.cosh(x) ** 2 - np.pi / 10)
    assert curve_from_dict(f.to_dict()) == f
    assert Formula("2")(x).shape == (5,)


def test_a_formula_may_name_its_argument_y():
    """b0 is a function of y: its formula box said "expression in x" and refused y (a
    usability trial). Either name is the argument."""
    y = np.linspace(-2, 2, 7)
    np.testing.assert_array_equal(Formula("0.6 + 0.1*y")(y), Formula("0.6 + 0.1*x")(y))
    np.testing.assert_allclose(Formula("4*arctan(exp(y))")(y), 4 * np.arctan(np.exp(y)))
    with pytest.raises(ValueError, match="use x or y"):
        Formula("t + 1")


@pytest.mark.parametrize(
    "bad",
    [
        "__import__('os').system('true')",
        "x.__class__",
        "(lambda: 1)()",
        "open('f')",
        "[x for x in ()]",
        "z + 1",
        "sin(x",
        "",
        "sin(x=1)",
        "'a'*3",
    ],
)
def test_formula_rejects_anything_but_arithmetic(bad):
    with pytest.raises(ValueError):
        Formula(bad)


def test_curve_from_dict_rejects_foreign_data():
    for bad in (
        {"kind": "python", "code": "1"},
        {"kind": "spline", "x": [0, 1]},
        [1, 2],
        {"kind": "spline", "x": [1, 0], "y": [0, 0]},
    ):
        with pytest.raises(ValueError):
            curve_from_dict(bad)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(r=1.0, n=0), "n must be at least 1"),
        (dict(r=0.0, n=8), "r must be positive"),
        (dict(r=-1.0, n=8), "r must be positive"),
        (dict(r=5.0, n=2), "eps = r/n"),
        (dict(r=1.0, n=4, backlund=[(9.0, 0.1)]), "eps\\*alpha/2"),
        (dict(r=1.0, n=4, backlund=[(0.1, 0.1)]), "eps/\\(2 alpha\\)"),
        (dict(r=1.0, n=4, backlund=[(-1.0, 0.1)]), "must be positive"),
        (dict(r=1.0, n=4, backlund=[(1.0,)]), "pair"),
        (dict(r=1.0, n=4, lam=0.0), "lambda"),
        (dict(r=1.0, n=4, sampling="corner"), "sampling"),
    ],
)
def test_bad_parameters_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        discrete_surface(0.3, 1.0, **kwargs)


def test_non_finite_curve_values_are_refused():
    with pytest.raises(ValueError, match="a0 is not finite"):
        discrete_surface("1/(x - 0.5)", 1.0, 1.0, 4, sampling="vertex")
    with pytest.raises(ValueError, match="b0 is not finite"):
        discrete_surface(0.0, "log(x - 2)", 1.0, 8)
    with pytest.raises(ValueError, match="finite"):
        smooth_surface(0.0, "log(x - 0.5)", 1.0, 8)


def test_a_grid_too_large_is_refused_before_allocating():
    t = time.perf_counter()
    with pytest.raises(ValueError, match="GiB"):
        solve_net(0.0, 1.0, 1000.0, 60_000)  # 3.6e9 vertices, about 190 GiB
    with pytest.raises(ValueError, match="too large"):
        solve_net(0.0, 1.0, 1000.0, 1_000_000)  # beyond MAX_N
    assert time.perf_counter() - t < 5  # it did not try


def test_constant_curve():
    assert np.all(Constant(1.5)(np.zeros(3)) == 1.5)
    with pytest.raises(ValueError):
        Constant(float("nan"))


def test_a_moved_knot_is_refused_with_the_knot_and_its_interval_named():
    s = Spline((0.0, 1.0, 2.0, 3.0), (1.0, 0.5, 0.2, 0.4))
    assert s.with_knot(1, 1.5, 0.7) == Spline((0.0, 1.5, 2.0, 3.0), (1.0, 0.7, 0.2, 0.4))
    with pytest.raises(ValueError, match=r"^knot 2: .* strictly increasing .*between 0 and 2\)"):
        s.with_knot(1, 2.5, 0.5)
    with pytest.raises(ValueError, match=r"between 2 and inf\)"):
        s.with_knot(3, 1.5, 0.5)
    with pytest.raises(ValueError, match="^knot 4: spline knots must be finite"):
        s.with_knot(3, float("nan"), 0.5)
    with pytest.raises(ValueError, match="^knot 3: the spline through these knots is not finite"):
        s.with_knot(2, 2.0, 1e308)
