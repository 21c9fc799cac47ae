"""A report.json built from a hand-written ledger: the findings, verdicts and commands the suite
derives from it, without running anything (for tests of the referee report)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def toy_report(ledger: list[dict[str, Any]], labels: dict[str, str],
               reproduction_rows: Sequence[dict[str, Any]] = ()) -> dict[str, Any]:
    """The report data of ``ledger`` (entries as report.json holds them) for the theorems ``labels``."""
    from gpc_verify.report import findings as F
    from gpc_verify.report.commands import reproduction_commands

    commands, _ = reproduction_commands(ledger, None, 1, "ci")
    found = F.build_findings(ledger, labels, commands)
    counts = {v: sum(e["verdict"] == v for e in ledger) for v in ("proved", "holds", "refuted", "inconclusive")}
    return {"meta": {"paper": "A toy paper", "profile": "ci", "seed": 1, "generated": "now", "tool_version": "0"},
            "provenance": {"git_commit": "unknown"}, "ledger": ledger, "findings": found,
            "verdicts": F.theorem_verdicts(ledger, found, labels), "commands": commands,
            "summary": {"counts": {"total": counts}}, "severity_rule": F.SEVERITY_RULE,
            "reproduction": {"rows": list(reproduction_rows)}}
