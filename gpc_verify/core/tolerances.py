"""Every tunable tolerance and threshold of the suite, each with the scale it is relative to.

The numeric designs and their a-posteriori checks (Theorems 1-2, Corollaries 1-2, the audit of given
gains) come first: the designs (:mod:`gpc_verify.design.methods`, :mod:`gpc_verify.design.audit`), the
stabilizing Riccati solver (:mod:`gpc_verify.design.riccati`) and the checks
(:mod:`gpc_verify.design.numeric`) read them from here, so that a solution is accepted by the same rule
wherever it is computed. Then the tolerances of the inputs, the exact certificates, the boundary of
consensus, the reports and the paper's deciders. One home, so that a reviewer finds and tunes every
tolerance in one file; the modules that use a tolerance import it from here.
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

# -- the falsifier's margins and searches (gpc_verify.search.margins, .properties, .falsify) ---------

J_TOL = 1e-6
"""Relative tolerance of the J_x <= J* margins (Theorems 1-2, Corollaries 1-2): the accumulators are
ODE states integrated with rtol 1e-9, so a relative violation below 1e-6 is not counted."""
V_TOL = 1e-7
"""Relative tolerance of V's monotonicity (eq. (10); V is recomputed from the state): of V(0)."""
V_BOOKKEEPING_TOL = 1e-8
"""Relative tolerance of the V-jump bookkeeping against the independent formula: of V(0)."""
VDOT_TOL = 1e-9
"""Relative tolerance of dV/dt <= 0 (proof of Theorem 1): of max |dV/dt| over the run."""
IDENTITY_TOL = 1e-8
"""Relative tolerance of the identity "vdot_formula = vdot_actual" (the expression after (13)):
of max |dV/dt| over the run."""
CONSENSUS_THRESHOLD = 1e-2
"""Consensus: the disagreement at the horizon must be <= CONSENSUS_THRESHOLD * the initial one."""
NON_DECAY_RATIO = 0.99
"""Consensus: a run whose disagreement envelope over the last quarter of the horizon is below
NON_DECAY_RATIO times that over the quarter before is still decaying ("too short" to decide)."""
WEIGHT_CAP = 1e6
"""The cap of the claim ``weights_bounded``: the adaptive weights must stay below it."""
SIM_TIME_LIMIT = 8.0
"""Wall-clock limit (seconds) of one simulation in a search; stiff cases are abandoned and counted
inconclusive (a deterministic budget, gpc_verify.core.budget, replaces it when set)."""
CONVERGED_RATIO = 1e-4
"""A run is "converged" (the tails of the infinite-horizon integrals negligible) when its
disagreement at the horizon is below this fraction of the initial one."""
TINY = 1e-300
"""Floor of the scales the relative margins divide by (keeps a zero scale from dividing by zero)."""

# --------------------------------------------------------------------------- inputs
INPUT_SYMMETRY_RTOL = 1e-12
"""A float matrix of a spec or a call is symmetric when ``max|M - M^T| <= INPUT_SYMMETRY_RTOL * max(1, max|M|)``
(:mod:`gpc_verify.core.validate`)."""
LIPSCHITZ_RATIO_RTOL = 1e-6
"""The attack on a declared Lipschitz constant (:mod:`gpc_verify.inputs.lipschitz`): a sampled ratio
``|f(x) - f(y)| / |x - y|`` counts as a violation when it exceeds
``mu (1 + LIPSCHITZ_RATIO_RTOL) + LIPSCHITZ_RATIO_ATOL`` in floating point and the excess is confirmed in
50-digit arithmetic."""
LIPSCHITZ_RATIO_ATOL = 1e-9
"""Absolute part of the violation threshold of :data:`LIPSCHITZ_RATIO_RTOL`."""

# --------------------------------------------------------------------------- exact certificates
TIGHT_MARGIN_RTOL = 1e-9
"""A numeric margin of a certificate's claim with ``|margin| <= TIGHT_MARGIN_RTOL * scale`` (scale: the size
of the matrix) counts as "no strict margin" (:mod:`gpc_verify.exact.certificates`)."""
STRICT_GAIN_RTOL = 1e-8
"""Largest relative distance ``max|K_cert - K_design| / max|K_design|`` of the gain of a certified strict
variant of a user's design (:mod:`gpc_verify.exact.design_certificate`)."""

