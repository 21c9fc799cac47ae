"""The matrix conditions of Theorems 1-2 and Corollaries 1-2, written once, on floats and Fractions."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from gpc_verify.design.conditions import audit_lhs, theorem1_lhs, theorem2_lhs, xi_hat, xi_tilde
from gpc_verify.exact.rational import is_negative_definite, to_floats, to_fraction_matrix


def _data(seed: int) -> tuple[np.ndarray, ...]:
    """Random data with few decimals, so that float and exact inputs hold the same rationals."""
    rng = np.random.default_rng(seed)
    d, p = 3, 2
    A = rng.integers(-9, 10, (d, d)) / 4
    B = rng.integers(-9, 10, (d, p)) / 8
    Q = rng.integers(-3, 4, (d, d)) / 16
    Q = Q @ Q.T + np.eye(d) / 2
    R = rng.integers(-3, 4, (d, d)) / 8
    R = R @ R.T + np.eye(d)
    return A, B, Q, R


@pytest.mark.parametrize("seed", range(4))
def test_float_and_exact_evaluations_agree(seed: int) -> None:
    A, B, Q, R = _data(seed)
    Af, Bf, Qf, Rf = (to_fraction_matrix(M) for M in (A, B, Q, R))
    g, mu = 1.5, 0.25
    gq, muq = Fraction(3, 2), Fraction(1, 4)
    K = B.T @ R
    Kq = Bf.T @ Rf
    pairs = [
        (theorem1_lhs(R, A, B, Q, g), theorem1_lhs(Rf, Af, Bf, Qf, gq)),
        (theorem2_lhs(R, A, B, Q, g, mu), theorem2_lhs(Rf, Af, Bf, Qf, gq, muq)),
        (xi_tilde(R, A, B, Q, g), xi_tilde(Rf, Af, Bf, Qf, gq)),
        (xi_hat(R, A, B, Q, g, mu), xi_hat(Rf, Af, Bf, Qf, gq, muq)),
        (audit_lhs("theorem1", A, Q, K, R, g), audit_lhs("theorem1", Af, Qf, Kq, Rf, gq)),
        (audit_lhs("theorem2", A, Q, K, R, g, mu), audit_lhs("theorem2", Af, Qf, Kq, Rf, gq, muq)),
    ]
    for num, exact in pairs:
        assert exact.dtype == object and all(isinstance(v, Fraction) for v in exact.flat)
        assert num.shape == exact.shape
        np.testing.assert_allclose(num, to_floats(exact), rtol=0, atol=1e-12)


def test_schur_complements_of_the_corollaries() -> None:
    """Xi~ < 0 iff Theorem 1's left-hand side at R = Rt^-1 is < 0 (Corollary 1), decided exactly."""
    A, B, Q, R = _data(7)
    A = A - 6 * np.eye(3)  # Hurwitz: Xi~ < 0 for gamma >= 0, not for gamma very negative
    Af, Bf, Qf = (to_fraction_matrix(M) for M in (A, B, Q))
    Rt = to_fraction_matrix(np.linalg.inv(R).round(6))
    Rt = (Rt + Rt.T) / 2
    outcomes = set()
    for gamma in (Fraction(-5000), Fraction(-50), Fraction(0), Fraction(5), Fraction(500)):
        Xi = xi_tilde(Rt, Af, Bf, Qf, gamma)
        # Schur complement of -2Q: A Rt + Rt A^T - gamma BB^T + 2 Rt Q Rt, congruent to Theorem 1's lhs
        S = Af @ Rt + Rt @ Af.T - gamma * (Bf @ Bf.T) + 2 * Rt @ Qf @ Rt
        assert is_negative_definite(Xi) == is_negative_definite(S)
        outcomes.add(is_negative_definite(Xi))
    assert outcomes == {True, False}  # both sides of the equivalence are exercised


def test_audit_form_is_checked() -> None:
    A, B, Q, R = _data(1)
    with pytest.raises(ValueError, match="form"):
        audit_lhs("corollary1", A, Q, B.T @ R, R, 1.0)
