"""Theorem 2 of Xi et al. (Lipschitz agents (22), Riccati inequality
``PA + A^T P - P(gamma B B^T - I)P + 2Q + mu^2 I <= 0``): (23)-(26), the resulting V-dot
bound, the implication used for consensus, the inherited cost step, and the suite's
alternative argument.

Layout: *static obligations* first; at the end a marked section *trajectory obligations
(simulation)* which the simulation part of the suite extends.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Verdict
from gpc_verify.design.methods import theorem2_lhs
from gpc_verify.inputs.method import Method
from gpc_verify.inputs.model import Nonlinearity, laplacian

from . import _general as GP
from ._graphs import (
    K3,
    P3,
    S4,
    ExactBasis,
    exact_basis,
    graph_families,
    random_network,
    spec_basis,
)
from ._integrator_pair import integrator_pair_numeric, pair_example, pair_lyapunov
from ._numeric import construct_A, rand_spd, sym_eigmax, sym_eigmin
from ._outcomes import (
    IdentityCase,
    general_with_instances,
    identity_outcome,
    merge_outcomes,
    numeric_outcome,
)
from ._repair_argument import repair_outcome
from ._setups import AdaptiveSetup, make_setup, model_setups
from ._symbolic import kron, scalar, sym_matrix, sym_symmetric
from ._symbolic_n import _I, _K, B_FORM, N_SYM, quad_pair, symbolic_N_outcome
from .model_identities import pair_sum_quadratic, state_vector

THEOREM = "theorem2"
_DELTA_METHOD = "sympy: coefficient of every b[p,q], Kronecker-delta sums evaluated exactly"


def _setup2(ctx: Context, spec: tuple, d: int) -> AdaptiveSetup:
    return ctx.cached(f"t2.setup.{spec[0]}.{d}", lambda: make_setup(spec_basis(spec), d, 1, gains="theorem",
                                                                     nonlinear=True, matrix_name="P"))


def _specs(ctx: Context) -> list[tuple[tuple, int]]:
    """(graph, d) pairs for the symbolic checks of Theorem 2 (small N)."""
    return [(P3, 1), (P3, 2), (K3, 1)] + ([(K3, 2), (S4, 1)] if ctx.profile == "thorough" else [])


# Lipschitz test functions: (components for gpc_verify.inputs.model.Nonlinearity, Lipschitz constant per unit scale)
_LIPSCHITZ_FAMILIES = {
    "sin": (lambda d: [f"sin(x{j + 1})" for j in range(d)], 1.0),
    "tanh": (lambda d: [f"tanh(x{j + 1})" for j in range(d)], 1.0),
    "atan/sin mix": (lambda d: [("atan" if j % 2 else "sin") + f"(x{j + 1})" for j in range(d)], 1.0),
    "sat": (lambda d: [f"sat(x{j + 1})" for j in range(d)], 1.0),
}


def _random_lipschitz(rng: np.random.Generator, d: int) -> tuple[Callable[[np.ndarray], np.ndarray], float, str]:
    """A random Lipschitz f with a known constant: c * M * g(x) with g one of the families
    (componentwise 1-Lipschitz) parsed by the model's safe parser, M orthogonal."""
    name = list(_LIPSCHITZ_FAMILIES)[int(rng.integers(len(_LIPSCHITZ_FAMILIES)))]
    comps, L = _LIPSCHITZ_FAMILIES[name]
    c = float(rng.uniform(0.05, 2.0))
    g = Nonlinearity.parse(comps(d), L, d).numpy()
    M, _ = np.linalg.qr(rng.normal(size=(d, d)))
    return (lambda X: c * g(X) @ M.T), c * L, name


# ======================================================================================
# static obligations
# ======================================================================================


