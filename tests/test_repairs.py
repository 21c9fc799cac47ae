"""Tests of the protocol variant ``[protocol] reset`` and of the repaired statements
(gpc_verify.proofs.xi.repairs, repairs_keep, repairs_cost).

* the spec option is validated with a field-named error and reaches the simulator;
* with ``reset = "keep"`` no weight jumps; ``U = V - V2`` is continuous at switching instants,
  exactly (sympy) and on simulated runs, while ``V`` of (10) itself jumps by
  ``sum_added (w - 1)^2 - sum_removed (w - 1)^2`` (so the candidate "V continuous" is refuted);
* the checkers can fail: a wrong identity is refuted, the falsifier's scopes keep cases outside a
  repair's hypotheses out of scope;
* the repaired obligations come out with the expected verdicts, with a falsifier part that
  found nothing.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import gpc_verify
from gpc_verify.claims.ledger import Context
from gpc_verify.claims.registry import registry
from gpc_verify.cli.main import main
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Verdict
from gpc_verify.inputs.spec import load_spec, loads_spec
from gpc_verify.proofs.xi import _repair_argument as RA
from gpc_verify.proofs.xi import repairs as RP
from gpc_verify.proofs.xi import repairs_cost as RC
from gpc_verify.proofs.xi import repairs_keep as RK
from gpc_verify.proofs.xi._exact import is_psd_exact, is_zero
from gpc_verify.proofs.xi._graphs import L_N, laplacian_exact
from gpc_verify.proofs.xi._outcomes import IdentityCase, identity_outcome
from gpc_verify.run.pipeline import simulate_spec
from gpc_verify.run.sim_result import pair_index
from gpc_verify.run.simulate import simulate
from gpc_verify.search import cases as FC
from gpc_verify.search import falsify as F
from gpc_verify.search import margins as FM

CEX = Path(gpc_verify.__file__).resolve().parent / "counterexamples"
TEXT = (CEX / "consensus_resets.toml").read_text()


def _keep_spec(horizon: float = 2.0):
    return loads_spec(TEXT.replace("horizon = 200.0", f"horizon = {horizon}") + '\n[protocol]\nreset = "keep"\n')


# --------------------------------------------------------------------------------------
# the spec option and the simulator
# --------------------------------------------------------------------------------------


def test_reset_option_default_keep_and_field_named_error(tmp_path, capsys):
    assert loads_spec(TEXT).reset == "one"
    assert _keep_spec().reset == "keep"
    with pytest.raises(SpecError, match="protocol.reset"):
        loads_spec(TEXT + '\n[protocol]\nreset = "zero"\n')
    with pytest.raises(SpecError, match="protocol.colour"):
        loads_spec(TEXT + '\n[protocol]\ncolour = "red"\n')
    bad = tmp_path / "bad.toml"
    bad.write_text(TEXT + '\n[protocol]\nreset = 1\n')
    assert main(["simulate", str(bad)]) == 2
    assert "protocol.reset" in capsys.readouterr().err


def test_keep_never_moves_a_weight_at_a_switch_and_one_resets_added_edges():
    for reset in ("one", "keep"):
        spec = replace(_keep_spec(), reset=reset)
        _, sim = simulate_spec(spec, pair_weights=True)
        assert sim.integrator["reset"] == reset
        idx = pair_index(4)
        starts = np.flatnonzero(np.diff(sim.t) == 0)
        assert len(starts) == 9
        for j in starts:
            g_new = spec.topology.graphs[int(sim.sigma[j + 1])]
            g_old = spec.topology.graphs[int(sim.sigma[j])]
            added = [idx[e] for e in g_new if e not in g_old]
            jump = sim.w[j + 1] - sim.w[j]
            if reset == "keep":
                assert np.all(jump == 0.0)
            else:
                assert np.all(sim.w[j + 1][added] == 1.0)
                others = np.setdiff1d(np.arange(sim.w.shape[1]), added)
                assert np.all(jump[others] == 0.0)


def test_simulate_rejects_an_unknown_reset_naming_the_field():
    spec = _keep_spec()
    case = FC.case_from_spec(spec)
    with pytest.raises(SpecError, match="protocol.reset"):
        simulate(spec.agent, spec.Q, FC.case_design(case), spec.topology, spec.x0, 1.0, reset="sometimes")


def test_case_round_trip_keeps_the_variant():
    case = FC.case_from_spec(_keep_spec())
    assert case.reset == "keep"
    from gpc_verify.inputs.spec import parse_spec

    assert parse_spec(case.spec_dict()).reset == "keep"
    assert "protocol" not in replace(case, reset="one").spec_dict()


# --------------------------------------------------------------------------------------
# continuity at switching instants under "keep": exact and simulated
# --------------------------------------------------------------------------------------


def test_u_is_continuous_under_keep_exactly_and_v_jumps_by_the_edge_term():
    cases_u, _ = RK._keep_switch_cases("U")
    out_u = identity_outcome(cases_u, "sympy", "test")
    assert out_u.verdict == Verdict.PROVED and out_u.evidence.cases == 2
    cases_v, formulas = RK._keep_switch_cases("V")
    out_v = identity_outcome(cases_v, "sympy", "test")
    assert out_v.verdict == Verdict.PROVED  # the jump formula is exact ...
    assert all(f != "0" for f in formulas.values())
    # ... and the jump is not zero: V itself is not continuous under keep
    assert all(not is_zero(c.lhs) for c in cases_v)
    # a wrong continuity claim for V (jump = 0) is refuted by the same checker
    wrong = [IdentityCase(c.label, c.lhs, sp.Integer(0)) for c in cases_v]
    assert identity_outcome(wrong, "sympy", "test").verdict == Verdict.REFUTED


def test_u_is_continuous_and_v_jumps_as_predicted_on_simulated_keep_runs():
    spec = _keep_spec(horizon=3.0)
    _design, sim = simulate_spec(spec, pair_weights=True)
    idx = pair_index(4)
    scale = float(sim.V[0])
    jumps_u = RK._u_jumps(sim)
    assert len(jumps_u) == 14
    assert max(abs(j) for j in jumps_u) <= 1e-12 * scale
    starts = np.flatnonzero(np.diff(sim.t) == 0)
    ups = 0
    for j, jmp in zip(starts, sim.V_jumps):
        g_new = set(spec.topology.graphs[int(sim.sigma[j + 1])])
        g_old = set(spec.topology.graphs[int(sim.sigma[j])])
        w = sim.w[j]
        expected = sum((w[idx[e]] - 1) ** 2 for e in g_new - g_old) - sum((w[idx[e]] - 1) ** 2 for e in g_old - g_new)
        assert jmp["after"] - jmp["before"] == pytest.approx(expected, rel=1e-9, abs=1e-12 * scale)
        ups += int(expected > 1e-9 * scale)
    assert ups > 0  # the stored counterexample's switches do raise V under keep
    # U is non-increasing over the whole run (between switches by U' <= 0, at switches by continuity)
    U = sim.V_terms[:, 0] + sim.V_terms[:, 2]
    assert np.max(np.diff(U)) <= 1e-7 * scale


# --------------------------------------------------------------------------------------
# the checkers can fail
# --------------------------------------------------------------------------------------


def test_small_gamma_identity_proved_and_a_dropped_term_refuted():
    case = RP._small_gamma_identity(3, [(0, 1), (1, 2)], 1, "P_3")
    assert identity_outcome([case], "sympy", "test").verdict == Verdict.PROVED
    # drop the edge-weight term -2 sum (w - 1) ||B^T R (x_i - x_k)||^2: no longer an identity
    w12 = sp.Symbol("w12", positive=True)
    x1, x2 = sp.Symbol("x1_1", real=True), sp.Symbol("x2_1", real=True)
    r, b = sp.Symbol("r1_1", real=True), sp.Symbol("b1_1", real=True)
    broken = IdentityCase("broken", case.lhs, case.rhs + 2 * (w12 - 1) * (r * b * r) * b * (x1 - x2) ** 2)
    assert identity_outcome([broken], "sympy", "test").verdict == Verdict.REFUTED


def test_hold_identity_proved_and_fails_when_non_edges_adapt():
    edges = [(0, 1), (1, 2)]
    assert identity_outcome([RP._hold_identity(3, edges, 1, "P_3")], "sympy", "t").verdict == Verdict.PROVED
    # under "one"/"keep" the virtual pair 13 adapts too: its (w_13 - alpha) w_13' term is left over
    keep = RP._hold_identity(3, edges, 1, "P_3", adapt_all=True)
    assert identity_outcome([keep], "sympy", "t").verdict == Verdict.REFUTED


def test_v_alpha_is_non_increasing_on_a_simulated_hold_run():
    spec = replace(_keep_spec(horizon=4.0), reset="hold")
    design, sim = simulate_spec(spec, pair_weights=True)
    case = FC.case_from_spec(spec)
    alpha = max(1.0, float(design.gamma) / (2 * FC.min_lambda2(case)))
    Va = sim.V_terms[:, 0] + np.sum((sim.w - alpha) ** 2, axis=1)
    assert np.max(np.diff(Va)) <= 1e-9 * Va[0]
    # weights of removed edges are held: between switches only current edges move
    idx = pair_index(4)
    for m in range(3):
        rows = np.flatnonzero(sim.interval == m)
        current = [idx[e] for e in spec.topology.graphs[int(sim.sigma[rows[0]])]]
        held = np.setdiff1d(np.arange(sim.w.shape[1]), current)
        assert np.all(sim.w[rows][:, held] == sim.w[rows[0], held])


def test_small_gamma_and_hold_are_proved_in_general_and_planted_errors_are_refuted():
    sg = RA.small_gamma_general()
    assert sg.verdict == Verdict.PROVED and sg.scope.value == "general"
    # 4 lambda_2 instead of 2 lambda_2 in front of ||(U~^T (x) B^T R) x||^2: the Kronecker prover refutes it
    bad = RA.small_gamma_general(lam_coef=4)
    assert bad.verdict == Verdict.REFUTED and bad.evidence.counterexample["part"].startswith("W' identity")
    hold = RA.hold_general()
    assert hold.verdict == Verdict.PROVED and hold.scope.value == "general"
    assert any("Barbalat" in c for c in hold.evidence.details["cited"])
    # when every pair adapts ('one'/'keep') the weight term's derivative is not 2x^T((L_w - alpha L_0) (x) K)x:
    # refuted on a concrete graph with a non-edge pair
    every = RA.hold_general(adapt_all=True)
    assert every.verdict == Verdict.REFUTED
    assert every.evidence.counterexample["part"].startswith("weight term") and every.evidence.counterexample["N"] >= 3
    assert RA.hold_general(alpha_coef=4).verdict == Verdict.REFUTED


def test_corollary_bound_is_proved_in_general_and_needs_lambda_max():
    for nonlinear in (False, True):
        out = RA.corollary_jstar_general(nonlinear)
        assert out.verdict == Verdict.PROVED and out.scope.value == "general"
    # without the factor lambda_max(BB^T) the matrix inequality is not a sum of squares: a witness refutes it
    bad = RA.rbbr_general("R", lam_b_factor=False)
    assert bad.verdict == Verdict.REFUTED and bad.evidence.counterexample["residual value"] != "0"


def test_keep_is_proved_only_under_bounded_weights_and_says_so():
    out = RA.keep_bounded_general()
    assert out.verdict == Verdict.PROVED
    steps = out.evidence.details["parts"]["signs of the steps (conditional)"]["details"]["steps"]
    assert any("NOT PROVED" in why for s in steps for why in s["premises"].values())
    assert "bounded" in RA.KEEP_MISSING and "sup_t w_ik(t)" in RA.KEEP_MISSING


def test_sign_steps_refute_a_wrong_sign_and_leave_an_undecidable_one_open():
    a, b = sp.symbols("a b", nonnegative=True)
    assert RA.sign_steps([RA.SignStep("ok", -a - 2 * b, "<= 0")], "t").verdict == Verdict.PROVED
    wrong = RA.sign_steps([RA.SignStep("wrong", a + 1, "<= 0")], "t")
    assert wrong.verdict == Verdict.REFUTED and wrong.evidence.counterexample["step"] == "wrong"
    assert RA.sign_steps([RA.SignStep("open", a - b, ">= 0")], "t").verdict == Verdict.INCONCLUSIVE


def test_lambda2_lemma_detects_a_too_large_translation():
    ok = RP._lambda2_lemma([("path P_3", 3, [(0, 1), (1, 2)])])
    assert ok.verdict == Verdict.PROVED
    L0 = laplacian_exact(3, [(0, 1), (1, 2)])
    assert not is_psd_exact(L0 - 2 * L_N(3))  # 2 > lambda_2(P_3) = 1


def test_repaired_corollary_bound_holds_where_the_papers_fails():
    spec = load_spec(CEX / "corollary1_jstar.toml")
    case = FC.case_from_spec(spec)
    des = FC.case_design(case)
    R, B, eps = des.R, spec.agent.B, float(des.epsilon)
    K = R @ B @ B.T @ R
    lam = float(np.max(np.linalg.eigvalsh(B @ B.T)))
    assert np.min(np.linalg.eigvalsh(eps**2 * B @ B.T - K)) < -1e-6          # the paper's step (C1.RBBR)
    assert np.min(np.linalg.eigvalsh(lam * eps**2 * np.eye(2) - K)) >= -1e-12  # the repaired step


def test_falsifier_scopes_keep_cases_outside_the_repairs_hypotheses_out():
    case = FC.case_from_spec(load_spec(CEX / "consensus_resets.toml"))
    ev = FM.evaluate("consensus_keep", case)
    assert ev.status == "out_of_scope"
    ev = FM.evaluate("consensus_small_gamma", case)       # gamma = 5 > 2 lambda_2 = 1.17
    assert ev.status == "out_of_scope" and "lambda_2" in ev.details["reason"]
    inside = replace(case, gamma=2 * FC.min_lambda2(case), horizon=40.0)
    ev = FM.evaluate("consensus_small_gamma", inside)
    assert ev.decided and not ev.violated
    keep = replace(case, reset="keep", horizon=120.0)
    ev = FM.evaluate("consensus_keep", keep)
    assert ev.decided and not ev.violated
    # the paper's consensus claim is still violated by the same case under the reset rule
    assert FM.evaluate("consensus", replace(case, horizon=60.0)).violated


def test_repair_claims_are_the_suites_and_name_what_they_repair():
    reg = registry()
    ids = [c.id for c in reg.claims if c.id.startswith("R")]
    assert {"R1.small-gamma", "R.consensus-hold", "R.consensus-keep", "R.V-keep", "R.U-keep", "R1.eq16", "R-C1.Jstar",
            "R-C2.Jstar", "R1.gamma-feasible", "R-C1.eps-feasible", "R1.boundary"} <= set(ids)
    known = set(reg.ids)
    for cid in ids:
        c = reg.claim(cid)
        assert c.origin == "suite" and c.role == "repair"
        assert c.repairs and set(c.repairs) <= known
        assert "suite" in (c.text + c.location).lower()
        assert any(reg.claim(r).origin == "paper" for r in c.repairs)


# --------------------------------------------------------------------------------------
# verdicts of the repaired obligations (ci profile)
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ctx():
    return Context(profile="ci")


def test_feasible_set_restatements_are_proved(ctx):
    assert RC.check_gamma_feasible(ctx).verdict == Verdict.PROVED
    assert RC.check_eps_feasible(ctx).verdict == Verdict.PROVED


def test_every_repair_verdict_in_the_ci_ledger(ci_ledger):
    got = {r.obligation.id: r for r in ci_ledger if r.obligation.id.startswith("R")}
    expect = {"R1.small-gamma": "proved", "R.consensus-hold": "proved", "R.consensus-keep": "holds",
              "R.V-keep": "refuted", "R.U-keep": "proved",
              "R1.eq16": "proved", "R-C1.Jstar": "proved", "R-C2.Jstar": "proved", "R1.gamma-feasible": "proved",
              "R-C1.eps-feasible": "proved", "R1.boundary": "holds"}
    assert {k: got[k].outcome.verdict.value for k in expect} == expect
    # the repairs whose argument the general provers cover are proved in general, not on instances
    for cid in ("R1.small-gamma", "R.consensus-hold", "R-C1.Jstar", "R-C2.Jstar"):
        assert got[cid].outcome.scope.value == "general", cid
        assert got[cid].to_json()["scope"] == "general"
    keep = got["R.consensus-keep"].outcome
    assert keep.scope.value == "instances" and "bounded" in keep.evidence.details["missing"]
    cond = [p for name, p in keep.evidence.details["parts"].items() if name.startswith("general proof IF")]
    assert cond and cond[0]["role"] == "optional" and cond[0]["verdict"] == "proved"
    for cid in ("R1.small-gamma", "R.consensus-hold", "R.consensus-keep", "R-C1.Jstar"):
        parts = got[cid].outcome.evidence.details["parts"]
        fz = [p for name, p in parts.items() if name.startswith("falsify")]
        assert fz and all(p["failures"] == 0 and p["verdict"] == "holds" for p in fz)
    bd = got["R1.boundary"].outcome.evidence.details
    assert bd["threshold depends on the dwell time"] and bd["threshold depends on the topologies"]
    # every stored threshold is decided by simulations at 2 % either side: decay inside, growth outside,
    # and the Lipschitz agents' linear part is the limit along the trajectory their run follows
    lins = {row["spec"].rsplit("/", 1)[-1]: row["linearization"] for row in bd["boundaries"]}
    assert lins == {"consensus_resets.toml": "constant", "corollary1_consensus.toml": "constant",
                    "theorem2_consensus.toml": "limit", "corollary2_consensus.toml": "limit"}
    for row in bd["boundaries"]:
        chk = row["checks"]
        assert chk["offset"] <= 0.02 and chk["agree"] and not chk["contradicts"]
        assert chk["inside"]["trend"] == "decay" and chk["outside"]["trend"] == "growth"
    assert bd["sides not established"] == [] and bd["inaccurate"] == 0
    # the candidate "V continuous under keep" is refuted with a witness; U = V - V2 is the continuous one
    v = got["R.V-keep"].outcome
    assert v.evidence.counterexample is not None and v.evidence.details["runs with an upward jump"] > 0
    assert got["R.U-keep"].outcome.evidence.details["parts"]["simulated runs"]["verdict"] == "holds"
    # corollary J*: a budget-60 search found nothing, the stored counterexample satisfies both repaired bounds
    out = got["R-C1.Jstar"].outcome
    fz = out.evidence.details["parts"]["falsify jx_le_jstar_corollary_repaired"]
    assert "budget=60" in fz["method"] and fz["failures"] == 0
    d = out.evidence.details["parts"]["stored counterexample re-run under the repair"]["details"]
    assert d["J_x_final"] > d["paper_J_star_cor_final"]                 # the paper's bound fails there
    assert d["J_x_final"] <= d["repaired_b_final"] <= d["repaired_a_final"]
    # side by side: the refuted conclusion next to its repairs and the boundary
    rows = [r for r in RP.side_by_side(ci_ledger) if r["paper_claim"] == "T1.consensus"]
    assert {r["repair"] for r in rows} >= {"R.consensus-hold", "R.consensus-keep", "R1.small-gamma", "R1.boundary"}
    assert all(r["paper_verdict"] == "refuted" and r["boundary"] for r in rows)


@pytest.mark.thorough
@pytest.mark.parametrize("claim", ["consensus_hold", "consensus_keep", "consensus_small_gamma", "jx_le_jx0_small_gamma",
                                   "jx_le_jstar_corollary_repaired"])
def test_budget_60_falsifier_finds_nothing_against_a_repair(claim):
    res = F.falsify(claim, budget=60, seed=20261214)
    assert not res.refuted, res.counterexample_spec
