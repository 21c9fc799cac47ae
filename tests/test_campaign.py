"""Falsification campaigns on Dask distributed (gpc_verify.campaign, gpc_verify.parallel).

Case seeds derive from (seed, index), so a campaign's verdicts, counts, worst margin and
counterexample files do not depend on the number of workers. One test starts LocalClusters
(1 and 2 worker processes); the others need no cluster.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gpc_verify.campaign import case_seed, draw_case, evaluate_case, run_campaign
from gpc_verify.cli import main
from gpc_verify.errors import SpecError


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
