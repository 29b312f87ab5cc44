"""Goursat data: the curves a0(x) = phi_x(x, 0) and b0(y) = phi(0, y).

A curve is a small, serialisable object that maps an array of abscissae to an array of
values. Three kinds cover what a user draws or types:

* :class:`Spline`: an interpolating spline through knots: the cubic (scipy's
  ``CubicSpline``) or a shape-preserving one (``PchipInterpolator``: monotone between
  monotone knots, no overshoot; ``Akima1DInterpolator``: little overshoot, local),
* :class:`Constant`: one value everywhere,
* :class:`Formula`: an expression in ``x`` with numpy functions, parsed safely with
  :mod:`ast` (no ``eval`` of arbitrary code).

Every curve knows its ``breakpoints``: abscissae where it is less smooth than analytic
(spline knots). The smooth reference solver puts its element boundaries there so that
its high order survives piecewise-polynomial data.

Untrusted input. A formula is checked before it is compiled: its length, the depth and
size of its syntax tree, every node against a whitelist, every call against the number
of inputs of its function (so that no extra argument becomes numpy's ``out=``). Numbers
become float64 scalars before anything is evaluated, so ``9**9**9`` is ``inf`` at once
instead of an exact integer power that runs for hours; evaluation works on a copy of x.
Nothing but ValueError leaves the parser or the evaluation. :func:`check_curve` judges a
curve on its whole interval (a dense grid, the breakpoints and the ends), not only at the
samples a solver happens to use, so that a pole between samples is refused.
"""

from __future__ import annotations

import ast
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from .text import format_number

__all__ = [
    "CURVE_BOUND",
    "MAX_FORMULA_DEPTH",
    "MAX_FORMULA_LENGTH",
    "MAX_FORMULA_NODES",
    "MAX_KNOTS",
    "Constant",
    "Curve",
    "CurveLike",
    "Formula",
    "Function",
    "SPLINE_METHODS",
    "Spline",
    "as_curve",
    "check_curve",
    "curve_from_dict",
    "extend_knots",
    "formula_text",
    "kind_of",
    "fit_knots",
    "real_number",
]

MAX_FORMULA_LENGTH = 2000
"""Longest formula accepted, in characters. The presets' longest (the 2-soliton's a0) has
287; the bound is checked before :func:`ast.parse`, whose C parser recurses (1000 unary
minus signs or a 10 000-term sum otherwise raise RecursionError or MemoryError)."""

MAX_FORMULA_DEPTH = 100
"""Deepest syntax tree accepted (the 2-soliton's has depth 13; a sum of k terms has depth
about k). Python's compiler recurses on the tree and fails near depth 1000."""

MAX_FORMULA_NODES = 2000
"""Most syntax-tree nodes accepted (the 2-soliton's a0 has 130). Each node costs one numpy
operation per evaluation, so this bounds the time of one evaluation."""

MAX_KNOTS = 200
"""Most knots a spline read from a file may have. Every knot is an element boundary of
the smooth reference (:mod:`kviewer.core.smooth`), so its cost grows with the square of
the number of knots; a hand-drawn curve has a dozen."""

CURVE_BOUND = 1000.0
"""|a0| and |b0| must stay below this on [0, r]. a0 = phi_x is the rate at which the
asymptotic line y = 0 turns: at 1000 radians per unit length no net of a sensible size
resolves it and the smooth reference could not hold its elements in memory. A larger
value is almost surely a pole: :func:`check_curve` samples densely enough (spacing at most
2 / CURVE_BOUND on intervals up to length 32) that c / (x - p) exceeds the bound near p
for every |c| >= 1."""

_CHECK_POINTS_MIN, _CHECK_POINTS_MAX = 1025, 16385

SPLINE_METHODS = ("cubic", "pchip", "akima")
"""The interpolants a :class:`Spline` may be: ``"cubic"`` (C2, not-a-knot ends; it may
overshoot between knots), ``"pchip"`` (C1, monotone wherever the knots are, never beyond
the range of neighbouring knots) and ``"akima"`` (C1, local: a knot moves the curve only
nearby, little overshoot)."""