# --------------------------------------------------------------------------- boundary of consensus
BOUNDARY_BRACKET_RTOL = 1e-6
"""Default relative width of the final bracket of a consensus threshold (``hi / lo - 1``,
:func:`gpc_verify.search.boundary.boundary`)."""
TREND_FACTOR = 10.0
"""Growth (decay) of the disagreement envelope over the window that establishes the trend of a side check."""
SETTLE_TOL = 1e-8
"""``Df`` has settled on the synchronous trajectory when it moves by at most this (relative to ``max(1, |A|)``)."""
SETTLE_CHECK_TOL = 1e-6
"""A side check's window starts when ``|Df(xbar(t)) - J_inf|`` stays below this (relative to ``max(1, |A|)``)."""
ALONG_AGREEMENT = 0.02
"""Two finite-horizon (along-trajectory) radii within this relative distance count as the same attractor."""
SAME_RADIUS_RTOL = 1e-6
"""Two radii of constant or limit linearizations within this relative distance are the same attractor's."""

# --------------------------------------------------------------------------- reports
CHECK_BOUNDARY_RTOL = 1e-4
"""Relative width of the boundary's final bracket in ``gpc-verify check`` (the margin is reported to this
width, :mod:`gpc_verify.report.system_check`)."""
PERIOD_MAP_RADIUS_TOL = 1e-9
"""A period-map radius above ``1 + PERIOD_MAP_RADIUS_TOL`` is evidence that consensus is unstable
(``gpc-verify check``)."""
GAIN_MATCH_RTOL = 1e-8
"""``K_u = B^T R`` for given gains in ``gpc-verify check``: relative max-abs distance accepted."""
CONSENSUS_RATIO = 1e-3
"""Section V reproduction: a run reached consensus when its final disagreement is at most this fraction of
its initial disagreement (:mod:`gpc_verify.report.reproduce`)."""
CONVERGENCE_RTOL = 1e-3
"""Section V reproduction: ``J_x(t)`` has converged when its relative increase over the last quarter of the
horizon is below this."""
SIMPLIFY_TOL = 4e-3
"""Largest distance, as a fraction of the plot's width and height, a simplified curve of a report figure
may move (:mod:`gpc_verify.report.figures`)."""

# --------------------------------------------------------------------------- deciders of proofs/xi
EQ19_TOL = 1e-6
"""(19), Theorem 1: the sum over ordered pairs of ``sup_t w_ik - w_ik(h)`` at the horizon of a converged run
may exceed zero by ``EQ19_TOL * max(1, 2 sum sup w)`` (``proofs/xi/theorem1.py``)."""
EQ20_TOL = 1e-6
"""(20), Theorem 1: largest relative difference of the two sides of (20) over ordered pairs of a converged run."""
EQ20_CROSS_CHECK_RTOL = 1e-5
"""The two computations of ``sum int w'`` (from the weights, and from the accumulator of J*_x(t))
must agree to this relative error; a run where they do not is inaccurate."""
JX_GROWTH_TOL = 1e-3
"""Theorem 1's cost: ``J_x(t)`` has converged when its relative growth over the last quarter of the horizon
is at most this."""
DISTRIBUTED_TOL = 1e-4
"""Theorem 1's distributed design: relative width of the threshold bracket; thresholds that differ by more
than 10x it differ."""
JUMP_TOL = 1e-9
"""Relative tolerance (of V(0)) of a continuity check of U at simulated switching instants (the repairs)."""
REPAIR_BOUNDARY_RTOL = 1e-6
"""Relative width of the consensus-threshold bracket in the repairs' boundary obligations
(``proofs/xi/repairs.py``)."""
BARBALAT_TOL = 1e-6
"""Relative tolerance (of V(0)) of the integral inequality c int_0^t ||zeta||^2 <= V(0) - V(t)
(``proofs/xi/_convergence.py``)."""
