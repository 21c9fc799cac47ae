"""Gain design: Theorem 1, Theorem 2, Corollary 1, Corollary 2, and the audit of given gains.

Every function here returns the gains of protocol (2), ``K_u`` (p x d) and ``K_w`` (d x d),
together with the matrix the theorem asks for and a list of a-posteriori
:class:`~gpc_verify.verdict.Check` objects. The checks are recomputed with numpy eigenvalues
from the returned numbers, independently of what any solver reported; a solver status other
than ``"optimal"`` is never a pass.

Methods (Sections III-IV of the paper):

* **Theorem 1** -- ``R = R^T > 0`` with ``RA + A^T R - gamma R B B^T R + 2Q <= 0``; the
  remark after Theorem 1 takes the stabilizing solution of the Riccati *equation*
  (python-control ``care``, cross-checked with scipy and with an ordered Schur solver).
* **Theorem 2** -- ``P = P^T > 0`` with ``PA + A^T P - P(gamma B B^T - I)P + 2Q + mu^2 I <= 0``;
  the quadratic term is indefinite, so the stabilizing Riccati solution (route ``"riccati"``)
  may fail to exist; then the congruent LMI in ``Pt = P^{-1}`` (Corollary 2's matrix with the
  constraint on epsilon dropped) is solved (route ``"lmi"``).
* **Corollary 1 / Corollary 2** -- LMIs ``Xi~ < 0`` / ``Xi^ < 0`` in ``(gamma, Rt)`` with
  ``Rt >= epsilon^{-1} I``; strict inequalities are imposed with an explicit margin.
* **given** -- the audit of user-supplied gains (:func:`audit_given`): with ``K_u`` fixed the
  theorem's inequality is an LMI in ``R`` under the linear constraint ``B^T R = K_u``.

Tolerances are module constants (below) and every check states its own.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable

import control
import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from .errors import DesignError, SpecError
from .model import as_matrix, is_stabilizable, require_spd
from .validate import check_positive, check_system
from .verdict import Check, check_ge, check_gt, check_le, check_lt, jsonable

# --------------------------------------------------------------------------------------
# tolerances (all relative to a stated scale; see the docstrings of the checks)
# --------------------------------------------------------------------------------------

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

OBJECTIVES: dict[str, str] = {
    "min_gamma": "minimize gamma (default): a genuine minimizer that depends only on the margin "
                 "delta (Xi <= -delta I is active there), the factor gamma of J*_x(t) is as small as "
                 "the LMI allows; the trace objectives instead drive gamma to its upper bound, so "
                 "their result is an artefact of that bound",
    "min_trace_Rtilde": "minimize trace(Rt) (pushes R = Rt^{-1} towards epsilon I; gamma grows "
                        "towards its bound)",
    "max_trace_Rtilde": "maximize trace(Rt) (pushes R = Rt^{-1} down; gamma goes to its bound)",
    "min_trace_Rinv": "minimize trace(Rt^{-1}) = trace(R), the weight of J*_x(0) averaged over "
                      "isotropic initial disagreement (gamma goes to its bound)",
}
DEFAULT_OBJECTIVE = "min_gamma"

OPTIMAL = "optimal"


# --------------------------------------------------------------------------------------
# the result types
# --------------------------------------------------------------------------------------


@dataclass
class Design:
    """Gains of protocol (2) and the evidence for them.

    Attributes
    ----------
    method : str
        ``theorem1 | theorem2 | corollary1 | corollary2 | given``.
    gamma, epsilon : float or None
        Translation factor (Theorems 1-2) and gain factor (Corollaries 1-2).
    R : ndarray or None
        ``R`` (Theorem 1), ``P`` (Theorem 2), ``Rt^{-1}`` / ``Pt^{-1}`` (Corollaries 1/2),
        the audit certificate (given), or None when the audit found none.
    K_u, K_w : ndarray
        ``K_u = B^T R`` (p x d) and ``K_w = R B B^T R = K_u^T K_u`` (d x d).
    checks : list of Check
        A-posteriori numeric checks, each with its tolerance.
    solver : dict
        Solver name(s), status, objective, margins, route (``riccati`` / ``lmi``), timings.
    notes : list of str
    Rtilde : ndarray or None
        The corollaries' variable ``Rt`` or ``Pt``.
    mu : float
        Lipschitz constant used (Theorem 2 / Corollary 2), else 0.
    """

    method: str
    gamma: float | None
    epsilon: float | None
    R: np.ndarray | None
    K_u: np.ndarray
    K_w: np.ndarray
    checks: list[Check]
    solver: dict[str, Any]
    notes: list[str] = field(default_factory=list)
    Rtilde: np.ndarray | None = None
    mu: float = 0.0

    @property
    def ok(self) -> bool:
        """True when there is at least one check and every check passed."""
        return bool(self.checks) and all(c.passed for c in self.checks)

    def failed(self) -> list[Check]:
        """The checks that did not pass."""
        return [c for c in self.checks if not c.passed]

    def to_json(self) -> dict[str, Any]:
        """``{"method","gamma","epsilon","R","K_u","K_w","checks","solver","notes","Rtilde","mu"}``;
        matrices as nested lists, ``null`` where not applicable."""
        return jsonable({
            "method": self.method,
            "gamma": self.gamma,
            "epsilon": self.epsilon,
            "R": self.R,
            "K_u": self.K_u,
            "K_w": self.K_w,
            "checks": [c.to_json() for c in self.checks],
            "solver": self.solver,
            "notes": list(self.notes),
            "Rtilde": self.Rtilde,
            "mu": self.mu,
        })


@dataclass
class AuditVariant:
    """One question asked of the given gains (one LMI solve, or the direct check of a given R).

    ``margin`` is the solver's optimal ``t`` in ``M(R) <= -t I`` (max-margin variants),
    ``posteriori_margin`` is ``-lambda_max`` of the theorem's left-hand side at the returned R,
    recomputed with numpy. ``certificate`` is True when every check passed.
    """

    name: str
    status: str
    R: np.ndarray | None
    checks: list[Check]
    margin: float | None = None
    posteriori_margin: float | None = None
    objective: str = ""
    objective_value: float | None = None
    gamma: float | None = None
    solve_time: float | None = None

    @property
    def certificate(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks)

    @property
    def strict(self) -> bool:
        """The inequality holds with a positive margin (beyond the audit tolerance)."""
        tol = next((c.tolerance for c in self.checks if c.name.startswith("inequality")), None)
        pm = self.posteriori_margin
        return self.certificate and pm is not None and tol is not None and pm > tol

    def to_json(self) -> dict[str, Any]:
        return jsonable({
            "name": self.name,
            "status": self.status,
            "certificate": self.certificate,
            "strict": self.strict,
            "margin": self.margin,
            "posteriori_margin": self.posteriori_margin,
            "objective": self.objective,
            "objective_value": self.objective_value,
            "gamma": self.gamma,
            "solve_time": self.solve_time,
            "R": self.R,
            "checks": [c.to_json() for c in self.checks],
        })


@dataclass
class Audit:
    """The audit of given gains (method ``given``), see :func:`audit_given`."""

    form: str
    gamma: float | None
    mu: float
    epsilon: float | None
    K_u: np.ndarray
    K_w_given: np.ndarray | None
    kw_max_abs_diff: float | None
    variants: list[AuditVariant]
    checks: list[Check]
    design: Design
    J_star_x0: float | None = None
    notes: list[str] = field(default_factory=list)
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def certificate_exists(self) -> bool:
        """Some R > 0 with B^T R = K_u satisfies the theorem's inequality (a posteriori checked)."""
        return self.design.ok

    def variant(self, name: str) -> AuditVariant | None:
        return next((v for v in self.variants if v.name == name), None)

    def to_json(self) -> dict[str, Any]:
        return jsonable({
            "form": self.form,
            "gamma": self.gamma,
            "mu": self.mu,
            "epsilon": self.epsilon,
            "K_u": self.K_u,
            "K_w": self.design.K_w,
            "K_w_given": self.K_w_given,
            "kw_max_abs_diff": self.kw_max_abs_diff,
            "certificate_exists": self.certificate_exists,
            "J_star_x0": self.J_star_x0,
            "variants": [v.to_json() for v in self.variants],
            "checks": [c.to_json() for c in self.checks],
            "notes": list(self.notes),
            "settings": self.settings,
            "design": self.design.to_json(),
        })


