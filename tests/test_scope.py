"""Scope of verdicts: "proved" means proved in general unless it says "on k instances".

* conjunctions keep their weakest required part; optional parts are reported, never decisive;
* a cross-check that contradicts a general proof makes the result inconclusive;
* the general provers (Kronecker word algebra, index calculus over a symbolic graph) prove the
  paper's identities and refute planted wrong ones with a concrete counterexample;
* the ledger JSON and summary carry the scope of every verdict.
"""

from __future__ import annotations

import sympy as sp

from gpc_verify.claims.ledger import Context, load_obligations, run_obligation, summarize
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict, conjoin
from gpc_verify.proofs.xi import _general as G
from gpc_verify.proofs.xi import _kron as KR
from gpc_verify.proofs.xi import theorem1 as T1
from gpc_verify.proofs.xi._graphs import L_N, exact_basis
from gpc_verify.proofs.xi._outcomes import IdentityCase, general_with_instances, identity_outcome
from gpc_verify.proofs.xi._setups import make_setup
from gpc_verify.proofs.xi._symbolic import kron, scalar


def _out(verdict: Verdict, scope: Scope | None = None, summary: str = "") -> Outcome:
    return Outcome(verdict, Evidence(method="test", cases=1), summary, scope=scope)


def test_required_proved_and_inconclusive_is_inconclusive() -> None:
    out = conjoin({"a": _out(Verdict.PROVED, Scope.GENERAL), "b": _out(Verdict.INCONCLUSIVE)}, "test")
    assert out.verdict == Verdict.INCONCLUSIVE
    assert out.evidence.details["weakest_required_part"] == "b"


def test_optional_inconclusive_part_keeps_the_verdict_and_says_so() -> None:
    out = conjoin({"a": _out(Verdict.PROVED, Scope.GENERAL), "b": _out(Verdict.INCONCLUSIVE)}, "test",
                  optional=("b",))
    assert out.verdict == Verdict.PROVED and out.resolved_scope() == Scope.GENERAL
    assert "b (optional, does not affect the verdict): inconclusive" in out.summary
    assert out.evidence.details["parts"]["b"]["role"] == "optional"


def test_weakest_part_ranks_instances_below_general() -> None:
    inst = identity_outcome([IdentityCase("N=2", sp.Integer(1), sp.Integer(1))], "sympy", "N = 2")
    assert inst.resolved_scope() == Scope.INSTANCES and inst.instance_count() == 1
    out = conjoin({"general": _out(Verdict.PROVED, Scope.GENERAL), "instance": inst}, "test")
    assert out.verdict == Verdict.PROVED and out.resolved_scope() == Scope.INSTANCES
    assert out.label() == "proved on 1 instance"
    assert conjoin({"p": _out(Verdict.PROVED, Scope.GENERAL), "h": _out(Verdict.HOLDS, Scope.INSTANCES)},
                   "t").verdict == Verdict.HOLDS


def test_unscoped_proved_is_read_as_instances() -> None:
    out = _out(Verdict.PROVED)
    assert out.resolved_scope() == Scope.INSTANCES
    assert out.to_json()["scope"] == "instances"


def test_cross_check_contradicting_a_general_proof_is_inconclusive() -> None:
    out = general_with_instances(_out(Verdict.PROVED, Scope.GENERAL), _out(Verdict.REFUTED, Scope.INSTANCES), "t")
    assert out.verdict == Verdict.INCONCLUSIVE
    assert "conflict" in out.evidence.details
    # an undecided general prover leaves the verdict to the instances, scoped as instances
    fallback = general_with_instances(_out(Verdict.INCONCLUSIVE), _out(Verdict.PROVED, Scope.INSTANCES), "t")
    assert fallback.verdict == Verdict.PROVED and fallback.resolved_scope() == Scope.INSTANCES


