"""T1.gamma.cost-weight (the cost weight gamma K_w grows with gamma): its exact scalar
counterexample is computed, not stated. For a = -1, b = 1, q = 1/2 the scalar ARE
2 a r - gamma b^2 r^2 + 2 q = 0 has the positive roots r = 1/3 (gamma = 3) and r = 1/4 (gamma = 8),
worked out by hand here, and gamma K_w = gamma r^2 b^2 = 1/3 < 1/2."""

from __future__ import annotations

from gpc_verify.claims.ledger import Context
from gpc_verify.core.verdict import Verdict
from gpc_verify.proofs.xi import theorem1_gamma as T


def test_the_exact_part_refutes_with_the_hand_computed_roots() -> None:
    out = T.check_gamma_cost_weight(Context(profile="ci"))
    exact = out.evidence.details["parts"]["exact scalar"]
    assert exact["verdict"] == Verdict.REFUTED.value
    ce = exact["counterexample"]
    assert ce["R"] == {"3": "1/3", "8": "1/4"}
    assert ce["gamma K_w"] == {"3": "1/3", "8": "1/2"}
    assert out.verdict == Verdict.REFUTED


def test_loewner_decrease_tolerates_round_off_relative_to_the_larger_of_one_and_max_m1() -> None:
    """The monotonicity checks of R, K_w and gamma K_w in gamma accept ``M1 - M2`` with
    ``lambda_min >= -tol * max(1, max|M1|)`` and report anything below, with its eigenvalue."""
    import numpy as np

    tol = 1e-8
    for size in (0.25, 5.0):
        scale = max(1.0, size)
        M1 = np.diag([size, size / 2])
        assert T._loewner_decrease(M1, M1 + np.diag([0.5 * tol * scale, 0.0]), tol, "lam") is None
        bad = T._loewner_decrease(M1, M1 + np.diag([2 * tol * scale, 0.0]), tol, "lam", {"k": 1})
        assert bad is not None and bad["k"] == 1 and -3 * tol * scale < bad["lam"] < -tol * scale
