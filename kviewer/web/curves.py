"""The Goursat curves a0 and b0 on the page: their plot (SVG data) and their edits.

The plot samples the curve on its side of the box (a0 on [x0, x1], b0 on [y0, y1]) and
marks the knots of a spline. The edits are the desktop editor's: a kind (a spline of
three methods, a formula, a constant; a spline made from another curve takes nine knots
across its side), a typed formula or constant, a knot typed in the table, a knot added
or removed. Each returns a new curve or raises ValueError with the reason; the session
then judges the curve on its whole side (:meth:`Session.replace`), as the window does.
"""

from __future__ import annotations

import numpy as np

from ..core.curves import (
    SPLINE_METHODS,
    Constant,
    Curve,
    Formula,
    Spline,
    check_curve,
    kind_of,
)
from ..core.text import format_number
from ..scene.ticks import nice_ticks

__all__ = [
    "KINDS",
    "add_knot",
    "curve_plot",
    "remove_knot",
    "with_kind",
    "with_knot",
    "with_text",
]

KINDS = {
    "cubic": "Cubic spline",
    "pchip": "PCHIP spline",
    "akima": "Akima spline",
    "formula": "Formula",
    "constant": "Constant",
}
WIDTH, HEIGHT, PAD = 320.0, 130.0, 6.0  # the SVG's viewBox, and room for the knots


def curve_plot(curve: Curve, lo: float, hi: float) -> dict:
    """SVG data of ``curve`` on [lo, hi]: ``path`` (an SVG path in a viewBox of
    WIDTH x HEIGHT), ``knots`` [{x, y}], ticks ``xticks`` and ``yticks`` [{at, text}], and
    ``zero`` (the height of y = 0, or None)."""
    t = np.linspace(lo, hi, 241)
    with np.errstate(all="ignore"):
        v = np.asarray(curve(t), dtype=float)
    if not np.all(np.isfinite(v)):
        v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
    kx = np.asarray(curve.x) if isinstance(curve, Spline) else np.zeros(0)
    ky = np.asarray(curve.y) if isinstance(curve, Spline) else np.zeros(0)
    every = np.concatenate([v, ky, [0.0]])  # the axis y = 0 always in view
    ylo, yhi = float(every.min()), float(every.max())
    if yhi - ylo < 1e-9:
        ylo, yhi = ylo - 1.0, yhi + 1.0
    margin = 0.08 * (yhi - ylo)
    ylo, yhi = ylo - margin, yhi + margin

    def px(x):
        return PAD + (np.asarray(x) - lo) / (hi - lo) * (WIDTH - 2 * PAD)

    def py(y):
        return HEIGHT - PAD - (np.asarray(y) - ylo) / (yhi - ylo) * (HEIGHT - 2 * PAD)

    X, Y = px(t), py(v)
    path = "M" + " L".join(f"{a:.1f} {b:.1f}" for a, b in zip(X, Y))
    return {
        "path": path,
        "knots": [
            {"x": round(float(a), 1), "y": round(float(b), 1)} for a, b in zip(px(kx), py(ky))
        ],
        "xticks": [
            {"at": round(float(px(x)), 1), "text": format_number(x, 3)}
            for x in nice_ticks(lo, hi, 5)
        ],
        "yticks": [
            {"at": round(float(py(y)), 1), "text": format_number(y, 3)}
            for y in nice_ticks(ylo, yhi, 4)
        ],
        "zero": round(float(py(0.0)), 1),
    }


def with_kind(curve: Curve, kind: str, lo: float, hi: float) -> Curve:
    """``curve`` as another kind (the desktop's kind box): a spline of another method
    through the same knots, a spline through nine samples of the curve on [lo, hi], a
    formula or a constant with the curve's value at 0."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind of curve {kind!r}; choose one of {', '.join(KINDS)}")
    if kind == kind_of(curve):
        return curve
    if kind in SPLINE_METHODS:
        if isinstance(curve, Spline):
            return Spline(curve.x, curve.y, kind)
        x = np.linspace(lo, hi, 9)
        return Spline(tuple(np.round(x, 6)), tuple(np.round(curve(x), 6)), kind)
    at0 = float(curve(np.array([0.0]))[0])
    return Formula(format_number(at0, 12)) if kind == "formula" else Constant(at0)


def with_text(curve: Curve, text: str, lo: float, hi: float, var: str = "x") -> Curve:
    """The curve typed in the formula field (a formula, or a number for a constant),
    checked on all of [lo, hi]."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("type a formula in x (or y), e.g. 0.5 + 0.3*sin(2*x)")
    text = text.strip()
    if isinstance(curve, Constant):
        try:
            new: Curve = Constant(float(text))
        except ValueError:
            raise ValueError(f"a constant must be a number, got {text[:40]!r}") from None
    elif isinstance(curve, Spline):
        raise ValueError("a spline is edited in its knot table; choose Formula to type one")
    else:
        new = Formula(text)
    check_curve(new, lo, hi, "the curve", var=var)
    return new


def with_knot(curve: Curve, k: int, coord: str, text: str, var: str = "x") -> Spline:
    """The spline with knot ``k``'s ``coord`` ("x" or "y": the table's columns) set to
    the number ``text``; ``var`` names the abscissa in the reasons (b0's is y)."""
    if not isinstance(curve, Spline):
        raise ValueError("only a spline has knots")
    if not isinstance(k, int) or isinstance(k, bool) or not 0 <= k < len(curve.x):
        raise ValueError(f"there is no knot {k!r}")
    if coord not in ("x", "y"):
        raise ValueError(f"a knot has x and y, not {coord!r}")
    try:
        v = float(str(text).strip())
    except ValueError:
        what = var if coord == "x" else "the value"
        raise ValueError(f"knot {k + 1}: {what} must be a number, got {str(text)[:40]!r}") from None
    x, y = curve.x[k], curve.y[k]
    return curve.with_knot(k, *((v, y) if coord == "x" else (x, v)), var=var)  # core's checks


def add_knot(curve: Curve) -> Spline:
    """A knot added in the middle of the widest gap, on the curve."""
    if not isinstance(curve, Spline):
        raise ValueError("only a spline has knots")
    xs = np.asarray(curve.x)
    k = int(np.argmax(np.diff(xs)))
    x = float(0.5 * (xs[k] + xs[k + 1]))
    y = float(curve(np.array([x]))[0])
    return curve.with_knots(
        curve.x[: k + 1] + (x,) + curve.x[k + 1 :], curve.y[: k + 1] + (y,) + curve.y[k + 1 :]
    )


def remove_knot(curve: Curve, k: int) -> Spline:
    """The spline without knot ``k`` (at least two stay)."""
    if not isinstance(curve, Spline):
        raise ValueError("only a spline has knots")
    if len(curve.x) <= 2:
        raise ValueError("a spline needs at least 2 knots")
    if not isinstance(k, int) or isinstance(k, bool) or not 0 <= k < len(curve.x):
        raise ValueError(f"there is no knot {k!r}")
    return curve.with_knots(curve.x[:k] + curve.x[k + 1 :], curve.y[:k] + curve.y[k + 1 :])