def real_number(value: Any, what: str) -> float:
    """``value`` as a float if it is a real number (not a bool, not a string, not complex);
    ValueError otherwise. Python integers too large for a float give ValueError, not
    OverflowError. Non-finite floats are returned as they are."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{what} must be a real number, got {_short(value)}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{what} = {_short(value)} is too large") from None


def _short(value: Any) -> str:
    """A bounded repr for messages (no recursion into deep or huge structures)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**30:
        return f"an integer of {len(str(abs(value))) if abs(value) < 10**4000 else 'many'} digits"
    import reprlib

    r = reprlib.Repr()
    r.maxstring = r.maxother = 60
    r.maxlevel = 3
    return r.repr(value)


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
        value = real_number(self.value, "a constant curve's value")
        if not math.isfinite(value):
            raise ValueError(f"constant curve value must be finite, got {value!r}")
        object.__setattr__(self, "value", value)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.full(np.shape(x), float(self.value))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "constant", "value": float(self.value)}


@dataclass(frozen=True, eq=False)
class Spline(Curve):
    """Spline through knots ``(x[k], y[k])``; linear for 2 knots, extrapolated beyond.

    Parameters
    ----------
    x, y : sequences of float of the same length m >= 2; ``x`` strictly increasing.
    method : one of :data:`SPLINE_METHODS`: ``"cubic"`` (scipy's ``CubicSpline``,
        not-a-knot ends), ``"pchip"`` (``PchipInterpolator``) or ``"akima"``
        (``Akima1DInterpolator``). The breakpoints are the knots for all three.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    method: str = "cubic"
    kind: str = field(default="spline", init=False, repr=False)

    def __post_init__(self) -> None:
        try:
            x = np.asarray(self.x, dtype=float)
            y = np.asarray(self.y, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise ValueError("spline knots must be real numbers") from None
        if x.ndim != 1 or x.shape != y.shape:
            raise ValueError("spline knots need equal-length 1-d x and y")
        if len(x) < 2:
            raise ValueError("a spline needs at least 2 knots")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("spline knots must be finite")
        if np.any(np.diff(x) <= 0):
            raise ValueError("spline knot abscissae must be strictly increasing")
        if not isinstance(self.method, str) or self.method not in SPLINE_METHODS:
            raise ValueError(
                f"unknown spline method {_short(self.method)} (use {', '.join(SPLINE_METHODS)})"
            )
        object.__setattr__(self, "x", tuple(map(float, x)))
        object.__setattr__(self, "y", tuple(map(float, y)))
        # scipy.interpolate is a second to import: only once a spline is made
        from scipy.interpolate import Akima1DInterpolator, CubicSpline, PchipInterpolator

        try:
            with np.errstate(all="ignore"):
                if self.method == "pchip":
                    spline = PchipInterpolator(x, y, extrapolate=True)
                elif self.method == "akima":
                    spline = Akima1DInterpolator(x, y, extrapolate=True)
                else:
                    spline = CubicSpline(x, y, bc_type="not-a-knot")
            finite = np.all(np.isfinite(spline.c))
        except ValueError:
            finite = False
        if not finite:
            raise ValueError(
                "the spline through these knots is not finite (knots too close, too far "
                "apart or too large)"
            )
        object.__setattr__(self, "_spline", spline)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self._spline(np.asarray(x, dtype=float))

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Spline)
            and self.x == other.x
            and self.y == other.y
            and self.method == other.method
        )

    def __hash__(self) -> int:
        return hash((self.x, self.y, self.method))

    @property
    def breakpoints(self) -> np.ndarray:
        return np.asarray(self.x)

    def with_knot(self, k: int, x: float, y: float, var: str = "x") -> Spline:
        """A copy with knot ``k`` (counted from 0) moved to ``(x, y)``; ``var``: what the
        reasons call the abscissa (b0's is y).

        Raises ValueError starting "knot {k + 1}: " (knots counted from 1, as a table
        shows them) if ``x`` or ``y`` is not finite, if ``x`` leaves the interval between
        the neighbouring knots (the abscissae must stay strictly increasing; the reason
        names the interval), or if the spline through the new knots is not finite.
        """
        try:
            x, y = real_number(x, var), real_number(y, "the value")
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError("spline knots must be finite")
            left = self.x[k - 1] if k > 0 else -math.inf
            right = self.x[k + 1] if k + 1 < len(self.x) else math.inf
            if not left < x < right:
                raise ValueError(
                    f"knot abscissae must be strictly increasing ({var} of knot {k + 1} must "
                    f"lie between {left:g} and {right:g})"
                )
            xs, ys = list(self.x), list(self.y)
            xs[k], ys[k] = x, y
            return Spline(tuple(xs), tuple(ys), self.method)
        except ValueError as exc:
            raise ValueError(f"knot {k + 1}: {exc}") from None

    def with_knots(self, x: tuple[float, ...], y: tuple[float, ...]) -> Spline:
        """A spline of the same method through other knots."""
        return Spline(tuple(x), tuple(y), self.method)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": "spline", "x": list(self.x), "y": list(self.y)}
        if self.method != "cubic":  # files of cubic splines stay as they always were
            d["method"] = self.method
        return d


# --- knots for another interval ------------------------------------------------------


def kind_of(curve: Curve) -> str:
    """What a curve editor's kind box shows: the spline method, "formula" or "constant"."""
    return curve.method if isinstance(curve, Spline) else curve.kind


def formula_text(curve: Curve) -> str:
    """A formula field's text: the expression, the constant, or nothing (a spline)."""
    if isinstance(curve, Formula):
        return curve.expression
    if isinstance(curve, Constant):
        return format_number(curve.value, 12)
    return ""


def fit_knots(curve: Curve, lo: float, hi: float) -> Curve:
    """``curve`` with its knots inside [lo, hi]: of the knots beyond an end, the nearest
    moves to that end (taking the curve's value there, so that the curve inside changes
    little) and the others are dropped. A curve without knots, or with all of them inside,
    is returned as it is (:func:`extend_knots` covers an interval beyond the knots)."""
    if not isinstance(curve, Spline) or (curve.x[0] >= lo and curve.x[-1] <= hi):
        return curve
    gap = 1e-3 * (hi - lo)  # as close as a dragged knot comes to its neighbour
    knots = [(x, y) for x, y in zip(curve.x, curve.y) if lo <= x <= hi]
    if curve.x[0] < lo and not (knots and knots[0][0] == lo):
        knots = [(lo, float(curve(lo)))] + [k for k in knots if k[0] > lo + gap]
    if curve.x[-1] > hi and not (knots and knots[-1][0] == hi):
        knots = [k for k in knots if k[0] < hi - gap] + [(hi, float(curve(hi)))]
    if len(knots) < 2:  # the interval lies between two knots, or beyond them all
        knots = [(lo, float(curve(lo))), (hi, float(curve(hi)))]
    xs, ys = zip(*knots)
    return curve.with_knots(xs, ys)


def _fold(t: np.ndarray, a: float, b: float) -> np.ndarray:
    """``t`` folded into [a, b] by reflections at a and b (a triangle wave of period
    2 (b - a)): the abscissa of [a, b] whose value the mirrored curve takes at t."""
    span = b - a
    u = np.mod(np.asarray(t, dtype=float) - a, 2.0 * span)
    return a + np.where(u <= span, u, 2.0 * span - u)


def extend_knots(curve: Curve, lo: float, hi: float) -> Curve:
    """``curve`` with knots that cover [lo, hi]: beyond an end of its knots, a spline
    continues as its mirror image in that end.

    The knots are reflected at the end knot, x -> 2 x_end - x, with their values (and
    reflected again at the far knot when the new side is longer than the knots' span),
    and one more knot on ``lo`` (``hi``) takes the mirrored curve's value there. So the
    old knots stay as they are, the new side has the old knots' spacing (handles to edit
    where the user edits anyway), the curve meets its mirror image smoothly (with zero
    slope at the end) and its values stay within the range they had: a cubic spline
    extrapolated instead grows like the cube of the distance (the generic b0 reaches
    about -22 at y = -4). A formula or a constant has its own values beyond and is
    returned as it is, as is a spline whose knots already cover [lo, hi].

    Parameters
    ----------
    curve : the curve.
    lo, hi : the interval, lo < hi.

    Returns
    -------
    The curve, or a :class:`Spline` of the same method through the old knots and the new
    ones (at most :data:`MAX_KNOTS` in all: beyond, every k-th new knot is kept).

    >>> s = Spline((0.0, 1.0, 2.0), (1.0, 0.5, 0.75))
    >>> t = extend_knots(s, -2.0, 2.0)
    >>> t.x, t.y
    ((-2.0, -1.0, 0.0, 1.0, 2.0), (0.75, 0.5, 1.0, 0.5, 0.75))
    """
    if not isinstance(curve, Spline):
        return curve
    x, y = np.asarray(curve.x), np.asarray(curve.y)
    a, b = x[0], x[-1]
    if lo >= a and hi <= b:
        return curve
    span = b - a
    gap = 1e-3 * (max(hi, b) - min(lo, a))  # as close as a dragged knot comes to another
    sides = []
    for end, new_end, sign in ((a, lo, -1.0), (b, hi, 1.0)):
        reach = sign * (new_end - end)
        if reach <= 0:
            sides.append(([], []))
            continue
        # the images of the knots in the copies 1, 2, ... of [a, b] unfolded beyond `end`
        px, py = [], []
        for r in range(1, int(math.ceil(reach / span)) + 1):
            base = end + sign * (r - 1) * span
            # odd copies mirror the knots at the copy's first end, even ones repeat them
            d = (x - end) if end == a else (end - x)
            if r % 2 == 1:
                px.append(base + sign * d)
            else:
                px.append(base + sign * (span - d))
            py.append(y)
        px, py = np.concatenate(px), np.concatenate(py)
        inner = (sign * (px - end) > gap) & (sign * (new_end - px) > -gap)
        order = np.argsort(sign * px[inner])  # outwards from the end
        px, py = list(px[inner][order]), list(py[inner][order])
        keep = [k for k in range(len(px)) if k == 0 or abs(px[k] - px[k - 1]) > gap]
        px, py = [px[k] for k in keep], [float(py[k]) for k in keep]  # a copy's first
        if px and abs(px[-1] - new_end) <= gap:  # knot is the one before's last
            px[-1] = new_end  # an image on the new end: exactly there, with its value
        else:
            px.append(new_end)
            py.append(float(curve(_fold(new_end, a, b))))
        sides.append((px, py))
    room = MAX_KNOTS - len(x)
    new = len(sides[0][0]) + len(sides[1][0])
    if new > room:  # every k-th image outwards from the end, and the new end
        k = int(math.ceil(new / max(room - 2, 1)))
        sides = [(px[k - 1 : -1 : k] + px[-1:], py[k - 1 : -1 : k] + py[-1:]) for px, py in sides]
    xs = np.concatenate([sides[0][0], x, sides[1][0]])
    ys = np.concatenate([sides[0][1], y, sides[1][1]])
    order = np.argsort(xs)
    return curve.with_knots(tuple(map(float, xs[order])), tuple(map(float, ys[order])))


# --- safe formulas -------------------------------------------------------------------


def _sech(t):
    return 1.0 / np.cosh(t)


# name -> (function, number of inputs); every call must pass exactly that many
_FUNCTIONS: dict[str, tuple[Callable[..., Any], int]] = {
    name: (getattr(np, name), getattr(np, name).nin)
    for name in (
        "sin cos tan arcsin arccos arctan arctan2 sinh cosh tanh arcsinh arccosh arctanh "
        "exp log log10 log2 sqrt abs sign floor ceil minimum maximum hypot"
    ).split()
}
_FUNCTIONS.update(
    {
        "asin": (np.arcsin, 1),
        "acos": (np.arccos, 1),
        "atan": (np.arctan, 1),
        "atan2": (np.arctan2, 2),
        "sech": (_sech, 1),
    }
)
_CONSTANTS = {"pi": math.pi, "e": math.e, "tau": math.tau}
_VARIABLES = ("x", "y")  # the argument: x for a0(x), y for b0(y), either for either
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.FloorDiv)
_UNARYOPS = (ast.UAdd, ast.USub)
_NAMESPACE = {
    "__builtins__": {},
    **{k: np.float64(v) for k, v in _CONSTANTS.items()},
    **{k: f for k, (f, _) in _FUNCTIONS.items()},
}


