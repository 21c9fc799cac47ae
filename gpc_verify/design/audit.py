"""Audit of given gains (method ``given``): does some ``R > 0`` with ``B^T R = K_u`` satisfy the
inequality of Theorem 1 or Theorem 2?

With ``K_u`` fixed, ``K_w = K_u^T K_u`` is fixed too and the theorem's inequality is an LMI in
``R`` under the linear constraint ``B^T R = K_u`` (:func:`gpc_verify.design.conditions.audit_lhs`); it
is solved with cvxpy + Clarabel (:func:`gpc_verify.design.sdp.solve_sdp`) and every returned ``R`` is
re-checked with numpy. An infeasible audit is a result, not an exception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from gpc_verify.core.errors import SpecError
from gpc_verify.core.tolerances import (
    AUDIT_R_MIN,
    AUDIT_REG_J,
    AUDIT_REG_MARGIN,
    AUDIT_RTOL,
    GAMMA_BISECT_RTOL,
    GAMMA_MAX,
    GAMMA_MIN_SEARCH,
)
from gpc_verify.core.validate import as_matrix, check_positive, check_system
from gpc_verify.core.verdict import Check, check_le, jsonable
from gpc_verify.design.conditions import audit_lhs, theorem1_lhs, theorem2_lhs
from gpc_verify.design.numeric import inequality_check, lmax, lmin, norm2, positive_check, scale_of, symmetrize
from gpc_verify.design.result import Design
from gpc_verify.design.sdp import solve_sdp
from gpc_verify.inputs.method import RICCATI_METHODS, Method
from gpc_verify.inputs.model import is_stabilizable

__all__ = ["Audit", "AuditVariant", "audit_given"]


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
        out: dict[str, Any] = {"name": self.name, "status": self.status, "certificate": self.certificate,
                               "strict": self.strict}
        out.update({k: getattr(self, k) for k in ("margin", "posteriori_margin", "objective", "objective_value",
                                                  "gamma", "solve_time", "R")})
        out["checks"] = [c.to_json() for c in self.checks]
        return jsonable(out)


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


def _certificate_checks(R: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, K_u: np.ndarray,
                        gamma: float, mu: float, form: str, epsilon: float | None,
                        rtol: float) -> tuple[list[Check], float]:
    """A-posteriori checks that ``R`` certifies ``K_u`` for the theorem's (non-strict) inequality."""
    R, sym = symmetrize(R, "R")
    lhs = theorem1_lhs(R, A, B, Q, gamma) if form == Method.THEOREM1 else theorem2_lhs(R, A, B, Q, gamma, mu)
    tol = rtol * scale_of(R @ A, gamma * K_u.T @ K_u, 2 * Q, R @ R if form == Method.THEOREM2 else Q)
    thm = "Theorem 1" if form == Method.THEOREM1 else "Theorem 2"
    checks = [
        inequality_check(lhs, thm, tol, f"non-strict (the theorem's <= 0); tol = {rtol:g} * scale"),
        check_le("B^T R = K_u: max|B^T R - K_u|", float(np.max(np.abs(B.T @ R - K_u))), 0.0,
                 rtol * max(1.0, float(np.max(np.abs(K_u)))), error_measure=True),
        positive_check(R, "R"),
        sym,
    ]
    if epsilon is not None:
        checks.append(check_le("R <= epsilon I: lambda_max(R)", lmax(R), epsilon, rtol * epsilon))
    return checks, -lmax(lhs)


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
    import cvxpy as cp

    d = A.shape[0]
    R = cp.Variable((d, d), symmetric=True)
    M = audit_lhs(form, A, Q, K_u, R, gamma, mu)
    cons = [B.T @ R == K_u, R >> AUDIT_R_MIN * np.eye(d)]
    if epsilon is not None:
        cons.append(R << epsilon * np.eye(d))
    variables: dict[str, cp.Expression] = {"R": R}
    if X0 is not None:
        N = X0.shape[0]
        W = X0.T @ (np.eye(N) - np.ones((N, N)) / N) @ X0
        cons.append(M << 0)
        eta = AUDIT_REG_J * max(1.0, norm2(W))
        obj: cp.Minimize | cp.Maximize = cp.Minimize(cp.trace(W @ R) + eta * cp.trace(R))
        objective = (f"minimize J*_x(0) = trace(X0^T L_N X0 R) + {eta:.3g} trace(R), inequality non-strict; "
                     f"the reported J*_x(0) is trace(X0^T L_N X0 R) at the returned R")
    else:
        t = cp.Variable()
        t_cap = max(1.0, norm2(2 * Q))
        eta = AUDIT_REG_MARGIN * max(1.0, norm2(A))
        cons += [M << -t * np.eye(M.shape[0]), t <= t_cap]
        variables["t"] = t
        obj = cp.Maximize(t - eta * cp.trace(R))
        objective = (f"maximize t - {eta:.3g} trace(R) in M(R) <= -t I, t <= {t_cap:.3g}; the reported "
                     f"margin t is achieved by the returned R (a lower bound on the best margin)")

    def post(v: dict[str, np.ndarray]) -> list[Check]:
        return _certificate_checks(v["R"], A, B, Q, K_u, gamma, mu, form, epsilon, rtol)[0]

    sdp = solve_sdp(obj, cons, variables, post, name)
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


