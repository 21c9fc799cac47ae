"""The suite's alternative argument for Theorems 1 and 2 (``T1.repair`` / ``T2.repair``) and the
general proofs of the suite's repairs.

With ``W = zeta^T (I (x) R) zeta`` (Theorem 2: ``P``) the derivative is bounded by the
hypothesis terms without the weight terms of (10); :func:`repair_parts` proves the exact
steps on small graphs, :func:`repair_numeric` corroborates the bound on random instances.

:func:`small_gamma_general` (R1.small-gamma), :func:`hold_general` (R.consensus-hold),
:func:`corollary_jstar_general` (R-C1.Jstar, R-C2.Jstar) and :func:`keep_bounded_general` (what
R.consensus-keep lacks) prove every step of those arguments for symbolic N, graph, weights, d and
p: identities in the Kronecker word algebra and the index calculus, sign steps decided by sympy
(:func:`sign_steps`), and the standard lemmas they rest on (fundamental theorem of calculus on the
switching intervals, Barbalat's lemma) named with their premises.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.core.verdict import Outcome, conjoin
from gpc_verify.inputs.model import laplacian

from . import _general as GP
from . import _index as IX
from ._graphs import K3, P3, S4, graph_families, random_network, spec_basis
from ._kron import Algebra, KronIdentity, Vec, Witness, deriv, dot, op, prove, quad, vec
from ._numeric import construct_A, rand_spd
from ._outcomes import (
    IdentityCase,
    general_outcome,
    identity_outcome,
    merge_outcomes,
    numeric_outcome,
    rescope_general,
)
from ._setups import make_setup
from ._symbolic import kron, scalar, sym_symmetric
from ._symbolic_n import _I, _K, _P, _Q, B_FORM, N_SYM


def repair_parts(ctx: Any, nonlinear: bool) -> dict[str, Outcome]:
    """Exact parts of the suite's alternative argument (T1.repair / T2.repair).

    For ``W = zeta^T (I (x) R) zeta`` (Theorem 2: ``R`` is ``P`` and the vector field has ``F``):
    (a) ``W' = sum x~^T (RA + A^T R) x~ - 2 zeta^T (U~^T L_w U~ (x) K_w) zeta [+ 2 zeta^T (U~^T (x) R) F]``;
    (b) ``zeta^T (U~^T L_w U~ (x) K_w) zeta = sum_edges w_ik ||B^T R (x_i - x_k)||^2``;
    (c) ``W`` is the same for the eigenbases of different graphs (no jump at switches);
    (d) ``W' - sum x~^T (gamma K_w - 2Q) x~ = sum x~^T Ric x~ - 2 sum_edges w ||...||^2`` for Theorem 1
        (Theorem 2: ``... = sum x~^T Ric2 x~ - 2 sum_edges ... - ||(I (x) R) zeta - (U~^T (x) I)F||^2``).
    """
    specs = [(P3, 1), (P3, 2), (K3, 1)] if ctx.profile == "ci" else [(P3, 1), (P3, 2), (K3, 1), (K3, 2), (S4, 1)]
    a_cases, b_cases, d_cases = [], [], []
    Q = None
    for spec, d in specs:
        s = make_setup(spec_basis(spec), d, 1, gains="theorem", nonlinear=nonlinear)
        z = s.zeta()
        W = scalar(z.T * kron(sp.eye(s.n - 1), s.R) * z)
        Wdot = s.Vdot_chain(W)
        xt = s.xtilde()
        R, A, B, g = s.R, s.A, s.B, s.gamma
        Ut = s.Ut
        quad = sum((scalar(xt[i].T * (R * A + A.T * R) * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        coup = scalar(z.T * kron(Ut.T * s.Lw() * Ut, s.Kw) * z)
        extra = sp.Integer(0)
        if nonlinear:
            extra = 2 * scalar(z.T * kron(Ut.T, R) * s.F())
        a_cases.append(IdentityCase(f"{spec[0]}, d={d}", Wdot, quad - 2 * coup + extra))
        sos = sum((s.w[e] * scalar((B.T * R * (s.x[e[0]] - s.x[e[1]])).T * (B.T * R * (s.x[e[0]] - s.x[e[1]])))
                   for e in s.edges), sp.Integer(0))
        b_cases.append(IdentityCase(f"{spec[0]}, d={d}", coup, sos))
        Q = sym_symmetric("q", d)
        I = sp.eye(d)
        if not nonlinear:
            ric = R * A + A.T * R - g * R * B * B.T * R + 2 * Q
            target = sum((scalar(xt[i].T * ric * xt[i]) for i in range(1, s.n)), sp.Integer(0)) - 2 * sos
        else:
            mu = sp.Symbol("mu", positive=True)
            ric = R * A + A.T * R - R * (g * B * B.T - I) * R + 2 * Q + mu**2 * I
            Fv = s.F()
            a_vec = kron(sp.eye(s.n - 1), R) * z
            b_vec = kron(Ut.T, sp.eye(d)) * Fv
            young = scalar((a_vec - b_vec).T * (a_vec - b_vec))
            lip = (scalar(Fv.T * kron(Ut * Ut.T, sp.eye(d)) * Fv)
                   - mu**2 * sum((scalar(xt[i].T * xt[i]) for i in range(1, s.n)), sp.Integer(0)))
            # W' - sum x~^T (gamma K_w - 2Q) x~ = sum x~^T Ric2 x~ - 2 sos - young + lip  (lip <= 0 by (25))
            target = (sum((scalar(xt[i].T * ric * xt[i]) for i in range(1, s.n)), sp.Integer(0))
                      - 2 * sos - young + lip)
        lhs_d = Wdot - sum((scalar(xt[i].T * (g * s.Kw - 2 * Q) * xt[i]) for i in range(1, s.n)), sp.Integer(0))
        d_cases.append(IdentityCase(f"{spec[0]}, d={d}", lhs_d, target))
    c_cases = []
    for n_, graphs in ((3, [P3, K3, ("star centred at 1", 3, ((0, 1), (0, 2)))]),
                       (4, [(nm, 4, tuple(e)) for nm, e in graph_families(4, ctx.profile, rational_only=True)[:3]])):
        Ws = []
        for spec in graphs:
            s = make_setup(spec_basis(spec), 2, 1, gains="theorem")
            z = s.zeta()
            Ws.append((spec[0], scalar(z.T * kron(sp.eye(s.n - 1), s.R) * z)))
        for (n1, W1), (n2, W2) in zip(Ws, Ws[1:]):
            c_cases.append(IdentityCase(f"N={n_}: {n1} vs {n2}", W1, W2))
    scope = ", ".join(f"{sp_[0]} d={d}" for sp_, d in specs)
    return {
        "(a) derivative identity": identity_outcome(a_cases, "sympy chain rule", scope),
        "(b) coupling = weighted sum of squares": identity_outcome(b_cases, "sympy", scope),
        "(c) W continuous across switches": identity_outcome(c_cases, "sympy", "N = 3, 4, d = 2, pairs of graphs"),
        "(d) bound = -(hypothesis terms) - (squares)": identity_outcome(d_cases, "sympy", scope),
    }


def repair_numeric(ctx: Any, nonlinear: bool, salt: str) -> Outcome:
    """Numeric corroboration of ``W' <= sum x~^T (gamma K_w - 2Q) x~`` on random instances
    (random connected graphs, weights w >= 1, states; for Theorem 2 ``f = mu sin``)."""

    rng = ctx.rng(salt)
    n_cases = ctx.n_cases(100, 2000)
    tol = 1e-8
    fails = []
    for _ in range(n_cases):
        n, d, p, edges = random_network(rng)
        Q = rand_spd(rng, d, 0.05, 2.0)
        gamma = float(rng.uniform(0.1, 10))
        P = rand_spd(rng, d)
        B = rng.normal(size=(d, p))
        mu = float(rng.uniform(0.05, 1.0)) if nonlinear else None
        D = rand_spd(rng, d, 0.0, 1.0) * rng.uniform(0, 1)
        A = construct_A(P, B, Q, gamma, D, rng, mu=mu)
        w = rng.uniform(1.0, 5.0, size=len(edges))
        Lw = laplacian(n, edges, w)
        x = rng.normal(size=(n, d)) * rng.uniform(0.1, 3)
        Ku = B.T @ P
        Kw = P @ B @ B.T @ P
        F = mu * np.sin(x) if nonlinear else np.zeros_like(x)
        xdot = x @ A.T - (Lw @ x) @ (B @ Ku).T + F
        LNn = np.eye(n) - np.ones((n, n)) / n
        # W = x^T (L_N (x) P) x, W' = 2 x^T (L_N (x) P) x'
        Wdot = 2 * float(np.sum((LNn @ x) @ P * xdot))
        bound = float(np.sum((LNn @ x) @ (gamma * Kw - 2 * Q) * x))
        scale = max(1.0, abs(Wdot), abs(bound))
        if Wdot > bound + tol * scale:
            fails.append({"n": n, "edges": edges, "w": w, "A": A, "B": B, "P": P, "Q": Q, "gamma": gamma, "mu": mu,
                          "x": x, "Wdot": Wdot, "bound": bound})
    return numeric_outcome(n_cases, fails, tol, "random graphs/weights/states (numpy), relative tolerance",
                           ctx.seed, what="W' <= sum x~^T (gamma K_w - 2Q) x~")


# ======================================================================================
# the suite's repairs proved in general (symbolic N, graph, weights, d, p)
# ======================================================================================
#
# Every step of the repairs' arguments is one of
#   * an identity of the Kronecker word algebra (proofs._kron) or of the index calculus over a
#     symbolic graph (proofs._index): derivatives along (3) and protocol (2), sums over edges;
#   * a sign step: an expression in abstract scalars (the quantities of the argument, for every N,
#     graph, d and trajectory) whose sign sympy decides from the signs of its atoms, each atom's
#     sign being a hypothesis or a squared norm of the identities above;
#   * a standard lemma of analysis (fundamental theorem of calculus on each switching interval,
#     Barbalat's lemma), named with the premises the other steps establish.
# Square roots of the hypotheses' positive semidefinite matrices enter as symbols with a rewriting
# rule (``S S = -(RA + A^T R - gamma RBB^TR + 2Q)``, ``D D = Lambda - lambda_2 I``): a quadratic form
# that the algebra writes as ``||(...) x||^2`` is non-negative because such a root exists.


ALPHA = sp.Symbol("alpha", positive=True)
LAMBDA_B = sp.Symbol("lambda_B", positive=True)
"""``lambda_max(B B^T)`` (Corollaries 1-2)."""

BARBALAT = ("Barbalat's lemma (Khalil, Nonlinear Systems, 3rd ed., Lemma 8.2): a non-negative g with "
            "int_0^oo g dt < oo and g uniformly continuous on [0, oo) tends to 0")
FTC = ("fundamental theorem of calculus on each switching interval [t_m, t_{m+1}) (finitely many on [0, h] by "
       "the dwell time) + continuity at the switching instants: F(h) - F(0) = int_0^h F' dt for a continuous, "
       "piecewise C^1 F")


@dataclass
class SignStep:
    """``expr`` (built from the definitions of the argument) has sign ``relation`` (``"<= 0"`` or
    ``">= 0"``), decided by sympy from the signs of its atoms; ``premises`` say why each atom has
    its sign (a hypothesis, a squared norm of a proved identity, an earlier step)."""

    label: str
    expr: sp.Expr
    relation: str
    premises: dict[str, str] = field(default_factory=dict)


def repair_outcome(ctx: Any, nonlinear: bool, argument: str) -> Outcome:
    """The outcome of a Theorem 1 or 2 repair (``T1.repair``, ``T2.repair``): the general proof
    (Kronecker algebra and index calculus, :func:`_general.repair_general`) decides; the exact
    identities on instances (:func:`repair_parts`, computed once per ledger run) and the numeric
    corroboration (:func:`repair_numeric`) are its cross-checks. ``argument`` is the repaired
    step in the paper's notation, stated in the evidence."""
    name = "t2" if nonlinear else "t1"
    parts = ctx.cached(f"{name}.repair.parts", lambda: repair_parts(ctx, nonlinear=nonlinear))
    num = repair_numeric(ctx, nonlinear=nonlinear, salt=f"{name.upper()}.repair")
    inst = merge_outcomes(parts, "sympy exact identities on instances")
    return merge_outcomes({"general": GP.repair_general(nonlinear=nonlinear), "instances": inst, "numeric": num},
                          "general proof (Kronecker algebra + index calculus); exact instances and numeric "
                          "corroboration as cross-checks", corroboration=("instances", "numeric"),
                          extra={"argument": argument, "not the paper's proof": True})


