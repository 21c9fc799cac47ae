"""Verdicts, evidence and numeric checks: the vocabulary every obligation and audit uses.

A verdict is one of:

* ``proved``       -- symbolic, exact (sympy, or exact rational arithmetic);
* ``holds``        -- checked numerically on a stated number of cases, none failed,
                      with the tolerance stated;
* ``refuted``      -- a concrete, reproducible counterexample;
* ``inconclusive`` -- solver inaccurate, time out, or an assumption that cannot be checked.

Every outcome also carries a :class:`Scope`: ``general`` when the argument is symbolic in
everything the claim quantifies over (the number of agents ``N``, the graph and its weights,
the dimensions ``d`` and ``p``, the matrices), ``instances`` when it was decided on a listed,
counted set of instances. A "proved" on instances is reported as "proved on k instances" and
never counted as a general proof. Conjunctions (:func:`conjoin`) keep their weakest required
part in the order refuted < inconclusive < holds < proved on instances < proved in general.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any


class Verdict(str, enum.Enum):
    """The four verdicts of the suite."""

    PROVED = "proved"
    HOLDS = "holds"
    REFUTED = "refuted"
    INCONCLUSIVE = "inconclusive"

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.value


class Scope(str, enum.Enum):
    """Over what a verdict was established.

    ``GENERAL``: symbolic in everything the claim quantifies over (``N``, the graph and its
    weights, ``d``, ``p``, the matrices); ``INSTANCES``: on a listed, counted set of instances.
    """

    GENERAL = "general"
    INSTANCES = "instances"

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.value


class Kind(str, enum.Enum):
    """Kind of a proof obligation."""

    IDENTITY = "identity"
    INEQUALITY = "inequality"
    IMPLICATION = "implication"
    LIMIT = "limit"
    ASSUMPTION = "assumption"


@dataclass
class Check:
    """One numeric a-posteriori check.

    ``passed`` is computed from ``value`` and ``tolerance`` by the constructor helpers
    below, never given by hand.
    """

    name: str
    value: float | None
    tolerance: float | None
    passed: bool
    detail: str = ""

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "value": _finite_or_none(self.value),
            "tolerance": self.tolerance,
            "passed": bool(self.passed),
            "detail": self.detail,
        }


def _within_tolerance_only(detail: str, excess: float, tolerance: float) -> str:
    """The detail of a check that passes only thanks to its tolerance (the inequality itself fails
    by ``excess``, at most ``tolerance``)."""
    note = (f"passes within tolerance only: the inequality itself fails by {excess:.3g}, within the tolerance "
            f"{tolerance:.3g} (an exact check of this value would fail)")
    return f"{detail}; {note}" if detail else note


def check_le(name: str, value: float, bound: float, tolerance: float, detail: str = "", *,
             error_measure: bool = False) -> Check:
    """``value <= bound + tolerance``; a NaN value never passes.

    A pass with ``value > bound`` says so in the detail (the inequality itself fails), unless
    ``error_measure``: the value is then a nonnegative error (an asymmetry, a residual, a
    difference of two solvers) compared with its tolerance, with no exact inequality behind it.
    """
    v = float(value)
    ok = math.isfinite(v) and v <= bound + tolerance
    if ok and v > bound and not error_measure:
        detail = _within_tolerance_only(detail, v - bound, tolerance)
    return Check(name, v, tolerance, ok, detail)


def check_lt(name: str, value: float, bound: float, margin: float, detail: str = "") -> Check:
    """Strict: ``value <= bound - margin`` (a strict inequality made explicit with a margin)."""
    v = float(value)
    ok = math.isfinite(v) and v <= bound - margin
    return Check(name, v, margin, ok, detail)


def check_ge(name: str, value: float, bound: float, tolerance: float, detail: str = "") -> Check:
    """``value >= bound - tolerance``; a NaN value never passes. A pass with ``value < bound`` says so."""
    v = float(value)
    ok = math.isfinite(v) and v >= bound - tolerance
    if ok and v < bound:
        detail = _within_tolerance_only(detail, bound - v, tolerance)
    return Check(name, v, tolerance, ok, detail)


def check_gt(name: str, value: float, bound: float, margin: float, detail: str = "") -> Check:
    v = float(value)
    ok = math.isfinite(v) and v >= bound + margin
    return Check(name, v, margin, ok, detail)


@dataclass
class Evidence:
    """What a verdict rests on. Every numeric verdict states its tolerance."""

    method: str
    cases: int | None = None
    failures: int = 0
    tolerance: float | None = None
    seed: int | None = None
    solver: dict[str, Any] | None = None
    counterexample: dict[str, Any] | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return _jsonable(asdict(self))


@dataclass
class Outcome:
    """The result of one check: a verdict, the evidence, a one-line summary and its scope.

    ``scope`` says over what the verdict holds (:class:`Scope`); ``instances`` lists the
    instances when the scope is ``INSTANCES``. An outcome built without a scope is read
    conservatively: a ``proved`` or ``holds`` without a stated scope counts as established on
    instances only (the evidence's case labels, or its case count), never as general.
    """

    verdict: Verdict
    evidence: Evidence
    summary: str = ""
    scope: Scope | None = None
    instances: list[str] = field(default_factory=list)

    def resolved_scope(self) -> Scope | None:
        """The stated scope, or ``INSTANCES`` for an unscoped proved / holds / refuted verdict."""
        if self.scope is not None:
            return self.scope
        if self.verdict == Verdict.INCONCLUSIVE:
            return None
        return Scope.INSTANCES

    def instance_list(self) -> list[str]:
        """The instances behind an ``INSTANCES`` scope (stated, else the evidence's case labels)."""
        if self.instances:
            return [str(i) for i in self.instances]
        labels = self.evidence.details.get("case_labels") if isinstance(self.evidence.details, dict) else None
        return [str(x) for x in labels] if isinstance(labels, list) else []

    def instance_count(self) -> int | None:
        """How many instances an ``INSTANCES`` scope covers (``None`` for a general scope)."""
        if self.resolved_scope() != Scope.INSTANCES:
            return None
        listed = self.instance_list()
        if listed:
            return len(listed)
        return self.evidence.cases

    def scope_json(self) -> dict[str, Any]:
        """``{"scope", "instances", "instance_count"}`` as written beside the verdict."""
        sc = self.resolved_scope()
        out: dict[str, Any] = {"scope": sc.value if sc is not None else None}
        if sc == Scope.INSTANCES:
            out["instances"] = self.instance_list()
            out["instance_count"] = self.instance_count()
        return out

    def strength(self) -> int:
        """Rank of the verdict with its scope: refuted 0 < inconclusive 1 < holds 2 < proved on
        instances 3 < proved in general 4."""
        return strength(self.verdict, self.resolved_scope())

    def label(self) -> str:
        """``"proved"`` (general), ``"proved on k instances"``, or the verdict's name."""
        if self.verdict == Verdict.PROVED and self.resolved_scope() != Scope.GENERAL:
            k = self.instance_count()
            return f"proved on {k} instance{'s' if k != 1 else ''}" if k is not None else "proved on instances"
        return self.verdict.value

    def to_json(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict.value,
            **self.scope_json(),
            "summary": self.summary,
            "evidence": self.evidence.to_json(),
        }


def strength(verdict: Verdict, scope: Scope | None) -> int:
    """Order of verdicts used by conjunctions: refuted < inconclusive < holds < proved on
    instances < proved in general."""
    base = {Verdict.REFUTED: 0, Verdict.INCONCLUSIVE: 1, Verdict.HOLDS: 2, Verdict.PROVED: 3}[verdict]
    return base + (1 if verdict == Verdict.PROVED and scope == Scope.GENERAL else 0)


def conjoin(parts: Mapping[str, Outcome], method: str, *, optional: Sequence[str] = (),
            cross_checks: Sequence[str] = (), summary_prefix: str = "",
            extra: dict[str, Any] | None = None) -> Outcome:
    """The outcome of a conjunction of named parts: it keeps its weakest required part.

    Parameters
    ----------
    parts : mapping of str to Outcome
        The parts, in the order they are reported.
    method : str
        ``Evidence.method`` of the conjunction.
    optional : sequence of str
        Parts that are reported but are not part of the claim: they never raise or lower the
        verdict; the summary says they are optional and what they gave.
    cross_checks : sequence of str
        Independent checks of a required part (e.g. exact instances of an identity proved in
        general, or a numeric corroboration of an exact argument). They do not lower the
        verdict, but a refuted cross-check of a part that is proved or holds is a contradiction
        (a bug in the prover or in the check): the conjunction is then ``inconclusive``. When the
        required parts are themselves not established, a refuted cross-check is a
        counterexample and refutes.
    summary_prefix, extra
        Summary prefix and extra evidence details.

    Returns
    -------
    Outcome
        Verdict and scope of the weakest required part (ranked by :func:`strength`); the
        first refuted part's counterexample; every part's evidence under ``details.parts``.
        A conjunction with no required part is ``inconclusive``.
    """
    side = set(optional) | set(cross_checks)
    required = {k: o for k, o in parts.items() if k not in side}
    conflict: list[str] = []
    if required:
        weakest_name = min(required, key=lambda k: required[k].strength())
        weakest = required[weakest_name]
        verdict, scope = weakest.verdict, weakest.resolved_scope()
    else:
        weakest_name, verdict, scope = "", Verdict.INCONCLUSIVE, None
    refuted_checks = [k for k in cross_checks if k in parts and parts[k].verdict == Verdict.REFUTED]
    if refuted_checks:
        if verdict in (Verdict.PROVED, Verdict.HOLDS):
            conflict = refuted_checks
            verdict, scope = Verdict.INCONCLUSIVE, None
        elif verdict == Verdict.INCONCLUSIVE:
            verdict, scope = Verdict.REFUTED, parts[refuted_checks[0]].resolved_scope()
    cex = None
    for name, o in parts.items():
        if name in optional:
            continue
        if o.verdict == Verdict.REFUTED and o.evidence.counterexample is not None:
            cex = {"part": name, **o.evidence.counterexample}
            break
    counted = [o for k, o in parts.items() if k not in optional]
    cases = sum(o.evidence.cases or 0 for o in counted)
    failures = sum(o.evidence.failures for o in counted)
    tols = [o.evidence.tolerance for o in counted if o.evidence.tolerance is not None]
    seeds = [o.evidence.seed for o in parts.values() if o.evidence.seed is not None]
    instances: list[str] = []
    if scope == Scope.INSTANCES:
        inst_parts = [k for k, o in required.items() if o.resolved_scope() == Scope.INSTANCES]
        for k in inst_parts:
            lst = required[k].instance_list() or [f"{required[k].evidence.cases} case(s)"]
            instances += lst if len(inst_parts) == 1 else [f"{k}: {x}" for x in lst]

    def role(k: str) -> str:
        return "optional" if k in optional else ("cross-check" if k in cross_checks else "required")

    details: dict[str, Any] = {
        "parts": {k: {"verdict": o.verdict.value, "role": role(k), **o.scope_json(), "summary": o.summary,
                      **o.evidence.to_json()} for k, o in parts.items()},
        "weakest_required_part": weakest_name or None,
        **(extra or {}),
    }
    if conflict:
        details["conflict"] = (f"cross-check(s) {conflict} refuted while the required parts are "
                               f"{weakest.label()}: a bug in the prover or in the check")
    ev = Evidence(method=method, cases=cases, failures=failures, tolerance=max(tols) if tols else None,
                  seed=seeds[0] if seeds else None, counterexample=cex, details=details)

    def part_text(k: str, o: Outcome) -> str:
        tag = " (optional, does not affect the verdict)" if k in optional else (
            " (cross-check)" if k in cross_checks else "")
        return f"{k}{tag}: {o.label()}"

    summary = summary_prefix + "; ".join(part_text(k, o) for k, o in parts.items())
    if conflict:
        summary += "; CONFLICT: " + details["conflict"]
    return Outcome(verdict, ev, summary, scope=scope, instances=instances)


def verdict_from_counts(cases: int, failures: int, inaccurate: int = 0) -> Verdict:
    """Numeric verdict from case counts: any failure refutes, any inaccurate case makes the
    result inconclusive, zero cases is inconclusive, otherwise ``holds``."""
    if failures > 0:
        return Verdict.REFUTED
    if inaccurate > 0 or cases == 0:
        return Verdict.INCONCLUSIVE
    return Verdict.HOLDS


def _finite_or_none(v: float | None) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _jsonable(obj: Any) -> Any:
    """Convert numpy arrays / scalars / enums / dataclasses to plain JSON values."""
    import numpy as np

    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if hasattr(obj, "to_json"):
        return obj.to_json()
    return obj


jsonable = _jsonable
