"""Numbers as text: preset formulas as a person writes them, one table format."""

import re

import numpy as np
import pytest

from kviewer.core import PRESETS, Formula
from kviewer.core.presets import breather_data, one_soliton_data, two_soliton_data
from kviewer.core.text import format_number, formula_number, linear, signed, times

NUMBER = re.compile(r"\d+\.?\d*(?:e-?\d+)?")


def formulas():
    for p in PRESETS.values():
        for c in (p.a0, p.b0):
            if isinstance(c, Formula):
                yield p.name, c.expression


@pytest.mark.parametrize("name, text", list(formulas()))
def test_preset_formulas_have_no_float_noise_and_folded_signs(name, text):
    for bad in ("+ -", "- -", "+ +", "*1*", "1*x", "--"):
        assert bad not in text, (name, bad, text)
    for number in NUMBER.findall(text):
        assert len(number.replace(".", "").lstrip("0")) <= 6, (name, number, text)


def test_the_short_formulas_are_the_exact_data():
    # the rounded text denotes the same numbers: compare with the closed forms
    x = np.linspace(0.0, 4.0, 101)
    a0, b0 = one_soliton_data(1.6, -2.0 * (1.6 + 1 / 1.6))
    u = 1.6 * x - 4.45
    np.testing.assert_allclose(a0(x), 2 * 1.6 / np.cosh(u), rtol=1e-13)
    np.testing.assert_allclose(b0(x), 4 * np.arctan(np.exp(x / 1.6 - 4.45)), rtol=1e-13)
    a1, a2 = 0.8, 1.25
    a0, b0 = two_soliton_data(a1, a2, -2.0 * (a1 + 1 / a1), -2.0 * (a2 + 1 / a2))
    K = (a1 + a2) / (a2 - a1)
    G = K * np.sinh((1 / a1 - 1 / a2) / 2 * x) / np.cosh((1 / a1 + 1 / a2) / 2 * x - 4.1)
    np.testing.assert_allclose(b0(x), 4 * np.arctan(G), rtol=1e-13, atol=1e-15)
    a0, b0 = breather_data(0.6, 4.0)
    G = 0.8 / 0.6 * np.sin(0.6 * x) / np.cosh(0.8 * (x - 4.0))
    np.testing.assert_allclose(b0(x), -4 * np.arctan(G), rtol=1e-13, atol=1e-15)
    assert "4.555555" not in a0.expression and "+ -" not in a0.expression


def test_numbers_are_written_short():
    assert formula_number(4.555555555555555) == "(41/9)"
    assert formula_number(-2.0 * (1.6 + 1 / 1.6)) == "-4.45"
    assert formula_number(1.0250000000000001) == "1.025"
    assert formula_number(np.pi) == "3.14159"
    assert linear(1.0, -4.0) == "x - 4" and linear(-0.225, 0.0) == "-0.225*x"
    assert signed(-4.1) == " - 4.1" and signed(0.0) == "" and times(-1.0, "x") == "-x"
    assert format_number(4.555555555555555) == "4.55556"
    assert format_number(-0.0) == "0" and format_number(-1e-9) == "-1e-09"
    assert format_number(0.30000000000000004) == "0.3" and format_number(2.0) == "2"
    with pytest.raises(ValueError, match="finite"):
        formula_number(float("nan"))