def _tree_size(tree: ast.AST) -> tuple[int, int]:
    """(depth, number of nodes) of a syntax tree, without recursion."""
    stack, depth, count = [(tree, 1)], 0, 0
    while stack:
        node, d = stack.pop()
        depth, count = max(depth, d), count + 1
        if depth > MAX_FORMULA_DEPTH or count > MAX_FORMULA_NODES:
            break
        stack.extend((child, d + 1) for child in ast.iter_child_nodes(node))
    return depth, count


def _check_formula(expression: str) -> tuple[ast.Expression, dict[str, np.float64]]:
    """Parse ``expression``, reject every construct but arithmetic, x, numbers, the
    whitelisted constants and calls of whitelisted numpy functions with their exact
    number of inputs, and return the tree with every number replaced by a name bound to
    a float64 scalar (the returned dict), ready to compile."""
    text = expression.strip()
    if len(text) > MAX_FORMULA_LENGTH:
        raise ValueError(
            f"formula of {len(text)} characters is too long (at most {MAX_FORMULA_LENGTH})"
        )
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"formula {_short(expression)} is not valid: {exc.msg}") from None
    except (RecursionError, MemoryError):
        raise ValueError(f"formula {_short(expression)} is nested too deeply") from None
    depth, count = _tree_size(tree)
    if depth > MAX_FORMULA_DEPTH or count > MAX_FORMULA_NODES:
        raise ValueError(
            f"formula {_short(expression)} is too complex (at most depth {MAX_FORMULA_DEPTH} "
            f"and {MAX_FORMULA_NODES} terms)"
        )
    calls = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS):
                raise ValueError(
                    f"formula {_short(expression)}: only calls of numpy functions are allowed"
                )
            name, nin = node.func.id, _FUNCTIONS[node.func.id][1]
            if node.keywords or len(node.args) != nin:
                raise ValueError(
                    f"formula {_short(expression)}: {name} takes exactly {nin} "
                    f"argument{'s' if nin > 1 else ''}"
                )
            calls.add(id(node.func))
    constants: dict[str, np.float64] = {}
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.Load, ast.Call)):
            continue
        if isinstance(node, _BINOPS + _UNARYOPS):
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
            if node.id in _FUNCTIONS:
                if id(node) in calls:
                    continue
                raise ValueError(
                    f"formula {_short(expression)}: {node.id} must be called, {node.id}(x)"
                )
            if node.id in _VARIABLES or node.id in _CONSTANTS:
                continue
            raise ValueError(
                f"formula {_short(expression)}: unknown name {node.id!r} "
                f"(use x or y, {', '.join(sorted(_CONSTANTS))} and numpy functions)"
            )
        raise ValueError(f"formula {_short(expression)}: {type(node).__name__} is not allowed")

    class _Floats(ast.NodeTransformer):  # depth bounded above, so the recursion is too
        def visit_Constant(self, node: ast.Constant) -> ast.AST:
            name = f"_c{len(constants)}"
            try:
                value = float(node.value)
            except OverflowError:  # an integer literal beyond float64
                value = math.inf
            constants[name] = np.float64(value)
            return ast.copy_location(ast.Name(id=name, ctx=ast.Load()), node)

    tree = ast.fix_missing_locations(_Floats().visit(tree))
    return tree, constants