def sign_steps(steps: list[SignStep], argument: str) -> Outcome:
    """Decide every :class:`SignStep` with sympy's assumptions (general: the atoms are the
    argument's quantities for every N, graph, d and trajectory). ``proved`` when every sign
    follows; ``refuted`` when sympy decides a step has the wrong sign; else ``inconclusive``."""
    rows, bad, undecided = [], [], []
    for s in steps:
        e = sp.expand(s.expr)
        got = e.is_nonpositive if s.relation == "<= 0" else e.is_nonnegative
        rows.append({"step": s.label, "expression (definitions expanded)": str(e), "relation": s.relation,
                     "decided": got, "premises": s.premises})
        if got is False:
            bad.append({"step": s.label, "expression": str(e), "relation": s.relation})
        elif got is None:
            undecided.append(s.label)
    ok: bool | None = True if not bad and not undecided else (False if bad else None)
    return general_outcome(ok, "sympy assumptions: the sign of each step from the signs of its atoms "
                               "(abstract scalars: every N, graph, d, trajectory)", argument,
                           {"steps": rows, **({"undecided": undecided} if undecided else {})},
                           counterexample=bad[0] if bad else None)


def _nonneg(*names: str) -> list[sp.Symbol]:
    return [sp.Symbol(n, nonnegative=True) for n in names]