def test_sign_flip_in_eq12_is_refuted_by_the_general_prover() -> None:
    assert G.eq12_general().verdict == Verdict.PROVED
    bad = G.eq12_general(gamma_sign=+1)
    assert bad.verdict == Verdict.REFUTED and bad.resolved_scope() == Scope.GENERAL
    cex = bad.evidence.counterexample
    assert cex is not None and cex["coefficient difference"] != "0"
    # the counterexample's graph, rebuilt independently, violates the flipped statement exactly
    n = cex["N"]
    edges = [(a - 1, b - 1) for a, b in cex["edges (1-based)"]]
    basis = exact_basis(n, tuple(edges), cex["graph"])
    s = make_setup(basis, 1, 1)
    lhs = (sum(((s.w[s.pair(i, k)] + s.l(i, k)) * s.wdot(i, k) for i in range(n) for k in s.neighbors(i)),
               sp.Integer(0))
           - s.gamma / n * sum((s.wdot(i, k) for i in range(n) for k in range(n) if k != i), sp.Integer(0)))
    flipped = 2 * scalar(s.X.T * kron(s.Lw() - s.L0() + s.gamma * L_N(n), s.Kw) * s.X)
    assert sp.expand(lhs - flipped) != 0
    assert identity_outcome(T1.eq12_cases(Context(profile="ci")), "sympy", "ci").verdict == Verdict.PROVED


def test_kron_prover_refutes_a_wrong_vdot_and_is_undecided_without_a_relation() -> None:
    assert G.vdot_general().verdict == Verdict.PROVED
    bad = G.vdot_general(lam_coef=1)  # lambda_i instead of 2 lambda_i
    assert bad.verdict == Verdict.REFUTED and bad.evidence.counterexample is not None
    # drop L_w 1 = 0: (13)'s L_w part can no longer be reduced, and it is not false either
    alg = G.algebra("general")
    alg.n.rules = [r for r in alg.n.rules if "L_w" not in r[0]]
    x, z = KR.vec("x"), G._zeta()
    res = KR.prove(alg, [KR.KronIdentity("L_w part of (13)", KR.quad(alg, x, KR.op("L_w", "K_w")),
                                         KR.quad(alg, z, KR.op("Ut^T L_w Ut", "K_w")))], "t", "t", G.witness())
    assert res.verdict == Verdict.INCONCLUSIVE


def test_kron_prover_respects_noncommutativity_and_transposes() -> None:
    alg = G.algebra()
    x = KR.vec("x")
    same = KR.prove(alg, [KR.KronIdentity("RA sym", KR.quad(alg, x, KR.op("", "R A")),
                                          KR.quad(alg, x, KR.op("", "A^T R")))], "t", "t", G.witness())
    assert same.verdict == Verdict.PROVED
    swapped = KR.prove(alg, [KR.KronIdentity("RA vs AR", KR.quad(alg, x, KR.op("", "R A")),
                                             KR.quad(alg, x, KR.op("", "A R")))], "t", "t", G.witness())
    assert swapped.verdict == Verdict.REFUTED


def test_ledger_json_carries_scope_and_summary_splits_proved() -> None:
    ctx = Context(profile="ci")
    obs = {o.id: o for o in load_obligations()}
    assert {"T1.cert.riccati", "T1.cert.strict", "T1.cert.published"} <= set(obs) and "T1.cert" not in obs
    results = [run_obligation(obs[i], ctx) for i in ("T1.eq12", "T1.eq13", "T1.wdot>=0")]
    for r in results:
        js = r.to_json()
        assert js["verdict"] == "proved" and js["scope"] == "general", js["id"]
    inst = run_obligation(obs["T1.eq12"], ctx)
    inst.outcome = identity_outcome([IdentityCase("N=2", sp.Integer(0), sp.Integer(0))], "sympy", "N = 2")
    js = inst.to_json()
    assert js["scope"] == "instances" and js["instances"] == ["N=2"] and js["instance_count"] == 1
    row = summarize(results + [inst])["total"]
    assert row["proved"] == 4 and row["proved_general"] == 3 and row["proved_instances"] == 1


def test_ci_ledger_scopes(ci_ledger: list) -> None:
    """Every proved carries a scope; the paper's matrix identities are proved in general."""
    by_id = {r.obligation.id: r.to_json() for r in ci_ledger}
    for oid, js in by_id.items():
        if js["verdict"] == "proved":
            assert js["scope"] in ("general", "instances"), oid
            if js["scope"] == "instances":
                assert js["instance_count"] and js["instances"], oid
    for oid in ("T1.eq11", "T1.Vdot", "T1.eq12", "T1.eq13", "M.eq3"):
        assert by_id[oid]["verdict"] == "proved" and by_id[oid]["scope"] == "general", oid
    total = summarize(ci_ledger)["total"]
    assert total["proved_general"] >= 30
    assert total["proved"] == total["proved_general"] + total["proved_instances"]
