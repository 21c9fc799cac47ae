"""Near-miss tests: each would pass if the check it targets were loosened or inverted.

* a certified gain perturbed by 1e-4 fails the audit of given gains (``design.audit_given``);
* an ``R`` violating Theorem 1's inequality by 1e-4 (relative) fails the audit's direct check;
* a 1 %-asymmetric ``design.R`` is refused by the spec reader;
* the falsifier's given-gain design refuses incomplete cases and reports failing checks.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from gpc_verify.design import audit_given, design_theorem1, theorem1_lhs
from gpc_verify.errors import SpecError
from gpc_verify.spec import parse_spec

A = np.array([[0.0, 1.0], [-1.0, 0.5]])
B = np.array([[0.0], [1.0]])
Q = np.eye(2)
GAMMA = 2.0


@pytest.fixture(scope="module")
def t1():
    return design_theorem1(A, B, Q, GAMMA)


def _given(audit):
    return next(v for v in audit.variants if v.name == "given R")


def test_certified_gain_passes_and_a_1e4_perturbation_fails(t1) -> None:
    assert t1.ok
    exact = audit_given(A, B, Q, t1.K_u, GAMMA, R=t1.R)
    assert _given(exact).certificate
    bumped = t1.K_u + 1e-4 * np.abs(t1.K_u).max()
    audit = audit_given(A, B, Q, bumped, GAMMA, R=t1.R)
    v = _given(audit)
    assert not v.certificate
    failed = [c.name for c in v.checks if not c.passed]
    assert any("K_u" in n for n in failed), failed


def test_inequality_violated_by_1e4_fails_the_direct_check(t1) -> None:
    # raise Q until Theorem 1's left-hand side at the design's R has lambda_max = +1e-4 (relative)
    R = t1.R
    scale = max(np.abs(R @ A + A.T @ R).max(), GAMMA * np.abs(R @ B @ B.T @ R).max(), 2 * np.abs(Q).max())
    lam0 = np.max(np.linalg.eigvalsh(theorem1_lhs(R, A, B, Q, GAMMA)))
    delta = (1e-4 * scale - lam0) / 2
    Q2 = Q + delta * np.eye(2)
    lhs = theorem1_lhs(R, A, B, Q2, GAMMA)
    assert 0.9e-4 < np.max(np.linalg.eigvalsh(lhs)) / scale < 1.1e-4
    audit = audit_given(A, B, Q2, t1.K_u, GAMMA, R=t1.R)
    v = _given(audit)
    assert not v.certificate
    assert [c.name for c in v.checks if not c.passed], [(c.name, c.passed) for c in v.checks]
    assert _given(audit_given(A, B, Q - 1e-4 * scale * np.eye(2), t1.K_u, GAMMA, R=t1.R)).certificate


BASE = {
    "agent": {"A": A.tolist(), "B": B.tolist()},
    "cost": {"Q": Q.tolist()},
    "design": {"method": "given", "gamma": GAMMA, "K_u": [[1.0, 1.0]]},
}


@pytest.mark.parametrize("skew, ok", [(0.0, True), (1e-12, True), (1e-2, False), (1e-6, False)])
def test_asymmetric_design_R_is_refused(skew: float, ok: bool) -> None:
    doc = copy.deepcopy(BASE)
    doc["design"]["R"] = [[2.0, 0.5], [0.5 * (1 + skew), 1.0]]
    if ok:
        assert parse_spec(doc).design.R is not None
    else:
        with pytest.raises(SpecError, match=r"design\.R.*symmetric"):
            parse_spec(doc)


def test_falsifier_given_design_checks(t1) -> None:
    from dataclasses import replace

    from gpc_verify import falsify as F

    base = F.Case(A, B, Q, "given", (((0, 1),),), 0.5, (0,), np.array([[1.0, 0.0], [0.0, 1.0]]), 1.0,
                  gamma=GAMMA, K_u=t1.K_u, R=t1.R)
    des = F.case_design(base)
    assert des.ok and [c.passed for c in des.checks] == [True, True]
    with pytest.raises(SpecError, match="needs K_u, R and gamma"):
        F.case_design(replace(base, R=None))
    bad = F.case_design(replace(base, K_u=t1.K_u * (1 + 1e-6)))
    assert [c.passed for c in bad.checks] == [True, False]
    worse = F.case_design(replace(base, R=0.99 * t1.R, K_u=B.T @ (0.99 * t1.R)))   # lhs = 0.01 (2Q + 0.99 gamma R B B^T R) > 0
    assert [c.passed for c in worse.checks] == [False, True]