@decides("T2.eq23-24")
def check_eq2324(ctx: Context) -> Outcome:
    cases = []
    for name, d, s in model_setups(ctx.profile, nonlinear=True):
        cases.append(IdentityCase(f"{name}, d={d}: (22)+(2) stacked", s.xdot_compact(), s.xdot_agents()))
        xt_dot = kron(s.U.T, sp.eye(d)) * s.xdot_compact()
        xt = s.xtilde()
        F = s.F()
        c1 = s.A * xt[0] + kron(sp.ones(1, s.n) / sp.sqrt(s.n), sp.eye(d)) * F
        Ut = s.Ut
        zdot = ((kron(sp.eye(s.n - 1), s.A) - kron(Ut.T * s.Lw() * Ut, s.B * s.Ku)) * s.zeta()
                + kron(Ut.T, sp.eye(d)) * F)
        cases.append(IdentityCase(f"{name}, d={d}: (23)", xt_dot[:d, :], c1))
        cases.append(IdentityCase(f"{name}, d={d}: (24)", xt_dot[d:, :], zdot))
    inst = identity_outcome(cases, "sympy exact",
                            ("graphs N = 2..4 with rational spectra (3 per N), d = 1; d = 2 on one graph for N = 2, 3"
                             if ctx.profile == "ci" else "all rational-spectrum test graphs N = 2..4, d = 1..2")
                            + ", symbolic F")
    general = merge_outcomes({"(22)+(2) stacked": GP.eq3_general(nonlinear=True),
                              "(23)-(24)": GP.eq45_general(nonlinear=True)}, "general proofs")
    return general_with_instances(general, inst, "general proof (index calculus + Kronecker algebra); exact "
                                  "instances as cross-checks")


def _lipschitz_instances(profile: str) -> Iterator[tuple[str, int, int, ExactBasis]]:
    """Instances ``(graph name, N, d, exact basis)`` of the identities behind (25): two test graphs
    per ``N = 2..7``, ``d = 1, 2`` (``ci``: ``d = 2`` only for ``N <= 5``)."""
    for n in range(2, 8):
        for name, edges in graph_families(n, profile)[:2]:
            b = exact_basis(n, tuple(edges), name)
            for d in (1, 2):
                if profile == "ci" and d == 2 and n > 5:
                    continue
                yield name, n, d, b


def _with_lipschitz_general(sym: Outcome, label: str, instances: Outcome) -> Outcome:
    """The identities behind (25): the symbolic-N proof and the general ``U~ U~^T`` equalities are the
    general proof (part ``label``), the exact instances cross-check it."""
    general = merge_outcomes({"symbolic N": sym, label: GP.lipschitz_equalities_general()}, "general proofs")
    return general_with_instances(general, instances, "general proof (index calculus + Kronecker algebra); exact "
                                  "instances as cross-checks")


@decides("T2.eq25-identity")
def check_eq25_identity(ctx: Context) -> Outcome:
    i, k = _I, _K
    sym = symbolic_N_outcome([((sp.KroneckerDelta(i, k) - 1 / N_SYM) * B_FORM[i, k], [(i, 1, N_SYM), (k, 1, N_SYM)])],
                             [(quad_pair(i, k) / (2 * N_SYM), [(i, 1, N_SYM), (k, 1, N_SYM)])],
                             _DELTA_METHOD, "symbolic N, b_ik = f(x_i)^T f(x_k), with U~U~^T = L_N (M.UUt=LN)")
    cases = []
    for name, n, d, b in _lipschitz_instances(ctx.profile):
        fs, F = state_vector(n, d, "f")
        lhs = scalar(F.T * kron(b.UtUtT(), sp.eye(d)) * F)
        cases.append(IdentityCase(f"{name}, d={d}", lhs, pair_sum_quadratic(fs, sp.eye(d)) / (2 * n)))
    conc = identity_outcome(cases, "sympy exact", "2 test graphs per N = 2..7, d = 1 (d = 2 for N <= 5 in ci)")
    return _with_lipschitz_general(sym, "U~U~^T = L_N", conc)


