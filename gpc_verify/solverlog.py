"""Solver provenance: which numerical solver ran, in which version, with which status.

The design routines (Theorems 1-2 by Riccati equations, Corollaries 1-2 and audits by cvxpy +
Clarabel) call :func:`record` each time a solver runs. Whoever wants to know what ran inside a
piece of work -- a ledger obligation, the Section V reproduction -- wraps it in :func:`capture`
and gets the list of records. A verdict that rests on a solver can so name it even when the check
itself did not pass the solver's dictionary along.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
from collections import Counter
from collections.abc import Iterator
from contextvars import ContextVar
from functools import cache
from typing import Any

_ACTIVE: ContextVar[tuple[list[dict[str, Any]], ...]] = ContextVar("gpc_verify_solver_logs", default=())

# distribution names behind the solver labels the design routines use
_DISTRIBUTIONS = (("clarabel", ("cvxpy", "clarabel")), ("python-control", ("control", "scipy")),
                  ("scipy", ("scipy",)), ("schur", ("scipy",)))


@cache
def _dist_version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def solver_version(name: str) -> str:
    """Versions of the packages behind a solver label, e.g. ``"cvxpy 1.5.3, clarabel 0.9.0"``."""
    low = name.lower()
    for key, dists in _DISTRIBUTIONS:
        if key in low:
            return ", ".join(f"{d} {_dist_version(d) or '?'}" for d in dists)
    return "unknown"


def describe(solver: dict[str, Any] | None) -> dict[str, Any] | None:
    """``{"name", "version", "status"}`` of a design's ``solver`` dictionary (``None`` stays ``None``).

    A Riccati route has no solver status of its own (the solvers raise on failure), so a returned
    solution is reported as ``"solved"``.
    """
    if not solver:
        return None
    name = str(solver.get("name") or solver.get("solver") or "solver")
    status = solver.get("status")
    return {"name": name, "version": solver_version(name),
            "status": "solved" if status is None else str(status)}


def record(solver: dict[str, Any] | None) -> None:
    """Note that a solver ran (a no-op unless someone is capturing)."""
    logs = _ACTIVE.get()
    if not logs or not solver:
        return
    entry = describe(solver)
    for log in logs:
        log.append(dict(entry or {}))


@contextlib.contextmanager
def capture() -> Iterator[list[dict[str, Any]]]:
    """Collect the solver runs inside the ``with`` block (nested captures each see them all)."""
    log: list[dict[str, Any]] = []
    token = _ACTIVE.set((*_ACTIVE.get(), log))
    try:
        yield log
    finally:
        _ACTIVE.reset(token)


def summarize(runs: list[dict[str, Any]]) -> dict[str, Any] | None:
    """One provenance record for several runs: the solvers' names and versions, and the statuses
    with their counts (``"optimal"``, or ``"optimal x 12, infeasible x 1"``)."""
    if not runs:
        return None
    names = list(dict.fromkeys(r["name"] for r in runs))
    versions = list(dict.fromkeys(r["version"] for r in runs))
    statuses = Counter(r["status"] for r in runs)
    status = ", ".join(s if n == 1 and len(runs) == 1 else f"{s} x {n}" for s, n in statuses.most_common())
    return {"name": "; ".join(names), "version": "; ".join(versions), "status": status, "runs": len(runs)}
