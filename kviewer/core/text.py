"""Numbers as a person writes them: in tables, tick labels and the formulas of presets.

One place decides how a float becomes text, so that the knot table, the Baecklund table
and the preset formulas agree: at most 6 significant digits, no trailing zeros, no
``-0``, no float noise (``4.555555555555555`` is ``41/9`` in a formula, ``4.55556`` in a
table), and signs folded into sums (``x - 4.1``, never ``x + -4.1``).
"""

from __future__ import annotations

import math
import os
from fractions import Fraction

__all__ = [
    "debug_enabled",
    "format_bytes",
    "format_duration",
    "format_number",
    "formula_number",
    "linear",
    "signed",
    "times",
]


def debug_enabled() -> bool:
    """Whether KVIEWER_DEBUG asks for tracebacks and VTK's own warnings beside kviewer's
    one-line messages."""
    return os.environ.get("KVIEWER_DEBUG", "") not in ("", "0")


def format_bytes(b: float) -> str:
    """A size for a message: ``format_bytes(1.5 * 2**30) == "1.5 GiB"``."""
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if b < 1024 or unit == "PiB":
            return f"{b:.0f} {unit}" if unit == "bytes" else f"{b:.3g} {unit}"
        b /= 1024
    return f"{b:.3g} PiB"  # pragma: no cover - the loop returns at PiB


def format_duration(s: float) -> str:
    """A time for a message: seconds, minutes, hours, days or years."""
    if not math.isfinite(s):
        return "for ever"
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    if s < 86400 * 3:
        return f"{s / 3600:.1f} h"
    if s < 86400 * 365 * 3:
        return f"{s / 86400:.0f} days"
    return f"{s / (86400 * 365):.2g} years"


def format_number(v: float, digits: int = 6) -> str:
    """``v`` with at most ``digits`` significant digits, shortest form (``%g``), and
    ``0`` for minus zero: ``format_number(4.555555555555555) == "4.55556"``."""
    v = float(v)
    if v == 0.0:
        return "0"
    text = f"{v:.{digits}g}"
    return "0" if float(text) == 0.0 else text


def formula_number(v: float) -> str:
    """``v`` short and, where it can be, exact (to 1e-12 relative) for a formula: the
    shortest decimal of up to 8 significant digits (float noise such as
    ``-4.449999999999999`` becomes ``-4.45``), else a fraction of small integers in
    parentheses (``(41/9)``), else rounded to 6 significant digits."""
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"a formula needs a finite number, got {v!r}")
    if v == 0.0:
        return "0"
    tol = 1e-12 * abs(v)
    for d in range(1, 9):
        text = f"{v:.{d}g}"
        if abs(float(text) - v) <= tol:
            return _plain(text)
    f = Fraction(v).limit_denominator(1000)
    if abs(f.numerator / f.denominator - v) <= tol:
        return f"({f.numerator}/{f.denominator})"
    return _plain(f"{v:.6g}")


def _plain(text: str) -> str:
    """``1e-05`` -> ``1e-5``: exponents as a person types them."""
    if "e" in text:
        mant, exp = text.split("e")
        return f"{mant}e{int(exp)}"
    return text


def signed(v: float) -> str:
    """``" + 4.1"`` or ``" - 4.1"``: a term added to what comes before (empty for 0)."""
    if float(v) == 0.0:
        return ""
    return f" {'-' if v < 0 else '+'} {formula_number(abs(v))}"


def times(a: float, expr: str) -> str:
    """``a*expr`` with the factor folded: ``expr`` for 1, ``-expr`` for -1."""
    if a == 1.0:
        return expr
    if a == -1.0:
        return f"-{expr}"
    return f"{formula_number(a)}*{expr}"


def linear(a: float, c: float, var: str = "x") -> str:
    """``a*var + c`` as a person writes it: ``x - 4``, ``1.6*x - 4.45``, ``0.225*x``."""
    if a == 0.0:
        return formula_number(c)
    return times(a, var) + signed(c)