def repair_algebra(P: str = "R", lam: sp.Expr = GP.LAMBDA) -> Algebra:
    """Section III's algebra with Theorem 1's gains and the two square roots the repairs use:
    ``Dl = (Lambda - lambda_2 I)^(1/2)`` (agent side) and ``S = (-(PA + A^T P - gamma PBB^TP + 2Q))^(1/2)``
    (state side; Theorem 1's Riccati inequality)."""
    alg = GP.algebra("theorem", P)
    alg.n.symmetric.add("Dl")
    alg.n.add("Dl Dl", [(1, "Lam"), (-lam, "")],
              "Dl Dl = Lambda - lambda_2 I: Lambda = diag(lambda_2, ..., lambda_N) and lambda_2 is its least entry "
              "(the graph is connected), so the diagonal root Dl exists")
    alg.d.symmetric.add("S")
    alg.d.add("S S", [(-1, f"{P} A"), (-1, f"A^T {P}"), (GP.GAMMA, f"{P} B B^T {P}"), (-2, "Q")],
              f"S S = -({P}A + A^T {P} - gamma {P}BB^T{P} + 2Q) >= 0: Theorem 1's Riccati inequality, so the "
              "symmetric root S exists")
    return alg


def _sq(alg: Algebra, v: Vec) -> Any:
    return dot(alg, v, v)


def _edge_sum(shift: sp.Expr, argument: str) -> Outcome:
    """``x^T ((L_w - shift L_0) (x) K) x = (1/2) sum_{i,k} a_ik (w_ik - shift) (x_i - x_k)^T K (x_i - x_k)``
    (index calculus: symbolic N, graph and weights, any K)."""
    i, k = _I, _K
    return IX.prove_index_identity(
        [((IX.lapw(i, k) - shift * IX.lap0(i, k)) * B_FORM[i, k], [k, i])],
        [(IX.ADJ[i, k] * (IX.WGT[i, k] - shift) * IX.qpair(i, k) / 2, [k, i])], B_FORM[_P, _Q], (_P, _Q),
        GP.INDEX_METHOD, argument, scalars={ALPHA: 3})


def _graph_free_w() -> Outcome:
    """``zeta^T (I (x) R) zeta = x^T (L_N (x) R) x`` for the eigenbasis of every graph (no jump of W at a
    switch) and ``||x~||^2``, ``x^T (L_N (x) Q) x``, ``W`` in ``x~ = (L_N (x) I) x``, with
    ``x~' = (I (x) A - L_w (x) BB^TR) x~`` along (3) (the disagreement's own dynamics)."""
    alg = GP.algebra("theorem")
    x = vec("x")
    z = op("Ut^T") @ x
    xt = op("L_N") @ x
    ids = [KronIdentity("W = zeta^T (I (x) R) zeta = x^T (L_N (x) R) x (no graph in it)", quad(alg, z, op("", "R")),
                        quad(alg, x, op("L_N", "R"))),
           KronIdentity("W = x~^T (I (x) R) x~", dot(alg, xt, xt, op("", "R")), quad(alg, x, op("L_N", "R"))),
           KronIdentity("x^T (L_N (x) Q) x = x~^T (I (x) Q) x~", dot(alg, xt, xt, op("", "Q")),
                        quad(alg, x, op("L_N", "Q"))),
           KronIdentity("x~' = (L_N (x) I) x' = (I (x) A - L_w (x) BB^TR) x~", op("L_N") @ GP._xdot(),
                        (op("", "A") - op("L_w", "B B^T R")) @ xt)]
    return prove(alg, ids, GP.KRON_METHOD, "U~U~^T = L_N for every graph; L_N^2 = L_N; L_w 1 = 0, 1^T L_w = 0",
                 GP.witness())


