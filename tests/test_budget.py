"""Deterministic work budgets: a simulated case is cut by right-hand-side evaluations, not by the
wall clock, inside the ledger and campaigns (gpc_verify.core.budget)."""

from __future__ import annotations

import numpy as np
import pytest

from gpc_verify.claims.ledger import Context, Obligation, run_obligation
from gpc_verify.core.budget import current_budget, work_budget
from gpc_verify.core.errors import SimulationBudgetExceeded
from gpc_verify.core.verdict import Evidence, Kind, Outcome, Verdict
from gpc_verify.search import cases as FC
from gpc_verify.search import margins as FM


def _case() -> FC.Case:
    return FC.Case(np.array([[1.0]]), np.array([[1.0]]), np.array([[0.05]]), "theorem1",
                  (((0, 1), (1, 2), (2, 3)), ((0, 2), (0, 3), (1, 3))), 0.2, (0, 1),
                  np.array([[1.0], [-1.0], [0.5], [-0.5]]), 4.0, gamma=5.0)


def test_simulate_stops_at_the_budget_and_only_there() -> None:
    case = _case()
    design = FC.case_design(case)
    full = FM.run_case(case)
    assert not isinstance(full, FM.Evaluation)
    needed = full[1].n_rhs
    with pytest.raises(SimulationBudgetExceeded, match=f"more than {needed - 1} right-hand-side"):
        from gpc_verify.run.simulate import simulate

        simulate(case.agent(), case.Q, design, case.topology(), case.x0, case.horizon, max_rhs=needed - 1)
    with work_budget(needed - 1):
        cut = FM.run_case(case)
    assert isinstance(cut, FM.Evaluation) and cut.status == "timeout" and cut.details["max_rhs"] == needed - 1
    with work_budget(needed):
        again = FM.run_case(case)
    assert not isinstance(again, FM.Evaluation) and again[1].n_rhs == needed


def test_budget_is_scoped_and_the_ledger_sets_it() -> None:
    with work_budget(None):     # outside the tests' own budget (conftest)
        _budget_is_scoped_and_the_ledger_sets_it()


def _budget_is_scoped_and_the_ledger_sets_it() -> None:
    assert current_budget() is None
    seen: list[int | None] = []

    def check(ctx: Context) -> Outcome:
        seen.append(current_budget())
        return Outcome(Verdict.PROVED, Evidence(method="none"), "")

    ob = Obligation("X.budget", "model", "test", "", "budget probe", Kind.IDENTITY, "probe", check)
    run_obligation(ob, Context())
    assert seen and seen[0] is not None and seen[0] > 0
    assert current_budget() is None
