"""Corollary 1 of Xi et al. (LMI version of Theorem 1 with a gain factor eps) and the text
before it.

All lemma checks are shared with Corollary 2 and live in :mod:`proofs._corollary_lemmas`; this module
only registers the obligations (with Corollary 1's matrices ``R``, ``Rt`` and ``Xi~``).
"""

from __future__ import annotations

import sympy as sp

from gpc_verify.ledger import Context, decides
from gpc_verify.verdict import Evidence, Outcome, Verdict

from ._corollary_lemmas import (
    eps_inverse_exact,
    integrand_correct_outcome,
    integrand_outcome,
    jstar_x0_outcome,
    rbbr_outcome,
    schur_nc,
    schur_numeric,
    schur_symbolic,
)
from ._exact import is_nd_exact, is_psd_exact
from ._outcomes import general_with_instances, identity_outcome, merge_outcomes, numeric_outcome, rescope_general

THEOREM = "corollary1"


def schur_outcome(ctx: Context, nonlinear: bool, salt: str) -> Outcome:
    """Schur-complement equivalence of Corollary 1 (``nonlinear=False``) or Corollary 2.

    Symbolic: the congruence and the multiplication by ``R = Rt^{-1}`` with noncommutative
    blocks (any dimension, :func:`proofs._corollary_lemmas.schur_nc`) and with explicit symbolic
    entries (``d = 1``; ``d = 1, 2`` in the thorough profile). Numeric: the signs of
    ``lambda_max`` of ``Xi``, the Schur complement and the Riccati expression agree.
    """
    def sym_cases():
        cases = list(schur_nc(nonlinear).values())
        for d in ((1,) if ctx.profile == "ci" else (1, 2)):
            parts = schur_symbolic(d, nonlinear)
            cases += [parts["congruence"], parts["schur_form"], parts["multiply_by_R"]]
        return cases
    sym = identity_outcome(ctx.cached(f"schur.sym.{nonlinear}", sym_cases), "sympy block-matrix algebra",
                           "any d, p (noncommutative blocks with Q Q^-1 = I, R Rt = I) and explicit entries for d = "
                           + ("1" if ctx.profile == "ci" else "1, 2") + ", symbolic A, B, Q, Rt, gamma"
                           + (", mu" if nonlinear else ""))
    # the noncommutative-block cases alone are the general proof (every d, p); all cases together,
    # explicit entries included, stay as exact cross-checks
    general = rescope_general(identity_outcome(list(schur_nc(nonlinear).values()), "sympy noncommutative blocks",
                                               "any d, p"), "noncommutative blocks: every dimension d, p")
    general.evidence.cases = None
    sym = general_with_instances(general, sym, "general proof (noncommutative blocks); explicit entries as "
                                 "cross-checks")
    rng = ctx.rng(salt)
    res = schur_numeric(rng, ctx.n_cases(150, 3000), nonlinear)
    num = numeric_outcome(res["cases"], res["failures"], res["tolerance"],
                          "random instances: signs of lambda_max of Xi, Schur complement and Riccati expression agree",
                          ctx.seed, {k: res[k] for k in ("feasible", "infeasible", "skipped_near_boundary")},
                          what="Xi < 0 <=> S < 0 <=> Riccati < 0")
    return merge_outcomes({"symbolic": sym, "numeric": num}, "sympy congruence + numeric", corroboration=("numeric",),
                          extra={"argument": "T Xi T^T = diag(S, X22) with T = [[I, -X12 X22^-1], [0, I]], X22 < 0; "
                                             "S < 0 <=> R S R < 0 (congruence with R = Rt^-1)"})


def eps_inverse_outcome(ctx: Context, salt: str) -> Outcome:
    """``Rt >= I/eps <=> Rt^{-1} <= eps I`` (Corollaries 1 and 2), exact on random instances."""
    rng = ctx.rng(salt)
    res = eps_inverse_exact(rng, ctx.n_cases(40, 400))
    return numeric_outcome(res["cases"], res["failures"], 0.0,
                           "exact rational arithmetic on random rational SPD Rt (principal minors), eps near the "
                           "threshold",
                           ctx.seed, {"instances_with_Rt>=I/eps": res["instances_with_Rt>=I/eps"],
                                      "argument": "eigenvalues of Rt^-1 are the reciprocals of those of Rt"},
                           what="Rt >= I/eps <=> Rt^-1 <= eps I")


# ======================================================================================
# static obligations
# ======================================================================================


@decides("C1.schur")
def check_schur(ctx: Context) -> Outcome:
    return schur_outcome(ctx, nonlinear=False, salt="C1.schur")


@decides("C1.eps-inverse")
def check_eps_inverse(ctx: Context) -> Outcome:
    return eps_inverse_outcome(ctx, "C1.eps-inverse")


@decides("C1.RBBR")
def check_RBBR(ctx: Context) -> Outcome:
    return ctx.cached("C1.RBBR.outcome",
                      lambda: rbbr_outcome(ctx.rng("C1.RBBR"), ctx.seed, ctx.n_cases(500, 10000), False))