def _gronwall() -> Outcome:
    """``d/dt (e^{kappa t} W) = e^{kappa t} (W' + kappa W)`` (sympy, W an abstract function)."""
    t, kap = sp.Symbol("t", real=True), sp.Symbol("kappa", positive=True)
    W = sp.Function("W")(t)
    out = identity_outcome([IdentityCase("d/dt (e^(kappa t) W(t))", sp.diff(sp.exp(kap * t) * W, t),
                                         sp.exp(kap * t) * (sp.diff(W, t) + kap * W))],
                           "sympy (abstract function W)", "every continuous, piecewise C^1 W")
    return rescope_general(out, "W is an abstract function of t: the identity holds for every trajectory")


def small_gamma_general(lam_coef: sp.Expr = 2) -> Outcome:
    """R1.small-gamma in general: if ``M = RA + A^T R - gamma RBB^TR + 2Q <= 0`` and
    ``gamma <= 2 min_sigma lambda_2(L_sigma,0)``, then along (3) with protocol (2), for every switching
    signal and the reset rules "one" and "keep" (weights ``>= 1``),
    ``W' + 2x^T(L_N (x) Q)x = -||(U~^T (x) S)x||^2 - (2 lambda_2 - gamma)||(U~^T (x) B^TR)x||^2
    - 2||(Dl U~^T (x) B^TR)x||^2 - sum_{i,k} a_ik (w_ik - 1)||B^TR(x_i - x_k)||^2 <= 0``; W is continuous, so
    ``J_x(h) <= J*_x(0)`` for every h, and ``W' <= -(2 q_min / r_max) W`` gives exponential consensus.
    ``lam_coef`` (the 2 in ``2 lambda_2``) is for tests."""
    lam, g = GP.LAMBDA, GP.GAMMA
    alg = repair_algebra()
    x = vec("x")
    W = quad(alg, x, op("L_N", "R"))
    lhs = deriv(alg, W, {"x": GP._xdot()}) + 2 * quad(alg, x, op("L_N", "Q"))
    rhs = (-_sq(alg, op("Ut^T", "S") @ x) - (lam_coef * lam - g) * _sq(alg, op("Ut^T", "B^T R") @ x)
           - 2 * _sq(alg, op("Dl Ut^T", "B^T R") @ x) - 2 * quad(alg, x, op("L_w", "K_w") - op("L_0", "K_w")))
    kron = prove(alg, [KronIdentity("W' + 2x^T(L_N (x) Q)x = -||S-term||^2 - (2 lambda_2 - gamma)||K-term||^2 "
                                    "- 2||Dl-term||^2 - 2x^T((L_w - L_0) (x) K_w)x", lhs, rhs)],
                 GP.KRON_METHOD, "W' along (3) with K_u = B^T R; S S = -M, Dl Dl = Lambda - lambda_2 I, "
                                 "L_0 = U~ Lambda U~^T, U~U~^T = L_N", GP.witness())
    edges = _edge_sum(sp.Integer(1), "x^T((L_w - L_0) (x) K)x = (1/2) sum_{i,k} a_ik (w_ik - 1) (x_i - x_k)^T K "
                                     "(x_i - x_k), b_ik = x_i^T K x_k")
    sM, sK, sL, c, a, u, q, um, Iq, Wh, Ineg, n2, gQ, gR, N1 = _nonneg(
        "s_S", "s_K", "s_D", "c", "a_ik", "w_ik - 1", "q_ik", "w_ik(t_m^+) - 1", "int q_ik", "W(h)",
        "-int_0^h (W' + 2x^T(L_N (x) Q)x)", "||x~||^2", "x~^T(I (x) (Q - q_min I))x~", "x~^T(I (x) (r_max I - R))x~",
        "-(W' + 2x^T(L_N (x) Q)x)")
    E = sp.Symbol("sum_{i,k} a_ik (w_ik - 1) q_ik / 2", nonnegative=True)
    qmin, rmax, W0 = sp.Symbol("q_min", positive=True), sp.Symbol("r_max", positive=True), sp.Symbol("W(0)")
    IQ = sp.Symbol("int_0^h 2x^T(L_N (x) Q)x")
    kappa = 2 * qmin / rmax
    sq = "a squared norm in the identity above"
    steps = [
        SignStep("weights >= 1 under 'one' and 'keep': w(t) - 1 = (w(t_m^+) - 1) + int_{t_m}^t q_ik", um + Iq, ">= 0",
                 {"w_ik(t_m^+) - 1": "0 after a reset ('one'), w(t_m^-) - 1 >= 0 otherwise ('keep'; induction from "
                                     "w(0) = 1)", "int q_ik": "q_ik = ||B^T R(x_i - x_k)||^2 >= 0 (T1.wdot>=0)"}),
        SignStep("edge summand a_ik (w_ik - 1) q_ik >= 0", a * u * q, ">= 0",
                 {"a_ik": "adjacency in {0, 1}", "w_ik - 1": "previous step", "q_ik": "T1.wdot>=0"}),
        SignStep("W' + 2x^T(L_N (x) Q)x <= 0",
                 (-sM - (lam_coef * lam - g) * sK - 2 * sL - 2 * E).subs(g, 2 * lam - c), "<= 0",
                 {"s_S, s_K, s_D": sq, "c": "gamma = 2 lambda_2 - c with c >= 0 (hypothesis gamma <= 2 min lambda_2)",
                  "sum a (w - 1) q / 2": "edge summands >= 0 (previous step), index identity above"}),
        SignStep("J_x(h) <= J*_x(0): J*_x(0) - J_x(h) = W(0) - int_0^h 2x^T(L_N (x) Q)x = W(h) + (-int (W' + 2xQx))",
                 (W0 - IQ).subs(W0, Wh + IQ + Ineg), ">= 0",
                 {"W(h)": "x~^T(I (x) R)x~ with R > 0", "-int_0^h (...)": "integral of the non-positive function of "
                  "the previous step", "W(0) = J*_x(0)": "M.eq17", "J_x(h) = int_0^h 2x^T(L_N (x) Q)x": "T1.Jxh",
                  "W(h) - W(0) = int_0^h W'": FTC}),
        SignStep("W' + kappa W <= 0, kappa = 2 q_min / r_max",
                 (-N1 - 2 * (qmin * n2 + gQ)) + kappa * (rmax * n2 - gR), "<= 0",
                 {"-(W' + 2xQx)": "step 3", "x^T(L_N (x) Q)x = q_min ||x~||^2 + x~^T(I (x) (Q - q_min I))x~":
                  "identity above, Q >= q_min I", "W = r_max ||x~||^2 - x~^T(I (x) (r_max I - R))x~": "R <= r_max I"}),
    ]
    signs = sign_steps(steps, "every term of W' + 2x^T(L_N (x) Q)x is <= 0; integrate (W continuous)")
    return conjoin({"W' identity (Kronecker algebra)": kron, "edge term (index calculus)": edges,
                    "W continuous, x~ dynamics (Kronecker algebra)": _graph_free_w(),
                    "w' = ||B^T R (x_i - x_k)||^2 (Kronecker algebra)": GP.gram_general("w'"),
                    "signs of the steps": signs, "Gronwall: d/dt (e^(kappa t) W)": _gronwall()},
                   "general: Kronecker algebra + index calculus + sign steps",
                   extra={"cited": [FTC, "Gronwall: (e^(kappa t) W)' <= 0 and W continuous give "
                                         "W(t) <= e^(-kappa t) W(0), so ||x~||^2 <= W / r_min -> 0 exponentially"]})


