"""Theorem 1 of Xi et al. (linear agents (1), protocol (2), Riccati inequality
``RA + A^T R - gamma R B B^T R + 2Q <= 0``): the proof step by step, eqs. (10)-(21), the
remark after the theorem, and the suite's alternative argument for the cost bound.

Layout: *static obligations* (exact / numeric checks that need no simulation of the
switched closed loop) first; at the end a marked section *trajectory obligations
(simulation)* which the simulation part of the suite extends.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core import tolerances
from gpc_verify.core.tolerances import DISTRIBUTED_TOL, EQ19_TOL, EQ20_CROSS_CHECK_RTOL, EQ20_TOL, JX_GROWTH_TOL
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.design.methods import theorem1_lhs
from gpc_verify.search import cases as FC

from . import _general as GP
from . import _trajectory as TR
from ._deciders import decides_once
from ._graphs import (
    K3,
    L_N,
    P3,
    S4,
    edges_complete,
    edges_path,
    exact_basis,
    graph_families,
    spec_basis,
)
from ._integrator_pair import integrator_pair, integrator_pair_numeric, pair_example, pair_lyapunov
from ._numeric import (
    construct_A,
    hamiltonian_solutions,
    rand_spd,
    riccati_R,
    stabilizable_pair,
    sym_eigmax,
    sym_eigmin,
)
from ._outcomes import (
    IdentityCase,
    combine,
    general_with_instances,
    identity_outcome,
    merge_outcomes,
    numeric_outcome,
)
from ._repair_argument import repair_numeric, repair_parts
from ._setups import AdaptiveSetup, make_setup
from ._symbolic import kron, scalar, sym_matrix, sym_symmetric
from .model_identities import pair_sum_quadratic, state_vector

THEOREM = "theorem1"


def _setup(ctx: Context, spec: tuple, d: int, gains: str) -> AdaptiveSetup:
    """Cached symbolic setups (their V and V-dot expansions are shared by several checks)."""
    key = f"t1.setup.{spec[0]}.{d}.{gains}"
    return ctx.cached(key, lambda: make_setup(spec_basis(spec), d, 1, gains=gains))


def _vdot(ctx: Context, spec: tuple, d: int, gains: str) -> sp.Expr:
    s = _setup(ctx, spec, d, gains)
    return ctx.cached(f"t1.vdot.{spec[0]}.{d}.{gains}", lambda: s.Vdot_chain())


def _small_specs(ctx: Context) -> list[tuple[tuple, int]]:
    """(graph, d) pairs used for the symbolic checks on the Lyapunov function."""
    base = [(P3, 1), (P3, 2), (K3, 1), (S4, 1)]
    if ctx.profile == "thorough":
        base += [(K3, 2), (("cycle C_4", 4, tuple(sorted({(0, 1), (1, 2), (2, 3), (0, 3)}))), 1)]
    return base


# ======================================================================================
# static obligations
# ======================================================================================


@decides("T1.eq11")
def check_eq11(ctx: Context) -> Outcome:
    cases = []
    for spec, d in _small_specs(ctx):
        s = _setup(ctx, spec, d, "general")
        z = s.zeta()
        Ut = s.Ut
        R, A, B, Ku = s.R, s.A, s.B, s.Ku
        M = kron(sp.eye(s.n - 1), R * A + A.T * R) - kron(Ut.T * s.Lw() * Ut, R * B * Ku + Ku.T * B.T * R)
        t1 = scalar(z.T * M * z)
        t2 = sum((( s.w[s.pair(i, k)] + s.l(i, k)) * s.wdot(i, k) for i in range(s.n) for k in s.neighbors(i)),
                 sp.Integer(0))
        t3 = -s.gamma / s.n * sum((s.wdot(i, k) for i in range(s.n) for k in range(s.n) if k != i), sp.Integer(0))
        cases.append(IdentityCase(f"{spec[0]}, d={d}", _vdot(ctx, spec, d, "general"), t1 + t2 + t3))
    inst = identity_outcome(cases, "sympy chain rule, exact eigenbases",
                            "; ".join(f"{sp_[0]} d={d}" for sp_, d in _small_specs(ctx)) + ", p = 1, general K_u, K_w",
                            {"reading": "missing '+' in the typeset (11) restored"})
    return general_with_instances(GP.eq11_general(), inst, "general proof (Kronecker algebra + index calculus); "
                                  "exact instances as cross-checks",
                                  {"reading": "missing '+' in the typeset (11) restored"})


def eq12_cases(ctx: Context, LN_fn: Callable[[int], sp.Matrix] = L_N) -> list[IdentityCase]:
    """Instances of (12) (``LN_fn`` replaceable by a test)."""
    cases = []
    for n in range(2, 6):
        fams = graph_families(n, ctx.profile, rational_only=True)
        if ctx.profile == "ci":
            fams = fams[:2]
        for name, edges in fams:
            for d in (1, 2):
                if ctx.profile == "ci" and d == 2 and n > 4:
                    continue
                s = make_setup(exact_basis(n, tuple(edges), name), d, 1)
                lhs = (sum(((s.w[s.pair(i, k)] + s.l(i, k)) * s.wdot(i, k) for i in range(n) for k in s.neighbors(i)),
                           sp.Integer(0))
                       - s.gamma / n * sum((s.wdot(i, k) for i in range(n) for k in range(n) if k != i), sp.Integer(0)))
                M = s.Lw() - s.L0() - s.gamma * LN_fn(n)
                rhs = 2 * scalar(s.X.T * kron(M, s.Kw) * s.X)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    return cases


@decides("T1.wdot>=0")
def check_wdot_nonneg(ctx: Context) -> Outcome:
    cases = []
    for d in (1, 2, 3):
        for p in (1, 2):
            R, B = sym_symmetric("r", d), sym_matrix("b", d, p)
            e = sym_matrix("e", d, 1)  # e = x_k - x_i
            v = B.T * R * e
            cases.append(IdentityCase(f"d={d}, p={p}", scalar(e.T * R * B * B.T * R * e), scalar(v.T * v)))
    inst = identity_outcome(cases, "sympy", "d = 1..3, p = 1..2, symbolic R, B, x_k - x_i",
                            {"argument": "w' is a squared norm; w(0) = 1 and resets to 1 give w >= 1"})
    return general_with_instances(GP.gram_general("w'"), inst, "general proof (Kronecker algebra, any d, p); "
                                  "exact instances as cross-checks",
                                  {"argument": "w' is a squared norm; w(0) = 1 and resets to 1 give w >= 1"})


@decides("T1.eq12")
def check_eq12(ctx: Context) -> Outcome:
    scope = ("N = 2..5, 2 graphs per N, d = 1 (d = 2 for N <= 4)" if ctx.profile == "ci"
             else "N = 2..5, all rational-spectrum test graphs, d = 1..2")
    inst = identity_outcome(eq12_cases(ctx), "sympy exact", scope + ", general (non-symmetric) K_w")
    return general_with_instances(GP.eq12_general(), inst, "general proof (index calculus, symbolic N and graph, "
                                  "any d and K_w); exact instances as cross-checks")


@decides("T1.eq13")
def check_eq13(ctx: Context) -> Outcome:
    cases = []
    for n in range(2, 5):
        fams = graph_families(n, ctx.profile, rational_only=True)
        for gi, (name, edges) in enumerate(fams[:3] if ctx.profile == "ci" else fams):
            b = exact_basis(n, tuple(edges), name)
            Ut = b.U()[:, 1:]
            cases.append(IdentityCase(f"{name}: U~^T L_N U~ = I", Ut.T * L_N(n) * Ut, sp.eye(n - 1)))
            cases.append(IdentityCase(f"{name}: U~^T L_0 U~ = diag(lambda_2..)", Ut.T * b.L0 * Ut,
                                      sp.diag(*b.lams[1:])))
            for d in (1, 2):
                if ctx.profile == "ci" and d == 2 and (gi > 0 or n > 3):
                    continue
                s = make_setup(b, d, 1)
                M = s.Lw() - s.L0() - s.gamma * L_N(n)
                lhs = scalar(s.X.T * kron(M, s.Kw) * s.X)
                z = s.zeta()
                Mz = Ut.T * s.Lw() * Ut - Ut.T * s.L0() * Ut - s.gamma * sp.eye(n - 1)
                rhs = scalar(z.T * kron(Mz, s.Kw) * z)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    inst = identity_outcome(cases, "sympy exact", "graphs N = 2..4 (rational spectra; 3 per N in ci), d = 1"
                            + (", d = 2 on one graph for N = 2, 3" if ctx.profile == "ci" else "..2"))
    return general_with_instances(GP.eq13_general(), inst, "general proof (Kronecker algebra); exact instances as "
                                  "cross-checks")


@decides("T1.Vdot")
def check_vdot(ctx: Context) -> Outcome:
    cases = []
    for spec, d in _small_specs(ctx):
        s = _setup(ctx, spec, d, "theorem")
        b = s.basis
        xt = s.xtilde()
        R, A, B, g = s.R, s.A, s.B, s.gamma
        rhs = sum((scalar(xt[i].T * (R * A + A.T * R - 2 * (b.lams[i] + g) * R * B * B.T * R) * xt[i])
                   for i in range(1, s.n)), sp.Integer(0))
        cases.append(IdentityCase(f"{spec[0]}, d={d}", _vdot(ctx, spec, d, "theorem"), rhs))
    inst = identity_outcome(cases, "sympy chain rule", "; ".join(f"{sp_[0]} d={d}" for sp_, d in _small_specs(ctx))
                            + ", p = 1, symbolic A, B, R")
    return general_with_instances(GP.vdot_general(), inst, "general proof ((11)-(13) in the Kronecker algebra with "
                                  "K_u = B^T R, K_w = R B B^T R); exact instances as cross-checks")


@decides("T1.translation")
def check_translation(ctx: Context) -> Outcome:
    lam, g = sp.symbols("lambda gamma", positive=True)
    cases = []
    for d in (1, 2, 3):
        for p in (1, 2):
            R = sym_symmetric("r", d)
            A = sym_matrix("a", d, d)
            B = sym_matrix("b", d, p)
            big = R * A + A.T * R - 2 * g * R * B * B.T * R
            small = R * A + A.T * R - 2 * (lam + g) * R * B * B.T * R
            K = B.T * R
            cases.append(IdentityCase(f"d={d}, p={p}", big - small, 2 * lam * K.T * K))
    exact = general_with_instances(
        GP.gram_general("(RA"),
        identity_outcome(cases, "sympy", "d = 1..3, p = 1..2, symbolic R, A, B, lambda, gamma"),
        "general proof (Kronecker algebra, any d, p); exact instances as cross-checks",
        {"argument": "difference = 2 lambda K^T K with K = B^T R: PSD for lambda > 0"})
    rng = ctx.rng("T1.translation")
    n = ctx.n_cases(200, 5000)
    tol = 1e-10
    fails = []
    for _ in range(n):
        d = int(rng.integers(1, 5))
        p = int(rng.integers(1, 3))
        R = rand_spd(rng, d)
        A = rng.normal(size=(d, d))
        B = rng.normal(size=(d, p))
        lam_v = float(rng.uniform(1e-3, 10))
        g_v = float(rng.uniform(0.1, 10))
        K = R @ B @ B.T @ R
        big = R @ A + A.T @ R - 2 * g_v * K
        small = R @ A + A.T @ R - 2 * (lam_v + g_v) * K
        if sym_eigmin(big - small) < -tol * max(1.0, np.abs(K).max()):
            fails.append({"R": R, "A": A, "B": B, "lambda": lam_v, "gamma": g_v})
    num = numeric_outcome(n, fails, tol, "random instances (numpy eigvalsh), relative tolerance",
                          ctx.seed, what="big - small >= 0")
    return merge_outcomes({"exact": exact, "numeric": num}, "sympy Gram-form identity + numeric corroboration",
                          corroboration=("numeric",))


def _riccati_instances(rng: np.random.Generator, n: int) -> list[dict]:
    """Instances satisfying Theorem 1's hypothesis: half with R = the ARE solution (equality),
    half built so that the Riccati expression equals -D (strict)."""
    out = []
    for j in range(n):
        d = int(rng.integers(1, 5))
        p = int(rng.integers(1, min(d, 2) + 1))
        Q = rand_spd(rng, d, 0.05, 2.0)
        gamma = float(rng.uniform(0.1, 10))
        if j % 2 == 0:
            A, B = stabilizable_pair(rng, d, p, n_unc=int(d >= 3))
            R = riccati_R(A, B, Q, gamma)
            kind = "ARE solution (equality)"
        else:
            R = rand_spd(rng, d)
            B = rng.normal(size=(d, p))
            D = rand_spd(rng, d, 0.0, 1.0) * rng.uniform(0, 1)
            A = construct_A(R, B, Q, gamma, D, rng)
            kind = "constructed (Riccati = -D)"
        out.append({"A": A, "B": B, "Q": Q, "gamma": gamma, "R": R, "kind": kind})
    return out


@decides("T1.strict")
def check_strict(ctx: Context) -> Outcome:
    g = sp.Symbol("gamma", positive=True)
    cases = []
    for d in (1, 2, 3):
        R, A, B, Q = sym_symmetric("r", d), sym_matrix("a", d, d), sym_matrix("b", d, 1), sym_symmetric("q", d)
        ric = R * A + A.T * R - g * R * B * B.T * R + 2 * Q
        K = B.T * R
        cases.append(IdentityCase(f"d={d}", R * A + A.T * R - 2 * g * R * B * B.T * R, ric - 2 * Q - g * K.T * K))
    exact = general_with_instances(
        GP.gram_general("RA"), identity_outcome(cases, "sympy", "d = 1..3, p = 1"),
        "general proof (Kronecker algebra, any d, p); exact instances as cross-checks",
        {"argument": "Riccati <= 0, Q > 0, K^T K >= 0 give LHS <= -2Q < 0"})
    rng = ctx.rng("T1.strict")
    n = ctx.n_cases(60, 1000)
    tol = 1e-8
    fails, inacc = [], 0
    worst = -math.inf
    for inst in _riccati_instances(rng, n):
        A, B, Q, gamma, R = inst["A"], inst["B"], inst["Q"], inst["gamma"], inst["R"]
        scale = max(1.0, np.abs(R).max() ** 2 * max(1.0, np.abs(B).max() ** 2), np.abs(R @ A).max())
        hyp = sym_eigmax(theorem1_lhs(R, A, B, Q, gamma))
        if hyp > tol * scale or sym_eigmin(R) <= 0:
            inacc += 1  # hypothesis not met numerically (solver inaccuracy)
            continue
        lhs = sym_eigmax(R @ A + A.T @ R - 2 * gamma * R @ B @ B.T @ R)
        bound = -2 * sym_eigmin(Q)
        worst = max(worst, lhs - bound)
        if not (lhs <= bound + tol * scale and lhs < 0):
            fails.append({**inst, "lambda_max(LHS)": lhs, "-2 lambda_min(Q)": bound})
    num = numeric_outcome(n - inacc, fails, tol, "numpy eigvalsh; tolerance relative to ||R||^2||B||^2",
                          ctx.seed, {"max(lambda_max(LHS) + 2 lambda_min(Q))": worst}, inaccurate=0,
                          what="lambda_max(RA+A^TR-2gRBB^TR) <= -2 lambda_min(Q) < 0")
    num.evidence.details["hypothesis_not_met_numerically"] = inacc
    return merge_outcomes({"exact": exact, "numeric": num}, "sympy + numeric", corroboration=("numeric",))


@decides("T1.Jxh")
def check_Jxh(ctx: Context) -> Outcome:
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile)[:2]:
            b = exact_basis(n, tuple(edges), name)
            for d in (1, 2):
                xs, X = state_vector(n, d)
                Q = sym_symmetric("q", d)
                lhs = pair_sum_quadratic(xs, Q) / n
                rhs = 2 * b.zeta_form(X, d, Q)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    inst = identity_outcome(cases, "sympy exact", "2 graphs per N = 2..5, d = 1..2")
    return general_with_instances(GP.jxh_general(), inst, "general proof ((14) by index calculus, (15) by Kronecker "
                                  "algebra); exact instances as cross-checks")


@decides("T1.eq16")
def check_eq16(ctx: Context) -> Outcome:
    r, z0, gamma, q = sp.Integer(1), sp.sqrt(2), sp.Integer(2), sp.Integer(1)
    # Theorem 1 data: A = 0, B = 1, Q = q, gamma = 2: R = 1 solves RA + A^T R - gamma R B B^T R + 2Q = 0
    ric = 0 - gamma * r**2 + 2 * q
    pl = pair_lyapunov(ctx, r, z0, gamma, q, gamma12=pair_example(ctx, r, z0).c)
    pc = pl["pc"]
    wh = pl["w_h"]
    int_inf = pc.int_zeta2_inf
    rhs = -gamma * pl["Kw"] * int_inf + pl["V0"] - pl["V"]
    lhs = pl["Jxh"]
    gap = sp.simplify(rhs - lhs)  # as a function of w_h in [1, c)
    gap0 = sp.nsimplify(sp.simplify(gap.subs(wh, 1)))
    # the set of h where (16) fails: gap(w_h) < 0, gap linear? solve gap = 0 for w_h
    wstar = sp.solve(sp.Eq(gap, 0), wh)
    wstar = [w for w in wstar if w.is_real and w > 1]
    hstar = None
    if wstar:
        ws = wstar[0]
        hstar = sp.simplify((sp.atanh(ws / pc.c) - sp.atanh(1 / pc.c)) / (2 * pc.r * pc.c))
    num = integrator_pair_numeric(float(r), float(z0))
    tol = 1e-7
    num_ok = abs(num["int_zeta2"] - float(int_inf)) <= tol
    example_ok = bool(ric == 0 and all(pc.verified.values()) and num_ok)
    refuted = example_ok and bool(gap0.is_negative)
    verdict = (Verdict.REFUTED if refuted else Verdict.HOLDS) if example_ok else Verdict.INCONCLUSIVE
    cex = None
    if refuted:
        cex = {"A": [[0]], "B": [[1]], "Q": [[1]], "gamma": 2, "R": [[1]], "K_u": [[1]], "K_w": [[1]],
               "N": 2, "edges": [[1, 2]], "x(0)": [1, -1], "w_12(0)": 1, "h": 0,
               "J_x0": 0, "int_0^oo x~_2^T K_w x~_2 dt": str(int_inf),
               "RHS of (16) at h=0": str(gap0), "RHS_float": float(gap0),
               "fails for all h in [0, h*)": None if hstar is None else {"h*": str(hstar), "h*_float": float(hstar)},
               "closed form": {"w(t)": str(pc.w), "zeta(t)^2": str(pc.zeta2)}}
    ev = Evidence(method="exact closed form (sympy) + solve_ivp (DOP853) cross-check of the integral",
                  cases=1, failures=int(refuted), tolerance=tol, counterexample=cex,
                  details={"reading": "literal (16): integral up to +oo, J_xh up to h, any h >= 0",
                           "impact": "the derivation supports the integral up to h (T1.eq16.corrected); letting "
                                     "h -> oo that version gives the same J*, so this slip alone does not break "
                                     "the final bound; V's jumps (T1.V-continuity) and (19)-(20) do",
                           "closed_form_checks": pc.verified, "riccati_expression": str(ric),
                           "numeric": {**num, "exact": float(int_inf),
                                       "abs_error": abs(num["int_zeta2"] - float(int_inf))},
                           "(16) RHS - LHS as function of w_h": str(gap)})
    return Outcome(verdict, ev, f"at h = 0: J_x0 = 0 > RHS = {gap0} ~ {float(gap0):.4f}"
                   if refuted else "no violation found on the example")


@decides("T1.V-continuity")
def check_V_continuity(ctx: Context) -> Outcome:
    n = 3
    G1 = exact_basis(3, tuple(edges_path(3)), "path P_3")            # edges 12, 23
    G2 = exact_basis(3, tuple(edges_complete(3)), "complete K_3")    # edge 13 added
    G3 = exact_basis(3, ((0, 1), (0, 2)), "star centred at 1")      # 13 added, 23 removed
    before = make_setup(G1, 2, 1, gains="theorem")
    cases = []
    formulas = {}
    for G, added, removed in ((G2, [(0, 2)], []), (G3, [(0, 2)], [(1, 2)])):
        after = make_setup(G, 2, 1, gains="theorem")
        reset = {after.w[e]: 1 for e in added}
        jump = after.V().subs(reset) - before.V()
        formula = (2 * before.gamma / n * sum((before.w[e] - 1 for e in added), sp.Integer(0))
                   - sum(((before.w[e] - 1) ** 2 for e in removed), sp.Integer(0)))
        one_based = lambda es: [(a + 1, b + 1) for a, b in es]  # noqa: E731
        label = f"{G1.name} -> {G.name}: added {one_based(added)}, removed {one_based(removed)}"
        cases.append(IdentityCase(label, jump, formula))
        formulas[label] = str(formula)
    out = identity_outcome(cases, "sympy exact (d = 2, symbolic states, weights, R, B, gamma, gamma_ik)",
                           "N = 3 switches with exact bases of both graphs")
    # a concrete nonzero jump: gamma = 1, w_13(t_m^-) = 3
    val = sp.nsimplify((2 * before.gamma / n * (before.w[(0, 2)] - 1)).subs({before.gamma: 1, before.w[(0, 2)]: 3}))
    formula_ok = out.verdict == Verdict.PROVED
    if not formula_ok:
        verdict = Verdict.INCONCLUSIVE
    else:
        verdict = Verdict.REFUTED if val != 0 else Verdict.HOLDS
    ev = out.evidence
    ev.counterexample = {"switch": "P_3 {12, 23} -> K_3 (edge 13 newly added, reset w_13 = 1)", "gamma": 1,
                         "w_13(t_m^-)": 3, "V(t_m^+) - V(t_m^-)": str(val),
                         "why w_13(t_m^-) > 1 is reachable":
                             "w_13' = (x_3 - x_1)^T K_w (x_3 - x_1) >= 0 while 13 is virtual"} \
        if verdict == Verdict.REFUTED else ev.counterexample
    ev.details["jump formulas"] = formulas
    ev.details["impact"] = ("int_0^h V' dt = V(h) - V(0) - (sum of jumps); upward jumps (edges added after their "
                            "virtual weight grew) break the equality used in (16); T1.repair avoids V")
    return Outcome(verdict, ev, f"jump formula exact; V jumps by {val} at the switch (V not continuous)")


@decides("T1.eq18")
def check_eq18(ctx: Context) -> Outcome:
    cases = []
    sos_ok = True
    for n in (3, 4):
        fams = graph_families(n, ctx.profile, rational_only=True)
        for (n0, e0), (nh, eh) in zip(fams, fams[1:] + fams[:1]):
            s0 = make_setup(exact_basis(n, tuple(e0), n0), 1, 1)
            sh = make_setup(exact_basis(n, tuple(eh), nh), 1, 1)
            first = s0.V_terms()[1].subs({w: 1 for w in s0.w.values()})
            second = sh.V_terms()[1]
            cases.append(IdentityCase(f"N={n}, sigma(0)={n0}: first sum at w(0) = 1", first, 0))
            sos_ok &= bool((-(first - second)).is_nonnegative) and bool(second.is_nonnegative)
    out = identity_outcome(cases, "sympy exact", "N = 3, 4, pairs of test graphs")
    verdict = combine(out.verdict, Verdict.PROVED if sos_ok else Verdict.REFUTED)
    out.evidence.details["second sum nonnegative (sympy: sum of squares of real symbols)"] = sos_ok
    inst = Outcome(verdict, out.evidence, out.summary + ("; second sum is a sum of squares" if sos_ok else ""),
                   scope=out.scope, instances=out.instances)
    return general_with_instances(GP.eq18_general(), inst, "general proof (index calculus, symbolic N and graph); "
                                  "exact instances as cross-checks")


@decides("T1.assump-gamma_ik")
def check_assump_gamma(ctx: Context) -> Outcome:
    t = sp.Symbol("t", nonnegative=True)
    # pair (1,3): virtual on [0, 1) (graph {12, 23}), newly added at t = 1 (graph K_3): reset to 1
    w_before = 1 + 2 * t                       # nondecreasing, w(0) = 1, w(1^-) = 3
    w_after = 2 - sp.exp(-(t - 1))             # w(1) = 1, nondecreasing, grows by 1 < 2
    checks = {
        "w(0) = 1": w_before.subs(t, 0) == 1,
        "w(1^-) = 3": sp.limit(w_before, t, 1, "-") == 3,
        "reset w(1) = 1": w_after.subs(t, 1) == 1,
        "w' >= 0 on [0,1)": sp.diff(w_before, t).is_nonnegative,
        "w' >= 0 on [1,oo)": bool(sp.diff(w_after, t).is_positive),
    }
    sup_w = sp.Max(sp.limit(w_before, t, 1, "-"), sp.limit(w_after, t, sp.oo))  # both pieces increase
    lim_w = sp.limit(w_after, t, sp.oo)
    # every admissible gamma_13 satisfies gamma_13 >= sup w; then gamma_13 - lim w >= sup w - lim w
    best_gap = sp.nsimplify(sup_w - lim_w)
    refuted = all(bool(v) for v in checks.values()) and bool(best_gap > 0)
    ev = Evidence(method="exact piecewise arithmetic (sympy limits)", cases=1, failures=int(refuted), tolerance=0.0,
                  counterexample={"agents": 3, "pair": [1, 3], "graphs": {"[0,1)": [[1, 2], [2, 3]], "[1,oo)": "K_3"},
                                  "w_13 on [0,1)": str(w_before), "w_13 on [1,oo)": str(w_after),
                                  "sup w_13": str(sup_w), "lim w_13": str(lim_w),
                                  "min over admissible gamma_13 of (gamma_13 - lim w_13)": str(best_gap)}
                  if refuted else None,
                  details={"checks": {k: bool(v) for k, v in checks.items()},
                           "note": "hand-built weight obeying the reset rule and w' >= 0; realizability by a concrete "
                                   "trajectory is left to the trajectory obligations"})
    verdict = Verdict.REFUTED if refuted else Verdict.INCONCLUSIVE
    return Outcome(verdict, ev, f"sup w_13 = {sup_w} but lim w_13 = {lim_w}: no gamma_13 is both an upper bound "
                   f"and the limit (gap >= {best_gap})" if refuted else "example did not build")


@decides("T1.eq21")
def check_eq21(ctx: Context) -> Outcome:
    g = sp.Symbol("gamma", positive=True)
    cases = []
    for n in range(2, 6):
        for name, edges in graph_families(n, ctx.profile)[:1]:
            b = exact_basis(n, tuple(edges), name)
            for d in (1, 2):
                xs, X = state_vector(n, d)
                R, B = sym_symmetric("r", d), sym_matrix("b", d, 1)
                Kw = R * B * B.T * R
                lhs = g / n * pair_sum_quadratic(xs, Kw, off_diagonal_only=True)
                rhs = 2 * g * b.zeta_form(X, d, Kw)
                cases.append(IdentityCase(f"{name}, d={d}", lhs, rhs))
    inst = identity_outcome(cases, "sympy exact", "one graph per N = 2..5, d = 1..2, K_w = R B B^T R symbolic")
    return general_with_instances(GP.eq21_general(), inst, "general proof (index calculus + Kronecker algebra); exact "
                                  "instances as cross-checks")


@decides("T1.assembly")
def check_assembly(ctx: Context) -> Outcome:
    g, I_inf, J0, t2h = sp.symbols("gamma I_inf J0 t2h", nonnegative=True)
    third0 = 2 * g * I_inf                   # (21): third term of V(0)
    V0 = J0 + 0 + third0                     # (17), first sum of (18) = 0
    lim_Vh_lower = 0 + t2h + 0               # zeta -> 0, (19); t2h >= 0 is the second term
    bound = -g * I_inf + V0 - lim_Vh_lower    # (16) as written, h -> oo
    target = J0 + g * I_inf - t2h
    out = identity_outcome([IdentityCase("h -> oo", bound, target)], "sympy",
                           "abstract scalars; J* = J0 + gamma I_inf follows since t2h >= 0",
                            {"premises": ["(16) [refuted: T1.eq16]", "(17) [M.eq17]", "(18) [T1.eq18]",
                                          "(19) [assumption refuted: T1.assump-gamma_ik]",
                                          "(21) [T1.eq21, needs (20)]"]})
    # the abstract scalars are the quantities themselves (for every N, graph, d, trajectory): general
    return Outcome(out.verdict, out.evidence, out.summary, scope=Scope.GENERAL if out.verdict != Verdict.INCONCLUSIVE
                   else None)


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
    vals = {}
    ok_are = True
    for g in (sp.Integer(3), sp.Integer(8)):
        r = sp.nsimplify(_are_scalar(a, b, q, g))
        ok_are = ok_are and sp.simplify(2 * a * r - g * b**2 * r**2 + 2 * q) == 0 and bool(r > 0)
        vals[int(g)] = sp.nsimplify(g * r**2 * b**2)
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
                                             "R": {"3": "1/3", "8": "1/4"}} if exact_refuted else None),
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
    parts = ctx.cached("t1.repair.parts", lambda: repair_parts(ctx, nonlinear=False))
    num = repair_numeric(ctx, nonlinear=False, salt="T1.repair")
    inst = merge_outcomes(parts, "sympy exact identities on instances")
    return merge_outcomes({"general": GP.repair_general(nonlinear=False), "instances": inst, "numeric": num},
                          "general proof (Kronecker algebra + index calculus); exact instances and numeric "
                          "corroboration as cross-checks", corroboration=("instances", "numeric"),
                          extra={"argument": "W(h) - W(0) <= gamma int_0^h x^T(L_N (x) K_w)x - J_xh, W >= 0, "
                                             "W(0) = J*_x(0) (M.eq17)",
                                 "not the paper's proof": True})


# ======================================================================================
# trajectory obligations (simulation)
# ======================================================================================
# Trajectory obligations: stored counterexamples (gpc_verify/counterexamples/*.toml) and the bundled
# Example 1 are re-simulated through the CLI's path on every run; random cases come from the
# falsifier's strategies (seeded from ctx.seed, recorded). Shared code: proofs/xi/_trajectory.py.

T1_STORED = "consensus_resets"
T1_EXAMPLE = "example1"


def _t1_random(ctx: Context) -> dict:
    """Random Theorem 1 runs (linear agents, K_u = B^T R, K_w = R B B^T R), simulated once per ledger run."""
    return TR.random_runs(ctx, "t1", lambda: FC.generic_cases(methods=("theorem1",), horizon=6.0),
                          ctx.n_cases(6, 40), TR.seed_for(ctx, "t1.random"))


@decides_once("T1.traj.vdot-identity")
def check_traj_vdot_identity(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "vdot_identity", 6, 100, "T1.traj.vdot-identity")
    return TR.merge({"property vdot_identity": prop,
                     "example1": TR.run_claim_part(TR.example(ctx, T1_EXAMPLE), "vdot_identity")},
                    "V-dot formula vs derivative of V from the simulated state", "V-dot identity: ")


@decides_once("T1.traj.vdot<=0")
def check_traj_vdot_nonpos(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "vdot_nonpositive", 6, 100, "T1.traj.vdot<=0")
    return TR.merge({"property vdot_nonpositive": prop,
                     "example1": TR.run_claim_part(TR.example(ctx, T1_EXAMPLE), "vdot_nonpositive"),
                     "consensus_resets": TR.run_claim_part(TR.stored(ctx, T1_STORED), "vdot_nonpositive")},
                    "dV/dt from the simulated state, between switches", "V-dot <= 0: ")


@decides_once("T1.traj.V-monotone")
def check_traj_v_monotone(ctx: Context) -> Outcome:
    prop = TR.property_part(ctx, "v_nonincreasing", 8, 100, "T1.traj.V-monotone")
    return TR.vmonotone_outcome(ctx, prop, None, [T1_STORED], "theorem1")


def _eq16_corrected_static(ctx: Context) -> Outcome:
    r, z0, gamma, q = sp.Integer(1), sp.sqrt(2), sp.Integer(2), sp.Integer(1)
    pl = pair_lyapunov(ctx, r, z0, gamma, q, gamma12=pair_example(ctx, r, z0).c)
    wh = pl["w_h"]
    gap = sp.factor(sp.simplify(-gamma * pl["Kw"] * pl["int_h"] + pl["V0"] - pl["V"] - pl["Jxh"]))
    # w_h ranges over [1, c): gap must be >= 0 there
    c = pl["pc"].c
    nonneg = bool(sp.simplify(gap.subs(wh, 1)) >= 0) and bool(sp.simplify(gap.subs(wh, c)) >= 0) and \
        sp.degree(sp.expand(gap), wh) <= 1
    verdict = Verdict.PROVED if nonneg else Verdict.REFUTED
    ev = Evidence(method="exact closed form, fixed edge (two-agent integrator); switching: the simulation part",
                  cases=1, failures=int(not nonneg), tolerance=0.0,
                  counterexample=None if nonneg else {"RHS - LHS": str(gap), "example": "two-agent integrator"},
                  details={"RHS - LHS (function of w_h in [1, c))": str(gap),
                           "fixed topology": "holds" if nonneg else "fails"})
    return Outcome(verdict, ev, f"fixed topology (exact, one instance): RHS - LHS = {gap} >= 0"
                   if nonneg else f"fails already without switching: {gap}")


@decides_once("T1.eq16.corrected")
def check_eq16_corrected(ctx: Context) -> Outcome:
    rr = _t1_random(ctx)

    def fn(r: dict) -> tuple[str, bool, dict]:
        m = TR.eq16_corrected_margin(r["sim"])
        if m is None:
            return "skip", False, {"reason": "V unavailable"}
        return "ok", m["relative"] < -tolerances.J_TOL, m
    sim_part = TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [T1_STORED], rr), fn, tolerances.J_TOL,
                                    "J_xh vs -J*_x(t)(h) + V(0) - V(h) at every sample of switched runs",
                                    "corrected (16) with switching", seed=rr["seed"], worst_key="relative")
    return TR.merge({"switched trajectories": sim_part, "fixed topology (exact)": _eq16_corrected_static(ctx)},
                    "simulation (switching) + exact closed form (fixed edge)", "corrected (16): ")


RunRecord = tuple[str, bool, dict]


def _converged_runs_outcome(ctx: Context, check: Callable[[dict, float], RunRecord], tol: float, method: str,
                            what: str, worst_key: str) -> Outcome:
    """(19) and (20) are statements about ``t -> oo``: they are checked at the horizon of the runs
    (Example 1 and the random Theorem 1 cases) whose agents have converged there; the other runs
    are skipped and counted. ``check(run, disagreement_ratio)`` decides one converged run."""
    rr = _t1_random(ctx)

    def fn(r: dict) -> RunRecord:
        ratio = TR.converged_ratio(r["sim"])
        if ratio > tolerances.CONVERGED_RATIO:
            return "skip", False, {"reason": "not converged at the horizon", "disagreement_ratio": ratio}
        return check(r, ratio)
    return TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [], rr), fn, tol, method, what,
                                seed=rr["seed"], worst_key=worst_key)




@decides_once("T1.eq19")
def check_eq19(ctx: Context) -> Outcome:
    def check(r: dict, ratio: float) -> RunRecord:
        rec = TR.weight_reset_record(r["case"], r["sim"])
        tol = EQ19_TOL * max(1.0, 2.0 * r["sim"].sum_sup_weights())
        bad = rec["sum_ordered_pairs_sup_minus_final"] > tol and rec["reset_after_peak"]
        return "ok", bad, {**rec, "tolerance_abs": tol, "disagreement_ratio": ratio,
                           "neg_gap": -rec["sum_ordered_pairs_sup_minus_final"]}
    return _converged_runs_outcome(ctx, check, EQ19_TOL,
                                   "sum over ordered pairs of (sup_t w_ik - w_ik(h)) at the horizon of converged runs",
                                   "(19)", "neg_gap")




def eq20_record(sd: dict[str, Any], ratio: float) -> RunRecord:
    """One converged run's check of (20) from :func:`proofs._trajectory.eq20_sides`.

    ``"inaccurate"`` when the cross-check of ``sum int w'`` against ``2N J*_x(t) / gamma`` fails
    (the run then leaves a holding verdict inconclusive), else ``"ok"`` with the relative
    difference of the two sides of (20) compared with ``EQ20_TOL``."""
    scale = max(1.0, abs(sd["rhs_sum_int_wdot_from_weights"]))
    acc = sd["rhs_2N_int_xLKx_from_Jstar_xt"]
    sd = {**sd, "cross_check_relative_error": (None if acc is None else
                                               abs(acc - sd["rhs_sum_int_wdot_from_weights"]) / scale)}
    if acc is not None and sd["cross_check_relative_error"] > EQ20_CROSS_CHECK_RTOL:
        return "inaccurate", False, {"reason": "the two computations of sum int w' disagree", **sd}
    rel = sd["difference_rhs_minus_lhs"] / scale
    return "ok", abs(rel) > EQ20_TOL, {**sd, "relative_difference": rel, "neg_rel": -abs(rel),
                                       "disagreement_ratio": ratio}


@decides_once("T1.eq20")
def check_eq20(ctx: Context) -> Outcome:
    def check(r: dict, ratio: float) -> RunRecord:
        return eq20_record(TR.eq20_sides(r["case"], r["design"], r["sim"]), ratio)
    return _converged_runs_outcome(ctx, check, EQ20_TOL, "both sides of (20) over ordered pairs, converged runs",
                                   "(20)", "neg_rel")




@decides_once("T1.assump-bounded")
def check_assump_bounded(ctx: Context) -> Outcome:
    rr = _t1_random(ctx)
    prop, _ = TR.property_part(ctx, "weights_bounded", 6, 100, "T1.assump-bounded")

    def fn(r: dict) -> tuple[str, bool, dict]:
        g = TR.weight_growth(r["sim"])
        return "ok", g["relative_growth_last_quarter"] > JX_GROWTH_TOL, g
    growth = TR.multi_run_outcome(TR.as_runs(ctx, [T1_EXAMPLE], [T1_STORED], rr), fn, JX_GROWTH_TOL,
                                  "growth of the largest weight over the last quarter of the horizon",
                                  "weights growing at the horizon", seed=rr["seed"])
    parts = {"property weights_bounded": prop, "growth over the last quarter": growth}
    out = TR.merge(parts, "finite-horizon evidence for an infinite-horizon assumption", "w bounded: ",
                   extra={"limitation": "boundedness for all t >= 0 cannot be decided by a finite simulation"})
    if out.verdict == Verdict.REFUTED:
        # a weight still growing at the horizon does not refute boundedness: undecided
        out = Outcome(Verdict.INCONCLUSIVE, out.evidence,
                      out.summary + " -- weights still growing at the horizon: boundedness undecided")
    else:
        out.summary += " (on the stated horizons only; t -> infinity not checkable by simulation)"
    return out


@decides_once("T1.traj.Jx<=Jstar")
def check_traj_jx(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "jx_le_jstar", 6, 100, "T1.traj.Jx<=Jstar")
    return TR.merge({"property jx_le_jstar": prop,
                     "falsify jx_le_jstar": TR.falsify_part(ctx, "jx_le_jstar", 10, 60, "T1.traj.Jx<=Jstar"),
                     "example1": TR.jstar_part(ctx, TR.example(ctx, T1_EXAMPLE), "theorem"),
                     "consensus_resets": TR.jstar_part(ctx, TR.stored(ctx, T1_STORED), "theorem")},
                    "J_x <= J* (Theorem 1 form) on simulated trajectories", "J_x <= J*: ")


@decides_once("T1.consensus")
def check_t1_consensus(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "consensus", 4, 60, "T1.consensus")
    return TR.merge({"stored counterexample consensus_resets.toml": TR.consensus_stored_part(ctx, T1_STORED),
                     "property consensus": prop},
                    "stored counterexample re-simulated + random cases", "consensus: ")


@decides("T1.statement")
def check_t1_statement(ctx: Context) -> Outcome:
    return TR.statement_outcome(check_t1_consensus(ctx), check_traj_jx(ctx), "Theorem 1")


# ======================================================================================
# exact certificates
# ======================================================================================


from . import _certs as CE  # noqa: E402


@decides("T1.cert.riccati")
def check_t1_cert_riccati(ctx: Context) -> Outcome:
    row = "Example 1 design (stabilizing Riccati solution)"
    return CE.certify_rows(ctx, [(row, CE.design_cert("example1.toml"))], [row],
                           "Theorem 1 hypothesis on Example 1, the suite's Riccati design")


@decides("T1.cert.strict")
def check_t1_cert_strict(ctx: Context) -> Outcome:
    row = "Example 1 strict variant (delta = 1e-3)"
    return CE.certify_rows(ctx, [(row, CE.strict_cert("example1.toml"))], [row],
                           "Theorem 1 hypothesis (strict variant) on Example 1")


@decides("T1.cert.published")
def check_t1_cert_published(ctx: Context) -> Outcome:
    row = "Example 1 published gain (audit, B^T R = K_u)"
    return CE.certify_rows(ctx, [(row, CE.audit_cert("example1_published.toml"))], [row],
                           "Theorem 1 hypothesis for the published gain of Example 1")


# ======================================================================================
# the convergence step after (13), and "completely distributed" (title, abstract, Remark 2)
# ======================================================================================


from . import _convergence as CV  # noqa: E402


@decides("T1.convergence")
def check_t1_convergence(ctx: Context) -> Outcome:
    return ctx.cached("outcome.convergence-inference", CV.inference_counterexample)


DISTRIBUTED_DWELLS = [0.2, 1.0]


def _distributed_spec(spec: Any, graphs: Any, dwell: float) -> Any:
    """``spec`` with ``graphs`` (0-based edges, ``None``: the spec's) and ``dwell``, as
    :func:`gpc_verify.search.boundary.threshold_table` builds its rows."""
    from gpc_verify.inputs.spec import parse_spec

    doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in spec.raw.items()}
    doc["topology"] = dict(doc["topology"])
    doc["topology"]["dwell"] = float(dwell)
    if graphs is not None:
        doc["topology"]["graphs"] = [[[i + 1, k + 1] for i, k in g] for g in graphs]
        doc["topology"]["signal"] = list(range(len(graphs)))
    return parse_spec(doc)


@decides("T1.distributed")
def check_t1_distributed(ctx: Context) -> Outcome:
    from gpc_verify.inputs.spec import load_spec
    from gpc_verify.search.boundary import TABLE_TOPOLOGIES, threshold_table
    from gpc_verify.search.linearization import radius_function

    def run() -> Outcome:
        spec = load_spec(TR.COUNTEREXAMPLES / f"{T1_STORED}.toml")
        topologies = TABLE_TOPOLOGIES[:2]     # the spec's two paths, and three trees on the same 4 agents
        table = threshold_table(spec, DISTRIBUTED_DWELLS, topologies, lo=0.05, hi=500.0, tolerance=DISTRIBUTED_TOL)
        rows = [r for r in table if r["threshold"] is not None and r["side"] == "below"]
        details: dict[str, Any] = {"thresholds": table,
                                   "spec": f"gpc_verify/counterexamples/{T1_STORED}.toml",
                                   "criterion": "spectral radius of the linearized period map (linear agents: exact "
                                                "period map), Riccati-equation design at each gamma"}
        if len(rows) < 2:
            return Outcome(Verdict.INCONCLUSIVE, Evidence(method="boundary.threshold_table", cases=len(table),
                                                          tolerance=DISTRIBUTED_TOL, details=details),
                           "fewer than two thresholds found: dependence on the topology not decided")
        lo_row = min(rows, key=lambda r: r["threshold"])
        hi_row = max(rows, key=lambda r: r["threshold"])
        spread = hi_row["threshold"] / lo_row["threshold"] - 1.0
        by_topo: dict[str, list[float]] = {}
        for r in rows:
            by_topo.setdefault(r["topology"], []).append(r["threshold"])
        details["threshold depends on the dwell time"] = any(max(v) / min(v) - 1 > 10 * DISTRIBUTED_TOL
                                                             for v in by_topo.values())
        details["threshold depends on the topologies"] = (
            len(by_topo) > 1 and max(min(v) for v in by_topo.values()) / min(max(v) for v in by_topo.values()) - 1
            > 10 * DISTRIBUTED_TOL)
        if spread <= 10 * DISTRIBUTED_TOL:
            return Outcome(Verdict.INCONCLUSIVE, Evidence(method="boundary.threshold_table", cases=len(rows),
                                                          tolerance=DISTRIBUTED_TOL, details=details),
                           f"the gamma threshold does not move on the table ({lo_row['threshold']:.4g}): a finite "
                           "table cannot show independence")
        gamma = float(math.sqrt(lo_row["threshold"] * hi_row["threshold"]))
        graphs = dict(topologies)
        radii = {}
        for label, row in (("consensus", hi_row), ("no consensus", lo_row)):
            s = _distributed_spec(spec, graphs[row["topology"]], row["dwell"])
            rho, _, _, _ = radius_function(s, "gamma")
            radii[label] = {"topology": row["topology"], "dwell": row["dwell"], "threshold": row["threshold"],
                            "radius at gamma": float(rho(gamma))}
        ok = radii["consensus"]["radius at gamma"] < 1.0 < radii["no consensus"]["radius at gamma"]
        cex = {"A": spec.raw["agent"]["A"], "B": spec.raw["agent"]["B"], "Q": spec.raw["cost"]["Q"], "gamma": gamma,
               "design": "stabilizing solution of Theorem 1's Riccati equation (the criterion, independent of L)",
               **radii,
               "command": f"gpc-verify boundary counterexample:{T1_STORED} --parameter gamma --json"}
        ev = Evidence(method="boundary.threshold_table + radius of the linearized period map at one gamma",
                      cases=len(rows), failures=int(ok), tolerance=DISTRIBUTED_TOL,
                      counterexample=cex if ok else None, details=details)
        if not ok:
            return Outcome(Verdict.INCONCLUSIVE, ev, "thresholds differ but the radii at their geometric mean do "
                           "not straddle 1")
        yes, no = radii["consensus"], radii["no consensus"]
        return Outcome(Verdict.REFUTED, ev,
                       f"the same design (gamma = {gamma:.4g}, Theorem 1's Riccati equation) gives consensus on "
                       f"{yes['topology']} (dwell {yes['dwell']:g}: radius {yes['radius at gamma']:.4f}) and none "
                       f"on {no['topology']} (dwell {no['dwell']:g}: radius {no['radius at gamma']:.4f}); gamma "
                       f"thresholds range over [{lo_row['threshold']:.4g}, {hi_row['threshold']:.4g}] with the "
                       "topologies and dwell times: the consensus criterion under the reset rule depends on them",
                       scope=Scope.INSTANCES, instances=[f"{r['topology']}, dwell {r['dwell']:g}" for r in rows])
    return ctx.cached("outcome.T1.distributed", run)