@decides("C1.Jstar-x0")
def check_Jstar_x0(ctx: Context) -> Outcome:
    return jstar_x0_outcome(ctx.rng("C1.Jstar-x0"), ctx.seed, ctx.n_cases(100, 2000))


@decides("C1.integrand")
def check_integrand(ctx: Context) -> Outcome:
    return integrand_outcome(ctx.rng("C1.RBBR"), ctx.seed, ctx.n_cases(500, 10000), False)


@decides("C1.integrand-correct")
def check_integrand_correct(ctx: Context) -> Outcome:
    return integrand_correct_outcome(ctx.rng("C1.integrand-correct"), ctx.seed, ctx.n_cases(500, 20000))


@decides("C1.eps-eig")
def check_eps_eig(ctx: Context) -> Outcome:
    A, B, Q, gamma, Rt, eps = (sp.Matrix([[-1]]), sp.Matrix([[1]]), sp.Matrix([[sp.Rational(1, 2)]]), 1,
                               sp.Matrix([[1]]), sp.Integer(2))
    Xi = sp.Matrix(sp.BlockMatrix([[A * Rt + Rt * A.T - gamma * B * B.T, 2 * Rt * Q], [(2 * Rt * Q).T, -2 * Q]]))
    hyp = {"Xi~ < 0": is_nd_exact(Xi), "Rt >= I/eps": is_psd_exact(Rt - sp.eye(1) / eps),
           "lambda_max(BB^T) <= 1": is_psd_exact(sp.eye(1) - B * B.T)}
    lam_max_R = max(Rt.inv().eigenvals())
    refuted = all(hyp.values()) and lam_max_R != eps
    ev = Evidence(method="exact rational instance", cases=1, failures=int(refuted), tolerance=0.0,
                  counterexample={"A": [[-1]], "B": [[1]], "Q": [["1/2"]], "gamma": 1, "Rt": [[1]], "eps": 2,
                                  "Xi~": [[str(v) for v in Xi.row(i)] for i in range(Xi.rows)], "hypotheses": hyp,
                                  "lambda_max(R)": str(lam_max_R)} if refuted else None,
                  details={"what holds": "lambda_max(R) <= eps (C1.eps-inverse)"})
    return Outcome(Verdict.REFUTED if refuted else Verdict.PROVED, ev,
                   f"lambda_max(R) = {lam_max_R} while eps = {eps}, all hypotheses exact")


# ======================================================================================
# trajectory obligations (simulation)
# ======================================================================================
# Left to the simulation part: J_x <= J*_corollary on trajectories (the corollary's J* may be
# smaller than Theorem 1's J* because of C1.integrand).
# Stored counterexamples gpc_verify/counterexamples/corollary1_jstar.toml (found by the falsifier) and
# corollary1_consensus.toml (edge-disjoint spanning trees, eps = 0.3). Shared code: proofs/_trajectory.py.

from . import _trajectory as TR  # noqa: E402  (trajectory section)


def _once(ctx: Context, oid: str, fn) -> Outcome:
    return ctx.cached(f"outcome.{oid}", fn)


def jstar_cor_outcome(ctx: Context, stored_name: str, random_part: tuple[str, Outcome]) -> Outcome:
    """J_x <= J*_cor: the stored counterexample re-simulated, plus random-case counts (shared by C1/C2)."""
    return TR.merge({f"stored counterexample {stored_name}.toml": TR.jstar_stored_part(ctx, stored_name, "corollary"),
                     random_part[0]: random_part[1]},
                    "J_x <= J*_cor on simulated trajectories", "J_x <= J*_cor: ")


@decides("C1.traj.Jx<=Jstar-cor")
def check_c1_traj_jstar(ctx: Context) -> Outcome:
    def run() -> Outcome:
        prop, _ = TR.property_part(ctx, "jx_le_jstar_corollary", 6, 100, "C1.traj.Jx<=Jstar-cor")
        return jstar_cor_outcome(ctx, "corollary1_jstar", ("property jx_le_jstar_corollary", prop))
    return _once(ctx, "C1.traj.Jx<=Jstar-cor", run)


@decides("C1.statement")
def check_c1_statement(ctx: Context) -> Outcome:
    cons = _once(ctx, "C1.consensus-part", lambda: TR.consensus_stored_part(ctx, "corollary1_consensus"))
    return TR.statement_outcome(cons, check_c1_traj_jstar(ctx), "Corollary 1")


# ======================================================================================
# exact certificates
# ======================================================================================

from gpc_verify.certificates import certify_design  # noqa: E402
from gpc_verify.design import design_corollary1  # noqa: E402

from . import _certs as CE  # noqa: E402


@decides("C1.cert")
def check_c1_cert(ctx: Context) -> Outcome:
    s = CE.example("example2_eps5.toml")

    def make():
        d = design_corollary1(s.agent.A, s.agent.B, s.Q, 5.0)
        return certify_design(d, s.agent.A, s.agent.B, s.Q, 0.0)

    return CE.certify_rows(ctx, [("Corollary 1 design, eps = 5", make)], ["Corollary 1 design, eps = 5"],
                           "Corollary 1 LMI")
