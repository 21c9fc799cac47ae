"""Theorem 1 of Xi et al. (linear agents (1), protocol (2), Riccati inequality
``RA + A^T R - gamma R B B^T R + 2Q <= 0``): the proof step by step, eqs. (10)-(21), as static
obligations (exact / numeric checks that need no simulation of the switched closed loop), and the
exact certificates of the theorem's hypothesis on Example 1.

Theorem 1's claims have three homes, one per part of the argument: this module (the proof's steps),
:mod:`.theorem1_gamma` (the remark after the theorem: how R, K_u, K_w and J* depend on gamma; the
suite's alternative argument for the cost bound) and :mod:`.theorem1_runs` (the trajectory
obligations, the convergence step after (13) and "completely distributed").
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.design.methods import theorem1_lhs

from . import _certs as CE
from . import _general as GP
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
from ._integrator_pair import integrator_pair_numeric, pair_example, pair_lyapunov
from ._numeric import (
    construct_A,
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


# ======================================================================================
# exact certificates
# ======================================================================================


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
