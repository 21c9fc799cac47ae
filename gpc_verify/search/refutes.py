"""Deciding, on one simulated run, the claims a spec says it refutes (its ``refutes = [...]`` key).

A stored counterexample (``gpc_verify/counterexamples/*.toml``) names the falsifier claims it is a
counterexample to (``gpc-verify falsify --list``: ``consensus``, ``v_nonincreasing``, ...). Every
``gpc-verify simulate`` of such a spec decides each claim on *this* run with the falsifier's own
margin (:func:`gpc_verify.search.margins.score`), so a reader sees which claim of the paper the file
refutes and whether the run just made refutes it -- the file is data, not a verdict.
"""

from __future__ import annotations

import math
from typing import Any

from gpc_verify.core.errors import SpecError
from gpc_verify.inputs.method import Method

REFUTED, NOT_REFUTED, UNDECIDED = "refuted", "not refuted", "undecided"


def decide_refutations(spec: Any, design: Any, sim: Any) -> list[dict[str, Any]]:
    """One record per claim named in ``spec.refutes``, decided on ``(design, sim)``.

    Returns
    -------
    list of dict
        ``claim``, ``description``, ``location`` (where the paper states it), ``verdict``
        (``refuted`` when the margin is below ``-tolerance`` and the falsifier calls the run
        conclusive, ``not refuted`` when decided otherwise, ``undecided`` when the run cannot
        decide it), ``margin``, ``tolerance``, ``status``.

    Raises
    ------
    SpecError
        ``refutes`` names a claim the falsifier does not know.
    """
    if not getattr(spec, "refutes", ()):
        return []
    from gpc_verify.search import cases as FC
    from gpc_verify.search import margins as FM

    out: list[dict[str, Any]] = []
    for i, name in enumerate(spec.refutes):
        if name not in FM.CLAIMS:
            raise SpecError(f"refutes[{i}]", f"unknown claim {name!r}; known: {', '.join(FM.CLAIMS)}")
        claim = FM.CLAIMS[name]
        ev = FM.score(claim, FC.case_from_spec(spec), design, sim)
        if ev.violated:
            verdict = REFUTED
        elif ev.decided:
            verdict = NOT_REFUTED
        else:
            verdict = UNDECIDED
        out.append({"claim": name, "paper_claims": _paper_claims(name, spec.design.method),
                    "description": claim.description, "location": claim.location,
                    "verdict": verdict, "margin": ev.margin if math.isfinite(ev.margin) else None,
                    "tolerance": claim.tolerance, "status": ev.status})
    return out


# the registry's theorem key of a design method is the method's own name
_THEOREM_OF_METHOD: dict[str, str] = {m: m.value for m in (Method.THEOREM1, Method.COROLLARY1, Method.THEOREM2,
                                                           Method.COROLLARY2)}


def _paper_claims(prop: str, method: str) -> list[str]:
    """The registry's claims the falsifier property attacks, those of the spec's design method
    first (a Theorem 1 design refutes Theorem 1's claim)."""
    from gpc_verify.claims.registry import registry

    reg = registry()
    attacks = list(reg.properties[prop].attacks) if prop in reg.properties else []
    mine = [c for c in attacks if reg.claim(c).theorem == _THEOREM_OF_METHOD.get(method)]
    return mine + [c for c in attacks if c not in mine]
