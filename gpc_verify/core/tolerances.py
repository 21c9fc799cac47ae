"""Tolerances of the numeric designs and their a-posteriori checks (Theorems 1-2, Corollaries 1-2,
the audit of given gains), each relative to a stated scale.

One home: the designs (:mod:`gpc_verify.design.methods`, :mod:`gpc_verify.design.audit`), the stabilizing Riccati
solver (:mod:`gpc_verify.design.riccati`) and the checks (:mod:`gpc_verify.design.numeric`) read them from here,
so that a solution is accepted by the same rule wherever it is computed.
"""

from __future__ import annotations

RESIDUAL_RTOL = 1e-8
"""Riccati equation: ||lhs||_F / max(1, ||2Q + mu^2 I||_F, ||RA||_F) <= RESIDUAL_RTOL."""
INEQ_RTOL = 1e-8
"""Non-strict matrix inequalities of designs: lambda_max(lhs) <= INEQ_RTOL * scale."""
AUDIT_RTOL = 1e-7
"""Audit (solver-based certificates): lambda_max(lhs) <= AUDIT_RTOL * scale and
max|B^T R - K_u| <= AUDIT_RTOL * max(1, max|K_u|). Looser than INEQ_RTOL because the
certificate comes from an interior-point solver (Clarabel, default tolerances ~1e-8)."""
SYM_RTOL = 1e-10
"""Symmetry: max|R - R^T| <= SYM_RTOL * max(1, max|R|) (before symmetrizing)."""
POS_RTOL = 1e-12
"""Positive definiteness: lambda_min(R) >= POS_RTOL * max(1, ||R||_2)."""
HURWITZ_RTOL = 1e-9
"""Hurwitz: max Re lambda(A_cl) <= -HURWITZ_RTOL * max(1, ||A_cl||_2)."""
HAMILTONIAN_RTOL = 1e-8
"""An eigenvalue of the Hamiltonian with |Re lambda| <= HAMILTONIAN_RTOL * max(1, ||H||_2)
counts as lying on the imaginary axis."""
X1_COND_MAX = 1e12
"""Ordered-Schur Riccati solution: X1 of the stable subspace must have cond(X1) <= this."""
CARE_AGREE_RTOL = 1e-8
"""python-control, scipy and the ordered-Schur solver must agree to this (relative, max-abs)."""
MARGIN_RTOL = 1e-6
"""Strict LMIs ``M < 0`` are imposed as ``M <= -delta I`` with
``delta = MARGIN_RTOL * max(1, ||A||_2, ||B B^T||_2, ||Q||_2)`` (reported as solver['margin'])."""
POSTERIORI_FRACTION = 0.1
"""A-posteriori strictness: a strict LMI passes when lambda_max <= -POSTERIORI_FRACTION * delta
(the solver may use up to 90 % of the margin as feasibility slack)."""
GAMMA_MAX = 1e6
"""Upper bound on gamma in every LMI where gamma is a variable (keeps the problem bounded)."""
AUDIT_R_MIN = 1e-6
"""Audit: R >= AUDIT_R_MIN * I (R > 0 made explicit)."""
AUDIT_REG_MARGIN = 1e-5
"""Audit margin LMI: objective ``t - AUDIT_REG_MARGIN * max(1, ||A||_2) * trace(R)``."""
AUDIT_REG_J = 1e-6
"""Audit J*_x(0) LMI: objective ``trace(W R) + AUDIT_REG_J * max(1, ||W||_2) * trace(R)``."""
GAMMA_MIN_SEARCH = 1e-6
"""Audit with gamma not given: the bisection searches gamma in [GAMMA_MIN_SEARCH, GAMMA_MAX]."""
GAMMA_BISECT_RTOL = 1e-3
"""Audit with gamma not given: relative accuracy of the smallest certified gamma."""
BBT_TOL = 1e-12
"""Corollaries' hypothesis lambda_max(B B^T) <= 1, to this absolute tolerance."""
