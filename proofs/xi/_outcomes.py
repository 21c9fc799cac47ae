"""Verdict plumbing of the proof ledger: how checks become :class:`Outcome` objects.

* :func:`combine` (the weakest of several verdicts) and :func:`merge_outcomes` (a conjunction
  of named sub-outcomes, with cross-checks);
* :func:`identity_outcome`: an identity of the paper (e.g. eq. (12)) checked exactly on a list
  of instances (:class:`IdentityCase`);
* :func:`numeric_outcome`: a numeric verdict from case counts with its tolerance stated;
* :func:`general_outcome`, :func:`rescope_general`, :func:`general_with_instances`: proofs
  symbolic in everything the claim quantifies over, and their exact instance cross-checks.

No function here returns a literal verdict: verdicts are computed from the checks.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from gpc_verify.core.verdict import Evidence, Outcome, Scope, Verdict, conjoin, verdict_from_counts

from ._exact import residual, witness

_RANK = {Verdict.REFUTED: 0, Verdict.INCONCLUSIVE: 1, Verdict.HOLDS: 2, Verdict.PROVED: 3}


def combine(*verdicts: Verdict) -> Verdict:
    """The verdict of a conjunction of checks: the weakest one.

    ``refuted`` if any part is refuted, else ``inconclusive`` if any part is, else
    ``holds`` if any part is only numeric, else ``proved``.
    """
    if not verdicts:
        return Verdict.INCONCLUSIVE
    return min(verdicts, key=lambda v: _RANK[v])


@dataclass
class IdentityCase:
    """One instance of an identity: ``lhs == rhs`` under the stated scope ``label``."""

    label: str
    lhs: Any
    rhs: Any


def check_identity_cases(cases: Iterable[IdentityCase]) -> tuple[int, list[dict[str, Any]], list[dict[str, Any]]]:
    """Check every case exactly. Returns (number of cases, failures, undecided).

    A case fails only if its residual is nonzero *and* a concrete rational substitution
    makes it exactly nonzero (the witness); a residual the zero test could not reduce but
    no witness exposes is ``undecided``.
    """
    n = 0
    failures: list[dict[str, Any]] = []
    undecided: list[dict[str, Any]] = []
    for c in cases:
        n += 1
        bad = residual(c.lhs, c.rhs)
        if bad:
            idx, expr = bad[0]
            wit = witness(expr)
            rec = {"case": c.label, "entry": list(idx) if idx else None,
                   "residual": str(expr)[:600], "witness": wit, "nonzero_entries": len(bad)}
            (failures if wit["substitution"] is not None else undecided).append(rec)
    return n, failures, undecided


def identity_outcome(cases: Iterable[IdentityCase], method: str, scope: str,
                     details: dict[str, Any] | None = None) -> Outcome:
    """Verdict of an identity checked exactly on a list of instances.

    Parameters
    ----------
    cases : iterable of IdentityCase
        Instances ``lhs == rhs`` (scalars or matrices), e.g. (14) for ``N = 2..7``.
    method : str
        How the instances were built / compared (goes to ``Evidence.method``).
    scope : str
        What the instances cover (``N``, ``d``, graphs), stated in the evidence and summary.
    details : dict, optional
        Extra evidence.

    Returns
    -------
    Outcome
        ``proved`` iff every residual is exactly 0; ``refuted`` if some residual is nonzero
        at a concrete rational substitution (the counterexample); ``inconclusive`` if there
        are no cases or a residual could be neither reduced to 0 nor exposed by a witness.
    """
    cases = list(cases)
    labels = [c.label for c in cases]
    n, failures, undecided = check_identity_cases(cases)
    if failures:
        verdict = Verdict.REFUTED
    elif n == 0 or undecided:
        verdict = Verdict.INCONCLUSIVE
    else:
        verdict = Verdict.PROVED
    ev = Evidence(method=method, cases=n, failures=len(failures), tolerance=0.0,
                  counterexample=failures[0] if failures else None,
                  details={"scope": scope, "case_labels": labels, **(details or {}),
                           **({"undecided": undecided} if undecided else {})})
    if failures:
        summary = f"{len(failures)} of {n} case(s) have a nonzero residual (first: {failures[0]['case']})"
    elif undecided:
        summary = f"{len(undecided)} of {n} case(s) undecided by the exact zero test"
    else:
        summary = f"exact on {n} case(s): {scope}"
    return Outcome(verdict, ev, summary, scope=Scope.INSTANCES, instances=labels)


def numeric_outcome(cases: int, failures: list[dict[str, Any]], tolerance: float, method: str,
                    seed: int | None, details: dict[str, Any] | None = None, inaccurate: int = 0,
                    what: str = "") -> Outcome:
    """A numeric verdict from case counts, with the tolerance always stated.

    Parameters
    ----------
    cases : int
        Number of numeric cases actually checked.
    failures : list of dict
        One reproducible record per failing case (the first becomes the counterexample).
    tolerance : float
        The tolerance used for the comparison (stated in ``Evidence.tolerance``).
    method, seed, details, inaccurate, what
        Evidence fields; ``inaccurate`` cases make the verdict inconclusive.

    Returns
    -------
    Outcome
        ``verdict_from_counts(cases, len(failures), inaccurate)``.
    """
    v = verdict_from_counts(cases, len(failures), inaccurate)
    ev = Evidence(method=method, cases=cases, failures=len(failures), tolerance=tolerance, seed=seed,
                  counterexample=failures[0] if failures else None,
                  details={**(details or {}), "inaccurate": inaccurate})
    if failures:
        summary = f"{len(failures)} of {cases} numeric case(s) violate {what or 'the claim'} (tol {tolerance:g})"
    else:
        summary = f"{what or 'claim'}: {cases} numeric case(s), none failed (tol {tolerance:g})"
    return Outcome(v, ev, summary)


def merge_outcomes(parts: dict[str, Outcome], method: str, summary_prefix: str = "",
                   extra: dict[str, Any] | None = None, corroboration: Sequence[str] = (),
                   optional: Sequence[str] = ()) -> Outcome:
    """Combine named sub-outcomes (conjunction, :func:`gpc_verify.core.verdict.conjoin`): the verdict
    and scope of the weakest required part; every part's evidence under ``details.parts``.

    Parts named in ``corroboration`` are cross-checks of a part that is already exact (numeric
    corroboration, or exact instances of an identity proved in general): they do not lower the
    verdict, and a refuted cross-check of a proved part is a contradiction (``inconclusive``).
    Parts named in ``optional`` are reported only.
    """
    return conjoin(parts, method, optional=optional, cross_checks=corroboration,
                   summary_prefix=summary_prefix, extra=extra)


def general_outcome(ok: bool | None, method: str, argument: str, details: dict[str, Any] | None = None,
                    counterexample: dict[str, Any] | None = None, summary: str = "") -> Outcome:
    """Outcome of a general (symbolic in everything the claim quantifies over) proof attempt.

    ``ok=True``: ``proved`` with scope ``general``; ``ok=False`` (a nonzero residual made
    concrete by ``counterexample``): ``refuted``; ``ok=None``: ``inconclusive`` (the prover could
    not decide).
    """
    if ok is False and counterexample is None:
        ok = None
    verdict = {True: Verdict.PROVED, False: Verdict.REFUTED, None: Verdict.INCONCLUSIVE}[ok]
    # a general proof is not a count of cases: ``cases`` stays None (instances are counted elsewhere)
    ev = Evidence(method=method, cases=None, failures=int(ok is False), tolerance=0.0, counterexample=counterexample,
                  details={"argument": argument, **(details or {})})
    text = summary or {True: f"proved in general: {argument}", False: "general prover: identity false",
                       None: "general prover could not decide"}[ok]
    return Outcome(verdict, ev, text, scope=Scope.GENERAL if ok is not None else None)


def rescope_general(out: Outcome, argument: str) -> Outcome:
    """An exact check whose cases are themselves symbolic in everything the claim quantifies
    over (noncommutative blocks for every ``N``, abstract scalars): scope ``general``."""
    if out.verdict == Verdict.INCONCLUSIVE:
        return out
    out.evidence.details["general because"] = argument
    return Outcome(out.verdict, out.evidence, out.summary, scope=Scope.GENERAL)


def general_with_instances(general: Outcome, instances: Outcome | None, method: str,
                           extra: dict[str, Any] | None = None) -> Outcome:
    """A general proof with its exact instance checks kept as cross-checks.

    ``proved`` (general) when the general proof succeeds and no instance contradicts it (an
    instance that does is a prover bug: ``inconclusive``); ``refuted`` when the general prover
    exhibits a counterexample; when the general prover cannot decide, the instances decide
    ("proved on k instances" at best), and the evidence says so.
    """
    if instances is None:
        return general
    parts = {"general": general, "instances": instances}
    if general.verdict == Verdict.INCONCLUSIVE:
        return conjoin(parts, method, optional=("general",),
                       extra={"general prover": "undecided; the verdict rests on the instances", **(extra or {})})
    return conjoin(parts, method, cross_checks=("instances",), extra=extra)
