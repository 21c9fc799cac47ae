"""Property counts of the paper's claims for the tests and the ledger (``proofs/xi/theorem1.py`` ...).

:func:`run_property` evaluates one property of :data:`PROPERTIES` on ``n_cases`` seeded random cases
(hypothesis generation, no shrinking, no example database) and reports the counts
``cases / passed / failed / inconclusive / skipped``, the worst margin and the spec of the worst
failing case (:class:`PropertyReport`). A property is a claim's margin (:mod:`gpc_verify.search.margins`)
on its own count space, or an evaluator of its own: the V-jump bookkeeping against the independent
formula (eq. (10)), Example 1's published gains (Section V), consensus with the horizon extended.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from gpc_verify.claims.registry import registry
from gpc_verify.core.tolerances import J_TOL, TINY, V_BOOKKEEPING_TOL, V_TOL
from gpc_verify.core.verdict import Verdict, jsonable
from gpc_verify.inputs.method import Method
from gpc_verify.search.cases import (
    ALL_METHODS,
    COROLLARY_METHODS,
    THEOREM_METHODS,
    Case,
    generic_cases,
    published_gain_cases,
    switching_cases,
)
from gpc_verify.search.margins import (
    CLAIMS,
    TEXT_VALUES,
    EvalStatus,
    Evaluation,
    evaluate,
    expected_v_jumps,
    outcome_of,
    run_case,
    score,
    search_verdict,
)

if TYPE_CHECKING:
    from hypothesis import strategies as st

__all__ = ["PropertyDef", "PropertyReport", "PROPERTIES", "run_property"]


@dataclass
class PropertyReport:
    """Counts of one property over ``cases`` evaluated runs.

    ``cases = passed + failed`` are the decided, in-scope runs; ``inconclusive`` counts runs
    that were in scope but could not be decided (timeout, non-finite, integrator failure,
    consensus not decided within the horizon); ``skipped`` counts generated cases outside the
    theorem's hypotheses (no design, or a design check failed). ``worst_margin`` is the
    smallest margin seen; ``counterexample`` the spec of the worst failing case.
    """

    name: str
    cases: int
    passed: int
    failed: int
    worst_margin: float
    counterexample: dict[str, Any] | None
    inconclusive: int = 0
    skipped: int = 0
    seed: int = 0
    description: str = ""
    location: str = ""
    tolerance: float = 0.0
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def verdict(self) -> Verdict:
        """``refuted`` on any failure, ``inconclusive`` on no decided case or any undecided one,
        else ``holds`` (:func:`gpc_verify.search.margins.search_verdict`)."""
        return search_verdict({"passed": self.cases - self.failed, "failed": self.failed,
                               "inconclusive": self.inconclusive})

    def to_json(self) -> dict[str, Any]:
        return jsonable({
            "name": self.name, "cases": self.cases, "passed": self.passed, "failed": self.failed,
            "inconclusive": self.inconclusive, "skipped": self.skipped, "worst_margin": self.worst_margin,
            "verdict": self.verdict.value, "seed": self.seed, "description": self.description,
            "location": self.location, "tolerance": self.tolerance, "counterexample": self.counterexample,
            "details": self.details,
        })


@dataclass(frozen=True)
class PropertyDef:
    name: str
    claim: str | None
    description: str
    location: str
    space: Callable[[], st.SearchStrategy[Case]]
    evaluator: Callable[[Case], Evaluation] | None = None
    samples_per_interval: int = 8
    tolerance: float = 0.0


def _eval_v_jumps(case: Case) -> Evaluation:
    """V across switching instants: the suite's bookkeeping (SimResult.V_jumps) against the
    independent formula of :func:`expected_v_jumps`, and the suite's verdict on the claim
    ``v_nonincreasing`` against the sign of those jumps; the details count the increases."""
    r = run_case(case, samples_per_interval=4)
    if isinstance(r, Evaluation):
        return r
    design, sim = r
    ev = score("v_nonincreasing", case, design, sim)
    if ev.status != "ok" or sim.V is None:
        return ev
    exp = expected_v_jumps(case, design, sim)
    got = [j["after"] - j["before"] for j in sim.V_jumps]
    scale = max(float(sim.V[0]), TINY)
    if len(exp) != len(got):
        err = math.inf
    else:
        err = max((abs(a - b["delta"]) for a, b in zip(got, exp)), default=0.0) / scale
    inc = sum(1 for b in exp if b["delta"] > V_TOL * scale)
    between = sim.max_increase_between_switches
    expected_refuted = inc > 0 or (between is not None and between > V_TOL * scale)
    verdict_ok = ev.violated == expected_refuted
    margin = -err if verdict_ok else -1.0
    det = {"bookkeeping_error": err, "increasing_jumps_expected": inc, "switching_instants": len(exp),
           "claim_margin": ev.margin, "claim_refuted_on_run": ev.violated,
           "verdict_consistent": bool(verdict_ok), "max_expected_jump": max((b["delta"] for b in exp), default=None)}
    return Evaluation(margin, EvalStatus.OK, True, det, V_BOOKKEEPING_TOL)


def _eval_published(case: Case) -> Evaluation:
    r = run_case(case, samples_per_interval=4)
    if isinstance(r, Evaluation):
        return r
    a = score("jx_le_jstar", case, *r)
    b = score("consensus", case, *r)
    for ev in (a, b):
        if ev.status != "ok" or not ev.conclusive:
            return ev
    # shift the J margin by its tolerance so that both margins are violated below 0
    return Evaluation(min(a.margin + J_TOL, b.margin), EvalStatus.OK, True,
                      {"jx_le_jstar": a.details, "consensus": b.details,
                       "jx_margin": a.margin, "consensus_margin": b.margin}, 0.0)


def _eval_consensus_extending(case: Case) -> Evaluation:
    """Consensus with the horizon doubled (up to 4x) while the run is too short to decide."""
    ev = evaluate("consensus", case, samples_per_interval=4)
    h = case.horizon
    while ev.status == EvalStatus.TOO_SHORT and h < 4 * case.horizon:
        h *= 2
        ev = evaluate("consensus", replace(case, horizon=h), samples_per_interval=4)
        ev.details["horizon_used"] = h
    return ev


def _prop(name: str, space: Callable[[], st.SearchStrategy[Case]], **kw: Any) -> PropertyDef:
    """A property whose statement and location come from the registry's ``[property.<name>]``."""
    p = registry().property_of(name)
    claim = name if p.falsifiable else None
    return PropertyDef(name, claim, p.describe(**TEXT_VALUES), p.location, space, **kw)


