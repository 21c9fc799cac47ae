"""Near-miss tests of the cross-checks that go into the deciders' evidence.

Each cross-check is fed a disagreeing input through the decider's own helper (no solver is
mocked): its failure must change the verdict (``inconclusive``, with the reason in the
evidence), and an agreeing input must leave the verdict to the claim itself.
"""

from __future__ import annotations

import pytest
import sympy as sp

from gpc_verify.claims.ledger import Context
from gpc_verify.core import tolerances as TOL
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict, conjoin
from gpc_verify.proofs.xi import theorem1 as T1


def _jstar_rows() -> tuple[sp.Expr, sp.Symbol, list[dict]]:
    """The integrator pair's table of J*(gamma) and its closed form, as T1.gamma.Jstar builds them."""
    g = sp.Symbol("gamma", positive=True)
    r_g = sp.sqrt(2 / g)
    J_g = r_g * 2 + g * (sp.sqrt(1 + 2 * r_g) - 1) / 2
    rows = [T1._pair_Jstar(Context(profile="ci"), sp.Integer(v)) for v in (2, 8)]
    return J_g, g, rows


def test_jstar_table_cross_check_flags_a_disagreeing_row() -> None:
    J_g, g, rows = _jstar_rows()
    assert T1.jstar_table_disagreements(J_g, g, rows) == []
    # one row off by a rational 1/1000: the closed form no longer agrees at that gamma only
    bad = [dict(rows[0]), {**rows[1], "J*": rows[1]["J*"] + sp.Rational(1, 1000)}]
    assert T1.jstar_table_disagreements(J_g, g, bad) == ["8"]


def test_jstar_verdict_is_decided_by_the_cross_checks() -> None:
    assert T1.jstar_verdict(True, True, True) == (Verdict.REFUTED, "")
    assert T1.jstar_verdict(True, True, False) == (Verdict.HOLDS, "")
    v, why = T1.jstar_verdict(True, False, True)
    assert v == Verdict.INCONCLUSIVE and "closed form" in why
    v, why = T1.jstar_verdict(False, True, True)
    assert v == Verdict.INCONCLUSIVE and "numeric integral" in why


def test_jstar_decider_states_the_agreement_it_rests_on() -> None:
    out = T1.check_gamma_Jstar(Context(profile="ci"))
    d = out.evidence.details
    assert out.verdict == Verdict.REFUTED
    assert d["agrees with the table"] is True and d["closed form disagrees at gamma"] == []
    assert "inconclusive because" not in d and out.evidence.counterexample is not None


def _o(v: Verdict) -> Outcome:
    return Outcome(v, Evidence(method="m", cases=1, failures=int(v == Verdict.REFUTED), tolerance=0.0),
                   v.value, scope=Scope.INSTANCES, instances=["one"])


def test_a_refuted_cross_check_of_a_proved_part_makes_the_conjunction_inconclusive() -> None:
    parts = {"general": _o(Verdict.PROVED), "instances": _o(Verdict.REFUTED)}
    assert conjoin(parts, "m", cross_checks=("instances",)).verdict == Verdict.INCONCLUSIVE
    # near miss: the same cross-check agreeing leaves the proof
    parts["instances"] = _o(Verdict.PROVED)
    assert conjoin(parts, "m", cross_checks=("instances",)).verdict == Verdict.PROVED
    # and an optional part is reported only: refuted, it changes nothing
    parts["instances"] = _o(Verdict.REFUTED)
    assert conjoin(parts, "m", optional=("instances",)).verdict == Verdict.PROVED


def _ctx_with_row(gamma: int, **change: object) -> Context:
    """A ledger context whose cached integrator-pair row at ``gamma`` is altered by ``change``."""
    ctx = Context(profile="ci")
    row = dict(T1._pair_Jstar(ctx, sp.Integer(gamma)))
    row.update(change)
    ctx.cached(f"pairJ.{gamma}", lambda: row)
    return ctx


def test_jstar_decider_is_inconclusive_when_the_table_disagrees_with_the_closed_form() -> None:
    ctx = _ctx_with_row(8, **{"J*": T1._pair_Jstar(Context(profile="ci"), sp.Integer(8))["J*"] + 1})
    out = T1.check_gamma_Jstar(ctx)
    assert out.verdict == Verdict.INCONCLUSIVE and out.evidence.counterexample is None
    d = out.evidence.details
    assert d["agrees with the table"] is False and d["closed form disagrees at gamma"] == ["8"]
    assert "closed form" in d["inconclusive because"] and "closed form" in out.summary