# --------------------------------------------------------------------------------------
# residual helpers (used by proofs/ and certificates as well)
# --------------------------------------------------------------------------------------


def theorem1_lhs(R: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float) -> np.ndarray:
    """Left-hand side of Theorem 1's Riccati inequality, ``RA + A^T R - gamma R B B^T R + 2Q``."""
    RB = R @ B
    return R @ A + A.T @ R - gamma * RB @ RB.T + 2.0 * Q


def theorem2_lhs(P: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float,
                 mu: float) -> np.ndarray:
    """Left-hand side of Theorem 2, ``PA + A^T P - P(gamma B B^T - I)P + 2Q + mu^2 I``."""
    d = A.shape[0]
    G = gamma * B @ B.T - np.eye(d)
    return P @ A + A.T @ P - P @ G @ P + 2.0 * Q + mu**2 * np.eye(d)


def _assemble(blocks: list[list[Any]]) -> Any:
    """``np.block`` for numbers, a symmetrized ``cp.bmat`` when any block is a cvxpy expression."""
    if any(isinstance(b, cp.Expression) for row in blocks for b in row):
        M = cp.bmat(blocks)
        return (M + M.T) / 2
    return np.block(blocks)


def xi_tilde(Rt: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float) -> np.ndarray:
    """Corollary 1's matrix ``[[A Rt + Rt A^T - gamma B B^T, 2 Rt Q], [2 Q Rt, -2Q]]``.

    Its Schur complement is ``A Rt + Rt A^T - gamma B B^T + 2 Rt Q Rt``; with ``R = Rt^{-1}``,
    ``Xi~ < 0`` is equivalent to ``RA + A^T R - gamma R B B^T R + 2Q < 0`` (Theorem 1).
    ``Rt`` and ``gamma`` may also be cvxpy expressions (then a symmetrized ``cp.bmat``).
    """
    return _assemble([[A @ Rt + Rt @ A.T - gamma * (B @ B.T), 2.0 * Rt @ Q],
                      [2.0 * Q @ Rt, -2.0 * Q]])


def xi_hat(Pt: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float, mu: float) -> np.ndarray:
    """Corollary 2's matrix
    ``[[A Pt + Pt A^T - gamma B B^T + I, 2 Pt Q, mu Pt], [2 Q Pt, -2Q, 0], [mu Pt, 0, -I]]``.

    Its Schur complement is ``A Pt + Pt A^T - gamma B B^T + I + 2 Pt Q Pt + mu^2 Pt Pt``; with
    ``P = Pt^{-1}``, ``Xi^ < 0`` is equivalent to Theorem 2's inequality holding strictly.
    ``Pt`` and ``gamma`` may also be cvxpy expressions (then a symmetrized ``cp.bmat``).
    """
    d = A.shape[0]
    I, Z = np.eye(d), np.zeros((d, d))
    return _assemble([[A @ Pt + Pt @ A.T - gamma * (B @ B.T) + I, 2.0 * Pt @ Q, mu * Pt],
                      [2.0 * Q @ Pt, -2.0 * Q, Z],
                      [mu * Pt, Z, -I]])


# --------------------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------------------


def _positive(value: Any, fieldname: str, *, allow_zero: bool = False) -> float:
    return check_positive(fieldname, value, allow_zero=allow_zero)


def _system(A: Any, B: Any, Q: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate ``A`` (d x d), ``B`` (d x p) and ``Q = Q^T > 0`` (d x d)."""
    return check_system(A, B, Q)


def _require_stabilizable(A: np.ndarray, B: np.ndarray) -> None:
    if not is_stabilizable(A, B):
        unstable = [complex(s) for s in np.linalg.eigvals(A) if s.real >= -1e-9]
        shown = ", ".join(f"{s.real:.4g}{s.imag:+.4g}j" for s in unstable)
        raise SpecError("agent.B", f"(A, B) is not stabilizable: some eigenvalue of A in the closed "
                        f"right half-plane ({shown}) is uncontrollable (PBH test); no R > 0 can "
                        f"satisfy the Riccati inequality")


# --------------------------------------------------------------------------------------
# numeric primitives
# --------------------------------------------------------------------------------------


def _n2(M: np.ndarray) -> float:
    return float(np.linalg.norm(M, 2)) if M.size else 0.0


def _scale(*mats: np.ndarray) -> float:
    return max([1.0] + [_n2(np.atleast_2d(m)) for m in mats])


def _lmax(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1])


def _lmin(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2)[0])


def _margin(A: np.ndarray, B: np.ndarray, Q: np.ndarray) -> float:
    return MARGIN_RTOL * _scale(A, B @ B.T, Q)


def _symmetrize(R: np.ndarray, name: str) -> tuple[np.ndarray, Check]:
    asym = float(np.max(np.abs(R - R.T))) if R.size else 0.0
    scale = max(1.0, float(np.max(np.abs(R))))
    c = check_le(f"{name} symmetric: max|{name} - {name}^T| / max(1, max|{name}|)", asym / scale, 0.0,
                 SYM_RTOL, "before symmetrizing")
    return (R + R.T) / 2, c


def _positive_check(R: np.ndarray, name: str) -> Check:
    return check_gt(f"{name} > 0: lambda_min({name})", _lmin(R), 0.0, POS_RTOL * _scale(R),
                    f"margin POS_RTOL * max(1, ||{name}||_2), POS_RTOL = {POS_RTOL:g}")


def _hurwitz_check(Acl: np.ndarray, name: str, detail: str) -> Check:
    v = float(np.max(np.linalg.eigvals(Acl).real))
    return check_lt(f"{name} Hurwitz: max Re lambda", v, 0.0, HURWITZ_RTOL * _scale(Acl), detail)


def _gain_checks(R: np.ndarray, A: np.ndarray, B: np.ndarray, gamma: float, name: str) -> list[Check]:
    """Checks shared by every design: ``R > 0`` and ``A - gamma B B^T R`` Hurwitz.

    The second follows from either theorem's inequality: ``(A - gamma B B^T R)^T R + R(A - gamma
    B B^T R) = lhs - 2Q - gamma R B B^T R (- mu^2 I - RR) < 0``.
    """
    return [_positive_check(R, name),
            _hurwitz_check(A - gamma * B @ B.T @ R, f"A - gamma B B^T {name}",
                           "Lyapunov consequence of the theorem's inequality (proof of Theorem 1)")]


def _inequality_check(lhs: np.ndarray, label: str, tol: float, detail: str = "") -> Check:
    return check_le(f"inequality {label}: lambda_max(lhs) <= 0", _lmax(lhs), 0.0, tol, detail)


def _gains(R: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``K_u = B^T R`` and ``K_w = R B B^T R = K_u^T K_u`` (Theorem 1)."""
    K_u = B.T @ R
    return K_u, K_u.T @ K_u


