"""The ledger-backed statements ``gpc-verify check`` rests its consensus guarantees on.

``R.consensus-hold`` (reset ``hold``, Theorem 1's Riccati inequality, any gamma) and
``R1.small-gamma`` (reset ``one`` or ``keep``, ``gamma <= 2 min_sigma lambda_2(L_sigma,0)``) are the
suite's repairs of the refuted consensus conclusions of Xi et al. (Theorems 1-2): a system is
``guaranteed`` only by a statement the ledger proves in general. :func:`statement_verdict` decides
each once per process through the ledger's public API, or takes the verdict of a ledger run of the
same process (:func:`remember_ledger`, the report's run).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class StatementVerdict:
    """The ledger's verdict of one suite statement that ``check`` rests a guarantee on.

    ``proved`` is true only for a general proof (symbolic in everything the statement
    quantifies over): a statement proved on instances, or one that holds numerically, covers no
    user's system. ``source`` says where the verdict comes from (this process's ledger run, or
    the report's ledger).
    """

    id: str
    verdict: str
    scope: str | None
    label: str
    summary: str
    source: str

    @property
    def proved(self) -> bool:
        return self.verdict == "proved" and self.scope == "general"


_STATEMENTS: dict[str, StatementVerdict] = {}
"""Verdicts of the statements ``check`` rests on, decided once per process (:func:`statement_verdict`)."""


def statement_verdict(claim_id: str) -> StatementVerdict:
    """The ledger's verdict of the suite statement ``claim_id`` (``R.consensus-hold``,
    ``R1.small-gamma``), decided at run time through the ledger's public API (its decider, run by
    :func:`gpc_verify.claims.ledger.run_obligation` with the ci profile) once per process, or taken from a
    ledger run of the same process (:func:`remember_ledger`). A statement the registry in use
    does not have is ``inconclusive``: it covers nothing.
    """
    if claim_id not in _STATEMENTS:
        from gpc_verify.claims.ledger import Context, load_obligations, run_obligation

        obs = [ob for ob in load_obligations() if ob.id == claim_id]
        if not obs:
            _STATEMENTS[claim_id] = StatementVerdict(claim_id, "inconclusive", None, "inconclusive",
                                                     "not a claim of the paper file in use", "registry")
        else:
            out = run_obligation(obs[0], Context()).outcome
            scope = out.resolved_scope()
            _STATEMENTS[claim_id] = StatementVerdict(claim_id, out.verdict.value,
                                                     None if scope is None else scope.value, out.label(),
                                                     out.summary, "decided on this run")
    return _STATEMENTS[claim_id]


def remember_ledger(entries: list[dict[str, Any]], source: str = "the report's ledger run") -> None:
    """Take the verdicts of the statements ``check`` rests on from ledger entries
    (``ObligationResult.to_json()``) of this process's run, instead of deciding them again."""
    for e in entries:
        if e.get("id") in ("R.consensus-hold", "R1.small-gamma") and isinstance(e.get("verdict"), str):
            scope = e.get("scope")
            label = e["verdict"]
            if e["verdict"] == "proved" and scope != "general":
                label = "proved on instances"
            _STATEMENTS[e["id"]] = StatementVerdict(e["id"], e["verdict"], scope, label, str(e.get("summary", "")),
                                                    source)


def forget_statement_verdicts() -> None:
    """Drop the verdicts :func:`statement_verdict` remembers (the next call decides again)."""
    _STATEMENTS.clear()