def test_jstar_decider_is_inconclusive_when_the_exact_trajectory_fails_its_checks() -> None:
    row = T1._pair_Jstar(Context(profile="ci"), sp.Integer(2))
    ctx = _ctx_with_row(2, checks={**row["checks"], next(iter(row["checks"])): False})
    out = T1.check_gamma_Jstar(ctx)
    assert out.verdict == Verdict.INCONCLUSIVE and "numeric integral" in out.evidence.details["inconclusive because"]


def test_gamma_exists_witness_decides_only_when_its_checks_pass() -> None:
    assert T1.check_gamma_exists(Context(profile="ci")).verdict == Verdict.PROVED
    row = T1._pair_Jstar(Context(profile="ci"), sp.Integer(8))
    bad_checks = _ctx_with_row(8, checks={**row["checks"], next(iter(row["checks"])): False})
    out = T1.check_gamma_exists(bad_checks)
    assert out.verdict == Verdict.INCONCLUSIVE and "fails its checks" in out.evidence.details["inconclusive because"]
    # a witness whose J* does not decrease proves nothing, and one instance refutes no existence claim
    no_decrease = _ctx_with_row(8, **{"J*": row["J*"] + 10})
    out = T1.check_gamma_exists(no_decrease)
    assert out.verdict == Verdict.INCONCLUSIVE and "does not decrease" in out.evidence.details["inconclusive because"]


def test_k_w_relation_row_flips_at_the_propagated_rounding_bound() -> None:
    from gpc_verify.report.reproduce import CONTRADICTED, REPRODUCED, _kw_relation_row

    # K_u = 0.5 printed to 0.1 (h = 0.05): |K_u^T K_u - K_w| may reach 0.05 + 0.0025 + 0.005 = 0.0575
    inside = _kw_relation_row("E", {"K_u": [[0.5]], "K_w": [[0.29]]})
    outside = _kw_relation_row("E", {"K_u": [[0.5]], "K_w": [[0.31]]})
    assert inside.verdict == REPRODUCED and outside.verdict == CONTRADICTED
    assert "largest excess over the rounding bound: -0.0175" in inside.note
    assert "largest excess over the rounding bound: 0.0025" in outside.note


def _eq20_sides(acc_rel: float | None, diff_rel: float) -> dict:
    rhs = 100.0
    return {"lhs_sum_gamma_minus_w0": rhs - diff_rel * rhs, "rhs_sum_int_wdot_from_weights": rhs,
            "rhs_2N_int_xLKx_from_Jstar_xt": None if acc_rel is None else rhs * (1 + acc_rel),
            "RBB^TR == K_w": acc_rel is not None, "difference_rhs_minus_lhs": diff_rel * rhs}


def test_eq20_cross_check_and_tolerance_flip_the_run_record() -> None:
    cc, tol = TOL.EQ20_CROSS_CHECK_RTOL, TOL.EQ20_TOL
    assert T1.eq20_record(_eq20_sides(cc / 2, 0.0), 1e-6)[0] == "ok"
    status, bad, nums = T1.eq20_record(_eq20_sides(2 * cc, 0.0), 1e-6)
    assert status == "inaccurate" and not bad and "disagree" in nums["reason"]
    # no accumulator (R B B^T R != K_w): nothing to cross-check
    assert T1.eq20_record(_eq20_sides(None, 0.0), 1e-6)[0] == "ok"
    # (20) itself: half the tolerance holds, twice it is a violation
    assert T1.eq20_record(_eq20_sides(0.0, tol / 2), 1e-6)[1] is False
    assert T1.eq20_record(_eq20_sides(0.0, 2 * tol), 1e-6)[1] is True


def test_a_run_whose_cross_check_fails_leaves_a_holding_verdict_inconclusive() -> None:
    from types import SimpleNamespace

    from gpc_verify.proofs.xi import _trajectory as TR

    design = SimpleNamespace(method="theorem1", gamma=1.0, epsilon=None, ok=True)
    runs = [{"path": f"run{i}", "case": None, "toml": "", "command": None, "design": design} for i in range(3)]

    def fn_of(records: dict) -> object:
        return lambda run: records[run["path"]]

    ok = ("ok", False, {"neg_rel": 0.0})
    holds = TR.multi_run_outcome(runs, fn_of({"run0": ok, "run1": ok, "run2": ok}), 1e-6, "m", "w")
    assert holds.verdict == Verdict.HOLDS
    inacc = T1.eq20_record(_eq20_sides(1e-3, 0.0), 1e-6)
    out = TR.multi_run_outcome(runs, fn_of({"run0": ok, "run1": inacc, "run2": ok}), 1e-6, "m", "w")
    assert out.verdict == Verdict.INCONCLUSIVE and out.evidence.cases == 2
    assert out.evidence.details["n_inaccurate"] == 1 and "failed their cross-check" in out.summary
    # a skipped run (outside the hypotheses) does not
    skip = ("skip", False, {"reason": "not converged"})
    assert TR.multi_run_outcome(runs, fn_of({"run0": ok, "run1": skip, "run2": ok}), 1e-6, "m", "w").verdict \
        == Verdict.HOLDS
    # a violation still refutes
    bad = ("ok", True, {"neg_rel": -1.0})
    assert TR.multi_run_outcome(runs, fn_of({"run0": bad, "run1": inacc, "run2": ok}), 1e-6, "m", "w").verdict \
        == Verdict.REFUTED


