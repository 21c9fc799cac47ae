"""The ci-profile ledger against a fixture written before the layout was restructured.

A restructure moves code, never verdicts: every obligation of the fixture must come out with the
same verdict, case counts and counterexample. Obligations whose meaning was deliberately changed
afterwards are listed in ``CHANGED`` with the reason; obligations added later are not in the
fixture and are not compared, except those listed in ``ADDED`` (appended to the fixture when they
were added, so that their verdicts are pinned from then on).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

FIXTURE = Path(__file__).parent / "fixtures" / "ledger_ci_before_restructure.json"

PRESENTATION = ("spec_toml", "command", "spec_path")
"""Counterexample fields that say how to show or re-run it (text, paths), not what it is."""

_DRAWS = ("random cases drawn anew: hypothesis no longer mixes in literal constants mined from local source "
          "files (gpc_verify.search.reproducible), so the draws for a seed no longer depend on the install mode")
CHANGED: dict[str, str] = {
    "T1.cert": "split into T1.cert.riccati (inconclusive: zero margin), T1.cert.strict and T1.cert.published: "
               "the bundle said 'proved' although its design row was inconclusive",
    "T2.cert": "split into T2.cert.strict and T2.cert.published (one claim each)",
    "T1.eq19": _DRAWS, "T1.eq20": _DRAWS, "T2.traj.vdot<=0": _DRAWS, "T2.traj.V-monotone": _DRAWS,
    "T2.traj.Jx<=Jstar": _DRAWS, "T2.statement": _DRAWS,
    # holds -> inconclusive: with the seed-only draws a random Theorem 1 run still has its largest weight
    # growing over the last quarter of its horizon (what a regular install gave before)
    "T1.assump-bounded": _DRAWS,
    **dict.fromkeys(("C1.traj.Jx<=Jstar-cor", "C1.statement", "C2.traj.Jx<=Jstar-cor", "C2.statement"),
                    "same verdicts; the counterexamples' numbers move by ~1e-6 relative: exact data (B's float "
                    "artefact 6.1e-17 is 0) and the corollary LMI's margin Rt >= (1 + 1e-6) I/eps, which makes "
                    "the simulated design exactly certifiable"),
}
"""Obligation id -> why its verdict-relevant fields differ from the fixture on purpose."""

ADDED: dict[str, str] = {
    "T1.convergence": "the convergence step after (13) ('V-dot <= 0 ... which means consensus'): refuted as an "
                      "inference by an exact two-agent example (proof gap: Barbalat's lemma is needed)",
    "T2.convergence": "Theorem 2's analogue of T1.convergence (same exact example)",
    "C1.convergence": "Corollary 1's consensus through Theorem 1's convergence step (same exact example)",
    "C2.convergence": "Corollary 2's consensus through Theorem 2's convergence step (same exact example)",
    "R.barbalat": "the suite's repair of the convergence steps with Barbalat's lemma: holds on simulated "
                  "fixed-graph runs (the integral bound), not proved",
    "T1.distributed": "'completely distributed' (title, abstract, Remark 2): refuted by the gamma threshold's "
                      "dependence on the topologies and the dwell time under the reset rule",
}
"""Obligations appended to the fixture after the restructure, with what they decide. Changes that
came with them, not visible in the compared fields: T1.gamma.Kw is the suite's reading (origin
suite), T1.gamma.cost-weight is part of T1.gamma.Jstar and T1.assump-bounded part of
T1.assump-gamma_ik (``part_of``), M.xc-indep is ``corrected_by`` M.xc-orth; T1.consensus,
T2.consensus, C1.statement and C2.statement depend on the convergence steps."""


def _close(a: Any, b: Any, path: str) -> list[str]:
    """Differences between two JSON values (floats to 1e-6 relative: BLAS may differ in the last bits)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{path}: keys {sorted(set(a) ^ set(b))}"] if set(a) != set(b) else []
        for k in set(a) & set(b):
            out += _close(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, f"{path}[{i}]")]
    if isinstance(a, float) or isinstance(b, float):
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            if math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-12):
                return []
        return [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def _strip(cex: Any) -> Any:
    return {k: v for k, v in cex.items() if k not in PRESENTATION} if isinstance(cex, dict) else cex


def test_ledger_verdicts_match_the_fixture(ci_ledger: list) -> None:
    fixture = json.loads(FIXTURE.read_text())
    now = {r.obligation.id: r.to_json() for r in ci_ledger}
    problems = []
    for old in fixture["obligations"]:
        oid = old["id"]
        if oid in CHANGED:
            continue
        if oid not in now:
            problems.append(f"{oid}: missing from the ledger")
            continue
        ev = now[oid]["evidence"]
        new = {"id": oid, "theorem": now[oid]["theorem"], "kind": now[oid]["kind"], "verdict": now[oid]["verdict"],
               "cases": ev.get("cases"), "failures": ev.get("failures"), "tolerance": ev.get("tolerance"),
               "seed": ev.get("seed"), "counterexample": ev.get("counterexample")}
        old = {**old, "counterexample": _strip(old["counterexample"])}
        new["counterexample"] = _strip(new["counterexample"])
        problems += _close(old, new, oid)
    assert not problems, "\n".join(problems[:40])


def test_added_obligations_are_in_the_fixture_and_the_ledger(ci_ledger: list) -> None:
    fixture_ids = {o["id"] for o in json.loads(FIXTURE.read_text())["obligations"]}
    ids = {r.obligation.id for r in ci_ledger}
    assert set(ADDED) <= fixture_ids and set(ADDED) <= ids and not set(ADDED) & set(CHANGED)


def test_changed_obligations_were_kept_or_split(ci_ledger: list) -> None:
    ids = {r.obligation.id for r in ci_ledger}
    fixture_ids = {o["id"] for o in json.loads(FIXTURE.read_text())["obligations"]}
    assert set(CHANGED) <= fixture_ids
    gone = [oid for oid in CHANGED if oid not in ids and not any(i.startswith(oid + ".") for i in ids)]
    assert not gone, f"neither kept nor split: {gone}"
