"""The findings' severity rule and grouping on hand-built ledger entries, at each boundary.

Each test builds a handful of entries whose expected findings (members, name, severity) are written
out by hand, and changes one thing (a verdict, a role, an origin, an edge) to cross a boundary of
:data:`gpc_verify.report.findings.SEVERITY_RULE`.
"""

from __future__ import annotations

from typing import Any

import pytest

from gpc_verify.report import findings as F

from .test_bookkeeping_graph import entry, hand_graph

LABELS = {"model": "Model", "t": "Theorem T", "u": "Theorem U"}


def found(entries: list[dict[str, Any]]) -> dict[str, tuple[str, list[str]]]:
    """``finding id -> (severity, members)``."""
    return {f["id"]: (f["severity"], f["obligations"]) for f in F.build_findings(entries, LABELS)}


def test_the_hand_graph_makes_three_findings() -> None:
    """S1 (refuted step, proved repair R): slip; C (refuted conclusion; S2 holds, so S1 does not
    explain it): its own finding, conclusion false; K (remark): wrong remark. The suite's R is no finding."""
    assert found(hand_graph()) == {"F-C": ("conclusion-false", ["C"]), "F-S1": ("slip", ["S1"]),
                                   "F-K": ("wrong-remark", ["K"])}
    assert [f["id"] for f in F.build_findings(hand_graph(), LABELS)] == ["F-C", "F-K", "F-S1"]


def test_a_refuted_step_explains_a_conclusion_only_along_flagged_claims() -> None:
    es = hand_graph()
    es[2]["verdict"] = "refuted"        # S2 now fails too: S1 -> S2 -> C is a chain of flagged claims
    assert found(es) == {"F-S1": ("conclusion-false", ["S1", "S2", "C"]), "F-K": ("wrong-remark", ["K"])}
    es[2]["verdict"] = "inconclusive"   # undecided is flagged as well
    assert found(es) == {"F-S1": ("conclusion-false", ["S1", "S2", "C"]), "F-K": ("wrong-remark", ["K"])}
    assert F.build_findings(es, LABELS)[0]["undecided"] == ["S2"]


@pytest.mark.parametrize("k", [1, 3])
def test_a_refuted_step_used_by_k_surviving_claims_is_a_proof_gap(k: int) -> None:
    es = [entry("L", "proved", "lemma"), entry("S", "refuted", depends_on=["L"])]
    es += [entry(f"U{j}", "proved", depends_on=["S"]) for j in range(k)]
    es.append(entry("C", "holds", "conclusion", depends_on=[f"U{j}" for j in range(k)]))
    assert F.used_by_counts(es)["S"] == k
    assert found(es) == {"F-S": ("proof-gap", ["S"])}
    es[-1]["verdict"] = "refuted"       # the conclusion falls on its own (its users hold): its own finding
    assert found(es) == {"F-C": ("conclusion-false", ["C"]), "F-S": ("proof-gap", ["S"])}


def test_slip_needs_a_proved_correction() -> None:
    es = [entry("S", "refuted"), entry("X", "proved", "lemma")]
    assert found(es)["F-S"][0] == "proof-gap"
    es[0]["corrected_by"] = ["X"]
    assert found(es)["F-S"][0] == "slip"
    for v in ("holds", "inconclusive", "refuted"):
        es[1]["verdict"] = v
        assert found(es)["F-S"][0] == "proof-gap", v


def test_a_correction_of_the_suite_counts_when_proved() -> None:
    es = [entry("S", "refuted", corrected_by=["X"]), entry("X", "proved", "repair", origin="suite")]
    assert found(es) == {"F-S": ("slip", ["S"])}


def test_slip_by_repair_needs_a_proved_repair_and_a_claim_that_is_not_a_remark() -> None:
    es = [entry("S", "refuted"), entry("R", "proved", "repair", origin="suite", repairs=["S"])]
    assert found(es)["F-S"][0] == "slip"
    es[1]["verdict"] = "holds"          # numeric evidence is not a proof that the correction is right
    assert found(es)["F-S"][0] == "proof-gap"
    es[1]["verdict"] = "proved"
    es[0]["role"] = "remark"            # a remark's repair is a restatement, not a correction
    assert found(es)["F-S"][0] == "wrong-remark"
    es[0]["corrected_by"] = ["R"]       # a stated correction counts for a remark too
    assert found(es)["F-S"][0] == "slip"


