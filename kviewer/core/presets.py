"""Built-in scenes as data: Goursat curves, domain, resolution and Baecklund chain.

Each preset lives on the domain that shows it best (any form of
:mod:`kviewer.core.grid`: [0, R]^2, or a box around the origin), with about the step
eps = 1/32 of the old presets on [0, 4]^2 and at most 256 cells a side:

* amsler: the full Amsler surface on [-4, 4]^2 (a0 = 0, b0 = constant angle): phi is a
  function of x y, the axes x = 0 and y = 0 are two straight lines through all four
  quadrants;
* pseudosphere, Dini, 2-soliton, vacuum: centred on [-2, 2]^2, the soliton's singular
  curve u = 0 through the origin (the same surfaces as the old ones on [0, 4]^2 centred
  at (2, 2));
* breather: on [-4, 4]^2, centred, where it shows more than one and a half periods;
* generic: spline data on [0, 4]^2 (the paper's Fig. 3).

The soliton presets carry the exact Goursat data of closed-form solutions of
phi_xy = sin phi, written as formula curves (so they can be read and edited):

* 1-soliton  phi = 4 arctan exp(u),  u = alpha x + y / alpha + c  (pseudosphere for
  alpha = 1, Dini's surface otherwise); it is also one Baecklund transform of the vacuum;
* 2-soliton  phi = 4 arctan(K sinh((u1 - u2)/2) / cosh((u1 + u2)/2)),
  K = (alpha1 + alpha2)/(alpha2 - alpha1), the Bianchi superposition of two 1-solitons;
* breather   phi = 4 arctan(k sin(w T) / cosh(v X)),  X = x + y - s, T = x - y,
  v = sqrt(1 - w^2), k = v / w (s = 0: centred on a box around the origin).

The tests check each closed form against the solver on the preset's own domain
(tests/core/test_presets.py).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from math import sqrt

import numpy as np

from .curves import Constant, Curve, Formula, Spline
from .text import formula_number as num
from .text import linear, signed, times

__all__ = ["PRESETS", "PRESET_NAMES", "Preset", "get_preset"]

PRESET_NAMES = ("generic", "amsler", "pseudosphere", "dini", "two-soliton", "breather", "vacuum")
"""The presets' names in the order a chooser lists them, known without building them
(the generic preset's splines import scipy.interpolate: a command's ``--help`` lists
the names only)."""


@dataclass(frozen=True)
class Preset:
    """A named scene. ``r`` is its domain and ``n`` its cells, in any form of
    :func:`~kviewer.core.grid.check_grid` (R or (Rx, Ry) or ((x0, x1), (y0, y1)); n or
    (nx, ny)). ``chain`` is a tuple of Baecklund steps (alpha, theta0)."""

    name: str
    title: str
    a0: Curve
    b0: Curve
    r: float | tuple
    n: int | tuple[int, int] = 128
    chain: tuple[tuple[float, float], ...] = ()
    description: str = ""
    params: dict = field(default_factory=dict)
    display: dict = field(default_factory=dict)  # Display options the preset sets


def in_y(expression: str) -> str:
    """``expression`` with its argument written y: b0 is a function of y."""
    return re.sub(r"\bx\b", "y", expression)


def one_soliton_data(alpha: float, c: float) -> tuple[Formula, Formula]:
    """Goursat data of phi = 4 arctan exp(alpha x + y/alpha + c)."""
    a0 = Formula(f"{num(2 * alpha)}/cosh({linear(alpha, c)})")
    b0 = Formula(in_y(f"4*arctan(exp({linear(1 / alpha, c)}))"))
    return a0, b0


def two_soliton_data(a1: float, a2: float, c1: float, c2: float) -> tuple[Formula, Formula]:
    """Goursat data of the 2-soliton superposing parameters a1 != a2."""
    K = (a1 + a2) / (a2 - a1)
    pd, qd = (a1 - a2) / 2, (a1 + a2) / 2
    p = linear(pd, (c1 - c2) / 2)
    q = linear(qd, (c1 + c2) / 2)
    G = times(K, f"sinh({p})") + f"/cosh({q})"  # phi = 4 arctan G on y = 0
    dG = times(pd, f"cosh({p})") + f"*cosh({q})" + signed(-qd) + f"*sinh({p})*sinh({q})"
    a0 = Formula(times(4 * K, f"({dG})") + f"/cosh({q})**2/(1 + ({G})**2)")  # 4 G_x/(1+G^2)
    py = linear((1 / a1 - 1 / a2) / 2, (c1 - c2) / 2)
    qy = linear((1 / a1 + 1 / a2) / 2, (c1 + c2) / 2)
    b0 = Formula(in_y(f"4*arctan({times(K, f'sinh({py})')}/cosh({qy}))"))
    return a0, b0


def breather_data(w: float, shift: float = 0.0) -> tuple[Formula, Formula]:
    """Goursat data of the breather of frequency w (0 < w < 1), X = x + y - ``shift``:
    centred on a box around the origin for shift = 0, on [0, r]^2 for shift = r."""
    v = sqrt(1 - w * w)
    k = v / w
    wx, X = times(w, "x"), linear(v, -v * shift)  # v X = v (x - shift) on y = 0
    G = times(k, f"sin({wx})") + f"/cosh({X})"  # phi = 4 arctan G on y = 0
    dG = times(w, f"cos({wx})") + f"*cosh({X})" + signed(-v) + f"*sin({wx})*sinh({X})"
    a0 = Formula(times(4 * k, f"({dG})") + f"/cosh({X})**2/(1 + ({G})**2)")  # 4 G_x/(1+G^2)
    b0 = Formula(in_y(f"-4*arctan({G})"))
    return a0, b0


def _generic_knots(r: float) -> tuple[Spline, Spline]:
    x = np.linspace(0.0, r, 9)
    a = 1.0 - 0.5 * x + 0.1 * x**2 + 0.05 * np.sin(2.0 * x)
    b = 0.9 + 0.3 * x - 0.08 * x**2
    return Spline(tuple(np.round(x, 6)), tuple(np.round(a, 4))), Spline(
        tuple(np.round(x, 6)), tuple(np.round(b, 4))
    )


def _build() -> dict[str, Preset]:
    P: dict[str, Preset] = {}
    ga, gb = _generic_knots(4.0)
    P["generic"] = Preset(
        "generic",
        "Generic smooth data",
        ga,
        gb,
        4.0,
        128,
        description="Spline Goursat data with no special symmetry (the default scene).",
    )
    R = 4.0
    P["amsler"] = Preset(
        "amsler",
        "Amsler surface",
        Constant(0.0),
        Constant(1.2),
        ((-R, R), (-R, R)),
        256,
        description="a0 = 0, b0 = const on [-4, 4]^2: phi is constant on both axes, which "
        "are straight asymptotic lines through all four quadrants, meeting at the angle b0.",
        params={"angle": 1.2},
        display={"highlight_axes": True},
    )
    # the 1-solitons centred: the singular curve u = 0 through the origin
    a0, b0 = one_soliton_data(1.0, 0.0)
    P["pseudosphere"] = Preset(
        "pseudosphere",
        "Pseudosphere",
        a0,
        b0,
        ((-1.5, 1.5), (-1.5, 1.5)),
        96,
        description="1-soliton with alpha = 1 on [-1.5, 1.5]^2: phi = 4 arctan exp(x + y); "
        "both halves of the cuspidal edge x + y = 0, turned by x - y in [-3, 3] (almost a "
        "full turn, not overlapping).",
        params={"alpha": 1.0, "c": 0.0},
    )
    alpha = 1.6
    a0, b0 = one_soliton_data(alpha, 0.0)
    P["dini"] = Preset(
        "dini",
        "Dini's surface",
        a0,
        b0,
        ((-1.5, 1.5), (-4.0, 4.0)),
        (96, 256),
        description=f"1-soliton with alpha = {alpha} on [-1.5, 1.5] x [-4, 4]: "
        "phi = 4 arctan exp(u), u = alpha x + y/alpha: two turns of the screw.",
        params={"alpha": alpha, "c": 0.0},
    )
    a1, a2 = 0.8, 1.25
    a0, b0 = two_soliton_data(a1, a2, 0.0, 0.0)
    P["two-soliton"] = Preset(
        "two-soliton",
        "2-soliton (Kuen-type)",
        a0,
        b0,
        ((-2.0, 2.0), (-2.0, 2.0)),
        128,
        description="Bianchi superposition of two 1-solitons, alpha = 0.8 and 1.25, "
        "centred on [-2, 2]^2.",
        params={"alpha1": a1, "alpha2": a2, "c1": 0.0, "c2": 0.0},
    )
    w = 0.8
    a0, b0 = breather_data(w)
    P["breather"] = Preset(
        "breather",
        "Breather",
        a0,
        b0,
        ((-R, R), (-R, R)),
        256,
        description=f"Breather of frequency w = {w} on [-4, 4]^2: "
        "phi = 4 arctan(k sin(wT)/cosh(vX)), X = x + y, T = x - y; two periods in T.",
        params={"w": w},
    )
    P["vacuum"] = Preset(
        "vacuum",
        "Vacuum and its Baecklund transform",
        Constant(0.0),
        Constant(0.0),
        ((-1.5, 1.5), (-1.5, 1.5)),
        96,
        chain=((1.0, np.pi / 2),),
        description="a0 = b0 = 0 is a straight line (stage 0); one Baecklund step with "
        "alpha = 1 and theta0 = pi/2 gives the pseudosphere.",
    )
    if tuple(P) != PRESET_NAMES:
        raise RuntimeError(f"PRESET_NAMES {PRESET_NAMES} must list the presets {tuple(P)}")
    return P


@functools.cache
def _presets() -> dict[str, Preset]:
    return _build()


PRESETS: dict[str, Preset]
"""Every preset by name (built on first use: see :data:`PRESET_NAMES`)."""


def __getattr__(name: str):
    # PRESETS is built on first use (see PRESET_NAMES)
    if name == "PRESETS":
        return _presets()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def get_preset(name: str) -> Preset:
    """The preset called ``name``; ValueError listing the names otherwise."""
    try:
        return _presets()[name]
    except KeyError:
        raise ValueError(
            f"unknown preset {name!r}; choose one of {', '.join(PRESET_NAMES)}"
        ) from None