PROPERTIES: dict[str, PropertyDef] = {p.name: p for p in (
    _prop("vdot_identity",
          lambda: generic_cases(methods=(Method.THEOREM1.value, Method.COROLLARY1.value), horizon=2.0)),
    _prop("vdot_nonpositive", lambda: generic_cases(methods=ALL_METHODS, horizon=2.0)),
    _prop("v_jumps_bookkeeping", lambda: switching_cases(horizon_intervals=4), evaluator=_eval_v_jumps,
          tolerance=V_BOOKKEEPING_TOL),
    _prop("v_nonincreasing", lambda: switching_cases(horizon_intervals=4), samples_per_interval=4),
    _prop("jx_le_jstar", lambda: generic_cases(methods=THEOREM_METHODS, horizon=4.0)),
    _prop("jx_le_jstar_corollary", lambda: generic_cases(methods=COROLLARY_METHODS, horizon=4.0)),
    _prop("consensus", lambda: generic_cases(methods=(Method.THEOREM1.value,), horizon=10.0, max_n=4),
          evaluator=_eval_consensus_extending),
    _prop("weights_bounded", lambda: generic_cases(methods=THEOREM_METHODS, horizon=4.0)),
    _prop("published_gains", lambda: published_gain_cases(), evaluator=_eval_published),
)}


def run_property(name: str, n_cases: int, seed: int) -> PropertyReport:
    """Run one property of :data:`PROPERTIES` on ``n_cases`` generated cases.

    Cases come from hypothesis (generation phase only, seeded with ``seed``, no example
    database), so the same ``(name, n_cases, seed)`` gives the same report. Every generated
    case is counted exactly once, as passed, failed, inconclusive or skipped.

    Raises
    ------
    KeyError
        Unknown property name.
    """
    if name not in PROPERTIES:
        raise KeyError(f"unknown property {name!r}; known: {sorted(PROPERTIES)}")
    p = PROPERTIES[name]
    claim = CLAIMS[p.claim] if p.claim else None
    tol = claim.tolerance if claim else p.tolerance
    counts = {"passed": 0, "failed": 0, "inconclusive": 0, "skipped": 0}
    worst: dict[str, Any] = {"margin": math.inf, "case": None, "eval": None, "fail_case": None, "fail_margin": math.inf}
    extra: dict[str, Any] = {"statuses": {}}

    def one(case: Case) -> None:
        if p.evaluator:
            ev = p.evaluator(case)
        elif p.claim is not None:
            ev = evaluate(p.claim, case, samples_per_interval=p.samples_per_interval)
        else:
            raise ValueError(f"property {name!r} has neither an evaluator nor a claim")
        extra["statuses"][ev.status] = extra["statuses"].get(ev.status, 0) + 1
        kind = outcome_of(ev)
        counts[kind] += 1
        if kind in ("skipped", "inconclusive"):
            return
        if ev.margin < worst["margin"]:
            worst.update(margin=ev.margin, case=case, eval=ev)
        if kind == "failed" and ev.margin < worst["fail_margin"]:
            worst.update(fail_case=case, fail_margin=ev.margin, fail_eval=ev)
        if name == "v_jumps_bookkeeping":
            extra["runs_with_increasing_jump"] = extra.get("runs_with_increasing_jump", 0) + int(
                ev.details["increasing_jumps_expected"] > 0)
            mj = ev.details.get("max_expected_jump")
            if mj is not None:
                extra["max_expected_jump"] = max(extra.get("max_expected_jump", -math.inf), mj)

    from hypothesis import given
    from hypothesis import seed as hypothesis_seed

    from gpc_verify.search.reproducible import controlled, settings_for

    @settings_for(n_cases)
    @hypothesis_seed(seed)
    @given(p.space())
    def run(case: Case) -> None:
        one(case)

    with controlled():
        run()
    cex = None
    if worst["fail_case"] is not None:
        cex = worst["fail_case"].spec_dict()
        cex["notes"] = (f"property {name}: margin {worst['fail_margin']:.6g} (tolerance {tol:g}); "
                        f"found by run_property(seed={seed})")
        extra["counterexample_details"] = jsonable(worst["fail_eval"].details)
    if worst["eval"] is not None:
        extra["worst_details"] = jsonable(worst["eval"].details)
    return PropertyReport(name, counts["passed"] + counts["failed"], counts["passed"], counts["failed"],
                          float(worst["margin"]) if math.isfinite(worst["margin"]) else math.nan, cex,
                          inconclusive=counts["inconclusive"], skipped=counts["skipped"], seed=seed,
                          description=p.description, location=p.location, tolerance=tol, details=extra)
