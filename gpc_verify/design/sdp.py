"""One cvxpy + Clarabel solve of a semidefinite program, with its status check and a-posteriori
checks (the LMIs of Theorem 2's LMI route, Corollaries 1-2 and the audit of given gains).

A solver status other than ``"optimal"`` is never a pass (``optimal_inaccurate`` included); the
returned point is re-checked with numpy by a caller-supplied function.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gpc_verify.core import solverlog
from gpc_verify.core.verdict import Check, check_le

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = ["OPTIMAL", "SdpResult", "solve_sdp", "status_words"]

OPTIMAL = "optimal"


@dataclass
class SdpResult:
    """Status, values of the named variables (None when the solver returned none), the status
    check followed by the a-posteriori checks, objective value, solver and wall time, notes."""

    status: str
    values: dict[str, np.ndarray] | None
    checks: list[Check]
    objective_value: float | None
    solve_time: float | None
    wall_time: float
    notes: list[str]

    def info(self) -> dict[str, Any]:
        import cvxpy as cp

        return {"name": "cvxpy + CLARABEL", "cvxpy": cp.__version__, "status": self.status,
                "objective_value": self.objective_value, "solve_time": self.solve_time,
                "wall_time": self.wall_time}


def solve_sdp(objective: cp.Minimize | cp.Maximize, constraints: list[cp.Constraint],
               variables: dict[str, cp.Expression],
               posteriori: Callable[[dict[str, np.ndarray]], list[Check]], label: str) -> SdpResult:
    """Solve with Clarabel, check the status, and re-check the returned point with numpy.

    The a-posteriori checks run whenever the solver returned numbers, whatever its status, so a
    report shows what an inaccurate point would have satisfied; the status check itself fails
    for anything but ``"optimal"`` (``optimal_inaccurate`` is never a pass).
    """
    import cvxpy as cp

    prob = cp.Problem(objective, constraints)
    notes: list[str] = []
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            prob.solve(solver=cp.CLARABEL)
        status = str(prob.status)
        notes += [f"{label}: cvxpy warned: {w.message}" for w in caught]
    except cp.SolverError as exc:
        status = "solver_error"
        notes.append(f"{label}: Clarabel raised {exc}")
    wall = time.perf_counter() - t0
    solverlog.record({"name": "cvxpy + CLARABEL", "status": status})
    stats = getattr(prob, "solver_stats", None)
    solve_time = getattr(stats, "solve_time", None) if stats is not None else None
    solve_time = float(solve_time) if solve_time is not None else None
    checks = [check_le(f"{label}: solver status is 'optimal' (0 = optimal)",
                       0.0 if status == OPTIMAL else 1.0, 0.0, 0.0,
                       f"status = {status!r}; optimal_inaccurate is never a pass")]
    values = None
    if all(v.value is not None for v in variables.values()):
        values = {k: np.array(v.value, dtype=float) for k, v in variables.items()}
        checks += posteriori(values)
    if status != OPTIMAL:
        notes.append(f"{label}: solver status {status!r} is not 'optimal'; the result is not a pass")
    objv = prob.value if status in (OPTIMAL, cp.OPTIMAL_INACCURATE) else None
    return SdpResult(status, values, checks, None if objv is None else float(objv), solve_time, wall, notes)


def status_words(status: str) -> str:
    import cvxpy as cp

    if status == cp.INFEASIBLE:
        return "Clarabel status 'infeasible': certified infeasible"
    return f"Clarabel status {status!r}: inconclusive, not a certificate of infeasibility"


