"""The suite's repairs of the corollaries' cost bounds and of the remarks on gamma and epsilon:
a corollary J* that follows from R <= eps I and lambda_max(BB^T) <= 1 (R-C1.Jstar, R-C2.Jstar:
Corollaries 1-2, the step (RBBR) of their proofs), and the remark after Theorem 1 and the text
before Corollary 1 as properties of feasible sets and optimal values (R1.gamma-feasible,
R-C1.eps-feasible). Claims of the suite (``origin = "suite"``), never the paper's.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core import tolerances
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable
from gpc_verify.run import pipeline

from . import _repair_argument as RA
from . import _trajectory as TR
from ._exact import is_psd_exact
from ._numeric import rand_spd, riccati_R, stabilizable_pair, sym_eigmin
from ._outcomes import IdentityCase, identity_outcome, merge_outcomes, numeric_outcome
from ._repair_runs import (
    falsify_cross_check,
    once,
)
from ._symbolic import sym_matrix, sym_symmetric

JSTAR_STORED = ("corollary1_jstar", "corollary2_jstar")


_RBBR_ARGUMENT = (
    'v^T R B B^T R v = ||B^T R v||^2 <= lambda_max(BB^T) ||R v||^2 <= lambda_max(BB^T) eps^2 ||v||^2 '
    'since 0 < R <= eps I'
)
_GAMMA_FOLLOWS = (
    'min over the feasible set of J*_x(0) = x(0)^T(L_N (x) R)x(0) is non-increasing in gamma; the '
    'integral term J*_x(t) and K_w are not monotone (T1.gamma.Jstar, T1.gamma.Kw stay refuted)'
)
_EPS_FOLLOWS = (
    'the feasible set grows with eps, so gamma*(eps) = min gamma is non-increasing; every feasible R = '
    'Rt^-1 has lambda_max(R) <= eps, and the least admissible eps equals inf over Xi~ < 0 of '
    "lambda_max(Rt^-1) (eps is an upper bound on R's eigenvalues, equal to the largest only at that "
    'optimum)'
)


# ======================================================================================
# R-C1.Jstar / R-C2.Jstar: a corollary J* that follows from R <= eps I and lambda_max(BB^T) <= 1
# ======================================================================================


def _rbbr_lemma_exact(rng: np.random.Generator, cases: int) -> Outcome:
    """``lambda_max(BB^T) eps^2 I - R B B^T R >= 0`` for ``0 < R <= eps I``, exact rational instances
    (d = 2, 3; p = 1, 2), including R on the boundary ``lambda_max(R) = eps``."""
    fails, done = [], 0
    for j in range(cases):
        d = 2 + j % 2
        p = 1 + (j // 2) % 2
        G = sp.Matrix(d, d, lambda a, b: sp.Rational(int(rng.integers(-5, 6)), 4))
        S = G * G.T + sp.eye(d) / 10
        lam_s = max(float(v) for v in np.linalg.eigvalsh(np.array(S, dtype=float)))
        eps = sp.Rational(math.ceil(lam_s * 8) + int(rng.integers(0, 3)), 8)
        v = sp.Matrix(d, 1, lambda a, b: sp.Integer(int(rng.integers(1, 4))))
        # every third instance on the boundary: lambda_max(R) = eps exactly (R = eps (I - v v^T / (2 v^T v)))
        R = S if j % 3 else eps * (sp.eye(d) - v * v.T / (2 * (v.T * v)[0, 0]))
        Bm = sp.Matrix(d, p, lambda a, b: sp.Rational(int(rng.integers(-4, 5)), 4))
        BB = Bm * Bm.T
        lam_b = max(BB.eigenvals().keys(), key=lambda v: float(v))
        hyp = is_psd_exact(sp.simplify(eps * sp.eye(d) - R))
        if not hyp:
            continue
        done += 1
        M = sp.simplify(lam_b * eps**2 * sp.eye(d) - R * BB * R)
        if not is_psd_exact(M):
            fails.append({"R": str(R), "B": str(Bm), "eps": str(eps)})
    v = Verdict.PROVED if done and not fails else (Verdict.REFUTED if fails else Verdict.INCONCLUSIVE)
    return Outcome(v, Evidence(method="exact rational instances, Sylvester minors of lambda_max(BB^T) eps^2 I - RBB^TR",
                               cases=done, failures=len(fails), tolerance=0.0,
                               counterexample=fails[0] if fails else None,
                               details={"general argument": _RBBR_ARGUMENT}),
                   f"lambda_max(BB^T) eps^2 I - RBB^TR >= 0 on {done} exact instances")


def _jstar_form_a(ctx: Context, name: str) -> dict[str, Any]:
    """Both repaired bounds on a stored J* counterexample at its horizon: (b) with int ||B^T R x~||^2
    (from J*_x(t)) and (a) with lambda_max(BB^T) eps^2 int ||x~||^2 (a second run with Q = I gives
    int ||x~||^2 = J_x / 2)."""
    run_ = TR.stored(ctx, name)
    spec, design, sim = run_["spec"], run_["design"], run_["sim"]
    eps = float(design.epsilon)
    gamma = float(design.gamma)
    d = spec.agent.A.shape[0]
    simI = pipeline.run_file(TR.COUNTEREXAMPLES / f"{name}.toml").simulate(Q=np.eye(d))
    int_x2 = simI.J_x / 2.0
    lam_b = float(np.max(np.linalg.eigvalsh(spec.agent.B @ spec.agent.B.T)))
    e0 = eps * float(np.sum(sim.e[0] ** 2))
    Jb = e0 + sim.J_star_xt
    Ja = e0 + gamma * eps**2 * lam_b * int_x2
    return {"spec": run_["path"], "J_x_final": float(sim.J_x[-1]),
            "paper_J_star_cor_final": float(sim.J_star_corollary[-1]),
            "repaired_b_final": float(Jb[-1]), "repaired_a_final": float(Ja[-1]),
            "margin_b": float(np.min((Jb - sim.J_x) / np.maximum(Jb, 1e-300))),
            "margin_a": float(np.min((Ja - sim.J_x) / np.maximum(Ja, 1e-300))),
            "toml": run_["toml"], "command": run_["command"]}


def _jstar_repair(ctx: Context, key: str, stored: str) -> Outcome:
    def run() -> Outcome:
        general = RA.corollary_jstar_general(nonlinear=key == "R-C2.Jstar")
        lemma = ctx.cached("repairs.rbbr.lemma", lambda: _rbbr_lemma_exact(ctx.rng("R-C.rbbr"), ctx.n_cases(4, 40)))
        row = _jstar_form_a(ctx, stored)
        bad = row["margin_a"] < -tolerances.J_TOL or row["margin_b"] < -tolerances.J_TOL
        st_out = Outcome(Verdict.REFUTED if bad else Verdict.HOLDS,
                         Evidence(method=f"re-simulate {row['spec']} (the paper's bound fails there); both repaired "
                                         f"bounds at every sample, relative tolerance {tolerances.J_TOL:g}", cases=1,
                                  failures=int(bad), tolerance=tolerances.J_TOL,
                                  counterexample={k: row[k] for k in ("toml", "command")} if bad else None,
                                  details=jsonable({k: v for k, v in row.items() if k not in ("toml",)})),
                         f"{stored}: J_x = {row['J_x_final']:.4g} <= repaired (b) {row['repaired_b_final']:.4g} <= (a) "
                         f"{row['repaired_a_final']:.4g} (paper's J*_cor {row['paper_J_star_cor_final']:.4g})")
        fz = falsify_cross_check(ctx, "jx_le_jstar_corollary_repaired", 60, 200, "R-C.Jstar")
        parts = {"general proof (Kronecker algebra, index calculus, sign steps)": general,
                 "R B B^T R <= lambda_max(BB^T) eps^2 I on exact instances": lemma,
                 "stored counterexample re-run under the repair": st_out,
                 "falsify jx_le_jstar_corollary_repaired": fz}
        return merge_outcomes(parts,
                              "general proof: T1.repair / T2.repair (J_x <= x~(0)^T R x~(0) + gamma int ||B^T R x~||^2 "
                              "for every switching signal) + R <= eps I (C1.eps-inverse) + lambda_max(BB^T) eps^2 I - "
                              "RBB^TR as a sum of squares (any d, p); exact instances, simulation and falsifier as "
                              "cross-checks",
                              corroboration=tuple(k for k in parts if not k.startswith("general proof")),
                              extra={"not the paper's statement": True})
    return once(ctx, key, run)


@decides("R-C1.Jstar")
def check_c1_jstar(ctx: Context) -> Outcome:
    return _jstar_repair(ctx, "R-C1.Jstar", "corollary1_jstar")


@decides("R-C2.Jstar")
def check_c2_jstar(ctx: Context) -> Outcome:
    return _jstar_repair(ctx, "R-C2.Jstar", "corollary2_jstar")


# ======================================================================================
# the gamma and epsilon remarks as properties of feasible sets / optimal values
# ======================================================================================


@decides("R1.gamma-feasible")
def check_gamma_feasible(ctx: Context) -> Outcome:
    def run() -> Outcome:
        d = 2
        A, B, R, Q = sym_matrix("a", d, d), sym_matrix("b", d, 1), sym_symmetric("r", d), sym_symmetric("q", d)
        g1, dg = sp.Symbol("gamma_1", positive=True), sp.Symbol("delta", positive=True)

        def lhs(g: sp.Expr) -> sp.Matrix:
            return R * A + A.T * R - g * R * B * B.T * R + 2 * Q
        ident = identity_outcome([IdentityCase(f"d = {d}, entry {i}{j}", (lhs(g1 + dg) - lhs(g1))[i, j],
                                               (-dg * R * B * B.T * R)[i, j]) for i in range(d) for j in range(d)],
                                 "sympy exact", "Ric(gamma_1 + delta) - Ric(gamma_1) = -delta R B B^T R <= 0")
        # the ARE solution (the least element of the feasible set) is Loewner non-increasing in gamma
        rng = ctx.rng("R1.gamma-feasible")
        n = ctx.n_cases(12, 200)
        grid = np.geomspace(0.05, 50, 10)
        fails, cases = [], 0
        for _ in range(n):
            dd = int(rng.integers(1, 4))
            p = int(rng.integers(1, dd + 1))
            A_, B_ = stabilizable_pair(rng, dd, p)
            Q_ = rand_spd(rng, dd, 0.05, 2.0)
            Rs = [riccati_R(A_, B_, Q_, float(g)) for g in grid]
            for j in range(len(grid) - 1):
                cases += 1
                # R(gamma_1) is feasible at gamma_2 (nested sets) and R(gamma_2) <= R(gamma_1)
                lhs2 = Rs[j] @ A_ + A_.T @ Rs[j] - grid[j + 1] * Rs[j] @ B_ @ B_.T @ Rs[j] + 2 * Q_
                e_feas = float(np.max(np.linalg.eigvalsh((lhs2 + lhs2.T) / 2)))
                e_mono = sym_eigmin(Rs[j] - Rs[j + 1])
                scale = max(1.0, float(np.abs(Rs[j]).max()) ** 2)
                if e_feas > 1e-8 * scale or e_mono < -1e-8 * max(1.0, float(np.abs(Rs[j]).max())):
                    fails.append({"A": A_, "B": B_, "Q": Q_, "gamma_1": float(grid[j]), "gamma_2": float(grid[j + 1]),
                                  "lambda_max Ric(gamma_2) at R(gamma_1)": e_feas, "lambda_min(R1 - R2)": e_mono})
        num = numeric_outcome(cases, fails, 1e-8, "scipy ARE on a gamma grid (10 points in [0.05, 50]), random "
                                                  "stabilizable systems", ctx.seed,
                              {"systems": n}, what="R(gamma_1) feasible at gamma_2 and R(gamma_2) <= R(gamma_1)")
        return merge_outcomes({"nested feasible sets (sympy)": ident, "ARE solutions (numeric)": num},
                              "sympy identity (proof of nesting) + numeric corroboration",
                              corroboration=("ARE solutions (numeric)",),
                              extra={"what follows": _GAMMA_FOLLOWS,
                                     "not the paper's statement": True})
    return once(ctx, "R1.gamma-feasible", run)


@decides("R-C1.eps-feasible")
def check_eps_feasible(ctx: Context) -> Outcome:
    def run() -> Outcome:
        from gpc_verify.design.methods import design_corollary1

        e1, de = sp.Symbol("epsilon_1", positive=True), sp.Symbol("delta", positive=True)
        nest = sp.simplify(sp.eye(2) / e1 - sp.eye(2) / (e1 + de))
        exact_ok = all(sp.simplify(v - de / (e1 * (e1 + de))) == 0 for v in (nest[0, 0], nest[1, 1])) and \
            nest[0, 1] == 0
        exact = Outcome(Verdict.PROVED if exact_ok else Verdict.REFUTED,
                        Evidence(method="sympy exact", cases=1, failures=int(not exact_ok), tolerance=0.0,
                                 details={"I/eps_1 - I/(eps_1 + delta)": str(nest)}),
                        "Rt >= I/eps_1 implies Rt >= I/eps_2 for eps_2 >= eps_1 (nested feasible sets)")
        rng = ctx.rng("R-C1.eps-feasible")
        n = ctx.n_cases(6, 60)
        grid = [0.2, 0.5, 1.0, 2.0, 5.0, 10.0]
        fails, cases, skipped = [], 0, 0
        tol = 1e-6
        for _ in range(n):
            dd = int(rng.integers(1, 3))
            A_, B_ = stabilizable_pair(rng, dd, 1)
            B_ = B_ / max(1.0, float(np.linalg.norm(B_, 2)))
            Q_ = rand_spd(rng, dd, 0.05, 2.0)
            gam: list[float | None] = []
            lam_ok = True
            for eps in grid:
                try:
                    des = design_corollary1(A_, B_, Q_, eps, "min_gamma")
                except Exception:  # noqa: BLE001 - an infeasible or failed solve is recorded, not fatal
                    gam.append(None)
                    continue
                if not des.ok or des.gamma is None or des.R is None:
                    gam.append(None)
                    continue
                gam.append(float(des.gamma))
                lam_ok = lam_ok and float(np.max(np.linalg.eigvalsh(des.R))) <= eps * (1 + 1e-7)
            for j in range(len(grid) - 1):
                a, b = gam[j], gam[j + 1]
                if a is None:
                    skipped += 1
                    continue
                cases += 1
                if b is None or b > a * (1 + tol) + tol or not lam_ok:
                    fails.append({"A": A_, "B": B_, "Q": Q_, "eps_1": grid[j], "eps_2": grid[j + 1],
                                  "gamma*(eps_1)": a, "gamma*(eps_2)": b, "lambda_max(R) <= eps": lam_ok})
        num = numeric_outcome(cases, fails, tol, "cvxpy/Clarabel: min gamma of Corollary 1's LMI on an eps grid "
                                                 f"{grid}, random systems with lambda_max(BB^T) <= 1", ctx.seed,
                              {"systems": n, "pairs with no design at eps_1": skipped},
                              what="gamma*(eps) non-increasing, lambda_max(R) <= eps")
        return merge_outcomes({"nested feasible sets (sympy)": exact, "optimal gamma (numeric)": num},
                              "sympy (proof) + LMI solves (corroboration, solver tolerance)",
                              corroboration=("optimal gamma (numeric)",),
                              extra={"what follows": _EPS_FOLLOWS,
                                     "not the paper's statement": True})
    return once(ctx, "R-C1.eps-feasible", run)
