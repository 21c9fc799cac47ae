"""``check`` states the verdicts of the suite statements it rests consensus on (``R.consensus-hold``,
``R1.small-gamma``) from the ledger at run time: a repair that the ledger does not prove never makes
a system's consensus "guaranteed".

The ledger's decider of the statement is replaced, at the ledger's registration level, by one that
returns another verdict; no solver is replaced.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterator
from typing import Any

import pytest

from gpc_verify.claims import ledger
from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict
from gpc_verify.inputs.spec import parse_spec
from gpc_verify.report import check_result as CR
from gpc_verify.report import check_statements as CS
from gpc_verify.report import system_check as C

from .test_check import SMALL_GAMMA, _resets_doc


@pytest.fixture
def fresh(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, CS.StatementVerdict]]:
    """An empty per-process cache of statement verdicts for the test (the session's is kept), with
    the decider modules imported (so that a decider replaced by the test stays replaced)."""
    ledger.load_obligations()
    cache: dict[str, CS.StatementVerdict] = {}
    monkeypatch.setattr(CS, "_STATEMENTS", cache)
    yield cache


def _decider(verdict: Verdict, scope: Scope | None) -> Any:
    def check(ctx: ledger.Context) -> Outcome:
        return Outcome(verdict, Evidence(method="replaced decider", cases=3), f"replaced: {verdict.value}", scope=scope)
    return check


def _hold() -> Any:
    return parse_spec(_resets_doc(protocol__reset="hold"), "hold.toml")


def _small() -> Any:
    return parse_spec(tomllib.loads(SMALL_GAMMA), "small_gamma.toml")


@pytest.mark.parametrize("verdict, scope, label", [
    (Verdict.REFUTED, Scope.INSTANCES, "refuted"),
    (Verdict.INCONCLUSIVE, None, "inconclusive"),
    (Verdict.HOLDS, Scope.INSTANCES, "holds"),
    (Verdict.PROVED, Scope.INSTANCES, "proved on 3 instances"),
])
def test_an_unproved_hold_repair_never_guarantees_consensus(monkeypatch: pytest.MonkeyPatch, fresh: dict[str, Any],
                                                            verdict: Verdict, scope: Scope | None, label: str) -> None:
    monkeypatch.setitem(ledger._DECIDERS, "R.consensus-hold", _decider(verdict, scope))
    cons = C.check_spec(_hold(), simulate=False).guarantee("consensus")
    assert cons.status == CR.NOT_GUARANTEED
    assert f"R.consensus-hold would cover it, but the suite's ledger decides it {label}, not proved" in cons.basis
    assert cons.headline == f"R.consensus-hold is {label}, not proved"
    assert cons.evidence["ledger verdict of R.consensus-hold"] == f"{label} (decided on this run)"
    assert fresh["R.consensus-hold"].verdict == verdict.value


def test_a_general_proof_from_the_ledger_guarantees_consensus(monkeypatch: pytest.MonkeyPatch,
                                                              fresh: dict[str, Any]) -> None:
    """The near miss of the test above: the same replaced decider, proving in general."""
    monkeypatch.setitem(ledger._DECIDERS, "R.consensus-hold", _decider(Verdict.PROVED, Scope.GENERAL))
    res = C.check_spec(_hold(), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == CR.GUARANTEED
    assert "the suite's ledger decides it proved (decided on this run; re-decide: gpc-verify ledger --id " \
           "R.consensus-hold)" in cons.basis
    assert res.exit_code == 0
    assert set(fresh) == {"R.consensus-hold"}    # the small-gamma statement was not needed


def test_an_unproved_small_gamma_repair_never_guarantees_consensus(monkeypatch: pytest.MonkeyPatch,
                                                                   fresh: dict[str, Any]) -> None:
    monkeypatch.setitem(ledger._DECIDERS, "R1.small-gamma", _decider(Verdict.REFUTED, Scope.INSTANCES))
    res = C.check_spec(_small(), simulate=False)
    cons = res.guarantee("consensus")
    assert cons.status == CR.NOT_GUARANTEED and res.exit_code == 1
    assert "R1.small-gamma would cover it, but the suite's ledger decides it refuted" in cons.basis
    assert "R1.small-gamma needs gamma <=" not in cons.basis     # the system meets the condition
    monkeypatch.setitem(ledger._DECIDERS, "R1.small-gamma", _decider(Verdict.PROVED, Scope.GENERAL))
    CS.forget_statement_verdicts()
    assert C.check_spec(_small(), simulate=False).guarantee("consensus").status == CR.GUARANTEED


def test_the_verdict_is_decided_once_per_process(monkeypatch: pytest.MonkeyPatch, fresh: dict[str, Any]) -> None:
    calls: list[int] = []
    proved = _decider(Verdict.PROVED, Scope.GENERAL)

    def counted(ctx: ledger.Context) -> Outcome:
        calls.append(1)
        return proved(ctx)
    monkeypatch.setitem(ledger._DECIDERS, "R.consensus-hold", counted)
    for _ in range(2):
        assert C.check_spec(_hold(), simulate=False).guarantee("consensus").status == CR.GUARANTEED
    assert len(calls) == 1


def test_a_crashing_decider_is_inconclusive_and_covers_nothing(monkeypatch: pytest.MonkeyPatch,
                                                              fresh: dict[str, Any]) -> None:
    def crash(ctx: ledger.Context) -> Outcome:
        raise RuntimeError("boom")
    monkeypatch.setitem(ledger._DECIDERS, "R.consensus-hold", crash)
    cons = C.check_spec(_hold(), simulate=False).guarantee("consensus")
    assert cons.status == CR.NOT_GUARANTEED and "decides it inconclusive" in cons.basis


def test_the_report_ledger_run_is_reused(monkeypatch: pytest.MonkeyPatch, fresh: dict[str, Any]) -> None:
    """Verdicts taken from a ledger run of the process (the report's) are not decided again."""
    def never(ctx: ledger.Context) -> Outcome:
        raise AssertionError("decided again")
    monkeypatch.setitem(ledger._DECIDERS, "R.consensus-hold", never)
    CS.remember_ledger([{"id": "R.consensus-hold", "verdict": "refuted", "scope": "instances", "summary": "cex"},
                       {"id": "T1.eq12", "verdict": "proved", "scope": "general"}])
    assert set(fresh) == {"R.consensus-hold"}
    cons = C.check_spec(_hold(), simulate=False).guarantee("consensus")
    assert cons.status == CR.NOT_GUARANTEED
    assert "decides it refuted, not proved in general (the report's ledger run: cex" in cons.basis
    CS.remember_ledger([{"id": "R.consensus-hold", "verdict": "proved", "scope": "instances"}])
    assert C.check_spec(_hold(), simulate=False).guarantee("consensus").status == CR.NOT_GUARANTEED
    CS.remember_ledger([{"id": "R.consensus-hold", "verdict": "proved", "scope": "general"}])
    assert C.check_spec(_hold(), simulate=False).guarantee("consensus").status == CR.GUARANTEED


def test_the_real_ledger_proves_the_hold_repair(fresh: dict[str, Any]) -> None:
    """With the suite's own decider: proved in general, so the hold variant is guaranteed."""
    sv = CS.statement_verdict("R.consensus-hold")
    assert (sv.verdict, sv.scope, sv.proved) == ("proved", "general", True)
    assert C.check_spec(_hold(), simulate=False).guarantee("consensus").status == CR.GUARANTEED
