"""``gpc-verify explain ID``: one obligation or one finding, with its evidence, for a human."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from gpc_verify.core.errors import SpecError


def _from_report(path: Path) -> dict[str, Any]:
    from gpc_verify.report.assemble import read_report_json

    return read_report_json(path, "--from")


def lookup(ident: str, data: dict[str, Any]) -> tuple[str, dict[str, Any]] | None:
    """``("obligation" | "finding", record)`` of ``ident`` in a report's data, or ``None``."""
    for f in data.get("findings", []):
        if f["id"] == ident:
            return "finding", f
    for e in data.get("ledger", []):
        if e["id"] == ident:
            return "obligation", e
    return None


def cli_explain(ident: str, report_json: Path | None, profile: str, seed: int) -> int:
    """Print one obligation or finding.

    Obligations are re-decided alone (same profile and seed as a full run); a finding needs the
    whole ledger, or ``--from report.json``.

    Returns
    -------
    int
        0 when printed; 2 for an unknown id (the known ids are listed) or a report.json that
        cannot be read (missing, not a report.json of this suite: the message names the entry).
    """
    from gpc_verify.claims.ledger import load_obligations, run_ledger
    from gpc_verify.cli.console import console, print_explain

    if report_json is not None:
        try:
            data = _from_report(report_json)
        except SpecError as exc:
            print(f"gpc-verify explain: error: --from: {exc.problem}", file=sys.stderr)
            return 2
    else:
        known = [ob.id for ob in load_obligations()]
        if ident in known:
            results = run_ledger(profile=profile, seed=seed, only=ident)
            data = {"ledger": [r.to_json() for r in results if r.obligation.id == ident]}
        elif ident.startswith("F-") and ident[2:] in known:
            from gpc_verify.claims.registry import registry
            from gpc_verify.report.findings import build_findings

            if sys.stderr.isatty():
                print("running the ledger to group the findings (about a minute) ...", file=sys.stderr)
            entries = [r.to_json() for r in run_ledger(profile=profile, seed=seed)]
            from gpc_verify.report.commands import reproduction_commands

            commands, _ = reproduction_commands(entries, None, seed, profile)
            # only the findings: ``ident`` is no obligation id here, so no ledger entry can match it
            data = {"findings": build_findings(entries, registry().labels, commands)}
        else:
            data = {"ledger": [], "findings": []}
            hit = None
            print(f"gpc-verify explain: error: id: unknown obligation or finding {ident!r}; obligations are "
                  f"e.g. {', '.join(known[:4])}, ...; findings are F-<root obligation> "
                  f"(see gpc-verify report or --from report.json)", file=sys.stderr)
            return 2
    hit = lookup(ident, data)
    if hit is None:
        ids = [f["id"] for f in data.get("findings", [])]
        print(f"gpc-verify explain: error: id: {ident!r} is not an obligation or finding of this run"
              + (f"; findings: {', '.join(ids)}" if ids else ""), file=sys.stderr)
        return 2
    print_explain(console(), *hit)
    return 0
