"""The suite's repairs (:mod:`.repairs`, :mod:`.repairs_keep`, :mod:`.repairs_cost`) on stored
data and the falsifier: the stored consensus counterexamples of Theorems 1-2 and Corollaries 1-2
re-simulated with their spec changed to a repair's hypothesis (a reset rule, a smaller gamma), the
consensus verdict of those runs, and a repair's falsifier search as a cross-check under a
deterministic work budget.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from typing import Any

from gpc_verify.claims.ledger import Context
from gpc_verify.core import tolerances
from gpc_verify.core.budget import work_budget
from gpc_verify.core.verdict import Evidence, Outcome, Verdict, jsonable
from gpc_verify.inputs.spec import dump_spec, parse_spec
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM

from . import _trajectory as TR

CONSENSUS_STORED = ("consensus_resets", "corollary1_consensus", "theorem2_consensus", "corollary2_consensus")
"""The stored counterexamples of the paper's consensus conclusions (T1/T2.consensus, C1/C2.statement)."""
CROSS_CHECK_MAX_RHS = 40_000
"""Right-hand-side evaluations allowed per simulated case of a repair's falsifier cross-check (a
deterministic budget, :mod:`gpc_verify.core.budget`): every decided case of these searches needs under
30 000; a stiff case beyond it is cut and counted as a time-out instead of costing a minute."""


def once(ctx: Context, key: str, fn: Callable[[], Outcome]) -> Outcome:
    """The outcome of ``fn``, computed once per run context under ``outcome.<key>``."""
    return ctx.cached(f"outcome.{key}", fn)


def stored_consensus_under(ctx: Context, name: str, mutate: Callable[[dict[str, Any]], dict[str, Any] | None],
                            label: str) -> dict[str, Any]:
    """Re-simulate the stored counterexample ``name`` through the CLI path, its document changed by
    ``mutate(doc)`` (a copy; None: the repair does not apply to this spec)."""
    def run() -> dict[str, Any]:
        text = (TR.COUNTEREXAMPLES / f"{name}.toml").read_text()
        doc = mutate(tomllib.loads(text))
        if doc is None:
            return {"name": name, "skipped": True}
        spec2 = parse_spec(doc, f"{name}.toml ({label})")
        design, sim = TR._simulate_spec(spec2)
        return {"name": name, "path": f"gpc_verify/counterexamples/{name}.toml ({label})", "spec": spec2,
                "design": design, "sim": sim, "case": FC.case_from_spec(spec2), "toml": dump_spec(doc),
                "command": f"gpc-verify simulate <{name}.toml with {label}> --json", "skipped": False}
    return ctx.cached(f"repairs.stored.{name}.{label}", run)


def consensus_stored_outcome(runs: list[dict[str, Any]], what: str) -> Outcome:
    """Consensus on re-simulated stored counterexamples (falsifier's consensus claim and envelopes)."""
    rows, fails, undecided = [], [], 0
    for r in runs:
        if r.get("skipped"):
            rows.append({"spec": r["name"], "status": "out of the repair's scope"})
            continue
        sc = FM.score("consensus", r["case"], r["design"], r["sim"])
        row = {"spec": r["path"], "margin": sc.margin, "decided": sc.decided, "violated": sc.violated,
               "disagreement_ratio_final": sc.details.get("disagreement_ratio_final"),
               "envelope_trend": sc.details.get("envelope_trend"), "max_weight": r["sim"].max_weight}
        rows.append(row)
        if not sc.decided:
            undecided += 1
        elif sc.violated:
            fails.append({**row, "spec_toml": r["toml"], "command": r["command"]})
    n = sum(1 for r in rows if "margin" in r)
    v = Verdict.REFUTED if fails else (Verdict.HOLDS if n and not undecided else Verdict.INCONCLUSIVE)
    ev = Evidence(method=f"re-simulate the stored consensus counterexamples {what} (CLI path); consensus margin "
                         f"(disagreement at h <= {tolerances.CONSENSUS_THRESHOLD:g} x initial)", cases=n,
                  failures=len(fails), tolerance=tolerances.CONSENSUS_THRESHOLD,
                  counterexample=fails[0] if fails else None,
                  details={"runs": jsonable(rows)})
    return Outcome(v, ev, f"{n - len(fails)} of {n} stored counterexamples reach consensus {what}")


def with_reset(reset: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
    def mutate(doc: dict[str, Any]) -> dict[str, Any]:
        doc["protocol"] = {"reset": reset}
        return doc
    return mutate


def falsify_cross_check(ctx: Context, claim: str, budget_ci: int, budget_thorough: int, salt: str,
                         space: Any = None) -> Outcome:
    """A repair's falsifier search as a cross-check, each simulated case cut at
    :data:`CROSS_CHECK_MAX_RHS` right-hand-side evaluations (``space`` replaces the claim's search space)."""
    with work_budget(CROSS_CHECK_MAX_RHS):
        out = TR.falsify_part(ctx, claim, budget_ci, budget_thorough, salt, space=space)
    out.evidence.details["max_rhs_per_case"] = CROSS_CHECK_MAX_RHS
    return out
