"""Solver provenance: which numerical solver ran, in which version, with which status.

The design routines (Theorems 1-2 by Riccati equations, Corollaries 1-2 and audits by cvxpy +
Clarabel) call :func:`record` each time a solver runs. Whoever wants to know what ran inside a
piece of work -- a ledger obligation, the Section V reproduction -- wraps it in :func:`capture`
and gets the list of records. A verdict that rests on a solver can so name it even when the check
itself did not pass the solver's dictionary along.

Results that are computed once and reused (the falsifier's design cache, the per-process spec
pipeline, the ledger run's shared runs) are wrapped in :func:`remember`, which keeps the solver
runs the computation made as a :class:`Trace`; each reuse calls :func:`replay`. A capture so
counts every cached computation it uses exactly once, as if it had computed it itself: what a
piece of work reports about its solvers depends on that work only, not on what ran before it in
the same process.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
from collections import Counter
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from dataclasses import dataclass
from functools import cache
from typing import Any, TypeVar

T = TypeVar("T")


class _Sink:
    """One open capture: the solver records in order, the cached computation each came from
    (``None`` for a solve outside any), and the cached computations already counted here."""

    def __init__(self, token: object | None = None) -> None:
        self.token = token          # set for the capture that :func:`remember` opens
        self.records: list[dict[str, Any]] = []
        self.origins: list[object | None] = []
        self.seen: set[object] = set()

    def add(self, origin: object | None, entry: dict[str, Any]) -> None:
        if origin is not None and origin in self.seen:
            return  # that cached computation is already counted in this capture
        self.records.append(dict(entry))
        self.origins.append(origin)


@dataclass(frozen=True)
class Trace:
    """The solver runs of one cached computation, told again on each reuse (:func:`replay`).

    Attributes
    ----------
    records : tuple of (origin, record)
        Every solver record the computation produced, in order, each with the cached computation
        it belongs to (a nested cached computation keeps its own origin, so it is counted once).
    covers : frozenset
        The cached computations whose records are in ``records``.
    """

    records: tuple[tuple[object, dict[str, Any]], ...] = ()
    covers: frozenset[object] = frozenset()


_ACTIVE: ContextVar[tuple[_Sink, ...]] = ContextVar("gpc_verify_solver_logs", default=())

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
    sinks = _ACTIVE.get()
    if not sinks or not solver:
        return
    entry = describe(solver) or {}
    # a solve inside a cached computation belongs to the innermost one
    origin = next((s.token for s in reversed(sinks) if s.token is not None), None)
    for sink in sinks:
        sink.add(origin, entry)


@contextlib.contextmanager
def capture() -> Iterator[list[dict[str, Any]]]:
    """Collect the solver runs inside the ``with`` block (nested captures each see them all).

    A cached computation reused inside the block (:func:`replay`) counts as if it ran here, once.
    """
    sink = _Sink()
    token = _ACTIVE.set((*_ACTIVE.get(), sink))
    try:
        yield sink.records
    finally:
        _ACTIVE.reset(token)


def remember(compute: Callable[[], T]) -> tuple[T, Trace]:
    """Run ``compute`` for a cache: its value and the :class:`Trace` of the solver runs it made.

    The solves are recorded in the open captures as usual; whoever caches the value keeps the
    trace and calls :func:`replay` each time the cached value is used again. On an exception
    nothing is kept (the solves that ran are recorded, as without a cache).
    """
    own = _Sink(object())
    outer = _ACTIVE.get()
    token = _ACTIVE.set((*outer, own))
    try:
        value = compute()
    finally:
        _ACTIVE.reset(token)
    covers = frozenset({own.token, *own.seen, *(o for o in own.origins if o is not None)})
    trace = Trace(tuple((o if o is not None else own.token, r) for o, r in zip(own.origins, own.records)), covers)
    for sink in outer:
        sink.seen |= covers
    return value, trace


def replay(trace: Trace) -> None:
    """Record again, in every open capture that has not counted them yet, the solver runs of a
    cached computation (a no-op unless someone is capturing)."""
    for sink in _ACTIVE.get():
        for origin, entry in trace.records:
            sink.add(origin, entry)
        sink.seen |= trace.covers


def cached(cache: dict[Any, tuple[T, Trace]], key: Any, compute: Callable[[], T]) -> T:
    """``cache[key]``'s value, computed by ``compute`` under :func:`remember` on a miss, its
    solver runs replayed on a hit."""
    hit = cache.get(key)
    if hit is not None:
        replay(hit[1])
        return hit[0]
    value, trace = remember(compute)
    cache[key] = (value, trace)
    return value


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
