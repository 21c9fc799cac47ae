"""Theorem 1's cross-check of its three Riccati solvers: the difference is relative to
``max(1, max|R|)``, so a small R is compared in absolute terms and a large one relatively, and the
check passes exactly up to ``CARE_AGREE_RTOL``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gpc_verify.core.tolerances import CARE_AGREE_RTOL
from gpc_verify.design.methods import solver_agreement_checks


@pytest.mark.parametrize("size", [0.25, 1.0, 5.0])
def test_solver_differences_are_relative_to_the_larger_of_one_and_max_r(size: float) -> None:
    R = np.array([[size, 0.1 * size], [0.1 * size, 0.5 * size]])
    delta = 3e-9
    diffs, checks = solver_agreement_checks(R, R + delta, R - 2 * delta)
    scale = max(1.0, size)
    assert diffs["control_vs_scipy"] == pytest.approx(delta / scale, rel=1e-5)
    assert diffs["control_vs_schur"] == pytest.approx(2 * delta / scale, rel=1e-5)
    assert all(c.passed for c in checks)


@pytest.mark.parametrize("size", [0.25, 4.0])
def test_solver_agreement_passes_just_inside_its_tolerance_and_fails_just_outside(size: float) -> None:
    R = np.diag([size, size / 2])
    scale = max(1.0, size)
    inside = R.copy()
    inside[0, 0] += 0.9 * CARE_AGREE_RTOL * scale
    outside = R.copy()
    outside[0, 0] += 1.1 * CARE_AGREE_RTOL * scale
    _, ok = solver_agreement_checks(R, inside, inside)
    _, bad = solver_agreement_checks(R, outside, inside)
    assert all(c.passed for c in ok)
    assert [c.passed for c in bad] == [False, True]


def test_a_missing_schur_solution_is_a_failed_cross_check() -> None:
    R = np.eye(2)
    diffs, checks = solver_agreement_checks(R, R, None)
    assert math.isinf(diffs["control_vs_schur"])
    assert [c.passed for c in checks] == [True, False]


def test_an_audits_json_record_carries_its_inputs_findings_and_design() -> None:
    """``audit_given(...).to_json()``: the machine record of the audit of given gains (method
    ``given``) names the gamma, mu and epsilon it was run with, the gains, the K_w difference and
    whether some R exists, next to its variants, checks and design."""
    from gpc_verify.design.methods import audit_given

    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    K = [[1.0, 2.0]]
    aud = audit_given(A, B, np.eye(2), K, 3.0, K_w=[[1.0, 2.0], [2.0, 5.0]])
    rec = aud.to_json()
    assert set(rec) == {"form", "gamma", "mu", "epsilon", "K_u", "K_w", "K_w_given", "kw_max_abs_diff",
                        "certificate_exists", "J_star_x0", "variants", "checks", "notes", "settings", "design"}
    assert rec["gamma"] == aud.gamma == 3.0 and rec["mu"] == 0.0 and rec["epsilon"] is None
    assert rec["K_u"] == K and rec["K_w_given"] == [[1.0, 2.0], [2.0, 5.0]]
    assert rec["kw_max_abs_diff"] == pytest.approx(1.0)      # K_u^T K_u = [[1, 2], [2, 4]]
    assert rec["certificate_exists"] is aud.certificate_exists
    assert len(rec["variants"]) == len(aud.variants) and len(rec["checks"]) == len(aud.checks)
    assert rec["design"]["K_u"] == K