def _stable_riccati(A: np.ndarray, G: np.ndarray, Qc: np.ndarray) -> tuple[np.ndarray | None, dict[str, Any]]:
    """Stabilizing solution of ``PA + A^T P - P G P + Qc = 0`` by the ordered real Schur form of
    the Hamiltonian ``H = [[A, -G], [-Qc, -A^T]]`` (``G`` may be indefinite).

    Returns ``(P, info)``; ``P`` is None (and ``info['reason']`` says why) when ``H`` has
    eigenvalues on the imaginary axis (tolerance ``HAMILTONIAN_RTOL * max(1, ||H||_2)``), the
    stable subspace is not of dimension d, or its first block ``X1`` is singular.
    """
    d = A.shape[0]
    H = np.block([[A, -G], [-Qc, -A.T]])
    ev = np.linalg.eigvals(H)
    tol = HAMILTONIAN_RTOL * _scale(H)
    min_re = float(np.min(np.abs(ev.real)))
    info: dict[str, Any] = {"hamiltonian_min_abs_real_eig": min_re, "imaginary_axis_tol": tol}
    if min_re <= tol:
        info["reason"] = (f"Hamiltonian has eigenvalues on the imaginary axis (min |Re lambda| = "
                          f"{min_re:.3g} <= {tol:.3g}): no stabilizing Riccati solution")
        return None, info
    _, Z, sdim = sla.schur(H, output="real", sort="lhp")
    if sdim != d:
        info["reason"] = f"stable invariant subspace has dimension {sdim}, expected {d}"
        return None, info
    X1, X2 = Z[:d, :d], Z[d:, :d]
    cond = float(np.linalg.cond(X1))
    info["cond_X1"] = cond
    if not math.isfinite(cond) or cond > X1_COND_MAX:
        info["reason"] = f"X1 of the stable subspace is singular (cond = {cond:.3g} > {X1_COND_MAX:g})"
        return None, info
    P = np.linalg.solve(X1.T, X2.T).T          # P = X2 X1^{-1}
    info["asymmetry"] = float(np.max(np.abs(P - P.T))) / max(1.0, float(np.max(np.abs(P))))
    return P, info


def _riccati_checks(lhs: np.ndarray, P: np.ndarray, A: np.ndarray, G: np.ndarray, Qc: np.ndarray,
                    name: str) -> list[Check]:
    """A-posteriori checks of a Riccati *equation* solution: relative residual and stabilizing."""
    denom = max(1.0, float(np.linalg.norm(Qc)), float(np.linalg.norm(P @ A)))
    return [
        check_le("Riccati residual: ||lhs||_F / max(1, ||Qc||_F, ||" + name + " A||_F)",
                 float(np.linalg.norm(lhs)) / denom, 0.0, RESIDUAL_RTOL,
                 "Qc = 2Q + mu^2 I (mu = 0 for Theorem 1)"),
        _hurwitz_check(A - G @ P, f"A - G {name} (stabilizing solution)",
                       "G = gamma B B^T (Theorem 1) or gamma B B^T - I (Theorem 2)"),
    ]


# --------------------------------------------------------------------------------------
# one cvxpy + Clarabel solve with status check and a-posteriori checks
# --------------------------------------------------------------------------------------


@dataclass
class _Sdp:
    status: str
    values: dict[str, np.ndarray] | None
    checks: list[Check]
    objective_value: float | None
    solve_time: float | None
    wall_time: float
    notes: list[str]

    def info(self) -> dict[str, Any]:
        return {"name": "cvxpy + CLARABEL", "cvxpy": cp.__version__, "status": self.status,
                "objective_value": self.objective_value, "solve_time": self.solve_time,
                "wall_time": self.wall_time}


def _solve_sdp(objective: cp.Minimize | cp.Maximize, constraints: list[cp.Constraint],
               variables: dict[str, cp.Expression],
               posteriori: Callable[[dict[str, np.ndarray]], list[Check]], label: str) -> _Sdp:
    """Solve with Clarabel, check the status, and re-check the returned point with numpy.

    The a-posteriori checks run whenever the solver returned numbers, whatever its status, so a
    report shows what an inaccurate point would have satisfied; the status check itself fails
    for anything but ``"optimal"`` (``optimal_inaccurate`` is never a pass).
    """
    prob = cp.Problem(objective, constraints)
    notes: list[str] = []
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            prob.solve(solver=cp.CLARABEL)
        status = str(prob.status)
        notes += [f"{label}: cvxpy warned: {w.message}" for w in caught]
    except cp.SolverError as exc:
        status = "solver_error"
        notes.append(f"{label}: Clarabel raised {exc}")
    wall = time.perf_counter() - t0
    stats = getattr(prob, "solver_stats", None)
    solve_time = getattr(stats, "solve_time", None) if stats is not None else None
    solve_time = float(solve_time) if solve_time is not None else None
    checks = [check_le(f"{label}: solver status is 'optimal' (0 = optimal)",
                       0.0 if status == OPTIMAL else 1.0, 0.0, 0.0,
                       f"status = {status!r}; optimal_inaccurate is never a pass")]
    values = None
    if all(v.value is not None for v in variables.values()):
        values = {k: np.array(v.value, dtype=float) for k, v in variables.items()}
        checks += posteriori(values)
    if status != OPTIMAL:
        notes.append(f"{label}: solver status {status!r} is not 'optimal'; the result is not a pass")
    objv = prob.value if status in (OPTIMAL, cp.OPTIMAL_INACCURATE) else None
    return _Sdp(status, values, checks, None if objv is None else float(objv), solve_time, wall, notes)


def _status_words(status: str) -> str:
    if status == cp.INFEASIBLE:
        return "Clarabel status 'infeasible': certified infeasible"
    return f"Clarabel status {status!r}: inconclusive, not a certificate of infeasibility"


# --------------------------------------------------------------------------------------
# Theorem 1
# --------------------------------------------------------------------------------------


