"""The audit of given gains (``method = "given"``, :func:`gpc_verify.design.audit.audit_given`): the
note that no ``R = R^T > 0`` can have ``B^T R = K_u`` (since ``B^T R B = K_u B`` must then be
symmetric positive definite) appears exactly when ``K_u B`` is not, on both sides of its symmetry
tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from gpc_verify.design.audit import audit_given
from gpc_verify.design.methods import design_theorem1

A = np.array([[0.0, 1.0], [-1.0, 0.5]])
B = np.eye(2)
Q = np.eye(2)
NOTE = "K_u B is not symmetric positive definite"


def _noted(K_u: np.ndarray) -> bool:
    return any(NOTE in n for n in audit_given(A, B, Q, K_u, 5.0).notes)


def test_a_theorem_1_gain_is_not_noted() -> None:
    K_u = design_theorem1(A, B, Q, 5.0).K_u          # B^T R with R > 0: K_u B = R, symmetric PD
    assert not _noted(K_u)


@pytest.mark.parametrize("skew, noted", [(1e-12, False), (1e-6, True), (0.3, True)])
def test_an_asymmetric_k_u_b_is_noted_past_the_tolerance(skew: float, noted: bool) -> None:
    R = design_theorem1(A, B, Q, 5.0).R
    K_u = R + skew * np.array([[0.0, 1.0], [-1.0, 0.0]])   # K_u B = R + skew part
    assert _noted(K_u) is noted


def test_a_symmetric_but_indefinite_k_u_b_is_noted() -> None:
    assert _noted(np.diag([1.0, -0.5]))
    assert not _noted(np.diag([1.0, 0.5]))


@pytest.mark.parametrize("q, epsilon", [(1e-3, 0.5), (1e-4, 0.2)])
def test_the_corollary_bound_on_r_has_the_image_of_the_rt_tolerance(q: float, epsilon: float) -> None:
    """Corollary 1's check R <= epsilon I: its tolerance is the image under inversion of the
    tolerance tau = INEQ_RTOL max(1, ||Rt||_2) of Rt >= I/epsilon, epsilon^2 tau / (1 - epsilon tau),
    on designs whose Rt is large (||Rt|| = 2 and 5), where a tolerance relative to 1 would differ."""
    from gpc_verify.core.tolerances import INEQ_RTOL
    from gpc_verify.design.methods import design_corollary1

    d = design_corollary1(A, np.array([[0.0], [1.0]]), q * np.eye(2), epsilon)
    assert d.ok
    (check,) = [c for c in d.checks if c.name.startswith("R <= epsilon I")]
    norm = float(np.linalg.norm(d.Rtilde, 2))
    assert norm > 1.5
    tau = INEQ_RTOL * norm
    assert check.tolerance == pytest.approx(epsilon**2 * tau / (1 - epsilon * tau), rel=1e-6)
