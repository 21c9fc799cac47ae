"""Near-miss tests of the spec inputs: the exact symbolic Lipschitz bound of eq. (22)'s ``f``
(its literals, its rounding just inside and just outside the declared constant)."""

from __future__ import annotations

import pytest

from gpc_verify.inputs.lipschitz import check_declared
from gpc_verify.inputs.model import Nonlinearity


def _status(expr: str, mu: float) -> str:
    return check_declared(Nonlinearity.parse([expr], mu, 1), n_pairs=100, n_local=0).status


@pytest.mark.parametrize("expr, mu", [
    ("1e-32*x1", 1e-33),                     # a tiny coefficient is not zero
    ("1e-40*sin(x1)", 1e-41),
    ("sin(x1)/0.3333333333333333", 3.0),     # the literal, not 1/3: the constant exceeds 3
    ("1.4142135623730951*x1", 1.414213562373095),   # the literal, not sqrt(2)
])
def test_a_literal_enters_the_symbolic_bound_as_its_decimal(expr: str, mu: float) -> None:
    """Theorem 2's ``||f(x) - f(y)|| <= mu ||x - y||`` is never *proved* for an ``f`` whose
    Lipschitz constant (the literal's exact value) exceeds the declared ``mu``."""
    assert _status(expr, mu) != "proved"


@pytest.mark.parametrize("expr, mu", [("0.1*sin(x1)", 0.1), ("sin(x1)/0.5", 2.0), ("1e-32*x1", 1e-32),
                                      ("1.4142135623730951*x1", 1.4142135623730951)])
def test_a_literal_at_the_declared_constant_is_proved(expr: str, mu: float) -> None:
    assert _status(expr, mu) == "proved"


@pytest.mark.parametrize("expr, proved", [
    # an irrational constant 1.5e-40 (relative) below mu = 2: within the bound's rounding of
    # 1e-40 relative, it is proved
    ("2*exp(-1.5e-40)*sin(x1)", True),
    ("sin(x1)/(0.5*exp(1.5e-40))", True),
    # just above mu: never proved
    ("2*exp(1e-45)*sin(x1)", False),
    ("sin(x1)/(0.5*exp(-1e-45))", False),
])
def test_the_rounded_bound_of_an_irrational_constant_just_inside_and_outside(expr: str, proved: bool) -> None:
    """The bound of a constant that is not rational (50-digit value) is rounded outwards by
    1e-40 relative: a constant 1.5e-40 below the declared mu is proved, one above it never is."""
    assert (_status(expr, 2.0) == "proved") is proved
