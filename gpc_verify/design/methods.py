"""Gain design: Theorem 1, Theorem 2, Corollary 1, Corollary 2, and the audit of given gains.

Every function here returns the gains of protocol (2), ``K_u`` (p x d) and ``K_w`` (d x d),
together with the matrix the theorem asks for and a list of a-posteriori
:class:`~gpc_verify.core.verdict.Check` objects. The checks are recomputed with numpy eigenvalues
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

Layout: the matrix conditions are in :mod:`gpc_verify.design.conditions`, the stabilizing Riccati
solver in :mod:`gpc_verify.design.riccati`, the SDP solve in :mod:`gpc_verify.design.sdp`, the a-posteriori
checks in :mod:`gpc_verify.design.numeric`, the tolerances in :mod:`gpc_verify.core.tolerances`, the audit
in :mod:`gpc_verify.design.audit`; this module holds the designs and the method table
:data:`DESIGN_METHODS` that :func:`design_for_spec` dispatches on. Every check states its own
tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike

from gpc_verify.core.errors import DesignError, NoDesignError, SpecError
from gpc_verify.core.tolerances import (
    AUDIT_RTOL,
    BBT_TOL,
    CARE_AGREE_RTOL,
    GAMMA_BISECT_RTOL,
    GAMMA_MAX,
    INEQ_RTOL,
    MARGIN_RTOL,
    POSTERIORI_FRACTION,
    RESIDUAL_RTOL,
)
from gpc_verify.core.validate import check_positive, check_system
from gpc_verify.core.verdict import Check, check_ge, check_gt, check_le, check_lt
from gpc_verify.design.audit import Audit, AuditVariant, audit_given
from gpc_verify.design.conditions import audit_lhs, theorem1_lhs, theorem2_lhs, xi_hat, xi_tilde
from gpc_verify.design.numeric import (
    gain_checks,
    gains,
    inequality_check,
    lmax,
    lmi_margin,
    lmin,
    positive_check,
    scale_of,
    symmetrize,
)
from gpc_verify.design.result import Design
from gpc_verify.design.riccati import python_control_mateqn, riccati_checks, stabilizing_solution
from gpc_verify.design.sdp import SdpResult, solve_sdp, status_words
from gpc_verify.inputs.method import Method
from gpc_verify.inputs.model import is_stabilizable

if TYPE_CHECKING:
    import cvxpy as cp

    from gpc_verify.inputs.spec import Spec

__all__ = [
    "AUDIT_RTOL",
    "BBT_TOL",
    "DEFAULT_OBJECTIVE",
    "DESIGN_METHODS",
    "GAMMA_BISECT_RTOL",
    "GAMMA_MAX",
    "INEQ_RTOL",
    "OBJECTIVES",
    "RESIDUAL_RTOL",
    "Audit",
    "AuditVariant",
    "Design",
    "MethodSpec",
    "audit_given",
    "audit_lhs",
    "design_corollary1",
    "design_corollary2",
    "design_for_spec",
    "design_theorem1",
    "design_theorem2",
    "theorem1_lhs",
    "theorem2_lhs",
    "xi_hat",
    "xi_tilde",
]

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


def _require_stabilizable(A: np.ndarray, B: np.ndarray) -> None:
    if not is_stabilizable(A, B):
        unstable = [complex(s) for s in np.linalg.eigvals(A) if s.real >= -1e-9]
        shown = ", ".join(f"{s.real:.4g}{s.imag:+.4g}j" for s in unstable)
        raise NoDesignError("agent.B", f"(A, B) is not stabilizable: some eigenvalue of A in the closed "
                        f"right half-plane ({shown}) is uncontrollable (PBH test); no R > 0 can "
                        f"satisfy the Riccati inequality")




# --------------------------------------------------------------------------------------
# Theorem 1
# --------------------------------------------------------------------------------------


def solver_agreement_checks(X_ctrl: np.ndarray, X_scipy: np.ndarray,
                            X_schur: np.ndarray | None) -> tuple[dict[str, float], list[Check]]:
    """Theorem 1's three Riccati solutions (python-control, scipy, ordered Schur) agree to
    ``CARE_AGREE_RTOL`` (max-abs difference relative to ``max(1, max|R|)``, ``R`` the symmetric
    part of python-control's). A missing Schur solution is a failed cross-check. Returns the
    relative differences and their checks."""
    ref = max(1.0, float(np.max(np.abs((X_ctrl + X_ctrl.T) / 2))))
    diffs = {"control_vs_scipy": float(np.max(np.abs(X_ctrl - X_scipy))) / ref}
    # None cannot happen for stabilizable (A, B) and Q > 0: flag it as a failed cross-check
    diffs["control_vs_schur"] = math.inf if X_schur is None else float(np.max(np.abs(X_ctrl - X_schur))) / ref
    return diffs, [check_le(f"Riccati solvers agree ({k}): max-abs difference / max(1, max|R|)", v, 0.0,
                            CARE_AGREE_RTOL, error_measure=True) for k, v in diffs.items()]


def design_theorem1(A: ArrayLike, B: ArrayLike, Q: ArrayLike, gamma: float) -> Design:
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
    A, B, Q = check_system(A, B, Q)
    gamma = check_positive("design.gamma", gamma)
    _require_stabilizable(A, B)
    p = B.shape[1]
    G, Qc = gamma * B @ B.T, 2.0 * Q
    control = python_control_mateqn()
    try:
        X_ctrl, _, _ = control.care(A, B, Qc, np.eye(p) / gamma)
        X_scipy = sla.solve_continuous_are(A, B, Qc, np.eye(p) / gamma)
    except (np.linalg.LinAlgError, ValueError, control.ControlArgument) as exc:
        raise DesignError(f"no design for this gamma: the Riccati solver failed ({exc})") from None
    X_ctrl, X_scipy = np.asarray(X_ctrl, float), np.asarray(X_scipy, float)
    X_schur, schur_info = stabilizing_solution(A, G, Qc)
    R, sym = symmetrize(X_ctrl, "R")
    diffs, agreement = solver_agreement_checks(X_ctrl, X_scipy, X_schur)
    lhs = theorem1_lhs(R, A, B, Q, gamma)
    tol = INEQ_RTOL * scale_of(R @ A, G, Qc)
    checks = [
        *riccati_checks(lhs, R, A, G, Qc, "R"),
        inequality_check(lhs, "Theorem 1", tol, "RA + A^T R - gamma R B B^T R + 2Q <= 0; tol = "
                          "INEQ_RTOL * max(1, ||RA||, ||gamma BB^T||, ||2Q||)"),
        positive_check(R, "R"),
        sym,
        *agreement,
    ]
    K_u, K_w = gains(R, B)
    care_method = "slycot" if control.slycot_check() else "scipy"
    notes = []
    if care_method == "scipy":
        notes.append("python-control has no slycot here, so control.care runs scipy's solver; the "
                     "ordered-Schur Hamiltonian solution is the independent cross-check")
    solver = {"name": "python-control care", "care_method": care_method, "route": "riccati",
              "R_control": X_ctrl, "R_scipy": X_scipy, "R_schur": X_schur, "differences": diffs,
              "hamiltonian": schur_info, "tolerance": tol}
    return Design(Method.THEOREM1.value, gamma, None, R, K_u, K_w, checks, solver, notes)




# --------------------------------------------------------------------------------------
# Theorem 2
# --------------------------------------------------------------------------------------


def _theorem2_from_P(P: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float,
                     mu: float) -> list[Check]:
    lhs = theorem2_lhs(P, A, B, Q, gamma, mu)
    tol = INEQ_RTOL * scale_of(P @ A, P @ (gamma * B @ B.T - np.eye(A.shape[0])) @ P, 2 * Q)
    return [inequality_check(lhs, "Theorem 2", tol, "PA + A^T P - P(gamma BB^T - I)P + 2Q + mu^2 I "
                              "<= 0; tol = INEQ_RTOL * max(1, ||PA||, ||PGP||, ||2Q||)"),
            *gain_checks(P, A, B, gamma, "P")]


def _theorem2_lmi(A: np.ndarray, B: np.ndarray, Q: np.ndarray, gamma: float, mu: float) -> tuple[SdpResult, float]:
    """Congruence of Theorem 2's inequality with ``Pt = P^{-1}``:
    ``A Pt + Pt A^T - gamma BB^T + I + Pt (2Q + mu^2 I) Pt <= 0``, i.e. (Schur complement)
    Corollary 2's ``Xi^(Pt) <= -delta I`` with gamma fixed and no epsilon constraint.
    Objective: minimize ``trace(P) = trace(Pt^{-1})`` (the weight of J*_x(0)) through
    ``[[X, I], [I, Pt]] >= 0``, minimize ``trace(X)``.
    """
    import cvxpy as cp

    d = A.shape[0]
    delta = lmi_margin(A, B, Q)
    Pt = cp.Variable((d, d), symmetric=True)
    X = cp.Variable((d, d), symmetric=True)
    Xi = xi_hat(Pt, A, B, Q, gamma, mu)
    I = np.eye(d)
    cons = [Xi << -delta * np.eye(3 * d), Pt >> delta * I, cp.bmat([[X, I], [I, Pt]]) >> 0]

    def post(v: dict[str, np.ndarray]) -> list[Check]:
        Ptv = (v["Pt"] + v["Pt"].T) / 2
        return [check_lt("Xi^(Pt) < 0 (gamma fixed): lambda_max", lmax(xi_hat(Ptv, A, B, Q, gamma, mu)),
                         0.0, POSTERIORI_FRACTION * delta, f"solver margin delta = {delta:.3g}"),
                positive_check(Ptv, "Pt")]

    return solve_sdp(cp.Minimize(cp.trace(X)), cons, {"Pt": Pt}, post, "Theorem 2 LMI"), delta


def design_theorem2(A: ArrayLike, B: ArrayLike, Q: ArrayLike, gamma: float, mu: float, *,
                    route: str = "auto") -> Design:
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
    A, B, Q = check_system(A, B, Q)
    gamma = check_positive("design.gamma", gamma)
    mu = check_positive("agent.lipschitz", mu, allow_zero=True)
    if route not in ("auto", "riccati", "lmi"):
        raise SpecError("design.route", f"must be 'auto', 'riccati' or 'lmi', got {route!r}")
    _require_stabilizable(A, B)
    d = A.shape[0]
    G, Qc = gamma * B @ B.T - np.eye(d), 2.0 * Q + mu**2 * np.eye(d)
    notes: list[str] = []
    riccati_info: dict[str, Any] = {"tried": False}
    if route in ("auto", "riccati"):
        P0, riccati_info = stabilizing_solution(A, G, Qc)
        riccati_info["tried"] = True
        if P0 is not None:
            P, sym = symmetrize(P0, "P")
            lhs = theorem2_lhs(P, A, B, Q, gamma, mu)
            checks = [*riccati_checks(lhs, P, A, G, Qc, "P"), *_theorem2_from_P(P, A, B, Q, gamma, mu), sym]
            if route == "riccati" or all(c.passed for c in checks):
                K_u, K_w = gains(P, B)
                solver: dict[str, Any] = {"name": "ordered Schur (scipy.linalg.schur, sort='lhp')", "route": "riccati",
                          "hamiltonian": riccati_info}
                return Design(Method.THEOREM2.value, gamma, None, P, K_u, K_w, checks, solver, notes, mu=mu)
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
                          f"({status_words(sdp.status)})")
    Pt, pt_sym = symmetrize(sdp.values["Pt"], "Pt")
    P, sym = symmetrize(np.linalg.inv(Pt), "P")
    checks = [*sdp.checks, *_theorem2_from_P(P, A, B, Q, gamma, mu), pt_sym, sym]
    K_u, K_w = gains(P, B)
    solver = {**sdp.info(), "route": "lmi", "margin": delta,
              "objective": "minimize trace(Pt^{-1}) = trace(P)", "riccati_attempt": riccati_info}
    return Design(Method.THEOREM2.value, gamma, None, P, K_u, K_w, checks, solver, notes + sdp.notes, Rtilde=Pt, mu=mu)




# --------------------------------------------------------------------------------------
# Corollaries 1 and 2
# --------------------------------------------------------------------------------------


def _design_corollary(which: str, A: ArrayLike, B: ArrayLike, Q: ArrayLike, epsilon: float, mu: float,
                      objective: str | None, gamma_max: float) -> Design:
    A, B, Q = check_system(A, B, Q)
    epsilon = check_positive("design.epsilon", epsilon)
    gamma_max = check_positive("design.gamma_max", gamma_max)
    mu = check_positive("agent.lipschitz", mu, allow_zero=True)
    objective = DEFAULT_OBJECTIVE if objective is None else objective
    if objective not in OBJECTIVES:
        raise SpecError("design.objective", f"unknown objective {objective!r} (allowed: {sorted(OBJECTIVES)})")
    _require_stabilizable(A, B)
    import cvxpy as cp

    d = A.shape[0]
    I = np.eye(d)
    delta = lmi_margin(A, B, Q)
    Rt = cp.Variable((d, d), symmetric=True)
    g = cp.Variable()
    cor2 = which == Method.COROLLARY2
    Xi = xi_hat(Rt, A, B, Q, g, mu) if cor2 else xi_tilde(Rt, A, B, Q, g)
    n = Xi.shape[0]
    # Rt >= I/eps is imposed with the relative margin MARGIN_RTOL: at the optimum this constraint is
    # active, and a solution on its boundary fails it in exact arithmetic by the solver's accuracy,
    # so no exact certificate of the design itself would exist.
    cons = [Xi << -delta * np.eye(n), Rt >> (1 + MARGIN_RTOL) * I / epsilon, g >= delta, g <= gamma_max]
    obj: cp.Minimize | cp.Maximize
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
            check_lt(f"{xi_name} < 0: lambda_max", lmax(Xiv), 0.0, POSTERIORI_FRACTION * delta,
                     f"solver imposed {xi_name} <= -delta I, delta = {delta:.3g}"),
            check_ge(f"{rt_name} >= epsilon^-1 I: lambda_min({rt_name} - I/epsilon)", lmin(Rtv - I / epsilon),
                     0.0, INEQ_RTOL * scale_of(Rtv), "tolerance tau = INEQ_RTOL * max(1, ||Rt||_2)"),
            check_gt("gamma > 0", gv, 0.0, POSTERIORI_FRACTION * delta, "solver imposed gamma >= delta"),
        ]

    sdp = solve_sdp(obj, cons, {"Rt": Rt, "gamma": g}, post, f"Corollary {which[-1]} LMI")
    if sdp.values is None:
        raise DesignError(f"no design for epsilon = {epsilon:g}: no solution found for the {which} LMI "
                          f"{xi_name} <= -{delta:.3g} I, {rt_name} >= I/epsilon, {delta:.3g} <= gamma <= "
                          f"{gamma_max:g} ({status_words(sdp.status)})")
    Rtv, rt_sym = symmetrize(sdp.values["Rt"], rt_name)
    gamma = float(sdp.values["gamma"])
    R, sym = symmetrize(np.linalg.inv(Rtv), "R")
    lam_bb = lmax(B @ B.T)
    lhs = theorem2_lhs(R, A, B, Q, gamma, mu) if cor2 else theorem1_lhs(R, A, B, Q, gamma)
    # Schur: Xi <= -delta I  =>  Schur complement <= -delta I  =>  lhs = R S R <= -delta lambda_min(R)^2 I
    strict = POSTERIORI_FRACTION * delta * lmin(R) ** 2
    thm = "Theorem 2" if cor2 else "Theorem 1"
    tau = INEQ_RTOL * scale_of(Rtv)
    eps_tol = epsilon**2 * tau / max(1e-300, 1.0 - epsilon * tau)
    checks = [
        check_le("hypothesis lambda_max(B B^T) <= 1", lam_bb, 1.0, BBT_TOL,
                 "needed for the corollary's J* formula (R B B^T R <= epsilon^2 B B^T)"),
        *sdp.checks,
        check_lt(f"inequality {thm} (strict, via Schur complement) at R = {rt_name}^-1: lambda_max(lhs)",
                 lmax(lhs), 0.0, strict, "margin POSTERIORI_FRACTION * delta * lambda_min(R)^2"),
        check_le("R <= epsilon I: lambda_max(R)", lmax(R), epsilon, eps_tol,
                 f"tolerance = image of the {rt_name} tolerance tau under inversion, "
                 f"epsilon^2 tau / (1 - epsilon tau)"),
        *gain_checks(R, A, B, gamma, "R"),
        rt_sym,
        sym,
    ]
    notes = list(sdp.notes)
    if lam_bb > 1.0 + BBT_TOL:
        notes.append(f"the corollary's hypothesis lambda_max(B B^T) <= 1 fails ({lam_bb:.4g}); gains "
                     f"computed anyway, the J* bound of the corollary does not apply")
    K_u, K_w = gains(R, B)
    solver = {**sdp.info(), "objective": objective, "objective_description": OBJECTIVES[objective],
              "margin": delta, "gamma_bounds": [delta, gamma_max]}
    if objective != "min_gamma" and gamma >= gamma_max * (1 - 1e-3):
        notes.append(f"objective {objective!r} drove gamma to its bound gamma_max = {gamma_max:g}: the "
                     f"result is determined by that bound")
    return Design(which, gamma, epsilon, R, K_u, K_w, checks, solver, notes, Rtilde=Rtv, mu=mu if cor2 else 0.0)


def design_corollary1(A: ArrayLike, B: ArrayLike, Q: ArrayLike, epsilon: float, objective: str | None = None, *,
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
    return _design_corollary(Method.COROLLARY1.value, A, B, Q, epsilon, 0.0, objective, gamma_max)


def design_corollary2(A: ArrayLike, B: ArrayLike, Q: ArrayLike, epsilon: float, mu: float,
                      objective: str | None = None, *, gamma_max: float = GAMMA_MAX) -> Design:
    """Corollary 2: ``gamma > 0`` and ``Pt = Pt^T >= epsilon^{-1} I`` with ``Xi^ < 0``.

    As :func:`design_corollary1` with Corollary 2's ``Xi^`` (Lipschitz constant ``mu``);
    ``P = Pt^{-1}`` satisfies Theorem 2's inequality strictly (Schur complement).
    """
    return _design_corollary(Method.COROLLARY2.value, A, B, Q, epsilon, mu, objective, gamma_max)




# --------------------------------------------------------------------------------------
# the method table and the dispatch on a spec
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MethodSpec:
    """One design method of a spec's ``design.method``.

    Attributes
    ----------
    name : str
        The spec's ``design.method`` (``theorem1`` ...).
    result : str
        The paper's result the method implements (``"Theorem 1"``).
    requires : tuple of str
        ``[design]`` fields the method cannot do without (``gamma``, ``epsilon``, ``K_u``).
    summary : str
        One line: what is solved.
    run : callable
        ``Spec -> Design``.
    solve : callable or None
        ``solve(A, B, Q, *, gamma, epsilon, mu, objective) -> Design``: the design from the
        system's data alone (``None`` for ``given``, whose gains come from the user); the
        falsifier designs its generated cases through it.
    """

    name: str
    result: str
    requires: tuple[str, ...]
    summary: str
    run: Callable[[Spec], Design]
    solve: Callable[..., Design] | None = None


def _need(spec: Spec, name: str) -> Any:
    val = getattr(spec.design, name)
    if val is None:
        raise SpecError(f"design.{name}", f"is required for method {spec.design.method!r}")
    return val


def _solve_theorem1(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *, gamma: float | None, epsilon: float | None,
                    mu: float, objective: str | None) -> Design:
    return design_theorem1(A, B, Q, _required(gamma, "gamma"))


def _solve_theorem2(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *, gamma: float | None, epsilon: float | None,
                    mu: float, objective: str | None) -> Design:
    return design_theorem2(A, B, Q, _required(gamma, "gamma"), mu)


def _solve_corollary1(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *, gamma: float | None, epsilon: float | None,
                      mu: float, objective: str | None) -> Design:
    return design_corollary1(A, B, Q, _required(epsilon, "epsilon"), objective)


def _solve_corollary2(A: ArrayLike, B: ArrayLike, Q: ArrayLike, *, gamma: float | None, epsilon: float | None,
                      mu: float, objective: str | None) -> Design:
    return design_corollary2(A, B, Q, _required(epsilon, "epsilon"), mu, objective)


def _required(value: float | None, name: str) -> float:
    if value is None:
        raise SpecError(f"design.{name}", "is required for this method")
    return float(value)


def _run_theorem1(spec: Spec) -> Design:
    ag = spec.agent
    design = design_theorem1(ag.A, ag.B, spec.Q, _need(spec, "gamma"))
    if ag.mu > 0:
        design.notes.append(f"the agent has a Lipschitz term (mu = {ag.mu:g}); Theorem 1 covers "
                            f"only the linear agent (1)")
    return design


def _run_theorem2(spec: Spec) -> Design:
    ag = spec.agent
    return design_theorem2(ag.A, ag.B, spec.Q, _need(spec, "gamma"), ag.mu)


def _run_corollary1(spec: Spec) -> Design:
    ag = spec.agent
    return design_corollary1(ag.A, ag.B, spec.Q, _need(spec, "epsilon"), spec.design.objective)


def _run_corollary2(spec: Spec) -> Design:
    ag = spec.agent
    return design_corollary2(ag.A, ag.B, spec.Q, _need(spec, "epsilon"), ag.mu, spec.design.objective)


def _run_given(spec: Spec) -> Design:
    ds, ag = spec.design, spec.agent
    form = Method.THEOREM2.value if ag.f is not None else Method.THEOREM1.value
    return audit_given(ag.A, ag.B, spec.Q, _need(spec, "K_u"), ds.gamma, ag.mu, ds.epsilon, ds.R,
                       spec.x0, K_w=ds.K_w, form=form).design


DESIGN_METHODS: dict[str, MethodSpec] = {
    m.name: m for m in (
        MethodSpec(Method.THEOREM1.value, "Theorem 1", ("gamma",),
                   "stabilizing solution of RA + A^T R - gamma R B B^T R + 2Q = 0", _run_theorem1,
                   _solve_theorem1),
        MethodSpec(Method.THEOREM2.value, "Theorem 2", ("gamma",),
                   "P > 0 with PA + A^T P - P(gamma BB^T - I)P + 2Q + mu^2 I <= 0 (Riccati, else LMI)",
                   _run_theorem2, _solve_theorem2),
        MethodSpec(Method.COROLLARY1.value, "Corollary 1", ("epsilon",),
                   "LMI Xi~ < 0 in (gamma, Rt), Rt >= I/epsilon", _run_corollary1, _solve_corollary1),
        MethodSpec(Method.COROLLARY2.value, "Corollary 2", ("epsilon",),
                   "LMI Xi^ < 0 in (gamma, Pt), Pt >= I/epsilon", _run_corollary2, _solve_corollary2),
        MethodSpec(Method.GIVEN.value, "Theorem 1 / Theorem 2 (audit of given gains)", ("K_u",),
                   "audit: some R > 0 with B^T R = K_u satisfies the theorem's inequality", _run_given),
    )
}
"""The design methods by name, in the paper's order (the names of
:data:`gpc_verify.inputs.spec.METHOD_NAMES`, which the spec validation accepts); :func:`design_for_spec`
dispatches on it."""


def design_for_spec(spec: Spec) -> Design:
    """Design (or audit) for a validated :class:`gpc_verify.inputs.spec.Spec`, by ``spec.design.method``.

    ``theorem1`` / ``theorem2`` / ``corollary1`` / ``corollary2`` call the designs above with
    ``spec.agent.A``, ``spec.agent.B``, ``spec.Q``, ``spec.agent.mu`` and ``spec.design``;
    ``given`` returns ``audit_given(...).design`` (Theorem-2 form when the agent has ``f``).
    The table is :data:`DESIGN_METHODS`.
    """
    method = spec.design.method
    entry = DESIGN_METHODS.get(method)
    if entry is None:
        raise SpecError("design.method", f"unknown method {method!r} (one of {', '.join(DESIGN_METHODS)})")
    return entry.run(spec)