def test_slip_needs_every_flagged_member_corrected() -> None:
    es = [entry("S", "refuted", corrected_by=["X"]), entry("T", "refuted", depends_on=["S"]),
          entry("X", "proved", "lemma")]
    assert found(es) == {"F-S": ("proof-gap", ["S", "T"])}
    es[1]["corrected_by"] = ["X"]
    assert found(es) == {"F-S": ("slip", ["S", "T"])}


def test_a_corrected_conclusion_is_still_false() -> None:
    es = [entry("C", "refuted", "conclusion", corrected_by=["X"]), entry("X", "proved", "lemma")]
    assert found(es) == {"F-C": ("conclusion-false", ["C"])}


def test_wrong_remark_needs_every_member_a_remark() -> None:
    es = [entry("K", "refuted", "remark"), entry("K2", "refuted", "step", depends_on=["K"])]
    assert found(es) == {"F-K": ("proof-gap", ["K", "K2"])}
    es[1]["role"] = "remark"
    assert found(es) == {"F-K": ("wrong-remark", ["K", "K2"])}


def test_suite_claims_are_never_findings() -> None:
    es = [entry("S", "refuted", origin="suite"), entry("R", "refuted", "repair", origin="suite", repairs=["P"]),
          entry("P", "proved")]
    assert found(es) == {}
    assert [(x["id"], x["kind"], x["about"]) for x in F.audit_limits(es, LABELS)] == [
        ("S", "suite check, refuted", []), ("R", F.CANDIDATE_REFUTED, ["P"])]
    with pytest.raises(ValueError, match="needs a flagged claim of the paper"):
        F.severity(es, ["S", "R"])
    es[0]["origin"] = "paper"           # the near miss: the same claim, the paper's
    assert found(es) == {"F-S": ("proof-gap", ["S"])}
    assert [x["id"] for x in F.audit_limits(es, LABELS)] == ["R"]


def test_a_suite_claim_does_not_carry_a_chain_between_paper_claims() -> None:
    es = [entry("S", "refuted"), entry("M", "refuted", origin="suite", depends_on=["S"]),
          entry("C", "refuted", "conclusion", depends_on=["M"])]
    assert found(es) == {"F-C": ("conclusion-false", ["C"]), "F-S": ("proof-gap", ["S"])}
    es[1]["origin"] = "paper"
    assert found(es) == {"F-S": ("conclusion-false", ["S", "M", "C"])}


def test_a_refuted_candidate_repair_is_shown_beside_its_finding() -> None:
    es = [entry("S", "refuted"), entry("R", "refuted", "repair", origin="suite", repairs=["S"])]
    (f,) = F.build_findings(es, LABELS)
    assert f["repair"] is None
    assert [(c["id"], c["status"], c["repairs"]) for c in f["candidates_refuted"]] == [("R", F.CANDIDATE_REFUTED,
                                                                                         ["S"])]
    es[1]["verdict"] = "holds"
    (f,) = F.build_findings(es, LABELS)
    assert f["candidates_refuted"] == [] and (f["repair"]["id"], f["repair"]["kind"]) == ("R", "repair")


def test_a_part_joins_the_finding_of_its_flagged_whole() -> None:
    es = [entry("W", "refuted", "conclusion"), entry("P", "refuted", "conclusion", part_of="W")]
    assert found(es) == {"F-W": ("conclusion-false", ["W", "P"])}
    es[0]["verdict"] = "holds"          # the whole survives: the part is a finding of its own
    assert found(es) == {"F-P": ("conclusion-false", ["P"])}


def test_a_part_with_a_flagged_whole_of_another_theorem_joins_it() -> None:
    es = [entry("W", "refuted", "step", theorem="u"), entry("P", "refuted", "remark", part_of="W")]
    assert found(es) == {"F-W": ("proof-gap", ["W", "P"])}


