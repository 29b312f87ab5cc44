"""Spline kinds: the cubic, and the shape-preserving PCHIP and Akima interpolants."""

import json

import numpy as np
import pytest

from kviewer.core import Spline, curve_from_dict, solve_net, solve_smooth
from kviewer.core.session import Session

STEP = ((0.0, 1.0, 2.0, 3.0, 4.0), (0.0, 0.0, 1.0, 1.0, 1.0))  # monotone knots


def test_pchip_is_monotone_between_monotone_knots_where_the_cubic_overshoots():
    x = np.linspace(0.0, 4.0, 2001)
    cubic = Spline(*STEP)(x)
    pchip = Spline(*STEP, method="pchip")(x)
    assert cubic.min() < -0.05 or cubic.max() > 1.05  # the cubic overshoots
    assert np.all(np.diff(pchip) >= -1e-15)  # monotone
    assert pchip.min() >= 0.0 and pchip.max() <= 1.0  # within the knots' range
    for method in ("cubic", "pchip", "akima"):  # every kind interpolates its knots
        s = Spline(*STEP, method=method)
        np.testing.assert_allclose(s(np.array(STEP[0])), STEP[1], atol=1e-14)
        np.testing.assert_array_equal(s.breakpoints, STEP[0])


def test_the_method_survives_edits_and_equality_sees_it():
    s = Spline(*STEP, method="pchip")
    assert s.with_knot(2, 2.0, 0.5).method == "pchip"
    assert s != Spline(*STEP) and hash(s) != hash(Spline(*STEP))


def test_sessions_round_trip_the_method_and_old_files_load_as_cubic():
    s = Session.from_preset("generic")
    a0 = s.a0.with_knots(s.a0.x, s.a0.y)
    for method in ("pchip", "akima", "cubic"):
        t = s.replace(a0=Spline(a0.x, a0.y, method=method))
        back = Session.from_json(t.to_json())
        assert back == t and back.a0.method == method
    old = s.to_dict()
    assert "method" not in old["a0"]  # cubic files are written as before
    assert Session.from_dict(json.loads(json.dumps(old))).a0.method == "cubic"


@pytest.mark.parametrize("bad", ["spline", "PCHIP", 3, None, ["pchip"]])
def test_an_unknown_method_is_one_line_value_error(bad):
    d = {"kind": "spline", "x": [0.0, 1.0], "y": [0.0, 1.0], "method": bad}
    with pytest.raises(ValueError, match="spline method") as info:
        curve_from_dict(d)
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match="spline method"):
        Spline((0.0, 1.0), (0.0, 1.0), method=bad)


def test_the_net_of_a_pchip_curve_converges_to_the_smooth_surface():
    a0 = Spline((0, 0.7, 1.5, 2.2, 3.1, 4.0), (0.3, 0.9, 0.1, -0.4, 0.5, 0.2), method="pchip")
    b0 = Spline((0, 1.2, 2.0, 4.0), (1.0, 1.8, 0.6, 1.1), method="akima")
    F = solve_smooth(a0, b0, 4.0).surface(32)
    errs = [np.abs(solve_net(a0, b0, 4.0, 32 * m).surface()[::m, ::m] - F).max() for m in (1, 2)]
    assert np.isfinite(errs).all() and errs[0] < 0.1
    assert 3.5 < errs[0] / errs[1] < 4.5, errs  # second order, as for the cubic
