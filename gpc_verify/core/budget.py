"""Deterministic work budgets for simulations inside verdict-producing runs.

A wall-clock limit makes a verdict depend on the machine's load (and it cannot be armed outside
the main thread, e.g. on a Dask worker), so the ledger and the campaigns bound each simulated case
by the number of right-hand-side evaluations instead: the same case is cut at the same point on
any machine, in any thread. :func:`work_budget` sets the budget for a block; the falsifier's
``run_case`` reads it with :func:`current_budget`.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

LEDGER_MAX_RHS = 500_000
"""Right-hand-side evaluations allowed per simulated case in the ledger and in campaigns (about a
minute of work for the small systems the searches draw; every case of the ci ledger needs far less)."""

_BUDGET: ContextVar[int | None] = ContextVar("gpc_verify_work_budget", default=None)


@contextmanager
def work_budget(max_rhs: int | None = LEDGER_MAX_RHS) -> Iterator[None]:
    """Bound every simulated case in the block by ``max_rhs`` right-hand-side evaluations
    (``None``: no budget, the callers' own limits apply)."""
    token = _BUDGET.set(max_rhs)
    try:
        yield
    finally:
        _BUDGET.reset(token)


def current_budget() -> int | None:
    """The budget set by the innermost :func:`work_budget`, or ``None``."""
    return _BUDGET.get()