def design_theorem1(A: Any, B: Any, Q: Any, gamma: float) -> Design:
    """Theorem 1 with the stabilizing solution of ``RA + A^T R - gamma R B B^T R + 2Q = 0``.

    The remark after Theorem 1: for stabilizable ``(A, B)`` this Riccati equation has a unique
    positive definite (stabilizing) solution. It is computed with python-control
    ``care(A, B, 2Q, R=I/gamma)`` and cross-checked against ``scipy.linalg.solve_continuous_are``
    and against the ordered-Schur Hamiltonian solver of this module; ``K_u = B^T R``,
    ``K_w = R B B^T R``.

    Parameters
    ----------
    A, B, Q : array_like
        Agent (1) and the cost matrix ``Q = Q^T > 0`` of ``J_x`` in protocol (2).
    gamma : float
        Translation factor ``gamma > 0``.

    Returns
    -------
    Design
        ``method="theorem1"``; checks: residual, inequality, ``R > 0``, stabilizing, symmetry,
        agreement of the three solvers.

    Raises
    ------
    SpecError
        Bad shapes, ``Q`` not SPD, ``gamma <= 0``, or ``(A, B)`` not stabilizable.
    DesignError
        The Riccati solvers fail.
    """
    A, B, Q = _system(A, B, Q)
    gamma = _positive(gamma, "design.gamma")
    _require_stabilizable(A, B)
    p = B.shape[1]
    G, Qc = gamma * B @ B.T, 2.0 * Q
    try:
        X_ctrl, _, _ = control.care(A, B, Qc, np.eye(p) / gamma)
        X_scipy = sla.solve_continuous_are(A, B, Qc, np.eye(p) / gamma)
    except (np.linalg.LinAlgError, ValueError, control.ControlArgument) as exc:
        raise DesignError(f"no design for this gamma: the Riccati solver failed ({exc})") from None
    X_ctrl, X_scipy = np.asarray(X_ctrl, float), np.asarray(X_scipy, float)
    X_schur, schur_info = _stable_riccati(A, G, Qc)
    R, sym = _symmetrize(X_ctrl, "R")
    ref = max(1.0, float(np.max(np.abs(R))))
    diffs = {"control_vs_scipy": float(np.max(np.abs(X_ctrl - X_scipy))) / ref}
    if X_schur is not None:
        diffs["control_vs_schur"] = float(np.max(np.abs(X_ctrl - X_schur))) / ref
    else:  # cannot happen for stabilizable (A, B) and Q > 0: flag it as a failed cross-check
        diffs["control_vs_schur"] = math.inf
    lhs = theorem1_lhs(R, A, B, Q, gamma)
    tol = INEQ_RTOL * _scale(R @ A, G, Qc)
    checks = [
        *_riccati_checks(lhs, R, A, G, Qc, "R"),
        _inequality_check(lhs, "Theorem 1", tol, "RA + A^T R - gamma R B B^T R + 2Q <= 0; tol = "
                          "INEQ_RTOL * max(1, ||RA||, ||gamma BB^T||, ||2Q||)"),
        _positive_check(R, "R"),
        sym,
        *[check_le(f"Riccati solvers agree ({k}): max-abs difference / max(1, max|R|)", v, 0.0,
                   CARE_AGREE_RTOL) for k, v in diffs.items()],
    ]
    K_u, K_w = _gains(R, B)
    care_method = "slycot" if control.slycot_check() else "scipy"
    notes = []
    if care_method == "scipy":
        notes.append("python-control has no slycot here, so control.care runs scipy's solver; the "
                     "ordered-Schur Hamiltonian solution is the independent cross-check")
    solver = {"name": "python-control care", "care_method": care_method, "route": "riccati",
              "R_control": X_ctrl, "R_scipy": X_scipy, "R_schur": X_schur, "differences": diffs,
              "hamiltonian": schur_info, "tolerance": tol}
    return Design("theorem1", gamma, None, R, K_u, K_w, checks, solver, notes)


# --------------------------------------------------------------------------------------
# Theorem 2
# --------------------------------------------------------------------------------------


def _theorem2_from_P(P: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float,
                     mu: float) -> list[Check]:
    lhs = theorem2_lhs(P, A, B, Q, gamma, mu)
    tol = INEQ_RTOL * _scale(P @ A, P @ (gamma * B @ B.T - np.eye(A.shape[0])) @ P, 2 * Q)
    return [_inequality_check(lhs, "Theorem 2", tol, "PA + A^T P - P(gamma BB^T - I)P + 2Q + mu^2 I "
                              "<= 0; tol = INEQ_RTOL * max(1, ||PA||, ||PGP||, ||2Q||)"),
            *_gain_checks(P, A, B, gamma, "P")]


def _theorem2_lmi(A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float, mu: float) -> tuple[_Sdp, float]:
    """Congruence of Theorem 2's inequality with ``Pt = P^{-1}``:
    ``A Pt + Pt A^T - gamma BB^T + I + Pt (2Q + mu^2 I) Pt <= 0``, i.e. (Schur complement)
    Corollary 2's ``Xi^(Pt) <= -delta I`` with gamma fixed and no epsilon constraint.
    Objective: minimize ``trace(P) = trace(Pt^{-1})`` (the weight of J*_x(0)) through
    ``[[X, I], [I, Pt]] >= 0``, minimize ``trace(X)``.
    """
    d = A.shape[0]
    delta = _margin(A, B, Q)
    Pt = cp.Variable((d, d), symmetric=True)
    X = cp.Variable((d, d), symmetric=True)
    Xi = xi_hat(Pt, A, B, Q, gamma, mu)
    I = np.eye(d)
    cons = [Xi << -delta * np.eye(3 * d), Pt >> delta * I, cp.bmat([[X, I], [I, Pt]]) >> 0]

    def post(v: dict[str, np.ndarray]) -> list[Check]:
        Ptv = (v["Pt"] + v["Pt"].T) / 2
        return [check_lt("Xi^(Pt) < 0 (gamma fixed): lambda_max", _lmax(xi_hat(Ptv, A, B, Q, gamma, mu)),
                         0.0, POSTERIORI_FRACTION * delta, f"solver margin delta = {delta:.3g}"),
                _positive_check(Ptv, "Pt")]

    return _solve_sdp(cp.Minimize(cp.trace(X)), cons, {"Pt": Pt}, post, "Theorem 2 LMI"), delta