@dataclass(frozen=True, eq=False)
class Formula(Curve):
    """A curve given by an expression in ``x``, e.g. ``"0.5 + 0.3*sin(2*x)"``; ``y`` is
    the same argument by another name (b0 is a function of y: ``"0.6 + 0.1*y"``).

    Only arithmetic, numbers, ``x`` or ``y``, ``pi``, ``e``, ``tau`` and numpy functions such as
    ``sin``, ``exp``, ``arctan``, ``sech`` are accepted, each function with its exact
    number of inputs; anything else raises ValueError. Evaluation is in float64
    (``(-8)**(1/3)`` is NaN, ``10**400`` is inf): values may be non-finite, and
    :func:`check_curve` refuses them on the interval where the curve is used. A formula
    without its argument must be finite.
    """

    expression: str
    kind: str = field(default="formula", init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.expression, str) or not self.expression.strip():
            raise ValueError("a formula must be a non-empty string")
        tree, constants = _check_formula(self.expression)
        try:
            code = compile(tree, "<formula>", "eval")
        except (RecursionError, MemoryError, SyntaxError, ValueError):  # pragma: no cover
            raise ValueError(f"formula {_short(self.expression)} cannot be compiled") from None
        object.__setattr__(self, "_code", code)
        object.__setattr__(self, "_namespace", {**_NAMESPACE, **constants})
        probe = self(np.linspace(0.0, 1.0, 3))
        if probe.shape != (3,):  # pragma: no cover - broadcast in __call__
            raise ValueError(f"formula {_short(self.expression)} does not give one value per x")
        uses_x = any(isinstance(n, ast.Name) and n.id in _VARIABLES for n in ast.walk(tree))
        if not uses_x and not np.all(np.isfinite(probe)):
            raise ValueError(
                f"formula {_short(self.expression)} is not finite (its value is {probe[0]})"
            )

    def __call__(self, x: np.ndarray) -> np.ndarray:
        try:
            x = np.array(x, dtype=float)  # a copy: nothing can write into the caller's x
            with np.errstate(all="ignore"):
                value = eval(self._code, {**self._namespace, "x": x, "y": x})  # noqa: S307
            value = np.asarray(value)
            if value.dtype.kind == "c":  # pragma: no cover - float64 operations stay real
                raise ValueError("complex values")
            return np.broadcast_to(value.astype(float, copy=False), x.shape).copy()
        except (ArithmeticError, TypeError, ValueError, MemoryError, RecursionError) as exc:
            raise ValueError(f"formula {_short(self.expression)} failed: {exc}") from None

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Formula) and self.expression == other.expression

    def __hash__(self) -> int:
        return hash(self.expression)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "formula", "expression": self.expression}


