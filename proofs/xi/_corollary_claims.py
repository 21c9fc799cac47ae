"""The lemma claims shared by Corollaries 1 and 2 as ledger deciders.

The checks themselves are in :mod:`proofs._corollary_lemmas`; here they get the run context
(profile, case counts, salted random streams) and are registered, once per corollary, under
that corollary's claim ids (:func:`register_lemma_deciders`).
"""

from __future__ import annotations

from dataclasses import dataclass

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Outcome

from . import _outcomes as OC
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


def schur_outcome(ctx: Context, nonlinear: bool, salt: str) -> Outcome:
    """Schur-complement equivalence of Corollary 1 (``nonlinear=False``) or Corollary 2.

    Symbolic: the congruence and the multiplication by ``R = Rt^{-1}`` with noncommutative
    blocks (any dimension, :func:`proofs._corollary_lemmas.schur_nc`) and with explicit symbolic
    entries (``d = 1``; ``d = 1, 2`` in the thorough profile). Numeric: the signs of
    ``lambda_max`` of ``Xi``, the Schur complement and the Riccati expression agree.
    """
    def sym_cases() -> list[OC.IdentityCase]:
        cases = list(schur_nc(nonlinear).values())
        for d in ((1,) if ctx.profile == "ci" else (1, 2)):
            parts = schur_symbolic(d, nonlinear)
            cases += [parts["congruence"], parts["schur_form"], parts["multiply_by_R"]]
        return cases
    sym_scope = ("any d, p (noncommutative blocks with Q Q^-1 = I, R Rt = I) and explicit entries for d = "
                 + ("1" if ctx.profile == "ci" else "1, 2") + ", symbolic A, B, Q, Rt, gamma"
                 + (", mu" if nonlinear else ""))
    sym = OC.identity_outcome(ctx.cached(f"schur.sym.{nonlinear}", sym_cases), "sympy block-matrix algebra", sym_scope)
    # the noncommutative-block cases alone are the general proof (every d, p); all cases together,
    # explicit entries included, stay as exact cross-checks
    nc_blocks = OC.identity_outcome(list(schur_nc(nonlinear).values()), "sympy noncommutative blocks", "any d, p")
    general = OC.rescope_general(nc_blocks, "noncommutative blocks: every dimension d, p")
    general.evidence.cases = None
    sym = OC.general_with_instances(general, sym,
                                    "general proof (noncommutative blocks); explicit entries as cross-checks")
    rng = ctx.rng(salt)
    res = schur_numeric(rng, ctx.n_cases(150, 3000), nonlinear)
    num = OC.numeric_outcome(res["cases"], res["failures"], res["tolerance"],
                             "random instances: signs of lambda_max of Xi, Schur complement and Riccati expression "
                             "agree",
                             ctx.seed, {k: res[k] for k in ("feasible", "infeasible", "skipped_near_boundary")},
                             what="Xi < 0 <=> S < 0 <=> Riccati < 0")
    return OC.merge_outcomes({"symbolic": sym, "numeric": num}, "sympy congruence + numeric",
                             corroboration=("numeric",),
                             extra={"argument": "T Xi T^T = diag(S, X22) with T = [[I, -X12 X22^-1], [0, I]], "
                                                "X22 < 0; S < 0 <=> R S R < 0 (congruence with R = Rt^-1)"})


def eps_inverse_outcome(ctx: Context, salt: str) -> Outcome:
    """``Rt >= I/eps <=> Rt^{-1} <= eps I`` (Corollaries 1 and 2), exact on random instances."""
    rng = ctx.rng(salt)
    res = eps_inverse_exact(rng, ctx.n_cases(40, 400))
    return OC.numeric_outcome(res["cases"], res["failures"], 0.0,
                              "exact rational arithmetic on random rational SPD Rt (principal minors), eps near the "
                              "threshold",
                              ctx.seed, {"instances_with_Rt>=I/eps": res["instances_with_Rt>=I/eps"],
                                         "argument": "eigenvalues of Rt^-1 are the reciprocals of those of Rt"},
                              what="Rt >= I/eps <=> Rt^-1 <= eps I")


@dataclass(frozen=True)
class LemmaClaims:
    """The registry ids of the lemma claims of one corollary (Corollary 1: ``R``, ``Rt``, ``Xi~``;
    Corollary 2: ``P``, ``Pt``, ``Xi^``)."""

    schur: str
    eps_inverse: str
    rbbr: str
    jstar_x0: str
    integrand: str
    integrand_correct: str

    @classmethod
    def of_corollary(cls, k: int, rbbr: str) -> LemmaClaims:
        """The ids ``C<k>.schur``, ``C<k>.eps-inverse``, ``C<k>.<rbbr>``, ``C<k>.Jstar-x0``,
        ``C<k>.integrand``, ``C<k>.integrand-correct``."""
        c = f"C{k}"
        return cls(f"{c}.schur", f"{c}.eps-inverse", f"{c}.{rbbr}", f"{c}.Jstar-x0", f"{c}.integrand",
                   f"{c}.integrand-correct")


def register_lemma_deciders(claims: LemmaClaims, nonlinear: bool, module: str) -> None:
    """Register the deciders of the lemma claims shared by Corollaries 1 and 2 for one corollary.

    The checks are the same for both corollaries; ``nonlinear`` selects Corollary 2's matrices
    (Theorem 2's Riccati expression, ``Xi^``, ``P``). Each claim's random stream is salted with
    its own id, except the integrand bound, which reuses the stream of the step
    ``R B B^T R <= eps^2 B B^T`` it is derived from. The deciders are attributed to ``module``
    (the corollary's own module).
    """
    def schur(ctx: Context) -> Outcome:
        return schur_outcome(ctx, nonlinear=nonlinear, salt=claims.schur)

    def eps_inverse(ctx: Context) -> Outcome:
        return eps_inverse_outcome(ctx, claims.eps_inverse)

    def rbbr(ctx: Context) -> Outcome:
        return ctx.cached(f"{claims.rbbr}.outcome",
                          lambda: rbbr_outcome(ctx.rng(claims.rbbr), ctx.seed, ctx.n_cases(500, 10000), nonlinear))

    def jstar_x0(ctx: Context) -> Outcome:
        return jstar_x0_outcome(ctx.rng(claims.jstar_x0), ctx.seed, ctx.n_cases(100, 2000))

    def integrand(ctx: Context) -> Outcome:
        return integrand_outcome(ctx.rng(claims.rbbr), ctx.seed, ctx.n_cases(500, 10000), nonlinear)

    def integrand_correct(ctx: Context) -> Outcome:
        return integrand_correct_outcome(ctx.rng(claims.integrand_correct), ctx.seed, ctx.n_cases(500, 20000))

    for claim_id, fn in ((claims.schur, schur), (claims.eps_inverse, eps_inverse), (claims.rbbr, rbbr),
                         (claims.jstar_x0, jstar_x0), (claims.integrand, integrand),
                         (claims.integrand_correct, integrand_correct)):
        fn.__module__ = module
        fn.__qualname__ = fn.__name__ = f"check_{claim_id}"
        decides(claim_id)(fn)
