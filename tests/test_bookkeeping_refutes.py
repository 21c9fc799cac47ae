"""``refutes = [...]`` of a spec decided on one run: the verdict of each named claim at the boundary
of the falsifier's tolerance, and the paper claims it names (those of the spec's method first).

The margin of the ``consensus`` property is replaced, at the falsifier's registration level, by a
margin that returns the value each case needs; the spec and its design are real.
"""

from __future__ import annotations

import math
import tomllib
from typing import Any

import pytest

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.spec import parse_spec
from gpc_verify.run.pipeline import SpecRun
from gpc_verify.search import margins as FM
from gpc_verify.search import refutes as RF

from .test_check import SMALL_GAMMA

TOL = 0.25


def _spec(refutes: list[str]) -> Any:
    doc = tomllib.loads(SMALL_GAMMA)
    doc["refutes"] = refutes
    return parse_spec(doc, "toy.toml")


@pytest.fixture(scope="module")
def design() -> Any:
    spec = _spec([])
    return SpecRun(str(spec.source), "", spec).design


def _decide(monkeypatch: pytest.MonkeyPatch, design: Any, margin: float, conclusive: bool) -> dict[str, Any]:
    old = FM._MARGINS["consensus"]
    def fixed(case: Any, design: Any, sim: Any) -> tuple[float, bool, dict[str, Any]]:
        return margin, conclusive, {}
    monkeypatch.setitem(FM._MARGINS, "consensus", FM._MarginDef(TOL, old.methods, fixed, old.linear_only,
                                                             old.needs_pair_weights, old.scope))
    (rec,) = RF.decide_refutations(_spec(["consensus"]), design, None)
    return rec


@pytest.mark.parametrize("margin, conclusive, verdict", [
    (-2 * TOL, True, RF.REFUTED),
    (-TOL * 1.001, True, RF.REFUTED),
    (-TOL, True, RF.NOT_REFUTED),          # on the tolerance: not a violation
    (0.0, True, RF.NOT_REFUTED),
    (1.0, True, RF.NOT_REFUTED),
    (-2 * TOL, False, RF.UNDECIDED),       # a negative margin of an inconclusive run is no counterexample
    (1.0, False, RF.UNDECIDED),
    (math.nan, True, RF.UNDECIDED),
])
def test_each_named_claim_is_decided_at_the_tolerance(monkeypatch: pytest.MonkeyPatch, design: Any, margin: float,
                                                      conclusive: bool, verdict: str) -> None:
    rec = _decide(monkeypatch, design, margin, conclusive)
    assert rec["verdict"] == verdict
    assert rec["tolerance"] == TOL
    assert rec["margin"] == (None if math.isnan(margin) else margin)
    assert rec["claim"] == "consensus" and rec["location"] == FM.CLAIMS["consensus"].location
    assert rec["paper_claims"] == ["T1.consensus", "T2.consensus", "C1.statement", "C2.statement"]


def test_no_refutes_is_no_record_and_an_unknown_claim_is_refused(monkeypatch: pytest.MonkeyPatch,
                                                                  design: Any) -> None:
    assert RF.decide_refutations(_spec([]), design, None) == []
    assert _decide(monkeypatch, design, 1.0, True)["verdict"] == RF.NOT_REFUTED
    with pytest.raises(SpecError, match=r"unknown claim 'no_such_claim'") as exc:
        RF.decide_refutations(_spec(["consensus", "no_such_claim"]), design, None)
    assert exc.value.field == "refutes[1]"


@pytest.mark.parametrize("method, expected", [
    ("theorem1", ["T1.consensus", "T2.consensus", "C1.statement", "C2.statement"]),
    ("theorem2", ["T2.consensus", "T1.consensus", "C1.statement", "C2.statement"]),
    ("corollary1", ["C1.statement", "T1.consensus", "T2.consensus", "C2.statement"]),
    ("corollary2", ["C2.statement", "T1.consensus", "T2.consensus", "C1.statement"]),
    ("given", ["T1.consensus", "T2.consensus", "C1.statement", "C2.statement"]),
])
def test_the_claims_of_the_specs_method_come_first(method: str, expected: list[str]) -> None:
    assert RF._paper_claims("consensus", method) == expected
    assert RF._paper_claims("no_such_property", method) == []