@decides("T2.eq25-lipschitz")
def check_eq25_lipschitz(ctx: Context) -> Outcome:
    rng = ctx.rng("T2.eq25-lipschitz")
    n_cases = ctx.n_cases(300, 10000)
    tol = 1e-10
    fails = []
    fams: dict[str, int] = {}
    for _ in range(n_cases):
        n = int(rng.integers(2, 8))
        d = int(rng.integers(1, 4))
        f, mu, name = _random_lipschitz(rng, d)
        fams[name] = fams.get(name, 0) + 1
        X = rng.normal(size=(n, d)) * rng.uniform(0.01, 5)
        FX = f(X)
        lhs = sum(float(np.sum((FX[i] - FX[k]) ** 2)) for i in range(n) for k in range(n)) / (2 * n)
        rhs = mu**2 * sum(float(np.sum((X[i] - X[k]) ** 2)) for i in range(n) for k in range(n)) / (2 * n)
        if lhs > rhs + tol * max(1.0, rhs):
            fails.append({"family": name, "mu": mu, "X": X, "lhs": lhs, "rhs": rhs})
    return numeric_outcome(n_cases, fails, tol, "numpy, f parsed by gpc_verify.inputs.model.Nonlinearity", ctx.seed,
                           {"families": fams}, what="Lipschitz bound (25)")


@decides("T2.eq25-equality")
def check_eq25_equality(ctx: Context) -> Outcome:
    i, k = _I, _K
    sym = symbolic_N_outcome([(quad_pair(i, k) / (2 * N_SYM), [(i, 1, N_SYM), (k, 1, N_SYM)])],
                             [((sp.KroneckerDelta(i, k) - 1 / N_SYM) * B_FORM[i, k], [(i, 1, N_SYM), (k, 1, N_SYM)])],
                             _DELTA_METHOD, "symbolic N, b_ik = x_i^T x_k")
    mu = sp.Symbol("mu", positive=True)
    cases = []
    for name, n, d, b in _lipschitz_instances(ctx.profile):
        xs, X = state_vector(n, d)
        first = mu**2 * pair_sum_quadratic(xs, sp.eye(d)) / (2 * n)
        second = mu**2 * scalar(X.T * kron(b.UtUtT(), sp.eye(d)) * X)
        third = mu**2 * b.zeta_form(X, d, sp.eye(d))
        cases.append(IdentityCase(f"{name}, d={d}: first = second", first, second))
        cases.append(IdentityCase(f"{name}, d={d}: second = third", second, third))
    conc = identity_outcome(cases, "sympy exact", "2 test graphs per N = 2..7")
    return _with_lipschitz_general(sym, "U~U~^T -> zeta", conc)


@decides("T2.eq26")
def check_eq26(ctx: Context) -> Outcome:
    cases = []
    for spec, d in _specs(ctx):
        s = _setup2(ctx, spec, d)
        z = s.zeta()
        P = s.R
        F = s.F()
        Ut = s.Ut
        xt = s.xtilde()
        lhs = 2 * scalar(z.T * kron(Ut.T, P) * F)
        rhs = sum((scalar(xt[i].T * P * P * xt[i]) for i in range(1, s.n)), sp.Integer(0)) + \
            scalar(F.T * kron(Ut * Ut.T, sp.eye(d)) * F)
        a = kron(sp.eye(s.n - 1), P) * z
        bv = kron(Ut.T, sp.eye(d)) * F
        cases.append(IdentityCase(f"{spec[0]}, d={d}", rhs - lhs, scalar((a - bv).T * (a - bv))))
    exact = general_with_instances(
        GP.young_general(), identity_outcome(cases, "sympy", ", ".join(f"{sp_[0]} d={d}" for sp_, d in _specs(ctx))),
        "general proof (Kronecker algebra); exact instances as cross-checks",
        {"argument": "RHS - LHS is a squared norm"})
    rng = ctx.rng("T2.eq26")
    n_cases = ctx.n_cases(200, 5000)
    tol = 1e-10
    fails = []
    for _ in range(n_cases):
        m = int(rng.integers(1, 12))
        a = rng.normal(size=m) * rng.uniform(0.01, 10)
        b = rng.normal(size=m) * rng.uniform(0.01, 10)
        if 2 * a @ b > a @ a + b @ b + tol * max(1.0, float(a @ a + b @ b)):
            fails.append({"a": a, "b": b})
    num = numeric_outcome(n_cases, fails, tol, "numpy random vectors", ctx.seed, what="2a^T b <= a^T a + b^T b")
    return merge_outcomes({"exact": exact, "numeric": num}, "sympy + numeric", corroboration=("numeric",))


