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

from gpc_verify.core.errors import SpecError
from gpc_verify.design.methods import audit_given, design_theorem1, theorem1_lhs
from gpc_verify.inputs.spec import parse_spec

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

    from gpc_verify.search import cases as FC

    base = FC.Case(A, B, Q, "given", (((0, 1),),), 0.5, (0,), np.array([[1.0, 0.0], [0.0, 1.0]]), 1.0,
                  gamma=GAMMA, K_u=t1.K_u, R=t1.R)
    des = FC.case_design(base)
    assert des.ok and [c.passed for c in des.checks] == [True, True]
    with pytest.raises(SpecError, match="needs K_u, R and gamma"):
        FC.case_design(replace(base, R=None))
    bad = FC.case_design(replace(base, K_u=t1.K_u * (1 + 1e-6)))
    assert [c.passed for c in bad.checks] == [True, False]
    # at 0.99 R the left-hand side is 0.01 (2Q + 0.99 gamma R B B^T R) > 0
    worse = FC.case_design(replace(base, R=0.99 * t1.R, K_u=B.T @ (0.99 * t1.R)))
    assert [c.passed for c in worse.checks] == [False, True]


# --------------------------------------------------------------------------------------
# certificates: the strict variant solves the equation it claims; the reader refuses ragged rows
# --------------------------------------------------------------------------------------


def _fr_to_float(M) -> np.ndarray:
    from fractions import Fraction

    return np.array([[float(Fraction(v)) if isinstance(v, str) else float(v) for v in row] for row in M])


@pytest.mark.parametrize("mode, term", [("scale", lambda d: 2 * (1 + d) * Q),
                                        ("shift", lambda d: 2 * Q + d * np.eye(2))])
def test_strict_certificate_solves_the_equation_it_claims(mode: str, term) -> None:
    from gpc_verify.exact.certificates import certify_theorem1_strict

    delta = 0.1
    cert = certify_theorem1_strict(A, B, Q, GAMMA, delta, mode=mode)
    assert cert.proved
    R = _fr_to_float(cert.to_json()["variables"]["R"])
    res = R @ A + A.T @ R - GAMMA * R @ B @ B.T @ R + term(delta)
    scale = max(np.abs(R @ A).max(), GAMMA * np.abs(R @ B @ B.T @ R).max(), np.abs(Q).max())
    assert np.abs(res).max() <= 1e-3 * scale      # rounding only; another perturbation is off by ~delta
    assert cert.outcome.evidence.details["strict_variant"]["mode"] == mode


def test_user_strict_certificate_solves_its_equation_and_keeps_the_gain(t1) -> None:
    from gpc_verify.exact.design_certificate import certify_spec_design
    from gpc_verify.inputs.spec import parse_spec

    spec = parse_spec({"agent": {"A": A.tolist(), "B": B.tolist()}, "cost": {"Q": Q.tolist()},
                       "design": {"method": "theorem1", "gamma": GAMMA}})
    cert, summary = certify_spec_design(spec, t1)
    assert summary["status"] == "proved"
    delta = summary["variant"]["delta"]
    R = _fr_to_float(cert.to_json()["variables"]["R"])
    res = R @ A + A.T @ R - GAMMA * R @ B @ B.T @ R + 2 * (1 + delta) * Q
    assert np.abs(res).max() <= 0.1 * delta * np.abs(Q).max()
    assert np.abs(B.T @ R - t1.K_u).max() <= 1e-8 * np.abs(t1.K_u).max()


def test_certificate_reader_refuses_ragged_rows(t1) -> None:
    from gpc_verify.exact.certificates import check_certificate
    from gpc_verify.exact.design_certificate import certify_spec_design
    from gpc_verify.inputs.spec import parse_spec

    spec = parse_spec({"agent": {"A": A.tolist(), "B": B.tolist()}, "cost": {"Q": Q.tolist()},
                       "design": {"method": "theorem1", "gamma": GAMMA}})
    data = certify_spec_design(spec, t1)[0].to_json()
    assert check_certificate(data).verdict.value == "proved"
    data["variables"]["R"][1] = data["variables"]["R"][1][:1]
    out = check_certificate(data)
    assert out.evidence.details["status"] == "bad_format" and "variables.R" in out.evidence.details["field"]


@pytest.mark.parametrize("scale, fails", [(1.0, False), (2.0, True)])
def test_corollary_bbt_hypothesis_note(scale: float, fails: bool) -> None:
    from gpc_verify.design.methods import design_corollary1

    d = design_corollary1(A, scale * B, Q, 5.0)
    noted = any("lambda_max(B B^T) <= 1 fails" in n for n in d.notes)
    check = next(c for c in d.checks if "lambda_max(B B^T) <= 1" in c.name)
    assert noted is fails and check.passed is (not fails)


def test_a_pass_within_tolerance_says_so() -> None:
    from gpc_verify.core.verdict import check_ge, check_le

    c = check_ge("Rt >= I/eps", -1.7e-8, 0.0, 1e-7)
    assert c.passed and "within tolerance only" in c.detail and "1.7e-08" in c.detail
    assert "within tolerance" not in check_ge("Rt >= I/eps", 1e-3, 0.0, 1e-7).detail
    c = check_le("lambda_max(BB^T) <= 1", 1 + 1e-13, 1.0, 1e-12, "hypothesis")
    assert c.passed and c.detail.startswith("hypothesis; passes within tolerance only")
    assert not check_le("x", 1.1, 1.0, 1e-12).passed