def _hold_weights(adapt_all: bool) -> Outcome:
    """``d/dt sum_{i<k} (w_ik - alpha)^2 = 2 x^T((L_w - alpha L_0) (x) K)x`` when only the current edges
    adapt (``w'_ik = a_ik q_ik``, reset = "hold"); ``adapt_all`` lets every pair adapt (``w'_ik = q_ik``,
    "one"/"keep"), and the identity fails (for tests). Index calculus: the (i, k) summand of
    ``(1/2) sum_{i != k} (w_ik - alpha)^2`` depends on ``w_ik`` only (chain rule inside the sum)."""
    i, k = _I, _K
    w = IX.WGT
    rate = IX.qpair(i, k) if adapt_all else IX.ADJ[i, k] * IX.qpair(i, k)
    summand = (1 - sp.KroneckerDelta(i, k)) * (w[i, k] - ALPHA) ** 2 / 2
    ddt = [(sp.diff(summand, w[i, k]) * rate, [k, i])]
    rhs = [(2 * (IX.lapw(i, k) - ALPHA * IX.lap0(i, k)) * B_FORM[i, k], [k, i])]
    return IX.prove_index_identity(ddt, rhs, B_FORM[_P, _Q], (_P, _Q), GP.INDEX_METHOD,
                                   "chain rule inside sum_{i<k} (w_ik - alpha)^2 with w'_ik = a_ik q_ik (only current "
                                   "edges adapt), q_ik = (x_i - x_k)^T K (x_i - x_k) = b_ii + b_kk - b_ik - b_ki",
                                   scalars={ALPHA: 3})


def _pair_count() -> Outcome:
    """``sum_{i<k} (w_ik(0) - alpha)^2 = (N(N-1)/2)(1 - alpha)^2`` at ``w(0) = 1`` (symbolic N), and the
    weight term of V_alpha has no adjacency in it (all pairs: no jump at a switch when w is continuous)."""
    i, k = _I, _K
    term = (1 - sp.KroneckerDelta(i, k)) * (IX.WGT[i, k] - ALPHA) ** 2 / 2
    total = IX.isum(IX.isum(term.subs(IX.WGT[i, k], 1), k), i)
    count_ok = sp.simplify(total - N_SYM * (N_SYM - 1) * (1 - ALPHA) ** 2 / 2) == 0
    graph_free = IX.ADJ not in {a.base for a in term.atoms(sp.Indexed)}
    ok = count_ok and graph_free
    return general_outcome(ok if ok else None, GP.INDEX_METHOD,
                           "sum over all pairs at w = 1 (symbolic N); the summand contains no adjacency a_ik",
                           {"sum_{i<k} (1 - alpha)^2": str(total), "summand": str(term),
                            "summand free of the graph": graph_free})


