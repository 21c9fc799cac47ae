"""Assertions shared by the ledger tests: what every outcome of a ledger run must carry."""

from __future__ import annotations

from gpc_verify.core.verdict import Outcome, Verdict


def assert_sound_outcome(oid: str, out: Outcome) -> None:
    """A computed verdict, no crash, a tolerance and a case count behind ``holds``, a
    counterexample behind ``refuted``, and JSON-serializable evidence."""
    assert isinstance(out.verdict, Verdict), oid
    assert "check crashed" not in out.summary, f"{oid}: {out.summary}"
    ev = out.evidence
    if out.verdict == Verdict.HOLDS:
        assert ev.tolerance is not None, f"{oid}: holds without a tolerance"
        assert ev.cases is not None and ev.cases > 0, f"{oid}: holds without a case count"
    if out.verdict == Verdict.REFUTED:
        assert ev.counterexample is not None, f"{oid}: refuted without a counterexample"
    out.to_json()
