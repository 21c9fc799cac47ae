"""Corollary 1 of Xi et al. (LMI version of Theorem 1 with a gain factor eps) and the text
before it.

All lemma checks are shared with Corollary 2 and live in :mod:`proofs._corollary_lemmas`; this module
only registers the obligations (with Corollary 1's matrices ``R``, ``Rt`` and ``Xi~``).
"""

from __future__ import annotations

import sympy as sp

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Evidence, Outcome, Verdict

from ._corollary_claims import LemmaClaims, register_lemma_deciders
from ._exact import is_nd_exact, is_psd_exact

THEOREM = "corollary1"


# ======================================================================================
# static obligations
# ======================================================================================


# C1.schur, C1.eps-inverse, C1.RBBR, C1.Jstar-x0, C1.integrand, C1.integrand-correct
register_lemma_deciders(LemmaClaims.of_corollary(1, rbbr="RBBR"), nonlinear=False, module=__name__)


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
# corollary1_consensus.toml (edge-disjoint spanning trees, eps = 0.3). Shared code: proofs/xi/_trajectory.py.

from . import _trajectory as TR  # noqa: E402  (trajectory section)
from ._deciders import decides_once  # noqa: E402


def jstar_cor_outcome(ctx: Context, stored_name: str, random_part: tuple[str, Outcome]) -> Outcome:
    """J_x <= J*_cor: the stored counterexample re-simulated, plus random-case counts (shared by C1/C2)."""
    return TR.merge({f"stored counterexample {stored_name}.toml": TR.jstar_stored_part(ctx, stored_name, "corollary"),
                     random_part[0]: random_part[1]},
                    "J_x <= J*_cor on simulated trajectories", "J_x <= J*_cor: ")


def corollary_statement(ctx: Context, k: int, jstar: Outcome) -> Outcome:
    """The statement of Corollary ``k``: consensus (the stored counterexample ``corollary<k>_consensus``
    re-simulated) and ``J_x <= J*_cor`` (shared by C1/C2)."""
    cons = ctx.cached(f"outcome.C{k}.consensus-part", lambda: TR.consensus_stored_part(ctx, f"corollary{k}_consensus"))
    return TR.statement_outcome(cons, jstar, f"Corollary {k}")


@decides_once("C1.traj.Jx<=Jstar-cor")
def check_c1_traj_jstar(ctx: Context) -> Outcome:
    prop, _ = TR.property_part(ctx, "jx_le_jstar_corollary", 6, 100, "C1.traj.Jx<=Jstar-cor")
    return jstar_cor_outcome(ctx, "corollary1_jstar", ("property jx_le_jstar_corollary", prop))


@decides("C1.statement")
def check_c1_statement(ctx: Context) -> Outcome:
    return corollary_statement(ctx, 1, check_c1_traj_jstar(ctx))


# ======================================================================================
# exact certificates
# ======================================================================================

from gpc_verify.design.methods import design_corollary1  # noqa: E402
from gpc_verify.exact.certificates import certify_design  # noqa: E402

from . import _certs as CE  # noqa: E402


@decides("C1.cert")
def check_c1_cert(ctx: Context) -> Outcome:
    s = CE.example("example2_eps5.toml")

    def make():
        d = design_corollary1(s.agent.A, s.agent.B, s.Q, 5.0)
        return certify_design(d, s.agent.A, s.agent.B, s.Q, 0.0)

    return CE.certify_rows(ctx, [("Corollary 1 design, eps = 5", make)], ["Corollary 1 design, eps = 5"],
                           "Corollary 1 LMI")


# ======================================================================================
# the convergence step (Corollary 1 is Theorem 1 with the LMI; its consensus is Theorem 1's)
# ======================================================================================


from . import _convergence as CV  # noqa: E402


@decides("C1.convergence")
def check_c1_convergence(ctx: Context) -> Outcome:
    return CV.inherited_gap(ctx, "T1.convergence", "Corollary 1's consensus is Theorem 1's (Schur complement), "
                            "concluded from V-dot <= 0 as after (13)")