@dataclass(frozen=True, eq=False)
class Function(Curve):
    """Wraps any vectorised Python callable (not serialisable).

    The callable gets a copy of x (it may write into it) and must return real values,
    one per x or one for all; anything it raises, and complex or non-numeric values,
    become ValueError.
    """

    func: Callable[[np.ndarray], np.ndarray]
    kind: str = field(default="function", init=False, repr=False)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.array(x, dtype=float)
        try:
            value = np.asarray(self.func(x.copy()))
        except Exception as exc:
            raise ValueError(f"the curve's function raised {type(exc).__name__}: {exc}") from exc
        if value.dtype.kind == "c":
            raise ValueError("the curve's function gives complex values; it must be real")
        if value.dtype.kind not in "biuf":
            raise ValueError(f"the curve's function gives {value.dtype} values, not numbers")
        try:
            return np.broadcast_to(value.astype(float), x.shape).copy()
        except ValueError:
            raise ValueError(
                f"the curve's function gives an array of shape {value.shape}, "
                f"not one value per x (shape {x.shape})"
            ) from None

    def to_dict(self) -> dict[str, Any]:
        raise TypeError("a curve given by a Python function cannot be saved; use a formula")


CurveLike = Curve | float | int | str | Callable[[np.ndarray], np.ndarray]


