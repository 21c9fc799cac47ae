"""Falsification campaigns on Dask distributed (gpc_verify.search.campaign, gpc_verify.claims.parallel).

Case seeds derive from (seed, index), so a campaign's verdicts, counts, worst margin and
counterexample files do not depend on the number of workers. One test starts LocalClusters
(1 and 2 worker processes); the others need no cluster.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import strategies as st

from gpc_verify.cli.main import main
from gpc_verify.core.errors import SpecError
from gpc_verify.search.campaign import CampaignResult, _classify, case_seed, draw_case, evaluate_case, run_campaign
from gpc_verify.search.falsify import FalsifyResult, falsify
from gpc_verify.search.margins import OUTCOMES, Evaluation, outcome_of, search_verdict
from gpc_verify.search.properties import PropertyReport


def test_case_seed_depends_on_seed_and_index_only() -> None:
    seeds = {case_seed(s, i) for s in (0, 1) for i in range(50)}
    assert len(seeds) == 100
    assert case_seed(7, 3) == case_seed(7, 3)


def test_draw_case_is_reproducible_and_varies_with_index() -> None:
    a, b, c = draw_case("v_nonincreasing", 5, 0), draw_case("v_nonincreasing", 5, 0), draw_case("v_nonincreasing", 5, 1)
    assert a.spec_dict() == b.spec_dict()
    assert a.spec_dict() != c.spec_dict()
    # the task record is a pure function of (claim, seed, index)
    assert evaluate_case("v_nonincreasing", 5, 0) == evaluate_case("v_nonincreasing", 5, 0)


def test_bad_campaign_input_names_the_field(tmp_path, capsys) -> None:
    with pytest.raises(SpecError) as ei:
        run_campaign("no_such_claim", 3)
    assert ei.value.field == "claim"
    with pytest.raises(SpecError) as ei:
        run_campaign("v_nonincreasing", 0)
    assert ei.value.field == "--cases"
    assert main(["campaign", "no_such_claim", "--cases", "2"]) == 2
    assert "claim: unknown claim 'no_such_claim'" in capsys.readouterr().err


def test_campaign_one_and_two_workers_identical(tmp_path) -> None:
    """V nonincreasing (eq. (10), proof of Theorem 1) on 6 random switching cases: the same counts,
    worst margin, per-case records and shrunk counterexample files with 1 and with 2 workers."""
    runs = {}
    for k in (1, 2):
        res = run_campaign("v_nonincreasing", 6, seed=11, workers=k, out=tmp_path / f"w{k}", progress=False)
        assert res.workers == k
        runs[k] = res
    one, two = (runs[k].to_json() for k in (1, 2))
    for key in ("seconds", "phase_seconds", "workers", "out"):
        one.pop(key), two.pop(key)
    files = {k: [c.pop("file") for c in d["counterexamples"]] for k, d in ((1, one), (2, two))}
    for d in (one, two):
        for c in d["counterexamples"]:
            c.pop("command")
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)
    assert runs[1].records == runs[2].records
    assert one["cases"] == 6 == one["passed"] + one["failed"] + one["inconclusive"] + one["skipped"]
    # V jumps up when a newly added edge is reset (a finding of the suite), so there are counterexamples
    assert one["failed"] > 0 and one["counterexamples"] and one["worst_margin"] < 0
    texts = {k: [Path(f).read_text() for f in files[k]] for k in (1, 2)}
    assert texts[1] == texts[2] and all("[topology]" in t for t in texts[1])


# --------------------------------------------------------------------------------------
# one verdict word for one body of evidence (campaign and falsify)
# --------------------------------------------------------------------------------------


def _campaign_result(claim: str, records: list[dict]) -> CampaignResult:
    counts = {k: sum(r["outcome"] == k for r in records) for k in OUTCOMES}
    return CampaignResult(claim=claim, cases=len(records), passed=counts["passed"], failed=counts["failed"],
                          inconclusive=counts["inconclusive"], skipped=counts["skipped"], worst_margin=None,
                          counterexamples=[], seed=0, workers=1, seconds=0.0, out=None, tolerance=0.0,
                          records=records)


def _evaluation(kind: str) -> Evaluation:
    """An evaluation of each outcome: passed, failed (margin below -tolerance), undecided, out of scope."""
    return {"passed": Evaluation(0.5, "ok", True, tolerance=1e-6),
            "failed": Evaluation(-0.5, "ok", True, tolerance=1e-6),
            "inconclusive": Evaluation(-0.5, "too_short", False, tolerance=1e-6),
            "skipped": Evaluation(math.nan, "out_of_scope", False, tolerance=1e-6)}[kind]


@pytest.mark.parametrize("kinds, word", [
    (("passed", "passed"), "holds"),
    (("passed", "failed"), "refuted"),
    (("failed", "inconclusive"), "refuted"),
    (("passed", "inconclusive"), "inconclusive"),
    (("skipped",), "inconclusive"),
    (("passed", "skipped"), "holds"),
    ((), "inconclusive"),
])
def test_the_same_counts_give_the_same_word_in_campaign_falsify_and_run_property(kinds: tuple, word: str) -> None:
    evals = [_evaluation(k) for k in kinds]
    records = [{"outcome": _classify(ev), "status": ev.status} for ev in evals]
    assert [r["outcome"] for r in records] == [outcome_of(ev) for ev in evals] == list(kinds)
    counts = {k: list(kinds).count(k) for k in OUTCOMES}
    camp = _campaign_result("consensus", records)
    fals = FalsifyResult("consensus", -0.5, len(kinds), None, 0, "hypothesis.target", counts=counts)
    prop = PropertyReport("consensus", counts["passed"] + counts["failed"], counts["passed"], counts["failed"],
                          math.nan, None, inconclusive=counts["inconclusive"], skipped=counts["skipped"])
    assert camp.verdict == fals.verdict.value == prop.verdict.value == search_verdict(counts).value == word
    assert camp.to_json()["verdict"] == fals.to_json()["verdict"] == word


def test_a_confirmation_run_decides_a_falsify_search_as_it_would_a_campaign() -> None:
    counts = {"passed": 3, "failed": 1, "inconclusive": 0, "skipped": 0}
    assert search_verdict(counts, confirmed=True).value == "refuted"
    # the failure did not survive the re-run at the command line's settings: not a counterexample
    assert search_verdict(counts, confirmed=False).value == "inconclusive"
    assert FalsifyResult("consensus", -0.5, 4, None, 0, "m", counts=counts, confirmed=False).verdict.value == \
        "inconclusive"
    # an undecided search case confirmed as a violation by the longer re-run is a counterexample
    undecided = {"passed": 0, "failed": 0, "inconclusive": 1, "skipped": 0}
    assert FalsifyResult("consensus", -0.5, 1, {}, 0, "m", refuted=True, counts=undecided).verdict.value == "refuted"


@pytest.mark.parametrize("claim, word", [("consensus", "refuted"), ("consensus_small_gamma", "holds")])
def test_campaign_and_falsify_attack_the_same_cases_and_say_the_same_word(claim: str, word: str) -> None:
    """``campaign consensus`` drew from the property counts' generic cases (where consensus under
    resets rarely fails) and said ``holds`` while ``falsify consensus`` refuted it on edge-disjoint
    spanning trees: both now draw from :func:`search_space`. The campaign's case 1, given to
    ``falsify`` as its whole search space, gets the same counts and the same word."""
    seed, index = 3, 1
    case = draw_case(claim, seed, index)
    if claim == "consensus":  # every switch resets every weight: the falsifier's consensus space
        g0, g1 = (set(g) for g in case.graphs[:2])
        assert not g0 & g1 and case.reset == "one"
    record = evaluate_case(claim, seed, index)
    camp = _campaign_result(claim, [record])
    res = falsify(claim, budget=1, seed=0, space=st.just(case), optimizer=False)
    assert res.evaluations == 1
    assert res.counts == {k: int(record["outcome"] == k) for k in OUTCOMES}
    assert camp.verdict == res.verdict.value == word
    assert res.refuted == (word == "refuted")
