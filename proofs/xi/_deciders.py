"""Registration helpers for the deciders of the proofs modules.

:func:`decides_once` is :func:`gpc_verify.claims.ledger.decides` for a decider whose outcome other
deciders reuse (the statement of a theorem combines its consensus and cost claims): the outcome
is computed once per run context and shared.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

from gpc_verify.claims.ledger import Context, decides
from gpc_verify.core.verdict import Outcome

Check = Callable[[Context], Outcome]


def decides_once(claim_id: str) -> Callable[[Check], Check]:
    """Register ``check`` as the decider of ``claim_id``, its outcome cached in the run context
    under ``outcome.<claim_id>``, so that a second call (from another decider) reuses it."""

    def deco(fn: Check) -> Check:
        @functools.wraps(fn)
        def once(ctx: Context) -> Outcome:
            return ctx.cached(f"outcome.{claim_id}", functools.partial(fn, ctx))

        return decides(claim_id)(once)

    return deco
