"""Theorem 1 of Xi et al., the remark after the theorem and the cost bound: uniqueness of the
positive definite solution of the Riccati equation, how R, K_u, K_w, the cost weight and the bound
J* of (15) depend on gamma, that a feasible gamma exists, and the suite's alternative argument for
the cost bound J_x <= J* (T1.repair, not the paper's proof).

The proof's steps, eqs. (10)-(21), are decided in :mod:`.theorem1`, the trajectory obligations in
:mod:`.theorem1_runs`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.design.methods import theorem1_lhs

from ._integrator_pair import integrator_pair, integrator_pair_numeric
from ._numeric import (
    hamiltonian_solutions,
    rand_spd,
    riccati_R,
    stabilizable_pair,
    sym_eigmin,
)
from ._outcomes import (
    merge_outcomes,
    numeric_outcome,
)
from ._repair_argument import repair_outcome


@decides("T1.ARE-unique")
def check_ARE(ctx: Context) -> Outcome:
    rng = ctx.rng("T1.ARE-unique")
    n = ctx.n_cases(24, 300)
    tol = 1e-7
    fails, inacc = [], 0
    sym_counts = []
    for j in range(n):
        d = int(rng.integers(2, 4))
        p = int(rng.integers(1, d))
        n_unc = int(j % 3 == 0)
        A, B = stabilizable_pair(rng, d, p, n_unc)
        Q = rand_spd(rng, d, 0.05, 2.0)
        gamma = float(rng.uniform(0.1, 10))
        R = riccati_R(A, B, Q, gamma)
        res = hamiltonian_solutions(A, B, Q, gamma)
        if res["min_gap"] < 1e-6:
            inacc += 1
            continue
        syms = [s for s in res["solutions"] if s["symmetric"]]
        pd = [s for s in syms if s["min_eig"] > tol]
        sym_counts.append(len(syms))
        match = [s for s in pd if np.abs(s["X"] - R).max() <= 1e-6 * max(1.0, np.abs(R).max())]
        rel_res = float(np.abs(theorem1_lhs(R, A, B, Q, gamma)).max() / max(1.0, np.abs(R).max() ** 2))
        if not (len(pd) == 1 and match and sym_eigmin(R) > tol and rel_res < tol):
            fails.append({"A": A, "B": B, "Q": Q, "gamma": gamma, "R_scipy": R,
                          "n_pd_solutions": len(pd), "n_symmetric": len(syms), "uncontrollable_modes": n_unc})
    out = numeric_outcome(n - inacc, fails, tol, "scipy ARE + Hamiltonian eigenvectors", ctx.seed,
                          {"symmetric solutions per instance (min, max)": [min(sym_counts, default=0),
                                                                           max(sym_counts, default=0)],
                           "reading": "'unique positive definite solution' (the ARE has other, indefinite symmetric "
                                      "solutions)"},
                          inaccurate=inacc, what="exactly one PD solution, equal to scipy's")
    return out


def _are_scalar(a: sp.Expr, b: sp.Expr, q: sp.Expr, g: sp.Expr) -> sp.Expr:
    """Positive root of 2 a r - g b^2 r^2 + 2 q = 0 (scalar Theorem-1 ARE)."""
    return (a + sp.sqrt(a**2 + 2 * g * b**2 * q)) / (g * b**2)


def _gamma_sweep(ctx: Context, salt: str) -> dict[str, Any]:
    """Random systems, each with R(gamma) on a gamma grid (cached: shared by T1.gamma.*)."""
    def build():
        rng = ctx.rng(salt)
        n = ctx.n_cases(12, 200)
        grid = np.geomspace(0.05, 50, 10 if ctx.profile == "ci" else 16)
        systems = []
        for j in range(n):
            d = int(rng.integers(1, 4))
            p = int(rng.integers(1, d + 1))
            A, B = stabilizable_pair(rng, d, p, n_unc=int(d == 3 and j % 2 == 0))
            Q = rand_spd(rng, d, 0.05, 2.0)
            Rs = [riccati_R(A, B, Q, float(g)) for g in grid]
            systems.append({"A": A, "B": B, "Q": Q, "R": Rs})
        return {"grid": grid, "systems": systems}
    return ctx.cached("t1.gamma.sweep", build)


SweepMetric = Callable[[dict, np.ndarray, np.ndarray, float, float], dict | None]


def _sweep_check(ctx: Context, metric: SweepMetric, what: str, tol: float) -> Outcome:
    """``metric(system, R(gamma_1), R(gamma_2), gamma_1, gamma_2)`` on consecutive points
    ``gamma_1 < gamma_2`` of the sweep: ``None`` or the violation record."""
    sw = _gamma_sweep(ctx, "T1.gamma")
    grid = sw["grid"]
    fails, cases = [], 0
    for s in sw["systems"]:
        for j in range(len(grid) - 1):
            cases += 1
            viol = metric(s, s["R"][j], s["R"][j + 1], grid[j], grid[j + 1])
            if viol is not None:
                fails.append({"A": s["A"], "B": s["B"], "Q": s["Q"], "gamma_1": float(grid[j]),
                              "gamma_2": float(grid[j + 1]), **viol})
    return numeric_outcome(cases, fails, tol,
                           f"scipy ARE on a gamma grid ({len(grid)} points in [0.05, 50]), random systems",
                           ctx.seed, {"grid": grid.tolist(), "systems": len(sw["systems"])}, what=what)


def _loewner_decrease(M1: np.ndarray, M2: np.ndarray, tol: float, label: str,
                      extra: dict | None = None) -> dict | None:
    """``None`` when ``M1 - M2 >= 0`` up to ``tol`` (relative to ``max |M1|``), else the violation
    record: ``lambda_min(M1 - M2)`` under ``label``, with ``extra``."""
    e = sym_eigmin(M1 - M2)
    return None if e >= -tol * max(1.0, np.abs(M1).max()) else {label: e, **(extra or {})}


@decides("T1.gamma.R")
def check_gamma_R(ctx: Context) -> Outcome:
    tol = 1e-8
    return _sweep_check(ctx, lambda s, R1, R2, *_: _loewner_decrease(R1, R2, tol, "lambda_min(R1 - R2)"),
                        "R(gamma_1) - R(gamma_2) >= 0", tol)


@decides("T1.gamma.Ku")
def check_gamma_Ku(ctx: Context) -> Outcome:
    tol = 1e-9

    def norms(s: dict, R1: np.ndarray, R2: np.ndarray, *_: float) -> dict | None:
        n1, n2 = np.linalg.norm(s["B"].T @ R1, 2), np.linalg.norm(s["B"].T @ R2, 2)
        return None if n2 <= n1 * (1 + tol) + tol else {"||K_u(g1)||": n1, "||K_u(g2)||": n2}
    return _sweep_check(ctx, norms, "||K_u(gamma_2)|| <= ||K_u(gamma_1)||", tol)


@decides("T1.gamma.Kw")
def check_gamma_Kw(ctx: Context) -> Outcome:
    tol = 1e-8

    def gains(s: dict, R1: np.ndarray, R2: np.ndarray, *_: float) -> dict | None:
        B = s["B"]
        return _loewner_decrease(R1 @ B @ B.T @ R1, R2 @ B @ B.T @ R2, tol, "lambda_min(K_w(g1) - K_w(g2))",
                                 {"R1": R1, "R2": R2})
    return _sweep_check(ctx, gains, "K_w(gamma_1) - K_w(gamma_2) >= 0", tol)


@decides("T1.gamma.cost-weight")
def check_gamma_cost_weight(ctx: Context) -> Outcome:
    a, b, q = sp.Integer(-1), sp.Integer(1), sp.Rational(1, 2)
    vals, rs = {}, {}
    ok_are = True
    for g in (sp.Integer(3), sp.Integer(8)):
        r = sp.nsimplify(_are_scalar(a, b, q, g))
        ok_are = ok_are and sp.simplify(2 * a * r - g * b**2 * r**2 + 2 * q) == 0 and bool(r > 0)
        vals[int(g)] = sp.nsimplify(g * r**2 * b**2)
        rs[str(int(g))] = str(r)
    exact_refuted = bool(ok_are and bool(vals[8] > vals[3]))
    tol = 1e-9

    def scaled_gains(s: dict, R1: np.ndarray, R2: np.ndarray, g1: float, g2: float) -> dict | None:
        B = s["B"]
        return _loewner_decrease(g1 * R1 @ B @ B.T @ R1, g2 * R2 @ B @ B.T @ R2, tol, "lambda_min(g1 K_w1 - g2 K_w2)")
    num = _sweep_check(ctx, scaled_gains, "gamma_1 K_w(gamma_1) - gamma_2 K_w(gamma_2) >= 0", tol)
    exact = Outcome(Verdict.REFUTED if exact_refuted else Verdict.INCONCLUSIVE,
                    Evidence(method="exact scalar ARE", cases=1, failures=int(exact_refuted), tolerance=0.0,
                             counterexample={"A": [[-1]], "B": [[1]], "Q": [["1/2"]],
                                             "gamma K_w": {str(k): str(v) for k, v in vals.items()},
                                             "R": rs} if exact_refuted else None),
                    f"gamma K_w = {vals[3]} at gamma = 3 < {vals[8]} at gamma = 8")
    return merge_outcomes({"exact scalar": exact, "random systems": num}, "sympy + scipy")


def _pair_Jstar(ctx: Context, gamma: sp.Expr, q: sp.Expr = sp.Integer(1), z0: sp.Expr = sp.sqrt(2)) -> dict[str, Any]:
    """J* = J*_x(0) + J*_x(t) of Theorem 1 for the two-agent integrator (A = 0, B = 1) with the
    ARE solution r = sqrt(2q/gamma): J* = r z0^2 + gamma r^2 int_0^oo zeta^2 (exact)."""
    r = sp.sqrt(2 * q / gamma)
    pc = integrator_pair(r, z0)
    J0 = r * z0**2
    Jt = gamma * r**2 * pc.int_zeta2_inf
    return {"gamma": gamma, "r": sp.nsimplify(r), "J*_x0": sp.nsimplify(J0), "J*_xt": sp.simplify(Jt),
            "J*": sp.simplify(J0 + Jt), "checks": pc.verified, "int": pc.int_zeta2_inf, "pc": pc}


@decides("T1.gamma.Jstar")
def check_gamma_Jstar(ctx: Context) -> Outcome:
    gs = [sp.Rational(1, 2), sp.Integer(2), sp.Integer(8), sp.Integer(32)]
    rows = [ctx.cached(f"pairJ.{g}", partial(_pair_Jstar, ctx, g)) for g in gs]
    tol = 1e-7
    num_err = 0.0
    for row in rows:
        num = integrator_pair_numeric(float(row["r"]), math.sqrt(2))
        num_err = max(num_err, abs(num["int_zeta2"] - float(row["int"])))
    increases = [(rows[j], rows[j + 1]) for j in range(len(rows) - 1)
                 if (rows[j + 1]["J*"] - rows[j]["J*"]).is_positive]
    checks_ok = all(all(r["checks"].values()) for r in rows) and num_err <= tol
    table = {str(r["gamma"]): {"R": str(r["r"]), "J*": str(r["J*"]), "J*_float": float(r["J*"])} for r in rows}
    g = sp.Symbol("gamma", positive=True)
    r_g = sp.sqrt(2 / g)
    J_g = r_g * 2 + g * (sp.sqrt(1 + 2 * r_g) - 1) / 2  # J*(gamma) for q = 1, z0^2 = 2 (closed form above)
    lim_J = sp.limit(J_g, g, sp.oo)
    disagree = jstar_table_disagreements(J_g, g, rows)
    same = not disagree
    verdict, reason = jstar_verdict(checks_ok, same, bool(increases))
    refuted = verdict == Verdict.REFUTED
    cex = None
    if refuted:
        r1, r2 = increases[0]
        cex = {"A": [[0]], "B": [[1]], "Q": [[1]], "N": 2, "edges": [[1, 2]], "x(0)": [1, -1],
               "gamma_1": str(r1["gamma"]), "J*(gamma_1)": str(r1["J*"]), "gamma_2": str(r2["gamma"]),
               "J*(gamma_2)": str(r2["J*"]), "floats": [float(r1["J*"]), float(r2["J*"])]}
    ev = Evidence(method="exact closed form; integral cross-checked with solve_ivp (DOP853, rtol 1e-11)",
                  cases=len(rows), failures=len(increases) if refuted else 0, tolerance=tol, counterexample=cex,
                  details={"J*(gamma)": table, "max |int_numeric - int_exact|": num_err,
                           "J*(gamma) closed form": str(J_g), "agrees with the table": same,
                           "closed form disagrees at gamma": disagree,
                           "lim_{gamma -> oo} J*(gamma)": str(lim_J),
                           "what holds": "J*_x(0) = r z0^2 decreases (T1.gamma.R); J*_x(t) increases"})
    grid = "J*(gamma): " + ", ".join(f"{k}: {v['J*_float']:.4f}" for k, v in table.items())
    if refuted:
        r1, r2 = increases[0]
        grid = (f"J* increases with gamma: J*(gamma = {r1['gamma']}) = {float(r1['J*']):.4g} < "
                f"J*(gamma = {r2['gamma']}) = {float(r2['J*']):.4g} (two integrator agents, A = 0, B = Q = 1, "
                f"x(0) = (1, -1); J* -> {lim_J} as gamma -> oo); {grid}")
    if reason:
        ev.details["inconclusive because"] = reason
        grid = f"{reason}; {grid}"
    return Outcome(verdict, ev, grid)


def jstar_table_disagreements(J_g: sp.Expr, g: sp.Symbol, rows: list[dict[str, Any]]) -> list[str]:
    """The gammas of ``rows`` whose exact ``J*`` differs from the closed form ``J_g(gamma)``.

    Cross-check of T1.gamma.Jstar: the table of ``J* = J*_x(0) + J*_x(t)`` (built from the
    integrator pair's exact trajectory) against ``J*(gamma)`` in closed form (Theorem 1's cost)."""
    return [str(r["gamma"]) for r in rows if sp.simplify(J_g.subs(g, r["gamma"]) - r["J*"]) != 0]


def jstar_verdict(checks_ok: bool, table_agrees: bool, increases: bool) -> tuple[Verdict, str]:
    """Verdict of T1.gamma.Jstar and, when inconclusive, the reason.

    ``checks_ok``: the exact trajectory's checks and the numeric integral agree; ``table_agrees``:
    the table of ``J*`` agrees with its closed form; ``increases``: ``J*`` increases between two
    consecutive gammas of the table. A failed cross-check leaves the verdict inconclusive."""
    if not checks_ok:
        return Verdict.INCONCLUSIVE, "the exact trajectory's checks or the numeric integral disagree"
    if not table_agrees:
        return Verdict.INCONCLUSIVE, "the table of J*(gamma) disagrees with its closed form"
    return (Verdict.REFUTED if increases else Verdict.HOLDS), ""


@decides("T1.gamma.exists")
def check_gamma_exists(ctx: Context) -> Outcome:
    r1 = ctx.cached("pairJ.2", lambda: _pair_Jstar(ctx, sp.Integer(2)))
    r2 = ctx.cached("pairJ.8", lambda: _pair_Jstar(ctx, sp.Integer(8)))
    checks_ok = all(r1["checks"].values()) and all(r2["checks"].values())
    ok = bool((r2["r"] < r1["r"]) and (r2["J*"] - r1["J*"]).is_negative and checks_ok)
    ev = Evidence(method="exact witness", cases=1, failures=0, tolerance=0.0,
                  details={"witness": {"A": [[0]], "B": [[1]], "Q": [[1]], "x(0)": [1, -1], "N": 2,
                                       "gamma=2": {"K_u": str(r1["r"]), "J*": str(r1["J*"])},
                                       "gamma=8": {"K_u": str(r2["r"]), "J*": str(r2["J*"])}}})
    ev.details["scope"] = "existential claim: one exact witness proves it"
    if not checks_ok:
        # the witness's exact trajectory failed its own checks: it neither proves nor refutes
        ev.details["inconclusive because"] = "the integrator pair's exact trajectory fails its checks"
        return Outcome(Verdict.INCONCLUSIVE, ev, "witness not established: the exact trajectory fails its checks")
    text = f"gamma 2 -> 8: K_u {r1['r']} -> {r2['r']}, J* {float(r1['J*']):.4f} -> {float(r2['J*']):.4f}"
    if not ok:
        # one witness that fails does not refute an existential claim
        ev.details["inconclusive because"] = "the witness gamma 2 -> 8 does not decrease both K_u and J*"
        return Outcome(Verdict.INCONCLUSIVE, ev, "witness fails: " + text)
    return Outcome(Verdict.PROVED, ev, text, scope=Scope.GENERAL)


@decides("T1.repair")
def check_repair(ctx: Context) -> Outcome:
    return repair_outcome(ctx, nonlinear=False,
                          argument="W(h) - W(0) <= gamma int_0^h x^T(L_N (x) K_w)x - J_xh, W >= 0, "
                                   "W(0) = J*_x(0) (M.eq17)")