def test_riccati_solver_agreement_is_decisive_for_the_design() -> None:
    import numpy as np

    from gpc_verify.core.tolerances import CARE_AGREE_RTOL
    from gpc_verify.design.methods import design_theorem1, solver_agreement_checks

    R = np.array([[2.0, 0.5], [0.5, 1.0]])          # max|R| = 2: differences relative to 2
    for factor, ok in ((0.5, True), (2.0, False)):
        off = R.copy()
        off[0, 0] += factor * CARE_AGREE_RTOL * 2.0
        diffs, checks = solver_agreement_checks(R, off, R)
        assert diffs["control_vs_scipy"] == pytest.approx(factor * CARE_AGREE_RTOL, rel=1e-6)
        assert [c.passed for c in checks] == [ok, True]
    # a missing ordered-Schur solution is a failed cross-check
    _, checks = solver_agreement_checks(R, R, None)
    assert [c.passed for c in checks] == [True, False]
    # the checks are the design's: it is ok only when every one passes
    D = design_theorem1(np.array([[1.0]]), np.array([[1.0]]), np.array([[0.05]]), 5.0)
    names = [c.name for c in D.checks if c.name.startswith("Riccati solvers agree")]
    assert len(names) == 2 and D.ok


def _stored_certificate(R: str | None = None) -> object:
    """consensus_resets' stored certificate as a proved Certificate, optionally with another R."""
    import json
    from pathlib import Path
    from types import SimpleNamespace

    import gpc_verify

    path = Path(gpc_verify.__file__).resolve().parent / "counterexamples" / "consensus_resets.cert.json"
    doc = json.loads(path.read_text())
    if R is not None:
        doc["variables"]["R"] = [[R]]
    return SimpleNamespace(outcome=SimpleNamespace(verdict=Verdict.PROVED), reason="", to_json=lambda: doc)


def test_certificate_rows_need_the_exact_recheck() -> None:
    from gpc_verify.proofs.xi._certs import certify_rows

    def run(good: object, other: object, need: list[str]) -> Outcome:
        return certify_rows(Context(profile="ci"), [("a", lambda: good), ("b", lambda: other)], need, "claim")

    ok, bad = _stored_certificate(), _stored_certificate("-1")
    assert run(ok, ok, ["a", "b"]).verdict == Verdict.PROVED
    out = run(ok, bad, ["a", "b"])
    assert out.verdict == Verdict.INCONCLUSIVE
    rows = {r["row"]: r for r in out.evidence.details["rows"]}
    assert rows["a"]["exact_recheck"] == "proved" and rows["b"]["exact_recheck"] != "proved"
    # an optional row's failed re-check is reported only
    opt = run(ok, bad, ["a"])
    assert opt.verdict == Verdict.PROVED and "b (optional, does not affect the verdict)" in opt.summary


def _boundary_result(**kw: object) -> object:
    from types import SimpleNamespace

    base = dict(threshold=4.4, side="below", radius_tolerance=1e-5, radius_at_threshold=1.0 + 5e-6,
                radius_in_spec=1.2, x0_dependent=False, checks={"agree": True, "contradicts": False})
    base.update(kw)
    return SimpleNamespace(**base)


def test_boundary_status_needs_the_radius_and_the_side_checks() -> None:
    from gpc_verify.proofs.xi.repairs import boundary_status

    assert boundary_status(_boundary_result()) == "ok"
    # the radius at the threshold: within the bracket's spread, or not
    assert boundary_status(_boundary_result(radius_at_threshold=1.0 + 2e-5)) == "failed"
    assert boundary_status(_boundary_result(radius_at_threshold=1.0 - 5e-6)) == "ok"
    # the stored spec must be a counterexample (radius > 1)
    assert boundary_status(_boundary_result(radius_in_spec=1.0)) == "failed"
    assert boundary_status(_boundary_result(threshold=None)) == "failed"
    # side checks: contradicting refutes, not establishing leaves it undecided
    assert boundary_status(_boundary_result(checks={"agree": False, "contradicts": True})) == "failed"
    assert boundary_status(_boundary_result(checks={"agree": False, "contradicts": False})) == "undecided"
    assert boundary_status(_boundary_result(x0_dependent=True)) == "undecided"