def hold_general(adapt_all: bool = False, alpha_coef: sp.Expr = 2) -> Outcome:
    """R.consensus-hold in general: under reset = "hold" (no weight jumps; only the current edges adapt),
    with ``V_alpha = x^T(L_N (x) R)x + sum_{i<k}(w_ik - alpha)^2`` and ``gamma <= 2 alpha min lambda_2``,
    ``V_alpha' + 2x^T(L_N (x) Q)x = -||(U~^T (x) S)x||^2 - (2 alpha lambda_2 - gamma)||(U~^T (x) B^TR)x||^2
    - 2 alpha ||(Dl U~^T (x) B^TR)x||^2 <= 0``; V_alpha is continuous; then the weights and x~ are bounded,
    ``int ||x~||^2 < oo``, ``x~'`` is bounded and Barbalat gives ``x~ -> 0``; ``J_x <= J*_x(0) +
    (N(N-1)/2)(alpha - 1)^2``. ``adapt_all`` (every pair adapts: "one"/"keep") and ``alpha_coef`` are for
    tests: both plant a wrong statement."""
    lam, g, al = GP.LAMBDA, GP.GAMMA, ALPHA
    alg = repair_algebra()
    x = vec("x")
    W = quad(alg, x, op("L_N", "R"))
    weights_dot = 2 * quad(alg, x, op("L_w", "K_w")) - 2 * al * quad(alg, x, op("L_0", "K_w"))
    lhs = deriv(alg, W, {"x": GP._xdot()}) + weights_dot + 2 * quad(alg, x, op("L_N", "Q"))
    rhs = (-_sq(alg, op("Ut^T", "S") @ x) - (alpha_coef * al * lam - g) * _sq(alg, op("Ut^T", "B^T R") @ x)
           - 2 * al * _sq(alg, op("Dl Ut^T", "B^T R") @ x))
    kron = prove(alg, [KronIdentity("V_alpha' + 2x^T(L_N (x) Q)x = -||S-term||^2 - (2 alpha lambda_2 - gamma)"
                                    "||K-term||^2 - 2 alpha ||Dl-term||^2", lhs, rhs)],
                 GP.KRON_METHOD, "W' along (3) with K_u = B^T R; the weight term's derivative by the index identity; "
                                 "S S = -M, Dl Dl = Lambda - lambda_2 I, L_0 = U~ Lambda U~^T", GP.witness())
    sM, sK, sL, c, Vt, Wt, rest, Ineg, IQgap, gR, n0 = _nonneg(
        "s_S", "s_K", "s_D", "c", "V_alpha(t)", "W(t)", "sum of the other pairs' (w - alpha)^2",
        "-int_0^t (V_alpha' + 2x^T(L_N (x) Q)x)", "int_0^t 2x~^T(I (x) (Q - q_min I))x~", "x~^T(I (x) (R - r_min I))x~",
        "(w_ik - alpha)^2")
    V0, I2, J0 = sp.symbols("V_alpha(0) int_0^t||x~||^2 J*_x(0)")
    IQ = sp.Symbol("IQ = int_0^t 2x^T(L_N (x) Q)x", nonnegative=True)
    qmin, rmin = sp.Symbol("q_min", positive=True), sp.Symbol("r_min", positive=True)
    n2 = sp.Symbol("||x~(t)||^2", nonnegative=True)
    Pn = sp.Symbol("N(N-1)/2", positive=True)
    ftc = {V0: Vt + IQ + Ineg}            # V(t) = V(0) + int V' = V(0) - IQ - Ineg (V_alpha continuous)
    sq = "a squared norm in the identity above"
    steps = [
        SignStep("V_alpha' + 2x^T(L_N (x) Q)x <= 0",
                 (-sM - (alpha_coef * al * lam - g) * sK - 2 * al * sL).subs(g, 2 * al * lam - c), "<= 0",
                 {"s_S, s_K, s_D": sq,
                  "c": "gamma = 2 alpha lambda_2 - c, c >= 0 (alpha >= gamma / (2 min lambda_2))"}),
        SignStep("weights bounded: (w_ik(t) - alpha)^2 <= V_alpha(0)", (V0 - n0).subs(V0, Wt + n0 + rest + IQ + Ineg),
                 ">= 0",
                 {"V_alpha(t) = W + (w_ik - alpha)^2 + rest": "definition", "V_alpha(t) = V_alpha(0) - IQ - Ineg": FTC,
                  "IQ = int 2x^T(L_N (x) Q)x >= 0": "Q > 0"}),
        SignStep("x~ bounded: r_min ||x~(t)||^2 <= V_alpha(0)",
                 (V0 - rmin * n2).subs(V0, Vt + IQ + Ineg).subs(Vt, rmin * n2 + gR + n0 + rest), ">= 0",
                 {"W = r_min ||x~||^2 + x~^T(I (x) (R - r_min I))x~": "identity above, R >= r_min I"}),
        SignStep("int_0^t ||x~||^2 <= V_alpha(0) / (2 q_min) (integrable)",
                 (V0 - 2 * qmin * I2).subs(ftc).subs(IQ, 2 * qmin * I2 + IQgap), ">= 0",
                 {"IQ = int 2x~^T(I (x) Q)x~ = 2 q_min int ||x~||^2 + int 2x~^T(I (x) (Q - q_min I))x~":
                  "Q >= q_min I"}),
        SignStep("J_x(t) <= J*_x(0) + (N(N-1)/2)(alpha - 1)^2",
                 (J0 + Pn * (al - 1) ** 2 - IQ).subs(J0, V0 - Pn * (al - 1) ** 2).subs(ftc), ">= 0",
                 {"V_alpha(0) = J*_x(0) + (N(N-1)/2)(1 - alpha)^2": "pair count above, W(0) = J*_x(0) (M.eq17)",
                  "J_x(t) = IQ": "T1.Jxh"}),
    ]
    signs = sign_steps(steps, "V_alpha non-increasing and continuous: weights and x~ bounded, int ||x~||^2 < oo")
    t = sp.Symbol("t", real=True)
    xt = sp.Function("x~")(t)
    gdot = identity_outcome([IdentityCase("d/dt ||x~||^2 = 2 x~^T x~' (scalar reading of the chain rule)",
                                          sp.diff(xt**2, t), 2 * xt * sp.diff(xt, t))], "sympy", "abstract x~")
    gdot = rescope_general(gdot, "abstract function: every trajectory (the vector case is the sum of such terms)")
    nx, ndot, a_n, l_n, b_n, gap = _nonneg("||x~||", "||x~'||", "||A||", "||L_w||", "||BB^TR||",
                                           "||x~|| (||A|| + ||L_w|| ||BB^TR||) - ||x~'||")
    unif = sign_steps([SignStep("|g'| <= 2||x~|| ||x~'|| <= 2||x~||^2 (||A|| + ||L_w|| ||BB^TR||)",
                                (2 * nx**2 * (a_n + l_n * b_n) - 2 * nx * ndot)
                                .subs(ndot, nx * (a_n + l_n * b_n) - gap),
                                ">= 0",
                                {"gap >= 0": "x~' = (I (x) A - L_w (x) BB^TR)x~ (identity above), triangle inequality, "
                                             "||L_w (x) M|| = ||L_w|| ||M||",
                                 "||L_w|| <= 2 (N - 1) max w": "Gershgorin; the weights are bounded (step 2)",
                                 "||x~|| bounded": "step 3"})],
                      "g = ||x~||^2 has a bounded derivative on each switching interval and is continuous: uniformly "
                      "continuous on [0, oo)")
    return conjoin({"V_alpha' identity (Kronecker algebra)": kron,
                    "weight term's derivative under hold (index calculus)": _hold_weights(adapt_all),
                    "pair count and graph-free weight term (index calculus)": _pair_count(),
                    "W continuous, x~ dynamics (Kronecker algebra)": _graph_free_w(),
                    "signs of the steps": signs, "d/dt ||x~||^2 (sympy)": gdot,
                    "uniform continuity of ||x~||^2": unif},
                   "general: Kronecker algebra + index calculus + sign steps + Barbalat's lemma",
                   extra={"cited": [FTC, BARBALAT + ": g = ||x~||^2, integrable (step 4), uniformly continuous (its "
                                                    "derivative is bounded, g continuous): x~ -> 0, consensus"],
                          "continuity": "no weight jumps under 'hold' (w continuous) and W has no graph in it: "
                                        "V_alpha(t_m^+) = V_alpha(t_m^-)"})