def as_curve(obj: CurveLike) -> Curve:
    """Turn a number, formula string, callable or curve into a :class:`Curve`;
    ValueError for anything else."""
    if isinstance(obj, Curve):
        return obj
    if isinstance(obj, numbers.Real) and not isinstance(obj, (bool, np.bool_)):
        return Constant(real_number(obj, "a constant curve"))
    if isinstance(obj, str):
        return Formula(obj)
    if callable(obj):
        return Function(obj)
    raise ValueError(
        f"cannot use {type(obj).__name__} as a curve (give a number, a formula or a function)"
    )


def curve_from_dict(data: Any) -> Curve:
    """Inverse of ``Curve.to_dict``, strict about types (a number is a real number, not a
    bool or a string; at most :data:`MAX_KNOTS` knots); ValueError for anything else."""
    if not isinstance(data, dict):
        raise ValueError("a curve must be a JSON object")
    kind = data.get("kind")
    fields_of = {"constant": {"value"}, "spline": {"x", "y"}, "formula": {"expression"}}
    optional = {"spline": {"method"}}
    if not isinstance(kind, str) or kind not in fields_of:
        raise ValueError(f"unknown curve kind {_short(kind)}")
    missing = fields_of[kind] - set(data)
    if missing:
        raise ValueError(f"malformed {kind} curve: no {', '.join(sorted(missing))}")
    extra = set(data) - fields_of[kind] - optional.get(kind, set()) - {"kind"}
    if extra:
        raise ValueError(f"malformed {kind} curve: unknown field {_short(sorted(extra)[0])}")
    if kind == "constant":
        return Constant(real_number(data["value"], "a constant curve's value"))
    if kind == "formula":
        if not isinstance(data["expression"], str):
            raise ValueError("a formula's expression must be a string")
        return Formula(data["expression"])
    xs, ys = data["x"], data["y"]
    if not (isinstance(xs, list) and isinstance(ys, list)):
        raise ValueError("a spline's x and y must be lists of numbers")
    if len(xs) > MAX_KNOTS or len(ys) > MAX_KNOTS:
        raise ValueError(
            f"a spline may have at most {MAX_KNOTS} knots, got {max(len(xs), len(ys))}"
        )
    method = data.get("method", "cubic")
    if not isinstance(method, str) or method not in SPLINE_METHODS:
        raise ValueError(
            f"unknown spline method {_short(method)} (use {', '.join(SPLINE_METHODS)})"
        )
    return Spline(
        tuple(real_number(v, "a knot's x") for v in xs),
        tuple(real_number(v, "a knot's value") for v in ys),
        method,
    )