def design_theorem2(A: Any, B: Any, Q: Any, gamma: float, mu: float, *, route: str = "auto") -> Design:
    """Theorem 2: ``P = P^T > 0`` with ``PA + A^T P - P(gamma BB^T - I)P + 2Q + mu^2 I <= 0``.

    Route ``"riccati"``: the stabilizing solution of the equation from the stable invariant
    subspace of ``H = [[A, -(gamma BB^T - I)], [-(2Q + mu^2 I), -A^T]]`` (ordered Schur form),
    accepted when ``H`` has no imaginary-axis eigenvalues, ``P > 0`` and the residual is small.
    Route ``"lmi"`` (fallback, or forced): the congruent LMI in ``Pt = P^{-1}`` (Corollary 2's
    ``Xi^`` with gamma fixed and epsilon dropped) solved with cvxpy + Clarabel, ``P = Pt^{-1}``.

    Parameters
    ----------
    A, B, Q : array_like
        Agent (22) without ``f``, and ``Q = Q^T > 0``.
    gamma : float
        ``gamma > 0``.
    mu : float
        Lipschitz constant of ``f`` in (22), ``mu >= 0``.
    route : {"auto", "riccati", "lmi"}
        ``auto`` tries the Riccati route and falls back to the LMI.

    Returns
    -------
    Design
        ``method="theorem2"``, ``solver["route"]`` is ``riccati`` or ``lmi``.

    Raises
    ------
    SpecError
        Bad inputs or ``(A, B)`` not stabilizable.
    DesignError
        Neither route gives ``P > 0`` ("no design for this gamma: ...").
    """
    A, B, Q = _system(A, B, Q)
    gamma = _positive(gamma, "design.gamma")
    mu = _positive(mu, "agent.lipschitz", allow_zero=True)
    if route not in ("auto", "riccati", "lmi"):
        raise SpecError("design.route", f"must be 'auto', 'riccati' or 'lmi', got {route!r}")
    _require_stabilizable(A, B)
    d = A.shape[0]
    G, Qc = gamma * B @ B.T - np.eye(d), 2.0 * Q + mu**2 * np.eye(d)
    notes: list[str] = []
    riccati_info: dict[str, Any] = {"tried": False}
    if route in ("auto", "riccati"):
        P0, riccati_info = _stable_riccati(A, G, Qc)
        riccati_info["tried"] = True
        if P0 is not None:
            P, sym = _symmetrize(P0, "P")
            lhs = theorem2_lhs(P, A, B, Q, gamma, mu)
            checks = [*_riccati_checks(lhs, P, A, G, Qc, "P"), *_theorem2_from_P(P, A, B, Q, gamma, mu), sym]
            if route == "riccati" or all(c.passed for c in checks):
                K_u, K_w = _gains(P, B)
                solver = {"name": "ordered Schur (scipy.linalg.schur, sort='lhp')", "route": "riccati",
                          "hamiltonian": riccati_info}
                return Design("theorem2", gamma, None, P, K_u, K_w, checks, solver, notes, mu=mu)
            riccati_info["reason"] = "Riccati solution fails: " + "; ".join(
                c.name for c in checks if not c.passed)
        if route == "riccati":
            raise DesignError(f"no design for this gamma: {riccati_info['reason']}")
        notes.append(f"Riccati route rejected ({riccati_info['reason']}); LMI route used")
    sdp, delta = _theorem2_lmi(A, B, Q, gamma, mu)
    if sdp.values is None:
        why = riccati_info.get("reason", "Riccati route not tried")
        raise DesignError(f"no design for this gamma = {gamma:g}: {why}; and no solution found for the LMI "
                          f"Xi^(Pt) <= -{delta:.3g} I with gamma fixed (Corollary 2 form, epsilon dropped) "
                          f"({_status_words(sdp.status)})")
    Pt, _ = _symmetrize(sdp.values["Pt"], "Pt")
    P, sym = _symmetrize(np.linalg.inv(Pt), "P")
    checks = [*sdp.checks, *_theorem2_from_P(P, A, B, Q, gamma, mu), sym]
    K_u, K_w = _gains(P, B)
    solver = {**sdp.info(), "route": "lmi", "margin": delta,
              "objective": "minimize trace(Pt^{-1}) = trace(P)", "riccati_attempt": riccati_info}
    return Design("theorem2", gamma, None, P, K_u, K_w, checks, solver, notes + sdp.notes, Rtilde=Pt, mu=mu)


# --------------------------------------------------------------------------------------
# Corollaries 1 and 2
# --------------------------------------------------------------------------------------


def _design_corollary(which: str, A: Any, B: Any, Q: Any, epsilon: float, mu: float,
                      objective: str | None, gamma_max: float) -> Design:
    A, B, Q = _system(A, B, Q)
    epsilon = _positive(epsilon, "design.epsilon")
    gamma_max = _positive(gamma_max, "design.gamma_max")
    mu = _positive(mu, "agent.lipschitz", allow_zero=True)
    objective = DEFAULT_OBJECTIVE if objective is None else objective
    if objective not in OBJECTIVES:
        raise SpecError("design.objective", f"unknown objective {objective!r} (allowed: {sorted(OBJECTIVES)})")
    _require_stabilizable(A, B)
    d = A.shape[0]
    I = np.eye(d)
    delta = _margin(A, B, Q)
    Rt = cp.Variable((d, d), symmetric=True)
    g = cp.Variable()
    cor2 = which == "corollary2"
    Xi = xi_hat(Rt, A, B, Q, g, mu) if cor2 else xi_tilde(Rt, A, B, Q, g)
    n = Xi.shape[0]
    cons = [Xi << -delta * np.eye(n), Rt >> I / epsilon, g >= delta, g <= gamma_max]
    if objective == "min_gamma":
        obj = cp.Minimize(g)
    elif objective == "min_trace_Rtilde":
        obj = cp.Minimize(cp.trace(Rt))
    elif objective == "max_trace_Rtilde":
        obj = cp.Maximize(cp.trace(Rt))
    else:  # min_trace_Rinv: trace(Rt^{-1}) <= trace(X) iff [[X, I], [I, Rt]] >= 0
        X = cp.Variable((d, d), symmetric=True)
        cons.append(cp.bmat([[X, I], [I, Rt]]) >> 0)
        obj = cp.Minimize(cp.trace(X))
    xi_name = "Xi^" if cor2 else "Xi~"
    rt_name = "Pt" if cor2 else "Rt"

    def post(v: dict[str, np.ndarray]) -> list[Check]:
        Rtv, gv = (v["Rt"] + v["Rt"].T) / 2, float(v["gamma"])
        Xiv = xi_hat(Rtv, A, B, Q, gv, mu) if cor2 else xi_tilde(Rtv, A, B, Q, gv)
        return [
            check_lt(f"{xi_name} < 0: lambda_max", _lmax(Xiv), 0.0, POSTERIORI_FRACTION * delta,
                     f"solver imposed {xi_name} <= -delta I, delta = {delta:.3g}"),
            check_ge(f"{rt_name} >= epsilon^-1 I: lambda_min({rt_name} - I/epsilon)", _lmin(Rtv - I / epsilon),
                     0.0, INEQ_RTOL * _scale(Rtv), "tolerance tau = INEQ_RTOL * max(1, ||Rt||_2)"),
            check_gt("gamma > 0", gv, 0.0, POSTERIORI_FRACTION * delta, "solver imposed gamma >= delta"),
        ]

    sdp = _solve_sdp(obj, cons, {"Rt": Rt, "gamma": g}, post, f"Corollary {which[-1]} LMI")
    if sdp.values is None:
        raise DesignError(f"no design for epsilon = {epsilon:g}: no solution found for the {which} LMI "
                          f"{xi_name} <= -{delta:.3g} I, {rt_name} >= I/epsilon, {delta:.3g} <= gamma <= "
                          f"{gamma_max:g} ({_status_words(sdp.status)})")
    Rtv, _ = _symmetrize(sdp.values["Rt"], rt_name)
    gamma = float(sdp.values["gamma"])
    R, sym = _symmetrize(np.linalg.inv(Rtv), "R")
    lam_bb = _lmax(B @ B.T)
    lhs = theorem2_lhs(R, A, B, Q, gamma, mu) if cor2 else theorem1_lhs(R, A, B, Q, gamma)
    # Schur: Xi <= -delta I  =>  Schur complement <= -delta I  =>  lhs = R S R <= -delta lambda_min(R)^2 I
    strict = POSTERIORI_FRACTION * delta * _lmin(R) ** 2
    thm = "Theorem 2" if cor2 else "Theorem 1"
    tau = INEQ_RTOL * _scale(Rtv)
    eps_tol = epsilon**2 * tau / max(1e-300, 1.0 - epsilon * tau)
    checks = [
        check_le("hypothesis lambda_max(B B^T) <= 1", lam_bb, 1.0, BBT_TOL,
                 "needed for the corollary's J* formula (R B B^T R <= epsilon^2 B B^T)"),
        *sdp.checks,
        check_lt(f"inequality {thm} (strict, via Schur complement) at R = {rt_name}^-1: lambda_max(lhs)",
                 _lmax(lhs), 0.0, strict, "margin POSTERIORI_FRACTION * delta * lambda_min(R)^2"),
        check_le("R <= epsilon I: lambda_max(R)", _lmax(R), epsilon, eps_tol,
                 f"tolerance = image of the {rt_name} tolerance tau under inversion, "
                 f"epsilon^2 tau / (1 - epsilon tau)"),
        *_gain_checks(R, A, B, gamma, "R"),
        sym,
    ]
    notes = list(sdp.notes)
    if lam_bb > 1.0 + BBT_TOL:
        notes.append(f"the corollary's hypothesis lambda_max(B B^T) <= 1 fails ({lam_bb:.4g}); gains "
                     f"computed anyway, the J* bound of the corollary does not apply")
    K_u, K_w = _gains(R, B)
    solver = {**sdp.info(), "objective": objective, "objective_description": OBJECTIVES[objective],
              "margin": delta, "gamma_bounds": [delta, gamma_max]}
    if objective != "min_gamma" and gamma >= gamma_max * (1 - 1e-3):
        notes.append(f"objective {objective!r} drove gamma to its bound gamma_max = {gamma_max:g}: the "
                     f"result is determined by that bound")
    return Design(which, gamma, epsilon, R, K_u, K_w, checks, solver, notes, Rtilde=Rtv, mu=mu if cor2 else 0.0)