def rbbr_general(P: str = "R", lam_b_factor: bool = True) -> Outcome:
    """``lambda_max(BB^T) eps^2 I - P B B^T P = (C P)^T (C P) + lambda_max(BB^T) (eps I - P)^2 + 2 lambda_max(BB^T)
    (G H)^T (G H) >= 0`` for ``0 < P <= eps I``, any d and p, with the symmetric roots ``C C = lambda_max(BB^T) I -
    BB^T``, ``G G = eps I - P``, ``H H = P`` (they exist by the hypotheses; ``H`` commutes with ``P``).
    ``lam_b_factor=False`` drops ``lambda_max(BB^T)`` from the left side (the corollaries' own step
    ``eps^2 BB^T >= P BB^T P`` needs ``lambda_max(BB^T) <= 1``; for tests)."""
    from ._kron import Rules

    lb, eps = LAMBDA_B, GP.EPS
    d = Rules(symmetric={P, "Q", "C", "G", "H"})
    d.add(P, "H H", f"{P} = H H, H = {P}^(1/2) symmetric ({P} > 0)")
    d.add("C C", [(lb, ""), (-1, "B B^T")], "C C = lambda_max(BB^T) I - BB^T >= 0, C symmetric")
    d.add("G G", [(eps, ""), (-1, "H H")], f"G G = eps I - {P} >= 0 (hypothesis {P} <= eps I), G symmetric")
    alg = Algebra(GP.agent_rules(), d)
    e = vec("e")
    lhs = quad(alg, e, op("", "", (lb if lam_b_factor else 1) * eps**2) - op("", f"{P} B B^T {P}"))
    rhs = (_sq(alg, op("", f"C {P}") @ e) + lb * _sq(alg, (op("", "", eps) - op("", P)) @ e)
           + 2 * lb * _sq(alg, op("", "G H") @ e))
    full = GP.witness()
    w = Witness(1, full.d, {}, full.env_d, {"e": full.vectors["e"]}, {**full.scalars, lb: 2},
                "d = 2, p = 1, the integer matrices of the general witness, one vector e")
    return prove(alg, [KronIdentity(f"e^T(lambda_max(BB^T) eps^2 I - {P}BB^T{P})e = sum of three squared norms", lhs,
                                    rhs)],
                 GP.KRON_METHOD, f"{P} = H H with H = {P}^(1/2) (so H commutes with {P}); C, G the roots of the "
                                 "hypotheses' positive semidefinite matrices", w)


def corollary_jstar_general(nonlinear: bool, lam_b_factor: bool = True) -> Outcome:
    """R-C1.Jstar (``nonlinear=False``, R = Rt^-1) / R-C2.Jstar (``True``, P = Pt^-1) in general:
    ``J_x(h) <= J*_x(0) + gamma int_0^h sum ||B^T R x~_i||^2`` (T1.repair / T2.repair, general),
    ``J*_x(0) <= eps sum ||x~_i(0)||^2`` (R <= eps I) and ``R BB^T R <= lambda_max(BB^T) eps^2 I`` give
    ``J_x(h) <= sum (eps ||x~_i(0)||^2 + gamma int ||B^T R x~_i||^2) <= sum (eps ||x~_i(0)||^2 +
    gamma eps^2 lambda_max(BB^T) int ||x~_i||^2)`` for every h and every switching signal."""
    P = "P" if nonlinear else "R"
    Jx, J0, IK, I2, n0 = sp.symbols("J_x(h) J*_x(0) IK I2 n0")
    r1, r2, r3 = _nonneg("J*_x(0) + gamma IK - J_x(h)", "eps n0 - J*_x(0)", "lambda_B eps^2 I2 - IK")
    g, eps, lb = GP.GAMMA, GP.EPS, LAMBDA_B
    defs = {Jx: J0 + g * IK - r1}
    steps = [SignStep("bound (b): eps n0 + gamma IK - J_x(h) >= 0", (eps * n0 + g * IK - Jx).subs(defs)
                      .subs(J0, eps * n0 - r2), ">= 0",
                      {"J*_x(0) + gamma IK - J_x(h) >= 0": ("T2" if nonlinear else "T1") + ".repair",
                       "eps n0 - J*_x(0) = zeta(0)^T(I (x) (eps I - R))zeta(0) >= 0": "identity below, R <= eps I"}),
             SignStep("bound (a) >= bound (b): gamma (eps^2 lambda_B I2 - IK) >= 0",
                      (g * eps**2 * lb * I2 - g * IK).subs(IK, lb * eps**2 * I2 - r3), ">= 0",
                      {"lambda_B eps^2 I2 - IK = int sum x~_i^T(lambda_B eps^2 I - RBB^TR)x~_i":
                       "matrix inequality below"})]
    signs = sign_steps(steps, "J_x(h) <= (b) <= (a), n0 = sum ||x~_i(0)||^2, IK = int_0^h sum ||B^T R x~_i||^2, "
                              "I2 = int_0^h sum ||x~_i||^2")
    return conjoin({f"{'T2' if nonlinear else 'T1'}.repair in general": GP.repair_general(nonlinear),
                    "J*_x(0) = zeta^T(I (x) R)zeta and eps ||zeta||^2 - J*_x(0) (Kronecker algebra)":
                        GP.jstar_x0_general(),
                    f"lambda_max(BB^T) eps^2 I - {P}BB^T{P} >= 0 (Kronecker algebra, any d, p)":
                        rbbr_general(P, lam_b_factor),
                    "signs of the steps": signs},
                   "general: Kronecker algebra + index calculus + sign steps",
                   extra={"cited": ["monotonicity of the integral: a pointwise inequality between integrands "
                                    "integrates to the same inequality"]})


