"""Tests of the static proof ledger (proofs/*): the checks are checked.

* wrong statements fed to the identity checkers come out refuted, true ones proved;
* lemma checkers with a planted counterexample come out refuted;
* every obligation is well formed (ids unique, location / LaTeX / text / method present,
  LaTeX renderable by latex2mathml);
* the ci run of every obligation gives Verdicts, numeric verdicts state tolerance and
  case count, and the refutations' counterexamples are recomputed independently here.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from gpc_verify.claims.ledger import load_obligations
from gpc_verify.core.verdict import Kind, Verdict
from gpc_verify.design.methods import theorem1_lhs
from gpc_verify.proofs.xi import _corollary_lemmas as LEMMAS
from gpc_verify.proofs.xi import model_identities as M
from gpc_verify.proofs.xi import theorem1 as T1
from gpc_verify.proofs.xi import theorem1_runs as T1R
from gpc_verify.proofs.xi._corollary_lemmas import (
    bound_correct,
    bound_paper,
    integrand_bound_check,
    schur_numeric,
    shrink_rbbr,
)
from gpc_verify.proofs.xi._exact import is_pd_exact, is_psd_exact, is_zero, residual
from gpc_verify.proofs.xi._graphs import edges_complete, exact_basis
from gpc_verify.proofs.xi._integrator_pair import integrator_pair, integrator_pair_numeric
from gpc_verify.proofs.xi._numeric import hamiltonian_solutions, riccati_R
from gpc_verify.proofs.xi._outcomes import identity_outcome
from gpc_verify.proofs.xi._symbolic_n import N_SYM, nc_reduce, nc_symbols, quad_pair

from .conftest import ci_results_for
from .ledger_checks import assert_sound_outcome

MY_MODULES = ("gpc_verify.proofs.xi.model_identities", "gpc_verify.proofs.xi.theorem1",
              "gpc_verify.proofs.xi.theorem1_gamma", "gpc_verify.proofs.xi.theorem1_runs",
              "gpc_verify.proofs.xi.corollary1", "gpc_verify.proofs.xi.theorem2",
              "gpc_verify.proofs.xi.corollary2")


def _mine(ob) -> bool:
    return ob.check.__module__ in MY_MODULES


@pytest.fixture(scope="module")
def ci_results(request, shares_ci_ledger):
    return ci_results_for(request, [ob.id for ob in load_obligations() if _mine(ob)])


# --------------------------------------------------------------------------------------
# the identity checkers: a wrong statement is refuted, a true one proved
# --------------------------------------------------------------------------------------


def test_wrong_LN_is_refuted_and_true_LN_proved():
    wrong = lambda n: sp.eye(n) - sp.ones(n, n) / (n - 1)  # noqa: E731 - the broken L_N
    out_wrong = identity_outcome(M.eq14_cases([3, 4], [1, 2], LN_fn=wrong), "sympy", "test")
    assert out_wrong.verdict == Verdict.REFUTED
    cex = out_wrong.evidence.counterexample
    assert cex["witness"]["substitution"] is not None and cex["witness"]["value"] != "0"
    out_true = identity_outcome(M.eq14_cases([3, 4], [1, 2]), "sympy", "test")
    assert out_true.verdict == Verdict.PROVED
    assert out_true.evidence.failures == 0 and out_true.evidence.cases == 4


def test_witness_reproduces_the_nonzero_residual():
    wrong = lambda n: sp.eye(n) - sp.ones(n, n) / (n - 1)  # noqa: E731
    case = M.eq14_cases([3], [1], LN_fn=wrong)[0]
    out = identity_outcome([case], "sympy", "test")
    sub = {sp.Symbol(k, real=True): v for k, v in out.evidence.counterexample["witness"]["substitution"].items()}
    val = sp.nsimplify(sp.expand((case.lhs - case.rhs).subs(sub)))
    assert val != 0 and str(val) == out.evidence.counterexample["witness"]["value"]


def test_symbolic_N_prover_refutes_wrong_coefficient_and_proves_the_paper():
    N = N_SYM
    assert M.eq14_symbolic_N().verdict == Verdict.PROVED
    bad = M.eq14_symbolic_N(coef=1 / (N - 1))
    assert bad.verdict == Verdict.REFUTED
    w = bad.evidence.counterexample["witness"]
    # recompute the coefficient of b[p,q] by brute force at the witness N
    n, p, q = w["N"], w["p"], w["q"]
    b = sp.IndexedBase("b")
    lhs = sum(quad_pair(i, k) for i in range(1, n + 1) for k in range(1, n + 1)) / n
    rhs = 2 * sum((sp.KroneckerDelta(i, k) - sp.Rational(1, n - 1)) * b[i, k]
                  for i in range(1, n + 1) for k in range(1, n + 1))
    assert sp.expand(lhs - rhs).coeff(b[p, q]) != 0


def test_is_zero_is_exact_with_algebraic_numbers():
    x = sp.Symbol("x", real=True)
    assert is_zero((sp.sqrt(2) * sp.sqrt(3) - sp.sqrt(6)) * x)
    assert is_zero(sp.sqrt(5 + 2 * sp.sqrt(6)) - sp.sqrt(2) - sp.sqrt(3))  # nested radical
    assert not is_zero(sp.sqrt(2) * x - sp.Rational(14142, 10000) * x)
    assert not is_zero(x / 3 - x / 4)


def test_nc_block_algebra_detects_missing_relation():
    s = nc_symbols()
    U = sp.Matrix([[s["u"], s["W"]]])
    UT = sp.Matrix([[s["ut"]], [s["Wt"]]])
    good = {s["ut"] * s["u"]: 1, s["Wt"] * s["u"]: 0, s["ut"] * s["W"]: 0, s["Wt"] * s["W"]: 1}
    LN = 1 - s["u"] * s["ut"]
    M_good = (UT * LN * U).applyfunc(lambda e: nc_reduce(e, good))
    assert residual(M_good, sp.Matrix([[0, 0], [0, 1]])) == []
    partial = {k: v for k, v in good.items() if k != s["ut"] * s["u"]}  # drop u^T u = 1
    M_bad = (UT * LN * U).applyfunc(lambda e: nc_reduce(e, partial))
    assert residual(M_bad, sp.Matrix([[0, 0], [0, 1]])) != []


def test_exact_basis_is_orthonormal_with_repeated_eigenvalues():
    b = exact_basis(5, tuple(edges_complete(5)), "complete K_5")
    assert list(b.lams).count(5) == 4
    U = b.U()
    assert residual(U.T * U, sp.eye(5)) == []
    assert residual(U * U.T, sp.eye(5)) == []


# --------------------------------------------------------------------------------------
# lemma checkers with planted counterexamples
# --------------------------------------------------------------------------------------


def test_planted_counterexample_in_integrand_bound_is_refuted():
    rng = np.random.default_rng(1)
    half = lambda R, B, eps, x: 0.5 * bound_correct(R, B, eps, x)  # noqa: E731 - planted: too small
    out = integrand_bound_check(rng, 1, 200, half)
    assert out.verdict == Verdict.REFUTED and out.evidence.counterexample is not None
    ce = out.evidence.counterexample
    R, B, x = np.array(ce["R"]), np.array(ce["B"]), np.array(ce["x"])
    assert x @ R @ B @ B.T @ R @ x > half(R, B, ce["eps"], x)
    assert integrand_bound_check(np.random.default_rng(1), 1, 200, bound_correct).verdict == Verdict.HOLDS
    assert integrand_bound_check(np.random.default_rng(1), 1, 200, bound_paper).verdict == Verdict.REFUTED


def test_shrinker_returns_an_exact_counterexample_from_a_planted_float_one():
    planted = {"R": [[1.0, 0.3], [0.3, 1.0]], "B": [[0.6], [0.8]], "eps": 1.3}
    small = shrink_rbbr(planted)
    assert small is not None
    R, B, eps, x = small["R"], small["B"], small["eps"], small["witness_x"]
    assert is_pd_exact(R) and is_psd_exact(eps * sp.eye(2) - R) and is_psd_exact(sp.eye(2) - B * B.T)
    assert (x.T * (eps**2 * B * B.T - R * B * B.T * R) * x)[0, 0] < 0
    # a float "counterexample" that is not one (R maps range(B) into itself) is not turned into one
    assert shrink_rbbr({"R": [[1.0, 0.0], [0.0, 2.0]], "B": [[1.0], [0.0]], "eps": 2.0}) is None


def test_schur_numeric_detects_a_planted_wrong_schur_complement(monkeypatch):
    # plant a wrong Schur complement (sign of the 2 Rt Q Rt term flipped): signs must disagree somewhere
    real = schur_numeric
    res = real(np.random.default_rng(3), 100, nonlinear=False)
    assert res["failures"] == [] and res["feasible"] > 0 and res["infeasible"] > 0
    orig = theorem1_lhs
    monkeypatch.setattr(LEMMAS, "theorem1_lhs", lambda R, A, B, Q, g: orig(R, A, B, Q, g) - 4 * Q)
    res_bad = real(np.random.default_rng(3), 100, nonlinear=False)
    assert res_bad["failures"], "a wrong equivalence must be detected"


def test_hamiltonian_enumeration_finds_several_symmetric_but_one_pd_solution():
    A = np.array([[1.0, 0.0], [0.0, 2.0]])
    B = np.eye(2)
    Q = np.eye(2)
    res = hamiltonian_solutions(A, B, Q, 1.0)
    sym = [s for s in res["solutions"] if s["symmetric"]]
    pd = [s for s in sym if s["min_eig"] > 0]
    assert len(sym) == 4 and len(pd) == 1
    assert np.allclose(pd[0]["X"], riccati_R(A, B, Q, 1.0), atol=1e-8)


def test_pair_closed_form_matches_numeric_integration():
    pc = integrator_pair(sp.Integer(1), sp.sqrt(2))
    assert all(pc.verified.values())
    num = integrator_pair_numeric(1.0, np.sqrt(2))
    assert abs(num["int_zeta2"] - float(pc.int_zeta2_inf)) < 1e-8


# --------------------------------------------------------------------------------------
# registry: every obligation well formed
# --------------------------------------------------------------------------------------


def test_every_obligation_is_well_formed():
    from latex2mathml.converter import convert

    obs = [ob for ob in load_obligations() if _mine(ob)]
    assert len(obs) >= 50
    ids = [ob.id for ob in obs]
    assert len(ids) == len(set(ids))
    for ob in obs:
        for field in ("id", "location", "statement_latex", "statement_text", "method"):
            assert getattr(ob, field).strip(), f"{ob.id}: empty {field}"
        assert isinstance(ob.kind, Kind)
        assert not any(ord(c) < 32 for c in ob.statement_latex), f"{ob.id}: control character in LaTeX"
        convert(ob.statement_latex)  # must not raise
    assert {"M.UUt=LN", "T1.eq12", "T1.eq16", "C1.schur", "T1.repair", "C1.RBBR"} <= set(ids)


def test_modules_have_static_and_trajectory_sections():
    import inspect

    # Theorem 2 in one module, static obligations first; Theorem 1's trajectory obligations have
    # their own module
    src = inspect.getsource(__import__("gpc_verify.proofs.xi.theorem2", fromlist=["x"]))
    assert src.index("# static obligations") < src.index("# trajectory obligations (simulation)")
    assert "# static obligations" in inspect.getsource(T1)
    assert "# trajectory obligations (simulation)" in inspect.getsource(T1R)


def test_repair_statement_says_it_is_not_the_papers():
    ob = {o.id: o for o in load_obligations()}["T1.repair"]
    assert "not the paper" in ob.location.lower()
    assert "NOT THE PAPER'S" in ob.statement_text


# --------------------------------------------------------------------------------------
# the ci run
# --------------------------------------------------------------------------------------


def test_ci_run_verdicts_and_numeric_evidence(ci_results):
    results = ci_results
    for oid, r in results.items():
        assert_sound_outcome(oid, r.outcome)
        r.to_json()  # serializable


def test_expected_verdicts_of_the_audit(ci_results):
    results = ci_results
    v = {k: r.outcome.verdict for k, r in results.items()}
    for oid in ("T1.eq16", "T1.V-continuity", "T1.assump-gamma_ik", "C1.RBBR", "C1.integrand", "C1.eps-eig",
                "C2.PBBP", "C2.integrand", "T2.eq16-analog", "T1.gamma.cost-weight", "T1.gamma.Jstar"):
        assert v[oid] == Verdict.REFUTED, oid
    for oid in ("M.UUt=LN", "M.LN", "M.eq14", "M.eq15", "M.eq17", "M.eq21-sum", "T1.eq11", "T1.eq12", "T1.eq13",
                "T1.Vdot", "T1.repair", "T2.repair", "C1.schur", "C2.schur", "T2.eq26"):
        assert v[oid] == Verdict.PROVED, oid


def _q(s: str) -> sp.Rational:
    return sp.Rational(Fraction(s)) if "/" in s or s.lstrip("-").isdigit() else sp.nsimplify(s)


@pytest.mark.parametrize("oid,name", [("C1.RBBR", "R"), ("C2.PBBP", "P")])
def test_rbbr_counterexample_really_violates(ci_results, oid, name):
    results = ci_results
    ce = results[oid].outcome.evidence.counterexample
    R = sp.Matrix([[_q(v) for v in row] for row in ce[name]])
    B = sp.Matrix([[_q(v) for v in row] for row in ce["B"]])
    eps = _q(ce["eps"])
    x = sp.Matrix([_q(v) for v in ce["x"]])
    d = R.rows
    # hypotheses, recomputed with eigenvalues (independent of the suite's minor tests)
    assert all(ev > 0 for ev in R.eigenvals())
    assert all(ev >= 0 for ev in (eps * sp.eye(d) - R).eigenvals())
    assert max((B * B.T).eigenvals()) <= 1
    # the claimed inequality R B B^T R <= eps^2 B B^T fails at x
    assert (x.T * R * B * B.T * R * x)[0, 0] > eps**2 * (x.T * B * B.T * x)[0, 0]
    # and the instance sits inside the corollary's LMI
    real = ce["embedded_in_corollary_instance"]
    A = sp.Matrix([[_q(v) for v in row] for row in real["A"]])
    Q = sp.Matrix([[_q(v) for v in row] for row in real["Q"]])
    g = _q(real["gamma"])
    Rt = R.inv()
    X11 = A * Rt + Rt * A.T - g * B * B.T
    if real["mu"] is None:
        Xi = sp.Matrix(sp.BlockMatrix([[X11, 2 * Rt * Q], [(2 * Rt * Q).T, -2 * Q]]))
    else:
        mu = _q(real["mu"])
        Z = sp.zeros(d, d)
        Xi = sp.Matrix(sp.BlockMatrix([[X11 + sp.eye(d), 2 * Rt * Q, mu * Rt], [(2 * Rt * Q).T, -2 * Q, Z],
                                       [(mu * Rt).T, Z, -sp.eye(d)]]))
    assert all(float(ev) < 0 for ev in np.linalg.eigvalsh(np.array(Xi, dtype=float)))
    assert all(ev >= 0 for ev in (Rt - sp.eye(d) / eps).eigenvals())


def test_eq16_counterexample_recomputed(ci_results):
    results = ci_results
    ce = results["T1.eq16"].outcome.evidence.counterexample
    # independent numeric recomputation: integrate the two agents to a long horizon
    num = integrator_pair_numeric(1.0, np.sqrt(2), horizon=80.0)
    rhs0 = -2 * 1 * num["int_zeta2"]  # -gamma * K_w * int_0^oo zeta^2, V(0) - V(0) = 0
    assert ce["J_x0"] == 0 and rhs0 < -0.7 and abs(rhs0 - ce["RHS_float"]) < 1e-6
