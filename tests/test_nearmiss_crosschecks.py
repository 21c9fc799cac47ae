"""Near-miss tests of the cross-checks that go into the deciders' evidence.

Each cross-check is fed a disagreeing input through the decider's own helper (no solver is
mocked): its failure must change the verdict (``inconclusive``, with the reason in the
evidence), and an agreeing input must leave the verdict to the claim itself.
"""

from __future__ import annotations

import sympy as sp

from gpc_verify.ledger import Context
from gpc_verify.verdict import Evidence, Outcome, Scope, Verdict, conjoin
from proofs import theorem1 as T1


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
