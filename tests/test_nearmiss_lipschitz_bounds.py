"""The rational bounds of a constant's magnitude that the Lipschitz bound of ``f`` divides by
(:func:`gpc_verify.inputs.lipschitz._abs_lower`, ``_abs_upper``) are rigorous: checked against the
exact value (sympy), also where the value is tiny and irrational, so that the rounding margin is
larger than the relative shave."""

from __future__ import annotations

import ast
from fractions import Fraction

import pytest
import sympy as sp

from gpc_verify.inputs import lipschitz as LB

CASES = {"pi/1000000": sp.pi / 10**6, "exp(1)/1000000": sp.E / 10**6, "sin(1)": sp.sin(1), "pi*1000": sp.pi * 1000,
         "atan(1)/1000000/1000000": sp.pi / 4 / 10**12}


@pytest.mark.parametrize("text", list(CASES))
def test_the_bounds_enclose_the_exact_magnitude(text: str) -> None:
    node = ast.parse(text, mode="eval").body
    exact = sp.Abs(CASES[text])
    lo, hi = LB._abs_lower(node), LB._abs_upper(node)
    assert lo is not None and hi is not None
    assert sp.Rational(lo.numerator, lo.denominator) < exact < sp.Rational(hi.numerator, hi.denominator)
    assert hi - lo < Fraction(1, 10**30) * hi + Fraction(1, 10**40)   # tight, not merely valid


def test_an_exact_rational_is_its_own_bound() -> None:
    assert LB._abs_lower(ast.parse("3/7", mode="eval").body) == Fraction(3, 7)
    assert LB._abs_lower(ast.parse("0", mode="eval").body) is None
