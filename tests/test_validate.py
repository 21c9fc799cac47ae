"""The shared validator: every message names the field, float and exact matrices alike."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from gpc_verify.core.errors import SpecError
from gpc_verify.core.validate import (
    as_matrix,
    check_number,
    check_positive,
    check_shape,
    check_spd,
    check_square,
    check_symmetric,
    check_system,
)


def _field(excinfo: pytest.ExceptionInfo[SpecError]) -> str:
    return excinfo.value.field


def test_shape_messages_name_the_field() -> None:
    with pytest.raises(SpecError, match=r"^agent\.A: must be square, got 2 x 3$") as e:
        check_square("agent.A", np.zeros((2, 3)))
    assert _field(e) == "agent.A"
    with pytest.raises(SpecError, match=r"agent\.B: must be 3 x \? \(d = rows of A\), got 2 x 1"):
        check_shape("agent.B", [[1], [2]], 3, None, context="d = rows of A")
    assert check_shape("inputs.K_u", [[Fraction(1), Fraction(2)]], 1, 2) == (1, 2)


def test_as_matrix_rejects_non_numbers_empty_and_nonfinite() -> None:
    for bad, words in (([[1, "x"]], "matrix of numbers"), ([], "non-empty"), ([[np.inf]], "non-finite"),
                       ([[1, 2], [3]], "matrix of numbers")):
        with pytest.raises(SpecError, match=words) as e:
            as_matrix("cost.Q", bad)
        assert _field(e) == "cost.Q"
    assert as_matrix("x", [[1, 2]], 1, 2).dtype == float


def test_spd_and_symmetry() -> None:
    with pytest.raises(SpecError, match="symmetric"):
        check_spd("cost.Q", np.array([[1.0, 0.5], [0.0, 1.0]]))
    with pytest.raises(SpecError, match="positive definite; smallest eigenvalue is -1"):
        check_spd("cost.Q", np.diag([1.0, -1.0]))
    S = check_spd("cost.Q", np.array([[2.0, 1.0], [1.0 + 1e-14, 2.0]]))
    assert np.array_equal(S, S.T)
    exact = np.array([[Fraction(1), Fraction(1, 3)], [Fraction(1, 3), Fraction(2)]], dtype=object)
    assert check_symmetric("R", exact) is exact
    exact[0, 1] = Fraction(1, 3) + Fraction(1, 10**30)
    with pytest.raises(SpecError, match="exactly"):
        check_symmetric("R", exact)


def test_scalars() -> None:
    assert check_positive("design.gamma", 2) == 2.0
    assert check_positive("agent.lipschitz", 0.0, allow_zero=True) == 0.0
    for bad in (0.0, -1.0, float("nan"), True, "1"):
        with pytest.raises(SpecError) as e:
            check_positive("design.gamma", bad)
        assert _field(e) == "design.gamma"
    with pytest.raises(SpecError, match=">= 0"):
        check_number("agent.lipschitz", -0.5, nonneg=True)


def test_check_system() -> None:
    A, B, Q = check_system([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 1]])
    assert A.shape == (2, 2) and B.shape == (2, 1) and Q.shape == (2, 2)
    with pytest.raises(SpecError, match=r"^cost\.Q: must be 2 x 2 \(as A\), got 3 x 3$"):
        check_system([[0, 1], [0, 0]], [[0], [1]], np.eye(3))
    with pytest.raises(SpecError) as e:
        check_system([[0, 1], [0, 0]], [[0], [1], [2]], np.eye(2))
    assert _field(e) == "agent.B"
