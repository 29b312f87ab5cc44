"""Goursat data: the curves a0(x) = phi_x(x, 0) and b0(y) = phi(0, y).

A curve is a small, serialisable object that maps an array of abscissae to an array of
values. Three kinds cover what a user draws or types:

* :class:`Spline`: an interpolating cubic spline through knots (scipy's ``CubicSpline``),
* :class:`Constant`: one value everywhere,
* :class:`Formula`: an expression in ``x`` with numpy functions, parsed safely with
  :mod:`ast` (no ``eval`` of arbitrary code).

Every curve knows its ``breakpoints``: abscissae where it is less smooth than analytic
(spline knots). The smooth reference solver puts its element boundaries there so that
its high order survives piecewise-polynomial data.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = [
    "Constant",
    "Curve",
    "CurveLike",
    "Formula",
    "Spline",
    "as_curve",
    "curve_from_dict",
]


class Curve:
    """Base class: a vectorised real function of one variable."""

    kind: str = ""

    def __call__(self, x: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def breakpoints(self) -> np.ndarray:
        """Abscissae where the curve is not analytic, array of shape (m,)."""
        return np.empty(0)

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Constant(Curve):
    """The constant curve ``x -> value``."""

    value: float
    kind: str = field(default="constant", init=False, repr=False)

    def __post_init__(self) -> None:
        if not math.isfinite(self.value):
            raise ValueError(f"constant curve value must be finite, got {self.value!r}")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.full(np.shape(x), float(self.value))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "constant", "value": float(self.value)}


@dataclass(frozen=True, eq=False)
class Spline(Curve):
    """Cubic spline through knots ``(x[k], y[k])`` (not-a-knot ends, linear for 2 knots).

    Parameters
    ----------
    x, y : sequences of float of the same length m >= 2; ``x`` strictly increasing.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    kind: str = field(default="spline", init=False, repr=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        y = np.asarray(self.y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape:
            raise ValueError("spline knots need equal-length 1-d x and y")
        if len(x) < 2:
            raise ValueError("a spline needs at least 2 knots")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("spline knots must be finite")
        if np.any(np.diff(x) <= 0):
            raise ValueError("spline knot abscissae must be strictly increasing")
        object.__setattr__(self, "x", tuple(map(float, x)))
        object.__setattr__(self, "y", tuple(map(float, y)))
        object.__setattr__(self, "_spline", CubicSpline(x, y, bc_type="not-a-knot"))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self._spline(np.asarray(x, dtype=float))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Spline) and self.x == other.x and self.y == other.y

    def __hash__(self) -> int:
        return hash((self.x, self.y))

    @property
    def breakpoints(self) -> np.ndarray:
        return np.asarray(self.x)

    def with_knot(self, k: int, x: float, y: float) -> Spline:
        """A copy with knot ``k`` moved to ``(x, y)``."""
        xs, ys = list(self.x), list(self.y)
        xs[k], ys[k] = x, y
        return Spline(tuple(xs), tuple(ys))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "spline", "x": list(self.x), "y": list(self.y)}


# --- safe formulas -------------------------------------------------------------------

_FUNCTIONS: dict[str, Callable[..., Any]] = {
    name: getattr(np, name)
    for name in (
        "sin cos tan arcsin arccos arctan arctan2 sinh cosh tanh arcsinh arccosh arctanh "
        "exp log log10 log2 sqrt abs sign floor ceil minimum maximum hypot"
    ).split()
}
_FUNCTIONS.update({"asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2})
_FUNCTIONS["sech"] = lambda t: 1.0 / np.cosh(t)
_CONSTANTS = {"pi": math.pi, "e": math.e, "tau": math.tau}
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.FloorDiv)
_UNARYOPS = (ast.UAdd, ast.USub)


def _check_formula(expression: str) -> ast.Expression:
    """Parse ``expression`` and reject every construct but arithmetic, x, numbers,
    the whitelisted constants and calls of whitelisted numpy functions."""
    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"formula {expression!r} is not valid: {exc.msg}") from None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.Load)) or isinstance(node, _BINOPS + _UNARYOPS):
            continue
        if isinstance(node, ast.BinOp) and isinstance(node.op, _BINOPS):
            continue
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, _UNARYOPS):
            continue
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, (int, float))
            and not isinstance(node.value, bool)
        ):
            continue
        if isinstance(node, ast.Name):
            if node.id == "x" or node.id in _CONSTANTS or node.id in _FUNCTIONS:
                continue
            raise ValueError(
                f"formula {expression!r}: unknown name {node.id!r} "
                f"(use x, {', '.join(sorted(_CONSTANTS))} and numpy functions)"
            )
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS and not node.keywords:
                continue
            raise ValueError(f"formula {expression!r}: only calls of numpy functions are allowed")
        raise ValueError(f"formula {expression!r}: {type(node).__name__} is not allowed")
    return tree