@decides("T2.Vdot")
def check_vdot2(ctx: Context) -> Outcome:
    cases = []
    for spec, d in _specs(ctx):
        s = _setup2(ctx, spec, d)
        b = s.basis
        xt = s.xtilde()
        P, A, B, g = s.R, s.A, s.B, s.gamma
        rhs = sum((scalar(xt[i].T * (P * A + A.T * P - 2 * (b.lams[i] + g) * P * B * B.T * P) * xt[i])
                   for i in range(1, s.n)), sp.Integer(0)) + 2 * scalar(s.zeta().T * kron(s.Ut.T, P) * s.F())
        vd = ctx.cached(f"t2.vdot.{spec[0]}.{d}", s.Vdot_chain)
        cases.append(IdentityCase(f"{spec[0]}, d={d}: V-dot", vd, rhs))
        # V-dot - bound = -||a - b||^2 + [F^T (U~U~^T (x) I) F - mu^2 sum ||x~_i||^2]  (bracket <= 0 is (25))
        mu = sp.Symbol("mu", positive=True)
        bound = sum((scalar(xt[i].T * (P * A + A.T * P - 2 * (b.lams[i] + g) * P * B * B.T * P + P * P
                                        + mu**2 * sp.eye(d)) * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        a_vec = kron(sp.eye(s.n - 1), P) * s.zeta()
        b_vec = kron(s.Ut.T, sp.eye(d)) * s.F()
        lip = scalar(b_vec.T * b_vec) - mu**2 * sum((scalar(xt[i].T * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        cases.append(IdentityCase(f"{spec[0]}, d={d}: V-dot - bound = -||a-b||^2 + lip", vd - bound,
                                  -scalar((a_vec - b_vec).T * (a_vec - b_vec)) + lip))
    exact = general_with_instances(
        GP.vdot_general(nonlinear=True),
        identity_outcome(cases, "sympy chain rule", ", ".join(f"{sp_[0]} d={d}" for sp_, d in _specs(ctx))),
        "general proof (Kronecker algebra + index calculus); exact instances as cross-checks",
        {"argument": "V-dot - bound = -(square) + [F^T(U~U~^T (x) I)F - mu^2 sum||x~_i||^2], "
                     "the bracket <= 0 being the Lipschitz bound (25)"})
    # numeric bound
    rng = ctx.rng("T2.Vdot")
    n_cases = ctx.n_cases(100, 2000)
    tol = 1e-8
    fails = []
    for _ in range(n_cases):
        n, d, p, edges = random_network(rng)
        pairs = [(a, c) for a in range(n) for c in range(a + 1, n)]
        A = rng.normal(size=(d, d))
        B = rng.normal(size=(d, p))
        P = rand_spd(rng, d)
        gamma = float(rng.uniform(0.1, 10))
        f, mu, _ = _random_lipschitz(rng, d)
        w = {pr: float(rng.uniform(1, 5)) for pr in pairs}
        X = rng.normal(size=(n, d)) * rng.uniform(0.1, 3)
        Ku, Kw = B.T @ P, P @ B @ B.T @ P
        Lw = laplacian(n, edges, np.array([w[e] for e in edges]))
        Xdot = X @ A.T - (Lw @ X) @ (B @ Ku).T + f(X)
        LNn = np.eye(n) - np.ones((n, n)) / n
        wdot = {pr: float((X[pr[1]] - X[pr[0]]) @ Kw @ (X[pr[1]] - X[pr[0]])) for pr in pairs}
        # V = x^T (L_N (x) P) x + sum_edges (w - 1)^2 + (2 gamma / N) sum_pairs (gamma_ik - w_ik)
        Vdot = (2 * float(np.sum((LNn @ X) @ P * Xdot)) + sum(2 * (w[e] - 1) * wdot[e] for e in edges)
                - 2 * gamma / n * sum(wdot.values()))
        L0 = laplacian(n, edges)
        lam, U = np.linalg.eigh(L0)
        Xt = U.T @ X
        # the matrix of the bound at each nonzero Laplacian eigenvalue lambda_j
        bound = sum(float(Xt[j] @ (P @ A + A.T @ P - 2 * (lam[j] + gamma) * Kw + P @ P + mu**2 * np.eye(d)) @ Xt[j])
                    for j in range(1, n))
        scale = max(1.0, abs(Vdot), abs(bound))
        if Vdot > bound + tol * scale:
            fails.append({"n": n, "edges": edges, "A": A, "B": B, "P": P, "gamma": gamma, "mu": mu, "X": X,
                          "Vdot": Vdot, "bound": bound})
    num = numeric_outcome(n_cases, fails, tol, "numpy: V-dot by the chain rule vs. the bound, numpy eigenbasis",
                          ctx.seed, what="V-dot <= bound")
    return merge_outcomes({"exact identity": exact, "numeric bound": num}, "sympy + numeric",
                          corroboration=("numeric bound",))


@decides("T2.strict")
def check_strict2(ctx: Context) -> Outcome:
    g, mu = sp.symbols("gamma mu", positive=True)
    cases = []
    for d in (1, 2, 3):
        P, A, B, Q = sym_symmetric("p", d), sym_matrix("a", d, d), sym_matrix("b", d, 1), sym_symmetric("q", d)
        I = sp.eye(d)
        ric = P * A + A.T * P - P * (g * B * B.T - I) * P + 2 * Q + mu**2 * I
        K = B.T * P
        cases.append(IdentityCase(f"d={d}", P * A + A.T * P - 2 * g * P * B * B.T * P + P * P + mu**2 * I,
                                  ric - 2 * Q - g * K.T * K))
    exact = general_with_instances(
        GP.strict2_general(), identity_outcome(cases, "sympy", "d = 1..3"),
        "general proof (Kronecker algebra, any d, p); exact instances as cross-checks",
        {"argument": "Riccati <= 0, Q > 0, K^T K >= 0 give LHS <= -2Q"})
    rng = ctx.rng("T2.strict")
    n_cases = ctx.n_cases(60, 1000)
    tol = 1e-8
    fails = []
    for j in range(n_cases):
        d = int(rng.integers(1, 5))
        p = int(rng.integers(1, d + 1))
        P = rand_spd(rng, d)
        B = rng.normal(size=(d, p))
        Q = rand_spd(rng, d, 0.05, 2.0)
        gamma = float(rng.uniform(0.1, 10))
        mu = float(rng.uniform(0.05, 1.5))
        D = np.zeros((d, d)) if j % 2 == 0 else rand_spd(rng, d, 0.0, 1.0)
        A = construct_A(P, B, Q, gamma, D, rng, mu=mu)
        scale = max(1.0, np.abs(P).max() ** 2 * max(1.0, np.abs(B).max() ** 2), np.abs(P @ A).max())
        hyp = sym_eigmax(theorem2_lhs(P, A, B, Q, gamma, mu))
        lhs = sym_eigmax(P @ A + A.T @ P - 2 * gamma * P @ B @ B.T @ P + P @ P + mu**2 * np.eye(d))
        bound = -2 * sym_eigmin(Q)
        if hyp > tol * scale or not (lhs <= bound + tol * scale and lhs < 0):
            fails.append({"A": A, "B": B, "Q": Q, "P": P, "gamma": gamma, "mu": mu, "hyp": hyp, "lhs": lhs})
    num = numeric_outcome(n_cases, fails, tol, "numpy eigvalsh, tolerance relative to ||P||^2||B||^2", ctx.seed,
                          what="lambda_max(...) <= -2 lambda_min(Q) < 0")
    return merge_outcomes({"exact": exact, "numeric": num}, "sympy + numeric", corroboration=("numeric",))


@decides("T2.eq16-analog")
def check_eq16_analog(ctx: Context) -> Outcome:
    A, mu, B, Q, gamma, P = sp.Integer(-1), sp.Integer(1), sp.Integer(1), sp.Integer(1), sp.Integer(2), sp.Integer(1)
    ric = 2 * P * A - P * (gamma * B**2 - 1) * P + 2 * Q + mu**2
    # f(x) = mu x: x' = (A + mu) x + B u = B u since A + mu = 0; K_u = B^T P = 1, K_w = 1
    effective_A = A + mu
    z0 = sp.sqrt(2)
    pc = pair_example(ctx, P, z0)
    pl = pair_lyapunov(ctx, P, z0, gamma, Q, gamma12=pc.c)
    rhs0 = sp.nsimplify(sp.simplify(-gamma * pl["Kw"] * pc.int_zeta2_inf + pl["V0"] - pl["V0"]))
    num = integrator_pair_numeric(1.0, math.sqrt(2))
    tol = 1e-7
    ok = (ric == 0 and effective_A == 0 and all(pc.verified.values())
          and abs(num["int_zeta2"] - float(pc.int_zeta2_inf)) <= tol)
    refuted = ok and bool(rhs0.is_negative)
    verdict = (Verdict.REFUTED if refuted else Verdict.HOLDS) if ok else Verdict.INCONCLUSIVE
    ev = Evidence(method="exact closed form + solve_ivp cross-check", cases=1, failures=int(refuted), tolerance=tol,
                  counterexample={"A": [[-1]], "f(x)": "x", "mu": 1, "B": [[1]], "Q": [[1]], "gamma": 2, "P": [[1]],
                                  "Riccati expression": str(ric), "N": 2, "edges": [[1, 2]], "x(0)": [1, -1],
                                  "h": 0, "J_x0": 0, "RHS at h = 0": str(rhs0), "RHS_float": float(rhs0)}
                  if refuted else None,
                  details={"numeric integral": num, "exact integral": str(pc.int_zeta2_inf)})
    return Outcome(verdict, ev, f"at h = 0: J_x0 = 0 > {rhs0} ~ {float(rhs0):.4f}" if refuted else "no violation")


@decides("T2.repair")
def check_repair2(ctx: Context) -> Outcome:
    return repair_outcome(ctx, nonlinear=True,
                          argument="(d): W' - sum x~^T(gamma K_w - 2Q)x~ = sum x~^T Ric2 x~ - 2 sum w||B^T P "
                                   "(x_i - x_k)||^2 - ||a - b||^2 + [F^T(U~U~^T (x) I)F - mu^2 sum||x~_i||^2], "
                                   "each bracket <= 0 by Ric2 <= 0, w > 0, squares, (25)")


# ======================================================================================
# trajectory obligations (simulation)
# ======================================================================================
# The simulation part of the suite adds obligations here (gpc_verify.run.simulate with the
# Lipschitz agent (22)): V jumps at switches, (19)-(20) under the reset rule, consensus, and
# J_x <= J* along trajectories.
# Stored counterexample gpc_verify/counterexamples/theorem2_consensus.toml (f = 0.05 tanh(x1), gamma = 12);
# random Theorem 2 cases from the falsifier's strategies. Shared code: proofs/xi/_trajectory.py.

from dataclasses import replace  # noqa: E402  (trajectory section)

from gpc_verify.search import cases as FC  # noqa: E402
from gpc_verify.search import strategies as gs  # noqa: E402

from . import _trajectory as TR  # noqa: E402
from ._deciders import decides_once  # noqa: E402

T2_STORED = "theorem2_consensus"


def _t2_random(ctx: Context) -> dict:
    """Random Theorem 2 runs (Lipschitz agents (22), design of Theorem 2), simulated once per ledger run."""
    return TR.random_runs(ctx, "t2", lambda: FC.generic_cases(methods=(Method.THEOREM2.value,), horizon=3.0),
                          ctx.n_cases(6, 60), TR.seed_for(ctx, "t2.random"))


def _t2_switching(ctx: Context) -> dict:
    """Random switching cases (edge-disjoint spanning trees often) with a random Lipschitz f and the Theorem 2
    design."""
    def strategy():
        return FC.switching_cases(methods=(Method.THEOREM2.value,), horizon_intervals=4).flatmap(
            lambda c: gs.lipschitz_nonlinearities(c.d, max_coef=0.5).map(lambda f: replace(c, f=f)))
    return TR.random_runs(ctx, "t2.switching", strategy, ctx.n_cases(6, 60), TR.seed_for(ctx, "t2.switching"))


@decides_once("T2.traj.vdot<=0")
def check_t2_traj_vdot(ctx: Context) -> Outcome:
    return TR.merge({"random Theorem 2 cases": TR.counts_part("vdot_nonpositive", _t2_random(ctx), "theorem2"),
                     "theorem2_consensus": TR.run_claim_part(TR.stored(ctx, T2_STORED), "vdot_nonpositive")},
                    "dV/dt from the simulated state, between switches", "V-dot <= 0: ")


@decides_once("T2.traj.V-monotone")
def check_t2_traj_v_monotone(ctx: Context) -> Outcome:
    return TR.vmonotone_outcome(ctx, None, _t2_switching(ctx), [T2_STORED], "theorem2")


@decides_once("T2.traj.Jx<=Jstar")
def check_t2_traj_jx(ctx: Context) -> Outcome:
    return TR.merge({"random Theorem 2 cases": TR.counts_part("jx_le_jstar", _t2_random(ctx), "theorem2"),
                     "falsify (Theorem 2 cases)": TR.falsify_part(
                         ctx, "jx_le_jstar", 8, 60, "T2.traj.Jx<=Jstar",
                         space=FC.generic_cases(methods=(Method.THEOREM2.value,), horizon=4.0)),
                     "theorem2_consensus": TR.jstar_stored_part(ctx, T2_STORED, "theorem")},
                    "J_x <= J* (Theorem 2 form) on simulated trajectories", "J_x <= J*: ")


@decides_once("T2.consensus")
def check_t2_consensus(ctx: Context) -> Outcome:
    part = TR.consensus_stored_part(ctx, T2_STORED)
    return TR.merge({"stored counterexample theorem2_consensus.toml": part},
                    "stored counterexample re-simulated", "consensus: ")


@decides("T2.statement")
def check_t2_statement(ctx: Context) -> Outcome:
    return TR.statement_outcome(check_t2_consensus(ctx), check_t2_traj_jx(ctx), "Theorem 2")


# ======================================================================================
# exact certificates
# ======================================================================================

from gpc_verify.exact.certificates import certify_theorem2_strict  # noqa: E402

from . import _certs as CE  # noqa: E402


@decides("T2.cert.strict")
def check_t2_cert_strict(ctx: Context) -> Outcome:
    s = CE.example("example2_eps5_published.toml")
    row = "Example 2 strict Riccati variant (gamma = 21.1207)"
    return CE.certify_rows(ctx, [(row, lambda: certify_theorem2_strict(s.agent.A, s.agent.B, s.Q, s.design.gamma,
                                                                        s.agent.mu))],
                           [row], "Theorem 2 hypothesis on Example 2 (strict variant)")


@decides("T2.cert.published")
def check_t2_cert_published(ctx: Context) -> Outcome:
    row = "Example 2 published eps = 5 gain (audit, Theorem 2 form)"
    return CE.certify_rows(ctx, [(row, CE.audit_cert("example2_eps5_published.toml"))], [row],
                           "Theorem 2 hypothesis for the published eps = 5 gain of Example 2")


# ======================================================================================
# the convergence step (Theorem 2's proof repeats the one after (13))
# ======================================================================================


from . import _convergence as CV  # noqa: E402


@decides("T2.convergence")
def check_t2_convergence(ctx: Context) -> Outcome:
    return CV.inherited_gap(ctx, "T1.convergence", "Theorem 2's proof ('by constructing a similar Lyapunov "
                            "function') concludes consensus from V-dot <= 0 as after (13)")