def design_corollary1(A: Any, B: Any, Q: Any, epsilon: float, objective: str | None = None, *,
                      gamma_max: float = GAMMA_MAX) -> Design:
    """Corollary 1: ``gamma > 0`` and ``Rt = Rt^T >= epsilon^{-1} I`` with ``Xi~ < 0``.

    Solved with cvxpy + Clarabel as ``Xi~ <= -delta I`` (``delta`` in ``solver['margin']``),
    ``delta <= gamma <= GAMMA_MAX``. ``R = Rt^{-1}``, ``K_u = B^T R``, ``K_w = R B B^T R``.

    Parameters
    ----------
    A, B, Q : array_like
    epsilon : float
        Gain factor ``epsilon > 0`` (``R <= epsilon I``).
    objective : str, optional
        One of :data:`OBJECTIVES`; default :data:`DEFAULT_OBJECTIVE` (``"min_gamma"``).
    gamma_max : float
        Upper bound on gamma (default :data:`GAMMA_MAX`). The trace objectives drive gamma to
        this bound, and Clarabel is often inaccurate near ``gamma = 1e6``; give a smaller bound
        with them.

    Returns
    -------
    Design
        Checks include the hypothesis ``lambda_max(BB^T) <= 1`` (reported, not enforced), the
        LMI, ``Rt >= I/epsilon``, Theorem 1's inequality at ``R``, and ``R <= epsilon I``.

    Raises
    ------
    DesignError
        The LMI has no solution.
    """
    return _design_corollary("corollary1", A, B, Q, epsilon, 0.0, objective, gamma_max)


def design_corollary2(A: Any, B: Any, Q: Any, epsilon: float, mu: float, objective: str | None = None, *,
                      gamma_max: float = GAMMA_MAX) -> Design:
    """Corollary 2: ``gamma > 0`` and ``Pt = Pt^T >= epsilon^{-1} I`` with ``Xi^ < 0``.

    As :func:`design_corollary1` with Corollary 2's ``Xi^`` (Lipschitz constant ``mu``);
    ``P = Pt^{-1}`` satisfies Theorem 2's inequality strictly (Schur complement).
    """
    return _design_corollary("corollary2", A, B, Q, epsilon, mu, objective, gamma_max)


# --------------------------------------------------------------------------------------
# audit of given gains
# --------------------------------------------------------------------------------------


def _audit_lmi(form: str, A: Any, B: np.ndarray, Q: np.ndarray, K_u: np.ndarray, R: Any, gamma: Any,
               mu: float) -> Any:
    """The theorem's inequality with ``K_w = K_u^T K_u`` fixed: linear in ``(R, gamma)``.

    Theorem-1 form ``RA + A^T R - gamma K_u^T K_u + 2Q``; Theorem-2 form (Schur complement, since
    ``P(gamma BB^T - I)P = gamma K_u^T K_u - PP`` when ``B^T P = K_u``)
    ``[[RA + A^T R - gamma K_u^T K_u + 2Q + mu^2 I, R], [R, -I]]``.
    """
    d = A.shape[0]
    top = R @ A + A.T @ R - gamma * (K_u.T @ K_u) + 2.0 * Q
    if form == "theorem1":
        return _assemble([[top]])
    return _assemble([[top + mu**2 * np.eye(d), R], [R, -np.eye(d)]])


def _certificate_checks(R: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, K_u: np.ndarray,
                        gamma: float, mu: float, form: str, epsilon: float | None,
                        rtol: float) -> tuple[list[Check], float]:
    """A-posteriori checks that ``R`` certifies ``K_u`` for the theorem's (non-strict) inequality."""
    R, sym = _symmetrize(R, "R")
    lhs = theorem1_lhs(R, A, B, Q, gamma) if form == "theorem1" else theorem2_lhs(R, A, B, Q, gamma, mu)
    tol = rtol * _scale(R @ A, gamma * K_u.T @ K_u, 2 * Q, R @ R if form == "theorem2" else Q)
    thm = "Theorem 1" if form == "theorem1" else "Theorem 2"
    checks = [
        _inequality_check(lhs, thm, tol, f"non-strict (the theorem's <= 0); tol = {rtol:g} * scale"),
        check_le("B^T R = K_u: max|B^T R - K_u|", float(np.max(np.abs(B.T @ R - K_u))), 0.0,
                 rtol * max(1.0, float(np.max(np.abs(K_u))))),
        _positive_check(R, "R"),
        sym,
    ]
    if epsilon is not None:
        checks.append(check_le("R <= epsilon I: lambda_max(R)", _lmax(R), epsilon, rtol * epsilon))
    return checks, -_lmax(lhs)