# --- judging a curve on its interval ---------------------------------------------------


def check_curve(
    curve: Curve,
    lo: float,
    hi: float,
    name: str = "the curve",
    bound: float = CURVE_BOUND,
    var: str = "x",
) -> float:
    """Judge ``curve`` on the whole interval [lo, hi]; return max |curve| there.

    The curve is evaluated on a grid of spacing at most 2 / bound (between 1025 and 16385
    points), its breakpoints inside the interval and both ends. ValueError if a value is
    not finite ("a0 is not finite at x = 2") or beyond ``bound`` in absolute value
    ("a0 = 1.2e+03 near x = 2: a pole?"). Curves whose values are fixed (constants,
    formulas, splines) are judged once per interval and remembered.
    """
    if isinstance(curve, (Constant, Formula, Spline)):
        return _check_cached(curve, float(lo), float(hi), name, float(bound), var)
    return _check(curve, float(lo), float(hi), name, float(bound), var)


@lru_cache(maxsize=64)
def _check_cached(curve: Curve, lo: float, hi: float, name: str, bound: float, var: str) -> float:
    return _check(curve, lo, hi, name, bound, var)


def _check(curve: Curve, lo: float, hi: float, name: str, bound: float, var: str) -> float:
    if isinstance(curve, Constant):
        x, v = np.array([lo]), np.array([curve.value])
    else:
        m = (hi - lo) * bound / 2 + 1
        m = int(min(max(m, _CHECK_POINTS_MIN), _CHECK_POINTS_MAX))
        x = np.linspace(lo, hi, m)
        bp = np.asarray(curve.breakpoints, dtype=float)
        bp = bp[(bp > lo) & (bp < hi)]
        if len(bp):
            x = np.union1d(x, bp)
        v = np.asarray(curve(x), dtype=float)
        if v.shape != x.shape:
            raise ValueError(f"{name} must give one value per {var}")
    finite = np.isfinite(v)
    if not finite.all():
        bad = x[~finite][0]
        raise ValueError(f"{name} is not finite at {var} = {bad:g}")
    big = np.abs(v)
    k = int(np.argmax(big))
    if big[k] > bound:
        typical = float(np.median(big))
        if big[k] > 10 * max(typical, 1.0):
            raise ValueError(
                f"{name} = {v[k]:.3g} near {var} = {x[k]:g}: a pole? "
                f"(|{name}| must stay below {bound:g} on [{lo:g}, {hi:g}])"
            )
        raise ValueError(
            f"|{name}| reaches {big[k]:.3g} at {var} = {x[k]:g}; it must stay below {bound:g} "
            f"on [{lo:g}, {hi:g}]"
        )
    return float(big[k])