def test_a_merged_finding_is_named_after_its_most_decisive_member() -> None:
    # an undecided whole with a refuted part: named after the part, the part of the sentence that is false
    es = [entry("W", "inconclusive", "conclusion"), entry("P", "refuted", "conclusion", part_of="W")]
    ((fid, (sev, members)),) = found(es).items()
    assert (fid, sev, members) == ("F-P", "conclusion-false", ["W", "P"])
    # both refuted: the whole before its part
    es[0]["verdict"] = "refuted"
    assert list(found(es)) == ["F-W"]
    # both undecided: the whole again
    es[0]["verdict"] = es[1]["verdict"] = "inconclusive"
    assert list(found(es)) == ["F-W"]
    # the part listed first in the ledger, both refuted: still the whole
    es = [entry("P", "refuted", "conclusion", part_of="W"), entry("W", "refuted", "conclusion")]
    assert list(found(es)) == ["F-W"]


def test_remarks_resting_on_the_same_claims_make_one_finding() -> None:
    es = [entry("L", "proved", "lemma"), entry("K1", "inconclusive", "remark", depends_on=["L"]),
          entry("K2", "refuted", "remark", depends_on=["L"])]
    assert found(es) == {"F-K2": ("wrong-remark", ["K1", "K2"])}
    es[2]["theorem"] = "u"              # another theorem's remark: two findings
    assert found(es) == {"F-K1": ("wrong-remark", ["K1"]), "F-K2": ("wrong-remark", ["K2"])}
    es[2]["theorem"] = "t"
    es[2]["depends_on"] = []            # resting on other claims: two findings
    assert set(found(es)) == {"F-K1", "F-K2"}
    es[2]["depends_on"] = ["L"]
    es[1]["role"] = "step"              # not a remark: two findings
    assert set(found(es)) == {"F-K1", "F-K2"}


def test_findings_are_ordered_by_severity_then_conclusions_then_ledger_order() -> None:
    es = [entry("K", "refuted", "remark"), entry("S", "refuted"), entry("C", "refuted", "conclusion"),
          entry("X", "refuted", corrected_by=["P"]), entry("P", "proved", "lemma")]
    assert [f["id"] for f in F.build_findings(es, LABELS)] == ["F-C", "F-S", "F-K", "F-X"]
    assert [f["severity"] for f in F.build_findings(es, LABELS)] == list(F.SEVERITIES)


def test_the_counterexample_shown_is_a_refuted_members_never_an_undecided_ones() -> None:
    """A finding's counterexample line comes from a refuted member with a counterexample, else
    from a refuted member (its summary), and only when none is refuted from the root; an undecided
    member's counterexample is never shown."""
    es = [entry("S1", "inconclusive"), entry("S2", "refuted", depends_on=["S1"]),
          entry("C", "inconclusive", "conclusion", depends_on=["S2"])]

    def shown() -> tuple[str, str]:
        (f,) = F.build_findings(es, LABELS)
        assert f["obligations"] == ["S1", "S2", "C"]
        return f["counterexample_of"], f["counterexample"]

    assert shown() == ("S2", "S2: refuted")                   # no counterexample anywhere
    es[0]["evidence"] = {"counterexample": {"y": 2}}          # the undecided root has one
    assert shown()[0] == "S2"
    es[1]["evidence"] = {"counterexample": {"x": 1}}          # the refuted member has one too
    assert shown()[0] == "S2"
    es[0]["verdict"] = "refuted"                              # the root refuted too, without one:
    es[0]["evidence"] = {}                                    # the member with the counterexample
    assert shown()[0] == "S2"
    es[1]["evidence"] = {}                                    # neither has one: the first refuted
    assert shown()[0] == "S1"
    es[0]["verdict"] = es[1]["verdict"] = "inconclusive"      # nothing refuted: the root
    assert shown()[0] == "S1"


def test_one_line_keeps_220_characters_and_cuts_longer_texts_to_220() -> None:
    from gpc_verify.report.findings import _one_line

    assert _one_line("a" * 220) == "a" * 220
    assert _one_line("  a\n b  ") == "a b"
    cut = _one_line("b" * 221)
    assert cut == "b" * 219 + "…" and len(cut) == 220
