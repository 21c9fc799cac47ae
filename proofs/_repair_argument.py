"""The suite's alternative argument for Theorems 1 and 2 (``T1.repair`` / ``T2.repair``).

With ``W = zeta^T (I (x) R) zeta`` (Theorem 2: ``P``) the derivative is bounded by the
hypothesis terms without the weight terms of (10); :func:`repair_parts` proves the exact
steps on small graphs, :func:`repair_numeric` corroborates the bound on random instances.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.model import laplacian
from gpc_verify.verdict import Outcome

from ._graphs import K3, P3, S4, graph_families, random_network, spec_basis
from ._numeric import construct_A, rand_spd
from ._outcomes import IdentityCase, identity_outcome, numeric_outcome
from ._setups import make_setup
from ._symbolic import kron, scalar, sym_symmetric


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