@dataclass(frozen=True, eq=False)
class Formula(Curve):
    """A curve given by an expression in ``x``, e.g. ``"0.5 + 0.3*sin(2*x)"``.

    Only arithmetic, numbers, ``x``, ``pi``, ``e``, ``tau`` and numpy functions such as
    ``sin``, ``exp``, ``arctan``, ``sech`` are accepted; anything else raises ValueError.
    """

    expression: str
    kind: str = field(default="formula", init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.expression, str) or not self.expression.strip():
            raise ValueError("a formula must be a non-empty string")
        tree = _check_formula(self.expression)
        code = compile(tree, "<formula>", "eval")
        object.__setattr__(self, "_code", code)
        probe = self(np.linspace(0.0, 1.0, 3))  # catches e.g. "x(1)" at parse time
        if probe.shape != (3,):
            raise ValueError(f"formula {self.expression!r} does not give one value per x")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        namespace = {"__builtins__": {}, "x": x, **_CONSTANTS, **_FUNCTIONS}
        try:
            with np.errstate(all="ignore"):
                value = eval(self._code, namespace)  # noqa: S307 - tree whitelisted above
        except (TypeError, ValueError, ZeroDivisionError, OverflowError) as exc:
            raise ValueError(f"formula {self.expression!r} failed: {exc}") from None
        return np.broadcast_to(np.asarray(value, dtype=float), x.shape).copy()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Formula) and self.expression == other.expression

    def __hash__(self) -> int:
        return hash(self.expression)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "formula", "expression": self.expression}


@dataclass(frozen=True, eq=False)
class Function(Curve):
    """Wraps any vectorised Python callable (not serialisable)."""

    func: Callable[[np.ndarray], np.ndarray]
    kind: str = field(default="function", init=False, repr=False)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.broadcast_to(np.asarray(self.func(x), dtype=float), x.shape).copy()

    def to_dict(self) -> dict[str, Any]:
        raise TypeError("a curve given by a Python function cannot be saved; use a formula")


CurveLike = Curve | float | int | str | Callable[[np.ndarray], np.ndarray]


def as_curve(obj: CurveLike) -> Curve:
    """Turn a number, formula string, callable or curve into a :class:`Curve`."""
    if isinstance(obj, Curve):
        return obj
    if isinstance(obj, (int, float)) and not isinstance(obj, bool):
        return Constant(float(obj))
    if isinstance(obj, str):
        return Formula(obj)
    if callable(obj):
        return Function(obj)
    raise TypeError(f"cannot use {type(obj).__name__} as a curve")


def curve_from_dict(data: dict[str, Any]) -> Curve:
    """Inverse of ``Curve.to_dict``; raises ValueError for anything malformed."""
    if not isinstance(data, dict):
        raise ValueError("a curve must be a JSON object")
    kind = data.get("kind")
    try:
        if kind == "constant":
            return Constant(float(data["value"]))
        if kind == "spline":
            return Spline(tuple(map(float, data["x"])), tuple(map(float, data["y"])))
        if kind == "formula":
            return Formula(str(data["expression"]))
    except (KeyError, TypeError) as exc:
        raise ValueError(f"malformed {kind} curve: {exc}") from None
    raise ValueError(f"unknown curve kind {kind!r}")