def audit_given(A: ArrayLike, B: ArrayLike, Q: ArrayLike, K_u: ArrayLike, gamma: float | None, mu: float = 0.0,
                epsilon: float | None = None, R: ArrayLike | None = None, x0: ArrayLike | None = None, *,
                K_w: ArrayLike | None = None, form: str | None = None, rtol: float = AUDIT_RTOL) -> Audit:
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
    A, B, Q = check_system(A, B, Q)
    d, p = A.shape[0], B.shape[1]
    K_u = as_matrix("design.K_u", K_u, p, d)
    gamma = None if gamma is None else check_positive("design.gamma", gamma)
    mu = check_positive("agent.lipschitz", mu, allow_zero=True)
    epsilon = None if epsilon is None else check_positive("design.epsilon", epsilon)
    form = form or (Method.THEOREM2.value if mu > 0 else Method.THEOREM1.value)
    if form not in RICCATI_METHODS:
        raise SpecError("design.form", f"must be 'theorem1' or 'theorem2', got {form!r}")
    R_given = None if R is None else as_matrix("design.R", R, d, d)
    K_w_given = None if K_w is None else as_matrix("design.K_w", K_w, d, d)
    X0 = None
    if x0 is not None:
        X0 = as_matrix("initial.x0", x0, None, d)
        if X0.shape[0] < 2:
            raise SpecError("initial.x0", f"needs N >= 2 agents (rows), got {X0.shape[0]}")

    notes: list[str] = []
    K_w_theorem = K_u.T @ K_u
    kw_diff = None
    checks: list[Check] = []
    if K_w_given is not None:
        kw_diff = float(np.max(np.abs(K_w_given - K_w_theorem)))
        kw_check = check_le("given K_w = K_u^T K_u: max abs difference (informational)", kw_diff, 0.0,
                            rtol * max(1.0, float(np.max(np.abs(K_w_theorem)))),
                            "the theorem's K_w = R B B^T R = K_u^T K_u; the design uses K_u^T K_u",
                            error_measure=True)
        checks.append(kw_check)
        if kw_check.passed:
            notes.append(f"given K_w agrees with K_u^T K_u (max abs difference {kw_diff:.3g}, "
                         f"tolerance {kw_check.tolerance:.3g})")
        else:
            notes.append(f"given K_w differs from K_u^T K_u = R B B^T R by {kw_diff:.3g} (max abs, tolerance "
                         f"{kw_check.tolerance:.3g}); the design uses K_u^T K_u")
    KB = K_u @ B
    if np.max(np.abs(KB - KB.T)) > 1e-9 * max(1.0, float(np.max(np.abs(KB)))) or lmin(KB) <= 0:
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
                "margin_cap": f"t <= max(1, ||2Q||_2) = {max(1.0, norm2(2 * Q)):.4g}",
                "inequality": "non-strict (<= 0), as in Theorems 1-2"}
    solver = {"name": "cvxpy + CLARABEL", "audit_form": form, "certificate_variant": chosen.name if chosen else None,
              "status": basis.status, "margin": main.margin, "posteriori_margin": main.posteriori_margin,
              "objective": basis.objective, "solve_time": basis.solve_time, **settings}
    design = Design(Method.GIVEN.value, basis.gamma if chosen else gamma_used, epsilon, chosen.R if chosen else None,
                    K_u, K_w_theorem, list(basis.checks), solver, list(notes), mu=mu)
    for v in variants:
        checks += [Check(f"[{v.name}] {c.name}", c.value, c.tolerance, c.passed, c.detail) for c in v.checks]
    return Audit(form, gamma_used, mu, epsilon, K_u, K_w_given, kw_diff, variants, checks, design,
                 J_star_x0, notes, settings)