def _audit_search(name: str, form: str, A: np.ndarray, B: np.ndarray, Q: np.ndarray, K_u: np.ndarray,
                  gamma: float, mu: float, epsilon: float | None, rtol: float,
                  X0: np.ndarray | None = None) -> AuditVariant:
    """One audit LMI at fixed gamma, always with ``B^T R = K_u`` and ``R >= AUDIT_R_MIN I``
    (plus ``R <= epsilon I`` when ``epsilon`` is given).

    Without ``X0``: maximize the margin ``t`` in ``M(R) <= -t I`` with ``t <= max(1, ||2Q||_2)``
    (a margin larger than the cost term itself carries no information). With ``X0``: minimize
    ``J*_x(0) = trace(X0^T L_N X0 R)`` subject to ``M(R) <= 0`` (non-strict, as in the theorem).

    Both objectives carry a tiny ``trace(R)`` regularization (``AUDIT_REG_MARGIN``,
    ``AUDIT_REG_J``): without it the optimal face is unbounded whenever some ``Delta >= 0`` has
    ``B^T Delta = 0`` and ``Delta A + A^T Delta <= 0`` (e.g. an uncontrollable stable mode), and
    Clarabel then drifts and reports ``optimal_inaccurate``; a hard bound ``R <= r I`` made it fail
    instead. Reported margins and J*_x(0) are those of the returned R, so they are achieved.
    """
    d = A.shape[0]
    R = cp.Variable((d, d), symmetric=True)
    M = _audit_lmi(form, A, B, Q, K_u, R, gamma, mu)
    cons = [B.T @ R == K_u, R >> AUDIT_R_MIN * np.eye(d)]
    if epsilon is not None:
        cons.append(R << epsilon * np.eye(d))
    variables: dict[str, cp.Expression] = {"R": R}
    if X0 is not None:
        N = X0.shape[0]
        W = X0.T @ (np.eye(N) - np.ones((N, N)) / N) @ X0
        cons.append(M << 0)
        eta = AUDIT_REG_J * max(1.0, _n2(W))
        obj: cp.Minimize | cp.Maximize = cp.Minimize(cp.trace(W @ R) + eta * cp.trace(R))
        objective = (f"minimize J*_x(0) = trace(X0^T L_N X0 R) + {eta:.3g} trace(R), inequality non-strict; "
                     f"the reported J*_x(0) is trace(X0^T L_N X0 R) at the returned R")
    else:
        t = cp.Variable()
        t_cap = max(1.0, _n2(2 * Q))
        eta = AUDIT_REG_MARGIN * max(1.0, _n2(A))
        cons += [M << -t * np.eye(M.shape[0]), t <= t_cap]
        variables["t"] = t
        obj = cp.Maximize(t - eta * cp.trace(R))
        objective = (f"maximize t - {eta:.3g} trace(R) in M(R) <= -t I, t <= {t_cap:.3g}; the reported "
                     f"margin t is achieved by the returned R (a lower bound on the best margin)")

    def post(v: dict[str, np.ndarray]) -> list[Check]:
        return _certificate_checks(v["R"], A, B, Q, K_u, gamma, mu, form, epsilon, rtol)[0]

    sdp = _solve_sdp(obj, cons, variables, post, name)
    variant = AuditVariant(name, sdp.status, None, sdp.checks, objective=objective,
                           objective_value=sdp.objective_value, solve_time=sdp.solve_time, gamma=gamma)
    if sdp.values is not None:
        variant.R = (sdp.values["R"] + sdp.values["R"].T) / 2
        variant.margin = float(sdp.values["t"]) if "t" in sdp.values else None
        variant.posteriori_margin = _certificate_checks(variant.R, A, B, Q, K_u, gamma, mu, form,
                                                        epsilon, rtol)[1]
        if X0 is not None:
            variant.objective_value = float(np.trace(W @ variant.R))
    return variant


def _audit_min_gamma(name: str, form: str, A: np.ndarray, B: np.ndarray, Q: np.ndarray, K_u: np.ndarray,
                     mu: float, epsilon: float | None, rtol: float) -> tuple[AuditVariant, list[str]]:
    """Smallest gamma in ``[GAMMA_MIN_SEARCH, GAMMA_MAX]`` for which K_u has a certificate.

    With K_u fixed, a certificate at gamma_1 is one at every gamma_2 > gamma_1 (the term
    ``-gamma K_u^T K_u`` only decreases), so the certified gammas form an interval. It is
    bracketed by decades starting at gamma = 1 (so badly scaled LMIs at huge gamma are only
    solved when needed), then bisected in log(gamma) with the max-margin LMI
    (:func:`_audit_search`) to relative accuracy ``GAMMA_BISECT_RTOL``. (Minimizing gamma in one
    LMI is degenerate: its infimum is typically approached only as R grows without bound.)
    Returns the certified variant at the upper end of the final bracket, or the last failed one.
    """
    solves = 0

    def at(g: float) -> AuditVariant:
        nonlocal solves
        solves += 1
        return _audit_search(name, form, A, B, Q, K_u, g, mu, epsilon, rtol)

    g = 1.0
    v = at(g)
    if v.certificate:
        hi, best = g, v
        while True:
            lo = max(GAMMA_MIN_SEARCH, hi / 10)
            v = at(lo)
            if not v.certificate:
                break
            hi, best = lo, v
            if lo <= GAMMA_MIN_SEARCH:
                break
    else:
        lo = g
        while True:
            hi = min(GAMMA_MAX, lo * 10)
            v = at(hi)
            if v.certificate:
                best = v
                break
            if hi >= GAMMA_MAX:
                return v, [f"{name}: no certificate for any gamma in [1, {GAMMA_MAX:g}] (decade search)"]
            lo = hi
    while hi / lo > 1.0 + GAMMA_BISECT_RTOL and hi > GAMMA_MIN_SEARCH:
        mid = math.sqrt(lo * hi)
        v = at(mid)
        if v.certificate:
            hi, best = mid, v
        else:
            lo = mid
    best.objective = (f"smallest certified gamma (decades from 1, then bisection in log gamma, relative "
                      f"accuracy {GAMMA_BISECT_RTOL:g}, {solves} LMI solves); " + best.objective)
    return best, [f"{name}: gamma not given; smallest certified gamma = {hi:.6g} "
                  f"(to {GAMMA_BISECT_RTOL:g} relative, {solves} LMI solves)"]


