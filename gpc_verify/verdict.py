"""Verdicts, evidence and numeric checks: the vocabulary every obligation and audit uses.

A verdict is one of (see the developers' brief, "What verified means here"):

* ``proved``       -- symbolic, exact (sympy, or exact rational arithmetic);
* ``holds``        -- checked numerically on a stated number of cases, none failed,
                      with the tolerance stated;
* ``refuted``      -- a concrete, reproducible counterexample;
* ``inconclusive`` -- solver inaccurate, time out, or an assumption that cannot be checked.
"""

from __future__ import annotations

import enum
import math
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


def check_le(name: str, value: float, bound: float, tolerance: float, detail: str = "") -> Check:
    """``value <= bound + tolerance``; a NaN value never passes."""
    v = float(value)
    ok = math.isfinite(v) and v <= bound + tolerance
    return Check(name, v, tolerance, ok, detail)


def check_lt(name: str, value: float, bound: float, margin: float, detail: str = "") -> Check:
    """Strict: ``value <= bound - margin`` (a strict inequality made explicit with a margin)."""
    v = float(value)
    ok = math.isfinite(v) and v <= bound - margin
    return Check(name, v, margin, ok, detail)


def check_ge(name: str, value: float, bound: float, tolerance: float, detail: str = "") -> Check:
    v = float(value)
    ok = math.isfinite(v) and v >= bound - tolerance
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
    """The result of one check: a verdict, the evidence, and a one-line summary."""

    verdict: Verdict
    evidence: Evidence
    summary: str = ""

    def to_json(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict.value,
            "summary": self.summary,
            "evidence": self.evidence.to_json(),
        }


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