def keep_bounded_general() -> Outcome:
    """R.consensus-keep, what can be proved in general: under reset = "keep" (every pair adapts, no
    weight jumps), ``U = V - V2 = W + (gamma/N) sum_{i != k} (gamma_ik - w_ik)`` satisfies
    ``U' + 2x^T(L_N (x) Q)x + gamma x^T(L_N (x) K)x = -||(U~^T (x) S)x||^2 - 2x^T(L_w (x) K)x <= 0`` and is
    continuous; IF the weights are bounded (``gamma_ik >= sup_t w_ik(t)``, so that U >= W >= 0) then
    ``int ||x~||^2 < oo``, ``x~'`` is bounded and Barbalat gives consensus. The bound on the weights is the
    missing step: nothing here proves it."""
    g = GP.GAMMA
    alg = repair_algebra()
    x = vec("x")
    W = quad(alg, x, op("L_N", "R"))
    # (gamma/N) sum_{i != k} w'_ik = 2 gamma x^T(L_N (x) K)x when every pair adapts (eq. (21), general)
    Ud = deriv(alg, W, {"x": GP._xdot()}) - 2 * g * quad(alg, x, op("L_N", "K_w"))
    lhs = Ud + 2 * quad(alg, x, op("L_N", "Q")) + g * quad(alg, x, op("L_N", "K_w"))
    rhs = -_sq(alg, op("Ut^T", "S") @ x) - 2 * quad(alg, x, op("L_w", "K_w"))
    kron = prove(alg, [KronIdentity("U' + 2x^T(L_N (x) Q)x + gamma x^T(L_N (x) K)x = -||S-term||^2 "
                                    "- 2x^T(L_w (x) K)x", lhs, rhs)],
                 GP.KRON_METHOD, "W' along (3); the translation term by (21)", GP.witness())
    sS, E, Ut_, Ineg, gap, IQgap = _nonneg("s_S", "x^T(L_w (x) K)x", "U(t) - W(t) (IF gamma_ik >= sup w_ik)",
                                           "-int_0^t (U' + 2xQx + gamma xKx)", "int gamma x^T(L_N (x) K)x",
                                           "int 2x~^T(I (x) (Q - q_min I))x~")
    U0, I2, Wt = sp.symbols("U(0) I2 W(t)")
    qmin = sp.Symbol("q_min", positive=True)
    Wn = sp.Symbol("W(t) >= 0", nonnegative=True)
    steps = [SignStep("U' + 2x^T(L_N (x) Q)x + gamma x^T(L_N (x) K)x <= 0", -sS - 2 * E, "<= 0",
                      {"s_S": "a squared norm in the identity above",
                       "x^T(L_w (x) K)x": "(1/2) sum a_ik w_ik ||B^T R(x_i - x_k)||^2 >= 0 (T1.repair (b))"}),
             SignStep("int_0^t ||x~||^2 <= U(0) / (2 q_min), IF the weights are bounded",
                      (U0 - 2 * qmin * I2).subs(U0, Wt + Ut_ + 2 * qmin * I2 + IQgap + gap + Ineg).subs(Wt, Wn), ">= 0",
                      {"U(t) - W(t) = (gamma/N) sum (gamma_ik - w_ik(t)) >= 0": "NOT PROVED: needs sup_t w_ik(t) <= "
                       "gamma_ik < oo for every pair (bounded weights)", "U(t) = U(0) - int (...)": FTC})]
    signs = sign_steps(steps, "U non-increasing; U bounded below only when the weights are bounded")
    return conjoin({"U' identity (Kronecker algebra)": kron, "(21): sum of all w' (index calculus)": GP.eq21_general(),
                    "x^T(L_w (x) K)x over the edges (index calculus)": _edge_sum(sp.Integer(0), "x^T(L_w (x) K)x = "
                    "(1/2) sum_{i,k} a_ik w_ik (x_i - x_k)^T K (x_i - x_k)"),
                    "W continuous, x~ dynamics (Kronecker algebra)": _graph_free_w(),
                    "signs of the steps (conditional)": signs},
                   "general, conditional on bounded weights: Kronecker algebra + index calculus + sign steps",
                   extra={"missing": KEEP_MISSING, "cited": [FTC, BARBALAT]})


KEEP_MISSING = ("a bound on the weights under 'keep': sup_t w_ik(t) < oo for every pair (i, k), i.e. "
                "int_0^oo ||B^T R (x_i - x_k)||^2 dt < oo. The helper U = V - V2 = W + (gamma/N) sum_{i != k} "
                "(gamma_ik - w_ik) is non-increasing and continuous, but it is bounded below (a Lyapunov function) "
                "only when gamma_ik >= sup_t w_ik(t), which is the boundedness to be shown (the paper's (19)-(20)); "
                "V_alpha = W + sum (w - alpha)^2 does not help: under 'keep' every virtual pair adapts and its "
                "derivative gets + 2 sum_{non-edges} (w_ik - alpha) q_ik, not dominated by the edge terms")