def audit_given(A: Any, B: Any, Q: Any, K_u: Any, gamma: float | None, mu: float = 0.0,
                epsilon: float | None = None, R: Any = None, x0: Any = None, *, K_w: Any = None,
                form: str | None = None, rtol: float = AUDIT_RTOL) -> Audit:
    """Audit user-supplied gains: does some ``R > 0`` with ``B^T R = K_u`` satisfy the theorem?

    With ``K_u`` fixed, ``K_w = K_u^T K_u`` is fixed and the inequality of Theorem 1
    (``RA + A^T R - gamma K_u^T K_u + 2Q <= 0``) or of Theorem 2 (its Schur complement form, see
    :func:`_audit_lmi`) is an LMI in ``R``. Variants (``audit.variants``):

    * ``"<form>"`` -- gamma given: maximize the margin ``t`` in ``M(R) <= -t I``
      (:func:`_audit_search`); gamma None: the smallest certified gamma by bisection
      (:func:`_audit_min_gamma`). A certificate exists when the solver status is ``optimal``
      and the returned R passes the a-posteriori checks: the theorem's inequality (non-strict,
      ``lambda_max(lhs) <= rtol * scale``), ``B^T R = K_u`` (``rtol * max(1, max|K_u|)``),
      ``R > 0``, symmetry. The solver imposes ``R >= AUDIT_R_MIN I``.
    * ``"<form> + R <= epsilon I"`` -- the same with the corollaries' bound (``epsilon`` given).
    * ``"given R"`` -- the caller's R checked directly, no solver (``R`` given).
    * ``"min J*_x(0)"`` -- (``x0`` (N x d) given and a certificate exists) the certificate
      minimizing ``J*_x(0) = trace(X0^T L_N X0 R)``, ``L_N = I - 11^T/N`` (Theorem 1), with the
      inequality non-strict (``<= 0``) and ``B^T R = K_u``. At fixed K_u, ``J*_x(t)`` does not
      depend on R, so this is the tightest Theorem 1/2 bound for these gains.

    An infeasible audit is a result, not an exception.

    Parameters
    ----------
    A, B, Q : array_like
    K_u : array_like, p x d
    gamma : float or None
        Translation factor; None searches the smallest certified gamma.
    mu : float
        Lipschitz constant (Theorem-2 form).
    epsilon : float, optional
        Gain factor of Corollaries 1-2 (adds the ``R <= epsilon I`` variant).
    R : array_like, optional
        A certificate proposed by the caller.
    x0 : array_like (N, d), optional
        Initial states, row i is agent i.
    K_w : array_like (d, d), optional
        Published ``K_w``; compared with ``K_u^T K_u`` (max abs difference reported).
    form : {"theorem1", "theorem2"}, optional
        Default: ``theorem2`` when ``mu > 0`` else ``theorem1``.
    rtol : float
        Relative tolerance of the a-posteriori certificate checks.

    Returns
    -------
    Audit
        ``audit.design`` is a Design with method ``given``, ``K_w = K_u^T K_u`` and ``R`` the
        certificate (preference: min J*_x(0), given R, the ``<form>`` variant) or None;
        ``design.ok`` is True only when a certificate exists.
    """
    A, B, Q = _system(A, B, Q)
    d, p = A.shape[0], B.shape[1]
    K_u = as_matrix(K_u, "design.K_u", (p, d))
    gamma = None if gamma is None else _positive(gamma, "design.gamma")
    mu = _positive(mu, "agent.lipschitz", allow_zero=True)
    epsilon = None if epsilon is None else _positive(epsilon, "design.epsilon")
    form = form or ("theorem2" if mu > 0 else "theorem1")
    if form not in ("theorem1", "theorem2"):
        raise SpecError("design.form", f"must be 'theorem1' or 'theorem2', got {form!r}")
    R_given = None if R is None else as_matrix(R, "design.R", (d, d))
    K_w_given = None if K_w is None else as_matrix(K_w, "design.K_w", (d, d))
    X0 = None
    if x0 is not None:
        X0 = as_matrix(x0, "initial.x0", (None, d))
        if X0.shape[0] < 2:
            raise SpecError("initial.x0", f"needs N >= 2 agents (rows), got {X0.shape[0]}")

    notes: list[str] = []
    K_w_theorem = K_u.T @ K_u
    kw_diff = None
    checks: list[Check] = []
    if K_w_given is not None:
        kw_diff = float(np.max(np.abs(K_w_given - K_w_theorem)))
        checks.append(check_le("given K_w = K_u^T K_u: max abs difference (informational)", kw_diff, 0.0,
                               rtol * max(1.0, float(np.max(np.abs(K_w_theorem)))),
                               "the theorem's K_w = R B B^T R = K_u^T K_u; the design uses K_u^T K_u"))
        notes.append(f"given K_w differs from K_u^T K_u by at most {kw_diff:.3g} (abs)")
    KB = K_u @ B
    if np.max(np.abs(KB - KB.T)) > 1e-9 * max(1.0, float(np.max(np.abs(KB)))) or _lmin(KB) <= 0:
        notes.append("K_u B is not symmetric positive definite, so no R = R^T > 0 has B^T R = K_u "
                     "(B^T R B = K_u B)")
    if not is_stabilizable(A, B):
        notes.append("(A, B) is not stabilizable: no certificate can exist")

    def search(name: str, eps: float | None) -> AuditVariant:
        if gamma is not None:
            return _audit_search(name, form, A, B, Q, K_u, gamma, mu, eps, rtol)
        variant, more = _audit_min_gamma(name, form, A, B, Q, K_u, mu, eps, rtol)
        notes.extend(more)
        return variant

    main = search(form, None)
    variants = [main]
    gamma_used = main.gamma if main.certificate or gamma is not None else None
    if epsilon is not None:
        variants.append(search(f"{form} + R <= epsilon I", epsilon))
    user = None
    if R_given is not None:
        g_user = gamma_used if gamma_used is not None else GAMMA_MAX
        if gamma_used is None:
            notes.append(f"gamma not given and none certified: the given R is checked at gamma = {GAMMA_MAX:g}")
        uchecks, umargin = _certificate_checks(R_given, A, B, Q, K_u, g_user, mu, form, None, rtol)
        user = AuditVariant("given R", "direct check (no solver)", (R_given + R_given.T) / 2, uchecks,
                            posteriori_margin=umargin, gamma=g_user)
        variants.append(user)
    minJ = None
    if X0 is not None:
        if main.certificate and gamma_used is not None:
            minJ = _audit_search("min J*_x(0)", form, A, B, Q, K_u, gamma_used, mu, None, rtol, X0)
            variants.append(minJ)
        else:
            notes.append("x0 given but no certificate exists: J*_x(0) not computed")

    chosen = next((v for v in (minJ, user, main) if v is not None and v.certificate), None)
    J_star_x0 = minJ.objective_value if minJ is not None and minJ.certificate else None
    if chosen is None:
        best = main.margin if main.margin is not None else main.posteriori_margin
        notes.append(f"no certificate: no R > 0 with B^T R = K_u was found to satisfy the {form} inequality "
                     f"(best margin {best}, solver status {main.status!r})")
    basis = chosen or main
    settings = {"rtol": rtol, "R_min": AUDIT_R_MIN, "gamma_max": GAMMA_MAX,
                "margin_cap": f"t <= max(1, ||2Q||_2) = {max(1.0, _n2(2 * Q)):.4g}",
                "inequality": "non-strict (<= 0), as in Theorems 1-2"}
    solver = {"name": "cvxpy + CLARABEL", "audit_form": form, "certificate_variant": chosen.name if chosen else None,
              "status": basis.status, "margin": main.margin, "posteriori_margin": main.posteriori_margin,
              "objective": basis.objective, "solve_time": basis.solve_time, **settings}
    design = Design("given", basis.gamma if chosen else gamma_used, epsilon, chosen.R if chosen else None,
                    K_u, K_w_theorem, list(basis.checks), solver, list(notes), mu=mu)
    for v in variants:
        checks += [Check(f"[{v.name}] {c.name}", c.value, c.tolerance, c.passed, c.detail) for c in v.checks]
    return Audit(form, gamma_used, mu, epsilon, K_u, K_w_given, kw_diff, variants, checks, design,
                 J_star_x0, notes, settings)


# --------------------------------------------------------------------------------------
# dispatch on a spec
# --------------------------------------------------------------------------------------


def design_for_spec(spec: Any) -> Design:
    """Design (or audit) for a validated :class:`gpc_verify.spec.Spec`, by ``spec.design.method``.

    ``theorem1`` / ``theorem2`` / ``corollary1`` / ``corollary2`` call the designs above with
    ``spec.agent.A``, ``spec.agent.B``, ``spec.Q``, ``spec.agent.mu`` and ``spec.design``;
    ``given`` returns ``audit_given(...).design`` (Theorem-2 form when the agent has ``f``).
    """
    ds, ag = spec.design, spec.agent
    method = ds.method

    def need(name: str) -> Any:
        val = getattr(ds, name)
        if val is None:
            raise SpecError(f"design.{name}", f"is required for method {method!r}")
        return val

    if method == "theorem1":
        design = design_theorem1(ag.A, ag.B, spec.Q, need("gamma"))
        if ag.mu > 0:
            design.notes.append(f"the agent has a Lipschitz term (mu = {ag.mu:g}); Theorem 1 covers "
                                f"only the linear agent (1)")
        return design
    if method == "theorem2":
        return design_theorem2(ag.A, ag.B, spec.Q, need("gamma"), ag.mu)
    if method == "corollary1":
        return design_corollary1(ag.A, ag.B, spec.Q, need("epsilon"), ds.objective)
    if method == "corollary2":
        return design_corollary2(ag.A, ag.B, spec.Q, need("epsilon"), ag.mu, ds.objective)
    if method == "given":
        form = "theorem2" if ag.f is not None else "theorem1"
        return audit_given(ag.A, ag.B, spec.Q, need("K_u"), ds.gamma, ag.mu, ds.epsilon, ds.R,
                           spec.x0, K_w=ds.K_w, form=form).design
    raise SpecError("design.method", f"unknown method {method!r}")
