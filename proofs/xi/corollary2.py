"""Corollary 2 of Xi et al. (LMI version of Theorem 2, Lipschitz agents (22)).

The lemma checks are the shared ones of :mod:`proofs._corollary_lemmas` (also used by Corollary 1),
registered here with Corollary 2's matrices ``P``, ``Pt`` and ``Xi^``.
"""

from __future__ import annotations

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Outcome
from gpc_verify.inputs.method import Method

from ._corollary_claims import LemmaClaims, register_lemma_deciders

THEOREM = "corollary2"

# ======================================================================================
# static obligations
# ======================================================================================


# C2.schur, C2.eps-inverse, C2.PBBP, C2.Jstar-x0, C2.integrand, C2.integrand-correct (Corollary 2's P, Pt, Xi^)
register_lemma_deciders(LemmaClaims.of_corollary(2, rbbr="PBBP"), nonlinear=True, module=__name__)


# ======================================================================================
# trajectory obligations (simulation)
# ======================================================================================
# Left to the simulation part: J_x <= J*_corollary2 on trajectories of (22).
# Stored counterexamples gpc_verify/counterexamples/corollary2_jstar.toml (the Corollary 1 counterexample
# with f = (0, 0.01 sin(x1))) and corollary2_consensus.toml. Shared code: proofs/xi/_trajectory.py.

from gpc_verify.search import cases as FC  # noqa: E402  (trajectory section)

from . import _trajectory as TR  # noqa: E402
from ._deciders import decides_once  # noqa: E402
from .corollary1 import corollary_statement, jstar_cor_outcome  # noqa: E402


@decides_once("C2.traj.Jx<=Jstar-cor")
def check_c2_traj_jstar(ctx: Context) -> Outcome:
    rr = TR.random_runs(ctx, "c2", lambda: FC.generic_cases(methods=(Method.COROLLARY2.value,), horizon=2.0),
                        ctx.n_cases(4, 60), TR.seed_for(ctx, "c2.random"))
    return jstar_cor_outcome(ctx, "corollary2_jstar",
                             ("random Corollary 2 cases", TR.counts_part("jx_le_jstar_corollary", rr, "corollary2")))


@decides("C2.statement")
def check_c2_statement(ctx: Context) -> Outcome:
    return corollary_statement(ctx, 2, check_c2_traj_jstar(ctx))


# ======================================================================================
# exact certificates
# ======================================================================================

from . import _certs as CE  # noqa: E402


@decides("C2.cert")
def check_c2_cert(ctx: Context) -> Outcome:
    rows = [("Corollary 2 design, eps = 5", CE.design_cert("example2_eps5.toml")),
            ("Corollary 2 design, eps = 10", CE.design_cert("example2_eps10.toml")),
            ("published eps = 5 gain (audit)", CE.audit_cert("example2_eps5_published.toml")),
            ("published eps = 10 gain (audit, gamma searched)", CE.audit_cert("example2_eps10_published.toml"))]
    return CE.certify_rows(ctx, rows, ["Corollary 2 design, eps = 5", "Corollary 2 design, eps = 10"],
                           "Corollary 2 LMI on Example 2")


# ======================================================================================
# the convergence step (Corollary 2 is Theorem 2 with the LMI; its consensus is Theorem 2's)
# ======================================================================================


from . import _convergence as CV  # noqa: E402


@decides("C2.convergence")
def check_c2_convergence(ctx: Context) -> Outcome:
    return CV.inherited_gap(ctx, "T2.convergence", "Corollary 2's consensus is Theorem 2's (Schur complement), "
                            "concluded from V-dot <= 0 as after (13)")
